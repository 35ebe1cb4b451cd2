"""``draw_graph``: the particle–neuron graph (paper Fig. 2b) with matplotlib.

Left, the particles at their positions (fluid, duals, other particles) with
their physical edges (bonds, neighbour pairs); right, the network: the duals
as the input column (what they sense), the hidden neuron sets in layers by
depth, the duals again as the output column (what they are told).  Edge sets
are coloured one colour each and named in the legend; self edges (tethers,
drives) ring their nodes.  Large scenes are sampled per node set.
"""
from __future__ import annotations

import os

import numpy as np

from pnd.io.frame import _graph
from pnd.periodic import min_image_np
from pnd.extras import require
from pnd.viz.scene import VizError

NODE_STYLE = {  # kind -> (colour, label)
    "fluid": ("#4a90d9", "fluid particles"),
    "dual": ("#e8883a", "particle–neuron duals (membrane)"),
    "neuron": ("#59a14f", "hidden neurons"),
    "solid": ("#9c755f", "solid particles"),
    "wall": ("#555555", "wall particles"),
}
# One colour per edge set, far apart from each other (the flagship has 16 edge sets) and from the node
# colours above (after Trubetskoy's "20 distinct colours", moved apart where two were close)
# (pairwise RGB distance >= 80, >= 55 from every node colour; tests/viz/test_pictures.py)
EDGE_COLOURS = ["#e6194b", "#911eb4", "#000075", "#9a6324", "#46c8c8", "#f032e6", "#b0b000", "#000000",
                "#800000", "#008080", "#a0a0a0", "#00d070", "#aaaaff", "#ffc890", "#ff80c0", "#3060ff"]


def _sample(n, k, spread=False):
    if n <= k:
        return np.arange(n)
    if spread:  # neurons: evenly over the layer
        return np.unique(np.linspace(0, n - 1, k).round().astype(np.int64))
    return np.sort(np.random.default_rng(0).choice(n, size=k, replace=False))  # particles: a fixed random sample


def sampled_networkx(graph, max_per_set: int = 60, max_neurons: int = 12):
    """A per-entity networkx export (same schema as ``graph.to_networkx(per_entity=True)``) of a sample.

    At most ``max_per_set`` particles and ``max_neurons`` neurons of each node
    set, evenly spread over the set's indices; only edges between sampled
    nodes are kept (neighbour pairs are found among the sample).  The graph
    attribute ``sampled`` maps each set to ``(shown, total)``.
    """
    import networkx as nx

    G = nx.MultiDiGraph()
    keep = {}
    for ns in graph.nodes.values():
        k = max_neurons if "x" not in ns.fields else max_per_set
        idx = _sample(ns.n, k, spread="x" not in ns.fields)
        keep[ns.name] = idx
        for i in idx:
            attrs = {"kind": ns.kind.name, "set": ns.name}
            if "x" in ns.fields:
                attrs["x"] = ns.fields["x"][i].copy()
            G.add_node((ns.name, int(i)), **attrs)
    G.graph["sampled"] = {n: (int(keep[n].size), graph.nodes[n].n) for n in keep}
    box = graph.box
    for es in graph.edges.values():
        s, d = es.src, es.dst
        rel = dict(key=es.rel, kind=es.law.name, connectivity=es.connectivity)
        ks, kd = keep[s.set.name], keep[d.set.name]
        if es.connectivity == "bonds":
            ok = np.isin(es.pairs[:, 0], ks) & np.isin(es.pairs[:, 1], kd)
            for a, b in es.pairs[ok]:
                G.add_edge((s.set.name, int(a)), (d.set.name, int(b)), **rel)
        elif es.connectivity == "self":
            idx = np.arange(d.set.n) if d.index is None else d.index
            for i in np.intersect1d(idx, kd):
                G.add_edge((d.set.name, int(i)), (d.set.name, int(i)), **rel)
        elif es.connectivity == "dense":
            data = es.data  # per edge set: a kind instance may serve several edge sets
            si = np.arange(s.set.n) if s.index is None else s.index
            di = np.arange(d.set.n) if d.index is None else d.index
            sg = np.arange(si.size) if data.get("src_groups") is None else data["src_groups"]
            dg = np.arange(di.size) if data.get("dst_groups") is None else data["dst_groups"]
            lin = data.get("linear")
            W = lin.weight.detach().numpy() if lin is not None else np.zeros((dg.max() + 1, sg.max() + 1))
            ms, md = np.isin(si, ks), np.isin(di, kd)
            for a, ca in zip(si[ms], sg[ms]):
                for b, cb in zip(di[md], dg[md]):
                    G.add_edge((s.set.name, int(a)), (d.set.name, int(b)), weight=float(W[cb, ca]), **rel)
        else:
            xs, xd = s.set.fields["x"][ks], d.set.fields["x"][kd]
            dx = xd[:, None, :] - xs[None, :, :]
            dx = min_image_np(dx, box.length, box.periodic, ties="up")
            r = np.sqrt((dx ** 2).sum(-1))
            close = r < es.law.cutoff
            if s.set is d.set:
                np.fill_diagonal(close, False)
            for b, a in zip(*np.nonzero(close)):
                G.add_edge((s.set.name, int(ks[a])), (d.set.name, int(kd[b])), **rel)
    return G


def _layers(G, sets):
    """Column of every neuron-only set: 1 + the longest signal path from a positioned (dual) set."""
    dense = {}
    for u, v, d in G.edges(data=True):
        if d.get("connectivity") == "dense":
            dense.setdefault((u[0], v[0]), True)
    depth = {s: 0 for s, info in sets.items() if info["has_x"]}
    hidden = [s for s, info in sets.items() if not info["has_x"]]
    for _ in range(len(hidden) + 1):
        for (a, b) in dense:
            if b in hidden and a in depth:
                nd = depth[a] + 1
                if depth.get(b, 0) < nd and nd <= len(hidden):
                    depth[b] = nd
    return {s: depth.get(s, 1) for s in hidden}


def draw_graph(obj, path, max_per_set: int = 60, max_neurons: int = 12, size=None, dpi=120, title=None,
               physical_axes=(0, 1)):
    """Draw the particle–neuron graph of a Graph, Simulation or networkx export into a PNG; returns the path.

    ``obj``: a scene (exported with ``to_networkx(per_entity=True)`` when it has
    at most ``max_per_set`` particles and ``max_neurons`` neurons per set,
    else :func:`sampled_networkx`) or an already exported per-entity
    ``networkx`` graph.  ``physical_axes`` picks the two coordinates of the
    particle panel (3D scenes are projected).  ``size`` (inches): default 13
    wide and tall enough for the picture and its legend below it; a given
    size keeps the legend inside it by shrinking the picture.
    """
    FigureCanvasAgg = require("matplotlib.backends.backend_agg", "pnd.viz.draw_graph").FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    if hasattr(obj, "nodes") and hasattr(obj, "edges") and hasattr(obj, "add_edge"):
        G, box = obj, None
    else:
        g = _graph(obj)
        box = g.box
        big = any(ns.n > (max_neurons if "x" not in ns.fields else max_per_set) for ns in g.nodes.values())
        G = sampled_networkx(g, max_per_set, max_neurons) if big else g.to_networkx(per_entity=True)
    if G.number_of_nodes() == 0:
        raise VizError("draw_graph: the graph has no nodes")
    if any("set" not in d or "kind" not in d for _, d in G.nodes(data=True)):
        raise VizError("draw_graph: give a scene or a per-entity export (to_networkx(per_entity=True)); this graph's nodes lack 'set'/'kind'")

    sets = {}
    for n, d in G.nodes(data=True):
        info = sets.setdefault(d["set"], {"kind": d["kind"], "nodes": [], "has_x": "x" in d})
        info["nodes"].append(n)
    # -- physical panel: positions scaled into [0, 1] x [0, h]
    xs_ = [np.asarray(G.nodes[n]["x"], float) for s in sets.values() if s["has_x"] for n in s["nodes"]]
    allx = np.array(xs_) if xs_ else np.zeros((0, 2))
    if box is not None and allx.size:  # draw the periodic box wrapped, as the scene looks
        for a_ in range(box.dim):
            if box.periodic[a_]:
                allx[:, a_] = box.lo[a_] + np.mod(allx[:, a_] - box.lo[a_], box.length[a_])
    pos_phys = {}
    if allx.size:
        ax0, ax1 = physical_axes
        dimx = allx.shape[1]
        P = np.column_stack([allx[:, ax0], allx[:, ax1] if dimx > 1 else np.zeros(len(allx))])
        lo, hi = P.min(0), P.max(0)
        span = max(float((hi - lo).max()), 1e-300)
        span_ = span
        k = 0
        for s in sets.values():
            if s["has_x"]:
                for n in s["nodes"]:
                    q = (P[k] - lo) / span
                    pos_phys[n] = (q[0], q[1])
                    k += 1
        phys_h = float((hi - lo)[1] / span) if span > 0 else 1.0
    else:
        phys_h, span_ = 1.0, 1.0
    phys_h = max(phys_h, 0.3)
    # -- network panel columns
    layers = _layers(G, sets)
    n_layers = max(layers.values()) if layers else 0
    x0 = 1.35
    colw = 0.55
    col_of = {}
    inputs = [s for s, i in sets.items() if i["has_x"] and s in {u[0] for u, v, d in G.edges(data=True) if d.get("connectivity") == "dense"}]
    outputs = [s for s, i in sets.items() if i["has_x"] and s in {v[0] for u, v, d in G.edges(data=True) if d.get("connectivity") == "dense"}]
    pos_in, pos_out, pos_hidden = {}, {}, {}

    def column(nodes, x, store):
        m = len(nodes)
        ys = np.linspace(phys_h, 0.0, m) if m > 1 else np.array([phys_h / 2])
        if m > 1 and m < 8:  # few nodes: centre them with a fixed pitch
            pitch = min(phys_h / (m - 1), 0.12)
            ys = phys_h / 2 + pitch * ((m - 1) / 2 - np.arange(m))
        for n, y in zip(nodes, ys):
            store[n] = (x, y)

    def order(nodes):
        if nodes and "x" in G.nodes[nodes[0]]:
            return sorted(nodes, key=lambda n: tuple(np.asarray(G.nodes[n]["x"]).tolist()))
        return sorted(nodes, key=lambda n: n[1])

    in_nodes = [n for s in inputs for n in order(sets[s]["nodes"])]
    out_nodes = [n for s in outputs for n in order(sets[s]["nodes"])]
    if in_nodes:
        column(in_nodes, x0, pos_in)
    for L in range(1, n_layers + 1):
        hs = [s for s, l in layers.items() if l == L]
        column([n for s in hs for n in order(sets[s]["nodes"])], x0 + L * colw, pos_hidden)
        for s in hs:
            col_of[s] = x0 + L * colw
    x_out = x0 + (n_layers + 1) * colw
    if out_nodes:
        column(out_nodes, x_out, pos_out)

    fig = Figure(figsize=size or (13, 5), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    ax.set_axis_off()
    # -- edges
    keys = list(dict.fromkeys((u[0], r, v[0], d.get("kind"), d.get("connectivity")) for u, v, r, d in G.edges(keys=True, data=True)))
    colour = {k: EDGE_COLOURS[i % len(EDGE_COLOURS)] for i, k in enumerate(keys)}
    handles = []
    drawn = set()
    box_L = None if box is None else box.length
    segs = {k: [] for k in keys}
    selfs = {k: [] for k in keys}
    for u, v, r, d in G.edges(keys=True, data=True):
        k = (u[0], r, v[0], d.get("kind"), d.get("connectivity"))
        if d.get("connectivity") == "dense":
            a = pos_in.get(u) or pos_hidden.get(u)
            b = pos_out.get(v) or pos_hidden.get(v)
            if a is not None and b is not None:
                segs[k].append((a, b))
        elif u == v:
            if u in pos_phys:
                selfs[k].append(pos_phys[u])
        elif u in pos_phys and v in pos_phys:
            if box_L is not None:  # skip edges drawn across a periodic boundary (positions are wrapped)
                du = np.asarray(G.nodes[u]["x"]) - np.asarray(G.nodes[v]["x"])
                du = min_image_np(du, box_L, box.periodic)  # the bond's true vector
                pu, pv_ = np.asarray(pos_phys[u]), np.asarray(pos_phys[v])
                if np.abs(pu - pv_).max() * span_ > 1.5 * np.abs(du).max() + 1e-300:
                    continue
            segs[k].append((pos_phys[u], pos_phys[v]))
    from matplotlib.collections import LineCollection

    for k in keys:
        rel = k[1]
        lab = f"{k[0]} → {k[2]}: {rel} ({k[3]}" + ("" if k[3] == k[4] else f", {k[4]}") + ")"
        if segs[k]:
            dense = k[4] == "dense"
            lc = LineCollection(segs[k], colors=colour[k], linewidths=0.5 if dense else 1.2, alpha=0.35 if dense else 0.8, zorder=1)
            ax.add_collection(lc)
            handles.append(Line2D([], [], color=colour[k], lw=2, label=lab))
        if selfs[k]:
            q = np.array(selfs[k])
            ax.scatter(q[:, 0], q[:, 1], s=140, facecolors="none", edgecolors=colour[k], linewidths=1.0, zorder=2)
            handles.append(Line2D([], [], color=colour[k], marker="o", markerfacecolor="none", markersize=10, lw=0, label=lab + " (ring)"))
    # -- nodes
    kinds_seen = []
    for store, size_pt in ((pos_phys, 40), (pos_in, 45), (pos_out, 45), (pos_hidden, 60)):
        for n, (x, y) in store.items():
            kd = G.nodes[n]["kind"]
            if kd not in kinds_seen:
                kinds_seen.append(kd)
    for kd in kinds_seen:
        c, lab = NODE_STYLE.get(kd, ("#bbbbbb", kd))
        for store, s_pt in ((pos_phys, 36), (pos_in, 45), (pos_out, 45), (pos_hidden, 70)):
            q = np.array([p for n, p in store.items() if G.nodes[n]["kind"] == kd]).reshape(-1, 2)
            if q.size:
                ax.scatter(q[:, 0], q[:, 1], s=s_pt, c=c, edgecolors="black", linewidths=0.4, zorder=3)
        handles.insert(kinds_seen.index(kd), Line2D([], [], color=c, marker="o", markeredgecolor="black", lw=0, markersize=9, label=lab))
    # -- captions
    top = phys_h + 0.1
    if pos_phys:
        ax.text(0.5, top + 0.08, "particles (physical space)", ha="center", fontsize=11, weight="bold")
    if in_nodes:
        ax.text(x0, top, "\n".join(inputs) + "\n(input)", ha="center", va="bottom", fontsize=9)
    for L in range(1, n_layers + 1):
        hs = [s for s, l in layers.items() if l == L]
        ax.text(x0 + L * colw, top, "\n".join(f"{s} ({len(sets[s]['nodes'])})" for s in hs), ha="center", va="bottom", fontsize=9)
    if out_nodes:
        ax.text(x_out, top, "\n".join(outputs) + "\n(output)", ha="center", va="bottom", fontsize=9)
    if in_nodes or pos_hidden:
        ax.text((x0 + x_out) / 2, top + 0.22, "network (neuron clock)", ha="center", fontsize=11, weight="bold")
    sampled = G.graph.get("sampled")
    note = ""
    if sampled and any(a < b for a, b in sampled.values()):
        note = "sampled: " + ", ".join(f"{s} {a}/{b}" for s, a, b in ((s, *v) for s, v in sampled.items()) if a < b)
    ax.set_title(title if title is not None else "particle–neuron graph" + (f"   [{note}]" if note else ""), fontsize=12)
    ncol = 2 if len(handles) <= 10 else 3
    rows = -(-len(handles) // ncol)
    legend_in = 0.19 * rows + 0.15  # 8-point rows
    if size is None:
        fig.set_size_inches(13, 4.2 + legend_in)
    fig_h = fig.get_size_inches()[1]
    fig.legend(handles=handles, loc="lower center", ncol=ncol, fontsize=8, frameon=False)
    xmax = x_out if out_nodes else (x0 + n_layers * colw if pos_hidden else 1.0)
    ax.set_xlim(-0.08, xmax + 0.12)
    ax.set_ylim(-0.05, top + 0.3)
    ax.set_aspect("equal", adjustable="box")
    fig.tight_layout(rect=(0, min(0.7, legend_in / fig_h), 1, 1))
    path = os.fspath(path)
    from pnd.io.base import atomic_write, ensure_writable_dir

    ensure_writable_dir(os.path.dirname(os.path.abspath(path)))
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))
    return path
