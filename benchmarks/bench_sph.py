"""The periodic SPH box of the speed issue, and the shear-wave check against LAMMPS.

Simple cubic lattice dx = 6e-3 m, Lucy kernel with cutoff h = 9e-3 m,
rho0 = 1000 kg/m^3, c0 = 1 m/s, Morris viscosity mu = 0.1 Pa s, dt = 1e-3 s,
density by continuity (``sphNk``) or by summation (``sphNk_sum``); the
same settings as ``benchmarks/lammps/decks.py::sph_box``.
"""
from __future__ import annotations

import numpy as np

import pnd
from pnd import sph

DX, H, RHO0, C0, MU, DT = 6e-3, 9e-3, 1000.0, 1.0, 0.1, 1e-3
SIZES = {"2k": 13, "15k": 25, "60k": 39, "250k": 63}


def box(n, density="continuity", parallel=None, shear_U=0.0):
    L = n * DX
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.full(3, L), periodic=(True, True, True)))
    x = np.indices((n, n, n)).reshape(3, -1).T * DX  # lattice points at i dx, as LAMMPS' `lattice sc`
    v = np.zeros_like(x)
    v[:, 0] = shear_U * np.sin(2 * np.pi * x[:, 1] / L)
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, v=v, m=RHO0 * DX ** 3, rho=RHO0)
    sph.fluid(g, fl, h=H, rho0=RHO0, c0=C0, mu=MU, viscosity="morris", density=density, kernel="lucy")
    return pnd.Simulation(g, dt=DT, parallel=parallel)


def shear_amplitudes(n=13, U=1e-3, t_end=0.5, every=10, density="continuity"):
    """Amplitude 2/N sum v_x sin(k y) (m/s) every ``every`` ticks of a shear wave in the box."""
    sim = box(n, density, shear_U=U)
    fl = sim.graph["fluid"]
    k = 2 * np.pi / (n * DX)
    y0 = fl["x"][:, 1].copy()
    amps, ts = [], []

    def record(s):
        amps.append(2.0 / fl.n * float(np.sum(fl["v"][:, 0] * np.sin(k * y0))))
        ts.append(s.t)

    record(sim)
    sim.add_hook(record, every=every)
    sim.run(int(round(t_end / DT)))
    return np.array(ts), np.array(amps)


def _case(size, density):
    n = SIZES[size]
    label = f"SPH box {size} ({density})"

    def bench(threads):
        from run import time_sim

        sim = box(n, density, parallel=threads > 1)
        ticks = max(5, int(2e6 / n ** 3))
        row = time_sim(label, sim, threads, ticks=ticks)
        nl = next(iter(sim.nlists.values()))
        x = sim.graph["fluid"]["x"]
        row["neighbours_within_cutoff"] = round(_within(x, nl, n * DX), 2)
        row["lammps_key"] = ("sph_box", size, density)
        return [row]

    return bench


def _within(x, nl, L):
    """Neighbours per particle closer than H (a half list's pairs counted at both ends)."""
    i = np.repeat(np.arange(len(x)), np.diff(nl.offsets))
    d = x[i] - x[nl.indices]
    d -= L * np.round(d / L)
    return (2.0 if nl.half else 1.0) * float(np.sum((d ** 2).sum(1) < H * H)) / len(x)


CASES = {}
for _size in SIZES:
    CASES[f"sph{_size}"] = _case(_size, "continuity")
for _size in ("15k", "60k"):
    CASES[f"sph{_size}_sum"] = _case(_size, "summation")
