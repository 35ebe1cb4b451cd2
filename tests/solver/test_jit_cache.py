"""The on-disk kernel cache (``pnd.jit``): a fresh process loads what an earlier one compiled, an
edited kind or any change of its closure compiles anew, and two kernels never share a file."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numba
import numpy as np
import pytest

from pnd import jit

# A user's kind in its own file: a linear spring towards the origin, F = -C x, with C written in the
# source, so an edit of the file changes the compiled kernel and the force it gives.
KIND = '''
from pnd.edges.base import EdgeKind
from pnd.jit import njit

C = {c}

@njit(inline="always")
def pull_node(i, e, dst, ef, p, acc, L, per):
    for k in range(dst[0].shape[1]):
        acc[0][i, k] -= C * dst[0][i, k]

class Pull(EdgeKind):
    name = "pull"
    connectivity = "self"
    dst_reads = ("x",)
    writes = ("f",)
    node = pull_node

    def params(self):
        return (0.0,)
'''

CHILD = '''
import json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
import pnd
from pnd import jit
from mykind import Pull

g = pnd.Graph(dim=3)
p = g.add_nodes("p", pnd.Solid, x=[[1.0, 2.0, 3.0], [-1.0, 0.5, 0.0]], m=1.0)
g.connect(p, "pull", p, Pull())
g.connect(p, "bond", p, pnd.Hooke(k=2.0), pairs=[(0, 1)])
sim = pnd.Simulation(g, dt=1e-3)
f = p["f"].copy()
sim.run(3)
print(json.dumps({"f": f.tolist(), "x": p["x"].tolist(), **jit.cache_stats()}))
'''


def _child(tmp_path, cache):
    env = dict(os.environ, PND_CACHE_DIR=str(cache), PND_QUIET="1")
    r = subprocess.run([sys.executable, "-c", CHILD, str(tmp_path)], env=env, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def _expected_force(c):
    x = np.array([[1.0, 2.0, 3.0], [-1.0, 0.5, 0.0]])
    d = x[0] - x[1]
    r = np.linalg.norm(d)
    fb = -2.0 * (r - r) * d / r  # the bond's rest length is its initial length: no force at start
    return -c * x + np.array([fb, -fb])


def test_a_fresh_process_loads_every_kernel_and_an_edited_kind_compiles_anew(tmp_path):
    cache = tmp_path / "kernels"
    (tmp_path / "mykind.py").write_text(KIND.format(c=1.5))
    first = _child(tmp_path, cache)
    assert first["misses"] > 0 and first["hits"] == 0
    np.testing.assert_allclose(first["f"], _expected_force(1.5), rtol=1e-14)

    second = _child(tmp_path, cache)  # same sources: everything from disk, the same trajectory
    assert second["misses"] == 0 and second["hits"] > 0
    assert second["x"] == first["x"]

    (tmp_path / "mykind.py").write_text(KIND.format(c=4.0))  # the user edits the kind's file
    edited = _child(tmp_path, cache)
    assert 0 < edited["misses"] < first["misses"]  # the loop holding the kind; pnd's own kernels still load
    np.testing.assert_allclose(edited["f"], _expected_force(4.0), rtol=1e-14)  # the new code runs


# Two closures of one factory, each calling a threaded inner kernel: the shape of pnd's neighbour loops
# (a serial wrapper calling a prange pass), whose threaded body numba shares between callers by symbol name.
SCALER = """
import json, sys
import numba
import numpy as np
from pnd import jit

def make(c):
    @jit.njit(parallel=True)
    def scale(a):
        for i in numba.prange(a.shape[0]):
            a[i] = c * a[i]

    @jit.njit
    def outer(a):
        scale(a)
    return outer

out = []
for c in sys.argv[1:]:
    a = np.ones(4)
    make(float(c))(a)
    out.append(float(a[0]))
print(json.dumps({"out": out, **jit.cache_stats()}))
"""


def test_kernels_compiled_by_different_processes_never_share_code_when_loaded_together(tmp_path):
    """Process A compiles the factor-2 kernel, B (the same script, so the same compile order) the
    factor-3 one; a process loading both from disk must run each one's own code (numba numbers its
    symbols per process, so A's and B's would share names without pnd.jit's random numbering)."""
    env = dict(os.environ, PND_CACHE_DIR=str(tmp_path / "kernels"), PND_QUIET="1")

    def run(*factors):
        r = subprocess.run([sys.executable, "-c", SCALER, *map(str, factors)], env=env, capture_output=True,
                           text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout.strip().splitlines()[-1])

    assert run(2)["out"] == [2.0] and run(3)["out"] == [3.0]
    for order in ((2, 3), (3, 2)):
        both = run(*order)
        assert both["misses"] == 0 and both["hits"] > 0  # both came from disk
        assert both["out"] == [float(c) for c in order]


def _factory(fn, c):
    @jit.njit
    def k(a):
        return fn(a[0]) + c
    return k


@numba.njit(inline="always")
def _two(x):
    return 2.0 * x


@numba.njit(inline="always")
def _three(x):
    return 3.0 * x


@pytest.fixture
def fresh(monkeypatch):
    """pnd's files as this process imported them (an edit of the tree while tests run would turn caching off)."""
    monkeypatch.setattr(jit._TREE, "fresh", lambda: True)


def test_fingerprint_follows_what_the_kernel_is_made_of(fresh):
    a, b = _factory(_two, 1.0), _factory(_two, 1.0)
    assert jit.fingerprint(a) == jit.fingerprint(b)  # two closures of the same make: one kernel
    assert jit.fingerprint(_factory(_three, 1.0)) != jit.fingerprint(a)  # another function in a cell
    assert jit.fingerprint(_factory(_two, 1.5)) != jit.fingerprint(a)  # another constant
    arr1, arr2 = np.arange(3.0), np.arange(3.0) + 1
    assert jit.fingerprint(_factory(_two, arr1)) != jit.fingerprint(_factory(_two, arr2))  # array contents

    class Opaque:
        pass

    assert jit.fingerprint(_factory(_two, Opaque())) is None  # nothing stable to key on: not cached


def test_kernels_of_one_name_never_share_a_file(tmp_path, monkeypatch, fresh):
    monkeypatch.setenv("PND_CACHE_DIR", str(tmp_path))
    ks = [_factory(_two, 1.0), _factory(_three, 1.0), _factory(_two, 7.0)]
    x = np.array([2.0])
    assert [k(x) for k in ks] == [5.0, 7.0, 11.0]
    files = sorted(p.name for p in tmp_path.rglob("*.nbc"))
    assert len(files) == 3 and len(set(files)) == 3
    # a file whose stored key is not the one asked for is never loaded (as a renamed or raced file would be)
    c0 = ks[0]._cache._cache_file
    name, _ = c0._name("some key")
    (tmp_path / next(tmp_path.iterdir()).name / name).write_bytes((tmp_path / next(tmp_path.rglob("*.nbc")).relative_to(tmp_path)).read_bytes())
    assert c0.load("some key") is None


def test_the_cache_can_be_turned_off(tmp_path, monkeypatch, fresh):
    monkeypatch.setenv("PND_CACHE_DIR", "off")
    assert jit.cache_dir() is None
    k = _factory(_two, 3.0)
    assert k(np.array([1.0])) == 5.0
    assert not isinstance(k._cache, jit._Cache)
    monkeypatch.setenv("PND_CACHE_DIR", str(tmp_path / "here"))
    assert jit.cache_dir() == tmp_path / "here"
    k2 = _factory(_two, 3.5)
    k2(np.array([1.0]))
    assert jit.cache_info()["files"] == 1 and jit.clear_cache() == 1 and jit.cache_info()["files"] == 0


def test_a_process_whose_pnd_sources_change_under_it_stops_caching(tmp_path, monkeypatch):
    monkeypatch.setenv("PND_CACHE_DIR", str(tmp_path))
    assert jit._TREE.fresh() and jit.fingerprint(_factory(_two, 9.0)) is not None
    # as if a file of pnd had been edited after this process imported pnd: its modules may be stale
    stamps = dict(jit._TREE.stamps)
    first = next(iter(stamps))
    monkeypatch.setattr(jit._TREE, "stamps", {**stamps, first: (0, 0)})
    monkeypatch.setattr(jit._TREE, "_checked", 0.0)
    monkeypatch.setattr(jit._TREE, "_fresh", True)
    assert not jit._TREE.fresh()
    k = _factory(_two, 9.5)
    assert jit.fingerprint(k) is None
    assert k(np.array([1.0])) == 11.5  # still compiles and runs, only nothing is kept
    assert not list(tmp_path.rglob("*.nbc"))


LAYER = """
import json, sys
import numpy as np
import pnd
from pnd import jit

g = pnd.Graph(3, pnd.Box(np.zeros(3), np.ones(3)))
m = g.add_nodes("m", pnd.Dual, x=np.random.default_rng(0).random((50, 3)) * 0.5 + 0.25, m=1e-3)
g.connect(m, "tether", m, pnd.Tether(k=1e-3))
if sys.argv[1] == "threaded":  # the threaded loops first, then their one-thread wrappers
    import numba

    sim = pnd.Simulation(g, dt=1e-3, parallel=True)
    numba.set_num_threads(2)
    sim.threads = 2
    sim.run(3)
    numba.set_num_threads(1)
    sim.threads = 1
    sim.run(3)
else:  # nothing here touches numba's threads before the first tick
    sim = pnd.Simulation(g, dt=1e-3, parallel=False)
    sim.run(3)
print(json.dumps({"x": float(m["x"].sum()), **jit.cache_stats()}))
"""


def test_a_process_running_only_cached_kernels_first_loads_the_threading_layer(tmp_path):
    """A process whose every kernel came from disk, built by a process that compiled the threaded loops
    first, ran a serial wrapper (it sets numba's thread count by the layer's C symbol) before numba had
    loaded its threading layer, and died of a segmentation fault.  pnd.jit loads the layer before the
    first kernel from disk."""
    env = dict(os.environ, PND_CACHE_DIR=str(tmp_path / "kernels"), PND_QUIET="1", NUMBA_NUM_THREADS="2")

    def run(mode):
        r = subprocess.run([sys.executable, "-c", LAYER, mode], env=env, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
        return json.loads(r.stdout.strip().splitlines()[-1])

    run("threaded")
    serial = run("serial")
    assert serial["misses"] == 0 and serial["hits"] > 0  # every kernel from disk: the case that crashed
    assert serial["x"] == run("serial")["x"]
