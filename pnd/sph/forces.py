"""SPH pressure force, viscosity and continuity density rate: one fused pair function.

With ``W_ij = W(r_ij, h)``, ``grad_i W_ij = (dW/dr / r) x_ij`` (1/m^(d+1)),
``x_ij = x_i - x_j``, ``v_ij = v_i - v_j``, destination ``i``, source ``j``:

pressure (symmetric, momentum-conserving)::

    f_i += -m_i m_j (P_i / rho_i^2 + P_j / rho_j^2) grad_i W_ij                    (N)

Monaghan viscosity (paper Eq. 2, ``rho_bar = (rho_i + rho_j) / 2``)::

    Pi_ij = -a h c0 (v_ij . x_ij) / (rho_bar (r_ij^2 + b h^2))                      (m^5/(kg s^2))
    f_i  += -m_i m_j Pi_ij grad_i W_ij                                              (N)

Morris laminar viscosity (LAMMPS ``sph/taitwater/morris``)::

    f_i += 2 mu m_i m_j / (rho_i rho_j) (dW/dr / r) v_ij                             (N)

continuity::

    drho_i += m_j v_ij . grad_i W_ij                                                (kg/(m^3 s))

One kind, :class:`SPHForce`, computes any combination of the three in one
visit of the neighbour list, sharing ``r`` and ``dW/dr`` (fused: one loop,
one kernel gradient).  :class:`PressureForce`, :class:`MonaghanViscosity`,
:class:`MorrisViscosity` and :class:`ContinuityDensity` are the same kind with
one term switched on, usable one by one.  Velocities are read as the
updater leaves them when edges run: at the half step ``v(t + dt/2)``.
"""
from __future__ import annotations

import functools


from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import positive
from pnd.errors import GraphError
from pnd.solver.loops import difference
from pnd.sph._common import DRHO, PRESSURE, SPHKind, need_density
from pnd.sph.kernels import check_kernel, gradient_factor_scaled, monaghan_factor

VISCOSITIES = (None, "monaghan", "morris")

FLUID = ("m", "rho", "p", "v")
"""What :class:`SPHForce` reads on both ends: mass (kg), density (kg/m^3), pressure (Pa), velocity (m/s)."""
PARAMS = ("h", "visc", "bh2", "approach_only", "inv_h", "C")
""":meth:`SPHForce.params`: h (m), the viscosity's coefficient, b h^2 (m^2), 1 to damp approaching
pairs only, 1/h (1/m), the kernel gradient's constant."""


@functools.cache
def _force_pair(kname, dim, pressure, visc, continuity):
    fg, _ = gradient_factor_scaled(kname, dim)
    vdiff = difference(dim)
    PRESS = bool(pressure)
    MON = visc == "monaghan"
    MOR = visc == "morris"
    CONT = bool(continuity)
    FORCE = PRESS or MON or MOR
    ACC = (("f",) if FORCE else ()) + (("drho",) if CONT else ())  # SPHForce.writes
    D = dim

    # One division per pair, 1/(rho_i rho_j), shared by the pressure and Morris terms.
    @njit(inline="always")
    @by_name(src=FLUID, dst=FLUID, p=PARAMS)
    def terms(i, j, d, dv, r, src, dst, p):
        """(F, v_ij . x_ij, s, cv): f_i += s x_ij + cv v_ij and drho_i += m_j (v_ij . x_ij) F."""
        F = fg(r, p.inv_h, p.C)
        vr = 0.0
        for c in range(D):
            vr += dv[c] * d[c]
        s = 0.0
        cv = 0.0
        if FORCE:
            mm = dst.m[i] * src.m[j]
            ri = dst.rho[i]
            rj = src.rho[j]
            q = 1.0 / (ri * rj)
            if PRESS:
                s -= mm * (dst.p[i] * rj * rj + src.p[j] * ri * ri) * (q * q) * F
            if MON:
                if p.approach_only == 0.0 or vr < 0.0:
                    s += mm * p.visc * vr / (0.5 * (ri + rj) * (r * r + p.bh2)) * F
            if MOR:
                cv = p.visc * mm * q * F
        return F, vr, s, cv

    @njit(inline="always")
    @by_name(src=FLUID, dst=FLUID, acc=ACC, optional={"acc": ("f", "drho")})
    def pair(i, j, e, d, r, src, dst, ef, p, acc):
        if r > 0.0:
            dv = vdiff(dst.v, src.v, i, j)
            F, vr, s, cv = terms(i, j, d, dv, r, src, dst, p)
            if FORCE:
                f = acc.f
                for c in range(D):
                    f[i, c] += s * d[c] + cv * dv[c]
            if CONT:
                acc.drho[i] += src.m[j] * vr * F

    # Newton form (one set with itself: src and dst are the same arrays): the pair's force is
    # antisymmetric, its density rate symmetric with the other end's mass
    @njit(inline="always")
    @by_name(src=FLUID, dst=FLUID, acc=ACC, optional={"acc": ("f", "drho")})
    def pair_newton(i, j, e, d, r, src, dst, ef, p, acc):
        if r > 0.0:
            dv = vdiff(dst.v, src.v, i, j)
            F, vr, s, cv = terms(i, j, d, dv, r, src, dst, p)
            if FORCE:
                f = acc.f
                for c in range(D):
                    fc = s * d[c] + cv * dv[c]
                    f[i, c] += fc
                    f[j, c] -= fc
            if CONT:
                a = vr * F
                acc.drho[i] += src.m[j] * a
                acc.drho[j] += dst.m[i] * a

    return pair, pair_newton


def monaghan_a(nu, h, c0, dim, kernel="lucy", b=0.01):
    """Coefficient ``a`` of Eq. 2 (dimensionless) that gives kinematic viscosity ``nu`` (m^2/s).

    ``nu = a h c0 kappa / (2 (d + 2))`` with ``rho_bar`` the mean density and
    ``kappa`` = :func:`pnd.sph.kernels.monaghan_factor` (the ``b h^2`` term's
    reduction; 1 for ``b = 0``).  Derivation in ``docs/physics.md``.
    """
    kappa = monaghan_factor(check_kernel(kernel, dim), int(dim), float(b))
    return 2.0 * (dim + 2) * nu / (h * c0 * kappa)


def monaghan_nu(a, h, c0, dim, kernel="lucy", b=0.01):
    """Inverse of :func:`monaghan_a`: kinematic viscosity (m^2/s) of coefficient ``a``."""
    kappa = monaghan_factor(check_kernel(kernel, dim), int(dim), float(b))
    return a * h * c0 * kappa / (2.0 * (dim + 2))


def _viscosity_args(kind, visc, mu, nu, a, rho0, c0):
    """Validated ``(mu, nu, a)`` for a viscosity form; ``None`` where not applicable."""
    if visc not in VISCOSITIES:
        raise GraphError(f"{kind}: unknown viscosity {visc!r}; pnd has 'morris' and 'monaghan' (or None)")
    if visc is None:
        return None, None, None
    given = [n for n, v in (("mu", mu), ("nu", nu), ("a", a)) if v is not None]
    if len(given) != 1 or (visc == "morris" and given == ["a"]):
        opts = "mu or nu" if visc == "morris" else "one of mu, nu or a"
        raise GraphError(f"{kind}: {visc} viscosity needs exactly {opts}, got {given or 'none'}")
    if mu is not None:
        mu = positive(kind, "mu", mu, "Pa s")
    if nu is not None:
        nu = positive(kind, "nu", nu, "m^2/s")
    if a is not None:
        a = positive(kind, "a", a, "(dimensionless)")
    if ((visc == "morris" and nu is not None) or (visc == "monaghan" and mu is not None)) and rho0 is None:
        raise GraphError(f"{kind}: converting between mu and nu needs rho0 (kg/m^3)")
    if visc == "monaghan" and c0 is None:
        raise GraphError(f"{kind}: monaghan viscosity needs c0 (m/s)")
    if mu is not None and rho0 is not None:
        nu = mu / rho0
    elif nu is not None and rho0 is not None:
        mu = nu * rho0
    return mu, nu, a


class SPHForce(SPHKind):
    """Pressure force, viscosity and continuity in one pass over the neighbour list.

    Parameters
    ----------
    h : float
        Support radius (m).
    kernel : str
        ``"lucy"`` (default), ``"cubic"`` or ``"wendland"``.
    pressure : bool
        Include the symmetric pressure force (reads ``p``, set by :class:`pnd.sph.TaitEOS`).
    viscosity : {"morris", "monaghan", None}
        Viscous term.  Morris takes ``mu`` (Pa s) or ``nu`` (m^2/s, with
        ``rho0``); Monaghan takes ``a`` directly, or ``nu``/``mu`` (then ``a``
        is derived for this kernel and dimension, :func:`monaghan_a`) and ``c0``.
    continuity : bool
        Also accumulate ``drho`` (the Fluid updater integrates ``rho`` from it).
    rho0, c0 : float
        Reference density (kg/m^3) and sound speed (m/s), where needed.
    b : float
        Regulariser of Eq. 2 (dimensionless, default 0.01).
    approach_only : bool
        Monaghan term only for approaching pairs (``v_ij . x_ij < 0``), as
        LAMMPS' ``sph/taitwater`` does; then it is not a shear viscosity and
        the a-nu relation does not hold.  Default False (the paper's Eq. 2).

    Fluid -> fluid, or Wall boundary -> fluid (symmetric: the wall receives
    the reaction; connect :class:`pnd.sph.WallBoundary` first so the wall has
    ``rho`` and ``p``).  Every end needs ``x``, ``m``, ``rho``, ``v``.
    """

    name = "sph_force"
    src_reads = ("m", "rho", "p", "v")
    dst_reads = ("m", "rho", "p", "v")
    symmetric = True

    def __init__(self, h, kernel="lucy", pressure=True, viscosity="morris", continuity=True,
                 mu=None, nu=None, a=None, rho0=None, c0=None, b=0.01, approach_only=False):
        super().__init__(h, kernel)
        kind = type(self).__name__
        self.rho0 = None if rho0 is None else positive(kind, "rho0", rho0, "kg/m^3")
        self.c0 = None if c0 is None else positive(kind, "c0", c0, "m/s")
        self.b = positive(kind, "b", b, "(dimensionless)", allow_zero=True)
        self.pressure, self.viscosity, self.continuity = bool(pressure), viscosity, bool(continuity)
        self.mu, self.nu, self.a = _viscosity_args(kind, viscosity, mu, nu, a, self.rho0, self.c0)
        self.approach_only = bool(approach_only)
        if not (self.pressure or self.viscosity or self.continuity):
            raise GraphError(f"{kind}: nothing to compute (pressure, viscosity and continuity all off)")
        self.writes = (("f",) if (self.pressure or self.viscosity) else ()) + (("drho",) if self.continuity else ())
        self.src_new = (PRESSURE,)
        self.dst_new = (PRESSURE,) + ((DRHO,) if self.continuity else ())

    def _make(self):
        self.pair, self.pair_newton = _force_pair(self.kernel, self.dim, self.pressure, self.viscosity,
                                                  self.continuity)
        if self.viscosity == "monaghan":
            if self.a is None:
                self._a = monaghan_a(self.nu, self.h, self.c0, self.dim, self.kernel, self.b)
            else:
                self._a = self.a
                self.nu = monaghan_nu(self.a, self.h, self.c0, self.dim, self.kernel, self.b)
                if self.rho0 is not None:
                    self.mu = self.nu * self.rho0

    def check(self, src, dst, graph):
        self._bind_dim(graph)
        need_density(type(self).__name__, [src, dst])
        for ref in (src, dst):
            if "v" not in ref.set.fields:
                raise GraphError(f"{type(self).__name__}: node set {ref.label!r} has no velocity 'v'")

    def limits(self, edgeset, ctx):
        """Viscous ``dt <= 0.125 s^2 / nu`` with ``s = h/2`` (s), on each receiving set."""
        from pnd.limits import SAFETY, Limit

        nu = self.nu
        if nu is None and self.mu is not None:
            rho = edgeset.dst.set.fields.get("rho")
            rho_min = self.rho0 if self.rho0 is not None else (float(rho.min()) if rho is not None and rho.size else None)
            nu = None if not rho_min else self.mu / rho_min
        if not self.viscosity or not nu:
            return []
        dt = SAFETY["viscous"] * (0.5 * self.h) ** 2 / nu
        return [Limit("viscous", dt, edgeset.dst.set.name, f"h = {self.h:.4g} m, nu = {nu:.4g} m^2/s, 0.125 (h/2)^2/nu")]

    @property
    def coefficient(self) -> float:
        """``a h c0`` (m^2/s) for Monaghan, ``2 mu`` (Pa s) for Morris, 0 otherwise."""
        if self.viscosity == "monaghan":
            self._need_dim()
            return self._a * self.h * self.c0
        if self.viscosity == "morris":
            return 2.0 * self.mu
        return 0.0

    def params(self):
        self._need_dim()
        _, scale = gradient_factor_scaled(self.kernel, self.dim)
        return (self.h, self.coefficient, self.b * self.h * self.h, 1.0 if self.approach_only else 0.0,
                1.0 / self.h, scale(self.h))

    def param_dict(self):
        d = {"h": self.h}
        if self.viscosity == "morris":
            d["mu"] = self.mu
        elif self.viscosity == "monaghan":
            if self.dim is not None:
                d["a"] = self._a
            if self.nu is not None:
                d["nu"] = self.nu
            d["c0"] = self.c0
            d["b"] = self.b
        return d

    def describe(self):
        terms = [t for t, on in (("pressure", self.pressure), (self.viscosity or "", bool(self.viscosity)),
                                 ("continuity", self.continuity)) if on]
        ps = ", ".join(f"{k}={v:g}" for k, v in self.param_dict().items())
        return f"{self.name}[{'+'.join(terms)}]({self.kernel}, {ps})"


class PressureForce(SPHForce):
    """Only the symmetric pressure force ``-m_i m_j (P_i/rho_i^2 + P_j/rho_j^2) grad W`` (N)."""

    name = "sph_pressure"

    def __init__(self, h, kernel="lucy"):
        super().__init__(h, kernel, pressure=True, viscosity=None, continuity=False)


class MorrisViscosity(SPHForce):
    """Only Morris' laminar viscosity with dynamic viscosity ``mu`` (Pa s) (or ``nu`` and ``rho0``)."""

    name = "sph_morris"

    def __init__(self, h, mu=None, kernel="lucy", nu=None, rho0=None):
        super().__init__(h, kernel, pressure=False, viscosity="morris", continuity=False, mu=mu, nu=nu, rho0=rho0)


class MonaghanViscosity(SPHForce):
    """Only the paper's Eq. 2 viscosity; give ``a``, or ``nu`` (m^2/s) / ``mu`` (with ``rho0``), and ``c0``."""

    name = "sph_monaghan"

    def __init__(self, h, c0, kernel="lucy", nu=None, mu=None, a=None, rho0=None, b=0.01, approach_only=False):
        super().__init__(h, kernel, pressure=False, viscosity="monaghan", continuity=False,
                         mu=mu, nu=nu, a=a, rho0=rho0, c0=c0, b=b, approach_only=approach_only)


class ContinuityDensity(SPHForce):
    """Only the continuity rate ``drho_i = sum_j m_j v_ij . grad_i W_ij`` (kg/(m^3 s))."""

    name = "sph_continuity"

    def __init__(self, h, kernel="lucy"):
        super().__init__(h, kernel, pressure=False, viscosity=None, continuity=True)


# --------------------------------------------------------------------------------------
# viscous no-slip exchange with solid (moving) boundary particles
# --------------------------------------------------------------------------------------
@functools.cache
def _solid_pair(kname, dim, visc):
    fg, _ = gradient_factor_scaled(kname, dim)
    MOR = visc == "morris"
    D = dim

    # p = (h (m), coefficient, b h^2 (m^2), 1/h (1/m), C of the kernel gradient)
    @njit(inline="always")
    @by_name(src=("m", "v"), dst=("m", "v"), acc=("f",), p=("h", "visc", "bh2", "inv_h", "C"))
    def pair(i, j, e, d, r, src, dst, ef, p, acc):
        if r > 0.0:
            F = fg(r, p.inv_h, p.C)
            c2 = p.visc * dst.m[i] * src.m[j] * F
            f = acc.f
            if MOR:
                for c in range(D):
                    f[i, c] += c2 * (dst.v[i, c] - src.v[j, c])
            else:
                vr = 0.0
                for c in range(D):
                    vr += (dst.v[i, c] - src.v[j, c]) * d[c]
                s = c2 * vr / (r * r + p.bh2)
                for c in range(D):
                    f[i, c] += s * d[c]

    return pair


class SolidViscosity(SPHKind):
    """No-slip viscous exchange between fluid and solid particles (paper: "viscous forces like Eq. 2").

    The solid end has no density; ``rho0`` stands for both densities:

    * ``"monaghan"``: ``f_i += m_i m_j a h c0 (v_ij . x_ij) / (rho0 (r^2 + b h^2)) grad_i W``;
    * ``"morris"``: ``f_i += 2 mu m_i m_j / rho0^2 (dW/dr / r) v_ij``.

    Symmetric (the solid receives the reaction; momentum is conserved).  Reads
    ``m`` and ``v`` on both ends: works with Solid, Dual and Wall sets.  The
    pressure/contact part of a solid boundary is the Eq. 4 repulsion.
    """

    name = "sph_solid_viscosity"
    src_reads = ("m", "v")
    dst_reads = ("m", "v")
    writes = ("f",)
    symmetric = True

    def __init__(self, h, rho0, viscosity="monaghan", mu=None, nu=None, a=None, c0=None, kernel="lucy", b=0.01):
        super().__init__(h, kernel)
        self.rho0 = positive("SolidViscosity", "rho0", rho0, "kg/m^3")
        self.c0 = None if c0 is None else positive("SolidViscosity", "c0", c0, "m/s")
        self.b = positive("SolidViscosity", "b", b, "(dimensionless)", allow_zero=True)
        if viscosity is None:
            raise GraphError("SolidViscosity: viscosity must be 'morris' or 'monaghan'")
        self.viscosity = viscosity
        self.mu, self.nu, self.a = _viscosity_args("SolidViscosity", viscosity, mu, nu, a, self.rho0, self.c0)

    def _make(self):
        self.pair = _solid_pair(self.kernel, self.dim, self.viscosity)
        if self.viscosity == "monaghan":
            self._a = self.a if self.a is not None else monaghan_a(self.nu, self.h, self.c0, self.dim, self.kernel, self.b)

    def check(self, src, dst, graph):
        self._bind_dim(graph)
        for ref in (src, dst):
            for name in ("x", "m", "v", "f"):
                if name not in ref.set.fields:
                    raise GraphError(f"SolidViscosity: node set {ref.label!r} ({ref.set.kind.name}) has no {name!r}")

    def params(self):
        self._need_dim()
        if self.viscosity == "morris":
            c = 2.0 * self.mu / self.rho0 ** 2
        else:
            c = self._a * self.h * self.c0 / self.rho0
        _, scale = gradient_factor_scaled(self.kernel, self.dim)
        return (self.h, c, self.b * self.h * self.h, 1.0 / self.h, scale(self.h))

    def param_dict(self):
        return {"h": self.h, "rho0": self.rho0} | ({"mu": self.mu} if self.mu is not None else {"a": self.a})


__all__ = ["SPHForce", "PressureForce", "MorrisViscosity", "MonaghanViscosity", "ContinuityDensity",
           "SolidViscosity", "monaghan_a", "monaghan_nu"]


def lattice_stencil(kernel, dim, dx, h):
    """The neighbours of a lattice site within ``h`` (m) on a square/cubic lattice of spacing ``dx`` (m):
    ``(offsets (n, dim) m, distances (n,) m, F = (dW/dr) / r (n,))`` for kernel ``kernel``."""
    import numpy as np

    from pnd.sph.kernels import dwdr_numpy

    n = int(np.ceil(h / dx)) + 1
    ax = np.arange(-n, n + 1, dtype=float) * dx
    grid = np.stack([a.ravel() for a in np.meshgrid(*([ax] * dim), indexing="ij")], 1)
    r = np.sqrt((grid ** 2).sum(1))
    sel = (r > 0) & (r < h)
    g, r = grid[sel], r[sel]
    return g, r, dwdr_numpy(kernel, dim, r, h) / r


def lattice_viscosity_factor(viscosity, kernel="lucy", dim=3, h_over_dx=1.5, b=0.01) -> float:
    """``nu_lattice / nu``: shear viscosity of the discrete operator on a square/cubic lattice.

    Particles of spacing ``dx`` on a perfect lattice, a long-wave shear flow
    ``u_x(y)``: the viscous term's lattice sum replaces the continuum moment
    ``int (dW/dr / r) y^2 dV = -1`` (Morris) or
    ``int (dW/dr / r) x^2 y^2 / (r^2 + b h^2) dV = -kappa / (d + 2)`` (Monaghan),
    so a run behaves as if its viscosity were this factor times the prescribed
    one.  At the paper's ``h = 1.5 dx`` the Monaghan factor is about 0.1 (2D Lucy):
    only the diagonal neighbours carry shear.  Divide ``nu`` by the factor to
    calibrate a lattice-like packing.
    """
    import numpy as np

    name = check_kernel(kernel, dim)
    if viscosity not in ("morris", "monaghan"):
        raise GraphError(f"lattice_viscosity_factor: unknown viscosity {viscosity!r}")
    h = float(h_over_dx)
    g, r, F = lattice_stencil(name, dim, 1.0, h)
    x, y = g[:, 0], g[:, 1]
    if viscosity == "morris":
        return float(-np.sum(F * y * y))
    kappa = monaghan_factor(name, dim, float(b))
    return float(-(dim + 2) / kappa * np.sum(F * x * x * y * y / (r * r + b * h * h)))
