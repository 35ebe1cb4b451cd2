"""Water column on a wall: hydrostatic pressure and a bounded free-surface drift."""
from _validation import load

hydrostatic = load("hydrostatic")


def test_hydrostatic_column():
    coarse = hydrostatic.run(10, t_end=0.1)
    fine = hydrostatic.run(20, t_end=0.1)
    assert fine["error"] < 0.02 and fine["error"] < coarse["error"]
    assert fine["error_max"] < 0.05
    for r in (coarse, fine):
        assert r["surface_drift"] < r["drift_bound"]
        assert r["max_speed"] < 0.01
