"""SPH smoothing kernels, parameterised by their support radius ``h`` (m).

pnd follows LAMMPS' SPH package: ``h`` is the **cutoff** (support radius), the
kernel vanishes for ``r >= h``.  Textbooks write kernels with a smoothing
length ``s`` and a support ``k s``; the conversion is ``s = h / k``:

=============  =====================================  ===================
kernel         ``W(r, h)``, ``u = r / h``              textbook ``s``
=============  =====================================  ===================
``lucy``       ``C (1 + 3u) (1 - u)^3``                ``s = h`` (Lucy 1977
                                                       writes the support)
``cubic``      M4 spline, ``q = 2u``:                  ``s = h / 2``
               ``C [(2-q)^3 - 4 (1-q)^3_+] / 4``
``wendland``   Wendland C2, ``C (1 - u)^4 (1 + 4u)``   ``s = h / 2``
               (2D/3D); ``C (1 - u)^3 (1 + 3u)`` (1D)
=============  =====================================  ===================

Normalisation constants ``C`` (each kernel integrates to 1 over its support):

* Lucy: ``5/(4h)`` (1D), ``5/(pi h^2)`` (2D), ``105/(16 pi h^3)`` (3D) — exactly LAMMPS.
* cubic: ``(2/3) (2/h)``, ``10/(7 pi) (2/h)^2``, ``(1/pi) (2/h)^3`` (the
  textbook ``sigma / s^d`` with ``s = h/2``).
* Wendland C2: ``5/(4h)`` (1D; the same function as Lucy), ``7/(pi h^2)``
  (2D), ``21/(2 pi h^3)`` (3D).

:func:`kernel` returns numba functions ``w(r, h)`` (1/m^d) and ``dwdr(r, h)``
(1/m^(d+1)) compiled with ``inline="always"``, made once per (kernel, dim)
and cached (plus :func:`gradient_factor`, ``(dW/dr)/r`` without a division
by ``r``), so every SPH pair function that captures them is inlined into
the framework's neighbour loop.  Both return 0 for ``r >= h``.
"""
from __future__ import annotations

import functools
import math

import numba

from pnd.jit import njit
from pnd.errors import GraphError

KERNELS = ("lucy", "cubic", "wendland")


def norm_constant(name: str, dim: int, h: float) -> float:
    """Normalisation ``C`` of kernel ``name`` in ``dim`` dimensions for support ``h`` (m)."""
    name = check_kernel(name, dim)
    if name == "lucy":
        c = {1: 5.0 / 4.0, 2: 5.0 / math.pi, 3: 105.0 / (16.0 * math.pi)}[dim]
    elif name == "cubic":
        c = {1: 2.0 / 3.0 * 2.0, 2: 10.0 / (7.0 * math.pi) * 4.0, 3: 1.0 / math.pi * 8.0}[dim]
    else:
        c = {1: 5.0 / 4.0, 2: 7.0 / math.pi, 3: 21.0 / (2.0 * math.pi)}[dim]
    return c / h ** dim


def smoothing_length(name: str, h: float) -> float:
    """The textbook smoothing length ``s`` (m) of kernel ``name`` with support radius ``h`` (m)."""
    name = check_kernel(name, 2)
    return h if name == "lucy" else 0.5 * h


def check_kernel(name, dim) -> str:
    """``name`` lower-cased if it is a known kernel and ``dim`` in 1-3, else GraphError naming it."""
    if not isinstance(name, str) or name.lower() not in KERNELS:
        raise GraphError(f"SPH: unknown kernel {name!r}; pnd has {list(KERNELS)}")
    if dim not in (1, 2, 3):
        raise GraphError(f"SPH: kernel {name!r} has no {dim!r}-D form; dimensions are 1, 2 and 3")
    return name.lower()


@functools.cache
def _kernel(name: str, dim: int):
    c1 = norm_constant(name, dim, 1.0)  # C h^dim
    d = dim

    if name == "lucy":
        @njit(inline="always")
        def w(r, h):
            if r >= h:
                return 0.0
            u = r / h
            a = 1.0 - u
            return c1 / h ** d * (1.0 + 3.0 * u) * a * a * a

        @njit(inline="always")
        def dwdr(r, h):
            if r >= h:
                return 0.0
            u = r / h
            a = 1.0 - u
            return -12.0 * c1 / h ** (d + 1) * u * a * a


    elif name == "cubic":
        @njit(inline="always")
        def w(r, h):
            if r >= h:
                return 0.0
            q = 2.0 * r / h
            a = 2.0 - q
            s = a * a * a
            if q < 1.0:
                b = 1.0 - q
                s -= 4.0 * b * b * b
            return 0.25 * c1 / h ** d * s

        @njit(inline="always")
        def dwdr(r, h):
            if r >= h:
                return 0.0
            q = 2.0 * r / h
            a = 2.0 - q
            s = -3.0 * a * a
            if q < 1.0:
                b = 1.0 - q
                s += 12.0 * b * b
            return 0.5 * c1 / h ** (d + 1) * s   # 0.25 * C * ds/dq * dq/dr, dq/dr = 2/h


    else:
        if dim == 1:
            @njit(inline="always")
            def w(r, h):
                if r >= h:
                    return 0.0
                u = r / h
                a = 1.0 - u
                return c1 / h * (1.0 + 3.0 * u) * a * a * a

            @njit(inline="always")
            def dwdr(r, h):
                if r >= h:
                    return 0.0
                u = r / h
                a = 1.0 - u
                return -12.0 * c1 / (h * h) * u * a * a

        else:
            @njit(inline="always")
            def w(r, h):
                if r >= h:
                    return 0.0
                u = r / h
                a = 1.0 - u
                return c1 / h ** d * (1.0 + 4.0 * u) * a * a * a * a

            @njit(inline="always")
            def dwdr(r, h):
                if r >= h:
                    return 0.0
                u = r / h
                a = 1.0 - u
                return -20.0 * c1 / h ** (d + 1) * u * a * a * a


    return w, dwdr


def kernel(name: str = "lucy", dim: int = 3):
    """``(w, dwdr)``: numba inline functions of ``(r (m), h (m))`` for kernel ``name`` in ``dim`` D.

    Unknown kernel names or dimensions raise :class:`pnd.GraphError` naming them.
    """
    return _kernel(check_kernel(name, dim), int(dim))[:2]


def gradient_factor(name: str = "lucy", dim: int = 3):
    """``fgrad(r, h) = (dW/dr) / r`` (1/m^(d+2)) as a numba inline function, with no division by ``r``
    (finite at ``r = 0``); ``grad_i W_ij = fgrad(r_ij, h) x_ij``.  The same function as
    :func:`gradient_factor_scaled` (which the SPH pair functions use, with ``1/h`` and its
    constant passed in), for callers that hold only ``h``."""
    return _gradient_factor(check_kernel(name, dim), int(dim))


@functools.cache
def _gradient_factor(name: str, dim: int):
    fgs, K = _scaled_gradient(name, dim)
    d2 = dim + 2

    @njit(inline="always")
    def fgrad(r, h):
        return fgs(r, 1.0 / h, K / h ** d2)

    return fgrad


@functools.cache
def _scaled_gradient(name: str, dim: int):
    c1 = norm_constant(name, dim, 1.0)
    if name == "lucy" or (name == "wendland" and dim == 1):
        K = -12.0 * c1

        @njit(inline="always")
        def fgs(r, ih, C):
            u = r * ih
            if u >= 1.0:
                return 0.0
            a = 1.0 - u
            return C * a * a
    elif name == "cubic":
        K = c1

        @njit(inline="always")
        def fgs(r, ih, C):
            q = 2.0 * r * ih
            if q >= 2.0:
                return 0.0
            if q < 1.0:
                return C * (9.0 * q - 12.0)
            a = 2.0 - q
            return -3.0 * C * a * a / q
    else:
        K = -20.0 * c1

        @njit(inline="always")
        def fgs(r, ih, C):
            u = r * ih
            if u >= 1.0:
                return 0.0
            a = 1.0 - u
            return C * a * a * a
    return fgs, K


def gradient_factor_scaled(name: str = "lucy", dim: int = 3):
    """``(fgs, scale)``: ``fgs(r, 1/h, C) = (dW/dr)/r`` with the constant ``C = scale(h)`` precomputed.

    :func:`gradient_factor` is this function with ``h`` passed instead; here the divisions by ``h`` and
    its powers leave the pair loop: a pair kind passes ``1/h`` (1/m) and
    ``C`` (1/m^(d+2)) as parameters.  ``scale(h)`` is a plain Python function.
    """
    name = check_kernel(name, dim)
    fgs, K = _scaled_gradient(name, int(dim))
    d = int(dim)
    return fgs, (lambda h: K / h ** (d + 2))


# -- plain numpy versions (tests, plan-time quadrature) ---------------------------
def w_numpy(name, dim, r, h):
    """Vectorised ``W(r, h)`` (numpy), same formulas as the numba kernels."""
    import numpy as np

    w, _ = kernel(name, dim)
    return np.array([w.py_func(float(x), float(h)) for x in np.ravel(r)]).reshape(np.shape(r))


def dwdr_numpy(name, dim, r, h):
    """Vectorised ``dW/dr(r, h)`` (numpy)."""
    import numpy as np

    _, dw = kernel(name, dim)
    return np.array([dw.py_func(float(x), float(h)) for x in np.ravel(r)]).reshape(np.shape(r))


def surface_measure(dim: int) -> float:
    """Area of the unit sphere in ``dim`` D (2, 2 pi, 4 pi)."""
    return {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}[dim]


@functools.cache
def monaghan_factor(name: str, dim: int, b: float) -> float:
    """``kappa = int r W'(r) r^2/(r^2 + b h^2) dV / int r W'(r) dV`` (dimensionless, <= 1).

    The ``b h^2`` regulariser of the Monaghan viscosity reduces its effective
    viscosity by this factor (see ``docs/physics.md``); independent of ``h``.
    """
    import numpy as np

    name = check_kernel(name, dim)
    n = 20001
    u = np.linspace(0.0, 1.0, n)
    dw = dwdr_numpy(name, dim, u, 1.0)
    base = u * dw * u ** (dim - 1)
    reg = base * (1.0 if b == 0 else u * u / (u * u + b))
    return float(np.trapezoid(reg, u) / np.trapezoid(base, u))
