"""Compressed glTF: KHR_draco_mesh_compression (DracoPy) and EXT_meshopt_compression
(meshoptimizer) written, validated by the Khronos glTF Validator, and read back within the
quantization error the options promise; files from strangers refused with a clear error."""

from __future__ import annotations

import json
import struct
import sys

import numpy as np
import pytest
import pyvista as pv
import test_files
from test_files import assert_valid

import pvtexmap
from pvtexmap import FileFormatError, gltfcompress
from pvtexmap._checks import AdvisedImportError
from pvtexmap.textured import Material
from pvtexmap.textures import bumps_normal_map, checker

pytest.importorskip("DracoPy")
pytest.importorskip("meshoptimizer")

gltf_validator = test_files.gltf_validator  # the Khronos validator fixture, shared
CODECS = ("draco", "meshopt")


@pytest.fixture(scope="module")
def two_materials():
    """A textured, normal-mapped sphere whose two halves use two materials."""
    mesh = pv.Sphere(theta_resolution=24, phi_resolution=16).texmap.spherical(up="z")
    mesh = mesh.texmap.tangents()
    mesh.cell_data["Material Ids"] = (mesh.cell_centers().points[:, 0] > 0).astype(np.int32)
    materials = [Material("left", texture=checker(32, 16), normal_map=bumps_normal_map(32, 16)),
                 Material("right", texture=checker(16, 16, squares=4), roughness=0.25)]
    return mesh, materials


def nearest(points, queries):
    """The index of the nearest of ``points`` to each of ``queries`` (brute force)."""
    return np.argmin(((queries[:, None, :] - points[None, :, :]) ** 2).sum(axis=2), axis=1)


@pytest.mark.parametrize("codec", CODECS)
@pytest.mark.parametrize("bits", [(14, 10, 12), (9, 6, 8)])
def test_round_trip_is_within_the_promised_quantization_error(tmp_path, two_materials, codec,
                                                              bits):
    mesh, materials = two_materials
    position_bits, normal_bits, texcoord_bits = bits
    path = tmp_path / f"m_{codec}.glb"
    mesh.texmap.save(path, materials=materials, compress=codec, position_bits=position_bits,
                     normal_bits=normal_bits, texcoord_bits=texcoord_bits)
    back = pvtexmap.read(path)
    # the same materials, field for field, images pixel for pixel
    assert [m.name for m in back.materials] == ["left", "right"]
    for read, written in zip(back.materials, materials):
        assert read.roughness == written.roughness
        np.testing.assert_array_equal(read.texture, written.texture)
    np.testing.assert_array_equal(back.materials[0].normal_map, materials[0].normal_map)
    # every triangle's material kept: the same area per material
    for mid in (0, 1):
        want = mesh.extract_cells(mesh.cell_data["Material Ids"] == mid).area
        got = back.mesh.extract_cells(back.mesh.cell_data["Material Ids"] == mid).area
        assert got == pytest.approx(want, rel=1e-2)
    original = np.asarray(mesh.points, np.float64)
    extent = np.ptp(original, axis=0).max()
    step = extent / (2 ** position_bits - 1)
    read_points = np.asarray(back.mesh.points, np.float64)
    # Draco orders the vertices its own way: match each by position, uv and normal (a seam's
    # copies of one position differ in uv)
    match = nearest(np.hstack([original, mesh.active_texture_coordinates,
                               mesh.point_data["Normals"]]),
                    np.hstack([read_points, back.mesh.active_texture_coordinates,
                               back.mesh.point_data["Normals"]]))
    error = np.abs(read_points - original[match]).max()
    assert error <= step / 2 * 1.01 + 1e-6
    assert error > 0  # quantized: a test that cannot fail would pass a float copy too
    # normals, tangents within the normalized step, texture coordinates within theirs
    normals = back.mesh.point_data["Normals"]
    assert np.degrees(np.arccos(np.clip(
        np.einsum("ij,ij->i", normals, mesh.point_data["Normals"][match]), -1, 1))).max() \
        <= np.degrees(2 / (2 ** (normal_bits - 1) - 1)) + 0.05
    uv, uv0 = back.mesh.active_texture_coordinates, mesh.active_texture_coordinates[match]
    assert np.abs(uv - uv0).max() <= 1 / (2 ** texcoord_bits - 1) / 2 * 1.01 + 0.5 / 65535
    handedness = back.mesh.point_data["Tangent Handedness"]
    np.testing.assert_array_equal(handedness, mesh.point_data["Tangent Handedness"][match])


@pytest.mark.parametrize("codec", CODECS)
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_compressed_files_pass_the_khronos_validator(tmp_path, two_materials, gltf_validator,
                                                     codec, suffix):
    mesh, materials = two_materials
    path = tmp_path / f"m{suffix}"
    mesh.texmap.save(path, materials=materials, compress=codec)
    assert_valid(gltf_validator, path)
    document = test_files.gltf_json_and_bin(path)[0]
    extension = {"draco": "KHR_draco_mesh_compression",
                 "meshopt": "EXT_meshopt_compression"}[codec]
    assert extension in document["extensionsRequired"]
    # smaller than the uncompressed file
    plain = tmp_path / f"plain{suffix}"
    mesh.texmap.save(plain, materials=materials)
    assert sum(f.stat().st_size for f in tmp_path.glob("m*")) \
        < sum(f.stat().st_size for f in tmp_path.glob("plain*"))


def test_meshopt_orders_the_vertices_as_its_triangles_first_use_them(tmp_path, two_materials):
    # what meshopt's codecs compress best (glTF-Transform's reorder): each vertex is first
    # used after every vertex before it, across both primitives; a point no triangle uses
    # is kept, last
    mesh, materials = two_materials
    path = tmp_path / "m.glb"
    mesh.texmap.save(path, materials=materials, compress="meshopt")
    flat = pvtexmap.read(path).mesh.regular_faces.reshape(-1)
    assert np.all(flat <= np.r_[-1, np.maximum.accumulate(flat)[:-1]] + 1)
    original = mesh.regular_faces.reshape(-1)  # the sphere's own order is not
    assert not np.all(original <= np.r_[-1, np.maximum.accumulate(original)[:-1]] + 1)
    plane = pv.Plane(i_resolution=3, j_resolution=3).triangulate()
    lonely = pv.PolyData(np.vstack([plane.points, [[5, 5, 5]]]), plane.faces)
    lonely.active_texture_coordinates = np.vstack([plane.active_texture_coordinates, [0, 0]])
    lonely.texmap.save(path, texture=checker(8, 8), compress="meshopt")
    back = pvtexmap.read(path).mesh
    assert back.n_points == lonely.n_points
    np.testing.assert_allclose(back.points[-1], [5, 5, 5], atol=1e-3)


def test_uncompressed_meshopt_texture_coordinates_outside_the_unit_square(tmp_path):
    mesh = pv.Plane(i_resolution=3, j_resolution=3).triangulate()
    mesh.active_texture_coordinates = mesh.active_texture_coordinates * 3 - 1  # tiled
    path = tmp_path / "tiled.glb"
    mesh.texmap.save(path, texture=checker(8, 8), compress="meshopt")
    back = pvtexmap.read(path).mesh
    match = nearest(np.asarray(mesh.points), np.asarray(back.points))  # meshopt's order
    np.testing.assert_allclose(back.active_texture_coordinates,
                               mesh.active_texture_coordinates[match], atol=1e-6)


def test_bad_options_say_what_to_pass(tmp_path):
    mesh = pv.Plane().triangulate()
    with pytest.raises(ValueError, match="compress must be one of 'draco', 'meshopt'"):
        pvtexmap.textured.write(tmp_path / "a.glb", pvtexmap.textured.Geometry(
            mesh.points, mesh.regular_faces), [Material()], compress="zip")
    with pytest.raises(ValueError, match="position_bits must be an integer from 1 to 16"):
        mesh.texmap.save(tmp_path / "a.glb", compress="draco", position_bits=0)
    with pytest.raises(ValueError, match="compress is for .glb and .gltf"):
        mesh.texmap.save(tmp_path / "a.obj", compress="draco")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("codec,module", [("draco", "DracoPy"), ("meshopt", "meshoptimizer")])
def test_a_missing_extra_is_named(tmp_path, monkeypatch, codec, module):
    mesh = pv.Plane().triangulate()
    path = tmp_path / "a.glb"
    mesh.texmap.save(path, compress=codec)
    monkeypatch.setitem(sys.modules, module, None)
    with pytest.raises(AdvisedImportError, match=rf"pip install 'pvtexmap\[{codec}\]'"):
        mesh.texmap.save(tmp_path / "b.glb", compress=codec)
    with pytest.raises(AdvisedImportError, match=rf"pip install 'pvtexmap\[{codec}\]'"):
        pvtexmap.read(path)
    assert not (tmp_path / "b.glb").exists()


def _rewrite(path, change):
    """Rewrite a GLB's JSON chunk through ``change(document)`` (the BIN chunk kept)."""
    data = path.read_bytes()
    size = struct.unpack_from("<I", data, 12)[0]
    document = json.loads(data[20:20 + size])
    change(document)
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + size:]
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 20 + len(text) + len(rest))
                     + struct.pack("<I4s", len(text), b"JSON") + text + rest)


@pytest.mark.parametrize("codec,change,message", [
    ("meshopt", lambda d: d["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]
     .update(count=5), "count 5 x byteStride 8 is not the bufferView's byteLength"),
    ("meshopt", lambda d: d["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]
     .update(byteLength=8), "cannot be decoded by meshoptimizer"),
    ("meshopt", lambda d: d["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]
     .update(filter="QUATERNION", byteStride=4),
     "filter QUATERNION does not go with ATTRIBUTES data of byteStride 4"),
    ("draco", lambda d: [a.update(count=3) for a in d["accessors"][:3]],
     "compressed data decodes to 121 rows"),
    ("draco", lambda d: d["meshes"][0]["primitives"][0]["extensions"]
     ["KHR_draco_mesh_compression"]["attributes"].update(POSITION=9),
     "Draco attribute 9, which the data does not hold"),
    ("draco", lambda d: d["bufferViews"][0].update(byteLength=16),
     "Draco data cannot be decoded"),
])
def test_files_from_strangers_are_checked_before_use(tmp_path, codec, change, message):
    mesh = pv.Plane(i_resolution=10, j_resolution=10).triangulate()
    path = tmp_path / "a.glb"
    mesh.texmap.save(path, texture=checker(8, 8), compress=codec)
    _rewrite(path, change)
    with pytest.raises(FileFormatError, match=message):
        pvtexmap.read(path)


@pytest.mark.parametrize("codec", CODECS)
def test_pvtexmap_save_compresses_what_read_returned(tmp_path, two_materials, codec):
    mesh, materials = two_materials
    mesh.texmap.save(tmp_path / "plain.glb", materials=materials)
    pvtexmap.save(pvtexmap.read(tmp_path / "plain.glb"), tmp_path / "small.glb", compress=codec,
                  position_bits=10)
    document = test_files.gltf_json_and_bin(tmp_path / "small.glb")[0]
    assert document["extensionsRequired"][0] == {"draco": "KHR_draco_mesh_compression",
                                                 "meshopt": "EXT_meshopt_compression"}[codec]
    back = pvtexmap.read(tmp_path / "small.glb")
    assert [m.name for m in back.materials] == ["left", "right"]
    step = np.ptp(mesh.points, axis=0).max() / (2 ** 10 - 1)
    assert np.abs(np.asarray(back.mesh.bounds) - mesh.bounds).max() <= step / 2 * 1.01


# -- KTX2 textures (KHR_texture_basisu, pyktx) --------------------------------------------

needs_pyktx = pytest.mark.skipif(not gltfcompress.available("ktx2"),
                                 reason="pyktx (the ktx2 extra, built against libktx) is absent")


def assert_valid_but_ktx2(validate, path):
    """No errors, and no warnings but the two the Khronos glTF Validator (2.0.0-dev.3.10)
    gives every KTX2 image: it has no KHR_texture_basisu, so it knows no 'image/ktx2' and
    no KTX2 bytes (KhronosGroup/glTF-Validator#177, open). A canary: once a validator
    reads KTX2, the second assertion fails, and this becomes assert_valid."""
    report = validate(path)
    document = test_files.gltf_json_and_bin(path)[0]
    ktx2 = {f"/images/{i}" for i, image in enumerate(document["images"])
            if image.get("mimeType", "image/ktx2") == "image/ktx2"}
    assert ktx2 and report["issues"]["numErrors"] == 0
    warnings = {(m["code"], m["pointer"]) for m in report["issues"]["messages"]
                if m["severity"] <= 1}
    allowed = {("IMAGE_UNRECOGNIZED_FORMAT", image) for image in ktx2} \
        | {("VALUE_NOT_IN_LIST", f"{image}/mimeType") for image in ktx2}
    assert warnings <= allowed and ("IMAGE_UNRECOGNIZED_FORMAT", min(ktx2)) in warnings


def _ktx2_header(data):
    """(levelCount, supercompressionScheme, colorModel, colorPrimaries, transferFunction) of
    KTX2 file bytes."""
    assert data[:12] == gltfcompress.KTX2_MAGIC
    levels, scheme, dfd = struct.unpack_from("<II", data, 40) + struct.unpack_from("<I", data, 48)
    model, primaries, transfer = data[dfd + 12:dfd + 15]
    return levels, scheme, model, primaries, transfer


@needs_pyktx
@pytest.mark.parametrize("codec", [None, "meshopt"])
def test_ktx2_textures_are_basis_universal_as_the_extension_asks(tmp_path, two_materials,
                                                                 gltf_validator, codec):
    mesh, materials = two_materials
    path = tmp_path / "m.glb"
    mesh.texmap.save(path, materials=materials, textures="ktx2", compress=codec)
    assert_valid_but_ktx2(gltf_validator, path)
    document, blob = test_files.gltf_json_and_bin(path)
    assert gltfcompress.BASISU in document["extensionsRequired"]
    assert all("source" not in t and "source" in t["extensions"][gltfcompress.BASISU]
               for t in document["textures"])
    headers = {}
    for image in document["images"]:
        assert image["mimeType"] == "image/ktx2"
        view = document["bufferViews"][image["bufferView"]]
        data = blob[view["byteOffset"]:view["byteOffset"] + view["byteLength"]]
        headers[image["name"]] = _ktx2_header(data)
    # every mip level (32 x 16: 6, 16 x 16: 5); colour as ETC1S (BasisLZ, model 163) in
    # sRGB (transfer 2, primaries BT.709); the normal map UASTC (model 166) with Zstandard,
    # linear (1), primaries unspecified (0)
    assert headers == {"left texture": (6, 1, 163, 1, 2), "left normal_map": (6, 2, 166, 0, 1),
                       "right texture": (5, 1, 163, 1, 2)}
    # read back near what was written (Basis is lossy), the same size
    back = pvtexmap.read(path)
    for read, written in zip(back.materials, materials):
        assert read.texture.shape == written.texture.shape
        error = np.abs(read.texture.astype(int) - written.texture).mean()
        assert 0 < error < 16  # ETC1S on a tiny checker with hard edges: its worst case
    normals = back.materials[0].normal_map
    assert normals.shape == materials[0].normal_map.shape
    assert np.abs(normals.astype(int) - materials[0].normal_map).max() <= 16


@needs_pyktx
def test_ktx2_beside_a_gltf_and_a_grey_occlusion(tmp_path, gltf_validator):
    mesh = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
    grey = np.tile(np.linspace(0, 255, 8, dtype=np.uint8), (8, 1))
    files = mesh.texmap.save(tmp_path / "m.gltf", texture=checker(8, 8), occlusion=grey,
                             textures="ktx2")
    assert [f.suffix for f in files] == [".gltf", ".bin", ".ktx2", ".ktx2"]
    assert_valid_but_ktx2(gltf_validator, files[0])
    # the grey occlusion is a red-only (linear) texture
    assert _ktx2_header(files[3].read_bytes())[4] == 1
    back = pvtexmap.read(files[0]).materials[0]
    assert np.abs(back.occlusion[:, :, 0].astype(int) - grey).max() <= 8


def test_ktx2_needs_its_extra_and_8_bit_images_with_sides_of_4(tmp_path, monkeypatch):
    mesh = pv.Plane().triangulate()
    monkeypatch.setitem(sys.modules, "pyktx", None)
    with pytest.raises(AdvisedImportError, match=r"pip install 'pvtexmap\[ktx2\]'"):
        mesh.texmap.save(tmp_path / "a.glb", texture=checker(8, 8), textures="ktx2")
    with pytest.raises(ValueError, match="textures must be 'ktx2' or None, got 'webp'"):
        mesh.texmap.save(tmp_path / "a.glb", textures="webp")
    with pytest.raises(ValueError, match="textures is for .glb and .gltf"):
        mesh.texmap.save(tmp_path / "a.obj", textures="ktx2")
    monkeypatch.undo()
    if gltfcompress.available("ktx2"):
        with pytest.raises(ValueError, match="is 10 x 8; KHR_texture_basisu needs sides"):
            mesh.texmap.save(tmp_path / "a.glb", texture=checker(10, 8), textures="ktx2")
        with pytest.raises(ValueError, match="is uint16; KTX2 textures hold 8-bit"):
            mesh.texmap.save(tmp_path / "a.glb", texture=checker(8, 8).astype(np.uint16) * 257,
                             textures="ktx2")
    assert not list(tmp_path.iterdir())


def test_a_ktx2_texture_with_a_png_beside_it_reads_the_png_without_pyktx(tmp_path,
                                                                         monkeypatch):
    mesh = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
    path = tmp_path / "a.glb"
    mesh.texmap.save(path, texture=checker(8, 8))

    def basisu(document):  # a KTX2 source beside the PNG: image 1, garbage
        document["images"].append({"bufferView": len(document["bufferViews"]),
                                   "mimeType": "image/ktx2"})
        document["bufferViews"].append({"buffer": 0, "byteOffset": 0, "byteLength": 4})
        document["textures"][0]["extensions"] = {gltfcompress.BASISU: {"source": 1}}
        document["extensionsUsed"] = [gltfcompress.BASISU]
    _rewrite(path, basisu)
    monkeypatch.setitem(sys.modules, "pyktx", None)
    np.testing.assert_array_equal(pvtexmap.read(path).materials[0].texture, checker(8, 8))


@needs_pyktx
def test_a_ktx2_file_read_without_pyktx_names_the_extra(tmp_path, monkeypatch):
    mesh = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
    path = tmp_path / "a.glb"
    mesh.texmap.save(path, texture=checker(8, 8), textures="ktx2")
    monkeypatch.setitem(sys.modules, "pyktx", None)
    with pytest.raises(AdvisedImportError, match=r"pip install 'pvtexmap\[ktx2\]'"):
        pvtexmap.read(path)


@needs_pyktx
@pytest.mark.parametrize("change,message", [
    (lambda data: data[:-16], "cannot be read by libktx"),
    (lambda data: data[:20] + struct.pack("<II", 1 << 16, 1 << 16) + data[28:],
     "declares 65536 x 65536 pixels, more than"),
    (lambda data: data[:40], "is not KTX 2 data"),
])
def test_ktx2_from_strangers_is_checked_before_use(tmp_path, change, message):
    mesh = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
    path = tmp_path / "a.gltf"
    files = mesh.texmap.save(path, texture=checker(8, 8), textures="ktx2")
    files[2].write_bytes(change(files[2].read_bytes()))
    with pytest.raises(FileFormatError, match=message):
        pvtexmap.read(path)
