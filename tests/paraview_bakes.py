"""Run by ParaView's pvbatch (tests/test_paraview.py): the ray bakes on pieces, under MPI.

``pvbatch paraview_bakes.py OUT`` (one rank) or ``mpiexec -n N pvbatch --symmetric
paraview_bakes.py OUT``: every rank bakes each ray bake (the normal map, height,
position and ID maps) of a fine sphere on a coarse one (spherical texture coordinates
mapped on the ranks), both coming from two sources
that answer piece requests (tests/pieces.py's own, and a serial reader followed by VTK's
vtkRedistributeDataSetFilter and vtkGhostCellsGenerator, as in ParaView), and writes
OUT/<bake>-<source>-<rank>.npz: the image and mask it got (empty where it got none).
"""

import sys
from pathlib import Path

import numpy as np
from paraview_pieces import SOURCES
from pieces import run_filters, sphere
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkParallelCore import vtkMultiProcessController

from pvtexmap import filters
from pvtexmap.imagedata import read_image

BAKES = ("BakeNormalMap", "BakeHeight", "BakePosition", "BakeIds")
SIZE = 48


def meshes():
    """The coarse sphere (mapped in the pipeline), and the fine one with its exact point
    normals and a cell array of material ids."""
    low = sphere(theta=16, phi=12)
    high = sphere(theta=48, phi=32)
    points = vtk_to_numpy(high.GetPoints().GetData())
    normals = numpy_to_vtk(points / np.linalg.norm(points, axis=1)[:, None], deep=True)
    normals.SetName("Normals")
    high.GetPointData().SetNormals(normals)
    ids = numpy_to_vtk(np.arange(high.GetNumberOfCells()) % 5, deep=True)
    ids.SetName("Material Ids")
    high.GetCellData().AddArray(ids)
    return low, high


def main(out):
    controller = vtkMultiProcessController.GetGlobalController()
    rank, size = controller.GetLocalProcessId(), controller.GetNumberOfProcesses()
    for name in BAKES:
        for source_name, make_source in SOURCES.items():
            low, high = meshes()
            sources = make_source(low), make_source(high)  # with the algorithms before them
            bake = run_filters(sources[0][0], [(filters.TextureMapToSphere, {}),
                                               (getattr(filters, name), {"SetSize": SIZE})])
            bake.SetInputConnection(1, sources[1][0].GetOutputPort())
            bake.UpdatePiece(rank, size, 0)
            image = bake.GetOutputDataObject(0)
            held = image.GetNumberOfPoints() > 0
            mask = image.GetPointData().GetArray("Bake Mask") if held else None
            np.savez(Path(out) / f"{name}-{source_name}-{rank}.npz",
                     image=read_image(image) if held else np.zeros(0),
                     mask=vtk_to_numpy(mask) if held else np.zeros(0))
    print(f"rank {rank} of {size}: bakes done")


if __name__ == "__main__":
    main(sys.argv[1])
