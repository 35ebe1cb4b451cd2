"""Deep Q-learning of the peristalsis tube: its episodes, and the generic trainer set up for it.

One episode is ``actions`` neuron ticks of the scene's ``Simulation``:

1. at every neuron tick the scheduler's forward pass leaves the Q-values in
   the output neurons (the motor duals' ``a``); the controller
   (:class:`pnd.learn.control.NeuronController`) reads them with the sensor
   input (which sections contract now), asks the policy for an action and
   sets the membrane gates;
2. the physics runs for ``dT``; the reward is the displacement of the fluid's
   centre of mass (scaled, see :mod:`pnd.scenes.peristalsis.reward`);
3. ``learn`` stores the transition and takes a gradient step on the *same*
   parameters the graph runs (``sim.network``: no copies).

Episodes start from the rest state (``reset="rest"``, default) or from where
the previous one ended (``"continue"``).  :class:`Trainer` is
:class:`pnd.learn.trainer.DQNTrainer` on a :class:`PeristalsisTask`; the
outputs and the safety of a run are described there.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pnd.learn.control import NeuronController
from pnd.learn.trainer import DQNTrainer, TrainingError
from pnd.learn.trainer import TrainOptions as _GenericOptions
from pnd.learn.trainer import check_options

CSV_COLUMNS = ("episode", "epsilon", "reward", "dimensionless_reward", "agent_return", "leaked", "contractions",
               "swept_measured", "wave_speed_cm_s", "max_density_deviation", "loss", "mae", "wall_s", "actions")


def wave_speed(actions, n_sections: int, section_length: float, dT: float, action_space: str = "single") -> float:
    """Mean speed (cm/s) at which the contraction moves along +x: the mean signed section step
    per action (steps folded into [-n/2, n/2)), times section length / dT.  For a multi-section
    action space the contracted sections' circular mean position is used."""
    if len(actions) < 2:
        return 0.0
    n = n_sections
    if action_space == "single":
        pos = np.asarray(actions, dtype=float)
    else:
        ang = []
        for a in actions:
            bits = np.flatnonzero((int(a) >> np.arange(n)) & 1)
            if bits.size == 0:
                ang.append(np.nan)
                continue
            z = np.exp(2j * np.pi * bits / n).mean()
            ang.append(np.angle(z) * n / (2 * np.pi) if abs(z) > 1e-9 else np.nan)
        pos = np.asarray(ang)
    d = np.diff(pos)
    d = d[np.isfinite(d)]
    if d.size == 0:
        return 0.0
    d = (d + n / 2) % n - n / 2
    return float(d.mean() * section_length / dT * 100.0)


def controller(scene, name: str = "agent") -> NeuronController:
    """The scene's neuron-tick controller: observes the gates, reads the Q-values, sets the gates."""
    return NeuronController(scene.sim, scene.gates, scene.q_values, scene.apply, name=name)


def run_episode(scene, policy, start_state, learn=None, noise=None):
    """Run one episode of ``scene.preset.actions`` actions from ``start_state``.

    ``policy(obs, q) -> action`` is called in the neuron hook with the
    sensor vector and the Q-values the graph just computed.  ``learn(obs,
    action, reward, next_obs)`` (optional) is called after every action with
    the agent reward.  ``noise`` (optional): a numpy Generator that adds a
    1 mm/s random velocity to the fluid at the start (evaluation seeds).
    Returns the episode's record (plain Python types) and the end state.
    """
    from pnd.scenes.peristalsis import reward as R

    p = scene.preset
    sim = scene.sim
    scene.restore(start_state)
    if noise is not None and scene.fluid is not None:
        scene.fluid["v"][...] += 1e-3 * noise.standard_normal(scene.fluid["v"].shape)
        sim.refresh()
    ctl = controller(scene)
    ctl.policy = policy
    ctl.install()
    K = p.ticks_per_action
    actions, rewards, dxs = [], [], []
    leaked, onsets, swept_meas = 0, 0, 0.0
    losses, maes = [], []
    x_start = scene.com()
    if sim.guards is not None:
        sim.guards.peak_density_deviation(reset=True)
    try:
        for _ in range(p.actions):
            x0 = scene.com()
            v0 = scene.section_volumes()
            g0 = scene.gates()
            sim.run(K)
            if sim.stopped:
                ev = sim.events[-1] if sim.events else None
                raise TrainingError(f"the physics stopped: {ev.message if ev else 'guard event'}")
            x1 = scene.com()
            dx = x1 - x0
            r = R.agent_reward(dx, scene.fluid_volume, p.length, scene.section_volume)
            nxt = scene.gates()
            onsets += R.contraction_onsets(g0, nxt)
            swept_meas += R.swept_volume(v0, scene.section_volumes())
            leaked = max(leaked, scene.leaked())
            actions.append(ctl.action)
            rewards.append(r)
            dxs.append(dx)
            if learn is not None:
                m = learn(ctl.obs, ctl.action, r, nxt)
                if m:
                    losses.append(m["loss"])
                    maes.append(m["mae"])
    finally:
        ctl.remove()
    total_dx = scene.com() - x_start
    S = onsets * scene.stroke_volume
    out = {
        "reward": float(total_dx),
        "dimensionless_reward": R.dimensionless_reward(total_dx, scene.fluid_volume, p.length, S),
        "agent_return": float(np.sum(rewards)),
        "leaked": int(leaked),
        "contractions": int(onsets),
        "swept_measured": float(swept_meas),
        "wave_speed_cm_s": wave_speed(actions, p.n_sections, p.section_length, p.dT, p.action_space),
        # how close the episode came to the density guard (checked every guard interval)
        "max_density_deviation": (float(sim.guards.peak_density_deviation().get(scene.fluid.name, 0.0))
                                  if sim.guards is not None and scene.fluid is not None else float("nan")),
        "loss": float(np.mean(losses)) if losses else float("nan"),
        "mae": float(np.mean(maes)) if maes else float("nan"),
        "actions": "-".join(str(a) for a in actions),
        "dx_per_action": [float(v) for v in dxs],
    }
    return out, scene.capture()


class PeristalsisTask:
    """The tube as the generic trainer's task (:class:`pnd.learn.task.Task`)."""

    columns = CSV_COLUMNS
    score = "dimensionless_reward"
    score_label = "dimensionless cumulative reward D (–)"

    def __init__(self, scene, preset=None):
        # preset: the run's description, when the scene was built elsewhere (default: the scene's)
        p = scene.preset if preset is None else preset
        self.scene = scene
        self.preset = p
        self.name = p.name
        self.title = f"pnd peristalsis ({p.name})"
        self.network = scene.network
        self.n_actions = scene.n_actions
        self.obs_dim = p.n_sections
        self.continues = p.reset == "continue"

    @property
    def rest(self) -> dict:
        return self.scene.rest

    def fingerprint(self) -> dict:
        return {"preset": self.preset.to_dict()}

    def recipe(self):
        """``(build_task, kwargs)``: how a worker process rebuilds this task (the preset and the scene's
        seed; the network's weights travel separately, :mod:`pnd.learn.parallel`)."""
        return build_task, {"preset": self.preset, "seed": int(self.scene.seed)}

    def episode(self, policy, start, learn=None):
        return run_episode(self.scene, policy, start, learn=learn)

    def progress(self, rec) -> str:
        return f"r={rec['reward'] * 1e3:+.1f}mm D={rec['dimensionless_reward']:+.2f}"

    def summary(self, rows) -> dict:
        return {"preset": self.preset.name, "scene": self.scene.describe(),
                "leaked_max": int(max((r["leaked"] for r in rows), default=0))}

    def _shift_action(self, a, k):
        n = self.preset.n_sections
        if self.preset.action_space == "single":
            return (a + k) % n
        bits = (a >> np.arange(n)) & 1
        return int(np.dot(np.roll(bits, k), 1 << np.arange(n)))

    def augment(self, obs, action, next_obs):
        """The tube is periodic: a transition shifted by k sections is as valid as the original."""
        for k in range(1, self.preset.n_sections):
            yield np.roll(obs, k), self._shift_action(action, k), np.roll(next_obs, k)


def build_task(preset, seed: int = 0) -> PeristalsisTask:
    """The tube's task built from a :class:`pnd.scenes.peristalsis.presets.Preset` and a scene seed
    (what :meth:`PeristalsisTask.recipe` names: a worker process calls it; settling included)."""
    from pnd.scenes import peristalsis

    return PeristalsisTask(peristalsis.Scene(preset, seed=seed), preset)


@dataclass
class TrainOptions(_GenericOptions):
    """What to train and where: :class:`pnd.learn.trainer.TrainOptions` plus the scene.

    preset: scene preset name; overrides: dict of preset parameters.
    """

    out: str = "runs/tiny"
    preset: str = "tiny"
    overrides: dict | None = None


class Trainer(DQNTrainer):
    """Trains the tube's graph network (see the module docstring); ``scene``: an already built scene."""

    def __init__(self, options: TrainOptions, dqn=None, scene=None):
        from pnd.learn.torch_setup import set_torch_threads
        from pnd.scenes import peristalsis

        check_options(options)  # before the scene is built: a refusal costs nothing
        set_torch_threads(1)
        self.preset = peristalsis.get_preset(options.preset, **dict(options.overrides or {}))
        if int(getattr(options, "workers", 1)) > 1 and self.preset.reset == "continue":
            # the generic trainer refuses it too, but only once the scene is built
            raise TrainingError(f"workers = {options.workers}: preset {self.preset.name!r} has reset='continue' (an "
                                f"episode starts where the last ended), so episodes cannot be collected ahead in "
                                f"parallel; use --workers 1 or --set reset=rest")
        self.scene = scene if scene is not None else peristalsis.Scene(self.preset, seed=options.seed)
        super().__init__(PeristalsisTask(self.scene, self.preset), options, dqn)


__all__ = ["CSV_COLUMNS", "PeristalsisTask", "build_task", "TrainOptions", "Trainer", "controller", "run_episode", "wave_speed"]
