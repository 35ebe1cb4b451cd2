"""The largest dimensionless reward the contraction can pay for: an energy bound on a wave's D.

Over an episode that starts from rest, the work of the contraction force equals the energy
dissipated plus the energy stored (kinetic, elastic, compression), and the stored energy is not
negative, so the work bounds the dissipation.

* **Work.** The drive pushes each particle of a contracted section towards the axis with f0 (N);
  while a section is contracted, each of its ``N_s`` particles moves inwards by at most the rest
  radius R less the stop radius, so one contraction (a section switched on, then held for ``hold``
  actions) does at most ``W_c = N_s f0 (R - r_min)`` (J).
* **Dissipation.** The fluid carries the flux ``Q(x, t)`` (m^3/s) through the cross-section at
  ``x``.  Through a tube of radius ``a`` (3D) the least viscous dissipation per unit length that carries
  ``Q`` is Poiseuille's, ``8 mu Q^2 / (pi a^4)`` (W/m); between two walls ``2 b`` apart (2D, where every
  quantity is per unit depth: Q in m^2/s, f0 in N/m), ``3 mu Q^2 / (2 b^3)``.  Where the tube is narrower than its rest radius it dissipates
  more, so with the rest radius everywhere the bound holds.  By Cauchy-Schwarz over the tube
  (length L) and the episode (time T), ``int int Q^2 >= (int int Q)^2 / (L T)``, and ``int int Q dx dt``
  is L times the transported volume, ``D S`` with ``S = n_c dV_c`` (the reward's swept volume).
* Hence, for ``n_c`` contractions over ``T = n_c hold dT``:

      D^2 <= W_c hold dT / (c mu L dV_c^2),   c = 8 / (pi R^4) (3D),  3 / (2 R^3) (2D, R the half-width).

The bound uses only energy conservation, the no-slip wall and the viscosity; it is independent of
how the fluid is discretised.  It ignores dissipation in the membrane's damping and the energy the
springs keep, so the true limit is lower.  A slower wave (larger ``hold``) buys a higher bound.
"""
from __future__ import annotations

import math


def pumping_bound(p, hold: int = 1, mu: float | None = None) -> dict:
    """Upper bound on the dimensionless reward D of any contraction sequence with ``hold`` actions
    per contraction in preset ``p`` (a :class:`Preset`), at viscosity ``mu`` (Pa s; default the
    preset's).  Returns ``D_max`` (dimensionless, capped at 1 in the report as ``D_max_capped``),
    ``work_per_contraction_J``, ``dissipation_at_D1_J`` (the least dissipation of one contraction's
    share at D = 1), ``pressure_at_D1_Pa`` (the Poiseuille pressure drop over the tube at the D = 1
    flux) and ``stroke_volume_m3``."""
    if int(hold) < 1:
        raise ValueError(f"pumping_bound: hold must be a positive integer, got {hold!r}")
    mu = p.mu if mu is None else float(mu)
    ns = p.n_sections
    ls = p.length / ns
    R = p.radius
    if p.dim == 3:
        n_sec = p.n_around * p.n_along // ns
        stroke = math.pi * R ** 2 * ls * (1.0 - (p.r_min / R) ** 2)
        c = 8.0 / (math.pi * R ** 4)
    else:
        n_sec = 2 * p.n_along // ns
        # a 2D scene is per unit depth (f0 in N/m, volumes in m^2, energies in J/m)
        stroke = 2.0 * R * ls * (1.0 - p.r_min / R)
        c = 3.0 / (2.0 * R ** 3)
    work = n_sec * p.f0 * (R - p.r_min)
    t = int(hold) * p.dT
    diss = c * mu * p.length * stroke ** 2 / t   # J: (c mu L) (dV_c / t)^2 t
    d2 = work / diss
    q = stroke / t
    return {"D_max": math.sqrt(d2), "D_max_capped": min(1.0, math.sqrt(d2)), "hold": int(hold),
            "work_per_contraction_J": work, "dissipation_at_D1_J": diss,
            "pressure_at_D1_Pa": c * mu * p.length * q,  # Poiseuille: dp = c mu L Q in 2D and 3D
            "stroke_volume_m3": stroke, "mu_Pa_s": mu}
