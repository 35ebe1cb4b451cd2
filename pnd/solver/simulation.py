"""``Simulation``: compiles a graph into a plan once and runs it.

The plan (:mod:`pnd.solver.plan`, made by :func:`pnd.solver.planner.compile_plan`)
holds every step of a tick with what it runs; the runner (:mod:`pnd.solver.runner`)
walks the due steps, its module docstring gives the tick skeleton.  Clocks
(:mod:`pnd.solver.clocks`) are integer strides of ``dt``: ``physics`` every tick,
``neuron`` every ``dT / dt`` ticks, and any other clock an edge kind declares.

Forces at the start of the first tick are computed when the simulation is
built (and again by :meth:`Simulation.refresh` after a user edits the state).
"""
from __future__ import annotations

import numba
import numpy as np

from pnd.errors import PlanError
from pnd.solver import clocks as C
from pnd.solver import energy as E
from pnd.solver import runner as R
from pnd.solver.guards import Guards
from pnd.solver.hooks import POINTS, Hook, with_hooks
from pnd.solver.planner import PARALLEL_THRESHOLD, compile_plan  # noqa: F401 - PARALLEL_THRESHOLD: its home for users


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
        Strides in ticks by clock name: ``{"neuron": K}`` (or ``dT``), and one entry
        for every further clock the edge kinds declare, e.g. ``{"slow": 10}``.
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
        Sub-step each tick so that every physics step stays within :meth:`stable_dt`
        (module docstring); ``dt`` is then the largest step (s).  ``sim.substeps`` is the current count.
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
    tighten : bool or None
        Whether the pair loops walk, every tick, only the neighbour-list entries within the cutoff
        (:data:`pnd.solver.neighbours.TIGHTEN`, the default for ``None``) instead of every entry
        within cutoff + skin.  It pays where the fluid moves: the paper tube's contracting ticks ran
        1.34x faster, its ticks at rest 1.12-1.18x; in the SPH box at rest the extra pass costs more
        than it saves (2.2 against 2.8 ms per tick), so it is off by default; the flagship turns it on
        for its paper tube (``docs/performance.md``, "Tightened lists").  The same numbers either way,
        bit for bit, at any thread count.
    """

    def __init__(self, graph, dt: float, dT: float | None = None, clocks: dict[str, int] | None = None,
                 parallel: bool | None = None, skin: float = 0.2, guards=None, allow_unstable: bool = False,
                 adaptive: bool = False, adaptive_every: int = 20, max_substeps: int = 1000,
                 threads: int | str = "auto", tighten: bool | None = None) -> None:
        from pnd.solver.compile_notice import compile_notice, scene_label

        self.graph = graph
        self.dt = C.positive("dt", dt, "s")
        self.skin = C.positive("skin", skin, "(fraction of the cutoff)")
        asked = C.parse(self.dt, dT, clocks)
        graph.validate()
        self.tick, self.hooks, self.events, self.stopped = 0, [], [], False
        self.guards = Guards.of(guards)
        self.allow_unstable, self.adaptive = bool(allow_unstable), bool(adaptive)
        self.adaptive_every = C.whole("adaptive_every", adaptive_every, "a positive whole number of ticks")
        self.max_substeps = C.whole("max_substeps", max_substeps, "a positive integer")
        self.threads, self.substeps = threads, 1
        self._governor, self._governed, self._shown = None, False, (None, None)
        if not self.allow_unstable and not self.adaptive:
            self.check_dt()
        par = (lambda n: n >= PARALLEL_THRESHOLD) if parallel is None else (lambda n, p=bool(parallel): p)
        with compile_notice(scene_label(graph)):  # the first forces compile the kernels: say so on stderr
            b = compile_plan(graph, self.dt, asked, par, self.skin)
            self._plan, self.clocks, self.edges, self.nlists = b.plan, dict(b.plan.clocks), b.edges, b.nlists
            self.neuron_edges, self.clock_edges = b.clock_edges.get("neuron", []), b.clock_edges
            self.updaters, self.network_runner, self._threaded, self._nl_args = \
                b.updaters, b.network_runner, b.threaded, b.nl_args
            self._runner = R.Runner(self, self._plan)
            if tighten is not None:
                for nl in self.nlists.values():
                    nl.tight = bool(tighten)
            self.refresh()
        if self.guards is not None:
            self.guards.arm(self)

    @property
    def plan(self):
        """The compiled tick (:class:`pnd.solver.plan.Plan`) with the current hooks and guards as steps."""
        key = (tuple((id(h), h.at, h.every, h.name) for h in self.hooks), id(self.guards))
        if self._shown[0] != key:
            self._shown = (key, with_hooks(self._plan, self))
        return self._shown[1]

    def one_thread(self) -> bool:
        """Whether this tick runs the one-thread variant of the threaded loops (numba has one thread now)."""
        return self._threaded and not self._governed and numba.get_num_threads() == 1

    @property
    def t(self) -> float:
        """Simulated time (s)."""
        return self.tick * self.dt

    def add_hook(self, fn, every: int = 1, at: str = "post_tick", name: str = "") -> Hook:
        """Call ``fn(sim)`` at point ``at`` every ``every`` ticks (see :class:`pnd.solver.hooks.Hook`)."""
        h = Hook(fn, every, at, name)
        if h.at not in POINTS and h.at not in self.clocks:
            raise PlanError(f"hook {h.name}: unknown point {at!r}; choose one of {POINTS} or a clock of "
                            f"this simulation ({', '.join(k for k in self.clocks if k != 'physics') or 'none'})")
        self.hooks.append(h)
        return h

    def remove_hook(self, hook: Hook) -> None:
        self.hooks.remove(hook)

    def refresh(self) -> None:
        """Rebuild neighbour lists and recompute every accumulator from the current state.

        Call it after editing positions or other state by hand (e.g. an episode reset).
        """
        self._runner.refresh(self._nl_args, self.one_thread())

    def forward(self) -> None:
        """Run the network's forward pass now (what a neuron tick does): the dense layers, then the
        synapse edges and activations in dependency order."""
        self._runner.forward(self.one_thread())

    def step(self) -> None:
        """Advance one tick (the skeleton: :mod:`pnd.solver.runner`)."""
        self._runner.tick()

    def run(self, n_ticks: int | None = None, t_end: float | None = None, progress: bool = False) -> None:
        """Run ``n_ticks`` ticks, or until simulated time ``t_end`` (s).

        ``progress=True`` shows a progress bar (tqdm).
        """
        R.run(self, R.ticks_to_run(self, n_ticks, t_end), progress)

    @property
    def threads(self) -> int | str:
        """``"auto"`` or the fixed thread count of :meth:`run` (see the class docstring)."""
        return self._threads

    @threads.setter
    def threads(self, value: int | str) -> None:
        if value != "auto" and (isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1):
            raise PlanError(f"Simulation: threads must be 'auto' or a positive integer, got {value!r}")
        self._threads = value if value == "auto" else int(value)

    def stable_dt(self):
        """The largest stable dt (s) with its limiting criterion (:func:`pnd.solver.stability.stable_dt`)."""
        from pnd.solver.stability import stable_dt

        return stable_dt(self.graph)

    def check_dt(self) -> None:
        """Raise StabilityError if ``dt`` exceeds the scene's stable dt, naming the criterion and node set."""
        from pnd.errors import StabilityError

        res = self.stable_dt()
        if res.limiting is not None and self.dt > res.dt * (1 + 1e-12):
            raise StabilityError(
                f"Simulation: dt = {self.dt:.4g} s exceeds the stable dt {res.dt:.4g} s set by {res.limiting}; "
                f"lower dt, or pass allow_unstable=True to run anyway")

    def kinetic_energy(self) -> float:
        """Sum of m |v|^2 / 2 over every moving particle set (J)."""
        return E.kinetic(self.graph)

    def energy(self) -> dict:
        """Energies (J): ``kinetic``, one entry per edge set with a potential, and ``total``.

        Computed only when asked (an extra pass per edge set).
        """
        from pnd.solver.planner import _refresh_if_stale

        for args in self._nl_args:  # the lists' entries within the cutoff at the positions now (edited by hand, say)
            _refresh_if_stale(*args)
        return E.energies(self.graph, self.edges)

    @property
    def network(self):
        """The neuron clock's dense edges as a ``torch.nn.Module`` sharing their parameters."""
        if getattr(self, "_network", None) is None:
            from pnd.solver.network import graph_network

            dense = [es for es in self.graph.edges.values() if es.law.clock == "neuron" and es.connectivity == "dense"]
            if not dense:
                raise PlanError("this scene has no dense signal edges, so it has no torch network")
            self._network = graph_network(dense)
        return self._network
