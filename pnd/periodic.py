"""Minimum-image vocabulary shared by kinds, scenes and the solver.

Distances in pnd are always minimum-image distances: along a periodic axis of
length ``L`` a separation ``d`` is folded into ``[-L/2, L/2]``.  Cutoffs are
required to be at most ``L/2`` (checked when an edge set is connected), which
makes the minimum image unique except at a separation of exactly ``L/2``,
where both images are equally near.

:func:`min_image` and :func:`wrap` fold one component inside numba loops;
:func:`min_image_np` folds whole arrays in numpy (setup, diagnostics, plots).
"""
from __future__ import annotations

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


def min_image_np(d, length, periodic=None, *, ties="even"):
    """Separations ``d`` (m, any shape) folded into the minimum image, as a new array.

    ``length`` is the box length (m): a scalar, or one per axis of ``d``'s last
    dimension.  ``periodic`` (bools, one per axis of the last dimension) picks
    the axes that fold; ``None`` folds every axis (then ``d`` may be of any
    shape, ``length`` broadcasting against it).  Non-periodic axes come back
    unchanged.

    The fold is ``d - L * round(d / L)``.  ``ties`` says which image a
    separation of exactly ``L/2`` takes, where both are equally near:
    ``"even"`` rounds ``d / L`` half to even (``np.round``), ``"up"`` takes
    ``floor(d / L + 0.5)``, the rule of the numba :func:`min_image`.
    """
    d = np.asarray(d, dtype=float)
    if ties == "even":
        fold = np.round
    elif ties == "up":
        def fold(q):
            return np.floor(q + 0.5)
    else:
        raise ValueError(f"ties must be 'even' or 'up', not {ties!r}")
    if periodic is None:
        return d - length * fold(d / length)
    per = np.asarray(periodic, dtype=bool)
    out = d.copy()
    if per.any():
        L = np.broadcast_to(np.asarray(length, dtype=float), per.shape)[per]
        out[..., per] = d[..., per] - L * fold(d[..., per] / L)
    return out
