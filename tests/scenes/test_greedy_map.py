"""The greedy map read off a network's weights (pnd.scenes.peristalsis.greedy_map) against a network
built by hand and against the actions the simulated greedy evaluations of committed runs took."""
import json
import os

import numpy as np
import pytest
import torch

from pnd.scenes.peristalsis.greedy_map import greedy_map, rollout

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _shift_network(n=10, hidden=50, start=7):
    """Q(one-hot i)[a] = 1 if a = i + 1 (mod n); at the start state every Q is its bias, largest at ``start``."""
    w0 = torch.zeros(hidden, n)
    w0[:n, :n] = torch.eye(n)
    w1 = torch.zeros(hidden, hidden)
    w1[:n, :n] = torch.eye(n)
    w2 = torch.zeros(n, hidden)
    for i in range(n):
        w2[(i + 1) % n, i] = 1.0
    b2 = torch.zeros(n)
    b2[start] = 0.5
    return {"linears.0.weight": w0, "linears.0.bias": torch.zeros(hidden), "linears.1.weight": w1,
            "linears.1.bias": torch.zeros(hidden), "linears.2.weight": w2, "linears.2.bias": b2}


def test_a_hand_built_shift_network_is_the_wave():
    m = greedy_map(_shift_network(), 10)
    assert m == {"start": 7, **{str(i): (i + 1) % 10 for i in range(10)}}
    assert rollout(m, 12) == [7, 8, 9, 0, 1, 2, 3, 4, 5, 6, 7, 8]
    with pytest.raises(ValueError, match="maps 10 inputs to 10 actions; a single-section policy over 8"):
        greedy_map(_shift_network(), 8)


def _runs_with_greedy_evaluation():
    out = []
    for name in sorted(os.listdir(os.path.join(ROOT, "results"))):
        d = os.path.join(ROOT, "results", name)
        ev = os.path.join(d, "evaluation.json")
        if os.path.isfile(ev) and os.path.isfile(os.path.join(d, "checkpoint.pt")):
            with open(ev) as f:
                if "actions" in json.load(f).get("greedy", {}):
                    out.append(name)
    return out


RUNS = _runs_with_greedy_evaluation()


def test_some_committed_run_has_a_greedy_evaluation():
    assert "tiny-s0" in RUNS


@pytest.mark.parametrize("name", RUNS)
def test_the_map_gives_the_actions_the_simulated_greedy_episodes_took(name):
    """The evaluation's greedy episodes (the graph computing Q from the membrane duals, fluid noise per
    seed) took exactly the map's rollout: the sensors are one-hot and the graph's network is the torch one."""
    from pnd.learn.checkpoint import load_checkpoint

    d = os.path.join(ROOT, "results", name)
    with open(os.path.join(d, "evaluation.json")) as f:
        ev = json.load(f)
    st = load_checkpoint(os.path.join(d, "checkpoint.pt"))
    q = st["agent"]["q_net"] if "agent" in st else st["q_net"]
    n = q["linears.2.weight"].shape[0]
    seq = "-".join(map(str, rollout(greedy_map(q, n), ev["actions_per_episode"])))
    assert ev["greedy"]["actions"] and all(a == seq for a in ev["greedy"]["actions"])
