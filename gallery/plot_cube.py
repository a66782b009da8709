"""
Cube map in the cross layout
============================

``mesh.texmap.cube()`` sends each triangle to the face of the dominant axis of
its normal and lays the six faces out as a cross of 4 x 3 equal cells, for a
4:3 image::

          +Y
     -X   +Z   +X   -Z
          -Y

All faces share one scale, so texels stay square, and edges between
neighbouring cells of the cross stay continuous: a cube has exactly 7 cut
edges.
"""

# %%
import pyvista as pv

from pvtexmap.plotting import checker, plot_uv, seam_edges

box = pv.Box(bounds=(-1, 1, -0.6, 0.6, -0.8, 0.8), level=3).triangulate()
mapped = box.texmap.cube()
image = checker(1024, 768, squares=12)

pl = pv.Plotter()
pl.add_mesh(mapped, texture=pv.Texture(image))
pl.camera_position = "iso"
pl.show()

# %%
# The cross in texture space, drawn with the image's 4:3 aspect. The box is
# not a cube, so its faces fill only part of their cells.
plot_uv(mapped, texture=image)

# %%
# On a unit cube the cut edges are the 7 the cross needs, each drawn on both
# of its sides.
cube = pv.Cube().triangulate().texmap.cube()
print("seam edges in the layout:", len(seam_edges(cube)))
plot_uv(cube, texture=image)

# %%
# ``layout="faces"`` gives every face the whole texture.
pl = pv.Plotter()
pl.add_mesh(box.texmap.cube(layout="faces"), texture=pv.Texture(checker(512, 512)))
pl.camera_position = "iso"
pl.show()
