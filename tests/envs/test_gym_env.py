"""pnd/Peristalsis-v0: registration, gymnasium's checker, rewards as the trainer's, termination, DQNAgent on it."""
import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import pnd.envs  # noqa: E402  (registers pnd/Peristalsis-v0)
from pnd.envs import ENV_ID, PeristalsisEnv  # noqa: E402

from ._helpers import FAST  # noqa: E402


@pytest.fixture(scope="module")
def env():
    e = PeristalsisEnv("tiny", **FAST)
    yield e
    e.close()


def test_import_pnd_does_not_register_or_import_gymnasium():
    code = ("import sys, pnd; from pnd.scenes import peristalsis; print('gymnasium' in sys.modules);"
            "import pnd.envs, gymnasium; print('pnd/Peristalsis-v0' in gymnasium.registry, 'ray' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "True", "False"]


def test_registered_with_laptop_default():
    spec = gym.spec(ENV_ID)
    assert spec.kwargs == {"preset": "laptop"}
    assert spec.entry_point == "pnd.envs.peristalsis:PeristalsisEnv"


def test_check_env_passes_without_warnings():
    from gymnasium.utils.env_checker import check_env

    e = gym.make(ENV_ID, preset="tiny", **FAST)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        check_env(e.unwrapped)  # also builds rgb_array and plain envs from the spec and renders one
    msgs = [str(x.message) for x in w if "gymnasium" in (x.filename or "") or "env_checker" in str(x.message)]
    assert msgs == []
    e.close()


def test_spaces_and_reset(env):
    assert env.observation_space == gym.spaces.Box(0.0, 1.0, (10,), np.float32)
    assert env.action_space == gym.spaces.Discrete(10)
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == (10,) and not obs.any()
    assert info["step"] == 0 and info["tick"] == 0 and info["guard_event"] == ""


def test_rewards_are_the_trainers(env):
    """Same actions -> the trainer's run_episode gives the same dx per action, bit for bit."""
    from pnd.scenes.peristalsis.training import run_episode
    from pnd.scenes.peristalsis import reward as R

    actions = [4, 5, 6]
    obs, _ = env.reset()
    dxs, rewards, infos = [], [], []
    for k, a in enumerate(actions):
        obs, r, te, tr, info = env.step(a)
        assert not te and tr == (k == len(actions) - 1)
        assert obs[a] == 1.0 and obs.sum() == 1.0
        dxs.append(info["dx"]), rewards.append(r), infos.append(info)
    sc = env.scene
    it = iter(actions)
    every, seen = sc.sim.guards.every, []

    def probe(sim):  # what the density guard sees: the state after every check's tick
        if sim.tick % every == 0:
            seen.append(float(np.abs(sc.fluid["rho"] / sc.preset.rho0 - 1.0).max()))
    h = sc.sim.add_hook(probe, every=1, at="post_tick")
    try:
        rec, _ = run_episode(sc, lambda o, q: next(it), sc.rest)
    finally:
        sc.sim.remove_hook(h)
    assert rec["dx_per_action"] == dxs
    assert len(seen) == len(actions) * sc.preset.ticks_per_action // every
    assert rec["max_density_deviation"] == max(seen) < sc.preset.density_tolerance
    assert rewards == [R.agent_reward(dx, sc.fluid_volume, sc.preset.length, sc.section_volume) for dx in dxs]
    assert infos[-1]["dimensionless_reward"] == pytest.approx(rec["dimensionless_reward"], rel=1e-12, abs=1e-15)
    assert infos[-1]["displacement"] == pytest.approx(rec["reward"], rel=1e-12, abs=1e-15)
    assert infos[-1]["leaked_max"] == rec["leaked"] == 0
    assert sum(i["contractions"] for i in infos) == rec["contractions"]
    with pytest.raises(gym.error.ResetNeeded, match="call reset"):
        env.step(0)


def test_dx_reward_and_noise_seeding():
    e = PeristalsisEnv(scene=PeristalsisEnv("tiny", **FAST).scene, reward="dx", noise=1e-3)
    runs = []
    for seed in (1, 1, 2):
        e.reset(seed=seed)
        _, r, _, _, info = e.step(3)
        assert r == info["dx"]
        runs.append(r)
    assert runs[0] == runs[1] != runs[2]
    with pytest.raises(ValueError, match="action must be an integer"):
        e.step(10)
    e.close()
    e.close()  # closing twice is fine
    with pytest.raises(gym.error.ClosedEnvironmentError):
        e.reset()


def test_guard_event_terminates_with_penalty(env):
    env.reset()
    env.scene.fluid["v"][0, 0] = np.nan  # a blow-up: the finite guard fires within 100 ticks
    obs, r, te, tr, info = env.step(0)
    assert te and not tr and r == env.penalty == -1.0
    assert "not finite" in info["guard_event"]
    assert env.observation_space.contains(obs)
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)
    obs, info = env.reset()  # back to the rest state: the physics runs again
    _, r, te, _, info = env.step(1)
    assert not te and np.isfinite(r) and info["guard_event"] == ""


def test_multi_action_space():
    e = PeristalsisEnv("tiny", action_space="multi", **FAST)
    assert e.action_space == gym.spaces.Discrete(1024)
    e.reset()
    obs, *_ = e.step(0b1000000101)
    np.testing.assert_array_equal(obs, np.array([1, 0, 1, 0, 0, 0, 0, 0, 0, 1], np.float32))
    e.close()


def test_render_rgb_array():
    pytest.importorskip("pyvista")
    e = PeristalsisEnv("tiny", render_mode="rgb_array", render_size=(160, 120), **FAST)
    e.reset()
    img = e.render()
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert PeristalsisEnv(scene=e.scene).render() is None  # render_mode None
    e.close()


def test_pnd_dqn_agent_learns_on_the_env(env):
    """pnd's own DQNAgent trains the scene's graph network in place through the gym API."""
    import torch

    from pnd.learn import DQNAgent, DQNConfig

    net = env.network
    before = [p.detach().clone() for p in net.parameters()]
    agent = DQNAgent(net, int(env.action_space.n), DQNConfig(learning_starts=2, batch_size=2, epsilon_episodes=2),
                     obs_dim=env.observation_space.shape[0])
    obs, _ = env.reset(seed=0)
    done, steps, metrics = False, 0, []
    while not done:
        a = agent.act(obs)
        nxt, r, term, trunc, _ = env.step(a)
        m = agent.observe(obs, a, r, nxt, done=term)  # truncation is not terminal
        metrics += [m] if m else []
        obs, done, steps = nxt, term or trunc, steps + 1
    agent.end_episode()
    assert steps == FAST["actions"] and agent.env_steps == steps and agent.grad_steps == len(metrics) > 0
    assert agent.q_net is env.scene.sim.network
    assert any(not torch.equal(p, q) for p, q in zip(net.parameters(), before))


@pytest.mark.parametrize("bad,why", [(np.inf, "NeighbourError"), (np.nan, "")])
def test_numerical_failure_in_step_ends_the_episode_and_reset_recovers(env, bad, why):
    """inf in a position reaches the neighbour search (rebuild at once: it moved more than the skin); NaN is
    seen by the search or the finite guard.  Either way: terminated, the reason in info, and after reset the env
    gives exactly the transition of an untouched start."""
    env.reset()
    _, r_ref, *_ = env.step(1)
    env.reset()
    env.scene.fluid["x"][0, 1] = bad
    obs, r, te, tr, info = env.step(0)
    assert te and not tr and r == env.penalty
    assert why in info["guard_event"] and info["guard_event"] != ""
    assert env.observation_space.contains(obs)
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)
    env.reset()
    _, r, te, _, info = env.step(1)
    assert not te and r == r_ref and info["guard_event"] == ""


@pytest.mark.parametrize("action", [10, -1, 2.5, True, "3", np.array([1, 2]), float("nan")])
def test_bad_actions_raise_a_pnd_error_before_anything_runs(env, action):
    from pnd.errors import EnvError

    env.reset()
    tick = env.scene.sim.tick
    with pytest.raises(EnvError, match="action must be"):
        env.step(action)
    assert env.scene.sim.tick == tick
