"""A long run: 10^6 ticks of a small conservative bonded system keep their energy."""
import numpy as np

import pnd
from pnd.topology import chain_bonds


def test_million_ticks_bounded_energy_drift():
    n = 6
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rng = np.random.default_rng(3)
    x = 0.01 * np.stack([np.cos(th), np.sin(th)], 1)
    g = pnd.Graph(dim=2)
    ring = g.add_nodes("ring", pnd.Solid, x=x + rng.normal(0, 5e-4, x.shape), m=2.5e-4)
    g.connect(ring, "bond", ring, pnd.Hooke(k=9e-2, r0=np.linalg.norm(x[1] - x[0])), pairs=chain_bonds(n, periodic=True))
    g.connect(ring, "tether", ring, pnd.Tether(k=5e-4))
    ring["x0"][:] = x
    sim = pnd.Simulation(g, dt=1e-3, guards=False)
    assert sim.stable_dt().dt > 1e-3
    energies = []
    sim.add_hook(lambda s: energies.append(s.energy()["total"]), every=1000)
    sim.run(1_000_000)
    e = np.array(energies)
    assert np.all(np.isfinite(e))
    rel = (e - e[0]) / e[0]
    drift = abs(e[-100:].mean() - e[:100].mean()) / e[0]
    print(f"\n10^6 ticks: energy fluctuation {np.abs(rel).max():.2e}, drift of the mean {drift:.2e} (relative)")
    assert np.abs(rel).max() < 1e-2
    assert drift < 1e-4
