"""Named clocks: each an integer stride of the physics step ``dt``.

``physics`` runs every tick (stride 1).  Any other name is a clock of its
own: ``neuron`` (the network's forward pass, stride ``dT / dt``) and whatever
the edge kinds declare (``EdgeKind.clock``, e.g. a slow heat exchange on
``"slow"`` every 10 ticks).  A clock's pass runs at the start of every tick
``t`` with ``t % stride == 0``, after the ``pre_tick`` hooks and before the
physics; passes of several due clocks run in the order of :func:`order`.
"""
from __future__ import annotations

import math

import numpy as np

from pnd.errors import PlanError


def positive(name, v, unit):
    """``v`` as a finite float > 0, or a PlanError naming the argument ``name`` with its ``unit``."""
    if isinstance(v, (bool, np.bool_, str, bytes)):  # float() would read True as 1 and "1e-3" as a number
        raise PlanError(f"Simulation: {name} must be a number ({unit}), got {v!r}")
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise PlanError(f"Simulation: {name} must be a number ({unit}), got {v!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise PlanError(f"Simulation: {name} must be finite and > 0 {unit}, got {v!r}")
    return v


def whole(name, v, what):
    """``v`` as an int >= 1, or a PlanError saying it must be ``what``."""
    if int(v) != v or v < 1:
        raise PlanError(f"Simulation: {name} must be {what}, got {v!r}")
    return int(v)


def _stride(name, k):
    if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, float, np.integer, np.floating)) \
            or int(k) != k or k < 1:
        raise PlanError(f"Simulation: the {name} clock stride must be a positive whole number of ticks, got {k!r}")
    return int(k)


def parse(dt: float, dT, clocks) -> dict:
    """The strides (ticks) the user asked for: ``{"physics": 1, ...}`` from ``dT`` (s) and ``clocks``."""
    c = {"physics": 1}
    for name, k in (clocks or {}).items():
        if not isinstance(name, str) or not name.isidentifier():
            raise PlanError(f"Simulation: a clock is named by an identifier, got {name!r}")
        if name == "physics":
            if k != 1:
                raise PlanError("Simulation: the physics clock runs every tick (stride 1); change dt instead")
            continue
        c[name] = _stride(name, k)
    if dT is not None:
        dT = positive("dT", dT, "s")
        k = round(dT / dt)
        if k < 1 or abs(k * dt - dT) > 1e-9 * dT:
            raise PlanError(f"Simulation: dT = {dT:g} s is not a whole multiple of dt = {dt:g} s (ratio {dT / dt:.6g})")
        if "neuron" in c and c["neuron"] != k:
            raise PlanError("Simulation: dT and clocks['neuron'] disagree")
        c["neuron"] = k
    return c


def settle(asked: dict, used) -> dict:
    """The strides of the run: ``asked`` (from :func:`parse`) completed for the clocks the edge sets
    ``used``.  ``neuron`` defaults to every tick; any other clock an edge set runs on needs a stride;
    a clock asked for that nothing runs on is a typo."""
    used = list(dict.fromkeys(used))
    idle = [k for k in asked if k not in ("physics", "neuron") and k not in used]
    if idle:
        raise PlanError(f"Simulation: unknown clocks {sorted(idle)}: no edge set runs on them "
                        f"(clocks here: {sorted(set(used) | {'physics', 'neuron'})})")
    c = dict(asked)
    for name in used:
        if not isinstance(name, str) or not name.isidentifier():
            raise PlanError(f"an edge kind declares the clock {name!r}; a clock is named by an identifier")
        if name not in c:
            if name != "neuron":
                raise PlanError(f"Simulation: edge sets run on the clock {name!r}; give its stride, "
                                f"clocks={{{name!r}: k}} (every k ticks)")
            c[name] = 1
    return {k: c[k] for k in ["physics"] + order(c)[:-1]}


def order(clocks) -> list:
    """Clock names in the order their passes run within a tick: ``neuron`` first (its hooks turn the
    network's outputs into motor gates), then the others by name; ``physics`` last."""
    side = sorted(k for k in clocks if k not in ("physics", "neuron"))
    return (["neuron"] if "neuron" in clocks else []) + side + ["physics"]
