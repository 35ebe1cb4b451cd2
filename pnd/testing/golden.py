"""One generic golden-file tester for edge kinds (after LAMMPS' ``unittest/force-styles``).

For an edge kind, a test supplies ``build_scene(dim, periodic, rng) ->
GoldenScene``: a handful of particles (drawn from ``rng``, which has a fixed
seed per variant) connected by the kind, plus ``reference(state)``, an
independent brute-force numpy evaluation of the law that returns every
accumulator the scene's edges write (``{"set.field": array}``).  The tester
runs four variants, 2D and 3D, open and periodic (:data:`VARIANTS`), and for
each

1. evaluates the numpy reference on the initial state: the **tick-0
   accumulators** (these, not pnd's, go into the golden file);
2. builds a :class:`pnd.Simulation` and compares its tick-0 accumulators to
   the reference;
3. runs ``ticks`` ticks with pnd and, independently, with a numpy
   re-implementation of the default updater (velocity Verlet + half-step
   rates) driven by ``reference``; compares the two;
4. compares the initial state, the tick-0 accumulators and pnd's state and
   accumulators after ``ticks`` ticks with ``tests/golden/<name>.json``.

Every comparison is per array ``max|a - b| <= rtol * max(max|a|, max|b|)``
with ``rtol = 1e-12`` (an all-zero pair of arrays passes).  Golden files are
JSON with floats written by ``repr`` (exact round trip).  Regenerate with
``check_golden(..., regenerate=True)`` or ``PND_GOLDEN_REGENERATE=1 pytest``;
regeneration still requires steps 2 and 3 to pass.

Adding a kind is one test: a ``build_scene`` of about ten lines, a numpy
``reference`` using :meth:`State.pairs`, and ``check_golden("kind", build)``.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from pnd.periodic import min_image_np

VARIANTS = (("2d", 2, False), ("2d-periodic", 2, True), ("3d", 3, False), ("3d-periodic", 3, True))
"""``(label, dim, periodic)`` of the variants every golden test runs."""

SEED = 20240601
FORMAT = 1


def random_positions(rng, n: int, lo, hi) -> np.ndarray:
    """``n`` uniform random positions (m) in the box ``[lo, hi)``."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return lo + (hi - lo) * rng.random((n, lo.size))


class State:
    """A numpy copy of a graph's fields: ``state["fluid"]["x"]``, plus the box.

    Attributes ``dim``, ``L`` (box lengths, m), ``periodic`` (bool per axis).
    """

    def __init__(self, dim, L, periodic, fields, kinds):
        self.dim, self.L, self.periodic = dim, np.asarray(L, float), np.asarray(periodic, bool)
        self.fields = fields
        self.kinds = kinds

    @classmethod
    def from_graph(cls, graph):
        fields = {name: {f: np.array(a, dtype=float, copy=True) for f, a in ns.fields.items()}
                  for name, ns in graph.nodes.items()}
        kinds = {name: ns.kind for name, ns in graph.nodes.items()}
        return cls(graph.dim, graph.box.length, graph.box.periodic, fields, kinds)

    def copy(self):
        return State(self.dim, self.L, self.periodic,
                     {s: {f: a.copy() for f, a in fs.items()} for s, fs in self.fields.items()}, self.kinds)

    def __getitem__(self, name):
        return self.fields[name]

    def min_image(self, d: np.ndarray) -> np.ndarray:
        """Minimum-image fold of separations ``d`` (..., dim) (m)."""
        return min_image_np(d, self.L, self.periodic, ties="up")

    def pairs(self, dst: str, src: str, rc: float):
        """All ``(i, j, d, r)`` with ``r = |d| < rc`` (brute force), ``d = x_dst[i] - x_src[j]`` minimum image.

        On one set the pair ``i == j`` is excluded.  ``i``, ``j`` are index
        arrays, ``d`` is (npairs, dim), ``r`` (npairs,).
        """
        xd, xs = self.fields[dst]["x"], self.fields[src]["x"]
        d = self.min_image(xd[:, None, :] - xs[None, :, :])
        r = np.sqrt(np.sum(d * d, axis=-1))
        mask = r < rc
        if dst == src:
            np.fill_diagonal(mask, False)
        i, j = np.nonzero(mask)
        return i, j, d[i, j], r[i, j]


@dataclass
class GoldenScene:
    """What ``build_scene`` returns.

    graph : pnd.Graph
        The scene, fields initialised (use the ``rng`` given to ``build_scene``).
    reference : callable(State) -> dict
        Brute-force numpy accumulators ``{"set.field": array}``: every field that
        the scene's edge kernels write, evaluated on the state given.
    dt : float
        Time step (s).
    ticks : int
        Ticks run for the "after" record.
    energy : callable(State) -> float, optional
        Numpy potential energy (J), compared to the sum of ``sim.energy()``'s
        edge entries.
    """

    graph: object
    reference: Callable
    dt: float = 1e-3
    ticks: int = 5
    energy: Callable | None = None


def _dynamic(graph):
    """``"set.field"`` of every state and accumulator field (those that can change)."""
    return [f"{name}.{f}" for name, ns in graph.nodes.items() for f, spec in ns.specs.items()
            if spec.role in ("state", "accum") and np.issubdtype(np.dtype(spec.dtype), np.floating)]


def _get(graph_or_state, key):
    s, f = key.split(".", 1)
    if isinstance(graph_or_state, State):
        return graph_or_state[s][f]
    return graph_or_state.nodes[s].fields[f]


def _written(graph):
    keys = set()
    for es in graph.edges.values():
        law = es.law
        if law.clock != "physics":
            continue
        ends = [es.dst.set]
        if law.symmetric and law.connectivity in ("bonds", "radius") and es.src.set is not es.dst.set:
            ends.append(es.src.set)
        for ns in ends:
            keys |= {f"{ns.name}.{f}" for f in law.writes}
    return keys


def integrate_reference(state: State, reference, dt: float, ticks: int) -> State:
    """Numpy copy of the default updater: velocity Verlet and half-step rates, driven by ``reference``."""
    st = state.copy()

    def apply(acc):
        for key, a in acc.items():
            s, f = key.split(".", 1)
            st[s][f] = np.array(a, dtype=float)

    def stage(first):
        for name, fs in st.fields.items():
            kind = st.kinds[name]
            if kind.moves and fs["x"].shape[0] > 0:
                fs["v"] += 0.5 * dt * fs["f"] / fs["m"][:, None]
                if first:
                    fs["x"] += dt * fs["v"]
            for q, dq in kind.rates:
                if q in fs and dq in fs:
                    fs[q] += 0.5 * dt * fs[dq]

    apply(reference(st.copy()))
    for _ in range(ticks):
        stage(True)
        apply(reference(st.copy()))
        stage(False)
    return st


def _relerr(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        return float("inf")
    scale = max(float(np.max(np.abs(a), initial=0.0)), float(np.max(np.abs(b), initial=0.0)))
    diff = float(np.max(np.abs(a - b), initial=0.0))
    if diff == 0.0:
        return 0.0
    return diff / scale if scale > 0 else float("inf")


def _compare(what, got: dict, want: dict, rtol, report, label):
    missing = sorted(set(want) - set(got))
    if missing:
        raise AssertionError(f"golden {label}: {what}: pnd has no {missing}")
    worst = 0.0
    for key in want:
        e = _relerr(got[key], want[key])
        worst = max(worst, e)
        if not e <= rtol:
            raise AssertionError(f"golden {label}: {what}: {key} differs by {e:.3g} relative (> {rtol:g})\n"
                                 f"  got  {np.asarray(got[key]).ravel()[:6]}\n  want {np.asarray(want[key]).ravel()[:6]}")
    report[f"{label}: {what}"] = worst


def _tolist(d):
    return {k: np.asarray(v, float).tolist() for k, v in d.items()}


def default_directory() -> Path:
    """``tests/golden`` of the source tree (or ``$PND_GOLDEN_DIR``)."""
    env = os.environ.get("PND_GOLDEN_DIR")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2] / "tests" / "golden"


def check_golden(name: str, build_scene: Callable, regenerate: bool = False, directory=None,
                 rtol: float = 1e-12, variants=VARIANTS) -> dict:
    """Run the golden test of edge kind ``name`` (see the module docstring).

    ``build_scene(dim, periodic, rng)`` returns a :class:`GoldenScene` (or
    ``None`` to skip a variant).  Returns ``{check: worst relative error}``;
    raises AssertionError naming the variant, the check and the field.
    """
    import pnd

    path = Path(directory) if directory is not None else default_directory()
    path = path / f"{name}.json"
    regenerate = regenerate or os.environ.get("PND_GOLDEN_REGENERATE", "") not in ("", "0")
    stored = None
    if not regenerate:
        if not path.exists():
            raise AssertionError(f"golden file {path} is missing; create it with check_golden({name!r}, ..., regenerate=True) "
                                 "or PND_GOLDEN_REGENERATE=1")
        stored = json.loads(path.read_text())
    out = {"kind": name, "format": FORMAT, "rtol": rtol, "variants": {}}
    report = {}
    for k, (label, dim, periodic) in enumerate(variants):
        rng = np.random.default_rng(SEED + k)
        sc = build_scene(dim, periodic, rng)
        if sc is None:
            continue
        g = sc.graph
        s0 = State.from_graph(g)
        ref0 = {k2: np.asarray(v, float) for k2, v in sc.reference(s0.copy()).items()}
        missing = sorted(_written(g) - set(ref0))
        if missing:
            raise AssertionError(f"golden {name}/{label}: reference() must return every written accumulator; missing {missing}")
        sim = pnd.Simulation(g, sc.dt, parallel=False)
        pnd0 = {k2: np.array(_get(g, k2), dtype=float) for k2 in ref0}
        _compare("tick-0 accumulators, pnd vs numpy", pnd0, ref0, rtol, report, f"{name}/{label}")
        e0 = None
        if sc.energy is not None:
            e0 = float(sc.energy(s0.copy()))
            got = sum(v for key, v in sim.energy().items() if key not in ("kinetic", "total"))
            _compare("tick-0 potential energy, pnd vs numpy", {"U": got}, {"U": e0}, rtol, report, f"{name}/{label}")
        sim.run(sc.ticks)
        keys = _dynamic(g)
        after = {k2: np.array(_get(g, k2), dtype=float) for k2 in keys}
        refN = integrate_reference(s0, sc.reference, sc.dt, sc.ticks)
        _compare(f"after {sc.ticks} ticks, pnd vs numpy integrator", after, {k2: _get(refN, k2) for k2 in keys},
                 rtol, report, f"{name}/{label}")
        initial = {k2: _get(s0, k2) for k2 in sorted({f"{s}.{f}" for s in s0.fields for f in s0.fields[s]})}
        rec = {"dim": dim, "periodic": periodic, "dt": sc.dt, "ticks": sc.ticks,
               "initial": _tolist(initial), "tick0": _tolist(ref0), "after": _tolist(after)}
        if e0 is not None:
            rec["energy0"] = e0
        out["variants"][label] = rec
        if stored is not None:
            if label not in stored["variants"]:
                raise AssertionError(f"golden {name}: {path.name} has no variant {label!r}; regenerate it")
            want = stored["variants"][label]
            if want["ticks"] != sc.ticks or want["dt"] != sc.dt:
                raise AssertionError(f"golden {name}/{label}: ticks/dt differ from {path.name}; regenerate it")
            _compare("initial state vs golden file (did the scene or numpy's random stream change?)",
                     initial, want["initial"], rtol, report, f"{name}/{label}")
            _compare("tick-0 accumulators (numpy) vs golden file", ref0, want["tick0"], rtol, report, f"{name}/{label}")
            _compare("tick-0 accumulators (pnd) vs golden file", pnd0, want["tick0"], rtol, report, f"{name}/{label}")
            _compare("after ticks vs golden file", after, want["after"], rtol, report, f"{name}/{label}")
            if "energy0" in want and e0 is not None:
                _compare("tick-0 energy vs golden file", {"U": e0}, {"U": want["energy0"]}, rtol, report, f"{name}/{label}")
    if not out["variants"]:
        raise AssertionError(f"golden {name}: build_scene skipped every variant")
    if regenerate:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(out, indent=None, separators=(",", ":")) + "\n")
    return report
