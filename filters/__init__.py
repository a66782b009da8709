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

Every option has a VTK-style ``SetX``/``GetX`` pair (``Set`` calls
``Modified()`` when the value changes; booleans also get ``XOn``/``XOff``).
They give exactly what the ``mesh.texmap`` accessor gives. A bad input or
option is reported through VTK's error mechanism (an ``ErrorEvent`` carrying
the accessor's message) and leaves the output empty; an empty input gives an
empty output. The bakes (``BakeNormalMap``, ``BakeArrays``,
``TransferTexture``, ``BakeViews``) output a ``vtkImageData``, the writer
nothing; the others a ``vtkPolyData``. Only numpy and vtkmodules are imported,
so the filters run in ParaView's ``pvbatch`` too (``pvtexmap.paraview_plugin``
shows them in ParaView).

Data split across processes (MPI): when VTK's global controller (or the one
given to ``SetController``) has more than one process, every default that
depends on the whole mesh is computed over all the pieces (the centre of the
mappings, the cylinder's height range, the fitted plane and its
extent, the cube), so each piece gets the texture coordinates the whole mesh
would get; a process with an empty piece takes part and outputs an empty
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
so does ``TextureQuality``, its area distortion measured against the whole
mesh's UV scale, which the pieces add up from the cells each owns.
``vtkOriginalPointIds`` number the points of each piece (they index the
piece's input); points split at seams, and the points and cells of a
decimated mesh, get no ``GlobalIds``, which name one point or cell each.
"""

from __future__ import annotations

import warnings
import weakref

import numpy as np
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkCommand, vtkObject, vtkOutputWindow
from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkImageData, vtkPolyData
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as _Pipeline
from vtkmodules.vtkParallelCore import vtkMultiProcessController

from .. import ops
from .. import uv as _uv
from .._checks import as_size
from ..bake import BakeWarning
from ..imagedata import image_data
from ..meshdata import drop_ghost_cells, has_ghost_array, owned_points
from ..names import BAKE_MASK, NORMAL_MAP, TCOORDS, TEXTURE, TEXTURE_COLORS
from ._parallel import Ranks, holders, one_holder, whole_bounds, whole_center

__all__ = [
    "ApplyNormalMap",
    "BakeArrays",
    "BakeNormalMap",
    "BakeViews",
    "ComputeNormals",
    "ComputeTangents",
    "DecimateTextured",
    "Flatten",
    "SampleTexture",
    "TextureMapToAtlas",
    "TextureMapToCamera",
    "TextureMapToCube",
    "TextureMapToCylinder",
    "TextureMapToPlane",
    "TextureMapToSphere",
    "TextureQuality",
    "TexturedMeshWriter",
    "TransferTexture",
    "WeldPoints",
]

# what the reports of an operation may be: its own checks, and a missing optional extra
_REPORTED = (ValueError, TypeError, ImportError)


def _vector(x, y, z):
    """``SetX(1, 2, 3)``, ``SetX((1, 2, 3))`` and ``SetX(None)`` as the value they mean."""
    if y is None and z is None:
        return tuple(x) if isinstance(x, (list, tuple)) else x
    return (x, y, z)


def _pair(width, height):
    """``SetX(256, 128)``, ``SetX((256, 128))``, ``SetX(256)`` and ``SetX(None)`` as the value."""
    if height is None:
        return tuple(width) if isinstance(width, (list, tuple)) else width
    return (width, height)


def _same(old, new):
    """Whether a Set call leaves the option as it was: arrays and VTK objects (a camera
    one moves stays equal to itself) by identity, other values by equality."""
    if old is new:
        return True
    if any(isinstance(value, (np.ndarray, vtkObject)) for value in (old, new)):
        return False
    try:
        return bool(old == new)
    except (TypeError, ValueError):  # values holding arrays: (K, R, t) cameras
        return False


class _Algorithm(VTKPythonAlgorithmBase):
    """What every pvtexmap algorithm shares.

    The options with their defaults (``_options``, the operation's keywords),
    set and got by the ``SetX``/``GetX`` each class writes out; the processes a
    mesh split into pieces spans; VTK's error and warning reports.
    """

    _options: dict = {}

    def __init__(self, inputs=1, output="vtkPolyData"):
        super().__init__(nInputPorts=inputs, inputType="vtkPolyData",
                         nOutputPorts=1, outputType=output)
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
        """The output (after ``Update()``): a vtkPolyData, or a bake's vtkImageData."""
        return self.GetOutputDataObject(0)

    def _report_error(self, error):
        """Report an error VTK's way: the output window and an ErrorEvent."""
        message = f"{type(self).__name__}: {error}"
        vtkOutputWindow.GetInstance().DisplayErrorText(message)
        self.InvokeEvent(vtkCommand.ErrorEvent, message)

    def _report_warning(self, warning):
        """Report a warning VTK's way: the output window and a WarningEvent."""
        message = f"{type(self).__name__}: {warning}"
        vtkOutputWindow.GetInstance().DisplayWarningText(message)
        self.InvokeEvent(vtkCommand.WarningEvent, message)

    def _progress(self, fraction, stage):
        self.UpdateProgress(fraction)


class PolyDataFilter(_Algorithm):
    """Base of the mesh filters: PolyData in, PolyData out, options as Set/Get.

    Subclasses name the operation (a function of :mod:`pvtexmap.ops`), its
    options with their defaults (``_options``, the operation's keywords) and
    write out a ``SetX``/``GetX`` per option.
    """

    _operation = None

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
            result = type(self)._operation(mesh, progress=self._progress, **kwargs)
            result = self._finish(result, mesh, outInfo.GetInformationObject(0))
        except _REPORTED as error:
            self._report_error(error)
            return 0
        output.ShallowCopy(result)
        return 1


class _Center:
    """The ``Center`` option of the mappings around a centre."""

    def SetCenter(self, x, y=None, z=None):
        """The centre, ``SetCenter(x, y, z)``; None: the mesh's own (see the filter)."""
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


class _Occlusion:
    """The ``Occlusion`` of the filters that look at the mesh through a camera."""

    def SetOcclusion(self, occlusion):
        """Whether the mesh can hide parts of itself from a camera (default on)."""
        self._set("occlusion", occlusion)

    def GetOcclusion(self):
        return self._values["occlusion"]

    def OcclusionOn(self):
        self.SetOcclusion(True)

    def OcclusionOff(self):
        self.SetOcclusion(False)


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
            self._report_warning(
                f"piece {info.Get(_Pipeline.UPDATE_PIECE_NUMBER())} of "
                f"{info.Get(_Pipeline.UPDATE_NUMBER_OF_PIECES())} came without ghost cells, so "
                f"{self._ghosts_for}; put a ghost cells generator (ParaView's "
                "GhostCellsGenerator) before this filter")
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

    Options: ``Center`` (None: the area-weighted centroid of the surface, of
    every piece together under MPI), ``Up`` (a vector or "x", "y", "z", "-x",
    ...), ``Seam`` (longitude in degrees where u wraps), ``SplitSeams``,
    ``Name``.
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

    Options: ``Center`` (None: the area-weighted centroid), ``Axis`` (a vector or "x",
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
    from the bounding box, its centre and largest half-extent, of every
    piece under MPI), ``Name``.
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
        one_holder(ranks, self._whole, ("the mesh", mesh))
        return {}


class TextureMapToAtlas(_Name, _WholeMesh):
    """Automatic xatlas UV atlas, no chart mirrored (see ``mesh.texmap.atlas``).

    Options: ``Options``, a dict of xatlas chart and pack options, ``Repair``
    (cut non-manifold edges and vertices apart first), ``Unmirror`` (default
    on), ``Name``. The output has the cell array ``"Chart Ids"`` and the field
    data ``"Atlas Size"``. xatlas cuts and packs the whole surface at once, so
    under MPI the mesh must be in one process (the others holding empty
    pieces): more than one piece is an error.
    """

    _operation = staticmethod(ops.atlas)
    _options = {"options": None, "repair": False, "unmirror": True, "name": TCOORDS}
    _whole = "xatlas charts the whole surface at once"

    def SetOptions(self, options):
        """xatlas options by name, for example ``{"padding": 2, "max_cost": 4.0}``."""
        self._set("options", options)

    def GetOptions(self):
        return self._values["options"]

    def SetRepair(self, repair):
        """Cut non-manifold edges and vertices apart before unwrapping (default off)."""
        self._set("repair", repair)

    def GetRepair(self):
        return self._values["repair"]

    def RepairOn(self):
        self.SetRepair(True)

    def RepairOff(self):
        self.SetRepair(False)

    def SetUnmirror(self, unmirror):
        """Flip the charts xatlas's packer mirrored (default on; off: xatlas's own layout)."""
        self._set("unmirror", unmirror)

    def GetUnmirror(self):
        return self._values["unmirror"]

    def UnmirrorOn(self):
        self.SetUnmirror(True)

    def UnmirrorOff(self):
        self.SetUnmirror(False)

    def _xatlas_options(self):
        return self._values["options"] or {}

    def _kwargs(self):
        values = dict(self._values)
        del values["options"]
        return dict(self._xatlas_options(), **values)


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


class Flatten(_Name, _WholeMesh):
    """One chart for a disc-like surface, by PyMeshLab (see ``mesh.texmap.flatten``).

    Options: ``Method`` ("lscm" or "harmonic"), ``Name``. Needs PyMeshLab
    (``pip install 'pvtexmap[meshlab]'``); a closed mesh, or one with holes,
    is reported as an error that points to ``TextureMapToAtlas``. The chart
    spans the whole surface, so under MPI the mesh must be in one process.
    """

    _operation = staticmethod(ops.flatten)
    _options = {"method": "lscm", "name": TCOORDS}
    _whole = "it flattens the whole surface into one chart"

    def SetMethod(self, method):
        """"lscm" (angles kept best, default) or "harmonic" (the boundary on a circle)."""
        self._set("method", method)

    def GetMethod(self):
        return self._values["method"]


class TextureQuality(_Tcoords, PolyDataFilter):
    """The UV layout's distortion per cell (see ``mesh.texmap.distortion``).

    Adds the cell arrays ``"UV Angle Distortion"``, ``"UV Area Distortion"``,
    ``"UV Mirrored"``, ``"UV Overlap"`` (how many other triangles each
    overlaps on the texels of a ``Size`` texture, 1024 x 1024 without one)
    and, with ``Size`` (texture width and height), ``"Texel Density"`` (and
    the angle distortion measured in its texels); ``Tcoords`` names the
    texture-coordinate set (the active one by default). The area distortion
    is relative to the whole mesh's mean UV scale: under MPI the pieces add up
    their own cells' UV and surface areas (ghost cells left out), so every
    piece gets the values of the whole mesh; overlaps are counted among the
    triangles of each piece.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import TextureQuality
    >>> alg = TextureQuality()
    >>> alg.SetInputData(pv.Plane().triangulate().texmap.planar())
    >>> alg.SetSize(256, 256)
    >>> alg.Update()
    True
    >>> out = alg.GetOutput().GetCellData()
    >>> [round(v, 4) for v in out.GetArray("UV Angle Distortion").GetRange()]
    [1.0, 1.0]
    >>> [round(v, 2) for v in out.GetArray("Texel Density").GetRange()]
    [256.0, 256.0]
    """

    _operation = staticmethod(ops.distortion)
    _options = {"size": None, "tcoords": None}

    def _whole_mesh_options(self, mesh, ranks):
        def part():  # each cell counted by the piece that owns it
            return ops._uv_area_totals(drop_ghost_cells(mesh), tcoords=self._values["tcoords"])

        uv_total, surface_total = ranks.sum(part, [0.0, 0.0])
        if uv_total > 0 and surface_total > 0:
            return {"scale": uv_total / surface_total}
        return {}  # no UV area anywhere: each piece's own scale is 0 too

    def SetSize(self, width, height=None):
        """The texture's size, ``SetSize(width, height)``; None: no texel density."""
        self._set("size", _pair(width, height))

    def GetSize(self):
        return self._values["size"]


class DecimateTextured(_Tcoords, _WholeMesh):
    """Decimation that keeps texture coordinates and seams, by PyMeshLab (see
    ``mesh.texmap.decimate``); a mesh without texture coordinates gets VTK's
    quadric decimation (``TargetReduction`` only).

    Options: ``TargetReduction`` (share of triangles to remove, default 0.9),
    ``QualityThreshold``, ``TextureWeight``, ``PreserveBoundary``,
    ``BoundaryWeight``, ``OptimalPlacement``, ``PreserveNormal``,
    ``PlanarQuadric``, ``Tcoords``. With texture coordinates it needs PyMeshLab
    (``pip install 'pvtexmap[meshlab]'``). Edges collapse anywhere on the surface, so under
    MPI the mesh must be in one process. The new points and cells get no
    ``GlobalIds``.
    """

    _operation = staticmethod(ops.decimate)
    _options = {"target_reduction": 0.9, "quality_threshold": 0.3, "texture_weight": 1.0,
                "preserve_boundary": False, "boundary_weight": 1.0, "optimal_placement": True,
                "preserve_normal": False, "planar_quadric": False, "tcoords": None}
    _whole = "it collapses edges anywhere on the surface"

    def SetTargetReduction(self, reduction):
        """The share of the triangles to remove, in [0, 1) (default 0.9 keeps a tenth)."""
        self._set("target_reduction", reduction)

    def GetTargetReduction(self):
        return self._values["target_reduction"]

    def SetQualityThreshold(self, threshold):
        """Penalty on collapses that make thin triangles, 0..1 (default 0.3)."""
        self._set("quality_threshold", threshold)

    def GetQualityThreshold(self):
        return self._values["quality_threshold"]

    def SetTextureWeight(self, weight):
        """Weight of the texture-coordinate error against the geometric one (default 1)."""
        self._set("texture_weight", weight)

    def GetTextureWeight(self):
        return self._values["texture_weight"]

    def SetPreserveBoundary(self, preserve):
        """Keep boundary edges in place (default off)."""
        self._set("preserve_boundary", preserve)

    def GetPreserveBoundary(self):
        return self._values["preserve_boundary"]

    def PreserveBoundaryOn(self):
        self.SetPreserveBoundary(True)

    def PreserveBoundaryOff(self):
        self.SetPreserveBoundary(False)

    def SetBoundaryWeight(self, weight):
        """How strongly the boundary is kept, with ``PreserveBoundary`` (default 1)."""
        self._set("boundary_weight", weight)

    def GetBoundaryWeight(self):
        return self._values["boundary_weight"]

    def SetOptimalPlacement(self, optimal):
        """Move points where the error is least (default on); off keeps input points."""
        self._set("optimal_placement", optimal)

    def GetOptimalPlacement(self):
        return self._values["optimal_placement"]

    def OptimalPlacementOn(self):
        self.SetOptimalPlacement(True)

    def OptimalPlacementOff(self):
        self.SetOptimalPlacement(False)

    def SetPreserveNormal(self, preserve):
        """Refuse collapses that flip a face (default off)."""
        self._set("preserve_normal", preserve)

    def GetPreserveNormal(self):
        return self._values["preserve_normal"]

    def PreserveNormalOn(self):
        self.SetPreserveNormal(True)

    def PreserveNormalOff(self):
        self.SetPreserveNormal(False)

    def SetPlanarQuadric(self, planar):
        """Keep flat regions well shaped (default off)."""
        self._set("planar_quadric", planar)

    def GetPlanarQuadric(self):
        return self._values["planar_quadric"]

    def PlanarQuadricOn(self):
        self.SetPlanarQuadric(True)

    def PlanarQuadricOff(self):
        self.SetPlanarQuadric(False)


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
            ops.save(mesh, progress=self._progress, **kwargs)
        except _REPORTED as error:
            self._report_error(error)
            return 0
        return 1

    def Write(self):
        """Write the file (the input's pipeline is updated first); 1 on success."""
        self.Modified()
        return int(bool(self.Update()))


class TextureMapToCamera(_Name, _Occlusion, _WholeMesh):
    """Texture coordinates from a calibrated camera (see ``mesh.texmap.project``).

    Options: ``Camera`` (a ``vtkCamera``, such as a renderer's active camera;
    OpenCV's ``(K, R, t[, distortion])`` or a dict of them; a JSON/YAML camera
    file), ``ImageSize`` (``(W, H)`` of the photo), ``Name``, ``Occlusion``.
    The output also has the point array ``"Visible"``. The filter watches a
    ``vtkCamera`` it is given: moving or zooming it makes the next
    ``Update()`` map again, as a VTK filter re-runs when an object it holds
    changes. With occlusion any part of the mesh may hide a point, so under
    MPI the mesh must be in one process.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vtkmodules.vtkRenderingCore import vtkCamera
    >>> from pvtexmap.filters import TextureMapToCamera
    >>> camera = vtkCamera()
    >>> camera.SetPosition(0, 0, 4)
    >>> alg = TextureMapToCamera()
    >>> alg.SetInputData(pv.Sphere())
    >>> alg.SetCamera(camera)
    >>> alg.SetImageSize(640, 480)
    >>> alg.Update()
    True
    >>> out = pv.wrap(alg.GetOutput())
    >>> out.active_texture_coordinates.shape, out["Visible"].dtype
    ((842, 2), dtype('uint8'))
    """

    _operation = staticmethod(ops.project)
    _options = {"camera": None, "image_size": None, "name": TCOORDS, "occlusion": True}
    _whole = "other pieces may hide a point from the camera"

    _watching = None  # (the vtkCamera watched, the finalizer that stops watching it)

    def SetCamera(self, camera):
        """The camera: a ``vtkCamera``, ``(K, R, t[, distortion])``, a dict, or a camera file."""
        self._set("camera", camera)
        camera = self._values["camera"]
        if self._watching is not None and self._watching[0] is camera:
            return
        if self._watching is not None:
            self._watching[1]()  # removes the observer from the camera it was added to
            self._watching = None
        if isinstance(camera, vtkObject):  # its ModifiedEvent marks the filter modified
            algorithm = weakref.ref(self)  # the camera does not keep the filter alive

            def moved(_camera, _event):
                if algorithm() is not None:
                    algorithm().Modified()

            tag = camera.AddObserver(vtkCommand.ModifiedEvent, moved)
            stop = weakref.finalize(self, camera.RemoveObserver, tag)  # also when the filter goes
            stop.atexit = False
            self._watching = (camera, stop)

    def GetCamera(self):
        return self._values["camera"]

    def SetImageSize(self, width, height=None):
        """The photo's size, ``SetImageSize(W, H)``; None: the camera's own (a camera file's)."""
        self._set("image_size", _pair(width, height))

    def GetImageSize(self):
        return self._values["image_size"]

    def _kwargs(self):
        if self._values["camera"] is None:
            raise ValueError("no camera: call SetCamera(camera) first")
        return dict(self._values)


# ---------------------------------------------------------------------------
# Bakes: PolyData in (the mesh, and a high mesh or source on port 1), vtkImageData
# out, the image's texels placed in texture space (see pvtexmap.imagedata.image_data)
# ---------------------------------------------------------------------------


class _BakeFilter(_Algorithm):
    """Base of the bake filters: one or two PolyData inputs, one vtkImageData output.

    Subclasses write their setters out and implement ``_bake(mesh, other)``,
    which returns the output image. Every bake has ``Size``, ``Padding`` and
    ``CheckMemory`` (refuse a bake that would need more memory than is
    available; on by default). ``BakeWarning``s of the bake become VTK
    warnings (a ``WarningEvent``), errors VTK errors, as in the other filters.
    A bake fills one image from the whole mesh (``_whole`` says what else it
    needs), so under MPI one process must hold the mesh and the input on port
    1 (``_second`` names it) and the others empty pieces, which give empty
    images; an empty mesh gives an empty image.
    """

    _options = {"size": 1024, "padding": 4, "check_memory": True}
    _second_optional = False
    _input_ports = 2  # the mesh, and the high mesh or source
    _second = "the source mesh"
    _whole = ""

    def __init__(self):
        super().__init__(self._input_ports, "vtkImageData")

    def FillInputPortInformation(self, port, info):
        info.Set(vtkAlgorithm.INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData")
        if port == 1 and self._second_optional:
            info.Set(vtkAlgorithm.INPUT_IS_OPTIONAL(), 1)
        return 1

    def SetInputData(self, data):
        """Use ``data`` (a vtkPolyData with texture coordinates) as the mesh to bake for."""
        self.SetInputDataObject(0, data)

    def SetSize(self, width, height=None):
        """Set the image size: ``SetSize(1024)`` or ``SetSize(2048, 1024)``."""
        self._set("size", _pair(width, height))

    def GetSize(self):
        """Get the image size as ``(width, height)``."""
        size = self._values["size"]
        return (size, size) if isinstance(size, int) else tuple(size)

    def SetPadding(self, padding):
        """Set the rings of texels baked around every chart (default 4)."""
        self._set("padding", padding)

    def GetPadding(self):
        """Get the padding in texels."""
        return self._values["padding"]

    def SetCheckMemory(self, check):
        """Refuse a bake whose estimated peak memory exceeds the memory available (default
        on; see ``pvtexmap.bake.bake_memory``); off goes ahead anyway."""
        self._set("check_memory", check)

    def GetCheckMemory(self):
        """Get whether the bake's memory is checked first."""
        return self._values["check_memory"]

    def RequestInformation(self, request, inInfo, outInfo):
        try:
            width, height = as_size(self._values["size"])
        except (ValueError, TypeError) as error:
            self._report_error(error)
            return 0
        info = outInfo.GetInformationObject(0)
        info.Set(_Pipeline.WHOLE_EXTENT(), 0, width - 1, 0, height - 1, 0, 0)
        info.Set(vtkDataObject.SPACING(), 1.0 / width, 1.0 / height, 1.0)
        info.Set(vtkDataObject.ORIGIN(), 0.5 / width, 0.5 / height, 0.0)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        mesh = vtkPolyData.GetData(inInfo[0])
        connected = len(inInfo) > 1 and inInfo[1].GetNumberOfInformationObjects() > 0
        other = vtkPolyData.GetData(inInfo[1]) if connected else None
        output = vtkImageData.GetData(outInfo)
        ranks = Ranks(self._controller)
        try:
            if ranks.parallel:  # every process takes part, even one with an empty piece
                inputs = [("the mesh", mesh)] + ([(self._second, other)]
                                                 if self._input_ports > 1 else [])
                one_holder(ranks, self._whole, *inputs)
            if mesh.GetNumberOfPoints() == 0:  # nothing to bake (or another process's turn)
                output.Initialize()
                return 1
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", BakeWarning)
                result = self._bake(mesh, other)
        except _REPORTED as error:
            self._report_error(error)
            return 0
        for warning in caught:
            self._report_warning(warning.message)
        output.ShallowCopy(result)
        return 1


class BakeNormalMap(_BakeFilter):
    """A normal map of a detailed mesh on a coarse one's UVs (see ``mesh.texmap.bake_normal_map``).

    Port 0: the coarse (low) mesh, with texture coordinates; port 1: the
    detailed (high) mesh (``SetHighData``/``SetHighConnection``). The output
    is a vtkImageData whose point scalars ``"Normal Map"`` hold the map (row 0
    at the bottom, as VTK stores images) and ``"Bake Mask"`` the mask. Options:
    ``Size``, ``Dtype`` ("uint8", "uint16", "float32"), ``Space`` ("tangent",
    "object"), ``MaxDistance`` (None: 5% of the high mesh's diagonal),
    ``Padding``, ``Convention``.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import BakeNormalMap
    >>> alg = BakeNormalMap()
    >>> alg.SetInputData(pv.Sphere(theta_resolution=16, phi_resolution=16).texmap.atlas())
    >>> alg.SetHighData(pv.Sphere(theta_resolution=64, phi_resolution=64))
    >>> alg.SetSize(128)
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetDimensions(), alg.GetOutput().GetPointData().GetScalars().GetName()
    ((128, 128, 1), 'Normal Map')
    """

    _operation = staticmethod(ops.bake_normal_map)
    _options = {**_BakeFilter._options, "dtype": "uint8", "space": "tangent",
                "max_distance": None, "convention": "opengl"}
    _second = "the high mesh"
    _whole = "it bakes one image from the whole mesh, with rays that may hit any of the high mesh"

    def SetHighData(self, data):
        """Use ``data`` (a vtkPolyData) as the detailed mesh whose normals are baked."""
        self.SetInputDataObject(1, data)

    def SetHighConnection(self, port):
        """Take the detailed mesh from an algorithm's output port."""
        self.SetInputConnection(1, port)

    def SetDtype(self, dtype):
        """Set the map's dtype: "uint8", "uint16" or "float32" (the vectors themselves)."""
        self._set("dtype", dtype)

    def GetDtype(self):
        """Get the map's dtype."""
        return self._values["dtype"]

    def SetSpace(self, space):
        """Set "tangent" or "object" space."""
        self._set("space", space)

    def GetSpace(self):
        """Get the space the normals are written in."""
        return self._values["space"]

    def SetMaxDistance(self, distance):
        """Set how far the rays look either way (None: 5% of the high mesh's diagonal)."""
        self._set("max_distance", distance)

    def GetMaxDistance(self):
        """Get the ray length (None: the default)."""
        return self._values["max_distance"]

    def SetConvention(self, convention):
        """Set "opengl" (green up) or "directx" (green flipped)."""
        self._set("convention", convention)

    def GetConvention(self):
        """Get the green convention."""
        return self._values["convention"]

    def _bake(self, mesh, high):
        image, mask = self._operation(mesh, high=high, progress=self._progress, **self._values)
        return image_data(image, name=NORMAL_MAP, arrays=[(BAKE_MASK, mask)])


class BakeArrays(_BakeFilter):
    """Point and cell arrays baked into textures (see ``mesh.texmap.bake``).

    Port 0: the mesh with texture coordinates; port 1, optional: a source mesh
    or point cloud the values come from (``SetSourceData``/``SetSourceConnection``).
    The output vtkImageData holds one point array per baked array (the first
    as the scalars) and ``"Bake Mask"``. Options: ``Arrays`` (names; None: the
    active scalars), ``Size``, ``Padding``, ``MaxDistance``, ``Cmap``, ``Clim``.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import BakeArrays
    >>> plane = pv.Plane().triangulate().texmap.planar()
    >>> plane["x"] = plane.points[:, 0]
    >>> alg = BakeArrays()
    >>> alg.SetInputData(plane)
    >>> alg.SetArrays(["x"])
    >>> alg.SetSize(32)
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetPointData().GetScalars().GetName()
    'x'
    """

    _second_optional = True
    _operation = staticmethod(ops.bake)
    _options = {**_BakeFilter._options, "arrays": None, "max_distance": None, "cmap": None,
                "clim": None}
    _second = "the source"
    _whole = "it bakes one image from the whole mesh, with source values from anywhere"

    def SetSourceData(self, data):
        """Take the values from ``data`` (a vtkPolyData surface or point cloud)."""
        self.SetInputDataObject(1, data)

    def SetSourceConnection(self, port):
        """Take the values from an algorithm's output port."""
        self.SetInputConnection(1, port)

    def SetArrays(self, names):
        """Set the names of the arrays to bake (None: the active scalars)."""
        self._set("arrays", None if names is None else
                  ([names] if isinstance(names, str) else list(names)))

    def GetArrays(self):
        """Get the names of the arrays to bake."""
        return self._values["arrays"]

    def SetMaxDistance(self, distance):
        """Set how far from a texel a source value may be (None: any)."""
        self._set("max_distance", distance)

    def GetMaxDistance(self):
        """Get the source distance limit."""
        return self._values["max_distance"]

    def SetCmap(self, cmap):
        """Set a colour map: a matplotlib name or a (K, 3|4) table (None: the values)."""
        self._set("cmap", cmap)

    def GetCmap(self):
        """Get the colour map."""
        return self._values["cmap"]

    def SetClim(self, low, high=None):
        """Set the values at the ends of the colour map, ``SetClim(low, high)``; None: theirs."""
        self._set("clim", _pair(low, high))

    def GetClim(self):
        """Get the colour range (None: the array's range)."""
        return self._values["clim"]

    def _bake(self, mesh, source):
        images, mask = self._operation(mesh, source=source, progress=self._progress,
                                       **self._values)
        (first, pixels), *others = images.items()
        return image_data(pixels, name=first, arrays=[*others, (BAKE_MASK, mask)])


class BakeViews(_Occlusion, _BakeFilter):
    """Photos from calibrated cameras baked into a texture (see ``mesh.texmap.bake_views``).

    Port 0: the mesh with texture coordinates. The output vtkImageData's
    scalars ``"Texture"`` hold the texture, ``"Bake Mask"`` the mask. Options:
    ``Views`` (a list of ``(image, camera)`` pairs, cameras as
    ``TextureMapToCamera`` takes them), ``Size``, ``Padding``, ``Blend``
    ("angle" or "best"), ``Occlusion``.
    """

    _operation = staticmethod(ops.bake_views)
    _input_ports = 1
    _options = {**_BakeFilter._options, "size": 2048, "views": None, "blend": "angle",
                "occlusion": True}
    _whole = "it bakes one image from the whole mesh, any part of which may hide a texel"

    def SetViews(self, views):
        """Set the ``(image, camera)`` pairs (call ``Modified()`` after changing one in place)."""
        self._set("views", None if views is None else list(views))

    def GetViews(self):
        """Get the views."""
        return self._values["views"]

    def SetBlend(self, blend):
        """Set how views seeing one texel combine: "angle" (weighted) or "best"."""
        self._set("blend", blend)

    def GetBlend(self):
        """Get the blend."""
        return self._values["blend"]

    def _bake(self, mesh, _):
        if self._values["views"] is None:
            raise ValueError("BakeViews has no views; call SetViews([(image, camera), ...]) "
                             "first")
        image, mask = self._operation(mesh, progress=self._progress, **self._values)
        return image_data(image, name=TEXTURE, arrays=[(BAKE_MASK, mask)])


class TransferTexture(_Sampling, _BakeFilter):
    """A texture carried over to another UV layout of the same surface (see
    ``mesh.texmap.transfer_texture``).

    Port 0: the mesh with the new texture coordinates; port 1: the source mesh
    the texture belongs to (``SetSourceData``/``SetSourceConnection``). The
    output vtkImageData's scalars ``"Texture"`` hold the new image. Options:
    ``Texture`` (an image file path, numpy array, ``pyvista.Texture`` or
    ``vtkImageData``), ``Size``, ``Padding``, ``Method``, ``Wrap``.
    """

    _operation = staticmethod(ops.transfer_texture)
    _options = {**_BakeFilter._options, "texture": None, "method": "bilinear", "wrap": "repeat"}
    _whole = "it bakes one image from the whole mesh, looking anywhere on the source mesh"

    def SetSourceData(self, data):
        """Use ``data`` (a vtkPolyData with texture coordinates) as the texture's mesh."""
        self.SetInputDataObject(1, data)

    def SetSourceConnection(self, port):
        """Take the texture's mesh from an algorithm's output port."""
        self.SetInputConnection(1, port)

    def _bake(self, mesh, source):
        if self._values["texture"] is None:
            raise ValueError("TransferTexture has no texture; call SetTexture first")
        image, mask = self._operation(mesh, source=source, progress=self._progress,
                                      **self._values)
        return image_data(image, name=TEXTURE, arrays=[(BAKE_MASK, mask)])
