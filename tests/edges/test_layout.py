"""Kernels name their fields (``pnd.edges.layout.by_name``): the rewrite compiles to the positional
kernel bit for bit, refuses names its layout lacks, and no shipped kind indexes a field tuple by number."""
from __future__ import annotations

import ast
from pathlib import Path

import numba
import numpy as np
import pytest

import pnd
from pnd.edges.layout import by_name
from pnd.errors import GraphError

ROOT = Path(pnd.__file__).resolve().parent


@numba.njit(inline="always")
def _positional(i, j, e, d, r, src, dst, ef, p, acc):
    w = ef[1][e] * src[0][j] / (dst[1][i] + p[0])
    for c in range(len(d)):
        acc[0][i, c] += w * d[c] - p[1] * dst[0][i, c]
    acc[1][i] += w * r


@numba.njit(inline="always")
@by_name(src=("m",), dst=("v", "rho"), ef=("r0", "k"), acc=("f", "q"), p=("a", "b"))
def _named(i, j, e, d, r, src, dst, ef, p, acc):
    w = ef.k[e] * src.m[j] / (dst.rho[i] + p.a)
    for c in range(len(d)):
        acc.f[i, c] += w * d[c] - p.b * dst.v[i, c]
    acc.q[i] += w * r


def _loop(kernel):
    @numba.njit
    def run(pairs, d, r, src, dst, ef, p, acc):
        for e in range(pairs.shape[0]):
            i, j = pairs[e, 0], pairs[e, 1]
            kernel(i, j, e, (d[e, 0], d[e, 1], d[e, 2]), r[e], src, dst, ef, p, acc)
    return run


def test_named_kernel_equals_the_positional_one_bit_for_bit():
    rng = np.random.default_rng(3)
    n, m = 40, 300
    pairs = rng.integers(0, n, (m, 2))
    d, r = rng.normal(size=(m, 3)), rng.random(m)
    src = (rng.random(n),)
    dst = (rng.normal(size=(n, 3)), 1 + rng.random(n))
    ef = (rng.random(m), rng.random(m))
    p = (0.3, 0.7)
    out = []
    for k in (_positional, _named):
        acc = (np.zeros((n, 3)), np.zeros(n))
        _loop(k)(pairs, d, r, src, dst, ef, p, acc)
        out.append(acc)
    for a, b in zip(*out):
        np.testing.assert_array_equal(a, b)
    assert _named.py_func.pnd_layout["acc"] == ("f", "q")


def test_a_name_the_layout_lacks_is_refused_naming_it():
    with pytest.raises(GraphError, match=r"dst\.rh0: dst holds \('v', 'rho'\), not 'rh0'"):
        @by_name(dst=("v", "rho"))
        def bad(i, j, e, d, r, src, dst, ef, p, acc):
            acc[0][i] += dst.rh0[i]
    with pytest.raises(GraphError, match="unknown tuples"):
        by_name(fields=("x",))


KERNEL_TUPLES = {"src", "dst", "acc", "ef"}


def _positional_uses(path: Path):
    tree = ast.parse(path.read_text())
    for fn in ast.walk(tree):
        if not isinstance(fn, ast.FunctionDef):
            continue
        args = {a.arg for a in fn.args.args}
        if not ({"acc", "dst"} <= args or {"acc", "src"} <= args or "ef" in args):
            continue  # not a pair or node kernel
        for node in ast.walk(fn):
            if (isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name)
                    and node.value.id in KERNEL_TUPLES and node.value.id in args):
                yield f"{path.name}:{node.lineno} {fn.name}: {ast.unparse(node)}"


def test_no_shipped_kind_indexes_a_field_tuple_by_number():
    files = [p for sub in ("edges", "sph", "heat", "scenes") for p in sorted((ROOT / sub).rglob("*.py"))]
    assert len(files) > 15
    found = [u for f in files for u in _positional_uses(f)]
    assert not found, "kernels indexing src/dst/acc/ef by position:\n" + "\n".join(found)
    # the scan does see positional kernels (this file's own reference kernel is one)
    assert list(_positional_uses(Path(__file__)))
