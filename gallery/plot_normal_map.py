"""
A normal map on the CPU and on the GPU
======================================

A tangent-space normal map stores, per texel, a normal in the frame (T, B, N)
of the surface: ``(128, 128, 255)`` is the unperturbed normal. On the CPU,
``mesh.texmap.apply_normal_map(image)`` samples it at every point and writes
``normalize(T x + B y + N z)`` as the new point normals (keeping the old ones
as ``"Geometric Normals"``). On the GPU, the renderer evaluates the same
formula per pixel; :func:`pvtexmap.plotting.add_normal_mapped_mesh` hands the
map to VTK's ``vtkProperty.SetNormalTexture`` with the mesh's tangents and
passes the handedness to the shader, which VTK's own shader ignores.
"""

# %%
# A procedural map: round bumps, an OpenGL (green up) normal map made by
# :func:`pvtexmap.textures.bumps_normal_map`, on a sphere with tangents.
import numpy as np
import pyvista as pv
from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

from pvtexmap.plotting import add_normal_mapped_mesh, plot_normal_map, plot_normals
from pvtexmap.textures import bricks_normal_map, bumps_normal_map, height_to_normal_map

normal_map = bumps_normal_map(512, 256, bumps=6, depth=0.4)
sphere = pv.Sphere(theta_resolution=96, phi_resolution=48)
mesh = sphere.texmap.spherical(up="z").texmap.tangents()

# %%
# On the CPU: the geometric normals beside the perturbed point normals.
mapped = mesh.texmap.apply_normal_map(normal_map)
plot_normals(mapped, labels=("geometric normals", "apply_normal_map"))

# %%
# CPU versus GPU: per point (interpolated between points) and per pixel. On a
# mesh fine enough for the map's bumps the two agree.
plot_normal_map(mesh, normal_map)

# %%
# Bricks on a cylinder, rendered on the GPU only (``compare=False``): the
# per-pixel map shows the mortar lines that a coarse mesh's point normals
# could not hold.
can = pv.Cylinder(radius=0.5, height=1.0, resolution=48, capping=False)
can = can.triangulate().texmap.cylindrical(up="x").texmap.tangents()
pl = plot_normal_map(can, bricks_normal_map(1024, 512, rows=12, columns=8), compare=False,
                     show=False)
pl.camera_position = [(2.2, 2.2, 0.8), (0, 0, 0), (1, 0, 0)]
pl.show()

# %%
# Mirrored charts: the left half of this plane mirrors u. VTK's stock shader
# builds the bitangent as ``cross(N, T)``, which points down on the mirrored
# half, so the map's green (its v tilt) comes out inverted there.
# ``add_normal_mapped_mesh`` uses ``B = w * cross(N, T)``. The map tilts every
# normal towards +v, and a low light from +y should light both halves alike.
plane = pv.Plane(i_size=2, j_size=2, i_resolution=32, j_resolution=32).texmap.planar()
uv = plane.active_texture_coordinates.copy()
uv[:, 0] = np.abs(2 * uv[:, 0] - 1)
plane.active_texture_coordinates = uv
plane = plane.texmap.tangents()
size = 256
ramp = np.tile(0.6 * (1 - ((np.arange(size) + 0.5) / size)[::-1, None]), (1, size))
tilted = height_to_normal_map(ramp, wrap="clamp")  # n = (0, 0.5, 0.86) everywhere

pl = pv.Plotter(shape=(1, 2), window_size=(1000, 500), lighting="none")
stock = vtkActor()
stock_mapper = vtkPolyDataMapper()
stock_mapper.SetInputData(plane)
stock.SetMapper(stock_mapper)
stock.GetProperty().SetNormalTexture(pv.Texture(tilted))
stock.GetProperty().SetInterpolationToPhong()
light = pv.Light(position=(0, 1, 0.2), focal_point=(0, 0, 0), light_type="scene light")
light.positional = False
pl.add_light(light)  # a plotter's light shines in every subplot
for column in (0, 1):
    pl.subplot(0, column)
    if column == 0:
        pl.add_actor(stock)
        pl.add_text("VTK's shader: B = cross(N, T)", font_size=10)
    else:
        add_normal_mapped_mesh(pl, plane, tilted)
        pl.add_text("add_normal_mapped_mesh: B = w cross(N, T)", font_size=10)
    pl.view_xy()
pl.show()
