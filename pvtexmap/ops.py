"""Mesh-in, mesh-out operations shared by every front end.

Each function takes a ``vtkPolyData`` (a ``pyvista.PolyData`` is one), reads it
through :class:`pvtexmap.meshdata.Surface`, calls the core and returns a new
``vtkPolyData``. The accessor, the VTK filters and the command line are thin
wrappers over these, so all three give the same result. No pyvista here.

``progress``, where accepted, is a callable ``progress(fraction, stage)``.
"""

from __future__ import annotations

import numpy as np

from . import uv as _uv
from ._checks import as_choice, as_flag
from .meshdata import Surface, read_image
from .normalmap import CONVENTIONS, perturb_normals, read_normal_map, sample_normal_map
from .sampling import METHODS, WRAPS, sample_texture, to_image_dtype
from .seams import split_points, split_seams
from .tangents import smooth_normals, tangent_frames

TCOORDS = "Texture Coordinates"
GEOMETRIC_NORMALS = "Geometric Normals"


def _report(progress, fraction, stage):
    if progress is not None:
        progress(fraction, stage)


def _tcoords(uv):
    """The output entry of the active float32 tcoords (no copy when uv is float32)."""
    return TCOORDS, np.asarray(uv, np.float32), "tcoords"


def _tcoords_output(surface, split):
    """Output with the split applied and its values as active tcoords."""
    return surface.output(triangles=split.triangles, source=split.source,
                          arrays=[_tcoords(split.values)])


def _corner_tcoords_output(surface, corner_uv, progress):
    """Output with per-corner (M, 3, 2) texture coordinates, points split at seams."""
    _report(progress, 0.6, "splitting seams")
    split = split_seams(
        surface.triangles, corner_uv, point_values=np.zeros((surface.n_points, 2))
    )
    _report(progress, 0.8, "writing")
    return _tcoords_output(surface, split)


def planar(mesh, *, origin=None, point_u=None, point_v=None, progress=None):
    """Planar texture coordinates (see :func:`pvtexmap.planar_uv`)."""
    surface = Surface(mesh)
    _report(progress, 0.1, "fitting plane")
    uv = _uv.planar_uv(
        surface.points, origin=origin, point_u=point_u, point_v=point_v,
        normals=surface.point_array("normals"),
    )
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[_tcoords(uv)])


def _periodic(surface, uv, on_axis, split, progress):
    if not split:
        return surface.output(arrays=[_tcoords(uv)])
    _report(progress, 0.5, "splitting seams")
    corners, corner_uv = _uv.wrap_corners(surface.triangles, uv, on_axis)
    _report(progress, 0.7, "writing")
    return _tcoords_output(surface, split_points(surface.triangles, uv, corners, corner_uv))


def spherical(mesh, *, center=None, up=(0.0, 1.0, 0.0), split_seams=True, progress=None):
    """Spherical texture coordinates (see :func:`pvtexmap.spherical_uv`)."""
    split_seams = as_flag(split_seams, "split_seams")
    surface = Surface(mesh)
    center = surface.bounds_center() if center is None else center
    _report(progress, 0.1, "projecting")
    uv, on_axis = _uv.spherical_uv(surface.points, center=center, up=up)
    return _periodic(surface, uv, on_axis, split_seams, progress)


def cylindrical(mesh, *, center=None, axis=(0.0, 1.0, 0.0), split_seams=True, progress=None):
    """Cylindrical texture coordinates (see :func:`pvtexmap.cylindrical_uv`)."""
    split_seams = as_flag(split_seams, "split_seams")
    surface = Surface(mesh)
    center = surface.bounds_center() if center is None else center
    _report(progress, 0.1, "projecting")
    uv, on_axis = _uv.cylindrical_uv(surface.points, center=center, axis=axis)
    return _periodic(surface, uv, on_axis, split_seams, progress)


def cube(mesh, *, layout="cross", center=None, size=None, progress=None):
    """Cube-map texture coordinates (see :func:`pvtexmap.cube_uv`)."""
    surface = Surface(mesh)
    _report(progress, 0.1, "projecting")
    corner_uv = _uv.cube_uv(
        surface.points, surface.triangles, layout=layout, center=center, size=size
    )
    return _corner_tcoords_output(surface, corner_uv, progress)


def atlas(mesh, *, progress=None, **options):
    """Automatic UV atlas from xatlas (see :func:`pvtexmap.atlas_uv`)."""
    from .atlas import atlas_uv

    surface = Surface(mesh)
    _report(progress, 0.1, "computing charts")
    corner_uv = atlas_uv(surface.points, surface.triangles, **options)
    return _corner_tcoords_output(surface, corner_uv, progress)


def _texture_coordinates(surface):
    """The active texture coordinates as (N, 2), or a clear error."""
    tcoords = surface.point_array("tcoords")
    if tcoords is None:
        raise ValueError(
            "mesh has no texture coordinates; call mesh.texmap.spherical() (or planar, "
            "cylindrical, cube, atlas) first"
        )
    if tcoords.ndim != 2 or tcoords.shape[1] < 2:
        raise ValueError(
            f"the active texture coordinates must have 2 components, got shape {tcoords.shape}"
        )
    return tcoords[:, :2]


def sample(mesh, *, texture, method="bilinear", wrap="repeat", name="Texture Colors",
           progress=None):
    """Texture colours at the points (see :func:`pvtexmap.sample_texture`).

    The colours are clamped to the image's range and kept in its dtype (uint8
    for an 8-bit image), written as the active scalars ``name``: (N, C), or
    (N,) for a one-channel image.
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    if not name:
        raise ValueError("name must be a non-empty string")
    surface = Surface(mesh)
    uv = _texture_coordinates(surface)
    _report(progress, 0.1, "reading texture")
    image = read_image(texture, name="texture")
    _report(progress, 0.3, "sampling")
    colors = to_image_dtype(sample_texture(image, uv, method=method, wrap=wrap), image.dtype)
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[(name, colors[:, 0] if colors.shape[1] == 1 else colors,
                                   "scalars")])


def tangents(mesh, *, split=True, progress=None):
    """MikkTSpace tangent frames per point (see :func:`pvtexmap.tangent_frames`).

    Writes ``"Tangents"`` (N, 3) float32 as the active tangents,
    ``"Bitangents"`` (N, 3) float32 (``w * cross(N, T)``) and
    ``"Tangent Handedness"`` (N,) float32 (``w``, +1 or -1). A mesh without
    point normals first gets angle-weighted smooth normals, written as the
    active ``"Normals"`` (no point is split for them). With ``split`` the
    points whose corners need different frames (mirror lines of the UV layout)
    are split like UV seams: point data carried over, ``vtkOriginalPointIds``
    recorded. Cells keep their order; verts and lines pass through. Polygons
    are triangulated, quads along the diagonal MikkTSpace cuts
    (:func:`pvtexmap.split_quads`), so a quad mesh gets the frames a
    baker that receives the quads computes.
    """
    surface = Surface(mesh, mikktspace_quads=True)
    uv = _texture_coordinates(surface)
    normals = surface.point_array("normals")
    computed = normals is None
    if computed:
        _report(progress, 0.05, "computing normals")
        normals = smooth_normals(surface.points, surface.triangles).astype(np.float32)
    _report(progress, 0.1, "computing tangent frames")
    frames = tangent_frames(surface.points, surface.triangles, normals, uv, split=split)
    _report(progress, 0.9, "writing")
    arrays = [("Tangents", frames.tangents, "tangents"),
              ("Bitangents", frames.bitangents, None),
              ("Tangent Handedness", frames.handedness, None)]
    if computed:
        arrays.append(("Normals", np.concatenate([normals, normals[frames.source]]), "normals"))
    if frames.source.size == 0:
        return surface.output(arrays=arrays)
    return surface.output(triangles=frames.triangles, source=frames.source, arrays=arrays)


def apply_normal_map(mesh, *, texture, strength=1.0, convention="opengl", method="bilinear",
                     wrap="repeat", progress=None):
    """Point normals perturbed by a tangent-space normal map.

    The map is sampled at the texture coordinates and decoded
    (:func:`pvtexmap.normalmap.sample_normal_map`), then moved to object space
    with the point's tangent frame (:func:`pvtexmap.perturb_normals`). The
    frame is the active tangents and ``"Bitangents"`` when the mesh has both,
    else :func:`tangents` computes them first (which may split points). The
    result is the active ``"Normals"``; the normals it started from are kept
    as ``"Geometric Normals"``. A mesh that already has ``"Geometric Normals"``
    starts from those, so mapping twice replaces rather than compounds.
    """
    surface = Surface(mesh)
    _texture_coordinates(surface)
    as_choice(method, "method", METHODS)
    as_choice(wrap, "wrap", WRAPS)
    as_choice(convention, "convention", CONVENTIONS)
    _report(progress, 0.05, "reading normal map")
    image = read_normal_map(texture)
    if surface.point_array("tangents") is None or surface.named_array("Bitangents") is None:
        surface = Surface(tangents(
            mesh, split=True,
            progress=None if progress is None else lambda f, stage: progress(0.1 + 0.5 * f, stage),
        ))
    normals = surface.named_array(GEOMETRIC_NORMALS)
    if normals is None:
        normals = surface.point_array("normals")
    if normals is None:
        raise ValueError("mesh has no point normals; call mesh.compute_normals() first")
    _report(progress, 0.6, "sampling normal map")
    ts_normals = sample_normal_map(image, _texture_coordinates(surface), convention=convention,
                                   method=method, wrap=wrap)
    _report(progress, 0.8, "perturbing normals")
    perturbed = perturb_normals(normals, surface.point_array("tangents"),
                                surface.named_array("Bitangents"), ts_normals,
                                strength=strength)
    _report(progress, 0.95, "writing")
    return surface.output(arrays=[(GEOMETRIC_NORMALS, normals, None),
                                  ("Normals", perturbed.astype(np.float32, copy=False),
                                   "normals")])
