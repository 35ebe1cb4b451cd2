"""The largest stable time step of a scene, with the limiting criterion named.

Every edge kind may contribute limits (``EdgeKind.limits``) and spring-like
kinds their stiffness (``EdgeKind.stiffness``).  Stiffnesses of all the bonds
and tethers acting on a node set are added before the bound is taken, since
their frequencies combine.

Criteria and safety factors (dimensionless, documented in docs/stability.md):

===============  =======================================  ======
criterion        limit                                    safety
===============  =======================================  ======
springs          2 / ω_max, ω_max² ≤ max_i Σ k (1/m_i + 1/√(m_i m_j))  0.5
acoustic CFL     s / (c0 + v_max)                         0.25
viscous          s² / ν                                   0.125
body force       √(h / |a|)                               0.25
heat             2 / λ_max, λ_max a Gershgorin bound on   1
                 the conduction decay rate (pnd.heat);
                 about h² / diffusivity
===============  =======================================  ======

``h`` is the support radius of the scene's smallest radius edge on the node
set (pnd's kernels are written with their support radius, as LAMMPS does) and
``s = h/2`` the textbook smoothing length those factors were set for.

The spring bound is Gershgorin's on the mass-weighted stiffness matrix: exact
for a dimer (ω² = 2k/m) and for the highest mode of a uniform chain (4k/m).
Velocity Verlet is stable for ω dt < 2; the safety factor keeps the phase
error of the fastest mode small (ω dt ≤ 1).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# the vocabulary lives in pnd.limits so that kinds need not import the solver;
# it stays importable from here for the solver's own modules
from pnd.limits import SAFETY, Limit  # noqa: F401


@dataclass(frozen=True)
class StableDt:
    """The scene's largest stable dt (s), the limit that sets it, and every limit found."""

    dt: float
    limiting: Limit | None
    limits: tuple

    def __str__(self):
        if self.limiting is None:
            return "no stability limit in this scene"
        lines = [f"stable dt = {self.dt:.4g} s, limited by {self.limiting}"]
        lines += [f"  {lim}" for lim in sorted(self.limits, key=lambda l: l.dt)]
        return "\n".join(lines)


class Context:
    """What kinds may ask when computing limits: a node set's speed and smallest interaction length."""

    def __init__(self, graph):
        self.graph = graph

    def v_max(self, ns) -> float:
        """Largest particle speed in ``ns`` (m/s), 0 without velocities."""
        if "v" not in ns.fields or ns.n == 0:
            return 0.0
        return float(np.sqrt((ns.fields["v"] ** 2).sum(axis=1).max()))

    def length_scale(self, ns) -> float | None:
        """Smallest cutoff (m) of the radius edges that touch ``ns``, or None."""
        cuts = [es.law.cutoff for es in self.graph.edges.values()
                if es.connectivity == "radius" and ns in (es.src.set, es.dst.set)]
        return min(cuts) if cuts else None


def spring_limits(graph) -> list:
    """The springs criterion per node set from every kind's ``stiffness`` rows."""
    rows: dict[str, np.ndarray] = {}
    for es in graph.edges.values():
        for ns, row in es.law.stiffness(es):
            acc = rows.setdefault(ns.name, np.zeros(ns.n))
            acc += row
    out = []
    for name, row in rows.items():
        if row.size == 0 or row.max() <= 0:
            continue
        i = int(np.argmax(row))
        w = float(np.sqrt(row[i]))
        dt = SAFETY["springs"] * 2.0 / w
        out.append(Limit("springs", dt, name, f"omega_max <= {w:.4g} rad/s at node {i}, 2/omega = {2 / w:.4g} s, safety {SAFETY['springs']}"))
    return out


def stable_dt(graph) -> StableDt:
    """Every limit of the scene and the smallest of them (see the module docstring)."""
    ctx = Context(graph)
    limits = spring_limits(graph)
    for es in graph.edges.values():
        limits += list(es.law.limits(es, ctx))
    if not limits:
        return StableDt(float("inf"), None, ())
    worst = min(limits, key=lambda l: l.dt)
    return StableDt(worst.dt, worst, tuple(limits))
