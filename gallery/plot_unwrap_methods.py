"""
Atlas methods compared: xatlas, pvtexmap's own (LSCM, ARAP), and repacking
==========================================================================

``mesh.texmap.atlas()`` cuts a closed surface into charts and packs them into
one texture. ``method="xatlas"`` (the default) is xatlas's atlas;
``method="lscm"`` and ``method="arap"`` are pvtexmap's own: charts grown on
the normals, each flattened by that method, cut wherever one would fold or
overlap, packed at one texel density. ``mesh.texmap.repack()`` keeps a mesh's
own charts and packs them anew.

The mesh is a bumpy ball: a sphere pushed in and out along its normals.
"""

# %%
# Three atlases of one mesh, each judged on its own texture's texels (the field
# data ``"Atlas Size"``).
import warnings

import numpy as np
import pyvista as pv

from pvtexmap.plotting import plot_uv

ball = pv.Sphere(theta_resolution=40, phi_resolution=40).compute_normals()
bumps = 1 + 0.08 * np.sin(6 * ball.points[:, 0]) * np.cos(5 * ball.points[:, 1])
ball.points *= bumps[:, None]
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # xatlas's overlapping triangles, counted below
    atlases = {method: ball.texmap.atlas(method=method, **({} if method == "xatlas"
                                                          else {"size": 512}))
               for method in ("xatlas", "lscm", "arap")}

for method, mapped in atlases.items():
    size = tuple(mapped.field_data["Atlas Size"])
    q = mapped.texmap.uv_quality(size=size)
    print(f"{method:7s} {int(mapped['Chart Ids'].max()) + 1:3d} charts on {size[0]}x{size[1]}: "
          f"angle p95 {q.angle_p95:5.3f} | area p95 {q.area_p95:5.2f} | "
          f"overlapping {q.overlapping} | mirrored {q.mirrored} | "
          f"coverage {100 * q.coverage:4.1f}%")

# %%
# The layouts, coloured by angle distortion on one scale (1 = conformal).
pl = pv.Plotter(shape=(1, 3), window_size=[900, 330])
for column, (method, mapped) in enumerate(atlases.items()):
    size = tuple(mapped.field_data["Atlas Size"])
    pl.subplot(0, column)
    pl.add_text(method, font_size=10)
    plot_uv(mapped.texmap.distortion(size=size), scalars="UV Angle Distortion", clim=(1, 1.3),
            show_edges=False, aspect=size[0] / size[1], plotter=pl)
pl.show()

# %%
# Repacking keeps each chart as it is (up to a quarter turn, a move and one
# scale for all): xatlas's charts packed anew into a 512 x 512 texture at one
# texel density, two texels apart.
repacked = atlases["xatlas"].texmap.repack(size=512, padding=2)
q = repacked.texmap.uv_quality(size=512)
print(f"repacked: overlapping {q.overlapping} | coverage {100 * q.coverage:4.1f}%")
plot_uv(repacked.texmap.distortion(size=512), scalars="UV Angle Distortion", clim=(1, 1.3),
        show_edges=False)
