"""Every SPH edge kind against the brute-force numpy reference (shared by the 2D and 3D files)."""
import numpy as np
import pytest

import pnd
from pnd import sph
from _ref import random_scene, sph_force, summation

H = {2: 0.3, 3: 0.4}


def build(dim, periodic, wall=False, seed=0):
    box, x, v, m, rho = random_scene(dim, periodic, seed=seed)
    g = pnd.Graph(dim, box)
    nf = 40 if wall else 50
    fl = g.add_nodes("fluid", pnd.Fluid, x=x[:nf], v=v[:nf], m=m[:nf], rho=rho[:nf])
    wl = g.add_nodes("wall", pnd.Wall, x=x[nf:], v=v[nf:], m=m[nf:]) if wall else None
    return g, box, fl, wl


def fields(ns):
    return {k: np.array(a) for k, a in ns.fields.items()}


def close(a, b):
    scale = max(np.abs(b).max(), 1e-300)
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-11 * scale)


def make_tests(DIM):
    h = H[DIM]

    @pytest.mark.parametrize("periodic", [True, False])
    def test_summation_density(periodic):
        g, box, fl, wl = build(DIM, periodic, wall=True)
        g.connect(fl, "rho", fl, sph.SummationDensity(h))
        g.connect(wl, "rho", fl, sph.SummationDensity(h))
        ref_f, ref_w = fields(fl), fields(wl)
        pnd.Simulation(g, dt=1e-3)
        exp = summation(ref_f, ref_f, box, h) + summation(ref_f, ref_w, box, h, same=False)
        close(fl["rho"], exp)

    @pytest.mark.parametrize("periodic", [True, False])
    def test_eos_and_fused_force(periodic):
        g, box, fl, _ = build(DIM, periodic)
        law = sph.SPHForce(h, viscosity="monaghan", nu=1e-2, c0=10.0, rho0=1000.0, continuity=True)
        g.connect(fl, "eos", fl, sph.TaitEOS(1000.0, 10.0))
        g.connect(fl, "sph", fl, law)
        ref = fields(fl)
        ref["p"] = 10.0 ** 2 * 1000.0 / 7 * ((ref["rho"] / 1000.0) ** 7 - 1)
        pnd.Simulation(g, dt=1e-3)
        close(fl["p"], ref["p"])
        f, drho = sph_force(ref, ref, box, h, visc="monaghan", coef=law.coefficient, bh2=0.01 * h * h, continuity=True)
        close(fl["f"], f)
        close(fl["drho"], drho)

    @pytest.mark.parametrize("periodic", [True, False])
    def test_single_term_kinds(periodic):
        g, box, fl, _ = build(DIM, periodic)
        fl.require(sph.forces.PRESSURE)
        fl["p"][:] = np.linspace(-50, 200, fl.n)
        fl.require(sph.forces.DRHO)
        ref = fields(fl)
        laws = {"pressure": sph.PressureForce(h), "morris": sph.MorrisViscosity(h, mu=0.3),
                "monaghan": sph.MonaghanViscosity(h, c0=5.0, a=0.7, approach_only=True),
                "continuity": sph.ContinuityDensity(h)}
        got = {}
        for name, law in laws.items():
            gi, _, fi, _ = build(DIM, periodic)
            fi.require(sph.forces.PRESSURE)
            fi["p"][:] = ref["p"]
            gi.connect(fi, name, fi, law)
            pnd.Simulation(gi, dt=1e-3)
            got[name] = fields(fi)
        close(got["pressure"]["f"], sph_force(ref, ref, box, h)[0])
        close(got["morris"]["f"], sph_force(ref, ref, box, h, pressure=False, visc="morris", coef=0.6)[0])
        close(got["monaghan"]["f"], sph_force(ref, ref, box, h, pressure=False, visc="monaghan",
                                              coef=0.7 * h * 5.0, bh2=0.01 * h * h, approach_only=True)[0])
        close(got["continuity"]["drho"], sph_force(ref, ref, box, h, pressure=False, continuity=True)[1])

    @pytest.mark.parametrize("periodic", [True, False])
    def test_wall_boundary_and_conservation(periodic):
        g, box, fl, wl = build(DIM, periodic, wall=True)
        grav = np.zeros(DIM)
        grav[-1] = -9.81
        g.connect(fl, "eos", fl, sph.TaitEOS(1000.0, 10.0))
        sph.connect_wall(g, fl, wl, h, 1000.0, 10.0, g=grav)
        law = dict(viscosity="morris", mu=0.2, continuity=True)
        g.connect(fl, "sph", fl, sph.SPHForce(h, **law))
        g.connect(wl, "sph", fl, sph.SPHForce(h, **law))
        sim = pnd.Simulation(g, dt=1e-3)
        # wall state from the brute-force Shepard sums
        rf, rw = fields(fl), fields(wl)
        from _ref import W, pairs
        i, j, d, r = pairs(rw["x"], rf["x"], box, h, False)
        Wk = W("lucy", DIM, r, h)
        ws = np.bincount(i, Wk, minlength=wl.n)
        wp = np.bincount(i, (rf["p"][j] + rf["rho"][j] * (d @ grav)) * Wk, minlength=wl.n)
        wv = np.stack([np.bincount(i, rf["v"][j, c] * Wk, minlength=wl.n) for c in range(DIM)], 1)
        has = ws > 0
        pw = np.where(has, wp / np.where(has, ws, 1), 0.0)
        vg = np.where(has[:, None], 2 * rw["vw"] - wv / np.where(has, ws, 1)[:, None], rw["vw"])
        close(wl["p"], pw)
        close(wl["v"], vg)
        close(wl["rho"], 1000.0 * (pw / (100.0 * 1000 / 7) + 1) ** (1 / 7))
        # forces from the wall on the fluid and the reaction; momentum balance
        f1, d1 = sph_force(rf, rf, box, h, visc="morris", coef=0.4, continuity=True)
        f2, d2 = sph_force(rf, fields(wl), box, h, same=False, visc="morris", coef=0.4, continuity=True)
        fw, _ = sph_force(fields(wl), rf, box, h, same=False, visc="morris", coef=0.4, continuity=True)
        close(fl["f"], f1 + f2)
        close(fl["drho"], d1 + d2)
        close(wl["f"], fw)
        total = fl["f"].sum(0) + wl["f"].sum(0)
        assert np.abs(total).max() < 1e-12 * np.abs(fl["f"]).sum()
        assert sim.tick == 0

    @pytest.mark.parametrize("form", ["monaghan", "morris"])
    def test_solid_viscosity_conserves_momentum(form):
        box, x, v, m, rho = random_scene(DIM, True, seed=3)
        g = pnd.Graph(DIM, box)
        fl = g.add_nodes("fluid", pnd.Fluid, x=x[:30], v=v[:30], m=m[:30], rho=rho[:30])
        so = g.add_nodes("membrane", pnd.Dual, x=x[30:], v=v[30:], m=m[30:])
        law = sph.SolidViscosity(h, 1000.0, form, mu=0.1, c0=3.0)
        g.connect(so, "visc", fl, law)
        pnd.Simulation(g, dt=1e-3)
        rf, rs = fields(fl), fields(so)
        rf["rho"][:] = 1000.0
        rs["rho"] = np.full(so.n, 1000.0)
        coef = 0.2 if form == "morris" else law.params()[1] * 1000.0
        kw = dict(pressure=False, visc=form, coef=coef, bh2=0.01 * h * h, same=False)
        close(fl["f"], sph_force(rf, rs, box, h, **kw)[0])
        close(so["f"], sph_force(rs, rf, box, h, **kw)[0])
        total = fl["f"].sum(0) + so["f"].sum(0)
        assert np.abs(total).max() < 1e-12 * np.abs(fl["f"]).sum()

    def test_fluid_momentum_conservation_fused():
        g, box, fl, _ = build(DIM, True)
        sph.fluid(g, fl, h=h, rho0=1000.0, c0=10.0, nu=1e-2, viscosity="monaghan")
        pnd.Simulation(g, dt=1e-3)
        assert np.abs(fl["f"].sum(0)).max() < 1e-12 * np.abs(fl["f"]).sum()

    return {k: v for k, v in locals().items() if k.startswith("test_")}
