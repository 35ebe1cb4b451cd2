"""Where a tick of a tube's LAMMPS subset goes in pnd: ``python benchmarks/profile_subset.py [paper|laptop|tiny]``.

The scene of ``benchmarks/bench_tube.py`` (``tube_<preset>_lmp``: the terms LAMMPS has no style for switched
off, from the same start state as the LAMMPS deck), on one thread: the per-part split of
:func:`pnd.solver.profile.profile` over ``--repeats`` runs of ``--ticks`` ticks from the start state (µs per
tick, one column per run), then per neighbour list its builds over those ticks and the cost of one build and
of one tightening pass at the positions reached (medians of 7).  Run it on a quiet machine.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def _median_ms(fn, repeats=7):
    import numpy as np

    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("preset", nargs="?", default="paper", choices=("paper", "laptop", "tiny"))
    ap.add_argument("--ticks", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)

    import bench_tube
    from pnd.solver.profile import profile

    sc = bench_tube._build(args.preset, True)
    sim = sc.sim
    start = sc.capture()
    sim.run(20)  # compile and warm up
    builds0 = {k: nl.n_builds for k, nl in sim.nlists.items()}
    runs = []
    for _ in range(args.repeats):
        sc.restore(start)
        runs.append(profile(sim, args.ticks))
    ticks = args.repeats * args.ticks
    print(f"tube {args.preset} (LAMMPS subset), one thread, {args.repeats} x {args.ticks} ticks, µs per tick:")
    for part in runs[0]:
        print(f"  {part:48s}" + "".join(f"{1e6 * r[part]:9.0f}" for r in runs))
    g, box = sim.graph, sim.graph.box
    print("neighbour lists (builds over those ticks, the restores' rebuilds included; one build, one tightening):")
    for key, nl in sim.nlists.items():
        xd, xs = g.nodes[key[1]].fields["x"], g.nodes[key[0]].fields["x"]
        n = nl.n_builds - builds0[key]
        b = _median_ms(lambda: nl.update(xd, xs, box.lo, box.length, box.periodic_mask, force=True))
        t = _median_ms(lambda: nl.tighten(xd, xs, box.length, box.periodic_mask))
        entries = nl.verlet_indices.size if nl.verlet_indices is not None else nl.indices.size
        print(f"  {str(key):40s} {type(nl).__name__:15s} {n:5d} builds (every {ticks / max(n, 1):.1f} ticks), "
              f"{b:7.2f} ms per build, {t:6.2f} ms per tightening, {entries} entries")


if __name__ == "__main__":
    main()
