"""Physics of the tiny peristalsis scene: rest, held and total contraction, wave direction, leaks, unwrapped COM."""
import numpy as np
import pytest

from pnd.scenes import peristalsis as P


@pytest.fixture(scope="module")
def tiny():
    return P.build("tiny")


def _run(sc, actions, leaks=None):
    K = sc.preset.ticks_per_action
    for a in actions:
        sc.apply(a)
        sc.sim.run(K)
        if leaks is not None:
            leaks.append(sc.leaked())


def test_rest_state_is_at_rest(tiny):
    sc = tiny
    sc.reset()
    x0 = sc.membrane["x"].copy()
    c0 = sc.com()
    sc.membrane["gate"][:] = 0
    sc.sim.run(int(2.0 / sc.preset.dt))
    assert sc.leaked() == 0
    assert np.abs(sc.fluid["rho"] / sc.preset.rho0 - 1).max() < 0.02
    assert abs(sc.com() - c0) < 1e-4
    assert np.abs(sc.membrane["x"] - x0).max() < 1e-3
    assert np.abs(sc.fluid["v"]).max() < 0.01


def test_held_contraction_closes_the_section_and_keeps_the_fluid_inside(tiny):
    sc = tiny
    sc.reset()
    v0 = sc.section_volumes()
    leaks = []
    _run(sc, [4] * 6, leaks)  # 3 s of the strongest single-section contraction
    v = sc.section_volumes()
    assert leaks == [0] * 6
    assert v[4] < v0[4] - 0.8 * sc.stroke_volume
    r = np.abs(sc.membrane["x"][sc.section == 4, 1])
    assert r.min() > sc.preset.r_min - 2 * sc.preset.f0 / sc.preset.k_stop  # the stop holds (it yields 0.5 mm per f0)


def test_all_sections_at_once_do_not_squeeze_fluid_through_the_membrane():
    sc = P.build("tiny", action_space="multi")
    leaks = []
    _run(sc, [1023] * 4, leaks)
    assert leaks == [0] * 4
    assert np.abs(sc.fluid["rho"] / sc.preset.rho0 - 1).max() < 0.1


def test_wave_pumps_forward_and_the_reverse_wave_backward(tiny):
    sc = tiny
    n = sc.preset.n_sections
    out = {}
    for name, seq in (("wave", [i % n for i in range(10)]), ("reverse", [(-i) % n for i in range(10)])):
        sc.reset()
        c0 = sc.com()
        leaks = []
        _run(sc, seq, leaks)
        out[name] = sc.com() - c0
        assert max(leaks) == 0, name
    assert out["wave"] > 0.2 * sc.preset.section_length
    assert out["reverse"] < 0
    assert abs(out["reverse"]) == pytest.approx(out["wave"], rel=0.25)  # mirror symmetry of the tube


def test_centre_of_mass_across_the_periodic_boundary():
    sc = P.build("tiny", settle=False, A_rep=0.0, wall_viscosity=False)
    L = sc.preset.length
    sc.fluid["v"][:, 0] = 0.1
    sc.sim.refresh()
    c0 = sc.com()
    t = 1.25
    sc.sim.run(int(round(t / sc.preset.dt)))
    x = sc.fluid["x"][:, 0]
    assert x.max() > L  # particles crossed the periodic end: pnd never wraps them
    assert sc.com() - c0 == pytest.approx(0.1 * t, rel=1e-9)  # Galilean invariance of SPH
    wrapped = np.mod(x, L).mean()
    assert abs((wrapped - np.mod(c0, L)) - 0.1 * t) > 0.01  # the wrapped mean is wrong


def test_stability_limits_of_the_built_scene(tiny):
    p = tiny.preset
    st = P.preset_dt(p)
    assert st["ok"] and p.dt <= st["dt_max"]
    # the core's check at rest, and with the fastest fluid speed of a pumping wave (<= 0.1 c0)
    tiny.reset()
    assert p.dt <= tiny.sim.stable_dt().dt * (1 + 1e-12)
    vmax = 0.0
    for a in range(10):
        tiny.apply(a)
        for _ in range(5):
            tiny.sim.run(p.ticks_per_action // 5)
            vmax = max(vmax, float(np.abs(tiny.fluid["v"]).max()))
    assert vmax < 0.1 * p.c0
    assert P.preset_dt(p, v_max=vmax)["ok"]
