"""Smoothed particle hydrodynamics for pnd: kernels, SPH edge kinds, wall boundaries, a scheme.

Everything is an ordinary edge kind on ``pnd.Fluid`` sets; :func:`fluid` connects
a complete weakly compressible scheme in one call.  Equations, units and
validation: ``docs/physics.md``.
"""
from pnd.sph.boundary import WallBoundary, WallState, connect_wall
from pnd.sph.density import SummationDensity
from pnd.sph.eos import TaitEOS
from pnd.sph.forces import (ContinuityDensity, MonaghanViscosity, MorrisViscosity, PressureForce, SolidViscosity,
                            SPHForce, lattice_viscosity_factor, monaghan_a, monaghan_nu)
from pnd.sph.guards import check_density
from pnd.sph.kernels import KERNELS, kernel, norm_constant, smoothing_length
from pnd.sph.scheme import fluid, lattice, sph_dt

__all__ = [
    "kernel", "KERNELS", "norm_constant", "smoothing_length",
    "SummationDensity", "ContinuityDensity", "TaitEOS", "SPHForce", "PressureForce",
    "MorrisViscosity", "MonaghanViscosity", "SolidViscosity", "WallBoundary", "WallState", "connect_wall",
    "monaghan_a", "monaghan_nu", "lattice_viscosity_factor", "fluid", "sph_dt", "lattice", "check_density",
]
