"""The LAMMPS deck writer (no LAMMPS needed) and, where ``lmp`` is found, a tiny run that parses.

LAMMPS is an optional benchmark dependency: the run tests skip cleanly
without it (see benchmarks/lammps/README.md to install it).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.lammps import decks  # noqa: E402
from benchmarks.lammps import run as lrun  # noqa: E402


def _lines(deck, word):
    return [ln for ln in deck.text.splitlines() if ln.split()[:1] == [word]]


def _one(deck, word):
    ls = _lines(deck, word)
    assert len(ls) == 1, (word, ls)
    return ls[0].split()[1:]


@pytest.mark.parametrize("size,n", sorted(decks.SPH_SIZES.items()))
def test_sph_box_sizes_and_mass(size, n):
    d = decks.sph_box(size)
    assert d.n_particles == n ** 3
    assert abs(d.n_particles - {"2k": 2e3, "15k": 15e3, "60k": 60e3, "250k": 250e3}[size]) / d.n_particles < 0.13
    assert _one(d, "region") == ["box", "block", "0", str(n), "0", str(n), "0", str(n), "units", "lattice"]
    assert _one(d, "lattice") == ["sc", "0.006"]
    mass = float(_one(d, "mass")[1])
    assert math.isclose(mass, 1000.0 * 6e-3 ** 3, rel_tol=1e-12)
    assert math.isclose(d.params["L"], n * 6e-3)


def test_sph_box_styles_continuity():
    d = decks.sph_box(13)
    assert _one(d, "atom_style") == ["sph"]
    assert _one(d, "units") == ["si"]
    assert _one(d, "boundary") == ["p", "p", "p"]
    assert _one(d, "pair_style") == ["sph/taitwater/morris"]
    # rho0 c0 mu h
    assert [float(v) for v in _one(d, "pair_coeff")[2:]] == [1000.0, 1.0, 0.1, 9e-3]
    assert ["integrate", "all", "sph"] == _lines(d, "fix")[0].split()[1:]
    assert float(_one(d, "timestep")[0]) == 1e-3
    assert _one(d, "comm_modify") == ["vel", "yes"]
    assert float(_one(d, "neighbor")[0]) == pytest.approx(0.2 * 9e-3)
    assert "sph/rhosum" not in d.text
    assert _lines(d, "run")[-1].split()[1] == "${steps}"


def test_sph_box_summation_is_hybrid_overlay():
    d = decks.sph_box(13, density="summation")
    assert _one(d, "pair_style") == ["hybrid/overlay", "sph/rhosum", "1", "sph/taitwater/morris"]
    coeffs = [ln.split()[1:] for ln in _lines(d, "pair_coeff")]
    assert coeffs[0] == ["*", "*", "sph/rhosum", "0.009"]
    assert coeffs[1][:3] == ["*", "*", "sph/taitwater/morris"]


def test_sph_box_rejects_bad_input():
    with pytest.raises(ValueError):
        decks.sph_box("3k")
    with pytest.raises(ValueError):
        decks.sph_box(13, h=5e-3)
    with pytest.raises(ValueError):
        decks.sph_box(13, density="magic")


def test_shear_wave_deck_and_theory():
    d = decks.shear_wave(13, U=1e-3, t_end=0.5)
    assert d.steps == 500 and "variable        steps index 500" in d.text
    assert "velocity        all set v_ux0 0.0 0.0 units box" in d.text
    assert "sin(2.0*PI*y/v_Ly)" in d.text and "0.001*v_sinky" in d.text
    L = 13 * 6e-3
    assert d.params["amp_rate_theory"] == pytest.approx(1e-4 * (2 * math.pi / L) ** 2)
    assert "v_amp" in _lines(d, "thermo_style")[-1].split()
    assert d.params["amp_rate_lattice"] == pytest.approx(0.8041 * d.params["amp_rate_theory"], rel=1e-4)
    # small-k limit of the lattice sum for h = 1.5 dx: 2 (h-dx)^2 + 8 (h - sqrt2 dx)^2 terms = 0.8199
    k = 1e-3 / 6e-3
    assert decks.morris_lattice_rate(6e-3, 9e-3, 1e-4, k) / (1e-4 * k * k) == pytest.approx(0.81991, rel=1e-4)


def test_bonded_lattice_deck():
    d = decks.bonded_lattice()
    assert d.n_particles == 46 ** 3 and 0.9e5 < d.n_particles < 1.1e5
    assert _one(d, "atom_style") == ["bond"]
    assert _one(d, "bond_style") == ["harmonic"]
    K, r0 = map(float, _one(d, "bond_coeff")[1:])
    assert K == pytest.approx(9e-2 / 2) and r0 == 6e-3  # LAMMPS E = K (r - r0)^2
    assert float(_one(d, "mass")[1]) == 2.5e-4
    fixes = [ln.split()[1:] for ln in _lines(d, "fix")]
    assert ["tether", "all", "spring/self", "0.0005"] in fixes
    assert ["integrate", "all", "nve"] in fixes
    assert d.params["n_bonds"] == 3 * d.n_particles


def test_membrane_fluid_deck_and_data_file(tmp_path):
    sc = decks.tube_scene(n_around=10, n_along=10, radius=0.012, length=0.06)
    d = decks.membrane_fluid(**sc, active=(2, 5), A_rep=2e-6, r_rep=6e-3)
    nf, nm = len(sc["fluid_x"]), len(sc["membrane_x"])
    assert d.n_particles == nf + nm and nf > 0
    assert _one(d, "atom_style") == ["hybrid", "bond", "sph"]
    assert _one(d, "pair_style")[0] == "hybrid/overlay"
    coeffs = [ln.split()[1:] for ln in _lines(d, "pair_coeff")]
    assert ["1", "2", "soft", "2e-06", "0.006"] in coeffs
    assert ["2", "2", "none"] in coeffs
    assert ["1", "1", "sph/taitwater/morris", "1000.0", "1.0", "0.1", "0.009"] in coeffs
    fixes = [ln.split()[1:4] for ln in _lines(d, "fix")]
    assert ["contract2", "sec2", "addforce"] in fixes and ["contract5", "sec5", "addforce"] in fixes
    assert ["tether", "membrane", "spring/self"] in fixes
    # bond types: ring and axial bonds have their own rest lengths, K = k/2
    bc = [ln.split()[1:] for ln in _lines(d, "bond_coeff")]
    assert len(bc) == 2 and all(float(b[1]) == pytest.approx(9e-2 / 2) for b in bc)
    assert sorted(float(b[2]) for b in bc) == pytest.approx(sorted([0.006, 2 * 0.012 * math.sin(math.pi / 10)]), rel=1e-6)
    path = d.write(tmp_path)
    data = (tmp_path / f"data.{d.name}").read_text().splitlines()
    assert f"{nf + nm} atoms" in data and f"{len(sc['bonds'])} bonds" in data
    a0 = data.index("Atoms # hybrid") + 2
    atoms = [ln.split() for ln in data[a0:a0 + nf + nm]]
    assert [int(a[1]) for a in atoms].count(2) == nm
    assert all(len(a) == 9 for a in atoms)  # id type x y z molecule rho esph cv
    assert float(data[data.index("Masses") + 2].split()[1]) == pytest.approx(1000.0 * 6e-3 ** 3)
    assert path.name == f"in.{d.name}"
    with pytest.raises(ValueError):
        decks.write_data_file((0, 0, 0), (1, 1, 1), np.zeros((1, 3)), np.zeros((2, 3)), [(0, 2)])


def test_parse_log_sample():
    sample = """Created 8 atoms
   Step          Time           c_ke     
         0   0   0
        10   0.01   1.5e-07
Loop time of 0.5 on 2 procs for 10 steps with 8 atoms

95.0% CPU use with 2 MPI tasks x 1 OpenMP threads

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.2        | 0.3        | 0.4        |   1.0 | 60.00
Comm    | 0.1        | 0.1        | 0.1        |   0.0 | 20.00
Other   |            | 0.1        |            |       | 20.00

Total # of neighbors = 52
Ave neighs/atom = 6.5
Neighbor list builds = 3
Dangerous builds = 0
"""
    p = lrun.parse_log(sample)
    assert p["created_atoms"] == 8
    (r,) = p["runs"]
    assert (r["seconds"], r["procs"], r["steps"], r["atoms"]) == (0.5, 2, 10, 8)
    assert r["thermo"]["c_ke"] == [0, 1.5e-07] and r["thermo"]["Step"] == [0, 10]
    assert r["breakdown"]["Pair"] == dict(min=0.2, avg=0.3, max=0.4, pct=60.0)
    assert r["breakdown"]["Other"]["avg"] == 0.1 and r["breakdown"]["Other"]["min"] is None
    assert r["neighbours"] == 6.5 and r["neighbor_builds"] == 3 and r["cpu_use_pct"] == 95.0


def test_decay_rate_fit():
    t = np.linspace(0, 0.5, 51)
    th = {"Time": list(t), "v_amp": list(1e-3 * np.exp(-0.6 * t))}
    f = lrun.decay_rate(th)
    assert f["rate"] == pytest.approx(0.6) and f["rate_first"] == pytest.approx(0.6)


def test_pnd_does_not_import_lammps():
    import pnd  # noqa: F401

    assert "lammps" not in sys.modules


# -- with LAMMPS ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def lmp():
    exe = lrun.find_lammps()
    if exe is None:
        pytest.skip("LAMMPS (lmp) not installed: see benchmarks/lammps/README.md")
    return exe


def test_tiny_sph_run_parses(lmp, tmp_path):
    d = decks.sph_box(5, steps=20)
    r = lrun.run_lammps(d, 1, exe=lmp, workdir=tmp_path, timeout=60)
    assert r["n_particles"] == 125 and r["steps"] == 20 and r["parallel"] == "serial"
    assert r["seconds"] > 0 and r["particle_steps_per_s"] > 0
    assert r["neighbours_within_cutoff"] == 18  # 6 faces + 12 edges of the cubic lattice within 1.5 dx
    assert "Pair" in r["breakdown"] and r["thermo"]["Step"][-1] == 20
    assert r["thermo"]["c_rhoavg"][-1] == pytest.approx(1000.0)


def test_tiny_shear_wave_decays(lmp, tmp_path):
    d = decks.shear_wave(5, t_end=0.02, thermo=5)
    r = lrun.run_lammps(d, 1, exe=lmp, workdir=tmp_path, timeout=60)
    amp = r["thermo"]["v_amp"]
    assert amp[0] == pytest.approx(1e-3) and 0 < amp[-1] < amp[0]


def test_tiny_bonded_and_membrane_run(lmp, tmp_path):
    r = lrun.run_lammps(decks.bonded_lattice((4, 4, 4), steps=10), 1, exe=lmp, workdir=tmp_path / "b", timeout=60)
    assert r["n_particles"] == 64 and "Bond" in r["breakdown"]
    sc = decks.tube_scene(n_around=10, n_along=10, radius=0.012, length=0.06)
    d = decks.membrane_fluid(**sc, active=(1,), steps=10, thermo=5)
    r = lrun.run_lammps(d, 1, exe=lmp, workdir=tmp_path / "m", timeout=60)
    assert r["n_particles"] == d.n_particles and r["thermo"]["Step"][-1] == 10


@pytest.fixture(scope="module")
def laptop_subset_deck():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import bench_tube

    return bench_tube, bench_tube.lammps_deck("laptop", steps=200)


def test_tube_deck_is_the_built_pnd_scene(laptop_subset_deck):
    """The LAMMPS tube holds pnd's particles, bonds and rest lengths, masses, and contracts section 0
    with f0 towards the axis; it uses continuity density (LAMMPS' rhosum is not Lucy in 3D)."""
    bench_tube, d = laptop_subset_deck
    from pnd.scenes.peristalsis import geometry, get_preset

    p = get_preset("laptop", **bench_tube.LAMMPS_SUBSET)
    _, bonds, _, _ = geometry.membrane(p)
    data = d.files["data.tube_laptop"].splitlines()
    assert f"{1032 + 1600} atoms" in data and f"{len(bonds)} bonds" in data
    assert d.params["n_membrane"] == p.n_around * p.n_along and d.params["density"] == "continuity"
    assert d.params["f0"] == p.f0 and d.params["active"] == (0,)
    assert "sph/rhosum" not in d.text and "sph/taitwater" in d.text
    r0 = np.array(d.params["bond_r0"])
    assert r0.min() > 0.9 * p.ring_spacing and r0.max() < 1.2 * p.around_spacing  # settled rest lengths
    grp = [ln for ln in d.text.splitlines() if ln.startswith("group") and "sec0" in ln]
    assert grp == ["group           sec0 molecule 1"]


def test_tube_same_physics_as_pnd(laptop_subset_deck, lmp, tmp_path):
    """From the same start, LAMMPS and pnd give the same kinetic energies after 200 steps (0.1 s:
    the contracting section has reached the fluid)."""
    bench_tube, d = laptop_subset_deck
    r = lrun.run_lammps(d, 1, exe=lmp, workdir=tmp_path, timeout=120)
    chk = bench_tube.same_physics("laptop", 200, r["thermo"])
    assert chk["lammps_ke_fluid"] > 1e-6
    assert chk["rel_diff_membrane"] < 0.02 and chk["rel_diff_fluid"] < 0.1, chk
