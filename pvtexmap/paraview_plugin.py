"""ParaView plugin: the pvtexmap filters in ParaView's "pvtexmap" menu.

Imported only by ParaView. With pvtexmap importable in ParaView's Python (see
the README, "In ParaView and under MPI"), in pvpython or pvbatch (run with
``mpiexec -n N pvbatch --symmetric``, every rank runs the script)::

    from paraview.simple import *
    import pvtexmap.paraview_plugin as plugin
    LoadPlugin(plugin.__file__, remote=False, ns=globals())
    mapped = pvtexmapTextureMapToSphere(Input=GhostCellsGenerator(Input=Sphere()))

In the GUI, start ParaView with this file as its startup script, ``paraview
--script=.../pvtexmap/paraview_plugin.py``: it loads itself. Every
filter of :mod:`pvtexmap.filters` is there, named ``pvtexmap`` + its class
name, its options as properties documented as the filter's (the writer is a
writer: File > Save Data, every format of ``pvtexmap.save``; the bakes output
images; a second mesh is a second input). An option that is None for "from
the mesh" (a centre, a size, a point of the plane, a colour range, a ray
length) shows as its value and an ``Automatic...`` checkbox, and one that is
None for "the active array" or "no image" is an empty text. Textures are
image files; cameras (``TextureMapToCamera``, ``BakeViews``) are camera files
(JSON, or YAML where PyYAML is installed), since a property cannot hold a
``vtkCamera`` or OpenCV's matrices; a colour table is RGB rows in [0, 1]
(none: no colour map); the atlas's ``Options`` are text, ``padding=2
max_cost=4``, read when the filter runs. A bake's ``Padding`` is text too: a
number of rings, or ``fill``.

ParaView 5.11's plugin loader imports ``inspect.getargspec``, which Python
3.11 removed, so that ParaView loads no Python plugin on Python 3.11, and the
loader fails before the plugin's own code could help. Importing this module
lends the loader a stand-in while its module is imported (and takes it back:
``inspect`` stays as it was), so import it before ``LoadPlugin`` on every rank;
the GUI's startup script above does both (in a GUI already running, run
``import pvtexmap.paraview_plugin`` in View > Python Shell, then load the file
with Tools > Manage Plugins > Load New). Where the loader does not need it,
the import changes nothing.
"""

import dataclasses
import importlib.util
import inspect
import json
import os
import sys
from collections import namedtuple
from dataclasses import replace
from xml.sax.saxutils import escape, quoteattr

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

from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase  # noqa: E402
from vtkmodules.vtkCommonCore import vtkStringArray  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkPolyData  # noqa: E402
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline  # noqa: E402

from pvtexmap import filters  # noqa: E402
from pvtexmap._version import __version__  # noqa: E402
from pvtexmap.atlas import parse_atlas_options  # noqa: E402
from pvtexmap.operations import OPERATIONS, REQUIRED  # noqa: E402
from pvtexmap.textured import FORMATS, read  # noqa: E402
from pvtexmap.texturedtypes import IMAGE_FIELDS  # noqa: E402

paraview_plugin_name = "pvtexmap"
paraview_plugin_version = __version__


def _chooser(extensions, description):
    """The domain of a file property, its file dialog showing ``extensions``."""
    return (f'<FileListDomain name="files"/><Hints><FileChooser extensions="{extensions}" '
            f'file_description="{description}"/></Hints>')


# kind: (ParaView's property type, values per command, domain); a list (arrays, views, a
# colour table) repeats its command, once per entry
_KINDS = {
    "vector": ("Double", 3, ""), "direction": ("Double", 3, ""), "pair": ("Double", 2, ""),
    "bounds": ("Double", 6, ""),
    "number": ("Double", 1, ""), "count": ("Int", 1, ""), "size": ("Int", 2, ""),
    "padding": ("String", 1, ""),  # a number of rings, or "fill" (see _padding)
    "flag": ("Int", 1, '<BooleanDomain name="bool"/>'), "choice": ("String", 1, ""),
    "name": ("String", 1, ""), "array": ("String", 1, ""), "mapping": ("String", 1, ""),
    "image": ("String", 1, _chooser("png jpg jpeg tif tiff bmp pnm", "Images")),
    "camera": ("String", 1, _chooser("json yaml yml", "Camera files")),
    "path": ("String", 1, '<FileListDomain name="files"/>'),
    "arrays": ("String", 1, ""), "views": ("String", 2, ""), "cmap": ("Double", 3, ""),
}
_LISTS = {"arrays": lambda rows: [name for name, in rows], "views": lambda rows: rows,
          "cmap": lambda rows: np.array(rows, np.float64)}
# what an option that is None for "from the mesh" shows while its Automatic box is ticked,
# greyed out (it is used once the box is unticked)
_SHOWN = {"vector": (0.0, 0.0, 0.0), "direction": (0.0, 0.0, 1.0), "number": (1.0,),
          "count": (1,), "size": (1024, 1024), "pair": (0.0, 1.0),
          "bounds": (0.0, 1.0, 0.0, 1.0, 0.0, 1.0)}
_ENABLED_UNTICKED = ('<Hints><PropertyWidgetDecorator type="GenericDecorator" '
                     'mode="enabled_state" property="Automatic{}" value="0"/></Hints>')


def _defaults(option):
    """The option's default as a property holds it (None for a list: empty)."""
    default = option.default
    if option.kind in _LISTS:
        return None
    if option.kind == "size" and isinstance(default, int):
        return (default, default)
    if option.kind == "flag":
        return (int(default),)
    return default if isinstance(default, tuple) else (
        "" if default in (None, REQUIRED) else default,)


def _property(option, name, command, defaults, doc, hints="", **attributes):
    """``smproperty.xml`` of a property showing ``option`` (``defaults``: None for a list)."""
    xml_type, per_command, domain = _KINDS[option.kind]
    if defaults is None:
        attributes.update(repeat_command=1, number_of_elements_per_command=per_command,
                          number_of_elements=0, clean_command=f"Clear{option.camel}")
    else:
        attributes.update(number_of_elements=len(defaults),
                          default_values=" ".join(str(value) for value in defaults))
    if option.kind == "choice":
        domain = "".join(f"<String value={quoteattr(str(c))}/>" for c in option.choices)
        domain = f'<StringListDomain name="list">{domain}</StringListDomain>'
    attributes = " ".join(f"{key}={quoteattr(str(value))}"
                          for key, value in dict(name=name, command=command, **attributes).items())
    return smproperty.xml(f"<{xml_type}VectorProperty {attributes}>{domain}{hints}"
                          f"<Documentation>{escape(doc)}</Documentation></{xml_type}VectorProperty>")


def _show(self, option, setter, automatic=None, value=None):
    """An option that is None for "from the mesh": its box ticked, None; else its value."""
    shown = vars(self).setdefault("_shown", {})
    was_automatic, was_value = shown.get(option.name, (True, _SHOWN[option.kind]))
    automatic = was_automatic if automatic is None else bool(automatic)
    shown[option.name] = automatic, was_value if value is None else value
    setter(self, *((None,) if automatic else shown[option.name][1]))


def _add(self, option, setter, *row):
    """One more entry of a list (ParaView clears it and adds every entry at each change)."""
    rows = vars(self).setdefault("_rows", {}).setdefault(option.name, [])
    rows.append(row)
    setter(self, _LISTS[option.kind](rows))


def _clear(self, option, setter):
    vars(self).setdefault("_rows", {})[option.name] = []
    setter(self, None)


def _method(name, body, *args, xml=None):
    """``body(self, *args, *values)`` as the method ``name``, ParaView's property command."""
    def method(self, *values):
        body(self, *args, *values)

    method.__name__ = method.__qualname__ = name
    return method if xml is None else xml(method)


def _methods(base, option):
    """The methods (and their properties) that show ``option`` of the filter ``base``."""
    camel, doc, setter = option.camel, option.description, getattr(base, f"Set{option.camel}")
    if option.kind in _LISTS:
        return {f"Add{camel}": _method(f"Add{camel}", _add, option, setter, xml=_property(
                    option, camel, f"Add{camel}", None, doc)),
                f"Clear{camel}": _method(f"Clear{camel}", _clear, option, setter)}
    if option.default is None and option.kind in _SHOWN:
        box = replace(option, kind="flag")
        return {f"SetAutomatic{camel}": _method(
                    f"SetAutomatic{camel}", _show, option, setter, xml=_property(
                        box, f"Automatic{camel}", f"SetAutomatic{camel}", (1,),
                        f"Ticked: {option.none}.")),
                f"Set{camel}": _method(
                    f"Set{camel}", lambda self, *values: _show(self, option, setter, value=values),
                    xml=_property(option, camel, f"Set{camel}", _SHOWN[option.kind], doc,
                                  hints=_ENABLED_UNTICKED.format(camel)))}
    if option.kind == "padding":
        setter = _padding(setter)
    # a writer's FileName is set by File > Save Data, not in the panel
    hidden = {"panel_visibility": "never"} if option.kind == "path" else {}
    # the values as ParaView gives them: a checkbox's 1 or 0 (which the options take as
    # True or False), an empty text as None (no image, the active array)
    return {f"Set{camel}": _method(f"Set{camel}", setter, xml=_property(
        option, camel, f"Set{camel}", _defaults(option), doc, **hidden))}


def _padding(setter):
    """The setter of a "padding" option given ParaView's text: a whole number is the
    rings, any other text ("fill") goes to the operation as it is, to be judged there."""

    def set_padding(self, text):
        text = str(text).strip()
        setter(self, int(text) if text.isdigit() else text)

    return set_padding


def _input(name, port, doc, optional=False, volume=False):
    """An input port of vtkPolyData (``optional``: it may be left unconnected; ``volume``:
    it takes a vtkImageData too)."""

    def decorate(cls):
        if optional:
            cls = smhint.xml("<Optional/>")(cls)
        cls = smdomain.xml(f"<Documentation>{escape(doc)}</Documentation>")(cls)
        types = ["vtkPolyData", "vtkImageData"] if volume else ["vtkPolyData"]
        cls = smdomain.datatype(dataTypes=types, composite_data_supported=False)(cls)
        return smproperty.input(name=name, port_index=port)(cls)

    return decorate


def _mapping(self, option):
    """A "mapping" option's text (``padding=2 max_cost=4``) as keywords, parsed when the
    filter runs, so that a bad one is reported as the filter's error."""
    return parse_atlas_options((self._values[option.name] or "").split())


def _proxy(entry):
    """ParaView's face of the filter ``entry.vtk``: a property per option, and the inputs."""
    base = getattr(filters, entry.vtk)
    namespace = {"__module__": __name__, "__qualname__": entry.vtk, "_mapping": _mapping,
                 "__doc__": f"ParaView's face of :class:`pvtexmap.filters.{entry.vtk}`."}
    meshes = [option for option in entry.offered("paraview") if option.kind == "mesh"]
    for option in entry.offered("paraview"):
        if option.kind != "mesh":
            namespace.update(_methods(base, option))
    cls = _input("Input", 0, "The surface.")(type(entry.vtk, (base,), namespace))
    for port, option in enumerate(meshes, 1):
        cls = _input(option.camel, port, option.description, not option.required,
                     option.volume)(cls)
    names = {"name": f"pvtexmap{entry.vtk}", "label": f"pvtexmap {entry.label}",
             "support_reload": False}
    if entry.output == "file":
        return smproxy.writer(extensions=" ".join(s.lstrip(".") for s in FORMATS), **names,
                              file_description="Textured mesh (pvtexmap)")(cls)
    return smproxy.filter(**names)(smhint.xml('<ShowInMenu category="pvtexmap"/>')(cls))


globals().update((entry.vtk, _proxy(entry)) for entry in OPERATIONS)


def _described(material):
    """A material's fields as JSON text: its numbers and modes, and the names of the images
    it has (the images themselves stay in the file)."""
    fields = {field.name: getattr(material, field.name) for field in dataclasses.fields(material)
              if field.name not in IMAGE_FIELDS}
    fields["images"] = [field for field, _ in material.images()]
    return json.dumps(fields, default=list)


@smproxy.reader(name="pvtexmapTexturedMeshReader", label="pvtexmap Textured Mesh Reader",
                extensions=" ".join(s.lstrip(".") for s in FORMATS),
                file_description="Textured mesh (pvtexmap)")
class TexturedMeshReader(VTKPythonAlgorithmBase):
    """A textured file (every format of ``pvtexmap.read``) as one vtkPolyData.

    Its points carry the file's texture coordinates, normals and tangents; its
    cells the ``"Material Ids"`` (when the file has several materials); its
    field data ``"Material Names"`` and ``"Materials"`` (each material's fields
    as JSON, with the names of the images it has; the images stay in the
    file: load the base-colour image as the view's texture). The file is read
    on rank 0; the other ranks get an empty piece.
    """

    def __init__(self):
        super().__init__(nInputPorts=0, nOutputPorts=1, outputType="vtkPolyData")
        self._path = None

    @smproperty.stringvector(name="FileName", panel_visibility="never")
    @smdomain.filelist()
    @smhint.filechooser(extensions=" ".join(s.lstrip(".") for s in FORMATS),
                        file_description="Textured mesh (pvtexmap)")
    def SetFileName(self, path):
        if path != self._path:
            self._path = path
            self.Modified()

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        output = vtkPolyData.GetData(info)
        if info.Get(vtkStreamingDemandDrivenPipeline.UPDATE_PIECE_NUMBER()) > 0:
            return 1
        result = read(self._path)
        output.ShallowCopy(result.mesh)
        for name, values in (("Material Names", [m.name for m in result.materials]),
                             ("Materials", [_described(m) for m in result.materials])):
            array = vtkStringArray()
            array.SetName(name)
            for value in values:
                array.InsertNextValue(value)
            output.GetFieldData().AddArray(array)
        return 1


if __name__ == "__main__":
    # paraview --script=this file: the GUI's one step, this file loaded as its plugin (the
    # stand-in above already lent, as the loader needs it first)
    from paraview.simple import LoadPlugin

    LoadPlugin(os.path.abspath(__file__), remote=False, ns=globals())
