"""Reynolds' squeeze film (2D, periodic box): does the fluid-membrane coupling make a lubrication flow?

Two parallel plates of length ``Lp`` (bonded chains of ``Solid`` particles,
``1.3 dx`` apart, the flagship's membrane-to-fluid spacing ratio) are driven
towards each other at a prescribed relative speed ``V`` (kinematic: their
positions and velocities are set every tick).  The box is periodic in x
(``Lx = 3 Lp``) and in y: the fluid (weakly compressible SPH, continuity
density) fills it, between the plates (the film, ``gap0`` thick at the start)
and behind them (a layer ``back * gap0`` thick, joined through the periodic
wrap), so the squeezed fluid leaves through the plate ends into open fluid
(``p ~ 0`` there) and refills the space the plates leave behind them.
(A free-surface layer was tried first: at rest, from round-off, it grew an
instability at these parameters; so did a fully periodic fluid with Morris'
viscosity at ``dt = 0.5 sph_dt``.  The Monaghan form, the flagship's, is
stable and is the default.)  Reynolds (no-slip, incompressible, ``Re << 1``,
gap ``h``):

    F = mu Lp^3 V / h^3                     (force per unit depth on each plate, N/m)
    p(x) = (6 mu V / h^3) (Lp^2/4 - x^2)    (Pa, x from the plates' centre)

The layer behind a plate (``back * gap0`` thick) adds a suction of the same
form with its own thickness: under 4 % of the film's force at the start,
under 0.2 % at the end.

The fluid is held by

* ``coupling="surface"``: :func:`pnd.edges.surface.connect_surface` (Eq. 4 on
  the distance to the plate's segments) plus, with ``no_slip=True``,
  :class:`pnd.sph.SolidViscosity` (``walls=[plates]`` of :func:`pnd.sph.fluid`):
  the flagship's coupling.  ``no_slip=False`` is its free-slip limit.

The gap ``h`` is measured, not assumed: the fluid volume (``sum m / rho``)
between the plates over their middle half, per unit length, i.e. the
thickness of the fluid layer that Reynolds' flux balance ``q(x) = V x`` sees.
(The plate separation is larger by twice the push's stand-off, about
``r0``; ``F`` is also compared against it, ``ratio_sep``.)  The force on a
plate is the sum of the ``f`` its particles receive from the fluid (push
reaction + wall viscosity; the chain's own bonds cancel), averaged over
gap bins.

Parameters in the flagship's spirit: ``mu = 0.1`` Pa s, ``rho0 = 1000``,
``c0 = 1`` m/s, ``h_sph = 2 dx`` (Lucy), Eq. 4 range ``r0 = 1.3 dx``,
``A`` such that the largest push per particle over ``dx`` is 50 Pa (the
flagship's ``A pi / r0`` over a fluid particle's cross-section), plate
particle mass ``2.6 rho0 dx^2`` (the flagship's membrane/fluid mass ratio;
:class:`SolidViscosity` scales with it).  Geometry fixed in metres
(``Lp = 40 mm``, film 12 -> 4 mm); ``dx`` = 2, 1.33, 1 mm puts the gap at
6 -> 2, 9 -> 3, 12 -> 4 dx.  ``V`` gives about 10 Pa at the end
(Reynolds), Mach ~ 0.01, Reynolds number of the outflow ``V Lp / (2 nu) ~ 0.5``.

Reported per run (:func:`run`): per time window (equal steps of separation) ``h/dx``, measured ``F``, Reynolds
``F_R(h)``, ``ratio = F / F_R(h)``; the pressure profile at the gap nearest
``profile_gap`` (nominal: separation less the stand-off at rest) against Reynolds' (``profile_error``: rms difference over the
Reynolds peak; ``profile_ratio``: least-squares amplitude ratio); ``leaked``
(fluid particles that changed sides under a plate, more than 2 dx from its ends, between two samples
0.02 s apart: through the plate), wall time.

Findings (``results/squeeze_film``, dx = 2, 1.33, 1 mm; at a fixed gap in mm the numbers do not
change with dx): no fluid crosses a plate; the force is 1.7-1.9 x Reynolds at h = 9.7 mm
(Lp/h = 4), ~1.0 at 6 mm, 0.6-0.8 at 4.5 mm (it grows as h^-1.6..-1.8, not h^-3); the free-slip
limit carries 1.2 x Reynolds at 9.6 mm and 0.37-0.48 at 4.5-5.8 mm, 5-7 times the continuum
free-slip plug-flow value 4 (h/Lp)^2; the wall term's share (no-slip minus free-slip) is 0.2-0.6
of Reynolds at every dx and scales with the plate particle mass (x4 mass: 0.8-1.6); the film's
pressure is nearly flat, with a jump at the plate ends (rms error against the parabola 0.19 of
its peak at 6 dx, 0.33 at 4.4 dx, 0.57 at 2.8 dx).

``python -m pnd.validation.squeeze_film [--out results/squeeze_film] [--quick]``
runs the study, writes ``squeeze_film.json`` and ``docs/img/squeeze_film.png``;
``python -m pnd.validation.squeeze_film --show results/squeeze_film [--figure]`` reprints the table
(and redraws the figure) from the JSON.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time

import numpy as np

import pnd
from pnd import sph
from pnd.edges.surface import connect_surface
from pnd.topology import chain_bonds

RHO0 = 1000.0          # kg/m^3 (2D: kg/m^2 per unit depth)
C0 = 1.0               # m/s
MU = 0.1               # Pa s
LP = 0.04              # plate length (m)
GAP0 = 0.012           # initial fluid layer thickness (m)
GAP1 = 0.004           # final (m)
P_END = 10.0           # Reynolds' peak pressure at GAP1 (Pa): sets V
P_HOLD = 50.0          # largest Eq. 4 push per particle over dx (Pa)
DXS = (2e-3, 4e-3 / 3, 1e-3)


def reynolds_force(h, V, mu=MU, Lp=LP):
    """Reynolds' squeeze force per unit depth (N/m) on each plate at gap ``h`` (m), approach speed ``V`` (m/s)."""
    return mu * Lp ** 3 * V / np.asarray(h, float) ** 3


def reynolds_pressure(x, h, V, mu=MU, Lp=LP):
    """Reynolds' pressure (Pa) at ``x`` (m, from the centre) in a gap ``h`` (m) closing at ``V`` (m/s)."""
    x = np.asarray(x, float)
    return np.where(np.abs(x) < 0.5 * Lp, 6.0 * mu * V / h ** 3 * (0.25 * Lp ** 2 - x ** 2), 0.0)


def speed(p_end=P_END, h_end=GAP1, mu=MU, Lp=LP):
    """The approach speed V (m/s) for which Reynolds' peak pressure at ``h_end`` is ``p_end``."""
    return p_end * h_end ** 3 / (1.5 * mu * Lp ** 2)


def run(dx=2e-3, coupling="surface", no_slip=True, gap0=GAP0, gap1=GAP1, V=None, h_over_dx=2.0, r0_over_dx=1.3,
        spacing_over_dx=1.3, mass_ratio=2.6, viscosity="monaghan", bins=8, profile_gap=None, settle=1.0,
        out_every=None, dt_factor=0.5, back=3.0, t_startup=None):
    """One closing run; returns the measures of the module docstring (SI units)."""
    t0 = time.perf_counter()
    V = speed(h_end=gap1) if V is None else V
    Lx = 3.0 * LP
    nx = int(round(Lx / dx))
    Lx = nx * dx
    layers = int(round(gap0 / dx))
    r0 = r0_over_dx * dx
    A = P_HOLD * dx * r0 / math.pi
    xc = 0.5 * Lx
    y_plate0 = 0.5 * (layers - 1) * dx + r0          # the gap's outer rows at r0 from the plates: no push at rest
    n_back = int(round(back * gap0 / dx))
    Ly = 2.0 * (y_plate0 + r0) + (n_back - 1) * dx  # the back rows continue the lattice through the periodic wrap
    box = pnd.Box((0.0, -0.5 * Ly), (Lx, 0.5 * Ly), periodic=(True, True))
    g = pnd.Graph(2, box)
    xs = (np.arange(nx) + 0.5) * dx
    ys = [(np.arange(layers) - (layers - 1) / 2) * dx, y_plate0 + r0 + np.arange(n_back) * dx]
    X, Y = np.meshgrid(xs, np.concatenate(ys), indexing="ij")
    xf = np.stack([X.ravel(), Y.ravel()], 1)
    # outside the plates' length, one row where the plates are (the band between the gap and the back lattices)
    xo = xs[np.abs(xs - xc) > 0.5 * LP + r0]
    for side in (1.0, -1.0):
        xf = np.concatenate([xf, np.stack([xo, np.full(xo.size, side * y_plate0)], 1)])
    xf[:, 1] = np.mod(xf[:, 1] + 0.5 * Ly, Ly) - 0.5 * Ly
    fl = g.add_nodes("fluid", pnd.Fluid, x=xf, m=RHO0 * dx * dx, rho=RHO0)
    n_p = int(round(LP / (spacing_over_dx * dx))) + 1
    xp = xc + (np.arange(n_p) - (n_p - 1) / 2) * (LP / (n_p - 1))
    m_p = mass_ratio * RHO0 * dx * dx
    h = h_over_dx * dx
    dt = dt_factor * sph.sph_dt(h, C0, nu=MU / RHO0, dim=2)
    plates = {}
    bonds = chain_bonds(n_p)
    for name, side in (("top", 1.0), ("bottom", -1.0)):
        pl = g.add_nodes(name, pnd.Solid, x=np.stack([xp, np.full(n_p, side * y_plate0)], 1), m=m_p)
        k = 0.02 * m_p / dt ** 2  # within the step's limit (the plates are kinematic: the springs carry no load)
        g.connect(pl, "bond", pl, pnd.Hooke(k=k), pairs=bonds)
        second = np.stack([np.arange(n_p - 2), np.arange(2, n_p)], 1)
        g.connect(pl, "bend", pl, pnd.Hooke(k=k), pairs=second)
        if coupling == "surface":
            connect_surface(g, fl, pl, bonds, A=A, r0=r0, rel=f"surface_{name}")
        else:
            raise ValueError(f"squeeze_film: unknown coupling {coupling!r}")
        plates[name] = pl
    walls = list(plates.values()) if no_slip else []
    mu_sph = MU
    if viscosity == "monaghan":
        mu_sph = MU / sph.lattice_viscosity_factor("monaghan", kernel="lucy", dim=2, h_over_dx=h_over_dx)
    sph.fluid(g, fl, h=h, rho0=RHO0, c0=C0, mu=mu_sph, density="continuity", viscosity=viscosity, walls=walls)
    sim = pnd.Simulation(g, dt=dt)
    t_close = (gap0 - gap1) / V
    t_end = settle + t_close
    rec = {"t": [], "sep": [], "gap": [], "F": [], "p_ref": [], "p_film": []}
    state = {}
    prof = {}
    every = out_every or max(1, int(round(0.02 / dt)))

    def place(t):
        s = max(0.0, t - settle)
        y = y_plate0 - 0.5 * V * s
        vy = 0.5 * V if t >= settle else 0.0
        for name, side in (("top", 1.0), ("bottom", -1.0)):
            pl = plates[name]
            pl["x"][:, 0] = xp
            pl["x"][:, 1] = side * y
            pl["v"][:, 0] = 0.0
            pl["v"][:, 1] = -side * vy
        return 2.0 * y

    def hook(_sim):
        t = _sim.tick * dt
        if _sim.tick % every == 0:
            xf, yf = np.mod(fl["x"][:, 0] - xc + 0.5 * Lx, Lx) - 0.5 * Lx, fl["x"][:, 1]
            ytop = plates["top"]["x"][:, 1].mean()
            ybot = plates["bottom"]["x"][:, 1].mean()
            # leaks: a particle under a plate's length (2 dx from its ends) that changed sides since the last sample
            under = np.abs(xf) < 0.5 * LP - 2 * dx
            side = (yf < ytop) & (yf > ybot)
            if state:
                crossed = under & state["under"] & (side != state["side"])
                state["leaked"] += int(np.count_nonzero(crossed))
            state.update(under=under, side=side, leaked=state.get("leaked", 0))
            mid = (np.abs(xf) < 0.25 * LP) & (yf < ytop) & (yf > ybot)
            gap = float((fl["m"][mid] / fl["rho"][mid]).sum() / (0.5 * LP))
            F = 0.5 * (plates["top"]["f"][:, 1].sum() - plates["bottom"]["f"][:, 1].sum())
            rec["t"].append(t)
            rec["sep"].append(ytop - ybot)
            rec["gap"].append(gap)
            rec["F"].append(float(F))
            h_nom = ytop - ybot - 2.0 * r0 + dx   # the separation less the stand-off at rest
            # the reference pressure: the fluid behind the plates (the film's exits open into it)
            behind = (np.abs(xf) < 0.5 * LP) & ~side
            p_ref = float(fl["p"][behind].mean())
            rec["p_ref"].append(p_ref)
            rec["p_film"].append(float(fl["p"][(np.abs(xf) < 0.5 * LP) & side].mean()))
            if profile_gap is not None and t > settle and abs(h_nom - profile_gap) < 0.05 * profile_gap:
                ins = (np.abs(xf) < 0.5 * LP + 2 * dx) & side
                prof.setdefault("x", []).append(xf[ins].copy())
                prof.setdefault("p", []).append(fl["p"][ins] - p_ref)
                prof.setdefault("gap", []).append(gap)
        place((_sim.tick + 0) * dt)

    place(0.0)
    sim.add_hook(hook, every=1)
    n = int(np.ceil(t_end / dt))
    sim.run(n)
    wall = time.perf_counter() - t0
    t = np.array(rec["t"])
    gap = np.array(rec["gap"])
    sep = np.array(rec["sep"])
    F = np.array(rec["F"])
    p_ref, p_film = np.array(rec["p_ref"]), np.array(rec["p_film"])
    # gap bins after the start-up (one viscous time h^2/nu past the start of the motion)
    ok = t > settle + (min(0.25 * t_close, GAP0 ** 2 * RHO0 / MU) if t_startup is None else t_startup)
    edges = np.linspace(t[ok].min(), t[ok].max() + 1e-12, bins + 1)   # equal time windows: equal steps of separation
    table = []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = ok & (t >= a) & (t < b)
        if not sel.any():
            continue
        hm, sm, Fm = gap[sel].mean(), sep[sel].mean(), F[sel].mean()
        dp = float((p_film[sel] - p_ref[sel]).mean())   # the film's mean excess pressure (Pa); Reynolds: F_R / Lp
        table.append({"h": float(hm), "h_dx": float(hm / dx), "sep_dx": float(sm / dx), "F": float(Fm),
                      "F_std": float(F[sel].std()), "F_R": float(reynolds_force(hm, V)),
                      "ratio": float(Fm / reynolds_force(hm, V)), "ratio_sep": float(Fm / reynolds_force(sm, V)),
                      "dp_film": dp, "dp_ratio": float(dp * LP / reynolds_force(hm, V))})
    leaked = state["leaked"]
    out = {"case": f"squeeze_film/{coupling}{'' if no_slip else '/free_slip'}/{viscosity}", "dx": dx, "V": V,
           "mu": MU, "Lp": LP, "particles": fl.n + 2 * n_p, "ticks": sim.tick, "dt": dt,
           "Re": RHO0 * V * LP / (2 * MU),
           "Mach": V * LP / (2 * gap1) / C0, "leaked": leaked, "bins": table, "wall_time": wall,
           "mass_ratio": mass_ratio}
    if prof:
        x = np.concatenate(prof["x"])
        p = np.concatenate(prof["p"])
        hp = float(np.mean(prof["gap"]))
        nb = 16
        be = np.linspace(-0.5 * LP, 0.5 * LP, nb + 1)
        xm = 0.5 * (be[1:] + be[:-1])
        pm = np.array([p[(x >= a) & (x < b)].mean() if ((x >= a) & (x < b)).any() else np.nan
                       for a, b in zip(be[:-1], be[1:])])
        pr = reynolds_pressure(xm, hp, V)
        good = np.isfinite(pm)
        out["profile"] = {"h": hp, "h_dx": hp / dx, "x": xm.tolist(), "p": pm.tolist(), "p_R": pr.tolist(),
                          "error": float(np.sqrt(np.mean((pm[good] - pr[good]) ** 2)) / pr.max()),
                          "ratio": float((pm[good] * pr[good]).sum() / (pr[good] ** 2).sum())}
        out["profile_error"] = out["profile"]["error"]
        out["profile_ratio"] = out["profile"]["ratio"]
    return out


def study(dxs=DXS, quick=False):
    """The runs of the study: the flagship's coupling (surface + SolidViscosity) and its free-slip limit at every ``dx``."""
    runs = []
    for dx in dxs[:1] if quick else dxs:
        for no_slip in (True, False):
            runs.append(run(dx=dx, no_slip=no_slip, profile_gap=3 * DXS[0]))
            print(_line(runs[-1]), flush=True)
    return runs


def _line(r):
    s = ", ".join(f"{b['h_dx']:.2f}dx:{b['ratio']:.3f}" for b in r["bins"])
    pe = f", profile err {r['profile_error']:.2f} ratio {r['profile_ratio']:.3f} at {r['profile']['h_dx']:.2f}dx" \
        if "profile" in r else ""
    return (f"{r['case']} dx={r['dx'] * 1e3:.2f} mm m_p/m_f={r['mass_ratio']:.2f}: F/F_R at gap {s}; leaked {r['leaked']}"
            f"{pe}; {r['wall_time']:.1f} s")


def figure(runs, path):
    """Force against gap (with Reynolds), force over Reynolds (and the wall term's share), pressure profiles."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.3))
    hh = np.linspace(GAP1 * 0.9, GAP0, 100)
    V = runs[0]["V"]
    a.loglog(hh * 1e3, reynolds_force(hh, V), "k-", label="Reynolds  $\\mu L_p^3 V/h^3$")
    colors = {}
    for r in runs:
        col = colors.setdefault(r["dx"], f"C{len(colors)}")
        free = "free_slip" in r["case"]
        h = np.array([q["h"] for q in r["bins"]])
        F = np.array([q["F"] for q in r["bins"]])
        lab = f"{'free-slip' if free else 'no-slip'}, dx = {r['dx'] * 1e3:.2f} mm"
        a.loglog(h * 1e3, np.maximum(F, 1e-9), "s--" if free else "o-", color=col, ms=3, mfc="none" if free else col,
                 label=lab)
        b.plot(h * 1e3, F / reynolds_force(h, V), "s--" if free else "o-", color=col, ms=3, mfc="none" if free else col,
               label=lab)
    for dx, col in colors.items():
        ns = [r for r in runs if r["dx"] == dx and "free_slip" not in r["case"]]
        fs = [r for r in runs if r["dx"] == dx and "free_slip" in r["case"]]
        if ns and fs:
            h = np.array([q["h"] for q in ns[0]["bins"]])
            d = [(p["F"] - q["F"]) / p["F_R"] for p, q in zip(ns[0]["bins"], fs[0]["bins"])]
            b.plot(h[:len(d)] * 1e3, d, ":", color=col, lw=2, label=f"no-slip minus free-slip, dx = {dx * 1e3:.2f} mm")
    b.axhline(1.0, color="k", lw=0.8)
    a.set_xlabel("fluid layer thickness h (mm)")
    a.set_ylabel("force per unit depth on a plate (N/m)")
    a.set_title(f"squeeze film, Lp = {LP * 1e3:.0f} mm, V = {V * 1e3:.2f} mm/s, mu = {MU} Pa s", fontsize=9)
    a.legend(fontsize=6)
    b.set_xlabel("fluid layer thickness h (mm)")
    b.set_ylabel("F / Reynolds")
    b.set_title("measured over Reynolds (dotted: the wall term's share)", fontsize=9)
    b.legend(fontsize=6)
    for r in runs:
        if "profile" not in r or "free_slip" in r["case"]:
            continue
        pr = r["profile"]
        col = colors[r["dx"]]
        c.plot(np.array(pr["x"]) * 1e3, pr["p"], "o-", ms=3, color=col,
               label=f"no-slip, dx = {r['dx'] * 1e3:.2f} mm (h = {pr['h_dx']:.1f} dx)")
        c.plot(np.array(pr["x"]) * 1e3, pr["p_R"], "-", color=col, lw=0.8)
    c.set_xlabel("x (mm)")
    c.set_ylabel("p - p(behind the plates) (Pa)")
    c.set_title("film pressure, nominal gap 6 mm (thin: Reynolds at measured h)", fontsize=9)
    c.legend(fontsize=6)
    fig.tight_layout()
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def show(folder):
    with open(os.path.join(folder, "squeeze_film.json")) as fh:
        runs = json.load(fh)["runs"]
    for r in runs:
        print(_line(r))
        for q in r["bins"]:
            print(f"    h = {q['h_dx']:.2f} dx = {q['h'] * 1e3:.2f} mm (sep {q['sep_dx']:.2f} dx): F = {q['F']:.4g} N/m, "
                  f"Reynolds {q['F_R']:.4g}, ratio {q['ratio']:.3f} (on separation {q['ratio_sep']:.3f}); "
                  f"film excess pressure x Lp / F_R {q.get('dp_ratio', float('nan')):.3f}")
    return 0


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--show" in argv:
        folder = argv[argv.index("--show") + 1]
        if "--figure" in argv:  # redraw the figure from the saved runs
            with open(os.path.join(folder, "squeeze_film.json")) as fh:
                figure(json.load(fh)["runs"], "docs/img/squeeze_film.png")
        return show(folder)
    out = argv[argv.index("--out") + 1] if "--out" in argv else "results/squeeze_film"
    runs = study(quick="--quick" in argv)
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "squeeze_film.json"), "w") as fh:
        json.dump({"runs": runs}, fh, indent=1)
    figure(runs, "docs/img/squeeze_film.png")
    return show(out)


if __name__ == "__main__":
    raise SystemExit(main())
