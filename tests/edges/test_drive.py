"""The gated drive: a dual's gate (or activation) becomes a force on the same particle."""
import numpy as np
import pytest

import pnd


def _ring(gates, field="gate"):
    th = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    x = np.stack([np.full(8, 0.3), 0.5 + 0.2 * np.cos(th), -0.1 + 0.2 * np.sin(th)], 1)
    g = pnd.Graph(dim=3, box=pnd.Box([0, 0, -1], [1, 1, 1], periodic=(True, False, False)))
    d = g.add_nodes("wall", pnd.Dual, x=x, m=1.0, gate=gates, a=gates)
    g.connect(d, "drive", d, pnd.Drive(f0=4e-4, field=field, axis=([0, 0.5, -0.1], [1, 0, 0])))
    return g, d, th


def test_drive_pushes_gated_particles_towards_the_axis_with_f0():
    gates = np.array([1, 0, 1, 1, 0, 0, 1, 0], float)
    g, d, th = _ring(gates)
    sim = pnd.Simulation(g, dt=1e-3)
    expect = np.zeros((8, 3))
    expect[:, 1] = -4e-4 * gates * np.cos(th)
    expect[:, 2] = -4e-4 * gates * np.sin(th)
    np.testing.assert_allclose(d["f"], expect, atol=1e-18)


def test_drive_follows_activation_and_changes_when_the_gate_does():
    a = np.linspace(0, 1, 8)
    g, d, th = _ring(a, field="a")
    sim = pnd.Simulation(g, dt=1e-3)
    np.testing.assert_allclose(np.linalg.norm(d["f"], axis=1), 4e-4 * a, rtol=1e-12)
    d["a"][:] = 0
    sim.refresh()
    assert np.all(d["f"] == 0)


def test_fixed_direction_drive():
    g = pnd.Graph(dim=2)
    p = g.add_nodes("p", pnd.Dual, x=[[0.0, 0.0]], m=2.0, gate=1.0)
    g.connect(p, "push", p, pnd.Drive(f0=3.0, direction=[0, 2]))
    sim = pnd.Simulation(g, dt=0.01)
    sim.run(100)  # constant force: x = a t^2 / 2 exactly under velocity Verlet
    np.testing.assert_allclose(p["x"][0], [0.0, 0.5 * 1.5 * 1.0 ** 2], rtol=1e-12)


@pytest.mark.parametrize("kw", [dict(), dict(direction=[1, 0], axis=([0, 0], [1, 0])), dict(direction=[0, 0])])
def test_drive_needs_one_nonzero_direction(kw):
    with pytest.raises(pnd.GraphError):
        pnd.Drive(f0=1.0, **kw)


def test_center_drive_points_at_the_centre():
    th = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    g = pnd.Graph(dim=2)
    p = g.add_nodes("p", pnd.Dual, x=0.3 * np.stack([np.cos(th), np.sin(th)], 1) + [0.1, 0.2], m=1.0, gate=1.0)
    g.connect(p, "squeeze", p, pnd.Drive(f0=2.0, center=[0.1, 0.2]))
    pnd.Simulation(g, dt=1e-3)
    np.testing.assert_allclose(p["f"], -2.0 * np.stack([np.cos(th), np.sin(th)], 1), atol=1e-14)
