"""The codecs of compressed glTF: ``KHR_draco_mesh_compression``, ``EXT_meshopt_compression``
and ``KHR_texture_basisu``.

Each codec is the library made for it, an optional extra: Google's Draco
through DracoPy (``pip install 'pvtexmap[draco]'``), meshoptimizer through
its Python binding (``pip install 'pvtexmap[meshopt]'``) and KTX2 textures
through libktx's binding pyktx (``pip install 'pvtexmap[ktx2]'``, which
builds against an installed libktx); asking for one that is missing raises
an :class:`~pvtexmap._checks.AdvisedImportError` naming the extra.
:mod:`pvtexmap.gltffile` builds and checks the glTF around them; this
module only turns arrays into bytes and back, and checks what a decoder
returns against what the file declares before anything uses it.

KTX2 textures are Basis Universal, as ``KHR_texture_basisu`` asks: colour
images (base colour, emissive) ETC1S in sRGB, the others (normal,
metallic-roughness, occlusion maps) UASTC with Zstandard, linear; each with
its full mip chain (2 x 2 box filter), 8-bit, its sides multiples of 4.
They are lossy: :func:`ktx2_decode` gives back pixels near, not equal to,
those written.

Quantization (the ``*_bits`` options of :func:`pvtexmap.textured.write`)
promises, per coordinate, an error of at most half a step: positions
``extent / (2**position_bits - 1) / 2`` where ``extent`` is the largest side
of the bounding box, texture coordinates ``range / (2**texcoord_bits - 1) / 2``
(``range`` the largest side of their bounding box; meshopt stores them
normalized in ``[0, 1]`` when they lie there, with a further ``0.5 / 65535``),
normals and tangents ``1 / (2**(normal_bits - 1) - 1)`` (Draco's octahedral
coding, about ``0.1`` degree at 10 bits; meshopt's normalized integers).
"""

from __future__ import annotations

import struct
import subprocess
import sys
from pathlib import Path

import numpy as np

from ._checks import AdvisedImportError

CODECS = ("draco", "meshopt")
TEXTURES = ("ktx2",)  # the choices of textures=
DRACO, MESHOPT = "KHR_draco_mesh_compression", "EXT_meshopt_compression"
BASISU = "KHR_texture_basisu"
KTX2_MAGIC = b"\xabKTX 20\xbb\r\n\x1a\n"
# the quantization defaults, glTF-Transform's
BITS = {"position_bits": 14, "normal_bits": 10, "texcoord_bits": 12}
# the options of pvtexmap.ops.save that only compression reads
OPTIONS = ("compress", "textures", *BITS)
_RANGES = {"position_bits": (1, 16), "normal_bits": (2, 16), "texcoord_bits": (1, 16)}


def _library(codec):
    """The module of ``codec`` ("draco", "meshopt" or "ktx2"), or an AdvisedImportError
    naming the extra."""
    try:
        if codec == "draco":
            import DracoPy as module
        elif codec == "meshopt":
            import meshoptimizer as module
        else:
            import pyktx as module
    except ImportError as error:
        package = {"draco": "DracoPy", "meshopt": "meshoptimizer", "ktx2": "pyktx"}[codec]
        raise AdvisedImportError(f"{codec} compression needs {package}, an optional extra, "
                                 f"which cannot be imported ({error})", advice=codec) from None
    return module


def available(codec):
    """Whether the extra of ``codec`` can be imported."""
    try:
        _library(codec)
    except AdvisedImportError:
        return False
    return True


def check_options(compress, bits, textures=None):
    """``compress``, the quantization ``bits`` (a dict) and ``textures``, checked; a
    ValueError says what to pass."""
    if compress is not None and compress not in CODECS:
        raise ValueError(f"compress must be one of {', '.join(map(repr, CODECS))} or None, got "
                         f"{compress!r}")
    if textures is not None and textures not in TEXTURES:
        raise ValueError(f"textures must be {' or '.join(map(repr, TEXTURES))} or None, got "
                         f"{textures!r}")
    for name, value in bits.items():
        low, high = _RANGES[name]
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
                or not low <= value <= high:
            raise ValueError(f"{name} must be an integer from {low} to {high}, got {value!r}")
    for codec in (compress, textures):
        if codec is not None:
            _library(codec)


# -- Draco ---------------------------------------------------------------------


def draco_encode(points, triangles, *, normals, uv, tangents, bits):
    """One Draco mesh of a primitive's vertices: (bytes, {glTF attribute: Draco unique id}).

    The tangents (xyzw) go as a generic attribute; the ids are read back from
    the encoded mesh, with the vertex count and the bounds of its positions,
    as ``(data, ids, count, low, high)``."""
    library = _library("draco")
    generic = None if tangents is None else {"TANGENT": np.ascontiguousarray(tangents)}
    data = library.encode(
        np.ascontiguousarray(points, np.float32), np.ascontiguousarray(triangles, np.uint32),
        # speed 5 for encoding and decoding (DracoPy's level is 10 - speed), glTF-Transform's
        # default: Draco's slower settings choose other predictors and make this mesh larger
        quantization_bits=bits["position_bits"], compression_level=5,
        tex_coord=None if uv is None else np.asarray(uv, np.float64),  # DracoPy's types
        normals=None if normals is None else np.asarray(normals, np.float64),
        generic_attributes=generic,
        tex_coord_quantization_bits=None if uv is None else bits["texcoord_bits"],
        normal_quantization_bits=None if normals is None else bits["normal_bits"])
    decoded = library.decode(data)
    ids = {}
    for attribute in decoded.attributes:
        role = {0: "POSITION", 1: "NORMAL", 3: "TEXCOORD_0"}.get(attribute["attribute_type"],
                                                                  "TANGENT")
        ids[role] = int(attribute["unique_id"])
    positions = np.asarray(decoded.points, np.float32)
    return (bytes(data), ids, positions.shape[0], positions.min(axis=0).tolist(),
            positions.max(axis=0).tolist(), int(np.asarray(decoded.faces).size))


def draco_decode(data, fail):
    """(triangle indices (flat uint32), {unique id: float32 rows}) of a Draco mesh's bytes;
    ``fail(problem)`` refuses what the decoder cannot read."""
    library = _library("draco")
    try:
        mesh = library.decode(bytes(data))
    except Exception as error:  # noqa: BLE001 - the decoder's own exceptions name no type
        fail(f"its Draco data cannot be decoded ({error})")
    if not hasattr(mesh, "faces"):
        fail("its Draco data is a point cloud, not a mesh")
    attributes = {int(a["unique_id"]): np.asarray(a["data"]) for a in mesh.attributes}
    return np.asarray(mesh.faces, np.uint32).reshape(-1), attributes


# -- meshopt -------------------------------------------------------------------


def meshopt_order(triangles, ends, count):
    """The vertex order and triangles meshopt's codecs compress best, as glTF-Transform's
    ``reorder`` makes them: the triangles of each primitive (the rows of ``triangles`` up to
    each of ``ends``) in meshoptimizer's vertex-cache order for strips, then the ``count``
    vertices in the order those triangles first use them, the unused ones last.

    Returns ``(order, renumbered)``: ``order[i]`` is the old index of vertex ``i`` and
    ``renumbered`` the reordered triangles in the new numbering."""
    library = _library("meshopt")
    flat = np.ascontiguousarray(triangles, np.uint32).reshape(-1)
    optimized = np.empty_like(flat)
    for start, end in zip(np.r_[0, ends[:-1]].tolist(), np.asarray(ends).tolist()):
        start, end = 3 * start, 3 * end
        if end > start:
            library.optimize_vertex_cache_strip(optimized[start:end], flat[start:end],
                                                end - start, count)
    remap = np.empty(count, np.uint32)
    used = library.optimize_vertex_fetch_remap(remap, optimized, optimized.size, count)
    unused = remap == np.iinfo(np.uint32).max
    remap[unused] = used + np.arange(np.count_nonzero(unused), dtype=np.uint32)
    order = np.empty(count, np.int64)
    order[remap] = np.arange(count)
    return order, remap[optimized].reshape(-1, 3)


def meshopt_encode(values, mode):
    """The meshopt bytes of ``values``: rows of a vertex attribute (``mode="ATTRIBUTES"``, rows
    a multiple of 4 bytes) or a flat index array (``"TRIANGLES"``)."""
    library = _library("meshopt")
    if mode == "TRIANGLES":
        return library.encode_index_buffer(np.ascontiguousarray(values, np.uint32),
                                           values.size, int(values.max()) + 1)
    rows = np.ascontiguousarray(values).view(np.uint8).reshape(values.shape[0], -1)
    library.encode_vertex_version(0)  # EXT_meshopt_compression decodes version 0
    return library.encode_vertex_buffer(rows, rows.shape[0], rows.shape[1])


# the byteStrides each meshopt filter takes (EXT_meshopt_compression, 'Filters')
FILTER_STRIDES = {"OCTAHEDRAL": (4, 8), "QUATERNION": (8,), "EXPONENTIAL": range(4, 257, 4)}


def meshopt_decode(data, count, stride, mode, fail, kind="NONE"):
    """The ``count * stride`` bytes a meshopt bufferView decodes to, its filter ``kind``
    undone; ``fail(problem)`` refuses data the decoder cannot read."""
    library = _library("meshopt")
    try:
        if mode == "ATTRIBUTES":
            # float32 rows of stride / 4 values: the bytes, whatever they hold
            out = library.decode_vertex_buffer(count, stride, bytes(data))
        elif mode == "TRIANGLES":
            out = library.decode_index_buffer(count, stride, bytes(data))
        else:
            out = library.decode_index_sequence(count, stride, bytes(data))
    except (ValueError, RuntimeError) as error:
        fail(f"its {mode} data cannot be decoded by meshoptimizer ({error})")
    # the binding returns the index bytes in a uint32 array of ``count`` (2-byte indices
    # packed in its first half)
    data = np.ascontiguousarray(out).view(np.uint8).reshape(-1)[:count * stride]
    if data.size != count * stride:
        fail(f"it decodes to {data.size} bytes, not the count {count} x byteStride {stride} "
             "it declares")
    if kind != "NONE":
        undo = {"OCTAHEDRAL": library.decode_filter_oct, "QUATERNION": library.decode_filter_quat,
                "EXPONENTIAL": library.decode_filter_exp}[kind]
        data = np.ascontiguousarray(undo(data, count, stride)).view(np.uint8).reshape(-1)
    return data


def octahedral(vectors, bits, handedness=None):
    """Unit ``vectors`` as EXT_meshopt_compression's OCTAHEDRAL filter stores them, which
    the decoder turns back into normalized integers: int8 rows (x, y, the scale, w) for
    ``bits`` <= 8, int16 above (meshopt_encodeFilterOct)."""
    dtype = np.int8 if bits <= 8 else np.int16
    n = np.asarray(vectors, np.float64)
    length = np.abs(n).sum(axis=1)
    n = n / np.where(length > 0, length, 1)[:, None]
    x, y, z = n.T
    u = np.where(z >= 0, x, (1 - np.abs(y)) * np.where(x >= 0, 1, -1))
    v = np.where(z >= 0, y, (1 - np.abs(x)) * np.where(y >= 0, 1, -1))
    rows = np.empty((n.shape[0], 4), dtype)
    scale = (1 << (bits - 1)) - 1
    rows[:, 0] = np.round(np.clip(u, -1, 1) * scale)
    rows[:, 1] = np.round(np.clip(v, -1, 1) * scale)
    rows[:, 2] = scale
    rows[:, 3] = 0 if handedness is None else np.where(handedness < 0, -1, 1) * \
        np.iinfo(dtype).max
    return rows


def quantize_unit(values, bits, dtype):
    """Components in [-1, 1] rounded to ``bits`` (signed) and stored as the normalized
    integers of ``dtype`` (int8 or int16)."""
    steps = (1 << (bits - 1)) - 1
    top = np.iinfo(dtype).max
    grid = np.round(np.clip(values, -1, 1) * steps) / steps
    return np.round(grid * top).astype(dtype)


def quantize_fraction(values, bits):
    """Components in [0, 1] rounded to ``bits`` and stored as normalized uint16."""
    steps = (1 << bits) - 1
    return np.round(np.round(np.clip(values, 0, 1) * steps) / steps * 65535).astype(np.uint16)


# -- KTX2 (KHR_texture_basisu) -------------------------------------------------

# Zstandard's level for UASTC data (glTF-Transform's uastc default)
_ZSTD_LEVEL = 18
_WORKER = Path(__file__).with_name("_ktx2_worker.py")
_NO_PYKTX = 4  # the worker's exit status without pyktx (_ktx2_worker.NO_PYKTX)


def ktx2_encode(pixels, *, colour, name="image"):
    """The KTX2 file bytes of ``(H, W[, C])`` uint8 ``pixels`` (row 0 at the top), as
    ``KHR_texture_basisu`` asks: ETC1S in sRGB for ``colour`` data, else UASTC with
    Zstandard and linear (primaries unspecified); every mip level, 2 x 2 box-filtered.

    A 16-bit or float image, or sides that are not multiples of 4, raise a ValueError
    naming ``name``."""
    pyktx = _library("ktx2")
    pixels = np.asarray(pixels)
    if pixels.dtype != np.uint8:
        raise ValueError(f"{name} is {pixels.dtype}; KTX2 textures hold 8-bit images: store it "
                         "as uint8, or save without textures='ktx2'")
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    height, width, channels = pixels.shape
    if height % 4 or width % 4:
        raise ValueError(f"{name} is {width} x {height}; KHR_texture_basisu needs sides that "
                         "are multiples of 4: resize it, or save without textures='ktx2'")
    if channels == 2:  # grey and alpha: RGBA, the layouts Basis knows
        pixels = pixels[:, :, [0, 0, 0, 1]]
    elif channels == 1 and colour:  # a grey colour image: RGB in sRGB (red-only is linear)
        pixels = np.repeat(pixels, 3, axis=2)
    channels = pixels.shape[2]
    formats = {1: "R8", 3: "R8G8B8", 4: "R8G8B8A8"}
    vk_format = getattr(pyktx.VkFormat, f"VK_FORMAT_{formats[channels]}_"
                                        f"{'SRGB' if colour else 'UNORM'}")
    levels = _mip_chain(pixels)
    texture = pyktx.KtxTexture2.create(
        pyktx.KtxTextureCreateInfo(gl_internal_format=None, base_width=width,
                                   base_height=height, base_depth=1, vk_format=vk_format,
                                   num_levels=len(levels)),
        pyktx.KtxTextureCreateStorage.ALLOC)
    for level, image in enumerate(levels):
        texture.set_image_from_memory(level, 0, 0, image.tobytes())
    params = pyktx.KtxBasisParams()
    params.thread_count = 2
    if not colour:
        params.normal_map = False  # the channels are kept as they are, whatever they hold
        if hasattr(params, "codec"):  # pyktx 5 names the codec, 4.x has a uastc flag
            params.codec = pyktx.ktx_basis_codec.KtxBasisCodec.UASTC_LDR_4x4
        else:
            params.uastc = True
        params.uastc_flags = pyktx.KtxPackUastcFlagBits.DEFAULT
    texture.compress_basis(params)
    if not colour:
        texture.deflate_zstd(_ZSTD_LEVEL)
    data = bytearray(texture.write_to_memory())
    if not colour:
        # libktx describes every image as BT.709; KHR_texture_basisu wants data
        # (non-colour) images' primaries unspecified, and pyktx has no setter for them: the
        # byte after the colour model in the DFD's basic block
        data[struct.unpack_from("<I", data, 48)[0] + 13] = 0  # KHR_DF_PRIMARIES_UNSPECIFIED
    return bytes(data)


def _mip_chain(pixels):
    """``pixels`` and each level below it down to 1 x 1: the mean of 2 x 2 texels of the
    level above (sides halved and rounded down, as the mip levels of KTX2 and GPUs are)."""
    levels = [np.ascontiguousarray(pixels)]
    while max(levels[-1].shape[:2]) > 1:
        above = levels[-1].astype(np.float32)
        height, width = above.shape[:2]
        if height > 1:
            above = (above[0:height - height % 2:2] + above[1:height:2]) / 2
        if width > 1:
            above = (above[:, 0:width - width % 2:2] + above[:, 1:width:2]) / 2
        levels.append(np.round(above).astype(np.uint8))
    return levels


def ktx2_decode(data, fail, max_pixels):
    """The ``(H, W, C)`` uint8 pixels (row 0 at the top) of a KTX2 file's base level,
    transcoded to RGBA and its alpha dropped where it is all opaque; ``fail(problem)``
    refuses a file libktx cannot read, or one of more than ``max_pixels`` pixels (from the
    header, before anything is decoded).

    libktx reads in a process of its own (:mod:`pvtexmap._ktx2_worker`): it crashes on
    some corrupt files, which then are refused like any other."""
    data = bytes(data)
    if len(data) < 80 or data[:12] != KTX2_MAGIC:
        fail("its image is not KTX 2 data (no KTX 2 identifier, or shorter than its header)")
    width, height = struct.unpack_from("<II", data, 20)
    if width * height > max_pixels:
        fail(f"its KTX2 image declares {width} x {height} pixels, more than the "
             f"{max_pixels} allowed (max_pixels)")
    _library("ktx2")  # the extra named here, in this process, when it is missing
    worker = subprocess.run([sys.executable, str(_WORKER)], input=data, capture_output=True,
                            check=False)
    message = worker.stderr.decode(errors="replace").strip()
    if worker.returncode == _NO_PYKTX:
        raise AdvisedImportError(f"KTX2 textures need pyktx, which the process reading them "
                                 f"cannot import ({message})", advice="ktx2")
    if worker.returncode:
        fail(f"its KTX2 data cannot be read by libktx "
             f"({message or f'it ended the process reading it, status {worker.returncode}'})")
    width, height = struct.unpack_from("<II", worker.stdout)
    base = worker.stdout[8:]
    channels = len(base) // max(1, width * height)
    if channels not in (1, 2, 3, 4) or len(base) != width * height * channels:
        fail(f"its KTX2 image decodes to {len(base)} bytes, not {width} x {height} pixels")
    pixels = np.frombuffer(base, np.uint8).reshape(height, width, channels)
    if channels == 4 and np.all(pixels[:, :, 3] == 255):
        pixels = pixels[:, :, :3]
    return np.array(pixels)
