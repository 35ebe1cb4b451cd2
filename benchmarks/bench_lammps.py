"""LAMMPS side by side: the same scenes run by LAMMPS, ratios pnd / LAMMPS, and one physics check.

Called by ``benchmarks/run.py --lammps``.  LAMMPS is optional: without it
this module raises ImportError and the runner says the comparison was skipped.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.lammps import decks  # noqa: E402
from benchmarks.lammps import run as lrun  # noqa: E402

EXE = lrun.find_lammps()
if EXE is None:
    raise ImportError("no LAMMPS found (install it as benchmarks/lammps/README.md says, or set PND_LAMMPS)")


def _lammps_row(scene, r, threads, n_within=None):
    return {"scene": scene, "code": "lammps", "threads": threads, "n_particles": r["n_particles"],
            "neighbours": r.get("neighbours_within_cutoff") or r.get("neighbours"),
            "neighbours_half_list_with_skin": r.get("neighbours"),
            "particle_steps_per_s": r["particle_steps_per_s"], "us_per_tick": r["seconds"] / r["steps"] * 1e6,
            "parallel": r.get("parallel"), "cpu_use_pct": r.get("cpu_use_pct"),
            "split_pct": {k: v.get("pct") for k, v in r.get("breakdown", {}).items()}}


def shear_check(n=13, t_end=0.5):
    """pnd's and LAMMPS' shear-wave amplitude at the same times (continuity density, Morris)."""
    import bench_sph

    t, a_pnd = bench_sph.shear_amplitudes(n=n, t_end=t_end, every=100)
    r = lrun.run_lammps(decks.shear_wave(n, t_end=t_end), ranks=1, exe=EXE, timeout=300)
    th = r["thermo"]
    tl = np.asarray(th.get("Time") or th.get("time"), float)
    al = np.asarray(th["v_amp"] if "v_amp" in th else th["c_amp"], float)
    a_l = np.interp(t, tl, al)
    rel = np.abs(a_pnd - a_l) / np.abs(a_l)
    # decay (1 - A/U) is what the viscosity sets; compare it too
    dec = np.abs((1 - a_pnd[1:] / a_pnd[0]) - (1 - a_l[1:] / a_l[0])) / np.abs(1 - a_l[1:] / a_l[0])
    return {"t": t.tolist(), "pnd": a_pnd.tolist(), "lammps": a_l.tolist(), "max_rel_amplitude_diff": float(rel.max()),
            "max_rel_decay_diff": float(dec.max())}


def run(names, threads, pnd_rows):
    rows = []
    for pr in list(pnd_rows):
        key = pr.get("lammps_key")
        if not key or pr["code"] != "pnd":
            continue
        kind, size, density = key
        steps = max(10, int(2e6 / pr["n_particles"]))
        if kind == "tube":
            import bench_tube

            steps = bench_tube.TUBE_STEPS
            deck = bench_tube.lammps_deck(size, steps=steps)
        else:
            deck = decks.sph_box(size, density=density, steps=steps)
        r = lrun.run_lammps(deck, ranks=pr["threads"], exe=EXE, timeout=300)
        lr = _lammps_row(pr["scene"], r, pr["threads"])
        lr["ratio_pnd_over_lammps"] = pr["particle_steps_per_s"] / lr["particle_steps_per_s"]
        pr["ratio_pnd_over_lammps"] = lr["ratio_pnd_over_lammps"]
        rows.append(lr)
        if kind == "tube" and pr["threads"] == 1:
            chk = bench_tube.same_physics(size, steps, r["thermo"])
            print(f"{pr['scene']}: kinetic energy after {steps} steps from the same start, pnd / LAMMPS - 1: "
                  f"fluid {chk['rel_diff_fluid']:.2e}, membrane {chk['rel_diff_membrane']:.2e}")
            rows.append({"scene": f"{pr['scene']} check", "code": "pnd-vs-lammps", "threads": 1,
                         "n_particles": pr["n_particles"], "neighbours": None, "particle_steps_per_s": None, **chk})
        print(f"{pr['scene']:<34} threads {pr['threads']}: pnd {pr['particle_steps_per_s']:.3g}, LAMMPS "
              f"{lr['particle_steps_per_s']:.3g} particle-steps/s ({r.get('parallel')}), ratio {lr['ratio_pnd_over_lammps']:.2f}")
    if any(r.get("lammps_key") for r in pnd_rows):
        chk = shear_check()
        print(f"shear wave (n=13, 0.5 s): max relative difference of the amplitude pnd vs LAMMPS "
              f"{chk['max_rel_amplitude_diff']:.2e}, of the decay {chk['max_rel_decay_diff']:.2e}")
        rows.append({"scene": "shear wave check", "code": "pnd-vs-lammps", "threads": 1, "n_particles": 13 ** 3,
                     "neighbours": None, "particle_steps_per_s": None, **chk})
    return rows
