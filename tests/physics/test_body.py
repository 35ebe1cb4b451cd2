"""BodyForce: golden file, free fall exact under velocity Verlet, energy, bad input."""
import numpy as np
import pytest

import pnd
from pnd.edges.body import BodyForce
from pnd.testing import GoldenScene, check_golden, random_positions


def _box(dim, periodic):
    return pnd.Box(np.zeros(dim), np.ones(dim), periodic=(periodic,) * dim)


def build_body(dim, periodic, rng):
    g = pnd.Graph(dim, _box(dim, periodic))
    lo, hi = [0] * dim, [1] * dim
    fl = g.add_nodes("fluid", pnd.Fluid, x=random_positions(rng, 5, lo, hi), v=rng.standard_normal((5, dim)),
                     m=0.5 + rng.random(5))
    so = g.add_nodes("solid", pnd.Solid, x=random_positions(rng, 6, lo, hi), m=0.5 + rng.random(6))
    so.add_subset("heavy", [1, 4, 5])
    ga, gb = rng.standard_normal(dim), rng.standard_normal(dim)
    g.connect(fl, "gravity", fl, BodyForce(g=ga))
    g.connect(so.subset("heavy"), "drive", so.subset("heavy"), BodyForce(g=gb))
    idx = so.subsets["heavy"]

    def reference(st):
        fs = np.zeros_like(st["solid"]["x"])
        fs[idx] = st["solid"]["m"][idx, None] * gb
        return {"fluid.f": st["fluid"]["m"][:, None] * ga, "solid.f": fs}

    def energy(st):
        return -float(np.sum(st["fluid"]["m"] * (st["fluid"]["x"] @ ga))) \
               - float(np.sum(st["solid"]["m"][idx] * (st["solid"]["x"][idx] @ gb)))

    return GoldenScene(g, reference, dt=1e-2, ticks=5, energy=energy)


def test_golden_body():
    check_golden("body", build_body)


@pytest.mark.parametrize("dim", [2, 3])
def test_free_fall_is_exact_under_velocity_verlet(dim):
    rng = np.random.default_rng(dim)
    gvec = np.array([0.3, -9.81, 1.7][:dim])
    x0, v0 = rng.random((4, dim)), rng.standard_normal((4, dim))
    g = pnd.Graph(dim, pnd.Box(np.zeros(dim), np.ones(dim), periodic=(True,) * dim))
    ns = g.add_nodes("p", pnd.Solid, x=x0, v=v0, m=rng.uniform(1, 3, 4))
    g.connect(ns, "gravity", ns, BodyForce(g=gvec))
    dt, n = 1e-3, 1000
    sim = pnd.Simulation(g, dt)
    e0 = sim.energy()
    sim.run(n)
    t = n * dt
    x_exact = x0 + v0 * t + 0.5 * gvec * t * t
    v_exact = v0 + gvec * t
    assert np.abs(ns["x"] - x_exact).max() <= 1e-13 * np.abs(x_exact).max() * n ** 0.5
    assert np.abs(ns["v"] - v_exact).max() <= 1e-13 * np.abs(v_exact).max() * n ** 0.5
    # velocity Verlet conserves E = K - m g.x exactly for a constant force (to round-off)
    e1 = sim.energy()
    scale = abs(e1["kinetic"]) + abs(e1[str(("p", "gravity", "p"))])
    assert abs(e1["total"] - e0["total"]) <= 1e-12 * scale
    assert e1[str(("p", "gravity", "p"))] < e0[str(("p", "gravity", "p"))]   # it fell: U decreased


@pytest.mark.parametrize("gval", [(0.0, 1.0, 2.0), (1.0,), (np.nan, 0.0), "down", ()])
def test_bad_g_raises_naming_it(gval):
    g = pnd.Graph(2, _box(2, False))
    ns = g.add_nodes("p", pnd.Solid, x=[[0.5, 0.5]])
    with pytest.raises(pnd.GraphError, match=r"BodyForce: parameter g\b"):
        g.connect(ns, "gravity", ns, BodyForce(g=gval))
    assert not g.edges


def test_body_force_needs_mass():
    g = pnd.Graph(2, _box(2, False))
    g.add_nodes("n", pnd.Neuron, n=3)
    with pytest.raises(pnd.GraphError):
        g.connect("n", "gravity", "n", BodyForce(g=(0.0, -1.0)))


def test_body_force_limit_needs_a_length_scale():
    from pnd.edges.repulsion import Repulsion

    g = pnd.Graph(2, _box(2, False))
    ns = g.add_nodes("p", pnd.Solid, x=[[0.2, 0.2], [0.5, 0.5]])
    g.connect(ns, "gravity", ns, BodyForce(g=(0.0, -4.0)))
    assert pnd.Simulation(g, 10.0).stable_dt().limiting is None       # free fall: no limit
    g.connect(ns, "rep", ns, Repulsion(A=0.0, r0=0.1))
    res = pnd.Simulation(g, 1e-3).stable_dt()
    assert res.limiting.criterion == "body force"
    assert res.dt == pytest.approx(0.25 * np.sqrt(0.1 / 4.0), rel=1e-12)
