"""The benchmarks' one timer: the best of n runs (the least disturbed by other work)."""

import time


def best_of(n, fn, clock=time.perf_counter):
    """``(seconds, result)``: the shortest of ``n`` runs of ``fn`` and its last result."""
    times, out = [], None
    for _ in range(n):
        t = clock()
        out = fn()
        times.append(clock() - t)
    return min(times), out
