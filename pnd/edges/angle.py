"""Bending by angles: a cosine-squared potential on triplets of particles (LAMMPS ``angle_style cosine/squared``).

For each triplet ``(a, b, c)`` with ``theta`` the angle at ``b`` between ``b -> a`` and ``b -> c``::

    U = (k / 2) (cos theta - cos theta0)^2          (J; k in J)

with ``theta0`` the triplet's angle when the kind is connected (or given).  Unlike a Hooke spring
between second neighbours, it does not resist a uniform change of scale: a regular ring of ``n``
particles has the turning angle ``2 pi / n`` at every radius, so a ring contracting evenly keeps
``U = 0`` while a ring buckling into lobes pays for every change of angle.  (A Hooke spring
from ``i`` to ``i + 2`` pushes a ring contracted to a tenth of its radius outwards as hard as the
hoop bonds do.)

It is a ``"self"`` kind in gather form: every node adds the force of each triplet it belongs to
(as either end or as the vertex), so no two nodes write the same memory and the pass threads.
The triplets a node belongs to are kept on it, ``<rel>_tri`` (up to ``M`` triplets, -1 padded)
with their rest cosines ``<rel>_cos0``, set by :meth:`AngleBending.attach`.

The gradient, with ``u = x_a - x_b``, ``v = x_c - x_b`` and ``C = cos theta``::

    dC/dx_a = (v/|v| - C u/|u|) / |u|,   dC/dx_c = (u/|u| - C v/|v|) / |v|,   dC/dx_b = -(dC/dx_a + dC/dx_c)

and ``F_node = -k (C - C0) dC/dx_node`` (N).
"""
from __future__ import annotations

import math

import numpy as np

from pnd.edges.base import EdgeKind, positive
from pnd.edges.layout import by_name
from pnd.errors import GraphError
from pnd.field import Field
from pnd.jit import njit
from pnd.periodic import min_image, min_image_np


@njit(inline="always")
def _cos_grads(x, a, b, c, L, per):
    """cos of the angle at ``b`` of nodes ``(a, b, c)`` and its gradients with respect to ``x_a`` and
    ``x_c`` (1/m), as scalars padded to 3 components (2D: the third is 0)."""
    D = x.shape[1]
    u0 = min_image(x[a, 0] - x[b, 0], L[0], per[0])
    u1 = min_image(x[a, 1] - x[b, 1], L[1], per[1])
    v0 = min_image(x[c, 0] - x[b, 0], L[0], per[0])
    v1 = min_image(x[c, 1] - x[b, 1], L[1], per[1])
    u2 = 0.0
    v2 = 0.0
    if D > 2:
        u2 = min_image(x[a, 2] - x[b, 2], L[2], per[2])
        v2 = min_image(x[c, 2] - x[b, 2], L[2], per[2])
    nu = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    nv = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    C = (u0 * v0 + u1 * v1 + u2 * v2) / (nu * nv)
    a0 = (v0 / nv - C * u0 / nu) / nu
    a1 = (v1 / nv - C * u1 / nu) / nu
    a2 = (v2 / nv - C * u2 / nu) / nu
    c0 = (u0 / nu - C * v0 / nv) / nv
    c1 = (u1 / nu - C * v1 / nv) / nv
    c2 = (u2 / nu - C * v2 / nv) / nv
    return C, a0, a1, a2, c0, c1, c2


TRI_FIELD, COS_FIELD = "{rel}_tri", "{rel}_cos0"


@njit(inline="always")
@by_name(dst=("x", "tri", "cos0"), acc=("f",), p=("k",))
def _angle_node(i, e, dst, ef, p, acc, L, per):
    x, tri, cos0 = dst.x, dst.tri, dst.cos0
    f = acc.f
    D = x.shape[1]
    for t in range(tri.shape[1]):
        a = tri[i, t, 0]
        if a < 0:
            break
        b = tri[i, t, 1]
        c = tri[i, t, 2]
        C, a0, a1, a2, c0, c1, c2 = _cos_grads(x, a, b, c, L, per)
        s = -p.k * (C - cos0[i, t])
        if i == a:
            g0, g1, g2 = a0, a1, a2
        elif i == c:
            g0, g1, g2 = c0, c1, c2
        else:
            g0, g1, g2 = -(a0 + c0), -(a1 + c1), -(a2 + c2)
        f[i, 0] += s * g0
        f[i, 1] += s * g1
        if D > 2:
            f[i, 2] += s * g2


@njit(inline="always")
@by_name(dst=("x", "tri", "cos0"), acc=("u",), p=("k",))
def _angle_energy(i, e, dst, ef, p, acc, L, per):
    # each triplet's energy is counted once, at its vertex
    x, tri, cos0 = dst.x, dst.tri, dst.cos0
    for t in range(tri.shape[1]):
        a = tri[i, t, 0]
        if a < 0:
            break
        if tri[i, t, 1] == i:
            C = _cos_grads(x, a, i, tri[i, t, 2], L, per)[0]
            acc.u[i] += 0.5 * p.k * (C - cos0[i, t]) ** 2


def cosines(x, triplets, length=None, periodic=None) -> np.ndarray:
    """``cos theta`` (dimensionless) at the vertex of each triplet of positions ``x`` (m), numpy;
    ``length``/``periodic`` for the minimum image (default: none)."""
    x = np.asarray(x, dtype=float)
    t = np.asarray(triplets, dtype=np.int64)
    u = x[t[:, 0]] - x[t[:, 1]]
    v = x[t[:, 2]] - x[t[:, 1]]
    if length is not None:
        u = min_image_np(u, length, periodic)
        v = min_image_np(v, length, periodic)
    return np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))


class AngleBending(EdgeKind):
    """Cosine-squared angle bending on the triplets :func:`connect_angles` stored on the node set.

    Parameters
    ----------
    k : float
        Stiffness (J): the energy of a triplet is ``k/2 (cos theta - cos theta0)^2``.
    rel : str
        The name its node fields carry (``<rel>_tri``, ``<rel>_cos0``).
    """

    name = "angle_bending"
    connectivity = "self"
    writes = ("f",)

    def __init__(self, k: float, rel: str = "angle") -> None:
        self.k = positive("AngleBending", "k", k, "J")
        if not isinstance(rel, str) or not rel.isidentifier():
            raise GraphError(f"AngleBending: rel must be an identifier, got {rel!r}")
        self.rel = rel
        self.dst_reads = ("x", TRI_FIELD.format(rel=rel), COS_FIELD.format(rel=rel))

    node = _angle_node
    energy_node = _angle_energy

    def check(self, src, dst, graph):
        missing = [f for f in self.dst_reads[1:] if f not in dst.set.fields]
        if missing:
            raise GraphError(f"AngleBending: node set {dst.label!r} has no {missing[0]!r}; connect it with "
                             "pnd.edges.angle.connect_angles")
        if dst.index is not None:
            raise GraphError(f"AngleBending: connect it to the whole node set {dst.set.name!r}, not a subset")

    def params(self):
        return (self.k,)

    def stiffness(self, edgeset):
        # small-angle stiffness per node of each triplet, k sin^2(theta0) / l^2 (N/m), from each role it has
        ns = edgeset.dst.set
        x = ns.fields["x"]
        tri = ns.fields[self.dst_reads[1]].reshape(-1, 3)
        t = tri[tri[:, 0] >= 0]
        lu = np.linalg.norm(x[t[:, 0]] - x[t[:, 1]], axis=1)
        lv = np.linalg.norm(x[t[:, 2]] - x[t[:, 1]], axis=1)
        s2 = 1.0 - np.clip(cosines(x, t), -1.0, 1.0) ** 2
        kk = self.k * np.maximum(s2, 1e-3) / np.minimum(lu, lv) ** 2 * 4.0
        # every triplet appears once on each of its three nodes, so each node's rows already hold its share
        owner = np.repeat(np.arange(ns.n), ns.fields[self.dst_reads[1]].shape[1])[tri[:, 0] >= 0]
        row = np.bincount(owner, weights=kk, minlength=ns.n) / ns.fields["m"]
        return [(ns, row)]

    def param_dict(self):
        return {"k": self.k}


def connect_angles(graph, nodes, triplets, k: float, rel: str = "angle", cos0=None):
    """Bend ``nodes`` by the angles of ``triplets`` ((n, 3) int: ``(a, b, c)``, ``b`` the vertex) with
    stiffness ``k`` (J); the rest angles are those of the positions now, or ``cos0`` (one cosine per
    triplet).  Stores on the node set, per node, the triplets it belongs to (``<rel>_tri``, -1 padded)
    and their rest cosines (``<rel>_cos0``), and connects :class:`AngleBending` as edge set ``rel``."""
    ref = graph.ref(nodes)
    if ref.subset_name:
        raise GraphError("connect_angles: join a whole node set (the triplets index it)")
    ns = ref.set
    t = np.asarray(triplets)
    if t.ndim != 2 or t.shape[1] != 3 or t.shape[0] == 0 or not np.issubdtype(t.dtype, np.integer):
        raise GraphError(f"connect_angles: triplets must be a non-empty (n, 3) integer array, got shape {t.shape}")
    t = t.astype(np.int64)
    if t.min() < 0 or t.max() >= ns.n:
        raise GraphError(f"connect_angles: triplet indices must lie in [0, {ns.n}) for node set {ref.label!r}")
    if np.any(t[:, 0] == t[:, 1]) or np.any(t[:, 2] == t[:, 1]) or np.any(t[:, 0] == t[:, 2]):
        raise GraphError("connect_angles: a triplet repeats a node")
    L, per = graph.box.length, graph.box.periodic_mask
    c0 = cosines(ns.fields["x"], t, L, per) if cos0 is None else np.asarray(cos0, dtype=float)
    if c0.shape != (t.shape[0],) or not np.all(np.isfinite(c0)) or np.any(np.abs(c0) > 1.0):
        raise GraphError(f"connect_angles: need {t.shape[0]} finite rest cosines in [-1, 1] (a triplet with two nodes "
                         "at one position has none)")
    names = (TRI_FIELD.format(rel=rel), COS_FIELD.format(rel=rel))
    if any(n in ns.fields for n in names):
        raise GraphError(f"connect_angles: node set {ref.label!r} has angles {rel!r} already; give another rel")
    # per node, its triplets: each triplet listed on all three of its nodes (sorted by node: no Python loop
    # over triplets)
    node = t.ravel()
    row = np.repeat(np.arange(t.shape[0]), 3)
    order = np.argsort(node, kind="stable")
    node, row = node[order], row[order]
    counts = np.bincount(node, minlength=ns.n)
    m = int(counts.max())
    slot = np.arange(node.size) - np.repeat(np.cumsum(counts) - counts, counts)
    tri = np.full((ns.n, m, 3), -1, dtype=np.int64)
    cs = np.zeros((ns.n, m))
    tri[node, slot] = t[row]
    cs[node, slot] = c0[row]
    ns.require(Field(names[0], (m, 3), dtype=np.int64, default=-1, role="param",
                     doc="triplets (a, b, c) this node belongs to (-1: none)"), tri)
    ns.require(Field(names[1], (m,), role="param", unit="1", doc="rest cosines of those triplets"), cs)
    try:
        return graph.connect(ref, rel, ref, AngleBending(k, rel))
    except BaseException:
        for n in names:
            ns.fields.pop(n, None)
            ns.specs.pop(n, None)
        raise
