"""Neighbour lists shared across close cutoffs and reverse directions by transposition."""
import numpy as np
import pytest

import pnd
import pnd.solver.neighbours as N
import pnd.solver.neighbour_plan as S
from pnd.edges.repulsion import Repulsion
from pnd.solver.neighbours import NeighbourList, TransposedList, build_csr


def _pairs(off, ind):
    return {(int(i), int(j)) for i in range(off.size - 1) for j in ind[off[i]:off[i + 1]]}


@pytest.mark.parametrize("periodic", [(False, False), (True, False)])
def test_transpose_holds_the_reverse_pairs(periodic):
    rng = np.random.default_rng(0)
    xa, xb = rng.uniform(0, 1, (70, 2)), rng.uniform(0, 1, (40, 2))
    lo, L, per = np.zeros(2), np.ones(2), np.array(periodic, dtype=np.uint8)
    fw = NeighbourList(0.15, 0.2, same=False, tight=True)
    fw.update(xa, xb, lo, L, per)           # destinations a, sources b
    tr = TransposedList(fw)
    assert tr.stale(xb, xa, L, per)
    tr.update(xb, xa, lo, L, per)           # destinations b, sources a
    assert not tr.stale(xb, xa, L, per)
    got = _pairs(tr.verlet_offsets, tr.verlet_indices)  # the builds (radius 0.15 + skin)
    assert got == {(j, i) for i, j in _pairs(fw.verlet_offsets, fw.verlet_indices)}
    ref_off, ref_ind = build_csr(xb, xa, lo, L, per, 0.18, same=False)
    assert got == _pairs(ref_off, ref_ind)  # brute: the reverse search at the same radius
    # what the loops walk: within the cutoff, both directions the same pairs, and the reverse search's
    ref_off, ref_ind = build_csr(xb, xa, lo, L, per, 0.15, same=False)
    assert _pairs(tr.offsets, tr.indices) == _pairs(ref_off, ref_ind) == {(j, i) for i, j in _pairs(fw.offsets, fw.indices)}
    for i in range(xb.shape[0]):            # rows sorted, as the cell search gives them
        row = tr.indices[tr.offsets[i]:tr.offsets[i + 1]]
        assert np.all(np.diff(row) > 0)
    fw.update(xa + 0.1, xb, lo, L, per, force=True)
    assert tr.stale(xb, xa, L, per)         # the forward rebuild makes the transpose stale
    with pytest.raises(ValueError, match="its own transpose"):
        TransposedList(NeighbourList(0.1, 0.0, same=True))


def _scene():
    rng = np.random.default_rng(1)
    g = pnd.Graph(2, pnd.Box(np.zeros(2), np.ones(2), periodic=(True, False)))
    a = g.add_nodes("a", pnd.Solid, x=rng.uniform(0.1, 0.9, (60, 2)), m=1.0)
    b = g.add_nodes("b", pnd.Solid, x=rng.uniform(0.1, 0.9, (50, 2)), m=2.0)
    g.connect(a, "rep1", b, Repulsion(A=1e-3, r0=0.10))
    g.connect(a, "rep2", b, Repulsion(A=2e-3, r0=0.09))  # within 1.25x: shares the 0.10 list
    g.connect(a, "rep3", b, Repulsion(A=1e-3, r0=0.05))  # far: a list of its own
    return g, a, b


def test_shared_and_transposed_lists_give_the_forces_of_separate_searches(monkeypatch):
    g, a, b = _scene()
    shared = pnd.Simulation(g, dt=1e-3)
    kinds = {k: type(v).__name__ for k, v in shared.nlists.items()}
    assert kinds == {("a", "b", 0.1): "NeighbourList", ("b", "a", 0.1): "TransposedList",
                     ("a", "b", 0.05): "NeighbourList", ("b", "a", 0.05): "TransposedList"}
    assert "transpose of a -> b" in str(shared.plan)
    fa, fb = a["f"].copy(), b["f"].copy()
    monkeypatch.setattr(S, "LIST_SHARE", 1.0)
    monkeypatch.setattr(N, "TransposedList", lambda fw: NeighbourList(fw.rcut, fw.skin, same=False))
    separate = pnd.Simulation(g, dt=1e-3)
    assert len(separate.nlists) == 6 and all(type(v) is NeighbourList for v in separate.nlists.values())
    np.testing.assert_allclose(a["f"], fa, rtol=1e-13, atol=1e-18)
    np.testing.assert_allclose(b["f"], fb, rtol=1e-13, atol=1e-18)
    assert np.abs(fa).max() > 0
