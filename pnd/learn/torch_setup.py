"""Torch threading helpers.

Small Q-networks (e.g. the paper's 10-50-50-10 MLP, batch 32) are dominated
by per-operator overhead: intra-op threads give no speed-up, and on an
oversubscribed CPU they can stall for long spin-waits (measured on a
2-core machine: 1.6 s with 1 thread vs. up to 12 s with 2 for the same
2000-step training run).  Nothing here is called automatically; callers opt in.
"""
from __future__ import annotations

import contextlib
from typing import Iterator

import torch

__all__ = ["set_torch_threads", "torch_threads"]


def set_torch_threads(n: int = 1) -> int:
    """Set torch's intra-op thread count to ``n`` (>= 1); returns the previous count."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"set_torch_threads: n must be an integer >= 1, got {n!r}")
    prev = torch.get_num_threads()
    torch.set_num_threads(n)
    return prev


@contextlib.contextmanager
def torch_threads(n: int = 1) -> Iterator[None]:
    """Context manager: run the block with ``n`` intra-op threads, then restore."""
    prev = set_torch_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(prev)
