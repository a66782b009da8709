"""
A VTK pipeline with ``pvtexmap.filters``
========================================

The filters are VTK algorithms (``VTKPythonAlgorithmBase``), used exactly like
VTK's own: ``SetInputConnection``, ``SetX`` options, ``Update``. They import
only numpy and VTK, so the same pipeline runs in ParaView's ``pvbatch``.
"""

# %%
# Source -> TextureMapToSphere -> mapper, with a VTK texture. The pipeline is
# plain VTK; PyVista only hosts the render window here.
import pyvista as pv
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

from pvtexmap.filters import TextureMapToSphere
from pvtexmap.plotting import checker

source = vtkSphereSource()
source.SetThetaResolution(48)
source.SetPhiResolution(24)

mapping = TextureMapToSphere()
mapping.SetInputConnection(source.GetOutputPort())
mapping.SetUp(0, 0, 1)  # vtkSphereSource puts its poles on z

mapper = vtkPolyDataMapper()
mapper.SetInputConnection(mapping.GetOutputPort())
actor = vtkActor()
actor.SetMapper(mapper)
actor.SetTexture(pv.Texture(checker(1024, 512, squares=8)))

pl = pv.Plotter()
pl.add_actor(actor)
pl.camera_position = [(3, -1, 1.2), (0, 0, 0), (0, 0, 1)]
pl.show()

# %%
# Options are pipeline state: changing one marks the filter modified and the
# next render re-executes it.
mapping.SetSplitSeams(False)
mapping.Update()
print("points without the split:", mapping.GetOutput().GetNumberOfPoints())
mapping.SetSplitSeams(True)
mapping.Update()
print("points with the split:   ", mapping.GetOutput().GetNumberOfPoints())

# %%
# A chain of filters: a cube map on a triangulated box.
from vtkmodules.vtkFiltersCore import vtkTriangleFilter
from vtkmodules.vtkFiltersSources import vtkCubeSource

from pvtexmap.filters import TextureMapToCube

cube = vtkCubeSource()
triangles = vtkTriangleFilter()
triangles.SetInputConnection(cube.GetOutputPort())
cube_map = TextureMapToCube()
cube_map.SetInputConnection(triangles.GetOutputPort())
cube_map.Update()

pl = pv.Plotter()
pl.add_mesh(pv.wrap(cube_map.GetOutput()), texture=pv.Texture(checker(1024, 768, squares=12)))
pl.camera_position = "iso"
pl.show()
