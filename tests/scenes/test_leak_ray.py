"""The exact leak test (``geometry.leaked_ray``): ray parity against independent answers on folded
membranes -- the radius of the triangulated surface along each particle's own ray (star-shaped
lobes), and the parity of a ray in a random direction cast by brute force (folds with overhangs)."""
from __future__ import annotations

import numpy as np

from pnd.scenes.peristalsis import geometry as G
from pnd.scenes.peristalsis.presets import get_preset
from pnd.topology import surface_facets, tube_lattice


def _parity_any_direction(xf, xm, facets, L, rng):
    """Crossings (brute force, numpy) of a ray in one random direction per particle with every
    facet and its periodic copies along x; odd = inside."""
    a0, b0, c0 = xm[facets[:, 0]], xm[facets[:, 1]].copy(), xm[facets[:, 2]].copy()
    for v in (b0, c0):
        v[:, 0] -= L * np.round((v[:, 0] - a0[:, 0]) / L)
    out = np.zeros(len(xf), dtype=int)
    for k, x in enumerate(xf):
        d = rng.normal(size=3)
        d[0] *= 0.2  # mostly across the tube: few periodic copies to visit
        d /= np.linalg.norm(d)
        n = 0
        for shift in range(-3, 4):
            a = a0 + np.array([shift * L, 0, 0])
            b, c = b0 + np.array([shift * L, 0, 0]), c0 + np.array([shift * L, 0, 0])
            e1, e2 = b - a, c - a
            pv = np.cross(d, e2)
            det = np.einsum("ij,ij->i", e1, pv)
            ok = np.abs(det) > 1e-20
            det = np.where(ok, det, 1.0)
            tv = x - a
            u = np.einsum("ij,ij->i", tv, pv) / det
            qv = np.cross(tv, e1)
            v = (qv @ d) / det
            t = np.einsum("ij,ij->i", e2, qv) / det
            n += int(np.count_nonzero(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)))
        out[k] = n
    return out % 2 == 0


def _tube(n_around=24, n_along=16):
    p = get_preset("laptop", n_around=n_around, n_along=n_along, radius=0.02, length=0.16, n_sections=4)
    xm0, bonds, _ = tube_lattice(p.n_around, p.n_along, p.radius, p.length, dim=3)
    return p, xm0, surface_facets(bonds, 3, xm0.shape[0])


def test_lobed_tube_against_the_surface_radius_along_each_ray():
    from tests.edges.test_surface import _ray_radius

    p, xm0, facets = _tube(12, 12)
    rng = np.random.default_rng(5)
    ring = np.repeat(np.arange(p.n_along), p.n_around)
    ang = np.arctan2(xm0[:, 2], xm0[:, 1])
    xm = xm0.copy()
    xm[:, 1:] *= np.where(ring % 3 == 1, 0.55 + 0.4 * np.cos(4 * ang), 1.0)[:, None]
    n = 300
    th, xs = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, p.length, n)
    dirs = np.stack([np.zeros(n), np.cos(th), np.sin(th)], 1)
    surf = np.array([_ray_radius(np.array([x, 0, 0]), d, xm, facets, p.length) for x, d in zip(xs, dirs)])
    rad = surf + rng.choice([-1, 1], n) * rng.uniform(5e-5, 4e-3, n)
    xf = np.stack([xs + p.length * rng.integers(-2, 3, n), rad * dirs[:, 1], rad * dirs[:, 2]], 1)  # unwrapped x
    out = G.leaked_ray(p, xm, xf, facets)
    truth = rad > surf
    assert 80 < truth.sum() < 220
    np.testing.assert_array_equal(out, truth)


def test_folded_tube_with_overhangs_against_brute_force_parity():
    p, xm0, facets = _tube()
    rng = np.random.default_rng(7)
    ring = np.repeat(np.arange(p.n_along), p.n_around)
    ang = np.arctan2(xm0[:, 2], xm0[:, 1])
    # rings that fold: the azimuth runs back and forth (overhangs a radial ray crosses three times)
    fold = np.isin(ring, [5, 6, 7])
    new_ang = np.where(fold, ang + 0.8 * np.sin(3 * ang), ang)
    r = p.radius * np.where(fold, 0.55 + 0.35 * np.cos(3 * ang + 1.0), 1.0)
    xm = np.stack([xm0[:, 0] + rng.normal(0, 5e-4, len(xm0)), r * np.cos(new_ang), r * np.sin(new_ang)], 1)
    n = 1500
    xf = np.stack([rng.uniform(0, p.length, n), rng.uniform(-1.2, 1.2, n) * p.radius,
                   rng.uniform(-1.2, 1.2, n) * p.radius], 1)
    out = G.leaked_ray(p, xm, xf, facets)
    truth = _parity_any_direction(xf, xm, facets, p.length, rng)
    assert 300 < truth.sum() < 1200
    np.testing.assert_array_equal(out, truth)
    # a radial ray does cross some folds three times here: the surface is not star-shaped
    cross = G._ray_crossings_3d(xf, xm, facets.astype(np.int64), p.length)
    assert cross.max() >= 3


def test_wavy_channel_walls_in_2d():
    p = get_preset("tiny")
    xm0, bonds, _ = tube_lattice(p.n_around, p.n_along, p.radius, p.length, dim=2)
    segs = surface_facets(bonds, 2, xm0.shape[0])
    rng = np.random.default_rng(2)
    xm = xm0.copy()
    k = 2 * np.pi / p.length
    xm[:, 1] *= 1 + 0.4 * np.sin(3 * k * xm0[:, 0] + np.where(xm0[:, 1] > 0, 0.0, 1.0))
    n = 500
    xf = np.stack([rng.uniform(-p.length, 2 * p.length, n), rng.uniform(-1.6, 1.6, n) * p.radius], 1)
    out = G.leaked_ray(p, xm, xf, segs)
    # the walls as the polylines through their particles (each wall sorted along x, periodic)
    truth = np.zeros(n, dtype=bool)
    for side in (0, 1):
        w = xm[side::2]
        o = np.argsort(w[:, 0])
        yw = np.interp(np.mod(xf[:, 0], p.length), w[o, 0], w[o, 1], period=p.length)
        sel = (xf[:, 1] >= 0) == (w[0, 1] > 0)
        truth[sel] = np.abs(xf[sel, 1]) > np.abs(yw[sel])
    margin = np.abs(np.abs(xf[:, 1]) - p.radius * 1.4) > 0  # every point (no tolerance needed: same polyline)
    assert 100 < truth.sum() < 400
    np.testing.assert_array_equal(out[margin], truth[margin])
