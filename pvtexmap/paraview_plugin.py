"""ParaView plugin: the pvtexmap filters in ParaView's "pvtexmap" menu.

Imported only by ParaView. With pvtexmap importable in ParaView's Python (see
the README, "In ParaView and under MPI"), in pvpython or pvbatch (run with
``mpiexec -n N pvbatch --symmetric``, every rank runs the script)::

    from paraview.simple import *
    import pvtexmap.paraview_plugin as plugin
    LoadPlugin(plugin.__file__, remote=False, ns=globals())
    mapped = pvtexmapTextureMapToSphere(Input=GhostCellsGenerator(Input=Sphere()))

In the GUI, load this file with Tools > Manage Plugins > Load New. Every
filter of :mod:`pvtexmap.filters` is there, named ``pvtexmap`` + its class
name, its options as properties (the writer is a writer: File > Save Data,
``.glb``, ``.gltf``, ``.obj``; the bakes output images); an option that is
None for "from the mesh" (a centre, a size, the fitted plane, a colour range,
a ray length) shows as its value and an ``Automatic...`` checkbox, and one
that is None for "the active array" is an empty name. Textures are image
files; cameras (``TextureMapToCamera``, ``BakeViews``) are camera files
(JSON, or YAML where PyYAML is installed), since a property cannot hold a
``vtkCamera`` or OpenCV's matrices.

ParaView 5.11's plugin loader imports ``inspect.getargspec``, which Python
3.11 removed, so that ParaView loads no Python plugin on Python 3.11, and the
loader fails before the plugin's own code could help. Importing this module
lends the loader a stand-in while its module is imported (and takes it back:
``inspect`` stays as it was), so import it before ``LoadPlugin`` on every rank;
in the GUI, run ``import pvtexmap.paraview_plugin`` in View > Python Shell
first. Where the loader does not need it, the import changes nothing.
"""

import importlib.util
import inspect
import os
import sys
from collections import namedtuple

import numpy as np


def _lend_getargspec():
    """Let ParaView 5.11's decorator module import on Python 3.11 (see the module docstring)."""
    if hasattr(inspect, "getargspec") or "paraview.detail.pythonalgorithm" in sys.modules:
        return
    spec = namedtuple("ArgSpec", "args varargs keywords defaults")

    def getargspec(func):
        full = inspect.getfullargspec(func)
        return spec(full.args, full.varargs, full.varkw, full.defaults)

    inspect.getargspec = getargspec
    try:
        import paraview.detail.pythonalgorithm  # noqa: F401  (binds the stand-in)
    finally:
        del inspect.getargspec


_lend_getargspec()

from paraview.util.vtkAlgorithm import smdomain, smhint, smproperty, smproxy  # noqa: E402

if importlib.util.find_spec("pvtexmap") is None:
    # loaded from the folder pip installed into (pip install --target DIR): DIR holds
    # pvtexmap; last on the path, so ParaView's own VTK and numpy come first
    sys.path.append(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from pvtexmap import __version__, filters  # noqa: E402
from pvtexmap.atlas import parse_atlas_options  # noqa: E402
from pvtexmap.names import (  # noqa: E402
    BAKE_DTYPES,
    BLENDS,
    CONVENTIONS,
    CUBE_LAYOUTS,
    FLATTEN_METHODS,
    METHODS,
    SPACES,
    WRAPS,
)

paraview_plugin_name = "pvtexmap"
paraview_plugin_version = __version__

_BOOLEAN = smdomain.xml('<BooleanDomain name="bool"/>')


def _choices(values):
    """A drop-down of ``values`` (pvtexmap.names' tuples) for a string property."""
    strings = "".join(f'<String value="{value}"/>' for value in values)
    return smdomain.xml(f'<StringListDomain name="list">{strings}</StringListDomain>')


def _image_file(name):
    """A file property for an image (the textures and normal maps); "": none."""

    def decorate(func):
        func = smhint.filechooser(extensions="png jpg jpeg tif tiff bmp pnm",
                                  file_description="Images")(func)
        return smproperty.stringvector(name=name, default_values="")(smdomain.filelist()(func))

    return decorate


def _array_name(name, default=""):
    """A string property naming a point array ("" for None, where None is allowed)."""
    return smproperty.stringvector(name=name, default_values=default)


def _polydata_input(name="Input", port=0, optional=False):
    """An input port of vtkPolyData (``optional``: it may be left unconnected)."""

    def decorate(cls):
        if optional:
            cls = smhint.xml("<Optional/>")(cls)
        cls = smdomain.datatype(dataTypes=["vtkPolyData"], composite_data_supported=False)(cls)
        return smproperty.input(name=name, port_index=port)(cls)

    return decorate


_one_polydata = _polydata_input()


def _filter(label, second=None, optional=False):
    """A ParaView filter of a vtkPolyData, in the "pvtexmap" menu.

    ``second`` names the input on port 1 of the filters that take two meshes
    (the bakes' high mesh or source).
    """

    def decorate(cls):
        cls = _one_polydata(cls)
        if second is not None:
            cls = _polydata_input(second, 1, optional)(cls)
        cls = smhint.xml('<ShowInMenu category="pvtexmap"/>')(cls)
        return smproxy.filter(name=f"pvtexmap{cls.__name__}", label=f"pvtexmap {label}",
                              support_reload=False)(cls)

    return decorate


class _Automatic:
    """Options that are None for "from the mesh", as ParaView shows them.

    A property is never None, so such an option is a value and an
    ``Automatic...`` checkbox: the filter gets None while the box is ticked,
    else the value shown.
    """

    def _show(self, option, *, automatic=None, value=None):
        shown = vars(self).setdefault("_shown", {})
        was_automatic, was_value = shown.get(option, (True, None))
        automatic = was_automatic if automatic is None else bool(automatic)
        value = was_value if value is None else value
        shown[option] = (automatic, value)
        self._set(option, None if automatic else value)


def _setter(name, option, *decorators, convert=None):
    """A one-value ``Set`` method for ``option``, described to ParaView by ``decorators``.

    ParaView takes a proxy's properties from its class's own methods, not from
    its bases', so each class that shows an option needs the method in its
    own body: this makes them all, one way.
    """

    def setter(self, value):
        self._set(option, value if convert is None else convert(value))

    setter.__name__ = setter.__qualname__ = name  # ParaView's property command
    for decorate in reversed(decorators):
        setter = decorate(setter)
    return setter


def _or_none(text):
    """An empty text property as None (the active array, no image)."""
    return text or None


def _name(cls, label="Name"):
    """The ``Name`` property: the array the filter writes."""
    return _setter("SetName", "name", _array_name(label, cls._options["name"]))


def _tcoords():
    """The ``Tcoords`` property: the texture-coordinate set read; empty: the active one."""
    return _setter("SetTcoords", "tcoords", _array_name("Tcoords"), convert=_or_none)


def _image(label, option):
    """An image-file property (``Texture``, ``NormalMap``); empty: none."""
    return _setter(f"Set{label}", option, _image_file(label), convert=_or_none)


def _flag(cls, label, option):
    """A checkbox property for the boolean ``option``."""
    return _setter(f"Set{label}", option, smproperty.intvector(
        name=label, default_values=int(cls._options[option])), _BOOLEAN)


def _number(cls, label, option, kind=None):
    """A property for the number ``option`` (a double, or ``smproperty.intvector``)."""
    kind = kind or smproperty.doublevector
    return _setter(f"Set{label}", option,
                   kind(name=label, default_values=cls._options[option]))


def _choice(cls, label, option, values):
    """A drop-down property for ``option``, one of ``values``."""
    return _setter(f"Set{label}", option, smproperty.stringvector(
        name=label, default_values=cls._options[option]), _choices(values))


def _seam(cls):
    return _number(cls, "Seam", "seam")


def _direction(cls, label):
    """A three-number property for the direction ``label`` (``Up``, ``Axis``): the
    filter's own ``Set`` method, shown to ParaView."""
    base = getattr(cls, f"Set{label}")

    def setter(self, x, y, z):
        base(self, x, y, z)

    setter.__name__ = setter.__qualname__ = f"Set{label}"  # ParaView's property command
    return smproperty.doublevector(name=label,
                                   default_values=cls._options[label.lower()])(setter)


def _split_seams(cls):
    return _flag(cls, "SplitSeams", "split_seams")


def _lookup(cls):
    """The ``Method`` and ``Wrap`` properties of the filters that sample an image."""
    return _choice(cls, "Method", "method", METHODS), _choice(cls, "Wrap", "wrap", WRAPS)


def _automatic_center():
    """The ``AutomaticCenter`` and ``Center`` properties of the mappings around a centre."""

    @smproperty.intvector(name="AutomaticCenter", default_values=1)
    @_BOOLEAN
    def SetAutomaticCenter(self, automatic):
        self._show("center", automatic=automatic)

    @smproperty.doublevector(name="Center", default_values=(0.0, 0.0, 0.0))
    def SetCenter(self, x, y, z):
        self._show("center", value=(x, y, z))

    return SetAutomaticCenter, SetCenter


def _automatic_clim():
    """The ``AutomaticClim`` and ``Clim`` properties: the colour table's scalar range."""

    @smproperty.intvector(name="AutomaticClim", default_values=1)
    @_BOOLEAN
    def SetAutomaticClim(self, automatic):
        self._show("clim", automatic=automatic)

    @smproperty.doublevector(name="Clim", default_values=(0.0, 1.0))
    def SetClim(self, low, high):
        self._show("clim", value=(low, high))

    return SetAutomaticClim, SetClim


def _cmap_table(keep):
    """The ``Cmap`` property: a colour table, RGB in [0, 1], one row at a time.

    ParaView clears it and adds the rows again at every change; ``keep(self,
    table)`` stores the table so far ((K, 3) float64, or None once cleared).
    """

    @smproperty.doublevector(name="Cmap", command="AddCmapColor", clean_command="ClearCmap",
                             repeat_command=1, number_of_elements_per_command=3,
                             number_of_elements=6, default_values=(0, 0, 0, 1, 1, 1))
    def AddCmapColor(self, red, green, blue):
        table = vars(self).setdefault("_table", [])
        table.append((red, green, blue))
        keep(self, np.array(table, np.float64))

    def ClearCmap(self):
        self._table = []
        keep(self, None)

    return AddCmapColor, ClearCmap


def _automatic_max_distance():
    """The ``AutomaticMaxDistance`` and ``MaxDistance`` properties of the bakes' searches."""

    @smproperty.intvector(name="AutomaticMaxDistance", default_values=1)
    @_BOOLEAN
    def SetAutomaticMaxDistance(self, automatic):
        self._show("max_distance", automatic=automatic)

    @smproperty.doublevector(name="MaxDistance", default_values=1.0)
    def SetMaxDistance(self, distance):
        self._show("max_distance", value=distance)

    return SetAutomaticMaxDistance, SetMaxDistance


def _bake_image(cls):
    """The ``Size`` (width and height in texels), ``Padding`` and ``CheckMemory``
    properties of a bake."""
    size = cls._options["size"]
    width, height = (size, size) if isinstance(size, int) else size

    @smproperty.intvector(name="Size", default_values=(width, height))
    def SetSize(self, width, height):
        self._set("size", (width, height))

    return (SetSize, _number(cls, "Padding", "padding", smproperty.intvector),
            _flag(cls, "CheckMemory", "check_memory"))


def _string_list(label, add, clear, per_entry=1):
    """A property holding a list of texts, ``per_entry`` at a time (none by default)."""
    return smproperty.xml(
        f'<StringVectorProperty name="{label}" command="{add}" clean_command="{clear}" '
        f'repeat_command="1" number_of_elements_per_command="{per_entry}" '
        'number_of_elements="0"/>')


@_filter("Texture Map To Plane")
class TextureMapToPlane(_Automatic, filters.TextureMapToPlane):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToPlane`."""

    @smproperty.intvector(name="AutomaticPlane", default_values=1)
    @_BOOLEAN
    def SetAutomaticPlane(self, automatic):
        for option in self._plane:
            self._show(option, automatic=automatic)

    @smproperty.doublevector(name="Origin", default_values=(0.0, 0.0, 0.0))
    def SetOrigin(self, x, y, z):
        self._show("origin", value=(x, y, z))

    @smproperty.doublevector(name="PointU", default_values=(1.0, 0.0, 0.0))
    def SetPointU(self, x, y, z):
        self._show("point_u", value=(x, y, z))

    @smproperty.doublevector(name="PointV", default_values=(0.0, 1.0, 0.0))
    def SetPointV(self, x, y, z):
        self._show("point_v", value=(x, y, z))

    SetName = _name(filters.TextureMapToPlane)


@_filter("Texture Map To Sphere")
class TextureMapToSphere(_Automatic, filters.TextureMapToSphere):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToSphere`."""

    SetAutomaticCenter, SetCenter = _automatic_center()

    SetUp = _direction(filters.TextureMapToSphere, "Up")
    SetSeam = _seam(filters.TextureMapToSphere)
    SetSplitSeams = _split_seams(filters.TextureMapToSphere)
    SetName = _name(filters.TextureMapToSphere)


@_filter("Texture Map To Cylinder")
class TextureMapToCylinder(_Automatic, filters.TextureMapToCylinder):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToCylinder`."""

    SetAutomaticCenter, SetCenter = _automatic_center()

    SetAxis = _direction(filters.TextureMapToCylinder, "Axis")
    SetSeam = _seam(filters.TextureMapToCylinder)
    SetSplitSeams = _split_seams(filters.TextureMapToCylinder)
    SetName = _name(filters.TextureMapToCylinder)


@_filter("Texture Map To Cube")
class TextureMapToCube(_Automatic, filters.TextureMapToCube):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToCube`."""

    SetLayout = _choice(filters.TextureMapToCube, "Layout", "layout", CUBE_LAYOUTS)
    SetAutomaticCenter, SetCenter = _automatic_center()

    @smproperty.intvector(name="AutomaticSize", default_values=1)
    @_BOOLEAN
    def SetAutomaticSize(self, automatic):
        self._show("size", automatic=automatic)

    @smproperty.doublevector(name="Size", default_values=1.0)
    def SetSize(self, size):
        self._show("size", value=size)

    SetName = _name(filters.TextureMapToCube)


@_filter("Texture Map To Atlas")
class TextureMapToAtlas(filters.TextureMapToAtlas):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToAtlas`.

    ``Options`` holds the xatlas options as the command line's ``-o`` takes
    them: ``padding=2 max_cost=4``.
    """

    SetOptions = _setter("SetOptions", "options",
                         smproperty.stringvector(name="Options", default_values=""))
    SetRepair = _flag(filters.TextureMapToAtlas, "Repair", "repair")
    SetUnmirror = _flag(filters.TextureMapToAtlas, "Unmirror", "unmirror")
    SetName = _name(filters.TextureMapToAtlas)

    def _xatlas_options(self):  # read when the filter runs, so a bad one is reported then
        return parse_atlas_options((self.GetOptions() or "").split())


@_filter("Compute Tangents")
class ComputeTangents(filters.ComputeTangents):
    """ParaView's face of :class:`pvtexmap.filters.ComputeTangents`."""

    SetSplit = _flag(filters.ComputeTangents, "Split", "split")
    SetTcoords = _tcoords()


@_filter("Sample Texture")
class SampleTexture(filters.SampleTexture):
    """ParaView's face of :class:`pvtexmap.filters.SampleTexture`."""

    SetTexture = _image("Texture", "texture")
    SetTcoords = _tcoords()
    SetMethod, SetWrap = _lookup(filters.SampleTexture)
    SetName = _name(filters.SampleTexture, "ArrayName")


@_filter("Apply Normal Map")
class ApplyNormalMap(filters.ApplyNormalMap):
    """ParaView's face of :class:`pvtexmap.filters.ApplyNormalMap`."""

    SetTexture = _image("Texture", "texture")
    SetTcoords = _tcoords()
    SetStrength = _number(filters.ApplyNormalMap, "Strength", "strength")
    SetConvention = _choice(filters.ApplyNormalMap, "Convention", "convention", CONVENTIONS)
    SetMethod, SetWrap = _lookup(filters.ApplyNormalMap)


@_filter("Flatten")
class Flatten(filters.Flatten):
    """ParaView's face of :class:`pvtexmap.filters.Flatten` (needs PyMeshLab in ParaView's
    Python)."""

    SetMethod = _choice(filters.Flatten, "Method", "method", FLATTEN_METHODS)
    SetName = _name(filters.Flatten)


@_filter("Texture Quality")
class TextureQuality(_Automatic, filters.TextureQuality):
    """ParaView's face of :class:`pvtexmap.filters.TextureQuality`.

    ``TexelDensity`` off leaves the size out (no ``"Texel Density"``).
    """

    @smproperty.intvector(name="TexelDensity", default_values=0)
    @_BOOLEAN
    def SetTexelDensity(self, texel_density):
        self._show("size", automatic=not texel_density)

    @smproperty.intvector(name="Size", default_values=(1024, 1024))
    def SetSize(self, width, height):
        self._show("size", value=(width, height))

    SetTcoords = _tcoords()


@_filter("Decimate Textured")
class DecimateTextured(filters.DecimateTextured):
    """ParaView's face of :class:`pvtexmap.filters.DecimateTextured` (a textured mesh needs
    PyMeshLab in ParaView's Python; one without texture coordinates gets VTK's quadric
    decimation)."""

    SetTargetReduction = _number(filters.DecimateTextured, "TargetReduction", "target_reduction")
    SetQualityThreshold = _number(filters.DecimateTextured, "QualityThreshold",
                                  "quality_threshold")
    SetTextureWeight = _number(filters.DecimateTextured, "TextureWeight", "texture_weight")
    SetPreserveBoundary = _flag(filters.DecimateTextured, "PreserveBoundary", "preserve_boundary")
    SetBoundaryWeight = _number(filters.DecimateTextured, "BoundaryWeight", "boundary_weight")
    SetOptimalPlacement = _flag(filters.DecimateTextured, "OptimalPlacement", "optimal_placement")
    SetPreserveNormal = _flag(filters.DecimateTextured, "PreserveNormal", "preserve_normal")
    SetPlanarQuadric = _flag(filters.DecimateTextured, "PlanarQuadric", "planar_quadric")
    SetTcoords = _tcoords()


@_filter("Compute Normals")
class ComputeNormals(filters.ComputeNormals):
    """ParaView's face of :class:`pvtexmap.filters.ComputeNormals`."""


@_filter("Weld Points")
class WeldPoints(filters.WeldPoints):
    """ParaView's face of :class:`pvtexmap.filters.WeldPoints`."""


@smproxy.writer(name="pvtexmapTexturedMeshWriter", extensions="glb gltf obj",
                file_description="Textured mesh (pvtexmap)", support_reload=False)
@_one_polydata
class TexturedMeshWriter(_Automatic, filters.TexturedMeshWriter):
    """ParaView's face of :class:`pvtexmap.filters.TexturedMeshWriter` (File > Save Data).

    ``Cmap`` is the colour table for ``Scalars``, RGB in [0, 1] one row at a
    time. ``Materials`` (Python objects) are for Python only.
    """

    SetFileName = _setter("SetFileName", "file_name",
                          smproperty.stringvector(name="FileName", panel_visibility="never"),
                          smdomain.filelist())
    SetTexture = _image("Texture", "texture")
    SetNormalMap = _image("NormalMap", "normal_map")
    SetScalars = _setter("SetScalars", "scalars", _array_name("Scalars"), convert=_or_none)

    AddCmapColor, ClearCmap = _cmap_table(lambda self, table: self._set("cmap", table))
    SetAutomaticClim, SetClim = _automatic_clim()
    SetTcoords = _tcoords()


def _camera_file(name):
    """A file property for a camera file (JSON or YAML); "": none."""

    def decorate(func):
        func = smhint.filechooser(extensions="json yaml yml", file_description="Camera files")(
            func)
        return smproperty.stringvector(name=name, default_values="")(smdomain.filelist()(func))

    return decorate


@_filter("Texture Map To Camera")
class TextureMapToCamera(_Automatic, filters.TextureMapToCamera):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToCamera`.

    ``Camera`` is a camera file (:mod:`pvtexmap.camerafile`); ``ImageSize``
    is the photo's, automatic when the file says it.
    """

    SetCamera = _setter("SetCamera", "camera", _camera_file("Camera"), convert=_or_none)

    @smproperty.intvector(name="AutomaticImageSize", default_values=1)
    @_BOOLEAN
    def SetAutomaticImageSize(self, automatic):
        self._show("image_size", automatic=automatic)

    @smproperty.intvector(name="ImageSize", default_values=(1920, 1080))
    def SetImageSize(self, width, height):
        self._show("image_size", value=(width, height))

    SetOcclusion = _flag(filters.TextureMapToCamera, "Occlusion", "occlusion")
    SetName = _name(filters.TextureMapToCamera)


@_filter("Bake Normal Map", second="High")
class BakeNormalMap(_Automatic, filters.BakeNormalMap):
    """ParaView's face of :class:`pvtexmap.filters.BakeNormalMap`: ``Input`` the coarse mesh
    with texture coordinates, ``High`` the detailed one; the output is the image."""

    SetSize, SetPadding, SetCheckMemory = _bake_image(filters.BakeNormalMap)
    SetDtype = _choice(filters.BakeNormalMap, "Dtype", "dtype", BAKE_DTYPES)
    SetSpace = _choice(filters.BakeNormalMap, "Space", "space", SPACES)
    SetAutomaticMaxDistance, SetMaxDistance = _automatic_max_distance()
    SetConvention = _choice(filters.BakeNormalMap, "Convention", "convention", CONVENTIONS)


@_filter("Bake Arrays", second="Source", optional=True)
class BakeArrays(_Automatic, filters.BakeArrays):
    """ParaView's face of :class:`pvtexmap.filters.BakeArrays`: ``Input`` the mesh, ``Source``
    (optional) the mesh or points the values come from; the output is the image.

    ``Arrays`` lists the names to bake (none: the active scalars); ``Colorize``
    bakes a scalar to RGB through ``Cmap`` (RGB in [0, 1], one row at a time)
    over ``Clim``.
    """

    SetSize, SetPadding, SetCheckMemory = _bake_image(filters.BakeArrays)

    @_string_list("Arrays", "AddArray", "ClearArrays")
    def AddArray(self, name):
        self.SetArrays([*(self.GetArrays() or []), name])

    def ClearArrays(self):
        self.SetArrays(None)

    SetAutomaticMaxDistance, SetMaxDistance = _automatic_max_distance()

    @smproperty.intvector(name="Colorize", default_values=0)
    @_BOOLEAN
    def SetColorize(self, colorize):
        self._show("cmap", automatic=not colorize)

    AddCmapColor, ClearCmap = _cmap_table(lambda self, table: self._show("cmap", value=table))
    SetAutomaticClim, SetClim = _automatic_clim()


@_filter("Transfer Texture", second="Source")
class TransferTexture(filters.TransferTexture):
    """ParaView's face of :class:`pvtexmap.filters.TransferTexture`: ``Input`` the mesh with the
    new texture coordinates, ``Source`` the mesh ``Texture`` belongs to; the output is the
    image."""

    SetSize, SetPadding, SetCheckMemory = _bake_image(filters.TransferTexture)
    SetTexture = _image("Texture", "texture")
    SetMethod, SetWrap = _lookup(filters.TransferTexture)


@_filter("Bake Views")
class BakeViews(filters.BakeViews):
    """ParaView's face of :class:`pvtexmap.filters.BakeViews`; the output is the image.

    ``Views`` lists a photo (an image file) and its camera file for each view,
    one pair after the other.
    """

    SetSize, SetPadding, SetCheckMemory = _bake_image(filters.BakeViews)

    @_string_list("Views", "AddView", "ClearViews", per_entry=2)
    def AddView(self, image, camera):
        self.SetViews([*(self.GetViews() or []), (image, camera)])

    def ClearViews(self):
        self.SetViews(None)

    SetBlend = _choice(filters.BakeViews, "Blend", "blend", BLENDS)
    SetOcclusion = _flag(filters.BakeViews, "Occlusion", "occlusion")
