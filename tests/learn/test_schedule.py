import pytest

from pnd.learn import LinearEpsilon


def test_paper_defaults():
    s = LinearEpsilon()
    assert (s.start, s.end, s.episodes) == (1.0, 0.1, 30000)


def test_linear_values():
    s = LinearEpsilon(1.0, 0.1, 30000)
    assert s.value(0) == 1.0
    assert s.value(15000) == pytest.approx(0.55)
    assert s.value(7500) == pytest.approx(0.775)
    assert s.value(29999) == pytest.approx(0.1 + 0.9 / 30000)
    assert s.value(30000) == 0.1
    assert s.value(10**9) == 0.1
    assert s(15000) == s.value(15000)


def test_increasing_and_constant():
    assert LinearEpsilon(0.0, 1.0, 10).value(5) == pytest.approx(0.5)
    assert LinearEpsilon(0.3, 0.3, 10).value(7) == pytest.approx(0.3)


@pytest.mark.parametrize(
    "kwargs, exc, name",
    [
        (dict(start=1.5), ValueError, "start"),
        (dict(start=-0.1), ValueError, "start"),
        (dict(end=2.0), ValueError, "end"),
        (dict(episodes=0), ValueError, "episodes"),
        (dict(episodes=-5), ValueError, "episodes"),
        (dict(episodes=10.5), TypeError, "episodes"),
        (dict(start="1"), TypeError, "start"),
        (dict(end=True), TypeError, "end"),
    ],
)
def test_bad_arguments(kwargs, exc, name):
    with pytest.raises(exc, match=name):
        LinearEpsilon(**kwargs)


def test_bad_episode_index():
    s = LinearEpsilon()
    with pytest.raises(ValueError, match="episode"):
        s.value(-1)
    with pytest.raises(TypeError, match="episode"):
        s.value(1.5)


def test_state_round_trip():
    a = LinearEpsilon(0.9, 0.05, 123)
    b = LinearEpsilon()
    b.load_state_dict(a.state_dict())
    assert a == b
