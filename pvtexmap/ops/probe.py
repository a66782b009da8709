"""The barycentric probe (see :mod:`pvtexmap.probe`): query points or texture
coordinates in, a PolyData of one point per query out."""

from __future__ import annotations

import numpy as np

from .. import probe as _probe
from .._checks import OPTION, OptionError, as_flag, as_size, as_uv
from ..meshdata import Surface, query_array
from ..names import (BARYCENTRIC, CELL_IDS, CLOSEST_POINTS, CORNER_IDS, DISTANCE, QUERY_IDS,
                     SURFACE_HITS, TCOORDS, VALID_MASK)
from ._common import _report

__all__ = ["locate", "surface_points"]


def _found_arrays(surface, triangle, weights):
    """The point arrays every probe writes: the input cell, the corners, their weights and
    the mask of what was found."""
    found = triangle >= 0
    cells = np.full(triangle.shape, -1, np.int64)
    cells[found] = surface.cell_of_triangle(triangle[found])
    corners = np.where(found[:, None], surface.triangles[np.where(found, triangle, 0)], -1)
    return [(CELL_IDS, cells, None), (CORNER_IDS, corners, None),
            (BARYCENTRIC, weights, None), (VALID_MASK, found.astype(np.uint8), None)]


def _tcoords_of(surface, tcoords):
    """The active texture coordinates (or the set ``tcoords``), any number of components,
    as the core checks them; None for a mesh without (only with ``tcoords=None``)."""
    if tcoords is None:
        return surface.point_array("tcoords")
    values = surface.named_array(tcoords)
    if values is None:
        surface.texture_coordinates(tcoords)  # raises, naming the mesh's sets
    return values


def _texels(size, components):
    """What texture coordinates in texels of an image of ``size`` are divided by to be
    normalized (``u = s / W``, ``v = t / H``); None without a size."""
    if size is None:
        return None
    if components > 2:
        raise OptionError(f"{OPTION} gives texels of an image (width and height): it takes "
                          f"texture coordinates of 1 or 2 components, not {components}", "size")
    return np.array(as_size(size)[:components], np.float64)


def locate(mesh, *, points, max_distance=None, tcoords=None, size=None, progress=None):
    """For each of ``points`` its closest point on this mesh (see
    :func:`pvtexmap.probe.locate`), as a new PolyData of those points (one vertex
    each) carrying the input's point arrays interpolated there and its cell arrays, as
    ``vtkProbeFilter`` carries them (zeros where nothing lies within
    ``max_distance``), and "Closest Points", "Distance", "Cell Ids", "Corner Ids",
    "Barycentric Weights" and "vtkValidPointMask"; the texture coordinates there,
    float64 (in texels of a ``size`` image if given), are its active texture
    coordinates."""
    surface = Surface(mesh)
    uv = _tcoords_of(surface, tcoords)
    queries = query_array(points, "points")
    _report(progress, 0.1, "locating")
    found = _probe.locate(surface.points, surface.triangles, queries, tcoords=uv,
                          max_distance=max_distance)
    _report(progress, 0.8, "writing")
    arrays = _found_arrays(surface, found.triangle, found.weights)
    arrays += [(CLOSEST_POINTS, found.point, None), (DISTANCE, found.distance, None)]
    if found.tcoords is not None:
        name = TCOORDS if tcoords is None else tcoords
        scale = _texels(size, found.tcoords.shape[1])
        arrays.append((name, found.tcoords if scale is None else found.tcoords * scale,
                       "tcoords"))
    return surface.probed(points=queries, triangle=found.triangle, weights=found.weights,
                          arrays=arrays)


def surface_points(mesh, *, uv, every=False, tcoords=None, size=None, progress=None):
    """The surface points of this mesh at the texture coordinates ``uv`` (see
    :func:`pvtexmap.probe.surface_points`), as a new PolyData of one vertex per query
    at its 3-D point (the origin where no triangle covers it) carrying the input's
    point arrays interpolated there and its cell arrays, the queries as active "Texture
    Coordinates", "Surface Hits", "Cell Ids", "Corner Ids", "Barycentric Weights" and
    "vtkValidPointMask"; with ``every``, one vertex per distinct surface point found,
    and "Query Ids". With ``size``, ``uv`` is in texels of an image of that size."""
    every = as_flag(every, "every")
    surface = Surface(mesh)
    mesh_uv = _tcoords_of(surface, tcoords)
    if mesh_uv is None:
        surface.texture_coordinates()  # raises: none, and what to do
    if mesh_uv.ndim != 2 or mesh_uv.shape[1] != 2:
        raise ValueError(f"surface_points needs 2-component texture coordinates (u, v); the "
                         f"mesh's have shape {mesh_uv.shape}")
    given_uv = query_array(uv, "uv", tcoords=True)
    scale = _texels(size, 2)
    queries = given_uv if scale is None else as_uv(given_uv, check_finite=False) / scale
    _report(progress, 0.1, "finding the triangles")
    covered = _probe.surface_points(surface.points, surface.triangles, mesh_uv, queries,
                                    every=every)
    _report(progress, 0.8, "writing")
    arrays = _found_arrays(surface, covered.triangle, covered.weights)
    query_uv = np.asarray(given_uv, np.float64)[covered.query]
    arrays += [(SURFACE_HITS, covered.hits, None), (TCOORDS, query_uv, "tcoords")]
    if every:
        arrays.append((QUERY_IDS, covered.query, None))
    return surface.probed(points=covered.point, triangle=covered.triangle,
                          weights=covered.weights, arrays=arrays)
