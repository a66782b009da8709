"""Mesh topology from triangle connectivity: boundary loops, pieces, manifoldness.

What an unwrapper needs to know before it runs: :func:`flatten_uv
<pvtexmap.flatten_uv>` maps manifold surfaces wound consistently and refuses
anything else with a message that says what the mesh is; the texture-aware
decimation needs every edge shared by at most two
triangles; :func:`split_non_manifold` cuts a mesh at its non-manifold edges and
vertices so that an atlas sees a manifold surface.

A *fan* is a set of corners of one point joined across edges that two
triangles share: a manifold point has one fan, a point where two surfaces touch
(a bow-tie) has several, and an edge shared by three or more triangles joins
none of them. Triangles that repeat a point id are degenerate and left out.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import as_triangles


def components(n, a, b):
    """Connected components of ``n`` nodes joined by the pairs ``(a[j], b[j])``.

    Parameters
    ----------
    n : int
        The number of nodes.
    a, b : (E,) int arrays
        The pairs, node ids in 0..n-1.

    Returns
    -------
    labels : (n,) int64
        The component of every node, numbered 0.. in the order of each
        component's smallest node.
    count : int
        The number of components.

    Examples
    --------
    >>> from pvtexmap.topology import components
    >>> labels, count = components(5, [0, 3], [1, 4])
    >>> labels.tolist(), count
    ([0, 0, 1, 2, 2], 3)
    """
    a = np.ascontiguousarray(a, dtype=np.int64)
    b = np.ascontiguousarray(b, dtype=np.int64)
    labels = np.empty(n, np.int64)
    count = _kernels.components(a, b, labels)
    if count < 0:
        raise ValueError(f"pairs refer to nodes outside 0..{n - 1}")
    return labels, count


class Topology(NamedTuple):
    """What a triangle mesh is, topologically (the result of :func:`describe`).

    Attributes
    ----------
    pieces : int
        Connected pieces (triangles joined through shared points).
    boundary_loops : int
        Closed chains of boundary edges (edges of one triangle).
    non_manifold_edges : int
        Edges shared by three or more triangles.
    non_manifold_vertices : int
        Points whose corners form more than one fan.
    misoriented_edges : int
        Edges two triangles traverse in the same direction (their windings
        disagree).
    degenerate : int
        Triangles that repeat a point id.
    euler : int
        Euler characteristic ``V - E + F`` of the used points, the edges and
        the other triangles: 1 for a disc, 2 for a closed genus-0 surface.
    """

    pieces: int
    boundary_loops: int
    non_manifold_edges: int
    non_manifold_vertices: int
    misoriented_edges: int
    degenerate: int
    euler: int

    @property
    def manifold(self):
        """No non-manifold edge or vertex and no degenerate triangle."""
        return not (self.non_manifold_edges or self.non_manifold_vertices or self.degenerate)

    @property
    def genus(self):
        """Handles of a single manifold piece: ``(2 - loops - euler) / 2``."""
        return (2 - self.boundary_loops - self.euler) // 2


class _Edges(NamedTuple):
    start: np.ndarray  # (3M,) point each half-edge (one per corner) leaves from
    end: np.ndarray  # (3M,) point it goes to
    good: np.ndarray  # (M,) triangles with three different point ids
    order: np.ndarray  # (H,) the half-edges of the good triangles, grouped by edge
    first: np.ndarray  # (E,) where each edge's run starts in ``order``
    counts: np.ndarray  # (E,) half-edges per edge


def _edges(triangles, n_points):
    """The half-edges of every corner, those of good triangles grouped by undirected edge."""
    tri = triangles.astype(np.int64, copy=False)
    start = tri.reshape(-1)
    end = tri[:, [1, 2, 0]].reshape(-1)
    good = (start != end).reshape(-1, 3).all(axis=1)
    half = np.flatnonzero(np.repeat(good, 3))
    key = np.minimum(start, end)[half] * n_points + np.maximum(start, end)[half]
    by_key = np.argsort(key, kind="stable")
    sorted_key = key[by_key]
    first = np.flatnonzero(np.r_[True, sorted_key[1:] != sorted_key[:-1]]) if key.size else \
        np.zeros(0, np.int64)
    counts = np.diff(np.r_[first, key.size])
    return _Edges(start, end, good, half[by_key], first, counts)


def _pairs(edges):
    """(E2, 2) the two half-edges of every edge that exactly two triangles share."""
    return edges.order[edges.first[edges.counts == 2][:, None] + np.arange(2)]


def _fans(triangles, edges):
    """Fan label of every corner (joined across edges of exactly two triangles)."""
    pairs = _pairs(edges)
    h1, h2 = pairs[:, 0], pairs[:, 1]

    def end_corner(h):  # the corner a half-edge arrives at
        return h - h % 3 + (h % 3 + 1) % 3

    same = edges.start[h1] == edges.start[h2]  # misoriented: both leave the same point
    a = np.concatenate([h1, end_corner(h1)])
    b = np.concatenate([np.where(same, h2, end_corner(h2)), np.where(same, end_corner(h2), h2)])
    return components(triangles.size, a, b)


def _good_corners(edges):
    return np.flatnonzero(np.repeat(edges.good, 3))


def describe(triangles, n_points):
    """The topology of a triangle mesh: pieces, boundary loops, manifoldness.

    Parameters
    ----------
    triangles : (M, 3) int array
        Triangle connectivity.
    n_points : int
        The number of points (ids are in 0..n_points-1).

    Returns
    -------
    Topology

    Examples
    --------
    Two triangles sharing an edge make a disc: one piece, one boundary loop.

    >>> import numpy as np
    >>> from pvtexmap.topology import describe
    >>> top = describe(np.array([[0, 1, 2], [0, 2, 3]]), 4)
    >>> top.pieces, top.boundary_loops, top.euler, top.manifold
    (1, 1, 1, True)
    """
    triangles = as_triangles(triangles, n_points)
    edges = _edges(triangles, n_points)
    fans, n_fans = _fans(triangles, edges)
    corners = _good_corners(edges)
    fan_used = np.zeros(n_fans, bool)
    fan_used[fans[corners]] = True
    fan_point = np.zeros(n_fans, np.int64)
    fan_point[fans[corners]] = edges.start[corners]
    fans_per_point = np.bincount(fan_point[fan_used], minlength=n_points)
    pairs = _pairs(edges)
    boundary = edges.order[edges.first[edges.counts == 1]]
    tri = triangles[edges.good].astype(np.int64)
    used = np.zeros(n_points, bool)
    used[tri.reshape(-1)] = True
    point_labels, _ = components(n_points, np.r_[tri[:, 0], tri[:, 1]], np.r_[tri[:, 1], tri[:, 2]])
    loop_labels, _ = components(n_points, edges.start[boundary], edges.end[boundary])
    on_boundary = np.zeros(n_points, bool)
    on_boundary[edges.start[boundary]] = True
    return Topology(
        pieces=int(np.unique(point_labels[used]).size),
        boundary_loops=int(np.unique(loop_labels[on_boundary]).size),
        non_manifold_edges=int(np.count_nonzero(edges.counts > 2)),
        non_manifold_vertices=int(np.count_nonzero(fans_per_point > 1)),
        misoriented_edges=int(np.count_nonzero(
            edges.start[pairs[:, 0]] == edges.start[pairs[:, 1]])),
        degenerate=int(np.count_nonzero(~edges.good)),
        euler=int(np.count_nonzero(used)) - int(edges.counts.size) + int(tri.shape[0]),
    )


class ManifoldSplit(NamedTuple):
    """A mesh cut at its non-manifold edges and vertices (see :func:`split_non_manifold`).

    Attributes
    ----------
    triangles : (M, 3) int64
        The same triangles, their corners pointing at the copies.
    source : (S,) int64
        For copy ``n_points + i``, the point it was copied from.
    """

    triangles: np.ndarray
    source: np.ndarray


def split_non_manifold(triangles, n_points):
    """Give every fan of a point its own point, so the mesh becomes manifold.

    Triangles that share an edge with two or more others are cut apart along
    it, and each fan of a point (see the module notes) after the first gets a
    copy of the point. Triangles keep their order; only their corners change.

    Parameters
    ----------
    triangles : (M, 3) int array
        Triangle connectivity.
    n_points : int
        The number of points.

    Returns
    -------
    ManifoldSplit

    Examples
    --------
    Two triangles that touch at point 0 only (a bow-tie): it gets a copy.

    >>> import numpy as np
    >>> from pvtexmap.topology import split_non_manifold
    >>> out = split_non_manifold(np.array([[0, 1, 2], [0, 3, 4]]), 5)
    >>> out.triangles.tolist(), out.source.tolist()
    ([[0, 1, 2], [5, 3, 4]], [0])
    """
    triangles = as_triangles(triangles, n_points)
    edges = _edges(triangles, n_points)
    fans, n_fans = _fans(triangles, edges)
    corners = _good_corners(edges)
    fan_point = np.full(n_fans, -1, np.int64)  # -1: the corner of a degenerate triangle
    fan_point[fans[corners]] = edges.start[corners]
    # fans are numbered by their first corner, so the first fan of a point comes first
    by_point = np.lexsort((np.arange(n_fans), fan_point))
    by_point = by_point[fan_point[by_point] >= 0]
    sorted_point = fan_point[by_point]
    keeps = np.r_[True, sorted_point[1:] != sorted_point[:-1]] if by_point.size else \
        np.zeros(0, bool)
    copies = by_point[~keeps]
    new_id = fan_point.copy()
    new_id[copies] = n_points + np.arange(copies.size)
    out = np.where(np.repeat(edges.good, 3), new_id[fans], edges.start)  # degenerate: kept
    return ManifoldSplit(out.reshape(-1, 3), fan_point[copies])
