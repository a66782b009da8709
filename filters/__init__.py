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

import warnings

import numpy as np
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkCommand, vtkOutputWindow
from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkImageData, vtkPolyData
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm, vtkStreamingDemandDrivenPipeline

from .. import ops
from .._checks import as_size
from ..bake import BakeWarning
from ..imagedata import image_data
from ..names import BAKE_MASK, NORMAL_MAP, TCOORDS, TEXTURE, TEXTURE_COLORS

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


class TextureMapToCamera(PolyDataFilter):
    """Texture coordinates from a calibrated camera (see ``mesh.texmap.project``).

    Options: ``Camera`` (a ``vtkCamera``, such as a renderer's active camera;
    OpenCV's ``(K, R, t[, distortion])`` or a dict of them; a JSON/YAML camera
    file), ``ImageSize`` (``(W, H)`` of the photo), ``Name``, ``Occlusion``.
    The output also has the point array ``"Visible"``. Call ``Modified()``
    after moving the camera: the filter does not watch it.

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


# ---------------------------------------------------------------------------
# Bakes: PolyData in (the mesh, and a high mesh or source on port 1), vtkImageData
# out, the image's texels placed in texture space (see pvtexmap.imagedata.image_data)
# ---------------------------------------------------------------------------


class _BakeFilter(VTKPythonAlgorithmBase):
    """Base of the bake filters: one or two PolyData inputs, one vtkImageData output.

    Subclasses write their setters out and implement ``_bake(mesh, other)``,
    which returns the output image. ``BakeWarning``s of the bake become VTK
    warnings (a ``WarningEvent``), errors VTK errors, as in the other filters.
    """

    _second_optional = False
    _input_ports = 2  # the mesh, and the high mesh or source

    def __init__(self):
        super().__init__(nInputPorts=self._input_ports, inputType="vtkPolyData",
                         nOutputPorts=1, outputType="vtkImageData")
        self._values = {"size": 1024, "padding": 4}

    def FillInputPortInformation(self, port, info):
        info.Set(vtkAlgorithm.INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData")
        if port == 1 and self._second_optional:
            info.Set(vtkAlgorithm.INPUT_IS_OPTIONAL(), 1)
        return 1

    def _set(self, key, value):
        if not _same(self._values.get(key), value):
            self._values[key] = value
            self.Modified()

    def SetInputData(self, data):
        """Use ``data`` (a vtkPolyData with texture coordinates) as the mesh to bake for."""
        self.SetInputDataObject(0, data)

    def GetOutput(self):
        """The output vtkImageData (after ``Update()``)."""
        return self.GetOutputDataObject(0)

    def SetSize(self, width, height=None):
        """Set the image size: ``SetSize(1024)`` or ``SetSize(2048, 1024)``."""
        self._set("size", width if height is None else (width, height))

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

    def _report(self, kind, message):
        message = f"{type(self).__name__}: {message}"
        output = vtkOutputWindow.GetInstance()
        if kind == "error":
            output.DisplayErrorText(message)
            self.InvokeEvent(vtkCommand.ErrorEvent, message)
        else:
            output.DisplayWarningText(message)
            self.InvokeEvent(vtkCommand.WarningEvent, message)

    def RequestInformation(self, request, inInfo, outInfo):
        try:
            width, height = as_size(self._values["size"])
        except (ValueError, TypeError) as error:
            self._report("error", error)
            return 0
        info = outInfo.GetInformationObject(0)
        info.Set(vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT(), 0, width - 1, 0, height - 1, 0, 0)
        info.Set(vtkDataObject.SPACING(), 1.0 / width, 1.0 / height, 1.0)
        info.Set(vtkDataObject.ORIGIN(), 0.5 / width, 0.5 / height, 0.0)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        mesh = vtkPolyData.GetData(inInfo[0])
        connected = len(inInfo) > 1 and inInfo[1].GetNumberOfInformationObjects() > 0
        other = vtkPolyData.GetData(inInfo[1]) if connected else None
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", BakeWarning)
                result = self._bake(mesh, other)
        except (ValueError, TypeError) as error:
            self._report("error", error)
            return 0
        for warning in caught:
            self._report("warning", warning.message)
        vtkImageData.GetData(outInfo).ShallowCopy(result)
        return 1

    def _progress(self, fraction, stage):
        self.UpdateProgress(fraction)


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

    def __init__(self):
        super().__init__()
        self._values.update(dtype="uint8", space="tangent", max_distance=None,
                            convention="opengl")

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
        image, mask = self._operation(mesh, high=high, progress=self._progress,
                                          **self._values)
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

    def __init__(self):
        super().__init__()
        self._values.update(arrays=None, max_distance=None, cmap=None, clim=None)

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
        """Set a colour map (a matplotlib name, or None for the values themselves)."""
        self._set("cmap", cmap)

    def GetCmap(self):
        """Get the colour map."""
        return self._values["cmap"]

    def SetClim(self, low, high):
        """Set the values at the ends of the colour map."""
        self._set("clim", (low, high))

    def GetClim(self):
        """Get the colour range (None: the array's range)."""
        return self._values["clim"]

    def _bake(self, mesh, source):
        images, mask = self._operation(mesh, source=source, progress=self._progress, **self._values)
        (first, pixels), *others = images.items()
        return image_data(pixels, name=first, arrays=[*others, (BAKE_MASK, mask)])


class BakeViews(_BakeFilter):
    """Photos from calibrated cameras baked into a texture (see ``mesh.texmap.bake_views``).

    Port 0: the mesh with texture coordinates. The output vtkImageData's
    scalars ``"Texture"`` hold the texture, ``"Bake Mask"`` the mask. Options:
    ``Views`` (a list of ``(image, camera)`` pairs, cameras as
    ``TextureMapToCamera`` takes them), ``Size``, ``Padding``, ``Blend``
    ("angle" or "best"), ``Occlusion``.
    """

    _operation = staticmethod(ops.bake_views)
    _input_ports = 1

    def __init__(self):
        super().__init__()
        self._values.update(size=2048, views=None, blend="angle", occlusion=True)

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

    def SetOcclusion(self, occlusion):
        """Set whether the mesh can hide parts of itself from a camera."""
        self._set("occlusion", bool(occlusion))

    def GetOcclusion(self):
        """Get whether occlusion is tested."""
        return self._values["occlusion"]

    def OcclusionOn(self):
        """Test occlusion (the default)."""
        self.SetOcclusion(True)

    def OcclusionOff(self):
        """Do not test occlusion."""
        self.SetOcclusion(False)

    def _bake(self, mesh, _):
        if self._values["views"] is None:
            raise ValueError("BakeViews has no views; call SetViews([(image, camera), ...]) "
                             "first")
        image, mask = self._operation(mesh, progress=self._progress, **self._values)
        return image_data(image, name=TEXTURE, arrays=[(BAKE_MASK, mask)])


class TransferTexture(_BakeFilter):
    """A texture carried over to another UV layout of the same surface (see
    ``mesh.texmap.transfer_texture``).

    Port 0: the mesh with the new texture coordinates; port 1: the source mesh
    the texture belongs to (``SetSourceData``/``SetSourceConnection``). The
    output vtkImageData's scalars ``"Texture"`` hold the new image. Options:
    ``Texture`` (an image file path, numpy array, ``pyvista.Texture`` or
    ``vtkImageData``), ``Size``, ``Padding``, ``Method``, ``Wrap``.
    """

    _operation = staticmethod(ops.transfer_texture)

    def __init__(self):
        super().__init__()
        self._values.update(texture=None, method="bilinear", wrap="repeat")

    def SetSourceData(self, data):
        """Use ``data`` (a vtkPolyData with texture coordinates) as the texture's mesh."""
        self.SetInputDataObject(1, data)

    def SetSourceConnection(self, port):
        """Take the texture's mesh from an algorithm's output port."""
        self.SetInputConnection(1, port)

    def SetTexture(self, texture):
        """Set the source's texture (call ``Modified()`` after changing an image in place)."""
        self._set("texture", texture)

    def GetTexture(self):
        """Get the source's texture."""
        return self._values["texture"]

    def SetMethod(self, method):
        """Set the texture filter: "bilinear", "nearest" or "bicubic"."""
        self._set("method", method)

    def GetMethod(self):
        """Get the texture filter."""
        return self._values["method"]

    def SetWrap(self, wrap):
        """Set what lies outside [0, 1]: "repeat", "clamp" or "mirror"."""
        self._set("wrap", wrap)

    def GetWrap(self):
        """Get the wrap mode."""
        return self._values["wrap"]

    def _bake(self, mesh, source):
        if self._values["texture"] is None:
            raise ValueError("TransferTexture has no texture; call SetTexture first")
        image, mask = self._operation(mesh, source=source, progress=self._progress,
                                           **self._values)
        return image_data(image, name=TEXTURE, arrays=[(BAKE_MASK, mask)])
