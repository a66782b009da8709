"""Barycentric probe speed against Open3D (Embree) and VTK's cell locators, same process.

Bar: ``pvtexmap.probe.locate`` of 10^6 points near a 300k-triangle surface
takes at most the time of Open3D's ``RaycastingScene.compute_closest_points``
(Embree's point queries) on the same points. The surface is
``pv.Sphere(theta_resolution=388, phi_resolution=388)`` (299,536 triangles)
with bumps; the points are random surface points moved off it by a normal
random offset of 1% of the radius, in random order. Two ratios are printed:
with the tree built in the call (``locate`` builds a :class:`pvtexmap.bvh.Bvh`;
Open3D builds its scene on the first query), and queries alone on a tree and a
scene built before. Both are timed alternately (best of ``--repeat``); Open3D
gets its float32 arrays made outside the timing.

VTK's ``vtkCellLocator`` and ``vtkStaticCellLocator`` have no batched
closest-point query: their ``FindClosestPoint`` is called once per point (one
thread) on ``--vtk-points`` of the points, and the time is reported per 10^6
points, less the time of the same Python loop around a call that does nothing
(so what remains is VTK's own). The last lines
time ``surface_points`` on the texture coordinates ``locate`` found (spherical
coordinates) and the whole ``mesh.texmap.locate`` with its PolyData output.

Open3D is an optional extra: ``pip install -e ".[bench]"``.

Run: ``python benchmarks/bench_probe.py [--points 1000000] [--vtk-points 100000]
[--repeat 3]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import open3d as o3d
import pyvista as pv
from vtkmodules.vtkCommonCore import reference
from vtkmodules.vtkCommonDataModel import vtkCellLocator, vtkStaticCellLocator

from _timing import best_of, interleaved, warm_memory

from pvtexmap.bvh import Bvh
from pvtexmap.probe import UvGrid, locate


def bumpy_sphere():
    mesh = pv.Sphere(theta_resolution=388, phi_resolution=388)
    unit = mesh.points / np.linalg.norm(mesh.points, axis=1)[:, None]
    mesh.points *= (1 + 0.05 * np.sin(12 * unit[:, :1]) * np.cos(10 * unit[:, 1:2]))
    return mesh.texmap.spherical(up="z")


def near_points(points, triangles, n, seed=0):
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, triangles.shape[0], n)
    weights = rng.dirichlet([1, 1, 1], n)
    on = np.einsum("ik,ikd->id", weights, points[triangles[rows]])
    return on + rng.normal(scale=0.005, size=(n, 3))  # 1% of the radius, 0.5


def vtk_rate(mesh, queries, locator_class):
    """The build time, seconds per 10^6 points of ``locator_class``'s closest points (the
    Python loop's own time taken off) and the distances."""
    locator = locator_class()
    locator.SetDataSet(mesh)
    start = time.perf_counter()
    locator.BuildLocator()
    built = time.perf_counter() - start
    rows = queries.tolist()
    closest, cell, sub, d2 = [0.0, 0.0, 0.0], reference(0), reference(0), reference(0.0)
    distances = np.empty(len(rows))

    def nothing(q, closest, cell, sub, d2):
        pass

    loops = []
    for find in (locator.FindClosestPoint, nothing):
        start = time.perf_counter()
        for i, q in enumerate(rows):
            find(q, closest, cell, sub, d2)
            distances[i] = d2
        loops.append(time.perf_counter() - start)
        if find is not nothing:
            found = np.sqrt(distances)
    return built, (loops[0] - loops[1]) * 1e6 / len(rows), found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--vtk-points", type=int, default=50_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    warm_memory()
    mesh = bumpy_sphere()
    points, triangles = np.asarray(mesh.points, np.float64), mesh.regular_faces
    uv = np.asarray(mesh.active_texture_coordinates)
    queries = near_points(points, triangles, args.points)
    print(f"{triangles.shape[0]} triangles, {args.points} points near them")

    vertices = o3d.core.Tensor(points.astype(np.float32))
    indices = o3d.core.Tensor(triangles.astype(np.uint32))
    queries32 = o3d.core.Tensor(queries.astype(np.float32))

    def open3d_scene():
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(vertices, indices)
        return scene

    def theirs_built():
        return open3d_scene().compute_closest_points(queries32)

    ours, theirs, first = interleaved(lambda: locate(points, triangles, queries), theirs_built,
                                      args.repeat)
    print(f"locate, tree built in the call:  pvtexmap {ours:.3f} s (first {first:.3f} s), "
          f"Open3D {theirs:.3f} s, ratio {ours / theirs:.2f}")
    tree, scene = Bvh(points, triangles), open3d_scene()
    scene.compute_closest_points(queries32[:1])  # Open3D builds its BVH on the first query
    ours, theirs, _ = interleaved(lambda: tree.closest_points(queries),
                                  lambda: scene.compute_closest_points(queries32), args.repeat)
    print(f"closest points, prebuilt tree:   pvtexmap {ours:.3f} s, Open3D {theirs:.3f} s, "
          f"ratio {ours / theirs:.2f}")
    found = locate(points, triangles, queries, tcoords=uv)
    answer = scene.compute_closest_points(queries32)
    same = np.mean(answer["primitive_ids"].numpy().astype(np.int64) == found.triangle)
    gap = np.abs(np.linalg.norm(answer["points"].numpy() - queries, axis=1) - found.distance)
    print(f"  same triangle for {same:.2%} of the points (the rest: ties and float32), "
          f"distances within {gap.max():.1e}")

    subset = queries[:args.vtk_points]
    for locator_class in (vtkCellLocator, vtkStaticCellLocator):
        built, per_million, distance = vtk_rate(mesh, subset, locator_class)
        ratio = ours / per_million * 1e6 / args.points
        agree = np.abs(distance - found.distance[:args.vtk_points]).max()
        print(f"{locator_class.__name__}: built in {built:.3f} s, {per_million:.2f} s per 10^6 "
              f"points (one thread, {args.vtk_points} timed); pvtexmap's prebuilt queries "
              f"(all threads) take {ratio:.3f}x that; distances within {agree:.1e}")

    grid = UvGrid(points, triangles, uv)
    best, _ = best_of(lambda: grid.surface_points(found.tcoords), args.repeat)
    built, _ = best_of(lambda: UvGrid(points, triangles, uv), args.repeat)
    print(f"surface_points of {args.points} texture coordinates: {best:.3f} s "
          f"(grid built in {built:.3f} s)")
    best, _ = best_of(lambda: mesh.texmap.locate(queries), args.repeat)
    print(f"mesh.texmap.locate with its PolyData output: {best:.3f} s")


if __name__ == "__main__":
    main()
