"""Tangent frames from texture coordinates, computed the MikkTSpace way.

A tangent-space normal map is baked against a tangent basis; the one bakers
use (Blender, Substance, Unity, Unreal, and glTF when a file carries no
tangents) is MikkTSpace. This module computes that basis from UV deltas:

1. Per triangle, the textbook formula from the UV deltas (:func:`triangle_tangents`):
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
neighbour, taking its orientation, as in MikkTSpace); triangles with two
corners at one position copy the frame of the first good corner at their
point. A frame left with no tangent gets a unit vector orthogonal to its
normal (the x axis projected on the tangent plane, or y when the normal is
close to x), never NaN and never a fixed (1, 0, 0). Normals are used as given
when their length is within 0.1% of 1 (MikkTSpace assumes unit normals and a
baker passes them as stored) and normalized otherwise; at a zero normal the
tangent is not projected (as in MikkTSpace) and B uses the smooth normal of
the point's triangles. The angular threshold is MikkTSpace's default, 180
degrees, so a group is never split further.

Where the corners of one point need different frames (mirror lines, fans that
only touch at the point) the point is split like a UV seam, through
:func:`pvtexmap.split_points`.

How it runs: a parallel pass adds up every corner's contribution (float32,
vectorized) and certifies the points whose corners form one MikkTSpace group
(closed fan of one orientation); the other points (seams, mirror lines,
boundaries, degenerate triangles, duplicated points) go through an exact,
float64 replay of MikkTSpace's grouping, including its edge pairing and the
order in which triangles without a tangent join a group. Both agree with the
reference to float32 precision (about 1e-6 radians). When the fast pass has seen
triangles of both UV orientations (a mirrored chart, so mirror lines are likely),
the exact pass's scan of the connectivity also copies it, and the split patches
that copy rather than reading every id again.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _kernels as _k
from ._checks import as_flag, as_points, as_triangles, as_uv
from .memory import empty
from .seams import split_corners, unique_rows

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
        unnormalized per-triangle T and B (world units per unit of u and of v).
    handedness : (M, 3) float32
        +1 where the UV orientation is preserved, else -1 (glTF's ``w``).
    """

    tangents: np.ndarray
    bitangents: np.ndarray
    magnitudes: np.ndarray
    handedness: np.ndarray


def _as_normals(normals, n_points, *, check_finite=True):
    arr = as_points(normals, "normals", check_finite=check_finite)
    if arr.shape[0] != n_points:
        raise ValueError(
            f"normals must have one row per point ({n_points}), got {arr.shape[0]}"
        )
    return arr


def triangle_tangents(points, triangles, uv):
    """Tangent and bitangent of every triangle from its UV deltas.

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
    uv = as_uv(uv, points.shape[0])
    m = triangles.shape[0]
    tangents = np.empty((m, 3))
    bitangents = np.empty((m, 3))
    _k.triangle_frames(_k.Mesh(points=points, triangles=triangles, uv=uv), np.arange(m),
                       _k.FaceFrames(rows=None, tangents=tangents, bitangents=bitangents),
                       np.empty(m, np.uint8), False)
    return tangents, bitangents


def split_quads(points, uv, quads):
    """Two triangles per quad, cut along the diagonal MikkTSpace cuts.

    MikkTSpace takes quads as they are and cuts each along its shorter
    diagonal in texture space, on a tie the one not longer in space, the
    0-2 diagonal when both tie (in float32, as it computes). Splitting the
    same way before computing frames gives the frames a baker that received
    the quads computes (VTK's triangle filter cuts along the shorter
    diagonal in space, 1-3 on a tie).

    Parameters
    ----------
    points : (N, 3) array_like
        Point coordinates.
    uv : (N, 2) array_like
        Texture coordinates per point.
    quads : (Q, 4) array_like of int
        The quads' point ids in order around each quad.

    Returns
    -------
    (Q, 2, 3) numpy.ndarray
        ``(0, 1, 2), (0, 2, 3)`` for a 0-2 cut, ``(0, 1, 3), (1, 2, 3)`` for 1-3.

    Examples
    --------
    A unit square whose texture is squeezed along the 1-3 diagonal: in space
    both diagonals tie, in texture space 1-3 is shorter.

    >>> import numpy as np
    >>> from pvtexmap import split_quads
    >>> pts = [[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> split_quads(pts, [[0, 0], [0.6, 0.4], [1, 1], [0.4, 0.6]], [[0, 1, 2, 3]]).tolist()
    [[[0, 1, 3], [1, 2, 3]]]
    >>> split_quads(pts, [[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2, 3]]).tolist()
    [[[0, 1, 2], [0, 2, 3]]]
    """
    quads = np.asarray(quads)
    if quads.ndim != 2 or quads.shape[1] != 4:
        raise ValueError(f"quads must have shape (Q, 4), got {quads.shape}")

    def diagonals(values):
        corners = np.asarray(values, np.float32)[quads]
        return (((corners[:, 2] - corners[:, 0]) ** 2).sum(axis=1),
                ((corners[:, 3] - corners[:, 1]) ** 2).sum(axis=1))

    uv02, uv13 = diagonals(uv)
    xyz02, xyz13 = diagonals(points)
    tie = ~(uv02 < uv13) & ~(uv13 < uv02)  # NaN too, as MikkTSpace compares
    cut02 = (uv02 < uv13) | (tie & ~(xyz13 < xyz02))
    first = np.where(cut02[:, None], quads[:, [0, 1, 2]], quads[:, [0, 1, 3]])
    second = np.where(cut02[:, None], quads[:, [0, 2, 3]], quads[:, [1, 2, 3]])
    return np.stack([first, second], axis=1)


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


# Normals whose length is within this of 1 are used as given (MikkTSpace does not
# normalize; rounded normals stay as a baker stores them), the others are normalized
# first. The kernels' fast pass certifies only normals far closer to unit (kUnitNormal2
# in src/tangents.cpp: squared length within 1e-5 of 1) and leaves the rest to the
# exact pass, which takes them from here: between the two tolerances a normal is used
# as given, by the exact pass.
_UNIT_TOLERANCE = 1e-3
_QUEUE_ROOM = 1 << 16  # least room per thread for corners at another thread's points
_SPLIT_ROOM = 1 << 12  # least room in the output frames for points a split adds
_NO_COPY = np.zeros(0, np.int32)  # subset_faces: no copy of the connectivity


class _Inputs(NamedTuple):
    """Inputs shared by the passes."""

    given: tuple  # the arguments as passed (to raise the checks' messages)
    points: np.ndarray
    triangles: np.ndarray
    uv: np.ndarray
    raw_normals: np.ndarray  # as given (what points are welded by)
    threads: int
    normals: np.ndarray  # what the exact pass projects on (MikkTSpace's), see _normals
    unit_normals: np.ndarray  # what it builds B from
    vid: np.ndarray = np.zeros(0, np.int64)  # welded ids (empty: every point is its own)

    def fast_mesh(self):
        """The kernels' view of the mesh for the fast pass (given normals)."""
        return _k.Mesh(points=self.points, triangles=self.triangles, uv=self.uv,
                       normals=self.raw_normals)

    def exact_mesh(self):
        """The kernels' view of the mesh for the exact pass (its normals, welded ids)."""
        return _k.Mesh(points=self.points, triangles=self.triangles, uv=self.uv,
                       normals=self.normals, unit_normals=self.unit_normals, vid=self.vid)


def _inputs(points, triangles, normals, uv):
    """Check shapes and types; the values (NaN, ids in range) are checked by the kernels,
    which read them anyway, and :func:`_check_values` gives the message."""
    given = points, triangles, normals, uv
    points = as_points(points, check_finite=False)
    n = points.shape[0]
    triangles = as_triangles(triangles, n, check_range=False)
    raw = _as_normals(normals, n, check_finite=False)
    uv = as_uv(uv, n, check_finite=False)
    # the fast pass reads normals and uv in one dtype; widening float32 to float64 is
    # exact, and the kernels compute the differences in float64 either way
    common = np.result_type(raw, uv)
    raw, uv = raw.astype(common, copy=False), uv.astype(common, copy=False)
    return _Inputs(given, points, triangles, uv, raw, _k.num_threads(), raw, raw)


def _check_values(inp):
    """The full argument checks, values included (they raise on a bad one)."""
    points, triangles, normals, uv = inp.given
    n = as_points(points).shape[0]
    as_triangles(triangles, n)
    _as_normals(normals, n)
    as_uv(uv, n)


def _normals(inp, rows):
    """The normals MikkTSpace projects on, and unit normals for the bitangents, at ``rows``.

    MikkTSpace assumes unit normals and uses them as given, so rounded ones
    (normals stored with a few decimals) are kept as they are, as a baker
    keeps them; rows whose length is off 1 by more than 0.1% are normalized,
    zero rows are kept (MikkTSpace then does not project). For the
    bitangents, zero rows are replaced by the angle-weighted normal of the
    point's triangles, or (0, 0, 1) for a point without any. Returns the
    full arrays (the given ones when nothing needs fixing).
    """
    raw = inp.raw_normals
    lengths = np.linalg.norm(raw[rows].astype(np.float64), axis=1)
    off = rows[(lengths > 0.0) & (np.abs(lengths - 1.0) > _UNIT_TOLERANCE)]
    zero = rows[lengths == 0.0]
    if not off.size and not zero.size:
        return raw, raw
    mikk = raw.astype(np.float64)
    mikk[off] /= np.linalg.norm(mikk[off], axis=1)[:, None]
    unit = mikk
    if zero.size:
        unit = mikk.copy()
        smooth = np.empty((inp.points.shape[0], 3))
        _k.smooth_normals(inp.points, inp.triangles, smooth)
        unit[zero] = smooth[zero]
        unit[zero[~smooth[zero].any(axis=1)]] = (0.0, 0.0, 1.0)
    return mikk, unit


def _weld(inp, ids):
    """Welded ids: each of the points ``ids`` (ascending) maps to the lowest of them with
    exactly its position, normal and uv, as MikkTSpace merges vertices (-0.0 equals 0.0).

    Only the points the exact pass handles are welded: a duplicate changes
    MikkTSpace's groups only where it joins fans, and a point whose fan
    another point's triangles continue has an open fan of its own, so the fast
    pass never certifies it. Returns an (N,) map, or an empty one without
    duplicates.
    """
    rows = np.column_stack([inp.points[ids], inp.raw_normals[ids],
                            inp.uv[ids]]).astype(np.float64) + 0.0
    first, inverse = unique_rows(rows)
    if first.size == ids.size:
        return np.zeros(0, np.int64)
    vid = np.arange(inp.points.shape[0])
    vid[ids] = ids[first][inverse]
    return vid


class _Exact(NamedTuple):
    """MikkTSpace's own grouping at some points: triangle data and corner lists."""

    inp: _Inputs
    mesh: object  # inp.exact_mesh()
    lists: object  # _kernels.Lists: verts (the (welded) points of the lists, ascending;
    # empty: all, by id), offsets, corners, flags, largest
    faces: object  # _kernels.FaceFrames: rows (the triangles of the frames, ascending;
    # empty: all, by id), tangents, bitangents, magnitudes
    verts: np.ndarray
    offsets: np.ndarray
    corners: np.ndarray
    degenerate: np.ndarray  # the degenerate triangles among the faces, ascending
    with_corners: np.ndarray  # the lists that have corners
    full: bool  # the face frames have bitangents and magnitudes (MikkTSpace's whole output)

    def local(self, welded):
        """List index of (welded) point ids."""
        return welded if self.verts.size == 0 else np.searchsorted(self.verts, welded)


def _exact(inp, mask, *, full, copy=_NO_COPY):
    """Set up the exact pass at the points marked in ``mask`` (None: all); with a
    ``mask`` and a ``copy`` (3 M ints), the scan for the triangles at ``mask`` also
    copies the connectivity into ``copy``."""
    m = inp.triangles.shape[0]
    if mask is None:
        faces = np.arange(m)
        verts = np.zeros(0, np.int64)
        n_lists = inp.points.shape[0]
        rows = np.arange(n_lists)
        face_rows = np.zeros(0, np.int64)  # triangle data by triangle id
    else:
        verts = rows = np.flatnonzero(mask)
        faces = face_rows = _k.subset_faces(inp.triangles, mask, copy, inp.threads)
        n_lists = verts.size
    mikk, unit = _normals(inp, rows)
    inp = inp._replace(vid=_weld(inp, rows), normals=mikk, unit_normals=unit)
    mesh = inp.exact_mesh()
    face_frames = _k.FaceFrames(rows=face_rows, tangents=np.empty((faces.size, 3), np.float32),
                                bitangents=np.empty((faces.size if full else 0, 3), np.float32),
                                magnitudes=np.empty((faces.size if full else 0, 2), np.float32))
    flags = np.zeros(m, np.uint8)
    _k.triangle_frames(mesh, faces, face_frames, flags, True)
    offsets = np.empty(n_lists + 1, np.int64)
    corners = np.empty(3 * faces.size, np.int64)
    lists = _k.Lists(verts=verts, offsets=offsets, corners=corners, flags=flags)
    lists.largest = max(1, _k.corner_lists(mesh, lists, faces,
                                           inp.threads if faces.size > 100_000 else 1))
    ours = flags if mask is None else flags[faces]
    if np.any(ours & _ANY):
        _k.resolve_any_orientation(mesh, lists, faces)
    degenerate = np.flatnonzero((ours & _DEGENERATE) != 0)  # bool: nonzero is 10x faster
    if mask is not None:
        degenerate = faces[degenerate]
    with_corners = np.flatnonzero(offsets[1:] > offsets[:-1])
    return _Exact(inp, mesh, lists, face_frames, verts, offsets, corners, degenerate,
                  with_corners, full)


def _corners_at(ex, lists):
    """Per-corner frames of the corner lists ``lists``: flat ids and the kernel outputs."""
    counts = ex.offsets[lists + 1] - ex.offsets[lists]
    out_offsets = np.zeros(lists.size + 1, np.int64)
    np.cumsum(counts, out=out_offsets[1:])
    total = int(out_offsets[-1])
    full = ex.full
    out_t = np.empty((total, 3), np.float32)
    out_b = np.empty((total, 3), np.float32)
    out_w = np.empty(total, np.float32)
    out_mb = np.empty((total if full else 0, 3), np.float32)
    out_mag = np.empty((total if full else 0, 2), np.float32)
    _k.corner_frames(ex.mesh, ex.lists, ex.faces, lists, out_offsets,
                     _k.Frames(tangents=out_t, bitangents=out_b, handedness=out_w,
                               mikk_bitangents=out_mb, magnitudes=out_mag), ex.inp.threads)
    # flat corner ids in the same order: the concatenated corner lists
    starts = np.repeat(ex.offsets[lists] - out_offsets[:-1], counts)
    ids = ex.corners[starts + np.arange(total)].astype(np.int64)
    return ids, out_t, out_b, out_w, out_mb, out_mag


def _degenerate_corners(ex, lookup, default):
    """Frames of the corners of degenerate triangles, as MikkTSpace's epilogue gives them.

    A degenerate corner copies the frame of the first good corner at its
    (welded) point: ``lookup(corner ids, welded ids, list indices)`` returns
    those frames.
    Corners at points without any good corner get the frame nobody reached,
    ``default(point ids)``. Returns (flat ids, values).
    """
    flat = (3 * ex.degenerate[:, None] + np.arange(3)).ravel()
    pts = ex.inp.triangles.reshape(-1)[flat]
    welded = ex.inp.vid[pts] if ex.inp.vid.size else pts
    lists = ex.local(welded)
    has_good = ex.offsets[lists + 1] > ex.offsets[lists]
    first = ex.corners[ex.offsets[lists[has_good]]].astype(np.int64)
    good = lookup(first, welded[has_good], lists[has_good])
    out = np.empty((flat.size, good.shape[1]), good.dtype)
    out[has_good] = good
    out[~has_good] = default(pts[~has_good])
    return flat, out


def _with_bitangents(unit_normals, rows, tangents, handedness):
    """(T, B) float32 for the frames (T, w) of the points ``rows``: ``B = w * cross(N, T)``."""
    t = np.ascontiguousarray(tangents, dtype=np.float32)
    b = np.empty_like(t)
    _k.bitangents(unit_normals, np.asarray(rows, np.int64),
                  _k.Frames(tangents=t, bitangents=b,
                            handedness=np.ascontiguousarray(handedness, dtype=np.float32)))
    return t, b


def _fallback_default(unit_normals):
    """The frame (T, w) of a corner no group reaches: the fallback tangent and w = -1."""

    def default(pts):
        fallback = np.empty((pts.size, 3))
        _k.fallback_tangents(unit_normals, np.asarray(pts, np.int64), fallback)
        return np.column_stack([fallback, np.full(pts.size, -1.0)])

    return default


def _append(buffer, n, new):
    """``concatenate([buffer[:n], new])``, in ``buffer`` when it has the room."""
    if buffer.shape[0] < n + new.shape[0]:
        return np.concatenate([buffer[:n], new])
    out = buffer[:n + new.shape[0]]
    out[n:] = new
    return out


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
    split = as_flag(split, "split")
    inp = _inputs(points, triangles, normals, uv)
    n = inp.points.shape[0]
    # the output arrays hold the sums first (see fan_sums in src/tangents.cpp); they
    # have room for the points a split adds, so a split appends them without a copy
    capacity = n + max(_SPLIT_ROOM, n // 256)
    buffers = (empty((capacity, 3), np.float32), empty((capacity, 3), np.float32),
               empty(capacity, np.float32))
    tangents, bitangents, handedness = (buffer[:n] for buffer in buffers)
    # corners at points of another thread wait in queues; with coherent point and
    # triangle orders few do, and past the room their points go to the exact pass
    room = max(_QUEUE_ROOM, inp.triangles.shape[0] // (8 * inp.threads))
    queues = _k.Queues(index=np.empty((inp.threads, room), np.int64),
                       values=np.empty((inp.threads, room, 4), np.float32),
                       keys=np.empty((inp.threads, room), np.uint32),
                       count=np.zeros(inp.threads, np.int64))
    status = np.zeros((inp.threads, 3), np.int64)
    # filled, not np.zeros: calloc may map fresh pages, which the kernels then fault in
    # one 4 KiB page at a time; a fill reuses freed memory
    exact = np.empty(n, np.uint8)
    exact.fill(0)
    sums = _k.Frames(tangents=tangents, bitangents=bitangents, handedness=handedness)
    mesh = inp.fast_mesh()
    _k.fan_sums(mesh, sums, queues, exact, status)
    if _k.fan_finish(mesh, sums, queues, exact) or status[:, :2].any():
        _check_values(inp)  # raises for NaN, infinity or bad ids; else float32 overflowed:
        exact[:] = 1  # leave it all to the float64 exact pass
    del queues
    no_ids = np.zeros(0, np.int64)
    if not exact.any():
        return TangentFrames(tangents, bitangents, handedness, inp.triangles, no_ids, no_ids,
                             np.zeros((0, 3), np.float32), np.zeros(0, np.float32))
    # Where both UV orientations occur (a mirrored chart), mirror lines likely split
    # points: the exact pass's scan of the connectivity then copies it for the split
    m = inp.triangles.shape[0]
    copy = _NO_COPY
    if split and 0 < status[:, 2].sum() < m:
        copy = empty(3 * m, np.int32 if n + 3 * m < 2**31 else np.int64)
    ex = _exact(inp, exact.view(bool), full=False, copy=copy)  # as bool: nonzero is 10x faster
    inp = ex.inp
    mixed = np.zeros(ex.offsets.size - 1, np.uint8)
    _k.point_frames(ex.mesh, ex.lists, ex.faces, sums, mixed, inp.threads)
    ids, c_t, _, c_w, _, _ = _corners_at(ex, np.flatnonzero(mixed))
    values = np.column_stack([c_t, c_w]).astype(np.float64)
    if ex.degenerate.size:
        order = np.argsort(ids)

        def lookup(first, welded, lists):  # mixed points: from ids; others: their one frame
            found = np.column_stack([tangents[welded], handedness[welded]]).astype(np.float64)
            is_mixed = mixed[lists].astype(bool)
            found[is_mixed] = values[order[np.searchsorted(ids, first[is_mixed],
                                                           sorter=order)]]
            return found

        d_ids, d_values = _degenerate_corners(ex, lookup, _fallback_default(inp.unit_normals))
        ids = np.concatenate([ids, d_ids])
        values = np.concatenate([values, d_values])
    if ids.size == 0:
        return TangentFrames(tangents, bitangents, handedness, inp.triangles, no_ids, no_ids,
                             np.zeros((0, 3), np.float32), np.zeros(0, np.float32))
    order = np.argsort(ids)
    ids, values = ids[order], values[order]
    # every point these corners belong to takes the frame of its last corner
    pts = inp.triangles.reshape(-1)[ids]
    by_point = np.lexsort((ids, pts))
    last = by_point[np.r_[pts[by_point][1:] != pts[by_point][:-1], True]]
    tangents[pts[last]] = values[last, :3]
    handedness[pts[last]] = values[last, 3]
    point_values = np.column_stack([tangents[pts], handedness[pts]])
    differ = np.flatnonzero((values.astype(np.float32) != point_values).any(axis=1))
    corners, corner_values = ids[differ], values[differ].astype(np.float32)
    rows = np.unique(pts[last])
    tangents[rows], bitangents[rows] = _with_bitangents(inp.unit_normals, rows, tangents[rows],
                                                         handedness[rows])
    if not split or corners.size == 0:
        return TangentFrames(tangents, bitangents, handedness, inp.triangles, no_ids, corners,
                             np.ascontiguousarray(corner_values[:, :3]),
                             np.ascontiguousarray(corner_values[:, 3]))
    # every point keeps the frame of its last corner, which is not listed
    result = split_corners(inp.triangles, n, corners, corner_values, keeps_a_corner=True,
                           copied=copy.reshape(-1, 3) if copy.size else None)
    new_w = result.new_values[:, 3]
    new_t, new_b = _with_bitangents(inp.unit_normals, result.source, result.new_values[:, :3],
                                    new_w)
    tangents, bitangents, handedness = (_append(buffer, n, new) for buffer, new in
                                        zip(buffers, (new_t, new_b, new_w)))
    return TangentFrames(tangents, bitangents, handedness, result.triangles, result.source,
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
    inp = _inputs(points, triangles, normals, uv)
    _check_values(inp)
    ex = _exact(inp, None, full=True)
    ids, c_t, _, c_w, c_mb, c_mag = _corners_at(ex, ex.with_corners)
    values = np.column_stack([c_t, c_w, c_mb, c_mag])
    order = np.argsort(ids)
    ids, values = ids[order], values[order]
    if ex.degenerate.size:
        d_ids, d_values = _degenerate_corners(
            ex, lambda first, welded, lists: values[np.searchsorted(ids, first)],
            lambda pts: np.tile(np.float32([1, 0, 0, -1, 0, 1, 0, 1, 1]), (pts.size, 1)))
        ids = np.concatenate([ids, d_ids])
        values = np.concatenate([values, d_values])
    m = inp.triangles.shape[0]
    table = np.empty((3 * m, values.shape[1]), np.float32)
    table[ids] = values
    table = table.reshape(m, 3, -1)
    return CornerFrames(np.ascontiguousarray(table[..., 0:3]),
                        np.ascontiguousarray(table[..., 4:7]),
                        np.ascontiguousarray(table[..., 7:9]),
                        np.ascontiguousarray(table[..., 3]))
