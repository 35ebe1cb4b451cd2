"""Wall particles as an SPH boundary: pressure and no-slip velocity extrapolated from the fluid.

After Adami, Hu & Adams (J. Comput. Phys. 231, 2012), for every wall particle
``w`` with fluid neighbours ``f`` (``W_wf = W(|x_w - x_f|, h)``, ``x_wf = x_w - x_f``):

    p_w   = [sum_f p_f W_wf + g . sum_f rho_f x_wf W_wf] / sum_f W_wf            (Pa)
    rho_w = rho0 (p_w / B + 1)^(1/7)                                            (kg/m^3)
    v_w   = 2 vw_w - sum_f v_f W_wf / sum_f W_wf    (no_slip="ghost")           (m/s)
    v_w   = vw_w                                    (no_slip="wall")

``g`` (m/s^2) is the body acceleration acting on the fluid (the wall does not
accelerate), ``vw`` the prescribed wall velocity (m/s): the Wall's ``v`` at
connect time is copied into ``vw``, and ``v`` is then *overwritten every tick*
with the ghost velocity that the viscous terms read (a Wall never moves, so
this moves nothing; change ``vw`` to change the wall's velocity).  A wall
particle without fluid neighbours gets ``p = 0``, ``rho = rho0``, ``v = vw``.

Two edge sets do this (so that the order follows from reads and writes):
:class:`WallBoundary` (radius, fluid -> wall) sums the three numerators and
the Shepard denominator into accumulators; :class:`WallState` (self, wall)
turns them into ``p``, ``rho``, ``v``.  :func:`connect_wall` connects both.
The fluid then interacts with the wall through the ordinary
:class:`pnd.sph.SPHForce` (pressure + viscosity (+ continuity)), symmetric,
so the wall receives the exact reaction and momentum is conserved.
"""
from __future__ import annotations

import functools

import numpy as np

from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, finite, positive
from pnd.errors import GraphError
from pnd.field import Field
from pnd.sph._common import PRESSURE, SPHKind, need_density, rho_field
from pnd.sph.eos import tait_inverse
from pnd.sph.kernels import kernel

WSUM = Field("sph_ws", (), role="accum", unit="1/m^d", doc="Shepard sum of fluid kernel weights at a wall particle")
WPRES = Field("sph_wp", (), role="accum", unit="Pa/m^d", doc="kernel-weighted fluid pressure (+ hydrostatic term) at a wall particle")
WVEL = Field("sph_wv", ("dim",), role="accum", unit="m/s/m^d", doc="kernel-weighted fluid velocity at a wall particle")
VWALL = Field("vw", ("dim",), role="param", unit="m/s", doc="prescribed wall velocity (the Wall's v at connect time)")


@functools.cache
def _wall_pair(kname, dim):
    w, _ = kernel(kname, dim)
    D = dim

    # p = (h (m), g_0, ..., g_{dim-1} (m/s^2))
    @njit(inline="always")
    @by_name(src=("p", "rho", "v"), acc=("ws", "wp", "wv"))
    def pair(i, j, e, d, r, src, dst, ef, p, acc):
        W = w(r, p[0])
        if W > 0.0:
            gd = 0.0
            for c in range(D):
                gd += p[1 + c] * d[c]
            acc.ws[i] += W
            acc.wp[i] += (src.p[j] + src.rho[j] * gd) * W
            for c in range(D):
                acc.wv[i, c] += src.v[j, c] * W

    return pair


class WallBoundary(SPHKind):
    """Fluid -> wall sums for the wall's pressure and ghost velocity (see the module docstring).

    Parameters
    ----------
    h : float
        Support radius (m), as the fluid's.
    g : sequence of float or None
        Body acceleration on the fluid (m/s^2), for the hydrostatic term; None = 0.
    kernel : str
        The fluid's kernel.
    """

    name = "sph_wall_sums"
    src_reads = ("p", "rho", "v")
    writes = ("sph_ws", "sph_wp", "sph_wv")
    dst_new = (WSUM, WPRES, WVEL)
    symmetric = False

    def __init__(self, h, g=None, kernel="lucy"):
        super().__init__(h, kernel)
        self.g = None if g is None else np.array([finite("WallBoundary", "g", v) for v in np.ravel(g)])

    def _make(self):
        self.pair = _wall_pair(self.kernel, self.dim)

    def check(self, src, dst, graph):
        self._bind_dim(graph)
        need_density("WallBoundary", [src])
        if "p" not in src.set.fields:
            raise GraphError(f"WallBoundary: fluid {src.label!r} has no pressure 'p'; connect its TaitEOS first")
        if src.set is dst.set:
            raise GraphError("WallBoundary: the source is the fluid, the destination the wall set; got one set")
        if self.g is not None and self.g.size != graph.dim:
            raise GraphError(f"WallBoundary: parameter g has {self.g.size} components for a {graph.dim}-D scene")

    def params(self):
        self._need_dim()
        g = np.zeros(self.dim) if self.g is None else self.g
        return (self.h,) + tuple(float(v) for v in g)

    def param_dict(self):
        return {"h": self.h} | ({} if self.g is None else {"|g|": float(np.linalg.norm(self.g))})


WALL_IN, WALL_OUT, WALL_P = ("ws", "wp", "vw", "wv"), ("p", "rho", "v"), ("rho0", "B")
"""What a wall's state update reads (the sums of :class:`WallBoundary`, the wall's own velocity)
and sets (its pressure, density and velocity seen by the fluid)."""


@njit(inline="always")
@by_name(dst=WALL_IN, acc=WALL_OUT, p=WALL_P)
def _wall_state_ghost(i, e, dst, ef, p, acc, L, per):
    ws = dst.ws[i]
    v = acc.v
    vw = dst.vw
    if ws > 0.0:
        pw = dst.wp[i] / ws
        for c in range(v.shape[1]):
            v[i, c] = 2.0 * vw[i, c] - dst.wv[i, c] / ws
    else:
        pw = 0.0
        for c in range(v.shape[1]):
            v[i, c] = vw[i, c]
    acc.p[i] = pw
    acc.rho[i] = tait_inverse(pw, p.rho0, p.B)


@njit(inline="always")
@by_name(dst=WALL_IN, acc=WALL_OUT, p=WALL_P)
def _wall_state_plain(i, e, dst, ef, p, acc, L, per):
    ws = dst.ws[i]
    v = acc.v
    vw = dst.vw
    pw = dst.wp[i] / ws if ws > 0.0 else 0.0
    for c in range(v.shape[1]):
        v[i, c] = vw[i, c]
    acc.p[i] = pw
    acc.rho[i] = tait_inverse(pw, p.rho0, p.B)


class WallState(EdgeKind):
    """Sets the wall's ``p``, ``rho`` and ``v`` from the :class:`WallBoundary` sums (self edge).

    Parameters
    ----------
    rho0, c0 : float
        The fluid's reference density (kg/m^3) and sound speed (m/s) (Tait, gamma = 7).
    no_slip : {"ghost", "wall"}
        ``"ghost"``: ``v = 2 vw - (Shepard-averaged fluid velocity)`` (Adami);
        ``"wall"``: ``v = vw`` (the wall particles' own velocity, as in LAMMPS).
    """

    name = "sph_wall_state"
    connectivity = "self"
    dst_reads = ("sph_ws", "sph_wp", "vw", "sph_wv")
    sets = ("p", "rho", "v")

    def __init__(self, rho0, c0, no_slip="ghost"):
        self.rho0 = positive("WallState", "rho0", rho0, "kg/m^3")
        self.c0 = positive("WallState", "c0", c0, "m/s")
        if no_slip not in ("ghost", "wall"):
            raise GraphError(f"WallState: no_slip must be 'ghost' or 'wall', got {no_slip!r}")
        self.no_slip = no_slip
        self.node = _wall_state_ghost if no_slip == "ghost" else _wall_state_plain
        self.dst_new = (PRESSURE, rho_field(self.rho0), VWALL)

    def check(self, src, dst, graph):
        if dst.set.kind.moves:
            raise GraphError(f"WallState: {dst.label!r} is a moving {dst.set.kind.name} set; the extrapolated "
                             "boundary is for Wall sets (use SolidViscosity and the Eq. 4 repulsion for solids)")
        for name in ("sph_ws", "sph_wp", "sph_wv"):
            if name not in dst.set.fields:
                raise GraphError(f"WallState: {dst.label!r} has no {name!r}; connect WallBoundary(fluid -> wall) first")

    def attach(self, edgeset):
        ns = edgeset.dst.set
        ns.fields["vw"][...] = ns.fields["v"]

    def params(self):
        return (self.rho0, self.c0 ** 2 * self.rho0 / 7.0)

    def param_dict(self):
        return {"rho0": self.rho0, "c0": self.c0}

    def describe(self):
        return f"sph_wall_state(no_slip={self.no_slip}, rho0={self.rho0:g}, c0={self.c0:g})"


def connect_wall(graph, fluid, wall, h, rho0, c0, g=None, kernel="lucy", no_slip="ghost", rel="sph"):
    """Connect :class:`WallBoundary` (fluid -> wall) and :class:`WallState` (wall) and return both edge sets."""
    wb = graph.connect(fluid, f"{rel}_wall_sums", wall, WallBoundary(h, g=g, kernel=kernel))
    ws = graph.connect(wall, f"{rel}_wall_state", wall, WallState(rho0, c0, no_slip=no_slip))
    return wb, ws
