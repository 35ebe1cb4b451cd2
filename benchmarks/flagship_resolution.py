#!/usr/bin/env python
"""Fluid-resolution study of the flagship: the travelling wave's D and displacement per action.

    python benchmarks/flagship_resolution.py                               # tiny: 6, 4, 3 mm
    python benchmarks/flagship_resolution.py --preset laptop --spacings 7e-3,5e-3

For every fluid spacing dx (m) the preset is rebuilt with ``h = (h/dx of the
preset) x dx``, the surface push's ``A`` scaled by ``(dx / dx_preset)^(d-1)``
(``A`` acts per fluid particle, so this holds the push per unit membrane area
fixed; its range ``r_rep`` is a length of the model and stays), and one common
``dt`` (``--dt``, default the largest of 1e-3, 5e-4, 2.5e-4 s the finest
spacing's acoustic limit accepts).  It runs the hand-written wave (hold 1, one
seed) with the no-slip membrane-fluid viscous exchange (the paper's) and without
it (``wall_viscosity=False``).  Writes ``results/resolution/<preset>.csv`` and
prints the table with the convergence ratio: the change between the two finest
spacings over the change between the two coarsest (``< 1/3`` converged at the
rate the issue asks; needs three spacings).
"""
from __future__ import annotations

import argparse
import csv
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="tiny")
    ap.add_argument("--spacings", default="6e-3,4e-3,3e-3", help="fluid spacings (m)")
    ap.add_argument("--dt", type=float, default=None, help="time step (s) for every spacing")
    a = ap.parse_args(argv)
    from pnd.scenes.peristalsis import build, get_preset
    from pnd.scenes.peristalsis.baseline import run_policies
    from pnd.scenes.peristalsis.stability import preset_dt

    base = get_preset(a.preset)
    sp = [float(v) for v in a.spacings.split(",")]
    ratio = base.h / base.fluid_spacing
    dt = a.dt
    if dt is None:
        finest = get_preset(a.preset, fluid_spacing=min(sp), h=ratio * min(sp))
        dt = next(d for d in (1e-3, 5e-4, 2.5e-4, 1.25e-4) if d <= preset_dt(finest)["dt_max"])
    rows = []
    print("preset, wall, dx (mm), h (mm), dt (s), fluid particles, D, displacement per action (mm), leaked, s")
    for wall in (True, False):
        for dx in sp:
            t0 = time.perf_counter()
            ov = dict(fluid_spacing=dx, h=ratio * dx, dt=dt, wall_viscosity=wall,
                      A_rep=base.A_rep * (dx / base.fluid_spacing) ** (base.dim - 1))
            if base.n_fluid:
                ov["n_fluid"] = 0
                ov["fluid_gap"] = base.r_rep
            sc = build(a.preset, **ov)
            r = run_policies(sc, ("wave",), seeds=1, holds=(1,))["wave"]
            row = {"preset": a.preset, "no_slip": wall, "dx_m": dx, "h_m": ratio * dx, "dt_s": dt,
                   "fluid_particles": sc.fluid.n, "D": r["dimensionless_reward_mean"],
                   "displacement_per_action_m": r["displacement_m"] / sc.preset.actions,
                   "leaked": r["leaked_particles"], "wall_s": time.perf_counter() - t0}
            rows.append(row)
            print(f"{a.preset}, {'no-slip' if wall else 'free-slip'}, {dx * 1e3:g}, {ratio * dx * 1e3:.3g}, {dt:g}, "
                  f"{row['fluid_particles']}, {row['D']:.3f}, {row['displacement_per_action_m'] * 1e3:.2f}, "
                  f"{row['leaked']}, {row['wall_s']:.0f}", flush=True)
        rs = [r for r in rows if r["no_slip"] == wall]
        if len(rs) >= 3:
            for q in ("D", "displacement_per_action_m"):
                c1, c2 = abs(rs[1][q] - rs[0][q]), abs(rs[2][q] - rs[1][q])
                print(f"  {'no-slip' if wall else 'free-slip'} {q}: change fine / coarse = {c2 / c1 if c1 else float('inf'):.2f}")
    out = os.path.join(ROOT, "results", "resolution")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, f"{a.preset}.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote results/resolution/{a.preset}.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
