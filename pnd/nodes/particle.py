"""Fields shared by every particle kind."""
import numpy as np

from pnd.field import Field

POSITION = Field("x", ("dim",), unit="m", doc="position (never wrapped: periodic images are handled by minimum-image distances)")
VELOCITY = Field("v", ("dim",), unit="m/s", doc="velocity")
FORCE = Field("f", ("dim",), role="accum", unit="N", doc="total force, summed by edge kernels every tick")
MASS = Field("m", (), default=1.0, role="param", unit="kg", positive=True, doc="mass")

PARTICLE_FIELDS = (POSITION, VELOCITY, FORCE, MASS)
