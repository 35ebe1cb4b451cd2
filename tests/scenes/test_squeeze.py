"""The squeeze study's helpers (pnd.scenes.peristalsis.squeeze) against independent answers."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pnd.scenes.peristalsis import squeeze as S
from pnd.scenes.peristalsis.presets import get_preset


def test_lubrication_radius_solves_its_ode():
    """1/a = 1/a0 + F t / ((8/3) pi mu Ls^3) against a numerical integration of da/dt = -F a^2 / ((8/3) pi mu Ls^3)."""
    a0, F, mu, ls = 0.025, 0.1, 0.1, 0.06
    c = F / ((8.0 / 3.0) * np.pi * mu * ls ** 3)
    t = np.linspace(0.0, 3.0, 31)
    sol = solve_ivp(lambda _t, a: -c * a ** 2, (0.0, 3.0), [a0], t_eval=t, rtol=1e-10, atol=1e-14)
    assert np.allclose(S.lubrication_radius(t, a0, F, mu, ls), sol.y[0], rtol=1e-7)


@pytest.mark.parametrize("name", S.VARIANTS)
def test_variants_are_valid_presets(name):
    """Every variant is a preset that validates, with dT a whole number of ticks (the preset's own checks)."""
    p = get_preset("paper", **S.variant_overrides(name))
    assert p.n_sections == 2 and p.length == pytest.approx(0.12)
    assert abs(p.dT / p.dt - round(p.dT / p.dt)) < 1e-9


def test_force_budget_sums_to_the_tick_and_holds_the_drive():
    """Step by step, the radial forces on the contracted section add up to those of a whole force pass, and the
    drive's entry is -N_s f0 (every particle pushed to the axis with f0)."""
    from pnd.scenes.peristalsis.scene import build

    sc = build("paper", settle=False, **S.variant_overrides("dry"))
    sel = sc.section == 0
    sc.apply(0)
    sc.sim.run(50)
    budget = S._force_budget(sc, sel)
    sc.sim.refresh()
    xm = sc.membrane["x"][sel]
    r = np.sqrt(xm[:, 1] ** 2 + xm[:, 2] ** 2)
    whole = float(((sc.membrane["f"][sel][:, 1] * xm[:, 1] + sc.membrane["f"][sel][:, 2] * xm[:, 2]) / r).sum())
    assert sum(budget.values()) == pytest.approx(whole, rel=1e-9, abs=1e-12)
    drive = [v for k, v in budget.items() if "contract" in k]
    assert drive == [pytest.approx(-sel.sum() * sc.preset.f0, rel=1e-12)]


@pytest.mark.parametrize("name", list(S.WALLS))
def test_wall_runs_are_valid_presets(name):
    p = get_preset("paper", **(S.variant_overrides("no_slip") | S.WALLS[name] | {"density_tolerance": 0.2}))
    assert p.n_sections == 2 and p.fluid
    assert set(S.WALL_POISEUILLE) <= set(S.WALLS)


def test_hoop_contraction_pulls_a_round_section_with_the_papers_force():
    """On the undeformed (round) rings the hoop tension's radial force on the contracted section is -N_s f0, the
    axial drive's; the open section feels none."""
    from pnd.scenes.peristalsis.scene import build

    sc = build("paper", settle=False, **(S.variant_overrides("dry") | {"contraction": "hoop"}))
    sc.apply(0)
    for section, expect in ((0, -np.count_nonzero(sc.section == 0) * sc.preset.f0), (1, 0.0)):
        budget = S._force_budget(sc, sc.section == section)
        drive = [v for k, v in budget.items() if "contract" in k]
        assert drive == [pytest.approx(expect, rel=1e-9, abs=1e-15)]


def test_the_paper_coupling_drains_a_closing_section():
    """Hoop tension and surface friction against the paper preset's axial force and SolidViscosity (the squeeze
    study's mechanism, docs/flagship.md): after 1.5 s of contraction the section holds well under 0.6 of the fluid
    and 0.7 of the volume the old coupling keeps (0.42 and 0.55 in results/squeeze/walls.json), and nothing leaks."""
    new = S.squeeze("no_slip", 1.5, extra=S.WALLS["hoop_surface_friction"] | {"density_tolerance": 0.2})
    old = S.squeeze("no_slip", 1.5)
    assert new["fluid_in_section"][-1] < 0.6 * old["fluid_in_section"][-1]
    assert new["volume_over_rest"][-1] < 0.7 * old["volume_over_rest"][-1]
    assert max(new["leaked"]) == 0 and max(old["leaked"]) == 0
