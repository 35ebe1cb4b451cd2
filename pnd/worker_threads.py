"""Single-threaded worker processes: the environment they start with and the run-time thread counts.

Several single-threaded scenes side by side is what scales on a few cores; threads inside each would
oversubscribe them.  Used by the Gymnasium vector env and Ray actors (:mod:`pnd.envs.vector`,
:mod:`pnd.envs.ray_workers`) and by the trainer's episode workers (:mod:`pnd.learn.workers`).
"""
from __future__ import annotations

import contextlib
import os

WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
"""Environment variables of every worker process (single-threaded scenes)."""


def limit_threads() -> None:
    """One intra-op thread for torch and numba in this process (call before any scene runs).

    Only the run-time thread counts are set: changing ``NUMBA_NUM_THREADS`` in ``os.environ`` after numba
    has started its threads makes numba's next compilation fail, so worker processes get
    :data:`WORKER_ENV` when they are started instead."""
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover
        pass
    try:
        import numba

        numba.set_num_threads(1)
    except (ImportError, ValueError):  # pragma: no cover
        pass


@contextlib.contextmanager
def environ(extra: dict):
    """``os.environ`` updated with ``extra`` inside the block (what a started child process inherits),
    restored after it."""
    old = {k: os.environ.get(k) for k in extra}
    os.environ.update(extra)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
