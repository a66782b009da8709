"""Flattening open surfaces into the plane, chart by chart, in this process.

Three flattenings, compiled (Eigen's sparse Cholesky factorization, one chart
per thread):

- ``"lscm"``, the least squares conformal map: keeps angles as well as the
  surface allows, with a free boundary (two boundary points far apart are
  pinned). A planar chart comes out as a similarity of itself. Its area
  distortion grows with the surface's curvature: the middle of a dome comes
  out smaller than its rim.
- ``"arap"``, as-rigid-as-possible from the LSCM layout: some rounds of a local
  step, which fits every triangle the nearest rotation of its current map, and
  a global step, which solves one cotangent-Laplacian system (factored once)
  for the points. The local step keeps a part of every triangle's own scale
  (:data:`RIGIDITY`; 1 would be plain ARAP, 0 the conformal map again), which
  trades a little of LSCM's angle fidelity for much less area distortion:
  plain ARAP evens the areas out more, but bends the angles further than a
  texture can hide. Chosen over ABF++ (which keeps angles, so its areas are
  LSCM's) and over SLIM (whose guarantee of no flips needs a line search and
  a flip-free start, and which is slower per chart) because the area is what
  LSCM gets wrong, the local/global steps reuse one factorization, and every
  round is linear in the mesh.
- ``"harmonic"``: the boundary pinned to a circle (by arc length; of several
  boundary loops, the longest), the rest the harmonic map of it.

A chart must be an open surface: one piece, manifold, wound consistently,
without handles (holes are fine: their boundaries are free). What is not gets a
status (:data:`CHART_STATUS`) instead of coordinates, never NaN.
:func:`flatten_charts` flattens many charts of one mesh (the pieces an atlas
cut it into) and says what became of each; :func:`flatten_chart` one;
:func:`flatten_uv` a whole mesh, laid out in the unit square.
"""

from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import OptionError, as_choice, as_points, as_triangles
from .names import FLATTEN_METHODS
from .topology import components, describe
from .uv import planar_uv

#: What became of a chart, by the status number :func:`flatten_charts` gives it.
CHART_STATUS = ("flat", "closed", "handles", "non-manifold", "degenerate", "pieces", "failed")
#: Rounds of ARAP's local and global steps after the LSCM layout it starts from.
ARAP_ITERATIONS = 10
#: How much of its own scale ARAP's local step takes from every triangle: the target
#: of a triangle whose nearest similarity has scale ``s`` has scale ``s**(1 - RIGIDITY)``.
RIGIDITY = 0.3
#: The gap between charts that :func:`flatten_uv` lays side by side, as a share of
#: the layout's longer side.
CHART_GAP = 0.01


class FlattenWarning(UserWarning):
    """A flattening with triangles that fold over (their texture area is not positive)."""


class Flattened(NamedTuple):
    """Charts flattened (the result of :func:`flatten_charts`).

    Attributes
    ----------
    uv : (M, 3, 2) float64
        Texture coordinates of every triangle corner, each chart at the scale
        of the surface (its texture area equals its surface area) and
        somewhere near the origin; zeros where the chart is not flat or the
        triangle has no chart.
    status : (K,) int32
        What became of each chart, an index into :data:`CHART_STATUS`
        (0: flattened).
    flipped : (K,) int64
        Triangles of each chart whose texture area is not positive (folded
        over).
    """

    uv: np.ndarray
    status: np.ndarray
    flipped: np.ndarray


def flatten_charts(points, triangles, charts, *, method="lscm"):
    """Flatten every chart of a mesh on its own, in parallel.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    charts : (M,) int array
        The chart of each triangle, 0..K-1 (-1: none). Triangles of different
        charts may share points: each chart gets its own coordinates.
    method : {"lscm", "arap", "harmonic"}, default: "lscm"
        The flattening (see the module notes).

    Returns
    -------
    Flattened

    Examples
    --------
    Two squares, each its own chart, come out as themselves (up to a turn and
    a shift), each keeping its area.

    >>> import numpy as np
    >>> from pvtexmap.flatten import flatten_charts
    >>> points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 1], [2, 1, 1]],
    ...                   float)
    >>> triangles = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]])
    >>> result = flatten_charts(points, triangles, [0, 0, 1, 1])
    >>> result.status.tolist(), result.flipped.tolist()
    ([0, 0], [0, 0])
    >>> a, b, c = result.uv[0]
    >>> round(float(np.cross(b - a, c - a)) / 2, 9)
    0.5
    """
    points = as_points(points).astype(np.float64, copy=False)
    triangles = as_triangles(triangles, points.shape[0])
    charts = np.asarray(charts)
    if charts.shape != (triangles.shape[0],) or not np.issubdtype(charts.dtype, np.integer):
        raise ValueError(f"charts must be one int per triangle ({triangles.shape[0]}), "
                         f"got an array of shape {charts.shape} and dtype {charts.dtype}")
    method = as_choice(method, "method", FLATTEN_METHODS)
    charts = np.ascontiguousarray(charts, np.int64)
    count = int(charts.max(initial=-1)) + 1
    uv = np.zeros((triangles.shape[0], 3, 2))
    status = np.zeros(count, np.int32)
    flipped = np.zeros(count, np.int64)
    # centred and scaled by a power of two (exact) to an extent in [0.5, 1): coordinates
    # of 1e200 or 1e-200 neither overflow nor vanish in the kernel's squares
    scale = 1.0
    if points.size:
        low, high = points.min(axis=0), points.max(axis=0)
        half = float((0.5 * high - 0.5 * low).max())
        scale = 2.0 ** -(np.floor(np.log2(half)) + 2) if half > 0 else 1.0
        points = (points - (0.5 * low + 0.5 * high)) * scale
    _kernels.flatten_charts(np.ascontiguousarray(points), np.ascontiguousarray(triangles),
                            charts, FLATTEN_METHODS.index(method), ARAP_ITERATIONS, RIGIDITY,
                            uv, status, flipped)
    return Flattened(uv / scale, status, flipped)


def _refusal(status, count, operation):
    """The message for ``count`` charts of ``status`` (an index of :data:`CHART_STATUS`)."""
    what = CHART_STATUS[status]
    if what == "closed":
        return OptionError(f"{operation} maps open surfaces, but {count} piece(s) of the mesh "
                           "are closed", advice="atlas")
    if what == "handles":
        return OptionError(f"{operation} maps surfaces without handles, but {count} piece(s) "
                           "of the mesh have some", advice="atlas")
    if what == "non-manifold":
        return OptionError(f"{operation} needs a manifold surface wound consistently, but "
                           f"{count} piece(s) are not", advice="atlas_repair")
    if what == "degenerate":
        return ValueError(f"{count} piece(s) have triangles of zero area or with a repeated "
                          "point, which a flattening cannot place; remove them first "
                          "(mesh.clean())")
    return ValueError(f"{operation} could not solve for {count} piece(s) of the mesh (no "
                      "finite layout); clean the mesh (mesh.clean()) or try another method")


def flatten_chart(points, faces, *, method="lscm"):
    """Texture coordinates of one open surface, at its own scale.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    faces : (M, 3) int array
        Triangle connectivity: one piece, manifold, wound consistently, with
        a boundary and no handle.
    method : {"lscm", "arap", "harmonic"}, default: "lscm"
        The flattening (see the module notes).

    Returns
    -------
    (N, 2) float64 array
        Texture coordinates whose total area is the surface's; points no
        triangle uses get (0, 0).

    Raises
    ------
    ValueError
        The surface is not one open piece (closed, handles, non-manifold,
        several pieces, zero-area triangles), or no finite layout was found.

    Examples
    --------
    A planar mesh comes out as itself, up to a turn and a shift.

    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.flatten import flatten_chart
    >>> plane = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
    >>> uv = flatten_chart(plane.points, plane.regular_faces)
    >>> d = np.linalg.norm(uv[0] - uv[-1]), np.linalg.norm(plane.points[0] - plane.points[-1])
    >>> bool(np.isclose(*d))
    True
    """
    points = as_points(points)
    faces = as_triangles(faces, points.shape[0])
    result = flatten_charts(points, faces, np.zeros(faces.shape[0], np.int64), method=method)
    if result.status.size and result.status[0]:
        if CHART_STATUS[result.status[0]] == "pieces":
            raise OptionError("flatten_chart maps one piece, but the surface has several; "
                              "flatten them with flatten_charts", advice="atlas")
        raise _refusal(int(result.status[0]), 1, "flatten_chart")
    uv = np.zeros((points.shape[0], 2))
    uv[faces.reshape(-1)] = result.uv.reshape(-1, 2)
    return uv


def _signed_areas(uv, triangles):
    a, b, c = uv[triangles[:, 0]], uv[triangles[:, 1]], uv[triangles[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _aligned(uv, target):
    """``uv`` turned (never mirrored) about its centre to match ``target`` best (Kabsch)."""
    a, b = uv - uv.mean(axis=0), target - target.mean(axis=0)
    u, _, vt = np.linalg.svd(a.T @ b)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    return a @ (u @ np.diag([1.0, d]) @ vt)


def _rows(sizes, gap):
    """Lower-left corners for boxes of ``sizes`` (K, 2) in rows (tallest first), the
    rows about as wide as the whole is tall: a simple, deterministic layout."""
    order = np.lexsort((np.arange(len(sizes)), -sizes[:, 1]))
    width = max(float(np.sqrt(((sizes + gap).prod(axis=1)).sum())), float(sizes[:, 0].max()))
    corners = np.zeros_like(sizes)
    x = y = row_height = 0.0
    for k in order:
        if x > 0.0 and x + sizes[k, 0] > width:
            x, y, row_height = 0.0, y + row_height + gap, 0.0
        corners[k] = x, y
        x += sizes[k, 0] + gap
        row_height = max(row_height, sizes[k, 1])
    return corners


def flatten_uv(points, triangles, *, method="lscm"):
    """Texture coordinates of an open surface without seams, in the unit square.

    Every piece of the surface must be open (a terrain patch, a scanned face,
    a hemisphere; holes are fine) and is flattened on its own (see
    :mod:`pvtexmap.flatten`), turned (never mirrored) to line up with
    :func:`pvtexmap.planar_uv`'s axes of its points. One piece is scaled
    uniformly into [0, 1]^2, centred along its shorter side; several keep
    their relative sizes and are laid out in rows, apart.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    method : {"lscm", "arap", "harmonic"}, default: "lscm"
        ``"lscm"`` keeps angles best (free boundary); ``"arap"`` keeps areas
        much better for a little more angle distortion; ``"harmonic"`` pins
        the boundary to a circle.

    Returns
    -------
    (N, 2) float64 array
        Texture coordinates in [0, 1]; points no triangle uses get (0, 0).

    Raises
    ------
    ValueError
        A piece is closed or has handles, the mesh is non-manifold or wound
        inconsistently, or has zero-area triangles: the message says which,
        and points to :func:`pvtexmap.atlas_uv` for what cannot be one chart.

    Warns
    -----
    FlattenWarning
        Some triangles fold over (rare with ``"lscm"`` on a strongly curved
        surface; ``"harmonic"`` with obtuse triangles).

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap import flatten_uv, uv_quality
    >>> hills = pv.ParametricRandomHills().clean()
    >>> uv = flatten_uv(hills.points, hills.regular_faces)
    >>> q = uv_quality(hills.points, hills.regular_faces, uv)
    >>> q.mirrored, q.angle_p95 < 1.1
    (0, True)
    >>> q = uv_quality(hills.points, hills.regular_faces,
    ...                flatten_uv(hills.points, hills.regular_faces, method="arap"))
    >>> q.mirrored, q.area_p95 < 1.3
    (0, True)
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    method = as_choice(method, "method", FLATTEN_METHODS)
    topology = describe(triangles, points.shape[0])
    if topology.degenerate:
        raise ValueError(f"{topology.degenerate} triangle(s) repeat a point id; remove them "
                         "first (for example with mesh.clean())")
    if topology.non_manifold_edges or topology.non_manifold_vertices:
        raise OptionError(
            f"flatten needs a manifold surface, but the mesh has {topology.non_manifold_edges} "
            f"non-manifold edge(s) and {topology.non_manifold_vertices} non-manifold "
            "vertex(es)", advice="atlas_repair")
    if topology.misoriented_edges:
        raise ValueError(
            f"{topology.misoriented_edges} edge(s) join triangles wound in opposite directions; "
            "orient them consistently first (for example with "
            "mesh.compute_normals(consistent_normals=True))")
    corners = points[triangles].astype(np.float64)
    with np.errstate(over="ignore", invalid="ignore"):  # huge coordinates: not zero
        flat = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                       corners[:, 2] - corners[:, 0]), axis=1) == 0
    if flat.any():
        raise ValueError(f"{int(flat.sum())} triangle(s) have zero area, which a flattening "
                         "cannot place; remove them first")
    labels, _ = components(points.shape[0], np.r_[triangles[:, 0], triangles[:, 1]],
                           np.r_[triangles[:, 1], triangles[:, 2]])
    used, piece = np.unique(labels[triangles[:, 0]], return_inverse=True)
    piece = piece.reshape(-1)
    result = flatten_charts(points, triangles, piece, method=method)
    bad = result.status != 0
    if bad.any():
        first = int(result.status[bad][0])
        raise _refusal(first, int(np.count_nonzero(result.status == first)), "flatten")
    if result.flipped.any():
        warnings.warn(f"{int(result.flipped.sum())} triangle(s) fold over in the {method} "
                      "layout; try another method, or mesh.texmap.atlas(), which cuts charts",
                      FlattenWarning, stacklevel=2)
    out = np.zeros((points.shape[0], 2))
    out[triangles.reshape(-1)] = result.uv.reshape(-1, 2)
    point_piece = np.full(points.shape[0], -1, np.int64)
    point_piece[triangles.reshape(-1)] = np.repeat(piece, 3)
    lows, sizes = np.zeros((used.size, 2)), np.zeros((used.size, 2))
    for k in range(used.size):
        mine = np.flatnonzero(point_piece == k)
        target = planar_uv(points[mine])
        if _signed_areas(target, np.searchsorted(mine, triangles[piece == k])).sum() < 0:
            target[:, 0] = -target[:, 0]  # a layout to turn towards, never a mirror
        out[mine] = _aligned(out[mine], target)
        lows[k], sizes[k] = out[mine].min(axis=0), np.ptp(out[mine], axis=0)
    gap = CHART_GAP * float(sizes.max()) if used.size > 1 else 0.0
    corners = _rows(sizes, gap)
    has = point_piece >= 0
    out[has] += (corners - lows)[point_piece[has]]
    lo, hi = out[has].min(axis=0), out[has].max(axis=0)
    extent = float((hi - lo).max())
    out[has] = (out[has] - lo) / extent + (1.0 - (hi - lo) / extent) / 2.0
    return np.clip(out, 0.0, 1.0)  # rounding must not step outside the square
