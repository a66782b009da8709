"""
A CT-like volume painted onto an isosurface
===========================================

A volume in world space (a ``pyvista.ImageData``: a scan, a simulation field)
paints a surface where the surface lies in it: no texture coordinates are
needed, the volume's origin, spacing and direction place it.
:func:`pvtexmap.plotting.add_3d_textured_mesh` uploads the volume as an OpenGL
3-D texture and samples it at every pixel, so structure finer than the surface's
triangles (vessels, bone texture, noise) shows; per-point sampling
(``mesh.texmap.sample(volume)``) sees the volume only at the points.

The volume here is procedural (nothing is downloaded): a "body" whose outline
an isosurface follows, and a CT-like density inside it made of organs, a bone,
thin vessels and turbulent tissue (:func:`pvtexmap.textures.turbulence`).
"""

# %%
# The phantom: 96^3 voxels over a 2 x 2 x 2 box, the density in Hounsfield-like
# units. The body's outline is a smooth field of its own.
import numpy as np
import pyvista as pv

from pvtexmap.plotting import add_3d_textured_mesh, plot_texture
from pvtexmap.textures import turbulence

n = 96
volume = pv.ImageData(dimensions=(n, n, n), spacing=(2 / (n - 1),) * 3, origin=(-1, -1, -1))
x, y, z = volume.points.T
body = (x / 0.8) ** 2 + (y / 0.6) ** 2 + (z / 0.9) ** 2  # 1 on the skin
tissue = 40 + 60 * turbulence((volume.points + 1) / 2, scale=4, octaves=4, seed=7)
organ = np.exp(-(((x + 0.3) / 0.25) ** 2 + (y / 0.3) ** 2 + ((z - 0.2) / 0.35) ** 2))
spine = np.exp(-(((x) / 0.12) ** 2 + ((y + 0.4) / 0.12) ** 2))
vessels = np.exp(-((np.sin(9 * x + 3 * z) * np.cos(7 * y - 2 * z)) / 0.06) ** 2)
density = tissue + 120 * organ + 900 * spine + 250 * vessels * (body < 1.1)
volume["body"] = body
volume["density"] = np.where(body < 1.3, density, -1000.0)  # air outside the body
print(f"density from {volume['density'].min():.0f} to {volume['density'].max():.0f}")

# %%
# The skin (the body field's isosurface at 0.85, just under its outline), from a
# coarser copy of the volume: a few thousand triangles, as a segmentation gives.
coarse = volume.extract_subset((0, n - 1, 0, n - 1, 0, n - 1), rate=(4, 4, 4))
skin = coarse.contour([0.85], scalars="body").triangulate()
volume.set_active_scalars("density")
print(f"the skin: {skin.n_cells} triangles; the volume: {volume.n_points} voxels")

# %%
# The density painted onto the skin through a bone-like colour map. Left:
# sampled at the skin's points and blended between them. Right: sampled per
# pixel on the GPU; the vessels under the skin and the tissue's noise show.
pl = plot_texture(skin, volume, cmap="bone", clim=(-50, 450), window_size=(1000, 450),
                  show=False)
pl.camera_position = [(2.6, -2.6, 1.6), (0, 0, 0), (0, 0, 1)]
pl.show()

# %%
# The body cut open above its middle, the cross-section a plane clipped to the
# body's outline: the organ, the spine and the vessels inside, with no texture
# coordinates on any of it.
lower = skin.clip("z", origin=(0, 0, 0.1))  # the part below the cut
cut = pv.Plane(center=(0, 0, 0.1), i_size=2, j_size=2, i_resolution=80, j_resolution=80)
cut["body"] = (cut.points[:, 0] / 0.8) ** 2 + (cut.points[:, 1] / 0.6) ** 2 + 0.1 ** 2 / 0.81
cut = cut.clip_scalar(scalars="body", value=0.85).extract_surface(algorithm="dataset_surface")
pl = pv.Plotter(window_size=(700, 600))
for part in (lower, cut.triangulate()):
    add_3d_textured_mesh(pl, part, volume, cmap="bone", clim=(-50, 450), specular=0.2)
pl.camera_position = [(1.8, -2.2, 2.6), (0, 0, -0.2), (0, 0, 1)]
pl.show()
