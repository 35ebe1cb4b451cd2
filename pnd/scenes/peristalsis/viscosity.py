"""The shear viscosity a peristalsis preset delivers, calibrated and measured at its own resolution.

An SPH viscous term is a lattice sum over the neighbours inside the support
radius ``h``.  At ``h = 1.5 dx`` a cubic lattice has too few neighbours for
that sum to reach its continuum value: the Monaghan term (paper Eq. 2)
carries about 11 % of the asked shear viscosity there
(:func:`pnd.sph.lattice_viscosity_factor`, ``docs/physics.md``).  This module

* calibrates: :func:`calibrated_mu` is the viscosity (Pa s) to give
  :func:`pnd.sph.fluid` so that the lattice operator delivers the preset's
  ``mu`` (``mu / factor``; for Morris only where the factor is off by more
  than 2 %);
* measures: :func:`shear_wave` runs a small periodic box of fluid at the
  preset's spacing, ``h``, kernel, dimension, ``c0``, ``dt``, density and
  viscosity form, starts the shear wave ``u_x = U sin(k y)`` and fits its
  decay, whose continuum rate is ``nu k^2``.  The effective viscosity is
  ``rho0 lambda / k^2`` (Pa s).  ``jitter`` starts it from a perturbed and
  settled lattice instead, because the tube's fluid is not a perfect lattice
  once it flows;
* :func:`effective_viscosity` collects both for a preset.

The wave is run twice from the same state, with ``+U`` and ``-U``, and the
amplitude is taken from half their velocity difference: the linear viscous
response stays, while the motion a disordered packing makes on its own
(the same in both runs) cancels.  ``U`` is small (1e-4 m/s by default): at
``h = 1.5 dx`` a lattice sheared at 1e-3 m/s is already nonlinear (its
amplitude stops decaying, then grows), at 1e-4 m/s it decays at the lattice
operator's own rate to 1 %.
"""
from __future__ import annotations

import math
import time

import numpy as np

from pnd.errors import GraphError
from pnd.periodic import min_image_np

# Morris' lattice factor is within 2 % of 1 from h = 2 dx on (docs/physics.md): calibrating
# below that would correct a quadrature error smaller than the measurement's own.
MORRIS_TOLERANCE = 0.02


def _preset(preset):
    from pnd.scenes.peristalsis.presets import Preset, get_preset

    return preset if isinstance(preset, Preset) else get_preset(preset)


def lattice_factor(preset) -> float:
    """``nu_lattice / nu`` of the preset's viscosity form, kernel, dim and ``h / fluid_spacing`` (dimensionless)."""
    from pnd import sph

    p = _preset(preset)
    return sph.lattice_viscosity_factor(p.viscosity, p.kernel, p.dim, p.h / p.fluid_spacing)


def calibrated_mu(preset) -> float:
    """The dynamic viscosity (Pa s) to pass to :func:`pnd.sph.fluid` so that the preset's fluid, on its
    lattice, has the shear viscosity ``preset.mu`` (Pa s).

    Monaghan: ``mu / factor`` always; Morris: ``mu / factor`` where the factor is more than 2 % off 1,
    else ``mu``.  ``factor`` = :func:`lattice_factor`.  A preset with ``calibrate_viscosity=False``
    gets ``mu`` itself (and delivers ``factor x mu``).
    """
    p = _preset(preset)
    if not getattr(p, "calibrate_viscosity", True):
        return float(p.mu)
    f = lattice_factor(p)
    if p.viscosity == "morris" and abs(f - 1.0) <= MORRIS_TOLERANCE:
        return float(p.mu)
    return float(p.mu / f)


def _lattice_rate(viscosity, kernel, dim, dx, h, k, coef, rho0, m, b=0.01):
    """Decay rate (1/s) of the discrete operator for the mode ``sin(k y)`` on a perfect lattice of spacing dx,
    particle mass m (kg), density rho0 (kg/m^3).

    ``coef``: ``mu`` (Pa s) for Morris, ``a h c0`` (m^2/s) for Monaghan."""
    from pnd.sph.forces import lattice_stencil

    g, r, F = lattice_stencil(kernel, dim, dx, h)
    x, y = g[:, 0], g[:, 1]
    if viscosity == "morris":
        return float(-(2.0 * coef / rho0 ** 2) * np.sum(m * F * (1 - np.cos(k * y))))
    return float(-(coef / rho0) * np.sum(m * F * x * x / (r * r + b * h * h) * (1 - np.cos(k * y))))


def nearest_neighbour_spread(x, box=None, periodic=None) -> float:
    """Standard deviation over mean of every particle's nearest-neighbour distance (dimensionless).

    0 on a perfect lattice; it measures how far a packing is from one without a reference lattice,
    so that a perturbed box can be compared with a tube's fluid.  ``box`` (m, edge lengths) and
    ``periodic`` (per axis) take minimum images.  Numpy in blocks of 256 rows (no loop over pairs)."""
    x = np.asarray(x, float)
    L = None if box is None else np.asarray(box, float) * np.asarray(periodic if periodic is not None else [True] * x.shape[1])
    nn = np.empty(len(x))
    for i in range(0, len(x), 256):
        d = x[i:i + 256, None, :] - x[None, :, :]
        if L is not None:
            d = min_image_np(d, L, L > 0)
        r2 = (d ** 2).sum(-1)
        r2[np.arange(r2.shape[0]), np.arange(i, i + r2.shape[0])] = np.inf
        nn[i:i + 256] = np.sqrt(r2.min(1))
    return float(nn.std() / nn.mean())


def _lattice_density(kernel, dim, dx, h, m):
    """Summation density (kg/m^3) of a perfect lattice of spacing dx and particle mass m, self included."""
    from pnd.sph.kernels import w_numpy

    n = int(np.ceil(h / dx)) + 1
    ax = np.arange(-n, n + 1) * dx
    g = np.stack([a.ravel() for a in np.meshgrid(*([ax] * dim), indexing="ij")], 1)
    return float(m * np.sum(w_numpy(kernel, dim, np.sqrt((g ** 2).sum(1)), h)))


def shear_wave(*, dim, spacing, h, c0, dt, mu, rho0=1000.0, viscosity="monaghan", kernel="lucy",
               density="summation", n_wave=None, jitter=0.0, settle=0.1, seed=0, U=1e-4, efolds=0.15,
               max_ticks=20000, mu_target=None) -> dict:
    """Measure the shear viscosity (Pa s) of an SPH fluid by the decay of ``u_x = U sin(k y)``.

    A fully periodic box: ``n_wave`` particles of spacing ``spacing`` (m) along y (the wave's
    direction; default: enough for ``k h <= 0.35``, at least 24) and the fewest that hold the
    support twice over across it.  ``mu`` (Pa s) is what :func:`pnd.sph.fluid` is given
    (``viscosity``, ``kernel``, ``density``, ``c0`` m/s, ``h`` m, ``dt`` s as in a scene).
    ``jitter`` > 0: every particle is first displaced by a normal random vector of
    ``jitter x spacing`` per component (seeded by ``seed``), then the box settles for
    ``settle`` s with its velocities zeroed every 10 ticks, before the wave starts.
    The run lasts ``efolds`` e-foldings of the rate ``mu_target k^2 / rho0`` (``mu_target``:
    default ``mu``), at most ``max_ticks`` ticks.

    Returns ``mu_measured`` (Pa s, = ``rho0 lambda / k^2``), ``mu_operator`` (Pa s: the same from the
    viscous force of the wave field on the starting packing alone, one force evaluation, no time
    integration; on a disordered packing it tells the viscous operator's own error from the extra
    decay the run shows), ``rate`` (1/s, the fitted decay),
    ``rate_lattice`` (1/s, the perfect lattice operator's own rate at this ``k`` and ``dt``),
    ``k`` (1/m), ``particles``, ``ticks``, ``disorder`` (rms distance of the particles from their
    lattice sites when the wave starts, in units of ``spacing``), ``nn_spread``
    (:func:`nearest_neighbour_spread` then), ``background_rms`` (m/s: rms over the run of the x velocity
    the packing has on its own, the mean of the two runs), ``wall_s``.
    """
    import pnd
    from pnd import sph
    from pnd.sph.forces import monaghan_a

    t0 = time.perf_counter()
    if dim not in (2, 3):
        raise GraphError(f"shear_wave: dim must be 2 or 3, got {dim!r}")
    for name, v in (("spacing", spacing), ("h", h), ("c0", c0), ("dt", dt), ("mu", mu), ("rho0", rho0)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise GraphError(f"shear_wave: {name} must be a finite number > 0, got {v!r}")
    dx = float(spacing)
    if n_wave is None:
        n_wave = max(24, int(math.ceil(2 * math.pi * h / dx / 0.35)))
    n_side = int(math.floor(2 * h / dx)) + 2
    shape = [n_side] * dim
    shape[1] = int(n_wave)
    hi = np.array(shape, float) * dx
    L = hi[1]
    k = 2 * math.pi / L
    g = pnd.Graph(dim, pnd.Box(np.zeros(dim), hi, periodic=(True,) * dim))
    sites = sph.lattice(np.zeros(dim), hi, dx)
    x = sites.copy()
    rng = np.random.default_rng(seed)
    if jitter > 0:
        x = x + jitter * dx * rng.standard_normal(x.shape)
        x = np.mod(x, hi)
    m = rho0 * dx ** dim
    if density == "summation":
        # A square lattice under a positive background pressure is unstable to exactly this mode (its
        # layers slide towards a denser packing), and at h = 1.5-2 dx the lattice's summation density
        # is 2-4 % above m / dx^d: the mass is set so that the perfect lattice sits at rho0 (p = 0).
        m = m / _lattice_density(kernel, dim, dx, h, m) * rho0
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, m=m, rho=rho0)
    sph.fluid(g, fl, h=h, rho0=rho0, c0=c0, mu=mu, density=density, viscosity=viscosity, kernel=kernel)
    sim = pnd.Simulation(g, dt=dt)
    n_settle = int(round(settle / dt)) if jitter > 0 else 0
    done = 0
    while done < n_settle:
        chunk = min(10, n_settle - done)
        sim.run(chunk)
        done += chunk
        fl["v"][...] = 0.0
    sim.refresh()
    # rms distance from the sites, with the box's mean drift removed (periodic differences)
    d = fl["x"] - sites
    d = min_image_np(d, hi)
    d -= d.mean(0)
    disorder = float(np.sqrt((d ** 2).sum(1).mean()) / dx)
    spread = nearest_neighbour_spread(fl["x"], hi)
    # the viscous operator alone on this packing: the velocity-dependent part of the force of the wave
    # field, projected on the wave (summation density: the pressure does not depend on v)
    fl["v"][...] = 0.0
    sim.refresh()
    f_rest = fl["f"][:, 0].copy()
    s0 = np.sin(k * fl["x"][:, 1])
    fl["v"][:, 0] = U * s0
    sim.refresh()
    acc = (fl["f"][:, 0] - f_rest) / np.broadcast_to(fl["m"], f_rest.shape)
    lam_op = -float(np.sum(acc * s0) / (U * np.sum(s0 * s0)))
    fl["v"][...] = 0.0
    sim.refresh()
    keys = [f for f in ("x", "v", "rho", "drho") if f in fl.fields]
    start = {f: fl[f].copy() for f in keys}
    nu_t = (mu if mu_target is None else mu_target) / rho0
    n = int(min(max_ticks, max(200, round(efolds / (nu_t * k * k) / dt))))
    samples = 20
    every = max(1, n // samples)
    vs, ys = [], []
    for sign in (1.0, -1.0):
        for f in keys:
            fl[f][...] = start[f]
        fl["v"][:, 0] += sign * U * np.sin(k * start["x"][:, 1])
        sim.tick = 0
        sim.refresh()
        v_run, y_run = [fl["v"][:, 0].copy()], [fl["x"][:, 1].copy()]
        ran = 0
        while ran < n:
            chunk = min(every, n - ran)
            sim.run(chunk)
            ran += chunk
            v_run.append(fl["v"][:, 0].copy())
            y_run.append(fl["x"][:, 1].copy())
        if sim.stopped:
            ev = sim.events[-1] if sim.events else None
            raise GraphError(f"shear_wave: the run stopped ({ev.message if ev else 'guard event'})")
        vs.append(np.array(v_run))
        ys.append(np.array(y_run))
    ts = np.concatenate([[0.0], dt * np.minimum(every * np.arange(1, len(vs[0])), n)])
    dv = 0.5 * (vs[0] - vs[1])
    # the packing's own motion, the same in both runs: rms over the run (m/s)
    background = float(np.sqrt(np.mean((0.5 * (vs[0] + vs[1])) ** 2)))
    ym = 0.5 * (ys[0] + ys[1])
    amp = 2.0 / dv.shape[1] * np.sum(dv * np.sin(k * ym), axis=1)
    # the first kick is a half step: fit from the first sample after t = 0
    lam = -float(np.polyfit(ts[1:], np.log(amp[1:]), 1)[0])
    if viscosity == "morris":
        coef = mu
    else:
        coef = monaghan_a(mu / rho0, h, c0, dim, kernel) * h * c0
    lam_lat = _lattice_rate(viscosity, kernel, dim, dx, h, k, coef, rho0, m)
    return {
        "mu_measured": rho0 * lam / k ** 2, "mu_operator": rho0 * lam_op / k ** 2, "rate": lam,
        "rate_lattice": -math.log(1.0 - lam_lat * dt) / dt, "k": k, "particles": int(len(x)), "ticks": n,
        "disorder": disorder, "nn_spread": spread, "background_rms": background, "jitter": float(jitter), "wall_s": time.perf_counter() - t0,
    }


def preset_shear_wave(preset, mu=None, **kw) -> dict:
    """:func:`shear_wave` at the preset's dim, fluid spacing, h, c0, dt, rho0, kernel, density and
    viscosity form, given ``mu`` (Pa s; default :func:`calibrated_mu`); the decay time is set by ``preset.mu``."""
    p = _preset(preset)
    return shear_wave(dim=p.dim, spacing=p.fluid_spacing, h=p.h, c0=p.c0, dt=p.dt, rho0=p.rho0,
                      mu=calibrated_mu(p) if mu is None else mu, mu_target=p.mu, viscosity=p.viscosity,
                      kernel=p.kernel, density=p.density, **kw)


def effective_viscosity(preset, measure: bool = True, disordered: bool = False, jitter: float = 0.15,
                        mu_given: float | None = None, **kw) -> dict:
    """What shear viscosity the preset's fluid gets (all viscosities in Pa s).

    Keys: ``mu`` (asked, ``preset.mu``), ``viscosity`` (form), ``kernel``, ``dim``, ``h_over_dx``
    (``h / fluid_spacing``), ``lattice_factor`` (:func:`lattice_factor`), ``mu_calibrated``
    (:func:`calibrated_mu`), ``mu_given`` (what the scene gives :func:`pnd.sph.fluid`: ``mu_given``,
    by default ``mu_calibrated``), ``calibrated`` (whether those two agree), ``coefficient`` (Eq. 2's
    ``a``, dimensionless, for Monaghan; the Morris ``mu`` for Morris; at ``mu_given``),
    ``mu_uncalibrated_lattice`` (``factor x mu``: what the lattice delivers of the asked ``mu`` given
    as it is), ``method``.
    With ``measure``: ``mu_measured`` (shear wave on the perfect lattice at ``mu_given``),
    ``measured_over_asked``; with ``disordered`` also ``mu_measured_disordered`` and
    ``disordered_over_asked`` (from a lattice perturbed by ``jitter x spacing`` and settled) and
    ``disorder`` (rms distance from the sites when the wave starts, in spacings).
    ``kw`` goes to :func:`shear_wave`.
    """
    from pnd.sph.forces import monaghan_a

    p = _preset(preset)
    f = lattice_factor(p)
    mu_cal = calibrated_mu(p)
    given = mu_cal if mu_given is None else float(mu_given)
    cal = abs(given - mu_cal) <= 1e-9 * mu_cal
    coef = monaghan_a(given / p.rho0, p.h, p.c0, p.dim, p.kernel) if p.viscosity == "monaghan" else given
    form = "Eq. 2 (Monaghan)" if p.viscosity == "monaghan" else "Morris"
    at = f"h = {p.h / p.fluid_spacing:.3g} dx, {p.kernel}, {p.dim}D"
    if cal and mu_cal != p.mu:
        method = f"{form}, given mu / lattice factor {f:.3f} ({at})"
    elif cal:
        method = f"{form}, given mu: lattice factor {f:.3f} within 2 % ({at})"
    else:
        method = f"{form}, given {given:.4g} Pa s, not the calibrated {mu_cal:.4g} ({at})"
    out = {
        "preset": p.name, "mu": float(p.mu), "viscosity": p.viscosity, "kernel": p.kernel, "dim": p.dim,
        "h_over_dx": p.h / p.fluid_spacing, "lattice_factor": f, "mu_calibrated": mu_cal, "mu_given": given,
        "calibrated": bool(cal), "coefficient": float(coef), "mu_uncalibrated_lattice": f * p.mu, "method": method,
    }
    if measure:
        r = preset_shear_wave(p, mu=given, **kw)
        out.update(mu_measured=r["mu_measured"], measured_over_asked=r["mu_measured"] / p.mu,
                   measure_particles=r["particles"], measure_ticks=r["ticks"], measure_wall_s=r["wall_s"])
        if disordered:
            r = preset_shear_wave(p, mu=given, jitter=jitter, **kw)
            out.update(mu_measured_disordered=r["mu_measured"], disordered_over_asked=r["mu_measured"] / p.mu,
                       disorder=r["disorder"], measure_wall_s=out["measure_wall_s"] + r["wall_s"])
    return out


__all__ = ["calibrated_mu", "effective_viscosity", "lattice_factor", "nearest_neighbour_spread", "preset_shear_wave",
           "fluid_preset", "shear_wave", "study", "tube_spread"]


# The resolutions docs/paper-parameters.md tables, as explicit values so that the table does not move
# with the presets: each preset as it stood on 2026-12-17 (first spacing) and the spacings around it
# that show where the lattice calibration holds on a disordered packing.  (name, dim, h m, c0 m/s, dt s,
# fluid spacings m)
STUDY = (("paper", 3, 9e-3, 1.0, 1e-3, (4.6e-3, 4.3e-3)),
         ("laptop", 3, 1.05e-2, 2.0, 5e-4, (7e-3, 5.25e-3, 4.2e-3)),
         ("tiny", 2, 1.2e-2, 1.35, 1e-3, (6e-3, 4e-3, 3e-3)))


def fluid_preset(name, dim, h, c0, dt, spacing, viscosity="monaghan", kernel="lucy", density="summation",
                 mu=0.1, rho0=1000.0):
    """A :class:`~pnd.scenes.peristalsis.presets.Preset` holding only what :func:`preset_shear_wave` reads
    (h m, c0 m/s, dt s, spacing m, mu Pa s, rho0 kg/m^3); the rest are the dataclass defaults."""
    from pnd.scenes.peristalsis.presets import Preset

    return Preset(name=name, dim=dim, n_around=2 if dim == 2 else 25, h=h, c0=c0, dt=dt, fluid_spacing=spacing,
                  viscosity=viscosity, kernel=kernel, density=density, mu=mu, rho0=rho0)


def study(cases=STUDY, forms=("monaghan", "morris"), jitters=(0.1, 0.2), seeds=(0, 1), out=print) -> list:
    """The effective viscosity of each case of ``cases`` (see :data:`STUDY`) and form at each fluid spacing,
    on the perfect lattice without and with calibration and on perturbed lattices (``jitters``, in
    spacings; the mean over ``seeds`` +- half their range) with calibration.  Prints one markdown row per
    case through ``out``; returns the rows (viscosities as fractions of the asked ``mu``)."""
    rows = []
    out("| preset | form | kernel, dim | h/dx | lattice factor | uncalibrated, lattice | calibrated, lattice | "
        + " | ".join(f"calibrated, jitter {j:g} dx" for j in jitters) + " | "
        + " | ".join(f"operator alone, jitter {j:g} dx" for j in jitters) + " | particles |")
    out("|---|---|---|---|---|---|---|" + "---|" * (2 * len(jitters)) + "---|")
    for name, dim, h, c0, dt, spacings in cases:
        for form in forms:
            for sp in spacings:
                p = fluid_preset(name, dim, h, c0, dt, sp, viscosity=form)
                raw = preset_shear_wave(p, mu=p.mu)
                cal = preset_shear_wave(p)
                runs = {j: [preset_shear_wave(p, jitter=j, seed=s) for s in seeds] for j in jitters}
                dis = {j: [r["mu_measured"] / p.mu for r in rs] for j, rs in runs.items()}
                op = {j: [r["mu_operator"] / p.mu for r in rs] for j, rs in runs.items()}
                row = {"preset": name, "viscosity": form, "fluid_spacing": p.fluid_spacing, "h_over_dx": p.h / p.fluid_spacing,
                       "lattice_factor": lattice_factor(p), "uncalibrated": raw["mu_measured"] / p.mu,
                       "calibrated": cal["mu_measured"] / p.mu, "calibrated_vs_operator": cal["rate"] / cal["rate_lattice"],
                       "disordered": dis, "operator_disordered": op, "particles": cal["particles"]}
                rows.append(row)
                out(f"| {name} (h {p.h * 1e3:g} mm, dx {p.fluid_spacing * 1e3:g} mm) | {form} | {p.kernel}, {p.dim}D | "
                    f"{row['h_over_dx']:.2f} | {row['lattice_factor']:.3f} | {row['uncalibrated']:.3f} | "
                    f"{row['calibrated']:.3f} | "
                    + " | ".join(f"{np.mean(v):.2f} ± {np.ptp(v) / 2:.2f}" for v in dis.values()) + " | "
                    + " | ".join(f"{np.mean(v):.2f}" for v in op.values())
                    + f" | {row['particles']} |")
    return rows


def tube_spread(preset, actions: int = 5, jitters=(0.1, 0.2)) -> dict:
    """How disordered the tube's fluid is: :func:`nearest_neighbour_spread` of the preset's fluid at rest and
    after ``actions`` actions of the travelling wave (0, 1, 2, ...), and of the perturbed boxes of
    :func:`preset_shear_wave` at ``jitters`` (dimensionless)."""
    from pnd.scenes.peristalsis import build
    from pnd.scenes.peristalsis.training import run_episode

    sc = build(preset, actions=actions)
    p = sc.preset
    box = np.zeros(p.dim)
    box[0] = p.length
    per = [True] + [False] * (p.dim - 1)
    out = {"preset": p.name, "rest": nearest_neighbour_spread(np.asarray(sc.rest["fluid.x"]), box, per)}
    k = {"n": 0}

    def wave(obs, q):
        k["n"] += 1
        return (k["n"] - 1) % p.n_sections

    run_episode(sc, wave, sc.rest)
    out["after_wave"] = nearest_neighbour_spread(sc.fluid["x"], box, per)
    out["boxes"] = {j: preset_shear_wave(p, jitter=j, efolds=0.01)["nn_spread"] for j in jitters}
    return out


if __name__ == "__main__":  # pragma: no cover
    study()
    print()
    print("| preset | fluid at rest | after 5 wave actions | " + " | ".join(f"box, jitter {j:g} dx" for j in (0.1, 0.2)) + " |")
    print("|---|---|---|---|---|")
    for name in ("tiny", "laptop"):
        t = tube_spread(name)
        print(f"| {name} | {t['rest']:.3f} | {t['after_wave']:.3f} | " + " | ".join(f"{v:.3f}" for v in t["boxes"].values()) + " |")
