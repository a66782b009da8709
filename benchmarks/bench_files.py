"""Textured-file speed: GLB save and read against trimesh, same process.

Bars: ``mesh.texmap.save`` of the 2-million-point sphere
(``pv.Sphere(theta_resolution=1415, phi_resolution=1415)``, mapped, with
tangents) with a 2048x2048 texture and a 2048x2048 normal map to ``.glb``
takes at most the time trimesh takes to export the same mesh and texture to
GLB (trimesh writes no tangents and no normal map); ``pvtexmap.read`` of that
file at most trimesh's ``load`` of it. OBJ save and read are reported.

Run: ``python benchmarks/bench_files.py [--resolution 1415] [--size 2048] [--repeat 5]``
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pyvista as pv
import trimesh
from PIL import Image

from _timing import best_of, interleaved, warm_memory

import pvtexmap
from pvtexmap.textures import bumps_normal_map, checker


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=1415)
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    sphere = pv.Sphere(theta_resolution=args.resolution, phi_resolution=args.resolution)
    mesh = sphere.texmap.spherical(up="z").texmap.tangents()
    texture = checker(args.size, args.size)
    normal_map = bumps_normal_map(args.size, args.size, bumps=32)
    print(f"mesh: {mesh.n_points} points, {mesh.n_cells} triangles, tangents; texture and "
          f"normal map {args.size}x{args.size} RGB")
    folder = Path(tempfile.mkdtemp())
    ours_glb, theirs_glb = folder / "ours.glb", folder / "trimesh.glb"
    exported = trimesh.Trimesh(
        mesh.points, mesh.regular_faces, vertex_normals=mesh["Normals"], process=False,
        visual=trimesh.visual.TextureVisuals(uv=mesh.active_texture_coordinates,
                                             image=Image.fromarray(texture)))

    def save():
        mesh.texmap.save(ours_glb, texture=texture, normal_map=normal_map)

    def export():
        exported.export(theirs_glb)

    ours, theirs, first = interleaved(save, export, args.repeat)
    ratio = ours / theirs
    print(f"save .glb  {ours:6.3f} s (first call {first:.3f} s, "
          f"{ours_glb.stat().st_size / 2**20:.0f} MiB, with TANGENT and the normal map) | "
          f"trimesh export {theirs:6.3f} s "
          f"({theirs_glb.stat().st_size / 2**20:.0f} MiB) | ratio {ratio:.2f} "
          f"({'meets' if ratio <= 1 else 'MISSES'} the 1.0x bar)")
    ours, theirs, first = interleaved(lambda: pvtexmap.read(ours_glb),
                                      lambda: trimesh.load(ours_glb, process=False),
                                      args.repeat)
    ratio = ours / theirs
    print(f"read .glb  {ours:6.3f} s (first call {first:.3f} s) | trimesh load {theirs:6.3f} s "
          f"| ratio {ratio:.2f} ({'meets' if ratio <= 1 else 'MISSES'} the 1.0x bar)")
    back, _ = pvtexmap.read(ours_glb)
    assert np.array_equal(back["Tangents"], mesh["Tangents"])
    repeat = max(1, args.repeat // 2)
    t, first = best_of(lambda: mesh.texmap.save(folder / "ours.obj", texture=texture,
                                                normal_map=normal_map), repeat)
    print(f"save .obj  {t:6.3f} s (first call {first:.3f} s)")
    t, first = best_of(lambda: pvtexmap.read(folder / "ours.obj"), repeat)
    print(f"read .obj  {t:6.3f} s (first call {first:.3f} s) | for scale, VTK's vtkOBJReader "
          f"(a point per face corner): {best_of(lambda: pv.read(folder / 'ours.obj'), 1)[0]:.3f} s")


if __name__ == "__main__":
    main()
