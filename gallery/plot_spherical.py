"""
Spherical mapping: a split seam versus VTK's PreventSeam
========================================================

A sphere's u wraps from 1 back to 0. A point can hold one texture coordinate,
so the triangles across the wrap either interpolate u from about 1 down to 0,
squeezing the whole texture into one band (VTK's ``vtkTextureMapToSphere``
with ``PreventSeamOff``), or the texture is mirrored so u never wraps
(``PreventSeamOn``, VTK's default). ``mesh.texmap.spherical()`` splits the
points on the seam instead: the wrapping triangles get ``u + 1`` on their low
side, and the pole corners take the mean u of their triangle.

``pv.Sphere()`` has its poles on z, so the examples pass ``up="z"`` (the
default polar axis is y, the up of glTF and of most modelling tools).
"""

# %%
import pyvista as pv
from vtkmodules.vtkFiltersTexture import vtkTextureMapToSphere

from pvtexmap.plotting import checker, plot_uv

sphere = pv.Sphere(theta_resolution=36, phi_resolution=18)  # poles on z, as VTK's map
image = checker(1024, 512, squares=8)


def vtk_sphere_map(mesh, prevent_seam):
    algorithm = vtkTextureMapToSphere()
    algorithm.SetInputData(mesh)
    algorithm.SetAutomaticSphereGeneration(True)
    algorithm.SetPreventSeam(prevent_seam)
    algorithm.Update()
    return pv.wrap(algorithm.GetOutput())


results = {
    "pvtexmap: seam split": sphere.texmap.spherical(up="z"),
    "VTK PreventSeamOn: mirrored": vtk_sphere_map(sphere, True),
    "VTK PreventSeamOff: smeared seam": vtk_sphere_map(sphere, False),
}

# %%
# Seen from the side of the seam (the red ramp runs along u): the split seam
# is invisible, the mirrored map shows the texture twice and back to front,
# and without either the last band of triangles holds the whole texture.
pl = pv.Plotter(shape=(1, 3), window_size=(1200, 420))
for column, (title, mapped) in enumerate(results.items()):
    pl.subplot(0, column)
    pl.add_mesh(mapped, texture=pv.Texture(image), smooth_shading=True)
    pl.add_text(title, font_size=10)
    pl.camera_position = [(2.6, -0.4, 0.8), (0, 0, 0), (0, 0, 1)]
pl.show()

# %%
# The layouts. pvtexmap's seam edges (red) run down the wrap and zigzag at the
# poles, where each triangle has its own copy of the pole point.
plot_uv(results["pvtexmap: seam split"], texture=image)

# %%
# PreventSeam folds u at 0.5: both halves of the sphere land on the same
# part of the texture.
plot_uv(results["VTK PreventSeamOn: mirrored"], texture=image, seams=False)

# %%
# An Earth picture
# ----------------
# An equirectangular Earth image has the prime meridian in its middle and east
# to the right. On a z-up globe whose +x points at longitude 0 (as PyVista's
# own globe and Earth-centred coordinates have it), that is one call: the seam
# goes to longitude 180 degrees. Left: PyVista's globe with its own texture
# coordinates; right: a plain sphere mapped by pvtexmap.
from pyvista import examples

earth = examples.load_globe_texture()  # shipped with PyVista
pyvista_globe = examples.load_globe()
radius = (pyvista_globe.bounds[1] - pyvista_globe.bounds[0]) / 2
globe = pv.Sphere(radius=radius, center=pyvista_globe.center, theta_resolution=120,
                  phi_resolution=60).texmap.spherical(up="z", seam=180)
pl = pv.Plotter(shape=(1, 2), window_size=(1000, 500))
for column, (title, mesh) in enumerate([("PyVista's globe", pyvista_globe),
                                        ('spherical(up="z", seam=180)', globe)]):
    pl.subplot(0, column)
    pl.add_mesh(mesh, texture=earth, smooth_shading=True)
    pl.add_text(title, font_size=10)
pl.link_views()
pl.camera_position = [(3, 1, 1), (0, 0, 0), (0, 0, 1)]
pl.reset_camera()
pl.show()
