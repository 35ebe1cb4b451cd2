"""The Newton (half-list) path visits each pair once and gives the gather's answer to round-off."""
import numpy as np
import pytest

import pnd
from pnd import sph


def _box(dim, density, viscosity, parallel, seed=0, gather=False):
    rng = np.random.default_rng(seed)
    n, dx, h = (7 if dim == 3 else 14), 6e-3, 9e-3
    L = n * dx
    x = np.indices((n,) * dim).reshape(dim, -1).T * dx + rng.normal(0, 8e-4, (n ** dim, dim))
    g = pnd.Graph(dim, pnd.Box(np.zeros(dim), np.full(dim, L), periodic=(True,) * dim))
    fl = g.add_nodes("fluid", pnd.Fluid, x=x % L, v=rng.normal(0, 1e-2, (n ** dim, dim)), m=1000.0 * dx ** dim,
                     rho=1000.0 * (1 + 0.01 * rng.standard_normal(n ** dim)))
    sph.fluid(g, fl, h=h, rho0=1000.0, c0=1.0, mu=0.1, viscosity=viscosity, density=density, kernel="lucy")
    if gather:  # the reference: every pair visited from both ends
        for es in g.edges.values():
            es.law.pair_newton = None
    return pnd.Simulation(g, dt=1e-4, parallel=parallel), fl


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("density,viscosity", [("continuity", "morris"), ("summation", "monaghan"),
                                               ("summation", "morris")])
@pytest.mark.parametrize("parallel", [False, True])
def test_newton_equals_gather(dim, density, viscosity, parallel):
    """Serial and threaded half-list passes against the gather (the same edge kinds, each pair twice)."""
    import numba

    half, fh = _box(dim, density, viscosity, parallel=parallel)
    full, ff = _box(dim, density, viscosity, parallel=parallel, gather=True)
    sph_edges = [ce for ce in half.edges if ce.conn == "radius"]
    assert sph_edges and all(ce.newton(dr) for ce in sph_edges for dr in ce.directions)
    assert not any(ce.newton(dr) for ce in full.edges for dr in ce.directions)
    if parallel:
        assert numba.get_num_threads() >= 1  # the threaded pass is exact for any thread count
    for name in ("f", "rho") + (("drho",) if density == "continuity" else ()):
        a, b = fh[name], ff[name]
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-12 * np.abs(b).max())
    # Newton's third law holds pair by pair on the half list: the total force is round-off
    assert np.abs(fh["f"].sum(axis=0)).max() < 1e-12 * np.abs(fh["f"]).sum()
    half.run(20)
    full.run(20)
    np.testing.assert_allclose(fh["x"], ff["x"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(fh["v"], ff["v"], rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("parallel", [False, True])
def test_newton_bonds_equal_gather(parallel):
    """Hooke bonds with dashpots on a jittered periodic lattice: each bond held and visited once, the
    same forces as from both ends; energy from the full list; the dashpots only dissipate."""
    from pnd.scenes.peristalsis.damping import BondDamping
    from pnd.topology import grid_bonds

    n, a = 12, 1e-2
    pairs = grid_bonds((n, n), periodic=(True, True))

    def build(gather):
        rng = np.random.default_rng(3)
        x = np.indices((n, n)).reshape(2, -1).T * a + rng.normal(0, 1e-3, (n * n, 2))
        g = pnd.Graph(2, pnd.Box(np.zeros(2), np.full(2, n * a), periodic=(True, True)))
        lat = g.add_nodes("lattice", pnd.Solid, x=x % (n * a), v=rng.normal(0, 1e-3, (n * n, 2)), m=1e-3)
        k = rng.uniform(0.5, 2.0, len(pairs))
        es = [g.connect(lat, "bond", lat, pnd.Hooke(k=k, r0=a), pairs=pairs),
              g.connect(lat, "damping", lat, BondDamping(c=2e-4), pairs=pairs)]
        if gather:
            for e in es:
                e.law.pair_newton = None
        return pnd.Simulation(g, dt=1e-3, parallel=parallel), lat, k

    half, lh, k = build(False)
    full, lf, _ = build(True)
    for ce in half.edges:
        (dr,) = ce.directions
        assert ce.newton(dr) and dr.half and dr.indices.size == len(pairs)  # each bond once
    assert not any(dr.half for ce in full.edges for dr in ce.directions)
    np.testing.assert_allclose(lh["f"], lf["f"], rtol=1e-12, atol=1e-15 * np.abs(lf["f"]).max())
    # U = sum k (r - r0)^2 / 2 over the bonds, by numpy
    d = lh["x"][pairs[:, 1]] - lh["x"][pairs[:, 0]]
    d -= n * a * np.round(d / (n * a))
    u = 0.5 * np.sum(k * (np.linalg.norm(d, axis=1) - a) ** 2)
    assert half.energy()["('lattice', 'bond', 'lattice')"] == pytest.approx(u, rel=1e-12)
    e = [half.energy()["total"]]
    p0 = (lh["m"][:, None] * lh["v"]).sum(0)
    for _ in range(5):
        half.run(10)
        full.run(10)
        e.append(half.energy()["total"])
    np.testing.assert_allclose(lh["x"], lf["x"], rtol=0, atol=1e-13)
    np.testing.assert_allclose(lh["v"], lf["v"], rtol=0, atol=1e-12 * np.abs(lf["v"]).max())
    assert np.all(np.diff(e) < 1e-6 * e[0])  # dissipation only (to the integrator's round-off)
    assert e[-1] < 0.999 * e[0]
    np.testing.assert_allclose((lh["m"][:, None] * lh["v"]).sum(0), p0, atol=1e-15)


def test_block_starts_balance_the_entries():
    """Blocks of rows with about equally many entries: each block within one row of nnz / T."""
    from pnd.solver.loops import block_starts

    rng = np.random.default_rng(8)
    counts = rng.integers(0, 40, 1001)
    counts[:50] = 200  # long first rows, as a half list's across the periodic faces
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    for T in (1, 2, 3, 4, 7):
        s = block_starts(offsets, T)
        assert s[0] == 0 and s[-1] == counts.size and np.all(np.diff(s) >= 0)
        per_block = offsets[s[1:]] - offsets[s[:-1]]
        assert per_block.sum() == offsets[-1]
        assert np.all(np.abs(per_block - offsets[-1] / T) <= counts.max())
    assert np.array_equal(block_starts(np.zeros(1, np.int64), 2), [0, 0, 0])  # no rows


def test_copies_are_summed_from_each_block():
    """The threaded pass's sum of the per-thread copies (1-3 accumulators of different shapes in one
    region) against numpy: copy t from its block's first node on, the copies left zero."""
    from pnd.solver.loops import _reducer

    rng = np.random.default_rng(9)
    n = 1000
    shapes = ((n, 3), (n,), (n, 2))
    for T in (2, 3, 5):
        starts = np.array([0] + sorted(rng.integers(0, n, T - 1)) + [n], np.int64)
        for k in (1, 2, 3):
            acc = tuple(rng.normal(size=sh) for sh in shapes[:k])
            copies = tuple(np.zeros((T - 1,) + sh) for sh in shapes[:k])
            for c in copies:
                for t in range(T - 1):
                    c[t, starts[t + 1]:] = rng.normal(size=c[t, starts[t + 1]:].shape)
            want = [a + c.sum(axis=0) for a, c in zip(acc, copies)]
            _reducer(k)(acc, copies, starts)
            for a, w, c in zip(acc, want, copies):
                np.testing.assert_allclose(a, w, rtol=1e-15, atol=1e-15)
                assert not c.any()


def test_threaded_newton_on_more_threads():
    """3 and 4 threads (numba's pool made larger than the machine in a fresh process): the threaded
    half-list pass still gives the gather's answer (more copies, more blocks)."""
    import os
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent(f"""
        import sys, numba, numpy as np
        sys.path.insert(0, {os.path.dirname(__file__)!r})
        from test_newton_loop import _box
        for T in (3, 4):
            numba.set_num_threads(T)
            half, fh = _box(3, "continuity", "morris", parallel=True)
            full, ff = _box(3, "continuity", "morris", parallel=True, gather=True)
            assert any(ce.calls is not ce.calls_1 for ce in half.edges)  # the threaded pass is bound
            for name in ("f", "drho"):
                np.testing.assert_allclose(fh[name], ff[name], rtol=1e-11, atol=1e-12 * np.abs(ff[name]).max())
            half.run(10); full.run(10)
            np.testing.assert_allclose(fh["v"], ff["v"], rtol=1e-8, atol=1e-12)
        print("ok")
    """)
    env = dict(os.environ, NUMBA_NUM_THREADS="4")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0 and out.stdout.strip().endswith("ok"), out.stderr[-3000:]
