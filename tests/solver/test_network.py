"""The duality: the scheduler's forward pass over neuron nodes equals torch, and trains as torch.

Two paths: dense edges (torch modules owned by the edge sets) and synapse edges (bonds between
neuron sets, run by the same compiled edge loop as the spring forces).  Each is compared with a
``torch.nn.Sequential`` of fresh modules whose weights are copied from the graph."""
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
    lins = [es.linear for es in g.edges.values()]
    seq = torch.nn.Sequential(torch.nn.Linear(10, 50), torch.nn.ReLU(), torch.nn.Linear(50, 50), torch.nn.ReLU(), torch.nn.Linear(50, 10))
    with torch.no_grad():
        for a, b in zip([seq[0], seq[2], seq[4]], lins):
            a.weight.copy_(b.weight)
            a.bias.copy_(b.bias)
    # fresh modules holding copies: the comparison checks the pass, not that it calls these modules
    assert not {id(p) for p in seq.parameters()} & {id(p) for lin in lins for p in lin.parameters()}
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
    graph_params = {id(es.linear.weight) for es in g.edges.values()} | {id(es.linear.bias) for es in g.edges.values()}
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


def _synapse_net(seed=0):
    """3-4-2 network of synapse edges (all-to-all pairs, random weights) with relu / linear activations."""
    from pnd.edges.signal import Activation, Synapse

    rng = np.random.default_rng(seed)
    g = pnd.Graph(dim=2)
    for name, n in (("inp", 3), ("hid", 4), ("out", 2)):
        g.add_nodes(name, pnd.Neuron, n=n)
    p1, p2 = np.argwhere(np.ones((3, 4))), np.argwhere(np.ones((4, 2)))
    rng.shuffle(p1)  # the pair order is the user's: the loop must not depend on it
    s1 = g.connect("inp", "synapse", "hid", Synapse(rng.normal(size=len(p1))), pairs=p1)
    g.connect("hid", "update", "hid", Activation("relu"))
    s2 = g.connect("hid", "synapse", "out", Synapse(rng.normal(size=len(p2))), pairs=p2)
    g.connect("out", "update", "out", Activation("linear"))
    g["hid"]["b"][:] = rng.normal(size=4)
    g["out"]["b"][:] = rng.normal(size=2)
    return g, s1, s2


def _copied_sequential(g, s1, s2):
    """Fresh torch modules whose weights are copied from the synapse arrays and bias fields."""
    seq = torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.ReLU(), torch.nn.Linear(4, 2)).double()
    with torch.no_grad():
        for lin, es in ((seq[0], s1), (seq[2], s2)):
            W = np.zeros(tuple(lin.weight.shape))
            W[es.pairs[:, 1], es.pairs[:, 0]] = es.data["w"]
            lin.weight.copy_(torch.from_numpy(W))
            lin.bias.copy_(torch.from_numpy(g[es.dst.set.name]["b"].copy()))
    return seq


def test_synapse_network_tick_equals_torch_sequential_with_copied_weights():
    g, s1, s2 = _synapse_net()
    sim = pnd.Simulation(g, dt=1e-3, dT=5e-3)
    # the synapses run as bonds through the physics edges' loop, on the neuron clock
    edges = [s for s in sim.plan.steps if s.phase == "edges"]
    assert [(s.clock, s.what.endswith("[bonds]")) for s in edges] == [("neuron", True), ("neuron", False),
                                                                        ("neuron", True), ("neuron", False)]
    seq = _copied_sequential(g, s1, s2)
    rng = np.random.default_rng(1)
    for k in range(3):
        x = rng.normal(size=3)
        g["inp"]["a"][:] = x
        tick = sim.tick
        sim.run(5)  # one neuron tick (the first of the five) and four physics-only ticks
        assert tick % 5 == 0
        want = seq(torch.from_numpy(x)[None]).detach().numpy()[0]
        np.testing.assert_allclose(g["out"]["a"], want, atol=1e-6, rtol=0)
    # the weights are read when a Simulation is built: a new one runs the edited array
    s2.data["w"][:] = 0.0
    pnd.Simulation(g, dt=1e-3, dT=5e-3).forward()
    np.testing.assert_allclose(g["out"]["a"], g["out"]["b"], atol=1e-15)


def test_synapse_kind_reused_on_two_layers_keeps_two_weight_arrays():
    from pnd.edges.signal import Activation, Synapse

    g = pnd.Graph(dim=2)
    for name, n in (("inp", 2), ("hid", 2), ("out", 1)):
        g.add_nodes(name, pnd.Neuron, n=n)
    law = Synapse(0.5)
    s1 = g.connect("inp", "synapse", "hid", law, pairs=[[0, 0], [1, 1]])
    s2 = g.connect("hid", "synapse", "out", law, pairs=[[0, 0], [1, 0]])
    g.connect("hid", "update", "hid", Activation("linear"))
    g.connect("out", "update", "out", Activation("linear"))
    s1.data["w"][:] = [2.0, 3.0]
    np.testing.assert_array_equal(s2.data["w"], [0.5, 0.5])
    sim = pnd.Simulation(g, dt=1.0)
    g["inp"]["a"][:] = [1.0, 1.0]
    sim.forward()
    np.testing.assert_allclose(g["hid"]["a"], [2.0, 3.0])
    np.testing.assert_allclose(g["out"]["a"], [0.5 * 2.0 + 0.5 * 3.0])


def test_synapse_errors_name_the_edge_set_and_leave_the_graph_unchanged():
    from pnd.edges.signal import Synapse

    g = pnd.Graph(dim=2)
    g.add_nodes("inp", pnd.Neuron, n=2)
    g.add_nodes("out", pnd.Neuron, n=2)
    f = g.add_nodes("fluid", pnd.Fluid, x=np.zeros((2, 2)), m=1.0)
    before = {k: set(v.fields) for k, v in g.nodes.items()}
    with pytest.raises(pnd.GraphError, match="3 values for 2 synapses"):
        g.connect("inp", "synapse", "out", Synapse([1.0, 2.0, 3.0]), pairs=[[0, 0], [1, 1]])
    with pytest.raises(pnd.GraphError, match="neuron kinds"):
        g.connect("inp", "synapse", f, Synapse(1.0), pairs=[[0, 0]])
    with pytest.raises(pnd.GraphError, match="recurrent"):
        g.connect("inp", "synapse", "inp", Synapse(1.0), pairs=[[0, 1]])
    with pytest.raises(pnd.GraphError, match="w .*finite"):
        Synapse([1.0, np.nan])
    assert g.edges == {} and {k: set(v.fields) for k, v in g.nodes.items()} == before


def test_a_dense_edge_fed_by_synapses_is_refused_before_any_tick():
    from pnd.edges.signal import Activation, Synapse

    g = pnd.Graph(dim=2)
    for name in ("inp", "hid", "out"):
        g.add_nodes(name, pnd.Neuron, n=2)
    g.connect("inp", "synapse", "hid", Synapse(1.0), pairs=[[0, 0], [1, 1]])
    g.connect("hid", "update", "hid", Activation("relu"))
    g.connect("hid", "signal", "out", pnd.Dense("linear"))
    with pytest.raises(pnd.PlanError, match="dense layers run first"):
        pnd.Simulation(g, dt=1.0)


@pytest.mark.parametrize("act", ["relu", "linear", "tanh", "sigmoid"])
def test_activation_node_update_equals_torch(act):
    from pnd.edges.signal import Activation, Synapse

    g = pnd.Graph(dim=2)
    g.add_nodes("inp", pnd.Neuron, n=1)
    g.add_nodes("out", pnd.Neuron, n=5)
    w = np.array([-2.0, -0.5, 0.0, 0.7, 3.0])
    g.connect("inp", "synapse", "out", Synapse(w), pairs=[[0, k] for k in range(5)])
    g.connect("out", "update", "out", Activation(act))
    g["out"]["b"][:] = 0.25
    sim = pnd.Simulation(g, dt=1.0)
    g["inp"]["a"][:] = 1.5
    sim.forward()
    z = torch.from_numpy(1.5 * w + 0.25)
    want = {"relu": torch.relu, "linear": lambda v: v, "tanh": torch.tanh, "sigmoid": torch.sigmoid}[act](z).numpy()
    np.testing.assert_allclose(g["out"]["a"], want, rtol=1e-14, atol=1e-15)


def test_the_neuron_pass_leaves_autograd_as_it_found_it():
    import torch

    from pnd.solver.network import NetworkRunner

    g = pnd.Graph(dim=3)
    for name, n in (("in", 3), ("h", 4), ("out", 2)):
        g.add_nodes(name, pnd.Neuron, n=n)
    g.connect("in", "signal", "h", pnd.Dense("relu"))
    g.connect("h", "signal", "out", pnd.Dense("linear"))
    runner = NetworkRunner([es for es in g.edges.values()])
    calls = runner.layer_calls()
    for mode in (True, False):
        torch.set_grad_enabled(mode)
        for c in calls:
            c()
        assert torch.is_grad_enabled() is mode  # restored after the last layer
    torch.set_grad_enabled(True)
    calls[0]()
    assert not torch.is_grad_enabled()  # inside the pass

    def broken(*layer):
        raise RuntimeError("a layer that fails")

    runner._layer = broken  # the next layer raises: autograd comes back all the same
    with pytest.raises(RuntimeError):
        calls[1]()
    assert torch.is_grad_enabled()
