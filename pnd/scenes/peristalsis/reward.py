"""Rewards of the peristalsis scene.

Definitions (see ``docs/flagship.md``)
--------------------------------------
* **Reward of an action** (the paper's): ``dx = x_com(T + dT) - x_com(T)`` (m),
  the axial displacement of the fluid's centre of mass during the action,
  computed from unwrapped positions.
* **Transported volume** of a displacement ``dx``: ``Q = V_f dx / L`` (m^3;
  m^2 in 2D), with ``V_f = sum m / rho0`` the fluid volume and ``L`` the
  tube length.  ``V_f dx = sum_i V_i dx_i`` is the integral over the tube of
  the volume flux through each cross-section, so ``Q`` is the net volume
  that crossed a cross-section, averaged along the tube (exact for a
  uniform translation; over whole pumping cycles it is the flux through
  *every* cross-section).
* **Swept volume** of an episode: ``S = N_c dV_c``, with ``N_c`` the number
  of contractions (a section whose gate switches on: holding a contraction
  is not a new one) and ``dV_c`` the *stroke volume* of one section, the
  volume it gives up when it contracts from rest onto the radial stop:
  ``dV_c = V_sec (1 - (r_min / R)^(d - 1))`` (``V_sec`` the undeformed
  section volume from the membrane lattice, ``R`` the radius, ``d`` the
  dimension; ``dV_c = V_sec`` without a stop).  This is the paper's "total
  change of volume of the contracting sections"; the volume decrease
  actually measured on the membrane (every shrinking section, start to end
  of each action) is reported too (``swept_measured``), but it also counts
  passive relaxation of sections bulged by a contraction elsewhere.
* **Dimensionless reward** of an episode: ``D = sum Q / S`` -- forward
  volume transported per volume swept by the contractions.  ``D = 0``: no
  net transport; ``D < 0``: backwards; ``D = 1``: every contraction pushes
  its whole stroke volume forward through every cross-section.  A rigid,
  fully occluding step wave that moves one section per action in a tube of
  ``n`` sections gives ``D = 1 - 1/n`` (0.9 for 10 sections: the occluded
  section holds no fluid, so the fluid is ``(n - 1)/n`` of the tube).
* **Agent reward** (what the DQN sees): ``Q / V_sec``, the transported
  volume in units of one undeformed section's volume: a positive constant
  times the paper's ``dx``, so the optimal policy is the same, but of order
  one, which Adam and the mse loss need (``dx`` itself is ~1e-4 m).
"""
from __future__ import annotations

import numpy as np


def transported_volume(dx, fluid_volume: float, length: float):
    """Net forward volume ``V_f dx / L`` (m^3, m^2 in 2D) of a centre-of-mass displacement ``dx`` (m)."""
    return np.asarray(dx, dtype=float) * (float(fluid_volume) / float(length))


def swept_volume(volumes_before, volumes_after) -> float:
    """Volume (m^3; m^2 in 2D) swept during an action: ``sum_j max(0, V_j,before - V_j,after)``."""
    vb = np.asarray(volumes_before, dtype=float)
    va = np.asarray(volumes_after, dtype=float)
    return float(np.sum(np.maximum(0.0, vb - va)))


def stroke_volume(section_volume: float, r_min: float, radius: float, dim: int) -> float:
    """Volume (m^3; m^2 in 2D) one section gives up contracting from rest onto the stop at ``r_min``."""
    return float(section_volume) * (1.0 - (float(r_min) / float(radius)) ** (int(dim) - 1))


def contraction_onsets(gates_before, gates_after) -> int:
    """Sections whose gate switched on (0 -> 1) between two per-section gate vectors."""
    b = np.asarray(gates_before, dtype=float) > 0.5
    a = np.asarray(gates_after, dtype=float) > 0.5
    return int(np.count_nonzero(a & ~b))


def dimensionless_reward(total_dx: float, fluid_volume: float, length: float, total_swept: float) -> float:
    """``D = (V_f dx / L) / S``; NaN-free: 0 when nothing was swept."""
    if total_swept <= 0:
        return 0.0
    return float(transported_volume(total_dx, fluid_volume, length) / total_swept)


def agent_reward(dx: float, fluid_volume: float, length: float, section_volume: float) -> float:
    """The DQN's reward: transported volume in units of a section volume (dimensionless)."""
    return float(transported_volume(dx, fluid_volume, length) / section_volume)
