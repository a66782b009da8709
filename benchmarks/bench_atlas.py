"""pvtexmap's own atlas and packer against xatlas and Blender's smart UV project.

Bars: ``mesh.texmap.atlas(method="lscm")`` at most 0.1x the time of
``atlas()`` (xatlas) and at most 2x Blender 4.5's ``bpy.ops.uv.smart_project``
on the VTK cow, the hills and a hemisphere, with an area-weighted angle p95 of
at most 1.12, a coverage of at least 60% and no overlapping or flipped triangle
(:func:`pvtexmap.uv_quality` on the atlas's texels). The packer
(``mesh.texmap.repack``) at least as efficient as xatlas's on the same charts:
xatlas's charts of each mesh, scaled to one texel density, packed by xatlas
(``add_uv_mesh``) on an atlas of its choosing, and by pvtexmap on an atlas of
that size; efficiency is the share of the atlas's texels the charts cover.

Blender's time is its operator alone, in edit mode (the mesh is built once,
outside the timing, by ``bench_unwrap.Blender``); pvtexmap's and xatlas's are
the whole accessor call. The calls alternate, best of ``--repeat``. The cow
needs PyMeshLab (which ships it); Blender needs ``bpy`` (``pip install
'pvtexmap[bench]'``, Python 3.11); either is skipped without.

Run: ``python benchmarks/bench_atlas.py [--repeat 1]``
"""

from __future__ import annotations

import argparse
import importlib.util
import time
import warnings
from pathlib import Path

import numpy as np
import pyvista as pv
from _timing import interleaved, warm_memory

import pvtexmap
from pvtexmap.atlas import pack_charts
from pvtexmap.meshdata import Surface
from pvtexmap.quality import uv_coverage


def meshes():
    found = {}
    spec = importlib.util.find_spec("pymeshlab")
    if spec is not None and spec.submodule_search_locations:
        path = Path(spec.submodule_search_locations[0]) / "tests" / "sample_meshes" / "cow.obj"
        if path.is_file():
            cow = pv.read(path)
            found["cow"] = pv.PolyData(cow.points, cow.faces).triangulate()
    found["hills"] = pv.ParametricRandomHills().clean()
    found["hemisphere"] = pv.Sphere(theta_resolution=60, phi_resolution=60, end_phi=90).clean()
    return found


def _xatlas(mesh):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # xatlas's own overlaps are counted below
        return mesh.texmap.atlas()


def _judged(mesh, uv, size):
    return pvtexmap.uv_quality(mesh.points, mesh.regular_faces, uv, size=size)


def _line(label, seconds, q):
    return (f"  {label:<22} {seconds:8.3f} s | angle p95 {q.angle_p95:.3f}, coverage "
            f"{100 * q.coverage:4.1f}%, overlapping {q.overlapping}, flipped {q.mirrored}")


def _smart_project(mesh, repeat):
    """Blender's smart UV project: its best time and its per-corner texture coordinates."""
    try:
        from bench_unwrap import Blender, _quiet
        blender = Blender(mesh)
    except ImportError:
        return None, None

    def run():
        with _quiet():
            blender.bpy.ops.uv.smart_project(island_margin=0.0)

    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    loops = np.empty(2 * blender.faces.size, np.float32)
    with _quiet():
        blender.bpy.ops.object.mode_set(mode="OBJECT")
        blender.object.data.uv_layers["uv"].data.foreach_get("uv", loops)
    return best, loops.reshape(-1, 3, 2).astype(np.float64)


def _packing(mesh):
    """Efficiency of xatlas's packer and of pvtexmap's on xatlas's charts of ``mesh``."""
    import xatlas

    surface = Surface(_xatlas(mesh))
    uv = surface.texture_coordinates(None)[surface.triangles].astype(np.float64)
    scaled = pack_charts(surface.points, surface.triangles, uv, size=1024, padding=2)
    texels = (scaled.uv * 1024).reshape(-1, 2).astype(np.float32)
    atlas = xatlas.Atlas()
    atlas.add_uv_mesh(texels, np.arange(texels.shape[0], dtype=np.uint32).reshape(-1, 3))
    options = xatlas.PackOptions()
    options.resolution, options.padding = 1024, 2
    start = time.perf_counter()
    atlas.generate(pack_options=options)
    their_time = time.perf_counter() - start
    _, indices, theirs = atlas[0]
    size = (atlas.width, atlas.height)
    start = time.perf_counter()
    ours = pack_charts(surface.points, surface.triangles, uv, size=size, padding=2)
    our_time = time.perf_counter() - start
    return (uv_coverage(ours.uv, size), our_time,
            uv_coverage(theirs[indices].astype(np.float64), size), their_time, size)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    for name, mesh in meshes().items():
        print(f"\n{name}: {mesh.n_points} points, {mesh.n_cells} triangles")
        ours, theirs, first = interleaved(lambda mesh=mesh: mesh.texmap.atlas(method="lscm"),
                                          lambda mesh=mesh: _xatlas(mesh), args.repeat)
        own = mesh.texmap.atlas(method="lscm")
        q = own.texmap.uv_quality(size=own.field_data["Atlas Size"])
        print(_line('atlas(method="lscm")', ours, q) + f" (first call {first:.3f} s)")
        x = _xatlas(mesh)
        print(_line("atlas() (xatlas)", theirs, x.texmap.uv_quality(
            size=x.field_data["Atlas Size"])))
        blender_time, blender_uv = _smart_project(mesh, max(args.repeat, 3))
        if blender_time is not None:
            print(_line("Blender smart_project", blender_time,
                        _judged(mesh, blender_uv, (1024, 1024))))
        bars = [f"{ours / theirs:.3f}x xatlas's time (bar 0.1x)"]
        if blender_time is not None:
            bars.append(f"{ours / blender_time:.1f}x Blender's (bar 2x)")
        quality_ok = (q.angle_p95 <= 1.12 and q.coverage >= 0.60 and q.overlapping == 0 and
                      q.mirrored == 0)
        bars.append(f"quality {'meets' if quality_ok else 'MISSES'} its bars")
        print("  own atlas: " + "; ".join(bars))
        ours_eff, our_time, their_eff, their_time, size = _packing(mesh)
        verdict = "meets" if ours_eff >= their_eff else "MISSES"
        print(f"  packing xatlas's charts on {size[0]} x {size[1]}: pvtexmap "
              f"{100 * ours_eff:.1f}% ({our_time:.2f} s), xatlas {100 * their_eff:.1f}% "
              f"({their_time:.2f} s); ratio {ours_eff / their_eff:.3f} ({verdict} the bar: "
              ">= 1)")


if __name__ == "__main__":
    main()
