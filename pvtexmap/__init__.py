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
from .names import TCOORDS
from .normalmap import (NotANormalMapWarning, decode_normal_map, encode_normal_map,
                        height_from_normal_map, perturb_normals)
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
from .texturedtypes import MaterialWarning
from .textures import normal_map_from_height
from .uv import cube_uv, cylindrical_uv, planar_uv, spherical_uv, wrap_corners
from .viewer import view


def read(path, *, search_paths=(), allow_outside=False, max_pixels=_MAX_PIXELS,
         drop_nonfinite=False):
    """Read a textured mesh file: OBJ (+ MTL and images), glTF, GLB, PLY (+ its textures) or USD.

    Files from anyone are safe to read: what the file names (buffers,
    images, material libraries) is opened only inside its folder and
    ``search_paths``, never from a network; images are decoded only after
    their declared size is checked; a malformed file raises a
    :class:`FileFormatError` naming the file and the element at fault (see
    the "Files from strangers" section of the file formats page).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.obj``, ``.gltf``, ``.glb``, ``.ply`` or ``.usd``/``.usda``/``.usdc``/``.usdz``
        file (USD needs the ``usd`` extra).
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


def save(textured_mesh, path, *, compress=None, position_bits=None, normal_bits=None,
         texcoord_bits=None, textures=None, progress=None):
    """Write what :func:`read` returned (or any ``(mesh, materials)``): OBJ, glTF, GLB, PLY, USD.

    See ``mesh.texmap.save`` for what each format gets; ``mesh.texmap.save``
    also takes images and scalar colours directly.

    Parameters
    ----------
    textured_mesh : pvtexmap.textured.TexturedMesh or (mesh, materials)
        ``mesh`` may be a list of meshes or a ``pyvista.MultiBlock`` (sharing
        one atlas, as :func:`atlas_many` maps them): one file, with one
        material for all of them or one each.
    path : str or os.PathLike
        ``.obj``, ``.gltf``, ``.glb``, ``.ply``, ``.usd``, ``.usda``, ``.usdc`` or ``.usdz``.
    compress : {"draco", "meshopt"}, optional
        glTF only: the geometry compressed, quantized by ``position_bits``,
        ``normal_bits`` and ``texcoord_bits`` (14, 10 and 12 by default; see
        :mod:`pvtexmap.gltfcompress` for the error each promises).
    position_bits, normal_bits, texcoord_bits : int, optional
    textures : {"ktx2"}, optional
        glTF only: the images as KTX2 (``KHR_texture_basisu``, the ``ktx2``
        extra), lossy and several times smaller.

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
    return ops.save(mesh, path, materials=materials, compress=compress,
                    position_bits=position_bits, normal_bits=normal_bits,
                    texcoord_bits=texcoord_bits, textures=textures, progress=progress)


def atlas_many(meshes, *, size=1024, padding=2, texel_density=None, rotate=True, udim=False,
               unwrap=True, tcoords=None, name=TCOORDS):
    """One UV atlas shared by several meshes: every mesh's charts in one image.

    Each mesh gets its own charts (cut by xatlas, or with ``unwrap=False`` the
    islands of its own texture coordinates), and all of them are packed
    together at one texel density (texels per unit of surface length, equal on
    every chart of every mesh) by :func:`pvtexmap.atlas.pack_charts`: no two
    charts overlap, none is mirrored, so a scene bakes into one image and
    exports as one material.

    Parameters
    ----------
    meshes : sequence of pyvista.PolyData (or vtkPolyData), or pyvista.MultiBlock
        The surfaces (a MultiBlock's blocks, nested ones included).
    size : int or (int, int), default: 1024
        Width and height of the image (of every UDIM tile) in texels.
    padding : int, default: 2
        Free texels kept between any two charts.
    texel_density : float, optional
        Texels per unit of surface length; by default the largest at which
        every chart fits one image.
    rotate : bool, default: True
        Let charts turn by quarter turns where they pack tighter so.
    udim : bool, default: False
        Spread the charts over UDIM tiles at ``texel_density``.
    unwrap : bool, default: True
        Cut every mesh into charts anew (xatlas); off, keep each mesh's own
        charts (the islands of its texture coordinates ``tcoords``).
    tcoords : str, optional
        With ``unwrap=False``: the texture-coordinate set whose charts are
        packed (the active one by default).
    name : str, default: "Texture Coordinates"
        Name of the texture-coordinate array written, the active one.

    Returns
    -------
    list of pyvista.PolyData, or pyvista.MultiBlock
        A new mesh per input (a MultiBlock of the same shape for a
        MultiBlock; without PyVista, a list of ``vtkPolyData``), each with
        the shared atlas's texture coordinates, the chart of every triangle
        as ``"Chart Ids"`` (numbered across all the meshes) and the image
        size as the field data ``"Atlas Size"``.

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvtexmap
    >>> small, large = pv.Sphere(radius=0.5), pv.Cube().triangulate()
    >>> mapped = pvtexmap.atlas_many([small, large], size=256)
    >>> [int(m.field_data["Atlas Size"][0]) for m in mapped]
    [256, 256]
    >>> charts = [set(m["Chart Ids"].tolist()) for m in mapped]
    >>> charts[0].isdisjoint(charts[1])
    True
    """
    from . import ops
    from .meshdata import leaves as _leaves

    multiblock = hasattr(meshes, "GetNumberOfBlocks")
    leaves = _leaves(meshes) if multiblock else [((k,), mesh) for k, mesh in enumerate(meshes)]
    result = ops.unwrap.atlas_many([mesh for _, mesh in leaves], size=size, padding=padding,
                                   texel_density=texel_density, rotate=rotate, udim=udim,
                                   unwrap=unwrap, tcoords=tcoords, name=name)
    try:
        import pyvista
    except ImportError:  # in ParaView's Python: a list of vtkPolyData
        return result
    if not multiblock:
        return [pyvista.wrap(mesh) for mesh in result]
    out = pyvista.wrap(meshes).copy()  # the MultiBlock's shape, each leaf replaced
    for (path, _), mesh in zip(leaves, result):
        parent = out
        for index in path[:-1]:
            parent = parent[index]
        parent.replace(path[-1], pyvista.wrap(mesh))  # keeps the block's name
    return out


__all__ = [
    "Atlas",
    "AtlasWarning",
    "CornerFrames",
    "Decimated",
    "FileFormatError",
    "FlattenWarning",
    "MaterialWarning",
    "MemoryCache",
    "NotANormalMapWarning",
    "Split",
    "TangentFrames",
    "UVDistortion",
    "UVQuality",
    "__version__",
    "atlas_charts",
    "atlas_many",
    "atlas_uv",
    "bake_normals",
    "closest_points",
    "cube_uv",
    "cylindrical_uv",
    "decimate_textured",
    "decode_normal_map",
    "encode_normal_map",
    "flatten_uv",
    "height_from_normal_map",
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
    "view",
    "wrap_corners",
]
