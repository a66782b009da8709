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
from pvtexmap import FileFormatError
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
