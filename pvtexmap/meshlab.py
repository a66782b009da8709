"""Flattening and texture-aware decimation by PyMeshLab, arrays in and arrays out.

PyMeshLab (GPL-3, a few hundred MB) is an optional extra:
``pip install 'pvtexmap[meshlab]'``. Its filters run in a separate Python
process (:mod:`pvtexmap._meshlab_worker`), because some of them abort or crash
the process they run in on input they do not expect; the mesh is checked here
first (:mod:`pvtexmap.topology`), so such input gets a clear error instead, and
whatever still goes wrong in PyMeshLab becomes a ``ValueError`` here while the
caller's process carries on.

- :func:`flatten_uv`: one chart for a disc-like surface, by libigl's least
  squares conformal map (LSCM) or harmonic map, as MeshLab wraps them.
- :func:`decimate_textured`: MeshLab's quadric edge collapse that keeps
  texture coordinates and seams. A mesh without texture coordinates needs no
  PyMeshLab to be decimated: ``mesh.texmap.decimate`` gives it VTK's quadric
  decimation (``vtkQuadricDecimation``), in the caller's process.
"""

from __future__ import annotations

import importlib.util
import io
import signal
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ._checks import (OPTION, AdvisedImportError, OptionError, OptionTypeError, as_choice, as_flag,
                      as_points, as_triangles, as_uv)
from .names import FLATTEN_METHODS
from .topology import describe, require_disc
from .uv import planar_uv

_WORKER = Path(__file__).with_name("_meshlab_worker.py")
_FILTER_REFUSED, _NO_PYMESHLAB = 3, 4  # the worker's exit statuses


def available():
    """Whether PyMeshLab is installed (without importing it)."""
    return importlib.util.find_spec("pymeshlab") is not None


def _require(what):
    if not available():
        raise AdvisedImportError(
            f"{what} needs PyMeshLab, an optional extra (GPL-3 and large), which is not "
            "installed", advice="meshlab")


def _run(task, what, **arrays):
    """Run a worker task in a fresh process; its result arrays."""
    _require(what)
    buffer = io.BytesIO()
    np.savez(buffer, task=np.array(task), **arrays)
    # the worker runs as a script: its folder, not the caller's, is on its path
    result = subprocess.run([sys.executable, str(_WORKER)], input=buffer.getvalue(),
                            capture_output=True)
    message = result.stderr.decode(errors="replace").strip().splitlines()
    last = message[-1] if message else ""
    if result.returncode == _FILTER_REFUSED:
        raise ValueError(f"PyMeshLab refused the mesh for {what}: {last}")
    if result.returncode == _NO_PYMESHLAB:
        raise AdvisedImportError(f"PyMeshLab cannot be imported ({last})", advice="meshlab")
    if result.returncode != 0:
        how = (f"was killed by {signal.Signals(-result.returncode).name}"
               if result.returncode < 0 else f"stopped with status {result.returncode}")
        raise ValueError(
            f"PyMeshLab {how} during {what} (in a process of its own; yours is unaffected)"
            f"{': ' + last if last else ''}; clean the mesh (mesh.clean()) and try again")
    with np.load(io.BytesIO(result.stdout)) as archive:
        return {key: archive[key] for key in archive.files}


def _signed_areas(uv, triangles):
    a, b, c = uv[triangles[:, 0]], uv[triangles[:, 1]], uv[triangles[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _aligned(uv, target):
    """``uv`` turned (never mirrored) about its centre to match ``target`` best (Kabsch)."""
    a, b = uv - uv.mean(axis=0), target - target.mean(axis=0)
    u, _, vt = np.linalg.svd(a.T @ b)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    return a @ (u @ np.diag([1.0, d]) @ vt)


def flatten_uv(points, triangles, *, method="lscm"):
    """Texture coordinates of a disc-like surface in one chart, without seams.

    The surface must be a disc: one manifold piece with one boundary loop and
    no handle (a terrain patch, a scanned face, a hemisphere). It is flattened
    by libigl's least squares conformal map (``"lscm"``: angles kept as well as
    a free boundary allows) or harmonic map (``"harmonic"``: the boundary
    pinned to a circle), as PyMeshLab runs them. The layout is then turned
    (never mirrored) to line up with :func:`pvtexmap.planar_uv`'s axes, its
    orientation made to follow the triangles' winding (the map is never
    mirrored), and scaled uniformly into [0, 1]^2, centred along its shorter
    side.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity: a disc.
    method : {"lscm", "harmonic"}, default: "lscm"
        The flattening.

    Returns
    -------
    (N, 2) float64 array
        Texture coordinates in [0, 1]; points no triangle uses get (0, 0).

    Raises
    ------
    ValueError
        The mesh is not a disc (closed, several boundary loops or pieces,
        handles, non-manifold, inconsistent winding, zero-area triangles): the
        message says which, and points to :func:`pvtexmap.atlas_uv`.
    ImportError
        PyMeshLab is not installed (``pip install 'pvtexmap[meshlab]'``).

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap import flatten_uv, uv_quality
    >>> hills = pv.ParametricRandomHills().triangulate().clean()
    >>> uv = flatten_uv(hills.points, hills.regular_faces)  # doctest: +SKIP
    >>> q = uv_quality(hills.points, hills.regular_faces, uv)  # doctest: +SKIP
    >>> q.mirrored, q.angle_p95 < 1.1  # doctest: +SKIP
    (0, True)
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    method = as_choice(method, "method", FLATTEN_METHODS)
    require_disc(describe(triangles, points.shape[0]), "flatten")
    corners = points[triangles].astype(np.float64)
    flat = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]),
                          axis=1) == 0
    if flat.any():
        raise ValueError(f"{int(flat.sum())} triangle(s) have zero area, which a flattening "
                         "cannot place; remove them first")
    used, local = np.unique(triangles, return_inverse=True)
    local = local.reshape(-1, 3).astype(np.int32)
    result = _run("flatten", "flatten()", points=points[used].astype(np.float64),
                  triangles=local, method=np.array(method))
    uv = np.asarray(result["uv"], np.float64)
    if uv.shape != (used.size, 2) or not np.isfinite(uv).all():
        raise ValueError(f"PyMeshLab's {method} flattening gave no usable texture coordinates "
                         "for this mesh; try the other method")
    if _signed_areas(uv, local).sum() < 0:  # the map must keep the triangles' winding
        uv[:, 0] = -uv[:, 0]
    target = planar_uv(points[used])
    if _signed_areas(target, local).sum() < 0:
        target[:, 0] = -target[:, 0]
    uv = _aligned(uv, target)
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    extent = float((hi - lo).max())
    uv = (uv - lo) / extent + (1.0 - (hi - lo) / extent) / 2.0
    out = np.zeros((points.shape[0], 2))
    out[used] = np.clip(uv, 0.0, 1.0)  # rounding must not step outside the square
    return out


class Decimated(NamedTuple):
    """A mesh decimated with its texture coordinates (the result of :func:`decimate_textured`).

    Attributes
    ----------
    points : (K, 3) float64
        The remaining points, welded across seams (a point that did not move
        has exactly its input coordinates).
    triangles : (F, 3) int64
        Their triangles.
    uv : (F, 3, 2) float64
        Texture coordinates of every corner (seams are where they differ).
    source : (F,) int64
        The input triangle each triangle is what remains of.
    """

    points: np.ndarray
    triangles: np.ndarray
    uv: np.ndarray
    source: np.ndarray


def _fraction(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
        raise OptionTypeError(f"{OPTION} must be a number, got {value!r}", name)
    return float(value)


def as_reduction(target_reduction):
    """``target_reduction`` checked: the share of triangles a decimation removes, in [0, 1)."""
    target_reduction = _fraction(target_reduction, "target_reduction")
    if not 0.0 <= target_reduction < 1.0:
        raise OptionError(f"{OPTION} is the share of triangles to remove, in [0, 1), "
                          f"got {target_reduction}", "target_reduction")
    return target_reduction


def decimate_textured(points, triangles, uv, target_reduction, *, quality_threshold=0.3,
                      texture_weight=1.0, preserve_boundary=False, boundary_weight=1.0,
                      optimal_placement=True, preserve_normal=False, planar_quadric=False):
    """Decimate a textured mesh with MeshLab's texture-aware quadric edge collapse.

    The points of the input may be split at texture seams (as pvtexmap's
    mappings split them): points at the same position are welded first, so
    the surface stays closed across seams, while each triangle corner keeps
    its texture coordinates and the collapse keeps the seams.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity; after welding, no edge may be shared by more
        than two triangles.
    uv : (N, 2) float array
        Texture coordinates per point.
    target_reduction : float
        Share of the triangles to remove, in [0, 1) (0.9 keeps a tenth).
    quality_threshold : float, default: 0.3
        Penalty on collapses that make thin triangles (0..1).
    texture_weight : float, default: 1.0
        Weight of the texture-coordinate error against the geometric one.
    preserve_boundary : bool, default: False
        Keep the mesh's boundary edges in place.
    boundary_weight : float, default: 1.0
        How strongly the boundary is kept, with ``preserve_boundary``.
    optimal_placement : bool, default: True
        Move the remaining points where the error is least; with ``False``
        every remaining point is an input point, unmoved.
    preserve_normal : bool, default: False
        Refuse collapses that flip a face.
    planar_quadric : bool, default: False
        Add a quadric that keeps flat regions well shaped.

    Returns
    -------
    Decimated

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap import decimate_textured
    >>> mapped = pv.Sphere().texmap.atlas()
    >>> out = decimate_textured(mapped.points, mapped.regular_faces,  # doctest: +SKIP
    ...                         mapped.active_texture_coordinates, 0.9)
    >>> out.triangles.shape[0] <= 0.1 * mapped.n_cells + 2  # doctest: +SKIP
    True
    """
    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    uv = as_uv(uv, points.shape[0])
    target_reduction = as_reduction(target_reduction)
    numbers = {name: _fraction(value, name) for name, value in
               (("quality_threshold", quality_threshold), ("texture_weight", texture_weight),
                ("boundary_weight", boundary_weight))}
    flags = {name: as_flag(value, name) for name, value in
             (("preserve_boundary", preserve_boundary), ("optimal_placement", optimal_placement),
              ("preserve_normal", preserve_normal), ("planar_quadric", planar_quadric))}
    _, welded = np.unique(points, axis=0, return_inverse=True)
    welded = welded.reshape(-1)
    topology = describe(welded[triangles], int(welded.max()) + 1)
    if topology.degenerate or topology.non_manifold_edges:
        raise ValueError(
            f"the texture-aware decimation needs a manifold surface, but with the points at "
            f"seams welded {topology.non_manifold_edges} edge(s) are shared by three or more "
            f"triangles and {topology.degenerate} triangle(s) have two corners at one "
            "position; remove them first (mesh.clean(), or decimate without textures)")
    target_faces = max(1, int(round(triangles.shape[0] * (1.0 - target_reduction))))
    result = _run("decimate", "decimate()", points=points.astype(np.float64),
                  triangles=triangles.astype(np.int32), uv=uv.astype(np.float64),
                  target_faces=np.array(target_faces), **{k: np.array(v) for k, v in
                                                          {**numbers, **flags}.items()})
    out_triangles = result["triangles"].astype(np.int64)
    out_uv = result["uv"].reshape(-1, 3, 2)
    if out_triangles.shape[0] == 0 or out_uv.shape[0] != out_triangles.shape[0] or \
            not (np.isfinite(result["points"]).all() and np.isfinite(out_uv).all()):
        raise ValueError("PyMeshLab's decimation gave no usable mesh; decimate less "
                         "(a smaller target_reduction)")
    return Decimated(result["points"], out_triangles, out_uv,
                     np.rint(result["source"]).astype(np.int64))
