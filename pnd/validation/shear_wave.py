"""Decay of a small sinusoidal shear wave in a fully periodic 2D box (SPH viscosity check).

    u_x(y, 0) = U sin(k y),  k = 2 pi / L   ->   u_x(y, t) = U sin(k y) exp(-nu k^2 t)

The particles sit on a square lattice (spacing dx = L / resolution), density by
continuity, Tait pressure.  The amplitude ``A(t) = 2/N sum_i u_i sin(k y_i)`` is
fitted by ``log A = log A0 - lambda t`` and the measured viscosity is
``nu_meas = lambda / k^2``.  Two references:

* the continuum rate ``nu k^2`` (error of the whole SPH scheme), and
* the discrete operator's own rate on the lattice, from the lattice sums
  ``lambda_lat = -(2 mu / rho0^2) sum_j m_j (W'(r_j)/r_j) (1 - cos k y_j)``
  (Morris) or ``-(a h c0 / rho0) sum_j m_j (W'(r_j)/r_j) x_j^2/(r_j^2 + b h^2) (1 - cos k y_j)``
  (Monaghan), turned into the rate of the time-discrete map of velocity
  Verlet with half-step velocities, ``-ln(1 - lambda_lat dt) / dt``.  The
  measured rate matches it to ~1e-6: the kernels do exactly what the lattice
  sums say; what remains vs the continuum is the lattice (quadrature) error.

Run ``python -m pnd.validation.shear_wave`` (or ``python examples/validation/shear_wave.py``) to print
``case, resolution, error, wall time``.
"""
from __future__ import annotations

import time

import numpy as np

import pnd
from pnd import sph
from pnd.sph.kernels import dwdr_numpy

L = 0.02        # box edge (m)
RHO0 = 1000.0   # kg/m^3
NU = 1e-3       # m^2/s
C0 = 1.0        # m/s
U = 0.01        # m/s


def lattice_rate(viscosity, kernel, dx, h, k, coef, b=0.01, dim=2):
    """Decay rate (1/s) of the discrete SPH operator for the mode sin(k y) on a square lattice."""
    n = int(np.ceil(h / dx)) + 1
    ax = np.arange(-n, n + 1) * dx
    X, Y = np.meshgrid(ax, ax, indexing="ij")
    x, y = X.ravel(), Y.ravel()
    r = np.hypot(x, y)
    sel = (r > 0) & (r < h)
    x, y, r = x[sel], y[sel], r[sel]
    F = dwdr_numpy(kernel, dim, r, h) / r
    m = RHO0 * dx ** dim
    if viscosity == "morris":
        return float(-(coef / RHO0 ** 2) * np.sum(m * F * (1 - np.cos(k * y))))
    return float(-(coef / RHO0) * np.sum(m * F * x * x / (r * r + b * h * h) * (1 - np.cos(k * y))))


def run(resolution=20, viscosity="morris", kernel="lucy", h_over_dx=2.5, decay=0.5, courant=0.5, dtype=np.float64):
    """Run the shear wave; returns errors (relative), rates (1/s) and wall time (s).

    Optional ``dtype`` (``np.float32`` stores every real field in single precision).
    ``run_s`` in the result is the tick loop alone (no graph build, no JIT compile);
    ``rate_lattice_continuous`` is the lattice operator's rate without the time discretisation.
    """
    t0 = time.perf_counter()
    dx = L / resolution
    h = h_over_dx * dx
    k = 2 * np.pi / L
    g = pnd.Graph(2, pnd.Box((0.0, 0.0), (L, L), periodic=(True, True)), dtype=dtype)
    x = sph.lattice((0, 0), (L, L), dx)
    v = np.zeros_like(x)
    v[:, 0] = U * np.sin(k * x[:, 1])
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, v=v, m=RHO0 * dx * dx, rho=RHO0)
    es = sph.fluid(g, fl, h=h, rho0=RHO0, c0=C0, nu=NU, viscosity=viscosity, kernel=kernel)
    law = es["force"].law
    dt = sph.sph_dt(h, C0, nu=NU, dim=2, courant=courant)
    t_end = decay / (NU * k * k)
    n = max(10, int(round(t_end / dt)))
    sim = pnd.Simulation(g, dt=dt)
    s = np.sin(k * x[:, 1])
    ts, amps = [0.0], [2.0 / len(x) * float(fl["v"][:, 0] @ s)]
    chunk = max(1, n // 20)
    done = 0
    t1 = time.perf_counter()
    while done < n:
        m = min(chunk, n - done)
        sim.run(m)
        done += m
        ts.append(sim.t)
        amps.append(2.0 / len(x) * float(fl["v"][:, 0] @ s))
    run_s = time.perf_counter() - t1
    ts, amps = np.array(ts), np.array(amps)
    # the first kick is a half step: fit from the first sample after t = 0
    slope = np.polyfit(ts[1:], np.log(amps[1:]), 1)[0]
    lam = -slope
    lam_exact = NU * k * k
    lam_lat = lattice_rate(viscosity, kernel, dx, h, k, law.coefficient)
    lam_lat_dt = -np.log(1.0 - lam_lat * dt) / dt
    wall = time.perf_counter() - t0
    return {
        "case": f"shear_wave/{viscosity}/{kernel}", "resolution": resolution, "particles": len(x),
        "ticks": n, "dt": dt, "nu": NU, "nu_measured": lam / k ** 2,
        "error": abs(lam / lam_exact - 1.0),
        "error_vs_lattice": abs(lam / lam_lat_dt - 1.0),
        "lattice_vs_exact": abs(lam_lat / lam_exact - 1.0),
        "rate": lam, "rate_exact": lam_exact, "rate_lattice": lam_lat_dt, "wall_time": wall,
        "run_s": run_s, "rate_lattice_continuous": lam_lat,
    }


if __name__ == "__main__":
    print("case, resolution, error, wall time")
    for visc in ("morris", "monaghan"):
        for res in (20, 40):
            r = run(res, visc)
            print(f"{r['case']}, {res}, {r['error']:.3e}, {r['wall_time']:.2f} s   "
                  f"(nu_meas {r['nu_measured']:.4e} vs {r['nu']:.1e}; vs lattice operator {r['error_vs_lattice']:.1e})")
