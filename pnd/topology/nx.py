"""Export a scene to networkx: by node set (typed summary) or per entity."""
from __future__ import annotations


import numpy as np

from pnd.periodic import min_image_np


def to_networkx(graph, per_entity: bool = False):
    """A ``networkx.MultiDiGraph`` of the scene.

    Summary (default): one node per node set (attributes ``kind``, ``count``,
    ``fields``) and one edge per edge set from source to destination set (key =
    relation; attributes ``kind``, ``connectivity``, ``count``, ``subset_src``,
    ``subset_dst``).

    ``per_entity=True``: one node per particle or neuron, named
    ``(set, index)`` with attribute ``kind`` (and ``x`` for particles); bonds,
    self edges and dense signal edges become individual edges; radius edges
    are evaluated at the current positions (brute force, for small scenes).
    """
    import networkx as nx

    G = nx.MultiDiGraph()
    if not per_entity:
        for ns in graph.nodes.values():
            G.add_node(ns.name, kind=ns.kind.name, count=ns.n, fields=tuple(ns.fields), subsets={k: v.size for k, v in ns.subsets.items()})
        for es in graph.edges.values():
            G.add_edge(es.src.set.name, es.dst.set.name, key=es.rel, kind=es.law.name, connectivity=es.connectivity,
                       count=es.n_edges, subset_src=es.src.subset_name, subset_dst=es.dst.subset_name)
        return G
    for ns in graph.nodes.values():
        for i in range(ns.n):
            attrs = {"kind": ns.kind.name, "set": ns.name}
            if "x" in ns.fields:
                attrs["x"] = ns.fields["x"][i].copy()
            G.add_node((ns.name, i), **attrs)
    box = graph.box
    for es in graph.edges.values():
        s, d = es.src, es.dst
        rel = dict(key=es.rel, kind=es.law.name, connectivity=es.connectivity)
        if es.connectivity == "bonds":
            for a, b in es.pairs:
                G.add_edge((s.set.name, int(a)), (d.set.name, int(b)), **rel)
        elif es.connectivity == "self":
            idx = np.arange(d.set.n) if d.index is None else d.index
            for i in idx:
                G.add_edge((d.set.name, int(i)), (d.set.name, int(i)), **rel)
        elif es.connectivity == "dense":
            si = np.arange(s.set.n) if s.index is None else s.index
            di = np.arange(d.set.n) if d.index is None else d.index
            sg = np.arange(si.size) if es.data["src_groups"] is None else es.data["src_groups"]
            dg = np.arange(di.size) if es.data["dst_groups"] is None else es.data["dst_groups"]
            W = es.linear.weight.detach().numpy()
            for a, ca in zip(si, sg):
                for b, cb in zip(di, dg):
                    G.add_edge((s.set.name, int(a)), (d.set.name, int(b)), weight=float(W[cb, ca]), **rel)
        else:
            xs, xd = s.set.fields["x"], d.set.fields["x"]
            dx = min_image_np(xd[:, None, :] - xs[None, :, :], box.length, box.periodic, ties="up")
            r = np.sqrt((dx ** 2).sum(-1))
            close = r < es.law.cutoff
            if s.set is d.set:
                np.fill_diagonal(close, False)
            for b, a in zip(*np.nonzero(close)):
                G.add_edge((s.set.name, int(a)), (d.set.name, int(b)), **rel)
    return G
