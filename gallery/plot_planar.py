"""
Planar mapping
==============

Project a surface onto a plane. With no arguments ``mesh.texmap.planar()`` fits
the least-squares plane through the points and scales u and v to [0, 1] over
the mesh; ``origin``, ``point_u`` and ``point_v`` give the plane explicitly, as
VTK's ``vtkTextureMapToPlane`` takes it.
"""

# %%
# A wavy sheet, tilted so the fitted plane is not an axis plane.
import numpy as np
import pyvista as pv

from pvtexmap.plotting import checker, plot_uv

sheet = pv.Plane(i_size=2, j_size=2, i_resolution=30, j_resolution=30).triangulate()
sheet.points[:, 2] = 0.15 * np.sin(3 * sheet.points[:, 0]) * np.cos(2 * sheet.points[:, 1])
sheet = sheet.rotate_x(35)

mapped = sheet.texmap.planar()
image = checker(512, 512, squares=8)

pl = pv.Plotter()
pl.add_mesh(mapped, texture=pv.Texture(image))
pl.camera_position = "iso"
pl.show()

# %%
# The layout in texture space: one chart, no seams, filling the unit square.
plot_uv(mapped, texture=image)

# %%
# An explicit plane: the points ``origin``, ``point_u`` and ``point_v`` get
# (0, 0), (1, 0) and (0, 1); here one texture repeat per half unit.
explicit = sheet.texmap.planar(origin=(-1, -1, 0), point_u=(-0.5, -1, 0), point_v=(-1, -0.5, 0))
pl = pv.Plotter()
pl.add_mesh(explicit, texture=pv.Texture(image))
pl.camera_position = "iso"
pl.show()
