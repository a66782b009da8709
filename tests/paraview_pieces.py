"""Run by ParaView's pvbatch (tests/test_paraview.py): the filters on pieces, under MPI.

``pvbatch paraview_pieces.py OUT NORMAL_MAP`` (one rank) or ``mpiexec -n N
pvbatch --symmetric paraview_pieces.py OUT NORMAL_MAP``: every rank maps its
piece of each test mesh, coming from two sources that answer piece and ghost
requests (tests/pieces.py's own, and a serial reader followed by VTK's
vtkRedistributeDataSetFilter and vtkGhostCellsGenerator, as in ParaView), and
writes OUT/<case>-<source>-<rank>.npz: the global cell ids of its own cells,
their corners' values, and what is left of ghosts and global ids. The filters
that gather the pieces into one process write each rank's input and output
piece as OUT/gathered-<case>-<source>-<rank>-{in,out}.vtp, and the writer's
file as OUT/<source>/mesh.glb. First it checks that mapped cells outlive the
numpy arrays they were made of.
"""

import gc
import sys
from pathlib import Path

import numpy as np
from pieces import GHOST, FirstPieceSource, PieceSource, cases, corners, meshes, run_filters
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkDataSetAttributes, vtkPolyData
from vtkmodules.vtkFiltersCore import vtkTriangleFilter
from vtkmodules.vtkFiltersGeometry import vtkGeometryFilter
from vtkmodules.vtkFiltersParallelDIY2 import vtkGhostCellsGenerator, vtkRedistributeDataSetFilter
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter
from vtkmodules.vtkParallelCore import vtkMultiProcessController

from pvtexmap import filters, ops

MESHES = meshes()
# the filters that gather the pieces into one process, on the mesh of :func:`meshes`
GATHERED = {"atlas": ("sphere", filters.TextureMapToAtlas),
            "decimate": ("sphere", filters.DecimateTextured)}


def redistributed(mesh):
    """A serial reader's mesh spread over the ranks, ghost cells on request (ParaView's way)."""
    mesh.GetPointData().RemoveArray("GlobalIds")  # VTK 9.2's ghost cells generator crashes on them
    reader = FirstPieceSource(mesh)
    spread = vtkRedistributeDataSetFilter()
    spread.SetInputConnection(reader.GetOutputPort())
    surface = vtkGeometryFilter()
    surface.SetInputConnection(spread.GetOutputPort())
    ghosts = vtkGhostCellsGenerator()
    ghosts.SetInputConnection(surface.GetOutputPort())
    return ghosts, [reader]


SOURCES = {
    "pieces": lambda mesh: (PieceSource(mesh), []),
    "redistributed": redistributed,
}


def cells_outlive_their_arrays():
    """Whether mapped cells survive the numpy arrays they were made of (VTK 9.2 aborted)."""
    source = vtkSphereSource()
    source.SetThetaResolution(200)
    source.SetPhiResolution(100)
    source.Update()
    mapped = ops.spherical(source.GetOutput())
    passed_on = vtkPolyData()
    passed_on.ShallowCopy(mapped)  # as a pipeline hands it on
    expected = vtk_to_numpy(mapped.GetPolys().GetConnectivityArray()).copy()
    del mapped
    gc.collect()
    junk = [np.full(expected.size, -7) for _ in range(20)]  # reuses whatever was freed
    tri = vtkTriangleFilter()
    tri.SetInputData(passed_on)
    tri.Update()
    del junk
    return np.array_equal(vtk_to_numpy(passed_on.GetPolys().GetConnectivityArray()), expected)


def main(out, image):
    if not cells_outlive_their_arrays():
        raise SystemExit("the output cells lost their memory")
    controller = vtkMultiProcessController.GetGlobalController()
    rank, size = controller.GetLocalProcessId(), controller.GetNumberOfProcesses()
    for case, (mesh_name, stages) in cases(image).items():
        for source_name, make_source in SOURCES.items():
            mesh = type(MESHES[mesh_name])()
            mesh.DeepCopy(MESHES[mesh_name])
            source, keep_alive = make_source(mesh)  # and the Python algorithms before it
            last = run_filters(source, stages)
            last.UpdatePiece(rank, size, 0)
            piece = last.GetOutputDataObject(0)
            ids, values = corners(piece)
            ghost_cells = piece.GetCellData().GetArray(GHOST)
            point_ids = piece.GetPointData().GetGlobalIds()
            ghost_points = piece.GetPointData().GetArray(GHOST)
            own_points = (np.ones(piece.GetNumberOfPoints(), bool) if ghost_points is None else
                          vtk_to_numpy(ghost_points) & vtkDataSetAttributes.DUPLICATEPOINT == 0)
            np.savez(
                Path(out) / f"{case}-{source_name}-{rank}.npz", cells=ids,
                n_cells=mesh.GetNumberOfCells(), size=size,
                ghost_cells_left=0 if ghost_cells is None else
                int((vtk_to_numpy(ghost_cells) != 0).sum()),
                own_point_ids=np.zeros(0, np.int64) if point_ids is None else
                vtk_to_numpy(point_ids)[own_points],
                **values)
    for case, (mesh_name, cls) in GATHERED.items():
        for source_name, make_source in SOURCES.items():
            mesh = type(MESHES[mesh_name])()
            mesh.DeepCopy(MESHES[mesh_name])
            source, keep_alive = make_source(mesh)
            last = run_filters(source, [(cls, {})])
            last.UpdatePiece(rank, size, 0)
            for end, piece in (("in", last.GetInputDataObject(0, 0)),
                               ("out", last.GetOutputDataObject(0))):
                writer = vtkXMLPolyDataWriter()
                writer.SetInputData(piece)
                name = f"gathered-{case}-{source_name}-{rank}-{end}.vtp"
                writer.SetFileName(str(Path(out) / name))
                writer.Write()
    for source_name, make_source in SOURCES.items():
        (Path(out) / source_name).mkdir(exist_ok=True)
        mesh = type(MESHES["sphere"])()
        mesh.DeepCopy(MESHES["sphere"])
        source, keep_alive = make_source(mesh)
        writer = run_filters(source, [(filters.TexturedMeshWriter, {})])
        writer.SetFileName(str(Path(out) / source_name / "mesh.glb"))
        writer.Write()
    print(f"rank {rank} of {size}: done")


if __name__ == "__main__":
    main(*sys.argv[1:3])
