"""``Field``: the specification of one per-node array."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ROLES = ("state", "accum", "param")


@dataclass(frozen=True)
class Field:
    """Spec of one structure-of-arrays field of a node set.

    Parameters
    ----------
    name : str
        Field name, e.g. ``"x"``.
    shape : tuple
        Per-node shape; the string ``"dim"`` stands for the scene's dimension.
    dtype : numpy dtype
        Element type.
    default : float
        Value of every element when the user gives none.
    role : str
        ``"state"`` (advanced by an updater or set by users), ``"accum"``
        (zeroed each tick of its clock, summed into by edge kernels) or
        ``"param"`` (per-node constant, e.g. mass).
    unit : str
        SI unit of the values, e.g. ``"m"`` or ``"kg/m^3"``.
    positive : bool
        Every value must be > 0 (checked when the node set is added).
    doc : str
        One line of meaning.
    """

    name: str
    shape: tuple = ()
    dtype: type = np.float64
    default: float = 0.0
    role: str = "state"
    unit: str = ""
    positive: bool = False
    doc: str = ""

    def __post_init__(self):
        if self.role not in ROLES:
            raise ValueError(f"Field {self.name!r}: role must be one of {ROLES}, got {self.role!r}")

    def resolve_shape(self, dim: int) -> tuple:
        """Per-node shape with ``"dim"`` replaced by ``dim``."""
        return tuple(dim if s == "dim" else int(s) for s in self.shape)

    def storage_dtype(self, real=np.float64):
        """The array dtype: a float64 spec is stored in the scene's real type ``real``."""
        return np.dtype(real) if np.dtype(self.dtype) == np.float64 else np.dtype(self.dtype)

    def allocate(self, n: int, dim: int, real=np.float64) -> np.ndarray:
        """A new array of ``n`` nodes filled with the default."""
        return np.full((n,) + self.resolve_shape(dim), self.default, dtype=self.storage_dtype(real))
