"""Rays and closest points on a triangle mesh: a bounding-volume hierarchy.

A :class:`Bvh` is built once over a mesh's triangles (in the compiled
kernels: a 4-wide tree of float boxes over the triangles sorted along a Morton
curve, the triangles kept in float64) and then answers two queries for any
number of points at once:

- :meth:`Bvh.ray_hits`: the hit nearest to each origin along its ray, in
  front of it or behind it, or one way only (a shadow or occlusion ray);
- :meth:`Bvh.closest_points`: the point of the mesh closest to each query.

:func:`ray_hits` and :func:`closest_points` build the tree for one query.
Both faces of a triangle count. A tie (two triangles at the same distance)
goes to the lower triangle id, so no answer depends on the thread count or on
how the tree was traversed.

The bakes (:mod:`pvtexmap.bake`: the normal-map baker casts a ray per texel,
``transfer_texture`` and ``bake`` from a source look up closest points),
camera occlusion (:func:`pvtexmap.camera.visibility`), decimation (which
carries point and cell data to the decimated mesh by closest point) and the
barycentric probe (:func:`pvtexmap.probe.locate`) all query it. A batch of
closest points is answered in the Morton order of the queries (neighbours walk
the same nodes, which are then in cache), each answer in its query's row.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import as_distance, as_points, as_triangles


class Hits(NamedTuple):
    """Points found on a triangle mesh, one row per query.

    Attributes
    ----------
    triangle : (K,) int64
        The triangle found, -1 where there was none within the distance.
    barycentric : (K, 3) float64
        The point's barycentric coordinates in it (zeros where there was none).
    distance : (K,) float64
        Along the ray, signed (negative behind the origin), for
        :meth:`Bvh.ray_hits`; Euclidean for :meth:`Bvh.closest_points` (0
        where there was none).
    """

    triangle: np.ndarray
    barycentric: np.ndarray
    distance: np.ndarray


class MeshArrays(NamedTuple):
    """A triangle mesh as the bakes and the camera queries read it.

    Attributes
    ----------
    points : (N, 3) float array
    triangles : (M, 3) int array
    normals : (N, 3) float array or None
        Point normals (need not be unit: they are interpolated, then
        normalized); None where they are not read (occluders).
    tangents : (N, 3) float array, optional
        Tangents; a tangent-space bake needs them.
    handedness : (N,) float array, optional
        +1 or -1 per point (``B = w * cross(N, T)``).
    """

    points: np.ndarray
    triangles: np.ndarray
    normals: np.ndarray | None
    tangents: np.ndarray | None = None
    handedness: np.ndarray | None = None


class Bvh:
    """A bounding-volume hierarchy over a triangle mesh, built once, queried many times.

    Parameters
    ----------
    points : (N, 3) float array
        The mesh's points (float32 or float64; the triangle tests run in
        float64 either way).
    triangles : (M, 3) int array
        Its triangles, at least one. A point cloud is a mesh whose triangles
        repeat each point: ``[[i, i, i] for each point i]``.
    normals : (N, 3) float array, optional
        Point normals, kept beside each triangle in the tree for a kernel that
        reads them at every hit (:func:`pvtexmap.bake.bake_normals`).

    Attributes
    ----------
    depth : int
        Levels of nodes below the root.
    kernel : pvtexmap._kernels.Bvh
        The compiled tree, for the kernels that query it themselves (the
        normal-map baker).

    Examples
    --------
    A unit square in z = 0, queried twice with one tree:

    >>> import numpy as np
    >>> from pvtexmap.bvh import Bvh
    >>> square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> tree = Bvh(square, [[0, 1, 2], [0, 2, 3]])
    >>> tree.closest_points([[2.0, 0.5, 0]]).distance.tolist()
    [1.0]
    >>> tree.ray_hits([[0.75, 0.25, 1]], [[0, 0, -1]], max_distance=5).triangle.tolist()
    [0]
    """

    def __init__(self, points, triangles, *, normals=None):
        points = as_points(points)
        triangles = as_triangles(triangles, points.shape[0])
        if triangles.shape[0] == 0:
            raise ValueError("the mesh has no triangles to find points on")
        if normals is not None:
            normals = as_points(normals, "normals").astype(np.float64)
            if normals.shape[0] != points.shape[0]:
                raise ValueError(f"normals must have one row per point ({points.shape[0]}), "
                                 f"got {normals.shape[0]}")
        self._tree = _kernels.Bvh(points, triangles, normals)

    @property
    def depth(self):
        return self._tree.depth

    @property
    def kernel(self):
        return self._tree

    def ray_hits(self, origins, directions, *, max_distance, min_distance=None):
        """The nearest hit along each ray, in front of or behind its origin.

        Parameters
        ----------
        origins : (K, 3) float array
            Where the rays start.
        directions : (K, 3) float array
            Their directions (normalized here; none may be zero).
        max_distance : float
            How far to look, either way.
        min_distance : float, optional
            Look one way only: the hits with ``min_distance <= t <=
            max_distance`` (a shadow or occlusion ray: a small
            ``min_distance`` skips the surface the ray starts on).

        Returns
        -------
        Hits
            The hit with the smallest ``|t|`` on ``origin + t * direction``,
            ``|t| <= max_distance`` (or ``min_distance <= t <= max_distance``);
            on a tie, the lower triangle id.

        Examples
        --------
        >>> from pvtexmap.bvh import Bvh
        >>> tree = Bvh([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
        >>> hits = tree.ray_hits([[0.25, 0.25, 1], [0.25, 0.25, 1]], [[0, 0, 1], [0, 0, -1]],
        ...                      max_distance=2, min_distance=0)
        >>> hits.triangle.tolist(), hits.distance.tolist()  # the first looks away
        ([-1, 0], [0.0, 1.0])
        """
        max_distance = as_distance(max_distance, "max_distance")
        low = -max_distance
        if min_distance is not None:
            low = as_distance(min_distance, "min_distance", zero=True)
            if low > max_distance:
                raise ValueError(f"min_distance ({low:g}) must not exceed max_distance "
                                 f"({max_distance:g})")
        origins = as_points(origins, "origins").astype(np.float64)
        directions = _as_unit(directions, origins.shape[0])
        hits = _hits(origins.shape[0])
        _kernels.line_hits(self._tree, origins, directions, low, max_distance,
                           _kernels.Hits(*hits))
        return hits

    def closest_points(self, queries, *, max_distance=None):
        """The closest point of the mesh to each query point.

        Parameters
        ----------
        queries : (K, 3) float array
            The points to look from.
        max_distance : float, optional
            Look no further (by default, the closest point wherever it is).

        Returns
        -------
        Hits
            The closest point's triangle (the lower id on a tie), barycentric
            coordinates and distance.

        Examples
        --------
        >>> from pvtexmap.bvh import Bvh
        >>> tree = Bvh([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
        >>> tree.closest_points([[1, 1, 0], [5, 5, 0]], max_distance=1).barycentric.tolist()
        [[0.0, 0.5, 0.5], [0.0, 0.0, 0.0]]
        """
        limit = np.inf if max_distance is None else as_distance(max_distance, "max_distance")
        queries = as_points(queries, "queries").astype(np.float64)
        hits = _hits(queries.shape[0])
        _kernels.closest_hits(self._tree, queries, limit, _kernels.Hits(*hits))
        return hits


def _as_unit(directions, n):
    arr = as_points(directions, "directions").astype(np.float64)
    if arr.shape[0] != n:
        raise ValueError(f"directions must have one row per origin ({n}), got {arr.shape[0]}")
    length = np.linalg.norm(arr, axis=1)
    if not (length > 0).all():
        raise ValueError(f"directions has {int(np.count_nonzero(length == 0))} zero row(s); "
                         "every ray needs a direction")
    return arr / length[:, None]


def _hits(n):
    return Hits(np.empty(n, np.int64), np.empty((n, 3)), np.empty(n))


def ray_hits(points, triangles, origins, directions, *, max_distance, min_distance=None):
    """The nearest hit on a triangle mesh along each ray, in front of or behind its origin.

    One :meth:`Bvh.ray_hits` query on a tree built for it (build a :class:`Bvh`
    to query one mesh several times).

    Parameters
    ----------
    points : (N, 3) float array
        The mesh's points.
    triangles : (M, 3) int array
        Its triangles (both faces count).
    origins : (K, 3) float array
        Where the rays start.
    directions : (K, 3) float array
        Their directions (normalized here).
    max_distance : float
        How far to look, either way.
    min_distance : float, optional
        Look one way only: the hits with ``min_distance <= t <= max_distance``.

    Returns
    -------
    Hits
        The hit with the smallest ``|t|`` on ``origin + t * direction``,
        ``|t| <= max_distance`` (or ``min_distance <= t <= max_distance``); on
        a tie, the lower triangle id.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.bvh import ray_hits
    >>> square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> hits = ray_hits(square, [[0, 1, 2], [0, 2, 3]], [[0.25, 0.5, 0.5], [0.25, 0.5, 2]],
    ...                 [[0, 0, 1], [0, 0, 1]], max_distance=1)
    >>> hits.triangle.tolist(), hits.distance.tolist()  # the second is 2 behind: too far
    ([1, -1], [-0.5, 0.0])
    >>> hits.barycentric[0].tolist()
    [0.5, 0.25, 0.25]
    >>> ray_hits(square, [[0, 1, 2], [0, 2, 3]], [[0.25, 0.5, 0.5]], [[0, 0, 1]],
    ...          max_distance=1, min_distance=0).triangle.tolist()  # the square is behind
    [-1]
    """
    return Bvh(points, triangles).ray_hits(origins, directions, max_distance=max_distance,
                                           min_distance=min_distance)


def closest_points(points, triangles, queries, *, max_distance=None):
    """The closest point of a triangle mesh to each query point.

    One :meth:`Bvh.closest_points` query on a tree built for it. A mesh of
    points only (a point cloud) gives each query its nearest point when
    ``triangles`` repeats it: ``[[i, i, i] for each point i]``.

    Parameters
    ----------
    points : (N, 3) float array
        The mesh's points.
    triangles : (M, 3) int array
        Its triangles.
    queries : (K, 3) float array
        The points to look from.
    max_distance : float, optional
        Look no further (by default, the closest point wherever it is).

    Returns
    -------
    Hits
        The closest point's triangle (the lower id on a tie), barycentric
        coordinates and distance.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.bvh import closest_points
    >>> triangle = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> hits = closest_points(triangle, [[0, 1, 2]], [[0.25, 0.25, 3], [2, 0, 0]])
    >>> hits.distance.tolist(), hits.barycentric.tolist()
    ([3.0, 1.0], [[0.5, 0.25, 0.25], [0.0, 1.0, 0.0]])
    """
    return Bvh(points, triangles).closest_points(queries, max_distance=max_distance)
