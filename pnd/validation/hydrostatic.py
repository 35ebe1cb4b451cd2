"""A water column at rest under gravity on a bottom wall (2D, periodic in x, free surface on top).

Exact: ``p = rho0 g (H - y0)`` for the particle that started at height ``y0``
(the weight of the water above it per unit width; independent of how much
the column compresses).  The column of ``resolution`` layers starts on a
square lattice with the hydrostatic Tait density, density by continuity,
Morris viscosity to damp the start-up transients, bottom plate of Wall
particles with the extrapolated (Adami) pressure including ``g``.  Reported:

* ``error``: RMS of ``p - rho0 g (H - y0)`` over the fluid, relative to ``rho0 g H``;
* ``error_max``: the same, maximum over particles deeper than ``h`` below the surface;
* ``surface_drift``: max over the run of |mean height of the top layer - its start| / dx,
  and ``drift_bound``: the bound asserted by the tests (0.1 dx plus the
  Tait compression of the column, ``g H^2 / (2 c0^2)``, in units of dx).

``python -m pnd.validation.hydrostatic`` (or ``python examples/validation/hydrostatic.py``) prints ``case, resolution, error, wall time``.
"""
from __future__ import annotations

import time

import numpy as np

import pnd
from pnd import sph

HEIGHT = 0.01      # column height (m)
RHO0 = 1000.0      # kg/m^3
GRAV = 9.81        # m/s^2
C0 = 10 * np.sqrt(GRAV * HEIGHT)  # m/s
NU = 1e-3          # m^2/s (damps the start-up acoustics in ~0.1 s)


def run(resolution=20, kernel="lucy", viscosity="morris", h_over_dx=3.0, t_end=0.2, ncol=None):
    """Run the column to ``t_end`` (s); returns pressure errors, surface drift and wall time (s)."""
    t0 = time.perf_counter()
    dx = HEIGHT / resolution
    h = h_over_dx * dx
    nw = int(np.ceil(h / dx))
    ncol = ncol or int(np.ceil(2 * h / dx)) + 1
    Lx = ncol * dx
    box = pnd.Box((0.0, -(nw + 1) * dx), (Lx, 2 * HEIGHT), periodic=(True, False))
    g = pnd.Graph(2, box)
    xf = sph.lattice((0, 0), (Lx, HEIGHT), dx)
    xw = sph.lattice((0, -nw * dx), (Lx, 0), dx)
    eos = sph.TaitEOS(RHO0, C0)
    p0 = RHO0 * GRAV * (HEIGHT - xf[:, 1])
    fl = g.add_nodes("water", pnd.Fluid, x=xf, m=RHO0 * dx * dx, rho=eos.density(p0))
    wl = g.add_nodes("floor", pnd.Wall, x=xw, m=RHO0 * dx * dx)
    sph.fluid(g, fl, h=h, rho0=RHO0, c0=C0, nu=NU, viscosity=viscosity, kernel=kernel, walls=[wl],
              body=(0.0, -GRAV))
    dt = sph.sph_dt(h, C0, nu=NU, dim=2, body=(0.0, -GRAV))
    n = int(np.ceil(t_end / dt))
    sim = pnd.Simulation(g, dt=dt)
    top = np.flatnonzero(np.isclose(xf[:, 1], xf[:, 1].max()))
    y_top0 = float(fl["x"][top, 1].mean())
    drift = [0.0]
    sim.add_hook(lambda s: drift.append(float(fl["x"][top, 1].mean()) - y_top0), every=20)
    sim.add_hook(sph.check_density, every=100)
    sim.run(n)
    p = fl["p"]
    scale = RHO0 * GRAV * HEIGHT
    deep = (HEIGHT - xf[:, 1]) > h
    return {
        "case": f"hydrostatic/{viscosity}/{kernel}", "resolution": resolution, "particles": fl.n, "ticks": n,
        "dt": dt, "error": float(np.sqrt(np.mean((p - p0) ** 2)) / scale),
        "error_max": float(np.max(np.abs(p - p0)[deep]) / scale),
        "surface_drift": float(np.max(np.abs(drift)) / dx),
        "surface_final": float(drift[-1] / dx),
        "drift_bound": 0.1 + GRAV * HEIGHT ** 2 / (2 * C0 ** 2) / dx,
        "max_speed": float(np.max(np.linalg.norm(fl["v"], axis=1)) / np.sqrt(GRAV * HEIGHT)),
        "wall_time": time.perf_counter() - t0,
    }


if __name__ == "__main__":
    print("case, resolution, error, wall time")
    for res in (10, 20, 40):
        r = run(res)
        print(f"{r['case']}, {res}, {r['error']:.3e}, {r['wall_time']:.2f} s   (max deep {r['error_max']:.2e}, "
              f"surface drift {r['surface_drift']:.3f} dx (bound {r['drift_bound']:.3f}), final {r['surface_final']:.3f} dx, "
              f"|v|max/sqrt(gH) {r['max_speed']:.1e})")
