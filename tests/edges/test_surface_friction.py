"""No-slip friction on the membrane surface (pnd.edges.surface_friction): against a brute-force nearest-facet
evaluation, the wall stress of plane Couette flow, momentum conservation, and clear errors."""
import numpy as np
import pytest

import pnd
from pnd.edges import surface as S
from pnd.errors import GraphError
from pnd.topology import tube_lattice
from pnd.topology.facets import surface_facets

MU, RHO0, R0 = 0.1, 1000.0, 6e-3


def _scene(xf, vf, mf, xm, vm, facets, box, s_min=None):
    g = pnd.Graph(3, box)
    fl = g.add_nodes("fluid", pnd.Solid, x=xf, m=mf, v=vf)
    mem = g.add_nodes("membrane", pnd.Solid, x=xm, m=2.5e-4, v=vm)
    fr = dict(mu=MU, rho0=RHO0) if s_min is None else dict(mu=MU, rho0=RHO0, s_min=s_min)
    S.connect_surface(g, fl, mem, facets, A=0.0, r0=R0, friction=fr)  # A = 0: only the friction acts
    sim = pnd.Simulation(g, dt=1e-4)
    sim.refresh()
    return fl, mem


def test_forces_against_the_nearest_facet_by_brute_force_and_momentum_is_conserved():
    rng = np.random.default_rng(11)
    n_around, n_along, R, L = 10, 12, 0.02, 0.12
    xm, bonds, _ = tube_lattice(n_around, n_along, R, L, dim=3)
    xm = xm + rng.normal(scale=1.0e-3, size=xm.shape)
    vm = rng.normal(scale=1e-2, size=xm.shape)
    facets = surface_facets(bonds, 3, xm.shape[0])
    n = 120
    ang = rng.uniform(0, 2 * np.pi, n)
    rad = R + rng.uniform(-7e-3, -1e-3, n)
    xf = np.stack([rng.uniform(0, L, n), rad * np.cos(ang), rad * np.sin(ang)], 1)
    vf = rng.normal(scale=1e-2, size=xf.shape)
    mf = 7.4e-5
    box = pnd.Box([0, -0.05, -0.05], [L, 0.05, 0.05], periodic=(True, False, False))
    fl, mem = _scene(xf, vf, mf, xm, vm, facets, box)
    expect = np.zeros_like(xf)
    for i, p in enumerate(xf):
        best = (np.inf, None, None, None)
        for t in facets:
            a = xm[t[0]]
            b, c, dp = xm[t[1]] - a, xm[t[2]] - a, p - a
            for v_ in (b, c, dp):
                v_[0] -= L * np.round(v_[0] / L)
            qx, qy, qz, u, v, w = S.closest_on_triangle.py_func(*dp, *b, *c)
            sep = dp - np.array([qx, qy, qz])
            s = np.linalg.norm(sep)
            if s < best[0]:
                best = (s, sep / s, t, (u, v, w))
        s, nrm, t, wts = best
        if s < R0:
            vq = sum(wk * vm[k] for wk, k in zip(wts, t))
            rel = vf[i] - vq
            ut = rel - rel.dot(nrm) * nrm
            expect[i] = -MU * (mf / RHO0) ** (2 / 3) * ut / max(s, 0.1 * R0)
    assert np.count_nonzero(np.linalg.norm(expect, axis=1)) > 40
    np.testing.assert_allclose(fl["f"], expect, rtol=1e-9, atol=1e-18)
    np.testing.assert_allclose(mem["f"].sum(0), -fl["f"].sum(0), atol=1e-18)


def _plate(U, L=0.06, n=10):
    """A flat triangulated sheet at z = 0 (periodic in x and y), moving along x at U (m/s)."""
    a = L / n
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    xm = np.stack([i.ravel() * a, j.ravel() * a, np.zeros(n * n)], 1)
    idx = np.arange(n * n).reshape(n, n)
    t1 = np.stack([idx, np.roll(idx, -1, 0), np.roll(idx, -1, 1)], -1).reshape(-1, 3)
    t2 = np.stack([np.roll(idx, -1, 0), np.roll(np.roll(idx, -1, 0), -1, 1), np.roll(idx, -1, 1)], -1).reshape(-1, 3)
    vm = np.zeros_like(xm)
    vm[:, 0] = U
    return xm, vm, np.concatenate([t1, t2]).astype(np.int64), L


def test_plane_couette_wall_stress():
    """A fluid layer at rest at height s above a wall sliding at U: each particle is dragged with the wall's shear
    stress mu U / s over its area (m / rho0)^(2/3); the normal velocity is not resisted; s_min bounds the stress."""
    U = 2e-2
    xm, vm, facets, L = _plate(U)
    dx = 4e-3
    heights = np.array([0.5e-3, 1.5e-3, 3e-3, 5e-3, 7e-3])
    xf = np.stack([np.full(5, 0.013), np.full(5, 0.021), heights], 1)
    vf = np.zeros_like(xf)
    vf[:, 2] = 0.05  # moving away from the wall: no friction from it
    mf = RHO0 * dx ** 3
    box = pnd.Box([0, 0, -0.05], [L, L, 0.05], periodic=(True, True, False))
    fl, mem = _scene(xf, vf, mf, xm, vm, facets, box, s_min=1e-3)
    area = dx * dx
    stress = np.where(heights < R0, MU * U / np.maximum(heights, 1e-3), 0.0)
    np.testing.assert_allclose(fl["f"][:, 0], stress * area, rtol=1e-10)
    np.testing.assert_allclose(fl["f"][:, 1:], 0.0, atol=1e-18)
    np.testing.assert_allclose(mem["f"].sum(0), -fl["f"].sum(0), atol=1e-18)


def test_errors_name_the_problem():
    xm, vm, facets, L = _plate(0.0)
    box = pnd.Box([0, 0, -0.05], [L, L, 0.05], periodic=(True, True, False))
    g = pnd.Graph(3, box)
    fl = g.add_nodes("fluid", pnd.Solid, x=[[0.01, 0.01, 0.002]], m=1e-4)
    mem = g.add_nodes("membrane", pnd.Solid, x=xm, m=1e-4)
    with pytest.raises(GraphError, match="friction"):
        S.connect_surface(g, fl, mem, facets, A=0.0, r0=R0, friction=0.1)
    with pytest.raises(GraphError, match="friction"):
        S.connect_surface(g, fl, mem, facets, A=0.0, r0=R0, friction=dict(mu=MU))  # rho0 missing
    with pytest.raises(GraphError, match="mu"):
        S.connect_surface(g, fl, mem, facets, A=0.0, r0=R0, friction=dict(mu=-1.0, rho0=RHO0))
    with pytest.raises(GraphError, match="rho0"):
        S.connect_surface(g, fl, mem, facets, A=0.0, r0=R0, friction=dict(mu=MU, rho0=0.0))
    assert not g.edges  # every refusal before the graph changed
    out = S.connect_surface(g, fl, mem, facets, A=0.0, r0=R0, friction=dict(mu=MU, rho0=RHO0))
    assert set(out) == {"contact", "push", "wall_velocity", "friction", "reaction"} and len(g.edges) == 5


def test_preset_needs_the_surface_coupling():
    from pnd.scenes.peristalsis import get_preset

    with pytest.raises(GraphError, match="surface_friction"):
        get_preset("laptop", surface_friction=True)  # laptop couples by particle pairs
    assert get_preset("paper", surface_friction=True).surface_friction


def test_a_wider_contact_range_leaves_the_push_unchanged():
    """rc > r0 records the nearest facet farther out (for the friction) but pushes exactly as before."""
    rng = np.random.default_rng(2)
    xm, bonds, _ = tube_lattice(10, 12, 0.02, 0.12, dim=3)
    facets = surface_facets(bonds, 3, xm.shape[0])
    ang = rng.uniform(0, 2 * np.pi, 100)
    rad = 0.02 + rng.uniform(-9e-3, -1e-3, 100)
    xf = np.stack([rng.uniform(0, 0.12, 100), rad * np.cos(ang), rad * np.sin(ang)], 1)
    box = pnd.Box([0, -0.05, -0.05], [0.12, 0.05, 0.05], periodic=(True, False, False))
    out = []
    for rc in (None, 1.5 * R0):
        g = pnd.Graph(3, box)
        fl = g.add_nodes("fluid", pnd.Solid, x=xf, m=1e-4)
        mem = g.add_nodes("membrane", pnd.Solid, x=xm, m=1e-4)
        S.connect_surface(g, fl, mem, facets, A=2e-6, r0=R0, rc=rc)
        pnd.Simulation(g, dt=1e-4).refresh()
        out.append((fl["f"].copy(), mem["f"].copy(), np.count_nonzero(fl["surface_close"] > 0)))
    np.testing.assert_allclose(out[0][0], out[1][0], rtol=1e-9, atol=1e-20)  # s = rc - (rc - s): rounding only
    np.testing.assert_allclose(out[0][1], out[1][1], rtol=1e-12, atol=1e-20)
    assert out[1][2] > out[0][2]  # more particles within the wider range
    with pytest.raises(GraphError, match="rc"):
        S.connect_surface(g, fl, mem, facets, A=2e-6, r0=R0, rc=0.5 * R0, rel="other")
