"""Static bond lists: index pairs for lattice-spring solids."""
from __future__ import annotations

import numpy as np

from pnd.errors import GraphError


def chain_bonds(n: int, periodic: bool = False) -> np.ndarray:
    """Bonds ``(i, i+1)`` of a chain of ``n`` nodes (closed into a ring if ``periodic``)."""
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    i = np.arange(n - 1)
    p = np.stack([i, i + 1], axis=1)
    if periodic and n > 2:
        p = np.vstack([p, [[n - 1, 0]]])
    return p.astype(np.int64)


def grid_bonds(shape, periodic=None, diagonals: bool = False) -> np.ndarray:
    """Nearest-neighbour bonds of a regular grid of ``shape`` nodes (C-order index).

    ``periodic`` per axis closes the grid; ``diagonals`` adds face diagonals
    (2D: both diagonals of each square), which gives a lattice shear stiffness.
    Each bond appears once; no self-bonds.
    """
    shape = tuple(int(s) for s in shape)
    nd = len(shape)
    periodic = (False,) * nd if periodic is None else tuple(bool(p) for p in periodic)
    coords = np.indices(shape).reshape(nd, -1).T
    src = np.ravel_multi_index(coords.T, shape)
    offsets = [tuple(1 if a == b else 0 for b in range(nd)) for a in range(nd)]
    if diagonals:
        for a in range(nd):
            for b in range(a + 1, nd):
                for sb in (1, -1):
                    o = [0] * nd
                    o[a], o[b] = 1, sb
                    offsets.append(tuple(o))
    out = []
    for o in offsets:
        c = coords + np.asarray(o)
        ok = np.ones(len(c), dtype=bool)
        for ax in range(nd):
            if periodic[ax]:
                c[:, ax] %= shape[ax]
            else:
                ok &= (c[:, ax] >= 0) & (c[:, ax] < shape[ax])
        dst = np.ravel_multi_index(c[ok].T, shape)
        out.append(np.stack([src[ok], dst], axis=1))
    p = np.concatenate(out) if out else np.zeros((0, 2), np.int64)
    p = p[p[:, 0] != p[:, 1]]
    key = np.sort(p, axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    return p[np.sort(first)].astype(np.int64)


def tube_lattice(n_around: int, n_along: int, radius: float, length: float, axis: int = 0, dim: int = 3,
                 center=None, stagger: bool = True):
    """Particles and bonds of a periodic cylindrical membrane (3D) or two channel walls (2D).

    3D: ``n_along`` rings of ``n_around`` particles on a cylinder of ``radius``
    (m) along ``axis``, ring spacing ``length / n_along`` (m), rings staggered
    by half a particle so the bonds (around, along, and one diagonal) form
    triangles.  The lattice is periodic along the axis.  2D: two lines
    (``n_around`` must be 2) at ±radius, each a periodic chain, bonded along.

    Returns ``(x, bonds, ring)`` with positions ``(n, dim)`` (m), bonds ``(nb, 2)``
    and the ring (axial slice) index of every particle.
    """
    if n_along < 3:
        raise GraphError(f"tube_lattice: n_along must be >= 3, got {n_along}")
    c = np.zeros(dim) if center is None else np.asarray(center, float)
    dz = length / n_along
    ring = np.repeat(np.arange(n_along), n_around)
    if dim == 2:
        if n_around != 2:
            raise GraphError("tube_lattice: a 2D channel has n_around = 2 walls")
        x = np.zeros((2 * n_along, 2))
        x[:, axis] = c[axis] + (ring + 0.5) * dz
        other = 1 - axis
        side = np.tile([-1.0, 1.0], n_along)
        x[:, other] = c[other] + side * radius
        idx = np.arange(2 * n_along).reshape(n_along, 2)
        bonds = np.concatenate([np.stack([idx[:, w], np.roll(idx[:, w], -1)], 1) for w in (0, 1)])
        return x, bonds.astype(np.int64), ring
    if n_around < 3:
        raise GraphError(f"tube_lattice: n_around must be >= 3 in 3D, got {n_around}")
    k = np.tile(np.arange(n_around), n_along)
    phase = (ring % 2) * 0.5 if stagger else 0.0
    ang = 2 * np.pi * (k + phase) / n_around
    x = np.zeros((n_around * n_along, 3))
    others = [a for a in range(3) if a != axis]
    x[:, axis] = c[axis] + (ring + 0.5) * dz
    x[:, others[0]] = c[others[0]] + radius * np.cos(ang)
    x[:, others[1]] = c[others[1]] + radius * np.sin(ang)
    idx = np.arange(n_around * n_along).reshape(n_along, n_around)
    around = np.stack([idx, np.roll(idx, -1, axis=1)], -1).reshape(-1, 2)
    nxt = np.roll(idx, -1, axis=0)
    along = np.stack([idx, nxt], -1).reshape(-1, 2)
    # diagonal: even rings lean forward (+1), odd rings are already shifted by +1/2
    shift = np.where((np.arange(n_along) % 2 == 1)[:, None], 1, -1) if stagger else np.ones((n_along, 1), int)
    diag_dst = nxt[np.arange(n_along)[:, None], (np.arange(n_around)[None, :] + shift) % n_around]
    diag = np.stack([idx, diag_dst], -1).reshape(-1, 2)
    bonds = np.concatenate([around, along, diag]).astype(np.int64)
    return x, bonds, ring


def bonds_from_networkx(G, nodelist=None) -> np.ndarray:
    """Bond index pairs from the edges of a networkx graph.

    ``nodelist`` fixes which graph node is particle ``i`` (default: the
    graph's node order).  Every edge endpoint must be in ``nodelist``.
    """
    nodes = list(G.nodes) if nodelist is None else list(nodelist)
    pos = {n: i for i, n in enumerate(nodes)}
    if len(pos) != len(nodes):
        raise GraphError("bonds_from_networkx: nodelist repeats a node")
    pairs = []
    for u, v in G.edges():
        if u not in pos or v not in pos:
            raise GraphError(f"bonds_from_networkx: edge ({u!r}, {v!r}) has an end outside nodelist")
        if u != v:
            pairs.append((pos[u], pos[v]))
    return np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
