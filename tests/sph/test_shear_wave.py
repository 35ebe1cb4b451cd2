"""Shear-wave decay: vs exp(-nu k^2 t), and vs the lattice operator's own rate."""
from _validation import load

shear_wave = load("shear_wave")


def test_morris_lucy_lattice_and_continuum():
    r20 = shear_wave.run(20, "morris", h_over_dx=2.5)
    r40 = shear_wave.run(40, "morris", h_over_dx=2.5)
    assert r20["error_vs_lattice"] < 1e-4 and r40["error_vs_lattice"] < 1e-4
    assert r20["error"] < 0.05 and r40["error"] < r20["error"]


def test_monaghan_viscosity_relation():
    # a derived from nu for the kernel: continuum relation checked at h = 4 dx (lattice factor 0.991)
    r = shear_wave.run(20, "monaghan", h_over_dx=4.0)
    assert r["error_vs_lattice"] < 1e-4
    assert r["error"] < 0.03
