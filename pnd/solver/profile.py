"""Where the time of a tick goes: the runner's own tick, with a timer around every step's callables."""
from __future__ import annotations

import time

import numpy as np

from pnd.solver.hooks import Hook
from pnd.solver.runner import Runner


def _part(step) -> str:
    if step.phase in ("stage1", "stage2"):
        return "updates"
    if step.phase == "edges" and step.clock == "physics":
        return f"edge {step.target}"
    if step.clock != "physics":  # the passes of the other clocks: the network and synapses, a slow exchange
        return "network"
    return step.phase


def profile(sim, n_ticks: int = 100) -> dict:
    """Run ``n_ticks`` ticks of ``sim`` timing each part; return seconds per tick by part.

    Keys: ``network`` (the passes of every clock but physics), ``updates``
    (both stages), ``neighbours``, ``zero``, one key per physics edge set
    (``edge <key>``), ``hooks``, ``guards``, ``total`` (the wall time of the
    same ticks, timers included: about 0.1 us per callable) and ``python``
    (``total`` minus the sum of the parts: interpreter and dispatch overhead
    between the parts).  The ticks are :meth:`pnd.solver.runner.Runner.tick`
    itself (adaptive sub-steps and guards included), with every callable of
    the plan wrapped in a timer.
    """
    clock = time.perf_counter
    parts: dict[str, float] = {"network": 0.0, "updates": 0.0, "neighbours": 0.0, "zero": 0.0, "hooks": 0.0,
                               "guards": 0.0}
    for ce in sim.edges:
        parts[f"edge {ce.es.key}"] = 0.0

    def timed(name, fn):
        def call(*a):
            t0 = clock()
            out = fn(*a)
            parts[name] += clock() - t0
            return out
        return call

    runner = Runner(sim, sim._plan, wrap=lambda step, c: timed(_part(step), c))
    # adaptive mode: the sub-step counts the run has bound so far are bound again (timed), on demand
    runner.check = timed("guards", lambda gd, s: gd.check(s))
    hooks = sim.hooks
    sim.hooks = [Hook(timed("hooks", h.fn), h.every, h.at, h.name) for h in hooks]
    start = clock()
    try:
        for _ in range(n_ticks):
            runner.tick()
    finally:
        sim.hooks = hooks
    total = clock() - start
    out = {k: v / n_ticks for k, v in parts.items()}
    out["total"] = total / n_ticks
    out["python"] = max(0.0, out["total"] - sum(v for k, v in out.items() if k != "total"))
    return out


def memory_bytes(sim) -> int:
    """Bytes held by the scene's fields, neighbour lists and bond lists."""
    total = 0
    for ns in sim.graph.nodes.values():
        total += sum(a.nbytes for a in ns.fields.values())
    seen = set()  # a list of one set with itself keeps one copy of the build positions for both ends
    for nl in sim.nlists.values():
        for a in (nl.offsets, nl.indices, nl.plain, getattr(nl, "_x_dst0", None), getattr(nl, "_x_src0", None)):
            if isinstance(a, np.ndarray) and id(a) not in seen:
                seen.add(id(a))
                total += a.nbytes
    for ce in sim.edges:
        for dr in ce.directions:
            for a in (dr.offsets, dr.indices) + tuple(dr.ef):
                if isinstance(a, np.ndarray):
                    total += a.nbytes
    return total
