#!/usr/bin/env python
"""Work-precision study: error against run time for the validation cases.

    python benchmarks/work_precision.py            # full grid (77 runs, ~75 s on 2 shared cores)
    python benchmarks/work_precision.py --quick    # reduced grid (~30 s)
    python benchmarks/work_precision.py --cases lsm_wave,heat --no-plots

Each *series* varies one quantity -- the resolution (``vary = dx``; the time
step follows the scene's stability rule, so it shrinks too) or the time step
at a fixed resolution (``vary = dt``) -- for one *setting* (viscosity form,
kernel, ``h/dx``, dtype).  For every run it records case, setting,
resolution, dx, dt, dtype, kernel, error against the exact answer (see
:mod:`benchmarks.wp_cases` for each definition) and the wall time of the
tick loop (median of ``repeats`` runs when one run is cheap; graph build and
JIT compile are excluded, and each series is warmed up once first).

Writes ``benchmarks/out/work_precision.csv`` and ``docs/img/wp_<case>.png``
(log-log error against wall time, one line per series, observed order in
the legend) and prints a table with the observed orders: the least-squares
slope of log(error) against log(dx) or log(dt) (2 = second order).
"""
from __future__ import annotations

import argparse
import csv
import math
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks import wp_cases  # noqa: E402
from pnd.viz.plots import observed_order  # noqa: E402

CASES = ("poiseuille", "shear_wave", "heat", "lsm_wave")
COLUMNS = ("case", "setting", "vary", "resolution", "dx", "dt", "ticks", "particles", "dtype", "kernel", "viscosity",
           "h_over_dx", "error", "error_vs", "nu_error", "wall_s", "wall_min_s", "repeats", "build_s", "order")


@dataclass
class Series:
    """One line of a work-precision plot: ``runner(value, **kw)`` for each of ``values``."""

    case: str
    setting: str
    vary: str                 # "dx" (resolution sweep) or "dt" (time-step sweep)
    runner: object
    values: tuple
    kw: dict = field(default_factory=dict)
    kernel: str = "-"
    viscosity: str = "-"
    h_over_dx: float = float("nan")
    dtype: str = "float64"
    value_kw: str | None = None   # keyword that receives the value (None: first positional)
    self_converge: bool = False   # error against the finest run of the series (time-step sweeps of heat)


def grid(quick: bool = False) -> list[Series]:
    """The study's series; ``quick`` drops the finest resolutions and some settings."""
    S = []
    P, SW, HT, LS = wp_cases.poiseuille_case, wp_cases.shear_case, wp_cases.heat_case, wp_cases.lsm_case
    # -- Poiseuille: both viscosity forms, h/dx, kernels, dtype
    res = (10, 20) if quick else (10, 20, 40)
    for visc in ("morris", "monaghan"):
        S.append(Series("poiseuille", f"{visc}/lucy h=4dx", "dx", P, res if quick else (10, 20, 40, 80),
                        dict(viscosity=visc, h_over_dx=4.0), "lucy", visc, 4.0))
    if not quick:
        S.append(Series("poiseuille", "monaghan/lucy h=3dx", "dx", P, res, dict(viscosity="monaghan", h_over_dx=3.0),
                        "lucy", "monaghan", 3.0))
        S.append(Series("poiseuille", "monaghan/lucy h=2dx", "dx", P, (10, 20), dict(viscosity="monaghan", h_over_dx=2.0),
                        "lucy", "monaghan", 2.0))
        for ker in ("cubic", "wendland"):
            S.append(Series("poiseuille", f"morris/{ker} h=4dx", "dx", P, (10, 20), dict(viscosity="morris", kernel=ker),
                            ker, "morris", 4.0))
    S.append(Series("poiseuille", "morris/lucy h=4dx float32", "dx", P, res, dict(viscosity="morris", dtype="float32"),
                    "lucy", "morris", 4.0, "float32"))
    # -- shear wave: continuum error vs resolution; time error vs dt
    res = (20, 40) if quick else (20, 40, 80)
    for visc in ("morris", "monaghan"):
        for hd in ((4.0,) if quick else (2.5, 4.0)):
            S.append(Series("shear_wave", f"{visc}/lucy h={hd:g}dx", "dx", SW, res,
                            dict(viscosity=visc, h_over_dx=hd), "lucy", visc, hd))
    if not quick:
        for visc in ("morris", "monaghan"):
            for ker in ("cubic", "wendland"):
                S.append(Series("shear_wave", f"{visc}/{ker} h=4dx", "dx", SW, (20, 40),
                                dict(viscosity=visc, kernel=ker, h_over_dx=4.0), ker, visc, 4.0))
    S.append(Series("shear_wave", "morris/lucy h=4dx float32", "dx", SW, res,
                    dict(viscosity="morris", h_over_dx=4.0, dtype="float32"), "lucy", "morris", 4.0, "float32"))
    S.append(Series("shear_wave", "morris/lucy h=4dx N=20, dt sweep (vs lattice rate)", "dt", SW,
                    (0.8, 0.4, 0.2) if quick else (0.8, 0.4, 0.2, 0.1),
                    dict(resolution=20, viscosity="morris", h_over_dx=4.0, vs="lattice"), "lucy", "morris", 4.0,
                    value_kw="courant"))
    # -- heat conduction (Lucy only: pnd.heat's kernel)
    S.append(Series("heat", "slab-1d h=2.5dx", "dx", HT, (20, 40, 80) if quick else (20, 40, 80, 160), dict(dim=1),
                    "lucy", "-", 2.5))
    S.append(Series("heat", "slab-2d h=3dx", "dx", HT, (20, 40) if quick else (20, 40, 80), dict(dim=2),
                    "lucy", "-", 3.0))
    S.append(Series("heat", "slab-1d h=2.5dx float32", "dx", HT, (20, 40, 80) if quick else (20, 40, 80, 160),
                    dict(dim=1, dtype="float32"), "lucy", "-", 2.5, "float32"))
    S.append(Series("heat", "slab-1d N=40, dt sweep (vs finest dt)", "dt", wp_cases.heat_profile,
                    (0.4, 0.2, 0.1, 0.0125) if quick else (0.4, 0.2, 0.1, 0.05, 0.00625),
                    dict(resolution=40), "lucy", "-", 2.5, value_kw="dt_factor", self_converge=True))
    # -- spring chain normal modes (velocity Verlet, dt sweep)
    steps = (40, 80, 160) if quick else (40, 80, 160, 320, 640)
    for case in ("chain-1d", "lattice-2d"):
        S.append(Series("lsm_wave", f"{case} verlet", "dt", LS, steps, dict(case=case)))
    S.append(Series("lsm_wave", "chain-1d verlet float32", "dt", LS, steps, dict(case="chain-1d", dtype="float32"),
                    dtype="float32"))
    return S


def _call(s: Series, value):
    kw = dict(s.kw)
    if s.value_kw is None:
        return s.runner(value, **kw)
    kw[s.value_kw] = value
    return s.runner(**kw)


def run_series(s: Series, max_repeats: int = 3, cheap_s: float = 0.3, log=print) -> list[dict]:
    """Warm up once (JIT compile), then each value: median wall time of up to ``max_repeats`` runs."""
    _call(s, s.values[0])                      # warm-up: compiles this setting's kernels
    rows = []
    for v in s.values:
        first = _call(s, v)
        times = [first["run_s"]]
        while len(times) < max_repeats and first["run_s"] < cheap_s:
            times.append(_call(s, v)["run_s"])
        row = {"case": s.case, "setting": s.setting, "vary": s.vary, "dtype": s.dtype, "kernel": s.kernel,
               "viscosity": s.viscosity, "h_over_dx": s.h_over_dx}
        row.update({k: first[k] for k in ("resolution", "dx", "dt", "ticks", "particles", "nu_error", "build_s")
                    if k in first})
        if s.self_converge:
            row["resolution"] = s.kw.get("resolution")
            row["_field"] = first["T"]
            row["error"] = float("nan")
            row["error_vs"] = "finest-dt run of the series"
        else:
            row["error"] = first["error"]
            row["error_vs"] = first["error_vs"]
        row.setdefault("nu_error", float("nan"))
        row["wall_s"] = statistics.median(times)
        row["wall_min_s"] = min(times)
        row["repeats"] = len(times)
        rows.append(row)
    if s.self_converge:
        ref = rows[-1]["_field"]
        for r in rows:
            r["error"] = float(np.max(np.abs(r["_field"] - ref)) / 50.0)
        rows = rows[:-1]                       # the reference itself has no error
        for r in rows:
            r.pop("_field", None)
    order = series_order(rows, s.vary)
    for r in rows:
        r["order"] = order
    for r in rows:
        log(f"  {s.case:10s} {s.setting:52s} res={r['resolution']!s:>5} dt={r['dt']:.3e} err={r['error']:.3e} "
            f"wall={r['wall_s']:.4f}s x{r['repeats']}")
    return rows


def series_order(rows, vary):
    """Slope of log(error) against log(dx) or log(dt) (positive: error falls as the step is refined)."""
    h = [float(r[vary]) for r in rows]
    e = [float(r["error"]) for r in rows]
    if len(set(h)) < 2:
        return float("nan")
    return observed_order(h, e)


def write_csv(rows, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in COLUMNS})
    return path


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def plot_case(rows, case, path):
    """Log-log error against wall time, one line per series, observed order in the legend."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rs = [r for r in rows if r["case"] == case]
    if not rs:
        return None
    fig = Figure(figsize=(11.5, 5.5), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    groups = {}
    for r in rs:
        groups.setdefault(r["setting"], []).append(r)
    markers = "osD^vP*Xh<>"
    from matplotlib import colormaps

    cmap = colormaps["tab20"] if len(groups) > 10 else colormaps["tab10"]
    for i, (name, g) in enumerate(groups.items()):
        w = np.array([float(r["wall_s"]) for r in g])
        e = np.array([float(r["error"]) for r in g])
        vary = g[0]["vary"]
        p = series_order(g, vary)
        o = np.argsort(w)
        ls = "--" if g[0]["dtype"] == "float32" else "-"
        ax.loglog(np.maximum(w[o], 1e-5), e[o], marker=markers[i % len(markers)], ls=ls, lw=1.4,
                  color=cmap(i % 20),
                  label=f"{name} (order {p:.2f} in {vary})")
    ax.set_xlabel("wall time of the tick loop (s; median, JIT excluded)")
    ax.set_ylabel("relative error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(f"work-precision: {case}")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png")
    return path


def order_table(rows) -> str:
    """One line per series: case, setting, vary, finest resolution, its error and wall time, observed order."""
    out = [f"{'case':10s} | {'setting':52s} | vary | finest res |   dt (s)   |   error   |  wall (s) | order | "
           f"nu error (finest; order)"]
    out.append("-" * len(out[0]))
    seen = {}
    for r in rows:
        seen.setdefault((r["case"], r["setting"]), []).append(r)
    for (case, setting), g in seen.items():
        f = g[-1]
        out.append(f"{case:10s} | {setting:52s} | {f['vary']:4s} | {str(f['resolution']):>10s} | {float(f['dt']):.3e} | "
                   f"{float(f['error']):.3e} | {float(f['wall_s']):9.4f} | {float(g[0]['order']):5.2f} | {_nu(g)}")
    return "\n".join(out)


def markdown_tables(rows) -> str:
    """Markdown tables of every run, one per case (what docs/accuracy.md shows)."""
    out = []
    for case in dict.fromkeys(r["case"] for r in rows):
        rs = [r for r in rows if r["case"] == case]
        nu = case in ("poiseuille",)
        head = "| setting | dtype | res | dx (m) | dt (s) | ticks | error | " + ("nu error | " if nu else "") + \
            "wall (s) | order |"
        out += [f"**{case}** (error vs {rs[0]['error_vs']}" + ("" if len({r['error_vs'] for r in rs}) == 1 else
                                                            "; dt sweeps: see setting") + ")", "", head,
                "|" + "---|" * (head.count("|") - 1)]
        for r in rs:
            cells = [r["setting"], r["dtype"], str(r["resolution"]), f"{float(r['dx']):.3g}", f"{float(r['dt']):.3g}",
                     str(r["ticks"]), f"{float(r['error']):.3e}"]
            if nu:
                cells.append(f"{float(r['nu_error']):.2e}")
            cells += [f"{float(r['wall_s']):.4f}", f"{float(r['order']):.2f}"]
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def _nu(g):
    """Finest run's viscosity error and its observed order (Poiseuille: parabola fit; shear wave: = error)."""
    nu = [float(r["nu_error"]) if r.get("nu_error") not in ("", None) else float("nan") for r in g]
    if not np.isfinite(nu[-1]):
        return "-"
    h = [float(r[g[0]["vary"]]) for r in g]
    return f"{nu[-1]:.2e}; {observed_order(h, nu):.2f}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="reduced grid")
    ap.add_argument("--cases", default=",".join(CASES), help=f"comma-separated subset of {CASES}")
    ap.add_argument("--csv", default=str(ROOT / "benchmarks" / "out" / "work_precision.csv"))
    ap.add_argument("--img", default=str(ROOT / "docs" / "img"), help="folder for wp_<case>.png")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--repeats", type=int, default=3, help="largest number of repeats of a cheap run")
    ap.add_argument("--tables-from", metavar="CSV", help="print the markdown tables and orders of an existing CSV; run nothing")
    a = ap.parse_args(argv)
    if a.tables_from:
        rows = read_csv(a.tables_from)
        print(markdown_tables(rows))
        print(order_table(rows))
        return rows
    cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    bad = [c for c in cases if c not in CASES]
    if bad:
        ap.error(f"unknown case {bad[0]!r}; valid: {CASES}")
    t0 = time.perf_counter()
    rows = []
    for s in grid(a.quick):
        if s.case in cases:
            rows += run_series(s, max_repeats=a.repeats)
    write_csv(rows, a.csv)
    print(f"\nwrote {a.csv} ({len(rows)} rows) in {time.perf_counter() - t0:.0f} s")
    if not a.no_plots:
        for c in cases:
            p = plot_case(rows, c, Path(a.img) / f"wp_{c}.png")
            if p:
                print(f"wrote {p}")
    print()
    print(order_table(rows))
    return rows


if __name__ == "__main__":
    main()
