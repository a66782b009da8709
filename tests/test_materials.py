"""Materials through files: glTF's metallic-roughness model in glTF/GLB and OBJ + MTL.

Every field of ``Material`` survives ``read(save(m))`` where the format holds
it, and a format that cannot hold a field says which (a MaterialWarning);
images pass through as the bytes they were read from, each stored once;
alpha modes and double-sidedness are read, drawn and written; MTL's map
statements are used as real files use them.
"""

from __future__ import annotations

import importlib.util
import io
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from PIL import Image
import test_files
from test_files import assert_valid, check_gltf_rules, gltf_json_and_bin

import pvtexmap
from pvtexmap import FileFormatError
from pvtexmap.plotting import add_textured_mesh
from pvtexmap.textured import Material, TexturedMesh
from pvtexmap.texturedtypes import IMAGE_FIELDS, MaterialWarning
from pvtexmap.textures import bumps_normal_map, checker

gltf_validator = test_files.gltf_validator  # the Khronos validator fixture, shared
# the geometry compressions whose library is installed, and the extensions each writes
CODECS = {codec: extensions for codec, library, extensions in (
    ("draco", "DracoPy", ("KHR_draco_mesh_compression",)),
    ("meshopt", "meshoptimizer", ("EXT_meshopt_compression", "KHR_mesh_quantization")))
    if importlib.util.find_spec(library) is not None}

SCALARS = ("base_color", "normal_scale", "method", "wrap", "metallic", "roughness",
           "occlusion_strength", "emissive_color", "emissive_strength", "alpha_mode",
           "alpha_cutoff", "double_sided", "transforms")


def globe():
    return pv.Sphere(theta_resolution=16, phi_resolution=12).texmap.spherical(up="z")


def gradient(height, width, channels=3, seed=0):
    """An image whose texels all differ (so a resampled or re-encoded one would show)."""
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, (height, width, channels), dtype=np.uint8)


def full_material():
    """A material with every field glTF holds set away from its default."""
    orm = gradient(16, 32, seed=1)
    return Material(
        "full", base_color=(1, 0.5, 0.25, 0.75), texture=gradient(32, 64, 4, seed=2),
        normal_map=bumps_normal_map(64, 32), normal_scale=0.7, method="nearest", wrap="clamp",
        metallic=0.25, roughness=0.625, metallic_roughness=orm, occlusion=orm,
        occlusion_strength=0.5, emissive=gradient(8, 8, seed=3), emissive_color=(0.25, 0.5, 1),
        emissive_strength=3.0, alpha_mode="mask", alpha_cutoff=0.375, double_sided=False,
        transforms={"texture": {"offset": (0.125, 0.25), "rotation": 0.5, "scale": (2.0, 4.0)},
                    "emissive": {"scale": (0.5, 0.5)}})


def assert_same_material(back, material, fields=SCALARS, images=IMAGE_FIELDS):
    for name in fields:
        assert getattr(back, name) == getattr(material, name), name
    for name in images:
        expected = getattr(material, name)
        if expected is None:
            assert getattr(back, name) is None, name
        else:
            assert np.array_equal(getattr(back, name), expected), name


def images_of(path):
    """The bytes of every image of a written glTF/GLB, and the document."""
    doc, blob = gltf_json_and_bin(path)
    found = []
    for image in doc.get("images", []):
        if "bufferView" in image:
            view = doc["bufferViews"][image["bufferView"]]
            found.append(blob[view["byteOffset"]:view["byteOffset"] + view["byteLength"]])
        else:
            found.append((Path(path).parent / image["uri"]).read_bytes())
    return found, doc


def jpeg_bytes(pixels, quality=90):
    out = io.BytesIO()
    Image.fromarray(pixels).save(out, format="JPEG", quality=quality)
    return out.getvalue()


# ---------------------------------------------------------------------------
# the model
# ---------------------------------------------------------------------------


def test_material_checks_and_clips_its_fields():
    material = Material("m", metallic=2, roughness=-1, emissive_color=(2, 0.5, -1),
                        occlusion_strength=1.5)
    assert (material.metallic, material.roughness) == (1.0, 0.0)
    assert material.emissive_color == (1.0, 0.5, 0.0) and material.occlusion_strength == 1.0
    with pytest.raises(ValueError, match="alpha_mode"):
        Material(alpha_mode="cutout")
    with pytest.raises(ValueError, match="emissive_strength must be at least 0"):
        Material(emissive_strength=-1)
    with pytest.raises(ValueError, match="normal_scale must be a finite number"):
        Material(normal_scale=float("inf"))
    with pytest.raises(ValueError, match="transforms maps an image field"):
        Material(transforms={"colour": {"offset": (0, 0)}})
    with pytest.raises(ValueError, match="transforms maps an image field"):
        Material(transforms={"texture": {"skew": 1}})
    assert Material().changed() == []
    assert Material(alpha_cutoff=0.1).changed() == []  # only used in mask mode
    assert Material(alpha_mode="mask", alpha_cutoff=0.1).changed() == ["alpha_mode",
                                                                      "alpha_cutoff"]


def test_appearance_draws_each_alpha_mode():
    image = np.array([[[10, 20, 30, 50], [10, 20, 30, 200]]], np.uint8)
    texture, opacity = Material(texture=image).appearance()
    assert texture.shape == (1, 2, 3) and opacity == 1.0 and np.array_equal(texture, image[..., :3])
    texture, opacity = Material(texture=image, alpha_mode="blend",
                                base_color=(1, 1, 1, 0.5)).appearance()
    assert texture is image and opacity == 0.5
    # mask: alpha times the factor's against the cutoff: 200/255 * 0.5 = 0.39
    texture, opacity = Material(texture=image, alpha_mode="mask", alpha_cutoff=0.39,
                                base_color=(1, 1, 1, 0.5)).appearance()
    assert texture[..., 3].tolist() == [[0, 255]] and opacity == 1.0
    texture, _ = Material(texture=image, alpha_mode="mask", alpha_cutoff=0.4,
                          base_color=(1, 1, 1, 0.5)).appearance()
    assert texture[..., 3].tolist() == [[0, 0]]
    sixteen = image.astype(np.uint16) * 257
    texture, _ = Material(texture=sixteen, alpha_mode="mask", alpha_cutoff=0.5).appearance()
    assert texture[..., 3].tolist() == [[0, 65535]]
    assert Material(base_color=(1, 1, 1, 0.6), alpha_mode="mask").appearance() == (None, 1.0)


def render(material, *, behind=False):
    """The image of a unit square with ``material`` seen straight on (or from behind)."""
    plane = pv.Plane(i_resolution=1, j_resolution=1).triangulate().texmap.planar()
    plotter = pv.Plotter(off_screen=True, window_size=(80, 80))
    plotter.background_color = "black"
    add_textured_mesh(plotter, TexturedMesh(plane, [material]), smooth_shading=False)
    plotter.camera_position = "xy"
    if behind:
        plotter.camera.azimuth = 180
    plotter.camera.zoom(1.6)  # the square fills the window
    image = plotter.screenshot(return_img=True).astype(float).mean(axis=2)
    plotter.close()
    return image[20:60, 5:28].mean(), image[20:60, 52:75].mean()  # left, right halves


def test_alpha_modes_render_opaque_masked_and_blended():
    image = np.full((4, 4, 4), 255, np.uint8)
    image[:, 2:, 3] = 64  # the right half a quarter opaque
    opaque = render(Material(texture=image))
    masked = render(Material(texture=image, alpha_mode="mask", alpha_cutoff=0.5))
    blended = render(Material(texture=image, alpha_mode="blend"))
    assert opaque[0] > 150 and abs(opaque[0] - opaque[1]) < 2  # alpha ignored
    assert abs(masked[0] - opaque[0]) < 2 and masked[1] < 2  # cut away
    assert abs(blended[0] - opaque[0]) < 2 and 0.15 < blended[1] / opaque[1] < 0.4
    assert min(render(Material(texture=image), behind=True)) > 150  # double sided
    assert max(render(Material(texture=image, double_sided=False), behind=True)) < 2


# ---------------------------------------------------------------------------
# glTF
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("compress", [None, *CODECS])
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_gltf_round_trip_keeps_every_field(tmp_path, suffix, compress, recwarn):
    material = full_material()
    path = globe().texmap.save(tmp_path / f"m{suffix}", materials=[material],
                               compress=compress)[0]
    if compress is None:  # the Python rules read plain accessors (the validator: every file)
        check_gltf_rules(path)
    with pytest.warns(MaterialWarning, match="KHR_texture_transform of material 0's "
                                             "baseColorTexture, material 0's emissiveTexture"):
        _, (back,) = pvtexmap.read(path)
    assert back.name == "full"
    assert_same_material(back, material)
    _, doc = images_of(path)
    assert sorted(doc["extensionsUsed"]) == sorted(["KHR_materials_emissive_strength",
                                                    "KHR_texture_transform",
                                                    *CODECS.get(compress, ())])
    written = doc["materials"][0]
    assert written["alphaMode"] == "MASK" and written["alphaCutoff"] == 0.375
    assert "doubleSided" not in written  # glTF's default, false
    assert not [w for w in recwarn if issubclass(w.category, MaterialWarning)
                and "cannot hold" in str(w.message)]


def test_packed_orm_and_shared_images_are_stored_once(tmp_path):
    orm = gradient(16, 16, seed=4)
    color = gradient(16, 16, seed=5)
    mesh = globe()
    mesh.cell_data["Material Ids"] = np.arange(mesh.n_cells) % 3
    shared = Material("shared", texture=color, occlusion=orm, metallic_roughness=orm)
    other = Material("other", texture=color.copy())  # equal pixels, another array
    path = mesh.texmap.save(tmp_path / "m.glb", materials=[shared, other, shared])[0]
    data, doc = images_of(path)
    assert len(data) == 2  # the colour and the ORM, once each
    assert len(doc["materials"]) == 2 and len(doc["meshes"][0]["primitives"]) == 3
    assert [p["material"] for p in doc["meshes"][0]["primitives"]] == [0, 1, 0]
    first = doc["materials"][0]
    occlusion = doc["textures"][first["occlusionTexture"]["index"]]["source"]
    packed = doc["textures"][first["pbrMetallicRoughness"]["metallicRoughnessTexture"]["index"]]
    assert occlusion == packed["source"]
    back, materials = pvtexmap.read(path)
    assert materials[0] is materials[2] and materials[0] is not materials[1]
    # saved again: still one material for the primitives that share one, images once
    again = pvtexmap.save((back, materials), tmp_path / "again.glb")[0]
    data_again, doc_again = images_of(again)
    assert data_again == data and len(doc_again["materials"]) == 2


def test_an_unchanged_jpeg_stays_the_same_bytes(tmp_path):
    pixels = gradient(32, 64, seed=6)
    jpeg = jpeg_bytes(pixels)
    (tmp_path / "photo.jpg").write_bytes(jpeg)
    path = globe().texmap.save(tmp_path / "m.gltf", texture=pixels)[0]
    doc = json.loads(path.read_text())
    doc["images"][0]["uri"] = "photo.jpg"
    path.write_text(json.dumps(doc))
    mesh, materials = pvtexmap.read(path)
    for suffix in (".glb", ".gltf"):
        out = pvtexmap.save((mesh, materials), tmp_path / f"out{suffix}")[0]
        (stored,), written = images_of(out)
        assert stored == jpeg  # not a PNG several times larger
        if suffix == ".glb":
            assert written["images"][0]["mimeType"] == "image/jpeg"
        else:
            assert written["images"][0]["uri"].endswith(".jpg")
    obj = pvtexmap.save((mesh, materials), tmp_path / "out.obj")
    assert [p.suffix for p in obj] == [".obj", ".mtl", ".jpg"] and obj[2].read_bytes() == jpeg
    materials[0].texture[0, 0] += 1  # changed: encoded anew
    (stored,), written = images_of(pvtexmap.save((mesh, materials), tmp_path / "new.glb")[0])
    assert stored[:8] == b"\x89PNG\r\n\x1a\n" and written["images"][0]["mimeType"] == "image/png"
    # a JPEG given as a path is that JPEG too
    (stored,), _ = images_of(globe().texmap.save(tmp_path / "path.glb",
                                                 texture=tmp_path / "photo.jpg")[0])
    assert stored == jpeg


def test_khronos_model_materials_and_images_pass_through(refdata, tmp_path):
    folder = refdata / "NormalTangentMirrorTest"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its ORM image is not in the refdata
        mesh, (material,) = pvtexmap.read(folder / "NormalTangentMirrorTest.gltf")
    assert material.double_sided and material.alpha_mode == "opaque"
    assert (material.metallic, material.roughness) == (1.0, 1.0)  # glTF's defaults
    assert material.texture.ndim == 3 and material.normal_map.ndim == 3
    out = pvtexmap.save((mesh, [material]), tmp_path / "mirror.glb")[0]
    stored, doc = images_of(out)
    assert sorted(stored) == sorted([(folder / "NormalTangentMirrorTest_BaseColor.png")
                                     .read_bytes(),
                                     (folder / "NormalTangentTest_Normal.png").read_bytes()])
    assert doc["materials"][0]["doubleSided"] is True


def test_gltf_refuses_bad_material_values(tmp_path):
    path = globe().texmap.save(tmp_path / "m.gltf")[0]
    doc = json.loads(path.read_text())
    for key, value, match in (("alphaMode", "CUTOUT", "alphaMode"),
                              ("doubleSided", 1, "doubleSided"),
                              ("alphaCutoff", "half", "alphaCutoff")):
        broken = json.loads(json.dumps(doc))
        broken["materials"][0][key] = value
        path.write_text(json.dumps(broken))
        with pytest.raises(FileFormatError, match=f"material 0: its '{match}'"):
            pvtexmap.read(path)
    doc["materials"][0]["alphaCutoff"] = -1
    path.write_text(json.dumps(doc))
    with pytest.raises(FileFormatError, match="material 0: alpha_cutoff must be at least 0"):
        pvtexmap.read(path)


def test_gltf_warns_naming_obj_only_maps_it_cannot_hold(tmp_path):
    material = Material("shiny", texture=checker(16, 16), specular=gradient(8, 8),
                        shininess=gradient(8, 8, 1))
    with pytest.warns(MaterialWarning, match="glTF cannot hold .* 'shiny': specular, shininess"):
        globe().texmap.save(tmp_path / "m.glb", materials=[material])


def test_written_material_files_pass_the_khronos_validator(tmp_path, gltf_validator):
    orm = gradient(16, 16, seed=7)
    materials = [full_material(), Material("blend", base_color=(1, 1, 1, 0.5),
                                           alpha_mode="blend", texture=checker(16, 16),
                                           occlusion=orm, metallic_roughness=orm)]
    mesh = globe()
    mesh.cell_data["Material Ids"] = np.arange(mesh.n_cells) % 2
    pixels = gradient(32, 64, seed=19)
    (tmp_path / "photo.jpg").write_bytes(jpeg_bytes(pixels))
    source = globe().texmap.save(tmp_path / "source.gltf", texture=pixels)[0]
    doc = json.loads(source.read_text())
    doc["images"][0]["uri"] = "photo.jpg"
    source.write_text(json.dumps(doc))
    read = pvtexmap.read(source)  # its JPEG passes through
    # every extension pvtexmap writes, with each geometry compression it has
    for compress in (None, *CODECS):
        for suffix in (".glb", ".gltf"):
            name = f"{compress}{suffix}"
            path = mesh.texmap.save(tmp_path / f"m_{name}", materials=materials,
                                    compress=compress)[0]
            assert_valid(gltf_validator, path)
            used = set(gltf_json_and_bin(path)[0]["extensionsUsed"])
            assert {"KHR_texture_transform", "KHR_materials_emissive_strength",
                    *CODECS.get(compress, ())} <= used, name
            assert_valid(gltf_validator, pvtexmap.save(read, tmp_path / f"jpeg_{name}",
                                                       compress=compress)[0])


def test_save_puts_bakes_into_their_slots(tmp_path):
    ao = gradient(16, 32, 1, seed=8)
    orm = gradient(16, 32, seed=9)
    emission = gradient(16, 32, seed=10)
    path = globe().texmap.save(tmp_path / "m.glb", occlusion=ao, metallic_roughness=orm,
                               emissive=emission)[0]
    _, (material,) = pvtexmap.read(path)
    assert np.array_equal(material.occlusion, ao) and np.array_equal(material.emissive, emission)
    assert np.array_equal(material.metallic_roughness, orm) and material.texture is None
    with pytest.raises(ValueError, match="either as occlusion or inside materials"):
        globe().texmap.save(tmp_path / "x.glb", occlusion=ao, materials=[Material()])
    (tmp_path / "notes.txt").write_text("not an image")
    with pytest.raises(ValueError, match="notes.txt"):
        globe().texmap.save(tmp_path / "y.glb", occlusion=tmp_path / "notes.txt")
    assert not (tmp_path / "y.glb").exists() and not (tmp_path / "x.glb").exists()


# ---------------------------------------------------------------------------
# OBJ + MTL
# ---------------------------------------------------------------------------


def test_obj_round_trip_keeps_what_mtl_holds_and_names_the_rest(tmp_path):
    material = full_material()
    with pytest.warns(MaterialWarning) as caught:
        written = globe().texmap.save(tmp_path / "m.obj", materials=[material])
    message = str(caught[0].message)
    assert ("OBJ + MTL cannot hold these material fields, which are left out: 'full': "
            "method, occlusion, occlusion_strength, alpha_mode, alpha_cutoff, double_sided, "
            "transforms") in message
    mtl = written[1].read_text()
    for statement in ("Pr 0.625", "Pm 0.25", "Ke 0.75 1.5 3", "map_Pr m_full_roughness.png",
                      "map_Pm m_full_metallic.png", "norm m_full_normal.png",
                      "map_Ke -o 0 0.5 -s 0.5 0.5 m_full_emissive.png",
                      "map_Bump -bm 0.7 m_full_normal.png"):
        assert statement + "\n" in mtl, statement
    _, (back,) = pvtexmap.read(written[0])
    assert_same_material(back, material, fields=("base_color", "normal_scale", "wrap",
                                                 "metallic", "roughness"),
                         images=("texture", "normal_map", "emissive"))
    # the emission is the same light: colour times strength (Ke holds their product)
    assert np.allclose(np.multiply(back.emissive_color, back.emissive_strength),
                       np.multiply(material.emissive_color, material.emissive_strength))
    # metallic-roughness: its green and blue channels, as two grey files
    assert np.array_equal(back.metallic_roughness[..., 1:], material.metallic_roughness[..., 1:])
    assert back.occlusion is None and back.double_sided
    # transforms: offset and scale as -o and -s, the rotation left out (and said)
    assert back.transforms == {"texture": {"offset": (0.125, 0.25), "scale": (2.0, 4.0)},
                               "emissive": {"offset": (0.0, 0.0), "scale": (0.5, 0.5)}}
    assert back.alpha_mode == "blend"  # d 0.75


def test_obj_blended_texture_alpha_round_trips_as_map_d(tmp_path):
    image = gradient(8, 8, 4, seed=11)
    material = Material("leaf", texture=image, alpha_mode="blend")
    written = globe().texmap.save(tmp_path / "m.obj", materials=[material])
    assert "map_d -imfchan m m_leaf_color.png\n" in written[1].read_text()
    _, (back,) = pvtexmap.read(written[0])
    assert back.alpha_mode == "blend" and np.array_equal(back.texture, image)


MTL_MAPS = """\
newmtl real
Ka 0 0 0
Ks 0.5 0.5 0.5
Ns 100
illum 2
Kd 1 1 1
map_Kd color.png
map_d -imfchan r mask.png
map_Ks spec.jpg
map_Ns gloss.png
map_Disp normal.png
map_RMA packed.png
Ps 0.5
newmtl bumpy
bump height.png
Ps 0.25
"""


def write_mtl_model(folder, mtl):
    (folder / "m.mtl").write_text(mtl)
    path = folder / "m.obj"
    path.write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                    "usemtl real\nf 1/1 2/2 3/3\nusemtl bumpy\nf 1/1 2/2 3/3\n")
    return path


def test_mtl_maps_are_used_as_real_files_use_them(tmp_path):
    color, mask = gradient(8, 8, seed=12), gradient(4, 4, seed=13)
    spec, gloss = gradient(8, 8, seed=14), gradient(8, 8, 1, seed=15)
    normal = bumps_normal_map(16, 8)
    height = gradient(8, 8, 1, seed=16)
    for name, pixels in (("color.png", color), ("mask.png", mask), ("gloss.png", gloss),
                         ("normal.png", normal), ("height.png", height)):
        Image.fromarray(pixels.squeeze()).save(tmp_path / name)
    (tmp_path / "spec.jpg").write_bytes(jpeg_bytes(spec))
    with pytest.warns(MaterialWarning) as caught:
        _, (real, bumpy) = pvtexmap.read(write_mtl_model(tmp_path, MTL_MAPS))
    said = [str(w.message) for w in caught]
    assert len(said) == 1  # every statement not understood, once for the file
    assert ("statements no material field holds, left out: map_RMA (line 12); Ps (lines 13, "
            "16); bump of a height map, not a normal map (make one with "
            "pvtexmap.textures.height_to_normal_map) (line 15)") in said[0]
    # map_d: the mask's red channel as the colour's alpha (resized to it, nearest texel)
    assert real.texture.shape == (8, 8, 4) and real.alpha_mode == "blend"
    assert np.array_equal(real.texture[..., :3], color)
    assert np.array_equal(real.texture[..., 3], mask[..., 0].repeat(2, 0).repeat(2, 1))
    assert real.specular.shape == (8, 8, 3) and np.array_equal(real.shininess, gloss)
    assert np.array_equal(real.normal_map, normal)  # map_Disp holding a normal map
    assert bumpy.normal_map is None
    # written back: the JPEG as it was
    with pytest.warns(MaterialWarning, match="map_RMA"):
        written = pvtexmap.save(pvtexmap.read(tmp_path / "m.obj"), tmp_path / "out.obj")
    assert (tmp_path / "out_real_specular.jpg").read_bytes() == (tmp_path / "spec.jpg").read_bytes()
    assert "map_Ks out_real_specular.jpg\n" in written[1].read_text()


def test_mtl_metallic_and_roughness_files_pack_into_one_image(tmp_path):
    rough, metal = gradient(4, 4, 1, seed=17), gradient(8, 8, 3, seed=18)
    Image.fromarray(rough[..., 0]).save(tmp_path / "rough.png")
    Image.fromarray(metal).save(tmp_path / "metal.png")
    _, (material, _) = pvtexmap.read(write_mtl_model(
        tmp_path, "newmtl real\nPm 0.5\nPr 0.25\nmap_Pr rough.png\nmap_Pm -imfchan b metal.png\n"
                  "newmtl bumpy\n"))
    packed = material.metallic_roughness
    assert packed.shape == (8, 8, 3) and (packed[..., 0] == 255).all()
    assert np.array_equal(packed[..., 1], rough[..., 0].repeat(2, 0).repeat(2, 1))
    assert np.array_equal(packed[..., 2], metal[..., 2])
    assert (material.metallic, material.roughness) == (0.5, 0.25)
    # one file named as both channels is the packed image as it is
    Image.fromarray(metal).save(tmp_path / "orm.png")
    _, (material, _) = pvtexmap.read(write_mtl_model(
        tmp_path, "newmtl real\nmap_Pr -imfchan g orm.png\nmap_Pm -imfchan b orm.png\n"
                  "Ke 2 1 0\nnewmtl bumpy\n"))
    assert np.array_equal(material.metallic_roughness, metal)
    assert material.emissive_color == (1.0, 0.5, 0.0) and material.emissive_strength == 2.0


def test_gltf_material_extensions_no_field_holds_are_reported(tmp_path):
    path = globe().texmap.save(tmp_path / "m.gltf", texture=checker(8, 8))[0]
    doc = json.loads(path.read_text())
    material = doc["materials"][0]
    material["extensions"] = {"KHR_materials_clearcoat": {"clearcoatFactor": 1.0},
                              "KHR_materials_emissive_strength": {"emissiveStrength": 2.0}}
    material["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {
        "EXT_texture_webp": {"source": 0}}
    doc["extensionsUsed"] = ["KHR_materials_clearcoat", "KHR_materials_emissive_strength",
                             "EXT_texture_webp"]
    path.write_text(json.dumps(doc))
    with pytest.warns(MaterialWarning, match=r"extensions no Material field holds, left out: "
                      r"EXT_texture_webp \(material 0\); KHR_materials_clearcoat \(material 0\)"):
        _, (back,) = pvtexmap.read(path)
    assert back.emissive_strength == 2.0


def test_mtl_offset_and_scale_are_texture_transforms_both_ways(tmp_path):
    Image.fromarray(gradient(4, 4, seed=20)).save(tmp_path / "tex.png")
    _, (material, _) = pvtexmap.read(write_mtl_model(
        tmp_path, "newmtl real\nmap_Kd -o 0.25 0.5 -s 2 4 tex.png\nnewmtl bumpy\n"))
    # looked up at o + s * (u, v), v up: in glTF's v down, offset v is 1 - 0.5 - 4
    assert material.transforms == {"texture": {"offset": (0.25, -3.5), "scale": (2.0, 4.0)}}
    written = pvtexmap.save(pvtexmap.read(tmp_path / "m.obj"), tmp_path / "out.obj")
    assert "map_Kd -o 0.25 0.5 -s 2 4 out_real_color.png\n" in written[1].read_text()
    glb = pvtexmap.save(pvtexmap.read(tmp_path / "m.obj"), tmp_path / "out.glb")[0]
    with pytest.warns(MaterialWarning, match="KHR_texture_transform"):
        _, (back, _) = pvtexmap.read(glb)
    assert back.transforms == material.transforms
    rotated = Material("turned", texture=checker(8, 8),
                       transforms={"texture": {"rotation": 0.5}})
    with pytest.warns(MaterialWarning, match="'turned': transforms"):
        globe().texmap.save(tmp_path / "turned.obj", materials=[rotated])


def test_command_line_reads_a_textured_ply_with_its_texture(tmp_path, capsys):
    """`pvtexmap convert in.ply out.glb` (and every command that reads a mesh) takes a PLY
    that names its texture through pvtexmap.read: the texture and the per-face texcoord
    lists arrive, and a PLY written with images is pvtexmap's; a PLY without either still
    goes through VTK's reader and writer, colours kept."""
    from test_files import PLY_FACES, PLY_HEADER

    from pvtexmap.cli import main

    image = gradient(8, 16)
    Image.fromarray(image).save(tmp_path / "tex.png")
    (tmp_path / "square.ply").write_text(PLY_HEADER.format(texture="tex.png") + PLY_FACES)
    main(["convert", str(tmp_path / "square.ply"), str(tmp_path / "square.glb"), "--quiet"])
    direct, _ = pvtexmap.read(tmp_path / "square.ply")
    back, (material,) = pvtexmap.read(tmp_path / "square.glb")
    np.testing.assert_array_equal(material.texture, image)
    np.testing.assert_allclose(back.points[back.regular_faces],
                               direct.points[direct.regular_faces])
    np.testing.assert_allclose(back.active_texture_coordinates[back.regular_faces],
                               direct.active_texture_coordinates[direct.regular_faces],
                               atol=1e-7)
    # an operation on it keeps the file's own material (tangents from its texcoords)
    main(["tangents", str(tmp_path / "square.ply"), str(tmp_path / "framed.glb"), "--quiet"])
    framed, (material,) = pvtexmap.read(tmp_path / "framed.glb")
    np.testing.assert_array_equal(material.texture, image)
    assert "Tangents" in framed.point_data
    # written to PLY with images: pvtexmap's writer, its texture beside it
    main(["convert", str(tmp_path / "square.glb"), str(tmp_path / "again.ply"), "--quiet"])
    again, (material,) = pvtexmap.read(tmp_path / "again.ply")
    np.testing.assert_array_equal(material.texture, image)
    np.testing.assert_allclose(again.active_texture_coordinates[again.regular_faces],
                               direct.active_texture_coordinates[direct.regular_faces],
                               atol=1e-7)
    plane = pv.Plane(i_resolution=2, j_resolution=2).triangulate().texmap.planar()
    plane.save(tmp_path / "plane.vtp")
    main(["convert", str(tmp_path / "plane.vtp"), str(tmp_path / "plane.ply"), "--texture",
          str(tmp_path / "tex.png"), "--quiet"])
    np.testing.assert_array_equal(pvtexmap.read(tmp_path / "plane.ply").materials[0].texture,
                                  image)
    # texcoord lists of the wrong length: one line naming the file and the face
    (tmp_path / "bad.ply").write_text(PLY_HEADER.format(texture="tex.png") + PLY_FACES.replace(
        "3 0 2 3 6 0.5 0 1 1 0.5 1", "3 0 2 3 4 0.5 0 1 1"))
    with pytest.raises(SystemExit) as exited:
        main(["convert", str(tmp_path / "bad.ply"), str(tmp_path / "bad.glb"), "--quiet"])
    assert exited.value.code == 2 and not (tmp_path / "bad.glb").exists()
    assert ("bad.ply': face 1: its texcoord list has 4 numbers; a face of 3 corners needs 6"
            in capsys.readouterr().err)
    # coloured vertices without a texture: VTK's reader, which keeps the colours
    coloured = pv.Plane(i_resolution=2, j_resolution=2).triangulate()
    coloured.point_data["RGB"] = np.arange(27, dtype=np.uint8).reshape(9, 3)
    coloured.save(tmp_path / "coloured.ply", texture="RGB")
    main(["convert", str(tmp_path / "coloured.ply"), str(tmp_path / "coloured.vtp"), "--quiet"])
    kept = pv.read(tmp_path / "coloured.vtp")
    np.testing.assert_array_equal(kept.point_data["RGB"], coloured.point_data["RGB"])
    main(["convert", str(tmp_path / "coloured.vtp"), str(tmp_path / "again.ply"), "--quiet"])
    assert b"comment VTK generated PLY File" in (tmp_path / "again.ply").read_bytes()[:100]


# ---------------------------------------------------------------------------
# bad input: clear errors, nothing half-written
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".glb", ".gltf", ".obj", ".ply", ".usda"])
@pytest.mark.parametrize("field, value", [
    ("texture", "notes.txt"), ("normal_map", np.zeros(5, np.uint8)),
    ("emissive", np.zeros((4, 4, 7), np.uint8)), ("occlusion", 3.5)])
def test_a_material_image_that_is_not_an_image_is_refused_naming_it(tmp_path, suffix, field,
                                                                   value):
    if suffix == ".usda":
        pytest.importorskip("pxr")
    (tmp_path / "notes.txt").write_text("not an image")
    if isinstance(value, str):
        value = tmp_path / value
    material = Material("bad", texture=checker(8, 8))
    setattr(material, field, value)
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises((ValueError, TypeError), match=f"bad {field.replace('_', ' ')}"):
        globe().texmap.save(out / f"m{suffix}", materials=[material])
    assert list(out.iterdir()) == []


@pytest.mark.parametrize("kind", ["ply", "draco", "meshopt"])
def test_a_failed_write_leaves_the_old_file_whole(tmp_path, monkeypatch, kind):
    """PLY and compressed glTF go to a temporary name too: a write that fails half-way
    leaves the file that was there as it was, and no part file."""
    from contextlib import contextmanager

    from pvtexmap import fileaccess, gltffile, plyfile

    library = {"draco": "DracoPy", "meshopt": "meshoptimizer"}.get(kind)
    if library is not None:
        pytest.importorskip(library)
    path = tmp_path / ("m.ply" if kind == "ply" else "m.glb")
    options = {} if kind == "ply" else {"compress": kind}
    mesh = globe()
    mesh.texmap.save(path, **options)
    before = {file.name: file.read_bytes() for file in tmp_path.iterdir()}

    @contextmanager
    def failing(target):
        with fileaccess.replacing(target) as file:
            file.write(b"half")
            raise OSError("disk full")

    if kind == "ply":
        monkeypatch.setattr(plyfile, "replacing", failing)
    else:
        monkeypatch.setattr(gltffile, "replacing", failing)
    with pytest.raises(OSError, match="disk full"):
        mesh.scale(2).texmap.save(path, **options)
    assert {file.name: file.read_bytes() for file in tmp_path.iterdir()} == before
