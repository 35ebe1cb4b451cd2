"""Adaptive mode: every physics sub-step stays within the stable dt, re-chosen as the speeds change."""
import math

import numpy as np
import pytest

import pnd
from pnd import sph
from pnd.errors import StabilityError


def _dimer(k=1e3, m=1e-3, stretch=1e-3):
    g = pnd.Graph(1, pnd.Box([-1.0], [1.0]))
    p = g.add_nodes("p", pnd.Solid, x=[[-0.05 - stretch / 2], [0.05 + stretch / 2]], m=m)
    g.connect(p, "bond", p, pnd.Hooke(k=k, r0=0.1), pairs=[[0, 1]])
    return g, p


def test_stiff_dimer_runs_in_substeps_and_follows_the_verlet_solution():
    """10x above the stable dt: refused without adaptive mode; with it the run takes n sub-steps of dt/n and
    follows the exact discrete solution of velocity Verlet, x_n = A cos(n theta), cos theta = 1 - (w h)^2 / 2."""
    k, m, A = 1e3, 1e-3, 1e-3
    w = math.sqrt(2 * k / m)
    g, p = _dimer(k, m, A)
    limit = pnd.Simulation(g, dt=1e-6).stable_dt().dt
    dt = 10.3 * limit
    with pytest.raises(StabilityError, match="springs"):
        pnd.Simulation(g, dt=dt)
    g, p = _dimer(k, m, A)
    sim = pnd.Simulation(g, dt=dt, adaptive=True)
    ticks = 37
    sim.run(ticks)
    n = sim.substeps
    assert n == 11 and dt / n <= limit
    h = dt / n
    theta = math.acos(1 - (w * h) ** 2 / 2)
    ext = (p["x"][1, 0] - p["x"][0, 0]) - 0.1
    assert ext == pytest.approx(A * math.cos(ticks * n * theta), rel=1e-9, abs=1e-12)
    e = 0.5 * m * (p["v"] ** 2).sum() + 0.5 * k * ext ** 2
    # Verlet conserves v^2 + w^2 x^2 (1 - (w h)^2 / 4) here, which bounds E by its initial value
    assert e <= 0.5 * k * A ** 2 * (1 + 1e-9)


def test_substeps_follow_the_speed():
    """The acoustic limit h/(c0 + v_max) shrinks when the fluid moves fast and recovers when it stops."""
    n, dx, h, c0 = 6, 6e-3, 9e-3, 1.0
    L = n * dx
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.full(3, L), periodic=(True,) * 3))
    x = np.indices((n,) * 3).reshape(3, -1).T * dx
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, m=1000 * dx ** 3, rho=1000.0)
    sph.fluid(g, fl, h=h, rho0=1000.0, c0=c0, mu=1e-3, viscosity="morris", density="continuity")
    sim = pnd.Simulation(g, dt=5e-4, adaptive=True, adaptive_every=5)
    dt_rest = sim.stable_dt().dt
    assert dt_rest >= 5e-4
    sim.run(5)
    assert sim.substeps == 1
    fl["v"][:, 0] = 9.0 * c0  # a uniform translation: no force changes, only the CFL limit
    sim.run(5)
    # the acoustic criterion, 0.25 (h/2) / (c0 + v_max) = 1.125e-4 s, splits dt = 5e-4 s into 5
    assert sim.substeps == math.ceil(5e-4 / (0.25 * (h / 2) / (c0 + 9.0 * c0))) == 5
    fl["v"][:, 0] = 0.0
    sim.run(5)
    assert sim.substeps == 1
    assert np.isfinite(fl["x"]).all() and np.abs(fl["rho"] / 1000 - 1).max() < 1e-6


def test_too_many_substeps_are_refused_before_the_tick():
    g, p = _dimer()
    limit = pnd.Simulation(g, dt=1e-6).stable_dt().dt
    sim = pnd.Simulation(g, dt=50 * limit, adaptive=True, max_substeps=10)
    x0 = p["x"].copy()
    with pytest.raises(StabilityError, match="max_substeps = 10"):
        sim.step()
    assert np.array_equal(p["x"], x0) and sim.tick == 0


def test_profile_runs_the_adaptive_tick():
    """The profiler runs the tick itself: started mid-run (a tick between two re-evaluations), its ticks
    give the same state as the run's own, sub-steps included."""
    from pnd.solver.profile import profile

    runs = []
    for timed in (False, True):
        g, p = _dimer()
        sim = pnd.Simulation(g, dt=10.3 * pnd.Simulation(_dimer()[0], dt=1e-6).stable_dt().dt, adaptive=True)
        sim.run(7)
        assert sim.substeps == 11
        profile(sim, 30) if timed else sim.run(30)
        runs.append(p["x"].copy())
    np.testing.assert_array_equal(runs[0], runs[1])
