"""Bad input raises GraphError naming the parameter; the density guard; summation of a lattice."""
import numpy as np
import pytest

import pnd
from pnd import sph


def small(kind=pnd.Fluid, dim=2, n=16):
    g = pnd.Graph(dim, pnd.Box(np.zeros(dim), np.ones(dim), periodic=(True,) * dim))
    x = np.random.default_rng(0).uniform(0, 1, (n, dim))
    ns = g.add_nodes("a", kind, x=x)
    return g, ns


@pytest.mark.parametrize("make,param", [
    (lambda: sph.SummationDensity(-0.1), "h"),
    (lambda: sph.SPHForce(0.0), "h"),
    (lambda: sph.TaitEOS(1000.0, -1.0), "c0"),
    (lambda: sph.TaitEOS(-5.0, 1.0), "rho0"),
    (lambda: sph.MorrisViscosity(0.1, mu=-1e-3), "mu"),
    (lambda: sph.MorrisViscosity(0.1, mu=0.0), "mu"),
    (lambda: sph.MonaghanViscosity(0.1, c0=1.0, nu=-1e-6), "nu"),
    (lambda: sph.MonaghanViscosity(0.1, c0=-1.0, a=0.1), "c0"),
    (lambda: sph.MonaghanViscosity(0.1, c0=1.0, a=float("nan")), "a"),
    (lambda: sph.SPHForce(0.1, viscosity="monaghan", nu=1e-6), "c0"),
    (lambda: sph.SPHForce(0.1, viscosity="stokes", mu=1.0), "viscosity"),
    (lambda: sph.SolidViscosity(0.1, rho0=0.0, mu=1.0), "rho0"),
    (lambda: sph.SummationDensity(0.1, kernel="gaussian"), "kernel"),
    (lambda: sph.WallState(1000.0, 1.0, no_slip="free"), "no_slip"),
])
def test_bad_parameters(make, param):
    with pytest.raises(pnd.GraphError, match=param):
        make()


def test_scheme_bad_inputs():
    g, ns = small()
    with pytest.raises(pnd.GraphError, match="kernel"):
        sph.fluid(g, ns, h=0.1, rho0=1000, c0=1, mu=1e-3, kernel="quintic")
    with pytest.raises(pnd.GraphError, match="mu"):
        sph.fluid(g, ns, h=0.1, rho0=1000, c0=1)
    with pytest.raises(pnd.GraphError, match="c0"):
        sph.fluid(g, ns, h=0.1, rho0=1000, c0=-1, mu=1e-3)
    with pytest.raises(pnd.GraphError, match="density"):
        sph.fluid(g, ns, h=0.1, rho0=1000, c0=1, mu=1e-3, density="magic")
    assert not g.edges  # nothing connected on error


@pytest.mark.parametrize("law", [lambda: sph.SummationDensity(0.1), lambda: sph.SPHForce(0.1, mu=1e-3),
                                 lambda: sph.ContinuityDensity(0.1), lambda: sph.TaitEOS(1000, 1)])
def test_sph_edge_on_solid_without_density(law):
    g, ns = small(pnd.Solid)
    with pytest.raises(pnd.GraphError, match="rho"):
        g.connect(ns, "sph", ns, law())
    assert not g.edges


def test_cutoff_above_half_box_refused():
    g, ns = small()
    with pytest.raises(pnd.GraphError, match="half the periodic box"):
        g.connect(ns, "sph", ns, sph.SummationDensity(0.6))


def test_wall_summation_needs_fluid_summation_first():
    g, ns = small()
    w = g.add_nodes("w", pnd.Wall, x=np.full((3, 2), 0.5))
    with pytest.raises(pnd.GraphError, match="first"):
        g.connect(w, "rho", ns, sph.SummationDensity(0.1))


def test_summation_density_of_a_lattice():
    for dim, hr in ((2, 2.5), (3, 2.5)):
        L, dx = 1.0, 0.1
        g = pnd.Graph(dim, pnd.Box(np.zeros(dim), np.full(dim, L), periodic=(True,) * dim))
        x = sph.lattice(np.zeros(dim), np.full(dim, L), dx)
        fl = g.add_nodes("f", pnd.Fluid, x=x, m=1000.0 * dx ** dim)
        fl["rho"][:] = 1.0
        g.connect(fl, "rho", fl, sph.SummationDensity(hr * dx))
        pnd.Simulation(g, dt=1e-3)
        assert np.allclose(fl["rho"], fl["rho"][0])
        assert fl["rho"][0] == pytest.approx(1000.0, rel=2e-3)  # 1.0003 (2D), 1.0006 (3D)


def test_density_guard_names_set_tick_and_particles():
    g, ns = small()
    sim = pnd.Simulation(g, dt=1e-3)
    sph.check_density(sim)
    ns["rho"][[3, 7]] = [-1.0, np.nan]
    sim.run(2)
    with pytest.raises(pnd.RunError, match=r"'a' at tick 2.*3: -1.*7: nan"):
        sph.check_density(sim)
    ns["rho"][[3, 7]] = 1000.0
    sim.add_hook(sph.check_density, every=1)
    sim.run(1)
    ns["rho"][5] = np.inf
    with pytest.raises(pnd.RunError, match="5: inf"):
        sim.run(1)


def test_plan_orders_density_eos_walls_forces():
    g = pnd.Graph(2, pnd.Box((0, 0), (1, 1), periodic=(True, False)))
    fl = g.add_nodes("water", pnd.Fluid, x=sph.lattice((0, 0.3), (1, 0.7), 0.1), m=10.0)
    wl = g.add_nodes("plate", pnd.Wall, x=sph.lattice((0, 0), (1, 0.3), 0.1), m=10.0)
    sph.fluid(g, fl, h=0.25, rho0=1000, c0=1, mu=1e-3, density="summation", walls=[wl], body=(0, -1))
    sim = pnd.Simulation(g, dt=1e-3)
    order = [s.target for s in sim.plan.steps if s.phase == "edges"]
    pos = {name: i for i, name in enumerate(order)}
    k = lambda a, rel, b: pos[str((a, rel, b))]  # noqa: E731
    assert k("water", "sph_density", "water") < k("plate", "sph_density", "water") < k("water", "sph_eos", "water")
    assert k("water", "sph_eos", "water") < k("water", "sph_wall_sums", "plate") < k("plate", "sph_wall_state", "plate")
    assert k("plate", "sph_wall_state", "plate") < k("plate", "sph_force", "water")
    assert "drho" not in fl.fields  # summation: no continuity rate


def _jittered(tol, every=1):
    from pnd.solver.guards import Guards

    g = pnd.Graph(2, pnd.Box((0, 0), (1, 1), periodic=(True, True)))
    x = sph.lattice((0, 0), (1, 1), 0.1)
    x += np.random.default_rng(3).uniform(-0.03, 0.03, x.shape)
    fl = g.add_nodes("water", pnd.Fluid, x=x, m=1000.0 * 0.01)
    sph.fluid(g, fl, h=0.25, rho0=1000, c0=1, mu=1e-3, density="summation")  # rho from the jittered positions
    sim = pnd.Simulation(g, dt=1e-3, guards=Guards(every=every, density_tolerance=tol))
    seen = []  # the deviation after every tick that the guard checks (sim.tick is already the next one)

    def probe(s):
        if s.tick % every == 0:
            seen.append(float(np.abs(fl["rho"] / 1000.0 - 1.0).max()))
    sim.add_hook(probe, every=1, at="post_tick")
    return sim, seen


@pytest.mark.parametrize("every", [1, 3])
def test_peak_density_deviation_is_the_largest_the_checks_saw(every):
    # the post-tick hook sees the state of the same ticks as the guard's check: the peak is their maximum
    sim, seen = _jittered(None, every)
    sim.run(30)
    assert len(seen) == 30 // every and max(seen) > 0.0
    assert sim.guards.peak_density_deviation() == {"water": pytest.approx(max(seen), rel=0, abs=0)}
    assert sim.guards.peak_density_deviation(reset=True)["water"] == max(seen)
    assert sim.guards.peak_density_deviation() == {}
    seen.clear()
    sim.run(every)
    assert sim.guards.peak_density_deviation()["water"] == seen[-1]


def test_peak_density_deviation_holds_the_value_that_tripped_the_guard():
    sim, seen = _jittered(None)
    sim.run(10)
    tol = 0.5 * max(seen)  # a tolerance the same run is known to exceed within 10 ticks
    sim2, seen2 = _jittered(tol)
    with pytest.raises(pnd.RunError, match="rho/rho0"):
        sim2.run(10)
    # the post-tick probe ran just before the check that raised: the peak is that tick's deviation
    assert sim2.guards.peak_density_deviation()["water"] == max(seen2) == seen2[-1] > tol
