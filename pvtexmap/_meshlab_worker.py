"""The PyMeshLab filter pvtexmap uses (texture-aware decimation), run in a process of its own.

:mod:`pvtexmap.meshlab` starts this file as a script (``python _meshlab_worker.py``),
writes one task and its arrays to its stdin as an ``.npz`` archive and reads the
result from its stdout the same way. PyMeshLab's C++ filters can abort or crash
the process they run in (failed assertions, out-of-memory aborts), so none of
them runs in the user's. Only numpy and pymeshlab are imported: as a script,
this file is not part of the package.

Exit status: 0 with the result on stdout; 3 when a filter refused the mesh
(its message on stderr); 4 when PyMeshLab cannot be imported.
"""

import io
import sys

import numpy as np

FILTER_REFUSED = 3
NO_PYMESHLAB = 4


def _mesh_set(pymeshlab, mesh):
    mesh_set = pymeshlab.MeshSet(verbose=False)
    mesh_set.add_mesh(mesh)
    return mesh_set


def decimate(pymeshlab, points, triangles, uv, target_faces, quality_threshold, texture_weight,
             preserve_boundary, boundary_weight, optimal_placement, preserve_normal,
             planar_quadric):
    """Texture-aware quadric edge collapse of a mesh whose points are split at UV seams."""
    mesh = pymeshlab.Mesh(vertex_matrix=points, face_matrix=triangles, v_tex_coords_matrix=uv)
    mesh.add_face_custom_scalar_attribute(np.arange(triangles.shape[0], dtype=np.float64),
                                          "pvtexmap_source")
    mesh_set = _mesh_set(pymeshlab, mesh)
    # per-corner texture coordinates (the filter keeps seams through them; built from the
    # points' they also get the texture index the filter requires), then the points that
    # seams split welded back into one surface
    mesh_set.compute_texcoord_transfer_vertex_to_wedge()
    mesh_set.meshing_remove_duplicate_vertices()
    mesh_set.meshing_decimation_quadric_edge_collapse_with_texture(
        targetfacenum=int(target_faces), qualitythr=float(quality_threshold),
        extratcoordw=float(texture_weight), preserveboundary=bool(preserve_boundary),
        boundaryweight=float(boundary_weight), optimalplacement=bool(optimal_placement),
        preservenormal=bool(preserve_normal), planarquadric=bool(planar_quadric))
    out = mesh_set.current_mesh()
    out.compact()
    return {"points": np.array(out.vertex_matrix()), "triangles": np.array(out.face_matrix()),
            "uv": np.array(out.wedge_tex_coord_matrix()),
            "source": np.array(out.face_custom_scalar_attribute_array("pvtexmap_source"))}


def main():
    try:
        import pymeshlab
    except ImportError as error:
        print(error, file=sys.stderr)
        return NO_PYMESHLAB
    with np.load(io.BytesIO(sys.stdin.buffer.read())) as archive:
        args = {key: archive[key] for key in archive.files}
    task = str(args.pop("task"))
    args = {key: value.item() if value.ndim == 0 else value for key, value in args.items()}
    try:
        result = {"decimate": decimate}[task](pymeshlab, **args)
    except pymeshlab.PyMeshLabException as error:
        print(str(error).strip(), file=sys.stderr)
        return FILTER_REFUSED
    buffer = io.BytesIO()
    np.savez(buffer, **result)
    sys.stdout.buffer.write(buffer.getvalue())
    return 0


if __name__ == "__main__":
    sys.exit(main())
