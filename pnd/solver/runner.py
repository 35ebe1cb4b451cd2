"""The runner: the one tick skeleton, walking the due steps of the plan.

For tick index ``t`` (time ``t * dt``):

1. ``pre_tick`` hooks due at ``t``;
2. the pass of every clock other than physics that is due (``t % stride == 0``),
   in :func:`pnd.solver.clocks.order`, each followed by the hooks on that clock
   (``neuron``: the network's forward pass, reading sensor fields as they are
   at the start of the tick, then the controllers that turn outputs into motor
   gates; motor values hold until the next neuron tick);
3. the physics steps, ``n`` times over for ``n`` adaptive sub-steps;
4. ``post_tick`` hooks due at ``t``, then the guards every ``guards.every`` ticks.

With ``adaptive=True`` the physics runs as ``n`` equal sub-steps of ``dt / n``
(velocity Verlet each), ``n`` the smallest whole number that keeps ``dt / n``
within the stable dt, re-chosen every ``adaptive_every`` ticks (the limits
depend on the current speeds).  The tick, the other clocks, hooks and guards
keep the fixed ``dt``: ``dt`` becomes the largest step.

``Simulation.step``, ``Simulation.run`` and :func:`pnd.solver.profile.profile`
all run :meth:`Runner.tick`; the profiler's runner has every callable wrapped
in a timer.  The steps' callables are flattened once into one tuple per clock
(and per thread variant), so a tick costs one loop per due clock.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from pnd.errors import PlanError, StabilityError
from pnd.solver import clocks as C


class Runner:
    """Runs the plan's steps on ``sim``; ``wrap(step, call) -> call`` (optional) replaces every callable."""

    def __init__(self, sim, plan, wrap=None):
        self.sim = sim
        self.plan = plan
        self.wrap = wrap
        self.side = tuple((name, plan.clocks[name]) + self._flat(plan.on(name))
                          for name in C.order(plan.clocks)[:-1])
        self.physics = {1: self._flat(plan.on("physics"))}
        if sim.substeps > 1:  # a runner made mid-run (the profiler's) starts where the run is
            self.physics[sim.substeps] = self._flat(plan.on("physics"), sim.dt / sim.substeps)
        self.check = None  # the guards' check, when the profiler times it

    def _flat(self, steps, dt=None):
        """``(calls, calls_1)``: the callables of ``steps`` in order, each steps' bound to ``dt`` (s) if given."""
        w = self.wrap or (lambda s, c: c)
        steps = [s.at_dt(dt) if (dt is not None and s.at_dt is not None) else s for s in steps]
        return (tuple(w(s, c) for s in steps for c in s.calls),
                tuple(w(s, c) for s in steps for c in s.calls_1))

    def forward(self, one: bool, clock: str = "neuron") -> None:
        """The pass of ``clock`` now, without its hooks (``one``: the one-thread variants)."""
        for name, _, calls, calls_1 in self.side:
            if name == clock:
                for c in (calls_1 if one else calls):
                    c()

    def refresh(self, nl_args, one: bool) -> None:
        """Every neighbour list rebuilt (``nl_args``: ``(list, x_dst, x_src, lo, length, periodic)`` in
        build order), then the physics accumulators from the current state: zeroed, every physics edge kernel."""
        for nl, xd, xs, lo, L, per in nl_args:
            nl.update(xd, xs, lo, L, per, force=True)
        for s in self.plan.on("physics"):
            if s.phase in ("zero", "edges"):
                for c in (s.calls_1 if one else s.calls):
                    c()

    def tick(self) -> None:
        sim = self.sim
        t = sim.tick
        hooks = sim.hooks
        if hooks:
            for h in hooks:
                if h.at == "pre_tick" and t % h.every == 0:
                    h.fn(sim)
        one = sim.one_thread()
        for name, k, calls, calls_1 in self.side:
            if t % k == 0:
                for c in (calls_1 if one else calls):
                    c()
                for h in hooks:
                    if h.at == name and (t // k) % h.every == 0:
                        h.fn(sim)
        if sim.adaptive:
            if t % sim.adaptive_every == 0:
                self.choose_substeps()
            n_sub = sim.substeps
        else:
            n_sub = 1
        calls = self.physics[n_sub][one]
        for _ in range(n_sub):
            for c in calls:
                c()
        sim.tick = t + 1
        if hooks:
            for h in hooks:
                if h.at == "post_tick" and t % h.every == 0:
                    h.fn(sim)
        gd = sim.guards
        if gd is not None and sim.tick % gd.every == 0:
            ev = gd.check(sim) if self.check is None else self.check(gd, sim)
            if ev is not None:
                sim.events.append(ev)
                sim.stopped = True

    def choose_substeps(self) -> None:
        """Adaptive mode: the number of sub-steps that keeps ``dt / n`` within the current stable dt."""
        sim = self.sim
        res = sim.stable_dt()
        n = 1 if res.limiting is None else max(1, math.ceil(sim.dt / res.dt * (1 - 1e-12)))
        if n > sim.max_substeps:
            raise StabilityError(
                f"Simulation (adaptive): tick {sim.tick} needs {n} sub-steps of dt = {sim.dt:.4g} s "
                f"(stable dt {res.dt:.4g} s set by {res.limiting}), more than max_substeps = {sim.max_substeps}")
        if n not in self.physics:
            self.physics[n] = self._flat(self.plan.on("physics"), sim.dt / n)
        sim.substeps = n


def ticks_to_run(sim, n_ticks, t_end) -> int:
    """The tick count of ``run(n_ticks=...)`` or ``run(t_end=...)`` (s), validated."""
    real = (int, float, np.integer, np.floating)
    if (n_ticks is None) == (t_end is None):
        raise PlanError("Simulation.run: give exactly one of n_ticks or t_end")
    if t_end is not None:
        if isinstance(t_end, (bool, np.bool_)) or not isinstance(t_end, real) or not math.isfinite(t_end):
            raise PlanError(f"Simulation.run: t_end must be a finite time (s), got {t_end!r}")
        n = round((float(t_end) - sim.t) / sim.dt)
        if n < 0:
            raise PlanError(f"Simulation.run: t_end = {t_end:g} s is before the current time {sim.t:g} s")
        return n
    if (isinstance(n_ticks, (bool, np.bool_)) or not isinstance(n_ticks, real) or not math.isfinite(n_ticks)
            or int(n_ticks) != n_ticks or n_ticks < 0):
        raise PlanError(f"Simulation.run: n_ticks must be a non-negative integer, got {n_ticks!r}")
    return int(n_ticks)


def run(sim, n: int, progress: bool = False) -> None:
    """``n`` ticks of ``sim`` (fewer if a guard stops the run), on a progress bar if asked."""
    sim.stopped = False
    tick = sim._runner.tick

    def ticks(m: int) -> int:
        for i in range(m):
            tick()
            if sim.stopped:
                return i + 1
        return m

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n, unit="tick", desc="pnd")
        plain = ticks

        def ticks(m: int) -> int:  # noqa: F811 - the same, counted on the bar
            k = plain(m)
            bar.update(k)
            return k
    try:
        run_ticks(sim, ticks, n)
    finally:
        if bar is not None:
            bar.close()


def run_ticks(sim, ticks, n: int) -> None:
    """``ticks(m)`` until ``n`` ticks are done or the run stops, at the thread count ``sim.threads`` asks."""
    from pnd.solver.governor import ThreadGovernor, usable_cores

    before = numba.get_num_threads()
    top = min(before, usable_cores())
    if not sim._threaded or top == 1 and before == 1:
        done = 0
        while done < n and not sim.stopped:
            done += ticks(n - done)
        return
    try:
        if sim.threads != "auto" or top == 1:
            numba.set_num_threads(top if sim.threads == "auto" else min(sim.threads, before))
            done = 0
            while done < n and not sim.stopped:
                done += ticks(n - done)
            return
        if sim._governor is None or sim._governor.n_max != top:
            sim._governor = ThreadGovernor(top)
        # the threaded loops also at one thread: their blocks and sums do not depend on how many
        # threads run them, so a switch changes the speed, never a bit of the result
        sim._governed = True
        sim._governor.run(ticks, n, numba.set_num_threads, lambda: sim.stopped)
    finally:
        sim._governed = False
        numba.set_num_threads(before)
