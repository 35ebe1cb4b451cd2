"""Gated tension: a contractile fibre along each bond, pulling its two ends together.

    f_i += -T g_ij (x_i - x_j) / r         (N),  g_ij = (g_i + g_j) / 2

``T`` (N) is the fibre's tension at full activation and ``g`` a per-node gate
(0/1 motor command of a dual, or its activation).  The force does not depend
on the bond's length: an active fibre pulls with ``T`` whatever its
stretch, as an isometric muscle does; momentum is conserved pair by pair.

Why a scene wants it: a force towards a fixed axis on every particle of a
ring (the peristalsis paper's contraction) is a follower load that a ring
holding fluid escapes by buckling into lobes (at a fixed enclosed area a
bilobed ring has a smaller mean radius than a round one), so it folds around
the fluid instead of expelling it.  Hoop tension on the same ring is the
circular muscle's own action: on a regular ring of ``n`` particles it pulls
every particle towards the centre with ``2 T sin(pi / n)`` (the same force as
the axial drive for ``T = f0 / (2 sin(pi / n))``), but its energy ``T x
perimeter`` is smallest for a round ring, so lobes cost work instead of
releasing it.
"""
from __future__ import annotations

from pnd.edges.base import EdgeKind, finite
from pnd.edges.layout import by_name
from pnd.errors import GraphError
from pnd.jit import njit


@njit(inline="always")
@by_name(src=("gate",), dst=("gate",), acc=("f",), p=("T",))
def _tension_pair(i, j, e, d, r, src, dst, ef, p, acc):
    g = 0.5 * (dst.gate[i] + src.gate[j])
    if g != 0.0 and r > 0.0:
        s = -p.T * g / r
        f = acc.f
        for c in range(len(d)):
            f[i, c] += s * d[c]


@njit(inline="always")
@by_name(dst=("gate",), acc=("f",), p=("T",))
def _tension_newton(i, j, e, d, r, src, dst, ef, p, acc):
    g = 0.5 * (dst.gate[i] + dst.gate[j])
    if g != 0.0 and r > 0.0:
        s = -p.T * g / r
        f = acc.f
        for c in range(len(d)):
            f[i, c] += s * d[c]
            f[j, c] -= s * d[c]


class GatedTension(EdgeKind):
    """Constant tension ``T * g`` (N) along each bond, towards the other end (bonds connectivity).

    Parameters
    ----------
    T : float
        Tension (N) at gate 1 (>= 0).
    field : str
        The per-node field gating it, ``"gate"`` by default; the pair's gate is
        the mean of its two ends' values.
    """

    name = "gated_tension"
    connectivity = "bonds"
    writes = ("f",)
    pair = _tension_pair
    pair_newton = _tension_newton

    def __init__(self, T: float, field: str = "gate") -> None:
        self.T = finite("GatedTension", "T", T)
        if self.T < 0:
            raise GraphError(f"GatedTension: parameter T (N) must be >= 0 (a fibre pulls), got {T!r}")
        if field != "gate":
            # the kernels read the field by name; another gate would need its own pair
            raise GraphError(f"GatedTension: field must be 'gate', got {field!r}")
        self.field = field
        self.src_reads = (field,)
        self.dst_reads = (field,)

    def check(self, src, dst, graph):
        for ref in (src, dst):
            for name in ("x", "f", self.field):
                if name not in ref.set.fields:
                    raise GraphError(f"GatedTension: node set {ref.label!r} ({ref.set.kind.name}) has no field "
                                     f"{name!r}; the fibre joins gated particles")

    def params(self):
        return (self.T,)

    def param_dict(self):
        return {"T": self.T}

    def describe(self):
        return f"gated_tension(T={self.T:g} N, gate={self.field})"


__all__ = ["GatedTension"]
