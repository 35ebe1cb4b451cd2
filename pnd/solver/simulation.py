"""``Simulation``: compiles a graph into a plan once and runs the tick loop.

The tick (``step``), for tick index ``t`` (time ``t * dt``):

1. ``pre_tick`` hooks due at ``t``;
2. if the neuron clock is due (``t % K == 0``): the network's forward pass,
   reading sensor fields as they are at the start of the tick, then the
   ``neuron`` hooks (controllers that turn outputs into motor gates);
   motor values hold until the next neuron tick;
3. physics: stage 1 of every updater (half kick, drift, half rates);
   neighbour lists refreshed where a particle moved more than half the skin;
   accumulators zeroed; edge kernels in dependency order; stage 2;
4. ``post_tick`` hooks due at ``t``.

With ``adaptive=True`` the physics of step 3 runs as ``n`` equal sub-steps
of ``dt / n`` (velocity Verlet each), ``n`` the smallest whole number that
keeps ``dt / n`` within :meth:`stable_dt`, re-chosen every ``adaptive_every``
ticks (the limits depend on the current speeds).  The tick, the neuron clock,
hooks and guards keep the fixed ``dt``: ``dt`` becomes the largest step.

Forces at the start of the first tick are computed when the simulation is
built (and again by :meth:`Simulation.refresh` after a user edits the state).
"""
from __future__ import annotations

import functools
import math

import numba
import numpy as np

from pnd.errors import PlanError
from pnd.solver.compiled import CompiledEdge
from pnd.solver.loops import zero_threaded
from pnd.solver.hooks import Hook
from pnd.solver.ordering import order_edges
from pnd.solver.plan import Plan, PlanStep

PARALLEL_THRESHOLD = 5_000
"""Node count (destinations) from which loops run in parallel when ``parallel=None``.

Measured on the 2-core VM (``docs/performance.md``): the laptop tube (sets of
1,032 and 1,600) is no faster on two threads (392-532 against 354-490 us per
tick: a parallel region costs more than its share of a pass this small), the
paper tube's LAMMPS subset, whose fluid set has 6,760 particles with 29
neighbours each, runs 1.5x faster (2,250-2,840 against 3,630-3,820 us).
Until 2026-12-15 the threshold was 20,000."""


LIST_SHARE = 1.25
"""Radius edges between the same two node sets share one neighbour list when their cutoffs are within
this factor of the largest of the group (each kind still tests its own cutoff in the pair loop)."""


def _list_cutoffs(edge_sets):
    """``f(rc, a, b) -> list cutoff`` (m): the cutoff of the shared list that serves cutoff ``rc`` on ``(a, b)``."""
    cuts: dict[frozenset, list] = {}
    for es in edge_sets:
        if es.connectivity != "radius":
            continue
        cuts.setdefault(frozenset((es.src.set.name, es.dst.set.name)), []).append(float(es.law.cutoff))
    groups = {}
    for pair, cs in cuts.items():
        heads = []
        for c in sorted(set(cs), reverse=True):
            head = next((h for h in heads if c * LIST_SHARE >= h), None)
            if head is None:
                heads.append(c)
                head = c
            groups[(pair, c)] = head
    return lambda rc, a, b: groups[(frozenset((a, b)), float(rc))]


def _positive(name, v, unit):
    if isinstance(v, (bool, np.bool_, str, bytes)):  # float() would read True as 1 and "1e-3" as a number
        raise PlanError(f"Simulation: {name} must be a number ({unit}), got {v!r}")
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise PlanError(f"Simulation: {name} must be a number ({unit}), got {v!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise PlanError(f"Simulation: {name} must be finite and > 0 {unit}, got {v!r}")
    return v


class Simulation:
    """Run a :class:`pnd.Graph`.

    Parameters
    ----------
    graph : Graph
        The scene.  Its arrays are advanced in place.
    dt : float
        Physics time step (s).
    dT : float, optional
        Neuron clock period ΔT (s); must be a whole multiple of ``dt``.
    clocks : dict, optional
        Alternatively ``{"physics": 1, "neuron": K}``: strides in ticks.
    parallel : bool or None
        Force parallel (True) or serial (False) loops; ``None`` picks parallel
        for node sets of at least :data:`PARALLEL_THRESHOLD` nodes.
    skin : float
        Neighbour-list skin as a fraction of each cutoff (dimensionless).
    guards : Guards, bool or None
        Run-time checks (:class:`pnd.solver.guards.Guards`); ``None`` or
        ``True`` use the defaults (every 100 ticks, raise), ``False`` none.
    allow_unstable : bool
        Run even if ``dt`` exceeds :meth:`stable_dt` (otherwise StabilityError).
    adaptive : bool
        Sub-step each tick so that every physics step stays within
        :meth:`stable_dt` (see the module docstring); ``dt`` is then the
        largest step (s).  ``sim.substeps`` is the current count.
    adaptive_every : int
        Ticks between re-evaluations of the stable dt in adaptive mode (one
        evaluation costs about as much as a small scene's tick).
    max_substeps : int
        Adaptive mode refuses (StabilityError, before the tick) to split a
        tick into more sub-steps than this.
    threads : "auto" or int
        Threads of the threaded loops during :meth:`run`: ``"auto"`` (default)
        measures, while it runs, whether numba's threads beat one thread on this
        machine now (another busy process parks a thread and makes every parallel
        region wait: :mod:`pnd.solver.governor`); an integer fixes the count
        (capped by numba's thread count).  Results are the same either way.
    """

    def __init__(self, graph, dt: float, dT: float | None = None, clocks: dict[str, int] | None = None,
                 parallel: bool | None = None, skin: float = 0.2, guards=None, allow_unstable: bool = False,
                 adaptive: bool = False, adaptive_every: int = 20, max_substeps: int = 1000,
                 threads: int | str = "auto") -> None:
        from pnd.solver.guards import Guards

        self.graph = graph
        self.dt = _positive("dt", dt, "s")
        self.skin = _positive("skin", skin, "(fraction of the cutoff)")
        self.clocks = self._clocks(dT, clocks)
        graph.validate()
        self.tick = 0
        self.hooks: list[Hook] = []
        self.events: list = []
        self.stopped = False
        if guards is None or guards is True:
            guards = Guards()
        elif guards is False:
            guards = None
        elif not isinstance(guards, Guards):
            raise PlanError(f"Simulation: guards must be a pnd.solver.guards.Guards, True/None or False, got {guards!r}")
        self.guards = guards
        self.allow_unstable = bool(allow_unstable)
        self.adaptive = bool(adaptive)
        if int(adaptive_every) != adaptive_every or adaptive_every < 1:
            raise PlanError(f"Simulation: adaptive_every must be a positive whole number of ticks, got {adaptive_every!r}")
        if int(max_substeps) != max_substeps or max_substeps < 1:
            raise PlanError(f"Simulation: max_substeps must be a positive integer, got {max_substeps!r}")
        self.threads = threads
        self._governor = None
        self._governed = False
        self.adaptive_every = int(adaptive_every)
        self.max_substeps = int(max_substeps)
        self.substeps = 1
        self._stages = {}
        if not self.allow_unstable and not self.adaptive:
            self.check_dt()
        if parallel is None:
            self._parallel = lambda n: n >= PARALLEL_THRESHOLD
        else:
            self._parallel = lambda n, p=bool(parallel): p
        from pnd.solver.compile_notice import compile_notice, scene_label

        with compile_notice(scene_label(graph)):  # the first forces compile the kernels: say so on stderr
            self._compile()
            self.refresh()
        if self.guards is not None:
            self.guards.arm(self)

    # -- set-up ------------------------------------------------------------------
    def _clocks(self, dT, clocks):
        c = {"physics": 1}
        if clocks is not None:
            unknown = set(clocks) - {"physics", "neuron"}
            if unknown:
                raise PlanError(f"Simulation: unknown clocks {sorted(unknown)}; pnd has 'physics' and 'neuron'")
            if clocks.get("physics", 1) != 1:
                raise PlanError("Simulation: the physics clock runs every tick (stride 1); change dt instead")
            if "neuron" in clocks:
                k = clocks["neuron"]
                if int(k) != k or k < 1:
                    raise PlanError(f"Simulation: the neuron clock stride must be a positive whole number of ticks, got {k!r}")
                c["neuron"] = int(k)
        if dT is not None:
            dT = _positive("dT", dT, "s")
            k = round(dT / self.dt)
            if k < 1 or abs(k * self.dt - dT) > 1e-9 * dT:
                raise PlanError(f"Simulation: dT = {dT:g} s is not a whole multiple of dt = {self.dt:g} s (ratio {dT / self.dt:.6g})")
            if "neuron" in c and c["neuron"] != k:
                raise PlanError("Simulation: dT and clocks['neuron'] disagree")
            c["neuron"] = k
        return c

    def _compile(self):
        g = self.graph
        steps = []
        phys = [es for es in g.edges.values() if es.law.clock == "physics"]
        dense = [es for es in g.edges.values() if es.law.clock == "neuron" and es.connectivity == "dense"]
        signal = [es for es in g.edges.values() if es.law.clock == "neuron" and es.connectivity != "dense"]
        for es in g.edges.values():
            if es.law.clock not in ("physics", "neuron"):
                raise PlanError(f"edge set {es.key}: unknown clock {es.law.clock!r}")
        for es in g.edges.values():
            es.law.prepare(es)
        # network
        self.network_runner = None
        if dense:
            from pnd.solver.network import NetworkRunner

            self.clocks.setdefault("neuron", 1)
            self.network_runner = NetworkRunner(dense)
            for line, ess in zip(self.network_runner.describe(), self.network_runner.layers):
                es = ess[0]
                steps.append(PlanStep("network", "neuron", es.dst.label, line,
                                      tuple({e.law.src_field for e in ess}) + ("a",)))
        self._compile_signal(dense, signal, steps)
        # updaters
        self.updaters = []
        for ns in g.nodes.values():
            u = ns.kind.updater(ns)
            if hasattr(u, "use_threads"):
                u.use_threads(self._parallel(ns.n))
            if getattr(u, "active", True):
                self.updaters.append(u)
        for u in self.updaters:
            for w in u.describe(1):
                steps.append(PlanStep("stage1", "physics", u.ns.name, w, tuple(sorted(set(w.replace(";", " ").split()) & set(u.ns.fields)))))
        # edges
        self.nlists = {}
        ordered = order_edges(phys)
        lc = _list_cutoffs(ordered)
        self.edges = [CompiledEdge(es, g, self._parallel, self.nlists, self.skin, list_cutoff=lc) for es in ordered]
        # a list of one set with itself whose every user writes both ends of a pair holds each pair once
        users = {}
        for ce in self.edges:
            for dr in ce.directions:
                if dr.nlist is not None:
                    users.setdefault(id(dr.nlist), (dr.nlist, []))[1].append(ce.newton(dr))
        for nl, newton in users.values():
            nl.half = nl.same and all(newton)
        for ce in self.edges:
            ce.bind()
        for key, nl in self.nlists.items():
            how = (f"transpose of {key[1]} -> {key[0]}" if getattr(nl, "forward", None) is not None
                   else f"cell list, cutoff {key[2]:g} m + skin {nl.skin:g} m" + (", half (j > i)" if nl.half else ""))
            steps.append(PlanStep("neighbours", "physics", f"{key[0]} -> {key[1]}", how, ("x",)))
        zero = {}
        for ce in self.edges:
            for dr in ce.directions or [None]:
                dset = ce.es.dst.set if dr is None else dr.dst
                for f in ce.es.law.writes:
                    zero.setdefault((dset.name, f), dset.fields[f])
        for (nsname, f) in zero:
            steps.append(PlanStep("zero", "physics", nsname, f"{f} = 0", (f,)))
        self._zero = list(zero.values())
        # accumulators of the sets that run threaded are zeroed on every thread (numpy's fill is one
        # thread: 24 us of a 900 us tick of the 15k SPH box at 2 threads), the others by numpy
        self._zero_calls_1 = [a.fill for a in self._zero]
        self._zero_calls = [functools.partial(zero_threaded, a.reshape(-1))
                            if (self._parallel(a.shape[0]) and a.flags.c_contiguous) else a.fill
                            for a in self._zero]
        for ce in self.edges:
            law = ce.es.law
            fields = tuple(dict.fromkeys(tuple(law.src_reads) + tuple(law.dst_reads) + tuple(law.writes) + tuple(law.sets)))
            par = "parallel" if ce.parallel else "serial"
            steps.append(PlanStep("edges", "physics", str(ce.es.key), f"{law.describe()} [{ce.conn}, {par}]", fields))
        for u in self.updaters:
            for w in u.describe(2):
                steps.append(PlanStep("stage2", "physics", u.ns.name, w, tuple(sorted(set(w.replace(";", " ").split()) & set(u.ns.fields)))))
        self.plan = Plan(self.dt, dict(self.clocks), steps, {ns.name: tuple(ns.fields) for ns in g.nodes.values()})
        self._bind()

    def _compile_signal(self, dense, signal, steps):
        """The neuron clock's compiled edges (synapses, activations): the loops of the physics edges, run
        on every neuron tick after the dense layers, in dependency order, their accumulators zeroed first."""
        from pnd.solver.ordering import edge_io

        self.neuron_edges, self._neuron_zero, self._neuron_calls, self._neuron_calls_1 = [], [], [], []
        if not signal:
            return
        for es in signal:
            if es.connectivity == "radius":  # neighbour lists are refreshed by the physics clock only
                raise PlanError(f"edge set {es.key}: radius edges run on the physics clock, not the neuron clock")
        made = set().union(*(edge_io(es)[1] for es in signal))
        for es in dense:
            if (es.src.set.name, es.law.src_field) in made:
                raise PlanError(f"edge set {es.key}: the dense edge reads {es.src.label}.{es.law.src_field}, which "
                                "synapse edges compute; dense layers run first in a neuron tick, so a dense edge "
                                "reads sensors or other dense layers")
        self.clocks.setdefault("neuron", 1)
        self.neuron_edges = [CompiledEdge(es, self.graph, self._parallel, {}, self.skin) for es in order_edges(signal)]
        zero = {}
        for ce in self.neuron_edges:
            ce.bind()
            for f in ce.es.law.writes:
                zero.setdefault((ce.es.dst.set.name, f), ce.es.dst.set.fields[f])
        for nsname, f in zero:
            steps.append(PlanStep("zero", "neuron", nsname, f"{f} = 0", (f,)))
        self._neuron_zero = [a.fill for a in zero.values()]
        for ce in self.neuron_edges:
            law = ce.es.law
            fields = tuple(dict.fromkeys(tuple(law.src_reads) + tuple(law.dst_reads) + tuple(law.writes) + tuple(law.sets)))
            steps.append(PlanStep("edges", "neuron", str(ce.es.key), f"{law.describe()} [{ce.conn}]", fields))
        self._neuron_calls = [c for ce in self.neuron_edges for c in ce.calls]
        self._neuron_calls_1 = [c for ce in self.neuron_edges for c in ce.calls_1]

    def _bind_stages(self, dt, one_thread=False):
        """``(stage1, stage2)`` callables for step ``dt`` (s); ``one_thread``: the threaded updaters'
        one-thread kernels (a custom updater without a ``parallel`` flag is bound as it is)."""
        s1, s2 = [], []
        for u in self.updaters:
            a, b = u.bind(dt, threads=False) if (one_thread and getattr(u, "parallel", False)) else u.bind(dt)
            s1 += a
            s2 += b
        return s1, s2

    def _bind(self):
        self._stage1, self._stage2 = self._bind_stages(self.dt)
        # A set large enough for threaded loops runs them only while numba has more than one thread:
        # on one, the serial loops are faster (no parallel region, no per-thread copies) and give the
        # same numbers (rows in the same order; the first thread writes the accumulators itself).
        self._threaded = any(ce.calls_1 is not ce.calls for ce in self.edges) or any(
            getattr(u, "parallel", False) for u in self.updaters)
        self._stage1_1, self._stage2_1 = (self._bind_stages(self.dt, one_thread=True) if self._threaded
                                          else (self._stage1, self._stage2))
        self._edge_calls_1 = [c for ce in self.edges for c in ce.calls_1]
        box = self.graph.box
        lo, L, per = box.lo, box.length, box.periodic_mask
        self._nl_args = []
        for (sname, dname, _), nl in self.nlists.items():
            xs = self.graph.nodes[sname].fields["x"]
            xd = self.graph.nodes[dname].fields["x"]
            self._nl_args.append((nl, xd, xs, lo, L, per))
        self._edge_calls = [c for ce in self.edges for c in ce.calls]
        self._neuron_k = self.clocks.get("neuron")

    def one_thread(self) -> bool:
        """Whether this tick runs the one-thread variant of the threaded loops (numba has one thread now)."""
        return self._threaded and not self._governed and numba.get_num_threads() == 1

    # -- running -------------------------------------------------------------------
    @property
    def t(self) -> float:
        """Simulated time (s)."""
        return self.tick * self.dt

    def add_hook(self, fn, every: int = 1, at: str = "post_tick", name: str = "") -> Hook:
        """Call ``fn(sim)`` at point ``at`` every ``every`` ticks (see :class:`pnd.solver.hooks.Hook`)."""
        h = Hook(fn, every, at, name)
        self.hooks.append(h)
        return h

    def remove_hook(self, hook: Hook) -> None:
        self.hooks.remove(hook)

    def _forces(self):
        one = self.one_thread()
        for z in (self._zero_calls_1 if one else self._zero_calls):
            z(0.0)
        for c in (self._edge_calls_1 if one else self._edge_calls):
            c()

    def refresh(self) -> None:
        """Rebuild neighbour lists and recompute every accumulator from the current state.

        Call it after editing positions or other state by hand (e.g. an episode reset).
        """
        for nl, xd, xs, lo, L, per in self._nl_args:
            nl.update(xd, xs, lo, L, per, force=True)
        self._forces()

    def forward(self) -> None:
        """Run the network's forward pass now (what a neuron tick does): the dense layers, then the
        synapse edges and activations in dependency order."""
        if self.network_runner is not None:
            self.network_runner()
        if self.neuron_edges:
            for z in self._neuron_zero:
                z(0.0)
            for c in (self._neuron_calls_1 if self.one_thread() else self._neuron_calls):
                c()

    def step(self) -> None:
        """Advance one tick (see the module docstring for its skeleton)."""
        t = self.tick
        hooks = self.hooks
        if hooks:
            for h in hooks:
                if h.at == "pre_tick" and t % h.every == 0:
                    h.fn(self)
        k = self._neuron_k
        if k is not None and t % k == 0:
            self.forward()
            for h in hooks:
                if h.at == "neuron" and (t // k) % h.every == 0:
                    h.fn(self)
        if self.adaptive:
            if t % self.adaptive_every == 0:
                self._choose_substeps()
            n_sub = self.substeps
        else:
            n_sub = 1
        one = self.one_thread()
        if n_sub == 1:
            s1, s2 = (self._stage1_1, self._stage2_1) if one else (self._stage1, self._stage2)
        else:
            s1, s2 = self._stages[n_sub][one]
        calls = self._edge_calls_1 if one else self._edge_calls
        zero = self._zero_calls_1 if one else self._zero_calls
        for _ in range(n_sub):
            for c in s1:
                c()
            for nl, xd, xs, lo, L, per in self._nl_args:
                if nl.stale(xd, xs, L, per):
                    nl.update(xd, xs, lo, L, per, force=True)
            for z in zero:
                z(0.0)
            for c in calls:
                c()
            for c in s2:
                c()
        self.tick = t + 1
        if hooks:
            for h in hooks:
                if h.at == "post_tick" and t % h.every == 0:
                    h.fn(self)
        gd = self.guards
        if gd is not None and self.tick % gd.every == 0:
            ev = gd.check(self)
            if ev is not None:
                self.events.append(ev)
                self.stopped = True

    def run(self, n_ticks: int | None = None, t_end: float | None = None, progress: bool = False) -> None:
        """Run ``n_ticks`` ticks, or until simulated time ``t_end`` (s).

        ``progress=True`` shows a progress bar (tqdm).
        """
        if (n_ticks is None) == (t_end is None):
            raise PlanError("Simulation.run: give exactly one of n_ticks or t_end")
        if t_end is not None:
            if (isinstance(t_end, (bool, np.bool_)) or not isinstance(t_end, (int, float, np.integer, np.floating))
                    or not math.isfinite(t_end)):
                raise PlanError(f"Simulation.run: t_end must be a finite time (s), got {t_end!r}")
            n = round((float(t_end) - self.t) / self.dt)
            if n < 0:
                raise PlanError(f"Simulation.run: t_end = {t_end:g} s is before the current time {self.t:g} s")
        else:
            if (isinstance(n_ticks, (bool, np.bool_)) or not isinstance(n_ticks, (int, float, np.integer, np.floating))
                    or not math.isfinite(n_ticks) or int(n_ticks) != n_ticks or n_ticks < 0):
                raise PlanError(f"Simulation.run: n_ticks must be a non-negative integer, got {n_ticks!r}")
            n = int(n_ticks)
        self.stopped = False
        step = self.step

        def ticks(m: int) -> int:
            for i in range(m):
                step()
                if self.stopped:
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
            self._run_ticks(ticks, n)
        finally:
            if bar is not None:
                bar.close()

    @property
    def threads(self) -> int | str:
        """``"auto"`` or the fixed thread count of :meth:`run` (see the class docstring)."""
        return self._threads

    @threads.setter
    def threads(self, value: int | str) -> None:
        if value != "auto" and (isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1):
            raise PlanError(f"Simulation: threads must be 'auto' or a positive integer, got {value!r}")
        self._threads = value if value == "auto" else int(value)

    def _run_ticks(self, ticks, n: int) -> None:
        """``ticks(m)`` until ``n`` ticks are done or the run stops, at the thread count ``threads`` asks."""
        from pnd.solver.governor import ThreadGovernor, usable_cores

        before = numba.get_num_threads()
        top = min(before, usable_cores())
        if not self._threaded or top == 1 and before == 1:
            done = 0
            while done < n and not self.stopped:
                done += ticks(n - done)
            return
        try:
            if self._threads != "auto" or top == 1:
                numba.set_num_threads(top if self._threads == "auto" else min(self._threads, before))
                done = 0
                while done < n and not self.stopped:
                    done += ticks(n - done)
                return
            if self._governor is None or self._governor.n_max != top:
                self._governor = ThreadGovernor(top)
            # the threaded loops also at one thread: their blocks and sums do not depend on how many
            # threads run them, so a switch changes the speed, never a bit of the result
            self._governed = True
            self._governor.run(ticks, n, numba.set_num_threads, lambda: self.stopped)
        finally:
            self._governed = False
            numba.set_num_threads(before)

    # -- stability ---------------------------------------------------------------------
    def stable_dt(self):
        """The largest stable dt (s) with its limiting criterion (:func:`pnd.solver.stability.stable_dt`)."""
        from pnd.solver.stability import stable_dt

        return stable_dt(self.graph)

    def _choose_substeps(self) -> None:
        """Adaptive mode: the number of sub-steps that keeps ``dt / n`` within the current stable dt."""
        from pnd.errors import StabilityError

        res = self.stable_dt()
        n = 1 if res.limiting is None else max(1, math.ceil(self.dt / res.dt * (1 - 1e-12)))
        if n > self.max_substeps:
            raise StabilityError(
                f"Simulation (adaptive): tick {self.tick} needs {n} sub-steps of dt = {self.dt:.4g} s "
                f"(stable dt {res.dt:.4g} s set by {res.limiting}), more than max_substeps = {self.max_substeps}")
        if n > 1 and n not in self._stages:
            self._stages[n] = (self._bind_stages(self.dt / n), self._bind_stages(self.dt / n, one_thread=True))
        self.substeps = n

    def check_dt(self) -> None:
        """Raise StabilityError if ``dt`` exceeds the scene's stable dt, naming the criterion and node set."""
        from pnd.errors import StabilityError

        res = self.stable_dt()
        if res.limiting is not None and self.dt > res.dt * (1 + 1e-12):
            raise StabilityError(
                f"Simulation: dt = {self.dt:.4g} s exceeds the stable dt {res.dt:.4g} s set by {res.limiting}; "
                f"lower dt, or pass allow_unstable=True to run anyway"
            )

    # -- diagnostics ------------------------------------------------------------------
    def kinetic_energy(self) -> float:
        """Sum of m |v|^2 / 2 over every moving particle set (J)."""
        e = 0.0
        for ns in self.graph.nodes.values():
            if ns.kind.moves and ns.n:
                e += 0.5 * float(np.sum(ns.fields["m"] * np.sum(ns.fields["v"] ** 2, axis=1)))
        return e

    def energy(self) -> dict:
        """Energies (J): ``kinetic``, one entry per edge set with a potential, and ``total``.

        Computed only when asked (an extra pass per edge set).
        """
        out = {"kinetic": self.kinetic_energy()}
        for ce in self.edges:
            e = ce.energy()
            if not math.isnan(e):
                out[str(ce.es.key)] = e
        out["total"] = sum(out.values())
        return out

    @property
    def network(self):
        """The signal edges as a ``torch.nn.Module`` sharing their parameters."""
        if getattr(self, "_network", None) is None:
            from pnd.solver.network import graph_network

            dense = [es for es in self.graph.edges.values() if es.law.clock == "neuron" and es.connectivity == "dense"]
            if not dense:
                raise PlanError("this scene has no dense signal edges, so it has no torch network")
            self._network = graph_network(dense)
        return self._network
