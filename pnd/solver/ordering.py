"""Order edge sets inside a tick from what they read and write."""
from __future__ import annotations



from pnd.errors import PlanError


def edge_io(es):
    """``(reads, writes)`` of an edge set as sets of ``(node set, field)``, both directions."""
    law = es.law
    ends = [(es.src.set.name, es.dst.set.name)]
    if law.symmetric and law.connectivity in ("bonds", "radius") and es.src.set is not es.dst.set:
        ends.append((es.dst.set.name, es.src.set.name))
    reads, writes = set(), set()
    for s, d in ends:
        reads |= {(s, f) for f in law.src_reads} | {(d, f) for f in law.dst_reads}
        writes |= {(d, f) for f in tuple(law.writes) + tuple(law.sets)}
    return reads, writes


def order_edges(edge_sets: list) -> list:
    """Edge sets sorted so every writer of a field runs before its readers.

    A field that the reader also writes itself creates no constraint (it is
    an accumulator they share).  Ties keep the order in which the scene
    connected them.  A cycle (A reads
    what B writes and B what A writes) raises a PlanError naming both.
    """
    import networkx as nx

    io = [edge_io(es) for es in edge_sets]
    g = nx.DiGraph()
    g.add_nodes_from(range(len(edge_sets)))
    for a, (_, wa) in enumerate(io):
        for b, (rb, wb) in enumerate(io):
            if a != b and (wa & (rb - wb)):
                g.add_edge(a, b)
    try:
        order = list(nx.lexicographical_topological_sort(g))
    except nx.NetworkXUnfeasible:
        cyc = nx.find_cycle(g)
        names = [str(edge_sets[a].key) for a, _ in cyc]
        raise PlanError(f"edge sets read each other's outputs in a cycle: {' -> '.join(names)}") from None
    return [edge_sets[i] for i in order]
