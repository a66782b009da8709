"""Automatic UV atlases (xatlas's, or pvtexmap's own), and charts packed anew.

Three parts. :func:`atlas_charts` is xatlas's atlas with no mirrored chart
(below). :func:`pack_charts` packs charts anew (a mesh's own UV islands,
:func:`uv_islands`, or those of several meshes: :func:`pvtexmap.atlas_many`)
at one texel density with a compiled packer: largest chart first, each at the
lowest free row (then column) of the texel grid, turned by the quarter turn
that puts it lowest, moved by whole texels, so the texels a chart covers (every
texel one of its triangles meets) stay ``padding`` texels clear of every other
chart's; the largest density that fits is searched for, and with ``udim`` the
charts go on as many UDIM tiles as they need. The grid is rows of 64-bit words
of free texels with, for every power of two, the texels where that many free
ones start, so where a span of a chart fits is two word reads for 64 positions
at a time; each chart placed marks its texels grown by ``padding`` taken, so a
chart's own texels are all that is tested. The search packs on a strip as wide
as the image that grows taller where the charts need it: each packing tells how
many rows they take, fitting or not, and the next density is the one that fills
the height (most end after one to three packings). :func:`own_atlas` is pvtexmap's
own atlas: charts grown on the normals (:func:`segment_charts`), flattened in
parallel by :mod:`pvtexmap.flatten`, cut in two wherever one folds, cannot be
flattened or overlaps itself, and packed by the same packer, so no triangle of
it is flipped or overlaps another.

xatlas's atlas
--------------

xatlas's packer "rotates" a chart by swapping u and v, which mirrors it: its
tangent frames flip, and a shader that ignores the handedness renders it
wrong. :func:`atlas_charts` flips every chart that comes out mirrored within
its own bounding box (about either middle, whichever stays clear of the
neighbours), so the packing is kept; a chart that fits neither way is moved,
turned by quarter turns, into free space of the atlas (a compiled kernel
searches the texel grid xatlas packed on), and only when none is left does
the atlas grow.

xatlas works in float32 with fixed tolerances (a triangle of area below
``FLT_EPSILON`` or an edge shorter than ``1.2e-7`` has no area for it), so a
mesh is centred on its bounding box and scaled by a power of two that brings
its median edge length to [1, 2) before xatlas sees it: coordinates of 1e9 or
1e-9 units neither overflow nor vanish, and the mesh scaled by any power of two
gets exactly the same atlas (such a scale is exact in float32; other scales
round the coordinates differently, so the charts may differ a little). The options
measured in surface units (``texels_per_unit``, ``max_chart_area``,
``max_boundary_length``) are scaled with it.

The triangles xatlas leaves out (no area at that scale: zero-area triangles,
slivers, repeated point ids) are collapsed onto a point of a neighbouring
chart: all three corners get the texture coordinates one of their points has
in a chart triangle it shares, found through other left-out triangles where
need be (else the first chart corner of the mesh), and its chart. They cover no
texels and overlap nothing; an :class:`AtlasWarning` counts them. Another
counts the triangles of xatlas's charts that overlap others on the atlas's
texels (see :func:`pvtexmap.quality.uv_overlaps`).
"""

from __future__ import annotations

import io
import os
import warnings
from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import as_count, as_distance, as_flag, as_points, as_size, as_triangles, as_uv
from .flatten import flatten_charts
from .names import ATLAS_CHART_OPTIONS, ATLAS_PACK_OPTIONS, MAX_UDIM_TILES, UDIM_COLUMNS
from .quality import uv_overlaps
from .seams import extend_rows, merge_points
from .topology import components, split_non_manifold

# what an option's type is called in a message ("must be an int")
_KINDS = {"int": "an int", "float": "a number", "bool": "true or false"}
# The options in surface units, with the power of the length each is measured in:
# they follow the scale the mesh is unwrapped at (see the module notes)
_LENGTH_OPTIONS = {"texels_per_unit": -1, "max_boundary_length": 1, "max_chart_area": 2}
# The largest atlas side, in texels, an option may ask for: xatlas allocates its
# bitmaps unchecked (a resolution of 1e6 would ask for 125 GB)
MAX_ATLAS_SIDE = 16384
# xatlas's "no atlas, no chart" for a vertex of a triangle it left out
_UNASSIGNED = np.iinfo(np.uint32).max


class AtlasWarning(UserWarning):
    """Triangles of an atlas the caller should know about: left out by xatlas, or
    overlapping others in texture space."""


def parse_atlas_options(items):
    """xatlas options from ``NAME=VALUE`` texts (the command line's ``-o``, ParaView's ``Options``).

    A value reads as an int, a float or ``true``/``false`` where it is one,
    else it stays text; :func:`atlas_charts` checks the names and types.

    Examples
    --------
    >>> from pvtexmap.atlas import parse_atlas_options
    >>> parse_atlas_options(["padding=2", "max_cost=0.5", "rotate_charts=false"])
    {'padding': 2, 'max_cost': 0.5, 'rotate_charts': False}
    """
    options = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"atlas option {item!r} must look like NAME=VALUE")
        options[key] = _literal(value)
    return options


def _literal(text):
    """'2' -> 2, '0.5' -> 0.5, 'true' -> True, anything else stays text."""
    lowered = text.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


class Atlas(NamedTuple):
    """A UV atlas (the result of :func:`atlas_charts`).

    Attributes
    ----------
    uv : (M, 3, 2) float64
        Texture coordinates of every triangle corner, in [0, 1].
    charts : (M,) int32
        The chart of every triangle (0, 1, ...).
    size : (int, int)
        The texture width and height, in texels, the charts were packed for
        (xatlas's atlas, or the largest when it made several): on a texture
        of that shape texels are square and the charts keep xatlas's low
        distortion; the unit square stretches them by its aspect ratio.
    """

    uv: np.ndarray
    charts: np.ndarray
    size: tuple


def _options(options, scale=1.0):
    """xatlas's chart and pack options with the given values set, those in surface units
    for a mesh scaled by ``scale``."""
    import xatlas

    unknown = sorted(set(options) - set(ATLAS_CHART_OPTIONS) - set(ATLAS_PACK_OPTIONS))
    if unknown:
        raise ValueError(
            f"unknown atlas option(s) {', '.join(unknown)}; chart options are "
            f"{', '.join(ATLAS_CHART_OPTIONS)}; pack options are {', '.join(ATLAS_PACK_OPTIONS)}"
        )
    chart, pack = xatlas.ChartOptions(), xatlas.PackOptions()
    for key, value in options.items():
        target = chart if key in ATLAS_CHART_OPTIONS else pack
        try:
            setattr(target, key, value)
        except TypeError:
            kind = type(getattr(target, key)).__name__
            raise TypeError(f"atlas option {key} must be {_KINDS.get(kind, kind)}, "
                            f"got {value!r}") from None
        if isinstance(value, (int, float)) and not isinstance(value, bool) and \
                not 0 <= value < np.inf:
            raise ValueError(f"atlas option {key} must be a finite number, not negative, "
                             f"got {value!r}")
        if key in _LENGTH_OPTIONS:
            setattr(target, key, value * scale ** _LENGTH_OPTIONS[key])
    if pack.resolution > MAX_ATLAS_SIDE:
        raise ValueError(f"atlas option resolution={pack.resolution} is more than "
                         f"{MAX_ATLAS_SIDE} texels a side; ask for a smaller atlas")
    return chart, pack


def _normalized(points, triangles):
    """The points centred on their bounding box and scaled by a power of two that brings
    the median edge length to [1, 2) (see the module notes), as float32, and the scale."""
    corners = points[triangles].astype(np.float64)
    edges = np.linalg.norm(corners - corners[:, [1, 2, 0]], axis=2)
    edges = edges[edges > 0]
    if edges.size == 0:
        raise ValueError("every triangle of the mesh has zero area (all its corners "
                         "coincide); there is no surface to unwrap")
    scale = 2.0 ** -np.floor(np.log2(np.median(edges)))
    low, high = points.min(axis=0), points.max(axis=0)
    centred = (points - (0.5 * low + 0.5 * high)) * scale
    return np.ascontiguousarray(centred, dtype=np.float32), scale


def _collapse(corner_uv, charts, triangles, left_out):
    """Give the triangles xatlas left out the texture coordinates and chart of a point
    of a neighbouring chart (see the module notes); corner_uv and charts change in place."""
    n_points = int(triangles.max()) + 1
    source = np.full(n_points, -1, np.int64)  # a charted corner (row * 3 + k) of each point
    todo = left_out.copy()

    def take(rows):
        corners = (rows[:, None] * 3 + np.arange(3)).ravel()
        ids = triangles.ravel()[corners]
        fresh = source[ids] < 0
        ids, at = np.unique(ids[fresh], return_index=True)
        source[ids] = corners[fresh][at]

    take(np.flatnonzero(~left_out))
    while todo.any():
        rows = np.flatnonzero(todo)
        found = source[triangles[rows]]  # (R, 3)
        has = found >= 0
        rows, found = rows[has.any(axis=1)], found[has.any(axis=1)]
        if rows.size == 0:  # no chart reaches them: onto the mesh's first chart corner
            rows = np.flatnonzero(todo)
            found = np.full((rows.size, 1), source[source >= 0].min())
        first = found[np.arange(rows.size), np.argmax(found >= 0, axis=1)]
        corner_uv[rows] = corner_uv.reshape(-1, 2)[first][:, None, :]
        charts[rows] = charts[first // 3]
        todo[rows] = False
        take(rows)


def _unmirror(corner_uv, charts, atlases, width, height, gap):
    """Flip (or move) the mirrored charts of every atlas; corner_uv is changed in place.
    Returns the atlas size, the largest when one had to grow."""
    u, v = corner_uv[..., 0], corner_uv[..., 1]
    signed = (u[:, 1] - u[:, 0]) * (v[:, 2] - v[:, 0]) - (v[:, 1] - v[:, 0]) * (u[:, 2] - u[:, 0])
    n_charts = int(charts.max()) + 1
    mirrored = np.bincount(charts, weights=signed, minlength=n_charts) < 0
    size = (width, height)
    for index in np.unique(atlases):
        in_atlas = atlases == index
        if not mirrored[np.unique(charts[in_atlas])].any():
            continue
        order = np.flatnonzero(in_atlas)
        order = order[np.argsort(charts[order], kind="stable")]
        starts = np.searchsorted(charts[order], np.arange(n_charts + 1))
        texels = corner_uv * (width, height)
        new_width, new_height = _kernels.unmirror_charts(texels, order, starts, mirrored,
                                                         width, height, gap)
        corner_uv[order] = texels[order] / (new_width, new_height)
        size = max(size, (new_width, new_height), key=lambda wh: wh[0] * wh[1])
    return size


def atlas_charts(points, triangles, *, unmirror=True, repair=False, **options):
    """An automatic xatlas atlas: texture coordinates per corner and the chart of each triangle.

    xatlas cuts the surface into charts of low distortion and packs them into
    the unit square. It runs in a forked child process where the system has
    fork (not in an MPI rank): xatlas holds Python's lock while it works, so a
    progress bar's clock would stand still in this process, and a crash of
    xatlas becomes a ValueError here.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    unmirror : bool, default: True
        Flip every chart the packer mirrored (see the module notes); with
        ``False`` the layout is xatlas's own.
    repair : bool, default: False
        Cut the mesh at its non-manifold edges and give each fan of a
        non-manifold point its own point before unwrapping
        (:func:`pvtexmap.topology.split_non_manifold`), so xatlas sees a
        manifold surface. The triangles and their order stay the same.
    **options
        xatlas chart options (``max_chart_area``, ``max_cost``,
        ``normal_deviation_weight``, ...) and pack options (``padding``,
        ``resolution``, ``texels_per_unit``, ``rotate_charts``, ...), passed
        through by name.

    Returns
    -------
    Atlas

    Warns
    -----
    AtlasWarning
        With the number of triangles xatlas left out (collapsed onto a
        neighbouring chart, see the module notes), and with the number of
        triangles that overlap others on the atlas's texels.

    Raises
    ------
    ValueError
        When no triangle has an area to unwrap, or an option asks for an atlas
        of more than ``MAX_ATLAS_SIDE`` (16384) texels a side.

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap import atlas_charts, uv_distortion
    >>> sphere = pv.Sphere(theta_resolution=24, phi_resolution=24)
    >>> atlas = atlas_charts(sphere.points, sphere.regular_faces)
    >>> atlas.uv.shape, int(atlas.charts.max()) + 1 > 1
    ((1056, 3, 2), True)
    >>> d = uv_distortion(sphere.points, sphere.regular_faces, atlas.uv, size=atlas.size)
    >>> bool(d.mirrored.any()), bool(np.median(d.angle) < 1.05)
    (False, True)
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    unmirror, repair = as_flag(unmirror, "unmirror"), as_flag(repair, "repair")
    _options(options)  # names and types first, before any work
    if triangles.shape[0] == 0:
        raise ValueError("atlas_uv needs at least one triangle")
    if repair:
        split = split_non_manifold(triangles, points.shape[0])
        points, triangles = extend_rows(points, split.source), split.triangles
    normalized, scale = _normalized(points, triangles)
    chart_options, pack_options = _options(options, scale)
    _check_texels(normalized, triangles, pack_options)
    indices, uvs, atlases, chart_of_vertex, (width, height) = _apart(
        _generate, normalized, np.ascontiguousarray(triangles, dtype=np.uint32), chart_options,
        pack_options)
    if indices.shape != triangles.shape:
        raise ValueError(f"xatlas returned {indices.shape[0]} triangles for "
                         f"{triangles.shape[0]}; remove zero-area faces first "
                         "(for example with mesh.clean())")
    left_out = (chart_of_vertex[indices] == _UNASSIGNED).any(axis=1)
    if left_out.all():
        raise ValueError("xatlas found no triangle with an area to unwrap (all are "
                         "slivers or repeat a point); repair the mesh first")
    corner_uv = uvs.astype(np.float64)[indices]
    charts = np.where(left_out, 0, chart_of_vertex[indices[:, 0]]).astype(np.int32)
    size = (int(width), int(height))
    if unmirror:
        # the packer keeps charts this many texels apart (padding, plus one for bilinear)
        gap = int(pack_options.padding) + int(bool(pack_options.bilinear))
        charted = np.flatnonzero(~left_out)  # the left-out ones have no chart to flip
        flipped = corner_uv[charted]
        size = _unmirror(flipped, charts[charted], atlases[indices[charted, 0]], *size, gap)
        corner_uv[charted] = flipped
    if left_out.any():
        _collapse(corner_uv, charts, triangles, left_out)
        warnings.warn(f"{int(left_out.sum())} triangle(s) have no area xatlas can unwrap "
                      "(zero-area triangles, slivers or repeated points): each is collapsed "
                      "onto a point of a neighbouring chart (no texels, no overlap)",
                      AtlasWarning, stacklevel=2)
    size = (int(size[0]), int(size[1]))
    overlapping = int(np.count_nonzero(uv_overlaps(corner_uv, size)))
    if overlapping:
        warnings.warn(f"{overlapping} triangle(s) of xatlas's charts overlap others on the "
                      "atlas's texels; the cell array \"UV Overlap\" of "
                      "mesh.texmap.distortion(size=...) marks them", AtlasWarning, stacklevel=2)
    return Atlas(corner_uv, charts, size)


def _generate(points, triangles, chart_options, pack_options):
    """xatlas's charts and packing of one mesh: its corner indices, uvs, the atlas and the
    chart of every vertex, and the atlas's (width, height)."""
    import xatlas

    atlas = xatlas.Atlas()
    atlas.add_mesh(points, triangles)
    atlas.generate(chart_options, pack_options)
    _, indices, uvs = atlas[0]
    return (indices, uvs, *atlas.get_mesh_vertex_assignment(0),
            np.array([atlas.width, atlas.height]))


# launchers of MPI jobs (Open MPI, MPICH, PMIx): a rank must not fork
_MPI_ENVIRONMENT = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK")


def _apart(function, *args):
    """``function(*args)`` (which returns arrays) in a forked child process.

    xatlas holds Python's lock for the whole of its work, so no other thread of
    this process (a progress bar's clock) runs meanwhile; in a child this one
    waits on a pipe, which lets them run, and a crash of xatlas is an error
    here, not the end of the process. Where there is no fork, or in an MPI rank
    (which must not fork), it runs here.
    """
    if not hasattr(os, "fork") or any(name in os.environ for name in _MPI_ENVIRONMENT):
        return function(*args)
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: the arrays down the pipe, then out without cleaning up
        code = 1
        try:
            os.close(read)
            arrays = io.BytesIO()
            for array in function(*args):
                np.save(arrays, np.asarray(array), allow_pickle=False)
            with os.fdopen(write, "wb") as pipe:
                pipe.write(arrays.getvalue())
            code = 0
        finally:
            os._exit(code)
    os.close(write)
    with os.fdopen(read, "rb") as pipe:
        data = pipe.read()  # waits with the lock released
    status = os.waitpid(pid, 0)[1]
    if not (os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0):
        how = (f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status)
               else f"exit status {os.WEXITSTATUS(status)}")
        raise ValueError(f"xatlas stopped without an atlas ({how}); repair the mesh "
                         "(repair=True, or mesh.clean()) or decimate it first")
    stream, arrays = io.BytesIO(data), []
    while stream.tell() < len(data):
        arrays.append(np.load(stream, allow_pickle=False))
    return arrays


def _check_texels(normalized, triangles, pack):
    """Refuse a ``texels_per_unit`` that would ask xatlas for an atlas larger than
    MAX_ATLAS_SIDE a side (its area, packed without gaps, is the charts' area)."""
    if pack.texels_per_unit <= 0:
        return  # xatlas chooses one that fits its resolution
    corners = normalized[triangles].astype(np.float64)
    area = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                         corners[:, 2] - corners[:, 0]), axis=1).sum()
    side = pack.texels_per_unit * np.sqrt(area)
    if side > MAX_ATLAS_SIDE:
        raise ValueError(f"texels_per_unit asks for an atlas of about {side:.3g} texels a "
                         f"side, more than {MAX_ATLAS_SIDE}; give a smaller texels_per_unit "
                         "(or a resolution)")


def atlas_uv(points, triangles, *, unmirror=True, repair=False, **options):
    """Texture coordinates per triangle corner from an automatic xatlas atlas.

    The ``uv`` of :func:`atlas_charts` (see there for the parameters): xatlas
    cuts the surface into charts of low distortion and packs them into the
    unit square; no chart is mirrored unless ``unmirror=False``.

    Returns
    -------
    (M, 3, 2) float64 array
        Texture coordinates of every corner, in [0, 1] (split them with
        :func:`split_seams`).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap import atlas_uv
    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> uv = atlas_uv(pts, np.array([[0, 1, 2], [0, 2, 3]]))
    >>> uv.shape, bool(uv.min() >= 0 and uv.max() <= 1)
    ((2, 3, 2), True)
    """
    return atlas_charts(points, triangles, unmirror=unmirror, repair=repair, **options).uv


# ---------------------------------------------------------------------------
# Packing charts anew: repack, atlas_many, UDIM tiles
# ---------------------------------------------------------------------------

# How close the texel density chosen to fill one image comes to the largest that fits
# (relative), for pack_charts; and for pvtexmap's own atlas, which trades a little
# coverage for fewer packings (each is most of its time: it packs its charts in one
# order, too)
_DENSITY_TOLERANCE = 2e-3
_ATLAS_TOLERANCE = 2e-2
# The share of the image the charts' surface area is first scaled to (about what the
# packer's layouts cover, so the first packing is near the end of the search), and the
# most packings tried after it to come within the tolerance
_FIRST_FILL = 0.68
_FILL_PACKS = 10
# How many image heights the one strip the density search packs on may grow to
_STRIP_ROWS = 2
# Up to how many charts the packer tries them in several orders
_FEW_CHARTS = 64


class Packing(NamedTuple):
    """Charts packed anew (the result of :func:`pack_charts`).

    Attributes
    ----------
    uv : (M, 3, 2) float64
        Texture coordinates of every triangle corner; each chart is its input
        moved, turned by a quarter turn or none, and scaled (never mirrored).
        On tile ``t`` (UDIM ``1001 + t``) u lies in ``[t % 10, t % 10 + 1)``
        and v in ``[t // 10, t // 10 + 1)``; without tiles, in [0, 1].
    charts : (M,) int32
        The chart of every triangle (0, 1, ...).
    tiles : (C,) int64
        The tile of every chart (0 without tiles; UDIM number ``1001 + tile``).
    size : (int, int)
        The width and height in texels of the image (of every tile) the
        charts were packed for.
    texel_density : float
        Texels per unit of surface length, the same on every chart.
    """

    uv: np.ndarray
    charts: np.ndarray
    tiles: np.ndarray
    size: tuple
    texel_density: float


def uv_islands(points, triangles, corner_uv):
    """The charts of a UV layout: triangles joined across the edges whose two ends have
    the same texture coordinates on both sides.

    Points with the same coordinates count as one, so a triangle soup (every
    triangle its own points) gets the same charts as the welded mesh. An edge of
    three or more triangles joins those that follow one another along it.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    corner_uv : (M, 3, 2) float array
        Texture coordinates of every triangle corner.

    Returns
    -------
    (M,) int32
        The chart of every triangle, numbered 0.. in the order of each chart's
        first triangle.

    Examples
    --------
    A unit square in two triangles, once with one set of texture coordinates
    and once cut along its diagonal:

    >>> import numpy as np
    >>> from pvtexmap.atlas import uv_islands
    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> tri = np.array([[0, 1, 2], [0, 2, 3]])
    >>> uv = pts[tri][..., :2]
    >>> uv_islands(pts, tri, uv).tolist()
    [0, 0]
    >>> uv[1] += 2.0
    >>> uv_islands(pts, tri, uv).tolist()
    [0, 1]
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    corner_uv = _corner_uv(corner_uv, triangles.shape[0])
    ids = merge_points(points).group[triangles]  # (M, 3) welded by position
    start, end = ids.ravel(), ids[:, [1, 2, 0]].ravel()
    uv_start = corner_uv.reshape(-1, 2)
    uv_end = corner_uv[:, [1, 2, 0]].reshape(-1, 2)
    # each half-edge from its lower point to its higher, with the uvs in that order
    swap = start > end
    low, high = np.where(swap, end, start), np.where(swap, start, end)
    uv_low = np.where(swap[:, None], uv_end, uv_start)
    uv_high = np.where(swap[:, None], uv_start, uv_end)
    order = np.lexsort((high, low))
    same_edge = (low[order][1:] == low[order][:-1]) & (high[order][1:] == high[order][:-1])
    same_uv = ((uv_low[order][1:] == uv_low[order][:-1]).all(axis=1) &
               (uv_high[order][1:] == uv_high[order][:-1]).all(axis=1))
    joined = np.flatnonzero(same_edge & same_uv & (low[order][1:] != high[order][1:]))
    labels, _ = components(triangles.shape[0], order[joined] // 3, order[joined + 1] // 3)
    return labels.astype(np.int32)


def _corner_uv(corner_uv, n_triangles):
    """(M, 3, 2) finite float64 corner texture coordinates, or a clear error."""
    corner_uv = np.asarray(corner_uv)
    if corner_uv.shape != (n_triangles, 3, 2):
        raise ValueError(f"corner_uv must have shape ({n_triangles}, 3, 2), got "
                         f"{corner_uv.shape}")
    return as_uv(corner_uv.reshape(-1, 2)).reshape(-1, 3, 2).astype(np.float64)


def _chart_scales(corner_points, corner_uv, charts, n_charts):
    """Per chart: the factor from its texture coordinates to surface lengths (the square
    root of its surface area over its UV area), and its surface area."""
    e1, e2 = corner_uv[:, 1] - corner_uv[:, 0], corner_uv[:, 2] - corner_uv[:, 0]
    uv_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    area = 0.5 * np.linalg.norm(np.cross(corner_points[:, 1] - corner_points[:, 0],
                                         corner_points[:, 2] - corner_points[:, 0]), axis=1)
    uv_total = np.bincount(charts, weights=uv_area, minlength=n_charts)
    total = np.bincount(charts, weights=area, minlength=n_charts)
    flat = (uv_total == 0) & (total > 0)
    if flat.any():
        raise ValueError(f"{int(flat.sum())} chart(s) have surface area but none in texture "
                         "space (their texture coordinates collapse them to a line or a "
                         "point), so no texel density can be given to them; unwrap the mesh "
                         "anew (mesh.texmap.atlas()) instead of repacking it")
    scale = np.sqrt(np.divide(total, uv_total, out=np.zeros(n_charts), where=uv_total > 0))
    return scale, total


def _pack(texels, order, starts, rank, width, height, gap, rotate, max_tiles):
    """The kernel's packing of charts given in texels, highest ``rank`` first: the packed
    corners, the tile of each chart and the rows they take on the last tile (with one
    tile, a strip that may grow to ``_STRIP_ROWS`` heights: more rows than ``height``
    tell how far they are from fitting), or None when they need more than ``max_tiles``
    tiles (or that strip)."""
    packed = np.ascontiguousarray(texels, dtype=np.float64).copy()
    tiles = np.empty(starts.size - 1, np.int64)
    rows = _kernels.pack_charts(packed, order, starts, rank, tiles, width, height, gap, rotate,
                                max_tiles, _STRIP_ROWS * height)
    return None if rows < 0 else (packed, tiles, rows)


def _ranks(surface, charts, n_charts, chart_area):
    """The orders the packer tries the charts in (a packing that starts with the largest
    areas leaves other gaps than one that starts with the longest): each chart's area,
    the longest side of its bounding box, the box's area."""
    corners = surface.reshape(-1, 2)
    of = np.repeat(charts, 3)
    low = np.full((n_charts, 2), np.inf)
    high = np.full((n_charts, 2), -np.inf)
    np.minimum.at(low, of, corners)
    np.maximum.at(high, of, corners)
    sides = np.where(np.isfinite(low), high - low, 0.0)
    return chart_area.astype(np.float64), sides.max(axis=1), sides.prod(axis=1)


def pack_charts(points, triangles, corner_uv, *, charts=None, size=1024, padding=2,
                texel_density=None, rotate=True, udim=False):
    """Charts packed anew into one image (or onto UDIM tiles) at one texel density.

    Each chart (a UV island: see :func:`uv_islands`) is scaled to the same
    texel density (texels per unit of surface length), turned by a quarter
    turn where that packs it lower (with ``rotate``), never mirrored, and moved
    by whole texels into free space, largest chart first, at the lowest free row
    (then column) it fits. The texels a chart covers (every texel its triangles
    meet) stay ``padding`` texels clear of every other chart's, so no two charts
    overlap on a texture of ``size``. Deterministic: the same input gives the
    same layout.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    corner_uv : (M, 3, 2) float array
        The texture coordinates of every corner, whose charts are kept.
    charts : (M,) int array, optional
        The chart of every triangle; by default the UV islands.
    size : int or (int, int), default: 1024
        Width and height of the image (of every tile) in texels.
    padding : int, default: 2
        Free texels between any two charts.
    texel_density : float, optional
        Texels per unit of surface length; by default the largest at which every
        chart fits one image, within 0.2% (searched for until 0.2% more does not
        fit, or the charts fill the image's height to within 0.2%).
    rotate : bool, default: True
        Let charts turn by quarter turns.
    udim : bool, default: False
        Spread the charts over UDIM tiles (needs a ``texel_density`` to spread
        them at, else all fit the first tile): a chart goes on the first tile
        with room, tile ``t`` at u in ``[t % 10, t % 10 + 1)``, v in
        ``[t // 10, t // 10 + 1)`` (UDIM ``1001 + t``).

    Returns
    -------
    Packing

    Raises
    ------
    ValueError
        When a chart has surface area and none in texture space, when the
        charts do not fit at the ``texel_density`` given (one image without
        ``udim``, ``MAX_UDIM_TILES`` tiles with), or when a chart is larger
        than an image.

    Examples
    --------
    Two unit squares laid over one another in texture space, packed side by
    side into a 64 x 32 image:

    >>> import numpy as np
    >>> from pvtexmap.atlas import pack_charts
    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> pts = np.vstack([pts, pts + [2, 0, 0]])
    >>> tri = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    >>> uv = pts[tri - 4 * (tri >= 4)][..., :2]
    >>> packed = pack_charts(pts, tri, uv, size=(64, 32), padding=2)
    >>> packed.charts.tolist(), bool(30.9 < packed.texel_density <= 31)
    ([0, 0, 1, 1], True)
    >>> (packed.uv[2:] * (64, 32)).min(axis=(0, 1)).tolist()  # 31 texels and a gap of 2
    [33.0, 0.0]
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    corner_uv = _corner_uv(corner_uv, triangles.shape[0])
    if triangles.shape[0] == 0:
        raise ValueError("there are no triangles to pack")
    width, height = as_size(size)
    gap = as_count(padding, "padding", low=0, high=min(width, height))
    rotate, udim = as_flag(rotate, "rotate"), as_flag(udim, "udim")
    if charts is None:
        charts = uv_islands(points, triangles, corner_uv)
    else:
        charts = np.asarray(charts)
        if charts.shape != (triangles.shape[0],) or not np.issubdtype(charts.dtype, np.integer) \
                or charts.min() < 0:
            raise ValueError(f"charts must be ({triangles.shape[0]},) ints >= 0, one per "
                             "triangle")
    return _packed(points, triangles, corner_uv, charts, width, height, gap, texel_density,
                   rotate, udim, _DENSITY_TOLERANCE)


def _packed(points, triangles, corner_uv, charts, width, height, gap, texel_density, rotate,
            udim, tolerance, first=None, orders=3):
    """:func:`pack_charts` of checked arguments, the density searched for within
    ``tolerance`` (relative) from ``first`` (by default from the charts' area), up to
    ``_FEW_CHARTS`` charts in ``orders`` orders."""
    n_charts = int(charts.max()) + 1
    scale, chart_area = _chart_scales(points[triangles].astype(np.float64), corner_uv, charts,
                                      n_charts)
    order = np.argsort(charts, kind="stable").astype(np.int64)
    starts = np.searchsorted(charts[order], np.arange(n_charts + 1)).astype(np.int64)
    surface = corner_uv * scale[charts][:, None, None]  # in surface lengths
    # the other orders pay where a few large charts leave large gaps; among many charts
    # the gaps are small
    ranks = _ranks(surface, charts, n_charts, chart_area)[:1 if n_charts > _FEW_CHARTS else
                                                          orders]

    def packer(rank, max_tiles=1):
        return lambda density: _pack(surface * density, order, starts, rank, width, height,
                                     gap, rotate, max_tiles)

    if texel_density is not None:
        density = as_distance(texel_density, "texel_density")
        packed = None
        for rank in ranks:  # the first order in which they fit
            packed = packer(rank, MAX_UDIM_TILES if udim else 1)(density)
            if packed is not None and packed[2] <= height:
                break
            packed = None
        if packed is None:
            where = f"{MAX_UDIM_TILES} tiles" if udim else "one image (udim=True spreads them)"
            raise ValueError(f"at texel_density {density:g} the charts need more than {where} "
                             f"of {width} x {height} texels, or one is larger than an image; "
                             "give a smaller texel_density or a larger size")
    else:
        if first is None:
            first = np.sqrt(_FIRST_FILL * width * height / chart_area.sum()) \
                if chart_area.sum() > 0 else 1.0
        density, packed = _fill([packer(rank) for rank in ranks], height, first, tolerance)
    texels, tiles, _ = packed
    uv = texels / (width, height)
    tile_of = tiles[charts]
    uv[..., 0] += (tile_of % UDIM_COLUMNS)[:, None]
    uv[..., 1] += (tile_of // UDIM_COLUMNS)[:, None]
    return Packing(uv, charts.astype(np.int32), np.maximum(tiles, 0), (width, height),
                   float(density))


def _fill(packers, height, first, tolerance):
    """The largest texel density (within ``tolerance``, relative) at which a packer fits
    the charts on one image ``height`` rows high, and that packing.

    Every packer (chart order) packs at the density ``first``, and the one whose charts take
    the fewest rows goes on. A packing on the strip tells the rows the charts take, fitting
    or not, and rows grow about as a power of the density (2 for many small charts, 1
    for a few large ones; measured between the last two packings): each next density is
    the one that power says fills the height, kept between the densest that fitted and
    the least that did not (their geometric mean where it falls outside). The search
    ends when those two are within the tolerance, or the densest fills the height to
    within it; a packing is no monotonic function of the density, so the densest found
    is kept.
    """
    density = first
    attempts = [pack(density) for pack in packers]
    rows = [np.inf if attempt is None else attempt[2] for attempt in attempts]
    pack, attempt = packers[int(np.argmin(rows))], attempts[int(np.argmin(rows))]
    fit, packed, fail, known, tried = 0.0, None, np.inf, [], 0
    while True:
        rows = np.inf if attempt is None else attempt[2]
        if rows <= height and density > fit:
            fit, packed = density, attempt
        elif rows > height:
            fail = min(fail, density)
        if attempt is not None:
            known.append((np.log(density), np.log(max(rows, 1))))
        if packed is not None and (fail <= fit * (1 + tolerance) or tried == _FILL_PACKS or
                                   packed[2] >= height * (1 - tolerance)):
            return fit, packed
        if density < first * 1e-6:
            raise ValueError("the charts fit one image at no texel density; give a larger size")
        power = 2.0
        if len(known) > 1 and known[-1][0] != known[-2][0]:
            power = np.clip((known[-1][1] - known[-2][1]) / (known[-1][0] - known[-2][0]),
                            0.5, 3.0)
        density = 0.8 * density if attempt is None else \
            density * (height / max(rows, 1)) ** (1 / power)
        if packed is not None and fail < np.inf and not fit < density < fail:
            density = np.sqrt(fit * fail)
        elif not density < fail:
            density = 0.8 * fail
        elif not density > fit:
            density = fit * (1 + tolerance)
        attempt = pack(density)
        tried += 1


# ---------------------------------------------------------------------------
# An atlas of our own: charts grown on the normals, flattened, split where they fold
# ---------------------------------------------------------------------------

# The largest angle (degrees) between a triangle's normal and those of its chart's seed and
# mean: charts this flat flatten with little distortion and without folds
CHART_CONE = 60.0
# How many times a chart that folds (or overlaps itself) is cut in two before its
# triangles become charts of their own
SPLIT_ROUNDS = 8


def _edge_pairs(ids):
    """The half-edges (corner ``3 t + k``, from corner k to k + 1 of triangle t) of the
    triangles that meet along an edge of ``ids`` (M, 3), in pairs that follow one another
    along it: (h1, h2)."""
    start, end = ids.ravel(), ids[:, [1, 2, 0]].ravel()
    low, high = np.minimum(start, end), np.maximum(start, end)
    order = np.lexsort((high, low))
    same = ((low[order][1:] == low[order][:-1]) & (high[order][1:] == high[order][:-1]) &
            (low[order][1:] != high[order][1:]))
    return order[:-1][same], order[1:][same]


def _grouped(labels, h1, h2, keep):
    """Charts: connected components of the triangles in ``keep`` joined across the edge
    pairs (h1, h2) whose triangles have the same label; -1 outside ``keep``."""
    t1, t2 = h1 // 3, h2 // 3
    joined = keep[t1] & keep[t2] & (labels[t1] == labels[t2])
    charts, _ = components(labels.size, t1[joined], t2[joined])
    charts = np.where(keep, charts, -1)
    _, charts[keep] = np.unique(charts[keep], return_inverse=True)
    return charts


def _halves(charts, bad, centres, weights):
    """A label per triangle that cuts each chart in ``bad`` in two across its centroid,
    perpendicular to the axis its triangles spread most along (0 elsewhere)."""
    rows = bad[np.maximum(charts, 0)] & (charts >= 0)
    n = int(charts.max()) + 1
    c = np.maximum(charts, 0)
    w = np.where(rows, weights, 0.0) + np.where(rows, 1e-300, 0.0)
    total = np.bincount(c, weights=w, minlength=n)[:, None]
    mean = np.stack([np.bincount(c, weights=w * centres[:, k], minlength=n) for k in range(3)],
                    axis=1) / np.maximum(total, 1e-300)
    d = centres - mean[c]
    cov = np.zeros((n, 3, 3))
    for i in range(3):
        for j in range(3):
            cov[:, i, j] = np.bincount(c, weights=w * d[:, i] * d[:, j], minlength=n)
    axis = np.linalg.eigh(cov)[1][:, :, -1]  # the largest spread
    side = (np.einsum("ij,ij->i", d, axis[c]) > 0).astype(np.int64)
    return np.where(rows, 1 + side, 0)


def segment_charts(points, triangles, *, cone=None):
    """Charts of a surface grown on its normals (a compiled kernel).

    Each chart starts from the first triangle no chart holds yet (its seed) and
    grows across edges, always by the neighbouring triangle whose normal is
    nearest the chart's area-weighted mean normal, as long as that is within
    ``cone`` degrees of the mean and of the first triangle's normal: every
    normal of a chart lies within ``cone`` of its first triangle's, so the
    chart projects onto that triangle's plane without folding, and flattens with low distortion.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity (triangles meet where they share two points, or
        two points at the same place).
    cone : float, optional
        The largest angle, in degrees, between a triangle's normal and the
        mean normal of the chart it joins (by default ``CHART_CONE``).

    Returns
    -------
    (M,) int64
        The chart of every triangle (0, 1, ...); -1 for triangles of no area.

    Examples
    --------
    A cube's six faces are six charts:

    >>> import pyvista as pv
    >>> from pvtexmap.atlas import segment_charts
    >>> cube = pv.Cube().triangulate()
    >>> int(segment_charts(cube.points, cube.regular_faces).max()) + 1
    6
    """
    points = as_points(points).astype(np.float64)
    triangles = as_triangles(triangles, points.shape[0])
    corners = points[triangles]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(normals, axis=1)
    normals = np.divide(normals, length[:, None], out=np.zeros_like(normals),
                        where=length[:, None] > 0)
    h1, h2 = _edge_pairs(merge_points(points).group[triangles])
    neighbours = np.full(triangles.size, -1, np.int64)
    neighbours[h1], neighbours[h2] = h2 // 3, h1 // 3
    charts = np.empty(triangles.shape[0], np.int64)
    cone = CHART_CONE if cone is None else as_distance(cone, "cone")
    _kernels.grow_charts(normals, 0.5 * length, neighbours.reshape(-1, 3), charts,
                         float(np.cos(np.radians(min(cone, 180.0)))))
    return charts


def own_atlas(points, triangles, *, method="lscm", size=1024, padding=2, repair=False,
              progress=None):
    """An atlas of pvtexmap's own: charts grown on the normals (:func:`segment_charts`),
    each flattened in parallel (:func:`pvtexmap.flatten.flatten_charts`), cut in two
    where it folds over, cannot be flattened or overlaps itself, and packed at one texel
    density by the packer of :func:`pack_charts` (the density within 2% of the largest
    that fits, the charts in one order: the packing is most of its time).

    Every chart that still folds after ``SPLIT_ROUNDS`` cuts is taken apart into its
    triangles, so no triangle of the result is flipped and none overlaps another on the
    texels of ``size`` (:func:`pvtexmap.quality.uv_overlaps`). Triangles of no area
    are collapsed onto a point of a neighbouring chart (see the module notes).

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    method : {"lscm", "arap"}, default: "lscm"
        The flattening of each chart.
    size : int or (int, int), default: 1024
        The texture's width and height, in texels.
    padding : int, default: 2
        Free texels between any two charts.
    repair : bool, default: False
        Cut the mesh at its non-manifold edges and points first (as
        :func:`atlas_charts` does); charts never cross them anyway, but a
        non-manifold point inside a chart would cost it a cut.
    progress : callable, optional
        ``progress(fraction, stage)``, called as the charts are grown, each
        round of flattening and cutting starts, and they are packed.

    Returns
    -------
    Atlas

    Raises
    ------
    ValueError
        When no triangle has an area, or the charts still overlap after every
        cut (never seen; a sign of a broken mesh).

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.atlas import own_atlas
    >>> from pvtexmap.quality import uv_quality
    >>> sphere = pv.Sphere(theta_resolution=24, phi_resolution=24)
    >>> atlas = own_atlas(sphere.points, sphere.regular_faces, size=256)
    >>> q = uv_quality(sphere.points, sphere.regular_faces, atlas.uv, size=atlas.size)
    >>> q.mirrored, q.overlapping, bool(q.angle_p95 < 1.12)
    (0, 0, True)
    """
    points = as_points(points).astype(np.float64)
    triangles = as_triangles(triangles, points.shape[0])
    if triangles.shape[0] == 0:
        raise ValueError("the mesh has no triangles to unwrap")
    width, height = as_size(size)
    gap = as_count(padding, "padding", low=0, high=min(width, height))
    if as_flag(repair, "repair"):
        split = split_non_manifold(triangles, points.shape[0])
        points, triangles = extend_rows(points, split.source), split.triangles
    report = progress if progress is not None else lambda fraction, stage: None
    report(0.0, "growing charts")
    charts = segment_charts(points, triangles)
    keep = charts >= 0
    if not keep.any():
        raise ValueError("every triangle of the mesh has zero area; there is no surface to "
                         "unwrap")
    corners = points[triangles]
    centres = corners.mean(axis=1)
    area = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                         corners[:, 2] - corners[:, 0]), axis=1)
    # the texels per unit length the packing starts its search at (and often ends): the
    # grid a chart's own overlaps are looked for on before it is packed
    density = np.sqrt(_FIRST_FILL * width * height / area.sum())
    h1, h2 = _edge_pairs(merge_points(points).group[triangles])
    uv = np.zeros((triangles.shape[0], 3, 2))
    todo = np.ones(int(charts.max()) + 1, bool)  # the charts to flatten
    first = None  # the density to start the packing's search at: the last one's
    for round_ in range(SPLIT_ROUNDS + 3):
        report(0.1 + 0.5 * round_ / (SPLIT_ROUNDS + 3),
               f"flattening {int(todo.sum())} charts (round {round_ + 1})")
        rows = todo[np.maximum(charts, 0)] & keep
        flat = flatten_charts(points, triangles, np.where(rows, charts, -1), method=method)
        uv[rows] = _upright(flat.uv[rows], charts[rows])
        bad = np.zeros(todo.size, bool)  # flatten_charts counts up to the last one done
        done = flat.status.size
        bad[:done] = todo[:done] & ((flat.status != 0) | (flat.flipped > 0))
        bad[np.unique(charts[rows][_self_overlaps(uv[rows], charts[rows], density)])] = True
        if not bad.any():
            report(0.6, f"packing {int(charts.max()) + 1} charts")
            packed = _packed(points, triangles, uv, np.where(keep, charts, 0), width, height,
                             gap, None, True, False, _ATLAS_TOLERANCE, first, orders=1)
            # the packer keeps charts apart, so these overlap themselves: on the texels of
            # this density, not of the one they were checked on
            overlapping = (uv_overlaps(packed.uv, (width, height)) > 0) & keep
            if not overlapping.any():
                break
            bad[np.unique(charts[overlapping])] = True
            first = packed.texel_density
        if round_ > SPLIT_ROUNDS + 1:
            raise ValueError("the atlas's charts still overlap after every cut; repair the "
                             "mesh (mesh.clean()) or use method='xatlas'")
        cut = bad[np.maximum(charts, 0)] & keep
        if round_ >= SPLIT_ROUNDS:  # the charts left folding: one triangle each
            labels = np.where(cut, -1 - np.arange(charts.size), charts)
        else:
            labels = charts * 3 + _halves(charts, bad, centres, area)
        charts = _grouped(labels, h1, h2, keep)
        todo = np.zeros(int(charts.max()) + 1, bool)  # flatten again only the cut ones
        todo[charts[cut]] = True
    out_charts = np.where(keep, charts, 0).astype(np.int32)
    corner_uv = packed.uv
    if not keep.all():
        _collapse(corner_uv, out_charts, triangles, ~keep)
    return Atlas(corner_uv, out_charts, (width, height))


def _upright(corner_uv, charts):
    """Every chart turned about its centroid so that its principal axes lie along u and
    v (a chart long and thin along a diagonal packs badly)."""
    n = int(charts.max(initial=-1)) + 1
    of = np.repeat(charts, 3)
    flat = corner_uv.reshape(-1, 2)
    count = np.maximum(np.bincount(of, minlength=n), 1)
    mean = np.stack([np.bincount(of, weights=flat[:, k], minlength=n) for k in range(2)],
                    axis=1) / count[:, None]
    d = flat - mean[of]
    sxx = np.bincount(of, weights=d[:, 0] ** 2, minlength=n)
    syy = np.bincount(of, weights=d[:, 1] ** 2, minlength=n)
    sxy = np.bincount(of, weights=d[:, 0] * d[:, 1], minlength=n)
    angle = 0.5 * np.arctan2(2 * sxy, sxx - syy)[of]
    cos, sin = np.cos(angle), np.sin(angle)
    turned = np.stack([cos * d[:, 0] + sin * d[:, 1], -sin * d[:, 0] + cos * d[:, 1]], axis=1)
    return turned.reshape(-1, 3, 2)


def _self_overlaps(corner_uv, charts, density):
    """(R,) bool: the triangles that overlap another of their own chart on a texel grid of
    ``density`` texels per unit, the charts set apart from one another first."""
    if corner_uv.shape[0] == 0:
        return np.zeros(0, bool)
    texels = corner_uv * density
    low = texels.min(axis=1)
    n = int(charts.max()) + 1
    chart_low = np.full((n, 2), np.inf)
    np.minimum.at(chart_low, charts, low)
    chart_high = np.full((n, 2), -np.inf)
    np.maximum.at(chart_high, charts, texels.max(axis=1))
    step = float(np.nanmax(np.where(np.isfinite(chart_high), chart_high - chart_low, 0))) + 2
    # chart c in column c % k, row c // k of a grid of cells ``step`` texels a side
    k = int(np.ceil(np.sqrt(n)))
    offset = np.stack([charts % k, charts // k], axis=1) * np.ceil(step)
    apart = texels - np.floor(chart_low[charts])[:, None, :] + offset[:, None, :]
    return uv_overlaps(apart, (1, 1)) > 0  # in texels already: a grid of 1 x 1 per unit
