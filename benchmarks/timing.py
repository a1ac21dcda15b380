"""The benchmarks' timer: the best wall time of a few runs, beside the last run's result."""

import time


def best_time(function, repeat):
    """``(seconds, result)``: the shortest of ``repeat`` wall times of ``function()``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return min(times), result
