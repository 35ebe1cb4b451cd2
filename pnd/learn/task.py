"""What the generic trainer needs from a scene: the task protocol, and an episode runner for step tasks.

A :class:`Task` is anything with these attributes (duck typing; nothing to
inherit):

* ``name`` (str): progress bar and plot titles;
* ``network``: the torch module of the graph's network, trained in place;
* ``n_actions``, ``obs_dim`` (int): discrete actions, observation length;
* ``rest`` (dict of arrays): the state every episode starts from (also the
  shape a checkpoint's state must fit);
* ``columns`` (tuple of str): the columns of ``episodes.csv``;
* ``score`` (str): the record entry that measures an episode (plot, summary);
* ``fingerprint()`` -> dict: what, besides the DQN configuration and seed,
  must agree for a checkpoint to be resumed;
* ``episode(policy, start, learn)`` -> ``(record, end_state)``: one episode
  from ``start`` under ``policy(obs, q) -> action``, calling
  ``learn(obs, action, reward, next_obs)`` after every action when given;

and optionally ``continues`` (bool: the next episode starts where this one
ended), ``augment`` (extra transitions, :class:`pnd.learn.DQNAgent`),
``progress(record)`` -> str, ``summary(rows)`` -> dict, ``title``,
``score_label``.

A :class:`StepTask` is a scene that can be driven one action at a time
through a :class:`pnd.learn.control.NeuronController`; :func:`run_episode`
turns it into a :class:`Task`'s ``episode``.
"""
from __future__ import annotations

from typing import Any, Callable, Protocol

import numpy as np

Policy = Callable[[np.ndarray, np.ndarray], int]
Learn = Callable[[np.ndarray, int, float, np.ndarray], Any]


class Task(Protocol):
    """The generic trainer's view of a scene (see the module docstring)."""

    name: str
    network: Any
    n_actions: int
    obs_dim: int
    rest: dict
    columns: tuple
    score: str

    def fingerprint(self) -> dict: ...

    def episode(self, policy: Policy, start: dict, learn: Learn | None = None) -> tuple[dict, dict]: ...


class StepTask(Protocol):
    """A scene driven one action at a time: ``actions`` actions of ``ticks_per_action`` ticks of ``sim``.

    ``observe()``, ``q_values()`` and ``apply(action)`` serve the controller at every neuron tick;
    ``begin()`` is called once the start state is restored, ``reward()`` after the physics of
    every action (the reward of that action), ``record(rewards, actions)`` at the end (extra entries
    of the episode's record).
    """

    sim: Any
    actions: int
    ticks_per_action: int

    def capture(self) -> dict: ...

    def restore(self, state: dict) -> None: ...

    def observe(self) -> np.ndarray: ...

    def q_values(self) -> np.ndarray: ...

    def apply(self, action: int) -> None: ...

    def begin(self) -> None: ...

    def reward(self) -> float: ...

    def record(self, rewards: list, actions: list) -> dict: ...


def run_episode(task: StepTask, controller, policy: Policy, start: dict, learn: Learn | None = None) -> tuple[dict, dict]:
    """One episode of ``task`` from ``start``: the record and the end state.

    ``controller`` (a :class:`pnd.learn.control.NeuronController` of ``task.sim``) asks
    ``policy`` for an action at every neuron tick.  The record holds ``return`` (sum of the
    rewards), ``loss`` and ``mae`` (means over the episode's gradient steps; NaN without),
    ``actions`` (dash-separated) and the task's ``record(rewards, actions)``.
    TrainingError when the physics stops (a guard event).
    """
    from pnd.learn.trainer import TrainingError

    sim = task.sim
    task.restore(start)
    task.begin()
    controller.policy = policy
    controller.install()
    rewards, actions, losses, maes = [], [], [], []
    try:
        for _ in range(task.actions):
            sim.run(task.ticks_per_action)
            if sim.stopped:
                ev = sim.events[-1] if sim.events else None
                raise TrainingError(f"the physics stopped: {ev.message if ev else 'guard event'}")
            r = float(task.reward())
            nxt = task.observe()
            actions.append(controller.action)
            rewards.append(r)
            if learn is not None:
                m = learn(controller.obs, controller.action, r, nxt)
                if m:
                    losses.append(m["loss"])
                    maes.append(m["mae"])
    finally:
        controller.remove()
        controller.policy = None
    rec = {"return": float(np.sum(rewards)),
           "loss": float(np.mean(losses)) if losses else float("nan"),
           "mae": float(np.mean(maes)) if maes else float("nan"),
           "actions": "-".join(str(a) for a in actions)}
    rec.update(task.record(rewards, actions))
    return rec, task.capture()


__all__ = ["Learn", "Policy", "StepTask", "Task", "run_episode"]
