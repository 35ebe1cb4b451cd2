"""No-slip on a membrane *surface*: the wall shear stress on the fluid particles next to it.

For every fluid particle ``i`` that :mod:`pnd.edges.surface` found within ``r0`` of the membrane's
surface (distance ``s``, unit normal ``n``, nearest point ``q`` with barycentric weights ``w_k`` on
the facet's vertices ``k``), the wall's velocity at ``q`` is ``v_q = sum_k w_k v_k`` and the fluid's
tangential slip ``u_t = (v_i - v_q) - ((v_i - v_q) . n) n``.  The particle feels the shear stress of
a no-slip wall at distance ``s`` over the area it presents to the wall:

    F_i = -mu A_i u_t / max(s, s_min)          (N),   A_i = (m_i / rho0)^((d - 1) / d)   (m^2, m in 2D)

and the facet's vertices the reaction ``-w_k F_i``, so linear momentum is conserved exactly; the
normal part of the relative velocity is left to the push (it is not friction).

Why not :class:`pnd.sph.SolidViscosity` (an SPH viscous exchange with every membrane particle within
``h``): that treats each membrane particle as a fluid particle of its mass, so the friction grows with
the membrane's mass and with how many membrane particles lie within ``h``.  In a tube contracted to a
radius below ``h`` every fluid particle of the core is within ``h`` of the whole ring, and the core is
held as if by a porous plug (measured in ``docs/flagship.md``: the squeeze study).  Here only the
particles the surface touches feel the wall, with a stress set by ``mu`` and their distance to it.

``connect_surface(..., rc=..., friction=dict(mu=..., rho0=...))`` connects it with the surface, as two more
edge sets, ordered by what they read and write:

* :class:`SurfaceWallVelocity` (radius, membrane -> fluid): ``<tag>_vw`` (m/s), the velocity of ``q``;
* :class:`SurfaceFriction` (self, fluid): adds ``F_i`` to ``f`` and keeps it in ``<tag>_ff`` (N);

and the surface's reaction pass (:class:`pnd.edges.surface.SurfaceReaction` with ``friction=True``) hands
``-w_k F_i`` to the vertices together with the push's reaction.  The radius passes use the surface's cutoff
``rc + reach``: every vertex of the facet nearest a fluid particle lies within it (the nearest point is within
``rc``, the vertex within an edge of it).
"""
from __future__ import annotations

from pnd.edges.base import EdgeKind, positive
from pnd.edges.layout import by_name
from pnd.errors import GraphError
from pnd.field import Field
from pnd.jit import njit


def _fields(tag):
    return (
        Field(f"{tag}_vw", ("dim",), role="accum", unit="m/s", doc="velocity of the nearest surface point"),
        Field(f"{tag}_ff", ("dim",), role="accum", unit="N", doc="the surface's friction force on the particle"),
    )


@njit(inline="always")
@by_name(src=("v",), dst=("close", "tri", "w"), acc=("vw",))
def _wall_velocity_pair(i, j, e, d, r, src, dst, ef, p, acc):
    if dst.close[i] > 0.0:
        tri, wt, vw, v = dst.tri, dst.w, acc.vw, src.v
        for k in range(tri.shape[1]):
            if tri[i, k] == j:
                for c in range(vw.shape[1]):
                    vw[i, c] += wt[i, k] * v[j, c]


FRICTION_P = ("mu", "r0", "rho0", "s_min", "area_exp")
"""C mu (Pa s), r0 (m), rho0 (kg/m^3), s_min (m), (d - 1) / d."""


@njit(inline="always")
@by_name(dst=("v", "m", "close", "n", "vw"), acc=("f", "ff"), p=FRICTION_P)
def _friction_node(i, e, dst, ef, p, acc, L, per):
    cl = dst.close[i]
    if cl > 0.0:
        v, vw, n = dst.v, dst.vw, dst.n
        D = v.shape[1]
        un = 0.0
        for c in range(D):
            un += (v[i, c] - vw[i, c]) * n[i, c]
        s = max(p.r0 - cl, p.s_min)
        coef = -p.mu * (dst.m[i] / p.rho0) ** p.area_exp / s
        f, ff = acc.f, acc.ff
        for c in range(D):
            F = coef * (v[i, c] - vw[i, c] - un * n[i, c])
            f[i, c] += F
            ff[i, c] += F


def _tag(kind, tag):
    if not isinstance(tag, str) or not tag.isidentifier():
        raise GraphError(f"{kind}: tag must be an identifier (it names the fields), got {tag!r}")
    return tag


class SurfaceWallVelocity(EdgeKind):
    """The velocity (m/s) of every fluid particle's nearest surface point (radius, membrane -> fluid)."""

    name = "surface_wall_velocity"
    connectivity = "radius"
    symmetric = False
    src_reads = ("v",)
    pair = staticmethod(_wall_velocity_pair)

    def __init__(self, r0, reach, tag="surface"):
        self.r0 = positive("SurfaceWallVelocity", "r0", r0, "m")
        self.reach = positive("SurfaceWallVelocity", "reach", reach, "m")
        t = self.tag = _tag("SurfaceWallVelocity", tag)
        self.dst_reads = (f"{t}_close", f"{t}_tri", f"{t}_w")
        self.writes = (f"{t}_vw",)
        self.dst_new = _fields(t)[:1]

    @property
    def cutoff(self) -> float:
        return self.r0 + self.reach

    def check(self, src, dst, graph):
        if self.dst_reads[0] not in dst.set.fields:
            raise GraphError(f"SurfaceWallVelocity: fluid {dst.label!r} has no {self.dst_reads[0]!r}; connect the "
                             f"surface first (pnd.edges.surface.connect_surface with rel={self.tag!r})")
        if "v" not in src.set.fields:
            raise GraphError(f"SurfaceWallVelocity: membrane {src.label!r} has no velocity 'v'")

    def param_dict(self):
        return {"r0": self.r0, "reach": self.reach}


class SurfaceFriction(EdgeKind):
    """The no-slip wall stress ``-mu A u_t / s`` (N) on every fluid particle within ``r0`` of the surface
    (``r0``: the surface's contact range ``rc``).

    Parameters
    ----------
    mu : float
        Dynamic viscosity (Pa s) of the fluid.
    r0 : float
        The surface's contact range (m), as given to ``connect_surface``.
    rho0 : float
        Rest density (kg/m^3): a particle's area is ``(m / rho0)^((d-1)/d)``.
    s_min : float or None
        Smallest distance (m) in the stress (default ``0.1 r0``): a particle pressed onto the surface
        is not given an unbounded friction.
    """

    name = "surface_friction"
    connectivity = "self"

    def __init__(self, mu, r0, rho0, s_min=None, tag="surface", scale=1.0):
        self.mu = positive("SurfaceFriction", "mu", mu, "Pa s", allow_zero=True)
        self.scale = positive("SurfaceFriction", "scale", scale, "(dimensionless)")
        self.r0 = positive("SurfaceFriction", "r0", r0, "m")
        self.rho0 = positive("SurfaceFriction", "rho0", rho0, "kg/m^3")
        self.s_min = 0.1 * self.r0 if s_min is None else positive("SurfaceFriction", "s_min", s_min, "m")
        t = self.tag = _tag("SurfaceFriction", tag)
        self.dst_reads = ("v", "m", f"{t}_close", f"{t}_n", f"{t}_vw")
        self.writes = ("f", f"{t}_ff")
        self.dst_new = _fields(t)[1:]
        self._dim = None

    node = staticmethod(_friction_node)

    def check(self, src, dst, graph):
        missing = [f for f in self.dst_reads if f not in dst.set.fields and f != f"{self.tag}_vw"]
        if missing:
            raise GraphError(f"SurfaceFriction: fluid {dst.label!r} has no {missing[0]!r}; connect it with the surface: "
                             f"connect_surface(..., rel={self.tag!r}, friction=dict(mu=..., rho0=...))")
        self._dim = graph.dim

    def params(self):
        if self._dim is None:
            raise GraphError("SurfaceFriction: parameters are known once it is connected to a graph")
        return (self.scale * self.mu, self.r0, self.rho0, self.s_min, (self._dim - 1) / self._dim)

    def param_dict(self):
        return {"mu": self.mu, "r0": self.r0, "s_min": self.s_min, "scale": self.scale}


__all__ = ["SurfaceFriction", "SurfaceWallVelocity"]
