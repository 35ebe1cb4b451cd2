"""Trainer, checkpoints, resume, CLI and evaluation of the peristalsis flagship (tiny, short episodes)."""
import csv
import json
import os

import numpy as np
import pytest
import torch

from pnd.learn import CheckpointError, DQNConfig
from pnd.learn.trainer import TrainingError
from pnd.scenes.peristalsis.training import CSV_COLUMNS, Trainer, TrainOptions
from pnd.scenes.peristalsis.cli import main

FAST = {"actions": 3, "settle": 0.2}
CFG = DQNConfig(epsilon_episodes=4, learning_starts=4, batch_size=8, target_update=5)


def _trainer(out, episodes, seed=0, **kw):
    ov = dict(FAST, **kw.pop("overrides", {}))
    return Trainer(TrainOptions(preset="tiny", overrides=ov, episodes=episodes, seed=seed, out=str(out),
                                checkpoint_every=2, progress=False, **kw), CFG)


def _rows(out):
    with open(os.path.join(out, "episodes.csv")) as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    out = tmp_path_factory.mktemp("straight")
    tr = _trainer(out, 4)
    summary = tr.train()
    return out, tr, summary


def test_outputs(straight):
    out, tr, summary = straight
    for f in ("episodes.csv", "summary.json", "checkpoint.pt", "training.png"):
        assert os.path.getsize(os.path.join(out, f)) > 0, f
    rows = _rows(out)
    assert len(rows) == 4 and list(rows[0]) == [c for c in CSV_COLUMNS if c != "wall_s"]
    assert [float(r["epsilon"]) for r in rows] == pytest.approx([1.0, 0.775, 0.55, 0.325])
    assert all(int(r["leaked"]) == 0 for r in rows)
    s = json.load(open(os.path.join(out, "summary.json")))
    assert s["episodes"] == 4 and s["preset"] == "tiny" and s["dqn"]["gamma"] == 0.5
    assert summary["scene"]["ticks_per_action"] == round(tr.scene.preset.dT / tr.scene.preset.dt)
    # the agent trained the graph's own parameters
    assert tr.agent.q_net is tr.scene.sim.network and tr.agent.grad_steps > 0


def test_resume_is_bit_for_bit(straight, tmp_path):
    out, tr, _ = straight
    a = _trainer(tmp_path, 2)
    a.train()
    b = _trainer(tmp_path, 4)
    b.train(resume=True)
    assert _rows(tmp_path) == _rows(out)
    for p, q in zip(b.scene.network.parameters(), tr.scene.network.parameters()):
        assert torch.equal(p, q)
    assert b.agent.grad_steps == tr.agent.grad_steps
    assert b.agent.rng.bit_generator.state == tr.agent.rng.bit_generator.state


def test_incompatible_corrupt_and_existing_checkpoints(straight, tmp_path, capsys):
    out, _, _ = straight
    with pytest.raises(CheckpointError, match="seed"):
        _trainer(out, 6, seed=1).resume()
    with pytest.raises(CheckpointError, match="preset"):
        _trainer(out, 6, overrides={"f0": 0.02}).resume()
    with pytest.raises(TrainingError, match="already holds a checkpoint"):
        _trainer(out, 6).train()
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "checkpoint.pt").write_bytes(b"not a checkpoint at all")
    rc = main(["train", "--preset", "tiny", "--out", str(bad), "--resume", "--no-progress", "--set", "actions=3"])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error:") and err.count("\n") == 1 and "corrupt" in err
    assert (bad / "checkpoint.pt").read_bytes() == b"not a checkpoint at all"  # never overwritten


def test_cli_errors_are_one_line(capsys):
    for argv, word in ((["train", "--set", "f00=1"], "unknown peristalsis parameter"),
                       (["train", "--set", "n_sections=7"], "does not divide"),
                       (["train", "--set", "dT=0.3333"], "whole multiple"),
                       (["evaluate", "/nonexistent/run"], "no checkpoint")):
        rc = main(argv + (["--no-progress"] if argv[0] == "train" else []))
        err = capsys.readouterr().err
        assert rc == 2 and err.count("\n") == 1 and word in err, (argv, err)


def test_help_lists_options_with_defaults(capsys):
    with pytest.raises(SystemExit) as e:
        main(["train", "--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    for opt in ("--preset", "--episodes", "--seed", "--out", "--resume", "--epsilon-episodes", "--gamma", "--no-replay",
                "--no-target", "--action-space", "(default: 0.5)"):
        assert opt in text


def test_multi_action_space_on_the_same_code_path(tmp_path):
    tr = _trainer(tmp_path, 1, overrides={"action_space": "multi"})
    tr.train()
    assert tr.agent.n_actions == 1024
    acts = [int(a) for a in _rows(tmp_path)[0]["actions"].split("-")]
    assert all(0 <= a < 1024 for a in acts)


def test_evaluate_writes_the_keys(straight, tmp_path):
    from pnd.scenes.peristalsis.evaluation import evaluate

    out, _, _ = straight
    res = evaluate(str(out), seeds=2, holds=(1, 2))
    data = json.load(open(os.path.join(out, "evaluation.json")))
    for k in ("greedy", "random", "wave"):
        for key in ("dimensionless_reward_mean", "dimensionless_reward_std", "displacement_m", "wave_speed_cm_s",
                    "leaked_particles"):
            assert key in data[k] and np.isfinite(data[k][key])
    assert res["wave"]["hold"] in (1, 2)
    assert res["wave"]["wave_speed_cm_s"] > 0
    # the bar chart of the evaluation, and the per-episode values it draws
    for k in ("greedy", "random", "wave"):
        D = data[k]["dimensionless_reward"]
        assert len(D) == 2 and np.mean(D) == pytest.approx(data[k]["dimensionless_reward_mean"])
    assert os.path.getsize(os.path.join(out, "evaluation.png")) > 10_000


def test_train_defaults_per_preset_and_explicit_values():
    """The README's default command trains laptop with two-step returns and rewards x10; tiny keeps the
    paper's one-step target and unscaled rewards; explicit options win."""
    from pnd.scenes.peristalsis.cli import parser, train_setup

    opt, cfg = train_setup(parser().parse_args(["train"]))
    assert (opt.preset, opt.episodes, opt.symmetry, opt.workers, opt.checkpoint_every) == ("laptop", 250, True, 1, 50)
    assert (cfg.n_step, cfg.reward_scale, cfg.epsilon_episodes, cfg.epsilon_end, cfg.gamma) == (2, 10.0, 100, 0.1, 0.5)
    _, cfg = train_setup(parser().parse_args(["train", "--preset", "tiny"]))
    assert (cfg.n_step, cfg.reward_scale) == (1, 1.0)
    _, cfg = train_setup(parser().parse_args(["train", "--n-step", "3", "--reward-scale", "2.5"]))
    assert (cfg.n_step, cfg.reward_scale) == (3, 2.5)
    with pytest.raises(ValueError, match="n_step"):
        train_setup(parser().parse_args(["train", "--n-step", "0"]))


def test_the_paper_presets_default_training_is_the_committed_run():
    """``train --preset paper`` is the run committed in results/paper (its fingerprint: the scene with
    the training guard, the DQN config, augmentation, updates per step and workers), so the issue's
    short command reproduces it; explicit options and --set still win."""
    from pnd.scenes.peristalsis.cli import parser, train_setup
    from pnd.scenes.peristalsis.presets import get_preset

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    with open(os.path.join(root, "results", "paper", "summary.json")) as f:
        done = json.load(f)
    fp = done["fingerprint"]
    opt, cfg = train_setup(parser().parse_args(["train", "--preset", "paper"]))
    assert get_preset("paper", **opt.overrides).to_dict() == fp["preset"]
    assert cfg.to_dict() == fp["dqn"]
    assert (opt.episodes, opt.seed, opt.symmetry, opt.updates_per_step, opt.workers) == (
        done["episodes"], fp["seed"], fp["symmetry"], fp["updates_per_step"], fp["workers"])
    opt, cfg = train_setup(parser().parse_args(["train", "--preset", "paper", "--workers", "1", "--n-step", "1",
                                                "--set", "density_tolerance=0.1"]))
    assert (opt.workers, cfg.n_step, get_preset("paper", **opt.overrides).density_tolerance) == (1, 1, 0.1)


@pytest.mark.parametrize("preset", ["paper", "laptop", "tiny"])
def test_config_paper_is_table_1(preset):
    """``--config paper``: the paper's Table 1 and text (gamma 0.5, mse, Adam, epsilon 1.0 -> 0.1 decaying
    linearly over 30,000 episodes, 30,000 episodes) with its one-step target on the plain reward, no
    augmentation and one process, whatever the preset."""
    from pnd.scenes.peristalsis.cli import parser, train_setup

    opt, cfg = train_setup(parser().parse_args(["train", "--preset", preset, "--config", "paper"]))
    assert (cfg.gamma, cfg.loss, cfg.optimizer, cfg.epsilon_start, cfg.epsilon_end, cfg.epsilon_episodes) == (
        0.5, "mse", "adam", 1.0, 0.1, 30000)
    assert (opt.episodes, cfg.n_step, cfg.reward_scale, opt.symmetry, opt.updates_per_step, opt.workers) == (
        30000, 1, 1.0, False, 1, 1)
    opt, _ = train_setup(parser().parse_args(["train", "--preset", preset, "--config", "paper", "--episodes", "7"]))
    assert opt.episodes == 7


def test_parallel_evaluation_equals_the_serial_one(straight, tmp_path):
    """Two worker processes (one thread each, their own scene from the checkpoint) give every episode of the
    in-process evaluation bit for bit: each episode depends on its policy, seed and hold only."""
    from pnd.scenes.peristalsis.evaluation import evaluate

    out, _, _ = straight
    serial = evaluate(str(out), seeds=2, holds=(1, 2), write=False)
    parallel = evaluate(str(out), seeds=2, holds=(1, 2), write=False, workers=2)
    for k in ("greedy", "random", "wave"):
        assert parallel[k]["dimensionless_reward"] == serial[k]["dimensionless_reward"], k
        assert parallel[k]["actions"] == serial[k]["actions"], k
    assert parallel["wave"]["dimensionless_reward_by_hold"] == serial["wave"]["dimensionless_reward_by_hold"]
    with pytest.raises(TrainingError, match="workers"):
        evaluate(str(out), seeds=2, workers=0)
