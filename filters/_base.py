"""What every pvtexmap filter is made of: its operation's entry in the table.

A filter class names its operation (``class ComputeTangents(Algorithm,
entry="tangents")``) and :class:`Algorithm` makes the rest from the entry
(:mod:`pvtexmap.operations`): the ``SetX``/``GetX`` methods (``XOn``/``XOff``
for a flag, ``SetXData``/``SetXConnection`` for a second mesh on input port 1),
their docs, the class docstring's options, the output (a ``vtkPolyData``, a
bake's ``vtkImageData``, none for a writer) and the MPI policy. Each topic
module writes out only the classes with something of their own to say or do
(an example, the camera it watches, the writer's ``Write``); :func:`made`
makes the others of its topic, so a new operation of the table is a filter
without a line here. The operation is looked up when the filter runs,
through the entry, and called with exactly the options its setters hold.
"""

from __future__ import annotations

import contextlib
import inspect
import threading
import types
import warnings

import numpy as np
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkCommand, vtkObject, vtkOutputWindow
from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkPolyData
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as _Pipeline
from vtkmodules.vtkParallelCore import vtkMultiProcessController

from .._checks import as_size
from ..imagedata import image_data
from ..meshdata import drop_ghost_cells, has_ghost_array
from ..names import VALUE_RANGE
from ..operations import by_topic, operation
from ..parallel import (Ranks, described, distributed, gathered, ghosts_upstream, take_part,
                        wants_ghost_level)
from ..series import TextureSeries

# what the reports of an operation may be: its own checks, and a missing optional extra
_REPORTED = (ValueError, TypeError, ImportError)
_OUTPUT_TYPES = {"mesh": "vtkPolyData", "image": "vtkImageData", "file": None}
# catch_warnings swaps the process's warning filters and printer, and filters running in
# threads (a pipeline per thread, or threads standing in for MPI processes, which wait
# for each other inside an operation) would restore them in each other's place: while
# any thread records, one printer sends each thread's warnings to its own list
_RECORDING = threading.Lock()
_RECORDERS = {}  # thread -> the list its operation's warnings go to
_SWAPPED = []  # the catch_warnings of the first thread recording, and the printer it saved


def _show(message, category, filename, lineno, file=None, line=None):
    caught = _RECORDERS.get(threading.get_ident())
    if caught is None:  # a thread that records nothing: printed as before
        return _SWAPPED[0][1](message, category, filename, lineno, file, line)
    caught.append(warnings.WarningMessage(message, category, filename, lineno, file, line))


@contextlib.contextmanager
def _recording(caught):
    """Every warning this thread raises inside, added to ``caught`` (as
    ``warnings.catch_warnings(record=True)`` records them)."""
    me = threading.get_ident()
    with _RECORDING:
        if not _RECORDERS:
            swapped = warnings.catch_warnings()
            swapped.__enter__()
            warnings.simplefilter("always")
            _SWAPPED.append((swapped, warnings.showwarning))
            warnings.showwarning = _show
        outer = _RECORDERS.get(me)
        _RECORDERS[me] = caught
    try:
        yield
    finally:
        with _RECORDING:
            if outer is None:
                del _RECORDERS[me]
            else:
                _RECORDERS[me] = outer
            if not _RECORDERS:
                _SWAPPED.pop()[0].__exit__(None, None, None)


def _value(first, *rest):
    """``SetX(1, 2, 3)``, ``SetX((1, 2, 3))``, ``SetX("z")``, ``SetX(256)``, ``SetX(None)``: the
    value meant."""
    if any(value is not None for value in rest):
        return (first, *rest)
    return tuple(first) if isinstance(first, (list, tuple)) else first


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


def _methods(option, port):
    """The methods of one option, by name; ``port``: a mesh option's input port."""
    camel, name = option.camel, option.name
    if option.kind == "mesh":
        def set_data(self, data):
            # an animated volume (a bake's source) is no data object: held beside the port
            held = vars(self).setdefault("_series", {})
            held[port] = data if isinstance(data, TextureSeries) else None
            self.SetInputDataObject(port, None if held[port] is not None else data)
            self.Modified()

        def set_connection(self, output_port):
            vars(self).setdefault("_series", {})[port] = None
            self.SetInputConnection(port, output_port)

        return {f"Set{camel}Data": set_data, f"Set{camel}Connection": set_connection}
    if option.kind in ("vector", "direction"):
        def setter(self, x, y=None, z=None):
            self._set(name, _value(x, y, z))
    elif option.kind in ("size", "pair"):
        def setter(self, first, second=None):
            self._set(name, _value(first, second))
    elif option.kind == "bounds":
        def setter(self, xmin, xmax=None, ymin=None, ymax=None, zmin=None, zmax=None):
            self._set(name, _value(xmin, xmax, ymin, ymax, zmin, zmax))
    else:
        def setter(self, value):
            self._set(name, value)

    def getter(self):
        return self._values[name]

    methods = {f"Set{camel}": setter, f"Get{camel}": getter}
    if option.kind == "flag":
        methods[f"{camel}On"] = lambda self: self._set(name, True)
        methods[f"{camel}Off"] = lambda self: self._set(name, False)
    return methods


def _docstring(cls, entry):
    """The class docstring: the entry's summary, the class's own text, the options."""
    text = (f"The filter of ``mesh.texmap.{entry.accessor}`` (:mod:`pvtexmap.filters` says how "
            f"options are set). {described(entry.parallel, entry.output)}")
    if entry.output == "image":  # the image(s), then the mask (see Algorithm._output)
        first, last = entry.products[0], entry.products[-1]
        images = (f"the ``{entry.option(first.name).camel}`` baked" if first.option else
                  f'``"{first.name}"``')
        text += (f' Output point arrays: {images} and ``"{last.name}"`` (row 0 at the bottom); '
                 f'where its pixels stand for a range of values (a map bake\'s 8 or 16 bits), '
                 f'field data ``"{VALUE_RANGE}"``: the values of the pixels 0 and full.')
    options = "\n".join(option.camel + option.numpydoc()[len(option.name):]
                        for option in entry.offered("vtk"))
    # the class's own text goes on the summary, its examples after the options
    own, _, examples = inspect.cleandoc(cls.__doc__ or "").partition("Examples\n--------\n")
    return "\n\n".join(part for part in (
        entry.summary, own.strip(), text,
        options and f"Parameters\n----------\n{options}",
        examples and f"Examples\n--------\n{examples}") if part)


def made(namespace):
    """The names of the filters of a topic module's operations (its ``__all__``), making
    in ``namespace`` (the module's globals) those it does not write out itself."""
    module = namespace["__name__"]
    topic = by_topic(module.rsplit(".", 1)[1])
    for entry in topic:
        if entry.vtk not in namespace:
            namespace[entry.vtk] = types.new_class(
                entry.vtk, (Algorithm,), {"entry": entry.name},
                lambda body: body.update(__module__=module))
    return [entry.vtk for entry in topic]


class Algorithm(VTKPythonAlgorithmBase):
    """The base of every pvtexmap filter: its operation's entry made into a VTK algorithm.

    ``class X(Algorithm, entry="name")`` makes ``X`` the filter of the table's
    operation ``name`` (``X._entry``); a subclass without ``entry`` keeps its
    base's. The options' values are in ``_values``, set by ``_set``.
    """

    _entry = None
    _ports = ()  # the mesh options: input ports 1, 2, ...

    def __init_subclass__(cls, entry=None, **kwargs):
        super().__init_subclass__(**kwargs)
        if entry is None:
            return
        cls._entry = entry = operation(entry)
        cls._ports = tuple(option for option in entry.offered("vtk") if option.kind == "mesh")
        for option in entry.offered("vtk"):
            port = cls._ports.index(option) + 1 if option.kind == "mesh" else None
            for key, method in _methods(option, port).items():
                method.__name__, method.__qualname__ = key, f"{cls.__name__}.{key}"
                method.__module__, method.__doc__ = cls.__module__, option.description + (
                    " Call ``Modified()`` after changing it in place." if option.kind in
                    ("image", "views") else "")
                setattr(cls, key, method)
        cls.__doc__ = _docstring(cls, entry)

    def __init__(self):
        output = _OUTPUT_TYPES[self._entry.output]
        super().__init__(nInputPorts=1 + len(self._ports), inputType="vtkPolyData",
                         nOutputPorts=int(output is not None), outputType=output)
        self._values = {option.name: None if option.required else option.default
                        for option in self._entry.offered("vtk") if option.kind != "mesh"}
        self._controller = vtkMultiProcessController.GetGlobalController()

    def _set(self, name, value):
        if not _same(self._values[name], value):
            self._values[name] = value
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

    def FillInputPortInformation(self, port, info):
        # a second input may be a volume (a bake's source): the operation checks its type
        info.Set(vtkAlgorithm.INPUT_REQUIRED_DATA_TYPE(), "vtkDataObject" if port else
                 "vtkPolyData")
        if port and not self._ports[port - 1].required:
            info.Set(vtkAlgorithm.INPUT_IS_OPTIONAL(), 1)
        return 1

    def _report(self, text, event=vtkCommand.ErrorEvent):
        """Report an error (or a WarningEvent) VTK's way: the output window and the event."""
        message = f"{type(self).__name__}: {text}"
        window = vtkOutputWindow.GetInstance()
        (window.DisplayErrorText if event == vtkCommand.ErrorEvent else
         window.DisplayWarningText)(message)
        self.InvokeEvent(event, message)

    def _progress(self, fraction, stage):
        self.UpdateProgress(fraction)

    def _mapping(self, option):
        """The keywords a "mapping" option passes through (ParaView's face parses a string)."""
        return self._values[option.name] or {}

    def _kwargs(self, inInfo):
        """The operation's keywords: the options set, the meshes on ports 1, 2, ..."""
        kwargs = {}
        for option in self._entry.offered("vtk"):
            if option.kind == "mesh":
                index = 1 + self._ports.index(option)
                port, held = inInfo[index], vars(self).get("_series", {}).get(index)
                kwargs[option.name] = held if held is not None else (
                    vtkDataObject.GetData(port) if port.GetNumberOfInformationObjects() else None)
            elif option.kind == "mapping":
                kwargs[option.name] = self._mapping(option)
            elif option.required and self._values[option.name] is None:
                raise ValueError(f"no {option.name}: call Set{option.camel}({option.name}) first")
            else:
                kwargs[option.name] = self._values[option.name]
        return self._entry.keywords(kwargs)

    def _wants_ghost_level(self):
        return wants_ghost_level(self._entry.parallel, self._values)

    def RequestUpdateExtent(self, request, inInfo, outInfo):
        asked = outInfo.GetInformationObject(0)
        if asked.Get(_Pipeline.UPDATE_NUMBER_OF_PIECES()) > 1:
            inInfo[0].GetInformationObject(0).Set(
                _Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS(),
                ghosts_upstream(self._entry.parallel, self._values,
                                asked.Get(_Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS())))
        # a volume on another port (a bake's source) is read whole, not in the extent of
        # the image baked
        for port in inInfo[1:]:
            for index in range(port.GetNumberOfInformationObjects()):
                info = port.GetInformationObject(index)
                if info.Has(_Pipeline.WHOLE_EXTENT()):
                    info.Set(_Pipeline.UPDATE_EXTENT(), *info.Get(_Pipeline.WHOLE_EXTENT()))
        return 1

    def RequestInformation(self, request, inInfo, outInfo):
        if self._entry.output != "image" or "size" not in self._values:
            return 1  # an image of its input image's size (normal_map_from_height's)
        try:
            width, height = as_size(self._values["size"])
        except (ValueError, TypeError) as error:
            self._report(error)
            return 0
        info = outInfo.GetInformationObject(0)  # texel centres in (u, v), as image_data puts them
        info.Set(_Pipeline.WHOLE_EXTENT(), 0, width - 1, 0, height - 1, 0, 0)
        info.Set(vtkDataObject.SPACING(), 1.0 / width, 1.0 / height, 1.0)
        info.Set(vtkDataObject.ORIGIN(), 0.5 / width, 0.5 / height, 0.0)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        mesh = vtkPolyData.GetData(inInfo[0])
        ranks = Ranks(self._controller)
        try:
            kwargs = self._kwargs(inInfo)
            shared = True
            if ranks.parallel:
                found, shared = take_part(self._entry.parallel, self._values, mesh, [
                    (f"the {option.name} mesh", kwargs[option.name]) for option in self._ports
                    if not isinstance(kwargs[option.name], TextureSeries)  # every rank's own
                ], ranks)
                kwargs.update(found)
            caught = []
            if ranks.parallel and self._entry.parallel.policy == "gathered":
                result = gathered(lambda whole: self._run(whole, kwargs, caught), mesh, ranks,
                                  self._entry.parallel.why, scatter=self._entry.output == "mesh",
                                  ghosts=self._ghosts_asked(outInfo))
                self._output(vtkPolyData() if result is None else result, mesh, outInfo, shared)
            elif ranks.parallel and self._entry.parallel.policy == "distributed":
                result = distributed(
                    self._entry.parallel,
                    lambda piece, **changed: self._run(piece, {**kwargs, **changed}, caught),
                    kwargs, mesh, ranks)
                self._output(result, mesh, outInfo, shared)
            # nothing to map (or another process's turn); a writer in one process is told
            elif mesh.GetNumberOfPoints() == 0 and (ranks.parallel
                                                   or self.GetNumberOfOutputPorts()):
                self._output(None, mesh, outInfo, shared)
            else:
                self._output(self._run(mesh, kwargs, caught), mesh, outInfo, shared)
        except _REPORTED as error:
            self._report(error)
            return 0
        for warning in caught:
            self._report(warning.message, vtkCommand.WarningEvent)
        return 1

    def _ghosts_asked(self, outInfo):
        """The ghost levels the output is asked for (none without an output)."""
        if not self.GetNumberOfOutputPorts():
            return 0
        return outInfo.GetInformationObject(0).Get(_Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS()) or 0

    def _run(self, mesh, kwargs, caught):
        """The operation on ``mesh``, its warnings added to ``caught``."""
        with _recording(caught):
            return self._entry.ops_function(mesh, progress=self._progress, **kwargs)

    def _output(self, result, mesh, outInfo, shared):
        """The output from the operation's result (None: of an empty mesh): a mesh without
        the ghost level it asked for, or a bake's images (named by its products) and mask."""
        if self._entry.output == "file":
            return
        output = vtkDataObject.GetData(outInfo)
        if result is None:
            return output.ShallowCopy(mesh) if self._entry.output == "mesh" else output.Initialize()
        if self._entry.output == "image":
            images, mask = result[:2]
            first, last = self._entry.products[0], self._entry.products[-1]
            (name, pixels), *others = (images if first.option else {first.name: images}).items()
            value_range = getattr(result, "range", None)  # what a map bake's pixels span
            result = image_data(pixels, name=name, arrays=[*others, (last.name, mask)],
                                field_arrays=() if value_range is None else
                                [(VALUE_RANGE, np.array(value_range, np.float64))])
        info = outInfo.GetInformationObject(0)
        pieces = info.Get(_Pipeline.UPDATE_NUMBER_OF_PIECES())
        if self._entry.output == "mesh" and pieces > 1 and self._wants_ghost_level():
            if shared and not has_ghost_array(mesh):
                self._report(
                    f"piece {info.Get(_Pipeline.UPDATE_PIECE_NUMBER())} of {pieces} came "
                    f"without ghost cells, so {self._entry.parallel.why}; put a ghost cells "
                    "generator (ParaView's GhostCellsGenerator) before this filter",
                    vtkCommand.WarningEvent)
            result = drop_ghost_cells(result, info.Get(_Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS()))
        output.ShallowCopy(result)
