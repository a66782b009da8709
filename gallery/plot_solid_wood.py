"""
A solid wood texture: a 3-D texture
===================================

A solid texture is a volume the object is carved from: every point of the
surface takes the colour of the volume where it lies, so the grain runs on
through edges and no seam or UV layout is needed. ``mesh.texmap.solid()`` maps
the mesh's bounding box into [0, 1]^3 as 3-component texture coordinates, and
:func:`pvtexmap.textures.wood` makes a seeded volume of growth rings.
:func:`pvtexmap.plotting.add_3d_textured_mesh` uploads it as an OpenGL 3-D
texture and looks it up per pixel, so the rings stay sharp on a coarse mesh
where colours sampled at its points blur them away.
"""

# %%
# PyVista's ant (a few hundred triangles), carved from a block of wood whose
# trunk runs along the ant's body (u, its x axis).
import pyvista as pv
from pyvista import examples

from pvtexmap.plotting import add_3d_textured_mesh, plot_texture
from pvtexmap.textures import checker_3d, marble, wood

ant = examples.load_ant()
carved = ant.texmap.solid()
volume = wood(80, rings=12, noise=0.35, axis="u", seed=4)
print(f"{ant.n_cells} triangles; the wood is {volume.shape[2]} x {volume.shape[1]} x "
      f"{volume.shape[0]} texels")

# %%
# Left: the volume sampled at the points (``mesh.texmap.sample``) and blended
# between them. Right: the volume looked up per pixel on the GPU.
pl = plot_texture(carved, volume, window_size=(1000, 450), show=False)
pl.camera_position = [(45, -60, 45), (0, 0, 0), (0, 0, 1)]
pl.show()

# %%
# Marble and a 3-D checker (nearest texels: cubes with sharp faces) on the
# same coordinates, per pixel.
pl = pv.Plotter(shape=(1, 2), window_size=(1000, 450))
add_3d_textured_mesh(pl, carved, marble(64, veins=5, seed=2), specular=0.4)
pl.subplot(0, 1)
add_3d_textured_mesh(pl, carved, checker_3d(64, squares=6), method="nearest")
pl.link_views()
pl.camera_position = [(45, -60, 45), (0, 0, 0), (0, 0, 1)]
pl.show()
