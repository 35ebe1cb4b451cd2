"""The smallest particle-neuron scene: a ring membrane of duals driven by a network.

    python examples/quickstart.py

A ring of lattice-spring duals (bonds + tethers) is split into 4 sections;
the sensors read which section contracts, a 4-8-4 network maps that to Q-like
outputs, and a controller hook contracts the section with the largest output.
Physics runs every dt, the network every ΔT, in one scheduler.
"""
import numpy as np
import torch

import pnd
from pnd.topology import chain_bonds


def build(n=40, sections=4, seed=0):
    torch.manual_seed(seed)
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    R = 0.05  # m
    g = pnd.Graph(dim=2, box=pnd.Box([-0.1, -0.1], [0.1, 0.1]))
    ring = g.add_nodes("ring", pnd.Dual, x=R * np.stack([np.cos(th), np.sin(th)], 1), m=2.5e-4)
    sec = (np.arange(n) * sections) // n
    ring.add_subset("sensor", np.arange(n))
    ring.add_subset("motor", np.arange(n))
    g.connect(ring, "bond", ring, pnd.Hooke(k=9e-2), pairs=chain_bonds(n, periodic=True))
    g.connect(ring, "tether", ring, pnd.Tether(k=5e-4))
    g.connect(ring, "contract", ring, pnd.Drive(f0=4e-4, field="gate", center=[0.0, 0.0]))
    g.add_nodes("hidden", pnd.Neuron, n=8)
    g.connect(ring.subset("sensor"), "signal", "hidden", pnd.Dense("relu", src_field="gate", src_groups=sec))
    g.connect("hidden", "signal", ring.subset("motor"), pnd.Dense("linear", dst_groups=sec))
    return g, sec


if __name__ == "__main__":
    g, sec = build()
    sim = pnd.Simulation(g, dt=1e-3, dT=0.5)
    ring = g["ring"]

    def controller(s):
        # the motor duals hold the network's outputs; contract the section with the largest
        best = sec[np.argmax(ring["a"])]
        ring["gate"][:] = (sec == best).astype(float)

    sim.add_hook(controller, at="neuron")
    print(g)
    print(sim.plan)
    sim.run(t_end=3.0, progress=True)
    r = np.linalg.norm(ring["x"], axis=1)
    print(f"radius of the ring: min {r.min() * 1e3:.2f} mm, max {r.max() * 1e3:.2f} mm (rest 50 mm)")
    print("energy (J):", {k: f"{v:.3e}" for k, v in sim.energy().items()})
