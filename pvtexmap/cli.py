"""The ``pvtexmap`` command line (cyclopts), made from the operation table.

Every operation of :mod:`pvtexmap.operations` is a command at its ``cli``
words (``pvtexmap map spherical IN OUT``, ``pvtexmap bake normal-map ...``,
``pvtexmap convert IN OUT`` for save), with one parameter per option the
table offers on the command line, its help the option's description. A mesh
command reads any mesh file PyVista reads (and textured OBJ, glTF, GLB, USD and
PLY files with their materials), runs the :mod:`pvtexmap.ops` function and writes
OUT, refusing a format that cannot hold what it made; a bake writes a PNG.
``show`` renders a mesh to a PNG and ``demo`` the built-in demo. A progress
bar runs on stderr (``--quiet`` hides it), warnings print as ``pvtexmap:
warning: ...`` and errors as one line of advice in command-line terms, with
exit status 2.
"""

from __future__ import annotations

import inspect
import os
import sys
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Literal, get_origin

from cyclopts import App, CycloptsError, Group, Parameter
from cyclopts.exceptions import CoercionError, UnknownOptionError, UnusedCliTokensError

from ._progress import ProgressBar, say
from .fileaccess import MAX_PIXELS, FileFormatError
from .names import ATLAS_CHART_OPTIONS, ATLAS_PACK_OPTIONS, AXIS_NAMES, VIEWS
from .operations import OPERATIONS, UP, operation
from .operations import flag as _flag

app = App(name="pvtexmap", help="Texture coordinates, tangent frames and normal maps for meshes.",
          help_format="plaintext",  # the table's descriptions as they are written
          print_error=False, exit_on_error=False)  # main says a parsing error as one line
_GROUPS = {"map": "Add texture coordinates to a mesh file: INPUT -> OUTPUT.",
           "bake": "Bake textures from meshes into PNG images: "}

# set by the options every command takes (see _launcher), reset by main: --quiet, and how
# a textured file is read (--search-path, --allow-outside, --max-pixels)
_settings = {"quiet": False, "read": {}}


class _NamesItsFile(str):
    """A :class:`pvtexmap.FileFormatError` said on the command line: the whole line, as it
    names the file ("cannot read 'x.glb': accessor 3: ...")."""


def _fail(message):
    """Print ``message`` as one line on stderr and exit with status 2."""
    line = " ".join(str(message).split())  # a reader's or writer's message may span lines
    say(f"pvtexmap: {line}" if isinstance(message, _NamesItsFile) else f"pvtexmap: error: {line}")
    sys.exit(2)


def _said(error, entry=None, spell=None):
    """An error said in command-line terms: an option it names spelled as the command
    takes it (``--padding``, ``TEXTURE``; by ``spell(name)`` when given), its advice the
    command line's."""
    if isinstance(error, FileFormatError):
        return _NamesItsFile(error.said(front_end="cli"))
    if not hasattr(error, "said"):
        return str(error)
    options = {} if entry is None else {o.name: o for o in entry.offered("cli")}

    def spelled(name):
        option = options.get(name)
        if option is None:
            return name
        return name.upper() if option.positional and option.required else option.flag

    return error.said(spell or spelled, "cli")


def _warned(message, category, filename, lineno, file=None, line=None):
    """Every warning as one line ``pvtexmap: warning: ...``, above the progress bar."""
    say(f"pvtexmap: warning: {_said(message, spell=_flag)}")  # its option as a flag


def _read(path, volumes=False):
    """The mesh in ``path`` and its materials (:func:`pvtexmap.meshfile.read_mesh`), read
    as the options of every command say; with ``volumes`` a volume (``.vti``) too."""
    from .meshfile import read_mesh

    try:
        return read_mesh(path, **_settings["read"], volumes=volumes)
    except (ValueError, TypeError) as error:
        _fail(_said(error))


def _folder_of(output):
    """Refuse an ``output`` whose folder does not exist before any work is done on the
    mesh (an atlas can take a minute)."""
    if output is not None and not Path(output).parent.is_dir():
        _fail(f"cannot write {str(output)!r}: there is no folder {str(Path(output).parent)!r}")


def _products(entry, result, options):
    """The products ``result`` of ``entry`` holds that its output file must keep: (role,
    array name) pairs of the first role the table lists (what the command is for: texture
    coordinates, tangents, ...); those made beside them (chart ids, bitangents, visibility,
    a decimation's normals) are by-products a format may drop."""
    from .meshfile import holds

    made = [(p.role, options[p.name] if p.option else p.name) for p in entry.products]
    return [p for p in made if p[0] == made[0][0] and holds(result, *p)]


def _write(result, output, *, materials=None, products=(), **save_options):
    """Write ``result`` (:func:`pvtexmap.meshfile.write_mesh`) and say what was written."""
    from .meshfile import write_mesh

    try:
        written = write_mesh(result, output, materials=materials, keep=products, **save_options)
    except (ValueError, TypeError) as error:
        _fail(_said(error, operation("save")))
    extra = f" and {len(written) - 1} more file(s)" if len(written) > 1 else ""
    print(f"wrote {output}{extra} ({result.n_points} points, {result.n_cells} cells)")


def _progressed(title, function, *args, **options):
    """``function(*args, **options)`` reporting to a progress bar (none with --quiet)."""
    if _settings["quiet"]:
        return function(*args, **options, progress=None)
    with ProgressBar(title) as bar:
        return function(*args, **options, progress=bar)


def _run(entry, mesh, options):
    """``entry``'s ops function on ``mesh``, an error said in command-line terms."""
    try:
        return _progressed(" ".join(entry.cli), entry.ops_function, mesh, **options)
    except (ValueError, TypeError, ImportError) as error:
        _fail(_said(error, entry))


# ---------------------------------------------------------------------------
# Parameters made from the table's kinds
# ---------------------------------------------------------------------------

def _typed(value):
    """A default as a user types it: ``0 1 0``, ``0.5``, ``uint8``."""
    if isinstance(value, (tuple, list)):
        return " ".join(map(_typed, value))
    return f"{value:g}" if isinstance(value, float) else str(value)


def _whole(annotation, tokens):
    """Whole numbers from their words (``512``, ``-3``): a word such as ``2.5`` or ``6e1``
    is refused, where cyclopts would round it."""
    for token in tokens:
        if not token.value.lstrip("+-").isdigit():
            raise CoercionError(token=token, target_type=int)
    numbers = [int(token.value) for token in tokens]
    origin = get_origin(annotation)
    return numbers if origin is list else tuple(numbers) if origin is tuple else numbers[0]


def _rings_or_fill(annotation, tokens):
    """A bake's padding: a whole number of rings, or the word fill."""
    (token,) = tokens
    return token.value if token.value == "fill" else _whole(int, tokens)


_NUMBER_OF = {"direction": (1, 3), "size": (1, 2)}  # how many words a kind takes
_METAVARS = {"direction": "AXIS|X Y Z", "size": "W [H]", "vector": "X Y Z", "pair": "A B",
             "bounds": "XMIN XMAX YMIN YMAX ZMIN ZMAX", "mapping": "NAME=VALUE",
             "padding": "INT|fill"}
_TYPES = {"vector": tuple[float, float, float], "pair": tuple[float, float],
          "bounds": tuple[float, float, float, float, float, float], "number": float,
          "count": int, "flag": bool, "name": str, "array": str, "cmap": str, "arrays": list[str],
          "direction": list[str], "size": list[int], "image": Path, "mesh": Path, "path": Path,
          "mapping": list[str], "padding": int | str}


def _help(option):
    """An option's help: its description, None said as what leaving it out does."""
    if option.kind != "mapping":
        return option.described("Default")
    return (f"{option.described('Default')} Give each as -o NAME=VALUE; chart options: "
            f"{', '.join(ATLAS_CHART_OPTIONS)}; pack options: {', '.join(ATLAS_PACK_OPTIONS)}.")


def _default(option):
    """An option's default as its parameter's type holds it (where pydantic is loaded,
    cyclopts checks the default against it): a direction as its words, a size as a list."""
    value = option.default
    if option.kind == "direction" and isinstance(value, tuple):
        return list(map(_typed, value))
    if option.kind == "size" and value is not None:
        return [value] if isinstance(value, int) else list(value)
    return value


def _parameter(option):
    """The inspect.Parameter of an option: positional when the table says so and it is
    required, else ``--flag`` (``--x/--no-x`` for a flag, ``-o`` too for a mapping)."""
    kind = Literal[option.choices] if option.kind == "choice" else _TYPES[option.kind]
    extra = {"negative": ""} if option.kind in ("direction", "size", "arrays", "mapping") else {}
    if option.kind in _NUMBER_OF:
        extra["consume_multiple"] = _NUMBER_OF[option.kind]
    if option.kind in ("count", "size"):
        extra["converter"] = _whole
    if option.kind == "padding":
        extra["converter"] = _rings_or_fill
    if option.kind == "mapping":
        extra["name"] = [option.flag, "-o"]
    if option.positional and option.required:
        return _positional(option.name, kind, option.description)
    if option.kind in _METAVARS:
        extra["metavar"] = _METAVARS[option.kind]
    typed = (lambda on: option.flag if on else f"--no-{option.flag[2:]}"
             ) if option.kind == "flag" else _typed  # a flag's default as the flag typed
    return inspect.Parameter(
        option.name, inspect.Parameter.KEYWORD_ONLY, default=_default(option),
        annotation=Annotated[kind if option.default is not None else kind | None,
                             Parameter(help=_help(option), **extra,
                                       show_default=option.default is not None and typed)])


def _value(option, value):
    """A parameter's value as the ops function takes it."""
    if value is None or value == option.default:
        return value
    if option.kind == "direction":  # words that are not three numbers: the ops refuse them
        try:
            return tuple(float(word) for word in value) if len(value) == 3 else " ".join(value)
        except ValueError:
            return " ".join(value)
    if option.kind == "size":
        return value[0] if len(value) == 1 else tuple(value)
    if "*" in str(value) and (option.kind == "mesh" or option.kind == "image" and Path(
            value).suffix.lower() == ".vti"):  # an animated volume's frames
        from .imagedata import frame_files
        from .volume import VolumeSeries

        try:
            return VolumeSeries([_read(path, volumes=True)[0]
                                 for path in frame_files(value, "volumes/step_*.vti")])
        except (ValueError, TypeError) as error:
            _fail(error)
    if option.kind == "mesh":  # a bake's source may be a volume
        return _read(value, volumes=True)[0]
    if option.kind == "image" and Path(value).suffix.lower() == ".vti":  # sample a volume
        return _read(value, volumes=True)[0]
    if option.kind == "image" and "*" in str(value):  # an animated texture's frames
        from .imagedata import read_series

        try:
            return read_series(str(value))
        except (ValueError, TypeError) as error:
            _fail(error)
    if option.kind == "mapping":
        from .atlas import parse_atlas_options

        try:
            return parse_atlas_options(value)
        except ValueError as error:
            _fail(error)
    return value


def _positional(name, annotation, help, default=inspect.Parameter.empty):
    """A positional parameter, shown as ``NAME`` (``[NAME]`` when it has a default)."""
    return inspect.Parameter(name, inspect.Parameter.POSITIONAL_ONLY, default=default,
                             annotation=Annotated[annotation, Parameter(help=help,
                                                                        metavar=name.upper())])


def _keyword(keyword, annotation, default, help, **extra):
    return inspect.Parameter(keyword, inspect.Parameter.KEYWORD_ONLY, default=default,
                             annotation=Annotated[annotation, Parameter(help=help, **extra)])


# ---------------------------------------------------------------------------
# The few commands with more than the table says: hooks
# ---------------------------------------------------------------------------

class _Hook:
    """What a command adds to its generated parameters: ``before`` the output and
    ``keywords``, another ``output``, ``options(options, hooked)`` turning them into ops
    keywords, ``finish(entry, result, output, materials, options, hooked)`` writing the
    result (by default: the mesh, or a bake's PNG)."""

    def __init__(self, before=(), keywords=(), output=(), options=None, finish=None):
        self.before, self.keywords, self.output = before, keywords, list(output)
        self.options = options or (lambda options, hooked: {})
        self.finish = finish


def _write_mesh(entry, result, output, materials, options, save_options=None):
    import pyvista as pv

    result = pv.wrap(result)
    _write(result, output, materials=materials, products=_products(entry, result, options),
           **(save_options or {}))


def _write_png(entry, result, output, options, hooked):
    """A bake's image as a PNG: uint8/uint16 images as they are, float ones scaled from
    ``clim`` (default: their range) to ``--dtype``."""
    import numpy as np

    from .bake import scale_to_unorm
    from .imagedata import write_image

    image = result.image if hasattr(result, "image") else next(iter(result.images.values()))
    try:
        if image.dtype.kind == "f":
            dtype = np.dtype(options.get("dtype", hooked.get("dtype")))
            image = scale_to_unorm(image, dtype, clim=options.get("clim"), mask=result.mask)
        write_image(image, output)
    except (ValueError, TypeError) as error:
        _fail(_said(error, entry))
    height, width = image.shape[:2]
    scale = getattr(result, "range", None)  # what the pixels stand for (a height map's)
    values = ("" if scale is None else
              f", 0..{np.iinfo(image.dtype).max} = {scale[0]:g}..{scale[1]:g}")
    print(f"wrote {output} ({width} x {height}, {image.dtype.itemsize * 8}-bit{values})")


# what a PNG holds; the dtype of a bake without one of its own (a float image is scaled)
_PNG_DTYPES = ("uint8", "uint16")
_PNG_DTYPE = _keyword("dtype", Literal[_PNG_DTYPES], "uint8",
                      "The PNG's values for a float image (scaled from --clim, or its range).")


_NUMBERS = Annotated[list[float] | None, Parameter(consume_multiple=True, negative="")]


def _project_camera(options, hooked):
    """`pvtexmap project`'s camera: a camera file, or --K --R --t [--distortion], for the
    photo IMAGE's size unless --image-size says another."""
    from .camerafile import to_camera
    from .imagedata import read_image

    try:
        photo = read_image(hooked["image"], name="image")
    except (ValueError, TypeError) as error:
        _fail(_said(error))
    hooked["photo"] = photo
    flags = {name: hooked[name] for name in ("K", "R", "t", "distortion") if hooked[name]}
    if hooked["camera"] is not None and flags:
        _fail(f"give the camera either as --camera FILE or as --K --R --t, not both "
              f"({', '.join(map(_flag, flags))})")
    missing = [_flag(name) for name in ("K", "R", "t") if name not in flags]
    if hooked["camera"] is None and missing:
        _fail(f"no camera: give --camera FILE (JSON or YAML, OpenCV's K, R, t) or --K (9 "
              f"numbers), --R (9, or a Rodrigues vector of 3) and --t (3); missing "
              f"{', '.join(missing)}")
    try:
        return {"camera": to_camera(hooked["camera"] or flags, image_size=options["image_size"]
                                    or photo.shape[1::-1])}
    except (ValueError, TypeError) as error:
        _fail(_said(error, spell=None if hooked["camera"] else _flag))


def _project_write(entry, result, output, materials, options, hooked):
    """A textured OUTPUT carries the photo as its texture where the camera saw the mesh,
    and is transparent elsewhere (:func:`pvtexmap.ops.photo_textured`)."""
    from .ops import photo_textured
    from .textured import HOLDS

    materials = None
    if Path(output).suffix.lower() in HOLDS:
        result, materials = photo_textured(result, hooked["photo"])
    _write_mesh(entry, result, output, materials, options)


def _views(options, hooked):
    images, cameras = hooked["image"] or [], hooked["camera"] or []
    if not images or len(images) != len(cameras):
        _fail(f"give each photo with its camera file, --image a.png --camera a.json (got "
              f"{len(images)} --image and {len(cameras)} --camera)")
    return {"views": list(zip(images, cameras))}


def _distortion_write(entry, result, output, materials, options, hooked):
    """Print the layout's summary; with OUTPUT, write the per-cell arrays too."""
    from .ops import uv_quality

    try:
        print(uv_quality(hooked["mesh"], size=options["size"], scale=options["scale"],
                         tcoords=options["tcoords"]))
    except (ValueError, TypeError) as error:
        _fail(_said(error, entry))
    if output is not None:
        _write_mesh(entry, result, output, materials, options)


def _one_array(options, hooked):
    """`pvtexmap bake arrays` writes one PNG, so it bakes one array."""
    arrays = options["arrays"]
    if arrays is not None and len(arrays) > 1:
        _fail(f"a PNG holds one image: give one --arrays (got {', '.join(arrays)}), and run "
              "the command once per array")
    return {}


def _convert(entry, mesh, output, materials, given):
    """`pvtexmap convert`: the file's own materials unless new images or colours are given
    (--scalars without --cmap take the colour map save gives them)."""
    _write(mesh, output, materials=materials,
           **{k: v for k, v in given.items() if k != "path"})


_CAMERA, _PHOTOS = operation("project").option("camera"), operation("bake_views").option("views")
_HOOKS = {
    "project": _Hook(
        before=(_positional("image", Path, "The photo (a textured OUTPUT carries it as its "
                            "texture where the camera saw the mesh, and is transparent "
                            "elsewhere)."),),
        keywords=(_keyword("camera", Path | None, None, f"{_CAMERA.description} Here: a JSON "
                           "or YAML camera file (K, R or rvec, t, optional distortion and "
                           "image_size; what cv2.FileStorage writes is read too), or --K --R "
                           "--t."),
                  _keyword("K", _NUMBERS, None, "Camera matrix, 9 numbers row by row.",
                           name="--K"),
                  _keyword("R", _NUMBERS, None, "World-to-camera rotation, 9 numbers row by "
                           "row, or a Rodrigues vector (3).", name="--R"),
                  _keyword("t", _NUMBERS, None, "World-to-camera translation (3 numbers).",
                           name="--t"),
                  _keyword("distortion", _NUMBERS, None, "OpenCV's k1 k2 p1 p2 [k3].")),
        options=_project_camera, finish=_project_write),
    "bake_views": _Hook(
        keywords=(_keyword("image", list[Path] | None, None, f"{_PHOTOS.description} Here: "
                           "each photo as --image PHOTO --camera FILE, in order.",
                           consume_multiple=False, negative=""),
                  _keyword("camera", list[Path] | None, None, "Its camera file (JSON or YAML, "
                           "as for `pvtexmap project`).", consume_multiple=False, negative="")),
        options=_views),
    "bake": _Hook(options=_one_array),
    "distortion": _Hook(output=[_positional("output", Path | None, "Mesh file to write the "
                                            "per-cell arrays to (the summary is printed "
                                            "anyway).", None)], finish=_distortion_write),
}


def _command(entry):
    """The command function of ``entry``, its signature made from the table."""
    hook = _HOOKS.get(entry.name, _Hook())
    image = entry.output == "image"
    offered = [replace(o, choices=tuple(c for c in o.choices if c in _PNG_DTYPES))
               if image and o.name == "dtype" else o  # a bake's PNG: no float32
               for o in entry.offered("cli") if o.kind not in ("camera", "views")]
    positional = [_parameter(o) for o in offered if o.positional and o.required]
    keywords = [_parameter(o) for o in offered if not (o.positional and o.required)]
    png_dtype = [_PNG_DTYPE] if image and "dtype" not in {o.name for o in offered} else []
    outputs = hook.output or {"mesh": [_positional("output", Path, "Mesh file to write.")],
                              "image": [_positional("output", Path, "PNG file to write.")],
                              "file": []}[entry.output]
    parameters = [_positional("input", Path, "Mesh file to read."), *positional, *hook.before,
                  *outputs, *keywords, *png_dtype, *hook.keywords]
    names = [p.name for p in parameters]
    by_name = {o.name: o for o in offered}

    def command(*arguments, **keywords_given):
        given = {p.name: p.default for p in parameters if p.default is not p.empty}
        given.update(zip(names, arguments), **keywords_given)
        hooked = {p.name: given.pop(p.name) for p in (*hook.before, *png_dtype, *hook.keywords)}
        output = given.pop("output", None)
        _folder_of(output if entry.output != "file" else given["path"])
        mesh, materials = _read(given.pop("input"))
        if entry.output == "file":
            return _convert(entry, mesh, given["path"], materials, given)
        options = entry.keywords({name: _value(by_name[name], value)
                                  for name, value in given.items()})
        options.update(hook.options(options, hooked))
        hooked["mesh"] = mesh
        # an OUTPUT that may be left out (distortion's): nothing made that goes nowhere
        result = None if output is None else _run(entry, mesh, options)
        if hook.finish is not None:
            hook.finish(entry, result, output, materials, options, hooked)
        elif image and isinstance(result, dict):  # --udim: a PNG per tile, OUT.1001.png ...
            for tile, baked in result.items():
                path = Path(output)
                _write_png(entry, baked, path.with_name(f"{path.stem}.{tile}{path.suffix}"),
                           options, hooked)
        elif image:
            _write_png(entry, result, output, options, hooked)
        else:
            _write_mesh(entry, result, output, materials, options)

    command.__signature__ = inspect.Signature(parameters)
    command.__name__ = entry.cli[-1]
    command.__doc__ = entry.summary
    return command


def _usage(words, parameters):
    """``pvtexmap map spherical [OPTIONS] INPUT OUTPUT``, an optional OUTPUT in brackets."""
    shown = [p.annotation.__metadata__[0].metavar for p in parameters
             if p.kind is p.POSITIONAL_ONLY]
    optional = [p.default is None for p in parameters if p.kind is p.POSITIONAL_ONLY]
    return "Usage: pvtexmap " + " ".join(words) + " [OPTIONS] " + " ".join(
        f"[{name}]" if maybe else name for name, maybe in zip(shown, optional))


def _add(entry):
    *group, name = entry.cli
    parent = app
    for word in group:
        if word not in parent:
            parent.command(App(name=word, help=_GROUPS.get(word, "")))
        parent = parent[word]
    command = _command(entry)
    parent.command(command, name=name, usage=_usage(entry.cli, inspect.signature(
        command).parameters.values()))


for _entry in OPERATIONS:
    _add(_entry)
app["bake"].help += ", ".join(e.cli[-1] for e in OPERATIONS if e.cli[0] == "bake") + "."


def _unwrapped(function):
    """``function`` with each paragraph of its docstring on one line: the plain-text help
    keeps the source's line breaks, which would break it mid-sentence on any terminal."""
    lines = []
    for line in function.__doc__.split("\n"):
        before = lines[-1] if lines else ""
        if (line.strip() and before.strip() and line.strip("- ") and before.strip("- ")
                and len(line) - len(line.lstrip()) == len(before) - len(before.lstrip())):
            lines[-1] = f"{before} {line.strip()}"
        else:
            lines.append(line)
    function.__doc__ = "\n".join(lines)
    return function


# the up of a file: glTF's is +y by its specification, and OBJ exporters (Blender's,
# Maya's) write +y up too; other formats say nothing, and PyVista shows +z up
_FILE_UP = {".glb": "y", ".gltf": "y", ".obj": "y"}
# show's --up is a direction as the operations' are
_SHOW_UP = replace(UP, default=None, none="the file's own")


@app.command
@_unwrapped
def show(input: Path, screenshot: Path, /, *, texture: Path | None = None,
         normal_map: Path | None = None, scalars: str | None = None, cmap: str | None = None,
         view: Annotated[Literal[VIEWS], Parameter(allow_leading_hyphen=True)] = "iso",
         up: Annotated[list[str] | None, Parameter(consume_multiple=(1, 3), negative="",
                                                   metavar=_METAVARS["direction"])] = None,
         zoom: float = 1.0, background: str | None = None,
         window_size: Annotated[tuple[int, int], Parameter(show_default=_typed, metavar="W H",
                                                           converter=_whole)] = (1024, 768),
         save_camera: Path | None = None):
    """Render a (textured) mesh offscreen to a PNG, materials and normal maps included.

    A mesh without materials is coloured by --scalars, or by its active
    scalars (the colours `pvtexmap sample` writes, for one); uint8 RGB(A)
    arrays are shown as they are, other arrays through --cmap.

    Parameters
    ----------
    input
        Mesh file to read; .glb/.gltf/.obj bring their materials.
    screenshot
        PNG file to write.
    texture
        Base-colour image (instead of the file's materials).
    normal_map
        Tangent-space normal map (rendered on the GPU).
    scalars
        Colour by this point or cell array instead of the materials.
    cmap
        Colour map of the scalars (a matplotlib name; default PyVista's).
    view
        Where the camera looks from: iso, or the plane seen (xy from +z, xz from -y,
        yz from +x, as PyVista's view_xy, view_xz and view_yz); -iso, -xy, -xz and
        -yz look from the other side.
    up
        The direction that points up in the picture: x, y, z, -x, -y, -z or
        three numbers. Default: the file's own, +y for glTF and OBJ,
        +z for other files (a view along it keeps PyVista's up for that view).
    zoom
        Magnify the view (2 shows the middle half, as PyVista's camera.zoom).
    background
        Background colour: a name (white) or hex (#336699); default PyVista's.
    window_size
        Width and height of the picture in pixels.
    save_camera
        Also write the camera of the picture as a camera file (.json, .yaml or .yml,
        with the picture's size): `pvtexmap project MESH PICTURE OUT --camera FILE`
        then maps the mesh the way the picture shows it.
    """
    from .plotting import render

    _folder_of(screenshot)
    mesh, materials = _read(input)
    try:
        render(mesh, screenshot, materials=materials, texture=texture, normal_map=normal_map,
               scalars=scalars, cmap=cmap, view=view, up=_value(_SHOW_UP, up),
               model_up=_FILE_UP.get(input.suffix.lower(), "z"), zoom=zoom,
               background=background, window_size=window_size, save_camera=save_camera)
    except (ValueError, TypeError) as error:
        _fail(_said(error, spell=_flag))
    print(f"wrote {screenshot}" + (f" and {save_camera}" if save_camera is not None else ""))


@app.command(name="view")
@_unwrapped
def view_command(input: Path, /, *, output: Annotated[Path | None, Parameter(
                     name=["--output", "-o"])] = None, serve: bool = False,
                 texture: Path | None = None, normal_map: Path | None = None):
    """Write a (textured) mesh as one web page drawn with three.js, every map included.

    The page needs no network: the mesh and three.js are inside it. It has orbit
    controls and toggles for a UV checker, the normal map and the tangent frames.

    Parameters
    ----------
    input
        Mesh file to read; .glb/.gltf/.obj/.ply bring their materials.
    output
        HTML file to write; without it a temporary page opens in the web browser.
    serve
        Also serve the page on localhost and print its URL (Ctrl-C stops).
    texture
        Base-colour image (instead of the file's materials).
    normal_map
        Tangent-space normal map (instead of the file's materials).
    """
    from .viewer import view

    _folder_of(output)
    mesh, materials = _read(input)
    images = {name: image for name, image in (("texture", texture),
                                              ("normal_map", normal_map)) if image is not None}
    shown = mesh if images or materials is None else (mesh, materials)
    try:
        page = view(shown, output, serve=serve, title=input.name, **images)
    except (ValueError, TypeError) as error:
        _fail(_said(error, spell=_flag))
    print(f"wrote {page}")


@app.command
@_unwrapped
def demo(*, out: Path = Path("pvtexmap-demo")):
    """Map built-in meshes with a procedural checker texture and render PNGs offscreen.

    Parameters
    ----------
    out
        Folder for the pictures.
    """
    from .demo import run

    for path in _progressed("demo", run, out):
        print(f"wrote {path}")


# the options every command takes, shown after a command's own
_EVERY = Group("Options of every command", sort_key=1)


@app.meta.default
@_unwrapped
def _launcher(*tokens: Annotated[str, Parameter(show=False, allow_leading_hyphen=True)],
              quiet: Annotated[bool, Parameter(negative="", show_default=False,
                                               group=_EVERY)] = False,
              search_path: Annotated[list[Path] | None,
                                     Parameter(consume_multiple=False, negative="",
                                               group=_EVERY)] = None,
              allow_outside: Annotated[bool, Parameter(negative="", show_default=False,
                                                       group=_EVERY)] = False,
              max_pixels: Annotated[int, Parameter(group=_EVERY, converter=_whole)] = MAX_PIXELS):
    """Texture coordinates, tangent frames and normal maps for meshes.

    Parameters
    ----------
    quiet
        Show no progress bar.
    search_path
        Another folder the images and buffers an .obj, .gltf or .glb names may
        come from, besides its own (repeat for more).
    allow_outside
        Trust the .obj, .gltf or .glb files read: open the files they name
        wherever those lie.
    max_pixels
        Refuse an image of an .obj, .gltf or .glb whose header declares more
        pixels (width x height).
    """
    _settings.update(quiet=quiet, read={"search_paths": tuple(search_path or ()),
                                        "allow_outside": allow_outside,
                                        "max_pixels": max_pixels})
    app(tokens)


# the options that take an axis name: ``--up -z`` is a value, not an option
_DIRECTIONS = {o.flag for e in OPERATIONS for o in e.offered("cli") if o.kind == "direction"}


def _joined(argv):
    """``--up -z`` as ``--up=-z``: cyclopts would read ``-z`` as an option."""
    out = []
    for word in argv:
        if out and out[-1] in _DIRECTIONS and word.lower() in AXIS_NAMES and word.startswith("-"):
            out[-1] = f"{out[-1]}={word}"
        else:
            out.append(word)
    return out


# options that an earlier pvtexmap spelled otherwise
_RENAMED = {"--axis": "--up", "--bits": "--dtype"}


def main(argv=None):
    """Run the command line on ``argv`` (``sys.argv[1:]`` by default).

    Returns normally when a command succeeds (so it can be called from Python);
    input errors exit with status 2 and a one-line message, a file that cannot be
    read among them, whichever command meets it. ``--quiet``, given anywhere,
    hides the progress bar.
    """
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always", UserWarning)  # pvtexmap's warnings, every time
            warnings.showwarning = _warned
            app.meta(_joined(sys.argv[1:] if argv is None else argv),
                     result_action="return_none")
    except FileFormatError as error:  # a file met outside the commands' own checks
        _fail(_said(error))
    except UnusedCliTokensError as error:  # a word too many, a value given to a flag
        _fail(f"unexpected {', '.join(map(repr, error.unused_tokens))}; "
              f"`{' '.join(['pvtexmap', *(error.command_chain or ()), '--help'])}` says what "
              "it takes")
    except UnknownOptionError as error:  # an option of an older pvtexmap says its new name
        option = error.token.keyword if error.token is not None else None
        _fail(f"{str(error).rstrip('.')}; it is now {_RENAMED[option]}" if option in _RENAMED
              else error)
    except CycloptsError as error:  # a value that is not a number, a missing argument, ...
        _fail(error)
    except BrokenPipeError:  # `pvtexmap ... | head` stopped reading: the rest goes nowhere
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
    finally:
        _settings.update(quiet=False, read={})


__all__ = ["app", "main"]
