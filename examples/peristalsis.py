#!/usr/bin/env python
"""The pnd flagship: a flexible tube of particle-neuron duals learns peristalsis.

    python examples/peristalsis.py train --preset tiny --episodes 300 --seed 0 --out runs/tiny
    python examples/peristalsis.py evaluate runs/tiny --seeds 3
    python examples/peristalsis.py --help

Everything lives in :mod:`pnd.scenes.peristalsis` (scene, presets, CLI) and
:mod:`pnd.scenes.peristalsis.training` / :mod:`.evaluation` over the generic
:mod:`pnd.learn.trainer`; this file only calls
:func:`pnd.scenes.peristalsis.cli.main`.
"""
import sys

from pnd.scenes.peristalsis.cli import main

if __name__ == "__main__":
    sys.exit(main())
