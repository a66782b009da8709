"""Names every layer shares: point-data arrays, option choices and the advice in errors.

Pure Python (no imports), so the core, the data boundary, the front ends and
the tests all spell them the same way.
"""

# Point-data arrays (see DESIGN.md, "Point-data arrays")
TCOORDS = "Texture Coordinates"
NORMALS = "Normals"
TANGENTS = "Tangents"
BITANGENTS = "Bitangents"
HANDEDNESS = "Tangent Handedness"
GEOMETRIC_NORMALS = "Geometric Normals"
TEXTURE_COLORS = "Texture Colors"
ORIGINAL_IDS = "vtkOriginalPointIds"

# Option choices: the core checks them, the CLI offers them (``Literal[...]``) and
# the compiled sampler's enums carry the same names in the same order.
METHODS = ("nearest", "bilinear", "bicubic")
WRAPS = ("repeat", "clamp", "mirror")
CONVENTIONS = ("opengl", "directx")
CUBE_LAYOUTS = ("cross", "faces")

# What to do when something is missing
NO_TCOORDS = (
    "mesh has no texture coordinates; call mesh.texmap.spherical() (or planar, "
    "cylindrical, cube, atlas) first"
)
NO_TANGENTS = "mesh has no tangents; call mesh.texmap.tangents() first"
