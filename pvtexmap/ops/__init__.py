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
``mapping``, ``unwrap``, ``frames``, ``files``, ``bake``, ``camera`` and ``probe``; this
package only re-exports their operations. ``progress``, where accepted, is a
callable ``progress(fraction, stage)``.
"""

# each topic's operations (its __all__); the function bake is bound after its submodule,
# so ops.bake is the operation
from .bake import *  # noqa: F403
from .bake import __all__ as _bake
from .camera import *  # noqa: F403
from .camera import __all__ as _camera
from .files import *  # noqa: F403
from .files import __all__ as _files
from .frames import *  # noqa: F403
from .frames import __all__ as _frames
from .mapping import *  # noqa: F403
from .mapping import __all__ as _mapping
from .probe import *  # noqa: F403
from .probe import __all__ as _probe
from .unwrap import *  # noqa: F403
from .unwrap import __all__ as _unwrap

__all__ = sorted([*_bake, *_camera, *_files, *_frames, *_mapping, *_probe, *_unwrap])
