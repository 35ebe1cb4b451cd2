"""The flagship tube's LAMMPS subset, pnd and LAMMPS interleaved: ratios that survive a noisy machine.

    python benchmarks/tube_vs_lammps.py laptop     # 5 pairs of (pnd 1 thread, LAMMPS 1 rank, LAMMPS 2 ranks)
    python benchmarks/tube_vs_lammps.py paper --repeats 3

``run.py --lammps`` times every pnd scene first and LAMMPS afterwards; on a VM whose speed changes
over a minute that skews the ratio.  Here each repeat runs both codes back to back from the same
start state (``bench_tube.lammps_deck`` / ``bench_tube._build``), and the median of the per-pair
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
    ap.add_argument("preset", nargs="?", default="laptop", choices=("tiny", "laptop", "paper"))
    ap.add_argument("--repeats", type=int, default=5, help="pairs of runs")
    a = ap.parse_args(argv)
    exe = lrun.find_lammps()
    if exe is None:
        sys.exit("no LAMMPS found (benchmarks/lammps/README.md)")
    steps = bench_tube.TUBE_STEPS
    deck = bench_tube.lammps_deck(a.preset, steps=steps)
    scene = bench_tube._build(a.preset, True)
    sim, start = scene.sim, scene.capture()
    from timing import set_threads

    def pnd_run(threads):
        set_threads(threads)  # sets of PARALLEL_THRESHOLD nodes and more use them
        scene.restore(start)
        t0 = time.perf_counter()
        sim.run(steps)
        return (time.perf_counter() - t0) / steps * 1e6

    pnd_run(1), pnd_run(2)  # compile both paths
    us = {("pnd", 1): [], ("pnd", 2): [], ("lammps", 1): [], ("lammps", 2): []}
    for _ in range(a.repeats):
        for n in (1, 2):
            us["pnd", n].append(pnd_run(n))
            r = lrun.run_lammps(deck, ranks=n, exe=exe, timeout=600)
            us["lammps", n].append(r["seconds"] / r["steps"] * 1e6)
    med = statistics.median
    print(f"tube {a.preset} (LAMMPS subset), {steps} ticks from the same start, {a.repeats} pairs, us/tick:")
    for n in (1, 2):
        p, q = us["pnd", n], us["lammps", n]
        ratio = [b / x for x, b in zip(p, q)]
        print(f"  {n} thread(s)/rank(s): pnd {med(p):.0f} {[round(x) for x in p]}, LAMMPS {med(q):.0f} "
              f"{[round(x) for x in q]}; pnd / LAMMPS {med(ratio):.2f} ({min(ratio):.2f}-{max(ratio):.2f})")


if __name__ == "__main__":
    main()
