"""
Cylindrical mapping
===================

``mesh.texmap.cylindrical()`` takes u from the angle around the axis (as the
spherical map does) and v from the height along it, scaled to [0, 1]. The
seam is split like the sphere's (and points on the axis, such as the centres
of caps, are split per triangle, like the sphere's poles). ``pv.Cylinder()``
lies along x: ``up="x"``.
"""

# %%
import numpy as np
import pyvista as pv

from pvtexmap.plotting import checker, plot_uv

can = pv.Cylinder(radius=0.5, height=1.5, resolution=40, capping=False)
can = can.triangulate().subdivide(1)
mapped = can.texmap.cylindrical(up="x")
image = checker(1024, 512, squares=8)

pl = pv.Plotter()
pl.add_mesh(mapped, texture=pv.Texture(image))
pl.camera_position = [(2.5, 2.5, 1.2), (0, 0, 0), (1, 0, 0)]
pl.show()

# %%
# Texture space: the side wraps once around; the seam edges (red) are the two
# sides of the cut.
plot_uv(mapped, texture=image)

# %%
# A tilted axis: the mapping follows ``up`` (and ``center``, the surface's
# area-weighted centroid by default).
angle = np.radians(40)
tilted = can.rotate_z(40)
up = (np.cos(angle), np.sin(angle), 0.0)
pl = pv.Plotter()
pl.add_mesh(tilted.texmap.cylindrical(up=up), texture=pv.Texture(image))
pl.camera_position = [(2.5, 2.5, 1.2), (0, 0, 0), (0, 0, 1)]
pl.show()
