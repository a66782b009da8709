"""Flattening open surfaces against Blender's unwrap, same meshes, same process.

Bars: ``mesh.texmap.flatten()`` (LSCM) at most the time of Blender 4.5's LSCM
unwrap (``bpy.ops.uv.unwrap(method="CONFORMAL")``) on the hills
(``pv.ParametricRandomHills()``) and a hemisphere; ``flatten(method="arap")``
at least 20% lower area-distortion p95 than LSCM's on the hills, with an angle
p95 of at most 1.10 (:func:`pvtexmap.uv_quality`).

Blender's time is its unwrap operator alone, in edit mode (the mesh is built
from the arrays and put into edit mode once, outside the timing); pvtexmap's is
the whole accessor call, mesh in, mesh out. Blender's ABF
(``"ANGLE_BASED"``) is timed beside it. The calls alternate, best of
``--repeat``. Needs ``bpy`` (``pip install 'pvtexmap[bench]'``, Python 3.11).

Run: ``python benchmarks/bench_unwrap.py [--repeat 3]``
"""

from __future__ import annotations

import argparse
import contextlib
import os

import numpy as np
import pyvista as pv
from _timing import interleaved, warm_memory

import pvtexmap


def meshes():
    return {
        "hills": pv.ParametricRandomHills().clean(),
        "hemisphere": pv.Sphere(theta_resolution=60, phi_resolution=60, end_phi=90).clean(),
    }


@contextlib.contextmanager
def _quiet():
    """Blender's C code prints to the process's stdout; keep it out of the table."""
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


class Blender:
    """One mesh in Blender's scene, unwrapped on request; its UVs read back."""

    def __init__(self, mesh):
        import bpy

        self.bpy = bpy
        bpy.ops.wm.read_factory_settings(use_empty=True)
        faces = mesh.regular_faces
        data = bpy.data.meshes.new("mesh")
        data.vertices.add(mesh.n_points)
        data.vertices.foreach_set("co", np.asarray(mesh.points, np.float32).ravel())
        data.loops.add(faces.size)
        data.loops.foreach_set("vertex_index", faces.ravel().astype(np.int32))
        data.polygons.add(faces.shape[0])
        data.polygons.foreach_set("loop_start", np.arange(0, faces.size, 3, dtype=np.int32))
        data.polygons.foreach_set("loop_total", np.full(faces.shape[0], 3, np.int32))
        data.update()
        data.uv_layers.new(name="uv")
        self.object = bpy.data.objects.new("mesh", data)
        bpy.context.scene.collection.objects.link(self.object)
        bpy.context.view_layer.objects.active = self.object
        self.object.select_set(True)
        self.faces = faces
        with _quiet():
            bpy.ops.object.mode_set(mode="EDIT")
            bpy.ops.mesh.select_all(action="SELECT")

    def unwrap(self, method):
        with _quiet():
            self.bpy.ops.uv.unwrap(method=method, margin=0.0)

    def uv(self):
        """Per-point texture coordinates (the layout has no seam on an open disc)."""
        bpy = self.bpy
        loops = np.empty(2 * self.faces.size, np.float32)
        with _quiet():
            bpy.ops.object.mode_set(mode="OBJECT")  # edit mode's UVs written to the mesh
            self.object.data.uv_layers["uv"].data.foreach_get("uv", loops)
            bpy.ops.object.mode_set(mode="EDIT")
        uv = np.zeros((self.faces.max() + 1, 2))
        uv[self.faces.ravel()] = loops.reshape(-1, 2)
        return uv


def quality(mesh, uv):
    return pvtexmap.uv_quality(mesh.points, mesh.regular_faces, uv)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    for name, mesh in meshes().items():
        print(f"\n{name}: {mesh.n_points} points, {mesh.n_cells} triangles")
        blender = Blender(mesh)
        lscm_area = None
        for method, theirs_name, label in (("lscm", "CONFORMAL", "LSCM"),
                                           ("arap", "ANGLE_BASED", "ABF")):
            ours, theirs, first = interleaved(
                lambda mesh=mesh, method=method: mesh.texmap.flatten(method=method),
                lambda blender=blender, theirs_name=theirs_name: blender.unwrap(theirs_name),
                args.repeat)
            q = mesh.texmap.flatten(method=method).texmap.uv_quality()
            blender.unwrap(theirs_name)
            b = quality(mesh, blender.uv())
            print(f"  flatten(method={method!r}) {ours:7.4f} s (first call {first:.3f} s) | "
                  f"Blender {label} {theirs:7.4f} s | Blender / pvtexmap {theirs / ours:5.2f}x")
            print(f"    angle p95 {q.angle_p95:.3f} vs {b.angle_p95:.3f}, area p95 "
                  f"{q.area_p95:.3f} vs {b.area_p95:.3f}, flipped {q.mirrored} vs {b.mirrored}")
            if method == "lscm":
                lscm_area = q.area_p95
                verdict = "meets" if ours <= theirs else "MISSES"
                print(f"    ({verdict} the bar: flatten at most Blender's LSCM time)")
            elif name == "hills":
                gain = 1.0 - q.area_p95 / lscm_area
                verdict = "meets" if gain >= 0.20 and q.angle_p95 <= 1.10 else "MISSES"
                print(f"    area p95 {100 * gain:.1f}% below LSCM's, angle p95 {q.angle_p95:.3f} "
                      f"({verdict} the bar: >= 20% with angle p95 <= 1.10)")


if __name__ == "__main__":
    main()
