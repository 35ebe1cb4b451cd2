"""The profiler replays the tick itself: the same numbers as ``Simulation.run``, its parts within its total."""
import numpy as np

import pnd
from pnd import sph
from pnd.solver.profile import memory_bytes, profile


def _scene():
    rng = np.random.default_rng(6)
    n, dx = 6, 6e-3
    L = n * dx
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.full(3, L), periodic=(True, True, True)))
    x = np.indices((n, n, n)).reshape(3, -1).T * dx + rng.normal(0, 4e-4, (n ** 3, 3))
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, v=rng.normal(0, 5e-2, (n ** 3, 3)), m=1000 * dx ** 3, rho=1000.0)
    sph.fluid(g, fl, h=9e-3, rho0=1000.0, c0=1.0, mu=0.1, viscosity="morris", density="continuity", kernel="lucy")
    return pnd.Simulation(g, dt=5e-4, allow_unstable=True, skin=0.05)


def test_profile_is_the_tick():
    import time

    a, b = _scene(), _scene()
    profile(_scene(), 2)  # compile outside the timed call
    t0 = time.perf_counter()
    out = profile(a, 40)
    wall = time.perf_counter() - t0
    b.run(40)
    assert a.tick == b.tick == 40
    for f in ("x", "v", "rho"):
        np.testing.assert_array_equal(a.graph["fluid"][f], b.graph["fluid"][f])
    assert sum(nl.n_builds for nl in a.nlists.values()) > 1  # the lists were rebuilt on the way
    parts = sum(v for k, v in out.items() if k not in ("total", "python"))
    assert out["total"] >= parts > 0
    # the total is the time of the profiled ticks themselves (not of further ticks run after them)
    assert 0.8 * wall <= 40 * out["total"] <= wall


def test_memory_counts_each_array_once():
    sim = _scene()
    sim.run(1)
    fields = sum(a.nbytes for ns in sim.graph.nodes.values() for a in ns.fields.values())
    (nl,) = sim.nlists.values()
    assert nl._x_src0 is nl._x_dst0  # one set with itself: one copy of the build positions
    lists = nl.offsets.nbytes + nl.indices.nbytes + nl.plain.nbytes + nl._x_dst0.nbytes
    assert memory_bytes(sim) == fields + lists
