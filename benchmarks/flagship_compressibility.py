#!/usr/bin/env python
"""How far random contractions press the paper tube's fluid, against the speed of sound.

    python benchmarks/flagship_compressibility.py                                   # c0 = 1 and 2 m/s, 12 actions
    python benchmarks/flagship_compressibility.py --variants 1:0.001,1.6:0.000625 --actions 20 --seeds 0,1

Each variant ``C0:DT`` builds the ``paper`` preset with that speed of sound (m/s) and time step (s), the
density guard off (so that every run reaches its end), and runs uniformly random single-section
contractions (``numpy.random.default_rng(seed)``, the same sequence in every variant) from the rest state.
Every ``--every`` ticks a hook reads the largest density deviation of the fluid, ``max |rho/rho0 - 1|``
(dimensionless), and counts the fluid particles outside the membrane.  Writes
``results/compressibility/<label>.json`` (per variant and seed: the actions, the deviation per action
and overall, the leak count, wall seconds) and prints the table.  Its question: is the paper preset's
fluid weakly compressible (deviation under its guard, 0.1) for every policy a training explores, and
what speed of sound it needs.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_variants(text: str) -> list[tuple[float, float]]:
    out = []
    for item in text.split(","):
        c0, dt = item.split(":")
        out.append((float(c0), float(dt)))
    return out


def run(c0: float, dt: float, seed: int, actions: int, every: int) -> dict:
    """One random-contraction episode of the paper tube at speed of sound ``c0`` (m/s), time step ``dt`` (s)."""
    from pnd.scenes.peristalsis import build
    from pnd.scenes.peristalsis.training import run_episode

    scene = build("paper", c0=c0, dt=dt, density_tolerance=1.0, actions=actions)
    sim, fl, p = scene.sim, scene.fluid, scene.preset
    rng = np.random.default_rng(seed)
    seq = [int(a) for a in rng.integers(0, p.n_sections, size=actions)]
    worst = {"dev": 0.0, "excess": 0.0}

    def probe(_sim):
        d = fl["rho"] / p.rho0 - 1.0
        worst["dev"] = max(worst["dev"], float(np.abs(d).max()))
        worst["excess"] = max(worst["excess"], float(d.max()))

    it = iter(seq)
    samples = []

    def policy(_obs, _q):
        samples.append(worst["dev"])  # the deviation of the action that just ended (0 before the first)
        worst["dev"] = 0.0
        return next(it)

    h = sim.add_hook(probe, every=every, name="density probe")
    t0 = time.perf_counter()
    try:
        rec, _ = run_episode(scene, policy, scene.rest)
    finally:
        sim.remove_hook(h)
    per_action = samples[1:] + [worst["dev"]]
    leaked = rec["leaked"]
    return {"c0_m_s": c0, "dt_s": dt, "seed": seed, "actions": seq, "max_density_deviation_per_action": per_action,
            "max_density_deviation": max(per_action), "leaked_particles": int(leaked),
            "max_density_excess": worst["excess"], "dimensionless_reward": rec["dimensionless_reward"], "wall_s": time.perf_counter() - t0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", default="1:0.001,2:0.0005", help="comma-separated C0:DT (m/s : s)")
    ap.add_argument("--seeds", default="0", help="comma-separated seeds of the random contractions")
    ap.add_argument("--actions", type=int, default=12, help="actions (of dT = 1 s) per run")
    ap.add_argument("--every", type=int, default=20, help="ticks between density samples")
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "compressibility"))
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for c0, dt in parse_variants(a.variants):
        for s in (int(v) for v in a.seeds.split(",")):
            r = run(c0, dt, s, a.actions, a.every)
            rows.append(r)
            label = f"c0_{c0:g}_dt_{dt:g}_seed_{s}"
            with open(os.path.join(a.out, label + ".json"), "w") as f:
                json.dump(r, f, indent=1)
            print(f"c0 {c0:g} m/s  dt {dt:g} s  seed {s}: max |rho/rho0 - 1| = {r['max_density_deviation']:.3f}"
                  f"  leaked {r['leaked_particles']}  ({r['wall_s']:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
