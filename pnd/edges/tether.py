"""A spring tying each particle to its initial position (paper: k')."""
from __future__ import annotations

import numpy as np

from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, positive
from pnd.field import Field
from pnd.periodic import min_image

ANCHOR = Field("x0", ("dim",), role="param", unit="m", doc="tether anchor (the position when the tether was connected)")


@njit(inline="always")
@by_name(dst=("x", "x0"), acc=("f",), p=("k",))
def _tether_node(i, e, dst, ef, p, acc, L, per):
    x, x0 = dst.x, dst.x0
    f = acc.f
    for c in range(x.shape[1]):
        f[i, c] -= p.k * min_image(x[i, c] - x0[i, c], L[c], per[c])


@njit(inline="always")
@by_name(dst=("x", "x0"), acc=("u",), p=("k",))
def _tether_energy(i, e, dst, ef, p, acc, L, per):
    x, x0 = dst.x, dst.x0
    s = 0.0
    for c in range(x.shape[1]):
        d = min_image(x[i, c] - x0[i, c], L[c], per[c])
        s += d * d
    acc.u[i] += 0.5 * p.k * s


class Tether(EdgeKind):
    """``F = -k (x - x0)`` towards the anchor ``x0`` (m), set to the position at connect time.

    Parameters
    ----------
    k : float
        Tether stiffness (N/m); the paper's k' = 5e-4 N/m.
    """

    name = "tether"
    connectivity = "self"
    dst_reads = ("x", "x0")
    writes = ("f",)
    dst_new = (ANCHOR,)
    node = _tether_node
    energy_node = _tether_energy

    def __init__(self, k: float) -> None:
        self.k = positive("Tether", "k", k, "N/m")

    def attach(self, edgeset):
        ns = edgeset.dst.set
        idx = edgeset.dst.index
        if idx is None:
            ns.fields["x0"][...] = ns.fields["x"]
        else:
            ns.fields["x0"][idx] = ns.fields["x"][idx]

    def params(self):
        return (self.k,)

    def stiffness(self, edgeset):
        ns = edgeset.dst.set
        row = np.zeros(ns.n)
        idx = slice(None) if edgeset.dst.index is None else edgeset.dst.index
        row[idx] = self.k / ns.fields["m"][idx]
        return [(ns, row)]

    def param_dict(self):
        return {"k": self.k}
