"""The tables of ``docs/performance.md`` from a run's rows: ``python benchmarks/doc_tables.py [FILE]``.

FILE is ``benchmarks/latest.json`` by default (what ``python benchmarks/run.py --lammps --load`` writes).
Prints, as markdown, each table the run has rows for:

* under load: per scene and number of busy processes, µs per tick at 1 thread, 2 threads and the default
  (``threads="auto"``), and the ratios default / 1 thread (the issue's bound: 1.25) and 2 / 1;
* start-up: a fresh process's first build with an empty kernel cache, its cached build, and its imports (s);
* against LAMMPS: per scene and thread count, particle-steps per second of both codes and their ratio.

Nothing is computed here but ratios of the stored medians, so every figure traces to the file.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent


def load_table(rows) -> list[str]:
    """Rows with ``load`` and ``ratio_over_one_thread``: the loaded comparison."""
    cells: dict[tuple, dict] = {}
    for r in rows:
        if "ratio_over_one_thread" not in r:
            continue
        cells.setdefault((r["scene"], r["load"]), {})[str(r["threads"])] = r["us_per_tick"]
    if not cells:
        return []
    out = ["| scene | busy processes | 1 thread (µs/tick) | 2 threads | default (`auto`) | default / 1 thread | 2 / 1 |",
           "|---|---|---|---|---|---|---|"]
    first = {}
    for scene, _ in cells:
        first.setdefault(scene, len(first))
    for (scene, load), c in sorted(cells.items(), key=lambda kv: (first[kv[0][0]], kv[0][1])):
        one, two, auto = c.get("1"), c.get("2"), c.get("auto")
        ratio = f"**{auto / one:.2f}**" if one and auto else ""
        out.append(f"| {scene} | {load} | {one:.0f} | {two:.0f} | {auto:.0f} | {ratio} | {two / one:.2f} |"
                   if one and two and auto else f"| {scene} | {load} | {one} | {two} | {auto} | | |")
    return out


def build_table(rows) -> list[str]:
    """Rows with ``build_s``: one line per scene (its first such row)."""
    seen, out = set(), []
    for r in rows:
        if "build_s" not in r or r["scene"] in seen or "ratio_over_one_thread" in r:
            continue
        seen.add(r["scene"])
        out.append(f"| {r['scene']} | {r['build_s']:.1f} | {r['build_cached_s']:.2f} | {r.get('import_s', float('nan')):.2f} |")
    if not out:
        return []
    return ["| scene | first build, empty cache (s) | cached build (s) | imports (s) |", "|---|---|---|---|"] + out


def lammps_table(rows) -> list[str]:
    """pnd rows with ``ratio_pnd_over_lammps`` and the LAMMPS rows beside them (same scene, threads)."""
    lmp = {(r["scene"], r["threads"]): r for r in rows if r.get("code") == "lammps"}
    out = []
    for r in rows:
        if r.get("code") != "pnd" or r.get("ratio_pnd_over_lammps") is None or r.get("load", 0):
            continue
        other = lmp.get((r["scene"], r["threads"]))
        ps = f"{other['particle_steps_per_s']:.3g}" if other else ""
        out.append(f"| {r['scene']} | {r['threads']} | {r['particle_steps_per_s']:.3g} | {ps} | "
                   f"**{r['ratio_pnd_over_lammps']:.2f}** |")
    if not out:
        return []
    return ["| scene | threads / ranks | pnd p-steps/s | LAMMPS p-steps/s | pnd / LAMMPS |", "|---|---|---|---|---|"] + out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", nargs="?", default=str(HERE / "latest.json"))
    args = ap.parse_args(argv)
    data = json.loads(Path(args.file).read_text())
    rows = data["rows"]
    print(f"{args.file}: {data.get('date', '?')}, {data.get('wall_s', float('nan')):.0f} s, "
          f"{data.get('machine', {}).get('cores', '?')} cores")
    for title, table in (("Under load", load_table(rows)), ("Start-up", build_table(rows)),
                         ("Against LAMMPS (this run, not interleaved)", lammps_table(rows))):
        if table:
            print(f"\n{title}\n")
            print("\n".join(table))


if __name__ == "__main__":
    main()
