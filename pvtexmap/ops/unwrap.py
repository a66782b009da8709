"""Texture coordinates by unwrapping (xatlas, flattening), their distortion, and
decimation that keeps them (PyMeshLab)."""

from __future__ import annotations

import inspect

import numpy as np

from .._checks import as_choice, as_points
from ..atlas import atlas_charts, own_atlas, pack_charts, uv_islands
from ..bvh import Bvh
from ..meshdata import Surface, has_polygons, quadric_decimation
from ..flatten import flatten_uv
from ..meshlab import as_reduction, decimate_textured
from ..names import (ANGLE_DISTORTION, AREA_DISTORTION, ATLAS_METHODS, ATLAS_SIZE, CHART_IDS,
                     MIRRORED, NORMALS, ORIGINAL_IDS, OVERLAP, TCOORDS, TEXEL_DENSITY)
from ..quality import COVERAGE_GRID, uv_area_totals as _area_totals, uv_distortion, uv_overlaps
from ..quality import uv_quality as _uv_quality
from ..seams import extend_rows, merge_points, split_seams
from ..tangents import smooth_normals
from ._common import _corner_tcoords_output, _report, _tcoords

__all__ = ["atlas", "atlas_many", "decimate", "distortion", "flatten", "repack",
           "uv_area_totals", "uv_quality"]


def atlas(mesh, *, method="xatlas", repair=False, unmirror=True, name=TCOORDS, progress=None,
          **options):
    """Automatic UV atlas from xatlas (see :func:`pvtexmap.atlas_charts`), written as the
    active texture coordinates ``name``, with the chart of every triangle as the cell
    array ``"Chart Ids"`` (int32; -1 on verts and lines) and the texture size the charts
    were packed for as the field data ``"Atlas Size"`` (width, height: on such a texture
    texels are square). No chart is mirrored unless ``unmirror=False``; ``repair`` cuts
    non-manifold edges and vertices apart for xatlas (the output keeps every cell). The
    triangles xatlas leaves out (zero-area ones, slivers) are collapsed onto a point of a
    neighbouring chart, and an :class:`pvtexmap.atlas.AtlasWarning` counts them and any
    triangles that overlap on the atlas's texels. With ``method`` "lscm" or "arap" the
    atlas is pvtexmap's own (:func:`pvtexmap.atlas.own_atlas`, whose ``size`` and
    ``padding`` are the options it takes)."""
    surface = Surface(mesh)
    _report(progress, 0.1, "computing charts")
    method = as_choice(method, "method", ATLAS_METHODS)
    if method == "xatlas":
        result = atlas_charts(surface.points, surface.triangles, repair=repair,
                              unmirror=unmirror, **options)
    else:
        others = sorted(set(options) - {"size", "padding"})
        if others:
            raise ValueError(f"atlas option(s) {', '.join(others)} are xatlas's; "
                             f"method {method!r} takes size and padding")
        result = own_atlas(surface.points, surface.triangles, method=method, repair=repair,
                           progress=None if progress is None else
                           lambda fraction, stage: progress(0.1 + 0.8 * fraction, stage),
                           **options)
    return _corner_tcoords_output(surface, result.uv, name, progress,
                                  cell_arrays=[(CHART_IDS, result.charts, -1)],
                                  field_arrays=[(ATLAS_SIZE, np.array(result.size, np.int64))])


def flatten(mesh, *, method="lscm", name=TCOORDS, progress=None):
    """Every piece of an open surface flattened into one chart, in this process (see
    :func:`pvtexmap.flatten_uv`): no seam, so no point is split; written as the active
    texture coordinates ``name``."""
    surface = Surface(mesh)
    _report(progress, 0.1, "flattening")
    uv = flatten_uv(surface.points, surface.triangles, method=method)
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[_tcoords(uv, name)])


def repack(mesh, *, size=1024, padding=2, texel_density=None, rotate=True, udim=False,
           tcoords=None, name=TCOORDS, progress=None):
    """The mesh's own charts (the islands of its texture coordinates ``tcoords``, the
    active ones by default) packed anew at one texel density by
    :func:`pvtexmap.atlas.pack_charts`, written as the active texture coordinates
    ``name``, with the chart of every triangle as the cell array ``"Chart Ids"`` (int32;
    -1 on verts and lines) and the image (tile) size as the field data ``"Atlas
    Size"``. Points are split where charts that shared them move apart."""
    surface = Surface(mesh)
    corner_uv = np.asarray(surface.texture_coordinates(tcoords))[surface.triangles]
    _report(progress, 0.1, "packing charts")
    packed = pack_charts(surface.points, surface.triangles, corner_uv, size=size,
                         padding=padding, texel_density=texel_density, rotate=rotate, udim=udim)
    return _corner_tcoords_output(surface, packed.uv, name, progress,
                                  cell_arrays=[(CHART_IDS, packed.charts, -1)],
                                  field_arrays=[(ATLAS_SIZE, np.array(packed.size, np.int64))])

def atlas_many(meshes, *, size=1024, padding=2, texel_density=None, rotate=True, udim=False,
               unwrap=True, tcoords=None, name=TCOORDS, progress=None):
    """One atlas shared by several meshes (``vtkPolyData``), the layer under
    :func:`pvtexmap.atlas_many` (see there): each mesh's charts (xatlas's with
    ``unwrap``, else the islands of its texture coordinates ``tcoords``) packed together
    by :func:`pvtexmap.atlas.pack_charts`; a new ``vtkPolyData`` per mesh, with chart ids
    numbered across all of them. Not in the operation table: it takes several meshes."""
    surfaces = [Surface(mesh) for mesh in meshes]
    if not surfaces:
        raise ValueError("atlas_many needs at least one mesh")
    points, triangles, corner_uv, charts, offset, first_chart = [], [], [], [], 0, 0
    for k, surface in enumerate(surfaces):
        _report(progress, 0.5 * k / len(surfaces), f"charts of mesh {k}")
        if unwrap:
            result = atlas_charts(surface.points, surface.triangles)
            uv, own = result.uv, result.charts
        else:
            uv = np.asarray(surface.texture_coordinates(tcoords))[surface.triangles]
            own = uv_islands(surface.points, surface.triangles, uv)
        points.append(surface.points.astype(np.float64))
        triangles.append(surface.triangles + offset)
        corner_uv.append(uv)
        charts.append(own.astype(np.int64) + first_chart)
        offset += surface.n_points
        first_chart = int(charts[-1].max(initial=first_chart - 1)) + 1
    _report(progress, 0.5, "packing charts")
    packed = pack_charts(np.concatenate(points), np.concatenate(triangles),
                         np.concatenate(corner_uv), charts=np.concatenate(charts), size=size,
                         padding=padding, texel_density=texel_density, rotate=rotate, udim=udim)
    ends = np.cumsum([surface.triangles.shape[0] for surface in surfaces])
    size_field = (ATLAS_SIZE, np.array(packed.size, np.int64))
    return [_corner_tcoords_output(surface, uv, name, None,
                                   cell_arrays=[(CHART_IDS, chart_ids, -1)],
                                   field_arrays=[size_field])
            for surface, uv, chart_ids in zip(surfaces, np.split(packed.uv, ends[:-1]),
                                              np.split(packed.charts, ends[:-1]))]

def distortion(mesh, *, size=None, scale=None, tcoords=None, progress=None):
    """The UV layout judged per triangle (see :func:`pvtexmap.uv_distortion`), written as
    cell arrays: ``"UV Angle Distortion"`` and ``"UV Area Distortion"`` (float32),
    ``"UV Mirrored"`` (uint8, 1 where mirrored), ``"UV Overlap"`` (int32, how many
    other triangles each overlaps on the texels of a ``size`` texture, 1024 x 1024
    without one: see :func:`pvtexmap.quality.uv_overlaps`; under MPI, among the
    triangles of its own piece) and, with ``size=(W, H)``, ``"Texel Density"``
    (float32, texels per unit length; the angle distortion is then measured in
    texels). Verts and lines get 1, 1, 0, 0 and 0. Polygons are triangulated
    (one row per triangle). ``scale`` is the UV scale the area distortion is relative
    to (the mesh's own mean by default). ``tcoords`` names the texture-coordinate set
    judged (the active one by default)."""
    surface = Surface(mesh)
    uv = surface.texture_coordinates(tcoords)
    _report(progress, 0.1, "measuring")
    d = uv_distortion(surface.points, surface.triangles, uv, size=size, scale=scale)
    overlaps = uv_overlaps(np.asarray(uv)[surface.triangles],
                           COVERAGE_GRID if size is None else size)
    cell_arrays = [(ANGLE_DISTORTION, d.angle.astype(np.float32), 1),
                   (AREA_DISTORTION, d.area.astype(np.float32), 1),
                   (MIRRORED, d.mirrored.astype(np.uint8), 0),
                   (OVERLAP, overlaps, 0)]
    if d.texel_density is not None:
        cell_arrays.append((TEXEL_DENSITY, d.texel_density.astype(np.float32), 0))
    _report(progress, 0.9, "writing")
    return surface.output(cell_arrays=cell_arrays)


def uv_area_totals(mesh, *, tcoords=None):
    """The texture and surface areas of a mesh's triangles, summed.

    What the pieces of a mesh split across MPI processes add up to find the
    whole mesh's UV scale (the ``scale`` of :func:`distortion`: the first sum
    over the second), as :func:`pvtexmap.quality.uv_area_totals` does for
    arrays.

    Parameters
    ----------
    mesh : vtkPolyData
        A surface with texture coordinates (polygons are triangulated).
    tcoords : str, optional
        The texture-coordinate set to use (the active one by default).

    Returns
    -------
    (float, float)
        ``(sum |A_uv|, sum A_3d)`` over the triangles; ``(0.0, 0.0)`` for a
        mesh without polygons.

    Examples
    --------
    A 2 x 1 rectangle mapped onto the whole unit square: texture area 1,
    surface area 2.

    >>> import pyvista as pv
    >>> from pvtexmap import ops
    >>> plane = pv.Plane(i_size=2, j_size=1).texmap.planar()
    >>> [round(float(total), 6) for total in ops.uv_area_totals(plane)]
    [1.0, 2.0]
    """
    if not has_polygons(mesh):
        return 0.0, 0.0
    surface = Surface(mesh)
    return _area_totals(surface.points, surface.triangles, surface.texture_coordinates(tcoords))


def uv_quality(mesh, *, size=None, scale=None, tcoords=None):
    """A mesh's UV layout judged in numbers: :func:`pvtexmap.uv_quality` on its triangles.

    What the accessor's ``uv_quality`` returns and ``pvtexmap distortion``
    prints beside the per-cell arrays of :func:`distortion`.

    Parameters
    ----------
    mesh : vtkPolyData
        A surface with texture coordinates (polygons are triangulated).
    size : (int, int), optional
        Texture width and height: adds the texel density and measures the
        coverage on the texture's texels.
    scale : float, optional
        The UV scale the area distortion is relative to (the mesh's own mean by
        default), as for :func:`distortion`.
    tcoords : str, optional
        The texture-coordinate set to judge (the active one by default).

    Returns
    -------
    pvtexmap.quality.UVQuality

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap import ops
    >>> quality = ops.uv_quality(pv.Plane().triangulate().texmap.planar())
    >>> quality.mirrored, quality.overlapping, round(quality.coverage, 6)
    (0, 0, 1.0)
    """
    surface = Surface(mesh)
    return _uv_quality(surface.points, surface.triangles, surface.texture_coordinates(tcoords),
                       size=size, scale=scale)


def _unmoved(surface, uv, points, point_uv):
    """For each new point, the input point it is (same position; of the copies split at a
    seam the one nearest in texture space, the first without ``uv``), or -1 where it moved."""
    n = surface.n_points
    group = merge_points(np.concatenate([surface.points.astype(np.float64), points])).group
    order = np.argsort(group[:n], kind="stable")
    lo = np.searchsorted(group[:n][order], group[n:], side="left")
    hi = np.searchsorted(group[:n][order], group[n:], side="right")
    best = np.full(points.shape[0], -1, np.int64)
    best_distance = np.full(points.shape[0], np.inf)
    for k in range(int((hi - lo).max(initial=0))):
        has = lo + k < hi
        candidate = order[np.minimum(lo + k, n - 1)]
        distance = (np.zeros(candidate.shape) if uv is None
                    else ((uv[candidate] - point_uv) ** 2).sum(axis=1))
        better = has & (distance < best_distance)
        best[better], best_distance[better] = candidate[better], distance[better]
    return best


def decimate(mesh, *, target_reduction=0.9, quality_threshold=0.3, texture_weight=1.0,
             preserve_boundary=False, boundary_weight=1.0, optimal_placement=True,
             preserve_normal=False, planar_quadric=False, tcoords=None, progress=None):
    """Quadric edge-collapse decimation; texture-aware by PyMeshLab when the mesh has
    texture coordinates (see :func:`pvtexmap.decimate_textured`).

    With texture coordinates (the active ones, or the set ``tcoords`` names, which
    becomes the active one; other sets are carried like any point array) they and
    their seams are kept (points split again at the seams). Without any, the mesh
    gets VTK's quadric decimation (``vtkQuadricDecimation``: in this process, with
    no PyMeshLab needed), which has none of the options after ``target_reduction``:
    giving one another value than its default is an error. A point that did not
    move keeps its input point's data and id in ``vtkOriginalPointIds``; a point
    the collapse moved gets its data interpolated at the nearest place on the input
    surface (barycentric weights; integer and string arrays take the nearest
    corner's) and -1 as its id. Each triangle takes the cell data of the input
    cell it is what remains of (without texture coordinates: the input cell
    nearest its centre). The active normals (``"Normals"`` if the input has none)
    are recomputed smooth on the decimated surface (angle-weighted, across seams),
    as the input's follow detail that is gone; tangents are not recomputed. Verts
    and lines are left out.
    """
    surface = Surface(mesh)
    textured = tcoords is not None or surface.point_array("tcoords") is not None
    tuning = {"quality_threshold": quality_threshold, "texture_weight": texture_weight,
              "preserve_boundary": preserve_boundary, "boundary_weight": boundary_weight,
              "optimal_placement": optimal_placement, "preserve_normal": preserve_normal,
              "planar_quadric": planar_quadric}  # PyMeshLab's options
    _report(progress, 0.1, "decimating")
    tree = None  # the input surface's, built once for the nearest-point queries below
    if textured:
        uv = surface.texture_coordinates(tcoords)
        result = decimate_textured(surface.points, surface.triangles, uv, target_reduction,
                                   **tuning)
        _report(progress, 0.7, "splitting seams")
        welded, welded_triangles = result.points, result.triangles
        split = split_seams(result.triangles, result.uv)
        point_source, triangles, point_uv = split.source, split.triangles, split.values
        cell_source = result.source
    else:
        defaults = inspect.signature(decimate).parameters
        changed = sorted(name for name, value in tuning.items()
                         if value != defaults[name].default)
        if changed:
            raise ValueError(
                f"{', '.join(changed)} tune the texture-aware decimation, but the mesh has no "
                "texture coordinates, so it gets VTK's quadric decimation, which takes "
                "target_reduction only; leave them out, or map the mesh first")
        # welded by position first, so points split at a seam do not open it
        finite = as_points(surface.points)  # no NaN into VTK
        merged = merge_points(finite)
        welded, welded_triangles = quadric_decimation(
            finite[merged.first], merged.group[surface.triangles], as_reduction(target_reduction))
        uv = point_uv = point_source = None
        triangles = welded_triangles
        centres = welded[welded_triangles].mean(axis=1)
        tree = Bvh(surface.points, surface.triangles)
        cell_source = tree.closest_points(centres).triangle
    points = welded if point_source is None else extend_rows(welded, point_source)
    normals = smooth_normals(welded, welded_triangles).astype(np.float32)
    normals = normals if point_source is None else extend_rows(normals, point_source)
    _report(progress, 0.8, "carrying point data")
    same = _unmoved(surface, uv, points, point_uv)
    rows = np.repeat(np.maximum(same, 0)[:, None], 3, axis=1)
    weights = np.zeros(rows.shape)
    weights[:, 0] = 1.0
    moved = np.flatnonzero(same < 0)
    if moved.size:
        tree = Bvh(surface.points, surface.triangles) if tree is None else tree
        nearest = tree.closest_points(points[moved])
        rows[moved] = surface.triangles[nearest.triangle]
        weights[moved] = nearest.barycentric
    input_ids = surface.named_array(ORIGINAL_IDS)
    ids = np.where(same < 0, -1, same if input_ids is None else input_ids[np.maximum(same, 0)])
    arrays = [(ORIGINAL_IDS, ids.astype(np.int64), None),
              (surface.active_name("normals") or NORMALS, normals, "normals")]
    if textured:
        arrays.append((tcoords or surface.active_name("tcoords"),
                       point_uv.astype(np.float32), "tcoords"))
    _report(progress, 0.9, "writing")
    return surface.resampled(points=points, triangles=triangles, rows=rows, weights=weights,
                             cell_rows=surface.cell_of_triangle(cell_source), arrays=arrays)
