"""Hooks: observers and controllers called at named points of the tick."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from pnd.errors import PlanError

POINTS = ("pre_tick", "neuron", "post_tick")
"""The named points; a hook may also be ``at`` any other clock of its Simulation (after that clock's pass)."""


@dataclass
class Hook:
    """``fn(sim)`` called at ``at`` on every tick ``t`` with ``t % every == 0``.

    Points: ``pre_tick`` (before anything, state of the start of the tick),
    ``neuron`` (right after the network's forward pass, on neuron ticks only:
    where controllers turn outputs into motor gates; ``every`` then counts
    neuron ticks), ``post_tick`` (after the
    physics of the tick; ``sim.tick`` already counts it), or the name of
    another clock of the Simulation (after that clock's pass, on its ticks;
    ``every`` counts its ticks, as for ``neuron``).
    """

    fn: Callable
    every: int = 1
    at: str = "post_tick"
    name: str = ""

    def __post_init__(self):
        if self.at not in POINTS and not (isinstance(self.at, str) and self.at.isidentifier() and self.at != "physics"):
            raise PlanError(f"hook {self.name or self.fn!r}: unknown point {self.at!r}; choose one of {POINTS} or a clock's name")
        if int(self.every) != self.every or self.every < 1:
            raise PlanError(f"hook {self.name or self.fn!r}: every must be a positive integer number of ticks, got {self.every!r}")
        self.every = int(self.every)
        if not callable(self.fn):
            raise PlanError(f"hook {self.name!r}: fn is not callable")
        if not self.name:
            self.name = getattr(self.fn, "__name__", type(self.fn).__name__)


def with_hooks(plan, sim):
    """``plan`` with the hooks of ``sim`` and its guards as steps, where the runner calls them.

    The runner reads ``sim.hooks`` on every tick (a hook may add or remove hooks), so these steps
    show the tick as it is now; their ``stride`` counts ticks (0: the hook's own schedule)."""
    import functools

    from pnd.solver.plan import PlanStep

    def step(h, clock, stride):
        return PlanStep("hooks", clock, h.at, f"{h.name} every {h.every * stride} tick{'s' if h.every * stride != 1 else ''}",
                        calls=(functools.partial(h.fn, sim),), calls_1=(functools.partial(h.fn, sim),),
                        stride=h.every * stride)

    from pnd.solver.clocks import order

    hooks = list(sim.hooks)
    steps = [step(h, "physics", 1) for h in hooks if h.at == "pre_tick"]
    for clock in order(plan.clocks)[:-1]:
        steps += plan.on(clock) + [step(h, clock, plan.clocks[clock]) for h in hooks if h.at == clock]
    steps += plan.on("physics")
    steps += [step(h, "physics", 1) for h in hooks if h.at == "post_tick"]
    gd = sim.guards
    if gd is not None:
        reads = tuple(dict.fromkeys(f for fs in plan.fields.values() for f in fs if f in ("x", "v", "rho", "T")))
        steps.append(PlanStep("guards", "physics", "all sets", f"{gd.on_failure} on failure", reads,
                              calls=(functools.partial(gd.check, sim),), calls_1=(functools.partial(gd.check, sim),),
                              stride=gd.every))
    return plan.with_steps(steps)
