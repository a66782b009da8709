"""
Judging an unwrap: spherical, cube, atlas and flatten by their distortion
=========================================================================

Four ways to give one mesh texture coordinates, judged in numbers rather than
by eye. ``mesh.texmap.distortion()`` writes, per triangle, the *angle
distortion* (the ratio of the singular values of the map from the surface to
texture space: 1 keeps angles, so a checker stays square) and the *area
distortion* (1 spreads the texture evenly); ``mesh.texmap.uv_quality()`` sums
them up with the mirrored and overlapping triangles and the share of the
texture used.

The mesh is a hemisphere: a disc with one boundary loop, which
``mesh.texmap.flatten()`` maps in one chart without a seam.
"""

# %%
# Each map is judged on the texture it is meant for: angles are measured in its
# texels. The spherical map about the dome's centre uses the upper half of a 2:1
# equirectangular image, the cube map's cross a 4:3 one; xatlas packs its charts
# for a texture of its own shape, which ``atlas()`` writes as the field data
# ``"Atlas Size"``.
import pyvista as pv

from pvtexmap.plotting import checker, plot_uv, seam_edges

dome = pv.Sphere(theta_resolution=48, phi_resolution=48, end_phi=90).clean()
atlas = dome.texmap.atlas()
mappings = {
    "spherical": (dome.texmap.spherical(up="z", center=(0, 0, 0)), (1024, 512)),
    "cube": (dome.texmap.cube(), (1024, 768)),
    "atlas": (atlas, tuple(atlas.field_data["Atlas Size"])),
    "flatten": (dome.texmap.flatten(), (512, 512)),
}

# %%
# The numbers: the spherical map squeezes the texture towards the pole (its
# angle distortion grows without bound there); the cube map projects each
# triangle on a face, stretching it where the surface tilts away; xatlas's
# charts are nearly conformal, but it cuts seams and leaves space unused;
# flatten keeps angles within a few percent with no seam at all, and pays in
# area: the rim gets more of the texture than the top.
for name, (mapped, size) in mappings.items():
    q = mapped.texmap.uv_quality(size=size)
    print(f"{name:9s} on {size[0]}x{size[1]}: angle median {q.angle_median:5.3f} "
          f"p95 {q.angle_p95:6.3f} | area p95 {q.area_p95:5.2f} | mirrored {q.mirrored} | "
          f"overlapping {q.overlapping} | coverage {100 * q.coverage:4.1f}% | "
          f"seam edges {len(seam_edges(mapped))}")

# %%
# Each layout in texture space, coloured by its angle distortion on one scale
# (1 = conformal), drawn with its texture's aspect. Seams are red.
pl = pv.Plotter(shape=(1, len(mappings)), window_size=[300 * len(mappings), 330])
for column, (name, (mapped, size)) in enumerate(mappings.items()):
    pl.subplot(0, column)
    pl.add_text(name, font_size=10)
    judged = mapped.texmap.distortion(size=size)
    plot_uv(judged, scalars="UV Angle Distortion", clim=(1, 2), show_edges=False,
            aspect=size[0] / size[1], plotter=pl)
pl.show()

# %%
# The same maps with a square checker on the surface: where the angle
# distortion is near 1 (and the texture square), the squares stay square.
image = pv.Texture(checker(512, 512, squares=16))
pl = pv.Plotter(shape=(1, len(mappings)), window_size=[300 * len(mappings), 300])
for column, (name, (mapped, _)) in enumerate(mappings.items()):
    pl.subplot(0, column)
    pl.add_text(name, font_size=10)
    pl.add_mesh(mapped, texture=image)
    pl.camera_position = [(1.2, -1.2, 1.4), (0, 0, 0.15), (0, 0, 1)]
pl.show()

# %%
# And on the surface itself, the area distortion of the flattening: 1 where the
# texture is as dense as on average, above 1 where it is denser.
judged = mappings["flatten"][0].texmap.distortion()
judged.plot(scalars="UV Area Distortion", cmap="coolwarm", clim=(0.5, 1.5),
            cpos=[(1.2, -1.2, 1.4), (0, 0, 0.15), (0, 0, 1)])
