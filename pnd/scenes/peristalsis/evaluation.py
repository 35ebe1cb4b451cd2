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

import functools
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


def _jobs(seeds: int, holds, greedy: bool) -> list[tuple[str, int, int]]:
    """The evaluation's episodes in their fixed order: ``(policy, seed, hold)`` (hold 0: no wave)."""
    jobs = [("greedy", s, 0) for s in range(seeds)] if greedy else []
    jobs += [("random", s, 0) for s in range(seeds)]
    jobs += [("wave", s, int(h)) for h in holds for s in range(seeds)]
    return jobs


def _run_job(scene, job) -> dict:
    """One evaluation episode ``job = (policy, seed, hold)`` on ``scene`` from its rest state."""
    name, s, h = job
    if name == "greedy":
        def policy(obs, q):
            return int(np.argmax(q))
    elif name == "random":
        rng = np.random.default_rng(10_000 + s)

        def policy(obs, q):
            return int(rng.integers(scene.n_actions))
    else:
        k = {"n": 0}

        def policy(obs, q):
            a = wave_action(scene, k["n"], h)
            k["n"] += 1
            return a
    return run_episode(scene, policy, scene.rest, noise=np.random.default_rng(s))[0]


@functools.lru_cache(maxsize=1)
def _worker_scene(out: str):
    """The scene of the run in ``out``, built once per evaluation worker process (one thread: the worker's)."""
    from pnd.worker_threads import limit_threads

    limit_threads()
    return scene_from_checkpoint(out)[0]


def _worker_job(out: str, job) -> dict:
    return _run_job(_worker_scene(out), job)


def _run_parallel(out: str, jobs, workers: int, bar) -> list[dict]:
    """The records of ``jobs`` run by ``workers`` single-threaded processes, each with the scene of the run
    in ``out``; in job order, whichever process finishes first (each episode depends only on its job)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from pnd.worker_threads import WORKER_ENV, environ

    with environ(WORKER_ENV), ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
        futures = [pool.submit(_worker_job, os.fspath(out), j) for j in jobs]
        recs = []
        for f in futures:
            recs.append(f.result())
            if bar is not None:
                bar.update(1)
    return recs


def _assemble(jobs, recs, holds) -> dict:
    out = {}
    for name in ("greedy", "random"):
        mine = [r for j, r in zip(jobs, recs) if j[0] == name]
        if mine:
            out[name] = stats(mine)
    by_hold = {}
    best = None
    for h in holds:
        st = stats([r for j, r in zip(jobs, recs) if j[0] == "wave" and j[2] == int(h)])
        by_hold[str(h)] = st["dimensionless_reward_mean"]
        if best is None or st["dimensionless_reward_mean"] > best[1]["dimensionless_reward_mean"]:
            best = (h, st)
    out["wave"] = dict(best[1], hold=int(best[0]), dimensionless_reward_by_hold=by_hold)
    for name in ("greedy", "random"):
        if name in out:
            out[name]["ratio_to_wave"] = (out[name]["dimensionless_reward_mean"] / out["wave"]["dimensionless_reward_mean"]
                                          if out["wave"]["dimensionless_reward_mean"] != 0 else None)
    return out


def _check_request(seeds, holds, workers) -> None:
    if isinstance(seeds, bool) or not isinstance(seeds, (int, np.integer)) or seeds < 1:
        raise TrainingError(f"seeds must be a positive integer, got {seeds!r}")
    if not holds or any(int(h) < 1 for h in holds):
        raise TrainingError(f"holds must be positive integers, got {holds!r}")
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise TrainingError(f"workers must be a positive integer, got {workers!r}")


def evaluate_scene(scene, seeds: int = 3, holds=(1, 2, 3), greedy: bool = True, progress: bool = False) -> dict:
    """Evaluate the scene's current network (see the module docstring); returns the result dict.

    ``progress``: a tqdm bar over the ``seeds x (greedy + random + len(holds))`` episodes.
    """
    _check_request(seeds, holds, 1)
    if greedy:
        _check_finite_network(scene.network)
    jobs = _jobs(seeds, holds, greedy)
    bar = _bar(len(jobs)) if progress else None
    recs = []
    for j in jobs:
        recs.append(_run_job(scene, j))
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return _assemble(jobs, recs, holds)


def _bar(total: int):
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="ep", desc="evaluate", dynamic_ncols=True)


def evaluate(out: str, seeds: int = 3, holds=(1, 2, 3), write: bool = True, progress: bool = False,
             workers: int = 1) -> dict:
    """Evaluate the run in directory ``out``; writes ``out/evaluation.json`` and ``out/evaluation.png``
    (the dimensionless reward of each policy: mean, standard deviation and every episode).

    ``workers``: processes running the ``seeds x (2 + len(holds))`` episodes side by side (one thread
    each, every one with its own copy of the scene); the result does not depend on it, since every
    episode starts from the rest state with its own seed.  A ``paper`` episode takes minutes, so on
    two cores ``workers=2`` halves the evaluation's wall time."""
    _check_request(seeds, holds, workers)
    scene, state = scene_from_checkpoint(out)
    if workers == 1:
        res = evaluate_scene(scene, seeds=seeds, holds=holds, progress=progress)
    else:
        _check_finite_network(scene.network)
        jobs = _jobs(seeds, holds, True)
        bar = _bar(len(jobs)) if progress else None
        try:
            res = _assemble(jobs, _run_parallel(out, jobs, int(workers), bar), holds)
        finally:
            if bar is not None:
                bar.close()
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
