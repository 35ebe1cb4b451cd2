"""Does the default thread count (``threads="auto"``) reach two threads on an idle machine?

``python benchmarks/governor_idle.py [box15k|laptop|paper]``: the scene of ``bench_load``, then five rounds of
2 s runs at one thread, two threads and the default (the governor reset before each default run, so its start
and first probes are in the time), printing µs per tick and the governor's state after each default run.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def main(argv=None) -> None:
    import bench_load

    argv = sys.argv[1:] if argv is None else argv
    sim = bench_load.build(argv[0] if argv else "box15k")
    for mode in (1, 2, "auto"):  # compile every variant
        sim.threads = mode
        sim.run(3)
    sim.threads = 1
    t0 = time.perf_counter()
    sim.run(20)
    ticks = int(2.0 / ((time.perf_counter() - t0) / 20))
    for r in range(5):
        for mode in (1, 2, "auto"):
            sim.threads = mode
            if mode == "auto":
                sim._governor = None
            t0 = time.perf_counter()
            sim.run(ticks)
            dt = time.perf_counter() - t0
            print(r, mode, f"{dt / ticks * 1e6:.0f} us/tick", sim._governor if mode == "auto" else "", flush=True)


if __name__ == "__main__":
    main()
