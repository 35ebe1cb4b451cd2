"""The Gymnasium env is also a task of pnd's generic trainer: ``DQNTrainer(env, ...)`` trains exactly as on
the tube's own task (an independent run on a scene built alike), episode for episode."""
from __future__ import annotations

import csv

import pytest

pytest.importorskip("gymnasium")

from pnd.envs.peristalsis import PeristalsisEnv  # noqa: E402
from pnd.learn import DQNConfig  # noqa: E402
from pnd.learn.trainer import DQNTrainer, TrainOptions  # noqa: E402
from pnd.scenes import peristalsis  # noqa: E402
from pnd.scenes.peristalsis.training import PeristalsisTask  # noqa: E402


def _rows(task, out):
    dqn = DQNConfig(learning_starts=4, batch_size=4, replay_capacity=200)
    DQNTrainer(task, TrainOptions(episodes=2, seed=5, out=str(out), progress=False), dqn).train()
    with open(out / "episodes.csv") as f:
        return [{k: v for k, v in r.items() if "wall" not in k and "time" not in k} for r in csv.DictReader(f)]


def test_the_trainer_trains_the_env_as_it_trains_the_task(tmp_path):
    env = PeristalsisEnv("tiny", actions=4)
    assert env.n_actions == env.action_space.n and env.obs_dim == env.observation_space.shape[0]
    via_env = _rows(env, tmp_path / "env")
    via_task = _rows(PeristalsisTask(peristalsis.build("tiny", seed=0, actions=4)), tmp_path / "task")
    assert len(via_env) == 2 and via_env == via_task
