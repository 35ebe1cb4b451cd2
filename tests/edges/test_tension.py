"""Gated tension (pnd.edges.tension): against a brute-force sum over bonds, the axial drive on a round ring,
the work of a lobed ring, conservation, and clear errors."""
import numpy as np
import pytest

import pnd
from pnd.edges.tension import GatedTension


def _ring(n=25, R=0.025):
    th = 2 * np.pi * np.arange(n) / n
    x = np.stack([np.zeros(n), R * np.cos(th), R * np.sin(th)], 1)
    bonds = np.stack([np.arange(n), (np.arange(n) + 1) % n], 1)
    return x, bonds, th


def _scene(x, bonds, T, gates):
    g = pnd.Graph(3, pnd.Box(-np.ones(3), np.ones(3)))
    d = g.add_nodes("ring", pnd.Dual, x=x, m=1e-3, gate=gates)
    g.connect(d, "hoop", d, GatedTension(T), pairs=bonds)
    return g, d


def _brute(x, bonds, T, gates):
    f = np.zeros_like(x)
    for a, b in bonds:
        d = x[b] - x[a]
        u = d / np.linalg.norm(d)
        g = 0.5 * (gates[a] + gates[b])
        f[a] += T * g * u
        f[b] -= T * g * u
    return f


def test_forces_equal_the_bond_by_bond_sum_and_conserve_momentum():
    x0, bonds, _ = _ring(n=12)
    rng = np.random.default_rng(5)
    x = x0 + rng.normal(0, 3e-3, x0.shape)
    gates = rng.integers(0, 2, 12).astype(float)
    g, d = _scene(x, bonds, 1.6e-3, gates)
    pnd.Simulation(g, dt=1e-4).refresh()
    ref = _brute(x, bonds, 1.6e-3, gates)
    np.testing.assert_allclose(d["f"], ref, rtol=1e-12, atol=1e-18)
    assert np.abs(d["f"].sum(0)).max() < 1e-15


def test_round_ring_feels_the_axial_drive():
    """T = f0 / (2 sin(pi/n)) on a regular ring is f0 on every particle towards the centre: the paper's contraction."""
    n, f0 = 25, 4e-4
    x, bonds, th = _ring(n)
    g, d = _scene(x, bonds, f0 / (2 * np.sin(np.pi / n)), np.ones(n))
    pnd.Simulation(g, dt=1e-4).refresh()
    expect = np.stack([np.zeros(n), -f0 * np.cos(th), -f0 * np.sin(th)], 1)
    np.testing.assert_allclose(d["f"], expect, atol=1e-12 * f0)
    d["gate"][:] = 0.0
    pnd.Simulation(g, dt=1e-4).refresh()
    assert np.all(d["f"] == 0.0)


def test_lobes_are_resisted_where_the_axial_drive_favours_them():
    """Tension's energy is T x perimeter: a two-lobed ring of the same enclosed area has a longer one, so the
    force's generalised component along the buckling mode is restoring; the axial drive's is not."""
    n, f0 = 50, 4e-4
    T = f0 / (2 * np.sin(np.pi / n))
    x0, bonds, th = _ring(n, R=0.01)
    eps = 0.1
    r = 0.01 * (1 + eps * np.cos(2 * th))
    x = np.stack([np.zeros(n), r * np.cos(th), r * np.sin(th)], 1)
    g, d = _scene(x, bonds, T, np.ones(n))
    pnd.Simulation(g, dt=1e-4).refresh()
    mode = np.stack([np.zeros(n), np.cos(2 * th) * np.cos(th), np.cos(2 * th) * np.sin(th)], 1)
    assert np.sum(d["f"] * mode) < 0  # tension pushes the lobes back
    # the axial drive (f0 towards the axis) on the same shape has zero generalised force along the mode at first order
    # and, at fixed enclosed area, lowers the mean radius: it does not resist
    drive = -f0 * np.stack([np.zeros(n), np.cos(th), np.sin(th)], 1)
    assert abs(np.sum(drive * mode)) < 1e-3 * abs(np.sum(d["f"] * mode)) + 1e-18


def test_errors_name_the_problem():
    with pytest.raises(pnd.GraphError, match="T"):
        GatedTension(-1.0)
    with pytest.raises(pnd.GraphError, match="field"):
        GatedTension(1.0, field="a")
    g = pnd.Graph(3, pnd.Box(-np.ones(3), np.ones(3)))
    s = g.add_nodes("plain", pnd.Solid, x=np.zeros((2, 3)) + [[0, 0, 0], [0.1, 0, 0]], m=1.0)
    with pytest.raises(pnd.GraphError, match="plain.*gate"):
        g.connect(s, "hoop", s, GatedTension(1.0), pairs=[[0, 1]])
        pnd.Simulation(g, dt=1e-3)


def test_hoop_preset_is_refused_in_2d():
    from pnd.scenes.peristalsis import get_preset

    with pytest.raises(pnd.GraphError, match="hoop"):
        get_preset("tiny", contraction="hoop")
    with pytest.raises(pnd.GraphError, match="contraction"):
        get_preset("laptop", contraction="ring")
