"""Time-step limits of a peristalsis preset, from its parameters alone (before a scene is built).

Every explicit limit of the scene, with the safety factors used:

* acoustic (weakly compressible SPH, Monaghan 1992): ``dt <= C_a s / (c0 + v_max)``,
  ``C_a = 0.25``, with ``s = h / 2`` (half the support radius, as
  :mod:`pnd.solver.stability` takes it for every kernel) and ``v_max`` the
  largest fluid speed expected (default ``0.1 c0``: weak compressibility
  requires it; the scenes' measured peaks are below it);
* viscous (Morris et al. 1997): ``dt <= C_v s^2 / nu``, ``C_v = 0.125``, ``nu = mu / rho0``;
* springs (velocity Verlet is stable for ``omega dt < 2``):
  ``dt <= C_s 2 / omega_max``, ``C_s = 0.2``, with the Gershgorin bound
  ``omega_max^2 <= 2 sum_bonds k / m`` per membrane particle (+ tether);
* repulsion contact (Eq. 4, curvature ``A pi^2 / r0^2``), ``z`` contacts of
  reduced mass ``1 / (1/m_f + 1/m_m)``: ``dt <= C_s 2 / omega_rep``; with
  ``coupling="surface"`` one contact per fluid particle (its nearest facet) of
  the fluid's mass, and where the contraction's pressure ``f0 / a`` presses a
  fluid particle (face ``dx^(d-1)``) harder than ``A pi / r0`` it rests on the
  core, whose stiffness ``A pi / (2 s^2)`` at that distance counts instead.

:func:`preset_dt` returns each limit (s), the smallest, and whether the
preset's ``dt`` respects it; :func:`pnd.stable_dt` bounds a built scene's graph.
"""
from __future__ import annotations

import math

ACOUSTIC = 0.25
VISCOUS = 0.125
SPRING = 0.2


def smoothing_length(kernel: str, h: float) -> float:
    """``h / 2`` for every kernel: the textbook smoothing length the safety factors were set for
    (the cubic spline's support is twice it; Lucy's kernel with support ``h`` is as wide)."""
    return 0.5 * h


def preset_dt(p, v_max: float | None = None, bonds_per_particle: int | None = None, contacts: int = 6) -> dict:
    """Limits (s) of preset ``p``'s time step; ``ok`` is True when ``p.dt`` is below all of them."""
    s = smoothing_length(p.kernel, p.h)
    out = {}
    if p.fluid:
        vm = 0.1 * p.c0 if v_max is None else float(v_max)
        out["acoustic"] = ACOUSTIC * s / (p.c0 + vm)
        nu = p.mu / p.rho0
        out["viscous"] = VISCOUS * s * s / nu if nu > 0 else math.inf
    z = bonds_per_particle if bonds_per_particle is not None else (6 if p.dim == 3 else 2)
    w2 = 2.0 * (z * p.k_bond + p.k_tether) / p.membrane_mass
    out["spring"] = SPRING * 2.0 / math.sqrt(w2)
    if p.fluid and p.A_rep > 0:
        mf = p.rho0 * p.fluid_spacing ** p.dim
        kr = p.A_rep * math.pi ** 2 / p.r_rep ** 2
        if getattr(p, "coupling", "pairs") == "surface":
            area = p.around_spacing * p.ring_spacing if p.dim == 3 else p.ring_spacing
            load = p.f0 / area * p.fluid_spacing ** (p.dim - 1)
            if load > p.A_rep * math.pi / p.r_rep:
                s_eq = p.A_rep * math.pi / (2.0 * load)
                kr = max(kr, p.A_rep * math.pi / (2.0 * s_eq * s_eq))
            out["repulsion"] = SPRING * 2.0 / math.sqrt(kr / mf)
        else:
            mu_red = 1.0 / (1.0 / mf + 1.0 / p.membrane_mass)
            out["repulsion"] = SPRING * 2.0 / math.sqrt(contacts * kr / mu_red)
    lim = min(out.values())
    return {"limits": out, "dt_max": lim, "dt": p.dt, "ok": p.dt <= lim * (1 + 1e-12),
            "factors": {"acoustic": ACOUSTIC, "viscous": VISCOUS, "spring": SPRING}}
