"""Mesh-in, mesh-out operations shared by every front end.

Each function takes a ``vtkPolyData`` (a ``pyvista.PolyData`` is one), reads it
through :class:`pvtexmap.meshdata.Surface` (images through
:func:`pvtexmap.imagedata.read_image`), calls the core once and returns a new
``vtkPolyData`` (a bake: images; :func:`save`: files). The policies an operation
needs (which diagonal a quad is cut along, which normals a frame starts from)
live here. The accessor, the VTK filters, the ParaView plugin and the command
line are thin wrappers over these, so all of them give the same result. No
pyvista here.

One submodule per topic of the operation table (:mod:`pvtexmap.operations`):
``mapping``, ``unwrap``, ``frames``, ``files``, ``bake`` and ``camera``; this
package only re-exports their operations. ``progress``, where accepted, is a
callable ``progress(fraction, stage)``.
"""

# the function bake is bound after its submodule, so ops.bake is the operation
from .bake import bake, bake_normal_map, transfer_texture
from .camera import bake_views, project
from .files import save
from .frames import apply_normal_map, normals, sample, tangents, weld
from .mapping import cube, cylindrical, planar, spherical
from .unwrap import atlas, decimate, distortion, flatten, uv_area_totals, uv_quality

__all__ = ["apply_normal_map", "atlas", "bake", "bake_normal_map", "bake_views", "cube",
           "cylindrical", "decimate", "distortion", "flatten", "normals", "planar", "project",
           "sample", "save", "spherical", "tangents", "transfer_texture", "uv_area_totals",
           "uv_quality", "weld"]
