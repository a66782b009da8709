"""The ``pvtexmap`` command line (cyclopts).

``pvtexmap map {planar,spherical,cylindrical,cube,atlas,flatten} IN OUT`` maps
any mesh file PyVista reads and writes; ``pvtexmap tangents``, ``sample``,
``normalmap``, ``quality`` and ``decimate`` work on mapped meshes; ``pvtexmap
demo`` renders the built-in demo. Every command shows a progress bar on stderr (``--quiet`` hides it).
Errors print one line of advice, in command-line terms, and exit with
status 2.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Annotated, Literal

from cyclopts import App, Parameter

from ._progress import ProgressBar
from .names import (CLI_ADVICE, CONVENTIONS, CUBE_LAYOUTS, FLATTEN_METHODS, METHODS, TCOORDS,
                    TEXTURE_COLORS, WRAPS)

Vector = tuple[float, float, float]
# an axis name (x, y, z, -x, ...) or three numbers; a leading minus needs --up=-z
Direction = Annotated[list[str], Parameter(consume_multiple=True)]

app = App(name="pvtexmap", help="Texture coordinates, tangent frames and normal maps for meshes.")
map_app = App(name="map", help="Add texture coordinates to a mesh file: IN -> OUT.")
app.command(map_app)

_settings = {"quiet": False}  # set by the --quiet flag of every command (see main)


def _fail(message):
    print(f"pvtexmap: error: {message}", file=sys.stderr)
    sys.exit(2)


# option names that are also plain words: only taken for options where the message
# says something of them ("up must be", "unknown method")
_PLAIN_WORDS = {"up", "axis", "center", "size", "name", "method", "wrap", "layout", "split"}


def _advice(message, options):
    """An error message of the Python API said in command-line terms.

    The "call mesh.texmap.X() first" advice becomes the command to run
    (:data:`pvtexmap.names.CLI_ADVICE`), and the command's keywords named in
    the message become its options (``point_u`` -> ``--point-u``).
    """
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


def _read(path):
    import pyvista as pv

    path = Path(path)
    if not path.is_file():
        _fail(f"input file {str(path)!r} does not exist")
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
    return mesh


def run_operation(operation, input, output, **options):
    """Read ``input``, apply an ``pvtexmap.ops`` function with a progress bar, write ``output``."""
    _apply(operation, _read(input), output, **options)


def _apply(operation, mesh, output, **options):
    """Apply an ``pvtexmap.ops`` function to a mesh read with a progress bar, write ``output``."""
    import pyvista as pv

    try:
        if _settings["quiet"]:
            result = pv.wrap(operation(mesh, **options))
        else:
            with ProgressBar(operation.__name__) as bar:
                result = pv.wrap(operation(mesh, progress=bar, **options))
    except (ValueError, TypeError, ImportError) as error:
        _fail(_advice(str(error), options))
    try:
        result.save(output)
    except Exception as error:  # writers raise many types; say which file failed
        _fail(f"cannot write {str(output)!r}: {error}")
    print(f"wrote {output} ({result.n_points} points, {result.n_cells} cells)")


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
                  name=name)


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
        Projection centre (default: bounding-box centre).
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
                  seam=seam, split_seams=split_seams, name=name)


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
        A point on the axis (default: bounding-box centre).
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
                  seam=seam, split_seams=split_seams, name=name)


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

    run_operation(ops.cube, input, output, layout=layout, center=center, size=size, name=name)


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

    options = {}
    for item in option or []:
        key, sep, value = item.partition("=")
        if not sep:
            _fail(f"--option {item!r} must look like NAME=VALUE")
        options[key] = _literal(value)
    run_operation(ops.atlas, input, output, repair=repair, unmirror=unmirror, name=name,
                  **options)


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

    run_operation(ops.flatten, input, output, method=method, name=name)


def _literal(text):
    """'2' -> 2, '0.5' -> 0.5, 'true' -> True, anything else stays text."""
    lowered = text.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


@app.command
def tangents(input: Path, output: Path, *, split: bool = True):
    """MikkTSpace tangent frames from the mesh's texture coordinates.

    Writes "Tangents" (active), "Bitangents" and "Tangent Handedness"; a mesh
    without normals gets smooth normals first.

    Parameters
    ----------
    input
        Mesh file to read (it needs texture coordinates).
    output
        Mesh file to write.
    split
        Split points at mirror lines of the UV layout, where corners need
        different frames.
    """
    from . import ops

    run_operation(ops.tangents, input, output, split=split)


@app.command
def sample(input: Path, image: Path, output: Path, *,
           method: Literal[METHODS] = "bilinear", wrap: Literal[WRAPS] = "repeat",
           name: str = TEXTURE_COLORS):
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
    """
    from . import ops

    run_operation(ops.sample, input, output, texture=image, method=method, wrap=wrap, name=name)


@app.command
def normalmap(input: Path, map: Path, output: Path, *, strength: float = 1.0,
              convention: Literal[CONVENTIONS] = "opengl",
              method: Literal[METHODS] = "bilinear",
              wrap: Literal[WRAPS] = "repeat"):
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
    """
    from . import ops

    run_operation(ops.apply_normal_map, input, output, texture=map, strength=strength,
                  convention=convention, method=method, wrap=wrap)


@app.command
def quality(input: Path, output: Path | None = None, *, size: tuple[int, int] | None = None):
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
    """
    from . import ops

    mesh = _read(input)
    try:
        summary = mesh.texmap.uv_quality(size=size)
    except (ValueError, TypeError) as error:
        _fail(_advice(str(error), {"size": size}))
    print(summary)
    if output is not None:
        _apply(ops.distortion, mesh, output, size=size)


@app.command
def decimate(input: Path, output: Path, *, target_reduction: float = 0.9,
             quality_threshold: float = 0.3, texture_weight: float = 1.0,
             preserve_boundary: bool = False, optimal_placement: bool = True):
    """Decimate and keep the texture coordinates and seams (PyMeshLab's texture-aware
    quadric edge collapse).

    Needs PyMeshLab: pip install 'pvtexmap[meshlab]'.

    Parameters
    ----------
    input
        Mesh file to read (it needs texture coordinates).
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
    """
    from . import ops

    run_operation(ops.decimate, input, output, target_reduction=target_reduction,
                  quality_threshold=quality_threshold, texture_weight=texture_weight,
                  preserve_boundary=preserve_boundary, optimal_placement=optimal_placement)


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
              quiet: Annotated[bool, Parameter(negative="")] = False):
    """Texture coordinates, tangent frames and normal maps for meshes.

    Parameters
    ----------
    quiet
        Show no progress bar.
    """
    _settings["quiet"] = quiet
    app(tokens)


def main(argv=None):
    """Run the command line on ``argv`` (``sys.argv[1:]`` by default).

    Returns normally when a command succeeds (so it can be called from Python);
    input errors exit with status 2 and a one-line message. ``--quiet``, given
    anywhere, hides the progress bar.
    """
    try:
        app.meta(argv, result_action="return_none")
    finally:
        _settings["quiet"] = False


__all__ = ["app", "main"]
