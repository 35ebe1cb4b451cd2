"""Hand-written contraction policies on a peristalsis preset: what the tube pumps without learning.

``baseline("tiny", policies=("wave", "reverse"), seeds=3)`` builds the scene
and runs, for every seed, one episode of each policy from the rest state with
the seed's 1 mm/s random fluid velocity, exactly as
:func:`pnd.scenes.peristalsis.evaluation.evaluate_scene` does (same episodes, through
:func:`pnd.scenes.peristalsis.training.run_episode`):

* ``wave``: section i, i+1, ... holding each for ``hold`` actions; every hold
  in ``holds`` is tried and the best (by mean dimensionless reward) reported;
* ``reverse``: section i, i-1, ... with the wave's best hold;
* ``random``: uniform actions (the same generators as the evaluation's);
* ``all``: every section contracted at once for the whole episode (a scene
  built with ``action_space="multi"``);
* ``hold``: section ``hold_section`` contracted for the whole episode, or for
  ``hold_seconds`` s (the episode is then that long).

Per policy: ``dimensionless_reward_mean``, ``dimensionless_reward_std``,
``displacement_m`` (mean centre-of-mass displacement per episode, m),
``wave_speed_cm_s``, ``leaked_particles`` (largest count of any episode) and
``min_radius_over_R``: every ``sample_every`` ticks, for every contracted
section, the mean distance of its membrane particles from the axis (3D; in 2D
half the distance between its two walls) over the same quantity at rest; the
smallest over all samples and episodes (dimensionless; 1 = not contracted at
all, ``r_min / R`` = closed onto the stop).

Top level: ``fluid_particles``, ``membrane_particles``,
``effective_viscosity_Pa_s`` (the shear wave of
:func:`pnd.scenes.peristalsis.viscosity.preset_shear_wave` run with the
viscosity the built scene gives its fluid, on a perfect lattice at the
preset's resolution; ``effective_viscosity_method`` says so),
``pumping_bound_D_by_hold`` (the largest D energy conservation allows a wave of each hold at the
preset's viscosity, :func:`pnd.scenes.peristalsis.bound.pumping_bound`), ``wall_s`` (s).
"""
from __future__ import annotations

import json
import os
import time

import numpy as np

from pnd.errors import GraphError

POLICIES = ("wave", "reverse", "random", "all", "hold")
BASELINE = "baseline.json"


def section_radii(preset, section, xm) -> np.ndarray:
    """Per-section mean distance (m) of the membrane from the axis: shape ``(n_sections,)``.

    3D: mean of ``sqrt(y^2 + z^2)`` over the section's particles (the axis is the x axis);
    2D: half of (mean y of the upper wall - mean y of the lower wall), the walls being the odd and
    even membrane indices."""
    n = preset.n_sections
    if preset.dim == 3:
        r = np.sqrt(xm[:, 1] ** 2 + xm[:, 2] ** 2)
        return np.bincount(section, weights=r, minlength=n) / np.bincount(section, minlength=n)
    upper = (np.arange(len(xm)) % 2).astype(bool)
    y = xm[:, 1]
    top = np.bincount(section[upper], weights=y[upper], minlength=n) / np.bincount(section[upper], minlength=n)
    bot = np.bincount(section[~upper], weights=y[~upper], minlength=n) / np.bincount(section[~upper], minlength=n)
    return 0.5 * (top - bot)


class RadiusProbe:
    """A hook (every ``every`` ticks) keeping the smallest contracted-section radius over its rest value.

    ``record=True`` also keeps every sample's membrane positions and section gates (for checks)."""

    def __init__(self, scene, every: int = 50, record: bool = False):
        self.scene = scene
        self.every = int(every)
        self.rest = section_radii(scene.preset, scene.section, np.asarray(scene.rest["membrane.x"]))
        self.min = float("inf")
        self.samples = [] if record else None

    def __call__(self, sim):
        sc = self.scene
        g = sc.gates()
        on = g > 0.5
        if self.samples is not None:
            self.samples.append((sc.membrane["x"].copy(), g.copy()))
        if on.any():
            ratio = section_radii(sc.preset, sc.section, sc.membrane["x"]) / self.rest
            self.min = min(self.min, float(ratio[on].min()))


def _episode(scene, policy, seed, probe):
    from pnd.scenes.peristalsis.training import run_episode

    h = scene.sim.add_hook(probe, every=probe.every, name="radius probe")
    try:
        return run_episode(scene, policy, scene.rest, noise=np.random.default_rng(seed))[0]
    finally:
        scene.sim.remove_hook(h)


def _stats(recs, probe):
    from pnd.scenes.peristalsis.evaluation import stats as evaluation_stats

    out = evaluation_stats(recs)
    out["min_radius_over_R"] = probe.min if np.isfinite(probe.min) else 1.0
    return out


def _mu_given(scene) -> float:
    """The dynamic viscosity (Pa s) the scene's fluid-fluid SPH force was built with."""
    from pnd.sph.forces import SPHForce

    for (src, _, dst), es in scene.graph.edges.items():
        if src == dst == "fluid" and isinstance(es.law, SPHForce) and es.law.nu is not None:
            return float(es.law.nu * es.law.rho0)
    raise GraphError("baseline: the scene's fluid has no SPH force with a viscosity")


def run_policies(scene, policies=("wave",), seeds: int = 3, holds=(1, 2, 3), hold_section: int = 0,
                 sample_every: int = 50, scenes=None, record: bool = False, progress: bool = False) -> dict:
    """Run the named policies on ``scene`` (see the module docstring); returns ``{policy: stats}``.

    ``scenes``: optional ``{"multi": scene, "hold": scene}`` for the policies that need another scene
    (``all`` a multi action space, ``hold`` with ``hold_seconds`` another episode length); by default
    ``scene`` itself.  ``record``: each result also holds ``samples``, the probe's (membrane x, gates).
    """
    from pnd.scenes.peristalsis.evaluation import wave_action as _wave_action

    scenes = scenes or {}
    if seeds < 1:
        raise GraphError(f"baseline: seeds must be >= 1, got {seeds!r}")
    bad = [p for p in policies if p not in POLICIES]
    if bad:
        raise GraphError(f"baseline: unknown policy {bad[0]!r}; policies: {', '.join(POLICIES)}")
    if not holds or any(int(h) < 1 for h in holds):
        raise GraphError(f"baseline: holds must be positive integers, got {holds!r}")
    n = scene.preset.n_sections
    if not 0 <= int(hold_section) < n:
        raise GraphError(f"baseline: hold_section must be in [0, {n}), got {hold_section!r}")
    bar = None
    if progress:
        from tqdm.auto import tqdm

        total = seeds * sum(len(holds) + 1 if p in ("wave", "reverse") else 1 for p in policies)
        bar = tqdm(total=total, unit="ep", desc="baseline", dynamic_ncols=True)

    def run(sc, make_policy):
        probe = RadiusProbe(sc, sample_every, record)
        recs = []
        for s in range(seeds):
            recs.append(_episode(sc, make_policy(s), s, probe))
            if bar is not None:
                bar.update(1)
        st = _stats(recs, probe)
        if record:
            st["samples"] = probe.samples
        return st

    def stepper(sc, hold, sign):
        def make(_s):
            k = {"n": 0}

            def policy(obs, q):
                a = _wave_action(sc, k["n"], hold) if sign > 0 else _reverse_action(sc, k["n"], hold)
                k["n"] += 1
                return a
            return policy
        return make

    out = {}
    best_hold = int(holds[0])
    if "wave" in policies or "reverse" in policies:
        by_hold, best = {}, None
        for h in holds:
            st = run(scene, stepper(scene, int(h), +1))
            by_hold[str(int(h))] = st["dimensionless_reward_mean"]
            if best is None or st["dimensionless_reward_mean"] > best[1]["dimensionless_reward_mean"]:
                best = (int(h), st)
        best_hold = best[0]
        if "wave" in policies:
            out["wave"] = dict(best[1], hold=best_hold, dimensionless_reward_by_hold=by_hold)
    for name in policies:
        if name == "reverse":
            out[name] = dict(run(scene, stepper(scene, best_hold, -1)), hold=best_hold)
        elif name == "random":
            out[name] = run(scene, lambda s: (lambda obs, q, rng=np.random.default_rng(10_000 + s):
                                              int(rng.integers(scene.n_actions))))
        elif name == "all":
            sc = scenes.get("multi", scene)
            if sc.preset.action_space != "multi":
                raise GraphError("baseline: policy 'all' needs a scene with action_space='multi'")
            out[name] = run(sc, lambda s: (lambda obs, q: sc.n_actions - 1))
        elif name == "hold":
            sc = scenes.get("hold", scene)
            a = hold_section if sc.preset.action_space == "single" else (1 << hold_section)
            out[name] = dict(run(sc, lambda s: (lambda obs, q: a)), section=int(hold_section),
                             seconds=sc.preset.actions * sc.preset.dT)
    if bar is not None:
        bar.close()
    return out


def _reverse_action(scene, k, hold):
    s = (-(k // hold)) % scene.preset.n_sections
    return s if scene.preset.action_space == "single" else (1 << s)


def baseline(preset="tiny", policies=("wave",), seeds: int = 3, holds=(1, 2, 3), hold_section: int = 0,
             hold_seconds: float | None = None, overrides=None, seed: int = 0, sample_every: int = 50,
             viscosity: bool = True, out: str | None = None, progress: bool = False) -> dict:
    """Build the preset (with ``overrides``), run the ``policies`` and return (and with ``out``, write
    ``out/baseline.json``) the result described in the module docstring.

    ``hold_seconds``: the ``hold`` policy's duration (s, a whole number of ``dT``); ``viscosity=False``
    skips the shear-wave measurement (``effective_viscosity_Pa_s`` is then the lattice-calibrated value,
    see ``effective_viscosity_method``).  ``wall_s`` counts everything, the builds included.
    """
    from pnd.scenes.peristalsis import build
    from pnd.scenes.peristalsis import viscosity as V

    t0 = time.perf_counter()
    policies = tuple(policies)
    ov = dict(overrides or {})
    scene = build(preset, seed=seed, **ov)
    p = scene.preset
    scenes = {}
    if "all" in policies:
        scenes["multi"] = scene if p.action_space == "multi" else build(preset, seed=seed, **(ov | {"action_space": "multi"}))
    if "hold" in policies and hold_seconds is not None:
        k = hold_seconds / p.dT
        if not (hold_seconds > 0 and abs(k - round(k)) < 1e-9 * max(1.0, k)):
            raise GraphError(f"baseline: hold_seconds must be a positive whole multiple of dT = {p.dT:g} s, "
                             f"got {hold_seconds!r}")
        scenes["hold"] = build(preset, seed=seed, **(ov | {"actions": int(round(k))}))
    res = run_policies(scene, policies, seeds=seeds, holds=holds, hold_section=hold_section,
                       sample_every=sample_every, scenes=scenes, progress=progress)
    d = scene.describe()
    top = {"preset": p.name, "overrides": {k: (list(v) if isinstance(v, tuple) else v) for k, v in ov.items()},
           "seeds": int(seeds), "actions_per_episode": p.actions, "dT": p.dT, "policies": list(policies),
           "fluid_particles": d["fluid_particles"], "membrane_particles": d["membrane_particles"]}
    if scene.fluid is None:
        top.update(effective_viscosity_Pa_s=None, effective_viscosity_method="no fluid")
    else:
        mu = _mu_given(scene)
        if viscosity:
            r = V.preset_shear_wave(p, mu=mu)
            top.update(effective_viscosity_Pa_s=r["mu_measured"],
                       effective_viscosity_method=f"shear wave on a perfect lattice at the preset's resolution "
                                                  f"(h = {p.h / p.fluid_spacing:.3g} dx, {p.viscosity}, {p.kernel}, "
                                                  f"{r['particles']} particles), viscosity given {mu:.4g} Pa s")
        else:
            top.update(effective_viscosity_Pa_s=mu * V.lattice_factor(p),
                       effective_viscosity_method=f"lattice factor {V.lattice_factor(p):.3f} x the viscosity "
                                                  f"given ({mu:.4g} Pa s); not measured")
        top["viscosity_asked_Pa_s"] = p.mu
        top["viscosity_given_Pa_s"] = mu
        from pnd.scenes.peristalsis.bound import pumping_bound

        top["pumping_bound_D_by_hold"] = {str(int(h)): pumping_bound(p, int(h))["D_max"] for h in holds}
    top["surface_overreach"] = max(sc.overreach() for sc in [scene, *scenes.values()])
    result = {**top, **res, "wall_s": time.perf_counter() - t0}
    if out is not None:
        os.makedirs(out, exist_ok=True)
        path = os.path.join(os.fspath(out), BASELINE)
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(result, f, indent=2)
        os.replace(tmp, path)
    return result


__all__ = ["POLICIES", "RadiusProbe", "baseline", "run_policies", "section_radii"]
