"""Baking into textures (see :mod:`pvtexmap.bake`): mesh in, images out."""

from __future__ import annotations

import warnings

import numpy as np

from .. import bake as _bake
from .._checks import OPTION, OptionError, as_choice, as_distance, as_dtype, as_image
from ..bake import (BakedArrays, BakedImage, BakeWarning, bake_normals, colorize,
                    default_max_distance, missed, rasterize_uv, texel_values)
from ..bvh import MeshArrays, closest_points
from ..imagedata import color_table, read_image
from ..meshdata import PointCloud, Surface, active_scalars_name, array_names, has_polygons
from ..names import BAKE_DTYPES, CONVENTIONS, HANDEDNESS, SPACES, TEXEL_MISSED
from ..normalmap import encode_normal_map
from ..sampling import filter_pixels, to_image_dtype
from ..seams import extend_rows
from ._common import _frames, _mikktspace_triangles, _report, _require_memory, _surface_normals

__all__ = ["bake", "bake_normal_map", "transfer_texture"]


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


def _warn_missed(mask, max_distance, what):
    count = missed(mask)
    if count:
        warnings.warn(BakeWarning(
            f"{count} texel(s) found no {what} within {OPTION} {max_distance:g} and hold the "
            f"fallback (their mask has TEXEL_MISSED); raise {OPTION} or check that the meshes "
            "overlap", "max_distance"), stacklevel=3)


def bake_normal_map(mesh, *, high, size=1024, dtype="uint8", space="tangent", max_distance=None,
                    padding=4, convention="opengl", check_memory=True, progress=None):
    """A normal map of ``high`` on this mesh's texture coordinates (see
    :func:`pvtexmap.bake.bake_normals`), encoded by
    :func:`pvtexmap.normalmap.encode_normal_map` (float32: the unit vectors
    themselves). ``max_distance`` defaults to 5% of ``high``'s bounding-box
    diagonal. Texels whose ray misses ``high`` hold the flat normal and are
    counted in a :class:`pvtexmap.bake.BakeWarning`. A bake whose estimated peak
    memory (:func:`pvtexmap.bake.bake_memory`) exceeds the memory available is
    refused with a ValueError unless ``check_memory`` is False. Returns a
    :class:`pvtexmap.bake.BakedImage`."""
    dtype = as_dtype(dtype, BAKE_DTYPES)
    space = as_choice(space, "space", SPACES)
    convention = as_choice(convention, "convention", CONVENTIONS)
    surface = Surface(mesh)
    uv = surface.texture_coordinates()
    high_surface = Surface(high)
    _require_memory(check_memory, "normal map", size, _bake.FLOAT_NORMAL_MAP_TEXEL_BYTES
                    if dtype == np.float32 else _bake.NORMAL_MAP_TEXEL_BYTES, surface,
                    high_surface)
    if max_distance is None:
        max_distance = default_max_distance(high_surface.points)
    uv, low = _bake_frames(surface, uv, tangent=space == "tangent", progress=None if progress
                           is None else lambda fraction, stage: progress(0.1 * fraction, stage))
    _report(progress, 0.1, "rasterizing")
    raster = rasterize_uv(uv, low.triangles, size, padding=padding)
    _report(progress, 0.2, "casting rays")
    high_arrays = MeshArrays(high_surface.points, high_surface.triangles,
                             _surface_normals(high_surface))
    baked = bake_normals(raster, low, high_arrays, space=space, max_distance=max_distance)
    _warn_missed(baked.mask, max_distance, "surface of the high mesh")
    _report(progress, 0.9, "encoding")
    if dtype == np.float32:  # the vectors themselves, green flipped for DirectX
        image = baked.normals
        if convention == "directx":
            np.negative(image[..., 1], out=image[..., 1])
    else:
        image = encode_normal_map(baked.normals, dtype=dtype, convention=convention)
    return BakedImage(image, baked.mask)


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


def bake(mesh, *, source=None, arrays=None, size=1024, padding=4, max_distance=None, cmap=None,
         clim=None, check_memory=True, progress=None):
    """Arrays baked into textures on this mesh's texture coordinates.

    Point arrays are interpolated at each texel (:func:`pvtexmap.bake.texel_values`),
    cell arrays are constant per triangle. With ``source`` (another PolyData:
    a surface, or a point cloud without polygons) the values come from its
    nearest surface point (:func:`pvtexmap.bvh.closest_points`; a point cloud
    gives its nearest point's), within ``max_distance`` if given. ``arrays``
    defaults to the active scalars. With ``cmap`` a scalar bakes to RGB uint8
    through the colour map (:func:`pvtexmap.bake.colorize`) over ``clim``
    (default: the array's range). A bake whose estimated peak memory
    (:func:`pvtexmap.bake.bake_memory`) exceeds the memory available is refused
    with a ValueError unless ``check_memory`` is False. Returns a
    :class:`pvtexmap.bake.BakedArrays`.
    """
    surface = Surface(mesh)
    uv = surface.texture_coordinates()
    what = "mesh" if source is None else "source"
    if arrays is None:
        name = active_scalars_name(mesh if source is None else source)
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
    if max_distance is not None:
        max_distance = as_distance(max_distance, "max_distance")
    table = None if cmap is None else color_table(cmap)
    reader = surface
    if source is not None:
        reader = Surface(source) if has_polygons(source) else PointCloud(source)
    values_of = {name: _array_kind(reader, name, what) for name in arrays}
    components = sum(int(np.prod(values.shape[1:])) for _, values in values_of.values())
    texel_bytes = (_bake.ARRAYS_TEXEL_BYTES + _bake.COMPONENT_TEXEL_BYTES * components
                   + (0 if source is None else _bake.SOURCE_TEXEL_BYTES))
    _require_memory(check_memory, "bake", size, texel_bytes, surface,
                    *(() if source is None else (reader,)))
    _report(progress, 0.1, "rasterizing")
    raster = rasterize_uv(uv, surface.triangles, size, padding=padding)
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
    else:
        results, mask = _source_values(surface, raster, reader, values_of, max_distance)
        _warn_missed(mask, max_distance or np.inf, "source point")
    _report(progress, 0.8, "writing images")
    images = {}
    for name, (baked, values) in results.items():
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
        rgb[~(mask.ravel() > 0) | ((mask.ravel() & TEXEL_MISSED) > 0)] = 0
        images[name] = rgb.reshape(shape + (3,))
    return BakedArrays(images, mask)


def transfer_texture(mesh, *, source, texture, size=1024, padding=4, method="bilinear",
                     wrap="repeat", check_memory=True, progress=None):
    """The image a texture on ``source``'s texture coordinates makes on this mesh's.

    For each texel of this mesh, its surface point is looked up on ``source``
    (the closest point: the two are meant to be the same surface, unwrapped
    differently, as after ``atlas()``), the source's texture coordinates there
    are interpolated and the texture is sampled with the project's sampler
    (:func:`pvtexmap.sample_texture`). The result keeps the texture's dtype and
    channels. A bake whose estimated peak memory (:func:`pvtexmap.bake.bake_memory`)
    exceeds the memory available is refused with a ValueError unless
    ``check_memory`` is False. Returns a :class:`pvtexmap.bake.BakedImage`.
    """
    surface = Surface(mesh)
    uv = surface.texture_coordinates()
    source_surface = Surface(source)
    try:
        source_uv = source_surface.texture_coordinates()
    except ValueError as error:
        raise ValueError(f"source: {error}") from None
    _require_memory(check_memory, "texture transfer", size, _bake.TRANSFER_TEXEL_BYTES,
                    surface, source_surface)
    _report(progress, 0.05, "reading texture")
    pixels = as_image(read_image(texture, name="texture"), "texture")
    _report(progress, 0.1, "rasterizing")
    raster = rasterize_uv(uv, surface.triangles, size, padding=padding)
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
    return BakedImage(image.reshape(raster.triangle.shape + (pixels.shape[2],)), raster.mask)
