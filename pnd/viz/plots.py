"""Plotting helpers (matplotlib, no pyplot state): training curves, work–precision, bar charts with spread."""
from __future__ import annotations

import csv
import os

import numpy as np

from pnd.extras import require
from pnd.viz.scene import VizError


def _figure(size, dpi):
    FigureCanvasAgg = require("matplotlib.backends.backend_agg", "pnd.viz plots").FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path):
    from pnd.io.base import atomic_write, ensure_writable_dir

    path = os.fspath(path)
    ensure_writable_dir(os.path.dirname(os.path.abspath(path)))
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))
    return path


def moving_average(y, window: int) -> np.ndarray:
    """Trailing moving average (the first points average what there is so far)."""
    y = np.asarray(y, dtype=float)
    if window <= 1 or y.size == 0:
        return y.copy()
    c = np.cumsum(np.insert(y, 0, 0.0))
    n = np.arange(1, y.size + 1)
    lo = np.maximum(n - window, 0)
    return (c[n] - c[lo]) / (n - lo)


def _read_columns(source) -> dict:
    if isinstance(source, (str, os.PathLike)):
        p = os.fspath(source)
        if not os.path.isfile(p):
            raise VizError(f"training_curve: no such file {p!r}")
        with open(p, newline="") as fh:
            rows = list(csv.DictReader(fh))
        if not rows:
            raise VizError(f"training_curve: {p!r} has no data rows")
        cols = {}
        for k in rows[0]:
            try:
                cols[k.strip()] = np.array([float(r[k]) if r[k] not in ("", None) else np.nan for r in rows])
            except ValueError:
                pass
        return cols
    if isinstance(source, dict):
        return {k: np.asarray(v, dtype=float) for k, v in source.items()}
    a = np.asarray(source, dtype=float)
    if a.ndim == 1:
        return {"reward": a}
    raise VizError("training_curve: give a CSV path, a dict of arrays or a 1-D array of rewards")


def _pick(cols, names, what, required=True):
    for n in names:
        if n in cols:
            return n
    if required:
        raise VizError(f"training_curve: no {what} column; looked for {list(names)}, have {sorted(cols)}")
    return None


# Axis labels, with units, of the columns pnd writes (the flagship's episodes.csv: pnd.scenes.peristalsis.training)
LABELS = {
    "dimensionless_reward": "dimensionless reward D (–)",
    "reward": "reward (as logged)",
    "agent_return": "agent return (–)",
    "episode": "episode",
    "step": "environment step",
    "epsilon": "ε, exploration probability (–)",
}


def training_curve(source, path, window: int = 20, reward=None, epsilon=None, x=None, title="training",
                   size=(8, 4.5), dpi=120, ylabel=None, xlabel=None):
    """Reward per episode (raw, faint) and its moving average, with ε on a second axis; returns the path.

    ``source``: a CSV file with a header (columns ``episode``/``step``,
    ``dimensionless_reward``/``reward``/``return``, ``epsilon``/``eps`` are
    recognised, the flagship's dimensionless reward D first; name others
    with ``x=``, ``reward=``, ``epsilon=``), a dict of arrays, or an array of
    rewards.  ``ylabel``: the reward axis' label with its unit (default: D
    (–) for ``dimensionless_reward``, else "<column> (as logged)": give the
    unit, e.g. ``ylabel="fluid displacement (m)"``).
    """
    cols = _read_columns(source)
    rk = reward or _pick(cols, ("dimensionless_reward", "reward", "return", "episode_reward", "R"), "reward")
    ek = epsilon or _pick(cols, ("epsilon", "eps", "ε"), "epsilon", required=False)
    xk = x or _pick(cols, ("episode", "step", "iteration", "tick"), "x", required=False)
    for k in (rk, ek, xk):
        if k is not None and k not in cols:
            raise VizError(f"training_curve: no column {k!r}; have {sorted(cols)}")
    y = cols[rk]
    xs = cols[xk] if xk else np.arange(1, y.size + 1)
    fig = _figure(size, dpi)
    ax = fig.add_subplot(111)
    name = "D" if rk == "dimensionless_reward" else rk
    ax.plot(xs, y, color="#4a90d9", alpha=0.3, lw=0.8, label=f"{name} per episode")
    ax.plot(xs, moving_average(y, window), color="#1f4e99", lw=2, label=f"{name}, moving average ({window})")
    ax.set_xlabel(xlabel or LABELS.get(xk or "episode", xk))
    ax.set_ylabel(ylabel or LABELS.get(rk, f"{rk} (as logged)"))
    ax.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if ek is not None:
        ax2 = ax.twinx()
        ax2.plot(xs, cols[ek], color="#d62728", lw=1.5, ls="--", label="ε (exploration)")
        ax2.set_ylabel(LABELS["epsilon"], color="#d62728")
        ax2.set_ylim(0, max(1.0, float(np.nanmax(cols[ek])) * 1.05))
        ax2.tick_params(axis="y", colors="#d62728")
        h2, l2 = ax2.get_legend_handles_labels()
        handles, labels = handles + h2, labels + l2
    ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=8, frameon=False)
    ax.set_title(title)
    return _save(fig, path)


def observed_order(h, err) -> float:
    """Least-squares slope of log(err) against log(h): the observed order of convergence."""
    h, err = np.asarray(h, float), np.asarray(err, float)
    ok = (h > 0) & (err > 0) & np.isfinite(h) & np.isfinite(err)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(h[ok]), np.log(err[ok]), 1)[0])


def work_precision(rows, path, setting="setting", error="error", wall="wall", resolution=None, title="work–precision",
                   size=(7, 5), dpi=120):
    """Log–log error against wall time (s), one line per setting, with the observed order in the legend.

    ``rows``: a list of dicts (or a CSV path) with keys ``setting``, ``error``,
    ``wall`` and a resolution (``dt``, ``h``, ``dx`` or ``n``; or name it with
    ``resolution=``).  The order is the slope of log(error) against
    log(resolution) (for ``n``, a count, against log(1/n)); without a
    resolution the legend gives the slope against wall time.
    """
    if isinstance(rows, (str, os.PathLike)):
        with open(os.fspath(rows), newline="") as fh:
            rows = list(csv.DictReader(fh))
    rows = list(rows)
    if not rows:
        raise VizError("work_precision: no rows")
    for k in (setting, error, wall):
        if k not in rows[0]:
            raise VizError(f"work_precision: rows need a {k!r} key; the first row has {sorted(rows[0])}")
    if resolution is None:
        resolution = next((k for k in ("dt", "h", "dx", "n") if k in rows[0]), None)
    groups = {}
    for r in rows:
        groups.setdefault(str(r[setting]), []).append(r)
    fig = _figure(size, dpi)
    ax = fig.add_subplot(111)
    markers = "osD^vP*X"
    for i, (name, rs) in enumerate(groups.items()):
        w = np.array([float(r[wall]) for r in rs])
        e = np.array([float(r[error]) for r in rs])
        o = np.argsort(w)
        if resolution is not None:
            h = np.array([float(r[resolution]) for r in rs])
            p = observed_order(1.0 / h if resolution == "n" else h, e)
            lab = f"{name} (order {p:.2f})"
        else:
            p = observed_order(w, e)
            lab = f"{name} (slope {p:.2f} vs wall)"
        ax.loglog(w[o], e[o], marker=markers[i % len(markers)], lw=1.5, label=lab)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel(error)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return _save(fig, path)


def bar_with_spread(results: dict, path, ylabel="value", title="evaluation", spread="std", size=(7, 4.5), dpi=120):
    """Bar chart of the mean of each entry with error bars, and the individual values as dots; returns the path.

    ``results``: ``{name: values}`` (a list of repeats) or ``{name: (mean, err)}``
    (give ``spread="given"``).  ``spread``: ``"std"`` (default), ``"sem"``, ``"minmax"``
    or ``"given"``.
    """
    if not results:
        raise VizError("bar_with_spread: no results")
    names = list(results)
    means, lo, hi, pts = [], [], [], []
    for n in names:
        v = results[n]
        if spread == "given":
            m, e = v
            means.append(float(m)); lo.append(float(e)); hi.append(float(e)); pts.append(None)
            continue
        a = np.asarray(v, dtype=float).reshape(-1)
        if a.size == 0:
            raise VizError(f"bar_with_spread: {n!r} has no values")
        m = float(a.mean())
        if spread == "std":
            e1 = e2 = float(a.std(ddof=1)) if a.size > 1 else 0.0
        elif spread == "sem":
            e1 = e2 = float(a.std(ddof=1) / np.sqrt(a.size)) if a.size > 1 else 0.0
        elif spread == "minmax":
            e1, e2 = m - float(a.min()), float(a.max()) - m
        else:
            raise VizError(f"bar_with_spread: spread must be 'std', 'sem', 'minmax' or 'given', got {spread!r}")
        means.append(m); lo.append(e1); hi.append(e2); pts.append(a)
    fig = _figure(size, dpi)
    ax = fig.add_subplot(111)
    xs = np.arange(len(names))
    ax.bar(xs, means, yerr=[lo, hi], capsize=5, color="#4a90d9", alpha=0.8, edgecolor="black", label=f"mean ± {spread}")
    rng = np.random.default_rng(0)
    for x, a in zip(xs, pts):
        if a is not None:
            ax.scatter(x + rng.uniform(-0.15, 0.15, a.size), a, s=14, color="black", zorder=3)
    ax.set_xticks(xs)
    ax.set_xticklabels(names, rotation=20 if max(len(n) for n in names) > 8 else 0)
    ax.set_ylabel(ylabel)
    ax.axhline(0, color="black", lw=0.8)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return _save(fig, path)
