"""The only module that reads or writes VTK data.

It turns a ``vtkPolyData`` into numpy arrays (:class:`Surface`) and arrays back
into a new ``vtkPolyData`` (:meth:`Surface.output`). When points are split it
carries every point-data array over to the copies and records
``vtkOriginalPointIds``; cell data, verts and lines pass through. The input is
never modified. Only numpy and vtkmodules are imported here (no pyvista), so
the VTK filters work in ParaView's Python too.
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkIdList, vtkObjectBase, vtkPoints
from vtkmodules.vtkCommonDataModel import (
    vtkCellArray,
    vtkDataSet,
    vtkDataSetAttributes,
    vtkImageData,
    vtkPolyData,
)
from vtkmodules.vtkFiltersCore import vtkTriangleFilter

from . import kernels
from .tangents import split_quads

ORIGINAL_IDS = "vtkOriginalPointIds"
_CELL_IDS = "__pvtexmap_cell_ids"


def as_polydata(mesh):
    """Return ``mesh`` if it is a ``vtkPolyData``; otherwise say what to do."""
    if isinstance(mesh, vtkPolyData):
        return mesh
    if isinstance(mesh, vtkDataSet):
        raise TypeError(
            f"pvtexmap works on surface meshes (PolyData), got {type(mesh).__name__}; "
            "call mesh.extract_surface() first"
        )
    raise TypeError(
        f"expected a pyvista.PolyData or vtkPolyData, got {type(mesh).__name__}"
    )


def _to_vtk(array, name):
    array = np.ascontiguousarray(array)
    vtk_array = numpy_to_vtk(array, deep=False)
    vtk_array.SetName(name)
    return vtk_array


def _cells(triangles):
    """A vtkCellArray of triangles sharing the (int32 or int64) connectivity."""
    triangles = np.asarray(triangles)
    dtype = triangles.dtype if triangles.dtype in (np.int32, np.int64) else np.int64
    conn = np.ascontiguousarray(triangles, dtype=dtype).reshape(-1)
    offsets = np.empty(conn.size // 3 + 1, dtype)
    kernels.fill_range(offsets, 3)
    cells = vtkCellArray()
    cells.SetData(_to_vtk(offsets, "offsets"), _to_vtk(conn, "connectivity"))
    return cells


def _extend(values, rows):
    """``concatenate([values, values[rows]])`` along the first axis, in parallel."""
    values = np.ascontiguousarray(values)
    flat = values.reshape(values.shape[0], -1)
    out = np.empty((flat.shape[0] + rows.size, flat.shape[1]), values.dtype)
    kernels.extend_rows(flat, rows, out)
    return out.reshape((out.shape[0],) + values.shape[1:])


def _take(attributes, rows, n_keep):
    """New attributes: the first ``n_keep`` rows as they are, then ``rows``."""
    out = vtkDataSetAttributes.SafeDownCast(attributes.NewInstance())
    for i in range(attributes.GetNumberOfArrays()):
        arr = attributes.GetAbstractArray(i)
        np_arr = vtk_to_numpy(arr) if arr.IsNumeric() else None
        if np_arr is not None and np_arr.shape[0] == n_keep:
            new = _to_vtk(_extend(np_arr, rows), arr.GetName())
        elif np_arr is not None:
            new = _to_vtk(np.concatenate([np_arr[:n_keep], np_arr[rows]]), arr.GetName())
        else:  # strings and other non-numeric arrays: VTK's own tuple copy
            new = arr.NewInstance()
            new.SetName(arr.GetName())
            new.SetNumberOfComponents(arr.GetNumberOfComponents())
            ids = np.concatenate([np.arange(n_keep), rows])
            src = vtkIdList()
            dst = vtkIdList()
            for j, k in enumerate(ids.tolist()):
                src.InsertNextId(k)
                dst.InsertNextId(j)
            new.InsertTuples(dst, src, arr)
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
    mikktspace_quads : bool, optional
        Cut quads along the diagonal MikkTSpace cuts (see
        :func:`pvtexmap.split_quads`) when the mesh has texture
        coordinates, instead of VTK's triangle filter's choice.

    Attributes
    ----------
    points : (N, 3) float array
        The points (a view of the input's).
    triangles : (M, 3) int32 or int64 array
        The polygons and strips as triangles (polygons triangulated): the
        input's connectivity as stored, when it holds triangles only.
    """

    def __init__(self, mesh, *, mikktspace_quads=False):
        mesh = as_polydata(mesh)
        if mesh.GetNumberOfPoints() == 0:
            raise ValueError("the mesh is empty (it has no points); there is nothing to map")
        self.mesh = mesh
        self.points = vtk_to_numpy(mesh.GetPoints().GetData())
        polys = mesh.GetPolys()
        self._n_other = mesh.GetNumberOfVerts() + mesh.GetNumberOfLines()
        offsets = vtk_to_numpy(polys.GetOffsetsArray())
        if mesh.GetNumberOfStrips() == 0 and kernels.uniform_cells(offsets, 3):
            self.triangles = vtk_to_numpy(polys.GetConnectivityArray()).reshape(-1, 3)
            self._cell_rows = None
        else:
            self.triangles, self._cell_rows = self._triangulate(mesh, mikktspace_quads)
        if self.triangles.shape[0] == 0:
            raise ValueError(
                "the mesh has no polygons to map (only verts or lines); "
                "texture coordinates need a surface"
            )

    def _triangulate(self, mesh, mikktspace_quads):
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
        uv = self.point_array("tcoords")
        if mikktspace_quads and uv is not None and uv.ndim == 2 and uv.shape[1] >= 2:
            self._cut_quads(mesh.GetPolys(), triangles, rows, uv[:, :2])
        return triangles, rows

    def _cut_quads(self, polys, triangles, rows, uv):
        """Recut the two triangles of every quad (in place) along MikkTSpace's diagonal."""
        offsets = vtk_to_numpy(polys.GetOffsetsArray())
        # rows: the source cell of each triangle, in cell order (strips after polygons)
        per_cell = np.bincount(rows, minlength=self._n_other + offsets.size - 1)
        quads = np.flatnonzero(np.diff(offsets) == 4)
        quads = quads[per_cell[self._n_other + quads] == 2]  # a quad with a repeated id
        if quads.size == 0:  # gives one triangle: it keeps it
            return
        is_quad = np.zeros(per_cell.size, bool)
        is_quad[self._n_other + quads] = True
        conn = vtk_to_numpy(polys.GetConnectivityArray())
        corners = conn[offsets[quads][:, None] + np.arange(4)]
        triangles[np.flatnonzero(is_quad[rows])] = split_quads(self.points, uv,
                                                               corners).reshape(-1, 3)

    @property
    def n_points(self):
        return self.points.shape[0]

    def bounds_center(self):
        """Centre of the bounding box, (3,) float64 (VTK caches the bounds: no pass)."""
        b = self.mesh.GetBounds()
        return np.array([(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2])

    def point_array(self, role):
        """The active ``"tcoords"``, ``"normals"`` or ``"tangents"`` array, or None."""
        pd = self.mesh.GetPointData()
        arr = {"tcoords": pd.GetTCoords, "normals": pd.GetNormals, "tangents": pd.GetTangents}[
            role
        ]()
        return None if arr is None else vtk_to_numpy(arr)

    def named_array(self, name):
        """The numeric point array called ``name``, or None."""
        arr = self.mesh.GetPointData().GetArray(name)
        return None if arr is None else vtk_to_numpy(arr)

    def output(self, *, triangles=None, source=None, arrays=()):
        """Build the new PolyData.

        Parameters
        ----------
        triangles : (M, 3) int array, optional
            New connectivity (after a split); the surface's own by default.
        source : (S,) int array, optional
            Source ids of the appended points. Giving it (even empty) records
            ``vtkOriginalPointIds``.
        arrays : iterable of (name, (N + S, ...) array, role)
            New point arrays; role is None, ``"tcoords"``, ``"normals"``,
            ``"tangents"`` or ``"scalars"`` (the array becomes the active one
            of that role).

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
                _take(mesh.GetCellData(), self._cell_rows, self._n_other)
            )
        if source is None:
            out.SetPoints(mesh.GetPoints())
            out.GetPointData().ShallowCopy(mesh.GetPointData())
        else:
            source = np.asarray(source, dtype=np.int64)
            points = vtkPoints()
            points.SetData(_to_vtk(_extend(self.points, source), "Points"))
            out.SetPoints(points)
            out.GetPointData().ShallowCopy(_take(mesh.GetPointData(), source, self.n_points))
            if out.GetPointData().GetAbstractArray(ORIGINAL_IDS) is None:
                ids = np.empty(self.n_points + source.size, np.int64)
                kernels.fill_range(ids[: self.n_points], 1)
                ids[self.n_points :] = source
                out.GetPointData().AddArray(_to_vtk(ids, ORIGINAL_IDS))
        out.GetFieldData().ShallowCopy(mesh.GetFieldData())
        pd = out.GetPointData()
        for name, values, role in arrays:
            vtk_array = _to_vtk(values, name)
            if role is None:
                pd.AddArray(vtk_array)
            else:
                {"tcoords": pd.SetTCoords, "normals": pd.SetNormals,
                 "tangents": pd.SetTangents, "scalars": pd.SetScalars}[role](vtk_array)
        return out



# --------------------------------------------------------------------------
# Images (textures and normal maps)
# --------------------------------------------------------------------------

IMAGE_DTYPES = (np.uint8, np.uint16, np.float32, np.float64)


def read_image(image, *, name="image"):
    """An image as an ``(H, W, C)`` numpy array with row 0 at the top.

    Parameters
    ----------
    image : str, os.PathLike, numpy.ndarray, pyvista.Texture or vtkImageData
        A file VTK's image readers know (PNG, including 16-bit PNG, JPEG, TIFF,
        BMP, PNM), an ``(H, W)`` or ``(H, W, C)`` array of uint8, uint16 or
        float (row 0 at the top, as PIL stores it), a ``vtkTexture`` (a
        ``pyvista.Texture`` is one) or a 2-D ``vtkImageData`` (row 0 at the
        bottom, as VTK stores it).
    name : str, optional
        What to call the image in error messages.

    Returns
    -------
    (H, W, C) numpy.ndarray
        C-contiguous uint8, uint16, float32 or float64 (float16 becomes
        float32), ``1 <= C <= 4``; row 0 is the top of the picture (v = 1).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.meshdata import read_image
    >>> read_image(np.zeros((4, 8), np.uint8)).shape
    (4, 8, 1)
    """
    if isinstance(image, (str, os.PathLike)):
        pixels = _image_data_pixels(_read_image_file(Path(image), name), name)
    elif isinstance(image, vtkObjectBase):
        data = image.GetInput() if image.IsA("vtkTexture") else image
        if data is None:
            raise ValueError(f"{name}: the vtkTexture has no input image; give it one first")
        if not isinstance(data, vtkImageData):
            raise TypeError(
                f"{name} must be a vtkImageData or vtkTexture, got {type(data).__name__}"
            )
        pixels = _image_data_pixels(data, name)
    elif isinstance(image, (np.ndarray, list, tuple)):
        pixels = np.asarray(image)
    else:
        raise TypeError(
            f"{name} must be an image file path, a numpy array (H, W[, C]), a "
            f"pyvista.Texture or a vtkImageData, got {type(image).__name__}"
        )
    if pixels.dtype == np.float16:
        pixels = pixels.astype(np.float32)
    if pixels.dtype not in IMAGE_DTYPES:
        raise TypeError(
            f"{name} must hold uint8, uint16 or float values, got {pixels.dtype}; "
            "convert it first (for example arr.astype(np.uint8) for values 0..255)"
        )
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or not 1 <= pixels.shape[2] <= 4:
        raise ValueError(
            f"{name} must have shape (H, W) or (H, W, C) with 1 to 4 channels, "
            f"got {pixels.shape}"
        )
    if pixels.shape[0] == 0 or pixels.shape[1] == 0:
        raise ValueError(f"{name} is empty (shape {pixels.shape}); it needs at least one pixel")
    if pixels.dtype.kind == "f" and not np.isfinite(pixels).all():
        raise ValueError(f"{name} has NaN or infinite pixel values; repair them first")
    return np.ascontiguousarray(pixels)


def _read_image_file(path, name):
    """The vtkImageData VTK's reader for ``path`` makes."""
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.util.vtkConstants import VTK_STRING
    from vtkmodules.vtkIOImage import vtkImageReader2Factory

    if not path.is_file():
        raise ValueError(f"{name} file {str(path)!r} does not exist")
    problem = _png_problem(path)
    if problem:
        raise ValueError(f"cannot read {name} file {str(path)!r}: {problem}")
    reader = vtkImageReader2Factory.CreateImageReader2(str(path))
    if reader is None:
        raise ValueError(
            f"cannot read {name} file {str(path)!r}: it is not an image format VTK "
            "reads (PNG, JPEG, TIFF, BMP, PNM)"
        )
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(_obj, _event, message):
        errors.append(str(message).strip().splitlines()[-1])

    reader.AddObserver("ErrorEvent", on_error)
    reader.SetFileName(str(path))
    reader.Update()
    data = reader.GetOutput()
    if errors or data.GetNumberOfPoints() == 0:
        detail = errors[-1] if errors else "no pixels"
        raise ValueError(f"cannot read {name} file {str(path)!r}: {detail}")
    return data


def _png_problem(path):
    """What is broken in the PNG file ``path``, or None (also for other formats).

    VTK's PNG reader crashes the process on a broken file, so the chunk
    structure and checksums are checked before it sees one.
    """
    with open(path, "rb") as file:
        data = memoryview(file.read())
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    pos = 8
    while pos + 12 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        end = pos + 12 + length
        if end > len(data):
            break
        if zlib.crc32(data[pos + 4:end - 4]) != struct.unpack(">I", data[end - 4:end])[0]:
            return f"its {kind.decode('latin-1')} chunk is corrupt (checksum mismatch)"
        if pos == 8 and kind != b"IHDR":
            return "it has no PNG header (IHDR chunk)"
        if kind == b"IEND":
            return None
        pos = end
    return "the PNG file is truncated"


def _image_data_pixels(data, name):
    """The point scalars of a 2-D vtkImageData as (H, W, C), row 0 at the top."""
    width, height, depth = data.GetDimensions()
    if data.GetNumberOfPoints() == 0:
        raise ValueError(f"{name} is empty (a vtkImageData with no points)")
    if depth != 1:
        raise ValueError(
            f"{name} is a 3-D vtkImageData (dimensions {width} x {height} x {depth}); "
            "give a 2-D image"
        )
    scalars = data.GetPointData().GetScalars()
    if scalars is None:
        raise ValueError(f"{name}: the vtkImageData has no point scalars (pixel values)")
    return vtk_to_numpy(scalars).reshape(height, width, -1)[::-1]
