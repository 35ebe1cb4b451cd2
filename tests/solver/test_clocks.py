"""Named clocks: an edge kind on a third clock runs every k-th tick, against the analytic count."""
import math

import numba
import numpy as np
import pytest

import pnd
from pnd.edges.base import EdgeKind
from pnd.errors import PlanError
from pnd.field import Field

COUNT = Field("count", (), role="state", unit="1")
Q = Field("q", (), role="state", unit="K")


@numba.njit(inline="always")
def _count(i, e, dst, ef, p, acc, L, per):
    acc[0][i] = dst[0][i] + 1.0


@numba.njit(inline="always")
def _exchange(i, e, dst, ef, p, acc, L, per):
    acc[0][i] = dst[0][i] + p[0] * (p[1] - dst[0][i])


class Counter(EdgeKind):
    """count += 1 on every tick of its clock."""
    name = "counter"
    connectivity = "self"
    clock = "slow"
    dst_reads = ("count",)
    sets = ("count",)
    dst_new = (COUNT,)
    node = _count


class BathExchange(EdgeKind):
    """q relaxes towards a bath: q += a (q_bath - q) per tick of its clock (a dimensionless, q_bath in K)."""
    name = "bath_exchange"
    connectivity = "self"
    dst_reads = ("q",)
    sets = ("q",)
    dst_new = (Q,)
    node = _exchange

    def __init__(self, a, q_bath):
        self.a, self.q_bath = a, q_bath

    def params(self):
        return (self.a, self.q_bath)


def _graph():
    g = pnd.Graph(dim=2)
    p = g.add_nodes("p", pnd.Solid, x=[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], m=1.0)
    g.connect(p, "count", p, Counter())
    g.connect(p, "exchange", p, BathExchange(0.25, 300.0).on_clock("sensor"))
    return g, p


@pytest.mark.parametrize("n", [1, 10, 11, 37, 100])
def test_a_third_clock_runs_every_kth_tick(n):
    g, p = _graph()
    p["q"][:] = [200.0, 300.0, 400.0]
    q0 = p["q"].copy()
    sim = pnd.Simulation(g, dt=1e-3, clocks={"slow": 10, "sensor": 7})
    seen = []
    sim.add_hook(lambda s: seen.append(s.tick), every=2, at="slow")
    sim.run(n)
    slow, sensor = math.ceil(n / 10), math.ceil(n / 7)  # ticks 0, k, 2k, ... below n
    np.testing.assert_array_equal(p["count"], slow)
    np.testing.assert_allclose(p["q"], 300.0 + (q0 - 300.0) * 0.75 ** sensor, rtol=1e-14)
    assert seen == list(range(0, n, 20))  # every 2nd slow tick, before the physics of that tick


def test_the_plan_shows_the_clocks_and_holds_the_callables():
    g, _ = _graph()
    sim = pnd.Simulation(g, dt=1e-3, clocks={"slow": 10, "sensor": 7}, dT=5e-3)
    assert sim.plan.clocks == {"physics": 1, "neuron": 5, "sensor": 7, "slow": 10}
    slow = sim.plan.on("slow")
    assert [s.phase for s in slow] == ["edges"] and slow[0].stride == 10 and callable(slow[0].calls[0])
    assert slow[0].reads == ("count",) and slow[0].writes == ("count",)
    assert "slow every 10 ticks" in str(sim.plan)
    assert all(s.calls for s in sim.plan.steps)  # every step holds what it runs


def test_clock_errors_name_the_clock():
    g, _ = _graph()
    with pytest.raises(PlanError, match="'sensor'"):
        pnd.Simulation(g, dt=1e-3, clocks={"slow": 10})  # no stride for the sensor clock
    with pytest.raises(PlanError, match="unknown clocks"):
        pnd.Simulation(g, dt=1e-3, clocks={"slow": 10, "sensor": 7, "slwo": 3})
    with pytest.raises(PlanError, match="whole number"):
        pnd.Simulation(g, dt=1e-3, clocks={"slow": 2.5, "sensor": 7})
    sim = pnd.Simulation(g, dt=1e-3, clocks={"slow": 10, "sensor": 7})
    with pytest.raises(PlanError, match="unknown point"):
        sim.add_hook(lambda s: None, at="fast")
