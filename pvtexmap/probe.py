"""The barycentric probe: where a point lies on a mesh, and where texture coordinates do.

A point P of a triangle P1 P2 P3 has barycentric weights ``(S1/S, S2/S, S3/S)``:
the areas ``S1 = area(P, P2, P3)``, ``S2 = area(P, P3, P1)``, ``S3 =
area(P, P1, P2)`` over the triangle's area ``S``. The weights sum to 1, and
anything the corners carry is interpolated at P with them: its position
``P = w1 P1 + w2 P2 + w3 P3``, its texture coordinates ``P_uv = w1 P1_uv +
w2 P2_uv + w3 P3_uv``, any point array.

- :func:`locate` goes from space to the surface: for each query point its
  closest point on the mesh (through the :class:`pvtexmap.bvh.Bvh`), the
  triangle, the weights, the distance and the texture coordinates there (of 1,
  2 or 3 components);
- :func:`surface_points` goes back from texture space: for each (u, v) the
  triangle whose texture coordinates cover it (through :class:`UvGrid`, a
  grid over the triangles' (u, v) boxes), the weights (the same area ratios,
  taken in texture space) and the 3-D point they give. Where charts overlap in
  texture space one (u, v) is on several surface points: each query says how
  many, and ``every=True`` lists them all.

Both run compiled, on all cores, for any number of queries at once; both
answer independently of the thread count (a tie goes to the lower triangle
id). ``mesh.texmap.locate`` and ``mesh.texmap.surface_points`` (and their
filters and commands) return these as point arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import as_points, as_triangles, as_uv
from .bvh import Bvh

MAX_COMPONENTS = 3  # texture coordinates of 1 (u), 2 (u, v) or 3 (u, v, w) components
# two triangles' 3-D points within this fraction of the bounding-box diagonal are one surface
# point (bvh.cpp's kSamePoint, which UvGrid counts hits by)
SAME_POINT = 1e-9


class Located(NamedTuple):
    """The closest surface point of each query, one row per query.

    Attributes
    ----------
    triangle : (K,) int64
        The triangle the closest point lies on (the lower id on a tie), -1
        where none lies within the distance asked for.
    weights : (K, 3) float64
        Its barycentric weights on the triangle's corners (zeros where none).
    point : (K, 3) float64
        The closest point, ``weights @ corners`` (zeros where none).
    distance : (K,) float64
        From the query to it (0 where none).
    tcoords : (K, C) float64 or None
        The texture coordinates interpolated there (zeros where none); None
        without texture coordinates.
    """

    triangle: np.ndarray
    weights: np.ndarray
    point: np.ndarray
    distance: np.ndarray
    tcoords: np.ndarray | None


class Covered(NamedTuple):
    """The surface points at texture coordinates, one row per query (or per hit).

    Attributes
    ----------
    query : (H,) int64
        The query each row answers (``arange(K)``, or with ``every=True`` the
        query of each hit).
    triangle : (H,) int64
        The triangle covering it, the lowest id of those at distinct surface
        points; -1 where none does.
    weights : (H, 3) float64
        Its barycentric weights there (zeros where none).
    point : (H, 3) float64
        The 3-D point, ``weights @ corners`` (zeros where none).
    hits : (H,) int64
        How many distinct surface points the query's texture coordinates are
        on: 0 (no triangle), 1, or more where charts overlap.
    """

    query: np.ndarray
    triangle: np.ndarray
    weights: np.ndarray
    point: np.ndarray
    hits: np.ndarray


def _as_tcoords(tcoords, n_points, *, components=(1, 2, 3)):
    """Texture coordinates as a finite (N, C) float array, C one of ``components``."""
    arr = np.asarray(tcoords)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"texture coordinates must be numbers, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[0] != n_points or arr.shape[1] not in components:
        said = " or ".join(map(str, components))
        raise ValueError(f"texture coordinates must have shape ({n_points}, {said}), one row "
                         f"of {said} component(s) per point, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError("texture coordinates contain NaN or infinite values; recompute them "
                         "(for example with mesh.texmap.planar())")
    return arr


def locate(points, triangles, queries, *, tcoords=None, max_distance=None):
    """The closest point of a triangle mesh to each query, and its barycentric weights.

    Parameters
    ----------
    points : (N, 3) float array
        The mesh's points.
    triangles : (M, 3) int array
        Its triangles (both faces count), at least one.
    queries : (K, 3) float array
        The points to locate (finite).
    tcoords : (N,) or (N, C) float array, optional
        Texture coordinates of 1, 2 or 3 components, interpolated at the
        closest points.
    max_distance : float, optional
        Look no further (by default, the closest point wherever it is).

    Returns
    -------
    Located
        Per query: the triangle, its weights (the area ratios ``S1/S, S2/S,
        S3/S``), the closest point, the distance and the texture coordinates.

    Examples
    --------
    The unit square as two triangles, a point above it and one beside it:

    >>> import numpy as np
    >>> from pvtexmap.probe import locate
    >>> square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> found = locate(square, [[0, 1, 2], [0, 2, 3]], [[0.75, 0.25, 2], [2, 0.5, 0]],
    ...                tcoords=square[:, :2])
    >>> found.triangle.tolist(), found.distance.tolist()
    ([0, 0], [2.0, 1.0])
    >>> found.weights[0].tolist(), found.tcoords[0].tolist()
    ([0.25, 0.5, 0.25], [0.75, 0.25])
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    if tcoords is not None:
        tcoords = _as_tcoords(tcoords, points.shape[0])
    queries = as_points(queries, "queries")
    hits = Bvh(points, triangles).closest_points(queries, max_distance=max_distance)
    found = hits.triangle >= 0
    corners = triangles[np.where(found, hits.triangle, 0)]
    point = np.einsum("ik,ikd->id", hits.barycentric, points[corners], dtype=np.float64)
    uv = None
    if tcoords is not None:
        uv = np.einsum("ik,ikd->id", hits.barycentric, tcoords[corners], dtype=np.float64)
    return Located(hits.triangle, hits.barycentric, point, hits.distance, uv)


class UvGrid:
    """A grid over a mesh's texture coordinates, built once, for :meth:`surface_points`.

    Each cell lists the triangles whose (u, v) box touches it; a query tests
    only its cell's triangles. A (u, v) counts as covered by a triangle when its
    weights (area ratios in texture space) are all at least ``-1e-9`` (so a
    point on a shared edge, or rounded just off a chart's outline, is found);
    triangles of no area in texture space cover nothing. Two triangles that
    give the same 3-D point (within ``1e-9`` of the mesh's bounding-box
    diagonal: the two sides of an edge in one chart) count as one hit.

    Parameters
    ----------
    points : (N, 3) float array
        The mesh's points.
    triangles : (M, 3) int array
        Its triangles.
    tcoords : (N, 2) float array
        Its texture coordinates (u, v), finite.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.probe import UvGrid
    >>> square = np.array([[0.0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]])
    >>> grid = UvGrid(square, [[0, 1, 2], [0, 2, 3]], square[:, :2] / 2)
    >>> grid.surface_points([[0.25, 0.75], [0.5, 0.5]]).point.tolist()
    [[0.5, 1.5, 0.0], [1.0, 1.0, 0.0]]
    """

    def __init__(self, points, triangles, tcoords):
        points = as_points(points)
        triangles = as_triangles(triangles, points.shape[0])
        uv = _as_tcoords(tcoords, points.shape[0], components=(2,))
        uv = np.ascontiguousarray(uv if uv.dtype in (np.float32, np.float64)
                                  else uv.astype(np.float64))
        self._grid = _kernels.UvGrid(points, uv, triangles)
        if self._grid.covering == 0:
            raise ValueError("no triangle has an area in texture space (the texture "
                             "coordinates are collinear or repeat one point); map the mesh "
                             "again, for example with mesh.texmap.atlas()")

    def surface_points(self, queries, *, every=False):
        """The triangle and 3-D point at each (u, v).

        Parameters
        ----------
        queries : (K, 2) float array
            Texture coordinates (finite).
        every : bool, default: False
            One row per distinct surface point found (where charts overlap, a
            query has several; where none covers it, none), rather than one
            per query.

        Returns
        -------
        Covered
            Per query (or per hit): the triangle, weights, 3-D point and the
            number of distinct surface points at that (u, v).

        Examples
        --------
        Two charts stacked on one square of texture space, and a (u, v) that
        neither covers:

        >>> import numpy as np
        >>> from pvtexmap.probe import UvGrid
        >>> points = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0],
        ...                    [0.0, 0, 5], [1, 0, 5], [0, 1, 5]])
        >>> uv = np.array([[0.0, 0], [1, 0], [0, 1]] * 2)
        >>> grid = UvGrid(points, [[0, 1, 2], [3, 4, 5]], uv)
        >>> first = grid.surface_points([[0.25, 0.25], [0.9, 0.9]])
        >>> first.triangle.tolist(), first.hits.tolist()
        ([0, -1], [2, 0])
        >>> every = grid.surface_points([[0.25, 0.25], [0.9, 0.9]], every=True)
        >>> every.query.tolist(), every.point[:, 2].tolist()
        ([0, 0], [0.0, 5.0])
        """
        queries = as_uv(queries, check_finite=False).astype(np.float64)
        if not np.isfinite(queries).all():
            bad = int(np.count_nonzero(~np.isfinite(queries).all(axis=1)))
            raise ValueError(f"the texture coordinates to find have {bad} row(s) with NaN or "
                             "infinite values; remove them first")
        k = queries.shape[0]
        first = Covered(np.arange(k), np.empty(k, np.int64), np.empty((k, 3)),
                        np.empty((k, 3)), np.empty(k, np.int64))
        _kernels.uv_first_hits(self._grid, queries, _kernels.Covers(*first[1:4], first.hits))
        if not every:
            return first
        offsets = np.zeros(k + 1, np.int64)
        np.cumsum(first.hits, out=offsets[1:])
        total = int(offsets[-1])
        rows = Covered(np.empty(total, np.int64), np.empty(total, np.int64),
                       np.empty((total, 3)), np.empty((total, 3)), None)
        _kernels.uv_all_hits(self._grid, queries, offsets,
                             _kernels.Covers(rows.triangle, rows.weights, rows.point, rows.query))
        return rows._replace(hits=first.hits[rows.query])


def surface_points(points, triangles, tcoords, queries, *, every=False):
    """The triangle covering each (u, v) of a mesh's texture coordinates, and its 3-D point.

    One :meth:`UvGrid.surface_points` query on a grid built for it (build a
    :class:`UvGrid` to query one mesh several times). The inverse of
    :func:`locate` on the surface: the texture coordinates that ``locate``
    gives for a surface point lead back to it.

    Parameters
    ----------
    points : (N, 3) float array
        The mesh's points.
    triangles : (M, 3) int array
        Its triangles.
    tcoords : (N, 2) float array
        Its texture coordinates (u, v).
    queries : (K, 2) float array
        The texture coordinates to find.
    every : bool, default: False
        One row per distinct surface point found rather than per query.

    Returns
    -------
    Covered
        Per query (or per hit): the triangle (-1: none), its weights, the 3-D
        point and how many distinct surface points are at that (u, v).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.probe import surface_points
    >>> triangle = np.array([[0.0, 0, 0], [4, 0, 0], [0, 4, 2]])
    >>> uv = np.array([[0.0, 0], [1, 0], [0, 1]])
    >>> found = surface_points(triangle, [[0, 1, 2]], uv, [[0.25, 0.5]])
    >>> found.weights.tolist(), found.point.tolist()
    ([[0.25, 0.25, 0.5]], [[1.0, 2.0, 1.0]])
    """
    return UvGrid(points, triangles, tcoords).surface_points(queries, every=every)
