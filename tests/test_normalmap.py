"""Normal maps: decoding, the tangent-to-object transform, analytic and reference checks."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import decode_normal_map, perturb_normals, sample_texture
from pvtexmap.textures import bricks_normal_map, bumps_normal_map, height_to_normal_map


def angles_deg(a, b):
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    cos = (a * b).sum(axis=1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def flat_map(dtype, size=(8, 8)):
    if dtype == np.float32:
        color = (128 / 255, 128 / 255, 1.0)
    else:
        color = (128, 128, 255) if dtype == np.uint8 else (32768, 32768, 65535)
    return np.full(size + (3,), color, dtype=dtype)


def seed_sphere_frame(normals):
    """The seed's analytic frame: T = cross((0, 1, 0), N), B = cross(N, T)."""
    t = np.cross([0.0, 1.0, 0.0], normals)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return t, np.cross(normals, t)


# --------------------------------------------------------------------------
# Decoding
# --------------------------------------------------------------------------


@pytest.mark.parametrize("dtype, full", [(np.uint8, 255), (np.uint16, 65535),
                                         (np.float32, 1.0), (np.float64, 1.0)])
def test_decode_scales_per_dtype(dtype, full):
    texel = np.array([[[0, full, full / 2]]]).astype(dtype)
    got = decode_normal_map(texel)
    assert got.dtype == np.float32 and got.shape == (1, 1, 3)
    np.testing.assert_allclose(got[0, 0], [-1.0, 1.0, 2 * (texel[0, 0, 2] / full) - 1],
                               atol=1e-6)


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
    np.testing.assert_array_equal(decode_normal_map(tmp_path / "bumps.png"),
                                  decode_normal_map(image))
    np.testing.assert_array_equal(decode_normal_map(pv.Texture(image)), decode_normal_map(image))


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
    missing = tmp_path / "missing_normals.png"
    with pytest.raises(ValueError, match="normal map file .*missing_normals.png.* does not"):
        decode_normal_map(missing)


# --------------------------------------------------------------------------
# perturb_normals with analytic frames
# --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sphere():
    return pv.Sphere(theta_resolution=60, phi_resolution=60).texmap.spherical()


def _sphere_frame(sphere):
    normals = sphere.point_normals.astype(np.float64)
    keep = np.abs(normals[:, 1]) < 0.99  # the seed's frame is undefined at the poles
    tangents, bitangents = seed_sphere_frame(normals[keep])
    return normals[keep], tangents, bitangents, sphere.active_texture_coordinates[keep]


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
def test_flat_map_leaves_normals(sphere, dtype):
    normals, tangents, bitangents, uv = _sphere_frame(sphere)
    ts = sample_texture(decode_normal_map(flat_map(dtype)), uv)
    out = perturb_normals(normals, tangents, bitangents, ts)
    assert angles_deg(out, normals).max() < 0.5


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
    errors = angles_deg(out, expected)
    assert angles_deg(expected, [[0, 0, 1]]).max() > 20  # the bumps are real
    assert errors.mean() < 0.5 and errors.max() < 2.0


def test_strength_scales_the_height_field(plane):
    uv = plane.active_texture_coordinates
    ts = sample_texture(decode_normal_map(sine_normal_map(0.04, np.uint16)), uv)
    out = perturb_normals(*_plane_frame(plane), ts, strength=2.0)
    expected = analytic_normals(plane.points[:, 0], plane.points[:, 1], 0.08)
    assert angles_deg(out, expected).mean() < 0.5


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
