"""Run-time guards: stop a run that has gone wrong, with the tick, node set and particles named.

Checked every ``every`` ticks (default 100; the cost is measured in
``benchmarks/bench_guards.py``).  A failed check raises :class:`pnd.RunError`
or, with ``on_failure="event"``, is recorded in ``sim.events`` and ends the
current ``run`` early (``sim.stopped`` is set), so that a learning episode can
end with a penalty instead of crashing training.
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from pnd.errors import GraphError, PlanError, RunError

STATE_FIELDS = ("x", "v", "rho", "T")


@dataclass(frozen=True)
class GuardEvent:
    """A failed check: ``check`` name, ``tick``, simulated ``time`` (s), ``node_set``, offending ``indices``, ``message``."""

    check: str
    tick: int
    time: float
    node_set: str
    indices: tuple
    message: str


@dataclass
class Guards:
    """Which checks run, how often, and what a failure does.

    Parameters
    ----------
    every : int
        Check interval (ticks).
    on_failure : str
        ``"raise"`` (RunError) or ``"event"`` (record, stop the run).
    finite : bool
        Positions, velocities, densities and temperatures must stay finite.
    density_tolerance : float or None
        Largest allowed ``|rho / rho0 - 1|`` (fraction) on sets whose SPH edges
        declare a reference density ``rho0``; also ``rho > 0`` always.
        Weak compressibility assumes about 0.01-0.03; the default 0.1 only
        catches broken runs.
    escape_margin : float or None
        Particles farther than this (m) outside the box along a non-periodic
        axis have escaped; None disables the check.
    energy_growth : float or None
        For runs that should not gain energy: the largest allowed relative
        growth of ``sim.energy()["total"]`` above its value when the guard was
        armed.  Off by default (it costs an energy pass).
    max_step : float or None
        Speed bound, on by default: no particle may cover more than
        ``max_step`` times its set's reference length ``L`` in one tick,
        ``|v| dt <= max_step L`` (dimensionless fraction).  ``L`` (m) is the
        smallest cutoff of the radius edges acting on the set; without one,
        the smallest edge of a bounded box; in a graph without a box, the
        largest extent of the scene's positions when the guard is armed.  It
        sees blow-ups that the escape check cannot: along periodic axes
        (positions wrap and stay finite) and without a box.  A particle that
        jumps a whole cutoff in one tick has skipped its interactions, so the
        default 1.0 only catches broken runs.  ``sim.guards.speed_limits``
        holds the resulting bound per set (m/s).
    max_speed : float or None
        An absolute bound on every particle's speed (m/s), checked with
        ``max_step``; None (default): none.
    """

    every: int = 100
    on_failure: str = "raise"
    finite: bool = True
    density_tolerance: float | None = 0.1
    escape_margin: float | None = 0.0
    energy_growth: float | None = None
    max_step: float | None = 1.0
    max_speed: float | None = None
    _e0: float | None = field(default=None, repr=False)
    _peak: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        if int(self.every) != self.every or self.every < 1:
            raise PlanError(f"Guards: every must be a positive number of ticks, got {self.every!r}")
        if self.on_failure not in ("raise", "event"):
            raise PlanError(f"Guards: on_failure must be 'raise' or 'event', got {self.on_failure!r}")
        for name in ("density_tolerance", "escape_margin", "energy_growth", "max_step", "max_speed"):
            v = getattr(self, name)
            if v is not None and (isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating))
                                  or not (np.isfinite(v) and v >= 0)):
                raise PlanError(f"Guards: {name} must be None or a finite number >= 0, got {v!r}")

    @contextmanager
    def relaxed(self, **values):
        """Within the ``with`` block, use other check settings (e.g. ``density_tolerance=None``
        while a known transient settles); the previous ones come back on exit, also on error."""
        old = {}
        for k, v in values.items():
            if k not in ("finite", "density_tolerance", "escape_margin", "energy_growth", "max_step", "max_speed"):
                raise PlanError(f"Guards.relaxed: unknown check setting {k!r}")
            old[k] = getattr(self, k)
            setattr(self, k, v)
        try:
            yield self
        finally:
            for k, v in old.items():
                setattr(self, k, v)

    @classmethod
    def of(cls, guards):
        """The guards a Simulation's ``guards`` argument asks for: ``None``/``True`` the defaults,
        ``False`` none (returns None), a :class:`Guards` itself."""
        if guards is None or guards is True:
            return cls()
        if guards is False:
            return None
        if not isinstance(guards, Guards):
            raise PlanError(f"Simulation: guards must be a pnd.solver.guards.Guards, True/None or False, got {guards!r}")
        return guards

    def peak_density_deviation(self, reset: bool = False) -> dict:
        """The largest ``|rho / rho0 - 1|`` (dimensionless) each set with a reference density reached at
        the checks since the guard was armed or last reset (``{set name: value}``; checked every
        :attr:`every` ticks, also with ``density_tolerance=None``): how close a run came to its guard.
        ``reset=True`` returns the values and starts again from zero."""
        out = dict(self._peak)
        if reset:
            self._peak.clear()
        return out

    # -- the checks ----------------------------------------------------------------
    def arm(self, sim):
        self._rho0 = {}
        self._peak = {}
        for es in sim.graph.edges.values():
            rho0 = getattr(es.law, "rho0", None)
            if rho0 is not None:
                for ref in (es.src, es.dst):
                    if "rho" in ref.set.fields and ref.set.kind.moves:
                        self._rho0.setdefault(ref.set.name, float(rho0))
        self._e0 = sim.energy()["total"] if self.energy_growth is not None else None
        self._refuse_outside(sim.graph)
        self._lengths = _reference_lengths(sim.graph)
        self._dt = float(sim.dt)

    @property
    def speed_limits(self) -> dict:
        """The speed bound (m/s) each moving set is checked against now (``max_step`` and ``max_speed``)."""
        return {name: float(np.sqrt(v)) for name, v in self._speed2().items()}

    def _speed2(self) -> dict:
        out = {}
        for name, L in getattr(self, "_lengths", {}).items():
            lim = np.inf
            if self.max_step is not None and L > 0:
                lim = self.max_step * L / self._dt
            if self.max_speed is not None:
                lim = min(lim, float(self.max_speed))
            if np.isfinite(lim):
                out[name] = lim * lim
        return out

    def _refuse_outside(self, g):
        """Moving particles placed outside a bounded box along a non-periodic axis: refused when the
        simulation is built (GraphError naming the set and a particle), not reported as an escape later."""
        if self.escape_margin is None or not g.bounded:
            return
        box = g.box
        for ns in g.nodes.values():
            if not (ns.kind.moves and ns.n and "x" in ns.fields):
                continue
            out = _outside(ns.fields["x"], box, self.escape_margin)
            if out.any():
                i = int(np.flatnonzero(out)[0])
                raise GraphError(
                    f"node set {ns.name!r}: particle {i} at {ns.fields['x'][i].tolist()} m lies outside the box "
                    f"{box.lo.tolist()}..{box.hi.tolist()} m along a non-periodic axis ({int(out.sum())} outside in all); "
                    f"move it inside, make the axis periodic, or pass Guards(escape_margin=None)")

    def check(self, sim):
        """Run every enabled check; return the first failure as a GuardEvent, or None."""
        g = sim.graph
        speed2 = self._speed2()
        for ns in g.nodes.values():
            if ns.n == 0:
                continue
            if self.finite:
                for name in STATE_FIELDS:
                    a = ns.fields.get(name)
                    if a is None:
                        continue
                    ok = np.isfinite(a)
                    if not ok.all():
                        bad = np.flatnonzero(~ok.reshape(ns.n, -1).all(axis=1))
                        cause = {"x": "an unstable time step or a force blow-up", "v": "an unstable time step or a force blow-up",
                                 "rho": "density by continuity diverging (dt above the acoustic limit?)",
                                 "T": "a heat time step above h^2/diffusivity"}[name]
                        return self._event(sim, "non-finite", ns.name, bad, f"field {name!r} is not finite; likely cause: {cause}")
            if "rho" in ns.fields and ns.kind.moves:
                rho = ns.fields["rho"]
                bad = np.flatnonzero(~(rho > 0))
                if bad.size:
                    return self._event(sim, "density", ns.name, bad, "density is not positive (particles overlapping or c0 too low)")
                rho0 = self._rho0.get(ns.name)
                if rho0 is not None:
                    dev = np.abs(rho / rho0 - 1.0)
                    self._peak[ns.name] = max(self._peak.get(ns.name, 0.0), float(dev.max()))
                if rho0 is not None and self.density_tolerance is not None:
                    bad = np.flatnonzero(dev > self.density_tolerance)
                    if bad.size:
                        return self._event(sim, "density", ns.name, bad,
                                           f"|rho/rho0 - 1| reached {dev.max():.3g} > {self.density_tolerance:g}: weak compressibility "
                                           f"is broken (Mach number too high: raise c0 or lower the forcing)")
            lim2 = speed2.get(ns.name)
            if lim2 is not None:
                v = ns.fields["v"]
                with np.errstate(over="ignore", invalid="ignore"):  # |v|^2 of a blown-up run overflows to inf: still > lim2
                    s2 = np.einsum("ij,ij->i", v, v)
                if s2.max() > lim2:
                    bad = np.flatnonzero(s2 > lim2)
                    w = v[int(np.argmax(s2))].astype(np.float64)
                    a = float(np.abs(w).max())
                    speed = a * float(np.sqrt(np.sum((w / a) ** 2)))  # scaled: no overflow
                    L = self._lengths.get(ns.name, 0.0)
                    return self._event(sim, "speed", ns.name, bad,
                                       f"speed {speed:.3g} m/s exceeds the bound {np.sqrt(lim2):.3g} m/s "
                                       f"(|v| dt = {speed * self._dt:.3g} m in one tick, reference length {L:.3g} m); "
                                       f"likely cause: an unstable time step or a force blow-up")
            if self.escape_margin is not None and g.bounded and ns.kind.moves and "x" in ns.fields:
                out = _outside(ns.fields["x"], g.box, self.escape_margin)
                if out.any():
                    return self._event(sim, "escape", ns.name, np.flatnonzero(out),
                                       "particles left the box along a non-periodic axis (missing wall or a blow-up)")
        if self._e0 is not None:
            e = sim.energy()["total"]
            scale = max(abs(self._e0), 1e-300)
            if e - self._e0 > self.energy_growth * scale:
                return self._event(sim, "energy", "(all)", np.array([], int),
                                   f"total energy grew from {self._e0:.6g} J to {e:.6g} J (> {self.energy_growth:g} relative) "
                                   f"in a run that should not gain energy")
        return None

    def _event(self, sim, check, nsname, idx, msg):
        idx = tuple(int(i) for i in np.asarray(idx)[:20])
        text = f"guard {check!r} at tick {sim.tick} (t = {sim.t:.6g} s), node set {nsname!r}, nodes {list(idx)}: {msg}"
        ev = GuardEvent(check, sim.tick, sim.t, nsname, idx, text)
        if self.on_failure == "raise":
            raise RunError(text)
        return ev


def _outside(x, box, margin) -> np.ndarray:
    """Mask of rows of ``x`` farther than ``margin`` (m) outside ``box`` along a non-periodic axis."""
    out = np.zeros(x.shape[0], dtype=bool)
    for ax in range(box.dim):
        if not box.periodic[ax]:
            out |= (x[:, ax] < box.lo[ax] - margin) | (x[:, ax] > box.hi[ax] + margin)
    return out


def _reference_lengths(g) -> dict:
    """The reference length ``L`` (m) of each moving set for the speed bound (see :class:`Guards`)."""
    cut: dict[str, float] = {}
    for es in g.edges.values():
        if es.connectivity == "radius":
            for ref in (es.src, es.dst):
                cut[ref.set.name] = min(cut.get(ref.set.name, np.inf), float(es.law.cutoff))
    if g.bounded:
        fallback = float(np.min(g.box.length))
    else:
        xs = [ns.fields["x"] for ns in g.nodes.values() if "x" in ns.fields and ns.n and ns.fields["x"].ndim == 2]
        fallback = float(max((np.ptp(x, axis=0).max() for x in xs), default=0.0))
    return {ns.name: cut.get(ns.name, fallback) for ns in g.nodes.values()
            if ns.kind.moves and ns.n and "v" in ns.fields}
