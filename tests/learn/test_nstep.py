"""n-step returns (pnd.learn.nstep) and the reward scale of DQNConfig.

The learning test uses a ring whose reward depends on a hidden flag, the structure that
made the laptop tube's one-step DQN unreliable: the fluid keeps flowing after a forward
step, and the sensors do not show it.
"""
import numpy as np
import pytest
import torch

from pnd.learn import DQNAgent, DQNConfig, ReplayBuffer
from pnd.learn.nstep import NStepAccumulator

from ._mdp import N, mlp, one_hot


def _brute_force(rewards, dones, n, gamma):
    """(start, G, steps, done) of every n-step transition, by direct summation."""
    out = []
    T = len(rewards)
    for t in range(T):
        g, k, d = 0.0, 0, False
        for j in range(n):
            if t + j >= T:
                break
            g += gamma ** j * rewards[t + j]
            k += 1
            if dones[t + j]:
                d = True
                break
        out.append((t, g, k, d))
    return out


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_accumulator_matches_direct_sums(n):
    rng = np.random.default_rng(n)
    gamma = 0.7
    T = 23
    rewards = rng.standard_normal(T)
    dones = np.zeros(T, bool)
    dones[9] = True  # a terminal state inside the stream: nothing crosses it
    acc = NStepAccumulator(n, gamma)
    got = []
    for t in range(T):
        obs = np.full(3, t, np.float32)
        got += acc.push(obs, t % 4, rewards[t], obs + 1, dones[t])
        if dones[t]:
            assert len(acc) == 0
    got += acc.flush()  # the end of the stream is a time limit: bootstrap from the last state
    want = _brute_force(rewards, dones, n, gamma)
    assert len(got) == T
    for tr, (t, g, k, d) in zip(got, want):
        assert tr.obs[0] == t and tr.action == t % 4
        assert tr.reward == pytest.approx(g, rel=1e-12, abs=1e-12)
        assert tr.steps == k and tr.done == d
        assert tr.next_obs[0] == t + k  # the state the bootstrap reads


def test_accumulator_state_round_trip():
    a = NStepAccumulator(3, 0.5)
    a.push(np.zeros(2), 1, 1.0, np.ones(2), False)
    a.push(np.ones(2), 0, 2.0, np.ones(2) * 2, False)
    b = NStepAccumulator(3, 0.5)
    b.load_state_dict(a.state_dict())
    assert [(t.reward, t.steps) for t in b.flush()] == [(t.reward, t.steps) for t in a.flush()] == [(2.0, 2), (2.0, 1)]
    with pytest.raises(ValueError, match="n mismatch"):
        NStepAccumulator(2, 0.5).load_state_dict(NStepAccumulator(3, 0.5).state_dict())
    with pytest.raises(ValueError, match="positive integer"):
        NStepAccumulator(0, 0.5)


def test_td_target_discounts_by_gamma_to_the_steps():
    """One gradient step on a single stored 3-step transition moves Q(s, a) towards
    G + gamma^3 max Q_target(s'), not G + gamma max Q_target(s')."""
    cfg = DQNConfig(n_step=3, gamma=0.5, batch_size=1, learning_starts=1, seed=0, lr=1e-3)
    agent = DQNAgent(mlp(0), N, cfg)
    s, s2 = one_hot(0), one_hot(1)
    agent.replay.add(s, 2, 0.75, s2, False, steps=3)
    with torch.no_grad():
        boot = float(agent.target_net(torch.as_tensor(s2[None])).max())
        q0 = float(agent.q_net(torch.as_tensor(s[None]))[0, 2])
    m = agent.train_step()
    assert m["mae"] == pytest.approx(abs(q0 - (0.75 + 0.5 ** 3 * boot)), rel=1e-5)


def test_reward_scale_scales_stored_rewards_and_the_fixed_point():
    """Stored rewards are scaled; on the travelling-wave ring the learned Q-values are
    reward_scale times the unscaled analytic ones (Q* = 2 for the wave, 1 otherwise)."""
    from ._mdp import WaveEnv

    cfg = DQNConfig(epsilon_episodes=100, seed=0, reward_scale=4.0)
    agent = DQNAgent(mlp(0), N, cfg)
    WaveEnv(length=10).run(agent, 200 * 10)
    assert set(np.unique(agent.replay.reward[: len(agent.replay)])) <= {0.0, 4.0}
    Q = np.array([agent.q_values(one_hot(s)) for s in range(N)])
    best = (np.arange(N) + 1) % N
    assert np.allclose(Q[np.arange(N), best], 4.0 * 2.0, rtol=0.1)
    assert np.allclose(Q[~np.eye(N, dtype=bool)[best]], 4.0 * 1.0, rtol=0.2)
    with pytest.raises(ValueError, match="reward_scale"):
        DQNConfig(reward_scale=0.0)


# -- a ring with hidden momentum ---------------------------------------------------------
BASE = np.zeros(N)
BASE[1] = 0.5   # contract the next section
BASE[7] = 0.6   # jump back three: slightly more now, but it stops the flow
CARRY = 1.0     # reward carried into any action when the last step went forward


def _reward(offset, flowing):
    return BASE[offset] + CARRY * flowing


def _optimal_policy_value(gamma):
    """Value iteration on the true state (offset-invariant, so only the hidden flag matters)."""
    V = np.zeros(2)
    for _ in range(200):
        Q = np.array([[_reward(o, m) + gamma * V[int(o == 1)] for o in range(N)] for m in (0, 1)])
        V = Q.max(1)
    return Q


def _train_momentum_ring(n_step, seed, episodes=200):
    cfg = DQNConfig(epsilon_episodes=100, seed=seed, n_step=n_step)
    agent = DQNAgent(mlp(seed), N, cfg,
                     augment=lambda o, a, no: ((np.roll(o, k), (a + k) % N, np.roll(no, k)) for k in range(1, N)))
    rng = np.random.default_rng(seed)
    for _ in range(episodes):
        s, flowing = int(rng.integers(N)), 0
        for _ in range(10):
            a = agent.act(one_hot(s))
            off = (a - s) % N
            r = _reward(off, flowing)
            agent.observe(one_hot(s), a, r, one_hot(a), False)
            s, flowing = a, int(off == 1)
        agent.end_episode()
    return np.array([(agent.greedy(one_hot(s)) - s) % N for s in range(N)])


def test_two_step_returns_learn_what_the_observation_hides():
    """The optimal policy (value iteration on the hidden state) is 'always the next section'
    in both hidden states; two-step DQN finds it in every state, one-step DQN, whose bootstrap
    cannot tell a flowing from a stopped fluid, prefers the jump back in most states."""
    Q = _optimal_policy_value(0.5)
    assert Q.argmax(1).tolist() == [1, 1]
    for seed in (0, 1):
        assert _train_momentum_ring(2, seed).tolist() == [1] * N
    one = _train_momentum_ring(1, 0)
    assert np.count_nonzero(one != 1) >= N // 2, one


def test_end_episode_stores_the_pending_transitions():
    agent = DQNAgent(mlp(0), N, DQNConfig(n_step=3, learning_starts=100, seed=0))
    for t in range(4):
        agent.observe(one_hot(t), t + 1, 1.0, one_hot(t + 1), False)
    assert len(agent.replay) == 2 and len(agent.nstep) == 2
    agent.end_episode()
    assert len(agent.replay) == 4 and len(agent.nstep) == 0
    assert agent.replay.steps[:4].tolist() == [3, 3, 2, 1]
    assert agent.replay.reward[:4].tolist() == [1.75, 1.75, 1.5, 1.0]


def test_old_replay_state_without_steps_loads_as_one_step():
    rb = ReplayBuffer(8, 3)
    rb.add(np.zeros(3), 1, 0.5, np.ones(3), False, steps=4)
    st = rb.state_dict()
    del st["steps"]
    rb2 = ReplayBuffer(8, 3)
    rb2.load_state_dict(st)
    assert rb2.steps[0] == 1 and rb2.reward[0] == 0.5


def test_without_replay_each_completed_transition_is_trained_on_once():
    """No replay, n = 2: the first step completes nothing, every later one completes one transition
    (a gradient step each), and the end of the episode trains on the one still pending."""
    agent = DQNAgent(mlp(0), N, DQNConfig(n_step=2, replay=False, seed=0))
    out = [agent.observe(one_hot(t), t + 1, 1.0, one_hot(t + 1), False) for t in range(4)]
    assert out[0] is None and all(m is not None for m in out[1:]) and agent.grad_steps == 3
    assert agent.end_episode() is not None and agent.grad_steps == 4 and len(agent.nstep) == 0


def test_pending_transitions_are_copies():
    """A caller that reuses its observation array does not change a transition that is still pending."""
    acc = NStepAccumulator(2, 0.5)
    o = np.zeros(3, np.float32)
    acc.push(o, 0, 1.0, o, False)
    o[:] = 7.0
    (t,) = acc.flush()
    assert t.obs.tolist() == [0.0, 0.0, 0.0]
