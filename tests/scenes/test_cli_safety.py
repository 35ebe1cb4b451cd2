"""The flagship's command line refuses bad numbers and unsafe run directories before it builds anything.

Every case here must stop before a scene is built: ``Scene`` and ``build`` are replaced by a stub
that raises :class:`Built`, so a refusal that came only after a build fails the test.
"""
import os
import subprocess
import sys

import pytest
import torch

from pnd.learn.checkpoint import save_checkpoint
from pnd.learn.rundir import LOCK, open_run_dir
from pnd.scenes import peristalsis
from pnd.scenes.peristalsis.cli import main


class Built(Exception):
    """The command got past every check and started building the scene."""


@pytest.fixture(autouse=True)
def no_build(monkeypatch):
    def stub(*a, **k):
        raise Built()

    monkeypatch.setattr(peristalsis, "Scene", stub)
    monkeypatch.setattr(peristalsis, "build", stub)


def _train(out, *extra):
    return main(["train", "--preset", "tiny", "--out", str(out), "--no-progress", "--set", "actions=3", *extra])


def _one_error_line(capsys):
    err = capsys.readouterr().err
    assert err.startswith("error:") and err.count("\n") == 1, err
    return err


@pytest.mark.parametrize("extra, word", [
    (["--lr", "inf"], "--lr"),
    (["--lr", "nan"], "--lr"),
    (["--episodes", "0"], "--episodes"),
    (["--checkpoint-every", "0"], "--checkpoint-every"),
    (["--seed", "-1"], "--seed"),
    (["--gamma", "1"], "--gamma"),
    (["--epsilon-start", "nan"], "--epsilon-start"),
    (["--reward-scale", "inf"], "--reward-scale"),
    (["--set", "settle=1e999"], "settle"),
    (["--set", "dt=nan"], "dt"),
    (["--set", "A_rep=1e999"], "A_rep"),
    (["--set", "dT=1e300"], "dT / dt"),
    (["--set", "settle=1e300"], "settle"),
    (["--set", "hidden=[100000,100000]"], "hidden"),
])
def test_bad_numbers_are_refused_before_anything_is_built_or_written(tmp_path, capsys, extra, word):
    out = tmp_path / "run"
    assert _train(out, *extra) == 2
    assert word in _one_error_line(capsys)
    assert not out.exists()  # no run directory for a command that was refused


def test_evaluate_and_render_numbers(tmp_path, capsys):
    assert main(["evaluate", str(tmp_path), "--seeds", "0", "--no-progress"]) == 2
    assert "--seeds" in _one_error_line(capsys)
    assert main(["evaluate", str(tmp_path), "--holds", "1,x", "--no-progress"]) == 2
    assert "--holds" in _one_error_line(capsys)
    assert main(["render", str(tmp_path), "--size", "0x0", "--no-progress"]) == 2
    assert "--size" in _one_error_line(capsys)
    assert main(["render", str(tmp_path), "--partly", "-1", "--no-progress"]) == 2
    assert "--partly" in _one_error_line(capsys)


def test_a_fingerprint_naming_a_huge_network_is_refused_before_allocating(tmp_path, capsys):
    """The 10-100000-100000-10 network of this fingerprint would be 4e10 bytes; the preset's size limit
    refuses it from the numbers alone (the stub would raise Built if the scene were built)."""
    fp = {"preset": dict(peristalsis.get_preset("tiny").to_dict(), hidden=[100000, 100000]), "seed": 0}
    save_checkpoint(tmp_path / "checkpoint.pt", {"agent": {}}, fp)
    assert main(["evaluate", str(tmp_path), "--no-progress"]) == 2
    err = _one_error_line(capsys)
    assert "hidden" in err and "weights" in err and "checkpoint.pt" in err


def test_a_directory_of_other_files_is_refused_unless_forced(tmp_path, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "episodes.csv").write_text("my data\n")
    (mine / "summary.json").write_text("{}")
    assert _train(mine) == 2
    err = _one_error_line(capsys)
    assert "not empty" in err and "--force" in err and "episodes.csv" in err
    assert (mine / "episodes.csv").read_text() == "my data\n" and sorted(os.listdir(mine)) == ["episodes.csv",
                                                                                                 "summary.json"]
    with pytest.raises(Built):  # past the directory checks
        _train(mine, "--force")


def test_a_run_continues_only_with_resume(tmp_path, capsys):
    save_checkpoint(tmp_path / "checkpoint.pt", {"x": torch.zeros(1)}, {"preset": "tiny"})
    assert _train(tmp_path) == 2
    assert "already holds a checkpoint" in _one_error_line(capsys)
    empty = tmp_path / "empty"
    assert _train(empty, "--resume") == 2
    assert "nothing to resume" in _one_error_line(capsys)
    with pytest.raises(Built):
        _train(tmp_path, "--resume")


def test_a_locked_directory_is_refused_naming_the_holder(tmp_path, capsys):
    with open_run_dir(tmp_path):  # this process trains there
        assert _train(tmp_path) == 2
        assert f"pid {os.getpid()}" in _one_error_line(capsys)
    with pytest.raises(Built):  # released
        _train(tmp_path)


def test_a_lock_held_by_another_process_and_its_stale_file(tmp_path, capsys):
    """A second process holding the lock blocks the training; once it has died, the lock file it
    leaves (naming its pid) does not."""
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import fcntl, os, sys\n"
         f"fd = os.open({str(tmp_path / LOCK)!r}, os.O_CREAT | os.O_RDWR)\n"
         "fcntl.flock(fd, fcntl.LOCK_EX)\n"
         "os.write(fd, str(os.getpid()).encode())\n"
         "print('locked', flush=True)\n"
         "sys.stdin.read()\n"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        assert _train(tmp_path) == 2
        assert f"pid {holder.pid}" in _one_error_line(capsys)
    finally:
        holder.stdin.close()
        holder.wait()
    assert (tmp_path / LOCK).read_text() == str(holder.pid)  # stale: its process is gone
    with pytest.raises(Built):
        _train(tmp_path)


@pytest.mark.parametrize("value", ["inf", "nan", "-1"])
def test_info_time_is_checked_before_the_build(capsys, value):
    assert main(["info", "--preset", "tiny", "--time", value]) == 2
    assert "--time" in _one_error_line(capsys)
