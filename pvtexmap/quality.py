"""How good a UV layout is: stretch, flips, texel density, overlaps, coverage.

Per triangle, the map from the surface to texture space is linear; its
Jacobian ``J`` (2 x 2 in an orthonormal frame of the triangle's plane) has
singular values ``s1 >= s2``:

- angle distortion ``s1 / s2``: 1 where the map is conformal (keeps angles),
  larger where it stretches one way more than the other, infinite where the
  UV triangle collapses to a segment. It is measured on the texture: in the
  unit square (a square texture), or, given the texture's size W x H, in
  texels (``(u W, v H)``), so that a 2:1 equirectangular image on a spherical
  map is undistorted at the equator;
- area distortion ``(|A_uv| / A_3d) / (sum |A_uv| / sum A_3d)``: the area
  stretch relative to the mesh's mean UV scale (or a scale given), 1 where
  the texture is spread as evenly as on average, 0 on a collapsed UV
  triangle;
- mirrored: the UV triangle winds clockwise, seen from the side its winding
  faces (a mirrored chart: tangent frames flip there, and a shader that
  ignores the handedness renders it wrong);
- texel density ``sqrt(W * H * |A_uv| / A_3d)`` for a W x H texture: texels
  per unit length on the surface.

A triangle of zero area on the surface covers nothing: it gets the neutral
values (1, 1, not mirrored, the mesh's mean density) and weighs nothing in
:func:`uv_quality`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import as_distance, as_points, as_size, as_triangles, as_uv

COVERAGE_GRID = (1024, 1024)  # texel centres that measure coverage without a texture size


class UVDistortion(NamedTuple):
    """Distortion of every triangle (the result of :func:`uv_distortion`).

    Attributes
    ----------
    angle : (M,) float64
        ``s1 / s2`` of the surface-to-UV Jacobian (1 = conformal, inf where the
        UV triangle has no area).
    area : (M,) float64
        Area stretch relative to the mesh's mean UV scale (1 = uniform).
    mirrored : (M,) bool
        The UV triangle is mirrored.
    texel_density : (M,) float64 or None
        Texels per unit length, when a texture size was given.
    area_3d : (M,) float64
        Area of each triangle on the surface (the weights of :func:`uv_quality`).
    """

    angle: np.ndarray
    area: np.ndarray
    mirrored: np.ndarray
    texel_density: np.ndarray | None
    area_3d: np.ndarray


def _corners(points, triangles, uv):
    """(M, 3, 3) float64 corner points and (M, 3, 2) float64 corner UVs."""
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    corner_uv = np.asarray(uv)
    if corner_uv.ndim == 3:
        if corner_uv.shape != (triangles.shape[0], 3, 2):
            raise ValueError(f"per-corner uv must have shape ({triangles.shape[0]}, 3, 2), "
                             f"got {corner_uv.shape}")
        corner_uv = as_uv(corner_uv.reshape(-1, 2)).reshape(-1, 3, 2)
    else:
        corner_uv = as_uv(uv, points.shape[0])[triangles]
    return points[triangles].astype(np.float64), corner_uv.astype(np.float64)


def _areas(corner_points, corner_uv):
    """(M,) signed UV areas and surface areas of the triangles."""
    uv_edge1, uv_edge2 = corner_uv[:, 1] - corner_uv[:, 0], corner_uv[:, 2] - corner_uv[:, 0]
    uv_area = 0.5 * (uv_edge1[:, 0] * uv_edge2[:, 1] - uv_edge1[:, 1] * uv_edge2[:, 0])
    cross = np.cross(corner_points[:, 1] - corner_points[:, 0],
                     corner_points[:, 2] - corner_points[:, 0])
    return uv_area, 0.5 * np.linalg.norm(cross, axis=1)


def _totals(uv_area, area_3d):
    """``(sum |A_uv|, sum A_3d)`` over the triangles of non-zero surface area."""
    flat = area_3d > 0
    return float(np.abs(uv_area[flat]).sum()), float(area_3d[flat].sum())


def _per_triangle(corner_points, corner_uv, size, scale=None):
    if scale is not None:
        scale = as_distance(scale, "scale")
    e1 = corner_points[:, 1] - corner_points[:, 0]
    e2 = corner_points[:, 2] - corner_points[:, 0]
    length1 = np.linalg.norm(e1, axis=1)
    uv_area, area_3d = _areas(corner_points, corner_uv)
    flat = area_3d > 0
    # e2 in the frame (e1 / |e1|, its in-plane normal): (x2, y2), and e1 is (|e1|, 0)
    safe = np.where(flat, length1, 1.0)
    x2 = np.einsum("ij,ij->i", e1, e2) / safe
    y2 = 2.0 * area_3d / safe
    texels = corner_uv if size is None else corner_uv * size  # angles as the texture shows them
    d1 = texels[:, 1] - texels[:, 0]
    d2 = texels[:, 2] - texels[:, 0]
    # J * 2A = T adj(P) with T = [d1 d2], P = [[|e1|, x2], [0, y2]]: the ratio of singular
    # values needs no division by the area, so slivers keep their precision
    a = d1[:, 0] * y2
    b = d2[:, 0] * length1 - d1[:, 0] * x2
    c = d1[:, 1] * y2
    d = d2[:, 1] * length1 - d1[:, 1] * x2
    # singular values (q + r) and |q - r|: q the conformal part, r the anti-conformal one
    q = np.hypot(a + d, c - b)
    r = np.hypot(a - d, c + b)
    with np.errstate(divide="ignore", invalid="ignore"):
        angle = np.where(q != r, (q + r) / np.abs(q - r), np.inf)
    if scale is None:
        uv_total, surface_total = _totals(uv_area, area_3d)
        scale = uv_total / surface_total if surface_total > 0 else 0.0
    ratio = np.abs(uv_area) / np.where(flat, area_3d, 1.0)
    area = ratio / scale if scale > 0 else np.zeros_like(ratio)
    density = None
    if size is not None:
        texels = float(size[0]) * float(size[1])
        density = np.where(flat, np.sqrt(texels * ratio), np.sqrt(texels * scale))
    return UVDistortion(angle=np.where(flat, angle, 1.0), area=np.where(flat, area, 1.0),
                        mirrored=flat & (uv_area < 0), texel_density=density, area_3d=area_3d)


def uv_distortion(points, triangles, uv, *, size=None, scale=None):
    """Angle and area distortion, mirroring and texel density of every triangle.

    See the module notes for the definitions.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    uv : (N, 2) or (M, 3, 2) float array
        Texture coordinates per point, or per triangle corner (what
        :func:`pvtexmap.atlas_uv` returns).
    size : (int, int), optional
        Texture width and height in texels: adds the texel density, and the
        angle distortion is measured in texels (see the module notes).
    scale : float, optional
        The UV scale (texture area per unit of surface area) the area
        distortion is relative to; the mesh's own mean, ``sum |A_uv| / sum
        A_3d``, by default. Give another to compare meshes on one scale, or a
        piece of a mesh on its whole mesh's (:func:`uv_area_totals`).

    Returns
    -------
    UVDistortion

    Examples
    --------
    A right triangle mapped with u stretched twice as much as v:

    >>> import numpy as np
    >>> from pvtexmap import uv_distortion
    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> d = uv_distortion(pts, [[0, 1, 2]], [[0, 0], [1, 0], [0, 0.5]], size=(64, 64))
    >>> float(d.angle[0]), float(d.area[0]), bool(d.mirrored[0]), float(d.texel_density[0])
    (2.0, 1.0, False, 45.254833995939045)

    On a 64 x 128 texture the same map is conformal: its texels are twice as tall.

    >>> float(uv_distortion(pts, [[0, 1, 2]], [[0, 0], [1, 0], [0, 0.5]], size=(64, 128)).angle[0])
    1.0

    Against a UV scale of 1 (a texture area equal to the surface's), its UV
    area of 0.25 on a surface area of 0.5 is half:

    >>> float(uv_distortion(pts, [[0, 1, 2]], [[0, 0], [1, 0], [0, 0.5]], scale=1.0).area[0])
    0.5
    """
    corner_points, corner_uv = _corners(points, triangles, uv)
    return _per_triangle(corner_points, corner_uv, None if size is None else as_size(size),
                         scale)


def uv_area_totals(points, triangles, uv):
    """``(sum |A_uv|, sum A_3d)`` over the triangles of non-zero surface area.

    Their ratio is the mean UV scale :func:`uv_distortion` measures the area
    distortion against; totals add up over the pieces of a mesh split into
    several (the cells of each piece counted once).

    Parameters
    ----------
    points : (N, 3) float array
    triangles : (M, 3) int array
    uv : (N, 2) or (M, 3, 2) float array

    Returns
    -------
    (float, float)
        Texture area and surface area.

    Examples
    --------
    >>> from pvtexmap.quality import uv_area_totals
    >>> uv_area_totals([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], [[0, 0], [1, 0], [0, 0.5]])
    (0.25, 0.5)
    """
    return _totals(*_areas(*_corners(points, triangles, uv)))


def uv_overlaps(corner_uv, size=COVERAGE_GRID):
    """For every UV triangle, how many other triangles it overlaps on a texel grid.

    Two triangles overlap when a texel centre ``((i + 0.5) / W, (j + 0.5) / H)``
    lies in both (for any whole i and j: the texture is not repeated, so a
    triangle past [0, 1] overlaps only what lies there too): what a bake at
    that size would write twice. A centre on an edge is the triangle's above
    the edge (left of it, where the edge is upright), the rule GPUs rasterize
    by, so every centre of a layout without folds is at most one triangle's:
    triangles that only share edges or corners overlap nothing, nor does a UV
    triangle of zero area, nor one too small to hold a texel centre.

    Parameters
    ----------
    corner_uv : (M, 3, 2) float array
        Texture coordinates of every triangle corner.
    size : (int, int), default: (1024, 1024)
        The texture's width and height in texels.

    Returns
    -------
    (M,) int32
        The number of other triangles each overlaps (the cell array ``"UV
        Overlap"`` of :func:`pvtexmap.ops.distortion`).

    Examples
    --------
    A unit square of two triangles, and a triangle over its lower-right half on
    a 4 x 4 texture: the third overlaps the first, whose texel centres it
    shares; the two halves of the square share an edge and nothing else.

    >>> import numpy as np
    >>> from pvtexmap.quality import uv_overlaps
    >>> uv = np.array([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]],
    ...                [[0.25, 0], [1, 0], [1, 0.75]]], float)
    >>> uv_overlaps(uv, (4, 4)).tolist()
    [1, 0, 1]
    """
    width, height = as_size(size)
    corner_uv = _finite_corners(corner_uv)
    counts = np.empty(corner_uv.shape[0], np.int32)
    _kernels.overlap_counts(corner_uv, width, height, counts)
    return counts


def _finite_corners(corner_uv):
    corner_uv = np.asarray(corner_uv)
    if corner_uv.ndim != 3 or corner_uv.shape[1:] != (3, 2):
        raise ValueError(f"corner_uv must have shape (M, 3, 2), got {corner_uv.shape}")
    return np.ascontiguousarray(as_uv(corner_uv.reshape(-1, 2)), np.float64).reshape(-1, 3, 2)


def uv_coverage(corner_uv, size=COVERAGE_GRID):
    """The share of the unit square that the UV triangles cover.

    Measured on a texel grid: the share of texel centres that lie in at least
    one UV triangle (what lies outside [0, 1]^2 does not count).

    Parameters
    ----------
    corner_uv : (M, 3, 2) float array
        Texture coordinates of every triangle corner.
    size : (int, int), default: (1024, 1024)
        The grid (the texture's size, for the texels it uses).

    Returns
    -------
    float
        In [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.quality import uv_coverage
    >>> uv_coverage(np.array([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]]], float))
    1.0
    """
    width, height = as_size(size)
    covered = _kernels.covered_texels(_finite_corners(corner_uv), width, height)
    return covered / (width * height)


def _weighted_quantiles(values, weights, quantiles):
    """The first value whose cumulative weight reaches q of the total, for each q (equal
    weights when there is no area at all)."""
    if not weights.sum() > 0:
        weights = np.ones_like(values)
    order = np.argsort(values, kind="stable")
    cumulative = np.cumsum(weights[order])
    at = np.searchsorted(cumulative, np.asarray(quantiles) * cumulative[-1], side="left")
    return [float(values[order[min(i, values.size - 1)]]) for i in at]


class UVQuality(NamedTuple):
    """A UV layout judged in numbers (the result of :func:`uv_quality`).

    Medians and 95th percentiles are weighted by surface area, so a large
    triangle counts for what it covers. Printing it gives a summary.

    Attributes
    ----------
    angle_median, angle_p95 : float
        Angle distortion (1 = conformal).
    area_median, area_p95 : float
        Area distortion (1 = uniform).
    mirrored : int
        Triangles whose UV triangle is mirrored.
    mirrored_share : float
        Their share of the surface area.
    overlapping : int
        Triangles that overlap another on the texture's texels (see
        :func:`uv_overlaps`).
    overlap_pairs : int
        Pairs of triangles that overlap (half the sum of ``"UV Overlap"``).
    coverage : float
        Share of the unit square the layout covers.
    density_median, density_p95 : float or None
        Texels per unit length (with a texture size).
    triangles : int
        Triangles judged.
    """

    angle_median: float
    angle_p95: float
    area_median: float
    area_p95: float
    mirrored: int
    mirrored_share: float
    overlapping: int
    overlap_pairs: int
    coverage: float
    density_median: float | None
    density_p95: float | None
    triangles: int

    def __str__(self):
        lines = [
            f"triangles:        {self.triangles}",
            f"angle distortion: median {self.angle_median:.4g}, p95 {self.angle_p95:.4g}"
            "  (1 = conformal)",
            f"area distortion:  median {self.area_median:.4g}, p95 {self.area_p95:.4g}"
            "  (1 = uniform)",
            f"mirrored:         {self.mirrored} triangle(s), {100 * self.mirrored_share:.3g}% "
            "of the area",
            f"overlapping:      {self.overlapping} triangle(s), {self.overlap_pairs} pair(s)",
            f"coverage:         {100 * self.coverage:.3g}% of the unit square",
        ]
        if self.density_median is not None:
            lines.append(f"texel density:    median {self.density_median:.4g}, "
                         f"p95 {self.density_p95:.4g} texels per unit length")
        return "\n".join(lines)


def uv_quality(points, triangles, uv, *, size=None, scale=None):
    """Judge a UV layout: distortion, mirrored and overlapping triangles, coverage.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    uv : (N, 2) or (M, 3, 2) float array
        Texture coordinates per point, or per triangle corner.
    size : (int, int), optional
        Texture width and height: adds the texel density, measures the angle
        distortion in texels, and the overlaps and the coverage on the
        texture's own texels (a 1024 x 1024 grid otherwise).
    scale : float, optional
        The UV scale the area distortion is relative to (see
        :func:`uv_distortion`); the mesh's own mean by default.

    Returns
    -------
    UVQuality

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap import uv_quality
    >>> plane = pv.Plane(i_resolution=4, j_resolution=4).triangulate().texmap.planar()
    >>> q = uv_quality(plane.points, plane.regular_faces, plane.active_texture_coordinates)
    >>> round(q.angle_p95, 6), round(q.area_p95, 6), q.mirrored, q.overlapping, q.coverage
    (1.0, 1.0, 0, 0, 1.0)
    >>> print(q)  # doctest: +NORMALIZE_WHITESPACE
    triangles:        32
    angle distortion: median 1, p95 1  (1 = conformal)
    area distortion:  median 1, p95 1  (1 = uniform)
    mirrored:         0 triangle(s), 0% of the area
    overlapping:      0 triangle(s), 0 pair(s)
    coverage:         100% of the unit square
    """
    size = None if size is None else as_size(size)
    corner_points, corner_uv = _corners(points, triangles, uv)
    d = _per_triangle(corner_points, corner_uv, size, scale)
    weights = d.area_3d
    total = weights.sum()
    angle_median, angle_p95 = _weighted_quantiles(d.angle, weights, (0.5, 0.95))
    area_median, area_p95 = _weighted_quantiles(d.area, weights, (0.5, 0.95))
    density = (None, None) if d.texel_density is None else \
        _weighted_quantiles(d.texel_density, weights, (0.5, 0.95))
    grid = size or COVERAGE_GRID
    overlaps = uv_overlaps(corner_uv, grid)
    return UVQuality(
        angle_median=angle_median, angle_p95=angle_p95,
        area_median=area_median, area_p95=area_p95,
        mirrored=int(np.count_nonzero(d.mirrored)),
        mirrored_share=float(weights[d.mirrored].sum() / total) if total > 0 else 0.0,
        overlapping=int(np.count_nonzero(overlaps)), overlap_pairs=int(overlaps.sum()) // 2,
        coverage=uv_coverage(corner_uv, grid),
        density_median=density[0], density_p95=density[1],
        triangles=int(corner_uv.shape[0]),
    )
