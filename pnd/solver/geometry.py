"""Small geometric helpers shared by every kernel loop (numba, inlined).

Distances in pnd are always minimum-image distances: along a periodic axis of
length ``L`` a separation ``d`` is folded into ``[-L/2, L/2)``.  Cutoffs are
required to be at most ``L/2`` (checked when an edge set is connected), which
makes the minimum image unique.
"""
from __future__ import annotations

import numba
import numpy as np

from pnd.jit import njit


@njit(inline="always", cache=False)
def min_image(d, length, periodic):
    """Fold one separation component ``d`` (m) into the minimum image.

    ``length`` is the box length along the axis (m); ``periodic`` is 0 or 1.
    """
    # the branch is rarely taken (most pairs are within half a box of each
    # other even in unwrapped coordinates) and saves a division per component
    if periodic and (d > 0.5 * length or d < -0.5 * length):
        d -= length * np.floor(d / length + 0.5)
    return d


@njit(inline="always", cache=False)
def wrap(x, lo, length, periodic):
    """Map one coordinate ``x`` (m) back into ``[lo, lo + length)`` on a periodic axis."""
    if periodic:
        x = lo + (x - lo) - length * np.floor((x - lo) / length)
    return x
