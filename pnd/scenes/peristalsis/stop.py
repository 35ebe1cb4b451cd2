"""A radial stop: the contracted membrane cannot come closer to the axis than ``r_min``.

    f_i += k (r_min - q_i) q_hat_i      for q_i < r_min, 0 otherwise       (N)
    U    = k (r_min - q_i)^2 / 2                                           (J)

with ``q_i`` the particle's distance from the tube axis (the x axis through
the origin) and ``q_hat`` the unit vector away from it.  It stands for the
wall thickness and luminal content that keep a real contracted intestine
from closing to zero: without it, opposite sides of the membrane pinch the
fluid particles caught between them, and a pinched particle is squeezed
*through* the membrane (the leak trap of ``docs/paper-parameters.md``).  A
particle pinched between two walls at distance ``r_min`` from each is stable
only if ``r_min > r_rep / 2`` (the Eq. 4 potential is concave below
``r_rep / 2``), which is how the presets choose ``r_min``.
"""
from __future__ import annotations

import math


from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, positive


@njit(inline="always")
@by_name(dst=("x",), acc=("f",), p=("r_min", "k"))
def _stop_node(i, e, dst, ef, p, acc, L, per):
    x = dst.x
    dim = x.shape[1]
    q2 = 0.0
    for c in range(1, dim):
        q2 += x[i, c] * x[i, c]
    q = math.sqrt(q2)
    if q < p.r_min and q > 0.0:
        s = p.k * (p.r_min - q) / q
        f = acc.f
        for c in range(1, dim):
            f[i, c] += s * x[i, c]


@njit(inline="always")
@by_name(dst=("x",), acc=("u",), p=("r_min", "k"))
def _stop_energy(i, e, dst, ef, p, acc, L, per):
    x = dst.x
    q2 = 0.0
    for c in range(1, x.shape[1]):
        q2 += x[i, c] * x[i, c]
    q = math.sqrt(q2)
    if q < p.r_min:
        acc.u[i] += 0.5 * p.k * (p.r_min - q) ** 2


class RadialStop(EdgeKind):
    """Linear radial stop at ``r_min`` (m) with stiffness ``k`` (N/m) around the x axis (self edge)."""

    name = "radial_stop"
    connectivity = "self"
    dst_reads = ("x",)
    writes = ("f",)
    node = _stop_node
    energy_node = _stop_energy

    def __init__(self, r_min, k):
        self.r_min = positive("RadialStop", "r_min", r_min, "m")
        self.k = positive("RadialStop", "k", k, "N/m")

    def params(self):
        return (self.r_min, self.k)

    def param_dict(self):
        return {"r_min": self.r_min, "k": self.k}
