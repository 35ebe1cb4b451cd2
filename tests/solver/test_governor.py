"""Threads that adapt (``pnd.solver.governor``): on a simulated machine whose per-tick cost at each
thread count is known, the governor's total time is held against the best fixed choice; on a real
scene, switching thread counts mid-run changes no bit of the result."""
from __future__ import annotations

import numba
import numpy as np
import pytest

import pnd
from pnd.solver.governor import ThreadGovernor


class Machine:
    """A fake clock: a tick at ``n`` threads costs ``cost(n, now)`` seconds."""

    def __init__(self, cost):
        self.now = 0.0
        self.n = 2
        self.cost = cost
        self.log = []  # (time, threads) of every switch

    def clock(self):
        return self.now

    def set_threads(self, n):
        if n != self.n:
            self.log.append((self.now, n))
        self.n = n

    def ticks(self, m):
        for _ in range(m):
            self.now += self.cost(self.n, self.now)
        return m


def _run(cost, n_ticks, **attrs):
    m = Machine(cost)
    g = ThreadGovernor(2, clock=m.clock)
    for k, v in attrs.items():
        setattr(g, k, v)
    done = g.run(m.ticks, n_ticks, m.set_threads)
    assert done == n_ticks
    return m, g


def test_idle_machine_keeps_both_threads():
    cost = {2: 0.5e-3, 1: 1.0e-3}
    m, g = _run(lambda n, t: cost[n], 40_000)  # 20 s on two threads
    assert g.current == 2
    assert m.now <= 1.02 * 40_000 * cost[2]  # probing one thread costs under 2 %


def test_loaded_machine_runs_on_one_thread_within_the_target():
    cost = {2: 5.0e-3, 1: 1.7e-3}  # one busy process: a parked thread makes every region wait
    m, g = _run(lambda n, t: cost[n], 12_000)
    assert g.current == 1
    assert m.now <= 1.1 * 12_000 * cost[1]  # the bound is 1.25


def test_two_threads_ten_times_slower_cost_a_short_run_one_slow_tick():
    """Two busy processes beside the paper tube: two threads ran 10x slower than one (26 against 262 ms
    per tick, ``benchmarks/latest.json`` of 2026-12-22).  A run starts on one thread and a probe stops
    after its first tick once it has clearly lost, so a 2 s run pays one slow tick, and a long one
    about the ``overhead`` fraction; starting on two threads, or probing three ticks, cost a 2 s run 1.8x (31 s: 1.14x)."""
    cost = {2: 0.262, 1: 0.026}
    m, g = _run(lambda n, t: cost[n], 80)  # 2 s on one thread
    assert g.current == 1 and g.probes == 1
    assert m.now <= 80 * cost[1] + cost[2] + 1e-9
    m, g = _run(lambda n, t: cost[n], 1200)  # 31 s
    assert m.now <= (1 + 2 * ThreadGovernor.overhead) * 1200 * cost[1]


def test_lucky_chunks_do_not_make_it_flap():
    rng = np.random.default_rng(0)

    def cost(n, t):  # two threads: mostly parked (8 ms), now and then the other process sleeps (0.4 ms)
        return 1.7e-3 if n == 1 else (0.4e-3 if rng.random() < 0.3 else 8e-3)

    m, g = _run(cost, 12_000)
    assert g.switches <= 6
    assert m.now <= 1.25 * 12_000 * 1.7e-3


def test_load_that_arrives_is_seen_within_a_second_and_load_that_leaves_within_the_longest_wait():
    def arrives(n, t):
        return (0.5e-3 if t < 3.0 else 5e-3) if n == 2 else 1.0e-3

    m, g = _run(arrives, 20_000)
    to_one = [t for t, n in m.log if n == 1 and t >= 3.0]
    assert g.current == 1 and to_one and to_one[0] - 3.0 < 1.0

    def leaves(n, t):
        return (5e-3 if t < 3.0 else 0.5e-3) if n == 2 else 1.0e-3

    m, g = _run(leaves, 40_000)
    back = [t for t, n in m.log if n == 2 and t >= 3.0]
    assert g.current == 2 and back and back[0] - 3.0 < 2 * ThreadGovernor.max_wait_s


def test_a_stopped_run_ends_at_the_tick_it_stopped():
    m = Machine(lambda n, t: 1e-3)
    g = ThreadGovernor(2, clock=m.clock)
    state = {"done": 0}

    def ticks(k):  # as Simulation.run's: a guard that trips ends the chunk early
        for i in range(k):
            m.now += 1e-3
            state["done"] += 1
            if state["done"] == 7:
                return i + 1
        return k

    assert g.run(ticks, 1000, m.set_threads, stopped=lambda: state["done"] >= 7) == 7 == state["done"]


class Flapper(ThreadGovernor):
    """Switches at every chunk: every probe wins at once."""
    margin = float("inf")
    confirm = 1
    first_wait_s = 0.0
    max_wait_s = 0.0
    chunk_s = 1e-9  # one tick per chunk
    min_ticks = 1
    min_probe_ticks = 1


def _sph_box():
    from pnd import sph

    n, dx = 9, 6e-3
    L = n * dx
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.full(3, L), periodic=(True, True, True)))
    x = np.indices((n, n, n)).reshape(3, -1).T * dx
    rng = np.random.default_rng(1)
    v = rng.normal(0, 2e-3, x.shape)
    fl = g.add_nodes("fluid", pnd.Fluid, x=x + rng.normal(0, 3e-4, x.shape), v=v, m=1000 * dx ** 3, rho=1000.0)
    sph.fluid(g, fl, h=9e-3, rho0=1000.0, c0=1.0, mu=0.1, viscosity="morris", density="continuity", kernel="lucy")
    return pnd.Simulation(g, dt=1e-3, parallel=True)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs numba with two threads")
def test_switching_threads_mid_run_changes_no_bit():
    fixed, flapping = _sph_box(), _sph_box()
    fixed.threads = 2
    fixed.run(40)
    flapping._governor = Flapper(2)
    flapping.run(40)
    assert flapping._governor.switches >= 20  # it did run on one thread and on two, many times
    for f in ("x", "v", "rho"):
        np.testing.assert_array_equal(flapping.graph["fluid"][f], fixed.graph["fluid"][f])
    assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS  # the caller's count restored


def test_threads_setting_is_checked():
    sim = _sph_box()
    for bad in (0, -1, "two", 1.5, True):
        with pytest.raises(pnd.errors.PlanError, match="threads"):
            sim.threads = bad
    sim.threads = 1
    assert sim.threads == 1
