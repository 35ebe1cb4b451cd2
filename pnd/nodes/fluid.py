"""SPH fluid particles."""
from pnd.field import Field
from pnd.nodes.base import NodeKind
from pnd.nodes.particle import PARTICLE_FIELDS


class Fluid(NodeKind):
    """A weakly compressible SPH fluid particle: moves, carries a density.

    Fields: ``x`` (m), ``v`` (m/s), ``f`` (N), ``m`` (kg), ``rho`` (kg/m^3).
    Density edges add ``drho`` (continuity) and the equation of state adds ``p`` (Pa).
    """

    name = "fluid"
    fields = PARTICLE_FIELDS + (
        Field("rho", (), default=1000.0, unit="kg/m^3", positive=True, doc="mass density"),
    )
    moves = True
    rates = (("rho", "drho"), ("T", "dTdt"))
