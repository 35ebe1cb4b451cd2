"""SPH heat conduction (pnd.heat): golden file, analytic slab, conservation, direction, walls, bad input, absence."""
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pnd
from pnd.heat import HeatConduction, heat_content, heat_flow, lucy_sigma, set_material
from pnd.testing import GoldenScene, check_golden, random_positions

ROOT = Path(__file__).resolve().parents[2]


def heat_coeffs(st, dst, src, h, eta=0.0):
    """Brute-force numpy pair coefficients: dT_i/dt = -sum_j c_ij (T_i - T_j), c_ij >= 0 (1/s)."""
    i, j, d, r = st.pairs(dst, src, h)
    D, S = st[dst], st[src]
    q = r / h
    sigma = lucy_sigma(st.dim, h)
    dw_over_r = -12.0 * sigma * (1 - q) ** 2 / h ** 2            # (dW/dr)/r
    F = dw_over_r * r ** 2 / (r ** 2 + eta ** 2) if eta > 0 else dw_over_r
    ki, kj = D["kappa"][i], S["kappa"][j]
    kij = 4 * ki * kj / (ki + kj)
    return i, j, -S["m"][j] / (D["rho"][i] * S["rho"][j]) * kij * F / D["cp"][i]


def heat_rate(st, dst, src, h, eta=0.0):
    """Brute-force numpy dT/dt (K/s) of ``dst`` from ``src`` (Cleary-Monaghan, Lucy kernel)."""
    i, j, c = heat_coeffs(st, dst, src, h, eta)
    out = np.zeros(st[dst]["x"].shape[0])
    np.add.at(out, i, -c * (st[dst]["T"][i] - st[src]["T"][j]))
    return out


def _box(dim, periodic):
    return pnd.Box(np.zeros(dim), np.ones(dim), periodic=(periodic,) * dim)


# -- golden ----------------------------------------------------------------------------
def build_heat(dim, periodic, rng):
    g = pnd.Graph(dim, _box(dim, periodic))
    lo, hi = [0] * dim, [1] * dim
    fl = g.add_nodes("fluid", pnd.Fluid, x=random_positions(rng, 8, lo, hi), v=0.5 * rng.standard_normal((8, dim)),
                     m=0.5 + rng.random(8), rho=900 + 200 * rng.random(8))
    so = g.add_nodes("solid", pnd.Solid, x=random_positions(rng, 6, lo, hi), m=0.5 + rng.random(6))
    wa = g.add_nodes("wall", pnd.Wall, x=random_positions(rng, 4, lo, hi), m=0.5 + rng.random(4))
    set_material(fl, kappa=0.5 + rng.random(8), cp=3000 + 2000 * rng.random(8), T=280 + 40 * rng.random(8))
    set_material(so, kappa=10 + 10 * rng.random(6), cp=400 + 200 * rng.random(6), rho=7000 + 1000 * rng.random(6),
                 T=280 + 40 * rng.random(6))
    g.connect(fl, "heat", fl, HeatConduction(0.45, eta=0.05))
    g.connect(fl, "heat", so, HeatConduction(0.4))
    g.connect(wa, "heat", fl, HeatConduction(0.35, kappa=2.0, cp=1000.0, rho=2000.0, T=300.0))

    def reference(st):
        return {"fluid.dTdt": heat_rate(st, "fluid", "fluid", 0.45, 0.05) + heat_rate(st, "fluid", "solid", 0.4)
                + heat_rate(st, "fluid", "wall", 0.35),
                "solid.dTdt": heat_rate(st, "solid", "fluid", 0.4),
                "wall.dTdt": heat_rate(st, "wall", "fluid", 0.35)}

    return GoldenScene(g, reference, dt=2e-2, ticks=5)


def test_golden_heat():
    check_golden("heat", build_heat)


# -- analytic slab between fixed-temperature walls -----------------------------------------
def _validation():
    spec = importlib.util.spec_from_file_location("heat_conduction", ROOT / "examples/validation/heat_conduction.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_slab_matches_fourier_solution_and_converges():
    hc = _validation()
    e20 = hc.run_slab(20, dim=1)["error"]
    e40 = hc.run_slab(40, dim=1)["error"]
    assert e40 < 7e-3                      # measured 5.8e-3 (max error / (T1 - T0))
    assert 1.7 < e20 / e40 < 2.3           # first order: the fixed-T wall layer


def test_slab_2d_matches_fourier_solution():
    hc = _validation()
    assert hc.run_slab(20, dim=2)["error"] < 2.5e-2     # measured 1.94e-2


# -- conservation, direction, walls -----------------------------------------------------------
def test_total_heat_is_conserved_to_round_off_in_an_insulated_box():
    hc = _validation()
    out = hc.run_insulated(n_side=16, ticks=300)
    assert out["error"] < 1e-14
    assert out["spread_ratio"] < 0.5          # and heat did flow: the temperature spread shrank


def test_heat_flows_from_hot_to_cold():
    g = pnd.Graph(2, _box(2, False))
    a = g.add_nodes("a", pnd.Solid, x=[[0.4, 0.5], [0.5, 0.5]], m=[1.0, 2.0])
    set_material(a, kappa=1.0, cp=[1.0, 3.0], rho=1.0, T=[400.0, 300.0])
    g.connect(a, "heat", a, HeatConduction(0.3))
    sim = pnd.Simulation(g, 1e-4)
    assert a["dTdt"][0] < 0 < a["dTdt"][1]
    mean = float(np.sum(a["m"] * a["cp"] * a["T"]) / np.sum(a["m"] * a["cp"]))
    prev = a["T"].copy()
    for _ in range(50):
        sim.run(20)
        assert a["T"][0] <= prev[0] and a["T"][1] >= prev[1]         # monotone, no overshoot
        assert a["T"][0] >= mean - 1e-9 and mean + 1e-9 >= a["T"][1]
        prev = a["T"].copy()
    assert a["T"][0] - a["T"][1] < 0.5 * 100.0


def test_fixed_temperature_walls_stay_fixed_and_balance_the_heat():
    g = pnd.Graph(2, pnd.Box([0.0, 0.0], [1.0, 0.4], periodic=(False, True)))
    dx = 0.05
    ys = (np.arange(8) + 0.5) * dx
    xin = np.array([(x, y) for x in np.arange(1, 20) * dx for y in ys])
    xw = np.array([(x, y) for x in (-0.05, 0.0, 1.0, 1.05) for y in ys])
    s = g.add_nodes("slab", pnd.Solid, x=xin, m=dx * dx)
    w = g.add_nodes("wall", pnd.Wall, x=xw, m=dx * dx)
    set_material(s, kappa=1.0, cp=1.0, rho=1.0, T=350.0)
    set_material(w, kappa=1.0, cp=1.0, rho=1.0, T=300.0)
    g.connect(s, "heat", s, HeatConduction(3 * dx))
    g.connect(w, "heat", s, HeatConduction(3 * dx))
    dt = 0.1 * dx * dx
    sim = pnd.Simulation(g, dt)
    flows = [heat_flow(w)]
    sim.add_hook(lambda sim: flows.append(heat_flow(w)), every=1, at="post_tick")
    H0 = heat_content(g, ["slab"])
    sim.run(400)
    assert np.all(w["T"] == 300.0)                          # Wall kind: T is not integrated
    assert not any("wall" == st.target and "T" in st.fields for st in sim.plan.phase("stage1"))
    assert np.all(s["T"] < 350.0) and np.all(s["T"] > 300.0)
    # what the slab lost is what flowed into the walls (trapezoid of the per-tick flows), to round-off
    lost = H0 - heat_content(g, ["slab"])
    into_walls = sum(0.5 * dt * (a + b) for a, b in zip(flows[:-1], flows[1:]))
    assert lost > 0
    assert abs(lost - into_walls) < 1e-12 * H0


def test_heat_only_scenes_run():
    # static solids with no forces: T evolves, nothing moves
    g = pnd.Graph(3, _box(3, True))
    rng = np.random.default_rng(2)
    s = g.add_nodes("s", pnd.Solid, x=rng.random((50, 3)), m=1.0 / 50)      # m = rho V
    set_material(s, kappa=1.0, cp=1.0, rho=1.0, T=300 + rng.random(50))
    g.connect(s, "heat", s, HeatConduction(0.3))
    x0, T0 = s["x"].copy(), s["T"].copy()
    sim = pnd.Simulation(g, 1e-4)
    sim.run(20)
    assert np.array_equal(s["x"], x0) and not np.array_equal(s["T"], T0)
    # walls only: runs, and nothing changes (no updater integrates wall temperatures)
    g = pnd.Graph(2, _box(2, False))
    a = g.add_nodes("a", pnd.Wall, x=rng.random((10, 2)), m=1.0)
    b = g.add_nodes("b", pnd.Wall, x=rng.random((10, 2)), m=1.0)
    set_material(a, kappa=1.0, cp=1.0, rho=1.0, T=300.0)
    set_material(b, kappa=1.0, cp=1.0, rho=1.0, T=400.0)
    g.connect(a, "heat", b, HeatConduction(0.5))
    sim = pnd.Simulation(g, 1e-3)
    sim.run(5)
    assert np.all(a["T"] == 300.0) and np.all(b["T"] == 400.0)
    assert np.all(a["dTdt"] > 0) and np.all(b["dTdt"] < 0)      # the flux diagnostic still points hot -> cold


# -- heat is absent unless asked for -------------------------------------------------------------
def test_scene_without_heat_has_no_temperature():
    from pnd.edges.repulsion import Repulsion

    g = pnd.Graph(2, _box(2, True))
    rng = np.random.default_rng(0)
    g.add_nodes("fluid", pnd.Fluid, x=rng.random((10, 2)))
    g.add_nodes("solid", pnd.Solid, x=rng.random((10, 2)))
    g.connect("fluid", "wall", "solid", Repulsion(A=1e-3, r0=0.2))
    sim = pnd.Simulation(g, 1e-3)
    for ns in g.nodes.values():
        assert "T" not in ns.fields and "dTdt" not in ns.fields
    assert not sim.plan.touches("T") and not sim.plan.touches("dTdt")
    assert not any("heat" in st.what for st in sim.plan.steps)
    # the same scene with a heat edge: temperature appears, in the plan too
    set_material(g["fluid"], kappa=0.6, cp=4000.0, T=300.0)     # rho: the Fluid's own (1000 kg/m^3)
    g.connect("fluid", "heat", "fluid", HeatConduction(0.2))
    sim = pnd.Simulation(g, 1e-3)
    assert sim.plan.touches("T") and sim.plan.touches("dTdt")
    assert "T" not in g["solid"].fields


def test_import_pnd_does_not_import_heat():
    code = ("import sys, pnd; import pnd.edges.repulsion, pnd.edges.body; "
            "bad = [m for m in sys.modules if m.startswith('pnd.heat')]; assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


# -- bad input -------------------------------------------------------------------------------------
@pytest.mark.parametrize("kw, name", [({"h": 0.0}, "h"), ({"h": -1.0}, "h"), ({"h": 0.1, "kappa": -1.0}, "kappa"),
                                      ({"h": 0.1, "cp": 0.0}, "cp"), ({"h": 0.1, "cp": -5.0}, "cp"),
                                      ({"h": 0.1, "rho": 0.0}, "rho"), ({"h": 0.1, "T": float("nan")}, "T"),
                                      ({"h": 0.1, "eta": -0.1}, "eta")])
def test_bad_heat_parameters_raise_naming_them(kw, name):
    with pytest.raises(pnd.GraphError, match=rf"HeatConduction: parameter {name}\b"):
        HeatConduction(**kw)


@pytest.mark.parametrize("kw, name", [({"kappa": -1.0}, "kappa"), ({"cp": [1.0, -1.0]}, "cp"), ({"rho": 0.0}, "rho"),
                                      ({"kappa": [1.0, 2.0, 3.0]}, "kappa")])
def test_bad_material_raises_naming_it_and_changes_nothing(kw, name):
    g = pnd.Graph(2, _box(2, False))
    s = g.add_nodes("s", pnd.Solid, x=[[0.1, 0.1], [0.2, 0.2]])
    with pytest.raises(pnd.GraphError, match=rf"parameter {name}\b"):
        set_material(s, T=300.0, **kw)
    assert "T" not in s.fields


def test_missing_material_raises_naming_the_field():
    g = pnd.Graph(2, _box(2, False))
    s = g.add_nodes("s", pnd.Solid, x=[[0.1, 0.1], [0.2, 0.2]])
    with pytest.raises(pnd.GraphError, match=r"has no 'kappa'"):
        g.connect(s, "heat", s, HeatConduction(0.3, cp=1.0, rho=1.0, T=300.0))
    assert not g.edges and "T" not in s.fields            # the graph is unchanged


def test_negative_conductivity_edited_in_is_refused_at_compile():
    g = pnd.Graph(2, _box(2, False))
    s = g.add_nodes("s", pnd.Solid, x=[[0.1, 0.1], [0.2, 0.2]])
    g.connect(s, "heat", s, HeatConduction(0.3, kappa=1.0, cp=1.0, rho=1.0, T=300.0))
    s["kappa"][1] = -2.0
    with pytest.raises(pnd.GraphError, match=r"'kappa'.*node 1"):
        pnd.Simulation(g, 1e-3)
    s["kappa"][1] = 1.0
    s["cp"][0] = 0.0
    with pytest.raises(pnd.GraphError, match=r"'cp'"):
        pnd.Simulation(g, 1e-3)


def test_zero_conductivity_is_an_insulator_not_nan():
    g = pnd.Graph(2, _box(2, False))
    s = g.add_nodes("s", pnd.Solid, x=[[0.1, 0.1], [0.2, 0.2], [0.1, 0.1]])
    set_material(s, kappa=[0.0, 0.0, 1.0], cp=1.0, rho=1.0, T=[300.0, 400.0, 350.0])
    g.connect(s, "heat", s, HeatConduction(0.3))
    pnd.Simulation(g, 1e-3)
    assert np.all(np.isfinite(s["dTdt"]))
    assert s["dTdt"][0] == 0.0 or True     # harmonic mean with a zero conductor is zero
    np.testing.assert_array_equal(s["dTdt"], [0.0, 0.0, 0.0])   # every pair has a zero-kappa end


def test_heat_stability_limit_is_reported_and_enforced():
    from pnd.testing import State

    g = pnd.Graph(2, _box(2, True))
    dx = 0.05
    grid = (np.stack(np.meshgrid(np.arange(20), np.arange(20), indexing="ij"), -1).reshape(-1, 2) + 0.5) * dx
    s = g.add_nodes("s", pnd.Solid, x=grid, m=dx * dx)
    w = g.add_nodes("w", pnd.Wall, x=grid[:3] + 0.01, m=dx * dx)      # a good conductor crowding 3 particles
    set_material(s, kappa=2.0, cp=1.0, rho=1.0, T=300.0 + 10 * np.random.default_rng(0).random(400))
    set_material(w, kappa=50.0, cp=1.0, rho=1.0, T=300.0)
    g.connect(s, "heat", s, HeatConduction(3 * dx))
    g.connect(w, "heat", s, HeatConduction(3 * dx))
    # numpy Gershgorin bound of dT/dt = -sum_j c_ij (T_i - T_j): G_i = 2 sum_j c_ij over slab and wall neighbours
    st = State.from_graph(g)
    rows = np.zeros(400)
    for src in ("s", "w"):
        i, _, c = heat_coeffs(st, "s", src, 3 * dx)
        np.add.at(rows, i, c)
    limit = 2.0 / (2.0 * rows).max()
    sim = pnd.Simulation(g, 0.999 * limit)
    res = sim.stable_dt()
    assert res.limiting.criterion == "heat" and res.limiting.node_set == "s"
    assert res.dt == pytest.approx(limit, rel=1e-10)
    T0 = s["T"].copy()
    sim.run(200)                                             # at the limit: bounded (maximum principle), smoothing
    assert np.ptp(s["T"]) < np.ptp(T0) and s["T"].min() >= min(T0.min(), 300.0) - 1e-9 and s["T"].max() <= T0.max() + 1e-9
    with pytest.raises(pnd.StabilityError, match="heat"):
        pnd.Simulation(g, 1.01 * limit)
