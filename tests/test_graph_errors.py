"""Bad input: one clear error naming the culprit, before any tick, and the graph left unchanged."""
import copy

import numba
import numpy as np
import pytest

import pnd
from pnd.edges.base import EdgeKind


@numba.njit(inline="always")
def _noop(i, j, e, d, r, src, dst, ef, p, acc):
    pass


class Contact(EdgeKind):
    name = "contact"
    connectivity = "radius"
    writes = ("f",)
    pair = _noop

    def __init__(self, rc):
        self.rc = rc

    @property
    def cutoff(self):
        return self.rc


def scene():
    g = pnd.Graph(dim=2, box=pnd.Box([0, 0], [1, 1], periodic=(True, False)))
    g.add_nodes("fluid", pnd.Fluid, x=np.random.default_rng(0).random((10, 2)), m=1.0)
    w = g.add_nodes("wall", pnd.Dual, x=np.random.default_rng(1).random((6, 2)), m=1.0)
    w.add_subset("sensor", [0, 1, 2])
    g.add_nodes("h", pnd.Neuron, n=4)
    g.connect("wall", "bond", "wall", pnd.Hooke(k=1.0), pairs=[[0, 1], [1, 2]])
    return g


def snapshot(g):
    return (list(g.nodes), list(g.edges),
            {k: {f: a.copy() for f, a in v.fields.items()} for k, v in g.nodes.items()},
            {k: dict(v.subsets) for k, v in g.nodes.items()})


def same(a, b):
    if a[0] != b[0] or a[1] != b[1] or a[3].keys() != b[3].keys():
        return False
    for k in a[2]:
        if a[2][k].keys() != b[2][k].keys():
            return False
        if not all(np.array_equal(a[2][k][f], b[2][k][f]) for f in a[2][k]):
            return False
    return True


BAD_CONNECTS = [
    ("wrong kinds: signal into fluid", lambda g: g.connect("h", "signal", "fluid", pnd.Dense()), "neuron kinds"),
    ("wrong kinds: bond on neurons", lambda g: g.connect("h", "bond", "h", pnd.Hooke(k=1.0), pairs=[[0, 1]]), "'h'"),
    ("unknown node set", lambda g: g.connect("fluidd", "c", "fluid", Contact(0.1)), "fluidd"),
    ("unknown subset", lambda g: g.connect("wall.sensr", "signal", "h", pnd.Dense()), "sensr"),
    ("bond index out of range", lambda g: g.connect("wall", "b2", "wall", pnd.Hooke(k=1.0), pairs=[[0, 6]]), "outside"),
    ("self bond", lambda g: g.connect("wall", "b2", "wall", pnd.Hooke(k=1.0), pairs=[[2, 2]]), "itself"),
    ("duplicate bond", lambda g: g.connect("wall", "b2", "wall", pnd.Hooke(k=1.0), pairs=[[0, 1], [1, 0]]), "more than once"),
    ("cutoff > half periodic box", lambda g: g.connect("fluid", "c", "fluid", Contact(0.6)), "half the periodic box"),
    ("zero cutoff", lambda g: g.connect("fluid", "c", "fluid", Contact(0.0)), "cutoff"),
    ("duplicate key", lambda g: g.connect("wall", "bond", "wall", pnd.Hooke(k=2.0), pairs=[[3, 4]]), "exists already"),
    ("subset for bonds", lambda g: g.connect("wall.sensor", "b3", "wall", pnd.Hooke(k=1.0), pairs=[[0, 1]]), "whole node sets"),
    ("per-bond k count", lambda g: g.connect("wall", "b4", "wall", pnd.Hooke(k=[1.0, 2.0]), pairs=[[0, 1]]), "k has 2 values"),
    ("tether on neurons", lambda g: g.connect("h", "t", "h", pnd.Tether(k=1.0)), "'h'"),
]


@pytest.mark.parametrize("what,fn,msg", BAD_CONNECTS, ids=[b[0] for b in BAD_CONNECTS])
def test_bad_connect_raises_and_leaves_graph_unchanged(what, fn, msg):
    g = scene()
    before = snapshot(g)
    with pytest.raises(pnd.GraphError, match=msg):
        fn(g)
    assert same(before, snapshot(g))


@pytest.mark.parametrize("law", [lambda: pnd.Hooke(k=0.0), lambda: pnd.Hooke(k=-1.0), lambda: pnd.Hooke(k=float("nan")),
                                 lambda: pnd.Tether(k=-5e-4), lambda: pnd.Hooke(k=1.0, r0=-0.1), lambda: pnd.Dense("softmax")])
def test_bad_parameters_are_refused_at_construction(law):
    with pytest.raises(pnd.GraphError):
        law()


def test_bad_fields_name_the_set_and_field():
    g = pnd.Graph(dim=2)
    with pytest.raises(pnd.GraphError, match=r"'p'.*'x'.*shape"):
        g.add_nodes("p", pnd.Solid, x=np.zeros((4, 3)))
    with pytest.raises(pnd.GraphError, match=r"'p'.*'m'.*> 0"):
        g.add_nodes("p", pnd.Solid, x=np.zeros((4, 2)), m=[1, 0, 1, 1])
    with pytest.raises(pnd.GraphError, match=r"'p'.*'m'.*> 0"):
        g.add_nodes("p", pnd.Solid, x=np.zeros((4, 2)), m=-1.0)
    with pytest.raises(pnd.GraphError, match=r"'p'.*'v'.*NaN"):
        g.add_nodes("p", pnd.Solid, x=np.zeros((4, 2)), v=[[0, 0], [np.nan, 0], [0, 0], [0, 0]])
    with pytest.raises(pnd.GraphError, match=r"unknown field 'rhoo'.*did you mean 'rho'"):
        g.add_nodes("p", pnd.Fluid, x=np.zeros((4, 2)), rhoo=1.0)
    assert g.nodes == {}


def test_nan_written_after_adding_is_caught_before_the_first_tick():
    g = scene()
    g["fluid"]["x"][3, 1] = np.inf
    with pytest.raises(pnd.GraphError, match=r"'fluid'.*'x'.*nodes \[3\]"):
        pnd.Simulation(g, dt=1e-3)


@pytest.mark.parametrize("kw,msg", [(dict(dt=0.0), "dt"), (dict(dt=-1e-3), "dt"), (dict(dt=float("nan")), "dt"),
                                    (dict(dt=1e-3, dT=0.0), "dT"), (dict(dt=1e-3, dT=1.0005e-3 * 7), "whole multiple"),
                                    (dict(dt=1e-3, clocks={"neuron": 2.5}), "whole number"),
                                    (dict(dt=1e-3, clocks={"neurons": 2}), "unknown clocks")])
def test_bad_time_steps_and_clocks(kw, msg):
    g = scene()
    with pytest.raises(pnd.PlanError, match=msg):
        pnd.Simulation(g, **kw)


def test_missing_names_raise_never_create():
    g = scene()
    with pytest.raises(pnd.GraphError, match="did you mean 'fluid'"):
        g["fluidd"]
    with pytest.raises(pnd.GraphError, match="no field 'T'"):
        g["fluid"]["T"]
    assert "fluidd" not in g.nodes and "T" not in g["fluid"].fields
