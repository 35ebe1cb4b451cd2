"""Several peristalsis environments stepped at once, one scene per worker process.

    from pnd.envs import PeristalsisVectorEnv
    envs = PeristalsisVectorEnv(2, preset="tiny")          # 2 worker processes (spawned)
    obs, infos = envs.reset(seed=0)                          # env i seeded with 0 + i
    obs, rewards, terminated, truncated, infos = envs.step([3, 7])
    envs.close()

A ``gymnasium.vector.VectorEnv`` (batched ``(num_envs, n_sections)`` float32
observations, ``MultiDiscrete`` actions) with **same-step autoreset**
(``metadata["autoreset_mode"] = AutoresetMode.SAME_STEP``): when a
sub-environment's episode ends, the worker resets it at once, ``obs[i]`` is
the first observation of the next episode, and ``infos["final_obs"][i]`` /
``infos["final_info"]`` hold the end of the finished one (masks
``infos["_final_obs"]``), exactly as gymnasium's vector envs do in that mode.

Every worker is a :class:`pnd.envs.PeristalsisEnv` with its own scene; the
physics is deterministic, so a worker gives bit for bit the transitions of a
serial env built and seeded the same way (tested).

Worker processes
----------------
Each worker runs with one thread (``NUMBA_NUM_THREADS=1``,
``OMP_NUM_THREADS=1``, torch intra-op threads 1): several single-threaded
scenes side by side is what scales; threads inside each would oversubscribe
the cores.  ``context`` chooses how they are started:

``"spawn"`` (default) / ``"forkserver"``
    every worker starts a fresh interpreter and compiles pnd's kernels for
    itself (~15-25 s of numba compilation per process, once).
``"warm"`` (Linux, macOS)
    one *zygote* process is spawned; it compiles the kernels once by
    building and stepping a throw-away scene of the same preset, then forks
    the workers, which inherit the compiled code and build their scenes in
    about the time of their ``settle``.  The zygote must use numba's
    ``workqueue`` threading layer (GNU OpenMP's state does not survive a
    fork), and pnd's serial loops pay that layer's per-call overhead:
    measured 4x slower steps on ``tiny``.  Use it for tests and short
    runs where start-up dominates; use ``"spawn"`` for training.

The parent process never runs a scene, so its own numba/torch state does
not matter.
"""
from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import sys
import traceback
import weakref

import numpy as np

import gymnasium as gym
from gymnasium import spaces

from pnd.errors import EnvError, WorkerError
from pnd.worker_threads import WORKER_ENV, limit_threads
from pnd.worker_threads import environ as _environ
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space


CONTEXTS = ("warm", "spawn", "forkserver")


# ------------------------------------------------------------------------------------------
# the worker side (shared with pnd.envs.ray_workers)
# ------------------------------------------------------------------------------------------


class EnvRunner:
    """One :class:`PeristalsisEnv` with same-step autoreset: the object a worker process or a Ray actor holds."""

    def __init__(self, env_kwargs: dict):
        from pnd.envs.peristalsis import PeristalsisEnv

        self.env = PeristalsisEnv(**env_kwargs)

    def reset(self, seed=None, options=None):
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        """``(obs, reward, terminated, truncated, info, final)``; ``final = (final_obs, final_info)``
        when the episode ended (the env is then already reset and ``obs, info`` are the reset's)."""
        obs, r, term, trunc, info = self.env.step(action)
        final = None
        if term or trunc:
            final = (obs, info)
            obs, info = self.env.reset()
        return obs, r, term, trunc, info, final

    def describe(self):
        return self.env.describe()

    def rollout(self, weights, n_episodes: int, epsilon: float = 0.1, seed: int = 0):
        """Run ``n_episodes`` whole episodes with an epsilon-greedy policy on the scene's graph network
        after loading ``weights`` into it (a ``state_dict`` as numpy arrays or tensors; None: keep).

        Returns ``{"obs", "action", "reward", "next_obs", "terminated", "truncated"}`` (numpy arrays,
        one row per transition, in order) and ``"episodes"`` (the last ``info`` of every episode).
        Each episode starts with ``reset(seed=seed + k)`` (k = 0, 1, ...); the env is reset again at the end.
        """
        import torch

        net = self.env.network
        if weights is not None:
            net.load_state_dict({k: torch.as_tensor(np.asarray(v)) for k, v in weights.items()})
        rng = np.random.default_rng(seed)
        n_act = int(self.env.action_space.n)
        cols = {k: [] for k in ("obs", "action", "reward", "next_obs", "terminated", "truncated")}
        episodes = []
        for k in range(int(n_episodes)):
            obs, _ = self.env.reset(seed=int(seed) + k)
            while True:
                if rng.random() < epsilon:
                    a = int(rng.integers(n_act))
                else:
                    with torch.no_grad():
                        q = net(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0))[0]
                    a = int(torch.argmax(q))
                nxt, r, term, trunc, info = self.env.step(a)
                for key, v in zip(cols, (obs, a, r, nxt, term, trunc)):
                    cols[key].append(v)
                obs = nxt
                if term or trunc:
                    episodes.append(info)
                    break
        self.env.reset()
        out = {"obs": np.asarray(cols["obs"], np.float32).reshape(-1, self.env.observation_space.shape[0]),
               "action": np.asarray(cols["action"], np.int64), "reward": np.asarray(cols["reward"], np.float64),
               "next_obs": np.asarray(cols["next_obs"], np.float32).reshape(-1, self.env.observation_space.shape[0]),
               "terminated": np.asarray(cols["terminated"], bool), "truncated": np.asarray(cols["truncated"], bool),
               "episodes": episodes}
        return out

    def close(self):
        self.env.close()
        return True


def _serve(conn, env_kwargs):
    """Worker loop: build the runner, then answer ``(command, payload)`` messages until ``close``."""
    try:
        runner = EnvRunner(env_kwargs)
    except BaseException as e:  # report the failure instead of dying silently
        conn.send(("error", f"{type(e).__name__}: {e}\n{traceback.format_exc()}"))
        conn.close()
        return
    conn.send(("ok", os.getpid()))
    while True:
        try:
            cmd, payload = conn.recv()
        except (EOFError, OSError, KeyboardInterrupt):  # the parent went away
            break
        try:
            if cmd == "step":
                out = runner.step(payload)
            elif cmd == "reset":
                out = runner.reset(*payload)
            elif cmd == "describe":
                out = runner.describe()
            elif cmd == "rollout":
                out = runner.rollout(*payload)
            elif cmd == "close":
                runner.close()
                conn.send(("ok", True))
                break
            else:
                raise ValueError(f"unknown worker command {cmd!r}")
            conn.send(("ok", out))
        except BaseException as e:
            try:
                conn.send(("error", f"{type(e).__name__}: {e}\n{traceback.format_exc()}"))
            except (BrokenPipeError, OSError):
                break
    conn.close()


def _spawned_worker(conn, env_kwargs):
    limit_threads()
    _serve(conn, env_kwargs)


def _zygote(conns, env_kwargs_list, warm_kwargs):
    """Compile pnd's kernels once (a throw-away scene), then fork one worker per connection."""
    limit_threads()
    if warm_kwargs is not None:
        try:
            r = EnvRunner(warm_kwargs)
            r.reset(seed=0)
            r.step(0)
            r.close()
            del r
        except BaseException:  # the workers will report the real error
            pass
    pids = []
    for conn, kw in zip(conns, env_kwargs_list):
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # worker
            code = 0
            try:
                for other in conns:
                    if other is not conn:
                        other.close()
                _serve(conn, kw)
            except BaseException:
                code = 1
            finally:
                os._exit(code)
        pids.append(pid)
    for conn in conns:
        conn.close()
    for pid in pids:
        with contextlib.suppress(ChildProcessError):
            os.waitpid(pid, 0)




def _shutdown(conns, procs, timeout=10.0):
    for c in conns:
        with contextlib.suppress(Exception):
            c.send(("close", None))
    for c in conns:
        with contextlib.suppress(Exception):
            if c.poll(timeout):
                c.recv()
        with contextlib.suppress(Exception):
            c.close()
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(timeout)
            if p.is_alive():
                p.terminate()
                p.join(1.0)


# ------------------------------------------------------------------------------------------
# the batched front end (shared with pnd.envs.ray_workers)
# ------------------------------------------------------------------------------------------
def env_kwargs_for(preset, env_kwargs=None, **overrides) -> dict:
    kw = dict(env_kwargs or {})
    kw.update(overrides)
    kw["preset"] = preset
    return kw


def per_env_kwargs(owner: str, num_envs, preset, env_kwargs=None, env_kwargs_list=None, **overrides) -> tuple:
    """``(base, [kwargs per env])`` for a vector env named ``owner``: checks ``num_envs`` and the length of
    ``env_kwargs_list``, merges each entry over the preset's keyword arguments, drops ``render_mode``."""
    if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
        raise ValueError(f"{owner}: num_envs must be a positive integer, got {num_envs!r}")
    base = env_kwargs_for(preset, env_kwargs, **overrides)
    if env_kwargs_list is not None and len(env_kwargs_list) != num_envs:
        raise ValueError(f"{owner}: env_kwargs_list has {len(env_kwargs_list)} entries for {num_envs} envs")
    kws = [dict(base, **(env_kwargs_list[i] if env_kwargs_list else {})) for i in range(num_envs)]
    for kw in kws:
        kw.pop("render_mode", None)
    return base, kws


class BatchedEnv(VectorEnv):
    """Batching, seeding and same-step autoreset over ``num_envs`` runners (subclasses move the messages)."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def _setup_spaces(self, num_envs, env_kwargs):
        from pnd.scenes.peristalsis import get_preset

        skip = {"preset", "scene_seed", "render_mode", "reward", "penalty", "noise", "leak_limit", "render_size", "scene"}
        p = get_preset(env_kwargs["preset"], **{k: v for k, v in env_kwargs.items() if k not in skip})
        self.preset = p
        self.num_envs = int(num_envs)
        self.single_observation_space = spaces.Box(0.0, 1.0, shape=(p.n_sections,), dtype=np.float32)
        self.single_action_space = spaces.Discrete(p.n_actions)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self.metadata = dict(self.metadata, autoreset_mode=AutoresetMode.SAME_STEP)

    # transport: call method on every runner with per-runner args, return the results in order
    def _call_all(self, method, args):  # pragma: no cover - abstract
        raise NotImplementedError

    def _seeds(self, seed):
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"{type(self).__name__}.reset: {len(seeds)} seeds for {self.num_envs} environments")
        return [None if s is None else int(s) for s in seeds]

    def reset(self, *, seed=None, options=None):
        self._check_open()
        seeds = self._seeds(seed)
        res = self._call_all("reset", [(s, options) for s in seeds])
        infos = {}
        for i, (_, info) in enumerate(res):
            infos = self._add_info(infos, info, i)
        return np.stack([o for o, _ in res]).astype(np.float32), infos

    def _check_actions(self, actions) -> list:
        """The batch as ints, every entry checked before any worker steps (a bad one would leave the others
        a step ahead: the envs would fall out of step with each other)."""
        name = type(self).__name__
        try:
            acts = np.asarray(actions)
        except (TypeError, ValueError) as e:
            raise EnvError(f"{name}.step: actions must be {self.num_envs} integers, got {actions!r}: {e}") from None
        if acts.dtype.kind not in "iuf" or acts.size != self.num_envs or acts.ndim > 1:
            raise EnvError(f"{name}.step: actions must be {self.num_envs} integers (one per environment), "
                           f"got shape {acts.shape} dtype {acts.dtype}")
        acts = acts.reshape(-1)
        n = int(self.single_action_space.n)
        bad = np.flatnonzero(~(np.isfinite(acts) & (np.mod(acts, 1) == 0) & (acts >= 0) & (acts < n)))
        if bad.size:
            i = int(bad[0])
            raise EnvError(f"{name}.step: action {acts[i].item()!r} of environment {i} is not an integer in [0, {n}); "
                           f"no environment was stepped")
        return [int(a) for a in acts]

    def step(self, actions):
        self._check_open()
        res = self._call_all("step", self._check_actions(actions))
        obs = np.stack([r[0] for r in res]).astype(np.float32)
        rew = np.array([r[1] for r in res], dtype=np.float64)
        term = np.array([r[2] for r in res], dtype=np.bool_)
        trunc = np.array([r[3] for r in res], dtype=np.bool_)
        infos = {}
        for i, r in enumerate(res):
            if r[5] is not None:
                infos = self._add_info(infos, {"final_obs": r[5][0], "final_info": r[5][1]}, i)
            infos = self._add_info(infos, r[4], i)
        return obs, rew, term, trunc, infos

    def collect(self, weights, n_episodes: int, epsilon: float = 0.1, seed: int = 0) -> dict:
        """Rollouts on every worker at once: ``n_episodes`` whole episodes in all, split over the workers
        (worker i runs ``ceil`` or ``floor`` of ``n_episodes / num_envs``, seeds ``seed + 1000 i + k``)
        with an epsilon-greedy policy on the scene network loaded with ``weights`` (the learner's
        ``q_net.state_dict()``).  Returns the transitions of all workers concatenated (worker order)
        as in :meth:`EnvRunner.rollout`, plus ``"worker"`` (which worker made each transition).
        The workers' envs are reset afterwards: call :meth:`reset` before stepping again."""
        self._check_open()
        if weights is not None:
            weights = {k: (v.detach().cpu().numpy() if hasattr(v, "detach") else np.asarray(v)) for k, v in weights.items()}
        n = int(n_episodes)
        counts = [n // self.num_envs + (1 if i < n % self.num_envs else 0) for i in range(self.num_envs)]
        res = self._call_all("rollout", [(weights, c, float(epsilon), int(seed) + 1000 * i) for i, c in enumerate(counts)])
        out = {k: np.concatenate([r[k] for r in res]) for k in ("obs", "action", "reward", "next_obs", "terminated", "truncated")}
        out["worker"] = np.concatenate([np.full(len(r["action"]), i, np.int64) for i, r in enumerate(res)])
        out["episodes"] = [e for r in res for e in r["episodes"]]
        return out

    def describe(self) -> list:
        """Every worker's :meth:`PeristalsisEnv.describe`."""
        self._check_open()
        return self._call_all("describe", [None] * self.num_envs)

    def _check_open(self):
        if self.closed:
            raise gym.error.ClosedEnvironmentError(f"{type(self).__name__}: the environment is closed")


class PeristalsisVectorEnv(BatchedEnv):
    """``num_envs`` :class:`PeristalsisEnv` in worker processes (see the module docstring).

    Parameters
    ----------
    num_envs : int
        Worker processes (one scene each).
    preset : str
        Scene preset (default ``"laptop"``).
    context : "spawn" (default), "forkserver" or "warm"
        How workers start (module docstring); ``"warm"``: fast start, slower steps; needs ``os.fork``.
    env_kwargs : dict, optional
        Keyword arguments of every :class:`PeristalsisEnv` (``reward``, ``noise``, ``penalty``...).
    env_kwargs_list : list of dict, optional
        Per-worker keyword arguments, merged over ``env_kwargs`` (e.g. different ``scene_seed``).
    timeout : float
        Seconds to wait for a worker to build its scene.
    **overrides
        Preset parameters (``actions``, ``settle``, ...), as for :class:`PeristalsisEnv`.
    """

    def __init__(self, num_envs: int, preset="laptop", context: str | None = None, env_kwargs: dict | None = None,
                 env_kwargs_list: list[dict] | None = None, timeout: float = 600.0, **overrides) -> None:
        base, kws = per_env_kwargs("PeristalsisVectorEnv", num_envs, preset, env_kwargs, env_kwargs_list, **overrides)
        if context is None:
            context = "spawn"
        if context not in CONTEXTS:
            raise ValueError(f"PeristalsisVectorEnv: context must be one of {CONTEXTS}, got {context!r}")
        if context == "warm" and not hasattr(os, "fork"):
            raise ValueError("PeristalsisVectorEnv: context='warm' needs os.fork; use context='spawn'")
        for kw in kws:
            if "scene" in kw:
                raise ValueError("PeristalsisVectorEnv: workers build their own scenes; do not pass scene=")
        self._setup_spaces(num_envs, base)
        self.context = context
        self.closed = False
        self._dead = set()
        self._conns, self._procs, self.pids = [], [], []
        spawn = mp.get_context("spawn" if context == "warm" else context)
        pairs = [spawn.Pipe(duplex=True) for _ in range(num_envs)]
        parents = [a for a, _ in pairs]
        children = [b for _, b in pairs]
        with _environ(WORKER_ENV if context != "warm" else dict(WORKER_ENV, NUMBA_THREADING_LAYER="workqueue")):
            if context == "warm":
                warm = dict(kws[0], settle=0.0, actions=1)
                procs = [spawn.Process(target=_zygote, args=(children, kws, warm), daemon=True, name="pnd-env-zygote")]
            else:
                procs = [spawn.Process(target=_spawned_worker, args=(c, kw), daemon=True, name=f"pnd-env-{i}")
                         for i, (c, kw) in enumerate(zip(children, kws))]
            for p in procs:
                p.start()
        for c in children:
            c.close()
        self._conns, self._procs = parents, procs
        self._finalizer = weakref.finalize(self, _shutdown, parents, procs)
        try:
            self.pids = [self._recv(i, timeout, "build its scene") for i in range(num_envs)]
        except BaseException:
            self.close()
            raise

    def _who(self, i) -> str:
        pid = self.pids[i] if i < len(self.pids) else None
        return f"worker {i}" + (f" (pid {pid})" if pid is not None else "")

    def _died(self, i, what) -> WorkerError:
        self._dead.add(i)
        p = self._procs[i] if (self.context != "warm" and i < len(self._procs)) else None
        code = p.exitcode if p is not None else None
        how = f", exit code {code}" if code is not None else ""
        return WorkerError(f"PeristalsisVectorEnv: {self._who(i)} died{how} (before it could {what}); "
                           f"close() this vector env and build a new one")

    def _recv(self, i, timeout=None, what="answer"):
        c = self._conns[i]
        try:
            if timeout is not None and not c.poll(timeout):
                raise WorkerError(f"PeristalsisVectorEnv: {self._who(i)} did not {what} within {timeout:g} s")
            status, out = c.recv()
        except (EOFError, OSError):
            raise self._died(i, what) from None
        if status != "ok":
            raise WorkerError(f"PeristalsisVectorEnv: {self._who(i)} failed: {out}")
        return out

    def _call_all(self, method, args):
        sent, first_error = [], None
        for i, (c, a) in enumerate(zip(self._conns, args)):
            if i in self._dead:
                first_error = first_error or self._died(i, method)
                sent.append(False)
                continue
            try:
                c.send((method, a))
                sent.append(True)
            except (BrokenPipeError, EOFError, OSError):
                first_error = first_error or self._died(i, method)
                sent.append(False)
        results = []
        for i in range(self.num_envs):  # drain every answer so the pipes stay in step
            if not sent[i]:
                results.append(None)
                continue
            try:
                results.append(self._recv(i, what=method))
            except WorkerError as e:
                first_error = first_error or e
                results.append(None)
        if first_error is not None:
            raise first_error
        return results

    def close_extras(self, **kwargs):
        self._finalizer()


def benchmark(num_envs: int, preset="tiny", episodes_per_env: int = 2, context=None, **overrides) -> dict:
    """Episodes per hour of ``num_envs`` worker processes stepping random actions (start-up not counted).

    ``num_envs=0`` measures one in-process :class:`PeristalsisEnv` (no worker, no pipes)."""
    import time

    rng = np.random.default_rng(0)
    t_start = time.perf_counter()
    if num_envs == 0:
        from pnd.envs.peristalsis import PeristalsisEnv

        limit_threads()
        env = PeristalsisEnv(preset, **overrides)
        startup = time.perf_counter() - t_start
        steps = env.max_steps * episodes_per_env
        env.reset(seed=0)
        t0 = time.perf_counter()
        for _ in range(steps):
            _, _, te, tr, _ = env.step(int(rng.integers(env.action_space.n)))
            if te or tr:
                env.reset()
        wall = time.perf_counter() - t0
        env.close()
        n, per = 1, env.max_steps
    else:
        envs = PeristalsisVectorEnv(num_envs, preset=preset, context=context, **overrides)
        startup = time.perf_counter() - t_start
        per = envs.preset.actions
        steps = per * episodes_per_env
        envs.reset(seed=0)
        t0 = time.perf_counter()
        for _ in range(steps):
            envs.step(rng.integers(envs.single_action_space.n, size=num_envs))
        wall = time.perf_counter() - t0
        envs.close()
        n = num_envs
    eps = n * episodes_per_env
    return {"preset": str(preset), "processes": int(num_envs), "episodes": eps, "actions_per_episode": int(per),
            "wall_s": wall, "startup_s": startup, "episodes_per_hour": eps / wall * 3600.0,
            "s_per_action": wall / steps}


def make_vector_env(num_envs: int, preset="laptop", **kwargs) -> PeristalsisVectorEnv:
    """``PeristalsisVectorEnv(num_envs, preset, **kwargs)``."""
    return PeristalsisVectorEnv(num_envs, preset=preset, **kwargs)


__all__ = ["PeristalsisVectorEnv", "make_vector_env", "benchmark", "BatchedEnv", "EnvRunner", "limit_threads", "WORKER_ENV",
           "CONTEXTS"]
