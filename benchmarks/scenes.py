"""Scenes the benchmarks time (each returns a ready Simulation)."""
from __future__ import annotations

import numpy as np

import pnd
from pnd.topology import grid_bonds, tube_lattice

K, M, KT, R0 = 9e-2, 2.5e-4, 5e-4, 6e-3  # the paper's membrane: N/m, kg, N/m, m


def bonded_lattice(n_target=100_000, parallel=None):
    """A periodic simple-cubic lattice of ~n_target LSM particles, 6 bonds each, tethered (paper k, k', m, r0)."""
    n = int(round(n_target ** (1 / 3)))
    shape = (n, n, n)
    x = np.indices(shape).reshape(3, -1).T * R0
    box = pnd.Box([0, 0, 0], [n * R0] * 3, periodic=(True, True, True))
    g = pnd.Graph(dim=3, box=box)
    rng = np.random.default_rng(0)
    lat = g.add_nodes("lattice", pnd.Solid, x=x + rng.normal(0, 1e-4, x.shape), m=M)
    g.connect(lat, "bond", lat, pnd.Hooke(k=K, r0=R0), pairs=grid_bonds(shape, periodic=(True, True, True)))
    g.connect(lat, "tether", lat, pnd.Tether(k=KT))
    return pnd.Simulation(g, dt=1e-3, parallel=parallel)


def membrane(n_around=25, n_along=40, parallel=None):
    """A periodic tube of n_around x n_along duals (1,000 by default): bonds, tethers, a gated contraction."""
    L = n_along * R0
    R = n_around * R0 / (2 * np.pi)
    x, bonds, ring = tube_lattice(n_around, n_along, R, L)
    box = pnd.Box([0, -2 * R, -2 * R], [L, 2 * R, 2 * R], periodic=(True, False, False))
    g = pnd.Graph(dim=3, box=box)
    w = g.add_nodes("membrane", pnd.Dual, x=x, m=M, gate=(ring < n_along // 10).astype(float))
    g.connect(w, "bond", w, pnd.Hooke(k=K), pairs=bonds)
    g.connect(w, "tether", w, pnd.Tether(k=KT))
    g.connect(w, "contract", w, pnd.Drive(f0=4e-4, axis=([0, 0, 0], [1, 0, 0])))
    return pnd.Simulation(g, dt=1e-3, parallel=parallel)


def network_alone():
    """The paper's 10-50-50-10 network as neuron nodes; every tick is a neuron tick."""
    import torch

    torch.manual_seed(0)
    g = pnd.Graph(dim=3)
    for name, n in (("in", 10), ("h1", 50), ("h2", 50), ("out", 10)):
        g.add_nodes(name, pnd.Neuron, n=n)
    g.connect("in", "signal", "h1", pnd.Dense("relu"))
    g.connect("h1", "signal", "h2", pnd.Dense("relu"))
    g.connect("h2", "signal", "out", pnd.Dense("linear"))
    g["in"]["a"][:] = np.eye(10)[3]
    return pnd.Simulation(g, dt=1.0, dT=1.0)


def small_scene(n=100):
    """A 100-particle scene with bonds, tethers, drive: for the per-tick Python overhead."""
    return membrane(n_around=10, n_along=n // 10, parallel=False)
