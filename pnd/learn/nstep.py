"""n-step returns: fold the next ``n`` rewards of a trajectory into one transition.

A one-step TD target ``r_t + gamma max_a Q(s_{t+1}, a)`` (the paper's Eq. 5)
judges an action by its own reward and by the *value the network assigns* to
the next observation.  When the observation does not hold everything the
future depends on (the peristalsis sensors say which section contracts now,
not how the fluid moves), two actions that lead to the same observation get
the same bootstrap value even if one of them leaves the fluid flowing and the
other stops it: their Q-values then differ only by the immediate rewards,
which can be nearly tied.  The n-step target

``G_t = r_t + gamma r_{t+1} + ... + gamma^(k-1) r_{t+k-1} + gamma^k max_a Q(s_{t+k}, a)``

(``k = n``, or fewer at the end of an episode or at a terminal state) credits
an action with the rewards that actually followed it, which is what tells
those actions apart (Sutton & Barto, ch. 7; Hessel et al. 2018, "Rainbow").
``n = 1`` is the paper's target.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

__all__ = ["NStepAccumulator", "Transition"]


@dataclass(frozen=True)
class Transition:
    """One stored transition: ``reward`` is the discounted sum of ``steps`` rewards and the
    bootstrap from ``next_obs`` is discounted by ``gamma ** steps`` (none if ``done``)."""

    obs: np.ndarray
    action: int
    reward: float
    next_obs: np.ndarray
    done: bool
    steps: int


class NStepAccumulator:
    """Turns a stream of one-step transitions into n-step transitions.

    ``push`` returns the transitions that are complete (at most one while the
    episode runs, all pending ones at a terminal state); ``flush`` returns the
    pending ones at the end of an episode that was cut by a time limit (they
    bootstrap from the last observation: a truncation is not terminal).
    """

    def __init__(self, n: int, gamma: float):
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"NStepAccumulator: n must be a positive integer, got {n!r}")
        self.n = int(n)
        self.gamma = float(gamma)
        self._pending: deque = deque()

    def __len__(self) -> int:
        return len(self._pending)

    def _emit(self) -> Transition:
        """The oldest pending transition, completed with the rewards pending after it."""
        first = self._pending[0]
        last = self._pending[-1]
        g = 0.0
        for j, (_, _, r, _, _) in enumerate(self._pending):
            g += self.gamma ** j * r
        self._pending.popleft()
        return Transition(first[0], first[1], g, last[3], bool(last[4]), len(self._pending) + 1)

    def push(self, obs, action: int, reward: float, next_obs, done: bool) -> list[Transition]:
        if self.n == 1:  # the paper's one-step transition, unchanged
            return [Transition(obs, int(action), float(reward), next_obs, bool(done), 1)]
        # copies: the caller may reuse its observation arrays before the transition is complete
        self._pending.append((np.array(obs, dtype=np.float32), int(action), float(reward),
                              np.array(next_obs, dtype=np.float32), bool(done)))
        if done:
            return self.flush()
        if len(self._pending) == self.n:
            return [self._emit()]
        return []

    def flush(self) -> list[Transition]:
        out = []
        while self._pending:
            out.append(self._emit())
        return out

    # -- persistence (plain types and numpy arrays) --------------------------------------
    def state_dict(self) -> dict:
        import torch

        return {"n": self.n, "pending": [
            {"obs": torch.from_numpy(np.asarray(o, dtype=np.float32).copy()), "action": a, "reward": r,
             "next_obs": torch.from_numpy(np.asarray(no, dtype=np.float32).copy()), "done": d}
            for o, a, r, no, d in self._pending]}

    def load_state_dict(self, state: dict) -> None:
        if int(state["n"]) != self.n:
            raise ValueError(f"NStepAccumulator.load_state_dict: n mismatch (saved {state['n']}, this {self.n})")
        self._pending = deque(
            (np.asarray(p["obs"], dtype=np.float32), int(p["action"]), float(p["reward"]),
             np.asarray(p["next_obs"], dtype=np.float32), bool(p["done"])) for p in state["pending"])
