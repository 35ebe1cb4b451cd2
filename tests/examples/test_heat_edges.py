"""pnd.heat's heater and thermometer edges, against energy bookkeeping and the definition of the reading."""
import numpy as np
import pytest

import pnd
from pnd.errors import GraphError
from pnd.heat import HeatConduction, Heater, Thermometer, heat_content, set_material


def _bar(n=6, dx=0.01, conduct=True):
    g = pnd.Graph(2, pnd.Box([-0.05, -0.05], [0.15, 0.05]))
    x = np.stack([np.arange(n) * dx, np.zeros(n)], 1)
    bar = g.add_nodes("bar", pnd.Dual, x=x, m=np.linspace(0.1, 0.2, n))
    set_material(bar, kappa=50.0, cp=np.linspace(400.0, 500.0, n), rho=7800.0, T=np.linspace(290.0, 310.0, n))
    if conduct:
        g.connect(bar, "heat", bar, HeatConduction(h=2.5 * dx))
    return g, bar


def test_heater_adds_exactly_its_power_times_time():
    # conduction moves heat but conserves it, so the heat content grows by dt * sum(P g) every tick
    g, bar = _bar()
    P, dt = 40.0, 0.01
    g.connect(bar, "heater", bar, Heater(P))
    gate = np.array([1.0, 0.0, 1.0, 0.5, 0.0, 1.0])
    bar["gate"][:] = gate
    sim = pnd.Simulation(g, dt)
    q0 = heat_content(g)
    sim.run(100)
    assert heat_content(g) - q0 == pytest.approx(100 * dt * P * gate.sum(), rel=1e-9)


def test_heater_rate_per_node_without_conduction():
    g, bar = _bar(conduct=False)
    g.connect(bar, "heater", bar, Heater(25.0))
    bar["gate"][:] = [1, 0, 0, 1, 1, 0]
    T0 = bar["T"].copy()
    sim = pnd.Simulation(g, 0.02)
    sim.run(50)
    expect = T0 + 50 * 0.02 * 25.0 * bar["gate"] / (bar["m"] * bar["cp"])
    np.testing.assert_allclose(bar["T"], expect, rtol=1e-12)


def test_thermometer_reads_the_deviation_from_a_per_node_reference():
    g, bar = _bar()
    ref = np.linspace(300.0, 295.0, bar.n)
    g.connect(bar, "thermometer", bar, Thermometer(ref, span=4.0))
    dt = 0.01
    sim = pnd.Simulation(g, dt)
    sim.run(4)
    # the reading is taken where the heat edges see T: after the tick's first half step, i.e. the
    # temperature now minus the second half step dt/2 dT/dt
    T_seen = bar["T"] - 0.5 * dt * bar["dTdt"]
    np.testing.assert_allclose(bar["reading"], (T_seen - ref) / 4.0, rtol=0, atol=1e-12)
    assert np.ptp(bar["reading"]) > 1.0  # a real profile, not a constant


def test_bad_heaters_and_thermometers_are_refused_when_connected():
    g = pnd.Graph(2, pnd.Box([-1, -1], [1, 1]))
    plain = g.add_nodes("plain", pnd.Dual, x=np.zeros((2, 2)), m=1.0)
    with pytest.raises(GraphError, match="cp"):
        g.connect(plain, "heater", plain, Heater(1.0))
    with pytest.raises(GraphError, match="power"):
        Heater(-1.0)
    g2, bar = _bar()
    with pytest.raises(GraphError, match="3 values"):
        g2.connect(bar, "thermometer", bar, Thermometer([300.0, 301.0, 302.0]))
    with pytest.raises(GraphError, match="span"):
        Thermometer(300.0, span=0.0)
