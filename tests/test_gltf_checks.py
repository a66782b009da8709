"""The glTF reader checks every structural rule it relies on before it uses a value.

A small valid file is built by hand here (JSON and binary buffer, as a GLB
or a ``.gltf``), then broken one rule at a time: each broken file must be
refused with a :class:`pvtexmap.FileFormatError` that names the element at
fault, and the valid one reads with exactly the values it stores.
"""

from __future__ import annotations

import copy
import json
import re
import signal
import struct
import warnings
from contextlib import contextmanager

import numpy as np
import pytest

from pvtexmap import FileFormatError, gltffile
from pvtexmap.fileaccess import ModelFolder, OutsideReferenceWarning
from pvtexmap.imagedata import MAX_PIXELS, decode_image, encode_png

# a unit quad of two triangles, with normals, texture coordinates (glTF's v down) and a
# 2 x 2 texture; a sparse accessor's data rides along for the cases that use it
POSITIONS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
NORMALS = np.array([[0, 0, 1]] * 4, np.float32)
UV = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
TRIANGLES = np.array([[0, 1, 2], [0, 2, 3]], np.uint16)
SPARSE_ROWS = np.array([1, 2], np.uint16)
SPARSE_VALUES = np.array([[2, 0, 0], [2, 2, 0]], np.float32)
IMAGE = np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]], np.uint8)


def _parts():
    """The buffer's parts in order: (name, bytes), each 4-byte aligned."""
    return [("positions", POSITIONS.tobytes()), ("normals", NORMALS.tobytes()),
            ("uv", UV.tobytes()), ("indices", TRIANGLES.tobytes()),
            ("sparse rows", SPARSE_ROWS.tobytes()), ("sparse values", SPARSE_VALUES.tobytes()),
            ("image", encode_png(IMAGE))]


def valid():
    """(document, buffer) of the valid file; OFFSETS gives where each part starts."""
    blob, views = bytearray(), []
    for _, data in _parts():
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        blob += data + b"\0" * (-len(data) % 4)
    document = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "quad"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                    "indices": 3, "material": 0}]}],
        "materials": [{"name": "red", "pbrMetallicRoughness": {
            "baseColorFactor": [1, 0.5, 0.25, 1], "baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "wrapS": 33071}],
        "images": [{"bufferView": 6, "mimeType": "image/png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}],
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    return document, blob


OFFSETS = {name: view["byteOffset"] for (name, _), view in zip(_parts(), valid()[0]["bufferViews"])}


def glb(document, blob, *, text=None):
    """The GLB of a document (or of JSON ``text`` as it is) and a buffer."""
    text = (json.dumps(document) if text is None else text).encode()
    text += b" " * (-len(text) % 4)
    blob = bytes(blob) + b"\0" * (-len(blob) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text
    chunks += struct.pack("<I4s", len(blob), b"BIN\0") + blob
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def write_gltf(folder, document, blob, name="model.gltf"):
    """A ``.gltf`` whose buffer is ``model.bin`` beside it."""
    document = copy.deepcopy(document)
    document["buffers"][0]["uri"] = "model.bin"
    (folder / "model.bin").write_bytes(bytes(blob))
    (folder / name).write_text(json.dumps(document))
    return folder / name


def read(path, **options):
    return gltffile.read(path, folder=ModelFolder(path, allow_outside=options.pop(
        "allow_outside", False)), max_pixels=options.pop("max_pixels", MAX_PIXELS), **options)


def refused(path, element, match, **options):
    with pytest.raises(FileFormatError) as info:
        read(path, **options)
    assert info.value.element == element, str(info.value)
    assert re.search(match, info.value.problem), str(info.value)
    assert str(info.value).startswith(f"cannot read {str(path)!r}: ")
    return info.value


def corners(parsed):
    return parsed.connectivity.reshape(-1, 3)


# ---------------------------------------------------------------------------
# the valid file
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("container", ["glb", "gltf"])
def test_the_valid_file_reads_with_the_values_it_stores(tmp_path, container):
    document, blob = valid()
    if container == "glb":
        path = tmp_path / "model.glb"
        path.write_bytes(glb(document, blob))
    else:
        path = write_gltf(tmp_path, document, blob)
    parsed = read(path)
    assert np.array_equal(parsed.points, POSITIONS)
    assert np.array_equal(corners(parsed), TRIANGLES)
    arrays = {name: values for name, values, _ in parsed.point_arrays}
    assert np.array_equal(arrays["Normals"], NORMALS)
    assert np.array_equal(arrays["Texture Coordinates"], np.c_[UV[:, 0], 1 - UV[:, 1]])
    (material,) = parsed.materials
    assert material.name == "red" and material.base_color == (1.0, 0.5, 0.25, 1.0)
    assert np.array_equal(material.texture, IMAGE)
    assert (material.method, material.wrap) == ("nearest", "clamp")


def test_sparse_values_replace_their_rows(tmp_path):
    document, blob = valid()
    document["accessors"][0]["sparse"] = {
        "count": 2, "indices": {"bufferView": 4, "componentType": 5123},
        "values": {"bufferView": 5}}
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    expected = POSITIONS.copy()
    expected[SPARSE_ROWS] = SPARSE_VALUES
    assert np.array_equal(read(tmp_path / "m.glb").points, expected)


def test_integers_written_as_decimals_are_integers(tmp_path):
    document, blob = valid()
    text = json.dumps(document).replace('"count": 4,', '"count": 4.0,').replace(
        '"indices": 3,', '"indices": 3e0,')
    (tmp_path / "m.glb").write_bytes(glb(None, blob, text=text))
    assert np.array_equal(corners(read(tmp_path / "m.glb")), TRIANGLES)


def test_bytes_after_the_length_the_header_gives_are_ignored_with_a_warning(tmp_path):
    data = glb(*valid())
    (tmp_path / "m.glb").write_bytes(data + b"\0" * 8)
    with pytest.warns(UserWarning, match="the 8 bytes after the .* GLB header gives are ignored"):
        assert np.array_equal(read(tmp_path / "m.glb").points, POSITIONS)


def test_unknown_chunks_after_the_bin_chunk_are_ignored(tmp_path):
    data = bytearray(glb(*valid()))
    data += struct.pack("<I4s", 4, b"XTRA") + b"abcd"
    data[8:12] = struct.pack("<I", len(data))
    (tmp_path / "m.glb").write_bytes(data)
    assert np.array_equal(read(tmp_path / "m.glb").points, POSITIONS)


# ---------------------------------------------------------------------------
# the JSON, one rule at a time
# ---------------------------------------------------------------------------


def _set(path, value):
    """A mutation setting document[path...] = value (or deleting it when value is DELETE)."""
    def mutate(document, blob):
        owner = document
        for key in path[:-1]:
            owner = owner[key]
        if value is DELETE:
            del owner[path[-1]]
        else:
            owner[path[-1]] = value
    return mutate


def _rows(part, values, dtype):
    """A mutation writing ``values`` over the buffer's ``part``."""
    def mutate(document, blob):
        data = np.asarray(values, dtype).tobytes()
        blob[OFFSETS[part]:OFFSETS[part] + len(data)] = data
    return mutate


def _both(*mutations):
    def mutate(document, blob):
        for mutation in mutations:
            mutation(document, blob)
    return mutate


DELETE = object()
SPARSE = {"count": 2, "indices": {"bufferView": 4, "componentType": 5123},
          "values": {"bufferView": 5}}
BROKEN = {  # id: (mutation, element named, what the problem says)
    "no asset": (_set(["asset"], DELETE), None, "has no 'asset'"),
    "asset version 1": (_set(["asset", "version"], "1.0"), "asset", "pvtexmap reads glTF 2.0"),
    "accessors not an array": (_set(["accessors"], {"0": {}}), None,
                               "'accessors' is .* not an array of JSON objects"),
    "scene out of range": (_set(["scene"], 1), None, "'scene' 1 is past the 1 scenes"),
    "scene node out of range": (_set(["scenes", 0, "nodes"], [0, 1]), "scene 0",
                                "'nodes' 1 is past the 1 nodes"),
    "scene node negative": (_set(["scenes", 0, "nodes"], [-1]), "scene 0", "-1, not an index"),
    "scene node twice": (_set(["scenes", 0, "nodes"], [0, 0]), "scene 0", "an index twice"),
    "node mesh out of range": (_set(["nodes", 0, "mesh"], 1), "node 0",
                               "'mesh' 1 is past the 1 meshes"),
    "node mesh not an integer": (_set(["nodes", 0, "mesh"], "0"), "node 0",
                                 "'mesh' is \"0\", not an integer"),
    "node mesh a fraction": (_set(["nodes", 0, "mesh"], 0.5), "node 0", "not an integer"),
    "node mesh true": (_set(["nodes", 0, "mesh"], True), "node 0", "not an integer"),
    "node child out of range": (_set(["nodes", 0, "children"], [3]), "node 0",
                                "'children' 3 is past the 1 nodes"),
    "node its own child": (_set(["nodes", 0, "children"], [0]), "node 0",
                           r"own ancestor \(child to parent: 0 -> 0\).*NODE_LOOP"),
    "node matrix of 15": (_set(["nodes", 0, "matrix"], [1.0] * 15), "node 0",
                          "'matrix' .* not an array of 16 numbers"),
    "node matrix and scale": (_both(_set(["nodes", 0, "matrix"], np.eye(4).ravel().tolist()),
                                    _set(["nodes", 0, "scale"], [1, 1, 1])), "node 0",
                              "NODE_MATRIX_TRS"),
    "node matrix projective": (_set(["nodes", 0, "matrix"], [1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0,
                                                            0, 0, 0, 1]), "node 0",
                               r"last row is \[1.0, 0.0, 0.0, 1.0\]"),
    "node translation of 2": (_set(["nodes", 0, "translation"], [1, 2]), "node 0",
                              "'translation' .* not an array of 3 numbers"),
    "node rotation of strings": (_set(["nodes", 0, "rotation"], ["0", "0", "0", "1"]), "node 0",
                                 "'rotation' .* not an array of 4 numbers"),
    "node scale flattens normals": (_set(["nodes", 0, "scale"], [1, 0, 1]), "node 0",
                                    "singular .* normals of mesh 0 primitive 0"),
    "no primitives": (_set(["meshes", 0, "primitives"], {}), "mesh 0",
                      "'primitives' .* not an array of JSON objects"),
    "mode 7": (_set(["meshes", 0, "primitives", 0, "mode"], 7), "mesh 0 primitive 0",
               "mode 7 is not one of"),
    "no attributes": (_set(["meshes", 0, "primitives", 0, "attributes"], DELETE),
                      "mesh 0 primitive 0", "has no 'attributes'"),
    "attribute out of range": (_set(["meshes", 0, "primitives", 0, "attributes", "POSITION"], 4),
                               "mesh 0 primitive 0 attributes",
                               "'POSITION' 4 is past the 4 accessors"),
    "indices out of range": (_set(["meshes", 0, "primitives", 0, "indices"], 9),
                             "mesh 0 primitive 0", "'indices' 9 is past"),
    "material out of range": (_set(["meshes", 0, "primitives", 0, "material"], 1),
                              "mesh 0 primitive 0", "'material' 1 is past the 1 materials"),
    "unequal counts": (_set(["accessors", 1, "count"], 3), "mesh 0 primitive 0",
                       "different counts .*NORMAL 3"),
    "count 0": (_set(["accessors", 0, "count"], 0), "accessor 0", "'count' is 0, less than 1"),
    "count missing": (_set(["accessors", 3, "count"], DELETE), "accessor 3", "has no 'count'"),
    "count a string": (_set(["accessors", 3, "count"], "6"), "accessor 3", "not an integer"),
    "position of uint": (_set(["accessors", 0, "componentType"], 5125), "accessor 0",
                         "POSITION of mesh 0 primitive 0, which must be a VEC3 of componentType "
                         "5126"),
    "position a VEC2": (_set(["accessors", 0, "type"], "VEC2"), "accessor 0", "must be a VEC3"),
    "position normalized": (_set(["accessors", 0, "normalized"], True), "accessor 0",
                            "5126 normalized"),
    "normalized not a boolean": (_set(["accessors", 0, "normalized"], 0), "accessor 0",
                                 "'normalized' is 0, not true or false"),
    "signed indices": (_set(["accessors", 3, "componentType"], 5122), "accessor 3",
                       "indices of mesh 0 primitive 0, which must be a SCALAR of componentType "
                       "5121, 5123, 5125"),
    "float indices": (_set(["accessors", 3, "componentType"], 5126), "accessor 3",
                      "must be a SCALAR"),
    "accessor view out of range": (_set(["accessors", 0, "bufferView"], 7), "accessor 0",
                                   "'bufferView' 7 is past the 7 bufferViews"),
    "accessor negative offset": (_set(["accessors", 0, "byteOffset"], -12), "accessor 0",
                                 "'byteOffset' is -12, less than 0"),
    "accessor offset unaligned": (_set(["accessors", 0, "byteOffset"], 2), "accessor 0",
                                  r"byteOffset 2 .* multiple of its component size 4 .*3\.6\.2\.4"),
    "accessor past its view": (_set(["accessors", 0, "byteOffset"], 4), "accessor 0",
                               r"byteOffset 4 \+ 4 rows of 12 bytes runs past bufferView 0's 48 "
                               r"bytes \(glTF 2.0, 3.6.2.4 'Data Alignment'"),
    "accessor count past its view": (_both(*(_set(["accessors", i, "count"], 5)
                                             for i in range(3))), "accessor 0",
                                     "5 rows of 12 bytes runs past bufferView 0's 48"),
    "stride below the row": (_set(["bufferViews", 0, "byteStride"], 8), "accessor 0",
                             "byteStride 8 is less than its rows' 12 bytes"),
    "stride past the view": (_set(["bufferViews", 0, "byteStride"], 16), "accessor 0",
                             "4 rows of 12 bytes 16 bytes apart runs past"),
    "stride not a multiple of 4": (_set(["bufferViews", 0, "byteStride"], 14), "bufferView 0",
                                   "byteStride 14 is not a multiple of 4"),
    "stride over 252": (_set(["bufferViews", 0, "byteStride"], 256), "bufferView 0",
                        "byteStride 256"),
    "view buffer out of range": (_set(["bufferViews", 0, "buffer"], 1), "bufferView 0",
                                 "'buffer' 1 is past the 1 buffers"),
    "view negative offset": (_set(["bufferViews", 1, "byteOffset"], -4), "bufferView 1",
                             "less than 0"),
    "view past its buffer": (_set(["bufferViews", 3, "byteLength"], 10 ** 9), "bufferView 3",
                             "runs past buffer 0's"),
    "view with 64-bit offset": (_set(["bufferViews", 3, "byteOffset"], 2 ** 64 - 4),
                                "bufferView 3", "runs past buffer 0's"),
    "buffer longer than its data": (_set(["buffers", 0, "byteLength"], 10 ** 6), "buffer 0",
                                    "fewer than its byteLength 1000000"),
    "second buffer without data": (_both(_set(["bufferViews", 3, "buffer"], 1),
                                         lambda document, blob: document["buffers"].append(
                                             {"byteLength": 12})),
                                   "buffer 1", "has no uri.*BUFFER_MISSING_GLB_DATA"),
    "index past the vertices": (_rows("indices", [0, 1, 2, 0, 2, 4], np.uint16), "accessor 3",
                                "row 5 of the indices of mesh 0 primitive 0 is 4, past the 4 "
                                "vertices"),
    "nan position": (_rows("positions", [[0, 0, 0], [1, np.nan, 0]], np.float32), "accessor 0",
                     r"row 1 of the POSITION .* is \[1.0, nan, 0.0\]: NaN or infinity"),
    "inf normal": (_rows("normals", [[0, 0, 1]] * 3 + [[np.inf, 0, 1]], np.float32), "accessor 1",
                   "row 3 of the NORMAL"),
    "nan uv": (_rows("uv", [[0, 1], [np.nan, 1]], np.float32), "accessor 2",
               "row 1 of the TEXCOORD_0"),
    "world transform overflowing": (_set(["nodes"], [{"scale": [1e300, 1, 1], "children": [1]},
                                                     {"scale": [1e300, 1, 1], "mesh": 0}]),
                                    "node 1", "world transform .* overflows double precision"),
    "overflow in world space": (_set(["nodes", 0, "scale"], [1e39, 1, 1]), "accessor 0",
                                r"row 1 of the POSITION .* \[inf, 0.0, 0.0\] once node 0's "
                                "world transform"),
    "sparse count past the rows": (_set(["accessors", 0, "sparse"], {**SPARSE, "count": 5}),
                                   "accessor 0 sparse", "count 5 is more than the accessor's 4"),
    "sparse index past the rows": (_both(_set(["accessors", 0, "sparse"], SPARSE),
                                         _rows("sparse rows", [1, 4], np.uint16)),
                                   "accessor 0 sparse indices",
                                   "row 1 is 4, past the accessor's 4"),
    "sparse indices not increasing": (_both(_set(["accessors", 0, "sparse"], SPARSE),
                                            _rows("sparse rows", [2, 2], np.uint16)),
                                      "accessor 0 sparse indices", "row 1 is 2, not more than"),
    "sparse indices of float": (_set(["accessors", 0, "sparse"], {
        **SPARSE, "indices": {"bufferView": 4, "componentType": 5126}}),
        "accessor 0 sparse indices", "componentType 5126 is not 5121, 5123 or 5125"),
    "sparse values view out of range": (_set(["accessors", 0, "sparse"], {
        **SPARSE, "values": {"bufferView": 9}}), "accessor 0 sparse values", "'bufferView' 9"),
    "zeros beyond any model": (_both(*(_set(["accessors", i, "count"], 2 ** 40) for i in range(3)),
                                     *(_set(["accessors", i, "bufferView"], DELETE)
                                       for i in range(3))),
                               "accessor 0", "past 268435456"),
    "texture out of range": (_set(["materials", 0, "pbrMetallicRoughness", "baseColorTexture",
                                   "index"], 1),
                             "material 0 baseColorTexture", "'index' 1 is past the 1 textures"),
    "texture source out of range": (_set(["textures", 0, "source"], 2), "texture 0",
                                    "'source' 2 is past the 1 images"),
    "texture sampler out of range": (_set(["textures", 0, "sampler"], 1), "texture 0",
                                     "'sampler' 1 is past the 1 samplers"),
    "base colour of 3": (_set(["materials", 0, "pbrMetallicRoughness", "baseColorFactor"],
                               [1, 1, 1]), "material 0 pbrMetallicRoughness",
                         "not an array of 4 numbers"),
    "image with uri and view": (_set(["images", 0, "uri"], "a.png"), "image 0", "ONE_OF_MISMATCH"),
    "image not an image": (_rows("image", [1, 2, 3, 4], np.uint8), "image 0", "not an image"),
    "image view out of range": (_set(["images", 0, "bufferView"], 8), "image 0",
                                "'bufferView' 8 is past"),
    "required extension": (_set(["extensionsRequired"], ["EXT_mesh_gpu_instancing"]), None,
                           "requires EXT_mesh_gpu_instancing.*gltf-transform"),
}


@pytest.mark.parametrize("case", BROKEN)
def test_a_broken_rule_is_refused_naming_the_element(tmp_path, case):
    mutate, element, match = BROKEN[case]
    document, blob = valid()
    mutate(document, blob)
    path = tmp_path / "broken.glb"
    path.write_bytes(glb(document, blob))
    refused(path, element, match or "")


def test_two_parents_are_refused(tmp_path):
    document, blob = valid()
    document["nodes"] += [{"children": [3]}, {"children": [3]}, {}]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    refused(tmp_path / "m.glb", "node 3", "child of node 1 and of node 2.*NODE_PARENT_OVERRIDE")


def test_a_scene_listing_a_child_is_refused(tmp_path):
    document, blob = valid()
    document["nodes"][0]["children"] = [1]
    document["nodes"].append({"mesh": 0})
    document["scenes"][0]["nodes"] = [0, 1]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    refused(tmp_path / "m.glb", "scene 0", "lists node 1, a child of node 0")


@contextmanager
def within(seconds):
    """Fail (TimeoutError) when the block runs longer than ``seconds``."""
    def expire(*_):
        raise TimeoutError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@pytest.mark.parametrize("nodes, loop", [
    ([{"mesh": 0}, {"children": [2]}, {"children": [1]}], "1 -> 2 -> 1"),
    ([{"mesh": 0}, {"children": [2]}, {"children": [3]}, {"children": [1]}], "1 -> 3 -> 2 -> 1"),
    ([{"mesh": 0}] + [{"children": [(i + 1) % 20000 + 1]} for i in range(20000)], None),
])
def test_a_node_loop_is_refused_at_once(tmp_path, nodes, loop):
    document, blob = valid()
    document["nodes"] = nodes
    document["scenes"][0]["nodes"] = [0]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    with within(5):
        error = refused(tmp_path / "m.glb", "node 1", "own ancestor .*NODE_LOOP")
    if loop:
        assert f"child to parent: {loop})" in error.problem


def test_a_file_without_scenes_reads_its_root_nodes_and_refuses_their_loops(tmp_path):
    document, blob = valid()
    del document["scene"], document["scenes"]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    assert np.array_equal(read(tmp_path / "m.glb").points, POSITIONS)
    document["nodes"][0]["children"] = [0]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    with within(5):
        refused(tmp_path / "m.glb", "node 0", "own ancestor")


@pytest.mark.parametrize("literal, shown", [
    ("NaN", "NaN"), ("Infinity", "Infinity"), ("-Infinity", "-Infinity"), ("1e400", "1e400"),
    ("1" + "0" * 400, "1000000000000000..."),
])
def test_json_without_finite_numbers_is_refused_naming_the_property(tmp_path, literal, shown):
    document, blob = valid()
    document["nodes"][0]["translation"] = [0, 0, 12345]
    text = json.dumps(document).replace("12345", literal)
    (tmp_path / "m.glb").write_bytes(glb(None, blob, text=text))
    error = refused(tmp_path / "m.glb", "node 0", rf"its translation\[2\] is {re.escape(shown)},")
    assert "2.7 'JSON Encoding'" in error.problem


def test_a_non_finite_number_a_repeated_key_replaced_is_still_refused(tmp_path):
    document, blob = valid()
    text = json.dumps(document).replace('"name": "quad"', '"name": NaN, "name": "quad"')
    (tmp_path / "m.glb").write_bytes(glb(None, blob, text=text))
    refused(tmp_path / "m.glb", None, "its value is NaN, a number JSON does not have")


def test_a_singular_matrix_without_normals_flattens_the_points(tmp_path):
    document, blob = valid()
    del document["meshes"][0]["primitives"][0]["attributes"]["NORMAL"]
    document["nodes"][0]["scale"] = [1, 0, 1]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    assert np.array_equal(read(tmp_path / "m.glb").points, POSITIONS * [1, 0, 1])


def test_quantized_positions_need_the_extension(tmp_path):
    document, blob = valid()
    document["accessors"].append({"bufferView": 5, "componentType": 5121, "count": 4,
                                  "type": "VEC3"})
    document["meshes"][0]["primitives"][0]["attributes"] = {"POSITION": 4}
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    refused(tmp_path / "m.glb", "accessor 4", "POSITION of mesh 0 primitive 0, which must be a "
            "VEC3 of componentType 5126, not a \"VEC3\" of 5121")
    document["extensionsUsed"] = document["extensionsRequired"] = ["KHR_mesh_quantization"]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    expected = np.frombuffer(SPARSE_VALUES.tobytes()[:12], np.uint8).reshape(4, 3)
    assert np.array_equal(read(tmp_path / "m.glb").points, expected)


# ---------------------------------------------------------------------------
# drop_nonfinite
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("part, rows", [
    ("positions", [[0, 0, 0], [np.nan, 0, 0]]),
    ("normals", [[0, 0, 1], [0, -np.inf, 1]]),
    ("uv", [[0, 1], [1, np.nan]]),
])
def test_drop_nonfinite_leaves_out_the_faces_of_bad_vertices(tmp_path, part, rows):
    document, blob = valid()
    _rows(part, rows, np.float32)(document, blob)
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    with pytest.warns(UserWarning, match="1 vertices hold NaN .* the 1 faces that use them"):
        parsed = read(tmp_path / "m.glb", drop_nonfinite=True)
    assert np.array_equal(parsed.points, POSITIONS[[0, 2, 3]])
    assert np.array_equal(corners(parsed), [[0, 1, 2]])
    arrays = {name: values for name, values, _ in parsed.point_arrays}
    assert np.array_equal(arrays["Texture Coordinates"], np.c_[UV[:, 0], 1 - UV[:, 1]][[0, 2, 3]])
    assert all(np.isfinite(values).all() for values in arrays.values())


# ---------------------------------------------------------------------------
# the GLB container
# ---------------------------------------------------------------------------


def _header(data, *, length=None, version=2, magic=b"glTF"):
    data = bytearray(data)
    data[:12] = struct.pack("<4sII", magic, version, len(data) if length is None else length)
    return bytes(data)


def _json_length(data):
    return struct.unpack_from("<I", data, 12)[0]


def _chunk_edit(data, where, value):
    data = bytearray(data)
    data[where:where + len(value)] = value
    return bytes(data)


CONTAINERS = {  # id: (the file from the valid GLB's bytes, what the problem says)
    "short header": (lambda d: d[:10], "GLB header is 10 bytes, not 12"),
    "version 1": (lambda d: _header(d, version=1), "GLB of version 1.*GLB_INVALID_VERSION"),
    "length past the file": (lambda d: _header(d, length=len(d) + 4),
                             "length of .* but the file has.*GLB_LENGTH_MISMATCH"),
    "length short of the chunks": (lambda d: _header(d, length=len(d) - 8),
                                   "chunk 1 .* runs past the file's"),
    "no chunks": (lambda d: _header(d[:12]), "no chunks"),
    "cut chunk header": (lambda d: _header(d[:16]), "chunk 0's header at byte 12 runs past"),
    "JSON length unaligned": (lambda d: _chunk_edit(d, 12, struct.pack("<I", _json_length(d) - 1)),
                              "chunk 0's length .* not a multiple of 4"),
    "JSON length past the end": (lambda d: _chunk_edit(d, 12, struct.pack("<I", 2 ** 32 - 4)),
                                 "chunk 0 .* runs past.*GLB_CHUNK_TOO_BIG"),
    "BIN first": (lambda d: _chunk_edit(d, 16, b"BIN\0"), "chunk 0 is of type b'BIN"),
    "two JSON chunks": (lambda d: _chunk_edit(d, 24 + _json_length(d), b"JSON"),
                        "chunk 1 is of type b'JSON'"),
    "BIN third": (lambda d: _header(d[:20 + _json_length(d)] + struct.pack("<I4s", 4, b"XTRA")
                                    + b"abcd" + d[20 + _json_length(d):]),
                  "chunk 2 is a BIN chunk.*GLB_UNEXPECTED_BIN_CHUNK"),
    "empty JSON": (lambda d: _header(d[:12] + struct.pack("<I4s", 0, b"JSON")),
                   "JSON chunk is empty"),
    "JSON not JSON": (lambda d: _chunk_edit(d, 20, b"{{{{"), "its JSON is not valid"),
    "JSON an array": (lambda d: _header(d[:12] + struct.pack("<I4s", 4, b"JSON") + b"[1] "),
                      "JSON is not an object"),
    "JSON not UTF-8": (lambda d: _chunk_edit(d, 20, b"\xff\xfe"), "its JSON is not valid"),
    "JSON nested deep": (lambda d: _header(d[:12] + struct.pack("<I4s", 200000, b"JSON")
                                           + b"[" * 200000), "its JSON is not valid"),
}


@pytest.mark.parametrize("case", CONTAINERS)
def test_a_broken_container_is_refused(tmp_path, case):
    make, match = CONTAINERS[case]
    path = tmp_path / "broken.glb"
    path.write_bytes(make(glb(*valid())))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # of bytes past a length cut short
        refused(path, None, "^not a glTF 2.0 file: .*" + match)


# ---------------------------------------------------------------------------
# the files a glTF names
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("uri", ["missing.bin", "../outside.bin", "%2e%2e/outside.bin",
                                 "link.bin", "/etc/passwd", "file:///etc/passwd",
                                 "http://example.com/b.bin",
                                 "data:application/octet-stream;base64,AAA=A",
                                 "data:application/octet-stream,AAAA"])
def test_a_buffer_that_cannot_be_opened_is_refused(tmp_path, uri):
    (tmp_path / "outside.bin").write_bytes(bytes(valid()[1]))
    folder = tmp_path / "model"
    folder.mkdir()
    (folder / "link.bin").symlink_to(tmp_path / "outside.bin")
    document, blob = valid()
    path = write_gltf(folder, document, blob)
    document["buffers"][0]["uri"] = uri
    path.write_text(json.dumps(document))
    refused(path, "buffer 0", "base64|names no file inside")


def test_a_buffer_in_a_data_uri_reads(tmp_path):
    import base64

    document, blob = valid()
    document["buffers"][0]["uri"] = ("data:application/octet-stream;base64,"
                                     + base64.b64encode(bytes(blob)).decode())
    (tmp_path / "m.gltf").write_text(json.dumps(document))
    assert np.array_equal(read(tmp_path / "m.gltf").points, POSITIONS)


def test_an_image_outside_the_folder_is_left_out_with_a_warning(tmp_path):
    folder = tmp_path / "model"
    folder.mkdir()
    (tmp_path / "secret.png").write_bytes(encode_png(IMAGE))
    document, blob = valid()
    document["images"] = [{"uri": "../secret.png"}]
    path = write_gltf(folder, document, blob)
    with pytest.warns(OutsideReferenceWarning, match="image 0"):
        parsed = read(path)
    assert parsed.materials[0].texture is None
    assert np.array_equal(parsed.points, POSITIONS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.array_equal(read(path, allow_outside=True).materials[0].texture, IMAGE)


def test_an_image_over_max_pixels_is_refused_naming_it(tmp_path):
    (tmp_path / "m.glb").write_bytes(glb(*valid()))
    error = refused(tmp_path / "m.glb", "image 0", "more than the limit of 3", max_pixels=3)
    assert str(error).endswith("; pass a larger max_pixels= for an image you trust")
    assert error.said(front_end="cli").endswith("; pass a larger --max-pixels for an image you "
                                                "trust")


def test_a_buffer_file_is_read_no_further_than_its_byte_length(tmp_path):
    document, blob = valid()
    path = write_gltf(tmp_path, document, blob)
    with open(tmp_path / "model.bin", "r+b") as file:  # 8 GB more, sparse: never read
        file.truncate(len(blob) + 8 * 10**9)
    assert np.array_equal(read(path).points, POSITIONS)


def test_an_image_file_over_the_byte_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    document, blob = valid()
    (tmp_path / "tex.png").write_bytes(encode_png(IMAGE))
    document["images"] = [{"uri": "tex.png"}]
    path = write_gltf(tmp_path, document, blob)
    monkeypatch.setattr(gltffile, "MAX_IMAGE_BYTES", len(encode_png(IMAGE)) - 1)
    refused(path, "image 0", "bytes, more than the")


def test_accessors_without_a_buffer_view_make_up_a_bounded_number_of_zeros(tmp_path,
                                                                            monkeypatch):
    document, blob = valid()
    document["accessors"][2] = {"componentType": 5126, "count": 4, "type": "VEC2"}  # zero uv
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    assert read(tmp_path / "m.glb").point_arrays[1][1].tolist() == [[0, 1]] * 4  # v flipped
    monkeypatch.setattr(gltffile, "_MAX_ZEROS", 7)
    refused(tmp_path / "m.glb", "accessor 2", "no bufferView, so its 4 rows are zeros the file "
            "does not hold; with the others like it, more than the 7 numbers")


def test_images_that_name_one_source_are_decoded_once(tmp_path, monkeypatch):
    document, blob = valid()
    document["images"] = [{"bufferView": 6, "mimeType": "image/png"}] * 50
    document["textures"] = [{"source": i} for i in range(50)]
    document["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": i}}}
                             for i in range(50)]
    document["meshes"][0]["primitives"] = [
        {**document["meshes"][0]["primitives"][0], "material": i} for i in range(50)]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    decoded = []

    def decode(data, **keywords):
        decoded.append(len(data))
        return decode_image(data, **keywords)

    monkeypatch.setattr(gltffile, "decode_image", decode)
    parsed = read(tmp_path / "m.glb")
    assert len(decoded) == 1 and len(parsed.materials) == 50
    assert all(np.array_equal(m.texture, IMAGE) for m in parsed.materials)


def test_more_nodes_or_mesh_instances_than_the_limits_are_refused(tmp_path, monkeypatch):
    document, blob = valid()
    document["nodes"] = [{"mesh": 0, "translation": [i, 0, 0]} for i in range(3)]
    document["scenes"] = [{"nodes": [0, 1, 2]}]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    assert read(tmp_path / "m.glb").points.shape == (12, 3)  # every instance
    monkeypatch.setattr(gltffile, "_MAX_INSTANCES", 2)
    refused(tmp_path / "m.glb", "node 2", "mesh instance number 3; pvtexmap reads scenes of "
            "at most 2")
    monkeypatch.setattr(gltffile, "_MAX_NODES", 2)
    refused(tmp_path / "m.glb", None, "it has 3 nodes; pvtexmap reads files of at most 2")


def test_an_instanced_accessor_is_decoded_once_and_counted_per_instance(tmp_path, monkeypatch):
    document, blob = valid()
    document["nodes"] = [{"mesh": 0, "translation": [i, 0, 0]} for i in range(2)]
    document["scenes"] = [{"nodes": [0, 1]}]
    (tmp_path / "m.glb").write_bytes(glb(document, blob))
    parsed = read(tmp_path / "m.glb")
    assert np.array_equal(parsed.points[4:], POSITIONS + [1, 0, 0])  # copies, moved apart
    assert np.array_equal(parsed.points[:4], POSITIONS)
    # one instance decodes 4 x (3 + 3 + 2) + 6 = 38 numbers; the second instance's
    # positions (12 more) go past a limit of 45 although they were decoded once
    monkeypatch.setattr(gltffile, "_MAX_VALUES", 45)
    refused(tmp_path / "m.glb", "accessor 0", "past 45")


# ---------------------------------------------------------------------------
# writing
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_a_failed_write_leaves_the_old_files_whole(tmp_path, monkeypatch, suffix):
    from pvtexmap import textured

    geometry = textured.Geometry(POSITIONS, TRIANGLES.astype(np.int64), uv=UV)
    materials = [textured.Material("red", texture=IMAGE)]
    path = tmp_path / f"m{suffix}"
    written = textured.write(path, geometry, materials)
    before = {file: file.read_bytes() for file in written}

    def fail(self, file):
        file.write(b"half")
        raise OSError("disk full")

    monkeypatch.setattr(gltffile._Blob, "write_to", fail)
    with pytest.raises(OSError, match="disk full"):
        textured.write(path, geometry._replace(points=POSITIONS * 2), materials)
    assert {file: file.read_bytes() for file in tmp_path.iterdir()} == before
