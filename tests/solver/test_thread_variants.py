"""A scene with threaded loops runs their one-thread variant while numba has one thread.

The variant must give the same numbers as a scene built serial (``parallel=False``), bit for bit, and
the threaded run on two threads the same physics up to the order of additions.
"""
import numba
import numpy as np
import pytest

import pnd
from pnd import sph
from pnd.topology import chain_bonds

DX, H = 6e-3, 9e-3


def _scene(parallel):
    rng = np.random.default_rng(2)
    n = 7
    L = n * DX
    g = pnd.Graph(3, pnd.Box(np.zeros(3), np.full(3, L), periodic=(True, True, True)))
    x = np.indices((n, n, n)).reshape(3, -1).T * DX + rng.normal(0, 3e-4, (n ** 3, 3))
    fl = g.add_nodes("fluid", pnd.Fluid, x=x, v=rng.normal(0, 2e-3, (n ** 3, 3)), m=1000 * DX ** 3, rho=1000.0)
    sph.fluid(g, fl, h=H, rho0=1000.0, c0=1.0, mu=0.1, viscosity="morris", density="continuity", kernel="lucy")
    ring = g.add_nodes("ring", pnd.Dual, x=0.02 + 0.01 * rng.random((30, 3)), m=2.5e-4)
    g.connect(ring, "bond", ring, pnd.Hooke(k=9e-2), pairs=chain_bonds(30, periodic=True))
    g.connect(ring, "tether", ring, pnd.Tether(k=5e-4))
    return pnd.Simulation(g, dt=1e-3, parallel=parallel, allow_unstable=True)


def _state(sim):
    return {(ns.name, f): ns.fields[f].copy() for ns in sim.graph.nodes.values() for f in ("x", "v", "rho")
            if f in ns.fields}


@pytest.fixture
def threads():
    prev = numba.get_num_threads()
    yield
    numba.set_num_threads(prev)


def _refuse():
    raise AssertionError("a threaded loop ran on one numba thread")


def test_one_thread_variant_equals_serial_scene(threads):
    numba.set_num_threads(1)
    threaded, serial = _scene(True), _scene(False)
    assert threaded.one_thread() and not serial.one_thread()  # the serial scene has no threaded loops
    # on one thread the tick must not call the threaded variant at all
    calls, calls_1 = threaded._runner.physics[1]
    assert calls != calls_1
    threaded._runner.physics[1] = ((_refuse,) * len(calls), calls_1)
    threaded.run(60)
    serial.run(60)
    a, b = _state(threaded), _state(serial)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=str(k))


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_threaded_run_equals_serial_up_to_rounding(threads):
    numba.set_num_threads(2)
    threaded, serial = _scene(True), _scene(False)
    assert threaded._threaded and not threaded.one_thread()
    calls, calls_1 = threaded._runner.physics[1]
    threaded._runner.physics[1] = (calls, (_refuse,) * len(calls_1))  # on two threads: the threaded variant only
    threaded.run(60)
    serial.run(60)
    a, b = _state(threaded), _state(serial)
    for k in a:
        scale = np.abs(b[k]).max()
        np.testing.assert_allclose(a[k], b[k], rtol=1e-9, atol=1e-12 * scale, err_msg=str(k))
