"""SPH heat conduction (Cleary & Monaghan 1999), an edge kind.

For destination particle ``i`` and source neighbours ``j`` within ``h``::

    dT_i/dt = 1/c_p,i  sum_j  m_j / (rho_i rho_j)  k_ij  (T_i - T_j)  F_ij          (K/s)

    k_ij = 4 k_i k_j / (k_i + k_j)      (W/(m K); 0 when k_i = k_j = 0)
    F_ij = (r_ij . grad_i W_ij) / (r_ij^2 + eta^2) = (dW/dr / r) r^2 / (r^2 + eta^2)   (1/m^(d+2))

``F_ij <= 0``, so a hotter ``i`` cools and a colder one warms: heat flows hot
-> cold.  The pair term times ``m_i c_p,i`` is antisymmetric in ``(i, j)``, so
``sum_i m_i c_p,i T_i`` is conserved to round-off where every node set of
the edge integrates its temperature.  For equal conductivities ``k_ij = 2k``
and the sum is Brookshaw's approximation of ``(1/rho) div(k grad T)``, i.e.
the law discretises ``rho c_p dT/dt = div(k grad T)``.
"""
from __future__ import annotations

import math

import numpy as np

from pnd.edges.layout import by_name
from pnd.jit import njit
from pnd.edges.base import EdgeKind, finite, positive
from pnd.errors import GraphError
from pnd.field import Field
from pnd.periodic import min_image_np
from pnd.heat.kernel import lucy_dw_over_r, lucy_sigma

NAN = float("nan")
TEMPERATURE = Field("T", (), role="state", default=NAN, unit="K", doc="temperature")
DTDT = Field("dTdt", (), role="accum", unit="K/s", doc="temperature rate, summed by heat edges every tick")
KAPPA = Field("kappa", (), role="param", default=NAN, unit="W/(m K)", doc="thermal conductivity (>= 0)")
CP = Field("cp", (), role="param", default=NAN, unit="J/(kg K)", positive=True, doc="specific heat capacity")
RHO = Field("rho", (), role="param", default=NAN, unit="kg/m^3", positive=True,
            doc="mass density (constant; allocated by heat edges on sets that have none)")

HEAT_FIELDS = (TEMPERATURE, DTDT, KAPPA, CP, RHO)
MATERIAL = {"T": ("K", TEMPERATURE), "kappa": ("W/(m K)", KAPPA), "cp": ("J/(kg K)", CP), "rho": ("kg/m^3", RHO)}


@njit(inline="always")
@by_name(src=("T", "kappa", "rho", "m"), dst=("T", "kappa", "rho", "cp"), acc=("dTdt",), p=("h", "eta2", "sigma"))
def _heat_pair(i, j, e, d, r, src, dst, ef, p, acc):
    # p = (h (m), eta^2 (m^2), sigma (1/m^d)).  Read the fields where they are used: unpacking
    # them into locals in the hot loop made this loop 10x slower (refcounting), measured on a
    # 1600-particle scene.
    if r >= p.h:
        return
    ks = dst.kappa[i] + src.kappa[j]
    if ks <= 0.0:
        return
    F = lucy_dw_over_r(r, p.h, p.sigma)
    if p.eta2 > 0.0:
        F *= r * r / (r * r + p.eta2)
    acc.dTdt[i] += (src.m[j] / (dst.rho[i] * src.rho[j]) * (4.0 * dst.kappa[i] * src.kappa[j] / ks)
                    * (dst.T[i] - src.T[j]) * F / dst.cp[i])


def _values(name, value, unit, allow_zero, n=None):
    """Validate a material value (scalar or per-node array): GraphError naming the parameter."""
    if value is None:
        return None
    a = np.asarray(value, dtype=np.float64) if not isinstance(value, (int, float)) else np.float64(value)
    if np.ndim(a) == 0:
        if name == "T":
            return finite("HeatConduction", name, float(a))
        return positive("HeatConduction", name, float(a), unit, allow_zero=allow_zero)
    if n is None:
        raise GraphError(f"HeatConduction: parameter {name} must be one number ({unit}); give per-node values with pnd.heat.set_material")
    if a.shape != (n,):
        raise GraphError(f"HeatConduction: parameter {name} must be a number or an array of {n} values ({unit}), got shape {a.shape}")
    bad = ~np.isfinite(a)
    if name != "T":
        bad |= (a < 0) | ((a == 0) & (not allow_zero))
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        cond = "finite" if name == "T" else f"finite and {'>= 0' if allow_zero else '> 0'}"
        raise GraphError(f"HeatConduction: parameter {name} ({unit}) must be {cond}; node {k} has {a[k]!r}")
    return a


def set_material(nodes, kappa=None, cp=None, rho=None, T=None):
    """Give a node set its thermal fields, allocating them where missing.

    ``nodes`` is a NodeSet (or NodeRef; a subset sets only its nodes).  Values
    are numbers or per-node arrays: ``kappa`` (W/(m K), >= 0), ``cp``
    (J/(kg K), > 0), ``rho`` (kg/m^3, > 0; on a Fluid this sets its density),
    ``T`` (K).  Bad values raise GraphError naming the parameter, and nothing
    is changed.  Call it before or after connecting a heat edge.
    """
    ns = getattr(nodes, "set", nodes)
    idx = getattr(nodes, "index", None)
    n = ns.n if idx is None else idx.size
    vals = {"kappa": _values("kappa", kappa, "W/(m K)", True, n), "cp": _values("cp", cp, "J/(kg K)", False, n),
            "rho": _values("rho", rho, "kg/m^3", False, n), "T": _values("T", T, "K", False, n)}
    for name, v in vals.items():
        if v is None:
            continue
        arr = ns.require(MATERIAL[name][1])
        if idx is None:
            arr[...] = v
        else:
            arr[idx] = v
    if "T" in ns.fields:
        ns.require(DTDT)


class HeatConduction(EdgeKind):
    """SPH heat conduction between particles within ``h`` (Cleary-Monaghan form, see the module).

    Parameters
    ----------
    h : float
        Support radius (m) of the Lucy kernel (LAMMPS convention: ``W = 0`` for
        ``r >= h``); typically 2.5-3 particle spacings.
    kappa, cp, rho, T : float, optional
        Conductivity (W/(m K), >= 0), specific heat (J/(kg K), > 0), density
        (kg/m^3, > 0) and initial temperature (K) given to each end's node set
        *where that field does not exist yet*; existing fields (set by an
        earlier heat edge, by :func:`set_material`, or a Fluid's own ``rho``)
        are left as they are.  A field that is neither present nor given is
        an error naming it.  One instance may serve several edge sets of
        graphs of one dimension (the kernel's normalisation depends on it).
    eta : float
        Regularisation length (m) in ``r^2 + eta^2``; default 0, because the
        Lucy kernel's ``(dW/dr)/r`` is finite at ``r = 0``.

    Allocates on both ends ``T`` (K, state), ``dTdt`` (K/s, accumulator),
    ``kappa``, ``cp`` and, on sets without one, a constant ``rho``.  Fluid
    and Solid sets integrate ``T`` with ``dTdt`` in two half steps per tick
    (their kinds list ``("T", "dTdt")`` in ``rates``); Wall sets do not, so
    wall particles are fixed-temperature boundaries whose ``dTdt`` is the
    heat they absorb divided by ``m c_p`` (a flux diagnostic).
    """

    name = "heat"
    connectivity = "radius"
    src_reads = ("T", "kappa", "rho", "m")
    dst_reads = ("T", "kappa", "rho", "cp")
    writes = ("dTdt",)
    src_new = HEAT_FIELDS
    dst_new = HEAT_FIELDS
    symmetric = True
    pair = staticmethod(_heat_pair)   # not a bound method: one compiled loop for every instance

    def __init__(self, h, kappa=None, cp=None, rho=None, T=None, eta=0.0):
        self.h = positive("HeatConduction", "h", h, "m")
        self.eta = positive("HeatConduction", "eta", eta, "m", allow_zero=True)
        self.material = {"kappa": _values("kappa", kappa, "W/(m K)", True), "cp": _values("cp", cp, "J/(kg K)", False),
                         "rho": _values("rho", rho, "kg/m^3", False), "T": _values("T", T, "K", False)}
        self._dim = None  # the graph's dimension, bound on the first connect (see params)

    @property
    def cutoff(self) -> float:
        return self.h

    def _missing(self, src, dst):
        """``[(node set, material field, value)]`` to give the ends that lack a material field."""
        pending = []
        for ns in dict.fromkeys((src.set, dst.set)):
            for name in ("m",):
                if name not in ns.fields:
                    raise GraphError(f"HeatConduction: node set {ns.name!r} ({ns.kind.name}) has no mass 'm'")
            for name, (unit, _) in MATERIAL.items():
                if name in ns.fields:
                    continue
                v = self.material[name]
                if v is None:
                    raise GraphError(f"HeatConduction: node set {ns.name!r} ({ns.kind.name}) has no {name!r} ({unit}); "
                                     f"pass {name}=... to HeatConduction or call pnd.heat.set_material({ns.name}, {name}=...) first")
                pending.append((ns, name, v))
        return pending

    def check(self, src, dst, graph):
        # the kernel's normalisation depends on the dimension: one instance serves graphs of one dimension
        if self._dim is not None and self._dim != graph.dim:
            raise GraphError(f"HeatConduction: this instance is already used in a {self._dim}-D scene; make one per scene")
        self._missing(src, dst)
        self._dim = graph.dim

    def attach(self, edgeset):
        # A material field still wholly at its NaN default was allocated by this connect (check found it
        # missing, and NaN is refused everywhere else): fill it from the kind's values.  Found here
        # rather than handed over from check, so that no edge set's state is left on the kind.
        for ns in dict.fromkeys((edgeset.src.set, edgeset.dst.set)):
            for name in MATERIAL:
                v = self.material[name]
                a = ns.fields[name]
                if v is not None and a.size and np.all(np.isnan(a)):
                    a[...] = v

    def prepare(self, edgeset):
        for ns in dict.fromkeys((edgeset.src.set, edgeset.dst.set)):
            for name, cond in (("kappa", lambda a: a >= 0), ("cp", lambda a: a > 0), ("rho", lambda a: a > 0)):
                a = ns.fields[name]
                bad = ~(np.isfinite(a) & cond(a))
                if np.any(bad):
                    k = int(np.flatnonzero(bad)[0])
                    raise GraphError(f"HeatConduction on {edgeset.key}: field {name!r} ({MATERIAL[name][0]}) of node set "
                                     f"{ns.name!r} must be finite and {'>= 0' if name == 'kappa' else '> 0'}; node {k} has {a[k]!r}")

    def limits(self, edgeset, ctx):
        """The "heat" criterion ``dt <= 2 / max_i G_i`` (s) for each set that integrates T.

        ``G_i = 2 sum_j c_ij`` bounds (Gershgorin) the largest decay rate of the
        linear system ``dT_i/dt = -sum_j c_ij (T_i - T_j)`` built from *every*
        heat edge set into node set ``i``, with ``c_ij = m_j K_ij |F_ij| /
        (rho_i rho_j c_p,i)`` at the current positions.  The half-step rate
        scheme multiplies a mode of rate ``lambda`` by ``(1 - lambda dt / 2)^2``
        per tick: stable for ``lambda dt <= 4``, monotone for ``<= 2``; the bound
        keeps every mode monotone.  On a uniform lattice with ``h = 3 dx`` it is
        ``0.55 dx^2 / alpha`` in 2D (``0.06 h^2 / alpha``).  Wall sets (T not
        integrated) impose no limit.  Moving particles change ``G``; the bound is
        evaluated when the Simulation is built.
        """
        from pnd.limits import Limit

        out = []
        for ns in dict.fromkeys((edgeset.src.set, edgeset.dst.set)):
            if ns.n == 0 or not any(q == "T" for q, _ in ns.kind.rates):
                continue
            # report each node set once, from the first heat edge set into it
            first = next(es for es in ctx.graph.edges.values() if isinstance(es.law, HeatConduction)
                         and ns in (es.src.set, es.dst.set))
            if first is not edgeset:
                continue
            G = gershgorin_rates(ctx.graph, ns)
            if G.size == 0 or G.max() <= 0:
                continue
            i = int(np.argmax(G))
            out.append(Limit("heat", 2.0 / float(G[i]), ns.name,
                             f"Gershgorin decay rate <= {G[i]:.4g} 1/s at node {i}; monotone for dt <= 2/rate"))
        return out

    def params(self):
        if self._dim is None:
            raise GraphError("HeatConduction: not connected to a graph")
        return (self.h, self.eta * self.eta, lucy_sigma(self._dim, self.h))

    def param_dict(self):
        return {"h": self.h, "eta": self.eta}


def gershgorin_rates(graph, ns) -> np.ndarray:
    """Per-node bound ``G_i = 2 sum_j c_ij`` (1/s) on the decay rates of node set ``ns``'s temperatures
    from every heat edge set into it (see :meth:`HeatConduction.limits`)."""
    from pnd.solver.neighbours import build_csr

    box = graph.box
    L, per = box.length, box.periodic_mask
    G = np.zeros(ns.n)
    for es in graph.edges.values():
        law = es.law
        if not isinstance(law, HeatConduction):
            continue
        s, d = es.src.set, es.dst.set
        for a, b in ([(s, d)] + ([(d, s)] if s is not d else [])):
            if b is not ns or a.n == 0:
                continue
            off, ind = build_csr(b.fields["x"], a.fields["x"], box.lo, L, per, law.h, a is b)
            i = np.repeat(np.arange(b.n), np.diff(off))
            j = np.asarray(ind)
            dd = b.fields["x"][i] - a.fields["x"][j]
            dd = min_image_np(dd, L, per, ties="up")
            r = np.sqrt(np.sum(dd * dd, axis=1))
            keep = r < law.h
            i, j, r = i[keep], j[keep], r[keep]
            q = r / law.h
            F = 12.0 * lucy_sigma(graph.dim, law.h) * (1.0 - q) ** 2 / law.h ** 2
            if law.eta > 0:
                F = F * r * r / (r * r + law.eta ** 2)
            ki, kj = b.fields["kappa"][i], a.fields["kappa"][j]
            ks = ki + kj
            K = np.where(ks > 0, 4.0 * ki * kj / np.where(ks > 0, ks, 1.0), 0.0)
            cij = a.fields["m"][j] / (b.fields["rho"][i] * a.fields["rho"][j]) * K * F / b.fields["cp"][i]
            G += 2.0 * np.bincount(i, weights=cij, minlength=b.n)
    return G


def heat_content(graph, sets=None) -> float:
    """``sum m c_p T`` (J, relative to 0 K) over the node sets (names) that carry a temperature."""
    total = 0.0
    for ns in graph.nodes.values():
        if (sets is None or ns.name in sets) and "T" in ns.fields and "cp" in ns.fields:
            total += float(np.sum(ns.fields["m"] * ns.fields["cp"] * ns.fields["T"]))
    return total


def heat_flow(nodeset) -> float:
    """``sum m c_p dT/dt`` (W): the heat flowing into a node set at the current tick (e.g. into a wall)."""
    f = nodeset.fields
    return float(np.sum(f["m"] * f["cp"] * f["dTdt"]))
