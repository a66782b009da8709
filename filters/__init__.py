"""VTK pipeline algorithms for pvtexmap (``pvtexmap.filters``).

Each is a ``VTKPythonAlgorithmBase`` with a ``vtkPolyData`` input and one
output, used like VTK's own C++ filters::

    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from pvtexmap.filters import TextureMapToSphere

    source = vtkSphereSource()
    mapper = TextureMapToSphere()
    mapper.SetInputConnection(source.GetOutputPort())
    mapper.SetUp(0, 0, 1)
    mapper.Update()
    mapped = mapper.GetOutput()

Each is made from its operation's entry in :mod:`pvtexmap.operations`, the
table every front end is made from: every option has a VTK-style
``SetX``/``GetX`` pair (``Set`` calls ``Modified()`` when the value changes;
booleans also get ``XOn``/``XOff``), documented in the class's docstring, and a
second mesh (the bakes' high or source mesh) goes to input port 1
(``SetHighData``/``SetHighConnection``, ``SetSourceData``/...). They give
exactly what the ``mesh.texmap`` accessor gives. A bad input or
option is reported through VTK's error mechanism (an ``ErrorEvent`` carrying
the accessor's message) and leaves the output empty, as does a required option
left unset (the texture of ``SampleTexture``, the camera of
``TextureMapToCamera``, the ``FileName`` of ``TexturedMeshWriter``: the message
names its setter). The operation's warnings become VTK warnings (a
``WarningEvent``). An empty input gives an empty output. The bakes
(``BakeNormalMap``, ``BakeArrays``, ``TransferTexture``, ``BakeViews``)
output a ``vtkImageData``, the writer nothing; the others a ``vtkPolyData``.
Only numpy and vtkmodules are imported, so the filters run in ParaView's
``pvbatch`` too (``pvtexmap.paraview_plugin`` shows them in ParaView).

Data split across processes (MPI): when VTK's global controller (or the one
given to ``SetController``) has more than one process, each filter does with
its piece what its docstring says (its operation's MPI policy): the defaults
of the whole mesh reduced over every piece, a ghost level asked for and
dropped, the pieces gathered into one process, or the whole mesh needed in
one process. The "In ParaView and under MPI" page of the
documentation says it for every filter; :mod:`pvtexmap.parallel` holds the
communication.
"""


from ..operations import OPERATIONS

# each topic module makes the filters of the table's operations of its topic (its __all__)
from .bake import *  # noqa: F403
from .camera import *  # noqa: F403
from .files import *  # noqa: F403
from .frames import *  # noqa: F403
from .mapping import *  # noqa: F403
from .probe import *  # noqa: F403
from .unwrap import *  # noqa: F403

__all__ = sorted(entry.vtk for entry in OPERATIONS)
