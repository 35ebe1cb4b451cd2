"""Rows a neighbour list marks plain run without the minimum image and give the same numbers.

``NeighbourList.plain`` marks the rows whose stored coordinate differences stay minimum images until
the next rebuild; the pair loops then leave the minimum image out there.  The answer must not change
by a bit, for unwrapped positions several box lengths apart, serial and threaded, and a particle
wrapped by hand must trigger a rebuild (it is a move of a box length).
"""
import numpy as np
import pytest

import pnd
from pnd import sph
from pnd.solver import neighbours
from pnd.solver.neighbours import NeighbourList, TransposedList

DX, H = 6e-3, 9e-3


def _definition(offsets, indices, xd, xs, L, per, margin):
    i = np.repeat(np.arange(offsets.size - 1), np.diff(offsets))
    d = np.abs(xd[i] - xs[indices])
    bad = ((d >= 0.5 * L - margin) & (per == 1)).any(axis=1)
    out = np.ones(offsets.size - 1, np.uint8)
    out[i[bad]] = 0
    return out


@pytest.mark.parametrize("same", [True, False])
def test_plain_rows_match_their_definition(same):
    rng = np.random.default_rng(4)
    L, per, lo = np.array([1.0, 0.6, 2.0]), np.array([1, 1, 0], np.uint8), np.zeros(3)
    x = rng.random((900, 3)) * L
    x[::5, 0] += L[0] * rng.integers(-3, 4, x[::5].shape[0])  # unwrapped: whole box lengths away
    y = x if same else rng.random((700, 3)) * L - np.array([2.0, 0.0, 0.0])
    nl = NeighbourList(0.1, 0.3, same=same, half=same)
    nl.update(x, y, lo, L, per)
    margin = neighbours._PLAIN_SLACK * nl.margin
    want = _definition(nl.verlet_offsets, nl.verlet_indices, x, y, L, per, margin)
    np.testing.assert_array_equal(nl.plain, want)
    assert 0 < want.mean() < 1  # both kinds of row are there
    if not same:
        tr = TransposedList(nl)
        tr.update(y, x, lo, L, per)
        np.testing.assert_array_equal(tr.plain, _definition(tr.verlet_offsets, tr.verlet_indices, y, x, L, per, margin))
    # no periodic axis: every row is plain
    nl2 = NeighbourList(0.1, 0.3, same=same)
    nl2.update(x, y, lo, L, np.zeros(3, np.uint8))
    assert nl2.plain.all()


def _scene(parallel, seed=1):
    rng = np.random.default_rng(seed)
    n = 9
    L = n * DX
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.full(3, L), periodic=(True, True, True)))
    x = np.indices((n, n, n)).reshape(3, -1).T * DX + rng.normal(0, 5e-4, (n ** 3, 3))
    # stored positions as a run leaves them: most near the box, some whole box lengths away (rows that
    # cross a face), and the lattice's first layers straddling 0 (plain rows that a fold would break)
    x[::37] += L * rng.integers(-2, 3, x[::37].shape)
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, v=rng.normal(0, 2e-2, (n ** 3, 3)), m=1000 * DX ** 3,
                     rho=1000.0 * (1 + 0.01 * rng.standard_normal(n ** 3)))
    sph.fluid(g, fl, h=H, rho0=1000.0, c0=1.0, mu=0.1, viscosity="morris", density="continuity", kernel="lucy")
    # a second set, unwrapped too: the repulsion's list between two sets and its transpose
    xw = rng.random((60, 3)) * L
    xw[::4] += L * rng.integers(-1, 2, xw[::4].shape)
    wall = g.add_nodes("wall", pnd.Solid, x=xw, m=2.5e-4)
    g.connect(wall, "repulsion", fl, pnd.Repulsion(A=1e-7, r0=H))
    return pnd.Simulation(g, dt=2e-4, parallel=parallel, allow_unstable=True)


def _run(parallel, rows, ticks=80):
    """``rows``: None (the lists' own plain flags), 0 (minimum image in every row) or 1 (none anywhere)."""
    real = neighbours.plain_rows
    if rows is not None:
        neighbours.plain_rows = lambda offsets, *a: np.full(offsets.shape[0] - 1, rows, np.uint8)
    try:
        sim = _scene(parallel)
        sim.run(ticks)
    finally:
        neighbours.plain_rows = real
    builds = sum(nl.n_builds for nl in sim.nlists.values())
    return {(ns.name, f): ns.fields[f].copy() for ns in sim.graph.nodes.values() for f in ("x", "v", "rho")
            if f in ns.fields}, builds


@pytest.mark.parametrize("parallel", [False, True])
def test_plain_rows_give_the_same_numbers(parallel):
    mine, builds = _run(parallel, None)
    ref, _ = _run(parallel, 0)
    sim = _scene(parallel)
    sim.run(1)
    for nl in sim.nlists.values():
        assert 0.02 < nl.plain.mean() < 0.98  # both kinds of row in every list
    assert builds > len(mine)  # the lists were rebuilt on the way (plain flags recomputed)
    for k in mine:
        np.testing.assert_array_equal(mine[k], ref[k], err_msg=str(k))
    # the scene has rows across the periodic faces: taking every row as plain changes the answer
    wrong, _ = _run(parallel, 1)
    assert not np.array_equal(wrong[("fluid", "v")], ref[("fluid", "v")])


def test_wrapping_by_hand_is_a_move():
    """Positions folded into the box mid-run (by hand, no refresh) give the unfolded run's physics."""
    a, b = _scene(False), _scene(False)
    L = a.graph.box.length
    a.run(30)
    b.run(30)
    fb = b.graph["fluid"]
    fb["x"][:] = np.mod(fb["x"], L)  # every stored coordinate moves by whole box lengths
    n0 = next(iter(b.nlists.values())).n_builds
    a.run(30)
    b.run(30)
    assert next(iter(b.nlists.values())).n_builds > n0
    fa = a.graph["fluid"]
    np.testing.assert_allclose(fb["v"], fa["v"], rtol=1e-9, atol=1e-12 * np.abs(fa["v"]).max())
    shift = (fb["x"] - fa["x"]) / L  # whole box lengths, and round-off
    np.testing.assert_allclose(shift, np.round(shift), rtol=0, atol=1e-9)
