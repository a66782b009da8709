"""
Photos onto a mesh: projection from calibrated cameras
======================================================

A photograph, and the camera that took it, give a mesh texture coordinates:
each point gets the pixel it lands on (``mesh.texmap.project(camera)``). A
plain pinhole projection would paint the photo through the mesh onto every
surface behind the one the camera saw; ``project`` marks each point
``"Visible"`` only where it faces the camera and no other part of the mesh
hides it (a ray to the camera through the ray engine of the bakers).

Several photos become one texture for the mesh's own layout with
``mesh.texmap.bake_views``: every texel takes the colour of the views that
see it, weighted by how squarely each camera sees the surface.

Here the "photos" are two PyVista renders of the textured globe (PyVista's
bundled Earth), taken from opposite sides; they are baked back onto the bare
globe and shown beside the original.
"""

# %%
# The original: PyVista's globe with its Earth texture, mapped with
# ``spherical`` (z up, the seam where the image puts it).
import numpy as np
import pyvista as pv
from pyvista import examples

import pvtexmap  # noqa: F401  (registers mesh.texmap)

earth = examples.load_globe_texture()
globe = pv.Sphere(radius=1, theta_resolution=120, phi_resolution=120)
globe = globe.texmap.spherical(up="z", seam=180)

# %%
# Two "photos": unlit renders from opposite sides, each with its camera (the
# plotter's camera, copied: ``project`` and ``bake_views`` take it as it is,
# with the render's size).
views = []
for position in [(4.6, 1.7, 1.4), (-4.6, -1.7, -0.9)]:
    pl = pv.Plotter(window_size=(640, 480))
    pl.add_mesh(globe, texture=earth, lighting=False)
    pl.camera_position = [position, (0, 0, 0), (0, 0, 1)]
    views.append((pl.screenshot(), pl.camera.copy()))

# %%
# One photo projected onto the bare sphere: its texture coordinates come from the
# camera, and only the visible half reads the photo.
photo, camera = views[0]
projected = pv.Sphere(radius=1, theta_resolution=120, phi_resolution=120).texmap.project(
    camera, image_size=(640, 480))
print(f"{projected['Visible'].mean():.0%} of the points are visible from the first camera")

# %%
# Both photos baked into one texture for the globe's own (spherical) layout.
# Texels neither camera sees (a band between the two views, and the poles) stay
# black and are counted in a warning.
import warnings

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    baked, mask = globe.texmap.bake_views(views, size=(1024, 512))
print(f"{np.count_nonzero(mask & pvtexmap.names.TEXEL_MISSED)} texels seen by no view")

# %%
# The original, the first photo projected with its visibility (the hidden part
# grey), and the globe with the texture baked from both photos.
pl = pv.Plotter(shape=(1, 3), window_size=(1200, 420))
pl.subplot(0, 0)
pl.add_mesh(globe, texture=earth)
pl.add_text("original", font_size=10)
pl.subplot(0, 1)
visible = projected.threshold(0.5, scalars="Visible", preference="point", all_scalars=True)
pl.add_mesh(visible, texture=pv.Texture(photo))
pl.add_mesh(projected, color="grey", opacity=0.3)
pl.add_text("photo 1 projected", font_size=10)
pl.subplot(0, 2)
pl.add_mesh(globe, texture=pv.Texture(baked))
pl.add_text("both photos baked", font_size=10)
pl.link_views()
pl.camera_position = [(4.6, 1.7, 1.4), (0, 0, 0), (0, 0, 1)]
pl.show()
