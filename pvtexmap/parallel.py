"""The processes of a data-parallel VTK pipeline, as the filters reduce over them
and gather their pieces.

Under MPI (``mpiexec -n N pvbatch --symmetric``, ``pvserver``) every process
runs the same pipeline on its own piece of the mesh, and VTK's global
controller connects them. A default that depends on the whole mesh (a centre,
an extent, a fitted plane) is a reduction: every process computes its part
with the core's partial functions (:func:`pvtexmap.uv.plane_moments`,
:func:`pvtexmap.uv.axial_extent`, ...), :class:`Ranks` combines the parts, and
the filter passes the result to :mod:`pvtexmap.ops` as an explicit option.
:data:`REDUCE` holds these reductions, one per name the operation table's
``Parallel.reduce`` gives. An operation that needs the whole connected
surface (an atlas, a decimation, a file) runs :func:`gathered`: the pieces
go to one process, which runs it and sends each piece its cells of the
result. One whose queries may meet any piece (a camera's occlusion rays) runs
:func:`distributed`: each process sends its queries to the others, which
answer them from their own pieces, and no piece leaves its process.

Every process must take part in every reduction, in the same order, or the
pipeline hangs. So a process whose part fails (bad points, an empty piece)
still takes part, with a neutral value and a failure flag, and then every
process raises. Only numpy and vtkmodules are imported (no pyvista), so this
runs in ParaView's Python too; with no controller, or one process, nothing is
exchanged.
"""

from __future__ import annotations

from functools import partial

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
from vtkmodules.vtkCommonDataModel import (vtkCellArray, vtkDataSet, vtkDataSetAttributes,
                                           vtkPolyData)
from vtkmodules.vtkFiltersCore import vtkAppendPolyData
from vtkmodules.vtkParallelCore import vtkCommunicator

from ._checks import as_flag, as_points, as_uv
from .bvh import MeshArrays
from .camera import hidden
from .camerafile import to_camera
from .meshdata import (Surface, as_polydata, bounds, cells_of, drop_ghost_cells, ghost_levels,
                       lowest_of_cells, merged_points, owned_points, query_array)
from .names import (CELL_IDS, CORNER_IDS, DISTANCE, HANDEDNESS, NORMALS, ORIGINAL_IDS,
                    QUERY_IDS, SURFACE_HITS, TCOORDS, VALID_MASK, VISIBLE)
from .ops import scalar_range, uv_area_totals
from .ops.bake import PIECES
from .probe import SAME_POINT
from .uv import (axial_extent, centroid, centroid_sums, cube_box, fit_plane, plane_extent,
                  plane_moments, plane_points)


_TAG = 2804  # of the meshes pvtexmap's filters send each other
_ARRAYS_TAG = 2805  # of the queries and answers they exchange (Ranks.send_arrays)
# what a process's failure may be (an operation's own checks, a missing optional extra):
# every process raises after taking part
_SHARED = (ValueError, TypeError, ImportError)
_OWNER = "pvtexmap owner"  # a gathered cell's process, carried through the operation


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

    @property
    def rank(self):
        """This process's number, 0 to ``size - 1``."""
        return self._controller.GetLocalProcessId() if self.parallel else 0

    def send(self, mesh, to):
        """Send a vtkPolyData to process ``to`` (which calls :meth:`receive`)."""
        self._controller.Send(mesh, int(to), _TAG)

    def receive(self, source):
        """The vtkPolyData process ``source`` sends (with :meth:`send`)."""
        return self._controller.ReceiveDataObject(int(source), _TAG)

    def send_arrays(self, arrays, to):
        """Send ``{name: numeric array}`` to process ``to`` (which calls
        :meth:`receive_arrays`) bit for bit: as their bytes, since MPI's marshalling of a
        data object (VTK 9.2's) keeps 11 digits of a float64 array (and drops an empty
        one: each goes with one byte more)."""
        carrier = vtkPolyData()
        for name, values in arrays.items():
            values = np.ascontiguousarray(values)
            shape = ",".join(map(str, values.shape))
            carrier.GetFieldData().AddArray(_named(
                np.append(values.reshape(-1).view(np.uint8), np.uint8(0)),
                f"{name}|{values.dtype.name}|{shape}"))
        self._controller.Send(carrier, int(to), _ARRAYS_TAG)

    def receive_arrays(self, source):
        """The arrays process ``source`` sends (with :meth:`send_arrays`), by name."""
        data = self._controller.ReceiveDataObject(int(source), _ARRAYS_TAG).GetFieldData()
        found = {}
        for index in range(data.GetNumberOfArrays()):
            name, dtype, shape = data.GetArrayName(index).rsplit("|", 2)
            found[name] = np.ascontiguousarray(vtk_to_numpy(data.GetArray(index))[:-1]).view(
                dtype).reshape([int(side) for side in shape.split(",") if side])
        return found

    def pairs(self):
        """Every pair ``(first, second)`` of processes this one is in, first < second, in
        the one order all processes take them: each process meeting its pairs in that
        order, exchanges of blocking sends and receives never wait on each other."""
        return [(first, second) for first in range(self.size)
                for second in range(first + 1, self.size) if self.rank in (first, second)]

    def max(self, part, neutral):
        """The elementwise maximum of ``part()`` over the processes (a float64 array).

        ``part`` is called here, so that a ``ValueError``, ``TypeError`` or
        ``ImportError`` it raises is raised only after this process has taken part (with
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
        except _SHARED as raised:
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


def gathered(run, mesh, ranks, why, *, scatter=True, ghosts=0):
    """``run(whole)`` on the whole mesh in one process, and this process's cells of it.

    For the operations that need the whole connected surface. Every process
    takes part. The cells each piece owns (its ghost cells left out) go to
    process 0, which joins them into one mesh: a point that pieces share is
    one point where the copies' point GlobalIds (without GlobalIds on every
    piece: their positions), texture coordinates and tangent handedness agree,
    so that the copies a seam split stay apart. Points and cells come in the
    order of their GlobalIds, so a mesh cut into pieces is gathered as the
    mesh it was cut from. Process 0 runs ``run`` on it and sends every process
    the cells of the result that came from (or, for new cells, were made
    from) its own cells, with the points they use, and the ``ghosts``
    layers of ghost cells around them it asks for (marked as VTK marks them);
    their ``vtkOriginalPointIds`` index that process's input. A mesh that one
    process holds (the others empty) is run there as it is. Process 0 holds
    the whole mesh and the whole result at once: the memory of one process
    running the operation on the whole mesh, plus the pieces it receives.

    Parameters
    ----------
    run : callable
        ``run(mesh)`` -> vtkPolyData (or anything, with ``scatter=False``).
    mesh : vtkPolyData
        This process's piece (may be empty).
    ranks : Ranks
    why : str
        Why the operation needs the whole mesh, for the error below.
    scatter : bool, default: True
        False for an operation without an output mesh (a writer): then
        ``run``'s result is returned where it ran, None elsewhere.
    ghosts : int, default: 0
        The layers of ghost cells this process's output is to have.

    Returns
    -------
    vtkPolyData or None
        This process's cells of the result; None where it holds none.

    Raises
    ------
    ValueError
        On every process: without point GlobalIds, a piece has points that
        its positions and texture coordinates do not tell apart (GlobalIds
        are needed); or ``run`` failed (its own error where it ran).
    """
    has_points = mesh.GetNumberOfPoints() > 0
    lacking = has_points and mesh.GetPointData().GetGlobalIds() is None

    def part():  # who holds points and asks for which ghost levels, who has no GlobalIds,
        # whose points need them
        keys = _keys(drop_ghost_cells(mesh), by_ids=False) if has_points else np.zeros((0, 1))
        here = np.arange(ranks.size) == ranks.rank
        return [*(here * has_points), *(here * ghosts), lacking,
                np.unique(keys, axis=0).shape[0] < keys.shape[0]]

    held = ranks.sum(part, np.zeros(2 * ranks.size + 2))
    holders, levels = np.flatnonzero(held[:ranks.size]), held[ranks.size:-2].astype(int)
    by_ids = not held[-2]
    if holders.size > 1 and not by_ids and held[-1]:
        raise ValueError(
            f"the mesh is split across {holders.size} of {ranks.size} processes, and {why}, "
            "so its pieces are joined at the points they share, which without point "
            "GlobalIds are told apart by their positions and texture coordinates, and here "
            "some are not; put ParaView's GenerateGlobalIds filter (vtkGenerateGlobalIds) "
            "before this filter")
    if holders.size == 0:
        return None
    root = holders[0] if holders.size == 1 else 0
    if holders.size > 1:
        piece = _owned(mesh, ranks.rank, by_ids=by_ids)
        if ranks.rank == root:
            pieces = [piece if rank == root else ranks.receive(rank) for rank in holders]
        elif has_points:
            ranks.send(piece, root)
    made = {}

    def part():  # on process 0, where a failure is every process's
        if ranks.rank == root:
            made["whole"] = mesh if holders.size == 1 else _joined(pieces, by_ids=by_ids)
            made["result"] = run(made["whole"])
        return [0.0]

    ranks.sum(part, [0.0])
    if not scatter or holders.size == 1:
        return made.get("result")
    mine = None
    if ranks.rank == root:
        result = made["result"]
        owner = vtk_to_numpy(result.GetCellData().GetArray(_OWNER))
        keys = _keys(made["whole"], by_ids=by_ids)
        if levels.any():  # a point is its lowest owning process's, as ghost cells see it
            result.GetPointData().AddArray(_named(lowest_of_cells(result, owner), _OWNER))
        for rank in holders:
            share = _share(_with_ghosts(result, owner, rank, levels[rank]), keys)
            if rank == root:
                mine = share
            else:
                ranks.send(share, rank)
    elif has_points:
        mine = ranks.receive(root)
    return None if mine is None else _localized(mine, _keys(mesh, by_ids=by_ids))


def distributed(parallel, run, values, mesh, ranks):
    """An operation of MPI policy "distributed" on this process's piece (may be empty),
    every process taking part: the hook :data:`DISTRIBUTE` names by ``parallel.reduce``
    runs ``run(piece, **changed)`` (the operation with some of its option ``values``
    changed) and exchanges the queries the piece cannot answer alone with the other
    processes. Returns this process's result, None for an empty piece."""
    return DISTRIBUTE[parallel.reduce](run, values, mesh, ranks)


def _occlusion(run, values, mesh, ranks):
    """project on a piece, its points hidden by any piece of the mesh.

    The piece is projected without occlusion; the points the camera would
    see send their rays (their positions: the camera's centre is every
    process's) to every other process, which tests them against its own
    triangles (as :func:`pvtexmap.camera.hidden`, with the tolerance of the
    whole mesh's bounding box that one process takes) and sends back a flag
    per ray. A point hidden on any piece is hidden: the nearest hit over the
    pieces is the whole mesh's nearest hit, so the flags are one process's.
    Memory: a piece, its rays and one other process's rays at a time.
    """
    made = {}

    def part():  # a failure (a bad camera) is every process's
        if mesh.GetNumberOfPoints():
            made["result"] = run(mesh, occlusion=False)
        if as_flag(values["occlusion"], "occlusion"):
            made["center"] = to_camera(values["camera"], image_size=values["image_size"]).center
        return [0.0]

    ranks.sum(part, [0.0])
    result, center = made.get("result"), made.get("center")
    box = None if center is None else whole_bounds(mesh, ranks)
    if box is None:
        return result
    tolerance = 1e-6 * float(np.linalg.norm(box[1] - box[0]))
    visible, origins, occluders = np.zeros(0, np.uint8), np.zeros((0, 3)), None
    if result is not None:
        surface = Surface(mesh)
        occluders = MeshArrays(surface.points, surface.triangles, None)
        visible = vtk_to_numpy(result.GetPointData().GetArray(VISIBLE))
        origins = np.asarray(surface.points, np.float64)[visible > 0]

    def test(points):
        if occluders is None:
            return np.zeros(len(points), np.uint8)
        return hidden(points, center, occluders, tolerance=tolerance).astype(np.uint8)

    flags = test(origins)
    for answer in _asked(ranks, origins, lambda theirs: {VISIBLE: test(theirs)}).values():
        flags |= answer[VISIBLE]
    if result is not None:
        visible[np.flatnonzero(visible)[flags > 0]] = 0
        result.GetPointData().GetArray(VISIBLE).Modified()
    return result


def _asked(ranks, queries, answer):
    """Every other process's answer to this process's ``queries`` (a (K, C) array), by
    process: each process sends its queries to every other, which answers them from its
    own piece with ``answer(theirs)``, ``{name: array}``, all bit for bit
    (:meth:`Ranks.send_arrays`). Taken in the order of :meth:`Ranks.pairs`, so no exchange
    waits on another. Memory: this process's queries and one other process's queries and
    answer at a time."""
    answers = {}
    for first, second in ranks.pairs():
        other = second if ranks.rank == first else first
        if ranks.rank == first:
            ranks.send_arrays({_OWNER: queries}, other)
            theirs = ranks.receive_arrays(other)[_OWNER]
            ranks.send_arrays(answer(theirs), other)
            answers[other] = ranks.receive_arrays(other)
        else:
            theirs = ranks.receive_arrays(other)[_OWNER]
            ranks.send_arrays({_OWNER: queries}, other)
            mine = answer(theirs)
            answers[other] = ranks.receive_arrays(other)
            ranks.send_arrays(mine, other)
    return answers


def _probed_everywhere(run, mesh, ranks, queries, changed):
    """A probe's answers to this process's queries from every piece of the mesh, in
    process order (None for a process without a piece), every process taking part.

    ``queries()`` gives this process's queries, checked (so a bad one fails here,
    on every process, and never in another's answer); each piece's own cells
    (its ghost cells are another's) answer with ``run(piece, **changed(asked))``,
    their "Cell Ids" and "Corner Ids" made the cell and point GlobalIds where the
    piece has them, so that they name the same cells on every process. An answer
    is its output's :func:`_columns`.
    """
    own = drop_ghost_cells(mesh)
    made = {}

    def answer(asked):
        if not len(asked):
            return {}
        found = run(own, **changed(asked))
        for name, ids in ((CELL_IDS, own.GetCellData().GetGlobalIds()),
                          (CORNER_IDS, own.GetPointData().GetGlobalIds())):
            if ids is not None:
                local = vtk_to_numpy(found.GetPointData().GetArray(name))
                local[local >= 0] = vtk_to_numpy(ids)[local[local >= 0]]
        return _columns(found)

    def part():  # a failure (a bad query, a bad option) is every process's
        made["queries"] = np.ascontiguousarray(queries())
        if own.GetNumberOfPoints():
            # with no queries of its own, one at the origin checks the options
            made["mine"] = answer(made["queries"] if len(made["queries"]) else
                                  np.zeros((1, made["queries"].shape[1])))
        return [0.0]

    ranks.sum(part, [0.0])
    answers = _asked(ranks, made["queries"], answer if "mine" in made else lambda asked: {})
    answers[ranks.rank] = made.get("mine")
    return made["queries"], [answers[rank] or None for rank in range(ranks.size)]


_POINTS = f"{_OWNER} points"  # the points among a probe output's columns
_ROLE = f"{_OWNER} role "  # + an attribute's number: the name of its active array


def _columns(mesh):
    """A probe's output (one vertex per point) as ``{name: array}``: its points, its point
    arrays and the names of its active ones, to be sent (:meth:`Ranks.send_arrays`) and
    taken rows of (:func:`_vertex_rows`)."""
    data = mesh.GetPointData()
    columns = {_POINTS: vtk_to_numpy(mesh.GetPoints().GetData())}
    for index in range(data.GetNumberOfArrays()):
        if data.GetArray(index) is not None:
            columns[data.GetArrayName(index)] = vtk_to_numpy(data.GetArray(index))
    for role in range(vtkDataSetAttributes.NUM_ATTRIBUTES):
        active = data.GetAbstractAttribute(role)
        if active is not None and active.GetName() in columns:
            columns[f"{_ROLE}{role}"] = np.frombuffer(active.GetName().encode(), np.uint8)
    return columns


def _query_rows(value, name, tcoords):
    """A probe's queries on this process as :func:`pvtexmap.meshdata.query_array` gives
    them (none for an empty piece of the query mesh), checked finite."""
    if isinstance(value, vtkDataSet) and value.GetNumberOfPoints() == 0:
        return np.zeros((0, 2 if tcoords else 3))
    rows = query_array(value, name, tcoords=tcoords)
    if tcoords:
        as_uv(rows)
    else:
        as_points(rows, name)
    return rows


def _nearest(run, values, mesh, ranks):
    """locate on a piece: each of its queries' closest point over every piece of the mesh.

    Each process sends its points to every other, which locates them on its
    own cells (:func:`_probed_everywhere`); the nearest found wins, a tie of
    distance going to the lower global cell id (without cell GlobalIds, to
    the lower process), as one process's tie goes to the lower triangle: a
    mesh whose cell GlobalIds follow its cells gives one process's output bit
    for bit. Memory: a piece's queries, and one answer per process for them.
    """
    queries, found = _probed_everywhere(
        run, mesh, ranks, lambda: _query_rows(values["points"], "points", False),
        lambda asked: {"points": asked})
    found = [piece for piece in found if piece is not None]
    if not len(queries):
        return vtkPolyData()
    if not found:  # no process holds a piece: the empty input
        return None
    key = [(-piece[VALID_MASK].astype(np.int64), piece[DISTANCE], piece[CELL_IDS])
           for piece in found]
    pick = np.zeros(len(queries), np.int64)
    best = key[0]
    for index, (valid, distance, cell) in enumerate(key[1:], 1):
        better = (valid < best[0]) | ((valid == best[0]) & (
            (distance < best[1]) | ((distance == best[1]) & (cell < best[2]))))
        pick[better] = index
        best = tuple(np.where(better, new, old) for new, old in zip((valid, distance, cell), best))
    return _vertex_rows(found, pick * len(queries) + np.arange(len(queries)))


def _covering(run, values, mesh, ranks):
    """surface_points on a piece: its queries' surface points on every piece of the mesh.

    Each process sends its (u, v) to every other, which finds every surface
    point of them on its own cells (:func:`_probed_everywhere`); the hits of
    all pieces are taken in the order of their global cell ids (without cell
    GlobalIds, process by process), and a hit within
    :data:`pvtexmap.probe.SAME_POINT` of the whole mesh's diagonal of one taken
    before is the same surface point, as one process counts them: each query
    gets its first hit (with ``every``, all) and how many there are.
    """
    every = as_flag(values["every"], "every")
    queries, found = _probed_everywhere(
        run, mesh, ranks, lambda: _query_rows(values["uv"], "uv", True),
        lambda asked: {"uv": asked, "every": True})
    box = whole_bounds(mesh, ranks)
    found = [piece for piece in found if piece is not None]
    if not len(queries):
        return vtkPolyData()
    if not found:  # no process holds a piece: the empty input
        return None
    query, cells, points = (np.concatenate([piece[name] for piece in found])
                            for name in (QUERY_IDS, CELL_IDS, _POINTS))
    order = np.lexsort((np.arange(len(points)), cells, query))
    query = query[order]
    same2 = (SAME_POINT ** 2) * float(np.sum((box[1] - box[0]) ** 2))
    kept = np.ones(len(order), bool)
    starts = np.flatnonzero(np.diff(query, prepend=-1))
    for start, end in zip(starts, [*starts[1:], len(order)]):
        for row in range(start + 1, end):  # a query that several hits share
            taken = points[order[start:row][kept[start:row]]]
            kept[row] = not (((taken - points[order[row]]) ** 2).sum(axis=1) <= same2).any()
    order, query = order[kept], query[kept]
    hits = np.bincount(query, minlength=len(queries))
    if not every:
        first = np.full(len(queries), -1, np.int64)
        first[query[::-1]] = order[::-1]  # the first of each query's hits
        order, query = first, np.arange(len(queries))
    out = _vertex_rows(found, order)
    data = out.GetPointData()
    for name in (CELL_IDS, CORNER_IDS):
        vtk_to_numpy(data.GetArray(name))[order < 0] = -1
    vtk_to_numpy(data.GetArray(SURFACE_HITS))[:] = hits[query]
    vtk_to_numpy(data.GetArray(TCOORDS))[:] = np.asarray(queries, np.float64)[query]
    if not every:
        data.RemoveArray(QUERY_IDS)
    return out


def _vertex_rows(answers, rows):
    """The vertices ``rows`` of probe outputs (their :func:`_columns`), counted through
    ``answers`` one after another, as one new vtkPolyData with the point arrays every one
    has (their roles the first's); a row of -1 gets zeros."""
    rows = np.asarray(rows, np.int64)
    take, missing = np.maximum(rows, 0), rows < 0

    def stacked(name):
        values = np.concatenate([answer[name] for answer in answers])
        values = (values[take] if len(values) else
                  np.zeros((rows.size, *values.shape[1:]), values.dtype))
        values[missing] = 0
        return values

    out = vtkPolyData()
    points = vtkPoints()
    points.SetData(_named(stacked(_POINTS), "Points"))
    out.SetPoints(points)
    verts = vtkCellArray()
    verts.SetData(numpy_to_vtkIdTypeArray(np.arange(rows.size + 1, dtype=np.int64), deep=True),
                  numpy_to_vtkIdTypeArray(np.arange(rows.size, dtype=np.int64), deep=True))
    out.SetVerts(verts)
    first, data = answers[0], out.GetPointData()
    for name, values in first.items():
        if not name.startswith(_OWNER) and all(
                name in answer and answer[name].shape[1:] == values.shape[1:]
                for answer in answers):
            data.AddArray(_named(stacked(name), name))
    for role in range(vtkDataSetAttributes.NUM_ATTRIBUTES):
        if f"{_ROLE}{role}" in first:
            name = first[f"{_ROLE}{role}"].tobytes().decode()
            if data.GetArray(name) is not None:
                data.SetActiveAttribute(name, role)
    return out


# ---------------------------------------------------------------------------
# The ray bakes: the mesh on every process, each its own piece of the detailed
# mesh, the nearest hit over the pieces
# ---------------------------------------------------------------------------

_CHUNK = 1 << 20  # values per reduction: a large image's buffers stay a few MB


def _everywhere(mesh, ranks, why):
    """The whole mesh on every process (None everywhere when no process has a point),
    every process taking part: :func:`gathered` into one process (so ``why`` and its
    errors are the gathered ones), which sends it to the others. Memory: the whole
    mesh on every process."""
    whole = gathered(lambda joined_mesh: joined_mesh, mesh, ranks, why, scatter=False)
    root = int(ranks.max(lambda: [-1 if whole is None else ranks.rank], [-1.0])[0])
    if root < 0:
        return None
    if ranks.rank != root:
        return ranks.receive(root)
    if whole is not mesh:  # joined here: without the marks of the pieces' processes
        whole.GetCellData().RemoveArray(_OWNER)
    for other in range(ranks.size):
        if other != root:
            ranks.send(whole, other)
    return whole


class _Pieces:
    """What a ray bake on this process's piece of a detailed mesh asks of the other
    pieces (:data:`pvtexmap.ops.bake.PIECES` while it runs).

    Every texel's ray is cast at every piece, and the nearest hit wins: the
    smallest ``|t|``, a tie going to the lower whole-mesh cell id (as one process
    takes the lower triangle of a mesh whose cells come in the order of their
    GlobalIds), and where no piece has a hit, the lowest process (every process
    baked the same fallback). Each reduction goes in parts of :data:`_CHUNK`
    values and starts where the processes :meth:`meet`.
    """

    def __init__(self, ranks, surface, global_ids, corners):
        self._ranks, self._global_ids = ranks, global_ids
        self.surface, self.corners = surface, corners
        self.told = False  # whether every process knows of a failure (and raises)

    def meet(self):
        """Where the processes meet before each reduction: one that failed meets the
        others here with its failure, and then every process raises."""
        try:
            self._ranks.sum(lambda: [0.0], [0.0])
        except _SHARED:
            self.told = True
            raise

    def cell_id(self, triangles):
        """The whole mesh's cell id of each of the piece's ``triangles`` (rows of its
        Surface): the cell GlobalIds, or without them (the mesh in one process) the rows."""
        rows = np.maximum(np.asarray(triangles), 0)
        if self._global_ids is None:
            return rows
        return self._global_ids[self.surface.cell_of_triangle(rows)]

    def nearest(self, distance, triangle):
        """(K,) bool: the texels whose nearest hit over the pieces is this piece's, given
        each texel's ``|t|`` (K,) and triangle (K,) here (-1 and +inf: none)."""
        self.meet()
        distance, triangle = np.asarray(distance, np.float64), np.asarray(triangle)
        size, rank = float(self._ranks.size), float(self._ranks.rank)
        won = np.empty(distance.size, bool)
        for start in range(0, distance.size, _CHUNK):  # the minima as maxima of negatives
            part, hit = distance[start:start + _CHUNK], triangle[start:start + _CHUNK]
            nearest = part == -self._max(-part)
            key = np.where(hit >= 0, self.cell_id(hit) * size + rank, rank)
            key = np.where(nearest, key, np.inf)
            won[start:start + _CHUNK] = key == -self._max(-key)
        return won

    def merged(self, values, won):
        """``values`` (one row per texel, any shape after; an array of the caller's, which
        is overwritten) with each texel's row from the process that ``won`` it (each
        process's :meth:`nearest`): exact for every dtype that float64 holds exactly."""
        self.meet()
        values = np.asarray(values)
        rows = values.reshape(won.size, -1)
        step = max(1, _CHUNK // max(rows.shape[1], 1))
        for start in range(0, won.size, step):
            rows[start:start + step] = self._max(
                np.where(won[start:start + step, None], rows[start:start + step], -np.inf))
        return rows.reshape(values.shape)

    def _max(self, values):
        """The elementwise maximum over the processes of (at most :data:`_CHUNK`)
        ``values``, float64."""
        return self._ranks.max(lambda: values, values).reshape(values.shape)


def _rays(run, values, mesh, ranks):
    """A ray bake on the whole mesh (gathered onto every process) and this process's
    piece of the detailed mesh (``values["high"]``, or the mesh's own piece for a bake of
    itself), which never leaves it; the nearest hit over the pieces wins (:class:`_Pieces`),
    so every process returns one process's image. A piece with no cells takes part with
    a stand-in that no ray meets. Memory: the whole mesh and a piece of the detailed one,
    the image's arrays, and reductions of :data:`_CHUNK` values.
    """
    low = _everywhere(mesh, ranks, "every texel's ray starts on it")
    detailed = values.get("high")
    detailed = drop_ghost_cells(mesh if detailed is None else detailed)
    holds = detailed.GetNumberOfPolys() + detailed.GetNumberOfStrips() > 0
    cell_ids = detailed.GetCellData().GetGlobalIds()
    count, lacking = ranks.sum(lambda: [holds, holds and cell_ids is None], [0.0, 0.0])
    box = whole_bounds(detailed, ranks)
    if count > 1 and lacking:
        raise ValueError(
            f"the detailed mesh is split across {int(count)} of {ranks.size} processes, and "
            "each texel's ray takes the nearest hit over the pieces, a tie going to the "
            "lower cell GlobalId, which some pieces have none of; put ParaView's "
            "GenerateGlobalIds filter (vtkGenerateGlobalIds) before this filter")
    if low is None or count == 0:  # nothing to bake, or nothing to look for (its error)
        return None if low is None else run(low)
    if not holds:
        detailed = _stand_in(box[0])
    elif cell_ids is not None and (np.diff(vtk_to_numpy(cell_ids)) < 0).any():
        # in the order of their GlobalIds, so that a tie within the piece goes the same way
        detailed = merged_points(detailed, np.arange(detailed.GetNumberOfPoints())[:, None])
    pieces = _Pieces(ranks, Surface(detailed), None if not holds or cell_ids is None else
                     vtk_to_numpy(detailed.GetCellData().GetGlobalIds()), np.stack(box))
    token = PIECES.set(pieces)
    try:
        result = run(low)
    except _SHARED as error:
        if not pieces.told:  # its own: the others meet it where they meet next, and raise
            ranks.sum(partial(_raised, error), [0.0])
        raise
    finally:
        PIECES.reset(token)
    pieces.meet()  # where a failure after the last reduction is met
    return result


def _raised(error):
    raise error


def _stand_in(corner):
    """A piece no ray meets: one triangle of no area at ``corner``, normal +z."""
    piece = vtkPolyData()
    points = vtkPoints()
    points.SetData(_named(np.tile(np.asarray(corner, np.float64), (3, 1)), "Points"))
    piece.SetPoints(points)
    polys = vtkCellArray()
    polys.SetData(numpy_to_vtkIdTypeArray(np.array([0, 3], np.int64), deep=True),
                  numpy_to_vtkIdTypeArray(np.arange(3, dtype=np.int64), deep=True))
    piece.SetPolys(polys)
    piece.GetPointData().SetNormals(_named(np.tile([0.0, 0.0, 1.0], (3, 1)), NORMALS))
    return piece


def joined(pieces):
    """The whole mesh that :func:`gathered` makes of the pieces (one per process).

    Examples
    --------
    >>> from vtkmodules.vtkFiltersSources import vtkPlaneSource
    >>> from pvtexmap.meshdata import cells_of
    >>> from pvtexmap.parallel import joined
    >>> plane = vtkPlaneSource()
    >>> plane.SetResolution(2, 1)
    >>> _ = plane.Update()
    >>> halves = [cells_of(plane.GetOutput(), [True, False]),
    ...           cells_of(plane.GetOutput(), [False, True])]
    >>> [half.GetNumberOfPoints() for half in halves], joined(halves).GetNumberOfPoints()
    ([4, 4], 6)
    """
    by_ids = all(piece.GetPointData().GetGlobalIds() is not None for piece in pieces)
    whole = _joined([_owned(piece, rank, by_ids=by_ids) for rank, piece in enumerate(pieces)],
                    by_ids=by_ids)
    whole.GetCellData().RemoveArray(_OWNER)
    return whole


def _keys(mesh, *, by_ids):
    """(N, K) float64: what tells a point from another across the pieces (its GlobalId or its
    position, its texture coordinates and its tangent handedness)."""
    data = mesh.GetPointData()
    columns = [vtk_to_numpy(data.GetGlobalIds()).reshape(-1, 1) if by_ids
               else vtk_to_numpy(mesh.GetPoints().GetData())]
    for array in (data.GetTCoords(), data.GetArray(HANDEDNESS)):
        if array is not None:
            columns.append(vtk_to_numpy(array).reshape(mesh.GetNumberOfPoints(), -1))
    return np.concatenate([np.asarray(c, np.float64) for c in columns], axis=1)


def _owned(mesh, rank, *, by_ids):
    """A piece's own cells, marked with its process ``rank``, to be gathered."""
    piece = vtkPolyData()
    piece.ShallowCopy(drop_ghost_cells(mesh))
    owner = numpy_to_vtk(np.full(piece.GetNumberOfCells(), rank, np.int32), deep=True)
    owner.SetName(_OWNER)
    piece.GetCellData().AddArray(owner)
    ids = piece.GetPointData().GetGlobalIds()
    if not by_ids and ids is not None:  # another piece has none: positions join them all
        piece.GetPointData().RemoveArray(ids.GetName())
    for data in (piece.GetPointData(), piece.GetCellData()):
        _numpy_classes(data)
    return piece


def _numpy_classes(data):
    """Every numeric array of ``data`` as the VTK class its numpy type makes (a
    vtkIdTypeArray for int64, ...): pieces append only the arrays whose classes agree,
    and readers and filters make an int64 array of either class."""
    roles = {role: data.GetAbstractAttribute(role) for role in
             range(vtkDataSetAttributes.NUM_ATTRIBUTES)}
    for index in range(data.GetNumberOfArrays()):
        array = data.GetArray(index)
        if array is not None and array.GetName():
            data.AddArray(_named(vtk_to_numpy(array), array.GetName()))  # replaces it
    for role, array in roles.items():
        if array is not None and array.GetName():
            data.SetActiveAttribute(array.GetName(), role)


def _joined(pieces, *, by_ids):
    """The pieces appended, their shared points made one, without the marks of pieces
    (ghost arrays) and without the ids that index each piece's own input."""
    append = vtkAppendPolyData()
    for piece in pieces:
        append.AddInputData(piece)
    append.Update()
    appended = append.GetOutput()
    whole = merged_points(appended, _keys(appended, by_ids=by_ids))
    for data in (whole.GetPointData(), whole.GetCellData()):
        data.RemoveArray(vtkDataSetAttributes.GhostArrayName())
    whole.GetPointData().RemoveArray(ORIGINAL_IDS)
    return whole


def _with_ghosts(result, owner, rank, levels):
    """The cells of ``result`` process ``rank`` owns, and ``levels`` layers of ghost cells."""
    level = ghost_levels(result, owner == rank, levels)
    piece = cells_of(result, level >= 0)
    if levels:
        marks = np.where(level[level >= 0] > 0, vtkDataSetAttributes.DUPLICATECELL, 0)
        piece.GetCellData().AddArray(_named(marks.astype(np.uint8),
                                            vtkDataSetAttributes.GhostArrayName()))
        point_owner = vtk_to_numpy(piece.GetPointData().GetArray(_OWNER))
        marks = np.where(point_owner != rank, vtkDataSetAttributes.DUPLICATEPOINT, 0)
        piece.GetPointData().RemoveArray(_OWNER)
        piece.GetPointData().AddArray(_named(marks.astype(np.uint8),
                                             vtkDataSetAttributes.GhostArrayName()))
    return piece


def _share(piece, keys):
    """A process's cells of the result, its ``vtkOriginalPointIds`` (indices into the
    gathered mesh) made rows of ``keys``, the gathered points' keys (a process finds its
    own points by them: :func:`_localized`)."""
    piece.GetCellData().RemoveArray(_OWNER)
    original = piece.GetPointData().GetArray(ORIGINAL_IDS)
    if original is not None:
        ids = vtk_to_numpy(original)
        rows = np.full((ids.size, keys.shape[1]), np.nan)
        rows[ids >= 0] = keys[ids[ids >= 0]]
        piece.GetFieldData().AddArray(_named(rows, _OWNER))
    return piece


def _localized(piece, keys):
    """``piece`` with its ``vtkOriginalPointIds`` as indices into this process's input,
    whose points' keys are ``keys``."""
    sent = piece.GetFieldData().GetArray(_OWNER)
    if sent is None:
        return piece
    piece.GetFieldData().RemoveArray(_OWNER)
    ids = vtk_to_numpy(piece.GetPointData().GetArray(ORIGINAL_IDS))
    rows = vtk_to_numpy(sent).reshape(ids.size, -1)
    if rows.shape[1] != keys.shape[1]:  # pieces with other arrays: no input point is known
        ids[:] = -1
        return piece
    known, index = np.unique(keys, axis=0, return_index=True)
    found = np.flatnonzero(~np.isnan(rows).any(axis=1))
    at = np.minimum(_rows_in(known, rows[found]), len(known) - 1)
    same = (known[at] == rows[found]).all(axis=1)
    ids[found] = np.where(same, index[at], -1)
    return piece


def _rows_in(sorted_rows, rows):
    """The index in ``sorted_rows`` (unique, lexicographically sorted) of each of ``rows``."""
    view = np.dtype([(f"c{i}", np.float64) for i in range(sorted_rows.shape[1])])
    table = np.ascontiguousarray(sorted_rows).view(view).ravel()
    return np.searchsorted(table, np.ascontiguousarray(rows).view(view).ravel())


def _named(values, name):
    array = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
    array.SetName(name)
    return array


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


# the hooks of the policy "distributed", by the table's Parallel.reduce
DISTRIBUTE = {"occlusion": _occlusion, "nearest": _nearest, "covering": _covering,
              "rays": _rays}

REDUCE = {"plane": _plane, "center": _center, "cylinder": _cylinder, "cube": _cube,
          "uv_scale": _uv_scale, "bounds": _bounds, "clim": _clim}
# when a reduction that asks for a ghost level (Parallel.ghosts) needs it: while it computes
_GHOSTS_WHILE = {"plane": _fitting}


# what a filter's docstring says of each MPI policy
_SAID = {
    "local": "Under MPI each piece runs on its own.",
    "reduced": "Under MPI its defaults are the whole mesh's, reduced over every piece.",
    "ghosts": "Under MPI it asks for one more ghost level and drops it again (without one, "
              "{why}).",
    "gathered": "Under MPI the cells each piece owns are gathered into process 0 ({why}), "
                "which runs it on the whole mesh.",
    "distributed": "Under MPI each piece runs it and sends what another piece may decide "
                   "(a point's occlusion ray, a point to locate) to the other processes, "
                   "which answer from their own pieces: the queries travel, never the "
                   "pieces, and N processes give what one gives.",
    "whole": "Under MPI the mesh must be in one process (the others empty): {why}.",
    # the distributed bakes: their hits are reduced, and no query travels
    "rays": "Under MPI the mesh (the small one) is gathered onto every process, and each "
            "process casts every texel's ray at its own piece of the detailed mesh, which "
            "never leaves it: the nearest hit over the pieces wins (a tie of distance going "
            "to the lower cell GlobalId), with that piece's values, so N processes give "
            "one process's image bit for bit, whole on every process.",
}


def described(parallel, output):
    """What a split mesh gets under the MPI policy ``parallel`` (a
    :class:`pvtexmap.operations.Parallel`) of an operation whose output is ``output``
    ("mesh", "image" or "file"), as a filter's docstring says it."""
    text = _SAID["rays" if parallel.reduce == "rays" else parallel.policy].format(
        why=parallel.why)
    if parallel.policy == "distributed":
        text += (f" It asks for one more ghost level and drops it again (without one, "
                 f"{parallel.why})." if parallel.ghosts else
                 f" Another piece may decide: {parallel.why}.")
    elif parallel.ghosts:
        text += f" It asks for a ghost level while it computes them; without one, {parallel.why}."
    if parallel.policy == "gathered" and output == "mesh":
        text += (" Each piece's output is its own cells of the result, and the ghost levels "
                 "asked for (made from the result).")
    return text


def ghosts_upstream(parallel, values, levels):
    """The ghost levels an operation of MPI policy ``parallel`` asks its input for when its
    output is asked for ``levels``, given its option ``values``: one more for the
    triangles around the points of the last level; one while a reduction needs the ghost
    marks that any level brings; none for a gathered one, which makes the ghost cells it
    gives."""
    if wants_ghost_level(parallel, values):
        return levels + 1 if parallel.policy in ("ghosts", "distributed") else max(levels, 1)
    return 0 if parallel.policy == "gathered" else levels


def wants_ghost_level(parallel, values):
    """Whether an operation of MPI policy ``parallel`` (a :class:`pvtexmap.operations.Parallel`)
    asks for a ghost level, given its option ``values``."""
    if parallel.policy == "distributed":
        return parallel.ghosts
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
