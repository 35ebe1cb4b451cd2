"""Geometry of the peristalsis scene: membrane lattice, fluid lattice, sections, volumes, leaks.

Coordinates: the tube axis is the x axis through the origin; x is periodic
over ``[0, length)``.  Positions are never wrapped by pnd, so x coordinates
of the fluid are *unwrapped*: the plain mass-weighted mean of x is the
centre of mass of the fluid even after particles crossed the periodic
boundary many times (functions here that need a position inside the box
fold x themselves).
"""
from __future__ import annotations

import math

import numpy as np

from pnd.jit import njit
from pnd.periodic import min_image_np
from pnd.topology import tube_lattice


def membrane(p):
    """Membrane particles of preset ``p``: ``(x (n, dim) m, bonds (nb, 2), ring (n,), section (n,))``.

    3D: ``n_along`` staggered rings of ``n_around`` particles (triangulated
    cylinder, :func:`pnd.topology.tube_lattice`); 2D: two walls at
    ``y = -radius`` (even indices) and ``y = +radius`` (odd indices).
    Ring ``j`` sits at ``x = (j + 1/2) length / n_along``; section
    ``s = j // rings_per_section`` covers ``[s, s + 1) * length / n_sections``.
    """
    x, bonds, ring = tube_lattice(p.n_around, p.n_along, p.radius, p.length, axis=0, dim=p.dim,
                                  center=np.zeros(p.dim))
    section = (ring // p.rings_per_section).astype(np.int64)
    return x, bonds, ring.astype(np.int64), section


def bending_bonds(p):
    """Second-neighbour bonds along the axis: particle ``(ring j, k)`` to ``(ring j + 2, k)``.

    Rings two apart have the same stagger, so these bonds are straight lines
    along the tube; they give the membrane an axial bending stiffness that
    spreads the step between a contracted and a relaxed section over
    several rings (a lattice without them kinks at one bond, which opens a
    gap that fluid leaks through).
    """
    n = p.n_around
    idx = np.arange(n * p.n_along).reshape(p.n_along, n)
    return np.stack([idx, np.roll(idx, -2, axis=0)], -1).reshape(-1, 2).astype(np.int64)


def around_bending_bonds(p):
    """Second neighbours around every ring (3D): particle ``(ring j, k)`` to ``(ring j, k + 2)``.

    They give the rings a resistance to crumpling: a ring of single bonds
    compressed by a contraction buckles into lobes (measured on the laptop
    tube without them: mean radius 0.43 R, its deepest particle at 1.4 mm
    from the axis), and a lobed ring folds the surface the fluid leans on.
    A uniform contraction compresses them too, so their stiffness is kept
    small (``bend_around``, a fifth of the bond's in the 3D presets).
    """
    n = p.n_around
    idx = np.arange(n * p.n_along).reshape(p.n_along, n)
    return np.stack([idx, np.roll(idx, -2, axis=1)], -1).reshape(-1, 2).astype(np.int64)


def ring_bonds(p):
    """Nearest neighbours around every ring (3D): particle ``(ring j, k)`` to ``(ring j, k + 1)``
    (the hoop fibres of ``contraction="hoop"``, :mod:`pnd.edges.tension`)."""
    n = p.n_around
    idx = np.arange(n * p.n_along).reshape(p.n_along, n)
    return np.stack([idx, np.roll(idx, -1, axis=1)], -1).reshape(-1, 2).astype(np.int64)


def ring_triplets(p):
    """Consecutive triplets around every ring (3D): ``((j, k - 1), (j, k), (j, k + 1))``, vertex in the middle.

    For :func:`pnd.edges.angle.connect_angles`: a ring bent by its angles resists buckling into lobes
    but not an even contraction (a regular ring's turning angles do not depend on its radius).
    """
    n = p.n_around
    idx = np.arange(n * p.n_along).reshape(p.n_along, n)
    return np.stack([np.roll(idx, 1, axis=1), idx, np.roll(idx, -1, axis=1)], -1).reshape(-1, 3).astype(np.int64)


def fluid_lattice(p):
    """Initial fluid positions (m): a square (2D) / cubic (3D) lattice inside ``radius - fluid_gap``.

    The axial spacing is ``length / round(length / fluid_spacing)`` so the
    lattice is periodic without a seam.  With ``p.n_fluid > 0`` (3D) every
    axial slice instead takes the lattice points nearest the axis, the same
    number in every slice up to one (``n_fluid`` in all; the extra points go to
    evenly spread slices), which fixes the particle count at any spacing.
    Returns ``(x, spacing_x)``.
    """
    nx = max(1, int(round(p.length / p.fluid_spacing)))
    sx = p.length / nx
    s = p.fluid_spacing
    rin = p.radius - p.fluid_gap
    xs = (np.arange(nx) + 0.5) * sx
    m = int(math.floor(rin / s + 0.5))
    # transverse lattice: offsets symmetric about the axis, at half-integer spacing
    if p.dim == 2:
        ny = max(1, int(math.floor(2 * rin / s + 1e-9)) + 1)
        ys = (np.arange(ny) - (ny - 1) / 2) * s
        ys = ys[np.abs(ys) <= rin + 1e-12]
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        return np.stack([X.ravel(), Y.ravel()], 1), sx
    n_fluid = int(getattr(p, "n_fluid", 0) or 0)
    if n_fluid > 0:
        m = int(math.ceil(p.radius / s)) + 1
    k = np.arange(-m - 1, m + 2) + 0.5
    ys = k * s
    Y, Z = np.meshgrid(ys, ys, indexing="ij")
    if n_fluid > 0:
        yz = np.stack([Y.ravel(), Z.ravel()], 1)
        # nearest the axis first; ties (the lattice's symmetric shells) broken by angle, the same in every slice
        order = np.lexsort((np.arctan2(yz[:, 1], yz[:, 0]), np.round(np.hypot(yz[:, 0], yz[:, 1]) / s, 9)))
        yz = yz[order]
        base, extra = divmod(n_fluid, nx)
        counts = np.full(nx, base, dtype=np.int64)
        counts[np.round(np.linspace(0, nx, extra, endpoint=False)).astype(np.int64)] += 1
        X = np.repeat(xs, counts)
        YZ = np.concatenate([yz[:c] for c in counts])
        return np.column_stack([X, YZ]), sx
    keep = Y ** 2 + Z ** 2 <= rin ** 2 + 1e-12
    yz = np.stack([Y[keep], Z[keep]], 1)
    X = np.repeat(xs, yz.shape[0])
    YZ = np.tile(yz, (nx, 1))
    return np.column_stack([X, YZ]), sx


def cross_section_areas(p, xm):
    """Area (m^2; width in m in 2D) enclosed by every ring of membrane positions ``xm``: shape ``(n_along,)``.

    3D: the polygon of the ring's particles in the (y, z) plane (shoelace);
    2D: the distance between the two walls at that ring.
    """
    if p.dim == 2:
        w = xm.reshape(p.n_along, 2, 2)
        return w[:, 1, 1] - w[:, 0, 1]
    r = xm.reshape(p.n_along, p.n_around, 3)
    y, z = r[:, :, 1], r[:, :, 2]
    return 0.5 * np.sum(y * np.roll(z, -1, axis=1) - np.roll(y, -1, axis=1) * z, axis=1)


def section_volumes(p, xm):
    """Volume (m^3; area m^2 in 2D) enclosed by the membrane in each section: shape ``(n_sections,)``."""
    a = cross_section_areas(p, xm) * p.ring_spacing
    return a.reshape(p.n_sections, p.rings_per_section).sum(axis=1)


def nominal_section_volume(p) -> float:
    """Volume of one section of the undeformed tube (m^3; m^2 in 2D), from the rest polygon."""
    x, _, _, _ = membrane(p)
    return float(section_volumes(p, x).mean())


def _ring_bracket(p, xm, xq):
    """For axial positions ``xq`` (m): the two rings around each, ``(j0, j1, t)``, from the rings'
    *current* mean axial positions (the membrane is dragged axially by the flow)."""
    L = p.length
    xr = xm[:, 0].reshape(p.n_along, -1).mean(axis=1)
    # unwrap the ring positions against the rest lattice, then fold into [0, L)
    rest = (np.arange(p.n_along) + 0.5) * p.ring_spacing
    xr = rest + min_image_np(xr - rest, L)
    order = np.argsort(np.mod(xr, L), kind="stable")
    xs = np.mod(xr[order], L)
    xe = np.concatenate([xs[-1:] - L, xs, xs[:1] + L])
    je = np.concatenate([order[-1:], order, order[:1]])
    q = np.mod(xq, L)
    k = np.searchsorted(xe, q, side="right") - 1
    k = np.clip(k, 0, xe.size - 2)
    span = xe[k + 1] - xe[k]
    t = np.where(span > 0, (q - xe[k]) / np.where(span > 0, span, 1.0), 0.0)
    return je[k], je[k + 1], np.clip(t, 0.0, 1.0)


def local_membrane_radius(p, xm, xf):
    """Radius of the membrane (m) at the axial position and azimuth of every fluid particle ``xf``.

    Linear interpolation between the two rings around the particle (located
    by their current axial positions) and, on each ring, between the two
    membrane particles around the particle's azimuth, of the membrane
    particles' current distances from the axis; in 2D, of the signed
    distance of the wall on the fluid particle's side.  Returns
    ``(r_fluid, r_membrane)``, both (m).
    """
    if p.dim == 2:
        # each wall by its own particles' current x: the two walls are dragged along unequally
        L = p.length
        top = xf[:, 1] >= 0
        rm = np.empty(xf.shape[0])
        for side, sel in ((1, top), (0, ~top)):
            wx, wy = np.mod(xm[side::2, 0], L), xm[side::2, 1]
            o = np.argsort(wx)
            rm[sel] = (1.0 if side else -1.0) * np.interp(np.mod(xf[sel, 0], L), wx[o], wy[o], period=L)
        return np.abs(xf[:, 1]), rm
    j0, j1, t = _ring_bracket(p, xm, xf[:, 0])
    n = p.n_around
    rr = np.hypot(xm[:, 1], xm[:, 2]).reshape(p.n_along, n)
    theta = np.arctan2(xf[:, 2], xf[:, 1])

    def at_ring(j):
        phi = np.mod(theta * n / (2 * np.pi) - 0.5 * (j % 2), n)
        k0 = np.floor(phi).astype(np.int64) % n
        u = phi - np.floor(phi)
        return (1 - u) * rr[j, k0] + u * rr[j, (k0 + 1) % n]

    rm = (1 - t) * at_ring(j0) + t * at_ring(j1)
    return np.hypot(xf[:, 1], xf[:, 2]), rm


def _facet_normals(p, xm, facets):
    """Unnormalised normals (m^2; m in 2D) of ``facets`` (sorted vertex order) at membrane positions ``xm``."""
    L = p.length
    a = xm[facets[:, 0]]
    b = xm[facets[:, 1]] - a
    b[:, 0] = min_image_np(b[:, 0], L)
    if p.dim == 2:
        return np.stack([-b[:, 1], b[:, 0]], 1)
    c = xm[facets[:, 2]] - a
    c[:, 0] = min_image_np(c[:, 0], L)
    return np.cross(b, c)


def outward_signs(p, xm_rest, facets) -> np.ndarray:
    """``+1`` or ``-1`` per facet: the sign that turns its normal (sorted vertex order) away from the axis,
    fixed at rest, so that it tells the outside of the surface however the membrane folds later."""
    n = _facet_normals(p, xm_rest, facets)
    centre = xm_rest[facets].mean(axis=1)
    radial = centre.copy()
    radial[:, 0] = 0.0
    return np.where(np.einsum("ij,ij->i", n, radial) >= 0, 1.0, -1.0)


def leaked_surface(p, xm, xf, facets, signs, close, tri, unit) -> np.ndarray:
    """Which fluid particles are outside the membrane (bool per particle), by the surface they touch.

    A particle within the surface push's range (``close > 0``) is outside when the vector from its
    nearest surface point (``unit``, from :mod:`pnd.edges.surface`) points along that facet's
    outward normal; the others are judged by the local membrane radius (:func:`leaked`'s test).
    The radius test alone misjudges particles next to a folded or steep membrane, where the
    surface between the lattice's particles is not the interpolated radius.  This side test in
    turn misjudges particles next to a crease of a fold (the nearest point is on the crease, and
    the facet picked may face the other way): :func:`leaked_ray` is exact, and the scene uses it.
    """
    out = np.zeros(xf.shape[0], dtype=bool)
    near = close > 0
    if np.any(~near):
        rf, rm = local_membrane_radius(p, xm, xf[~near])
        out[~near] = rf > rm
    if np.any(near):
        t = np.sort(tri[near], axis=1)
        n_ = xm.shape[0]
        key = t[:, 0] * n_ * n_ + t[:, 1] * n_ + (t[:, 2] if p.dim == 3 else 0)
        fkey = facets[:, 0] * n_ * n_ + facets[:, 1] * n_ + (facets[:, 2] if p.dim == 3 else 0)
        order = np.argsort(fkey)
        pos = order[np.searchsorted(fkey[order], key)]
        nn = _facet_normals(p, xm, facets[pos]) * signs[pos][:, None]
        out[near] = np.einsum("ij,ij->i", nn, unit[near]) > 0
    return out


@njit(nogil=True)
def _ray_crossings_3d(xf, xm, facets, L):
    """Crossings of each particle's ray, perpendicular to the axis and away from it, with the facets
    (Moller-Trumbore; facet vertices placed on the particle's periodic copy along x)."""
    n = xf.shape[0]
    nf = facets.shape[0]
    # each facet's axial extent, relative to its first vertex (the rest is folded onto it)
    x0 = np.empty(nf)
    ext = np.empty(nf)
    for f in range(nf):
        a = xm[facets[f, 0], 0]
        lo = 0.0
        hi = 0.0
        for k in range(1, 3):
            d = xm[facets[f, k], 0] - a
            d -= L * np.floor(d / L + 0.5)
            lo = min(lo, d)
            hi = max(hi, d)
        x0[f] = a + lo
        ext[f] = hi - lo
    out = np.zeros(n, dtype=np.int64)
    for i in range(n):
        px, py, pz = xf[i, 0], xf[i, 1], xf[i, 2]
        rr = math.sqrt(py * py + pz * pz)
        dy, dz = (1.0, 0.0) if rr == 0.0 else (py / rr, pz / rr)
        c = 0
        for f in range(nf):
            s = px - x0[f]
            s -= L * np.floor(s / L)  # in [0, L): the particle's distance past the facet's start
            if s > ext[f]:
                continue
            shift = px - s - x0[f]  # the facet's copy that spans the particle's x (a multiple of L)
            vx = np.empty(3)
            vy = np.empty(3)
            vz = np.empty(3)
            for k in range(3):
                q = xm[facets[f, k], 0] - xm[facets[f, 0], 0]
                q -= L * np.floor(q / L + 0.5)
                vx[k] = xm[facets[f, 0], 0] + q + shift
                vy[k] = xm[facets[f, k], 1]
                vz[k] = xm[facets[f, k], 2]
            e1x, e1y, e1z = vx[1] - vx[0], vy[1] - vy[0], vz[1] - vz[0]
            e2x, e2y, e2z = vx[2] - vx[0], vy[2] - vy[0], vz[2] - vz[0]
            # ray direction (0, dy, dz): pv = dir x e2
            pvx = dy * e2z - dz * e2y
            pvy = dz * e2x
            pvz = -dy * e2x
            det = e1x * pvx + e1y * pvy + e1z * pvz
            if det == 0.0:
                continue
            tx, ty, tz = px - vx[0], py - vy[0], pz - vz[0]
            u = (tx * pvx + ty * pvy + tz * pvz) / det
            if u < 0.0 or u > 1.0:
                continue
            qx = ty * e1z - tz * e1y
            qy = tz * e1x - tx * e1z
            qz = tx * e1y - ty * e1x
            v = (dy * qy + dz * qz) / det
            if v < 0.0 or u + v > 1.0:
                continue
            if (e2x * qx + e2y * qy + e2z * qz) / det > 0.0:
                c += 1
        out[i] = c
    return out


@njit(nogil=True)
def _ray_crossings_2d(xf, xm, segments, L):
    """Crossings of each particle's ray along +-y, away from the axis, with the walls' segments."""
    n = xf.shape[0]
    out = np.zeros(n, dtype=np.int64)
    for i in range(n):
        px, py = xf[i, 0], xf[i, 1]
        up = py >= 0.0
        c = 0
        for f in range(segments.shape[0]):
            ax, ay = xm[segments[f, 0], 0], xm[segments[f, 0], 1]
            bx, by = xm[segments[f, 1], 0], xm[segments[f, 1], 1]
            bx = ax + (bx - ax) - L * np.floor((bx - ax) / L + 0.5)
            # the segment's copy whose x-range starts at or below the particle
            lo = min(ax, bx)
            s = px - lo
            s -= L * np.floor(s / L)
            if s > abs(bx - ax):
                continue
            x = lo + s  # the particle's x on this copy
            t = (x - ax) / (bx - ax) if bx != ax else 0.0
            y = ay + t * (by - ay)
            if (up and y > py) or (not up and y < py):
                c += 1
        out[i] = c
    return out


def leaked_ray(p, xm, xf, facets) -> np.ndarray:
    """Which fluid particles are outside the membrane (bool per particle), exactly: a ray from the
    particle perpendicular to the axis and away from it crosses the closed surface (the lattice's
    triangles; in 2D the walls' segments) an odd number of times from inside, an even number from
    outside, however the membrane folds (a nearest-facet side test misjudges particles next to a
    crease, where the two facets of the fold face opposite ways)."""
    xf = np.ascontiguousarray(xf, dtype=float)
    xm = np.ascontiguousarray(xm, dtype=float)
    f = np.ascontiguousarray(facets, dtype=np.int64)
    cross = (_ray_crossings_2d if p.dim == 2 else _ray_crossings_3d)(xf, xm, f, float(p.length))
    return cross % 2 == 0


def leaked(p, xm, xf) -> int:
    """Number of fluid particles farther from the axis than the membrane at their position."""
    if xf.shape[0] == 0:
        return 0
    rf, rm = local_membrane_radius(p, xm, xf)
    return int(np.count_nonzero(rf > rm))


def centre_of_mass_x(xf, m) -> float:
    """Axial centre of mass (m) from unwrapped positions (pnd never wraps ``x``)."""
    return float(np.dot(m, xf[:, 0]) / np.sum(m))
