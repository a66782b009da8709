"""glTF 2.0 (``.gltf`` + ``.bin`` + images, or one ``.glb``) in and out.

A file may come from anyone, so the reader believes nothing in it before it
is checked: the GLB container is parsed here (header, chunk lengths, types,
order and alignment), the JSON by the standard library with NaN and infinity
refused, and every property the reader uses is taken through one set of
getters that check its JSON type and every index against the array it
indexes. Accessors are checked against their buffer views and
buffers (offsets, strides, alignment and lengths, in Python's unbounded
integers, before anything is allocated) and decoded with numpy; index values
are checked against the vertex count and float data for NaN and infinity;
the node hierarchy must be a set of trees. Buffers and images that the file
names are opened only through the caller's
:class:`~pvtexmap.fileaccess.ModelFolder` (inside the model's folder or a
search path, never a network); data URIs are decoded in memory. A refusal is
a :class:`~pvtexmap.fileaccess.FileFormatError` naming the file, the element
and the rule: the section of the glTF 2.0 specification, or the Khronos glTF
Validator's code for it.

The writer builds the JSON as plain dictionaries for the standard library's
encoder (linear in the size of the document, NaN refused), the accessors are
encoded with numpy and every file goes through
:func:`pvtexmap.fileaccess.replacing`.
Conventions (:doc:`/conventions`): glTF's v points down the image, so
``v = 1 - v_gltf`` both ways; ``TANGENT`` is ``(x, y, z, w)``, xyz to
``"Tangents"``, w to ``"Tangent Handedness"``; node transforms are applied on
read. Used through :mod:`pvtexmap.textured`, which picks a format by
the file's suffix; the types come from :mod:`pvtexmap.texturedtypes`.
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import struct
import urllib.parse
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import fields as dataclass_fields
from pathlib import Path

import numpy as np

from . import gltfcompress
from ._version import __version__
from .fileaccess import MAX_FILE_BYTES, MAX_IMAGE_BYTES, FileFormatError, fault, replacing
from .imagedata import decode_image, encode_png
from .names import HANDEDNESS, NORMALS, TANGENTS, TCOORDS
from .texturedtypes import (Material, MaterialWarning, Parsed, dropped_fields, encoding_of,
                           image_key, image_kind, keep_encoding, used_materials)

_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16,
               5125: np.uint32, 5126: np.float32}
_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_NEAREST, _LINEAR, _LINEAR_MIPMAP_LINEAR = 9728, 9729, 9987
_WRAP_CODES = {"repeat": 10497, "clamp": 33071, "mirror": 33648}
_TRIANGLES, _STRIP, _FAN = 4, 5, 6
_MODES = range(7)  # points, lines, line loop, line strip, triangles, strip, fan
# extensions whose data this reader does not decode: a file that requires one is refused
_KNOWN_EXTENSIONS = {"KHR_materials_emissive_strength", "KHR_materials_unlit",
                     "KHR_mesh_quantization", "KHR_texture_transform", gltfcompress.DRACO,
                     gltfcompress.MESHOPT, gltfcompress.BASISU}
_GLB_MAGIC, _JSON_CHUNK, _BIN_CHUNK = b"glTF", b"JSON", b"BIN\0"
# The numbers the accessors of one file may decode to, every instance of a mesh counted:
# 1 GiB of float32, far above a real model (the 2-million-point sphere of
# benchmarks/bench_files.py decodes 36 million), so that a file cannot ask for memory its
# bytes do not hold (accessors without a bufferView are zeros; one mesh can be instanced by
# every node)
_MAX_VALUES = 1 << 28
# The nodes a file may have, and the mesh instances (nodes with a mesh) of its scene: each
# costs tens of microseconds in Python, so a few megabytes of JSON could otherwise keep the
# reader busy for minutes; real scenes have far fewer
_MAX_NODES, _MAX_INSTANCES = 1 << 17, 1 << 15
# The numbers of accessors without a bufferView (zeros, the base of sparse values, as morph
# targets use them) a file may ask for: a few bytes of JSON could otherwise make a mesh of
# tens of millions of points
_MAX_ZEROS = 1 << 24

# What each accessor the reader decodes may hold, (componentType, normalized): glTF 2.0,
# 3.7.2.1 'Overview' of meshes, and the wider table of KHR_mesh_quantization
_FLOAT = {(5126, False)}
_SMALL_INTEGERS = {(c, n) for c in (5120, 5121, 5122, 5123) for n in (False, True)}
_FORMATS = {  # role: (type, core formats, formats KHR_mesh_quantization adds)
    "POSITION": ("VEC3", _FLOAT, _SMALL_INTEGERS),
    "NORMAL": ("VEC3", _FLOAT, {(5120, True), (5122, True)}),
    "TANGENT": ("VEC4", _FLOAT, {(5120, True), (5122, True)}),
    "TEXCOORD_0": ("VEC2", _FLOAT | {(5121, True), (5123, True)}, _SMALL_INTEGERS),
    "indices": ("SCALAR", {(5121, False), (5123, False), (5125, False)}, set()),
}
# the element a top-level array's entries are called in messages
_ELEMENTS = {"accessors": "accessor", "bufferViews": "bufferView", "buffers": "buffer",
             "images": "image", "materials": "material", "meshes": "mesh", "nodes": "node",
             "samplers": "sampler", "scenes": "scene", "textures": "texture"}
_REQUIRED = object()


def _container(path, data):
    """The JSON text and the binary chunk (a memoryview, or None) of a file's bytes: the
    chunks of a GLB, checked (glTF 2.0, 4.4 'Binary glTF Layout'), or the whole file."""
    if data[:4] != _GLB_MAGIC:
        return data, None

    def refuse(problem, rule):
        raise FileFormatError(path, f"not a glTF 2.0 file: {problem} (glTF 2.0, {rule})")

    if len(data) < 12:
        refuse(f"its GLB header is {len(data)} bytes, not 12",
               "4.4.2 'Header'; validator: GLB_UNEXPECTED_END_OF_HEADER")
    _, version, length = struct.unpack_from("<4sII", data)
    if version != 2:
        refuse(f"it is a GLB of version {version}; pvtexmap reads version 2 (convert an older "
               "file first, for example with gltf-pipeline)",
               "4.4.2 'Header'; validator: GLB_INVALID_VERSION")
    if length > len(data):
        refuse(f"its header gives a length of {length} bytes, but the file has {len(data)}",
               "4.4.2 'Header'; validator: GLB_LENGTH_MISMATCH")
    if length < len(data):  # the validator's GLB_EXTRA_DATA, a warning
        warnings.warn(f"{str(path)!r}: the {len(data) - length} bytes after the {length} its GLB "
                      "header gives are ignored", stacklevel=4)
    text = binary = None
    offset, number = 12, 0
    while offset < length:
        if offset + 8 > length:
            refuse(f"chunk {number}'s header at byte {offset} runs past the end",
                   "4.4.3.1 'Overview' of chunks; validator: GLB_UNEXPECTED_END_OF_CHUNK_HEADER")
        size, kind = struct.unpack_from("<I4s", data, offset)
        start = offset + 8
        if size % 4:
            refuse(f"chunk {number}'s length {size} is not a multiple of 4",
                   "4.4.3.1 'Overview' of chunks; validator: GLB_CHUNK_LENGTH_UNALIGNED")
        if start + size > length:
            refuse(f"chunk {number} ({size} bytes from byte {start}) runs past the file's "
                   f"{length} bytes", "4.4.3.1 'Overview' of chunks; validator: GLB_CHUNK_TOO_BIG")
        if (kind == _JSON_CHUNK) != (number == 0):
            refuse(f"chunk {number} is of type {kind!r}; the JSON chunk comes first, once",
                   "4.4.3.2 'Structured JSON Content'; validator: GLB_UNEXPECTED_FIRST_CHUNK")
        if kind == _BIN_CHUNK and number != 1:
            refuse(f"chunk {number} is a BIN chunk; the one BIN chunk comes second",
                   "4.4.3.3 'Binary buffer'; validator: GLB_UNEXPECTED_BIN_CHUNK")
        if kind in (_JSON_CHUNK, _BIN_CHUNK):
            if size == 0:
                refuse(f"its {kind.rstrip(bytes(1)).decode()} chunk is empty",
                       "4.4.3.1 'Overview' of chunks; validator: GLB_EMPTY_CHUNK")
            chunk = memoryview(data)[start:start + size]
            if kind == _JSON_CHUNK:
                text = chunk
            else:
                binary = chunk
        # chunks of other types belong to extensions: ignored, as the format says
        offset, number = start + size, number + 1
    if text is None:
        refuse("it has no chunks", "4.4.3.2 'Structured JSON Content'")
    return text, binary


def _parse_json(path, text):
    """The JSON object of a glTF file; NaN, infinity, numbers past double range and
    malformed JSON refused."""
    nonfinite = []

    def number(literal):
        value = float(literal)
        if not math.isfinite(value):
            nonfinite.append(literal)
        return value

    def integer(literal):
        value = int(literal)
        if abs(value) >= 2 ** 1024:  # no double holds it: float() would overflow
            nonfinite.append(literal if len(literal) < 20 else f"{literal[:16]}...")
            return math.inf
        return value

    def constant(literal):
        nonfinite.append(literal)
        return math.nan

    try:
        document = json.loads(bytes(text).decode("utf-8-sig"), parse_float=number,
                              parse_int=integer, parse_constant=constant)
    except (ValueError, RecursionError) as error:  # UnicodeDecodeError is a ValueError
        raise FileFormatError(path, f"not a glTF 2.0 file: its JSON is not valid ({error}) "
                              "(glTF 2.0, 2.7 'JSON Encoding')") from None
    if not isinstance(document, dict):
        raise FileFormatError(path, "not a glTF 2.0 file: its JSON is not an object "
                              "(glTF 2.0, 2.7 'JSON Encoding')")
    if nonfinite:
        element, where = _first_nonfinite(document)
        raise FileFormatError(path, f"its {where} is {nonfinite[0]}, a number JSON does not "
                              "have (JSON numbers are finite doubles: glTF 2.0, 2.7 'JSON "
                              "Encoding')", element=element)
    return document


def _first_nonfinite(document):
    """(element, property) naming the first NaN or infinite number in a parsed JSON
    document, depth first in the file's order (a loop, not recursion: JSON may nest deep)."""
    stack = [((), document)]
    while stack:
        where, value = stack.pop()
        if isinstance(value, float) and not math.isfinite(value):
            break
        if isinstance(value, dict):
            stack.extend(((*where, key), item) for key, item in reversed(value.items()))
        elif isinstance(value, list):
            stack.extend(((*where, i), item) for i, item in reversed(list(enumerate(value))))
    else:  # the number was a repeated key's, which the later value replaced
        where = ()
    element = None
    if len(where) >= 2 and where[0] in _ELEMENTS and isinstance(where[1], int):
        element, where = f"{_ELEMENTS[where[0]]} {where[1]}", where[2:]
    text = "".join(f"[{part}]" if isinstance(part, int) else f".{part}" for part in where)
    return element, (text.lstrip(".") or "value")


def _is_integer(value):
    # glTF 2.0, 2.7: an integer property may be written 100, 100.0 or 1e2
    return (isinstance(value, int) and not isinstance(value, bool)
            or isinstance(value, float) and value.is_integer())


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _shown(value):
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


class _Document:
    """A glTF file's JSON and binary chunk, read through checks.

    Every property the reader uses is taken with a method here, which refuses
    (:class:`FileFormatError` naming the element) a missing required property,
    a value of the wrong JSON type and an index past the array it indexes;
    buffers, buffer views and accessors are checked against each other before
    their bytes are used.
    """

    def __init__(self, path, folder, document, binary):
        self.path, self.folder, self.json, self.binary = path, folder, document, binary
        self._arrays, self._buffers, self._decoded, self.decoded = {}, {}, {}, 0
        self._zeros = 0  # the numbers of accessors without a bufferView
        self._meshopt = {}  # bufferView: its decoded EXT_meshopt_compression bytes
        self.quantized = "KHR_mesh_quantization" in self.strings(document, "extensionsUsed",
                                                                  None)

    @classmethod
    def load(cls, path, folder):
        text, binary = _container(path, folder.read_bytes(path))
        return cls(path, folder, _parse_json(path, text), binary)

    def fail(self, element, problem, advice=None):
        raise FileFormatError(self.path, problem, element=element, advice=advice)

    # -- properties ------------------------------------------------------------------

    def get(self, owner, key, element, check, what, default=_REQUIRED):
        """``owner[key]`` when ``check`` accepts it, ``default`` when it is absent."""
        if key not in owner:
            if default is _REQUIRED:
                self.fail(element, f"has no {key!r}, which glTF 2.0 requires (validator: "
                          "UNDEFINED_PROPERTY)")
            return default
        value = owner[key]
        if not check(value):
            self.fail(element, f"its {key!r} is {_shown(value)}, not {what} (the glTF 2.0 "
                      "schema; validator: TYPE_MISMATCH)")
        return value

    def integer(self, owner, key, element, *, minimum=0, default=_REQUIRED):
        value = self.get(owner, key, element, _is_integer, "an integer", default)
        if key not in owner:
            return value
        value = int(value)
        if value < minimum:
            self.fail(element, f"its {key!r} is {value}, less than {minimum} (the glTF 2.0 "
                      "schema; validator: VALUE_NOT_IN_RANGE)")
        return value

    def index(self, owner, key, element, array, *, required=False):
        """The index ``owner[key]`` into the top-level ``array``, or None when it is
        optional and absent."""
        value = self.integer(owner, key, element, default=_REQUIRED if required else None)
        if value is not None:
            self.check_index(value, element, array, key)
        return value

    def check_index(self, value, element, array, key):
        count = len(self.array(array))
        if value >= count:
            self.fail(element, f"its {key!r} {value} is past the {count} {array} of the file "
                      "(glTF 2.0, 3.3 'Indices and Names'; validator: UNRESOLVED_REFERENCE)")

    def indices(self, owner, key, element, array):
        """The list of distinct indices ``owner[key]`` into ``array`` ([] when absent)."""
        values = self.get(owner, key, element, lambda v: isinstance(v, list)
                          and all(map(_is_integer, v)), "an array of integers", [])
        values = [int(v) for v in values]
        for value in values:
            if value < 0:
                self.fail(element, f"its {key!r} holds {value}, not an index (validator: "
                          "INVALID_INDEX)")
            self.check_index(value, element, array, key)
        if len(set(values)) < len(values):
            self.fail(element, f"its {key!r} lists an index twice (the glTF 2.0 schema; "
                      "validator: DUPLICATE_ELEMENTS)")
        return values

    def numbers(self, owner, key, element, length):
        """``owner[key]``, an array of ``length`` numbers, as floats; None when absent."""
        values = self.get(owner, key, element, lambda v: isinstance(v, list)
                          and len(v) == length and all(map(_is_number, v)),
                          f"an array of {length} numbers", None)
        return None if values is None else [float(v) for v in values]

    def string(self, owner, key, element, default=_REQUIRED):
        return self.get(owner, key, element, lambda v: isinstance(v, str), "a string", default)

    def strings(self, owner, key, element):
        return self.get(owner, key, element, lambda v: isinstance(v, list)
                        and all(isinstance(s, str) for s in v), "an array of strings", [])

    def object(self, owner, key, element, default=_REQUIRED):
        return self.get(owner, key, element, lambda v: isinstance(v, dict), "a JSON object",
                        default)

    def objects(self, owner, key, element, default=_REQUIRED):
        return self.get(owner, key, element, lambda v: isinstance(v, list)
                        and all(isinstance(item, dict) for item in v),
                        "an array of JSON objects", default)

    def array(self, name):
        """The top-level array ``name`` ([] when absent)."""
        if name not in self._arrays:
            self._arrays[name] = self.objects(self.json, name, None, [])
        return self._arrays[name]

    # -- binary data -----------------------------------------------------------------

    def resource(self, uri, element, *, optional=False, limit=MAX_FILE_BYTES, length=None):
        """The bytes of a buffer's or image's ``uri``: a base64 data URI decoded, or a file
        through the ModelFolder (no more than its first ``length`` bytes, refused past
        ``limit``); None for an optional one (an image) that is not opened."""
        if uri.startswith("data:"):
            header, comma, payload = uri.partition(",")
            if not comma or not header.endswith(";base64"):
                self.fail(element, "its data URI is not base64 (data:<type>;base64,<data>: "
                          "glTF 2.0, 2.8 'URIs')")
            if len(payload) // 4 * 3 > limit:
                self.fail(element, f"its data URI holds more than the {limit} bytes this "
                          "reader takes")
            try:
                return base64.b64decode(payload, validate=True)
            except (binascii.Error, ValueError) as error:
                self.fail(element, f"its data URI is not valid base64 ({error})")
        path = self.folder.resolve(uri, uri=True, what=element, warn=optional)
        if path is None and not optional:
            folders = " or ".join(repr(str(root)) for root in self.folder.roots)
            self.fail(element, f"its uri {uri!r} names no file inside {folders}, and the mesh "
                      "cannot be read without it", advice="outside")
        if path is None:
            return None
        return self.folder.read_bytes(path, limit=limit, length=length, element=element)

    def buffer(self, index):
        """The bytes of buffer ``index`` (its ``byteLength`` of them), read once."""
        if index not in self._buffers:
            element = f"buffer {index}"
            buffer = self.array("buffers")[index]
            length = self.integer(buffer, "byteLength", element, minimum=1)
            uri = self.string(buffer, "uri", element, None)
            if uri is not None:
                data = self.resource(uri, element, length=length)
            elif index == 0 and self.binary is not None:
                data = self.binary
            else:
                self.fail(element, "has no uri, and only buffer 0 of a GLB file with a BIN "
                          "chunk may go without (glTF 2.0, 3.6.1.2 'GLB-stored Buffer'; "
                          "validator: BUFFER_MISSING_GLB_DATA)")
            if len(data) < length:
                self.fail(element, f"holds {len(data)} bytes, fewer than its byteLength "
                          f"{length} (glTF 2.0, 3.6.1.1 'Overview' of buffers; validator: "
                          "BUFFER_BYTE_LENGTH_MISMATCH)")
            self._buffers[index] = memoryview(data)[:length]
        return self._buffers[index]

    def view(self, index):
        """(bytes, byteOffset in its buffer, byteStride or None) of bufferView ``index``; an
        EXT_meshopt_compression view decoded (once), at offset 0."""
        element = f"bufferView {index}"
        view = self.array("bufferViews")[index]
        buffer = self.index(view, "buffer", element, "buffers", required=True)
        offset = self.integer(view, "byteOffset", element, default=0)
        length = self.integer(view, "byteLength", element, minimum=1)
        stride = self.integer(view, "byteStride", element, minimum=4, default=None)
        if stride is not None and (stride > 252 or stride % 4):
            self.fail(element, f"its byteStride {stride} is not a multiple of 4 from 4 to 252 "
                      "(the glTF 2.0 schema; validator: VALUE_MULTIPLE_OF)")
        compressed = self.object(self.object(view, "extensions", element, {}),
                                 gltfcompress.MESHOPT, element, None)
        if compressed is not None:
            if index not in self._meshopt:
                self._meshopt[index] = self._unpack(compressed, length, element)
            return self._meshopt[index], 0, stride
        data = self.buffer(buffer)
        if offset + length > len(data):
            self.fail(element, f"byteOffset {offset} + byteLength {length} runs past buffer "
                      f"{buffer}'s {len(data)} bytes (validator: BUFFER_VIEW_TOO_LONG)")
        return data[offset:offset + length], offset, stride

    def _unpack(self, compressed, length, element):
        """The ``length`` bytes an EXT_meshopt_compression bufferView decodes to, its
        count, stride and mode checked against them first."""
        where = f"{element} {gltfcompress.MESHOPT}"
        buffer = self.index(compressed, "buffer", where, "buffers", required=True)
        offset = self.integer(compressed, "byteOffset", where, default=0)
        size = self.integer(compressed, "byteLength", where, minimum=1)
        stride = self.integer(compressed, "byteStride", where, minimum=1)
        count = self.integer(compressed, "count", where, minimum=1)
        mode = self.get(compressed, "mode", where, lambda v: v in _MESHOPT_MODES,
                        f"one of {', '.join(_MESHOPT_MODES)}")
        kind = self.get(compressed, "filter", where, lambda v: v in _MESHOPT_FILTERS,
                        f"one of {', '.join(_MESHOPT_FILTERS)}", "NONE")
        if (stride not in (2, 4) if mode != "ATTRIBUTES" else stride % 4 or stride > 256):
            self.fail(where, f"its byteStride {stride} is not one {mode} data may have "
                      "(EXT_meshopt_compression: 2 or 4 for indices, a multiple of 4 up to "
                      "256 for attributes)")
        if kind != "NONE" and (mode != "ATTRIBUTES"
                               or stride not in gltfcompress.FILTER_STRIDES[kind]):
            self.fail(where, f"its filter {kind} does not go with {mode} data of byteStride "
                      f"{stride} (EXT_meshopt_compression, 'Filters')")
        if count * stride != length:
            self.fail(where, f"its count {count} x byteStride {stride} is not the bufferView's "
                      f"byteLength {length} (EXT_meshopt_compression)")
        self._count(length // 4, element)
        data = self.buffer(buffer)
        if offset + size > len(data):
            self.fail(where, f"byteOffset {offset} + byteLength {size} runs past buffer "
                      f"{buffer}'s {len(data)} bytes (validator: BUFFER_VIEW_TOO_LONG)")
        return memoryview(gltfcompress.meshopt_decode(
            data[offset:offset + size], count, stride, mode,
            lambda problem: self.fail(where, problem), kind))

    def provide(self, index, role, values, element):
        """Take ``values`` (decoded by an extension) as accessor ``index`` read as ``role``,
        after checking them against the accessor's type and count."""
        name = f"accessor {index}"
        accessor = self.array("accessors")[index]
        kind = self.string(accessor, "type", name)
        count = self.integer(accessor, "count", name, minimum=1)
        width = _SIZES.get(kind)
        if kind != _FORMATS[role][0] or values.ndim != 2 or values.shape != (count, width):
            self.fail(name, f"it is the {role} of {element}, a {_shown(kind)} of {count} rows, "
                      f"but its compressed data decodes to {values.shape[0]} rows of "
                      f"{values.shape[1] if values.ndim == 2 else 0} values")
        self._count(values.size, name)
        self._decoded[index, role] = values

    def rows(self, owner, element, dtype, width, count, *, strided):
        """``count`` rows of ``width`` values at ``owner``'s bufferView and byteOffset, a
        copy (the view's byteStride apart when ``strided``, else packed)."""
        view = self.index(owner, "bufferView", element, "bufferViews", required=True)
        offset = self.integer(owner, "byteOffset", element, default=0)
        data, start, stride = self.view(view)
        size = dtype.itemsize * width
        stride = stride if strided and stride is not None else size
        if offset % dtype.itemsize or (start + offset) % dtype.itemsize:
            self.fail(element, f"its byteOffset {offset} (byte {start + offset} of its buffer) "
                      f"is not a multiple of its component size {dtype.itemsize} (glTF 2.0, "
                      "3.6.2.4 'Data Alignment'; validator: ACCESSOR_OFFSET_ALIGNMENT)")
        if stride < size:  # a byteStride is a multiple of 4, so of every component size
            self.fail(element, f"bufferView {view}'s byteStride {stride} is less than its rows' "
                      f"{size} bytes (glTF 2.0, 3.6.2.4 'Data Alignment'; validator: "
                      "ACCESSOR_SMALL_BYTESTRIDE)")
        if offset + stride * (count - 1) + size > len(data):
            apart = f" {stride} bytes apart" if stride != size else ""
            self.fail(element, f"byteOffset {offset} + {count} rows of {size} bytes{apart} "
                      f"runs past bufferView {view}'s {len(data)} bytes (glTF 2.0, 3.6.2.4 "
                      "'Data Alignment'; validator: ACCESSOR_TOO_LONG)")
        return np.ndarray((count, width), dtype, buffer=data, offset=offset,
                          strides=(stride, dtype.itemsize)).copy()

    def accessor(self, index, role, element):
        """The values of accessor ``index``, read as the ``role`` (an attribute's name, or
        ``"indices"``) of ``element``: (count, components), float32 for normalized ints.

        Each (accessor, role) is checked and decoded once; every read counts towards the
        numbers the file decodes (a mesh instanced by many nodes, each instance), and gets
        its own copy."""
        if (index, role) in self._decoded:
            values = self._decoded[index, role]
            self._count(values.size, f"accessor {index}")
            return values.copy()
        values = self._accessor(index, role, element)
        self._decoded[index, role] = values
        return values.copy()

    def _count(self, numbers, name):
        self.decoded += numbers
        if self.decoded > _MAX_VALUES:
            self.fail(name, f"its {numbers} numbers take those this file decodes past "
                      f"{_MAX_VALUES}, more than a real model needs (a mesh instanced by "
                      "very many nodes, or accessors of zeros?)")

    def _accessor(self, index, role, element):
        name = f"accessor {index}"
        accessor = self.array("accessors")[index]
        component = self.integer(accessor, "componentType", name)
        kind = self.string(accessor, "type", name)
        normalized = self.get(accessor, "normalized", name, lambda v: isinstance(v, bool),
                              "true or false", False)
        count = self.integer(accessor, "count", name, minimum=1)
        shape, formats, quantized = _FORMATS[role]
        if self.quantized:
            formats = formats | quantized
        if kind != shape or (component, normalized) not in formats:
            allowed = ", ".join(f"{c}{' normalized' if n else ''}" for c, n in sorted(formats))
            self.fail(name, f"it is the {role} of {element}, which must be a {shape} of "
                      f"componentType {allowed}, not a {_shown(kind)} of {component}"
                      f"{' normalized' if normalized else ''} (glTF 2.0, 3.7.2.1 'Overview' "
                      "of meshes; validator: MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT)")
        dtype, width = np.dtype(_COMPONENTS[component]), _SIZES[kind]
        self._count(count * width, name)
        if "bufferView" in accessor:
            values = self.rows(accessor, name, dtype, width, count, strided=True)
        else:  # zeros, then the sparse values (glTF 2.0, 3.6.2.3 'Sparse Accessors')
            self._zeros += count * width
            if self._zeros > _MAX_ZEROS:
                self.fail(name, f"it has no bufferView, so its {count} rows are zeros the file "
                          f"does not hold; with the others like it, more than the {_MAX_ZEROS} "
                          "numbers pvtexmap makes up (a real model stores its vertices)")
            values = np.zeros((count, width), dtype)
        sparse = self.object(accessor, "sparse", name, None)
        if sparse is not None:
            self._sparse(values, sparse, f"{name} sparse", dtype, width)
        if normalized:
            scale = float(np.iinfo(dtype).max)
            values = np.maximum(values / scale, -1.0).astype(np.float32)
        return values

    def _sparse(self, values, sparse, element, dtype, width):
        """Write a sparse accessor's values over ``values``, its indices checked."""
        count = self.integer(sparse, "count", element, minimum=1)
        if count > len(values):
            self.fail(element, f"its count {count} is more than the accessor's {len(values)} "
                      "rows (glTF 2.0, 3.6.2.3 'Sparse Accessors'; validator: "
                      "ACCESSOR_SPARSE_COUNT_OUT_OF_RANGE)")
        indices = self.object(sparse, "indices", element)
        component = self.integer(indices, "componentType", f"{element} indices")
        if component not in (5121, 5123, 5125):
            self.fail(f"{element} indices", f"its componentType {component} is not 5121, 5123 "
                      "or 5125 (the glTF 2.0 schema; validator: VALUE_NOT_IN_LIST)")
        rows = self.rows(indices, f"{element} indices", np.dtype(_COMPONENTS[component]), 1,
                         count, strided=False).ravel().astype(np.int64)
        wrong = np.flatnonzero(rows[1:] <= rows[:-1])
        if wrong.size:
            self.fail(f"{element} indices", f"row {wrong[0] + 1} is {rows[wrong[0] + 1]}, not "
                      f"more than the row before ({rows[wrong[0]]}): sparse indices increase "
                      "strictly (glTF 2.0, 3.6.2.3 'Sparse Accessors'; validator: "
                      "ACCESSOR_SPARSE_INDICES_NON_INCREASING)")
        if rows[-1] >= len(values):
            self.fail(f"{element} indices", f"row {count - 1} is {rows[-1]}, past the "
                      f"accessor's {len(values)} rows (glTF 2.0, 3.6.2.3 'Sparse Accessors'; "
                      "validator: ACCESSOR_SPARSE_INDEX_OOB)")
        values[rows] = self.rows(self.object(sparse, "values", element), f"{element} values",
                                 dtype, width, count, strided=False)


def _node_matrix(doc, node, element):
    """The 4 x 4 local transform of a node (its matrix, or T * R * S), checked."""
    matrix = doc.numbers(node, "matrix", element, 16)
    translation, rotation, scale = (doc.numbers(node, key, element, length) for key, length
                                    in (("translation", 3), ("rotation", 4), ("scale", 3)))
    if matrix is not None:
        if (translation, rotation, scale) != (None, None, None):
            doc.fail(element, "has a matrix and translation, rotation or scale: one or the "
                     "other (glTF 2.0, 3.5.3 'Transformations'; validator: NODE_MATRIX_TRS)")
        matrix = np.array(matrix).reshape(4, 4).T  # stored column by column
        if not np.array_equal(matrix[3], (0.0, 0.0, 0.0, 1.0)):
            doc.fail(element, f"its matrix's last row is {matrix[3].tolist()}, not [0, 0, 0, 1], "
                     "so it is no translation, rotation and scale (glTF 2.0, 3.5.3 "
                     "'Transformations'; validator: NODE_MATRIX_NON_TRS)")
        return matrix
    matrix = np.eye(4)
    x, y, z, w = rotation if rotation is not None else (0.0, 0.0, 0.0, 1.0)
    rotation = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    matrix[:3, :3] = rotation * np.asarray(scale if scale is not None else (1.0, 1.0, 1.0))
    matrix[:3, 3] = translation if translation is not None else (0.0, 0.0, 0.0)
    return matrix


def _mesh_instances(doc):
    """(node, mesh index, world matrix) of every node with a mesh in the default scene.

    The hierarchy is checked first (glTF 2.0, 3.5.2 'Nodes and Hierarchy': disjoint
    strict trees), so the walk visits every node once and ends.
    """
    nodes = doc.array("nodes")
    if len(nodes) > _MAX_NODES:
        doc.fail(None, f"it has {len(nodes)} nodes; pvtexmap reads files of at most "
                 f"{_MAX_NODES} (merge the scene's nodes first, for example with "
                 "gltf-transform flatten and join)")
    children = [doc.indices(node, "children", f"node {i}", "nodes") for i, node in enumerate(nodes)]
    parent = {}
    for index, kids in enumerate(children):
        for child in kids:
            if child in parent:
                doc.fail(f"node {child}", f"is a child of node {parent[child]} and of node "
                         f"{index}; a node has one parent at most (glTF 2.0, 3.5.2 'Nodes and "
                         "Hierarchy'; validator: NODE_PARENT_OVERRIDE)")
            parent[child] = index
    roots = [i for i in range(len(nodes)) if i not in parent]
    reached = _descendants(roots, children)
    if len(reached) < len(nodes):  # one parent each, so the nodes no root reaches hang on a loop
        node, seen = min(set(range(len(nodes))) - reached), set()
        while node not in seen:
            seen.add(node)
            node = parent[node]
        loop = [node]
        while parent[loop[-1]] != node:
            loop.append(parent[loop[-1]])
        doc.fail(f"node {node}", "is its own ancestor (child to parent: "
                 f"{' -> '.join(map(str, loop + [node]))}); the node hierarchy must be trees "
                 "(glTF 2.0, 3.5.2 'Nodes and Hierarchy'; validator: NODE_LOOP)")
    scenes = doc.array("scenes")
    scene = doc.index(doc.json, "scene", None, "scenes")
    if scenes:
        scene = 0 if scene is None else scene
        roots = doc.indices(scenes[scene], "nodes", f"scene {scene}", "nodes")
        for root in roots:
            if root in parent:
                doc.fail(f"scene {scene}", f"lists node {root}, a child of node "
                         f"{parent[root]}; a scene lists root nodes (glTF 2.0, 3.5.2 'Nodes "
                         "and Hierarchy'; validator: SCENE_NON_ROOT_NODE)")
    stack = [(i, np.eye(4)) for i in reversed(roots)]
    while stack:
        index, above = stack.pop()
        element = f"node {index}"
        with np.errstate(over="ignore", invalid="ignore"):  # refused just below
            matrix = above @ _node_matrix(doc, nodes[index], element)
        if not np.isfinite(matrix).all():
            doc.fail(element, "its world transform (its own times its ancestors') overflows "
                     "double precision")
        mesh = doc.index(nodes[index], "mesh", element, "meshes")
        if mesh is not None:
            yield index, mesh, matrix
        stack.extend((child, matrix) for child in reversed(children[index]))


def _descendants(roots, children):
    found, stack = set(), list(roots)
    while stack:
        node = stack.pop()
        found.add(node)
        stack.extend(children[node])
    return found


def _triangles(mode, indices, count):
    """Triangle corners (M, 3) of a primitive's indices (or 0..count-1 without)."""
    ids = np.arange(count) if indices is None else indices.reshape(-1)
    if mode == _TRIANGLES:
        return ids[:ids.size // 3 * 3].reshape(-1, 3)
    if mode == _STRIP:
        k = np.arange(max(ids.size - 2, 0))
        even = k % 2 == 0
        return np.stack([ids[k], ids[np.where(even, k + 1, k + 2)],
                         ids[np.where(even, k + 2, k + 1)]], axis=1)
    k = np.arange(1, max(ids.size - 1, 1))  # a fan
    return np.stack([np.full(k.size, ids[0]), ids[k], ids[k + 1]], axis=1)


def _unit(vectors):
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


class _Images:
    """Decoded images and materials, each once however many primitives use them."""

    def __init__(self, doc, max_pixels):
        self._doc, self._max_pixels = doc, max_pixels
        self._images, self._sources, self._materials = {}, {}, {}
        self.transformed = []  # the textures with a KHR_texture_transform
        self.unread = {}  # extension: the materials whose extension no field holds

    def image(self, index):
        """The pixels of image ``index``, or None when the file it names is not opened."""
        if index not in self._images:
            doc, element = self._doc, f"image {index}"
            image = doc.array("images")[index]
            uri = doc.string(image, "uri", element, None)
            if ("bufferView" in image) == (uri is not None):
                doc.fail(element, "has both a uri and a bufferView, or neither: one of the two "
                         "(glTF 2.0, 3.8.3 'Images'; validator: ONE_OF_MISMATCH)")
            # one decode per source, however many images name it (a few bytes of JSON
            # could otherwise have one large picture decoded many times)
            source = (("view", doc.index(image, "bufferView", element, "bufferViews"))
                      if uri is None else ("uri", uri))
            if source not in self._sources:
                if uri is None:
                    data = doc.view(source[1])[0]
                else:  # a file that is not opened leaves the material without it, with a warning
                    data = doc.resource(uri, element, optional=True, limit=MAX_IMAGE_BYTES)
                pixels = None
                if data is not None and bytes(data[:12]) == gltfcompress.KTX2_MAGIC:
                    pixels = gltfcompress.ktx2_decode(
                        data, lambda problem: doc.fail(element, problem), self._max_pixels)
                elif data is not None:
                    try:
                        pixels = decode_image(data, name=element, max_pixels=self._max_pixels)
                    except ValueError as error:  # the image's fault, and what to do
                        text, advice = fault(error)
                        doc.fail(element, text.removeprefix(f"cannot read {element}: "), advice)
                    if image_kind(data):  # written again as these bytes while unchanged
                        keep_encoding(pixels, data)
                self._sources[source] = pixels
            self._images[index] = self._sources[source]
        return self._images[index]

    def texture(self, owner, key, element):
        """(pixels, sampler index, KHR_texture_transform) of the textureInfo ``owner[key]``,
        or (None, None, None)."""
        doc = self._doc
        info = doc.object(owner, key, element, None)
        if info is None:
            return None, None, None
        where = f"{element} {key}"
        index = doc.index(info, "index", where, "textures", required=True)
        texcoord = doc.integer(info, "texCoord", where, default=0)
        extensions = doc.object(info, "extensions", where, {})
        self._unread(extensions, ("KHR_texture_transform",), element)
        transform = doc.object(extensions, "KHR_texture_transform",
                               f"{where} KHR_texture_transform", None)
        if transform is not None:
            transform, texcoord = self._transform(transform, f"{where} KHR_texture_transform",
                                                  texcoord)
            self.transformed.append(f"{element}'s {key}")
        if texcoord:
            warnings.warn(f"{str(doc.path)!r}: the {key} of {element} uses "
                          f"TEXCOORD_{texcoord}; read as if it used TEXCOORD_0", stacklevel=5)
        texture = doc.array("textures")[index]
        source = self._source(texture, f"texture {index}")
        sampler = doc.index(texture, "sampler", f"texture {index}", "samplers")
        pixels = None if source is None else self.image(source)
        return (None, None, None) if pixels is None else (pixels, sampler, transform)

    def _source(self, texture, element):
        """The image a texture shows: its KHR_texture_basisu (KTX2) image, unless it has
        another and pyktx is missing."""
        doc = self._doc
        source = doc.index(texture, "source", element, "images")
        basisu = doc.object(doc.object(texture, "extensions", element, {}), gltfcompress.BASISU,
                            element, None)
        if basisu is None or (source is not None and not gltfcompress.available("ktx2")):
            return source
        return doc.index(basisu, "source", f"{element} {gltfcompress.BASISU}", "images",
                         required=True)

    def _unread(self, extensions, read, element):
        """Note the extensions of ``element`` other than those ``read``."""
        for name in extensions:
            if name not in read:
                self.unread.setdefault(name, []).append(element)

    def _transform(self, transform, where, texcoord):
        """A KHR_texture_transform as a :attr:`Material.transforms` entry (the parts it
        gives), and the texCoord it overrides ``texcoord`` with."""
        doc, kept = self._doc, {}
        for name, length in (("offset", 2), ("scale", 2)):
            values = doc.numbers(transform, name, where, length)
            if values is not None:
                kept[name] = tuple(values)
        rotation = doc.get(transform, "rotation", where, _is_number, "a number", None)
        if rotation is not None:
            kept["rotation"] = float(rotation)
        return kept, doc.integer(transform, "texCoord", where, default=texcoord)

    def material(self, index):
        if index not in self._materials:
            self._materials[index] = (Material("default") if index is None
                                      else self._material(index))
        return self._materials[index]

    def _material(self, index):
        doc, element = self._doc, f"material {index}"
        material = doc.array("materials")[index]
        pbr = doc.object(material, "pbrMetallicRoughness", element, {})
        fields, transforms, samplers = {}, {}, []
        for field, (owner, key) in _TEXTURE_SLOTS.items():
            owner = pbr if owner == "pbr" else material
            pixels, sampler, transform = self.texture(owner, key, element)
            fields[field] = pixels
            if sampler is not None:
                samplers.append(sampler)
            if transform:
                transforms[field] = transform
        for key, name, field in (("normalTexture", "scale", "normal_scale"),
                                 ("occlusionTexture", "strength", "occlusion_strength")):
            value = doc.get(doc.object(material, key, element, {}), name, f"{element} {key}",
                            _is_number, "a number", None)
            if value is not None:
                fields[field] = float(value)
        where = f"{element} pbrMetallicRoughness"
        for key, field in (("metallicFactor", "metallic"), ("roughnessFactor", "roughness")):
            fields[field] = float(doc.get(pbr, key, where, _is_number, "a number", 1.0))
        color = doc.numbers(pbr, "baseColorFactor", where, 4)
        emissive = doc.numbers(material, "emissiveFactor", element, 3)
        extensions = doc.object(material, "extensions", element, {})
        self._unread(extensions, ("KHR_materials_emissive_strength",), element)
        strength = doc.object(extensions, "KHR_materials_emissive_strength", element, {})
        mode = doc.get(material, "alphaMode", element, lambda v: v in _ALPHA_MODES,
                       f"one of {', '.join(_ALPHA_MODES)}", "OPAQUE")
        magnify = wrap = None
        if samplers:  # values outside glTF's lists read as the defaults
            entry = doc.array("samplers")[samplers[0]]
            magnify = doc.integer(entry, "magFilter", f"sampler {samplers[0]}", default=None)
            wrap = doc.integer(entry, "wrapS", f"sampler {samplers[0]}", default=None)
        wraps = {code: name for name, code in _WRAP_CODES.items()}
        fields.update(
            name=doc.string(material, "name", element, "") or f"material_{index}",
            base_color=tuple(color) if color is not None else (1.0, 1.0, 1.0, 1.0),
            method="nearest" if magnify == _NEAREST else "bilinear",
            wrap=wraps.get(wrap, "repeat"),
            emissive_color=tuple(emissive) if emissive is not None else (0.0, 0.0, 0.0),
            emissive_strength=float(doc.get(strength, "emissiveStrength",
                                            f"{element} KHR_materials_emissive_strength",
                                            _is_number, "a number", 1.0)),
            alpha_mode=mode.lower(),
            alpha_cutoff=float(doc.get(material, "alphaCutoff", element, _is_number,
                                       "a number", 0.5)),
            double_sided=doc.get(material, "doubleSided", element,
                                 lambda v: isinstance(v, bool), "true or false", False),
            transforms=transforms)
        try:
            return Material(**fields)
        except ValueError as error:  # a factor out of its range (validator: VALUE_NOT_IN_RANGE)
            doc.fail(element, str(error).removeprefix(f"material {fields['name']!r}: "))


# where each image field of a Material lies in a glTF material: (in pbrMetallicRoughness or
# the material itself, the textureInfo's name)
_TEXTURE_SLOTS = {"texture": ("pbr", "baseColorTexture"),
                  "metallic_roughness": ("pbr", "metallicRoughnessTexture"),
                  "normal_map": ("material", "normalTexture"),
                  "occlusion": ("material", "occlusionTexture"),
                  "emissive": ("material", "emissiveTexture")}
_ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")
# the images that hold colours (sRGB), not data (KHR_texture_basisu's colour spaces)
_COLOUR_FIELDS = ("texture", "emissive")
# the fields of a Material a glTF file holds (OBJ's specular and shininess maps it has not)
_KEPT = {f.name for f in dataclass_fields(Material)} - {"specular", "shininess"}


_VERTEX_ROLES = ("POSITION", "NORMAL", "TEXCOORD_0", "TANGENT")
_MESHOPT_MODES = ("ATTRIBUTES", "TRIANGLES", "INDICES")
_MESHOPT_FILTERS = ("NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL")


def _draco(doc, primitive, attributes, element):
    """Decode a primitive's KHR_draco_mesh_compression data into its accessors (the values
    checked against each accessor's type and count, the indices by the reader after)."""
    extensions = doc.object(primitive, "extensions", element, {})
    draco = doc.object(extensions, gltfcompress.DRACO, element, None)
    if draco is None:
        return
    where = f"{element} {gltfcompress.DRACO}"
    view = doc.index(draco, "bufferView", where, "bufferViews", required=True)
    ids = doc.object(draco, "attributes", where)
    data, _, _ = doc.view(view)
    indices, decoded = gltfcompress.draco_decode(data, lambda problem: doc.fail(where, problem))
    for role in _VERTEX_ROLES:
        if role not in ids:
            continue
        if role not in attributes:
            doc.fail(where, f"it compresses {role}, which the primitive's attributes do not "
                     "name (KHR_draco_mesh_compression)")
        unique = doc.integer(ids, role, f"{where} attributes")
        if unique not in decoded:
            doc.fail(where, f"its {role} is Draco attribute {unique}, which the data does "
                     f"not hold (it holds {sorted(decoded)})")
        doc.provide(attributes[role], role, decoded[unique].astype(np.float32, copy=False),
                    element)
    index = doc.index(primitive, "indices", element, "accessors")
    if index is not None:
        doc.provide(index, "indices", indices.reshape(-1, 1), element)


def _attributes(doc, primitive, element):
    """A primitive's attributes (name: accessor index), every index checked and every count
    the same."""
    attributes = doc.object(primitive, "attributes", element)
    found = {name: doc.index(attributes, name, f"{element} attributes", "accessors",
                             required=True) for name in attributes}
    accessors = doc.array("accessors")
    counts = {name: doc.integer(accessors[i], "count", f"accessor {i}", minimum=1)
              for name, i in found.items()}
    if len(set(counts.values())) > 1:
        doc.fail(element, "its attributes have different counts ("
                 + ", ".join(f"{name} {count}" for name, count in counts.items())
                 + "); all have one (glTF 2.0, 3.7.2.1 'Overview' of meshes; validator: "
                 "MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT)")
    return found


def _indices(doc, index, vertices, element):
    """The values of index accessor ``index`` (flat), each checked against ``vertices``."""
    values = doc.accessor(index, "indices", element).reshape(-1)
    restart = np.iinfo(values.dtype).max
    top = int(values.max())
    if top >= vertices or top == restart:
        row = int(np.argmax((values >= vertices) | (values == restart)))
        problem = (f"past the {vertices} vertices of its POSITION (validator: "
                   "ACCESSOR_INDEX_OOB)" if values[row] >= vertices else
                   "the primitive restart value, which glTF indices do not hold (validator: "
                   "ACCESSOR_INDEX_PRIMITIVE_RESTART)")
        doc.fail(f"accessor {index}", f"row {row} of the indices of {element} is "
                 f"{values[row]}, {problem}")
    return values


def _nonfinite(values):
    """The mask of the rows holding NaN or infinity, or None when every value is finite."""
    if values.dtype.kind != "f" or np.isfinite(values).all():
        return None
    return ~np.isfinite(values).all(axis=1)


@np.errstate(over="ignore", invalid="ignore")  # what overflows is refused below, by its row
def _vertices(doc, attributes, node, matrix, element, drop_nonfinite):
    """The vertex arrays of a primitive's attributes in world space (a dict), and the mask of
    the vertices holding NaN or infinity (None when none does)."""
    moved = not np.array_equal(matrix, np.eye(4))
    linear = matrix[:3, :3]
    flip = np.linalg.det(linear) < 0
    decoded = {role: doc.accessor(attributes[role], role, element)
               for role in _VERTEX_ROLES if role in attributes}
    checks = [(role, values, "") for role, values in decoded.items()]
    positions = decoded["POSITION"].astype(np.float32, copy=False)
    block = {"points": (positions @ linear.T + matrix[:3, 3]).astype(np.float32)
             if moved else positions}
    if "NORMAL" in decoded:
        normals = decoded["NORMAL"].astype(np.float32, copy=False)
        if moved:
            try:
                inverse = np.linalg.inv(linear)
            except np.linalg.LinAlgError:
                inverse = np.full((3, 3), np.nan)
            if not np.isfinite(inverse).all():
                doc.fail(f"node {node}", f"its world matrix is singular (it flattens space), "
                         f"so the normals of {element} cannot be carried through it (glTF 2.0, "
                         "3.5.3 'Transformations')")
            normals = _unit(normals @ inverse).astype(np.float32)
        block["normals"] = normals
    if "TEXCOORD_0" in decoded:
        uv = decoded["TEXCOORD_0"].astype(np.float32, copy=False)
        uv[:, 1] = 1 - uv[:, 1]
        block["uv"] = uv
    if "TANGENT" in decoded:
        tangent = decoded["TANGENT"]
        block["tangents"] = (_unit(tangent[:, :3] @ linear.T).astype(np.float32)
                             if moved else tangent[:, :3].astype(np.float32))
        # a mirroring transform flips cross(N, T) against the transformed bitangent
        w = np.where(tangent[:, 3] < 0, -1.0, 1.0) * (-1.0 if flip else 1.0)
        block["handedness"] = w.astype(np.float32)
    if moved:  # a finite value can overflow float32 on its way to world space
        applied = f" once node {node}'s world transform is applied"
        checks += [(role, block[key], applied) for role, key in
                   (("POSITION", "points"), ("NORMAL", "normals"), ("TANGENT", "tangents"))
                   if key in block]
    bad = None
    for role, values, applied in checks:
        rows = _nonfinite(values)
        if rows is None:
            continue
        if not drop_nonfinite:
            row = int(np.argmax(rows))
            doc.fail(f"accessor {attributes[role]}", f"row {row} of the {role} of {element} is "
                     f"{values[row].tolist()}{applied}: NaN or infinity, which glTF does not "
                     "allow (glTF 2.0, 3.6.2.2 'Accessor Data Types'; validator: "
                     "ACCESSOR_INVALID_FLOAT); pass drop_nonfinite=True to leave out the faces "
                     "that use such vertices")
        bad = rows if bad is None else bad | rows
    return block, bad


def read(path, *, folder, max_pixels, drop_nonfinite=False):
    """Read every triangle primitive of the default scene into one :class:`Parsed`.

    Primitives of one node that share their vertex attributes (as pvtexmap
    writes them, one per material) share their points.

    Parameters
    ----------
    path : pathlib.Path
        The ``.gltf`` or ``.glb`` file.
    folder : pvtexmap.fileaccess.ModelFolder
        Where the buffers and images the file names may be opened.
    max_pixels : int
        The largest image decoded, in pixels (checked from its header).
    drop_nonfinite : bool, default: False
        Leave out (with a warning that counts them) the faces that use a
        vertex whose position, normal, texture coordinates or tangent holds
        NaN or infinity, instead of refusing the file.

    Raises
    ------
    FileFormatError
        Whatever in the file breaks a rule of glTF 2.0 that the reader
        relies on, naming the element (``accessor 3``, ``node 7``).

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from pvtexmap import FileFormatError, gltffile, textured
    >>> from pvtexmap.fileaccess import ModelFolder
    >>> path = os.path.join(tempfile.mkdtemp(), "one.glb")
    >>> _ = textured.write(path, textured.Geometry(np.eye(3), np.array([[0, 1, 2]])),
    ...                    [textured.Material()])
    >>> parsed = gltffile.read(path, folder=ModelFolder(path), max_pixels=2**20)
    >>> parsed.points.shape, parsed.connectivity.tolist()
    ((3, 3), [0, 1, 2])
    >>> data = bytearray(open(path, "rb").read())
    >>> data[8:12] = (len(data) + 4).to_bytes(4, "little")  # a length past the end
    >>> _ = open(path, "wb").write(data)
    >>> try:
    ...     gltffile.read(path, folder=ModelFolder(path), max_pixels=2**20)
    ... except FileFormatError as error:
    ...     print(error.problem)
    not a glTF 2.0 file: its header gives a length of ... bytes, but the file has ...
    """
    path = Path(path)
    doc = _Document.load(path, folder)
    version = doc.string(doc.object(doc.json, "asset", None), "version", "asset")
    if version.partition(".")[0] != "2":
        doc.fail("asset", f"its version is {version!r}; pvtexmap reads glTF 2.0 (convert an "
                 "older file first, for example with gltf-pipeline) (glTF 2.0, 3.2 'Asset'; "
                 "validator: UNKNOWN_ASSET_MAJOR_VERSION)")
    unknown = set(doc.strings(doc.json, "extensionsRequired", None)) - _KNOWN_EXTENSIONS
    if unknown:
        doc.fail(None, f"it requires {', '.join(sorted(unknown))}, which pvtexmap does not "
                 "decode; convert the file first (for example with gltf-transform)")
    images, meshes = _Images(doc, max_pixels), doc.array("meshes")
    blocks, bad, primitives, skipped = {}, {}, [], set()
    for instance, (node, mesh, matrix) in enumerate(_mesh_instances(doc)):
        if instance == _MAX_INSTANCES:
            doc.fail(f"node {node}", f"it is the scene's mesh instance number "
                     f"{_MAX_INSTANCES + 1}; pvtexmap reads scenes of at most {_MAX_INSTANCES} "
                     "(instance the mesh in the viewer, or join the instances first)")
        flip = np.linalg.det(matrix[:3, :3]) < 0
        for number, primitive in enumerate(doc.objects(meshes[mesh], "primitives",
                                                       f"mesh {mesh}")):
            element = f"mesh {mesh} primitive {number}"
            mode = doc.integer(primitive, "mode", element, default=_TRIANGLES)
            if mode not in _MODES:
                doc.fail(element, f"its mode {mode} is not one of glTF's modes 0 to 6 (the glTF "
                         "2.0 schema; validator: VALUE_NOT_IN_LIST)")
            attributes = _attributes(doc, primitive, element)
            if mode not in (_TRIANGLES, _STRIP, _FAN) or "POSITION" not in attributes:
                skipped.add(mode)
                continue
            _draco(doc, primitive, attributes, element)
            key = (instance, *(attributes.get(role) for role in _VERTEX_ROLES))
            if key not in blocks:
                blocks[key], bad[key] = _vertices(doc, attributes, node, matrix, element,
                                                  drop_nonfinite)
            count = blocks[key]["points"].shape[0]
            index = doc.index(primitive, "indices", element, "accessors")
            triangles = _triangles(mode, None if index is None else
                                   _indices(doc, index, count, element), count)
            if flip:  # a mirroring transform turns the faces inside out: wind them back
                triangles = triangles[:, [0, 2, 1]]
            material = doc.index(primitive, "material", element, "materials")
            primitives.append((key, triangles, images.material(material)))
    if skipped:
        warnings.warn(f"{str(path)!r}: primitives of mode {sorted(skipped)} (points or lines) "
                      "were skipped", stacklevel=3)
    if images.transformed:
        warnings.warn(MaterialWarning(
            f"{str(path)!r}: the KHR_texture_transform of {', '.join(images.transformed)} is "
            "kept in Material.transforms (and written back), not applied to the texture "
            "coordinates"), stacklevel=3)
    if images.unread:
        said = "; ".join(f"{name} ({', '.join(dict.fromkeys(elements))})"
                         for name, elements in images.unread.items())
        warnings.warn(MaterialWarning(f"{str(path)!r}: material extensions no Material field "
                                      f"holds, left out: {said}"), stacklevel=3)
    if not primitives:
        doc.fail(None, "it has no triangle primitives")
    bad = {key: rows for key, rows in bad.items() if rows is not None}
    if bad:
        primitives = _drop_nonfinite(path, blocks, bad, primitives)
    return _assemble(blocks, primitives)


def _drop_nonfinite(path, blocks, bad, primitives):
    """The primitives without the faces that use a vertex of ``bad`` (renumbered), those
    vertices taken out of ``blocks``, with a warning that counts them."""
    keep = {key: ~rows for key, rows in bad.items()}
    renumber = {key: np.cumsum(kept) - 1 for key, kept in keep.items()}
    dropped, kept_primitives = 0, []
    for key, triangles, material in primitives:
        if key in keep:
            whole = keep[key][triangles].all(axis=1)
            dropped += int(whole.size - np.count_nonzero(whole))
            triangles = renumber[key][triangles[whole]]
        kept_primitives.append((key, triangles, material))
    for key, kept in keep.items():
        blocks[key] = {name: values[kept] for name, values in blocks[key].items()}
    vertices = sum(int(np.count_nonzero(rows)) for rows in bad.values())
    warnings.warn(f"{str(path)!r}: {vertices} vertices hold NaN or infinity (in a position, "
                  f"normal, texture coordinate or tangent); the {dropped} faces that use them "
                  "are left out (drop_nonfinite=True)", stacklevel=3)
    return kept_primitives


def _assemble(blocks, primitives):
    """One Parsed of the vertex blocks and the primitives, a material id per primitive."""
    keys = list(blocks)
    parts = [blocks[key] for key in keys]
    sizes = [p["points"].shape[0] for p in parts]
    starts = dict(zip(keys, np.cumsum([0] + sizes[:-1]).tolist()))
    points = parts[0]["points"] if len(parts) == 1 else np.concatenate([p["points"] for p in parts])
    triangles = (primitives[0][1] if len(primitives) == 1 else
                 np.concatenate([tri.astype(np.int64) + starts[key]
                                 for key, tri, _ in primitives]))
    point_arrays = []

    def joined(key, width, fill):
        if all(key not in p for p in parts):
            return None
        if len(parts) == 1:
            return parts[0][key].reshape(-1, width)
        return np.concatenate([p[key] if key in p else np.full((n, width), fill, np.float32)
                               for p, n in zip(parts, sizes)]).reshape(-1, width)

    # normals and tangents only where every primitive has them; missing uv are 0
    normals = joined("normals", 3, 0.0) if all("normals" in p for p in parts) else None
    uv = joined("uv", 2, 0.0)
    if normals is not None:
        point_arrays.append((NORMALS, normals, "normals"))
    if uv is not None:
        point_arrays.append((TCOORDS, uv, "tcoords"))
    if normals is not None and all("tangents" in p for p in parts):
        point_arrays += [(TANGENTS, joined("tangents", 3, 0.0), "tangents"),
                         (HANDEDNESS, joined("handedness", 1, 1.0).ravel(), None)]
    offsets = np.arange(0, 3 * triangles.shape[0] + 1, 3)
    ids = None
    if len(primitives) > 1:
        ids = np.repeat(np.arange(len(primitives), dtype=np.int32),
                        [tri.shape[0] for _, tri, _ in primitives])
    materials = [material for _, _, material in primitives]
    return Parsed(points, offsets, triangles.reshape(-1), point_arrays, ids, materials)


# ----------------------------------------------------------------------------
# writing
# ----------------------------------------------------------------------------


class _Blob:
    """The binary buffer being written, each part 4-byte aligned, and its bufferViews."""

    def __init__(self):
        self.parts, self.size, self.views = [], 0, []
        self.fallback = 0  # the bytes the meshopt views decode to (buffer 1, which holds none)

    def add(self, data, target=None):
        offset, length = self._append(data)
        view = {"buffer": 0, "byteOffset": offset, "byteLength": length}
        if target is not None:
            view["target"] = target
        self.views.append(view)
        return len(self.views) - 1

    def add_meshopt(self, data, length, stride, count, mode, target, kind="NONE"):
        """A bufferView of ``length`` bytes in the fallback buffer, its meshopt ``data`` in
        buffer 0 (EXT_meshopt_compression, with its filter ``kind``)."""
        offset, size = self._append(data)
        compressed = {"buffer": 0, "byteOffset": offset, "byteLength": size,
                      "byteStride": stride, "count": count, "mode": mode}
        if kind != "NONE":
            compressed["filter"] = kind
        view = {"buffer": 1, "byteOffset": self.fallback, "byteLength": length,
                "target": target, "extensions": {gltfcompress.MESHOPT: compressed}}
        if mode == "ATTRIBUTES":
            view["byteStride"] = stride
        self.fallback += length + -length % 4
        self.views.append(view)
        return len(self.views) - 1

    def _append(self, data):
        data = memoryview(data).cast("B")
        offset = self.size
        self.parts.append(data)
        self.size += data.nbytes
        pad = -self.size % 4
        if pad:
            self.parts.append(b"\0" * pad)
            self.size += pad
        return offset, data.nbytes

    def write_to(self, file):
        for part in self.parts:
            file.write(part)


def _add_accessor(blob, accessors, values, kind, *, target, bounds=False):
    values = np.ascontiguousarray(values)
    component = {np.dtype(np.float32): 5126, np.dtype(np.uint16): 5123,
                 np.dtype(np.uint32): 5125}[values.dtype]
    accessor = {"bufferView": blob.add(values, target), "componentType": component,
                "count": values.shape[0], "type": kind}
    if bounds:
        accessor["min"] = values.min(axis=0).tolist()
        accessor["max"] = values.max(axis=0).tolist()
    accessors.append(accessor)
    return len(accessors) - 1


_KINDS = {"POSITION": "VEC3", "NORMAL": "VEC3", "TANGENT": "VEC4", "TEXCOORD_0": "VEC2"}


def _vertex_arrays(geometry):
    """The vertex attributes glTF gets (role: float32 rows): unit NORMAL, TANGENT with
    w = +-1, TEXCOORD_0 with v flipped."""
    points = np.asarray(geometry.points, np.float32)
    vertex = {"POSITION": points}
    if geometry.normals is not None:
        vertex["NORMAL"] = _unit_or(geometry.normals, (0, 0, 1))
    if geometry.tangents is not None:
        tangents = np.empty((points.shape[0], 4), np.float32)
        tangents[:, :3] = _unit_or(geometry.tangents[:, :3], (1, 0, 0))
        tangents[:, 3] = np.where(geometry.tangents[:, 3] < 0, -1.0, 1.0)
        vertex["TANGENT"] = tangents
    if geometry.uv is not None:
        uv = np.array(geometry.uv, np.float32)
        uv[:, 1] = 1 - uv[:, 1]
        vertex["TEXCOORD_0"] = uv
    return vertex


def _draco_primitive(blob, accessors, vertex, rows, bits):
    """The attributes, indices and extension of a primitive of ``rows`` (triangles) as one
    Draco mesh of the vertices they use; its accessors have no bufferView."""
    # the vertices the rows use, in order, and the rows renumbered (a lookup, not a sort)
    used = np.flatnonzero(np.bincount(rows.reshape(-1), minlength=vertex["POSITION"].shape[0]))
    local = np.empty(vertex["POSITION"].shape[0], np.uint32)
    local[used] = np.arange(used.size, dtype=np.uint32)
    data, ids, count, low, high, indices = gltfcompress.draco_encode(
        vertex["POSITION"][used], local[rows],
        **{key: vertex[role][used] if role in vertex else None for key, role in
           (("normals", "NORMAL"), ("uv", "TEXCOORD_0"), ("tangents", "TANGENT"))}, bits=bits)
    attributes = {}
    for role in vertex:
        accessor = {"componentType": 5126, "count": count, "type": _KINDS[role]}
        if role == "POSITION":
            accessor.update(min=low, max=high)
        accessors.append(accessor)
        attributes[role] = len(accessors) - 1
    accessors.append({"componentType": 5123 if count < 65535 else 5125, "count": indices,
                      "type": "SCALAR"})
    return {"attributes": attributes, "indices": len(accessors) - 1,
            "extensions": {gltfcompress.DRACO: {"bufferView": blob.add(data),
                                                "attributes": {role: ids[role]
                                                               for role in vertex}}}}


def _meshopt_attributes(blob, accessors, vertex, bits, node):
    """The attributes (role: accessor) of ``vertex`` quantized (KHR_mesh_quantization) as
    meshopt data; the node gets the translation and scale that dequantize POSITION."""
    points = vertex["POSITION"].astype(np.float64)
    low, high = points.min(axis=0), points.max(axis=0)
    steps = (1 << bits["position_bits"]) - 1
    step = float(np.max(high - low)) / steps or 1.0
    quantized = np.zeros((points.shape[0], 4), np.uint16)
    quantized[:, :3] = np.round((points - low) / step)
    node.update(translation=low.tolist(), scale=[step] * 3)
    attributes = {"POSITION": _add_meshopt(blob, accessors, quantized, "VEC3", "ATTRIBUTES",
                                           bounds=True)}
    for role in ("NORMAL", "TANGENT"):
        if role in vertex:
            values = vertex[role]
            rows = gltfcompress.octahedral(values[:, :3], bits["normal_bits"],
                                           values[:, 3] if role == "TANGENT" else None)
            attributes[role] = _add_meshopt(blob, accessors, rows, _KINDS[role], "ATTRIBUTES",
                                            normalized=True, filter="OCTAHEDRAL")
    if "TEXCOORD_0" in vertex:
        uv = vertex["TEXCOORD_0"]
        inside = bool(uv.size) and uv.min() >= 0 and uv.max() <= 1
        attributes["TEXCOORD_0"] = _add_meshopt(
            blob, accessors, gltfcompress.quantize_fraction(uv, bits["texcoord_bits"])
            if inside else uv, "VEC2", "ATTRIBUTES", normalized=inside)
    return attributes


def _add_meshopt(blob, accessors, values, kind, mode, *, target=_ARRAY_BUFFER, bounds=False,
                 normalized=False, filter="NONE"):  # noqa: A002 - the extension's name
    """An accessor of ``values`` (rows padded to 4 bytes, or flat indices) in a meshopt
    bufferView (its rows in the form ``filter`` takes)."""
    stride = values.itemsize * (1 if mode == "TRIANGLES" else values.shape[1])
    view = blob.add_meshopt(gltfcompress.meshopt_encode(values, mode), values.nbytes, stride,
                            values.shape[0], mode, target, filter)
    component = {np.dtype(np.float32): 5126, np.dtype(np.uint16): 5123,
                 np.dtype(np.uint32): 5125, np.dtype(np.int8): 5120,
                 np.dtype(np.int16): 5122}[values.dtype]
    accessor = {"bufferView": view, "componentType": component, "count": values.shape[0],
                "type": kind}
    if normalized:
        accessor["normalized"] = True
    if bounds:
        accessor["min"] = values[:, :3].min(axis=0).tolist()
        accessor["max"] = values[:, :3].max(axis=0).tolist()
    accessors.append(accessor)
    return len(accessors) - 1


def _unit_or(vectors, fallback):
    """``vectors`` as unit float32 rows (glTF needs unit normals and tangents): rows that
    are unit to float32 precision are kept bit for bit, zero rows become ``fallback``."""
    out = np.array(vectors, np.float32)
    off = np.flatnonzero(np.abs(np.einsum("ij,ij->i", out, out) - 1) > 2e-6)
    length = np.linalg.norm(out[off].astype(np.float64), axis=1)
    out[off] = out[off] / np.where(length > 0, length, 1)[:, None]
    out[off[length == 0]] = fallback
    return out


class _Textures:
    """The images, samplers and textures being written: each distinct image once (by its
    pixels), stored as the bytes it was read from while they are unchanged, the others
    encoded as PNG side by side in threads (zlib lets them run), stored by :meth:`finish`."""

    def __init__(self, blob, path, ktx2=False):
        self.blob, self.path, self.ktx2 = blob, path, ktx2
        self.binary = path.suffix.lower() == ".glb"
        self.images, self.samplers, self.textures = [], [], []
        self._image_ids, self._sampler_ids, self._texture_ids, self._keys = {}, {}, {}, {}
        self.files, self._encoding, self.used = [], [], set()
        self._pool = ThreadPoolExecutor(max_workers=4)

    def add(self, image, material, field):
        """The textureInfo of ``image`` sampled as ``material`` says, with the material's
        KHR_texture_transform of ``field``."""
        if id(image) not in self._keys:  # the pixels' digest, once per array
            self._keys[id(image)] = image_key(image)
        key = self._keys[id(image)]
        colour = field in _COLOUR_FIELDS
        if self.ktx2:  # one KTX2 image per colour space the pixels are used in
            key = (key, colour)
        if key not in self._image_ids:
            name = f"material {material.name!r} {field}"
            if self.ktx2:
                data = self._pool.submit(gltfcompress.ktx2_encode, image, colour=colour,
                                         name=name)
            else:
                data = encoding_of(key)
            if data is None:
                data = self._pool.submit(encode_png, image, name=name)
            self._encoding.append(data)
            self.images.append({"name": f"{material.name} {field}"})
            self._image_ids[key] = len(self.images) - 1
        sampling = (material.method, material.wrap)
        if sampling not in self._sampler_ids:
            nearest = material.method == "nearest"
            self.samplers.append({"magFilter": _NEAREST if nearest else _LINEAR,
                                  "minFilter": _NEAREST if nearest else _LINEAR_MIPMAP_LINEAR,
                                  "wrapS": _WRAP_CODES[material.wrap],
                                  "wrapT": _WRAP_CODES[material.wrap]})
            self._sampler_ids[sampling] = len(self.samplers) - 1
        texture = (self._image_ids[key], self._sampler_ids[sampling])
        if texture not in self._texture_ids:
            self.textures.append({"sampler": texture[1], "extensions": {
                gltfcompress.BASISU: {"source": texture[0]}}} if self.ktx2 else
                {"source": texture[0], "sampler": texture[1]})
            self._texture_ids[texture] = len(self.textures) - 1
        info = {"index": self._texture_ids[texture]}
        transform = material.transforms.get(field)
        if transform:
            info["extensions"] = {"KHR_texture_transform": {
                name: list(value) if isinstance(value, tuple) else value
                for name, value in transform.items()}}
            self.used.add("KHR_texture_transform")
        return info

    def finish(self):
        """Store the images: in the binary buffer of a GLB, as files beside a .gltf."""
        try:
            for image, encoding in zip(self.images, self._encoding):
                data = encoding if isinstance(encoding, bytes) else encoding.result()
                kind = "ktx2" if self.ktx2 else image_kind(data)
                if self.binary:
                    image.update(bufferView=self.blob.add(data), mimeType=f"image/{kind}")
                else:
                    index = len(self.files)
                    file = self.path.with_name(
                        f"{self.path.stem}_{index}.{'jpg' if kind == 'jpeg' else kind}")
                    with replacing(file) as out:
                        out.write(data)
                    self.files.append(file)
                    image["uri"] = urllib.parse.quote(file.name)
        finally:
            self._pool.shutdown(cancel_futures=True)


def _material_entry(material, textures):
    """The glTF material of a :class:`Material`, its images added to ``textures``."""
    pbr = {"baseColorFactor": list(material.base_color), "metallicFactor": material.metallic,
           "roughnessFactor": material.roughness}
    entry = {"name": material.name, "pbrMetallicRoughness": pbr}
    for field, (owner, key) in _TEXTURE_SLOTS.items():
        image = getattr(material, field)
        if image is not None:
            (pbr if owner == "pbr" else entry)[key] = textures.add(image, material, field)
    if "normalTexture" in entry:
        entry["normalTexture"]["scale"] = material.normal_scale
    if "occlusionTexture" in entry:
        entry["occlusionTexture"]["strength"] = material.occlusion_strength
    if any(material.emissive_color):
        entry["emissiveFactor"] = list(material.emissive_color)
    if material.emissive_strength != 1.0:
        entry["extensions"] = {"KHR_materials_emissive_strength": {
            "emissiveStrength": material.emissive_strength}}
        textures.used.add("KHR_materials_emissive_strength")
    if material.alpha_mode != "opaque":
        entry["alphaMode"] = material.alpha_mode.upper()
        if material.alpha_mode == "mask":
            entry["alphaCutoff"] = material.alpha_cutoff
    if material.double_sided:
        entry["doubleSided"] = True
    return entry


def write(path, geometry, materials, *, compress=None, textures=None, **bits):
    """Write a ``.glb`` (everything in one file) or ``.gltf`` (+ ``.bin`` + images).

    The vertex attributes are shared by one primitive per material id
    (POSITION with its bounds, unit NORMAL, TANGENT with w = +-1, TEXCOORD_0
    with v flipped); every :class:`Material` is a glTF material with all its
    fields (``KHR_materials_emissive_strength`` and ``KHR_texture_transform``
    where they are set; OBJ's specular and shininess maps are left out with a
    :class:`~pvtexmap.texturedtypes.MaterialWarning`), and primitives of one
    material share one glTF material. Each distinct image is stored once: as
    the PNG or JPEG bytes it was read from while its pixels are unchanged,
    else as PNG (8- or 16-bit as given). ``compress="draco"`` stores each
    primitive as a ``KHR_draco_mesh_compression`` mesh of the vertices it uses,
    ``compress="meshopt"`` the shared attributes quantized
    (``KHR_mesh_quantization``, positions dequantized by the node's scale and
    translation) and every vertex and index buffer as ``EXT_meshopt_compression``
    data; ``position_bits``, ``normal_bits`` and ``texcoord_bits`` give the
    quantization (:mod:`pvtexmap.gltfcompress` states the error each promises).
    ``textures="ktx2"`` stores every image as a KTX2 file (``KHR_texture_basisu``,
    required: no PNG beside it), lossy, through pyktx.
    Returns the paths written.
    """
    bits = {**gltfcompress.BITS, **bits}
    gltfcompress.check_options(compress, bits, textures)
    dropped_fields(path, used_materials(geometry, materials), _KEPT, "glTF")
    blob, accessors = _Blob(), []
    vertex = _vertex_arrays(geometry)
    node = {"mesh": 0, "name": path.stem}
    triangles = np.asarray(geometry.triangles)
    index_type = (np.uint16 if vertex["POSITION"].shape[0] < 65535  # 65535 restarts strips
                  else np.uint32)
    material_ids = (np.zeros(triangles.shape[0], np.int64) if geometry.material_ids is None
                    else np.asarray(geometry.material_ids))
    textures, primitives, entries, material_index = (_Textures(blob, path, textures == "ktx2"),
                                                     [], [], {})
    counts = np.bincount(material_ids)
    by_material = triangles[np.argsort(material_ids, kind="stable")]  # each material's in order
    ends = np.cumsum(counts)
    used = set()
    if compress == "meshopt":
        order, by_material = gltfcompress.meshopt_order(by_material, ends,
                                                        vertex["POSITION"].shape[0])
        vertex = {role: values[order] for role, values in vertex.items()}
        attributes = _meshopt_attributes(blob, accessors, vertex, bits, node)
        used |= {gltfcompress.MESHOPT, "KHR_mesh_quantization"}
    elif compress is None:
        attributes = {role: _add_accessor(blob, accessors, values, _KINDS[role],
                                          target=_ARRAY_BUFFER, bounds=role == "POSITION")
                      for role, values in vertex.items()}
    else:
        used.add(gltfcompress.DRACO)
    for mid in np.flatnonzero(counts):
        material = materials[mid]
        if id(material) not in material_index:
            entries.append(_material_entry(material, textures))
            material_index[id(material)] = len(entries) - 1
        rows = by_material[ends[mid] - counts[mid]:ends[mid]]
        primitive = {"material": material_index[id(material)], "mode": _TRIANGLES}
        if compress == "draco":
            primitive.update(_draco_primitive(blob, accessors, vertex, rows, bits))
        elif compress == "meshopt":
            flat = rows.reshape(-1).astype(index_type)
            primitive.update(attributes=attributes, indices=_add_meshopt(
                blob, accessors, flat, "SCALAR", "TRIANGLES", target=_ELEMENT_ARRAY_BUFFER))
        else:
            primitive.update(attributes=attributes, indices=_add_accessor(
                blob, accessors, rows.reshape(-1, 1).astype(index_type), "SCALAR",
                target=_ELEMENT_ARRAY_BUFFER))
        primitives.append(primitive)
    textures.finish()
    if textures.ktx2 and textures.images:
        used.add(gltfcompress.BASISU)
    buffers = [{"byteLength": blob.size}]
    if blob.fallback:  # the meshopt views' uncompressed home, which holds no bytes
        buffers.append({"byteLength": blob.fallback,
                        "extensions": {gltfcompress.MESHOPT: {"fallback": True}}})
    document = {"asset": {"version": "2.0", "generator": f"pvtexmap {__version__}"},
                "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [node],
                "meshes": [{"primitives": primitives, "name": path.stem}],
                "materials": entries, "accessors": accessors, "bufferViews": blob.views,
                "buffers": buffers}
    document.update((key, value) for key, value in (("images", textures.images),
                                                    ("samplers", textures.samplers),
                                                    ("textures", textures.textures),
                                                    ("extensionsUsed",
                                                     sorted(textures.used | used)),
                                                    ("extensionsRequired", sorted(used)))
                    if value)
    written = [path]
    if textures.binary:
        _write_glb(path, document, blob)
    else:
        bin_path = path.with_suffix(".bin")
        with replacing(bin_path) as file:
            blob.write_to(file)
        document["buffers"][0]["uri"] = urllib.parse.quote(bin_path.name)
        with replacing(path) as file:
            file.write(json.dumps(document, indent=2, allow_nan=False).encode())
        written += [bin_path] + textures.files
    return written


def _write_glb(path, document, blob):
    """The GLB container (header, JSON chunk, BIN chunk), the binary parts streamed to the
    file."""
    text = json.dumps(document, separators=(",", ":"), allow_nan=False).encode()
    text += b" " * (-len(text) % 4)  # chunks are 4-byte aligned; JSON pads with spaces
    with replacing(path) as file:
        file.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + blob.size))
        file.write(struct.pack("<I4s", len(text), b"JSON") + text)
        file.write(struct.pack("<I4s", blob.size, b"BIN\0"))
        blob.write_to(file)
