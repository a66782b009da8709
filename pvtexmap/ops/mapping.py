"""Texture coordinates by projection: planar, spherical, cylindrical and cube maps."""

from __future__ import annotations

from .. import uv as _uv
from .._checks import as_flag
from ..meshdata import Surface
from ..names import TCOORDS
from ..seams import split_points
from ._common import _corner_tcoords_output, _report, _tcoords, _tcoords_output

__all__ = ["cube", "cylindrical", "planar", "spherical"]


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
