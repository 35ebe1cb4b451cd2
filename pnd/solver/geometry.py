"""Small geometric helpers shared by every kernel loop (numba, inlined).

They are defined in :mod:`pnd.periodic`, the vocabulary kinds and the solver
share, and re-exported here for the solver's loops.
"""
from pnd.periodic import min_image, min_image_np, wrap  # noqa: F401
