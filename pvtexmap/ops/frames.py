"""What follows the texture coordinates at the points: sampled colours, normals,
tangent frames, welding, and normals perturbed by a normal map."""

from __future__ import annotations

import numpy as np

from .._checks import OPTION, OptionError, as_flag, as_name
from ..imagedata import read_image, read_texture_1d
from ..meshdata import Surface
from ..names import BITANGENTS, GEOMETRIC_NORMALS, HANDEDNESS, NORMALS, TEXTURE_COLORS
from ..normalmap import perturb_normals, sample_normal_map
from ..sampling import (as_texture, filter_texels, sample_texture, sample_volume,
                        still_texture, to_image_dtype)
from ..series import TextureSeries
from ..seams import extend_rows, merge_points
from ..volume import VolumeSeries, is_volume, read_volume
from ._common import _active_set, _frames, _report, _seam_normals

__all__ = ["apply_normal_map", "normals", "sample", "tangents", "weld"]


def _texture_at(texture, coords):
    """The (D, H, W, C) texels of ``texture`` for ``coords`` (read as a 1-D texture, an
    image or a volume as the coordinates have 1, 2 or 3 components) and the coordinates
    to sample them at: 3 components whose w is one value everywhere (as VTK writes 2-D
    coordinates) are u, v unless the texture is a (D, H, W, C) volume."""
    dims = coords.shape[1]
    if dims == 3 and np.ndim(texture) != 4 and (coords[:, 2] == coords[0, 2]).all():
        dims, coords = 2, coords[:, :2]
    if dims == 3 and not isinstance(texture, (np.ndarray, list, tuple)):
        raise OptionError("the texture coordinates have 3 components (u, v, w) and the "
                          f"{OPTION} is an image; give a (D, H, W[, C]) volume array or a "
                          "pyvista.ImageData, or name a 2-component set as tcoords", "texture")
    pixels = read_texture_1d(texture) if dims == 1 else texture if dims == 3 else \
        read_image(texture, name="texture")
    return as_texture(pixels, dims), coords


def sample(mesh, *, texture, method="bilinear", wrap=None, units="normalized", fill=None,
           name=TEXTURE_COLORS, tcoords=None, time=None, progress=None):
    """Texture colours at the points (see :func:`pvtexmap.sample_texture`).

    The texture coordinates ``tcoords`` (the active ones by default) have 1, 2
    or 3 components, and ``texture`` is a 1-D texture, an image or a volume to
    match. A 3-D ``vtkImageData`` (a ``pyvista.ImageData``) is sampled at the
    points' world positions instead (see :func:`pvtexmap.sampling.sample_volume`:
    its origin, spacing and direction; points outside it get the edge values,
    ``wrap="clamp"``, the default there, or ``fill``, and are counted in a
    :class:`pvtexmap.sampling.SamplingWarning`). ``wrap`` defaults to
    "repeat", and to "clamp" for a 1-D texture (a colour map's end colours
    extend). Colours are clamped to the
    texture's range and kept in its dtype (uint8 for an 8-bit image); a float
    or signed-integer volume's values are kept as floats, unclamped. They are
    written as the active scalars ``name``: (N, C), or (N,) for one channel.
    A :class:`pvtexmap.textures.TextureSeries` (an animated texture of such
    arrays, or a :class:`pvtexmap.volume.VolumeSeries` of world-space volumes)
    is sampled at ``time``: the samples of the frames around it blended, as
    :func:`pvtexmap.sample_texture` does.
    """
    name = as_name(name, "name")
    surface = Surface(mesh)
    _report(progress, 0.1, "reading texture")
    animated = isinstance(texture, VolumeSeries)
    if animated or is_volume(texture):
        if not animated:
            still_texture(time, "volume")
        if fill is not None and wrap not in (None, "clamp"):
            raise OptionError(f"{OPTION} is for points outside the volume, which wrap "
                              f"{wrap!r} tiles; leave one out", "fill")
        parts = (texture.volumes(time) if animated else
                 ((read_volume(texture, name="texture"), 1.0),))
        _report(progress, 0.3, "sampling")
        values = sum(weight * sample_volume(grid.values, surface.points, method=method,
                                            wrap=wrap or "clamp", fill=fill,
                                            **grid.placement())
                     for grid, weight in parts)
        stored = parts[0][0].values.dtype
        if stored.kind == "f":  # a field's values, not colours
            colors = values.astype(stored)
        else:
            colors = to_image_dtype(values, stored)
    else:
        if fill is not None:
            raise OptionError(f"{OPTION} is for points outside a world-space volume (a "
                              "pyvista.ImageData); use wrap for a texture", "fill")
        series = isinstance(texture, TextureSeries)
        texels, coords = _texture_at(texture.frames[0] if series else texture,
                                     surface.texture_coordinates(tcoords, components=None))
        _report(progress, 0.3, "sampling")
        wrap = wrap or ("clamp" if coords.shape[1] == 1 else "repeat")
        if series:
            values = sample_texture(texture, coords, method=method, wrap=wrap, units=units,
                                    time=time)
        else:
            still_texture(time)
            values = filter_texels(texels, coords, method=method, wrap=wrap, units=units)
        colors = to_image_dtype(values, texels.dtype)
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[(name, colors[:, 0] if colors.shape[1] == 1 else colors,
                                   "scalars")])


def normals(mesh, *, progress=None):
    """Smooth point normals that show no shading seam where points are split.

    Angle-weighted normals computed on the mesh welded by position (through
    ``vtkOriginalPointIds`` where present), so every copy of a split point
    gets one normal; written as the active ``"Normals"`` (N, 3) float32.
    Points, cells and all other arrays are kept.
    """
    surface = Surface(mesh)
    _report(progress, 0.1, "computing normals")
    result = _seam_normals(surface, surface.triangles)
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[(NORMALS, result, "normals")])


def weld(mesh, *, progress=None):
    """Merge the points whose position, normal and texture coordinates all agree.

    The inverse of a seam split: copies that carry the same values as their
    source become one point again, while points that differ in any of the
    three (a real UV seam) stay apart. The kept point is the first of its
    group, with its point data; ``vtkOriginalPointIds`` is kept where the mesh
    has it, else recorded (each kept point's id in the input). Cells keep their
    order and their data.
    """
    surface = Surface(mesh)
    columns = [surface.points] + [values for values in (surface.point_array("normals"),
                                                        surface.point_array("tcoords"))
                                  if values is not None]
    _report(progress, 0.1, "merging points")
    merged = merge_points(*columns)
    _report(progress, 0.8, "writing")
    return surface.output(triangles=merged.group[surface.triangles], rows=merged.first)


def tangents(mesh, *, split=True, tcoords=None, progress=None):
    """MikkTSpace tangent frames per point (see :func:`pvtexmap.tangent_frames`).

    Writes ``"Tangents"`` (N, 3) float32 as the active tangents,
    ``"Bitangents"`` (N, 3) float32 (``w * cross(N, T)``) and
    ``"Tangent Handedness"`` (N,) float32 (``w``, +1 or -1), for the
    texture-coordinate set ``tcoords`` (the active one by default; a named set
    becomes the active one, as the frames belong to it). A mesh without point
    normals first gets seam-aware smooth normals (:func:`normals`), written as
    the active ``"Normals"`` (no point is split for them). With ``split`` the
    points whose corners need different frames (mirror lines of the UV layout)
    are split like UV seams: point data carried over, ``vtkOriginalPointIds``
    recorded. Cells keep their order; verts and lines pass through. Polygons
    are triangulated, quads along the diagonal MikkTSpace cuts
    (:func:`pvtexmap.split_quads`), so a quad mesh gets the frames a
    baker that receives the quads computes.
    """
    surface = Surface(mesh)
    uv = surface.texture_coordinates(tcoords)
    result = _frames(surface, uv, split=as_flag(split, "split"), progress=progress)
    _report(progress, 0.9, "writing")
    return result.output(surface, result.arrays(), _active_set(tcoords))


def apply_normal_map(mesh, *, texture, strength=1.0, convention="opengl", method="bilinear",
                     wrap="repeat", tcoords=None, progress=None):
    """Point normals perturbed by a tangent-space normal map.

    The map is sampled at the texture coordinates and decoded
    (:func:`pvtexmap.normalmap.sample_normal_map`), then moved to object space
    with the point's tangent frame (:func:`pvtexmap.perturb_normals`). The
    frame is the active tangents and ``"Bitangents"`` (or ``w * cross(N, T)``
    from ``"Tangent Handedness"``, as a glTF file stores frames) when the mesh
    has them, else the frames :func:`tangents` computes (which may split points; their
    arrays are written too). The result is the active ``"Normals"``; the
    normals it started from are kept as ``"Geometric Normals"`` (a mesh
    without normals starts from seam-aware smooth ones, :func:`normals`). A
    mesh that already has ``"Geometric Normals"`` starts from those, so
    mapping twice replaces rather than compounds. ``tcoords`` names the
    texture-coordinate set (the active one by default; a named set becomes
    the active one).
    """
    surface = Surface(mesh)
    uv = surface.texture_coordinates(tcoords)
    _report(progress, 0.05, "reading normal map")
    image = read_image(texture, name="normal map")
    _report(progress, 0.1, "sampling normal map")
    ts_normals = sample_normal_map(image, uv, convention=convention, method=method, wrap=wrap)
    normals = surface.named_array(GEOMETRIC_NORMALS)
    if normals is None:
        normals = surface.point_array("normals")
    tangent, bitangent = surface.point_array("tangents"), surface.named_array(BITANGENTS)
    handedness = surface.named_array(HANDEDNESS)
    if normals is None and tangent is not None and (bitangent is not None
                                                    or handedness is not None):
        normals = _seam_normals(surface, surface.triangles)
    if tangent is not None and bitangent is None and handedness is not None:
        # frames as a glTF file stores them: B = w cross(N, T)
        bitangent = (np.asarray(handedness).reshape(-1, 1)
                     * np.cross(normals, tangent[:, :3])).astype(np.float32)
    computed = None
    if tangent is None or bitangent is None:
        computed = _frames(surface, uv, split=True, progress=None if progress is None else
                           lambda fraction, stage: progress(0.2 + 0.5 * fraction, stage))
        source = computed.frames.source
        tangent, bitangent = computed.frames.tangents, computed.frames.bitangents
        ts_normals = extend_rows(ts_normals, source)
        normals = extend_rows(computed.normals if normals is None else normals, source)
    _report(progress, 0.8, "perturbing normals")
    perturbed = perturb_normals(normals, tangent, bitangent, ts_normals, strength=strength)
    _report(progress, 0.95, "writing")
    arrays = [(GEOMETRIC_NORMALS, normals, None),
              (NORMALS, perturbed.astype(np.float32, copy=False), "normals")]
    if computed is None:
        return surface.output(arrays=arrays, active=_active_set(tcoords))
    frame_arrays = [entry for entry in computed.arrays() if entry[0] != NORMALS]
    return computed.output(surface, frame_arrays + arrays, _active_set(tcoords))
