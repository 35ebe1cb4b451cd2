#!/usr/bin/env python
"""Does the surface search find the nearest facet in a contracting tube?  Against brute force.

    python benchmarks/surface_search_check.py                                  # paper tube, wave, 10 actions
    python benchmarks/surface_search_check.py --policy random --seed 0 --checks-per-action 4

The fluid-membrane surface contact (:mod:`pnd.edges.surface`) looks for each fluid particle's nearest
membrane facet only among the facets owned by membrane particles within ``r0 + reach`` of it, and
counts in ``<rel>_over`` every visit of a facet stretched beyond ``reach``.  That count is large in
contracting tubes (``surface_overreach`` in ``baseline.json``), but a visit of a stretched facet is
not a miss.  This script runs an episode of the preset (one thread) and, ``--checks-per-action``
times per action, recomputes the contacts at the current positions (``Simulation.refresh``) and
compares them with a brute-force search over *every* facet:

* ``within_r0``: fluid particles whose nearest facet (brute force) is closer than ``r0`` (m);
* ``missed``: those for which the search recorded no facet or a farther one (by more than 1e-12 m),
  and ``worst_gap_mm``, the largest difference of distance among them;
* ``over_total``: the ``<rel>_over`` count so far.

Writes ``results/surface-search/<preset>-<policy>[-seed].json`` (``--out``).  The check itself takes
about 10 s per call on the paper tube (1 thread); the episode runs at the preset's usual speed.
"""
from __future__ import annotations

import argparse
import json
import os
import time

import numba
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _make_brute():
    from pnd.edges.surface import closest_on_triangle

    @numba.njit
    def brute(xf, xm, tri, L, skip):
        n = xf.shape[0]
        best = np.full(n, np.inf)
        d = np.empty(3)
        b = np.empty(3)
        c = np.empty(3)
        for i in range(n):
            for t in range(tri.shape[0]):
                i0, i1, i2 = tri[t, 0], tri[t, 1], tri[t, 2]
                for k in range(3):
                    dk = xf[i, k] - xm[i0, k]
                    bk = xm[i1, k] - xm[i0, k]
                    ck = xm[i2, k] - xm[i0, k]
                    if L[k] > 0.0:
                        dk -= L[k] * np.round(dk / L[k])
                        bk -= L[k] * np.round(bk / L[k])
                        ck -= L[k] * np.round(ck / L[k])
                    d[k], b[k], c[k] = dk, bk, ck
                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > skip * skip:
                    continue
                qx, qy, qz, u, v, w = closest_on_triangle(d[0], d[1], d[2], b[0], b[1], b[2], c[0], c[1], c[2])
                s = np.sqrt((d[0] - qx) ** 2 + (d[1] - qy) ** 2 + (d[2] - qz) ** 2)
                if s < best[i]:
                    best[i] = s
        return best

    return brute


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--preset", default="paper", help="a 3D preset with coupling='surface'")
    ap.add_argument("--policy", choices=("wave", "random"), default="wave")
    ap.add_argument("--actions", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0, help="random policy's seed")
    ap.add_argument("--checks-per-action", type=int, default=1)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)

    from pnd.scenes.peristalsis import build
    from pnd.scenes.peristalsis.training import run_episode

    scene = build(a.preset, actions=a.actions, density_tolerance=1.0)
    p = scene.preset
    if p.dim != 3 or p.coupling != "surface":
        raise SystemExit(f"--preset {a.preset}: needs a 3D tube with coupling='surface' (has dim {p.dim}, "
                         f"coupling {p.coupling!r})")
    fl, mem, sim = scene.fluid, scene.membrane, scene.sim
    tri = np.asarray(scene._facets, dtype=np.int64)
    L = np.array([p.length, 0.0, 0.0])  # the tube is periodic along x only
    r0 = p.r_rep
    # the contact records rc - s for the nearest facet within rc: rc = r0, or wider with the surface friction
    from pnd.scenes.peristalsis.scene import FRICTION_RANGE
    rc = max(r0, p.friction_range or FRICTION_RANGE * p.fluid_spacing) if p.surface_friction else r0
    brute = _make_brute()
    skip = 0.5 * p.length / p.n_sections  # no facet of a section farther than this is the nearest one
    rng = np.random.default_rng(a.seed)
    seq = ([k % p.n_sections for k in range(a.actions)] if a.policy == "wave"
           else [int(v) for v in rng.integers(0, p.n_sections, size=a.actions)])
    k = [0]
    checks = []

    def check(action):
        sim.refresh()
        t0 = time.perf_counter()
        sb = brute(fl["x"].copy(), mem["x"].copy(), tri, L, skip)
        close = fl["surface_close"]
        srec = np.where(close > 0, rc - close, np.inf)
        inb = sb < r0
        miss = inb & (srec > sb + 1e-12)
        rec = dict(action=int(action), t_s=round(float(sim.t), 6), within_r0=int(inb.sum()),
                   missed=int(miss.sum()),
                   worst_gap_mm=float(np.max(np.minimum(srec, r0)[miss] - sb[miss]) * 1e3) if miss.any() else 0.0,
                   over_total=float(fl["surface_over"].sum()), check_s=round(time.perf_counter() - t0, 2))
        checks.append(rec)
        print(json.dumps(rec), flush=True)

    K = p.ticks_per_action
    every = max(1, K // a.checks_per_action)

    def hook(_sim):
        if sim.tick % K != 0:  # the end of an action is checked by learn()
            check(seq[k[0] - 1])

    def policy(_obs, _q):
        act = seq[k[0]]
        k[0] += 1
        return act

    def learn(_obs, action, _r, _next):
        check(action)

    if a.checks_per_action > 1:
        sim.add_hook(hook, every=every, name="surface-check")
    t0 = time.perf_counter()
    rec, _ = run_episode(scene, policy, scene.rest, learn=learn)
    res = {"preset": a.preset, "policy": a.policy, "seed": a.seed if a.policy == "random" else None,
           "actions": seq, "r0_m": r0, "facets": int(len(tri)), "fluid_particles": int(fl.n),
           "dimensionless_reward": rec["dimensionless_reward"], "leaked": rec.get("leaked_max", rec.get("leaked")),
           "checks": checks, "missed_total": int(sum(c["missed"] for c in checks)),
           "wall_s": round(time.perf_counter() - t0, 1)}
    out = a.out or os.path.join(ROOT, "results", "surface-search",
                                f"{a.preset}-{a.policy}{'-%d' % a.seed if a.policy == 'random' else ''}.json")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        json.dump(res, f, indent=1)
    print(f"{len(checks)} checks, {res['missed_total']} particles missed in all; D {res['dimensionless_reward']:.3f}; "
          f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
