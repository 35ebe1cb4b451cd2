"""Deprecated location of the peristalsis evaluation: :mod:`pnd.scenes.peristalsis.evaluation`.

Its names are resolved here on first use, so that importing :mod:`pnd.learn`
never imports a scene; import them from the scene instead.
"""
from __future__ import annotations

_NAMES = ("evaluate", "evaluate_scene", "scene_from_checkpoint", "stats", "wave_action")
_OLD = {"_stats": "stats", "_wave_action": "wave_action"}


def __getattr__(name):
    new = _OLD.get(name, name)
    if new in _NAMES:
        import importlib
        import warnings

        warnings.warn(f"pnd.learn.evaluate.{name} moved to pnd.scenes.peristalsis.evaluation.{new}",
                      DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module("pnd.scenes.peristalsis.evaluation"), new)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__: list[str] = []
