"""What a scene does not use costs nothing: no import, no compile, no field."""
import subprocess
import sys
import textwrap


def _run(code):
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_import_pnd_compiles_nothing_and_imports_no_torch_or_pyvista():
    out = _run("""
        import sys, numba
        import pnd
        from numba.core.registry import CPUDispatcher
        compiled = []
        for name, mod in list(sys.modules.items()):
            if name.startswith("pnd"):
                for obj in vars(mod).values():
                    if isinstance(obj, CPUDispatcher) and obj.signatures:
                        compiled.append(f"{name}.{obj.__name__}")
        print("compiled", compiled)
        print("torch" in sys.modules, "pyvista" in sys.modules, "matplotlib" in sys.modules)
    """)
    assert "compiled []" in out
    assert out.strip().endswith("False False False")


def test_scene_without_neurons_never_imports_torch():
    out = _run("""
        import sys, numpy as np, pnd
        g = pnd.Graph(dim=2, box=pnd.Box([0, 0], [1, 1], periodic=(True, True)))
        p = g.add_nodes("p", pnd.Solid, x=np.random.default_rng(0).random((20, 2)), m=1.0)
        g.connect(p, "bond", p, pnd.Hooke(k=1.0), pairs=pnd.topology.chain_bonds(20))
        g.connect(p, "tether", p, pnd.Tether(k=1.0))
        sim = pnd.Simulation(g, dt=1e-3)
        sim.run(10)
        print(sim.plan)
        print("torch" in sys.modules)
    """)
    assert out.strip().endswith("False")
