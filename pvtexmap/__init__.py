"""pvtexmap: texture coordinates with real seams, MikkTSpace tangents and normal maps.

The core functions here take and return numpy arrays. Meshes get the same
operations through the PyVista accessor ``mesh.texmap`` (registered through
the ``pyvista.accessors`` entry point), the VTK algorithms in
:mod:`pvtexmap.filters` and the ``pvtexmap`` command line.
"""

from .atlas import Atlas, atlas_charts, atlas_uv
from .meshlab import Decimated, decimate_textured, flatten_uv
from .normalmap import NotANormalMapWarning, decode_normal_map, perturb_normals
from .quality import UVDistortion, UVQuality, uv_distortion, uv_quality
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
    "Atlas",
    "CornerFrames",
    "Decimated",
    "NotANormalMapWarning",
    "Split",
    "TangentFrames",
    "UVDistortion",
    "UVQuality",
    "atlas_charts",
    "atlas_uv",
    "cube_uv",
    "cylindrical_uv",
    "decimate_textured",
    "decode_normal_map",
    "flatten_uv",
    "mikktspace_corners",
    "perturb_normals",
    "planar_uv",
    "sample_texture",
    "spherical_uv",
    "split_points",
    "split_quads",
    "split_seams",
    "tangent_frames",
    "triangle_tangents",
    "uv_distortion",
    "uv_quality",
    "wrap_corners",
]
