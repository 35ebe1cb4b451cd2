"""Time the SPH passes on the paper's resolution: ``python -m pnd.sph.bench [--n 25]``.

Periodic 3D box of ``n^3`` particles on a jittered cubic lattice, dx = 6e-3 m,
h = 9e-3 m (Lucy), rho0 = 1000 kg/m^3, c0 = 1 m/s, mu = 0.1 Pa s; prints the
mean neighbour count (within h) and the time of one fused SPH force pass
(pressure + viscosity + continuity), of the separate passes, and of the EOS,
serial and parallel.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import pnd
from pnd import sph
from pnd.periodic import min_image_np


def scene(n, fused, viscosity, parallel, dx=6e-3, h=9e-3, jitter=0.2):
    L = n * dx
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.full(3, L), periodic=(True, True, True)))
    x = sph.lattice(np.zeros(3), np.full(3, L), dx, jitter=jitter)
    v = np.random.default_rng(1).normal(0, 1e-3, x.shape)
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, v=v, m=1000.0 * dx ** 3, rho=1000.0)
    sph.fluid(g, fl, h=h, rho0=1000.0, c0=1.0, mu=0.1, viscosity=viscosity, fused=fused)
    return g, pnd.Simulation(g, dt=1e-4, parallel=parallel)


def best(fn, reps=20):
    fn()
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.min(ts))


def main(n=25, reps=20, viscosity="monaghan"):
    out = {}
    for parallel in (False, True):
        for fused in (True, False):
            g, sim = scene(n, fused, viscosity, parallel)
            calls = {str(ce.es.key): ce.calls for ce in sim.edges}
            force = [c for k, cs in calls.items() if "eos" not in k for c in cs]
            eos = [c for k, cs in calls.items() if "eos" in k for c in cs]
            t_force = best(lambda: [c() for c in force], reps)
            t_eos = best(lambda: [c() for c in eos], reps)
            t_tick = best(sim.step, reps)
            nl = next(iter(sim.nlists.values()))
            x = g["fluid"]["x"]
            d = x[np.repeat(np.arange(len(x)), np.diff(nl.verlet_offsets))] - x[nl.verlet_indices]
            d = min_image_np(d, g.box.length, ties="up")
            inside = float(np.sum((d ** 2).sum(1) < 9e-3 ** 2)) / len(x)
            out[(parallel, fused)] = (t_force, t_eos, t_tick)
            print(f"n={len(x)} parallel={parallel!s:5} fused={fused!s:5} force pass {t_force * 1e3:7.2f} ms  "
                  f"eos {t_eos * 1e3:6.3f} ms  whole tick {t_tick * 1e3:7.2f} ms  neighbours within h {inside:.1f} "
                  f"(list with skin {nl.verlet_indices.size / len(x):.1f})")
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=25)
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--viscosity", default="monaghan")
    a = ap.parse_args()
    main(a.n, a.reps, a.viscosity)
