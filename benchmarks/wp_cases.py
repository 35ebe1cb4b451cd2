"""Case runners of the work-precision study (``benchmarks/work_precision.py``).

Each runner calls one validation scene of ``examples/validation/`` and returns
a flat row: the varied quantity (``dx`` for a resolution sweep, ``dt`` for a
time-step sweep), the error against the exact answer, and the wall time of the
tick loop alone (``run_s``: no graph build, no JIT compile).

Error definitions (relative, dimensionless):

* ``poiseuille``: ``max |u - u_exact| / u_max`` over every fluid particle at
  ``t = 0.7 H^2 / nu`` (``nu_error``: ``|nu_fit / nu - 1|`` of the parabola fit);
* ``shear_wave``: ``|rate / (nu k^2) - 1|`` (continuum rate); for time-step
  sweeps ``|rate / rate_lattice - 1|`` against the continuous-time rate of the
  lattice operator (the exact answer of the space-discrete problem, so the
  error left is the time discretisation's alone);
* ``heat``: ``max_i |T_i - T_Fourier| / (T1 - T0)`` at ``alpha t / L^2 = 0.05``;
  for time-step sweeps the same norm against the finest-dt run (set by the
  driver, column ``error_vs``);
* ``lsm_wave``: ``|omega_measured - omega(q)| / omega(q)`` (analytic dispersion).
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
VALID = ROOT / "examples" / "validation"
if str(VALID) not in sys.path:
    sys.path.insert(0, str(VALID))

import heat_conduction  # noqa: E402
import lsm_wave  # noqa: E402
import poiseuille  # noqa: E402
import shear_wave  # noqa: E402

DTYPES = {"float64": np.float64, "float32": np.float32}


def poiseuille_case(resolution, viscosity="morris", kernel="lucy", h_over_dx=4.0, dtype="float64", dt_factor=1.0):
    r = poiseuille.run(resolution, viscosity=viscosity, kernel=kernel, h_over_dx=h_over_dx,
                       dtype=DTYPES[dtype], dt_factor=dt_factor)
    dx = poiseuille.H / resolution
    return {"resolution": resolution, "dx": dx, "dt": r["dt"], "ticks": r["ticks"], "particles": r["particles"],
            "error": r["error"], "nu_error": r["nu_error"], "run_s": r["run_s"],
            "build_s": r["wall_time"] - r["run_s"], "error_vs": "exact (start-up series)"}


def shear_case(resolution, viscosity="morris", kernel="lucy", h_over_dx=2.5, dtype="float64", courant=0.5,
               vs="continuum"):
    r = shear_wave.run(resolution, viscosity=viscosity, kernel=kernel, h_over_dx=h_over_dx, courant=courant,
                       dtype=DTYPES[dtype])
    dx = shear_wave.L / resolution
    if vs == "continuum":
        err = r["error"]
        what = "exact (nu k^2)"
    else:
        err = abs(r["rate"] / r["rate_lattice_continuous"] - 1.0)
        what = "lattice operator, continuous time"
    return {"resolution": resolution, "dx": dx, "dt": r["dt"], "ticks": r["ticks"], "particles": r["particles"],
            "error": err, "nu_error": r["error"], "run_s": r["run_s"], "build_s": r["wall_time"] - r["run_s"],
            "error_vs": what}


def heat_case(resolution, dim=1, dtype="float64", dt_factor=0.1, h_over_dx=None):
    r = heat_conduction.run_slab(resolution, dim=dim, dtype=DTYPES[dtype], dt_factor=dt_factor, h_over_dx=h_over_dx)
    dx = 0.01 / resolution
    row = {"resolution": resolution, "dx": dx, "dt": r["dt"], "ticks": r["ticks"], "particles": r["particles"],
           "error": r["error"], "nu_error": float("nan"), "run_s": r["wall_s"], "build_s": r["build_s"],
           "error_vs": "exact (Fourier series)"}
    return row



def heat_profile(resolution, dtype="float64", dt_factor=0.1):
    """The final temperatures of a 1D slab run (K), for the self-convergence of time-step sweeps."""
    import math
    import time

    import pnd
    from pnd.heat import HeatConduction, set_material

    # same scene as heat_conduction.run_slab (1D), returning the field instead of the error
    L, N = 0.01, resolution
    h_over_dx = 2.5
    dx = L / N
    h = h_over_dx * dx
    nw = int(math.ceil(h / dx))
    xs_in = np.arange(1, N) * dx
    xs_w = np.concatenate([-np.arange(nw) * dx, L + np.arange(nw) * dx])
    box = pnd.Box([-(nw + 1) * dx], [L + (nw + 1) * dx])
    g = pnd.Graph(1, box, dtype=DTYPES[dtype])
    K, R, C = heat_conduction.KAPPA, heat_conduction.RHO, heat_conduction.CP
    slab = g.add_nodes("slab", pnd.Solid, x=xs_in[:, None], m=R * dx)
    wall = g.add_nodes("wall", pnd.Wall, x=xs_w[:, None], m=R * dx)
    set_material(slab, kappa=K, cp=C, rho=R, T=heat_conduction.T1)
    set_material(wall, kappa=K, cp=C, rho=R, T=heat_conduction.T0)
    g.connect(slab, "heat", slab, HeatConduction(h))
    g.connect(wall, "heat", slab, HeatConduction(h))
    alpha = K / (R * C)
    t_end = 0.05 * L * L / alpha
    n = int(math.ceil(t_end / (dt_factor * dx * dx / alpha)))
    sim = pnd.Simulation(g, t_end / n)
    t0 = time.perf_counter()
    sim.run(n)
    run_s = time.perf_counter() - t0
    exact = heat_conduction.fourier_slab(slab["x"][:, 0].astype(float), sim.t, L, alpha)
    return {"T": slab["T"].astype(float).copy(), "dt": t_end / n, "ticks": n, "run_s": run_s, "dx": dx,
            "particles": slab.n + wall.n,
            "error_exact": float(np.max(np.abs(slab["T"] - exact)) / (heat_conduction.T1 - heat_conduction.T0))}


def lsm_case(steps_per_period, case="chain-1d", dtype="float64", N=32, n_mode=3):
    r = lsm_wave.run_mode(case, N=N, n_mode=n_mode, steps_per_period=steps_per_period, dtype=DTYPES[dtype])
    return {"resolution": steps_per_period, "dx": lsm_wave.A, "dt": r["dt"], "ticks": int(round(6.0 * steps_per_period)),
            "particles": N if case == "chain-1d" else 4 * N, "error": r["error"], "nu_error": float("nan"),
            "run_s": r["wall_s"], "build_s": r["build_s"], "error_vs": "exact (dispersion relation)"}
