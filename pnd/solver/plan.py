"""The plan is the program: the ordered steps of one tick, each holding what it runs.

Compiling a graph (:func:`pnd.solver.compile.compile_plan`) yields a frozen
:class:`Plan`; the runner (:mod:`pnd.solver.runner`) walks its due steps.
``print(sim.plan)`` shows every step, hooks and guards included.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

PHASES = ("hooks", "network", "zero", "edges", "stage1", "neighbours", "stage2", "guards")


@dataclass(frozen=True)
class PlanStep:
    """One step of the tick.

    ``phase``: one of :data:`PHASES`; ``clock``: the clock that gates it, ``stride`` its period
    (ticks; 0 for a step whose own schedule decides, hooks and guards); ``target``: the node set
    or edge set; ``what``: a human description; ``reads``/``writes``: the fields it reads and
    writes; ``calls``: the callables it runs (no arguments), ``calls_1``: the same on one numba
    thread (the serial loops; ``calls`` itself where the step has no threaded loop);
    ``at_dt``: for a step bound to the time step (the updaters), ``at_dt(h)`` is the step
    bound to ``h`` (s) instead (adaptive sub-steps).
    """

    phase: str
    clock: str
    target: str
    what: str
    reads: tuple = ()
    writes: tuple = ()
    calls: tuple = ()
    calls_1: tuple = ()
    stride: int = 1
    at_dt: Callable | None = field(default=None, compare=False, repr=False)

    @property
    def fields(self) -> tuple:
        """Every field the step reads or writes."""
        return tuple(dict.fromkeys(self.reads + self.writes))


@dataclass(frozen=True)
class Plan:
    """The compiled tick: ``steps`` in execution order, the clock strides (ticks), ``fields`` by node set."""

    dt: float
    clocks: dict
    steps: tuple = ()
    fields: dict = field(default_factory=dict)

    def phase(self, name: str) -> list:
        return [s for s in self.steps if s.phase == name]

    def on(self, clock: str) -> list:
        """The steps gated by ``clock``, in execution order."""
        return [s for s in self.steps if s.clock == clock]

    def touches(self, field_name: str) -> bool:
        """True if any step of the plan reads or writes ``field_name``."""
        return any(field_name in s.fields for s in self.steps)

    def with_steps(self, steps) -> "Plan":
        return replace(self, steps=tuple(steps))

    def __str__(self) -> str:
        cl = ", ".join(f"{k} every {v} tick{'s' if v != 1 else ''}" for k, v in self.clocks.items())
        lines = [f"Plan: dt = {self.dt:g} s; {cl}"]
        w = max([7] + [len(s.clock) for s in self.steps])
        for i, s in enumerate(self.steps):
            lines.append(f"  {i:2d}. [{s.clock:>{w}}] {s.phase:<10} {s.target:<28} {s.what}")
        lines.append("  fields: " + "; ".join(f"{k}: {', '.join(v)}" for k, v in self.fields.items()))
        return "\n".join(lines)

    __repr__ = __str__
