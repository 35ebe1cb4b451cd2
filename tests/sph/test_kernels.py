"""Smoothing kernels: normalisation, derivative, compact support, LAMMPS constants, errors."""
import math

import numpy as np
import pytest
from scipy import integrate

import pnd
from pnd import sph
from pnd.sph.kernels import dwdr_numpy, monaghan_factor, w_numpy

CASES = [(k, d) for k in sph.KERNELS for d in (1, 2, 3)]
SURF = {1: 2.0, 2: 2 * math.pi, 3: 4 * math.pi}


@pytest.mark.parametrize("name,dim", CASES)
def test_normalised(name, dim):
    h = 0.7
    w, _ = sph.kernel(name, dim)
    val, _ = integrate.quad(lambda r: SURF[dim] * r ** (dim - 1) * w.py_func(r, h), 0, h, points=[h / 2], limit=200)
    assert val == pytest.approx(1.0, rel=1e-10)


@pytest.mark.parametrize("name,dim", CASES)
def test_derivative_and_support(name, dim):
    h = 1.3
    r = np.linspace(0.01, 0.99, 57) * h
    eps = 1e-6 * h
    fd = (w_numpy(name, dim, r + eps, h) - w_numpy(name, dim, r - eps, h)) / (2 * eps)
    np.testing.assert_allclose(dwdr_numpy(name, dim, r, h), fd, rtol=1e-6, atol=1e-8 * abs(fd).max())
    out = np.array([h, 1.0000001 * h, 2 * h, 10 * h])
    assert np.all(w_numpy(name, dim, out, h) == 0) and np.all(dwdr_numpy(name, dim, out, h) == 0)
    assert np.all(w_numpy(name, dim, r, h) > 0) and np.all(dwdr_numpy(name, dim, r, h) < 0)
    fg = sph.kernels.gradient_factor(name, dim).py_func
    np.testing.assert_allclose([fg(x, h) for x in r], dwdr_numpy(name, dim, r, h) / r, rtol=1e-12)
    assert fg(h, h) == 0.0 and np.isfinite(fg(0.0, h)) or name == "cubic"
    # continuous at the support edge
    assert w_numpy(name, dim, np.array([0.999999 * h]), h)[0] < 1e-12 * w_numpy(name, dim, np.zeros(1), h)[0]


def test_lucy_matches_lammps():
    h, r = 9e-3, 4e-3
    u = r / h
    assert sph.kernel("lucy", 3)[0].py_func(r, h) == pytest.approx(105 / (16 * math.pi * h ** 3) * (1 + 3 * u) * (1 - u) ** 3)
    assert sph.kernel("lucy", 2)[0].py_func(r, h) == pytest.approx(5 / (math.pi * h ** 2) * (1 + 3 * u) * (1 - u) ** 3)
    # LAMMPS pair sph/taitwater 3D: wfd = -25.066903536973515383 (h - r)^2 / h^7 is dW/dr / r
    wfd = -25.066903536973515383 * (h - r) ** 2 / h ** 7
    assert sph.kernel("lucy", 3)[1].py_func(r, h) / r == pytest.approx(wfd, rel=1e-12)


def test_conventions():
    assert sph.smoothing_length("lucy", 1.0) == 1.0
    assert sph.smoothing_length("cubic", 1.0) == 0.5
    assert all(a is b for a, b in zip(sph.kernel("lucy", 2), sph.kernel("LUCY", 2)))  # cached, case-insensitive
    assert 0.9 < monaghan_factor("lucy", 2, 0.01) < 1.0
    assert monaghan_factor("cubic", 3, 0.0) == pytest.approx(1.0)


@pytest.mark.parametrize("bad", ["gauss", "", None, 3])
def test_unknown_kernel(bad):
    with pytest.raises(pnd.GraphError, match="kernel"):
        sph.kernel(bad, 2)


def test_unknown_dimension():
    with pytest.raises(pnd.GraphError, match="4"):
        sph.kernel("lucy", 4)
