"""Shared helpers for tests/learn: a tiny deterministic 'travelling wave' MDP."""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

N = 10  # sections == states == actions


def one_hot(s: int) -> np.ndarray:
    o = np.zeros(N, dtype=np.float32)
    o[s] = 1.0
    return o


def step(s: int, a: int) -> tuple[int, float]:
    """Contracting section a in state s: reward 1 iff a is the next section; next state is a."""
    return a, (1.0 if a == (s + 1) % N else 0.0)


def mlp(seed: int) -> nn.Sequential:
    torch.manual_seed(seed)
    return nn.Sequential(nn.Linear(N, 50), nn.ReLU(), nn.Linear(50, 50), nn.ReLU(), nn.Linear(50, N))


class WaveEnv:
    """Episodes of ``length`` steps; episode e starts in state e % N (deterministic)."""

    def __init__(self, length: int = 10):
        self.length = length
        self.s = 0
        self.t = 0

    def run(self, agent, n_steps: int) -> None:
        """Advance ``n_steps`` environment steps, training through ``agent.observe``."""
        for _ in range(n_steps):
            if self.t == 0:
                self.s = agent.episode % N
            a = agent.act(one_hot(self.s))
            s2, r = step(self.s, a)
            # time-limit truncation is not terminal: done=False throughout
            agent.observe(one_hot(self.s), a, r, one_hot(s2), False)
            self.s = s2
            self.t += 1
            if self.t == self.length:
                self.t = 0
                agent.end_episode()

    def state_dict(self) -> dict:
        return {"s": self.s, "t": self.t, "length": self.length}

    def load_state_dict(self, d: dict) -> None:
        self.s, self.t, self.length = d["s"], d["t"], d["length"]
