"""Settings of the whole test session."""
import os

# The "pnd: compiling kernels ..." notice (pnd.solver.compile_notice) would land in the stderr that tests
# of the command line read; tests/test_cli.py checks the notice itself in processes of its own.
os.environ.setdefault("PND_QUIET", "1")


def pytest_collection_modifyitems(config, items):
    """The ``slow`` tests first (stable otherwise): on worker processes (pytest-xdist) the longest one, the
    tiny tube's DQN training, then starts at once and the other worker takes the rest, instead of starting
    last and running alone."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
