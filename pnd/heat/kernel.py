"""The Lucy smoothing kernel, private to the heat package.

LAMMPS convention (``pair_style sph/*``): the support radius is ``h`` itself,
``q = r / h`` (dimensionless), and for ``q < 1``

    W(r) = sigma_d (1 + 3 q) (1 - q)^3                    (1/m^d)
    dW/dr = -12 sigma_d q (1 - q)^2 / h                    (1/m^(d+1))

with ``sigma_1 = 5 / (4 h)``, ``sigma_2 = 5 / (pi h^2)``,
``sigma_3 = 105 / (16 pi h^3)`` so that ``W`` integrates to 1.  The quantity
the heat law needs, ``(dW/dr) / r = -12 sigma_d (1 - q)^2 / h^2``, is finite at
``r = 0``, so no regularisation is needed there.

(pnd/sph/kernels.py did not exist when this package was written; if the SPH
package provides the same Lucy kernel, this module can be replaced by it.)
"""
from __future__ import annotations

import math


from pnd.jit import njit


def lucy_sigma(dim: int, h: float) -> float:
    """Normalisation ``sigma_d`` (1/m^dim) of the Lucy kernel of support ``h`` (m)."""
    if dim == 1:
        return 5.0 / (4.0 * h)
    if dim == 2:
        return 5.0 / (math.pi * h * h)
    if dim == 3:
        return 105.0 / (16.0 * math.pi * h ** 3)
    raise ValueError(f"Lucy kernel: dim must be 1, 2 or 3, got {dim!r}")


@njit(inline="always")
def lucy_w(r, h, sigma):
    """``W(r)`` (1/m^dim)."""
    q = r / h
    if q >= 1.0:
        return 0.0
    a = 1.0 - q
    return sigma * (1.0 + 3.0 * q) * a * a * a


@njit(inline="always")
def lucy_dw_over_r(r, h, sigma):
    """``(dW/dr) / r`` (1/m^(dim+2)), <= 0, finite at ``r = 0``."""
    q = r / h
    if q >= 1.0:
        return 0.0
    a = 1.0 - q
    return -12.0 * sigma * a * a / (h * h)
