"""Deep Q-learning of a pnd scene whose network is part of the graph (the peristalsis flagship).

One episode is ``actions`` neuron ticks of the scene's ``Simulation``:

1. at every neuron tick the scheduler's forward pass leaves the Q-values in
   the output neurons (the motor duals' ``a``); the agent's ``neuron`` hook
   reads them with the sensor input (which sections contract now), picks an
   action epsilon-greedily and sets the membrane gates;
2. the physics runs for ``dT``; the reward is the displacement of the fluid's
   centre of mass (scaled, see :mod:`pnd.scenes.peristalsis.reward`);
3. ``agent.observe`` stores the transition and takes a gradient step on the
   *same* parameters the graph runs (``sim.network``: no copies).

Episodes start from the rest state (``reset="rest"``, default) or from where
the previous one ended (``"continue"``).  Either way the start state is put
back with ``scene.restore`` at the start of every episode, so a resumed run
repeats an uninterrupted one bit for bit.

Outputs in ``out``: ``episodes.csv``, ``summary.json``, ``checkpoint.pt``
(atomic, every ``checkpoint_every`` episodes and at the end), ``training.png``,
and ``snapshots/q_net_EEEEEE.pt``: the network's weights before training
(episode 0) and at every checkpoint, small files that ``render`` turns into
the untrained, partly trained and trained videos.
"""
from __future__ import annotations

import csv
import json
import os
import time
from dataclasses import dataclass

import numpy as np

from pnd.learn.checkpoint import CheckpointError, load_checkpoint, read_fingerprint, save_checkpoint
from pnd.learn.config import DQNConfig

CSV_COLUMNS = ("episode", "epsilon", "reward", "dimensionless_reward", "agent_return", "leaked", "contractions",
               "swept_measured", "wave_speed_cm_s", "loss", "mae", "wall_s", "actions")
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


class TrainingError(RuntimeError):
    """Training cannot start or continue (bad output directory, incompatible checkpoint, blown-up physics)."""


# ------------------------------------------------------------------------------------------
# one episode
# ------------------------------------------------------------------------------------------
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
    rec = {}

    def hook(_sim):
        obs = scene.gates()
        a = int(policy(obs, scene.q_values()))
        scene.apply(a)
        rec["obs"], rec["action"] = obs, a

    h = sim.add_hook(hook, at="neuron", name="agent")
    K = p.ticks_per_action
    actions, rewards, dxs = [], [], []
    leaked, onsets, swept_meas = 0, 0, 0.0
    losses, maes = [], []
    x_start = scene.com()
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
            actions.append(rec["action"])
            rewards.append(r)
            dxs.append(dx)
            if learn is not None:
                m = learn(rec["obs"], rec["action"], r, nxt)
                if m:
                    losses.append(m["loss"])
                    maes.append(m["mae"])
    finally:
        sim.remove_hook(h)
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
        "loss": float(np.mean(losses)) if losses else float("nan"),
        "mae": float(np.mean(maes)) if maes else float("nan"),
        "actions": "-".join(str(a) for a in actions),
        "dx_per_action": [float(v) for v in dxs],
    }
    return out, scene.capture()


# ------------------------------------------------------------------------------------------
# trainer
# ------------------------------------------------------------------------------------------
@dataclass
class TrainOptions:
    """What to train and where.

    preset: scene preset name; overrides: dict of preset parameters;
    episodes: total episodes to reach; seed: seeds the network's initial
    weights (torch) and the agent's numpy Generator; checkpoint_every:
    episodes between checkpoints; out: output directory; progress: tqdm bar.
    """

    preset: str = "tiny"
    overrides: dict | None = None
    episodes: int = 300
    seed: int = 0
    checkpoint_every: int = 50
    out: str = "runs/tiny"
    progress: bool = True
    updates_per_step: int = 1
    symmetry: bool = False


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


class Trainer:
    """Trains the scene's graph network with :class:`pnd.learn.DQNAgent` (see the module docstring)."""

    def __init__(self, options: TrainOptions, dqn: DQNConfig | None = None, scene=None):
        import torch

        from pnd.learn.dqn import DQNAgent
        from pnd.learn.torch_setup import set_torch_threads
        from pnd.scenes import peristalsis

        self.opt = options
        if options.episodes < 0 or int(options.episodes) != options.episodes:
            raise TrainingError(f"episodes must be a non-negative integer, got {options.episodes!r}")
        if options.updates_per_step < 1:
            raise TrainingError(f"updates_per_step must be >= 1, got {options.updates_per_step!r}")
        if options.checkpoint_every < 1:
            raise TrainingError(f"checkpoint_every must be >= 1, got {options.checkpoint_every!r}")
        set_torch_threads(1)  # a 10-50-50-10 network: one intra-op thread is fastest (pnd.learn.torch_setup)
        self.preset = peristalsis.get_preset(options.preset, **dict(options.overrides or {}))
        dqn = dqn if dqn is not None else DQNConfig()
        self.dqn = dqn if dqn.seed == int(options.seed) else dqn.replace(seed=int(options.seed))
        self.scene = scene if scene is not None else peristalsis.Scene(self.preset, seed=options.seed)
        torch.manual_seed(int(options.seed))
        self.agent = DQNAgent(self.scene.network, self.scene.n_actions, self.dqn, obs_dim=self.preset.n_sections,
                              augment=self._rotations if options.symmetry else None)
        self.start_state = self.scene.rest
        self.rows: list[dict] = []
        self.out = os.fspath(options.out)
        self.wall_s = 0.0

    # -- identity ----------------------------------------------------------------------
    def fingerprint(self) -> dict:
        """What must agree for a checkpoint to be resumed: scene preset, DQN config, seed, network."""
        net = [[int(m.in_features), int(m.out_features)] for m in self.agent.q_net.modules()
               if m.__class__.__name__ == "Linear"]
        return {"format": FORMAT_VERSION, "preset": _plain(self.preset.to_dict()), "dqn": _plain(self.dqn.to_dict()),
                "seed": int(self.opt.seed), "network": net, "n_actions": int(self.scene.n_actions),
                "updates_per_step": int(self.opt.updates_per_step), "symmetry": bool(self.opt.symmetry)}

    # -- policy and learning -----------------------------------------------------------
    def _policy(self, obs, q):
        """Epsilon-greedy on the graph's Q-values, drawing from the agent's Generator exactly
        as :meth:`DQNAgent.act` does (one uniform, plus one integer when exploring)."""
        ag = self.agent
        if ag.rng.random() < ag.epsilon:
            return int(ag.rng.integers(ag.n_actions))
        return int(np.argmax(q))

    def _shift_action(self, a, k):
        n = self.preset.n_sections
        if self.preset.action_space == "single":
            return (a + k) % n
        bits = (a >> np.arange(n)) & 1
        return int(np.dot(np.roll(bits, k), 1 << np.arange(n)))

    def _rotations(self, obs, action, next_obs):
        """The tube is periodic: a transition shifted by k sections is as valid as the original."""
        for k in range(1, self.preset.n_sections):
            yield np.roll(obs, k), self._shift_action(action, k), np.roll(next_obs, k)

    def _learn(self, obs, action, reward, next_obs):
        ag = self.agent
        m = ag.observe(obs, action, reward, next_obs, done=False)
        if m is not None and ag.replay is not None:
            for _ in range(self.opt.updates_per_step - 1):
                m = ag.train_step()
        return m

    # -- persistence --------------------------------------------------------------------
    def state_dict(self) -> dict:
        import torch

        scene_state = {k: (torch.from_numpy(np.array(v)) if isinstance(v, np.ndarray) else v)
                       for k, v in self.start_state.items()}
        return {"agent": self.agent.state_dict(), "episode": len(self.rows), "rows": _plain(self.rows),
                "scene_state": scene_state, "wall_s": float(self.wall_s)}

    def load_state_dict(self, st: dict) -> None:
        self.agent.load_state_dict(st["agent"])
        self.rows = [dict(r) for r in st["rows"]]
        if int(st["episode"]) != len(self.rows) or self.agent.episode != len(self.rows):
            raise CheckpointError("checkpoint is inconsistent: episode counter and history disagree")
        self.start_state = {k: (v.numpy().copy() if hasattr(v, "numpy") else v) for k, v in st["scene_state"].items()}
        self.wall_s = float(st.get("wall_s", 0.0))

    def checkpoint_path(self) -> str:
        return os.path.join(self.out, CHECKPOINT)

    def save(self) -> None:
        save_checkpoint(self.checkpoint_path(), self.state_dict(), self.fingerprint())
        self.save_snapshot()

    def save_snapshot(self) -> None:
        """Write the network's weights after ``len(rows)`` episodes (atomic, a few tens of kB)."""
        e = len(self.rows)
        save_checkpoint(snapshot_path(self.out, e), {"q_net": self.agent.q_net.state_dict()},
                        {"snapshot": FORMAT_VERSION, "episode": e, "seed": int(self.opt.seed)})

    def resume(self) -> int:
        """Load ``out/checkpoint.pt`` (CheckpointError if missing, corrupt or of another configuration)."""
        st = load_checkpoint(self.checkpoint_path(), expect_fingerprint=_plain(self.fingerprint()))
        try:
            self.load_state_dict(st)
        except (KeyError, TypeError, ValueError) as e:
            raise CheckpointError(f"checkpoint {self.checkpoint_path()!r} does not fit this run: {e}") from None
        return len(self.rows)

    # -- the loop ---------------------------------------------------------------------
    def train(self, resume: bool = False) -> dict:
        os.makedirs(self.out, exist_ok=True)
        if resume:
            self.resume()
        elif os.path.exists(self.checkpoint_path()):
            raise TrainingError(f"{self.out!r} already holds a checkpoint; pass --resume to continue it, "
                                f"or choose another --out")
        target = int(self.opt.episodes)
        bar = None
        if self.opt.progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=target, initial=min(len(self.rows), target), unit="ep", desc=f"train {self.preset.name}",
                       dynamic_ncols=True)
        self._write_csv()
        if not self.rows:
            self.save_snapshot()
        try:
            while len(self.rows) < target:
                e = len(self.rows)
                eps = self.agent.epsilon
                t0 = time.perf_counter()
                try:
                    rec, end = run_episode(self.scene, self._policy, self.start_state, learn=self._learn)
                except Exception as exc:
                    from pnd.errors import PndError

                    if isinstance(exc, (PndError, TrainingError)):
                        raise TrainingError(f"episode {e}: {str(exc).splitlines()[0]} "
                                            f"(the last checkpoint is intact)") from None
                    raise
                dt = time.perf_counter() - t0
                self.wall_s += dt
                self.agent.end_episode()
                if self.preset.reset == "continue":
                    self.start_state = end
                row = {"episode": e, "epsilon": eps, **{k: rec[k] for k in CSV_COLUMNS if k in rec}, "wall_s": dt}
                self.rows.append(_plain(row))
                self._append_csv(row)
                if bar is not None:
                    bar.set_postfix_str(f"eps={eps:.2f} r={rec['reward'] * 1e3:+.1f}mm D={rec['dimensionless_reward']:+.2f}")
                    bar.update(1)
                if len(self.rows) % self.opt.checkpoint_every == 0 or len(self.rows) == target:
                    self.save()
        finally:
            if bar is not None:
                bar.close()
        if not self.rows or len(self.rows) % self.opt.checkpoint_every:
            self.save()
        summary = self.summary()
        with open(os.path.join(self.out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=2)
        try:
            plot_training(self.rows, os.path.join(self.out, "training.png"), title=f"pnd peristalsis ({self.preset.name})")
        except Exception as exc:  # plotting must never lose a training run
            summary["plot_error"] = str(exc)
        return summary

    def summary(self) -> dict:
        D = np.array([r["dimensionless_reward"] for r in self.rows]) if self.rows else np.zeros(0)
        w = min(len(D), max(1, len(D) // 10))
        return {
            "preset": self.preset.name, "episodes": len(self.rows), "seed": int(self.opt.seed),
            "scene": _plain(self.scene.describe()), "dqn": _plain(self.dqn.to_dict()),
            "epsilon_final": float(self.agent.epsilon), "grad_steps": int(self.agent.grad_steps),
            "wall_s": float(self.wall_s), "s_per_episode": float(self.wall_s / max(1, len(self.rows))),
            "dimensionless_reward_last": float(D[-w:].mean()) if D.size else None,
            "dimensionless_reward_best": float(D.max()) if D.size else None,
            "leaked_max": int(max((r["leaked"] for r in self.rows), default=0)),
            "fingerprint": self.fingerprint(),
        }

    # -- csv ----------------------------------------------------------------------------
    def _csv_path(self):
        return os.path.join(self.out, "episodes.csv")

    def _write_csv(self):
        """(Re)write the CSV from the in-memory history (after a resume it matches the checkpoint)."""
        tmp = self._csv_path() + ".tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=CSV_COLUMNS, extrasaction="ignore")
            w.writeheader()
            for r in self.rows:
                w.writerow(r)
        os.replace(tmp, self._csv_path())

    def _append_csv(self, row):
        with open(self._csv_path(), "a", newline="") as f:
            csv.DictWriter(f, fieldnames=CSV_COLUMNS, extrasaction="ignore").writerow(_plain(row))


def moving_average(y, w):
    y = np.asarray(y, dtype=float)
    if y.size == 0:
        return y
    w = max(1, min(int(w), y.size))
    c = np.cumsum(np.insert(y, 0, 0.0))
    out = np.empty_like(y)
    for i in range(y.size):
        lo = max(0, i - w + 1)
        out[i] = (c[i + 1] - c[lo]) / (i + 1 - lo)
    return out


def plot_training(rows, path, title="training"):
    """Fig. 3 of the paper: dimensionless cumulative reward per episode, its moving average, epsilon."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ep = np.array([r["episode"] for r in rows])
    D = np.array([r["dimensionless_reward"] for r in rows])
    eps = np.array([r["epsilon"] for r in rows])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(ep, D, ".", ms=3, alpha=0.4, color="tab:blue", label="episode")
    if D.size:
        ax.plot(ep, moving_average(D, max(5, D.size // 20)), "-", color="tab:blue", lw=2, label="moving average")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("episode")
    ax.set_ylabel("dimensionless cumulative reward")
    ax2 = ax.twinx()
    ax2.plot(ep, eps, "--", color="tab:red", lw=1, label="epsilon")
    ax2.set_ylabel("epsilon (exploration)", color="tab:red")
    ax2.set_ylim(0, 1.05)
    ax.set_title(title)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    os.replace(tmp, path)


def read_run_fingerprint(out: str) -> dict:
    """The fingerprint of the checkpoint in run directory ``out`` (CheckpointError if unreadable)."""
    return read_fingerprint(os.path.join(out, CHECKPOINT))


__all__ = ["Trainer", "TrainOptions", "TrainingError", "run_episode", "wave_speed", "plot_training",
           "moving_average", "read_run_fingerprint", "CSV_COLUMNS"]
