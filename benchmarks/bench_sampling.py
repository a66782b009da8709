"""Texture sampling and normal-map speed, same process.

Bars: bilinear ``pvtexmap.sample_texture`` of 2 million random UVs
from a 2048x2048 RGB image takes at most 0.1x the time of trimesh's
``uv_to_interpolated_color`` on the same UVs and image (given to trimesh as the
PIL image it expects). ``mesh.texmap.apply_normal_map`` on the 2M-point sphere
``pv.Sphere(theta_resolution=1400, phi_resolution=1400)`` is reported with its
peak memory: once as a user calls it on a freshly mapped sphere (tangents are
computed inside) and once on a sphere that already has tangents. Trilinear
``pvtexmap.sampling.sample_volume`` of a rotated, anisotropically spaced
128^3 volume at a million points inside it is timed against
``vtkProbeFilter`` on the same points (both and the ratio printed).

Run: ``python benchmarks/bench_sampling.py [--samples 2000000] [--size 2048]
[--resolution 1400] [--volume 128] [--points 1000000] [--repeat 5]``
"""

from __future__ import annotations

import argparse
import tracemalloc
from pathlib import Path

import numpy as np
import pyvista as pv
from PIL import Image
from trimesh.visual.color import uv_to_interpolated_color
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkFiltersCore import vtkProbeFilter

from _timing import best_of, interleaved, warm_memory

from pvtexmap import sample_texture
from pvtexmap.sampling import sample_volume
from pvtexmap.textures import bumps_normal_map
from pvtexmap.volume import read_volume


def _status_kib(field):
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise KeyError(field)


def peak_memory(func):
    """(result, peak resident-set growth in MiB, peak numpy/Python allocations in MiB).

    The resident-set peak (Linux VmHWM, reset through /proc/self/clear_refs)
    includes VTK's and the kernels' own allocations; tracemalloc sees numpy's.
    """
    Path("/proc/self/clear_refs").write_text("5")  # reset VmHWM to the current RSS
    base = _status_kib("VmRSS")
    tracemalloc.start()
    result = func()
    _, traced = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return result, (_status_kib("VmHWM") - base) / 1024, traced / 2**20


def bench_sampling(args):
    rng = np.random.default_rng(0)
    x = np.linspace(0.0, 8 * np.pi, args.size)
    image = np.stack([127.5 + 127.5 * np.sin(x)[None, :] * np.cos(x)[:, None],
                      127.5 + 127.5 * np.cos(x)[None, :] * np.ones((args.size, 1)),
                      127.5 + 127.5 * np.sin(x)[:, None] * np.ones((1, args.size))],
                     axis=-1).round().astype(np.uint8)  # smooth, so both samplers agree
    pil = Image.fromarray(image)
    uv = rng.random((args.samples, 2))
    ours = sample_texture(image, uv)
    theirs = uv_to_interpolated_color(uv, pil)
    # trimesh scales u by W - 1 instead of using texel centres: the same picture the
    # same way up, shifted by under a texel
    print(f"image {args.size}x{args.size} RGB uint8, {args.samples} random UVs in [0, 1); "
          f"mean |ours - trimesh| = {np.abs(ours - theirs[:, :3]).mean():.2f} of 255")
    ours_t, theirs_t, ours_first = interleaved(lambda: sample_texture(image, uv),
                                               lambda: uv_to_interpolated_color(uv, pil),
                                               args.repeat)
    ratio = ours_t / theirs_t
    verdict = "meets" if ratio <= 0.1 else "MISSES"
    print(f"sample_texture bilinear   {ours_t * 1e3:8.1f} ms (first call {ours_first * 1e3:.0f} ms)"
          f" | trimesh uv_to_interpolated_color {theirs_t * 1e3:8.1f} ms | ratio {ratio:.3f} "
          f"({verdict} the 0.1x bar)")
    for method in ("nearest", "bicubic"):
        t, _ = best_of(lambda m=method: sample_texture(image, uv, method=m), args.repeat)
        print(f"sample_texture {method:10s} {t * 1e3:8.1f} ms")


def bench_volume(args):
    """Trilinear sampling of a world-space volume (rotated, spaced) at random points inside
    it: pvtexmap.sampling.sample_volume against vtkProbeFilter on the same points."""
    grid = pv.ImageData(dimensions=(args.volume,) * 3, spacing=(0.01, 0.02, 0.015),
                        origin=(0.3, -0.2, 0.1))
    angle = 0.4
    grid.direction_matrix = np.array([[np.cos(angle), -np.sin(angle), 0.0],
                                      [np.sin(angle), np.cos(angle), 0.0], [0.0, 0.0, 1.0]])
    grid["field"] = np.random.default_rng(1).random(grid.n_points, dtype=np.float32)
    index = np.random.default_rng(2).uniform(0, args.volume - 1, (args.points, 3))
    points = np.asarray(grid.origin) + (index * grid.spacing) @ np.asarray(
        grid.direction_matrix).T
    cloud = pv.PolyData(points)
    volume = read_volume(grid)

    def ours():
        return sample_volume(volume.values, points, **volume.placement())

    def theirs():
        probe = vtkProbeFilter()
        probe.SetInputData(cloud)
        probe.SetSourceData(grid)
        probe.Update()
        return probe.GetOutput()

    expected = vtk_to_numpy(theirs().GetPointData().GetArray("field"))
    difference = np.abs(ours()[:, 0] - expected).max()
    ours_t, theirs_t, ours_first = interleaved(ours, theirs, args.repeat)
    print(f"volume {args.volume}^3 float32 (rotated, anisotropic spacing), {args.points} "
          f"points inside; max |ours - vtkProbeFilter| = {difference:.1e}")
    print(f"sample_volume trilinear   {ours_t * 1e3:8.1f} ms (first call {ours_first * 1e3:.0f} "
          f"ms) | vtkProbeFilter {theirs_t * 1e3:8.1f} ms | ratio {ours_t / theirs_t:.3f}")


def bench_normal_map(args):
    sphere = pv.Sphere(theta_resolution=args.resolution, phi_resolution=args.resolution)
    mapped = sphere.texmap.spherical()
    normal_map = bumps_normal_map(2048, 1024, bumps=32)
    print(f"mesh: pv.Sphere({args.resolution}, {args.resolution}).texmap.spherical(): "
          f"{mapped.n_points} points, {mapped.n_cells} triangles; normal map 2048x1024")
    with_tangents = mapped.texmap.tangents()
    cases = [("apply_normal_map (computes tangents)", mapped),
             ("apply_normal_map (tangents present)", with_tangents)]
    for label, mesh in cases:
        def run(m=mesh):
            return m.texmap.apply_normal_map(normal_map)

        t, first = best_of(run, max(1, args.repeat // 2))
        result, rss, traced = peak_memory(run)
        print(f"{label:38s} {t * 1e3:8.1f} ms (first call {first * 1e3:.0f} ms) | peak memory "
              f"+{rss:.0f} MiB resident, {traced:.0f} MiB numpy | output {result.n_points} "
              f"points")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2_000_000)
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--resolution", type=int, default=1400)
    parser.add_argument("--volume", type=int, default=128, help="volume side in points")
    parser.add_argument("--points", type=int, default=1_000_000, help="volume samples")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    bench_sampling(args)
    bench_volume(args)
    bench_normal_map(args)


if __name__ == "__main__":
    main()
