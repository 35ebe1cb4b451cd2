"""Radius neighbour search with cell lists (numba), as a destination-major CSR list.

Pair loops in pnd gather: for each destination ``i`` they loop over the source
neighbours ``j`` listed in ``indices[offsets[i]:offsets[i + 1]]``.  All
positions, cutoffs and skins are in metres; all distances are minimum-image
distances (:mod:`pnd.solver.geometry`).

How a build works (:func:`build_csr`):

1. A cell grid is laid over each axis with cell size ``>=`` the search radius
   over :data:`CELLS_PER_CUTOFF` (2: cells of ``r / 2``, a stencil of ±2 cells).
   Periodic axes are cut into ``floor(2 L / r)`` cells covering the box, and
   coordinates are wrapped into the box for binning (stored positions may be
   unwrapped).  Non-periodic axes cover the actual extent of both particle
   sets (not the box), so particles that left the box are still found.
2. Source particles are binned by a counting sort (cell ids -> ``cell_start``
   and a cell-ordered copy of their coordinates).
3. Destinations visit the (deduped) 5**dim stencil of neighbouring cells.  A
   :class:`NeighbourList` rebuild knows the previous build's longest row: each
   row is then found once, into a slab of that many slots plus a margin, and
   compacted; a first build does the same with a bound no row can outgrow (the
   most sources in a stencil).  A row that outgrows its slot, or a slab too
   large, makes two passes, count then fill into a preallocated ``indices``
   array.  Every row is
   sorted by ``j`` so the result does not depend on the binning or the path.
   ``parallel=True`` runs the passes with ``numba.prange`` over destinations;
   serial and parallel builds are identical.  A half list (``half=True``, one
   set with itself) keeps only ``j > i`` and skips the other candidates before
   their distance test.

Everything is compiled lazily on first call (``cache=False``).
"""
from __future__ import annotations

import functools
import math

import numba
import numpy as np

from pnd.jit import njit
from pnd.solver.geometry import wrap
from pnd.solver.threads import num_threads

__all__ = ["build_csr", "NeighbourList"]

CELLS_PER_CUTOFF = 2
"""Cells per search radius along each axis: cells of at least ``r / 2`` and a stencil of ±2 cells.
The stencil then covers 15.6 r^3 around a particle instead of 27 r^3 with cells of ``r`` (the ball
within ``r`` is 4.2 r^3): 0.58x the candidates to test, for more and shorter runs of cells.  A
rebuild of the paper tube's fluid (6,760 particles, half list, ~14 per cell of ``r``): 5.7 ms with
cells of ``r``, 5.3 ms with ``r / 2``.  On the laptop tube's sparser fluid the more and shorter runs
cost more than they save (its half list 306-320 → 366-371 us, its membrane-fluid list 494-524 →
483-506 us, against the code before both levers).  The lists are identical for any value (rows are
sorted)."""

# Cells are made this much larger than the search radius so that a rounding
# error in binning can never put two particles closer than the radius more
# than one cell apart.
_CELL_PAD = 1.0 + 1e-9


# --------------------------------------------------------------------------- #
# kernels
# --------------------------------------------------------------------------- #
@njit(cache=False)
def _cell_coords(x, origin, cell, ncell, periodic, lo, length):
    """Integer cell coordinates (n, 3) of positions ``x`` (n, dim), padded with 0."""
    n, dim = x.shape
    out = np.zeros((n, 3), dtype=np.int64)
    for i in range(n):
        for d in range(dim):
            xd = wrap(x[i, d], lo[d], length[d], periodic[d])
            c = np.int64(np.floor((xd - origin[d]) / cell[d]))
            if c < 0:
                c = 0
            elif c >= ncell[d]:
                c = ncell[d] - 1
            out[i, d] = c
    return out


@njit(cache=False)
def _bin_sources(x, coords, ncell, lo, length, periodic):
    """Counting sort of sources by cell.

    Returns ``cell_start`` (ncells + 1), ``order`` (sorted position -> source
    index, ascending within a cell) and ``xs`` (n, 3) coordinates in that
    order, wrapped into the box on periodic axes, padded with zeros beyond ``dim``.
    """
    n, dim = x.shape
    n1 = ncell[1]
    n2 = ncell[2]
    ncells = ncell[0] * n1 * n2
    cid = np.empty(n, dtype=np.int64)
    cell_start = np.zeros(ncells + 1, dtype=np.int64)
    for j in range(n):
        c = (coords[j, 0] * n1 + coords[j, 1]) * n2 + coords[j, 2]
        cid[j] = c
        cell_start[c + 1] += 1
    for c in range(ncells):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    xs = np.zeros((n, 3), dtype=np.float64)
    for j in range(n):
        k = fill[cid[j]]
        fill[cid[j]] = k + 1
        order[k] = j
        for d in range(dim):
            xs[k, d] = wrap(x[j, d], lo[d], length[d], periodic[d])
    return cell_start, order, xs


@njit(cache=False)
def _cell_order(coords, ncell):
    """Indices of the particles with cell coordinates ``coords`` sorted by cell (stable)."""
    n = coords.shape[0]
    n1 = ncell[1]
    n2 = ncell[2]
    ncells = ncell[0] * n1 * n2
    cid = np.empty(n, dtype=np.int64)
    start = np.zeros(ncells + 1, dtype=np.int64)
    for j in range(n):
        c = (coords[j, 0] * n1 + coords[j, 1]) * n2 + coords[j, 2]
        cid[j] = c
        start[c + 1] += 1
    for c in range(ncells):
        start[c + 1] += start[c]
    order = np.empty(n, dtype=np.int64)
    for j in range(n):
        order[start[cid[j]]] = j
        start[cid[j]] += 1
    return order


@njit(inline="always", cache=False)
def _fold(d, length, half, periodic):
    """Minimum image of a separation ``d`` (m) of two wrapped coordinates (``|d| <= L``).

    Same convention as :func:`pnd.solver.geometry.min_image` (``[-L/2, L/2)``)
    without its floor and division, which dominate the pair test otherwise.
    """
    if periodic:
        if d >= half:
            d -= length
        elif d < -half:
            d += length
    return d


@functools.cache
def _run_scanner(same: int, exact: bool):
    """``scan(k0, k1, i, p0, p1, p2, xs, order, L0, L1, L2, h0, h1, h2, q0, q1, q2, r2, out, base, cap, cnt)
    -> cnt``: the candidates ``k0 <= k < k1`` of one run of cells, counted from ``cnt``, for one mode
    (both constants of the compiled loop, as the per-mode loops must be: a loop testing the mode and
    the periodic flags at run time kept its branches, 1.8x slower).

    ``same``: 0 two different sets, 1 one set (``j != i``), 2 one set, half list (``j > i`` only); a
    half list skips ``j <= i`` before the distance (measured faster on the laptop and paper tubes than
    testing every candidate's distance).  ``exact``: store the first ``cap`` hits from ``out[base]``
    (an exact fill); else store into a slab row of ``cap + 1`` slots from ``out[base]``.

    The slab runs without a branch on the outcome: a hit is as likely as not to follow a miss, so a
    branch on it mispredicts about once per hit (that was half of a rebuild's time); every candidate
    is written to the row's next free slot and the slot kept only on a hit.  Slot ``cap`` of the row
    is the spare that takes the writes once the row is full (a longer row makes the caller fall back
    to two passes; with ``cap`` 0 it only counts).  The exact fill keeps its branch: a spare-slot
    write would land in the next row.
    """
    if exact:
        @njit(inline="always", cache=False)
        def scan(k0, k1, i, p0, p1, p2, xs, order, L0, L1, L2, h0, h1, h2, q0, q1, q2, r2, out, base, cap, cnt):
            for k in range(k0, k1):
                if same == 2 and order[k] <= i:
                    continue
                d0 = _fold(p0 - xs[k, 0], L0, h0, q0)
                d1 = _fold(p1 - xs[k, 1], L1, h1, q1)
                d2 = _fold(p2 - xs[k, 2], L2, h2, q2)
                if d0 * d0 + d1 * d1 + d2 * d2 < r2:
                    j = order[k]
                    if same == 1 and j == i:
                        continue
                    if cnt < cap:
                        out[base + cnt] = j
                    cnt += 1
            return cnt
    else:
        @njit(inline="always", cache=False)
        def scan(k0, k1, i, p0, p1, p2, xs, order, L0, L1, L2, h0, h1, h2, q0, q1, q2, r2, out, base, cap, cnt):
            for k in range(k0, k1):
                j = order[k]
                if same == 2 and j <= i:
                    continue
                d0 = _fold(p0 - xs[k, 0], L0, h0, q0)
                d1 = _fold(p1 - xs[k, 1], L1, h1, q1)
                d2 = _fold(p2 - xs[k, 2], L2, h2, q2)
                hit = d0 * d0 + d1 * d1 + d2 * d2 < r2
                if same == 1:
                    hit = hit & (j != i)
                out[base + min(cnt, cap)] = j
                cnt += np.int64(hit)
            return cnt
    return scan


@functools.cache
def _row_visitor(same: int, exact: bool):
    """``visit(i, x_dst, dcoords, cell_start, order, xs, ncell, noff, offs, lo3, periodic3, length3, r2,
    out, base, cap) -> count``: the neighbours of dst ``i``, counted and stored as :func:`_run_scanner`'s
    ``scan`` for the mode ``(same, exact)``.

    One mode per visitor, so that each kernel holds one inlined scan: a visitor taking the mode at run
    time held all four (count, slab and exact fill, one per ``same`` each, as constants), and compiling
    them was most of a first build's neighbour search.
    """
    scan = _run_scanner(same, exact)

    @njit(inline="always", cache=False)
    def visit(i, x_dst, dcoords, cell_start, order, xs, ncell, noff, offs, lo3, periodic3, length3, r2,
              out, base, cap):
        dim = x_dst.shape[1]
        n0 = ncell[0]
        n1 = ncell[1]
        n2 = ncell[2]
        L0 = length3[0]
        L1 = length3[1]
        L2 = length3[2]
        h0 = 0.5 * L0
        h1 = 0.5 * L1
        h2 = 0.5 * L2
        q0 = periodic3[0]
        q1 = periodic3[1]
        q2 = periodic3[2]
        p0 = wrap(x_dst[i, 0], lo3[0], L0, q0)
        p1 = wrap(x_dst[i, 1], lo3[1], L1, q1) if dim > 1 else 0.0
        p2 = wrap(x_dst[i, 2], lo3[2], L2, q2) if dim > 2 else 0.0
        # Along the last axis the stencil cells are contiguous in the cell order:
        # scan them as at most two runs of cells [s1, e1] and [s2, e2] (second one
        # empty unless the stencil wraps round a periodic axis).
        c2 = dcoords[i, 2]
        s2 = 0
        e2 = -1
        w = offs[2, noff[2] - 1]  # reach of the stencil along the last axis (cells)
        if noff[2] == n2 and offs[2, 0] == 0:  # every cell of the axis, each once (a single cell, or periodic and few)
            s1 = 0
            e1 = n2 - 1
        else:
            s1 = c2 - w
            e1 = c2 + w
            if s1 < 0:
                if q2:
                    s2 = n2 + s1
                    e2 = n2 - 1
                s1 = 0
            if e1 >= n2:
                if q2:
                    s2 = 0
                    e2 = e1 - n2
                e1 = n2 - 1
        cnt = 0
        for a in range(noff[0]):
            c0 = dcoords[i, 0] + offs[0, a]
            if c0 < 0:
                if not q0:
                    continue
                c0 += n0
            elif c0 >= n0:
                if not q0:
                    continue
                c0 -= n0
            for b in range(noff[1]):
                c1 = dcoords[i, 1] + offs[1, b]
                if c1 < 0:
                    if not q1:
                        continue
                    c1 += n1
                elif c1 >= n1:
                    if not q1:
                        continue
                    c1 -= n1
                row = (c0 * n1 + c1) * n2
                for r in range(2):
                    if r == 0:
                        k0 = cell_start[row + s1]
                        k1 = cell_start[row + e1 + 1]
                    else:
                        k0 = cell_start[row + s2]
                        k1 = cell_start[row + e2 + 1]
                    cnt = scan(k0, k1, i, p0, p1, p2, xs, order, L0, L1, L2, h0, h1, h2, q0, q1, q2, r2,
                               out, base, cap, cnt)
        return cnt

    return visit


# Destinations are visited in cell order (``dorder``) so that neighbouring
# destinations reuse the same source cells from cache; each row still goes to
# its own slot, so the result does not depend on the visiting order.  Each pass
# is made per (mode, parallel) on first use (a scene compiles only the modes it
# uses); prange is a plain range in the serial one.
@functools.cache
def _fill_kernel(same: int, parallel: bool):
    """``fill(x_dst, ..., r2, offsets, indices)``: every row into ``indices[offsets[i]:offsets[i + 1]]``, sorted."""
    visit = _row_visitor(same, True)

    @njit(parallel=parallel, cache=False)
    def fill(x_dst, dorder, dcoords, cell_start, order, xs, ncell, noff, offs, lo3, periodic3, length3, r2,
             offsets, indices):
        n = x_dst.shape[0]
        for t in numba.prange(n):
            i = dorder[t]
            s = offsets[i]
            e = offsets[i + 1]
            visit(i, x_dst, dcoords, cell_start, order, xs, ncell, noff, offs,
                  lo3, periodic3, length3, r2, indices, s, e - s)
            _sort_row(indices, s, e)

    return fill


#: gaps of :func:`_sort_row`'s Shell sort (Ciura's, then x2.25), largest first
_SHELL_GAPS = (510774, 227011, 100894, 44842, 19930, 8858, 3937, 1750, 701, 301, 132, 57, 23, 10, 4)


@njit(inline="always", cache=False)
def _sort_row(indices, s, e):
    """``indices[s:e]`` sorted in place: an insertion sort (rows are short), after a Shell sort's gapped
    passes for a row longer than 32.  Not numba's array sort: compiling its quicksort was 1.1-2.4 s
    of every first build (the laptop tube, the SPH box)."""
    if e - s > 32:
        for g in _SHELL_GAPS:
            if g < e - s:
                for a in range(s + g, e):
                    v = indices[a]
                    b = a - g
                    while b >= s and indices[b] > v:
                        indices[b + g] = indices[b]
                        b -= g
                    indices[b + g] = v
    for a in range(s + 1, e):
        v = indices[a]
        b = a - 1
        while b >= s and indices[b] > v:
            indices[b + 1] = indices[b]
            b -= 1
        indices[b + 1] = v


# One pass instead of count-then-fill, when the longest row is known to within a margin (the
# previous build's, or on a first build a bound no row can outgrow, :func:`_stencil_bound`): every row
# is written into a slab of ``cap`` slots (and a spare), counted beyond it, and compacted.  A row
# longer than ``cap`` makes the caller fall back to the two passes, the first of them this kernel
# with ``cap`` 0 (a count).
@functools.cache
def _fill_capped_kernel(same: int, parallel: bool):
    """``once(x_dst, ..., r2, cap, slab) -> counts``: row ``i`` into ``slab[i * (cap + 1):]``, counted beyond ``cap``."""
    visit = _row_visitor(same, False)

    @njit(parallel=parallel, cache=False)
    def once(x_dst, dorder, dcoords, cell_start, order, xs, ncell, noff, offs, lo3, periodic3, length3, r2,
             cap, slab):
        n = x_dst.shape[0]
        counts = np.zeros(n, dtype=np.int64)
        for t in numba.prange(n):
            i = dorder[t]
            counts[i] = visit(i, x_dst, dcoords, cell_start, order, xs, ncell, noff, offs,
                              lo3, periodic3, length3, r2, slab, i * (cap + 1), cap)
        return counts

    return once


def _compact_impl(counts, cap, slab, offsets, indices):
    n = counts.shape[0]
    for i in numba.prange(n):
        s = offsets[i]
        c = counts[i]
        for k in range(c):
            indices[s + k] = slab[i * (cap + 1) + k]
        _sort_row(indices, s, s + c)


# One Python body, two compilations: prange is a plain range in the serial one.
_compact_serial = njit(cache=False)(_compact_impl)
_compact_parallel = njit(parallel=True, cache=False)(_compact_impl)

#: largest slab (entries) of the one-pass build; beyond it the two passes use less memory
SLAB_MAX = 1 << 24


def _stencil_bound(cell_start, ncell, noff, offs) -> int:
    """The most sources in any cell's stencil (``offs``, per axis, wrapped round every axis): a bound on
    every row's length, as a destination's candidates are the sources of its cell's stencil.

    A first build's slab (:func:`build_csr`), about 4x the longest row (the stencil is 15.6 r^3, the
    ball 4.2 r^3): one pass instead of count-then-fill, and its kernel is the one later rebuilds use,
    so a first build compiles no count pass (1.3 s a list mode on the laptop tube, 3.9 s on the SPH box).
    """
    per_cell = np.diff(cell_start).reshape(int(ncell[0]), int(ncell[1]), int(ncell[2]))
    for d in range(3):
        # wrapped on every axis: a non-periodic axis only counts some far cells too (a looser bound)
        per_cell = sum(np.roll(per_cell, -int(offs[d, a]), axis=d) for a in range(int(noff[d])))
    return int(per_cell.max())


@njit(inline="always", cache=False)
def _block_max_disp2(x, x0, lo, hi):
    """Max over particles ``lo <= i < hi`` of the squared displacement ``x - x0`` (m^2), in stored
    coordinates: a particle moved by a whole box length by hand has moved (the pair loops'
    :attr:`NeighbourList.plain` rows rely on it).  Eight running maxima, one per ``i % 8``, so
    successive particles do not wait for each other's comparison (a max is exact in any order):
    1.6x faster than one running maximum on 15k particles."""
    m = np.zeros(8)
    if x.shape[1] == 3:  # written out: a loop over the axes made it 1.7x slower
        for i in range(lo, hi):
            d0 = x[i, 0] - x0[i, 0]
            d1 = x[i, 1] - x0[i, 1]
            d2 = x[i, 2] - x0[i, 2]
            m[i & 7] = max(m[i & 7], d0 * d0 + d1 * d1 + d2 * d2)
    elif x.shape[1] == 2:
        for i in range(lo, hi):
            d0 = x[i, 0] - x0[i, 0]
            d1 = x[i, 1] - x0[i, 1]
            m[i & 7] = max(m[i & 7], d0 * d0 + d1 * d1)
    else:
        for i in range(lo, hi):
            d0 = x[i, 0] - x0[i, 0]
            m[i & 7] = max(m[i & 7], d0 * d0)
    return m.max()


@njit(cache=False)
def _plain_rows(offsets, indices, x_dst, x_src, length, periodic, margin):
    """1 for each row whose entries all have ``|x_dst[i] - x_src[j]| < L/2 - margin`` (stored
    coordinates) along every periodic axis, else 0.  With ``margin`` the skin, such a row's plain
    differences stay minimum images until the next rebuild (each end moves at most ``skin / 2``):
    a pair loop may leave the minimum image out there and get the same numbers bit for bit."""
    n = offsets.shape[0] - 1
    out = np.ones(n, dtype=np.uint8)
    # axis by axis, the largest difference of each row (3.4x faster than testing every axis of
    # every entry: 0.13 ms for the paper tube's fluid list, 125k entries)
    for c in range(x_dst.shape[1]):
        if not periodic[c]:
            continue
        lim = 0.5 * length[c] - margin
        for i in range(n):
            xi = x_dst[i, c]
            worst = 0.0
            for e in range(offsets[i], offsets[i + 1]):
                worst = max(worst, abs(xi - x_src[indices[e], c]))
            if not worst < lim:
                out[i] = 0
    return out


def plain_rows(offsets, indices, x_dst, x_src, length, periodic, margin):
    """:func:`_plain_rows` (uint8 per row), all ones at once where no axis is periodic."""
    periodic = np.asarray(periodic, dtype=np.uint8).reshape(-1)
    if not periodic.any() or indices.size == 0:
        return np.ones(offsets.shape[0] - 1, dtype=np.uint8)
    return _plain_rows(offsets, indices, x_dst, x_src, np.asarray(length, dtype=np.float64).reshape(-1),
                       periodic, float(margin))


#: widening of the plain-row margin over the skin: room for the rounding of the skin check
_PLAIN_SLACK = 1.01


@njit(cache=False)
def _max_disp2(x, x0):
    """Max over particles of the squared displacement ``x - x0`` (m^2, see :func:`_block_max_disp2`)."""
    return _block_max_disp2(x, x0, 0, x.shape[0])


@njit(parallel=True, cache=False)
def _max_disp2_parallel(x, x0):
    """:func:`_max_disp2` on every thread: each takes a block of particles, then the blocks' maxima."""
    n = x.shape[0]
    T = num_threads()  # not numba.get_num_threads(): its compiled overload references print
    chunk = (n + T - 1) // T
    best = np.zeros(T)
    for t in numba.prange(T):
        best[t] = _block_max_disp2(x, x0, t * chunk, min(n, (t + 1) * chunk))
    return best.max()


# --------------------------------------------------------------------------- #
# Python drivers (no loops over particles here, only over the <= 3 axes)
# --------------------------------------------------------------------------- #
def _as_positions(x, dim, name):
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.ndim == 1 and dim == 1:
        x = x.reshape(-1, 1)
    if x.ndim != 2 or x.shape[1] != dim:
        raise ValueError(f"{name}: expected shape (n, {dim}), got {x.shape}")
    return x


def _grid(x_dst, x_src, lo, length, periodic, r, n_total):
    """Per-axis cell grid (origin, cell size, cell count), padded to 3 axes."""
    dim = lo.size
    origin = np.zeros(3)
    cell = np.ones(3)
    ncell = np.ones(3, dtype=np.int64)
    extent = np.zeros(3)
    for d in range(dim):
        # min and max propagate NaN and inf; along a periodic axis they only check (wrapping hides a NaN)
        vmin = min(x_dst[:, d].min(), x_src[:, d].min())
        vmax = max(x_dst[:, d].max(), x_src[:, d].max())
        if periodic[d]:
            origin[d] = lo[d]
            extent[d] = length[d] + 0.0 * (vmax - vmin)
        else:
            origin[d] = vmin
            extent[d] = vmax - vmin
        if not np.isfinite(extent[d]):
            # a RunError, so that a run (or an environment's step) treats it as the blow-up it is
            from pnd.errors import NeighbourError

            raise NeighbourError(f"build_csr: positions are not finite along axis {d} (NaN or inf): "
                                 f"a force blow-up or an unstable time step reached the neighbour search")
        n = math.floor(extent[d] * CELLS_PER_CUTOFF / (r * _CELL_PAD)) if extent[d] > 0 else 1
        ncell[d] = max(1, min(n, 2**40))
    # Keep the grid proportional to the particle count (a far-away outlier on a
    # non-periodic axis must not allocate a huge grid): coarsening only makes
    # cells larger, which stays correct.
    cap = 4 * n_total + 1024
    while math.prod(int(c) for c in ncell) > cap:  # Python ints: no overflow
        d = int(np.argmax(ncell))
        ncell[d] = max(1, ncell[d] // 2)
    for d in range(dim):
        cell[d] = extent[d] / ncell[d] if extent[d] > 0 else 1.0
    # Stencil offsets per axis (cells), deduped: ±CELLS_PER_CUTOFF, or, on a periodic axis with fewer
    # cells than that stencil spans, each cell once (offsets 0 … n-1, wrapped).
    w = CELLS_PER_CUTOFF
    noff = np.ones(3, dtype=np.int64)
    offs = np.zeros((3, 2 * w + 1), dtype=np.int64)
    for d in range(3):
        n = int(ncell[d])
        if n == 1:
            noff[d] = 1
        elif d < dim and periodic[d] and n < 2 * w + 1:
            noff[d] = n
            offs[d, :n] = np.arange(n)
        else:
            noff[d] = 2 * w + 1
            offs[d, :] = np.arange(-w, w + 1)
    return origin, cell, ncell, noff, offs


def build_csr(x_dst, x_src, lo, length, periodic, rcut, same, parallel=False, cap=None, half=False):
    """Radius neighbour list of ``x_src`` around ``x_dst`` as destination-major CSR.

    Parameters
    ----------
    x_dst : float64 (n_dst, dim)
        Destination positions (m).  May be unwrapped on periodic axes and may
        lie outside the box on non-periodic axes.
    x_src : float64 (n_src, dim)
        Source positions (m), same conventions.
    lo, length : float64 (dim,)
        Box lower corner and edge lengths (m); only used on periodic axes.
    periodic : uint8 (dim,)
        1 where the axis is periodic.
    rcut : float
        Search radius (m); a pair is listed when its minimum-image distance is
        strictly below ``rcut``.  Callers keep ``rcut <= length / 2`` on
        periodic axes (a larger radius still gives each minimum-image pair once).
    same : bool
        Source and destination are the same node set: ``j == i`` is excluded.
    parallel : bool
        Run the count and fill passes with ``numba.prange`` over destinations
        (worth it for large sets only; the result is identical).
    cap : int or None
        Expected longest row (``None``: a bound from the cell counts, about
        4x the longest).  The rows are found in one pass into a slab of
        ``cap`` slots each and compacted (half the distance tests of
        count-then-fill); if a row turns out longer, or the slab would exceed
        :data:`SLAB_MAX` entries, the two passes run.  The result is the same
        either way.
    half : bool
        With ``same``: list each pair once, as ``j`` in the row of ``i < j``
        (a half list, for loops that write both ends of a pair).  The
        candidates ``j <= i`` are dropped before their distance is computed.

    Returns
    -------
    offsets : int64 (n_dst + 1,)
    indices : int64 (nnz,)
        Neighbours of ``i`` are ``indices[offsets[i]:offsets[i + 1]]``, sorted
        ascending.
    """
    lo = np.ascontiguousarray(lo, dtype=np.float64).reshape(-1)
    length = np.ascontiguousarray(length, dtype=np.float64).reshape(-1)
    periodic = np.ascontiguousarray(periodic, dtype=np.uint8).reshape(-1)
    dim = lo.size
    if length.size != dim or periodic.size != dim or dim not in (1, 2, 3):
        raise ValueError("build_csr: lo, length and periodic must have the same 1-3 entries")
    x_dst = _as_positions(x_dst, dim, "x_dst")
    x_src = x_dst if (x_src is x_dst) else _as_positions(x_src, dim, "x_src")
    rcut = float(rcut)
    if not rcut > 0.0:
        raise ValueError(f"build_csr: rcut must be positive, got {rcut}")
    same = bool(same)
    if same and x_src.shape[0] != x_dst.shape[0]:
        raise ValueError("build_csr: same=True needs equally many sources and destinations")
    if half and not same:
        raise ValueError("build_csr: half=True lists each pair of one set once; it needs same=True")
    mode = 2 if half else int(same)
    n_dst, n_src = x_dst.shape[0], x_src.shape[0]
    if n_dst == 0 or n_src == 0:
        return np.zeros(n_dst + 1, dtype=np.int64), np.empty(0, dtype=np.int64)

    origin, cell, ncell, noff, offs = _grid(x_dst, x_src, lo, length, periodic, rcut,
                                            n_src + n_dst)
    per = periodic.astype(np.uint8)
    scoords = _cell_coords(x_src, origin, cell, ncell, per, lo, length)
    dcoords = scoords if (x_src is x_dst) else _cell_coords(x_dst, origin, cell, ncell, per,
                                                            lo, length)
    cell_start, order, xs = _bin_sources(x_src, scoords, ncell, lo, length, per)
    dorder = order if (x_src is x_dst) else _cell_order(dcoords, ncell)

    periodic3 = np.zeros(3, dtype=np.uint8)
    periodic3[:dim] = per
    length3 = np.ones(3)
    length3[:dim] = length
    lo3 = np.zeros(3)
    lo3[:dim] = lo
    r2 = rcut * rcut
    if cap is None:  # a first build: a cap no row outgrows, so that it takes one pass too
        cap = _stencil_bound(cell_start, ncell, noff, offs)
    cap = int(cap)
    if not (0 < cap and n_dst * (cap + 1) <= SLAB_MAX):
        cap = 0  # too large a slab: the same kernel only counts (each row's one slot is its spare)
    slab = np.empty(n_dst * (cap + 1), dtype=np.int64)
    counts = _fill_capped_kernel(mode, parallel)(x_dst, dorder, dcoords, cell_start, order, xs, ncell, noff,
                                                 offs, lo3, periodic3, length3, r2, cap, slab)
    if counts.max() <= cap:
        offsets = np.zeros(n_dst + 1, dtype=np.int64)
        np.cumsum(counts, out=offsets[1:])
        indices = np.empty(offsets[-1], dtype=np.int64)
        (_compact_parallel if parallel else _compact_serial)(counts, cap, slab, offsets, indices)
        return offsets, indices
    # a row outgrew the slab: its counts are exact (counted beyond cap), so only the fill is left
    del slab
    fill = _fill_kernel(mode, parallel)
    offsets = np.zeros(n_dst + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    indices = np.empty(offsets[-1], dtype=np.int64)
    fill(x_dst, dorder, dcoords, cell_start, order, xs, ncell, noff, offs, lo3, periodic3, length3, r2,
         offsets, indices)
    return offsets, indices


TIGHTEN = False
"""Whether a :class:`NeighbourList` hands its pair loops, every tick, only the entries within its cutoff
(:meth:`NeighbourList.tighten`) instead of every entry within cutoff + skin (the default of
``Simulation(tighten=...)``, which sets it per scene).

Why: a pair loop tests each entry's distance against the cutoff, and in a fluid that has moved off its
lattice which entries pass is a coin toss, so the branch mispredicts on a large share of them (a skin of
0.2 puts 42 % of a 3D list beyond the cutoff).  On the paper tube after 2 s of contraction the summation
density pass took 3.4-3.9 ms per tick over the list with skin against 1.4 ms over a list without it, the
same pairs.  A tightening pass writes every entry and keeps it on a hit (no branch, as the build), once per
tick for all the list's users.  The loops then visit the same pairs in the same order, so they give the
same numbers bit for bit, also threaded (the Newton passes split their blocks by the list's build).  Off by
default: where the particles sit still (the SPH box on its jittered lattice) the loops lose little to the
entries beyond the cutoff (2.5 ns each) and the extra pass costs more (2.2 against 2.8 ms per tick of the
15k box, one thread).  The flagship turns it on for its paper tube, whose contracting ticks run 1.34x faster
with it (``benchmarks/bench_episode_ticks.py``, at rest 1.12-1.18x)."""

#: relative widening of the squared cutoff of :meth:`NeighbourList.tighten`: a pair a loop accepts
#: (``r^2 < rc^2``, its own rounding of ``r^2``) is never dropped; the loops still test their own cutoff
_TIGHT_SLACK = 1e-9


@functools.cache
def _tighten_kernels(dim: int, parallel_img: bool = False):
    """``(images, serial, rows, copy)``: the tightening passes of :meth:`NeighbourList.tighten` for ``dim``.

    ``images`` keeps the entries of the rows not marked plain (those that need the minimum image) in place
    in ``buf`` at their build offsets and their counts in ``cnt``; ``serial`` then writes the kept entries
    of every row into ``ind`` from its start (``off`` the new offsets), copying those rows; ``rows`` does
    the plain rows in place in ``buf`` (threaded over rows), and ``copy`` moves everything into the new CSR
    (threaded).  An entry is written, then kept on a hit (``w += hit``): no branch on the outcome.
    """
    # each axis written out, r^2 in one expression, and the rows that need the minimum image (a few in a
    # hundred) in a pass of their own: on the paper tube's fluid list (325k entries) a tuple from the loops'
    # separation indexed in a loop took 1.46 ms, r^2 summed axis by axis 1.11, both row kinds in one loop
    # 1.02 (LLVM then compiles the plain loop worse), this 0.81; one loop per dimension keeps r^2 one
    # expression.  The image is folded without a branch (``Lp`` is the length on a periodic axis, 0 on the
    # others; for a pair within the cutoff the same arithmetic as :func:`pnd.periodic.min_image`): no
    # faster than ``min_image`` in the SPH box (its 2,905 such rows, 38k entries: 0.30 against 0.27 ms,
    # 7-8 ns an entry either way, against 2.3 in the plain rows; why, not found)
    def make_run(img):
        if dim == 3:
            @njit(inline="always", cache=False)
            def run(i, v_off, v_ind, xs, Lp, inv, rc2, out, w, p0, p1, p2):
                for e in range(v_off[i], v_off[i + 1]):
                    j = v_ind[e]
                    d0 = p0 - xs[j, 0]
                    d1 = p1 - xs[j, 1]
                    d2 = p2 - xs[j, 2]
                    if img:
                        d0 -= Lp[0] * np.floor(d0 * inv[0] + 0.5)
                        d1 -= Lp[1] * np.floor(d1 * inv[1] + 0.5)
                        d2 -= Lp[2] * np.floor(d2 * inv[2] + 0.5)
                    out[w] = j
                    w += np.int64(d0 * d0 + d1 * d1 + d2 * d2 < rc2)
                return w
        elif dim == 2:
            @njit(inline="always", cache=False)
            def run(i, v_off, v_ind, xs, Lp, inv, rc2, out, w, p0, p1, p2):
                for e in range(v_off[i], v_off[i + 1]):
                    j = v_ind[e]
                    d0 = p0 - xs[j, 0]
                    d1 = p1 - xs[j, 1]
                    if img:
                        d0 -= Lp[0] * np.floor(d0 * inv[0] + 0.5)
                        d1 -= Lp[1] * np.floor(d1 * inv[1] + 0.5)
                    out[w] = j
                    w += np.int64(d0 * d0 + d1 * d1 < rc2)
                return w
        else:
            @njit(inline="always", cache=False)
            def run(i, v_off, v_ind, xs, Lp, inv, rc2, out, w, p0, p1, p2):
                for e in range(v_off[i], v_off[i + 1]):
                    j = v_ind[e]
                    d0 = p0 - xs[j, 0]
                    if img:
                        d0 -= Lp[0] * np.floor(d0 * inv[0] + 0.5)
                    out[w] = j
                    w += np.int64(d0 * d0 < rc2)
                return w
        return run

    run_plain, run_img = make_run(False), make_run(True)

    @njit(inline="always", cache=False)
    def at(xd, i):
        return xd[i, 0], (xd[i, 1] if dim > 1 else 0.0), (xd[i, 2] if dim > 2 else 0.0)

    @njit(parallel=parallel_img, cache=False)
    def images(v_off, v_ind, img_rows, xd, xs, Lp, inv, rc2, buf, cnt):
        for r in numba.prange(img_rows.shape[0]):
            i = img_rows[r]
            p0, p1, p2 = at(xd, i)
            cnt[i] = run_img(i, v_off, v_ind, xs, Lp, inv, rc2, buf, v_off[i], p0, p1, p2) - v_off[i]

    @njit(cache=False)
    def serial(v_off, v_ind, plain, xd, xs, rc2, off, ind, buf, cnt):
        n = v_off.shape[0] - 1
        w = 0
        off[0] = 0
        for i in range(n):
            if plain[i]:
                p0, p1, p2 = at(xd, i)
                w = run_plain(i, v_off, v_ind, xs, xs[:0, 0], xs[:0, 0], rc2, ind, w, p0, p1, p2)
            else:  # found by ``images``
                s = v_off[i]
                for k in range(cnt[i]):
                    ind[w + k] = buf[s + k]
                w += cnt[i]
            off[i + 1] = w

    @njit(parallel=True, cache=False)
    def rows(v_off, v_ind, plain, xd, xs, rc2, buf, cnt):
        n = v_off.shape[0] - 1
        for i in numba.prange(n):
            if plain[i]:
                p0, p1, p2 = at(xd, i)
                cnt[i] = run_plain(i, v_off, v_ind, xs, xs[:0, 0], xs[:0, 0], rc2, buf, v_off[i], p0, p1, p2) - v_off[i]

    @njit(parallel=True, cache=False)
    def copy(v_off, buf, off, ind):
        n = v_off.shape[0] - 1
        for i in numba.prange(n):
            s = v_off[i]
            t = off[i]
            for k in range(off[i + 1] - t):
                ind[t + k] = buf[s + k]

    return images, serial, rows, copy


def _init_tight(nl):
    nl.tight = bool(TIGHTEN)
    nl.verlet_offsets = nl.verlet_indices = nl.verlet_plain = None
    nl._tight_off = nl._tight_ind = nl._tight_buf = nl._tight_cnt = None
    nl._img_rows = nl._img_of = None


def _tighten(nl, x_dst, x_src, length, periodic):
    """``(offsets, indices)``: the entries of ``nl``'s build within its cutoff at these positions (m)."""
    v_off, v_ind, plain = nl.verlet_offsets, nl.verlet_indices, nl.verlet_plain
    n = v_off.shape[0] - 1
    m = v_ind.shape[0]
    if nl._tight_off is None or nl._tight_off.shape[0] != n + 1 or nl._tight_ind.shape[0] < m:
        nl._tight_off = np.empty(n + 1, dtype=np.int64)
        nl._tight_ind = np.empty(m, dtype=np.int64)
        nl._tight_cnt = np.zeros(n, dtype=np.int64)
    if nl._tight_buf is None or nl._tight_buf.shape[0] < m:
        nl._tight_buf = np.empty(m, dtype=np.int64)
    if nl._img_of is not plain:  # the rows that need the minimum image, once per build
        nl._img_rows = np.flatnonzero(plain == 0).astype(np.int64)
        nl._img_of = plain
    off, ind, buf, cnt = nl._tight_off, nl._tight_ind, nl._tight_buf, nl._tight_cnt
    if m == 0:
        off[:] = 0
        return off, ind[:0]
    length = np.asarray(length, dtype=np.float64).reshape(-1)
    periodic = np.asarray(periodic, dtype=np.uint8).reshape(-1)
    rc2 = nl.rcut * nl.rcut * (1.0 + _TIGHT_SLACK)
    threaded = nl.parallel and numba.get_num_threads() > 1
    images, serial, rows, copy = _tighten_kernels(length.size, threaded)
    if nl._img_rows.size:
        Lp = np.where(periodic != 0, length, 0.0)
        inv = 1.0 / np.where(length > 0, length, 1.0)
        images(v_off, v_ind, nl._img_rows, x_dst, x_src, Lp, inv, rc2, buf, cnt)
    if threaded:
        rows(v_off, v_ind, plain, x_dst, x_src, rc2, buf, cnt)
        off[0] = 0
        np.cumsum(cnt, out=off[1:])
        copy(v_off, buf, off, ind)
    else:
        serial(v_off, v_ind, plain, x_dst, x_src, rc2, off, ind, buf, cnt)
    return off, ind[:off[n]]


class NeighbourList:
    """A reusable Verlet list with skin.

    The list is built with radius ``rcut + skin`` (m) and rebuilt only when some
    particle of either set has moved more than ``skin / 2`` (m, in stored
    coordinates: moving a particle by a box length by hand is a move) since the
    last build, or when the set sizes or the box changed.  Between builds it
    therefore still holds every pair closer than ``rcut``; pair loops must test
    the actual distance against ``rcut``.

    ``offsets`` and ``indices`` are what the pair loops walk: with :data:`TIGHTEN` (``tight``), the
    entries within ``rcut`` at the positions of the last :meth:`tighten` (the scheduler's neighbour step
    calls it every tick, after any rebuild), else the whole build; ``verlet_offsets`` and
    ``verlet_indices`` hold the build, every pair within ``rcut + margin``.

    ``plain`` (uint8 per row, :func:`plain_rows`) marks the rows whose stored
    coordinate differences are minimum images until the next build, so the
    pair loops leave the minimum image out there (same numbers; 14 % off the
    SPH box's force pass, where 81 % of the half list's rows are plain).

    With ``half`` (one set with itself) each pair is listed once, in the row
    of its lower index (:func:`build_csr`); the scheduler asks for it when
    every kind that uses the list writes both ends of a pair.

    ``parallel``: the build and the skin check run threaded while numba has more than one thread
    (the results are the same either way).  ``tight``: :meth:`tighten` keeps the entries within ``rcut``
    (``None``: :data:`TIGHTEN`; ``Simulation(tighten=...)`` sets it on every list of a scene).

    ``skin`` is a fraction of ``rcut`` (dimensionless), as ``Simulation(skin=...)``'s: the list is
    built with radius ``rcut + margin``, ``margin = skin * rcut`` (m).

    Attributes: ``rcut`` (m), ``skin`` (fraction), ``margin`` (m), ``same``, ``half``, ``parallel``,
    ``offsets``, ``indices`` (CSR as from :func:`build_csr`, tightened, ``None`` before
    the first build), ``verlet_offsets``, ``verlet_indices``, ``plain``, ``tight`` and ``n_builds``.
    """

    def __init__(self, rcut, skin, same, parallel=False, half=False, tight=None):
        rcut = float(rcut)
        skin = float(skin)
        if not rcut > 0.0:
            raise ValueError(f"NeighbourList: rcut must be positive, got {rcut}")
        if not skin >= 0.0:
            raise ValueError(f"NeighbourList: skin must be >= 0 (a fraction of rcut), got {skin}")
        self.rcut = rcut
        self.skin = skin
        self.margin = skin * rcut
        self.same = bool(same)
        if half and not self.same:
            raise ValueError("NeighbourList: a half list joins one set to itself (same=True)")
        self.half = bool(half)
        self.parallel = bool(parallel)
        self.offsets = None
        self.indices = None
        self.plain = None
        self.n_builds = 0
        _init_tight(self)
        if tight is not None:
            self.tight = bool(tight)
        self._cap = None
        self._x_dst0 = None
        self._x_src0 = None
        self._length0 = None
        self._periodic0 = None

    def needs_rebuild(self, x_dst, x_src, length, periodic) -> bool:
        """True if never built, sizes/box changed, or a particle moved more than ``skin/2`` (m)."""
        if self.offsets is None:
            return True
        length = np.asarray(length, dtype=np.float64).reshape(-1)
        periodic = np.asarray(periodic, dtype=np.uint8).reshape(-1)
        if not (np.array_equal(length, self._length0) and np.array_equal(periodic, self._periodic0)):
            return True
        dim = length.size
        x_dst = _as_positions(x_dst, dim, "x_dst")
        if x_dst.shape != self._x_dst0.shape:
            return True
        lim2 = (0.5 * self.margin) ** 2
        if x_dst.shape[0] and _max_disp2(x_dst, self._x_dst0) > lim2:
            return True
        if x_src is x_dst and self._x_src0 is self._x_dst0:
            return False  # one array for both sets, now and at the build
        x_src = _as_positions(x_src, dim, "x_src")
        if x_src.shape != self._x_src0.shape:
            return True
        return bool(x_src.shape[0] and _max_disp2(x_src, self._x_src0) > lim2)

    def stale(self, x_dst, x_src, length, periodic) -> bool:
        """The per-tick check of a scheduler whose box and set sizes are fixed.

        True if never built or a particle moved more than ``skin/2`` (m, stored coordinates).
        Skips the argument normalisation of :meth:`needs_rebuild` (a few
        microseconds per call, which dominate small scenes).
        """
        if self.offsets is None:
            return True
        lim2 = (0.5 * self.margin) ** 2
        disp2 = _max_disp2_parallel if (self.parallel and numba.get_num_threads() > 1) else _max_disp2
        if x_dst.shape[0] and disp2(x_dst, self._x_dst0) > lim2:
            return True
        if self._x_src0 is self._x_dst0:
            return False
        return bool(x_src.shape[0] and disp2(x_src, self._x_src0) > lim2)

    def update(self, x_dst, x_src, lo, length, periodic, force=False) -> bool:
        """Rebuild the list (radius ``rcut + skin``, m) if needed (or ``force``); return True if rebuilt."""
        if not force and not self.needs_rebuild(x_dst, x_src, length, periodic):
            return False
        self.offsets, self.indices = build_csr(x_dst, x_src, lo, length, periodic,
                                               self.rcut + self.margin, self.same,
                                               self.parallel and numba.get_num_threads() > 1, cap=self._cap,
                                               half=self.half)
        # the next build's slab: the longest row now plus a margin for the particles that gather
        # while they move less than the skin (a longer row only costs the two-pass fallback)
        longest = int(np.diff(self.offsets).max()) if self.offsets.size > 1 else 0
        self._cap = longest + max(4, longest // 4)
        length = np.asarray(length, dtype=np.float64).reshape(-1)
        dim = length.size
        self._x_dst0 = _as_positions(x_dst, dim, "x_dst").copy()
        self._x_src0 = (self._x_dst0 if x_src is x_dst
                        else _as_positions(x_src, dim, "x_src").copy())
        self.plain = plain_rows(self.offsets, self.indices, self._x_dst0, self._x_src0, length, periodic,
                                _PLAIN_SLACK * self.margin)
        self._length0 = length.copy()
        self._periodic0 = np.asarray(periodic, dtype=np.uint8).reshape(-1).copy()
        self.n_builds += 1
        self.verlet_offsets, self.verlet_indices, self.verlet_plain = self.offsets, self.indices, self.plain
        self.tighten(self._x_dst0, self._x_src0, length, self._periodic0)
        return True

    def mean_neighbours(self) -> float:
        """Average number of neighbours per destination within ``rcut + skin`` (a half list's pairs count
        at both ends, so the figure does not depend on how the list is stored)."""
        off, ind = (self.verlet_offsets, self.verlet_indices) if self.verlet_offsets is not None else (self.offsets, self.indices)
        if off is None or off.size <= 1:
            return 0.0
        return (2.0 if self.half else 1.0) * float(ind.size) / float(off.size - 1)

    def tighten(self, x_dst, x_src, length, periodic) -> None:
        """Point ``offsets`` and ``indices`` at the build's entries within ``rcut`` (m) at these positions (m)
        (:data:`TIGHTEN`); the pair loops then walk only those.  Call it whenever the positions change and
        before any pair loop runs on them: every tick (the scheduler's neighbour step), after a rebuild
        (:meth:`update` does).  Without ``tight``, or before the first build, it does nothing."""
        if self.tight and self.verlet_offsets is not None:
            self.offsets, self.indices = _tighten(self, x_dst, x_src, length, periodic)

    def full(self):
        """``(offsets, indices)`` listing every pair at both ends (for a half list, both halves merged;
        rows sorted); the list itself otherwise.  For passes run on request, such as energies."""
        if not self.half:
            return self.offsets, self.indices
        rt_off, rt_ind = _transpose_csr(self.offsets, self.indices, self.offsets.size - 1)
        return _merge_rows(rt_off, rt_ind, self.offsets, self.indices)


@njit(cache=False)
def _transpose_csr(offsets, indices, n_src):
    """The CSR of the reverse direction: for every source ``j`` (``n_src`` of them) the destinations ``i``
    that list it, sorted."""
    n_dst = offsets.shape[0] - 1
    counts = np.zeros(n_src + 1, dtype=np.int64)
    for e in range(indices.shape[0]):
        counts[indices[e] + 1] += 1
    for j in range(n_src):
        counts[j + 1] += counts[j]
    out = np.empty(indices.shape[0], dtype=np.int64)
    fill = counts[:-1].copy()
    for i in range(n_dst):  # ascending i: each reverse row comes out sorted
        for e in range(offsets[i], offsets[i + 1]):
            j = indices[e]
            out[fill[j]] = i
            fill[j] += 1
    return counts, out


@njit(cache=False)
def _merge_rows(oa, ia, ob, ib):
    """Row by row concatenation of two CSR lists with equally many rows (``a``'s entries first)."""
    n = oa.shape[0] - 1
    off = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        off[i + 1] = off[i] + (oa[i + 1] - oa[i]) + (ob[i + 1] - ob[i])
    out = np.empty(off[n], dtype=np.int64)
    for i in range(n):
        k = off[i]
        for e in range(oa[i], oa[i + 1]):
            out[k] = ia[e]
            k += 1
        for e in range(ob[i], ob[i + 1]):
            out[k] = ib[e]
            k += 1
    return off, out


class TransposedList:
    """The reverse direction of a :class:`NeighbourList` between two different sets, without a second search.

    Holds the same pairs as ``forward`` with source and destination swapped; it is rebuilt (an O(entries)
    transposition) whenever ``forward`` was rebuilt, so it must be updated after it.  Same interface as
    :class:`NeighbourList` for the scheduler (``stale``, ``update``, ``offsets``, ``indices``).
    """

    def __init__(self, forward: NeighbourList):
        if forward.same:
            raise ValueError("TransposedList: the forward list joins a set to itself; it is its own transpose")
        self.forward = forward
        self.rcut, self.skin, self.same, self.parallel = forward.rcut, forward.skin, False, forward.parallel
        self.margin = forward.margin
        self.half = False
        self.offsets = None
        self.indices = None
        self.plain = None
        self.n_builds = 0
        _init_tight(self)
        self.tight = forward.tight
        self._seen = -1

    def stale(self, x_dst, x_src, length, periodic) -> bool:
        return self.offsets is None or self._seen != self.forward.n_builds

    def needs_rebuild(self, x_dst, x_src, length, periodic) -> bool:
        return self.stale(x_dst, x_src, length, periodic)

    def update(self, x_dst, x_src, lo, length, periodic, force=False) -> bool:
        if not force and not self.stale(x_dst, x_src, length, periodic):
            return False
        fw = self.forward
        if fw.offsets is None:
            fw.update(x_src, x_dst, lo, length, periodic, force=True)
        # the forward list's sources are this list's destinations; its build, not its tightened entries
        self.offsets, self.indices = _transpose_csr(fw.verlet_offsets, fw.verlet_indices, np.asarray(x_dst).shape[0])
        # the forward build's positions: what the forward list's skin check measures moves from
        self.plain = plain_rows(self.offsets, self.indices, fw._x_src0, fw._x_dst0, fw._length0, fw._periodic0,
                                _PLAIN_SLACK * self.margin)
        self._seen = fw.n_builds
        self.n_builds += 1
        self.verlet_offsets, self.verlet_indices, self.verlet_plain = self.offsets, self.indices, self.plain
        self.tighten(x_dst, x_src, length, periodic)
        return True

    mean_neighbours = NeighbourList.mean_neighbours
    tighten = NeighbourList.tighten
