"""The types of a textured file, shared by every format and by :mod:`pvtexmap.textured`.

:class:`Material` (colour, images, sampling), :class:`Geometry` (the arrays a
writer stores), :class:`Parsed` (what a format reader hands back) and
:class:`TexturedMesh` (what :func:`pvtexmap.textured.read` returns). The
formats (:mod:`pvtexmap.objfile`, :mod:`pvtexmap.gltffile`) import these
from here, and :mod:`pvtexmap.textured`, which picks a format by the file's
suffix, imports the formats: never the reverse. Only numpy is imported.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ._checks import as_choice
from .names import METHODS, WRAPS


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
            if pixels is None:
                return None
            return f"<{'x'.join(map(str, np.shape(pixels)))} {np.asarray(pixels).dtype}>"

        return (f"Material(name={self.name!r}, base_color={self.base_color}, "
                f"texture={image(self.texture)}, normal_map={image(self.normal_map)}, "
                f"normal_scale={self.normal_scale:g}, method={self.method!r}, wrap={self.wrap!r})")


class TexturedMesh(NamedTuple):
    """What :func:`pvtexmap.textured.read` returns: a mesh and the materials its
    ``"Material Ids"`` index.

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
