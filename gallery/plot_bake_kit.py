"""
The whole bake set from one detailed mesh
=========================================

A detailed surface (a sphere with deep bumps, 120k triangles, two materials)
and its coarse copy with an atlas. Every map a texture artist bakes comes from
the same rasterizer and ray engine: each texel's point on the detailed mesh is
where the ray along the coarse mesh's normal meets it, and from there

- ambient occlusion casts cosine-weighted rays about the detailed normal,
- thickness casts them inwards to the far side,
- the height map holds the distance along the coarse normal, which
  ``normal_map_from_height`` turns into a normal map in the coarse mesh's
  tangent frames,
- the ID map colours the detailed mesh's ``"Material Ids"``.

``padding="fill"`` fills every texel outside the charts (push-pull), so no mip
level of these textures shows the background.
"""

# %%
# The two meshes.
import numpy as np
import pyvista as pv

from pvtexmap.bake import colorize
from pvtexmap.imagedata import color_table
from pvtexmap.plotting import add_normal_mapped_mesh

detailed = pv.Sphere(theta_resolution=250, phi_resolution=250)
direction = detailed.points / np.linalg.norm(detailed.points, axis=1)[:, None]
bumps = np.sin(7 * direction[:, 0]) * np.sin(7 * direction[:, 1]) * np.sin(7 * direction[:, 2])
detailed.points = direction * (0.5 + 0.05 * bumps)[:, None]
detailed.clear_data()
detailed = detailed.compute_normals(split_vertices=False, auto_orient_normals=True)
centres = detailed.cell_centers().points
detailed.cell_data["Material Ids"] = (centres[:, 2] > 0.15).astype(np.int32)

coarse = pv.Sphere(theta_resolution=28, phi_resolution=28).texmap.atlas().texmap.tangents()
print(f"detailed: {detailed.n_cells} triangles, coarse: {coarse.n_cells} triangles")

# %%
# Bake the set at 512 x 512 (occlusion and thickness with 32 rays per texel).
size, rays = 512, 32
occlusion, mask, _ = coarse.texmap.bake_ao(high=detailed, size=size, samples=rays,
                                           max_distance=0.3, padding="fill")
thickness, _, (_, thickest) = coarse.texmap.bake_thickness(high=detailed, size=size,
                                                           samples=rays, max_distance=1.2,
                                                           padding="fill")
# the height keeps its padding rings (extrapolated from each chart), so the slopes
# normal_map_from_height takes at a chart's edge read that chart
height, _, value_range = coarse.texmap.bake_height(detailed, size=size)
normal, _ = coarse.texmap.normal_map_from_height(height, value_range=value_range,
                                                 padding="fill")
ids, _, _ = coarse.texmap.bake_ids(high=detailed, size=size, padding="fill")
print(f"occlusion {occlusion.min() / 255:.2f}..{occlusion.max() / 255:.2f}, thickness up to "
      f"{thickest:g}, height {value_range[0]:.3f}..{value_range[1]:.3f}")

# %%
# The maps on the coarse mesh, beside the detailed mesh itself. Grey levels and
# colour maps make the scalar maps RGB textures.


viridis, greys = color_table("viridis"), color_table("gray")
maps = {
    "ambient occlusion": colorize(occlusion / 255, greys, clim=(0.8, 1.0)),
    "thickness": colorize(thickness / 65535, viridis, clim=(0.5, 1.0)),
    "height": colorize(height / 65535, viridis, clim=(0, 1)),
    "material ids": ids,
}
pl = pv.Plotter(shape=(2, 3), window_size=(1200, 800))
for k, (title, image) in enumerate(maps.items()):
    pl.subplot(k // 3, k % 3)
    pl.add_mesh(coarse, texture=pv.Texture(image), smooth_shading=True)
    pl.add_text(title, font_size=10)
pl.subplot(1, 1)
add_normal_mapped_mesh(pl, coarse, normal)
pl.add_text("coarse + normal map from the height", font_size=10)
pl.subplot(1, 2)
pl.add_mesh(detailed, color="white", smooth_shading=True)
pl.add_text(f"detailed ({detailed.n_cells} triangles)", font_size=10)
pl.link_views()
pl.camera_position = [(1.9, 0.9, 1.6), (0, 0, 0), (0, 1, 0)]
pl.show()
