#!/usr/bin/env python
"""Train the heated rod with pnd's generic DQN trainer, then compare it with a thermostat.

    python examples/thermal/train.py                      # 300 episodes, out: runs/thermal
    python examples/thermal/train.py --episodes 150 --out /tmp/rod

Prints, and writes to ``OUT/evaluation.json``, the rod's mean |T - T_target|
(K) under the greedy network, the bang-bang thermostat, random heaters and
no heating, over the same evaluation starts (seeds).
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from model import Rod, Thermal, evaluate, greedy, thermostat  # noqa: E402

from pnd.learn import DQNConfig  # noqa: E402
from pnd.learn.trainer import DQNTrainer, TrainOptions  # noqa: E402

DQN = dict(gamma=0.9, lr=1e-3, epsilon_start=1.0, epsilon_end=0.05, replay_capacity=20000, batch_size=32,
           target_update=200, learning_starts=200)


def train(episodes=300, seed=0, out="runs/thermal", rod=Rod(), progress=True, eval_seeds=range(10, 15)) -> dict:
    """Train ``episodes`` episodes (exploration falls to 0.05 over the first 60%); returns the evaluation."""
    task = Thermal(rod, seed=seed)
    cfg = DQNConfig(**DQN, epsilon_episodes=max(1, int(0.6 * episodes)), seed=seed)
    opts = TrainOptions(episodes=episodes, seed=seed, checkpoint_every=max(1, episodes // 4), out=out,
                        progress=progress)
    summary = DQNTrainer(task, opts, cfg).train(force=True)
    rng = np.random.default_rng(seed)
    res = evaluate(task, {"greedy": greedy, "thermostat": thermostat(task),
                          "random": lambda obs, q: int(rng.integers(task.n_actions)), "off": lambda obs, q: 0},
                   seeds=tuple(eval_seeds))
    res = {"deviation_K": res, "episodes": episodes, "seed": seed, "train_wall_s": summary["wall_s"],
           "greedy_over_thermostat": res["greedy"] / res["thermostat"]}
    with open(os.path.join(out, "evaluation.json"), "w") as f:
        json.dump(res, f, indent=2)
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="runs/thermal")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    res = train(a.episodes, a.seed, a.out, progress=not a.no_progress)
    for k, v in res["deviation_K"].items():
        print(f"{k:10s} mean |T - T_target| = {v:.3f} K")
    print(f"greedy / thermostat = {res['greedy_over_thermostat']:.3f}; training {res['train_wall_s']:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
