"""The heated rod (examples/thermal): pnd's generic DQN trainer on a second scene.

Independent answers: a hand-written bang-bang thermostat and uniformly random heaters on the same
evaluation starts; and, for the trainer, an uninterrupted run against the same run stopped and resumed.
"""
import json
import os
import sys

import numpy as np
import pytest

HERE = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "thermal")
sys.path.insert(0, os.path.abspath(HERE))

from model import Rod, Thermal, evaluate, greedy, thermostat  # noqa: E402
from train import DQN, train  # noqa: E402

from pnd.learn import DQNConfig  # noqa: E402
from pnd.learn.trainer import DQNTrainer, TrainOptions  # noqa: E402


def test_the_model_code_is_small():
    with open(os.path.join(HERE, "model.py")) as f:
        assert len(f.read().splitlines()) <= 200


def test_a_resumed_run_repeats_an_uninterrupted_one(tmp_path):
    cfg = DQNConfig(**{**DQN, "learning_starts": 8, "batch_size": 8}, epsilon_episodes=4, seed=3)
    rod = Rod(actions=12)

    def run(out, episodes, resume=False):
        tr = DQNTrainer(Thermal(rod, seed=3), TrainOptions(episodes=episodes, seed=3, out=str(out), progress=False,
                                                            checkpoint_every=2), cfg)
        tr.train(resume=resume)
        return tr.rows

    full = run(tmp_path / "full", 4)
    run(tmp_path / "cut", 2)
    resumed = run(tmp_path / "cut", 4, resume=True)
    key = ("return", "deviation_K", "actions", "loss")
    assert [[r[k] for k in key] for r in resumed] == [[r[k] for k in key] for r in full]
    assert all(np.isfinite(r["loss"]) for r in full[1:])  # gradient steps were taken, and repeated
    assert len({r["actions"] for r in full}) > 1  # episodes chain on (the wall keeps swinging): not one episode 4 times


def test_the_thermostat_holds_the_rod_better_than_no_or_random_heating():
    task = Thermal(Rod())
    rng = np.random.default_rng(0)
    d = evaluate(task, {"thermostat": thermostat(task), "off": lambda o, q: 0,
                        "random": lambda o, q: int(rng.integers(task.n_actions))})
    assert d["thermostat"] < 0.6 * d["random"] < d["off"]


@pytest.mark.slow
def test_the_rod_learns_to_match_the_thermostat(tmp_path):
    # 250 episodes of 30 s of rod time: ~30 s of training on one core
    res = train(episodes=250, seed=0, out=str(tmp_path), progress=False)
    d = res["deviation_K"]
    print(json.dumps(res, indent=1))
    assert d["greedy"] <= d["thermostat"] / 0.9  # within 11 % of the hand-written controller ...
    assert d["greedy"] <= 0.6 * d["random"]  # ... and far from random heaters
    assert os.path.isfile(tmp_path / "training.png") and os.path.isfile(tmp_path / "checkpoint.pt")
