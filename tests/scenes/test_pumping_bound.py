"""The energy bound on a wave's D (pnd.scenes.peristalsis.bound) against independent integrals."""
import math

import numpy as np
import pytest

from pnd.scenes.peristalsis.bound import pumping_bound
from pnd.scenes.peristalsis.presets import get_preset


def _poiseuille_dissipation_3d(Q, R, mu, n=20001):
    """mu int |du/dr|^2 dA of the Poiseuille profile carrying Q through radius R (W/m), by quadrature."""
    r = np.linspace(0.0, R, n)
    U = Q / (math.pi * R ** 2)
    dudr = -4.0 * U * r / R ** 2            # u = 2 U (1 - r^2/R^2)
    return float(np.trapezoid(mu * dudr ** 2 * 2 * math.pi * r, r))


def _poiseuille_dissipation_2d(Q, b, w, mu, n=20001):
    y = np.linspace(-b, b, n)
    U = Q / (2 * b * w)
    dudy = -3.0 * U * y / b ** 2            # u = 3/2 U (1 - y^2/b^2)
    return float(np.trapezoid(mu * dudy ** 2 * w, y))


@pytest.mark.parametrize("name", ["paper", "laptop", "tiny"])
def test_bound_is_work_over_least_dissipation(name):
    """D_max^2 = (work of one contraction) / (least dissipation of its share at D = 1), the dissipation
    integrated from the velocity profile rather than from the closed form the module uses."""
    p = get_preset(name)
    b = pumping_bound(p, hold=1)
    q = b["stroke_volume_m3"] / p.dT
    if p.dim == 3:
        per_length = _poiseuille_dissipation_3d(q, p.radius, p.mu)
    else:
        per_length = _poiseuille_dissipation_2d(q, p.radius, 1.0, p.mu)  # per unit depth
    diss = per_length * p.length * p.dT
    assert b["dissipation_at_D1_J"] == pytest.approx(diss, rel=1e-6)
    assert b["pressure_at_D1_Pa"] * q * p.dT == pytest.approx(diss, rel=1e-6)  # dp Q over one action
    n_s = (p.n_around * p.n_along if p.dim == 3 else 2 * p.n_along) // p.n_sections
    assert b["work_per_contraction_J"] == pytest.approx(n_s * p.f0 * (p.radius - p.r_min))
    assert b["D_max"] == pytest.approx(math.sqrt(b["work_per_contraction_J"] / diss), rel=1e-6)


def test_bound_scales_with_hold_and_viscosity():
    """Holding each contraction k actions spreads the flux over k dT: D_max grows as sqrt(k); and as 1/sqrt(mu)."""
    p = get_preset("paper")
    d1 = pumping_bound(p, 1)["D_max"]
    assert pumping_bound(p, 4)["D_max"] == pytest.approx(2 * d1)
    assert pumping_bound(p, 1, mu=p.mu / 100)["D_max"] == pytest.approx(10 * d1)
    with pytest.raises(ValueError, match="hold"):
        pumping_bound(p, 0)


def test_paper_one_second_wave_cannot_reach_08():
    """The paper's parameters (f0, mu, dT, geometry): a wave of one section per action is bounded well below 0.8,
    and the measured baseline lies under the bound (results/baseline-paper: 0.130)."""
    b = pumping_bound(get_preset("paper"), 1)
    assert b["D_max"] < 0.8
    import json
    import os

    path = os.path.join(os.path.dirname(__file__), "..", "..", "results", "baseline-paper", "baseline.json")
    with open(path) as f:
        measured = json.load(f)["wave"]["dimensionless_reward_mean"]
    assert measured <= b["D_max"]
