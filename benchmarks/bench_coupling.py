"""Per-tick cost of the paper tube's fluid-membrane coupling: each edge set's time, for each wall model.

    python benchmarks/bench_coupling.py                       # paper preset, 200 ticks, one thread
    NUMBA_NUM_THREADS=2 python benchmarks/bench_coupling.py --ticks 400

Builds the ``paper`` tube (no settle) with each coupling of :data:`COUPLINGS`, contracts one section, runs 50
ticks, then profiles ``--ticks`` ticks with :func:`pnd.solver.profile.profile` and prints ms per tick for every
edge set over 0.05 ms, the neighbour search and the total, and writes them to ``--out`` (JSON).  The machine
may be shared: compare the couplings of one invocation, not figures of different runs.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

COUPLINGS = {
    "axis + SolidViscosity (the paper preset)": {},
    "hoop + surface friction": {"contraction": "hoop", "wall_viscosity": False, "surface_friction": True},
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ticks", type=int, default=200)
    ap.add_argument("--out", default="benchmarks/out/coupling_profile.json")
    a = ap.parse_args(argv)
    os.environ.setdefault("PND_QUIET", "1")
    import numba

    from pnd.scenes.peristalsis.scene import build
    from pnd.solver.profile import profile

    res = {"threads": numba.get_num_threads(), "ticks": a.ticks, "ms_per_tick": {}}
    for name, ov in COUPLINGS.items():
        sc = build("paper", settle=False, **ov)
        sc.apply(3)
        sc.sim.run(50)
        pr = profile(sc.sim, a.ticks)
        parts = {k.replace("edge ", ""): round(v * 1e3, 3) for k, v in pr.items()
                 if isinstance(v, float) and (v * 1e3 >= 0.05 or k in ("total", "neighbours"))}
        res["ms_per_tick"][name] = parts
        print(f"{name}  ({res['threads']} thread(s))")
        for k, v in parts.items():
            print(f"  {v:7.2f} ms  {k}")
    os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    print("wrote", a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
