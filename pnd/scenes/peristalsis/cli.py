"""Command line of the peristalsis flagship: ``train``, ``evaluate``, ``render``, ``info``.

    python examples/peristalsis.py train --preset tiny --episodes 300 --seed 0 --out runs/tiny
    python examples/peristalsis.py train --out runs/tiny --episodes 600 --resume
    python examples/peristalsis.py evaluate runs/tiny --seeds 3
    python examples/peristalsis.py render runs/tiny
    python examples/peristalsis.py info --preset laptop
    python examples/peristalsis.py baseline --preset tiny --policy wave,reverse,random --seeds 3 --out runs/base
    python examples/peristalsis.py report results/

``main(argv)`` returns the exit status (0 ok, 2 error); errors print one
line (``error: ...``) without a traceback.  The lead may expose it as a
``pnd peristalsis`` console command.
"""
from __future__ import annotations

import argparse
import ast
import json
import math
import sys

# Training defaults per preset, the "pnd" configuration (``train --config pnd``, the default).
# The paper preset's are those of results/paper (20 episodes in 1.9 h on 2 cores, the wave by
# episode 8, docs/results.md); each choice was compared on the laptop tube first
# (results/sample-efficiency, docs/flagship.md "How few episodes").
# Exploration: episodes of the linear decay epsilon_start -> epsilon_end.
EPSILON_EPISODES = {"paper": 10, "laptop": 100, "tiny": 100}
EPSILON_END = {"paper": 0.05, "laptop": 0.1, "tiny": 0.1}
EPISODES = {"paper": 20, "laptop": 250, "tiny": 150}
# Replay capacity: symmetry stores 10 transitions per step, so the small presets keep 50,000
# (the paper run's 20 x 20 x 10 = 4,000 fit in 10,000).
REPLAY = {"paper": 10000, "laptop": 50000, "tiny": 50000}
# Symmetry augmentation (pnd.scenes.peristalsis.training.TrainOptions.symmetry).
SYMMETRY = {"paper": True, "laptop": True, "tiny": True}
# Rewards in the TD target (pnd.learn.nstep).  The tube's fluid keeps flowing from one action into
# the next, which the sensors (which section contracts now) do not show; with the paper's one-step
# target 1 of 3 laptop seeds learned the wave, with two steps the rewards that follow an action are
# credited to it (docs/paper-parameters.md, docs/results.md).
N_STEP = {"paper": 2, "laptop": 2, "tiny": 1}
# Reward scale (pnd.learn.config.DQNConfig.reward_scale): the tubes' agent rewards are ~0.05 per
# action and their Q-values ~0.1, so the Q-value gaps between actions (~0.01) are no larger than
# Adam's jitter at lr 1e-3; x10 makes them ten times larger than it.
REWARD_SCALE = {"paper": 10.0, "laptop": 10.0, "tiny": 1.0}
# Gradient steps per transition: a paper episode gives 20 transitions in minutes of simulation,
# so the learner can afford more updates on them.
UPDATES_PER_STEP = {"paper": 4}
# Collection processes: two cores, two paper episodes at once (the learner lags one episode).
WORKERS = {"paper": 2}
CHECKPOINT_EVERY = {"paper": 2}
# Scene overrides a training applies unless --set names them: the paper preset's fluid (c0 = 1 m/s)
# is pressed past the 0.1 guard by exploring contractions without any effect on D
# (results/compressibility), so its training guard catches only broken runs.
TRAIN_SETS = {"paper": {"density_tolerance": 0.25}}
# The paper's Table 1 (``train --config paper``): epsilon 1.0 -> 0.1 over 30,000 episodes, the
# one-step target on the plain rewards, no augmentation, one process.
TABLE1 = dict(episodes=30000, epsilon_episodes=30000, epsilon_end=0.1, symmetry=False, n_step=1,
              reward_scale=1.0, updates_per_step=1, workers=1)
CONFIGS = ("pnd", "paper")

def _value(text):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError, MemoryError, RecursionError):
        return text


def _finite(v) -> bool:
    """True unless ``v`` (or a number inside a list/tuple) is a NaN or infinite float."""
    if isinstance(v, float):
        return math.isfinite(v)
    if isinstance(v, complex):
        return False
    if isinstance(v, (list, tuple)):
        return all(_finite(x) for x in v)
    return True


def _overrides(items):
    out = {}
    for it in items or []:
        if "=" not in it:
            raise ValueError(f"--set expects NAME=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        val = _value(v.strip())
        if not _finite(val):  # "1e999" reads as inf: refused here, not after the build
            raise ValueError(f"--set {k.strip()}={v.strip()}: the value must be a finite number, got {val!r}")
        out[k.strip()] = val
    return out


def _check_number(flag, v, low=None, high=None, integer=False, low_open=False):
    """ValueError naming ``flag`` unless ``v`` is finite and in range (None: no bound)."""
    if v is None:
        return
    if integer and (isinstance(v, bool) or not isinstance(v, int)):
        raise ValueError(f"{flag} must be an integer, got {v!r}")
    if not math.isfinite(v):
        raise ValueError(f"{flag} must be a finite number, got {v!r}")
    if low is not None and (v <= low if low_open else v < low):
        raise ValueError(f"{flag} must be {'>' if low_open else '>='} {low}, got {v!r}")
    if high is not None and v > high:
        raise ValueError(f"{flag} must be <= {high}, got {v!r}")


def check_train_args(a) -> None:
    """Every number of the ``train`` arguments finite and in range: ValueError naming the option,
    before anything is built or written."""
    for flag, v in (("--episodes", a.episodes), ("--checkpoint-every", a.checkpoint_every),
                    ("--epsilon-episodes", a.epsilon_episodes), ("--batch-size", a.batch_size),
                    ("--replay-capacity", a.replay_capacity), ("--target-update", a.target_update),
                    ("--train-every", a.train_every), ("--updates-per-step", a.updates_per_step),
                    ("--workers", getattr(a, "workers", None))):
        _check_number(flag, v, low=1, integer=True)
    _check_number("--seed", a.seed, low=0, integer=True)
    _check_number("--learning-starts", a.learning_starts, low=0, integer=True)
    for flag, v in (("--epsilon-start", a.epsilon_start), ("--epsilon-end", a.epsilon_end)):
        _check_number(flag, v, low=0, high=1)
    _check_number("--gamma", a.gamma, low=0, high=1)
    if a.gamma >= 1:
        raise ValueError(f"--gamma must be < 1, got {a.gamma!r}")
    _check_number("--lr", a.lr, low=0, low_open=True)
    _check_number("--reward-scale", a.reward_scale, low=0, low_open=True)


def parser(prog: str = "peristalsis") -> argparse.ArgumentParser:
    from pnd.learn.config import DQNConfig
    from pnd.scenes.peristalsis.presets import override_names, preset_names

    d = DQNConfig()
    fmt = argparse.ArgumentDefaultsHelpFormatter
    ap = argparse.ArgumentParser(prog=prog, formatter_class=fmt,
                                 description="pnd flagship: a periodic flexible tube of particle-neuron duals filled with "
                                             "SPH fluid learns peristalsis by deep Q-learning (Alexiadis et al. 2020).")
    sub = ap.add_subparsers(dest="command", required=True, metavar="{train,evaluate,render,info,baseline,report}")

    t = sub.add_parser("train", formatter_class=fmt, help="train the graph network with DQN",
                       description="Train; writes episodes.csv, summary.json, checkpoint.pt, training.png into --out.")
    t.add_argument("--preset", default="laptop", choices=preset_names(), help="scene preset")
    t.add_argument("--episodes", type=int, default=None,
                   help=f"total episodes to reach (default %(default)s: per preset, {EPISODES})")
    t.add_argument("--seed", type=int, default=0, help="seed of the network weights and the agent")
    t.add_argument("--out", default=None, help="output directory (default %(default)s: runs/<preset>)")
    t.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt (same configuration)")
    t.add_argument("--force", action="store_true",
                   help="write into a non-empty --out that holds no pnd run (its files of the same names are overwritten)")
    t.add_argument("--config", choices=CONFIGS, default="pnd",
                   help="training defaults: pnd, the per-preset tables of this module (the paper preset's: "
                        "results/paper); paper, the paper's Table 1 (30,000 episodes, epsilon 1.0 -> 0.1 over them, "
                        "one-step targets, no augmentation, one process); options given explicitly win over both")
    t.add_argument("--checkpoint-every", type=int, default=None,
                   help=f"episodes between checkpoints (default %(default)s: per preset, {CHECKPOINT_EVERY}, else 50)")
    t.add_argument("--set", action="append", metavar="NAME=VALUE", default=[],
                   help=f"override a preset parameter (repeatable); names: {', '.join(override_names())}")
    t.add_argument("--action-space", choices=("single", "multi"), default=None,
                   help="single: one section per action (10 outputs, Table 1); multi: any set (2^10 outputs) "
                        "(default %(default)s: the preset's)")
    t.add_argument("--epsilon-episodes", type=int, default=None,
                   help=f"episodes of the linear epsilon decay (default %(default)s: per preset, "
                        f"{EPSILON_EPISODES}; --config paper 30000)")
    t.add_argument("--epsilon-start", type=float, default=d.epsilon_start, help="initial exploration probability")
    t.add_argument("--epsilon-end", type=float, default=None,
                   help=f"final exploration probability (default %(default)s: per preset, {EPSILON_END})")
    t.add_argument("--gamma", type=float, default=d.gamma, help="discount factor (Table 1)")
    t.add_argument("--lr", type=float, default=d.lr, help="Adam learning rate (Keras default)")
    t.add_argument("--loss", choices=("mse", "huber"), default=d.loss, help="loss (Table 1: mse)")
    t.add_argument("--batch-size", type=int, default=d.batch_size, help="replay mini-batch")
    t.add_argument("--replay-capacity", type=int, default=None,
                   help=f"replay buffer size in transitions (default %(default)s: per preset, {REPLAY}; "
                        f"DQNConfig's {d.replay_capacity})")
    t.add_argument("--no-replay", action="store_true", help="train on each transition as it comes (no replay buffer)")
    t.add_argument("--no-target", action="store_true", help="bootstrap from the online network (no target network)")
    t.add_argument("--target-update", type=int, default=d.target_update, help="gradient steps between target syncs")
    t.add_argument("--learning-starts", type=int, default=d.learning_starts, help="transitions before the first gradient step")
    t.add_argument("--train-every", type=int, default=d.train_every, help="environment steps per gradient step")
    t.add_argument("--symmetry", action=argparse.BooleanOptionalAction, default=None,
                   help=f"store every transition shifted by each whole number of sections too (the periodic tube is "
                        f"invariant under it) (default %(default)s: per preset, {SYMMETRY})")
    t.add_argument("--n-step", type=int, default=None,
                   help=f"rewards in the TD target before it bootstraps, 1 = the paper's Eq. 5 "
                        f"(default %(default)s: per preset, {N_STEP})")
    t.add_argument("--reward-scale", type=float, default=None,
                   help=f"factor on every reward the agent stores (default %(default)s: per preset, {REWARD_SCALE})")
    t.add_argument("--updates-per-step", type=int, default=None,
                   help=f"gradient steps per observed transition (default %(default)s: per preset, {UPDATES_PER_STEP}, "
                        f"else 1)")
    t.add_argument("--workers", type=int, default=None,
                   help=f"(default %(default)s: per preset, {WORKERS}, else 1) "
                        "processes collecting episodes, each with its own scene (one thread each); 1: in this "
                        "process, the agent learning after every action. N > 1: episode k runs with the weights "
                        "the learner had after episode k-N and explores with a stream seeded by (seed, k); the "
                        "learner learns the episodes in index order while N-1 others run, so the run is "
                        "reproducible and resumable for a given N (resume with the same N), but differs from N = 1; "
                        "not with reset=continue")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")

    e = sub.add_parser("evaluate", formatter_class=fmt, help="greedy vs random vs travelling wave",
                       description="Writes RUN/evaluation.json.")
    e.add_argument("run", help="run directory holding checkpoint.pt")
    e.add_argument("--seeds", type=int, default=3, help="episodes (seeds) per policy")
    e.add_argument("--holds", default="1,2,3", help="hold times (actions per section) tried for the wave")
    e.add_argument("--workers", type=int, default=1,
                   help="processes running the episodes side by side (one thread each); the result does not "
                        "depend on it")
    e.add_argument("--no-progress", action="store_true", help="no progress bar")

    r = sub.add_parser("render", formatter_class=fmt, help="videos of the untrained, partly trained and trained policy",
                       description="Writes RUN/videos/<stage>.mp4 (GIF without ffmpeg): one greedy episode per stage, "
                                   "from the network snapshots the training saved.")
    r.add_argument("run", help="run directory holding checkpoint.pt and snapshots/")
    r.add_argument("--stages", default="untrained,partly,trained", help="comma-separated stages to render")
    r.add_argument("--partly", type=int, default=None, metavar="EPISODE",
                   help="the partly trained stage is the snapshot after EPISODE episodes (default: the one nearest "
                        "to half of the run)")
    r.add_argument("--actions", type=int, default=None, help="actions per video (default %(default)s: the preset's episode)")
    r.add_argument("--frames-per-action", type=int, default=5, help="frames rendered per neuron interval dT")
    r.add_argument("--size", default="960x544", help="frame size WIDTHxHEIGHT in pixels")
    r.add_argument("--format", choices=("mp4", "gif"), default=None,
                   help="movie format (default %(default)s: mp4 when imageio-ffmpeg is installed, else gif)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")

    i = sub.add_parser("info", formatter_class=fmt, help="describe a preset: particles, dt limits, timing")
    i.add_argument("--preset", default="laptop", choices=preset_names(), help="scene preset")
    i.add_argument("--set", action="append", metavar="NAME=VALUE", default=[], help="override a preset parameter")
    i.add_argument("--time", type=float, default=0.0, help="also run this many simulated seconds and time them")

    b = sub.add_parser("baseline", formatter_class=fmt, help="hand-written policies: wave, reverse, random, all, hold",
                       description="Runs hand-written contraction policies on a preset; writes OUT/baseline.json.")
    b.add_argument("--preset", default="laptop", choices=preset_names(), help="scene preset")
    b.add_argument("--policy", default="wave,reverse,random",
                   help="comma-separated policies: wave (i, i+1, ..., best of --holds), reverse (i, i-1, ..., the "
                        "wave's hold), random, all (every section at once; multi action space), hold (one section)")
    b.add_argument("--seeds", type=int, default=3, help="episodes (seeds) per policy")
    b.add_argument("--out", required=True, help="output directory for baseline.json")
    b.add_argument("--holds", default="1,2,3", help="hold times (actions per section) tried for the wave")
    b.add_argument("--hold-section", type=int, default=0, help="the section the hold policy contracts")
    b.add_argument("--hold-seconds", type=float, default=None,
                   help="duration of the hold policy's episode in s, a multiple of dT (default %(default)s: the "
                        "preset's episode)")
    b.add_argument("--set", action="append", metavar="NAME=VALUE", default=[], help="override a preset parameter")
    b.add_argument("--seed", type=int, default=0, help="seed of the scene's network weights (not used by the policies)")
    b.add_argument("--sample-every", type=int, default=50, help="ticks between samples of the contracted radius")
    b.add_argument("--no-viscosity-run", action="store_true",
                   help="report the lattice-calibrated viscosity instead of measuring it with a shear wave")
    b.add_argument("--no-progress", action="store_true", help="no progress bar")

    rp = sub.add_parser("report", formatter_class=fmt, help="the markdown tables of docs/results.md from run directories",
                        description="Reads every RESULTS/<name>/ (summary.json, evaluation.json, episodes.csv, "
                                    "baseline.json) and prints the learning-run and baseline tables.")
    rp.add_argument("results", help="directory holding one sub-directory per run")
    return ap


def train_setup(a):
    """The (TrainOptions, DQNConfig) of parsed ``train`` arguments, per-preset defaults filled in."""
    from pnd.learn.config import DQNConfig
    from pnd.scenes.peristalsis.training import TrainOptions

    from pnd.scenes.peristalsis.presets import get_preset

    d = DQNConfig()

    paper = getattr(a, "config", "pnd") == "paper"

    def pick(given, name, table, fallback):  # an explicit value, even 0 (refused by the config), wins
        if given is not None:
            return given
        if paper and name in TABLE1:
            return TABLE1[name]
        return table.get(a.preset, fallback)

    check_train_args(a)
    ov = dict(TRAIN_SETS.get(a.preset, {}))
    ov.update(_overrides(a.set))
    if a.action_space:
        ov["action_space"] = a.action_space
    preset = get_preset(a.preset, **dict(ov))  # GraphError on a bad override, before any build
    workers = pick(getattr(a, "workers", None), "workers", WORKERS, 1)
    if workers > 1 and preset.reset == "continue":  # before the run directory is touched
        raise ValueError(f"--workers {workers}: preset {a.preset!r} has reset=continue (an episode starts where the "
                         f"last ended), so episodes cannot be collected ahead in parallel; use --workers 1 or "
                         f"--set reset=rest")
    cfg = DQNConfig(gamma=a.gamma, lr=a.lr, loss=a.loss, epsilon_start=a.epsilon_start,
                    epsilon_end=pick(a.epsilon_end, "epsilon_end", EPSILON_END, d.epsilon_end),
                    epsilon_episodes=pick(a.epsilon_episodes, "epsilon_episodes", EPSILON_EPISODES, 30000),
                    replay=not a.no_replay,
                    replay_capacity=pick(a.replay_capacity, "replay_capacity", REPLAY, d.replay_capacity),
                    batch_size=a.batch_size,
                    target_network=not a.no_target, target_update=a.target_update,
                    learning_starts=a.learning_starts, train_every=a.train_every,
                    n_step=pick(a.n_step, "n_step", N_STEP, 1),
                    reward_scale=pick(a.reward_scale, "reward_scale", REWARD_SCALE, 1.0),
                    seed=a.seed)
    opt = TrainOptions(preset=a.preset, overrides=ov, episodes=pick(a.episodes, "episodes", EPISODES, 300), seed=a.seed,
                       checkpoint_every=pick(a.checkpoint_every, "checkpoint_every", CHECKPOINT_EVERY, 50),
                       out=a.out or f"runs/{a.preset}", progress=not a.no_progress,
                       updates_per_step=pick(a.updates_per_step, "updates_per_step", UPDATES_PER_STEP, 1),
                       workers=workers, symmetry=pick(a.symmetry, "symmetry", SYMMETRY, False))
    return opt, cfg


def _train(a):
    from pnd.learn.rundir import open_run_dir
    from pnd.scenes.peristalsis.training import Trainer

    opt, cfg = train_setup(a)
    # locked and checked before the scene is built: a refusal costs nothing
    with open_run_dir(opt.out, resume=a.resume, force=a.force) as rd:
        tr = Trainer(opt, cfg)
        s = tr.train(resume=a.resume, run_dir=rd)
    D = s["dimensionless_reward_last"]
    print(f"trained {s['episodes']} episodes of {s['preset']} in {s['wall_s']:.1f} s ({s['s_per_episode']:.2f} s/episode"
          f"{f', {opt.workers} workers' if opt.workers > 1 else ''}); "
          f"dimensionless reward (last 10%) {'n/a' if D is None else format(D, '.3f')}; leaked max {s['leaked_max']}; "
          f"outputs in {opt.out}")
    return 0


def _holds(text) -> tuple:
    """The ``--holds`` list (actions per section), or ValueError naming the flag."""
    try:
        holds = tuple(int(h) for h in str(text).split(",") if h.strip())
    except ValueError:
        raise ValueError(f"--holds must be comma-separated positive integers, got {text!r}") from None
    if not holds or min(holds) < 1:
        raise ValueError(f"--holds must be positive integers, got {text!r}")
    return holds


def _evaluate(a):
    from pnd.scenes.peristalsis.evaluation import evaluate

    holds = _holds(a.holds)
    _check_number("--seeds", a.seeds, low=1, integer=True)
    _check_number("--workers", a.workers, low=1, integer=True)
    res = evaluate(a.run, seeds=a.seeds, holds=holds, progress=not a.no_progress, workers=a.workers)
    for k in ("greedy", "random", "wave"):
        r = res[k]
        print(f"{k:7s} D = {r['dimensionless_reward_mean']:+.3f} +- {r['dimensionless_reward_std']:.3f}   "
              f"dx = {r['displacement_m'] * 1e3:+.1f} mm   wave speed {r['wave_speed_cm_s']:+.2f} cm/s   "
              f"leaked {r['leaked_particles']}" + (f"   (hold {r['hold']})" if k == "wave" else ""))
    print(f"wrote {a.run}/evaluation.json and evaluation.png")
    return 0


def _render(a):
    from pnd.scenes.peristalsis.render import render_run

    stages = tuple(s.strip() for s in str(a.stages).split(",") if s.strip())
    try:
        w, h = (int(v) for v in str(a.size).lower().split("x"))
    except ValueError:
        raise ValueError(f"--size must be WIDTHxHEIGHT, got {a.size!r}") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise ValueError(f"--size must be WIDTHxHEIGHT with 16 to 8192 pixels each, got {a.size!r}")
    if a.actions is not None and a.actions < 1:
        raise ValueError(f"--actions must be >= 1, got {a.actions}")
    if a.frames_per_action < 1:
        raise ValueError(f"--frames-per-action must be >= 1, got {a.frames_per_action}")
    if a.partly is not None and a.partly < 0:
        raise ValueError(f"--partly must be an episode count >= 0, got {a.partly}")
    res = render_run(a.run, stages=stages, actions=a.actions, frames_per_action=a.frames_per_action, size=(w, h),
                     format=a.format, progress=not a.no_progress, partly=a.partly)
    for k, v in res.items():
        print(f"{k:9s} (episode {v['episode']}): {v['path']}")
    return 0


def _info(a):
    import time

    from pnd.scenes.peristalsis import build, preset_dt

    _check_number("--time", a.time, low=0.0, high=1e6)  # s; before the build, like train's numbers
    sc = build(a.preset, **_overrides(a.set))
    info = {**sc.describe(), "stability": preset_dt(sc.preset), "core_stable_dt": None}
    try:
        r = sc.sim.stable_dt()
        info["core_stable_dt"] = {"dt": r.dt, "limiting": str(r.limiting)}
    except Exception:  # the core's helper is optional here
        pass
    if a.time > 0:
        n = int(round(a.time / sc.preset.dt))
        t0 = time.perf_counter()
        sc.sim.run(n)
        w = time.perf_counter() - t0
        info["timing"] = {"simulated_s": a.time, "wall_s": w, "wall_s_per_simulated_s": w / a.time,
                          "wall_s_per_episode": w / a.time * sc.preset.dT * sc.preset.actions}
    if sc.fluid is not None:
        from pnd.scenes.peristalsis.baseline import _mu_given
        from pnd.scenes.peristalsis.viscosity import effective_viscosity

        ev = effective_viscosity(sc.preset, mu_given=_mu_given(sc), disordered=True)
        info["effective_viscosity"] = ev
    print(json.dumps(info, indent=2, default=str))
    if sc.fluid is not None:
        print(f"effective viscosity: {ev['mu_measured']:.4g} Pa s measured = {ev['measured_over_asked']:.3f} x the asked "
              f"{ev['mu']:.4g} Pa s (shear wave on a perfect lattice of {ev['measure_particles']} particles at the "
              f"preset's resolution), {ev['disordered_over_asked']:.3f} x from a lattice perturbed by 0.15 dx "
              f"(docs/paper-parameters.md, 'Viscosity'); method: {ev['method']}")
    return 0


def _baseline(a):
    import math

    from pnd.scenes.peristalsis.baseline import POLICIES, baseline

    policies = tuple(s.strip() for s in str(a.policy).split(",") if s.strip())
    bad = [p for p in policies if p not in POLICIES]
    if not policies or bad:
        raise ValueError(f"--policy must be a comma-separated list of {', '.join(POLICIES)}, got {a.policy!r}")
    holds = _holds(a.holds)
    if a.seeds < 1:
        raise ValueError(f"--seeds must be >= 1, got {a.seeds}")
    if a.sample_every < 1:
        raise ValueError(f"--sample-every must be >= 1, got {a.sample_every}")
    if a.hold_seconds is not None and not (math.isfinite(a.hold_seconds) and a.hold_seconds > 0):
        raise ValueError(f"--hold-seconds must be a finite number > 0, got {a.hold_seconds!r}")
    from pnd.scenes.peristalsis.presets import get_preset

    ov = _overrides(a.set)
    get_preset(a.preset, **dict(ov))  # GraphError on a bad override, before any build
    res = baseline(a.preset, policies=policies, seeds=a.seeds, holds=holds, hold_section=a.hold_section,
                   hold_seconds=a.hold_seconds, overrides=ov, seed=a.seed, sample_every=a.sample_every,
                   viscosity=not a.no_viscosity_run, out=a.out, progress=not a.no_progress)
    for k in policies:
        r = res[k]
        print(f"{k:7s} D = {r['dimensionless_reward_mean']:+.3f} +- {r['dimensionless_reward_std']:.3f}   "
              f"dx = {r['displacement_m'] * 1e3:+.1f} mm   wave speed {r['wave_speed_cm_s']:+.2f} cm/s   "
              f"leaked {r['leaked_particles']}   min radius {r['min_radius_over_R']:.3f} R")
    print(f"wrote {a.out}/baseline.json ({res['wall_s']:.1f} s)")
    return 0


def _report(a):
    from pnd.scenes.peristalsis.report import report

    print(report(a.results))
    return 0


def main(argv: list[str] | None = None, prog: str = "peristalsis") -> int:
    """Entry point; returns the exit status (errors: one line on stderr, status 2)."""
    from pnd.errors import PndError
    from pnd.learn.checkpoint import CheckpointError
    from pnd.learn.rundir import RunDirError
    from pnd.learn.trainer import TrainingError, TrainingInterrupted

    ap = parser(prog)
    a = ap.parse_args(argv)
    try:
        return {"train": _train, "evaluate": _evaluate, "render": _render, "info": _info,
                "baseline": _baseline, "report": _report}[a.command](a)
    except TrainingInterrupted as e:
        print(f"interrupted: {e}", file=sys.stderr)
        return 128 + int(e.signum)
    except (PndError, CheckpointError, TrainingError, RunDirError, ValueError, TypeError, OSError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # outside the training loop (parsing, building, evaluating): no training state written
        print("interrupted (no training state was written)", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
