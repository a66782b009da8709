"""The generic seam splitter.

A point carries one value per array, so wherever the corners of one point need
different values (the u wrap of a sphere, a pole, cube faces, atlas charts,
mirrored tangent frames) the point is split. Every mapping in pvtexmap hands its
per-corner values to the functions here; nothing else splits points.

Original points keep their ids and order; the copies are appended after them,
and ``source`` says which original point each copy came from.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import as_triangles
from .memory import empty


class Split(NamedTuple):
    """Result of a seam split.

    Attributes
    ----------
    triangles : (M, 3) int32 or int64
        Connectivity with split corners pointing at the new points (int32
        while the point count allows, as VTK's 32-bit cell storage; the input
        array itself when nothing is split).
    source : (S,) int64
        For each new point ``N + i``, the id of the point it was copied from.
    values : (N + S, K)
        Per-point values, originals first, then one row per new point.
    """

    triangles: np.ndarray
    source: np.ndarray
    values: np.ndarray


class CornerSplit(NamedTuple):
    """A split computed from the corners alone (see :func:`split_corners`).

    Attributes
    ----------
    triangles : (M, 3) int32 or int64
        Connectivity with split corners pointing at the new points.
    source : (S,) int64
        For each new point ``N + i``, the id of the point it was copied from.
    new_values : (S, K)
        The value of each new point.
    reused : (R,) int64
        Points none of whose corners keeps the point's value: they take
        ``reused_values`` in place instead of a copy.
    reused_values : (R, K)
    """

    triangles: np.ndarray
    source: np.ndarray
    new_values: np.ndarray
    reused: np.ndarray
    reused_values: np.ndarray


def extend_rows(values, rows):
    """``concatenate([values, values[rows]])`` along the first axis, on every core.

    How every per-point array follows a split: the copies take their source's
    row.

    Parameters
    ----------
    values : (N, ...) array
        Any dtype.
    rows : (S,) int array
        Rows of ``values`` to append (the sources of split points).

    Returns
    -------
    (N + S, ...) array

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.seams import extend_rows
    >>> extend_rows(np.array([[0, 1], [2, 3]]), [1]).tolist()
    [[0, 1], [2, 3], [2, 3]]
    """
    values = np.ascontiguousarray(values)
    out = empty((values.shape[0] + len(rows),) + values.shape[1:], values.dtype)
    _kernels.extend_rows(values, np.asarray(rows, np.int64), out)
    return out


def blend_rows(values, rows, weights):
    """Rows mixed with weights: ``out[j] = sum_k weights[j, k] * values[rows[j, k]]``.

    How float per-point arrays follow points that are not copies (a point
    placed inside a triangle takes its corners' values by barycentric weights).

    Parameters
    ----------
    values : (N, ...) float array
    rows : (R, K) int array
    weights : (R, K) float array

    Returns
    -------
    (R, ...) array of ``values``' dtype, mixed in float64.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.seams import blend_rows
    >>> blend_rows(np.array([[0.0, 2.0], [4.0, 6.0]]), [[0, 1]], [[0.75, 0.25]]).tolist()
    [[1.0, 3.0]]
    """
    values = np.asarray(values)
    mixed = np.einsum("jk,jk...->j...", np.asarray(weights, np.float64),
                      values[np.asarray(rows)].astype(np.float64))
    return mixed.astype(values.dtype, copy=False)


def _ids_out_of_range(n_points):
    return ValueError(f"triangles refer to point ids outside 0..{n_points - 1}; "
                      "the connectivity does not match the point values")


def unique_rows(rows):
    """The distinct rows in sorted order: ``first`` and ``inverse`` as
    ``np.unique(rows, axis=0, return_index=True, return_inverse=True)`` give
    them, for rows without NaN, in less than half its time.

    Parameters
    ----------
    rows : (R, K) array

    Returns
    -------
    first : (G,) int64
        The first row of each distinct row, in lexicographic order of the rows.
    inverse : (R,) int64
        The group of each row.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.seams import unique_rows
    >>> first, inverse = unique_rows(np.array([[2.0, 0], [1, 5], [2, 0], [1, -1]]))
    >>> first.tolist(), inverse.tolist()
    ([3, 1, 0], [2, 1, 2, 0])
    """
    rows = np.asarray(rows)
    order = np.lexsort(rows.T[::-1])  # stable: equal rows keep their order
    ordered = rows[order]
    starts = np.r_[True, (ordered[1:] != ordered[:-1]).any(axis=1)]
    inverse = np.empty(rows.shape[0], np.int64)
    inverse[order] = np.cumsum(starts) - 1
    return order[starts], inverse


def split_corners(triangles, n_points, corners, corner_values, *, keeps_a_corner=False,
                  copied=None):
    """The split of :func:`split_points` without assembling the point values.

    For callers that keep their per-point values in several arrays (or only
    need the new ones): apply ``extend_rows(values, split.source)``, then set
    the new rows and the reused points.

    Parameters
    ----------
    triangles : (M, 3) int array
        Triangle connectivity.
    n_points : int
        The number of points.
    corners : (C,) int array
        Flat corner indices into ``triangles.ravel()`` whose value differs.
    corner_values : (C, K) array
        The value each listed corner needs.
    keeps_a_corner : bool, optional
        The caller knows that every point keeps at least one unlisted corner,
        so none is reused and the connectivity is copied without looking for
        such points.
    copied : (M, 3) int32 or int64 array, optional
        With ``keeps_a_corner``: a copy of ``triangles`` the caller made in a
        pass that read them anyway (and whose ids it checked). It becomes the
        new connectivity, patched in place, so the connectivity is not read
        again.

    Returns
    -------
    CornerSplit

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.seams import split_corners
    >>> out = split_corners(np.array([[0, 1, 2], [2, 1, 3]]), 4, [3], [[9.0]])
    >>> out.triangles.tolist(), out.source.tolist(), out.new_values.tolist()
    ([[0, 1, 2], [4, 1, 3]], [2], [[9.0]])
    """
    triangles = as_triangles(triangles, None)
    corners = np.asarray(corners, dtype=np.int64).ravel()
    corner_values = np.asarray(corner_values)
    if corners.size == 0:
        empty = np.zeros(0, np.int64)
        nothing = corner_values.reshape(0, corner_values.shape[-1] if corner_values.ndim > 1 else 1)
        return CornerSplit(triangles, empty, nothing, empty, nothing)
    corner_values = corner_values.reshape(corners.size, -1)
    if corners.min() < 0 or corners.max() >= triangles.size:
        raise ValueError(f"corners must be flat corner indices in 0..{triangles.size - 1}")
    flat = triangles.reshape(-1)
    pid = flat[corners].astype(np.int64)
    # One group per distinct (point id, value): unique rows, sorted by point id.
    keys = np.column_stack([pid.astype(np.float64), corner_values.astype(np.float64)])
    first, inverse = unique_rows(keys)
    group_pid = pid[first]
    group_values = corner_values[first]
    # Copy the connectivity (unless the caller has), noting which split points keep a
    # corner of their own; the listed ids are checked here, all of them by the kernel.
    if pid.min() < 0 or pid.max() >= n_points:
        raise _ids_out_of_range(n_points)
    if copied is not None:
        if not keeps_a_corner:
            raise ValueError("split_corners: copied= needs keeps_a_corner=True")
        new_flat = copied.reshape(-1)
        if (new_flat.size != flat.size or not np.issubdtype(new_flat.dtype, np.integer)
                or np.iinfo(new_flat.dtype).max < n_points + pid.size):
            raise ValueError("split_corners: copied must be a copy of triangles whose dtype "
                             "holds the new ids")
    else:
        marked = np.zeros(n_points, bool)
        if not keeps_a_corner:
            marked[group_pid] = True
        used = np.zeros(n_points, bool)
        new_flat = np.empty(flat.size, np.int32 if n_points + pid.size < 2**31 else np.int64)
        if _kernels.copy_ids(flat, new_flat, marked, np.sort(corners), used):
            raise _ids_out_of_range(n_points)
    # A point none of whose corners keeps its value is reused by its first group.
    if keeps_a_corner:
        reuse = np.zeros(group_pid.size, bool)
    else:
        first_of_point = np.r_[True, group_pid[1:] != group_pid[:-1]]
        reuse = first_of_point & ~used[group_pid]
    source = group_pid[~reuse]
    group_ids = np.empty(group_pid.size, np.int64)
    group_ids[reuse] = group_pid[reuse]
    group_ids[~reuse] = n_points + np.arange(source.size)
    new_flat[corners] = group_ids[inverse]
    return CornerSplit(new_flat.reshape(-1, 3), source, group_values[~reuse], group_pid[reuse],
                       group_values[reuse])


def split_points(triangles, point_values, corners, corner_values):
    """Split points at the given corners (sparse form).

    Corners listed in ``corners`` need a value other than their point's; all
    listed corners of one point with the same value share one new point. A
    point whose every corner is listed is reused (by its first value, in sorted
    order) rather than left unused.

    Parameters
    ----------
    triangles : (M, 3) int array
        Triangle connectivity.
    point_values : (N, K) array
        The value each point keeps for its unlisted corners.
    corners : (C,) int array
        Flat corner indices into ``triangles.ravel()`` whose value differs.
    corner_values : (C, K) array
        The value each listed corner needs.

    Returns
    -------
    Split
        New connectivity, source ids of the appended points and all values.

    Examples
    --------
    Two triangles share the edge 1-2; give the second one its own copy of
    point 2 with another value.

    >>> import numpy as np
    >>> from pvtexmap import split_points
    >>> tri = np.array([[0, 1, 2], [2, 1, 3]])
    >>> vals = np.array([[0.0], [1.0], [2.0], [3.0]])
    >>> out = split_points(tri, vals, np.array([3]), np.array([[9.0]]))
    >>> out.triangles.tolist(), out.source.tolist(), out.values.ravel().tolist()
    ([[0, 1, 2], [4, 1, 3]], [2], [0.0, 1.0, 2.0, 3.0, 9.0])
    """
    point_values = np.asarray(point_values)
    corners = np.asarray(corners, dtype=np.int64).ravel()
    corner_values = np.asarray(corner_values, dtype=point_values.dtype)
    split = split_corners(triangles, point_values.shape[0], corners, corner_values)
    if split.source.size == 0 and split.reused.size == 0:
        return Split(split.triangles, split.source, point_values)
    values = extend_rows(point_values, split.source)
    values[point_values.shape[0]:] = split.new_values
    values[split.reused] = split.reused_values
    return Split(split.triangles, split.source, values)


def split_seams(triangles, corner_values, *, point_values=None):
    """Split points wherever their corners carry different values (dense form).

    Parameters
    ----------
    triangles : (M, 3) int array
        Triangle connectivity.
    corner_values : (M, 3, K) array
        The value every triangle corner needs.
    point_values : (N, K) array, optional
        Values of the points that no triangle uses (zeros by default). A point
        that triangles use keeps the value of its last corner.

    Returns
    -------
    Split
        New connectivity, source ids of the appended points and all values.

    Examples
    --------
    A cube-like case: point 1 is used with two different values.

    >>> import numpy as np
    >>> from pvtexmap import split_seams
    >>> tri = np.array([[0, 1, 2], [1, 3, 2]])
    >>> cv = np.array([[[0.0], [1.0], [2.0]], [[5.0], [3.0], [2.0]]])
    >>> out = split_seams(tri, cv)
    >>> out.triangles.tolist(), out.source.tolist()
    ([[0, 4, 2], [1, 3, 2]], [1])
    """
    triangles = np.asarray(triangles)
    corner_values = np.asarray(corner_values)
    if corner_values.shape[:2] != triangles.shape or corner_values.ndim != 3:
        raise ValueError(
            f"corner_values must have shape (M, 3, K) for {triangles.shape[0]} triangles, "
            f"got {corner_values.shape}"
        )
    n_corner = triangles.size
    flat_values = corner_values.reshape(n_corner, -1)
    flat = triangles.reshape(-1)
    if point_values is None:
        n_points = int(flat.max()) + 1 if flat.size else 0
        point_values = np.zeros((n_points, flat_values.shape[1]), flat_values.dtype)
        point_values[flat] = flat_values
    else:
        point_values = np.asarray(point_values, dtype=flat_values.dtype).copy()
        point_values[flat] = flat_values
    differ = np.flatnonzero((flat_values != point_values[flat]).any(axis=1))
    return split_points(triangles, point_values, differ, flat_values[differ])


class Merge(NamedTuple):
    """Points that count as one (see :func:`merge_points`).

    Attributes
    ----------
    first : (K,) int64
        The first point of each group, in point order.
    group : (N,) int64
        The group of each point: ``first[group]`` are the points that stand
        for them, ``group[triangles]`` the connectivity on the merged points.
    """

    first: np.ndarray
    group: np.ndarray


def merge_points(*columns):
    """Group the points whose values agree exactly in every column: the inverse of a split.

    Parameters
    ----------
    *columns : (N, ...) array
        Per-point values (positions, normals, texture coordinates, ids, ...),
        any numeric dtypes. Values are compared exactly (``-0.0`` equals ``0.0``).

    Returns
    -------
    Merge
        The groups numbered in order of their first point, so points that
        merge with nothing keep their order.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.seams import merge_points
    >>> points = np.array([[0.0, 0, 0], [1, 0, 0], [0, 0, 0], [1, 0, 0]])
    >>> uv = np.array([[0.0, 0], [1, 0], [0, 0], [0, 1]])
    >>> merged = merge_points(points, uv)
    >>> merged.first.tolist(), merged.group.tolist()
    ([0, 1, 3], [0, 1, 0, 2])
    """
    if not columns:
        raise TypeError("merge_points needs at least one column of per-point values")
    n = np.asarray(columns[0]).shape[0]
    parts = []
    for index, column in enumerate(columns):
        column = np.asarray(column)
        if column.dtype.kind not in "fiub" or column.shape[:1] != (n,):
            raise ValueError(f"column {index} must be numeric with {n} rows, got dtype "
                             f"{column.dtype} and shape {column.shape}")
        if column.dtype.kind == "f":
            column = column + column.dtype.type(0)  # -0.0 becomes 0.0
        parts.append(np.ascontiguousarray(column).reshape(n, -1).view(np.uint8))
    rows = np.ascontiguousarray(parts[0] if len(parts) == 1 else np.hstack(parts))
    group = np.empty(n, np.int64)
    first = np.empty(n, np.int64)
    n_groups = _kernels.merge_rows(rows, group, first)
    return Merge(first[:n_groups].copy(), group)
