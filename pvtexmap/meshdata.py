"""The data boundary for meshes: a ``vtkPolyData`` as arrays and arrays as a new one.

It turns a ``vtkPolyData`` into numpy arrays (:class:`Surface`) and arrays back
into a new ``vtkPolyData`` (:meth:`Surface.output`). When points are split it
carries every point-data array over to the copies (but the global ids) and
records ``vtkOriginalPointIds``; cell data, verts and lines pass through. The
pieces of a mesh split across processes have helpers of their own (bounds,
owned points, dropping ghost layers). The input is
never modified. Only numpy and vtkmodules are imported here (no pyvista), so
the VTK filters work in ParaView's Python too. Images have a boundary of their
own, :mod:`pvtexmap.imagedata`.
"""

from __future__ import annotations

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.util.vtkConstants import VTK_DOUBLE, VTK_FLOAT
from vtkmodules.vtkCommonCore import vtkIdList, vtkPoints
from vtkmodules.vtkCommonDataModel import (
    vtkCellArray,
    vtkDataSet,
    vtkDataSetAttributes,
    vtkPolyData,
)
from vtkmodules.vtkFiltersCore import vtkAppendPolyData, vtkQuadricDecimation, vtkTriangleFilter

from . import _kernels
from ._checks import OPTION, OptionError, OptionTypeError, as_name, uv_problem
from .memory import empty
from .names import ORIGINAL_IDS
from .seams import blend_rows, extend_rows

_CELL_IDS = "__pvtexmap_cell_ids"
_ROLES = {"tcoords": vtkDataSetAttributes.TCOORDS, "normals": vtkDataSetAttributes.NORMALS,
          "tangents": vtkDataSetAttributes.TANGENTS, "scalars": vtkDataSetAttributes.SCALARS}


def as_polydata(mesh):
    """Return ``mesh`` if it is a ``vtkPolyData``; otherwise say what to do."""
    if isinstance(mesh, vtkPolyData):
        return mesh
    if isinstance(mesh, vtkDataSet):
        raise OptionTypeError(
            f"pvtexmap works on surface meshes (PolyData), got {type(mesh).__name__}",
            advice="surface")
    raise TypeError(
        f"expected a pyvista.PolyData or vtkPolyData, got {type(mesh).__name__}"
    )


def leaves(multiblock, path=()):
    """(path, block) of every dataset of a ``vtkMultiBlockDataSet``, nested ones included:
    ``path`` the block indices down to it."""
    found = []
    for index in range(multiblock.GetNumberOfBlocks()):
        block = multiblock.GetBlock(index)
        if block is None:
            continue
        if hasattr(block, "GetNumberOfBlocks"):
            found.extend(leaves(block, (*path, index)))
        else:
            found.append(((*path, index), block))
    return found


def mesh_list(meshes):
    """The meshes of a list, tuple or ``vtkMultiBlockDataSet`` (its datasets, nested ones
    included), each checked to be a ``vtkPolyData``; None for one ``vtkPolyData``."""
    if isinstance(meshes, vtkPolyData):
        return None
    if hasattr(meshes, "GetNumberOfBlocks"):
        blocks = [block for _, block in leaves(meshes)]
    else:
        if not isinstance(meshes, (list, tuple)):
            as_polydata(meshes)  # raises, saying what was expected
        blocks = list(meshes)
    if not blocks:
        raise ValueError("no meshes given; give a list of PolyData (or a MultiBlock of them)")
    for k, block in enumerate(blocks):
        try:
            as_polydata(block)
        except TypeError as error:
            raise TypeError(f"mesh {k} of the list: {error}") from None
    return blocks


def joined(meshes, *, part_ids=None):
    """One ``vtkPolyData`` of several that share one UV atlas (what
    :func:`pvtexmap.atlas_many` makes), to bake one image for all of them or write them
    to one file.

    ``meshes`` is a ``vtkPolyData`` (returned as it is) or what :func:`mesh_list`
    takes. The result holds every mesh's points and cells, in order, and the point and
    cell arrays that all of them have (``vtkAppendPolyData``'s rule); the meshes'
    texture coordinates are taken as they are, so charts of different meshes must not
    overlap. With ``part_ids`` (a name), the cells of the ``k``-th mesh get ``k`` in
    that int32 cell array. The inputs are not modified.
    """
    blocks = mesh_list(meshes)
    if blocks is None:
        return meshes
    names = {None if block.GetPointData().GetTCoords() is None
             else block.GetPointData().GetTCoords().GetName() for block in blocks}
    if len(names) > 1:
        raise ValueError(
            "the meshes' active texture coordinates differ "
            f"({', '.join(sorted(repr(n) for n in names))}); give every mesh the same active "
            "set, as pvtexmap.atlas_many does")
    append = vtkAppendPolyData()
    for block in blocks:
        append.AddInputData(block)
    append.Update()
    out = vtkPolyData()
    out.ShallowCopy(append.GetOutput())
    if part_ids is not None:
        counts = [block.GetNumberOfCells() for block in blocks]
        out.GetCellData().AddArray(_to_vtk(np.repeat(np.arange(len(blocks), dtype=np.int32),
                                                     counts), part_ids))
    return out


def _to_vtk(array, name):
    array = np.ascontiguousarray(array)
    vtk_array = numpy_to_vtk(array, deep=False)
    vtk_array.SetName(name)
    return vtk_array


def _cell_array(offsets, connectivity):
    """A vtkCellArray on these numpy arrays (both int32 or both int64), without a copy.

    VTK 9.2's ``vtkCellArray.SetData`` shares the buffers of the arrays it is
    given but not the arrays, and ``numpy_to_vtk`` ties the numpy memory to the
    array it made (newer VTK ties it to the buffer). So the arrays the cells
    keep, which their shallow copies share, hold the numpy arrays themselves:
    else the cells would point at freed memory (ParaView 5.11 aborted in the
    next vtkTriangleFilter).
    """
    offsets, connectivity = np.ascontiguousarray(offsets), np.ascontiguousarray(connectivity)
    cells = vtkCellArray()
    cells.SetData(_to_vtk(offsets, "offsets"), _to_vtk(connectivity, "connectivity"))
    cells.GetOffsetsArray()._numpy_reference = offsets
    cells.GetConnectivityArray()._numpy_reference = connectivity
    return cells


def _id_dtype(ids):
    """The dtype a vtkCellArray stores ``ids`` in: theirs if int32 or int64, else int64."""
    return ids.dtype if ids.dtype in (np.int32, np.int64) else np.dtype(np.int64)


def _cells(triangles):
    """A vtkCellArray of triangles sharing the (int32 or int64) connectivity."""
    triangles = np.asarray(triangles)
    dtype = _id_dtype(triangles)
    conn = np.ascontiguousarray(triangles, dtype=dtype).reshape(-1)
    offsets = empty(conn.size // 3 + 1, dtype)
    _kernels.fill_range(offsets, 3)
    return _cell_array(offsets, conn)


def _take_rows(arr, np_arr, rows, n_keep):
    """``arr``'s first ``n_keep`` rows, then ``rows`` (``np_arr``: its numpy view, or None)."""
    if np_arr is not None and np_arr.shape[0] == n_keep:
        return _to_vtk(extend_rows(np_arr, rows), arr.GetName())
    if np_arr is not None:
        return _to_vtk(np.concatenate([np_arr[:n_keep], np_arr[rows]]), arr.GetName())
    # strings and other non-numeric arrays
    return _copy_tuples(arr, np.concatenate([np.arange(n_keep), rows]))


def _add_point_arrays(out, arrays):
    """Add ``(name, values, role)`` point arrays to ``out``, each made the active one of
    its role (when it has one)."""
    pd = out.GetPointData()
    for name, values, role in arrays:
        # added, then made active: SetTCoords and the like would remove the array
        # that had the role (another UV set, the user's scalars)
        pd.AddArray(_to_vtk(values, name))
        if role is not None:
            pd.SetActiveAttribute(name, _ROLES[role])


def _copy_tuples(arr, ids):
    """A new array of ``arr``'s tuples ``ids``, by VTK's own copy (any array type)."""
    new = arr.NewInstance()
    new.SetName(arr.GetName())
    new.SetNumberOfComponents(arr.GetNumberOfComponents())
    src = vtkIdList()
    dst = vtkIdList()
    for j, k in enumerate(np.asarray(ids).tolist()):
        src.InsertNextId(k)
        dst.InsertNextId(j)
    new.InsertTuples(dst, src, arr)
    return new


def _take(attributes, rows, n_keep, weights=None, *, global_ids=True):
    """New attributes: the first ``n_keep`` rows as they are, then ``rows``.

    With ``weights`` (R, K) and ``rows`` (R, K), row ``j`` is instead
    ``sum_k weights[j, k] * value[rows[j, k]]`` for float arrays, and the row of
    the largest weight for the others (ids, labels, strings).

    ``global_ids=False`` leaves the active global ids out, for rows that may
    repeat (VTK's rule for filters that make new points or cells): a global id
    names one point or cell, and ParaView's ghost and merge filters would weld
    split seams back together through repeated ones.
    """
    rows = np.asarray(rows, np.int64)
    left_out = None if global_ids else attributes.GetGlobalIds()
    out = vtkDataSetAttributes.SafeDownCast(attributes.NewInstance())
    nearest = None
    if weights is not None:
        nearest = rows[np.arange(rows.shape[0]), np.argmax(weights, axis=1)]
    for i in range(attributes.GetNumberOfArrays()):
        arr = attributes.GetAbstractArray(i)
        if left_out is not None and arr is left_out:
            continue
        np_arr = vtk_to_numpy(arr) if arr.IsNumeric() else None
        if weights is not None and np_arr is not None and np_arr.dtype.kind == "f":
            new = _to_vtk(np.concatenate([np_arr[:n_keep], blend_rows(np_arr, rows, weights)]),
                          arr.GetName())
        elif weights is not None:
            new = _take_rows(arr, np_arr, nearest, n_keep)
        else:
            new = _take_rows(arr, np_arr, rows, n_keep)
        out.AddArray(new)
    for role in range(vtkDataSetAttributes.NUM_ATTRIBUTES):
        active = attributes.GetAbstractAttribute(role)
        if active is not None and active.GetName():
            out.SetActiveAttribute(active.GetName(), role)
    return out


class Surface:
    """A triangulated view of a PolyData as numpy arrays.

    Parameters
    ----------
    mesh : vtkPolyData
        The input; never modified.

    Attributes
    ----------
    points : (N, 3) float array
        The points (a view of the input's).
    triangles : (M, 3) int32 or int64 array
        The polygons and strips as triangles (polygons triangulated by VTK's
        triangle filter, quads along their shorter diagonal in space; see
        :meth:`quads` to cut them otherwise): the input's connectivity as
        stored, when it holds triangles only.
    """

    def __init__(self, mesh):
        mesh = as_polydata(mesh)
        if mesh.GetNumberOfPoints() == 0:
            raise ValueError("the mesh is empty (it has no points); there is nothing to map")
        self.mesh = mesh
        self.points = vtk_to_numpy(mesh.GetPoints().GetData())
        polys = mesh.GetPolys()
        self._n_other = mesh.GetNumberOfVerts() + mesh.GetNumberOfLines()
        offsets = vtk_to_numpy(polys.GetOffsetsArray())
        if mesh.GetNumberOfStrips() == 0 and _kernels.uniform_cells(offsets, 3):
            self.triangles = vtk_to_numpy(polys.GetConnectivityArray()).reshape(-1, 3)
            self._cell_rows = None
        else:
            self.triangles, self._cell_rows = self._triangulate(mesh)
        if self.triangles.shape[0] == 0:
            if mesh.GetNumberOfPolys() + mesh.GetNumberOfStrips():
                raise ValueError(
                    f"none of the mesh's {mesh.GetNumberOfPolys() + mesh.GetNumberOfStrips()} "
                    "polygons could be cut into triangles (each is degenerate, or too large "
                    "for VTK's triangulation); triangulate or repair the mesh first")
            raise ValueError(
                "the mesh has no polygons to map (only verts or lines); "
                "texture coordinates need a surface"
            )

    def _triangulate(self, mesh):
        """Triangulate polygons and strips, remembering each triangle's source cell."""
        faces = vtkPolyData()
        faces.SetPoints(mesh.GetPoints())
        faces.SetPolys(mesh.GetPolys())
        faces.SetStrips(mesh.GetStrips())
        n_faces = mesh.GetNumberOfPolys() + mesh.GetNumberOfStrips()
        ids = np.arange(self._n_other, self._n_other + n_faces, dtype=np.int64)
        faces.GetCellData().AddArray(_to_vtk(ids, _CELL_IDS))
        tri = vtkTriangleFilter()
        tri.SetInputData(faces)
        tri.PassVertsOff()
        tri.PassLinesOff()
        tri.Update()
        out = tri.GetOutput()
        triangles = vtk_to_numpy(out.GetPolys().GetConnectivityArray()).reshape(-1, 3)
        triangles = triangles.astype(np.int64)
        rows = vtk_to_numpy(out.GetCellData().GetArray(_CELL_IDS)).astype(np.int64)
        return triangles, rows

    def quads(self):
        """The quads among the polygons and the rows of :attr:`triangles` they became.

        Returns
        -------
        rows : (Q, 2) int64 array
            The two triangles of each quad (a quad with a repeated point id
            gives one triangle and is not listed).
        corners : (Q, 4) int array
            Each quad's point ids in order around it.
        """
        if self._cell_rows is None:  # triangles only
            return np.zeros((0, 2), np.int64), np.zeros((0, 4), np.int64)
        polys = self.mesh.GetPolys()
        offsets = vtk_to_numpy(polys.GetOffsetsArray())
        # _cell_rows: the source cell of each triangle, in cell order (strips after polygons)
        per_cell = np.bincount(self._cell_rows, minlength=self._n_other + offsets.size - 1)
        quads = np.flatnonzero(np.diff(offsets) == 4)
        quads = quads[per_cell[self._n_other + quads] == 2]
        is_quad = np.zeros(per_cell.size, bool)
        is_quad[self._n_other + quads] = True
        conn = vtk_to_numpy(polys.GetConnectivityArray())
        corners = conn[offsets[quads][:, None] + np.arange(4)]
        return np.flatnonzero(is_quad[self._cell_rows]).reshape(-1, 2), corners

    @property
    def n_points(self):
        return self.points.shape[0]

    def point_array(self, role):
        """The active ``"tcoords"``, ``"normals"`` or ``"tangents"`` array, or None."""
        pd = self.mesh.GetPointData()
        arr = {"tcoords": pd.GetTCoords, "normals": pd.GetNormals, "tangents": pd.GetTangents}[
            role
        ]()
        return None if arr is None else vtk_to_numpy(arr)

    def texture_coordinates(self, name=None, *, components=2):
        """A texture-coordinate set as (N, 2), or a ValueError saying what to do.

        Parameters
        ----------
        name : str, optional
            The point array to use; the active texture coordinates by default.
            A set that is degenerate (see :func:`pvtexmap._checks.uv_problem`)
            is refused with a message naming the mesh's other sets.
        components : {2, None}, optional
            2: (u, v), the first two of a set of more; None: the set as stored,
            (N, 1), (N, 2) or (N, 3) (u; u, v; u, v, w), refusing 4 or more.
        """
        pd = self.mesh.GetPointData()
        if name is None:
            arr = pd.GetTCoords()
            if arr is None:
                others = self.uv_sets()
                raise OptionError("mesh has no texture coordinates" if not others else (
                    f"mesh has no active texture coordinates; name one of its 2-component "
                    f"point arrays {', '.join(map(repr, others))} as {OPTION}, or map it"),
                    "tcoords", advice="map")
            what = f"the active texture coordinates {arr.GetName()!r}"
        else:
            arr = pd.GetArray(as_name(name, "tcoords"))
            if arr is None:
                raise self._other_sets(name, f"mesh has no point array {name!r} for {OPTION}")
            what = f"the texture coordinates {name!r}"
        tcoords = vtk_to_numpy(arr)
        if tcoords.ndim == 1:
            tcoords = tcoords[:, None]
        if components is None:
            if tcoords.shape[1] > 3:
                raise ValueError(f"{what} have {tcoords.shape[1]} components; texture "
                                 "coordinates have 1 (u), 2 (u, v) or 3 (u, v, w): map the mesh "
                                 "again")
            if tcoords.shape[1] != 2:
                return tcoords  # u, or u, v, w: any values are coordinates
        elif tcoords.shape[1] < 2:
            raise ValueError(f"{what} must have 2 components, got shape {tcoords.shape}")
        uv = tcoords[:, :2]
        problem = uv_problem(uv)
        if problem:
            raise self._other_sets(arr.GetName(), f"{what} are degenerate: {problem}")
        return uv

    def uv_sets(self):
        """Names of the point arrays that can be texture coordinates: 2 float components,
        and the active texture coordinates whatever their size."""
        pd = self.mesh.GetPointData()
        active = pd.GetTCoords()
        names = []
        for i in range(pd.GetNumberOfArrays()):
            arr = pd.GetArray(i)
            if arr is not None and arr.GetName() and (
                    (active is not None and arr.GetName() == active.GetName())
                    or (arr.GetDataType() in (VTK_FLOAT, VTK_DOUBLE)
                                      and arr.GetNumberOfComponents() == 2)):
                names.append(arr.GetName())
        return names

    def _other_sets(self, name, problem):
        """The error saying ``problem`` of the set ``name`` and what to do: name another."""
        others = [other for other in self.uv_sets() if other != name]
        if not others:
            return OptionError(f"{problem}; the mesh has no other texture-coordinate set",
                               "tcoords", advice="map")
        return OptionError(f"{problem}; pass another set as {OPTION}: "
                           f"{', '.join(map(repr, others))}", "tcoords")

    def cell_values(self, name):
        """The cell array ``name`` per row of :attr:`triangles`, or None."""
        arr = self.mesh.GetCellData().GetArray(name)
        if arr is None:
            return None
        values = vtk_to_numpy(arr)
        if self._cell_rows is None:
            return values[self._n_other:]
        return values[self._cell_rows]

    def active_name(self, role):
        """The name of the active ``"tcoords"`` or ``"normals"`` array, or None."""
        pd = self.mesh.GetPointData()
        arr = {"tcoords": pd.GetTCoords, "normals": pd.GetNormals}[role]()
        return None if arr is None else arr.GetName()

    def named_array(self, name):
        """The numeric point array called ``name``, or None."""
        arr = self.mesh.GetPointData().GetArray(name)
        return None if arr is None else vtk_to_numpy(arr)

    def output(self, *, triangles=None, source=None, rows=None, arrays=(), active=None,
               cell_arrays=(), field_arrays=()):
        """Build the new PolyData.

        Parameters
        ----------
        triangles : (M, 3) int array, optional
            New connectivity (after a split or a merge); the surface's own by
            default.
        source : (S,) int array, optional
            Source ids of points appended after the surface's (a split). Giving
            it (even empty) records ``vtkOriginalPointIds`` and leaves the
            point ``GlobalIds`` out (a global id names one point). Triangulated
            polygons leave the cell ``GlobalIds`` out likewise.
        rows : (K,) int array, optional
            Instead of ``source``: the new points are the surface's points
            ``rows`` (a merge keeps one point per group, global ids included),
            point data taken with them and ``vtkOriginalPointIds`` recorded.
        arrays : iterable of (name, (N + S, ...) array, role)
            New point arrays; role is None, ``"tcoords"``, ``"normals"``,
            ``"tangents"`` or ``"scalars"`` (the array becomes the active one
            of that role).
        active : dict, optional
            ``{role: name}`` of existing arrays to make active.
        cell_arrays : iterable of (name, (M, ...) array, fill)
            New cell arrays, one row per triangle (of :attr:`triangles`, in
            their order); the verts and lines, which come first among the
            cells, get ``fill``.
        field_arrays : iterable of (name, array)
            New field-data arrays (the input's are kept).

        Returns
        -------
        vtkPolyData
            A new mesh; the input's arrays are shared, never modified.
        """
        mesh = self.mesh
        out = vtkPolyData()
        out.SetVerts(mesh.GetVerts())
        out.SetLines(mesh.GetLines())
        if triangles is None and self._cell_rows is None:
            out.SetPolys(mesh.GetPolys())
        else:
            out.SetPolys(_cells(self.triangles if triangles is None else triangles))
        if self._cell_rows is None:
            out.GetCellData().ShallowCopy(mesh.GetCellData())
        else:
            out.GetCellData().ShallowCopy(
                _take(mesh.GetCellData(), self._cell_rows, self._n_other, global_ids=False)
            )
        if source is None and rows is None:
            out.SetPoints(mesh.GetPoints())
            out.GetPointData().ShallowCopy(mesh.GetPointData())
        else:
            if rows is None:
                source = np.asarray(source, dtype=np.int64)
                n_keep, taken = self.n_points, extend_rows(self.points, source)
            else:
                source = np.asarray(rows, dtype=np.int64)
                n_keep, taken = 0, self.points[source]
            points = vtkPoints()
            points.SetData(_to_vtk(taken, "Points"))
            out.SetPoints(points)
            out.GetPointData().ShallowCopy(
                _take(mesh.GetPointData(), source, n_keep, global_ids=rows is not None))
            if out.GetPointData().GetAbstractArray(ORIGINAL_IDS) is None:
                ids = empty(n_keep + source.size, np.int64)
                _kernels.fill_range(ids[:n_keep], 1)
                ids[n_keep:] = source
                out.GetPointData().AddArray(_to_vtk(ids, ORIGINAL_IDS))
        out.GetFieldData().ShallowCopy(mesh.GetFieldData())
        _add_point_arrays(out, arrays)
        for role, name in (active or {}).items():
            out.GetPointData().SetActiveAttribute(name, _ROLES[role])
        cd = out.GetCellData()
        for name, values, fill in cell_arrays:
            values = np.asarray(values)
            head = np.full((self._n_other,) + values.shape[1:], fill, values.dtype)
            cd.AddArray(_to_vtk(np.concatenate([head, values]), name))
        for name, values in field_arrays:
            out.GetFieldData().AddArray(_to_vtk(np.asarray(values), name))
        return out

    def cell_of_triangle(self, rows):
        """The input cell each of the triangles ``rows`` comes from (verts and lines count)."""
        rows = np.asarray(rows, np.int64)
        return rows + self._n_other if self._cell_rows is None else self._cell_rows[rows]

    def resampled(self, *, points, triangles, rows, weights, cell_rows, arrays=()):
        """A new PolyData on new points whose data come from the input's.

        Parameters
        ----------
        points : (P, 3) float array
            The new points.
        triangles : (F, 3) int array
            The new triangles (the only cells: verts and lines, whose points
            may be gone, are left out).
        rows, weights : (P, K) int and float arrays
            Point ``i`` takes ``sum_k weights[i, k] * value[rows[i, k]]`` of
            every float point array of the input, and the value at the row of
            the largest weight of the others.
        cell_rows : (F,) int array
            The input cell each new triangle takes its cell data from.
        arrays : iterable of (name, (P, ...) array, role)
            Point arrays to add or replace, as in :meth:`output`.

        Returns
        -------
        vtkPolyData
        """
        out = vtkPolyData()
        vtk_points = vtkPoints()
        vtk_points.SetData(_to_vtk(np.asarray(points), "Points"))
        out.SetPoints(vtk_points)
        out.SetPolys(_cells(triangles))
        # new points and cells: rows repeat, so no global ids (each names one point or cell)
        out.GetPointData().ShallowCopy(_take(self.mesh.GetPointData(), rows, 0,
                                             np.asarray(weights, np.float64), global_ids=False))
        out.GetCellData().ShallowCopy(_take(self.mesh.GetCellData(), cell_rows, 0,
                                            global_ids=False))
        out.GetFieldData().ShallowCopy(self.mesh.GetFieldData())
        _add_point_arrays(out, arrays)
        return out


    def probed(self, *, points, triangle, weights, arrays=()):
        """A new PolyData of points, one vertex each, carrying the input's data at the
        surface points a probe found, as ``vtkProbeFilter`` outputs it: its point arrays
        interpolated, its cell arrays as point arrays (where no point array has the
        name), but for the arrays that name the input's own points and cells: its ghost
        marks, ``vtkOriginalPointIds`` and the global ids.

        Parameters
        ----------
        points : (K, 3) float array
            The new points (copied).
        triangle, weights : (K,) int and (K, 3) float arrays
            The row of :attr:`triangles` each point lies on (-1: nothing found)
            and its weights there: point ``i`` takes ``sum_k weights[i, k] *
            value[corners[i, k]]`` of every float point array of the input, the
            value at the corner of the largest weight of the others, the
            triangle's cell's values of the cell arrays, and zeros where
            nothing was found.
        arrays : iterable of (name, (K, ...) array, role)
            Point arrays to add or replace, as in :meth:`output`.

        Returns
        -------
        vtkPolyData
        """
        triangle = np.asarray(triangle, np.int64)
        missing = triangle < 0
        rows = np.where(missing, 0, triangle)
        out = vtkPolyData()
        vtk_points = vtkPoints()
        vtk_points.SetData(_to_vtk(np.array(points), "Points"))
        out.SetPoints(vtk_points)
        ids = np.arange(triangle.shape[0] + 1, dtype=np.int64)
        out.SetVerts(_cell_array(ids, ids[:-1]))
        data = _take(self.mesh.GetPointData(), self.triangles[rows], 0,
                     np.asarray(weights, np.float64), global_ids=False)
        for own in (vtkDataSetAttributes.GhostArrayName(), ORIGINAL_IDS):
            data.RemoveArray(own)
        cells = self.mesh.GetCellData()
        left_out = (cells.GetGlobalIds(), cells.GetArray(vtkDataSetAttributes.GhostArrayName()))
        for i in range(cells.GetNumberOfArrays()):
            arr = cells.GetArray(i)  # numeric ones only
            if arr is None or any(arr is other for other in left_out) or \
                    data.GetAbstractArray(arr.GetName()) is not None:
                continue
            data.AddArray(_to_vtk(self.cell_values(arr.GetName())[rows], arr.GetName()))
        for i in range(data.GetNumberOfArrays()) if missing.any() else ():
            if data.GetArray(i) is not None:  # numeric: zeros where nothing was found
                vtk_to_numpy(data.GetArray(i))[missing] = 0
        out.GetPointData().ShallowCopy(data)
        _add_point_arrays(out, arrays)
        return out


def query_array(value, name, *, tcoords=False):
    """What a probe looks up: the points of a ``vtkDataSet`` (with ``tcoords``: its
    active texture coordinates), or ``value`` itself (an array, checked by the core)."""
    if not isinstance(value, vtkDataSet):
        return value
    if value.GetNumberOfPoints() == 0:
        raise ValueError(f"the {name} mesh has no points; give at least one to look up")
    if not tcoords:
        return vtk_to_numpy(value.GetPoints().GetData())
    arr = value.GetPointData().GetTCoords()
    if arr is None:
        raise ValueError(f"the {name} mesh has no active texture coordinates to look up; "
                         "make a point array its active texture coordinates, or pass a "
                         "(K, 2) array")
    return vtk_to_numpy(arr)


def polydata(points, *, offsets, connectivity, point_arrays=(), cell_arrays=()):
    """A new PolyData of polygons from arrays (what the textured-file readers build).

    Parameters
    ----------
    points : (N, 3) float array
    offsets : (P + 1,) int array
        Where each polygon's ids start in ``connectivity`` (VTK's cell array
        layout), the last entry its length.
    connectivity : (C,) int array
        The point ids of all polygons, one after the other.
    point_arrays : iterable of (name, (N, ...) array, role)
        As :meth:`Surface.output`'s ``arrays``.
    cell_arrays : iterable of (name, (P, ...) array)

    Returns
    -------
    vtkPolyData
    """
    out = vtkPolyData()
    vtk_points = vtkPoints()
    vtk_points.SetData(_to_vtk(points, "Points"))
    out.SetPoints(vtk_points)
    dtype = np.int32 if len(points) < 2**31 else np.int64
    out.SetPolys(_cell_array(np.asarray(offsets, dtype), np.asarray(connectivity, dtype)))
    _add_point_arrays(out, point_arrays)
    for name, values in cell_arrays:
        out.GetCellData().AddArray(_to_vtk(values, name))
    return out


def quadric_decimation(points, triangles, target_reduction):
    """VTK's quadric decimation (``vtkQuadricDecimation``) of a triangle surface, as arrays.

    Parameters
    ----------
    points : (N, 3) float array
        Finite point coordinates.
    triangles : (M, 3) int array
    target_reduction : float
        The share of the triangles to remove, in [0, 1).

    Returns
    -------
    points : (N', 3) float64 array
    triangles : (M', 3) int64 array
        The remaining surface (at least one triangle).

    Raises
    ------
    ValueError
        When the decimation leaves no triangle.

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.meshdata import quadric_decimation
    >>> sphere = pv.Sphere()
    >>> points, triangles = quadric_decimation(sphere.points, sphere.regular_faces, 0.5)
    >>> bool(triangles.shape[0] <= sphere.n_cells // 2 + 1)
    True
    """
    triangles = np.asarray(triangles)
    algorithm = vtkQuadricDecimation()
    algorithm.SetInputData(polydata(points, offsets=np.arange(0, 3 * triangles.shape[0] + 1, 3),
                                    connectivity=triangles.ravel()))
    algorithm.SetTargetReduction(target_reduction)
    algorithm.Update()
    out = algorithm.GetOutput()
    if out.GetNumberOfPolys() == 0:
        raise ValueError(f"decimating {triangles.shape[0]} triangle(s) by "
                         f"{target_reduction:g} leaves none; decimate less (a smaller "
                         "target_reduction)")
    result = Surface(out)
    return np.array(result.points, np.float64), np.array(result.triangles, np.int64)


def array_names(mesh):
    """The names of a PolyData's numeric point arrays and cell arrays: ``(point, cell)``."""
    mesh = as_polydata(mesh)

    def names(data):
        return [data.GetArrayName(i) for i in range(data.GetNumberOfArrays())
                if data.GetArray(i) is not None and data.GetArrayName(i)]

    return names(mesh.GetPointData()), names(mesh.GetCellData())


def active_scalars_name(mesh):
    """The name of a PolyData's active point scalars, else of its active cell scalars, or None."""
    mesh = as_polydata(mesh)
    for data in (mesh.GetPointData(), mesh.GetCellData()):
        scalars = data.GetScalars()
        if scalars is not None and scalars.GetName():
            return scalars.GetName()
    return None


class PointCloud:
    """The points and point arrays of any PolyData, with or without cells.

    Parameters
    ----------
    mesh : vtkPolyData
        The input; never modified.

    Attributes
    ----------
    points : (N, 3) float array
        The points (a view of the input's).
    """

    def __init__(self, mesh):
        mesh = as_polydata(mesh)
        if mesh.GetNumberOfPoints() == 0:
            raise ValueError("the point cloud is empty (it has no points)")
        self.mesh = mesh
        self.points = vtk_to_numpy(mesh.GetPoints().GetData())

    named_array = Surface.named_array


def has_polygons(mesh):
    """Whether a PolyData has polygons or strips (a surface rather than a point cloud)."""
    mesh = as_polydata(mesh)
    return mesh.GetNumberOfPolys() + mesh.GetNumberOfStrips() > 0


# --- pieces of a mesh split across processes ------------------------------------------


def _ghosts(attributes, bit):
    """(N,) bool: the rows ``vtkGhostType`` marks with ``bit``, or None without the array."""
    ghosts = attributes.GetArray(vtkDataSetAttributes.GhostArrayName())
    return None if ghosts is None else (vtk_to_numpy(ghosts) & bit) != 0


def has_ghost_array(mesh):
    """Whether the cells of ``mesh`` carry VTK's ``vtkGhostType`` array."""
    return _ghosts(mesh.GetCellData(), vtkDataSetAttributes.DUPLICATECELL) is not None


def bounds(mesh):
    """Lower and upper corners of a piece's bounding box, two (3,) float64 arrays.

    VTK's bounds (cached, no pass); an empty piece gives +inf and -inf, which
    leave a minimum and a maximum over pieces unchanged.
    """
    if mesh.GetNumberOfPoints() == 0:
        return np.full(3, np.inf), np.full(3, -np.inf)
    b = np.array(mesh.GetBounds())
    return b[0::2], b[1::2]


def owned_points(mesh):
    """The points a piece contributes to sums over the whole mesh, and their normals.

    A point that several pieces share is a ghost (``vtkGhostType``) on all but
    the one that owns it, so summing the owned points of every piece counts
    each point once. Without ghost marks every point is the piece's own.

    Returns
    -------
    points : (K, 3) float array
    normals : (K, 3) float array or None
        The active point normals of those points, if any.
    """
    if mesh.GetNumberOfPoints() == 0:
        return np.zeros((0, 3)), None
    points = vtk_to_numpy(mesh.GetPoints().GetData())
    normals = mesh.GetPointData().GetNormals()
    normals = None if normals is None else vtk_to_numpy(normals)
    ghost = _ghosts(mesh.GetPointData(), vtkDataSetAttributes.DUPLICATEPOINT)
    if ghost is None or not ghost.any():
        return points, normals
    return points[~ghost], None if normals is None else normals[~ghost]


def _cell_lists(mesh):
    """Offsets and connectivity of verts, lines, polys and strips: VTK's cell order."""
    lists = []
    for cells in (mesh.GetVerts(), mesh.GetLines(), mesh.GetPolys(), mesh.GetStrips()):
        offsets = vtk_to_numpy(cells.GetOffsetsArray())
        lists.append((offsets if offsets.size else np.zeros(1, np.int64),
                      vtk_to_numpy(cells.GetConnectivityArray())))
    return lists


def drop_ghost_cells(mesh, keep_levels=0):
    """A piece without the ghost cells beyond ``keep_levels`` layers.

    Ghost cells are the ones ``vtkGhostType`` marks as duplicates of another
    piece's cells; layer k holds those that share a point with layer k - 1,
    layer 0 being the piece's own cells (how VTK's ghost cells generator adds
    them). Points split at seams count as the point they were split from
    (``vtkOriginalPointIds``), so the layers are those of the unsplit piece.
    The points only dropped cells use go too; points no cell uses stay. Point
    and cell data follow, global ids included.

    Parameters
    ----------
    mesh : vtkPolyData
        A piece, never modified.
    keep_levels : int, optional
        How many ghost layers to keep (the ghost level the pipeline asked for).

    Returns
    -------
    vtkPolyData
        ``mesh`` itself when there is nothing to drop, else a new mesh.
    """
    ghost = _ghosts(mesh.GetCellData(), vtkDataSetAttributes.DUPLICATECELL)
    if ghost is None or not ghost.any():
        return mesh
    keep = ghost_levels(mesh, ~ghost, keep_levels) >= 0
    if keep.all():
        return mesh
    return _subset(mesh, keep, *_connectivity(mesh), unused=True)


def _connectivity(mesh):
    """VTK's cell lists, every cell's point ids one after the other, and the cell of each."""
    lists = _cell_lists(mesh)
    sizes = np.concatenate([np.diff(offsets) for offsets, _ in lists])
    conn = np.concatenate([c for _, c in lists]).astype(np.int64, copy=False)
    return lists, conn, np.repeat(np.arange(sizes.size), sizes)


def ghost_levels(mesh, own, levels):
    """Each cell's ghost layer around the cells ``own``, as VTK's ghost cells generator
    layers them.

    Layer 0 is ``own``; layer k holds the cells that share a point with layer
    k - 1, up to ``levels``; -1 marks the others. Points split at seams count
    as the point they were split from (``vtkOriginalPointIds``), so the layers
    are those of the unsplit mesh.

    Parameters
    ----------
    mesh : vtkPolyData
    own : (C,) bool array
        One per cell, in VTK's order (verts, lines, polys, strips).
    levels : int

    Returns
    -------
    (C,) int array

    Examples
    --------
    A strip of five squares, each two triangles: the ring around the first.

    >>> from vtkmodules.vtkFiltersSources import vtkPlaneSource
    >>> from vtkmodules.vtkFiltersCore import vtkTriangleFilter
    >>> from pvtexmap.meshdata import ghost_levels
    >>> plane, triangles = vtkPlaneSource(), vtkTriangleFilter()
    >>> plane.SetResolution(5, 1)
    >>> triangles.SetInputConnection(plane.GetOutputPort())
    >>> _ = triangles.Update()
    >>> own = [True, True] + [False] * 8
    >>> ghost_levels(triangles.GetOutput(), own, 1).tolist()
    [0, 0, 1, 1, -1, -1, -1, -1, -1, -1]
    """
    _, conn, cell_of = _connectivity(mesh)
    original = mesh.GetPointData().GetArray(ORIGINAL_IDS)
    node = conn
    if original is not None:  # a point split from none (-1) is itself
        ids = vtk_to_numpy(original).astype(np.int64)
        node = np.where(ids >= 0, ids, ids.max(initial=0) + 1 + np.arange(ids.size))[conn]
    level = np.where(np.asarray(own, bool), 0, -1)
    reached = np.zeros(node.max(initial=-1) + 1, bool)
    reached[node[level[cell_of] == 0]] = True
    for k in range(1, levels + 1):
        layer = (level < 0) & (np.bincount(cell_of, reached[node], level.size) > 0)
        level[layer] = k
        reached[node[layer[cell_of]]] = True
    return level


def lowest_of_cells(mesh, values):
    """For each point, the lowest of the ``values`` (one per cell, in VTK's order) of the
    cells that use it; a point no cell uses gets the largest value plus one.

    Examples
    --------
    >>> from vtkmodules.vtkFiltersSources import vtkPlaneSource
    >>> from pvtexmap.meshdata import lowest_of_cells
    >>> plane = vtkPlaneSource()
    >>> plane.SetResolution(2, 1)
    >>> _ = plane.Update()
    >>> lowest_of_cells(plane.GetOutput(), [1, 0]).tolist()
    [1, 0, 0, 1, 0, 0]
    """
    _, conn, cell_of = _connectivity(mesh)
    values = np.asarray(values)
    lowest = np.full(mesh.GetNumberOfPoints(), values.max(initial=0) + 1, values.dtype)
    np.minimum.at(lowest, conn, values[cell_of])
    return lowest


def cells_of(mesh, keep):
    """A new mesh of the cells ``keep`` of ``mesh`` and the points they use.

    Parameters
    ----------
    mesh : vtkPolyData
        Never modified.
    keep : (C,) bool array
        One per cell, in VTK's order (verts, lines, polys, strips).

    Returns
    -------
    vtkPolyData
        Point and cell data follow, global ids included.
    """
    return _subset(mesh, np.asarray(keep, bool), *_connectivity(mesh), unused=False)


def _subset(mesh, keep, lists, conn, cell_of, *, unused):
    """The cells ``keep`` and the points they use (and, ``unused``, those no cell uses)."""
    n_points = mesh.GetNumberOfPoints()
    used, kept_point = np.zeros(n_points, bool), np.zeros(n_points, bool)
    used[conn] = True
    kept_point[conn[keep[cell_of]]] = True
    if unused:
        kept_point |= ~used
    point_rows = np.flatnonzero(kept_point)
    new_id = np.cumsum(kept_point) - 1

    out = vtkPolyData()
    setters = (out.SetVerts, out.SetLines, out.SetPolys, out.SetStrips)
    first = 0
    for set_cells, (offsets, cell_conn) in zip(setters, lists):
        n = offsets.size - 1
        kept = keep[first:first + n]
        first += n
        dtype = _id_dtype(cell_conn)
        cell_sizes = np.diff(offsets)
        new_offsets = np.zeros(int(kept.sum()) + 1, dtype)
        np.cumsum(cell_sizes[kept], out=new_offsets[1:])
        set_cells(_cell_array(new_offsets,
                              new_id[cell_conn[np.repeat(kept, cell_sizes)]].astype(dtype)))
    points = vtkPoints()
    points.SetData(_to_vtk(vtk_to_numpy(mesh.GetPoints().GetData())[point_rows], "Points"))
    out.SetPoints(points)
    out.GetPointData().ShallowCopy(_take(mesh.GetPointData(), point_rows, 0))
    out.GetCellData().ShallowCopy(_take(mesh.GetCellData(), np.flatnonzero(keep), 0))
    out.GetFieldData().ShallowCopy(mesh.GetFieldData())
    return out


def merged_points(mesh, keys):
    """The mesh with every set of points whose ``keys`` rows are equal made one point.

    What the pieces of a split mesh, appended one after the other, become to be
    the whole mesh again: the points in the order of their keys (each with the
    values of its first copy), and the cells, within verts, lines, polys and
    strips, in the order of their cell GlobalIds when they have them (else as
    they come).

    Parameters
    ----------
    mesh : vtkPolyData
        Never modified.
    keys : (N, K) float array
        One row per point.

    Returns
    -------
    vtkPolyData
    """
    _, first, inverse = np.unique(np.asarray(keys, np.float64), axis=0, return_index=True,
                                  return_inverse=True)
    cell_ids = mesh.GetCellData().GetGlobalIds()
    cell_ids = None if cell_ids is None else vtk_to_numpy(cell_ids)
    out = vtkPolyData()
    cell_rows, start = [], 0
    setters = (out.SetVerts, out.SetLines, out.SetPolys, out.SetStrips)
    for set_cells, (offsets, cell_conn) in zip(setters, _cell_lists(mesh)):
        n = offsets.size - 1
        order = (np.arange(n) if cell_ids is None else
                 np.argsort(cell_ids[start:start + n], kind="stable"))
        cell_rows.append(start + order)
        start += n
        sizes = np.diff(offsets)[order]
        new_offsets = np.zeros(n + 1, np.int64)
        np.cumsum(sizes, out=new_offsets[1:])
        entries = np.repeat(offsets[:-1][order] - new_offsets[:-1], sizes) + np.arange(
            new_offsets[-1])
        set_cells(_cell_array(new_offsets, inverse.ravel()[cell_conn[entries]].astype(np.int64)))
    points = vtkPoints()
    points.SetData(_to_vtk(vtk_to_numpy(mesh.GetPoints().GetData())[first], "Points"))
    out.SetPoints(points)
    out.GetPointData().ShallowCopy(_take(mesh.GetPointData(), first, 0))
    out.GetCellData().ShallowCopy(_take(mesh.GetCellData(), np.concatenate(cell_rows), 0))
    out.GetFieldData().ShallowCopy(mesh.GetFieldData())
    return out
