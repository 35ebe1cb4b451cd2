"""Poiseuille flow between Wall plates: both viscosity forms within 5 %, falling with resolution."""
import pytest
from _validation import load

poiseuille = load("poiseuille")


@pytest.mark.parametrize("viscosity", ["morris", "monaghan"])
def test_poiseuille(viscosity):
    coarse = poiseuille.run(10, viscosity)
    fine = poiseuille.run(20, viscosity)
    print(coarse, fine)
    assert fine["error"] <= 0.05 and fine["nu_error"] <= 0.05
    assert fine["error"] < coarse["error"]
    assert fine["nu_error"] < coarse["nu_error"]
    assert fine["max_transverse"] < 1e-2
