"""VTK, extended-XYZ and dump writers: round trips against the simulation, atomicity, clear errors."""
import os

import numpy as np
import pytest

import pnd
import pnd.io as pio

pytest.importorskip("pyvista")


class Recorder:
    """Hook that keeps a copy of every particle field when the writers write."""

    def __init__(self):
        self.frames = []

    def __call__(self, sim):
        g = sim.graph
        self.frames.append((sim.tick, sim.t, {n: {f: a.copy() for f, a in ns.fields.items()} for n, ns in g.nodes.items()}))


def run_with_writers(g, tmp_path, every=3, ticks=8):
    sim = pnd.Simulation(g, dt=1e-2, dT=2e-2)
    rec = Recorder()
    sim.add_hook(rec, every=every, at="pre_tick")
    ws = [pio.VTKWriter(tmp_path / "vtk", every=every).attach(sim),
          pio.XYZWriter(tmp_path / "traj.xyz", every=every).attach(sim),
          pio.DumpWriter(tmp_path / "traj.dump", every=every).attach(sim)]
    sim.run(ticks)
    rec(sim)  # the final state, which close() writes
    for w in ws:
        w.close()
    return sim, rec, ws


def check_frame(fr, tick, t, state, g, tol=0.0):
    assert fr["tick"] == tick
    assert fr["time"] == pytest.approx(t, rel=1e-12, abs=1e-15)
    parts = pio.split(fr)
    for name in ("fluid", "membrane"):
        for f, a in state[name].items():
            np.testing.assert_allclose(parts[name][f], a, rtol=0, atol=tol, err_msg=f"{name}.{f}")
    assert set(parts) == {"fluid", "membrane"}


def test_vtk_series_round_trip(scene, tmp_path):
    sim, rec, (vw, _, _) = run_with_writers(scene, tmp_path)
    frames = pio.read_pvd(tmp_path / "vtk" / "frame.pvd")
    assert [f["tick"] for f in frames] == [0, 3, 6, 8] == [r[0] for r in rec.frames]
    for fr, (tick, t, state) in zip(frames, rec.frames):
        check_frame(fr, tick, t, state, scene)
        n = scene["fluid"].n + scene["membrane"].n
        assert fr["points"].shape == (n, 3) and fr["set"].shape == (n,)
        if scene.dim == 2:
            assert np.all(fr["points"][:, 2] == 0) and np.all(fr["v"][:, 2] == 0)
        # positions wrapped into the periodic box for display, x kept unwrapped
        assert np.all((fr["points"][:, 0] >= 0) & (fr["points"][:, 0] < 1.5))
        # bonds are lines between global indices (membrane after the fluid)
        off = scene["fluid"].n
        np.testing.assert_array_equal(fr["lines"], scene.edges[("membrane", "bond", "membrane")].pairs + off)
        np.testing.assert_allclose(fr["neurons"]["h1"]["a"], state["h1"]["a"])
    assert np.any(frames[-1]["x"][:, 0] > 1.5), "the fluid should have crossed the periodic boundary"
    # no temporary files are left
    assert not [p for p in os.listdir(tmp_path / "vtk") if p.endswith(".part")]
    assert vw.frames_written == 4


def test_text_trajectories_round_trip(scene, tmp_path):
    sim, rec, _ = run_with_writers(scene, tmp_path)
    for frames in (pio.read_xyz(tmp_path / "traj.xyz"), pio.read_dump(tmp_path / "traj.dump")):
        assert len(frames) == len(rec.frames)
        for fr, (tick, t, state) in zip(frames, rec.frames):
            assert fr["dim"] == scene.dim
            check_frame(fr, tick, t, state, scene, tol=1e-12)
            assert fr["set_names"] == ["fluid", "membrane"]
    text = (tmp_path / "traj.dump").read_text().splitlines()
    assert text[2:5] == ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS"]
    assert text[6].startswith("ITEM: BOX BOUNDS pp ff ff")
    assert text[10].startswith("ITEM: ATOMS id type element index x y z vx vy vz")
    head = (tmp_path / "traj.xyz").read_text().splitlines()[1]
    assert 'pbc="T F F"' in head and "Properties=species:S:1:pos:R:3" in head and "Lattice=" in head


def test_unwritable_directory_is_refused_at_attach(tmp_path):
    g = pnd.Graph(2, pnd.Box([0, 0], [1, 1]))
    g.add_nodes("fluid", pnd.Fluid, x=np.array([[0.5, 0.5]]))
    sim = pnd.Simulation(g, dt=1e-3)
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    bad = blocker / "out"
    for w in (pio.VTKWriter(bad, every=1), pio.XYZWriter(bad / "t.xyz"), pio.DumpWriter(bad / "t.dump")):
        with pytest.raises(pio.WriterError, match=str(bad).replace("\\", "\\\\")):
            w.attach(sim)
    assert sim.hooks == []
    with pytest.raises(pio.WriterError, match="nosuchfield"):
        pio.VTKWriter(tmp_path / "ok", fields=("x", "nosuchfield")).attach(sim)


def test_failing_write_leaves_no_partial_file(tmp_path, monkeypatch):
    g = pnd.Graph(2, pnd.Box([0, 0], [1, 1]))
    g.add_nodes("fluid", pnd.Fluid, x=np.array([[0.5, 0.5], [0.2, 0.3]]))
    sim = pnd.Simulation(g, dt=1e-3)
    w = pio.VTKWriter(tmp_path / "vtk", every=1).attach(sim)
    sim.step()  # frame 0 is fine

    import vtk

    class Broken(vtk.vtkXMLPolyDataWriter):
        def Write(self):  # half a file, then the disk is "full"
            with open(self.GetFileName(), "w") as fh:
                fh.write("<?xml version='1.0'?><VTKFile")
            raise OSError(28, "No space left on device")

    monkeypatch.setattr(vtk, "vtkXMLPolyDataWriter", Broken)
    with pytest.raises(OSError, match="No space"):
        sim.step()
    names = sorted(os.listdir(tmp_path / "vtk"))
    assert names == ["frame.pvd", "frame_000000000.vtp"]  # no frame 1, no temporary file
    assert [f["tick"] for f in pio.read_pvd(tmp_path / "vtk" / "frame.pvd")] == [0]

    x = pio.XYZWriter(tmp_path / "t.xyz", every=1).attach(sim)
    x.write(sim)
    before = (tmp_path / "t.xyz").read_text()

    def broken_format(fr):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(x, "format", broken_format)
    with pytest.raises(OSError):
        x.write(g, time=1.0, tick=99)
    assert (tmp_path / "t.xyz").read_text() == before
