"""A known-optimal policy: the travelling wave s -> s+1 on a 10-state ring.

Action a in state s gives reward 1 iff a == (s+1) % 10 and moves to state a,
so Q*(s, s+1) = 1 / (1 - gamma) = 2 and Q*(s, a != s+1) = gamma * 2 = 1.
"""
import numpy as np
import pytest
import torch

from pnd.learn import DQNAgent, DQNConfig

from ._mdp import N, WaveEnv, mlp, one_hot


def test_learns_travelling_wave():
    cfg = DQNConfig(epsilon_episodes=100, seed=0)  # gamma 0.5, Adam 1e-3, mse: paper values
    net = mlp(seed=0)
    agent = DQNAgent(net, N, cfg)
    first_layer = net[0].weight
    WaveEnv(length=10).run(agent, 200 * 10)  # 200 episodes of 10 steps

    assert agent.q_net is net and net[0].weight is first_layer  # trained in place
    Q = np.array([agent.q_values(one_hot(s)) for s in range(N)])
    optimal = (np.arange(N) + 1) % N
    assert [agent.greedy(one_hot(s)) for s in range(N)] == optimal.tolist()
    q_best = Q[np.arange(N), optimal]
    assert np.allclose(q_best, 1.0 / (1.0 - cfg.gamma), rtol=0.10), q_best
    q_other = Q[~np.eye(N, dtype=bool)[optimal]]
    assert np.allclose(q_other, cfg.gamma / (1.0 - cfg.gamma), atol=0.2)


def test_train_step_metrics_and_target_sync():
    cfg = DQNConfig(batch_size=8, learning_starts=8, target_update=5, seed=1)
    agent = DQNAgent(mlp(1), N, cfg)
    out = None
    for i in range(20):
        s = i % N
        out = agent.observe(one_hot(s), (s + 1) % N, 1.0, one_hot((s + 1) % N), False) or out
    assert set(out) == {"loss", "mae"} and out["loss"] >= 0 and out["mae"] >= 0
    assert agent.grad_steps == 13 and agent.env_steps == 20
    # last sync at grad step 10: target differs from online after 3 more steps
    assert any(not torch.equal(p, q) for p, q in zip(agent.q_net.parameters(), agent.target_net.parameters()))
    agent.sync_target()
    assert all(torch.equal(p, q) for p, q in zip(agent.q_net.parameters(), agent.target_net.parameters()))


def test_no_replay_no_target_trains_online():
    cfg = DQNConfig(replay=False, target_network=False, seed=2)
    net = mlp(2)
    agent = DQNAgent(net, N, cfg)
    assert agent.replay is None and agent.target_net is None
    before = [p.detach().clone() for p in net.parameters()]
    out = agent.observe(one_hot(0), 1, 1.0, one_hot(1), True)
    assert out is not None and agent.grad_steps == 1
    assert any(not torch.equal(a, b) for a, b in zip(before, net.parameters()))
    with pytest.raises(RuntimeError, match="replay"):
        agent.train_step()


def test_act_epsilon_extremes_and_validation():
    agent = DQNAgent(mlp(3), N, DQNConfig(seed=3))
    o = one_hot(4)
    assert all(agent.act(o, 0.0) == agent.greedy(o) for _ in range(5))
    acts = {agent.act(o, 1.0) for _ in range(200)}
    assert acts == set(range(N))
    assert agent.epsilon == 1.0
    with pytest.raises(ValueError, match="epsilon"):
        agent.act(o, 1.5)
    with pytest.raises(ValueError, match="obs_dim"):
        agent.act(np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="n_actions"):
        DQNAgent(mlp(3), 0)
    bad = DQNAgent(mlp(3), 7)  # network has 10 outputs
    with pytest.raises(ValueError, match="shape"):
        bad.greedy(o)
