"""Golden files of the SPH edge kinds (pnd.testing.golden): EOS + fused force, summation density, Monaghan."""
import numpy as np
import pytest

import pnd
from pnd import sph
from pnd.testing import GoldenScene, check_golden, random_positions

from _ref import summation, sph_force

RHO0, C0, MU = 1000.0, 2.0, 0.1


def _fluid(dim, periodic, rng, n=24):
    box = pnd.Box(np.zeros(dim), np.ones(dim), periodic=(periodic,) * dim)
    g = pnd.Graph(dim, box)
    fl = g.add_nodes("fluid", pnd.Fluid, x=random_positions(rng, n, [0] * dim, [1] * dim),
                     v=0.05 * rng.standard_normal((n, dim)), m=0.5 + rng.random(n),
                     rho=RHO0 * (1 + 0.02 * rng.standard_normal(n)))
    return g, fl, box


def _tait(rho):
    return C0 ** 2 * RHO0 / 7 * ((rho / RHO0) ** 7 - 1)


def _build(viscosity, density):
    def build(dim, periodic, rng):
        g, fl, box = _fluid(dim, periodic, rng)
        h = 0.45
        sph.fluid(g, fl, h=h, rho0=RHO0, c0=C0, mu=MU, viscosity=viscosity, density=density)
        es = g.edges[("fluid", "sph_force", "fluid")] if ("fluid", "sph_force", "fluid") in g.edges else None
        coef = es.law.coefficient if es is not None else 0.0
        bh2 = es.law.b * h * h if es is not None else 0.0

        def reference(st):
            s = {k: v.copy() for k, v in st["fluid"].items()}
            out = {}
            if density == "summation":
                s["rho"] = summation(s, s, box, h)
                out["fluid.rho"] = s["rho"]
            s["p"] = _tait(s["rho"])
            out["fluid.p"] = s["p"]
            f, drho = sph_force(s, s, box, h, visc=viscosity, coef=coef, bh2=bh2, continuity=density == "continuity")
            out["fluid.f"] = f
            if density == "continuity":
                out["fluid.drho"] = drho
            return out

        return GoldenScene(g, reference, dt=1e-3, ticks=4)

    return build


@pytest.mark.parametrize("viscosity,density", [("morris", "continuity"), ("monaghan", "continuity"), ("morris", "summation")])
def test_golden_sph_scheme(viscosity, density):
    check_golden(f"sph_{viscosity}_{density}", _build(viscosity, density))
