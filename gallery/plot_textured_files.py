"""
Textured files: an OBJ in, a GLB with tangents and a normal map out
====================================================================

A textured mesh leaves VTK as a file for Blender, a web viewer or a game
engine: OBJ + MTL + images, or glTF. Here VTK's own OBJ exporter writes
PyVista's globe with its Earth image; :func:`pvtexmap.read` reads it back with
its file vertices and its image; ``mesh.texmap.spherical`` maps it again with
the seam split, and ``mesh.texmap.save`` writes a GLB with MikkTSpace tangents
and a normal map, which :func:`pvtexmap.plotting.add_textured_mesh` (or any
glTF viewer) renders.
"""

# %%
import tempfile
from pathlib import Path

import numpy as np
import pyvista as pv
from pyvista import examples
from vtkmodules.vtkIOExport import vtkOBJExporter
from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper, vtkRenderer, vtkRenderWindow

import pvtexmap
from pvtexmap.plotting import add_textured_mesh, height_to_normal_map

folder = Path(tempfile.mkdtemp())
globe = examples.load_globe()  # bundled with PyVista: points split at the date line
earth = examples.load_globe_texture()

# VTK's vtkOBJExporter writes what a render window shows: .obj, .mtl and the image
actor = vtkActor()
actor.SetMapper(vtkPolyDataMapper())
actor.GetMapper().SetInputData(globe)
actor.SetTexture(earth)
renderer = vtkRenderer()
renderer.AddActor(actor)
window = vtkRenderWindow()
window.SetOffScreenRendering(True)
window.AddRenderer(renderer)
exporter = vtkOBJExporter()
exporter.SetRenderWindow(window)
exporter.SetFilePrefix(str(folder / "globe"))
exporter.Write()
print(sorted(path.name for path in folder.iterdir()))

# %%
# pvtexmap.read keeps the file's vertices (a vertex is split only where the
# file gives it several texture coordinates; VTK's own reader splits every
# face corner of a file that shares vertices) and returns the materials with
# their images as arrays.
mesh, materials = pvtexmap.read(folder / "globe.obj")
image = materials[0].texture
print(mesh.n_points, "points,", mesh.n_cells, "triangles; image", image.shape)

# %%
# Map it again with pvtexmap: an Earth image has the prime meridian in the
# middle, so ``seam=180`` on this z-up globe. The texture coordinates agree
# with the file's away from the poles (where each pole corner of pvtexmap
# takes the mean u of its triangle). Then a normal map from the image's
# brightness (land stands out from the sea), and the GLB: TANGENT is
# computed for the normal map, the images are embedded as PNG.
mapped = mesh.texmap.spherical(up="z", seam=180)
file_uv = mesh.active_texture_coordinates[mesh.regular_faces]
new_uv = mapped.active_texture_coordinates[mapped.regular_faces]
away = np.abs(mesh.points[mesh.regular_faces][..., 2]).max(axis=1) < 0.99 * mesh.bounds[5]
print("largest uv difference away from the poles:",
      float(np.abs(file_uv[away] - new_uv[away]).max()))
brightness = image[..., :3].astype(float).mean(axis=2) / 255
relief = height_to_normal_map(brightness * 0.004, extent=(1.0, 0.5))
files = mapped.texmap.save(folder / "earth.glb", texture=image, normal_map=relief)
print([(path.name, path.stat().st_size) for path in files])

# %%
# Read the GLB back, as another program would, and draw both: the OBJ as it
# came and the GLB, normal mapped on the GPU.
glb = pvtexmap.read(files[0])
print(glb.mesh.array_names, glb.materials[0])
pl = pv.Plotter(shape=(1, 2), window_size=(1000, 500))
pl.subplot(0, 0)
add_textured_mesh(pl, (mesh, materials))
pl.add_text("OBJ from VTK's exporter", font_size=10)
pl.subplot(0, 1)
add_textured_mesh(pl, glb)
pl.add_text("GLB: tangents and a normal map", font_size=10)
pl.link_views()
pl.camera_position = [(-2.5e10, -0.8e10, 0.6e10), (0, 0, 0), (0, 0, 1)]
pl.show()

# %%
# The GLB holds what a viewer needs for normal mapping: unit normals (here
# seam-aware smooth ones, as the OBJ had none), tangents orthogonal to them
# with their handedness, v flipped to glTF's convention.
normals, tangents = glb.mesh["Normals"], glb.mesh["Tangents"]
print("largest |N . T|:", float(np.abs(np.einsum("ij,ij->i", normals, tangents)).max()))
