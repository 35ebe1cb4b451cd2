"""Angle bending (pnd.edges.angle): forces against the numerical gradient of an independent energy,
no resistance to a uniform change of scale, conservation, and clear errors."""
import numpy as np
import pytest

import pnd
from pnd.edges.angle import connect_angles, cosines


def _energy(x, trip, c0, k):
    return 0.5 * k * np.sum((cosines(x, trip) - c0) ** 2)


def _ring(n=12, R=0.02, dim=3):
    th = 2 * np.pi * np.arange(n) / n
    x = np.zeros((n, dim))
    x[:, 0] = R * np.cos(th)
    x[:, 1] = R * np.sin(th)
    trip = np.stack([(np.arange(n) - 1) % n, np.arange(n), (np.arange(n) + 1) % n], 1)
    return x, trip


def _scene(x, trip, k, dim):
    B = 1.0
    g = pnd.Graph(dim, pnd.Box(-B * np.ones(dim), B * np.ones(dim)))
    s = g.add_nodes("ring", pnd.Solid, x=x, m=1e-3)
    connect_angles(g, s, trip, k)
    return g, s


@pytest.mark.parametrize("dim", [2, 3])
def test_forces_are_minus_the_gradient(dim):
    x0, trip = _ring(dim=dim)
    k = 3e-4
    g, s = _scene(x0, trip, k, dim)
    c0 = cosines(x0, trip)
    rng = np.random.default_rng(3)
    x = x0 + rng.normal(0, 2e-3, x0.shape)
    s["x"][:] = x
    sim = pnd.Simulation(g, dt=1e-4)
    sim.refresh()
    f = s["f"].copy()
    h = 1e-7
    num = np.zeros_like(x)
    for i in range(x.shape[0]):
        for c in range(dim):
            xp, xm = x.copy(), x.copy()
            xp[i, c] += h
            xm[i, c] -= h
            num[i, c] = -(_energy(xp, trip, c0, k) - _energy(xm, trip, c0, k)) / (2 * h)
    assert np.max(np.abs(f - num)) < 1e-6 * np.max(np.abs(num))
    # internal forces: no net force, no net torque about the origin
    assert np.abs(f.sum(0)).max() < 1e-12 * np.abs(f).max() * len(f)
    if dim == 3:
        assert np.abs(np.cross(x, f).sum(0)).max() < 1e-10 * np.abs(f).max()
    e = sim.energy()
    assert e["total"] - e["kinetic"] == pytest.approx(_energy(x, trip, c0, k), rel=1e-9)


def test_uniform_contraction_costs_nothing_and_buckling_does():
    """A regular ring shrunk evenly keeps every turning angle; a two-lobed ring of the same mean radius does not."""
    x0, trip = _ring(n=25, R=0.025)
    g, s = _scene(x0, trip, 1e-3, 3)
    sim = pnd.Simulation(g, dt=1e-4)
    s["x"][:] = 0.3 * x0
    sim.refresh()
    assert np.abs(s["f"]).max() < 1e-12
    th = 2 * np.pi * np.arange(25) / 25
    r = 0.3 * 0.025 * (1 + 0.3 * np.cos(2 * th))
    s["x"][:, 0], s["x"][:, 1] = r * np.cos(th), r * np.sin(th)
    sim.refresh()
    # the force pushes back along the buckling mode (the generalised force on its amplitude is restoring)
    mode = s["x"] - 0.3 * x0
    assert np.sum(s["f"] * mode) < 0
    assert sim.energy()["total"] > 0


def test_errors_name_the_problem():
    x0, trip = _ring()
    g = pnd.Graph(3, pnd.Box(-np.ones(3), np.ones(3)))
    s = g.add_nodes("ring", pnd.Solid, x=x0, m=1e-3)
    with pytest.raises(pnd.GraphError, match="triplet indices"):
        connect_angles(g, s, trip + 100, 1e-3)
    with pytest.raises(pnd.GraphError, match="repeats"):
        connect_angles(g, s, np.array([[0, 0, 1]]), 1e-3)
    with pytest.raises(pnd.GraphError, match="k must be"):
        connect_angles(g, s, trip, -1.0)
    assert "angle_tri" not in s.fields  # a refused connect leaves nothing behind
    connect_angles(g, s, trip, 1e-3)
    with pytest.raises(pnd.GraphError, match="already"):
        connect_angles(g, s, trip, 1e-3)
