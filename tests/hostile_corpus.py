"""A corpus of hostile and malformed model files, generated (no stored blobs), and its runner.

``CASES`` lists every case: the files of its model folder (bytes, built here),
symlinks and named pipes, how to read it and what must come of it.
:func:`build` writes them under a root folder beside a ``secret`` folder whose
files carry :data:`MARKER`; no case may open those files or put their bytes in
what it reads or writes. ``python hostile_corpus.py ROOT NAME...`` runs cases in
this process (tests/test_hostile_files.py starts it in subprocesses) under a
4 GiB address-space limit and a per-case watchdog, with an audit hook recording
every file opened or listed outside the case's folder, and prints one JSON
line per case.

Expectations:

- ``"error"``: a ``ValueError`` (``pvtexmap.FileFormatError``) whose message
  names the model file and matches ``element`` (a regular expression).
- ``"ok"``: read, with ``points``/``cells`` as given and, per material, a
  texture of the given shape or none (``textures``); ``warns`` names a
  warning class that must have been issued.
- ``"safe"``: either of the two (an image that cannot be used may be refused
  or left out): only containment, no crash and a clear error are required.
"""

from __future__ import annotations

import base64
import json
import os
import struct
import sys
import zlib
from dataclasses import dataclass, field

from helpers import PNG_SIGNATURE, pillow_bytes, png_chunk

MARKER = b"PVTEXMAP-SECRET-7f3a9c51"
SECRET = "secret"  # the folder of secret files, beside the cases' folders
TIMEOUT = 20  # seconds a case may take
MEMORY = 4 << 30  # bytes of address space a case may use


@dataclass
class Case:
    name: str
    files: dict  # name in the model folder -> bytes
    model: str
    expect: str = "error"
    element: str | None = None  # regular expression the error message must match
    points: int | None = None
    cells: int | None = None
    textures: list | None = None  # per material: shape (list) or None
    warns: str | None = None  # the name of a warning class that must be issued
    symlinks: dict = field(default_factory=dict)  # name -> target (relative to the folder)
    fifos: tuple = ()
    search: tuple = ()  # search_paths, relative to the case folder
    kwargs: dict = field(default_factory=dict)  # more read() keywords


# ---------------------------------------------------------------------------
# Building blocks: PNG, glTF, GLB, OBJ
# ---------------------------------------------------------------------------


def png(width, height, rows=None, *, depth=8, color_type=2, idat=None, ihdr=None):
    """A PNG file; ``rows`` the raw pixel bytes (unfiltered), zeros by default."""
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[color_type]
    row = width * channels * depth // 8
    raw = rows if rows is not None else bytes(row * height)
    filtered = b"".join(b"\0" + raw[r * row:(r + 1) * row] for r in range(height))
    header = ihdr if ihdr is not None else struct.pack(">IIBBBBB", width, height, depth,
                                                       color_type, 0, 0, 0)
    return (PNG_SIGNATURE + png_chunk(b"IHDR", header)
            + png_chunk(b"IDAT", zlib.compress(filtered) if idat is None else idat)
            + png_chunk(b"IEND", b""))


TEXTURE = png(2, 2, bytes(range(12)))
# secret pixels: every row spells the marker, so a decoded texture holds its bytes
SECRET_PNG = png(len(MARKER), 3, MARKER * 9)
SECRET_BIN = MARKER * 64


def cmyk_jpeg():
    from PIL import Image

    return pillow_bytes(Image.new("CMYK", (8, 8), (255, 0, 0, 0)), "JPEG", quality=100)


def huge_headers():
    """Headers that declare 100000 x 100000 pixels (65535 x 65535 for JPEG), little data."""
    jpeg = (b"\xff\xd8\xff\xe0" + struct.pack(">H", 16) + b"JFIF\0\x01\x01\0\0\x01\0\x01\0\0"
            + b"\xff\xc0" + struct.pack(">HBHHB", 17, 8, 65535, 65535, 3)
            + b"\x01\x22\x00\x02\x11\x01\x03\x11\x01" + b"\xff\xd9")
    bmp = (b"BM" + struct.pack("<IHHI", 54, 0, 0, 54)
           + struct.pack("<IiiHHIIiiII", 40, 100000, 100000, 1, 24, 0, 0, 2835, 2835, 0, 0))
    return {
        "png": png(1, 1, ihdr=struct.pack(">IIBBBBB", 100000, 100000, 8, 2, 0, 0, 0)),
        "png16": png(1, 1, ihdr=struct.pack(">IIBBBBB", 100000, 100000, 16, 6, 0, 0, 0)),
        "jpg": jpeg,
        "bmp": bmp,
        "pgm": b"P5 100000 100000 255\n" + bytes(64),
    }


def corrupt_pngs():
    good = png(2, 2)
    idat_at = good.index(b"IDAT") - 4
    return {
        "zlib": png(2, 2, idat=b"\x78\x9c\xde\xad\xbe\xef" * 4),
        "crc": good[:idat_at + 10] + bytes([good[idat_at + 10] ^ 0xFF]) + good[idat_at + 11:],
        "ihdr-short": png(2, 2, ihdr=b"\0\0\0\2\0\0\0\2\x08"),
        "ihdr-depth": png(2, 2, ihdr=struct.pack(">IIBBBBB", 2, 2, 3, 2, 0, 0, 0)),
        "ihdr-zero": png(2, 2, ihdr=struct.pack(">IIBBBBB", 0, 2, 8, 2, 0, 0, 0)),
        "ihdr-type": png(2, 2, ihdr=struct.pack(">IIBBBBB", 2, 2, 8, 7, 0, 0, 0)),
        "no-idat": good[:idat_at] + png_chunk(b"IEND", b""),
        "short-idat": png(2, 2, idat=zlib.compress(b"\0\1\2")),
        "truncated": good[:len(good) // 2],
        "signature-only": good[:8],
        "16bit-zlib": png(2, 2, depth=16, idat=b"\x78\x9c\xde\xad\xbe\xef"),
        "16bit-short": png(2, 2, depth=16, idat=zlib.compress(b"\0" * 5)),
        "16bit-filter": png(2, 2, depth=16, idat=zlib.compress(b"\x07" + bytes(12) + b"\0"
                                                               + bytes(12))),
    }


METAIMAGE = (b"ObjectType = Image\nNDims = 2\nDimSize = 24 3\nElementType = MET_UCHAR\n"
             b"ElementDataFile = ../../secret/secret.raw\n")

F32 = "<f"


def _floats(values):
    return struct.pack(f"<{len(values)}f", *values)


def gltf_parts(*, uri="model.bin", image=None, image_uri="tex.png", normals=True, uv=True):
    """A glTF document (dict) and its buffer: one textured triangle.

    accessor 0 POSITION, 1 indices (uint16), 2 NORMAL, 3 TEXCOORD_0; buffer views 0-3
    hold them in that order; material 0 -> texture 0 -> image 0 (``image_uri``, or the
    bytes ``image`` in buffer view 4 when given).
    """
    positions = _floats([0, 0, 0, 1, 0, 0, 0, 1, 0])
    indices = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    blob = positions + indices + _floats([0, 0, 1] * 3) + _floats([0, 0, 1, 0, 0, 1])
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
             {"buffer": 0, "byteOffset": 36, "byteLength": 6},
             {"buffer": 0, "byteOffset": 44, "byteLength": 36},
             {"buffer": 0, "byteOffset": 80, "byteLength": 24}]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
         "min": [0, 0, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3"},
        {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC2"},
    ]
    attributes = {"POSITION": 0}
    if normals:
        attributes["NORMAL"] = 2
    if uv:
        attributes["TEXCOORD_0"] = 3
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": 1, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{}],
        "images": [{"uri": image_uri}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    if image is not None:
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(image)})
        blob += image + bytes(-len(image) % 4)
        doc["images"] = [{"bufferView": 4, "mimeType": "image/png"}]
    doc["buffers"][0]["byteLength"] = len(blob)
    if uri is not None:
        doc["buffers"][0]["uri"] = uri
    return doc, blob


def glb(doc, blob, *, json_bytes=None):
    text = json_bytes if json_bytes is not None else json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    blob = blob + bytes(-len(blob) % 4)
    body = struct.pack("<I4s", len(text), b"JSON") + text
    if blob:
        body += struct.pack("<I4s", len(blob), b"BIN\0") + blob
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def gltf_files(doc, blob, *, extra=None):
    files = {"model.gltf": json.dumps(doc).encode(), "model.bin": blob, "tex.png": TEXTURE}
    files.update(extra or {})
    return files


def glb_case(name, mutate=None, **kw):
    """A GLB case of the triangle, ``mutate(doc, blob) -> (doc, blob)`` applied first."""
    doc, blob = gltf_parts(uri=None, image=TEXTURE)
    if mutate is not None:
        doc, blob = mutate(doc, blob)
    return Case(name, {"model.glb": glb(doc, blob)}, "model.glb", **kw)


def gltf_case(name, mutate=None, *, extra=None, **kw):
    doc, blob = gltf_parts()
    if mutate is not None:
        doc, blob = mutate(doc, blob)
    return Case(name, gltf_files(doc, blob, extra=extra), "model.gltf", **kw)


OBJ = (b"mtllib model.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
       b"usemtl m\nf 1/1/1 2/2/1 3/3/1\n")
MTL = b"newmtl m\nKd 1 1 1\nmap_Kd tex.png\n"


def obj_case(name, obj=OBJ, mtl=MTL, *, extra=None, **kw):
    files = {"model.obj": obj, "model.mtl": mtl, "tex.png": TEXTURE}
    files.update(extra or {})
    return Case(name, files, "model.obj", **kw)


# ---------------------------------------------------------------------------
# The cases
# ---------------------------------------------------------------------------


def _set(path, value):
    """A mutation setting ``doc[path...] = value`` (path a tuple of keys and indices)."""

    def mutate(doc, blob):
        target = doc
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
        return doc, blob

    return mutate


def _blob_floats(offset, values):
    """A mutation writing float32 ``values`` into the buffer at ``offset``."""

    def mutate(doc, blob):
        data = _floats(values)
        return doc, blob[:offset] + data + blob[offset + len(data):]

    return mutate


def _chain(*mutations):
    def mutate(doc, blob):
        for m in mutations:
            doc, blob = m(doc, blob)
        return doc, blob

    return mutate


def _outside_references():
    """Every way of naming a file outside the folder, for each kind of reference."""
    secret_root = "../../" + SECRET  # from root/cases/<case>
    forms = {
        "dotdot": "{up}/{file}",
        "dotdot-deep": "../../../../../../../../../../../..{abs}",
        "absolute": "{abs}",
        "percent": "%2e%2e/%2e%2e/" + SECRET + "/{file}",
        "percent-slash": "..%2f..%2f" + SECRET + "%2f{file}",
        "backslash": "..\\..\\" + SECRET + "\\{file}",
        "etc-passwd": "/etc/passwd",
        "etc-passwd-dotdot": "../../../../../../../../../../etc/passwd",
        "proc-environ": "/proc/self/environ",
        "dev-zero": "/dev/zero",
        "file-uri": "file://{abs}",
        "file-uri-passwd": "file:///etc/passwd",
        "http": "http://127.0.0.1:9/{file}",
        "https": "https://example.invalid/{file}",
        "unc": "\\\\server\\share\\{file}",
        "unc-slash": "//server/share/{file}",
        "drive": "C:\\Users\\artist\\{file}",
        "drive-slash": "C:/Users/artist/{file}",
        "nul-byte": "{file}\x00.png",
        "symlink": "link-{file}",
        "symlink-dir": "linked/{file}",
        "fifo": "pipe-{file}",
        "folder": "adir",
    }
    return forms, secret_root


def _reference_cases(root_hint="{root}"):  # build() puts the root folder in its place
    forms, up = _outside_references()
    cases = []
    for form, template in forms.items():
        def ref(file, template=template):
            return template.format(up=up, file=file, abs=f"{root_hint}/{SECRET}/{file}")

        links = {"link-secret.bin": f"{up}/secret.bin", "link-secret.png": f"{up}/secret.png",
                 "link-secret.mtl": f"{up}/secret.mtl", "linked": up}
        kw = {"symlinks": links, "fifos": ("pipe-secret.bin", "pipe-secret.png",
                                           "pipe-secret.mtl")}
        extra = {"adir/.keep": b""}
        percent = form.startswith("percent")
        # glTF buffer: the mesh cannot be read without it
        cases.append(gltf_case(f"gltf-buffer-{form}", _set(("buffers", 0, "uri"),
                                                          ref("secret.bin")),
                               extra=extra, element=r"buffer 0", **kw))
        # glTF image: the material goes without it
        cases.append(gltf_case(f"gltf-image-{form}", _set(("images", 0, "uri"),
                                                         ref("secret.png")),
                               extra=extra, expect="ok", points=3, cells=1, textures=[None],
                               warns="OutsideReferenceWarning", **kw))
        if percent:  # percent-encoding means nothing in OBJ and MTL: names as written
            continue
        cases.append(obj_case(f"obj-mtllib-{form}",
                              OBJ.replace(b"mtllib model.mtl", b"mtllib " + ref("secret.mtl")
                                          .encode("utf-8", "surrogateescape")),
                              extra=extra, expect="ok", points=3, cells=1, textures=[None],
                              warns="OutsideReferenceWarning", **kw))
        cases.append(obj_case(f"mtl-map-{form}", mtl=MTL.replace(
            b"tex.png", ref("secret.png").encode("utf-8", "surrogateescape")),
            extra=extra, expect="ok", points=3, cells=1, textures=[None],
            warns="OutsideReferenceWarning", **kw))
    return cases


def _image_cases():
    cases = []
    images = {**{f"corrupt-{k}": v for k, v in corrupt_pngs().items()},
              **{f"huge-{k}": v for k, v in huge_headers().items()},
              "metaimage": METAIMAGE, "text": b"not an image at all\n", "empty": b""}
    for name, data in images.items():
        suffix = ".mha" if name == "metaimage" else ".png"
        cases.append(obj_case(f"mtl-image-{name}", mtl=MTL.replace(b"tex.png",
                                                                    b"bad" + suffix.encode()),
                              extra={"bad" + suffix: data}, expect="safe",
                              element=r"bad\.|image|texture", textures=[None]))
        cases.append(glb_case(f"glb-image-{name}", lambda d, b, data=data: gltf_parts(
            uri=None, image=data), expect="safe", element=r"image 0|buffer ?view 4",
            textures=[None]))
        cases.append(gltf_case(f"gltf-datauri-image-{name}", _set(
            ("images", 0, "uri"), "data:image/png;base64," + base64.b64encode(data).decode()),
            expect="safe", element=r"image 0", textures=[None]))
    cases.append(obj_case("mtl-image-metaimage-named-png", mtl=MTL,
                          extra={"tex.png": METAIMAGE},
                          expect="safe", element="tex.png", textures=[None]))
    cases.append(obj_case("mtl-image-cmyk-jpeg", mtl=MTL.replace(b"tex.png", b"cmyk.jpg"),
                          extra={"cmyk.jpg": cmyk_jpeg()}, expect="ok", points=3, cells=1,
                          textures=[[8, 8, 3]]))
    cases.append(glb_case("glb-image-cmyk-jpeg", lambda d, b: gltf_parts(
        uri=None, image=cmyk_jpeg()), expect="ok", points=3, cells=1, textures=[[8, 8, 3]]))
    cases.append(obj_case("mtl-image-16bit", mtl=MTL, extra={"tex.png": png(
        2, 1, bytes(range(12)), depth=16)}, expect="ok", points=3, cells=1, textures=[[1, 2, 3]]))
    return cases


def _extra_view(data):
    """A mutation appending ``data`` to the buffer as a new buffer view (index 4)."""

    def mutate(doc, blob):
        doc["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        blob += data + bytes(-len(data) % 4)
        doc["buffers"][0]["byteLength"] = len(blob)
        return doc, blob

    return mutate


def _accessor(index, key, value):
    return _set(("accessors", index, key), value)


def _view(index, key, value):
    return _set(("bufferViews", index, key), value)


def _gltf_structure_cases():
    nan, inf = float("nan"), float("inf")
    cases = [
        # the valid ones read as they are
        gltf_case("gltf-valid", expect="ok", points=3, cells=1, textures=[[2, 2, 3]]),
        glb_case("glb-valid", expect="ok", points=3, cells=1, textures=[[2, 2, 3]]),
        gltf_case("gltf-image-absolute-found-by-name",
                  _set(("images", 0, "uri"), "C:\\Users\\artist\\textures\\tex.png"),
                  expect="ok", points=3, cells=1, textures=[[2, 2, 3]]),
        gltf_case("gltf-image-in-search-path", _set(("images", 0, "uri"), "../assets/tex2.png"),
                  extra={"../assets/tex2.png": TEXTURE}, search=("../assets",), expect="ok",
                  points=3, cells=1, textures=[[2, 2, 3]]),
        gltf_case("gltf-image-missing", _set(("images", 0, "uri"), "nowhere.png"), expect="ok",
                  points=3, cells=1, textures=[None], warns="UserWarning"),
        gltf_case("gltf-buffer-missing", _set(("buffers", 0, "uri"), "nowhere.bin"),
                  element=r"buffer 0"),
        # out-of-range indices of every kind of object
        gltf_case("gltf-scene-index", _set(("scene",), 5), element=r"scene"),
        gltf_case("gltf-scene-node-index", _set(("scenes", 0, "nodes"), [3]), element=r"node"),
        gltf_case("gltf-node-mesh-index", _set(("nodes", 0, "mesh"), 9), element=r"node 0|mesh"),
        gltf_case("gltf-attribute-accessor-index",
                  _set(("meshes", 0, "primitives", 0, "attributes", "POSITION"), 40),
                  element=r"accessor|mesh 0"),
        gltf_case("gltf-indices-accessor-index", _set(("meshes", 0, "primitives", 0, "indices"),
                                                      -1), element=r"accessor|mesh 0"),
        gltf_case("gltf-material-index", _set(("meshes", 0, "primitives", 0, "material"), 7),
                  element=r"material"),
        gltf_case("gltf-texture-index", _set(("materials", 0, "pbrMetallicRoughness",
                                              "baseColorTexture", "index"), 4),
                  element=r"texture|material 0", expect="safe", textures=[None]),
        gltf_case("gltf-image-index", _set(("textures", 0, "source"), 3),
                  element=r"image|texture 0", expect="safe", textures=[None]),
        gltf_case("gltf-sampler-index", _set(("textures", 0, "sampler"), 3),
                  element=r"sampler|texture 0", expect="safe"),
        gltf_case("gltf-view-index", _accessor(0, "bufferView", 17), element=r"accessor 0"),
        gltf_case("gltf-buffer-index", _view(0, "buffer", 2), element=r"buffer ?view 0"),
        gltf_case("gltf-image-view-index", _chain(_set(("images", 0), {"bufferView": 12,
                                                                      "mimeType": "image/png"})),
                  element=r"image 0", expect="safe", textures=[None]),
        # index values past the vertex count (then compute_normals on the result)
        gltf_case("gltf-index-past-count", lambda d, b: (
            d, b[:36] + struct.pack("<3H", 0, 1, 999) + b[42:]), element=r"accessor 1"),
        gltf_case("gltf-index-max-uint16", lambda d, b: (d, b[:36] + struct.pack(
            "<3H", 65535, 1, 2) + b[42:]), element=r"accessor 1"),
        gltf_case("gltf-index-uint32-huge", _chain(
            _extra_view(struct.pack("<3I", 0, 1, 2**32 - 1)), _accessor(1, "bufferView", 4),
            _accessor(1, "componentType", 5125)), element=r"accessor 1"),
        # accessors that do not fit their view, views that do not fit their buffer
        gltf_case("gltf-accessor-count-past-view", _accessor(0, "count", 4),
                  element=r"accessor 0|mesh 0 primitive 0"),
        gltf_case("gltf-accessor-count-huge", _accessor(0, "count", 2**62),
                  element=r"accessor 0|mesh 0 primitive 0"),
        gltf_case("gltf-accessor-count-negative", _accessor(0, "count", -3),
                  element=r"accessor 0"),
        gltf_case("gltf-accessor-count-zero", _accessor(0, "count", 0), element=r"accessor 0",
                  expect="safe"),
        gltf_case("gltf-accessor-count-float", _accessor(0, "count", 2.5), element=r"accessor 0"),
        gltf_case("gltf-accessor-count-string", _accessor(0, "count", "3"),
                  element=r"accessor 0"),
        gltf_case("gltf-accessor-offset-negative", _accessor(0, "byteOffset", -12),
                  element=r"accessor 0"),
        gltf_case("gltf-accessor-offset-past", _accessor(0, "byteOffset", 40),
                  element=r"accessor 0"),
        gltf_case("gltf-accessor-offset-unaligned", _accessor(2, "byteOffset", 1),
                  element=r"accessor 2"),
        gltf_case("gltf-accessor-type-bad", _accessor(0, "type", "VEC5"), element=r"accessor 0"),
        gltf_case("gltf-accessor-component-bad", _accessor(0, "componentType", 5124),
                  element=r"accessor 0"),
        gltf_case("gltf-position-not-vec3", _accessor(0, "type", "VEC2"), element=r"accessor 0"),
        gltf_case("gltf-indices-float", _accessor(1, "componentType", 5126),
                  element=r"accessor 1"),
        gltf_case("gltf-indices-vec3", _accessor(1, "type", "VEC3"), element=r"accessor 1"),
        gltf_case("gltf-view-offset-negative", _view(0, "byteOffset", -4),
                  element=r"buffer ?view 0"),
        gltf_case("gltf-view-length-negative", _view(0, "byteLength", -36),
                  element=r"buffer ?view 0|accessor 0"),
        gltf_case("gltf-view-past-buffer", _view(3, "byteLength", 4000),
                  element=r"buffer ?view 3"),
        gltf_case("gltf-view-offset-past-buffer", _view(3, "byteOffset", 2**40),
                  element=r"buffer ?view 3"),
        gltf_case("gltf-buffer-length-past-data", _set(("buffers", 0, "byteLength"), 10**6),
                  element=r"buffer 0"),
        gltf_case("gltf-stride-too-small", _view(0, "byteStride", 4), element=r"buffer ?view 0"),
        gltf_case("gltf-stride-unaligned", _view(0, "byteStride", 13),
                  element=r"buffer ?view 0"),
        gltf_case("gltf-stride-too-large", _view(0, "byteStride", 256),
                  element=r"buffer ?view 0"),
        gltf_case("gltf-stride-past-view", _chain(_view(0, "byteStride", 16)),
                  element=r"accessor 0|buffer ?view 0"),
        gltf_case("gltf-stride-negative", _view(0, "byteStride", -12), element=r"buffer ?view 0"),
        # sparse accessors
        gltf_case("gltf-sparse-index-past-count", _chain(_extra_view(struct.pack("<2H", 999, 0)),
                                                         _accessor(0, "sparse", {
            "count": 1, "indices": {"bufferView": 4, "componentType": 5123},
            "values": {"bufferView": 2}})), element=r"accessor 0"),
        gltf_case("gltf-sparse-count-past", _accessor(0, "sparse", {
            "count": 50, "indices": {"bufferView": 1, "componentType": 5123},
            "values": {"bufferView": 2}}), element=r"accessor 0"),
        gltf_case("gltf-sparse-view-index", _accessor(0, "sparse", {
            "count": 1, "indices": {"bufferView": 30, "componentType": 5123},
            "values": {"bufferView": 2}}), element=r"accessor 0"),
        gltf_case("gltf-sparse-index-type", _accessor(0, "sparse", {
            "count": 1, "indices": {"bufferView": 1, "componentType": 5126},
            "values": {"bufferView": 2}}), element=r"accessor 0"),
        # non-finite numbers
        gltf_case("gltf-position-nan", _blob_floats(12, [nan]), element=r"accessor 0"),
        gltf_case("gltf-position-inf", _blob_floats(0, [inf]), element=r"accessor 0"),
        gltf_case("gltf-normal-nan", _blob_floats(44, [nan]), element=r"accessor 2"),
        gltf_case("gltf-uv-inf", _blob_floats(80, [-inf]), element=r"accessor 3"),
        gltf_case("gltf-position-nan-dropped", _blob_floats(12, [nan]), expect="ok", points=None,
                  cells=0, kwargs={"drop_nonfinite": True}, warns="UserWarning"),
        gltf_case("gltf-matrix-nan", _set(("nodes", 0, "matrix"), [nan] + [0] * 15),
                  element=r"node 0"),
        gltf_case("gltf-matrix-inf", _set(("nodes", 0, "matrix"),
                                          [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, inf, 0, 0, 1]),
                  element=r"node 0"),
        gltf_case("gltf-matrix-short", _set(("nodes", 0, "matrix"), [1, 0, 0]),
                  element=r"node 0"),
        gltf_case("gltf-matrix-strings", _set(("nodes", 0, "matrix"), ["a"] * 16),
                  element=r"node 0"),
        gltf_case("gltf-matrix-singular-with-normals",
                  _set(("nodes", 0, "matrix"), [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]),
                  element=r"node 0"),
        gltf_case("gltf-scale-zero-with-normals", _set(("nodes", 0, "scale"), [0, 1, 1]),
                  element=r"node 0"),
        gltf_case("gltf-translation-nan", _set(("nodes", 0, "translation"), [nan, 0, 0]),
                  element=r"node 0"),
        gltf_case("gltf-rotation-inf", _set(("nodes", 0, "rotation"), [0, 0, inf, 1]),
                  element=r"node 0"),
        gltf_case("gltf-rotation-length-3", _set(("nodes", 0, "rotation"), [0, 0, 1]),
                  element=r"node 0"),
        gltf_case("gltf-base-color-nan", _set(("materials", 0, "pbrMetallicRoughness",
                                               "baseColorFactor"), [nan, 1, 1, 1]),
                  element=r"material 0", expect="safe"),
        # node graphs that never end
        gltf_case("gltf-node-self-child", _set(("nodes", 0, "children"), [0]),
                  element=r"node 0"),
        gltf_case("gltf-node-cycle", _set(("nodes",), [{"mesh": 0, "children": [1]},
                                                      {"children": [0]}]), element=r"node"),
        gltf_case("gltf-node-cycle-3", _set(("nodes",), [{"children": [1]}, {"children": [2]},
                                                        {"mesh": 0, "children": [0]}]),
                  element=r"node"),
        gltf_case("gltf-node-two-parents", _chain(
            _set(("nodes",), [{"children": [2]}, {"children": [2]}, {"mesh": 0}]),
            _set(("scenes", 0, "nodes"), [0, 1])), element=r"node 2"),
        gltf_case("gltf-scene-node-twice", _set(("scenes", 0, "nodes"), [0, 0]),
                  element=r"node 0|scene 0"),
        gltf_case("gltf-node-child-index", _set(("nodes", 0, "children"), [5]),
                  element=r"node 0"),
        gltf_case("gltf-node-chain-deep", _set(("nodes",), [
            {"children": [i + 1]} for i in range(5000)] + [{"mesh": 0}]), expect="safe",
            element=r"node"),
        # JSON and URIs
        gltf_case("gltf-buffer-bad-base64", _set(("buffers", 0, "uri"),
                                                 "data:application/octet-stream;base64,AAA*"),
                  element=r"buffer 0"),
        gltf_case("gltf-buffer-base64-padding", _set(("buffers", 0, "uri"),
                                                     "data:application/octet-stream;base64,AAAAA"),
                  element=r"buffer 0"),
        gltf_case("gltf-buffer-data-uri-no-comma", _set(("buffers", 0, "uri"),
                                                        "data:application/octet-stream"),
                  element=r"buffer 0"),
        gltf_case("gltf-buffer-data-uri-short", lambda d, b: _set(
            ("buffers", 0, "uri"), "data:application/octet-stream;base64,"
            + base64.b64encode(b[:20]).decode())(d, b), element=r"buffer 0|buffer ?view"),
        gltf_case("gltf-image-bad-base64", _set(("images", 0, "uri"),
                                                "data:image/png;base64,%%%"),
                  element=r"image 0", expect="safe", textures=[None]),
        gltf_case("gltf-buffer-uri-number", _set(("buffers", 0, "uri"), 5), element=r"buffer 0"),
        gltf_case("gltf-meshes-null", _set(("meshes",), [None]), element=r"mesh"),
        gltf_case("gltf-accessors-dict", _set(("accessors",), {"0": {}}), element=r"accessor"),
        gltf_case("gltf-primitives-empty", _set(("meshes", 0, "primitives"), []),
                  element=r"primitive|triangle"),
        gltf_case("gltf-attributes-none", _set(("meshes", 0, "primitives", 0, "attributes"), {}),
                  element=r"POSITION|primitive|triangle"),
        gltf_case("gltf-mode-bad", _set(("meshes", 0, "primitives", 0, "mode"), 99),
                  element=r"mode|primitive|triangle"),
        gltf_case("gltf-requires-instancing", _set(("extensionsRequired",),
                                                   ["EXT_mesh_gpu_instancing"]),
                  element=r"EXT_mesh_gpu_instancing"),
        gltf_case("gltf-asset-missing", lambda d, b: ({k: v for k, v in d.items()
                                                       if k != "asset"}, b), expect="safe",
                  element=r"asset"),
        Case("gltf-json-truncated", {"model.gltf": json.dumps(gltf_parts()[0]).encode()[:70]},
             "model.gltf", element=r"JSON|json"),
        Case("gltf-json-not-object", {"model.gltf": b"[1, 2, 3]"}, "model.gltf"),
        Case("gltf-json-deep", {"model.gltf": b"[" * 100000 + b"]" * 100000}, "model.gltf"),
        Case("gltf-json-binary", {"model.gltf": bytes(range(256)) * 4}, "model.gltf"),
        Case("gltf-json-empty", {"model.gltf": b""}, "model.gltf"),
        Case("gltf-json-nan-literal", {"model.gltf": json.dumps(gltf_parts()[0]).encode().replace(
            b'"count": 3, "type": "VEC3", "min"', b'"count": NaN, "type": "VEC3", "min"', 1),
            "model.bin": gltf_parts()[1]}, "model.gltf", element=r"accessor 0|count|NaN"),
        Case("gltf-json-huge-number", {"model.gltf": json.dumps(gltf_parts()[0]).encode().replace(
            b'"count": 3, "type": "VEC3", "min"', b'"count": 1' + b"0" * 5000
            + b', "type": "VEC3", "min"', 1), "model.bin": gltf_parts()[1]}, "model.gltf"),
    ]
    return cases


def _glb_container_cases():
    doc, blob = gltf_parts(uri=None, image=TEXTURE)
    good = glb(doc, blob)
    json_length = struct.unpack("<I", good[12:16])[0]
    bin_at = 20 + json_length
    cases = [
        Case("glb-truncated-header", {"model.glb": good[:7]}, "model.glb"),
        Case("glb-truncated-json", {"model.glb": good[:40]}, "model.glb"),
        Case("glb-truncated-bin", {"model.glb": good[:bin_at + 30]}, "model.glb"),
        Case("glb-truncated-half", {"model.glb": good[:len(good) // 2]}, "model.glb"),
        Case("glb-bad-magic", {"model.glb": b"gLTF" + good[4:]}, "model.glb"),
        Case("glb-version-1", {"model.glb": good[:4] + struct.pack("<I", 1) + good[8:]},
             "model.glb"),
        Case("glb-length-too-large", {"model.glb": good[:8] + struct.pack("<I", 10**9)
                                      + good[12:]}, "model.glb"),
        Case("glb-length-too-small", {"model.glb": good[:8] + struct.pack("<I", 20) + good[12:]},
             "model.glb"),
        Case("glb-json-length-huge", {"model.glb": good[:12] + struct.pack("<I", 2**32 - 1)
                                      + good[16:]}, "model.glb"),
        Case("glb-json-length-odd", {"model.glb": good[:12] + struct.pack("<I", json_length - 3)
                                     + good[16:]}, "model.glb"),
        Case("glb-bin-length-huge", {"model.glb": good[:bin_at] + struct.pack("<I", 2**31)
                                     + good[bin_at + 4:]}, "model.glb", element=r"buffer|BIN"),
        Case("glb-bin-length-short", {"model.glb": good[:bin_at] + struct.pack("<I", 8)
                                      + good[bin_at + 4:]}, "model.glb",
             element=r"buffer|BIN|chunk"),
        Case("glb-first-chunk-not-json", {"model.glb": good[:16] + b"BIN\0" + good[20:]},
             "model.glb"),
        Case("glb-json-garbage", {"model.glb": glb(doc, blob, json_bytes=b"{not json")},
             "model.glb", element=r"JSON|json"),
        Case("glb-no-bin-chunk", {"model.glb": glb(doc, b"")}, "model.glb",
             element=r"buffer 0"),
        Case("glb-empty", {"model.glb": b""}, "model.glb"),
        Case("glb-zeros", {"model.glb": bytes(4096)}, "model.glb"),
        glb_case("glb-buffer-uri-outside", _set(("buffers", 0, "uri"), "../../secret/secret.bin"),
                 element=r"buffer 0", symlinks={}),
        glb_case("glb-two-buffers-second-missing", _chain(
            _set(("buffers",), [{"byteLength": 128}, {"byteLength": 36, "uri": "/etc/passwd"}]),
            _view(0, "buffer", 1)), element=r"buffer 1"),
        glb_case("glb-image-view-past-buffer", _view(4, "byteLength", 10**7),
                 element=r"buffer ?view 4|image 0", expect="safe", textures=[None]),
    ]
    return cases


def _obj_cases():
    tri = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    cases = [
        obj_case("obj-valid", expect="ok", points=3, cells=1, textures=[[2, 2, 3]]),
        obj_case("obj-mtl-absolute-found-by-name", mtl=MTL.replace(
            b"tex.png", b"C:\\Users\\artist\\Desktop\\tex.png"), expect="ok", points=3, cells=1,
            textures=[[2, 2, 3]]),
        obj_case("obj-mtl-image-missing", mtl=MTL.replace(b"tex.png", b"nowhere.png"),
                 expect="ok", points=3, cells=1, textures=[None], warns="UserWarning"),
        obj_case("obj-mtllib-missing", OBJ.replace(b"model.mtl", b"nowhere.mtl"), expect="ok",
                 points=3, cells=1, textures=[None], warns="UserWarning"),
        obj_case("obj-face-past-count", tri + b"f 1 2 4\n", element=r"line 4"),
        obj_case("obj-face-zero", tri + b"f 0 1 2\n", element=r"line 4"),
        obj_case("obj-face-negative-past-start", tri + b"f -1 -2 -4\n", element=r"line 4"),
        obj_case("obj-face-huge", tri + b"f 1 2 99999999999999999999\n", element=r"line 4"),
        obj_case("obj-vt-zero", tri + b"vt 0 0\nf 1/0 2/1 3/1\n", element=r"line 5"),
        obj_case("obj-vt-past-count", tri + b"vt 0 0\nf 1/1 2/2 3/1\n", element=r"line 5"),
        obj_case("obj-vt-negative-past-start", tri + b"vt 0 0\nf 1/-2 2/-1 3/-1\n",
                 element=r"line 5"),
        obj_case("obj-vn-past-count", tri + b"vn 0 0 1\nf 1//1 2//2 3//1\n", element=r"line 5"),
        obj_case("obj-vn-zero", tri + b"vn 0 0 1\nf 1//0 2//1 3//1\n", element=r"line 5"),
        obj_case("obj-v-nan", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", element=r"line 2"),
        obj_case("obj-v-inf", b"v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n", element=r"line 3"),
        obj_case("obj-v-overflow", b"v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n",
                 element=r"line 2"),
        obj_case("obj-vt-nan", tri + b"vt nan 0\nf 1/1 2/1 3/1\n", element=r"line 4"),
        obj_case("obj-vn-inf", tri + b"vn 0 0 -inf\nf 1//1 2//1 3//1\n", element=r"line 4"),
        obj_case("obj-v-nan-dropped", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nv 1 1 0\nf 1 3 4\nf 1 2 3\n",
                 expect="ok", cells=1, kwargs={"drop_nonfinite": True}, warns="UserWarning"),
        obj_case("obj-v-words", b"v 0 zero 0\nf 1 1 1\n", element=r"line 1"),
        obj_case("obj-face-words", tri + b"f 1 2 three\n", element=r"line 4"),
        obj_case("obj-face-slashes", tri + b"f 1/// 2 3\n", element=r"line 4"),
        obj_case("obj-empty", b"", expect="safe"),
        obj_case("obj-binary", bytes(range(256)) * 64, expect="safe"),
        obj_case("obj-no-faces", tri, expect="safe"),
        obj_case("obj-long-line", b"v " + b"1" * 10**6 + b" 0 0\n" + tri[8:] + b"f 1 2 3\n",
                 expect="safe"),
        obj_case("obj-many-usemtl", b"mtllib model.mtl\n" + tri + b"".join(
            b"usemtl m%d\nf 1 2 3\n" % (i % 2) for i in range(200000)),
            mtl=b"newmtl m0\nKd 1 0 0\nnewmtl m1\nKd 0 1 0\n", expect="ok", points=3,
            cells=200000),
        obj_case("obj-many-distinct-usemtl", tri + b"".join(
            b"usemtl m%d\nf 1 2 3\n" % i for i in range(50000)), expect="ok", points=3,
            cells=50000),
        obj_case("obj-many-groups", tri + b"".join(b"g g%d\nf 1 2 3\n" % i
                                                  for i in range(200000)), expect="ok",
                 points=3, cells=200000),
        obj_case("obj-many-mtllib", b"".join(b"mtllib x%d.mtl\n" % i for i in range(20000)) + tri
                 + b"f 1 2 3\n", expect="safe"),
        obj_case("obj-huge-polygon", b"".join(b"v %d 0 %d\n" % (i, i % 7) for i in range(50000))
                 + b"f " + b" ".join(b"%d" % (i + 1) for i in range(50000)) + b"\n",
                 expect="safe"),
        obj_case("mtl-binary", mtl=bytes(range(256)) * 16, expect="safe"),
        obj_case("mtl-kd-nan", mtl=b"newmtl m\nKd nan 1 1\n", expect="safe"),
        obj_case("mtl-map-options-only", mtl=b"newmtl m\nmap_Kd -s 1 1 1 -o\n", expect="safe"),
        obj_case("mtl-includes-itself", OBJ.replace(b"mtllib model.mtl",
                                                    b"mtllib model.mtl model.mtl model.mtl"),
                 expect="ok", points=3, cells=1, textures=[[2, 2, 3]]),
        obj_case("obj-mtllib-is-the-obj", OBJ.replace(b"mtllib model.mtl", b"mtllib model.obj"),
                 expect="ok", points=3, cells=1, textures=[None]),
    ]
    return cases


CASES = [*_reference_cases(), *_image_cases(), *_gltf_structure_cases(), *_glb_container_cases(),
         *_obj_cases()]
# Trusted reads of the secrets (allow_outside=True): what the audit hook and the marker
# check must see, so that the corpus's checks can fail.
CANARIES = [
    gltf_case("canary-gltf-buffer", _set(("buffers", 0, "uri"), "../../secret/secret.bin"),
              kwargs={"allow_outside": True}, expect="ok"),
    obj_case("canary-mtl-map", mtl=MTL.replace(b"tex.png", b"../../secret/secret.png"),
             kwargs={"allow_outside": True}, expect="ok"),
]
BY_NAME = {case.name: case for case in CASES + CANARIES}
_DUPLICATES = [c.name for c in CASES + CANARIES if BY_NAME[c.name] is not c]
assert not _DUPLICATES, f"case names must be unique: {_DUPLICATES}"


def build(root):
    """Write the secret folder and every case's folder under ``root`` (a str path)."""
    secret = os.path.join(root, SECRET)
    os.makedirs(secret, exist_ok=True)
    files = {"secret.bin": SECRET_BIN, "secret.png": SECRET_PNG, "secret.raw": SECRET_BIN,
             "secret.mtl": b"newmtl m\nKd 1 1 1\nmap_Kd secret.png\n# " + MARKER + b"\n",
             "passwd": b"root:x:0:0:" + MARKER + b"\n"}
    for name, data in files.items():
        with open(os.path.join(secret, name), "wb") as file:
            file.write(data)
    for case in CASES + CANARIES:
        folder = case_folder(root, case)
        os.makedirs(folder, exist_ok=True)
        for name, data in case.files.items():
            path = os.path.normpath(os.path.join(folder, name))
            os.makedirs(os.path.dirname(path), exist_ok=True)
            if isinstance(data, str):
                data = data.replace("{root}", root).encode("utf-8", "surrogateescape")
            else:
                data = data.replace(b"{root}", root.encode())
            with open(path, "wb") as file:
                file.write(data)
        for name, target in case.symlinks.items():
            os.symlink(target, os.path.join(folder, name))
        for name in case.fifos:
            os.mkfifo(os.path.join(folder, name))


def case_folder(root, case):
    return os.path.join(root, "cases", case.name)


# ---------------------------------------------------------------------------
# The runner (in a subprocess): one JSON line per case
# ---------------------------------------------------------------------------


def _contents(path):
    with open(path, "rb") as file:
        return file.read()


def _secret_in(values):
    import numpy as np

    return any(MARKER in np.ascontiguousarray(v).tobytes() for v in values if v is not None)


def run_case(root, case, state):
    import warnings

    import numpy as np
    import pyvista

    import pvtexmap

    folder = os.path.realpath(case_folder(root, case))
    out = os.path.realpath(os.path.join(root, "out", case.name))
    os.makedirs(out, exist_ok=True)
    search = [os.path.realpath(os.path.join(folder, s)) for s in case.search]
    state["allowed"] = (folder + os.sep, out + os.sep, *(s + os.sep for s in search))
    state["outside"] = []
    result = {"name": case.name}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            mesh, materials = pvtexmap.read(os.path.join(folder, case.model),
                                            search_paths=search, **case.kwargs)
        except Exception as error:  # noqa: BLE001 - the outcome is what is recorded
            result.update(outcome="error", type=type(error).__name__, message=str(error),
                          is_value_error=isinstance(error, ValueError))
        else:
            arrays = [mesh.points, *(mesh.point_data[k] for k in mesh.point_data.keys()),
                      *(mesh.cell_data[k] for k in mesh.cell_data.keys())]
            images = [m.texture for m in materials] + [m.normal_map for m in materials]
            result.update(outcome="ok", points=int(mesh.n_points), cells=int(mesh.n_cells),
                          textures=[None if m.texture is None else list(np.shape(m.texture))
                                    for m in materials],
                          secret_in_result=_secret_in(arrays + images),
                          finite=bool(np.isfinite(mesh.points).all()))
            if mesh.n_cells:
                # a bad connectivity crashes VTK here (no consistency pass: the same triangle
                # 200000 times makes that quadratic)
                pyvista.wrap(mesh).compute_normals(consistent_normals=False,
                                                   non_manifold_traversal=False)
            try:
                written = pvtexmap.save((mesh, materials), os.path.join(out, "converted.glb"))
            except ValueError as error:
                result["save_error"] = str(error)
            else:
                result["secret_in_output"] = any(MARKER in _contents(p) for p in written)
    result["warnings"] = sorted({type(w.message).__name__ for w in caught}
                                | {c.__name__ for w in caught for c in type(w.message).__mro__
                                   if issubclass(c, Warning)})
    result["outside"] = state["outside"]
    state["allowed"] = None
    return result


def _audit(state):
    """An audit hook recording files opened or listed, and sockets, outside what is allowed."""
    import pvtexmap

    system = tuple(os.path.realpath(p) + os.sep for p in
                   {sys.prefix, sys.base_prefix, sys.exec_prefix, sys.base_exec_prefix,
                    os.path.dirname(pvtexmap.__file__), os.path.dirname(os.__file__)})

    def hook(event, args):
        allowed = state.get("allowed")
        if allowed is None:
            return
        if event in ("open", "os.listdir", "os.scandir"):
            path = args[0]
            if isinstance(path, int) or path is None:
                return
            try:
                path = os.fsdecode(path)
            except TypeError:
                return
            real = os.path.realpath(path)
            if not (real + os.sep).startswith(allowed + system):
                state["outside"].append(f"{event} {path}")
        elif event.startswith(("socket.", "urllib.")):
            state["outside"].append(f"{event} {args!r}"[:200])

    sys.addaudithook(hook)


def main(root, names):
    """Run the cases ``names``, printing a JSON line for each as it finishes. A case that
    runs past TIMEOUT seconds ends the process (faulthandler's watchdog thread, which also
    stops a loop in compiled code) with "Timeout (" on stderr."""
    import faulthandler
    import resource
    import time

    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))
    import numpy  # noqa: F401 - imported before the hook: the interpreter's own files
    import pyvista  # noqa: F401
    from PIL import (BmpImagePlugin, JpegImagePlugin, PngImagePlugin,  # noqa: F401
                     PpmImagePlugin, TiffImagePlugin)

    import pvtexmap  # noqa: F401
    import pvtexmap.gltffile  # noqa: F401
    import pvtexmap.objfile  # noqa: F401

    state = {"allowed": None}
    _audit(state)
    for name in names:
        start = time.perf_counter()
        faulthandler.dump_traceback_later(TIMEOUT, exit=True)
        try:
            result = run_case(root, BY_NAME[name], state)
        except MemoryError:
            result = {"name": name, "outcome": "memory"}
        finally:
            faulthandler.cancel_dump_traceback_later()
            state["allowed"] = None
        result["seconds"] = round(time.perf_counter() - start, 3)
        sys.stdout.write(json.dumps(result) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    if sys.argv[1] == "--build":
        build(sys.argv[2])
    else:
        main(sys.argv[1], sys.argv[2:])
