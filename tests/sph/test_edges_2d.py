"""SPH edge kinds vs brute force, 2D (periodic and not)."""
from _edge_cases import make_tests

globals().update(make_tests(2))
