"""The data boundary for textured files: OBJ + MTL and glTF / GLB in and out.

:func:`read` gives a :class:`TexturedMesh`: one ``vtkPolyData`` and the list
of :class:`Material` its ``"Material Ids"`` cell array indexes. :func:`write`
takes the arrays of a mesh (:class:`Geometry`) and its materials. The
formats themselves live in :mod:`pvtexmap.objfile` and
:mod:`pvtexmap.gltffile`; images go through :mod:`pvtexmap.imagedata`. Only
numpy and vtkmodules are imported (no pyvista).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ._checks import as_choice
from .fileaccess import MAX_PIXELS, FileFormatError, ModelFolder
from .meshdata import polydata
from .names import MATERIAL_IDS, METHODS, WRAPS


@dataclass(eq=False)
class Material:
    """A material of a textured mesh: colour, images and how they are sampled.

    Parameters
    ----------
    name : str
        As the file names it.
    base_color : sequence of 4 float
        RGBA factor in [0, 1] (glTF's ``baseColorFactor``, OBJ's ``Kd`` and
        ``d``); it multiplies the texture.
    texture : (H, W, C) numpy.ndarray, optional
        The base-colour image, row 0 at the top, uint8 or uint16.
    normal_map : (H, W, C) numpy.ndarray, optional
        The tangent-space normal map (OpenGL convention, as glTF stores it).
    normal_scale : float
        glTF's ``normalTexture.scale``: the ``strength`` of
        :func:`pvtexmap.ops.apply_normal_map`.
    method : {"bilinear", "nearest"}
        Texture filter (``"nearest"`` for colour tables).
    wrap : {"repeat", "clamp", "mirror"}
        What lies outside [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.textured import Material
    >>> Material("red", base_color=(1, 0, 0, 1)).base_color
    (1.0, 0.0, 0.0, 1.0)
    """

    name: str = "material"
    base_color: tuple = (1.0, 1.0, 1.0, 1.0)
    texture: np.ndarray | None = None
    normal_map: np.ndarray | None = None
    normal_scale: float = 1.0
    method: str = "bilinear"
    wrap: str = "repeat"

    def __post_init__(self):
        color = np.asarray(self.base_color, dtype=float).ravel()
        if color.size == 3:
            color = np.append(color, 1.0)
        if color.size != 4 or not np.isfinite(color).all():
            raise ValueError(f"material {self.name!r}: base_color must be 3 or 4 numbers in "
                             f"[0, 1], got {self.base_color!r}")
        self.base_color = tuple(float(c) for c in np.clip(color, 0.0, 1.0))
        as_choice(self.method, "method", METHODS)
        as_choice(self.wrap, "wrap", WRAPS)

    def __repr__(self):
        def image(pixels):
            return None if pixels is None else f"<{'x'.join(map(str, np.shape(pixels)))} {np.asarray(pixels).dtype}>"

        return (f"Material(name={self.name!r}, base_color={self.base_color}, "
                f"texture={image(self.texture)}, normal_map={image(self.normal_map)}, "
                f"normal_scale={self.normal_scale:g}, method={self.method!r}, wrap={self.wrap!r})")


class TexturedMesh(NamedTuple):
    """What :func:`read` returns: a mesh and the materials its ``"Material Ids"`` index.

    Attributes
    ----------
    mesh : vtkPolyData or pyvista.PolyData
        Points as the file's vertices (split only where the file gives a
        vertex several texture coordinates or normals), active normals and
        texture coordinates (v up), ``"Tangents"`` + ``"Tangent Handedness"``
        where the file has tangents, and a ``"Material
        Ids"`` cell array when it has several materials or primitives.
    materials : list of Material
    """

    mesh: object
    materials: list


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


class Geometry(NamedTuple):
    """The arrays of a mesh a writer stores.

    Attributes
    ----------
    points : (N, 3) float array
    triangles : (M, 3) int array
    normals : (N, 3) float array or None
    uv : (N, 2) float array or None
        v up (VTK's convention; glTF writers flip it).
    tangents : (N, 4) float32 array or None
        xyz and the handedness w (+1 or -1).
    material_ids : (M,) int array or None
        Index into the materials of each triangle; None: all use material 0.
    """

    points: np.ndarray
    triangles: np.ndarray
    normals: np.ndarray | None = None
    uv: np.ndarray | None = None
    tangents: np.ndarray | None = None
    material_ids: np.ndarray | None = None


class Parsed(NamedTuple):
    """What a format reader hands back: polygons, their arrays and the materials."""

    points: np.ndarray
    offsets: np.ndarray
    connectivity: np.ndarray
    point_arrays: list  # (name, values, role)
    material_ids: np.ndarray | None
    materials: list


def _formats():
    from . import gltffile, objfile

    return {".obj": objfile, ".gltf": gltffile, ".glb": gltffile}


FORMATS = (".obj", ".gltf", ".glb")


def format_module(path, verb):
    """The module that reads or writes ``path`` (by its suffix), or a ValueError naming the
    formats."""
    suffix = Path(path).suffix.lower()
    module = _formats().get(suffix)
    if module is None:
        raise ValueError(
            f"cannot {verb} {str(path)!r} as a textured file: use one of "
            f"{', '.join(FORMATS)}" + ("" if verb == "read" else
                                      " (other formats: mesh.save(), without the images)"))
    return module


def read(path, *, search_paths=(), allow_outside=False, max_pixels=MAX_PIXELS,
         drop_nonfinite=False):
    """Read a textured OBJ (+ MTL), glTF or GLB file.

    The file may come from anyone: the files it names (buffers, images,
    material libraries) are opened only inside its folder and
    ``search_paths`` (see :class:`pvtexmap.fileaccess.ModelFolder`), every
    image is size-checked before it is decoded, and whatever is wrong with
    the file raises a :class:`pvtexmap.FileFormatError` naming the element.

    Parameters
    ----------
    path : str or os.PathLike
        ``.obj`` (its ``mtllib`` and images beside it), ``.gltf`` (with its
        ``.bin`` and images, or embedded) or ``.glb``.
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
                              "folder; pass allow_outside=True to read a link you trust")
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


def write(path, geometry, materials):
    """Write a mesh's arrays and materials as OBJ + MTL + images, glTF or GLB.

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
    try:
        return module.write(Path(path), geometry, list(materials))
    except MemoryError:
        raise ValueError(f"cannot write {str(path)!r}: the mesh needs more memory to write than "
                         "this process can have") from None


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
