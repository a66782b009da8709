"""Normal-map baking speed against PyMeshLab, same process.

Bar: ``mesh.texmap.bake_normal_map(high, size=1024)`` from a
300k-triangle detailed sphere onto a 2k-triangle one takes at most 0.2x the time
of PyMeshLab's ``transfer_attributes_to_texture_per_vertex`` (closest point,
object-space vertex normals) on the same meshes at the same size. The detailed
sphere is ``pv.Sphere(theta_resolution=388, phi_resolution=388)`` (299,536
triangles) with bumps pushed out along the normals, the coarse one
``pv.Sphere(theta_resolution=32, phi_resolution=33)`` (1,984 triangles) with an
xatlas atlas and its MikkTSpace frames (``texmap.tangents()``, which a mesh made
for normal mapping has); a second line times a mesh without them, whose frames
the bake computes. Both are timed alternately with PyMeshLab (best of
``--repeat``), and the object-space maps are compared where both wrote a texel.

PyMeshLab is GPL-3 and large, so it is only an optional extra:
``pip install -e ".[bench]"``.

Run: ``python benchmarks/bench_bake.py [--size 1024] [--repeat 5]``
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pymeshlab
import pyvista as pv

from _timing import interleaved, warm_memory

from pvtexmap.imagedata import read_image
from pvtexmap.names import TEXEL_COVERED


def detailed_sphere():
    """The high mesh: a finely tessellated sphere with bumps along its normals."""
    high = pv.Sphere(theta_resolution=388, phi_resolution=388)
    u = high.points / np.linalg.norm(high.points, axis=1)[:, None]
    bumps = np.sin(6 * u[:, 0]) * np.sin(6 * u[:, 1]) * np.sin(6 * u[:, 2])
    high.points = u * (0.5 + 0.03 * bumps)[:, None]
    high.clear_data()  # the sphere's own normals, which compute_normals would keep
    return high.compute_normals(split_vertices=False, auto_orient_normals=True)


def meshlab_mesh(mesh, *, uv=False):
    faces = mesh.regular_faces.astype(np.int32)
    extra = {}
    if uv:
        tcoords = np.asarray(mesh.active_texture_coordinates, np.float64)
        extra["w_tex_coords_matrix"] = tcoords[faces].reshape(-1, 2)
        extra["v_tex_coords_matrix"] = tcoords
    return pymeshlab.Mesh(vertex_matrix=np.asarray(mesh.points, np.float64), face_matrix=faces,
                          v_normals_matrix=np.asarray(mesh.point_normals, np.float64), **extra)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    high = detailed_sphere()
    unmapped = pv.Sphere(theta_resolution=32, phi_resolution=33).texmap.atlas()
    low = unmapped.texmap.tangents()
    print(f"high: {high.n_cells} triangles; low: {low.n_cells} triangles, atlas UVs; "
          f"{args.size}x{args.size} texels")

    meshes = pymeshlab.MeshSet()
    meshes.add_mesh(meshlab_mesh(high), "high")
    meshes.add_mesh(meshlab_mesh(unmapped, uv=True), "low")
    folder = Path(tempfile.mkdtemp())

    def theirs():
        meshes.transfer_attributes_to_texture_per_vertex(
            sourcemesh=0, targetmesh=1, attributeenum="Vertex Normal",
            textname=str(folder / "meshlab.png"), textw=args.size, texth=args.size)

    def ours():
        return low.texmap.bake_normal_map(high, size=args.size)

    ours_t, theirs_t, first = interleaved(ours, theirs, args.repeat)
    ratio = ours_t / theirs_t
    verdict = "meets" if ratio <= 0.2 else "MISSES"
    print(f"bake_normal_map, tangent space {ours_t * 1e3:8.1f} ms (first call {first * 1e3:.0f} ms)"
          f" | PyMeshLab transfer_attributes_to_texture_per_vertex {theirs_t * 1e3:8.1f} ms"
          f" | ratio {ratio:.3f} ({verdict} the 0.2x bar)")
    object_t, theirs_t2, _ = interleaved(
        lambda: low.texmap.bake_normal_map(high, size=args.size, space="object"), theirs,
        args.repeat)
    print(f"bake_normal_map, object space  {object_t * 1e3:8.1f} ms"
          f" | PyMeshLab {theirs_t2 * 1e3:8.1f} ms | ratio {object_t / theirs_t2:.3f}")
    framed_t, theirs_t3, _ = interleaved(
        lambda: unmapped.texmap.bake_normal_map(high, size=args.size), theirs, args.repeat)
    print(f"bake_normal_map, computing the tangents {framed_t * 1e3:8.1f} ms"
          f" | PyMeshLab {theirs_t3 * 1e3:8.1f} ms | ratio {framed_t / theirs_t3:.3f}")

    # PyMeshLab's closest-point search is several times faster on a plain sphere, whose
    # points all lie where the coarse mesh's rays start; ours costs about the same
    plain = pv.Sphere(theta_resolution=388, phi_resolution=388)
    plain_set = pymeshlab.MeshSet()
    plain_set.add_mesh(meshlab_mesh(plain), "high")
    plain_set.add_mesh(meshlab_mesh(unmapped, uv=True), "low")
    plain_t, plain_theirs, _ = interleaved(
        lambda: low.texmap.bake_normal_map(plain, size=args.size),
        lambda: plain_set.transfer_attributes_to_texture_per_vertex(
            sourcemesh=0, targetmesh=1, attributeenum="Vertex Normal",
            textname=str(folder / "plain.png"), textw=args.size, texth=args.size), args.repeat)
    print(f"plain {plain.n_cells}-triangle sphere (no bumps): bake_normal_map "
          f"{plain_t * 1e3:8.1f} ms | PyMeshLab {plain_theirs * 1e3:8.1f} ms | ratio "
          f"{plain_t / plain_theirs:.3f}")

    # how alike the two object-space maps are (rays along the normal vs closest points)
    mine, mask = low.texmap.bake_normal_map(high, size=args.size, space="object",
                                            dtype="float32")
    textures = meshes.mesh(1).textures()
    textures[sorted(textures)[-1]].save(str(folder / "saved.png"))
    image = read_image(folder / "saved.png")[..., :3].astype(np.float64) / 255 * 2 - 1
    both = ((mask & TEXEL_COVERED) > 0) & (np.linalg.norm(image, axis=2) > 0.5)
    for label, candidate in (("as stored", image), ("rows flipped", image[::-1])):
        theirs_n = candidate[both] / np.linalg.norm(candidate[both], axis=1)[:, None]
        angle = np.degrees(np.arccos(np.clip((theirs_n * mine[both]).sum(axis=1), -1, 1)))
        print(f"object-space maps, PyMeshLab's {label}: mean angle {angle.mean():.2f} deg, "
              f"median {np.median(angle):.2f} deg over {both.sum()} texels")


if __name__ == "__main__":
    main()
