"""A plan is data: the ordered steps of one tick, printable and testable."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class PlanStep:
    """One step of the tick.

    ``phase`` is one of ``hooks``, ``network``, ``stage1``, ``neighbours``,
    ``zero``, ``edges``, ``stage2``; ``clock`` names the clock that gates it;
    ``target`` the node set or edge set; ``what`` a human description;
    ``fields`` the fields it touches.
    """

    phase: str
    clock: str
    target: str
    what: str
    fields: tuple = ()


@dataclass
class Plan:
    """The compiled tick: ``steps`` in execution order plus the clock strides (ticks)."""

    dt: float
    clocks: dict
    steps: list = field(default_factory=list)
    fields: dict = field(default_factory=dict)

    def phase(self, name: str) -> list:
        return [s for s in self.steps if s.phase == name]

    def touches(self, field_name: str) -> bool:
        """True if any step of the plan reads or writes ``field_name``."""
        return any(field_name in s.fields for s in self.steps)

    def __str__(self) -> str:
        cl = ", ".join(f"{k} every {v} tick{'s' if v != 1 else ''}" for k, v in self.clocks.items())
        lines = [f"Plan: dt = {self.dt:g} s; {cl}"]
        for i, s in enumerate(self.steps):
            lines.append(f"  {i:2d}. [{s.clock:>7}] {s.phase:<10} {s.target:<28} {s.what}")
        lines.append("  fields: " + "; ".join(f"{k}: {', '.join(v)}" for k, v in self.fields.items()))
        return "\n".join(lines)

    __repr__ = __str__
