"""The fluid-solid repulsive potential of the paper (Eq. 4).

    U(r) = A [1 + cos(pi r / r0)]                for r < r0, 0 beyond   (J)
    F    = -dU/dr r_hat = (A pi / r0) sin(pi r / r0) r_hat             (N)

with ``r_hat`` the unit vector from the source particle to the destination
particle, so the force pushes the two apart.  ``U`` and ``F`` both vanish at
``r = r0``; the force also vanishes at ``r = 0`` (by symmetry there is no
direction), which the kernel guards explicitly so that two particles at the
same position get a zero force instead of 0/0 = NaN.

This is LAMMPS' ``pair_style soft`` (``E = A [1 + cos(pi r / r_c)]``) with
the same prefactor ``A`` and cutoff ``r_c = r0``.
"""
from __future__ import annotations

import math


from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, positive
from pnd.errors import GraphError


PARAMS = ("A", "r0", "k", "fmax")
"""The parameters of a repulsion kernel: A (J), r0 (m), k = pi/r0 (1/m), fmax = A pi/r0 (N)."""


@njit(inline="always")
@by_name(p=PARAMS)
def _repulsion_scale(r, p):
    """``(A pi / r0) sin(pi r / r0) / r`` (N/m): times the separation, the force on the first end."""
    return p.fmax * math.sin(p.k * r) / r


@njit(inline="always")
@by_name(acc=("f",), p=PARAMS)
def _repulsion_pair(i, j, e, d, r, src, dst, ef, p, acc):
    if r > 0.0 and r < p.r0:
        s = _repulsion_scale(r, p)
        f = acc.f
        for c in range(len(d)):
            f[i, c] += s * d[c]


@njit(inline="always")
@by_name(acc=("f",), p=PARAMS)
def _repulsion_newton(i, j, e, d, r, src, dst, ef, p, acc):
    # one set with itself, each pair once: the opposite force on the other end
    if r > 0.0 and r < p.r0:
        s = _repulsion_scale(r, p)
        f = acc.f
        for c in range(len(d)):
            f[i, c] += s * d[c]
            f[j, c] -= s * d[c]


@njit(inline="always")
@by_name(acc=("u",), p=PARAMS)
def _repulsion_energy(i, j, e, d, r, src, dst, ef, p, acc):
    # each pair is visited from both ends: half of U each
    if r < p.r0:
        acc.u[i] += 0.5 * p.A * (1.0 + math.cos(p.k * r))


class Repulsion(EdgeKind):
    """Soft repulsion ``U = A [1 + cos(pi r / r0)]`` for ``r < r0`` (paper Eq. 4).

    Parameters
    ----------
    A : float
        Energy prefactor (J), >= 0; the paper's 2e-6 J.  The largest force,
        at ``r = r0 / 2``, is ``A pi / r0`` (N).
    r0 : float
        Range = cutoff (m), > 0; the paper uses the particle spacing.

    Radius connectivity.  Between two different node sets (fluid -> solid) the
    scheduler runs both directions, so each particle of a pair receives the
    opposite force (Newton's third law); on one set each pair is visited once
    and both ends are written (the Newton form).  Both ends need ``x`` and ``f``.
    """

    name = "repulsion"
    connectivity = "radius"
    writes = ("f",)
    symmetric = True
    pair = staticmethod(_repulsion_pair)   # staticmethod: a plain attribute would make a new bound method per instance, and the loop cache (keyed by the function) would recompile for every edge set
    pair_newton = staticmethod(_repulsion_newton)
    energy_pair = staticmethod(_repulsion_energy)

    def __init__(self, A: float, r0: float) -> None:
        self.A = positive("Repulsion", "A", A, "J", allow_zero=True)
        self.r0 = positive("Repulsion", "r0", r0, "m")

    @property
    def cutoff(self) -> float:
        return self.r0

    def check(self, src, dst, graph):
        for ref in (src, dst):
            for name in ("x", "f"):
                if name not in ref.set.fields:
                    raise GraphError(f"Repulsion: node set {ref.label!r} ({ref.set.kind.name}) has no {name!r}; "
                                     "repulsion acts between particles")

    def params(self):
        return (self.A, self.r0, math.pi / self.r0, self.A * math.pi / self.r0)

    def param_dict(self):
        return {"A": self.A, "r0": self.r0}
