"""How few episodes learn the wave: training length and exploration schedule against the greedy policy.

    python benchmarks/sample_efficiency.py                                   # tiny, 3 seeds, the configs below
    python benchmarks/sample_efficiency.py --preset tiny --seeds 0,1,2 --configs 150:100:1,40:20:4

Each config ``EPISODES:EPSILON_EPISODES:UPDATES`` is trained from scratch for every seed with the
command line's per-preset defaults otherwise (:func:`pnd.scenes.peristalsis.cli.train_setup`: replay,
symmetry, n-step, reward scale as a real run), ε decaying linearly from 1.0 to ``--epsilon-end`` over
``EPSILON_EPISODES`` episodes and ``UPDATES`` gradient steps per observed transition, with
``--workers`` episode workers (the configuration a long run on two cores uses).  Each trained network
is then evaluated (:func:`pnd.scenes.peristalsis.evaluation.evaluate`, ``--eval-seeds`` seeds, wave
holds 1 and 2) and counts as *learned* when its greedy D is at least 0.9 x the best wave's.

Writes ``OUT/<preset>.csv`` (one row per config and seed) and ``OUT/<preset>.json`` (the same rows
and, per config, the share of seeds that learned and the median greedy / wave ratio), and prints the
table.  The run directories go to a temporary directory (their replay-holding checkpoints are not
results).  Learning depends on the seed; the seeds' share is the figure, not one run.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import statistics
import sys
import tempfile
import time

CONFIGS = "150:100:1,60:30:1,40:20:1,40:20:4,20:10:4"
COLUMNS = ["config", "episodes", "epsilon_episodes", "updates_per_step", "seed", "greedy_D", "wave_D", "wave_hold",
           "ratio", "learned", "leaked", "train_wall_s"]


def parse_configs(text: str) -> list[tuple[int, int, int]]:
    """``"E:EPS:U,..."`` as ``[(episodes, epsilon_episodes, updates_per_step), ...]`` (positive integers)."""
    out = []
    for item in text.split(","):
        parts = item.strip().split(":")
        if len(parts) != 3 or not all(p.strip().isdigit() and int(p) > 0 for p in parts):
            raise ValueError(f"--configs: expected EPISODES:EPSILON_EPISODES:UPDATES (positive integers), got {item!r}")
        out.append(tuple(int(p) for p in parts))
    return out


def run_one(preset: str, cfg, seed: int, workers: int, eval_seeds: int, epsilon_end: float, tmp: str) -> dict:
    from pnd.scenes.peristalsis.cli import main
    from pnd.scenes.peristalsis.evaluation import evaluate

    episodes, eps_episodes, updates = cfg
    out = os.path.join(tmp, f"{preset}-{episodes}-{eps_episodes}-{updates}-s{seed}")
    argv = ["train", "--preset", preset, "--episodes", str(episodes), "--epsilon-episodes", str(eps_episodes),
            "--epsilon-end", str(epsilon_end), "--updates-per-step", str(updates), "--seed", str(seed),
            "--workers", str(workers), "--out", out, "--no-progress"]
    t0 = time.perf_counter()
    if main(argv) != 0:
        raise SystemExit(f"sample_efficiency: training failed: {' '.join(argv)}")
    wall = time.perf_counter() - t0
    res = evaluate(out, seeds=eval_seeds, holds=(1, 2), write=False, workers=min(workers, eval_seeds * 4))
    g, w = res["greedy"]["dimensionless_reward_mean"], res["wave"]["dimensionless_reward_mean"]
    ratio = g / w if w else float("nan")
    with open(os.path.join(out, "episodes.csv")) as f:
        leaked = max(int(r["leaked"]) for r in csv.DictReader(f))
    return {"config": f"{episodes}:{eps_episodes}:{updates}", "episodes": episodes, "epsilon_episodes": eps_episodes,
            "updates_per_step": updates, "seed": seed, "greedy_D": round(g, 4), "wave_D": round(w, 4),
            "wave_hold": res["wave"]["hold"], "ratio": round(ratio, 3), "learned": bool(ratio >= 0.9),
            "leaked": max(leaked, res["greedy"]["leaked_particles"]), "train_wall_s": round(wall, 1)}


def summarise(rows: list[dict]) -> dict:
    """Per config: seeds, share learned, median greedy / wave ratio."""
    out = {}
    for r in rows:
        out.setdefault(r["config"], []).append(r)
    return {c: {"seeds": len(rs), "learned": sum(r["learned"] for r in rs) / len(rs),
                "median_ratio": statistics.median(r["ratio"] for r in rs),
                "median_train_wall_s": statistics.median(r["train_wall_s"] for r in rs)} for c, rs in out.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="tiny")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--configs", default=CONFIGS, help="EPISODES:EPSILON_EPISODES:UPDATES, comma-separated")
    ap.add_argument("--epsilon-end", type=float, default=0.05)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--eval-seeds", type=int, default=2)
    ap.add_argument("--out", default="results/sample-efficiency")
    a = ap.parse_args(argv)
    configs = parse_configs(a.configs)
    seeds = [int(s) for s in a.seeds.split(",")]
    os.makedirs(a.out, exist_ok=True)
    os.environ.setdefault("PND_QUIET", "1")
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="pnd-sample-eff-") as tmp:
        for cfg in configs:
            for s in seeds:
                r = run_one(a.preset, cfg, s, a.workers, a.eval_seeds, a.epsilon_end, tmp)
                rows.append(r)
                print("  ".join(f"{k}={r[k]}" for k in COLUMNS), flush=True)
    summary = summarise(rows)
    with open(os.path.join(a.out, f"{a.preset}.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, f"{a.preset}.json"), "w") as f:
        json.dump({"preset": a.preset, "epsilon_end": a.epsilon_end, "workers": a.workers, "eval_seeds": a.eval_seeds,
                   "learned_means": "greedy D >= 0.9 x the best wave's D (holds 1, 2)", "wall_s": round(time.perf_counter() - t0, 1),
                   "summary": summary, "rows": rows}, f, indent=2)
    print("\n| episodes : ε episodes : updates | seeds learned | median greedy / wave | median training wall (s) |")
    print("|---|---|---|---|")
    for c, s in summary.items():
        print(f"| {c} | {s['learned'] * s['seeds']:.0f} / {s['seeds']} | {s['median_ratio']:.2f} | {s['median_train_wall_s']:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
