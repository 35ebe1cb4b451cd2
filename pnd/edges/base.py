"""Edge kinds: one interaction law each.

An edge kind declares what it reads and writes and supplies a small per-pair
(or per-node) function compiled by numba; the framework supplies the loop
(:mod:`pnd.solver.loops`).  To add a kind in your own file, subclass
:class:`EdgeKind`, fill in the declarations and write ``pair`` (see
``docs/extending.md``).

Per-pair function (connectivity ``"radius"`` and ``"bonds"``; gather form, the
destination ``i`` receives from the source ``j``)::

    pair(i, j, e, d, r, src, dst, ef, p, acc)

``d`` is the minimum-image separation ``x_dst[i] - x_src[j]`` as a tuple of
``dim`` floats (m), ``r = |d|`` (m), ``e`` the index of the entry in the
neighbour or bond list (index of the per-bond arrays ``ef``; ``-1`` for the
self pair), ``src``/``dst`` the
tuples of fields named by ``src_reads``/``dst_reads``, ``p`` the tuple of
parameters from :meth:`EdgeKind.params`, ``acc`` the tuple of destination
fields named by ``writes`` + ``sets``.

Optional Newton form, same signature, for a kind whose interaction is
antisymmetric (forces) or symmetric (density rates) between the two ends::

    pair_newton(i, j, e, d, r, src, dst, ef, p, acc)

adds the pair's contribution to *both* ``i`` and ``j`` (the ``acc`` arrays
belong to the one node set).  On an edge set from a whole node set to itself
the framework then visits each pair once instead of twice: on one thread
directly (:func:`pnd.solver.loops.newton_loop`), on several with a private
copy of the accumulators per thread (:func:`pnd.solver.loops.newton_loop_parallel`).
When every kind that shares a neighbour list has a Newton form, the list itself
holds each pair once (a half list, ``j > i``).  The gather ``pair`` stays the
definition (energy pass, edges between two sets).

Per-node function (connectivity ``"self"``)::

    node(i, e, dst, ef, p, acc, length, periodic)

with ``i`` the node index, ``e`` its position in the subset, and the box edge
``length`` (m) and ``periodic`` flags for minimum-image work.
"""
from __future__ import annotations

import math

from pnd.errors import GraphError

CONNECTIVITIES = ("bonds", "radius", "self", "dense")


def positive(kind: str, name: str, value, unit: str = "", allow_zero: bool = False) -> float:
    """``value`` as a float, or a GraphError naming the edge kind and parameter."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise GraphError(f"{kind}: parameter {name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise GraphError(f"{kind}: parameter {name} must be finite and {bound}{' ' + unit if unit else ''}, got {value!r}")
    return v


def finite(kind: str, name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise GraphError(f"{kind}: parameter {name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise GraphError(f"{kind}: parameter {name} must be finite, got {value!r}")
    return v


class EdgeKind:
    """Base of every edge kind.  Instances carry the law's parameters and kernels, nothing else.

    State lives on the edge set: whatever a kind computes for one edge set
    (rest lengths taken from the initial positions, per-bond arrays, a dense
    edge's torch ``Linear``, channel groups) goes into ``edgeset.data`` in
    :meth:`attach` and is read back from there (:meth:`bond_arrays`,
    :meth:`stiffness`, :meth:`edge_params` receive the edge set).  One
    instance may therefore be connected to several edge sets, e.g.
    ``law = Hooke(k=...)`` on two bond sets with different rest lengths.
    A kind whose kernel depends on the graph's dimension binds to it when
    first connected (the SPH kinds, :class:`pnd.heat.HeatConduction`); such
    an instance serves every edge set of graphs of that dimension and
    refuses another dimension.

    Class attributes (declarations)
    -------------------------------
    name : str
        Shown in plans and errors.
    connectivity : str
        ``"bonds"`` (static index pairs), ``"radius"`` (neighbours within
        ``cutoff``, rebuilt from positions), ``"self"`` (one node at a time),
        or ``"dense"`` (every source to every destination; signal edges).
    clock : str
        The clock the kind runs on: ``"physics"`` (every dt), ``"neuron"``
        (every ΔT), or the name of any other clock, whose stride the
        Simulation is given (``clocks={"slow": 10}``: every 10 ticks; e.g. a
        slow heat exchange or a sensor).  The passes of clocks other than
        physics run at the start of their ticks (:mod:`pnd.solver.runner`).
        :meth:`on_clock` puts one instance on another clock.
    src_reads, dst_reads : tuple of str
        Fields passed to the kernel, in this order.
    writes : tuple of str
        Destination accumulators the kernel adds into (zeroed each tick).
    sets : tuple of str
        Destination fields the kernel assigns (not zeroed).
    src_new, dst_new : tuple of Field
        Fields connecting this kind allocates on the source / destination
        set when missing (e.g. a tether's anchor, a temperature).
    symmetric : bool
        Between two different node sets, also run the reversed direction so
        both ends receive the interaction (pair forces, Newton's third law).
    include_self : bool
        On a radius edge from a set to itself, also visit the pair ``(i, i)``
        with ``r = 0`` (density summation's self term).
    """

    name = "edge"
    connectivity = "radius"
    clock = "physics"
    src_reads: tuple = ()
    dst_reads: tuple = ()
    writes: tuple = ()
    sets: tuple = ()
    src_new: tuple = ()
    dst_new: tuple = ()
    symmetric = True
    include_self = False
    pair = None
    pair_newton = None
    node = None
    energy_pair = None
    energy_node = None

    # -- what instances provide ----------------------------------------------
    @property
    def cutoff(self) -> float:
        """Interaction radius (m) of a radius edge kind."""
        raise NotImplementedError

    def params(self) -> tuple:
        """Parameters as a tuple of floats, in the order ``pair`` reads them."""
        return ()

    def edge_params(self, edgeset) -> tuple:
        """The ``p`` tuple the kernel of ``edgeset`` sees; :meth:`params` unless the parameters
        depend on the edge set's graph (e.g. its box)."""
        return self.params()

    def bond_arrays(self, edgeset) -> tuple:
        """Per-bond arrays in the order of ``edgeset.pairs`` (bonds); the
        scheduler reorders them into the CSR order the kernel sees as ``ef``."""
        return ()

    def node_arrays(self, edgeset) -> tuple:
        """Per-node arrays in subset order (self edges), seen as ``ef``."""
        return ()

    def check(self, src, dst, graph) -> None:
        """Extra validation when connected (raise GraphError); ``src``/``dst`` are NodeRefs."""

    def attach(self, edgeset) -> None:
        """Called once the edge set exists, before any field is read (e.g. to record anchors).

        Anything computed here for this edge set goes into ``edgeset.data``, never onto ``self``."""

    def prepare(self, edgeset) -> None:
        """Called when a Simulation is compiled, after fields are final."""

    def stiffness(self, edgeset) -> list:
        """Spring-like kinds: ``[(node set, per-node Σ k/m row (1/s^2))]`` for the springs criterion."""
        return []

    def limits(self, edgeset, ctx) -> list:
        """Other stability limits as :class:`pnd.limits.Limit` (acoustic, viscous, ...)."""
        return []

    def on_clock(self, name: str) -> "EdgeKind":
        """This instance on clock ``name`` (every edge set it is connected to); returns it, so that
        ``g.connect(a, "exchange", b, Kind(...).on_clock("slow"))`` reads as a declaration."""
        if not isinstance(name, str) or not name.isidentifier():
            raise GraphError(f"{self.name}: a clock is named by an identifier, got {name!r}")
        self.clock = name
        return self

    def describe(self) -> str:
        ps = ", ".join(f"{k}={v:g}" for k, v in self.param_dict().items())
        return f"{self.name}({ps})"

    def param_dict(self) -> dict:
        """Parameters by name with their values (for plans and docs)."""
        return {}

    def __repr__(self):
        return self.describe()
