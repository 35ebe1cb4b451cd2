"""Deep Q-learning machinery (torch) for any scene whose network is part of its graph.

No module here imports a scene: a scene takes part through the small task
protocol of :mod:`pnd.learn.task` (the peristalsis tube's is
:mod:`pnd.scenes.peristalsis.training`, the heated rod's ``examples/thermal``).

Public API: :class:`LinearEpsilon`, :class:`ReplayBuffer`, :class:`Batch`,
:class:`DQNConfig`, :class:`DQNAgent`, :func:`save_checkpoint`,
:func:`load_checkpoint`, :func:`read_fingerprint`, :class:`CheckpointError`,
:func:`set_torch_threads`, :func:`torch_threads`, :class:`NeuronController`
(the neuron-tick hook that turns the graph's Q-values into an action),
:class:`DQNTrainer` and :class:`TrainOptions` (the training loop: run
directory, checkpoints, resume, signals).
"""
from pnd.extras import require

require("torch", "pnd.learn")  # before the modules below import it: a missing torch names its extra
from .checkpoint import CheckpointError, load_checkpoint, read_fingerprint, save_checkpoint
from .config import DQNConfig
from .control import NeuronController
from .dqn import DQNAgent
from .replay import Batch, ReplayBuffer
from .schedule import LinearEpsilon
from .torch_setup import set_torch_threads, torch_threads
from .trainer import DQNTrainer, TrainOptions

__all__ = [
    "Batch",
    "CheckpointError",
    "DQNAgent",
    "DQNConfig",
    "DQNTrainer",
    "LinearEpsilon",
    "NeuronController",
    "ReplayBuffer",
    "TrainOptions",
    "load_checkpoint",
    "read_fingerprint",
    "save_checkpoint",
    "set_torch_threads",
    "torch_threads",
]
