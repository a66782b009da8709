"""pvtexmap: texture coordinates with real seams, MikkTSpace tangents and normal maps.

The core functions here take and return numpy arrays. Meshes get the same
operations through the PyVista accessor ``mesh.texmap`` (registered through
the ``pyvista.accessors`` entry point), the VTK algorithms in
:mod:`pvtexmap.filters` and the ``pvtexmap`` command line.
"""

from ._version import __version__
from .atlas import Atlas, AtlasWarning, atlas_charts, atlas_uv
from .bake import bake_normals, rasterize_uv
from .bvh import closest_points, ray_hits
from .camerafile import save_camera
from .fileaccess import MAX_PIXELS as _MAX_PIXELS
from .fileaccess import FileFormatError
from .memory import MemoryCache, memory_cache
from .flatten import FlattenWarning, flatten_uv
from .meshlab import Decimated, decimate_textured
from .normalmap import NotANormalMapWarning, decode_normal_map, encode_normal_map, perturb_normals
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
from .textures import normal_map_from_height
from .uv import cube_uv, cylindrical_uv, planar_uv, spherical_uv, wrap_corners


def read(path, *, search_paths=(), allow_outside=False, max_pixels=_MAX_PIXELS,
         drop_nonfinite=False):
    """Read a textured mesh file: OBJ (+ MTL and images), glTF or GLB.

    Files from anyone are safe to read: what the file names (buffers,
    images, material libraries) is opened only inside its folder and
    ``search_paths``, never from a network; images are decoded only after
    their declared size is checked; a malformed file raises a
    :class:`FileFormatError` naming the file and the element at fault (see
    the "Files from strangers" section of the file formats page).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.obj``, ``.gltf`` or ``.glb`` file.
    search_paths : sequence of str or os.PathLike, optional
        More folders the file may take images and buffers from.
    allow_outside : bool, default: False
        Trust the file: open what it names wherever it lies.
    max_pixels : int, default: 2**28
        Refuse an image whose header declares more pixels (width x height).
    drop_nonfinite : bool, default: False
        Drop the faces that use a vertex with a NaN or infinite position,
        normal or texture coordinate (with a warning that counts them)
        instead of refusing the file.

    Returns
    -------
    pvtexmap.textured.TexturedMesh
        ``(mesh, materials)``: ``mesh`` a ``pyvista.PolyData`` whose points
        are the file's vertices (split only where the file gives a vertex
        several texture coordinates or normals, ``vtkOriginalPointIds``
        naming the file vertex), with the file's normals, texture coordinates
        (v up), tangents (``"Tangents"``, ``"Tangent Handedness"``) and, for
        several materials or primitives, a ``"Material Ids"`` cell array;
        ``materials`` the :class:`pvtexmap.textured.Material` of each id,
        with its colour and images (arrays, row 0 at the top).

    Raises
    ------
    FileFormatError
        The file is malformed (a ``ValueError``).

    Examples
    --------
    >>> import pvtexmap
    >>> mesh, materials = pvtexmap.read("model.glb")  # doctest: +SKIP
    >>> mesh.plot(texture=materials[0].texture)  # doctest: +SKIP
    >>> pvtexmap.read("upload.gltf", search_paths=["textures"])  # doctest: +SKIP
    """
    import pyvista

    from . import textured

    result = textured.read(path, search_paths=search_paths, allow_outside=allow_outside,
                           max_pixels=max_pixels, drop_nonfinite=drop_nonfinite)
    return textured.TexturedMesh(pyvista.wrap(result.mesh), result.materials)


def save(textured_mesh, path, *, progress=None):
    """Write what :func:`read` returned (or any ``(mesh, materials)``) as OBJ, glTF or GLB.

    See ``mesh.texmap.save`` for what each format gets; ``mesh.texmap.save``
    also takes images and scalar colours directly.

    Parameters
    ----------
    textured_mesh : pvtexmap.textured.TexturedMesh or (mesh, materials)
    path : str or os.PathLike
        ``.obj``, ``.gltf`` or ``.glb``.

    Returns
    -------
    list of pathlib.Path
        The files written, the mesh file first.

    Examples
    --------
    >>> import pvtexmap
    >>> pvtexmap.save(pvtexmap.read("model.obj"), "model.glb")  # doctest: +SKIP
    """
    from . import ops
    from .textured import as_textured_mesh

    mesh, materials = as_textured_mesh(textured_mesh)
    return ops.save(mesh, path, materials=materials, progress=progress)

__all__ = [
    "Atlas",
    "AtlasWarning",
    "CornerFrames",
    "Decimated",
    "FileFormatError",
    "FlattenWarning",
    "MemoryCache",
    "NotANormalMapWarning",
    "Split",
    "TangentFrames",
    "UVDistortion",
    "UVQuality",
    "__version__",
    "atlas_charts",
    "atlas_uv",
    "bake_normals",
    "closest_points",
    "cube_uv",
    "cylindrical_uv",
    "decimate_textured",
    "decode_normal_map",
    "encode_normal_map",
    "flatten_uv",
    "memory_cache",
    "mikktspace_corners",
    "normal_map_from_height",
    "perturb_normals",
    "planar_uv",
    "rasterize_uv",
    "ray_hits",
    "read",
    "sample_texture",
    "save",
    "save_camera",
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
