"""An edge set bound to its loop, its connectivity and its arrays: ready to call every tick."""
from __future__ import annotations

import numpy as np

from pnd.solver.loops import csr_from_pairs, csr_loop, newton_loop, newton_loop_parallel, node_loop


def _plain(fn):
    """The function itself: a dispatcher stored as a class attribute reads back as a new
    bound method per instance, which would defeat the loop cache (a recompile per edge set)."""
    return getattr(fn, "__func__", fn)


class Direction:
    """One destination-major pass of an edge set: ``dst`` receives from ``src``."""

    def __init__(self, es, src, dst, rc2, ef, offsets=None, indices=None, nlist=None, periodic=None):
        self.es, self.src, self.dst = es, src, dst
        self.periodic = periodic
        self._plain = None
        self.rc2 = rc2
        self.ef = ef
        self.offsets, self.indices, self.nlist = offsets, indices, nlist
        self._full = None  # bonds held once: (offsets, indices, ef) of both ends, for on-request passes

    @property
    def half(self) -> bool:
        """The list holds each pair once, in the row of its lower index."""
        return self.nlist.half if self.nlist is not None else self._full is not None

    def csr(self):
        """``(offsets, indices, plain)`` now (a neighbour rebuild replaces the arrays)."""
        if self.nlist is not None:
            return self.nlist.offsets, self.nlist.indices, self.nlist.plain
        return self.offsets, self.indices, self.plain

    def build_offsets(self):
        """The row offsets of the list's build (every entry within cutoff + skin, before any tightening):
        what the threaded Newton loop splits its blocks by, so that tightening leaves the split, and with
        it the order of every addition, as it was."""
        if self.nlist is not None:
            v = self.nlist.verlet_offsets
            return self.nlist.offsets if v is None else v
        return self.offsets

    @property
    def plain(self):
        """Bonds: every row plain (no minimum image) where no axis is periodic, none otherwise: stored
        positions are never wrapped, so a bond across a periodic face keeps its box-length difference."""
        if self.nlist is not None:
            return self.nlist.plain
        n = self.offsets.shape[0] - 1
        if self._plain is None or self._plain.shape[0] != n:
            self._plain = np.full(n, 0 if self.periodic.any() else 1, dtype=np.uint8)
        return self._plain

    def full(self):
        """``(offsets, indices, ef)`` with every pair at both ends (a gather pass on request, e.g. energy)."""
        if self.nlist is not None:
            return self.nlist.full() + (self.ef,)
        return self._full if self._full is not None else (self.offsets, self.indices, self.ef)

    def hold_once(self, pairs, arrays, n_dst):
        """Keep each bond once, in the row of its lower end (the full lists stay for :meth:`full`)."""
        self._full = (self.offsets, self.indices, self.ef)
        lo, hi = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
        self.offsets, self.indices, order = csr_from_pairs(np.asarray(hi, np.int64), np.asarray(lo, np.int64), n_dst)
        self.ef = tuple(a[order] for a in arrays)


class CompiledEdge:
    """The callables of one physics edge set (force pass and, on request, energy pass)."""

    def __init__(self, es, graph, parallel, nlists, skin, list_cutoff=None):
        self.es = es
        law = es.law
        self.dim = graph.dim
        self.L = graph.box.length.copy()
        self.per = graph.box.periodic_mask
        self.periodic = bool(np.any(self.per))  # without a periodic axis every row is plain: one row variant
        self.p = tuple(float(v) for v in law.edge_params(es))
        self.directions: list[Direction] = []
        s, d = es.src.set, es.dst.set
        same = s is d
        conn = law.connectivity
        self.parallel = parallel(d.n)
        if conn == "bonds":
            pairs = es.pairs
            arrays = tuple(np.ascontiguousarray(a, dtype=np.float64) for a in law.bond_arrays(es))
            bid = np.arange(pairs.shape[0])
            if same:
                self._add_bonds(s, d, np.concatenate([pairs[:, 0], pairs[:, 1]]),
                                np.concatenate([pairs[:, 1], pairs[:, 0]]), np.concatenate([bid, bid]), arrays)
                if self.newton(self.directions[-1]):  # each bond once: the loop needs no j > i test
                    self.directions[-1].hold_once(pairs, arrays, d.n)
            else:
                self._add_bonds(s, d, pairs[:, 0], pairs[:, 1], bid, arrays)
                if law.symmetric:
                    self._add_bonds(d, s, pairs[:, 1], pairs[:, 0], bid, arrays)
        elif conn == "radius":
            from pnd.solver.neighbour_plan import list_ends, plan_lists

            rc = float(law.cutoff)
            if list_cutoff is None:  # an edge set compiled on its own: lists of its own
                lists, list_cutoff = plan_lists([es], parallel, skin)
                for k, v in lists.items():
                    nlists.setdefault(k, v)
            for a, b in list_ends(es):
                # the neighbour planner chose the list (shared by kinds with close cutoffs, each testing
                # its own cutoff in the loop; the reverse of a list transposed; half or full)
                key = (a.name, b.name, list_cutoff(rc, a.name, b.name))
                self.directions.append(Direction(es, a, b, rc * rc, (), nlist=nlists[key]))
        elif conn == "self":
            self.idx = np.arange(d.n, dtype=np.int64) if es.dst.index is None else es.dst.index
            self.ef = tuple(np.ascontiguousarray(a, dtype=np.float64) for a in law.node_arrays(es))
        self.conn = conn
        self.calls = None  # bind() makes them

    def _add_bonds(self, s, d, src_idx, dst_idx, bid, arrays):
        off, ind, order = csr_from_pairs(np.asarray(src_idx, np.int64), np.asarray(dst_idx, np.int64), d.n)
        ef = tuple(a[bid[order]] for a in arrays)
        self.directions.append(Direction(self.es, s, d, np.inf, ef, offsets=off, indices=ind, periodic=self.per))

    def bind(self):
        """Make ``calls`` (the per-tick callables) and ``calls_1`` (the same on one thread: the serial
        loops, for a run with one numba thread)."""
        self.calls = self._make_calls(self.parallel)
        self.calls_1 = self._make_calls(False) if self.parallel else self.calls

    def _make_calls(self, parallel):
        law = self.es.law
        if self.conn == "self":
            ns = self.es.dst.set
            dst = tuple(ns.fields[f] for f in law.dst_reads)
            acc = tuple(ns.fields[f] for f in tuple(law.writes) + tuple(law.sets))
            loop = node_loop(_plain(law.node), parallel)
            idx, L, per, ef, p = self.idx, self.L, self.per, self.ef, self.p
            return [lambda: loop(idx, L, per, dst, ef, p, acc)]
        return [self._bind_direction(dr, law.pair, tuple(law.writes) + tuple(law.sets), parallel=parallel)
                for dr in self.directions]

    def newton(self, dr) -> bool:
        """Whether direction ``dr`` visits each pair once (:func:`pnd.solver.neighbour_plan.visits_pairs_once`)."""
        from pnd.solver.neighbour_plan import visits_pairs_once

        return visits_pairs_once(self.es, dr.src, dr.dst, self.parallel)

    def _bind_direction(self, dr, fn, acc_names, acc=None, parallel=None):
        law = self.es.law
        parallel = self.parallel if parallel is None else parallel
        s, d = dr.src, dr.dst
        newton = acc is None and _plain(fn) is _plain(law.pair) and self.newton(dr)
        half = dr.half
        if half and acc is None and not newton:  # pragma: no cover - the neighbour planner makes half lists only for Newton users
            raise RuntimeError(f"edge set {self.es.key}: a gather pass cannot run over a half list (each pair held once)")
        if newton and parallel:
            return self._bind_newton_parallel(dr, tuple(d.fields[f] for f in acc_names))
        if newton:
            loop = newton_loop(_plain(law.pair), _plain(law.pair_newton), self.dim, bool(law.include_self), half,
                               self.periodic)
        else:
            loop = csr_loop(_plain(fn), self.dim, parallel, bool(law.include_self and s is d), self.periodic)
        xs, xd = self._positions(s), self._positions(d)
        src = tuple(s.fields[f] for f in law.src_reads)
        dst = tuple(d.fields[f] for f in law.dst_reads)
        if acc is None:
            acc = tuple(d.fields[f] for f in acc_names)
        L, per, rc2, ef, p = self.L, self.per, dr.rc2, dr.ef, self.p
        if half and not newton:  # an on-request gather (energy): both ends of every pair, now
            off, ind, ef = dr.full()
            none = np.zeros(off.shape[0] - 1, dtype=np.uint8)  # minimum images everywhere: no plain rows known
            return lambda: loop(xd, xs, L, per, off, ind, none, rc2, src, dst, ef, p, acc)
        if dr.nlist is not None:
            nl = dr.nlist
            return lambda: loop(xd, xs, L, per, nl.offsets, nl.indices, nl.plain, rc2, src, dst, ef, p, acc)
        off, ind, plain = dr.offsets, dr.indices, dr.plain
        return lambda: loop(xd, xs, L, per, off, ind, plain, rc2, src, dst, ef, p, acc)

    def _positions(self, ns):
        """``x`` of ``ns`` (m), or zeros for a set without positions (neurons on a synapse's bonds: the
        pair function sees ``d = 0``, ``r = 0`` and ignores them), so one loop serves both."""
        return ns.fields["x"] if "x" in ns.fields else np.zeros((ns.n, self.dim))

    def _bind_newton_parallel(self, dr, acc):
        import numba

        law = self.es.law
        s = dr.src
        T = max(1, numba.get_num_threads())
        loop = newton_loop_parallel(_plain(law.pair), _plain(law.pair_newton), self.dim, bool(law.include_self), len(acc),
                                    dr.half, self.periodic)
        # one private copy of every accumulator per further thread (the first writes acc): a pair writes both ends
        bufs = tuple(np.zeros((T - 1,) + a.shape, dtype=a.dtype) for a in acc)
        assert all(a.flags.c_contiguous for a in acc)  # fields are allocated contiguous: the sum reshapes them
        xs = s.fields["x"]
        src = tuple(s.fields[f] for f in law.src_reads)
        dst = tuple(s.fields[f] for f in law.dst_reads)
        L, per, rc2, ef, p = self.L, self.per, dr.rc2, dr.ef, self.p

        def call():
            off, ind, plain = dr.csr()  # read per call: a neighbour rebuild replaces the arrays
            loop(xs, xs, L, per, off, ind, plain, rc2, src, dst, ef, p, acc, bufs, dr.build_offsets())

        return call

    def energy(self) -> float:
        """Potential energy (J) of this edge set, or NaN if the kind defines none."""
        law = self.es.law
        if self.conn == "self":
            if law.energy_node is None:
                return float("nan")
            ns = self.es.dst.set
            e = np.zeros(ns.n)
            dst = tuple(ns.fields[f] for f in law.dst_reads)
            node_loop(_plain(law.energy_node), False)(self.idx, self.L, self.per, dst, self.ef, self.p, (e,))
            return float(e.sum())
        if law.energy_pair is None:
            return float("nan")
        total = 0.0
        for dr in self.directions:
            e = np.zeros(dr.dst.n)
            self._bind_direction(dr, law.energy_pair, (), acc=(e,))()
            total += e.sum()
        return float(total)
