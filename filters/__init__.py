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
the accessor's message) and leaves the output empty. Only numpy and
vtkmodules are imported, so the filters run in ParaView's ``pvbatch`` too.
"""

from __future__ import annotations

import numpy as np
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkCommand, vtkOutputWindow
from vtkmodules.vtkCommonDataModel import vtkPolyData

from .. import ops

__all__ = [
    "ComputeTangents",
    "ApplyNormalMap",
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

    def _set(self, key, value):
        if not _same(self._values[key], value):
            self._values[key] = value
            self.Modified()

    def SetInputData(self, data):
        """Use ``data`` (a vtkPolyData) as the input, like VTK's C++ filters."""
        self.SetInputDataObject(0, data)

    def GetOutput(self):
        """The output vtkPolyData (after ``Update()``)."""
        return self.GetOutputDataObject(0)

    def _kwargs(self):
        return dict(self._values)

    def _error(self, message):
        message = f"{type(self).__name__}: {message}"
        vtkOutputWindow.GetInstance().DisplayErrorText(message)
        self.InvokeEvent(vtkCommand.ErrorEvent, message)

    def RequestData(self, request, inInfo, outInfo):
        mesh = vtkPolyData.GetData(inInfo[0])
        try:
            result = type(self)._operation(
                mesh, progress=lambda fraction, stage: self.UpdateProgress(fraction),
                **self._kwargs(),
            )
        except (ValueError, TypeError) as error:
            self._error(error)
            return 0
        vtkPolyData.GetData(outInfo).ShallowCopy(result)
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


class TextureMapToPlane(PolyDataFilter):
    """Planar texture coordinates (like ``vtkTextureMapToPlane``, see ``mesh.texmap.planar``).

    Options: ``Origin``, ``PointU``, ``PointV`` (all three, or None to fit the
    plane to the points).
    """

    _operation = staticmethod(ops.planar)
    _options = {"origin": None, "point_u": None, "point_v": None}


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


class TextureMapToSphere(_Center, _SplitSeams, PolyDataFilter):
    """Spherical texture coordinates with split seams (see ``mesh.texmap.spherical``).

    Options: ``Center`` (None: bounding-box centre), ``Up``, ``SplitSeams``.
    """

    _operation = staticmethod(ops.spherical)
    _options = {"center": None, "up": (0.0, 1.0, 0.0), "split_seams": True}

    def SetUp(self, x, y=None, z=None):
        """The polar axis, ``SetUp(x, y, z)`` (default +y)."""
        self._set("up", _vector(x, y, z))

    def GetUp(self):
        return self._values["up"]


class TextureMapToCylinder(_Center, _SplitSeams, PolyDataFilter):
    """Cylindrical texture coordinates with split seams (see ``mesh.texmap.cylindrical``).

    Options: ``Center`` (None: bounding-box centre), ``Axis``, ``SplitSeams``.
    """

    _operation = staticmethod(ops.cylindrical)
    _options = {"center": None, "axis": (0.0, 1.0, 0.0), "split_seams": True}

    def SetAxis(self, x, y=None, z=None):
        """The cylinder axis, ``SetAxis(x, y, z)`` (default +y)."""
        self._set("axis", _vector(x, y, z))

    def GetAxis(self):
        return self._values["axis"]


class TextureMapToCube(_Center, PolyDataFilter):
    """Cube-map texture coordinates (see ``mesh.texmap.cube``).

    Options: ``Layout`` ("cross" or "faces"), ``Center``, ``Size`` (None:
    from the bounding box).
    """

    _operation = staticmethod(ops.cube)
    _options = {"layout": "cross", "center": None, "size": None}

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


class TextureMapToAtlas(PolyDataFilter):
    """Automatic xatlas UV atlas (see ``mesh.texmap.atlas``).

    Options: ``Options``, a dict of xatlas chart and pack options.
    """

    _operation = staticmethod(ops.atlas)
    _options = {"options": None}

    def SetOptions(self, options):
        """xatlas options by name, for example ``{"padding": 2, "max_cost": 4.0}``."""
        self._set("options", options)

    def GetOptions(self):
        return self._values["options"]

    def _kwargs(self):
        return dict(self._values["options"] or {})


class ComputeTangents(PolyDataFilter):
    """MikkTSpace tangent frames from the texture coordinates (see ``mesh.texmap.tangents``).

    Unlike ``vtkPolyDataTangents`` the tangents are the MikkTSpace basis that
    normal maps are baked against: orthogonal to the normal, with a handedness,
    and split at mirror lines. Options: ``Split`` (default on).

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
    _options = {"split": True}

    def SetSplit(self, split):
        """Split points whose corners need different frames (mirror lines; default on)."""
        self._set("split", split)

    def GetSplit(self):
        return self._values["split"]

    def SplitOn(self):
        self.SetSplit(True)

    def SplitOff(self):
        self.SetSplit(False)


class SampleTexture(_Sampling, PolyDataFilter):
    """Texture colours as point data (see ``mesh.texmap.sample``).

    Options: ``Texture`` (an image file path, numpy array, ``pyvista.Texture``
    or ``vtkImageData``; call ``Modified()`` after changing an image in
    place), ``Method``, ``Wrap``, ``Name``.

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
                "name": "Texture Colors"}

    def SetName(self, name):
        """Name of the point array of colours (default "Texture Colors")."""
        self._set("name", name)

    def GetName(self):
        return self._values["name"]


class ApplyNormalMap(_Sampling, PolyDataFilter):
    """Point normals perturbed by a tangent-space normal map (see ``mesh.texmap.apply_normal_map``).

    Options: ``Texture`` (the normal map: an image file path, numpy array,
    ``pyvista.Texture`` or ``vtkImageData``; call ``Modified()`` after
    changing an image in place), ``Strength``, ``Convention`` ("opengl" or
    "directx"), ``Method``, ``Wrap``.
    """

    _operation = staticmethod(ops.apply_normal_map)
    _options = {"texture": None, "strength": 1.0, "convention": "opengl",
                "method": "bilinear", "wrap": "repeat"}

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
