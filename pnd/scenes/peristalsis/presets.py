"""Presets of the peristalsis scene: every parameter, its unit, and where it comes from.

Three presets share one code path (:func:`pnd.scenes.peristalsis.build`):

``paper``
    The reconstructed 3D tube of Alexiadis et al. 2020: diameter 5e-2 m (the
    printed 5e-3 m cannot hold particles 6e-3 m apart), length 0.6 m,
    25 x 100 membrane particles, fluid at the spacing that gives the paper's
    12,078 particles, mass = rho0 x particle volume.
``laptop`` (default)
    A coarser 3D tube with the paper's diameter, length and material
    constants scaled per unit membrane area, that trains on 2 cores.
``tiny``
    A 2D channel (a slab of thickness ``depth``): seconds per episode, for
    tests and quick studies.

Per-particle membrane quantities (mass, tether stiffness, contraction force,
repulsion energy) are given for the paper's membrane area per particle
``a_p = (2 pi R / 25) x 6e-3 m`` and scaled by ``a / a_p`` for a coarser
membrane, so that the membrane's areal density, the contraction pressure and
the tether stiffness per unit area stay the paper's; the bond stiffness of a
triangular lattice is independent of its spacing and is kept.  In 2D every
force-like quantity and mass is per unit depth: the 3D value divided by the
slab thickness ``depth`` (so accelerations and time scales are those of the
3D slab).  See ``docs/paper-parameters.md`` for the full list of deviations.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, fields

from pnd.errors import GraphError

# -- paper values (Methods, Table 1) ---------------------------------------------------
PAPER = {
    "length": 0.6,          # m
    "radius": 0.025,        # m (printed diameter 5e-3 m is impossible; 5e-2 m fits 25 x 6 mm)
    "n_around": 25,
    "n_along": 100,
    "rho0": 1000.0,         # kg/m^3
    "mu": 0.1,              # Pa s
    "h": 9e-3,              # m
    "membrane_mass": 2.5e-4,  # kg
    "k_bond": 9e-2,         # N/m
    "k_tether": 5e-4,       # N/m
    "f0": 4e-4,             # N
    "A_rep": 2e-6,          # J
    "r_rep": 6e-3,          # m
    "dt": 1e-3,             # s
    "dT": 1.0,              # s
    "n_fluid": 12078,
}
PAPER_AREA = 2 * math.pi * PAPER["radius"] / PAPER["n_around"] * PAPER["length"] / PAPER["n_along"]  # m^2
# Size limits checked by Preset.validate before anything is built: the network's hidden layers and
# weights (the paper's 10-50-50-10 has 3,660; 1e7 float32 weights are 40 MB per copy, and the agent
# keeps four: network, target, Adam's two moments), and the time steps of one action or of the settle.
MAX_LAYERS = 16
MAX_WEIGHTS = 10_000_000
MAX_TICKS = 1e9


@dataclass(frozen=True)
class Preset:
    """All parameters of a peristalsis scene (SI units).

    Geometry: ``dim`` (2 or 3), ``radius`` (m; membrane radius, half-width in
    2D), ``length`` (m, periodic), ``n_around`` (membrane particles per ring;
    2 in 2D: the two walls), ``n_along`` (rings), ``n_sections`` (contractible
    sections; must divide ``n_along``), ``depth`` (m, 2D slab thickness).

    Membrane: ``membrane_mass`` (kg), ``k_bond`` (N/m), ``k_tether`` (N/m),
    ``f0`` (N, contraction force per particle).

    Fluid: ``fluid`` (include it), ``fluid_spacing`` (m), ``fluid_gap`` (m,
    initial clearance between the membrane and the outermost fluid
    particle), ``n_fluid`` (3D: the number of fluid particles, the lattice
    points nearest the axis in every slice; 0: every point within
    ``radius - fluid_gap``), ``h`` (m, SPH support radius = cutoff as in LAMMPS), ``rho0``
    (kg/m^3), ``mu`` (Pa s), ``c0`` (m/s), ``kernel``, ``density``
    (``"summation"`` or ``"continuity"``), ``viscosity`` (``"monaghan"``:
    paper Eq. 2, or ``"morris"``), ``calibrate_viscosity`` (divide ``mu`` by
    the lattice factor at the preset's h/dx so that the shear viscosity
    delivered is ``mu``: :func:`pnd.scenes.peristalsis.viscosity.calibrated_mu`).

    Fluid-membrane: ``coupling`` (``"surface"``: the Eq. 4 push on the
    distance to the membrane's surface, :mod:`pnd.edges.surface`;
    ``"pairs"``: Eq. 4 between fluid and membrane particles, the paper's),
    ``A_rep`` (J) and ``r_rep`` (m) of the Eq. 4 law;
    ``wall_viscosity`` (exchange viscous forces with every membrane particle within ``h``,
    :class:`pnd.sph.SolidViscosity`); ``surface_friction`` (with ``coupling="surface"``: the
    no-slip wall stress ``mu u_t / s`` on the fluid particles the surface touches,
    :mod:`pnd.edges.surface_friction`) on the particles within ``friction_range`` (m; 0:
    1.25 ``fluid_spacing``, the first fluid layer) of it.

    Contraction: ``contraction`` (``"axis"``: ``f0`` on every particle of a contracted
    section towards the tube's axis, the paper's; ``"hoop"``, 3D: a tension
    ``f0 / (2 sin(pi / n_around))`` (N) along every bond around its rings,
    :mod:`pnd.edges.tension`, the same force on a round ring that resists lobes).

    Bending: ``bend`` (N/m), stiffness of second-neighbour axial bonds
    (:func:`pnd.scenes.peristalsis.geometry.bending_bonds`); ``bend_around``
    (N/m, 3D), of second neighbours around the rings
    (:func:`pnd.scenes.peristalsis.geometry.around_bending_bonds`); ``bend_angle``
    (J, 3D), of the rings' turning angles (:mod:`pnd.edges.angle`, cosine-squared on
    :func:`pnd.scenes.peristalsis.geometry.ring_triplets`: resists lobes, not an even
    contraction); 0 disables them.

    Damping: ``damping`` (N s/m), Kelvin-Voigt dashpots beside the bonds
    (:mod:`pnd.scenes.peristalsis.damping`); 0 disables them.

    Guard: ``density_tolerance``, the largest ``|rho/rho0 - 1|`` the run-time
    guard accepts (:class:`pnd.solver.guards.Guards`; the core's default 0.1).

    Contraction stop: ``r_min`` (m) and ``k_stop`` (N/m) of the radial stop
    (:mod:`pnd.scenes.peristalsis.stop`); ``r_min = 0`` disables it.

    Time: ``dt`` (s), ``dT`` (s, neuron clock), ``actions`` (actions per
    episode), ``settle`` (s of relaxation at build time before the rest state
    is recorded), ``reset`` (``"rest"``: every episode starts from the rest
    state; ``"continue"``: from where the last one ended).

    Network: ``hidden`` (sizes of the hidden relu layers), ``action_space``
    (``"single"``: 10 actions, one section at a time, the paper's Table 1;
    ``"multi"``: 2**n_sections actions, any set of sections).
    """

    name: str = "custom"
    dim: int = 3
    radius: float = PAPER["radius"]
    length: float = PAPER["length"]
    n_around: int = PAPER["n_around"]
    n_along: int = PAPER["n_along"]
    n_sections: int = 10
    depth: float = 6e-3
    membrane_mass: float = PAPER["membrane_mass"]
    k_bond: float = PAPER["k_bond"]
    k_tether: float = PAPER["k_tether"]
    f0: float = PAPER["f0"]
    fluid: bool = True
    fluid_spacing: float = 4.6e-3
    n_fluid: int = 0
    fluid_gap: float = 4.5e-3
    h: float = PAPER["h"]
    rho0: float = PAPER["rho0"]
    mu: float = PAPER["mu"]
    c0: float = 1.0
    kernel: str = "lucy"
    density: str = "summation"
    viscosity: str = "monaghan"
    calibrate_viscosity: bool = True
    A_rep: float = PAPER["A_rep"]
    r_rep: float = PAPER["r_rep"]
    wall_viscosity: bool = True
    surface_friction: bool = False
    friction_range: float = 0.0
    friction_scale: float = 1.0
    coupling: str = "surface"
    contraction: str = "axis"
    r_min: float = 0.0
    bend: float = 0.0
    bend_around: float = 0.0
    bend_angle: float = 0.0
    damping: float = 0.0
    density_tolerance: float = 0.1
    k_stop: float = 0.0
    dt: float = PAPER["dt"]
    dT: float = PAPER["dT"]
    actions: int = 20
    settle: float = 1.0
    reset: str = "rest"
    hidden: tuple = (50, 50)
    action_space: str = "single"

    # -- derived --------------------------------------------------------------------
    @property
    def ring_spacing(self) -> float:
        """Axial distance between rings (m)."""
        return self.length / self.n_along

    @property
    def around_spacing(self) -> float:
        """Distance between neighbours on a ring (m); in 2D the ring spacing."""
        return 2 * math.pi * self.radius / self.n_around if self.dim == 3 else self.ring_spacing

    @property
    def section_length(self) -> float:
        return self.length / self.n_sections

    @property
    def rings_per_section(self) -> int:
        return self.n_along // self.n_sections

    @property
    def n_actions(self) -> int:
        return self.n_sections if self.action_space == "single" else 2 ** self.n_sections

    @property
    def ticks_per_action(self) -> int:
        return int(round(self.dT / self.dt))

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["hidden"] = list(self.hidden)
        return d

    def validate(self) -> "Preset":
        """Raise GraphError with one clear line on inconsistent parameters."""
        where = f"peristalsis preset {self.name!r}"
        if self.dim not in (2, 3):
            raise GraphError(f"{where}: dim must be 2 or 3, got {self.dim!r}")
        if self.dim == 2 and self.n_around != 2:
            raise GraphError(f"{where}: a 2D channel has n_around = 2 walls, got {self.n_around}")
        if self.dim == 3 and self.n_around < 6:
            raise GraphError(f"{where}: n_around must be >= 6 in 3D, got {self.n_around}")
        if isinstance(self.n_fluid, bool) or not isinstance(self.n_fluid, int) or self.n_fluid < 0:
            raise GraphError(f"{where}: n_fluid must be an integer >= 0 (0: fill radius - fluid_gap), got {self.n_fluid!r}")
        if self.n_fluid and self.dim != 3:
            raise GraphError(f"{where}: n_fluid fixes the particle count of a 3D tube; a 2D channel takes fluid_gap")
        for k in ("n_along", "n_sections", "actions"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise GraphError(f"{where}: {k} must be a positive integer, got {v!r}")
        if self.n_along % self.n_sections:
            divs = [d for d in range(1, self.n_along + 1) if self.n_along % d == 0]
            raise GraphError(f"{where}: n_sections = {self.n_sections} does not divide the tube's n_along = {self.n_along} rings "
                             f"(sections must hold whole rings); divisors of {self.n_along}: {divs}")
        for k in ("radius", "length", "depth", "membrane_mass", "k_bond", "k_tether", "f0", "fluid_spacing", "fluid_gap",
                  "h", "rho0", "mu", "c0", "r_rep", "dt", "dT"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                if not (k == "f0" and v == 0) and not (k == "mu" and v == 0):
                    raise GraphError(f"{where}: {k} must be a finite number > 0, got {v!r}")
        for k in ("r_min", "k_stop", "bend", "bend_around", "bend_angle", "damping", "density_tolerance", "friction_range", "friction_scale"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise GraphError(f"{where}: {k} must be a finite number >= 0, got {v!r}")
        if self.r_min >= self.radius:
            raise GraphError(f"{where}: r_min {self.r_min:g} m must be below the radius {self.radius:g} m")
        if isinstance(self.A_rep, bool) or not isinstance(self.A_rep, (int, float)) or not math.isfinite(self.A_rep) \
                or self.A_rep < 0:
            raise GraphError(f"{where}: A_rep must be a finite number >= 0 J, got {self.A_rep!r}")
        k = self.dT / self.dt
        if not math.isfinite(k) or k > MAX_TICKS:
            raise GraphError(f"{where}: dT / dt = {k:.6g} ticks per action; at most {MAX_TICKS:.0e}")
        if abs(k - round(k)) > 1e-9 * k or round(k) < 1:
            raise GraphError(f"{where}: dT = {self.dT:g} s is not a whole multiple of dt = {self.dt:g} s (ratio {k:.6g})")
        if self.density not in ("summation", "continuity"):
            raise GraphError(f"{where}: density must be 'summation' or 'continuity', got {self.density!r}")
        if self.viscosity not in ("monaghan", "morris"):
            raise GraphError(f"{where}: viscosity must be 'monaghan' or 'morris', got {self.viscosity!r}")
        if self.kernel not in ("lucy", "cubic", "wendland"):
            raise GraphError(f"{where}: kernel must be 'lucy', 'cubic' or 'wendland', got {self.kernel!r}")
        if self.coupling not in ("surface", "pairs"):
            raise GraphError(f"{where}: coupling must be 'surface' or 'pairs', got {self.coupling!r}")
        if self.surface_friction and self.coupling != "surface":
            raise GraphError(f"{where}: surface_friction acts on the membrane's surface; it needs coupling='surface', "
                             f"got {self.coupling!r}")
        if self.contraction not in ("axis", "hoop"):
            raise GraphError(f"{where}: contraction must be 'axis' or 'hoop', got {self.contraction!r}")
        if self.contraction == "hoop" and self.dim != 3:
            raise GraphError(f"{where}: contraction='hoop' pulls along the rings of a 3D tube; dim is {self.dim}")
        if self.reset not in ("rest", "continue"):
            raise GraphError(f"{where}: reset must be 'rest' or 'continue', got {self.reset!r}")
        if self.action_space not in ("single", "multi"):
            raise GraphError(f"{where}: action_space must be 'single' or 'multi', got {self.action_space!r}")
        if self.action_space == "multi" and self.n_sections > 12:
            raise GraphError(f"{where}: action_space='multi' has 2**n_sections outputs; n_sections <= 12, got {self.n_sections}")
        if not self.hidden or any(isinstance(n, bool) or not isinstance(n, int) or n < 1 for n in self.hidden):
            raise GraphError(f"{where}: hidden must be a non-empty sequence of positive integers, got {self.hidden!r}")
        widths = [self.n_sections, *self.hidden, self.n_actions]
        n_weights = sum((a + 1) * b for a, b in zip(widths[:-1], widths[1:]))
        if len(self.hidden) > MAX_LAYERS or n_weights > MAX_WEIGHTS:
            # checked before anything is allocated: a fingerprint read from a file can name any shape
            raise GraphError(f"{where}: hidden = {list(self.hidden)} makes a network of {len(self.hidden)} hidden "
                             f"layers and {n_weights:,} weights; at most {MAX_LAYERS} layers and {MAX_WEIGHTS:,} weights")
        if isinstance(self.settle, bool) or not isinstance(self.settle, (int, float)) or not math.isfinite(self.settle) \
                or self.settle < 0:
            raise GraphError(f"{where}: settle must be a finite number >= 0 s, got {self.settle!r}")
        if self.settle / self.dt > MAX_TICKS:
            raise GraphError(f"{where}: settle = {self.settle:g} s is {self.settle / self.dt:.3g} ticks of dt; "
                             f"at most {MAX_TICKS:.0e}")
        if self.fluid and self.coupling == "pairs" and self.A_rep > 0 and self.f0 > math.pi * self.A_rep / self.r_rep:
            # Eq. 4's force A pi/r0 sin(pi r/r0) is bounded; a membrane particle pushed harder than its
            # maximum walks through the fluid and squeezes it out of the tube (seen at f0 x10 in tiny)
            raise GraphError(f"{where}: the contraction force f0 = {self.f0:.4g} exceeds the strongest push of the "
                             f"Eq. 4 repulsion, pi A_rep / r_rep = {math.pi * self.A_rep / self.r_rep:.4g}: the fluid "
                             f"would be squeezed through the membrane; raise A_rep to at least "
                             f"{self.f0 * self.r_rep / math.pi:.4g} J (or lower f0)")
        if self.fluid and self.fluid_gap >= self.radius:
            raise GraphError(f"{where}: fluid_gap {self.fluid_gap:g} m leaves no room inside radius {self.radius:g} m")
        return self


def _scaled(dim, radius, n_around, length, n_along, depth=None):
    """Per-particle membrane values scaled from the paper by membrane area (and per unit depth in 2D)."""
    if dim == 3:
        area = 2 * math.pi * radius / n_around * length / n_along
        s = area / PAPER_AREA
        per = 1.0
    else:
        area = (length / n_along) * depth
        s = area / PAPER_AREA
        per = 1.0 / depth
    return {
        "membrane_mass": PAPER["membrane_mass"] * s * per,
        "k_tether": PAPER["k_tether"] * s * per,
        "f0": PAPER["f0"] * s * per,
        "A_rep": PAPER["A_rep"] * s * per,
        "k_bond": PAPER["k_bond"] * per,
    }


PRESETS: dict[str, Preset] = {}

def _hoop_tether(radius, n_along, length, depth):
    """2D only: the tether stiffness per unit depth that stands in for the hoop stiffness of the
    missing dimension.  A ring of the paper's 25 bonds k resists a uniform radial displacement
    with k (2 pi / 25)^2 per particle (11 x the tether k'); a 2D wall has no hoop, so without
    this the walls of a channel drift apart under any pressure."""
    s = (length / n_along) * depth / PAPER_AREA
    return (PAPER["k_tether"] + PAPER["k_bond"] * (2 * math.pi / PAPER["n_around"]) ** 2) * s / depth


def _stop(f0):
    """Radial-stop stiffness (N/m): the contraction force compresses the stop by 0.5 mm."""
    return f0 / 5e-4


_paper = _scaled(3, 0.025, 25, 0.6, 100)
PRESETS["paper"] = Preset(
    name="paper", dim=3, radius=0.025, length=0.6, n_around=25, n_along=100,
    fluid_spacing=4.2e-3, n_fluid=PAPER["n_fluid"], fluid_gap=3.3e-3, h=9e-3, c0=1.0, dt=1e-3, dT=1.0,
    r_rep=3e-3, actions=20, settle=1.0, bend=_paper["k_bond"], bend_around=0.2 * _paper["k_bond"],
    r_min=0.1 * 0.025, k_stop=_stop(_paper["f0"]),
    damping=0.02, **_paper,
)
# The hoop tension and the surface friction (contraction="hoop", wall_viscosity=False, surface_friction=True) drain
# a closing section twice as far (docs/flagship.md, "What lets a section close") but are not the default: in the
# full tube's wave their closing sections press the fluid by 16 % at c0 = 1 m/s, past any guard that keeps the
# fluid weakly compressible; a stiffer fluid needs a smaller dt than the paper's 1e-3 s.

_laptop = _scaled(3, 0.025, 20, 0.6, 80)
# laptop is the trained default, kept as it was trained (docs/results.md): the paper's particle-pair Eq. 4
# with a radial stop at 0.48 R and Eq. 2 uncalibrated at h = 1.5 dx.  On the surface coupling this tube holds
# its fluid (exact count) but its wave pumps at D = 0.105 against the energy bound's 0.45 at hold 1
# (docs/flagship.md, "Why a 3D section does not close within one action").
PRESETS["laptop"] = Preset(
    name="laptop", dim=3, radius=0.025, length=0.6, n_around=20, n_along=80,
    fluid_spacing=7e-3, fluid_gap=1.05e-2, h=1.05e-2, c0=2.0, dt=5e-4, dT=0.5,
    r_rep=1.2e-2, actions=10, settle=1.0, bend=3 * _laptop["k_bond"], r_min=1.2e-2, k_stop=_stop(_laptop["f0"]),
    damping=0.03, density_tolerance=0.15, coupling="pairs", calibrate_viscosity=False, **_laptop,
)

_tiny = _scaled(2, 0.021, 2, 0.24, 80, depth=6e-3)
_tiny["k_tether"] = _hoop_tether(0.021, 80, 0.24, 6e-3)
PRESETS["tiny"] = Preset(
    name="tiny", dim=2, radius=0.021, length=0.24, n_around=2, n_along=80, depth=6e-3,
    fluid_spacing=6e-3, fluid_gap=3e-3, h=1.2e-2, c0=1.35, dt=1e-3, dT=1.0,
    r_rep=3e-3, actions=10, settle=2.0, bend=_tiny["k_bond"], r_min=0.1 * 0.021, k_stop=_stop(_tiny["f0"]),
    **_tiny,
)


def preset_names() -> list[str]:
    return list(PRESETS)


def override_names() -> list[str]:
    return [f.name for f in fields(Preset) if f.name != "name"]


def get_preset(name: str = "laptop", **overrides) -> Preset:
    """The preset ``name`` with ``overrides`` applied and validated (GraphError on bad names/values)."""
    if isinstance(name, Preset):
        base = name
    else:
        if name not in PRESETS:
            m = difflib.get_close_matches(str(name), list(PRESETS), n=1)
            hint = f" (did you mean {m[0]!r}?)" if m else ""
            raise GraphError(f"unknown peristalsis preset {name!r}{hint}; valid presets: {preset_names()}")
        base = PRESETS[name]
    valid = override_names()
    bad = [k for k in overrides if k not in valid]
    if bad:
        m = difflib.get_close_matches(bad[0], valid, n=1)
        hint = f" (did you mean {m[0]!r}?)" if m else ""
        raise GraphError(f"unknown peristalsis parameter {bad[0]!r}{hint}; valid parameters: {sorted(valid)}")
    if "hidden" in overrides:
        overrides["hidden"] = tuple(overrides["hidden"])
    return dataclasses.replace(base, **overrides).validate()
