"""1-D and 3-D textures: the sampler against a slow reference, exact cases, world-space
volumes against vtkProbeFilter, scalar and solid coordinates, bands, procedural
volumes, bad input and the front ends."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import pyvista as pv
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image
from test_sampling import _fold, _kernel
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkFiltersCore import vtkProbeFilter

from pvtexmap import sample_texture
from pvtexmap.filters import SampleTexture, TextureMapToBox, TextureMapToScalars
from pvtexmap.imagedata import color_table, read_texture_1d
from pvtexmap.names import METHODS, WRAPS
from pvtexmap.sampling import (SamplingWarning, sample_volume, scalar_coordinates,
                               solid_coordinates, world_coordinates)
from pvtexmap.textures import (BAND_TEXELS, bands, checker_3d, gradient_noise, marble,
                               texel_centres, turbulence, wood)
from pvtexmap.volume import read_volume

# --------------------------------------------------------------------------
# A slow reference: one sample at a time, the separable filter kernel summed over the
# texels near it along each axis the coordinates have (v runs up, w along the slices)
# --------------------------------------------------------------------------


def _axis(s, n, method, wrap):
    """(texel, weight) pairs along one axis at texel coordinate s (= u * n)."""
    if method == "nearest":
        return [(_fold(math.floor(s), n, wrap), 1.0)]
    x = s - 0.5
    return [(_fold(i, n, wrap), _kernel(method, x - i))
            for i in range(math.floor(x) - 2, math.floor(x) + 4) if _kernel(method, x - i)]


def reference(texels, coords, method, wrap):
    depth, height, width, _ = texels.shape
    out = []
    for row in coords:
        xs = _axis(row[0] * width, width, method, wrap)
        ys = _axis((1.0 - row[1]) * height, height, method, wrap) if len(row) > 1 else [(0, 1)]
        zs = _axis(row[2] * depth, depth, method, wrap) if len(row) > 2 else [(0, 1)]
        out.append(sum(wz * wy * wx * texels[z, y, x].astype(np.float64)
                       for z, wz in zs for y, wy in ys for x, wx in xs))
    return np.array(out)


def _coords(k, n=300, seed=5):
    rng = np.random.default_rng(seed)
    special = np.array([[0.0] * k, [1.0] * k, [0.5] * k, [-1.0] * k, [2.0] * k])
    return np.vstack([special, rng.uniform(-1.0, 2.0, size=(n, k))])


@pytest.mark.parametrize("wrap", WRAPS)
@pytest.mark.parametrize("method", METHODS)
def test_volume_matches_reference(method, wrap):
    texels = np.random.default_rng(3).integers(0, 256, (3, 4, 5, 2), dtype=np.uint8)
    coords = _coords(3)
    ours = sample_texture(texels, coords, method=method, wrap=wrap)
    np.testing.assert_allclose(ours, reference(texels, coords, method, wrap), atol=1e-9)


@pytest.mark.parametrize("wrap", WRAPS)
@pytest.mark.parametrize("method", METHODS)
def test_1d_texture_matches_reference(method, wrap):
    row = np.random.default_rng(4).random((7, 3))
    coords = _coords(1)
    ours = sample_texture(row, coords, method=method, wrap=wrap)
    np.testing.assert_allclose(ours, reference(row[None, None], coords, method, wrap),
                               atol=1e-12)


def test_1d_forms_agree():
    row = np.random.default_rng(6).integers(0, 256, (9, 3), dtype=np.uint8)
    u = np.linspace(-0.3, 1.3, 41)
    expected = sample_texture(row, u[:, None], method="cubic")
    np.testing.assert_array_equal(sample_texture(row[None], u, method="cubic"), expected)
    np.testing.assert_array_equal(sample_texture(row[:, 0].astype(float).tolist(), u),
                                  sample_texture(row[:, :1].astype(np.float64), u))
    # a height-1 image at v = 0.5 is the same texture
    np.testing.assert_array_equal(
        sample_texture(row[None], np.column_stack([u, np.full_like(u, 0.5)]), method="bicubic"),
        expected)
    grey = np.arange(5.0)
    np.testing.assert_array_equal(sample_texture(grey, [0.5]), [[2.0]])


def test_a_slice_of_a_volume_is_the_image():
    image = np.random.default_rng(8).integers(0, 65536, (6, 5, 3), dtype=np.uint16)
    uv = _coords(2)
    w = np.random.default_rng(9).uniform(-1, 2, (uv.shape[0], 1))
    for method in METHODS:  # w's weights sum to 1 on the one slice
        np.testing.assert_allclose(
            sample_texture(image[None], np.hstack([uv, w]), method=method),
            sample_texture(image, uv, method=method), rtol=1e-14)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_pixel_units_scale_by_the_size(k):
    texels = np.random.default_rng(10).random((3, 4, 5)[3 - k:] + (2,))
    texture = texels.reshape(-1, 2) if k == 1 else texels
    coords = _coords(k)
    size = np.array([5, 4, 3][:k], np.float64)
    np.testing.assert_allclose(sample_texture(texture, coords * size, units="pixels"),
                               sample_texture(texture, coords), atol=1e-12)


def test_pixel_units_texel_centres():
    image = np.arange(12, dtype=np.uint8).reshape(3, 4)
    row, col = 2, 1  # texel centred on (col + 0.5, H - row - 0.5)
    assert sample_texture(image, [[1.5, 0.5]], units="pixels")[0, 0] == image[row, col]


def test_method_aliases_name_the_same_filters():
    volume = np.random.default_rng(1).random((3, 3, 3))
    at = _coords(3, n=20)
    for alias, name in (("trilinear", "bilinear"), ("tricubic", "bicubic"),
                        ("linear", "bilinear"), ("cubic", "bicubic")):
        np.testing.assert_array_equal(sample_texture(volume, at, method=alias),
                                      sample_texture(volume, at, method=name))


# --------------------------------------------------------------------------
# Exact reproduction: trilinear of linear fields, tricubic of quadratics
# --------------------------------------------------------------------------

SHAPE = (5, 6, 7)  # D, H, W


def _field(function, dtype=np.float64):
    """A (D, H, W) volume of function(u, v, w) at the texel centres."""
    centres = texel_centres(SHAPE[::-1])
    return function(centres[..., 0], centres[..., 1], centres[..., 2]).astype(dtype)


def _inside(n, margin, seed):
    """Points whose texel neighbourhood lies inside the volume (margin texels in)."""
    rng = np.random.default_rng(seed)
    low = (margin + 0.5) / np.array(SHAPE[::-1])
    return rng.uniform(low, 1.0 - low, size=(n, 3))


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=4, max_size=4), st.integers(0, 2**31))
def test_trilinear_reproduces_linear_fields(coefficients, seed):
    a, b, c, d = coefficients

    def linear(u, v, w):
        return a * u + b * v + c * w + d

    at = _inside(200, 0, seed)
    expected = linear(at[:, 0], at[:, 1], at[:, 2])
    ours = sample_texture(_field(linear), at, method="trilinear", wrap="clamp")[:, 0]
    assert np.abs(ours - expected).max() <= 1e-12 * (1 + np.abs(coefficients).sum())
    ours32 = sample_texture(_field(linear, np.float32), at.astype(np.float32),
                            method="trilinear", wrap="clamp")[:, 0]
    assert np.abs(ours32 - expected).max() <= 1e-6 * (1 + np.abs(coefficients).sum())


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=10, max_size=10), st.integers(0, 2**31))
def test_tricubic_reproduces_quadratics(q, seed):
    def quadratic(u, v, w):
        return (q[0] * u * u + q[1] * v * v + q[2] * w * w + q[3] * u * v + q[4] * v * w
                + q[5] * u * w + q[6] * u + q[7] * v + q[8] * w + q[9])

    at = _inside(200, 1, seed)  # the 4 taps of each axis inside
    expected = quadratic(at[:, 0], at[:, 1], at[:, 2])
    ours = sample_texture(_field(quadratic), at, method="tricubic", wrap="clamp")[:, 0]
    assert np.abs(ours - expected).max() <= 1e-11 * (1 + np.abs(q).sum())
    # trilinear does not: the test can fail
    linear = sample_texture(_field(quadratic), at, method="trilinear", wrap="clamp")[:, 0]
    assert np.abs(linear - expected).max() > 1e-6 or np.abs(q[:3]).max() < 1e-3


# --------------------------------------------------------------------------
# World-space volumes: as vtkProbeFilter probes them
# --------------------------------------------------------------------------


def _rotation(angles):
    ax, ay, az = angles
    rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    rz = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _grid(direction, cells=False):
    grid = pv.ImageData(dimensions=(9, 7, 6), spacing=(0.3, 0.5, 0.7), origin=(1.0, -2.0, 0.5))
    grid.direction_matrix = direction
    rng = np.random.default_rng(2)
    if cells:
        grid.cell_data["field"] = rng.random(grid.n_cells) * 100
    else:
        grid.point_data["field"] = rng.random(grid.n_points) * 100
    return grid


def _probe(grid, points):
    probe = vtkProbeFilter()
    probe.SetInputData(pv.PolyData(points))
    probe.SetSourceData(grid)
    probe.Update()
    out = pv.wrap(probe.GetOutput())
    return out["field"], out["vtkValidPointMask"].astype(bool)


def _points_in(grid, n, seed):
    """Random world points inside the grid (its index box mapped to the world)."""
    rng = np.random.default_rng(seed)
    index = rng.uniform(0, np.array(grid.dimensions) - 1, size=(n, 3))
    return np.asarray(grid.origin) + (index * grid.spacing) @ np.asarray(
        grid.direction_matrix).T


@pytest.mark.parametrize("angles", [(0.0, 0.0, 0.0), (0.3, -0.7, 1.1), (np.pi / 2, 0.0, 0.2)])
def test_world_volume_matches_vtk_probe(angles):
    grid = _grid(_rotation(angles))
    points = _points_in(grid, 500, 1)
    expected, valid = _probe(grid, points)
    assert valid.all()
    volume = read_volume(grid)
    ours = sample_volume(volume.values, points, **volume.placement())[:, 0]
    np.testing.assert_allclose(ours, expected, rtol=1e-6, atol=1e-9)


def test_world_volume_cell_data_nearest_matches_vtk_probe():
    grid = _grid(_rotation((0.4, 0.2, -0.5)), cells=True)
    points = _points_in(grid, 500, 2)
    expected, valid = _probe(grid, points)
    volume = read_volume(grid)
    assert volume.cells and volume.values.shape == (5, 6, 8, 1)
    ours = sample_volume(volume.values, points, method="nearest", **volume.placement())[:, 0]
    np.testing.assert_allclose(ours[valid], expected[valid], rtol=1e-6)


def test_accessor_samples_a_volume_at_world_positions():
    grid = _grid(_rotation((0.3, -0.7, 1.1)))
    sphere = pv.Sphere(radius=0.6, center=grid.center)
    expected, valid = _probe(grid, sphere.points)
    assert valid.all()
    sampled = sphere.texmap.sample(grid)
    assert sampled["Texture Colors"].dtype == np.float64
    np.testing.assert_allclose(sampled["Texture Colors"], expected, rtol=1e-6)
    # the filter gives the same
    alg = SampleTexture()
    alg.SetInputData(sphere)
    alg.SetTexture(grid)
    alg.Update()
    np.testing.assert_array_equal(pv.wrap(alg.GetOutput())["Texture Colors"],
                                  sampled["Texture Colors"])


def test_points_outside_a_volume_are_clamped_or_filled_and_counted():
    volume = np.array([0.0, 10.0, 20.0]).reshape(1, 1, 3)
    points = [[-5.0, 0, 0], [1.0, 0, 0], [9.0, 0, 0], [2.0, 0, 0]]
    with pytest.warns(SamplingWarning, match=r"2 of 4 point\(s\) lie outside the volume and "
                                             r"got the edge values"):
        clamped = sample_volume(volume, points)
    assert clamped[:, 0].tolist() == [0.0, 10.0, 20.0, 20.0]
    with pytest.warns(SamplingWarning, match="got the fill value -1"):
        filled = sample_volume(volume, points, fill=-1.0)
    assert filled[:, 0].tolist() == [-1.0, 10.0, -1.0, 20.0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tiled = sample_volume(volume, points, wrap="repeat")  # tiles: nothing outside
    assert tiled[1, 0] == 10.0


def test_points_on_the_volumes_faces_are_inside():
    grid = _grid(_rotation((0.3, 0.6, -0.2)))
    corners = np.array(grid.points)[[0, grid.n_points - 1]]
    coords, inside = world_coordinates(corners, grid.dimensions[::-1], origin=grid.origin,
                                       spacing=grid.spacing,
                                       direction=np.asarray(grid.direction_matrix))
    assert inside.all()
    np.testing.assert_allclose(coords, [[0.5 / 9, 1 - 0.5 / 7, 0.5 / 6],
                                        [1 - 0.5 / 9, 0.5 / 7, 1 - 0.5 / 6]], atol=1e-12)


# --------------------------------------------------------------------------
# solid() and scalar_coordinates()
# --------------------------------------------------------------------------


def test_solid_maps_the_unit_cube_exactly():
    cube = pv.Cube().triangulate()
    mapped = cube.texmap.solid()
    coords = mapped.active_texture_coordinates
    assert coords.shape == (8, 3)
    np.testing.assert_array_equal(coords, cube.points + 0.5)
    corner = np.flatnonzero((cube.points == -0.5).all(axis=1))[0]
    assert coords[corner].tolist() == [0.0, 0.0, 0.0]
    assert mapped.GetPointData().GetTCoords().GetName() == "Texture Coordinates"


def test_solid_with_bounds_and_with_axes():
    points = np.random.default_rng(0).uniform(-1, 1, (50, 3))
    box = solid_coordinates(points, bounds=(-2, 2, -1, 1, 0, 4))
    np.testing.assert_allclose(box, (points - [-2, -1, 0]) / [4, 2, 4], atol=1e-15)
    origin = np.array([1.0, 2.0, 3.0])
    axes = np.array([[2.0, 0.0, 0.0], [1.0, 3.0, 0.0], [0.0, 1.0, 5.0]])  # sheared box
    mapped = solid_coordinates(origin + points @ axes, origin=origin, point_u=origin + axes[0],
                               point_v=origin + axes[1], point_w=origin + axes[2])
    np.testing.assert_allclose(mapped, points, atol=1e-12)


def test_solid_flat_axis_gets_the_middle():
    square = pv.Plane().triangulate()  # z = 0 everywhere
    coords = square.texmap.solid().active_texture_coordinates
    assert (coords[:, 2] == 0.5).all() and coords[:, :2].min() == 0.0


@pytest.mark.parametrize("kwargs, message", [
    ({"bounds": (1, 0, 0, 1, 0, 1)}, r"min <= max"),
    ({"bounds": (0, 1, 0, 1)}, r"\(xmin, xmax, ymin, ymax, zmin, zmax\)"),
    ({"origin": (0, 0, 0), "point_u": (1, 0, 0)}, r"all four"),
    ({"origin": (0, 0, 0), "point_u": (1, 0, 0), "point_v": (0, 1, 0), "point_w": (1, 1, 0)},
     r"lie in one plane"),
])
def test_solid_bad_boxes(kwargs, message):
    with pytest.raises(ValueError, match=message):
        pv.Cube().triangulate().texmap.solid(**kwargs)


def test_solid_filter_matches_accessor():
    cube = pv.Cube().triangulate()
    alg = TextureMapToBox()
    alg.SetInputData(cube)
    alg.SetBounds(-1, 1, -1, 1, -1, 1)
    alg.Update()
    np.testing.assert_array_equal(pv.wrap(alg.GetOutput()).active_texture_coordinates,
                                  cube.texmap.solid((-1, 1, -1, 1, -1, 1))
                                  .active_texture_coordinates)


def _plane():
    plane = pv.Plane(i_size=2, j_size=2, i_resolution=10, j_resolution=10)
    plane["x"] = plane.points[:, 0] * 10.0  # -10 .. 10
    plane["vector"] = np.column_stack([plane.points[:, 0], plane.points[:, 1], np.zeros(121)])
    return plane


def test_scalar_coordinates_of_point_data():
    plane = _plane()
    u = plane.texmap.scalar_coordinates("x").active_texture_coordinates
    np.testing.assert_allclose(u, (plane["x"] + 10) / 20, atol=1e-7)
    u = plane.texmap.scalar_coordinates("x", clim=(0, 5)).active_texture_coordinates
    np.testing.assert_allclose(u, np.clip(plane["x"] / 5, 0, 1), atol=1e-7)
    u = plane.texmap.scalar_coordinates("vector").active_texture_coordinates
    magnitude = np.linalg.norm(plane["vector"], axis=1)
    np.testing.assert_allclose(u, magnitude / magnitude.max(), atol=1e-7)
    u = plane.texmap.scalar_coordinates("vector", component=1).active_texture_coordinates
    np.testing.assert_allclose(u, (plane.points[:, 1] + 1) / 2, atol=1e-7)
    active = plane.copy()
    active.set_active_scalars("x")
    np.testing.assert_array_equal(active.texmap.scalar_coordinates().active_texture_coordinates,
                                  plane.texmap.scalar_coordinates("x").active_texture_coordinates)


def test_scalar_coordinates_log():
    plane = _plane()
    plane["positive"] = 10.0 ** (plane.points[:, 0] + 1)  # 1 .. 100
    u = plane.texmap.scalar_coordinates("positive", log=True).active_texture_coordinates
    np.testing.assert_allclose(u, (plane.points[:, 0] + 1) / 2, atol=1e-6)
    with pytest.raises(ValueError, match="log scales positive values"):
        plane.texmap.scalar_coordinates("x", log=True)


def test_scalar_coordinates_of_cell_data_are_flat_per_cell():
    plane = _plane().triangulate()
    plane.cell_data["id"] = np.arange(plane.n_cells, dtype=float)
    mapped = plane.texmap.scalar_coordinates("id")
    u = mapped.active_texture_coordinates
    corners = mapped.regular_faces
    assert mapped.n_points == 3 * plane.n_cells  # every corner its own point
    np.testing.assert_allclose(u[corners], np.repeat(
        (np.arange(plane.n_cells) / (plane.n_cells - 1))[:, None], 3, axis=1), atol=1e-7)


def test_scalar_coordinates_filter_and_core_agree():
    plane = _plane()
    alg = TextureMapToScalars()
    alg.SetInputData(plane)
    alg.SetScalars("x")
    alg.SetClim(-5, 5)
    alg.Update()
    np.testing.assert_allclose(pv.wrap(alg.GetOutput()).active_texture_coordinates,
                               scalar_coordinates(plane["x"], clim=(-5, 5)), atol=1e-7)


@pytest.mark.parametrize("kwargs, message", [
    ({"scalars": "nope"}, r"no array 'nope' for scalars; its point arrays"),
    ({"scalars": "x", "component": 1}, r"component picks a vector's component"),
    ({"scalars": "vector", "component": 3}, r"component must be an int in 0..2"),
    ({"scalars": "x", "clim": (2, 1)}, r"clim must be \(low, high\) with low <= high"),
    ({}, r"no active scalars; name the array as scalars"),
])
def test_scalar_coordinates_bad_input(kwargs, message):
    plane = pv.Plane()
    plane.point_data.set_array(plane.points[:, 0], "x")
    plane.point_data.set_array(plane.points, "vector")
    with pytest.raises(ValueError, match=message):
        plane.texmap.scalar_coordinates(**kwargs)


def test_scalar_coordinates_nan_scalars():
    plane = _plane()
    plane["x"][3] = np.nan
    with pytest.raises(ValueError, match="NaN or infinite"):
        plane.texmap.scalar_coordinates("x")


# --------------------------------------------------------------------------
# 1-D textures: colour maps, lookup tables, files, bands
# --------------------------------------------------------------------------


def test_1d_textures_from_names_tables_and_files(tmp_path):
    viridis = color_table("viridis")
    assert np.array_equal(read_texture_1d("viridis"), viridis)
    lut = pv.LookupTable("coolwarm", n_values=5)
    table = read_texture_1d(lut)
    assert table.shape == (5, 4)
    np.testing.assert_array_equal(table, np.rint(lut.values).astype(np.uint8))
    path = tmp_path / "ramp.png"
    Image.fromarray(viridis[None]).save(path)
    assert np.array_equal(read_texture_1d(path)[0], viridis)
    # sampled at u through the accessor: the colour map's colours at the points
    plane = _plane().texmap.scalar_coordinates("x")
    u = plane.active_texture_coordinates.astype(np.float64)
    colours = plane.texmap.sample("viridis", method="nearest")["Texture Colors"]
    np.testing.assert_array_equal(colours, viridis[np.minimum((u * 256).astype(int), 255)])
    from_file = plane.texmap.sample(str(path), method="nearest")["Texture Colors"]
    np.testing.assert_array_equal(from_file, colours)


def test_an_image_taller_than_one_row_is_no_1d_texture(tmp_path):
    plane = _plane().texmap.scalar_coordinates("x")
    with pytest.raises(ValueError, match=r"is a 2-D image, but the texture coordinates are "
                                         r"1-component \(u\); give a 1-D texture"):
        plane.texmap.sample(np.zeros((4, 4, 3), np.uint8))


@pytest.mark.parametrize("n", [1, 3, 7])
def test_bands_edges_sit_on_the_iso_values(n):
    colors = np.random.default_rng(n).integers(0, 256, (n, 3))
    texture = bands(n, colors=colors)
    assert texture.shape == (1, n * BAND_TEXELS, 3)
    eps = 1e-9
    for k in range(n):
        for u in (k / n + eps, (k + 1) / n - eps, (k + 0.5) / n):
            assert sample_texture(texture, [u], method="nearest")[0].tolist() == \
                colors[k].tolist()


def test_bands_lines_are_centred_on_the_inner_edges():
    texture = bands(4, width=0.5, colors=np.full((4, 3), 200), line_color=(1, 2, 3))
    line = (texture[0] == [1, 2, 3]).all(axis=1)
    centres = (np.arange(4 * BAND_TEXELS) + 0.5) / BAND_TEXELS
    expected = np.zeros_like(line)
    for edge in (1, 2, 3):
        expected |= np.abs(centres - edge) < 0.25
    np.testing.assert_array_equal(line, expected)
    assert line.sum() == 3 * BAND_TEXELS // 2


def test_bands_from_a_colour_map_and_with_alpha():
    texture = bands(4, colors=color_table("viridis"), line_color=(0, 0, 0, 128), width=0.1)
    assert texture.shape == (1, 256, 4) and (texture[0, 0, 3] == 255)
    assert texture[0, 0, :3].tolist() == color_table("viridis")[32].tolist()
    with pytest.raises(ValueError, match="pvtexmap.imagedata.color_table"):
        bands(3, colors="viridis")


# --------------------------------------------------------------------------
# Procedural solid textures
# --------------------------------------------------------------------------


def test_procedural_volumes_are_seeded():
    for make in (wood, marble):
        first = make(12, seed=4)
        assert first.shape == (12, 12, 12, 3) and first.dtype == np.uint8
        np.testing.assert_array_equal(first, make(12, seed=4))
        assert not np.array_equal(first, make(12, seed=5))
        assert first.std() > 5  # not flat


def test_gradient_noise_is_periodic_and_zero_on_the_lattice():
    rng = np.random.default_rng(0)
    at = rng.random((200, 3))
    values = gradient_noise(at, scale=3, seed=7)
    np.testing.assert_allclose(values, gradient_noise(at + [1, -2, 3], scale=3, seed=7),
                               atol=1e-12)
    lattice = np.stack(np.meshgrid(*[np.arange(4) / 3] * 3), axis=-1).reshape(-1, 3)
    np.testing.assert_allclose(gradient_noise(lattice, scale=3, seed=7), 0, atol=1e-12)
    assert np.abs(values).max() < 1.5 and values.std() > 0.05
    assert (turbulence(at, seed=2) >= 0).all()


def test_wood_rings_around_their_axis():
    volume = wood(32, rings=4, noise=0.0, axis="w")
    # no noise: every slice along w is the same picture
    assert all(np.array_equal(volume[0], volume[k]) for k in range(32))
    assert not np.array_equal(volume[:, 0], volume[:, 16])


def test_checker_3d_alternates_along_every_axis():
    volume = checker_3d((4, 6, 8), squares=2)
    coords = texel_centres((4, 6, 8))
    parity = np.floor(coords * 2).sum(axis=-1) % 2
    np.testing.assert_array_equal(volume[..., 0], np.where(parity == 0, 235, 40))


def test_a_solid_texture_on_a_mesh_is_the_volume_at_its_coordinates():
    sphere = pv.Sphere(radius=0.5).texmap.solid()
    volume = wood(16, seed=1)
    colors = sphere.texmap.sample(volume, method="nearest", wrap="clamp")["Texture Colors"]
    coords = sphere.active_texture_coordinates.astype(np.float64)
    coords[:, 1] = 1.0 - coords[:, 1]  # row 0 at the top: floor((1 - v) H)
    index = np.minimum(np.floor(coords * 16).astype(int), 15)
    np.testing.assert_array_equal(colors, volume[index[:, 2], index[:, 1], index[:, 0]])


# --------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------


def test_four_component_coordinates_are_refused():
    with pytest.raises(ValueError, match=r"\(N, 1\), \(N, 2\) or \(N, 3\)"):
        sample_texture(np.zeros((2, 2, 2)), np.zeros((3, 4)))
    mesh = pv.Sphere()
    mesh.point_data.set_array(np.zeros((mesh.n_points, 4), np.float32), "four")
    with pytest.raises(ValueError, match=r"have 4 components; texture coordinates have 1"):
        mesh.texmap.sample(np.zeros((2, 2, 3), np.uint8), tcoords="four")


def test_a_volume_on_2d_coordinates_and_an_image_on_3d_ones():
    planar = pv.Plane().triangulate().texmap.planar()
    with pytest.raises(ValueError, match=r"is a 3-D texture \(volume\), but the texture "
                                         r"coordinates are 2-component"):
        planar.texmap.sample(np.zeros((2, 3, 4, 3), np.uint8))
    solid = pv.Sphere().texmap.solid()
    with pytest.raises(ValueError, match=r"is a 2-D image, but the texture coordinates are "
                                         r"3-component \(u, v, w\)"):
        sample_texture(np.zeros((4, 4), np.uint8), solid.active_texture_coordinates)
    with pytest.raises(ValueError, match=r"3 components \(u, v, w\) and the texture is an "
                                         r"image"):
        solid.texmap.sample(pv.Texture(np.zeros((4, 4, 3), np.uint8)))


def test_constant_w_is_2d_coordinates_as_vtk_writes_them():
    planar = pv.Plane().triangulate().texmap.planar()
    uv = planar.active_texture_coordinates
    uvw = numpy_to_vtk(np.column_stack([uv, np.zeros(len(uv))]), deep=True)
    uvw.SetName("uvw")
    planar.GetPointData().SetTCoords(uvw)
    image = np.random.default_rng(0).integers(0, 256, (4, 4, 3), dtype=np.uint8)
    np.testing.assert_array_equal(planar.texmap.sample(image)["Texture Colors"],
                                  sample_texture(image, uv).round().astype(np.uint8))


def test_empty_volumes():
    with pytest.raises(ValueError, match="volume is empty"):
        read_volume(vtkImageData())
    with pytest.raises(ValueError, match=r"is empty \(shape \(0, 2, 2, 1\)\)"):
        sample_texture(np.zeros((0, 2, 2, 1)), [[0.5, 0.5, 0.5]])
    grid = pv.ImageData(dimensions=(3, 3, 3))
    with pytest.raises(ValueError, match="no active point or cell scalars"):
        pv.Sphere().texmap.sample(grid)


def test_nan_coordinates_and_points():
    with pytest.raises(ValueError, match=r"1 row\(s\) with NaN"):
        sample_texture(np.zeros((2, 2, 2)), [[0.5, np.nan, 0.5], [0.1, 0.2, 0.3]])
    with pytest.raises(ValueError, match=r"1 point\(s\) have NaN"):
        sample_volume(np.zeros((2, 2, 2)), [[0.5, np.nan, 0.5]])


def test_fill_needs_a_world_space_volume():
    planar = pv.Plane().triangulate().texmap.planar()
    with pytest.raises(ValueError, match=r"fill is for points outside a world-space volume"):
        planar.texmap.sample(np.zeros((2, 2, 3), np.uint8), fill=0.0)


def test_sampling_leaves_the_input_unchanged():
    grid = _grid(np.eye(3))
    before = grid["field"].copy()
    sphere = pv.Sphere(center=grid.center)
    points = sphere.points.copy()
    sphere.texmap.sample(grid)
    np.testing.assert_array_equal(grid["field"], before)
    np.testing.assert_array_equal(sphere.points, points)


# --------------------------------------------------------------------------
# Files: a 1-D texture written as an image of height 1
# --------------------------------------------------------------------------


def test_save_writes_any_1d_texture_for_scalars(tmp_path):
    import pvtexmap

    hills = pv.ParametricRandomHills(u_res=12, v_res=12).elevation()
    texture = bands(5, width=0.1, colors=color_table("viridis"))
    hills.texmap.save(tmp_path / "h.glb", scalars="Elevation", cmap=texture)
    back, (material,) = pvtexmap.read(tmp_path / "h.glb")
    np.testing.assert_array_equal(material.texture, texture)
    assert (material.method, material.wrap) == ("nearest", "clamp")
    uv = back.active_texture_coordinates
    np.testing.assert_allclose(uv[:, 1], 0.5)
    u = scalar_coordinates(hills["Elevation"])
    np.testing.assert_allclose(np.sort(uv[:, 0]), np.sort(u), atol=1e-6)
    lut = pv.LookupTable("coolwarm", n_values=6)
    hills.texmap.save(tmp_path / "l.glb", scalars="Elevation", cmap=lut)
    assert pvtexmap.read(tmp_path / "l.glb")[1][0].texture.shape == (1, 6, 4)


def test_save_colours_cell_scalars_flat(tmp_path):
    import pvtexmap

    hills = pv.ParametricRandomHills(u_res=8, v_res=8).elevation().point_data_to_cell_data()
    hills.point_data.clear()
    hills.texmap.save(tmp_path / "c.glb", scalars="Elevation", cmap="viridis")
    back, _ = pvtexmap.read(tmp_path / "c.glb")
    u = back.active_texture_coordinates[:, 0][back.regular_faces]
    np.testing.assert_array_equal(u, u[:, :1].repeat(3, axis=1))  # one u per triangle


def test_save_a_mesh_with_1d_coordinates(tmp_path):
    import pvtexmap

    plane = _plane().texmap.scalar_coordinates("x")
    plane.texmap.save(tmp_path / "p.obj", texture="viridis")
    back, (material,) = pvtexmap.read(tmp_path / "p.obj")
    np.testing.assert_array_equal(material.texture[0], color_table("viridis"))
    assert material.wrap == "clamp"
    np.testing.assert_allclose(back.active_texture_coordinates[:, 1], 0.5)


# --------------------------------------------------------------------------
# Volume bake: the volume at every texel's surface point
# --------------------------------------------------------------------------

GRADIENT = float(np.sqrt(20**2 + 17**2 + 1))  # the largest gradient of the field below


@pytest.fixture(scope="module")
def fine_field():
    """A field with detail finer than the sphere's points, on a 96^3 volume."""
    volume = pv.ImageData(dimensions=(96, 96, 96), spacing=(2 / 95,) * 3, origin=(-1, -1, -1))
    p = volume.points
    volume["f"] = np.sin(20 * p[:, 0]) * np.cos(17 * p[:, 1]) + p[:, 2]
    return volume


def _surface_points(mesh, n, seed):
    """Random points on the mesh's triangles: (triangle corners, barycentric weights)."""
    rng = np.random.default_rng(seed)
    corners = mesh.regular_faces[rng.integers(0, mesh.n_cells, n)]
    return corners, rng.dirichlet([1, 1, 1], n)


def test_volume_bake_samples_back_within_a_texel(fine_field):
    size = 512
    sphere = pv.Sphere(radius=0.8, theta_resolution=32, phi_resolution=32).texmap.atlas()
    images, mask = sphere.texmap.bake(source=fine_field, arrays="f", size=size)
    assert images["f"].shape == (size, size) and images["f"].dtype == np.float32
    corners, weights = _surface_points(sphere, 4000, 1)
    points = np.einsum("nk,nkd->nd", weights, sphere.points[corners])
    uv = np.einsum("nk,nkd->nd", weights,
                   sphere.active_texture_coordinates[corners].astype(np.float64))
    volume = read_volume(fine_field)
    direct = sample_volume(volume.values, points, **volume.placement())[:, 0]
    error = np.abs(sample_texture(images["f"], uv)[:, 0] - direct)
    # the documented bound: a texel's world size on the surface times the gradient
    p, t = sphere.points[corners], sphere.active_texture_coordinates[corners].astype(float)
    jacobian = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2) @ np.linalg.inv(
        np.stack([t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]], axis=2))
    texel = np.linalg.norm(jacobian, axis=1).sum(axis=1) / size
    assert (error <= GRADIENT * texel).all()
    # per-point probing (values at the mesh's points, interpolated) misses the detail
    at_points = sample_volume(volume.values, sphere.points, **volume.placement())[:, 0]
    per_point = np.abs(np.einsum("nk,nk->n", weights, at_points[corners]) - direct)
    assert per_point.mean() > 20 * error.mean()


def test_volume_bake_arrays_and_colours(fine_field):
    plane = pv.Plane(i_size=1.5, j_size=1.5).triangulate().texmap.planar()
    grid = fine_field.copy()
    grid["g"] = np.column_stack([grid.points[:, 0], grid["f"]])
    images, _ = plane.texmap.bake(source=grid, arrays=["f", "g"], size=32, padding=0)
    assert images["g"].shape == (32, 32, 2)
    np.testing.assert_allclose(images["g"][..., 1], images["f"])
    # the plane's texel centres: x = u * 1.5 - 0.75 at z = 0
    x = ((np.arange(32) + 0.5) / 32) * 1.5 - 0.75
    np.testing.assert_allclose(images["g"][0, :, 0], x, atol=1e-6)
    coloured, _ = plane.texmap.bake(source=grid, arrays="f", size=32, cmap="viridis")
    assert coloured["f"].shape == (32, 32, 3) and coloured["f"].dtype == np.uint8
    grid.set_active_scalars("f")
    default, _ = plane.texmap.bake(source=grid, size=32, padding=0)
    np.testing.assert_array_equal(default["f"], images["f"])


def test_volume_bake_bad_input(fine_field):
    plane = pv.Plane().triangulate().texmap.planar()
    with pytest.raises(ValueError, match="no point or cell array 'nope'"):
        plane.texmap.bake(source=fine_field, arrays="nope", size=8)
    with pytest.raises(ValueError, match="a volume is sampled where each texel is; leave "
                                         "max_distance out"):
        plane.texmap.bake(source=fine_field, arrays="f", size=8, max_distance=0.1)
    with pytest.warns(SamplingWarning, match="outside the volume"):
        plane.translate((5, 0, 0)).texmap.bake(source=fine_field, arrays="f", size=8)
    for empty in (vtkImageData(), pv.ImageData()):  # a volume, not a mesh to extract
        with pytest.raises(ValueError, match="source is empty .*give it dimensions and values"):
            plane.texmap.bake(source=empty, size=8)


def test_a_volume_of_one_slice_bakes_in_world_space():
    """A vtkImageData of one slice is a bake's volume too (no image is meant there): a field
    linear in x and y on the plane z = 0 bakes to its values at the texel centres."""
    plane = pv.Plane(i_size=1.5, j_size=2).triangulate().texmap.planar()
    flat = pv.ImageData(dimensions=(4, 5, 1), spacing=(0.5, 0.5, 1), origin=(-0.75, -1, 0))
    flat["f"] = flat.points[:, 0] + 2 * flat.points[:, 1]
    image = plane.texmap.bake(source=flat, size=8, padding=0).images["f"]
    x = (np.arange(8) + 0.5) / 8 * 1.5 - 0.75
    y = 1 - (np.arange(8) + 0.5) / 8 * 2  # row 0 at the top
    np.testing.assert_allclose(image, x[None, :] + 2 * y[:, None], atol=1e-6)


def test_volume_bake_filter_matches_accessor(fine_field):
    from pvtexmap.filters import BakeArrays

    plane = pv.Plane().triangulate().texmap.planar()
    alg = BakeArrays()
    alg.SetInputData(plane)
    alg.SetSourceData(fine_field)
    alg.SetArrays(["f"])
    alg.SetSize(16)
    alg.Update()
    image = np.asarray(pv.wrap(alg.GetOutput())["f"]).reshape(16, 16)[::-1]  # row 0 on top
    np.testing.assert_array_equal(image, plane.texmap.bake(source=fine_field, arrays="f",
                                                           size=16).images["f"])


def test_the_bake_filter_reads_a_volume_smaller_than_its_image_whole():
    """A volume on the source port (here through a pipeline connection) is asked for its
    whole extent, not the baked image's (VTK reported that a 4^3 volume lacks the 32 x 32
    image's extent)."""
    from vtkmodules.vtkCommonExecutionModel import vtkTrivialProducer

    from pvtexmap.filters import BakeArrays

    plane = pv.Plane().triangulate().texmap.planar()
    grid = pv.ImageData(dimensions=(4, 4, 4), spacing=(0.4,) * 3, origin=(-0.6,) * 3)
    grid["f"] = grid.points[:, 0] ** 2
    producer = vtkTrivialProducer()
    producer.SetOutput(grid)
    alg = BakeArrays()
    alg.SetInputData(plane)
    alg.SetSourceConnection(producer.GetOutputPort())
    alg.SetSize(32)
    with pv.VtkErrorCatcher() as caught:
        alg.Update()
    assert caught.events == []
    image = np.asarray(pv.wrap(alg.GetOutput())["f"]).reshape(32, 32)[::-1]
    np.testing.assert_array_equal(image, plane.texmap.bake(source=grid, size=32).images["f"])


def test_a_pyvista_texture_of_height_1_is_a_1d_texture():
    plane = _plane().texmap.scalar_coordinates("x")
    row = color_table("magma")[None]
    np.testing.assert_array_equal(
        plane.texmap.sample(pv.Texture(row), method="nearest")["Texture Colors"],
        plane.texmap.sample(row, method="nearest")["Texture Colors"])


def test_the_command_line_maps_scalar_coordinates_and_boxes(tmp_path):
    from pvtexmap import cli

    plane = _plane()
    plane.save(tmp_path / "p.vtp")
    cli.main(["--quiet", "map", "scalar-coordinates", str(tmp_path / "p.vtp"),
              str(tmp_path / "s.vtp"), "--scalars", "x", "--clim", "0", "10"])
    np.testing.assert_allclose(pv.read(tmp_path / "s.vtp").active_texture_coordinates,
                               np.clip(plane["x"] / 10, 0, 1), atol=1e-7)
    cli.main(["--quiet", "map", "solid", str(tmp_path / "p.vtp"), str(tmp_path / "b.vtp"),
              "--bounds", "-2", "2", "-1", "1", "-1", "1"])
    np.testing.assert_allclose(pv.read(tmp_path / "b.vtp").active_texture_coordinates,
                               (plane.points - [-2, -1, -1]) / [4, 2, 2], atol=1e-7)


def test_the_command_line_samples_and_bakes_a_vti_volume(tmp_path, fine_field, run_python):
    from pvtexmap import cli

    plane = pv.Plane().triangulate().texmap.planar()
    plane.save(tmp_path / "p.vtp")
    fine_field.save(tmp_path / "v.vti")
    cli.main(["--quiet", "sample", str(tmp_path / "p.vtp"), str(tmp_path / "v.vti"),
              str(tmp_path / "s.vtp")])
    np.testing.assert_allclose(pv.read(tmp_path / "s.vtp")["Texture Colors"],
                               plane.texmap.sample(fine_field)["Texture Colors"], rtol=1e-6)
    run_python("-m", "pvtexmap", "--quiet", "bake", "arrays", str(tmp_path / "p.vtp"),
               str(tmp_path / "b.png"), "--source", str(tmp_path / "v.vti"), "--arrays", "f",
               "--size", "16", "--cmap", "viridis")
    expected = plane.texmap.bake(source=fine_field, arrays="f", size=16, cmap="viridis")
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "b.png"))[..., :3],
                                  expected.images["f"])
