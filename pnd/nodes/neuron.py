"""Hidden neurons: an activation and nothing else."""
from pnd.field import Field
from pnd.nodes.base import NodeKind

ACTIVATION = Field("a", (), role="state", unit="1", doc="neuron activation (output of its activation function)")


class Neuron(NodeKind):
    """A hidden neuron: no position, only the activation ``a`` (dimensionless).

    Its value is set by the signal edges entering it, on the neuron clock.
    """

    name = "neuron"
    fields = (ACTIVATION,)
    neuron = True
