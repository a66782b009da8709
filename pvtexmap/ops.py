"""Mesh-in, mesh-out operations shared by every front end.

Each function takes a ``vtkPolyData`` (a ``pyvista.PolyData`` is one), reads it
through :class:`pvtexmap.meshdata.Surface` (images through
:func:`pvtexmap.imagedata.read_image`), calls the core once and returns a new
``vtkPolyData``. The policies an operation needs (which diagonal a quad is cut
along, which normals a frame starts from) live here. The accessor, the VTK
filters and the command line are thin wrappers over these, so all three give
the same result. No pyvista here.

``progress``, where accepted, is a callable ``progress(fraction, stage)``.
"""

from __future__ import annotations

import inspect
import warnings
from typing import NamedTuple

import numpy as np

from . import uv as _uv
from ._checks import (as_choice, as_distance, as_dtype, as_flag, as_image, as_name, as_points,
                      as_size)
from . import bake as _bake
from .bake import (BakedArrays, BakedImage, BakeWarning, MeshArrays, bake_normals,
                   closest_points, colorize, default_max_distance, missed, rasterize_uv,
                   texel_values)
from .imagedata import read_image
from .meshdata import (PointCloud, Surface, active_scalars_name, array_names, has_polygons,
                       polydata)
from .names import (ANGLE_DISTORTION, AREA_DISTORTION, ATLAS_SIZE, BAKE_DTYPES, BITANGENTS,
                    CHART_IDS, CONVENTIONS, GEOMETRIC_NORMALS, HANDEDNESS, MIRRORED, NORMALS,
                    ORIGINAL_IDS, OVERLAP, SPACES, TANGENTS, TCOORDS, TEXEL_DENSITY, TEXEL_MISSED,
                    TEXTURE_COLORS, VISIBLE)
from .normalmap import encode_normal_map, perturb_normals, sample_normal_map
from .sampling import filter_pixels, sample_texture, to_image_dtype
from .seams import blend_rows, extend_rows, merge_points, split_points, split_seams
from .tangents import TangentFrames, smooth_normals, split_quads, tangent_frames


def _report(progress, fraction, stage):
    if progress is not None:
        progress(fraction, stage)


def _tcoords(uv, name):
    """The output entry of active float32 tcoords ``name`` (no copy when uv is float32)."""
    return as_name(name, "name"), np.asarray(uv, np.float32), "tcoords"


def _tcoords_output(surface, split, name, cell_arrays=(), field_arrays=()):
    """Output with the split applied and its values as active tcoords."""
    return surface.output(triangles=split.triangles, source=split.source,
                          arrays=[_tcoords(split.values, name)], cell_arrays=cell_arrays,
                          field_arrays=field_arrays)


def _corner_tcoords_output(surface, corner_uv, name, progress, cell_arrays=(), field_arrays=()):
    """Output with per-corner (M, 3, 2) texture coordinates, points split at seams."""
    _report(progress, 0.6, "splitting seams")
    split = split_seams(
        surface.triangles, corner_uv, point_values=np.zeros((surface.n_points, 2))
    )
    _report(progress, 0.8, "writing")
    return _tcoords_output(surface, split, name, cell_arrays, field_arrays)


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


def cylindrical(mesh, *, center=None, axis=(0.0, 1.0, 0.0), seam=0.0, split_seams=True,
                name=TCOORDS, height_range=None, progress=None):
    """Cylindrical texture coordinates (see :func:`pvtexmap.cylindrical_uv`), written as
    the active texture coordinates ``name``."""
    split_seams = as_flag(split_seams, "split_seams")
    surface = Surface(mesh)
    center = _centroid(surface) if center is None else center
    _report(progress, 0.1, "projecting")
    uv, on_axis = _uv.cylindrical_uv(surface.points, center=center, axis=axis, seam=seam,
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


def atlas(mesh, *, repair=False, unmirror=True, name=TCOORDS, progress=None, **options):
    """Automatic UV atlas from xatlas (see :func:`pvtexmap.atlas_charts`), written as the
    active texture coordinates ``name``, with the chart of every triangle as the cell
    array ``"Chart Ids"`` (int32; -1 on verts and lines) and the texture size the charts
    were packed for as the field data ``"Atlas Size"`` (width, height: on such a texture
    texels are square). No chart is mirrored unless ``unmirror=False``; ``repair`` cuts
    non-manifold edges and vertices apart for xatlas (the output keeps every cell). The
    triangles xatlas leaves out (zero-area ones, slivers) are collapsed onto a point of a
    neighbouring chart, and an :class:`pvtexmap.atlas.AtlasWarning` counts them and any
    triangles that overlap on the atlas's texels."""
    from .atlas import atlas_charts

    surface = Surface(mesh)
    _report(progress, 0.1, "computing charts")
    result = atlas_charts(surface.points, surface.triangles, repair=repair, unmirror=unmirror,
                          **options)
    return _corner_tcoords_output(surface, result.uv, name, progress,
                                  cell_arrays=[(CHART_IDS, result.charts, -1)],
                                  field_arrays=[(ATLAS_SIZE, np.array(result.size, np.int64))])


def flatten(mesh, *, method="lscm", name=TCOORDS, progress=None):
    """One chart for a disc-like surface by PyMeshLab (see :func:`pvtexmap.flatten_uv`):
    no seam, so no point is split; written as the active texture coordinates ``name``."""
    from .meshlab import flatten_uv

    surface = Surface(mesh)
    _report(progress, 0.1, "flattening")
    uv = flatten_uv(surface.points, surface.triangles, method=method)
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[_tcoords(uv, name)])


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
    from .quality import COVERAGE_GRID, uv_distortion, uv_overlaps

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


def _uv_area_totals(mesh, *, tcoords=None):
    """``(sum |A_uv|, sum A_3d)`` of the mesh's triangles (see
    :func:`pvtexmap.quality.uv_area_totals`): what the pieces of a split mesh add up
    to find the whole mesh's UV scale. A mesh without polygons gives ``(0.0, 0.0)``."""
    from .quality import uv_area_totals as totals

    if mesh.GetNumberOfPolys() + mesh.GetNumberOfStrips() == 0:
        return 0.0, 0.0
    surface = Surface(mesh)
    return totals(surface.points, surface.triangles, surface.texture_coordinates(tcoords))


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


# the options of the texture-aware collapse and their defaults: a mesh without texture
# coordinates is decimated by VTK's quadric decimation, which has none of them
def _quadric_decimation(surface, target_reduction):
    """VTK's quadric decimation of the surface welded by position (so points split at a
    seam do not open it): the remaining points and their triangles."""
    from vtkmodules.vtkFiltersCore import vtkQuadricDecimation

    points = as_points(surface.points)  # no NaN into VTK
    welded = merge_points(points)
    triangles = welded.group[surface.triangles]
    bare = polydata(points[welded.first],
                    offsets=np.arange(0, 3 * triangles.shape[0] + 1, 3),
                    connectivity=triangles.ravel())
    algorithm = vtkQuadricDecimation()
    algorithm.SetInputData(bare)
    algorithm.SetTargetReduction(target_reduction)
    algorithm.Update()
    out = algorithm.GetOutput()
    if out.GetNumberOfPolys() == 0:
        raise ValueError(f"decimating {surface.triangles.shape[0]} triangle(s) by "
                         f"{target_reduction:g} leaves none; decimate less (a smaller "
                         "target_reduction)")
    result = Surface(out)
    return np.array(result.points, np.float64), np.array(result.triangles, np.int64)


def decimate(mesh, *, target_reduction, quality_threshold=0.3, texture_weight=1.0,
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
    from .meshlab import as_reduction, decimate_textured

    surface = Surface(mesh)
    textured = tcoords is not None or surface.point_array("tcoords") is not None
    tuning = {"quality_threshold": quality_threshold, "texture_weight": texture_weight,
              "preserve_boundary": preserve_boundary, "boundary_weight": boundary_weight,
              "optimal_placement": optimal_placement, "preserve_normal": preserve_normal,
              "planar_quadric": planar_quadric}  # PyMeshLab's options
    _report(progress, 0.1, "decimating")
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
        welded, welded_triangles = _quadric_decimation(surface, as_reduction(target_reduction))
        uv = point_uv = point_source = None
        triangles = welded_triangles
        centres = welded[welded_triangles].mean(axis=1)
        cell_source = closest_points(surface.points, surface.triangles, centres).triangle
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
        nearest = closest_points(surface.points, surface.triangles, points[moved])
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


def sample(mesh, *, texture, method="bilinear", wrap="repeat", name=TEXTURE_COLORS,
           tcoords=None, progress=None):
    """Texture colours at the points (see :func:`pvtexmap.sample_texture`).

    The colours are clamped to the image's range and kept in its dtype (uint8
    for an 8-bit image), written as the active scalars ``name``: (N, C), or
    (N,) for a one-channel image. ``tcoords`` names the texture-coordinate set
    (the active one by default).
    """
    name = as_name(name, "name")
    surface = Surface(mesh)
    uv = surface.texture_coordinates(tcoords)
    _report(progress, 0.1, "reading texture")
    image = read_image(texture, name="texture")
    _report(progress, 0.3, "sampling")
    values = sample_texture(image, uv, method=method, wrap=wrap)
    colors = to_image_dtype(values, np.asarray(image).dtype)
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[(name, colors[:, 0] if colors.shape[1] == 1 else colors,
                                   "scalars")])


def _mikktspace_triangles(surface, uv):
    """The surface's triangles with its quads cut along the diagonal MikkTSpace cuts.

    VTK's triangle filter cuts a quad along its shorter diagonal in space;
    MikkTSpace, given the quad, along the shorter one in texture space
    (:func:`pvtexmap.split_quads`), so a baker that received the quads used
    those triangles.
    """
    rows, quads = surface.quads()
    if quads.size == 0:
        return surface.triangles
    triangles = surface.triangles.copy()
    triangles[rows.ravel()] = split_quads(surface.points, uv, quads).reshape(-1, 3)
    return triangles


class _Frames(NamedTuple):
    """Tangent frames an operation computed, and what it computed them on."""

    frames: TangentFrames
    triangles: np.ndarray  # the triangles they were computed on (quads cut MikkTSpace's way)
    normals: np.ndarray  # (N, 3) the normals they were computed with
    smooth: bool  # the mesh had no normals, these are angle-weighted smooth ones

    def arrays(self):
        """The point arrays that record the frames (and the smooth normals)."""
        arrays = [(TANGENTS, self.frames.tangents, "tangents"),
                  (BITANGENTS, self.frames.bitangents, None),
                  (HANDEDNESS, self.frames.handedness, None)]
        if self.smooth:
            arrays.append((NORMALS, extend_rows(self.normals, self.frames.source), "normals"))
        return arrays

    def output(self, surface, arrays, active=None):
        """The new mesh, points split where the frames split them."""
        source = self.frames.source
        if source.size == 0 and self.triangles is surface.triangles:
            return surface.output(arrays=arrays, active=active)
        return surface.output(triangles=self.frames.triangles,
                              source=source if source.size else None, arrays=arrays,
                              active=active)


def _seam_normals(surface, triangles):
    """Angle-weighted smooth normals that a split seam does not break, (N, 3) float32.

    Computed on the surface welded by position, so the copies of a split
    point get the normal the point had before the split. Points with one
    ``vtkOriginalPointIds`` count as one when they share the position;
    otherwise (no ids, or ids that name other points) points with equal
    coordinates do.
    """
    ids = surface.named_array(ORIGINAL_IDS)
    merged = None
    if ids is not None and ids.ndim == 1:
        merged = merge_points(ids)
        if not np.array_equal(surface.points[merged.first][merged.group], surface.points):
            merged = None
    if merged is None:
        merged = merge_points(surface.points)
    welded = smooth_normals(surface.points[merged.first], merged.group[triangles])
    return welded.astype(np.float32)[merged.group]


def _frames(surface, uv, *, split, progress):
    """MikkTSpace frames of a surface, from its active normals or, without any, from
    seam-aware smooth normals (no point is split for them)."""
    triangles = _mikktspace_triangles(surface, uv)
    normals = surface.point_array("normals")
    smooth = normals is None
    if smooth:
        _report(progress, 0.05, "computing normals")
        normals = _seam_normals(surface, triangles)
    _report(progress, 0.1, "computing tangent frames")
    frames = tangent_frames(surface.points, triangles, normals, uv, split=split)
    return _Frames(frames, triangles, normals, smooth)


def normals(mesh, *, progress=None):
    """Smooth point normals that show no shading seam where points are split.

    Angle-weighted normals computed on the mesh welded by position (through
    ``vtkOriginalPointIds`` where present), so every copy of a split point
    gets one normal; written as the active ``"Normals"`` (N, 3) float32.
    Points, cells and all other arrays are kept.
    """
    surface = Surface(mesh)
    _report(progress, 0.1, "computing normals")
    result = _seam_normals(surface, surface.triangles)
    _report(progress, 0.9, "writing")
    return surface.output(arrays=[(NORMALS, result, "normals")])


def weld(mesh, *, progress=None):
    """Merge the points whose position, normal and texture coordinates all agree.

    The inverse of a seam split: copies that carry the same values as their
    source become one point again, while points that differ in any of the
    three (a real UV seam) stay apart. The kept point is the first of its
    group, with its point data; ``vtkOriginalPointIds`` is kept where the mesh
    has it, else recorded (each kept point's id in the input). Cells keep their
    order and their data.
    """
    surface = Surface(mesh)
    columns = [surface.points] + [values for values in (surface.point_array("normals"),
                                                        surface.point_array("tcoords"))
                                  if values is not None]
    _report(progress, 0.1, "merging points")
    merged = merge_points(*columns)
    _report(progress, 0.8, "writing")
    return surface.output(triangles=merged.group[surface.triangles], rows=merged.first)


def tangents(mesh, *, split=True, tcoords=None, progress=None):
    """MikkTSpace tangent frames per point (see :func:`pvtexmap.tangent_frames`).

    Writes ``"Tangents"`` (N, 3) float32 as the active tangents,
    ``"Bitangents"`` (N, 3) float32 (``w * cross(N, T)``) and
    ``"Tangent Handedness"`` (N,) float32 (``w``, +1 or -1), for the
    texture-coordinate set ``tcoords`` (the active one by default; a named set
    becomes the active one, as the frames belong to it). A mesh without point
    normals first gets seam-aware smooth normals (:func:`normals`), written as
    the active ``"Normals"`` (no point is split for them). With ``split`` the
    points whose corners need different frames (mirror lines of the UV layout)
    are split like UV seams: point data carried over, ``vtkOriginalPointIds``
    recorded. Cells keep their order; verts and lines pass through. Polygons
    are triangulated, quads along the diagonal MikkTSpace cuts
    (:func:`pvtexmap.split_quads`), so a quad mesh gets the frames a
    baker that receives the quads computes.
    """
    surface = Surface(mesh)
    uv = surface.texture_coordinates(tcoords)
    result = _frames(surface, uv, split=as_flag(split, "split"), progress=progress)
    _report(progress, 0.9, "writing")
    return result.output(surface, result.arrays(), _active_set(tcoords))


def _active_set(tcoords):
    """The ``active`` argument of :meth:`Surface.output` that makes ``tcoords`` active."""
    return None if tcoords is None else {"tcoords": tcoords}


def apply_normal_map(mesh, *, texture, strength=1.0, convention="opengl", method="bilinear",
                     wrap="repeat", tcoords=None, progress=None):
    """Point normals perturbed by a tangent-space normal map.

    The map is sampled at the texture coordinates and decoded
    (:func:`pvtexmap.normalmap.sample_normal_map`), then moved to object space
    with the point's tangent frame (:func:`pvtexmap.perturb_normals`). The
    frame is the active tangents and ``"Bitangents"`` (or ``w * cross(N, T)``
    from ``"Tangent Handedness"``, as a glTF file stores frames) when the mesh
    has them, else the frames :func:`tangents` computes (which may split points; their
    arrays are written too). The result is the active ``"Normals"``; the
    normals it started from are kept as ``"Geometric Normals"`` (a mesh
    without normals starts from seam-aware smooth ones, :func:`normals`). A
    mesh that already has ``"Geometric Normals"`` starts from those, so
    mapping twice replaces rather than compounds. ``tcoords`` names the
    texture-coordinate set (the active one by default; a named set becomes
    the active one).
    """
    surface = Surface(mesh)
    uv = surface.texture_coordinates(tcoords)
    _report(progress, 0.05, "reading normal map")
    image = read_image(texture, name="normal map")
    _report(progress, 0.1, "sampling normal map")
    ts_normals = sample_normal_map(image, uv, convention=convention, method=method, wrap=wrap)
    normals = surface.named_array(GEOMETRIC_NORMALS)
    if normals is None:
        normals = surface.point_array("normals")
    tangent, bitangent = surface.point_array("tangents"), surface.named_array(BITANGENTS)
    handedness = surface.named_array(HANDEDNESS)
    if normals is None and tangent is not None and (bitangent is not None
                                                    or handedness is not None):
        normals = _seam_normals(surface, surface.triangles)
    if tangent is not None and bitangent is None and handedness is not None:
        # frames as a glTF file stores them: B = w cross(N, T)
        bitangent = (np.asarray(handedness).reshape(-1, 1)
                     * np.cross(normals, tangent[:, :3])).astype(np.float32)
    computed = None
    if tangent is None or bitangent is None:
        computed = _frames(surface, uv, split=True, progress=None if progress is None else
                           lambda fraction, stage: progress(0.2 + 0.5 * fraction, stage))
        source = computed.frames.source
        tangent, bitangent = computed.frames.tangents, computed.frames.bitangents
        ts_normals = extend_rows(ts_normals, source)
        normals = extend_rows(computed.normals if normals is None else normals, source)
    _report(progress, 0.8, "perturbing normals")
    perturbed = perturb_normals(normals, tangent, bitangent, ts_normals, strength=strength)
    _report(progress, 0.95, "writing")
    arrays = [(GEOMETRIC_NORMALS, normals, None),
              (NORMALS, perturbed.astype(np.float32, copy=False), "normals")]
    if computed is None:
        return surface.output(arrays=arrays, active=_active_set(tcoords))
    frame_arrays = [entry for entry in computed.arrays() if entry[0] != NORMALS]
    return computed.output(surface, frame_arrays + arrays, _active_set(tcoords))


def _scalar_coordinates(surface, scalars, clim):
    """The scalars ``scalars`` (magnitude of a vector) as texture coordinates: u from
    ``clim`` (the scalars' range by default) to [0, 1], v = 0.5."""
    values = surface.named_array(as_name(scalars, "scalars"))
    if values is None:
        cell = surface.mesh.GetCellData().GetArray(scalars) is not None
        raise ValueError(
            f"mesh has no point array {scalars!r}" + ("; it is a cell array: call "
                                                      "mesh.cell_data_to_point_data() first"
                                                      if cell else ""))
    values = np.asarray(values, np.float64)
    if values.ndim == 2:
        values = np.linalg.norm(values, axis=1)
    if not np.isfinite(values).all():
        raise ValueError(f"the scalars {scalars!r} have NaN or infinite values; "
                         "replace them first")
    low, high = (values.min(), values.max()) if clim is None else map(float, clim)
    if not high >= low:
        raise ValueError(f"clim must be (low, high) with low <= high, got {clim!r}")
    u = np.clip((values - low) / (high - low), 0.0, 1.0) if high > low else np.zeros_like(values)
    return np.stack([u, np.full_like(u, 0.5)], axis=1).astype(np.float32)


def _file_image(image, name):
    """An image as a textured file stores it: uint8 or uint16 (floats in [0, 1] become
    uint16)."""
    pixels = as_image(read_image(image, name=name), name)
    if pixels.dtype.kind == "f":
        pixels = np.rint(np.clip(pixels, 0.0, 1.0) * 65535).astype(np.uint16)
    return pixels


def save(mesh, path, *, texture=None, normal_map=None, materials=None, scalars=None, cmap=None,
         clim=None, tcoords=None, progress=None):
    """Write a mesh with its textures as glTF (``.glb``, ``.gltf``) or OBJ + MTL (``.obj``).

    Parameters
    ----------
    mesh : vtkPolyData
    path : str or os.PathLike
        The file; its suffix picks the format.
    texture, normal_map : image, optional
        One material's base-colour image and normal map (anything
        :func:`pvtexmap.imagedata.read_image` reads; float images in [0, 1]
        are stored as 16-bit PNG).
    materials : list of pvtexmap.textured.Material, optional
        Instead of ``texture`` and ``normal_map``: one material per value of
        the mesh's ``"Material Ids"`` cell array (what :func:`pvtexmap.read`
        returns).
    scalars : str, optional
        Instead of images: colour the mesh by this point array through the
        colour table ``cmap`` ((K, 3) or (K, 4)), written as a K x 1 texture
        sampled nearest and clamped, with the scalar (scaled from ``clim``,
        the scalars' range by default) as u. Every viewer then shows the
        colours VTK's lookup table gives, interpolated across the triangles
        as VTK interpolates scalars before mapping.
    tcoords : str, optional
        The texture-coordinate set to write (the active one by default).

    Returns
    -------
    list of pathlib.Path
        The files written, the mesh file first.

    Notes
    -----
    A glTF file gets ``TANGENT`` from the mesh's ``"Tangents"`` and
    ``"Tangent Handedness"``; with a normal map and no such arrays they are
    computed (:func:`tangents`, which may split points). Triangles only:
    verts and lines are not written.
    """
    from pathlib import Path

    from . import textured
    from .names import MATERIAL_IDS, NO_TCOORDS

    path = Path(path)
    textured.format_module(path, "write")  # refuse an unknown format before any work
    if scalars is not None:
        if texture is not None or normal_map is not None or materials is not None:
            raise ValueError("scalars colours the mesh with its own texture; leave out "
                             "texture, normal_map and materials")
        if cmap is None:
            raise ValueError("scalars needs a colour map: cmap='viridis' (a matplotlib "
                             "name) or a (K, 3) table of colours")
        materials = [textured.Material("colormap", texture=_color_table(cmap)[None],
                                       method="nearest", wrap="clamp")]
    elif materials is not None:
        if texture is not None or normal_map is not None:
            raise ValueError("give the images either as texture and normal_map or inside "
                             "materials, not both")
        _, materials = textured.as_textured_mesh((mesh, materials))
    else:
        materials = [textured.Material("material")]
        if texture is not None:
            materials[0].texture = texture
        if normal_map is not None:
            materials[0].normal_map = normal_map
    _report(progress, 0.05, "reading images")
    # every image checked and stored as uint8/uint16; a new Material, so the caller's is kept
    materials = [textured.Material(
        m.name, m.base_color,
        None if m.texture is None else _file_image(m.texture, f"{m.name} texture"),
        None if m.normal_map is None else _file_image(m.normal_map, f"{m.name} normal map"),
        m.normal_scale, m.method, m.wrap) for m in materials]
    if any(m.normal_map is not None for m in materials) and path.suffix.lower() != ".obj":
        surface = Surface(mesh)
        if surface.point_array("tangents") is None or surface.named_array(HANDEDNESS) is None:
            _report(progress, 0.1, "computing tangents")
            mesh = tangents(mesh, tcoords=tcoords)
    surface = Surface(mesh)
    ids = surface.cell_values(MATERIAL_IDS)
    if ids is not None:
        ids = np.asarray(ids)
        if ids.ndim != 1 or ids.dtype.kind not in "iu" or ids.min() < 0 \
                or ids.max() >= len(materials):
            raise ValueError(f"the {MATERIAL_IDS!r} cell array must hold integers 0.."
                             f"{len(materials) - 1}, one per cell, to index the "
                             f"{len(materials)} material(s)")
    elif len(materials) > 1:
        raise ValueError(f"{len(materials)} materials need a {MATERIAL_IDS!r} cell array "
                         "saying which cell uses which")
    if scalars is not None:
        uv = _scalar_coordinates(surface, scalars, clim)
    elif surface.point_array("tcoords") is not None or tcoords is not None:
        uv = surface.texture_coordinates(tcoords)
    else:
        uv = None
        if any(m.texture is not None or m.normal_map is not None for m in materials):
            raise ValueError(f"images need texture coordinates: {NO_TCOORDS}")
    frames = None
    if path.suffix.lower() != ".obj" and surface.point_array("tangents") is not None \
            and surface.named_array(HANDEDNESS) is not None:
        frames = np.concatenate([surface.point_array("tangents")[:, :3],
                                 surface.named_array(HANDEDNESS).reshape(-1, 1)], axis=1)
    triangles = surface.triangles if uv is None else _mikktspace_triangles(surface, uv)
    _report(progress, 0.3, "writing")
    geometry = textured.Geometry(surface.points, triangles, surface.point_array("normals"), uv,
                                 frames, ids)
    return textured.write(path, geometry, materials)


# ---------------------------------------------------------------------------
# Baking into textures (see pvtexmap.bake): mesh in, images out
# ---------------------------------------------------------------------------


def _bake_frames(surface, uv, *, tangent, progress):
    """The low mesh of a bake: its points, uv, triangles, normals and (for ``tangent``)
    the MikkTSpace frames: the mesh's ``"Tangents"`` and ``"Tangent Handedness"``
    when it has both, else those :func:`tangents` computes (whose split points get
    copies of the points, uv and normals)."""
    triangles = _mikktspace_triangles(surface, uv)
    normals = surface.point_array("normals")
    given_t, given_w = surface.point_array("tangents"), surface.named_array(HANDEDNESS)
    if not tangent or (given_t is not None and given_w is not None):
        if normals is None and tangent:
            raise ValueError("mesh has no point normals; call mesh.texmap.tangents() (it "
                             "writes them) first")
        normals = _surface_normals(surface, triangles)
        return uv, MeshArrays(surface.points, triangles, normals,
                              given_t[:, :3] if tangent else None, given_w if tangent else None)
    computed = _frames(surface, uv, split=True, progress=progress)
    frames, source = computed.frames, computed.frames.source
    return extend_rows(uv, source), MeshArrays(
        extend_rows(surface.points, source), frames.triangles,
        extend_rows(computed.normals, source), frames.tangents, frames.handedness)


def _surface_normals(surface, triangles=None):
    """The surface's point normals, or (without any) the seam-aware smooth ones that
    :func:`normals` writes, on ``triangles`` (the surface's by default)."""
    normals = surface.point_array("normals")
    if normals is not None:
        return normals
    return _seam_normals(surface, surface.triangles if triangles is None else triangles)


def _require_memory(check_memory, what, size, texel_bytes, *meshes):
    """Refuse (unless ``check_memory`` is False) a bake of ``size`` whose estimated peak,
    ``texel_bytes`` per texel and :data:`pvtexmap.bake.TRIANGLE_BYTES` per triangle of
    ``meshes`` (Surfaces and PointClouds, whose points count), exceeds the memory
    available."""
    if not as_flag(check_memory, "check_memory"):
        return
    width, height = as_size(size)
    triangles = sum(getattr(mesh, "triangles", mesh.points).shape[0] for mesh in meshes)
    _bake.require_memory(_bake.bake_memory((width, height), texel_bytes, triangles=triangles),
                         f"a {width} x {height} {what}")


def _warn_missed(mask, max_distance, what):
    count = missed(mask)
    if count:
        warnings.warn(
            f"{count} texel(s) found no {what} within max_distance={max_distance:g} and hold "
            "the fallback (their mask has TEXEL_MISSED); raise max_distance or check that "
            "the meshes overlap", BakeWarning, stacklevel=3)


def bake_normal_map(mesh, *, high, size=1024, dtype="uint8", space="tangent", max_distance=None,
                    padding=4, convention="opengl", check_memory=True, progress=None):
    """A normal map of ``high`` on this mesh's texture coordinates (see
    :func:`pvtexmap.bake.bake_normals`), encoded by
    :func:`pvtexmap.normalmap.encode_normal_map` (float32: the unit vectors
    themselves). ``max_distance`` defaults to 5% of ``high``'s bounding-box
    diagonal. Texels whose ray misses ``high`` hold the flat normal and are
    counted in a :class:`pvtexmap.bake.BakeWarning`. A bake whose estimated peak
    memory (:func:`pvtexmap.bake.bake_memory`) exceeds the memory available is
    refused with a ValueError unless ``check_memory`` is False. Returns a
    :class:`pvtexmap.bake.BakedImage`."""
    dtype = as_dtype(dtype, BAKE_DTYPES)
    space = as_choice(space, "space", SPACES)
    convention = as_choice(convention, "convention", CONVENTIONS)
    surface = Surface(mesh)
    uv = surface.texture_coordinates()
    high_surface = Surface(high)
    _require_memory(check_memory, "normal map", size, _bake.FLOAT_NORMAL_MAP_TEXEL_BYTES
                    if dtype == np.float32 else _bake.NORMAL_MAP_TEXEL_BYTES, surface,
                    high_surface)
    if max_distance is None:
        max_distance = default_max_distance(high_surface.points)
    uv, low = _bake_frames(surface, uv, tangent=space == "tangent", progress=None if progress
                           is None else lambda fraction, stage: progress(0.1 * fraction, stage))
    _report(progress, 0.1, "rasterizing")
    raster = rasterize_uv(uv, low.triangles, size, padding=padding)
    _report(progress, 0.2, "casting rays")
    high_arrays = MeshArrays(high_surface.points, high_surface.triangles,
                             _surface_normals(high_surface))
    baked = bake_normals(raster, low, high_arrays, space=space, max_distance=max_distance)
    _warn_missed(baked.mask, max_distance, "surface of the high mesh")
    _report(progress, 0.9, "encoding")
    if dtype == np.float32:  # the vectors themselves, green flipped for DirectX
        image = baked.normals
        if convention == "directx":
            np.negative(image[..., 1], out=image[..., 1])
    else:
        image = encode_normal_map(baked.normals, dtype=dtype, convention=convention)
    return BakedImage(image, baked.mask)


def _array_kind(reader, name, what):
    """("point" or "cell", values) of the array ``name`` of a Surface or PointCloud."""
    if not isinstance(name, str):
        raise TypeError(f"array names must be strings, got {name!r}")
    values = reader.named_array(name)
    kind = "point"
    if values is None and isinstance(reader, Surface):
        values, kind = reader.cell_values(name), "cell"
    if values is None:
        points, cells = array_names(reader.mesh)
        raise ValueError(f"the {what} has no array {name!r}; its point arrays are {points}, "
                         f"its cell arrays {cells}")
    if values.dtype.kind not in "fiub":
        raise TypeError(f"array {name!r} holds {values.dtype} values; only numeric arrays bake")
    if values.dtype.kind == "f" and not np.isfinite(values).all():
        raise ValueError(f"array {name!r} has NaN or infinite values; fill them first")
    return kind, values


def _image_of(values, dtype, shape):
    """Baked float64 values as the image of an array of ``dtype``: float32 for float
    arrays, rounded and clamped for integers (uint8 colours stay uint8)."""
    if dtype.kind == "f":
        out = values.astype(np.float32)
    else:
        dtype = np.dtype(np.uint8) if dtype.kind == "b" else dtype
        info = np.iinfo(dtype)
        out = np.clip(np.rint(values), info.min, info.max).astype(dtype)
    return out.reshape(shape + (() if out.shape[-1] == 1 else (out.shape[-1],)))


def _color_table(cmap):
    """A colour map as a (K, 3) or (K, 4) uint8 table: a matplotlib name or colormap
    (256 colours, as VTK's and PyVista's lookup tables take them), or a table of
    colours (uint8, or floats in [0, 1])."""
    if isinstance(cmap, (np.ndarray, list, tuple)):
        table = np.asarray(cmap)
        if table.ndim != 2 or table.shape[1] not in (3, 4) or table.shape[0] == 0:
            raise ValueError(f"cmap must be a colour table of shape (K, 3) or (K, 4), got "
                             f"{table.shape}, or a colour-map name such as 'viridis'")
        if table.dtype.kind == "f":
            if not np.isfinite(table).all():
                raise ValueError("cmap has NaN or infinite colours")
            table = np.rint(np.clip(table, 0.0, 1.0) * 255.0)
        elif table.dtype.kind not in "iu":
            raise TypeError(f"cmap must hold numbers, got dtype {table.dtype}")
        return np.ascontiguousarray(np.clip(table, 0, 255), dtype=np.uint8)
    try:
        from matplotlib import colormaps
    except ImportError:  # pragma: no cover - matplotlib comes with pyvista
        raise ValueError("colour-map names need matplotlib; pass a (K, 3) table of colours "
                         "instead") from None
    try:
        colormap = cmap if callable(cmap) else colormaps[cmap]
    except KeyError:
        raise ValueError(f"unknown colour map {cmap!r}; use a matplotlib name such as "
                         "'viridis'") from None
    return np.rint(np.asarray(colormap(np.linspace(0.0, 1.0, 256)))[:, :3] * 255).astype(np.uint8)


def _source_values(surface, raster, reader, arrays, max_distance):
    """Per texel, the values of ``arrays`` (name: (kind, values) of ``reader``, the
    source) at the source's nearest surface point (a point cloud: nearest point); the
    mask gets TEXEL_MISSED past ``max_distance``."""
    inside = raster.triangle.ravel() >= 0
    positions = texel_values(raster, surface.triangles, surface.points).reshape(-1, 3)[inside]
    if isinstance(reader, Surface):
        triangles = reader.triangles
    else:
        triangles = np.repeat(np.arange(reader.points.shape[0])[:, None], 3, axis=1)
    hits = closest_points(reader.points, triangles, positions, max_distance=max_distance)
    found = hits.triangle >= 0
    mask = raster.mask.copy()
    mask.reshape(-1)[np.flatnonzero(inside)[~found]] |= TEXEL_MISSED
    results = {}
    for name, (kind, values) in arrays.items():
        rows = values.reshape(values.shape[0], -1).astype(np.float64)
        per_texel = np.zeros((hits.triangle.size, rows.shape[1]))
        tri = hits.triangle[found]
        if kind == "cell" or not isinstance(reader, Surface):
            per_texel[found] = rows[tri]
        else:
            corners = triangles[tri]
            weights = hits.barycentric[found]
            per_texel[found] = sum(weights[:, k, None] * rows[corners[:, k]] for k in range(3))
        full = np.zeros((raster.triangle.size, rows.shape[1]))
        full[inside] = per_texel
        results[name] = (full, values)
    return results, mask


def bake(mesh, *, source=None, arrays=None, size=1024, padding=4, max_distance=None, cmap=None,
         clim=None, check_memory=True, progress=None):
    """Arrays baked into textures on this mesh's texture coordinates.

    Point arrays are interpolated at each texel (:func:`pvtexmap.bake.texel_values`),
    cell arrays are constant per triangle. With ``source`` (another PolyData:
    a surface, or a point cloud without polygons) the values come from its
    nearest surface point (:func:`pvtexmap.bake.closest_points`; a point cloud
    gives its nearest point's), within ``max_distance`` if given. ``arrays``
    defaults to the active scalars. With ``cmap`` a scalar bakes to RGB uint8
    through the colour map (:func:`pvtexmap.bake.colorize`) over ``clim``
    (default: the array's range). A bake whose estimated peak memory
    (:func:`pvtexmap.bake.bake_memory`) exceeds the memory available is refused
    with a ValueError unless ``check_memory`` is False. Returns a
    :class:`pvtexmap.bake.BakedArrays`.
    """
    surface = Surface(mesh)
    uv = surface.texture_coordinates()
    what = "mesh" if source is None else "source"
    if arrays is None:
        name = active_scalars_name(mesh if source is None else source)
        if name is None:
            raise ValueError(f"the {what} has no active scalars; name the arrays to bake "
                             "with arrays=[...]")
        arrays = [name]
    elif isinstance(arrays, str):
        arrays = [arrays]
    arrays = list(arrays)
    if not arrays:
        raise ValueError("arrays is empty; name at least one array to bake")
    if source is None and max_distance is not None:
        raise ValueError("max_distance limits the search on a source; give source= too")
    if max_distance is not None:
        max_distance = as_distance(max_distance, "max_distance")
    table = None if cmap is None else _color_table(cmap)
    reader = surface
    if source is not None:
        reader = Surface(source) if has_polygons(source) else PointCloud(source)
    values_of = {name: _array_kind(reader, name, what) for name in arrays}
    components = sum(int(np.prod(values.shape[1:])) for _, values in values_of.values())
    texel_bytes = (_bake.ARRAYS_TEXEL_BYTES + _bake.COMPONENT_TEXEL_BYTES * components
                   + (0 if source is None else _bake.SOURCE_TEXEL_BYTES))
    _require_memory(check_memory, "bake", size, texel_bytes, surface,
                    *(() if source is None else (reader,)))
    _report(progress, 0.1, "rasterizing")
    raster = rasterize_uv(uv, surface.triangles, size, padding=padding)
    shape = raster.triangle.shape
    _report(progress, 0.3, "looking up values")
    if source is None:
        mask, results = raster.mask, {}
        for name, (kind, values) in values_of.items():
            rows = values.reshape(values.shape[0], -1)
            if kind == "point":
                baked = texel_values(raster, surface.triangles, rows).reshape(-1, rows.shape[1])
            else:
                baked = np.zeros((raster.triangle.size, rows.shape[1]))
                inside = raster.triangle.ravel() >= 0
                baked[inside] = rows[raster.triangle.ravel()[inside]]
            results[name] = (baked, values)
    else:
        results, mask = _source_values(surface, raster, reader, values_of, max_distance)
        _warn_missed(mask, max_distance or np.inf, "source point")
    _report(progress, 0.8, "writing images")
    images = {}
    for name, (baked, values) in results.items():
        if table is None:
            images[name] = _image_of(baked, values.dtype, shape)
            continue
        if baked.shape[1] != 1:
            raise ValueError(f"cmap colours a scalar array, but {name!r} has {baked.shape[1]} "
                             "components; bake it without cmap")
        limits = (float(values.min()), float(values.max())) if clim is None else clim
        try:
            lo, hi = (float(c) for c in limits)
        except (TypeError, ValueError):
            raise ValueError(f"clim must be two numbers (low, high), got {clim!r}") from None
        rgb = colorize(baked[:, 0], table, clim=(lo, hi))
        rgb[~(mask.ravel() > 0) | ((mask.ravel() & TEXEL_MISSED) > 0)] = 0
        images[name] = rgb.reshape(shape + (3,))
    return BakedArrays(images, mask)


def transfer_texture(mesh, *, source, texture, size=1024, padding=4, method="bilinear",
                     wrap="repeat", check_memory=True, progress=None):
    """The image a texture on ``source``'s texture coordinates makes on this mesh's.

    For each texel of this mesh, its surface point is looked up on ``source``
    (the closest point: the two are meant to be the same surface, unwrapped
    differently, as after ``atlas()``), the source's texture coordinates there
    are interpolated and the texture is sampled with the project's sampler
    (:func:`pvtexmap.sample_texture`). The result keeps the texture's dtype and
    channels. A bake whose estimated peak memory (:func:`pvtexmap.bake.bake_memory`)
    exceeds the memory available is refused with a ValueError unless
    ``check_memory`` is False. Returns a :class:`pvtexmap.bake.BakedImage`.
    """
    surface = Surface(mesh)
    uv = surface.texture_coordinates()
    source_surface = Surface(source)
    try:
        source_uv = source_surface.texture_coordinates()
    except ValueError as error:
        raise ValueError(f"source: {error}") from None
    _require_memory(check_memory, "texture transfer", size, _bake.TRANSFER_TEXEL_BYTES,
                    surface, source_surface)
    _report(progress, 0.05, "reading texture")
    pixels = as_image(read_image(texture, name="texture"), "texture")
    _report(progress, 0.1, "rasterizing")
    raster = rasterize_uv(uv, surface.triangles, size, padding=padding)
    inside = raster.triangle.ravel() >= 0
    positions = texel_values(raster, surface.triangles, surface.points).reshape(-1, 3)[inside]
    _report(progress, 0.3, "finding the source's points")
    hits = closest_points(source_surface.points, source_surface.triangles, positions)
    corners = source_surface.triangles[hits.triangle]
    lookup = sum(hits.barycentric[:, k, None] * source_uv[corners[:, k]].astype(np.float64)
                 for k in range(3))
    _report(progress, 0.7, "sampling")
    colours = to_image_dtype(filter_pixels(pixels, lookup, method=method, wrap=wrap), pixels.dtype)
    image = np.zeros((raster.triangle.size, pixels.shape[2]), pixels.dtype)
    image[inside] = colours
    return BakedImage(image.reshape(raster.triangle.shape + (pixels.shape[2],)), raster.mask)


# ---------------------------------------------------------------------------
# Photos from calibrated cameras (see pvtexmap.camera)
# ---------------------------------------------------------------------------


def _camera(camera, image_size=None):
    """A :class:`pvtexmap.camera.Camera` from what the front ends take: a Camera, a
    camera file (.json/.yaml), OpenCV's ``(K, R, t[, distortion])`` or a mapping of
    them, a VTK/PyVista camera, or a plotter (its camera and window size)."""
    import os

    from .camera import as_camera, render_camera
    from .camerafile import read_camera

    if image_size is not None:
        image_size = as_size(image_size, "image_size")
    if isinstance(camera, (str, os.PathLike)):
        return read_camera(camera, image_size=image_size)
    if isinstance(camera, dict):
        unknown = set(camera) - {"K", "R", "t", "distortion", "image_size"}
        if unknown:
            raise ValueError(f"a camera mapping has K, R, t and optionally distortion and "
                             f"image_size, not {sorted(unknown)}")
        given = dict(camera)
        size = given.pop("image_size", None)
        if size is not None and image_size is not None and tuple(size) != tuple(image_size):
            raise ValueError(f"the camera says image_size {tuple(size)}, not {image_size}")
        size = size if size is not None else image_size
        if size is None or not {"K", "R", "t"} <= set(given):
            raise ValueError("a camera mapping needs K, R, t and image_size (here or as "
                             "image_size=)")
        return as_camera(given["K"], given["R"], given["t"], image_size=size,
                         distortion=given.get("distortion"))
    if isinstance(camera, (tuple, list)) and len(camera) in (3, 4):
        if image_size is None:
            raise ValueError("a camera given as (K, R, t) needs image_size=(W, H)")
        return as_camera(*camera[:3], image_size=image_size,
                         distortion=camera[3] if len(camera) == 4 else None)
    try:  # a Camera, a plotter or a VTK/PyVista camera (image_size is checked above)
        return render_camera(camera, image_size)
    except TypeError:
        raise TypeError("camera must be a pyvista.Camera (with image_size), a plotter, "
                        "(K, R, t[, distortion]) as OpenCV gives them, a mapping of those, a "
                        f"camera file or a pvtexmap.camera.Camera, got "
                        f"{type(camera).__name__}") from None


def project(mesh, *, camera, image_size=None, name=TCOORDS, occlusion=True, progress=None):
    """Texture coordinates from a calibrated camera (see :func:`pvtexmap.camera.visibility`).

    Each point gets the texture coordinates of the pixel it lands on (the centre of
    that texel: ``u = (x + 0.5) / W``, ``v = 1 - (y + 0.5) / H``, so the photo
    itself is the texture), written as the active texture coordinates ``name``,
    and the uint8 point array ``"Visible"``: 1 where the point lies in front of
    the camera, inside the image, faces the camera (its normal; smooth normals
    when the mesh has none) and, with ``occlusion``, is hidden by no other part
    of the mesh (a ray from it to the camera's centre). Coordinates where
    ``"Visible"`` is 0 point at pixels that show something else, or at none.
    """
    from .camera import pixels_to_uv, visibility

    occlusion = as_flag(occlusion, "occlusion")
    camera = _camera(camera, image_size)
    surface = Surface(mesh)
    _report(progress, 0.1, "projecting")
    occluders = MeshArrays(surface.points, surface.triangles, None) if occlusion else None
    seen = visibility(surface.points, _surface_normals(surface), camera, occluders=occluders)
    _report(progress, 0.9, "writing")
    uv = pixels_to_uv(seen.pixels, camera.image_size)
    return surface.output(arrays=[_tcoords(uv, name),
                                  (VISIBLE, seen.visible.astype(np.uint8), None)])


def _view(view):
    """One (image, Camera) of bake_views: the camera's image size is the photo's."""
    try:
        image, camera = view
    except (TypeError, ValueError):
        raise TypeError("each view must be an (image, camera) pair") from None
    pixels = as_image(read_image(image, name="a view's image"), "a view's image")
    return pixels, _camera(camera, (pixels.shape[1], pixels.shape[0]))


def bake_views(mesh, *, views, size=2048, padding=4, blend="angle", occlusion=True,
               check_memory=True, progress=None):
    """Photos from calibrated cameras baked into a texture for this mesh's UVs (see
    :func:`pvtexmap.camera.bake_views`). ``views`` are ``(image, camera)`` pairs,
    each camera as :func:`project` takes it (its image size is the photo's).
    The result keeps the first photo's dtype; texels no view sees are black
    and counted in a :class:`pvtexmap.bake.BakeWarning`. A bake whose estimated peak
    memory (:func:`pvtexmap.bake.bake_memory`) exceeds the memory available is
    refused with a ValueError unless ``check_memory`` is False. Returns a
    :class:`pvtexmap.bake.BakedImage`."""
    from .camera import bake_views as bake_camera_views

    if isinstance(views, (str, bytes)) or not hasattr(views, "__len__"):
        raise TypeError("views must be a list of (image, camera) pairs")
    surface = Surface(mesh)
    uv = surface.texture_coordinates()
    _require_memory(check_memory, "bake of views", size,
                    _bake.VIEWS_TEXEL_BYTES + _bake.VIEW_TEXEL_BYTES * len(views), surface)
    _report(progress, 0.05, "reading views")
    views = [_view(view) for view in views]
    _report(progress, 0.1, "rasterizing")
    raster = rasterize_uv(uv, surface.triangles, size, padding=padding)
    _report(progress, 0.2, "looking through the cameras")
    colours, mask = bake_camera_views(
        raster, MeshArrays(surface.points, surface.triangles, _surface_normals(surface)),
        views, blend=blend, occlusion=as_flag(occlusion, "occlusion"))
    count = missed(mask)
    if count:
        warnings.warn(f"{count} texel(s) are seen by no view and stay black (their mask has "
                      "TEXEL_MISSED); add views that see them", BakeWarning, stacklevel=2)
    image = to_image_dtype(colours.reshape(-1, colours.shape[2]), views[0][0].dtype)
    return BakedImage(image.reshape(colours.shape), mask)
