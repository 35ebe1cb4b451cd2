"""Episodes per hour of DQN training on the tube: in-process (``--workers 1``) vs worker processes.

    python benchmarks/bench_collect.py                       # tiny, 12 episodes, 3 repeats
    python benchmarks/bench_collect.py --presets tiny,laptop --episodes 8 --repeats 1

For each preset and mode a fresh training of ``--episodes`` episodes runs into a
temporary directory with the command line's per-preset defaults
(:func:`pnd.scenes.peristalsis.cli.train_setup`: replay, symmetry, n-step as a
real run).  Two rates are printed, medians over ``--repeats``:

* ``steady``: 3600 x episodes / summed learner wall times, after the
  first ``workers`` episodes (whose times include starting the workers:
  spawn, import, building and settling a scene, compiling the kernels when
  the cache is stale);
* ``overall``: episodes / total wall time of ``train()`` (start-up included).

``workers=1 1thr`` is the in-process trainer in a child process with
``NUMBA_NUM_THREADS=1`` (one core, as each worker runs): plain ``workers=1``
lets pnd's thread governor use every core for the one scene, so it is the
baseline a user has, and ``1thr`` the one the per-core speed-up is read from.

``vector`` is :class:`pnd.envs.PeristalsisVectorEnv` with 2 workers stepping
random actions (no learning, no network weights shipped): the physics-only
ceiling of two processes, comparable to the collection part of ``workers=2``.

The machine may be shared (the header prints the load average): the numbers
are indicative, and only ratios measured in the same invocation should be
compared.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import statistics
import sys
import tempfile
import time


def train_rate(preset: str, episodes: int, workers: int) -> tuple[float, float]:
    """``(steady, overall)`` episodes per hour of one training run (see the module docstring)."""
    from pnd.scenes.peristalsis.cli import parser, train_setup
    from pnd.scenes.peristalsis.training import Trainer

    with tempfile.TemporaryDirectory(prefix="bench_collect_") as d:
        a = parser().parse_args(["train", "--preset", preset, "--episodes", str(episodes), "--out", d,
                                 "--force", "--no-progress", "--workers", str(workers)])
        opt, cfg = train_setup(a)
        tr = Trainer(opt, cfg)
        t0 = time.perf_counter()
        tr.train(force=True)
        total = time.perf_counter() - t0
        steady = [r["wall_s"] for r in tr.rows[workers:]]
    # the mean, not the median: with N workers the learner's waits come in groups (one long wait,
    # then N - 1 episodes already finished), so a median of single waits means nothing
    return 3600.0 * len(steady) / sum(steady), 3600.0 * episodes / total


def vector_rate(preset: str, episodes: int, num_envs: int = 2) -> float:
    """Episodes per hour of ``num_envs`` vector-env workers stepping random actions (start-up excluded)."""
    import numpy as np

    from pnd.envs import PeristalsisVectorEnv

    envs = PeristalsisVectorEnv(num_envs, preset=preset)
    try:
        envs.reset(seed=0)
        rng = np.random.default_rng(0)
        done, t0 = 0, time.perf_counter()
        while done < episodes:
            _, _, term, trunc, _ = envs.step(rng.integers(envs.single_action_space.n, size=num_envs))
            done += int(np.sum(term | trunc))
        return 3600.0 * done / (time.perf_counter() - t0)
    finally:
        envs.close()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", default="tiny", help="comma-separated presets")
    ap.add_argument("--episodes", type=int, default=12, help="episodes per training run")
    ap.add_argument("--repeats", type=int, default=3, help="runs per mode (medians are printed)")
    ap.add_argument("--workers", default="1,2", help="comma-separated worker counts to train with")
    ap.add_argument("--no-vector", action="store_true", help="skip the vector-env measurement")
    ap.add_argument("--no-1thr", action="store_true", help="skip the single-thread in-process measurement")
    ap.add_argument("--raw", action="store_true", help=argparse.SUPPRESS)  # child: one JSON line per mode
    a = ap.parse_args(argv)
    if a.raw:
        for preset in a.presets.split(","):
            for w in [int(x) for x in a.workers.split(",")]:
                runs = [train_rate(preset, a.episodes, w) for _ in range(a.repeats)]
                print(json.dumps({"preset": preset, "workers": w, "runs": runs}), flush=True)
        return 0
    os.environ.setdefault("PND_QUIET", "1")
    load = os.getloadavg()
    print(f"bench_collect: {os.cpu_count()} CPUs, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at start; "
          f"the machine is shared with other jobs, so these rates are indicative (compare ratios within this run)")
    print(f"{'preset':8s} {'mode':10s} {'steady ep/h':>12s} {'overall ep/h':>13s}  runs")
    for preset in a.presets.split(","):
        base = None
        for w in [int(x) for x in a.workers.split(",")]:
            runs = [train_rate(preset, a.episodes, w) for _ in range(a.repeats)]
            steady = statistics.median(r[0] for r in runs)
            overall = statistics.median(r[1] for r in runs)
            base = steady if w == 1 else base
            ratio = f"  x{steady / base:.2f} vs workers=1" if base and w != 1 else ""
            print(f"{preset:8s} {'workers=' + str(w):10s} {steady:12.0f} {overall:13.0f}  {len(runs)}{ratio}",
                  flush=True)
        if not a.no_1thr:
            from pnd.learn.workers import WORKER_ENV

            child = subprocess.run([sys.executable, os.path.abspath(__file__), "--raw", "--presets", preset,
                                    "--workers", "1", "--episodes", str(a.episodes), "--repeats", str(a.repeats)],
                                   env={**os.environ, **WORKER_ENV}, capture_output=True, text=True, check=True)
            runs = json.loads(child.stdout.strip().splitlines()[-1])["runs"]
            steady = statistics.median(r[0] for r in runs)
            overall = statistics.median(r[1] for r in runs)
            print(f"{preset:8s} {'workers=1 1thr':10s} {steady:12.0f} {overall:13.0f}  {len(runs)}  (one core)",
                  flush=True)
        if not a.no_vector:
            try:
                v = statistics.median(vector_rate(preset, a.episodes) for _ in range(a.repeats))
                print(f"{preset:8s} {'vector x2':10s} {v:12.0f} {'-':>13s}  {a.repeats}  (random actions, no learning)",
                      flush=True)
            except ImportError as e:  # gymnasium is an extra
                print(f"{preset:8s} vector x2: skipped ({e})")
    load = os.getloadavg()
    print(f"load average at the end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
