#!/usr/bin/env python
"""Pair loops over the entries within the cutoff against the whole neighbour-list build (``Simulation(tighten=...)``).

    python benchmarks/bench_tighten.py            # the SPH box 15k at rest, the paper tube at rest and after 2 s of contraction

Both variants of each scene are built in this process and timed in turns (median of 5 batches; one thread:
``NUMBA_NUM_THREADS=1`` is set before numba loads), with the per-pass profile of each
(``pnd.solver.profile``).  The tube is contracted (section 0 for 1 s, then at rest for 1 s: the fluid has moved
off its settled places) in both variants alike, and the run checks that they stay bit for bit equal.
Writes ``benchmarks/out/tighten.json``.
"""
from __future__ import annotations

import json
import os
import statistics
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


def _time(sim, ticks, repeat=5):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        sim.run(ticks)
        out.append((time.perf_counter() - t) / ticks * 1e6)
    return out


def _split(sim, ticks):
    from pnd.solver.profile import profile

    return {k: round(v * 1e6, 1) for k, v in profile(sim, ticks).items() if v > 2e-5}


def box():
    import bench_sph

    sims = {}
    for tight in (False, True):
        sims[tight] = bench_sph.box(bench_sph.SIZES["15k"], "continuity", parallel=False)
        for nl in sims[tight].nlists.values():
            nl.tight = tight
        sims[tight].refresh()
        sims[tight].threads = 1
        sims[tight].run(3)
    us = {False: [], True: []}
    for _ in range(5):
        for tight, sim in sims.items():
            us[tight] += _time(sim, 100, repeat=1)
    return {("tight" if t else "loose"): {"us_per_tick": statistics.median(v), "samples": v, "split_us": _split(sims[t], 50)}
            for t, v in us.items()}


def tube():
    import numpy as np

    from pnd.scenes import peristalsis

    scenes = {}
    for tight in (False, True):
        sc = peristalsis.build("paper", seed=0)
        for nl in sc.sim.nlists.values():
            nl.tight = tight
        sc.sim.refresh()
        sc.sim.threads = 1
        scenes[tight] = sc
    out = {}
    for stage in ("rest", "moved"):
        if stage == "moved":
            for sc in scenes.values():
                mem = sc.sim.graph["membrane"]
                mem["gate"][:] = (sc.section == 0).astype(float)
                sc.sim.run(1000)
                mem["gate"][:] = 0.0
                sc.sim.run(1000)
            a, b = (scenes[t].sim.graph["fluid"]["x"] for t in (False, True))
            if not np.array_equal(a, b):
                raise SystemExit("bench_tighten: the two variants of the tube parted (they must be bit for bit equal)")
        us = {False: [], True: []}
        for _ in range(5):
            for tight, sc in scenes.items():
                start = sc.capture()
                us[tight] += _time(sc.sim, 20, repeat=1)
                sc.restore(start)
        out[stage] = {("tight" if t else "loose"): {"us_per_tick": statistics.median(v), "samples": v,
                                                     "split_us": _split(scenes[t].sim, 20)} for t, v in us.items()}
    return out


def main() -> int:
    load = os.getloadavg()[0]
    res = {"date": time.strftime("%Y-%m-%d %H:%M"), "load_at_start": load, "box_15k": box(), "tube_paper": tube()}
    print(f"bench_tighten (one thread, load {load:.2f} at start): us per tick, loops over the build -> within the cutoff")
    rows = [("SPH box 15k at rest", res["box_15k"])] + [(f"paper tube, {k}", v) for k, v in res["tube_paper"].items()]
    for name, r in rows:
        lo, ti = r["loose"]["us_per_tick"], r["tight"]["us_per_tick"]
        print(f"  {name:<28s} {lo:8.0f} -> {ti:8.0f}   ({lo / ti:.2f}x)")
    out = os.path.join(HERE, "out", "tighten.json")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        json.dump(res, f, indent=1)
    print(f"wrote {os.path.relpath(out, os.path.dirname(HERE))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
