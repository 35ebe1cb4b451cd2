"""Energies of a compiled scene, on request (an extra pass per edge set)."""
from __future__ import annotations

import math

import numpy as np


def kinetic(graph) -> float:
    """Sum of m |v|^2 / 2 over every moving particle set of ``graph`` (J)."""
    e = 0.0
    for ns in graph.nodes.values():
        if ns.kind.moves and ns.n:
            e += 0.5 * float(np.sum(ns.fields["m"] * np.sum(ns.fields["v"] ** 2, axis=1)))
    return e


def energies(graph, edges) -> dict:
    """``{"kinetic": J, str(edge set key): J for each compiled edge of ``edges`` with a potential, "total": J}``."""
    out = {"kinetic": kinetic(graph)}
    for ce in edges:
        e = ce.energy()
        if not math.isnan(e):
            out[str(ce.es.key)] = e
    out["total"] = sum(out.values())
    return out
