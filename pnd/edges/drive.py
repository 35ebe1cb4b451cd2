"""A gated drive: a dual's activation (or gate) becomes a force on the same particle."""
from __future__ import annotations

import numpy as np

from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, finite, positive
from pnd.errors import GraphError


@njit(inline="always")
@by_name(dst=("x", "gate"), acc=("f",))
def _drive_node(i, e, dst, ef, p, acc, L, per):
    # p = (f0 (N), 1 towards an axis / 0 a fixed direction, the axis' point (m) x 3, unit vector x 3)
    x, g = dst.x, dst.gate
    amp = p[0] * g[i]
    if amp == 0.0:
        return
    f = acc.f
    dim = x.shape[1]
    if p[1] == 0.0:  # fixed direction
        for c in range(dim):
            f[i, c] += amp * p[5 + c]
        return
    # towards the axis through point (p[2..4]) along unit vector (p[5..7])
    rel0 = x[i, 0] - p[2]
    rel1 = x[i, 1] - p[3] if dim > 1 else 0.0
    rel2 = x[i, 2] - p[4] if dim > 2 else 0.0
    s = rel0 * p[5] + rel1 * p[6] + rel2 * p[7]
    q0 = rel0 - s * p[5]
    q1 = rel1 - s * p[6]
    q2 = rel2 - s * p[7]
    n = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
    if n > 0.0:
        f[i, 0] -= amp * q0 / n
        if dim > 1:
            f[i, 1] -= amp * q1 / n
        if dim > 2:
            f[i, 2] -= amp * q2 / n


class Drive(EdgeKind):
    """Force ``f0 * g_i * ê_i`` on each node, with ``g`` a per-node field (the gate or activation).

    Parameters
    ----------
    f0 : float
        Force magnitude (N) at ``g = 1``; the paper's contraction is 4e-4 N.
    field : str
        The per-node field that gates the force: ``"gate"`` (0/1 motor
        command of a dual, default) or ``"a"`` (the raw activation).
    direction : sequence, optional
        A fixed direction (normalised here).
    axis : (point, direction), optional
        Push towards this line instead: ``ê_i`` is the unit vector from the
        particle to its foot on the axis (the paper's contraction).
    center : point, optional
        Push towards this point (e.g. the centre of a 2D ring).
        Exactly one of ``direction``, ``axis`` and ``center`` is given.
    """

    name = "drive"
    connectivity = "self"
    writes = ("f",)

    def __init__(self, f0: float, field: str = "gate", direction: np.typing.ArrayLike | None = None, axis: int | None = None,
                 center: np.typing.ArrayLike | None = None) -> None:
        self.f0 = finite("Drive", "f0", f0)
        self.field = field
        self.dst_reads = ("x", field)
        if sum(v is not None for v in (direction, axis, center)) != 1:
            raise GraphError("Drive: give exactly one of direction=..., axis=(point, direction) or center=point")
        pt, u = np.zeros(3), np.zeros(3)
        if center is not None:
            c = np.asarray(center, dtype=float).reshape(-1)
            if c.size > 3 or not np.all(np.isfinite(c)):
                raise GraphError("Drive: center must be a finite point")
            pt[: c.size] = c
            self._p = (self.f0, 1.0, *pt, 0.0, 0.0, 0.0)
            self._mode, self._u = "center", np.zeros(3)
            return
        if direction is not None:
            mode = 0.0
            d = np.asarray(direction, dtype=float).reshape(-1)
            u[: d.size] = d
        else:
            mode = 1.0
            try:
                a, b = axis
            except (TypeError, ValueError):
                raise GraphError("Drive: axis must be (point, direction)") from None
            a, b = np.asarray(a, dtype=float).reshape(-1), np.asarray(b, dtype=float).reshape(-1)
            pt[: a.size], u[: b.size] = a, b
        nrm = np.linalg.norm(u)
        if not np.isfinite(nrm) or nrm == 0 or not np.all(np.isfinite(pt)):
            raise GraphError("Drive: direction must be a finite non-zero vector")
        self._p = (self.f0, mode, *pt, *(u / nrm))
        self._mode = "axis" if mode else "direction"
        self._u = u / nrm

    node = staticmethod(_drive_node)

    def check(self, src, dst, graph):
        if self.field not in dst.set.fields:
            raise GraphError(f"Drive: node set {dst.label!r} ({dst.set.kind.name}) has no field {self.field!r} to gate the force")
        if np.count_nonzero(self._u[graph.dim:]):
            raise GraphError(f"Drive: direction has components beyond the scene's {graph.dim} dimensions")

    def params(self):
        return self._p

    def param_dict(self):
        return {"f0": self.f0}

    def describe(self):
        return f"drive(f0={self.f0:g} N, gate={self.field}, {self._mode})"
