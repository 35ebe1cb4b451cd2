"""The plan: printable data, ordered from declared reads and writes."""
import numba
import numpy as np
import pytest

import pnd
from pnd.edges.base import EdgeKind
from pnd.field import Field

Q = Field("q", (), role="state", unit="1")


@numba.njit(inline="always")
def _set_q(i, e, dst, ef, p, acc, L, per):
    acc[0][i] = dst[0][i, 0] * p[0]


@numba.njit(inline="always")
def _push_by_q(i, e, dst, ef, p, acc, L, per):
    acc[0][i, 0] += dst[0][i]


class SetQ(EdgeKind):
    """q = c * x (a stand-in for an equation of state)."""
    name = "set_q"
    connectivity = "self"
    dst_reads = ("x",)
    sets = ("q",)
    dst_new = (Q,)
    node = _set_q

    def params(self):
        return (2.0,)


class PushByQ(EdgeKind):
    """f_x += q (a stand-in for a pressure force)."""
    name = "push_by_q"
    connectivity = "self"
    dst_reads = ("q",)
    writes = ("f",)
    dst_new = (Q,)
    node = _push_by_q


def test_writer_runs_before_reader_whatever_the_connect_order():
    g = pnd.Graph(dim=2)
    p = g.add_nodes("p", pnd.Solid, x=[[1.0, 0.0], [3.0, 0.0]], m=1.0)
    g.connect(p, "push", p, PushByQ())  # reader first
    g.connect(p, "eos", p, SetQ())
    sim = pnd.Simulation(g, dt=1e-3)
    edges = [s.target for s in sim.plan.phase("edges")]
    assert edges == [str(("p", "eos", "p")), str(("p", "push", "p"))]
    np.testing.assert_allclose(p["f"][:, 0], [2.0, 6.0])  # q was fresh when read
    text = str(sim.plan)
    assert "set_q" in text and "push_by_q" in text and "stage1" in text


def test_plan_phases_follow_the_tick_skeleton():
    g = pnd.Graph(dim=2, box=pnd.Box([0, 0], [1, 1]))
    w = g.add_nodes("w", pnd.Dual, x=np.random.default_rng(0).random((5, 2)), m=1.0)
    g.add_nodes("h", pnd.Neuron, n=3)
    g.connect(w, "bond", w, pnd.Hooke(k=1.0), pairs=[[0, 1], [1, 2]])
    g.connect(w, "signal", "h", pnd.Dense("relu", src_field="gate"))
    g.connect("h", "signal", w, pnd.Dense("linear"))
    sim = pnd.Simulation(g, dt=1e-3, dT=1e-2)
    phases = [s.phase for s in sim.plan.steps]
    order = ["network", "stage1", "zero", "edges", "stage2"]
    seen = [p for p in order if p in phases]
    assert seen == order
    assert max(i for i, p in enumerate(phases) if p == "network") < min(i for i, p in enumerate(phases) if p == "stage1")
    assert sim.plan.clocks == {"physics": 1, "neuron": 10}


def test_scene_without_heat_has_no_temperature_anywhere():
    g = pnd.Graph(dim=2, box=pnd.Box([0, 0], [1, 1]))
    g.add_nodes("fluid", pnd.Fluid, x=np.random.default_rng(0).random((5, 2)), m=1.0)
    s = g.add_nodes("solid", pnd.Solid, x=np.random.default_rng(1).random((5, 2)), m=1.0)
    g.connect(s, "bond", s, pnd.Hooke(k=1.0), pairs=[[0, 1]])
    sim = pnd.Simulation(g, dt=1e-3)
    for ns in g.nodes.values():
        assert "T" not in ns.fields and "dTdt" not in ns.fields
    assert not sim.plan.touches("T") and not sim.plan.touches("dTdt")
    assert "heat" not in str(sim.plan).lower() and "T +=" not in str(sim.plan)


def test_neurons_only_scene_runs_without_physics_steps():
    g = pnd.Graph(dim=2)
    g.add_nodes("i", pnd.Neuron, n=3)
    g.add_nodes("o", pnd.Neuron, n=2)
    g.connect("i", "signal", "o", pnd.Dense("linear"))
    sim = pnd.Simulation(g, dt=1.0)
    g["i"]["a"][:] = [1.0, 2.0, 3.0]
    sim.run(3)
    lin = g.edges[("i", "signal", "o")].law.linear
    expect = lin.weight.detach().numpy() @ np.array([1.0, 2, 3], np.float32) + lin.bias.detach().numpy()
    np.testing.assert_allclose(g["o"]["a"], expect, atol=1e-6)
    assert {s.phase for s in sim.plan.steps} == {"network", "guards"}  # no physics step at all


def test_empty_and_single_particle_sets_run():
    g = pnd.Graph(dim=3, box=pnd.Box([0, 0, 0], [1, 1, 1], periodic=(True, True, True)))
    e = g.add_nodes("empty", pnd.Solid, n=0)
    one = g.add_nodes("one", pnd.Solid, x=[[0.5, 0.5, 0.5]], m=1.0, v=[[1.0, 0, 0]])
    g.connect(e, "bond", e, pnd.Hooke(k=1.0), pairs=np.zeros((0, 2), int))
    g.connect(one, "tether", one, pnd.Tether(k=1.0))
    sim = pnd.Simulation(g, dt=1e-3)
    sim.run(100)
    assert np.all(np.isfinite(one["x"]))
    assert e["x"].shape == (0, 3)


def test_run_by_time_and_ticks():
    g = pnd.Graph(dim=1)
    g.add_nodes("p", pnd.Solid, x=[[0.0]], v=[[1.0]], m=1.0)
    sim = pnd.Simulation(g, dt=0.01)
    sim.run(t_end=0.5)
    assert sim.tick == 50
    sim.run(25)
    assert sim.t == pytest.approx(0.75)
    np.testing.assert_allclose(g["p"]["x"], [[0.75]])
    with pytest.raises(pnd.PlanError):
        sim.run(t_end=0.1)
    with pytest.raises(pnd.PlanError):
        sim.run(n_ticks=5, t_end=1.0)


def test_hooks_run_every_k_ticks_at_their_point():
    g = pnd.Graph(dim=1)
    g.add_nodes("p", pnd.Solid, x=[[0.0]], m=1.0)
    sim = pnd.Simulation(g, dt=0.1)
    pre, post = [], []
    sim.add_hook(lambda s: pre.append(s.tick), every=3, at="pre_tick")
    sim.add_hook(lambda s: post.append(s.tick), every=4)
    sim.run(10)
    assert pre == [0, 3, 6, 9]
    assert post == [1, 5, 9]  # post hooks see the tick already counted
    with pytest.raises(pnd.PlanError):
        sim.add_hook(lambda s: None, every=0)
    with pytest.raises(pnd.PlanError):
        sim.add_hook(lambda s: None, at="middle")


def _dual_scene():
    import torch

    torch.manual_seed(0)  # the dense layers' initial weights
    g = pnd.Graph(dim=2, box=pnd.Box([0, 0], [1, 1]))
    w = g.add_nodes("w", pnd.Dual, x=np.random.default_rng(0).random((5, 2)), m=1.0)
    g.add_nodes("h", pnd.Neuron, n=3)
    g.connect(w, "bond", w, pnd.Hooke(k=1.0), pairs=[[0, 1], [1, 2]])
    g.connect(w, "repel", w, pnd.Repulsion(A=1.0, r0=0.3))
    g.connect(w, "signal", "h", pnd.Dense("relu", src_field="gate"))
    g.connect("h", "signal", w, pnd.Dense("linear"))
    w["gate"][:] = np.linspace(0.0, 1.0, 5)
    w["v"][:] = np.random.default_rng(1).normal(size=(5, 2)) * 0.1
    return g, pnd.Simulation(g, dt=1e-3, dT=1e-3)


def test_the_plan_is_the_program():
    """Calling every step's callables in the printed order is the tick: the same state, bit for bit."""
    (ga, a), (gb, b) = _dual_scene(), _dual_scene()
    for _ in range(3):
        a.step()
        for s in b.plan.steps:
            assert s.calls and len(s.calls) == len(s.calls_1)
            for c in s.calls:
                c()
        b.tick += 1
    for name in ("w", "h"):
        for f, arr in ga[name].fields.items():
            np.testing.assert_array_equal(arr, gb[name].fields[f], err_msg=f"{name}.{f}")
    phases = [s.phase for s in b.plan.steps]
    assert phases.index("neighbours") == phases.index("stage1") + 1


def test_hooks_and_guards_are_steps():
    _, sim = _dual_scene()
    sim.add_hook(lambda s: None, every=4, at="neuron", name="controller")
    sim.add_hook(lambda s: None, at="pre_tick", name="sensor")
    steps = sim.plan.steps
    assert steps[0].phase == "hooks" and steps[0].target == "pre_tick"
    hooks = [i for i, s in enumerate(steps) if s.phase == "hooks" and s.target == "neuron"]
    network = [i for i, s in enumerate(steps) if s.phase == "network"]
    assert len(hooks) == 1 and hooks[0] == max(network) + 1 and steps[hooks[0]].stride == 4
    assert steps[-1].phase == "guards" and steps[-1].stride == 100
    assert "controller every 4 ticks" in str(sim.plan)


def test_updater_steps_declare_their_fields():
    _, sim = _dual_scene()
    s1, s2 = sim.plan.phase("stage1"), sim.plan.phase("stage2")
    assert [(s.reads, s.writes) for s in s1] == [(("f", "m", "v", "x"), ("v", "x"))]
    assert [(s.reads, s.writes) for s in s2] == [(("f", "m", "v"), ("v",))]
