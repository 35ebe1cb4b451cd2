"""Kelvin-Voigt damping of the membrane bonds: a dashpot beside every Hookean spring.

    f_i += -c ((v_i - v_j) . r_hat) r_hat          (N), r_hat = (x_i - x_j) / r

It dissipates only relative motion along a bond (rigid motions are free;
momentum is conserved).  Why the flagship needs it: a contracted 3D ring has
its around-bonds compressed by up to 60 %; when the gate switches off they
release that energy and, undamped (the paper's membrane has only the fluid's
viscosity to stop it), the ring overshoots to 1.4 x its rest radius, the
stretched bonds open gaps wider than the repulsion range, and fluid escapes.
A real intestinal wall is viscoelastic; ``c`` is chosen near critical
damping of the ring's breathing mode (see ``docs/paper-parameters.md``).
"""
from __future__ import annotations


from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, positive


@njit(inline="always")
@by_name(p=("c",))
def _dash_scale(vd, vs, i, j, d, r, p):
    """``-c ((v_i - v_j) . d) / r^2`` (N/m): times the separation ``d``, the force on end ``i``."""
    vr = 0.0
    for c in range(len(d)):
        vr += (vd[i, c] - vs[j, c]) * d[c]
    return -p.c * vr / (r * r)


@njit(inline="always")
@by_name(src=("v",), dst=("v",), acc=("f",))
def _dash_pair(i, j, e, d, r, src, dst, ef, p, acc):
    if r > 0.0:
        s = _dash_scale(dst.v, src.v, i, j, d, r, p)
        f = acc.f
        for c in range(len(d)):
            f[i, c] += s * d[c]


@njit(inline="always")
@by_name(dst=("v",), acc=("f",))
def _dash_newton(i, j, e, d, r, src, dst, ef, p, acc):
    # one set with itself, each bond once: the same force along the bond, opposite on the other end
    if r > 0.0:
        s = _dash_scale(dst.v, dst.v, i, j, d, r, p)
        f = acc.f
        for c in range(len(d)):
            f[i, c] += s * d[c]
            f[j, c] -= s * d[c]


class BondDamping(EdgeKind):
    """Dashpot ``c`` (N s/m) along each bond of a bond list (bonds connectivity)."""

    name = "bond_damping"
    connectivity = "bonds"
    src_reads = ("v",)
    dst_reads = ("v",)
    writes = ("f",)
    pair = _dash_pair
    pair_newton = _dash_newton

    def __init__(self, c):
        self.c = positive("BondDamping", "c", c, "N s/m")

    def params(self):
        return (self.c,)

    def param_dict(self):
        return {"c": self.c}
