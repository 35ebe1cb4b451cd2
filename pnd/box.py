"""The simulation box: bounds and which axes are periodic."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Box:
    """An axis-aligned box ``[lo, hi)`` (m) with periodic wrap on any subset of axes.

    Non-periodic axes only bound the cell grid of neighbour search; particles may
    leave them (the run-time guards report that).  ``Box(lo, hi, periodic=(True, False))``.
    """

    lo: np.ndarray
    hi: np.ndarray
    periodic: tuple = field(default=None)

    def __post_init__(self):
        lo = np.asarray(self.lo, dtype=np.float64).reshape(-1)
        hi = np.asarray(self.hi, dtype=np.float64).reshape(-1)
        if lo.shape != hi.shape or lo.size not in (1, 2, 3):
            raise ValueError(f"Box: lo and hi must both have 1, 2 or 3 entries, got {lo.shape} and {hi.shape}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError("Box: lo and hi must be finite")
        if np.any(hi <= lo):
            raise ValueError(f"Box: every hi must exceed lo, got lo={lo}, hi={hi}")
        per = self.periodic
        if per is None:
            per = (False,) * lo.size
        per = tuple(bool(p) for p in per)
        if len(per) != lo.size:
            raise ValueError(f"Box: periodic has {len(per)} entries for a {lo.size}-D box")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "periodic", per)

    @property
    def dim(self) -> int:
        return self.lo.size

    @property
    def length(self) -> np.ndarray:
        """Edge lengths ``hi - lo`` (m)."""
        return self.hi - self.lo

    @property
    def periodic_mask(self) -> np.ndarray:
        """``periodic`` as a uint8 array, the form kernels take."""
        return np.array(self.periodic, dtype=np.uint8)

    def __repr__(self) -> str:
        return f"Box(lo={self.lo.tolist()}, hi={self.hi.tolist()}, periodic={self.periodic})"
