"""A small particle–neuron scene for examples, docs and tests (fluid in a bonded dual membrane, two hidden layers)."""
from __future__ import annotations

import numpy as np


def demo_scene(dim: int = 2, n_along: int = 12, n_around: int = 8, hidden=(6, 5), sections: int = 4, seed: int = 0):
    """A small scene: fluid particles inside a periodic membrane of duals, with a 2-hidden-layer network.

    2D: a channel (two bonded walls, periodic along x); 3D: a tube
    (``n_around`` x ``n_along`` triangulated lattice).  The membrane is split
    into ``sections`` axial sections (subsets ``section0`` ...) and section 1
    contracts (``gate = 1``).  Edges: Hooke bonds and a tether on the
    membrane; Dense membrane(gate) -> h1 -> h2 -> membrane (sigmoid), one
    input/output channel per section.  Returns the :class:`pnd.Graph`.
    """
    import pnd
    from pnd.topology import tube_lattice

    rng = np.random.default_rng(seed)
    length, radius = 1.0, 0.2
    if dim == 2:
        box = pnd.Box([0.0, -0.5], [length, 0.5], periodic=(True, False))
        xm, bonds, ring = tube_lattice(2, n_along, radius, length, axis=0, dim=2, center=(0.0, 0.0))
        gx, gy = np.meshgrid((np.arange(n_along) + 0.5) * length / n_along, np.linspace(-0.12, 0.12, 4))
        xf = np.column_stack([gx.ravel(), gy.ravel()])
    elif dim == 3:
        box = pnd.Box([0.0, -0.5, -0.5], [length, 0.5, 0.5], periodic=(True, False, False))
        xm, bonds, ring = tube_lattice(n_around, n_along, radius, length, axis=0, dim=3, center=(0.0, 0.0, 0.0))
        ax = (np.arange(n_along) + 0.5) * length / n_along
        ang = np.linspace(0, 2 * np.pi, 6, endpoint=False)
        pts = [(a, 0.0, 0.0) for a in ax] + [(a, 0.1 * np.cos(t), 0.1 * np.sin(t)) for a in ax[::2] for t in ang]
        xf = np.array(pts)
    else:
        raise ValueError(f"demo_scene: dim must be 2 or 3, got {dim!r}")
    g = pnd.Graph(dim, box)
    vf = rng.normal(0.0, 0.05, xf.shape)
    vf[:, 0] += 0.5
    g.add_nodes("fluid", pnd.Fluid, x=xf, v=vf, m=0.01)
    sec = (ring * sections) // n_along
    gate = (sec == 1).astype(float)
    mem = g.add_nodes("membrane", pnd.Dual, x=xm, m=0.02, gate=gate)
    for s in range(sections):
        mem.add_subset(f"section{s}", sec == s)
    g.connect(mem, "bond", mem, pnd.Hooke(k=50.0), pairs=bonds)
    g.connect(mem, "tether", mem, pnd.Tether(k=5.0))
    h1 = g.add_nodes("h1", pnd.Neuron, n=hidden[0])
    h2 = g.add_nodes("h2", pnd.Neuron, n=hidden[1])
    g.connect(mem, "sense", h1, pnd.Dense("relu", src_field="gate", src_groups=sec))
    g.connect(h1, "signal", h2, pnd.Dense("relu"))
    g.connect(h2, "motor", mem, pnd.Dense("sigmoid", dst_groups=sec))
    return g
