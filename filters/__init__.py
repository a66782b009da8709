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
given to ``SetController``) has more than one process, every default that
depends on the whole mesh is computed over all the pieces (the centre of the
mappings, the cylinder's height range, the fitted plane and its extent, the
cube, the UV scale of ``UVDistortion``), so each piece gets what the whole
mesh would get; a process with an empty piece takes part and outputs an empty
piece. ``ComputeTangents``, ``ApplyNormalMap`` and ``ComputeNormals`` ask the
pipeline for one more ghost level than they are asked for, compute with it and
drop it again (keeping the ghost levels asked for), so frames and normals at
points that pieces share see every triangle around them; ``TextureMapToPlane``
asks for one while it fits the plane, whose sums count a shared point once, on
the piece that owns it. The filters that need the whole mesh in one process
refuse, with an error on every process, when more than one process holds a
piece (the others hold empty pieces and output empty ones):

- ``TextureMapToAtlas`` and ``Flatten`` chart the whole surface at once;
- ``DecimateTextured`` collapses edges anywhere on the surface;
- ``TextureMapToCamera``: with occlusion, any part of the mesh, on any piece,
  may hide a point;
- ``TexturedMeshWriter`` writes one file;
- the bakes fill one image from every triangle of the mesh (and look up the
  high or source mesh anywhere: that input too must be in the process that
  holds the mesh).

``WeldPoints`` and ``SampleTexture`` need no neighbours and work piece by
piece (a point two pieces share stays one point in each, as in any split);
so does ``UVDistortion``, its area distortion measured against the whole
mesh's UV scale, which the pieces add up from the cells each owns.
``vtkOriginalPointIds`` number the points of each piece (they index the
piece's input); points split at seams, and the points and cells of a
decimated mesh, get no ``GlobalIds``, which name one point or cell each.
"""


from ..operations import OPERATIONS

# each topic module makes the filters of the table's operations of its topic (its __all__)
from .bake import *  # noqa: F403
from .camera import *  # noqa: F403
from .files import *  # noqa: F403
from .frames import *  # noqa: F403
from .mapping import *  # noqa: F403
from .unwrap import *  # noqa: F403

__all__ = sorted(entry.vtk for entry in OPERATIONS)
