"""The duality: the scheduler's forward pass over neuron nodes equals torch, and trains as torch."""
import numpy as np
import pytest
import torch

import pnd


def _scene(n_sections=10, per_section=7, seed=0):
    """A ring of duals: sensor = every dual reads its gate, motor = every dual, grouped by section."""
    torch.manual_seed(seed)
    n = n_sections * per_section
    g = pnd.Graph(dim=2, box=pnd.Box([-1, -1], [1, 1]))
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    wall = g.add_nodes("wall", pnd.Dual, x=np.stack([np.cos(th), np.sin(th)], 1) * 0.5, m=1.0)
    section = np.repeat(np.arange(n_sections), per_section)
    wall.add_subset("sensor", np.arange(n))
    wall.add_subset("motor", np.arange(n))
    h1 = g.add_nodes("h1", pnd.Neuron, n=50)
    h2 = g.add_nodes("h2", pnd.Neuron, n=50)
    g.connect(wall.subset("sensor"), "signal", h1, pnd.Dense("relu", src_field="gate", src_groups=section))
    g.connect(h1, "signal", h2, pnd.Dense("relu"))
    g.connect(h2, "signal", wall.subset("motor"), pnd.Dense("linear", dst_groups=section))
    return g, wall, section


def _sequential(g):
    lins = [es.law.linear for es in g.edges.values()]
    seq = torch.nn.Sequential(torch.nn.Linear(10, 50), torch.nn.ReLU(), torch.nn.Linear(50, 50), torch.nn.ReLU(), torch.nn.Linear(50, 10))
    with torch.no_grad():
        for a, b in zip([seq[0], seq[2], seq[4]], lins):
            a.weight.copy_(b.weight)
            a.bias.copy_(b.bias)
    return seq


def test_scheduler_forward_equals_torch_sequential():
    g, wall, section = _scene()
    sim = pnd.Simulation(g, dt=1e-3, dT=1.0)
    seq = _sequential(g)
    rng = np.random.default_rng(0)
    for _ in range(5):
        state = rng.integers(0, 2, 10).astype(float)
        wall["gate"][:] = state[section]
        sim.forward()
        q = seq(torch.tensor(state, dtype=torch.float32)[None]).detach().numpy()[0]
        # every motor dual of a section holds that section's output
        np.testing.assert_allclose(wall["a"], q[section], atol=1e-6, rtol=0)
        # and the module view of the same edges agrees
        q2 = sim.network(torch.tensor(state, dtype=torch.float32)[None]).detach().numpy()[0]
        np.testing.assert_allclose(q2, q, atol=1e-6, rtol=0)


def test_module_shares_parameters_and_trains_with_a_torch_optimiser():
    g, wall, section = _scene()
    sim = pnd.Simulation(g, dt=1e-3, dT=1.0)
    net = sim.network
    graph_params = {id(es.law.linear.weight) for es in g.edges.values()} | {id(es.law.linear.bias) for es in g.edges.values()}
    assert {id(p) for p in net.parameters()} == graph_params  # the same tensors, no copies
    opt = torch.optim.Adam(net.parameters(), lr=1e-2)
    x = torch.eye(10)
    target = torch.roll(torch.eye(10), 1, dims=1)  # "contract section i+1 next"
    loss0 = torch.nn.functional.mse_loss(net(x), target).item()
    for _ in range(300):
        opt.zero_grad()
        loss = torch.nn.functional.mse_loss(net(x), target)
        loss.backward()
        opt.step()
    assert loss.item() < 0.05 * loss0
    # the scheduler now runs the trained weights
    wall["gate"][:] = (section == 3).astype(float)
    sim.forward()
    q = wall["a"][wall.subsets["motor"]]
    assert section[np.argmax(q)] == 4


def test_neuron_clock_fires_on_ticks_0_K_2K_and_motor_values_hold():
    g, wall, section = _scene()
    K = 25
    sim = pnd.Simulation(g, dt=0.04, dT=1.0)
    assert sim.clocks["neuron"] == K
    fired = []
    sim.add_hook(lambda s: fired.append(s.tick), at="neuron")
    held = []

    def perturb(s):
        # change the sensor every tick: only neuron ticks may pick it up
        wall["gate"][:] = (section == (s.tick % 10)).astype(float)

    def record(s):
        held.append(wall["a"].copy())

    sim.add_hook(perturb, at="pre_tick")
    sim.add_hook(record, at="post_tick")
    sim.run(3 * K + 1)
    assert fired == [0, K, 2 * K, 3 * K]
    held = np.array(held)
    for start in (0, K, 2 * K):
        block = held[start:start + K]
        assert np.all(block == block[0])
    assert not np.array_equal(held[0], held[K])


def test_dT_must_be_a_whole_multiple_of_dt():
    g, *_ = _scene()
    with pytest.raises(pnd.PlanError, match="whole multiple"):
        pnd.Simulation(g, dt=0.3, dT=1.0)


def test_signal_edge_into_a_particle_kind_is_refused_and_graph_unchanged():
    g, wall, _ = _scene()
    f = g.add_nodes("fluid", pnd.Fluid, x=np.zeros((3, 2)), m=1.0)
    before = (dict(g.edges), {k: set(v.fields) for k, v in g.nodes.items()})
    with pytest.raises(pnd.GraphError, match="neuron kinds"):
        g.connect("h2", "signal", f, pnd.Dense("linear"))
    assert (dict(g.edges), {k: set(v.fields) for k, v in g.nodes.items()}) == before
