"""
Tangent frames, including a mirrored chart
==========================================

``mesh.texmap.tangents()`` gives every point a frame from its texture
coordinates, the MikkTSpace way: the tangent T along +u, the normal N, and the
bitangent ``B = w * cross(N, T)`` along +v, with the handedness ``w = +1`` on
ordinary charts and ``-1`` where a chart is mirrored. ``plot_frames`` draws T
red, B green and N blue.
"""

# %%
# On a sphere the frames follow the lines of latitude (T) and longitude (B),
# like a sphere's analytic frame ``T = cross(up, N)``, ``B = cross(N, T)`` (``up`` the polar
# axis: z for ``pv.Sphere``).
import numpy as np
import pyvista as pv

from pvtexmap.plotting import checker, plot_frames

sphere = pv.Sphere(theta_resolution=32, phi_resolution=16)
framed = sphere.texmap.spherical(up="z").texmap.tangents()
pl = plot_frames(framed, n_frames=120, texture=checker(512, 256, squares=8), show=False)
pl.camera_position = [(1.6, 2.2, 0.9), (0, 0, 0), (0, 0, 1)]
pl.show()

# %%
# Compared with the analytic frame away from the poles (``cross(up, N)``):
normals = framed.point_data["Normals"]
analytic = np.cross([0.0, 0.0, 1.0], normals)
keep = np.linalg.norm(analytic, axis=1) > 0.3
analytic = analytic[keep] / np.linalg.norm(analytic[keep], axis=1, keepdims=True)
cosine = np.einsum("ij,ij->i", framed.point_data["Tangents"][keep], analytic)
print(f"largest angle to the analytic tangent: {np.degrees(np.arccos(cosine.min())):.2f} deg")
print("handedness:", np.unique(framed.point_data["Tangent Handedness"]))

# %%
# A mirrored chart: artists often mirror a symmetric model's texture to save
# space. Here the left half of a plane reuses the right half's texture, u
# running the other way (``u = |2 u - 1|``). The texture coordinates are
# continuous across the mirror line, but the frames are not: T flips while B
# still points up, so ``w = -1`` on the left, and the points on the mirror line
# are split.
plane = pv.Plane(i_size=2, j_size=2, i_resolution=8, j_resolution=8).texmap.planar()
uv = plane.active_texture_coordinates.copy()
uv[:, 0] = np.abs(2 * uv[:, 0] - 1)
mirrored = plane.copy()
mirrored.active_texture_coordinates = uv
mirrored_frames = mirrored.texmap.tangents()
w = mirrored_frames.point_data["Tangent Handedness"]
print(f"{plane.n_points} points -> {mirrored_frames.n_points} after the mirror split")
print("points with w = -1:", int(np.count_nonzero(w < 0)), " w = +1:", int(np.count_nonzero(w > 0)))

pl = plot_frames(mirrored_frames, n_frames=100, scale=0.2, texture=checker(256, 256), show=False)
pl.view_xy()
pl.show()
