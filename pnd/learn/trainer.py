"""Deep Q-learning of a pnd scene whose network is part of the graph: the generic training loop.

The trainer knows nothing of any particular scene.  It trains a *task*
(:class:`pnd.learn.task.Task`): an object that holds the graph's network
(``task.network``, the torch module the scheduler runs at every neuron tick),
its number of actions and observation size, a start state, and runs one
episode under a policy (``task.episode(policy, start, learn)``).  Inside an
episode the task's :class:`pnd.learn.control.NeuronController` asks the
policy for an action at every neuron tick, with the Q-values the forward
pass just left in the graph; after the physics of the action the task calls
``learn(obs, action, reward, next_obs)``, which stores the transition and
takes a gradient step on the *same* parameters the graph runs (no copies).

Episodes start from ``task.rest`` or, for a task with ``continues = True``,
from where the previous one ended; the start state is put back by the task
at the start of every episode, so a resumed run repeats an uninterrupted one
bit for bit.

With ``options.workers = N > 1`` the episodes are collected by N worker
processes, each with its own task rebuilt from ``task.recipe()``
(:mod:`pnd.learn.parallel`): episode ``k`` runs with the weights learnt
after episode ``k - N``, the learner learns the episodes in index order
while the next N - 1 run, and the checkpoint holds the weights those need;
the run depends on N (fingerprint ``workers``) and the seed, never on timing.

Outputs in ``out``: ``episodes.csv`` (the task's ``columns``),
``summary.json``, ``checkpoint.pt`` (atomic, every ``checkpoint_every``
episodes and at the end), ``training.png`` (:func:`pnd.viz.plots.training_curve`
of the task's ``score``), and ``snapshots/q_net_EEEEEE.pt``: the network's
weights before training (episode 0) and at every checkpoint.

The run directory is locked for the life of a training and checked before
it is used (:mod:`pnd.learn.rundir`).  The state at the end of the last
finished episode is kept in memory; SIGINT, SIGTERM or an error stopping the
training writes it as the checkpoint before the trainer returns, so a
stopped run always resumes from its last finished episode.  The network and
the optimiser state are checked finite after every episode (and the loss
after every gradient step, :class:`pnd.learn.dqn.DQNAgent`): a blown-up
network stops the training with an error and is never written.
"""
from __future__ import annotations

from pnd.errors import PndError

import csv
import json
import os
import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from pnd.learn.checkpoint import CheckpointError, load_checkpoint, read_fingerprint, save_checkpoint
from pnd.learn.checkpoint import check_fits
from pnd.learn.config import DQNConfig
from pnd.learn.rundir import RunDir, RunDirError, open_run_dir

CHECKPOINT = "checkpoint.pt"
SNAPSHOTS = "snapshots"
FORMAT_VERSION = 1


def snapshot_path(out: str, episode: int) -> str:
    """Path of the network snapshot taken after ``episode`` episodes."""
    return os.path.join(os.fspath(out), SNAPSHOTS, f"q_net_{int(episode):06d}.pt")


def list_snapshots(out: str) -> dict[int, str]:
    """``{episode: path}`` of the network snapshots of the run in ``out`` (may be empty)."""
    d = os.path.join(os.fspath(out), SNAPSHOTS)
    if not os.path.isdir(d):
        return {}
    res = {}
    for f in os.listdir(d):
        if f.startswith("q_net_") and f.endswith(".pt") and f[6:-3].isdigit():
            res[int(f[6:-3])] = os.path.join(d, f)
    return dict(sorted(res.items()))


def load_snapshot(path: str) -> dict:
    """The network state dict stored in a snapshot (``weights_only`` loading; CheckpointError if bad)."""
    st = load_checkpoint(path)
    if "q_net" not in st:
        raise CheckpointError(f"{path!r} is not a network snapshot (no 'q_net')")
    return st["q_net"]


class TrainingError(PndError, RuntimeError):
    """Training cannot start or continue (bad output directory, incompatible checkpoint, blown-up physics)."""


class TrainingInterrupted(TrainingError):
    """SIGINT or SIGTERM stopped a training; ``signum`` is the signal, ``episodes`` the episodes the
    checkpoint holds (the message says where it is)."""

    def __init__(self, message: str, signum: int, episodes: int):
        super().__init__(message)
        self.signum = signum
        self.episodes = episodes


@contextmanager
def _signals_raise():
    """SIGINT and SIGTERM raise KeyboardInterrupt (``.signum`` set) while the block runs; the
    previous handlers are put back after it.  Outside the main thread signals cannot be caught
    and nothing is changed."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        e = KeyboardInterrupt()
        e.signum = signum
        raise e

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextmanager
def _signals_ignored():
    """SIGINT and SIGTERM wait while the block runs (the final checkpoint is not cut short)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


# ------------------------------------------------------------------------------------------
# trainer
# ------------------------------------------------------------------------------------------
@dataclass
class TrainOptions:
    """How long to train and where (any scene).

    episodes: total episodes to reach; seed: seeds the network's initial
    weights (torch) and the agent's numpy Generator; checkpoint_every:
    episodes between checkpoints; out: output directory; progress: tqdm bar;
    updates_per_step: gradient steps per action; symmetry: train on the
    task's ``augment`` transitions too; workers: processes collecting
    episodes (1: in the trainer's own process, as always; N > 1: policy lag
    N, :mod:`pnd.learn.parallel`; the run depends on N, not on timing).
    """

    episodes: int = 300
    seed: int = 0
    checkpoint_every: int = 50
    out: str = "runs/run"
    progress: bool = True
    updates_per_step: int = 1
    symmetry: bool = False
    workers: int = 1


def check_options(options) -> None:
    """TrainingError unless episodes, updates_per_step and checkpoint_every are positive integers."""
    if isinstance(options.episodes, bool) or not isinstance(options.episodes, (int, np.integer)) \
            or options.episodes < 1:
        raise TrainingError(f"episodes must be a positive integer, got {options.episodes!r}")
    if options.updates_per_step < 1:
        raise TrainingError(f"updates_per_step must be >= 1, got {options.updates_per_step!r}")
    if options.checkpoint_every < 1:
        raise TrainingError(f"checkpoint_every must be >= 1, got {options.checkpoint_every!r}")
    w = getattr(options, "workers", 1)
    if isinstance(w, bool) or not isinstance(w, (int, np.integer)) or w < 1:
        raise TrainingError(f"workers must be a positive integer, got {w!r}")


def _plain(v):
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    if isinstance(v, list):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v



class DQNTrainer:
    """Trains a task's graph network with :class:`pnd.learn.DQNAgent` (see the module docstring).

    ``task``: a :class:`pnd.learn.task.Task`; ``options``: :class:`TrainOptions` (or any object
    with its attributes); ``dqn``: the agent's configuration (its seed is set to ``options.seed``).
    """

    def __init__(self, task, options, dqn: DQNConfig | None = None):
        import torch

        from pnd.learn.dqn import DQNAgent
        from pnd.learn.torch_setup import set_torch_threads

        check_options(options)
        self.workers = int(getattr(options, "workers", 1))
        if self.workers > 1:
            from pnd.learn.parallel import check_parallel

            check_parallel(task, self.workers)  # before the agent or any worker exists
        self.opt = options
        self.task = task
        set_torch_threads(1)  # networks of tens of neurons: one intra-op thread is fastest (pnd.learn.torch_setup)
        dqn = dqn if dqn is not None else DQNConfig()
        self.dqn = dqn if dqn.seed == int(options.seed) else dqn.replace(seed=int(options.seed))
        torch.manual_seed(int(options.seed))
        augment = getattr(task, "augment", None) if options.symmetry else None
        self.agent = DQNAgent(task.network, task.n_actions, self.dqn, obs_dim=task.obs_dim, augment=augment)
        self.start_state = task.rest
        self.rows: list[dict] = []
        self.out = os.fspath(options.out)
        self.wall_s = 0.0
        self._good = None  # (episodes, agent state, start state, wall_s, lag) at the end of the last finished episode
        self._lag: dict | None = None  # workers > 1: {learnt episodes: numpy weights} the episodes in flight need

    # -- identity ----------------------------------------------------------------------
    def fingerprint(self) -> dict:
        """What must agree for a checkpoint to be resumed: the task's own, DQN config, seed, network."""
        net = [[int(m.in_features), int(m.out_features)] for m in self.agent.q_net.modules()
               if m.__class__.__name__ == "Linear"]
        fp = {"format": FORMAT_VERSION, **_plain(self.task.fingerprint()), "dqn": _plain(self.dqn.to_dict()),
              "seed": int(self.opt.seed), "network": net, "n_actions": int(self.task.n_actions),
              "updates_per_step": int(self.opt.updates_per_step), "symmetry": bool(self.opt.symmetry)}
        if self.workers > 1:  # absent for 1: checkpoints of in-process runs are as they always were
            fp["workers"] = self.workers
        return fp

    # -- policy and learning -----------------------------------------------------------
    def _policy(self, obs, q):
        """Epsilon-greedy on the graph's Q-values, drawing from the agent's Generator exactly
        as :meth:`DQNAgent.act` does (one uniform, plus one integer when exploring)."""
        ag = self.agent
        if ag.rng.random() < ag.epsilon:
            return int(ag.rng.integers(ag.n_actions))
        return int(np.argmax(q))

    def _learn(self, obs, action, reward, next_obs):
        ag = self.agent
        m = ag.observe(obs, action, reward, next_obs, done=False)
        if m is not None and ag.replay is not None:
            for _ in range(self.opt.updates_per_step - 1):
                m = ag.train_step()
        return m

    # -- persistence --------------------------------------------------------------------
    def state_dict(self) -> dict:
        return self._state_of(self._keep())

    def _keep(self):
        """The training state now, in a form that later episodes do not change (rows are only appended)."""
        # the window's arrays are never changed once stored (new ones replace them): a shallow copy keeps it
        lag = None if self._lag is None else dict(self._lag)
        return len(self.rows), self.agent.state_dict(), self.start_state, float(self.wall_s), lag

    def _state_of(self, kept) -> dict:
        import torch

        n, agent, start, wall, lag = kept
        scene_state = {k: (torch.from_numpy(np.array(v)) if isinstance(v, np.ndarray) else v) for k, v in start.items()}
        st = {"agent": agent, "episode": n, "rows": _plain(self.rows[:n]), "scene_state": scene_state,
              "wall_s": wall}
        if self.workers > 1:
            from pnd.learn.parallel import lag_state, lag_index
            from pnd.learn.workers import to_numpy

            # before the first episode the window is the initial weights (not yet made by the collection)
            win = lag if lag is not None else {n: to_numpy(agent["q_net"])}
            st["parallel"] = lag_state({m: w for m, w in win.items() if m >= lag_index(n, self.workers)},
                                       self.workers)
        return st

    def load_state_dict(self, st: dict) -> None:
        self.agent.load_state_dict(st["agent"])
        self.rows = [dict(r) for r in st["rows"]]
        if int(st["episode"]) != len(self.rows) or self.agent.episode != len(self.rows):
            raise CheckpointError("checkpoint is inconsistent: episode counter and history disagree")
        self.start_state = {k: (v.numpy().copy() if hasattr(v, "numpy") else v) for k, v in st["scene_state"].items()}
        self.wall_s = float(st.get("wall_s", 0.0))
        if self.workers > 1:
            from pnd.learn.parallel import lag_from_state

            self._lag = lag_from_state(st.get("parallel"), self.workers, len(self.rows))

    def checkpoint_path(self) -> str:
        return os.path.join(self.out, CHECKPOINT)

    def save(self, kept=None) -> None:
        """Write the checkpoint and a network snapshot of ``kept`` (default: the state now)."""
        kept = kept if kept is not None else self._keep()
        save_checkpoint(self.checkpoint_path(), self._state_of(kept), self.fingerprint())
        self.save_snapshot(kept)

    def save_snapshot(self, kept=None) -> None:
        """Write the network's weights after ``len(rows)`` episodes (atomic, a few tens of kB)."""
        e, q_net = (kept[0], kept[1]["q_net"]) if kept is not None else (len(self.rows), self.agent.q_net.state_dict())
        save_checkpoint(snapshot_path(self.out, e), {"q_net": q_net},
                        {"snapshot": FORMAT_VERSION, "episode": e, "seed": int(self.opt.seed)})

    def resume(self) -> int:
        """Load ``out/checkpoint.pt`` (CheckpointError if missing, corrupt or of another configuration)."""
        path = self.checkpoint_path()
        saved = int(read_fingerprint(path).get("workers", 1))
        if saved != self.workers:
            raise CheckpointError(f"checkpoint {path!r} was written by a run with workers = {saved}, this run has "
                                  f"workers = {self.workers}: the episodes depend on the worker count (policy lag, "
                                  f"pnd.learn.parallel); resume with workers = {saved} (--workers {saved})")
        st = load_checkpoint(path, expect_fingerprint=_plain(self.fingerprint()))
        try:
            # a fingerprint that matches does not prove the tensors do (an edited or foreign file)
            check_fits(self.agent.q_net.state_dict(), st["agent"]["q_net"], "the network (agent.q_net)", path)
            if self.agent.target_net is not None:
                check_fits(self.agent.target_net.state_dict(), st["agent"]["target_net"],
                           "the target network (agent.target_net)", path)
            check_fits(self.task.rest, st["scene_state"], "the scene state (scene_state)", path)
            self.load_state_dict(st)
        except (KeyError, TypeError, ValueError, RuntimeError) as e:
            if isinstance(e, CheckpointError):
                raise
            raise CheckpointError(f"checkpoint {path!r} does not fit this run: {type(e).__name__}: {e}") from None
        return len(self.rows)

    def _check_finite(self, episode: int) -> None:
        """TrainingError unless the network, the target network and Adam's moments are all finite."""
        import torch

        ag = self.agent
        named = [(f"q_net {k}", v) for k, v in ag.q_net.state_dict().items()]
        if ag.target_net is not None:
            named += [(f"target_net {k}", v) for k, v in ag.target_net.state_dict().items()]
        for i, st in ag.optimizer.state_dict()["state"].items():
            named += [(f"Adam {k} of parameter {i}", v) for k, v in st.items() if isinstance(v, torch.Tensor)]
        bad = [k for k, v in named if v.is_floating_point() and not bool(torch.isfinite(v).all())]
        if bad:
            raise TrainingError(f"episode {episode}: non-finite values after gradient step {ag.grad_steps} in "
                                f"{', '.join(bad[:4])}{' ...' if len(bad) > 4 else ''}; the training diverged "
                                f"(lr = {self.dqn.lr:g}: try a smaller --lr)")

    def _save_kept(self) -> str:
        """Write the state of the last finished episode; a sentence saying what was written."""
        n = self._good[0]
        try:
            with _signals_ignored():
                self.save(self._good)
                self._write_csv(self.rows[:n])
        except Exception as exc:  # the original error is what the caller reports
            return f"writing the checkpoint of episode {n} failed ({type(exc).__name__}: {exc})"
        return f"{self.checkpoint_path()} holds the {n} finished episode{'s' if n != 1 else ''}"

    # -- the loop ---------------------------------------------------------------------
    def train(self, resume: bool = False, force: bool = False, run_dir: RunDir | None = None) -> dict:
        """Train up to ``options.episodes`` episodes; returns the summary (also in ``summary.json``).

        ``resume``: continue the run in ``out`` from its checkpoint.  ``force``: write into a
        non-empty directory that holds no pnd run.  ``run_dir``: the directory already locked by
        :func:`pnd.learn.rundir.open_run_dir` (the command line locks it before building the
        task); without it it is opened and locked here.  SIGINT/SIGTERM stop the training with
        :class:`TrainingInterrupted` once the last finished episode is written as the checkpoint.
        """
        own = run_dir is None
        if own:
            try:
                run_dir = open_run_dir(self.out, resume=resume, force=force)
            except RunDirError as e:
                raise TrainingError(str(e)) from None
        elif not run_dir.locked or not os.path.samefile(run_dir.out, self.out):
            raise TrainingError(f"run_dir {run_dir.out!r} is not the locked directory of this training ({self.out!r})")
        try:
            return self._train(resume)
        finally:
            if own:
                run_dir.release()

    def _train(self, resume: bool) -> dict:
        self._good = None
        try:
            with _signals_raise():
                if resume:
                    self.resume()
                self._good = self._keep()
                self._loop()
                return self._finish()
        except (KeyboardInterrupt, SystemError) as exc:
            # a signal that lands while numba unpickles a kernel from disk comes out as a SystemError
            # caused by the handler's KeyboardInterrupt (seen once in CI): the same interruption
            cause = exc
            while cause is not None and not isinstance(cause, KeyboardInterrupt):
                cause = cause.__cause__ or cause.__context__
            if cause is None:
                raise
            exc = cause
            signum = getattr(exc, "signum", signal.SIGINT)
            name = signal.Signals(signum).name
            if self._good is None:
                raise TrainingInterrupted(f"{name}: stopped before the first episode; nothing was written "
                                          f"(the checkpoint, if any, is as it was)", signum, 0) from None
            n = self._good[0]
            raise TrainingInterrupted(f"{name}: stopped; {self._save_kept()}; continue with --resume", signum,
                                      n) from None
        except TrainingError as exc:
            if self._good is None:
                raise
            raise TrainingError(f"{exc}; {self._save_kept()}") from None

    def _finish(self) -> dict:
        summary = self.summary()
        with open(os.path.join(self.out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=2)
        try:
            self.plot(os.path.join(self.out, "training.png"))
        except Exception as exc:  # plotting must never lose a training run
            summary["plot_error"] = str(exc)
        return summary

    def _loop(self) -> None:
        target = int(self.opt.episodes)
        bar = None
        if self.opt.progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=target, initial=min(len(self.rows), target), unit="ep", desc=f"train {self.task.name}",
                       dynamic_ncols=True)
        self._write_csv()
        if not self.rows:
            self.save_snapshot()
        par, start_s = None, 0.0
        try:
            if self.workers > 1 and len(self.rows) < target:
                from pnd.learn.parallel import ParallelCollection

                t0 = time.perf_counter()
                par = ParallelCollection(self, target)  # starts the workers (counted in the first episode's time)
                start_s = time.perf_counter() - t0
            while len(self.rows) < target:
                e = len(self.rows)
                eps = self.agent.epsilon
                t0 = time.perf_counter()
                if par is not None:
                    rec, end = par.episode(e)  # waits for episode e, learns its transitions
                else:
                    try:
                        rec, end = self.task.episode(self._policy, self.start_state, self._learn)
                    except Exception as exc:
                        from pnd.errors import PndError

                        if isinstance(exc, (PndError, TrainingError)):
                            raise TrainingError(f"episode {e}: {str(exc).splitlines()[0]}") from None
                        raise
                self._check_finite(e)
                dt = time.perf_counter() - t0
                if par is not None and start_s:
                    dt, start_s = dt + start_s, 0.0
                self.wall_s += dt
                self.agent.end_episode()
                if par is not None:
                    par.learnt(e)  # the weights after episode e go to episode e + workers
                if getattr(self.task, "continues", False):
                    self.start_state = end
                row = {"episode": e, "epsilon": eps, **{k: rec[k] for k in self.task.columns if k in rec}, "wall_s": dt}
                self.rows.append(_plain(row))
                self._append_csv(row)
                self._good = self._keep()
                if bar is not None:
                    bar.set_postfix_str(f"eps={eps:.2f} {self._progress(rec)}")
                    bar.update(1)
                if len(self.rows) % self.opt.checkpoint_every == 0 or len(self.rows) == target:
                    self.save(self._good)
        finally:
            if par is not None:
                par.close()
            if bar is not None:
                bar.close()
        if not self.rows or len(self.rows) % self.opt.checkpoint_every:
            self.save(self._good)

    def _progress(self, rec) -> str:
        show = getattr(self.task, "progress", None)
        return show(rec) if show is not None else f"{self.task.score}={rec[self.task.score]:+.3g}"

    def plot(self, path) -> str:
        """The score per episode, its moving average and epsilon (:func:`pnd.viz.plots.training_curve`)."""
        from pnd.viz.plots import training_curve

        k = self.task.score
        cols = {"episode": [r["episode"] for r in self.rows], k: [r[k] for r in self.rows],
                "epsilon": [r["epsilon"] for r in self.rows]}
        n = len(self.rows)
        return training_curve(cols, path, window=max(5, n // 20), reward=k, epsilon="epsilon", x="episode",
                              title=getattr(self.task, "title", f"pnd {self.task.name}"),
                              ylabel=getattr(self.task, "score_label", None))

    def summary(self) -> dict:
        """Episodes, wall time, the last tenth's and the best mean ``task.score``, the fingerprint, and the
        task's own entries (``task.summary(rows)``, when it has one)."""
        k = self.task.score
        D = np.array([r[k] for r in self.rows]) if self.rows else np.zeros(0)
        w = min(len(D), max(1, len(D) // 10))
        own = getattr(self.task, "summary", None)
        extra = _plain(own(self.rows)) if own is not None else {}
        return {
            **{kk: v for kk, v in extra.items() if kk in ("preset", "name")},
            "episodes": len(self.rows), "seed": int(self.opt.seed),
            **{kk: v for kk, v in extra.items() if kk not in ("preset", "name")},
            "dqn": _plain(self.dqn.to_dict()),
            "epsilon_final": float(self.agent.epsilon), "grad_steps": int(self.agent.grad_steps),
            "wall_s": float(self.wall_s), "s_per_episode": float(self.wall_s / max(1, len(self.rows))),
            f"{k}_last": float(D[-w:].mean()) if D.size else None,
            f"{k}_best": float(D.max()) if D.size else None,
            "fingerprint": self.fingerprint(),
        }

    # -- csv ----------------------------------------------------------------------------
    def _csv_path(self):
        return os.path.join(self.out, "episodes.csv")

    def _write_csv(self, rows=None):
        """(Re)write the CSV from the in-memory history (after a resume it matches the checkpoint)."""
        tmp = self._csv_path() + ".tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=self.task.columns, extrasaction="ignore")
            w.writeheader()
            for r in (self.rows if rows is None else rows):
                w.writerow(r)
        os.replace(tmp, self._csv_path())

    def _append_csv(self, row):
        with open(self._csv_path(), "a", newline="") as f:
            csv.DictWriter(f, fieldnames=self.task.columns, extrasaction="ignore").writerow(_plain(row))


def read_run_fingerprint(out: str) -> dict:
    """The fingerprint of the checkpoint in run directory ``out`` (CheckpointError if unreadable)."""
    return read_fingerprint(os.path.join(out, CHECKPOINT))


__all__ = ["DQNTrainer", "TrainOptions", "TrainingError", "TrainingInterrupted", "check_options", "list_snapshots",
           "load_snapshot", "snapshot_path", "read_run_fingerprint", "CHECKPOINT"]
