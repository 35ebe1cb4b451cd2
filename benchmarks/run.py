"""pnd benchmarks: one command, a table on stdout and benchmarks/latest.json.

    python benchmarks/run.py            # every scene
    python benchmarks/run.py --quick    # the 15k SPH box and the tiny/laptop tubes (< 2 min)
    python benchmarks/run.py --only lattice network
    python benchmarks/run.py --lammps --load  # + LAMMPS side by side, + 1 and 2 busy processes beside pnd

Each row: scene, code (pnd or lammps), threads, n_particles, neighbours (mean
per particle), particle_steps_per_s, us_per_tick, bytes_per_particle, and the
time split of a tick, ``load`` (busy processes beside pnd: 0 in the fixed-thread rows),
``build_s`` and ``build_cached_s`` (a fresh process building the scene and running its first
tick with an empty kernel cache, and again with the cache the first left; ``bench_load.py``).
``--load`` adds, for the 15k box and the laptop and paper tubes, rows at one thread, two and the
default (``threads="auto"``) with 0, 1 and 2 busy processes (``threads`` is then ``"auto"`` in
the default's rows).  Medians of repeated samples, measured in one run; compare ratios, not
absolute numbers, across runs on noisy machines.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_load  # noqa: E402
import scenes  # noqa: E402
from timing import median_time, set_threads  # noqa: E402


def machine():
    cpu = platform.processor() or ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform()}


def time_sim(scene, sim, threads, ticks, n_particles=None, extra=None):
    from pnd.solver.profile import memory_bytes, profile

    sim.threads = threads  # a fixed count: the row measures it (the default adapts, see --load)
    sim.run(3)  # compile and settle
    t = median_time(lambda: sim.run(ticks), repeat=5)
    per_tick = t / ticks
    n = n_particles if n_particles is not None else sum(ns.n for ns in sim.graph.nodes.values() if "x" in ns.fields)
    neigh = 0.0
    if sim.nlists:
        # list entries per particle, a half list's pairs counted at both ends (as a full list holds them)
        # (the build: every pair within cutoff + skin, not the entries a tick's loops walk, see neighbours.TIGHTEN)
        tot = sum(nl.verlet_indices.size * (2 if nl.half else 1) for nl in sim.nlists.values()
                  if nl.verlet_indices is not None)
        neigh = tot / max(1, n)
    split = profile(sim, max(5, ticks // 2))
    row = {
        "scene": scene, "code": "pnd", "threads": threads, "n_particles": n, "neighbours": round(neigh, 2),
        "particle_steps_per_s": n / per_tick if n else None, "ticks_per_s": 1.0 / per_tick,
        "us_per_tick": per_tick * 1e6, "bytes_per_particle": memory_bytes(sim) / max(1, n),
        "split_us": {k: round(v * 1e6, 2) for k, v in split.items()}, "load": 0,
    }
    if extra:
        row.update(extra)
    return row


def bench_lattice(threads):
    sim = scenes.bonded_lattice(parallel=threads > 1)
    return [time_sim("bonded lattice 1e5", sim, threads, ticks=20)]


def bench_membrane(threads):
    sim = scenes.membrane(parallel=threads > 1)
    return [time_sim("membrane 1000 duals", sim, threads, ticks=500)]


def bench_network(threads):
    sim = scenes.network_alone()
    return [time_sim("network 10-50-50-10", sim, threads, ticks=500, n_particles=0)]


def bench_small(threads):
    if threads > 1:
        return []
    sim = scenes.small_scene()
    return [time_sim("100-particle scene", sim, threads, ticks=2000)]


#: what a fresh process builds to time a case's build (``bench_load.build_times``): an expression
#: evaluated with ``scenes``, ``bench_sph`` and ``bench_load`` imported.  The box's other sizes build
#: the same kernels as 15k (their rows leave the build out: a cold build costs tens of seconds each)
BUILD = {
    "membrane": "scenes.membrane()", "small": "scenes.small_scene()",
    "sph15k": "bench_sph.box(bench_sph.SIZES['15k'], 'continuity')",
    **{f"tube_{p}": f"bench_load.build({p!r})" for p in ("tiny", "laptop", "paper")},
}

CASES = {"lattice": bench_lattice, "membrane": bench_membrane, "network": bench_network, "small": bench_small}
QUICK = ["sph15k", "tube_tiny", "tube_laptop"]


def register_optional():
    """Scenes that need the SPH and flagship modules register themselves if present."""
    try:
        import bench_sph  # noqa: F401

        CASES.update(bench_sph.CASES)
    except ImportError:
        pass
    try:
        import bench_tube  # noqa: F401

        CASES.update(bench_tube.CASES)
    except ImportError:
        pass
    import bench_guards

    CASES.update(bench_guards.CASES)


def print_table(rows):
    hdr = f"{'scene':<34} {'code':<6} {'thr':>3} {'particles':>9} {'neigh':>6} {'p-steps/s':>11} {'us/tick':>10} {'B/part':>7}"
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        if r.get("particle_steps_per_s") is None and r["code"] != "pnd":
            continue  # a check row, printed by its producer
        ps = r.get("particle_steps_per_s")
        nb = r.get("neighbours")
        us = r.get("us_per_tick")
        bp = r.get("bytes_per_particle")
        ratio = f"  pnd/LAMMPS {r['ratio_pnd_over_lammps']:.2f}" if "ratio_pnd_over_lammps" in r and r["code"] == "lammps" else ""
        print(f"{r['scene']:<34} {r['code']:<6} {r['threads']:>3} {r['n_particles']:>9} {(f'{nb:.1f}' if nb else '-'):>6} "
              f"{(f'{ps:.3g}' if ps else '-'):>11} {(f'{us:.1f}' if us else '-'):>10} {(f'{bp:.0f}' if bp else '-'):>7}{ratio}")
        if "split_us" in r:
            parts = ", ".join(f"{k} {v:g}" for k, v in r["split_us"].items() if v >= 0.05 and k != "total")
            print(f"{'':<34} split (us/tick): {parts}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="only the 15k SPH box and the tiny/laptop tubes")
    ap.add_argument("--only", nargs="*", default=None, help="case names to run")
    ap.add_argument("--threads", nargs="*", type=int, default=[1, 2], help="thread counts (default 1 2)")
    ap.add_argument("--lammps", action="store_true", help="also run LAMMPS side by side (needs the lammps package)")
    ap.add_argument("--out", default=str(HERE / "latest.json"), help="where to write the rows (default benchmarks/latest.json)")
    ap.add_argument("--load", action="store_true", help="also time the default against fixed threads with 1 and 2 busy processes")
    ap.add_argument("--no-build", action="store_true", help="skip the cold and cached build timings (fresh processes)")
    args = ap.parse_args(argv)
    register_optional()
    names = args.only or (QUICK if args.quick else list(CASES))
    unknown = [n for n in names if n not in CASES]
    if unknown:
        ap.error(f"unknown cases {unknown}; available: {sorted(CASES)}")
    rows = []
    t0 = time.time()
    for name in names:
        builds = {} if args.no_build or name not in BUILD else bench_load.build_times(BUILD[name])
        for th in args.threads:
            got = set_threads(th)
            for r in CASES[name](got):
                r.update(builds)
                rows.append(r)
                print_table([r])
                sys.stdout.flush()
    if args.load:
        set_threads(max(args.threads))
        for scene in bench_load.SCENES:
            rows += bench_load.loaded_rows(scene)
    if args.lammps:
        try:
            import bench_lammps

            rows += bench_lammps.run(names, args.threads, rows)
        except ImportError as exc:
            print(f"LAMMPS comparison skipped: {exc}")
    print()
    print_table(rows)
    doc = {"machine": machine(), "date": time.strftime("%Y-%m-%d %H:%M"), "wall_s": round(time.time() - t0, 1), "rows": rows}
    Path(args.out).write_text(json.dumps(doc, indent=1))
    print(f"\nwrote {args.out} ({len(rows)} rows, {doc['wall_s']} s)")


if __name__ == "__main__":
    main()
