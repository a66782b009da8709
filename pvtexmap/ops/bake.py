"""Baking into textures (see :mod:`pvtexmap.bake`): mesh in, images out."""

from __future__ import annotations

import contextvars
import warnings
from typing import NamedTuple

import numpy as np

from .. import bake as _bake
from .._checks import (OPTION, OptionError, OptionTypeError, as_choice, as_distance, as_dtype,
                       as_image)
from ..bake import (BakedArrays, BakedImage, BakedMap, BakeWarning, ambient_occlusion,
                    bake_normals, colorize, default_max_distance, diagonal, height_normals,
                    missed, point_curvatures, tangent_space, texel_values, thickness)
from ..bvh import Bvh, MeshArrays, closest_points
from ..imagedata import color_table, read_image
from ..meshdata import (PointCloud, Surface, active_scalars_name, array_names, has_polygons,
                        joined)
from ..names import (BAKE_DTYPES, CONVENTIONS, CURVATURES, HANDEDNESS, MATERIAL_IDS, SPACES,
                     TEXEL_MISSED)
from ..normalmap import encode_normal_map
from ..sampling import filter_pixels, sample_volume, still_texture, to_image_dtype
from ..seams import extend_rows, merge_points
from ..series import TextureSeries
from ..volume import VolumeSeries, is_volume, read_volume
from ._common import (_frames, _Layout, _layout, _mikktspace_triangles, _report,
                      _require_memory, _surface_normals)

__all__ = ["bake", "bake_ao", "bake_curvature", "bake_height", "bake_ids", "bake_normal_map",
           "bake_position", "bake_thickness", "normal_map_from_height", "transfer_texture"]

# Set (by pvtexmap.parallel) while a ray bake runs on the whole mesh and one piece of a
# detailed mesh split across processes, None otherwise. It has ``surface`` (the Surface
# of this process's piece), ``corners`` ((2, 3): the bounding box of every piece, for the
# whole mesh's defaults), ``cell_id(triangles)`` (the whole mesh's cell ids of triangles
# of the piece), ``nearest(distance, triangle)`` (which texels this piece's hit wins, given
# each texel's |t| and triangle, -1: none) and ``merged(values, won)`` (every texel's
# values, merged into ``values``, from the piece that won it).
PIECES = contextvars.ContextVar("pvtexmap pieces", default=None)


def _detailed(surface, high):
    """The Surface a bake's rays look for: this process's piece of the detailed mesh
    while :data:`PIECES` is set, else ``high`` (``surface``, the mesh itself, when None)."""
    pieces = PIECES.get()
    if pieces is not None:
        return pieces.surface
    return surface if high is None else Surface(joined(high))


def _whole_points(surface):
    """Points whose bounding box is the detailed mesh's (all its pieces')."""
    pieces = PIECES.get()
    return surface.points if pieces is None else pieces.corners


def _bake_frames(surface, uv, *, tangent, progress):
    """The low mesh of a bake: its points, uv, triangles, normals and (for ``tangent``)
    the MikkTSpace frames: the mesh's ``"Tangents"`` and ``"Tangent Handedness"``
    when it has both, else those :func:`tangents` computes (whose split points get
    copies of the points, uv and normals)."""
    triangles = _mikktspace_triangles(surface, uv)
    normals = surface.point_array("normals")
    given_t, given_w = surface.point_array("tangents"), surface.named_array(HANDEDNESS)
    if not tangent or (given_t is not None and given_w is not None):
        if normals is None and tangent:
            raise ValueError("mesh has no point normals; call mesh.texmap.tangents() (it "
                             "writes them) first")
        normals = _surface_normals(surface, triangles)
        return uv, MeshArrays(surface.points, triangles, normals,
                              given_t[:, :3] if tangent else None, given_w if tangent else None)
    computed = _frames(surface, uv, split=True, progress=progress)
    frames, source = computed.frames, computed.frames.source
    return extend_rows(uv, source), MeshArrays(
        extend_rows(surface.points, source), frames.triangles,
        extend_rows(computed.normals, source), frames.tangents, frames.handedness)


def _warn_missed(mask, max_distance, what, option="max_distance", stacklevel=3):
    count = missed(mask)
    if count:
        warnings.warn(BakeWarning(
            f"{count} texel(s) found no {what} within {OPTION} {max_distance:g} and hold the "
            f"fallback (their mask has TEXEL_MISSED); raise {OPTION} or check that the meshes "
            "overlap", option), stacklevel=stacklevel)


def bake_normal_map(mesh, *, high, size=1024, dtype="uint8", space="tangent", max_distance=None,
                    padding=4, convention="opengl", udim=False, check_memory=True,
                    progress=None):
    """A normal map of ``high`` on this mesh's texture coordinates (see
    :func:`pvtexmap.bake.bake_normals`), encoded by
    :func:`pvtexmap.normalmap.encode_normal_map` (float32: the unit vectors
    themselves). ``max_distance`` defaults to 5% of ``high``'s bounding-box
    diagonal. Texels whose ray misses ``high`` hold the flat normal and are
    counted in a :class:`pvtexmap.bake.BakeWarning`. A bake whose estimated peak
    memory (:func:`pvtexmap.bake.bake_memory`) exceeds the memory available is
    refused with a ValueError unless ``check_memory`` is False. Returns a
    :class:`pvtexmap.bake.BakedImage` (with ``udim``: one per tile, see
    :ref:`udim-bakes`)."""
    dtype = as_dtype(dtype, BAKE_DTYPES)
    space = as_choice(space, "space", SPACES)
    convention = as_choice(convention, "convention", CONVENTIONS)
    surface = Surface(joined(mesh))
    uv = surface.texture_coordinates()
    layout = _layout(padding, size, udim, uv, surface.triangles)
    high_surface = _detailed(surface, high)
    _require_memory(check_memory, "normal map", layout.canvas, _bake.FLOAT_NORMAL_MAP_TEXEL_BYTES
                    if dtype == np.float32 else _bake.NORMAL_MAP_TEXEL_BYTES, surface,
                    high_surface)
    if max_distance is None:
        max_distance = default_max_distance(_whole_points(high_surface))
    uv, low = _bake_frames(surface, uv, tangent=space == "tangent", progress=None if progress
                           is None else lambda fraction, stage: progress(0.1 * fraction, stage))
    _report(progress, 0.1, "rasterizing")
    raster = layout.raster(uv, low.triangles)
    _report(progress, 0.2, "casting rays")
    high_arrays = MeshArrays(high_surface.points, high_surface.triangles,
                             _surface_normals(high_surface))
    pieces = PIECES.get()
    baked = bake_normals(raster, low, high_arrays, space=space, max_distance=max_distance,
                         hits=pieces is not None)
    if pieces is not None:
        won = pieces.nearest(baked.distance.ravel(), baked.triangle.ravel())
        baked = baked._replace(normals=pieces.merged(baked.normals, won),
                               mask=pieces.merged(baked.mask, won))
    _warn_missed(baked.mask, max_distance, "surface of the high mesh")
    _report(progress, 0.9, "encoding")
    return layout.result(BakedImage(_normal_image(baked.normals, baked.mask, layout, dtype,
                                                  convention), baked.mask))


def _normal_image(normals, mask, layout, dtype, convention):
    """Unit normals per texel as a normal map's image (float32: the vectors themselves,
    green flipped for DirectX), filled first when the ``layout``'s padding says so."""
    if layout.fill:  # the means of unit vectors, made unit again
        normals = layout.filled(normals, mask)
        normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    if dtype != np.float32:
        return encode_normal_map(normals, dtype=dtype, convention=convention)
    if convention == "directx":
        np.negative(normals[..., 1], out=normals[..., 1])
    return normals


def normal_map_from_height(mesh, *, height, value_range=None, strength=1.0, dtype="uint8",
                           convention="opengl", padding=4, check_memory=True, progress=None):
    """A tangent-space normal map of this mesh displaced by a height map on its texture
    coordinates, in the frames :func:`bake_normal_map` writes in (see
    :func:`pvtexmap.bake.height_normals`): the normal map of the surface
    :func:`bake_height` measured. ``height`` is a float image of world units, or
    8/16-bit pixels with ``value_range`` the heights 0 and the full value stand for
    (what ``bake_height`` returns). Returns a :class:`pvtexmap.bake.BakedImage`."""
    dtype = as_dtype(dtype, BAKE_DTYPES)
    convention = as_choice(convention, "convention", CONVENTIONS)
    surface = Surface(joined(mesh))
    uv = surface.texture_coordinates()
    pixels = as_image(read_image(height, name="height"), "height")
    if pixels.shape[2] != 1:
        raise OptionError(f"{OPTION} must be a one-channel image (a height map), got "
                          f"{pixels.shape[2]} channels", "height")
    pixels = pixels[..., 0]
    if pixels.dtype.kind == "f":
        if value_range is not None:
            raise OptionError(f"{OPTION} scales integer pixels; a float height map holds "
                              "the heights themselves", "value_range")
        heights = pixels.astype(np.float64)
    else:
        if value_range is None:
            raise OptionError(f"{OPTION} must say which heights the {pixels.dtype} pixels 0 "
                              f"and {np.iinfo(pixels.dtype).max} stand for (the range "
                              "bake_height returns)", "value_range")
        lo, hi = (float(v) for v in value_range)
        heights = lo + pixels / float(np.iinfo(pixels.dtype).max) * (hi - lo)
    rows, cols = heights.shape
    _require_memory(check_memory, "normal map", (cols, rows), _bake.MAP_TEXEL_BYTES, surface)
    layout = _layout(padding, (cols, rows), False, uv, surface.triangles)
    uv, low = _bake_frames(surface, uv, tangent=True, progress=None if progress is None
                           else lambda fraction, stage: progress(0.2 * fraction, stage))
    _report(progress, 0.2, "rasterizing")
    raster = layout.raster(uv, low.triangles)
    _report(progress, 0.4, "differentiating")
    normals = height_normals(raster, uv, low, heights, strength=strength)
    _report(progress, 0.9, "encoding")
    return BakedImage(_normal_image(normals, raster.mask, layout, dtype, convention),
                      raster.mask)


def _array_kind(reader, name, what):
    """("point" or "cell", values) of the array ``name`` of a Surface or PointCloud."""
    if not isinstance(name, str):
        raise TypeError(f"array names must be strings, got {name!r}")
    values = reader.named_array(name)
    kind = "point"
    if values is None and isinstance(reader, Surface):
        values, kind = reader.cell_values(name), "cell"
    if values is None:
        points, cells = array_names(reader.mesh)
        raise ValueError(f"the {what} has no array {name!r}; its point arrays are {points}, "
                         f"its cell arrays {cells}")
    if values.dtype.kind not in "fiub":
        raise TypeError(f"array {name!r} holds {values.dtype} values; only numeric arrays bake")
    if values.dtype.kind == "f" and not np.isfinite(values).all():
        raise ValueError(f"array {name!r} has NaN or infinite values; fill them first")
    return kind, values


def _image_of(values, dtype, shape):
    """Baked float64 values as the image of an array of ``dtype``: float32 for float
    arrays, rounded and clamped for integers (uint8 colours stay uint8)."""
    if dtype.kind == "f":
        out = values.astype(np.float32)
    else:
        dtype = np.dtype(np.uint8) if dtype.kind == "b" else dtype
        info = np.iinfo(dtype)
        out = np.clip(np.rint(values), info.min, info.max).astype(dtype)
    return out.reshape(shape + (() if out.shape[-1] == 1 else (out.shape[-1],)))


def _source_values(surface, raster, reader, arrays, max_distance):
    """Per texel, the values of ``arrays`` (name: (kind, values) of ``reader``, the
    source) at the source's nearest surface point (a point cloud: nearest point); the
    mask gets TEXEL_MISSED past ``max_distance``."""
    inside = raster.triangle.ravel() >= 0
    positions = texel_values(raster, surface.triangles, surface.points).reshape(-1, 3)[inside]
    if isinstance(reader, Surface):
        triangles = reader.triangles
    else:
        triangles = np.repeat(np.arange(reader.points.shape[0])[:, None], 3, axis=1)
    hits = closest_points(reader.points, triangles, positions, max_distance=max_distance)
    found = hits.triangle >= 0
    mask = raster.mask.copy()
    mask.reshape(-1)[np.flatnonzero(inside)[~found]] |= TEXEL_MISSED
    results = {}
    for name, (kind, values) in arrays.items():
        rows = values.reshape(values.shape[0], -1).astype(np.float64)
        per_texel = np.zeros((hits.triangle.size, rows.shape[1]))
        tri = hits.triangle[found]
        if kind == "cell" or not isinstance(reader, Surface):
            per_texel[found] = rows[tri]
        else:
            corners = triangles[tri]
            weights = hits.barycentric[found]
            per_texel[found] = sum(weights[:, k, None] * rows[corners[:, k]] for k in range(3))
        full = np.zeros((raster.triangle.size, rows.shape[1]))
        full[inside] = per_texel
        results[name] = (full, values)
    return results, mask


def _volume_values(surface, raster, volumes, values_of):
    """Per texel, the values of ``volumes`` (name: (:class:`pvtexmap.volume.Volume`,
    weight) pairs, one still volume or an animated one's frames around a time) sampled
    trilinearly at the texel's surface point (padding texels: its extrapolation from the
    nearest chart's triangle) and summed by weight, as ``(values, values_of[name])``."""
    inside = raster.triangle.ravel() >= 0
    positions = texel_values(raster, surface.triangles, surface.points).reshape(-1, 3)[inside]
    results = {}
    for name, parts in volumes.items():
        sampled = sum(weight * sample_volume(grid.values, positions, **grid.placement())
                      for grid, weight in parts)
        full = np.zeros((raster.triangle.size, sampled.shape[1]))
        full[inside] = sampled
        results[name] = (full, values_of[name][1])
    return results


def bake(mesh, *, source=None, arrays=None, size=1024, padding=4, max_distance=None, cmap=None,
         clim=None, time=None, udim=False, check_memory=True, progress=None):
    """Arrays baked into textures on this mesh's texture coordinates.

    Point arrays are interpolated at each texel (:func:`pvtexmap.bake.texel_values`),
    cell arrays are constant per triangle. With ``source`` (another PolyData:
    a surface, or a point cloud without polygons) the values come from its
    nearest surface point (:func:`pvtexmap.bvh.closest_points`; a point cloud
    gives its nearest point's), within ``max_distance`` if given. A 3-D
    ``vtkImageData`` source (a ``pyvista.ImageData`` volume) is sampled
    trilinearly at every texel's surface point, in world space
    (:func:`pvtexmap.sampling.sample_volume`; texels outside it take its edge
    values, counted in a :class:`pvtexmap.sampling.SamplingWarning`), so detail
    finer than the mesh's points survives. An animated volume (a
    :class:`pvtexmap.volume.VolumeSeries`, whose frames share one placement) is
    sampled so at ``time``: the samples of the frames around it summed with the
    series' weights (:meth:`~pvtexmap.textures.TextureSeries.weights`). ``arrays``
    defaults to the active scalars (of the volume: its active point, else cell,
    scalars; of a series: its frames' array). With ``cmap`` a scalar bakes to RGB
    uint8 through the colour map (:func:`pvtexmap.bake.colorize`) over ``clim``
    (default: the array's range; a series': that of all its frames). A bake whose
    estimated peak memory (:func:`pvtexmap.bake.bake_memory`) exceeds the memory
    available is refused with a ValueError unless ``check_memory`` is False. Returns
    a :class:`pvtexmap.bake.BakedArrays` (with ``udim``: one per tile, see
    :ref:`udim-bakes`).
    """
    surface = Surface(joined(mesh))
    uv = surface.texture_coordinates()
    layout = _layout(padding, size, udim, uv, surface.triangles)
    what = "mesh" if source is None else "source"
    series = isinstance(source, TextureSeries)
    if series and not isinstance(source, VolumeSeries):
        raise OptionTypeError(f"{OPTION} is an animated texture of arrays, which sit nowhere in "
                              "the world; bake an animated volume, made from pyvista.ImageData "
                              "frames by pvtexmap.volume.VolumeSeries(frames, times)", "source")
    if not series:
        still_texture(time, what)
    volume = series or is_volume(source, flat=True)
    if arrays is None:
        name = (source.name if series else read_volume(source, name="source").name if volume
                else active_scalars_name(surface.mesh if source is None else source))
        if name is None:
            raise OptionError(f"the {what} has no active scalars; name the arrays to bake "
                              f"with {OPTION}", "arrays")
        arrays = [name]
    elif isinstance(arrays, str):
        arrays = [arrays]
    arrays = list(arrays)
    if not arrays:
        raise OptionError(f"{OPTION} is empty; name at least one array to bake", "arrays")
    if source is None and max_distance is not None:
        raise OptionError(f"{OPTION} limits the search on a source; give a source too",
                          "max_distance")
    if volume and max_distance is not None:
        raise OptionError(f"{OPTION} limits the search on a source mesh, and a volume is "
                          f"sampled where each texel is; leave {OPTION} out", "max_distance")
    if max_distance is not None:
        max_distance = as_distance(max_distance, "max_distance")
    table = None if cmap is None else color_table(cmap)
    reader = surface
    if volume:
        if not all(isinstance(name, str) for name in arrays):
            raise TypeError(f"array names must be strings, got {arrays!r}")
        if series and arrays != [source.name]:
            raise OptionError(f"{OPTION} of an animated volume is its frames' array "
                              f"{source.name!r}, not {arrays}; for another array make the "
                              "series with VolumeSeries(frames, array=...)", "arrays")
        reader = ({source.name: source.volumes(time)} if series else
                  {name: ((read_volume(source, array=name, name="source"), 1.0),)
                   for name in arrays})
        values_of = {name: ("volume", source.frames if series else parts[0][0].values)
                     for name, parts in reader.items()}
    elif source is not None:
        reader = Surface(source) if has_polygons(source) else PointCloud(source)
    if not volume:
        values_of = {name: _array_kind(reader, name, what) for name in arrays}
    components = sum(values.shape[-1] if kind == "volume" else int(np.prod(values.shape[1:]))
                     for kind, values in values_of.values())
    texel_bytes = (_bake.ARRAYS_TEXEL_BYTES + _bake.COMPONENT_TEXEL_BYTES * components
                   + (0 if source is None else _bake.SOURCE_TEXEL_BYTES))
    _require_memory(check_memory, "bake", layout.canvas, texel_bytes, surface,
                    *(() if source is None or volume else (reader,)))
    _report(progress, 0.1, "rasterizing")
    raster = layout.raster(uv, surface.triangles)
    shape = raster.triangle.shape
    _report(progress, 0.3, "looking up values")
    if source is None:
        mask, results = raster.mask, {}
        for name, (kind, values) in values_of.items():
            rows = values.reshape(values.shape[0], -1)
            if kind == "point":
                baked = texel_values(raster, surface.triangles, rows).reshape(-1, rows.shape[1])
            else:
                baked = np.zeros((raster.triangle.size, rows.shape[1]))
                inside = raster.triangle.ravel() >= 0
                baked[inside] = rows[raster.triangle.ravel()[inside]]
            results[name] = (baked, values)
    elif volume:
        mask, results = raster.mask, _volume_values(surface, raster, reader, values_of)
    else:
        results, mask = _source_values(surface, raster, reader, values_of, max_distance)
        _warn_missed(mask, max_distance or np.inf, "source point")
    _report(progress, 0.8, "writing images")
    images = {}
    for name, (baked, values) in results.items():
        baked = layout.filled(baked.reshape(shape + (-1,)), mask).reshape(baked.shape)
        if table is None:
            images[name] = _image_of(baked, values.dtype, shape)
            continue
        if baked.shape[1] != 1:
            raise OptionError(f"{OPTION} colours a scalar array, but {name!r} has "
                              f"{baked.shape[1]} components; bake it without {OPTION}", "cmap")
        limits = (float(values.min()), float(values.max())) if clim is None else clim
        try:
            lo, hi = (float(c) for c in limits)
        except (TypeError, ValueError):
            raise OptionError(f"{OPTION} must be two numbers (low, high), got {clim!r}",
                              "clim") from None
        rgb = colorize(baked[:, 0], table, clim=(lo, hi))
        if not layout.fill:
            rgb[~(mask.ravel() > 0) | ((mask.ravel() & TEXEL_MISSED) > 0)] = 0
        images[name] = rgb.reshape(shape + (3,))
    return layout.result(BakedArrays(images, mask))


def transfer_texture(mesh, *, source, texture, size=1024, padding=4, method="bilinear",
                     wrap="repeat", udim=False, check_memory=True, progress=None):
    """The image a texture on ``source``'s texture coordinates makes on this mesh's.

    For each texel of this mesh, its surface point is looked up on ``source``
    (the closest point: the two are meant to be the same surface, unwrapped
    differently, as after ``atlas()``), the source's texture coordinates there
    are interpolated and the texture is sampled with the project's sampler
    (:func:`pvtexmap.sample_texture`). The result keeps the texture's dtype and
    channels. A bake whose estimated peak memory (:func:`pvtexmap.bake.bake_memory`)
    exceeds the memory available is refused with a ValueError unless
    ``check_memory`` is False. Returns a :class:`pvtexmap.bake.BakedImage` (with
    ``udim``: one per tile, see :ref:`udim-bakes`).
    """
    surface = Surface(joined(mesh))
    uv = surface.texture_coordinates()
    layout = _layout(padding, size, udim, uv, surface.triangles)
    source_surface = Surface(source)
    try:
        source_uv = source_surface.texture_coordinates()
    except ValueError as error:
        raise ValueError(f"source: {error}") from None
    _require_memory(check_memory, "texture transfer", layout.canvas, _bake.TRANSFER_TEXEL_BYTES,
                    surface, source_surface)
    _report(progress, 0.05, "reading texture")
    pixels = as_image(read_image(texture, name="texture"), "texture")
    _report(progress, 0.1, "rasterizing")
    raster = layout.raster(uv, surface.triangles)
    inside = raster.triangle.ravel() >= 0
    positions = texel_values(raster, surface.triangles, surface.points).reshape(-1, 3)[inside]
    _report(progress, 0.3, "finding the source's points")
    hits = closest_points(source_surface.points, source_surface.triangles, positions)
    corners = source_surface.triangles[hits.triangle]
    lookup = sum(hits.barycentric[:, k, None] * source_uv[corners[:, k]].astype(np.float64)
                 for k in range(3))
    _report(progress, 0.7, "sampling")
    colours = to_image_dtype(filter_pixels(pixels, lookup, method=method, wrap=wrap), pixels.dtype)
    image = np.zeros((raster.triangle.size, pixels.shape[2]), pixels.dtype)
    image[inside] = colours
    image = layout.filled(image.reshape(raster.triangle.shape + (pixels.shape[2],)), raster.mask)
    return layout.result(BakedImage(image, raster.mask))


# ---------------------------------------------------------------------------
# Maps baked from the surface a texel's ray finds: occlusion, thickness, height,
# position, ids
# ---------------------------------------------------------------------------

class _Texels(NamedTuple):
    """The texels of a map bake: which are in a chart (``inside``, flat indices), the
    low surface's point and unit normal there, and what the ray along that normal found
    on the detailed mesh: its point, unit normal, triangle (-1: none) and the signed
    distance along the ray; the points and normals fall back to the low ones where it
    found nothing (flagged TEXEL_MISSED in ``mask``). Under :data:`PIECES` the distances
    (so the points) and ``mask`` are the whole mesh's; the triangles, barycentric
    coordinates and normals this piece's, which holds the hits of the texels ``won``."""

    shape: tuple
    inside: np.ndarray
    mask: np.ndarray
    low_points: np.ndarray
    low_normals: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    triangle: np.ndarray
    barycentric: np.ndarray
    distance: np.ndarray
    won: np.ndarray
    high: Surface
    tree: Bvh
    layout: _Layout


def _unit_rows(vectors):
    length = np.linalg.norm(vectors, axis=1)
    return vectors / np.where(length > 0, length, 1.0)[:, None]


def _texels(mesh, high, size, padding, udim, search_distance, check_memory, progress, what):
    """Rasterize ``mesh`` (on its UDIM tiles with ``udim``) and find each texel's point on
    ``high`` (the mesh itself when None) along its normal, both ways within
    ``search_distance``."""
    surface = Surface(joined(mesh))
    uv = surface.texture_coordinates()
    layout = _layout(padding, size, udim, uv, surface.triangles)
    high_surface = _detailed(surface, high)
    _require_memory(check_memory, what, layout.canvas, _bake.MAP_TEXEL_BYTES, surface,
                    *(() if high is None else (high_surface,)))
    if search_distance is None:
        search_distance = default_max_distance(_whole_points(high_surface))
    search_distance = as_distance(search_distance, "search_distance")
    _report(progress, 0.05, "rasterizing")
    raster = layout.raster(uv, surface.triangles)
    inside = np.flatnonzero(raster.triangle.ravel() >= 0)
    normals = _surface_normals(surface)
    low_points = texel_values(raster, surface.triangles, surface.points).reshape(-1, 3)[inside]
    low_normals = texel_values(raster, surface.triangles, normals).reshape(-1, 3)[inside]
    if not (np.linalg.norm(low_normals, axis=1) > 0).all():
        raise ValueError("some texels have a zero normal (the mesh's normals cancel there); "
                         "recompute them with mesh.texmap.normals()")
    low_normals = _unit_rows(low_normals)
    _report(progress, 0.1, "finding the surface")
    high_normals = _surface_normals(high_surface).astype(np.float64)
    tree = Bvh(high_surface.points, high_surface.triangles, normals=high_normals)
    hits = tree.ray_hits(low_points, low_normals, max_distance=search_distance)
    found = hits.triangle >= 0
    pieces, won = PIECES.get(), found
    if pieces is not None:  # the hit of the piece that won each texel: its distance
        won = pieces.nearest(np.where(found, np.abs(hits.distance), np.inf), hits.triangle)
        hits = hits._replace(distance=pieces.merged(hits.distance, won))
        found = pieces.merged(found, won)
    mask = raster.mask.copy()
    mask.reshape(-1)[inside[~found]] |= TEXEL_MISSED
    if high is not None:
        _warn_missed(mask, search_distance, "surface of the high mesh", "search_distance", 4)
    distance = np.where(found, hits.distance, 0.0)
    points = low_points + distance[:, None] * low_normals
    corners = high_surface.triangles[np.where(found, hits.triangle, 0)]
    at_hit = sum(hits.barycentric[:, k, None] * high_normals[corners[:, k]] for k in range(3))
    at_hit = np.where(found[:, None], at_hit, low_normals)
    zero = ~(np.linalg.norm(at_hit, axis=1) > 0)
    at_hit[zero] = low_normals[zero]
    return _Texels(raster.triangle.shape, inside, mask, low_points, low_normals, points,
                   _unit_rows(at_hit), hits.triangle, hits.barycentric, distance, won,
                   high_surface, tree, layout)


def _image(texels, values, fallback=0.0):
    """Per-texel values (K,) or (K, C) of the texels in charts as an (H, W[, C]) float64
    image (``fallback`` elsewhere), filled when the bake's padding says so."""
    values = np.asarray(values, np.float64)
    rows = values.reshape(values.shape[0], -1)
    image = np.full((texels.shape[0] * texels.shape[1], rows.shape[1]), fallback)
    image[texels.inside] = rows
    image = image.reshape(texels.shape + ((rows.shape[1],) if values.ndim > 1 else ()))
    return texels.layout.filled(image, texels.mask)


def _encoded(image, dtype, value_range):
    """A float image as the bake's ``dtype``: float32 as it is (range None), uint8/uint16
    scaled from ``value_range``, which is returned."""
    if dtype == np.float32:
        return image.astype(np.float32), None
    lo, hi = (float(v) for v in value_range)
    scaled = np.zeros_like(image) if hi <= lo else (image - lo) / (hi - lo)
    full = np.iinfo(dtype).max
    return np.rint(np.clip(scaled, 0.0, 1.0) * full).astype(dtype), (lo, hi)


def _checked_dtype(dtype):
    return as_dtype(dtype, BAKE_DTYPES)


def bake_ao(mesh, *, high=None, size=1024, samples=64, max_distance=None, seed=0,
            bent_normals=False, space="object", dtype="uint8", search_distance=None,
            padding=4, udim=False, check_memory=True, progress=None):
    """Ambient occlusion (or bent normals) of ``high`` (this mesh when None) on this mesh's
    texture coordinates: per texel, the point its ray along this mesh's normal finds
    on ``high`` (within ``search_distance``, 5% of ``high``'s bounding-box
    diagonal by default), and :func:`pvtexmap.bake.ambient_occlusion` there about
    ``high``'s interpolated normal, with rays of ``max_distance`` (by default the
    diagonal: every part of ``high`` occludes). The image is the unoccluded fraction
    (1: open), uint8/uint16 scaled from [0, 1]; with ``bent_normals`` the mean
    unoccluded direction, encoded as a normal map, in object ``space`` or in the
    mesh's tangent frames (those :func:`bake_normal_map` writes in). Returns a
    :class:`pvtexmap.bake.BakedMap` (with ``udim``: one per tile, see
    :ref:`udim-bakes`; the rays' shifts follow each texel's place among all the
    tiles' texels)."""
    dtype = _checked_dtype(dtype)
    space = as_choice(space, "space", SPACES)
    if space == "tangent" and not bent_normals:
        raise OptionError(f"{OPTION} 'tangent' is a space of bent normals; bake them "
                          "(bent_normals) or leave the space as 'object'", "space")
    texels = _texels(mesh, high, size, padding, udim, search_distance, check_memory, progress,
                     "occlusion map")
    if max_distance is None:
        max_distance = diagonal(texels.high.points)
    _report(progress, 0.15, "casting occlusion rays")
    occlusion = ambient_occlusion(texels.points, texels.normals, texels.tree, samples=samples,
                                  max_distance=max_distance, seed=seed,
                                  bent_normals=bent_normals)
    _report(progress, 0.95, "writing the image")
    if not bent_normals:
        image, value_range = _encoded(_image(texels, occlusion.visible), dtype, (0.0, 1.0))
        return texels.layout.result(BakedMap(image, texels.mask, value_range))
    if space == "tangent":
        _report(progress, 0.96, "writing the bent normals in tangent space")
        bent = _tangent_image(mesh, texels, occlusion.bent)
    else:
        bent = _image(texels, occlusion.bent)
    bent = _unit_rows(bent.reshape(-1, 3)).reshape(bent.shape)
    if dtype == np.float32:
        return texels.layout.result(BakedMap(bent.astype(np.float32), texels.mask, None))
    return texels.layout.result(BakedMap(encode_normal_map(bent, dtype=dtype), texels.mask,
                                         (-1.0, 1.0)))


def _tangent_image(mesh, texels, vectors):
    """Object-space vectors (K, 3) of the texels in charts, written in the mesh's
    MikkTSpace frames (:func:`_bake_frames`, on a raster of the triangles they were
    computed on) as a filled (H, W, 3) float64 image."""
    surface = Surface(joined(mesh))
    uv, low = _bake_frames(surface, surface.texture_coordinates(), tangent=True,
                           progress=None)
    image = np.zeros((texels.shape[0] * texels.shape[1], 3))
    image[texels.inside] = vectors
    image = tangent_space(texels.layout.raster(uv, low.triangles), low,
                          image.reshape(texels.shape + (3,)))
    return texels.layout.filled(image.astype(np.float64), texels.mask)


def bake_thickness(mesh, *, high=None, size=1024, samples=64, max_distance=None, seed=0,
                   dtype="uint16", search_distance=None, padding=4, udim=False,
                   check_memory=True, progress=None):
    """The thickness of ``high`` (this mesh when None) behind each texel's point on it
    (:func:`pvtexmap.bake.thickness`: a sphere's diameter, a slab's width), found as
    for :func:`bake_ao`. float32 in world units; uint8/uint16 scaled from
    [0, ``max_distance``] (by default the bounding-box diagonal of ``high``).
    Returns a :class:`pvtexmap.bake.BakedMap` (with ``udim``: one per tile)."""
    dtype = _checked_dtype(dtype)
    texels = _texels(mesh, high, size, padding, udim, search_distance, check_memory, progress,
                     "thickness map")
    if max_distance is None:
        max_distance = diagonal(texels.high.points)
    _report(progress, 0.15, "casting rays inwards")
    values = thickness(texels.points, texels.normals, texels.tree, samples=samples,
                       max_distance=max_distance, seed=seed)
    _report(progress, 0.95, "writing the image")
    image, value_range = _encoded(_image(texels, values), dtype,
                                  (0.0, as_distance(max_distance, "max_distance")))
    return texels.layout.result(BakedMap(image, texels.mask, value_range))


def bake_height(mesh, *, high, size=1024, dtype="uint16", search_distance=None, padding=4,
                udim=False, check_memory=True, progress=None):
    """A height (displacement) map: per texel, the signed distance along this mesh's
    unit normal from its point to ``high`` (the nearest hit either way within
    ``search_distance``; 0 and TEXEL_MISSED where none). float32 in world units, or
    uint8/uint16 scaled from the baked heights' range, returned in the result's
    ``range`` (``height = lo + pixel / full * (hi - lo)``).
    :func:`pvtexmap.normal_map_from_height` turns it into a normal map. Returns a
    :class:`pvtexmap.bake.BakedMap` (with ``udim``: one per tile, all with the range
    of every tile's heights)."""
    dtype = _checked_dtype(dtype)
    texels = _texels(mesh, high, size, padding, udim, search_distance, check_memory, progress,
                     "height map")
    _report(progress, 0.9, "writing the image")
    image = _image(texels, texels.distance)
    found = (texels.mask.reshape(-1)[texels.inside] & TEXEL_MISSED) == 0  # on any piece
    heights = texels.distance[found] if found.any() else np.zeros(1)
    image, value_range = _encoded(image, dtype, (heights.min(), heights.max()))
    return texels.layout.result(BakedMap(image, texels.mask, value_range))


def bake_position(mesh, *, high=None, size=1024, dtype="uint16", search_distance=None,
                  padding=4, udim=False, check_memory=True, progress=None):
    """A position map: per texel, the object-space point its ray finds on ``high`` (as
    for :func:`bake_height`; this mesh's own point when None or where it finds none),
    (H, W, 3). float32 in world units, or uint8/uint16 scaled from one range for all
    three axes (the smallest and largest coordinate of the points baked), returned in
    the result's ``range`` (with ``udim``: one per tile, all with one range).
    Returns a :class:`pvtexmap.bake.BakedMap`."""
    dtype = _checked_dtype(dtype)
    texels = _texels(mesh, high, size, padding, udim, search_distance, check_memory, progress,
                     "position map")
    _report(progress, 0.9, "writing the image")
    coordinates = texels.points if texels.points.size else np.zeros(1)
    image, value_range = _encoded(_image(texels, texels.points), dtype,
                                  (coordinates.min(), coordinates.max()))
    return texels.layout.result(BakedMap(image, texels.mask, value_range))


def bake_curvature(mesh, *, high=None, curvature="mean", size=1024, dtype="uint16",
                   max_curvature=None, search_distance=None, padding=4, udim=False,
                   check_memory=True, progress=None):
    """The curvature of ``high`` (this mesh when None) at each texel's point on it (found
    as for :func:`bake_height`): the discrete point curvatures of
    :func:`pvtexmap.bake.point_curvatures` on ``high`` welded by position,
    interpolated at the hit. ``curvature`` is ``"mean"``, ``"gaussian"`` or
    ``"convexity"`` (the artists' map: ``0.5 + 0.5 * mean / max_curvature``, clipped
    to [0, 1]: 0.5 flat, brighter convex). float32 holds the values; uint8/uint16
    scale mean and Gaussian curvature from ``[-max_curvature, max_curvature]``
    (its square for Gaussian; by default the largest magnitude baked), returned in
    the result's ``range`` (with ``udim``: one per tile, all with one range).
    Returns a :class:`pvtexmap.bake.BakedMap`."""
    curvature = as_choice(curvature, "curvature", CURVATURES)
    dtype = as_dtype(dtype, BAKE_DTYPES)
    if max_curvature is not None:
        max_curvature = as_distance(max_curvature, "max_curvature")
    texels = _texels(mesh, high, size, padding, udim, search_distance, check_memory, progress,
                     "curvature map")
    _report(progress, 0.5, "measuring curvature")
    surface = texels.high
    merged = merge_points(surface.points)
    welded = point_curvatures(surface.points[merged.first], merged.group[surface.triangles],
                              _surface_normals(surface)[merged.first])
    values = (welded.gaussian if curvature == "gaussian" else welded.mean)[merged.group]
    found = texels.triangle >= 0
    corners = surface.triangles[np.where(found, texels.triangle, 0)]
    at_hit = np.where(found, sum(texels.barycentric[:, k] * values[corners[:, k]]
                                 for k in range(3)), 0.0)
    if max_curvature is None:
        largest = float(np.abs(at_hit[found]).max()) if found.any() else 0.0
        max_curvature = np.sqrt(largest) if curvature == "gaussian" else largest
    _report(progress, 0.9, "writing the image")
    if curvature == "convexity":
        scaled = 0.5 + 0.5 * at_hit / max_curvature if max_curvature > 0 else 0.5 + 0 * at_hit
        image, value_range = _encoded(_image(texels, np.clip(scaled, 0.0, 1.0)), dtype,
                                      (0.0, 1.0))
        return texels.layout.result(BakedMap(image, texels.mask, value_range))
    limit = max_curvature**2 if curvature == "gaussian" else max_curvature
    image, value_range = _encoded(_image(texels, at_hit), dtype, (-limit, limit))
    return texels.layout.result(BakedMap(image, texels.mask, value_range))


def _id_colors(ids):
    """A colour per id, the same for an id in every bake: hues a golden-ratio step
    apart (neighbouring ids far apart in hue), full saturation and value, as uint8 RGB."""
    hue = np.mod(np.asarray(ids, np.float64) * 0.6180339887498949, 1.0) * 6.0
    sector = np.floor(hue).astype(np.int64) % 6
    rising = hue - np.floor(hue)
    one, zero = np.ones_like(hue), np.zeros_like(hue)
    table = [(one, rising, zero), (1 - rising, one, zero), (zero, one, rising),
             (zero, 1 - rising, one), (rising, zero, one), (one, zero, 1 - rising)]
    rgb = np.zeros(hue.shape + (3,))
    for k, channels in enumerate(table):
        rgb[sector == k] = np.stack(channels, axis=-1)[sector == k]
    return np.rint(rgb * 255).astype(np.uint8)


def bake_ids(mesh, *, high=None, array=None, size=1024, search_distance=None, padding=4,
             udim=False, check_memory=True, progress=None):
    """A material or ID map: per texel, the cell array ``array`` of ``high`` (this mesh
    when None) at the triangle its ray finds, as colours (an id's colour is the same
    in every bake: hues a golden-ratio step apart), uint8 RGB; black where nothing was
    found. ``array`` defaults to ``"Material Ids"``, and without that array to the
    cell index. Returns a :class:`pvtexmap.bake.BakedMap` (range None; with ``udim``:
    one per tile)."""
    texels = _texels(mesh, high, size, padding, udim, search_distance, check_memory, progress,
                     "ID map")
    name = array
    if name is None and texels.high.cell_values(MATERIAL_IDS) is not None:
        name = MATERIAL_IDS
    found, pieces = texels.triangle >= 0, PIECES.get()
    if name is None:
        index = texels.triangle if pieces is None else pieces.cell_id(texels.triangle)
        ids = np.where(found, index, 0)
    else:
        kind, values = _array_kind(texels.high, name, "mesh" if high is None else "high mesh")
        if kind != "cell" or values.ndim != 1 or values.dtype.kind not in "iub":
            raise OptionError(f"{OPTION} must name an integer cell array with one value per "
                              f"cell; {name!r} is not one", "array")
        ids = values[np.where(found, texels.triangle, 0)]
    if pieces is not None:  # each texel's from the piece whose hit won it
        found, ids = pieces.merged(found, texels.won), pieces.merged(ids, texels.won)
    colours = np.where(found[:, None], _id_colors(ids), 0)
    _report(progress, 0.9, "writing the image")
    image = _image(texels, colours)
    return texels.layout.result(BakedMap(np.rint(image).astype(np.uint8), texels.mask, None))
