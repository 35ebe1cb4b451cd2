"""Hand-written policies on the tiny tube (``pnd.scenes.peristalsis.baseline``, ``baseline`` command).

Against independent answers: the evaluation's own wave (``pnd.scenes.peristalsis.evaluation.evaluate_scene``) on the
same scene, a brute-force recomputation of the contracted radius from the sampled membrane positions,
and the mirror symmetry of the channel (the reverse wave pumps backwards).
"""
import json

import numpy as np
import pytest

from pnd.scenes.peristalsis import build
from pnd.scenes.peristalsis.baseline import run_policies
from pnd.scenes.peristalsis.cli import main

KEYS = ("dimensionless_reward_mean", "dimensionless_reward_std", "displacement_m", "wave_speed_cm_s",
        "leaked_particles", "min_radius_over_R")


@pytest.fixture(scope="module")
def scene():
    return build("tiny", actions=3)


def test_wave_is_the_evaluation_wave(scene):
    from pnd.scenes.peristalsis.evaluation import evaluate_scene

    ours = run_policies(scene, ("wave",), seeds=2, holds=(1, 2))["wave"]
    ref = evaluate_scene(scene, seeds=2, holds=(1, 2), greedy=False)["wave"]
    assert ours["hold"] == ref["hold"]
    assert ours["dimensionless_reward"] == ref["dimensionless_reward"]
    assert ours["displacement_m"] == ref["displacement_m"]
    assert ours["dimensionless_reward_mean"] == ref["dimensionless_reward_mean"]


def test_reverse_pumps_the_other_way(scene):
    r = run_policies(scene, ("wave", "reverse"), seeds=1, holds=(1,))
    w, b = r["wave"], r["reverse"]
    assert w["dimensionless_reward_mean"] > 0.05 and b["dimensionless_reward_mean"] < -0.05
    assert w["displacement_m"] > 0 > b["displacement_m"]
    # the channel is mirror-symmetric about the first section: the same transport backwards
    assert abs(b["displacement_m"]) == pytest.approx(w["displacement_m"], rel=0.25)
    assert b["wave_speed_cm_s"] == pytest.approx(-w["wave_speed_cm_s"])


def test_min_radius_is_the_brute_force_minimum(scene):
    p = scene.preset
    r = run_policies(scene, ("hold", "random"), seeds=1, hold_section=3, record=True)
    for name in ("hold", "random"):
        samples = r[name]["samples"]
        assert len(samples) >= p.actions * p.ticks_per_action // 50
        rest = np.asarray(scene.rest["membrane.x"])

        def half_width(x, s):
            # ring by ring: particles 2j (lower wall) and 2j + 1 (upper wall) of ring j
            rings = [j for j in range(p.n_along) if j // p.rings_per_section == s]
            return sum(x[2 * j + 1][1] - x[2 * j][1] for j in rings) / len(rings) / 2

        best = np.inf
        for x, gates in samples:
            for s in range(p.n_sections):
                if gates[s] > 0.5:
                    best = min(best, half_width(x, s) / half_width(rest, s))
        assert r[name]["min_radius_over_R"] == pytest.approx(best, rel=1e-12)
    assert r["hold"]["min_radius_over_R"] < 0.9                      # the held section closes


def test_baseline_command_writes_every_key(tmp_path, capsys):
    from pnd.scenes.peristalsis.presets import get_preset

    out = tmp_path / "base"
    dT = get_preset("tiny").dT
    rc = main(["baseline", "--preset", "tiny", "--policy", "wave,all,hold", "--seeds", "2", "--holds", "1",
               "--set", "actions=2", "--hold-seconds", repr(dT), "--out", str(out), "--no-progress"])
    assert rc == 0
    res = json.loads((out / "baseline.json").read_text())
    for k in ("fluid_particles", "membrane_particles", "effective_viscosity_Pa_s", "effective_viscosity_method", "wall_s"):
        assert k in res
    assert res["fluid_particles"] > 0 and res["membrane_particles"] > 0
    assert abs(res["effective_viscosity_Pa_s"] / res["viscosity_asked_Pa_s"] - 1) <= 0.10
    for pol in ("wave", "all", "hold"):
        for k in KEYS:
            assert k in res[pol], (pol, k)
        assert res[pol]["episodes"] == 2
    assert res["hold"]["seconds"] == dT and len(res["hold"]["actions"][0].split("-")) == 1
    assert res["all"]["actions"][0] == "1023-1023"                 # every section, multi action space
    assert "wrote" in capsys.readouterr().out


def test_baseline_command_refuses_bad_input_before_building(tmp_path, capsys):
    assert main(["baseline", "--preset", "tiny", "--policy", "wave,sideways", "--out", str(tmp_path / "x")]) == 2
    assert "--policy" in capsys.readouterr().err
    assert main(["baseline", "--preset", "tiny", "--holds", "0", "--out", str(tmp_path / "x")]) == 2
    assert "--holds" in capsys.readouterr().err
    assert main(["baseline", "--preset", "tiny", "--set", "nosuch=1", "--out", str(tmp_path / "x")]) == 2
    assert "nosuch" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
