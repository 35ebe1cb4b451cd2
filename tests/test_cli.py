"""The pnd command: info and validate (the flagship subcommands are tested with the flagship)."""
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def pnd(*args, **env_extra):
    env = {k: v for k, v in os.environ.items() if k != "PND_QUIET"}  # tests/conftest.py sets it for the others
    env.update(env_extra)
    return subprocess.run([sys.executable, "-m", "pnd.cli", *args], capture_output=True, text=True, timeout=300, cwd=ROOT,
                          env=env)


DIMER = (
    "import numpy as np, pnd\n"
    "def build():\n"
    "    g = pnd.Graph(dim=1)\n"
    "    p = g.add_nodes('p', pnd.Solid, x=[[0.0], [1.0]], m=2.0)\n"
    "    g.connect(p, 'b', p, pnd.Hooke(k=3.0), pairs=[[0, 1]])\n"
    "    return pnd.Simulation(g, dt=1e-3)\n"
)


def test_info_prints_plan_counts_and_stable_dt(tmp_path):
    f = tmp_path / "scene.py"
    f.write_text(DIMER)
    kernels = str(tmp_path / "kernels")  # an empty kernel cache: this process compiles
    out = pnd("info", str(f), PND_CACHE_DIR=kernels)
    assert out.returncode == 0, out.stderr
    assert "Plan: dt = 0.001 s" in out.stdout and "hooke" in out.stdout
    # stable dt of the dimer: 0.5 * 2 / sqrt(2k/m) = 0.57735 s
    assert "stable dt = 0.5774 s" in out.stdout and "springs" in out.stdout
    assert "nodes: 2 in 1 sets" in out.stdout
    # a fresh process compiles the kernels: one line says so before the wait, one when it ends
    err = out.stderr.splitlines()
    assert err[0].startswith("pnd: compiling kernels for the scene of p (2) (once per machine, 30-90 s;")
    assert err[-1].startswith("pnd: compiled ") and err[-1].endswith(" s")
    quiet = subprocess.run([sys.executable, "-m", "pnd.cli", "info", str(f)], capture_output=True, text=True,
                           timeout=300, cwd=ROOT, env={**os.environ, "PND_QUIET": "1", "PND_CACHE_DIR": "off"})
    assert quiet.returncode == 0 and "compiling" not in quiet.stderr and quiet.stdout == out.stdout
    # the next process finds every kernel in the cache: nothing compiles, nothing is announced
    again = pnd("info", str(f), PND_CACHE_DIR=kernels)
    assert again.returncode == 0 and "compiling" not in again.stderr and again.stdout == out.stdout


def test_cache_command_reports_and_clears(tmp_path):
    kernels = tmp_path / "k"
    (tmp_path / "scene.py").write_text(DIMER)
    pnd("info", str(tmp_path / "scene.py"), PND_CACHE_DIR=str(kernels), PND_QUIET="1")
    n = len(list(kernels.rglob("*.nbc")))
    assert n > 0
    out = pnd("cache", PND_CACHE_DIR=str(kernels))
    assert out.returncode == 0 and f"{n} compiled kernels" in out.stdout and str(kernels) in out.stdout
    cleared = pnd("cache", "--clear", PND_CACHE_DIR=str(kernels))
    assert f"removed {n} compiled kernels" in cleared.stdout and not list(kernels.rglob("*.nbc"))
    assert "off" in pnd("cache", PND_CACHE_DIR="off").stdout


def test_info_refuses_unknown_scene_with_one_line():
    out = pnd("info", "nonsense")
    assert out.returncode != 0 and "unknown scene" in out.stderr and "Traceback" not in out.stderr


def test_validate_lists_cases():
    out = pnd("validate", "--list")
    assert out.returncode == 0 and "poiseuille" in out.stdout


def test_version_is_the_installed_distributions():
    from importlib.metadata import version

    out = pnd("--version")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith(f"pnd {version('pnd')} (python ")


def test_flagship_help_names_the_pnd_command():
    out = pnd("train", "--help")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("usage: pnd train ")
    out = subprocess.run([sys.executable, "examples/peristalsis.py", "train", "--help"], capture_output=True, text=True,
                         timeout=300, cwd=ROOT)
    assert out.stdout.startswith("usage: peristalsis train ")


def test_validate_finds_packaged_cases_without_the_source_tree(tmp_path):
    """A copy of the package alone (what a non-editable install holds) lists and loads every case."""
    import shutil

    site = tmp_path / "site"
    shutil.copytree(ROOT / "pnd", site / "pnd", ignore=shutil.ignore_patterns("__pycache__"))
    expected = sorted(p.stem for p in (ROOT / "pnd" / "validation").glob("*.py") if not p.stem.startswith("_"))
    assert {"poiseuille", "shear_wave", "heat_conduction"} <= set(expected)
    env = {**__import__("os").environ, "PYTHONPATH": str(site)}
    code = ("import pnd.cli, pnd.validation as v; print(pnd.cli.__file__); pnd.cli.main(['validate', '--list']); "
            "print([v.load(n).run.__module__ for n in v.case_names()])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path, env=env)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith(str(site))  # the copy ran, not the checkout
    assert lines[1] == "validation cases: " + ", ".join(expected)
    assert lines[2] == str([f"pnd.validation.{n}" for n in expected])
