"""Exploration schedule for epsilon-greedy action selection.

The paper (Alexiadis et al. 2020, Methods) calls the exploration probability
``alpha``: "initially alpha = 1 (fully random) and decays linearly to
alpha = 0.1 during 30,000 episodes".  Here it is called *epsilon*, as is usual
in the DQN literature; the defaults reproduce the paper.
"""
from __future__ import annotations

import numbers

__all__ = ["LinearEpsilon"]


def _is_real(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _is_int(x) -> bool:
    return isinstance(x, numbers.Integral) and not isinstance(x, bool)


class LinearEpsilon:
    """Linearly decaying exploration probability.

    Parameters
    ----------
    start:
        Probability (dimensionless, in [0, 1]) of taking a uniformly random
        action at episode 0.  Paper: 1.0 (fully random).
    end:
        Probability (dimensionless, in [0, 1]) reached after ``episodes``
        episodes and kept from then on.  Paper: 0.1.
    episodes:
        Number of episodes (positive integer) over which the value moves
        linearly from ``start`` to ``end``.  Paper: 30,000.

    ``value(e)`` is ``start + (end - start) * e / episodes`` for
    ``0 <= e < episodes`` and ``end`` for ``e >= episodes``.  ``end`` may be
    larger than ``start`` (an increasing schedule); both are only required to
    lie in [0, 1].
    """

    def __init__(self, start: float = 1.0, end: float = 0.1, episodes: int = 30000):
        for name, v in (("start", start), ("end", end)):
            if not _is_real(v):
                raise TypeError(f"LinearEpsilon: {name} must be a real number, got {v!r}")
            if not (0.0 <= float(v) <= 1.0):
                raise ValueError(f"LinearEpsilon: {name} must lie in [0, 1], got {v!r}")
        if not _is_int(episodes):
            raise TypeError(f"LinearEpsilon: episodes must be an integer, got {episodes!r}")
        if episodes <= 0:
            raise ValueError(f"LinearEpsilon: episodes must be > 0, got {episodes!r}")
        self.start = float(start)
        self.end = float(end)
        self.episodes = int(episodes)

    def value(self, episode: int) -> float:
        """Exploration probability at (0-based) episode index ``episode`` >= 0."""
        if not _is_int(episode):
            raise TypeError(f"LinearEpsilon.value: episode must be an integer, got {episode!r}")
        if episode < 0:
            raise ValueError(f"LinearEpsilon.value: episode must be >= 0, got {episode!r}")
        if episode >= self.episodes:
            return self.end
        return self.start + (self.end - self.start) * (int(episode) / self.episodes)

    __call__ = value

    def state_dict(self) -> dict:
        """Plain-type parameters (safe for ``torch.load(weights_only=True)``)."""
        return {"start": self.start, "end": self.end, "episodes": self.episodes}

    def load_state_dict(self, state: dict) -> None:
        new = LinearEpsilon(state["start"], state["end"], state["episodes"])
        self.start, self.end, self.episodes = new.start, new.end, new.episodes

    def __repr__(self) -> str:
        return f"LinearEpsilon(start={self.start}, end={self.end}, episodes={self.episodes})"

    def __eq__(self, other) -> bool:
        return isinstance(other, LinearEpsilon) and self.state_dict() == other.state_dict()
