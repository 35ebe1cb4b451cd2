"""Compiling a graph into a plan: every step bound to what it runs.

The steps of one tick, in order (hooks and guards are added by the
Simulation, :func:`with_hooks`):

* one pass per clock other than ``physics``, in :func:`pnd.solver.clocks.order`:
  the clock's dense layers (torch, :mod:`pnd.solver.network`), then its
  compiled edges (synapses, activations, any kind declared on that clock) in
  dependency order, their accumulators zeroed first;
* physics: stage 1 of every updater, the neighbour lists (rebuilt where a
  particle moved more than half the skin), accumulators zeroed, edge kernels
  in dependency order, stage 2.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

from pnd.errors import PlanError
from pnd.solver import clocks as C
from pnd.solver.compiled import CompiledEdge
from pnd.solver.loops import zero_threaded
from pnd.solver.neighbour_plan import plan_lists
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


@dataclass
class Build:
    """A compiled graph: the plan and what the Simulation keeps of it (edges, lists, updaters)."""

    plan: Plan
    edges: list
    clock_edges: dict
    nlists: dict
    nl_args: list
    updaters: list
    network_runner: object
    threaded: bool


def _edge_step(ce, clock, stride, tag):
    law = ce.es.law
    reads = tuple(dict.fromkeys(tuple(law.src_reads) + tuple(law.dst_reads)))
    return PlanStep("edges", clock, str(ce.es.key), f"{law.describe()} [{tag}]", reads,
                    tuple(law.writes) + tuple(law.sets), tuple(ce.calls), tuple(ce.calls_1), stride)


def _zero_steps(edges, clock, stride, threaded_zero):
    """One step per accumulator the ``edges`` add into (a field of a node set, zeroed once however many
    write it).  Sets that run threaded zero on every thread (numpy's fill is one thread: 24 us of a
    900 us tick of the 15k SPH box at 2 threads)."""
    zero = {}
    for ce in edges:
        for dr in ce.directions or [None]:
            dset = ce.es.dst.set if dr is None else dr.dst
            for f in ce.es.law.writes:
                zero.setdefault((dset.name, f), dset.fields[f])
    steps = []
    for (name, f), a in zero.items():
        one = functools.partial(a.fill, 0.0)
        call = (functools.partial(zero_threaded, a.reshape(-1), 0.0)
                if (threaded_zero(a.shape[0]) and a.flags.c_contiguous) else one)
        steps.append(PlanStep("zero", clock, name, f"{f} = 0", (), (f,), (call,), (one,), stride))
    return steps


def _updater_fields(u, stage, line):
    """``(reads, writes)`` of one stage line of updater ``u``."""
    f = u.ns.fields
    if hasattr(u, "rates") and hasattr(u, "moves"):  # the default updater: its declarations
        if u.moves and line.startswith("v +="):
            return (("f", "m", "v", "x"), ("v", "x")) if stage == 1 else (("f", "m", "v"), ("v",))
        for q, dq in u.rates:
            if line == f"{q} += dt/2 {dq}":
                return (dq, q), (q,)
    names = tuple(sorted(set(line.replace(";", " ").split()) & set(f)))  # a custom updater: its words
    return names, names


def _updater_steps(u, stage, dt, one_thread):
    """The steps of stage ``stage`` of updater ``u`` for time step ``dt`` (s): one per line of its
    ``describe`` (one for the whole stage where its lines and callables do not pair up)."""
    lines = u.describe(stage)

    def make(h):
        a = u.bind(h)[stage - 1]
        b = u.bind(h, threads=False)[stage - 1] if (one_thread and getattr(u, "parallel", False)) else a
        if len(a) == len(lines) == len(b):
            parts = [(line, (x,), (y,)) for line, x, y in zip(lines, a, b)]
        else:
            parts = [("; ".join(lines) or f"stage {stage} of {type(u).__name__}", tuple(a), tuple(b))] if a else []
        return [PlanStep(f"stage{stage}", "physics", u.ns.name, line, *_updater_fields(u, stage, line), calls, calls_1,
                         1, at_dt=lambda h2, i=i: make(h2)[i])
                for i, (line, calls, calls_1) in enumerate(parts)]

    return make(dt)


def _clock_pass(graph, clock, stride, edge_sets, parallel, skin):
    """Steps, compiled edges and torch runner of the pass of a clock other than ``physics``."""
    dense = [es for es in edge_sets if es.connectivity == "dense"]
    other = [es for es in edge_sets if es.connectivity != "dense"]
    steps, runner = [], None
    if dense:
        from pnd.solver.network import NetworkRunner

        runner = NetworkRunner(dense)
        for line, ess, call in zip(runner.describe(), runner.layers, runner.layer_calls()):
            reads = tuple({e.law.src_field for e in ess})
            steps.append(PlanStep("network", clock, ess[0].dst.label, line, reads, ("a",), (call,), (call,), stride))
    for es in other:
        if es.connectivity == "radius":  # neighbour lists are refreshed by the physics clock only
            raise PlanError(f"edge set {es.key}: radius edges run on the physics clock, not the {clock} clock")
    if not other:
        return steps, [], runner
    from pnd.solver.ordering import edge_io

    made = set().union(*(edge_io(es)[1] for es in other))
    for es in dense:
        if (es.src.set.name, es.law.src_field) in made:
            raise PlanError(f"edge set {es.key}: the dense edge reads {es.src.label}.{es.law.src_field}, which "
                            "synapse edges compute; dense layers run first in a neuron tick, so a dense edge "
                            "reads sensors or other dense layers")
    edges = [CompiledEdge(es, graph, parallel, {}, skin) for es in order_edges(other)]
    for ce in edges:
        ce.bind()
    steps += _zero_steps(edges, clock, stride, lambda n: False)
    steps += [_edge_step(ce, clock, stride, ce.conn) for ce in edges]
    return steps, edges, runner


def compile_plan(graph, dt: float, asked: dict, parallel, skin: float) -> Build:
    """Bind every step of ``graph``'s tick: ``dt`` (s), ``asked`` clock strides (:func:`pnd.solver.clocks.parse`),
    ``parallel(n)`` whether a set of ``n`` destinations runs threaded, ``skin`` (fraction of each cutoff)."""
    by_clock: dict[str, list] = {}
    for es in graph.edges.values():
        by_clock.setdefault(es.law.clock, []).append(es)
    for name, ess in by_clock.items():
        if name == "physics" and any(es.connectivity == "dense" for es in ess):
            raise PlanError(f"edge set {next(es.key for es in ess if es.connectivity == 'dense')}: "
                            "dense edges run on a clock of their own (neuron), not physics")
    clocks = C.settle(asked, [k for k in by_clock if k != "physics"])
    for es in graph.edges.values():
        es.law.prepare(es)
    steps, clock_edges, network_runner = [], {}, None
    for name in C.order(clocks)[:-1]:
        s, edges, runner = _clock_pass(graph, name, clocks[name], by_clock.get(name, []), parallel, skin)
        steps += s
        clock_edges[name] = edges
        if name == "neuron":
            network_runner = runner
    updaters = []
    for ns in graph.nodes.values():
        u = ns.kind.updater(ns)
        if hasattr(u, "use_threads"):
            u.use_threads(parallel(ns.n))
        if getattr(u, "active", True):
            updaters.append(u)
    ordered = order_edges(by_clock.get("physics", []))
    nlists, lc = plan_lists(ordered, parallel, skin)
    edges = [CompiledEdge(es, graph, parallel, nlists, skin, list_cutoff=lc) for es in ordered]
    for ce in edges:
        ce.bind()
    # a set large enough for threaded loops runs them only while numba has more than one thread: on one,
    # the serial loops are faster (no parallel region, no per-thread copies) and give the same numbers
    threaded = any(ce.calls_1 is not ce.calls for ce in edges) or any(getattr(u, "parallel", False) for u in updaters)
    for u in updaters:
        steps += _updater_steps(u, 1, dt, threaded)
    box = graph.box
    nl_args = []
    for key, nl in nlists.items():
        args = (nl, graph.nodes[key[1]].fields["x"], graph.nodes[key[0]].fields["x"], box.lo, box.length,
                box.periodic_mask)
        how = (f"transpose of {key[1]} -> {key[0]}" if getattr(nl, "forward", None) is not None
               else f"cell list, cutoff {key[2]:g} m + skin {nl.margin:g} m" + (", half (j > i)" if nl.half else ""))
        call = functools.partial(_refresh_if_stale, *args)
        steps.append(PlanStep("neighbours", "physics", f"{key[0]} -> {key[1]}", how, ("x",), (), (call,), (call,)))
        nl_args.append(args)
    steps += _zero_steps(edges, "physics", 1, parallel)
    steps += [_edge_step(ce, "physics", 1, f"{ce.conn}, {'parallel' if ce.parallel else 'serial'}") for ce in edges]
    for u in updaters:
        steps += _updater_steps(u, 2, dt, threaded)
    plan = Plan(dt, clocks, tuple(steps), {ns.name: tuple(ns.fields) for ns in graph.nodes.values()})
    return Build(plan, edges, clock_edges, nlists, nl_args, updaters, network_runner, threaded)


def _refresh_if_stale(nl, xd, xs, lo, L, per):
    if nl.stale(xd, xs, L, per):
        nl.update(xd, xs, lo, L, per, force=True)  # tightens too
    elif nl.tight:  # an attribute read, not a call, on the untightened lists of every tick
        nl.tighten(xd, xs, L, per)
