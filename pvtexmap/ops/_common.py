"""What several topics of :mod:`pvtexmap.ops` share: progress reports, the
texture-coordinate output, MikkTSpace's triangles and frames, seam-aware normals,
the memory check and the padding of a bake."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .. import bake as _bake
from .._checks import OPTION, OptionError, as_count, as_flag, as_name, as_size
from ..names import (BITANGENTS, HANDEDNESS, MAX_UDIM_TILES, NORMALS, ORIGINAL_IDS, TANGENTS,
                     TEXEL_COVERED, TEXEL_MISSED, UDIM_COLUMNS, UDIM_FIRST)
from ..seams import extend_rows, merge_points, split_seams
from ..tangents import TangentFrames, smooth_normals, split_quads, tangent_frames
from ..textures import fill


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
    """Output with per-corner (M, 3, K) texture coordinates, points split at seams."""
    _report(progress, 0.6, "splitting seams")
    split = split_seams(
        surface.triangles, corner_uv,
        point_values=np.zeros((surface.n_points, corner_uv.shape[2]))
    )
    _report(progress, 0.8, "writing")
    return _tcoords_output(surface, split, name, cell_arrays, field_arrays)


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


def _active_set(tcoords):
    """The ``active`` argument of :meth:`Surface.output` that makes ``tcoords`` active."""
    return None if tcoords is None else {"tcoords": tcoords}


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


FILL = "fill"  # padding="fill": every texel outside the charts filled (pvtexmap.textures.fill)


def _rings(padding):
    """The rasterizer's rings of ``padding`` and whether every other texel is filled."""
    if isinstance(padding, str) and padding == FILL:
        return 0, True
    if isinstance(padding, str):
        raise OptionError(f"{OPTION} must be a number of rings or \"fill\", got {padding!r}",
                          "padding")
    return as_count(padding, "padding", low=0, high=_bake.MAX_PADDING), False


def _filled(image, mask, fill_rest):
    """``image`` with every texel outside the charts (and every missed one) filled from
    the others when ``fill_rest``."""
    if not fill_rest:
        return image
    return fill(image, ((mask & TEXEL_COVERED) > 0) & ((mask & TEXEL_MISSED) == 0))


def _udim_tiles(uv, triangles):
    """The UDIM number of each triangle: of the tile its centroid lies on (tile 1001 at
    u, v in [0, 1), ten a row along u), or a ValueError for triangles off every tile."""
    centres = np.floor(np.asarray(uv, np.float64)[triangles].mean(axis=1)).astype(np.int64)
    column, row = centres[:, 0], centres[:, 1]
    rows = MAX_UDIM_TILES // UDIM_COLUMNS
    off = int(np.count_nonzero((column < 0) | (column >= UDIM_COLUMNS) | (row < 0)
                               | (row >= rows)))
    if off:
        raise OptionError(f"{off} triangle(s) lie off the UDIM tiles (u in [0, {UDIM_COLUMNS}), "
                          f"v in [0, {rows})); lay the charts out on tiles with "
                          "mesh.texmap.repack(udim=True), or bake without " + OPTION, "udim")
    return UDIM_FIRST + column + UDIM_COLUMNS * row


class _Layout(NamedTuple):
    """Where a bake's texels go: one image of ``size`` (W, H), or one of that size per
    UDIM tile of ``tiles`` (their numbers, ascending), side by side in one raster as
    wide as all of them, each tile rasterized, padded and filled on its own. The bakes
    compute on the whole raster and :meth:`result` cuts it into tiles."""

    size: tuple
    rings: int
    fill: bool
    tiles: tuple | None

    @property
    def canvas(self):
        """(width, height) of the whole raster."""
        width, height = self.size
        return (width * max(1, len(self.tiles or ())), height)

    def _columns(self, value, k):
        """Tile ``k``'s columns of an (H, W, ...) image (a copy), of every image of a dict."""
        if isinstance(value, dict):
            return {name: self._columns(image, k) for name, image in value.items()}
        if isinstance(value, np.ndarray) and value.ndim >= 2:
            width = self.size[0]
            return value[:, k * width:(k + 1) * width].copy()
        return value

    def raster(self, uv, triangles):
        """:func:`pvtexmap.bake.rasterize_uv` of the triangles, tile by tile (each moved
        back to [0, 1]), its triangle ids those of ``triangles``."""
        if not self.tiles:  # one image (or no triangle: rasterize_uv says so)
            return _bake.rasterize_uv(uv, triangles, self.size, padding=self.rings)
        numbers, parts = _udim_tiles(uv, triangles), []
        for number in self.tiles:
            rows = np.flatnonzero(numbers == number)
            tile = number - UDIM_FIRST
            part = _bake.rasterize_uv(uv - (tile % UDIM_COLUMNS, tile // UDIM_COLUMNS),
                                      triangles[rows], self.size, padding=self.rings)
            found = part.triangle >= 0
            parts.append(part._replace(triangle=np.where(
                found, rows[np.where(found, part.triangle, 0)], -1).astype(np.int32)))
        return _bake.Raster(*(np.concatenate(arrays, axis=1) for arrays in zip(*parts)))

    def filled(self, image, mask):
        """``image`` (the whole raster's) filled as the bake's padding says, tile by tile."""
        if not self.fill or self.tiles is None:
            return _filled(image, mask, self.fill)
        return np.concatenate([_filled(self._columns(image, k), self._columns(mask, k), True)
                               for k in range(len(self.tiles))], axis=1)

    def result(self, baked):
        """The bake's result (a NamedTuple of images, mask and the like), or with tiles a
        dict of each tile's UDIM number to its result: the tile's columns of every image
        and of the mask, the rest (a range) shared by all tiles."""
        if self.tiles is None:
            return baked
        return {number: type(baked)(*(self._columns(value, k) for value in baked))
                for k, number in enumerate(self.tiles)}


def _layout(padding, size, udim, uv, triangles):
    """The :class:`_Layout` of a bake of ``size`` with ``padding``: with ``udim``, on the
    tiles ``uv`` (per point) lays ``triangles`` on."""
    rings, fill_rest = _rings(padding)
    size = as_size(size)
    if not as_flag(udim, "udim"):
        return _Layout(size, rings, fill_rest, None)
    return _Layout(size, rings, fill_rest,
                   tuple(int(n) for n in np.unique(_udim_tiles(uv, triangles))))
