"""The ``pvtexmap`` command line (cyclopts).

``pvtexmap map {planar,spherical,cylindrical,cube,atlas,flatten} IN OUT`` maps
any mesh file PyVista reads and writes, and textured OBJ, glTF and GLB files with
their materials; ``pvtexmap tangents``, ``sample``, ``normalmap``, ``quality``
and ``decimate`` work on mapped meshes; ``normals`` and ``weld`` repair split
meshes; ``convert`` moves meshes and their textures between formats and ``show``
renders one to a PNG; ``pvtexmap demo`` renders the built-in demo. A command
refuses an output format that cannot hold what it made. Every command shows a
progress bar on stderr (``--quiet`` hides it).
Errors print one line of advice, in command-line terms, and exit with
status 2.
"""

from __future__ import annotations

import contextlib
import re
import sys
import warnings
from pathlib import Path
from typing import Annotated, Literal

from cyclopts import App, Parameter

from ._progress import ProgressBar
from .fileaccess import FileFormatError
from .imagedata import MAX_PIXELS
from .names import (BLENDS, CLI_ADVICE, CONVENTIONS, CUBE_LAYOUTS, DISTORTION_ARRAYS,
                    FLATTEN_METHODS, HANDEDNESS, MATERIAL_IDS, METHODS, NORMALS, SPACES, TANGENTS, TCOORDS,
                    TEXTURE_COLORS, VISIBLE, WRAPS)

Vector = tuple[float, float, float]
# an axis name (x, y, z, -x, ...) or three numbers; a leading minus needs --up=-z
Direction = Annotated[list[str], Parameter(consume_multiple=True)]

app = App(name="pvtexmap", help="Texture coordinates, tangent frames and normal maps for meshes.")
map_app = App(name="map", help="Add texture coordinates to a mesh file: IN -> OUT.")
app.command(map_app)

# set by the options every command takes (see _launcher), reset by main: --quiet, and how
# a textured file is read (--search-path, --allow-outside, --max-pixels)
_settings = {"quiet": False, "read": {}}


def _fail(message):
    """Print ``message`` (a string or an exception) as one line on stderr, exit with status 2.

    A :class:`pvtexmap.FileFormatError` is the whole line: it names the file
    and the element at fault ("cannot read 'x.glb': accessor 3: ...").
    """
    line = message if isinstance(message, FileFormatError) else f"error: {message}"
    print(f"pvtexmap: {line}", file=sys.stderr)
    sys.exit(2)


# the keywords a reader's advice names (pvtexmap.read's), as the command line spells them
_READ_ADVICE = {r"\bsearch_paths=": "--search-path DIR", r"\ballow_outside=True": "--allow-outside",
                r"\bmax_pixels=(\d[\d,]*)": lambda n: f"--max-pixels {n[1].replace(',', '')}",
                r"\bmax_pixels=": "--max-pixels"}


def _read_advice(message):
    """A reader's message with the keywords of reading said as the options every command
    takes (``max_pixels=1,000`` -> ``--max-pixels 1000``)."""
    for python, command_line in _READ_ADVICE.items():
        message = re.sub(python, command_line, message)
    return message


# option names that are also plain words: only taken for options where the message
# says something of them ("up must be", "unknown method")
_PLAIN_WORDS = {"up", "axis", "center", "size", "name", "method", "wrap", "layout", "split",
                "texture", "image", "scalars", "normals"}


def _advice(error, options):
    """An error of the Python API said in command-line terms.

    The "call mesh.texmap.X() first" advice becomes the command to run
    (:data:`pvtexmap.names.CLI_ADVICE`), and the command's keywords named in
    the message become its options (``point_u`` -> ``--point-u``), the
    keywords of reading a file too (:func:`_read_advice`). A
    :class:`pvtexmap.FileFormatError` speaks of a file, not of the command's
    options: only the reading keywords in it change.
    """
    if isinstance(error, FileFormatError):
        return FileFormatError(error.path, _read_advice(error.problem), element=error.element)
    message = _read_advice(str(error))
    for python, command_line in CLI_ADVICE.items():
        message = message.replace(python, command_line)

    def option(match):
        word = match.group(0)
        if word not in options:
            return word
        said_of = re.match(r"\s+(must|is|has)\b", message[match.end():])
        if word in _PLAIN_WORDS and not said_of and not message[:match.start()].endswith(
                "unknown "):
            return word
        return "--" + word.replace("_", "-")

    return re.sub(r"(?<![\w.`-])[a-z_]+\b", option, message)


# the textured formats pvtexmap writes itself, and what they keep of a mesh's products
_TEXTURED = (".glb", ".gltf", ".obj")
# formats whose file names other files anywhere on the machine (VTK's readers open them
# unchecked): read only with --allow-outside
_NAMING_OTHERS = (".vtm", ".vtmb", ".pvd", ".vtpd", ".series")

_TEXTURED_KEEPS = {".glb": {"tcoords", "normals", "tangents"},
                   ".gltf": {"tcoords", "normals", "tangents"},
                   ".obj": {"tcoords", "normals"}}


def _read(path):
    """The mesh in ``path`` and its materials (None for a file without them)."""
    import pyvista as pv

    from .textured import read as read_textured

    path = Path(path)
    if not path.is_file():
        _fail(f"input file {str(path)!r} does not exist")
    if path.suffix.lower() in _TEXTURED:
        try:
            with _warnings_printed():
                mesh, materials = read_textured(path, **_settings["read"])
        except (ValueError, TypeError) as error:
            _fail(_advice(error, {}))
        return pv.wrap(mesh), materials
    if path.suffix.lower() in _NAMING_OTHERS and not _settings["read"].get("allow_outside"):
        _fail(f"cannot read {str(path)!r}: a {path.suffix} file names other files, which "
              "may lie anywhere; pass --allow-outside to read one you trust, or convert it to "
              "a single file first")
    try:
        mesh = pv.read(path)
    except Exception as error:  # readers raise many types; the message is what matters
        _fail(f"cannot read {str(path)!r}: {error}")
    if isinstance(mesh, pv.MultiBlock):
        mesh = mesh.combine()
    if not isinstance(mesh, pv.PolyData):
        print(f"pvtexmap: {path.name} holds a {type(mesh).__name__}; "
              "using its extract_surface()", file=sys.stderr)
        mesh = mesh.extract_surface(algorithm="dataset_surface")
    return mesh, None


@contextlib.contextmanager
def _warnings_printed(category=UserWarning):
    """Print the warnings the block gives (``category`` ones even when Python's filters
    would show them once) as one line each on stderr, when it has run without an error."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", category)
        yield
    for warning in caught:
        print(f"pvtexmap: warning: {_read_advice(str(warning.message))}", file=sys.stderr)


def _kept(mesh, product):
    """Whether ``mesh`` (read back from a file) holds a product of a command."""
    role, name = product
    if role == "tcoords":
        return mesh.active_texture_coordinates is not None
    if role == "normals":
        return mesh.point_data.active_normals is not None
    if role == "cells":
        return name in mesh.cell_data
    return name in mesh.point_data


def _describe(product):
    role, name = product
    return {"tcoords": "texture coordinates", "normals": "normals"}.get(role, repr(name))


def _refuse(output, lost, command):
    keep = [suffix for suffix, kept in _TEXTURED_KEEPS.items()
            if all(role in kept for role, _ in lost)]
    _fail(f"{output.suffix or str(output)!r} files cannot hold the "
          f"{', '.join(map(_describe, lost))} that `pvtexmap {command}` made; write .vtp, "
          f"which keeps every array" + (f", or {'/'.join(keep)}" if keep else ""))


def _write(result, output, *, materials=None, products=(), command, **save_options):
    """Write ``result``: textured formats through ops.save (with ``materials``), others
    through PyVista, refusing a format that loses a product: (role, name) pairs, role
    "tcoords", "normals", "tangents", "cells" (a cell array by name) or None (a point
    array by name)."""
    import pyvista as pv

    from . import ops

    output = Path(output)
    suffix = output.suffix.lower()
    given = [k for k, v in save_options.items() if v is not None]  # values may be images
    if suffix in _TEXTURED:
        lost = [p for p in products if p[0] not in _TEXTURED_KEEPS[suffix]]
        if lost:
            _refuse(output, lost, command)
        try:
            # the file's own materials unless new images or colours are given
            options = ({k: save_options[k] for k in given} if given or materials is None
                       else {"materials": materials})
            written = ops.save(result, output, **options)
        except (ValueError, TypeError) as error:
            _fail(_advice(error, save_options))
        extra = f" and {len(written) - 1} more file(s)" if len(written) > 1 else ""
        print(f"wrote {output}{extra} ({result.n_points} points, {result.n_cells} cells)")
        return
    if given:
        _fail(f"{', '.join('--' + k.replace('_', '-') for k in given)} "
              f"need a textured output ({', '.join(_TEXTURED)}), not {suffix or str(output)!r}")
    try:
        result.save(output)
        back = pv.read(output) if products else None
    except Exception as error:  # writers raise many types; say which file failed
        _fail(f"cannot write {str(output)!r}: {error}")
    if isinstance(back, pv.MultiBlock):
        back = back.combine()
    lost = [p for p in products if back is not None and not _kept(back, p)]
    if lost:
        output.unlink()
        _refuse(output, lost, command)
    if materials is not None and any(m.texture is not None or m.normal_map is not None
                                     for m in materials):
        print(f"pvtexmap: {output.name} keeps no images; write {'/'.join(_TEXTURED)} to "
              "keep the textures", file=sys.stderr)
    print(f"wrote {output} ({result.n_points} points, {result.n_cells} cells)")


def run_operation(operation, input, output, *, products=(), command=None, save_options=None,
                  **options):
    """Read ``input``, apply an ``pvtexmap.ops`` function with a progress bar, write
    ``output`` (refusing a format that cannot hold ``products``, see :func:`_write`;
    ``save_options`` go to a textured output's writer)."""
    mesh, materials = _read(input)
    _apply(operation, mesh, output, materials=materials, products=products, command=command,
           save_options=save_options, **options)


def _apply(operation, mesh, output, *, materials=None, products=(), command=None,
           save_options=None, **options):
    """Apply an ``pvtexmap.ops`` function to a mesh read (with its ``materials``) with a
    progress bar, write ``output`` as :func:`run_operation` does."""
    import pyvista as pv

    try:
        if _settings["quiet"]:
            result = pv.wrap(operation(mesh, **options))
        else:
            with ProgressBar(operation.__name__) as bar:
                result = pv.wrap(operation(mesh, progress=bar, **options))
    except (ValueError, TypeError, ImportError) as error:
        _fail(_advice(error, options))
    _write(result, output, materials=materials, products=products,
           command=command or operation.__name__, **(save_options or {}))


def _direction(tokens, option):
    """``--up z`` or ``--up 0 0 1`` as the API takes it, or advice naming the option."""
    if isinstance(tokens, tuple) and len(tokens) == 3:  # the default
        return tuple(float(t) for t in tokens)
    if len(tokens) == 1:
        return tokens[0]
    try:
        if len(tokens) == 3:
            return tuple(float(t) for t in tokens)
    except ValueError:
        pass
    _fail(f"--{option} takes an axis name (x, y, z, -x, -y, -z; write --{option}=-z for a "
          f"negative one) or three numbers, got {' '.join(tokens)!r}")


@map_app.command
def planar(input: Path, output: Path, *, origin: Vector | None = None,
           point_u: Vector | None = None, point_v: Vector | None = None, name: str = TCOORDS):
    """Planar mapping: fitted plane, or the plane through ORIGIN, POINT_U, POINT_V.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    origin
        Point that gets uv (0, 0).
    point_u
        Point that gets uv (1, 0).
    point_v
        Point that gets uv (0, 1).
    name
        Name of the texture-coordinate array (other UV sets are kept).
    """
    from . import ops

    run_operation(ops.planar, input, output, origin=origin, point_u=point_u, point_v=point_v,
                  name=name, **_mapped(name, "planar"))


@map_app.command
def spherical(input: Path, output: Path, *, center: Vector | None = None,
              up: Direction = ("0", "1", "0"), seam: float = 0.0, split_seams: bool = True,
              name: str = TCOORDS):
    """Spherical mapping (longitude, latitude), seams split.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    center
        Projection centre (default: the surface's area-weighted centroid).
    up
        Polar axis: x, y, z, -x, -y, -z (write --up=-z) or three numbers.
    seam
        Longitude in degrees where u wraps (180 for an Earth image on a z-up globe).
    split_seams
        Split points at the u wrap and the poles.
    name
        Name of the texture-coordinate array (other UV sets are kept).
    """
    from . import ops

    run_operation(ops.spherical, input, output, center=center, up=_direction(up, "up"),
                  seam=seam, split_seams=split_seams, name=name, **_mapped(name, "spherical"))


@map_app.command
def cylindrical(input: Path, output: Path, *, center: Vector | None = None,
                axis: Direction = ("0", "1", "0"), seam: float = 0.0, split_seams: bool = True,
                name: str = TCOORDS):
    """Cylindrical mapping, seams split.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    center
        A point on the axis (default: the surface's area-weighted centroid).
    axis
        Cylinder axis: x, y, z, -x, -y, -z (write --axis=-z) or three numbers.
    seam
        Longitude in degrees where u wraps.
    split_seams
        Split points at the u wrap and on the axis.
    name
        Name of the texture-coordinate array (other UV sets are kept).
    """
    from . import ops

    run_operation(ops.cylindrical, input, output, center=center, axis=_direction(axis, "axis"),
                  seam=seam, split_seams=split_seams, name=name, **_mapped(name, "cylindrical"))


@map_app.command
def cube(input: Path, output: Path, *, layout: Literal[CUBE_LAYOUTS] = "cross",
         center: Vector | None = None, size: float | None = None, name: str = TCOORDS):
    """Cube mapping: a 4x3 cross, or every face over the whole image.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    layout
        Where the faces go in texture space.
    center
        Cube centre (default: bounding-box centre).
    size
        Cube edge length (default: the largest extent).
    name
        Name of the texture-coordinate array (other UV sets are kept).
    """
    from . import ops

    run_operation(ops.cube, input, output, layout=layout, center=center, size=size, name=name,
                  **_mapped(name, "cube"))


@map_app.command
def atlas(input: Path, output: Path, *,
          option: Annotated[list[str] | None, Parameter(name=["--option", "-o"])] = None,
          repair: bool = False, unmirror: bool = True, name: str = TCOORDS):
    """Automatic xatlas atlas, no chart mirrored; pass chart/pack options as -o NAME=VALUE.

    Writes the chart of every cell as "Chart Ids" and the texture size the charts
    were packed for (square texels) as the field data "Atlas Size".

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    option
        xatlas option as NAME=VALUE (for example -o padding=2 -o max_cost=4).
    repair
        Cut non-manifold edges and vertices apart before unwrapping.
    unmirror
        Flip the charts xatlas's packer mirrored (--no-unmirror keeps its layout).
    name
        Name of the texture-coordinate array (other UV sets are kept).
    """
    from . import ops
    from .atlas import parse_atlas_options

    try:
        options = parse_atlas_options(option or [])
    except ValueError as error:
        _fail(error)
    run_operation(ops.atlas, input, output, repair=repair, unmirror=unmirror, name=name,
                  **_mapped(name, "atlas"), **options)


def _mapped(name, mapping):
    """What a mapping command makes: texture coordinates named ``name``."""
    return {"products": [("tcoords", name)], "command": f"map {mapping}"}


@map_app.command
def flatten(input: Path, output: Path, *, method: Literal[FLATTEN_METHODS] = "lscm",
            name: str = TCOORDS):
    """One chart for a disc-like surface (one boundary loop), by PyMeshLab: no seams.

    Needs PyMeshLab: pip install 'pvtexmap[meshlab]'.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    method
        lscm keeps angles best; harmonic pins the boundary to a circle.
    name
        Name of the texture-coordinate array (other UV sets are kept).
    """
    from . import ops

    run_operation(ops.flatten, input, output, method=method, name=name,
                  **_mapped(name, "flatten"))


@app.command
def tangents(input: Path, output: Path, *, split: bool = True, tcoords: str | None = None):
    """MikkTSpace tangent frames from the mesh's texture coordinates.

    Writes "Tangents" (active), "Bitangents" and "Tangent Handedness"; a mesh
    without normals gets seam-aware smooth normals first. .glb/.gltf keep the
    frames (TANGENT); .obj, .stl and .ply cannot, and are refused.

    Parameters
    ----------
    input
        Mesh file to read (it needs texture coordinates).
    output
        Mesh file to write.
    split
        Split points at mirror lines of the UV layout, where corners need
        different frames.
    tcoords
        The texture-coordinate set to use (default: the active one).
    """
    from . import ops

    run_operation(ops.tangents, input, output, split=split, tcoords=tcoords,
                  products=[("tangents", TANGENTS), ("tangents", HANDEDNESS)])


@app.command
def sample(input: Path, image: Path, output: Path, *,
           method: Literal[METHODS] = "bilinear", wrap: Literal[WRAPS] = "repeat",
           name: str = TEXTURE_COLORS, tcoords: str | None = None):
    """Texture colours at the points, written as the active point scalars.

    Parameters
    ----------
    input
        Mesh file to read (it needs texture coordinates).
    image
        Texture image (PNG, 16-bit PNG, JPEG, ...).
    output
        Mesh file to write.
    method
        Texture filter.
    wrap
        What lies outside the [0, 1] texture square.
    name
        Name of the colour array.
    tcoords
        The texture-coordinate set to sample at (default: the active one).
    """
    from . import ops

    run_operation(ops.sample, input, output, texture=image, method=method, wrap=wrap, name=name,
                  tcoords=tcoords, products=[(None, name)])


@app.command
def normalmap(input: Path, map: Path, output: Path, *, strength: float = 1.0,
              convention: Literal[CONVENTIONS] = "opengl",
              method: Literal[METHODS] = "bilinear",
              wrap: Literal[WRAPS] = "repeat", tcoords: str | None = None):
    """Perturb the point normals with a tangent-space normal map image.

    Writes the perturbed normals as the active "Normals" and keeps the input
    normals as "Geometric Normals"; tangents are computed first when the mesh
    has none. The map is sampled at the points: detail finer than the mesh
    shows only when the mesh is subdivided first (or when rendered on the GPU).

    Parameters
    ----------
    input
        Mesh file to read (it needs texture coordinates).
    map
        Normal-map image (PNG, 16-bit PNG, JPEG, ...).
    output
        Mesh file to write.
    strength
        Scale of the map's slopes (0 keeps the geometric normals).
    convention
        opengl: green up (glTF, Blender); directx: green down.
    method
        Texture filter.
    wrap
        What lies outside the [0, 1] texture square.
    tcoords
        The texture-coordinate set the map is laid out in (default: the active one).
    """
    from . import ops

    run_operation(ops.apply_normal_map, input, output, texture=map, strength=strength,
                  convention=convention, method=method, wrap=wrap, tcoords=tcoords,
                  products=[("normals", NORMALS)], command="normalmap")


@app.command
def normals(input: Path, output: Path):
    """Smooth point normals with no shading seam where points are split.

    Angle-weighted normals of the mesh welded by position (through
    vtkOriginalPointIds where present), so both sides of a UV seam get one
    normal; compute_normals() on a split mesh shades the seam.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    """
    from . import ops

    run_operation(ops.normals, input, output, products=[("normals", NORMALS)])


@app.command
def weld(input: Path, output: Path):
    """Merge points whose position, normal and texture coordinates all agree.

    Undoes splits that changed nothing, such as a file that gives every face
    corner its own vertex; real UV seams stay split.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    """
    from . import ops

    run_operation(ops.weld, input, output)


@app.command
def convert(input: Path, output: Path, *, texture: Path | None = None,
            normal_map: Path | None = None, scalars: str | None = None,
            cmap: str | None = None, clim: tuple[float, float] | None = None,
            tcoords: str | None = None):
    """Convert between mesh formats, textures included (.glb, .gltf, .obj + .mtl).

    A textured input keeps its materials and images unless --texture,
    --normal-map or --scalars give new ones. Textured outputs are written by
    pvtexmap (glTF with tangents, OBJ with usemtl and map_Kd/norm); others by
    PyVista, without images.

    Parameters
    ----------
    input
        Mesh file to read (any format PyVista reads, or .glb/.gltf/.obj with
        their materials).
    output
        File to write; .glb, .gltf or .obj keep the textures.
    texture
        Base-colour image for the whole mesh.
    normal_map
        Tangent-space normal map (tangents are computed when the mesh has none).
    scalars
        Colour by this point array instead: the colour map becomes a texture, so
        every viewer shows PyVista's colours.
    cmap
        Colour map of --scalars (a matplotlib name; default PyVista's).
    clim
        Scalar range of the colour map (default: the scalars' range).
    tcoords
        The texture-coordinate set to write (default: the active one).
    """
    import pyvista as pv

    mesh, materials = _read(input)
    _write(mesh, output, materials=materials, command="convert", texture=texture,
           normal_map=normal_map, scalars=scalars,
           cmap=(cmap or pv.global_theme.cmap) if scalars is not None else None, clim=clim,
           tcoords=tcoords)


# the views of `pvtexmap show`: the direction from the mesh to the camera, and the up
# PyVista's view_isometric, view_xy, view_xz and view_yz give it
_VIEWS = {"iso": ((1.0, 1.0, 1.0), (0.0, 0.0, 1.0)), "xy": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
          "xz": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)), "yz": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0))}
VIEWS = (*_VIEWS, *(f"-{view}" for view in _VIEWS))
# the up of a file: glTF's is +y by its specification, and OBJ exporters (Blender's,
# Maya's) write +y up too; other formats say nothing, and PyVista shows +z up
_FILE_UP = {".glb": "y", ".gltf": "y", ".obj": "y"}


def _shown_scalars(mesh, scalars, cmap, *, active):
    """The array `pvtexmap show` colours the mesh by (--scalars, else with ``active`` its
    active scalars) and whether it holds RGB(A) colours, or (None, False)."""
    from .meshdata import active_scalars_name, array_names

    name = scalars or (active_scalars_name(mesh) if active else None)
    if name is None:
        if cmap is not None:
            _fail("--cmap colours the --scalars array; name it with --scalars NAME")
        return None, False
    point, cell = array_names(mesh)
    if name not in point + cell:
        _fail(f"the mesh has no point or cell array {name!r}; it has "
              f"{', '.join(map(repr, point + cell)) or 'none'}")
    values = mesh.point_data[name] if name in point else mesh.cell_data[name]
    rgb = values.dtype == "uint8" and values.ndim == 2 and values.shape[1] in (3, 4)
    if rgb and cmap is not None:
        _fail(f"{name!r} holds RGB colours, shown as they are; --cmap colours a scalar array")
    return name, rgb


@app.command
def show(input: Path, screenshot: Path, *, texture: Path | None = None,
         normal_map: Path | None = None, scalars: str | None = None, cmap: str | None = None,
         view: Annotated[Literal[VIEWS], Parameter(allow_leading_hyphen=True)] = "iso",
         up: Annotated[list[str] | None, Parameter(consume_multiple=True, negative="")] = None,
         zoom: float = 1.0, background: str | None = None,
         window_size: tuple[int, int] = (1024, 768), save_camera: Path | None = None):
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
        The direction that points up in the picture: x, y, z, -x, -y, -z (write
        --up=-z) or three numbers. Default: the file's own, +y for glTF and OBJ,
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
    import numpy as np
    import pyvista as pv

    from ._checks import as_direction
    from .camerafile import save_camera as write_camera
    from .plotting import add_textured_mesh
    from .textured import Material

    if not (np.isfinite(zoom) and zoom > 0):
        _fail(f"--zoom must be a positive number, got {zoom}")
    try:
        colour = None if background is None else pv.Color(background)
    except ValueError:
        _fail(f"--background takes a colour name (white) or hex (#336699), got {background!r}")
    mesh, materials = _read(input)
    if scalars is not None and (texture is not None or normal_map is not None):
        _fail("--scalars colours the mesh by an array; leave out --texture and --normal-map")
    # a mesh without materials shows its active scalars, as PyVista's plot() does
    name, rgb = _shown_scalars(mesh, scalars, cmap, active=materials is None and texture is None
                               and normal_map is None)
    if texture is not None or normal_map is not None or materials is None:
        materials = [Material("material", texture=texture, normal_map=normal_map)]
        mesh.cell_data.pop(MATERIAL_IDS, None)
    direction, view_up = (np.array(v) for v in _VIEWS[view.lstrip("-")])
    direction = -direction if view.startswith("-") else direction
    try:
        chosen = as_direction(_FILE_UP.get(input.suffix.lower(), "z") if up is None
                              else _direction(up, "up"), "up")
    except ValueError as error:
        _fail(_advice(error, {"up": up}))
    if np.linalg.norm(np.cross(chosen, direction / np.linalg.norm(direction))) < 1e-6:
        if up is not None:
            _fail(f"--up {' '.join(up)} is the direction --view {view} looks along; choose "
                  "another --up")
        chosen = view_up
    try:
        plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
        if colour is not None:
            plotter.set_background(colour)
        if name is not None:
            plotter.add_mesh(mesh, scalars=name, rgb=rgb, cmap=cmap, smooth_shading=True)
        else:
            add_textured_mesh(plotter, (mesh, materials))
        plotter.view_vector(direction, viewup=chosen)
        plotter.camera.zoom(zoom)
        if save_camera is not None:
            write_camera(save_camera, plotter)
        plotter.screenshot(screenshot)
        plotter.close()
    except (ValueError, TypeError) as error:
        _fail(_advice(error, {"texture": 1, "normal_map": 1, "cmap": cmap}))
    print(f"wrote {screenshot}" + (f" and {save_camera}" if save_camera is not None else ""))


@app.command
def quality(input: Path, output: Path | None = None, *, size: tuple[int, int] | None = None,
            tcoords: str | None = None):
    """Judge the UV layout: print distortion, mirrored and overlapping triangles, coverage.

    With OUTPUT, also write the mesh with the per-cell arrays "UV Angle
    Distortion", "UV Area Distortion", "UV Mirrored" (and "Texel Density").

    Parameters
    ----------
    input
        Mesh file to read (it needs texture coordinates).
    output
        Mesh file to write the per-cell arrays to.
    size
        Texture width and height in texels: adds the texel density and measures
        the angle distortion in texels.
    tcoords
        The texture-coordinate set to judge (default: the active one).
    """
    from . import ops

    mesh, materials = _read(input)
    try:
        summary = mesh.texmap.uv_quality(size=size, tcoords=tcoords)
    except (ValueError, TypeError) as error:
        _fail(_advice(error, {"size": size, "tcoords": tcoords}))
    print(summary)
    if output is not None:
        made = DISTORTION_ARRAYS if size is not None else DISTORTION_ARRAYS[:-1]
        _apply(ops.distortion, mesh, output, materials=materials, size=size, tcoords=tcoords,
               products=[("cells", name) for name in made], command="quality")


@app.command
def decimate(input: Path, output: Path, *, target_reduction: float = 0.9,
             quality_threshold: float = 0.3, texture_weight: float = 1.0,
             preserve_boundary: bool = False, optimal_placement: bool = True,
             tcoords: str | None = None):
    """Decimate by quadric edge collapse, keeping the texture coordinates and seams
    (PyMeshLab's texture-aware collapse) when INPUT has them.

    Texture-aware decimation needs PyMeshLab: pip install 'pvtexmap[meshlab]'. A mesh
    without texture coordinates gets VTK's quadric decimation (the low mesh of a bake:
    decimate, then map atlas), which takes --target-reduction only.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    target_reduction
        Share of the triangles to remove (0.9 keeps a tenth).
    quality_threshold
        Penalty on collapses that make thin triangles (0..1).
    texture_weight
        Weight of the texture-coordinate error against the geometric one.
    preserve_boundary
        Keep the boundary edges in place.
    optimal_placement
        Move points where the error is least (--no-optimal-placement keeps input points).
    tcoords
        The texture-coordinate set to keep (default: the active one).
    """
    from . import ops

    mesh, materials = _read(input)
    textured = tcoords is not None or mesh.active_texture_coordinates is not None
    _apply(ops.decimate, mesh, output, materials=materials, target_reduction=target_reduction,
           quality_threshold=quality_threshold, texture_weight=texture_weight,
           preserve_boundary=preserve_boundary, optimal_placement=optimal_placement,
           tcoords=tcoords, products=[("tcoords", tcoords or TCOORDS)] if textured else [])


@app.command
def demo(*, out: Path = Path("pvtexmap-demo")):
    """Map built-in meshes with a procedural checker texture and render PNGs offscreen.

    Parameters
    ----------
    out
        Folder for the pictures.
    """
    from .demo import run

    if _settings["quiet"]:
        written = run(out)
    else:
        with ProgressBar("demo") as bar:
            written = run(out, progress=bar)
    for path in written:
        print(f"wrote {path}")


@app.meta.default
def _launcher(*tokens: Annotated[str, Parameter(show=False, allow_leading_hyphen=True)],
              quiet: Annotated[bool, Parameter(negative="")] = False,
              search_path: Annotated[list[Path] | None,
                                     Parameter(consume_multiple=False, negative="")] = None,
              allow_outside: Annotated[bool, Parameter(negative="")] = False,
              max_pixels: int = MAX_PIXELS):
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


bake_app = App(name="bake", help="Bake textures from meshes: normal maps and arrays, as PNG.")
app.command(bake_app)


def run_bake(operation, input, output, *, bits=8, grey_range=None, **options):
    """Read ``input``, run an ``ops`` bake with a progress bar, write its image as a PNG
    (8- or 16-bit; float images scaled from ``grey_range``, default their range)."""
    import numpy as np

    from .bake import BakeWarning, scale_to_unorm
    from .imagedata import write_image

    mesh, _ = _read(input)
    try:
        with _warnings_printed(BakeWarning):
            if _settings["quiet"]:
                result = operation(mesh, **options)
            else:
                with ProgressBar(operation.__name__) as bar:
                    result = operation(mesh, progress=bar, **options)
        image = result.image if hasattr(result, "image") else next(iter(result.images.values()))
        if image.dtype not in (np.uint8, np.uint16):  # uint8/uint16 images are written as they are
            image = scale_to_unorm(image, np.uint16 if bits == 16 else np.uint8,
                                   clim=grey_range, mask=result.mask)
        write_image(image, output)
    except (ValueError, TypeError) as error:
        _fail(_advice(error, options))
    height, width = image.shape[:2]
    print(f"wrote {output} ({width} x {height}, {image.dtype.itemsize * 8}-bit)")


@bake_app.command
def normals(low: Path, high: Path, output: Path, *, size: int = 1024,
            bits: Literal[8, 16] = 8, max_distance: float | None = None,
            space: Literal[SPACES] = "tangent", convention: Literal[CONVENTIONS] = "opengl",
            padding: int = 4, check_memory: bool = True):
    """Bake HIGH's normals into a normal map on LOW's texture coordinates.

    Parameters
    ----------
    low
        Mesh file with texture coordinates (tangents are computed when it has none).
    high
        The detailed mesh file.
    output
        PNG to write.
    size
        Width and height of the map in texels.
    bits
        8- or 16-bit PNG.
    max_distance
        How far the rays look either way (default: 5% of HIGH's diagonal).
    space
        tangent or object space.
    convention
        opengl: green up; directx: green down.
    padding
        Rings of texels baked around every chart.
    check_memory
        Refuse a bake whose estimated peak memory exceeds the memory available
        (--no-check-memory goes ahead anyway).
    """
    from . import ops

    high_mesh, _ = _read(high)
    run_bake(ops.bake_normal_map, low, output, high=high_mesh, size=size,
             dtype="uint16" if bits == 16 else "uint8", max_distance=max_distance,
             space=space, convention=convention, padding=padding, check_memory=check_memory)


@bake_app.command
def arrays(mesh: Path, output: Path, *, array: str, cmap: str | None = None,
           clim: tuple[float, float] | None = None, source: Path | None = None,
           size: int = 1024, bits: Literal[8, 16] = 8, padding: int = 4,
           max_distance: float | None = None, check_memory: bool = True):
    """Bake one point or cell array of MESH (or of --source) into a PNG on MESH's UVs.

    With --cmap a scalar becomes RGB; otherwise uint8/uint16 arrays (colours)
    are written as they are and other arrays scaled from --clim (default: the
    baked range) to the full range of --bits.

    Parameters
    ----------
    mesh
        Mesh file with texture coordinates.
    output
        PNG to write.
    array
        Name of the point or cell array to bake.
    cmap
        matplotlib colour map for a scalar (for example viridis).
    clim
        Values at the ends of the colour map, or of the grey range.
    source
        Take the values from this mesh or point cloud (its nearest points).
    size
        Width and height of the image in texels.
    bits
        8- or 16-bit PNG (without --cmap).
    padding
        Rings of texels filled around every chart.
    max_distance
        With --source: take no value from further away.
    check_memory
        Refuse a bake whose estimated peak memory exceeds the memory available
        (--no-check-memory goes ahead anyway).
    """
    from . import ops

    source_mesh = None if source is None else _read(source)[0]
    # clim is the colour map's range with --cmap, else the grey range of the PNG
    colour_range, grey_range = (clim, None) if cmap else (None, clim)
    run_bake(ops.bake, mesh, output, bits=bits, grey_range=grey_range, source=source_mesh,
             arrays=[array], size=size, padding=padding, max_distance=max_distance, cmap=cmap,
             clim=colour_range, check_memory=check_memory)


@bake_app.command
def texture(mesh: Path, source: Path, image: Path, output: Path, *, size: int = 1024,
            padding: int = 4, method: Literal[METHODS] = "bilinear",
            wrap: Literal[WRAPS] = "repeat", check_memory: bool = True):
    """Carry IMAGE, the texture of SOURCE, over to MESH's texture coordinates.

    Parameters
    ----------
    mesh
        Mesh file with the new texture coordinates.
    source
        Mesh file with the texture coordinates IMAGE was made for.
    image
        The texture (PNG, 16-bit PNG, JPEG, ...).
    output
        PNG to write.
    size
        Width and height of the new image in texels.
    padding
        Rings of texels filled around every chart.
    method
        Texture filter.
    wrap
        What lies outside the [0, 1] texture square.
    check_memory
        Refuse a bake whose estimated peak memory exceeds the memory available
        (--no-check-memory goes ahead anyway).
    """
    from . import ops

    source_mesh, _ = _read(source)
    run_bake(ops.transfer_texture, mesh, output, source=source_mesh, texture=image, size=size,
             padding=padding, method=method, wrap=wrap, check_memory=check_memory)


Numbers = Annotated[list[float] | None, Parameter(consume_multiple=True)]


def _cli_camera(camera, K, R, t, distortion):
    """The camera of `pvtexmap project`: a camera file, or --K --R --t [--distortion]."""
    import numpy as np

    given = {"--K": K, "--R": R, "--t": t}
    if camera is not None:
        named = [flag for flag, value in {**given, "--distortion": distortion}.items() if value]
        if named:
            _fail(f"give the camera either as --camera FILE or as --K --R --t, not both "
                  f"({', '.join(named)})")
        return camera
    missing = [flag for flag, value in given.items() if not value]
    if missing:
        _fail(f"no camera: give --camera FILE (JSON or YAML, OpenCV's K, R, t) or --K (9 "
              f"numbers), --R (9, or a Rodrigues vector of 3) and --t (3); missing "
              f"{', '.join(missing)}")
    if len(K) != 9 or len(R) not in (3, 9) or len(t) != 3:
        _fail(f"--K takes 9 numbers (row by row), --R 9 or 3, --t 3; got {len(K)}, {len(R)} "
              f"and {len(t)}")
    return (np.reshape(K, (3, 3)), np.reshape(R, (3, 3)) if len(R) == 9 else np.array(R),
            np.array(t)) + ((np.array(distortion),) if distortion else ())


@app.command
def project(mesh: Path, image: Path, output: Path, *, camera: Path | None = None,
            K: Annotated[Numbers, Parameter(name="--K")] = None,
            R: Annotated[Numbers, Parameter(name="--R")] = None,
            t: Annotated[Numbers, Parameter(name="--t")] = None,
            distortion: Numbers = None, name: str = TCOORDS, occlusion: bool = True):
    """Texture coordinates from the calibrated camera that took IMAGE.

    Writes OUTPUT with the texture coordinates of the pixel each point lands
    on and a "Visible" point array (in front of the camera, in the image,
    facing it, not hidden); a .glb, .gltf or .obj OUTPUT carries IMAGE as its
    texture instead of "Visible" (which those formats cannot hold), other
    formats must keep both. OpenCV's conventions: X_cam = R X + t, x right,
    y down, z forward.

    Parameters
    ----------
    mesh
        Mesh file.
    image
        The photo (its size is the camera's image size).
    output
        File to write.
    camera
        JSON or YAML camera file (K, R or rvec, t, optional distortion and
        image_size; what cv2.FileStorage writes is read too).
    K
        Camera matrix, 9 numbers row by row.
    R
        World-to-camera rotation, 9 numbers row by row, or a Rodrigues vector (3).
    t
        World-to-camera translation (3 numbers).
    distortion
        OpenCV's k1 k2 p1 p2 [k3].
    name
        Name of the texture-coordinate array.
    occlusion
        Whether the mesh can hide parts of itself (--no-occlusion: it cannot).
    """
    from . import ops
    from .imagedata import read_image

    chosen = _cli_camera(camera, K, R, t, distortion)
    try:
        photo = read_image(image, name="image")
    except (ValueError, TypeError) as error:
        _fail(error)
    height, width = photo.shape[:2]
    textured = Path(output).suffix.lower() in _TEXTURED
    products = [("tcoords", name)] + ([] if textured else [(None, VISIBLE)])
    run_operation(ops.project, mesh, output, products=products,
                  save_options={"texture": photo} if textured else None, camera=chosen,
                  image_size=(width, height), name=name, occlusion=occlusion)


@bake_app.command
def views(mesh: Path, output: Path, *,
          image: Annotated[list[Path], Parameter(consume_multiple=False)],
          camera: Annotated[list[Path], Parameter(consume_multiple=False)],
          size: int = 2048, padding: int = 4, blend: Literal[BLENDS] = "angle",
          occlusion: bool = True, bits: Literal[8, 16] = 8, check_memory: bool = True):
    """Bake photos from calibrated cameras into a PNG texture on MESH's texture coordinates.

    Give each photo with its camera file, in order: --image a.png --camera a.json
    --image b.png --camera b.json.

    Parameters
    ----------
    mesh
        Mesh file with texture coordinates.
    output
        PNG to write.
    image
        A photo (repeat for each view).
    camera
        Its camera file (JSON or YAML, as for `pvtexmap project`).
    size
        Width and height of the texture in texels.
    padding
        Rings of texels filled around every chart.
    blend
        angle: views weighted by how squarely they see the surface; best: the best one.
    occlusion
        Whether the mesh can hide parts of itself.
    bits
        8- or 16-bit PNG (for float photos).
    check_memory
        Refuse a bake whose estimated peak memory exceeds the memory available
        (--no-check-memory goes ahead anyway).
    """
    from . import ops

    if len(image) != len(camera):
        _fail(f"give one --camera per --image (got {len(image)} images and {len(camera)} "
              "cameras)")
    run_bake(ops.bake_views, mesh, output, bits=bits, views=list(zip(image, camera)),
             size=size, padding=padding, blend=blend, occlusion=occlusion,
             check_memory=check_memory)


def main(argv=None):
    """Run the command line on ``argv`` (``sys.argv[1:]`` by default).

    Returns normally when a command succeeds (so it can be called from Python);
    input errors exit with status 2 and a one-line message, a file that cannot be
    read among them, whichever command meets it. ``--quiet``, given anywhere,
    hides the progress bar.
    """
    try:
        app.meta(argv, result_action="return_none")
    except FileFormatError as error:  # a file met outside the commands' own checks
        _fail(_advice(error, {}))
    finally:
        _settings.update(quiet=False, read={})


__all__ = ["app", "main"]
