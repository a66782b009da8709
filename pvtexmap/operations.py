"""The operation table: every operation of pvtexmap, declared once.

An entry names the :mod:`pvtexmap.ops` function, its options (each with its
kind, default, one-line doc and what None means), what it makes, its name on
each front end and how it runs on a mesh split across MPI processes. The VTK
filters' ``SetX``/``GetX`` methods, the ParaView properties, the command
line's parameters and help, and the Parameters sections of the accessor's and
the filters' docstrings are made from it, and ``tests/test_parity.py`` holds
every front end to it. Plain Python: no numpy, VTK or PyVista here, so the
command line can build its help without loading them.

Kinds of option (:data:`KINDS`), and what each front end makes of one:

- ``vector``: three numbers (a point); ``SetX(x, y, z)``, ``--x X Y Z``;
- ``direction``: three numbers or an axis name ("x", "-z", ...);
- ``number``, ``count``: a float, an int; ``flag``: True or False
  (``XOn``/``XOff``, ``--x/--no-x``); ``choice``: one of ``choices``;
- ``name``: the name of an array the operation writes; ``array``: of one it
  reads (None: the active one); ``arrays``: several;
- ``size``: an int or a (width, height) pair of texels; ``pair``: two numbers;
  ``bounds``: six, a box as VTK's bounds (xmin, xmax, ymin, ymax, zmin, zmax);
- ``image``: an image file, array, ``pyvista.Texture`` or ``vtkImageData``;
- ``mesh``: a second mesh (the filters' input port 1); ``camera``; ``views``:
  (image, camera) pairs; ``materials``; ``cmap``: a colour map name or table;
  ``path``: a file to write; ``mapping``: options passed through by name;
  ``padding``: a bake's rings of texels around its charts, or "fill".
"""

from __future__ import annotations

import importlib
import textwrap
from dataclasses import dataclass, replace

from .names import (AMBIENT_OCCLUSION, ATLAS_METHODS, ATLAS_SIZE, AXIS_NAMES, BAKE_DTYPES,
                    BAKE_MASK, BITANGENTS, BLENDS, CHART_IDS, CLOSEST_POINTS, CONVENTIONS,
                    CUBE_LAYOUTS, CURVATURE, CURVATURES, DEFAULT_CMAP, DISTANCE, DISTORTION_ARRAYS,
                    FLATTEN_METHODS, GEOMETRIC_NORMALS, HANDEDNESS, HEIGHT, ID_MAP, METHODS,
                    NORMALS, NORMAL_MAP, POSITION, PROBE_ARRAYS, SPACES, SURFACE_HITS, TANGENTS,
                    TCOORDS, TEXTURE, TEXTURE_COLORS, THICKNESS, UNITS, VISIBLE, WRAPS)

# compressed glTF is for Python, VTK and the command line (ParaView's Python has no
# DracoPy, meshoptimizer or pyktx)
_COMPRESSED = ("python", "vtk", "cli")
KINDS = ("vector", "direction", "number", "count", "flag", "choice", "name", "array", "arrays",
         "size", "pair", "bounds", "image", "mesh", "camera", "views", "materials", "cmap", "path",
         "mapping", "padding")
FRONT_ENDS = ("python", "vtk", "paraview", "cli")


class _Required:
    """The default of an option that has none: the caller must give it."""

    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()

# the numpydoc type of each kind (a choice's is made from its choices)
_TYPES = {
    "vector": "sequence[float]",
    "direction": "sequence[float] or {" + ", ".join(f'"{a}"' for a in AXIS_NAMES) + "}",
    "number": "float", "count": "int", "flag": "bool", "name": "str", "array": "str",
    "padding": 'int or "fill"',
    "arrays": "str or list of str", "size": "int or (int, int)", "pair": "(float, float)",
    "bounds": "(float, float, float, float, float, float)",
    "image": "str, os.PathLike, numpy.ndarray, pyvista.Texture or vtkImageData",
    "mesh": "pyvista.PolyData", "views": "sequence of (image, camera)",
    "camera": "pyvista.Camera, pyvista.Plotter, tuple, dict, str or pvtexmap.camera.Camera",
    "materials": "list of pvtexmap.textured.Material",
    "cmap": "str, matplotlib colormap, pyvista.LookupTable or (K, 3|4) array",
    "path": "str or os.PathLike",
    "mapping": "dict",
}


@dataclass(frozen=True)
class Option:
    """One option of an operation.

    ``none`` says what None means ("the bounding-box centre") where None is
    accepted; an option whose default is :data:`REQUIRED` must be given.
    ``front_ends`` lists where it is offered (a Python object such as a list of
    materials has no command-line or ParaView form). ``positional``: the
    accessor takes it as its first argument(s) after the mesh. ``vtk_name``: the
    VTK/ParaView spelling where VTK's convention names the idea otherwise (a writer's
    ``FileName``). ``volume``: a "mesh" option that takes a volume (a
    ``vtkImageData``) too, so ParaView's input port accepts one.
    """

    name: str
    kind: str
    default: object = None
    doc: str = ""
    none: str | None = None
    choices: tuple = ()
    front_ends: tuple = FRONT_ENDS
    positional: bool = False
    vtk_name: str = ""
    volume: bool = False

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"option {self.name}: unknown kind {self.kind!r}")
        if self.volume and self.kind != "mesh":
            raise ValueError(f"option {self.name}: only a mesh option takes a volume too")
        if (self.kind == "choice") != bool(self.choices):
            raise ValueError(f"option {self.name}: choices go with kind 'choice' only")
        if self.default is None and self.none is None:
            raise ValueError(f"option {self.name}: say what None means (none=...)")
        if self.choices and self.default not in (*self.choices, None, REQUIRED):
            raise ValueError(f"option {self.name}: default {self.default!r} not a choice")

    @property
    def required(self):
        return self.default is REQUIRED

    @property
    def camel(self):
        """The VTK/ParaView spelling: ``split_seams`` -> ``SplitSeams``."""
        return self.vtk_name or "".join(part.capitalize() for part in self.name.split("_"))

    @property
    def flag(self):
        """The command line's spelling: ``split_seams`` -> ``--split-seams``."""
        return flag(self.name)

    @property
    def type(self):
        """The numpydoc type of the option."""
        if self.kind == "choice":
            return "{" + ", ".join(f'"{c}"' if isinstance(c, str) else str(c)
                                   for c in self.choices) + "}"
        return _TYPES[self.kind]

    @property
    def description(self):
        """The doc with what None means: the text every front end shows."""
        return self.described()

    def described(self, unset="None"):
        """The doc with what None means said after ``unset``: "Default" on the command
        line, where an option left out is None."""
        if self.none is None:
            return self.doc
        return f"{self.doc} {unset}: {self.none}."

    def numpydoc(self):
        """The option's entry in a numpydoc Parameters section (two lines)."""
        if self.required:
            head = f"{self.name} : {self.type}"
        elif self.default is None:
            head = f"{self.name} : {self.type}, optional"
        else:
            head = f"{self.name} : {self.type}, default: {_shown(self.default)}"
        return f"{head}\n" + textwrap.fill(self.description, 88, initial_indent="    ",
                                           subsequent_indent="    ", break_on_hyphens=False)


def flag(name):
    """A keyword as the command line spells it: ``save_camera`` -> ``--save-camera``."""
    return "--" + name.replace("_", "-")


def _shown(value):
    """A default as the docs show it: strings quoted, numbers in tuples plain."""
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple):
        return "(" + ", ".join(f"{v:g}" if isinstance(v, float) else repr(v)
                               for v in value) + ")"
    return repr(value)


@dataclass(frozen=True)
class Product:
    """Something an operation makes: ``role`` is "tcoords", "normals", "tangents",
    "points" (a point array), "cells" (a cell array), "field" (field data),
    "image" (an image array of a bake's output) or "file"; ``name`` the array's
    name, or the option that names it (``option=True``)."""

    role: str
    name: str
    option: bool = False


@dataclass(frozen=True)
class Parallel:
    """How an operation runs on a mesh split across MPI processes.

    ``policy``:

    - "local": each piece on its own;
    - "reduced": the defaults that depend on the whole mesh (``reduce`` names
      the filters' hook that computes them over every piece);
    - "ghosts": with one more ghost level than asked for, dropped again
      (``why`` says what the piece would get wrong without);
    - "gathered": the pieces are gathered into one process, which runs it on the
      whole mesh and sends each piece its cells of the result (``why`` says why
      it needs the whole mesh);
    - "distributed": each piece runs it, and sends what other pieces may decide
      (occlusion rays, points to locate) to them (``reduce`` names the filters' hook
      that exchanges them; ``why`` says why another piece may decide, or with
      ``ghosts``, what the piece would get wrong without a ghost level);
    - "whole": the mesh must be in one process (``why`` says why).

    ``ghosts`` with a "reduced" policy: it also asks for a ghost level while
    the defaults are computed (the fitted plane counts a shared point once); with a
    "distributed" one: it asks for one more ghost level and drops it again.
    """

    policy: str = "local"
    why: str = ""
    reduce: str | None = None
    ghosts: bool = False

    def __post_init__(self):
        if self.policy not in ("local", "reduced", "ghosts", "gathered", "distributed",
                               "whole"):
            raise ValueError(f"unknown MPI policy {self.policy!r}")
        if (self.policy in ("reduced", "distributed")) != (self.reduce is not None):
            raise ValueError("a 'reduced' or 'distributed' policy names its hook, others none")


LOCAL = Parallel()


@dataclass(frozen=True)
class Operation:
    """One operation: its ops function and how every front end shows it.

    ``function`` is the name of the function in :mod:`pvtexmap.ops` (loaded
    when first used). ``output`` is "mesh", "image" (a bake: an image and its
    mask) or "file". Names: ``accessor`` (the ``mesh.texmap`` method),
    ``vtk`` (the class in :mod:`pvtexmap.filters`, VTK's CamelCase; the
    ParaView proxy is ``pvtexmap`` + it), ``cli`` (the command's words),
    ``label`` (ParaView's menu entry). ``topic`` is the submodule of ops and
    of :mod:`pvtexmap.filters` that holds it.
    """

    name: str
    summary: str
    topic: str
    options: tuple = ()
    products: tuple = ()
    output: str = "mesh"
    vtk: str = ""
    cli: tuple = ()
    label: str = ""
    parallel: Parallel = LOCAL
    accessor: str = ""
    function: str = ""

    def __post_init__(self):
        for key in ("accessor", "function"):
            if not getattr(self, key):
                object.__setattr__(self, key, self.name)
        if not self.cli:
            object.__setattr__(self, "cli", (self.name.replace("_", "-"),))
        if not self.label:
            object.__setattr__(self, "label", _words(self.vtk))
        names = [option.name for option in self.options]
        if len(set(names)) != len(names):
            raise ValueError(f"operation {self.name}: an option is declared twice")

    @property
    def ops_function(self):
        """The :mod:`pvtexmap.ops` function (importing ops on first use)."""
        return getattr(importlib.import_module("pvtexmap.ops"), self.function)

    def option(self, name):
        for option in self.options:
            if option.name == name:
                return option
        raise KeyError(f"{self.name} has no option {name!r}")

    def offered(self, front_end):
        """The options ``front_end`` (one of :data:`FRONT_ENDS`) offers."""
        return tuple(option for option in self.options if front_end in option.front_ends)

    def keywords(self, values):
        """The ops function's keywords from the options' ``values`` (by name): those of a
        "mapping" option are passed through by name, its own keywords."""
        keywords = dict(values)
        for option in self.options:
            if option.kind == "mapping":
                keywords.update(keywords.pop(option.name, None) or {})
        return keywords

    def defaults(self, front_end="python"):
        """``{name: default}`` of the options ``front_end`` offers (required ones left out)."""
        return {o.name: o.default for o in self.offered(front_end) if not o.required}

    def parameters(self, front_end="python"):
        """The numpydoc Parameters section of the options ``front_end`` offers."""
        return "\n".join(option.numpydoc() for option in self.offered(front_end))


def _words(camel):
    """``TextureMapToSphere`` -> ``Texture Map To Sphere`` (ParaView's menu label)."""
    out = ""
    for i, char in enumerate(camel):
        if char.isupper() and i and not camel[i - 1].isupper():
            out += " "
        out += char
    return out


# ---------------------------------------------------------------------------
# Options several operations share, declared once
# ---------------------------------------------------------------------------

CENTER = Option("center", "vector", None, "Centre of the projection.",
                none="the area-weighted centroid of the surface (on the axis of any mesh "
                     "symmetric about one)")
UP = Option("up", "direction", (0.0, 1.0, 0.0),
            "The polar axis: an axis name (x, y, z, -x, -y, -z) or three numbers; "
            "pv.Sphere() has its poles on z.")
SEAM = Option("seam", "number", 0.0,
              "Longitude in degrees (about the up axis, from its local x axis) where u wraps; 180 "
              "puts the prime meridian of an Earth image on +x of a z-up globe.")
SPLIT_SEAMS = Option("split_seams", "flag", True, "Split points on the seam and at the poles.")
NAME = Option("name", "name", TCOORDS,
              "Name of the texture-coordinate array written (it becomes the active one; other "
              "UV sets are kept).")
TCOORDS_READ = Option("tcoords", "array", None, "The texture-coordinate set to use.",
                      none="the active one")
TEXTURE_IN = Option("texture", "image", REQUIRED,
                    "The image: a file (PNG, also 16-bit, JPEG, ...), an (H, W[, C]) array of "
                    "uint8, uint16 or float (row 0 at the top), a pyvista.Texture or a "
                    "vtkImageData.", positional=True)
METHOD = Option("method", "choice", "bilinear", "Texture filter.", choices=METHODS)
WRAP = Option("wrap", "choice", "repeat", "What lies outside [0, 1] of the texture.",
              choices=WRAPS)
CONVENTION = Option("convention", "choice", "opengl",
                    'Green channel: "opengl" along +v (glTF, Blender), "directx" along -v.',
                    choices=CONVENTIONS)
OCCLUSION = Option("occlusion", "flag", True, "Whether the mesh can hide parts of itself.")
SIZE = Option("size", "size", 1024,
              "The image's width and height in texels; one number for a square image.")
PADDING = Option("padding", "padding", 4,
                 'Rings of texels filled around every chart, or "fill": every texel outside '
                 "them, from the charts (push-pull, so no mip level shows the background).")
CHECK_MEMORY = Option("check_memory", "flag", True,
                      "Refuse a bake whose estimated peak memory exceeds the memory available "
                      "(as pvtexmap.bake.bake_memory estimates it); off, it goes ahead anyway.")
UDIM_BAKE = Option("udim", "flag", False,
                   "Bake one image of the size per UDIM tile the texture coordinates lie on "
                   "(tile 1001 at u, v in [0, 1), then upward along u, ten a row: what "
                   "repack lays out with udim), each tile on its own; the result is a dict "
                   "of each tile's number to its bake (on the command line: a PNG per tile, "
                   "OUTPUT's name with the number before its suffix).",
                   front_ends=("python", "cli"))
CMAP = Option("cmap", "cmap", None, "A colour map for a scalar: a matplotlib name or a (K, 3|4) "
              "table of colours.", none="no colour map")
CLIM = Option("clim", "pair", None, "The scalar values at the ends of the colour map.",
              none="the scalars' range")
TEXELS = Option("size", "size", None,
                "Texture coordinates in texels of an image of this width and height (u times "
                "the width, v times the height; texel centres at half-integers), as sampling "
                "takes pixel units.", none="normalized texture coordinates, 0 to 1")
TIME = Option("time", "number", None, "For an animated texture (a "
              "pvtexmap.textures.TextureSeries): the time to sample it at, within its frames' "
              "times; on the command line a texture given as a file pattern with * is read as "
              "one (pvtexmap.imagedata.read_series; .vti volumes as a "
              "pvtexmap.volume.VolumeSeries), its frames at times 0, 1, ... in the order of "
              "their names.", none="a still texture")
PROGRESS = "progress_bar : bool, default: False\n    Show a progress bar."
# the map bakes' (occlusion, thickness, height, position, ids)
_HIGH_OR_SELF = Option("high", "mesh", None, "The detailed surface baked from.",
                       none="this mesh itself")
_SAMPLES = Option("samples", "count", 64, "Rays per texel, stratified over the hemisphere.")
_SEED = Option("seed", "count", 0, "Seed of the rays' shift per texel: one seed, one image, on "
               "any number of threads.")
_MAP_DTYPE = Option("dtype", "choice", "uint16",
                    "The pixel type: uint8 and uint16 scale the thickness from 0 to the rays' "
                    "length; float32 (an array, not a PNG) holds it in world units.",
                    choices=BAKE_DTYPES)
_SEARCH_DISTANCE = Option("search_distance", "number", None,
                          "How far the rays along this mesh's normals look for the high mesh, "
                          "either way.", none="5% of the high mesh's bounding-box diagonal")

_WRITES_TCOORDS = (Product("tcoords", "name", option=True),)


def _whole(why):
    return Parallel("whole", why)


# the policy of every bake whose rays may hit any part of the high mesh
_RAYS_ANYWHERE = Parallel("distributed", "a texel's ray may hit any piece of the detailed "
                          "mesh", reduce="rays")


def _gathered(why):
    return Parallel("gathered", why)


def _ghosts(why):
    return Parallel("ghosts", why)


# ---------------------------------------------------------------------------
# The table
# ---------------------------------------------------------------------------

OPERATIONS = (
    Operation(
        "planar", "Planar texture coordinates: the fitted plane, or the plane through "
        "origin, point_u and point_v.", "mapping",
        options=(
            Option("origin", "vector", None, "The point that gets uv (0, 0).",
                   none="fit the plane to the points"),
            Option("point_u", "vector", None, "The point that gets uv (1, 0).",
                   none="fit the plane to the points"),
            Option("point_v", "vector", None, "The point that gets uv (0, 1).",
                   none="fit the plane to the points"),
            NAME),
        products=_WRITES_TCOORDS, vtk="TextureMapToPlane", cli=("map", "planar"),
        parallel=Parallel("reduced", "the points it shares with other pieces count once "
                          "per piece in the fit", reduce="plane", ghosts=True)),
    Operation(
        "spherical", "Spherical texture coordinates (longitude, latitude), seams split.",
        "mapping", options=(CENTER, UP, SEAM, SPLIT_SEAMS, NAME),
        products=_WRITES_TCOORDS, vtk="TextureMapToSphere", cli=("map", "spherical"),
        parallel=Parallel("reduced", reduce="center")),
    Operation(
        "cylindrical", "Cylindrical texture coordinates, seams split.", "mapping",
        options=(replace(CENTER, doc="A point on the axis.",
                         none="the area-weighted centroid of the surface"),
                 replace(UP, doc="The cylinder's axis: an axis name (x, y, z, -x, -y, -z) or "
                                 "three numbers; pv.Cylinder() lies along x."),
                 SEAM, replace(SPLIT_SEAMS, doc="Split points on the seam and on the axis."),
                 Option("height_range", "pair", None,
                        "The heights along the axis (from the centre) that get v = 0 and "
                        "v = 1 (give one to texture several meshes alike).",
                        none="the mesh's own range"),
                 NAME),
        products=_WRITES_TCOORDS, vtk="TextureMapToCylinder", cli=("map", "cylindrical"),
        parallel=Parallel("reduced", reduce="cylinder")),
    Operation(
        "cube", "Cube-map texture coordinates: a 4 x 3 cross, or every face over the whole "
        "image.", "mapping",
        options=(Option("layout", "choice", "cross", "Where the faces go in texture space.",
                        choices=CUBE_LAYOUTS),
                 replace(CENTER, doc="Centre of the cube.", none="the bounding-box centre"),
                 Option("size", "number", None, "Edge length of the cube.",
                        none="twice the largest half-extent of the bounds"),
                 NAME),
        products=_WRITES_TCOORDS, vtk="TextureMapToCube", cli=("map", "cube"),
        parallel=Parallel("reduced", reduce="cube")),
    Operation(
        "scalar_coordinates", "1-component texture coordinates (u in [0, 1]) from a point or "
        "cell array, for a 1-D texture: a colour map or bands drawn per pixel.", "mapping",
        options=(Option("scalars", "array", None, "The point or cell array (a vector's "
                        "magnitude, or one component).", none="the active scalars",
                        positional=True),
                 Option("component", "count", None, "The component of a vector array to use.",
                        none="its magnitude"),
                 replace(CLIM, doc="The values that get u = 0 and u = 1 (values beyond are "
                                   "clamped)."),
                 Option("log", "flag", False, "Scale logarithmically (positive values only)."),
                 NAME),
        products=_WRITES_TCOORDS, vtk="TextureMapToScalars",
        cli=("map", "scalar-coordinates"),
        parallel=Parallel("reduced", reduce="clim")),
    Operation(
        "solid", "3-component texture coordinates (u, v, w) for a 3-D texture: a box into "
        "[0, 1]^3, its min corner to (0, 0, 0) and max corner to (1, 1, 1).", "mapping",
        options=(Option("bounds", "bounds", None, "The box.",
                        none="the mesh's bounding box (unless origin and the points are given)",
                        positional=True),
                 Option("origin", "vector", None, "Instead of bounds: the point that gets "
                        "(0, 0, 0).", none="from the bounds"),
                 Option("point_u", "vector", None, "The point that gets (1, 0, 0).",
                        none="from the bounds"),
                 Option("point_v", "vector", None, "The point that gets (0, 1, 0).",
                        none="from the bounds"),
                 Option("point_w", "vector", None, "The point that gets (0, 0, 1).",
                        none="from the bounds"),
                 NAME),
        products=_WRITES_TCOORDS, vtk="TextureMapToBox", cli=("map", "solid"),
        parallel=Parallel("reduced", reduce="bounds")),
    Operation(
        "atlas", "Automatic UV atlas (xatlas's, or pvtexmap's own), no chart mirrored.",
        "unwrap",
        options=(Option("method", "choice", "xatlas",
                        '"xatlas" cuts and packs the charts with xatlas; "lscm" and "arap" grow '
                        'pvtexmap\'s own charts on the normals, flatten each by that method, cut '
                        'any that folds or overlaps, and pack them at one texel density.',
                        choices=ATLAS_METHODS),
                 Option("repair", "flag", False,
                        "Cut non-manifold edges and vertices apart before unwrapping (every "
                        "cell is kept)."),
                 Option("unmirror", "flag", True,
                        "Flip the charts xatlas's packer mirrored; off, its layout is kept."),
                 NAME,
                 Option("options", "mapping", None,
                        "Options of xatlas's charting and packing by name (max_chart_area, "
                        "max_cost, padding, resolution, ...; see pvtexmap.atlas_charts); of "
                        "pvtexmap's own, size and padding (see pvtexmap.atlas.own_atlas).",
                        none="the method's defaults")),
        products=(*_WRITES_TCOORDS, Product("cells", CHART_IDS), Product("field", ATLAS_SIZE)),
        vtk="TextureMapToAtlas", cli=("map", "atlas"),
        parallel=_gathered("xatlas charts the whole surface at once")),
    Operation(
        "flatten", "One chart for each piece of an open surface (terrain, a scan, a "
        "hemisphere): no seams.", "unwrap",
        options=(Option("method", "choice", "lscm",
                        '"lscm" keeps angles best; "arap" keeps areas much better for a little '
                        'more angle distortion; "harmonic" pins the boundary to a circle.',
                        choices=FLATTEN_METHODS),
                 NAME),
        products=_WRITES_TCOORDS, vtk="Flatten", cli=("map", "flatten"),
        parallel=_gathered("it flattens the whole surface into one chart")),
    Operation(
        "repack", "The mesh's own UV charts packed anew at one texel density: none "
        "overlapping, none mirrored, on one image or on UDIM tiles.", "unwrap",
        options=(replace(SIZE, doc="The image's (each tile's) width and height in texels; one "
                                   "number for a square image."),
                 Option("padding", "count", 2, "Free texels kept between any two charts."),
                 Option("texel_density", "number", None,
                        "Texels per unit of surface length, the same on every chart.",
                        none="the largest at which every chart fits one image"),
                 Option("rotate", "flag", True,
                        "Let charts turn by quarter turns where they pack tighter so; off, "
                        "each keeps its orientation."),
                 Option("udim", "flag", False,
                        "Spread the charts over UDIM tiles (tile 1001 at u in [0, 1), then "
                        "upward along u, ten a row) at the texel density given."),
                 replace(TCOORDS_READ, doc="The texture-coordinate set whose charts are "
                                           "packed."),
                 NAME),
        products=(*_WRITES_TCOORDS, Product("cells", CHART_IDS), Product("field", ATLAS_SIZE)),
        vtk="RepackUV", cli=("map", "repack"),
        parallel=_gathered("it packs every chart of the mesh into one image")),
    Operation(
        "distortion", "The UV layout judged per triangle: angle and area distortion, "
        "mirrored and overlapping triangles, texel density.", "unwrap",
        options=(Option("size", "size", None,
                        "Texture width and height in texels: adds \"Texel Density\", measures "
                        "the angle distortion in texels and the overlaps on its texels.",
                        none="no texel density; overlaps on 1024 x 1024 texels"),
                 Option("scale", "number", None,
                        "The UV scale (texture area per unit of surface area) the area "
                        "distortion is relative to; give one to compare meshes.",
                        none="the mesh's own mean (of every piece together under MPI)"),
                 TCOORDS_READ),
        products=tuple(Product("cells", name) for name in DISTORTION_ARRAYS),
        vtk="UVDistortion", parallel=Parallel("reduced", reduce="uv_scale")),
    Operation(
        "decimate", "Quadric edge-collapse decimation that keeps texture coordinates and "
        "seams (PyMeshLab); VTK's quadric decimation for a mesh without texture "
        "coordinates.", "unwrap",
        options=(Option("target_reduction", "number", 0.9,
                        "Share of the triangles to remove, in [0, 1) (0.9 keeps a tenth).",
                        positional=True),
                 Option("quality_threshold", "number", 0.3,
                        "Penalty on collapses that make thin triangles (0..1)."),
                 Option("texture_weight", "number", 1.0,
                        "Weight of the texture-coordinate error against the geometric one."),
                 Option("preserve_boundary", "flag", False, "Keep boundary edges in place."),
                 Option("boundary_weight", "number", 1.0,
                        "How strongly the boundary is kept, when it is preserved."),
                 Option("optimal_placement", "flag", True,
                        "Move points where the error is least; off, every point stays an "
                        "unmoved input point."),
                 Option("preserve_normal", "flag", False, "Refuse collapses that flip a face."),
                 Option("planar_quadric", "flag", False, "Keep flat regions well shaped."),
                 replace(TCOORDS_READ, doc="The texture-coordinate set to keep.")),
        products=(Product("tcoords", "tcoords", option=True), Product("normals", NORMALS)),
        vtk="DecimateTextured",
        parallel=_gathered("it collapses edges anywhere on the surface")),
    Operation(
        "tangents", "MikkTSpace tangent frames from the texture coordinates.", "frames",
        options=(Option("split", "flag", True,
                        "Split points whose corners need different frames (mirror lines of "
                        "the UV layout), as at a UV seam."),
                 replace(TCOORDS_READ, doc="The texture-coordinate set the frames follow.")),
        products=(Product("tangents", TANGENTS), Product("points", BITANGENTS),
                  Product("tangents", HANDEDNESS)),
        vtk="ComputeTangents",
        parallel=_ghosts("frames at the points it shares with other pieces see only its side")),
    Operation(
        "normals", "Smooth point normals with no shading seam where points are split.",
        "frames", products=(Product("normals", NORMALS),), vtk="ComputeNormals",
        parallel=_ghosts("normals at the points it shares with other pieces see only its side")),
    Operation(
        "weld", "Merge points whose position, normal and texture coordinates agree.",
        "frames", vtk="WeldPoints"),
    Operation(
        "sample", "Texture colours at the points, as the active point scalars.", "frames",
        options=(replace(TEXTURE_IN, doc="The texture: an image (a file, an (H, W[, C]) "
                         "array, a pyvista.Texture), a 1-D texture for 1-component texture "
                         "coordinates (an (N[, C]) array, a colour-map name, a "
                         "pyvista.LookupTable), a (D, H, W[, C]) volume for 3-component ones, "
                         "or a pyvista.ImageData volume, sampled at the points' positions; "
                         "or a pvtexmap.textures.TextureSeries of such arrays (a "
                         "pvtexmap.volume.VolumeSeries of such volumes), with time."),
                 replace(METHOD, doc="Texture filter (linear along a 1-D texture, trilinear in "
                                     "a volume; bicubic: Catmull-Rom per axis)."),
                 replace(WRAP, default=None, none="repeat; clamp for a 1-D texture and a "
                                                  "pyvista.ImageData volume"),
                 Option("units", "choice", "normalized", "Texture coordinates in [0, 1], or in "
                        "texels (u times the texture's width, ...).", choices=UNITS),
                 Option("fill", "number", None, "The value of points outside a "
                        "pyvista.ImageData volume.", none="the wrap's (clamp: the edge values)"),
                 replace(NAME, default=TEXTURE_COLORS, doc="Name of the point array of colours."),
                 replace(TCOORDS_READ, doc="The texture-coordinate set to sample at."),
                 TIME),
        products=(Product("points", "name", option=True),), vtk="SampleTexture"),
    Operation(
        "apply_normal_map", "Point normals perturbed by a tangent-space normal map.", "frames",
        options=(replace(TEXTURE_IN, doc="The normal map (RGB or RGBA; 8-bit, 16-bit or float "
                                         "in [0, 1]), as any texture."),
                 Option("strength", "number", 1.0,
                        "Scale of the map's slopes: 0 keeps the geometric normals, negative "
                        "inverts the bumps."),
                 CONVENTION, METHOD, WRAP,
                 replace(TCOORDS_READ, doc="The texture-coordinate set the map is laid out "
                                           "in.")),
        products=(Product("normals", NORMALS), Product("points", GEOMETRIC_NORMALS)),
        vtk="ApplyNormalMap",
        parallel=_ghosts("frames at the points it shares with other pieces see only its side")),
    Operation(
        "save", "Write the mesh with its textures as glTF/GLB, OBJ + MTL, PLY or USD(Z).", "files",
        options=(Option("path", "path", REQUIRED, "The file: .glb, .gltf, .obj, .ply, .usd, "
                        ".usda, .usdc or .usdz.",
                        positional=True, vtk_name="FileName"),
                 Option("texture", "image", None, "The base-colour image (float images in "
                        "[0, 1] are stored 16-bit).", none="no image"),
                 Option("normal_map", "image", None, "A tangent-space normal map (OpenGL "
                        "convention; tangents are computed when the mesh has none).",
                        none="no normal map"),
                 Option("occlusion", "image", None, "Ambient occlusion in the red channel (a "
                        "bake's grey image works).", none="no occlusion"),
                 Option("metallic_roughness", "image", None, "Roughness in the green channel, "
                        "metallic in the blue; one packed ORM image given as this and as the "
                        "occlusion is stored once.", none="no metallic-roughness image"),
                 Option("emissive", "image", None, "The emitted colour.", none="no emission"),
                 Option("materials", "materials", None,
                        "Instead of the images: a material per value of the \"Material Ids\" "
                        "cell array (what pvtexmap.read returns).", none="no materials",
                        front_ends=("python", "vtk")),
                 Option("scalars", "array", None,
                        "Instead of images: colour the mesh by this point or cell array, through "
                        "the colour map, as a texture every viewer shows alike.",
                        none="no colouring"),
                 replace(CMAP, doc="The colour map of the scalars: any 1-D texture (a matplotlib "
                                   "name, a lookup table, a (K, 3|4) table, bands).",
                         none=f"{DEFAULT_CMAP!r}, PyVista's default"), CLIM,
                 replace(TCOORDS_READ, doc="The texture-coordinate set to write."),
                 Option("compress", "choice", None, "For glTF only: the geometry as Draco "
                        "(KHR_draco_mesh_compression) or meshopt (EXT_meshopt_compression) "
                        "data, quantized by the position, normal and texcoord bits options.",
                        none="uncompressed",
                        choices=("draco", "meshopt"), front_ends=_COMPRESSED),
                 Option("position_bits", "count", None, "Compressed glTF: bits per position "
                        "coordinate over the bounding box's largest side (1 to 16).", none="14",
                        front_ends=_COMPRESSED),
                 Option("normal_bits", "count", None, "Compressed glTF: bits per normal and "
                        "tangent component (2 to 16).", none="10", front_ends=_COMPRESSED),
                 Option("texcoord_bits", "count", None, "Compressed glTF: bits per texture "
                        "coordinate (1 to 16).", none="12", front_ends=_COMPRESSED),
                 Option("textures", "choice", None, "For glTF only: the images as KTX2 "
                        "(KHR_texture_basisu; Basis Universal, lossy).", none="PNG or JPEG",
                        choices=("ktx2",), front_ends=_COMPRESSED)),
        products=(Product("file", "path", option=True),), output="file",
        vtk="TexturedMeshWriter", cli=("convert",), label="Textured Mesh Writer",
        parallel=_gathered("the mesh goes to one file")),
    Operation(
        "bake_normal_map", "A normal map of a detailed mesh baked on a coarse one's texture "
        "coordinates.", "bake",
        options=(Option("high", "mesh", REQUIRED,
                        "The detailed surface (its point normals, or smooth ones without).",
                        positional=True),
                 SIZE,
                 Option("dtype", "choice", "uint8",
                        "The pixel type: uint8 and uint16 encode c = round((n + 1) / 2 * max); "
                        "float32 (an array, not a PNG) holds the unit vectors.",
                        choices=BAKE_DTYPES),
                 Option("space", "choice", "tangent", "Tangent-space or object-space normals.",
                        choices=SPACES),
                 Option("max_distance", "number", None, "How far the rays look either way.",
                        none="5% of the high mesh's bounding-box diagonal"),
                 PADDING, CONVENTION, UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", NORMAL_MAP), Product("image", BAKE_MASK)), output="image",
        vtk="BakeNormalMap", cli=("bake", "normal-map"),
        parallel=_RAYS_ANYWHERE),
    Operation(
        "bake", "Point and cell arrays baked into textures on the mesh's texture "
        "coordinates.", "bake",
        options=(Option("source", "mesh", None, "Where the values come from: a surface, a "
                        "point cloud, or a volume (an image data set, sampled at each "
                        "texel's surface point).", none="this mesh", volume=True),
                 Option("arrays", "arrays", None, "The arrays to bake (point data first, then "
                        "cell data).", none="the active scalars"),
                 SIZE, PADDING,
                 Option("max_distance", "number", None, "With a source: take no value from "
                        "further away.", none="any distance"),
                 replace(CMAP, none="the values themselves"),
                 replace(CLIM, none="the baked range"),
                 replace(TIME, doc="For an animated volume as the source (a "
                         "pvtexmap.volume.VolumeSeries): the time to bake it at, within its "
                         "frames' times; on the command line a source given as a file pattern "
                         "with * (.vti volumes) is read as one, its frames at times 0, 1, ... "
                         "in the order of their names.", none="a still source",
                         front_ends=("python", "vtk", "cli")),
                 UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", "arrays", option=True), Product("image", BAKE_MASK)),
        output="image", vtk="BakeArrays", cli=("bake", "arrays"),
        parallel=_whole("it bakes one image from the whole mesh, with source values from "
                        "anywhere")),
    Operation(
        "transfer_texture", "A texture carried over to another UV layout of the same "
        "surface.", "bake",
        options=(Option("source", "mesh", REQUIRED, "The mesh the texture belongs to, with "
                        "texture coordinates.", positional=True),
                 replace(TEXTURE_IN, doc="Its texture, as any texture."),
                 SIZE, PADDING, METHOD, WRAP, UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", TEXTURE), Product("image", BAKE_MASK)), output="image",
        vtk="TransferTexture", cli=("bake", "transfer-texture"),
        parallel=_whole("it bakes one image from the whole mesh, looking anywhere on the "
                        "source mesh")),
    Operation(
        "bake_ao", "Ambient occlusion (or bent normals) of a detailed mesh, or of the mesh "
        "itself, baked on the mesh's texture coordinates.", "bake",
        options=(_HIGH_OR_SELF, SIZE, _SAMPLES,
                 Option("max_distance", "number", None, "How far an occluder counts.",
                        none="the high mesh's bounding-box diagonal (all of it occludes)"),
                 _SEED,
                 Option("bent_normals", "flag", False,
                        "Bake the bent normals instead (the mean unoccluded direction, "
                        "encoded as a normal map)."),
                 Option("space", "choice", "object",
                        "The bent normals' space: object, or tangent (the mesh's MikkTSpace "
                        "frames, as a tangent-space normal-map bake writes in).",
                        choices=SPACES),
                 replace(_MAP_DTYPE, default="uint8", doc="The pixel type: uint8 and uint16 "
                         "scale the unoccluded fraction from 0 to 1; float32 (an array, not a "
                         "PNG) holds it."),
                 _SEARCH_DISTANCE, PADDING, UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", AMBIENT_OCCLUSION), Product("image", BAKE_MASK)),
        output="image", vtk="BakeAmbientOcclusion", cli=("bake", "ao"),
        parallel=_whole("its rays may meet any part of the mesh")),
    Operation(
        "bake_thickness", "The thickness of a closed detailed mesh, or of the mesh itself, "
        "behind each texel, baked on the mesh's texture coordinates.", "bake",
        options=(_HIGH_OR_SELF, SIZE, _SAMPLES,
                 Option("max_distance", "number", None,
                        "How far the rays look for the far side; uint8 and uint16 scale the "
                        "thickness from 0 to it.",
                        none="the high mesh's bounding-box diagonal"),
                 _SEED, _MAP_DTYPE, _SEARCH_DISTANCE, PADDING, UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", THICKNESS), Product("image", BAKE_MASK)), output="image",
        vtk="BakeThickness", cli=("bake", "thickness"),
        parallel=_whole("its rays cross the whole mesh")),
    Operation(
        "bake_curvature", "Mean or Gaussian curvature, or the convexity map, of a detailed "
        "mesh, or of the mesh itself, baked on the mesh's texture coordinates.", "bake",
        options=(_HIGH_OR_SELF,
                 Option("curvature", "choice", "mean",
                        '"mean" and "gaussian" curvature; "convexity": the mean curvature '
                        "mapped to 0..1 around 0.5 (flat), brighter where convex.",
                        choices=CURVATURES),
                 SIZE,
                 replace(_MAP_DTYPE, doc="The pixel type: uint8 and uint16 scale the "
                         "curvature symmetrically about 0 (returned with the image); float32 "
                         "(an array, not a PNG) holds it."),
                 Option("max_curvature", "number", None,
                        "The mean curvature that gets the full value (its square for Gaussian "
                        "curvature, 1 for convexity).",
                        none="the largest magnitude baked"),
                 _SEARCH_DISTANCE, PADDING, UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", CURVATURE), Product("image", BAKE_MASK)), output="image",
        vtk="BakeCurvature", cli=("bake", "curvature"),
        parallel=_whole("it bakes one image from the whole mesh, whose curvature needs every "
                        "point's neighbours")),
    Operation(
        "bake_height", "A height (displacement) map: the signed distance along the mesh's "
        "normals to a detailed mesh.", "bake",
        options=(Option("high", "mesh", REQUIRED, "The detailed surface.", positional=True),
                 SIZE, replace(_MAP_DTYPE, doc="The pixel type: uint8 and uint16 scale the "
                               "heights from their range (returned with the image); float32 "
                               "(an array, not a PNG) holds them in world units."),
                 _SEARCH_DISTANCE, PADDING, UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", HEIGHT), Product("image", BAKE_MASK)), output="image",
        vtk="BakeHeight", cli=("bake", "height"),
        parallel=_RAYS_ANYWHERE),
    Operation(
        "bake_position", "A position map: the object-space point of a detailed mesh, or of "
        "the mesh itself, at each texel.", "bake",
        options=(_HIGH_OR_SELF, SIZE,
                 replace(_MAP_DTYPE, doc="The pixel type: uint8 and uint16 scale the "
                         "coordinates from one range for x, y and z (returned with the "
                         "image); float32 (an array, not a PNG) holds them."),
                 _SEARCH_DISTANCE, PADDING, UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", POSITION), Product("image", BAKE_MASK)), output="image",
        vtk="BakePosition", cli=("bake", "position"),
        parallel=_RAYS_ANYWHERE),
    Operation(
        "bake_ids", "A material or ID map: a cell array of a detailed mesh, or of the mesh "
        "itself, as a colour per value.", "bake",
        options=(_HIGH_OR_SELF,
                 Option("array", "array", None, "The integer cell array whose values get the "
                        "colours.", none='"Material Ids", or the cell index without it'),
                 SIZE, _SEARCH_DISTANCE, PADDING, UDIM_BAKE, CHECK_MEMORY),
        products=(Product("image", ID_MAP), Product("image", BAKE_MASK)), output="image",
        vtk="BakeIds", cli=("bake", "ids"),
        parallel=_RAYS_ANYWHERE),
    Operation(
        "normal_map_from_height", "A tangent-space normal map from a height map on the mesh's "
        "texture coordinates, in the frames a normal-map bake uses.", "bake",
        options=(Option("height", "image", REQUIRED,
                        "The height map: float heights in world units along the normals, or "
                        "8- or 16-bit pixels with the heights they span.", positional=True),
                 Option("value_range", "pair", None,
                        "The heights that a pixel of 0 and of the full value stand for (what "
                        "a height bake returns).", none="the image's own values (a float image)"),
                 Option("strength", "number", 1.0,
                        "Scale of the heights: 0 gives the mesh's flat facets, negative "
                        "inverts the bumps."),
                 Option("dtype", "choice", "uint8",
                        "The pixel type: uint8 and uint16 encode c = round((n + 1) / 2 * max); "
                        "float32 (an array, not a PNG) holds the unit vectors.",
                        choices=BAKE_DTYPES),
                 CONVENTION, PADDING, CHECK_MEMORY),
        products=(Product("image", NORMAL_MAP), Product("image", BAKE_MASK)), output="image",
        vtk="NormalMapFromHeight", cli=("bake", "normal-map-from-height"),
        parallel=_whole("it makes one image from the whole mesh")),
    Operation(
        "project", "Texture coordinates from the calibrated camera that took a photo.",
        "camera",
        options=(Option("camera", "camera", REQUIRED,
                        "A PyVista or VTK camera, a plotter, OpenCV's (K, R, t[, distortion]), "
                        "a dict of those, or a JSON/YAML camera file.", positional=True),
                 Option("image_size", "size", None, "The photo's width and height in pixels.",
                        none="the camera's own (a camera file's, a plotter's window)"),
                 NAME, OCCLUSION),
        products=(*_WRITES_TCOORDS, Product("points", VISIBLE)), vtk="TextureMapToCamera",
        parallel=Parallel("distributed", "the normals of the points on a piece's edge "
                          "would be the piece's own", reduce="occlusion", ghosts=True)),
    Operation(
        "bake_views", "Photos from calibrated cameras baked into a texture on the mesh's "
        "texture coordinates.", "camera",
        options=(Option("views", "views", REQUIRED, "Each photo and the camera that took it "
                        "(cameras as project takes them).", positional=True),
                 replace(SIZE, default=2048), PADDING,
                 Option("blend", "choice", "angle", '"angle": views weighted by how squarely '
                        'they see the surface; "best": the best one.', choices=BLENDS),
                 OCCLUSION, CHECK_MEMORY),
        products=(Product("image", TEXTURE), Product("image", BAKE_MASK)), output="image",
        vtk="BakeViews", cli=("bake", "views"),
        parallel=_whole("it bakes one image from the whole mesh, any part of which may hide "
                        "a texel")),
    Operation(
        "locate", "For each point, its closest point on the mesh: the cell, the barycentric "
        "weights, the distance and the texture coordinates there.", "probe",
        options=(Option("points", "mesh", REQUIRED,
                        "The points to locate: those of a mesh or point cloud (in Python also "
                        "a (K, 3) array).", positional=True),
                 Option("max_distance", "number", None, "Look no further from each point.",
                        none="the closest point wherever it is"),
                 replace(TCOORDS_READ, doc="The texture-coordinate set (1, 2 or 3 components) "
                                           "interpolated at the closest points.",
                         none="the active one, if any"),
                 TEXELS),
        products=(*(Product("points", name) for name in PROBE_ARRAYS),
                  Product("points", CLOSEST_POINTS), Product("points", DISTANCE),
                  Product("tcoords", "tcoords", option=True)),
        vtk="LocatePoints",
        parallel=Parallel("distributed", "the closest point may lie on any piece of the mesh",
                          reduce="nearest")),
    Operation(
        "surface_points", "The surface points at texture coordinates: the cell covering each, "
        "its barycentric weights and 3-D point, and how many charts overlap there.", "probe",
        options=(Option("uv", "mesh", REQUIRED,
                        "The texture coordinates to find: the active ones of a mesh (as "
                        "locate writes them; in Python also a (K, 2) array).", positional=True,
                        vtk_name="Queries"),
                 Option("every", "flag", False,
                        "One point per distinct surface point found (several where charts "
                        "overlap, none where no cell covers a query), with \"Query Ids\"; "
                        "off, one point per query."),
                 replace(TCOORDS_READ, doc="The texture-coordinate set (u, v) to look in."),
                 TEXELS),
        products=(*(Product("points", name) for name in PROBE_ARRAYS),
                  Product("points", SURFACE_HITS), Product("tcoords", TCOORDS)),
        vtk="SurfacePointsFromUV",
        parallel=Parallel("distributed", "any piece of the mesh may cover a texture "
                          "coordinate", reduce="covering")),
)

BY_NAME = {operation.name: operation for operation in OPERATIONS}
TOPICS = ("mapping", "unwrap", "frames", "files", "bake", "camera", "probe")


def operation(name):
    """The entry of the operation ``name`` (an ops function's name)."""
    try:
        return BY_NAME[name]
    except KeyError:
        raise KeyError(f"no operation {name!r}; the operations are {sorted(BY_NAME)}") from None


def by_topic(topic):
    """The operations of one topic, in table order."""
    return tuple(op for op in OPERATIONS if op.topic == topic)
