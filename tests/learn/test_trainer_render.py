"""Network snapshots of a training run and the three videos (untrained, partly trained, trained)."""
import os

import numpy as np
import pytest
import torch

from pnd.learn import DQNConfig
from pnd.learn.trainer import TrainingError, list_snapshots, load_snapshot
from pnd.scenes.peristalsis.training import Trainer, TrainOptions

pytest.importorskip("pyvista")
iio = pytest.importorskip("imageio.v2")

CFG = DQNConfig(epsilon_episodes=2, learning_starts=2, batch_size=4, target_update=2)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("render")
    tr = Trainer(TrainOptions(preset="tiny", overrides={"actions": 3, "settle": 0.2}, episodes=4, seed=0, out=str(out),
                              checkpoint_every=1, progress=False), CFG)
    tr.train()
    return out, tr


def test_snapshots_hold_the_weights_before_and_after_training(run):
    out, tr = run
    snaps = list_snapshots(out)
    assert list(snaps) == [0, 1, 2, 3, 4]
    first, last = load_snapshot(snaps[0]), load_snapshot(snaps[4])
    for k, v in tr.scene.network.state_dict().items():
        assert torch.equal(last[k], v)
    # training moved the weights away from the initial ones
    assert any(not torch.equal(first[k], last[k]) for k in first)


def test_stage_choice(run):
    from pnd.scenes.peristalsis.render import stage_snapshots

    out, _ = run
    picks = stage_snapshots(out)
    assert {k: v[0] for k, v in picks.items()} == {"untrained": 0, "partly": 2, "trained": 4}
    # a run that masters the task early: its "effective but not optimal" stage is picked by episode
    picks = stage_snapshots(out, partly=1)
    assert picks["partly"] == (1, list_snapshots(out)[1])
    assert picks["trained"][0] == 4
    with pytest.raises(TrainingError, match="no snapshot after 7 episodes; it has 0, 1, 2, 3, 4"):
        stage_snapshots(out, partly=7)
    with pytest.raises(TrainingError, match="unknown stage"):
        stage_snapshots(out, ("halfway",))
    with pytest.raises(TrainingError, match="no network snapshots"):
        stage_snapshots(os.path.join(out, "nowhere"))


def _magenta_x(frame):
    r, g, b = (frame[..., k].astype(int) for k in range(3))
    mask = (r > 200) & (g < 80) & (b > 120)
    return np.flatnonzero(mask.any(axis=0)).mean() if mask.any() else None


def test_the_video_highlights_the_section_the_policy_contracts(run, tmp_path):
    """A constant policy: the highlighted membrane (magenta) sits over that section, left to right."""
    from pnd.scenes.peristalsis.render import record_episode

    _, tr = run
    xs = []
    for s in (1, 8):
        path = record_episode(tr.scene, lambda obs, q, s=s: s, str(tmp_path / f"s{s}.gif"), actions=1,
                              frames_per_action=2, size=(320, 192))
        frames = iio.mimread(path)
        assert len(frames) == 2
        xs.append(_magenta_x(np.asarray(frames[-1])))
    assert None not in xs and xs[0] < xs[1]
    assert not any(f.name.startswith(".") for f in tmp_path.iterdir())  # no temporary movie left behind


def test_render_command_writes_three_videos(run, capsys):
    from pnd.scenes.peristalsis.cli import main

    out, _ = run
    rc = main(["render", str(out), "--actions", "1", "--frames-per-action", "1", "--size", "160x128", "--format", "gif",
               "--no-progress"])
    assert rc == 0
    for stage in ("untrained", "partly", "trained"):
        assert len(iio.mimread(os.path.join(out, "videos", f"{stage}.gif"))) == 1
    rc = main(["render", str(out), "--size", "wide"])
    assert rc == 2 and "--size" in capsys.readouterr().err
