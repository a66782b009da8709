"""Textured files in and out: OBJ + MTL, glTF and GLB (pvtexmap.read, mesh.texmap.save).

Round trips are exact where the format stores float32; files written elsewhere
(the Khronos sample model of the reference data, trimesh's and VTK's exporters,
a 3ds Max OBJ that PyMeshLab ships) read with the values they store; every
written glTF passes the Khronos glTF Validator (npm ``gltf-validator``,
installed on first use where node is present) and the same rules checked here
in Python.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import struct
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from helpers import angle_deg, vtk_messages

import pvtexmap
import pvtexmap.plotting
from pvtexmap import ops
from pvtexmap.cli import main
from pvtexmap.imagedata import decode_image, encode_png, write_image
from pvtexmap.textured import Material, TexturedMesh
from pvtexmap.textures import bumps_normal_map, checker

VALIDATOR_VERSION = "2.0.0-dev.3.10"
VALIDATOR_SCRIPT = Path(__file__).with_name("gltf_validate.js")


# ---------------------------------------------------------------------------
# meshes
# ---------------------------------------------------------------------------


def sphere(resolution=24):
    mesh = pv.Sphere(theta_resolution=resolution, phi_resolution=resolution * 2 // 3)
    return mesh.texmap.spherical(up="z")


def mirrored_plane():
    """A plane whose right half mirrors the left half's UVs: handedness +1 and -1."""
    plane = pv.Plane(i_resolution=8, j_resolution=8).triangulate().texmap.planar()
    uv = plane.active_texture_coordinates.copy()
    uv[:, 0] = np.abs(uv[:, 0] - 0.5) * 2
    plane.active_texture_coordinates = uv
    return plane.texmap.tangents()


def two_materials(mesh):
    """``mesh`` with a "Material Ids" cell array: 1 on the upper half, 0 below."""
    mesh = mesh.copy()
    mesh.cell_data["Material Ids"] = (mesh.cell_centers().points[:, 2] > 0).astype(np.int32)
    return mesh


def materials_pair():
    return [Material("lower", base_color=(1, 0.5, 0.25, 1), texture=checker(64, 32)),
            Material("upper", texture=checker(32, 32, squares=4),
                     normal_map=bumps_normal_map(64, 32), normal_scale=0.5)]


def corners(mesh, name):
    """A point array's values at every triangle corner, (M, 3, ...)."""
    return np.asarray(mesh.point_data[name])[mesh.regular_faces]


# ---------------------------------------------------------------------------
# glTF rules, checked in Python (everywhere), and the Khronos validator
# ---------------------------------------------------------------------------


def gltf_json_and_bin(path):
    data = Path(path).read_bytes()
    if Path(path).suffix == ".glb":
        magic, version, length = struct.unpack_from("<4sII", data)
        assert (magic, version, length) == (b"glTF", 2, len(data))
        json_length, kind = struct.unpack_from("<I4s", data, 12)
        assert kind == b"JSON" and json_length % 4 == 0
        document = json.loads(data[20:20 + json_length])
        bin_length, kind = struct.unpack_from("<I4s", data, 20 + json_length)
        assert kind == b"BIN\0" and bin_length % 4 == 0
        start = 28 + json_length
        assert start + bin_length == len(data)
        return document, data[start:start + bin_length]
    document = json.loads(data)
    return document, (Path(path).parent / document["buffers"][0]["uri"]).read_bytes()


COMPONENTS = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def check_gltf_rules(path):
    """The Khronos validator's rules on what pvtexmap writes; returns the document."""
    doc, blob = gltf_json_and_bin(path)
    assert doc["asset"]["version"] == "2.0"
    assert doc["buffers"][0]["byteLength"] <= len(blob) < doc["buffers"][0]["byteLength"] + 4
    for view in doc["bufferViews"]:
        assert view["byteOffset"] + view["byteLength"] <= len(blob)
        assert view["byteOffset"] % 4 == 0
    used_accessors = set()

    def values(index, target):
        used_accessors.add(index)
        acc = doc["accessors"][index]
        view = doc["bufferViews"][acc["bufferView"]]
        assert view.get("target") == target
        dtype = np.dtype(COMPONENTS[acc["componentType"]])
        offset = view["byteOffset"] + acc.get("byteOffset", 0)
        assert offset % dtype.itemsize == 0
        width = SIZES[acc["type"]]
        assert acc["count"] * width * dtype.itemsize <= view["byteLength"]
        return np.frombuffer(blob, dtype, acc["count"] * width, offset).reshape(-1, width)

    for mesh in doc["meshes"]:
        for primitive in mesh["primitives"]:
            attributes = primitive["attributes"]
            position = values(attributes["POSITION"], 34962)
            acc = doc["accessors"][attributes["POSITION"]]
            assert acc["min"] == position.min(axis=0).tolist()
            assert acc["max"] == position.max(axis=0).tolist()
            if "NORMAL" in attributes:
                normal = values(attributes["NORMAL"], 34962).astype(float)
                assert np.abs(np.linalg.norm(normal, axis=1) - 1).max() < 5e-4
            if "TANGENT" in attributes:
                assert "NORMAL" in attributes
                tangent = values(attributes["TANGENT"], 34962).astype(float)
                assert np.abs(np.linalg.norm(tangent[:, :3], axis=1) - 1).max() < 5e-4
                assert set(np.unique(tangent[:, 3])) <= {-1.0, 1.0}
            if "TEXCOORD_0" in attributes:
                assert np.isfinite(values(attributes["TEXCOORD_0"], 34962)).all()
            indices = values(primitive["indices"], 34963).ravel()
            assert indices.size % 3 == 0 and indices.max() < position.shape[0]
            assert indices.dtype.kind == "u" and indices.max() < np.iinfo(indices.dtype).max
            assert primitive.get("mode", 4) == 4
            assert 0 <= primitive["material"] < len(doc["materials"])
    assert used_accessors == set(range(len(doc["accessors"]))), "unused accessors"
    for material in doc["materials"]:
        pbr = material["pbrMetallicRoughness"]
        assert all(0 <= c <= 1 for c in pbr["baseColorFactor"]) and len(pbr["baseColorFactor"]) == 4
        for info in (pbr.get("baseColorTexture"), material.get("normalTexture")):
            if info is not None:
                texture = doc["textures"][info["index"]]
                assert 0 <= texture["sampler"] < len(doc["samplers"])
                image = doc["images"][texture["source"]]
                if "bufferView" in image:
                    view = doc["bufferViews"][image["bufferView"]]
                    assert image["mimeType"] == "image/png" and "target" not in view
                    data = blob[view["byteOffset"]:view["byteOffset"] + view["byteLength"]]
                else:
                    data = (Path(path).parent / image["uri"]).read_bytes()
                assert data[:8] == b"\x89PNG\r\n\x1a\n"
    for sampler in doc.get("samplers", []):
        assert sampler["magFilter"] in (9728, 9729)
        assert sampler["wrapS"] in (10497, 33071, 33648)
    assert doc["scenes"][doc["scene"]]["nodes"] == [0]
    return doc


@pytest.fixture(scope="session")
def gltf_validator():
    """``validate(path) -> report`` with the Khronos glTF Validator; installs its npm
    package into ~/.cache/pvtexmap-tests on first use, skips without node and npm."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node and npm are needed for the Khronos glTF Validator")
    folder = Path(os.environ.get("PVTEXMAP_TEST_CACHE",
                                 Path.home() / ".cache" / "pvtexmap-tests")) / "gltf-validator"
    package = folder / "node_modules" / "gltf-validator"
    if not package.is_dir():
        folder.mkdir(parents=True, exist_ok=True)
        try:
            result = subprocess.run(
                [npm, "install", "--no-audit", "--no-fund", "--no-save",
                 f"gltf-validator@{VALIDATOR_VERSION}"],
                cwd=folder, capture_output=True, text=True, timeout=600)
        except subprocess.TimeoutExpired:
            pytest.skip("npm install gltf-validator timed out (no network?)")
        if result.returncode != 0:
            pytest.skip(f"npm install gltf-validator failed: {result.stderr.strip()[-300:]}")

    def validate(path):
        result = subprocess.run([node, str(VALIDATOR_SCRIPT), str(path)], capture_output=True,
                                text=True, timeout=300,
                                env={**os.environ, "NODE_PATH": str(folder / "node_modules")})
        assert result.returncode == 0, result.stderr[-2000:]
        return json.loads(result.stdout)

    return validate


def assert_valid(validate, path):
    report = validate(path)
    issues = report["issues"]
    messages = [m for m in issues["messages"] if m["severity"] <= 1]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, messages


# the files the validator checks: every feature the writer has
def written_files(folder):
    files = []
    mesh = sphere().texmap.tangents()
    files.append(mesh.texmap.save(folder / "sphere.glb", texture=checker(128, 64))[0])
    files.append(mesh.texmap.save(folder / "normal_mapped.glb", texture=checker(128, 64),
                                  normal_map=bumps_normal_map(128, 64))[0])
    files.append(sphere().texmap.save(folder / "computed_tangents.gltf",
                                      normal_map=bumps_normal_map(128, 64))[0])
    sixteen = (bumps_normal_map(64, 32).astype(np.uint16) * 257)
    files.append(mirrored_plane().texmap.save(folder / "mirrored16.glb", normal_map=sixteen)[0])
    files.append(two_materials(sphere()).texmap.save(folder / "two.glb",
                                                      materials=materials_pair())[0])
    hills = pv.ParametricRandomHills(u_res=30, v_res=30).elevation()
    files.append(hills.texmap.save(folder / "hills.glb", scalars="Elevation", cmap="terrain")[0])
    files.append(pv.Sphere().texmap.save(folder / "plain.glb")[0])
    big = pv.Sphere(theta_resolution=400, phi_resolution=200).texmap.spherical(up="z")
    files.append(big.texmap.save(folder / "uint32_indices.glb", texture=checker(32, 16))[0])
    return files


def test_written_gltf_follows_the_rules(tmp_path):
    for path in written_files(tmp_path):
        check_gltf_rules(path)


def test_written_gltf_passes_the_khronos_validator(tmp_path, gltf_validator):
    for path in written_files(tmp_path):
        assert_valid(gltf_validator, path)


def test_rule_checker_catches_a_broken_file(tmp_path):
    path = sphere().texmap.save(tmp_path / "s.glb")[0]
    data = bytearray(path.read_bytes())
    doc, _ = gltf_json_and_bin(path)
    text = json.dumps(doc).replace('"max":', '"max_":')  # POSITION without bounds
    text = text.encode() + b" " * (-len(text) % 4)
    json_length = struct.unpack_from("<I", data, 12)[0]
    rest = data[20 + json_length:]
    broken = struct.pack("<4sII", b"glTF", 2, 20 + len(text) + len(rest)) + \
        struct.pack("<I4s", len(text), b"JSON") + text + rest
    (tmp_path / "broken.glb").write_bytes(broken)
    with pytest.raises(KeyError):
        check_gltf_rules(tmp_path / "broken.glb")


# ---------------------------------------------------------------------------
# round trips
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_gltf_round_trip_is_float32_exact(tmp_path, suffix):
    mesh = mirrored_plane()
    texture = checker(64, 64)
    normal_map = (bumps_normal_map(32, 32).astype(np.uint16) * 257)
    mesh.texmap.save(tmp_path / f"m{suffix}", texture=texture, normal_map=normal_map)
    back, materials = pvtexmap.read(tmp_path / f"m{suffix}")
    assert isinstance(back, pv.PolyData)
    assert np.array_equal(back.points, mesh.points)
    assert np.array_equal(back.regular_faces, mesh.regular_faces)
    for name in ("Normals", "Texture Coordinates", "Tangents", "Tangent Handedness"):
        assert back[name].dtype == np.float32
        assert np.array_equal(back[name], mesh[name]), name
    assert set(np.unique(back["Tangent Handedness"])) == {-1.0, 1.0}
    assert back.point_data.active_texture_coordinates_name == "Texture Coordinates"
    assert back.point_data.active_normals_name == "Normals"
    assert "Material Ids" not in back.cell_data
    (material,) = materials
    assert np.array_equal(material.texture, texture)
    assert material.normal_map.dtype == np.uint16
    assert np.array_equal(material.normal_map, normal_map)


def test_gltf_round_trip_of_materials_groups_faces_by_material(tmp_path):
    mesh = two_materials(sphere().texmap.tangents())
    written = mesh.texmap.save(tmp_path / "two.glb", materials=materials_pair())
    assert written == [tmp_path / "two.glb"]
    back, materials = pvtexmap.read(written[0])
    ids = mesh.cell_data["Material Ids"]
    order = np.argsort(ids, kind="stable")  # one primitive per material, in id order
    assert np.array_equal(back.regular_faces, mesh.regular_faces[order])
    assert np.array_equal(back.cell_data["Material Ids"], ids[order])
    assert np.array_equal(back.points, mesh.points)
    assert [m.name for m in materials] == ["lower", "upper"]
    assert materials[0].base_color == (1.0, 0.5, 0.25, 1.0)
    assert materials[1].normal_scale == 0.5
    assert np.array_equal(materials[1].normal_map, materials_pair()[1].normal_map)


def test_obj_round_trip_per_corner(tmp_path):
    mesh = two_materials(sphere())
    written = mesh.texmap.save(tmp_path / "m.obj", materials=materials_pair())
    assert [p.name for p in written] == ["m.obj", "m.mtl", "m_lower_color.png",
                                         "m_upper_color.png", "m_upper_normal.png"]
    back, materials = pvtexmap.read(written[0])
    assert back.n_points == mesh.n_points and back.n_cells == mesh.n_cells
    assert np.array_equal(back.points[back.regular_faces].astype(np.float32),
                          mesh.points[mesh.regular_faces])
    for name in ("Texture Coordinates", "Normals"):
        assert np.array_equal(corners(back, name), corners(mesh, name)), name
    assert np.array_equal(back.cell_data["Material Ids"], mesh.cell_data["Material Ids"])
    assert [m.name for m in materials] == ["lower", "upper"]
    assert materials[0].base_color == (1.0, 0.5, 0.25, 1.0)
    assert np.array_equal(materials[1].normal_map, materials_pair()[1].normal_map)
    assert materials[1].normal_scale == 0.5
    # one v per position: the file's vertices are the sphere's, split only at the seams
    ids = back["vtkOriginalPointIds"]
    assert ids.max() + 1 == np.unique(mesh.points, axis=0).shape[0]
    assert np.array_equal(back.points, back.points[ids])


def test_save_leaves_the_mesh_and_materials_alone(tmp_path):
    mesh = sphere()
    before = mesh.copy(deep=True)
    materials = [Material(texture=np.ones((4, 4, 3), np.float64) * 0.5)]
    mesh.texmap.save(tmp_path / "m.glb", materials=materials, normal_map=None)
    assert mesh == before and mesh.array_names == before.array_names
    assert materials[0].texture.dtype == np.float64
    _, (back,) = pvtexmap.read(tmp_path / "m.glb")
    assert back.texture.dtype == np.uint16 and np.all(back.texture == 32768)


def test_normal_map_without_tangents_writes_the_frames_tangents_computes(tmp_path):
    mesh = sphere()
    mesh.texmap.save(tmp_path / "m.glb", normal_map=bumps_normal_map(64, 32))
    back, _ = pvtexmap.read(tmp_path / "m.glb")
    expected = mesh.texmap.tangents()
    assert np.array_equal(back["Tangents"], expected["Tangents"])
    assert np.array_equal(back["Tangent Handedness"], expected["Tangent Handedness"])


def test_pvtexmap_save_writes_a_read_result_back(tmp_path):
    mesh = two_materials(sphere())
    mesh.texmap.save(tmp_path / "a.obj", materials=materials_pair())
    first = pvtexmap.read(tmp_path / "a.obj")
    pvtexmap.save(first, tmp_path / "b.glb")
    second = pvtexmap.read(tmp_path / "b.glb")
    assert second.mesh.n_points == first.mesh.n_points
    assert [m.name for m in second.materials] == ["lower", "upper"]
    with pytest.raises(TypeError, match="mesh.texmap.save"):
        pvtexmap.save(mesh, tmp_path / "c.glb")


# ---------------------------------------------------------------------------
# files no one here wrote
# ---------------------------------------------------------------------------


def test_khronos_normal_tangent_mirror_model(refdata):
    folder = refdata / "NormalTangentMirrorTest"
    mesh, (material,) = pvtexmap.read(folder / "NormalTangentMirrorTest.gltf")
    ref = np.load(folder / "mesh.npz")
    assert mesh.n_points == 2770 and mesh.n_cells == 5240
    assert np.array_equal(mesh.points, ref["positions"].astype(np.float32))
    assert np.array_equal(mesh.regular_faces, ref["faces"])
    assert np.array_equal(mesh["Normals"], ref["normals"].astype(np.float32))
    uv = ref["texcoords_gltf"].astype(np.float32)
    assert np.array_equal(mesh.active_texture_coordinates[:, 0], uv[:, 0])
    assert np.array_equal(mesh.active_texture_coordinates[:, 1], np.float32(1) - uv[:, 1])
    assert np.array_equal(mesh["Tangents"], ref["tangents_gltf"][:, :3].astype(np.float32))
    assert np.array_equal(mesh["Tangent Handedness"], ref["tangents_gltf"][:, 3])
    assert set(np.unique(mesh["Tangent Handedness"])) == {-1.0, 1.0}
    from PIL import Image  # an independent PNG decoder

    with Image.open(folder / "NormalTangentTest_Normal.png") as image:
        assert np.array_equal(material.normal_map, np.asarray(image.convert("RGB")))
    with Image.open(folder / "NormalTangentMirrorTest_BaseColor.png") as image:
        assert np.array_equal(material.texture[..., :3], np.asarray(image.convert("RGB")))


def test_khronos_model_frames_are_what_tangents_computes(refdata):
    mesh, _ = pvtexmap.read(refdata / "NormalTangentMirrorTest" / "NormalTangentMirrorTest.gltf")
    stored = mesh["Tangents"].copy()
    computed = mesh.copy()
    del computed.point_data["Tangents"]
    computed = computed.texmap.tangents(split=False)
    assert angle_deg(stored, computed["Tangents"][:mesh.n_points]).max() < 0.05
    assert np.array_equal(computed["Tangent Handedness"], mesh["Tangent Handedness"])


def test_normal_map_on_the_khronos_frames_without_bitangents(refdata):
    path = refdata / "NormalTangentMirrorTest" / "NormalTangentMirrorTest.gltf"
    mesh, (material,) = pvtexmap.read(path)
    assert "Bitangents" not in mesh.point_data
    mapped = mesh.texmap.apply_normal_map(material.normal_map)
    assert mapped.n_points == mesh.n_points  # the file's frames are used: nothing split
    b = mesh["Tangent Handedness"][:, None] * np.cross(mesh["Normals"], mesh["Tangents"])
    recomputed = ops.apply_normal_map(_with_bitangents(mesh, b), texture=material.normal_map)
    assert np.allclose(pv.wrap(recomputed)["Normals"], mapped["Normals"], atol=1e-6)


def _with_bitangents(mesh, bitangents):
    out = mesh.copy()
    out.point_data["Bitangents"] = bitangents.astype(np.float32)
    return out


def test_trimesh_glb_reads_with_its_geometry(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    from PIL import Image

    source = sphere()
    image = checker(64, 32)
    exported = trimesh.Trimesh(
        source.points, source.regular_faces, process=False,
        visual=trimesh.visual.TextureVisuals(uv=source.active_texture_coordinates,
                                             image=Image.fromarray(image)))
    exported.export(tmp_path / "t.glb")
    mesh, (material,) = pvtexmap.read(tmp_path / "t.glb")
    assert np.array_equal(mesh.points, source.points.astype(np.float32))
    assert np.array_equal(mesh.regular_faces, source.regular_faces)
    assert np.allclose(mesh.active_texture_coordinates, source.active_texture_coordinates,
                       atol=1e-7)
    assert np.array_equal(material.texture[..., :3], image)


def test_multi_primitive_file_from_vtk_gives_one_material_id_per_primitive(tmp_path):
    from vtkmodules.vtkIOExport import vtkGLTFExporter

    plotter = pv.Plotter()
    plotter.add_mesh(sphere(), texture=pv.Texture(checker(32, 16)))
    plotter.add_mesh(pv.Cube(center=(2, 0, 0)).triangulate(), color="red")
    exporter = vtkGLTFExporter()
    exporter.SetRenderWindow(plotter.render_window)
    exporter.SetFileName(str(tmp_path / "scene.gltf"))
    exporter.InlineDataOn()
    exporter.Write()
    plotter.close()
    mesh, materials = pvtexmap.read(tmp_path / "scene.gltf")
    ids = mesh.cell_data["Material Ids"]
    assert len(materials) == 2 and set(np.unique(ids)) == {0, 1}
    n_sphere = sphere().n_cells
    assert sorted(np.bincount(ids).tolist()) == sorted([n_sphere, 12])
    textured = [m for m in materials if m.texture is not None]
    assert len(textured) == 1 and textured[0].texture.shape[:2] == (16, 32)


def test_node_transforms_are_applied_and_a_mirror_flips_winding_and_handedness(tmp_path):
    mesh = mirrored_plane()
    mesh.texmap.save(tmp_path / "m.gltf")
    gltf = json.loads((tmp_path / "m.gltf").read_text())
    gltf["nodes"][0].update(scale=[-2.0, 1.0, 1.0], translation=[0.0, 0.0, 3.0])
    (tmp_path / "mirrored.gltf").write_text(json.dumps(gltf))
    back, _ = pvtexmap.read(tmp_path / "mirrored.gltf")
    assert np.allclose(back.points, mesh.points * [-2, 1, 1] + [0, 0, 3])
    assert np.array_equal(back.regular_faces, mesh.regular_faces[:, [0, 2, 1]])
    assert np.array_equal(back["Tangent Handedness"], -mesh["Tangent Handedness"])
    assert np.allclose(back["Tangents"], mesh["Tangents"] * [-1, 1, 1])
    # the bitangent a viewer builds, w cross(N, T), is the mirrored bitangent
    b_back = back["Tangent Handedness"][:, None] * np.cross(back["Normals"], back["Tangents"])
    assert np.allclose(b_back, mesh["Bitangents"] * [-1, 1, 1], atol=1e-6)
    # the faces still face the normals
    normals = back.compute_normals(cell_normals=True, point_normals=False)["Normals"]
    assert np.all(np.einsum("ij,ij->i", normals, back["Normals"][back.regular_faces[:, 0]]) > 0)


def test_file_requiring_an_unknown_extension_is_refused(tmp_path):
    sphere().texmap.save(tmp_path / "m.gltf")
    gltf = json.loads((tmp_path / "m.gltf").read_text())
    gltf["extensionsUsed"] = gltf["extensionsRequired"] = ["KHR_mesh_gpu_instancing"]
    (tmp_path / "instanced.gltf").write_text(json.dumps(gltf))
    with pytest.raises(ValueError, match="KHR_mesh_gpu_instancing.*gltf-transform"):
        pvtexmap.read(tmp_path / "instanced.gltf")


def bunny_obj():
    spec = importlib.util.find_spec("pymeshlab")
    if spec is None:
        pytest.skip("pymeshlab (which ships the 3ds Max bunny OBJ) is not installed")
    path = Path(spec.origin).parent / "tests" / "sample_meshes" / "bunny10k_textured.obj"
    if not path.is_file():
        pytest.skip(f"{path} is not there")
    return path


def test_real_obj_reads_with_its_file_vertices_split_only_at_uv_seams():
    path = bunny_obj()  # 3ds Max export: relative indices, 5051 v, 6451 vt, 9999 faces
    mesh, (material,) = pvtexmap.read(path)
    vtk_corners = pv.read(path)  # VTK's reader: a point per face corner
    assert vtk_corners.n_points == 3 * 9999
    assert mesh.n_cells == 9999
    ids = mesh["vtkOriginalPointIds"]
    assert ids.max() == 5050 and np.unique(ids).size == 5051
    assert mesh.n_points == 6451  # every file vertex once, plus one per extra vt it has
    # per corner, the same positions and texture coordinates VTK's reader gives
    assert np.allclose(mesh.points[mesh.regular_faces].reshape(-1, 3), vtk_corners.points,
                       atol=1e-5)
    assert np.allclose(mesh.active_texture_coordinates[mesh.regular_faces].reshape(-1, 2),
                       vtk_corners.active_texture_coordinates, atol=1e-6)
    assert material.name == "01_-_Default" and material.base_color == (0.6, 0.6, 0.6, 1.0)
    assert material.texture.shape == (512, 512, 3)


def test_real_obj_gets_smooth_normals_with_no_seam():
    mesh, _ = pvtexmap.read(bunny_obj())
    smooth = mesh.texmap.normals()
    ids = smooth["vtkOriginalPointIds"]
    first = np.zeros(ids.max() + 1, np.int64)
    first[ids[::-1]] = np.arange(ids.size)[::-1]
    assert np.array_equal(smooth["Normals"], smooth["Normals"][first[ids]])  # copies agree
    split_seam = mesh.compute_normals(split_vertices=False).point_data["Normals"]
    gap = angle_deg(split_seam, split_seam[first[ids]])
    assert gap.max() > 20  # compute_normals on the split mesh: a shading seam


# ---------------------------------------------------------------------------
# our OBJ reader on hand-made files
# ---------------------------------------------------------------------------


QUAD_OBJ = """\
# two quads sharing an edge, the right one with its own texture coordinates
mtllib quads.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
v 2 1 0
v 9 9 9
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0 0
vt 0 0
vt 0 1
vn 0 0 1
usemtl left
f 1/1/1 2/2/1 3/3/1 4/4/1
usemtl right
f -6/-2/-1 -3/-1/-1 -2/-4/-1 -5/-3/-1
"""
QUAD_MTL = """\
newmtl left
Kd 1 0 0
map_Kd -s 1 1 1 -clamp on left texture.png
newmtl right
Kd 0 1 0
d 0.5
map_Bump -bm 0.25 normal.png
"""


def test_obj_reader_on_polygons_relative_indices_and_mtl_options(tmp_path):
    (tmp_path / "quads.obj").write_text(QUAD_OBJ)
    (tmp_path / "quads.mtl").write_text(QUAD_MTL)
    write_image(checker(8, 8), tmp_path / "left texture.png")
    write_image(bumps_normal_map(8, 8), tmp_path / "normal.png")
    mesh, materials = pvtexmap.read(tmp_path / "quads.obj")
    # vertex 2 and 3 (1-based) are shared with another vt: split; 7 is unused but kept
    assert mesh.n_points == 7 + 2
    assert mesh["vtkOriginalPointIds"].tolist() == [0, 1, 2, 3, 4, 5, 6, 1, 2]
    assert [mesh.get_cell(i).point_ids for i in range(2)] == [[0, 1, 2, 3], [7, 4, 5, 8]]
    assert mesh.active_texture_coordinates[[7, 8]].tolist() == [[0, 0], [0, 0]]
    assert np.all(mesh["Normals"][[0, 1, 2, 3, 4, 5, 7, 8]] == [0, 0, 1])
    assert np.all(mesh["Normals"][6] == 0)  # the vertex no face uses
    assert mesh.cell_data["Material Ids"].tolist() == [0, 1]
    left, right = materials
    assert (left.name, left.base_color, left.wrap) == ("left", (1.0, 0.0, 0.0, 1.0), "clamp")
    assert np.array_equal(left.texture, checker(8, 8))
    assert right.base_color == (0.0, 1.0, 0.0, 0.5) and right.normal_scale == 0.25
    assert np.array_equal(right.normal_map, bumps_normal_map(8, 8))


def test_obj_reader_takes_the_statements_other_writers_write(tmp_path):
    # CRLF, tabs and leading blanks, comments after numbers and corners, a backslash
    # continuing a line, vertex colours (ignored), a 3-value vt, a missing v value,
    # mixed corner forms, "usemtl" alone, unknown statements, a face of two corners
    text = ("# header\r\n"
            "o thing\r\n"
            "v 0 0 0 1 0 0\r\n"
            "\tv 1 0 0 # a comment\r\n"
            "  v 1 1\r\n"
            "v +0 1 -0.0\r\n"
            "vt 0 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "vn 0 0 1\n"
            "g group\ns 1\nusemtl\nusemtl long\\\r\nname\n"
            "f 1/1/1 2/2/1 \\\n 3/3/1 # the first quad, continued\n"
            "f 1 3 4\n"
            "f 1//1 2//1\n"
            "l 1 2\n")
    (tmp_path / "odd.obj").write_bytes(text.encode())
    mesh, materials = pvtexmap.read(tmp_path / "odd.obj")
    # vertices 1 and 3 are used with a vt and without one: split
    assert mesh["vtkOriginalPointIds"].tolist() == [0, 1, 2, 3, 0, 2]
    assert mesh.points.tolist() == [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0],
                                    [1, 1, 0]]
    assert mesh.regular_faces.tolist() == [[0, 1, 2], [4, 5, 3]]  # the 2-corner face is dropped
    assert mesh.active_texture_coordinates.tolist() == [[0, 0], [1, 0], [1, 1], [0, 0], [0, 0],
                                                        [0, 0]]
    assert "Normals" not in mesh.point_data  # not every corner has one
    assert [m.name for m in materials] == ["long name"]


def test_obj_numbers_read_as_pythons_float_reads_them():
    from pvtexmap import _kernels

    text = " ".join(["1e400", "-1e-400", "+2", "-0", "1000e306", "0.00e-999", "nan", "-inf", "5"])
    v = _kernels.scan_obj(f"v {text}\n".encode())[0]  # the first 3 numbers of each v line
    expected = [float(word) for word in text.split()[:3]]
    assert v.tolist() == expected and np.signbit(v[1])
    for line in text.split():
        assert _kernels.scan_obj(f"v {line} 0 0\n".encode())[0][0] == pytest.approx(
            float(line), nan_ok=True), line
    for bad in ("+-1", "1\\0", "--1", "1e", "0x10"):  # never a number for float() either
        kind = _kernels.scan_obj(f"v {bad} 0 0\n".encode())[8][0]  # error: (kind, ...)
        assert kind == 1, bad
        with pytest.raises(ValueError):
            float(bad)


def test_obj_writer_writes_numbers_as_python_formats_them():
    from pvtexmap import _kernels

    rng = np.random.default_rng(5)
    values = np.concatenate([rng.normal(0, 10.0 ** rng.integers(-30, 30, (40, 1)), (40, 3)),
                             [[-0.0, np.nan, np.inf], [-np.inf, 1e-320, 123456789012]]])
    for dtype, precision in ((np.float64, 17), (np.float32, 9), (np.float64, 9)):
        rows = values.astype(dtype)
        want = (f"v %.{precision}g %.{precision}g %.{precision}g\n" * len(rows)) % tuple(
            rows.ravel().tolist())
        got = _kernels.format_rows(rows, ["v ", " ", " ", "\n"], precision)
        assert got.decode() == want
    ids = rng.integers(-2**40, 2**40, (30, 2))
    assert _kernels.format_rows(ids, ["f ", "//", "\n"], 1).decode() == (
        "f %d//%d\n" * 30) % tuple(ids.ravel().tolist())


def test_obj_reader_warns_of_missing_images_and_reads_the_geometry(tmp_path):
    (tmp_path / "quads.obj").write_text(QUAD_OBJ)
    (tmp_path / "quads.mtl").write_text(QUAD_MTL)
    with pytest.warns(UserWarning, match=r"texture 'left texture\.png'.*does not exist"):
        mesh, materials = pvtexmap.read(tmp_path / "quads.obj")
    assert mesh.n_cells == 2 and materials[0].texture is None


@pytest.mark.parametrize("text, match", [
    ("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "refers to vertex 3, but the file has 2"),
    ("v 0 0 0\n", "no faces"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2 3\n", "is not v"),
    ("v 0 0 0\nv x 0 0\nv 0 1 0\nf 1 2 3\n", "is not numbers"),
])
def test_obj_reader_refuses_broken_files(tmp_path, text, match):
    (tmp_path / "bad.obj").write_text(text)
    with pytest.raises(ValueError, match=match):
        pvtexmap.read(tmp_path / "bad.obj")


@pytest.mark.parametrize("name, match", [
    ("m.fbx", r"\.obj, \.gltf, \.glb"),
    ("missing.glb", "does not exist"),
])
def test_read_refuses_unknown_or_missing_files(tmp_path, name, match):
    with pytest.raises(ValueError, match=match):
        pvtexmap.read(tmp_path / name)


def test_read_refuses_a_broken_glb(tmp_path):
    (tmp_path / "bad.glb").write_bytes(b"glTF\x02\x00\x00\x00garbage")
    with pytest.raises(ValueError, match="not a glTF 2.0 file"):
        pvtexmap.read(tmp_path / "bad.glb")


# ---------------------------------------------------------------------------
# save: options and bad input
# ---------------------------------------------------------------------------


def test_scalar_colours_are_the_lookup_tables(tmp_path):
    hills = pv.ParametricRandomHills(u_res=20, v_res=20).elevation()
    hills.texmap.save(tmp_path / "h.glb", scalars="Elevation", cmap="viridis")
    back, (material,) = pvtexmap.read(tmp_path / "h.glb")
    assert (material.method, material.wrap) == ("nearest", "clamp")
    table = material.texture[0]
    # nearest sampling at u gives texel floor(u * K): VTK's lookup-table index
    u = back.active_texture_coordinates[:, 0].astype(np.float64)
    shown = table[np.minimum((u * table.shape[0]).astype(int), table.shape[0] - 1)]
    lut = pv.LookupTable(cmap="viridis")
    lut.scalar_range = hills.get_data_range("Elevation")
    expected = np.array([lut.map_value(value) for value in hills["Elevation"]])
    assert np.abs(shown[:, :3].astype(int) - np.rint(expected[:, :3] * 255)).max() <= 1


def test_save_options_errors(tmp_path):
    mesh = sphere()
    with pytest.raises(ValueError, match=r"\.obj, \.gltf, \.glb.*mesh.save"):
        mesh.texmap.save(tmp_path / "m.fbx")
    with pytest.raises(ValueError, match="Material Ids"):
        mesh.texmap.save(tmp_path / "m.glb", materials=materials_pair())
    with pytest.raises(ValueError, match="integers 0..1"):
        bad = two_materials(mesh)
        bad.cell_data["Material Ids"] += 1
        bad.texmap.save(tmp_path / "m.glb", materials=materials_pair())
    with pytest.raises(ValueError, match="not both"):
        mesh.texmap.save(tmp_path / "m.glb", texture=checker(8, 8), materials=materials_pair())
    with pytest.raises(ValueError, match="no array 'nope' for scalars"):
        pv.Sphere().texmap.save(tmp_path / "h.glb", scalars="nope")
    with pytest.raises(ValueError, match="texture coordinates"):
        pv.Sphere().texmap.save(tmp_path / "s.glb", texture=checker(8, 8))
    with pytest.raises(TypeError, match="MultiBlock"):
        pv.MultiBlock([mesh]).texmap.save(tmp_path / "b.glb")


# ---------------------------------------------------------------------------
# weld, seam-aware normals, UV sets
# ---------------------------------------------------------------------------


def corner_soup(mesh):
    """Every triangle corner a point of its own, with the point data (as VTK's OBJ
    reader gives a file)."""
    tri = mesh.regular_faces
    soup = pv.PolyData.from_regular_faces(mesh.points[tri.ravel()],
                                          np.arange(tri.size).reshape(-1, 3))
    for name in ("Normals", "Texture Coordinates"):
        soup.point_data[name] = mesh[name][tri.ravel()]
    soup.point_data.active_normals_name = "Normals"
    soup.point_data.active_texture_coordinates_name = "Texture Coordinates"
    return soup


def test_weld_gives_back_the_mesh_a_corner_soup_came_from():
    mesh = sphere()
    soup = corner_soup(mesh)
    welded = soup.texmap.weld()
    assert welded.n_points == mesh.n_points
    assert np.array_equal(welded.points[welded.regular_faces], soup.points[soup.regular_faces])
    assert np.array_equal(corners(welded, "Texture Coordinates"),
                          corners(soup, "Texture Coordinates"))
    # the kept point is the first corner of each group, recorded as its id
    ids = welded["vtkOriginalPointIds"]
    assert np.array_equal(soup.points[ids], welded.points) and ids[0] == 0
    assert soup.n_points == 3 * mesh.n_cells  # the input is unchanged


def test_weld_keeps_real_seams_and_existing_ids():
    mesh = sphere()
    welded = mesh.texmap.weld()
    assert welded.n_points == mesh.n_points  # every split point differs in u
    assert np.array_equal(welded["vtkOriginalPointIds"], mesh["vtkOriginalPointIds"])


def test_seam_aware_normals_agree_across_a_split_seam():
    mesh = sphere()
    del mesh.point_data["Normals"]
    smooth = mesh.texmap.normals()
    ids = smooth["vtkOriginalPointIds"]
    assert np.array_equal(smooth["Normals"], smooth["Normals"][ids])
    assert smooth.point_data.active_normals_name == "Normals"
    radial = smooth.points / np.linalg.norm(smooth.points, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", smooth["Normals"], radial).min() > 0.99
    seamed = mesh.compute_normals(split_vertices=False).point_data["Normals"]
    assert np.abs(seamed - seamed[ids]).max() > 0.1  # what compute_normals does instead


def test_seam_aware_normals_without_ids_weld_by_position():
    soup = corner_soup(sphere())
    del soup.point_data["Normals"]
    smooth = soup.texmap.normals()
    reference = sphere()
    reference.point_data.remove("Normals")
    reference = reference.texmap.normals()
    assert np.allclose(smooth["Normals"], reference["Normals"][reference.regular_faces.ravel()],
                       atol=1e-6)


def test_tangents_and_normal_map_without_normals_use_seam_aware_ones():
    mesh = sphere()
    del mesh.point_data["Normals"]
    framed = mesh.texmap.tangents()
    ids = framed["vtkOriginalPointIds"]
    assert np.array_equal(framed["Normals"], framed["Normals"][ids])
    tangent_only = sphere().texmap.tangents()
    del tangent_only.point_data["Normals"]
    mapped = tangent_only.texmap.apply_normal_map(bumps_normal_map(64, 32))
    assert np.array_equal(mapped["Geometric Normals"], mapped["Geometric Normals"][
        mapped["vtkOriginalPointIds"]])


def test_a_named_uv_set_is_used_and_becomes_active():
    mesh = sphere()
    mesh = mesh.texmap.planar(name="Planar")  # now active; "Texture Coordinates" kept
    framed = mesh.texmap.tangents(tcoords="Texture Coordinates")
    assert framed.point_data.active_texture_coordinates_name == "Texture Coordinates"
    expected = sphere().texmap.tangents()
    assert np.array_equal(framed["Tangents"], expected["Tangents"])
    colored = mesh.texmap.sample(checker(16, 16), tcoords="Texture Coordinates")
    assert np.array_equal(colored["Texture Colors"],
                          sphere().texmap.sample(checker(16, 16))["Texture Colors"])


def test_degenerate_uv_sets_are_refused_naming_the_others():
    mesh = sphere()
    mesh.point_data["eyes"] = np.full((mesh.n_points, 2), -1.0, np.float32)
    mesh.point_data["eyes"][:5] = 0.5
    mesh.point_data["pixels"] = (mesh.active_texture_coordinates * 1024).astype(np.float32)
    with pytest.raises(ValueError, match=r"'eyes' are degenerate: \d+ of its \d+ points have the "
                                         r"same value \(-1, -1\).*'Texture Coordinates'"):
        mesh.texmap.tangents(tcoords="eyes")
    with pytest.raises(ValueError, match="outside.*pixel units"):
        mesh.texmap.sample(checker(8, 8), tcoords="pixels")
    mesh.point_data.active_texture_coordinates_name = "eyes"
    with pytest.raises(ValueError, match="active texture coordinates 'eyes' are degenerate"):
        mesh.texmap.apply_normal_map(bumps_normal_map(8, 8))
    with pytest.raises(ValueError, match="no point array 'nope'.*'eyes'"):
        mesh.texmap.tangents(tcoords="nope")


def test_a_mesh_with_uv_sets_but_none_active_says_which():
    mesh = sphere()
    mesh.point_data["uv2"] = mesh.active_texture_coordinates.copy()
    mesh.point_data.active_texture_coordinates_name = None
    with pytest.raises(ValueError, match="no active texture coordinates.*'uv2'"):
        mesh.texmap.tangents()


# ---------------------------------------------------------------------------
# plotting and the command line
# ---------------------------------------------------------------------------


def test_add_textured_mesh_two_materials(verify_image_cache):
    mesh = two_materials(sphere(48).texmap.tangents())
    plotter = pv.Plotter(window_size=(300, 300))
    actors = pvtexmap.plotting.add_textured_mesh(plotter, TexturedMesh(mesh, materials_pair()))
    assert len(actors) == 2
    plotter.view_xz()
    plotter.show()


def test_add_textured_mesh_arguments():
    plotter = pv.Plotter()
    with pytest.raises(TypeError, match="plotter"):
        pvtexmap.plotting.add_textured_mesh(None, (sphere(), [Material()]))
    with pytest.raises(ValueError, match="Material Ids"):
        pvtexmap.plotting.add_textured_mesh(plotter, (sphere(), materials_pair()))
    with pytest.raises(TypeError, match="Material"):
        pvtexmap.plotting.add_textured_mesh(plotter, (sphere(), ["red"]))
    plotter.close()


def test_cli_convert_show_and_refusals(tmp_path, capsys):
    sphere().save(tmp_path / "s.vtp")
    write_image(checker(64, 32), tmp_path / "c.png")
    write_image(bumps_normal_map(64, 32), tmp_path / "n.png")
    main(["--quiet", "convert", str(tmp_path / "s.vtp"), str(tmp_path / "s.glb"),
          "--texture", str(tmp_path / "c.png"), "--normal-map", str(tmp_path / "n.png")])
    mesh, (material,) = pvtexmap.read(tmp_path / "s.glb")
    assert "Tangents" in mesh.point_data and material.normal_map is not None
    main(["--quiet", "convert", str(tmp_path / "s.glb"), str(tmp_path / "s.obj")])
    _, (again,) = pvtexmap.read(tmp_path / "s.obj")
    assert np.array_equal(again.texture, material.texture)
    main(["--quiet", "show", str(tmp_path / "s.glb"), str(tmp_path / "shot.png"),
          "--window-size", "120", "90"])
    assert decode_image((tmp_path / "shot.png").read_bytes()).shape[:2] == (90, 120)
    capsys.readouterr()
    for command, output, names in [
            (["tangents", str(tmp_path / "s.vtp")], "t.obj", "'Tangents'.*.glb/.gltf"),
            (["tangents", str(tmp_path / "s.vtp")], "t.stl", "'Tangents'"),
            (["sample", str(tmp_path / "s.vtp"), str(tmp_path / "c.png")], "c.glb",
             "'Texture Colors'.*write .vtp")]:
        with pytest.raises(SystemExit) as exit_info:
            main(["--quiet", *command, str(tmp_path / output)])
        assert exit_info.value.code == 2
        message = capsys.readouterr().err
        assert "cannot hold" in message
        assert re.search(names, message), message
        assert not (tmp_path / output).exists()


def test_cli_tcoords_weld_and_normals(tmp_path):
    mesh = sphere().texmap.planar(name="Planar")
    mesh.save(tmp_path / "m.vtp")
    main(["--quiet", "tangents", str(tmp_path / "m.vtp"), str(tmp_path / "t.vtp"),
          "--tcoords", "Texture Coordinates"])
    assert np.array_equal(pv.read(tmp_path / "t.vtp")["Tangents"],
                          sphere().texmap.tangents()["Tangents"])
    corner_soup(sphere()).save(tmp_path / "soup.vtp")
    main(["--quiet", "weld", str(tmp_path / "soup.vtp"), str(tmp_path / "w.vtp")])
    assert pv.read(tmp_path / "w.vtp").n_points == sphere().n_points
    main(["--quiet", "normals", str(tmp_path / "m.vtp"), str(tmp_path / "n.glb")])
    back, _ = pvtexmap.read(tmp_path / "n.glb")
    assert np.allclose(back["Normals"], sphere().texmap.normals()["Normals"])


def test_vtk_pipeline_filters(tmp_path):
    from vtkmodules.vtkFiltersSources import vtkSphereSource

    from pvtexmap.filters import (ComputeNormals, ComputeTangents, TextureMapToSphere,
                                  TexturedMeshWriter, WeldPoints)

    source = vtkSphereSource()
    source.SetThetaResolution(24)
    source.SetPhiResolution(16)
    mapper = TextureMapToSphere()
    mapper.SetInputConnection(source.GetOutputPort())
    mapper.SetUp("z")
    normals = ComputeNormals()
    normals.SetInputConnection(mapper.GetOutputPort())
    weld = WeldPoints()
    weld.SetInputConnection(normals.GetOutputPort())
    framer = ComputeTangents()
    framer.SetInputConnection(weld.GetOutputPort())
    framer.SetTcoords("Texture Coordinates")
    writer = TexturedMeshWriter()
    writer.SetInputConnection(framer.GetOutputPort())
    writer.SetFileName(str(tmp_path / "pipeline.glb"))
    writer.SetNormalMap(bumps_normal_map(64, 32))
    assert writer.Write() == 1
    mesh, (material,) = pvtexmap.read(tmp_path / "pipeline.glb")
    framer.Update()
    expected = pv.wrap(framer.GetOutput())
    assert np.array_equal(mesh["Tangents"], expected["Tangents"])
    assert material.normal_map.shape == (32, 64, 3)
    check_gltf_rules(tmp_path / "pipeline.glb")
    failing = TexturedMeshWriter()
    failing.SetInputConnection(source.GetOutputPort())
    errors = vtk_messages(failing)
    assert failing.Write() == 0 and errors  # no file name


def test_png_encoder_round_trips_every_layout():
    rng = np.random.default_rng(0)
    for shape in [(3, 5), (3, 5, 2), (3, 5, 3), (3, 5, 4)]:
        for dtype in (np.uint8, np.uint16):
            pixels = rng.integers(0, np.iinfo(dtype).max, shape, dtype=dtype, endpoint=True)
            back = decode_image(encode_png(pixels))
            assert back.dtype == dtype
            assert np.array_equal(back, pixels.reshape(shape[0], shape[1], -1))
    import io

    from PIL import Image

    rgb = rng.integers(0, 256, (7, 9, 3), dtype=np.uint8)
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(encode_png(rgb)))), rgb)


# ---------------------------------------------------------------------------
# PLY with a texture (MeshLab, OpenMVS)
# ---------------------------------------------------------------------------

# a unit square of two triangles, its four vertices shared, the right triangle's texture
# coordinates on another part of the image (a seam along the diagonal)
PLY_HEADER = """ply
format ascii 1.0
comment TextureFile {texture}
element vertex 4
property float x
property float y
property float z
element face 2
property list uchar int vertex_indices
property list uchar float texcoord
end_header
"""
PLY_FACES = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 6 0 0 0.5 0 0.5 0.5\n3 0 2 3 6 0.5 0 1 1 0.5 1\n"


def test_ply_round_trip_is_exact_with_its_texture(tmp_path):
    mesh = two_materials(sphere())
    image = checker(32, 16)
    written = mesh.texmap.save(tmp_path / "m.ply", materials=[
        Material("lower", texture=image), Material("upper", texture=checker(8, 8))])
    assert [p.name for p in written] == ["m.ply", "m_lower.png", "m_upper.png"]
    header = written[0].read_bytes().split(b"end_header")[0].decode()
    assert "comment TextureFile m_lower.png\ncomment TextureFile m_upper.png" in header
    back, materials = pvtexmap.read(written[0])
    assert np.array_equal(back.points, mesh.points) and back.n_cells == mesh.n_cells
    for name in ("Texture Coordinates", "Normals"):
        assert np.array_equal(corners(back, name), corners(mesh, name)), name
    assert np.array_equal(back.cell_data["Material Ids"], mesh.cell_data["Material Ids"])
    assert [m.name for m in materials] == ["lower", "upper"]
    assert np.array_equal(materials[0].texture, image) and materials[1].texture.shape == (8, 8, 3)
    # the same written twice reads as the same (no half file, no leftovers)
    mesh.texmap.save(tmp_path / "m.ply", materials=materials)
    assert sorted(p.name for p in tmp_path.iterdir()) == [p.name for p in written]


def test_ply_from_meshlab_splits_vertices_at_texture_seams(tmp_path):
    Image = pytest.importorskip("PIL.Image")
    Image.fromarray(checker(8, 8)).save(tmp_path / "tex.png")
    path = tmp_path / "square.ply"
    path.write_text(PLY_HEADER.format(texture="tex.png") + PLY_FACES)
    mesh, (material,) = pvtexmap.read(path)
    assert mesh.n_points == 6  # vertices 0 and 2 on both sides of the seam
    assert mesh["vtkOriginalPointIds"].tolist() == [0, 1, 2, 3, 0, 2]
    uv = corners(mesh, "Texture Coordinates").reshape(-1, 2)
    assert np.allclose(uv, [[0, 0], [0.5, 0], [0.5, 0.5], [0.5, 0], [1, 1], [0.5, 1]])
    assert material.name == "tex" and np.array_equal(material.texture, checker(8, 8))
    # the same as binary, big endian, with per-vertex s/t instead
    vertices = np.array([(0, 0, 0, 0, 0), (1, 0, 0, 1, 0), (1, 1, 0, 1, 1), (0, 1, 0, 0, 1)],
                        [(n, ">f4") for n in ("x", "y", "z", "s", "t")])
    faces = np.array([(3, (0, 1, 2)), (3, (0, 2, 3))], [("n", "u1"), ("v", ">i4", (3,))])
    header = ("ply\nformat binary_big_endian 1.0\nelement vertex 4\n"
              + "".join(f"property float {n}\n" for n in "xyzst")
              + "element face 2\nproperty list uchar int vertex_indices\nend_header\n")
    path.write_bytes(header.encode() + vertices.tobytes() + faces.tobytes())
    mesh, _ = pvtexmap.read(path)
    assert mesh.n_points == 4 and mesh.regular_faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert mesh.active_texture_coordinates.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]


def test_ply_with_polygons_of_several_sizes_and_other_elements(tmp_path):
    path = tmp_path / "mixed.ply"
    path.write_text("ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\n"
                    "property double y\nproperty double z\nproperty uchar red\n"
                    "element face 2\nproperty list uchar int vertex_indices\n"
                    "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
                    "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n2 0.5 0 9\n4 0 1 2 3\n3 1 4 2\n0 1\n")
    with pytest.warns(UserWarning, match="left out: the vertex properties red; element 'edge'"):
        mesh, (material,) = pvtexmap.read(path)
    assert mesh.n_cells == 2 and mesh.points.dtype == np.float64
    assert mesh.get_cell(0).point_ids == [0, 1, 2, 3] and mesh.get_cell(1).point_ids == [1, 4, 2]
    assert material.texture is None and material.name == "mixed"


@pytest.mark.parametrize("change, match", [
    (lambda t: t.replace("3 0 2 3 6 0.5 0 1 1 0.5 1", "3 0 2 3 4 0.5 0 1 1"),
     r"face 1: its texcoord list has 4 numbers; a face of 3 corners needs 6"),
    (lambda t: t.replace("3 0 2 3 6", "3 0 2 7 6"),
     r"face 1: it refers to vertex 7, but the file has 4 vertices"),
    (lambda t: t.replace("element vertex 4", "element vertex 4000000000"),
     r"element 'vertex': its 4000000000 rows need at least 12000000000 numbers"),
    (lambda t: t.replace("1 1 0\n", "1 nan 0\n"), r"vertex 2 holds a NaN or infinity"),
    (lambda t: t.replace("end_header\n", ""), r"no 'end_header' line"),
    (lambda t: t.replace("ply\n", "plz\n", 1), r"not a PLY file"),
    (lambda t: t.replace("format ascii 1.0", "format ascii 2.0"), r"line 2: its format line"),
    (lambda t: t.replace("0.5 0.5\n", "0.5 x\n"), r"a word that is not a number"),
    (lambda t: t.replace("property float z", "property float z\nproperty float z"),
     r"has two properties 'z'"),
])
def test_ply_reader_refuses_broken_files(tmp_path, change, match):
    path = tmp_path / "bad.ply"
    path.write_text(change(PLY_HEADER.format(texture="none.png") + PLY_FACES))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the texture is missing
        with pytest.raises(pvtexmap.FileFormatError, match=match):
            pvtexmap.read(path)


def test_ply_binary_counts_past_the_file_are_refused_before_reading(tmp_path):
    path = tmp_path / "big.ply"
    path.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n"
                     b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
                     b"property list uchar int vertex_indices\nend_header\n" + bytes(64))
    with pytest.raises(pvtexmap.FileFormatError, match="need at least 12000000000 bytes, and "
                                                       "the file has 64 left"):
        pvtexmap.read(path)


def test_ply_drop_nonfinite_and_a_texture_outside_the_folder(tmp_path):
    model = tmp_path / "model"
    model.mkdir()
    write_image(checker(4, 4), tmp_path / "outside.png")
    path = model / "m.ply"
    path.write_text(PLY_HEADER.format(texture="../outside.png")
                    + PLY_FACES.replace("0 1 0\n", "0 inf 0\n"))
    with pytest.warns(UserWarning) as caught:
        mesh, (material,) = pvtexmap.read(path, drop_nonfinite=True)
    said = " ".join(str(w.message) for w in caught)
    assert "dropped 1 of 2 faces" in said and "'../outside.png'" in said
    assert mesh.n_cells == 1 and np.isfinite(mesh.points).all() and material.texture is None
    assert mesh.n_points == 3


def test_ply_written_reads_in_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    mesh = sphere()
    path = mesh.texmap.save(tmp_path / "m.ply", texture=checker(16, 16))[0]
    loaded = trimesh.load(path, process=False)
    assert np.allclose(loaded.vertices, mesh.points)
    assert np.allclose(loaded.visual.uv, mesh.active_texture_coordinates)


def _ply_outcome(path, data):
    """Read ``data`` as a PLY: the mesh (checked: finite points, faces that index them) or
    the ValueError raised; anything else fails the test."""
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            mesh, _ = pvtexmap.read(path)
        except ValueError as error:
            return error
    assert np.isfinite(mesh.points).all()
    faces = mesh.faces
    assert mesh.n_cells and (faces.size == 0 or faces.max() < mesh.n_points)
    return mesh


@pytest.mark.parametrize("binary", [False, True])
def test_ply_reader_fuzzed_refuses_or_reads_a_valid_mesh(tmp_path, binary):
    hypothesis = pytest.importorskip("hypothesis")
    st = hypothesis.strategies
    write_image(checker(4, 4), tmp_path / "tex.png")
    if binary:
        source = sphere(6).texmap.save(tmp_path / "source.ply", texture=checker(4, 4))[0]
        valid = source.read_bytes().replace(b"source_material.png", b"tex.png")
    else:
        valid = (PLY_HEADER.format(texture="tex.png") + PLY_FACES).encode()
    path = tmp_path / "fuzzed.ply"
    assert not isinstance(_ply_outcome(path, valid), ValueError)

    @hypothesis.settings(max_examples=150, deadline=None, database=None,
                         suppress_health_check=list(hypothesis.HealthCheck))
    @hypothesis.given(st.lists(st.tuples(st.integers(0, len(valid) - 1), st.integers(0, 2),
                                         st.binary(min_size=1, max_size=4)),
                               min_size=1, max_size=4))
    def check(edits):
        data = bytearray(valid)
        for at, kind, value in edits:
            at = min(at, len(data) - 1)
            if kind == 0:
                data[at:at + len(value)] = value  # changed
            elif kind == 1:
                data[at:at] = value  # inserted
            else:
                del data[at:at + len(value)]  # cut
        _ply_outcome(path, bytes(data))

    check()
