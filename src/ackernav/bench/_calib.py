"""The fixed calibration workload of docs/conventions.md (median of 5 timings, in ms)."""

from __future__ import annotations

import math
import statistics
import time

__all__ = ["calib_ms", "median_ms"]


def _workload() -> float:
    acc = 0.0
    for i in range(200_000):
        acc += math.sin(i * 0.001) * (i % 7)
    return acc


def calib_ms() -> float:
    """Median of 5 timings of the calibration workload, in milliseconds."""
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        _workload()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def median_ms(fn: object, repeats: int = 20, warmup: int = 2) -> float:
    """Median wall time of ``fn()`` over ``repeats`` calls, in milliseconds."""
    assert callable(fn)
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)
