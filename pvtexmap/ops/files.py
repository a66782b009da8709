"""Writing a mesh with its textures (glTF/GLB, OBJ + MTL)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from .. import textured
from .._checks import OPTION, OptionError, as_name
from ..imagedata import color_table, stored_image
from ..meshdata import Surface
from ..names import DEFAULT_CMAP, HANDEDNESS, MATERIAL_IDS
from ._common import _mikktspace_triangles, _report
from .frames import tangents

__all__ = ["save"]


def _scalar_coordinates(surface, scalars, clim):
    """The scalars ``scalars`` (magnitude of a vector) as texture coordinates: u from
    ``clim`` (the scalars' range by default) to [0, 1], v = 0.5."""
    values = surface.named_array(as_name(scalars, "scalars"))
    if values is None:
        cell = surface.cell_values(scalars) is not None
        raise ValueError(
            f"mesh has no point array {scalars!r}" + ("; it is a cell array: call "
                                                      "mesh.cell_data_to_point_data() first"
                                                      if cell else ""))
    values = np.asarray(values, np.float64)
    if values.ndim == 2:
        values = np.linalg.norm(values, axis=1)
    if not np.isfinite(values).all():
        raise ValueError(f"the scalars {scalars!r} have NaN or infinite values; "
                         "replace them first")
    low, high = (values.min(), values.max()) if clim is None else map(float, clim)
    if not high >= low:
        raise OptionError(f"{OPTION} must be (low, high) with low <= high, got {clim!r}",
                          "clim")
    u = np.clip((values - low) / (high - low), 0.0, 1.0) if high > low else np.zeros_like(values)
    return np.stack([u, np.full_like(u, 0.5)], axis=1).astype(np.float32)


def save(mesh, path, *, texture=None, normal_map=None, occlusion=None, metallic_roughness=None,
         emissive=None, materials=None, scalars=None, cmap=None, clim=None, tcoords=None,
         progress=None):
    """Write a mesh with its textures as glTF (``.glb``, ``.gltf``) or OBJ + MTL (``.obj``).

    Parameters
    ----------
    mesh : vtkPolyData
    path : str or os.PathLike
        The file; its suffix picks the format.
    texture, normal_map : image, optional
        One material's base-colour image and normal map (anything
        :func:`pvtexmap.imagedata.read_image` reads; float images in [0, 1]
        are stored as 16-bit PNG).
    occlusion, metallic_roughness, emissive : image, optional
        The material's ambient occlusion (red channel; a bake's grey image
        works), metallic-roughness (roughness green, metallic blue) and
        emitted colour. One packed ORM image given as both ``occlusion`` and
        ``metallic_roughness`` is stored once. Fields of
        :class:`pvtexmap.textured.Material`.
    materials : list of pvtexmap.textured.Material, optional
        Instead of the images: one material per value of
        the mesh's ``"Material Ids"`` cell array (what :func:`pvtexmap.read`
        returns).
    scalars : str, optional
        Instead of images: colour the mesh by this point array through the
        colour table ``cmap`` ((K, 3) or (K, 4)), written as a K x 1 texture
        sampled nearest and clamped, with the scalar (scaled from ``clim``,
        the scalars' range by default) as u. Every viewer then shows the
        colours VTK's lookup table gives, interpolated across the triangles
        as VTK interpolates scalars before mapping.
    tcoords : str, optional
        The texture-coordinate set to write (the active one by default).

    Returns
    -------
    list of pathlib.Path
        The files written, the mesh file first.

    Notes
    -----
    A glTF file gets ``TANGENT`` from the mesh's ``"Tangents"`` and
    ``"Tangent Handedness"``; with a normal map and no such arrays they are
    computed (:func:`tangents`, which may split points). Triangles only:
    verts and lines are not written.
    """
    path = Path(path)
    textured.format_module(path, "write")  # refuse an unknown format before any work
    images = {name: image for name, image in (
        ("texture", texture), ("normal_map", normal_map), ("occlusion", occlusion),
        ("metallic_roughness", metallic_roughness), ("emissive", emissive)) if image is not None}
    if scalars is not None:
        if images or materials is not None:
            raise OptionError(f"{OPTION} colours the mesh with its own texture; leave out the "
                              "images and materials", "scalars")
        materials = [textured.Material("colormap",
                                       texture=color_table(cmap or DEFAULT_CMAP)[None],
                                       method="nearest", wrap="clamp")]
    elif materials is not None:
        if images:
            raise ValueError(f"give the images either as {', '.join(images)} or inside "
                             "materials, not both")
        _, materials = textured.as_textured_mesh((mesh, materials))
    else:
        materials = [textured.Material("material")]
        vars(materials[0]).update(images)
    _report(progress, 0.05, "reading images")
    # every image checked and stored as uint8/uint16; a new Material, so the caller's is
    # kept; materials listed more than once (primitives sharing one) stay one
    stored = {}
    for m in materials:
        if id(m) not in stored:
            stored[id(m)] = dataclasses.replace(m, **{
                field: stored_image(image, name=f"{m.name} {field.replace('_', ' ')}")
                for field, image in m.images()})
    materials = [stored[id(m)] for m in materials]
    if any(m.normal_map is not None for m in materials) and path.suffix.lower() != ".obj":
        surface = Surface(mesh)
        if surface.point_array("tangents") is None or surface.named_array(HANDEDNESS) is None:
            _report(progress, 0.1, "computing tangents")
            mesh = tangents(mesh, tcoords=tcoords)
    surface = Surface(mesh)
    ids = surface.cell_values(MATERIAL_IDS)
    if ids is not None:
        ids = np.asarray(ids)
        if ids.ndim != 1 or ids.dtype.kind not in "iu" or ids.min() < 0 \
                or ids.max() >= len(materials):
            raise ValueError(f"the {MATERIAL_IDS!r} cell array must hold integers 0.."
                             f"{len(materials) - 1}, one per cell, to index the "
                             f"{len(materials)} material(s)")
    elif len(materials) > 1:
        raise ValueError(f"{len(materials)} materials need a {MATERIAL_IDS!r} cell array "
                         "saying which cell uses which")
    if scalars is not None:
        uv = _scalar_coordinates(surface, scalars, clim)
    elif surface.point_array("tcoords") is not None or tcoords is not None:
        uv = surface.texture_coordinates(tcoords)
    else:
        uv = None
        if any(m.images() for m in materials):
            raise OptionError("images need texture coordinates, and the mesh has none",
                              advice="map")
    frames = None
    if path.suffix.lower() != ".obj" and surface.point_array("tangents") is not None \
            and surface.named_array(HANDEDNESS) is not None:
        frames = np.concatenate([surface.point_array("tangents")[:, :3],
                                 surface.named_array(HANDEDNESS).reshape(-1, 1)], axis=1)
    triangles = surface.triangles if uv is None else _mikktspace_triangles(surface, uv)
    _report(progress, 0.3, "writing")
    geometry = textured.Geometry(surface.points, triangles, surface.point_array("normals"), uv,
                                 frames, ids)
    return textured.write(path, geometry, materials)
