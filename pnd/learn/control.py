"""The neuron-tick controller: where a graph network's outputs become an action.

A scene whose network is part of its graph computes its outputs (Q-values)
in the scheduler's forward pass, at every neuron tick.  The action must be
chosen and applied right there, before the physics of that tick runs, so a
controller is a hook at ``at="neuron"``.  Both ways of driving a scene use
this one hook:

* a policy (training, evaluation): ``controller.policy = f`` and, at every
  neuron tick, ``a = f(observe(), q_values())`` is applied;
* a given action (a Gymnasium ``step``): ``controller.pending = a`` is
  applied at the next neuron tick, once.

The last observation and action are kept in ``controller.obs`` and
``controller.action`` (``obs`` is None for a given action).
"""
from __future__ import annotations

from typing import Callable

import numpy as np


class NeuronController:
    """Applies an action at every neuron tick of ``sim`` (see the module docstring).

    Parameters
    ----------
    sim : pnd.Simulation
        The simulation whose neuron ticks drive the actions.
    observe : callable () -> array
        The network's input now (what the policy sees).
    q_values : callable () -> array
        The outputs the forward pass just left in the graph.
    apply : callable (int) -> None
        Sets the scene's actuators (gates, heaters) for an action index.
    name : str
        Name of the hook in ``sim.hooks``.
    """

    def __init__(self, sim, observe: Callable[[], np.ndarray], q_values: Callable[[], np.ndarray],
                 apply: Callable[[int], None], name: str = "controller") -> None:
        self.sim = sim
        self.observe = observe
        self.q_values = q_values
        self.apply = apply
        self.name = name
        self.policy: Callable[[np.ndarray, np.ndarray], int] | None = None
        self.pending: int | None = None
        self.obs: np.ndarray | None = None
        self.action: int | None = None
        self._hook = None

    def __call__(self, _sim) -> None:
        if self.pending is not None:
            a, obs = int(self.pending), None
            self.pending = None
        elif self.policy is not None:
            obs = self.observe()
            a = int(self.policy(obs, self.q_values()))
        else:
            return
        self.apply(a)
        self.obs, self.action = obs, a

    def install(self) -> "NeuronController":
        """Add the hook to ``sim`` (once); returns self."""
        if self._hook is None:
            self._hook = self.sim.add_hook(self, at="neuron", name=self.name)
        return self

    def remove(self) -> None:
        """Take the hook out of ``sim`` (no-op when not installed)."""
        if self._hook is not None:
            try:
                self.sim.remove_hook(self._hook)
            finally:
                self._hook = None

    @property
    def installed(self) -> bool:
        return self._hook is not None


__all__ = ["NeuronController"]
