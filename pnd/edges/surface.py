"""Fluid held by a membrane *surface*: the Eq. 4 push on the distance to the nearest facet.

The paper's fluid-solid repulsion (Eq. 4, :class:`pnd.edges.repulsion.Repulsion`)
acts between particles.  A membrane of single particles 6 mm apart is then a
sieve: in the plane of the membrane, halfway between its particles, every
pair force lies in the plane and the push across it is zero; the bounded
Eq. 4 force also falls to zero as a fluid particle closes in on a membrane
particle (the "pinch").  Two walls closing on the fluid press particles
through both kinds of hole, and a contracted section's stretched lattice
opens holes of a centimetre.

Here the membrane is the surface its lattice spans: segments between bonded
wall particles (2D), the lattice's triangles (3D)
(:func:`pnd.topology.facets.surface_facets`).  Each fluid particle ``i``
feels one push, from the nearest point ``q`` of the whole surface, at the
distance ``s = |x_i - q|`` (m):

    F(s) = (A pi / r0) sin(pi s / r0)        r0/2 <= s < r0   (Eq. 4, N)
    F(s) = (A pi / r0) (r0 / 2) / s          s < r0/2         (monotone core)
    U(s) = A [1 + cos(pi s / r0)]  resp.  A + (A pi / 2) ln(r0 / (2 s))     (J)

along ``(x_i - q) / s``: outside ``r0/2`` the paper's law with its ``A`` and
``r0``, inside it a core that keeps rising instead of falling back to zero,
so no pressure can press a particle through.  The reaction ``-F`` goes to the
facet's vertices with the barycentric weights of ``q`` (they sum to one and
average to ``q``): linear and angular momentum are conserved exactly.

Three edge sets do it, each an ordinary kind (:func:`connect_surface`
connects all three), so that the scheduler orders them from what they read
and write:

* :class:`SurfaceContact` (radius, membrane -> fluid): for every membrane
  particle near a fluid particle, the facets it owns (each facet has one
  owner, its first vertex); keeps the nearest (``<rel>_close = r0 - s``, the
  facet's vertices, weights and the unit normal) on the fluid;
* :class:`SurfacePush` (self, fluid): adds ``F(s)`` to the fluid's ``f``;
* :class:`SurfaceReaction` (radius, fluid -> membrane): every membrane
  particle gathers ``-w F`` from the fluid particles whose nearest facet it is
  a vertex of.

``connect_surface(..., rc=...)`` widens the contact's search alone to ``rc >= r0`` (m): the nearest facet is
then recorded (``<rel>_close = rc - s``) for every particle within ``rc``, which
:mod:`pnd.edges.surface_friction` reads, while the push and its reaction still act within ``r0``.

Both radius passes share one neighbour list of cutoff ``rc + reach``:
``reach`` (m) bounds the distance from a facet's owner to its other vertices
(default ``REACH`` = 1.25 times the longest facet edge at connect time, room
for the stretch of a contraction).  An owner whose facet outgrows ``reach`` could miss a
fluid particle near the far corner; :class:`SurfaceContact` counts every such
meeting in the fluid's ``<rel>_over`` (never reset by pnd), so a scene can
check that it stays zero.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, positive
from pnd.errors import GraphError
from pnd.field import Field
from pnd.periodic import min_image, min_image_np

REACH = 1.25
"""Default ``reach`` in units of the longest facet edge at connect time: room for a quarter of stretch
(the search's cost grows with the cube of ``r0 + reach``: at twice the edge the laptop tube's two
surface passes took 4.0 of its 7.5 ms per tick)."""


def _fields(tag):
    """The fluid-side fields of one surface, named ``<tag>_close`` etc. (one set per surface)."""
    return (
        Field(f"{tag}_close", (), role="accum", unit="m", doc="r0 minus the distance to the nearest facet (0: none within r0)"),
        Field(f"{tag}_over", (), role="state", unit="1", doc="facets met whose owner-to-vertex distance exceeded reach"),
        Field(f"{tag}_tri", ("dim",), dtype=np.int64, default=-1, role="state", doc="vertices of the nearest facet"),
        Field(f"{tag}_w", ("dim",), role="state", doc="barycentric weights of the nearest point on that facet"),
        Field(f"{tag}_n", ("dim",), role="state", doc="unit vector from the nearest surface point to the particle"),
    )


def _tag(kind, tag):
    if not isinstance(tag, str) or not tag.isidentifier():
        raise GraphError(f"{kind}: tag must be an identifier (it names the fields), got {tag!r}")
    return tag


@njit(inline="always")
def push(s, A, r0):
    """``F(s)`` (N) at distance ``s`` (m) from the surface, for ``s < r0`` (see the module docstring)."""
    q = s / r0
    if q >= 0.5:
        return A * math.pi / r0 * math.sin(math.pi * q)
    return A * math.pi / r0 * 0.5 / max(q, 1e-3)


@njit(inline="always")
def potential(s, A, r0):
    """``U(s)`` (J), the integral of :func:`push` from ``s`` to ``r0`` (the core floored as in ``push``)."""
    if s >= r0:
        return 0.0
    q = s / r0
    if q >= 0.5:
        return A * (1.0 + math.cos(math.pi * q))
    u = A + 0.5 * A * math.pi * math.log(0.5 / max(q, 1e-3))
    if q < 1e-3:  # the floored core pushes with a constant force
        u += A * math.pi * 0.5 / 1e-3 * (1e-3 - q)
    return u


@njit(inline="always")
def closest_on_segment(px, py, bx, by):
    """Nearest point of the segment ``0 -> b`` to ``p``: ``(qx, qy, w0, w1)`` with barycentric weights."""
    bb = bx * bx + by * by
    t = 0.0
    if bb > 0.0:
        t = (px * bx + py * by) / bb
        t = min(1.0, max(0.0, t))
    return t * bx, t * by, 1.0 - t, t


@njit(inline="always")
def closest_on_triangle(px, py, pz, bx, by, bz, cx, cy, cz):
    """Nearest point of the triangle ``(0, b, c)`` to ``p`` and its barycentric weights ``(u, v, w)``.

    The region tests of Ericson, *Real-Time Collision Detection* (2005), 5.1.5,
    with the first vertex at the origin.  Returns ``(qx, qy, qz, u, v, w)``.
    """
    d1 = bx * px + by * py + bz * pz
    d2 = cx * px + cy * py + cz * pz
    if d1 <= 0.0 and d2 <= 0.0:
        return 0.0, 0.0, 0.0, 1.0, 0.0, 0.0
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = bx * bpx + by * bpy + bz * bpz
    d4 = cx * bpx + cy * bpy + cz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz, 0.0, 1.0, 0.0
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return v * bx, v * by, v * bz, 1.0 - v, v, 0.0
    cpx, cpy, cpz = px - cx, py - cy, pz - cz
    d5 = bx * cpx + by * cpy + bz * cpz
    d6 = cx * cpx + cy * cpy + cz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz, 0.0, 0.0, 1.0
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return w * cx, w * cy, w * cz, 1.0 - w, 0.0, w
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz), 0.0, 1.0 - w, w
    den = va + vb + vc
    if den <= 0.0:  # a degenerate (flat) triangle: its first vertex
        return 0.0, 0.0, 0.0, 1.0, 0.0, 0.0
    v = vb / den
    w = vc / den
    return bx * v + cx * w, by * v + cy * w, bz * v + cz * w, 1.0 - v - w, v, w


CONTACT_SRC, CONTACT_ACC = ("x", "own"), ("close", "over", "tri", "w", "n")
CONTACT_P = ("r0", "reach2", "L0", "L1", "L2", "per0", "per1", "per2")
"""What :class:`SurfaceContact`'s pair reads (membrane positions and owned facets), writes (the
fluid's nearest-surface fields) and its parameters (r0 (m), reach^2 (m^2), box lengths (m), periodic
flags; in 2D the last of each is absent)."""
CONTACT_P_2D = ("r0", "reach2", "L0", "L1", "per0", "per1")


@functools.cache
def _contact_pair(dim):
    if dim == 2:
        @njit(inline="always")
        @by_name(src=CONTACT_SRC, acc=CONTACT_ACC, p=CONTACT_P_2D)
        def pair(i, j, e, d, r, src, dst, ef, p, acc):
            xm, own = src.x, src.own
            close, over, tri, wt, nrm = acc.close, acc.over, acc.tri, acc.w, acc.n
            r0, reach2 = p.r0, p.reach2
            for t in range(own.shape[1]):
                k = own[j, t, 0]
                if k < 0:
                    break
                bx = min_image(xm[k, 0] - xm[j, 0], p.L0, p.per0)
                by = min_image(xm[k, 1] - xm[j, 1], p.L1, p.per1)
                if bx * bx + by * by > reach2:
                    over[i] += 1.0
                qx, qy, w0, w1 = closest_on_segment(d[0], d[1], bx, by)
                vx, vy = d[0] - qx, d[1] - qy
                s = math.sqrt(vx * vx + vy * vy)
                if s < r0 and r0 - s > close[i]:
                    close[i] = r0 - s
                    tri[i, 0], tri[i, 1] = j, k
                    wt[i, 0], wt[i, 1] = w0, w1
                    if s > 0.0:
                        nrm[i, 0], nrm[i, 1] = vx / s, vy / s
                    else:  # on the segment: its normal, either side
                        nb = math.sqrt(bx * bx + by * by)
                        nrm[i, 0], nrm[i, 1] = -by / nb, bx / nb
        return pair

    @njit(inline="always")
    @by_name(src=CONTACT_SRC, acc=CONTACT_ACC, p=CONTACT_P)
    def pair(i, j, e, d, r, src, dst, ef, p, acc):
        xm, own = src.x, src.own
        close, over, tri, wt, nrm = acc.close, acc.over, acc.tri, acc.w, acc.n
        r0, reach2 = p.r0, p.reach2
        for t in range(own.shape[1]):
            k = own[j, t, 0]
            if k < 0:
                break
            m = own[j, t, 1]
            bx = min_image(xm[k, 0] - xm[j, 0], p.L0, p.per0)
            by = min_image(xm[k, 1] - xm[j, 1], p.L1, p.per1)
            bz = min_image(xm[k, 2] - xm[j, 2], p.L2, p.per2)
            cx = min_image(xm[m, 0] - xm[j, 0], p.L0, p.per0)
            cy = min_image(xm[m, 1] - xm[j, 1], p.L1, p.per1)
            cz = min_image(xm[m, 2] - xm[j, 2], p.L2, p.per2)
            if bx * bx + by * by + bz * bz > reach2 or cx * cx + cy * cy + cz * cz > reach2:
                over[i] += 1.0
            # the plane first: most candidates are farther than r0 from it
            nx = by * cz - bz * cy
            ny = bz * cx - bx * cz
            nz = bx * cy - by * cx
            nn = nx * nx + ny * ny + nz * nz
            h = d[0] * nx + d[1] * ny + d[2] * nz
            if h * h >= (r0 * r0) * nn and nn > 0.0:
                continue
            qx, qy, qz, u, v, w = closest_on_triangle(d[0], d[1], d[2], bx, by, bz, cx, cy, cz)
            vx, vy, vz = d[0] - qx, d[1] - qy, d[2] - qz
            s = math.sqrt(vx * vx + vy * vy + vz * vz)
            if s < r0 and r0 - s > close[i]:
                close[i] = r0 - s
                tri[i, 0], tri[i, 1], tri[i, 2] = j, k, m
                wt[i, 0], wt[i, 1], wt[i, 2] = u, v, w
                if s > 0.0:
                    nrm[i, 0], nrm[i, 1], nrm[i, 2] = vx / s, vy / s, vz / s
                else:  # in the facet: its normal, either side
                    ln = math.sqrt(nn)
                    nrm[i, 0], nrm[i, 1], nrm[i, 2] = nx / ln, ny / ln, nz / ln
    return pair


PUSH = ("A", "r0", "rc")
"""The push's parameters: A (J) and r0 (m) of Eq. 4, and the contact's range rc >= r0 (m): the contact
records ``rc - s`` for every particle within ``rc``, the push acts within ``r0``."""


@njit(inline="always")
@by_name(dst=("close", "n"), acc=("f",), p=PUSH)
def _push_node(i, e, dst, ef, p, acc, L, per):
    cl = dst.close[i]
    if cl > 0.0:
        s = p.rc - cl
        if s < p.r0:
            F = push(s, p.A, p.r0)
            n = dst.n
            f = acc.f
            for c in range(f.shape[1]):
                f[i, c] += F * n[i, c]


@njit(inline="always")
@by_name(dst=("close", "n"), acc=("u",), p=PUSH)
def _push_energy(i, e, dst, ef, p, acc, L, per):
    cl = dst.close[i]
    if cl > 0.0:
        acc.u[i] += potential(p.rc - cl, p.A, p.r0)


@njit(inline="always")
@by_name(src=("close", "tri", "w", "n"), acc=("f",), p=PUSH)
def _reaction_pair(i, j, e, d, r, src, dst, ef, p, acc):
    cl = src.close[j]
    if cl > 0.0 and p.rc - cl < p.r0:
        tri, wt, n = src.tri, src.w, src.n
        f = acc.f
        for k in range(tri.shape[1]):
            if tri[j, k] == i:
                F = push(p.rc - cl, p.A, p.r0) * wt[j, k]
                for c in range(f.shape[1]):
                    f[i, c] -= F * n[j, c]


@njit(inline="always")
@by_name(src=("close", "tri", "w", "n", "ff"), acc=("f",), p=PUSH)
def _reaction_friction_pair(i, j, e, d, r, src, dst, ef, p, acc):
    # the push's reaction within r0 and the surface friction's (pnd.edges.surface_friction) within rc, one pass
    cl = src.close[j]
    if cl > 0.0:
        tri, wt = src.tri, src.w
        f = acc.f
        for k in range(tri.shape[1]):
            if tri[j, k] == i:
                F = push(p.rc - cl, p.A, p.r0) * wt[j, k] if p.rc - cl < p.r0 else 0.0
                n, ff = src.n, src.ff
                for c in range(f.shape[1]):
                    f[i, c] -= F * n[j, c] + wt[j, k] * ff[j, c]


def _range(kind, r0, rc):
    """The contact range (m): ``r0`` when None, else at least ``r0``."""
    if rc is None:
        return r0
    rc = positive(kind, "rc", rc, "m")
    if rc < r0:
        raise GraphError(f"{kind}: the contact range rc ({rc:g} m) must be at least the push's r0 ({r0:g} m)")
    return rc


def _reach(kind, value):
    return None if value is None else positive(kind, "reach", value, "m")


class SurfaceContact(EdgeKind):
    """Finds, for every fluid particle, the nearest facet of a membrane surface within ``r0`` (m).

    Radius edge membrane -> fluid, cutoff ``r0 + reach`` (m).  The membrane
    needs ``<tag>_own`` (its owned facets, written by :func:`connect_surface`).
    Writes on the fluid ``<tag>_close`` (m), ``<tag>_tri``, ``<tag>_w``,
    ``<tag>_n`` and counts ``<tag>_over``.  See the module docstring.
    """

    name = "surface_contact"
    connectivity = "radius"
    symmetric = False

    def __init__(self, r0, reach, tag="surf"):
        self.r0 = positive("SurfaceContact", "r0", r0, "m")
        self.reach = positive("SurfaceContact", "reach", reach, "m")
        self.tag = t = _tag("SurfaceContact", tag)
        self.src_reads = ("x", f"{t}_own")
        self.writes = (f"{t}_close",)
        self.sets = (f"{t}_over", f"{t}_tri", f"{t}_w", f"{t}_n")
        self.dst_new = _fields(t)
        self._dim = None  # the pair function depends on the graph's dimension, the same for all its edge sets

    @property
    def cutoff(self) -> float:
        return self.r0 + self.reach

    def check(self, src, dst, graph):
        if graph.dim not in (2, 3):
            raise GraphError(f"SurfaceContact: surfaces are segments (2D) or triangles (3D); the scene is {graph.dim}-D")
        if f"{self.tag}_own" not in src.set.fields:
            raise GraphError(f"SurfaceContact: membrane {src.label!r} has no facets ({self.tag + '_own'!r}); "
                             "connect it with pnd.edges.surface.connect_surface")
        if src.set is dst.set:
            raise GraphError("SurfaceContact: the source is the membrane, the destination the fluid; got one set")
        if self._dim is not None and self._dim != graph.dim:
            raise GraphError(f"SurfaceContact: this instance is bound to a {self._dim}-D scene; make a new one for {graph.dim}-D")
        self._dim = graph.dim
        self.pair = _contact_pair(graph.dim)

    def params(self):
        raise GraphError("SurfaceContact: its parameters include the box of its edge set; use edge_params(edgeset)")

    def edge_params(self, edgeset):
        """``(r0 (m), reach^2 (m^2), box lengths (m)..., periodic flags...)``: the box is the edge set's graph's."""
        box = edgeset.graph_box
        return ((self.r0, self.reach ** 2) + tuple(float(v) for v in box.length)
                + tuple(float(v) for v in box.periodic_mask))

    def param_dict(self):
        return {"r0": self.r0, "reach": self.reach}


class SurfacePush(EdgeKind):
    """The push ``F(s)`` (N) on every fluid particle from its nearest facet (self edge on the fluid).

    Parameters: ``A`` (J) and ``r0`` (m) as in Eq. 4.
    """

    name = "surface_push"
    connectivity = "self"
    writes = ("f",)
    node = staticmethod(_push_node)
    energy_node = staticmethod(_push_energy)

    def __init__(self, A, r0, tag="surf", rc=None):
        self.A = positive("SurfacePush", "A", A, "J", allow_zero=True)
        self.r0 = positive("SurfacePush", "r0", r0, "m")
        self.rc = _range("SurfacePush", self.r0, rc)
        self.tag = t = _tag("SurfacePush", tag)
        self.dst_reads = (f"{t}_close", f"{t}_n")

    def check(self, src, dst, graph):
        if self.dst_reads[0] not in dst.set.fields:
            raise GraphError(f"SurfacePush: {dst.label!r} has no {self.dst_reads[0]!r}; connect SurfaceContact first")

    def params(self):
        return (self.A, self.r0, self.rc)

    def param_dict(self):
        return {"A": self.A, "r0": self.r0}


class SurfaceReaction(EdgeKind):
    """The reaction ``-w F`` (N) on the vertices of every fluid particle's nearest facet.

    Radius edge fluid -> membrane, cutoff ``r0 + reach`` (m) like :class:`SurfaceContact`.
    """

    name = "surface_reaction"
    connectivity = "radius"
    symmetric = False
    writes = ("f",)
    pair = staticmethod(_reaction_pair)

    def __init__(self, A, r0, reach, tag="surf", rc=None, friction=False):
        self.A = positive("SurfaceReaction", "A", A, "J", allow_zero=True)
        self.r0 = positive("SurfaceReaction", "r0", r0, "m")
        self.rc = _range("SurfaceReaction", self.r0, rc)
        self.reach = positive("SurfaceReaction", "reach", reach, "m")
        self.tag = t = _tag("SurfaceReaction", tag)
        self.src_reads = (f"{t}_close", f"{t}_tri", f"{t}_w", f"{t}_n")
        self.friction = bool(friction)
        if self.friction:  # also hand on the surface friction's reaction (its force is in <tag>_ff)
            self.src_reads += (f"{t}_ff",)
            self.pair = _reaction_friction_pair

    @property
    def cutoff(self) -> float:
        return self.rc + self.reach

    def check(self, src, dst, graph):
        if self.src_reads[0] not in src.set.fields:
            raise GraphError(f"SurfaceReaction: {src.label!r} has no {self.src_reads[0]!r}; connect SurfaceContact first")

    def params(self):
        return (self.A, self.r0, self.rc)

    def param_dict(self):
        return {"A": self.A, "r0": self.r0}


def connect_surface(graph, fluid, membrane, facets, A, r0, reach=None, rel="surface", rc=None,
                    friction: dict | None = None) -> dict:
    """Hold ``fluid`` inside the surface of ``membrane``'s ``facets``; returns the three edge sets.

    Parameters
    ----------
    graph : pnd.Graph
    fluid, membrane : node sets (or names); both need ``x`` and ``f``.
    facets : (n_facets, dim) int array
        Membrane particle indices of each facet (segments in 2D, triangles in
        3D), e.g. :func:`pnd.topology.facets.surface_facets` of its bonds.
    A : float
        Energy prefactor of Eq. 4 (J).
    r0 : float
        Range (m).
    reach : float or None
        Largest owner-to-vertex distance the search allows (m); default
        ``REACH`` (1.25) times the longest facet edge now.
    rel : str
        Names the edge sets (``<rel>_contact``, ...) and the fields
        (``<rel>_close``, ... on the fluid, ``<rel>_own`` on the membrane): one
        name per surface, so a fluid can meet several.
    rc : float or None
        Range of the contact search (m), at least ``r0`` (default ``r0``): the
        nearest facet is recorded for every particle within ``rc`` (what
        :mod:`pnd.edges.surface_friction` reads), the push acts within ``r0``.
    friction : dict or None
        The surface's no-slip friction on the fluid within ``rc``
        (:mod:`pnd.edges.surface_friction`): keyword arguments of
        :class:`~pnd.edges.surface_friction.SurfaceFriction` besides ``r0`` and
        ``tag`` (``mu`` (Pa s), ``rho0`` (kg/m^3), optional ``s_min`` (m),
        ``scale``). Its reaction travels with the push's, in one pass.
    """
    from pnd.topology.facets import owned_facets

    fl, mem = graph.ref(fluid), graph.ref(membrane)
    if fl.subset_name or mem.subset_name:
        raise GraphError("connect_surface: join whole node sets (the facets index the whole membrane)")
    ms = mem.set
    f = np.asarray(facets)
    if f.ndim != 2 or f.shape[1] != graph.dim or not np.issubdtype(f.dtype, np.integer):
        raise GraphError(f"connect_surface: facets must be an integer (n, {graph.dim}) array of membrane indices, "
                         f"got shape {f.shape} and dtype {f.dtype}")
    if f.size == 0 or f.min() < 0 or f.max() >= ms.n:
        raise GraphError(f"connect_surface: facet indices must lie in [0, {ms.n}) for membrane {mem.label!r}")
    if any(len(set(r)) < graph.dim for r in f.tolist()):
        raise GraphError("connect_surface: a facet repeats a vertex")
    x = ms.fields["x"]
    L, per = graph.box.length, graph.box.periodic_mask
    edge = 0.0
    for a in range(graph.dim):
        for b in range(a + 1, graph.dim):
            dv = x[f[:, a]] - x[f[:, b]]
            dv = min_image_np(dv, L, per)
            edge = max(edge, float(np.sqrt((dv ** 2).sum(1)).max()))
    reach = REACH * edge if reach is None else positive("connect_surface", "reach", reach, "m")
    r0 = positive("connect_surface", "r0", r0, "m")
    rc = _range("connect_surface", r0, rc)
    tag = _tag("connect_surface", rel)
    fric = None
    if friction is not None:  # built first: a bad parameter is refused before the graph changes
        from pnd.edges.surface_friction import SurfaceFriction, SurfaceWallVelocity

        if not isinstance(friction, dict):
            raise GraphError(f"connect_surface: friction must be a dict of SurfaceFriction's parameters, got {friction!r}")
        try:
            fric = (SurfaceWallVelocity(rc, reach, tag), SurfaceFriction(r0=rc, tag=tag, **friction))
        except TypeError as e:
            raise GraphError(f"connect_surface: friction: {e}") from None
    own = owned_facets(f, ms.n)
    if f"{tag}_own" in ms.fields or f"{tag}_close" in fl.set.fields:
        raise GraphError(f"connect_surface: a surface {tag!r} exists already on {mem.label!r} or {fl.label!r}; "
                         "give each surface its own rel")
    spec = Field(f"{tag}_own", own.shape[1:], dtype=np.int64, default=-1, role="param",
                 doc="other vertices of the surface facets this particle owns (-1: none)")
    before = set(graph.edges)
    ms.require(spec, own)
    try:
        out = {
            "contact": graph.connect(mem, f"{tag}_contact", fl, SurfaceContact(rc, reach, tag)),
            "push": graph.connect(fl, f"{tag}_push", fl, SurfacePush(A, r0, tag, rc=rc)),
        }
        if fric is not None:
            out["wall_velocity"] = graph.connect(mem, f"{tag}_wall_velocity", fl, fric[0])
            out["friction"] = graph.connect(fl, f"{tag}_friction", fl, fric[1])
        out["reaction"] = graph.connect(fl, f"{tag}_reaction", mem,
                                        SurfaceReaction(A, r0, reach, tag, rc=rc, friction=fric is not None))
    except BaseException:
        for key in set(graph.edges) - before:
            graph.edges.pop(key)
        for ns in (ms, fl.set):
            for name in [n for n in ns.fields if n.startswith(f"{tag}_")]:
                ns.fields.pop(name, None)
                ns.specs.pop(name, None)
        raise
    return out
