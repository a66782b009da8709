"""Every front end offers every operation of the table with the table's options.

pvtexmap.operations declares each operation once: its options (kind, default,
doc), its names on each front end. The accessor, the VTK filters and the
command line are held to it here: the same options (none added, none dropped),
the same defaults (what each front end passes to the ops function when nothing
is set, seen by a recorder put in place of that function) and the same docs.
The ParaView plugin is held to it in test_paraview.py (it needs pvpython).
"""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import cli, filters, ops
from pvtexmap.accessor import TexmapAccessor
from pvtexmap.operations import OPERATIONS, PROGRESS, REQUIRED, Option, Operation, operation

DOCS = Path(__file__).resolve().parents[1] / "docs"
NAMES = [entry.name for entry in OPERATIONS]


class Recorded(Exception):
    """What a recorder raises once it has seen the call (so nothing runs after it)."""


@pytest.fixture
def recorder(monkeypatch):
    """``record(name)`` puts a recorder in place of ``pvtexmap.ops.<name>``; ``calls``
    holds the keyword arguments of every call it saw."""
    calls = []

    def record(name):
        def recording(mesh, *args, **kwargs):
            calls.append(kwargs)
            raise ValueError("recorded")

        monkeypatch.setattr(ops, operation(name).function, recording)
        return calls

    return record


def same(a, b):
    """Values equal as the front ends pass them (a tuple and a list of the same numbers
    are the same option value)."""
    if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def words(text):
    return " ".join(text.split())


# ---------------------------------------------------------------------------
# The table itself
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_the_table_says_what_the_ops_function_takes(name):
    entry = operation(name)
    parameters = inspect.signature(entry.ops_function).parameters
    declared = {option.name: option for option in entry.options}
    takes = {key: p for key, p in parameters.items()
             if key not in ("mesh", "progress") and p.kind is not p.VAR_KEYWORD}
    mapping = [o.name for o in entry.options if o.kind == "mapping"]
    assert set(takes) == set(declared) - set(mapping)
    if mapping:  # passed through as keywords
        assert any(p.kind is p.VAR_KEYWORD for p in parameters.values())
    for key, parameter in takes.items():
        default = REQUIRED if parameter.default is parameter.empty else parameter.default
        assert same(default, declared[key].default), (key, default, declared[key].default)
    assert "progress" in parameters


def test_options_say_what_none_means_and_docs_are_sentences():
    for entry in OPERATIONS:
        assert entry.summary.endswith("."), entry.name
        for option in entry.options:
            assert option.doc[0].isupper() or option.doc[0] in "\"`", (entry.name, option.name)
            assert option.doc.endswith("."), \
                (entry.name, option.name, option.doc)
            if option.default is None:
                assert option.none, (entry.name, option.name)


def test_one_name_per_operation():
    for key in ("accessor", "vtk", "cli", "label"):
        values = [getattr(entry, key) for entry in OPERATIONS]
        assert len(set(values)) == len(values), key
    # the stem is the operation's on every front end that does not follow VTK's
    # naming (TextureMapTo..., Compute..., a writer) or group its commands
    for entry in OPERATIONS:
        assert entry.accessor == entry.name
        assert entry.cli[-1].replace("-", "_") in (entry.name, entry.name.removeprefix("bake_"),
                                                   "arrays", "convert"), entry.cli


def test_an_option_rejects_a_bad_declaration():
    with pytest.raises(ValueError, match="what None means"):
        Option("x", "number", None, "An x.")
    with pytest.raises(ValueError, match="unknown kind"):
        Option("x", "numbr", 1.0, "An x.")
    with pytest.raises(ValueError, match="not a choice"):
        Option("x", "choice", "c", "An x.", choices=("a", "b"))
    with pytest.raises(ValueError, match="declared twice"):
        Operation("op", "An op.", "mapping", options=(Option("x", "number", 1.0, "An x."),) * 2,
                  vtk="Op")


def test_numpydoc_entries():
    option = operation("spherical").option("up")
    assert option.numpydoc().startswith(
        'up : sequence[float] or {"x", "y", "z", "-x", "-y", "-z"}, default: (0, 1, 0)\n    ')
    assert operation("planar").option("origin").numpydoc().startswith(
        "origin : sequence[float], optional\n    The point that gets uv (0, 0). None: fit")
    assert operation("sample").option("texture").numpydoc().startswith("texture : str, ")


# ---------------------------------------------------------------------------
# The accessor
# ---------------------------------------------------------------------------

def required_values(entry, tmp_path):
    """A value for each required option, as Python takes it."""
    values = {"texture": np.full((4, 4, 3), 128, np.uint8), "high": pv.Sphere(),
              "source": pv.Sphere(), "path": str(tmp_path / "out.glb"),
              "camera": str(tmp_path / "camera.json"), "views": [],
              "points": np.zeros((1, 3)), "uv": np.full((1, 2), 0.5),
              "height": np.zeros((4, 4), np.float32)}
    return {o.name: values[o.name] for o in entry.options if o.required}


@pytest.mark.parametrize("name", NAMES)
def test_the_accessor_has_the_tables_signature(name):
    entry = operation(name)
    parameters = list(inspect.signature(getattr(TexmapAccessor, entry.accessor)).parameters
                      .values())[1:]  # self
    assert parameters[-1].name in ("progress_bar", "options")
    expected = [o for o in entry.options if o.positional] + \
               [o for o in entry.options if not o.positional and o.kind != "mapping"]
    plain = [p for p in parameters if p.kind is not p.VAR_KEYWORD and p.name != "progress_bar"]
    assert [p.name for p in plain] == [o.name for o in expected]
    for parameter, option in zip(plain, expected):
        keyword_only = parameter.kind is parameter.KEYWORD_ONLY
        assert keyword_only != option.positional, option.name
        default = REQUIRED if parameter.default is parameter.empty else parameter.default
        assert same(default, option.default), option.name
    if any(o.kind == "mapping" for o in entry.options):
        assert parameters[-1].kind is parameters[-1].VAR_KEYWORD


@pytest.mark.parametrize("name", NAMES)
def test_the_accessors_docs_are_the_tables(name):
    entry = operation(name)
    doc = inspect.getdoc(getattr(TexmapAccessor, entry.accessor))
    assert f"Parameters\n----------\n{entry.parameters('python')}\n{PROGRESS}\n" in doc
    assert "\nReturns\n-------\n" in doc and "\nExamples\n--------\n" in doc


@pytest.mark.parametrize("name", NAMES)
def test_the_accessor_passes_the_tables_defaults(name, recorder, tmp_path):
    entry = operation(name)
    calls = recorder(name)
    given = required_values(entry, tmp_path)
    positional = [given.pop(o.name) for o in entry.options if o.positional and o.required]
    with pytest.raises(ValueError, match="recorded"):
        getattr(pv.Sphere().texmap, entry.accessor)(*positional, **given)
    (kwargs,) = calls
    for key, default in entry.defaults("python").items():
        if entry.option(key).kind != "mapping":
            assert same(kwargs.pop(key), default), key
    assert set(kwargs) <= {o.name for o in entry.options if o.required}


# ---------------------------------------------------------------------------
# The VTK filters
# ---------------------------------------------------------------------------

def filter_class(entry):
    cls = getattr(filters, entry.vtk, None)
    assert cls is not None, f"pvtexmap.filters.{entry.vtk} is missing"
    assert cls._entry is entry
    return cls


def test_the_filters_are_the_tables():
    assert sorted(filters.__all__) == sorted(entry.vtk for entry in OPERATIONS)


# the methods of a filter that are not an option's: VTK's and the hand-written hooks
FILTER_METHODS = {"SetController", "SetInputData", "Write", "SetInputConnection",
                  "SetInputDataObject"}


@pytest.mark.parametrize("name", NAMES)
def test_a_filter_has_a_setter_per_option(name):
    entry = operation(name)
    cls = filter_class(entry)
    offered = entry.offered("vtk")
    expected = set()
    for option in offered:
        if option.kind == "mesh":
            expected |= {f"Set{option.camel}Data", f"Set{option.camel}Connection"}
            continue
        expected |= {f"Set{option.camel}", f"Get{option.camel}"}
        setter = getattr(cls, f"Set{option.camel}")
        assert words(setter.__doc__).startswith(words(option.description)), option.name
        arguments = list(inspect.signature(setter).parameters)[1:]
        arity = {"vector": 3, "direction": 3, "size": 2, "pair": 2, "bounds": 6}.get(option.kind,
                                                                                     1)
        assert len(arguments) == arity, (option.name, arguments)
        if option.kind == "flag":
            expected |= {f"{option.camel}On", f"{option.camel}Off"}
    assert expected <= set(dir(cls)), sorted(expected - set(dir(cls)))
    # nothing the table does not declare
    own = {m for k in cls.__mro__ if k.__module__.startswith("pvtexmap")
           for m in vars(k) if re.match(r"(Set|Get)[A-Z]|\w+(On|Off)$", m)}
    extra = own - expected - FILTER_METHODS - {"GetController", "GetOutput"}
    assert not extra, f"{entry.vtk} has setters the table lacks: {sorted(extra)}"


@pytest.mark.parametrize("name", NAMES)
def test_a_new_filter_holds_the_tables_defaults(name):
    entry = operation(name)
    alg = filter_class(entry)()
    for option in entry.offered("vtk"):
        if option.kind != "mesh":
            got = getattr(alg, f"Get{option.camel}")()
            assert same(got, None if option.required else option.default), option.name


@pytest.mark.parametrize("name", NAMES)
def test_a_filter_passes_the_tables_defaults(name, recorder, tmp_path):
    entry = operation(name)
    mesh = pv.Sphere().texmap.spherical()  # before the recorder takes spherical's place
    calls = recorder(name)
    alg = filter_class(entry)()
    alg.SetInputData(mesh)
    for option in entry.offered("vtk"):
        if option.required and option.kind == "mesh":
            getattr(alg, f"Set{option.camel}Data")(mesh)
        elif option.required:
            getattr(alg, f"Set{option.camel}")(required_values(entry, tmp_path)[option.name])
    alg.Update()
    (kwargs,) = calls
    for key, default in entry.defaults("vtk").items():
        if entry.option(key).kind not in ("mapping", "mesh"):
            assert same(kwargs.pop(key), default), key


# ---------------------------------------------------------------------------
# The command line
# ---------------------------------------------------------------------------

def command(entry):
    app = cli.app
    for word in entry.cli:
        assert word in app, f"`pvtexmap {' '.join(entry.cli)}` is missing"
        app = app[word]
    return app


def help_text(entry, capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "1000")  # unwrapped: a flag's --no- form would split a text
    try:
        cli.main([*entry.cli, "--help"])
    except SystemExit as exit:
        assert exit.code in (0, None)
    return capsys.readouterr().out


@pytest.mark.parametrize("name", NAMES)
def test_every_operation_has_a_documented_command(name):
    entry = operation(name)
    command(entry)
    usage = f"pvtexmap {' '.join(entry.cli)}"
    assert usage in (DOCS / "cli.rst").read_text(), f"docs/cli.rst has no example of {usage}"


@pytest.mark.parametrize("name", NAMES)
def test_a_commands_help_is_the_tables(name, capsys, monkeypatch):
    entry = operation(name)
    shown = words(help_text(entry, capsys, monkeypatch).replace("│", " "))
    assert words(entry.summary) in shown
    for option in entry.offered("cli"):
        if not (option.positional and option.required):
            assert option.flag in shown, option.flag
        for piece in re.split(r"(?<=[.;:])\s", option.described("Default")):
            assert words(piece) in shown, (option.name, piece)
    assert "('" not in shown and "--empty-" not in shown


@pytest.fixture
def files(tmp_path):
    """The files a command needs: a mesh with texture coordinates, an image, a camera."""
    from pvtexmap import save_camera
    from pvtexmap.camera import as_camera
    from pvtexmap.imagedata import write_image

    mesh = tmp_path / "mesh.vtp"
    pv.Sphere().texmap.spherical().save(mesh)
    image = tmp_path / "image.png"
    write_image(np.full((8, 8, 3), 128, np.uint8), image)
    camera = tmp_path / "camera.json"
    K = [[8.0, 0.0, 4.0], [0.0, 8.0, 4.0], [0.0, 0.0, 1.0]]
    save_camera(camera, as_camera(K, np.eye(3), [0.0, 0.0, 4.0], image_size=(8, 8)))
    return {"mesh": str(mesh), "image": str(image), "camera": str(camera),
            "out": str(tmp_path / "out.vtp"), "png": str(tmp_path / "out.png"),
            "glb": str(tmp_path / "out.glb")}


# the words of each command after its name, where they are not IN [required...] OUT
COMMAND_LINES = {
    "save": lambda f: [f["mesh"], f["glb"]],
    "project": lambda f: [f["mesh"], f["image"], f["out"], "--camera", f["camera"]],
    "bake_views": lambda f: [f["mesh"], f["png"], "--image", f["image"], "--camera",
                             f["camera"]],
    "bake": lambda f: [f["mesh"], f["png"]],
}
# what a command sets itself, not from an option: the photo's size
COMMAND_SETS = {"project": {"image_size"}}


def command_line(entry, f):
    if entry.name in COMMAND_LINES:
        return COMMAND_LINES[entry.name](f)
    given = {"image": f["image"], "mesh": f["mesh"]}
    required = [given[o.kind] for o in entry.offered("cli") if o.positional and o.required]
    out = f["png"] if entry.output == "image" else f["out"]
    return [f["mesh"], *required, out]


@pytest.mark.parametrize("name", NAMES)
def test_a_command_passes_the_tables_defaults(name, recorder, files):
    entry = operation(name)
    calls = recorder(name)
    with pytest.raises(SystemExit):
        cli.main(["--quiet", *entry.cli, *command_line(entry, files)])
    (kwargs,) = calls
    for key, default in entry.defaults("cli").items():
        if entry.option(key).kind == "mapping" or key in COMMAND_SETS.get(name, ()):
            continue
        # a command may leave an option it was not given out (convert does)
        assert same(kwargs.pop(key, default), default), key
    unknown = set(kwargs) - {o.name for o in entry.options} - {"progress"}
    assert not unknown, unknown


# ---------------------------------------------------------------------------
# A new operation: declared in the table and written in ops, it is a filter and a
# command with no line of either; the accessor's method is the one thing to write
# ---------------------------------------------------------------------------

NEW_OPERATION = '''
import io, json, contextlib
import numpy as np
import pyvista as pv
from pvtexmap import operations, ops
from pvtexmap.operations import Operation, Option, TCOORDS_READ

def uv_bounds(mesh, *, margin=0.0, tcoords=None, progress=None):
    calls.append({"margin": margin, "tcoords": tcoords})
    return mesh

calls = []
ops.uv_bounds = uv_bounds
entry = Operation("uv_bounds", "The bounds of the texture coordinates.", "unwrap",
                  options=(Option("margin", "number", 0.0, "Added on every side."),
                           TCOORDS_READ), vtk="UVBounds")
operations.OPERATIONS += (entry,)
operations.BY_NAME[entry.name] = entry

from pvtexmap import cli, filters  # made from the table as it now is

alg = filters.UVBounds()
alg.SetInputData(pv.Sphere())
alg.SetMargin(0.25)
alg.Update()
help_text = io.StringIO()
with contextlib.redirect_stdout(help_text):
    try:
        cli.main(["uv-bounds", "--help"])
    except SystemExit:
        pass
pv.Sphere().save(OUT + "/in.vtp")
cli.main(["--quiet", "uv-bounds", OUT + "/in.vtp", OUT + "/out.vtp", "--margin", "0.5"])
print(json.dumps({"calls": calls, "help": help_text.getvalue(),
                  "filter_doc": filters.UVBounds.SetMargin.__doc__,
                  "accessor": hasattr(pv.Sphere().texmap, "uv_bounds")}))
'''


def test_a_new_operation_is_a_filter_and_a_command_from_the_table(run_python, tmp_path):
    import json

    out = json.loads(run_python(f"OUT = {str(tmp_path)!r}\n{NEW_OPERATION}").splitlines()[-1])
    assert out["calls"] == [{"margin": 0.25, "tcoords": None}, {"margin": 0.5, "tcoords": None}]
    assert out["filter_doc"].startswith("Added on every side.")
    shown = words(out["help"])
    assert "The bounds of the texture coordinates." in shown and "--margin" in shown
    assert "Added on every side." in shown and "--tcoords" in shown
    # the accessor is the documented API, written by hand: without its method the
    # parity tests above fail for the new entry
    assert out["accessor"] is False


def test_a_mapping_options_keywords_are_passed_through_by_name():
    atlas = operation("atlas")
    assert atlas.keywords({"repair": True, "options": {"padding": 2}}) == {"repair": True,
                                                                             "padding": 2}
    assert atlas.keywords({"repair": False, "options": None}) == {"repair": False}
    assert operation("cube").keywords({"size": None}) == {"size": None}
