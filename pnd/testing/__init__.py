"""Testing helpers: the generic golden-file tester of edge kinds (:mod:`pnd.testing.golden`)."""
from pnd.testing.golden import VARIANTS, GoldenScene, State, check_golden, random_positions

__all__ = ["check_golden", "GoldenScene", "State", "VARIANTS", "random_positions"]
