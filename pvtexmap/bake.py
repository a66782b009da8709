"""Baking into textures: a rasterizer in UV space and what is baked on it.

:func:`rasterize_uv` finds, for every texel of a W x H image, the triangle
whose texture-space image covers the texel's centre (texel ``(row, col)`` is
centred on ``u = (col + 0.5) / W``, ``v = 1 - (row + 0.5) / H``, as a GPU samples;
see :doc:`/conventions`) and the centre's barycentric coordinates in it, so values
are interpolated per texel as a renderer interpolates them per fragment.
Texture coordinates repeat, so the part of a triangle
past an edge of the image covers texels at the opposite edge. Around every
chart, ``padding`` rings of texels are filled by dilation: each takes its
nearest chart triangle and the barycentric coordinates of its own centre in it,
extrapolated, so values continue smoothly past the chart's edge and bilinear
lookups and mipmaps near the edge read what a larger chart would hold.

On that raster, values are interpolated (:func:`texel_values`), looked up on
another surface by ray or by closest point (:mod:`pvtexmap.bvh`), and normal
maps are baked (:func:`bake_normals`, or from a height map:
:func:`height_normals`); from the points found, hemispheres of rays measure
ambient occlusion (:func:`ambient_occlusion`) and thickness
(:func:`thickness`), and point curvatures (:func:`point_curvatures`) are
interpolated at them.

Every result comes with a mask of bit flags per texel: ``TEXEL_COVERED``,
``TEXEL_PADDING`` and ``TEXEL_MISSED`` (:mod:`pvtexmap.names`).

A bake's memory grows with its texels: :func:`bake_memory` estimates the peak
from the size and the meshes (the bytes per texel of each bake, measured on
fully covered textures by ``benchmarks/bench_bake_memory.py``, and
``TRIANGLE_BYTES``, 240, per triangle of every mesh the bake reads), and the
bakes (``mesh.texmap.bake_normal_map`` and the others, on every front end)
refuse with a ``ValueError`` one that needs more than :func:`available_memory`
unless ``check_memory=False``:

======================  ====================================================
bake                    peak bytes per texel
======================  ====================================================
``bake_normal_map``     72 (46 with ``dtype="float32"``)
``bake``                85 + 30 per baked component (+ 80 with ``source``)
``transfer_texture``    190
``bake_views``          160 + 205 per view
``bake_ao`` and others  300 (occlusion, thickness, height, position, ids,
                        ``normal_map_from_height``: counted from their
                        arrays, not measured)
======================  ====================================================

A 4096 x 4096 normal map (16.8 million texels) so needs about 1.2 GB, a
16384 x 16384 one about 19 GB.
"""

from __future__ import annotations

import os
from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import (OPTION, Advised, OptionError, as_choice, as_count, as_distance, as_flag,
                      as_points, as_size, as_triangles, as_uv)
from .bvh import Bvh
from .names import SPACES, TEXEL_MISSED
from .textures import HEIGHT_WRAPS, slopes

MAX_DISTANCE_FRACTION = 0.05  # default ray length, of the bounding-box diagonal
MAX_PADDING = 254  # the rasterizer counts padding rings in a byte
SAMPLES = 64  # rays per texel of the hemisphere bakes (occlusion, thickness)
MAX_SAMPLES = 65536
# Hemisphere rays start this fraction of their length from their point, so they skip
# the surface they start on (whose hit is at t = 0 up to float64 rounding, ~1e-16).
RAY_OFFSET = 1e-6

# Peak memory of the bakes of pvtexmap.ops above what the process held before, in bytes:
# the larger of the growth of the resident memory (at 2048^2 and 4096^2 texels) and of
# tracemalloc's peak (at 1024^2), with every texel in a chart (fewer texels in charts need
# less), rounded up. The raster alone is 29 bytes a texel (triangle id, barycentric
# coordinates, mask), and the rasterizer's dilation 5 more while it runs.
NORMAL_MAP_TEXEL_BYTES = 72  # raster, hits, float normals, the encoder's float copy
FLOAT_NORMAL_MAP_TEXEL_BYTES = 46  # dtype="float32": no encoding
ARRAYS_TEXEL_BYTES = 85  # bake(): raster and the covered texels' corners and weights
COMPONENT_TEXEL_BYTES = 30  # bake(): each baked component's float64 values and image
SOURCE_TEXEL_BYTES = 80  # bake() from a source: the texels' positions and closest points
TRANSFER_TEXEL_BYTES = 190  # transfer_texture(): positions, closest points, lookups, image
VIEWS_TEXEL_BYTES = 160  # bake_views(): raster, positions, normals, blend weights
VIEW_TEXEL_BYTES = 205  # bake_views(): each view's pixel positions, depths and colours
TRIANGLE_BYTES = 240  # each triangle of a searched mesh: its bounding-volume hierarchy
# the map bakes (occlusion, thickness, height, position, ids): the raster, the texels'
# low and high points and normals, the ray hits, the float64 image and its encoding
MAP_TEXEL_BYTES = 300


class BakeWarning(Advised, UserWarning):
    """Some texels of a bake found nothing to bake: the front ends count them in this
    warning, and the mask flags them ``TEXEL_MISSED``. It names its option as an
    :class:`pvtexmap._checks.Advised` error does, so each front end spells it its way."""


class Raster(NamedTuple):
    """Which triangle covers each texel (the result of :func:`rasterize_uv`).

    Attributes
    ----------
    triangle : (H, W) int32
        The triangle of each texel, -1 outside every chart and its padding.
    barycentric : (H, W, 3) float64
        The texel centre's barycentric coordinates in it (extrapolated in the
        padding; zeros where there is no triangle).
    mask : (H, W) uint8
        ``TEXEL_COVERED`` where the centre lies in the triangle,
        ``TEXEL_PADDING`` where dilation filled the texel, 0 elsewhere.
    """

    triangle: np.ndarray
    barycentric: np.ndarray
    mask: np.ndarray


class Occlusion(NamedTuple):
    """Ambient occlusion per point (the result of :func:`ambient_occlusion`).

    Attributes
    ----------
    visible : (K,) float64
        The fraction of the cosine-weighted rays that escape, in [0, 1].
    bent : (K, 3) float64 or None
        The mean direction of those rays, normalized (the normal where none
        escapes); None unless asked for.
    """

    visible: np.ndarray
    bent: np.ndarray | None


class BakedNormals(NamedTuple):
    """A baked normal map before encoding (the result of :func:`bake_normals`).

    Attributes
    ----------
    normals : (H, W, 3) float32
        Unit normals per texel, row 0 at the top: in the texel's tangent frame,
        or in object space. (0, 0, 1) outside the charts and their padding.
    mask : (H, W) uint8
        The raster's mask with ``TEXEL_MISSED`` where no hit was found (those
        texels hold the flat normal: (0, 0, 1), or the low mesh's own normal in
        object space).
    distance : (H, W) float64 or None
        With ``hits=True``: each texel's ``|t|`` to its hit (+inf where its ray
        met nothing).
    triangle : (H, W) int64 or None
        With ``hits=True``: the high mesh's triangle hit (-1: none).
    """

    normals: np.ndarray
    mask: np.ndarray
    distance: np.ndarray | None = None
    triangle: np.ndarray | None = None


class BakedImage(NamedTuple):
    """A baked image and its mask (what ``bake_normal_map`` and ``transfer_texture`` return).

    Attributes
    ----------
    image : (H, W, C) array
        Row 0 at the top (v = 1).
    mask : (H, W) uint8
        Bit flags per texel: ``TEXEL_COVERED``, ``TEXEL_PADDING``,
        ``TEXEL_MISSED`` (:mod:`pvtexmap.names`); 0 outside every chart and
        its padding.
    """

    image: np.ndarray
    mask: np.ndarray


class BakedArrays(NamedTuple):
    """Baked arrays and their mask (what ``bake`` returns).

    Attributes
    ----------
    images : dict of str to array
        One image per array name: (H, W) for a scalar, (H, W, C) for C
        components or colours, row 0 at the top.
    mask : (H, W) uint8
        Bit flags per texel, as for :class:`BakedImage`.
    """

    images: dict
    mask: np.ndarray


def rasterize_uv(uv, triangles, size=1024, *, padding=4):
    """The triangle covering each texel centre, its barycentric coordinates, and padding.

    Parameters
    ----------
    uv : (N, 2) float array
        Texture coordinates per point, v up. They repeat: a triangle may reach
        past [0, 1] (the spherical mappings' seam triangles do), but no
        triangle may span more than the whole texture.
    triangles : (M, 3) int array
        Triangle connectivity.
    size : int or (int, int), default: 1024
        The image: ``W = H = size``, or ``(W, H)``.
    padding : int, default: 4
        Rings of texels around each chart (8-connected, so corners too) that
        take the nearest chart triangle, with the barycentric coordinates of
        their centre extrapolated into it (the triangle's nearest point, where
        that would reach more than one triangle height past it). 0 for none.

    Returns
    -------
    Raster
        ``triangle``, ``barycentric`` and ``mask`` per texel. Where charts
        overlap in texture space, the triangle listed first wins.

    Examples
    --------
    Two triangles making the unit square fill a 4 x 4 image; the centre of
    texel (0, 0) is u = 0.125, v = 0.875.

    >>> import numpy as np
    >>> from pvtexmap.bake import rasterize_uv
    >>> uv = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> raster = rasterize_uv(uv, [[0, 1, 2], [0, 2, 3]], 4)
    >>> raster.triangle.tolist()
    [[1, 1, 1, 0], [1, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]]
    >>> raster.barycentric[0, 0].tolist()  # 0.125 (0, 0) + 0.125 (1, 1) + 0.75 (0, 1)
    [0.125, 0.125, 0.75]

    A smaller triangle covers three texel centres; one ring of padding
    surrounds them (wrapping around the image's edges, as texture coordinates
    repeat): 1 is ``TEXEL_COVERED``, 2 ``TEXEL_PADDING``.

    >>> small = rasterize_uv([[0.25, 0.25], [0.75, 0.25], [0.75, 0.75]], [[0, 1, 2]], 4, padding=1)
    >>> small.mask.tolist()
    [[0, 2, 2, 2], [2, 2, 1, 2], [2, 1, 1, 2], [2, 2, 2, 2]]
    """
    width, height = as_size(size)
    padding = as_count(padding, "padding", low=0, high=MAX_PADDING)
    uv = as_uv(uv)
    triangles = as_triangles(triangles, uv.shape[0])
    if triangles.shape[0] == 0:
        raise ValueError("there are no triangles to rasterize")
    corners = uv[triangles]
    span = corners.max(axis=1) - corners.min(axis=1)
    wide = int(np.count_nonzero((span > 1.0).any(axis=1)))
    if wide:
        raise ValueError(
            f"{wide} triangle(s) span more than the whole texture in u or v, so they would "
            "cover texels twice; give the mesh texture coordinates with seams split (for "
            "example mesh.texmap.atlas() or mesh.texmap.spherical())"
        )
    raster = Raster(np.empty((height, width), np.int32), np.empty((height, width, 3)),
                    np.empty((height, width), np.uint8))
    _kernels.rasterize(uv, triangles, _kernels.Raster(*raster), padding)
    return raster


def texel_values(raster, triangles, values):
    """Point values interpolated at every texel of a raster.

    Parameters
    ----------
    raster : Raster
        From :func:`rasterize_uv` on the same ``triangles``.
    triangles : (M, 3) int array
        The triangles the raster was made of.
    values : (N,) or (N, K) array
        One value (or row) per point.

    Returns
    -------
    (H, W, K) float64 array
        ``sum(b_i * values[corner_i])`` with the texel's barycentric
        coordinates, in float64; zeros where there is no triangle.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.bake import rasterize_uv, texel_values
    >>> uv = np.array([[0.0, 0], [1, 0], [0, 1]])
    >>> raster = rasterize_uv(uv, [[0, 1, 2]], 2, padding=0)
    >>> texel_values(raster, [[0, 1, 2]], uv[:, 0])[..., 0].tolist()  # u at the centres
    [[0.25, 0.0], [0.25, 0.75]]
    """
    triangles = as_triangles(triangles, None)
    values = np.asarray(values)
    rows = values.reshape(values.shape[0], -1) if values.ndim else values.reshape(1, 1)
    _check_raster(raster, triangles.shape[0])
    inside = np.flatnonzero(raster.triangle.ravel() >= 0)
    corners = triangles[raster.triangle.ravel()[inside]]
    if corners.size and corners.max() >= rows.shape[0]:
        raise ValueError(f"values has {rows.shape[0]} rows, but the triangles refer to point "
                         f"{int(corners.max())}; give one value per point")
    weights = raster.barycentric.reshape(-1, 3)[inside]
    out = np.zeros((raster.triangle.size, rows.shape[1]))
    part = out[inside]
    for k in range(3):
        part += weights[:, k, None] * rows[corners[:, k]]
    out[inside] = part
    return out.reshape(raster.triangle.shape + (rows.shape[1],))


def _check_raster(raster, n_triangles):
    if not isinstance(raster, Raster):
        raise TypeError(f"raster must be the Raster rasterize_uv returns, got "
                        f"{type(raster).__name__}")
    if raster.triangle.size and int(raster.triangle.max()) >= n_triangles:
        raise ValueError("the raster refers to triangles the mesh does not have; rasterize "
                         "the same triangles")


def default_max_distance(points):
    """The bakers' default ray length: ``MAX_DISTANCE_FRACTION`` (5%) of the diagonal of
    the points' bounding box (or 1 for a single point).

    Examples
    --------
    >>> from pvtexmap.bake import default_max_distance
    >>> default_max_distance([[0.0, 0, 0], [3, 4, 0]])
    0.25
    """
    length = diagonal(points)
    return MAX_DISTANCE_FRACTION * length if length > 0 else 1.0


def diagonal(points):
    """The length of the diagonal of the points' bounding box (the hemisphere bakes'
    default ray length: every part of the mesh occludes).

    Examples
    --------
    >>> from pvtexmap.bake import diagonal
    >>> diagonal([[0.0, 0, 0], [3, 4, 0]])
    5.0
    """
    points = as_points(points)
    return float(np.linalg.norm(points.max(axis=0).astype(np.float64) - points.min(axis=0)))


def _normals_of(mesh, name):
    points = as_points(mesh.points, f"{name} points")
    triangles = as_triangles(mesh.triangles, points.shape[0])
    normals = as_points(mesh.normals, f"{name} normals")
    if normals.shape[0] != points.shape[0]:
        raise ValueError(f"{name} normals must have one row per point ({points.shape[0]}), "
                         f"got {normals.shape[0]}")
    return points, triangles, normals


def bake_normals(raster, low, high, *, space="tangent", max_distance=None, hits=False):
    """Bake the normals of a detailed mesh into a texture of a coarse one.

    For every texel of ``raster`` (made from ``low``'s texture coordinates and
    triangles): the low mesh's position P and interpolated, unnormalized
    normal N; the nearest hit on ``high`` of the line through P along N, in
    front or behind, within ``max_distance``; the high mesh's interpolated
    normal n there. In tangent space the texel holds ``c = M^-1 n``,
    normalized, for the frame ``M = [T, B, N]`` a MikkTSpace pixel shader
    decodes with: T and N interpolated, not normalized, ``B = w * cross(N, T)``
    (w the sign of the interpolated handedness). ``normalize(x*T + y*B + z*N)``
    then gives n back exactly.

    Parameters
    ----------
    raster : Raster
        From :func:`rasterize_uv` on ``low``'s texture coordinates and
        triangles (padding texels are baked like the others).
    low : pvtexmap.bvh.MeshArrays
        The mesh the texture is for, with tangents and handedness for
        ``space="tangent"``.
    high : pvtexmap.bvh.MeshArrays
        The detailed mesh whose normals are baked (tangents unused).
    space : {"tangent", "object"}, default: "tangent"
        The frame the normals are written in.
    max_distance : float, optional
        How far the rays look either way; :func:`default_max_distance` of the
        high mesh's points by default.
    hits : bool, default: False
        Also return each texel's hit (its distance and triangle): what decides
        which of several pieces of a detailed mesh a texel's normal comes from.

    Returns
    -------
    BakedNormals
        ``normals`` (H, W, 3) float32 and the ``mask``, with ``TEXEL_MISSED``
        where nothing was hit (those texels hold the flat normal); with
        ``hits``, the hits.

    Examples
    --------
    A plane baked from a copy tilted by 0.1 radians about y, 0.05 above it:
    every texel holds the tilted normal in the plane's frame (T = +x, B = +y).

    >>> import numpy as np
    >>> from pvtexmap.bake import bake_normals, rasterize_uv
    >>> from pvtexmap.bvh import MeshArrays
    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> tri = np.array([[0, 1, 2], [0, 2, 3]])
    >>> up = np.tile([0.0, 0, 1], (4, 1))
    >>> low = MeshArrays(pts, tri, up, np.tile([1.0, 0, 0], (4, 1)), np.ones(4))
    >>> tilt = np.array([np.sin(0.1), 0, np.cos(0.1)])
    >>> high_pts = pts * [1, 1, 0] + [0, 0, 0.05] - np.outer(pts[:, 0] - 0.5, [0, 0, np.tan(0.1)])
    >>> high = MeshArrays(high_pts, tri, np.tile(tilt, (4, 1)))
    >>> baked = bake_normals(rasterize_uv(pts[:, :2], tri, 8), low, high, max_distance=0.2)
    >>> np.allclose(baked.normals, tilt, atol=1e-7), int(baked.mask.max())
    (True, 1)
    """
    space = as_choice(space, "space", SPACES)
    low_triangles = _normals_of(low, "low")[1]
    high_points, high_triangles, high_normals = _normals_of(high, "high")
    _check_raster(raster, low_triangles.shape[0])
    max_distance = (default_max_distance(high_points) if max_distance is None
                    else as_distance(max_distance, "max_distance"))
    tangent_space = space == "tangent"
    height, width = raster.triangle.shape
    normals = np.empty((height, width, 3), np.float32)
    mask = raster.mask.copy()
    tree = Bvh(high_points, high_triangles, normals=high_normals)
    found = (np.empty((height, width)), np.empty((height, width), np.int64)) if hits else ()
    arrays = _normal_bake(raster, low, normals, mask, tangent_space, *found)
    _kernels.bake_normals(tree.kernel, arrays, max_distance, tangent_space)
    return BakedNormals(normals, mask, *found)


def _normal_bake(raster, low, out, mask, tangent_space, distance=None, triangle=None):
    """The kernels' arrays of a normal-map bake on ``raster`` of ``low`` (with its
    frames for ``tangent_space``), writing ``out`` (and each texel's hit, given
    ``distance`` and ``triangle``)."""
    low_points, low_triangles, low_normals = _normals_of(low, "low")
    tangents = handedness = None
    if tangent_space:
        if low.tangents is None or low.handedness is None:
            raise ValueError("a tangent-space bake needs the low mesh's tangents and "
                             "handedness; compute them with pvtexmap.tangent_frames")
        tangents = as_points(low.tangents, "low tangents").astype(np.float64)
        handedness = np.ascontiguousarray(low.handedness, dtype=np.float64)
        if tangents.shape[0] != low_points.shape[0] or handedness.shape != (low_points.shape[0],):
            raise ValueError("the low mesh needs one tangent and one handedness per point")
        if not np.isfinite(handedness).all():
            raise ValueError("low handedness has NaN or infinite values; recompute the frames")
    return _kernels.NormalBake(
        triangle=raster.triangle, barycentric=raster.barycentric,
        points=low_points.astype(np.float64), triangles=low_triangles.astype(np.int64),
        normals=low_normals.astype(np.float64), tangents=tangents, handedness=handedness,
        normals_out=out, mask=mask, distance_out=distance, triangle_out=triangle)


def tangent_space(raster, low, vectors):
    """Object-space vectors per texel written in the low mesh's tangent frames.

    The inverse of the decoder's frame, as :func:`bake_normals` writes its hits:
    ``c = M^-1 v``, normalized, for ``M = [T, B, N]`` with T and N
    interpolated (not normalized) and ``B = w * cross(N, T)``.

    Parameters
    ----------
    raster : Raster
        From :func:`rasterize_uv` on ``low``'s texture coordinates and triangles.
    low : pvtexmap.bvh.MeshArrays
        The mesh with its tangents and handedness.
    vectors : (H, W, 3) float array
        Object-space directions per texel (normalized here).

    Returns
    -------
    (H, W, 3) float32 array
        Unit vectors in each texel's frame; texels of no triangle keep theirs
        (normalized).

    Examples
    --------
    A plane whose frame is (x, y, z): object and tangent space agree.

    >>> import numpy as np
    >>> from pvtexmap.bake import rasterize_uv, tangent_space
    >>> from pvtexmap.bvh import MeshArrays
    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> tri = np.array([[0, 1, 2], [0, 2, 3]])
    >>> low = MeshArrays(pts, tri, np.tile([0.0, 0, 1], (4, 1)), np.tile([1.0, 0, 0], (4, 1)),
    ...                  np.ones(4))
    >>> up = np.broadcast_to([0.6, 0.0, 0.8], (4, 4, 3))
    >>> tilted = tangent_space(rasterize_uv(pts[:, :2], tri, 4), low, up)[1, 2]
    >>> tilted.astype(float).round(6).tolist()
    [0.6, 0.0, 0.8]
    """
    _check_raster(raster, as_triangles(low.triangles, None).shape[0])
    vectors = np.asarray(vectors, np.float64)
    if vectors.shape != raster.triangle.shape + (3,) or not np.isfinite(vectors).all():
        raise ValueError(f"vectors must be a finite {raster.triangle.shape + (3,)} array, got "
                         f"{vectors.shape}")
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    out = (vectors / np.where(length > 0, length, 1.0)).astype(np.float32)
    _kernels.tangent_space(_normal_bake(raster, low, out, raster.mask.copy(), True))
    return out


def height_normals(raster, uv, low, height, *, strength=1.0, wrap="repeat"):
    """The tangent-space normals of a mesh displaced by a height map, per texel.

    The surface ``S = P + s h n`` (``n`` the interpolated unit normal, ``s``
    the strength) has the tangents ``dS/du = dP/du + s dh/du n`` and
    ``dS/dv`` alike, to first order in ``h``; its normal is their cross
    product, on ``n``'s side. ``dP/du`` and ``dP/dv`` are the texel's triangle's
    (its edges through the inverse of its uv edges) and ``dh/du``, ``dh/dv``
    the map's central differences per unit of u and v, so any UV scale, shear
    or aspect is right, and so is the tilt of ``n`` against a flat triangle: a
    height map measured from a coarse mesh's facets (as :func:`bake_normals`'
    rays measure it) gives back the detailed surface's normals, and a constant
    one the facets' own. The normals are then written in the mesh's own
    tangent frames (:func:`tangent_space`), as :func:`bake_normals` writes the
    normals of the detailed surface.

    Parameters
    ----------
    raster : Raster
        From :func:`rasterize_uv` on ``uv`` and ``low``'s triangles, of the
        height map's size.
    uv : (N, 2) float array
        ``low``'s texture coordinates.
    low : pvtexmap.bvh.MeshArrays
        The mesh, with its tangents and handedness.
    height : (H, W) float array
        Heights in world units along the normals, row 0 at the top.
    strength : float, default: 1.0
        Scale of the heights.
    wrap : {"repeat", "clamp"}, default: "repeat"
        How the differences treat the image's borders.

    Returns
    -------
    (H, W, 3) float32 array
        Unit tangent-space normals, (0, 0, 1) outside the raster's triangles.

    Examples
    --------
    A plane 2 wide and 1 high mapped onto the whole (square) texture, with
    heights rising 0.5 per unit of x: every normal tilts to (-0.5, 0, 1).

    >>> import numpy as np
    >>> from pvtexmap.bake import height_normals, rasterize_uv
    >>> from pvtexmap.bvh import MeshArrays
    >>> pts = np.array([[0.0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]])
    >>> tri = np.array([[0, 1, 2], [0, 2, 3]])
    >>> uv = pts[:, :2] / [2, 1]
    >>> low = MeshArrays(pts, tri, np.tile([0.0, 0, 1], (4, 1)), np.tile([1.0, 0, 0], (4, 1)),
    ...                  np.ones(4))
    >>> x = (np.arange(8) + 0.5) / 8 * 2
    >>> normals = height_normals(rasterize_uv(uv, tri, 8), uv, low, np.tile(0.5 * x, (8, 1)),
    ...                          wrap="clamp")
    >>> (normals[3, 4] * np.sqrt(1.25)).round(6).tolist()
    [-0.5, 0.0, 1.0]
    """
    uv = as_uv(uv).astype(np.float64)
    low_points, low_triangles, low_normals = _normals_of(low, "low")
    if uv.shape[0] != low_points.shape[0]:
        raise ValueError(f"uv must have one row per point ({low_points.shape[0]}), got "
                         f"{uv.shape[0]}")
    _check_raster(raster, low_triangles.shape[0])
    h = np.asarray(height, np.float64)
    rows, cols = raster.triangle.shape
    if h.shape != (rows, cols):
        raise ValueError(f"height must be (H, W) = {(rows, cols)}, the raster's size, got "
                         f"{h.shape}")
    if not np.isfinite(h).all():
        raise ValueError("height has NaN or infinite values; fill them first "
                         "(pvtexmap.textures.fill with the bake's mask)")
    wrap = as_choice(wrap, "wrap", HEIGHT_WRAPS)
    d_col, d_row = slopes(h, wrap=wrap)
    # per triangle, dP/du and dP/dv: its edges through the inverse of its uv edges
    corners = low_points.astype(np.float64)[low_triangles]
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    t1, t2 = uv[low_triangles[:, 1]] - uv[low_triangles[:, 0]], \
        uv[low_triangles[:, 2]] - uv[low_triangles[:, 0]]
    det = t1[:, 0] * t2[:, 1] - t1[:, 1] * t2[:, 0]
    inv = np.where(det != 0, 1.0 / np.where(det != 0, det, 1.0), 0.0)[:, None]
    dp_du = (e1 * t2[:, 1, None] - e2 * t1[:, 1, None]) * inv
    dp_dv = (e2 * t1[:, 0, None] - e1 * t2[:, 0, None]) * inv
    inside = np.flatnonzero(raster.triangle.ravel() >= 0)
    f = raster.triangle.ravel()[inside]
    pu, pv = dp_du[f], dp_dv[f]
    strength = float(strength)
    h_u = strength * d_col.ravel()[inside] * cols  # per unit of u; v runs up, rows down
    h_v = -strength * d_row.ravel()[inside] * rows
    weights = raster.barycentric.reshape(-1, 3)[inside]
    n = sum(weights[:, k, None] * low_normals.astype(np.float64)[low_triangles[f, k]]
            for k in range(3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    # the displaced surface's tangents, dS/du = dP/du + dh/du n (and for v; the change of n
    # along the surface times h is second order), and its normal on n's side
    displaced = np.cross(pu + h_u[:, None] * n, pv + h_v[:, None] * n)
    side = np.where((np.cross(pu, pv) * n).sum(axis=1) < 0, -1.0, 1.0)
    normals = np.zeros((rows * cols, 3))
    normals[:, 2] = 1.0
    flat = ~(np.linalg.norm(displaced, axis=1) > 0)  # a triangle with no area in uv
    displaced[flat] = n[flat]
    normals[inside] = displaced * side[:, None]
    return tangent_space(raster, low, normals.reshape(rows, cols, 3))


def missed(mask):
    """How many texels of a bake's mask are flagged ``TEXEL_MISSED``.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.bake import missed
    >>> missed(np.array([[1, 5], [2, 6]], np.uint8))
    2
    """
    return int(np.count_nonzero(np.asarray(mask) & TEXEL_MISSED))


def colorize(values, colors, *, clim):
    """Scalars through a colour table, as matplotlib maps them.

    Parameters
    ----------
    values : array
        Scalars, any shape.
    colors : (K, C) uint8 array
        The table, low values first (for example 256 RGB rows of a colour map).
    clim : (float, float)
        The values that map to the first and the last colour (clipped beyond).

    Returns
    -------
    (..., C) uint8 array
        ``colors[min(floor((v - lo) / (hi - lo) * K), K - 1)]``, the first
        colour everywhere when ``lo == hi``.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.bake import colorize
    >>> table = np.array([[0, 0, 0], [255, 255, 255]], np.uint8)
    >>> colorize(np.array([0.0, 0.49, 0.5, 7.0]), table, clim=(0, 1))[:, 0].tolist()
    [0, 0, 255, 255]
    """
    colors = np.asarray(colors)
    if colors.dtype != np.uint8 or colors.ndim != 2 or colors.shape[0] == 0:
        raise ValueError(f"colors must be a (K, C) uint8 table, got {colors.dtype} {colors.shape}")
    lo, hi = (float(c) for c in clim)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
        raise OptionError(f"{OPTION} must be two finite numbers, low <= high, got {clim!r}",
                          "clim")
    values = np.asarray(values, dtype=np.float64)
    if hi == lo:
        index = np.zeros(values.shape, np.intp)
    else:
        scaled = (values - lo) * (colors.shape[0] / (hi - lo))
        index = np.clip(np.floor(scaled), 0, colors.shape[0] - 1).astype(np.intp)
    return colors[index]


def scale_to_unorm(values, dtype, *, clim=None, mask=None):
    """Values scaled from ``clim`` to the full range of an unsigned dtype (for a PNG).

    Parameters
    ----------
    values : array
        A baked image (float or integer).
    dtype : numpy.dtype
        uint8 or uint16.
    clim : (float, float), optional
        The values that become 0 and the full value; by default the range of
        ``values`` where ``mask`` is set (and not ``TEXEL_MISSED``), or of all.
    mask : (H, W) array, optional
        A bake's mask.

    Returns
    -------
    array of ``dtype``
        Rounded, clipped; 0 where ``lo == hi``.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.bake import scale_to_unorm
    >>> scale_to_unorm(np.array([[-1.0, 0.0, 1.0]]), np.uint8).tolist()
    [[0, 128, 255]]
    """
    values = np.asarray(values, dtype=np.float64)
    dtype = np.dtype(dtype)
    if clim is None:
        used = values
        if mask is not None:
            keep = (np.asarray(mask) > 0) & ((np.asarray(mask) & TEXEL_MISSED) == 0)
            used = values[keep] if keep.any() else values
        clim = (float(used.min()), float(used.max())) if used.size else (0.0, 1.0)
    lo, hi = (float(c) for c in clim)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
        raise OptionError(f"{OPTION} must be two finite numbers, low <= high, got {clim!r}",
                          "clim")
    full = float(np.iinfo(dtype).max)
    scaled = np.zeros_like(values) if hi == lo else (values - lo) * (full / (hi - lo))
    return np.rint(np.clip(scaled, 0.0, full)).astype(dtype)


def bake_memory(size, texel_bytes, *, triangles=0):
    """The estimated peak memory of a bake, in bytes.

    Parameters
    ----------
    size : int or (int, int)
        The image: ``W = H = size``, or ``(W, H)``.
    texel_bytes : int
        The bake's bytes per texel (``NORMAL_MAP_TEXEL_BYTES`` and the others
        of this module; see its table).
    triangles : int, default: 0
        The triangles of the meshes the bake searches and reads.

    Returns
    -------
    int
        ``W * H * texel_bytes + triangles * TRIANGLE_BYTES``.

    Examples
    --------
    >>> from pvtexmap.bake import NORMAL_MAP_TEXEL_BYTES, bake_memory
    >>> bake_memory(4096, NORMAL_MAP_TEXEL_BYTES, triangles=100_000) / 1e9
    1.231959552
    """
    width, height = as_size(size)
    return width * height * int(texel_bytes) + int(triangles) * TRIANGLE_BYTES


def available_memory():
    """The memory a new allocation can have without swapping, in bytes, or None if unknown.

    Linux's estimate (``MemAvailable`` in ``/proc/meminfo``: free memory and
    the caches it can drop), else the free pages ``os.sysconf`` counts
    (``SC_AVPHYS_PAGES``, without the caches), else None.

    Examples
    --------
    >>> from pvtexmap.bake import available_memory
    >>> available = available_memory()
    >>> available is None or available > 0
    True
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as info:
            for line in info:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024  # the figure is in KiB
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None


def require_memory(needed, what):
    """Refuse a bake that needs more memory than is available.

    Parameters
    ----------
    needed : int
        Its estimated peak in bytes (:func:`bake_memory`).
    what : str
        The bake, for the message (``"a 16384 x 16384 normal map"``).

    Raises
    ------
    ValueError
        ``needed`` exceeds :func:`available_memory` (nothing is checked when
        that is unknown). The message says how much each needs and what to do.

    Examples
    --------
    >>> from pvtexmap.bake import require_memory
    >>> require_memory(1, "a 1 x 1 image")  # one byte is always there
    """
    available = available_memory()
    if available is not None and needed > available:
        raise OptionError(
            f"{what} needs about {_in_units(needed)} of memory at its peak, but "
            f"{_in_units(available)} is available; bake a smaller size (half the width "
            f"and height needs a quarter of the memory) or free memory", advice="memory")


def _in_units(count):
    return f"{count / 1e9:.1f} GB" if count >= 1e9 else f"{count / 1e6:.1f} MB"


class BakedMap(NamedTuple):
    """A baked map, its mask and the values its integer pixels stand for (what
    ``bake_ao``, ``bake_thickness``, ``bake_height`` and the other map bakes return).

    Attributes
    ----------
    image : (H, W) or (H, W, C) array
        Row 0 at the top (v = 1): float32 values, or uint8/uint16 pixels.
    mask : (H, W) uint8
        Bit flags per texel, as for :class:`BakedImage`.
    range : (float, float) or None
        For uint8/uint16 pixels: the values that 0 and the full pixel value
        stand for (``value = lo + pixel / full * (hi - lo)``; glTF and game
        engines take a displacement's scale and offset from it); None where
        the pixels are the values themselves (float32, and colours).
    """

    image: np.ndarray
    mask: np.ndarray
    range: tuple | None


def _fan_arrays(points, normals, mesh, samples, max_distance, seed, *, need_normals):
    """The checked arguments of the hemisphere bakes: the origins, unit normals, tree
    and settings."""
    samples = as_count(samples, "samples", low=1, high=MAX_SAMPLES)
    max_distance = as_distance(max_distance, "max_distance")
    seed = as_count(seed, "seed", low=0, high=2**63 - 1)
    points = as_points(points).astype(np.float64)
    normals = as_points(normals, "normals").astype(np.float64)
    if normals.shape != points.shape:
        raise ValueError(f"normals must have one row per point ({points.shape[0]}), got "
                         f"{normals.shape[0]}")
    length = np.linalg.norm(normals, axis=1)
    if not (length > 0).all():
        raise ValueError(f"normals has {int(np.count_nonzero(length == 0))} zero row(s); "
                         "every point needs a direction to look in")
    if isinstance(mesh, Bvh):
        tree = mesh
    else:
        mesh_points = as_points(mesh.points, "mesh points")
        if need_normals and mesh.normals is None:
            raise ValueError("a thickness bake needs the mesh's point normals (the far side's "
                             "orientation)")
        tree = Bvh(mesh_points, mesh.triangles,
                   normals=mesh.normals if need_normals else None)
    return points, normals / length[:, None], tree, samples, max_distance, seed


def ambient_occlusion(points, normals, mesh, *, samples=SAMPLES, max_distance, seed=0,
                      bent_normals=False):
    """The fraction of a cosine-weighted hemisphere of rays that escapes a mesh.

    From every point, ``samples`` rays leave about its normal, cosine-weighted
    (so the fraction is the irradiance a uniform sky gives, relative to an open
    surface's): ray ``s`` takes the lattice point
    ``(x1, x2) = ((s + 1/2) / S + a, s g + b) mod 1`` (``g`` the golden
    ratio's fraction, ``(a, b)`` a shift per point drawn from ``seed`` and the
    point's index), ``sin^2(theta) = x1``, ``phi = 2 pi x2``: ``S`` strata of
    equal weight, spread in ``phi``. A ray that meets a triangle between
    ``RAY_OFFSET * max_distance`` (which skips the surface the ray starts on)
    and ``max_distance`` is occluded. The result depends on ``seed``, the points
    and the mesh only: the same bit for bit on any number of threads.

    Parameters
    ----------
    points : (K, 3) float array
        Where the rays start (points on ``mesh``, or anywhere).
    normals : (K, 3) float array
        The hemisphere's axis per point (normalized here; none zero).
    mesh : pvtexmap.bvh.MeshArrays or pvtexmap.bvh.Bvh
        What occludes (normals unused).
    samples : int, default: 64
        Rays per point (1 to ``MAX_SAMPLES``).
    max_distance : float
        How far an occluder counts.
    seed : int, default: 0
        The lattice shifts' seed (0 or more).
    bent_normals : bool, default: False
        Also return the mean direction of the rays that escape (normalized;
        the normal where none does).

    Returns
    -------
    Occlusion
        ``visible`` (K,) float64 in [0, 1] and ``bent`` (K, 3) float64 (None
        without ``bent_normals``).

    Examples
    --------
    A point at the centre of a unit square's face, half a unit below a
    mirror-image square: with rays of length 1, those within 63.4 degrees of
    the normal meet it (``tan = 1 / 0.5 = 2``), 80% of a cosine-weighted
    hemisphere (``sin^2``), so 20% escape.

    >>> import numpy as np
    >>> from pvtexmap.bake import ambient_occlusion
    >>> from pvtexmap.bvh import MeshArrays
    >>> big = np.array([[-50.0, -50, 0.5], [50, -50, 0.5], [50, 50, 0.5], [-50, 50, 0.5]])
    >>> roof = MeshArrays(big, np.array([[0, 1, 2], [0, 2, 3]]), None)
    >>> occlusion = ambient_occlusion([[0.0, 0, 0]], [[0, 0, 1]], roof, samples=1000,
    ...                               max_distance=0.5 * np.sqrt(5))
    >>> float(occlusion.visible[0])
    0.2
    """
    points, normals, tree, samples, max_distance, seed = _fan_arrays(
        points, normals, mesh, samples, max_distance, seed, need_normals=False)
    visible = np.empty(points.shape[0])
    bent = np.empty((points.shape[0] if as_flag(bent_normals, "bent_normals") else 0, 3))
    _kernels.hemisphere(tree.kernel, _kernels.RayFan(points, normals, visible, bent), samples,
                        RAY_OFFSET * max_distance, max_distance, seed, False)
    return Occlusion(visible, bent if bent.shape[0] else None)


def thickness(points, normals, mesh, *, samples=SAMPLES, max_distance, seed=0):
    """How thick a closed mesh is behind each of its points.

    The rays of :func:`ambient_occlusion` about the inverted normal find the
    far side: per ray its hit's tangent plane (the mesh's interpolated normal
    ``m`` there), at distance ``d = (q - p) . m`` from the point ``p``. The
    thickness is ``2 sum(d) / sum(1 - n . m)`` over the rays that hit within
    ``max_distance`` (``n`` the outward normal at ``p``): across two parallel
    walls (``1 - n . m = 2``) their separation, on a sphere (a chord at angle
    ``gamma`` from the centre: ``d = r (1 - cos gamma)``) its diameter, the
    same for every ray; elsewhere a mean over the rays that weighs those
    crossing the mesh squarely most. ``max_distance`` where no ray hits, and
    at most that.

    Parameters
    ----------
    points : (K, 3) float array
        Points on ``mesh``.
    normals : (K, 3) float array
        Their outward normals (normalized here; none zero).
    mesh : pvtexmap.bvh.MeshArrays or pvtexmap.bvh.Bvh
        A closed mesh with outward point normals (a Bvh built with them).
    samples, max_distance, seed
        As for :func:`ambient_occlusion`.

    Returns
    -------
    (K,) float64 array
        The thickness per point, in ``[0, max_distance]``.

    Examples
    --------
    A sphere of radius 0.5 is 1 thick everywhere:

    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.bake import thickness
    >>> from pvtexmap.bvh import MeshArrays
    >>> ball = pv.Sphere(radius=0.5, theta_resolution=200, phi_resolution=200)
    >>> mesh = MeshArrays(ball.points, ball.regular_faces, ball.points)
    >>> p = ball.points[[0, 5000]]  # two of its points
    >>> thickness(p, p, mesh, max_distance=2).round(3).tolist()
    [1.0, 1.0]
    """
    points, normals, tree, samples, max_distance, seed = _fan_arrays(
        points, normals, mesh, samples, max_distance, seed, need_normals=True)
    values = np.empty(points.shape[0])
    _kernels.hemisphere(tree.kernel, _kernels.RayFan(points, normals, values, np.empty((0, 3))),
                        samples, RAY_OFFSET * max_distance, max_distance, seed, True)
    return values


class Curvatures(NamedTuple):
    """Discrete curvatures per point (the result of :func:`point_curvatures`).

    Attributes
    ----------
    mean : (N,) float64
        Mean curvature, positive where the surface bends away from its normals
        (a sphere with outward normals: ``1 / r``).
    gaussian : (N,) float64
        Gaussian curvature (a sphere: ``1 / r^2``; a saddle: negative).
    """

    mean: np.ndarray
    gaussian: np.ndarray


def point_curvatures(points, triangles, normals):
    """Mean and Gaussian curvature at each point of a triangle mesh.

    Meyer, Desbrun, Schröder and Barr's operators ("Discrete differential-geometry
    operators for triangulated 2-manifolds", 2003): the mean curvature is half
    the length of the cotangent Laplacian of the positions over the point's
    mixed Voronoi area, signed by the normal; the Gaussian curvature the angle
    deficit (``2 pi`` less the corner angles; ``pi`` at a boundary point) over the
    same area. Points must be welded (a seam's copies of a point see only their
    side).

    Parameters
    ----------
    points : (N, 3) float array
    triangles : (M, 3) int array
    normals : (N, 3) float array
        Outward normals per point: the sign of the mean curvature.

    Returns
    -------
    Curvatures
        ``mean`` and ``gaussian`` (N,) float64; 0 at a point no triangle with
        an area uses.

    Examples
    --------
    A unit sphere: mean curvature 1, Gaussian 1, within the tessellation's error.

    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.bake import point_curvatures
    >>> ball = pv.Sphere(radius=1.0, theta_resolution=100, phi_resolution=100)
    >>> curvatures = point_curvatures(ball.points, ball.regular_faces, ball.points)
    >>> round(float(np.median(curvatures.mean)), 3), round(float(np.median(curvatures.gaussian)), 3)
    (1.0, 1.0)
    """
    points = as_points(points).astype(np.float64)
    triangles = as_triangles(triangles, points.shape[0]).astype(np.int64)
    normals = as_points(normals, "normals").astype(np.float64)
    if normals.shape != points.shape:
        raise ValueError(f"normals must have one row per point ({points.shape[0]}), got "
                         f"{normals.shape[0]}")
    n = points.shape[0]
    corners = points[triangles]  # (M, 3, 3)
    # edge k is opposite corner k: from corner k + 1 to corner k + 2
    edges = np.stack([corners[:, (k + 2) % 3] - corners[:, (k + 1) % 3] for k in range(3)], axis=1)
    doubled = np.linalg.norm(np.cross(edges[:, 0], edges[:, 1]), axis=1)  # twice the area
    used = doubled > 0
    triangles, corners, edges, doubled = triangles[used], corners[used], edges[used], doubled[used]
    # the angle at corner k, between the edges that meet there, and its cotangent
    angles = np.empty((triangles.shape[0], 3))
    cotangents = np.empty_like(angles)
    for k in range(3):
        a, b = -edges[:, (k + 2) % 3], edges[:, (k + 1) % 3]
        dot = (a * b).sum(axis=1)
        angles[:, k] = np.arctan2(doubled, dot)
        cotangents[:, k] = dot / doubled
    laplacian = np.zeros((n, 3))
    for k in range(3):  # the cotangent at k weighs the edge between the other two corners
        i, j = triangles[:, (k + 1) % 3], triangles[:, (k + 2) % 3]
        term = cotangents[:, k, None] * (points[i] - points[j])
        np.add.at(laplacian, i, term)
        np.add.at(laplacian, j, -term)
    # the mixed area: Voronoi for triangles without an obtuse angle, else halves and quarters
    area = np.zeros(n)
    squared = (edges**2).sum(axis=2)
    obtuse = angles > np.pi / 2
    for k in range(3):
        voronoi = (squared[:, (k + 1) % 3] * cotangents[:, (k + 1) % 3]
                   + squared[:, (k + 2) % 3] * cotangents[:, (k + 2) % 3]) / 8
        share = np.where(obtuse[:, k], doubled / 4,
                         np.where(obtuse.any(axis=1), doubled / 8, voronoi))
        np.add.at(area, triangles[:, k], share)
    deficit = np.zeros(n)
    np.add.at(deficit, triangles.ravel(), angles.ravel())
    boundary = _boundary_points(triangles, n)
    deficit = np.where(boundary, np.pi, 2 * np.pi) - deficit
    safe = np.where(area > 0, area, 1.0)
    mean = np.linalg.norm(laplacian, axis=1) / (4 * safe)
    mean *= np.where((laplacian * normals).sum(axis=1) < 0, -1.0, 1.0)
    return Curvatures(np.where(area > 0, mean, 0.0), np.where(area > 0, deficit / safe, 0.0))


def _boundary_points(triangles, n):
    """Which of ``n`` points lie on an edge only one triangle has."""
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]],
                                    triangles[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    boundary = np.zeros(n, bool)
    boundary[unique[counts == 1].ravel()] = True
    return boundary
