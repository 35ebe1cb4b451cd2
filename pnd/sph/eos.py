"""Tait equation of state (paper Eq. 1, with the misprinted c0 read as c0^2).

    P = B [(rho / rho0)^gamma - 1],   B = c0^2 rho0 / gamma,   gamma = 7      (Pa)

so that the sound speed at ``rho0`` is ``c0``: dP/drho = c0^2 (rho/rho0)^(gamma-1).
Written as a self edge that sets the pressure field ``p`` before the force
pass reads it (the order follows from reads/writes).  Measured on 15,625
particles (3D, Lucy, h = 1.5 dx) this pass costs under 1 % of the fused force
pass, and it makes ``p`` a visible field that the wall extrapolation reads.
"""
from __future__ import annotations


from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, positive
from pnd.sph._common import PRESSURE, need_density


@njit(inline="always")
def tait(rho, rho0, B):
    """Tait pressure (Pa) of density ``rho`` (kg/m^3), gamma = 7."""
    x = rho / rho0
    x2 = x * x
    return B * (x2 * x2 * x2 * x - 1.0)


@njit(inline="always")
def tait_inverse(p, rho0, B):
    """Density (kg/m^3) of Tait pressure ``p`` (Pa); the base is clipped at 1e-6 under extreme tension."""
    base = p / B + 1.0
    if base < 1e-6:
        base = 1e-6
    return rho0 * base ** (1.0 / 7.0)


@njit(inline="always")
@by_name(dst=("rho",), acc=("p",), p=("rho0", "B"))
def _tait_node(i, e, dst, ef, p, acc, L, per):
    acc.p[i] = tait(dst.rho[i], p.rho0, p.B)


class TaitEOS(EdgeKind):
    """Sets ``p = B [(rho/rho0)^7 - 1]`` with ``B = c0^2 rho0 / 7`` on a fluid set.

    Parameters
    ----------
    rho0 : float
        Reference density (kg/m^3).
    c0 : float
        Reference sound speed (m/s).
    """

    name = "tait"
    connectivity = "self"
    dst_reads = ("rho",)
    sets = ("p",)
    dst_new = (PRESSURE,)
    node = _tait_node
    gamma = 7.0

    def __init__(self, rho0, c0):
        self.rho0 = positive("TaitEOS", "rho0", rho0, "kg/m^3")
        self.c0 = positive("TaitEOS", "c0", c0, "m/s")
        self.B = self.c0 ** 2 * self.rho0 / self.gamma

    def check(self, src, dst, graph):
        need_density("TaitEOS", [dst], "equation-of-state")

    def params(self):
        return (self.rho0, self.B)

    def limits(self, edgeset, ctx):
        """Acoustic CFL ``dt <= 0.25 s / (c0 + v_max)`` with ``s = h/2`` (s), h the smallest cutoff on the set."""
        from pnd.limits import SAFETY, Limit

        from pnd.sph._common import SPHKind

        ns = edgeset.dst.set
        # the SPH support radius sets the acoustic limit, not a shorter contact range (e.g. a repulsion)
        cuts = [es.law.cutoff for es in ctx.graph.edges.values()
                if isinstance(es.law, SPHKind) and ns in (es.src.set, es.dst.set)]
        h = min(cuts) if cuts else ctx.length_scale(ns)
        if h is None:
            return []
        v = ctx.v_max(ns)
        dt = SAFETY["acoustic"] * 0.5 * h / (self.c0 + v)
        return [Limit("acoustic", dt, ns.name, f"h = {h:.4g} m, c0 = {self.c0:.4g} m/s, v_max = {v:.4g} m/s, "
                                             f"0.25 (h/2)/(c0 + v_max)")]

    def param_dict(self):
        return {"rho0": self.rho0, "c0": self.c0, "B": self.B}

    def pressure(self, rho):
        """Pressure (Pa) of density ``rho`` (numpy)."""
        return self.B * ((rho / self.rho0) ** 7 - 1.0)

    def density(self, p):
        """Density (kg/m^3) of pressure ``p`` (numpy)."""
        return self.rho0 * (p / self.B + 1.0) ** (1.0 / 7.0)

