"""Lattice-spring normal modes vs the analytic dispersion (examples/validation/lsm_wave.py), and the heat kernel."""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _validation():
    spec = importlib.util.spec_from_file_location("lsm_wave", ROOT / "examples/validation/lsm_wave.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("case", ["chain-1d", "lattice-2d"])
def test_mode_frequency_matches_dispersion_with_verlet_dt2_error(case):
    lw = _validation()
    a = lw.run_mode(case, steps_per_period=40, periods=3)
    b = lw.run_mode(case, steps_per_period=80, periods=3)
    assert a["error"] < 1.2e-3 and b["error"] < 3e-4          # measured 1.03e-3, 2.57e-4
    assert abs(math.log2(a["error"] / b["error"]) - 2.0) < 0.05
    # the measured frequency is velocity Verlet's (2/dt) asin(w dt/2) to round-off
    assert a["error_vs_verlet_theory"] < 1e-11 and b["error_vs_verlet_theory"] < 1e-11


def test_private_lucy_kernel_equals_the_sph_package():
    sph = pytest.importorskip("pnd.sph.kernels")
    from pnd.heat.kernel import lucy_dw_over_r, lucy_sigma, lucy_w

    h = 0.37
    r = np.linspace(1e-3, 0.5, 57)
    for dim in (1, 2, 3):
        s = lucy_sigma(dim, h)
        np.testing.assert_allclose([lucy_w(x, h, s) for x in r], sph.w_numpy("lucy", dim, r, h), rtol=1e-13, atol=1e-300)
        np.testing.assert_allclose([lucy_dw_over_r(x, h, s) * x for x in r], sph.dwdr_numpy("lucy", dim, r, h),
                                   rtol=1e-13, atol=1e-300)
