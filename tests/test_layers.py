"""Layers: kinds speak the shared vocabulary (pnd.periodic, pnd.limits), not the solver's modules,
and the numpy minimum-image fold is written once (pnd.periodic.min_image_np)."""
import ast
import itertools
from pathlib import Path

import numpy as np
import pytest

from pnd.periodic import min_image_np

ROOT = Path(__file__).resolve().parents[1] / "pnd"
KINDS = ["edges", "sph", "heat", "nodes", "scenes/peristalsis/damping.py", "scenes/peristalsis/stop.py"]
SOLVER_VOCABULARY = {"pnd.solver.geometry", "pnd.solver.stability"}
# packages whose numpy code is checked for the floor(d / L + 0.5) fold as well
FLOOR_CHECKED = ["edges", "sph", "heat", "nodes", "scenes", "viz", "testing", "topology", "solver/stability.py", "periodic.py"]


def _files(parts):
    for part in parts:
        p = ROOT / part
        yield from ([p] if p.suffix == ".py" else sorted(p.rglob("*.py")))


def _imports(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module
            yield from (f"{node.module}.{a.name}" for a in node.names)


def test_kinds_take_the_vocabulary_from_the_neutral_modules():
    bad = [(str(f.relative_to(ROOT)), m) for f in _files(KINDS)
           for m in _imports(ast.parse(f.read_text())) if m in SOLVER_VOCABULARY]
    assert bad == []


def _is_np(call, name):
    f = call.func if isinstance(call, ast.Call) else None
    return isinstance(f, ast.Attribute) and f.attr == name and isinstance(f.value, ast.Name) and f.value.id == "np"


def _folds(tree, floor):
    """Line numbers of ``L * np.round(d / L)`` (and, with ``floor``, ``L * np.floor(d / L + 0.5)``) outside numba functions."""
    jitted = set()
    for fn in ast.walk(tree):
        if isinstance(fn, ast.FunctionDef) and any("jit" in ast.unparse(d) for d in fn.decorator_list):
            jitted.update(id(n) for n in ast.walk(fn))
    out = []
    for node in ast.walk(tree):
        if not (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Mult)) or id(node) in jitted:
            continue
        for call in (node.left, node.right):
            if _is_np(call, "round") and call.args and isinstance(call.args[0], ast.BinOp) and isinstance(call.args[0].op, ast.Div):
                out.append(node.lineno)
            if floor and _is_np(call, "floor") and call.args:
                a = call.args[0]
                if isinstance(a, ast.BinOp) and isinstance(a.op, ast.Add) and isinstance(a.left, ast.BinOp) and isinstance(a.left.op, ast.Div):
                    out.append(node.lineno)
    return out


def test_the_numpy_fold_is_written_once():
    floor_files = set(_files(FLOOR_CHECKED))
    found = {str(f.relative_to(ROOT)): lines for f in sorted(ROOT.rglob("*.py"))
             if (lines := _folds(ast.parse(f.read_text()), f in floor_files))}
    assert found == {}  # min_image_np itself folds through a rounding rule picked by name, not np.round inline


def _brute(d, L, periodic):
    """The nearest periodic copy of each separation: the minimum over shifts k L, k in -3..3, per axis."""
    d = np.asarray(d, float)
    out = d.copy()
    for a in np.flatnonzero(periodic):
        cand = d[..., a, None] + L[a] * np.arange(-3, 4)
        out[..., a] = np.take_along_axis(cand, np.abs(cand).argmin(-1)[..., None], -1)[..., 0]
    return out


@pytest.mark.parametrize("ties", ["even", "up"])
@pytest.mark.parametrize("periodic", list(itertools.product([False, True], repeat=3)))
def test_min_image_np_is_the_nearest_copy(periodic, ties):
    rng = np.random.default_rng(7)
    L = np.array([1.0, 2.5, 0.3])
    d = rng.uniform(-3.0, 3.0, (400, 3)) * L
    got = min_image_np(d, L, periodic, ties=ties)
    np.testing.assert_allclose(got, _brute(d, L, periodic), rtol=0, atol=1e-12)
    per = np.asarray(periodic)
    assert np.all(np.abs(got[:, per]) <= 0.5 * L[per] * (1 + 1e-12))
    assert np.array_equal(got[:, ~per], d[:, ~per])   # open axes untouched, bit for bit


def test_min_image_np_ties_and_broadcasting():
    L = 2.0
    half = np.array([-1.0, 1.0, 3.0])           # exactly half a box (mod L): both images equally near
    assert np.array_equal(min_image_np(half, L), [-1.0, 1.0, -1.0])          # half to even: round(±0.5) = 0, round(1.5) = 2
    assert np.array_equal(min_image_np(half, L, ties="up"), [-1.0, -1.0, -1.0])  # floor(d / L + 0.5), the kernels' rule
    d = np.full((2, 4, 3), 1.7)
    assert min_image_np(d, np.array([2.0, 2.0, 2.0]), [True, False, True]).shape == d.shape
    with pytest.raises(ValueError):
        min_image_np(half, L, ties="down")


def test_min_image_np_matches_the_kernel_fold():
    """The "up" rule is the numba min_image's arithmetic, bit for bit, on separations beyond half a box."""
    from pnd.periodic import min_image

    rng = np.random.default_rng(3)
    d = rng.uniform(-5.0, 5.0, 2000)
    d = d[np.abs(d) > 0.65]
    ref = np.array([min_image(x, 1.3, 1) for x in d])
    assert np.array_equal(min_image_np(d, 1.3, ties="up"), ref)
