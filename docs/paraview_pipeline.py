"""pvtexmap in ParaView, on as many MPI ranks as you like.

    mpiexec -n 2 pvbatch --symmetric paraview_pipeline.py OUT

(with more ranks than cores, Open MPI needs --oversubscribe; as root,
--allow-run-as-root).

Every rank runs this script and maps its piece of ParaView's sphere: texture
coordinates around the whole sphere's centre, then a normal map through the
tangent frames (each piece asks for the ghost cells around it and drops them
again). OUT/bumped.pvtp holds one piece per rank, together what one rank
would give. pvtexmap must be importable in ParaView's Python (see the README,
"In ParaView and under MPI").
"""

import sys
from pathlib import Path

import numpy as np
from paraview.simple import GhostCellsGenerator, LoadPlugin, SaveData, Sphere
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkParallelCore import vtkMultiProcessController

import pvtexmap.paraview_plugin as plugin  # first: ParaView 5.11 on Python 3.11 needs it
from pvtexmap.textures import bricks_normal_map

LoadPlugin(plugin.__file__, remote=False, ns=globals())


def write_png(pixels, path):
    """An (H, W, 3) uint8 image, row 0 at the top, as a PNG file."""
    image = vtkImageData()
    image.SetDimensions(pixels.shape[1], pixels.shape[0], 1)
    # VTK: row 0 at the bottom
    rows_up = np.ascontiguousarray(pixels[::-1]).reshape(-1, pixels.shape[2])
    image.GetPointData().SetScalars(numpy_to_vtk(rows_up, deep=True))
    writer = vtkPNGWriter()
    writer.SetInputData(image)
    writer.SetFileName(str(path))
    writer.Write()


out = Path(sys.argv[1] if len(sys.argv) > 1 else "pvtexmap-paraview")
controller = vtkMultiProcessController.GetGlobalController()
normal_map = out / "bricks_normal.png"
if controller.GetLocalProcessId() == 0:
    out.mkdir(parents=True, exist_ok=True)
    write_png(bricks_normal_map(512, 256), normal_map)
controller.Barrier()  # the others read it

sphere = Sphere(ThetaResolution=128, PhiResolution=64)
pieces = GhostCellsGenerator(Input=sphere)  # ghost cells for whoever asks
mapped = pvtexmapTextureMapToSphere(Input=pieces)  # noqa: F821 (LoadPlugin made it)
bumped = pvtexmapApplyNormalMap(Input=mapped, Texture=str(normal_map), Strength=1.5)  # noqa: F821
SaveData(str(out / "bumped.pvtp"), proxy=bumped)

piece = bumped.GetClientSideObject().GetOutputDataObject(0)
ghosts = piece.GetCellData().GetArray("vtkGhostType")  # the ghost level the writer asked for
own = piece.GetNumberOfCells() - (0 if ghosts is None else int(np.count_nonzero(ghosts)))
print(f"rank {controller.GetLocalProcessId()} of {controller.GetNumberOfProcesses()}: "
      f"mapped {own} cells, wrote them to {out / 'bumped.pvtp'}")
