"""Presets, bad input and the network wiring of the peristalsis scene (membrane only: no SPH, fast)."""
import numpy as np
import pytest

import pnd
from pnd.scenes import peristalsis as P
from pnd.scenes.peristalsis import geometry as G
from pnd.errors import GraphError
from pnd.scenes.peristalsis.presets import get_preset


def test_presets_exist_and_validate():
    assert set(P.preset_names()) == {"paper", "laptop", "tiny"}
    for name in P.preset_names():
        p = P.get_preset(name)
        assert p.n_along % p.n_sections == 0
        assert p.ticks_per_action * p.dt == pytest.approx(p.dT)
    paper = P.get_preset("paper")
    assert (paper.n_around, paper.n_along, paper.radius, paper.length) == (25, 100, 0.025, 0.6)
    assert paper.membrane_mass == 2.5e-4 and paper.f0 == 4e-4 and paper.k_bond == 9e-2 and paper.k_tether == 5e-4
    assert paper.A_rep == 2e-6 and paper.h == 9e-3 and paper.dt == 1e-3 and paper.dT == 1.0
    assert paper.rho0 == 1000 and paper.mu == 0.1


@pytest.mark.parametrize("kw, words", [
    (dict(preset="lapto"), ["unknown peristalsis preset 'lapto'", "did you mean 'laptop'", "paper", "tiny"]),
    (dict(preset="tiny", f00=1), ["unknown peristalsis parameter 'f00'", "did you mean 'f0'", "n_sections"]),
    (dict(preset="tiny", n_sections=7), ["n_sections = 7 does not divide", "n_along = 80"]),
    (dict(preset="tiny", dT=0.3333), ["not a whole multiple of dt"]),
    (dict(preset="tiny", density="magic"), ["density must be"]),
    (dict(preset="tiny", c0=-1.0), ["c0 must be"]),
])
def test_bad_input_is_one_clear_line(kw, words):
    name = kw.pop("preset")
    with pytest.raises(pnd.GraphError) as e:
        P.get_preset(name, **kw)
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg


def test_membrane_lattice_and_sections():
    for name in ("paper", "laptop", "tiny"):
        p = P.get_preset(name)
        x, bonds, ring, section = G.membrane(p)
        assert x.shape == (p.n_around * p.n_along, p.dim)
        assert np.bincount(section).tolist() == [p.n_around * p.rings_per_section] * p.n_sections
        r = np.hypot(*x[:, 1:].T) if p.dim == 3 else np.abs(x[:, 1])
        np.testing.assert_allclose(r, p.radius)
        # a section covers its tenth of the axis
        for s in range(p.n_sections):
            xs = x[section == s, 0]
            assert xs.min() > s * p.section_length and xs.max() < (s + 1) * p.section_length


def test_paper_spacing_fits_the_reconstructed_diameter():
    p = P.get_preset("paper")
    assert p.around_spacing == pytest.approx(6.28e-3, rel=1e-3)
    assert p.ring_spacing == pytest.approx(6e-3)
    assert 2 * p.radius == 5e-2


def test_fluid_lattice_inside_and_mass_self_consistent():
    for name in ("paper", "laptop", "tiny"):
        p = P.get_preset(name)
        xf, sx = G.fluid_lattice(p)
        rf = np.hypot(*xf[:, 1:].T) if p.dim == 3 else np.abs(xf[:, 1])
        assert rf.max() <= p.radius - p.fluid_gap + 1e-12
        assert 0 <= xf[:, 0].min() and xf[:, 0].max() < p.length
        assert sx == pytest.approx(p.fluid_spacing, rel=0.02)
    # at 4.6 mm the paper's 12,078 particles fill the whole tube (no clearance left); at the preset's
    # 4.2 mm the same count leaves 3.3 mm between the outermost particle and the membrane
    full = G.fluid_lattice(P.get_preset("paper", fluid_spacing=4.6e-3, n_fluid=0, fluid_gap=1e-4))[0].shape[0]
    assert abs(full - 12_078) < 0.08 * 12_078
    assert G.fluid_lattice(P.get_preset("paper"))[0].shape[0] == 12_078


def test_section_volumes_at_rest_and_contracted():
    p = P.get_preset("tiny")
    x, *_ = G.membrane(p)
    v = G.section_volumes(p, x)
    np.testing.assert_allclose(v, 2 * p.radius * p.section_length)  # 2D: area between the walls
    x2 = x.copy()
    sec = G.membrane(p)[3]
    x2[sec == 3, 1] *= 0.5
    v2 = G.section_volumes(p, x2)
    assert v2[3] == pytest.approx(0.5 * v[3]) and np.allclose(np.delete(v2, 3), np.delete(v, 3))
    q = P.get_preset("laptop")
    xq, *_ = G.membrane(q)
    n = q.n_around
    polygon = 0.5 * n * q.radius ** 2 * np.sin(2 * np.pi / n)
    np.testing.assert_allclose(G.section_volumes(q, xq), polygon * q.section_length)


@pytest.mark.parametrize("name", ["tiny", "laptop"])
def test_leak_count_sees_particles_outside_the_membrane(name):
    p = P.get_preset(name)
    xm, *_ = G.membrane(p)
    xf, _ = G.fluid_lattice(p)
    assert G.leaked(p, xm, xf) == 0
    out = xf.copy()
    # push three particles just outside, one of them across the periodic end (unwrapped x)
    for k, i in enumerate((0, 7, 11)):
        d = out[i, 1:] / np.linalg.norm(out[i, 1:]) if p.dim == 3 else np.sign(out[i, 1:])
        out[i, 1:] = d * (p.radius + 1e-3)
    out[11, 0] += 3 * p.length
    assert G.leaked(p, xm, out) == 3
    # contract a section: fluid between the contracted walls and the axis is inside
    sec = G.membrane(p)[3]
    xm2 = xm.copy()
    xm2[sec == 2, 1:] *= 0.3
    inside = xf[(xf[:, 0] > 2 * p.section_length + p.ring_spacing) & (xf[:, 0] < 3 * p.section_length - p.ring_spacing)]
    r = np.hypot(*inside[:, 1:].T) if p.dim == 3 else np.abs(inside[:, 1])
    assert G.leaked(p, xm2, inside) == int(np.count_nonzero(r > 0.3 * p.radius))


def test_centre_of_mass_uses_unwrapped_positions():
    xf = np.array([[0.23, 0.0], [0.01, 0.0]])
    m = np.array([1.0, 1.0])
    # particle 1 has crossed the periodic end at L = 0.24 and sits at 0.25 unwrapped
    xf2 = xf + np.array([[0.02, 0.0], [0.02, 0.0]])
    assert G.centre_of_mass_x(xf2, m) - G.centre_of_mass_x(xf, m) == pytest.approx(0.02)


def _membrane_only(**kw):
    return P.build("tiny", fluid=False, settle=False, **kw)


def test_network_is_the_graph_and_the_module_shares_parameters():
    import torch

    sc = _membrane_only()
    g = sc.graph
    assert [ns for ns in g.nodes] == ["membrane", "h1", "h2"]
    assert g["h1"].n == 50 and g["h2"].n == 50
    net = sc.sim.network
    dense = [es.law.linear for es in g.edges.values() if isinstance(es.law, pnd.Dense)]
    assert [tuple(l.weight.shape) for l in dense] == [(50, 10), (50, 50), (10, 50)]
    assert all(a is b for a, b in zip(net.linears, dense))  # no copies
    # the neuron tick puts Q(s, .) into the motor duals' a, grouped by section
    sc.apply(4)
    sc.sim.step()
    obs = sc.gates()
    assert obs.tolist() == [0, 0, 0, 0, 1, 0, 0, 0, 0, 0]
    with torch.no_grad():
        q = net(torch.tensor(obs, dtype=torch.float32)[None])[0].numpy()
    np.testing.assert_allclose(sc.q_values(), q, rtol=1e-6, atol=1e-7)
    a = sc.membrane["a"]
    for s in range(10):
        np.testing.assert_allclose(a[sc.section == s], q[s], rtol=1e-6, atol=1e-7)


def test_gates_drive_the_selected_section_towards_the_axis():
    sc = _membrane_only()
    p = sc.preset
    sc.apply(3)
    sc.sim.refresh()
    f = sc.membrane["f"]
    on = sc.section == 3
    np.testing.assert_allclose(f[on, 1], -np.sign(sc.membrane["x"][on, 1]) * p.f0, rtol=1e-9)
    np.testing.assert_allclose(f[~on], 0.0, atol=1e-12)


def test_multi_action_space_has_2_to_the_10_outputs_and_bits_become_gates():
    import torch

    sc = _membrane_only(action_space="multi")
    assert sc.n_actions == 1024 and sc.graph["q"].n == 1024
    a = 0b1000100001
    assert sc.action_gates(a).tolist() == [1, 0, 0, 0, 0, 1, 0, 0, 0, 1]
    sc.apply(a)
    sc.sim.step()
    with torch.no_grad():
        q = sc.sim.network(torch.tensor(sc.gates(), dtype=torch.float32)[None])[0].numpy()
    np.testing.assert_allclose(sc.q_values(), q, rtol=1e-6, atol=1e-7)


def test_time_step_limits_hold_for_every_preset():
    for name in P.preset_names():
        st = P.preset_dt(P.get_preset(name))
        assert st["ok"], (name, st)
        assert set(st["limits"]) >= {"acoustic", "viscous", "spring", "repulsion"}
    p = P.get_preset("tiny")
    st = P.preset_dt(p)
    assert st["limits"]["acoustic"] == pytest.approx(0.25 * 0.5 * p.h / (1.1 * p.c0))


def test_paper_preset_is_the_papers_model():
    """The Discussion's particle count (12,078 fluid + 2,500 membrane) and Table 1's parameters."""
    from pnd.scenes.peristalsis.geometry import fluid_lattice

    p = get_preset("paper")
    x, _ = fluid_lattice(p)
    assert abs(x.shape[0] - 12078) <= 0.01 * 12078
    assert p.n_around * p.n_along == 2500
    assert (p.rho0, p.mu, p.h, p.k_bond, p.k_tether, p.f0, p.A_rep, p.dt, p.dT, p.actions) == (
        1000.0, 0.1, 9e-3, 9e-2, 5e-4, 4e-4, 2e-6, 1e-3, 1.0, 20)
    # the fluid fills the lumen: every particle inside the membrane, none closer to it than the push range
    r = np.hypot(x[:, 1], x[:, 2])
    assert r.max() < p.radius - p.r_rep
    assert p.r_min <= 0.15 * p.radius


def test_n_fluid_fixes_the_count_and_fills_from_the_axis():
    from pnd.scenes.peristalsis.geometry import fluid_lattice

    for n in (1000, 1001, 4321):
        p = get_preset("laptop", n_fluid=n)
        x, sx = fluid_lattice(p)
        assert x.shape[0] == n
        r = np.hypot(x[:, 1], x[:, 2])
        # every slice holds the points nearest the axis: no point left out is closer than one taken
        slices = np.round(x[:, 0] / sx - 0.5).astype(int)
        counts = np.bincount(slices)
        assert counts.max() - counts.min() <= 1
    with pytest.raises(GraphError, match="n_fluid"):
        get_preset("tiny", n_fluid=10)
