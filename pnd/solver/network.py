"""The neuron clock: forward propagation over the graph's signal edges.

Signals flow from a source field (``a`` of neurons, ``gate`` or ``a`` of
duals) through dense edges into the activation ``a`` of destinations.  The
order of layers follows from what each edge reads and writes, so the pass is
one topological sweep, the same loop as a particle tick (Fig. 1f of the paper).
Inputs are read as they were at the start of the tick.  Each dense edge set
owns its ``nn.Linear`` and channel groups (``edgeset.data``).  Synapse edges
(:mod:`pnd.edges.signal`) do not come here: the Simulation runs them after the
dense layers with the compiled edge loop of the physics.
"""
from __future__ import annotations


import numpy as np

from pnd.errors import PlanError


def _order(dense_sets):
    """Dense edge sets grouped by destination, in dependency order."""
    import networkx as nx

    by_dst: dict[str, list] = {}
    for es in dense_sets:
        by_dst.setdefault(es.dst.label, []).append(es)
    g = nx.DiGraph()
    writes = {}  # (set name, field) -> dst label
    for label, ess in by_dst.items():
        g.add_node(label)
        writes.setdefault((ess[0].dst.set.name, "a"), []).append(label)
    for label, ess in by_dst.items():
        for es in ess:
            for w in writes.get((es.src.set.name, es.law.src_field), []):
                if w != label or es.src.label == label:
                    g.add_edge(w, label)
    try:
        order = list(nx.lexicographical_topological_sort(g, key=list(by_dst).index))
    except nx.NetworkXUnfeasible:
        cyc = nx.find_cycle(g)
        raise PlanError(f"signal edges form a cycle {cyc}; recurrent networks are not supported") from None
    layers = []
    for label in order:
        ess = by_dst[label]
        acts = {es.law.act for es in ess}
        if len(acts) > 1:
            raise PlanError(f"signal edges into {label!r} disagree on the activation: {sorted(acts)}")
        groups = {None if es.data["dst_groups"] is None else es.data["dst_groups"].tobytes() for es in ess}
        if len(groups) > 1:
            raise PlanError(f"signal edges into {label!r} disagree on dst_groups")
        layers.append(ess)
    return layers


def _act(name):
    import torch

    return {"relu": torch.relu, "linear": lambda z: z, "tanh": torch.tanh, "sigmoid": torch.sigmoid}[name]


class NetworkRunner:
    """Runs every dense layer once per neuron tick, reading and writing node fields."""

    def __init__(self, dense_sets):
        import torch

        self.torch = torch
        self.layers = _order(dense_sets)
        self._plan = []
        for ess in self.layers:
            dst = ess[0].dst
            ins = []
            for es in ess:
                src = es.src
                arr = src.set.fields[es.law.src_field]
                idx = src.index
                g = es.data["src_groups"]
                counts = None if g is None else np.bincount(g, minlength=es.data["n_in"]).astype(np.float64)
                ins.append((arr, idx, g, counts, es))
            out_arr = dst.set.fields["a"]
            self._plan.append((ins, out_arr, dst.index, ess[0].data["dst_groups"], _act(ess[0].law.act), dst.label))

    @staticmethod
    def gather(arr, idx, groups, counts, n_in):
        """The input vector of one edge: the source field, mean-pooled by channel."""
        v = arr if idx is None else arr[idx]
        if groups is not None:
            v = np.bincount(groups, weights=v, minlength=n_in) / counts
        return v

    def __call__(self):
        with self.torch.no_grad():
            for layer in self._plan:
                self._layer(*layer)

    def _layer(self, ins, out_arr, out_idx, out_groups, act, _label):
        torch = self.torch
        z = None
        for arr, idx, g, counts, es in ins:
            x = torch.from_numpy(self.gather(arr, idx, g, counts, es.data["n_in"]).astype(np.float32))
            y = es.data["linear"](x)
            z = y if z is None else z + y
        y = act(z).double().numpy()
        if out_groups is not None:
            y = y[out_groups]
        if out_idx is None:
            out_arr[:] = y
        else:
            out_arr[out_idx] = y

    def layer_calls(self) -> list:
        """One callable per layer, in order (the steps of the plan), run without autograd: the first
        switches it off, the last (or a layer that raises) restores it.  Once per pass, not per layer:
        a ``no_grad`` context costs about 1.5 us, a tenth of the 10-50-50-10 network's whole pass."""
        torch = self.torch
        last = len(self._plan) - 1
        prev = [True]

        def call(k, layer):
            def run():
                if k == 0:
                    prev[0] = torch.is_grad_enabled()
                    torch.set_grad_enabled(False)
                try:
                    self._layer(*layer)
                except BaseException:
                    torch.set_grad_enabled(prev[0])
                    raise
                if k == last:
                    torch.set_grad_enabled(prev[0])
            return run
        return [call(k, layer) for k, layer in enumerate(self._plan)]

    def describe(self) -> list[str]:
        out = []
        for ins, _, _, _, _, label in self._plan:
            srcs = " + ".join(f"{es.law.describe(es)}[{es.law.src_field}]" for *_, es in ins)
            out.append(f"{label}.a = {srcs}")
        return out


def graph_network(dense_sets):
    """An ``nn.Module`` over the graph's dense edges, sharing their parameters.

    ``forward(x)`` maps a batch ``(B, n_in)`` of input channels (the first
    layer's source channels) to ``(B, n_out)`` of the last layer's channels.
    The network must have one input end and one output end.
    """
    import torch

    layers = _order(dense_sets)
    produced = {ess[0].dst.label for ess in layers}
    inputs = {(es.src.label, es.law.src_field) for ess in layers for es in ess if es.src.label not in produced or es.law.src_field != "a"}
    if len(inputs) != 1:
        raise PlanError(f"the signal network needs exactly one input end to be a module, it has {sorted(inputs)}")
    consumed = {es.src.label for ess in layers for es in ess if es.law.src_field == "a"}
    outputs = [ess[0].dst.label for ess in layers if ess[0].dst.label not in consumed]
    if len(outputs) != 1:
        raise PlanError(f"the signal network needs exactly one output end to be a module, it has {outputs}")
    (in_key,) = inputs

    class _GraphNetwork(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.linears = torch.nn.ModuleList([es.data["linear"] for ess in layers for es in ess])
            self._layers = [[(es.src.label, es.law.src_field, es.data["linear"]) for es in ess] for ess in layers]
            self._acts = [_act(ess[0].law.act) for ess in layers]
            self._dsts = [ess[0].dst.label for ess in layers]
            self.input_key = in_key
            self.output_key = outputs[0]
            self.n_in = layers[0][0].data["n_in"]
            self.n_out = layers[-1][0].data["n_out"]

        def forward(self, x):
            vals = {in_key: x}
            for ess, act, dst in zip(self._layers, self._acts, self._dsts):
                z = None
                for label, field, lin in ess:
                    y = lin(vals[(label, field)])
                    z = y if z is None else z + y
                vals[(dst, "a")] = act(z)
            return vals[(self.output_key, "a")]

    return _GraphNetwork()
