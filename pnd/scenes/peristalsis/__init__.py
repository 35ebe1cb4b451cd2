"""The flagship scene: a periodic flexible tube that learns peristalsis (Alexiadis et al. 2020).

    from pnd.scenes import peristalsis
    scene = peristalsis.build("tiny")          # graph + Simulation + metadata
    scene.sim.run(scene.preset.ticks_per_action)

Presets: :data:`PRESETS` (``paper``, ``laptop``, ``tiny``); parameters and
their sources in :mod:`pnd.scenes.peristalsis.presets` and
``docs/paper-parameters.md``.  Training: :mod:`.training` (the generic
:mod:`pnd.learn.trainer` on the tube);
evaluation: :mod:`.evaluation`; command line: :mod:`.cli`.
"""
from pnd.scenes.peristalsis import geometry, reward
from pnd.scenes.peristalsis.presets import PRESETS, Preset, get_preset, override_names, preset_names
from pnd.scenes.peristalsis.scene import Scene, build
from pnd.scenes.peristalsis.stability import preset_dt

__all__ = ["build", "Scene", "Preset", "PRESETS", "get_preset", "preset_names", "override_names",
           "preset_dt", "geometry", "reward"]
