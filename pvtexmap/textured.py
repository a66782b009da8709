"""The data boundary for textured files: OBJ + MTL and glTF / GLB in and out.

:func:`read` gives a :class:`TexturedMesh`: one ``vtkPolyData`` and the list
of :class:`Material` its ``"Material Ids"`` cell array indexes. :func:`write`
takes the arrays of a mesh (:class:`Geometry`) and its materials. The
formats themselves live in :mod:`pvtexmap.objfile` and
:mod:`pvtexmap.gltffile`; images go through :mod:`pvtexmap.imagedata`. Only
numpy, vtkmodules and pygltflib are imported (no pyvista).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ._checks import as_choice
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


def read(path):
    """Read a textured OBJ (+ MTL), glTF or GLB file.

    Parameters
    ----------
    path : str or os.PathLike
        ``.obj`` (its ``mtllib`` and images beside it), ``.gltf`` (with its
        ``.bin`` and images, or embedded) or ``.glb``.

    Returns
    -------
    TexturedMesh
        ``mesh`` a vtkPolyData.
    """
    path = Path(path)
    module = format_module(path, "read")
    if not path.is_file():
        raise ValueError(f"textured file {str(path)!r} does not exist")
    parsed = module.read(path)
    cell_arrays = []
    if parsed.material_ids is not None:
        cell_arrays.append((MATERIAL_IDS, np.asarray(parsed.material_ids, np.int32)))
    mesh = polydata(parsed.points, offsets=parsed.offsets, connectivity=parsed.connectivity,
                    point_arrays=parsed.point_arrays, cell_arrays=cell_arrays)
    return TexturedMesh(mesh, parsed.materials)


def write(path, geometry, materials):
    """Write a mesh's arrays and materials as OBJ + MTL + images, glTF or GLB.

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
    """
    return format_module(path, "write").write(Path(path), geometry, list(materials))
