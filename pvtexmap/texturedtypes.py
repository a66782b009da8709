"""The types of a textured file, shared by every format and by :mod:`pvtexmap.textured`.

:class:`Material` (glTF's metallic-roughness model, its images and sampling),
:class:`Geometry` (the arrays a writer stores), :class:`Parsed` (what a format
reader hands back) and :class:`TexturedMesh` (what :func:`pvtexmap.textured.read` returns). The
formats (:mod:`pvtexmap.objfile`, :mod:`pvtexmap.gltffile`) import these
from here, and :mod:`pvtexmap.textured`, which picks a format by the file's
suffix, imports the formats: never the reverse. Only numpy is imported.
"""

from __future__ import annotations

import hashlib
import math
import warnings
import weakref
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np

from ._checks import as_choice
from .names import MAX_UDIM_TILES, METHODS, UDIM_FIRST, WRAPS


#: The images of a :class:`Material`, by field name, as glTF calls each slot.
IMAGE_FIELDS = ("texture", "normal_map", "metallic_roughness", "occlusion", "emissive",
                "specular", "shininess")
#: How a material's alpha is drawn: glTF's ``alphaMode`` in lower case.
ALPHA_MODES = ("opaque", "mask", "blend")
#: The parts of a ``KHR_texture_transform`` a :attr:`Material.transforms` entry holds.
TRANSFORM_KEYS = ("offset", "rotation", "scale")


#: What a file name holds in place of the tile number of an image on UDIM tiles.
UDIM_TOKEN = "<UDIM>"
#: The UDIM tile numbers an image may have (ten tiles a row along u, ten rows).
UDIM_TILES = range(UDIM_FIRST, UDIM_FIRST + MAX_UDIM_TILES)


class UdimTiles(dict):
    """An image on UDIM tiles: a dict of tile number (1001 to 1100; 1001 at u, v in
    [0, 1), then upward along u, ten a row) to that tile's (H, W, C) image.

    A :class:`Material` image field holds one where the mesh's texture
    coordinates lie on several tiles (a ``udim=True`` bake's images); OBJ and
    USD files name its files with a ``<UDIM>`` token, glTF and PLY have no
    tiles. A plain dict given to a :class:`Material` becomes one.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.textured import UdimTiles
    >>> image = np.zeros((4, 4, 3), np.uint8)
    >>> list(UdimTiles({1002: image, 1001: image}))
    [1001, 1002]
    >>> UdimTiles({1000: image})
    Traceback (most recent call last):
    ...
    ValueError: UDIM tiles are numbered 1001 to 1100, got 1000
    """

    def __init__(self, tiles, *, name=None):
        tiles = dict(tiles)
        said = "" if name is None else f"{name}: "
        if not tiles:
            raise ValueError(f"{said}an image on UDIM tiles needs at least one tile")
        for number in tiles:
            if not isinstance(number, (int, np.integer)) or isinstance(number, bool) \
                    or number not in UDIM_TILES:
                raise ValueError(f"{said}UDIM tiles are numbered 1001 to 1100, got {number!r}")
        super().__init__((int(number), tiles[number]) for number in sorted(tiles))

    def map(self, function):
        """A new :class:`UdimTiles` of ``function(image)`` for every tile."""
        return UdimTiles({number: function(image) for number, image in self.items()})


def tilewise(image, function, *, name=None):
    """``function(image)``, or for an image on tiles (:class:`UdimTiles`, or a dict of
    them; ``name`` says whose in an error) the :class:`UdimTiles` of ``function`` of every
    tile."""
    if isinstance(image, dict):
        return UdimTiles(image, name=name).map(function)
    return function(image)


class MaterialWarning(UserWarning):
    """A material field a format cannot hold (it is left out of the file), or a
    material statement of a file that is not understood (it is left out of the
    material)."""


@dataclass(eq=False)
class Material:
    """A material of a textured mesh: glTF's metallic-roughness model and how it is sampled.

    Every image is ``(H, W, C)`` (row 0 at the top), uint8 or uint16; the
    factors multiply them as glTF says.

    Parameters
    ----------
    name : str
        As the file names it.
    base_color : sequence of 4 float
        RGBA factor in [0, 1] (glTF's ``baseColorFactor``, OBJ's ``Kd`` and
        ``d``); it multiplies the texture.
    texture : (H, W, C) numpy.ndarray, optional
        The base-colour image (RGB or RGBA).
    normal_map : (H, W, C) numpy.ndarray, optional
        The tangent-space normal map (OpenGL convention, as glTF stores it).
    normal_scale : float
        glTF's ``normalTexture.scale``: the ``strength`` of
        :func:`pvtexmap.ops.apply_normal_map`.
    method : {"bilinear", "nearest"}
        Texture filter (``"nearest"`` for colour tables).
    wrap : {"repeat", "clamp", "mirror"}
        What lies outside [0, 1].
    metallic, roughness : float
        Factors in [0, 1] (glTF's ``metallicFactor``, ``roughnessFactor``;
        OBJ's ``Pm``, ``Pr``). The default, metallic 0 and roughness 1, looks
        like VTK's default lighting.
    metallic_roughness : (H, W, C) numpy.ndarray, optional
        Roughness in the green channel, metallic in the blue (glTF's
        ``metallicRoughnessTexture``). A packed ORM image (occlusion in red)
        given as this and as ``occlusion`` is stored once.
    occlusion : (H, W, C) numpy.ndarray, optional
        Ambient occlusion in the red channel (grey works), 1 unoccluded.
    occlusion_strength : float
        In [0, 1]: how much of the occlusion applies.
    emissive : (H, W, C) numpy.ndarray, optional
        The emitted colour (RGB).
    emissive_color : sequence of 3 float
        RGB factor in [0, 1] of the emission (glTF's ``emissiveFactor``);
        black, the default, emits nothing.
    emissive_strength : float
        A multiplier >= 0 of the emission (``KHR_materials_emissive_strength``).
    alpha_mode : {"opaque", "mask", "blend"}
        How alpha is drawn: ignored, cut at ``alpha_cutoff``, or blended.
    alpha_cutoff : float
        Alpha below it is transparent, at or above it opaque (``"mask"``).
    double_sided : bool
        Both sides drawn (True) or back faces culled.
    transforms : dict, optional
        ``KHR_texture_transform`` by image field name (``"texture"``, ...):
        ``{"offset": (x, y), "rotation": r, "scale": (x, y)}`` in glTF's
        terms (radians, v down), any part left out. Kept and
        written back; not applied to the texture coordinates.
    specular, shininess : (H, W, C) numpy.ndarray, optional
        OBJ's specular colour and exponent maps (``map_Ks``, ``map_Ns``),
        which glTF has no place for.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.textured import Material
    >>> Material("red", base_color=(1, 0, 0, 1)).base_color
    (1.0, 0.0, 0.0, 1.0)
    >>> Material("leaf", alpha_mode="mask", alpha_cutoff=0.3).alpha_mode
    'mask'
    >>> Material("bad", roughness=float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: material 'bad': roughness must be a finite number, got nan
    """

    name: str = "material"
    base_color: tuple = (1.0, 1.0, 1.0, 1.0)
    texture: np.ndarray | None = None
    normal_map: np.ndarray | None = None
    normal_scale: float = 1.0
    method: str = "bilinear"
    wrap: str = "repeat"
    metallic: float = 0.0
    roughness: float = 1.0
    metallic_roughness: np.ndarray | None = None
    occlusion: np.ndarray | None = None
    occlusion_strength: float = 1.0
    emissive: np.ndarray | None = None
    emissive_color: tuple = (0.0, 0.0, 0.0)
    emissive_strength: float = 1.0
    alpha_mode: str = "opaque"
    alpha_cutoff: float = 0.5
    double_sided: bool = True
    transforms: dict | None = None
    specular: np.ndarray | None = None
    shininess: np.ndarray | None = None

    def __post_init__(self):
        self.base_color = self._color("base_color", self.base_color, 4)
        self.emissive_color = self._color("emissive_color", self.emissive_color, 3)
        for name, low, high in (("metallic", 0.0, 1.0), ("roughness", 0.0, 1.0),
                                ("occlusion_strength", 0.0, 1.0),
                                ("emissive_strength", 0.0, None), ("alpha_cutoff", 0.0, None),
                                ("normal_scale", None, None)):
            setattr(self, name, self._number(name, getattr(self, name), low, high))
        as_choice(self.method, "method", METHODS)
        as_choice(self.wrap, "wrap", WRAPS)
        as_choice(self.alpha_mode, "alpha_mode", ALPHA_MODES)
        self.double_sided = bool(self.double_sided)
        self.transforms = self._transforms(self.transforms)
        for field in IMAGE_FIELDS:  # a dict of tiles, as a udim=True bake gives them
            value = getattr(self, field)
            if isinstance(value, dict) and not isinstance(value, UdimTiles):
                setattr(self, field, UdimTiles(
                    value, name=f"material {self.name!r} {field.replace('_', ' ')}"))

    def _color(self, name, value, size):
        color = np.asarray(value, dtype=float).ravel()
        if size == 4 and color.size == 3:
            color = np.append(color, 1.0)
        if color.size != size or not np.isfinite(color).all():
            raise ValueError(f"material {self.name!r}: {name} must be {size} numbers in "
                             f"[0, 1]{' (or 3)' if size == 4 else ''}, got {value!r}")
        return tuple(float(c) for c in np.clip(color, 0.0, 1.0))

    def _number(self, name, value, low, high):
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = math.nan
        if not math.isfinite(number):
            raise ValueError(f"material {self.name!r}: {name} must be a finite number, "
                             f"got {value!r}")
        if low is not None and number < low:
            if high is None:
                raise ValueError(f"material {self.name!r}: {name} must be at least {low:g}, "
                                 f"got {value!r}")
            number = low
        return number if high is None else min(number, high)

    def _transforms(self, transforms):
        out = {}
        for field, transform in dict(transforms or {}).items():
            if field not in IMAGE_FIELDS or not isinstance(transform, dict) \
                    or not set(transform) <= set(TRANSFORM_KEYS):
                raise ValueError(f"material {self.name!r}: transforms maps an image field "
                                 f"({', '.join(IMAGE_FIELDS)}) to a dict of "
                                 f"{', '.join(TRANSFORM_KEYS)}, got {field!r}: {transform!r}")
            out[field] = dict(transform)
        return out

    def images(self):
        """``(field, image)`` of every image the material has, in :data:`IMAGE_FIELDS` order."""
        return [(field, getattr(self, field)) for field in IMAGE_FIELDS
                if getattr(self, field) is not None]

    def changed(self):
        """The names of the fields that differ from a default :class:`Material`'s (the
        name aside); ``alpha_cutoff`` only counts in ``"mask"`` mode, where it is used."""
        default = _DEFAULT
        names = []
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name == "name" or (item.name == "alpha_cutoff"
                                       and self.alpha_mode != "mask"):
                continue
            if item.name in IMAGE_FIELDS:
                if value is not None:
                    names.append(item.name)
            elif value != getattr(default, item.name):
                names.append(item.name)
        return names

    def appearance(self):
        """``(texture, opacity)`` as a renderer without alpha modes should draw the base
        colour: ``"opaque"`` drops the alpha (of the image and the factor), ``"mask"``
        makes each texel's alpha (times the factor's) fully opaque at or above the cutoff
        and clear below, ``"blend"`` keeps both.

        Examples
        --------
        >>> import numpy as np
        >>> from pvtexmap.textured import Material
        >>> image = np.array([[[9, 9, 9, 100], [9, 9, 9, 200]]], np.uint8)
        >>> texture, opacity = Material(texture=image, alpha_mode="mask").appearance()
        >>> texture[..., 3].tolist(), opacity
        ([[0, 255]], 1.0)
        >>> Material(base_color=(1, 1, 1, 0.2), alpha_mode="mask").appearance()
        (None, 0.0)
        """
        texture, alpha = self.texture, self.base_color[3]
        if self.alpha_mode == "blend":
            return texture, alpha
        if texture is not None and np.ndim(texture) == 3 and np.shape(texture)[2] in (2, 4):
            texture = np.asarray(texture)
            if self.alpha_mode == "opaque":
                return texture[:, :, :-1], 1.0
            top = np.iinfo(texture.dtype).max if texture.dtype.kind in "iu" else 1.0
            shown = texture[:, :, -1] * (alpha / top) >= self.alpha_cutoff
            texture = texture.copy()
            texture[:, :, -1] = np.where(shown, top, 0)
            return texture, 1.0
        if self.alpha_mode == "opaque":
            return texture, 1.0
        return texture, 1.0 if alpha >= self.alpha_cutoff else 0.0

    def __repr__(self):
        def image(pixels):
            if isinstance(pixels, UdimTiles):
                return f"<UDIM {', '.join(map(str, pixels))}: {image(next(iter(pixels.values())))}>"
            return f"<{'x'.join(map(str, np.shape(pixels)))} {np.asarray(pixels).dtype}>"

        shown = [f"name={self.name!r}", f"base_color={self.base_color}"]
        for name in self.changed():
            if name != "base_color":
                value = getattr(self, name)
                shown.append(f"{name}={image(value) if name in IMAGE_FIELDS else repr(value)}")
        return f"Material({', '.join(shown)})"


_DEFAULT = Material()


def used_materials(geometry, materials):
    """The materials some triangle of :class:`Geometry` ``geometry`` uses, each once."""
    if geometry.material_ids is None:
        return materials[:1]
    return list(dict.fromkeys(materials[i] for i in np.unique(geometry.material_ids)))


def dropped_fields(path, materials, kept, format_name, values=None):
    """Warn (:class:`MaterialWarning`, once for the file) naming, per material, the fields
    set on it that ``format_name`` cannot hold: those not in ``kept``, and those of the
    material's values it cannot hold, ``values(material)``."""
    lost = []
    for material in dict.fromkeys(materials):  # each material once, however often listed
        names = {name for name in material.changed() if name not in kept}
        names.update(values(material) if values else ())
        names = [item.name for item in fields(Material) if item.name in names]
        if names:
            lost.append(f"{material.name!r}: {', '.join(names)}")
    if lost:
        warnings.warn(MaterialWarning(
            f"{str(path)!r}: {format_name} cannot hold these material fields, which are left "
            f"out: {'; '.join(lost)}"), stacklevel=4)


# The file bytes each decoded image came from, while its array lives: a writer stores those
# bytes again (a JPEG stays the same JPEG) when the pixels it is given are unchanged
_ENCODED = {}  # image_key: [bytes, number of living arrays decoded from them]


def image_key(pixels):
    """A key equal for images of the same shape, dtype and pixels (a digest of them)."""
    pixels = np.ascontiguousarray(pixels)
    return (pixels.shape, pixels.dtype.str,
            hashlib.sha256(pixels.reshape(-1).view(np.uint8)).digest())


def keep_encoding(pixels, data):
    """Remember, while the array ``pixels`` lives, that it was decoded from the file bytes
    ``data``; returns ``pixels``."""
    key = image_key(pixels)
    entry = _ENCODED.setdefault(key, [bytes(data), 0])
    entry[1] += 1
    weakref.finalize(pixels, _forget, key)
    return pixels


def _forget(key):
    entry = _ENCODED.get(key)
    if entry is not None:
        entry[1] -= 1
        if entry[1] <= 0:
            del _ENCODED[key]


def encoding_of(key):
    """The file bytes a living image of :func:`image_key` ``key`` was decoded from, or
    None (an image made or changed since)."""
    entry = _ENCODED.get(key)
    return None if entry is None else entry[0]


def image_kind(data):
    """``"png"`` or ``"jpeg"`` for PNG or JPEG file bytes, else None."""
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return "png"
    if data[:3] == b"\xff\xd8\xff":
        return "jpeg"
    return None


class TexturedMesh(NamedTuple):
    """What :func:`pvtexmap.textured.read` returns: a mesh and the materials its
    ``"Material Ids"`` index.

    Attributes
    ----------
    mesh : vtkPolyData or pyvista.PolyData
        Points as the file's vertices (split only where the file gives a
        vertex several texture coordinates or normals), active normals and
        texture coordinates (v up), ``"Tangents"`` + ``"Tangent Handedness"``
        where the file has tangents, and a ``"Material
        Ids"`` cell array when it has several materials or primitives.
    materials : list of Material
    """

    mesh: object
    materials: list


class Geometry(NamedTuple):
    """The arrays of a mesh a writer stores.

    Attributes
    ----------
    points : (N, 3) float array
    triangles : (M, 3) int array
    normals : (N, 3) float array or None
    uv : (N, 2) float array or None
        v up (VTK's convention; glTF writers flip it).
    tangents : (N, 4) float32 array or None
        xyz and the handedness w (+1 or -1).
    material_ids : (M,) int array or None
        Index into the materials of each triangle; None: all use material 0.
    """

    points: np.ndarray
    triangles: np.ndarray
    normals: np.ndarray | None = None
    uv: np.ndarray | None = None
    tangents: np.ndarray | None = None
    material_ids: np.ndarray | None = None


class Parsed(NamedTuple):
    """What a format reader hands back: polygons, their arrays and the materials."""

    points: np.ndarray
    offsets: np.ndarray
    connectivity: np.ndarray
    point_arrays: list  # (name, values, role)
    material_ids: np.ndarray | None
    materials: list
