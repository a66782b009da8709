"""Tangent frames from texture coordinates, computed the MikkTSpace way.

A tangent-space normal map is baked against a tangent basis; the one bakers
use (Blender, Substance, Unity, Unreal, and glTF when a file carries no
tangents) is MikkTSpace. This module computes that basis from UV deltas:

1. Per triangle, the seed formula (:func:`triangle_tangents`):
   ``T = (dv2 dPos1 - dv1 dPos2) / (du1 dv2 - dv1 du2)``,
   ``B = (dPos2 - du2 T) / dv2``.
2. Per point, as MikkTSpace does: points with identical position, normal and
   texture coordinates count as one; the corners of a point are grouped by
   shared edges, never joining corners of opposite UV orientation (mirrored
   charts); each group sums its triangles' unit tangents projected onto the
   point normal and weighted by the corner angle (measured in the tangent
   plane), and the sum is normalized.
3. Handedness ``w = +1`` where the UV triangle winds counter-clockwise (u, v,
   normal right-handed), ``-1`` on mirrored charts, and
   ``B = w * cross(N, T)`` as glTF defines it.

Triangles with zero UV area or zero area add nothing (they join the group of a
neighbour, as in MikkTSpace); a frame left with no tangent gets a unit vector
orthogonal to its normal (the x axis projected on the tangent plane, or y when
the normal is close to x), never NaN.

Where the corners of one point need different frames (mirror lines, fans that
only touch at the point) the point is split like a UV seam, through
:func:`pvtexmap.split_points`.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from . import kernels as _k
from ._checks import as_points, as_triangles
from .seams import split_points

_ANY = _k.FRAME_ANY
_DEGENERATE = _k.FRAME_DEGENERATE


class TangentFrames(NamedTuple):
    """Per-point tangent frames (the result of :func:`tangent_frames`).

    Attributes
    ----------
    tangents : (P, 3) float32
        Unit tangents, orthogonal to the point normals. ``P`` is the number of
        input points plus the copies made by the split (``len(source)``).
    bitangents : (P, 3) float32
        ``handedness * cross(N, T)``.
    handedness : (P,) float32
        +1 or -1.
    triangles : (M, 3) int64
        Connectivity; split corners point at the copies.
    source : (S,) int64
        For copy ``N + i``, the point it was copied from (empty without split).
    corners : (C,) int64
        Flat corner ids (``3 * triangle + corner``) whose frame differs from
        the frame of their input point; with ``split`` exactly these were split.
    corner_tangents : (C, 3) float32
        Their tangents.
    corner_handedness : (C,) float32
        Their handedness.
    """

    tangents: np.ndarray
    bitangents: np.ndarray
    handedness: np.ndarray
    triangles: np.ndarray
    source: np.ndarray
    corners: np.ndarray
    corner_tangents: np.ndarray
    corner_handedness: np.ndarray


class CornerFrames(NamedTuple):
    """MikkTSpace's per-corner output (the result of :func:`mikktspace_corners`).

    Attributes
    ----------
    tangents : (M, 3, 3) float32
        Unit tangent of every triangle corner.
    bitangents : (M, 3, 3) float32
        MikkTSpace's own bitangent: the angle-weighted, projected, normalized
        per-triangle B (``vOt``); orthogonal to N, not always to T.
    magnitudes : (M, 3, 2) float32
        MikkTSpace's ``fMagS`` and ``fMagT``: the angle-weighted lengths of the
        unnormalized seed T and B (world units per unit of u and of v).
    handedness : (M, 3) float32
        +1 where the UV orientation is preserved, else -1 (glTF's ``w``).
    """

    tangents: np.ndarray
    bitangents: np.ndarray
    magnitudes: np.ndarray
    handedness: np.ndarray


def _as_uv(uv, n_points):
    arr = np.asarray(uv)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"uv must be a numeric (N, 2) array, got dtype {arr.dtype}")
    if arr.dtype not in (np.float32, np.float64):
        arr = arr.astype(np.float64)
    if arr.ndim != 2 or arr.shape[1] < 2 or arr.shape[0] != n_points:
        raise ValueError(
            f"uv must have shape ({n_points}, 2) (one (u, v) per point), got {arr.shape}"
        )
    arr = arr[:, :2]
    if not np.isfinite(arr).all():
        raise ValueError(
            "texture coordinates contain NaN or infinite values; recompute them "
            "(for example with mesh.texmap.planar())"
        )
    return arr


def _as_normals(normals, n_points):
    arr = as_points(normals, "normals")
    if arr.shape[0] != n_points:
        raise ValueError(
            f"normals must have one row per point ({n_points}), got {arr.shape[0]}"
        )
    return arr


def triangle_tangents(points, triangles, uv):
    """Tangent and bitangent of every triangle from its UV deltas (the seed formula).

    With ``dPos1 = p1 - p0``, ``dPos2 = p2 - p0``, ``dUV1 = uv1 - uv0`` and
    ``dUV2 = uv2 - uv0``, solving ``dPos = dUV.x * T + dUV.y * B`` gives::

        T = (dUV2.y * dPos1 - dUV1.y * dPos2) / (dUV2.y * dUV1.x - dUV1.y * dUV2.x)
        B = (dPos2 - dUV2.x * T) / dUV2.y

    (B is evaluated as ``(dUV1.x * dPos2 - dUV2.x * dPos1) / det``, the same
    value, which also holds where ``dUV2.y`` is 0). T and B are the surface's
    derivatives along u and v, not unit vectors.

    Parameters
    ----------
    points : (N, 3) array_like
        Point coordinates.
    triangles : (M, 3) array_like of int
        Triangle connectivity.
    uv : (N, 2) array_like
        Texture coordinates per point.

    Returns
    -------
    tangents, bitangents : (M, 3) numpy.ndarray of float64
        Zero rows for triangles with zero UV area or zero area.

    Examples
    --------
    A right triangle whose u runs along x and v along y:

    >>> import numpy as np
    >>> from pvtexmap import triangle_tangents
    >>> pts = np.array([[0.0, 0, 0], [2, 0, 0], [0, 3, 0]])
    >>> t, b = triangle_tangents(pts, [[0, 1, 2]], pts[:, :2] / [2, 3])
    >>> t.tolist(), b.tolist()
    ([[2.0, 0.0, 0.0]], [[0.0, 3.0, 0.0]])
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    uv = _as_uv(uv, points.shape[0])
    m = triangles.shape[0]
    tangents = np.empty((m, 3))
    bitangents = np.empty((m, 3))
    flags = np.empty(m, np.uint8)
    _k.triangle_frames(points, triangles, uv, tangents, bitangents, np.empty((0, 2)), flags,
                       False)
    return tangents, bitangents


def smooth_normals(points, triangles):
    """Angle-weighted point normals (unit; zero for points no triangle uses).

    Each triangle adds its unit normal, weighted by its angle at the point.
    Points are never split and the triangle order is kept.

    Parameters
    ----------
    points : (N, 3) array_like
        Point coordinates.
    triangles : (M, 3) array_like of int
        Triangle connectivity (counter-clockwise seen from outside).

    Returns
    -------
    (N, 3) numpy.ndarray of float64

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.tangents import smooth_normals
    >>> smooth_normals([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])[0].tolist()
    [0.0, 0.0, 1.0]
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    out = np.empty((points.shape[0], 3))
    _k.smooth_normals(points, triangles, out)
    return out


class _Mesh(NamedTuple):
    """Everything the per-point and per-corner passes share."""

    points: np.ndarray
    triangles: np.ndarray
    normals: np.ndarray  # what the tangents are projected on (MikkTSpace's)
    unit_normals: np.ndarray  # what B is built from
    vid: np.ndarray  # welded ids (empty: every point is its own)
    offsets: np.ndarray
    corners: np.ndarray
    flags: np.ndarray
    tface: np.ndarray
    bface: np.ndarray
    mags: np.ndarray
    largest: int


_UNIT_TOLERANCE = 1e-3


def _normals(points, triangles, normals):
    """The normals MikkTSpace projects on, and unit normals for the bitangents.

    MikkTSpace assumes unit normals and uses them as given, so rounded ones
    (normals stored with a few decimals) are kept as they are, as a baker
    keeps them; rows whose length is off 1 by more than 0.1% are normalized,
    zero rows are kept (MikkTSpace then does not project). The unit normals
    are the normalized rows, with zero rows replaced by the angle-weighted
    normal of the point's triangles, or (0, 0, 1) for a point without any.
    """
    zero, off = _k.normal_lengths(normals, _UNIT_TOLERANCE)
    if not zero and not off:
        return normals, normals
    unit = np.empty(normals.shape)
    _k.unit_rows(normals, unit)
    mikk = normals
    if off:
        lengths = np.linalg.norm(normals, axis=1)
        mikk = np.where((np.abs(lengths - 1.0) > _UNIT_TOLERANCE)[:, None], unit, normals)
    if zero:
        rows = np.flatnonzero(~unit.any(axis=1))
        smooth = np.empty((points.shape[0], 3))
        _k.smooth_normals(points, triangles, smooth)
        unit[rows] = smooth[rows]
        unit[rows[~smooth[rows].any(axis=1)]] = (0.0, 0.0, 1.0)
    return mikk, unit


def _prepare(points, triangles, normals, uv, *, full):
    points = as_points(points)
    n = points.shape[0]
    triangles = as_triangles(triangles, n)
    raw_normals = _as_normals(normals, n)
    uv = _as_uv(uv, n)
    mikk_normals, unit_normals = _normals(points, triangles, raw_normals)
    rep = np.empty(n, np.int64)
    threads = numba.get_num_threads()
    vid = rep if _k.weld_points(points, raw_normals, uv, rep, threads) else np.empty(0, np.int64)
    m = triangles.shape[0]
    tface = np.empty((m, 3), np.float32)
    bface = np.empty((m if full else 0, 3), np.float32)
    mags = np.empty((m if full else 0, 2), np.float32)
    flags = np.empty(m, np.uint8)
    _k.triangle_frames(points, triangles, uv, tface, bface, mags, flags, True)
    n_good = m - int(np.count_nonzero(flags & _DEGENERATE)) if m else 0
    offsets = np.empty(n + 1, np.int64)
    corners = np.empty(3 * n_good, np.int32 if 3 * m < 2**31 else np.int64)
    largest = _k.corner_lists(triangles, vid, flags, n, offsets, corners, threads)
    if np.any(flags & _ANY):
        _k.resolve_any_orientation(triangles, vid, offsets, corners, flags, largest)
    return _Mesh(points, triangles, mikk_normals, unit_normals, vid, offsets, corners, flags,
                 tface, bface, mags, max(largest, 1))


def _corners_at(mesh, verts):
    """Per-corner frames at the (welded) points ``verts``: flat ids and the kernel outputs."""
    counts = mesh.offsets[verts + 1] - mesh.offsets[verts]
    out_offsets = np.zeros(verts.size + 1, np.int64)
    np.cumsum(counts, out=out_offsets[1:])
    total = int(out_offsets[-1])
    full = mesh.bface.shape[0] > 0
    out_t = np.empty((total, 3), np.float32)
    out_b = np.empty((total, 3), np.float32)
    out_w = np.empty(total, np.float32)
    out_mb = np.empty((total if full else 0, 3), np.float32)
    out_mag = np.empty((total if full else 0, 2), np.float32)
    _k.corner_frames(mesh.points, mesh.triangles, mesh.vid, mesh.normals, mesh.unit_normals,
                     mesh.offsets,
                     mesh.corners, mesh.flags, mesh.tface, mesh.bface, mesh.mags, mesh.largest,
                     verts, out_offsets, out_t, out_b, out_w, out_mb, out_mag,
                     numba.get_num_threads())
    # flat corner ids in the same order: the concatenated corner lists of verts
    starts = np.repeat(mesh.offsets[verts] - out_offsets[:-1], counts)
    ids = mesh.corners[starts + np.arange(total)].astype(np.int64)
    return ids, out_t, out_b, out_w, out_mb, out_mag


def _degenerate_corners(mesh, ids, values):
    """Frames of the corners of degenerate triangles, as MikkTSpace's epilogue gives them.

    A degenerate corner copies the frame of the first good corner at its
    (welded) point; ``ids``/``values`` (sorted by id) are the known per-corner
    frames, which include those corners. Corners at points without any good
    corner get the frame nobody reached: the fallback tangent and w = -1, or
    with MikkTSpace's full output (width 9) its default frame. Returns
    (flat ids, values).
    """
    faces = np.flatnonzero(mesh.flags & _DEGENERATE)
    flat = (3 * faces[:, None] + np.arange(3)).ravel()
    pts = mesh.triangles.reshape(-1)[flat]
    welded = mesh.vid[pts] if mesh.vid.size else pts
    has_good = mesh.offsets[welded + 1] > mesh.offsets[welded]
    out = np.empty((flat.size, values.shape[1]), values.dtype)
    first = mesh.corners[mesh.offsets[welded[has_good]]].astype(np.int64)
    out[has_good] = values[np.searchsorted(ids, first)]
    lone = pts[~has_good]
    if values.shape[1] > 4:  # T, w, MikkTSpace's B, magnitudes
        out[~has_good] = (1.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 1.0, 1.0)
    else:
        fallback = np.empty((lone.size, 3))
        _k.fallback_tangents(mesh.unit_normals, lone, fallback)
        out[~has_good, :3] = fallback
        out[~has_good, 3] = -1.0
    return flat, out


def tangent_frames(points, triangles, normals, uv, *, split=True):
    """Tangent, bitangent and handedness per point, in agreement with MikkTSpace.

    See the module notes (:mod:`pvtexmap.tangents`) for the algorithm. Where
    the corners of one point need different frames (a mirror line of the UV
    layout, fans that only touch at the point), ``split=True`` gives those
    corners copies of the point (as :func:`pvtexmap.split_points` does for UV
    seams), so every corner gets exactly its MikkTSpace frame.
    ``split=False`` keeps the topology: each such point keeps the frame of its
    last corner (the rule of the usual per-vertex MikkTSpace bindings), and the
    other corners' frames are only reported in ``corners``/``corner_*``; a
    renderer then interpolates one frame across the mirror line, so the normal
    map's shading is wrong on the triangles at it.

    Parameters
    ----------
    points : (N, 3) array_like
        Point coordinates.
    triangles : (M, 3) array_like of int
        Triangle connectivity.
    normals : (N, 3) array_like
        Point normals (need not be unit; zero rows get the angle-weighted
        normal of their triangles).
    uv : (N, 2) array_like
        Texture coordinates, v up.
    split : bool, default: True
        Split points whose corners need different frames.

    Returns
    -------
    TangentFrames
        ``tangents``, ``bitangents``, ``handedness`` per point (input points
        first, then the copies), the connectivity and ``source`` of the copies,
        and the corners whose frame differs from their input point's.

    Examples
    --------
    A square mapped as a mirror image on its two halves: u runs along +x on
    the lower-left triangle and along -x on the upper-right one, so the two
    shared points (1 and 3) need two frames. They keep the frame of their last
    triangle and copies 4 and 5 take the first triangle's.

    >>> import numpy as np
    >>> from pvtexmap import tangent_frames
    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> tri = np.array([[0, 1, 3], [1, 2, 3]])
    >>> uv = np.array([[0.0, 0], [1, 0], [0, 1], [1, 1]])
    >>> frames = tangent_frames(pts, tri, np.tile([0.0, 0, 1], (4, 1)), uv)
    >>> frames.handedness.tolist()
    [1.0, -1.0, -1.0, -1.0, 1.0, 1.0]
    >>> frames.tangents[[1, 4]].tolist(), frames.source.tolist()
    ([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [1, 3])
    >>> frames.triangles.tolist()
    [[0, 4, 5], [1, 2, 3]]
    """
    mesh = _prepare(points, triangles, normals, uv, full=False)
    n = mesh.points.shape[0]
    tangents = np.empty((n, 3), np.float32)
    bitangents = np.empty((n, 3), np.float32)
    handedness = np.empty(n, np.float32)
    mixed = np.zeros(n, np.uint8)
    _k.point_frames(mesh.points, mesh.triangles, mesh.vid, mesh.normals, mesh.unit_normals,
                    mesh.offsets,
                    mesh.corners, mesh.flags, mesh.tface, mesh.largest,
                    tangents, bitangents, handedness, mixed, numba.get_num_threads())
    verts = np.flatnonzero(mixed)
    has_degenerate = bool(np.any(mesh.flags & _DEGENERATE))
    if verts.size == 0 and not has_degenerate:
        empty = np.zeros(0, np.int64)
        return TangentFrames(tangents, bitangents, handedness, mesh.triangles, empty, empty,
                             np.zeros((0, 3), np.float32), np.zeros(0, np.float32))
    ids, c_t, c_b, c_w, _, _ = _corners_at(mesh, verts)
    values = np.column_stack([c_t, c_w])
    if has_degenerate:
        # the first good corner of every point is known: mixed points are in ids,
        # the others have one frame, the point's own
        good_first = mesh.corners[mesh.offsets[:-1][mesh.offsets[1:] > mesh.offsets[:-1]]]
        simple_first = good_first[~np.isin(good_first, ids)].astype(np.int64)
        simple_pts = mesh.triangles.reshape(-1)[simple_first]
        known_ids = np.concatenate([ids, simple_first])
        known = np.concatenate([values, np.column_stack([tangents[simple_pts],
                                                         handedness[simple_pts]])])
        order = np.argsort(known_ids)
        d_ids, d_values = _degenerate_corners(mesh, known_ids[order], known[order])
        ids = np.concatenate([ids, d_ids])
        values = np.concatenate([values, d_values.astype(values.dtype)])
    order = np.argsort(ids)
    ids, values = ids[order], values[order]
    # every point these corners belong to takes the frame of its last corner
    pts = mesh.triangles.reshape(-1)[ids]
    by_point = np.lexsort((ids, pts))
    last = by_point[np.r_[pts[by_point][1:] != pts[by_point][:-1], True]]
    point_values = np.column_stack([tangents, handedness])
    point_values[pts[last]] = values[last]
    differ = np.flatnonzero((values != point_values[pts]).any(axis=1))
    corners, corner_values = ids[differ], values[differ]
    result = split_points(mesh.triangles, point_values, corners, corner_values) if split else None
    if result is None or result.source.size == 0:
        final_values, tri, source = point_values, mesh.triangles, np.zeros(0, np.int64)
    else:
        final_values, tri, source = result.values, result.triangles, result.source
    tangents = np.ascontiguousarray(final_values[:, :3])
    handedness = np.ascontiguousarray(final_values[:, 3])
    bitangents = np.empty_like(tangents)
    _k.bitangents(mesh.unit_normals, np.concatenate([np.arange(n), source]), tangents,
                  handedness, bitangents)
    return TangentFrames(tangents, bitangents, handedness, tri, source,
                         corners, np.ascontiguousarray(corner_values[:, :3]),
                         np.ascontiguousarray(corner_values[:, 3]))


def mikktspace_corners(points, triangles, normals, uv):
    """MikkTSpace's output for every triangle corner (``genTangSpaceDefault``).

    The same computation as :func:`tangent_frames`, reported per corner the
    way MikkTSpace's ``setTSpace`` callback receives it: tangent, MikkTSpace's
    own (not orthogonalized) bitangent, the two magnitudes and the handedness
    sign, exactly as MikkTSpace gives them: zero vectors where a group's sum
    is zero, and MikkTSpace's default frame (T = (1, 0, 0), B = (0, 1, 0),
    magnitudes 1, sign -1) at corners no group reaches (points whose triangles
    all have zero UV area). :func:`tangent_frames` replaces both by a unit
    tangent orthogonal to the normal. The angular threshold is 180 degrees
    (``genTangSpaceDefault``), so a group is never split further.

    Parameters
    ----------
    points : (N, 3) array_like
        Point coordinates.
    triangles : (M, 3) array_like of int
        Triangle connectivity.
    normals : (N, 3) array_like
        Point normals.
    uv : (N, 2) array_like
        Texture coordinates, v up.

    Returns
    -------
    CornerFrames

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.tangents import mikktspace_corners
    >>> pts = np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0]])
    >>> out = mikktspace_corners(pts, [[0, 1, 2]], np.tile([0.0, 0, 1], (3, 1)), pts[:, :2])
    >>> out.tangents[0, 0].tolist(), out.magnitudes[0, 0].tolist(), out.handedness[0].tolist()
    ([1.0, 0.0, 0.0], [1.0, 1.0], [1.0, 1.0, 1.0])
    """
    mesh = _prepare(points, triangles, normals, uv, full=True)
    verts = np.flatnonzero(mesh.offsets[1:] > mesh.offsets[:-1])
    ids, c_t, _, c_w, c_mb, c_mag = _corners_at(mesh, verts)
    values = np.column_stack([c_t, c_w, c_mb, c_mag])
    order = np.argsort(ids)
    ids, values = ids[order], values[order]
    if np.any(mesh.flags & _DEGENERATE):
        d_ids, d_values = _degenerate_corners(mesh, ids, values)
        ids = np.concatenate([ids, d_ids])
        values = np.concatenate([values, d_values.astype(values.dtype)])
    m = mesh.triangles.shape[0]
    table = np.empty((3 * m, values.shape[1]), np.float32)
    table[ids] = values
    table = table.reshape(m, 3, -1)
    return CornerFrames(np.ascontiguousarray(table[..., 0:3]),
                        np.ascontiguousarray(table[..., 4:7]),
                        np.ascontiguousarray(table[..., 7:9]),
                        np.ascontiguousarray(table[..., 3]))
