"""Speed with other busy processes beside pnd, and the time a new process needs to build a scene.

    python benchmarks/bench_load.py                 # box 15k, tube laptop, tube paper; 0, 1, 2 busy processes
    python benchmarks/bench_load.py --scenes box15k --repeats 3
    python benchmarks/bench_load.py --build         # cold and cached builds only

Loaded runs: each repeat times the same scene at one thread, at numba's two and at the default
(``threads="auto"``, :mod:`pnd.solver.governor`), back to back in one minute, with ``n`` processes
running ``while True: pass`` (started and stopped here).  The governor is reset before every
default run, so its probing is part of the time.  Medians over the repeats, and the ratio of the
default's time to one thread's (the issue's target: at most 1.25 under load).

Builds: a fresh process builds the scene and runs its first tick, once with an empty kernel cache
(``build_s``) and once more with the cache the first left (``build_cached_s``).  Both are the time
from the call that builds the scene to the end of its first tick; the process's imports (numba,
pnd, torch) are timed apart (``import_s``).
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent)]

SCENES = ("box15k", "laptop", "paper")
LABELS = {"box15k": "SPH box 15k (continuity)", "laptop": "tube laptop", "paper": "tube paper", "tiny": "tube tiny"}


def build(name: str):
    """The scene ``name`` as a ready Simulation (what the timed runs and the build timer both use)."""
    if name.startswith("box"):
        import bench_sph

        return bench_sph.box(bench_sph.SIZES[name[3:]], "continuity")
    from pnd.scenes import peristalsis

    scene = peristalsis.build(name, seed=0, settle=False)
    scene.sim.graph["membrane"]["gate"][:] = (scene.section == 0).astype(float)
    return scene.sim


@contextlib.contextmanager
def busy(n: int):
    """``n`` CPU-bound processes for the duration of the block."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]
    try:
        if procs:
            time.sleep(1.0)  # let the scheduler see them
        yield
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait()


def _seconds(sim, mode, ticks: int) -> float:
    sim.threads = mode
    if mode == "auto":
        sim._governor = None  # its learning is part of the time
    t0 = time.perf_counter()
    sim.run(ticks)
    return time.perf_counter() - t0


def loaded_rows(name: str, loads=(0, 1, 2), repeats: int = 5, seconds: float = 2.0) -> list[dict]:
    """Rows ``threads`` 1, 2 and ``"auto"`` per load, from interleaved repeats (see the module docstring)."""
    import numba

    sim = build(name)
    n = sum(ns.n for ns in sim.graph.nodes.values() if "x" in ns.fields)
    for mode in (1, 2, "auto"):
        _seconds(sim, mode, 3)  # compile both variants
    per = _seconds(sim, 1, 20) / 20
    ticks = max(20, int(seconds / per))
    rows = []
    for load in loads:
        us = {1: [], 2: [], "auto": []}
        with busy(load):
            for _ in range(repeats):
                for mode in us:
                    us[mode].append(_seconds(sim, mode, ticks) / ticks * 1e6)
        med = {m: statistics.median(v) for m, v in us.items()}
        for mode, v in us.items():
            rows.append({
                "scene": LABELS[name], "code": "pnd", "threads": mode, "n_particles": n,
                "neighbours": None, "particle_steps_per_s": n / med[mode] * 1e6, "us_per_tick": med[mode],
                "us_per_tick_repeats": [round(x, 1) for x in v], "load": load, "ticks": ticks,
                "ratio_over_one_thread": med[mode] / med[1], "numba_threads": numba.config.NUMBA_NUM_THREADS,
            })
        print(f"{LABELS[name]:<26} load {load}: us/tick 1 thread {med[1]:.0f}, 2 threads {med[2]:.0f}, "
              f"default {med['auto']:.0f}  (default / 1 thread {med['auto'] / med[1]:.2f}, "
              f"2 / 1 {med[2] / med[1]:.2f})", flush=True)
    return rows


_CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
sys.path[:0] = [{here!r}, {root!r}]
import numba, pnd, bench_load, bench_sph, scenes
try:
    import torch  # the tubes' network: an import, timed apart from the build
except ImportError:
    pass
t1 = time.perf_counter()
sim = eval({expr!r})
sim.run(1)
t2 = time.perf_counter()
print(json.dumps({{"import_s": t1 - t0, "build_s": t2 - t1}}))
"""


def build_times(name: str, cache_dir: str | None = None) -> dict:
    """``build_s`` (empty cache) and ``build_cached_s`` (the cache the first build left), each in a
    fresh process; ``name`` is a scene of :func:`build` or an expression giving a Simulation."""
    own = cache_dir is None
    cache_dir = cache_dir or tempfile.mkdtemp(prefix="pnd-kernels-")
    env = dict(os.environ, PND_CACHE_DIR=cache_dir, PND_QUIET="1")
    expr = name if "(" in name else f"bench_load.build({name!r})"
    code = _CHILD.format(here=str(HERE), root=str(HERE.parent), expr=expr)
    out = []
    for _ in range(2):
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        out.append(json.loads(r.stdout.strip().splitlines()[-1]))
    if own:
        import shutil

        shutil.rmtree(cache_dir, ignore_errors=True)
    res = {"build_s": round(out[0]["build_s"], 2), "build_cached_s": round(out[1]["build_s"], 2),
           "import_s": round(out[1]["import_s"], 2)}
    print(f"{LABELS.get(name, name)[:40]:<26} build: cold {res['build_s']:.1f} s, cached {res['build_cached_s']:.2f} s "
          f"(imports {res['import_s']:.2f} s)", flush=True)
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", default=list(SCENES), choices=sorted(LABELS) + ["box60k"])
    ap.add_argument("--loads", nargs="*", type=int, default=[0, 1, 2])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=2.0, help="wall time of one timed run (s)")
    ap.add_argument("--build", action="store_true", help="only the cold and cached builds")
    ap.add_argument("--out", default=None, help="write the rows as JSON here")
    a = ap.parse_args(argv)
    rows = []
    for name in a.scenes:
        b = build_times(name)
        if not a.build:
            for r in loaded_rows(name, a.loads, a.repeats, a.seconds):
                rows.append({**r, **b})
        else:
            rows.append({"scene": LABELS[name], "code": "pnd", **b})
    if a.out:
        Path(a.out).write_text(json.dumps(rows, indent=1))
        print(f"wrote {a.out}")
    return rows


if __name__ == "__main__":
    main()
