"""Episode-collecting worker processes: each holds its own task, rebuilt from a picklable recipe.

A task that can be collected in parallel says how to rebuild itself:
``task.recipe()`` -> ``(callable, kwargs)``, both picklable, such that
``callable(**kwargs)`` builds an equal task (same scene, same network
shape) in a fresh interpreter.  The learner never ships the task itself
(a scene of 14,578 particles and its compiled graph), only the recipe once
per worker, the start state once, and per episode the network's weights
(a few tens of kB).

Workers are started as pnd's Gymnasium workers are (:mod:`pnd.envs.vector`):
``spawn`` (a fresh interpreter: no numba/OpenMP state copied by a fork),
one thread each (:data:`WORKER_ENV` in the child's environment, torch and
numba run-time thread counts 1), because several single-threaded scenes
side by side is what scales on a few cores.  Workers ignore SIGINT: a
Ctrl-C reaches the whole process group, and it is the learner that decides
what is written before everything stops (it then terminates the workers).

Messages (``Connection.send``, plain numpy and Python objects only: torch
tensors would travel as shared-memory handles whose lifetime the pipe does
not manage):

* learner -> worker ``("episode", k, weights, epsilon, seed)``;
* worker -> learner ``("ok", k, record, transitions)``, ``("error", k, pnd_error, text)``.
"""
from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import traceback

import numpy as np

from pnd.worker_threads import WORKER_ENV, limit_threads
from pnd.worker_threads import environ as _environ

POLL_S = 0.2
"""Seconds between liveness checks of a worker while the learner waits for its episode."""


def to_numpy(state_dict) -> dict:
    """A torch ``state_dict`` as numpy copies (bit for bit; safe to pickle through a pipe)."""
    return {k: v.detach().cpu().numpy().copy() for k, v in state_dict.items()}


def _serve(conn, recipe, start) -> None:
    """Worker loop: build the task from ``recipe``, then run episodes until ``close`` or EOF."""
    from pnd.learn.collect import collect_episode

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the learner stops us (see the module docstring)
    limit_threads()
    try:
        fn, kwargs = recipe
        task = fn(**kwargs)
    except BaseException as e:  # report instead of dying silently
        conn.send(("error", -1, False, f"{type(e).__name__}: {e}\n{traceback.format_exc()}"))
        conn.close()
        return
    conn.send(("ready", os.getpid()))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):  # the learner went away
            break
        if msg[0] != "episode":
            break
        _, k, weights, eps, seed = msg
        try:
            rec, trans = collect_episode(task, weights, eps, seed, k, start)
            conn.send(("ok", k, rec, trans))
        except BaseException as e:
            from pnd.errors import PndError

            try:
                conn.send(("error", k, isinstance(e, PndError),
                           f"{type(e).__name__}: {e}\n{traceback.format_exc()}"))
            except (BrokenPipeError, OSError):
                break
    conn.close()




class WorkerError(RuntimeError):
    """A worker could not start, failed an episode or died; ``episode`` is the episode concerned
    (-1: while building its task), ``pnd_error`` whether the worker's exception was a PndError."""

    def __init__(self, message: str, episode: int, pnd_error: bool = False):
        super().__init__(message)
        self.episode = episode
        self.pnd_error = pnd_error


class WorkerPool:
    """``n`` worker processes; episode ``k`` always goes to worker ``k % n``.

    Which worker runs an episode does not change its result (the start state
    is put back and the weights, epsilon and exploration seed are sent with
    it); the fixed assignment only makes the waits simple: a worker holds at
    most the episodes dispatched to it, in order.
    """

    def __init__(self, recipe, n: int, start: dict):
        ctx = mp.get_context("spawn")
        self.n = int(n)
        self.conns, self.procs = [], []
        with _environ(WORKER_ENV):
            for i in range(self.n):
                parent, child = ctx.Pipe()
                p = ctx.Process(target=_serve, args=(child, recipe, start), daemon=True, name=f"pnd-collect-{i}")
                p.start()
                child.close()  # our copy of the worker's end: a dead worker must read as EOF here
                self.conns.append(parent)
                self.procs.append(p)
        try:
            for i in range(self.n):
                msg = self._wait(i, -1)
                if msg[0] != "ready":
                    raise WorkerError(f"worker {i} could not build its task: {msg[3]}", -1)
        except BaseException:  # the workers already started must not outlive the refusal
            self.close(timeout=1.0)
            raise

    def dispatch(self, k: int, weights: dict, epsilon: float, seed: int) -> None:
        """Send episode ``k`` (``weights``: numpy ``state_dict``) to its worker."""
        i = k % self.n
        try:
            self.conns[i].send(("episode", int(k), weights, float(epsilon), int(seed)))
        except (BrokenPipeError, OSError):
            raise WorkerError(self._death(i, k), k) from None

    def result(self, k: int) -> tuple[dict, list]:
        """``(record, transitions)`` of episode ``k`` (blocks); WorkerError if it failed or its worker died."""
        msg = self._wait(k % self.n, k)
        if msg[0] == "error":
            raise WorkerError(msg[3], k, bool(msg[2]))
        if msg[1] != k:  # pragma: no cover - a protocol bug, never timing
            raise WorkerError(f"worker {k % self.n} returned episode {msg[1]} when episode {k} was due", k)
        return msg[2], msg[3]

    def _wait(self, i: int, k: int):
        conn, proc = self.conns[i], self.procs[i]
        while True:
            try:
                if conn.poll(POLL_S):
                    return conn.recv()
            except (EOFError, OSError):
                raise WorkerError(self._death(i, k), k) from None
            if not proc.is_alive():
                raise WorkerError(self._death(i, k), k)

    def _death(self, i: int, k: int) -> str:
        p = self.procs[i]
        p.join(1.0)
        what = "while building its task" if k < 0 else f"while running episode {k}"
        if k < 0:  # the usual cause: spawn re-imports the main script, which starts a training again
            what += (" (its traceback is on stderr; a script that trains with workers must start the training "
                     "under `if __name__ == '__main__':`, since each worker imports the script again)")
        return f"worker {i} (pid {p.pid}) died {what} (exit code {p.exitcode})"

    def close(self, timeout: float = 5.0) -> None:
        """Stop the workers: close the pipes (a worker waiting for work exits), then terminate the rest
        (a worker in the middle of an episode is not waited for: the episode is not needed any more)."""
        for c in self.conns:
            with contextlib.suppress(Exception):
                c.close()
        for p in self.procs:
            with contextlib.suppress(Exception):
                p.join(0.0 if timeout <= 0 else min(timeout, 1.0))
                if p.is_alive():
                    p.terminate()
                    p.join(timeout)
        self.conns, self.procs = [], []


def exploration_rng(seed: int, k: int) -> np.random.Generator:
    """The Generator episode ``k`` explores with: seeded by ``(seed, k)`` only, never by timing.

    Spawn key ``(EXPLORE, k)`` keeps it apart from the agent's own
    ``default_rng(seed)`` (replay sampling): ``SeedSequence(seed)`` and
    ``SeedSequence([seed, k])`` would coincide for ``k = 0``.
    """
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(EXPLORE, int(k))))


EXPLORE = 0x65787031  # "exp1": the spawn-key domain of exploration streams


__all__ = ["EXPLORE", "WORKER_ENV", "WorkerError", "WorkerPool", "exploration_rng", "limit_threads", "to_numpy"]
