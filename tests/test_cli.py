"""The pnd command: info and validate (the flagship subcommands are tested with the flagship)."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def pnd(*args):
    return subprocess.run([sys.executable, "-m", "pnd.cli", *args], capture_output=True, text=True, timeout=300, cwd=ROOT)


def test_info_prints_plan_counts_and_stable_dt(tmp_path):
    f = tmp_path / "scene.py"
    f.write_text(
        "import numpy as np, pnd\n"
        "def build():\n"
        "    g = pnd.Graph(dim=1)\n"
        "    p = g.add_nodes('p', pnd.Solid, x=[[0.0], [1.0]], m=2.0)\n"
        "    g.connect(p, 'b', p, pnd.Hooke(k=3.0), pairs=[[0, 1]])\n"
        "    return pnd.Simulation(g, dt=1e-3)\n"
    )
    out = pnd("info", str(f))
    assert out.returncode == 0, out.stderr
    assert "Plan: dt = 0.001 s" in out.stdout and "hooke" in out.stdout
    # stable dt of the dimer: 0.5 * 2 / sqrt(2k/m) = 0.57735 s
    assert "stable dt = 0.5774 s" in out.stdout and "springs" in out.stdout
    assert "nodes: 2 in 1 sets" in out.stdout


def test_info_refuses_unknown_scene_with_one_line():
    out = pnd("info", "nonsense")
    assert out.returncode != 0 and "unknown scene" in out.stderr and "Traceback" not in out.stderr


def test_validate_lists_cases():
    out = pnd("validate", "--list")
    assert out.returncode == 0 and "poiseuille" in out.stdout
