"""Hookean bonds (paper Eq. 3): normal modes, integrator order, conservation laws."""
import numpy as np
import pytest

import pnd
from pnd.topology import chain_bonds, grid_bonds


def _dimer(k, m, stretch, dt):
    g = pnd.Graph(dim=3, box=pnd.Box([-1, -1, -1], [1, 1, 1]))
    p = g.add_nodes("p", pnd.Solid, x=[[0.0, 0, 0], [0.1 + stretch, 0, 0]], m=m)
    g.connect(p, "bond", p, pnd.Hooke(k=k, r0=0.1), pairs=[[0, 1]])
    return g, p, pnd.Simulation(g, dt=dt)


def _period(k, m, dt, n_periods=20):
    """Mean period (s) of the dimer from interpolated upward zero crossings of r - r0."""
    g, p, sim = _dimer(k, m, 0.01, dt)
    omega = np.sqrt(2 * k / m)
    n = int(n_periods * 2 * np.pi / omega / dt) + 2
    ext = np.empty(n)
    for t in range(n):
        sim.step()
        ext[t] = np.linalg.norm(p["x"][1] - p["x"][0]) - 0.1
    up = np.flatnonzero((ext[:-1] < 0) & (ext[1:] >= 0))
    tc = (up + 1 + ext[up] / (ext[up] - ext[up + 1])) * dt  # tick index t holds time (t+1) dt
    return np.mean(np.diff(tc))


def test_dimer_oscillates_at_sqrt_2k_over_m_with_second_order_error():
    k, m = 9e-2, 2.5e-4  # paper's k (N/m) and particle mass (kg)
    omega = np.sqrt(2 * k / m)
    T = 2 * np.pi / omega
    dts = np.array([0.2, 0.1, 0.05]) / omega
    errs = np.array([abs(_period(k, m, dt) - T) / T for dt in dts])
    assert errs[-1] < 1e-3
    order = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert order == pytest.approx(2.0, abs=0.2), (errs, order)
    # and the error is the one velocity Verlet predicts: omega_num = 2/dt asin(omega dt/2)
    pred = omega / (2 / dts * np.arcsin(omega * dts / 2)) - 1
    np.testing.assert_allclose(errs, np.abs(pred), rtol=0.05)


def test_chain_conserves_momentum_to_round_off():
    rng = np.random.default_rng(1)
    n = 30
    x = np.zeros((n, 2))
    x[:, 0] = np.arange(n) * 0.1 + rng.normal(0, 0.01, n)
    x[:, 1] = rng.normal(0, 0.01, n)
    g = pnd.Graph(dim=2, box=pnd.Box([-1, -1], [4, 1]))
    m = rng.uniform(1.0, 2.0, n)
    c = g.add_nodes("chain", pnd.Solid, x=x, m=m, v=rng.normal(0, 0.1, (n, 2)))
    g.connect(c, "bond", c, pnd.Hooke(k=50.0, r0=0.1), pairs=chain_bonds(n))
    sim = pnd.Simulation(g, dt=1e-3)
    p0 = (m[:, None] * c["v"]).sum(0)
    assert np.abs(c["f"].sum(0)).max() < 1e-12
    sim.run(2000)
    p1 = (m[:, None] * c["v"]).sum(0)
    np.testing.assert_allclose(p1, p0, atol=1e-13)


def test_bonded_lattice_energy_drift_below_1e_4_over_1e4_ticks():
    rng = np.random.default_rng(2)
    nx_, ny = 8, 8
    a = 0.1
    ij = np.indices((nx_, ny)).reshape(2, -1).T
    x = ij * a + rng.normal(0, 0.01 * a, (nx_ * ny, 2))
    box = pnd.Box([0, 0], [nx_ * a, ny * a], periodic=(True, True))
    g = pnd.Graph(dim=2, box=box)
    lat = g.add_nodes("lattice", pnd.Solid, x=x, m=1.0)
    bonds = grid_bonds((nx_, ny), periodic=(True, True), diagonals=True)
    # diagonal bonds have both index offsets non-zero (also across the periodic seam)
    d = ij[bonds[:, 1]] - ij[bonds[:, 0]]
    d = (d + 1) % nx_ - 1
    rest = np.where(np.all(d != 0, axis=1), np.sqrt(2) * a, a)
    k, m = 10.0, 1.0
    g.connect(lat, "bond", lat, pnd.Hooke(k=k, r0=rest), pairs=bonds)
    omega_max = 2 * np.sqrt(8 * k / m)  # bound: 2 sqrt(k_sum / m) with at most 8 bonds per node
    sim = pnd.Simulation(g, dt=0.02 / omega_max)
    e = []
    for _ in range(100):
        sim.run(100)
        e.append(sim.energy()["total"])
    e = np.array(e)
    drift = abs(e[-10:].mean() - e[:10].mean()) / abs(e[0])
    assert drift < 1e-4, drift
    assert np.ptp(e) / e[0] < 1e-3
