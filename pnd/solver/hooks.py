"""Hooks: observers and controllers called at named points of the tick."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from pnd.errors import PlanError

POINTS = ("pre_tick", "neuron", "post_tick")


@dataclass
class Hook:
    """``fn(sim)`` called at ``at`` on every tick ``t`` with ``t % every == 0``.

    Points: ``pre_tick`` (before anything, state of the start of the tick),
    ``neuron`` (right after the network's forward pass, on neuron ticks only:
    where controllers turn outputs into motor gates; ``every`` then counts
    neuron ticks), ``post_tick`` (after the
    physics of the tick; ``sim.tick`` already counts it).
    """

    fn: Callable
    every: int = 1
    at: str = "post_tick"
    name: str = ""

    def __post_init__(self):
        if self.at not in POINTS:
            raise PlanError(f"hook {self.name or self.fn!r}: unknown point {self.at!r}; choose one of {POINTS}")
        if int(self.every) != self.every or self.every < 1:
            raise PlanError(f"hook {self.name or self.fn!r}: every must be a positive integer number of ticks, got {self.every!r}")
        self.every = int(self.every)
        if not callable(self.fn):
            raise PlanError(f"hook {self.name!r}: fn is not callable")
        if not self.name:
            self.name = getattr(self.fn, "__name__", type(self.fn).__name__)
