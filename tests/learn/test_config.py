import pytest

from pnd.learn import DQNConfig


def test_paper_defaults():
    c = DQNConfig()
    assert c.gamma == 0.5 and c.lr == 1e-3 and c.optimizer == "adam"
    assert c.loss == "mse" and c.metric == "mae"
    assert (c.epsilon_start, c.epsilon_end, c.epsilon_episodes) == (1.0, 0.1, 30000)


def test_round_trip():
    c = DQNConfig(gamma=0.9, batch_size=64, replay=False)
    assert DQNConfig.from_dict(c.to_dict()) == c
    assert DQNConfig.from_dict({"lr": 1}).lr == 1.0 and isinstance(DQNConfig.from_dict({"lr": 1}).lr, float)


def test_unknown_keys_named():
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['bogus', 'gama'\]"):
        DQNConfig.from_dict({"gama": 0.5, "bogus": 1})


@pytest.mark.parametrize(
    "d, exc, name",
    [
        ({"batch_size": 32.0}, TypeError, "batch_size"),
        ({"replay": 1}, TypeError, "replay"),
        ({"gamma": "0.5"}, TypeError, "gamma"),
        ({"seed": True}, TypeError, "seed"),
        ({"gamma": 1.0}, ValueError, "gamma"),
        ({"lr": 0.0}, ValueError, "lr"),
        ({"loss": "mae"}, ValueError, "loss"),
        ({"target_update": 0}, ValueError, "target_update"),
        ({"learning_starts": -1}, ValueError, "learning_starts"),
        ({"epsilon_end": 1.1}, ValueError, "epsilon_end"),
    ],
)
def test_bad_values(d, exc, name):
    with pytest.raises(exc, match=name):
        DQNConfig.from_dict(d)
