"""The framework-supplied loops around per-pair and per-node functions.

An edge kind writes only its per-pair function; these factories wrap it in a
numba loop over a destination-major CSR list (neighbours or bonds: one loop
shape serves both) or over a node subset.  Loops are made once per
(function, dimension, parallel) and compiled on first call, never at import.

Per-pair functions are compiled with ``inline="always"``: letting LLVM decide
made the generic loop up to 2.6x slower than a hand-written one; inlined it is
within a few per cent (docs/performance.md).

Every loop is compiled with ``parallel=True``, also the "serial" one: numba's
parfor lowering passes the arrays of the field tuples into the loop body as
plain arguments, while a plain ``njit`` loop kept reference-count calls on
every tuple access in the hot loop (1.5x slower on the fused SPH pass).  The
serial variant runs the same loop with one thread (about 1 us of overhead per
call, against 2 us and more to wake a second thread for a small pass).
"""
from __future__ import annotations

import functools

import numba
import numpy as np

from pnd.solver.geometry import min_image


@functools.cache
def separation(dim: int):
    """A function ``sep(xd, xs, i, j, L, per) -> tuple`` of the minimum-image ``xd[i] - xs[j]`` (m)."""
    if dim == 1:
        @numba.njit(inline="always")
        def sep(xd, xs, i, j, L, per):
            return (min_image(xd[i, 0] - xs[j, 0], L[0], per[0]),)
    elif dim == 2:
        @numba.njit(inline="always")
        def sep(xd, xs, i, j, L, per):
            return (min_image(xd[i, 0] - xs[j, 0], L[0], per[0]),
                    min_image(xd[i, 1] - xs[j, 1], L[1], per[1]))
    elif dim == 3:
        @numba.njit(inline="always")
        def sep(xd, xs, i, j, L, per):
            return (min_image(xd[i, 0] - xs[j, 0], L[0], per[0]),
                    min_image(xd[i, 1] - xs[j, 1], L[1], per[1]),
                    min_image(xd[i, 2] - xs[j, 2], L[2], per[2]))
    else:  # pragma: no cover - Graph refuses other dimensions
        raise ValueError(dim)
    return sep


@functools.cache
def csr_loop(pair, dim: int, parallel: bool, include_self: bool):
    """Loop ``pair`` over a CSR list: ``loop(xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc)``.

    Pairs farther apart than ``sqrt(rc2)`` (m) are skipped (bonds pass ``inf``).
    With ``include_self`` the pair ``(i, i)`` at ``r = 0`` is visited first.
    """
    sep = separation(dim)

    @numba.njit(parallel=True, nogil=True)
    def loop(xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc):
        n = offsets.shape[0] - 1
        for i in numba.prange(n):
            if include_self:
                pair(i, i, -1, sep(xd, xd, i, i, L, per), 0.0, src, dst, ef, p, acc)
            for e in range(offsets[i], offsets[i + 1]):
                j = indices[e]
                d = sep(xd, xs, i, j, L, per)
                r2 = 0.0
                for k in range(dim):
                    r2 += d[k] * d[k]
                if r2 < rc2:
                    pair(i, j, e, d, np.sqrt(r2), src, dst, ef, p, acc)

    if parallel:
        return loop

    @numba.njit(nogil=True)
    def serial(xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc):
        n = numba.get_num_threads()
        numba.set_num_threads(1)
        loop(xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc)
        numba.set_num_threads(n)

    return serial


@functools.cache
def node_loop(node, parallel: bool):
    """Loop ``node`` over a subset: ``loop(idx, L, per, dst, ef, p, acc)``."""

    @numba.njit(parallel=True, nogil=True)
    def loop(idx, L, per, dst, ef, p, acc):
        for e in numba.prange(idx.shape[0]):
            node(idx[e], e, dst, ef, p, acc, L, per)

    if parallel:
        return loop

    @numba.njit(nogil=True)
    def serial(idx, L, per, dst, ef, p, acc):
        n = numba.get_num_threads()
        numba.set_num_threads(1)
        loop(idx, L, per, dst, ef, p, acc)
        numba.set_num_threads(n)

    return serial


def csr_from_pairs(src_idx: np.ndarray, dst_idx: np.ndarray, n_dst: int):
    """Destination-major CSR of directed entries; returns ``(offsets, indices, order)``.

    ``order[e]`` is the input entry placed at CSR position ``e`` (to permute
    per-entry arrays).  Stable, so entries of one destination keep their order.
    """
    order = np.argsort(dst_idx, kind="stable")
    counts = np.bincount(dst_idx, minlength=n_dst)
    offsets = np.zeros(n_dst + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    return offsets, src_idx[order].astype(np.int64), order
