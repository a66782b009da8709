"""Texture-coordinate projections (pure numpy; arrays in, arrays out).

Texture space is normalized, (u, v) in [0, 1] with v up (the conventions,
the centre of the mappings around an axis and the pole rule are written out in
the documentation's Conventions page). Per-point projections return ``(N, 2)``
arrays; where corners of one point need different coordinates the projection
returns per-corner values or a sparse list of corner fixes, which
:mod:`pvtexmap.seams` turns into split points.
"""

from __future__ import annotations

import numpy as np

from . import _kernels
from ._checks import (OPTION, OptionError, OptionTypeError, _float_rows, as_choice,
                      as_direction, as_points, as_triangles, as_vector)
from .names import CUBE_LAYOUTS

_WORLD_AXES = np.eye(3)

# The axis of the spherical and cylindrical mappings, where u is undefined.
# A point is on it within AXIS_TOLERANCE of its distance from the centre (an angle
# in radians), or within AXIS_ROUNDING float epsilons of its and the centre's
# largest coordinates (what rounding the offset from the centre can leave over).
AXIS_TOLERANCE = 1e-6
AXIS_ROUNDING = 8
# A triangle the axis passes through (or misses by less than this many turns, as
# its corners see it: about 3e-5 of their distance from the axis) leaves no gap
# between its corners' u wider than half a turn plus this. About a hundred float32
# ulps of u; so a triangle that must be checked spans more than half a turn minus it.
PIERCE_TOLERANCE = 1e-5


def _frame_for_up(up, seam):
    """Rows: local x, up, local z; the identity for up = +y and no seam (the formulas' frame).

    The local x and z are the world's turned by the minimal rotation taking +y
    to ``up``, then turned about ``up`` by ``seam`` degrees, so that u wraps
    (u = 0) along local x.
    """
    y = np.array([0.0, 1.0, 0.0])
    if np.allclose(up, y):
        frame = np.eye(3)
    else:
        # Minimal rotation taking +y to ``up`` (Rodrigues), applied to the world x, z.
        v = np.cross(y, up)
        c = float(np.dot(y, up))
        if np.linalg.norm(v) < 1e-12:  # up = -y: rotate half a turn about z
            rot = np.diag([-1.0, -1.0, 1.0])
        else:
            vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
            rot = np.eye(3) + vx + vx @ vx / (1.0 + c)
        frame = rot.T  # rows are the rotated x, y(=up), z axes
    if seam == 0.0:
        return frame
    # u grows with the right-handed angle about up from local x (towards -local z):
    # the new local x is the direction at that angle ``seam``
    s, c = np.sin(np.radians(seam)), np.cos(np.radians(seam))
    x, z = frame[0], frame[2]
    return np.stack([c * x - s * z, frame[1], s * x + c * z])


def _as_seam(seam):
    if isinstance(seam, bool) or not isinstance(seam, (int, float, np.number)):
        raise OptionTypeError(f"{OPTION} must be a longitude in degrees, got {seam!r}",
                              "seam")
    if not np.isfinite(seam):
        raise OptionError(f"{OPTION} must be a finite longitude in degrees, got {seam}", "seam")
    return float(seam) % 360.0


def _bounds(points):
    """Lower and upper corners of the bounding box, two (3,) float64 arrays."""
    b = np.array(_kernels.bounds(points))
    return b[0::2], b[1::2]


def planar_uv(points, *, origin=None, point_u=None, point_v=None, normals=None):
    """Project points onto a plane and return normalized texture coordinates.

    With no plane given, the least-squares plane through the points is used:
    its normal is oriented along the mean of ``normals`` (or, without normals or
    when their mean is zero or not finite, so that its largest component is
    positive); u follows the world axis (x, then y, then z on ties) with the
    largest projection on the plane and ``v = cross(normal, u)``; u and v are
    each scaled to [0, 1] over the points.

    With ``origin``, ``point_u`` and ``point_v`` (VTK's origin, point1 and
    point2), ``u = (p - origin) . a / |a|^2`` with ``a = point_u - origin`` and
    likewise v, unscaled: points on ``point_u`` get u = 1.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    origin, point_u, point_v : (3,) float array, optional
        The plane as VTK gives it; all three or none.
    normals : (N, 3) float array, optional
        Point normals, only used to orient the fitted plane.

    Returns
    -------
    (N, 2) float32 array
        Texture coordinates (computed in float64).

    Examples
    --------
    On the unit square around the origin, (0.4, -0.25) maps to (0.9, 0.25).

    >>> import numpy as np
    >>> from pvtexmap import planar_uv
    >>> pts = np.array([[-.5, -.5, 0], [.5, -.5, 0], [.5, .5, 0], [-.5, .5, 0], [.4, -.25, 0]])
    >>> planar_uv(pts)[-1].tolist() == np.float32([0.9, 0.25]).tolist()
    True
    """
    points = as_points(points, check_finite=False)  # the sums below tell
    given = [x is not None for x in (origin, point_u, point_v)]
    if any(given):
        points = as_points(points)
        if not all(given):
            raise OptionError(f"give all of {OPTION} to define the plane, or none of them to "
                              "fit it to the points", ("origin", "point_u", "point_v"))
        origin = as_vector(origin, "origin", unit=False)
        axes = np.stack(
            [as_vector(point_u, "point_u", unit=False), as_vector(point_v, "point_v", unit=False)]
        ) - origin
        lengths2 = (axes * axes).sum(axis=1)
        if np.any(lengths2 == 0.0):
            raise ValueError("point_u and point_v must differ from origin")
        if np.linalg.norm(np.cross(axes[0], axes[1])) <= 1e-12 * lengths2.max():
            raise ValueError("origin, point_u and point_v are collinear; they must span a plane")
        return _project(points, origin, axes, np.zeros(2), 1.0 / lengths2)

    n = points.shape[0]
    if normals is not None:  # only their mean is used (NaN rows make it unusable)
        normals = as_points(normals, "normals", check_finite=False)
        if normals.shape[0] != n:
            raise ValueError(f"normals must have one row per point ({n}), got {normals.shape[0]}")
    center = points[0].astype(np.float64)  # a point of the mesh keeps the sums well conditioned
    axes = fit_plane(plane_moments(points, shift=center, normals=normals))
    lo0, hi0, lo1, hi1 = plane_extent(points, origin=center, axes=axes)
    return _project(points, center, axes, np.array([lo0, lo1]),
                    1.0 / np.array([hi0 - lo0, hi1 - lo1]))


# The fitted plane in parts, for a mesh split into pieces (the VTK filters under MPI):
# moments and extents of the pieces add up (or take the min and max) to the whole's.


def plane_moments(points, *, shift, normals=None):
    """The sums :func:`planar_uv` fits its plane from, over some points.

    Summed over the pieces of a mesh (with the same ``shift``) they are the
    sums over the whole mesh, from which :func:`fit_plane` gives the plane
    :func:`planar_uv` fits.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates; N may be 0.
    shift : (3,) float array
        Subtracted from the points before they are squared (a point near the
        mesh keeps the sums well conditioned).
    normals : (N, 3) float array, optional
        Point normals, whose sum orients the plane.

    Returns
    -------
    (13,) float64 array
        N, then the sums of ``d = p - shift``, of ``d d^T`` (xx, xy, xz, yy,
        yz, zz) and of the normals (zero without normals).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.uv import plane_moments
    >>> plane_moments(np.array([[1.0, 0, 0], [0, 2, 0]]), shift=(0, 0, 0)).tolist()
    [2.0, 1.0, 2.0, 0.0, 1.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    points = _float_rows(points, "points", 3)  # empty is fine: the sums are zero
    if normals is None:
        normals = np.zeros((0, 3))
    shift = np.ascontiguousarray(shift, np.float64)  # NaN from a NaN point: the sums tell
    if shift.shape != (3,):
        raise ValueError(f"shift must be a point (3,), got shape {shift.shape}")
    sums = np.array(_kernels.moments(points, shift, normals))
    if not np.isfinite(sums[:9]).all():
        as_points(points)  # raises for NaN or infinity
        raise ValueError("the coordinates are too large to fit a plane (the sums of their "
                         "squares overflow); scale the mesh down")
    return np.concatenate([[points.shape[0]], sums])


def fit_plane(moments):
    """The u and v axes of the least-squares plane, from :func:`plane_moments`.

    The normal is oriented along the sum of the normals (or, without usable
    normals, so that its largest component is positive); u is the world axis
    (x, then y, then z on ties) with the largest projection on the plane, and
    ``v = cross(normal, u)``.

    Parameters
    ----------
    moments : (13,) float array
        :func:`plane_moments` of the points, or their sum over pieces.

    Returns
    -------
    (2, 3) float64 array
        The unit u and v axes.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.uv import fit_plane, plane_moments
    >>> pts = np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0], [2, 1, 0]])
    >>> fit_plane(plane_moments(pts, shift=(1, 0.5, 0))).round(12).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    """
    moments = np.asarray(moments, np.float64)
    n, sums, direction = moments[0], moments[1:10], moments[10:]
    if n < 1:
        raise ValueError("the mesh has no points, so no plane fits it")
    mean = sums[:3] / n
    xx, xy, xz, yy, yz, zz = sums[3:9] / n
    cov = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]) - np.outer(mean, mean)
    evals, evecs = np.linalg.eigh(cov)
    if evals[1] <= 1e-12 * max(evals[2], np.finfo(float).tiny):
        raise ValueError(
            "the points are collinear (or a single point), so no plane fits them; "
            "give origin, point_u and point_v"
        )
    normal = evecs[:, 0]
    if not np.isfinite(direction).all() or not direction.any():
        direction = np.where(np.arange(3) == np.argmax(np.abs(normal)), 1.0, 0.0)
    if np.dot(normal, direction) < 0.0:
        normal = -normal
    projected = _WORLD_AXES - np.outer(_WORLD_AXES @ normal, normal)
    lengths = np.linalg.norm(projected, axis=1)
    u_axis = projected[np.flatnonzero(lengths >= lengths.max() - 1e-9)[0]]
    u_axis /= np.linalg.norm(u_axis)
    return np.stack([u_axis, np.cross(normal, u_axis)])


def plane_extent(points, *, origin, axes):
    """Lowest and highest ``(p - origin) . axes[k]``: (lo_u, hi_u, lo_v, hi_v), float64.

    An empty ``points`` gives (inf, -inf, inf, -inf), which leave a minimum and
    a maximum over pieces unchanged.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.uv import plane_extent
    >>> plane_extent(np.array([[1.0, 2, 3], [3, 0, 3]]), origin=(0, 0, 0),
    ...              axes=np.eye(3)[:2]).tolist()
    [1.0, 3.0, 0.0, 2.0]
    """
    points = _float_rows(points, "points", 3)
    origin = as_vector(origin, "origin", unit=False)
    return np.array(_kernels.project_ranges(points, origin, np.ascontiguousarray(axes, np.float64)))


def plane_points(origin, axes, extent):
    """The ``origin``, ``point_u`` and ``point_v`` of :func:`planar_uv` for a fitted plane.

    Given them, :func:`planar_uv` maps the extent (from :func:`plane_extent`,
    measured from ``origin`` along ``axes``) to [0, 1] exactly as its own fit
    does: how pieces of a mesh get the coordinates of the whole.

    Returns
    -------
    origin, point_u, point_v : (3,) float64 arrays

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.uv import plane_points
    >>> [p.tolist() for p in plane_points((0, 0, 0), np.eye(3)[:2], (1, 3, 0, 2))]
    [[1.0, 0.0, 0.0], [3.0, 0.0, 0.0], [1.0, 2.0, 0.0]]
    """
    axes = np.asarray(axes, np.float64)
    lo_u, hi_u, lo_v, hi_v = extent
    corner = np.asarray(origin, np.float64) + lo_u * axes[0] + lo_v * axes[1]
    return corner, corner + (hi_u - lo_u) * axes[0], corner + (hi_v - lo_v) * axes[1]


def _project(points, origin, axes, offset, scale):
    uv = np.empty((points.shape[0], 2), np.float32)
    _kernels.project(points, np.asarray(origin, np.float64), np.ascontiguousarray(axes, np.float64),
                     np.asarray(offset, np.float64), np.asarray(scale, np.float64), uv)
    return uv


def spherical_uv(points, *, center=None, up=(0.0, 1.0, 0.0), seam=0.0):
    """Spherical texture coordinates per point: longitude and latitude around ``up``.

    For the unit direction d from ``center``, in the frame where ``up`` is +y:
    ``phi = atan2(d.z, d.x)`` (+2 pi when negative), ``theta = acos(d.y)``,
    ``U = 1 - phi / 2 pi``, ``V = 1 - theta / pi``. So u is the longitude,
    growing with the right-handed angle about ``up``, and v the latitude, 1
    at the ``up`` pole. Where u is undefined (on the axis) or a triangle
    would smear it round the axis, :func:`wrap_corners` gives the corners
    their values (see the Conventions page).

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    center : (3,) float array, optional
        Centre of the projection; the mean of the points by default (the
        mappings of a mesh, ``mesh.texmap.spherical()`` and the others, take
        the area-weighted centroid of its surface: :func:`centroid`).
    up : (3,) float array or {"x", "y", "z", "-x", "-y", "-z"}, optional
        The polar axis, +y by default (PyVista's ``pv.Sphere`` has its poles
        on z: use ``up="z"``).
    seam : float, default: 0
        The longitude in degrees, about ``up`` and from the local x axis,
        where u wraps from 1 to 0. The local x axis is world +x for
        ``up="z"`` and ``up="y"``. An equirectangular Earth image on a z-up
        globe wants ``seam=180``: the prime meridian (+x) at u = 0.5, east
        (+y) to the right.

    Returns
    -------
    uv : (N, 2) float32 array
        Texture coordinates (computed in the precision of ``points``).
    on_axis : (N,) bool array
        Points on the polar axis (the poles, and a point at the centre),
        whose u is undefined: within :data:`AXIS_TOLERANCE` radians of it as
        seen from the centre, or within rounding of it. A point at the centre
        gets v = 0.5.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap import spherical_uv
    >>> uv, pole = spherical_uv(np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]]), center=(0, 0, 0))
    >>> uv.tolist(), pole.tolist()
    ([[0.25, 0.5], [1.0, 1.0], [1.0, 0.5]], [False, True, False])

    On a z-up globe with the seam at 180 degrees, +x is on the prime meridian
    (u = 0.5) and +y at 90 degrees east (u = 0.75):

    >>> uv, _ = spherical_uv(np.array([[1.0, 0, 0], [0, 1, 0]]), center=(0, 0, 0), up="z",
    ...                      seam=180)
    >>> uv[:, 0].round(6).tolist()
    [0.5, 0.75]
    """
    return _around_axis(points, center, up, "up", seam, spherical=True)


def cylindrical_uv(points, *, center=None, up=(0.0, 1.0, 0.0), seam=0.0, height_range=None):
    """Cylindrical texture coordinates per point.

    u is the longitude around the axis ``up`` as in :func:`spherical_uv`; v is
    the height along it scaled to [0, 1] over the points (or over
    ``height_range``).

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    center : (3,) float array, optional
        A point on the axis; the mean of the points by default (see
        :func:`spherical_uv`).
    up : (3,) float array or {"x", "y", "z", "-x", "-y", "-z"}, optional
        Direction of the cylinder axis (as spherical's polar axis), +y by default.
    seam : float, default: 0
        The longitude in degrees where u wraps (see :func:`spherical_uv`).
    height_range : (2,) float, optional
        The heights along the axis (from ``center``) that get v = 0 and v = 1;
        the points' own lowest and highest by default (for a mesh split into
        pieces, the range of :func:`axial_extent` over all of them).

    Returns
    -------
    uv : (N, 2) float32 array
        Texture coordinates (computed in the precision of ``points``).
    on_axis : (N,) bool array
        Points on the axis, whose u is undefined (within the tolerance of
        :func:`spherical_uv`, the distance measured from ``center``).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap import cylindrical_uv
    >>> uv, _ = cylindrical_uv(np.array([[0.0, -1, -1], [1, 1, 0]]), center=(0, 0, 0))
    >>> uv.round(12).tolist()
    [[0.25, 0.0], [1.0, 1.0]]
    """
    uv, on_axis = _around_axis(points, center, up, "up", seam, spherical=False)
    # float32, the heights' own precision: a range taken over pieces gives the same v
    lo, hi = (uv[:, 1].min(), uv[:, 1].max()) if height_range is None else (
        np.float32(height_range[0]), np.float32(height_range[1]))
    if not hi - lo > 0.0:
        raise OptionError(f"the mesh has no extent along the cylinder axis; choose another "
                          f"{OPTION} or use planar mapping", "up")
    uv[:, 1] = (uv[:, 1] - lo) / (hi - lo)
    return uv, on_axis


def axial_extent(points, *, center, up=(0.0, 1.0, 0.0)):
    """Lowest and highest height along the axis ``up`` from ``center``, as
    :func:`cylindrical_uv` measures.

    The range of it over the pieces of a mesh is the ``height_range`` that
    gives every piece the v of the whole; no points give (inf, -inf).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.uv import axial_extent
    >>> axial_extent(np.array([[0.0, -1, -1], [1, 2, 0]]), center=(0, 0, 0))
    (-1.0, 2.0)
    """
    if len(points) == 0:
        return np.inf, -np.inf
    # the seam turns the frame about the axis: the heights are the same for any
    heights = _around_axis(points, center, up, "up", 0.0, spherical=False)[0][:, 1]
    return float(heights.min()), float(heights.max())


def centroid_sums(points, triangles):
    """The sums :func:`centroid` finds the centre of a surface from.

    Summed over the pieces of a mesh (each triangle and each point counted
    on one piece) they are the sums over the whole mesh. The points are only
    counted when the triangles have no area, the only case :func:`centroid`
    needs them (and then no piece has any).

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates; N may be 0.
    triangles : (M, 3) int array
        Triangle connectivity; M may be 0.

    Returns
    -------
    (8,) float64 array
        The sum over the triangles of their area A times the mean of their
        corners (x, y, z), the sum of A, then the sum of the points (x, y,
        z) and their number (zeros when the sum of A is not 0).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.uv import centroid_sums
    >>> pts = np.array([[0.0, 0, 0], [3, 0, 0], [0, 2, 0]])
    >>> centroid_sums(pts, np.array([[0, 1, 2]])).tolist()
    [3.0, 2.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0]
    >>> centroid_sums(pts, np.array([[0, 1, 1]])).tolist()
    [0.0, 0.0, 0.0, 0.0, 3.0, 2.0, 0.0, 3.0]
    """
    points = _float_rows(points, "points", 3)  # empty is fine: the sums are zero
    triangles = as_triangles(triangles, points.shape[0], check_range=False)
    *area_sums, bad = _kernels.area_moments(points, triangles)
    if bad:
        as_triangles(triangles, points.shape[0])  # raises with the message
    sums = np.zeros(8)
    sums[:4] = area_sums
    if sums[3] == 0.0:  # the fallback's sums: a pass over the points only when needed
        sums[4:7] = _kernels.moments(points, np.zeros(3), np.zeros((0, 3)))[:3]
        sums[7] = points.shape[0]
    if not np.isfinite(sums).all():
        as_points(points)  # raises for NaN or infinity
        raise ValueError("the coordinates are too large to find the centre of the surface "
                         "(its sums overflow); scale the mesh down")
    return sums


def centroid(sums):
    """The default centre of the mappings around an axis, from :func:`centroid_sums`.

    The area-weighted centroid of the triangles (the centre of mass of the
    surface as a thin shell): on the axis of any mesh that is symmetric
    about one, however its points are spaced. A surface without area (no
    triangles, or only degenerate ones) gets the mean of its points.

    Parameters
    ----------
    sums : (8,) float array
        :func:`centroid_sums` of a mesh, or their sum over its pieces.

    Returns
    -------
    (3,) float64 array

    Examples
    --------
    A square with a fan of small triangles crowded into one corner: the
    centroid is still the square's centre.

    >>> import numpy as np
    >>> from pvtexmap.uv import centroid, centroid_sums
    >>> pts = np.array([[0.0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [0.1, 0.1, 0],
    ...                 [0.2, 0.1, 0]])
    >>> tri = np.array([[0, 5, 4], [0, 1, 5], [1, 2, 5], [2, 3, 4], [2, 4, 5], [3, 0, 4]])
    >>> centroid(centroid_sums(pts, tri)).round(12).tolist()
    [1.0, 1.0, 0.0]
    """
    sums = np.asarray(sums, np.float64)
    if sums[3] > 0.0:
        return sums[:3] / sums[3]
    if sums[7] < 1:
        raise ValueError("the mesh has no points, so it has no centre")
    return sums[4:7] / sums[7]


def _around_axis(points, center, up, up_name, seam, *, spherical):
    points = as_points(points, check_finite=False)  # the kernel counts them
    dtype = points.dtype
    frame = _frame_for_up(as_direction(up, up_name), _as_seam(seam))
    frame = np.ascontiguousarray(frame, dtype=dtype)
    if center is None:
        center = centroid(centroid_sums(points, np.zeros((0, 3), np.int64)))
    else:
        center = as_vector(center, "center", unit=False)
    uv = np.empty((points.shape[0], 2), np.float32)
    on_axis = np.empty(points.shape[0], dtype=bool)
    non_finite = _kernels.around_axis(points, center.astype(dtype), frame, spherical,
                                      AXIS_TOLERANCE, AXIS_ROUNDING * np.finfo(dtype).eps, uv,
                                      on_axis, _kernels.num_threads())
    if non_finite:
        as_points(points)  # raises for NaN or infinity
        raise ValueError(
            f"{non_finite} point(s) lie more than 1e37 from the centre; scale the mesh down"
        )
    return uv, on_axis


def wrap_corners(triangles, uv, on_axis):
    """Corner fixes for a periodic u: the wrap seam and the poles.

    A triangle whose corners span more than half a turn gets u + 1 on its low
    side (so u can exceed 1 a little; textures repeat): the side below the
    widest gap between its corners' u, so its corners take the shortest way
    round. A corner on the axis takes the mean u of the triangle's other
    corners. So does one corner of a triangle the axis passes through
    between its corners (no gap between their u is wider than half a turn,
    give or take :data:`PIERCE_TOLERANCE`): the corner opposite the
    narrowest gap, the one whose u leaves the triangle the narrowest span
    (at most a third of a turn; it is the corner nearest the axis when the
    axis passes near one).

    Parameters
    ----------
    triangles : (M, 3) int array
        Triangle connectivity.
    uv : (N, 2) float array
        Per-point coordinates from :func:`spherical_uv` or :func:`cylindrical_uv`.
    on_axis : (N,) bool array
        Points whose u is undefined.

    Returns
    -------
    corners : (C,) int64 array
        Flat corner indices into ``triangles.ravel()`` that need another value.
    corner_uv : (C, 2) float array
        The value each of them needs (pass both to :func:`split_points`).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap import wrap_corners
    >>> uv = np.array([[0.9, 0.5], [0.1, 0.5], [0.95, 0.6]])
    >>> corners, cuv = wrap_corners(np.array([[0, 1, 2]]), uv, np.zeros(3, bool))
    >>> corners.tolist(), cuv.round(6).tolist()
    ([1], [[1.1, 0.5]])
    """
    uv = np.asarray(uv)
    on_axis = np.ascontiguousarray(on_axis, dtype=bool)
    if uv.ndim != 2 or uv.shape[1] != 2 or on_axis.shape != uv.shape[:1]:
        raise ValueError(
            f"uv must have shape (N, 2) and on_axis shape (N,), got {uv.shape} and {on_axis.shape}"
        )
    uv = np.ascontiguousarray(uv, dtype=uv.dtype if uv.dtype in (np.float32, np.float64)
                              else np.float64)
    triangles = as_triangles(triangles, uv.shape[0], check_range=False)
    tris = _kernels.periodic_triangles(triangles, uv, on_axis, 0.5 - PIERCE_TOLERANCE)
    if tris is None:
        as_triangles(triangles, uv.shape[0])  # raises with the message
    tri = triangles[tris]
    cuv = uv[tri]  # (T, 3, 2)
    u = cuv[..., 0]
    pole = on_axis[tri]
    pole |= _pierced_corner(u, pole)
    u = np.where((u < _low_side_limit(u, pole)) & ~pole, u + 1, u)
    n_other = (~pole).sum(axis=1, keepdims=True)
    mean_other = np.where(pole, 0.0, u).sum(axis=1, keepdims=True) / np.maximum(n_other, 1)
    u = np.where(pole & (n_other > 0), mean_other, u)
    cuv[..., 0] = u
    corner_ids = tris[:, None] * 3 + np.arange(3)
    changed = (cuv != uv[tri]).any(axis=2)
    return corner_ids[changed], cuv[changed]


def _pierced_corner(u, pole):
    """(T, 3) bool: the corner each triangle the axis passes through gives up its u for.

    A triangle with no corner on the axis contains the axis when its
    corners' u leave no gap (the wrap-around gap included) wider than half a
    turn; the corner opposite the narrowest gap is marked.
    """
    order = np.argsort(u, axis=1, kind="stable")
    s = np.take_along_axis(u, order, axis=1)
    gaps = np.column_stack([s[:, 0] + 1 - s[:, 2], s[:, 1] - s[:, 0], s[:, 2] - s[:, 1]])
    pierced = (gaps.max(axis=1) <= 0.5 + PIERCE_TOLERANCE) & ~pole.any(axis=1)
    # gap k lies between sorted corners k - 1 and k: sorted corner (k + 1) % 3 faces it
    facing = (np.argmin(gaps, axis=1) + 1) % 3
    rows = np.arange(len(u))
    marked = np.zeros(u.shape, bool)
    marked[rows[pierced], order[rows, facing][pierced]] = True
    return marked


def _low_side_limit(u, pole):
    """Per triangle, the u below which corners get + 1 (0 where none do).

    The cut goes through the widest gap between the sorted u of the corners
    off the axis, the wrap-around gap included; ties keep the triangle as it is.
    """
    s = np.sort(np.where(pole, np.inf, u), axis=1)  # axis corners sort last
    n = (~pole).sum(axis=1)
    last = s[np.arange(len(s)), np.maximum(n - 1, 0)]
    with np.errstate(invalid="ignore"):  # inf - inf where corners lie on the axis: masked below
        gaps = np.column_stack([s[:, 0] + 1 - last, s[:, 1] - s[:, 0], s[:, 2] - s[:, 1]])
    gaps[n < 1, 0] = np.inf  # no corner off the axis: nothing to shift
    gaps[n < 3, 2] = -np.inf
    gaps[n < 2, 1] = -np.inf
    widest = np.argmax(gaps, axis=1)  # 0: the wrap gap, no shift
    upper = np.where(widest == 0, 0.0, s[np.arange(len(s)), np.maximum(widest, 1)])
    return upper[:, None]


# Cube map: for each face (+X, -X, +Y, -Y, +Z, -Z) the local (a, b) axes as
# signed world axes, and the (column, row-from-bottom) of its cell in the cross.
_CUBE_AXES = {
    # face: (a axis, a sign, b axis, b sign)
    0: (2, -1.0, 1, 1.0),  # +X: u along -z, v along +y
    1: (2, 1.0, 1, 1.0),  # -X: u along +z
    2: (0, 1.0, 2, -1.0),  # +Y: u along +x, v along -z
    3: (0, 1.0, 2, 1.0),  # -Y: u along +x, v along +z
    4: (0, 1.0, 1, 1.0),  # +Z: u along +x
    5: (0, -1.0, 1, 1.0),  # -Z: u along -x
}
_CROSS_CELLS = {0: (2, 1), 1: (0, 1), 2: (1, 2), 3: (1, 0), 4: (1, 1), 5: (3, 1)}


def cube_uv(points, triangles, *, layout="cross", center=None, size=None):
    """Cube-map texture coordinates per triangle corner.

    Each triangle goes to the face of the dominant axis of its face normal
    (ties: x, then y, then z). ``"cross"`` lays the faces out in a 4 x 3 grid
    of equal cells (for a 4:3 image)::

              +Y
         -X   +Z   +X   -Z
              -Y

    ``"faces"`` gives every face the whole [0, 1]^2. All faces share one scale
    (the cube of edge ``size``), so texels stay square.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    layout : {"cross", "faces"}, optional
        Where the faces go in texture space.
    center : (3,) float array, optional
        Centre of the cube; the centre of the bounding box by default.
    size : float, optional
        Edge length of the cube; by default twice the largest half-extent of
        the bounds.

    Returns
    -------
    (M, 3, 2) float32 array
        Texture coordinates of every corner (split them with
        :func:`split_seams`).

    Examples
    --------
    A triangle on the +Z face of the unit cube lands in the centre cell.

    >>> import numpy as np
    >>> from pvtexmap import cube_uv
    >>> pts = np.array([[-1.0, -1, 1], [1, -1, 1], [1, 1, 1], [-1, -1, -1]])
    >>> cube_uv(pts, np.array([[0, 1, 2]])).astype(float).round(6).tolist()
    [[[0.25, 0.333333], [0.5, 0.333333], [0.5, 0.666667]]]
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    as_choice(layout, "layout", CUBE_LAYOUTS)
    center, half = cube_box(*_bounds(points), center=center, size=size)
    corner = (points[triangles].astype(np.float64) - center) / half  # (M, 3, 3) in [-1, 1]
    normal = np.cross(corner[:, 1] - corner[:, 0], corner[:, 2] - corner[:, 0])
    axis = np.argmax(np.abs(normal), axis=1)
    positive = normal[np.arange(len(axis)), axis] >= 0.0
    face = 2 * axis + (~positive)
    uv = np.empty(corner.shape[:2] + (2,), np.float32)
    for f, (a_axis, a_sign, b_axis, b_sign) in _CUBE_AXES.items():
        sel = face == f
        a = (a_sign * corner[sel, :, a_axis] + 1.0) / 2.0
        b = (b_sign * corner[sel, :, b_axis] + 1.0) / 2.0
        if layout == "cross":
            col, row = _CROSS_CELLS[f]
            a = (col + a) / 4.0
            b = (row + b) / 3.0
        uv[sel, :, 0] = a
        uv[sel, :, 1] = b
    return uv


def cube_box(lo, hi, *, center=None, size=None):
    """The cube :func:`cube_uv` projects on, for points with bounds ``lo`` .. ``hi``.

    The centre is the bounding box's unless given; the half edge is half of
    ``size``, or by default the largest distance from the centre to a side of
    the box. Given the bounds of a whole mesh (the min and max over its
    pieces), it is the cube of the whole.

    Parameters
    ----------
    lo, hi : (3,) float arrays
        Corners of the bounding box.
    center : (3,) float array, optional
    size : float, optional

    Returns
    -------
    center : (3,) float64 array
    half : float
        Half the edge length (``size / 2`` is exactly it).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.uv import cube_box
    >>> center, half = cube_box(np.array([0.0, 0, 0]), np.array([4.0, 2, 2]))
    >>> center.tolist(), half
    ([2.0, 1.0, 1.0], 2.0)
    """
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    center = (lo + hi) / 2.0 if center is None else as_vector(center, "center", unit=False)
    if size is None:
        half = float(np.max(np.maximum(hi - center, center - lo)))
    else:
        if not isinstance(size, (int, float, np.number)) or not np.isfinite(size) or size <= 0:
            raise OptionError(f"{OPTION} must be a positive edge length, got {size!r}",
                              "size")
        half = float(size) / 2.0
    if half <= 0.0:
        raise ValueError("all points coincide, so there is no cube to project on; pass size")
    return center, half
