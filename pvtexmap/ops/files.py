"""Writing a mesh with its textures (glTF/GLB, OBJ + MTL)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from .. import textured
from .._checks import OPTION, OptionError, as_name
from ..imagedata import read_texture_1d, stored_image
from ..meshdata import Surface, array_names, joined, mesh_list
from ..names import DEFAULT_CMAP, HANDEDNESS, MATERIAL_IDS
from ..sampling import as_texture
from ..texturedtypes import tilewise
from ._common import _mikktspace_triangles, _report
from .mapping import scalar_coordinates
from .frames import tangents

__all__ = ["save"]


def _one_dimensional(mesh, tcoords):
    """Whether the texture coordinates to write are 1-component (u of a 1-D texture)."""
    surface = Surface(mesh)
    if surface.point_array("tcoords") is None and tcoords is None:
        return False
    return surface.texture_coordinates(tcoords, components=None).shape[1] == 1


def _texture_1d(texture, name):
    """A 1-D texture (anything :func:`pvtexmap.imagedata.read_texture_1d` reads) as the
    (1, N, C) image of height 1 a file stores."""
    return as_texture(read_texture_1d(texture, name=name), 1, name)[0]


def _parts(meshes):
    """How many meshes a list or MultiBlock given to :func:`save` holds, when each is to be
    its own primitive (None: one mesh, or meshes that all have their own material ids)."""
    blocks = mesh_list(meshes)
    if blocks is None or all(MATERIAL_IDS in array_names(block)[1] for block in blocks):
        return None
    return len(blocks)


def _part_materials(materials, parts):
    """The material of each of ``parts`` meshes: one material shared by all, or one each."""
    if len(materials) == 1:
        return materials * parts  # listed again, written once
    if len(materials) != parts:
        raise ValueError(f"{len(materials)} materials for {parts} meshes: give one material "
                         "for all of them, one per mesh, or meshes with a "
                         f"{MATERIAL_IDS!r} cell array saying which cell uses which")
    return materials


def save(mesh, path, *, texture=None, normal_map=None, occlusion=None, metallic_roughness=None,
         emissive=None, materials=None, scalars=None, cmap=None, clim=None, tcoords=None,
         compress=None, position_bits=None, normal_bits=None, texcoord_bits=None,
         textures=None, progress=None):
    """Write a mesh with its textures as glTF (``.glb``, ``.gltf``), OBJ + MTL, PLY or USD(Z).

    Parameters
    ----------
    mesh : vtkPolyData, list of vtkPolyData or vtkMultiBlockDataSet
        Several meshes (sharing one atlas, as :func:`pvtexmap.atlas_many` maps them)
        are written to one file, with one material for all of them (written
        once; in glTF each mesh its own primitive) or one each; meshes that all
        have a ``"Material Ids"`` cell array keep theirs.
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
        Instead of images: colour the mesh by this point or cell array through
        the 1-D texture ``cmap`` (a colour-map name, a ``pyvista.LookupTable``,
        a (K, 3|4) table, :func:`pvtexmap.textures.bands`: anything
        :func:`pvtexmap.imagedata.read_texture_1d` reads), written as a K x 1
        texture sampled nearest and clamped, with the scalar as u
        (:func:`scalar_coordinates` over ``clim``, the scalars' range by
        default; a cell array colours each cell flat). Every viewer then shows
        the colours VTK's lookup table gives, interpolated across the
        triangles as VTK interpolates scalars before mapping. A mesh whose
        texture coordinates are 1-component (u) is written the same way with
        ``texture`` as its 1-D texture.
    tcoords : str, optional
        The texture-coordinate set to write (the active one by default).
    compress : {"draco", "meshopt"}, optional
        glTF only: store the geometry as ``KHR_draco_mesh_compression``
        (DracoPy, the ``draco`` extra) or ``EXT_meshopt_compression`` (the
        meshoptimizer binding, the ``meshopt`` extra) data.
    position_bits, normal_bits, texcoord_bits : int, optional
        The quantization of compressed glTF (14, 10 and 12 bits by default,
        glTF-Transform's); a position is then within
        ``extent / (2**position_bits - 1) / 2`` per coordinate of the one
        written (``extent`` the bounding box's largest side), see
        :mod:`pvtexmap.gltfcompress` for the others.
    textures : {"ktx2"}, optional
        glTF only: store every image as KTX2 (``KHR_texture_basisu``, Basis
        Universal through pyktx, the ``ktx2`` extra): lossy, several times
        smaller than PNG; 8-bit images whose sides are multiples of 4.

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
    parts = _parts(mesh)
    mesh = joined(mesh, part_ids=None if parts is None else MATERIAL_IDS)
    images = {name: image for name, image in (
        ("texture", texture), ("normal_map", normal_map), ("occlusion", occlusion),
        ("metallic_roughness", metallic_roughness), ("emissive", emissive)) if image is not None}
    if scalars is not None:
        if images or materials is not None:
            raise OptionError(f"{OPTION} colours the mesh with its own texture; leave out the "
                              "images and materials", "scalars")
        mesh = scalar_coordinates(mesh, scalars=as_name(scalars, "scalars"), clim=clim)
        tcoords = None
        materials = [textured.Material("colormap",
                                       texture=_texture_1d(DEFAULT_CMAP if cmap is None else cmap,
                                                           "cmap"),
                                       method="nearest", wrap="clamp")]
    elif materials is not None:
        if images:
            raise ValueError(f"give the images either as {', '.join(images)} or inside "
                             "materials, not both")
        _, materials = textured.as_textured_mesh((mesh, materials))
    else:
        materials = [textured.Material("material")]
        if "texture" in images and _one_dimensional(mesh, tcoords):
            images["texture"] = _texture_1d(images["texture"], "texture")
            materials[0].wrap = "clamp"  # a colour map's ends extend
        vars(materials[0]).update(images)
    if parts is not None:
        materials = _part_materials(materials, parts)
    _report(progress, 0.05, "reading images")
    # every image checked and stored as uint8/uint16; a new Material, so the caller's is
    # kept; materials listed more than once (primitives sharing one) stay one
    stored = {}
    for m in materials:
        if id(m) not in stored:
            stored[id(m)] = dataclasses.replace(m, **{
                field: tilewise(image, lambda tile, m=m, field=field: stored_image(
                    tile, name=f"{m.name} {field.replace('_', ' ')}"),
                    name=f"{m.name} {field.replace('_', ' ')}")
                for field, image in m.images()})
    materials = [stored[id(m)] for m in materials]
    keeps_tangents = "tangents" in textured.HOLDS.get(path.suffix.lower(), ())
    if any(m.normal_map is not None for m in materials) and keeps_tangents:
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
    if surface.point_array("tcoords") is not None or tcoords is not None:
        uv = surface.texture_coordinates(tcoords, components=None)
        if uv.shape[1] == 1:  # u of a 1-D texture, stored as an image of height 1
            uv = np.column_stack([uv[:, 0], np.full(uv.shape[0], 0.5, uv.dtype)])
        elif uv.shape[1] == 3:
            uv = surface.texture_coordinates(tcoords)
    else:
        uv = None
        if any(m.images() for m in materials):
            raise OptionError("images need texture coordinates, and the mesh has none",
                              advice="map")
    frames = None
    if keeps_tangents and surface.point_array("tangents") is not None \
            and surface.named_array(HANDEDNESS) is not None:
        frames = np.concatenate([surface.point_array("tangents")[:, :3],
                                 surface.named_array(HANDEDNESS).reshape(-1, 1)], axis=1)
    triangles = surface.triangles if uv is None else _mikktspace_triangles(surface, uv)
    _report(progress, 0.3, "writing")
    geometry = textured.Geometry(surface.points, triangles, surface.point_array("normals"), uv,
                                 frames, ids)
    bits = {"position_bits": position_bits, "normal_bits": normal_bits,
            "texcoord_bits": texcoord_bits}
    return textured.write(path, geometry, materials, compress=compress, textures=textures,
                          **{name: value for name, value in bits.items() if value is not None})
