"""Texture coordinates by projection: planar, spherical, cylindrical and cube maps; 1-D
coordinates from a scalar, 3-D ones from a box."""

from __future__ import annotations

import numpy as np

from .. import sampling as _sampling
from .. import uv as _uv
from .._checks import OPTION, OptionError, as_flag
from ..meshdata import Surface, active_scalars_name, array_names
from ..names import TCOORDS
from ..seams import split_points
from ._common import _corner_tcoords_output, _report, _tcoords, _tcoords_output

__all__ = ["cube", "cylindrical", "planar", "scalar_coordinates", "scalar_range", "solid",
           "spherical"]


def planar(mesh, *, origin=None, point_u=None, point_v=None, name=TCOORDS, progress=None):
    """Planar texture coordinates (see :func:`pvtexmap.planar_uv`), written as the active
    texture coordinates ``name`` (other arrays, other UV sets among them, are kept)."""
    surface = Surface(mesh)
    _report(progress, 0.1, "fitting plane")
    uv = _uv.planar_uv(
        surface.points, origin=origin, point_u=point_u, point_v=point_v,
        normals=surface.point_array("normals"),
    )
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[_tcoords(uv, name)])


def _periodic(surface, uv, on_axis, split, name, progress):
    if not split:
        return surface.output(arrays=[_tcoords(uv, name)])
    _report(progress, 0.5, "splitting seams")
    corners, corner_uv = _uv.wrap_corners(surface.triangles, uv, on_axis)
    _report(progress, 0.7, "writing")
    return _tcoords_output(surface, split_points(surface.triangles, uv, corners, corner_uv),
                           name)


def _centroid(surface):
    """The default centre of the mappings around an axis: the area-weighted centroid of
    the triangles (see :func:`pvtexmap.uv.centroid`)."""
    return _uv.centroid(_uv.centroid_sums(surface.points, surface.triangles))


def spherical(mesh, *, center=None, up=(0.0, 1.0, 0.0), seam=0.0, split_seams=True,
              name=TCOORDS, progress=None):
    """Spherical texture coordinates (see :func:`pvtexmap.spherical_uv`), written as the
    active texture coordinates ``name``."""
    split_seams = as_flag(split_seams, "split_seams")
    surface = Surface(mesh)
    center = _centroid(surface) if center is None else center
    _report(progress, 0.1, "projecting")
    uv, on_axis = _uv.spherical_uv(surface.points, center=center, up=up, seam=seam)
    return _periodic(surface, uv, on_axis, split_seams, name, progress)


def cylindrical(mesh, *, center=None, up=(0.0, 1.0, 0.0), seam=0.0, split_seams=True,
                height_range=None, name=TCOORDS, progress=None):
    """Cylindrical texture coordinates (see :func:`pvtexmap.cylindrical_uv`) around the
    axis ``up`` (as spherical's ``up``: a vector or an axis name), written as the active
    texture coordinates ``name``."""
    split_seams = as_flag(split_seams, "split_seams")
    surface = Surface(mesh)
    center = _centroid(surface) if center is None else center
    _report(progress, 0.1, "projecting")
    uv, on_axis = _uv.cylindrical_uv(surface.points, center=center, up=up, seam=seam,
                                     height_range=height_range)
    return _periodic(surface, uv, on_axis, split_seams, name, progress)


def cube(mesh, *, layout="cross", center=None, size=None, name=TCOORDS, progress=None):
    """Cube-map texture coordinates (see :func:`pvtexmap.cube_uv`), written as the active
    texture coordinates ``name``."""
    surface = Surface(mesh)
    _report(progress, 0.1, "projecting")
    corner_uv = _uv.cube_uv(
        surface.points, surface.triangles, layout=layout, center=center, size=size
    )
    return _corner_tcoords_output(surface, corner_uv, name, progress)


def _scalar_values(surface, scalars):
    """(values, is a cell array) of the array ``scalars`` (None: the active scalars)."""
    if scalars is None:
        scalars = active_scalars_name(surface.mesh)
        if scalars is None:
            raise OptionError(f"the mesh has no active scalars; name the array as {OPTION}",
                              "scalars")
    values, cells = surface.named_array(scalars), False
    if values is None:
        values, cells = surface.cell_values(scalars), True
    if values is None:
        points, cell_names = array_names(surface.mesh)
        raise OptionError(f"the mesh has no array {scalars!r} for {OPTION}; its point arrays "
                          f"are {points}, its cell arrays {cell_names}", "scalars")
    return values, cells


def scalar_range(mesh, *, scalars=None, component=None):
    """(low, high) of the values :func:`scalar_coordinates` scales (a vector's magnitude,
    or its ``component``): its default ``clim``, which the front ends reduce over the
    pieces of a mesh split across MPI processes.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.ops import scalar_range
    >>> plane = pv.Plane()
    >>> plane["x"] = plane.points[:, 0]
    >>> scalar_range(plane, scalars="x")
    (-0.5, 0.5)
    """
    values = _sampling.scalar_values(_scalar_values(Surface(mesh), scalars)[0],
                                     component=component)
    return float(values.min()), float(values.max())


def scalar_coordinates(mesh, *, scalars=None, component=None, clim=None, log=False, name=TCOORDS,
                       progress=None):
    """1-component texture coordinates from a point or cell array (see
    :func:`pvtexmap.sampling.scalar_coordinates`), written as the active texture
    coordinates ``name``: u in [0, 1] for a 1-D texture (a colour map, bands).

    ``scalars`` defaults to the active scalars (point data first). A cell array
    gives each triangle its own corners (points split, as at a seam), so every
    cell is one u, drawn flat.
    """
    surface = Surface(mesh)
    values, cells = _scalar_values(surface, scalars)
    _report(progress, 0.1, "scaling")
    u = _sampling.scalar_coordinates(values, clim=clim, log=log, component=component)
    if not cells:
        return surface.output(arrays=[_tcoords(u[:, None], name)])
    return _corner_tcoords_output(surface, np.repeat(u[:, None, None], 3, axis=1), name,
                                  progress)


def solid(mesh, *, bounds=None, origin=None, point_u=None, point_v=None, point_w=None,
          name=TCOORDS, progress=None):
    """3-component texture coordinates (u, v, w) of the points in a box (see
    :func:`pvtexmap.sampling.solid_coordinates`): the mesh's bounding box (or
    ``bounds``) into [0, 1]^3, or the box of ``origin`` and the three points that
    get (1, 0, 0), (0, 1, 0), (0, 0, 1); written as the active texture coordinates
    ``name``, for a 3-D texture."""
    surface = Surface(mesh)
    _report(progress, 0.1, "mapping")
    coords = _sampling.solid_coordinates(surface.points, bounds=bounds, origin=origin,
                                         point_u=point_u, point_v=point_v, point_w=point_w)
    return surface.output(arrays=[_tcoords(coords, name)])
