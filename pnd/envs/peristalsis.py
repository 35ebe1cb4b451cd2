"""A Gymnasium environment for the peristalsis flagship (``pnd/Peristalsis-v0``).

    import gymnasium as gym
    import pnd.envs                                   # registers pnd/Peristalsis-v0
    env = gym.make("pnd/Peristalsis-v0", preset="tiny")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

One environment holds one :class:`pnd.scenes.peristalsis.Scene` (built once,
in ``__init__``; ``reset`` puts its rest state back, it does not rebuild).

Spaces
------
* observation: ``Box(0, 1, (n_sections,), float32)`` -- which sections are
  contracting now (the per-section gate, 0/1): the paper's network input.
* action: ``Discrete(n_sections)`` -- "contract section i" (the paper's
  Table 1, ``action_space="single"``), or ``Discrete(2**n_sections)`` with the
  scene's ``action_space="multi"`` (bit i of the action = section i).

One step = one action = ``ticks_per_action`` physics ticks (``dT`` of
simulated time; 1 s in the paper, 0.5 s in ``tiny``), exactly as
:func:`pnd.scenes.peristalsis.training.run_episode` runs it: the same
:class:`pnd.learn.control.NeuronController` sets the action's gates at the
neuron tick that opens the step.

Reward
------
``reward="agent"`` (default): the trainer's reward
:func:`pnd.scenes.peristalsis.reward.agent_reward`, i.e. the displacement
``dx`` (m) of the fluid's centre of mass during the action times
``V_fluid / (L V_section)`` -- the volume transported forward, in units of
one section's volume.  It is a positive constant times the paper's ``dx``
(same optimal policy) but of order one, which value-based agents need.
``reward="dx"``: ``dx`` itself, in metres (~1e-4 per action).  ``info``
always carries ``dx``.

Episode end
-----------
* ``truncated=True`` after ``preset.actions`` steps (fixed episode length;
  not a terminal state -- bootstrap through it);
* ``terminated=True`` when the physics fails: a pnd guard fires
  (``sim.events`` / ``sim.stopped``; the env switches the scene's guards to
  ``on_failure="event"``), a :class:`pnd.RunError` is raised during the
  step (e.g. :class:`pnd.errors.NeighbourError`: NaN or inf positions in the
  neighbour search), adaptive sub-stepping is refused, the centre of mass is
  not finite, or (optional) more than ``leak_limit`` fluid particles have
  left the tube.  The step's reward is then ``penalty`` and
  ``info["guard_event"]`` says why; ``reset`` restores a clean state.
* a bad action or option raises :class:`pnd.errors.EnvError` before anything runs.
* ``step`` after the end of an episode (or before the first ``reset``)
  raises :class:`gymnasium.error.ResetNeeded`.

``info`` (every step): ``dx`` (m), ``displacement`` (m, episode so far),
``transported_volume`` (m^3, m^2 in 2D), ``contractions`` (sections switched
on by this action), ``dimensionless_reward`` (the paper's Fig. 3 quantity
for the episode so far: volume transported / volume swept), ``leaked``
(fluid particles outside the membrane now), ``leaked_max`` (episode),
``swept_measured`` (m^3, episode), ``step`` (actions taken), ``tick``,
``guard_event`` ("" when none).
"""
from __future__ import annotations

import numpy as np

import gymnasium as gym
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from pnd.errors import EnvError

REWARDS = ("agent", "dx")


class PeristalsisEnv(gym.Env):
    """The peristalsis tube as a Gymnasium environment (see the module docstring).

    Parameters
    ----------
    preset : str or Preset
        Scene preset (``"laptop"`` default, ``"tiny"``, ``"paper"``).
    scene_seed : int
        Seed of the scene's network weights (torch); only matters to agents
        that train the scene's own graph network (``scene.network``).
    render_mode : None or "rgb_array"
        ``"rgb_array"``: :meth:`render` returns an ``(h, w, 3)`` uint8 picture
        (pyvista, off screen; :func:`pnd.viz.scene_image` coloured by gate).
    reward : "agent" or "dx"
        Reward scale (see the module docstring).
    penalty : float
        Reward of a step that ends the episode by a physics failure.
    noise : float
        Std (m/s) of a random velocity added to every fluid particle at
        ``reset`` (drawn from the env's ``np_random``, so ``reset(seed=s)``
        picks a start state); 0 (default): every episode starts from the
        same rest state and the physics is fully deterministic.
    leak_limit : int or None
        Terminate when more than this many fluid particles are outside the
        membrane; None (default) only reports the count.
    render_size : (int, int)
        Picture size (width, height) in pixels.
    scene : Scene, optional
        An already built scene to wrap (then ``preset`` and ``overrides`` are
        ignored).
    **overrides
        Preset parameters (``actions`` = episode length, ``settle``, ``dT``,
        ``action_space="multi"``, ...), passed to
        :func:`pnd.scenes.peristalsis.build`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, preset="laptop", scene_seed: int = 0, render_mode: str | None = None, reward: str = "agent",
                 penalty: float = -1.0, noise: float = 0.0, leak_limit: int | None = None,
                 render_size: tuple[int, int] = (640, 360), scene=None, **overrides) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise EnvError(f"PeristalsisEnv: render_mode must be None or one of {self.metadata['render_modes']}, "
                             f"got {render_mode!r}")
        if reward not in REWARDS:
            raise EnvError(f"PeristalsisEnv: reward must be one of {REWARDS}, got {reward!r}")
        if not (np.isfinite(noise) and noise >= 0):
            raise EnvError(f"PeristalsisEnv: noise must be a finite speed >= 0 (m/s), got {noise!r}")
        if scene is None:
            from pnd.scenes import peristalsis

            scene = peristalsis.build(preset, seed=scene_seed, **overrides)
        self.scene = scene
        p = scene.preset
        self.preset = p
        self.render_mode = render_mode
        self.reward_mode = reward
        self.penalty = float(penalty)
        self.noise = float(noise)
        self.leak_limit = None if leak_limit is None else int(leak_limit)
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.metadata = dict(self.metadata, render_fps=max(1, int(round(1.0 / p.dT))))
        self.observation_space = spaces.Box(0.0, 1.0, shape=(p.n_sections,), dtype=np.float32)
        self.action_space = spaces.Discrete(scene.n_actions)
        self.max_steps = int(p.actions)
        sim = scene.sim
        if getattr(sim, "guards", None) is not None:
            sim.guards.on_failure = "event"  # a failed guard ends the run with an event, not an exception
        from pnd.scenes.peristalsis.training import controller

        self._control = controller(scene, name="gym-action").install()
        self._start = scene.rest
        self._end_state = None
        self._needs_reset = True
        self._closed = False
        self._ep = None

    # -- internals -------------------------------------------------------------------
    def _obs(self):
        return np.asarray(self.scene.gates(), dtype=np.float32)

    def _info(self, dx=0.0, contractions=0, event=""):
        from pnd.scenes.peristalsis import reward as R

        ep = self._ep
        S = ep["onsets"] * self.scene.stroke_volume
        return {
            "dx": float(dx),
            "displacement": float(ep["total_dx"]),
            "transported_volume": float(R.transported_volume(dx, self.scene.fluid_volume, self.preset.length)),
            "contractions": int(contractions),
            "dimensionless_reward": R.dimensionless_reward(ep["total_dx"], self.scene.fluid_volume, self.preset.length, S),
            "leaked": int(ep["leaked"]),
            "leaked_max": int(ep["leaked_max"]),
            "swept_measured": float(ep["swept"]),
            "step": int(ep["steps"]),
            "tick": int(self.scene.sim.tick),
            "guard_event": event,
        }

    def _check_action(self, action) -> int:
        """``action`` as an int, or EnvError (before anything runs)."""
        if isinstance(action, np.ndarray):
            if action.size != 1:
                raise EnvError(f"PeristalsisEnv.step: action must be one integer, got an array of shape {action.shape}")
            action = action.reshape(()).item()
        ok = (isinstance(action, (int, np.integer, float, np.floating)) and not isinstance(action, (bool, np.bool_))
              and np.isfinite(action) and int(action) == action and self.action_space.contains(int(action)))
        if not ok:
            raise EnvError(f"PeristalsisEnv.step: action must be an integer in [0, {self.action_space.n}), got {action!r}")
        return int(action)

    def _check_open(self, what):
        if self._closed:
            raise gym.error.ClosedEnvironmentError(f"PeristalsisEnv.{what}: the environment is closed")

    # -- gymnasium API ---------------------------------------------------------------
    # -- the task protocol (pnd.learn.task.Task): pnd's generic DQN trainer takes the env itself --------
    @property
    def task(self):
        """The env's scene as the generic trainer's task (:class:`pnd.scenes.peristalsis.training.PeristalsisTask`):
        ``DQNTrainer(env, options)`` trains the same network, episode for episode, as on that task."""
        if getattr(self, "_task", None) is None:
            from pnd.scenes.peristalsis.training import PeristalsisTask

            self._task = PeristalsisTask(self.scene)
        return self._task

    name = property(lambda self: self.task.name)
    title = property(lambda self: self.task.title)
    n_actions = property(lambda self: self.task.n_actions)
    obs_dim = property(lambda self: self.task.obs_dim)
    rest = property(lambda self: self.task.rest)
    continues = property(lambda self: self.task.continues)
    columns = property(lambda self: self.task.columns)
    score = property(lambda self: self.task.score)
    score_label = property(lambda self: self.task.score_label)

    def fingerprint(self) -> dict:
        return self.task.fingerprint()

    def episode(self, policy, start, learn=None):
        """One training episode of the trainer's kind (a whole episode, not a Gymnasium step)."""
        return self.task.episode(policy, start, learn)

    def progress(self, rec) -> str:
        return self.task.progress(rec)

    def summary(self, rows) -> dict:
        return self.task.summary(rows)

    def augment(self, obs, action, next_obs):
        return self.task.augment(obs, action, next_obs)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Start an episode.  ``options``: ``{"start": "rest" | "continue", "noise": m/s}``.

        ``start="rest"`` (or the preset's ``reset="rest"``): from the rest state
        recorded at build time; ``"continue"``: from where the last episode
        ended (rest after a failed one or before any)."""
        super().reset(seed=seed)
        self._check_open("reset")
        options = dict(options or {})
        unknown = sorted(set(options) - {"start", "noise"})
        if unknown:
            raise EnvError(f"PeristalsisEnv.reset: unknown option(s) {unknown}; known: ['noise', 'start']")
        start = options.get("start", self.preset.reset)
        if start not in ("rest", "continue"):
            raise EnvError(f"PeristalsisEnv.reset: start must be 'rest' or 'continue', got {start!r}")
        noise = float(options.get("noise", self.noise))
        scene = self.scene
        state = self._end_state if (start == "continue" and self._end_state is not None) else self._start
        scene.restore(state)
        if noise > 0 and scene.fluid is not None:
            scene.fluid["v"][...] += noise * self.np_random.standard_normal(scene.fluid["v"].shape)
            scene.sim.refresh()
        scene.sim.stopped = False
        self._control.pending = None
        x = scene.com()
        self._ep = {"x_start": x, "x": x, "total_dx": 0.0, "onsets": 0, "swept": 0.0, "steps": 0,
                    "leaked": scene.leaked(), "leaked_max": scene.leaked()}
        self._needs_reset = False
        return self._obs(), self._info()

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        self._check_open("step")
        if self._needs_reset:
            raise ResetNeeded("PeristalsisEnv.step: the episode is over (or never started); call reset() first")
        action = self._check_action(action)
        from pnd.errors import RunError, StabilityError
        from pnd.scenes.peristalsis import reward as R

        scene, sim, ep, p = self.scene, self.scene.sim, self._ep, self.preset
        v0 = scene.section_volumes()
        g0 = scene.gates()
        n_events = len(sim.events)
        event = ""
        self._control.pending = action
        try:
            sim.run(p.ticks_per_action)
        except (RunError, StabilityError, FloatingPointError) as e:
            # numerical failure (a guard in raise mode, non-finite positions in the neighbour search, adaptive
            # sub-stepping refused): the episode ends; reset() restores a clean state
            event = f"{type(e).__name__}: {str(e).splitlines()[0]}"
        self._control.pending = None
        if not event and (sim.stopped or len(sim.events) > n_events):
            ev = sim.events[-1] if sim.events else None
            event = ev.message if ev is not None else "the simulation stopped (guard event)"
        x1 = scene.com() if not event else float("nan")
        if not event and not np.isfinite(x1):
            event = "the fluid's centre of mass is not finite"
        ep["steps"] += 1
        if event:
            self._needs_reset = True
            self._end_state = None
            info = self._info(dx=0.0, contractions=0, event=event)
            obs = np.nan_to_num(self._obs(), nan=0.0, posinf=1.0, neginf=0.0).clip(0.0, 1.0).astype(np.float32)
            return obs, self.penalty, True, False, info
        dx = x1 - ep["x"]
        ep["x"] = x1
        ep["total_dx"] = x1 - ep["x_start"]
        g1 = scene.gates()
        onsets = R.contraction_onsets(g0, g1)
        ep["onsets"] += onsets
        ep["swept"] += R.swept_volume(v0, scene.section_volumes())
        leaked = scene.leaked()
        ep["leaked"] = leaked
        ep["leaked_max"] = max(ep["leaked_max"], leaked)
        if self.reward_mode == "agent":
            reward = R.agent_reward(dx, scene.fluid_volume, p.length, scene.section_volume)
        else:
            reward = float(dx)
        terminated = False
        if self.leak_limit is not None and leaked > self.leak_limit:
            terminated, reward = True, self.penalty
            event = f"{leaked} fluid particles leaked out of the tube (leak_limit {self.leak_limit})"
        truncated = (not terminated) and ep["steps"] >= self.max_steps
        info = self._info(dx=dx, contractions=onsets, event=event)
        if terminated or truncated:
            self._needs_reset = True
            self._end_state = None if terminated else scene.capture()
        return np.asarray(g1, dtype=np.float32), float(reward), terminated, truncated, info

    def render(self):
        self._check_open("render")
        if self.render_mode is None:
            return None
        try:
            from pnd.viz import scene_image
        except ImportError as e:  # pragma: no cover - pyvista missing
            raise gym.error.DependencyNotInstalled(f"render_mode='rgb_array' needs pnd's viz extra (pyvista): {e}") from None
        step = self._ep["steps"] if self._ep else 0
        title = f"{self.preset.name}: action {step}, t = {self.scene.sim.t:.3g} s"
        return scene_image(self.scene.sim, color_by="gate", size=self.render_size, title=title)

    def close(self):
        if self._closed:
            return
        self._closed = True
        try:
            self._control.remove()
        except Exception:
            pass

    # -- extras -------------------------------------------------------------------------
    @property
    def network(self):
        """The scene's graph network (torch module; what :class:`pnd.learn.DQNAgent` trains in place)."""
        return self.scene.network

    def describe(self) -> dict:
        """Scene description plus the env's settings (plain types)."""
        return {**self.scene.describe(), "reward": self.reward_mode, "penalty": self.penalty, "noise": self.noise,
                "leak_limit": self.leak_limit, "n_actions": int(self.action_space.n)}


__all__ = ["PeristalsisEnv", "REWARDS"]
