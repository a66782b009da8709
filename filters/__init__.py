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
the accessor's message) and leaves the output empty. Only numpy and vtkmodules
are imported, so the filters run in ParaView's ``pvbatch`` too.
"""

from __future__ import annotations

import numpy as np
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkCommand, vtkOutputWindow
from vtkmodules.vtkCommonDataModel import vtkPolyData

from .. import ops
from ..names import TCOORDS, TEXTURE_COLORS

__all__ = [
    "ComputeNormals",
    "ComputeTangents",
    "ApplyNormalMap",
    "DecimateTextured",
    "Flatten",
    "TexturedMeshWriter",
    "WeldPoints",
    "SampleTexture",
    "TextureMapToAtlas",
    "TextureMapToCube",
    "TextureMapToCylinder",
    "TextureMapToPlane",
    "TextureMapToSphere",
    "TextureQuality",
]


def _vtk_value(args):
    """``SetX(1, 2, 3)`` and ``SetX((1, 2, 3))`` both mean the tuple."""
    if len(args) == 1:
        value = args[0]
        return tuple(value) if isinstance(value, (list, tuple)) else value
    return tuple(args)


def _same(old, new):
    """Whether a Set call leaves the option as it was (arrays compare by identity)."""
    if old is new:
        return True
    if isinstance(old, np.ndarray) or isinstance(new, np.ndarray):
        return False
    return old == new


class PolyDataFilter(VTKPythonAlgorithmBase):
    """Base of the pvtexmap filters: PolyData in, PolyData out, options as Set/Get.

    Subclasses name the operation (a function of :mod:`pvtexmap.ops`) and the
    options with their defaults; ``SetX``/``GetX`` are made from ``_options``.
    """

    _operation = None
    _options: dict = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for key, default in cls._options.items():
            name = "".join(part.capitalize() for part in key.split("_"))
            cls._add_accessors(key, name, isinstance(default, bool))

    @classmethod
    def _add_accessors(cls, key, name, boolean):
        def setter(self, *args):
            value = _vtk_value(args)
            if not _same(self._values[key], value):
                self._values[key] = value
                self.Modified()

        def getter(self):
            return self._values[key]

        setter.__doc__ = f"Set the {key!r} option (see pvtexmap.ops.{cls._operation.__name__})."
        getter.__doc__ = f"Get the {key!r} option."
        setattr(cls, f"Set{name}", setter)
        setattr(cls, f"Get{name}", getter)
        if boolean:
            setattr(cls, f"{name}On", lambda self: setter(self, True))
            setattr(cls, f"{name}Off", lambda self: setter(self, False))

    def __init__(self):
        super().__init__(nInputPorts=1, inputType="vtkPolyData",
                         nOutputPorts=1, outputType="vtkPolyData")
        self._values = dict(self._options)

    def SetInputData(self, data):
        """Use ``data`` (a vtkPolyData) as the input, like VTK's C++ filters."""
        self.SetInputDataObject(0, data)

    def GetOutput(self):
        """The output vtkPolyData (after ``Update()``)."""
        return self.GetOutputDataObject(0)

    def _kwargs(self):
        return dict(self._values)

    def RequestData(self, request, inInfo, outInfo):
        mesh = vtkPolyData.GetData(inInfo[0])
        try:
            result = type(self)._operation(
                mesh, progress=lambda fraction, stage: self.UpdateProgress(fraction),
                **self._kwargs(),
            )
        except (ValueError, TypeError, ImportError) as error:
            self._report_error(error)
            return 0
        vtkPolyData.GetData(outInfo).ShallowCopy(result)
        return 1

    def _report_error(self, error):
        """Report an error VTK's way: the output window and an ErrorEvent."""
        message = f"{type(self).__name__}: {error}"
        vtkOutputWindow.GetInstance().DisplayErrorText(message)
        self.InvokeEvent(vtkCommand.ErrorEvent, message)


class TextureMapToPlane(PolyDataFilter):
    """Planar texture coordinates (like ``vtkTextureMapToPlane``, see ``mesh.texmap.planar``).

    Options: ``Origin``, ``PointU``, ``PointV`` (all three, or None to fit the plane),
    ``Name`` (of the texture-coordinate array).
    """

    _operation = staticmethod(ops.planar)
    _options = {"origin": None, "point_u": None, "point_v": None, "name": TCOORDS}


class TextureMapToSphere(PolyDataFilter):
    """Spherical texture coordinates with split seams (see ``mesh.texmap.spherical``).

    Options: ``Center`` (None: bounding-box centre), ``Up`` (a vector or "x", "y",
    "z", "-x", ...), ``Seam`` (longitude in degrees where u wraps), ``SplitSeams``,
    ``Name``.
    """

    _operation = staticmethod(ops.spherical)
    _options = {"center": None, "up": (0.0, 1.0, 0.0), "seam": 0.0, "split_seams": True,
                "name": TCOORDS}


class TextureMapToCylinder(PolyDataFilter):
    """Cylindrical texture coordinates with split seams (see ``mesh.texmap.cylindrical``).

    Options: ``Center``, ``Axis`` (a vector or "x", "y", "z", "-x", ...), ``Seam``,
    ``SplitSeams``, ``Name``.
    """

    _operation = staticmethod(ops.cylindrical)
    _options = {"center": None, "axis": (0.0, 1.0, 0.0), "seam": 0.0, "split_seams": True,
                "name": TCOORDS}


class TextureMapToCube(PolyDataFilter):
    """Cube-map texture coordinates (see ``mesh.texmap.cube``).

    Options: ``Layout`` ("cross" or "faces"), ``Center``, ``Size``, ``Name``.
    """

    _operation = staticmethod(ops.cube)
    _options = {"layout": "cross", "center": None, "size": None, "name": TCOORDS}


class TextureMapToAtlas(PolyDataFilter):
    """Automatic xatlas UV atlas, no chart mirrored (see ``mesh.texmap.atlas``).

    Options: ``Options``, a dict of xatlas chart and pack options, ``Repair``
    (cut non-manifold edges and vertices apart first), ``Unmirror`` (default
    on), ``Name``. The output has the cell array ``"Chart Ids"`` and the field data
    ``"Atlas Size"``.
    """

    _operation = staticmethod(ops.atlas)
    _options = {"options": None, "repair": False, "unmirror": True, "name": TCOORDS}

    def _kwargs(self):
        values = dict(self._values)
        return dict(values.pop("options") or {}, **values)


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
    _options = {"split": True, "tcoords": None}


class SampleTexture(PolyDataFilter):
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


class ApplyNormalMap(PolyDataFilter):
    """Point normals perturbed by a tangent-space normal map (see ``mesh.texmap.apply_normal_map``).

    Options: ``Texture`` (the normal map: an image file path, numpy array,
    ``pyvista.Texture`` or ``vtkImageData``; call ``Modified()`` after
    changing an image in place), ``Strength``, ``Convention`` ("opengl" or
    "directx"), ``Method``, ``Wrap``, ``Tcoords``.
    """

    _operation = staticmethod(ops.apply_normal_map)
    _options = {"texture": None, "strength": 1.0, "convention": "opengl",
                "method": "bilinear", "wrap": "repeat", "tcoords": None}


class Flatten(PolyDataFilter):
    """One chart for a disc-like surface, by PyMeshLab (see ``mesh.texmap.flatten``).

    Options: ``Method`` ("lscm" or "harmonic"), ``Name``. Needs PyMeshLab
    (``pip install 'pvtexmap[meshlab]'``); a closed mesh, or one with holes,
    is reported as an error that points to ``TextureMapToAtlas``.
    """

    _operation = staticmethod(ops.flatten)
    _options = {"method": "lscm", "name": TCOORDS}


class TextureQuality(PolyDataFilter):
    """The UV layout's distortion per cell (see ``mesh.texmap.distortion``).

    Adds the cell arrays ``"UV Angle Distortion"``, ``"UV Area Distortion"``,
    ``"UV Mirrored"`` and, with ``Size`` (texture width and height),
    ``"Texel Density"`` (and the angle distortion measured in its texels);
    ``Tcoords`` names the texture-coordinate set (the active one by default).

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


class DecimateTextured(PolyDataFilter):
    """Decimation that keeps texture coordinates and seams, by PyMeshLab (see
    ``mesh.texmap.decimate``).

    Options: ``TargetReduction`` (share of triangles to remove, default 0.9),
    ``QualityThreshold``, ``TextureWeight``, ``PreserveBoundary``,
    ``BoundaryWeight``, ``OptimalPlacement``, ``PreserveNormal``,
    ``PlanarQuadric``, ``Tcoords``. Needs PyMeshLab (``pip install 'pvtexmap[meshlab]'``).
    """

    _operation = staticmethod(ops.decimate)
    _options = {"target_reduction": 0.9, "quality_threshold": 0.3, "texture_weight": 1.0,
                "preserve_boundary": False, "boundary_weight": 1.0, "optimal_placement": True,
                "preserve_normal": False, "planar_quadric": False, "tcoords": None}


class ComputeNormals(PolyDataFilter):
    """Seam-aware smooth point normals (see ``mesh.texmap.normals``).

    Unlike ``vtkPolyDataNormals`` on a mesh split at UV seams, the copies of a
    split point get one normal, so the seam does not show in the shading.
    """

    _operation = staticmethod(ops.normals)
    _options = {}


class WeldPoints(PolyDataFilter):
    """Merge points whose position, normal and texture coordinates agree (see
    ``mesh.texmap.weld``)."""

    _operation = staticmethod(ops.weld)
    _options = {}


class TexturedMeshWriter(PolyDataFilter):
    """Write the input with its textures as glTF/GLB or OBJ + MTL (see ``mesh.texmap.save``).

    A VTK-style writer: ``SetFileName``, then ``Write()`` (or ``Update()``); it
    has no output. Options: ``FileName`` (``.glb``, ``.gltf`` or ``.obj``),
    ``Texture``, ``NormalMap`` (images), ``Materials`` (a list of
    ``pvtexmap.textured.Material``), ``Scalars`` with ``Cmap`` (a (K, 3|4)
    colour table) and ``Clim``, ``Tcoords``.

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

    def __init__(self):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=1, inputType="vtkPolyData",
                                        nOutputPorts=0)
        self._values = dict(self._options)

    def _kwargs(self):
        options = dict(self._values)
        path = options.pop("file_name")
        if path is None:
            raise ValueError("no file name: call SetFileName(path) first")
        return {"path": path, **options}

    def RequestData(self, request, inInfo, outInfo):
        mesh = vtkPolyData.GetData(inInfo[0])
        try:
            ops.save(mesh, progress=lambda fraction, stage: self.UpdateProgress(fraction),
                     **self._kwargs())
        except (ValueError, TypeError) as error:
            self._report_error(error)
            return 0
        return 1

    def Write(self):
        """Write the file (the input's pipeline is updated first); 1 on success."""
        self.Modified()
        return int(bool(self.Update()))
