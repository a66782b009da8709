"""
Automatic UV atlas
==================

For a shape no projection fits, ``mesh.texmap.atlas()`` lets xatlas cut the
surface into charts and pack them into the unit square; points are split
along the chart boundaries. xatlas's chart and pack options pass through by
name.
"""

# %%
# The ant that ships with PyVista (no download).
import pyvista as pv
from pyvista import examples

from pvtexmap.plotting import checker, plot_uv

ant = examples.load_ant()
mapped = ant.texmap.atlas()
image = checker(512, 512, squares=16)

pl = pv.Plotter()
pl.add_mesh(mapped, texture=pv.Texture(image))
pl.camera_position = [(40, 30, 40), (0, 0, 0), (0, 1, 0)]
pl.show()

# %%
# The packed charts; the seam edges outline each one.
plot_uv(mapped, texture=image)

# %%
# A smoother shape gives fewer, larger charts: a torus, cut open by xatlas
# where its two loops must be cut. The seam edges outline the charts.
torus = pv.ParametricTorus(ringradius=1.0, crosssectionradius=0.4, u_res=48, v_res=24)
torus_mapped = torus.texmap.atlas()
plot_uv(torus_mapped, texture=image)

# %%
pl = pv.Plotter()
pl.add_mesh(torus_mapped, texture=pv.Texture(image))
pl.camera_position = [(3.5, -3.5, 3.5), (0, 0, 0), (0, 0, 1)]
pl.show()
