"""The benchmarks' timers: the best wall (and CPU) time of a few runs, beside a run's result."""

import time


def best_time(function, repeat):
    """``(seconds, result)``: the shortest of ``repeat`` wall times of ``function()``."""
    wall, _, result = best_times(function, repeat)
    return wall, result


def best_times(function, repeat):
    """``(wall, cpu, result)``: the shortest wall and the shortest CPU time of ``repeat`` runs.

    CPU time is the process's, summed over its threads (numba's parallel loops included), so
    it counts work rather than waiting; other processes on the machine disturb it less.
    """
    walls, cpus = [], []
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        result = function()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return min(walls), min(cpus), result
