"""
Baking a scalar field into a texture
====================================

A field computed on a fine mesh, shown on a coarse one: per-point colours on
the coarse mesh can only interpolate between its few points, but a texture
baked from the fine mesh (``coarse.texmap.bake(source=fine, ...)``, each texel
taking the value at the fine mesh's nearest surface point) keeps the detail.
With ``cmap`` the scalar goes through a colour map into an RGB texture.
"""

# %%
# The field: interference of two waves on a sphere, computed at the fine mesh's
# points.
import numpy as np
import pyvista as pv

fine = pv.Sphere(theta_resolution=200, phi_resolution=200)
x, y, z = fine.points.T
fine["waves"] = np.sin(14 * x + 4 * y) * np.cos(11 * z - 5 * y)

coarse = pv.Sphere(theta_resolution=20, phi_resolution=20).texmap.atlas()
coarse = coarse.sample(fine)  # per-point values for comparison

# %%
# Bake it into a 1024 x 1024 RGB texture through viridis, over the field's range.
images, mask = coarse.texmap.bake(source=fine, arrays="waves", size=1024, cmap="viridis",
                                  clim=(-1, 1))
texture = pv.Texture(images["waves"])
coarse.texmap.plot_uv(texture=images["waves"], show_edges=False)

# %%
# Left: the fine mesh, coloured per point. Middle: the coarse mesh, coloured per
# point. Right: the coarse mesh with the baked texture.
pl = pv.Plotter(shape=(1, 3), window_size=(1200, 420))
pl.subplot(0, 0)
pl.add_mesh(fine, scalars="waves", cmap="viridis", clim=(-1, 1), show_scalar_bar=False)
pl.add_text(f"fine ({fine.n_cells} triangles)", font_size=10)
pl.subplot(0, 1)
pl.add_mesh(coarse, scalars="waves", cmap="viridis", clim=(-1, 1), show_scalar_bar=False,
            smooth_shading=True)
pl.add_text(f"coarse ({coarse.n_cells} triangles), per point", font_size=10)
pl.subplot(0, 2)
pl.add_mesh(coarse, texture=texture, smooth_shading=True)
pl.add_text("coarse + baked texture", font_size=10)
pl.link_views()
pl.show()
