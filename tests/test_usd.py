"""USD and USDZ through usd-core: what is written is what reads back, AR Quick Look's rules,
and the files from strangers. Skipped (all but the missing-extra error) without usd-core."""

import importlib.util
import json
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

import pvtexmap
from pvtexmap import textured, usdfile
from pvtexmap._checks import AdvisedImportError
from pvtexmap.fileaccess import FileFormatError, OutsideReferenceWarning
from pvtexmap.names import HANDEDNESS, MATERIAL_IDS, NORMALS, ORIGINAL_IDS, TANGENTS, TCOORDS
from pvtexmap.texturedtypes import Geometry, Material, MaterialWarning

needs_usd = pytest.mark.skipif(not usdfile.available(), reason="usd-core is not installed")
RNG = np.random.default_rng(7)


def image(height, width, channels):
    return RNG.integers(0, 256, (height, width, channels), dtype=np.uint8)


def full_material():
    """Every field USD holds set away from its default (factors float32 holds as decimals
    of a few digits: read back as those decimals)."""
    orm = image(4, 4, 3)
    return Material("full one", base_color=(1, 0.5, 0.25, 0.8), texture=image(4, 8, 4),
                    normal_map=image(4, 4, 3), normal_scale=0.7, metallic=0.3, roughness=0.6,
                    metallic_roughness=orm, occlusion=orm, occlusion_strength=0.4,
                    emissive=image(2, 2, 3), emissive_color=(1, 0.5, 0.2), emissive_strength=2,
                    alpha_mode="mask", alpha_cutoff=0.3, wrap="mirror", double_sided=False,
                    transforms={"texture": {"offset": (0.1, 0.2), "rotation": 0.3,
                                            "scale": (2, 3)},
                                "normal_map": {"scale": (4, 4)}})


def plain_material():
    return Material("plain", base_color=(0.2, 0.3, 0.4, 0.5), alpha_mode="blend", metallic=0.9,
                    roughness=0.1, emissive_color=(0.1, 0.2, 0.3), double_sided=False)


def geometry(material_ids=None):
    """A fan of 4 triangles over 6 points, with unit normals, st and tangents."""
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0.2], [0, 1, 0], [-1, 0.5, 0.1],
                       [0.5, -1, 0]], np.float64) + 0.123456789
    triangles = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 5, 1]])
    normals = RNG.normal(size=(6, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    tangents = np.zeros((6, 4), np.float32)
    tangents[:, :3] = np.cross(normals, [0, 0, 1])
    tangents[:, :3] /= np.linalg.norm(tangents[:, :3], axis=1, keepdims=True)
    tangents[:, 3] = [1, -1, 1, 1, -1, 1]
    return Geometry(points, triangles, normals.astype(np.float32),
                    RNG.random((6, 2)).astype(np.float32), tangents, material_ids)


SCALARS = ("name", "base_color", "normal_scale", "metallic", "roughness", "occlusion_strength",
           "emissive_color", "emissive_strength", "alpha_mode", "alpha_cutoff", "double_sided",
           "wrap", "method")


def assert_same_material(back, material):
    for name in SCALARS:
        assert getattr(back, name) == getattr(material, name), name
    for field in ("texture", "normal_map", "metallic_roughness", "occlusion", "emissive"):
        expected = getattr(material, field)
        if expected is None:
            assert getattr(back, field) is None, field
        else:
            assert np.array_equal(getattr(back, field), expected), field
    assert back.transforms.keys() == material.transforms.keys()
    for field, transform in material.transforms.items():
        assert back.transforms[field].keys() == transform.keys(), field
        for key, value in transform.items():
            np.testing.assert_allclose(back.transforms[field][key], value, atol=2e-7)


def arrays_of(mesh):
    data = pv.wrap(mesh).point_data
    return {name: np.asarray(data[name]) for name in data.keys()}


def test_missing_usd_core_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pxr", None)  # import pxr raises ImportError
    path = tmp_path / "m.usdz"
    with pytest.raises(AdvisedImportError, match=r"usd-core.*pip install 'pvtexmap\[usd\]'"):
        textured.write(path, geometry(), [Material()])
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "m.usda").write_text("#usda 1.0\n")
    with pytest.raises(AdvisedImportError, match="usd-core"):
        textured.read(tmp_path / "m.usda")


@needs_usd
@pytest.mark.parametrize("suffix", [".usda", ".usdc", ".usd", ".usdz"])
def test_geometry_and_bindings_read_back_as_written(tmp_path, suffix):
    from pxr import Usd, UsdGeom, UsdShade

    written = geometry(np.array([1, 0, 1, 1]))
    materials = [full_material(), plain_material()]
    path = tmp_path / f"m{suffix}"
    with warnings.catch_warnings():
        warnings.simplefilter("error", MaterialWarning)  # both hold all they have
        files = textured.write(path, written, materials)
    assert files[0] == path and all(f.is_file() for f in files)
    assert len(files) == (1 if suffix == ".usdz" else 5)  # the ORM image stored once
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f.name for f in files)
    mesh, back = textured.read(path)
    assert [m.name for m in back] == ["full one", "plain"]
    arrays = arrays_of(mesh)
    np.testing.assert_array_equal(pv.wrap(mesh).points, written.points.astype(np.float32))
    np.testing.assert_array_equal(arrays[TCOORDS], written.uv)
    np.testing.assert_allclose(arrays[NORMALS], written.normals, atol=1e-7)
    np.testing.assert_allclose(arrays[TANGENTS], written.tangents[:, :3], atol=1e-7)
    np.testing.assert_array_equal(arrays[HANDEDNESS], written.tangents[:, 3])
    assert ORIGINAL_IDS not in arrays  # vertex primvars: no point split
    np.testing.assert_array_equal(pv.wrap(mesh).regular_faces, written.triangles)
    ids = np.asarray(pv.wrap(mesh).cell_data[MATERIAL_IDS])
    assert [back[i].name for i in ids] == [materials[i].name for i in written.material_ids]
    # as pxr itself sees the file: vertex st, a subset per material, each bound
    stage = Usd.Stage.Open(str(path))
    prim = stage.GetPrimAtPath("/m/Mesh")
    assert UsdGeom.PrimvarsAPI(prim).GetPrimvar("st").GetInterpolation() == "vertex"
    assert UsdGeom.Mesh(prim).GetSubdivisionSchemeAttr().Get() == "none"
    bound = {}
    for subset in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets():
        material = UsdShade.MaterialBindingAPI(subset.GetPrim()).ComputeBoundMaterial()[0]
        bound[material.GetPrim().GetDisplayName() or material.GetPrim().GetName()] = \
            list(subset.GetIndicesAttr().Get())
    assert bound == {"full one": [1], "plain": [0, 2, 3]}
    assert UsdGeom.GetStageUpAxis(stage) == "Y" and stage.GetDefaultPrim().GetName() == "m"


@needs_usd
@pytest.mark.parametrize("suffix", [".usda", ".usdz"])
def test_every_material_field_usd_holds_round_trips(tmp_path, suffix):
    materials = [full_material(), plain_material()]
    path = tmp_path / f"m{suffix}"
    textured.write(path, geometry(np.array([0, 1, 1, 0])), materials)
    _, back = textured.read(path)
    for read, material in zip(back, materials):
        assert_same_material(read, material)


@needs_usd
def test_opaque_alpha_and_textured_alpha_modes_read_back(tmp_path):
    rgba = image(2, 2, 4)
    materials = [Material("opaque", base_color=(1, 1, 1, 0.5), texture=rgba),
                 Material("blend", texture=rgba, alpha_mode="blend"),
                 Material("mask", alpha_mode="mask", alpha_cutoff=0.75)]
    path = tmp_path / "m.usdc"
    textured.write(path, geometry(np.array([0, 1, 2, 0])), materials)
    _, back = textured.read(path)
    for read, material in zip(back, materials):
        assert (read.alpha_mode, read.base_color, read.alpha_cutoff) == \
            (material.alpha_mode, material.base_color, material.alpha_cutoff)
        assert np.array_equal(read.texture, material.texture) or material.texture is None


@needs_usd
def test_what_usd_cannot_hold_is_named(tmp_path):
    materials = [Material("near", method="nearest", specular=image(2, 2, 3)),
                 Material("one side", double_sided=False),
                 Material("see through", base_color=(1, 0, 0, 0.5))]
    with pytest.warns(MaterialWarning, match=r"USD cannot hold .*'near': method, specular; "
                                             r"'one side': double_sided; "
                                             r"'see through': base_color"):
        textured.write(tmp_path / "m.usda", geometry(np.array([0, 1, 2, 0])), materials)


@needs_usd
def test_a_failed_package_leaves_no_file(tmp_path, monkeypatch):
    from pxr import UsdUtils

    monkeypatch.setattr(UsdUtils, "CreateNewARKitUsdzPackage", lambda *args: False)
    path = tmp_path / "m.usdz"
    with pytest.raises(ValueError, match="could not make the USDZ package"):
        textured.write(path, geometry(), [Material(texture=image(2, 2, 3))])
    assert list(tmp_path.iterdir()) == []


def _shader_definitions():
    """A plugin folder of UsdPreviewSurface's shader definitions, which usd-core's wheels
    leave out (Sdr then knows no UsdPreviewSurface, and the checker's shader-type rule
    stops): Blender's bpy ships them. None when neither has them."""
    from pxr import Sdr, Tf

    try:
        if Sdr.Registry().GetShaderNodeByIdentifier("UsdPreviewSurface"):
            return ""
    except Tf.ErrorException:
        pass
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        return None
    found = list(Path(spec.submodule_search_locations[0]).glob(
        "lib/usd/usdShaders/resources/shaders/shaderDefs.usda"))
    return found[0].parent if found else None


@needs_usd
def test_written_usdz_passes_arkit_compliance(tmp_path, run_python):
    shaders = _shader_definitions()
    if shaders is None:
        pytest.skip("no UsdPreviewSurface shader definitions (usd-core's wheel has none)")
    from pxr import UsdUtils

    if not hasattr(UsdUtils, "ComplianceChecker"):
        pytest.skip("this usd-core has no UsdUtils.ComplianceChecker (removed in 26.x)")
    env = {}
    if shaders:
        plugin = tmp_path / "usdShaders" / "resources"
        (plugin / "shaders").mkdir(parents=True)
        for file in shaders.iterdir():
            (plugin / "shaders" / file.name).write_bytes(file.read_bytes())
        (plugin / "plugInfo.json").write_text(json.dumps({"Plugins": [{
            "Info": {"Types": {"UsdShadersDiscoveryPlugin": {"bases": ["SdrDiscoveryPlugin"]}},
                     "ShaderResources": "shaders"},
            "LibraryPath": "", "Name": "usdShaders", "ResourcePath": ".", "Root": ".",
            "Type": "library"}]}))
        env["PXR_PLUGINPATH_NAME"] = str(plugin)
    good = tmp_path / "good.usdz"
    materials = [full_material(), plain_material()]
    materials[0].normal_scale = 1  # the rules warn of any other normal-map scale
    textured.write(good, geometry(np.array([0, 1, 1, 0])), materials)
    bad = tmp_path / "bad.usdz"  # a plain one without its upAxis: the checker must see it
    textured.write(tmp_path / "plain.usdc", geometry(), [plain_material()])
    code = textwrap.dedent(f"""
        import json
        from pxr import Sdf, Sdr, Tf, UsdUtils
        try:  # the first look-up reports usdHydra's missing definitions; later ones work
            Sdr.Registry().GetShaderNodeByIdentifier("UsdPreviewSurface")
        except Tf.ErrorException:
            pass
        plain = Sdf.Layer.FindOrOpen({str(tmp_path / 'plain.usdc')!r})
        plain.pseudoRoot.ClearInfo("upAxis")
        plain.Export({str(tmp_path / 'bad.usdc')!r})
        UsdUtils.CreateNewUsdzPackage(Sdf.AssetPath({str(tmp_path / 'bad.usdc')!r}),
                                      {str(bad)!r})
        found = {{}}
        for path in ({str(good)!r}, {str(bad)!r}):
            checker = UsdUtils.ComplianceChecker(arkit=True)
            checker.CheckCompliance(path)
            found[path] = checker.GetErrors() + checker.GetFailedChecks()
        print(json.dumps(found))
        """)
    found = json.loads(run_python(code, **env).splitlines()[-1])
    assert found[str(good)] == []
    assert any("upAxis" in text for text in found[str(bad)])


USDA_QUAD = """#usda 1.0
(
    upAxis = "Y"
)
def Xform "Moved"
{
    double3 xformOp:translate = (10, 0, 0)
    uniform token[] xformOpOrder = ["xformOp:translate"]
    def Mesh "Quad"
    {
        point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 1, 2, 3]
        uniform token orientation = "%s"
        texCoord2f[] primvars:st = [(0, 0), (0.5, 0), (0.5, 1), (0, 1)] (
            interpolation = "faceVarying"
        )
        int[] primvars:st:indices = [0, 1, 2, 3]
        normal3f[] normals = [(0, 0, 1)] (
            interpolation = "constant"
        )
    }
}
"""


@needs_usd
@pytest.mark.parametrize("orientation", ["rightHanded", "leftHanded"])
def test_face_varying_st_transforms_and_orientation_are_read(tmp_path, orientation):
    path = tmp_path / "quad.usda"
    path.write_text(USDA_QUAD % orientation)
    mesh, (material,) = textured.read(path)
    mesh = pv.wrap(mesh)
    np.testing.assert_array_equal(mesh.points, [[10, 0, 0], [11, 0, 0], [11, 1, 0], [10, 1, 0]])
    corners = [0, 1, 2, 3] if orientation == "rightHanded" else [3, 2, 1, 0]
    np.testing.assert_array_equal(mesh.faces, [4, *corners])
    np.testing.assert_array_equal(np.asarray(mesh.point_data[TCOORDS]),
                                  [[0, 0], [0.5, 0], [0.5, 1], [0, 1]])
    np.testing.assert_array_equal(np.asarray(mesh.point_data[NORMALS]), [[0, 0, 1]] * 4)
    assert material.name == "default" and material.texture is None


@needs_usd
def test_face_varying_st_splits_a_point_where_its_corners_differ(tmp_path):
    text = (USDA_QUAD % "rightHanded").replace(
        "int[] faceVertexCounts = [4]", "int[] faceVertexCounts = [3, 3]").replace(
        "int[] faceVertexIndices = [0, 1, 2, 3]", "int[] faceVertexIndices = [0, 1, 2, 0, 2, 3]"
    ).replace("int[] primvars:st:indices = [0, 1, 2, 3]",
              "int[] primvars:st:indices = [0, 1, 2, 3, 2, 3]")
    path = tmp_path / "split.usda"
    path.write_text(text)
    mesh = pv.wrap(textured.read(path).mesh)
    assert mesh.n_points == 5  # point 0 has st (0, 0) in one triangle, (0, 1) in the other
    ids = np.asarray(mesh.point_data[ORIGINAL_IDS])
    assert sorted(ids.tolist()) == [0, 0, 1, 2, 3]
    st = np.asarray(mesh.point_data[TCOORDS])
    assert sorted(map(tuple, st[ids == 0].tolist())) == [(0, 0), (0, 1)]


@needs_usd
@pytest.mark.parametrize("change, message", [
    (("int[] faceVertexIndices = [0, 1, 2, 3]", "int[] faceVertexIndices = [0, 1, 2, 9]"),
     r"prim </Moved/Quad>: its faceVertexIndices\[3\] is 9, but it has 4 points"),
    (("int[] faceVertexCounts = [4]", "int[] faceVertexCounts = [5]"),
     "faceVertexCounts add up to 5 corners, but its faceVertexIndices hold 4"),
    (("int[] faceVertexCounts = [4]", "int[] faceVertexCounts = [2]"),
     "face 0 has 2 corners"),
    (("(1, 1, 0), (0, 1, 0)]", "(1, 1, 0), (0, nan, 0)]"),
     "face 0 uses a point, normal, texture coordinate or tangent holding a NaN"),
    (("int[] primvars:st:indices = [0, 1, 2, 3]", "int[] primvars:st:indices = [0, 1, 2]"),
     "its st has 3 values; its faceVarying interpolation needs 4"),
    (("    }\n}\n", '    def GeomSubset "Part"\n    {\n'
      '        uniform token elementType = "face"\n'
      '        uniform token familyName = "materialBind"\n        int[] indices = [0, 3]\n'
      '    }\n    }\n}\n'),  # the mesh's closing brace, a subset before it
     "its subset </Moved/Quad/Part> names face 3, but the mesh has 1"),
])
def test_bad_meshes_are_refused_naming_the_prim(tmp_path, change, message):
    path = tmp_path / "bad.usda"
    text = USDA_QUAD % "rightHanded"
    assert change[0] in text
    path.write_text(text.replace(*change))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # usd-core's own complaint of a short index list
        with pytest.raises(FileFormatError, match=message):
            textured.read(path)


@needs_usd
def test_drop_nonfinite_leaves_out_the_face_and_its_points(tmp_path):
    path = tmp_path / "nan.usda"
    text = (USDA_QUAD % "rightHanded").replace(
        "int[] faceVertexCounts = [4]", "int[] faceVertexCounts = [3, 3]").replace(
        "int[] faceVertexIndices = [0, 1, 2, 3]", "int[] faceVertexIndices = [0, 1, 2, 0, 2, 3]"
    ).replace("int[] primvars:st:indices = [0, 1, 2, 3]",
              "int[] primvars:st:indices = [0, 1, 2, 0, 2, 3]").replace(
        "(1, 1, 0), (0, 1, 0)]", "(1, 1, 0), (0, inf, 0)]")
    path.write_text(text)
    with pytest.warns(UserWarning, match="dropped 1 of 2 faces"):
        mesh = pv.wrap(textured.read(path, drop_nonfinite=True).mesh)
    assert mesh.n_points == 3 and np.isfinite(mesh.points).all()
    np.testing.assert_array_equal(mesh.regular_faces, [[0, 1, 2]])


@needs_usd
def test_a_stage_without_a_mesh_is_refused(tmp_path):
    path = tmp_path / "empty.usda"
    path.write_text('#usda 1.0\ndef Xform "Nothing"\n{\n}\n')
    with pytest.raises(FileFormatError, match="it has no UsdGeom.Mesh prim"):
        pvtexmap.read(path)


@needs_usd
def test_layers_and_images_outside_the_folder_are_not_opened(tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    (outside / "secret.usda").write_text(USDA_QUAD % "rightHanded")
    model = tmp_path / "model"
    model.mkdir()
    composed = model / "composed.usda"
    composed.write_text('#usda 1.0\n(\n    subLayers = [@../elsewhere/secret.usda@]\n)\n')
    with pytest.raises(FileFormatError, match="composes the layer '../elsewhere/secret.usda', "
                                              "which is not a file inside its folder"):
        textured.read(composed)
    assert pv.wrap(textured.read(composed, allow_outside=True).mesh).n_points == 4
    # an image named outside: the material goes without it
    textured.write(outside / "m.usda", geometry(), [Material("tex", texture=image(2, 2, 3))])
    text = (outside / "m.usda").read_text()
    assert "@./m_tex_color.png@" in text
    (model / "m.usda").write_text(text.replace("@./m_tex_color.png@",
                                               "@../elsewhere/m_tex_color.png@"))
    with pytest.warns(OutsideReferenceWarning, match="m_tex_color.png"):
        _, (material,) = textured.read(model / "m.usda")
    assert material.name == "tex" and material.texture is None


@needs_usd
def test_saved_through_the_front_ends(tmp_path):
    mesh = pv.Sphere(theta_resolution=12, phi_resolution=8).texmap.spherical()
    photo = image(8, 16, 3)
    path = mesh.texmap.save(tmp_path / "globe.usdz", texture=photo)[0]
    back, (material,) = pvtexmap.read(path)
    assert np.array_equal(material.texture, photo)
    np.testing.assert_allclose(back.active_texture_coordinates,
                               mesh.active_texture_coordinates, atol=1e-7)
    again = pvtexmap.save((back, [material]), tmp_path / "again.usda")
    assert again[0].read_text().startswith("#usda 1.0")
    from pvtexmap import cli

    cli.main(["--quiet", "convert", str(path), str(tmp_path / "cli.glb")])
    from_cli, (converted,) = pvtexmap.read(tmp_path / "cli.glb")
    assert np.array_equal(converted.texture, photo)
    np.testing.assert_allclose(from_cli.points, back.points, atol=1e-6)


@needs_usd
def test_corrupt_crate_files_raise_file_format_errors(tmp_path):
    """Bytes changed anywhere in a .usdc: the file reads (checked as any other) or raises
    a FileFormatError, never usd-core's own exception or a crash."""
    good = tmp_path / "good.usdc"
    textured.write(good, geometry(), [Material("m")])
    data = good.read_bytes()
    rng = np.random.default_rng(3)
    refused = 0
    for trial in range(30):
        changed = bytearray(data)
        for at in rng.integers(0, len(data), rng.integers(1, 8)):
            changed[at] = rng.integers(0, 256)
        path = tmp_path / f"bad{trial}.usdc"
        path.write_bytes(bytes(changed))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                mesh, _ = textured.read(path)
            except FileFormatError as error:
                assert str(error).startswith(f"cannot read {str(path)!r}: ")
                refused += 1
            else:
                assert np.isfinite(pv.wrap(mesh).points).all()
    assert refused >= 10  # most changes break the crate's compressed sections


@needs_usd
def test_an_unchanged_jpeg_is_packaged_as_the_same_bytes(tmp_path):
    import io
    import zipfile

    from PIL import Image

    from pvtexmap.imagedata import decode_image
    from pvtexmap.texturedtypes import keep_encoding

    out = io.BytesIO()
    Image.fromarray(image(16, 16, 3)).save(out, format="JPEG", quality=90)
    jpeg = out.getvalue()
    pixels = keep_encoding(np.asarray(decode_image(jpeg)), jpeg)  # as a reader leaves it
    path = tmp_path / "photo.usdz"
    textured.write(path, geometry(), [Material("photo", texture=pixels)])
    with zipfile.ZipFile(path) as package:
        names = package.namelist()
        assert names[0].endswith(".usdc")  # the root layer first, as USDZ requires
        (stored,) = [name for name in names if name.endswith(".jpg")]
        assert package.read(stored) == jpeg
    _, (material,) = textured.read(path)
    assert np.array_equal(material.texture, pixels)


@needs_usd
def test_instances_are_read_and_hidden_meshes_and_guides_are_not(tmp_path):
    quad = (USDA_QUAD % "rightHanded").split("def Xform", 1)[1]
    path = tmp_path / "scene.usda"
    path.write_text(textwrap.dedent("""\
        #usda 1.0
        class Xform "Prototype"
        {
            def Xform""") + quad + textwrap.dedent("""\
        }
        def Xform "A" (instanceable = true; references = </Prototype>)
        {
            double3 xformOp:translate = (0, 5, 0)
            uniform token[] xformOpOrder = ["xformOp:translate"]
        }
        def Xform "B" (instanceable = true; references = </Prototype>)
        {
            double3 xformOp:translate = (0, 9, 0)
            uniform token[] xformOpOrder = ["xformOp:translate"]
        }
        def Mesh "Hidden"
        {
            token visibility = "invisible"
            point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
            int[] faceVertexCounts = [3]
            int[] faceVertexIndices = [0, 1, 2]
        }
        def Mesh "Guide"
        {
            uniform token purpose = "guide"
            point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
            int[] faceVertexCounts = [3]
            int[] faceVertexIndices = [0, 1, 2]
        }
        """))
    mesh = pv.wrap(textured.read(path).mesh)
    assert mesh.n_points == 8 and mesh.n_cells == 2
    np.testing.assert_array_equal(sorted(set(mesh.points[:, 1])), [5, 6, 9, 10])
    np.testing.assert_array_equal(mesh.points[:, 0].min(), 10)  # the quad's own transform
