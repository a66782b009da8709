"""Timing helpers shared by the benchmark scripts (run them from any folder)."""

from __future__ import annotations

import time

import numpy as np


def best_of(func, repeat):
    """Best wall time of ``repeat`` calls (seconds) after a first, separately timed call.

    Returns ``(best, first)``; the first call (numba compiles, caches warm) is
    reported apart and excluded from the best.
    """
    times = []
    for _ in range(repeat + 1):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times[1:]), times[0]


def interleaved(ours, theirs, repeat):
    """Best times of ``ours`` and ``theirs`` run alternately (so both see the same
    machine load), and the first call of ``ours``: ``(ours, theirs, first)``."""
    start = time.perf_counter()
    ours()
    first = time.perf_counter() - start
    best = [np.inf, np.inf]
    for _ in range(repeat):
        for k, func in enumerate((ours, theirs)):
            start = time.perf_counter()
            func()
            best[k] = min(best[k], time.perf_counter() - start)
    return best[0], best[1], first


def vtk_filter(cls, mesh, **options):
    """A function that runs VTK filter ``cls`` on ``mesh`` with ``SetX(value)`` options."""

    def run():
        alg = cls()
        for name, value in options.items():
            getattr(alg, f"Set{name}")(value)
        alg.SetInputData(mesh)
        alg.Update()
        return alg.GetOutput()

    return run
