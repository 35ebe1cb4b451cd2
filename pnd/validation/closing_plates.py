"""Two plates pressed together on a layer of fluid (2D, periodic in x): no penetration, p = load / spacing.

Each plate is a bonded chain of ``Solid`` particles ``spacing = 1.5 dx`` apart
(coarser than the fluid, like the flagship's membrane), pushed towards the
other plate with a constant force ``F`` per particle.  The fluid (weakly
compressible SPH, continuity density, Morris viscosity) cannot escape along
the periodic axis, so the plates stop where the fluid's pressure carries the
load.  Exact, at rest (momentum balance of a plate): the mean pressure of the
fluid is

    p = F / spacing                                          (Pa; N per m of depth / m)

and no fluid particle lies beyond either plate.  Three loads are run, from
half to eight times the largest force of the paper's Eq. 4 pair repulsion
``A pi / r0``, with the fluid held by

* ``coupling="surface"``: :func:`pnd.edges.surface.connect_surface` (Eq. 4 on
  the distance to the plate's segments, monotone core), and
* ``coupling="pairs"``: :class:`pnd.edges.repulsion.Repulsion` between fluid
  and plate particles (the paper's Eq. 4).

Reported per run: ``leaked`` (fluid particles beyond a plate at the end: above
the top plate's height at their x, or below the bottom one's),
``pressure_error`` (|mean interior p - F/spacing| / (F/spacing)), ``gap_dx``
(plate separation / dx) and the wall time (s).

``python -m pnd.validation.closing_plates`` prints the table.
"""
from __future__ import annotations

import math
import time

import numpy as np

import pnd
from pnd import sph
from pnd.edges.body import BodyForce
from pnd.edges.repulsion import Repulsion
from pnd.edges.surface import connect_surface
from pnd.topology import chain_bonds

RHO0 = 1000.0    # kg/m^3 (2D: kg/m^2 per unit depth)
C0 = 1.0         # m/s, the flagship's order of magnitude
NU = 1e-3        # m^2/s: damps the plates' acoustic bounce within the run
DX = 1e-3        # fluid spacing (m)
LOADS = (0.5, 2.0, 8.0)   # plate force per particle, in units of the Eq. 4 maximum A pi / r0


def run(coupling="surface", load=2.0, n_plate=40, layers=16, t_end=2.0, h_over_dx=2.0):
    """One run; ``load`` in units of ``A pi / r0``.  Returns the measures of the module docstring."""
    t0 = time.perf_counter()
    spacing = 1.5 * DX
    Lx = n_plate * spacing
    H = layers * DX
    r0 = DX                                   # Eq. 4 range: the fluid spacing
    B = RHO0 * C0 ** 2 / 7.0
    F_high = 0.3 * B * spacing                # the highest load compresses the fluid by ~4 %
    A = F_high * r0 / (math.pi * LOADS[-1])   # so that LOADS[-1] x A pi / r0 = F_high
    F = load * A * math.pi / r0
    box = pnd.Box((0.0, -H), (Lx, H), periodic=(True, False))
    g = pnd.Graph(2, box)
    nx = int(round(Lx / DX))
    xs = (np.arange(nx) + 0.5) * DX
    ys = (np.arange(layers) - (layers - 1) / 2) * DX
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    xf = np.stack([X.ravel(), Y.ravel()], 1)
    fl = g.add_nodes("fluid", pnd.Fluid, x=xf, m=RHO0 * DX * DX, rho=RHO0)
    y_plate = 0.5 * H + 0.75 * r0
    xp = (np.arange(n_plate) + 0.5) * spacing
    m_p = 50.0 * RHO0 * DX * DX   # heavy plates: they meet the fluid at a few per cent of c0
    plates = {}
    for name, side in (("top", 1.0), ("bottom", -1.0)):
        pl = g.add_nodes(name, pnd.Solid, x=np.stack([xp, np.full(n_plate, side * y_plate)], 1), m=m_p)
        bonds = chain_bonds(n_plate, periodic=True)
        g.connect(pl, "bond", pl, pnd.Hooke(k=50.0 * F / DX), pairs=bonds)
        # second neighbours: bending stiffness (a chain without it wrinkles freely under the fluid)
        second = np.stack([np.arange(n_plate), (np.arange(n_plate) + 2) % n_plate], 1)
        g.connect(pl, "bend", pl, pnd.Hooke(k=50.0 * F / DX), pairs=second)
        g.connect(pl, "load", pl, BodyForce((0.0, -side * F / m_p)))
        if coupling == "surface":
            connect_surface(g, fl, pl, bonds, A=A, r0=r0, rel=f"surface_{name}")
        else:
            g.connect(fl, f"repulsion_{name}", pl, Repulsion(A=A, r0=r0))
        plates[name] = pl
    h = h_over_dx * DX
    sph.fluid(g, fl, h=h, rho0=RHO0, c0=C0, nu=NU, density="continuity", viscosity="morris")
    dt = 0.5 * sph.sph_dt(h, C0, nu=NU, dim=2)
    sim = pnd.Simulation(g, dt=dt)

    def damp(_sim):  # damped settling of the plates: the static balance is what is measured
        for pl in plates.values():
            pl["v"][...] *= 0.98

    sim.add_hook(damp, every=10)
    sim.run(int(np.ceil(t_end / dt)))
    top, bot = plates["top"]["x"][:, 1].mean(), plates["bottom"]["x"][:, 1].mean()
    yf = fl["x"][:, 1]

    def plate_y(pl):  # the plate's height under every fluid particle (linear between its particles, periodic)
        xp_, yp_ = np.mod(pl["x"][:, 0], Lx), pl["x"][:, 1]
        o = np.argsort(xp_)
        return np.interp(np.mod(fl["x"][:, 0], Lx), xp_[o], yp_[o], period=Lx)

    leaked = int(np.count_nonzero((yf > plate_y(plates["top"])) | (yf < plate_y(plates["bottom"]))))
    interior = np.abs(yf - 0.5 * (top + bot)) < 0.25 * (top - bot)
    p_expect = F / spacing
    return {
        "case": f"closing_plates/{coupling}", "load": load, "particles": fl.n + 2 * n_plate, "ticks": sim.tick,
        "leaked": leaked,
        "pressure_error": float(abs(fl["p"][interior].mean() - p_expect) / p_expect) if leaked == 0 else float("nan"),
        "gap_dx": float((top - bot) / DX),
        "wall_time": time.perf_counter() - t0,
    }


if __name__ == "__main__":
    print("coupling, load (x A pi/r0), leaked, pressure error, gap/dx, wall time")
    for coupling in ("surface", "pairs"):
        for load in LOADS:
            r = run(coupling, load)
            print(f"{coupling}, {load:g}, {r['leaked']}, {r['pressure_error']:.2e}, {r['gap_dx']:.2f}, {r['wall_time']:.1f} s")
