"""A kind written in a user's own file runs in the scheduler unchanged."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

import pnd

spec = importlib.util.spec_from_file_location("custom_edge", Path(__file__).parents[1] / "examples" / "custom_edge.py")
custom = importlib.util.module_from_spec(spec)
spec.loader.exec_module(custom)


def test_user_pair_force_matches_analytic_derivative():
    g = pnd.Graph(dim=3, box=pnd.Box([-5, -5, -5], [5, 5, 5]))
    r = 1.2
    p = g.add_nodes("p", pnd.Solid, x=[[0, 0, 0], [r, 0, 0]], m=1.0)
    g.connect(p, "lj", p, custom.LennardJones(eps=0.7, sig=1.1))
    pnd.Simulation(g, dt=1e-3)
    dUdr = 4 * 0.7 * (-12 * 1.1 ** 12 / r ** 13 + 6 * 1.1 ** 6 / r ** 7)
    np.testing.assert_allclose(p["f"][1], [-dUdr, 0, 0], rtol=1e-13)
    np.testing.assert_allclose(p["f"][0], [dUdr, 0, 0], rtol=1e-13)


def test_user_kind_conserves_energy_in_a_crystal():
    g = custom.build(n_side=5)
    sim = pnd.Simulation(g, dt=2e-3)
    e0 = sim.energy()["total"]
    sim.run(2000)
    assert abs(sim.energy()["total"] - e0) < 1e-3 * abs(e0)


def test_user_kind_validates_its_parameters():
    with pytest.raises(pnd.GraphError, match="sig"):
        custom.LennardJones(eps=1.0, sig=-1.0)
