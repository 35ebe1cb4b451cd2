"""A cheap task for the parallel-collection tests: the travelling-wave MDP of :mod:`_mdp` as a trainer task.

Picklable recipe (``recipe()``), so worker processes rebuild it; ``crash_after`` makes a
*worker* process die (``os._exit``) at its n-th episode, ``fail_after`` raise a PndError there,
``fail_build`` fail to build in a worker.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import time

import numpy as np
import torch

try:
    from ._mdp import N, mlp, one_hot, step
except ImportError:  # imported as a top-level module by a spawned worker
    from _mdp import N, mlp, one_hot, step  # type: ignore[no-redef]


class ToyTask:
    name = "toy"
    columns = ("episode", "epsilon", "return", "loss", "mae", "wall_s", "actions")
    score = "return"

    def __init__(self, seed: int = 0, length: int = 10, crash_after: int | None = None,
                 fail_after: int | None = None, continues: bool = False, step_s: float = 0.0,
                 fail_build: bool = False):
        self.kw = dict(seed=seed, length=length, crash_after=crash_after, fail_after=fail_after,
                       continues=continues, step_s=step_s, fail_build=fail_build)
        if fail_build and mp.parent_process() is not None:
            raise ValueError("toy scene cannot be built here")
        self.network = mlp(seed)
        self.n_actions = N
        self.obs_dim = N
        self.length = length
        self.continues = continues
        self.rest = {"s": np.zeros(1)}
        self._episodes = 0  # in this process

    def recipe(self):
        return ToyTask, dict(self.kw)

    def fingerprint(self) -> dict:
        return {"toy_length": self.length}

    def episode(self, policy, start, learn=None):
        in_worker = mp.parent_process() is not None
        if in_worker and self._episodes == self.kw["crash_after"]:
            os._exit(3)
        if in_worker and self._episodes == self.kw["fail_after"]:
            from pnd.errors import RunError

            raise RunError("toy physics blew up")
        self._episodes += 1
        s = int(start["s"][0])
        rewards, actions, losses = [], [], []
        for _ in range(self.length):
            obs = one_hot(s)
            with torch.no_grad():
                q = self.network(torch.as_tensor(obs).unsqueeze(0))[0].numpy()
            a = policy(obs, q)
            s2, r = step(s, a)
            if self.kw["step_s"]:
                time.sleep(self.kw["step_s"])  # stands in for the physics of an action
            if learn is not None:
                m = learn(obs, a, r, one_hot(s2))
                if m:
                    losses.append(m["loss"])
            rewards.append(r)
            actions.append(a)
            s = s2
        rec = {"return": float(np.sum(rewards)), "loss": float(np.mean(losses)) if losses else float("nan"),
               "mae": float("nan"), "actions": "-".join(map(str, actions))}
        return rec, {"s": np.array([float(s)])}
