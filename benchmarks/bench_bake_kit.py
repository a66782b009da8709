"""Ambient-occlusion baking speed against libigl's Embree ambient occlusion, same process.

Bar: an occlusion bake at 1024 x 1024 with 64 rays per texel from a 300k-triangle
detailed mesh takes at most the time of libigl's Embree ``ambient_occlusion`` on
the texel points (the same points, normals and number of rays). The detailed mesh
is the bumpy sphere of ``bench_bake.py`` (299,536 triangles), the low one its
2k-triangle atlas-mapped copy. These lines are printed:

- ``rays``: :func:`pvtexmap.bake.ambient_occlusion` on the covered texels' points
  on the detailed mesh (the tree built once beforehand, as libigl's
  ``EmbreeIntersector`` overload would be) against
  ``igl.embree.ambient_occlusion(V, F, P, N, 64)`` (which builds its scene per
  call: its build is timed in, and so is ours on a second line);
- ``bake``: the whole ``mesh.texmap.bake_ao(high=..., size=1024, samples=64)``
  (rasterizing, finding each texel's point, the rays, the image) against the
  same libigl call;
- ``cpu``: the processor time of every thread of one call of each (the rays and
  the tree against libigl's call), which the load of other work on the machine
  moves far less than the wall time.

libigl samples its own directions (uniform over the hemisphere) and counts every
hit at any distance; the bake's rays are cosine-weighted and reach the whole
bounding-box diagonal, so the two cast the same number of rays per texel and
their means differ by the weighting only (printed). Both are timed alternately
(best of ``--repeat``). libigl is an optional extra: ``pip install -e ".[bench]"``.

With ``--cycles``, Blender 4.5's Cycles ambient-occlusion bake (``bpy``, CPU, as
many samples, selected-to-active from the detailed mesh onto the coarse one,
two threads) is timed once in a child process (``bpy`` must load its Embree
before anything else does) against one bake here (bar: <= 0.5x).

Run: ``python benchmarks/bench_bake_kit.py [--size 1024] [--samples 64] [--repeat 3]
[--cycles]``
"""

from __future__ import annotations

import sys

if __name__ == "__main__" and "--cycles-child" in sys.argv:
    import bpy  # noqa: F401  (first: Blender's Embree, not another library's)

import argparse
import json
import subprocess
import time

import igl
import igl.embree
import numpy as np
import pyvista as pv

from _timing import interleaved, warm_memory
from bench_bake import detailed_sphere

from pvtexmap.bake import ambient_occlusion, default_max_distance, diagonal, rasterize_uv, \
    texel_values
from pvtexmap.bvh import Bvh
from pvtexmap.names import TEXEL_COVERED


def texel_points(low, high, size):
    """The covered texels' points on ``high`` and its unit normals there, as the bake
    finds them (the ray along the low mesh's normal)."""
    raster = rasterize_uv(low.active_texture_coordinates, low.regular_faces, size, padding=0)
    covered = ((raster.mask & TEXEL_COVERED) > 0).ravel()
    origins = texel_values(raster, low.regular_faces, low.points).reshape(-1, 3)[covered]
    normals = texel_values(raster, low.regular_faces, low.point_normals).reshape(-1, 3)[covered]
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    tree = Bvh(high.points, high.regular_faces, normals=high.point_normals)
    hits = tree.ray_hits(origins, normals, max_distance=default_max_distance(high.points))
    assert (hits.triangle >= 0).all()
    points = origins + hits.distance[:, None] * normals
    corners = high.regular_faces[hits.triangle]
    at = sum(hits.barycentric[:, k, None] * np.asarray(high.point_normals, np.float64)[
        corners[:, k]] for k in range(3))
    return points, at / np.linalg.norm(at, axis=1)[:, None]


def cpu_seconds(func):
    """The processor time (every thread's) of one call of ``func``."""
    start = time.process_time()
    func()
    return time.process_time() - start


def blender_mesh(bpy, name, mesh, uv=None):
    """``mesh`` as a smooth-shaded Blender object (with ``uv`` per point)."""
    faces = mesh.regular_faces
    data = bpy.data.meshes.new(name)
    data.vertices.add(mesh.n_points)
    data.vertices.foreach_set("co", np.asarray(mesh.points, np.float32).ravel())
    data.loops.add(faces.size)
    data.loops.foreach_set("vertex_index", faces.ravel().astype(np.int32))
    data.polygons.add(faces.shape[0])
    data.polygons.foreach_set("loop_start", np.arange(0, faces.size, 3, dtype=np.int32))
    data.polygons.foreach_set("loop_total", np.full(faces.shape[0], 3, np.int32))
    data.polygons.foreach_set("use_smooth", np.ones(faces.shape[0], bool))
    data.update()
    if uv is not None:
        data.uv_layers.new(name="uv").data.foreach_set(
            "uv", np.asarray(uv, np.float32)[faces.ravel()].ravel())
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def cycles_child(size, samples):
    """Time Cycles' AO bake of the detailed sphere onto the coarse one; print JSON."""
    bpy = sys.modules["bpy"]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.render.threads_mode = "FIXED"
    scene.render.threads = 2
    scene.world = bpy.data.worlds.new("world")
    high = detailed_sphere()
    low = pv.Sphere(theta_resolution=32, phi_resolution=33).texmap.atlas()
    scene.world.light_settings.distance = diagonal(high.points)  # every occluder counts
    low_object = blender_mesh(bpy, "low", low, low.active_texture_coordinates)
    high_object = blender_mesh(bpy, "high", high)
    image = bpy.data.images.new("ao", size, size, float_buffer=True)
    material = bpy.data.materials.new("baked")
    material.use_nodes = True
    node = material.node_tree.nodes.new("ShaderNodeTexImage")
    node.image = image
    material.node_tree.nodes.active = node
    low_object.data.materials.append(material)
    for obj in scene.objects:
        obj.select_set(obj is high_object or obj is low_object)
    bpy.context.view_layer.objects.active = low_object
    start = time.perf_counter()
    bpy.ops.object.bake(type="AO", use_selected_to_active=True, cage_extrusion=0.05,
                        max_ray_distance=default_max_distance(high.points), margin=0)
    elapsed = time.perf_counter() - start
    pixels = np.array(image.pixels[:]).reshape(size, size, 4)
    print(json.dumps({"seconds": elapsed,
                      "mean": float(pixels[..., 0][pixels[..., 3] > 0].mean())}))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cycles", action="store_true")
    parser.add_argument("--cycles-child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.cycles_child:
        return cycles_child(args.size, args.samples)
    warm_memory()
    high = detailed_sphere()
    low = pv.Sphere(theta_resolution=32, phi_resolution=33).texmap.atlas()
    points, normals = texel_points(low, high, args.size)
    vertices = np.asarray(high.points, np.float64)
    faces = np.asarray(high.regular_faces, np.int64)
    reach = diagonal(vertices)
    print(f"{high.n_cells} triangles, {len(points)} texels at {args.size}^2, {args.samples} "
          f"rays each ({len(points) * args.samples / 1e6:.1f} M rays)")

    def theirs():
        return igl.embree.ambient_occlusion(vertices, faces, points, normals, args.samples)

    tree = Bvh(vertices, faces)

    def rays():
        return ambient_occlusion(points, normals, tree, samples=args.samples,
                                 max_distance=reach)

    def rays_and_tree():
        return ambient_occlusion(points, normals, Bvh(vertices, faces), samples=args.samples,
                                 max_distance=reach)

    def bake():
        return low.texmap.bake_ao(high=high, size=args.size, samples=args.samples)

    ours_mean = float(rays().visible.mean())
    their_mean = float(1 - theirs().mean())  # libigl gives the occluded fraction
    print(f"mean unoccluded fraction: pvtexmap {ours_mean:.4f} (cosine-weighted), libigl "
          f"{their_mean:.4f} (uniform)")
    for label, ours in (("rays", rays), ("rays + tree", rays_and_tree), ("bake", bake)):
        ours_time, their_time, first = interleaved(ours, theirs, args.repeat)
        print(f"{label:12s} pvtexmap {ours_time:7.3f} s (first {first:.3f} s)   "
              f"libigl embree {their_time:7.3f} s   ratio {ours_time / their_time:.2f}x "
              f"(bar: <= 1x)")
    # on a machine other work keeps busy the wall times swing with its load; the processor
    # time both spend (every thread's) swings far less
    ours_cpu, their_cpu = cpu_seconds(rays_and_tree), cpu_seconds(theirs)
    print(f"{'cpu':12s} pvtexmap {ours_cpu:7.3f} s   libigl embree {their_cpu:7.3f} s   "
          f"ratio {ours_cpu / their_cpu:.2f}x (processor time of all threads)")
    if args.cycles:
        child = subprocess.run([sys.executable, __file__, "--cycles-child", "--size",
                                str(args.size), "--samples", str(args.samples)],
                               capture_output=True, text=True, check=True)
        cycles = json.loads([line for line in child.stdout.splitlines()
                             if line.startswith("{")][-1])
        start = time.perf_counter()
        bake()
        ours_time = time.perf_counter() - start
        print(f"{'cycles':12s} pvtexmap {ours_time:7.3f} s   Blender Cycles AO bake "
              f"{cycles['seconds']:7.3f} s (mean {cycles['mean']:.4f})   ratio "
              f"{ours_time / cycles['seconds']:.2f}x (bar: <= 0.5x)")


if __name__ == "__main__":
    main()
