"""Lattice-spring-model solid particles, and fixed wall particles."""
from pnd.nodes.base import NodeKind
from pnd.nodes.particle import PARTICLE_FIELDS


class Solid(NodeKind):
    """A lattice-spring-model (LSM) solid particle: moves under bond, tether and contact forces.

    Fields: ``x`` (m), ``v`` (m/s), ``f`` (N), ``m`` (kg).
    """

    name = "solid"
    fields = PARTICLE_FIELDS
    moves = True
    rates = (("T", "dTdt"),)


class Wall(NodeKind):
    """A particle that never moves (boundary walls, fixed-temperature plates).

    It has the particle fields so that it can be the source of pair forces and
    SPH boundary terms; its ``v`` is a prescribed wall velocity (m/s) that
    viscous terms read, and its position is not integrated.
    """

    name = "wall"
    fields = PARTICLE_FIELDS
    moves = False
    rates = ()
