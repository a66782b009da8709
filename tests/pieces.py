"""Meshes cut into pieces with ghost cells, as a data-parallel VTK pipeline hands them out.

Shared by the tests that run in one process (tests/test_parallel.py, with
threads standing in for MPI ranks) and the script ParaView's ``pvbatch`` runs
under MPI (tests/paraview_pieces.py), so it imports only numpy and vtkmodules
(tests/helpers.py too, which does the same) and works with ParaView 5.11's
numpy 1.24 and VTK 9.2.
"""

from __future__ import annotations

import numpy as np
from helpers import angle_deg
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkDataSetAttributes, vtkPolyData
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as Pipeline
from vtkmodules.vtkFiltersSources import vtkSphereSource

from pvtexmap.names import BITANGENTS, HANDEDNESS, NORMALS, TANGENTS, TCOORDS, TEXTURE_COLORS

GHOST = vtkDataSetAttributes.GhostArrayName()

# the bars: the texture coordinates and tangent frames of a piece are the whole mesh's
UV_TOL = 1e-6
FRAME_TOL_DEG = 1e-3


def _array(values, name):
    array = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
    array.SetName(name)
    return array


def sphere(theta=40, phi=24, scale=(1.0, 1.0, 1.0), end_phi=180.0):
    """A triangulated (part of a) sphere with point and cell ``GlobalIds`` (their indices).

    The poles are on the z axis (VTK's sphere source). ``scale`` stretches it
    along x, y, z; ``end_phi`` < 180 leaves it open around -z (its normals
    then sum to a direction, which orients a fitted plane).
    """
    source = vtkSphereSource()
    source.SetThetaResolution(theta)
    source.SetPhiResolution(phi)
    source.SetEndPhi(end_phi)
    source.Update()
    mesh = vtkPolyData()
    mesh.DeepCopy(source.GetOutput())
    points = vtk_to_numpy(mesh.GetPoints().GetData()) * np.asarray(scale)
    mesh.GetPoints().SetData(_array(points, "Points"))
    mesh.GetPointData().SetGlobalIds(_array(np.arange(mesh.GetNumberOfPoints()), "GlobalIds"))
    mesh.GetCellData().SetGlobalIds(_array(np.arange(mesh.GetNumberOfCells()), "GlobalIds"))
    return mesh


def meshes():
    """The test meshes: a sphere, a cap (for planar mapping) and an ellipsoid (for the cube).

    The cap is flattened along its axis, so the fitted plane's normal is that
    axis, along which the normals sum (on a closed surface they cancel, and
    rounding would pick the side). Stretched by powers of two only: VTK 9.2's
    ghost cells generator misses most shared points of a sphere scaled by 0.8
    or 1.5.
    """
    return {"sphere": sphere(), "cap": sphere(end_phi=110, scale=(2.0, 1.0, 0.5)),
            "ellipsoid": sphere(scale=(1.0, 2.0, 0.5))}


def cases(texture=None):
    """What the pvbatch runs check: name -> (mesh of :func:`meshes`, stages for
    :func:`run_filters`).

    Each filter with its defaults, and ``texture`` where it takes one.
    """
    from pvtexmap import filters

    chains = {
        "spherical": ("sphere", [filters.TextureMapToSphere, filters.ComputeTangents]),
        "cylindrical": ("sphere", [filters.TextureMapToCylinder, filters.ComputeTangents]),
        "planar": ("cap", [filters.TextureMapToPlane, filters.ComputeTangents]),
        "cube": ("ellipsoid", [filters.TextureMapToCube, filters.ComputeTangents]),
        "normal_map": ("sphere", [filters.TextureMapToSphere, filters.ApplyNormalMap]),
        "sample": ("sphere", [filters.TextureMapToCylinder, filters.SampleTexture]),
        "normals": ("sphere", [filters.TextureMapToSphere, filters.ComputeNormals]),
    }
    return {name: (mesh, [(cls, {"SetTexture": texture} if hasattr(cls, "SetTexture") else {})
                          for cls in classes])
            for name, (mesh, classes) in chains.items()}


def run_filters(source, stages, controller=None):
    """``source`` -> the filters of ``stages`` ((class, {setter: value}) pairs); the last one.

    Each filter gets ``controller`` when one is given (else the global one, MPI's
    under pvbatch).
    """
    upstream = source
    for cls, settings in stages:
        alg = cls()
        if controller is not None:
            alg.SetController(controller)
        for setter, value in settings.items():
            getattr(alg, setter)(value)
        alg.SetInputConnection(upstream.GetOutputPort())
        upstream = alg
    return upstream


def triangles(mesh):
    return vtk_to_numpy(mesh.GetPolys().GetConnectivityArray()).reshape(-1, 3)


def owners(mesh, count):
    """The piece of each cell: slices around the y axis (the first cut on the u wrap, +x)."""
    points = vtk_to_numpy(mesh.GetPoints().GetData())
    centre = points[triangles(mesh)].mean(axis=1)
    angle = np.arctan2(centre[:, 2], centre[:, 0]) % (2 * np.pi)
    return np.minimum((angle / (2 * np.pi) * count).astype(int), count - 1)


def cut(mesh, index, count, ghost_levels=0):
    """Piece ``index`` of ``count``, with ``ghost_levels`` layers of ghost cells.

    Layer k holds the cells that share a point with layer k - 1 (layer 0 is
    the piece's own cells), as VTK's ghost cells generator builds them. Ghost
    cells are marked ``DUPLICATECELL``; a point is the piece's own when the
    lowest piece among the cells using it is this one, else it is marked
    ``DUPLICATEPOINT``, so every point is owned exactly once. Point and cell
    data come along (the global ids with them).
    """
    tri = triangles(mesh)
    owner = owners(mesh, count)
    level = np.where(owner == index, 0, -1)
    for k in range(1, ghost_levels + 1):
        reached = np.zeros(mesh.GetNumberOfPoints(), bool)
        reached[tri[level >= 0]] = True
        level[(level < 0) & reached[tri].any(axis=1)] = k
    cells = np.flatnonzero(level >= 0)
    point_owner = np.full(mesh.GetNumberOfPoints(), count)
    np.minimum.at(point_owner, tri.ravel(), np.repeat(owner, 3))
    points = np.unique(tri[cells])
    new_id = np.full(mesh.GetNumberOfPoints(), -1)
    new_id[points] = np.arange(points.size)

    piece = vtkPolyData()
    vtk_points = vtkPoints()
    vtk_points.SetData(_array(vtk_to_numpy(mesh.GetPoints().GetData())[points], "Points"))
    piece.SetPoints(vtk_points)
    polys = vtkCellArray()
    polys.SetData(_array(np.arange(0, 3 * cells.size + 1, 3), "offsets"),
                  _array(new_id[tri[cells]].ravel(), "connectivity"))
    piece.SetPolys(polys)
    for source, target, rows in ((mesh.GetPointData(), piece.GetPointData(), points),
                                 (mesh.GetCellData(), piece.GetCellData(), cells)):
        for i in range(source.GetNumberOfArrays()):
            array = source.GetArray(i)
            target.AddArray(_array(vtk_to_numpy(array)[rows], array.GetName()))
        for role in range(vtkDataSetAttributes.NUM_ATTRIBUTES):
            active = source.GetAbstractAttribute(role)
            if active is not None:
                target.SetActiveAttribute(active.GetName(), role)
    if ghost_levels:
        piece.GetCellData().AddArray(_array(
            np.where(level[cells] > 0, vtkDataSetAttributes.DUPLICATECELL, 0).astype(np.uint8),
            GHOST))
        piece.GetPointData().AddArray(_array(
            np.where(point_owner[points] != index, vtkDataSetAttributes.DUPLICATEPOINT,
                     0).astype(np.uint8), GHOST))
    return piece


class PieceSource(VTKPythonAlgorithmBase):
    """A source that answers piece and ghost-level requests with :func:`cut` of a mesh.

    ``ghosts=False`` makes one that answers piece requests only.
    """

    def __init__(self, mesh, ghosts=True):
        super().__init__(nInputPorts=0, nOutputPorts=1, outputType="vtkPolyData")
        self.mesh = mesh
        self.ghosts = ghosts
        self.requests = []  # (piece, pieces, ghost levels) it was asked for

    def RequestInformation(self, request, inInfo, outInfo):
        outInfo.GetInformationObject(0).Set(vtkAlgorithm.CAN_HANDLE_PIECE_REQUEST(), 1)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        asked = (info.Get(Pipeline.UPDATE_PIECE_NUMBER()),
                 info.Get(Pipeline.UPDATE_NUMBER_OF_PIECES()),
                 info.Get(Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS()))
        self.requests.append(asked)
        vtkPolyData.GetData(outInfo).ShallowCopy(cut(self.mesh, *asked[:2],
                                                     asked[2] if self.ghosts else 0))
        return 1


class QueryPieces(VTKPythonAlgorithmBase):
    """Points to look up (a probe's second input) handed out in contiguous chunks, one
    per piece, in their order: the pieces' outputs one after another are the whole's.

    ``uv``, if given, become the points' active texture coordinates.
    """

    def __init__(self, points, uv=None):
        super().__init__(nInputPorts=0, nOutputPorts=1, outputType="vtkPolyData")
        self.points, self.uv = np.asarray(points, np.float64), uv

    def RequestInformation(self, request, inInfo, outInfo):
        outInfo.GetInformationObject(0).Set(vtkAlgorithm.CAN_HANDLE_PIECE_REQUEST(), 1)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        rows = np.array_split(np.arange(len(self.points)),
                              info.Get(Pipeline.UPDATE_NUMBER_OF_PIECES()))[
            info.Get(Pipeline.UPDATE_PIECE_NUMBER())]
        out = vtkPolyData.GetData(outInfo)
        points = vtkPoints()
        points.SetData(_array(self.points[rows], "Points"))
        out.SetPoints(points)
        if self.uv is not None:
            out.GetPointData().SetTCoords(_array(np.asarray(self.uv)[rows], "uv"))
        return 1


class FirstPieceSource(VTKPythonAlgorithmBase):
    """A serial reader: the whole mesh as piece 0, every other piece empty."""

    def __init__(self, mesh):
        super().__init__(nInputPorts=0, nOutputPorts=1, outputType="vtkPolyData")
        self.mesh = mesh

    def RequestData(self, request, inInfo, outInfo):
        if outInfo.GetInformationObject(0).Get(Pipeline.UPDATE_PIECE_NUMBER()) == 0:
            vtkPolyData.GetData(outInfo).ShallowCopy(self.mesh)
        return 1


# --- comparing pieces with the whole mesh -------------------------------------------------


def corners(piece):
    """Global cell ids of a piece's own (not ghost) triangles, and their corners' values.

    Returns
    -------
    ids : (M,) int array
    values : dict
        Name -> (M, 3, ...) array of the point arrays pvtexmap writes, per corner.
    """
    cell_data = piece.GetCellData()
    ids = vtk_to_numpy(cell_data.GetGlobalIds())
    ghost = cell_data.GetArray(GHOST)
    own = np.ones(ids.size, bool) if ghost is None else vtk_to_numpy(ghost) == 0
    tri = triangles(piece)[own]
    values = {}
    for name in (TCOORDS, TANGENTS, BITANGENTS, HANDEDNESS, NORMALS, TEXTURE_COLORS):
        array = piece.GetPointData().GetArray(name)
        if array is not None:
            values[name] = vtk_to_numpy(array)[tri]
    return ids[own], values


def differences(parts, whole):
    """How far the pieces' corners are from the whole mesh's, by global cell id.

    ``parts`` are the :func:`corners` of every piece, ``whole`` those of the
    whole mesh. Returns name -> the largest difference: absolute for texture
    coordinates and colours, in degrees for vectors, the number of corners
    that differ for the handedness.
    """
    ids = np.concatenate([part[0] for part in parts])
    order = np.argsort(whole[0])[np.searchsorted(np.sort(whole[0]), ids)]
    assert (whole[0][order] == ids).all()
    found = {}
    for name, want in whole[1].items():
        got = np.concatenate([part[1][name] for part in parts])
        want = want[order]
        if name in (TCOORDS, TEXTURE_COLORS):
            found[name] = float(np.abs(got.astype(np.float64) - want).max())
        elif name == HANDEDNESS:
            found[name] = int((got != want).sum())
        else:
            found[name] = float(angle_deg(got, want).max())
    return found


def assert_pieces_equal_whole(parts, whole, n_cells):
    """Every cell once over the pieces, each corner as the whole mesh has it (the bars)."""
    ids = np.concatenate([part[0] for part in parts])
    np.testing.assert_array_equal(np.sort(ids), np.arange(n_cells))  # every cell once
    assert all(part[1].keys() == whole[1].keys() for part in parts)
    found = differences(parts, whole)
    for name, difference in found.items():
        limit = {TCOORDS: UV_TOL, HANDEDNESS: 0, TEXTURE_COLORS: 0}.get(name, FRAME_TOL_DEG)
        assert difference <= limit, (name, difference)
    return found
