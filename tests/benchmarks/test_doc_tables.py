"""``benchmarks/doc_tables.py`` prints the stored medians and their ratios, and nothing else."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))


def _rows():
    rows = [{"scene": "box", "code": "pnd", "threads": t, "load": load, "us_per_tick": us, "ratio_over_one_thread": 0.0}
            for load, per in ((0, {1: 2000.0, 2: 1000.0, "auto": 1100.0}), (2, {1: 4000.0, 2: 9000.0, "auto": 4400.0}))
            for t, us in per.items()]
    rows += [{"scene": "box", "code": "pnd", "threads": 1, "particle_steps_per_s": 6.0e6, "ratio_pnd_over_lammps": 1.5,
              "load": 0, "build_s": 24.0, "build_cached_s": 0.7, "import_s": 1.9},
             {"scene": "box", "code": "lammps", "threads": 1, "particle_steps_per_s": 4.0e6}]
    return rows


def test_tables_are_the_rows_and_their_ratios(tmp_path, capsys):
    import doc_tables as tables

    f = tmp_path / "latest.json"
    f.write_text(json.dumps({"date": "d", "wall_s": 1.0, "machine": {"cores": 2}, "rows": _rows()}))
    tables.main([str(f)])
    out = capsys.readouterr().out
    # the loaded rows, in load order, with default / 1 thread and 2 / 1 from the medians (not the stored field)
    assert "| box | 0 | 2000 | 1000 | 1100 | **0.55** | 0.50 |" in out
    assert "| box | 2 | 4000 | 9000 | 4400 | **1.10** | 2.25 |" in out
    assert out.index("| box | 0 |") < out.index("| box | 2 |")
    assert "| box | 24.0 | 0.70 | 1.90 |" in out  # the build row: the first with build_s outside the loaded rows
    assert "| box | 1 | 6e+06 | 4e+06 | **1.50** |" in out
