import io

import numpy as np
import pytest
import torch

from pnd.learn import ReplayBuffer


def _fill(buf, n, start=0):
    for i in range(start, start + n):
        buf.add(np.full(3, i, np.float32), i % 4, float(i) * 0.5, np.full(3, i + 1, np.float32), i % 3 == 0)


def test_wraparound_keeps_newest():
    buf = ReplayBuffer(5, 3)
    _fill(buf, 3)
    assert len(buf) == 3
    _fill(buf, 4, start=3)  # 7 adds into capacity 5: 0 and 1 are overwritten
    assert len(buf) == 5
    assert sorted(buf.obs[:, 0].tolist()) == [2, 3, 4, 5, 6]
    assert buf.obs[0, 0] == 5 and buf.obs[1, 0] == 6  # ring positions
    i = int(np.argwhere(buf.obs[:, 0] == 6)[0, 0])
    assert buf.action[i] == 6 % 4 and buf.reward[i] == 3.0 and buf.next_obs[i, 0] == 7 and buf.done[i]
    assert buf.action.dtype == np.int64 and buf.reward.dtype == np.float64 and buf.done.dtype == bool


def test_sample_shapes_and_determinism():
    buf = ReplayBuffer(10, 3)
    _fill(buf, 4)
    b1 = buf.sample(16, np.random.default_rng(7))
    b2 = buf.sample(16, np.random.default_rng(7))
    assert len(b1) == 16 and b1.obs.shape == (16, 3) and b1.obs.dtype == np.float32
    assert np.array_equal(b1.obs, b2.obs) and np.array_equal(b1.action, b2.action)
    assert set(b1.obs[:, 0].tolist()) <= {0, 1, 2, 3}  # only valid rows
    # each row is a consistent transition
    assert np.array_equal(b1.next_obs[:, 0], b1.obs[:, 0] + 1)


def test_errors():
    with pytest.raises(ValueError, match="capacity"):
        ReplayBuffer(0, 3)
    with pytest.raises(TypeError, match="obs_dim"):
        ReplayBuffer(4, 2.5)
    buf = ReplayBuffer(4, 3)
    with pytest.raises(ValueError, match="empty"):
        buf.sample(2, np.random.default_rng())
    with pytest.raises(ValueError, match="obs_dim"):
        buf.add(np.zeros(2), 0, 0.0, np.zeros(3), False)


@pytest.mark.parametrize("n", [0, 3, 8])
def test_state_round_trip_weights_only(n):
    buf = ReplayBuffer(5, 3)
    _fill(buf, n)
    f = io.BytesIO()
    torch.save(buf.state_dict(), f)
    f.seek(0)
    state = torch.load(f, weights_only=True)
    assert isinstance(state["pos"], int) and isinstance(state["size"], int)
    other = ReplayBuffer(5, 3)
    other.load_state_dict(state)
    assert len(other) == len(buf) and other._pos == buf._pos
    for name in ("obs", "next_obs", "action", "reward", "done"):
        assert np.array_equal(getattr(other, name), getattr(buf, name)), name
    _fill(buf, 2, start=100)
    _fill(other, 2, start=100)
    assert np.array_equal(other.obs, buf.obs)
    with pytest.raises(ValueError, match="capacity"):
        ReplayBuffer(6, 3).load_state_dict(state)
