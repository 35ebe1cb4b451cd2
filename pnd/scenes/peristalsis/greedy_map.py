"""The greedy policy of a peristalsis network read off its weights, without simulating.

The tube's sensors say which section contracts now: a one-hot vector over the sections, or zeros
before the first action (the rest state). With single-section actions the greedy policy is therefore
a map from ``n + 1`` inputs to ``n`` actions, and an episode without exploration follows it from
``"start"``. :func:`greedy_map` evaluates the torch network of a snapshot or checkpoint on those
inputs; the test compares its rollout with the actions the simulated greedy evaluation took.
"""
from __future__ import annotations

import numpy as np
import torch


def q_values(state: dict, x: np.ndarray) -> np.ndarray:
    """Q-values of the 10-50-50-10 network (relu, relu, linear; Table 1) in ``state`` for inputs ``x``."""
    layers = sorted({k.split(".")[1] for k in state if k.startswith("linears.")}, key=int)
    h = torch.as_tensor(x, dtype=torch.float32)
    for n, k in enumerate(layers):
        h = h @ state[f"linears.{k}.weight"].T.float() + state[f"linears.{k}.bias"].float()
        if n < len(layers) - 1:
            h = torch.relu(h)
    return h.detach().numpy()


def greedy_map(state: dict, n: int) -> dict:
    """``{"start": a, "0": a, ..., str(n-1): a}``: the greedy action for each sensor input.

    ``n``: the sections; the network must map ``n`` inputs to ``n`` actions (``action_space="single"``,
    Table 1), else ValueError."""
    first = state["linears.0.weight"].shape[1]
    last = state[f"linears.{max(int(k.split('.')[1]) for k in state if k.startswith('linears.'))}.weight"].shape[0]
    if (first, last) != (n, n):
        raise ValueError(f"greedy_map: the network maps {first} inputs to {last} actions; a single-section "
                         f"policy over {n} sections maps {n} to {n}")
    x = np.vstack([np.zeros(n), np.eye(n)])
    a = np.argmax(q_values(state, x), axis=1)
    return {"start": int(a[0]), **{str(i): int(a[i + 1]) for i in range(n)}}


def rollout(m: dict, steps: int) -> list[int]:
    """The ``steps`` actions a greedy episode takes from the start state under the map ``m``."""
    seq, s = [], "start"
    for _ in range(steps):
        seq.append(m[s])
        s = str(m[s])
    return seq
