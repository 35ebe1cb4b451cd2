"""Golden files of the lattice-spring edge kinds: Hooke, Tether, Drive (pnd.testing.golden)."""
import numpy as np

import pnd
from pnd.testing import GoldenScene, check_golden, random_positions


def _box(dim, periodic):
    return pnd.Box(np.zeros(dim), np.ones(dim), periodic=(periodic,) * dim)


# -- Hooke ------------------------------------------------------------------------
def build_hooke(dim, periodic, rng):
    g = pnd.Graph(dim, _box(dim, periodic))
    n = 7
    s = g.add_nodes("solid", pnd.Solid, x=random_positions(rng, n, [0] * dim, [1] * dim),
                    v=0.1 * rng.standard_normal((n, dim)), m=0.5 + rng.random(n))
    pairs = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 0], [0, 3], [2, 5]])
    k, r0 = 0.5 + rng.random(len(pairs)), 0.1 + 0.3 * rng.random(len(pairs))
    g.connect(s, "bond", s, pnd.Hooke(k=k, r0=r0), pairs=pairs)

    def reference(st):
        x = st["solid"]["x"]
        f = np.zeros_like(x)
        for (a, b), kb, rb in zip(pairs, k, r0):
            d = st.min_image(x[b] - x[a])
            r = np.linalg.norm(d)
            fb = -kb * (r - rb) * d / r
            f[b] += fb
            f[a] -= fb
        return {"solid.f": f}

    def energy(st):
        x = st["solid"]["x"]
        return sum(0.5 * kb * (np.linalg.norm(st.min_image(x[b] - x[a])) - rb) ** 2 for (a, b), kb, rb in zip(pairs, k, r0))

    return GoldenScene(g, reference, dt=1e-2, ticks=5, energy=energy)


def test_golden_hooke():
    check_golden("hooke", build_hooke)


# -- Tether (on a subset) ---------------------------------------------------------
def build_tether(dim, periodic, rng):
    g = pnd.Graph(dim, _box(dim, periodic))
    n = 6
    s = g.add_nodes("solid", pnd.Solid, x=random_positions(rng, n, [0] * dim, [1] * dim), m=0.5 + rng.random(n))
    s.add_subset("held", [0, 2, 3, 5])
    g.connect(s.subset("held"), "tether", s.subset("held"), pnd.Tether(k=0.7))
    x = s["x"]
    x += 0.05 * rng.standard_normal((n, dim))          # displaced from the anchors
    if periodic:
        x[0] += 1.0                                        # an unwrapped position: one box away
    held = s.subsets["held"]

    def reference(st):
        x, x0 = st["solid"]["x"], st["solid"]["x0"]
        f = np.zeros_like(x)
        f[held] = -0.7 * st.min_image(x[held] - x0[held])
        return {"solid.f": f}

    def energy(st):
        d = st.min_image(st["solid"]["x"][held] - st["solid"]["x0"][held])
        return 0.5 * 0.7 * float(np.sum(d * d))

    return GoldenScene(g, reference, dt=1e-2, ticks=5, energy=energy)


def test_golden_tether():
    check_golden("tether", build_tether)


# -- Drive (fixed direction and towards an axis) ----------------------------------
def build_drive(dim, periodic, rng):
    g = pnd.Graph(dim, _box(dim, periodic))
    n = 6
    a = g.add_nodes("a", pnd.Dual, x=random_positions(rng, n, [0] * dim, [1] * dim), m=0.5 + rng.random(n),
                    gate=rng.integers(0, 2, n).astype(float))
    b = g.add_nodes("b", pnd.Dual, x=random_positions(rng, n, [0] * dim, [1] * dim), m=0.5 + rng.random(n),
                    gate=rng.random(n))
    u = rng.standard_normal(dim)
    pt, ax = 0.5 * np.ones(dim), rng.standard_normal(dim)
    g.connect(a, "push", a, pnd.Drive(3e-2, direction=u))
    g.connect(b, "squeeze", b, pnd.Drive(2e-2, axis=(pt, ax)))
    un, axn = u / np.linalg.norm(u), ax / np.linalg.norm(ax)

    def reference(st):
        fa = 3e-2 * st["a"]["gate"][:, None] * un[None, :]
        rel = st["b"]["x"] - pt
        q = rel - (rel @ axn)[:, None] * axn[None, :]
        fb = -2e-2 * st["b"]["gate"][:, None] * q / np.linalg.norm(q, axis=1)[:, None]
        return {"a.f": fa, "b.f": fb}

    return GoldenScene(g, reference, dt=1e-2, ticks=5)


def test_golden_drive():
    check_golden("drive", build_drive)
