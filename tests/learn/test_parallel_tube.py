"""``train --workers N`` on the tube (tiny, 3 actions): reproducible, resumable bit for bit, refused for reset=continue."""
import csv
import os

import numpy as np
import pytest
import torch

from pnd.learn.checkpoint import load_checkpoint, read_fingerprint
from pnd.scenes.peristalsis.cli import main, parser

ARGS = ["train", "--preset", "tiny", "--no-progress", "--set", "actions=3", "--set", "settle=0.2",
        "--epsilon-episodes", "4", "--learning-starts", "4", "--batch-size", "8", "--target-update", "5",
        "--checkpoint-every", "2", "--workers", "2"]


def _rows(out):
    with open(os.path.join(out, "episodes.csv")) as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def _equal(x, y):
    """Bitwise equality of nested checkpoint contents."""
    if isinstance(x, dict):
        assert x.keys() == y.keys()
        for k in x:
            _equal(x[k], y[k])
    elif isinstance(x, (list, tuple)):
        assert len(x) == len(y)
        for u, v in zip(x, y):
            _equal(u, v)
    elif isinstance(x, torch.Tensor):
        assert torch.equal(x, y)
    elif isinstance(x, np.ndarray):
        assert np.array_equal(x, y)
    else:
        assert x == y


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    a = str(tmp_path_factory.mktemp("tube") / "a")
    assert main(ARGS + ["--episodes", "4", "--out", a]) == 0
    return a


def test_cli_workers_resume_is_bit_for_bit(straight, tmp_path, capsys):
    a, b = straight, str(tmp_path / "b")
    assert main(ARGS + ["--episodes", "3", "--out", b]) == 0
    assert main(ARGS + ["--episodes", "4", "--out", b, "--resume"]) == 0
    assert _rows(a) == _rows(b) and len(_rows(a)) == 4
    assert all(r["loss"] != "nan" for r in _rows(a)[2:])  # the learner's gradient steps fill the loss in
    assert read_fingerprint(os.path.join(a, "checkpoint.pt"))["workers"] == 2
    sa, sb = load_checkpoint(os.path.join(a, "checkpoint.pt")), load_checkpoint(os.path.join(b, "checkpoint.pt"))
    for part in ("q_net", "target_net", "replay", "optimizer"):
        _equal(sa["agent"][part], sb["agent"][part])
    _equal(sa["parallel"], sb["parallel"])
    # resuming with another worker count is refused, naming the one to use
    rc = main(ARGS[:-1] + ["1", "--episodes", "5", "--out", a, "--resume"])
    assert rc == 2 and "workers = 2" in capsys.readouterr().err


def test_cli_workers_refuses_continue_before_anything(tmp_path, capsys):
    out = tmp_path / "c"
    rc = main(ARGS + ["--episodes", "2", "--out", str(out), "--set", "reset=continue"])
    err = capsys.readouterr().err
    assert rc == 2 and "reset=continue" in err and "--workers 1" in err
    assert not out.exists()


def test_help_names_workers(capsys):
    with pytest.raises(SystemExit):
        parser().parse_args(["train", "--help"])
    out = capsys.readouterr().out
    assert "--workers" in out and "k-N" in out and "reset=continue" in out


def test_workers_equal_a_serial_reference_on_the_tube(straight):
    """The workers' rebuilt scenes (PeristalsisTask.recipe) give the episodes the learner's own scene gives:
    the lag-2 schedule run serially on two in-process tubes, written out from its description."""
    from pnd.learn import DQNAgent
    from pnd.learn.workers import EXPLORE
    from pnd.scenes.peristalsis.cli import train_setup
    from pnd.scenes.peristalsis.presets import get_preset
    from pnd.scenes.peristalsis.training import build_task

    out, E, N = straight, 4, 2
    opt, cfg = train_setup(parser().parse_args(ARGS + ["--episodes", str(E), "--out", out]))
    preset = get_preset(opt.preset, **opt.overrides)
    actor = build_task(preset, seed=0)
    learner = build_task(preset, seed=0)
    torch.manual_seed(0)
    agent = DQNAgent(learner.network, learner.n_actions, cfg.replace(seed=0), obs_dim=learner.obs_dim,
                     augment=learner.augment if opt.symmetry else None)
    weights = [{k: v.clone() for k, v in agent.q_net.state_dict().items()}]
    actions = []
    for k in range(E):
        actor.network.load_state_dict(weights[max(0, k - N + 1)])
        rng = np.random.default_rng(np.random.SeedSequence(0, spawn_key=(EXPLORE, k)))
        eps = agent.schedule.value(k)

        def policy(obs, q):
            return int(rng.integers(actor.n_actions)) if rng.random() < eps else int(np.argmax(q))

        seen = []
        rec, _ = actor.episode(policy, actor.rest, lambda o, a, r, n: seen.append((o.copy(), a, r, n.copy())))
        for o, a, r, n in seen:
            agent.observe(o, a, r, n, False)
        agent.end_episode()
        weights.append({k2: v.clone() for k2, v in agent.q_net.state_dict().items()})
        actions.append(rec["actions"])
    assert [r["actions"] for r in _rows(out)] == actions
    st = load_checkpoint(os.path.join(out, "checkpoint.pt"))["agent"]
    _equal(st["q_net"], agent.q_net.state_dict())
    assert st["grad_steps"] == agent.grad_steps > 0
