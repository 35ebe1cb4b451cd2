import pytest

from pnd.learn import torch_threads


@pytest.fixture(autouse=True)
def _one_torch_thread():
    """Tiny networks: one intra-op thread is fastest and immune to CPU oversubscription."""
    with torch_threads(1):
        yield
