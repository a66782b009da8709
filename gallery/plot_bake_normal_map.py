"""
Baking a normal map from a detailed mesh
========================================

A detailed surface (a finely tessellated sphere with bumps pushed out along its
normals, 180k triangles) and a coarse one (1k triangles) with an automatic
atlas. ``coarse.texmap.bake_normal_map(detailed)`` casts a ray from every texel
of the coarse mesh along its interpolated normal, both ways, takes the detailed
mesh's normal where the ray meets it and writes it in the coarse mesh's
MikkTSpace tangent frame, so a renderer that decodes MikkTSpace maps (Blender,
glTF viewers, :func:`pvtexmap.plotting.add_normal_mapped_mesh`) shades the
coarse mesh like the detailed one.
"""

# %%
# The two meshes. The bumps are a smooth function of the direction, added to the
# radius.
import numpy as np
import pyvista as pv

from pvtexmap.bake import missed
from pvtexmap.names import TEXEL_COVERED, TEXEL_PADDING
from pvtexmap.plotting import add_normal_mapped_mesh

detailed = pv.Sphere(theta_resolution=300, phi_resolution=300)
direction = detailed.points / np.linalg.norm(detailed.points, axis=1)[:, None]
bumps = np.sin(9 * direction[:, 0]) * np.sin(9 * direction[:, 1]) * np.sin(9 * direction[:, 2])
detailed.points = direction * (0.5 + 0.02 * bumps)[:, None]
detailed.clear_data()  # the sphere's own normals, which compute_normals would keep
detailed = detailed.compute_normals(split_vertices=False, auto_orient_normals=True)

coarse = pv.Sphere(theta_resolution=24, phi_resolution=24).texmap.atlas().texmap.tangents()
print(f"detailed: {detailed.n_cells} triangles, coarse: {coarse.n_cells} triangles")

# %%
# Bake. The mask holds bit flags per texel: ``TEXEL_COVERED`` (1) in a chart,
# ``TEXEL_PADDING`` (2) in the padding around the charts (baked from the nearest
# chart triangle so bilinear lookups and mipmaps at chart edges read sensible
# values), and ``TEXEL_MISSED`` (4) on top of either where the ray found nothing.
image, mask = coarse.texmap.bake_normal_map(detailed, size=1024)
print(f"{np.count_nonzero(mask & TEXEL_COVERED)} texels in charts, "
      f"{np.count_nonzero(mask & TEXEL_PADDING)} padding, {missed(mask)} missed")
coarse.texmap.plot_uv(texture=image, show_edges=False)

# %%
# The coarse mesh alone, the coarse mesh with the baked map (per pixel on the
# GPU) and the detailed mesh. The light shows the same bumps on the last two.
pl = pv.Plotter(shape=(1, 3), window_size=(1200, 420))
pl.subplot(0, 0)
pl.add_mesh(coarse, color="white", smooth_shading=True)
pl.add_text(f"coarse ({coarse.n_cells} triangles)", font_size=10)
pl.subplot(0, 1)
add_normal_mapped_mesh(pl, coarse, image)
pl.add_text("coarse + baked normal map", font_size=10)
pl.subplot(0, 2)
pl.add_mesh(detailed, color="white", smooth_shading=True)
pl.add_text(f"detailed ({detailed.n_cells} triangles)", font_size=10)
pl.link_views()
pl.camera_position = [(1.9, 0.9, 1.6), (0, 0, 0), (0, 1, 0)]
pl.show()
