"""A constant body acceleration on every node of a set: gravity, or a pressure-gradient drive.

    f_i += m_i g                 (N)
    U    = -sum_i m_i g . x_i     (J)

Positions in pnd are never wrapped, so ``x`` is the unwrapped position and the
potential needs no minimum image (it decreases without bound along ``g``, as a
body force's potential does: on a periodic axis it is the work done by the drive).
"""
from __future__ import annotations

import math

import numpy as np

from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind
from pnd.errors import GraphError


@njit(inline="always")
@by_name(dst=("x", "m"), acc=("f",))
def _body_node(i, e, dst, ef, p, acc, L, per):
    # p = g (m/s^2), one component per dimension
    m = dst.m
    f = acc.f
    for c in range(f.shape[1]):
        f[i, c] += m[i] * p[c]


@njit(inline="always")
@by_name(dst=("x", "m"), acc=("u",))
def _body_energy(i, e, dst, ef, p, acc, L, per):
    x, m = dst.x, dst.m
    s = 0.0
    for c in range(x.shape[1]):
        s += p[c] * x[i, c]
    acc.u[i] -= m[i] * s


class BodyForce(EdgeKind):
    """``f += m g`` on every node of a set or subset (self connectivity).

    Parameters
    ----------
    g : sequence of float
        Acceleration (m/s^2), one component per dimension of the scene, e.g.
        ``(0, -9.81)`` for gravity in 2D or ``(G, 0, 0)`` for a uniform
        pressure-gradient drive ``G = -(dp/dx) / rho`` of a Poiseuille flow.

    Connect it from a set to itself: ``g.connect(fluid, "gravity", fluid, BodyForce(g=(0, -9.81)))``.
    The node set needs ``x``, ``m`` and ``f``.
    """

    name = "body"
    connectivity = "self"
    dst_reads = ("x", "m")
    writes = ("f",)
    node = staticmethod(_body_node)   # not a bound method: one compiled loop for every instance
    energy_node = staticmethod(_body_energy)

    def __init__(self, g: np.typing.ArrayLike) -> None:
        try:
            a = np.asarray(g, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise GraphError(f"BodyForce: parameter g must be a sequence of numbers (m/s^2), got {g!r}") from None
        if a.size not in (1, 2, 3) or not np.all(np.isfinite(a)):
            raise GraphError(f"BodyForce: parameter g must have 1-3 finite components (m/s^2), got {g!r}")
        self.g = a

    def check(self, src, dst, graph):
        if self.g.size != graph.dim:
            raise GraphError(f"BodyForce: parameter g has {self.g.size} components for a {graph.dim}-D scene")
        for name in ("x", "m", "f"):
            if name not in dst.set.fields:
                raise GraphError(f"BodyForce: node set {dst.label!r} ({dst.set.kind.name}) has no {name!r}")

    def limits(self, edgeset, ctx):
        """The "body force" criterion ``dt <= 0.25 sqrt(h / |g|)`` (s), with ``h`` the smallest cutoff of
        the radius edges touching the set (no limit without one: free fall is exact under Verlet)."""
        from pnd.limits import SAFETY, Limit

        ns = edgeset.dst.set
        h = ctx.length_scale(ns)
        a = float(np.sqrt(np.dot(self.g, self.g)))
        if h is None or a == 0.0:
            return []
        safety = SAFETY.get("body force", 0.25)
        dt = safety * float(np.sqrt(h / a))
        return [Limit("body force", dt, ns.name, f"sqrt(h / |g|) with h = {h:.4g} m, |g| = {a:.4g} m/s^2, safety {safety}")]

    def params(self):
        return tuple(float(v) for v in self.g)

    def param_dict(self):
        return {"|g|": float(math.sqrt(float(np.dot(self.g, self.g))))}

    def describe(self):
        return f"body(g={tuple(float(v) for v in self.g)} m/s^2)"
