#!/usr/bin/env python
"""Time-step convergence of the flagship (pnd.scenes.peristalsis): one standard contraction.

    python benchmarks/wp_flagship.py                      # tiny and laptop
    python benchmarks/wp_flagship.py --presets tiny,laptop,paper

plus, for ``tiny``, a fluid-resolution series (``--spacings``, default
6, 4, 3 mm: h/dx = 2, 3, 4) at the base dt, each from its own rest state.

For each preset: build the scene at the base ``dt`` (its rest state: settled
for ``preset.settle`` s), then for ``dt``, ``dt/2``, ``dt/4`` start from that
same rest state, set the membrane ``gate`` of section 0 to 1 and run
``dT / dt`` ticks (one action, one dT).  Then from there contract section 1
for one more dT (the first step of a forward wave).  Quantities:

* ``com1``: fluid centre-of-mass displacement after the first action (m).  Zero by
  symmetry (one section of a periodic tube pushes as much fluid forwards as
  backwards), so it measures the round-off / asymmetry floor, not accuracy;
* ``fwd1``: mean axial displacement (m) of the fluid particles that start in the
  half tube ahead of section 0's centre (the fluid the contraction pushes forwards);
* ``dv1``: volume change of section 0 over the action, in units of the
  undeformed section volume;
* ``com2``: centre-of-mass displacement after the second action (m): the
  paper's reward of a forward wave step.

Richardson-style error of each quantity: ``|q(dt) - q(dt_finest)|``; the
observed order ``p = log2(|q1 - q2| / |q2 - q3|)`` from three dt; the
extrapolated value ``q3 + (q3 - q2) / (2^p - 1)``.  Writes
``benchmarks/out/flagship_convergence.csv`` and prints a table.

The base dt is the preset's own when ``stable_dt`` accepts it, else the largest
whole fraction of dT that it accepts (printed, and in the CSV's ``base_dt``).
The presets are read when this runs (the CSV records c0, h, spacing, ...).
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

def base_dt(preset, **overrides):
    """The preset's own dt if ``stable_dt`` accepts it, else the largest whole fraction of dT that it accepts."""
    from pnd.errors import StabilityError
    from pnd.scenes import peristalsis
    from pnd.scenes.peristalsis import get_preset
    from pnd.solver.stability import stable_dt

    p = get_preset(preset, **overrides)
    try:
        peristalsis.build(preset, settle=False, **overrides)
        return p.dt, "preset dt"
    except StabilityError:
        sc = peristalsis.build(preset, settle=False, **{**overrides, "dt": p.dT / math.ceil(p.dT / (0.1 * p.dt))})
        lim = stable_dt(sc.graph).dt
        dt = p.dT / math.ceil(p.dT / lim)
        return dt, f"preset dt {p.dt:g} s refused (stable_dt {lim:.4g} s): dT / {round(p.dT / dt)}"


PRESET_KEYS = ("c0", "h", "fluid_spacing", "r_rep", "mu", "viscosity", "density", "kernel", "dT")
QUANTITIES = ("com1", "fwd1", "dv1", "com2")


def _contract(scene, section, ticks):
    scene.membrane["gate"][:] = (scene.section == section).astype(float)
    scene.sim.run(ticks)


def one_run(scene, rest):
    """From ``rest``: contract section 0 for one dT, then section 1 for one dT; return the quantities."""
    p = scene.preset
    scene.restore(rest)
    fl = scene.fluid
    x0 = fl["x"][:, 0].astype(float).copy()
    xc = 0.5 * p.section_length                    # centre of section 0
    rel = np.mod(x0 - xc, p.length)
    ahead = rel < 0.5 * p.length
    c0 = scene.com()
    v0 = scene.section_volumes()[0]
    n = p.ticks_per_action
    t0 = time.perf_counter()
    _contract(scene, 0, n)
    t1 = time.perf_counter()
    out = {"com1": scene.com() - c0,
           "fwd1": float(np.mean(fl["x"][ahead, 0].astype(float) - x0[ahead])),
           "dv1": float((scene.section_volumes()[0] - v0) / scene.section_volume),
           "leaked1": int(scene.leaked())}
    _contract(scene, 1, n)
    out["com2"] = scene.com() - c0
    out["run_s"] = t1 - t0
    out["ticks"] = n
    out["events"] = len(scene.sim.events)
    return out


def study(preset, dts=None, log=print, **overrides):
    from pnd.scenes import peristalsis

    note = ""
    if dts is None:
        base, note = base_dt(preset, **overrides)
        dts = (base, base / 2, base / 4)
    t0 = time.perf_counter()
    ref = peristalsis.build(preset, dt=dts[0], **overrides)
    build_s = time.perf_counter() - t0
    log(f"{preset}: built and settled at dt = {dts[0]:g} s in {build_s:.1f} s; "
        f"{ref.membrane.n} membrane + {ref.fluid.n} fluid particles")
    rest = ref.capture()
    rows = []
    for dt in dts:
        sc = ref if dt == dts[0] else peristalsis.build(preset, dt=dt, settle=False, **overrides)
        r = one_run(sc, rest)
        r.update({"preset": preset, "dt": dt, "particles": ref.membrane.n + ref.fluid.n, "base_dt": note,
                  **{k: getattr(ref.preset, k) for k in PRESET_KEYS}})
        rows.append(r)
        log(f"  dt = {dt:.4e} s: " + ", ".join(f"{q} = {r[q]:+.5e}" for q in QUANTITIES)
            + f", leaked {r['leaked1']}, one action {r['run_s']:.2f} s ({r['ticks']} ticks)")
    richardson(rows)
    return rows


def study_spacing(preset, spacings, dt=None, log=print, **overrides):
    """Fluid-resolution series: the same contraction with ``fluid_spacing`` in ``spacings`` (m), each from its own
    settled rest state (``h``, the membrane and the repulsion unchanged; fluid mass = rho0 x cell volume)."""
    from pnd.scenes import peristalsis

    dt = dt or base_dt(preset, **overrides)[0]
    rows = []
    for sp in spacings:
        t0 = time.perf_counter()
        try:
            sc = peristalsis.build(preset, dt=dt, fluid_spacing=sp, **overrides)
            build_s = time.perf_counter() - t0
            r = one_run(sc, sc.rest)
        except Exception as exc:          # a guard (RunError) in settling or in the run: record it, go on
            log(f"  spacing = {sp:.4e} m: FAILED: {type(exc).__name__}: {str(exc)[:300]}")
            rows.append({"preset": f"{preset} (fluid spacing {sp:g} m)", "dt": dt, "spacing": sp,
                         "failed": f"{type(exc).__name__}: {str(exc)[:200]}",
                         **{q: float("nan") for q in QUANTITIES}, "run_s": float("nan"), "leaked1": -1, "events": -1})
            continue
        r.update({"preset": f"{preset} (fluid spacing {sp:g} m)", "dt": dt, "particles": sc.membrane.n + sc.fluid.n,
                  "spacing": sp, **{k: getattr(sc.preset, k) for k in PRESET_KEYS}})
        rows.append(r)
        log(f"  spacing = {sp:.4e} m ({sc.fluid.n} fluid, h/dx = {sc.preset.h / sp:.2f}, built in {build_s:.1f} s): "
            + ", ".join(f"{q} = {r[q]:+.5e}" for q in QUANTITIES) + f", leaked {r['leaked1']}, one action {r['run_s']:.2f} s")
    # a spacing series is not a halving sequence in general: errors against the finest that ran, no order
    ok = [r for r in rows if "failed" not in r]
    fin = ok[-1] if ok else rows[-1]
    for q in QUANTITIES:
        for r in rows:
            r[f"err_{q}"] = abs(r[q] - fin[q])
            r[f"order_{q}"] = float("nan")
            r[f"extrap_{q}"] = float("nan")
    return rows


def richardson(rows):
    """Add ``err_<q>`` (vs the finest dt), ``order_<q>`` and ``extrap_<q>`` to the rows (in place)."""
    fin = rows[-1]
    for q in QUANTITIES:
        for r in rows:
            r[f"err_{q}"] = abs(r[q] - fin[q])
        p, ext = float("nan"), float("nan")
        if len(rows) >= 3:
            a, b, c = (rows[-3][q], rows[-2][q], rows[-1][q])
            if abs(b - c) > 0 and abs(a - b) > 0:
                p = math.log2(abs(a - b) / abs(b - c))
                ext = c + (c - b) / (2 ** p - 1) if abs(2 ** p - 1) > 1e-12 else float("nan")
        for r in rows:
            r[f"order_{q}"] = p
            r[f"extrap_{q}"] = ext
    return rows


def write_csv(rows, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = ["preset", "dt", "spacing", "ticks", "particles", "run_s", "leaked1", "events", "failed", "base_dt",
            *PRESET_KEYS]
    for q in QUANTITIES:
        keys += [q, f"err_{q}", f"order_{q}", f"extrap_{q}"]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore", restval="")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    return path


def table(rows):
    lines = ["preset | dt (s) | one action (s) | fwd1 (m) | err fwd1 | dv1 | err dv1 | com2 (m) | err com2 | com1 (m)"]
    for i, r in enumerate(rows):
        if "failed" in r:
            lines.append(f"{r['preset']} | {r['dt']:.4e} | FAILED: {r['failed'][:150]}")
            continue
        lines.append(f"{r['preset']} | {r['dt']:.4e} | {r['run_s']:.2f} | {r['fwd1']:.4e} | {r['err_fwd1']:.2e} | "
                     f"{r['dv1']:.4f} | {r['err_dv1']:.2e} | {r['com2']:.4e} | {r['err_com2']:.2e} | {r['com1']:.1e}")
        last = i == len(rows) - 1 or rows[i + 1]["preset"] != r["preset"]
        if last and math.isfinite(r["order_fwd1"]):
            lines.append(f"{r['preset']} | observed order in dt: fwd1 {r['order_fwd1']:.2f}, dv1 {r['order_dv1']:.2f}, "
                         f"com2 {r['order_com2']:.2f}; extrapolated fwd1 {r['extrap_fwd1']:.5e}, com2 {r['extrap_com2']:.5e}")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--presets", default="tiny,laptop")
    ap.add_argument("--levels", type=int, default=3, help="number of dt values (halving)")
    ap.add_argument("--spacings", default="6e-3,4e-3,3e-3",
                    help="tiny only: fluid spacings (m) of the resolution series ('' to skip)")
    ap.add_argument("--no-spacing", action="store_true", help="skip the tiny fluid-resolution series")
    ap.add_argument("--csv", default=str(ROOT / "benchmarks" / "out" / "flagship_convergence.csv"))
    a = ap.parse_args(argv)
    rows = []
    for name in [s.strip() for s in a.presets.split(",") if s.strip()]:
        base, note = base_dt(name)
        print(f"{name}: base dt {base:g} s ({note})")
        rows += study(name, dts=tuple(base / 2 ** i for i in range(a.levels)))
        for r in rows[-a.levels:]:
            r["base_dt"] = note
        write_csv(rows, a.csv)
        if name == "tiny" and a.spacings.strip() and not a.no_spacing:
            rows += study_spacing(name, [float(v) for v in a.spacings.split(",")])
            write_csv(rows, a.csv)
    print(f"\nwrote {a.csv}\n")
    print(table(rows))
    return rows


if __name__ == "__main__":
    main()
