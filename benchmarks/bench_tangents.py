"""Tangent-frame speed against VTK's C++ ``vtkPolyDataTangents``, same mesh, same process.

Bar (issue: tangents): ``mesh.texmap.tangents()`` on the 2-million-point sphere
with UVs (``pv.Sphere(theta_resolution=1400, phi_resolution=1400).texmap.spherical()``)
takes at most 0.5x the time of ``vtkPolyDataTangents``. The first call (numba
compilation or cache load) is reported separately and excluded; the times are
the best of ``--repeat`` calls of each, alternating (so both see the same
machine), after a memory warm-up (see ``_timing.warm_memory``). Peak memory is the largest traced numpy/Python
allocation during one call (tracemalloc) and the growth of the process's peak
resident set over the first call, both measured before the warm-up.

Run: ``python benchmarks/bench_tangents.py [--resolution 1400] [--repeat 10]``
"""

from __future__ import annotations

import argparse
import resource
import time
import tracemalloc

import pyvista as pv
from _timing import interleaved, vtk_filter, warm_memory
from vtkmodules.vtkFiltersCore import vtkPolyDataTangents


def traced_peak(func):
    """Peak of traced allocations (bytes) during one call."""
    tracemalloc.start()
    func()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=1400)
    parser.add_argument("--repeat", type=int, default=10)
    args = parser.parse_args()
    mesh = pv.Sphere(theta_resolution=args.resolution,
                     phi_resolution=args.resolution).texmap.spherical()
    print(f"mesh: pv.Sphere({args.resolution}, {args.resolution}).texmap.spherical(): "
          f"{mesh.n_points} points, {mesh.n_cells} triangles")
    ours = lambda: mesh.texmap.tangents()  # noqa: E731
    # memory first, before the warm-up below raises the process's peak
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    ours()
    ours_first = time.perf_counter() - start
    rss_growth = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss_before
    ours_peak = traced_peak(ours)
    peer = vtk_filter(vtkPolyDataTangents, mesh)
    start = time.perf_counter()
    peer()
    peer_first = time.perf_counter() - start
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    ours_t, peer_t, _ = interleaved(ours, peer, args.repeat)
    ratio = ours_t / peer_t
    verdict = "meets" if ratio <= 0.5 else "MISSES"
    print(f"mesh.texmap.tangents()  {ours_t * 1e3:8.1f} ms (first call {ours_first * 1e3:.0f} ms)")
    print(f"vtkPolyDataTangents     {peer_t * 1e3:8.1f} ms (first call {peer_first * 1e3:.0f} ms)")
    print(f"ratio {ratio:.2f} ({verdict} the 0.5x bar)")
    out_bytes = mesh.n_points * (3 + 3 + 1) * 4
    print(f"peak traced memory of one tangents() call: {ours_peak / 2**20:.0f} MiB "
          f"(the three output arrays are {out_bytes / 2**20:.0f} MiB); "
          f"process peak RSS grew by {rss_growth / 2**10:.0f} MiB over the first call")


if __name__ == "__main__":
    main()
