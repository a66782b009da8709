"""The ``pvtexmap`` command line (cyclopts).

``pvtexmap map {planar,spherical,cylindrical,cube,atlas} IN OUT`` maps any mesh
file PyVista reads and writes; ``pvtexmap demo`` renders the built-in demo.
Errors in the input print one line and exit with status 2.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Literal

from cyclopts import App, Parameter

from ._progress import ProgressBar
from .names import CONVENTIONS, CUBE_LAYOUTS, METHODS, WRAPS

Vector = tuple[float, float, float]

app = App(name="pvtexmap", help="Texture coordinates, tangent frames and normal maps for meshes.")
map_app = App(name="map", help="Add texture coordinates to a mesh file: IN -> OUT.")
app.command(map_app)


def _fail(message):
    print(f"pvtexmap: error: {message}", file=sys.stderr)
    sys.exit(2)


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
    import pyvista as pv

    mesh = _read(input)
    try:
        with ProgressBar(operation.__name__) as bar:
            result = pv.wrap(operation(mesh, progress=bar, **options))
    except (ValueError, TypeError) as error:
        _fail(str(error))
    try:
        result.save(output)
    except Exception as error:  # writers raise many types; say which file failed
        _fail(f"cannot write {str(output)!r}: {error}")
    print(f"wrote {output} ({result.n_points} points, {result.n_cells} cells)")


@map_app.command
def planar(input: Path, output: Path, *, origin: Vector | None = None,
           point_u: Vector | None = None, point_v: Vector | None = None):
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
    """
    from . import ops

    run_operation(ops.planar, input, output, origin=origin, point_u=point_u, point_v=point_v)


@map_app.command
def spherical(input: Path, output: Path, *, center: Vector | None = None,
              up: Vector = (0.0, 1.0, 0.0), split_seams: bool = True):
    """Spherical mapping (the seed formula), seams split.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    center
        Projection centre (default: bounding-box centre).
    up
        Polar axis.
    split_seams
        Split points at the u wrap and the poles.
    """
    from . import ops

    run_operation(ops.spherical, input, output, center=center, up=up, split_seams=split_seams)


@map_app.command
def cylindrical(input: Path, output: Path, *, center: Vector | None = None,
                axis: Vector = (0.0, 1.0, 0.0), split_seams: bool = True):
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
        Cylinder axis.
    split_seams
        Split points at the u wrap and on the axis.
    """
    from . import ops

    run_operation(ops.cylindrical, input, output, center=center, axis=axis,
                  split_seams=split_seams)


@map_app.command
def cube(input: Path, output: Path, *, layout: Literal[CUBE_LAYOUTS] = "cross",
         center: Vector | None = None, size: float | None = None):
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
    """
    from . import ops

    run_operation(ops.cube, input, output, layout=layout, center=center, size=size)


@map_app.command
def atlas(input: Path, output: Path, *,
          option: Annotated[list[str] | None, Parameter(name=["--option", "-o"])] = None):
    """Automatic xatlas atlas; pass chart/pack options as -o NAME=VALUE.

    Parameters
    ----------
    input
        Mesh file to read.
    output
        Mesh file to write.
    option
        xatlas option as NAME=VALUE (for example -o padding=2 -o max_cost=4).
    """
    from . import ops
    from .atlas import parse_atlas_options

    try:
        options = parse_atlas_options(option or [])
    except ValueError as error:
        _fail(str(error))
    run_operation(ops.atlas, input, output, **options)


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
def normalmap(input: Path, map: Path, output: Path, *, strength: float = 1.0,
              convention: Literal[CONVENTIONS] = "opengl",
              method: Literal[METHODS] = "bilinear",
              wrap: Literal[WRAPS] = "repeat"):
    """Perturb the point normals with a tangent-space normal map image.

    Writes the perturbed normals as the active "Normals" and keeps the input
    normals as "Geometric Normals"; tangents are computed first when the mesh
    has none.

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
def demo(*, out: Path = Path("pvtexmap-demo")):
    """Map built-in meshes with a procedural checker texture and render PNGs offscreen.

    Parameters
    ----------
    out
        Folder for the pictures.
    """
    import pyvista as pv

    from .demo import run

    pv.OFF_SCREEN = True
    with ProgressBar("demo") as bar:
        written = run(out, progress=bar)
    for path in written:
        print(f"wrote {path}")


def main(argv=None):
    """Run the command line on ``argv`` (``sys.argv[1:]`` by default).

    Returns normally when a command succeeds (so it can be called from Python);
    input errors exit with status 2 and a one-line message.
    """
    app(argv, result_action="return_none")


__all__ = ["app", "main"]
