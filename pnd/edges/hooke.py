"""Hookean bonds of the lattice spring model (paper Eq. 3)."""
from __future__ import annotations

import numpy as np

from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, positive
from pnd.errors import GraphError
from pnd.periodic import min_image_np


BOND = ("r0", "k")
"""The edge fields of a bond set (:meth:`Hooke.bond_arrays`): rest length (m), stiffness (N/m)."""


@njit(inline="always")
@by_name(ef=BOND)
def _hooke_scale(e, r, ef):
    """``-k (r - r0) / r`` (N/m): times the separation, the force on the bond's first end."""
    return -ef.k[e] * (r - ef.r0[e]) / r


@njit(inline="always")
@by_name(acc=("f",))
def _hooke_pair(i, j, e, d, r, src, dst, ef, p, acc):
    if r > 0.0:
        s = _hooke_scale(e, r, ef)
        f = acc.f
        for c in range(len(d)):
            f[i, c] += s * d[c]


@njit(inline="always")
@by_name(acc=("f",))
def _hooke_newton(i, j, e, d, r, src, dst, ef, p, acc):
    # the bond's force on both ends at once (each bond is visited once on the Newton path)
    if r > 0.0:
        s = _hooke_scale(e, r, ef)
        f = acc.f
        for c in range(len(d)):
            f[i, c] += s * d[c]
            f[j, c] -= s * d[c]


@njit(inline="always")
@by_name(acc=("u",), ef=BOND)
def _hooke_energy(i, j, e, d, r, src, dst, ef, p, acc):
    # each bond is visited from both ends: half of U = k (r - r0)^2 / 2 each
    acc.u[i] += 0.25 * ef.k[e] * (r - ef.r0[e]) ** 2


class Hooke(EdgeKind):
    """Linear spring on a static bond, ``F = -k (r - r0) r̂`` (paper Eq. 3).

    Parameters
    ----------
    k : float or array
        Spring constant (N/m); one value, or one per bond.
    r0 : float, array or None
        Rest length (m); ``None`` takes each bond's initial length.

    Potential energy ``U = k (r - r0)^2 / 2`` per bond (LAMMPS ``bond_style
    harmonic`` writes ``K (r - r0)^2``, so ``K = k/2``).

    The per-bond arrays of an edge set (``r0`` (m) and ``k`` (N/m), one value
    per bond in the order of its ``pairs``) are ``edgeset.data["r0"]`` and
    ``edgeset.data["k"]``; one instance may serve several bond sets.
    """

    name = "hooke"
    connectivity = "bonds"
    src_reads = ()
    dst_reads = ()
    writes = ("f",)
    pair = _hooke_pair
    pair_newton = _hooke_newton
    energy_pair = _hooke_energy

    def __init__(self, k: float, r0: float | None = None) -> None:
        self.k = self._per_bond("k", k, "N/m", allow_zero=False)
        self.r0 = None if r0 is None else self._per_bond("r0", r0, "m", allow_zero=True)

    @staticmethod
    def _per_bond(name, value, unit, allow_zero):
        a = np.asarray(value, dtype=np.float64)
        if a.ndim == 0:
            positive("Hooke", name, float(a), unit, allow_zero=allow_zero)
            return float(a)
        bad = ~np.isfinite(a) | (a < 0) | ((a == 0) & (not allow_zero))
        if np.any(bad):
            raise GraphError(f"Hooke: parameter {name} ({unit}) must be finite and {'>= 0' if allow_zero else '> 0'}; bond {int(np.flatnonzero(bad)[0])} is {a[bad][0]!r}")
        return a.reshape(-1)

    def check(self, src, dst, graph):
        for name in ("x", "f"):
            for ref in (src, dst):
                if name not in ref.set.fields:
                    raise GraphError(f"Hooke: node set {ref.label!r} ({ref.set.kind.name}) has no {name!r}; bonds join particles")

    def attach(self, edgeset):
        nb = edgeset.pairs.shape[0]
        for name in ("k", "r0"):
            v = getattr(self, name)
            if isinstance(v, np.ndarray) and v.size != nb:
                raise GraphError(f"Hooke on {edgeset.key}: {name} has {v.size} values for {nb} bonds")
        # on the edge set, not the kind: one Hooke may serve bond sets of different rest lengths
        if self.r0 is None:
            xs = edgeset.src.set.fields["x"][edgeset.pairs[:, 0]]
            xd = edgeset.dst.set.fields["x"][edgeset.pairs[:, 1]]
            edgeset.data["r0"] = np.linalg.norm(self._min_image(xd - xs, edgeset), axis=1)
        else:
            edgeset.data["r0"] = np.broadcast_to(self.r0, (nb,)).astype(np.float64)
        edgeset.data["k"] = np.broadcast_to(self.k, (nb,)).astype(np.float64)

    @staticmethod
    def _min_image(d, edgeset):
        box = edgeset.graph_box
        return min_image_np(d, box.length, box.periodic, ties="up")

    def bond_arrays(self, edgeset):
        """Per-bond arrays ``(r0 (m), k (N/m))`` of ``edgeset``, in the order of its ``pairs``."""
        return (edgeset.data["r0"], edgeset.data["k"])

    def stiffness(self, edgeset):
        s, d, p = edgeset.src.set, edgeset.dst.set, edgeset.pairs
        ms, md = s.fields["m"][p[:, 0]], d.fields["m"][p[:, 1]]
        k = edgeset.data["k"]
        cross = k / np.sqrt(ms * md)
        rd = np.bincount(p[:, 1], weights=k / md + cross, minlength=d.n)
        if s is d:
            rd += np.bincount(p[:, 0], weights=k / ms + cross, minlength=s.n)
            return [(d, rd)]
        rs = np.bincount(p[:, 0], weights=k / ms + cross, minlength=s.n)
        return [(d, rd), (s, rs)]

    def param_dict(self):
        k = self.k if np.ndim(self.k) == 0 else float(np.mean(self.k))
        d = {"k": k}
        if self.r0 is not None and np.ndim(self.r0) == 0:
            d["r0"] = self.r0
        return d
