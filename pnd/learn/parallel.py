"""Several worker processes collect episodes for one learner, in an order fixed by the seed.

With ``TrainOptions.workers = N > 1`` the trainer (:class:`pnd.learn.trainer.DQNTrainer`)
takes its episodes from a :class:`ParallelCollection` instead of running them itself:

* **policy lag N.**  Episode ``k`` runs with the network weights the learner
  had after learning episode ``k - N`` (episodes ``0 .. N-1``: the initial
  weights), i.e. ``W[max(0, k - N + 1)]`` where ``W[m]`` are the weights
  after ``m`` learnt episodes; its exploration probability is the
  schedule's for episode ``k``, its draws come from the Generator of
  ``(seed, k)`` (:func:`pnd.learn.workers.exploration_rng`);
* **learning in index order.**  The learner waits for episode ``e`` (never
  for "whichever finishes first"), feeds its transitions to the agent one
  ``observe`` (+ ``updates_per_step - 1`` gradient steps) per action, as the
  in-process trainer does, ends the episode, and only then dispatches
  episode ``e + N`` with the weights it now has.  Meanwhile episodes
  ``e + 1 .. e + N - 1`` are being collected: the learner's gradient steps
  overlap the physics, and nothing in the result depends on timing;
* **checkpoints.**  After ``n`` learnt episodes the episodes in flight are
  ``n .. n + N - 1``; they need ``W[max(0, n - N + 1)] .. W[n]``, which the
  checkpoint holds (``state["parallel"]``), so a resumed run dispatches
  them again and continues bit for bit.

The run therefore depends on ``N`` (it is part of the checkpoint's
fingerprint) but not on the machine's speed.  Tasks whose episodes start
where the previous one ended (``continues``) cannot be collected ahead and
are refused (:func:`check_parallel`).
"""
from __future__ import annotations

import numpy as np

from pnd.learn.workers import WorkerError, WorkerPool, to_numpy


def check_parallel(task, workers: int) -> None:
    """TrainingError unless ``task`` can be collected by ``workers`` > 1 processes (before anything runs)."""
    from pnd.learn.trainer import TrainingError

    if getattr(task, "continues", False):
        raise TrainingError(f"workers = {workers}: the episodes of task {task.name!r} start where the previous one "
                            f"ended (reset='continue'), so they cannot be collected ahead in parallel; use "
                            f"workers = 1 or reset='rest'")
    if not callable(getattr(task, "recipe", None)):
        raise TrainingError(f"workers = {workers}: task {getattr(task, 'name', task)!r} has no recipe() saying how a "
                            f"worker process rebuilds it (pnd.learn.workers); use workers = 1")


def lag_index(k: int, workers: int) -> int:
    """Learnt episodes whose weights episode ``k`` runs with: ``max(0, k - workers + 1)``."""
    return max(0, int(k) - int(workers) + 1)


def lag_state(lag: dict, workers: int) -> dict:
    """The checkpoint entry of the weight window ``{learnt: numpy state_dict}`` (tensors, plain keys)."""
    import torch

    return {"workers": int(workers),
            "weights": [{"learnt": int(m), "q_net": {k: torch.from_numpy(np.array(v)) for k, v in sd.items()}}
                        for m, sd in sorted(lag.items())]}


def lag_from_state(st, workers: int, learnt: int) -> dict:
    """The weight window of a checkpoint's ``parallel`` entry, checked to cover the episodes in flight."""
    from pnd.learn.checkpoint import CheckpointError

    if not isinstance(st, dict) or int(st.get("workers", -1)) != int(workers):
        raise CheckpointError(f"checkpoint holds no weights of the episodes in flight for workers = {workers}")
    lag = {int(w["learnt"]): {k: v.numpy().copy() for k, v in w["q_net"].items()} for w in st["weights"]}
    need = set(range(lag_index(learnt, workers), learnt + 1))
    if not need <= set(lag):
        raise CheckpointError(f"checkpoint lacks the weights after {sorted(need - set(lag))} learnt episodes "
                              f"that its episodes in flight run with")
    return lag


class ParallelCollection:
    """The episode source of a trainer with ``workers`` > 1 (see the module docstring).

    ``trainer``: the :class:`pnd.learn.trainer.DQNTrainer` (its agent learns, its ``_lag`` window
    is kept here); ``target``: the episodes the run goes to (nothing is dispatched beyond).
    """

    def __init__(self, trainer, target: int):
        self.tr = trainer
        self.N = int(trainer.opt.workers)
        self.seed = int(trainer.opt.seed)
        self.target = int(target)
        n = len(trainer.rows)
        if trainer._lag is None:  # a fresh run: every first episode uses the initial weights
            trainer._lag = {n: to_numpy(trainer.agent.q_net.state_dict())}
        try:
            self.pool = WorkerPool(trainer.task.recipe(), self.N, trainer.start_state)
        except WorkerError as exc:
            from pnd.learn.trainer import TrainingError

            raise TrainingError(f"workers = {self.N}: {str(exc).splitlines()[0]}") from None
        for j in range(n, min(n + self.N, self.target)):
            self._dispatch(j)

    def _dispatch(self, j: int) -> None:
        from pnd.learn.trainer import TrainingError

        ag = self.tr.agent
        try:
            self.pool.dispatch(j, self.tr._lag[lag_index(j, self.N)], ag.schedule.value(j), self.seed)
        except WorkerError as exc:
            raise TrainingError(f"episode {j}: {exc}") from None

    def episode(self, e: int) -> tuple[dict, dict]:
        """Wait for episode ``e``, learn its transitions; ``(record, start state)`` as a task's episode returns."""
        from pnd.learn.trainer import TrainingError

        try:
            rec, transitions = self.pool.result(e)
        except WorkerError as exc:
            first = str(exc).splitlines()[0]
            if exc.pnd_error:  # a physics guard: reported as the in-process trainer reports it
                raise TrainingError(f"episode {e}: {first.split(': ', 1)[-1]}") from None
            raise TrainingError(f"episode {e}: {first}" + (f"\n{exc}" if "\n" in str(exc) else "")) from None
        losses, maes = [], []
        for obs, a, r, nxt in transitions:
            m = self.tr._learn(obs, a, r, nxt)
            if m:
                losses.append(m["loss"])
                maes.append(m["mae"])
        rec = dict(rec)
        # the worker took no gradient step: the record's means are the learner's, as in-process
        if "loss" in rec:
            rec["loss"] = float(np.mean(losses)) if losses else float("nan")
        if "mae" in rec:
            rec["mae"] = float(np.mean(maes)) if maes else float("nan")
        return rec, self.tr.start_state

    def learnt(self, e: int) -> None:
        """Episode ``e`` is learnt (``end_episode`` done): keep its weights, dispatch episode ``e + N``."""
        n = e + 1
        lag = self.tr._lag
        lag[n] = to_numpy(self.tr.agent.q_net.state_dict())
        for m in [m for m in lag if m < lag_index(n, self.N)]:
            del lag[m]
        if e + self.N < self.target:
            self._dispatch(e + self.N)

    def close(self) -> None:
        self.pool.close()


__all__ = ["ParallelCollection", "check_parallel", "lag_from_state", "lag_index", "lag_state"]
