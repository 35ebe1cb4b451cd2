"""Pair loops walk only the entries within the cutoff (``pnd.solver.neighbours.TIGHTEN``).

Every tick the scheduler's neighbour step points each list at the entries of its build that lie within
the cutoff at the positions now; the loops visit the same pairs in the same order as over the whole
build, so they give the same numbers bit for bit, on one thread and on two (the threaded Newton loop
splits its blocks by the build, not by the tightened entries).  The answer is the run with tightening off.
"""
import numba
import numpy as np
import pytest

import pnd
from pnd import sph
from pnd.edges.repulsion import Repulsion
from pnd.solver import neighbours as N
from pnd.topology import chain_bonds

DX, H = 6e-3, 9e-3


def _scene(parallel, tight, monkeypatch):
    monkeypatch.setattr(N, "TIGHTEN", tight)
    rng = np.random.default_rng(7)
    n = 7
    L = n * DX
    g = pnd.Graph(3, pnd.Box(np.array([0.0, 0.0, -0.02]), np.array([L, L, L + 0.02]), periodic=(True, True, False)))
    x = np.indices((n, n, n)).reshape(3, -1).T * DX + rng.normal(0, 3e-4, (n ** 3, 3))
    # fast enough that the lists are rebuilt several times and the pairs within the cutoff change
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, v=rng.normal(0, 0.05, (n ** 3, 3)), m=1000 * DX ** 3, rho=1000.0)
    sph.fluid(g, fl, h=H, rho0=1000.0, c0=1.0, mu=0.1, viscosity="morris", density="summation", kernel="lucy")
    ring = g.add_nodes("ring", pnd.Dual, x=np.c_[rng.random((30, 2)) * L, np.full(30, 0.5 * L)],
                       v=rng.normal(0, 0.05, (30, 3)), m=2.5e-4)
    g.connect(ring, "bond", ring, pnd.Hooke(k=9e-2), pairs=chain_bonds(30, periodic=True))
    g.connect(fl, "push", ring, Repulsion(A=1e-5, r0=4e-3))  # both directions: a list and its transpose
    return pnd.Simulation(g, dt=1e-3, parallel=parallel, allow_unstable=True)


def _state(sim):
    return {(ns.name, f): ns.fields[f].copy() for ns in sim.graph.nodes.values() for f in ("x", "v", "rho")
            if f in ns.fields}


@pytest.fixture
def threads():
    prev = numba.get_num_threads()
    yield
    numba.set_num_threads(prev)


def test_tightened_lists_give_the_same_numbers_bit_for_bit_on_one_thread(monkeypatch, threads):
    numba.set_num_threads(1)
    loose, tight = _scene(False, False, monkeypatch), _scene(False, True, monkeypatch)
    loose.run(150)
    tight.run(150)
    a, b = _state(loose), _state(tight)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=str(k))
    # the run exercised what it claims: rebuilds, a transposed list, and lists tighter than their builds
    nls = list(tight.nlists.values())
    assert any(isinstance(nl, N.TransposedList) for nl in nls)
    fluid = next(nl for nl in nls if isinstance(nl, N.NeighbourList) and nl.same)
    assert fluid.n_builds > 3
    for nl in nls:
        assert nl.indices.size < nl.verlet_indices.size
    assert all(nl.indices.size == nl.verlet_indices.size for nl in loose.nlists.values())


def test_threaded_tightening_gives_the_same_numbers_bit_for_bit(monkeypatch, threads):
    """Two threads: blocks split by the tightened entries moved every tick and changed the order in
    which a node's sum took its two threads' parts (the paper tube drifted in the last bits within 25
    ticks); split by the build, both runs add the same numbers in the same order."""
    from pnd.solver.loops import block_starts

    numba.set_num_threads(2)
    loose, tight = _scene(True, False, monkeypatch), _scene(True, True, monkeypatch)
    loose.threads = tight.threads = 2
    moved = 0
    for _ in range(15):
        loose.run(10)
        tight.run(10)
        fluid = next(nl for nl in tight.nlists.values() if isinstance(nl, N.NeighbourList) and nl.same)
        moved += not np.array_equal(block_starts(fluid.offsets, 2), block_starts(fluid.verlet_offsets, 2))
    assert moved  # a split by the tightened entries would have differed from the build's
    a, b = _state(loose), _state(tight)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=str(k))


def test_energy_after_a_move_by_hand_counts_the_pairs_within_the_cutoff_now(monkeypatch):
    """``Simulation.energy`` tightens the lists at the positions it is asked about (edited by hand)."""
    sims = [_scene(False, t, monkeypatch) for t in (False, True)]
    for sim in sims:
        sim.run(5)
        x = sim.graph["ring"].fields["x"]
        x[:, 2] -= 1.5e-3  # closer to the fluid's top layer, less than half the skin
    ea, eb = (sim.energy() for sim in sims)
    assert ea.keys() == eb.keys()
    for k in ea:
        assert ea[k] == pytest.approx(eb[k], rel=1e-12, abs=1e-18), k
    push = [k for k in ea if "push" in str(k)]
    assert push and ea[push[0]] > 0
