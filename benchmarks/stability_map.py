#!/usr/bin/env python
"""Stability maps: which (dt, parameter) cells run, blow up, or are refused, against ``stable_dt()``.

    python benchmarks/stability_map.py                   # flagship tiny (dt x c0) + dimer (dt x k)
    python benchmarks/stability_map.py --scene dimer     # the cheap spring dimer only
    python benchmarks/stability_map.py --quick

Every cell is first built with ``pnd.Simulation(graph, dt)``:

* **refused**: the constructor raised :class:`pnd.StabilityError` (dt above
  ``sim.stable_dt()``); the cell is then run anyway with
  ``allow_unstable=True`` to learn whether it would have been stable
  ("stable-but-refused": the safety factor at work) or not;
* otherwise it runs ``t_run`` seconds with guards
  (``pnd.solver.guards.Guards(every=10, on_failure="event")``: finite state,
  ``|rho/rho0 - 1| <= 0.1``, no escape) plus a boundedness check (dimer:
  total energy within ``1 + energy_growth`` of its start; flagship: every
  particle slower than ``c0``, i.e. Mach < 1):
  **stable** if nothing fired, **unstable** if something did.

"accepted-but-unstable" cells (accepted by ``stable_dt`` and still unstable)
are the ones that matter: they must be zero or explained.

Writes ``benchmarks/out/stability_<scene>.csv`` and
``docs/img/stability_map.png`` (flagship tiny) / ``docs/img/stability_dimer.png``.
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
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import pnd  # noqa: E402
from pnd.errors import StabilityError  # noqa: E402
from pnd.solver.guards import Guards  # noqa: E402
from pnd.solver.stability import stable_dt as graph_stable_dt  # noqa: E402


# -- generic cell classification -----------------------------------------------------------------
def classify_cell(make_graph, dt, t_run, bounded=None, dT=None, every=10, energy_growth=None, max_ticks=None):
    """Classify one cell.

    ``make_graph()`` returns a fresh graph in the cell's initial state;
    ``bounded(sim) -> str | None`` returns a reason when the state is no
    longer bounded.  Returns a dict with ``accepted`` (no StabilityError),
    ``ran_stable``, ``status`` (``stable`` / ``unstable`` / ``refused``),
    ``outcome`` (``stable``, ``accepted-but-unstable``, ``stable-but-refused``,
    ``refused-unstable``), ``reason``, ``ticks`` run and the predicted
    ``stable_dt``.
    """
    n = int(math.ceil(t_run / dt - 1e-9))
    if max_ticks is not None:
        n = min(n, max_ticks)
    kw = {}
    if dT is not None:
        kw["dT"] = dt * max(1, round(dT / dt))
    g = make_graph()
    pred = graph_stable_dt(g).dt
    guards = Guards(every=every, on_failure="event", energy_growth=energy_growth)
    try:
        sim = pnd.Simulation(g, dt, guards=guards, **kw)
        accepted = True
    except StabilityError:
        accepted = False
        g = make_graph()
        guards = Guards(every=every, on_failure="event", energy_growth=energy_growth)
        sim = pnd.Simulation(g, dt, guards=guards, allow_unstable=True, **kw)
    reason = None
    done = 0
    chunk = max(every, 50)
    with np.errstate(all="ignore"):
        while done < n:
            m = min(chunk, n - done)
            sim.run(m)
            done += m
            if sim.events:
                reason = sim.events[0].check + ": " + sim.events[0].message.split(": ", 1)[-1][:200]
                break
            bad = _nonfinite(g)
            if bad:
                reason = bad
                break
            if bounded is not None:
                reason = bounded(sim)
                if reason:
                    break
    ticks = int(sim.tick)
    ran_stable = reason is None
    status = ("stable" if ran_stable else "unstable") if accepted else "refused"
    outcome = {(True, True): "stable", (True, False): "accepted-but-unstable",
               (False, True): "stable-but-refused", (False, False): "refused-unstable"}[(accepted, ran_stable)]
    return {"dt": dt, "accepted": accepted, "ran_stable": ran_stable, "status": status, "outcome": outcome,
            "reason": reason or "", "ticks": ticks, "ticks_planned": n, "stable_dt": pred}


def _nonfinite(g):
    for ns in g.nodes.values():
        for f in ("x", "v", "rho"):
            a = ns.fields.get(f)
            if a is not None and not np.all(np.isfinite(a)):
                return f"non-finite {ns.name}.{f}"
    return None


def summarise(cells):
    c = {}
    for r in cells:
        c[r["outcome"]] = c.get(r["outcome"], 0) + 1
    return c


# -- the dimer (analytic limit) -----------------------------------------------------------------
M_DIMER, A_DIMER = 1e-3, 6e-3       # kg, m


def dimer_graph(k, m=M_DIMER, a=A_DIMER, stretch=0.1):
    """Two masses ``m`` (kg) joined by one Hooke spring ``k`` (N/m), stretched by ``stretch * a``, in a periodic 1D box."""
    L = 10 * a
    g = pnd.Graph(1, pnd.Box([0.0], [L], periodic=(True,)))
    x = np.array([[L / 2 - a / 2 * (1 + stretch)], [L / 2 + a / 2 * (1 + stretch)]])
    s = g.add_nodes("dimer", pnd.Solid, x=x, m=m)
    g.connect(s, "bond", s, pnd.Hooke(k=k, r0=a), pairs=np.array([[0, 1]]))
    return g


def dimer_omega(k, m=M_DIMER):
    """Angular frequency (rad/s) of the dimer's stretch mode: sqrt(2k/m)."""
    return math.sqrt(2.0 * k / m)


def dimer_map(ks, omega_dts=None, dts=None, periods=20.0, energy_growth=10.0):
    """Classify cells over ``ks`` (N/m) and either ``dts`` (s) or ``omega_dts`` (omega dt of the first k).

    Velocity Verlet is stable for ``omega dt < 2``; ``stable_dt`` accepts
    ``omega dt <= 1`` (safety 0.5).  Each cell runs ``periods`` periods of
    the softest mode (at least 200 ticks), with the energy guard.
    """
    if dts is None:
        w0 = dimer_omega(ks[0])
        dts = [x / w0 for x in omega_dts]
    cells = []
    for k in ks:
        w = dimer_omega(k)
        t_run = max(periods * 2 * math.pi / dimer_omega(min(ks)), 200 * max(dts))
        for dt in dts:
            r = classify_cell(lambda k=k: dimer_graph(k), dt, t_run, energy_growth=energy_growth, max_ticks=4000)
            r.update({"k": k, "omega_dt": w * dt, "analytic_stable": w * dt < 2.0, "analytic_accepted": w * dt <= 1.0})
            cells.append(r)
    return cells


# -- the flagship tiny preset -------------------------------------------------------------------
class TinyFactory:
    """Fresh copies of the flagship ``tiny`` scene's rest state at a given ``c0`` (one Scene per c0, settled for
    ``preset.settle`` s at half the acoustic limit, restored for every cell)."""

    def __init__(self, preset="tiny", **overrides):
        self.preset = preset
        self.overrides = overrides
        self.scenes = {}

    def acoustic_dt(self, c0):
        from pnd.scenes.peristalsis import get_preset

        p = get_preset(self.preset, **self.overrides)
        return 0.25 * 0.5 * min(p.h, p.r_rep) / c0

    def __call__(self, c0):
        from pnd.scenes import peristalsis

        if c0 not in self.scenes:
            # settle at half the acoustic limit (a whole fraction of dT = 0.5 s): the rest state of this c0
            dt_settle = 0.5 / math.ceil(0.5 / (0.5 * self.acoustic_dt(c0)))
            sc = peristalsis.build(self.preset, c0=c0, dt=dt_settle, dT=0.5, **self.overrides)
            self.scenes[c0] = (sc, sc.rest)
        sc, init = self.scenes[c0]
        sc.restore(init)
        sc.membrane["gate"][:] = (sc.section == 0).astype(float)   # contract section 0 during the run
        return sc.graph


def tiny_map(dts, c0s, t_run=0.5, factory=None, log=print, every=1):
    factory = factory or TinyFactory()
    cells = []
    for c0 in c0s:
        def bounded(sim, c0=c0):
            for ns in sim.graph.nodes.values():
                if ns.kind.moves and "v" in ns.fields and ns.n:
                    vmax = float(np.sqrt((ns.fields["v"].astype(float) ** 2).sum(axis=1).max()))
                    if not vmax < c0:
                        return f"speed {vmax:.3g} m/s >= c0 = {c0:g} m/s on {ns.name!r}"
            return None

        for dt in dts:
            t0 = time.perf_counter()
            r = classify_cell(lambda: factory(c0), dt, t_run, bounded=bounded, dT=0.5, every=every)
            r.update({"c0": c0, "wall_s": time.perf_counter() - t0})
            cells.append(r)
            log(f"  c0 = {c0:<5g} dt = {dt:.3e}  pred {r['stable_dt']:.3e}  {r['outcome']:22s} ticks {r['ticks']:5d}  {r['reason'][:90]}")
    return cells


# -- output -------------------------------------------------------------------------------------
def write_csv(cells, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = list(dict.fromkeys(k for c in cells for k in c))
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for c in cells:
            w.writerow(c)
    return path


STYLE = {"stable": dict(marker="o", color="#2ca02c", label="stable (accepted, ran)"),
         "stable-but-refused": dict(marker="s", color="#98df8a", label="stable-but-refused (safety margin)"),
         "refused-unstable": dict(marker="x", color="#7f7f7f", label="refused, and unstable when forced"),
         "accepted-but-unstable": dict(marker="X", color="#d62728", label="accepted-but-unstable")}


def plot_map(cells, xkey, path, xlabel, title, predicted=None, extra_lines=(), notes=()):
    """Cells on log-log (x = parameter, y = dt) axes, the predicted boundary ``predicted = (xs, dts)`` as a line."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 5.5), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    for oc, st in STYLE.items():
        sel = [c for c in cells if c["outcome"] == oc]
        if sel:
            ax.scatter([c[xkey] for c in sel], [c["dt"] for c in sel], s=70, marker=st["marker"], color=st["color"],
                       edgecolors="black" if st["marker"] in "os" else None, linewidths=0.6,
                       label=f"{st['label']}: {len(sel)}", zorder=3)
    if predicted is not None:
        ax.plot(predicted[0], predicted[1], "k-", lw=2, label="stable_dt() (accepted below)", zorder=2)
    for xs, ys, lab, ls in extra_lines:
        ax.plot(xs, ys, "k" + ls, lw=1.2, label=lab, zorder=2)
    for x, y, text in notes:
        ax.annotate(text, (x, y), xytext=(8, 0), textcoords="offset points", fontsize=7, color="#d62728",
                    va="center", rotation=90)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("dt (s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png")
    return path


def run_dimer(img, csv_path, quick=False, log=print):
    ks = [0.09, 0.36, 1.44] if quick else [0.045, 0.09, 0.18, 0.36, 0.72, 1.44]
    w0 = dimer_omega(0.09)
    dts = [1.09 * x / w0 for x in np.geomspace(0.25, 8.0, 6 if quick else 11)]   # off the exact omega dt = 1, 2
    t0 = time.perf_counter()
    cells = dimer_map(ks, dts=dts)
    wrong = [c for c in cells if c["ran_stable"] != c["analytic_stable"] or c["accepted"] != c["analytic_accepted"]]
    log(f"dimer: {len(cells)} cells in {time.perf_counter() - t0:.1f} s: {summarise(cells)}; "
        f"disagreements with the analytic limit (omega dt < 2 stable, <= 1 accepted): {len(wrong)}")
    for c in wrong:
        log(f"   disagreement: k = {c['k']}, omega dt = {c['omega_dt']:.3f}, {c['outcome']}, {c['reason']}")
    write_csv(cells, csv_path)
    kk = np.geomspace(min(ks) / 1.3, max(ks) * 1.3, 50)
    wk = np.sqrt(2 * kk / M_DIMER)
    plot_map(cells, "k", img, "bond stiffness k (N/m)", "stability map: spring dimer (m = 1 g), velocity Verlet",
             predicted=(kk, 1.0 / wk), extra_lines=[(kk, 2.0 / wk, "analytic limit omega dt = 2", "--")])
    return cells


def run_tiny(img, csv_path, quick=False, log=print):
    c0s = [0.5, 1.0, 2.0] if quick else [0.5, 0.75, 1.0, 1.5, 2.0, 3.0]
    dts = list(2.5e-4 * 2 ** np.arange(0, 6.01, 1.0 if quick else 0.5))
    factory = TinyFactory()
    t0 = time.perf_counter()
    cells = tiny_map(dts, c0s, factory=factory, log=log)
    s = summarise(cells)
    log(f"tiny: {len(cells)} cells in {time.perf_counter() - t0:.1f} s: {s}")
    write_csv(cells, csv_path)
    cc = np.geomspace(min(c0s) / 1.2, max(c0s) * 1.2, 40)
    pred = []
    for c in cc:
        pred.append(graph_stable_dt(factory(float(c))).dt)
    # observed boundary: the largest dt that ran stable at each c0
    obs_x, obs_y = [], []
    for c in c0s:
        st = [r["dt"] for r in cells if r["c0"] == c and r["ran_stable"]]
        if st:
            obs_x.append(c)
            obs_y.append(max(st))
    # accepted-but-unstable columns that fail at the same simulated time for every dt: not a time-step failure
    notes = []
    for c in c0s:
        bad = [r for r in cells if r["c0"] == c and r["outcome"] == "accepted-but-unstable"]
        if len(bad) >= 2:
            t_fail = [r["ticks"] * r["dt"] for r in bad]
            if max(t_fail) < 1.1 * min(t_fail) and all(r["reason"].startswith("density") for r in bad):
                notes.append((c, float(np.sqrt(min(r["dt"] for r in bad) * max(r["dt"] for r in bad))),
                              f"density guard at t = {np.mean(t_fail):.2f} s for every dt:\nweak compressibility, not dt"))
                log(f"  c0 = {c:g}: {len(bad)} accepted-but-unstable cells all stop on the density guard at "
                    f"t = {min(t_fail):.4f}-{max(t_fail):.4f} s whatever dt: compressibility (c0 too low), not the time step")
    plot_map(cells, "c0", img, "sound speed c0 (m/s)",
             "stability map: flagship 'tiny' (section 0 contracting, 0.5 s)",
             predicted=(cc, np.array(pred)), extra_lines=[(obs_x, obs_y, "largest dt that ran stable", ":")], notes=notes)
    return cells


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="all", choices=("all", "tiny", "dimer"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--img", default=str(ROOT / "docs" / "img"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out"))
    a = ap.parse_args(argv)
    res = {}
    if a.scene in ("all", "dimer"):
        res["dimer"] = run_dimer(Path(a.img) / "stability_dimer.png", Path(a.out) / "stability_dimer.csv", a.quick)
    if a.scene in ("all", "tiny"):
        res["tiny"] = run_tiny(Path(a.img) / "stability_map.png", Path(a.out) / "stability_tiny.csv", a.quick)
    return res


if __name__ == "__main__":
    main()
