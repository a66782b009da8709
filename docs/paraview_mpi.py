"""A detailed surface on MPI ranks: atlas, normal-map bake, one GLB.

    mpiexec -n 2 pvbatch --symmetric paraview_mpi.py OUT [DETAIL] [SIZE]

(with more ranks than cores, Open MPI needs --oversubscribe; as root,
--allow-run-as-root). Each rank runs this script on its own piece of two
meshes ParaView splits over the ranks:

- the detailed surface: ParaView's sphere of ``DETAIL`` (default 1024)
  segments round and half as many from pole to pole, 2 * DETAIL * (DETAIL / 2
  - 2) triangles (a million by default), its points pushed out and in by a
  procedural ripple (a Calculator writing the coordinates), with its normals
  and GlobalIds;
- the mesh to texture: a coarse sphere of the same size.

The coarse sphere gets an atlas (its pieces are gathered into rank 0, which
charts the whole of it and sends every rank its own cells back), then the
detailed surface is baked into a ``SIZE`` x ``SIZE`` (default 1024) normal
map on the atlas: each rank casts every texel's ray against its own piece of
the detailed surface, which never leaves its rank, and the nearest hit over
the ranks wins. Rank 0 saves the image as OUT/ripples_normal.png and writes
OUT/ripples.glb with pvtexmap's writer: the coarse sphere, its atlas and the
normal map as its material's, in one file from the pieces of every rank.
pvtexmap must be importable in ParaView's Python (see the README, "In
ParaView and under MPI").
"""

import sys
from pathlib import Path

from paraview import servermanager
from paraview.simple import (Calculator, GenerateGlobalIds, GenerateSurfaceNormals, LoadPlugin,
                             Sphere)
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkParallelCore import vtkMultiProcessController

import pvtexmap.paraview_plugin as plugin  # first: ParaView 5.11 on Python 3.11 needs it

LoadPlugin(plugin.__file__, remote=False, ns=globals())

out = Path(sys.argv[1] if len(sys.argv) > 1 else "pvtexmap-mpi")
detail = int(sys.argv[2]) if len(sys.argv) > 2 else 1024
size = int(sys.argv[3]) if len(sys.argv) > 3 else 1024
controller = vtkMultiProcessController.GetGlobalController()
rank, ranks = controller.GetLocalProcessId(), controller.GetNumberOfProcesses()
if rank == 0:
    out.mkdir(parents=True, exist_ok=True)

# the detailed surface: ripples of 3% of the radius, eight to a quarter turn
sphere = Sphere(ThetaResolution=detail, PhiResolution=detail // 2)
rippled = Calculator(Input=sphere, CoordinateResults=1, ResultArrayName="rippled",
                     Function="coords*(1+0.03*sin(32*coordsX)*sin(32*coordsY)*sin(32*coordsZ))")
# GlobalIds: a texel's ray that hits two pieces at one distance takes the lower cell's
detailed = GenerateGlobalIds(Input=GenerateSurfaceNormals(Input=rippled, Splitting=0))

coarse = Sphere(ThetaResolution=48, PhiResolution=24)
atlas = pvtexmapTextureMapToAtlas(Input=coarse)  # noqa: F821 (LoadPlugin made it)
baked = pvtexmapBakeNormalMap(Input=atlas, High=detailed, Size=[size, size])  # noqa: F821
baked.UpdatePipeline()

png = out / "ripples_normal.png"
image = baked.GetClientSideObject().GetOutputDataObject(0)  # the whole image on rank 0
if rank == 0:
    image.GetPointData().SetActiveScalars("Normal Map")  # row 0 at the bottom, as PNG's writer
    writer = vtkPNGWriter()
    writer.SetInputData(image)
    writer.SetFileName(str(png))
    writer.Write()
controller.Barrier()  # every rank's writer looks for the image
glb = servermanager.writers.pvtexmapTexturedMeshWriter(
    Input=atlas, FileName=str(out / "ripples.glb"), NormalMap=str(png))
glb.UpdatePipeline()  # rank 0 writes the file, from every rank's cells

piece = atlas.GetClientSideObject().GetOutputDataObject(0)
high = detailed.GetClientSideObject().GetOutputDataObject(0)
print(f"rank {rank} of {ranks}: atlas of {piece.GetNumberOfCells()} cells here, "
      f"{high.GetNumberOfCells()} detailed triangles here, baked {size} x {size}"
      + (f", wrote {out / 'ripples.glb'}" if rank == 0 else ""))
