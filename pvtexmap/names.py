"""Names every layer shares: point-data arrays, option choices and the advice in errors.

Pure Python (no imports), so the core, the data boundary, the front ends and
the tests all spell them the same way.
"""

# Point-data arrays the operations write, each set with its role (active texture
# coordinates, normals, tangents) where VTK has one
TCOORDS = "Texture Coordinates"
NORMALS = "Normals"
TANGENTS = "Tangents"
BITANGENTS = "Bitangents"
HANDEDNESS = "Tangent Handedness"
GEOMETRIC_NORMALS = "Geometric Normals"
TEXTURE_COLORS = "Texture Colors"
ORIGINAL_IDS = "vtkOriginalPointIds"
MATERIAL_IDS = "Material Ids"  # cell array: index into the materials of a textured mesh
VISIBLE = "Visible"  # 1 where a camera sees the point (mesh.texmap.project)
# Point arrays of the probe (mesh.texmap.locate and surface_points), one row per query
CELL_IDS = "Cell Ids"  # the input cell found, -1 for none
CORNER_IDS = "Corner Ids"  # the point ids of the triangle found (its cut, for a polygon)
BARYCENTRIC = "Barycentric Weights"  # on those corners: the area ratios S1/S, S2/S, S3/S
CLOSEST_POINTS = "Closest Points"
DISTANCE = "Distance"
SURFACE_HITS = "Surface Hits"  # distinct surface points at a (u, v): > 1 where charts overlap
QUERY_IDS = "Query Ids"  # the query a row answers, when every hit has its own row
VALID_MASK = "vtkValidPointMask"  # 1 where something was found (vtkProbeFilter's name)
PROBE_ARRAYS = (CELL_IDS, CORNER_IDS, BARYCENTRIC, VALID_MASK)  # what both probes write

# Cell-data arrays of the unwrapping operations (atlas, distortion)
CHART_IDS = "Chart Ids"
ANGLE_DISTORTION = "UV Angle Distortion"
AREA_DISTORTION = "UV Area Distortion"
MIRRORED = "UV Mirrored"
OVERLAP = "UV Overlap"  # how many other triangles each one overlaps on the texels
TEXEL_DENSITY = "Texel Density"  # only with a texture size: last, the CLI relies on it
DISTORTION_ARRAYS = (ANGLE_DISTORTION, AREA_DISTORTION, MIRRORED, OVERLAP, TEXEL_DENSITY)
# Field data of an atlas: the texture size (width, height) its charts were packed for
ATLAS_SIZE = "Atlas Size"
# xatlas's chart and pack options by name (pvtexmap.atlas_charts's ``options``, the
# command line's ``-o NAME=VALUE``)
ATLAS_CHART_OPTIONS = (
    "fix_winding", "max_boundary_length", "max_chart_area", "max_cost", "max_iterations",
    "normal_deviation_weight", "normal_seam_weight", "roundness_weight",
    "straightness_weight", "texture_seam_weight",
)
ATLAS_PACK_OPTIONS = (
    "bilinear", "blockAlign", "bruteForce", "max_chart_size", "padding", "resolution",
    "rotate_charts", "rotate_charts_to_axis", "texels_per_unit",
)

# Option choices: the core checks them, the CLI offers them (``Literal[...]``) and
# the compiled sampler's enums carry the same names in the same order.
METHODS = ("nearest", "bilinear", "bicubic")
# other names of the filters, for the textures they suit: 1-D (linear, cubic), 3-D
# (trilinear, tricubic)
METHOD_ALIASES = {"linear": "bilinear", "trilinear": "bilinear", "cubic": "bicubic",
                  "tricubic": "bicubic"}
UNITS = ("normalized", "pixels")  # texture space: [0, 1], or texels (u * width, ...)
WRAPS = ("repeat", "clamp", "mirror")
TIME_METHODS = ("linear", "nearest")  # an animated texture between two frames
CONVENTIONS = ("opengl", "directx")
CUBE_LAYOUTS = ("cross", "faces")
BLENDS = ("angle", "best")  # how bake_views combines the views that see a texel
DEFAULT_CMAP = "viridis"  # PyVista's default colour map: a save's scalars without a cmap

AXIS_NAMES = ("x", "y", "z", "-x", "-y", "-z")
# the views of a picture (pvtexmap.plotting.render): the plane seen, or iso; a leading "-"
# looks from the other side
VIEWS = ("iso", "xy", "xz", "yz", "-iso", "-xy", "-xz", "-yz")
FLATTEN_METHODS = ("lscm", "arap", "harmonic")  # the order of src/flatten.cpp's Flattening
# atlas(): xatlas's charts, or pvtexmap's own (grown on the normals) flattened by LSCM or ARAP
ATLAS_METHODS = ("xatlas", "lscm", "arap")

# What to do when something is missing or refused: the key an error carries
# (pvtexmap._checks.Advised), said by each front end in its own terms
ADVICE = {
    "map": {"python": "call mesh.texmap.spherical() (or planar, cylindrical, cube, atlas) first",
            "cli": "run `pvtexmap map spherical IN OUT` (or planar, cylindrical, cube, atlas) "
                   "first"},
    "tangents": {"python": "call mesh.texmap.tangents() first",
                 "cli": "run `pvtexmap tangents IN OUT` first"},
    "map_again": {"python": "recompute them (for example with mesh.texmap.planar())",
                  "cli": "map the mesh again (for example with `pvtexmap map planar IN OUT`)"},
    "atlas": {"python": "use mesh.texmap.atlas() instead, which cuts any surface into charts",
              "cli": "use `pvtexmap map atlas IN OUT` instead, which cuts any surface into "
                     "charts"},
    "atlas_repair": {"python": "use mesh.texmap.atlas(repair=True) instead, which cuts any "
                              "surface into charts",
                     "cli": "use `pvtexmap map atlas IN OUT --repair` instead, which cuts any "
                            "surface into charts"},
    "meshlab": {"python": "install it with pip install 'pvtexmap[meshlab]'",
                "cli": "install it with pip install 'pvtexmap[meshlab]'"},
    "usd": {"python": "install it with pip install 'pvtexmap[usd]'",
            "cli": "install it with pip install 'pvtexmap[usd]'"},
    "draco": {"python": "install it with pip install 'pvtexmap[draco]'",
              "cli": "install it with pip install 'pvtexmap[draco]'"},
    "meshopt": {"python": "install it with pip install 'pvtexmap[meshopt]'",
                "cli": "install it with pip install 'pvtexmap[meshopt]'"},
    "ktx2": {"python": "install it with pip install 'pvtexmap[ktx2]' (pyktx builds against an "
                       "installed libktx, KTX-Software 4.3 or later)",
             "cli": "install it with pip install 'pvtexmap[ktx2]' (pyktx builds against an "
                    "installed libktx, KTX-Software 4.3 or later)"},
    "memory": {"python": "pass check_memory=False to go ahead anyway",
               "cli": "pass --no-check-memory to go ahead anyway"},
    "outside": {"python": "pass search_paths= for another folder, or allow_outside=True for a "
                          "file you trust",
                "cli": "pass --search-path DIR for another folder, or --allow-outside for a "
                       "file you trust"},
    "trust_link": {"python": "pass allow_outside=True to read a link you trust",
                   "cli": "pass --allow-outside to read a link you trust"},
    "names_others": {"python": "pass allow_outside=True to read one you trust, or convert "
                               "it to a single file first",
                     "cli": "pass --allow-outside to read one you trust, or convert it to a "
                            "single file first"},
    "max_pixels": {"python": "pass a larger max_pixels= for an image you trust",
                   "cli": "pass a larger --max-pixels for an image you trust"},
    "surface": {"python": "call mesh.extract_surface() first",
                "cli": "save its surface to a .vtp file first (PyVista: "
                       "mesh.extract_surface().save('surface.vtp'))"},
}


def advised(text, advice, front_end="python"):
    """``text`` and, after a semicolon, the :data:`ADVICE` ``advice`` (a key, or None for
    none) as ``front_end`` ("python" or "cli") says it."""
    return text if advice is None else f"{text}; {ADVICE[advice][front_end]}"

# Baking: what the bakers offer, the image arrays the bake filters write, and the
# bit flags of a bake's mask (the compiled baker's kCovered, kPadding, kMissed)
BAKE_DTYPES = ("uint8", "uint16", "float32")
SPACES = ("tangent", "object")
NORMAL_MAP = "Normal Map"
AMBIENT_OCCLUSION = "Ambient Occlusion"  # the map bakes' images (a filter's output arrays)
THICKNESS = "Thickness"
HEIGHT = "Height"
POSITION = "Position"
ID_MAP = "Id Map"
CURVATURE = "Curvature"
CURVATURES = ("mean", "gaussian", "convexity")  # what a curvature bake holds
TEXTURE = "Texture"
BAKE_MASK = "Bake Mask"
VALUE_RANGE = "Value Range"  # field data of a bake's image: the values its pixels span
TEXEL_COVERED = 1  # the texel centre lies in a triangle
TEXEL_PADDING = 2  # filled from the nearest chart (``padding`` texels around every chart)
TEXEL_MISSED = 4  # the bake found no surface within max_distance: it holds the fallback

# UDIM tiles lie ten to a row of u: tile t covers u in [t % 10, t % 10 + 1) and v in
# [t // 10, t // 10 + 1), and is numbered 1001 + t; a packing, a bake or a file holds
# at most 100 of them (1001..1100)
UDIM_FIRST, UDIM_COLUMNS = 1001, 10
MAX_UDIM_TILES = 100
