"""Particle-neuron duals: one node that is both a solid particle and a neuron."""
from pnd.field import Field
from pnd.nodes.neuron import ACTIVATION
from pnd.nodes.particle import PARTICLE_FIELDS
from pnd.nodes.solid import Solid

GATE = Field("gate", (), role="state", unit="1",
             doc="motor command: 1 while the particle contracts, 0 at rest; also what a sensor reads")


class Dual(Solid):
    """A lattice-spring particle that is also an input and/or output neuron.

    Particle fields ``x`` (m), ``v`` (m/s), ``f`` (N), ``m`` (kg) exchange forces
    with fluid and solid particles; neuron fields ``a`` (activation, written by
    signal edges into it) and ``gate`` (0/1 contraction state, read by signal
    edges out of it and by the gated drive) exchange signals with neurons.
    """

    name = "dual"
    fields = PARTICLE_FIELDS + (ACTIVATION, GATE)
    neuron = True
