"""pnd and LAMMPS interleaved on one scene: ratios that survive a machine whose speed changes.

    python benchmarks/interleaved.py laptop          # the tube's LAMMPS subset, 5 pairs at 1 and at 2 threads/ranks
    python benchmarks/interleaved.py paper --repeats 3
    python benchmarks/interleaved.py box15k          # the periodic SPH box, continuity (also box60k)

``run.py --lammps`` times every pnd scene first and LAMMPS afterwards; on a VM whose speed changes
over a minute that skews the ratio.  Here each repeat runs both codes back to back (the tube from the
same start state: ``bench_tube.lammps_deck`` / ``bench_tube._build``), and the median of the per-pair
ratios is printed.  Needs LAMMPS (``benchmarks/lammps/README.md``).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent)]

import bench_tube  # noqa: E402

from benchmarks.lammps import run as lrun  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene", nargs="?", default="laptop", choices=("tiny", "laptop", "paper", "box15k", "box60k"))
    ap.add_argument("--repeats", type=int, default=5, help="pairs of runs")
    a = ap.parse_args(argv)
    exe = lrun.find_lammps()
    if exe is None:
        sys.exit("no LAMMPS found (benchmarks/lammps/README.md)")
    if a.scene.startswith("box"):
        import bench_sph

        from benchmarks.lammps import decks

        size = a.scene[3:]
        n = bench_sph.SIZES[size]
        steps = max(5, int(2e6 / n ** 3))
        deck = decks.sph_box(size, density="continuity", steps=steps)
        sims = {t: bench_sph.box(n, "continuity", parallel=t > 1) for t in (1, 2)}
        for t, sim in sims.items():
            sim.threads = t  # fixed counts: the comparison is at 1 and at 2 threads

        def seconds(t):  # the box sits at rest on its lattice: no restore needed
            t0 = time.perf_counter()
            sims[t].run(steps)
            return time.perf_counter() - t0
    else:
        steps = bench_tube.TUBE_STEPS
        deck = bench_tube.lammps_deck(a.scene, steps=steps)
        scene = bench_tube._build(a.scene, True)
        start = scene.capture()

        def seconds(t):
            return bench_tube.seconds_from(scene, start, steps)
    from timing import set_threads

    def pnd_run(threads):
        set_threads(threads)  # the tube: sets of PARALLEL_THRESHOLD nodes and more use them
        if not a.scene.startswith("box"):
            scene.sim.threads = threads
        return seconds(threads) / steps * 1e6

    pnd_run(1), pnd_run(2)  # compile both paths
    us = {("pnd", 1): [], ("pnd", 2): [], ("lammps", 1): [], ("lammps", 2): []}
    for _ in range(a.repeats):
        for k in (1, 2):
            us["pnd", k].append(pnd_run(k))
            r = lrun.run_lammps(deck, ranks=k, exe=exe, timeout=600)
            us["lammps", k].append(r["seconds"] / r["steps"] * 1e6)
    med = statistics.median
    label = f"SPH box {a.scene[3:]} (continuity)" if a.scene.startswith("box") else f"tube {a.scene} (LAMMPS subset)"
    print(f"{label}, {steps} ticks, {a.repeats} pairs, us/tick:")
    for k in (1, 2):
        p, q = us["pnd", k], us["lammps", k]
        ratio = [b / x for x, b in zip(p, q)]
        print(f"  {k} thread(s)/rank(s): pnd {med(p):.0f} {[round(x) for x in p]}, LAMMPS {med(q):.0f} "
              f"{[round(x) for x in q]}; pnd / LAMMPS {med(ratio):.2f} ({min(ratio):.2f}-{max(ratio):.2f})")


if __name__ == "__main__":
    main()
