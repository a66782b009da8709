"""
From a detailed mesh to a normal-mapped GLB
===========================================

The whole chain a detailed, unmapped surface (a scan, a sculpt, an isosurface)
takes to a light model a glTF viewer shows with its detail:

1. ``detailed.texmap.decimate(0.95)``: the low copy, by quadric edge collapse.
   The detailed mesh has no texture coordinates, so this is VTK's quadric
   decimation (no PyMeshLab needed); the low mesh gets smooth normals of its own.
2. ``low.texmap.atlas()``: texture coordinates for the low mesh, charts packed
   into the square. Unwrap the low mesh, not the detailed one: the atlas of
   5,000 triangles takes about a second, of 100,000 most of a minute.
3. ``low.texmap.tangents()``: the MikkTSpace frames the bake writes the normals
   in, and which the GLB carries so that viewers decode the map with them.
4. ``low.texmap.bake_normal_map(detailed)``: the detailed normals in those frames.
5. ``low.texmap.save("low.glb", normal_map=image)``.

On the 100,000-triangle mesh below the chain takes 1.6-4.5 s on two cores
(``benchmarks/bench_chain.py`` times each step). The bumps are finer than the
5,000 triangles can hold: their shape is gone from the low mesh, and the normal
map brings their shading back.
"""

# %%
# The detailed mesh: 100,000 triangles with fine bumps pushed out along the
# normals, and no texture coordinates.
import tempfile
from pathlib import Path

import numpy as np
import pyvista as pv

import pvtexmap
from pvtexmap.bake import missed
from pvtexmap.plotting import add_normal_mapped_mesh

detailed = pv.Sphere(theta_resolution=250, phi_resolution=202)
direction = detailed.points / np.linalg.norm(detailed.points, axis=1)[:, None]
bumps = np.prod(np.sin(30 * direction), axis=1)
detailed.points = direction * (0.5 + 0.01 * bumps)[:, None]
detailed.clear_data()  # the sphere's normals no longer fit its points

# %%
# Decimate to 5,000 triangles, unwrap, compute the frames, bake, save (into a
# scratch folder here).
low = detailed.texmap.decimate(0.95)
low = low.texmap.atlas().texmap.tangents()
image, mask = low.texmap.bake_normal_map(detailed, size=1024)
glb = Path(tempfile.mkdtemp()) / "low.glb"
low.texmap.save(glb, normal_map=image)
print(f"detailed: {detailed.n_cells} triangles; low: {low.n_cells} triangles, "
      f"{missed(mask)} texels missed")

# %%
# The GLB read back: the low mesh with its normal map, beside the low mesh
# without it and the detailed mesh. The light shows the same bumps on the last two.
back, materials = pvtexmap.read(glb)
pl = pv.Plotter(shape=(1, 3), window_size=(1200, 420))
pl.subplot(0, 0)
pl.add_mesh(back, color="white", smooth_shading=True)
pl.add_text(f"low.glb without its map ({back.n_cells} triangles)", font_size=10)
pl.subplot(0, 1)
add_normal_mapped_mesh(pl, back, materials[0].normal_map)
pl.add_text("low.glb with its normal map", font_size=10)
pl.subplot(0, 2)
pl.add_mesh(detailed, color="white", smooth_shading=True)
pl.add_text(f"detailed ({detailed.n_cells} triangles)", font_size=10)
pl.link_views()
pl.camera_position = [(1.9, 0.9, 1.6), (0, 0, 0), (0, 1, 0)]
pl.show()
