"""Texture sampling: the kernel against a slow reference, image inputs, front ends."""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
import pyvista as pv
from helpers import png, png_chunk, png_ihdr, vtk_messages, vtk_quiet
from PIL import Image
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkRenderingCore import vtkTexture

from pvtexmap import sample_texture
from pvtexmap.filters import SampleTexture
from pvtexmap.imagedata import read_image
from pvtexmap.names import METHODS, WRAPS
from pvtexmap.sampling import full_scale, to_image_dtype


# --------------------------------------------------------------------------
# An independent reference: one sample at a time, as a sum over nearby texels
# of the filter kernel evaluated at the distance to each texel centre.
# --------------------------------------------------------------------------


def _kernel(method, d):
    d = abs(d)
    if method == "bilinear":  # the tent
        return max(0.0, 1.0 - d)
    a = -0.5  # Keys' cubic convolution kernel, Catmull-Rom
    if d <= 1.0:
        return (a + 2.0) * d ** 3 - (a + 3.0) * d ** 2 + 1.0
    if d < 2.0:
        return a * d ** 3 - 5.0 * a * d ** 2 + 8.0 * a * d - 4.0 * a
    return 0.0


def _fold(i, n, wrap):
    if wrap == "repeat":
        return i - n * (i // n)
    if wrap == "clamp":
        return sorted((0, i, n - 1))[1]
    m = i - 2 * n * (i // (2 * n))  # mirror: ... | 0 1 .. n-1 | n-1 .. 1 0 | 0 1 ..
    return min(m, 2 * n - 1 - m)


def reference_sample(image, u, v, method, wrap):
    rows, cols, _ = image.shape
    if method == "nearest":
        return image[_fold(math.floor((1.0 - v) * rows), rows, wrap),
                     _fold(math.floor(u * cols), cols, wrap)].astype(np.float64)
    x = u * cols - 0.5  # texel (r, c) is centred on x = c, y = r
    y = (1.0 - v) * rows - 0.5
    total = np.zeros(image.shape[2])
    for r in range(math.floor(y) - 2, math.floor(y) + 4):
        wy = _kernel(method, y - r)
        for c in range(math.floor(x) - 2, math.floor(x) + 4):
            weight = wy * _kernel(method, x - c)
            if weight:
                total += weight * image[_fold(r, rows, wrap), _fold(c, cols, wrap)]
    return total


def _images():
    rng = np.random.default_rng(7)
    return {
        "uint8 rgb 5x7": rng.integers(0, 256, (5, 7, 3), dtype=np.uint8),
        "uint16 gray 4x6": rng.integers(0, 65536, (4, 6, 1), dtype=np.uint16),
        "float64 rgba 3x9": rng.random((3, 9, 4)),
    }


def _test_uv(image, n=600):
    rows, cols, _ = image.shape
    rng = np.random.default_rng(11)
    special = [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 2.0], [2.0, -1.0],
               [0.5, 0.5], [1 / cols, 1 / rows], [-0.5 / cols, 1 + 0.5 / rows],
               [3 / cols, 2 / rows], [-2.5 / cols, -1.5 / rows]]
    return np.vstack([special, rng.uniform(-1.0, 2.0, size=(n, 2))])


@pytest.mark.parametrize("wrap", WRAPS)
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", list(_images()))
def test_matches_reference(kind, method, wrap):
    image = _images()[kind]
    uv = _test_uv(image)
    ours = sample_texture(image, uv, method=method, wrap=wrap)
    expected = np.array([reference_sample(image, u, v, method, wrap) for u, v in uv])
    assert ours.shape == expected.shape and ours.dtype == np.float64
    if method == "nearest":
        np.testing.assert_array_equal(ours, expected)
    else:
        assert np.abs(ours - expected).max() <= 1e-6 * full_scale(image.dtype)


@pytest.mark.parametrize("wrap", WRAPS)
@pytest.mark.parametrize("method", METHODS)
def test_texel_centres_give_texels(method, wrap):
    image = _images()["uint8 rgb 5x7"]
    r, c = np.meshgrid(np.arange(5), np.arange(7), indexing="ij")
    uv = np.column_stack([(c.ravel() + 0.5) / 7, 1.0 - (r.ravel() + 0.5) / 5])
    out = sample_texture(image, uv, method=method, wrap=wrap)
    np.testing.assert_allclose(out, image.reshape(-1, 3), atol=1e-9)


def test_orientation_row_zero_is_top():
    image = np.zeros((2, 2, 3), np.uint8)
    image[0, 0] = (255, 0, 0)  # top left: u ~ 0, v ~ 1
    out = sample_texture(image, [[0.1, 0.9], [0.1, 0.1]], method="nearest")
    assert out.tolist() == [[255.0, 0.0, 0.0], [0.0, 0.0, 0.0]]


def test_wraps_differ_as_specified():
    image = np.arange(4, dtype=np.uint8).reshape(1, 4, 1) * 10  # texels 0 10 20 30
    u = np.array([-0.125, 1.125, 1.375])  # texel -1, 4, 5
    uv = np.column_stack([u, np.full(3, 0.5)])
    got = {w: sample_texture(image, uv, method="nearest", wrap=w)[:, 0].tolist() for w in WRAPS}
    assert got == {"repeat": [30, 0, 10], "clamp": [0, 30, 30], "mirror": [0, 30, 20]}


def test_bicubic_overshoots_unclamped():
    image = np.zeros((1, 8, 1), np.uint8)
    image[:, 4:] = 255
    u = np.linspace(0.0, 1.0, 401)
    out = sample_texture(image, np.column_stack([u, np.full_like(u, 0.5)]),
                         method="bicubic", wrap="clamp")
    assert out.max() > 255.0 + 5 and out.min() < -5
    clamped = to_image_dtype(out, np.uint8)
    assert clamped.dtype == np.uint8 and clamped.max() == 255 and clamped.min() == 0


def test_float32_uv_and_lists():
    image = _images()["uint8 rgb 5x7"]
    uv = _test_uv(image, 50)
    expected = sample_texture(image, uv.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(sample_texture(image, uv.astype(np.float32)), expected)
    floats = image / 255.0
    np.testing.assert_array_equal(sample_texture(floats.tolist(), uv[:3].tolist()),
                                  sample_texture(floats, uv[:3]))
    with pytest.raises(TypeError, match="got int64"):  # 0..255 or 0..65535? say it
        sample_texture(image.tolist(), uv[:3])


def test_empty_uv_gives_empty_result():
    assert sample_texture(np.zeros((2, 2, 3), np.uint8), np.zeros((0, 2))).shape == (0, 3)


# --------------------------------------------------------------------------
# Image inputs
# --------------------------------------------------------------------------


def _write_png16(path, pixels):
    """A 16-bit RGB PNG written by hand (PIL cannot), row 0 at the top."""
    rows, cols, _ = pixels.shape
    raw = b"".join(b"\x00" + pixels[r].astype(">u2").tobytes() for r in range(rows))
    path.write_bytes(png(png_ihdr(cols, rows, 16, 2), png_chunk(b"IDAT", zlib.compress(raw)),
                         png_chunk(b"IEND", b"")))


def _image_data(pixels):
    """A vtkImageData as VTK stores images: row 0 at the bottom."""
    rows, cols, channels = pixels.shape
    data = vtkImageData()
    data.SetDimensions(cols, rows, 1)
    scalars = numpy_to_vtk(np.ascontiguousarray(pixels[::-1].reshape(-1, channels)), deep=True)
    data.GetPointData().SetScalars(scalars)
    return data


@pytest.fixture
def rgb():
    return np.random.default_rng(3).integers(0, 256, (6, 10, 3), dtype=np.uint8)


def test_read_png_8bit(tmp_path, rgb):
    Image.fromarray(rgb).save(tmp_path / "a.png")
    got = read_image(tmp_path / "a.png")
    assert got.dtype == np.uint8
    np.testing.assert_array_equal(got, rgb)
    np.testing.assert_array_equal(read_image(str(tmp_path / "a.png")), rgb)


def test_read_png_16bit(tmp_path):
    pixels = np.random.default_rng(4).integers(0, 65536, (5, 9, 3), dtype=np.uint16)
    _write_png16(tmp_path / "a16.png", pixels)
    got = read_image(tmp_path / "a16.png")
    assert got.dtype == np.uint16
    np.testing.assert_array_equal(got, pixels)


def test_read_png_rgba_and_gray(tmp_path, rgb):
    rgba = np.dstack([rgb, np.full(rgb.shape[:2], 77, np.uint8)])
    Image.fromarray(rgba).save(tmp_path / "rgba.png")
    Image.fromarray(rgb[:, :, 0]).save(tmp_path / "gray.png")
    np.testing.assert_array_equal(read_image(tmp_path / "rgba.png"), rgba)
    np.testing.assert_array_equal(read_image(tmp_path / "gray.png"), rgb[:, :, :1])


def test_read_jpeg(tmp_path):
    # smooth colours survive JPEG; the top and bottom halves must not swap
    pixels = np.zeros((32, 48, 3), np.uint8)
    pixels[:16] = (200, 40, 40)
    pixels[16:] = (40, 40, 200)
    Image.fromarray(pixels).save(tmp_path / "a.jpg", quality=95)
    got = read_image(tmp_path / "a.jpg")
    assert got.shape == pixels.shape and got.dtype == np.uint8
    assert np.abs(got.astype(int) - pixels).mean() < 3


def test_pyvista_texture_and_image_data(rgb):
    np.testing.assert_array_equal(read_image(pv.Texture(rgb)), rgb)
    np.testing.assert_array_equal(read_image(_image_data(rgb)), rgb)
    texture = vtkTexture()
    texture.SetInputData(_image_data(rgb))
    np.testing.assert_array_equal(read_image(texture), rgb)


def test_every_input_kind_samples_alike(tmp_path, rgb):
    Image.fromarray(rgb).save(tmp_path / "a.png")
    uv = np.random.default_rng(5).uniform(-1, 2, (200, 2))
    expected = sample_texture(rgb, uv)
    for image in (tmp_path / "a.png", str(tmp_path / "a.png"), pv.Texture(rgb),
                  _image_data(rgb), rgb):
        np.testing.assert_array_equal(sample_texture(read_image(image), uv), expected)
    assert read_image(rgb) is rgb  # arrays pass the boundary as they are


def test_core_takes_arrays_and_points_to_the_reader(tmp_path, rgb):
    Image.fromarray(rgb).save(tmp_path / "a.png")
    for image in (tmp_path / "a.png", str(tmp_path / "a.png")):
        with pytest.raises(TypeError, match=r"read it first with pvtexmap.imagedata.read_image"):
            sample_texture(image, [[0.5, 0.5]])
    with pytest.raises(TypeError, match="read_image turns files, pyvista.Texture"):
        sample_texture(pv.Texture(rgb), [[0.5, 0.5]])


def test_grayscale_2d_array():
    gray = np.arange(12, dtype=np.uint8).reshape(3, 4)
    out = sample_texture(gray, [[0.1, 0.9]], method="nearest")
    assert out.shape == (1, 1) and out.tolist() == [[0.0]]


def test_float16_samples_as_float32():
    image = np.random.default_rng(9).random((3, 5, 3)).astype(np.float16)
    uv = np.random.default_rng(10).random((50, 2))
    np.testing.assert_array_equal(sample_texture(image, uv),
                                  sample_texture(image.astype(np.float32), uv))


# --------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------


def test_nan_uv_raises():
    image = np.zeros((4, 4, 3), np.uint8)
    with pytest.raises(ValueError, match=r"2 row\(s\) with NaN"):
        sample_texture(image, [[0.1, np.nan], [0.2, 0.3], [np.inf, 0.5]])


@pytest.mark.parametrize("option, value, valid",
                         [("method", "quadratic", "'nearest', 'bilinear', 'bicubic'"),
                          ("wrap", "wrap_around", "'repeat', 'clamp', 'mirror'")])
def test_unknown_method_or_wrap_lists_valid(option, value, valid):
    with pytest.raises(ValueError, match=f"unknown {option} '{value}'; use one of {valid}"):
        sample_texture(np.zeros((2, 2), np.uint8), [[0.5, 0.5]], **{option: value})


def test_missing_file_names_the_path(tmp_path):
    path = tmp_path / "nowhere" / "map.png"
    with pytest.raises(ValueError, match="does not exist") as info:
        read_image(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("content, message", [
    (b"\x89PNG\r\n\x1a\n broken", "truncated"),
    (b"plain text, not a picture", "not an image format"),
])
def test_unreadable_file(tmp_path, content, message):
    path = tmp_path / "bad.png"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=message) as info:
        read_image(path)
    assert str(path) in str(info.value)


def test_truncated_and_corrupt_png(tmp_path, rgb):
    Image.fromarray(rgb).save(tmp_path / "good.png")
    data = (tmp_path / "good.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: len(data) // 2])
    corrupt = bytearray(data)
    corrupt[40] ^= 0xFF
    (tmp_path / "flip.png").write_bytes(bytes(corrupt))
    with pytest.raises(ValueError, match="truncated"):
        read_image(tmp_path / "cut.png")
    with pytest.raises(ValueError, match="corrupt"):
        read_image(tmp_path / "flip.png")


@pytest.mark.parametrize("image, error, message", [
    (np.zeros((0, 4, 3), np.uint8), ValueError, "empty"),
    (np.zeros((4, 4, 5), np.uint8), ValueError, "1 to 4 channels"),
    (np.zeros(4, np.uint8), ValueError, "shape"),
    (np.zeros((4, 4, 3), np.int64), TypeError, "uint8, uint16 or float"),
    (np.full((2, 2), np.nan), ValueError, "NaN"),
    (None, TypeError, "numpy array"),
])
def test_bad_images(image, error, message):
    with pytest.raises(error, match=message):
        sample_texture(image, [[0.5, 0.5]])


@pytest.mark.parametrize("image, error, message", [
    (None, TypeError, "image file path"),
    (vtkImageData(), ValueError, "empty"),
    (vtkTexture(), ValueError, "no input image"),
])
def test_bad_images_at_the_boundary(image, error, message):
    with pytest.raises(error, match=message):
        read_image(image)


def test_three_dimensional_image_data():
    data = vtkImageData()
    data.SetDimensions(2, 2, 2)
    data.GetPointData().SetScalars(numpy_to_vtk(np.zeros(8, np.uint8)))
    with pytest.raises(ValueError, match="3-D"):
        read_image(data)


def test_bad_uv_shape():
    with pytest.raises(ValueError, match=r"shape \(N, 1\), \(N, 2\) or \(N, 3\).*got shape "
                                         r"\(1, 4\)"):
        sample_texture(np.zeros((2, 2), np.uint8), [[0.5, 0.5, 0.5, 0.5]])
    with pytest.raises(ValueError, match=r"is a 2-D image, but the texture coordinates are "
                                         r"1-component"):
        sample_texture(np.zeros((2, 2, 3), np.uint8), [0.5, 0.5])


# --------------------------------------------------------------------------
# Front ends: accessor and filter
# --------------------------------------------------------------------------


@pytest.fixture
def plane():
    return pv.Plane(i_resolution=9, j_resolution=7).texmap.planar()


def test_accessor_sample_stores_clamped_colours(plane, rgb):
    before = plane.copy(deep=True)
    out = plane.texmap.sample(rgb, method="bicubic")
    colors = out["Texture Colors"]
    assert colors.dtype == np.uint8 and colors.shape == (plane.n_points, 3)
    assert out.point_data.active_scalars_name == "Texture Colors"
    raw = sample_texture(rgb, plane.active_texture_coordinates, method="bicubic")
    np.testing.assert_array_equal(colors, np.clip(np.rint(raw), 0, 255).astype(np.uint8))
    assert plane == before  # the input is untouched
    assert "Texture Colors" not in plane.point_data


def test_accessor_sample_dtypes_and_name(plane):
    gray16 = np.random.default_rng(1).integers(0, 65536, (8, 8), dtype=np.uint16)
    out = plane.texmap.sample(gray16, name="Height", method="nearest")
    assert out["Height"].dtype == np.uint16 and out["Height"].shape == (plane.n_points,)
    floats = np.random.default_rng(2).random((8, 8, 3)) * 1.2  # some above 1
    got = plane.texmap.sample(floats, method="nearest")["Texture Colors"]
    assert got.dtype == np.float64 and got.max() <= 1.0


def test_accessor_sample_renders(plane, rgb):
    out = plane.texmap.sample(rgb)
    plotter = pv.Plotter(window_size=(64, 64))
    plotter.add_mesh(out, rgb=True)
    assert plotter.screenshot().shape == (64, 64, 3)
    plotter.close()


def test_accessor_sample_errors(rgb):
    with pytest.raises(ValueError, match="no texture coordinates; call mesh.texmap.spherical"):
        pv.Sphere().texmap.sample(rgb)
    mesh = pv.Plane().texmap.planar()
    mesh.active_texture_coordinates[3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        mesh.texmap.sample(rgb)
    with pytest.raises(ValueError, match="name must be a non-empty string"):
        mesh.texmap.sample(rgb, name="")
    with pytest.raises(TypeError, match="name must be a string, got int"):
        mesh.texmap.sample(rgb, name=3)


def test_sample_filter_matches_accessor(plane, rgb):
    alg = SampleTexture()
    alg.SetInputData(plane)
    alg.SetTexture(rgb)
    alg.SetWrap("mirror")
    assert alg.GetTexture() is rgb and alg.GetWrap() == "mirror"
    alg.Update()
    expected = plane.texmap.sample(rgb, wrap="mirror")["Texture Colors"]
    np.testing.assert_array_equal(pv.wrap(alg.GetOutput())["Texture Colors"], expected)
    mtime = alg.GetMTime()
    alg.SetTexture(rgb)  # the same image: nothing changes
    assert alg.GetMTime() == mtime
    alg.SetTexture(rgb.copy())
    assert alg.GetMTime() > mtime


def test_sample_filter_reports_errors(plane):
    alg = SampleTexture()
    alg.SetInputData(plane)
    messages = vtk_messages(alg)
    with vtk_quiet():
        alg.Update()
    assert messages
    assert alg.GetOutput().GetNumberOfPoints() == 0


@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
@pytest.mark.parametrize("method", ["nearest", "bilinear", "bicubic"])
def test_far_texture_coordinates_stay_in_range(method, wrap):
    image = np.arange(48, dtype=np.uint8).reshape(4, 4, 3)
    out = sample_texture(image, np.array([[1e19, 0.3], [-3e300, 1e200]]), method=method,
                         wrap=wrap)
    assert np.isfinite(out).all()
    assert out.min() >= -0.2 * 47 and out.max() <= 1.2 * 47  # bicubic may overshoot a little
