"""Timing helpers shared by the benchmark scripts (run them from any folder)."""

from __future__ import annotations

import time

import numpy as np


def warm_memory(mib=1024):
    """Touch and free ``mib`` MiB so the timed calls get memory the machine has backed.

    On a virtual machine that hands idle guest memory back to its host, the
    first touch of such memory costs far more than the kernel's page zeroing
    (measured here: 48 MB first touched in 80-190 ms instead of 6 ms), and a
    process that happens to get it runs every call that slowly, whichever
    library it times. Call once before timing; returns the seconds it took.
    """
    start = time.perf_counter()
    block = np.ones(mib * 2**20 // 8)
    del block
    return time.perf_counter() - start


def best_of(func, repeat):
    """Best wall time of ``repeat`` calls (seconds) after a first, separately timed call.

    Returns ``(best, first)``; the first call (caches and memory warm up) is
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
