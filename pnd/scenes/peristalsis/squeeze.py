"""Why one action does not close a section of the 3D tube: one section squeezed against an open one.

The scene is the ``paper`` preset's tube cut to two sections (0.12 m, 20 rings of 25 particles,
periodic along its axis): section 0 is contracted from rest with the paper's force (f0 on each of
its 250 particles, 0.1 N in all) while section 1 stays open, so the fluid can leave the squeezed
section at both of its ends.  That is easier than in a wave, where the section behind the
contraction is still closed, so what it cannot do here a wave cannot do either.

Variants (everything else is the ``paper`` preset):

* ``dry``: no fluid; how fast the membrane alone (springs, bending, damping, stop) closes;
* ``free_slip``: the fluid without the no-slip wall term (``wall_viscosity=False``);
* ``no_slip``: the paper's coupling (surface Eq. 4 and the Eq. 2-type wall viscosity), fluid at
  the preset's 4.2 mm;
* ``no_slip_fine``: the same at 2.8 mm (h, the fluid's clearance and the Eq. 4 range scaled with
  it, dt by the acoustic limit): does the closure change with the fluid's resolution?

Each records, every 50 ticks, section 0's mean membrane radius over its rest radius (the
baseline's ``min_radius_over_R`` measure), the same for its end and middle rings, and the fluid
particles outside the membrane (ray parity, :func:`geometry.leaked_ray`).  The lubrication
estimate for a uniform cylinder of length ``Ls`` squeezed by ``F`` with outflow at both ends,

    da/dt = -F a^2 / ((8/3) pi mu Ls^3)         (m/s),

is integrated for comparison: an upper bound on the closing speed of a no-slip, incompressible,
resolved flow under the whole drive (the membrane's own forces only slow it).

``wall_friction`` measures the wall term alone: the same tube, held in place, with a body force
along the axis; its steady mean velocity against Poiseuille's ``g R^2 / (8 nu)`` for a no-slip wall
at the membrane radius.

    python -m pnd.scenes.peristalsis.squeeze --out results/squeeze [--seconds 3] [--no-fine]
    python -m pnd.scenes.peristalsis.squeeze --out results/squeeze --diagnostics --seconds 2
    python -m pnd.scenes.peristalsis.squeeze --out results/squeeze --walls

writes ``squeeze.json`` and ``squeeze.png`` (closure against time; rings at 1 s), resp.
``diagnostics.json`` (the no-slip variant with each change of :data:`DIAGNOSTICS`), resp. ``walls.json``
and ``walls.png`` (each contraction and wall model of :data:`WALLS`).
"""
from __future__ import annotations

import json
import math
import os
import time

import numpy as np

from pnd.scenes.peristalsis.baseline import section_radii

SHORT = {"length": 0.12, "n_along": 20, "n_sections": 2, "n_fluid": 0}
"""The two-section cut of the ``paper`` tube (m, rings, sections; ``n_fluid = 0``: fill the lumen)."""
AXIS_SOLID = {"contraction": "axis", "wall_viscosity": True, "surface_friction": False, "density_tolerance": 0.1}
"""The coupling every variant starts from, whatever the ``paper`` preset's own: the paper's force towards the axis
and ``SolidViscosity`` over h (the paper preset of 2026-12-17 morning, which the committed ``squeeze.json`` and
``diagnostics.json`` measure)."""
PAPER_SPACING = 4.2e-3   # m, the paper preset's fluid spacing
EVERY = 50               # ticks between samples


def variant_overrides(name: str) -> dict:
    """The preset overrides of variant ``name`` (see the module docstring)."""
    base = dict(SHORT, **AXIS_SOLID)
    if name == "dry":
        return dict(base, fluid=False)
    if name == "free_slip":
        return dict(base, wall_viscosity=False)
    if name == "no_slip":
        return base
    if name == "no_slip_fine":
        s = 2.8e-3
        f = s / PAPER_SPACING
        # dt = 1/1500 s: the acoustic limit 0.25 (h/2)/c0 at h = 6 mm, and a whole divisor of dT = 1 s
        return dict(base, fluid_spacing=s, h=9e-3 * f, fluid_gap=3.3e-3 * f, r_rep=3e-3 * f, dt=1.0 / 1500)
    raise ValueError(f"squeeze: unknown variant {name!r}; valid: dry, free_slip, no_slip, no_slip_fine")


VARIANTS = ("dry", "free_slip", "no_slip", "no_slip_fine")

DIAGNOSTICS = {
    "no_slip": {},
    "angle_1e-4": {"bend_around": 0.0, "bend_angle": 1e-4},
    "angle_3e-4": {"bend_around": 0.0, "bend_angle": 3e-4},
    "angle_1e-3": {"bend_around": 0.0, "bend_angle": 1e-3},
    "around_x10": {"bend_around": 0.18},
    "mu_0.01": {"mu": 0.01},
}
"""The ``--diagnostics`` runs: the no-slip variant with one preset parameter changed each (J, N/m, Pa s)."""


WALLS = {
    "axis_solid_viscosity": {},
    "axis_free_slip": {"wall_viscosity": False},
    "axis_surface_friction": {"wall_viscosity": False, "surface_friction": True},
    "hoop_solid_viscosity": {"contraction": "hoop"},
    "hoop_free_slip": {"contraction": "hoop", "wall_viscosity": False},
    "hoop_surface_friction": {"contraction": "hoop", "wall_viscosity": False, "surface_friction": True},
    "hoop_surface_friction_x2.5": {"contraction": "hoop", "wall_viscosity": False, "surface_friction": True,
                                   "friction_scale": 2.5},
}
"""The ``--walls`` runs: the no-slip variant with each contraction (``axis``: the paper's force towards the
axis; ``hoop``: the same force on a round ring as tension along the rings) and wall model (``SolidViscosity``
over ``h``, none, the surface friction of :mod:`pnd.edges.surface_friction`), every run with the density
guard at 0.2 so that each reaches its end (the largest density excess is recorded)."""
WALL_POISEUILLE = ("axis_solid_viscosity", "axis_surface_friction", "hoop_surface_friction_x2.5")
"""The wall models whose straight-tube Poiseuille flux ``--walls`` measures (the contraction does not matter there)."""


def lubrication_radius(t, a0: float, force: float, mu: float, ls: float):
    """Radius (m) at times ``t`` (s) of a uniform cylinder (rest radius ``a0``, m; length ``ls``, m)
    squeezed by ``force`` (N) with outflow at both ends through fluid of viscosity ``mu`` (Pa s):
    ``1/a = 1/a0 + F t / ((8/3) pi mu Ls^3)`` (no-slip lubrication, incompressible)."""
    t = np.asarray(t, dtype=float)
    return 1.0 / (1.0 / a0 + force * t / ((8.0 / 3.0) * math.pi * mu * ls ** 3))


def _ring_radius(xm, m):
    return float(np.sqrt(xm[m, 1] ** 2 + xm[m, 2] ** 2).mean())


def _force_budget(sc, sel) -> dict:
    """Radial force (N, + outwards) on the membrane particles ``sel`` from each physics edge step, evaluated
    on the present state one step at a time (the surface push and reaction after the contact they read)."""
    mem, fl = sc.membrane, sc.fluid
    xm = mem["x"][sel]
    rad = np.zeros_like(xm)
    rr = np.sqrt(xm[:, 1] ** 2 + xm[:, 2] ** 2)
    rad[:, 1], rad[:, 2] = xm[:, 1] / rr, xm[:, 2] / rr
    steps = [st for st in sc.sim.plan.steps if st.clock == "physics" and st.phase == "edges"]
    contact = [st for st in steps if "contact" in str(st.target)]
    f_mem, f_fl = mem["f"].copy(), None if fl is None else fl["f"].copy()
    out = {}
    for st in steps:
        mem["f"][:] = 0.0
        if fl is not None:
            fl["f"][:] = 0.0
        if any(w in str(st.target) for w in ("push", "reaction")):
            for c in (c for s_ in contact for c in s_.calls):
                c()
        for c in st.calls:
            c()
        out[str(st.target)] = float((mem["f"][sel] * rad).sum())
    mem["f"][:] = f_mem
    if fl is not None:
        fl["f"][:] = f_fl
    return out


def squeeze(variant: str, seconds: float = 3.0, snapshot_at: float = 1.0, extra: dict | None = None) -> dict:
    """Run one variant for ``seconds`` (s) of contraction; returns its time series and a snapshot.

    Keys: ``t_s``, ``radius_over_R`` (section 0), ``end_ring_over_R`` (mean of its two end rings),
    ``middle_ring_over_R``, ``leaked`` (per sample), ``volume_over_rest`` (section 0's enclosed volume over
    its rest volume), ``fluid_in_section`` (fluid particles within its span over their number at the start),
    ``density_excess_max`` (largest ``|rho/rho0 - 1|``), ``fluid_particles``, ``fluid_spacing_m``,
    ``wall_s``, ``ms_per_tick``, ``pressure_section_Pa`` / ``pressure_open_Pa`` (mean fluid pressure
    in section 0 and in section 1 per sample), and ``snapshot`` (membrane and nearby fluid positions of
    the end and middle rings at ``snapshot_at`` s, m, and ``force_budget_N``: the radial force on
    section 0 of each edge kind).  ``extra``: further preset overrides."""
    from pnd.scenes.peristalsis.scene import build

    t0 = time.perf_counter()
    sc = build("paper", **(variant_overrides(variant) | dict(extra or {})))
    p = sc.preset
    sel = sc.section == 0
    xs_mem = np.asarray(sc.rest["membrane.x"])[:, 0]
    spans = [(xs_mem[sc.section == k].min(), xs_mem[sc.section == k].max()) for k in (0, 1)]
    rings = np.unique(sc.ring[sel])
    ends = (sc.ring == rings[0]) | (sc.ring == rings[-1])
    middle = sc.ring == rings[len(rings) // 2]
    rest = section_radii(p, sc.section, np.asarray(sc.rest["membrane.x"]))[0]
    rest_end = _ring_radius(np.asarray(sc.rest["membrane.x"]), ends)
    rest_mid = _ring_radius(np.asarray(sc.rest["membrane.x"]), middle)
    out: dict = {k: [] for k in ("t_s", "radius_over_R", "end_ring_over_R", "middle_ring_over_R", "leaked",
                                 "pressure_section_Pa", "pressure_open_Pa", "volume_over_rest", "fluid_in_section",
                                 "density_excess_max")}
    v_rest = float(sc.section_volumes()[0])
    n_in0: list = []  # the fluid particles in section 0 at the first sample
    snap = None

    def sample(t):
        xm = sc.membrane["x"]
        out["t_s"].append(round(t, 6))
        out["radius_over_R"].append(float(section_radii(p, sc.section, xm)[0] / rest))
        out["end_ring_over_R"].append(_ring_radius(xm, ends) / rest_end)
        out["middle_ring_over_R"].append(_ring_radius(xm, middle) / rest_mid)
        out["leaked"].append(int(sc.leaked()))
        out["volume_over_rest"].append(float(sc.section_volumes()[0]) / v_rest)
        if sc.fluid is None:
            out["fluid_in_section"].append(None)
            out["density_excess_max"].append(None)
        else:
            xf0 = sc.fluid["x"][:, 0]
            n_in = int(((xf0 >= spans[0][0]) & (xf0 <= spans[0][1])).sum())
            if not n_in0:
                n_in0.append(n_in)
            out["fluid_in_section"].append(n_in / max(n_in0[0], 1))
            out["density_excess_max"].append(float(np.abs(sc.fluid["rho"] / p.rho0 - 1.0).max()))
        for key, (lo, hi) in zip(("pressure_section_Pa", "pressure_open_Pa"), spans):
            if sc.fluid is None:
                out[key].append(None)
                continue
            xf = sc.fluid["x"][:, 0]
            inside = (xf >= lo) & (xf <= hi)
            out[key].append(float(sc.fluid["p"][inside].mean()) if inside.any() else None)

    def take_snapshot():
        xm = sc.membrane["x"]
        res = {}
        for name, m in (("end", sc.ring == rings[0]), ("middle", middle)):
            xr = xm[m, 0].mean()
            res[name] = {"membrane_yz": xm[m, 1:].tolist()}
            if sc.fluid is not None:
                near = np.abs(sc.fluid["x"][:, 0] - xr) < 0.5 * p.fluid_spacing + 1e-12
                res[name]["fluid_yz"] = sc.fluid["x"][near, 1:].tolist()
        res["force_budget_N"] = _force_budget(sc, sel)
        return res

    sc.apply(0)
    sample(0.0)
    n = int(round(seconds / p.dt))
    k_snap = int(round(snapshot_at / p.dt))
    t_run = time.perf_counter()
    done = 0
    while done < n:
        m = min(EVERY, n - done)
        sc.sim.run(m)
        done += m
        sample(done * p.dt)
        if snap is None and done >= k_snap:
            snap = take_snapshot()
    run_s = time.perf_counter() - t_run
    out.update(variant=variant, fluid_particles=0 if sc.fluid is None else int(sc.fluid.n),
               fluid_spacing_m=None if sc.fluid is None else p.fluid_spacing, dt_s=p.dt,
               rest_radius_m=float(rest), section_length_m=p.section_length, force_N=float(sel.sum() * p.f0),
               mu_Pa_s=p.mu, wall_s=time.perf_counter() - t0, ms_per_tick=run_s / max(n, 1) * 1e3,
               snapshot_t_s=snapshot_at, snapshot=snap)
    return out


def wall_friction(seconds: float = 8.0, u_target: float = 5e-3, extra: dict | None = None) -> dict:
    """Mean axial fluid velocity (m/s) of the two-section tube driven by a body force along its axis,
    the membrane held by stiff tethers, against the no-slip Poiseuille mean ``g R^2 / (8 nu)`` = ``u_target``
    (m/s) at the membrane's radius R; the body force is chosen to give ``u_target``.  ``seconds`` (s)
    must cover a few viscous times ``R^2 / nu`` (6 s at the paper's parameters).  ``extra``: further preset
    overrides (e.g. the wall model)."""
    from pnd.scenes.peristalsis.scene import build

    sc = build("paper", **(dict(SHORT, k_tether=20.0, **AXIS_SOLID) | dict(extra or {})))
    p = sc.preset
    nu = p.mu / p.rho0
    g = 8.0 * nu * u_target / p.radius ** 2
    fl = sc.fluid

    def kick(sim):  # a uniform body force, applied as a velocity kick each tick
        fl["v"][:, 0] += g * p.dt

    sc.sim.add_hook(kick, every=1, name="body force")
    n = int(round(seconds / p.dt))
    series = []
    done = 0
    while done < n:
        m = min(250, n - done)
        sc.sim.run(m)
        done += m
        series.append([done * p.dt, float(fl["v"][:, 0].mean())])
    r = np.sqrt(fl["x"][:, 1] ** 2 + fl["x"][:, 2] ** 2)
    return {"g_m_s2": g, "poiseuille_mean_m_s": u_target, "mean_m_s": series[-1][1],
            "mean_over_poiseuille": series[-1][1] / u_target, "series": series,
            "fluid_outer_radius_over_R": float(r.max() / p.radius),
            "membrane_drift_m_s": float(np.abs(sc.membrane["v"][:, 0]).mean())}


def plot(results: dict, path: str) -> str:
    """Closure against time for every variant with the lubrication bound, and the rings at the snapshot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = results["variants"]
    fig = plt.figure(figsize=(13, 4.2))
    ax = fig.add_subplot(1, 3, 1)
    colors = {"dry": "0.5", "free_slip": "tab:green", "no_slip": "tab:red", "no_slip_fine": "tab:purple"}
    for name, r in runs.items():
        ax.plot(r["t_s"], r["radius_over_R"], c=colors.get(name), label=name.replace("_", " "))
        ax.plot(r["t_s"], r["middle_ring_over_R"], c=colors.get(name), ls=":", lw=1)
    ref = runs.get("no_slip") or next(iter(runs.values()))
    t = np.linspace(0, ref["t_s"][-1], 200)
    a = lubrication_radius(t, ref["rest_radius_m"], ref["force_N"], ref["mu_Pa_s"], ref["section_length_m"])
    ax.plot(t, a / ref["rest_radius_m"], "k--", lw=1, label="lubrication bound")
    ax.axhline(0.15, c="0.7", lw=0.8)
    ax.set_xlabel("time since contraction (s)")
    ax.set_ylabel("section 0 mean radius / R (dotted: middle ring)")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    for k, name in enumerate(("no_slip", "free_slip")):
        r = runs.get(name)
        if not r or not r.get("snapshot"):
            continue
        ax = fig.add_subplot(1, 3, 2 + k)
        for ring, c in (("end", "tab:red"), ("middle", "tab:blue")):
            s = r["snapshot"][ring]
            ym = np.asarray(s["membrane_yz"]) * 1e3
            ax.plot(np.r_[ym[:, 0], ym[:1, 0]], np.r_[ym[:, 1], ym[:1, 1]], "o-", c=c, ms=3, lw=1,
                    label=f"{ring} ring")
            if s.get("fluid_yz"):
                yf = np.asarray(s["fluid_yz"]) * 1e3
                ax.scatter(yf[:, 0], yf[:, 1], s=5, c=c, alpha=0.4)
        ax.set_aspect("equal")
        ax.set_title(f"{name.replace('_', ' ')} at {r['snapshot_t_s']:g} s (mm)", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m pnd.scenes.peristalsis.squeeze", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="directory for squeeze.json and squeeze.png")
    ap.add_argument("--seconds", type=float, default=3.0, help="contraction time per variant (s)")
    ap.add_argument("--no-fine", action="store_true", help="leave out the 2.8 mm variant (the slowest, ~1 min)")
    ap.add_argument("--no-friction", action="store_true", help="leave out the wall-friction (Poiseuille) run")
    ap.add_argument("--walls", action="store_true",
                    help="instead: each contraction and wall model of WALLS, and their Poiseuille flux, into walls.json "
                         "and walls.png")
    ap.add_argument("--diagnostics", action="store_true",
                    help="instead: the no-slip variant with each change of DIAGNOSTICS (ring bending, stiffer "
                         "around springs, lower viscosity), into diagnostics.json")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    if a.walls:
        return _walls(a.out, a.seconds)
    if a.diagnostics:
        diag = {}
        for name, extra in DIAGNOSTICS.items():
            try:
                r = squeeze("no_slip", a.seconds, extra=extra)
            except Exception as e:  # a guard that stops a run is a result here, not a failure
                diag[name] = {"overrides": extra, "stopped": str(e).splitlines()[0]}
                print(f"{name:<12} stopped: {diag[name]['stopped'][:100]}", flush=True)
                continue
            snap = r.pop("snapshot", None) or {}
            diag[name] = dict(r, overrides=extra, force_budget_N=snap.get("force_budget_N"))
            i1 = min(int(np.searchsorted(r["t_s"], 1.0)), len(r["t_s"]) - 1)
            print(f"{name:<12} R({r['t_s'][i1]:g} s) = {r['radius_over_R'][i1]:.3f}  R(end) = "
                  f"{r['radius_over_R'][-1]:.3f}  leaked max {max(r['leaked'])}", flush=True)
        with open(os.path.join(a.out, "diagnostics.json"), "w") as f:
            json.dump({"seconds": a.seconds, "runs": diag}, f, indent=1)
        return 0
    names = [v for v in VARIANTS if not (a.no_fine and v == "no_slip_fine")]
    res: dict = {"seconds": a.seconds, "variants": {}}
    for v in names:
        r = squeeze(v, a.seconds)
        res["variants"][v] = r
        i1 = min(int(np.searchsorted(r["t_s"], 1.0)), len(r["t_s"]) - 1)
        print(f"{v:<13} R({r['t_s'][i1]:g} s) = {r['radius_over_R'][i1]:.3f}  R(end) = {r['radius_over_R'][-1]:.3f}  "
              f"middle ring (end) = {r['middle_ring_over_R'][-1]:.3f}  leaked max {max(r['leaked'])}  "
              f"({r['fluid_particles']} fluid, {r['ms_per_tick']:.1f} ms/tick)", flush=True)
    ref = res["variants"].get("no_slip") or next(iter(res["variants"].values()))
    lub = lubrication_radius([1.0, a.seconds], ref["rest_radius_m"], ref["force_N"], ref["mu_Pa_s"],
                             ref["section_length_m"]) / ref["rest_radius_m"]
    res["lubrication_over_R"] = {"1.0": float(lub[0]), str(a.seconds): float(lub[1])}
    print(f"lubrication bound: R(1 s) = {lub[0]:.3f}, R({a.seconds:g} s) = {lub[1]:.3f}")
    if not a.no_friction:
        w = wall_friction()
        res["wall_friction"] = w
        print(f"wall friction: mean axial velocity {w['mean_m_s'] * 1e3:.2f} mm/s against no-slip Poiseuille "
              f"{w['poiseuille_mean_m_s'] * 1e3:.2f} mm/s ({w['mean_over_poiseuille']:.2f} x)")
    with open(os.path.join(a.out, "squeeze.json"), "w") as f:
        json.dump(res, f, indent=1)
    print("wrote", plot(res, os.path.join(a.out, "squeeze.png")))
    return 0


def _walls(out: str, seconds: float) -> int:
    runs = {}
    for name, extra in WALLS.items():
        r = squeeze("no_slip", seconds, extra=dict(extra, density_tolerance=0.2))
        r.pop("snapshot", None)
        runs[name] = dict(r, overrides=extra)
        i1 = min(int(np.searchsorted(r["t_s"], 1.0)), len(r["t_s"]) - 1)
        print(f"{name:<28} R(1 s) = {r['radius_over_R'][i1]:.3f}  R(end) = {r['radius_over_R'][-1]:.3f}  middle ring "
              f"{r['middle_ring_over_R'][-1]:.3f}  volume {r['volume_over_rest'][-1]:.3f}  fluid left "
              f"{r['fluid_in_section'][-1]:.3f}  |rho/rho0-1| max {max(r['density_excess_max']):.3f}  leaked max "
              f"{max(r['leaked'])}", flush=True)
    flux = {}
    for name in WALL_POISEUILLE:
        w = wall_friction(extra=WALLS[name])
        flux[name] = {k: w[k] for k in ("mean_over_poiseuille", "fluid_outer_radius_over_R", "series")}
        print(f"{name:<28} Poiseuille: mean velocity {w['mean_over_poiseuille']:.2f} x no-slip", flush=True)
    with open(os.path.join(out, "walls.json"), "w") as f:
        json.dump({"seconds": seconds, "runs": runs, "poiseuille": flux}, f, indent=1)
    print("wrote", plot_walls(runs, os.path.join(out, "walls.png")))
    return 0


def plot_walls(runs: dict, path: str) -> str:
    """Mean radius, middle ring and enclosed volume of the squeezed section against time, per wall run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(13, 4.0), sharex=True)
    for name, r in runs.items():
        ls = "-" if name.startswith("hoop") else "--"
        for ax, key in zip(axs, ("radius_over_R", "middle_ring_over_R", "volume_over_rest")):
            ax.plot(r["t_s"], r[key], ls, label=name.replace("_", " "))
    for ax, title in zip(axs, ("section mean radius / R", "middle ring radius / R", "enclosed volume / rest")):
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("time since contraction (s)")
        ax.set_ylim(0, 1.05)
        ax.axhline(0.15 if title != "enclosed volume / rest" else 0.0225, c="0.7", lw=0.8)
    axs[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


if __name__ == "__main__":
    raise SystemExit(main())
