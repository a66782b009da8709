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
name, its options as properties; an option that is None for "from the mesh"
(a centre, a size, the fitted plane) shows as its value and an
``Automatic...`` checkbox. Textures are image files.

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
from pvtexmap.names import CONVENTIONS, CUBE_LAYOUTS, METHODS, WRAPS  # noqa: E402

paraview_plugin_name = "pvtexmap"
paraview_plugin_version = __version__

_BOOLEAN = smdomain.xml('<BooleanDomain name="bool"/>')


def _choices(values):
    """A drop-down of ``values`` (pvtexmap.names' tuples) for a string property."""
    strings = "".join(f'<String value="{value}"/>' for value in values)
    return smdomain.xml(f'<StringListDomain name="list">{strings}</StringListDomain>')


def _image_file(func):
    """A file property for an image (the textures and normal maps)."""
    func = smhint.filechooser(extensions="png jpg jpeg tif tiff bmp pnm",
                              file_description="Images")(func)
    return smproperty.stringvector(name="Texture", default_values="")(smdomain.filelist()(func))


def _filter(label):
    """A ParaView filter of one vtkPolyData, in the "pvtexmap" menu."""

    def decorate(cls):
        cls = smdomain.datatype(dataTypes=["vtkPolyData"], composite_data_supported=False)(cls)
        cls = smproperty.input(name="Input", port_index=0)(cls)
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


@_filter("Texture Map To Plane")
class TextureMapToPlane(_Automatic, filters.TextureMapToPlane):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToPlane`."""

    @smproperty.intvector(name="AutomaticPlane", default_values=1)
    @_BOOLEAN
    def SetAutomaticPlane(self, automatic):
        for option in ("origin", "point_u", "point_v"):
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


@_filter("Texture Map To Sphere")
class TextureMapToSphere(_Automatic, filters.TextureMapToSphere):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToSphere`."""

    @smproperty.intvector(name="AutomaticCenter", default_values=1)
    @_BOOLEAN
    def SetAutomaticCenter(self, automatic):
        self._show("center", automatic=automatic)

    @smproperty.doublevector(name="Center", default_values=(0.0, 0.0, 0.0))
    def SetCenter(self, x, y, z):
        self._show("center", value=(x, y, z))

    @smproperty.doublevector(name="Up",
                             default_values=filters.TextureMapToSphere._options["up"])
    def SetUp(self, x, y, z):
        super().SetUp(x, y, z)

    @smproperty.intvector(name="SplitSeams", default_values=1)
    @_BOOLEAN
    def SetSplitSeams(self, split):
        super().SetSplitSeams(split)


@_filter("Texture Map To Cylinder")
class TextureMapToCylinder(_Automatic, filters.TextureMapToCylinder):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToCylinder`."""

    @smproperty.intvector(name="AutomaticCenter", default_values=1)
    @_BOOLEAN
    def SetAutomaticCenter(self, automatic):
        self._show("center", automatic=automatic)

    @smproperty.doublevector(name="Center", default_values=(0.0, 0.0, 0.0))
    def SetCenter(self, x, y, z):
        self._show("center", value=(x, y, z))

    @smproperty.doublevector(name="Axis",
                             default_values=filters.TextureMapToCylinder._options["axis"])
    def SetAxis(self, x, y, z):
        super().SetAxis(x, y, z)

    @smproperty.intvector(name="SplitSeams", default_values=1)
    @_BOOLEAN
    def SetSplitSeams(self, split):
        super().SetSplitSeams(split)


@_filter("Texture Map To Cube")
class TextureMapToCube(_Automatic, filters.TextureMapToCube):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToCube`."""

    @smproperty.stringvector(name="Layout",
                             default_values=filters.TextureMapToCube._options["layout"])
    @_choices(CUBE_LAYOUTS)
    def SetLayout(self, layout):
        super().SetLayout(layout)

    @smproperty.intvector(name="AutomaticCenter", default_values=1)
    @_BOOLEAN
    def SetAutomaticCenter(self, automatic):
        self._show("center", automatic=automatic)

    @smproperty.doublevector(name="Center", default_values=(0.0, 0.0, 0.0))
    def SetCenter(self, x, y, z):
        self._show("center", value=(x, y, z))

    @smproperty.intvector(name="AutomaticSize", default_values=1)
    @_BOOLEAN
    def SetAutomaticSize(self, automatic):
        self._show("size", automatic=automatic)

    @smproperty.doublevector(name="Size", default_values=1.0)
    def SetSize(self, size):
        self._show("size", value=size)


@_filter("Texture Map To Atlas")
class TextureMapToAtlas(filters.TextureMapToAtlas):
    """ParaView's face of :class:`pvtexmap.filters.TextureMapToAtlas`.

    ``Options`` holds the xatlas options as the command line's ``-o`` takes
    them: ``padding=2 max_cost=4``.
    """

    @smproperty.stringvector(name="Options", default_values="")
    def SetOptions(self, text):
        super().SetOptions(text)

    def _kwargs(self):  # read when the filter runs, so a bad one is reported then
        return parse_atlas_options((self.GetOptions() or "").split())


@_filter("Compute Tangents")
class ComputeTangents(filters.ComputeTangents):
    """ParaView's face of :class:`pvtexmap.filters.ComputeTangents`."""

    @smproperty.intvector(name="Split", default_values=1)
    @_BOOLEAN
    def SetSplit(self, split):
        super().SetSplit(split)


@_filter("Sample Texture")
class SampleTexture(filters.SampleTexture):
    """ParaView's face of :class:`pvtexmap.filters.SampleTexture`."""

    @_image_file
    def SetTexture(self, path):
        super().SetTexture(path or None)

    @smproperty.stringvector(name="Method",
                             default_values=filters.SampleTexture._options["method"])
    @_choices(METHODS)
    def SetMethod(self, method):
        super().SetMethod(method)

    @smproperty.stringvector(name="Wrap",
                             default_values=filters.SampleTexture._options["wrap"])
    @_choices(WRAPS)
    def SetWrap(self, wrap):
        super().SetWrap(wrap)

    @smproperty.stringvector(name="ArrayName",
                             default_values=filters.SampleTexture._options["name"])
    def SetName(self, name):
        super().SetName(name)


@_filter("Apply Normal Map")
class ApplyNormalMap(filters.ApplyNormalMap):
    """ParaView's face of :class:`pvtexmap.filters.ApplyNormalMap`."""

    @_image_file
    def SetTexture(self, path):
        super().SetTexture(path or None)

    @smproperty.doublevector(name="Strength",
                             default_values=filters.ApplyNormalMap._options["strength"])
    def SetStrength(self, strength):
        super().SetStrength(strength)

    @smproperty.stringvector(name="Convention",
                             default_values=filters.ApplyNormalMap._options["convention"])
    @_choices(CONVENTIONS)
    def SetConvention(self, convention):
        super().SetConvention(convention)

    @smproperty.stringvector(name="Method",
                             default_values=filters.SampleTexture._options["method"])
    @_choices(METHODS)
    def SetMethod(self, method):
        super().SetMethod(method)

    @smproperty.stringvector(name="Wrap",
                             default_values=filters.SampleTexture._options["wrap"])
    @_choices(WRAPS)
    def SetWrap(self, wrap):
        super().SetWrap(wrap)
