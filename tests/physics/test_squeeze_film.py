"""Reynolds' squeeze film (pnd.validation.squeeze_film) with the flagship's coupling (surface Eq. 4 push +
SolidViscosity), coarse (dx = 2 mm), the film closing from 6 to 4.5 dx at the study's speed.

What holds: no fluid crosses a plate, and the force the film puts on the plates is of Reynolds' size
(between 1 and 2.2 times mu Lp^3 V / h^3 at 4.5-6 dx, h the measured fluid layer).  What does not
(strict xfails, the finding of the case, numbers in results/squeeze_film): the pressure in the film is
not Reynolds' parabola (nearly flat, with most of the drop at the plate ends), and the wall term's share
of the force (no-slip minus free-slip) is well under Reynolds' force: the SPH film resists a squeeze
about as much without wall friction as with it."""
import pytest

from pnd.validation import squeeze_film as sf

QUICK = dict(dx=2e-3, gap1=0.009, V=sf.speed(), settle=0.2, t_startup=0.2, bins=2, profile_gap=0.0095)


@pytest.fixture(scope="module")
def no_slip():
    return sf.run(**QUICK)


@pytest.fixture(scope="module")
def free_slip():
    return sf.run(no_slip=False, **QUICK)


@pytest.mark.slow
def test_no_fluid_crosses_a_plate(no_slip):
    assert no_slip["leaked"] == 0


@pytest.mark.slow
def test_force_is_of_reynolds_size_at_resolved_gaps(no_slip):
    ratios = [b["ratio"] for b in no_slip["bins"]]
    assert ratios and all(4.3 < b["h_dx"] < 6.0 for b in no_slip["bins"])
    # measured 1.5-1.7 (results/squeeze_film): above Reynolds, by less than a factor 2.2
    assert all(1.0 < r < 2.2 for r in ratios), ratios


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the film's pressure is nearly flat (most of the drop at the plate ends), "
                                       "not Reynolds' parabola: rms error ~0.3 of the peak")
def test_pressure_profile_is_reynolds(no_slip):
    assert no_slip["profile_error"] < 0.15


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the free-slip film carries most of the force: the wall term adds "
                                       "well under Reynolds' force (results/squeeze_film)")
def test_wall_term_carries_the_lubrication_force(no_slip, free_slip):
    for a, b in zip(no_slip["bins"], free_slip["bins"]):
        assert (a["F"] - b["F"]) / a["F_R"] > 0.8
