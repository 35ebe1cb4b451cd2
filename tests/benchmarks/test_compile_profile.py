"""``benchmarks/compile_profile.py`` sums numba's compile events per kernel and finds the kernels a build compiles."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))


def test_rows_are_summed_per_kernel_and_sorted_by_their_sum():
    import compile_profile as cp

    res = {"build_s": 3.0, "first_tick_s": 0.5,
           "rows": [[1.0, "m.a", True], [0.25, "m.b", False], [2.0, "m.a", True], [0.5, "m.b", False], [4.0, "m.c", False]]}
    lines = cp.summarise(res, top=2)
    assert lines[0].startswith("build 3.0 s + first tick 0.5 s; 5 compilations")
    body = [line.split() for line in lines[2:]]
    assert [(float(s), int(n), par, name) for s, n, par, name in body] == [(4.0, 1, "False", "m.c"), (3.0, 2, "True", "m.a")]


def test_a_cold_build_of_a_small_scene_records_its_kernels():
    import compile_profile as cp

    res = cp.profile("scenes.small_scene(100)")
    names = {name for _, name, _ in res["rows"]}
    assert any(n.startswith("pnd.") for n in names)  # pnd's own kernels compiled, on an empty cache
    assert res["build_s"] > 0 and res["first_tick_s"] > 0
