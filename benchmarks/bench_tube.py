"""The flagship tube at each preset: fluid, membrane bonds, tethers, repulsion, contraction."""
from __future__ import annotations


def _case(preset):
    def bench(threads):
        from pnd.scenes import peristalsis

        from run import time_sim

        scene = peristalsis.build(preset, seed=0, parallel=threads > 1) if _takes_parallel() else peristalsis.build(preset, seed=0)
        sim = scene.sim
        mem = sim.graph["membrane"]
        mem["gate"][:] = (scene.section == 0).astype(float)  # one section contracting, as in an episode
        n = sum(ns.n for ns in sim.graph.nodes.values() if "x" in ns.fields)
        ticks = max(20, int(3e5 / max(n, 1)))
        row = time_sim(f"tube {preset}", sim, threads, ticks=ticks)
        per_s = row["us_per_tick"] * 1e-6 / sim.dt
        row["seconds_per_simulated_second"] = per_s
        row["seconds_per_episode"] = per_s * scene.preset.dT * scene.preset.actions_per_episode if hasattr(scene.preset, "actions_per_episode") else None
        return [row]

    return bench


def _takes_parallel():
    import inspect

    from pnd.scenes import peristalsis

    try:
        return "parallel" in inspect.signature(peristalsis.build).parameters or "parallel" in str(inspect.signature(peristalsis.Scene))
    except (TypeError, ValueError):
        return False


CASES = {"tube_tiny": _case("tiny"), "tube_laptop": _case("laptop"), "tube_paper": _case("paper")}
