"""
Iso-bands drawn per pixel: a 1-D texture
========================================

A 1-D texture colours a mesh by a scalar. ``mesh.texmap.scalar_coordinates(name)``
turns the scalar into a 1-component texture coordinate u in [0, 1] (its range,
or ``clim``), and :func:`pvtexmap.textures.bands` makes a texture of flat colour
bands with thin contour lines between them. The GPU looks the texture up at
every pixel (:func:`pvtexmap.plotting.add_1d_textured_mesh`), with u interpolated
across each triangle: the band edges land on the field's iso-lines, inside the
triangles, sharp. Colours computed at the points and blended between them (what
``add_mesh(scalars=...)`` shows) can only smear a band across a triangle.
"""

# %%
# A field on a coarse mesh: PyVista's random hills, decimated to a few hundred
# triangles, their elevation as the scalar.
import pyvista as pv
from pyvista import examples

from pvtexmap.imagedata import color_table
from pvtexmap.plotting import add_1d_textured_mesh, plot_texture
from pvtexmap.textures import bands

hills = examples.load_random_hills().decimate(0.95)
hills["Elevation"] = hills.points[:, 2]
mapped = hills.texmap.scalar_coordinates("Elevation")
print(f"{hills.n_cells} triangles; u from {mapped.active_texture_coordinates.min():.2f} "
      f"to {mapped.active_texture_coordinates.max():.2f}")

# %%
# Twelve bands through viridis with contour lines between them. Left: the same
# texture sampled at the points (``mesh.texmap.sample``) and blended between
# them. Right: per pixel on the GPU.
texture = bands(12, width=0.12, colors=color_table("viridis"))
pl = plot_texture(mapped, texture, window_size=(1000, 450), show=False)
pl.camera_position = [(30, -25, 35), (0, 10, 3), (0, 0, 1)]
pl.show()

# %%
# A colour map is a 1-D texture too: given by name and filtered linearly, it
# colours the hills smoothly and still per pixel (VTK's "interpolate scalars
# before mapping", for any texture). Here over a fixed range (``clim``) and with
# the colour map's end colours clamped beyond it.
pl = pv.Plotter(window_size=(800, 500))
clamped = hills.texmap.scalar_coordinates("Elevation", clim=(2.0, 6.0))
add_1d_textured_mesh(pl, clamped, "magma", method="linear", smooth_shading=True)
pl.camera_position = [(30, -25, 35), (0, 10, 3), (0, 0, 1)]
pl.show()
