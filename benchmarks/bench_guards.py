"""Cost of the run-time guards at their default interval (issue: <= 5 % of the tick).

Timing two whole runs with and without guards drowns a sub-per-cent cost in
machine noise, so this times one guard check and one tick directly and
reports ``check / (interval x tick)``.
"""
from __future__ import annotations

from timing import median_time


def _row(label, sim):
    sim.run(5)
    every = sim.guards.every
    t_tick = median_time(lambda: sim.run(50), repeat=5) / 50
    t_check = median_time(lambda: sim.guards.check(sim), repeat=7, number=5)
    n = sum(ns.n for ns in sim.graph.nodes.values() if "x" in ns.fields)
    return {"scene": f"guards: {label}", "code": "pnd", "threads": 1, "n_particles": n, "neighbours": None,
            "particle_steps_per_s": None, "us_per_tick": t_tick * 1e6, "us_per_check": t_check * 1e6,
            "guard_interval_ticks": every, "guard_overhead_fraction": t_check / (every * t_tick)}


def bench(threads):
    if threads > 1:
        return []
    import bench_sph
    import scenes

    rows = [_row("SPH box 15k", bench_sph.box(25, parallel=False)), _row("membrane 1000", scenes.membrane(parallel=False)),
            _row("100-particle scene", scenes.small_scene())]
    for r in rows:
        print(f"{r['scene']}: check {r['us_per_check']:.1f} us, tick {r['us_per_tick']:.1f} us, overhead "
              f"{100 * r['guard_overhead_fraction']:.2f} % at one check every {r['guard_interval_ticks']} ticks")
    return rows


CASES = {"guards": bench}
