"""The data boundary for textured files: OBJ + MTL, glTF / GLB and PLY in and out.

:func:`read` gives a :class:`TexturedMesh`: one ``vtkPolyData`` and the list
of :class:`Material` its ``"Material Ids"`` cell array indexes. :func:`write`
takes the arrays of a mesh (:class:`Geometry`) and its materials. This module
is the table of formats: it picks :mod:`pvtexmap.objfile`,
:mod:`pvtexmap.gltffile` or :mod:`pvtexmap.plyfile` by the file's suffix. The
formats know nothing of it; they and this module take the types from
:mod:`pvtexmap.texturedtypes` (``Material``, ``Geometry``, ``TexturedMesh`` and
``UdimTiles`` are documented here, as ``pvtexmap.textured.Material`` and so on);
it refuses images on UDIM tiles for the formats without tiles. Images go through
:mod:`pvtexmap.imagedata`. Only numpy and vtkmodules are imported (no
pyvista).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import gltffile, objfile, plyfile, usdfile
from .fileaccess import MAX_PIXELS, FileFormatError, ModelFolder
from .meshdata import polydata
from .names import MATERIAL_IDS
from .texturedtypes import Geometry, Material, TexturedMesh, UdimTiles

__all__ = ["FORMATS", "HOLDS", "UDIM_FORMATS", "Geometry", "Material", "TexturedMesh",
           "UdimTiles", "as_textured_mesh", "format_module", "read", "write"]

# the module that reads and writes each suffix
_FORMATS = {".obj": objfile, ".gltf": gltffile, ".glb": gltffile, ".ply": plyfile,
            **dict.fromkeys(usdfile.SUFFIXES, usdfile)}
FORMATS = tuple(_FORMATS)
# the formats that hold images on UDIM tiles (a <UDIM> token in their file names)
UDIM_FORMATS = (".obj", *usdfile.SUFFIXES)
# what each format keeps of a mesh's point data: the roles it writes
HOLDS = {".glb": ("tcoords", "normals", "tangents"), ".gltf": ("tcoords", "normals", "tangents"),
         ".obj": ("tcoords", "normals"),
         **dict.fromkeys(usdfile.SUFFIXES, ("tcoords", "normals", "tangents"))}


def as_textured_mesh(value, *, alone="mesh.texmap.save(path, texture=...)"):
    """``(mesh, materials)`` from what :func:`read` returns (or any such pair), checked;
    ``alone`` says what to use for a mesh without materials."""
    if not isinstance(value, tuple) or len(value) != 2:
        raise TypeError(f"expected what pvtexmap.read returns, (mesh, materials), got "
                        f"{type(value).__name__}; for a mesh alone use {alone}")
    mesh, materials = value
    materials = list(materials)
    if not materials or not all(isinstance(m, Material) for m in materials):
        raise TypeError("materials must be a non-empty list of pvtexmap.textured.Material")
    return mesh, materials


def format_module(path, verb):
    """The module that reads or writes ``path`` (by its suffix), or a ValueError naming the
    formats."""
    suffix = Path(path).suffix.lower()
    module = _FORMATS.get(suffix)
    if module is None:
        raise ValueError(
            f"cannot {verb} {str(path)!r} as a textured file: use one of "
            f"{', '.join(FORMATS)}" + ("" if verb == "read" else
                                      " (other formats: mesh.save(), without the images)"))
    return module


def read(path, *, search_paths=(), allow_outside=False, max_pixels=MAX_PIXELS,
         drop_nonfinite=False):
    """Read a textured OBJ (+ MTL), glTF, GLB, PLY or USD (usda, usdc, usdz) file.

    The file may come from anyone: the files it names (buffers, images,
    material libraries) are opened only inside its folder and
    ``search_paths`` (see :class:`pvtexmap.fileaccess.ModelFolder`), every
    image is size-checked before it is decoded, and whatever is wrong with
    the file raises a :class:`pvtexmap.FileFormatError` naming the element.

    Parameters
    ----------
    path : str or os.PathLike
        ``.obj`` (its ``mtllib`` and images beside it), ``.gltf`` (with its
        ``.bin`` and images, or embedded), ``.glb`` or ``.ply`` (its
        ``TextureFile`` images beside it).
    search_paths : sequence of str or os.PathLike, optional
        More folders the file's references may name (a shared texture folder).
    allow_outside : bool, default: False
        Trust the file: open what it names wherever it lies (never a URL).
    max_pixels : int, optional
        Refuse an image whose header declares more pixels (default
        :data:`pvtexmap.fileaccess.MAX_PIXELS`, 2**28).
    drop_nonfinite : bool, default: False
        Drop, with a warning that counts them, the faces that use a vertex
        with a NaN or infinite position, normal or texture coordinate,
        instead of refusing the file.

    Returns
    -------
    TexturedMesh
        ``mesh`` a vtkPolyData.

    Raises
    ------
    FileFormatError
        The file (or a buffer it needs) is malformed; the message names the
        file and the element at fault.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from pvtexmap import textured
    >>> path = os.path.join(tempfile.mkdtemp(), "one.obj")
    >>> _ = textured.write(path, textured.Geometry(np.eye(3), np.array([[0, 1, 2]])),
    ...                    [textured.Material("grey")])
    >>> mesh, materials = textured.read(path)
    >>> mesh.GetNumberOfPoints(), materials[0].name
    (3, 'grey')
    """
    path = Path(path)
    module = format_module(path, "read")
    if not path.is_file():
        raise ValueError(f"textured file {str(path)!r} does not exist")
    folder = ModelFolder(path, search_paths=search_paths, allow_outside=allow_outside)
    if not folder.contains(path.resolve()):
        raise FileFormatError(path, f"it is a link to {str(path.resolve())!r}, outside its "
                              "folder", advice="trust_link")
    try:
        parsed = module.read(path, folder=folder, max_pixels=max_pixels,
                             drop_nonfinite=bool(drop_nonfinite))
        cell_arrays = []
        if parsed.material_ids is not None:
            cell_arrays.append((MATERIAL_IDS, np.asarray(parsed.material_ids, np.int32)))
        mesh = polydata(parsed.points, offsets=parsed.offsets, connectivity=parsed.connectivity,
                        point_arrays=parsed.point_arrays, cell_arrays=cell_arrays)
    except MemoryError:
        raise FileFormatError(path, "its mesh needs more memory than this process can have "
                              "(a file that asks for more than it holds?)") from None
    return TexturedMesh(mesh, parsed.materials)


def write(path, geometry, materials, *, compress=None, textures=None, **bits):
    """Write a mesh's arrays and materials as OBJ + MTL + images, glTF, GLB, PLY or USD.

    What would be written is checked before any file is made: NaN or
    infinite points, normals, texture coordinates or tangents, and triangles
    whose point ids are negative or past the points, are refused. Every file
    is written under a temporary name and renamed when complete
    (:func:`pvtexmap.fileaccess.replacing`), so a failed write leaves no half
    file, and saving over the file a mesh was read from works.

    Parameters
    ----------
    path : str or os.PathLike
    geometry : Geometry
    materials : list of Material
        One per material id (at least one).
    compress : {"draco", "meshopt"}, optional
        glTF only: the geometry compressed (see :func:`pvtexmap.gltffile.write`).
    textures : {"ktx2"}, optional
        glTF only: the images as KTX2 (``KHR_texture_basisu``, the ``ktx2`` extra).
    **bits
        ``position_bits``, ``normal_bits``, ``texcoord_bits``: the quantization of
        compressed glTF (:mod:`pvtexmap.gltfcompress`).

    Returns
    -------
    list of pathlib.Path
        The files written (the mesh file first).

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from pvtexmap import textured
    >>> path = os.path.join(tempfile.mkdtemp(), "one.glb")
    >>> points = np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]])
    >>> textured.write(path, textured.Geometry(points, np.array([[0, 1, 2]])),
    ...                [textured.Material()])
    Traceback (most recent call last):
    ...
    ValueError: cannot write '...one.glb': 1 of the 3 points rows hold NaN or inf; ...
    >>> os.path.exists(path)
    False
    """
    module = format_module(path, "write")
    _check_written(path, geometry)
    _check_tiles(path, materials)
    options = {}
    if compress is not None or textures is not None:
        if module is not gltffile:
            raise ValueError(f"cannot write {str(path)!r} compressed: "
                             f"{'compress' if compress is not None else 'textures'} is for .glb "
                             "and .gltf files")
        options = {"compress": compress, "textures": textures, **bits}
    try:
        return module.write(Path(path), geometry, list(materials), **options)
    except MemoryError:
        raise ValueError(f"cannot write {str(path)!r}: the mesh needs more memory to write than "
                         "this process can have") from None


def _check_tiles(path, materials):
    """Refuse images on UDIM tiles for a format that has none (glTF, PLY)."""
    suffix = Path(path).suffix.lower()
    tiled = [f"{m.name!r} {field}" for m in materials for field, image in m.images()
             if isinstance(image, UdimTiles)]
    if tiled and suffix not in UDIM_FORMATS:
        raise ValueError(
            f"cannot write {str(path)!r}: {suffix} has no UDIM tiles, and the images of "
            f"{', '.join(tiled)} are on tiles; save as .obj or .usd, or lay the charts out "
            "on one image (mesh.texmap.repack() without udim) and bake again")


def _check_written(path, geometry):
    """Refuse what would make a file that reads back as nonsense: non-finite values, point
    arrays that do not match the points, triangles past the points."""
    count = np.shape(geometry.points)[0]
    for name in ("points", "normals", "uv", "tangents"):
        values = getattr(geometry, name)
        if values is None:
            continue
        values = np.asarray(values)
        if values.ndim != 2 or values.shape[0] != count:
            raise ValueError(f"cannot write {str(path)!r}: {name} has shape {values.shape}; "
                             f"it needs one row per point ({count})")
        bad = int(np.count_nonzero(~np.isfinite(values).all(axis=1)))
        if bad:
            raise ValueError(f"cannot write {str(path)!r}: {bad} of the {count} {name} rows "
                             "hold NaN or inf; remove those points (mesh.remove_points) or "
                             "repair their values before saving")
    triangles = np.asarray(geometry.triangles)
    if triangles.ndim != 2 or triangles.shape[1] != 3 or triangles.dtype.kind not in "iu":
        raise ValueError(f"cannot write {str(path)!r}: triangles must be an (M, 3) integer "
                         f"array, got shape {triangles.shape} of {triangles.dtype}")
    bad = int(np.count_nonzero(((triangles < 0) | (triangles >= count)).any(axis=1)))
    if bad:
        raise ValueError(f"cannot write {str(path)!r}: {bad} of the {len(triangles)} "
                         f"triangles refer to point ids outside 0..{count - 1}; the "
                         "connectivity does not match the points (remove or repair those "
                         "cells before saving)")
