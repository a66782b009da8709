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

# Option choices: the core checks them, the CLI offers them (``Literal[...]``) and
# the compiled sampler's enums carry the same names in the same order.
METHODS = ("nearest", "bilinear", "bicubic")
WRAPS = ("repeat", "clamp", "mirror")
CONVENTIONS = ("opengl", "directx")
CUBE_LAYOUTS = ("cross", "faces")
BLENDS = ("angle", "best")  # how bake_views combines the views that see a texel

AXIS_NAMES = ("x", "y", "z", "-x", "-y", "-z")
FLATTEN_METHODS = ("lscm", "harmonic")

# What to do when something is missing, said in Python; CLI_ADVICE says the same on the
# command line (the CLI rewrites error messages with it)
CALL_A_MAPPING = ("call mesh.texmap.spherical() (or planar, cylindrical, cube, atlas) "
                  "first")
CALL_TANGENTS = "call mesh.texmap.tangents() first"
MAP_AGAIN = "recompute them (for example with mesh.texmap.planar())"
NO_TCOORDS = f"mesh has no texture coordinates; {CALL_A_MAPPING}"
NO_TANGENTS = f"mesh has no tangents; {CALL_TANGENTS}"
USE_ATLAS = "use mesh.texmap.atlas() instead, which cuts any surface into charts"
REPAIR_FIRST = "pass repair=True to mesh.texmap.atlas(), or repair the mesh first"
INSTALL_MESHLAB = "install it with pip install 'pvtexmap[meshlab]'"
MEMORY_GO_AHEAD = "pass check_memory=False to go ahead anyway"
CLI_ADVICE = {
    CALL_A_MAPPING: ("run `pvtexmap map spherical IN OUT` (or planar, cylindrical, cube, "
                     "atlas) first"),
    CALL_TANGENTS: "run `pvtexmap tangents IN OUT` first",
    MAP_AGAIN: "map the mesh again (for example with `pvtexmap map planar IN OUT`)",
    USE_ATLAS: "use `pvtexmap map atlas IN OUT` instead, which cuts any surface into charts",
    REPAIR_FIRST: "pass --repair to `pvtexmap map atlas`, or repair the mesh first",
    MEMORY_GO_AHEAD: "pass --no-check-memory to go ahead anyway",
}

# Baking: what the bakers offer, the image arrays the bake filters write, and the
# bit flags of a bake's mask (the compiled baker's kCovered, kPadding, kMissed)
BAKE_DTYPES = ("uint8", "uint16", "float32")
SPACES = ("tangent", "object")
NORMAL_MAP = "Normal Map"
TEXTURE = "Texture"
BAKE_MASK = "Bake Mask"
TEXEL_COVERED = 1  # the texel centre lies in a triangle
TEXEL_PADDING = 2  # filled from the nearest chart (``padding`` texels around every chart)
TEXEL_MISSED = 4  # the bake found no surface within max_distance: it holds the fallback
