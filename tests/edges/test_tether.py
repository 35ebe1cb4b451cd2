"""Tether to the initial position (paper's k')."""
import numpy as np

import pnd


def test_tethered_particle_oscillates_about_anchor_at_sqrt_k_over_m():
    k, m = 5e-4, 2.5e-4  # paper's k' (N/m), particle mass (kg)
    omega = np.sqrt(k / m)
    dt = 0.01 / omega
    g = pnd.Graph(dim=3, box=pnd.Box([-1, -1, -1], [1, 1, 1], periodic=(True, False, False)))
    anchor = np.array([0.9, 0.1, -0.2])  # close to the periodic face: displacement crosses it
    p = g.add_nodes("p", pnd.Solid, x=anchor[None, :], m=m)
    g.connect(p, "tether", p, pnd.Tether(k=k))
    np.testing.assert_array_equal(p["x0"], anchor[None, :])
    amp = np.array([0.2, -0.05, 0.03])
    p["x"][0] = anchor + amp  # x = 1.1: beyond the periodic face at 1.0
    sim = pnd.Simulation(g, dt=dt)
    n = int(3 * 2 * np.pi / omega / dt)
    xs = np.empty((n, 3))
    for t in range(n):
        sim.step()
        xs[t] = p["x"][0]
    tt = (np.arange(n) + 1) * dt
    expect = anchor + amp[None, :] * np.cos(omega * tt)[:, None]
    assert np.abs(xs - expect).max() < 1e-3 * np.abs(amp).max() * 10
    # frequency: zero crossings of the x displacement
    d = xs[:, 0] - anchor[0]
    up = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    tc = (up + 1 + d[up] / (d[up] - d[up + 1])) * dt
    assert abs(np.mean(np.diff(tc)) * omega / (2 * np.pi) - 1) < 1e-4


def test_tether_on_subset_anchors_only_the_subset():
    g = pnd.Graph(dim=2, box=pnd.Box([-1, -1], [1, 1]))
    p = g.add_nodes("p", pnd.Solid, x=[[0.0, 0.0], [0.5, 0.5]], m=1.0)
    p.add_subset("one", [1])
    g.connect(p.subset("one"), "tether", p.subset("one"), pnd.Tether(k=1.0))
    p["x"][:] += 0.1
    sim = pnd.Simulation(g, dt=1e-3)
    np.testing.assert_allclose(p["f"][0], 0.0)
    np.testing.assert_allclose(p["f"][1], [-0.1, -0.1])
