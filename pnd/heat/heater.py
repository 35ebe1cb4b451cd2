"""Switched heaters and thermometers: the edge kinds through which neurons act on and sense heat.

* :class:`Heater`: a node whose gate is on receives a power ``P`` (W): its
  temperature rises at ``P g_i / (m_i c_p,i)`` (K/s) on top of conduction;
* :class:`Thermometer`: a node's reading ``(T_i - T_ref,i) / span`` (1), a
  dimensionless field a signal edge reads as the network's input
  (``pnd.Dense(src_field="reading")``), so that a network sees kelvins of
  deviation, not hundreds of kelvins of absolute temperature.

Both are self edges on the physics clock; a Dual (a particle that is also a
neuron) carries ``gate`` and can be heater and thermometer at once.
"""
from __future__ import annotations

import numpy as np

from pnd.edges.base import EdgeKind, positive
from pnd.edges.layout import by_name
from pnd.errors import GraphError
from pnd.field import Field
from pnd.heat.conduction import DTDT
from pnd.jit import njit

READING = Field("reading", (), role="state", default=0.0, unit="1",
                doc="thermometer reading (T - T_ref) / span, written every tick by a Thermometer edge")


@njit(inline="always")
@by_name(dst=("m", "cp", "gate"), acc=("dTdt",), p=("power",))
def _heater_node(i, e, dst, ef, p, acc, L, per):
    g = dst.gate[i]
    if g != 0.0:
        acc.dTdt[i] += p.power * g / (dst.m[i] * dst.cp[i])


@njit(inline="always")
@by_name(dst=("T",), ef=("T_ref",), acc=("reading",), p=("span",))
def _thermometer_node(i, e, dst, ef, p, acc, L, per):
    # ef: the reference temperature (K) per node, p: the span (K)
    acc.reading[i] = (dst.T[i] - ef.T_ref[e]) / p.span


def _needs_heat(kind, dst):
    for name, unit in (("T", "K"), ("cp", "J/(kg K)")):
        if name not in dst.set.fields:
            raise GraphError(f"{kind}: node set {dst.label!r} has no {name!r} ({unit}); connect a heat edge or "
                             f"call pnd.heat.set_material first")


class Heater(EdgeKind):
    """Heating power ``power * g_i`` (W) into every node, with ``g`` a per-node field (the gate, 0/1).

    Parameters
    ----------
    power : float
        Power (W; W/m in 2D, whose masses are per metre of depth) a node
        receives at ``g = 1``; > 0.
    field : str
        The per-node field that switches the heater: ``"gate"`` (a dual's
        motor command, default) or ``"a"`` (the raw activation).

    Adds ``power g_i / (m_i c_p,i)`` to ``dTdt`` (K/s): the node set needs
    ``T`` and ``cp`` (a heat edge or :func:`pnd.heat.set_material`).  The
    heat added per tick is ``dt sum_i power g_i`` (J), exactly: the test of
    this kind checks it against ``heat_content``.
    """

    name = "heater"
    connectivity = "self"
    writes = ("dTdt",)
    dst_new = (DTDT,)
    node = staticmethod(_heater_node)

    def __init__(self, power: float, field: str = "gate") -> None:
        self.power = positive("Heater", "power", power, "W")
        self.field = str(field)
        self.dst_reads = ("m", "cp", self.field)

    def check(self, src, dst, graph):
        if self.field not in dst.set.fields:
            raise GraphError(f"Heater: node set {dst.label!r} ({dst.set.kind.name}) has no field {self.field!r} "
                             f"to switch the heater")
        _needs_heat("Heater", dst)

    def params(self):
        return (self.power,)

    def param_dict(self):
        return {"power": self.power}

    def describe(self):
        return f"heater(power={self.power:g} W, switch={self.field})"


class Thermometer(EdgeKind):
    """Writes ``reading_i = (T_i - T_ref,i) / span`` (1) every tick.

    Parameters
    ----------
    T_ref : float or array
        Reference temperature (K): one number, or one per node of the edge
        set (in subset order), e.g. a target temperature profile.
    span : float
        Temperature difference (K) that reads as 1; > 0.

    The reading is taken with the tick's other edges, from the temperature
    they see (after the first half step of the tick), so it lags the end of
    the tick by ``dt/2 dT/dt``.
    """

    name = "thermometer"
    connectivity = "self"
    dst_reads = ("T",)
    sets = ("reading",)
    dst_new = (READING,)
    node = staticmethod(_thermometer_node)

    def __init__(self, T_ref, span: float = 1.0) -> None:
        ref = np.asarray(T_ref, dtype=np.float64)
        if ref.ndim > 1 or not np.all(np.isfinite(ref)):
            raise GraphError(f"Thermometer: T_ref must be a finite temperature (K) or a 1-D array of them, got {T_ref!r}")
        self.T_ref = ref
        self.span = positive("Thermometer", "span", span, "K")

    def check(self, src, dst, graph):
        n = dst.set.n if dst.index is None else int(np.size(dst.index))
        if self.T_ref.ndim == 1 and self.T_ref.size != n:
            raise GraphError(f"Thermometer: T_ref has {self.T_ref.size} values for the {n} nodes of {dst.label!r}")
        _needs_heat("Thermometer", dst)

    def node_arrays(self, edgeset):
        idx = edgeset.dst.index
        n = edgeset.dst.set.n if idx is None else int(np.size(idx))
        return (np.broadcast_to(self.T_ref, (n,)).astype(np.float64),)

    def params(self):
        return (self.span,)

    def param_dict(self):
        return {"span": self.span}

    def describe(self):
        ref = f"{float(self.T_ref):g} K" if self.T_ref.ndim == 0 else f"{self.T_ref.size} values"
        return f"thermometer(T_ref={ref}, span={self.span:g} K)"


__all__ = ["Heater", "Thermometer", "READING"]
