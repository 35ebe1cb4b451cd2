"""A heated rod that learns to hold its temperature: a second DeepMP model, from pnd's public API only.

One graph, one scheduler.  A copper rod of ``n`` particle-neuron duals
conducts heat (:class:`pnd.heat.HeatConduction`); its left end touches a
cold wall whose temperature swings (the disturbance); the rod is cut into
``sections``, each one a thermometer (:class:`pnd.heat.Thermometer`: the
duals' ``reading`` = deviation from the target, in units of ``span``) and
a heater (:class:`pnd.heat.Heater`, switched by the duals' ``gate``).
The readings feed hidden neurons -> Q-value neurons on the neuron clock
(every ``dT``); the action (a bit per section: heater on/off) is set at the
neuron tick.  Reward per action: minus the rod's mean |T - T_target| / span.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch

import pnd
from pnd.heat import HeatConduction, Heater, Thermometer, set_material
from pnd.learn.control import NeuronController
from pnd.learn.task import run_episode


@dataclass(frozen=True)
class Rod:
    """The model's parameters (SI units)."""

    n: int = 10                  # rod particles
    dx: float = 5e-3             # spacing (m)
    sections: int = 2            # thermometer + heater sections (actions: 2**sections)
    kappa: float = 400.0         # conductivity (W/(m K)), copper
    rho: float = 8960.0          # density (kg/m^3)
    cp: float = 385.0            # specific heat (J/(kg K))
    power: float = 300.0         # heater power per particle when on (W per m of depth: the scene is 2-D)
    T_target: float = 300.0      # target temperature (K), every particle
    T_start: float = 295.0       # rod temperature at rest (K)
    T_cold: float = 280.0        # mean temperature of the cold wall (K)
    swing: float = 10.0          # amplitude of the cold wall's swing (K)
    period: float = 40.0         # period of the swing (s)
    span: float = 5.0            # temperature deviation that reads as 1 (K)
    dt: float = 0.05             # physics step (s)
    dT: float = 1.0              # neuron clock = one action (s)
    actions: int = 30            # actions per episode
    hidden: int = 16             # hidden neurons


class Thermal:
    """The built scene, as a task of :class:`pnd.learn.trainer.DQNTrainer` (:class:`pnd.learn.task.Task`)."""

    score = "return"
    columns = ("episode", "epsilon", "return", "deviation_K", "heating", "loss", "mae", "wall_s", "actions")
    continues = True             # the wall's swing goes on: every episode starts where the last ended
    name = "thermal"
    title = "pnd thermal rod"
    score_label = "return: minus mean |T - T_target| / span, summed over actions (–)"

    def __init__(self, rod: Rod = Rod(), seed: int = 0):
        self.rod = r = rod
        torch.manual_seed(seed)
        g = pnd.Graph(2, pnd.Box([-5 * r.dx, -3 * r.dx], [(r.n + 2) * r.dx, 3 * r.dx]))
        x = np.stack([np.arange(r.n) * r.dx, np.zeros(r.n)], 1)
        self.section = (np.arange(r.n) * r.sections) // r.n
        m = r.rho * r.dx * r.dx
        rod_ = g.add_nodes("rod", pnd.Dual, x=x, m=m)
        wall = g.add_nodes("wall", pnd.Wall, x=np.stack([-(1 + np.arange(3)) * r.dx, np.zeros(3)], 1), m=m)
        for ns in (rod_, wall):
            set_material(ns, kappa=r.kappa, cp=r.cp, rho=r.rho, T=r.T_start)
        heat = HeatConduction(h=2.5 * r.dx)
        g.connect(rod_, "heat", rod_, heat)
        g.connect(wall, "heat", rod_, heat)
        g.connect(rod_, "heater", rod_, Heater(r.power))
        g.connect(rod_, "thermometer", rod_, Thermometer(r.T_target, r.span))
        g.add_nodes("hidden", pnd.Neuron, n=r.hidden)
        g.add_nodes("q", pnd.Neuron, n=2 ** r.sections)
        g.connect(rod_, "signal", "hidden", pnd.Dense("relu", src_field="reading", src_groups=self.section))
        g.connect("hidden", "signal", "q", pnd.Dense("linear"))
        self.graph, self.rod_nodes, self.wall, self.q = g, rod_, wall, g["q"]
        self.sim = pnd.Simulation(g, r.dt, dT=r.dT)
        self.sim.add_hook(self._swing, at="pre_tick", name="cold wall")
        self.network = self.sim.network
        self.n_actions, self.obs_dim = 2 ** r.sections, r.sections
        self.actions, self.ticks_per_action = r.actions, int(round(r.dT / r.dt))
        self.controller = NeuronController(self.sim, self.observe, self.q_values, self.apply, name="agent")
        self._counts = np.bincount(self.section, minlength=r.sections).astype(float)
        self.rest = self.capture()

    # -- the disturbance and the measurements ------------------------------------------------
    def _swing(self, sim) -> None:
        r = self.rod
        self.wall["T"][:] = r.T_cold + r.swing * np.sin(2 * np.pi * sim.tick * r.dt / r.period)

    def observe(self) -> np.ndarray:
        """Mean thermometer reading of every section (1): what the hidden neurons receive."""
        return np.bincount(self.section, weights=self.rod_nodes["reading"], minlength=self.rod.sections) / self._counts

    def q_values(self) -> np.ndarray:
        return self.q["a"].copy()

    def apply(self, action: int) -> None:
        """Heater of section k on iff bit k of ``action`` is set."""
        self.rod_nodes["gate"][:] = ((int(action) >> self.section) & 1).astype(float)

    def deviation(self) -> float:
        """Mean |T - T_target| over the rod (K)."""
        return float(np.mean(np.abs(self.rod_nodes["T"] - self.rod.T_target)))

    # -- the step protocol (pnd.learn.task.StepTask) -------------------------------------------
    def capture(self) -> dict:
        out = {"tick": int(self.sim.tick)}
        for ns, f in (("rod", "T"), ("rod", "gate"), ("rod", "a"), ("hidden", "a"), ("q", "a")):
            out[f"{ns}.{f}"] = self.graph[ns][f].copy()
        return out

    def restore(self, state: dict) -> None:
        for k, v in state.items():
            if k != "tick":
                ns, _, f = k.partition(".")
                self.graph[ns][f][...] = np.asarray(v)
        self.sim.tick = int(state["tick"])
        self._swing(self.sim)
        self.sim.refresh()

    def begin(self) -> None:
        self._devs = []

    def reward(self) -> float:
        d = self.deviation()
        self._devs.append(d)
        return -d / self.rod.span

    def record(self, rewards, actions) -> dict:
        on = [bin(int(a)).count("1") / self.rod.sections for a in actions]
        return {"deviation_K": float(np.mean(self._devs)), "heating": float(np.mean(on))}

    # -- the trainer's task protocol -------------------------------------------------------------
    def fingerprint(self) -> dict:
        return {"model": "thermal", "rod": asdict(self.rod)}

    def episode(self, policy, start, learn=None):
        return run_episode(self, self.controller, policy, start, learn)

    def start(self, seed: int) -> dict:
        """An evaluation start: the rest state with a random rod temperature and swing phase."""
        rng = np.random.default_rng(seed)
        st = dict(self.rest)
        st["rod.T"] = self.rod.T_start + rng.uniform(-5.0, 5.0, self.rod.n)
        st["tick"] = int(rng.integers(0, int(self.rod.period / self.rod.dt)))
        return st


def thermostat(task: Thermal):
    """Bang-bang on the nearest thermometer: a section's heater is on while its reading is below 0."""
    return lambda obs, q: int(np.dot(np.asarray(obs) < 0.0, 1 << np.arange(task.rod.sections)))


def greedy(obs, q) -> int:
    return int(np.argmax(q))


def evaluate(task: Thermal, policies: dict, seeds=(0, 1, 2)) -> dict:
    """``{name: mean |T - T_target| (K) over the episodes of every seed}`` (the same starts for all)."""
    out = {}
    for name, pol in policies.items():
        out[name] = float(np.mean([task.episode(pol, task.start(s))[0]["deviation_K"] for s in seeds]))
    return out
