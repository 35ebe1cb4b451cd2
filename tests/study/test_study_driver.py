"""The work-precision and stability-map drivers on tiny grids (benchmarks/work_precision.py, benchmarks/stability_map.py)."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks import stability_map, wp_cases  # noqa: E402
from benchmarks import work_precision as wp  # noqa: E402


def _quiet(*a, **k):
    pass


def test_spring_chain_series_is_second_order_in_dt(tmp_path):
    s = wp.Series("lsm_wave", "chain-1d verlet", "dt", wp_cases.lsm_case, (40, 80), dict(case="chain-1d"))
    rows = wp.run_series(s, max_repeats=1, log=_quiet)
    assert [r["resolution"] for r in rows] == [40, 80]
    assert rows[1]["dt"] == pytest.approx(rows[0]["dt"] / 2)
    assert all(r["error"] > 0 and r["wall_s"] > 0 for r in rows)
    assert rows[0]["order"] == pytest.approx(2.0, abs=0.3)
    # the CSV round trip keeps every column
    path = wp.write_csv(rows, tmp_path / "wp.csv")
    back = wp.read_csv(path)
    assert len(back) == 2 and set(wp.COLUMNS) <= set(back[0])
    assert float(back[0]["order"]) == pytest.approx(rows[0]["order"])
    assert "order" in wp.order_table(rows)


def test_dimer_stability_map_matches_the_analytic_limit():
    # velocity Verlet: stable for omega dt < 2; stable_dt (safety 0.5) accepts omega dt <= 1.
    # k -> 4k doubles omega, so the 2x2 grid has omega dt = 0.8, 1.6 (k) and 1.6, 3.2 (4k).
    cells = stability_map.dimer_map([0.09, 0.36], omega_dts=[0.8, 1.6])
    got = {(c["k"], round(c["omega_dt"], 3)): c["outcome"] for c in cells}
    assert got == {
        (0.09, 0.8): "stable",
        (0.09, 1.6): "stable-but-refused",
        (0.36, 1.6): "stable-but-refused",
        (0.36, 3.2): "refused-unstable",
    }
    for c in cells:
        assert c["accepted"] == (c["omega_dt"] <= 1.0)
        assert c["ran_stable"] == (c["omega_dt"] < 2.0)
        # the springs criterion is exact for a dimer: stable_dt = 1 / omega
        assert c["stable_dt"] * c["omega_dt"] / c["dt"] == pytest.approx(1.0, rel=1e-9)
