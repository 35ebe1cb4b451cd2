"""LAMMPS input decks for the scenes that pnd is benchmarked against.

Every function returns a :class:`Deck`: the input script as a string, any
extra files it reads (LAMMPS data files), the particle count and the
parameters, in SI units (``units si``).  Nothing here needs LAMMPS; the decks
are run by :mod:`benchmarks.lammps.run`.

Decks
-----
:func:`sph_box`
    Periodic 3D SPH box on a simple cubic lattice (``atom_style sph``,
    ``pair_style sph/taitwater/morris``, optionally with ``sph/rhosum``,
    ``fix sph``).  :data:`SPH_SIZES` gives the lattice sizes of the
    benchmark (about 2k, 15k, 60k, 250k particles).
:func:`shear_wave`
    The same box with a sinusoidal shear wave ``u_x = U sin(2 pi y / L_y)``;
    the thermo table prints the wave amplitude ``c_amp`` (the projection of
    ``v_x`` on ``sin(2 pi y / L_y)``, m/s) and the kinetic energy ``c_ke``
    (J) so that the decay rate can be compared with pnd and with
    ``nu k^2``.
:func:`bonded_lattice`
    A 3D lattice of harmonic bonds (``bond_style harmonic``, ``K = k / 2``
    because LAMMPS' energy is ``K (r - r0)^2``) with ``fix spring/self``
    tethers, integrated with ``fix nve``; no pair style.
:func:`membrane_fluid`
    Membrane tube + SPH fluid skeleton from positions given as arrays
    (written to a data file): ``atom_style hybrid bond sph``, fluid-fluid
    ``sph/taitwater/morris`` (or ``sph/taitwater``: Monaghan viscosity,
    paper Eq. 2), fluid-membrane ``soft`` (``E = A [1 + cos(pi r / r_c)]``,
    paper Eq. 4), membrane bonds + ``spring/self``, radial ``fix addforce``
    on the contracting sections.

Correspondence with pnd
-----------------------
* LAMMPS' ``h`` in the SPH pair styles is the kernel's support radius (the
  cutoff), the same as pnd's ``h``; the Lucy kernel's normalisation is
  ``105 / (16 pi h^3)`` in both.
* ``sph/taitwater/morris`` = pnd's ``SPHForce(viscosity="morris")``
  (Tait EOS ``B = rho0 c0^2 / 7``, exponent 7; Morris term with ``2 mu``).
* ``fix sph`` integrates ``rho`` by continuity (``drho`` from the pair style)
  unless ``sph/rhosum`` recomputes it by summation every step.
* One difference in time integration: LAMMPS' SPH pair styles read the
  extrapolated velocity ``vest = v(t+dt/2) + dt/2 f/m`` (an estimate of
  ``v(t+dt)``), pnd reads ``v(t + dt/2)``.  The effect on a viscous decay
  rate ``gamma`` is a relative ``O(gamma dt)`` (about 1e-3 here).
* The neighbour skin is given as a fraction of the cutoff, as pnd's
  ``Simulation(skin=0.2)``; ``neigh_modify every 1 delay 0 check yes``
  rebuilds when a particle moved more than half the skin, as pnd does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: lattice points per side of the SPH benchmark boxes: n^3 particles
SPH_SIZES = {"2k": 13, "15k": 25, "60k": 39, "250k": 63}

#: defaults of the SPH box (paper / pnd values, SI)
SPH_DEFAULTS = dict(dx=6e-3, h=9e-3, rho0=1000.0, c0=1.0, mu=0.1, dt=1e-3)

#: defaults of the bonded lattice (pnd peristalsis membrane values, SI)
BOND_DEFAULTS = dict(spacing=6e-3, k_bond=9e-2, k_tether=5e-4, mass=2.5e-4, dt=1e-3)


@dataclass
class Deck:
    """A LAMMPS input script plus the files it reads.

    ``text`` is the input script; ``files`` maps file names (relative to the
    directory the deck is written to and run in) to their contents;
    ``n_particles`` the number of atoms the deck creates; ``params`` the
    physical parameters (SI) it was built from; ``steps`` the default number
    of steps of the timed ``run`` (overridable with ``-var steps N``).
    """

    name: str
    text: str
    n_particles: int
    params: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)
    steps: int = 100

    def write(self, directory) -> Path:
        """Write ``in.<name>`` and the extra files into ``directory``; return the input's path."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        for fname, content in self.files.items():
            (d / fname).write_text(content)
        path = d / f"in.{self.name}"
        path.write_text(self.text)
        return path


def _g(x: float) -> str:
    """Full-precision float for a LAMMPS script."""
    return repr(float(x))


def _check_positive(where: str, **values):
    for k, v in values.items():
        if not (v > 0 and math.isfinite(v)):
            raise ValueError(f"{where}: {k} must be a positive finite number, got {v!r}")


def _sph_pair_parts(density: str, rho0: float, c0: float, mu: float, h: float, types: str = "* *",
                    viscosity: str = "morris", alpha: float | None = None):
    """SPH fluid pair styles: ``(sub-style words, [(sub-style, "pair_coeff arguments")])``."""
    if density not in ("continuity", "summation"):
        raise ValueError(f"density must be 'continuity' or 'summation', got {density!r}")
    if viscosity == "morris":
        style, coeff = "sph/taitwater/morris", f"{_g(rho0)} {_g(c0)} {_g(mu)} {_g(h)}"
    elif viscosity == "monaghan":
        if alpha is None:
            raise ValueError("monaghan viscosity needs alpha (pnd's a)")
        style, coeff = "sph/taitwater", f"{_g(rho0)} {_g(c0)} {_g(alpha)} {_g(h)}"
    else:
        raise ValueError(f"viscosity must be 'morris' or 'monaghan', got {viscosity!r}")
    if density == "summation":
        return ["sph/rhosum 1", style], [("sph/rhosum", f"{types} {_g(h)}"), (style, f"{types} {coeff}")]
    return [style], [(style, f"{types} {coeff}")]


def _sph_pair_lines(density, rho0, c0, mu, h, types="* *", viscosity="morris", alpha=None) -> list[str]:
    """pair_style / pair_coeff lines of an SPH-only deck."""
    styles, coeffs = _sph_pair_parts(density, rho0, c0, mu, h, types, viscosity, alpha)
    if len(styles) == 1:
        return [f"pair_style      {styles[0]}", f"pair_coeff      {coeffs[0][1]}"]
    return ([f"pair_style      hybrid/overlay {' '.join(styles)}"]
            + [f"pair_coeff      {c.split(None, 2)[0]} {c.split(None, 2)[1]} {st} {c.split(None, 2)[2]}"
               for st, c in coeffs])


def sph_box(n: int | str = 13, *, dx: float = 6e-3, h: float = 9e-3, rho0: float = 1000.0, c0: float = 1.0,
            mu: float = 0.1, dt: float = 1e-3, density: str = "continuity", skin: float = 0.2,
            steps: int = 100, thermo: int | None = None, shear_U: float = 0.0, name: str | None = None) -> Deck:
    """Periodic cubic SPH box of ``n^3`` particles on a simple cubic lattice of spacing ``dx``.

    ``n`` is an int or a key of :data:`SPH_SIZES` (``"2k"``, ``"15k"``,
    ``"60k"``, ``"250k"``).  Mass ``rho0 dx^3``, initial density ``rho0``.
    ``density``: ``"continuity"`` (``fix sph`` integrates ``drho``) or
    ``"summation"`` (``sph/rhosum`` every step).  ``skin`` is the neighbour
    skin as a fraction of ``h``.  With ``shear_U > 0`` the particles start
    with ``v_x = U sin(2 pi y / L_y)`` (see :func:`shear_wave`).

    Thermo columns: ``step time c_ke`` (J), ``c_amp`` (m/s, amplitude of the
    shear wave: ``2/N sum v_x sin(2 pi y/L_y)``), ``c_rhoavg`` (kg/m^3),
    ``c_rhomax``, ``press``-free (SPH has no virial pressure in LAMMPS).
    """
    if isinstance(n, str):
        if n not in SPH_SIZES:
            raise ValueError(f"unknown SPH size {n!r}; known: {sorted(SPH_SIZES)}")
        n = SPH_SIZES[n]
    n = int(n)
    if n < 3:
        raise ValueError(f"sph_box: n must be >= 3, got {n}")
    _check_positive("sph_box", dx=dx, h=h, rho0=rho0, c0=c0, mu=mu, dt=dt, skin=skin)
    if h <= dx:
        raise ValueError(f"sph_box: h = {h} must exceed the spacing dx = {dx}")
    steps = int(steps)
    L = n * dx
    mass = rho0 * dx ** 3
    N = n ** 3
    thermo = int(thermo) if thermo else max(1, steps)  # default: first and last step only (no output cost)
    lines = [
        f"# pnd benchmark: periodic SPH box, {n}^3 = {N} particles, dx = {dx} m, h = {h} m",
        f"# rho0 = {rho0} kg/m^3, c0 = {c0} m/s, Morris mu = {mu} Pa s, dt = {dt} s, density by {density}",
        "variable        steps index " + str(steps),
        "units           si",
        "dimension       3",
        "atom_style      sph",
        "boundary        p p p",
        "atom_modify     map array",
        "comm_modify     vel yes",
        "newton          on",
        f"lattice         sc {_g(dx)}",
        f"region          box block 0 {n} 0 {n} 0 {n} units lattice",
        "create_box      1 box",
        "create_atoms    1 box",
        f"mass            1 {_g(mass)}",
        f"set             group all sph/rho {_g(rho0)}",
        *_sph_pair_lines(density, rho0, c0, mu, h),
        f"neighbor        {_g(skin * h)} bin",
        "neigh_modify    every 1 delay 0 check yes",
        f"variable        Ly equal {_g(L)}",
        f"variable        sinky atom sin(2.0*PI*y/v_Ly)",
    ]
    if shear_U:
        lines += [f"variable        ux0 atom {_g(shear_U)}*v_sinky",
                  "velocity        all set v_ux0 0.0 0.0 units box"]
    lines += [
        "fix             integrate all sph",
        f"timestep        {_g(dt)}",
        "# probe (untimed, no stats): mean number of neighbours within h (full count, self excluded)",
        f"compute         nb all coord/atom cutoff {_g(h)}",
        "compute         nbavg all reduce ave c_nb",
        "thermo_style    custom step c_nbavg",
        "run             0 post no",
        "uncompute       nbavg",
        "uncompute       nb",
        "# timed run",
        "compute         ke all ke",
        "variable        vxs atom vx*v_sinky",
        "compute         vxs all reduce sum v_vxs",
        f"variable        amp equal 2.0*c_vxs/{N}",
        "compute         rho all sph/rho/atom",
        "compute         rhoavg all reduce ave c_rho",
        "compute         rhomax all reduce max c_rho",
        "thermo_style    custom step time c_ke v_amp c_rhoavg c_rhomax",
        "thermo_modify   norm no format float %.10g",
        f"thermo          {thermo}",
        "run             ${steps}",
    ]
    params = dict(n=n, dx=dx, h=h, rho0=rho0, c0=c0, mu=mu, dt=dt, density=density, skin=skin, mass=mass,
                  L=L, shear_U=shear_U)
    return Deck(name or f"sph_box_{n}", "\n".join(lines) + "\n", N, params, {}, steps)


def shear_wave(n: int | str = 13, *, U: float = 1e-3, t_end: float = 0.5, dt: float = 1e-3,
               thermo: int = 10, **kw) -> Deck:
    """Decaying sinusoidal shear wave ``u_x = U sin(2 pi y / L_y)`` in the periodic SPH box.

    Runs ``t_end / dt`` steps; the thermo table's ``v_amp`` column is the
    wave's amplitude (m/s).  The continuum decay is ``U exp(-nu k^2 t)``
    (``nu = mu / rho0``, ``k = 2 pi / L_y``), the kinetic energy's
    ``exp(-2 nu k^2 t)``; :func:`shear_wave_theory` gives the numbers and
    :func:`benchmarks.lammps.run.decay_rate` fits the thermo table.
    """
    _check_positive("shear_wave", U=U, t_end=t_end, dt=dt)
    steps = int(round(t_end / dt))
    deck = sph_box(n, dt=dt, steps=steps, thermo=thermo, shear_U=U, **kw)
    deck.name = f"shear_wave_{deck.params['n']}"
    deck.text = deck.text.replace("# pnd benchmark: periodic SPH box",
                                  f"# pnd benchmark: shear wave U = {U} m/s over {t_end} s in a periodic SPH box", 1)
    deck.params.update(U=U, t_end=t_end, **shear_wave_theory(deck.params))
    return deck


def shear_wave_theory(params: dict) -> dict:
    """Decay of the shear wave of an SPH box's ``params``: ``nu`` (m^2/s), ``k`` (1/m), rates (1/s).

    ``amp_rate_theory = nu k^2`` is the continuum rate; ``amp_rate_lattice``
    the initial rate of the Morris term summed exactly over the undistorted
    simple cubic lattice (Lucy kernel, ``rho = rho0``)::

        gamma = -2 nu dx^3 sum_j F(r_j) (1 - cos(k y_j)),   F = (1/r) dW/dr

    (for ``h = 1.5 dx`` and small ``k``: ``0.820 nu k^2``; the SPH sum
    under-resolves the Laplacian).  Both LAMMPS and pnd should give the
    lattice rate at early times; it drifts slowly as the lattice shears.
    """
    nu = params["mu"] / params["rho0"]
    k = 2.0 * math.pi / params["L"]
    lat = morris_lattice_rate(params["dx"], params["h"], nu, k)
    return dict(nu=nu, k=k, amp_rate_theory=nu * k * k, ke_rate_theory=2.0 * nu * k * k,
                amp_rate_lattice=lat, nu_lattice_over_nu=lat / (nu * k * k))


def morris_lattice_rate(dx: float, h: float, nu: float, k: float) -> float:
    """Initial decay rate (1/s) of ``u_x = U sin(k y)`` under the Morris term on a simple cubic lattice (Lucy, 3D)."""
    m = int(math.ceil(h / dx))
    g = np.arange(-m, m + 1) * dx
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    r = np.sqrt(X * X + Y * Y + Z * Z)
    sel = (r > 0) & (r < h)
    F = -315.0 / (4.0 * math.pi * h ** 7) * (h - r[sel]) ** 2  # (1/r) dW/dr of Lucy 3D (1/m^5)
    return float(-2.0 * nu * dx ** 3 * np.sum(F * (1.0 - np.cos(k * Y[sel]))))


def bonded_lattice(shape=(46, 46, 46), *, spacing: float = 6e-3, k_bond: float = 9e-2, k_tether: float = 5e-4,
                   mass: float = 2.5e-4, dt: float = 1e-3, jitter: float = 1e-4, seed: int = 12345,
                   skin: float = 1e-3, steps: int = 100, thermo: int | None = None, name: str | None = None) -> Deck:
    """Periodic simple-cubic lattice of ``prod(shape)`` particles with nearest-neighbour harmonic bonds.

    pnd's ``Hooke`` bond ``E = k/2 (r - r0)^2`` maps on LAMMPS'
    ``bond_style harmonic`` ``E = K (r - r0)^2`` with ``K = k / 2``;
    ``r0 = spacing``.  Every particle is tethered to its initial site by
    ``fix spring/self k_tether`` (``E = k'/2 |x - x0|^2``, the same in both),
    then displaced at random by up to ``jitter`` (m) per component so the
    bonds and tethers start loaded.  Bonds are found with ``create_bonds
    many`` (a temporary ``pair_style zero``), after which the pair style is
    removed: the timed run computes bonds and tethers only (``fix nve``).
    Each particle has 6 bonds (3 per particle in the bond list).
    """
    shape = tuple(int(s) for s in shape)
    if len(shape) != 3 or min(shape) < 3:
        raise ValueError(f"bonded_lattice: shape must be 3 ints >= 3, got {shape}")
    _check_positive("bonded_lattice", spacing=spacing, k_bond=k_bond, k_tether=k_tether, mass=mass, dt=dt)
    N = int(np.prod(shape))
    steps = int(steps)
    thermo = int(thermo) if thermo else max(1, steps)  # default: first and last step only (no output cost)
    nx, ny, nz = shape
    lo, hi = 0.9 * spacing, 1.1 * spacing
    lines = [
        f"# pnd benchmark: bonded lattice {nx}x{ny}x{nz} = {N} particles, spacing {spacing} m",
        f"# harmonic bonds k = {k_bond} N/m (LAMMPS K = k/2), spring/self k' = {k_tether} N/m, mass {mass} kg",
        "variable        steps index " + str(steps),
        "units           si",
        "dimension       3",
        "atom_style      bond",
        "boundary        p p p",
        "atom_modify     map array",
        f"lattice         sc {_g(spacing)}",
        f"region          box block 0 {nx} 0 {ny} 0 {nz} units lattice",
        "create_box      1 box bond/types 1 extra/bond/per/atom 6",
        "create_atoms    1 box",
        f"mass            1 {_g(mass)}",
        "bond_style      harmonic",
        f"bond_coeff      1 {_g(k_bond / 2.0)} {_g(spacing)}",
        "special_bonds   lj/coul 0.0 1.0 1.0",
        f"pair_style      zero {_g(1.2 * spacing)} nocoeff",
        "pair_coeff      * *",
        f"create_bonds    many all all 1 {_g(lo)} {_g(hi)}",
        "pair_style      none",
        f"comm_modify     cutoff {_g(1.5 * spacing + skin)}",
        f"neighbor        {_g(skin)} bin",
        "neigh_modify    every 1 delay 0 check yes",
        f"displace_atoms  all random {_g(jitter)} {_g(jitter)} {_g(jitter)} {int(seed)} units box",
        f"fix             tether all spring/self {_g(k_tether)}",
        "fix_modify      tether energy yes",
        "fix             integrate all nve",
        f"timestep        {_g(dt)}",
        "compute         ke all ke",
        "thermo_style    custom step time c_ke ebond f_tether pe etotal",
        "thermo_modify   norm no format float %.10g",
        f"thermo          {thermo}",
        "run             ${steps}",
    ]
    params = dict(shape=shape, spacing=spacing, k_bond=k_bond, K_lammps=k_bond / 2.0, k_tether=k_tether,
                  mass=mass, dt=dt, jitter=jitter, seed=seed, n_bonds=3 * N)
    return Deck(name or f"bonded_lattice_{N}", "\n".join(lines) + "\n", N, params, {}, steps)


# -- membrane tube + fluid ---------------------------------------------------------------

def write_data_file(box_lo, box_hi, fluid_x, membrane_x, bonds, *, sections=None, rho0: float = 1000.0,
                    fluid_mass: float = 0.216, membrane_mass: float = 2.5e-4, bond_types=None) -> str:
    """A LAMMPS data file (``atom_style hybrid bond sph``) of a fluid + membrane scene.

    Atom type 1 = fluid (ids ``1..Nf``, molecule 0), type 2 = membrane (ids
    ``Nf+1..``, molecule = section + 1, so that ``group secK molecule K+1``
    selects section ``K``; ``sections`` is one int per membrane particle,
    default 0).  ``bonds`` are index pairs into ``membrane_x`` (0-based).
    ``bond_types``: one 1-based type per bond (default all 1).
    Atoms line: ``id type x y z molecule rho esph cv``.
    """
    fx = np.asarray(fluid_x, dtype=float).reshape(-1, 3)
    mx = np.asarray(membrane_x, dtype=float).reshape(-1, 3)
    b = np.asarray(bonds, dtype=np.int64).reshape(-1, 2)
    nf, nm = len(fx), len(mx)
    sec = np.zeros(nm, dtype=np.int64) if sections is None else np.asarray(sections, dtype=np.int64).reshape(-1)
    if len(sec) != nm:
        raise ValueError(f"sections has {len(sec)} entries for {nm} membrane particles")
    if len(b) and (b.min() < 0 or b.max() >= nm or np.any(b[:, 0] == b[:, 1])):
        raise ValueError("bonds must be pairs of distinct membrane indices in [0, n_membrane)")
    lo = np.asarray(box_lo, dtype=float)
    hi = np.asarray(box_hi, dtype=float)
    bt = np.ones(len(b), dtype=np.int64) if bond_types is None else np.asarray(bond_types, dtype=np.int64)
    if len(bt) != len(b) or (len(bt) and bt.min() < 1):
        raise ValueError("bond_types must hold one type >= 1 per bond")
    n_bt = int(bt.max()) if len(bt) else 1
    out = ["LAMMPS data file (pnd benchmark: membrane tube + fluid)", "",
           f"{nf + nm} atoms", f"{len(b)} bonds", "2 atom types", f"{n_bt} bond types", ""]
    for c, ax in enumerate("xyz"):
        out.append(f"{_g(lo[c])} {_g(hi[c])} {ax}lo {ax}hi")
    out += ["", "Masses", "", f"1 {float(fluid_mass)!r}", f"2 {float(membrane_mass)!r}", "",
            "Atoms # hybrid", ""]
    r0 = repr(float(rho0))
    for i, p in enumerate(fx.tolist()):
        out.append(f"{i + 1} 1 {p[0]!r} {p[1]!r} {p[2]!r} 0 {r0} 0.0 1.0")
    for i, p in enumerate(mx.tolist()):
        out.append(f"{nf + i + 1} 2 {p[0]!r} {p[1]!r} {p[2]!r} {int(sec[i]) + 1} {r0} 0.0 1.0")
    if len(b):
        out += ["", "Bonds", ""]
        for k, (i, j) in enumerate(b):
            out.append(f"{k + 1} {int(bt[k])} {nf + int(i) + 1} {nf + int(j) + 1}")
    return "\n".join(out) + "\n"


def membrane_fluid(fluid_x, membrane_x, bonds, box_lo, box_hi, *, periodic=(True, False, False),
                   sections=None, active=(), axis: int = 0, axis_point=None,
                   h: float = 9e-3, rho0: float = 1000.0, c0: float = 1.0, mu: float = 0.1,
                   viscosity: str = "morris", alpha: float | None = None, density: str = "continuity",
                   fluid_mass: float | None = None, fluid_spacing: float = 4.6e-3,
                   membrane_mass: float = 2.5e-4, k_bond: float = 9e-2, k_tether: float = 5e-4,
                   f0: float = 4e-4, A_rep: float = 2e-6, r_rep: float = 6e-3, dt: float = 1e-3,
                   skin: float = 0.2, steps: int = 100, thermo: int | None = None,
                   name: str = "membrane_fluid") -> Deck:
    """Membrane tube + SPH fluid skeleton, positions given as arrays (written to ``data.<name>``).

    Fluid (type 1): ``fix sph``; fluid-fluid ``sph/taitwater/morris``
    (``viscosity="morris"``, ``mu`` in Pa s) or ``sph/taitwater``
    (``"monaghan"``: pnd's Eq. 2 with ``a = alpha``, ``b = 0.01``, approach
    only), mass ``fluid_mass`` (default ``rho0 fluid_spacing^3``).
    Membrane (type 2): ``fix nve``, harmonic bonds ``K = k_bond / 2``,
    ``fix spring/self k_tether``.  Fluid-membrane: ``pair soft A_rep r_rep``
    (paper Eq. 4); membrane-membrane: none.  Contraction: for each section
    index in ``active``, ``fix addforce`` with the radial force ``f0``
    (N per particle) towards the tube axis (``axis`` through ``axis_point``,
    default the box centre).  Parameters default to pnd's paper preset
    (:mod:`pnd.scenes.peristalsis.presets`) so the lead can pass a preset's
    values and its built positions.

    Not reproduced (no LAMMPS style): pnd's ``wall_viscosity`` exchange of
    viscous forces between fluid and membrane.
    """
    _check_positive("membrane_fluid", h=h, rho0=rho0, c0=c0, membrane_mass=membrane_mass, k_bond=k_bond,
                    k_tether=k_tether, A_rep=A_rep, r_rep=r_rep, dt=dt, skin=skin)
    fx = np.asarray(fluid_x, dtype=float).reshape(-1, 3)
    mx = np.asarray(membrane_x, dtype=float).reshape(-1, 3)
    nf, nm = len(fx), len(mx)
    if fluid_mass is None:
        fluid_mass = rho0 * fluid_spacing ** 3
    lo = np.asarray(box_lo, dtype=float)
    hi = np.asarray(box_hi, dtype=float)
    if axis_point is None:
        axis_point = 0.5 * (lo + hi)
    ap = np.asarray(axis_point, dtype=float)
    if len(periodic) != 3:
        raise ValueError("periodic must have 3 flags")
    steps = int(steps)
    thermo = int(thermo) if thermo else max(1, steps)  # default: first and last step only (no output cost)
    data_name = f"data.{name}"
    lengths = _bond_lengths(mx, bonds, hi - lo, periodic)
    r0s, btypes = _length_types(lengths)
    r0 = float(lengths.max()) if len(lengths) else 0.0
    data = write_data_file(lo, hi, fx, mx, bonds, sections=sections, rho0=rho0, fluid_mass=fluid_mass,
                           membrane_mass=membrane_mass, bond_types=btypes)
    styles, coeffs = _sph_pair_parts(density, rho0, c0, mu, h, types="1 1", viscosity=viscosity, alpha=alpha)
    cut = max(h, r_rep)
    lines = [
        f"# pnd benchmark: membrane tube ({nm} particles) + SPH fluid ({nf} particles)",
        "variable        steps index " + str(steps),
        "units           si",
        "dimension       3",
        "atom_style      hybrid bond sph",
        "boundary        " + " ".join("p" if p else "f" for p in periodic),
        "atom_modify     map array",
        "comm_modify     vel yes",
        f"read_data       {data_name}",
        f"pair_style      hybrid/overlay {' '.join(styles)} soft {_g(cut)}",
        *[f"pair_coeff      1 1 {st} {c[4:]}" for st, c in coeffs],
        f"pair_coeff      1 2 soft {_g(A_rep)} {_g(r_rep)}",
        "pair_coeff      2 2 none",
        "bond_style      harmonic",
        *[f"bond_coeff      {t + 1} {_g(k_bond / 2.0)} {_g(r)}" for t, r in enumerate(r0s)],
        "special_bonds   lj/coul 0.0 1.0 1.0",
        f"neighbor        {_g(skin * cut)} bin",
        "neigh_modify    every 1 delay 0 check yes",
        f"comm_modify     cutoff {_g(max(cut * (1.0 + skin), 2.5 * r0))}",
        "group           fluid type 1",
        "group           membrane type 2",
        "fix             fluid fluid sph",
        "fix             membrane membrane nve",
        f"fix             tether membrane spring/self {_g(k_tether)}",
        "fix_modify      tether energy yes",
    ]
    ax = [c for c in range(3) if c != axis]
    names = "xyz"
    a, b_ = names[ax[0]], names[ax[1]]
    lines += [f"variable        ra atom sqrt(({a}-{_g(ap[ax[0]])})^2+({b_}-{_g(ap[ax[1]])})^2)"]
    comp = {names[axis]: "0.0"}
    comp[a] = f"v_fa"
    comp[b_] = f"v_fb"
    lines += [f"variable        fa atom -{_g(f0)}*({a}-{_g(ap[ax[0]])})/v_ra",
              f"variable        fb atom -{_g(f0)}*({b_}-{_g(ap[ax[1]])})/v_ra"]
    for s in active:
        s = int(s)
        lines += [f"group           sec{s} molecule {s + 1}",
                  f"fix             contract{s} sec{s} addforce {comp['x']} {comp['y']} {comp['z']}"]
    lines += [
        f"timestep        {_g(dt)}",
        "compute         ke all ke",
        "compute         kef fluid ke",
        "compute         kem membrane ke",
        "thermo_style    custom step time c_ke c_kef c_kem ebond f_tether",
        "thermo_modify   norm no format float %.10g",
        f"thermo          {thermo}",
        "run             ${steps}",
    ]
    params = dict(n_fluid=nf, n_membrane=nm, h=h, rho0=rho0, c0=c0, mu=mu, viscosity=viscosity, alpha=alpha,
                  density=density, fluid_mass=fluid_mass, membrane_mass=membrane_mass, k_bond=k_bond,
                  k_tether=k_tether, f0=f0, A_rep=A_rep, r_rep=r_rep, bond_r0=list(r0s), dt=dt,
                  active=tuple(active))
    return Deck(name, "\n".join(lines) + "\n", nf + nm, params, {data_name: data}, steps)


def _bond_lengths(x, bonds, L, periodic):
    """Minimum-image lengths of ``bonds`` (m)."""
    b = np.asarray(bonds, dtype=np.int64).reshape(-1, 2)
    d = x[b[:, 0]] - x[b[:, 1]]
    for c in range(3):
        if periodic[c]:
            d[:, c] -= L[c] * np.round(d[:, c] / L[c])
    return np.linalg.norm(d, axis=1)


def _length_types(lengths, rel: float = 1e-9, max_types: int = 1000):
    """Rest lengths of pnd's bonds (their initial lengths) as LAMMPS bond types.

    Bonds whose lengths agree to ``rel`` share one type; returns ``(r0 per
    type, 1-based type per bond)``.  More than ``max_types`` distinct lengths
    fall back to one type at the mean length (noted in the deck's params).
    """
    if not len(lengths):
        return [1.0], np.ones(0, dtype=np.int64)
    scale = float(lengths.max())
    key = np.round(lengths / (rel * scale)).astype(np.int64)
    uniq, inv = np.unique(key, return_inverse=True)
    if len(uniq) > max_types:
        return [float(lengths.mean())], np.ones(len(lengths), dtype=np.int64)
    r0s = [float(lengths[inv == t].mean()) for t in range(len(uniq))]
    return r0s, inv.astype(np.int64) + 1


def tube_scene(n_around: int = 25, n_along: int = 40, radius: float = 0.025, length: float = 0.24,
               fluid_spacing: float = 6e-3, gap: float = 4.5e-3):
    """Positions of a small standalone tube + fluid test scene (no pnd needed).

    Returns a dict with ``fluid_x``, ``membrane_x``, ``bonds``, ``sections``,
    ``box_lo``, ``box_hi`` and ``fluid_spacing`` (keyword arguments of
    :func:`membrane_fluid`; pass it as ``membrane_fluid(**tube_scene())``): a ring
    lattice along x (``n_along`` rings of ``n_around``, periodic along x,
    bonds around each ring and between neighbouring rings, 10 sections) and
    fluid on a cubic lattice inside ``radius - gap``.  The lead's flagship
    comparison passes pnd's own built positions to :func:`membrane_fluid`
    instead.
    """
    dxa = length / n_along
    th = 2 * math.pi * np.arange(n_around) / n_around
    c = np.array([0.0, radius + 2 * gap, radius + 2 * gap])  # axis point (y, z), box [0, 2 c]
    mx = []
    for i in range(n_along):
        for t in th:
            mx.append((i * dxa, c[1] + radius * math.cos(t), c[2] + radius * math.sin(t)))
    mx = np.array(mx)
    idx = lambda i, j: (i % n_along) * n_around + (j % n_around)  # noqa: E731
    bonds = []
    for i in range(n_along):
        for j in range(n_around):
            bonds.append((idx(i, j), idx(i, j + 1)))
            bonds.append((idx(i, j), idx(i + 1, j)))
    sections = (np.arange(n_along * n_around) // n_around) * 10 // n_along
    nxf = int(round(length / fluid_spacing))
    g = np.arange(-radius, radius + 1e-12, fluid_spacing)
    fx = []
    for i in range(nxf):
        for y in g:
            for z in g:
                if y * y + z * z <= (radius - gap) ** 2:
                    fx.append(((i + 0.5) * length / nxf, c[1] + y, c[2] + z))
    box_lo = (0.0, 0.0, 0.0)
    box_hi = (length, 2 * c[1], 2 * c[2])
    return dict(fluid_x=np.array(fx), membrane_x=mx, bonds=np.array(bonds), sections=sections,
                box_lo=box_lo, box_hi=box_hi, fluid_spacing=fluid_spacing)
