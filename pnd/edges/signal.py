"""Synapses: signal edges that run through the same generic edge loop as the forces.

The duality of the paper (Fig. 1a/1f) made literal: a synapse is a bond
between two neuron sets, ``(pre, post)`` index pairs with one weight each,
and the neuron clock runs it with the very loop that sums spring forces
(:func:`pnd.solver.loops.csr_loop`, through
:class:`pnd.solver.compiled.CompiledEdge`):

1. message along synapse ``e = (j -> i)``: ``w_e a_j``;
2. summed on the destination's input accumulator ``z_i`` (zeroed at the start
   of each neuron tick, as ``f`` is at the start of each physics step);
3. node update: ``a_i = act(z_i + b_i)`` (:class:`Activation`, a self edge on
   the neuron clock), with the bias ``b`` a field of the destination set.

Layers run in dependency order (a set's activation before the synapses that
read it), the same ordering rule as the physics edges.  :class:`pnd.Dense`
stays the fast, trainable path (torch); a synapse network is plain numpy
arrays, the weights of an edge set in ``edgeset.data["w"]``.
"""
from __future__ import annotations

import math

import numpy as np

from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind
from pnd.errors import GraphError
from pnd.field import Field

INPUT = Field("z", (), role="accum", unit="1",
              doc="input of a neuron: the sum of w a over the synapses into it (neuron clock)")
BIAS = Field("b", (), role="param", unit="1", doc="bias added to a neuron's input before its activation")

ACTIVATIONS = ("relu", "linear", "tanh", "sigmoid")


@njit(inline="always")
@by_name(src=("a",), acc=("z",), ef=("w",))
def _synapse_pair(i, j, e, d, r, src, dst, ef, p, acc):
    # d and r are the separation of the two ends, meaningless (zero) for neurons: a message needs neither
    acc.z[i] += ef.w[e] * src.a[j]


NEURON_IN, NEURON_OUT = ("z", "b"), ("a",)
"""What an activation reads (input z, bias b) and sets (activation a)."""


@njit(inline="always")
@by_name(dst=NEURON_IN, acc=NEURON_OUT)
def _relu(i, e, dst, ef, p, acc, L, per):
    v = dst.z[i] + dst.b[i]
    acc.a[i] = v if v > 0.0 else 0.0


@njit(inline="always")
@by_name(dst=NEURON_IN, acc=NEURON_OUT)
def _linear(i, e, dst, ef, p, acc, L, per):
    acc.a[i] = dst.z[i] + dst.b[i]


@njit(inline="always")
@by_name(dst=NEURON_IN, acc=NEURON_OUT)
def _tanh(i, e, dst, ef, p, acc, L, per):
    acc.a[i] = math.tanh(dst.z[i] + dst.b[i])


@njit(inline="always")
@by_name(dst=NEURON_IN, acc=NEURON_OUT)
def _sigmoid(i, e, dst, ef, p, acc, L, per):
    acc.a[i] = 1.0 / (1.0 + math.exp(-(dst.z[i] + dst.b[i])))


_NODES = {"relu": _relu, "linear": _linear, "tanh": _tanh, "sigmoid": _sigmoid}


def _neuron_ends(kind, refs):
    for ref in refs:
        if not ref.set.kind.neuron:
            raise GraphError(f"{kind}: signal edges join neuron kinds (Neuron, Dual); {ref.label!r} is {ref.set.kind.name}")


class Synapse(EdgeKind):
    """Weighted synapses ``z_i += w_e a_j`` along explicit ``(pre, post)`` pairs (bonds, neuron clock).

    Parameters
    ----------
    w : float or array
        Weight of every synapse (dimensionless): one value, or one per pair in
        the order of ``pairs``.  Each edge set keeps its own copy in
        ``edgeset.data["w"]``, so one instance may serve several layers; a
        Simulation reads it when it is built (as every per-bond array), so
        build a new one after editing the weights.
    src_field : str
        Source field sent along the synapse: ``"a"`` (default) or, on duals,
        ``"gate"`` (the sensor).

    Connect it with ``pairs`` of ``(source index, destination index)`` into
    whole neuron sets; all-to-all is ``np.argwhere(np.ones((n_src, n_dst)))``.
    The destination gets the input accumulator ``z``; an :class:`Activation`
    on it turns ``z`` into its activation ``a``.
    """

    name = "synapse"
    connectivity = "bonds"
    clock = "neuron"
    symmetric = False
    writes = ("z",)
    dst_new = (INPUT,)
    pair = staticmethod(_synapse_pair)   # not a bound method: one compiled loop for every instance

    def __init__(self, w: float | np.typing.ArrayLike, src_field: str = "a") -> None:
        a = np.asarray(w, dtype=np.float64) if not isinstance(w, (int, float)) else np.float64(w)
        if not np.all(np.isfinite(a)):
            raise GraphError("Synapse: parameter w (dimensionless) must be finite")
        self.w = float(a) if np.ndim(a) == 0 else a.reshape(-1).copy()
        self.src_field = src_field
        self.src_reads = (src_field,)

    def check(self, src, dst, graph):
        _neuron_ends("Synapse", (src, dst))
        if src.set is dst.set:  # bonds within one set run both ways (springs); a synapse has a direction
            raise GraphError(f"Synapse: {src.label!r} -> {dst.label!r} joins a set to itself; recurrent synapses are not supported")
        if self.src_field not in src.set.fields:
            raise GraphError(f"Synapse: source {src.label!r} ({src.set.kind.name}) has no field {self.src_field!r} to send")

    def attach(self, edgeset):
        nb = edgeset.pairs.shape[0]
        if isinstance(self.w, np.ndarray) and self.w.size != nb:
            raise GraphError(f"Synapse on {edgeset.key}: w has {self.w.size} values for {nb} synapses")
        edgeset.data["w"] = np.array(np.broadcast_to(self.w, (nb,)), dtype=np.float64)

    def bond_arrays(self, edgeset):
        """Per-synapse weights ``(w,)`` of ``edgeset`` (dimensionless), in the order of its ``pairs``."""
        return (edgeset.data["w"],)

    def param_dict(self):
        return {"w": self.w if np.ndim(self.w) == 0 else float(np.mean(self.w))}

    def describe(self):
        return f"synapse({self.src_field})"


class Activation(EdgeKind):
    """The neuron's node update on the neuron clock: ``a = act(z + b)`` (self edge).

    Parameters
    ----------
    act : str
        ``"relu"``, ``"linear"``, ``"tanh"`` or ``"sigmoid"``.

    Connect it from a neuron set (or subset) to itself after the synapses into
    it; it allocates the input ``z`` and the bias ``b`` (dimensionless,
    default 0, a field of the node set: ``graph["h1"]["b"][:] = ...``).
    """

    name = "activation"
    connectivity = "self"
    clock = "neuron"
    symmetric = False
    dst_reads = ("z", "b")
    sets = ("a",)
    dst_new = (INPUT, BIAS)

    def __init__(self, act: str = "relu") -> None:
        if act not in ACTIVATIONS:
            raise GraphError(f"Activation: unknown activation {act!r}; choose one of {ACTIVATIONS}")
        self.act = act
        self.node = _NODES[act]

    def check(self, src, dst, graph):
        _neuron_ends("Activation", (dst,))

    def describe(self):
        return f"activation({self.act})"
