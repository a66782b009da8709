"""The processes of a data-parallel VTK pipeline, as the filters reduce over them.

Under MPI (``mpiexec -n N pvbatch --symmetric``, ``pvserver``) every process
runs the same pipeline on its own piece of the mesh, and VTK's global
controller connects them. A default that depends on the whole mesh (a centre,
an extent, a fitted plane) is a reduction: every process computes its part
with the core's partial functions (:func:`pvtexmap.uv.plane_moments`,
:func:`pvtexmap.uv.axial_extent`, ...), :class:`Ranks` combines the parts, and
the filter passes the result to :mod:`pvtexmap.ops` as an explicit option.
:data:`REDUCE` holds these reductions, one per name the operation table's
``Parallel.reduce`` gives.

Every process must take part in every reduction, in the same order, or the
pipeline hangs. So a process whose part fails (bad points, an empty piece)
still takes part, with a neutral value and a failure flag, and then every
process raises. Only numpy and vtkmodules are imported (no pyvista), so this
runs in ParaView's Python too; with no controller, or one process, nothing is
exchanged.
"""

from __future__ import annotations

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkParallelCore import vtkCommunicator

from .meshdata import Surface, as_polydata, bounds, drop_ghost_cells, owned_points
from .ops import uv_area_totals
from .ops.mapping import scalar_range
from .uv import (axial_extent, centroid, centroid_sums, cube_box, fit_plane, plane_extent,
                  plane_moments, plane_points)


class Ranks:
    """The processes a filter reduces its defaults over.

    Parameters
    ----------
    controller : vtkMultiProcessController or None
        Usually VTK's global controller. Anything with
        ``GetNumberOfProcesses()`` and VTK's ``AllReduce(send, receive,
        operation)`` on ``vtkDoubleArray`` serves (the tests use threads).
    """

    def __init__(self, controller):
        self._controller = controller

    @property
    def parallel(self):
        """Whether the mesh is split across more than one process."""
        return self._controller is not None and self._controller.GetNumberOfProcesses() > 1

    @property
    def size(self):
        return self._controller.GetNumberOfProcesses() if self.parallel else 1

    def max(self, part, neutral):
        """The elementwise maximum of ``part()`` over the processes (a float64 array).

        ``part`` is called here, so that a ``ValueError`` or ``TypeError`` it
        raises is raised only after this process has taken part (with
        ``neutral``, which changes no maximum); every other process then
        raises too.
        """
        return self._reduce(part, neutral, vtkCommunicator.MAX_OP)

    def sum(self, part, neutral):
        """The elementwise sum of ``part()`` over the processes, like :meth:`max`."""
        return self._reduce(part, neutral, vtkCommunicator.SUM_OP)

    def _reduce(self, part, neutral, operation):
        error = None
        try:
            values = np.asarray(part(), np.float64).ravel()
        except (ValueError, TypeError) as raised:
            error, values = raised, np.asarray(neutral, np.float64).ravel()
        # the last entry counts the processes that failed: its max and sum are nonzero then
        send = numpy_to_vtk(np.append(values, float(error is not None)), deep=True)
        receive = vtkDoubleArray()
        receive.SetNumberOfTuples(send.GetNumberOfTuples())
        self._controller.AllReduce(send, receive, operation)
        total = vtk_to_numpy(receive).copy()
        if error is not None:
            raise error
        if total[-1]:
            raise ValueError("another process failed on its piece of the mesh (its error says why)")
        return total[:-1]


def holders(mesh, ranks):
    """How many processes hold a piece with points."""
    return int(ranks.sum(lambda: [mesh.GetNumberOfPoints() > 0], [0.0])[0])


def one_holder(ranks, why, *inputs):
    """Raise unless one process holds every one of ``inputs`` (the others empty pieces).

    For the filters that need a whole mesh in one process (``why`` says
    why). ``inputs`` are ``(what, mesh)`` pairs, ``what`` naming the mesh in
    the message ("the mesh", "the high mesh"); a mesh that is None (an
    optional input left out) holds nothing. Every process takes part in one
    reduction and every process raises.
    """

    def part():
        held = [mesh is not None and mesh.GetNumberOfPoints() > 0 for _, mesh in inputs]
        return [*held, all(held)]

    counts = ranks.sum(part, np.zeros(len(inputs) + 1))
    for (what, _), count in zip(inputs, counts):
        if count > 1:
            raise ValueError(
                f"{what} is split across {int(count)} of {ranks.size} processes, and {why}; "
                "run it in one process (pvpython, or pvbatch without mpiexec), or give it a "
                "mesh that one process holds"
            )
    if len(inputs) > 1 and (counts[:-1] == 1).all() and counts[-1] == 0:
        names = " and ".join(what for what, _ in inputs)
        raise ValueError(f"{names} are held by different processes, and {why}; give them "
                         "to one process")


def whole_bounds(mesh, ranks):
    """Lower and upper corners of the bounding box of every piece together, or None.

    None when no process has a point. Each piece contributes VTK's bounds of
    itself (ghost points included: they are points of the whole mesh too).
    """

    def part():
        lo, hi = bounds(as_polydata(mesh))
        return np.concatenate([-lo, hi])  # the minimum as a maximum: one reduction

    total = ranks.max(part, np.full(6, -np.inf))
    lo, hi = -total[:3], total[3:]
    return (lo, hi) if (lo <= hi).all() else None


def whole_center(mesh, ranks):
    """The default centre of the mappings around an axis, of every piece together.

    The area-weighted centroid of the whole mesh, as the mappings take it
    (None when no process has a point): each piece adds the :func:`pvtexmap.uv.centroid_sums`
    of the cells it owns (ghost cells are another piece's) and of the points it
    owns, so one process and many get the same centre up to the order of the
    sums.
    """

    def part():
        owned = drop_ghost_cells(mesh)
        sums = np.zeros(8)
        if owned.GetNumberOfPolys() + owned.GetNumberOfStrips():
            surface = Surface(owned)
            sums[:4] = centroid_sums(surface.points, surface.triangles)[:4]
        if sums[3] == 0.0:  # no area here (nor, if centroid needs them, anywhere)
            sums[4:] = centroid_sums(owned_points(mesh)[0], np.zeros((0, 3), np.int64))[4:]
        return sums

    total = ranks.sum(part, np.zeros(8))
    return None if total[3] == 0 and total[7] == 0 else centroid(total)


# ---------------------------------------------------------------------------
# The defaults of the whole mesh, by the table's Parallel.reduce: each takes the
# filter's option values, its piece and the ranks, and returns the options that
# stand for the defaults left None (every process taking part in the same order)
# ---------------------------------------------------------------------------


def _fitting(values):
    """Whether the plane is fitted to the points (none of its three points given)."""
    return all(values[key] is None for key in ("origin", "point_u", "point_v"))


def _plane(values, mesh, ranks):
    """The fitted plane and its extent: each point counted once, by the piece that owns it."""
    box = whole_bounds(mesh, ranks) if _fitting(values) else None
    if box is None:
        return {}
    shift = (box[0] + box[1]) / 2.0  # one point for every piece's sums

    def moments():
        points, normals = owned_points(mesh)
        return plane_moments(points, shift=shift, normals=normals)

    axes = fit_plane(ranks.sum(moments, np.zeros(13)))

    low = np.array([-1.0, 1.0, -1.0, 1.0])  # the lower ends' minima as maxima: one reduction
    extent = low * ranks.max(lambda: low * plane_extent(owned_points(mesh)[0], origin=shift,
                                                        axes=axes), np.full(4, -np.inf))
    origin, point_u, point_v = plane_points(shift, axes, extent)
    return {"origin": origin, "point_u": point_u, "point_v": point_v}


def _center(values, mesh, ranks):
    center = whole_center(mesh, ranks) if values["center"] is None else None
    return {} if center is None else {"center": center}


def _cylinder(values, mesh, ranks):
    """The centre, and the height range v spans from it along ``up``."""
    center = whole_center(mesh, ranks) if values["center"] is None else values["center"]
    if center is None or values["height_range"] is not None:
        return {} if center is None else {"center": center}

    low = np.array([-1.0, 1.0])  # the lowest height's minimum as a maximum
    lo, hi = low * ranks.max(lambda: low * axial_extent(owned_points(mesh)[0], center=center,
                                                        up=values["up"]), np.full(2, -np.inf))
    return {"center": center, "height_range": (lo, hi)}


def _cube(values, mesh, ranks):
    """The cube of the whole bounding box (its centre and largest half-extent)."""
    if values["center"] is not None and values["size"] is not None:
        return {}
    box = whole_bounds(mesh, ranks)
    if box is None:
        return {}
    center, half = cube_box(*box, center=values["center"], size=values["size"])
    return {"center": center, "size": 2.0 * half}


def _uv_scale(values, mesh, ranks):
    """The whole mesh's UV scale: texture over surface area, each cell counted by its owner."""
    if values["scale"] is not None:
        return {}
    uv_total, surface_total = ranks.sum(
        lambda: uv_area_totals(drop_ghost_cells(mesh), tcoords=values["tcoords"]), [0.0, 0.0])
    if uv_total > 0 and surface_total > 0:
        return {"scale": uv_total / surface_total}
    return {}  # no UV area anywhere: each piece's own scale is 0 too


def _bounds(values, mesh, ranks):
    """The whole bounding box: the box solid() maps into [0, 1]^3 by default."""
    if values["bounds"] is not None or values["origin"] is not None:
        return {}
    box = whole_bounds(mesh, ranks)
    return {} if box is None else {"bounds": tuple(np.column_stack(box).ravel().tolist())}


def _clim(values, mesh, ranks):
    """The whole range of the scalars scalar_coordinates scales by default."""
    if values["clim"] is not None:
        return {}

    def part():
        if as_polydata(mesh).GetNumberOfPoints() == 0:
            return np.full(2, -np.inf)
        low, high = scalar_range(mesh, scalars=values["scalars"], component=values["component"])
        return np.array([-low, high])  # the minimum as a maximum: one reduction

    total = ranks.max(part, np.full(2, -np.inf))
    return {"clim": (-total[0], total[1])} if -total[0] <= total[1] else {}


REDUCE = {"plane": _plane, "center": _center, "cylinder": _cylinder, "cube": _cube,
          "uv_scale": _uv_scale, "bounds": _bounds, "clim": _clim}
# when a reduction that asks for a ghost level (Parallel.ghosts) needs it: while it computes
_GHOSTS_WHILE = {"plane": _fitting}


def wants_ghost_level(parallel, values):
    """Whether an operation of MPI policy ``parallel`` (a :class:`pvtexmap.operations.Parallel`)
    asks for a ghost level, given its option ``values``."""
    return parallel.policy == "ghosts" or (
        parallel.ghosts and _GHOSTS_WHILE[parallel.reduce](values))


def take_part(parallel, values, mesh, meshes, ranks):
    """What a piece takes from the others under the MPI policy ``parallel``, every process
    taking part (even one with an empty piece).

    Returns the options that stand for the defaults of the whole mesh (none unless
    the policy is "reduced"), and whether other processes hold points too (for the
    warning about a missing ghost level). ``meshes`` are the operation's other
    meshes, as ``(what, mesh)`` pairs ("the high mesh"), which a "whole" policy
    needs in the process that holds the mesh.
    """
    found = {}
    if parallel.policy == "whole":
        one_holder(ranks, parallel.why, ("the mesh", mesh), *meshes)
    elif parallel.policy == "reduced":
        found = REDUCE[parallel.reduce](values, mesh, ranks)
    return found, holders(mesh, ranks) > 1 if wants_ghost_level(parallel, values) else True
