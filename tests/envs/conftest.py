import pytest

from pnd.learn import torch_threads

@pytest.fixture(autouse=True)
def _one_torch_thread():
    with torch_threads(1):
        yield


