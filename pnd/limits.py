"""Stability-limit vocabulary: what kinds report to the time-step bound (:mod:`pnd.solver.stability`).

An edge kind's ``limits(es, ctx)`` returns :class:`Limit` s, each already
multiplied by its criterion's safety factor from :data:`SAFETY`.
"""
from __future__ import annotations

from dataclasses import dataclass

#: Safety factor (dimensionless) of each criterion; docs/stability.md says why.
SAFETY = {"springs": 0.5, "acoustic": 0.25, "viscous": 0.125, "body force": 0.25}


@dataclass(frozen=True)
class Limit:
    """One stability limit: ``dt`` (s) allowed by ``criterion`` on ``node_set``, after its safety factor."""

    criterion: str
    dt: float
    node_set: str
    detail: str

    def __str__(self):
        return f"{self.criterion} on {self.node_set!r}: dt <= {self.dt:.4g} s ({self.detail})"
