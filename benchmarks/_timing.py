"""Timing shared by the benchmarks: the best wall time of repeated calls, by
``timeit.repeat`` (``time.perf_counter``; garbage collection left on, as in a real call)."""

import timeit


def best(function, repeats: int = 3) -> float:
    """Best time [s] of ``repeats`` calls of ``function``."""
    return min(timeit.repeat(function, setup="gc.enable()", number=1, repeat=repeats))
