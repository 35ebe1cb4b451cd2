"""pnd: Deep Multiphysics — particles and neurons in one graph, one scheduler.

``import pnd`` is cheap: it compiles nothing and imports neither torch nor
pyvista; kernels compile on first use.
"""
from pnd.box import Box
from pnd.edges import BodyForce, Dense, Drive, EdgeKind, Hooke, Repulsion, Tether
from pnd.errors import GraphError, PlanError, PndError, RunError, StabilityError
from pnd.field import Field
from pnd.graph import EdgeSet, Graph
from pnd.nodes import Dual, Fluid, Neuron, NodeKind, NodeRef, NodeSet, Solid, Wall
from pnd.solver.simulation import Simulation
from pnd.solver.guards import Guards
from pnd.solver.stability import stable_dt
from pnd import topology

PeriodicBox = Box

__version__ = "0.1.0"
__all__ = [
    "Box", "PeriodicBox", "Graph", "EdgeSet", "Simulation", "Field",
    "NodeKind", "NodeSet", "NodeRef", "Fluid", "Solid", "Wall", "Dual", "Neuron",
    "EdgeKind", "Hooke", "Tether", "Drive", "Dense", "Repulsion", "BodyForce",
    "Guards", "stable_dt", "PndError", "GraphError", "PlanError", "StabilityError", "RunError",
]


_LAZY = ("sph", "heat", "learn", "io", "viz", "scenes", "testing")


def __getattr__(name):
    # subpackages load on first use, so `import pnd` stays cheap (no torch, pyvista, heat kernels)
    if name in _LAZY:
        import importlib

        return importlib.import_module(f"pnd.{name}")
    raise AttributeError(f"module 'pnd' has no attribute {name!r}")
