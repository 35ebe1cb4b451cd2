"""SPH density by kernel summation (the continuity form lives in :mod:`pnd.sph.forces`).

    rho_i = sum_j m_j W(|x_i - x_j|, h)      (kg/m^3), self term j = i included

On a fluid set with itself the kind *sets* ``rho`` (the self pair, visited
first, assigns ``m_i W(0, h)``; the neighbours add).  From a boundary set
(``Wall`` particles with masses ``m = rho0 dx^d``) into the fluid it adds the
boundary's share, so it must be connected after the fluid's own summation
(checked): both only write ``rho``, so the order is the order of connection.
"""
from __future__ import annotations

import functools


from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.errors import GraphError
from pnd.sph._common import SPHKind, need_density
from pnd.sph.kernels import kernel


@functools.cache
def _summation_pair(kname, dim):
    w, _ = kernel(kname, dim)

    @njit(inline="always")
    @by_name(src=("m",), acc=("rho",), p=("h",))
    def pair(i, j, e, d, r, src, dst, ef, p, acc):
        if e < 0:
            acc.rho[i] = src.m[j] * w(0.0, p.h)
        else:
            acc.rho[i] += src.m[j] * w(r, p.h)

    @njit(inline="always")
    @by_name(src=("m",), acc=("rho",), p=("h",))
    def pair_newton(i, j, e, d, r, src, dst, ef, p, acc):
        wr = w(r, p.h)
        acc.rho[i] += src.m[j] * wr
        acc.rho[j] += src.m[i] * wr

    return pair, pair_newton


class SummationDensity(SPHKind):
    """``rho_i = sum_j m_j W_ij`` including ``j = i`` (sets ``rho``).

    Parameters
    ----------
    h : float
        Support radius (m), the cutoff.
    kernel : str
        ``"lucy"``, ``"cubic"`` or ``"wendland"`` (:mod:`pnd.sph.kernels`).

    Connect fluid -> fluid first; then optionally wall -> fluid to add the
    wall particles' mass.  The destination needs ``rho``; the source ``m``.
    """

    name = "sph_density"
    src_reads = ("m",)
    sets = ("rho",)
    include_self = True
    symmetric = False

    def _make(self):
        self.pair, self.pair_newton = _summation_pair(self.kernel, self.dim)

    def check(self, src, dst, graph):
        self._bind_dim(graph)
        need_density("SummationDensity", [dst])
        for name in ("x", "m"):
            if name not in src.set.fields:
                raise GraphError(f"SummationDensity: source {src.label!r} has no {name!r}")
        if src.set is not dst.set:
            own = [es for es in graph.edges.values()
                   if isinstance(es.law, SummationDensity) and es.src.set is dst.set and es.dst.set is dst.set]
            if not own:
                raise GraphError(f"SummationDensity {src.label} -> {dst.label}: connect the summation of "
                                 f"{dst.label!r} with itself first (it sets rho; the boundary's share is added after it)")

    def params(self):
        return (self.h,)

    def param_dict(self):
        return {"h": self.h}

    def describe(self):
        return f"sph_density(summation, {self.kernel}, h={self.h:g})"
