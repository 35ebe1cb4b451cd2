"""``train --workers N`` on the tube (tiny, 3 actions): reproducible, resumable bit for bit, refused for reset=continue."""
import csv
import os

import numpy as np
import pytest
import torch

from pnd.learn.checkpoint import load_checkpoint, read_fingerprint
from pnd.scenes.peristalsis.cli import main, parser

ARGS = ["train", "--preset", "tiny", "--no-progress", "--set", "actions=3", "--set", "settle=0.2",
        "--epsilon-episodes", "4", "--learning-starts", "4", "--batch-size", "8", "--target-update", "5",
        "--checkpoint-every", "2", "--workers", "2"]


def _rows(out):
    with open(os.path.join(out, "episodes.csv")) as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def _equal(x, y):
    """Bitwise equality of nested checkpoint contents."""
    if isinstance(x, dict):
        assert x.keys() == y.keys()
        for k in x:
            _equal(x[k], y[k])
    elif isinstance(x, (list, tuple)):
        assert len(x) == len(y)
        for u, v in zip(x, y):
            _equal(u, v)
    elif isinstance(x, torch.Tensor):
        assert torch.equal(x, y)
    elif isinstance(x, np.ndarray):
        assert np.array_equal(x, y)
    else:
        assert x == y


def test_cli_workers_resume_is_bit_for_bit(tmp_path, capsys):
    a, b = str(tmp_path / "a"), str(tmp_path / "b")
    assert main(ARGS + ["--episodes", "4", "--out", a]) == 0
    assert main(ARGS + ["--episodes", "3", "--out", b]) == 0
    assert main(ARGS + ["--episodes", "4", "--out", b, "--resume"]) == 0
    assert _rows(a) == _rows(b) and len(_rows(a)) == 4
    assert all(r["loss"] != "nan" for r in _rows(a)[2:])  # the learner's gradient steps fill the loss in
    assert read_fingerprint(os.path.join(a, "checkpoint.pt"))["workers"] == 2
    sa, sb = load_checkpoint(os.path.join(a, "checkpoint.pt")), load_checkpoint(os.path.join(b, "checkpoint.pt"))
    for part in ("q_net", "target_net", "replay", "optimizer"):
        _equal(sa["agent"][part], sb["agent"][part])
    _equal(sa["parallel"], sb["parallel"])
    # resuming with another worker count is refused, naming the one to use
    rc = main(ARGS[:-1] + ["1", "--episodes", "5", "--out", a, "--resume"])
    assert rc == 2 and "workers = 2" in capsys.readouterr().err


def test_cli_workers_refuses_continue_before_anything(tmp_path, capsys):
    out = tmp_path / "c"
    rc = main(ARGS + ["--episodes", "2", "--out", str(out), "--set", "reset=continue"])
    err = capsys.readouterr().err
    assert rc == 2 and "reset=continue" in err and "--workers 1" in err
    assert not out.exists()


def test_help_names_workers(capsys):
    with pytest.raises(SystemExit):
        parser().parse_args(["train", "--help"])
    out = capsys.readouterr().out
    assert "--workers" in out and "k-N" in out and "reset=continue" in out
