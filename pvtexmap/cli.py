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
from .names import CONVENTIONS, CUBE_LAYOUTS, METHODS, SPACES, WRAPS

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

    options = {}
    for item in option or []:
        key, sep, value = item.partition("=")
        if not sep:
            _fail(f"atlas option {item!r} must look like NAME=VALUE")
        options[key] = _literal(value)
    run_operation(ops.atlas, input, output, **options)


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


bake_app = App(name="bake", help="Bake textures from meshes: normal maps and arrays, as PNG.")
app.command(bake_app)


def run_bake(operation, input, output, *, bits=8, grey_range=None, **options):
    """Read ``input``, run an ``ops`` bake with a progress bar, write its image as a PNG."""
    import warnings

    import numpy as np

    from .bake import scale_to_unorm
    from .imagedata import write_png
    from .bake import BakeWarning

    mesh = _read(input)
    try:
        with ProgressBar(operation.__name__) as bar, warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", BakeWarning)
            result = operation(mesh, progress=bar, **options)
        image = result.image if hasattr(result, "image") else next(iter(result.images.values()))
        if image.dtype not in (np.uint8, np.uint16):  # uint8/uint16 images are written as they are
            image = scale_to_unorm(image, np.uint16 if bits == 16 else np.uint8,
                                   clim=grey_range, mask=result.mask)
    except (ValueError, TypeError) as error:
        _fail(str(error))
    for warning in caught:
        print(f"pvtexmap: warning: {warning.message}", file=sys.stderr)
    try:
        write_png(output, image)
    except (ValueError, TypeError) as error:
        _fail(str(error))
    height, width = image.shape[:2]
    print(f"wrote {output} ({width} x {height}, {image.dtype.itemsize * 8}-bit)")


@bake_app.command
def normals(low: Path, high: Path, output: Path, *, size: int = 1024,
            bits: Literal[8, 16] = 8, max_distance: float | None = None,
            space: Literal[SPACES] = "tangent", convention: Literal[CONVENTIONS] = "opengl",
            padding: int = 4):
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
    """
    from . import ops

    high_mesh = _read(high)
    run_bake(ops.bake_normal_map, low, output, high=high_mesh, size=size,
             dtype="uint16" if bits == 16 else "uint8", max_distance=max_distance,
             space=space, convention=convention, padding=padding)


@bake_app.command
def arrays(mesh: Path, output: Path, *, array: str, cmap: str | None = None,
           clim: tuple[float, float] | None = None, source: Path | None = None,
           size: int = 1024, bits: Literal[8, 16] = 8, padding: int = 4,
           max_distance: float | None = None):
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
    """
    from . import ops

    source_mesh = None if source is None else _read(source)
    # clim is the colour map's range with --cmap, else the grey range of the PNG
    colour_range, grey_range = (clim, None) if cmap else (None, clim)
    run_bake(ops.bake, mesh, output, bits=bits, grey_range=grey_range, source=source_mesh,
             arrays=[array], size=size, padding=padding, max_distance=max_distance, cmap=cmap,
             clim=colour_range)


@bake_app.command
def texture(mesh: Path, source: Path, image: Path, output: Path, *, size: int = 1024,
            padding: int = 4, method: Literal[METHODS] = "bilinear",
            wrap: Literal[WRAPS] = "repeat"):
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
    """
    from . import ops

    source_mesh = _read(source)
    run_bake(ops.transfer_texture, mesh, output, source=source_mesh, texture=image, size=size,
             padding=padding, method=method, wrap=wrap)


def main(argv=None):
    """Run the command line on ``argv`` (``sys.argv[1:]`` by default).

    Returns normally when a command succeeds (so it can be called from Python);
    input errors exit with status 2 and a one-line message.
    """
    app(argv, result_action="return_none")


__all__ = ["app", "main"]
