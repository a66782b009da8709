"""Texture-aware decimation by PyMeshLab, arrays in and arrays out.

PyMeshLab (GPL-3, a few hundred MB) is an optional extra:
``pip install 'pvtexmap[meshlab]'``. Its filters run in a separate Python
process (:mod:`pvtexmap._meshlab_worker`), because some of them abort or crash
the process they run in on input they do not expect; the mesh is checked here
first (:mod:`pvtexmap.topology`), so such input gets a clear error instead, and
whatever still goes wrong in PyMeshLab becomes a ``ValueError`` here while the
caller's process carries on.

:func:`decimate_textured` is MeshLab's quadric edge collapse that keeps
texture coordinates and seams. A mesh without texture coordinates needs no
PyMeshLab to be decimated: ``mesh.texmap.decimate`` gives it VTK's quadric
decimation (``vtkQuadricDecimation``), in the caller's process. Flattening needs
no PyMeshLab either (:mod:`pvtexmap.flatten`).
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

from ._checks import (OPTION, AdvisedImportError, OptionError, OptionTypeError, as_flag,
                      as_points, as_triangles, as_uv)
from .topology import describe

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
