"""Body-force-driven plane Poiseuille flow between two plates of Wall particles (2D, periodic in x).

    u(y, t) = g/(2 nu) y (H - y) - sum_{n odd} 4 g H^2/(nu pi^3 n^3) sin(n pi y / H) exp(-n^2 pi^2 nu t / H^2)

(start from rest; the series is the transient, below 0.1 % of u_max at the
end time ``t = 0.7 H^2/nu``).  Fluid particles fill ``0 < y < H`` on a square
lattice of ``resolution`` layers; each plate is ``ceil(h/dx)`` layers of Wall
particles (mass rho0 dx^2) treated by :func:`pnd.sph.connect_wall`
(extrapolated pressure, ghost no-slip velocity).  Reported:

* ``error``: max |u - u_exact| / u_max over every fluid particle;
* ``nu_measured``: least-squares fit of ``u = g/(2 nu) y (H - y)`` and its
  relative error ``nu_error``.

``python -m pnd.validation.poiseuille`` (or ``python examples/validation/poiseuille.py``) prints ``case, resolution, error, wall time``.
"""
from __future__ import annotations

import time

import numpy as np

import pnd
from pnd import sph

H = 1e-3          # channel width (m)
RHO0 = 1000.0     # kg/m^3
NU = 1e-6         # m^2/s
UMAX = 1e-3       # centreline velocity of the steady flow (m/s)
C0 = 20 * UMAX    # sound speed (m/s): Mach 0.05
G = 8 * NU * UMAX / H ** 2   # body acceleration (m/s^2)


def exact(y, t, nterms=200):
    u = G / (2 * NU) * y * (H - y)
    for n in range(1, 2 * nterms, 2):
        u -= 4 * G * H ** 2 / (NU * np.pi ** 3 * n ** 3) * np.sin(n * np.pi * y / H) * np.exp(-(n * np.pi / H) ** 2 * NU * t)
    return u


def build(resolution, viscosity, kernel, h_over_dx, density, no_slip, dtype=np.float64):
    dx = H / resolution
    h = h_over_dx * dx
    nw = int(np.ceil(h / dx))
    ncol = int(np.ceil(2 * h / dx)) + 1
    Lx = ncol * dx
    box = pnd.Box((0.0, -(nw + 1) * dx), (Lx, H + (nw + 1) * dx), periodic=(True, False))
    g = pnd.Graph(2, box, dtype=dtype)
    xf = sph.lattice((0, 0), (Lx, H), dx)
    xw = np.concatenate([sph.lattice((0, -nw * dx), (Lx, 0), dx), sph.lattice((0, H), (Lx, H + nw * dx), dx)])
    fl = g.add_nodes("fluid", pnd.Fluid, x=xf, m=RHO0 * dx * dx, rho=RHO0)
    wl = g.add_nodes("plates", pnd.Wall, x=xw, m=RHO0 * dx * dx)
    sph.fluid(g, fl, h=h, rho0=RHO0, c0=C0, nu=NU, viscosity=viscosity, kernel=kernel, density=density,
              walls=[wl], body=(G, 0.0), no_slip=no_slip)
    return g, fl, h


def run(resolution=20, viscosity="morris", kernel="lucy", h_over_dx=4.0, density="continuity",
        no_slip="ghost", t_end=0.7 * H ** 2 / NU, dtype=np.float64, dt_factor=1.0):
    """Run to ``t_end`` (s); returns the profile errors, the fitted viscosity and the wall time (s).

    Optional: ``dtype`` (``np.float32`` stores every real field in single precision) and
    ``dt_factor`` (multiplies the stable time step ``sph.sph_dt``).  ``run_s`` in the
    result is the tick loop alone (no graph build, no JIT compile).
    """
    t0 = time.perf_counter()
    g, fl, h = build(resolution, viscosity, kernel, h_over_dx, density, no_slip, dtype=dtype)
    dt = dt_factor * sph.sph_dt(h, C0, nu=NU, dim=2, body=(G, 0.0))
    n = int(np.ceil(t_end / dt))
    sim = pnd.Simulation(g, dt=dt)
    sim.add_hook(sph.check_density, every=100)
    t1 = time.perf_counter()
    sim.run(n)
    run_s = time.perf_counter() - t1
    y = fl["x"][:, 1]
    u = fl["v"][:, 0]
    ue = exact(y, sim.t)
    q = y * (H - y)
    nu_fit = G * np.sum(q * q) / (2 * np.sum(u * q))
    return {
        "case": f"poiseuille/{viscosity}/{kernel}/{density}", "resolution": resolution, "particles": fl.n,
        "h_over_dx": h_over_dx, "ticks": n, "dt": dt,
        "error": float(np.max(np.abs(u - ue)) / UMAX),
        "nu": NU, "nu_measured": float(nu_fit), "nu_error": float(abs(nu_fit / NU - 1)),
        "max_transverse": float(np.max(np.abs(fl["v"][:, 1])) / UMAX),
        "wall_time": time.perf_counter() - t0, "run_s": run_s,
    }


if __name__ == "__main__":
    print("case, resolution, error, wall time")
    for visc in ("morris", "monaghan"):
        for res in (10, 20, 40):
            r = run(res, visc)
            print(f"{r['case']}, {res}, {r['error']:.3e}, {r['wall_time']:.2f} s   "
                  f"(nu_meas {r['nu_measured']:.4e}, nu error {r['nu_error']:.2e}, |v_y|max/umax {r['max_transverse']:.1e})")
    r = run(20, "morris", density="summation")
    print(f"{r['case']}, 20, {r['error']:.3e}, {r['wall_time']:.2f} s   (nu error {r['nu_error']:.2e})")
