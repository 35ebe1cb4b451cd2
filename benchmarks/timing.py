"""Timing helpers: medians of repeated runs, thread control."""
from __future__ import annotations

import statistics
import time


def median_time(fn, repeat=5, number=1, warmup=1):
    """Median seconds per call of ``fn`` over ``repeat`` samples of ``number`` calls (after ``warmup`` calls)."""
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - t0) / number)
    return statistics.median(samples)


def set_threads(n):
    import numba

    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    return numba.get_num_threads()
