"""A new pair force in a user's own file: Lennard-Jones, run by pnd's scheduler unchanged.

    python examples/custom_edge.py

The whole kind is the class below plus its numba per-pair function; pnd
supplies the neighbour search, the loop, the ordering and the integrator.
"""
import numba
import numpy as np

import pnd
from pnd.edges.base import EdgeKind, positive
from pnd.edges.layout import by_name

PARAMS = ("eps", "sig", "rc", "u_rc")  # what params() returns, by name


@numba.njit(inline="always")
@by_name(acc=("f",), p=PARAMS)
def lj_pair(i, j, e, d, r, src, dst, ef, p, acc):
    if r > 0.0:
        s6 = (p.sig / r) ** 6
        mag = 24.0 * p.eps * (2.0 * s6 * s6 - s6) / (r * r)  # -dU/dr / r
        for c in range(len(d)):
            acc.f[i, c] += mag * d[c]


@numba.njit(inline="always")
@by_name(acc=("u",), p=PARAMS)
def lj_energy(i, j, e, d, r, src, dst, ef, p, acc):
    s6 = (p.sig / r) ** 6
    acc.u[i] += 0.5 * (4.0 * p.eps * (s6 * s6 - s6) - p.u_rc)  # half per visit, shifted to 0 at the cutoff


class LennardJones(EdgeKind):
    """U = 4 eps [(sig/r)^12 - (sig/r)^6] for r < cutoff; eps (J), sig and cutoff (m)."""

    name = "lennard_jones"
    connectivity = "radius"
    writes = ("f",)
    pair = lj_pair
    energy_pair = lj_energy

    def __init__(self, eps, sig, cutoff=None):
        self.eps = positive("LennardJones", "eps", eps, "J")
        self.sig = positive("LennardJones", "sig", sig, "m")
        self.rc = positive("LennardJones", "cutoff", 2.5 * self.sig if cutoff is None else cutoff, "m")
        s6 = (self.sig / self.rc) ** 6
        self.u_rc = 4 * self.eps * (s6 * s6 - s6)

    @property
    def cutoff(self):
        return self.rc

    def params(self):
        return (self.eps, self.sig, self.rc, self.u_rc)

    def param_dict(self):
        return {"eps": self.eps, "sig": self.sig, "cutoff": self.rc}


def build(n_side=6, seed=0):
    """A small periodic 2D LJ crystal, slightly heated."""
    rng = np.random.default_rng(seed)
    a = 2 ** (1 / 6)
    ij = np.indices((n_side, n_side)).reshape(2, -1).T.astype(float)
    box = pnd.Box([0, 0], [n_side * a, n_side * a], periodic=(True, True))
    g = pnd.Graph(dim=2, box=box)
    atoms = g.add_nodes("atoms", pnd.Solid, x=ij * a, v=rng.normal(0, 0.05, (n_side ** 2, 2)), m=1.0)
    g.connect(atoms, "lj", atoms, LennardJones(eps=1.0, sig=1.0))
    return g


if __name__ == "__main__":
    g = build()
    sim = pnd.Simulation(g, dt=2e-3)
    print(sim.plan)
    e0 = sim.energy()["total"]
    sim.run(5000, progress=True)
    e1 = sim.energy()["total"]
    print(f"energy {e0:.6f} -> {e1:.6f} J (relative change {abs(e1 - e0) / abs(e0):.2e})")
