"""The flagship tube at each preset: fluid, membrane bonds, tethers, repulsion, contraction.

``tube_<preset>`` times the preset as the trainer runs it.  ``tube_<preset>_lmp`` times the
same tube with the three terms LAMMPS has no style for switched off (the wall viscosity between
fluid and membrane, the radial stop, the bond dashpots), without bending bonds and with density
by continuity (see :data:`LAMMPS_SUBSET`), so that
``benchmarks/run.py --lammps`` can run the identical scene in LAMMPS
(:func:`lammps_deck`: ``sph/taitwater`` with ``fix sph``, ``bond harmonic``, ``fix spring/self``,
``pair soft``, ``fix addforce``) and print the ratio.
"""
from __future__ import annotations

import time

#: preset parameters that make the tube expressible in LAMMPS' styles.  Density by continuity:
#: LAMMPS' ``sph/rhosum`` sums a quartic kernel in 3D (2.1542/h^3 (1 - r^2/h^2)^4), not Lucy, so a
#: summation tube would not be the same physics (measured on the laptop tube: LAMMPS' densities
#: equal the quartic sum to 1e-6 and lie 1-2 % below pnd's Lucy sum).
LAMMPS_SUBSET = {"wall_viscosity": False, "surface_friction": False, "contraction": "axis", "r_min": 0.0,
                 "damping": 0.0, "bend": 0.0, "bend_around": 0.0, "density": "continuity", "coupling": "pairs"}
#: (the surface friction and the hoop tension, which the paper preset has since 2026-12-17, have no LAMMPS style
#: either: the subset keeps the axial drive LAMMPS' fix addforce gives, and no wall friction, as before).
#: ``coupling="pairs"``: the deck's ``pair soft`` is Eq. 4 between particles, pnd's pair coupling; the paper
#: preset's surface coupling (Eq. 4 on the distance to the membrane's triangles) has no LAMMPS style, and until
#: 2026-12-21 the paper subset ran it in pnd against ``pair soft`` in LAMMPS: not the same work.
#: ``bend_around=0``: the deck has no around-ring bending bonds (the paper preset's since 2026-12-17), so pnd's
#: subset has none either (until 2026-12-21 it kept them).


def _build(preset, lmp):
    from pnd.scenes import peristalsis

    scene = peristalsis.build(preset, seed=0, **(LAMMPS_SUBSET if lmp else {}))
    mem = scene.sim.graph["membrane"]
    mem["gate"][:] = (scene.section == 0).astype(float)  # one section contracting, as in an episode
    if lmp:
        # LAMMPS' spring/self anchors where the particles are when the deck starts, and its data
        # file has no velocities and rho = rho0: start pnd from the same state
        mem["x0"][...] = mem["x"]
        for ns in scene.sim.graph.nodes.values():
            if "v" in ns.fields:
                ns["v"][...] = 0.0
        if scene.fluid is not None:
            scene.fluid["rho"][...] = scene.preset.rho0
        # LAMMPS has no guards; without the radial stop the section pinches the fluid after ~0.3 s
        # (|rho/rho0 - 1| reaches 0.3 there), which pnd's density guard would refuse
        scene.sim.guards = None
        scene.sim.refresh()
    return scene


#: ticks of the LAMMPS-subset runs in both codes: 0.15 s at dt = 5e-4 s, while the contracting section
#: closes but before it pinches the fluid (without the radial stop it does after ~0.3 s, and from there
#: the two codes' trajectories part: kinetic energies 4 % apart at 200 steps, a factor 4 at 760)
TUBE_STEPS = 300


def seconds_from(scene, start, steps):
    """Wall seconds of ``steps`` ticks of ``scene`` from the captured state ``start`` (put back first)."""
    scene.restore(start)
    t0 = time.perf_counter()
    scene.sim.run(steps)
    return time.perf_counter() - t0


def _time_from_start(name, scene, threads):
    """Median over 5 runs of :data:`TUBE_STEPS` ticks, each from the same start state, as the LAMMPS
    deck runs them."""
    from run import time_sim

    from pnd.solver.profile import profile

    sim = scene.sim
    start = scene.capture()
    n = sum(ns.n for ns in sim.graph.nodes.values() if "x" in ns.fields)
    row = time_sim(name, sim, threads, ticks=1)  # layout of the row, memory, neighbour count (compiles)
    per_tick = sorted(seconds_from(scene, start, TUBE_STEPS) for _ in range(5))[2] / TUBE_STEPS
    scene.restore(start)
    split = profile(sim, TUBE_STEPS)
    row.update(particle_steps_per_s=n / per_tick, ticks_per_s=1 / per_tick, us_per_tick=per_tick * 1e6,
               split_us={k: round(v * 1e6, 2) for k, v in split.items()}, steps_from_start=TUBE_STEPS)
    return row


def _case(preset, lmp=False):
    def bench(threads):
        from run import time_sim

        scene = _build(preset, lmp)
        sim = scene.sim
        n = sum(ns.n for ns in sim.graph.nodes.values() if "x" in ns.fields)
        ticks = max(20, int(3e5 / max(n, 1)))
        name = f"tube {preset}" + (" (LAMMPS subset)" if lmp else "")
        row = _time_from_start(name, scene, threads) if lmp else time_sim(name, sim, threads, ticks=ticks)
        per_s = row["us_per_tick"] * 1e-6 / sim.dt
        row["seconds_per_simulated_second"] = per_s
        row["seconds_per_episode"] = per_s * scene.preset.dT * scene.preset.actions
        if lmp:
            row["lammps_key"] = ("tube", preset, None)
        return [row]

    return bench


def lammps_deck(preset, steps):
    """The LAMMPS deck of ``tube_<preset>_lmp``: pnd's built (settled) positions, bonds, masses and
    parameters, section 0 contracting, both codes starting at rest with the tethers anchored at
    the settled positions."""
    import numpy as np

    from benchmarks.lammps import decks
    from pnd.scenes.peristalsis import geometry
    from pnd.sph import monaghan_a

    scene = _build(preset, True)
    p = scene.preset
    g = scene.sim.graph
    mem, fl = g["membrane"], g["fluid"]
    _, bonds, _, _ = geometry.membrane(p)
    alpha = monaghan_a(p.mu / p.rho0, p.h, p.c0, 3, p.kernel) if p.viscosity == "monaghan" else None
    box = g.box
    return decks.membrane_fluid(
        np.asarray(fl["x"]), np.asarray(mem["x"]), bonds, np.asarray(box.lo), np.asarray(box.hi),
        periodic=tuple(bool(v) for v in box.periodic), sections=scene.section, active=(0,), axis=0,
        axis_point=np.zeros(3), h=p.h, rho0=p.rho0, c0=p.c0, mu=p.mu, viscosity=p.viscosity, alpha=alpha,
        density=p.density, fluid_mass=float(fl["m"][0]), membrane_mass=p.membrane_mass, k_bond=p.k_bond,
        k_tether=p.k_tether, f0=p.f0, A_rep=p.A_rep, r_rep=p.r_rep, dt=p.dt, steps=steps, name=f"tube_{preset}")


CASES = {"tube_tiny": _case("tiny"), "tube_laptop": _case("laptop"), "tube_paper": _case("paper"),
         "tube_laptop_lmp": _case("laptop", lmp=True), "tube_paper_lmp": _case("paper", lmp=True)}


def same_physics(preset, steps, lammps_thermo):
    """pnd's kinetic energies (J) of fluid and membrane after ``steps`` ticks of the LAMMPS-subset
    tube, against LAMMPS' (``c_kef``, ``c_kem`` of the deck's last thermo line), from the same start."""
    import numpy as np

    scene = _build(preset, True)
    scene.sim.run(int(steps))
    g = scene.sim.graph

    def ke(ns):
        return 0.5 * float(np.sum(np.asarray(ns["m"]).reshape(-1, 1) * np.asarray(ns["v"]) ** 2))

    out = {"steps": int(steps), "pnd_ke_fluid": ke(g["fluid"]), "pnd_ke_membrane": ke(g["membrane"]),
           "lammps_ke_fluid": float(lammps_thermo["c_kef"][-1]), "lammps_ke_membrane": float(lammps_thermo["c_kem"][-1])}
    out["rel_diff_fluid"] = abs(out["pnd_ke_fluid"] / out["lammps_ke_fluid"] - 1) if out["lammps_ke_fluid"] else None
    out["rel_diff_membrane"] = abs(out["pnd_ke_membrane"] / out["lammps_ke_membrane"] - 1) if out["lammps_ke_membrane"] else None
    return out
