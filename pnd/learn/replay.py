"""Experience-replay ring buffer (numpy storage).

The paper does not mention experience replay; it is a documented choice of
this package (see :class:`pnd.learn.config.DQNConfig`).  Transitions are
stored in preallocated numpy arrays; once ``capacity`` transitions have been
added, each new one overwrites the oldest.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

__all__ = ["ReplayBuffer", "Batch"]


@dataclass(frozen=True)
class Batch:
    """A sampled mini-batch (all arrays have leading dimension ``batch_size``).

    obs, next_obs: float32 (B, obs_dim) observations before/after the action.
    action: int64 (B,) index of the action taken.
    reward: float64 (B,) reward received for the transition.
    done: bool (B,) True if ``next_obs`` is terminal (no bootstrapping).
    steps: int64 (B,) rewards folded into ``reward`` (1 for a one-step
        transition; see :mod:`pnd.learn.nstep`): the bootstrap is discounted by
        ``gamma ** steps``.
    """

    obs: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    next_obs: np.ndarray
    done: np.ndarray
    steps: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.action)


class ReplayBuffer:
    """Fixed-capacity FIFO store of transitions ``(s, a, r, s', done)``.

    Parameters
    ----------
    capacity:
        Maximum number of transitions kept (positive integer).
    obs_dim:
        Length of one observation vector (positive integer).
    """

    def __init__(self, capacity: int, obs_dim: int):
        for name, v in (("capacity", capacity), ("obs_dim", obs_dim)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise TypeError(f"ReplayBuffer: {name} must be an integer, got {v!r}")
            if v <= 0:
                raise ValueError(f"ReplayBuffer: {name} must be > 0, got {v!r}")
        self.capacity = int(capacity)
        self.obs_dim = int(obs_dim)
        self.obs = np.zeros((self.capacity, self.obs_dim), dtype=np.float32)
        self.next_obs = np.zeros((self.capacity, self.obs_dim), dtype=np.float32)
        self.action = np.zeros(self.capacity, dtype=np.int64)
        self.reward = np.zeros(self.capacity, dtype=np.float64)
        self.done = np.zeros(self.capacity, dtype=bool)
        self.steps = np.ones(self.capacity, dtype=np.int64)
        self._pos = 0  # index the next transition is written to
        self._size = 0  # number of valid transitions (<= capacity)

    def __len__(self) -> int:
        return self._size

    def _check_obs(self, x, name: str) -> np.ndarray:
        a = np.asarray(x, dtype=np.float32).reshape(-1)
        if a.shape[0] != self.obs_dim:
            raise ValueError(
                f"ReplayBuffer.add: {name} has {a.shape[0]} entries, expected obs_dim={self.obs_dim}"
            )
        return a

    def add(self, obs, action: int, reward: float, next_obs, done: bool, steps: int = 1) -> None:
        """Store one transition, overwriting the oldest once full (``steps``: rewards folded
        into ``reward``, 1 for a one-step transition)."""
        i = self._pos
        self.obs[i] = self._check_obs(obs, "obs")
        self.next_obs[i] = self._check_obs(next_obs, "next_obs")
        self.action[i] = int(action)
        self.reward[i] = float(reward)
        self.done[i] = bool(done)
        self.steps[i] = int(steps)
        self._pos = (i + 1) % self.capacity
        self._size = min(self._size + 1, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator) -> Batch:
        """Uniformly sample ``batch_size`` transitions *with replacement*.

        Sampling with replacement allows ``batch_size > len(self)`` and uses a
        single ``rng.integers`` call, so the random stream consumed per call is
        fixed (needed for bit-for-bit resumption).
        """
        if self._size == 0:
            raise ValueError("ReplayBuffer.sample: the buffer is empty")
        if isinstance(batch_size, bool) or int(batch_size) != batch_size or batch_size <= 0:
            raise ValueError(f"ReplayBuffer.sample: batch_size must be a positive integer, got {batch_size!r}")
        idx = rng.integers(0, self._size, size=int(batch_size))
        return Batch(self.obs[idx], self.action[idx], self.reward[idx], self.next_obs[idx], self.done[idx],
                     self.steps[idx])

    # -- persistence -------------------------------------------------------
    def state_dict(self) -> dict:
        """Contents as torch tensors + ints (``torch.load(weights_only=True)`` safe).

        Only the ``len(self)`` valid rows are stored.
        """
        n = self._size
        return {
            "capacity": self.capacity,
            "obs_dim": self.obs_dim,
            "pos": self._pos,
            "size": n,
            "obs": torch.from_numpy(self.obs[:n].copy()),
            "next_obs": torch.from_numpy(self.next_obs[:n].copy()),
            "action": torch.from_numpy(self.action[:n].copy()),
            "reward": torch.from_numpy(self.reward[:n].copy()),
            "done": torch.from_numpy(self.done[:n].copy()),
            "steps": torch.from_numpy(self.steps[:n].copy()),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore contents saved by :meth:`state_dict` (capacity/obs_dim must match)."""
        for key in ("capacity", "obs_dim"):
            if int(state[key]) != getattr(self, key):
                raise ValueError(
                    f"ReplayBuffer.load_state_dict: {key} mismatch "
                    f"(saved {state[key]}, this buffer {getattr(self, key)})"
                )
        n, pos = int(state["size"]), int(state["pos"])
        if not (0 <= n <= self.capacity and 0 <= pos < self.capacity):
            raise ValueError(f"ReplayBuffer.load_state_dict: invalid size={n} / pos={pos}")
        for name, dtype in (("obs", np.float32), ("next_obs", np.float32), ("action", np.int64),
                            ("reward", np.float64), ("done", np.bool_), ("steps", np.int64)):
            if name == "steps" and name not in state:  # saved before n-step returns: all one-step
                self.steps[...] = 1
                continue
            arr = state[name]
            arr = arr.numpy() if isinstance(arr, torch.Tensor) else np.asarray(arr)
            if arr.shape[0] != n:
                raise ValueError(f"ReplayBuffer.load_state_dict: {name} has {arr.shape[0]} rows, expected {n}")
            dst = getattr(self, name)
            dst[...] = 0
            dst[:n] = arr.astype(dtype, copy=False)
        self._size, self._pos = n, pos
