"""The framework-supplied loops around per-pair and per-node functions.

An edge kind writes only its per-pair function; these factories wrap it in a
numba loop over a destination-major CSR list (neighbours or bonds: one loop
shape serves both) or over a node subset.  Loops are made once per
(function, dimension, parallel) and compiled on first call, never at import.

Per-pair functions are compiled with ``inline="always"``: letting LLVM decide
made the generic loop up to 2.6x slower than a hand-written one; inlined it is
within a few per cent (measured on the fused SPH pass when these loops were
written).

Kinds with a Newton form (``pair_newton``) on one node set with itself get a
half-visit loop instead (:func:`newton_loop`, :func:`newton_loop_parallel`):
each pair once, both ends written, 1.55x faster on the SPH box
(``docs/performance.md``).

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

from pnd.jit import njit
from pnd.solver.geometry import min_image
from pnd.solver.threads import num_threads, set_threads  # not numba.get_num_threads(): its compiled overload references print

FLAGS = {"contract"}
"""LLVM fast-math flags of every pair and node loop (and of the updaters): ``contract`` lets
``a * b + c`` become one fused multiply-add, rounded once.  Results change in the last bits only
(more accurate, if anything); no reordering of sums, no approximations, NaN and inf still propagate
(the guards rely on that).  Measured about 8 % off the SPH box's pair pass (``docs/performance.md``)."""


@functools.cache
def separation(dim: int):
    """A function ``sep(xd, xs, i, j, L, per) -> tuple`` of the minimum-image ``xd[i] - xs[j]`` (m)."""
    if dim == 1:
        @njit(inline="always")
        def sep(xd, xs, i, j, L, per):
            return (min_image(xd[i, 0] - xs[j, 0], L[0], per[0]),)
    elif dim == 2:
        @njit(inline="always")
        def sep(xd, xs, i, j, L, per):
            return (min_image(xd[i, 0] - xs[j, 0], L[0], per[0]),
                    min_image(xd[i, 1] - xs[j, 1], L[1], per[1]))
    elif dim == 3:
        @njit(inline="always")
        def sep(xd, xs, i, j, L, per):
            return (min_image(xd[i, 0] - xs[j, 0], L[0], per[0]),
                    min_image(xd[i, 1] - xs[j, 1], L[1], per[1]),
                    min_image(xd[i, 2] - xs[j, 2], L[2], per[2]))
    else:  # pragma: no cover - Graph refuses other dimensions
        raise ValueError(dim)
    return sep


@functools.cache
def difference(dim: int):
    """A function ``diff(a, b, i, j) -> tuple``: the components of ``a[i] - b[j]`` (no minimum image).

    For pair functions that use a difference (relative velocity) more than once: a tuple is held in
    registers, while array reads after a store to an accumulator are repeated (the compiler cannot
    rule out that the arrays overlap).
    """
    if dim == 1:
        @njit(inline="always")
        def diff(a, b, i, j):
            return (a[i, 0] - b[j, 0],)
    elif dim == 2:
        @njit(inline="always")
        def diff(a, b, i, j):
            return (a[i, 0] - b[j, 0], a[i, 1] - b[j, 1])
    elif dim == 3:
        @njit(inline="always")
        def diff(a, b, i, j):
            return (a[i, 0] - b[j, 0], a[i, 1] - b[j, 1], a[i, 2] - b[j, 2])
    else:  # pragma: no cover - Graph refuses other dimensions
        raise ValueError(dim)
    return diff


@functools.cache
def plain_separation(dim: int):
    """:func:`separation` without the minimum image: ``xd[i] - xs[j]`` (m) as stored, for the rows a
    neighbour list marks plain (:attr:`pnd.solver.neighbours.NeighbourList.plain`)."""
    diff = difference(dim)

    @njit(inline="always")
    def sep(xd, xs, i, j, L, per):
        return diff(xd, xs, i, j)

    return sep


@functools.cache
def _gather_row(pair, dim: int, plain: bool):
    """``row(i, ...)``: every entry of row ``i`` within the cutoff, given to ``pair``; ``plain``
    leaves the minimum image out (the row's stored differences are minimum images)."""
    sep = plain_separation(dim) if plain else separation(dim)

    @njit(inline="always")
    def row(i, xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc):
        for e in range(offsets[i], offsets[i + 1]):
            j = indices[e]
            d = sep(xd, xs, i, j, L, per)
            r2 = 0.0
            for k in range(dim):
                r2 += d[k] * d[k]
            if r2 < rc2:
                pair(i, j, e, d, np.sqrt(r2), src, dst, ef, p, acc)

    return row


def _select(img, raw, periodic: bool):
    """``row(i, ..., plain, ...)``: ``raw`` for a row marked in ``plain``, ``img`` otherwise; without a
    periodic axis every row is plain and only ``raw`` is compiled (the second copy of the row costs
    compile time: the laptop tube's first build 23 → 31 s with both)."""
    if not periodic:
        @njit(inline="always")
        def row(i, xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc):
            raw(i, xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc)
    else:
        @njit(inline="always")
        def row(i, xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc):
            if plain[i]:
                raw(i, xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc)
            else:
                img(i, xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc)
    return row


@functools.cache
def csr_loop(pair, dim: int, parallel: bool, include_self: bool, periodic: bool = True):
    """Loop ``pair`` over a CSR list: ``loop(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc)``.

    Pairs farther apart than ``sqrt(rc2)`` (m) are skipped (bonds pass ``inf``).
    With ``include_self`` the pair ``(i, i)`` at ``r = 0`` is visited first.
    ``plain`` (uint8 per row): 1 where the row's stored differences are minimum images, so the
    row runs without the minimum image (a third of the SPH pair's distance cost); 0 elsewhere.
    ``periodic``: the box has a periodic axis (without one, every row must be marked plain).
    """
    sep = separation(dim)
    row = _select(_gather_row(pair, dim, False), _gather_row(pair, dim, True), periodic)

    @njit(parallel=True, nogil=True, fastmath=FLAGS)
    def loop(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc):
        n = offsets.shape[0] - 1
        for i in numba.prange(n):
            if include_self:
                pair(i, i, -1, sep(xd, xd, i, i, L, per), 0.0, src, dst, ef, p, acc)
            row(i, xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc)

    if parallel:
        return loop

    @njit(nogil=True)
    def serial(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc):
        n = num_threads()
        set_threads(1)
        loop(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc)
        set_threads(n)

    return serial


@functools.cache
def _half_row_sep(pair_newton, dim: int, half_list: bool, plain: bool):
    sep = plain_separation(dim) if plain else separation(dim)

    @njit(inline="always")
    def row(i, xd, xs, L, per, offsets, indices, rc2, src, dst, ef, p, acc):
        for e in range(offsets[i], offsets[i + 1]):
            j = indices[e]
            if half_list or j > i:
                d = sep(xd, xs, i, j, L, per)
                r2 = 0.0
                for k in range(dim):
                    r2 += d[k] * d[k]
                if r2 < rc2:
                    pair_newton(i, j, e, d, np.sqrt(r2), src, dst, ef, p, acc)

    return row


@functools.cache
def _half_row(pair_newton, dim: int, half_list: bool, periodic: bool = True):
    """``row(i, ...)``: the pairs ``(i, j > i)`` of row ``i`` within the cutoff, each given to ``pair_newton``.

    ``half_list``: the list holds only ``j > i`` (:func:`pnd.solver.neighbours.build_csr` with
    ``half``), so the test is left out; a full list is walked and half of it skipped.  Rows marked
    in ``plain`` run without the minimum image (see :func:`csr_loop`, also for ``periodic``).
    """
    return _select(_half_row_sep(pair_newton, dim, half_list, False),
                   _half_row_sep(pair_newton, dim, half_list, True), periodic)


@functools.cache
def newton_loop(pair, pair_newton, dim: int, include_self: bool, half_list: bool = False, periodic: bool = True):
    """Loop over each pair of a same-set CSR list once (``j > i``), calling ``pair_newton`` that
    writes both ends: ``loop(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc)``.

    Half the pair evaluations of :func:`csr_loop`'s gather (Newton's third law, as LAMMPS'
    half lists), at the price of scattered writes, so it always runs on one thread.  With
    ``include_self`` the self pairs are visited first, in a pass of their own, with the gather
    ``pair`` (a kind that *sets* a field on the self pair needs that before any neighbour adds).
    ``half_list``: the CSR list holds each pair once (``j > i``), see :func:`_half_row`; ``periodic``
    as in :func:`csr_loop`.
    """
    sep = separation(dim)

    @njit(parallel=True, nogil=True, fastmath=FLAGS)
    def selfs(xd, L, per, n, src, dst, ef, p, acc):
        for i in numba.prange(n):
            pair(i, i, -1, sep(xd, xd, i, i, L, per), 0.0, src, dst, ef, p, acc)

    row = _half_row(pair_newton, dim, half_list, periodic)

    @njit(parallel=True, nogil=True, fastmath=FLAGS)
    def half(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc):
        n = offsets.shape[0] - 1
        # prange with one thread: numba's parfor lowering keeps the hot loop free of
        # reference counting (see the module docstring); the wrapper pins one thread
        for i in numba.prange(n):
            row(i, xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc)

    @njit(nogil=True)
    def serial(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc):
        n = num_threads()
        set_threads(1)
        if include_self:
            selfs(xd, L, per, offsets.shape[0] - 1, src, dst, ef, p, acc)
        half(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc)
        set_threads(n)

    return serial


@functools.cache
def _views(n_acc: int):
    """``views(bufs, t) -> tuple``: thread ``t``'s slice of each per-thread buffer (one per accumulator)."""
    if n_acc == 1:
        @njit(inline="always")
        def views(b, t):
            return (b[0][t],)
    elif n_acc == 2:
        @njit(inline="always")
        def views(b, t):
            return (b[0][t], b[1][t])
    elif n_acc == 3:
        @njit(inline="always")
        def views(b, t):
            return (b[0][t], b[1][t], b[2][t])
    else:
        raise ValueError(f"newton_loop_parallel: {n_acc} accumulators (at most 3)")
    return views


@functools.cache
def _reducer(n_acc: int):
    """``red(acc, bufs, starts)``: ``acc[k] += bufs[k].sum(axis=0)`` and ``bufs[k][...] = 0`` for each of the
    ``n_acc`` accumulators, in one threaded region; copy ``t`` only from node ``starts[t + 1]`` on (it holds
    nothing before).  ``acc[k]`` C-contiguous ``(n, ...)``, ``bufs[k]`` ``(T - 1,) + acc[k].shape``.
    One function per count, as :func:`_views`: a parallel loop takes no tuple of (accumulator, copies)
    pairs of different shapes (numba refuses the nested tuple), so the accumulators are written out."""
    if n_acc == 1:
        @njit(parallel=True, nogil=True)
        def red(acc, bufs, starts):
            P = num_threads()
            for t in numba.prange(P):
                _reduce_rows(acc[0], bufs[0], starts, t, P)
    elif n_acc == 2:
        @njit(parallel=True, nogil=True)
        def red(acc, bufs, starts):
            P = num_threads()
            for t in numba.prange(P):
                _reduce_rows(acc[0], bufs[0], starts, t, P)
                _reduce_rows(acc[1], bufs[1], starts, t, P)
    elif n_acc == 3:
        @njit(parallel=True, nogil=True)
        def red(acc, bufs, starts):
            P = num_threads()
            for t in numba.prange(P):
                _reduce_rows(acc[0], bufs[0], starts, t, P)
                _reduce_rows(acc[1], bufs[1], starts, t, P)
                _reduce_rows(acc[2], bufs[2], starts, t, P)
    else:
        raise ValueError(f"newton_loop_parallel: {n_acc} accumulators (at most 3)")
    return red


@njit(inline="always", nogil=True)
def _reduce_rows(acc, copies, starts, part, parts):
    """Part ``part`` of ``parts`` of one accumulator's sum in :func:`_reducer` (a contiguous range of nodes)."""
    T = copies.shape[0]
    n = acc.shape[0]
    if T == 0 or n == 0:
        return
    w = acc.size // n
    first = starts[1]
    chunk = (n - first + parts - 1) // parts
    q0 = min(n, first + part * chunk) * w
    q1 = min(n, first + (part + 1) * chunk) * w
    flat = acc.reshape(acc.size)
    cp = copies.reshape((T, acc.size))
    if T == 1:  # two threads: a plain loop the compiler vectorises
        c0 = cp[0]
        for q in range(q0, q1):
            flat[q] += c0[q]
            c0[q] = 0.0
        return
    for q in range(q0, q1):
        s = 0.0
        for t in range(T):
            if q >= starts[t + 1] * w:
                s += cp[t, q]
                cp[t, q] = 0.0
        flat[q] += s


@njit(nogil=True)
def block_starts(offsets, T):
    """The first row of each of ``T`` blocks holding about equally many entries, and ``n`` (int64, T + 1)."""
    n = offsets.shape[0] - 1
    base = offsets[0]
    nnz = offsets[n] - base
    starts = np.empty(T + 1, dtype=np.int64)
    for t in range(T + 1):
        starts[t] = min(n, np.searchsorted(offsets, base + (nnz * t) // T))
    starts[0] = 0
    starts[T] = n
    return starts


@functools.cache
def newton_loop_parallel(pair, pair_newton, dim: int, include_self: bool, n_acc: int, half_list: bool = False,
                         periodic: bool = True):
    """The threaded :func:`newton_loop`:
    ``loop(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc, bufs, split)``.

    Thread ``t`` takes block ``t`` of the destinations (blocks of about equally many entries of the
    row offsets ``split``, :func:`block_starts`; a half list's first rows are the longest, as they hold
    the pairs across the periodic faces) and adds both ends of its pairs into its own memory: thread 0 into ``acc``
    itself, thread ``t > 0`` into copy ``t - 1`` of ``bufs`` (one zeroed copy of every accumulator
    per further thread, shape ``(T - 1,) + acc.shape``), so no two threads write the same memory.
    The loop then adds the copies into ``acc`` and zeroes them (:func:`_reducer`); as every
    pair has ``j > i``, copy ``t`` holds nothing below its block's first row and is summed from
    there on.  Equal to the serial loop up to the order of additions.
    ``split`` is the list's build (``Direction.build_offsets``), not its tightened entries: blocks that
    followed the tightened counts moved every tick, and with them the order in which a node's sum took
    its two threads' parts, so a tightened run at two threads drifted from the untightened one in the
    last bits (2026-12-22, the paper tube within 25 ticks).
    (Until 2026-12-15 every thread had a copy, blocks held equally many rows and the copies were
    summed over all nodes by separate calls: 2 threads gave 1.68x one on the SPH box's pass.)

    Tried on 2026-12-15 and left out: rows whose pairs stay inside the thread's block adding into
    ``acc`` directly, and only the rows that write past it (block ends, periodic faces) into the
    copies, with only the touched nodes summed.  It saves the summation but was no faster on the
    SPH box at 15k and 60k particles (median of 15 interleaved repeats within 5 %, either way).
    """
    sep = separation(dim)
    views = _views(n_acc)
    row = _half_row(pair_newton, dim, half_list, periodic)
    red = _reducer(n_acc)

    @njit(parallel=True, nogil=True, fastmath=FLAGS)
    def blocks(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc, bufs, starts):
        n = offsets.shape[0] - 1
        if include_self:
            for i in numba.prange(n):
                pair(i, i, -1, sep(xd, xd, i, i, L, per), 0.0, src, dst, ef, p, acc)
        T = starts.shape[0] - 1
        for t in numba.prange(T):
            # one call site of the row (acc and a copy's views are tuples of the same array types):
            # each call site inlines the whole pair body, most of the compile time, and one for
            # thread 0 and one for the others made the SPH box's kernel take 12 s instead of 4.4 s
            acc_t = acc if t == 0 else views(bufs, t - 1)
            for i in range(starts[t], starts[t + 1]):
                row(i, xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc_t)

    @njit(nogil=True)
    def loop(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc, bufs, split):
        starts = block_starts(split, bufs[0].shape[0] + 1)
        blocks(xd, xs, L, per, offsets, indices, plain, rc2, src, dst, ef, p, acc, bufs, starts)
        red(acc, bufs, starts)

    return loop


@njit(parallel=True, nogil=True)
def zero_threaded(flat, value):
    """``flat[:] = value`` on every thread (``flat`` 1D): the scheduler's zeroing of large accumulators."""
    for q in numba.prange(flat.shape[0]):
        flat[q] = value


@functools.cache
def node_loop(node, parallel: bool):
    """Loop ``node`` over a subset: ``loop(idx, L, per, dst, ef, p, acc)``."""

    @njit(parallel=True, nogil=True, fastmath=FLAGS)
    def loop(idx, L, per, dst, ef, p, acc):
        for e in numba.prange(idx.shape[0]):
            node(idx[e], e, dst, ef, p, acc, L, per)

    if parallel:
        return loop

    @njit(nogil=True)
    def serial(idx, L, per, dst, ef, p, acc):
        n = num_threads()
        set_threads(1)
        loop(idx, L, per, dst, ef, p, acc)
        set_threads(n)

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
