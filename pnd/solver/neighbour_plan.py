"""The neighbour planner: which radius edge sets share a list, and which lists are half lists.

Decided from the edge sets' declarations alone, before any loop is bound, so that
every list is built once with its final shape (:class:`pnd.solver.compiled.CompiledEdge`
only looks its lists up).
"""
from __future__ import annotations

from pnd.solver import neighbours as N  # looked up per call (tests swap the list types)

LIST_SHARE = 1.25
"""Radius edges between the same two node sets share one neighbour list when their cutoffs are within
this factor of the largest of the group (each kind still tests its own cutoff in the pair loop)."""


def list_cutoffs(edge_sets):
    """``f(rc, a, b) -> list cutoff`` (m): the cutoff of the shared list that serves cutoff ``rc`` on ``(a, b)``."""
    cuts: dict[frozenset, list] = {}
    for es in edge_sets:
        if es.connectivity != "radius":
            continue
        cuts.setdefault(frozenset((es.src.set.name, es.dst.set.name)), []).append(float(es.law.cutoff))
    groups = {}
    for pair, cs in cuts.items():
        heads = []
        for c in sorted(set(cs), reverse=True):
            head = next((h for h in heads if c * LIST_SHARE >= h), None)
            if head is None:
                heads.append(c)
                head = c
            groups[(pair, c)] = head
    return lambda rc, a, b: groups[(frozenset((a, b)), float(rc))]


def visits_pairs_once(es, src, dst, parallel: bool) -> bool:
    """Whether the pass of ``es`` from node set ``src`` into ``dst`` visits each pair once
    (:func:`pnd.solver.loops.newton_loop`): the kind has a ``pair_newton``, the edge set joins one
    whole node set to itself and, on several threads (``parallel``), writes at most three
    accumulators (the threaded pass has per-thread views for 1-3)."""
    law = es.law
    if not (getattr(law, "pair_newton", None) is not None and src is dst
            and es.src.index is None and es.dst.index is None):
        return False
    return not (parallel and len(law.writes) + len(law.sets) > 3)


def list_ends(es):
    """The ``(src, dst)`` node sets of the passes of radius edge set ``es``."""
    s, d = es.src.set, es.dst.set
    return [(s, d)] + ([(d, s)] if (es.law.symmetric and s is not d) else [])


def plan_lists(edge_sets, parallel, skin: float):
    """``({(src, dst, list cutoff): list}, f)`` for the radius edge sets among ``edge_sets`` (in their
    run order), ``f`` as from :func:`list_cutoffs`.  ``parallel(n)`` says whether a set of ``n``
    destinations runs threaded; ``skin`` is a fraction of the list cutoff.  The reverse of an
    existing list between two sets is its transpose; a list of one set with itself whose every
    user visits each pair once holds each pair once (a half list)."""
    lc = list_cutoffs(edge_sets)
    keys, once = {}, {}
    for es in edge_sets:
        if es.connectivity != "radius":
            continue
        rc = float(es.law.cutoff)
        for a, b in list_ends(es):
            key = (a.name, b.name, lc(rc, a.name, b.name))
            keys.setdefault(key, (a, b))
            once.setdefault(key, []).append(visits_pairs_once(es, a, b, parallel(es.dst.set.n)))
    lists = {}
    for key, (a, b) in keys.items():
        rev = (key[1], key[0], key[2])
        if a is not b and rev in lists and isinstance(lists[rev], N.NeighbourList):
            lists[key] = N.TransposedList(lists[rev])
        else:
            lists[key] = N.NeighbourList(key[2], skin, same=a is b, parallel=parallel(b.n),
                                       half=a is b and all(once[key]))
    return lists, lc
