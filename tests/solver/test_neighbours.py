"""Cell-list neighbour search against an O(N^2) brute force."""
import numpy as np
import pytest

from pnd.solver.neighbours import NeighbourList, build_csr


def brute_csr(x_dst, x_src, length, periodic, rcut, same, half=False):
    """Reference CSR: minimum-image distance < rcut, j == i excluded when same (only j > i if half)."""
    x_dst = np.asarray(x_dst, float)
    x_src = np.asarray(x_src, float)
    n_dst, dim = x_dst.shape
    r2 = np.zeros((n_dst, x_src.shape[0]))
    for d in range(dim):  # sequential sum over axes, as in the kernel
        dd = x_dst[:, None, d] - x_src[None, :, d]
        if periodic[d]:
            dd = dd - length[d] * np.floor(dd / length[d] + 0.5)
        r2 = r2 + dd * dd
    mask = r2 < rcut * rcut
    if same:
        np.fill_diagonal(mask, False)
    if half:
        mask = np.triu(mask, 1)
    counts = mask.sum(axis=1)
    offsets = np.zeros(n_dst + 1, dtype=np.int64)
    offsets[1:] = np.cumsum(counts)
    indices = np.nonzero(mask)[1].astype(np.int64)  # row-major: sorted by j within a row
    return offsets, indices


def check(x_dst, x_src, lo, length, periodic, rcut, same):
    lo = np.asarray(lo, float)
    length = np.asarray(length, float)
    per = np.asarray(periodic, dtype=np.uint8)
    ref_o, ref_i = brute_csr(x_dst, x_src, length, per, rcut, same)
    out = {}
    longest = int(np.diff(ref_o).max()) if ref_o.size > 1 else 0
    # cap: the one-pass build with a slab per row; one slot short of the longest row must fall back
    for parallel in (False, True):
        for cap in (None, longest, longest - 1, longest + 7):
            o, i = build_csr(x_dst, x_src, lo, length, per, rcut, same, parallel=parallel, cap=cap)
            assert o.dtype == np.int64 and i.dtype == np.int64
            np.testing.assert_array_equal(o, ref_o)
            np.testing.assert_array_equal(i, ref_i)
        out[parallel] = (o, i)
    np.testing.assert_array_equal(out[False][0], out[True][0])
    np.testing.assert_array_equal(out[False][1], out[True][1])
    if same:  # the half list: each pair once, in the row of its lower index
        half_o, half_i = brute_csr(x_dst, x_src, length, per, rcut, same, half=True)
        assert half_i.size * 2 == ref_i.size
        longest = int(np.diff(half_o).max()) if half_o.size > 1 else 0
        for parallel in (False, True):
            for cap in (None, longest, longest - 1, longest + 7):
                o, i = build_csr(x_dst, x_src, lo, length, per, rcut, same, parallel=parallel, cap=cap, half=True)
                np.testing.assert_array_equal(o, half_o)
                np.testing.assert_array_equal(i, half_i)
        nl = NeighbourList(rcut, 0.0, same=True, half=True)
        nl.update(x_dst, x_dst, lo, length, per)
        assert nl.mean_neighbours() == pytest.approx(ref_i.size / len(x_dst))
        fo, fi = nl.full()  # both halves merged: the full list again
        np.testing.assert_array_equal(fo, ref_o)
        np.testing.assert_array_equal(fi, ref_i)
    return ref_o, ref_i


PERIODIC_CASES = {
    1: [(False,), (True,)],
    2: [(False, False), (True, True), (True, False), (False, True)],
    3: [(False, False, False), (True, True, True), (True, False, False), (False, True, True)],
}
CASES = [(dim, per) for dim, pers in PERIODIC_CASES.items() for per in pers]


@pytest.mark.parametrize("dim,periodic", CASES)
@pytest.mark.parametrize("same", [True, False])
def test_matches_brute_force(dim, periodic, same):
    rng = np.random.default_rng(1000 * dim + 10 * sum(periodic) + same)
    n = {1: 300, 2: 500, 3: 700}[dim]
    lo = rng.uniform(-1.0, 1.0, dim)
    length = rng.uniform(0.8, 1.5, dim)
    rcut = {1: 0.02, 2: 0.07, 3: 0.15}[dim]
    x_dst = lo + rng.random((n, dim)) * length
    x_src = x_dst if same else lo + rng.random((n // 2 + 7, dim)) * length
    o, i = check(x_dst, x_src, lo, length, periodic, rcut, same)
    assert i.size > n  # the test is not vacuous


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_outside_box_non_periodic(dim):
    """Non-periodic axes: the grid follows the particles, not the box."""
    rng = np.random.default_rng(7 + dim)
    lo = np.zeros(dim)
    length = np.ones(dim)
    n = 400
    x = rng.uniform(-0.5, 1.5, (n, dim))  # many particles outside [0, 1)
    x[:5] = rng.uniform(3.0, 3.05, (5, dim))  # a far-away clump
    rcut = {1: 0.01, 2: 0.06, 3: 0.2}[dim]
    check(x, x, lo, length, (False,) * dim, rcut, True)
    y = rng.uniform(-2.0, -0.3, (50, dim))  # src entirely outside, on one side
    check(x, y, lo, length, (False,) * dim, 1.5 * rcut, False)
    # mixed: first axis periodic, the others left the box
    per = (True,) + (False,) * (dim - 1)
    check(x, x, lo, length, per, rcut, True)


@pytest.mark.parametrize("dim,periodic", [(1, (True,)), (2, (True, True)), (3, (True, False, True))])
def test_unwrapped_positions(dim, periodic):
    """Periodic axes: stored positions may be several box lengths outside the box."""
    rng = np.random.default_rng(42 + dim)
    lo = np.full(dim, -0.3)
    length = np.array([1.0, 0.7, 1.2][:dim])
    n = 500
    x = lo + rng.random((n, dim)) * length
    shift = rng.integers(-3, 4, (n, dim)) * length * np.asarray(periodic)
    xu = x + shift
    rcut = {1: 0.01, 2: 0.05, 3: 0.15}[dim]
    o_ref, i_ref = check(x, x, lo, length, periodic, rcut, True)
    o, i = check(xu, xu, lo, length, periodic, rcut, True)
    np.testing.assert_array_equal(o, o_ref)
    np.testing.assert_array_equal(i, i_ref)
    check(xu, x[::3], lo, length, periodic, rcut, False)


@pytest.mark.parametrize("frac", [0.49, 0.5, 0.3])
def test_few_cells_on_periodic_axis(frac):
    """rcut near L/2 gives 2 cells (or 1, 3) along an axis: no pair counted twice."""
    rng = np.random.default_rng(3)
    lo = np.zeros(3)
    length = np.array([1.0, 4.0, 4.0])
    x = rng.random((300, 3)) * length
    rcut = frac * length[0]
    o, i = check(x, x, lo, length, (True, True, False), rcut, True)
    for r in range(x.shape[0]):  # no duplicates in any row
        row = i[o[r]:o[r + 1]]
        assert np.all(np.diff(row) > 0)
    # 1D: all particles within L/2 of each other along a 2-cell axis
    x1 = rng.random((60, 1))
    check(x1, x1, [0.0], [1.0], (True,), 0.499, True)
    check(x1, x1[:10], [0.0], [1.0], (True,), 0.45, False)


@pytest.mark.parametrize("cells", [1, 2, 3])
@pytest.mark.parametrize("frac", [0.49, 0.41, 0.3, 0.23, 0.17])
def test_cells_per_cutoff(monkeypatch, cells, frac):
    """Any number of cells per cutoff gives the brute-force lists, also where a periodic axis has fewer
    cells than the stencil spans (it is then scanned once) and on open axes of a few cells."""
    import pnd.solver.neighbours as nb

    monkeypatch.setattr(nb, "CELLS_PER_CUTOFF", cells)
    rng = np.random.default_rng(7)
    length = np.array([1.0, 1.3, 2.0])
    x = rng.random((250, 3)) * length
    rcut = frac * length[0]
    check(x, x, np.zeros(3), length, (True, False, True), rcut, True)
    check(x, x[:70] + 0.1, np.zeros(3), length, (True, True, False), rcut, False)
    x2 = rng.random((120, 2)) * length[:2]
    check(x2, x2, np.zeros(2), length[:2], (True, True), rcut, True)


def test_far_outlier_does_not_blow_up_grid():
    """A particle far outside a non-periodic box coarsens the grid instead of allocating it."""
    rng = np.random.default_rng(9)
    x = rng.random((500, 3))
    x[0] = (1e6, -1e6, 1e6)
    x[1] = x[0] + 0.01
    check(x, x, np.zeros(3), np.ones(3), (False, False, False), 0.1, True)
    check(x, x, np.zeros(3), np.ones(3), (True, False, False), 0.1, True)


def test_empty_and_single():
    lo, length, per = np.zeros(2), np.ones(2), np.array([1, 0], np.uint8)
    e = np.empty((0, 2))
    one = np.array([[0.5, 0.5]])
    for parallel in (False, True):
        o, i = build_csr(e, e, lo, length, per, 0.1, True, parallel)
        assert o.shape == (1,) and o[0] == 0 and i.size == 0
        o, i = build_csr(one, e, lo, length, per, 0.1, False, parallel)
        np.testing.assert_array_equal(o, [0, 0])
        assert i.size == 0
        o, i = build_csr(e, one, lo, length, per, 0.1, False, parallel)
        np.testing.assert_array_equal(o, [0])
        o, i = build_csr(one, one, lo, length, per, 0.1, True, parallel)
        np.testing.assert_array_equal(o, [0, 0])
        assert i.size == 0
        o, i = build_csr(one, one, lo, length, per, 0.1, False, parallel)
        np.testing.assert_array_equal(o, [0, 1])
        np.testing.assert_array_equal(i, [0])
    nl = NeighbourList(0.1, 0.2, same=True)  # skin: a fraction of rcut, 0.02 m
    assert nl.update(e, e, lo, length, per) is True
    assert nl.update(e, e, lo, length, per) is False
    assert nl.mean_neighbours() == 0.0
    nl = NeighbourList(0.1, 0.2, same=True)  # skin: a fraction of rcut, 0.02 m
    assert nl.update(one, one, lo, length, per)
    assert nl.offsets.tolist() == [0, 0] and nl.mean_neighbours() == 0.0


def pairs(o, i):
    rows = np.repeat(np.arange(o.size - 1), np.diff(o))
    return set(zip(rows.tolist(), i.tolist()))


@pytest.mark.parametrize("same", [True, False])
def test_neighbour_list_skin(same):
    rng = np.random.default_rng(11)
    lo = np.zeros(3)
    length = np.array([1.0, 1.0, 1.5])
    per = np.array([1, 1, 0], np.uint8)
    rcut, skin = 0.1, 0.04
    x = rng.random((800, 3)) * length
    y = x if same else rng.random((500, 3)) * length
    nl = NeighbourList(rcut, skin / rcut, same=same, tight=True)
    assert nl.needs_rebuild(x, y, length, per)
    assert nl.update(x, y, lo, length, per) is True
    assert nl.n_builds == 1
    o_full, i_full = brute_csr(x, y, length, per, rcut + nl.margin, same)
    np.testing.assert_array_equal(nl.verlet_offsets, o_full)
    np.testing.assert_array_equal(nl.verlet_indices, i_full)
    assert nl.mean_neighbours() == pytest.approx(i_full.size / x.shape[0])
    # what the pair loops walk: the build's entries within rcut (neighbours.TIGHTEN), in the build's order
    o_in, i_in = brute_csr(x, y, length, per, rcut, same)
    np.testing.assert_array_equal(nl.offsets, o_in)
    np.testing.assert_array_equal(nl.indices, i_in)

    # every particle moves by < skin/2 (random directions, some across the periodic seam)
    def move(z, step):
        d = rng.normal(size=z.shape)
        d *= (step * rng.uniform(0.5, 1.0, (z.shape[0], 1))) / np.linalg.norm(d, axis=1, keepdims=True)
        return z + d

    x2 = move(x, 0.49 * skin)
    y2 = x2 if same else move(y, 0.49 * skin)
    assert not nl.needs_rebuild(x2, y2, length, per)
    assert nl.update(x2, y2, lo, length, per) is False
    assert nl.n_builds == 1
    true_pairs = pairs(*brute_csr(x2, y2, length, per, rcut, same))
    assert len(true_pairs) > 0
    assert true_pairs <= pairs(nl.verlet_offsets, nl.verlet_indices)
    # tightened at the moved positions (as the scheduler does every tick): exactly the pairs within rcut
    # now, some of which were beyond it at the build (and the other way round)
    assert true_pairs != pairs(*brute_csr(x, y, length, per, rcut, same))
    nl.tighten(x2, y2, length, per)
    o_in, i_in = brute_csr(x2, y2, length, per, rcut, same)
    np.testing.assert_array_equal(nl.offsets, o_in)
    np.testing.assert_array_equal(nl.indices, i_in)

    # one particle of either set moving more than skin/2 triggers a rebuild
    x3 = x2.copy()
    x3[17] = x[17] + np.array([0.0, 0.51 * skin, 0.0])  # relative to the build positions
    y3 = x3 if same else y2
    assert nl.needs_rebuild(x3, y3, length, per)
    assert nl.update(x3, y3, lo, length, per) is True
    assert nl.n_builds == 2
    o, i = brute_csr(x3, y3, length, per, rcut + skin, same)
    np.testing.assert_array_equal(nl.verlet_offsets, o)
    np.testing.assert_array_equal(nl.verlet_indices, i)
    y_last = y3
    if not same:
        y4 = y3.copy()
        y4[3] = y3[3] - np.array([0.0, 0.0, 0.51 * skin])
        assert nl.update(x3, y4, lo, length, per) is True
        assert nl.n_builds == 3
        y_last = y4

    # displacement is measured in stored coordinates: wrapping a particle by hand is a move (the
    # pair loops' plain rows take stored differences as minimum images until the next build)
    x5 = x3.copy()
    x5[:50, 0] += length[0]
    x5[50:90, 1] -= 2 * length[1]
    y5 = x5 if same else y_last
    assert nl.needs_rebuild(x5, y5, length, per)
    assert nl.update(x5, y5, lo, length, per) is True
    o, i = brute_csr(x5, y5, length, per, rcut + skin, same)
    np.testing.assert_array_equal(nl.verlet_offsets, o)
    np.testing.assert_array_equal(nl.verlet_indices, i)
    # rows whose stored differences are not minimum images (those particles were moved a box length)
    # tighten through the minimum image
    assert not nl.plain.all()
    o_in, i_in = brute_csr(x5, y5, length, per, rcut, same)
    np.testing.assert_array_equal(nl.offsets, o_in)
    np.testing.assert_array_equal(nl.indices, i_in)


def test_neighbour_list_parallel_matches_serial():
    rng = np.random.default_rng(5)
    lo, length, per = np.zeros(2), np.ones(2), np.array([1, 1], np.uint8)
    x = rng.random((1000, 2))
    a = NeighbourList(0.05, 0.2, same=True, parallel=False, tight=True)
    b = NeighbourList(0.05, 0.2, same=True, parallel=True, tight=True)
    a.update(x, x, lo, length, per)
    b.update(x, x, lo, length, per)
    np.testing.assert_array_equal(a.offsets, b.offsets)
    np.testing.assert_array_equal(a.indices, b.indices)
    assert a.mean_neighbours() == b.mean_neighbours() > 0
    # the tightened entries after a move below the skin (the threaded tightening when numba has two
    # threads, the serial one on one), with some particles unwrapped by a box length, so that their rows
    # need the minimum image: the same in both, and brute force's
    xw = x.copy()
    xw[:100, 0] += 1.0
    a.update(xw, xw, lo, length, per, force=True)
    b.update(xw, xw, lo, length, per, force=True)
    assert 0 < (a.plain == 0).sum() < 1000
    step = rng.normal(size=x.shape)
    x2 = xw + 0.0045 * step / np.linalg.norm(step, axis=1, keepdims=True)  # 0.45 of the 0.01 m skin
    assert not a.stale(x2, x2, length, per)
    a.tighten(x2, x2, length, per)
    b.tighten(x2, x2, length, per)
    o, i = brute_csr(x2, x2, length, per, 0.05, True)
    assert o.tolist() != brute_csr(xw, xw, length, per, 0.05, True)[0].tolist()
    for nl in (a, b):
        np.testing.assert_array_equal(nl.offsets, o)
        np.testing.assert_array_equal(nl.indices, i)


def test_half_list_needs_one_set():
    x = np.zeros((3, 2))
    with pytest.raises(ValueError, match="half"):
        build_csr(x, x, np.zeros(2), np.ones(2), np.zeros(2, np.uint8), 0.1, same=False, half=True)
    with pytest.raises(ValueError, match="half"):
        NeighbourList(0.1, 0.0, same=False, half=True)


def test_threaded_displacement_check_equals_serial():
    """The skin check's largest displacement (stored coordinates), on every thread and on one (a max: exact)."""
    from pnd.solver.neighbours import _max_disp2, _max_disp2_parallel

    rng = np.random.default_rng(5)
    L, per = np.array([1.0, 2.0, 0.5]), np.array([1, 0, 1], np.uint8)
    x0 = rng.uniform(0, 1, (10_001, 3)) * L
    x = x0 + rng.normal(0, 0.01, x0.shape)
    ref = float(np.max(((x - x0) ** 2).sum(1)))
    assert _max_disp2(x, x0) == pytest.approx(ref, rel=1e-12)
    assert _max_disp2_parallel(x, x0) == _max_disp2(x, x0)
    x[::7, 0] += L[0]  # wrapped by hand: a move of a box length (the list must be rebuilt)
    assert _max_disp2(x, x0) >= L[0] ** 2 * (1 - 1e-3)
    assert _max_disp2_parallel(x, x0) == _max_disp2(x, x0)


@pytest.mark.parametrize("periodic", [(True, True, True), (False, True, False), (False, False, False)])
def test_first_build_bound_and_the_count_pass(periodic, monkeypatch):
    """A first build (``cap=None``) takes a slab as long as the most sources in a stencil, which no
    row outgrows; a slab over ``SLAB_MAX`` makes the slab kernel count (cap 0), then fill."""
    from pnd.solver import neighbours

    rng = np.random.default_rng(7)
    lo, length, per = np.zeros(3), np.array([1.0, 1.2, 0.9]), np.asarray(periodic, dtype=np.uint8)
    x = rng.random((400, 3)) * length
    rcut = 0.2
    ref_o, ref_i = brute_csr(x, x, length, per, rcut, True)
    origin, cell, ncell, noff, offs = neighbours._grid(x, x, lo, length, per, rcut, 800)
    coords = neighbours._cell_coords(x, origin, cell, ncell, per, lo, length)
    cell_start, _, _ = neighbours._bin_sources(x, coords, ncell, lo, length, per)
    bound = neighbours._stencil_bound(cell_start, ncell, noff, offs)
    assert int(np.diff(ref_o).max()) <= bound <= x.shape[0]
    for slab_max in (neighbours.SLAB_MAX, 0):
        monkeypatch.setattr(neighbours, "SLAB_MAX", slab_max)
        for parallel in (False, True):
            o, i = build_csr(x, x, lo, length, per, rcut, True, parallel=parallel)
            np.testing.assert_array_equal(o, ref_o)
            np.testing.assert_array_equal(i, ref_i)
