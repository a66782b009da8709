"""Normal maps: decoding, the tangent-to-object transform, analytic and reference checks."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from helpers import angle_deg, vtk_messages, vtk_quiet

from pvtexmap import decode_normal_map, perturb_normals, sample_texture
from pvtexmap.imagedata import read_image
from pvtexmap.textures import bricks_normal_map, bumps_normal_map, height_to_normal_map


def flat_map(dtype, size=(8, 8)):
    if dtype == np.float32:
        color = (128 / 255, 128 / 255, 1.0)
    else:
        color = (128, 128, 255) if dtype == np.uint8 else (32768, 32768, 65535)
    return np.full(size + (3,), color, dtype=dtype)


def seed_sphere_frame(normals):
    """The analytic sphere frame (docs/conventions.rst): T = cross((0, 1, 0), N),
    B = cross(N, T)."""
    t = np.cross([0.0, 1.0, 0.0], normals)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return t, np.cross(normals, t)


# --------------------------------------------------------------------------
# Decoding
# --------------------------------------------------------------------------


@pytest.mark.filterwarnings("ignore::pvtexmap.NotANormalMapWarning")  # arbitrary texels
@pytest.mark.parametrize("dtype, full", [(np.uint8, 255), (np.uint16, 65535),
                                         (np.float32, 1.0), (np.float64, 1.0)])
def test_decode_scales_per_dtype(dtype, full):
    texel = np.array([[[0, full, full / 2]]]).astype(dtype)
    got = decode_normal_map(texel)
    assert got.dtype == np.float32 and got.shape == (1, 1, 3)
    np.testing.assert_allclose(got[0, 0], [-1.0, 1.0, 2 * (texel[0, 0, 2] / full) - 1],
                               atol=1e-6)


@pytest.mark.filterwarnings("ignore::pvtexmap.NotANormalMapWarning")  # arbitrary texels
def test_decode_ignores_alpha_and_flips_green_for_directx():
    rng = np.random.default_rng(0)
    rgba = rng.integers(0, 256, (5, 6, 4), dtype=np.uint8)
    gl = decode_normal_map(rgba)
    np.testing.assert_array_equal(gl, decode_normal_map(rgba[:, :, :3]))
    dx = decode_normal_map(rgba, convention="directx")
    np.testing.assert_array_equal(dx[..., [0, 2]], gl[..., [0, 2]])
    np.testing.assert_array_equal(dx[..., 1], -gl[..., 1])


def test_decode_reads_files(tmp_path):
    from PIL import Image

    image = bumps_normal_map(32, 32, bumps=2)
    Image.fromarray(image).save(tmp_path / "bumps.png")
    np.testing.assert_array_equal(decode_normal_map(read_image(tmp_path / "bumps.png")),
                                  decode_normal_map(image))
    np.testing.assert_array_equal(decode_normal_map(read_image(pv.Texture(image))),
                                  decode_normal_map(image))


@pytest.mark.parametrize("image, message", [
    (np.zeros((4, 4), np.uint8), "1 channel"),
    (np.zeros((4, 4, 2), np.uint8), "grayscale with alpha"),
    (np.zeros((0, 0, 3), np.uint8), "empty"),
])
def test_decode_rejects_grayscale_and_empty(image, message):
    with pytest.raises(ValueError, match=message):
        decode_normal_map(image)


def test_decode_errors_name_the_problem(tmp_path):
    with pytest.raises(ValueError, match="height_to_normal_map"):
        decode_normal_map(np.zeros((4, 4), np.uint8))
    with pytest.raises(ValueError, match="unknown convention 'vulkan'; use one of "
                                         "'opengl', 'directx'"):
        decode_normal_map(flat_map(np.uint8), convention="vulkan")
    with pytest.raises(TypeError, match="read_image"):
        decode_normal_map(tmp_path / "normals.png")
    missing = tmp_path / "missing_normals.png"
    with pytest.raises(ValueError, match="normal map file .*missing_normals.png.* does not"):
        pv.Sphere().texmap.spherical().texmap.apply_normal_map(missing)


# --------------------------------------------------------------------------
# perturb_normals with analytic frames
# --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sphere():
    return pv.Sphere(theta_resolution=60, phi_resolution=60).texmap.spherical()


def _sphere_frame(sphere):
    normals = sphere.point_normals.astype(np.float64)
    keep = np.abs(normals[:, 1]) < 0.99  # the analytic frame is undefined at the poles
    tangents, bitangents = seed_sphere_frame(normals[keep])
    return normals[keep], tangents, bitangents, sphere.active_texture_coordinates[keep]


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
def test_flat_map_leaves_normals(sphere, dtype):
    normals, tangents, bitangents, uv = _sphere_frame(sphere)
    ts = sample_texture(decode_normal_map(flat_map(dtype)), uv)
    out = perturb_normals(normals, tangents, bitangents, ts)
    assert angle_deg(out, normals).max() < 0.5


def test_constant_map_follows_the_seed_frame(sphere):
    normals, tangents, bitangents, uv = _sphere_frame(sphere)
    ts = np.array([0.5, -0.3, 0.81])
    ts /= np.linalg.norm(ts)
    out = perturb_normals(normals, tangents, bitangents, np.tile(ts, (len(normals), 1)))
    expected = tangents * ts[0] + bitangents * ts[1] + normals * ts[2]
    np.testing.assert_allclose(out, expected, atol=1e-6)  # N is float32-normalized
    assert np.allclose(np.linalg.norm(out, axis=1), 1.0)


def test_perturb_dtype_and_zero_vectors():
    n = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 1.0]], np.float32)
    t = np.array([[3.0, 0.0, 0.0], [0.0, 0.0, 0.0]], np.float32)  # second frame degenerate
    b = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0]], np.float32)
    ts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])  # first: no normal at all
    out = perturb_normals(n, t, b, ts)
    assert out.dtype == np.float32 and np.isfinite(out).all()
    np.testing.assert_allclose(out, [[0, 0, 1], [0, 0, 1]])  # both fall back to N


def test_strength():
    n = np.array([[0.0, 0.0, 1.0]])
    t = np.array([[1.0, 0.0, 0.0]])
    b = np.array([[0.0, 1.0, 0.0]])
    ts = np.array([[0.3, 0.4, np.sqrt(0.75)]])
    np.testing.assert_allclose(perturb_normals(n, t, b, ts, strength=0.0), n)
    doubled = perturb_normals(n, t, b, ts, strength=2.0)
    np.testing.assert_allclose(doubled, [[0.6, 0.8, np.sqrt(0.75)]] / np.sqrt(1.75))
    inverted = perturb_normals(n, t, b, ts, strength=-1.0)
    np.testing.assert_allclose(inverted, [[-0.3, -0.4, np.sqrt(0.75)]])


@pytest.mark.parametrize("kwargs, error, message", [
    ({"tangents": np.zeros((2, 3))}, ValueError, "tangents has 2 rows but normals has 3"),
    ({"bitangents": np.zeros((3, 2))}, ValueError, r"bitangents must have shape \(N, 3\)"),
    ({"ts_normals": np.full((3, 3), np.nan)}, ValueError, "3 row.* NaN"),
    ({"normals": np.zeros((3, 3), bool)}, TypeError, "numeric"),
    ({"strength": np.nan}, ValueError, "strength must be a finite number"),
    ({"strength": "strong"}, TypeError, "strength must be a number"),
    ({"strength": None}, TypeError, "strength must be a number"),
])
def test_perturb_bad_input(kwargs, error, message):
    args = dict(normals=np.tile([0.0, 0.0, 1.0], (3, 1)), tangents=np.tile([1.0, 0, 0], (3, 1)),
                bitangents=np.tile([0.0, 1, 0], (3, 1)), ts_normals=np.tile([0.0, 0, 1], (3, 1)))
    args.update(kwargs)
    strength = args.pop("strength", 1.0)
    with pytest.raises(error, match=message):
        perturb_normals(**args, strength=strength)


# --------------------------------------------------------------------------
# A height field over a plane, against its analytic normals
# --------------------------------------------------------------------------

LX, LY = 2.0, 1.0
KX, KY = 2 * np.pi * 2 / LX, 2 * np.pi * 1 / LY  # whole periods: the map tiles


def height(x, y, amplitude):
    return amplitude * np.sin(KX * x) * np.sin(KY * y)


def analytic_normals(x, y, amplitude):
    hx = amplitude * KX * np.cos(KX * x) * np.sin(KY * y)
    hy = amplitude * KY * np.sin(KX * x) * np.cos(KY * y)
    return np.column_stack([-hx, -hy, np.ones_like(hx)])


def sine_normal_map(amplitude, dtype=np.uint8, convention="opengl", size=(256, 512)):
    rows, cols = size
    u = (np.arange(cols) + 0.5) / cols
    v = 1.0 - (np.arange(rows) + 0.5) / rows  # row 0 is the top, v = 1
    h = height(u[None, :] * LX, v[:, None] * LY, amplitude)
    return height_to_normal_map(h, extent=(LX, LY), convention=convention, dtype=dtype)


@pytest.fixture(scope="module")
def plane():
    """A dense plane z = 0 over [0, LX] x [0, LY], planar-mapped: u = x / LX, v = y / LY."""
    mesh = pv.Plane(center=(LX / 2, LY / 2, 0), i_size=LX, j_size=LY,
                    i_resolution=160, j_resolution=80)
    return mesh.texmap.planar()


def _plane_frame(plane):
    n = plane.n_points
    return (np.tile([0.0, 0.0, 1.0], (n, 1)), np.tile([1.0, 0.0, 0.0], (n, 1)),
            np.tile([0.0, 1.0, 0.0], (n, 1)))


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
@pytest.mark.parametrize("method", ["bilinear", "bicubic"])
def test_height_field_reproduces_analytic_normals(plane, dtype, method):
    amplitude = 0.08
    uv = plane.active_texture_coordinates
    np.testing.assert_allclose(uv, plane.points[:, :2] / [LX, LY], atol=1e-6)
    ts = sample_texture(decode_normal_map(sine_normal_map(amplitude, dtype)), uv, method=method)
    out = perturb_normals(*_plane_frame(plane), ts)
    expected = analytic_normals(plane.points[:, 0], plane.points[:, 1], amplitude)
    errors = angle_deg(out, expected)
    assert angle_deg(expected, [[0, 0, 1]]).max() > 20  # the bumps are real
    assert errors.mean() < 0.5 and errors.max() < 2.0


def test_strength_scales_the_height_field(plane):
    uv = plane.active_texture_coordinates
    ts = sample_texture(decode_normal_map(sine_normal_map(0.04, np.uint16)), uv)
    out = perturb_normals(*_plane_frame(plane), ts, strength=2.0)
    expected = analytic_normals(plane.points[:, 0], plane.points[:, 1], 0.08)
    assert angle_deg(out, expected).mean() < 0.5


def test_directx_is_opengl_with_green_inverted(plane):
    uv = plane.active_texture_coordinates
    gl_map = sine_normal_map(0.04)
    inverted = gl_map.copy()
    inverted[..., 1] = 255 - inverted[..., 1]
    frame = _plane_frame(plane)
    as_directx = perturb_normals(
        *frame, sample_texture(decode_normal_map(gl_map, convention="directx"), uv))
    inverted_gl = perturb_normals(*frame, sample_texture(decode_normal_map(inverted), uv))
    np.testing.assert_allclose(as_directx, inverted_gl, atol=1e-6)
    # and a map made for DirectX reads back as the OpenGL one
    dx_map = sine_normal_map(0.04, convention="directx")
    np.testing.assert_array_equal(dx_map[..., 1], 255 - gl_map[..., 1])


# --------------------------------------------------------------------------
# Procedural maps
# --------------------------------------------------------------------------


def test_height_to_normal_map_flat_and_dtypes():
    flat = np.zeros((4, 5))
    assert height_to_normal_map(flat)[0, 0].tolist() == [128, 128, 255]
    assert height_to_normal_map(flat, dtype=np.uint16)[0, 0].tolist() == [32768, 32768, 65535]
    np.testing.assert_allclose(height_to_normal_map(flat, dtype=np.float32)[0, 0], [0.5, 0.5, 1])
    with pytest.raises(ValueError, match=r"\(H, W\)"):
        height_to_normal_map(np.zeros(5))
    with pytest.raises(TypeError, match="uint8, uint16 or float32"):
        height_to_normal_map(flat, dtype=np.int32)


def test_height_to_normal_map_slope_directions():
    rows, cols = 16, 16
    v = 1.0 - (np.arange(rows) + 0.5) / rows
    rising_v = np.tile(v[:, None], (1, cols))  # h = v: up the image
    n = decode_normal_map(height_to_normal_map(rising_v, wrap="clamp"))[8, 8]
    np.testing.assert_allclose(n / np.linalg.norm(n), [0, -1, 1] / np.sqrt(2), atol=0.01)


@pytest.mark.parametrize("make", [bumps_normal_map, bricks_normal_map])
def test_procedural_maps_tile_and_decode_to_unit_vectors(make):
    image = make(128, 64)
    assert image.shape == (64, 128, 3) and image.dtype == np.uint8
    vectors = decode_normal_map(image)
    lengths = np.linalg.norm(vectors, axis=-1)
    assert np.abs(lengths - 1).max() < 0.02 and vectors[..., 2].min() > 0
    assert (image != (128, 128, 255)).any(axis=-1).mean() > 0.05  # not flat


def test_sample_normal_map_equals_sampling_the_decoded_map():
    from pvtexmap.normalmap import sample_normal_map

    image = bricks_normal_map(64, 32, rows=4, columns=2)
    uv = np.random.default_rng(9).uniform(-1, 2, (500, 2))
    for method in ("nearest", "bilinear", "bicubic"):
        for convention in ("opengl", "directx"):
            np.testing.assert_allclose(
                sample_normal_map(image, uv, convention=convention, method=method),
                sample_texture(decode_normal_map(image, convention=convention), uv,
                               method=method),
                atol=1e-6)


# --------------------------------------------------------------------------
# mesh.texmap.apply_normal_map, the filter and the command line
# --------------------------------------------------------------------------


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_accessor_flat_map_moves_no_normal(sphere, dtype):
    out = sphere.texmap.apply_normal_map(flat_map(dtype))
    assert out.point_data.active_normals_name == "Normals"
    assert out["Normals"].dtype == np.float32
    np.testing.assert_array_equal(out["Geometric Normals"][: sphere.n_points],
                                  sphere.point_normals)
    assert angle_deg(out["Normals"], out["Geometric Normals"]).max() < 0.5
    assert out.GetPointData().GetTangents().GetName() == "Tangents"  # computed on the way


def test_accessor_constant_map_lands_in_the_seed_frame():
    sphere = pv.Sphere(theta_resolution=120, phi_resolution=120).texmap.spherical()
    ts = np.array([0.5, -0.3, 0.81])
    ts /= np.linalg.norm(ts)
    image = np.full((4, 4, 3), np.rint((ts + 1) / 2 * 65535), dtype=np.uint16)
    out = sphere.texmap.apply_normal_map(image)
    normals = out["Geometric Normals"].astype(np.float64)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    keep = np.abs(normals[:, 1]) < 0.95  # away from the poles, where the analytic frame fails
    t, b = seed_sphere_frame(normals[keep])
    decoded = decode_normal_map(image)[0, 0].astype(np.float64)
    expected = t * decoded[0] + b * decoded[1] + normals[keep] * decoded[2]
    errors = angle_deg(out["Normals"][keep], expected)
    assert keep.sum() > 0.9 * len(keep)
    assert errors.mean() < 0.1 and np.percentile(errors, 99) < 0.5
    # points on the u seam see the triangles of one side only, whose chords turn by
    # half a column (1.5 degrees here), as MikkTSpace's would
    assert errors.max() < 360 / 120 / 2 + 0.5
    assert angle_deg(out["Normals"], out["Geometric Normals"]).min() > 30


def test_accessor_analytic_plane_with_computed_tangents(plane):
    amplitude = 0.08
    out = plane.texmap.apply_normal_map(sine_normal_map(amplitude))
    np.testing.assert_allclose(out["Tangents"], np.tile([1, 0, 0], (out.n_points, 1)),
                               atol=1e-5)
    ids = out.point_data.get("vtkOriginalPointIds", np.arange(out.n_points))
    points = plane.points[ids]
    errors = angle_deg(out["Normals"], analytic_normals(points[:, 0], points[:, 1], amplitude))
    assert errors.mean() < 0.5


def test_accessor_directx_is_opengl_with_green_inverted(plane):
    image = sine_normal_map(0.08)
    inverted = image.copy()
    inverted[..., 1] = 255 - inverted[..., 1]
    as_directx = plane.texmap.apply_normal_map(image, convention="directx")
    np.testing.assert_allclose(as_directx["Normals"],
                               plane.texmap.apply_normal_map(inverted)["Normals"], atol=1e-6)


def test_accessor_uses_existing_frames_and_keeps_the_input():
    mesh = pv.Plane(i_resolution=4, j_resolution=4).texmap.planar()
    n = mesh.n_points
    # a deliberately swapped frame: the map's x must follow the stored "Tangents"
    mesh.point_data.set_array(np.tile([0.0, 1.0, 0.0], (n, 1)).astype(np.float32), "Tangents")
    mesh.GetPointData().SetActiveTangents("Tangents")
    mesh.point_data.set_array(np.tile([-1.0, 0.0, 0.0], (n, 1)).astype(np.float32),
                              "Bitangents")
    before = mesh.copy(deep=True)
    tilted = np.full((2, 2, 3), (218, 128, 218), np.uint8)  # (1, 0, 1) / sqrt(2): towards T
    out = mesh.texmap.apply_normal_map(tilted, method="nearest")
    assert out.n_points == n
    np.testing.assert_allclose(out["Normals"], np.tile([0, 0.7071, 0.7071], (n, 1)), atol=0.01)
    assert mesh == before and "Geometric Normals" not in mesh.point_data
    np.testing.assert_array_equal(out["Tangents"], mesh["Tangents"])


def test_accessor_mapping_twice_replaces(sphere):
    image = bumps_normal_map(128, 64, bumps=4)
    once = sphere.texmap.apply_normal_map(image)
    twice = once.texmap.apply_normal_map(image)
    np.testing.assert_allclose(twice["Normals"], once["Normals"], atol=1e-6)
    np.testing.assert_array_equal(twice["Geometric Normals"], once["Geometric Normals"])
    np.testing.assert_allclose(  # renormalized in float64: equal up to rounding
        once.texmap.apply_normal_map(image, strength=0.0)["Normals"],
        once["Geometric Normals"], atol=1e-7)


def test_accessor_mesh_without_normals_gets_smooth_ones():
    mesh = pv.Plane(i_resolution=3, j_resolution=3).texmap.planar()
    mesh.point_data.remove("Normals")
    out = mesh.texmap.apply_normal_map(flat_map(np.uint8))
    np.testing.assert_allclose(out["Geometric Normals"], np.tile([0, 0, 1], (out.n_points, 1)),
                               atol=1e-6)


def test_accessor_errors(sphere, tmp_path):
    image = flat_map(np.uint8)
    with pytest.raises(ValueError, match="no texture coordinates; call mesh.texmap.spherical"):
        pv.Sphere().texmap.apply_normal_map(image)
    with pytest.raises(ValueError, match="grayscale"):
        sphere.texmap.apply_normal_map(np.zeros((4, 4), np.uint8))
    with pytest.raises(ValueError, match="empty"):
        sphere.texmap.apply_normal_map(np.zeros((0, 4, 3), np.uint8))
    missing = tmp_path / "no_such_map.png"
    with pytest.raises(ValueError, match="does not exist") as info:
        sphere.texmap.apply_normal_map(missing)
    assert str(missing) in str(info.value)
    for option in ("convention", "method", "wrap"):
        with pytest.raises(ValueError, match=f"unknown {option} 'x'; use one of"):
            sphere.texmap.apply_normal_map(image, **{option: "x"})
    broken = sphere.copy()
    broken.active_texture_coordinates[5] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        broken.texmap.apply_normal_map(image)
    with pytest.raises(TypeError, match="PolyData"):
        pv.ImageData(dimensions=(3, 3, 3)).texmap.apply_normal_map(image)


def test_apply_normal_map_filter_matches_accessor(sphere, tmp_path):
    from PIL import Image

    from pvtexmap.filters import ApplyNormalMap

    image = bumps_normal_map(128, 64, bumps=4)
    Image.fromarray(image).save(tmp_path / "bumps.png")
    alg = ApplyNormalMap()
    alg.SetInputData(sphere)
    alg.SetTexture(str(tmp_path / "bumps.png"))
    alg.SetStrength(1.5)
    alg.SetConvention("directx")
    alg.Update()
    got = pv.wrap(alg.GetOutput())
    expected = sphere.texmap.apply_normal_map(image, strength=1.5, convention="directx")
    np.testing.assert_allclose(got["Normals"], expected["Normals"], atol=1e-6)
    assert got.point_data.active_normals_name == "Normals"
    alg.SetTexture(np.zeros((4, 4), np.uint8))  # grayscale: an error event, empty output
    errors = vtk_messages(alg)
    with vtk_quiet():
        alg.Update()
    assert errors and alg.GetOutput().GetNumberOfPoints() == 0


def test_cli_normalmap(tmp_path, capsys):
    from PIL import Image

    from pvtexmap import cli

    mesh = pv.Sphere(theta_resolution=24, phi_resolution=24).texmap.spherical()
    mesh.save(tmp_path / "in.vtp")
    image = bumps_normal_map(128, 64, bumps=4)
    Image.fromarray(image).save(tmp_path / "map.png")
    cli.main(["apply-normal-map", str(tmp_path / "in.vtp"), str(tmp_path / "map.png"),
              str(tmp_path / "out.vtp"), "--strength", "2", "--method", "bicubic"])
    assert "wrote" in capsys.readouterr().out
    out = pv.read(tmp_path / "out.vtp")
    expected = mesh.texmap.apply_normal_map(image, strength=2, method="bicubic")
    np.testing.assert_allclose(out["Normals"], expected["Normals"], atol=1e-6)
    assert "Geometric Normals" in out.point_data
    with pytest.raises(SystemExit) as info:
        cli.main(["apply-normal-map", str(tmp_path / "in.vtp"), str(tmp_path / "nope.png"),
                  str(tmp_path / "out2.vtp")])
    assert info.value.code == 2
    assert "nope.png" in capsys.readouterr().err


# --------------------------------------------------------------------------
# Reference data: Khronos' NormalTangentMirrorTest
# --------------------------------------------------------------------------


def _mirror_test_meshes(mirror_test):
    points, faces, normals, uv, gltf_tangents = mirror_test
    mesh = pv.PolyData.from_regular_faces(points, faces)
    mesh.point_data.set_array(normals, "Normals")
    mesh.point_data.active_normals_name = "Normals"
    mesh.point_data.set_array(uv.astype(np.float32), "TEXCOORD_0")
    mesh.point_data.active_texture_coordinates_name = "TEXCOORD_0"
    stored = mesh.copy()
    tangents, w = gltf_tangents[:, :3], gltf_tangents[:, 3:]
    stored.point_data.set_array(tangents, "Tangents")
    stored.GetPointData().SetActiveTangents("Tangents")
    stored.point_data.set_array((w * np.cross(normals, tangents)).astype(np.float32),
                                "Bitangents")
    return mesh, stored


def _agreement(ours, theirs):
    ids = ours.point_data.get("vtkOriginalPointIds", np.arange(ours.n_points))
    return angle_deg(ours["Normals"], theirs["Normals"][ids])


def test_mirror_test_map_with_our_tangents_matches_gltf_tangents(refdata, mirror_test):
    mesh, stored = _mirror_test_meshes(mirror_test)
    image = refdata / "NormalTangentMirrorTest" / "NormalTangentTest_Normal.png"
    theirs = stored.texmap.apply_normal_map(image)
    ours = mesh.texmap.apply_normal_map(image)  # tangents computed by pvtexmap
    assert "Tangents" not in mesh.point_data
    assert angle_deg(theirs["Normals"], theirs["Geometric Normals"]).max() > 0.5
    assert np.mean(_agreement(ours, theirs) < 0.5) >= 0.999


@pytest.mark.filterwarnings("ignore::pvtexmap.NotANormalMapWarning")  # arbitrary texels
def test_mirror_test_tilted_map_with_our_tangents_matches_gltf_tangents(mirror_test):
    # the model's own map is nearly flat at the vertices; a strongly tilted constant
    # map makes every frame, mirrored ones included, show in the normals
    mesh, stored = _mirror_test_meshes(mirror_test)
    image = np.full((4, 4, 3), (200, 90, 190), np.uint8)
    theirs = stored.texmap.apply_normal_map(image)
    ours = mesh.texmap.apply_normal_map(image)
    assert angle_deg(theirs["Normals"], theirs["Geometric Normals"]).min() > 45
    assert np.mean(_agreement(ours, theirs) < 0.5) >= 0.999
