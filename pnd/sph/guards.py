"""Run-time guards for SPH scenes (to be called from a hook).

``sim.add_hook(pnd.sph.check_density, every=10)`` stops a run whose density has
gone non-positive or non-finite, naming the node set, the tick and the particles.
"""
from __future__ import annotations

import numpy as np

from pnd.errors import RunError


def check_density(sim, rho_min: float = 0.0, rho_max: float = np.inf, sets=None) -> None:
    """Raise :class:`pnd.RunError` if any ``rho`` is non-finite, ``<= rho_min`` or ``> rho_max`` (kg/m^3).

    Every node set with a ``rho`` field is checked (or only those named in
    ``sets``).  The message names the node set, the tick, the simulated time
    and up to ten offending particle indices with their values.
    """
    for name, ns in sim.graph.nodes.items():
        if sets is not None and name not in sets:
            continue
        rho = ns.fields.get("rho")
        if rho is None or rho.size == 0:
            continue
        ok = np.isfinite(rho) & (rho > rho_min) & (rho <= rho_max)
        if not ok.all():
            bad = np.flatnonzero(~ok)
            vals = ", ".join(f"{int(i)}: {rho[i]:.6g}" for i in bad[:10])
            more = f" (and {bad.size - 10} more)" if bad.size > 10 else ""
            rng = f"({rho_min:g}, {rho_max:g}]" if np.isfinite(rho_max) else f"> {rho_min:g} and finite"
            raise RunError(f"density guard: node set {name!r} at tick {sim.tick} (t = {sim.t:.6g} s): "
                           f"rho must be {rng} kg/m^3; {bad.size} particle(s) out of range, "
                           f"index: value = {vals}{more}")
