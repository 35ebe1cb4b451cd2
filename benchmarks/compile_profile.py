"""Where a first build's time goes: numba's compile events per kernel, in a fresh process on an empty cache.

    python benchmarks/compile_profile.py                    # box15k, laptop and paper
    python benchmarks/compile_profile.py --scenes box15k --top 15

Each scene is built in a child process whose ``PND_CACHE_DIR`` is a new empty folder, so every kernel
compiles.  The child records numba's ``numba:compile`` events; a kernel's time includes the kernels it
calls that compile inside it (a threaded Newton loop's ``loop`` holds its ``blocks`` and its ``red``), so
the rows are summed per kernel name and nested rows are not subtracted.  Printed per scene: the wall time
of the build and of the first tick, then the kernels by their summed compile time, with how often each
name compiled and whether it is a threaded (``parallel=True``) kernel.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent

_CHILD = r"""
import json, sys, time
sys.path[:0] = [{here!r}, {root!r}]
import numba, pnd, bench_load, scenes
from numba.core import event
rec = event.RecordingListener()
event.register("numba:compile", rec)
t0 = time.perf_counter()
sim = eval({expr!r})
t1 = time.perf_counter()
sim.run(1)
t2 = time.perf_counter()
starts, rows = {{}}, []
for ts, ev in rec.buffer:
    key = (id(ev.data["dispatcher"]), str(ev.data["args"]))
    if ev.is_start:
        starts[key] = ts
    else:
        d = ev.data["dispatcher"]
        rows.append([ts - starts.pop(key), d.py_func.__module__ + "." + d.py_func.__qualname__,
                     bool(d.targetoptions.get("parallel", False))])
print(json.dumps({{"build_s": t1 - t0, "first_tick_s": t2 - t1, "rows": rows}}))
"""


def profile(scene: str) -> dict:
    """Compile events of one cold build of ``scene`` in a fresh process: a name of ``bench_load.build``, or an
    expression giving a Simulation (``"scenes.small_scene(100)"``, with ``scenes`` and ``bench_load`` imported)."""
    with tempfile.TemporaryDirectory(prefix="pnd-kernels-") as cache:
        env = dict(os.environ, PND_CACHE_DIR=cache, PND_QUIET="1")
        expr = scene if "(" in scene else f"bench_load.build({scene!r})"
        code = _CHILD.format(here=str(HERE), root=str(HERE.parent), expr=expr)
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def summarise(res: dict, top: int) -> list[str]:
    per: dict[tuple[str, bool], list[float]] = {}
    for s, name, par in res["rows"]:
        per.setdefault((name, par), []).append(s)
    lines = [f"build {res['build_s']:.1f} s + first tick {res['first_tick_s']:.1f} s; "
             f"{len(res['rows'])} compilations"]
    lines.append(f"{'s (summed)':>10}  {'n':>3}  {'threaded':<8}  kernel")
    for (name, par), ts in sorted(per.items(), key=lambda kv: -sum(kv[1]))[:top]:
        lines.append(f"{sum(ts):10.2f}  {len(ts):3d}  {str(par):<8}  {name}")
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", default=["box15k", "laptop", "paper"])
    ap.add_argument("--top", type=int, default=12, help="kernels printed per scene")
    a = ap.parse_args(argv)
    for scene in a.scenes:
        print(f"== {scene}", flush=True)
        for line in summarise(profile(scene), a.top):
            print(line, flush=True)


if __name__ == "__main__":
    main()
