"""Tangent-frame speed against VTK's C++ ``vtkPolyDataTangents``, same mesh, same process.

Bars: ``mesh.texmap.tangents()`` takes at most 0.5x the time of
``vtkPolyDataTangents`` on the 2-million-point sphere
``pv.Sphere(theta_resolution=1400, phi_resolution=1400)`` in two cases:

- with pvtexmap's spherical UVs (``mesh.texmap.spherical()``: seams split,
  one chart, no point needs a second frame);
- with the UVs of VTK's default ``vtkTextureMapToSphere`` (``PreventSeam``
  on: u runs 0 -> 1 -> 0 around the sphere, so half of it is a mirrored chart
  and the frames split along two meridians).

The first call is reported separately and excluded; the times are the best of
``--repeat`` calls of each, alternating (so both see the same machine), after
a memory warm-up (see ``_timing.warm_memory``). pvtexmap's memory cache
(:mod:`pvtexmap.memory`) is on, as it is by default, so each call reuses the
blocks the outputs of the one before freed; the mirrored case is then timed
again with the cache off (``pvtexmap.memory_cache(0)``), and the cache's
state is printed. Peak memory (spherical UVs) is
the largest traced numpy/Python allocation during one call (tracemalloc) and
the growth of the process's peak resident set over the first call, both
measured before the warm-up.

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
from vtkmodules.vtkFiltersTexture import vtkTextureMapToSphere

import pvtexmap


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
    sphere = pv.Sphere(theta_resolution=args.resolution, phi_resolution=args.resolution)
    ours_uv = sphere.texmap.spherical()
    vtk_uv = pv.wrap(vtk_filter(vtkTextureMapToSphere, sphere, AutomaticSphereGeneration=True)())
    print(f"mesh: pv.Sphere({args.resolution}, {args.resolution}): {ours_uv.n_points} points "
          f"(pvtexmap's spherical UVs) / {vtk_uv.n_points} (vtkTextureMapToSphere's), "
          f"{ours_uv.n_cells} triangles")
    # memory first, before the warm-up below raises the process's peak
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    ours_uv.texmap.tangents()
    first = time.perf_counter() - start
    rss_growth = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss_before
    peak = traced_peak(lambda: ours_uv.texmap.tangents())
    print(f"first call in this process: {first * 1e3:.0f} ms")
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    for label, mesh in (("spherical UVs", ours_uv),
                        ("vtkTextureMapToSphere UVs (mirrored)", vtk_uv)):
        ours_t, peer_t, _ = interleaved(lambda m=mesh: m.texmap.tangents(),
                                        vtk_filter(vtkPolyDataTangents, mesh), args.repeat)
        ratio = ours_t / peer_t
        verdict = "meets" if ratio <= 0.5 else "MISSES"
        split = mesh.texmap.tangents().n_points - mesh.n_points
        print(f"{label}: mesh.texmap.tangents() {ours_t * 1e3:6.1f} ms ({split} points split) "
              f"| vtkPolyDataTangents {peer_t * 1e3:6.1f} ms | ratio {ratio:.2f} "
              f"({verdict} the 0.5x bar)")
    cache = pvtexmap.memory_cache()
    print(f"memory cache: {cache.held / 2**20:.0f} MiB of freed blocks held "
          f"(limit {cache.limit / 2**20:.0f} MiB)")
    limit = pvtexmap.memory_cache(0).limit
    ours_t, peer_t, _ = interleaved(lambda: vtk_uv.texmap.tangents(),
                                    vtk_filter(vtkPolyDataTangents, vtk_uv), args.repeat)
    pvtexmap.memory_cache(limit)
    print(f"mirrored UVs with the memory cache off: mesh.texmap.tangents() {ours_t * 1e3:6.1f} ms "
          f"| vtkPolyDataTangents {peer_t * 1e3:6.1f} ms | ratio {ours_t / peer_t:.2f}")
    out_bytes = ours_uv.n_points * (3 + 3 + 1) * 4
    print(f"peak traced memory of one tangents() call: {peak / 2**20:.0f} MiB "
          f"(the three output arrays are {out_bytes / 2**20:.0f} MiB); "
          f"process peak RSS grew by {rss_growth / 2**10:.0f} MiB over the first call")


if __name__ == "__main__":
    main()
