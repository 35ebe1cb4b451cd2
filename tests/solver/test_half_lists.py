"""Half neighbour lists: a list whose every user writes both ends of a pair holds each pair once.

Checked against an O(N^2) numpy brute force of the paper's Eq. 4 repulsion (forces and energy), and
against the same scene run with the gather form (each pair from both ends, full list).
"""
import numpy as np
import pytest

import pnd
from pnd.edges.repulsion import Repulsion
from pnd.sph.forces import SolidViscosity

A, R0, L, N = 2e-6, 0.02, 0.1, 300


def _scene(parallel=False, gather=False, second_kind=False, seed=0):
    rng = np.random.default_rng(seed)
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.full(3, L), periodic=(True, True, True)))
    s = g.add_nodes("grains", pnd.Solid, x=rng.uniform(0, L, (N, 3)), v=rng.normal(0, 1e-3, (N, 3)), m=1e-4)
    es = g.connect(s, "repulsion", s, Repulsion(A=A, r0=R0))
    if gather:
        es.law.pair_newton = None
    if second_kind:  # a kind without a Newton form sharing the list (cutoff within LIST_SHARE of R0)
        g.connect(s, "drag", s, SolidViscosity(h=1.1 * R0, rho0=1000.0, viscosity="morris", mu=1e-3))
    return pnd.Simulation(g, dt=1e-4, parallel=parallel, allow_unstable=True), s


def _brute(x):
    d = x[:, None, :] - x[None, :, :]
    d -= L * np.round(d / L)
    r = np.sqrt((d ** 2).sum(-1))
    np.fill_diagonal(r, np.inf)
    near = r < R0
    s = np.where(near, A * np.pi / R0 * np.sin(np.pi * np.where(near, r, 0) / R0) / np.where(near, r, 1), 0.0)
    f = (s[:, :, None] * d).sum(1)
    u = 0.5 * np.sum(np.where(near, A * (1 + np.cos(np.pi * np.where(near, r, 0) / R0)), 0.0))
    return f, u


@pytest.mark.parametrize("parallel", [False, True])
def test_half_list_forces_and_energy_match_brute_force(parallel):
    sim, s = _scene(parallel=parallel)
    (nl,) = sim.nlists.values()
    assert nl.half and "half (j > i)" in str(sim.plan)
    f, u = _brute(s["x"])
    assert np.abs(f).max() > 0  # the scene has overlapping pairs
    np.testing.assert_allclose(s["f"], f, rtol=1e-10, atol=1e-12 * np.abs(f).max())
    e = sim.energy()
    assert e["('grains', 'repulsion', 'grains')"] == pytest.approx(u, rel=1e-12)
    # the list's pairs at both ends equal a full list's
    full, _ = _scene(parallel=parallel, gather=True)
    (nf,) = full.nlists.values()
    assert not nf.half
    assert nl.indices.size * 2 == nf.indices.size and nl.mean_neighbours() == pytest.approx(nf.mean_neighbours())


def test_half_list_run_equals_gather_run():
    half, sh = _scene()
    full, sf = _scene(gather=True)
    half.run(200)
    full.run(200)
    assert next(iter(half.nlists.values())).n_builds > 1  # rebuilt on the way
    np.testing.assert_allclose(sh["x"], sf["x"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(sh["v"], sf["v"], rtol=1e-9, atol=1e-12 * np.abs(sf["v"]).max())


def test_a_gather_user_keeps_the_list_full():
    sim, s = _scene(second_kind=True)
    (nl,) = sim.nlists.values()  # both kinds share one list
    assert not nl.half
    ref, sr = _scene(second_kind=True, gather=True)
    np.testing.assert_allclose(s["f"], sr["f"], rtol=1e-10, atol=1e-12 * np.abs(sr["f"]).max())
