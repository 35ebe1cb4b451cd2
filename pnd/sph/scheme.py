"""``pnd.sph.fluid``: connect a complete weakly compressible SPH scheme in one call.

    g = pnd.Graph(2, pnd.Box((0, -3 * dx), (L, H + 3 * dx), periodic=(True, False)))
    water = g.add_nodes("water", pnd.Fluid, x=xf, m=rho0 * dx**2, rho=rho0)
    plates = g.add_nodes("plates", pnd.Wall, x=xw, m=rho0 * dx**2)
    pnd.sph.fluid(g, water, h=2.5 * dx, rho0=rho0, c0=c0, mu=1e-3, walls=[plates], body=(1e-4, 0))
    sim = pnd.Simulation(g, dt=pnd.sph.sph_dt(2.5 * dx, c0, nu=1e-6, dim=2))

What it connects (each piece is an ordinary edge kind, usable alone):

* ``density="summation"``: :class:`SummationDensity` fluid -> fluid (sets ``rho``),
  then wall -> fluid for every Wall set; ``"continuity"``: the ``drho`` term
  inside :class:`SPHForce` (the Fluid updater integrates ``rho``).
* :class:`TaitEOS` on the fluid (sets ``p``).
* Wall sets (``pnd.Wall``): :func:`connect_wall` (extrapolated pressure and
  ghost velocity), then :class:`SPHForce` wall -> fluid, symmetric.
* Moving solid sets (``Solid``, ``Dual``) in ``walls``: :class:`SolidViscosity`
  (no-slip viscous exchange of the Eq. 2 type); their contact/pressure part is
  the Eq. 4 repulsion, connected separately.
* ``body``: ``pnd.edges.body.BodyForce`` on the fluid, and the same
  acceleration in the wall pressure extrapolation.
* ``fused=True``: one :class:`SPHForce` pass (pressure + viscosity
  (+ continuity)) per pair of sets; ``False``: separate kinds.
"""
from __future__ import annotations

import math

import numpy as np

from pnd.errors import GraphError
from pnd.sph.boundary import connect_wall
from pnd.sph.density import SummationDensity
from pnd.sph.eos import TaitEOS
from pnd.sph.forces import (ContinuityDensity, MonaghanViscosity, MorrisViscosity, PressureForce, SolidViscosity,
                            SPHForce)
from pnd.sph.kernels import check_kernel


def fluid(graph, fluid, h: float, rho0: float, c0: float, mu: float | None = None, nu: float | None = None,
          density: str = "continuity", viscosity: str = "morris", kernel: str = "lucy", walls=(),
          body: np.typing.ArrayLike | None = None, no_slip: str = "ghost", fused: bool = True, b: float = 0.01,
          approach_only: bool = False, rel: str = "sph") -> dict:
    """Connect the SPH scheme for node set ``fluid``; returns ``{name: EdgeSet}``.

    Parameters
    ----------
    graph : pnd.Graph
    fluid : NodeSet, NodeRef or name
        A ``pnd.Fluid`` set (needs ``rho``).
    h : float
        Support radius (m).
    rho0, c0 : float
        Reference density (kg/m^3) and sound speed (m/s).
    mu, nu : float
        Dynamic (Pa s) or kinematic (m^2/s) viscosity; give one.
    density : {"continuity", "summation"}
    viscosity : {"morris", "monaghan"}
        Morris' laminar form, or the paper's Eq. 2 with ``a`` derived from ``nu``.
    kernel : {"lucy", "cubic", "wendland"}
    walls : sequence of node sets
        ``Wall`` sets get the extrapolated boundary; ``Solid``/``Dual`` sets the viscous exchange.
    body : sequence of float or None
        Body acceleration on the fluid (m/s^2), e.g. ``(0, -9.81)``.
    no_slip : {"ghost", "wall"}
        Velocity the viscous terms see on Wall particles (see :mod:`pnd.sph.boundary`).
    fused : bool
        One pass for pressure + viscosity (+ continuity), or one kind per term.
    b, approach_only :
        Options of the Monaghan term (:class:`SPHForce`).
    """
    f = graph.ref(fluid)
    check_kernel(kernel, graph.dim)
    if density not in ("continuity", "summation"):
        raise GraphError(f"pnd.sph.fluid: density must be 'continuity' or 'summation', got {density!r}")
    if viscosity not in ("morris", "monaghan"):
        raise GraphError(f"pnd.sph.fluid: viscosity must be 'morris' or 'monaghan', got {viscosity!r}")
    if (mu is None) == (nu is None):
        raise GraphError("pnd.sph.fluid: give exactly one of mu (Pa s) or nu (m^2/s)")
    refs = [graph.ref(w) for w in walls]
    fixed = [w for w in refs if not w.set.kind.moves]
    moving = [w for w in refs if w.set.kind.moves]
    cont = density == "continuity"
    vis = dict(mu=mu, nu=nu, rho0=rho0)
    if viscosity == "monaghan":
        vis.update(c0=c0, b=b, approach_only=approach_only)
    out = {}
    # Build every law first, so that a bad parameter raises before the graph changes.
    if fused:
        force = lambda: SPHForce(h, kernel, pressure=True, viscosity=viscosity, continuity=cont, **vis)  # noqa: E731
        parts = [("force", force)]
    else:
        if viscosity == "morris":
            vlaw = lambda: MorrisViscosity(h, mu=mu, nu=nu, rho0=rho0, kernel=kernel)  # noqa: E731
        else:
            vlaw = lambda: MonaghanViscosity(h, c0, kernel=kernel, nu=nu, mu=mu, rho0=rho0, b=b,  # noqa: E731
                                             approach_only=approach_only)
        parts = [("pressure", lambda: PressureForce(h, kernel)), ("viscosity", vlaw)]
        if cont:
            parts.append(("continuity", lambda: ContinuityDensity(h, kernel)))
    for _, mk in parts:
        mk()
    eos = TaitEOS(rho0, c0)
    solid = [lambda: SolidViscosity(h, rho0, viscosity, mu=mu, nu=nu, c0=c0, kernel=kernel, b=b) for _ in moving]
    for mk in solid:
        mk()
    if body is not None:
        from pnd.edges.body import BodyForce

        bf = BodyForce(body)
    # -- connect
    if not cont:
        out["density"] = graph.connect(f, f"{rel}_density", f, SummationDensity(h, kernel))
        for w in fixed:
            out[f"density_{w.label}"] = graph.connect(w, f"{rel}_density", f, SummationDensity(h, kernel))
    out["eos"] = graph.connect(f, f"{rel}_eos", f, eos)
    for w in fixed:
        out[f"wall_sums_{w.label}"], out[f"wall_state_{w.label}"] = connect_wall(
            graph, f, w, h, rho0, c0, g=body, kernel=kernel, no_slip=no_slip, rel=rel)
    for name, mk in parts:
        out[name] = graph.connect(f, f"{rel}_{name}", f, mk())
        for w in fixed:
            out[f"{name}_{w.label}"] = graph.connect(w, f"{rel}_{name}", f, mk())
    for w, mk in zip(moving, solid):
        out[f"viscosity_{w.label}"] = graph.connect(w, f"{rel}_viscosity", f, mk())
    if body is not None:
        out["body"] = graph.connect(f, f"{rel}_body", f, bf)
    return out


def sph_dt(h, c0, nu=None, dim=3, body=None, courant=1.0) -> float:
    """A time step (s) within the usual WCSPH limits, written with the support radius ``h`` (m).

    ``dt = courant * min(0.125 h / c0, h^2 / (32 nu), 0.25 sqrt(h / (2 |g|)))``: the
    textbook ``0.25 s / c``, ``0.125 s^2 / nu``, ``0.25 sqrt(s / |g|)`` with ``s = h / 2``.
    """
    dt = 0.125 * h / c0
    if nu:
        dt = min(dt, h * h / (32.0 * nu))
    if body is not None:
        gm = float(np.linalg.norm(body))
        if gm > 0:
            dt = min(dt, 0.25 * math.sqrt(0.5 * h / gm))
    return courant * dt


def lattice(lo, hi, dx, jitter=0.0, seed=0) -> np.ndarray:
    """Cell-centred square/cubic lattice of spacing ``dx`` (m) filling ``[lo, hi)``; optional jitter (fraction of dx)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    axes = [lo[k] + dx * (np.arange(int(round((hi[k] - lo[k]) / dx))) + 0.5) for k in range(lo.size)]
    x = np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)
    if jitter:
        x = x + jitter * dx * np.random.default_rng(seed).uniform(-0.5, 0.5, x.shape)
    return x
