"""Run by ParaView's pvbatch (tests/test_paraview.py): the filters on pieces, under MPI.

``pvbatch paraview_pieces.py OUT NORMAL_MAP`` (one rank) or ``mpiexec -n N
pvbatch --symmetric paraview_pieces.py OUT NORMAL_MAP``: every rank maps its
piece of each test mesh, coming from two sources that answer piece and ghost
requests (tests/pieces.py's own, and a serial reader followed by VTK's
vtkRedistributeDataSetFilter and vtkGhostCellsGenerator, as in ParaView), and
writes OUT/<case>-<source>-<rank>.npz: the global cell ids of its own cells,
their corners' values, and what is left of ghosts and global ids.
"""

import sys
from pathlib import Path

import numpy as np
from pieces import GHOST, FirstPieceSource, PieceSource, cases, corners, meshes, run_filters
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkDataSetAttributes
from vtkmodules.vtkFiltersGeometry import vtkGeometryFilter
from vtkmodules.vtkFiltersParallelDIY2 import vtkGhostCellsGenerator, vtkRedistributeDataSetFilter
from vtkmodules.vtkParallelCore import vtkMultiProcessController


MESHES = meshes()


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


def main(out, image):
    controller = vtkMultiProcessController.GetGlobalController()
    rank, size = controller.GetLocalProcessId(), controller.GetNumberOfProcesses()
    for case, (mesh_name, stages) in cases().items():
        for source_name, make_source in SOURCES.items():
            mesh = type(MESHES[mesh_name])()
            mesh.DeepCopy(MESHES[mesh_name])
            source, keep_alive = make_source(mesh)  # and the Python algorithms before it
            last = run_filters(source, stages, image)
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
    print(f"rank {rank} of {size}: done")


if __name__ == "__main__":
    main(*sys.argv[1:3])
