"""Baking into textures: the UV rasterizer, the ray engine, normal maps,
arrays and texture transfer, and their front ends."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from helpers import angle_deg, vtk_messages, vtk_quiet

from pvtexmap import ops, sample_texture, triangle_tangents
from pvtexmap.bake import (MAX_DISTANCE_FRACTION, BakeWarning, default_max_distance,
                           rasterize_uv, texel_values)
from pvtexmap.names import TEXEL_COVERED, TEXEL_MISSED, TEXEL_PADDING
from pvtexmap.textures import checker

# ---------------------------------------------------------------------------
# The round trip: a bumpy surface with analytic normals baked onto a coarse sphere
# ---------------------------------------------------------------------------

BUMPS, DEPTH = 6.0, 0.06  # r(u) = 1 + DEPTH sin(BUMPS u_x) sin(BUMPS u_y) sin(BUMPS u_z)


def _bumps(u):
    s, c = np.sin(BUMPS * u), np.cos(BUMPS * u)
    grad = BUMPS * np.column_stack([c[:, 0] * s[:, 1] * s[:, 2], s[:, 0] * c[:, 1] * s[:, 2],
                                    s[:, 0] * s[:, 1] * c[:, 2]])
    return 1.0 + DEPTH * s[:, 0] * s[:, 1] * s[:, 2], DEPTH * grad


def _unit(v):
    return v / np.linalg.norm(v, axis=1)[:, None]


def bumpy_normals(x):
    """The analytic unit normal of the surface |x| = r(x / |x|) at (or off) it."""
    u = _unit(x)
    grad = _bumps(u)[1]
    tangential = grad - (grad * u).sum(axis=1)[:, None] * u
    return _unit(u - tangential / np.linalg.norm(x, axis=1)[:, None])


def bumpy_radius_gap(x):
    return np.linalg.norm(x, axis=1) - _bumps(_unit(x))[0]


@pytest.fixture(scope="module")
def meshes():
    high = pv.Sphere(radius=1.0, theta_resolution=388, phi_resolution=388)  # 300k triangles
    u = _unit(np.asarray(high.points, np.float64))
    high.points = u * _bumps(u)[0][:, None]
    high.point_data["Normals"] = bumpy_normals(np.asarray(high.points, np.float64))
    low = pv.Sphere(radius=1.0, theta_resolution=32, phi_resolution=33)  # 2k triangles
    return low.texmap.atlas().texmap.tangents(), high


def surface_samples(mesh, n, seed=0):
    """Random points of a mesh (uniform by area) and their interpolated attributes."""
    rng = np.random.default_rng(seed)
    tri = mesh.regular_faces
    p = np.asarray(mesh.points, np.float64)
    edges = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    area = np.linalg.norm(edges, axis=1)
    faces = rng.choice(len(tri), n, p=area / area.sum())
    r = rng.random((n, 2))
    r[r.sum(axis=1) > 1] = 1 - r[r.sum(axis=1) > 1]
    b = np.column_stack([1 - r.sum(axis=1), r])

    def lerp(values):
        values = np.asarray(values, np.float64).reshape(len(p), -1)
        return (b[:, :, None] * values[tri[faces]]).sum(axis=1)

    return faces, b, lerp


@pytest.fixture(scope="module")
def oracle(meshes):
    """Random points of the coarse mesh, their MikkTSpace frames and uv, and the true
    normal where the ray along the interpolated normal meets the analytic surface
    (found by bisection, independently of the ray engine)."""
    low, _ = meshes
    faces, b, lerp = surface_samples(low, 100_000)
    points, normals = lerp(low.points), lerp(low.point_data["Normals"])
    tangents, uv = lerp(low.point_data["Tangents"]), lerp(low.active_texture_coordinates)
    w = np.where(lerp(low.point_data["Tangent Handedness"])[:, 0] < 0, -1.0, 1.0)
    d = _unit(normals)
    lo, hi = np.full(len(d), -0.2), np.full(len(d), 0.2)
    side = np.sign(bumpy_radius_gap(points + lo[:, None] * d))
    assert (side != np.sign(bumpy_radius_gap(points + hi[:, None] * d))).all()
    for _ in range(48):
        mid = (lo + hi) / 2
        same = np.sign(bumpy_radius_gap(points + mid[:, None] * d)) == side
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    true = bumpy_normals(points + ((lo + hi) / 2)[:, None] * d)
    return dict(faces=faces, b=b, lerp=lerp, normals=normals, tangents=tangents, w=w, uv=uv,
                true=true)


@pytest.fixture(scope="module")
def baked(meshes):
    low, high = meshes
    return {dtype: low.texmap.bake_normal_map(high, size=1024, dtype=dtype)
            for dtype in ("uint8", "uint16", "float32")}


def decode_errors(image, oracle, *, tangents=None, flip_green=False, flip_rows=False):
    """Angles (degrees) between the map decoded like a MikkTSpace pixel shader (bilinear
    at texel centres, T and N interpolated and not normalized, B = w cross(N, T)) and
    the true normals."""
    if flip_rows:
        image = image[::-1]
    c = sample_texture(image, oracle["uv"])
    if image.dtype.kind == "u":
        c = c / np.iinfo(image.dtype).max * 2 - 1
    if flip_green:
        c[:, 1] = -c[:, 1]
    t = oracle["tangents"] if tangents is None else tangents
    n = oracle["normals"]
    b = oracle["w"][:, None] * np.cross(n, t)
    return angle_deg(c[:, :1] * t + c[:, 1:2] * b + c[:, 2:3] * n, oracle["true"])


BARS = {"uint8": (0.15, 0.35), "uint16": (0.02, 0.06), "float32": (0.02, 0.06)}


@pytest.mark.parametrize("dtype", BARS)
def test_round_trip_meets_the_bar(baked, oracle, dtype):
    image, mask = baked[dtype]
    assert image.shape == (1024, 1024, 3) and image.dtype == np.dtype(dtype)
    assert not (mask & TEXEL_MISSED).any()
    errors = decode_errors(image, oracle)
    mean_bar, p99_bar = BARS[dtype]
    assert errors.mean() <= mean_bar, errors.mean()
    assert np.percentile(errors, 99) <= p99_bar, np.percentile(errors, 99)


def test_the_surface_really_tilts_the_normals(oracle):
    # without real tilts a flipped green would pass too
    tilt = angle_deg(oracle["normals"], oracle["true"])
    assert tilt.mean() > 3 and tilt.max() > 7


def test_the_round_trip_can_tell_wrong_decoders(baked, oracle, meshes):
    image = baked["uint16"].image
    mean_bar, p99_bar = BARS["uint16"]

    def fails(errors):  # the round-trip test fails when either bar is missed
        return errors.mean() > mean_bar or np.percentile(errors, 99) > p99_bar

    assert fails(decode_errors(image, oracle, flip_green=True))
    assert fails(decode_errors(image, oracle, flip_rows=True))
    # frames that are not MikkTSpace's: VTK's own per-point tangents ...
    from vtkmodules.vtkFiltersCore import vtkPolyDataTangents

    from vtkmodules.util.numpy_support import vtk_to_numpy

    low, _ = meshes
    plain = low.copy()
    for name in ("Tangents", "Bitangents", "Tangent Handedness"):
        plain.point_data.remove(name)
    alg = vtkPolyDataTangents()
    alg.SetInputData(plain)
    alg.Update()
    vtk_tangents = oracle["lerp"](vtk_to_numpy(alg.GetOutput().GetPointData().GetTangents()))
    assert fails(decode_errors(image, oracle, tangents=vtk_tangents))
    # ... and the UV-delta formula's per-triangle tangents, not averaged over the points
    per_face, _ = triangle_tangents(low.points, low.regular_faces, low.active_texture_coordinates)
    assert fails(decode_errors(image, oracle, tangents=_unit(per_face[oracle["faces"]])))


def test_the_gpu_helpers_shader_decodes_the_map_within_the_bar(baked, oracle):
    # plotting.add_normal_mapped_mesh normalizes N and Gram-Schmidts T per pixel (a
    # MikkTSpace shader does neither); on this mesh that stays within the 16-bit bar
    image = baked["uint16"].image
    c = sample_texture(image, oracle["uv"]) / 65535 * 2 - 1
    n = _unit(oracle["normals"])
    t = _unit(oracle["tangents"] - (oracle["tangents"] * n).sum(axis=1)[:, None] * n)
    b = oracle["w"][:, None] * np.cross(n, t)
    errors = angle_deg(c[:, :1] * t + c[:, 1:2] * b + c[:, 2:3] * n, oracle["true"])
    assert errors.mean() <= BARS["uint16"][0] and np.percentile(errors, 99) <= BARS["uint16"][1]


def test_no_texel_of_a_chart_is_left_unpadded(baked):
    mask = baked["uint8"].mask
    covered = (mask & TEXEL_COVERED) > 0
    reach = covered.copy()
    for _ in range(4):  # 8-connected rings, wrapping as the rasterizer does
        grown = reach.copy()
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                grown |= np.roll(np.roll(reach, dr, axis=0), dc, axis=1)
        reach = grown
    assert ((mask & TEXEL_PADDING) > 0).sum() > 0
    np.testing.assert_array_equal(mask > 0, reach)  # every texel within 4, and no other
    image = baked["uint8"].image
    flat = (image == (128, 128, 255)).all(axis=2)
    assert not flat[reach].all() and flat[~reach].all()


def test_directx_flips_green_and_object_space_holds_the_high_normals(meshes, baked, oracle):
    low, high = meshes
    opengl = baked["uint16"].image
    directx, _ = low.texmap.bake_normal_map(high, size=1024, dtype="uint16", convention="directx")
    np.testing.assert_array_equal(directx[..., [0, 2]], opengl[..., [0, 2]])
    # round((1 - y) / 2 * 65535) and 65535 - round((1 + y) / 2 * 65535) differ at halves
    assert np.abs(directx[..., 1].astype(int) + opengl[..., 1] - 65535).max() == 1
    vectors = baked["float32"].image
    flipped, _ = low.texmap.bake_normal_map(high, size=1024, dtype="float32", convention="directx")
    np.testing.assert_array_equal(flipped * [1, -1, 1], vectors)
    world, _ = low.texmap.bake_normal_map(high, size=1024, dtype="float32", space="object")
    errors = angle_deg(sample_texture(world, oracle["uv"]), oracle["true"])
    assert errors.mean() < 0.02


def test_misses_warn_hold_the_flat_normal_and_are_flagged():
    low = pv.Plane(i_resolution=4, j_resolution=4).triangulate().texmap.planar()
    high = pv.Plane(i_size=0.5, j_size=0.5).triangulate().translate((0, 0, 0.1))
    with pytest.warns(BakeWarning, match=r"\d+ texel\(s\) found no surface"):
        image, mask = low.texmap.bake_normal_map(high, size=32, max_distance=0.2)
    missed = (mask & TEXEL_MISSED) > 0
    assert 0 < missed.sum() < mask.size
    assert (image[missed] == (128, 128, 255)).all()
    with pytest.warns(BakeWarning):  # 0.1 away: out of reach
        _, mask = low.texmap.bake_normal_map(high, size=32, max_distance=0.05)
    assert ((mask & TEXEL_MISSED) > 0).all()
    _, mask = low.texmap.bake_normal_map(low, size=32)  # itself: every texel hits
    assert not (mask & TEXEL_MISSED).any()


def test_default_max_distance_is_a_fraction_of_the_diagonal():
    assert MAX_DISTANCE_FRACTION == 0.05
    assert default_max_distance([[0, 0, 0], [3, 4, 12.0]]) == pytest.approx(0.65)


# ---------------------------------------------------------------------------
# The rasterizer and the ray engine against brute force
# ---------------------------------------------------------------------------


def _texel_centres(width, height):
    cols, rows = np.meshgrid(np.arange(width), np.arange(height))
    return np.stack([(cols + 0.5) / width, 1 - (rows + 0.5) / height], axis=-1)


def test_rasterizer_puts_barycentrics_at_texel_centres():
    mesh = pv.Sphere(theta_resolution=12, phi_resolution=10).texmap.atlas()
    uv, tri = mesh.active_texture_coordinates.astype(np.float64), mesh.regular_faces
    raster = rasterize_uv(uv, tri, (96, 64), padding=0)
    inside = raster.triangle >= 0
    corners = uv[tri[raster.triangle[inside]]]
    at = (raster.barycentric[inside][:, :, None] * corners).sum(axis=1)
    np.testing.assert_allclose(at, _texel_centres(96, 64)[inside], atol=1e-12)
    assert (raster.barycentric[inside] >= -1e-12).all()
    # brute force: a texel is empty only when its centre is in no triangle
    centres = _texel_centres(96, 64)[~inside]
    a, b, c = (uv[tri[:, k]] for k in range(3))

    def cross(p, q, r):
        return ((q[:, 0] - p[:, 0]) * (r[..., 1] - p[:, 1])
                - (q[:, 1] - p[:, 1]) * (r[..., 0] - p[:, 0]))

    x = centres[:, None, :]
    e = np.stack([cross(b, c, x), cross(c, a, x), cross(a, b, x)])
    sign = np.sign(cross(a, b, c[None]))
    assert not ((e * sign >= 0).all(axis=0)).any()
    np.testing.assert_array_equal(raster.mask, np.where(inside, TEXEL_COVERED, 0))


def test_rasterizer_leaves_no_crack_on_shared_edges_and_wraps_past_the_edge():
    plane = pv.Plane(i_resolution=7, j_resolution=5).triangulate().texmap.planar()
    raster = rasterize_uv(plane.active_texture_coordinates, plane.regular_faces, 61, padding=0)
    assert (raster.triangle >= 0).all()  # every centre, also those on diagonals
    # a triangle past u = 1 covers the texels at u near 0 (texture coordinates repeat)
    uv = np.array([[0.9, 0.1], [1.2, 0.1], [0.9, 0.4]])
    shifted = rasterize_uv(uv, [[0, 1, 2]], 20, padding=0)
    direct = rasterize_uv(uv - [1, 0], [[0, 1, 2]], 20, padding=0)
    np.testing.assert_array_equal(shifted.triangle, direct.triangle)
    assert (shifted.triangle[:, :3] >= 0).any() and (shifted.triangle[:, -2:] >= 0).any()


def test_padding_extrapolates_point_values_linearly():
    # a linear field stays linear across the padding (what bilinear lookups read)
    uv = np.array([[0.3, 0.3], [0.7, 0.3], [0.5, 0.7]])
    raster = rasterize_uv(uv, [[0, 1, 2]], 64, padding=3)
    field = uv[:, 0] * 2 - uv[:, 1]
    values = texel_values(raster, [[0, 1, 2]], field)[..., 0]
    padded = (raster.mask & TEXEL_PADDING) > 0
    centres = _texel_centres(64, 64)
    np.testing.assert_allclose(values[padded], centres[padded] @ [2, -1], atol=1e-12)


def test_bakes_are_the_same_on_one_and_two_threads(on_one_and_two_threads, tmp_path):
    # the tangents' float32 fast pass sums in thread order, so both bake one mesh's frames
    low = pv.Sphere(theta_resolution=20, phi_resolution=20).texmap.atlas().texmap.tangents()
    low.save(tmp_path / "low.vtp")
    one, two = on_one_and_two_threads(
        "import numpy as np, pyvista as pv\n"
        f"low = pv.read({str(tmp_path / 'low.vtp')!r})\n"
        "high = pv.Sphere(theta_resolution=90, phi_resolution=90).scale((1, 0.9, 1))\n"
        "img, mask = low.texmap.bake_normal_map(high, size=200, dtype='float32')\n"
        "np.savez(OUT, img=img, mask=mask)\n")
    np.testing.assert_array_equal(one["img"], two["img"])
    np.testing.assert_array_equal(one["mask"], two["mask"])


# ---------------------------------------------------------------------------
# Arrays and texture transfer
# ---------------------------------------------------------------------------


def test_linear_field_on_a_planar_plane_is_exact_to_float32_rounding():
    plane = pv.Plane(i_size=2, j_size=1, i_resolution=9, j_resolution=6).triangulate()
    plane = plane.texmap.planar()
    x, y = plane.points[:, 0].astype(np.float64), plane.points[:, 1].astype(np.float64)
    plane["field"] = (3.0 * x - 5.0 * y + 7.0).astype(np.float32)
    images, mask = plane.texmap.bake(arrays=["field"], size=(128, 96))
    image = images["field"]
    assert image.shape == (96, 128) and image.dtype == np.float32
    assert (mask == TEXEL_COVERED).all()
    uv = _texel_centres(128, 96)
    expect = 3.0 * (uv[..., 0] * 2 - 1) - 5.0 * (uv[..., 1] - 0.5) + 7.0  # the plane's map
    scale = np.abs(expect).max()
    assert np.abs(image - expect).max() <= 4 * np.finfo(np.float32).eps * scale


def test_cell_data_is_constant_per_triangle():
    mesh = pv.Sphere(theta_resolution=10, phi_resolution=8).texmap.atlas()
    mesh.cell_data["id"] = np.arange(mesh.n_cells, dtype=np.int32) * 3
    images, mask = mesh.texmap.bake(arrays="id", size=128, padding=2)
    raster = rasterize_uv(mesh.active_texture_coordinates, mesh.regular_faces, 128, padding=2)
    filled = raster.triangle >= 0
    np.testing.assert_array_equal(images["id"][filled], raster.triangle[filled] * 3)
    assert images["id"].dtype == np.int32 and (images["id"][~filled] == 0).all()
    np.testing.assert_array_equal(mask, raster.mask)


def test_bake_from_a_source_mesh_and_a_point_cloud():
    target = pv.Sphere(theta_resolution=16, phi_resolution=16).texmap.atlas()
    source = pv.Sphere(theta_resolution=60, phi_resolution=60)
    source["height"] = source.points[:, 1]
    images, mask = target.texmap.bake(source=source, arrays="height", size=128)
    raster = rasterize_uv(target.active_texture_coordinates, target.regular_faces, 128)
    where = texel_values(raster, target.regular_faces, target.points)
    filled = raster.triangle >= 0
    # the nearest source point of each texel's point has about its height
    assert np.abs(images["height"][filled] - where[filled][:, 1]).max() < 0.02
    cloud = pv.PolyData(source.points.copy())
    cloud["height"] = source.points[:, 1]
    from_cloud, _ = target.texmap.bake(source=cloud, arrays="height", size=128)
    assert np.abs(from_cloud["height"][filled] - where[filled][:, 1]).max() < 0.04
    far = source.translate((0, 0, 5))
    with pytest.warns(BakeWarning):
        _, mask = target.texmap.bake(source=far, arrays="height", size=32, max_distance=1.0)
    assert ((mask & TEXEL_MISSED) > 0).sum() == (mask > 0).sum()


def test_cmap_bakes_a_scalar_to_rgb():
    plane = pv.Plane(i_resolution=4, j_resolution=4).triangulate().texmap.planar()
    plane["x"] = plane.points[:, 0]
    images, _ = plane.texmap.bake(arrays="x", size=(64, 8), cmap="viridis")
    rgb = images["x"]
    assert rgb.shape == (8, 64, 3) and rgb.dtype == np.uint8
    from matplotlib import colormaps

    # x runs from -0.5 to 0.5 with u, so the texel centres' u is where the map is read
    u = (np.arange(64) + 0.5) / 64
    np.testing.assert_array_equal(rgb[3], np.rint(colormaps["viridis"](u)[:, :3] * 255))
    grey, _ = plane.texmap.bake(arrays="x", size=(64, 8), cmap="gray", clim=(-1, 1))
    assert grey["x"][0, 0, 0] > 50 and grey["x"][0, -1, 0] < 200  # x in +-0.5 of +-1


def test_transfer_texture_from_spherical_uvs_to_an_atlas_keeps_the_colours():
    sphere = pv.Sphere(theta_resolution=48, phi_resolution=48)
    spherical = sphere.texmap.spherical()
    u, v = np.meshgrid((np.arange(512) + 0.5) / 512, 1 - (np.arange(256) + 0.5) / 256)
    # smooth on the sphere: periodic in u, and independent of u at the poles
    ring = np.sin(np.pi * v)
    smooth = np.stack([127.5 + 120 * ring * np.sin(2 * np.pi * u),
                       127.5 + 120 * np.cos(np.pi * v),
                       127.5 + 120 * ring * np.cos(2 * np.pi * u)], axis=-1)
    smooth = np.rint(smooth).astype(np.uint8)
    original = spherical.texmap.sample(smooth)["Texture Colors"].astype(np.float64)
    # the same surface unwrapped again, with gutters between the charts so a bilinear
    # lookup at a chart's edge reads that chart's padding, not a neighbour's texels
    atlas = spherical.texmap.atlas(padding=4, resolution=1024)
    image, mask = atlas.texmap.transfer_texture(spherical, smooth, size=1024)
    assert image.dtype == np.uint8 and image.shape == (1024, 1024, 3)
    moved = atlas.texmap.sample(image)["Texture Colors"].astype(np.float64)
    ids = atlas["vtkOriginalPointIds"]
    # the atlas keeps the spherical mesh's points (and their colours) as originals
    error = np.abs(moved - original[ids])
    assert error.mean() < 0.6 and error.max() <= 3, (error.mean(), error.max())


# ---------------------------------------------------------------------------
# Front ends, bad input, the input left alone
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def small():
    low = pv.Sphere(theta_resolution=16, phi_resolution=16).texmap.atlas()
    high = pv.Sphere(theta_resolution=64, phi_resolution=64).scale((1, 0.95, 1))
    return low, high


def test_filters_give_what_the_accessor_gives(small):
    from pvtexmap.filters import BakeArrays, BakeNormalMap
    from pvtexmap.imagedata import read_image

    low, high = small
    want, want_mask = low.texmap.bake_normal_map(high, size=(96, 64), dtype="uint16")
    alg = BakeNormalMap()
    alg.SetInputData(low)
    alg.SetHighData(high)
    alg.SetSize(96, 64)
    alg.SetDtype("uint16")
    assert alg.GetSize() == (96, 64) and alg.GetDtype() == "uint16"
    alg.Update()
    out = alg.GetOutput()
    assert out.GetDimensions() == (96, 64, 1)
    np.testing.assert_array_equal(read_image(out), want)
    mask = pv.wrap(out).point_data["Bake Mask"].reshape(64, 96)[::-1]
    np.testing.assert_array_equal(mask, want_mask)
    low = low.copy()
    low["x"] = low.points[:, 0]
    images, _ = low.texmap.bake(arrays="x", size=32)
    bake = BakeArrays()
    bake.SetInputData(low)
    bake.SetArrays("x")
    bake.SetSize(32)
    bake.Update()
    np.testing.assert_array_equal(read_image(bake.GetOutput())[..., 0], images["x"])


def test_filter_errors_and_warnings_go_through_vtk(small):
    from pvtexmap.filters import BakeNormalMap

    low, high = small
    alg = BakeNormalMap()
    errors, warnings = vtk_messages(alg, "ErrorEvent"), vtk_messages(alg, "WarningEvent")
    alg.SetInputData(pv.Sphere())  # no texture coordinates
    alg.SetHighData(high)
    with vtk_quiet():
        alg.Update()
    assert (len(errors), len(warnings)) == (1, 0)
    alg.SetInputData(low)
    alg.SetMaxDistance(1e-6)
    alg.SetSize(16)
    alg.Update()
    assert alg.GetOutput().GetDimensions() == (16, 16, 1)
    assert (len(errors), len(warnings)) == (1, 1)


def test_cli_writes_8_and_16_bit_pngs(small, tmp_path, capsys):
    from pvtexmap import cli
    from pvtexmap.imagedata import read_image

    low, high = small
    low.save(tmp_path / "low.vtp")
    high_copy = high.copy()
    high_copy["y"] = high_copy.points[:, 1]
    high_copy.save(tmp_path / "high.vtp")
    cli.main(["bake", "normal-map", str(tmp_path / "low.vtp"), str(tmp_path / "high.vtp"),
              str(tmp_path / "n16.png"), "--size", "64", "--dtype", "uint16"])
    assert "16-bit" in capsys.readouterr().out
    want, _ = pv.read(tmp_path / "low.vtp").texmap.bake_normal_map(
        pv.read(tmp_path / "high.vtp"), size=64, dtype="uint16")
    np.testing.assert_array_equal(read_image(tmp_path / "n16.png"), want)
    cli.main(["bake", "arrays", str(tmp_path / "low.vtp"), str(tmp_path / "y.png"),
              "--arrays", "y", "--source", str(tmp_path / "high.vtp"), "--cmap", "viridis",
              "--size", "32"])
    colours = read_image(tmp_path / "y.png")
    assert colours.shape == (32, 32, 3) and colours.dtype == np.uint8 and np.ptp(colours) > 100
    # a float array without a colour map: grey over the baked range, 16 bits
    cli.main(["bake", "arrays", str(tmp_path / "low.vtp"), str(tmp_path / "g.png"),
              "--arrays", "y", "--source", str(tmp_path / "high.vtp"), "--dtype", "uint16",
              "--size", "32"])
    grey = read_image(tmp_path / "g.png")
    assert grey.dtype == np.uint16 and grey.min() == 0 and grey.max() == 65535
    with pytest.raises(SystemExit):
        cli.main(["bake", "arrays", str(tmp_path / "low.vtp"), str(tmp_path / "x.png"),
                  "--arrays", "nothing"])
    assert "has no array 'nothing'" in capsys.readouterr().err


def test_png_writer_refuses_what_a_png_cannot_hold(tmp_path):
    from pvtexmap.imagedata import read_image, write_image

    with pytest.raises(TypeError, match="uint8 or uint16"):
        write_image(np.zeros((4, 4, 3), np.float32), tmp_path / "f.png")
    with pytest.raises(ValueError, match="1 to 4 channels"):
        write_image(np.zeros((4, 4, 5), np.uint8), tmp_path / "five.png")
    with pytest.raises(ValueError, match="cannot write"):
        write_image(np.zeros((4, 4), np.uint8), tmp_path / "missing" / "dir.png")
    image = np.arange(24, dtype=np.uint8).reshape(2, 4, 3)
    write_image(image, tmp_path / "rgb.png")
    np.testing.assert_array_equal(read_image(tmp_path / "rgb.png"), image)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(size=0), ValueError, "between 1 and"),
    (dict(size=2.5), TypeError, "an int or a .width, height. pair"),
    (dict(size=(64, 2.5)), TypeError, "whole numbers of texels"),
    (dict(size=(64, 64, 64)), TypeError, "int or a .width, height. pair"),
    (dict(dtype="int8"), ValueError, "use one of 'uint8', 'uint16', 'float32'"),
    (dict(space="world"), ValueError, "use one of 'tangent', 'object'"),
    (dict(convention="metal"), ValueError, "use one of 'opengl', 'directx'"),
    (dict(max_distance=-1), ValueError, "finite number > 0"),
    (dict(max_distance="far"), TypeError, "must be a number"),
    (dict(padding=-1), ValueError, "padding must be between 0 and 254"),
    (dict(padding=True), TypeError, "padding must be an int"),
])
def test_bad_options_say_what_to_do(small, kwargs, error, match):
    low, high = small
    with pytest.raises(error, match=match):
        low.texmap.bake_normal_map(high, **{"size": 32, **kwargs})


def test_bad_meshes_and_arrays_say_what_to_do(small):
    low, high = small
    with pytest.raises(ValueError, match=r"texmap.spherical\(\)"):
        pv.Sphere().texmap.bake_normal_map(high)
    with pytest.raises(TypeError, match=r"extract_surface\(\)"):
        low.texmap.bake_normal_map(pv.ImageData(dimensions=(3, 3, 3)))
    with pytest.raises(ValueError, match="no polygons"):
        low.texmap.bake_normal_map(pv.PolyData(np.random.rand(5, 3)))
    with pytest.raises(ValueError, match="no array 'missing'"):
        low.texmap.bake(arrays=["missing"])
    with pytest.raises(ValueError, match="no active scalars; name the arrays"):
        pv.Sphere().texmap.atlas().texmap.bake()
    bad = low.copy()
    bad["nan"] = np.where(np.arange(bad.n_points) == 3, np.nan, 1.0)
    with pytest.raises(ValueError, match="NaN or infinite values; fill them"):
        bad.texmap.bake(arrays="nan")
    bad["vec"] = np.ones((bad.n_points, 3))
    with pytest.raises(ValueError, match="cmap colours a scalar array"):
        bad.texmap.bake(arrays="vec", cmap="viridis")
    with pytest.raises(ValueError, match="unknown colour map"):
        bad.texmap.bake(arrays="vec", cmap="no-such-map")
    with pytest.raises(ValueError, match="give a source too"):
        bad.texmap.bake(arrays="vec", max_distance=1)
    with pytest.raises(ValueError, match="source: mesh has no texture coordinates"):
        low.texmap.transfer_texture(pv.Sphere(), checker(8, 8))
    with pytest.raises(TypeError, match="image file path"):
        low.texmap.transfer_texture(low, 42)
    wide = pv.Plane(i_resolution=1, j_resolution=1).triangulate().texmap.planar()
    wide.active_texture_coordinates = wide.active_texture_coordinates * 3
    with pytest.raises(ValueError, match="span more than the whole texture"):
        wide.texmap.bake_normal_map(wide)
    nan_uv = low.copy()
    nan_uv.active_texture_coordinates[0] = np.nan
    with pytest.raises(ValueError, match="NaN or infinite"):
        nan_uv.texmap.bake_normal_map(high)


def test_the_input_meshes_are_never_modified(small):
    low, high = small
    low = low.copy()
    low["x"] = low.points[:, 0]
    before = [m.copy(deep=True) for m in (low, high)]
    low.texmap.bake_normal_map(high, size=32)
    low.texmap.bake(arrays="x", size=32, source=None)
    low.texmap.bake(arrays="Normals", size=32, source=high)
    low.texmap.transfer_texture(low, checker(16, 16), size=32)
    for mesh, copy in zip((low, high), before):
        assert mesh == copy
        assert set(mesh.point_data) == set(copy.point_data)


def test_the_ops_front_ends_are_in_step():
    from pvtexmap import cli, filters
    from pvtexmap.accessor import TexmapAccessor

    for name in ("bake_normal_map", "bake", "transfer_texture"):
        assert callable(getattr(ops, name)) and callable(getattr(TexmapAccessor, name))
    for name in ("BakeNormalMap", "BakeArrays", "TransferTexture"):
        assert name in filters.__all__
    assert {"normal-map", "arrays", "transfer-texture"} <= set(cli.app["bake"])
