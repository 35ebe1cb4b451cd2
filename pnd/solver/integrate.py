"""Updaters: velocity Verlet for particles, half-step rates for first-order fields.

One tick of the default updater, for a kind that ``moves``::

    stage 1:  v += dt/2 * f/m ;  x += dt * v ;  q += dt/2 * dq   (every (q, dq) in kind.rates)
    (zero accumulators, run every edge kernel: new f, dq)
    stage 2:  v += dt/2 * f/m ;  q += dt/2 * dq

This is velocity Verlet (second order, symplectic for position-only forces)
and, for the rates, the scheme of LAMMPS' ``fix sph`` (explicit trapezoid).
"""
from __future__ import annotations

import functools

import numba

from pnd.jit import njit
from pnd.solver.loops import FLAGS


@functools.cache
def _kernels(parallel: bool, dim: int):
    # the dimension a constant of each compiled kernel: the compiler writes the axes out
    # (a loop over x.shape[1] made the 15k SPH box's kicks 1.5x slower; same numbers)
    D = int(dim)

    @njit(parallel=parallel, nogil=True, fastmath=FLAGS)
    def kick_drift(x, v, f, m, dt):
        n = x.shape[0]
        for i in numba.prange(n):
            a = 0.5 * dt / m[i]
            for k in range(D):
                v[i, k] += a * f[i, k]
                x[i, k] += dt * v[i, k]

    @njit(parallel=parallel, nogil=True, fastmath=FLAGS)
    def kick(v, f, m, dt):
        n = v.shape[0]
        for i in numba.prange(n):
            a = 0.5 * dt / m[i]
            for k in range(D):
                v[i, k] += a * f[i, k]

    @njit(parallel=parallel, nogil=True, fastmath=FLAGS)
    def half_rate(q, dq, dt):
        for i in numba.prange(q.shape[0]):
            q[i] += 0.5 * dt * dq[i]

    return kick_drift, kick, half_rate


class DefaultUpdater:
    """Advances one node set by the scheme above; a kind may return its own updater."""

    def __init__(self, nodeset, parallel: bool = False):
        self.ns = nodeset
        self.use_threads(parallel)
        kind = nodeset.kind
        self.moves = kind.moves and nodeset.n > 0
        self.rates = [(q, dq) for q, dq in kind.rates if q in nodeset.fields and dq in nodeset.fields]

    def use_threads(self, parallel: bool) -> None:
        """Run the stages on every thread (``True``) or on one; the scheduler calls it with its choice for
        the set's size (a parallel region costs more than a small set's stage: ``PARALLEL_THRESHOLD``)."""
        self.parallel = bool(parallel)

    def bind(self, dt: float, threads: bool | None = None):
        """Pre-bound callables ``(stage1, stage2)`` for time step ``dt`` (s); ``threads=False`` binds the
        one-thread kernels whatever :meth:`use_threads` chose."""
        f = self.ns.fields
        dim = f["x"].shape[1] if "x" in f else 1
        kd, k, hr = _kernels(self.parallel if threads is None else (self.parallel and threads), dim)
        calls1, calls2 = [], []
        if self.moves:
            x, v, frc, m = f["x"], f["v"], f["f"], f["m"]
            calls1.append(lambda: kd(x, v, frc, m, dt))
            calls2.append(lambda: k(v, frc, m, dt))
        for q, dq in self.rates:
            a, b = f[q], f[dq]
            calls1.append(lambda a=a, b=b: hr(a, b, dt))
            calls2.append(lambda a=a, b=b: hr(a, b, dt))
        return calls1, calls2

    @property
    def active(self) -> bool:
        return self.moves or bool(self.rates)

    def describe(self, stage: int) -> list[str]:
        out = []
        if self.moves:
            out.append("v += dt/2 f/m; x += dt v" if stage == 1 else "v += dt/2 f/m")
        for q, dq in self.rates:
            out.append(f"{q} += dt/2 {dq}")
        return out
