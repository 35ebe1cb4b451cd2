"""float32 against float64 on the same case: both run, the difference is reported and bounded."""
import numpy as np
import pytest

import pnd
from pnd.topology import chain_bonds


def chain_mode_error(dtype, n=16, q_index=3, periods=5):
    """A periodic chain's normal mode vs the analytic dispersion; returns (relative error, dtype seen)."""
    k, m, a = 9e-2, 2.5e-4, 6e-3
    q = 2 * np.pi * q_index / (n * a)
    omega = 2 * np.sqrt(k / m) * abs(np.sin(q * a / 2))
    x = np.arange(n) * a
    amp = 1e-5
    box = pnd.Box([0.0], [n * a], periodic=(True,))
    g = pnd.Graph(dim=1, box=box, dtype=dtype)
    c = g.add_nodes("chain", pnd.Solid, x=(x + amp * np.cos(q * x))[:, None], m=m)
    g.connect(c, "bond", c, pnd.Hooke(k=k, r0=a), pairs=chain_bonds(n, periodic=True))
    dt = 0.02 / omega
    sim = pnd.Simulation(g, dt=dt)
    steps = int(periods * 2 * np.pi / omega / dt)
    sim.run(steps)
    t = steps * dt
    expect = x + amp * np.cos(q * x) * np.cos(omega * t)
    err = np.abs(c["x"][:, 0] - expect).max() / amp
    return err, c["x"].dtype


def test_float32_runs_in_float32_and_its_error_is_reported():
    e64, d64 = chain_mode_error(np.float64)
    e32, d32 = chain_mode_error(np.float32)
    print(f"\nnormal mode, 5 periods: float64 error {e64:.2e}, float32 error {e32:.2e} (relative to the amplitude)")
    assert d64 == np.float64 and d32 == np.float32
    assert e64 < 2e-3          # velocity Verlet at omega dt = 0.02
    assert e32 > e64           # storing positions in float32 costs accuracy ...
    assert e32 < 0.2           # ... about ulp(x)/amplitude: x ~ 0.1 m, ulp 7e-9 m, amplitude 1e-5 m


def test_graph_refuses_other_dtypes():
    with pytest.raises(pnd.GraphError, match="float32 or float64"):
        pnd.Graph(dim=2, dtype=np.int32)
