"""The baker's kit: filling every empty texel, height to normal maps, ambient occlusion,
thickness, height, position and ID maps, against analytic cases."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from test_bake import _bumps, _unit, bumpy_normals, bumpy_radius_gap

from pvtexmap import normal_map_from_height, ops
from pvtexmap.bake import (BakedMap, BakeWarning, ambient_occlusion, rasterize_uv, texel_values,
                           thickness)
from pvtexmap.bvh import MeshArrays
from pvtexmap.names import TEXEL_COVERED, TEXEL_MISSED
from pvtexmap.textures import fill

# ---------------------------------------------------------------------------
# fill: push-pull, and the mip levels of the result
# ---------------------------------------------------------------------------


def mip_levels(image):
    """Box-filtered mip levels of a power-of-two (H, W, C) image, down to 1 x 1 (a side
    that reaches 1 first stays 1), as a GPU builds them."""
    levels = [np.asarray(image, np.float64)]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        level = levels[-1]
        if level.shape[0] > 1:
            level = (level[0::2] + level[1::2]) / 2
        if level.shape[1] > 1:
            level = (level[:, 0::2] + level[:, 1::2]) / 2
        levels.append(level)
    return levels


def chart_bounds(image, keep):
    """Per mip level: the lowest and highest chart value under each mip texel (+inf/-inf
    where no chart texel lies under it)."""
    values = np.asarray(image, np.float64)
    lo = [np.where(keep[..., None], values, np.inf)]
    hi = [np.where(keep[..., None], values, -np.inf)]
    while lo[-1].shape[0] > 1 or lo[-1].shape[1] > 1:
        for stack, pick in ((lo, np.minimum), (hi, np.maximum)):
            level = stack[-1]
            if level.shape[0] > 1:
                level = pick(level[0::2], level[1::2])
            if level.shape[1] > 1:
                level = pick(level[:, 0::2], level[:, 1::2])
            stack.append(level)
    return lo, hi


def bleeding_texels(image, keep):
    """How many mip texels, over all levels, that a chart covers hold a value outside the
    range of the chart texels under them (a value that came from elsewhere)."""
    image = image.reshape(image.shape[:2] + (-1,))
    lo, hi = chart_bounds(image, keep)
    count = 0
    for level, low, high in zip(mip_levels(image), lo, hi):
        covered = np.isfinite(low)
        tolerance = 1e-9 * max(1.0, np.abs(image).max())
        count += int(np.count_nonzero(covered & ((level < low - tolerance)
                                                 | (level > high + tolerance))))
    return count


@pytest.fixture(scope="module")
def atlas_sphere():
    sphere = pv.Sphere(theta_resolution=24, phi_resolution=24).texmap.atlas()
    rng = np.random.default_rng(1)
    sphere.point_data["field"] = rng.random((sphere.n_points, 3))  # no two texels alike
    return sphere


@pytest.mark.parametrize("size", [256, (256, 64)])
def test_no_mip_level_of_a_filled_bake_holds_a_value_from_outside_its_charts(atlas_sphere,
                                                                             size):
    images, mask = atlas_sphere.texmap.bake(arrays="field", size=size, padding="fill")
    image = images["field"]
    covered = (mask & TEXEL_COVERED) > 0
    assert covered.mean() > 0.3 and not covered.all()
    assert bleeding_texels(image, covered) == 0
    # every texel was filled, and the charts kept their values
    plain, _ = atlas_sphere.texmap.bake(arrays="field", size=size, padding=0)
    np.testing.assert_array_equal(image[covered], plain["field"][covered])
    assert (image[~covered] != 0).all()


def test_ring_padding_alone_lets_the_background_into_the_mip_levels(atlas_sphere):
    """The bar's measure can fail: a bake with padding rings only (black beyond them)
    bleeds, and so does a fill that spreads values sideways (a dilation)."""
    images, mask = atlas_sphere.texmap.bake(arrays="field", size=256, padding=4)
    covered = (mask & TEXEL_COVERED) > 0
    assert bleeding_texels(images["field"], covered) > 100
    filled = fill(images["field"], covered)
    wrong = filled.copy()
    wrong[~covered] = np.roll(filled, 1, axis=1)[~covered]  # one texel off
    assert bleeding_texels(wrong, covered) > 0


def test_fill_pushes_each_box_mean_down():
    image = np.zeros((4, 4))
    image[0, 0], image[0, 1], image[3, 3] = 2.0, 4.0, 6.0
    keep = image > 0
    filled = fill(image, keep)
    # the top-left box has two texels (mean 3), the bottom-right one (6), the other two
    # boxes none: the whole image's mean of the three texels, 4
    np.testing.assert_array_equal(filled, [[2, 4, 4, 4], [3, 3, 4, 4], [4, 4, 6, 6],
                                           [4, 4, 6, 6]])
    # odd sizes and integers: every texel gets a kept texel's value or a mean of them,
    # rounded, and the kept ones stay
    rng = np.random.default_rng(0)
    pixels = rng.integers(0, 256, (7, 5, 3), dtype=np.uint8)
    keep = rng.random((7, 5)) > 0.7
    filled = fill(pixels, keep)
    assert filled.dtype == np.uint8 and filled.shape == pixels.shape
    np.testing.assert_array_equal(filled[keep], pixels[keep])
    kept = pixels[keep]
    assert (filled >= kept.min(axis=0)).all() and (filled <= kept.max(axis=0)).all()


def test_fill_refuses_what_it_cannot_fill():
    with pytest.raises(ValueError, match="marks no texel"):
        fill(np.zeros((4, 4)), np.zeros((4, 4), bool))
    with pytest.raises(ValueError, match="mask must be"):
        fill(np.zeros((4, 4)), np.ones((4, 5), bool))
    with pytest.raises(ValueError, match="NaN"):
        fill(np.full((2, 2), np.nan), np.ones((2, 2), bool))
    with pytest.raises(ValueError, match="numeric array"):
        fill(np.zeros(4), np.ones(4, bool))


def test_the_command_line_fills_with_padding_fill(tmp_path, capsys):
    from pvtexmap import cli
    from pvtexmap.imagedata import read_image

    low = pv.Sphere(theta_resolution=16, phi_resolution=16).texmap.atlas()
    low.save(tmp_path / "low.vtp")
    for padding in ("fill", "0"):
        out = tmp_path / f"ao-{padding}.png"
        cli.main(["--quiet", "bake", "ao", str(tmp_path / "low.vtp"), str(out), "--size", "32",
                  "--samples", "2", "--padding", padding])
    assert read_image(tmp_path / "ao-fill.png").min() > 0
    assert read_image(tmp_path / "ao-0.png").min() == 0  # outside the charts
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "bake", "ao", str(tmp_path / "low.vtp"), str(out), "--padding",
                  "all"])
    assert "--padding" in capsys.readouterr().err


def test_every_bake_fills_with_padding_fill():
    low = pv.Sphere(theta_resolution=16, phi_resolution=16).texmap.atlas().texmap.tangents()
    high = pv.Sphere(theta_resolution=40, phi_resolution=40).scale((1, 0.9, 1))
    normals, mask = low.texmap.bake_normal_map(high, size=64, padding="fill", dtype="float32")
    assert mask.min() == 0  # there are texels outside the charts, and they are filled
    np.testing.assert_allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=1e-6)
    assert (normals[mask == 0] != [0, 0, 1]).any(axis=-1).all()
    texture = np.random.default_rng(0).integers(0, 256, (32, 64, 3), np.uint8)
    image, mask = low.texmap.transfer_texture(low.texmap.spherical(), texture, size=64,
                                              padding="fill")
    assert (image[mask == 0] > 0).any(axis=-1).all()
    occlusion = low.texmap.bake_ao(size=64, samples=4, padding="fill")
    assert occlusion.image[occlusion.mask == 0].min() > 0
    with pytest.raises(ValueError, match="padding"):
        low.texmap.bake_ao(size=64, padding="everything")


# ---------------------------------------------------------------------------
# height to normal map
# ---------------------------------------------------------------------------


def test_a_plane_of_heights_gives_its_normal_for_any_texel_shape():
    # h = 0.3 x - 0.2 y in world units over a 40 x 16 image of 0.05 x 0.125 texels
    rows, cols = 16, 40
    x = (np.arange(cols) + 0.5) * 0.05
    y = ((rows - 1 - np.arange(rows)) + 0.5) * 0.125  # row 0 is the top (v = 1)
    height = 0.3 * x[None, :] - 0.2 * y[:, None]
    normals = normal_map_from_height(height, texel_size=(0.05, 0.125), wrap="clamp",
                                     dtype="float32")
    expect = np.array([-0.3, 0.2, 1.0]) / np.linalg.norm([-0.3, 0.2, 1.0])
    np.testing.assert_allclose(normals, np.broadcast_to(expect, normals.shape), atol=1e-6)
    directx = normal_map_from_height(height, texel_size=(0.05, 0.125), wrap="clamp",
                                     convention="directx", dtype="float32")
    np.testing.assert_allclose(directx[..., 1], -normals[..., 1])
    half = normal_map_from_height(height, texel_size=(0.05, 0.125), wrap="clamp",
                                  strength=0.5, dtype="float32")
    np.testing.assert_allclose(half[0, 0], np.array([-0.15, 0.1, 1]) / np.linalg.norm(
        [-0.15, 0.1, 1]), atol=1e-6)
    flat = normal_map_from_height(height, strength=0, wrap="clamp")
    assert (flat == [128, 128, 255]).all()


def test_a_tiling_sine_gives_its_analytic_slopes():
    rows, cols = 64, 128  # one period across, texels 0.01 wide
    x = (np.arange(cols) + 0.5) / cols
    height = 0.02 * np.sin(2 * np.pi * x)[None, :].repeat(rows, axis=0)
    normals = normal_map_from_height(height, texel_size=0.01, dtype="float32")
    slope = 0.02 * 2 * np.pi * np.cos(2 * np.pi * x) / (cols * 0.01)
    # central differences on a sampled sine: slope * sinc(step), to float32
    slope *= np.sin(2 * np.pi / cols) / (2 * np.pi / cols)
    np.testing.assert_allclose(normals[5, :, 0], -slope / np.sqrt(1 + slope**2), atol=1e-6)


def test_height_maps_with_nan_or_bad_texels_are_refused():
    with pytest.raises(ValueError, match="NaN"):
        normal_map_from_height(np.array([[0.0, np.nan], [0.0, 0.0]]))
    with pytest.raises(ValueError, match="texel_size"):
        normal_map_from_height(np.zeros((4, 4)), texel_size=(1.0, -1.0))
    with pytest.raises(ValueError, match="H, W >= 2"):
        normal_map_from_height(np.zeros(4))


# ---------------------------------------------------------------------------
# ambient occlusion and thickness against analytic cases
# ---------------------------------------------------------------------------

RADIUS, REACH = 1.0, 1.2  # inside a sphere of radius R, rays of length D < 2R


def inside_sphere(resolution=120):
    sphere = pv.Sphere(radius=RADIUS, theta_resolution=resolution, phi_resolution=resolution)
    sphere = sphere.texmap.atlas()
    sphere["Normals"] = -sphere.points / np.linalg.norm(sphere.points, axis=1)[:, None]
    sphere.point_data.active_normals_name = "Normals"
    return sphere


def test_occlusion_inside_a_sphere_is_analytic_at_every_texel():
    # a ray at theta from the inward normal meets the sphere after 2 R cos(theta): within D
    # where cos(theta) < D / 2R, which is (D / 2R)^2 of a cosine-weighted hemisphere
    image, mask, value_range = inside_sphere().texmap.bake_ao(
        size=128, samples=256, max_distance=REACH, dtype="float32", padding=0)
    covered = (mask & TEXEL_COVERED) > 0
    visible = image[covered]
    expect = 1 - (REACH / (2 * RADIUS)) ** 2
    assert value_range is None and covered.sum() > 5000
    assert np.abs(visible - expect).mean() <= 0.01
    assert np.abs(visible - expect).max() <= 2 / 256  # one stratum, and the facets


def test_occlusion_is_the_same_bit_for_bit_on_one_and_two_threads_and_across_runs(
        on_one_and_two_threads, tmp_path):
    inside_sphere(40).save(tmp_path / "inside.vtp")
    one, two = on_one_and_two_threads(
        "import numpy as np, pyvista as pv\n"
        f"mesh = pv.read({str(tmp_path / 'inside.vtp')!r})\n"
        "ao = mesh.texmap.bake_ao(size=96, samples=32, max_distance=1.2, dtype='float32')\n"
        "bent = mesh.texmap.bake_ao(size=96, samples=32, max_distance=1.2, dtype='float32',\n"
        "                           bent_normals=True)\n"
        "th = mesh.texmap.bake_thickness(size=96, samples=32, dtype='float32')\n"
        "np.savez(OUT, ao=ao.image, bent=bent.image, th=th.image)\n")
    for name in ("ao", "bent", "th"):
        np.testing.assert_array_equal(one[name], two[name])
    mesh = pv.read(tmp_path / "inside.vtp")
    again = mesh.texmap.bake_ao(size=96, samples=32, max_distance=1.2, dtype="float32")
    np.testing.assert_array_equal(again.image, one["ao"])
    other_seed = mesh.texmap.bake_ao(size=96, samples=32, max_distance=1.2, dtype="float32",
                                     seed=1)
    assert (other_seed.image != one["ao"]).any()


def test_the_point_occlusion_sees_a_roof_and_bends_away_from_it():
    roof = MeshArrays(np.array([[0.0, -50, 1], [50, -50, 1], [50, 50, 1], [0, 50, 1]]),
                      np.array([[0, 1, 2], [0, 2, 3]]), None)  # over x > 0 only
    occlusion = ambient_occlusion([[0.0, 0, 0]], [[0, 0, 1]], roof, samples=4096,
                                  max_distance=1e3, bent_normals=True)
    assert occlusion.visible[0] == pytest.approx(0.5, abs=1e-3)  # half the sky
    bent = occlusion.bent[0]
    # the mean of the escaping half's directions: (-E[sin], 0, E[cos]) of its half disc
    assert bent[0] == pytest.approx(-4 / (3 * np.pi) / np.hypot(4 / (3 * np.pi), 2 / 3),
                                    abs=2e-3)
    assert bent[1] == pytest.approx(0, abs=2e-3)


def upright_plane():
    """A plane facing +y, with planar UVs and tangent frames: (x, -z, y) in object space."""
    plane = pv.Plane(direction=(0, 1, 0), i_resolution=4, j_resolution=4).triangulate()
    return plane.texmap.planar().texmap.tangents()


def test_tangent_space_bent_normals_of_an_open_plane_are_the_flat_normal():
    plane = upright_plane()
    tangent = plane.texmap.bake_ao(size=32, samples=256, bent_normals=True, space="tangent",
                                   dtype="float32")
    covered = (tangent.mask & TEXEL_COVERED) > 0
    assert covered.sum() == 32 * 32 and tangent.range is None
    # nothing occludes: each texel's mean escaping direction is the normal, to the
    # lattice of 256 rays (within 0.5 degrees), and within 1e-4 on average
    angles = np.degrees(np.arccos(np.clip(tangent.image[covered][:, 2], -1, 1)))
    assert angles.max() < 0.5
    np.testing.assert_allclose(tangent.image[covered].mean(axis=0), [0, 0, 1], atol=1e-4)
    objects = plane.texmap.bake_ao(size=32, samples=256, bent_normals=True, dtype="float32")
    np.testing.assert_allclose(objects.image[covered].mean(axis=0), [0, 1, 0], atol=1e-4)
    pixels = plane.texmap.bake_ao(size=32, samples=256, bent_normals=True, space="tangent")
    assert pixels.range == (-1.0, 1.0)
    assert (np.abs(pixels.image[covered].astype(int) - (128, 128, 255)) <= 1).all()


def test_tangent_space_bent_normals_are_the_object_ones_in_the_mesh_frames():
    plane = upright_plane()
    wall = pv.Plane(center=(0.55, 1, 0), direction=(1, 0, 0), i_size=4, j_size=4)
    high = plane.merge(wall.triangulate()).extract_surface(algorithm=None).triangulate()
    options = dict(high=high, size=32, samples=64, bent_normals=True, dtype="float32",
                   max_distance=10)
    tangent = plane.texmap.bake_ao(space="tangent", **options)
    objects = plane.texmap.bake_ao(**options)
    covered = (tangent.mask & TEXEL_COVERED) > 0
    frame = [plane[name][0].astype(np.float64) for name in ("Tangents", "Bitangents", "Normals")]
    assert np.allclose(frame, [[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    decoded = sum(tangent.image[..., k, None] * frame[k] for k in range(3))
    np.testing.assert_allclose(decoded[covered], objects.image[covered], atol=1e-6)
    # the wall at x = 0.55 bends every normal away from it (towards -x: the tangent)
    assert (tangent.image[covered][:, 0] < -0.25).all()
    with pytest.raises(ValueError, match="space 'tangent' is a space of bent normals"):
        plane.texmap.bake_ao(size=8, space="tangent")


def test_thickness_of_a_sphere_is_its_diameter():
    sphere = pv.Sphere(radius=RADIUS, theta_resolution=400, phi_resolution=400)
    image, mask, _ = sphere.texmap.spherical(up="z").texmap.bake_thickness(
        size=96, samples=32, dtype="float32", padding=0)
    covered = (mask & TEXEL_COVERED) > 0
    assert image.dtype == np.float32 and covered.sum() > 5000
    assert np.abs(image[covered] - 2 * RADIUS).max() <= 1e-4 * RADIUS


def test_thickness_of_a_slab_is_its_width():
    slab = pv.Box(bounds=(-2, 2, -2, 2, -0.1, 0.1), level=4).triangulate()
    slab = slab.compute_normals(split_vertices=True, feature_angle=30).texmap.atlas()
    # rays no longer than twice the width, so texels 0.4 from the rim see only the far wall
    result = slab.texmap.bake_thickness(size=256, max_distance=0.4, dtype="float32",
                                        padding=0)
    position = slab.texmap.bake_position(size=256, dtype="float32", padding=0).image
    inner = ((result.mask & TEXEL_COVERED) > 0) & (np.abs(np.abs(position[..., 2]) - 0.1) < 1e-9)
    inner &= (np.abs(position[..., :2]) < 1.5).all(axis=-1)
    assert inner.sum() > 5000
    np.testing.assert_allclose(result.image[inner], 0.2, atol=1e-6)
    pixels = slab.texmap.bake_thickness(size=256, max_distance=0.4, padding=0)
    assert pixels.range == (0.0, 0.4) and pixels.image.dtype == np.uint16
    assert (pixels.image[inner] == round(0.2 / 0.4 * 65535)).all()


def test_thickness_of_points_on_a_sphere():
    ball = pv.Sphere(radius=0.5, theta_resolution=300, phi_resolution=300)
    points = np.asarray(ball.points[::97], np.float64)
    values = thickness(points, points, MeshArrays(ball.points, ball.regular_faces, ball.points),
                       max_distance=3)
    np.testing.assert_allclose(values, 1.0, atol=1e-4)
    with pytest.raises(ValueError, match="point normals"):
        thickness(points, points, MeshArrays(ball.points, ball.regular_faces, None),
                  max_distance=3)


# ---------------------------------------------------------------------------
# height, position and ID maps
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def bumpy():
    """The normal-map bar's bumpy sphere (finer, so its facets are within the height bar)
    and its coarse atlas-mapped copy."""
    high = pv.Sphere(radius=1.0, theta_resolution=500, phi_resolution=500)
    u = _unit(np.asarray(high.points, np.float64))
    high.points = u * _bumps(u)[0][:, None]
    high.point_data["Normals"] = bumpy_normals(np.asarray(high.points, np.float64))
    low = pv.Sphere(radius=1.0, theta_resolution=32, phi_resolution=33)
    return low.texmap.atlas().texmap.tangents(), high


def test_height_lands_on_the_analytic_bumpy_surface(bumpy):
    low, high = bumpy
    size = 256
    image, mask, _ = low.texmap.bake_height(high, size=size, dtype="float32")
    raster = rasterize_uv(low.active_texture_coordinates, low.regular_faces, size)
    covered = (mask & TEXEL_COVERED) > 0
    points = texel_values(raster, low.regular_faces, low.points)[covered]
    normals = _unit(texel_values(raster, low.regular_faces, low.point_data["Normals"])[covered])
    heights = image[covered].astype(np.float64)
    assert np.abs(heights).max() > 0.04  # the bumps are there (DEPTH 0.06)
    gap = bumpy_radius_gap(points + heights[:, None] * normals)
    assert np.abs(gap).max() <= 1e-4  # of the radius, 1
    pixels, _, (lo, hi) = low.texmap.bake_height(high, size=size)
    assert pixels.dtype == np.uint16
    decoded = lo + pixels.astype(np.float64) / 65535 * (hi - lo)
    assert np.abs(decoded - image).max() <= (hi - lo) / 65535 / 2 + 1e-6


def test_a_height_bake_turned_into_a_normal_map_agrees_with_the_normal_bake(bumpy):
    low, high = bumpy
    heights, mask, value_range = low.texmap.bake_height(high, size=512)
    converted, _ = low.texmap.normal_map_from_height(heights, value_range=value_range,
                                                     dtype="float32")
    baked, _ = low.texmap.bake_normal_map(high, size=512, dtype="float32")
    covered = (mask & TEXEL_COVERED) > 0
    angles = np.degrees(np.arccos(np.clip((converted[covered] * baked[covered]).sum(-1), -1, 1)))
    assert angles.mean() <= 1.0, angles.mean()
    # the image-only conversion, blind to the facets' tilt and the charts' shear, is not
    texel = np.sqrt(4 * np.pi / covered.sum())  # the sphere's area over its texels
    plain = normal_map_from_height(value_range[0] + heights / 65535 * np.ptp(value_range),
                                   texel_size=texel, dtype="float32")
    worse = np.degrees(np.arccos(np.clip((plain[covered] * baked[covered]).sum(-1), -1, 1)))
    assert worse.mean() > 2 * angles.mean()


def test_height_normals_undo_any_affine_texture_mapping():
    """On a plane the displaced surface z = h(x, y) has the normal (-h_x, -h_y, 1), whatever
    the uv map's scale, shear and aspect: h = 0.3 x - 0.2 y under a sheared map."""
    points = np.array([[0.0, 0, 0], [3, 0, 0], [3, 2, 0], [0, 2, 0]])
    triangles = np.array([[0, 1, 2], [0, 2, 3]])
    shear = np.array([[0.25, 0.1], [0.05, 0.4]])  # uv = shear @ (x, y) + offset
    uv = points[:, :2] @ shear.T + [0.02, 0.03]
    low = MeshArrays(points, triangles, np.tile([0.0, 0, 1], (4, 1)),
                     np.tile([1.0, 0, 0], (4, 1)), np.ones(4))
    rows, cols = 96, 128
    raster = rasterize_uv(uv, triangles, (cols, rows), padding=2)
    xy = texel_values(raster, triangles, points)[..., :2]
    height = 0.3 * xy[..., 0] - 0.2 * xy[..., 1]
    from pvtexmap.bake import height_normals
    normals = height_normals(raster, uv, low, height, wrap="clamp")
    # tangent space: T along +u, B = N x T; in world terms the frame is (x, y, z) here
    expect = np.array([-0.3, 0.2, 1.0]) / np.linalg.norm([-0.3, 0.2, 1.0])
    covered = (raster.mask & TEXEL_COVERED) > 0
    inner = covered.copy()  # texels whose four neighbours are in the chart too
    for axis in (0, 1):
        inner &= np.roll(covered, 1, axis=axis) & np.roll(covered, -1, axis=axis)
    assert inner.sum() > 5000
    np.testing.assert_allclose(normals[inner], np.broadcast_to(expect, normals[inner].shape),
                               atol=1e-5)


def test_position_and_ids_are_the_texels_own():
    plane = pv.Plane(i_size=2, j_size=1, i_resolution=4, j_resolution=2).triangulate()
    plane = plane.texmap.planar()
    plane.cell_data["Material Ids"] = np.arange(plane.n_cells) % 3
    position, mask, _ = plane.texmap.bake_position(size=(64, 32), dtype="float32")
    raster = rasterize_uv(plane.active_texture_coordinates, plane.regular_faces, (64, 32))
    np.testing.assert_allclose(position, texel_values(raster, plane.regular_faces, plane.points),
                               atol=1e-6)
    ids, mask, value_range = plane.texmap.bake_ids(size=(64, 32), padding=0)
    assert ids.dtype == np.uint8 and value_range is None
    material = (np.arange(plane.n_cells) % 3)[raster.triangle]
    colours = [tuple(c) for c in np.unique(ids.reshape(-1, 3), axis=0)]
    assert len(colours) == 3
    for value in range(3):  # one colour per material, where its triangles are
        texels = ids[(material == value) & (raster.triangle >= 0)]
        assert len(np.unique(texels, axis=0)) == 1
    bare = plane.copy()
    bare.cell_data.clear()
    by_cell, _, _ = plane.texmap.bake_ids(size=(64, 32), padding=0, high=bare)
    assert len(np.unique(by_cell.reshape(-1, 3), axis=0)) == plane.n_cells  # the cell index


# ---------------------------------------------------------------------------
# curvature
# ---------------------------------------------------------------------------


def test_the_curvature_of_a_fine_sphere_is_one_over_its_radius():
    radius = 0.7
    ball = pv.Sphere(radius=radius, theta_resolution=200, phi_resolution=200)
    mapped = ball.texmap.spherical(up="z")
    image, mask, _ = mapped.texmap.bake_curvature(size=128, dtype="float32", padding=0)
    covered = (mask & TEXEL_COVERED) > 0
    error = np.abs(image[covered] * radius - 1)
    assert covered.sum() > 5000 and np.percentile(error, 99) <= 0.02
    gaussian, _, _ = mapped.texmap.bake_curvature(curvature="gaussian", size=128,
                                                  dtype="float32", padding=0)
    assert np.percentile(np.abs(gaussian[covered] * radius**2 - 1), 99) <= 0.02
    convexity, _, value_range = mapped.texmap.bake_curvature(curvature="convexity", size=128,
                                                             max_curvature=2 / radius)
    assert value_range == (0.0, 1.0)
    assert np.abs(convexity[covered].astype(float) / 65535 - 0.75).max() <= 0.01


def test_the_curvatures_of_a_torus_are_analytic():
    ring, tube = 1.0, 0.3
    torus = pv.ParametricTorus(ringradius=ring, crosssectionradius=tube).clean()
    torus = torus.compute_normals(auto_orient_normals=True).texmap.atlas()
    size = 256
    mean, mask, _ = torus.texmap.bake_curvature(size=size, dtype="float32", padding=0)
    gaussian, _, _ = torus.texmap.bake_curvature(curvature="gaussian", size=size,
                                                 dtype="float32", padding=0)
    position = torus.texmap.bake_position(size=size, dtype="float32", padding=0).image
    covered = (mask & TEXEL_COVERED) > 0
    p = position[covered].astype(np.float64)
    cos_v = (np.hypot(p[:, 0], p[:, 1]) - ring) / tube  # around the tube, 1 outside
    expect_mean = (ring + 2 * tube * cos_v) / (2 * tube * (ring + tube * cos_v))
    expect_gaussian = cos_v / (tube * (ring + tube * cos_v))
    assert covered.sum() > 20000
    assert np.percentile(np.abs(mean[covered] / expect_mean - 1), 95) <= 0.05
    assert np.percentile(np.abs(gaussian[covered] / expect_gaussian - 1), 95) <= 0.05
    assert (gaussian[covered][cos_v < -0.5] < 0).all()  # the saddles inside the ring


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, error, match", [
    ({"samples": 0}, ValueError, "samples must be between 1"),
    ({"max_distance": -1.0}, ValueError, "max_distance must be a finite number > 0"),
    ({"search_distance": -1.0}, ValueError, "search_distance must be"),
    ({"seed": -1}, ValueError, "seed must be between 0"),
    ({"dtype": "int8"}, ValueError, "dtype"),
    ({"curvature": "sharp"}, ValueError, "curvature"),
    ({"max_curvature": 0}, ValueError, "max_curvature"),
])
def test_bad_options_say_what_to_do(kwargs, error, match):
    mesh = pv.Sphere(theta_resolution=8, phi_resolution=8).texmap.atlas()
    bake = mesh.texmap.bake_curvature if "curvature" in " ".join(kwargs) else mesh.texmap.bake_ao
    with pytest.raises(error, match=match):
        bake(size=16, **kwargs)


def test_a_mesh_without_uvs_and_bad_arrays_are_refused():
    bare = pv.Sphere(theta_resolution=8, phi_resolution=8)
    bare.point_data.active_texture_coordinates_name = None
    for bake in ("bake_ao", "bake_thickness", "bake_position", "bake_ids", "bake_curvature"):
        with pytest.raises(ValueError, match="texture coordinates"):
            getattr(bare.texmap, bake)(size=16)
    with pytest.raises(ValueError, match="texture coordinates"):
        bare.texmap.bake_height(bare, size=16)
    mapped = bare.texmap.atlas()
    mapped.point_data["p"] = np.arange(mapped.n_points)
    with pytest.raises(ValueError, match="integer cell array"):
        mapped.texmap.bake_ids(size=16, array="p")
    with pytest.raises(ValueError, match="no array 'nothing'"):
        mapped.texmap.bake_ids(size=16, array="nothing")


def test_missed_texels_warn_naming_the_search_distance():
    low = pv.Sphere(theta_resolution=12, phi_resolution=12).texmap.atlas()
    far = pv.Sphere(center=(5, 0, 0))
    with pytest.warns(BakeWarning, match="search_distance"):
        result = low.texmap.bake_height(far, size=32)
    assert isinstance(result, BakedMap) and (result.mask & TEXEL_MISSED).any()


@pytest.mark.filterwarnings("ignore::pvtexmap.bake.BakeWarning")  # coarse meshes, 32 texels
def test_the_inputs_are_never_modified(unchanged):
    low = pv.Sphere(theta_resolution=12, phi_resolution=12).texmap.atlas()
    high = pv.Sphere(theta_resolution=30, phi_resolution=30)
    with unchanged(low), unchanged(high):
        for bake in ("bake_ao", "bake_thickness", "bake_position", "bake_ids", "bake_curvature"):
            getattr(low.texmap, bake)(high=high, size=32)
        low.texmap.bake_height(high, size=32)


def test_the_ops_are_the_accessors():
    assert ops.bake_ao.__name__ == "bake_ao"
    low = pv.Sphere(theta_resolution=12, phi_resolution=12).texmap.atlas()
    np.testing.assert_array_equal(ops.bake_ao(low, size=32, samples=8).image,
                                  low.texmap.bake_ao(size=32, samples=8).image)


def test_the_filters_keep_the_range_of_the_pixels_as_field_data():
    from vtkmodules.util.numpy_support import vtk_to_numpy

    from pvtexmap.filters import BakeHeight
    from pvtexmap.names import VALUE_RANGE
    low = pv.Sphere(theta_resolution=16, phi_resolution=16).texmap.atlas()
    high = pv.Sphere(theta_resolution=64, phi_resolution=64)
    alg = BakeHeight()
    alg.SetInputData(low)
    alg.SetHighData(high)
    alg.SetSize(32)
    alg.Update()
    expect = low.texmap.bake_height(high, size=32).range
    assert expect[0] < 0 < expect[1]  # the facets lie inside the fine sphere, and out
    field = alg.GetOutput().GetFieldData().GetArray(VALUE_RANGE)
    np.testing.assert_array_equal(vtk_to_numpy(field), expect)
    alg.SetDtype("float32")  # the heights themselves: no range
    alg.Update()
    assert alg.GetOutput().GetFieldData().GetArray(VALUE_RANGE) is None
