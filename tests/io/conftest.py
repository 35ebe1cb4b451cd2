import numpy as np
import pytest

import pnd
from pnd.topology import chain_bonds


def small_scene(dim):
    """Fluid particles, a bonded ring (2D) or tube (3D) of duals, two neuron sets with Dense edges."""
    from pnd.topology import tube_lattice

    rng = np.random.default_rng(dim)
    if dim == 2:
        box = pnd.Box([0.0, -1.0], [1.5, 1.0], periodic=(True, False))
        n = 10
        ang = 2 * np.pi * np.arange(n) / n
        xm = np.column_stack([0.75 + 0.4 * np.cos(ang), 0.4 * np.sin(ang)])
        bonds = chain_bonds(n, periodic=True)
        xf = np.column_stack([rng.uniform(0.0, 1.5, 12), rng.uniform(-0.9, 0.9, 12)])
    else:
        box = pnd.Box([0.0, -1.0, -1.0], [1.5, 1.0, 1.0], periodic=(True, False, False))
        xm, bonds, _ = tube_lattice(5, 4, 0.4, 1.5, axis=0, dim=3)
        xf = np.column_stack([rng.uniform(0, 1.5, 9), rng.uniform(-0.2, 0.2, 9), rng.uniform(-0.2, 0.2, 9)])
    g = pnd.Graph(dim, box)
    vf = rng.normal(0, 0.3, xf.shape)
    vf[:, 0] += 10.0  # crosses the periodic boundary within a few ticks
    g.add_nodes("fluid", pnd.Fluid, x=xf, v=vf, m=0.5)
    mem = g.add_nodes("membrane", pnd.Dual, x=xm, m=0.2, gate=(np.arange(len(xm)) % 3 == 0).astype(float))
    mem.add_subset("sensor", np.arange(0, len(xm), 2))
    g.connect(mem, "bond", mem, pnd.Hooke(k=20.0), pairs=bonds)
    h1 = g.add_nodes("h1", pnd.Neuron, n=4)
    h2 = g.add_nodes("h2", pnd.Neuron, n=3)
    g.connect(mem, "sense", h1, pnd.Dense("relu", src_field="gate"))
    g.connect(h1, "hidden", h2, pnd.Dense("tanh"))
    g.connect(h2, "motor", mem, pnd.Dense("sigmoid"))
    return g


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def scene(request):
    return small_scene(request.param)
