"""The paper's three videos of a training run: untrained, partly trained, trained.

``render_run("runs/tiny")`` rebuilds the run's scene (from its checkpoint),
loads the network snapshot of each stage into the graph and records one
greedy episode from the rest state as a movie:

* ``untrained``: the weights before the first episode (snapshot 0);
* ``partly``: the snapshot nearest to half of the episodes trained, or the one of episode ``partly``
  when given (a run that masters the task early shows "effective but not optimal" before half way);
* ``trained``: the last snapshot (the weights of the final checkpoint).

The particles are coloured by their speed (m/s), on one colour range
for the whole movie (the episode is run once without pictures to measure
it: 0 to the round number above the largest 99th percentile of the
frames' speeds), and the membrane particles of the section the network
contracts are highlighted, so the travelling wave (or its absence) is
visible; a bar below the tube gives the length scale.  Movies go to
``RUN/videos/<stage>.mp4`` (GIF when ffmpeg is missing), each written to a
temporary name first (:class:`pnd.viz.Movie`).
"""
from __future__ import annotations

import os

import numpy as np

STAGES = ("untrained", "partly", "trained")


def stage_snapshots(out: str, stages=STAGES, partly: int | None = None) -> dict[str, tuple[int, str]]:
    """``{stage: (episode, path)}`` chosen from the run's snapshots (see the module docstring).

    ``partly``: the episode (count of episodes trained) whose snapshot is the ``partly`` stage; it must be one the
    run saved (``None``: the one nearest to half of the episodes)."""
    from pnd.learn.trainer import TrainingError, list_snapshots

    snaps = list_snapshots(out)
    if not snaps:
        raise TrainingError(f"{os.fspath(out)!r} holds no network snapshots (snapshots/q_net_*.pt); "
                            f"train it with this version of pnd first")
    eps = np.array(list(snaps))
    pick = {}
    for s in stages:
        if s == "untrained":
            e = int(eps.min())
        elif s == "trained":
            e = int(eps.max())
        elif s == "partly" and partly is not None:
            if int(partly) not in snaps:
                raise TrainingError(f"{os.fspath(out)!r} holds no snapshot after {partly} episodes; it has "
                                    f"{', '.join(str(int(v)) for v in eps)}")
            e = int(partly)
        elif s == "partly":
            e = int(eps[np.argmin(np.abs(eps - eps.max() / 2))])
        else:
            raise TrainingError(f"unknown stage {s!r}; stages are {STAGES}")
        pick[s] = (e, snaps[e])
    return pick


def speed_range(scene, policy, actions: int, every: int) -> tuple[float, float]:
    """The colour range (m/s) of a movie of ``actions`` actions: the episode run without pictures.

    0 to the round number (1, 2 or 5 times a power of ten) above the largest
    99th percentile of the particle speeds over the frames (every ``every``
    ticks); the scene is back at its rest state afterwards.
    """
    from pnd.viz.scene import round_range, value_range

    from pnd.scenes.peristalsis.training import controller

    sim = scene.sim
    top = [0.0]
    agent = controller(scene, name="range-agent")
    agent.policy = policy

    def sample(_sim):
        r = value_range(sim, "speed", percentile=99.0)
        if r is not None:
            top[0] = max(top[0], r[1])

    scene.restore(scene.rest)
    agent.install()
    hooks = [sim.add_hook(sample, every=every, name="range")]
    try:
        for _ in range(actions):
            sim.run(scene.preset.ticks_per_action)
            if sim.stopped:
                break
    finally:
        agent.remove()
        for h in hooks:
            sim.remove_hook(h)
        scene.restore(scene.rest)
    return round_range(0.0, top[0])


def record_episode(scene, policy, path, actions=None, frames_per_action: int = 5, size=(960, 544), fps=None,
                   format=None, progress=None, clim=None) -> str:
    """Run ``actions`` actions of ``policy(obs, q) -> action`` from the rest state and write a movie.

    ``frames_per_action`` frames are rendered per neuron interval dT, so the
    movie plays ``fps / frames_per_action`` actions per second (default fps:
    2 actions per second).  ``clim``: the speed colour range (m/s) of every
    frame; default :func:`speed_range` of this episode.  Returns the movie's path.
    """
    from pnd.viz import Movie

    p = scene.preset
    sim = scene.sim
    n = int(actions or p.actions)
    every = max(1, p.ticks_per_action // int(frames_per_action))
    if clim is None:
        clim = speed_range(scene, policy, n, every)
    scene.restore(scene.rest)
    movie = Movie(path, every=every, fps=fps or 2 * frames_per_action, format=format, size=size, clim=clim,
                  color_by="speed", camera="xy" if p.dim == 2 else "iso", highlight_label="contracting")

    def frame(_sim):
        on = np.flatnonzero(scene.membrane["gate"] > 0.5)
        movie.render_kwargs["highlight"] = ("membrane", on) if on.size else None
        movie.render_kwargs["title"] = (f"{os.path.splitext(os.path.basename(path))[0]}   t = {sim.t:.2f} s   "
                                        f"contracting: section {', '.join(str(int(s)) for s in np.unique(scene.section[on])) or '-'}")
        movie.add_frame(sim)

    from pnd.scenes.peristalsis.training import controller

    agent = controller(scene, name="render-agent")
    agent.policy = policy
    agent.install()
    h_frame = sim.add_hook(frame, every=every, at="post_tick", name="render-frame")
    try:
        from pnd.io.base import ensure_writable_dir

        ensure_writable_dir(os.path.dirname(os.path.abspath(movie.path)))
        it = range(n)
        if progress:
            from tqdm.auto import tqdm

            it = tqdm(it, desc=progress, unit="action", leave=False)
        for _ in it:
            sim.run(p.ticks_per_action)
            if sim.stopped:
                raise RuntimeError("the physics stopped while recording")
        return movie.close()
    except BaseException:
        movie.abort()
        raise
    finally:
        agent.remove()
        sim.remove_hook(h_frame)


def render_run(out: str, stages=STAGES, actions=None, frames_per_action: int = 5, size=(960, 544), format=None,
               progress: bool = True, partly: int | None = None) -> dict[str, dict]:
    """Write ``out/videos/<stage>.<mp4|gif>`` for every stage; returns ``{stage: {episode, path}}``.
    ``partly``: the episode of the partly trained stage (:func:`stage_snapshots`)."""
    from pnd.scenes.peristalsis.evaluation import scene_from_checkpoint
    from pnd.learn.trainer import load_snapshot

    picks = stage_snapshots(out, stages, partly)
    scene, _ = scene_from_checkpoint(out)
    ext = "" if format is None else f".{format}"
    res = {}
    for stage, (ep, snap) in picks.items():
        scene.network.load_state_dict(load_snapshot(snap))
        path = os.path.join(os.fspath(out), "videos", f"{stage}{ext or '.mp4'}")
        fmt = format or "auto"
        written = record_episode(scene, lambda obs, q: int(np.argmax(q)), path, actions=actions,
                                 frames_per_action=frames_per_action, size=size, format=fmt,
                                 progress=f"{stage} (episode {ep})" if progress else None)
        res[stage] = {"episode": ep, "path": written}
    return res


__all__ = ["STAGES", "record_episode", "render_run", "speed_range", "stage_snapshots"]
