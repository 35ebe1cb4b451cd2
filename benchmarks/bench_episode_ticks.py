#!/usr/bin/env python
"""What a tick of a training episode costs: a tube at rest against one that contracts, alone and side by side.

    python benchmarks/bench_episode_ticks.py                        # paper preset, 4 actions, 1 and 2 processes
    python benchmarks/bench_episode_ticks.py --preset laptop --actions 6 --side-by-side 1,2,3
    python benchmarks/bench_episode_ticks.py --set c0=2 --set dt=0.0005 --skin 0.1

Each process (``NUMBA_NUM_THREADS=1``, as a training worker runs) builds the preset, then

* runs ``--actions`` uniformly random single-section contractions from the rest state
  (``numpy.random.default_rng(--seed)``: the same sequence in every process), timing every action;
* runs as many ticks of the tube at rest (no section contracted), timed the same way.

With ``--side-by-side N`` it starts N such processes at once; the table gives, per N, the median
over the processes of the milliseconds per tick of every action, and the ratio of the contracting
ticks to the resting ones.  Its questions: does a second worker slow the first (memory bandwidth,
a shared cache), and how much dearer is an episode's tick than the rest-state tick that
``examples/peristalsis.py info`` and ``benchmarks/bench_coupling.py`` time.  The pair loops walk the list
entries within the cutoff (``Simulation(tighten=True)``); ``--no-tighten`` lets them walk every entry of the
lists' builds (the lever's before, and what the presets do by default).  ``--skin`` sets the
neighbour-list skin (fraction of each cutoff, :class:`pnd.Simulation`'s ``skin``, default 0.2).
Writes ``benchmarks/out/episode_ticks[_<label>].json``.  One core per process: run it on an
otherwise idle machine (the header prints the load average), and compare ratios within one run.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def child(preset: str, actions: int, seed: int, sets: dict, skin: float | None, tighten: bool = True) -> dict:
    """One process's measurement (see the module docstring): ms per tick of every action, contracting and at rest."""
    import numpy as np

    import pnd.solver.simulation as S

    init = S.Simulation.__init__

    def with_options(self, *a, **k):
        if skin is not None:  # the presets build their Simulation with the default skin
            k.setdefault("skin", skin)
        k["tighten"] = tighten  # the lever on (default here) or off, whatever the preset says
        init(self, *a, **k)
    S.Simulation.__init__ = with_options
    from pnd.scenes.peristalsis import build
    from pnd.scenes.peristalsis.training import run_episode

    t0 = time.perf_counter()
    scene = build(preset, density_tolerance=1.0, actions=actions, **sets)
    build_s = time.perf_counter() - t0
    K = scene.preset.ticks_per_action
    seq = iter(int(a) for a in np.random.default_rng(seed).integers(0, scene.preset.n_sections, size=actions))
    stamps = []

    def policy(_obs, _q):
        stamps.append(time.perf_counter())
        return next(seq)
    rec, _ = run_episode(scene, policy, scene.rest)
    stamps.append(time.perf_counter())
    builds = {str(k): int(nl.n_builds) for k, nl in scene.sim.nlists.items()}
    scene.restore(scene.rest)
    rest = []
    for _ in range(actions):
        t = time.perf_counter()
        scene.sim.run(K)
        rest.append(time.perf_counter() - t)
    ms = [1e3 * (b - a) / K for a, b in zip(stamps[:-1], stamps[1:])]
    return {"build_s": build_s, "ms_per_tick_contracting": ms, "ms_per_tick_rest": [1e3 * r / K for r in rest],
            "list_builds_contracting": builds, "ticks_per_action": K,
            "dimensionless_reward": rec["dimensionless_reward"], "leaked": rec["leaked"]}


def side_by_side(n: int, argv: list[str]) -> list[dict]:
    env = dict(os.environ, NUMBA_NUM_THREADS="1", PND_QUIET="1")
    procs = [subprocess.Popen([sys.executable, __file__, "--child"] + argv, stdout=subprocess.PIPE, env=env, text=True)
             for _ in range(n)]
    out = []
    for p in procs:
        text, _ = p.communicate()
        if p.returncode != 0:
            raise SystemExit(f"bench_episode_ticks: a child process failed (exit {p.returncode})")
        out.append(json.loads(text.strip().splitlines()[-1]))
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="paper")
    ap.add_argument("--actions", type=int, default=4, help="actions (of dT each) per episode, also the resting run's length")
    ap.add_argument("--seed", type=int, default=0, help="seed of the random contractions")
    ap.add_argument("--side-by-side", default="1,2", help="comma-separated numbers of processes run at once")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a preset field (float), e.g. c0=2")
    ap.add_argument("--skin", type=float, default=None, help="neighbour-list skin, fraction of each cutoff (default 0.2)")
    ap.add_argument("--no-tighten", action="store_true",
                    help="pair loops over every list entry within cutoff + skin (pnd.solver.neighbours.TIGHTEN off)")
    ap.add_argument("--label", default="", help="suffix of the output file")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    sets = {k: float(v) for k, v in (s.split("=", 1) for s in a.set)}
    if a.child:
        print(json.dumps(child(a.preset, a.actions, a.seed, sets, a.skin, not a.no_tighten)), flush=True)
        return 0
    child_argv = [f"--preset={a.preset}", f"--actions={a.actions}", f"--seed={a.seed}"]
    child_argv += [f"--set={s}" for s in a.set] + ([f"--skin={a.skin}"] if a.skin is not None else [])
    child_argv += ["--no-tighten"] if a.no_tighten else []
    load = os.getloadavg()
    print(f"bench_episode_ticks: {a.preset}, {a.actions} random actions (seed {a.seed}), sets {sets or '-'}, "
          f"skin {a.skin if a.skin is not None else 0.2}, tightened lists {'off' if a.no_tighten else 'on'}; "
          f"{os.cpu_count()} CPUs, load {load[0]:.2f} at start")
    print(f"{'procs':>5s}  {'ms/tick per action (contracting)':<40s} {'median':>7s} {'rest':>6s} {'ratio':>6s}")
    rows = []
    for n in [int(x) for x in a.side_by_side.split(",")]:
        runs = side_by_side(n, child_argv)
        per_action = [statistics.median(r["ms_per_tick_contracting"][k] for r in runs) for k in range(a.actions)]
        med = statistics.median(per_action)
        rest = statistics.median(v for r in runs for v in r["ms_per_tick_rest"])
        rows.append({"processes": n, "ms_per_tick_per_action": per_action, "ms_per_tick_median": med,
                     "ms_per_tick_rest": rest, "runs": runs})
        print(f"{n:5d}  {' '.join(f'{v:6.1f}' for v in per_action):<40s} {med:7.1f} {rest:6.1f} {med / rest:6.2f}", flush=True)
    if len(rows) > 1:
        base = rows[0]["ms_per_tick_median"]
        for r in rows[1:]:
            print(f"{r['processes']} side by side / {rows[0]['processes']}: {r['ms_per_tick_median'] / base:.2f}x per tick")
    out = os.path.join(ROOT, "benchmarks", "out", f"episode_ticks{'_' + a.label if a.label else ''}.json")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        json.dump({"preset": a.preset, "actions": a.actions, "seed": a.seed, "sets": sets, "skin": a.skin,
                   "tighten": not a.no_tighten,
                   "load_at_start": load[0], "date": time.strftime("%Y-%m-%d"), "rows": rows}, f, indent=1)
    print(f"wrote {os.path.relpath(out, ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
