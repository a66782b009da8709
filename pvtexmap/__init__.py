"""pvtexmap: texture coordinates with real seams, MikkTSpace tangents and normal maps.

The core functions here take and return numpy arrays. Meshes get the same
operations through the PyVista accessor ``mesh.texmap`` (registered through
the ``pyvista.accessors`` entry point), the VTK algorithms in
:mod:`pvtexmap.filters` and the ``pvtexmap`` command line.
"""

from .atlas import atlas_uv
from .bake import bake_normals, closest_points, rasterize_uv, ray_hits
from .normalmap import decode_normal_map, encode_normal_map, perturb_normals
from .sampling import sample_texture
from .seams import Split, split_points, split_seams
from .tangents import (
    CornerFrames,
    TangentFrames,
    mikktspace_corners,
    split_quads,
    tangent_frames,
    triangle_tangents,
)
from .uv import cube_uv, cylindrical_uv, planar_uv, spherical_uv, wrap_corners

__version__ = "0.1.0"

__all__ = [
    "CornerFrames",
    "Split",
    "TangentFrames",
    "atlas_uv",
    "bake_normals",
    "closest_points",
    "cube_uv",
    "cylindrical_uv",
    "decode_normal_map",
    "encode_normal_map",
    "mikktspace_corners",
    "perturb_normals",
    "planar_uv",
    "rasterize_uv",
    "ray_hits",
    "sample_texture",
    "spherical_uv",
    "split_points",
    "split_quads",
    "split_seams",
    "tangent_frames",
    "triangle_tangents",
    "wrap_corners",
]
