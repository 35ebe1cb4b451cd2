"""Nothing lost, nothing silent: checksummed checkpoints, finite numbers, resumable interruptions.

The trainer runs the tiny preset with 3-action episodes; the scene built by the ``run`` fixture is
reused by the tests that only resume (a resumed trainer loads its weights from the checkpoint).
"""
import csv
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from pnd.learn import CheckpointError, DQNConfig, load_checkpoint, read_fingerprint, save_checkpoint
from pnd.learn import checkpoint as ckpt
from pnd.learn.trainer import TrainingError, TrainingInterrupted
from pnd.scenes.peristalsis.evaluation import evaluate, evaluate_scene
from pnd.scenes.peristalsis.training import Trainer, TrainOptions
from pnd.scenes.peristalsis.cli import main, parser, train_setup

FAST = {"actions": 3, "settle": 0.2}
CFG = DQNConfig(epsilon_episodes=4, learning_starts=4, batch_size=8, target_update=5)
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "peristalsis.py"
CLI_FAST = ["--preset", "tiny", "--set", "actions=3", "--set", "settle=0.2", "--learning-starts", "4",
            "--batch-size", "8", "--no-progress"]


def _options(out, episodes, checkpoint_every=2):
    return TrainOptions(preset="tiny", overrides=dict(FAST), episodes=episodes, seed=0, out=str(out),
                        checkpoint_every=checkpoint_every, progress=False)


def _csv_rows(out):
    with open(os.path.join(out, "episodes.csv")) as f:
        return list(csv.DictReader(f))


def _equal(a, b):
    if isinstance(a, torch.Tensor):
        return isinstance(b, torch.Tensor) and a.dtype == b.dtype and a.shape == b.shape and torch.equal(a, b)
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    return a == b or (a != a and b != b)  # NaN losses of episodes without a gradient step


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    tr = Trainer(_options(out, 2), CFG)
    tr.train()
    return out, tr


def test_every_flipped_byte_is_refused_or_harmless(run, tmp_path):
    """torch does not check its zip CRCs: before the checksum a flipped byte in a weight loaded as a
    different weight.  Now a flip anywhere in the file is refused, or (zip padding, unused header
    bits) leaves the content the checkpoint returns bit for bit the same."""
    out, tr = run
    src = os.path.join(out, "checkpoint.pt")
    good = load_checkpoint(src)
    data = open(src, "rb").read()
    path = tmp_path / "checkpoint.pt"
    w = good["agent"]["q_net"][next(iter(good["agent"]["q_net"]))]
    at = data.find(w.numpy().tobytes())
    assert at > 0  # the weight's bytes are in the file as they are in memory
    positions = sorted(set(np.linspace(0, len(data) - 1, 300).astype(int)) | {at + 5})
    refused = 0
    for i in positions:
        b = bytearray(data)
        b[i] ^= 0x04
        path.write_bytes(bytes(b))
        try:
            st = load_checkpoint(path)
        except CheckpointError as e:
            assert str(path) in str(e)
            refused += 1
            continue
        assert _equal(st, good), f"flipped byte {i} of {len(data)} loaded as different content"
    path.write_bytes(data[:at + 5] + bytes([data[at + 5] ^ 0x04]) + data[at + 6:])
    with pytest.raises(CheckpointError, match="sha256"):
        load_checkpoint(path)
    assert refused > len(positions) // 2


def test_non_finite_weights_are_not_written_loaded_or_evaluated(run, tmp_path):
    out, tr = run
    state = load_checkpoint(os.path.join(out, "checkpoint.pt"))
    fp = read_fingerprint(os.path.join(out, "checkpoint.pt"))
    key = next(iter(state["agent"]["q_net"]))
    state["agent"]["q_net"][key][0, 0] = float("nan")
    with pytest.raises(CheckpointError, match="non-finite"):
        save_checkpoint(tmp_path / "c.pt", state, fp)
    assert not (tmp_path / "c.pt").exists()
    # a file holding them anyway (written by other code, with a valid checksum) is refused on load,
    # so evaluate reports no "greedy D" of a NaN network
    bad = tmp_path / "bad"
    shutil.copytree(out, bad)
    ckpt._write(str(bad / "checkpoint.pt"), ckpt._sealed({"fingerprint": fp, "state": state}))
    with pytest.raises(CheckpointError, match=rf"non-finite values in .*{key}"):
        evaluate(str(bad), seeds=1, holds=(1,), write=False)
    # and a network gone NaN in memory is not evaluated either
    p = next(tr.scene.network.parameters())
    keep = p.detach().clone()
    with torch.no_grad():
        p[0] = float("nan")
    try:
        with pytest.raises(TrainingError, match="non-finite weights"):
            evaluate_scene(tr.scene, seeds=1, holds=(1,))
    finally:
        with torch.no_grad():
            p.copy_(keep)


def test_a_diverging_training_stops_with_an_error(tmp_path, capsys):
    """lr = 1e30: Adam's first step makes the weights ~1e30, the next Q-values overflow float32 and the
    loss is no longer finite.  The run stops with exit status 2 (it used to train on, NaN loss, exit 0),
    and the checkpoint it leaves holds the last finished episode, finite."""
    out = tmp_path / "div"
    rc = main(["train", *CLI_FAST, "--lr", "1e30", "--episodes", "4", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error:") and err.count("\n") == 1, err
    assert "loss" in err or "non-finite" in err, err
    st = load_checkpoint(out / "checkpoint.pt")  # finite, or load_checkpoint would refuse it
    assert st["episode"] == len(_csv_rows(out)) < 4


def test_resume_refuses_a_checkpoint_that_does_not_fit(run, tmp_path):
    out, tr = run
    fp = read_fingerprint(os.path.join(out, "checkpoint.pt"))
    for name, edit, words in (
            ("unknown-set", lambda st: st["scene_state"].__setitem__("nosuchset.x", torch.zeros(3, 2)),
             ["scene state", "unexpected keys", "nosuchset.x"]),
            ("wrong-shape", lambda st: st["agent"]["q_net"].__setitem__(
                next(iter(st["agent"]["q_net"])), torch.zeros(3, 3)),
             ["network", "shapes differ", next(iter(tr.agent.q_net.state_dict())), "(3, 3)"])):
        d = tmp_path / name
        shutil.copytree(out, d)
        st = load_checkpoint(d / "checkpoint.pt")
        edit(st)
        save_checkpoint(d / "checkpoint.pt", st, fp)  # the fingerprint still matches: only the tensors differ
        with pytest.raises(CheckpointError) as e:
            Trainer(_options(d, 3), CFG, scene=tr.scene).train(resume=True)
        for w in words:
            assert w in str(e.value), (name, w, str(e.value))


def test_sigterm_writes_the_last_finished_episode(run, tmp_path, monkeypatch):
    """The trainer's own handler, driven in-process: SIGTERM during episode 1 (before any periodic
    checkpoint) leaves a checkpoint of episode 0 that resumes."""
    _, tr0 = run
    tr = Trainer(_options(tmp_path, 6, checkpoint_every=100), CFG, scene=tr0.scene)
    learn = tr._learn

    def learn_then_term(*a):
        if tr.agent.episode == 1:
            os.kill(os.getpid(), signal.SIGTERM)
        return learn(*a)

    monkeypatch.setattr(tr, "_learn", learn_then_term)
    before = signal.getsignal(signal.SIGTERM)  # SIG_DFL, or what an earlier library (Ray) installed
    with pytest.raises(TrainingInterrupted) as e:
        tr.train()
    assert e.value.signum == signal.SIGTERM and e.value.episodes == 1
    assert "SIGTERM" in str(e.value) and "holds the 1 finished episode" in str(e.value)
    assert signal.getsignal(signal.SIGTERM) is before  # the handler is put back
    assert load_checkpoint(tmp_path / "checkpoint.pt")["episode"] == 1 and len(_csv_rows(tmp_path)) == 1
    tr2 = Trainer(_options(tmp_path, 2, checkpoint_every=100), CFG, scene=tr0.scene)
    tr2.train(resume=True)
    assert [int(r["episode"]) for r in _csv_rows(tmp_path)] == [0, 1]


@pytest.mark.slow  # the child process compiles the kernels again (~1-2 min on 2 shared cores)
def test_sigint_at_episode_one_of_a_real_training(run, tmp_path, capsys):
    """A training in a child process: while it runs a second training on its directory is refused,
    naming its pid; Ctrl-C after its first episode (checkpoints every 50) leaves a run that resumes."""
    _, tr0 = run
    out = tmp_path / "sigint"
    argv = ["train", *CLI_FAST, "--checkpoint-every", "50", "--out", str(out)]
    child = subprocess.Popen([sys.executable, str(EXAMPLE), *argv, "--episodes", "40"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 900  # a guard against a hang, not a timing assertion
        while not (out / "episodes.csv").exists() or len(_csv_rows(out)) < 1:
            assert child.poll() is None, child.communicate()
            assert time.monotonic() < deadline, "the child never finished an episode"
            time.sleep(0.2)
        assert main(argv + ["--episodes", "40"]) == 2
        err = capsys.readouterr().err
        assert f"pid {child.pid}" in err and "in use by another training" in err, err
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=600)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 128 + signal.SIGINT, err
    n = load_checkpoint(out / "checkpoint.pt")["episode"]
    assert 1 <= n < 40 and len(_csv_rows(out)) == n
    assert err.strip().splitlines()[-1].startswith("interrupted: SIGINT") and f"holds the {n} finished" in err, err
    opt, cfg = train_setup(parser().parse_args(argv + ["--episodes", str(n + 1), "--resume"]))
    Trainer(opt, cfg, scene=tr0.scene).train(resume=True)
    assert [int(r["episode"]) for r in _csv_rows(out)] == list(range(n + 1))
