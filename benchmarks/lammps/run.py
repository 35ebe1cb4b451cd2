"""Run LAMMPS decks and parse what LAMMPS prints: loop time, timing breakdown, neighbours, thermo.

LAMMPS is an optional benchmark dependency: nothing here is imported by
``pnd``; :func:`find_lammps` returns ``None`` where no ``lmp`` is found and
:func:`run_lammps` raises :class:`LammpsNotFound`.

Where ``lmp`` is looked up, first found wins:

1. ``$PND_LAMMPS``: a path to an ``lmp`` binary, to the ``bin/lmp`` of a
   virtual environment with the PyPI ``lammps`` wheel, or to that venv;
2. ``/work/lmpvenv`` (the benchmark's own venv, see README.md);
3. ``lmp`` on ``$PATH``.

For the PyPI wheel, ``bin/lmp`` is a Python wrapper around
``site-packages/lammps/lmp``; that ELF binary is run directly with the venv's
``lib/`` (``libmpi.so.12`` of the ``mpich`` wheel) and the ``lammps``
directory on ``LD_LIBRARY_PATH``, so ``mpirun -np 2`` starts the binary, not
two Pythons.

Command line::

    python -m benchmarks.lammps.run [--quick] [--out FILE]

measures the reference set (SPH box sizes at 1 and 2 ranks, the bonded
lattice, the shear wave) and writes ``reference_results.json``.
"""
from __future__ import annotations

import json
import math
import os
import platform
import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from . import decks as _decks
from .decks import Deck

HERE = Path(__file__).resolve().parent
DEFAULT_VENV = Path("/work/lmpvenv")


class LammpsNotFound(RuntimeError):
    """No ``lmp`` executable could be found (see :func:`find_lammps`)."""


class LammpsError(RuntimeError):
    """LAMMPS exited with an error; the message holds the tail of its output."""


@dataclass(frozen=True)
class LammpsExe:
    """A runnable LAMMPS: the binary, the environment it needs, and ``mpirun`` if there is one."""

    lmp: str
    env: dict
    mpirun: str | None

    def command(self, ranks: int = 1, parallel: str = "mpi") -> list[str]:
        if ranks > 1 and parallel == "mpi":
            return [self.mpirun, "-np", str(ranks), self.lmp]
        return [self.lmp]


def _from_venv(venv: Path):
    venv = Path(venv)
    for elf in sorted(venv.glob("lib/python3*/site-packages/lammps/lmp")):
        return elf, [str(venv / "lib"), str(elf.parent)]
    return None


def find_lammps(path: str | None = None) -> LammpsExe | None:
    """The LAMMPS to run (see the module doc for the search order), or ``None``.

    ``PND_LAMMPS=none`` hides every LAMMPS (to check that the benchmark and
    its tests do without).
    """
    if path is None and os.environ.get("PND_LAMMPS", "").lower() == "none":
        return None
    cands = [path, os.environ.get("PND_LAMMPS"), str(DEFAULT_VENV), shutil.which("lmp")]
    for c in cands:
        if not c:
            continue
        p = Path(c)
        if not p.exists():
            continue
        libdirs: list[str] = []
        mpirun = None
        if p.is_dir():  # a venv
            found = _from_venv(p)
            if found is None:
                continue
            elf, libdirs = found
            venv = p
        else:
            elf = p
            venv = p.resolve().parent.parent
            try:
                is_script = p.read_bytes()[:2] == b"#!"
            except OSError:
                continue
            if is_script:
                found = _from_venv(p.parent.parent)
                if found is None:
                    continue
                elf, libdirs = found
        for m in (venv / "bin" / "mpirun", shutil.which("mpirun")):
            if m and Path(m).exists():
                mpirun = str(m)
                break
        env = dict(os.environ)
        if libdirs:
            env["LD_LIBRARY_PATH"] = ":".join(libdirs + [x for x in env.get("LD_LIBRARY_PATH", "").split(":") if x])
        env.setdefault("OMP_NUM_THREADS", "1")
        exe = LammpsExe(str(elf), env, mpirun)
        try:
            r = subprocess.run([exe.lmp, "-h"], env=env, capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.TimeoutExpired):
            continue
        if r.returncode == 0 and "Large-scale Atomic/Molecular" in r.stdout:
            return exe
    return None


def _require(exe: LammpsExe | None) -> LammpsExe:
    exe = exe or find_lammps()
    if exe is None:
        raise LammpsNotFound("no LAMMPS found: set PND_LAMMPS, or install it as in benchmarks/lammps/README.md")
    return exe


def lammps_info(exe: LammpsExe | None = None) -> dict:
    """Version, installed packages and the styles the benchmark needs (from ``lmp -h``)."""
    exe = _require(exe)
    text = subprocess.run([exe.lmp, "-h"], env=exe.env, capture_output=True, text=True, timeout=60).stdout
    m = re.search(r"Massively Parallel Simulator - (.*)", text)
    version = "LAMMPS " + m.group(1).strip() if m else ""
    m = re.search(r"Git info \((.*)\)", text)
    git = m.group(1) if m else None
    wheel = sorted(Path(exe.lmp).parent.parent.glob("lammps-*.dist-info"))
    wheel = wheel[-1].name[len("lammps-"):-len(".dist-info")] if wheel else None
    m = re.search(r"Installed packages:\s*\n\n(.*?)\n\n", text, re.S)
    packages = m.group(1).split() if m else []
    sections = {}
    for sm in re.finditer(r"\* (\w[\w ]*?) styles?:?\s*\n\n(.*?)(?=\n\* |\Z)", text, re.S):
        sections[sm.group(1).strip().lower()] = set(sm.group(2).split())
    need = {
        "atom": ["sph", "bond", "hybrid"],
        "pair": ["sph/taitwater/morris", "sph/taitwater", "sph/rhosum", "soft", "zero", "hybrid/overlay"],
        "bond": ["harmonic"],
        "fix": ["sph", "spring/self", "addforce", "nve"],
        "compute": ["sph/rho/atom", "coord/atom", "ke"],
    }
    styles = {}
    for kind, names in need.items():
        have = sections.get(kind, set())
        styles[kind] = {n: (n in have) for n in names}
    mpi = re.search(r"MPI v[\d.]+: (.*)", text)
    return dict(version=version, git=git, wheel=wheel, packages=packages, styles=styles,
                openmp="OPENMP" in packages, sph_omp="sph/taitwater/morris/omp" in sections.get("pair", set()),
                mpi=mpi.group(1).strip() if mpi else None, mpirun=exe.mpirun, lmp=exe.lmp)


# -- parsing -----------------------------------------------------------------------------

_LOOP = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_CPU = re.compile(r"([\d.]+)% CPU use with (\d+) MPI tasks x (\d+) OpenMP threads")


def _num(s: str):
    try:
        v = float(s)
    except ValueError:
        return s
    return int(v) if re.fullmatch(r"[+-]?\d+", s) else v


def parse_log(text: str) -> dict:
    """Parse LAMMPS screen/log output.

    Returns ``runs``: one dict per ``run`` with a ``Loop time`` line (0-step
    runs included), each with ``seconds``, ``procs``, ``steps``, ``atoms``,
    ``cpu_use_pct``, ``mpi_tasks``, ``omp_threads``, ``breakdown``
    (``{section: {"min","avg","max","pct"}}``, seconds and % of the loop),
    ``neighbours`` (``Ave neighs/atom``: the half list incl. the skin),
    ``neighbor_builds``, ``dangerous_builds`` and ``thermo`` (``{column:
    [values]}`` of that run's thermo table); and ``created_atoms``.
    """
    lines = text.splitlines()
    runs = []
    cur_table = None
    tables = []
    i = 0
    while i < len(lines):
        ln = lines[i]
        st = ln.split()
        if st and st[0] == "Step" and cur_table is None:
            cols = st
            rows = []
            i += 1
            while i < len(lines):
                parts = lines[i].split()
                if len(parts) != len(cols) or not re.fullmatch(r"\d+", parts[0]):
                    break
                rows.append([_num(p) for p in parts])
                i += 1
            cur_table = {c: [r[k] for r in rows] for k, c in enumerate(cols)}
            tables.append(cur_table)
            continue
        m = _LOOP.search(ln)
        if m:
            runs.append(dict(seconds=float(m.group(1)), procs=int(m.group(2)), steps=int(m.group(3)),
                             atoms=int(m.group(4)), thermo=cur_table or {}, breakdown={}))
            cur_table = None
        elif runs:
            r = runs[-1]
            m = _CPU.search(ln)
            if m:
                r.update(cpu_use_pct=float(m.group(1)), mpi_tasks=int(m.group(2)), omp_threads=int(m.group(3)))
            elif ln.startswith("MPI task timing breakdown"):
                i += 3  # header + rule
                while i < len(lines) and "|" in lines[i]:
                    parts = [p.strip() for p in lines[i].split("|")]
                    name = parts[0]
                    vals = [float(p) if p else None for p in parts[1:]]
                    if len(vals) >= 5:
                        r["breakdown"][name] = dict(min=vals[0], avg=vals[1], max=vals[2], pct=vals[4])
                    i += 1
                continue
            elif ln.startswith("Ave neighs/atom"):
                r["neighbours"] = float(ln.split("=")[1])
            elif ln.startswith("Neighbor list builds"):
                r["neighbor_builds"] = int(ln.split("=")[1])
            elif ln.startswith("Dangerous builds"):
                r["dangerous_builds"] = int(ln.split("=")[1])
        i += 1
    created = [int(m.group(1)) for m in re.finditer(r"Created (\d+) atoms", text)]
    return dict(runs=runs, created_atoms=sum(created) if created else None)


# -- running -----------------------------------------------------------------------------

def run_lammps(deck: Deck | str | os.PathLike, ranks: int = 1, steps: int | None = None, *,
               parallel: str = "auto", workdir=None, timeout: float = 120.0, exe: LammpsExe | None = None,
               extra_args=(), keep_output: bool = False) -> dict:
    """Run a deck (a :class:`Deck`, or a path to an input script) and return its timings.

    ``ranks``: processes (MPI) or threads (OpenMP).  ``parallel``: ``"mpi"``
    (``mpirun -np ranks lmp``), ``"omp"`` (``lmp -sf omp -pk omp ranks``;
    styles without an ``/omp`` variant, such as the SPH pair styles, stay
    serial) or ``"auto"`` (MPI where ``mpirun`` exists, else OpenMP).
    ``steps`` overrides the deck's timed run length (``-var steps N``).

    Returns a dict: ``seconds`` (LAMMPS loop time of the timed, i.e. last,
    run), ``particle_steps_per_s``, ``n_particles``, ``steps``,
    ``ranks``, ``parallel`` (``"serial"``, ``"mpi"`` or ``"omp"``),
    ``neighbours`` (LAMMPS' ``Ave neighs/atom``: half list, pairs within
    cutoff + skin counted once), ``neighbours_within_cutoff`` (full count
    within ``h`` from the deck's untimed probe, where it has one),
    ``breakdown``, ``cpu_use_pct``, ``neighbor_builds``,
    ``dangerous_builds``, ``thermo`` (``{column: list}``), ``wall_s`` (the
    whole process), ``command``, and ``output`` if ``keep_output``.
    """
    exe = _require(exe)
    ranks = int(ranks)
    if ranks < 1:
        raise ValueError(f"ranks must be >= 1, got {ranks}")
    if parallel == "auto":
        parallel = "mpi" if exe.mpirun else "omp"
    if parallel not in ("mpi", "omp"):
        raise ValueError(f"parallel must be 'auto', 'mpi' or 'omp', got {parallel!r}")
    if parallel == "mpi" and ranks > 1 and not exe.mpirun:
        raise LammpsNotFound("mpirun not found; use parallel='omp'")
    tmp = None
    if workdir is None:
        tmp = tempfile.TemporaryDirectory(prefix="pnd_lammps_")
        workdir = tmp.name
    workdir = Path(workdir)
    try:
        if isinstance(deck, Deck):
            inp = deck.write(workdir)
            n_expected = deck.n_particles
        else:
            inp = Path(deck).resolve()
            n_expected = None
        cmd = exe.command(ranks, parallel) + ["-in", inp.name, "-log", "none", "-nocite"]
        env = dict(exe.env)
        if ranks > 1 and parallel == "omp":
            cmd += ["-sf", "omp", "-pk", "omp", str(ranks)]
            env["OMP_NUM_THREADS"] = str(ranks)
        else:
            env["OMP_NUM_THREADS"] = "1"
        if steps is not None:
            cmd += ["-var", "steps", str(int(steps))]
        cmd += list(extra_args)
        t0 = time.perf_counter()
        try:
            r = subprocess.run(cmd, cwd=inp.parent, env=env, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired as e:
            raise LammpsError(f"LAMMPS ran past {timeout} s: {' '.join(cmd)}") from e
        wall = time.perf_counter() - t0
        out = r.stdout + r.stderr
        if r.returncode != 0 or "ERROR" in out:
            tail = "\n".join(out.splitlines()[-25:])
            raise LammpsError(f"LAMMPS failed (exit {r.returncode}): {' '.join(cmd)}\n{tail}")
        parsed = parse_log(out)
    finally:
        if tmp is not None:
            tmp.cleanup()
    timed = [x for x in parsed["runs"] if x["steps"] > 0]
    if not timed:
        raise LammpsError("no timed run (Loop time line with steps > 0) in LAMMPS output")
    last = timed[-1]
    if n_expected is not None and last["atoms"] != n_expected:
        raise LammpsError(f"deck expected {n_expected} atoms, LAMMPS ran {last['atoms']}")
    probe = [x for x in parsed["runs"] if "c_nbavg" in x["thermo"]]
    nb_cut = probe[-1]["thermo"]["c_nbavg"][-1] if probe else None
    sec = last["seconds"]
    res = dict(
        seconds=sec,
        particle_steps_per_s=last["atoms"] * last["steps"] / sec if sec > 0 else math.inf,
        n_particles=last["atoms"], steps=last["steps"], ranks=ranks,
        parallel="serial" if ranks == 1 else parallel,
        procs=last["procs"], mpi_tasks=last.get("mpi_tasks"), omp_threads=last.get("omp_threads"),
        neighbours=last.get("neighbours"), neighbours_within_cutoff=nb_cut,
        neighbor_builds=last.get("neighbor_builds"), dangerous_builds=last.get("dangerous_builds"),
        breakdown=last["breakdown"], cpu_use_pct=last.get("cpu_use_pct"), thermo=last["thermo"],
        wall_s=wall, command=" ".join(cmd),
    )
    if keep_output:
        res["output"] = out
    return res


def decay_rate(thermo: dict, column: str = "v_amp", time_column: str = "Time") -> dict:
    """Least-squares exponential fit ``y = y0 exp(-rate t)`` of a thermo column (1/s), and its end values."""
    import numpy as np

    t = np.asarray(thermo[time_column], dtype=float)
    y = np.asarray(thermo[column], dtype=float)
    ok = y > 0
    t, y = t[ok], y[ok]
    slope, icpt = np.polyfit(t, np.log(y), 1)
    k1 = max(1, len(t) // 5)
    return dict(rate=float(-slope), y0_fit=float(math.exp(icpt)),
                rate_first=float(-math.log(y[k1] / y[0]) / (t[k1] - t[0])),
                rate_last=float(-math.log(y[-1] / y[-1 - k1]) / (t[-1] - t[-1 - k1])),
                rate_endpoints=float(-math.log(y[-1] / y[0]) / (t[-1] - t[0])),
                t=[float(v) for v in t], y=[float(v) for v in y])


def machine_info() -> dict:
    """CPU model and core counts (``lscpu``), for the record next to the timings."""
    info = dict(platform=platform.platform(), cpu_count=os.cpu_count())
    try:
        text = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
        for key in ("Model name", "CPU(s)", "Thread(s) per core", "Core(s) per socket", "Socket(s)", "L3 cache"):
            m = re.search(rf"^{re.escape(key)}:\s*(.*)$", text, re.M)
            if m:
                info[key] = m.group(1).strip()
    except (OSError, subprocess.TimeoutExpired):
        pass
    try:
        info["loadavg_at_start"] = os.getloadavg()
    except OSError:
        pass
    return info


# -- the reference measurement -----------------------------------------------------------

NOTES = ("Timings are the best of `repeats` runs; cpu_use_pct is LAMMPS' '% CPU use' (below 100 on a shared "
         "machine). SPH box at rest on a perfect lattice (no neighbour rebuilds in the timed run); 'neighbours' = "
         "LAMMPS Ave neighs/atom (half list, cutoff + 0.2 h skin), 'neighbours_within_cutoff' = full count within h.")

#: timed steps per SPH size (each run a few seconds on one core)
SPH_STEPS = {"2k": 1000, "15k": 200, "60k": 60, "250k": 20}


def _best(deck, ranks, repeats, exe, steps=None, parallel="auto"):
    """Best (shortest loop time) of ``repeats`` runs: the machine is shared, the minimum is the least disturbed."""
    runs = [run_lammps(deck, ranks, steps, exe=exe, parallel=parallel) for _ in range(repeats)]
    best = min(runs, key=lambda r: r["seconds"])
    best["seconds_all"] = [r["seconds"] for r in runs]
    best.pop("thermo", None)  # the timed benchmark's thermo is not a result
    return best


def measure_reference(sizes=("2k", "15k", "60k", "250k"), ranks=(1, 2), repeats: int = 2,
                      exe: LammpsExe | None = None, verbose: bool = True) -> dict:
    """SPH box timings per size and rank count, the bonded lattice, and the shear-wave decay."""
    exe = _require(exe)
    say = print if verbose else (lambda *a, **k: None)
    out = dict(notes=NOTES, machine=machine_info(), lammps=lammps_info(exe), sph_box={}, bonded_lattice={},
               shear_wave={})
    out["lammps"]["packages"] = " ".join(out["lammps"]["packages"])
    say(f"{out['lammps']['version']}; {out['machine'].get('Model name')}, {os.cpu_count()} cpus")
    for size in sizes:
        deck = _decks.sph_box(size, steps=SPH_STEPS.get(size, 50))
        out["sph_box"][size] = {}
        for nr in ranks:
            r = _best(deck, nr, repeats, exe)
            out["sph_box"][size][str(nr)] = r
            say(_line(f"sph_box {size}", r))
    deck = _decks.bonded_lattice(steps=100)
    for nr in ranks:
        r = _best(deck, nr, repeats, exe)
        out["bonded_lattice"][str(nr)] = r
        say(_line("bonded_lattice", r))
    for n in (13, 25):
        for density in ("continuity", "summation"):
            deck = _decks.shear_wave(n, density=density)
            r = run_lammps(deck, 1, exe=exe)
            fit = decay_rate(r["thermo"], "v_amp")
            kfit = decay_rate(r["thermo"], "c_ke")
            th = _decks.shear_wave_theory(deck.params)
            rec = dict(n=n, N=deck.n_particles, density=density, L=deck.params["L"], U=deck.params["U"],
                       t_end=deck.params["t_end"], dt=deck.params["dt"], **th,
                       amp_rate=fit["rate"], amp_rate_first=fit["rate_first"], amp_rate_last=fit["rate_last"],
                       amp_end=fit["y"][-1], amp_ratio_end=fit["y"][-1] / fit["y"][0],
                       ke_rate=kfit["rate"], ke_ratio_end=kfit["y"][-1] / kfit["y"][0],
                       nu_eff_over_nu=fit["rate"] / th["amp_rate_theory"],
                       first_over_lattice=fit["rate_first"] / th["amp_rate_lattice"],
                       amp_series=dict(t=fit["t"], amp=fit["y"]), seconds=r["seconds"])
            out["shear_wave"][f"{n}_{density}"] = rec
            say(f"shear_wave n={n} ({deck.n_particles}) {density}: amp rate {fit['rate']:.6g} 1/s "
                f"(first 0.1 s: {fit['rate_first']:.6g}; lattice sum {th['amp_rate_lattice']:.6g}; "
                f"continuum nu k^2 = {th['amp_rate_theory']:.6g}, ratio {rec['nu_eff_over_nu']:.4f}), "
                f"A(0.5 s)/U = {rec['amp_ratio_end']:.7g}, KE ratio {rec['ke_ratio_end']:.7g}")
    return out


def _line(label, r):
    b = r["breakdown"]
    split = " ".join(f"{k} {v['pct']:.0f}%" for k, v in b.items() if v.get("pct"))
    nbc = r.get("neighbours_within_cutoff")
    return (f"{label:>16} N={r['n_particles']:>7} {r['parallel']:>6} x{r['ranks']}: {r['seconds']:.3f} s / {r['steps']} "
            f"steps = {r['particle_steps_per_s']:.3e} particle-steps/s; neighs/atom {r['neighbours']}"
            + (f" (within h: {nbc:g})" if nbc is not None else "")
            + f"; cpu {r.get('cpu_use_pct')}%; {split}")


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description="LAMMPS reference timings for the pnd benchmark")
    ap.add_argument("--quick", action="store_true", help="2k and 15k only, one repeat")
    ap.add_argument("--sizes", nargs="*", default=None)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "reference_results.json"))
    a = ap.parse_args(argv)
    sizes = a.sizes or (("2k", "15k") if a.quick else ("2k", "15k", "60k", "250k"))
    res = measure_reference(sizes=sizes, repeats=1 if a.quick else a.repeats)
    Path(a.out).write_text(json.dumps(res, indent=1, default=_json_default) + "\n")
    print(f"wrote {a.out}")


def _json_default(o):
    if isinstance(o, (set, tuple)):
        return list(o)
    if hasattr(o, "item"):
        return o.item()
    raise TypeError(type(o))


if __name__ == "__main__":
    main()
