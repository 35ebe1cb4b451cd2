"""Bond builders and the networkx round trip."""
import networkx as nx
import numpy as np
import pytest

import pnd
from pnd.topology import bonds_from_networkx, chain_bonds, grid_bonds, tube_lattice


def test_chain_and_grid_bond_counts_match_graph_theory():
    assert chain_bonds(10).shape == (9, 2)
    assert chain_bonds(10, periodic=True).shape == (10, 2)
    # an m x n grid graph has m(n-1) + n(m-1) edges; networkx agrees
    b = grid_bonds((4, 5))
    G = nx.grid_2d_graph(4, 5)
    assert len(b) == G.number_of_edges() == 31
    bp = grid_bonds((4, 5), periodic=(True, True))
    assert len(bp) == 2 * 20  # a torus grid: 2 edges per node
    bd = grid_bonds((4, 5), diagonals=True)
    assert len(bd) == 31 + 2 * 3 * 4
    for p in (b, bp, bd):
        assert len({tuple(sorted(e)) for e in p.tolist()}) == len(p)


def test_tube_lattice_is_a_uniform_triangulated_periodic_cylinder():
    n_around, n_along, R, L = 25, 100, 0.025, 0.6
    x, bonds, ring = tube_lattice(n_around, n_along, R, L)
    assert x.shape == (2500, 3) and np.allclose(np.hypot(x[:, 1], x[:, 2]), R)
    d = x[bonds[:, 1]] - x[bonds[:, 0]]
    d[:, 0] -= L * np.round(d[:, 0] / L)
    r = np.linalg.norm(d, axis=1)
    assert len(bonds) == 3 * 2500  # around, along, one diagonal: 6 neighbours per node
    deg = np.bincount(bonds.ravel(), minlength=2500)
    assert np.all(deg == 6)
    # the paper's spacing: about 6 mm for 25 x 100 particles on a 5 cm x 0.6 m tube
    assert 5.5e-3 < r.min() and r.max() < 8e-3


def test_bonds_from_networkx_and_export_round_trip():
    G = nx.cycle_graph(["a", "b", "c", "d"])
    bonds = bonds_from_networkx(G)
    g = pnd.Graph(dim=2)
    th = np.linspace(0, 2 * np.pi, 4, endpoint=False)
    ring = g.add_nodes("ring", pnd.Solid, x=np.stack([np.cos(th), np.sin(th)], 1), m=1.0)
    g.add_nodes("h", pnd.Neuron, n=3)
    g.connect(ring, "bond", ring, pnd.Hooke(k=1.0), pairs=bonds)
    summary = g.to_networkx()
    assert set(summary.nodes) == {"ring", "h"}
    assert summary.nodes["ring"]["count"] == 4 and summary.nodes["h"]["kind"] == "neuron"
    (u, v, k, data), = summary.edges(keys=True, data=True)
    assert (u, v, k) == ("ring", "ring", "bond") and data["count"] == 4 and data["kind"] == "hooke"
    full = g.to_networkx(per_entity=True)
    assert full.number_of_nodes() == 7
    back = nx.Graph()
    back.add_edges_from((a[1], b[1]) for a, b in full.edges())
    assert nx.is_isomorphic(back, nx.cycle_graph(4))
    with pytest.raises(pnd.GraphError):
        bonds_from_networkx(G, nodelist=["a", "b"])
