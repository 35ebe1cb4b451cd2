"""Run-time guards: clear errors or events, with tick, node set and indices."""
import numpy as np
import pytest

import pnd


def falling(n=5, guards=None):
    box = pnd.Box([0, 0], [1, 1], periodic=(True, False))
    g = pnd.Graph(dim=2, box=box)
    x = np.column_stack([np.linspace(0.1, 0.9, n), np.full(n, 0.5)])
    p = g.add_nodes("p", pnd.Solid, x=x, m=1.0)
    p["v"][2] = [0.0, -1.0]  # node 2 heads for the floor
    return g, pnd.Simulation(g, dt=0.01, guards=guards)


def test_escape_raises_with_tick_set_and_index():
    g, sim = falling(guards=pnd.Guards(every=5))
    with pytest.raises(pnd.RunError, match=r"'escape'.*node set 'p', nodes \[2\]"):
        sim.run(200)
    assert 50 <= sim.tick <= 60


def test_event_mode_records_and_stops_the_run():
    g, sim = falling(guards=pnd.Guards(every=5, on_failure="event"))
    sim.run(1000)
    assert sim.stopped and sim.tick < 100
    (ev,) = sim.events
    assert ev.check == "escape" and ev.node_set == "p" and ev.indices == (2,)


def test_nan_from_a_hook_is_caught_at_the_next_check():
    g, sim = falling(guards=pnd.Guards(every=10, escape_margin=None))
    sim.add_hook(lambda s: s.graph["p"]["v"].__setitem__((3, 0), np.nan) if s.tick == 14 else None)
    with pytest.raises(pnd.RunError, match=r"non-finite.*nodes \[3\]"):
        sim.run(100)
    assert sim.tick == 20


def test_guards_can_be_switched_off():
    g, sim = falling(guards=False)
    sim.run(200)
    assert g["p"]["x"][2, 1] < 0


def test_energy_growth_guard():
    g = pnd.Graph(dim=1, box=pnd.Box([-10], [10]))
    p = g.add_nodes("p", pnd.Solid, x=[[0.0], [1.2]], m=1.0)
    g.connect(p, "b", p, pnd.Hooke(k=1.0, r0=1.0), pairs=[[0, 1]])
    sim = pnd.Simulation(g, dt=0.01, guards=pnd.Guards(every=10, energy_growth=1e-3))

    def pump(s):  # an energy source the guard must notice
        s.graph["p"]["v"][:] *= 1.01

    sim.add_hook(pump)
    with pytest.raises(pnd.RunError, match="energy grew"):
        sim.run(1000)


@pytest.mark.parametrize("kw", [dict(every=0), dict(on_failure="warn"), dict(density_tolerance=-1.0)])
def test_bad_guard_settings(kw):
    with pytest.raises(pnd.PlanError):
        pnd.Guards(**kw)


def test_relaxed_settings_come_back_also_after_an_error():
    from pnd.errors import PlanError
    from pnd.solver.guards import Guards

    g = Guards(density_tolerance=0.1)
    with pytest.raises(RuntimeError):
        with g.relaxed(density_tolerance=None, energy_growth=0.5):
            assert g.density_tolerance is None and g.energy_growth == 0.5
            raise RuntimeError("inside")
    assert g.density_tolerance == 0.1 and g.energy_growth is None
    with pytest.raises(PlanError, match="unknown check setting 'densty'"):
        with g.relaxed(densty=None):
            pass
