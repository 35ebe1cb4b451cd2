"""Bit-for-bit resume, corrupt files, fingerprint mismatch and atomic writes."""
import os

import numpy as np
import pytest
import torch

from pnd.learn import CheckpointError, DQNAgent, DQNConfig, load_checkpoint, read_fingerprint, save_checkpoint

from ._mdp import N, WaveEnv, mlp, one_hot

K = 65  # environment steps before the checkpoint (mid-episode, mid epsilon decay)
CFG = DQNConfig(epsilon_episodes=8, learning_starts=16, batch_size=8, target_update=7,
                replay_capacity=80, seed=5)  # buffer wraps before 2K steps
FP = {"layers": [10, 50, 50, 10], "preset": "wave-ring", "gamma": CFG.gamma}


def _snapshot(agent):
    return {
        "params": [p.detach().clone() for p in agent.q_net.parameters()],
        "target": [p.detach().clone() for p in agent.target_net.parameters()],
        "opt": agent.optimizer.state_dict(),
        "replay": agent.replay.state_dict(),
        "counters": (agent.episode, agent.env_steps, agent.grad_steps),
        "actions": [agent.act(one_hot(s % N), 0.5) for s in range(20)],
        "torch_draw": torch.rand(4),
    }


def _assert_identical(a, b):
    assert a["counters"] == b["counters"]
    for x, y in zip(a["params"] + a["target"], b["params"] + b["target"]):
        assert torch.equal(x, y)
    assert a["opt"]["param_groups"] == b["opt"]["param_groups"]
    assert a["opt"]["state"].keys() == b["opt"]["state"].keys()
    for i in a["opt"]["state"]:
        for k, v in a["opt"]["state"][i].items():
            assert torch.equal(v, b["opt"]["state"][i][k]), (i, k)
    for k, v in a["replay"].items():
        assert torch.equal(v, b["replay"][k]) if isinstance(v, torch.Tensor) else v == b["replay"][k], k
    assert a["actions"] == b["actions"]
    assert torch.equal(a["torch_draw"], b["torch_draw"])


@pytest.mark.parametrize("n_step", [1, 3])
def test_resume_is_bitwise_identical(tmp_path, n_step):
    """Mid-episode, so with n_step = 3 two transitions still wait for their rewards in the checkpoint."""
    path = tmp_path / "agent.pt"
    cfg = CFG.replace(n_step=n_step)
    # run A: K steps, checkpoint, K more
    agent_a, env_a = DQNAgent(mlp(0), N, cfg), WaveEnv()
    env_a.run(agent_a, K)
    assert len(agent_a.nstep) == (2 if n_step == 3 else 0)
    assert agent_a.grad_steps > 0 and 0.0 < agent_a.epsilon < 1.0 and env_a.t != 0
    save_checkpoint(path, {"agent": agent_a.state_dict(), "env": env_a.state_dict()}, FP)
    env_a.run(agent_a, K)
    a = _snapshot(agent_a)

    # run B: fresh network with a different init, resumed from the checkpoint
    net_b = mlp(123)
    agent_b, env_b = DQNAgent(net_b, N, cfg), WaveEnv()
    assert not torch.equal(net_b[0].weight, agent_a.q_net[0].weight)
    state = load_checkpoint(path, expect_fingerprint=dict(FP))
    agent_b.load_state_dict(state["agent"])
    env_b.load_state_dict(state["env"])
    assert agent_b.q_net is net_b  # loaded in place
    env_b.run(agent_b, K)
    b = _snapshot(agent_b)
    _assert_identical(a, b)
    assert agent_a.env_steps > CFG.replay_capacity and len(agent_a.replay) == CFG.replay_capacity  # wrapped


def test_agent_state_mismatch_is_reported():
    agent = DQNAgent(mlp(0), N, CFG)
    other = DQNAgent(mlp(0), N, CFG.replace(gamma=0.9))
    with pytest.raises(ValueError, match="gamma"):
        other.load_state_dict(agent.state_dict())


def test_missing_and_corrupt_files(tmp_path):
    with pytest.raises(CheckpointError, match="no checkpoint"):
        load_checkpoint(tmp_path / "nope.pt")
    path = tmp_path / "c.pt"
    save_checkpoint(path, {"agent": DQNAgent(mlp(0), N, CFG).state_dict()}, FP)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="corrupt or truncated"):
        load_checkpoint(path)
    path.write_bytes(b"\x00garbage" * 10)
    with pytest.raises(CheckpointError, match="corrupt or truncated"):
        load_checkpoint(path)
    torch.save({"weights": torch.zeros(2)}, path)  # a torch file, but not ours
    with pytest.raises(CheckpointError, match="not a pnd checkpoint"):
        load_checkpoint(path)


def test_fingerprint_mismatch_names_keys(tmp_path):
    path = tmp_path / "c.pt"
    save_checkpoint(path, {"x": torch.ones(1)}, FP)
    assert read_fingerprint(path) == FP
    assert torch.equal(load_checkpoint(path, {**FP, "layers": (10, 50, 50, 10)})["x"], torch.ones(1))
    with pytest.raises(CheckpointError, match=r"\['layers'\]") as e:
        load_checkpoint(path, {**FP, "layers": [10, 20, 10]})
    assert "[10, 50, 50, 10]" in str(e.value) and "[10, 20, 10]" in str(e.value)
    with pytest.raises(CheckpointError, match=r"\['preset', 'seed'\]"):
        load_checkpoint(path, {**FP, "preset": "other", "seed": 1})


def test_atomic_write_keeps_old_file(tmp_path, monkeypatch):
    path = tmp_path / "c.pt"
    save_checkpoint(path, {"v": 1}, FP)
    real_save = torch.save

    def failing_save(obj, f, *args, **kwargs):
        f.write(b"PK\x03\x04 partial data")
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(torch, "save", failing_save)
    with pytest.raises(OSError, match="disk full"):
        save_checkpoint(path, {"v": 2}, FP)
    monkeypatch.setattr(torch, "save", real_save)
    assert os.listdir(tmp_path) == ["c.pt"]  # temp file removed
    assert load_checkpoint(path, FP) == {"v": 1}


def test_rejects_values_weights_only_cannot_load(tmp_path):
    with pytest.raises(TypeError, match="ndarray"):
        save_checkpoint(tmp_path / "c.pt", {"a": np.zeros(2)}, FP)
    assert not os.listdir(tmp_path)
