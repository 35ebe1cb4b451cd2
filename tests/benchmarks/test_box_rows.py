"""The benchmark's neighbour figures count pairs at both ends, whether the list is full or half."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))


def test_box_neighbour_counts_on_the_cubic_lattice():
    import bench_sph
    from run import time_sim

    sim = bench_sph.box(7, "continuity")
    (nl,) = sim.nlists.values()
    assert nl.half  # every user of the fluid's list has a Newton form
    x = sim.graph["fluid"]["x"]
    # within h = 1.5 dx: 6 faces + 12 edges; within h + skin = 1.8 dx also the 8 corners
    assert bench_sph._within(x, nl, 7 * bench_sph.DX) == pytest.approx(18.0)
    assert nl.mean_neighbours() == pytest.approx(26.0)
    row = time_sim("box", sim, 1, ticks=3)
    assert row["neighbours"] == pytest.approx(26.0)
