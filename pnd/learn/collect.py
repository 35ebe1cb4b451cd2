"""One episode collected with frozen weights: what a worker runs (and what a test can rerun serially).

The in-process trainer lets the agent learn *during* an episode (a gradient
step after every action, on the very parameters the graph runs).  A
collected episode instead runs the whole episode with the weights it was
given, explores with its own Generator (:func:`pnd.learn.workers.exploration_rng`)
and returns the transitions; the learner feeds them to the agent afterwards,
one ``observe`` per action exactly as the in-process trainer would have.
"""
from __future__ import annotations

import numpy as np


class Recorder:
    """A ``learn`` callback that only stores ``(obs, action, reward, next_obs)`` (copies: the
    controller may reuse its observation buffer)."""

    def __init__(self):
        self.transitions: list = []

    def __call__(self, obs, action, reward, next_obs):
        self.transitions.append((np.array(obs, dtype=np.float32, copy=True), int(action), float(reward),
                                 np.array(next_obs, dtype=np.float32, copy=True)))
        return None  # no gradient step here: the record's loss and mae are filled in by the learner


def epsilon_greedy(rng: np.random.Generator, epsilon: float, n_actions: int):
    """``policy(obs, q)``: one uniform from ``rng`` per call, plus one integer when exploring
    (the draws of :meth:`pnd.learn.DQNAgent.act`)."""

    def policy(obs, q):
        if rng.random() < epsilon:
            return int(rng.integers(n_actions))
        return int(np.argmax(q))

    return policy


def load_weights(network, weights: dict) -> None:
    """Load a numpy ``state_dict`` into ``network`` in place (bit for bit)."""
    import torch

    network.load_state_dict({k: torch.from_numpy(np.asarray(v)) for k, v in weights.items()})


def collect_episode(task, weights: dict, epsilon: float, seed: int, k: int, start: dict) -> tuple[dict, list]:
    """Episode ``k`` of ``task`` from ``start`` with ``weights`` loaded into ``task.network``:
    ``(record, transitions)``; exploration probability ``epsilon``, draws from the Generator of ``(seed, k)``."""
    from pnd.learn.workers import exploration_rng

    load_weights(task.network, weights)
    rec = Recorder()
    record, _ = task.episode(epsilon_greedy(exploration_rng(seed, k), epsilon, int(task.n_actions)), start, rec)
    return record, rec.transitions


__all__ = ["Recorder", "collect_episode", "epsilon_greedy", "load_weights"]
