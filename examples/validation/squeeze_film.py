#!/usr/bin/env python
"""The squeeze_film validation case; it lives in :mod:`pnd.validation.squeeze_film` (also: ``pnd validate squeeze_film``)."""
from pnd.validation.squeeze_film import *  # noqa: F401,F403  (the case's functions and constants, for scripts that load this file)

if __name__ == "__main__":
    import runpy

    runpy.run_module("pnd.validation.squeeze_film", run_name="__main__")
