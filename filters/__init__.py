"""VTK pipeline algorithms for pvtexmap (``pvtexmap.filters``).

Each is a ``VTKPythonAlgorithmBase`` with one ``vtkPolyData`` input and one
output, used like VTK's own C++ filters::

    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from pvtexmap.filters import TextureMapToSphere

    source = vtkSphereSource()
    mapper = TextureMapToSphere()
    mapper.SetInputConnection(source.GetOutputPort())
    mapper.SetUp(0, 0, 1)
    mapper.Update()
    mapped = mapper.GetOutput()

Every option has a VTK-style ``SetX``/``GetX`` pair (``Set`` calls
``Modified()`` when the value changes; booleans also get ``XOn``/``XOff``).
They give exactly what the ``mesh.texmap`` accessor gives. A bad input or
option is reported through VTK's error mechanism (an ``ErrorEvent`` carrying
the accessor's message) and leaves the output empty; an empty input gives an
empty output. Only numpy and vtkmodules are imported, so the filters run in
ParaView's ``pvbatch`` too (``pvtexmap.paraview_plugin`` shows them in
ParaView).

Data split across processes (MPI): when VTK's global controller (or the one
given to ``SetController``) has more than one process, every default that
depends on the whole mesh is computed over all the pieces (the bounding-box
centre of the mappings, the cylinder's height range, the fitted plane and its
extent, the cube), so each piece gets the texture coordinates the whole mesh
would get; a process with an empty piece takes part and outputs an empty
piece. ``ComputeTangents``, ``ApplyNormalMap`` and ``ComputeNormals`` ask the
pipeline for one more ghost level than they are asked for, compute with it and
drop it again (keeping the ghost levels asked for), so frames and normals at
points that pieces share see every triangle around them; ``TextureMapToPlane``
asks for one while it fits the plane, whose sums count a shared point once, on
the piece that owns it. ``TextureMapToAtlas`` and ``TexturedMeshWriter`` need
the whole mesh in one process: it is an error when more than one process holds
a piece. ``WeldPoints`` and ``SampleTexture`` need no neighbours and work piece
by piece (a point two pieces share stays one point in each, as in any split).
``vtkOriginalPointIds`` number the points of each piece (they index the
piece's input); points split at seams get no point ``GlobalIds``, which name
one point each.
"""

from __future__ import annotations

import numpy as np
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkCommand, vtkOutputWindow
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as _Pipeline
from vtkmodules.vtkParallelCore import vtkMultiProcessController

from .. import ops
from .. import uv as _uv
from ..names import TCOORDS, TEXTURE_COLORS
from ..meshdata import drop_ghost_cells, has_ghost_array, owned_points
from ._parallel import Ranks, holders, whole_bounds, whole_center

__all__ = [
    "ComputeNormals",
    "ComputeTangents",
    "ApplyNormalMap",
    "TexturedMeshWriter",
    "WeldPoints",
    "SampleTexture",
    "TextureMapToAtlas",
    "TextureMapToCube",
    "TextureMapToCylinder",
    "TextureMapToPlane",
    "TextureMapToSphere",
]


def _vector(x, y, z):
    """``SetX(1, 2, 3)``, ``SetX((1, 2, 3))`` and ``SetX(None)`` as the value they mean."""
    if y is None and z is None:
        return tuple(x) if isinstance(x, (list, tuple)) else x
    return (x, y, z)


def _same(old, new):
    """Whether a Set call leaves the option as it was (arrays compare by identity)."""
    if old is new:
        return True
    if isinstance(old, np.ndarray) or isinstance(new, np.ndarray):
        return False
    return old == new


class PolyDataFilter(VTKPythonAlgorithmBase):
    """Base of the pvtexmap filters: PolyData in, PolyData out, options as Set/Get.

    Subclasses name the operation (a function of :mod:`pvtexmap.ops`), its
    options with their defaults (``_options``, the operation's keywords) and
    write out a ``SetX``/``GetX`` per option.
    """

    _operation = None
    _options: dict = {}

    def __init__(self):
        super().__init__(nInputPorts=1, inputType="vtkPolyData",
                         nOutputPorts=1, outputType="vtkPolyData")
        self._values = dict(self._options)
        self._controller = vtkMultiProcessController.GetGlobalController()

    def _set(self, key, value):
        if not _same(self._values[key], value):
            self._values[key] = value
            self.Modified()

    def SetController(self, controller):
        """The processes a mesh split into pieces is reduced over (VTK's global controller)."""
        if controller is not self._controller:
            self._controller = controller
            self.Modified()

    def GetController(self):
        return self._controller

    def SetInputData(self, data):
        """Use ``data`` (a vtkPolyData) as the input, like VTK's C++ filters."""
        self.SetInputDataObject(0, data)

    def GetOutput(self):
        """The output vtkPolyData (after ``Update()``)."""
        return self.GetOutputDataObject(0)

    def _kwargs(self):
        return dict(self._values)

    def _reduce(self, mesh, ranks):
        """What this piece takes from the others, every process taking part.

        Returns the options that stand for the defaults computed over every
        piece.
        """
        return self._whole_mesh_options(mesh, ranks)

    def _whole_mesh_options(self, mesh, ranks):
        return {}

    def _finish(self, result, mesh, info):
        """The output for this piece, from the operation's result on it."""
        return result

    def _report_error(self, error):
        """Report an error VTK's way: the output window and an ErrorEvent."""
        message = f"{type(self).__name__}: {error}"
        vtkOutputWindow.GetInstance().DisplayErrorText(message)
        self.InvokeEvent(vtkCommand.ErrorEvent, message)

    def RequestData(self, request, inInfo, outInfo):
        mesh = vtkPolyData.GetData(inInfo[0])
        output = vtkPolyData.GetData(outInfo)
        ranks = Ranks(self._controller)
        try:
            # every process reduces, even one with an empty piece
            kwargs = {**self._kwargs(), **(self._reduce(mesh, ranks) if ranks.parallel else {})}
            if mesh.GetNumberOfPoints() == 0:  # nothing to map (or another piece's turn)
                output.ShallowCopy(mesh)
                return 1
            result = type(self)._operation(
                mesh, progress=lambda fraction, stage: self.UpdateProgress(fraction), **kwargs,
            )
            result = self._finish(result, mesh, outInfo.GetInformationObject(0))
        except (ValueError, TypeError) as error:
            self._report_error(error)
            return 0
        output.ShallowCopy(result)
        return 1


class _Center:
    """The ``Center`` option of the mappings around a centre."""

    def SetCenter(self, x, y=None, z=None):
        """The centre, ``SetCenter(x, y, z)``; None: the centre of the bounding box."""
        self._set("center", _vector(x, y, z))

    def GetCenter(self):
        return self._values["center"]


class _SplitSeams:
    """The ``SplitSeams`` option of the periodic mappings."""

    def SetSplitSeams(self, split):
        """Split points at the u wrap and on the axis (default on)."""
        self._set("split_seams", split)

    def GetSplitSeams(self):
        return self._values["split_seams"]

    def SplitSeamsOn(self):
        self.SetSplitSeams(True)

    def SplitSeamsOff(self):
        self.SetSplitSeams(False)


class _Name:
    """The ``Name`` of the texture coordinates a mapping writes."""

    def SetName(self, name):
        """Name of the texture-coordinate array (default "Texture Coordinates")."""
        self._set("name", name)

    def GetName(self):
        return self._values["name"]


class _Seam:
    """The ``Seam`` of the mappings around an axis."""

    def SetSeam(self, seam):
        """The longitude in degrees where u wraps (default 0)."""
        self._set("seam", seam)

    def GetSeam(self):
        return self._values["seam"]


class _Tcoords:
    """The texture-coordinate set a filter reads."""

    def SetTcoords(self, tcoords):
        """Name of the texture-coordinate array to use; None: the active one."""
        self._set("tcoords", tcoords)

    def GetTcoords(self):
        return self._values["tcoords"]


class _Sampling:
    """The image and the texture lookup of the filters that sample one."""

    def SetTexture(self, texture):
        """An image file path, numpy array, ``pyvista.Texture`` or ``vtkImageData``.

        Call ``Modified()`` after changing an image in place.
        """
        self._set("texture", texture)

    def GetTexture(self):
        return self._values["texture"]

    def SetMethod(self, method):
        """Texture filter: "nearest", "bilinear" (default) or "bicubic"."""
        self._set("method", method)

    def GetMethod(self):
        return self._values["method"]

    def SetWrap(self, wrap):
        """Outside [0, 1]: "repeat" (default), "clamp" or "mirror"."""
        self._set("wrap", wrap)

    def GetWrap(self):
        return self._values["wrap"]


class _GhostLevel(PolyDataFilter):
    """A filter that, split into pieces, needs more ghost levels than it is asked for.

    It asks its input for them, computes with them and drops them again
    (keeping the levels its output is asked for). ``_ghosts_for`` says what
    they are for.
    """

    _ghosts_for = ""
    # whether other pieces hold points (unknown in one process: other passes of a stream)
    _shared = True

    def _wants_ghost_level(self):
        return True

    def _input_ghost_levels(self, asked):
        """The ghost levels to ask the input for, given those the output is asked for."""
        return asked + 1  # the triangles around the points of the last level asked for

    def _reduce(self, mesh, ranks):
        self._shared = holders(mesh, ranks) > 1
        return super()._reduce(mesh, ranks)

    def RequestUpdateExtent(self, request, inInfo, outInfo):
        asked = outInfo.GetInformationObject(0)
        if asked.Get(_Pipeline.UPDATE_NUMBER_OF_PIECES()) > 1 and self._wants_ghost_level():
            inInfo[0].GetInformationObject(0).Set(
                _Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS(),
                self._input_ghost_levels(asked.Get(_Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS())))
        return 1

    def _finish(self, result, mesh, info):
        shared, self._shared = self._shared, True  # this update's, from _reduce
        if info.Get(_Pipeline.UPDATE_NUMBER_OF_PIECES()) <= 1 or not self._wants_ghost_level():
            return result
        if shared and not has_ghost_array(mesh):
            message = (f"{type(self).__name__}: piece {info.Get(_Pipeline.UPDATE_PIECE_NUMBER())}"
                       f" of {info.Get(_Pipeline.UPDATE_NUMBER_OF_PIECES())} came without ghost "
                       f"cells, so {self._ghosts_for}; put a ghost cells generator (ParaView's "
                       "GhostCellsGenerator) before this filter")
            vtkOutputWindow.GetInstance().DisplayWarningText(message)
            self.InvokeEvent(vtkCommand.WarningEvent, message)
        return drop_ghost_cells(result, info.Get(_Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS()))


class TextureMapToPlane(_Name, _GhostLevel):
    """Planar texture coordinates (like ``vtkTextureMapToPlane``, see ``mesh.texmap.planar``).

    Options: ``Origin``, ``PointU``, ``PointV`` (all three, or None to fit the
    plane to the points), ``Name`` (of the texture-coordinate array). Fitting a
    mesh split into pieces, it asks for at least one ghost level: the ghost
    marks on the points that pieces share let each point count once in the
    fit.
    """

    _operation = staticmethod(ops.planar)
    _options = {"origin": None, "point_u": None, "point_v": None, "name": TCOORDS}
    _plane = ("origin", "point_u", "point_v")
    _ghosts_for = "the points it shares with other pieces count once per piece in the fit"

    def _wants_ghost_level(self):
        return all(self._values[key] is None for key in self._plane)

    def _input_ghost_levels(self, asked):
        return max(asked, 1)  # any level brings the marks

    def SetOrigin(self, x, y=None, z=None):
        """The point that gets uv (0, 0), ``SetOrigin(x, y, z)``; None: fit the plane."""
        self._set("origin", _vector(x, y, z))

    def GetOrigin(self):
        return self._values["origin"]

    def SetPointU(self, x, y=None, z=None):
        """The point that gets uv (1, 0); None: fit the plane."""
        self._set("point_u", _vector(x, y, z))

    def GetPointU(self):
        return self._values["point_u"]

    def SetPointV(self, x, y=None, z=None):
        """The point that gets uv (0, 1); None: fit the plane."""
        self._set("point_v", _vector(x, y, z))

    def GetPointV(self):
        return self._values["point_v"]

    def _whole_mesh_options(self, mesh, ranks):
        if not self._wants_ghost_level():  # the plane is given
            return {}
        box = whole_bounds(mesh, ranks)
        if box is None:
            return {}
        shift = (box[0] + box[1]) / 2.0  # one point for every piece's sums

        def moments():
            points, normals = owned_points(mesh)
            return _uv.plane_moments(points, shift=shift, normals=normals)

        axes = _uv.fit_plane(ranks.sum(moments, np.zeros(13)))

        def extent():
            points, _ = owned_points(mesh)
            lo_u, hi_u, lo_v, hi_v = _uv.plane_extent(points, origin=shift, axes=axes)
            return [-lo_u, hi_u, -lo_v, hi_v]

        lo_u, hi_u, lo_v, hi_v = ranks.max(extent, np.full(4, -np.inf)) * [-1, 1, -1, 1]
        origin, point_u, point_v = _uv.plane_points(shift, axes, (lo_u, hi_u, lo_v, hi_v))
        return {"origin": origin, "point_u": point_u, "point_v": point_v}


class TextureMapToSphere(_Center, _Seam, _SplitSeams, _Name, PolyDataFilter):
    """Spherical texture coordinates with split seams (see ``mesh.texmap.spherical``).

    Options: ``Center`` (None: bounding-box centre, of every piece under
    MPI), ``Up`` (a vector or "x", "y", "z", "-x", ...), ``Seam`` (longitude in
    degrees where u wraps), ``SplitSeams``, ``Name``.
    """

    _operation = staticmethod(ops.spherical)
    _options = {"center": None, "up": (0.0, 1.0, 0.0), "seam": 0.0, "split_seams": True,
                "name": TCOORDS}

    def SetUp(self, x, y=None, z=None):
        """The polar axis, ``SetUp(x, y, z)`` or ``SetUp("z")`` (default +y)."""
        self._set("up", _vector(x, y, z))

    def GetUp(self):
        return self._values["up"]

    def _whole_mesh_options(self, mesh, ranks):
        if self._values["center"] is not None:
            return {}
        center = whole_center(mesh, ranks)
        return {} if center is None else {"center": center}


class TextureMapToCylinder(_Center, _Seam, _SplitSeams, _Name, PolyDataFilter):
    """Cylindrical texture coordinates with split seams (see ``mesh.texmap.cylindrical``).

    Options: ``Center`` (None: bounding-box centre), ``Axis`` (a vector or "x",
    "y", "z", "-x", ...), ``Seam``, ``SplitSeams``, ``Name``. Under MPI the
    centre and the height range v spans are those of every piece together.
    """

    _operation = staticmethod(ops.cylindrical)
    _options = {"center": None, "axis": (0.0, 1.0, 0.0), "seam": 0.0, "split_seams": True,
                "name": TCOORDS}

    def SetAxis(self, x, y=None, z=None):
        """The cylinder axis, ``SetAxis(x, y, z)`` or ``SetAxis("z")`` (default +y)."""
        self._set("axis", _vector(x, y, z))

    def GetAxis(self):
        return self._values["axis"]

    def _whole_mesh_options(self, mesh, ranks):
        center = self._values["center"]
        if center is None:
            center = whole_center(mesh, ranks)
            if center is None:
                return {}

        def extent():
            lo, hi = _uv.axial_extent(owned_points(mesh)[0], center=center,
                                      axis=self._values["axis"])
            return [-lo, hi]

        lo, hi = ranks.max(extent, np.full(2, -np.inf)) * [-1, 1]
        return {"center": center, "height_range": (lo, hi)}


class TextureMapToCube(_Center, _Name, PolyDataFilter):
    """Cube-map texture coordinates (see ``mesh.texmap.cube``).

    Options: ``Layout`` ("cross" or "faces"), ``Center``, ``Size`` (None:
    from the bounding box, of every piece under MPI), ``Name``.
    """

    _operation = staticmethod(ops.cube)
    _options = {"layout": "cross", "center": None, "size": None, "name": TCOORDS}

    def SetLayout(self, layout):
        """Where the faces go: "cross" (4 x 3 cells, default) or "faces" (each on the whole image)."""
        self._set("layout", layout)

    def GetLayout(self):
        return self._values["layout"]

    def SetSize(self, size):
        """Edge length of the cube; None: twice the largest half-extent of the bounds."""
        self._set("size", size)

    def GetSize(self):
        return self._values["size"]

    def _whole_mesh_options(self, mesh, ranks):
        if self._values["center"] is not None and self._values["size"] is not None:
            return {}
        box = whole_bounds(mesh, ranks)
        if box is None:
            return {}
        center, half = _uv.cube_box(*box, center=self._values["center"],
                                    size=self._values["size"])
        return {"center": center, "size": 2.0 * half}


class _WholeMesh(PolyDataFilter):
    """A filter that needs the whole mesh in one process (``_whole`` says why).

    Under MPI it runs where one process holds the mesh and the others hold
    empty pieces; a mesh split across processes is an error.
    """

    _whole = ""

    def _whole_mesh_options(self, mesh, ranks):
        held = holders(mesh, ranks)
        if held > 1:
            raise ValueError(
                f"the mesh is split across {held} of {ranks.size} processes, and {self._whole};"
                " run it in one process (pvpython, or pvbatch without mpiexec), or give it a "
                "mesh that one process holds"
            )
        return {}


class TextureMapToAtlas(_Name, _WholeMesh):
    """Automatic xatlas UV atlas (see ``mesh.texmap.atlas``).

    Options: ``Options``, a dict of xatlas chart and pack options, ``Name``.
    xatlas cuts and packs the whole surface at once, so under MPI the mesh
    must be in one process (the others holding empty pieces): more than one
    piece is an error.
    """

    _operation = staticmethod(ops.atlas)
    _options = {"options": None, "name": TCOORDS}
    _whole = "xatlas charts the whole surface at once"

    def SetOptions(self, options):
        """xatlas options by name, for example ``{"padding": 2, "max_cost": 4.0}``."""
        self._set("options", options)

    def GetOptions(self):
        return self._values["options"]

    def _xatlas_options(self):
        return self._values["options"] or {}

    def _kwargs(self):
        return dict(self._xatlas_options(), name=self._values["name"])


class ComputeTangents(_Tcoords, _GhostLevel):
    """MikkTSpace tangent frames from the texture coordinates (see ``mesh.texmap.tangents``).

    Unlike ``vtkPolyDataTangents`` the tangents are the MikkTSpace basis that
    normal maps are baked against: orthogonal to the normal, with a handedness,
    and split at mirror lines. Options: ``Split`` (default on), ``Tcoords``
    (the texture-coordinate set; None: the active one).

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import ComputeTangents
    >>> alg = ComputeTangents()
    >>> alg.SetInputData(pv.Sphere().texmap.spherical())
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetPointData().GetTangents().GetName()
    'Tangents'
    """

    _operation = staticmethod(ops.tangents)
    _options = {"split": True, "tcoords": None}
    _ghosts_for = "frames at the points it shares with other pieces see only its side"

    def SetSplit(self, split):
        """Split points whose corners need different frames (mirror lines; default on)."""
        self._set("split", split)

    def GetSplit(self):
        return self._values["split"]

    def SplitOn(self):
        self.SetSplit(True)

    def SplitOff(self):
        self.SetSplit(False)


class SampleTexture(_Sampling, _Tcoords, PolyDataFilter):
    """Texture colours as point data (see ``mesh.texmap.sample``).

    Options: ``Texture`` (an image file path, numpy array, ``pyvista.Texture``
    or ``vtkImageData``; call ``Modified()`` after changing an image in
    place), ``Method``, ``Wrap``, ``Name``, ``Tcoords`` (the texture-coordinate
    set; None: the active one).

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import SampleTexture
    >>> from pvtexmap.textures import checker
    >>> alg = SampleTexture()
    >>> alg.SetInputData(pv.Sphere().texmap.spherical())
    >>> alg.SetTexture(checker(64, 32))
    >>> alg.SetMethod("nearest")
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetPointData().GetScalars().GetName()
    'Texture Colors'
    """

    _operation = staticmethod(ops.sample)
    _options = {"texture": None, "method": "bilinear", "wrap": "repeat",
                "name": TEXTURE_COLORS, "tcoords": None}

    def SetName(self, name):
        """Name of the point array of colours (default "Texture Colors")."""
        self._set("name", name)

    def GetName(self):
        return self._values["name"]


class ApplyNormalMap(_Sampling, _Tcoords, _GhostLevel):
    """Point normals perturbed by a tangent-space normal map (see ``mesh.texmap.apply_normal_map``).

    Options: ``Texture`` (the normal map: an image file path, numpy array,
    ``pyvista.Texture`` or ``vtkImageData``; call ``Modified()`` after
    changing an image in place), ``Strength``, ``Convention`` ("opengl" or
    "directx"), ``Method``, ``Wrap``, ``Tcoords``.
    """

    _operation = staticmethod(ops.apply_normal_map)
    _options = {"texture": None, "strength": 1.0, "convention": "opengl",
                "method": "bilinear", "wrap": "repeat", "tcoords": None}
    _ghosts_for = "frames at the points it shares with other pieces see only its side"

    def SetStrength(self, strength):
        """Scale of the map's slopes (default 1; 0 keeps the geometric normals)."""
        self._set("strength", strength)

    def GetStrength(self):
        return self._values["strength"]

    def SetConvention(self, convention):
        """Green channel: "opengl" (up, default) or "directx" (down)."""
        self._set("convention", convention)

    def GetConvention(self):
        return self._values["convention"]


class ComputeNormals(_GhostLevel):
    """Seam-aware smooth point normals (see ``mesh.texmap.normals``).

    Unlike ``vtkPolyDataNormals`` on a mesh split at UV seams, the copies of a
    split point get one normal, so the seam does not show in the shading.
    """

    _operation = staticmethod(ops.normals)
    _options = {}
    _ghosts_for = "normals at the points it shares with other pieces see only its side"


class WeldPoints(PolyDataFilter):
    """Merge points whose position, normal and texture coordinates agree (see
    ``mesh.texmap.weld``).

    Under MPI each piece is welded on its own: the points of one piece merge
    as they do in the whole mesh, and a point that pieces share stays one
    point in each of them (ghost cells and their marks pass through).
    """

    _operation = staticmethod(ops.weld)
    _options = {}


class TexturedMeshWriter(_Tcoords, _WholeMesh):
    """Write the input with its textures as glTF/GLB or OBJ + MTL (see ``mesh.texmap.save``).

    A VTK-style writer: ``SetFileName``, then ``Write()`` (or ``Update()``); it
    has no output. Options: ``FileName`` (``.glb``, ``.gltf`` or ``.obj``),
    ``Texture``, ``NormalMap`` (images), ``Materials`` (a list of
    ``pvtexmap.textured.Material``), ``Scalars`` with ``Cmap`` (a (K, 3|4)
    colour table) and ``Clim``, ``Tcoords``. It writes one file, so under MPI
    the mesh must be in one process (the others hold empty pieces, and write
    nothing).

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import TexturedMeshWriter
    >>> from pvtexmap.textures import checker
    >>> writer = TexturedMeshWriter()
    >>> writer.SetInputData(pv.Sphere().texmap.spherical(up="z"))
    >>> writer.SetFileName("globe.glb")
    >>> writer.SetTexture(checker(64, 32))
    >>> writer.Write()  # doctest: +SKIP
    1
    """

    _operation = staticmethod(ops.save)
    _options = {"file_name": None, "texture": None, "normal_map": None, "materials": None,
                "scalars": None, "cmap": None, "clim": None, "tcoords": None}
    _whole = "the mesh goes to one file"

    def __init__(self):
        super().__init__()
        self.SetNumberOfOutputPorts(0)

    def SetFileName(self, path):
        """The file to write: ``.glb``, ``.gltf`` or ``.obj``."""
        self._set("file_name", path)

    def GetFileName(self):
        return self._values["file_name"]

    def SetTexture(self, texture):
        """The base-colour image (anything ``pvtexmap.imagedata.read_image`` reads)."""
        self._set("texture", texture)

    def GetTexture(self):
        return self._values["texture"]

    def SetNormalMap(self, normal_map):
        """The tangent-space normal map image."""
        self._set("normal_map", normal_map)

    def GetNormalMap(self):
        return self._values["normal_map"]

    def SetMaterials(self, materials):
        """Instead of the images: a ``pvtexmap.textured.Material`` per ``"Material Ids"`` value."""
        self._set("materials", materials)

    def GetMaterials(self):
        return self._values["materials"]

    def SetScalars(self, scalars):
        """Instead of images: the point array to colour the mesh by, through ``Cmap``."""
        self._set("scalars", scalars)

    def GetScalars(self):
        return self._values["scalars"]

    def SetCmap(self, cmap):
        """The colour table for ``Scalars``: (K, 3) or (K, 4), uint8 or float in [0, 1]."""
        self._set("cmap", cmap)

    def GetCmap(self):
        return self._values["cmap"]

    def SetClim(self, low, high=None):
        """The scalar range the colour table spans, ``SetClim(low, high)``; None: theirs."""
        self._set("clim", low if high is None else (low, high))

    def GetClim(self):
        return self._values["clim"]

    def RequestUpdateExtent(self, request, inInfo, outInfo):
        # a sink: under MPI each process asks for its own piece (a reader that gives the
        # whole mesh to one of them makes it writable); in one process, the whole mesh
        ranks = Ranks(self._controller)
        if ranks.parallel:
            asked = inInfo[0].GetInformationObject(0)
            asked.Set(_Pipeline.UPDATE_PIECE_NUMBER(), self._controller.GetLocalProcessId())
            asked.Set(_Pipeline.UPDATE_NUMBER_OF_PIECES(), ranks.size)
            asked.Set(_Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS(), 0)
        return 1

    def _kwargs(self):
        options = dict(self._values)
        path = options.pop("file_name")
        if path is None:
            raise ValueError("no file name: call SetFileName(path) first")
        return {"path": path, **options}

    def RequestData(self, request, inInfo, outInfo):
        mesh = vtkPolyData.GetData(inInfo[0])
        ranks = Ranks(self._controller)
        try:
            kwargs = self._kwargs()
            if ranks.parallel:
                self._reduce(mesh, ranks)  # refuses a mesh split across processes
                if mesh.GetNumberOfPoints() == 0:
                    return 1  # another process holds the mesh and writes it
            ops.save(mesh, progress=lambda fraction, stage: self.UpdateProgress(fraction),
                     **kwargs)
        except (ValueError, TypeError) as error:
            self._report_error(error)
            return 0
        return 1

    def Write(self):
        """Write the file (the input's pipeline is updated first); 1 on success."""
        self.Modified()
        return int(bool(self.Update()))
