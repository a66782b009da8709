"""The codecs of compressed glTF: ``KHR_draco_mesh_compression`` and ``EXT_meshopt_compression``.

Each codec is the library made for it, an optional extra: Google's Draco
through DracoPy (``pip install 'pvtexmap[draco]'``) and meshoptimizer through
its Python binding (``pip install 'pvtexmap[meshopt]'``); asking for one that
is missing raises an :class:`~pvtexmap._checks.AdvisedImportError` naming the
extra. :mod:`pvtexmap.gltffile` builds and checks the glTF around them; this
module only turns arrays into bytes and back, and checks what a decoder
returns against what the file declares before anything uses it.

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

import numpy as np

from ._checks import AdvisedImportError

CODECS = ("draco", "meshopt")
DRACO, MESHOPT = "KHR_draco_mesh_compression", "EXT_meshopt_compression"
# the quantization defaults, glTF-Transform's
BITS = {"position_bits": 14, "normal_bits": 10, "texcoord_bits": 12}
# the options of pvtexmap.ops.save that only compression reads
OPTIONS = ("compress", *BITS)
_RANGES = {"position_bits": (1, 16), "normal_bits": (2, 16), "texcoord_bits": (1, 16)}


def _library(codec):
    """The module of ``codec`` ("draco" or "meshopt"), or an AdvisedImportError naming the
    extra."""
    try:
        if codec == "draco":
            import DracoPy as module
        else:
            import meshoptimizer as module
    except ImportError as error:
        package = "DracoPy" if codec == "draco" else "meshoptimizer"
        raise AdvisedImportError(f"{codec} compression needs {package}, an optional extra, "
                                 f"which cannot be imported ({error})", advice=codec) from None
    return module


def check_options(compress, bits):
    """``compress`` and the quantization ``bits`` (a dict), checked; a ValueError says what to
    pass."""
    if compress is not None and compress not in CODECS:
        raise ValueError(f"compress must be one of {', '.join(map(repr, CODECS))} or None, got "
                         f"{compress!r}")
    for name, value in bits.items():
        low, high = _RANGES[name]
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
                or not low <= value <= high:
            raise ValueError(f"{name} must be an integer from {low} to {high}, got {value!r}")
    if compress is not None:
        _library(compress)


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
