"""Writers and readers: VTK time series (ParaView), extended XYZ (OVITO), LAMMPS-style dumps.

Writers are Simulation hooks with an interval; nothing here is imported by
``import pnd``, and pyvista/vtk are imported only when a VTK frame is written
or read::

    w = pnd.io.VTKWriter("out/vtk", every=100).attach(sim)   # checks the path now
    sim.run(1000)
    w.close()                                                # last frame + final .pvd
    frames = pnd.io.read_pvd("out/vtk/frame.pvd")
"""
from pnd.io.base import Writer, atomic_write, ensure_writable_dir
from pnd.io.frame import WriterError, snapshot, split
from pnd.io.text import DumpWriter, XYZWriter, read_dump, read_xyz
from pnd.io.vtk import VTKWriter, frame_to_polydata, read_pvd, read_vtp, write_vtp

__all__ = ["Writer", "VTKWriter", "XYZWriter", "DumpWriter", "WriterError",
           "read_pvd", "read_vtp", "read_xyz", "read_dump", "write_vtp",
           "snapshot", "split", "frame_to_polydata", "atomic_write", "ensure_writable_dir"]
