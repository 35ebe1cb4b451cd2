"""Evaluate a trained peristalsis run: greedy policy vs random contractions vs a hand-written wave.

``evaluate("runs/tiny", seeds=3)`` rebuilds the scene from the checkpoint's
fingerprint, loads the trained network into the graph, and runs, for every
seed, one episode of each policy from the rest state with a seed-dependent
1 mm/s random velocity added to the fluid (so that seeds differ for the
deterministic policies too):

* ``greedy``: argmax of the Q-values the graph computes (epsilon = 0);
* ``random``: uniformly random actions (Generator seeded by the seed);
* ``wave``: the travelling wave "section i, then i+1, ..." holding each
  section for ``hold`` actions; every hold in ``holds`` is tried and the
  best (by mean dimensionless reward) is reported.

Writes ``evaluation.json`` with, per policy, ``dimensionless_reward_mean``,
``dimensionless_reward_std``, ``displacement_m`` (mean centre-of-mass
displacement per episode), ``wave_speed_cm_s`` (mean speed of the
contraction along +x) and ``leaked_particles`` (largest count in any episode).
"""
from __future__ import annotations

import json
import os

import numpy as np

from pnd.learn.checkpoint import CheckpointError, check_fits, load_checkpoint
from pnd.learn.trainer import CHECKPOINT, TrainingError
from pnd.scenes.peristalsis.training import run_episode


def scene_from_checkpoint(out: str, **overrides):
    """``(scene, state)``: the scene of the run in ``out`` with its trained network loaded.

    The scene described by the fingerprint is validated (sizes included) before it is built,
    and the checkpoint (checksum, finite values, network shapes) before it is loaded; every
    failure is a CheckpointError naming the file.
    """
    from pnd.learn.checkpoint import read_fingerprint
    from pnd.scenes.peristalsis import Preset, Scene

    path = os.path.join(os.fspath(out), CHECKPOINT)
    fp = read_fingerprint(path)
    try:
        d = dict(fp["preset"])
        d["hidden"] = tuple(d["hidden"])
        d.update(overrides)
        p = Preset(**d).validate()
        seed = int(fp["seed"])
    except (KeyError, TypeError, ValueError) as e:
        raise CheckpointError(f"checkpoint {path!r} has no usable scene description ({e})") from None
    state = load_checkpoint(path, expect_fingerprint=fp)
    scene = Scene(p, seed=seed)
    try:
        check_fits(scene.network.state_dict(), state["agent"]["q_net"], "the network (agent.q_net)", path)
        scene.network.load_state_dict(state["agent"]["q_net"])
    except (KeyError, TypeError, RuntimeError) as e:
        if isinstance(e, CheckpointError):
            raise
        raise CheckpointError(f"checkpoint {path!r}: the network does not fit the scene ({e})") from None
    return scene, state


def _check_finite_network(net) -> None:
    bad = [k for k, v in net.state_dict().items() if v.is_floating_point() and not bool(v.isfinite().all())]
    if bad:
        raise TrainingError(f"the network holds non-finite weights in {bad[:4]}; a greedy policy of NaN "
                            f"Q-values is not a result")


def wave_action(scene, k, hold):
    """The hand-written wave's action number ``k``: section ``k // hold`` (mod n), contracted alone."""
    s = (k // hold) % scene.preset.n_sections
    return s if scene.preset.action_space == "single" else (1 << s)


def stats(recs):
    """Mean, spread and per-episode values of a policy's episode records (the evaluation's entries)."""
    D = np.array([r["dimensionless_reward"] for r in recs])
    return {
        "dimensionless_reward_mean": float(D.mean()),
        "dimensionless_reward_std": float(D.std(ddof=1)) if D.size > 1 else 0.0,
        "displacement_m": float(np.mean([r["reward"] for r in recs])),
        "wave_speed_cm_s": float(np.mean([r["wave_speed_cm_s"] for r in recs])),
        "leaked_particles": int(max(r["leaked"] for r in recs)),
        "episodes": len(recs),
        "dimensionless_reward": [float(v) for v in D],
        "actions": [r["actions"] for r in recs],
    }


def evaluate_scene(scene, seeds: int = 3, holds=(1, 2, 3), greedy: bool = True, progress: bool = False) -> dict:
    """Evaluate the scene's current network (see the module docstring); returns the result dict.

    ``progress``: a tqdm bar over the ``seeds x (greedy + random + len(holds))`` episodes.
    """
    if seeds < 1:
        raise TrainingError(f"seeds must be >= 1, got {seeds!r}")
    if greedy:
        _check_finite_network(scene.network)
    rest = scene.rest
    out = {}
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=seeds * (int(greedy) + 1 + len(holds)), unit="ep", desc="evaluate", dynamic_ncols=True)

    def episode(policy, s):
        rec = run_episode(scene, policy, rest, noise=np.random.default_rng(s))[0]
        if bar is not None:
            bar.update(1)
        return rec

    if greedy:
        recs = [episode(lambda obs, q: int(np.argmax(q)), s) for s in range(seeds)]
        out["greedy"] = stats(recs)
    recs = []
    for s in range(seeds):
        rng = np.random.default_rng(10_000 + s)
        recs.append(episode(lambda obs, q, rng=rng: int(rng.integers(scene.n_actions)), s))
    out["random"] = stats(recs)
    by_hold = {}
    best = None
    for h in holds:
        recs = []
        for s in range(seeds):
            k = {"n": 0}

            def wave(obs, q, k=k, h=h):
                a = wave_action(scene, k["n"], h)
                k["n"] += 1
                return a

            recs.append(episode(wave, s))
        st = stats(recs)
        by_hold[str(h)] = st["dimensionless_reward_mean"]
        if best is None or st["dimensionless_reward_mean"] > best[1]["dimensionless_reward_mean"]:
            best = (h, st)
    if bar is not None:
        bar.close()
    out["wave"] = dict(best[1], hold=int(best[0]), dimensionless_reward_by_hold=by_hold)
    for name in ("greedy", "random"):
        if name in out:
            out[name]["ratio_to_wave"] = (out[name]["dimensionless_reward_mean"] / out["wave"]["dimensionless_reward_mean"]
                                          if out["wave"]["dimensionless_reward_mean"] != 0 else None)
    return out


def evaluate(out: str, seeds: int = 3, holds=(1, 2, 3), write: bool = True, progress: bool = False) -> dict:
    """Evaluate the run in directory ``out``; writes ``out/evaluation.json`` and ``out/evaluation.png``
    (the dimensionless reward of each policy: mean, standard deviation and every episode)."""
    scene, state = scene_from_checkpoint(out)
    res = evaluate_scene(scene, seeds=seeds, holds=holds, progress=progress)
    res = {"run": os.fspath(out), "preset": scene.preset.name, "episodes_trained": int(state["episode"]),
           "seeds": int(seeds), "actions_per_episode": scene.preset.actions, "dT": scene.preset.dT, **res}
    if write:
        path = os.path.join(os.fspath(out), "evaluation.json")
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(res, f, indent=2)
        os.replace(tmp, path)
        try:
            from pnd.viz.plots import bar_with_spread

            bar_with_spread({("wave (hold %d)" % res["wave"]["hold"] if k == "wave" else k): res[k]["dimensionless_reward"]
                             for k in ("greedy", "random", "wave")},
                            os.path.join(os.fspath(out), "evaluation.png"), ylabel="dimensionless reward D",
                            title=f"pnd peristalsis ({scene.preset.name}): {seeds} seeds, after {int(state['episode'])} episodes")
        except ImportError:  # matplotlib is an optional extra; the JSON is the result
            pass
    return res


__all__ = ["evaluate", "evaluate_scene", "scene_from_checkpoint", "stats", "wave_action"]
