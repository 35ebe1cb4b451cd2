"""Build the peristalsis scene: one graph, one scheduler.

``scene = build("tiny")`` returns a :class:`Scene` with

* ``scene.graph``: node sets ``membrane`` (``pnd.Dual``: lattice-spring
  particles that are also the input and output neurons; subsets
  ``sensor`` and ``motor``), ``fluid`` (``pnd.Fluid``, SPH), ``h1``, ``h2``
  (hidden ``pnd.Neuron`` layers) and, for ``action_space="multi"``, ``q``
  (``2**n_sections`` output neurons);
* edge sets: Hooke bonds + tethers + gated drive on the membrane, the SPH
  scheme on the fluid with the membrane's viscous exchange, the Eq. 4
  repulsion fluid <-> membrane, and the dense signal edges
  ``membrane.sensor -> h1 -> h2 -> membrane.motor`` (or ``-> q``);
* ``scene.sim``: the ``pnd.Simulation`` (dt, dT) that advances all of it; its
  neuron clock puts the Q-values into the motor duals' ``a`` every dT, and
  ``scene.sim.network`` is the torch module sharing those parameters.

Metadata: ``scene.section`` (section of every membrane particle),
``scene.fluid_volume``, ``scene.section_volume``, and measurement helpers
(:meth:`Scene.com`, :meth:`Scene.section_volumes`, :meth:`Scene.leaked`).
"""
from __future__ import annotations

import contextlib

import numpy as np

import pnd
from pnd.errors import GraphError
from pnd.scenes.peristalsis import geometry
from pnd.scenes.peristalsis.presets import Preset, get_preset

FRICTION_RANGE = 1.25
"""Default range of the surface friction in fluid spacings: the first fluid layer (at about one spacing from
the membrane) is within it, the second (at about two) is not."""


def _dense(act, **kw):
    return pnd.Dense(act=act, **kw)



#: fluid particles from which the tube's pair loops walk only the list entries within the cutoff
#: (``Simulation(tighten=True)``), or ``None``: never.  5,000 puts the paper tube (12,078 fluid) above it
#: and the laptop (1,032) and tiny (160) tubes below.  Measured with ``benchmarks/bench_episode_ticks.py``
#: (``--no-tighten`` for the before), 2026-12-21, one process each, both at once: the paper tube 15.5 / 16.7 ms
#: per contracting tick against 20.7 / 22.5 without, 8.6 / 8.8 at rest against 9.6 / 10.4; the laptop tube
#: 0.72 against 0.68 and 0.51 against 0.41 ms, tiny 0.30 against 0.29 and 0.24 against 0.14 ms (slower: short
#: lists, where the pass costs more than it saves).  The first two episodes of ``train --preset paper`` took
#: 347 s with it against 486 s without, and since the threaded Newton loop splits its blocks by the list's
#: build (2026-12-22) they reprint the committed ``results/paper`` run to every digit (``results/tighten-check``).
TIGHTEN_FROM: int | None = 5000


class Scene:
    """A built peristalsis scene (graph + simulation + metadata); see the module docstring."""

    def __init__(self, p: Preset, seed: int = 0, settle: bool = True):
        from pnd.extras import require

        torch = require("torch", "the peristalsis scene")

        self.preset = p
        self.seed = int(seed)
        dim = p.dim
        xm, bonds, ring, section = geometry.membrane(p)
        self.ring = ring
        self.section = section
        B = 2.0 * p.radius + 2 * p.h
        lo = np.r_[0.0, np.full(dim - 1, -B)]
        hi = np.r_[p.length, np.full(dim - 1, B)]
        g = pnd.Graph(dim, pnd.Box(lo, hi, periodic=(True,) + (False,) * (dim - 1)))
        mem = g.add_nodes("membrane", pnd.Dual, x=xm, m=p.membrane_mass)
        mem.add_subset("sensor", np.arange(mem.n))
        mem.add_subset("motor", np.arange(mem.n))
        g.connect(mem, "bond", mem, pnd.Hooke(k=p.k_bond), pairs=bonds)
        if p.bend > 0:
            g.connect(mem, "bend", mem, pnd.Hooke(k=p.bend), pairs=geometry.bending_bonds(p))
        if p.bend_around > 0 and dim == 3:
            g.connect(mem, "bend_around", mem, pnd.Hooke(k=p.bend_around), pairs=geometry.around_bending_bonds(p))
        if p.bend_angle > 0 and dim == 3:
            from pnd.edges.angle import connect_angles

            connect_angles(g, mem, geometry.ring_triplets(p), p.bend_angle, rel="ring_angle")
        if p.damping > 0:
            from pnd.scenes.peristalsis.damping import BondDamping

            g.connect(mem, "damping", mem, BondDamping(p.damping), pairs=bonds)
        g.connect(mem, "tether", mem, pnd.Tether(k=p.k_tether))
        if p.contraction == "hoop":
            from pnd.edges.tension import GatedTension

            tension = p.f0 / (2.0 * np.sin(np.pi / p.n_around))  # N: f0 towards the centre of a round ring
            g.connect(mem, "contract", mem, GatedTension(tension), pairs=geometry.ring_bonds(p))
        else:
            g.connect(mem, "contract", mem, pnd.Drive(p.f0, field="gate", axis=(np.zeros(dim), np.eye(dim)[0])))
        if p.r_min > 0 and p.k_stop > 0:
            from pnd.scenes.peristalsis.stop import RadialStop

            g.connect(mem, "stop", mem, RadialStop(p.r_min, p.k_stop))
        self.membrane = mem
        self.fluid = None
        if p.fluid:
            from pnd.edges.repulsion import Repulsion
            from pnd import sph as pnd_sph
            from pnd.scenes.peristalsis.viscosity import calibrated_mu

            xf, _ = geometry.fluid_lattice(p)
            mf = p.rho0 * p.fluid_spacing ** dim
            # the axial spacing is adjusted to close the periodic lattice: mass from the true cell volume
            nx = max(1, int(round(p.length / p.fluid_spacing)))
            mf = p.rho0 * (p.length / nx) * p.fluid_spacing ** (dim - 1)
            fl = g.add_nodes("fluid", pnd.Fluid, x=xf, m=mf, rho=p.rho0)
            pnd_sph.fluid(g, fl, h=p.h, rho0=p.rho0, c0=p.c0, mu=calibrated_mu(p), density=p.density,
                          viscosity=p.viscosity, kernel=p.kernel, walls=[mem] if p.wall_viscosity else [])
            if p.coupling == "surface":
                from pnd.edges.surface import connect_surface
                from pnd.topology.facets import surface_facets

                self._facets = surface_facets(bonds, dim, mem.n)
                self._facet_signs = geometry.outward_signs(p, xm, self._facets)
                rc, friction = None, None
                if p.surface_friction:  # the search must reach the first fluid layer, which sits beyond r_rep
                    rc = max(p.r_rep, p.friction_range or FRICTION_RANGE * p.fluid_spacing)
                    friction = dict(mu=p.mu, rho0=p.rho0, scale=p.friction_scale)
                connect_surface(g, fl, mem, self._facets, A=p.A_rep, r0=p.r_rep, rc=rc, friction=friction)
            else:
                g.connect(fl, "repulsion", mem, Repulsion(A=p.A_rep, r0=p.r_rep))
            self.fluid = fl
        # -- the neural network: sensor duals -> hidden neurons -> motor duals (or q neurons)
        torch.manual_seed(self.seed)
        layers = []
        prev = mem.subset("sensor")
        for k, n in enumerate(p.hidden):
            hk = g.add_nodes(f"h{k + 1}", pnd.Neuron, n=n)
            kw = dict(src_field="gate", src_groups=section) if k == 0 else {}
            layers.append(g.connect(prev, "signal", hk, _dense("relu", **kw)))
            prev = hk
        if p.action_space == "single":
            out = mem.subset("motor")
            layers.append(g.connect(prev, "signal", out, _dense("linear", dst_groups=section)))
            self._q_set, self._q_index = mem, self._first_of_each_section()
        else:
            out = g.add_nodes("q", pnd.Neuron, n=p.n_actions)
            layers.append(g.connect(prev, "signal", out, _dense("linear")))
            self._q_set, self._q_index = out, np.arange(p.n_actions)
        self.graph = g
        from pnd.solver.guards import Guards

        n_fluid = 0 if self.fluid is None else self.fluid.n
        self.sim = pnd.Simulation(g, p.dt, dT=p.dT, guards=Guards(density_tolerance=p.density_tolerance),
                                  tighten=TIGHTEN_FROM is not None and n_fluid >= TIGHTEN_FROM)
        self.network = self.sim.network
        self.fluid_volume = 0.0 if self.fluid is None else float(np.sum(self.fluid["m"]) / p.rho0)
        self.section_volume = geometry.nominal_section_volume(p)
        from pnd.scenes.peristalsis.reward import stroke_volume

        self.stroke_volume = stroke_volume(self.section_volume, p.r_min, p.radius, p.dim)
        self._counts = np.bincount(section, minlength=p.n_sections).astype(float)
        self.rest = None
        if settle:
            self.settle(p.settle)
        self.rest = self.capture()

    # -- structure ------------------------------------------------------------------------
    def _first_of_each_section(self):
        return np.array([np.flatnonzero(self.section == s)[0] for s in range(self.preset.n_sections)])

    @property
    def n_actions(self) -> int:
        return self.preset.n_actions

    def describe(self) -> dict:
        p = self.preset
        return {
            "preset": p.name, "dim": p.dim, "membrane_particles": self.membrane.n,
            "fluid_particles": 0 if self.fluid is None else self.fluid.n,
            "neurons": int(sum(ns.n for ns in self.graph.nodes.values() if ns.kind is pnd.Neuron)),
            "dt": p.dt, "dT": p.dT, "ticks_per_action": p.ticks_per_action, "actions_per_episode": p.actions,
            "ticks_per_episode": p.ticks_per_action * p.actions, "sections": p.n_sections,
            "fluid_volume": self.fluid_volume, "section_volume": self.section_volume,
            "stroke_volume": self.stroke_volume,
        }

    # -- measurements ------------------------------------------------------------------------
    def com(self) -> float:
        """Axial centre of mass of the fluid (m), from unwrapped positions."""
        if self.fluid is None:
            return 0.0
        return geometry.centre_of_mass_x(self.fluid["x"], self.fluid["m"])

    def section_volumes(self) -> np.ndarray:
        return geometry.section_volumes(self.preset, self.membrane["x"])

    def leaked(self) -> int:
        """Fluid particles outside the membrane: exactly, by the parity of a ray's crossings with the
        membrane's surface (:func:`geometry.leaked_ray`), with the surface coupling; by the local
        radius otherwise (the pair coupling keeps the test it was trained and reported with)."""
        if self.fluid is None:
            return 0
        fl = self.fluid
        if self.preset.coupling == "surface":
            return int(np.count_nonzero(geometry.leaked_ray(self.preset, self.membrane["x"], fl["x"], self._facets)))
        return geometry.leaked(self.preset, self.membrane["x"], fl["x"])

    def overreach(self) -> int:
        """Surface contacts met on facets stretched beyond the search's ``reach`` since the build
        (:mod:`pnd.edges.surface`; 0 means the nearest facet was always within the search)."""
        if self.fluid is None or "surface_over" not in self.fluid.fields:
            return 0
        return int(self.fluid["surface_over"].sum())

    def gates(self) -> np.ndarray:
        """Per-section mean gate: the network's input vector (0/1 per section)."""
        return np.bincount(self.section, weights=self.membrane["gate"], minlength=self.preset.n_sections) / self._counts

    observation = gates

    def q_values(self) -> np.ndarray:
        """The Q-values the last neuron tick left in the output layer (motor duals' ``a`` or ``q``)."""
        return self._q_set["a"][self._q_index].copy()

    # -- control ---------------------------------------------------------------------------
    def action_gates(self, action: int) -> np.ndarray:
        """Per-section gates (0/1) of action index ``action``: one-hot (single) or its bits (multi)."""
        n = self.preset.n_sections
        a = int(action)
        if not 0 <= a < self.n_actions:
            raise ValueError(f"action {a} outside [0, {self.n_actions})")
        if self.preset.action_space == "single":
            gsec = np.zeros(n)
            gsec[a] = 1.0
        else:
            gsec = ((a >> np.arange(n)) & 1).astype(float)
        return gsec

    def apply(self, action: int) -> None:
        """Set the membrane gates of action ``action`` (what the agent's neuron hook does)."""
        self.membrane["gate"][:] = self.action_gates(action)[self.section]

    # -- state ---------------------------------------------------------------------------
    _STATE_FIELDS = ("x", "v", "rho", "drho", "gate", "a")

    def capture(self) -> dict:
        """Copy of the dynamic state (every node set's x, v, rho, drho, gate, a, and the tick)."""
        out = {"tick": int(self.sim.tick)}
        for ns in self.graph.nodes.values():
            for f in self._STATE_FIELDS:
                if f in ns.fields:
                    out[f"{ns.name}.{f}"] = ns.fields[f].copy()
        return out

    def restore(self, state: dict) -> None:
        """Put a :meth:`capture` back (arrays are copied in place; forces recomputed)."""
        for key, val in state.items():
            if key == "tick":
                continue
            name, _, f = key.partition(".")
            arr = self.graph.nodes[name].fields[f]
            v = np.asarray(val)
            if v.shape != arr.shape:
                raise GraphError(f"scene state {key!r} has shape {v.shape}, the scene has {arr.shape}")
            arr[...] = v
        self.sim.tick = int(state["tick"])
        self.sim.refresh()

    def reset(self) -> None:
        """Back to the rest state recorded at build time (tick 0, no contraction)."""
        self.restore(self.rest)

    def settle(self, seconds: float) -> None:
        """Relax the initial lattice for ``seconds`` (s) with no contraction, zeroing velocities
        every 0.1 s (damped settling), then zero them and the tick: the rest state."""
        sim = self.sim
        self.membrane["gate"][:] = 0.0
        n = int(round(seconds / self.preset.dt))
        every = max(1, int(round(0.1 / self.preset.dt)))
        done = 0
        # The initial lattice has a free-surface density deficit of up to ~17 % at the fluid's edge
        # (summation density) that settling removes; the density guard watches the runs, not this
        # transient.  Every other guard stays on.
        with sim.guards.relaxed(density_tolerance=None) if sim.guards is not None else contextlib.nullcontext():
            while done < n:
                m = min(every, n - done)
                sim.run(m)
                done += m
                for ns in self.graph.nodes.values():
                    if "v" in ns.fields and ns.kind.moves:
                        ns.fields["v"][...] = 0.0
        sim.tick = 0
        sim.refresh()


def build(preset: str | Preset = "laptop", seed: int = 0, settle: bool = True, **overrides) -> Scene:
    """The peristalsis scene of ``preset`` (``"paper"``, ``"laptop"``, ``"tiny"``) with ``overrides``.

    ``seed`` seeds the network's initial weights (torch).  Unknown preset or
    parameter names, sections that do not divide the tube, or a dT that is
    not a whole multiple of dt raise :class:`pnd.GraphError` with one line.
    """
    p = get_preset(preset, **overrides)
    return Scene(p, seed=seed, settle=settle)
