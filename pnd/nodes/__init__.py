"""Node kinds: fluid particles, solid particles, particle-neuron duals, neurons."""
from pnd.nodes.base import NodeKind, NodeRef, NodeSet
from pnd.nodes.dual import Dual
from pnd.nodes.fluid import Fluid
from pnd.nodes.neuron import Neuron
from pnd.nodes.solid import Solid, Wall

__all__ = ["NodeKind", "NodeSet", "NodeRef", "Fluid", "Solid", "Wall", "Dual", "Neuron"]
