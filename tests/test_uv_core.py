"""Core projections and the seam splitter on analytic inputs (numpy only)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import spherical_formula
from hypothesis import given, settings
from hypothesis import strategies as st
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkFiltersTexture import vtkTextureMapToPlane

from pvtexmap import (
    cube_uv,
    cylindrical_uv,
    planar_uv,
    spherical_uv,
    split_points,
    split_seams,
    wrap_corners,
)
from pvtexmap._checks import as_flag, as_uv
from pvtexmap.seams import split_corners, unique_rows


def random_directions(n, seed=0):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


# --- planar ---------------------------------------------------------------


def test_planar_seed_example_exact():
    square = np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]])
    pts = np.vstack([square, [[0.4, -0.25, 0.0]]])
    uv = planar_uv(pts)
    assert uv.dtype == np.float32
    assert uv[-1].tolist() == np.float32([0.9, 0.25]).tolist()
    np.testing.assert_array_equal(uv[:4], np.float32([[0, 0], [1, 0], [1, 1], [0, 1]]))


def test_planar_fit_tilted_plane_axes():
    # A plane y = 0 (normal +y): u follows x (tie x/z -> x), v = cross(+y, x) = -z.
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(-2, 3, 200), np.zeros(200), rng.uniform(-1, 1, 200)])
    uv = planar_uv(pts)
    x, z = pts[:, 0], -pts[:, 2]
    expected = np.column_stack([(x - x.min()) / np.ptp(x), (z - z.min()) / np.ptp(z)])
    np.testing.assert_allclose(uv, expected, atol=1e-6)


def test_planar_normal_oriented_by_point_normals():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 2, 0], [0, 2, 0]])
    up = planar_uv(pts, normals=np.tile([0.0, 0, 1], (4, 1)))
    down = planar_uv(pts, normals=np.tile([0.0, 0, -1], (4, 1)))
    np.testing.assert_allclose(up, [[0, 0], [1, 0], [1, 1], [0, 1]], atol=1e-7)
    # normal -z: u = x, v = cross(-z, x) = -y
    np.testing.assert_allclose(down, [[0, 1], [1, 1], [1, 0], [0, 0]], atol=1e-7)


def test_planar_u_prefers_largest_projected_axis():
    # A plane tilted about x: the normal leans toward z, so y projects less than x.
    t = np.deg2rad(30)
    normal = np.array([0.0, -np.sin(t), np.cos(t)])
    e1 = np.array([1.0, 0, 0])
    e2 = np.cross(normal, e1)
    rng = np.random.default_rng(2)
    a, b = rng.uniform(-1, 1, (2, 100))
    pts = a[:, None] * e1 + b[:, None] * e2
    uv = planar_uv(pts)
    np.testing.assert_allclose(uv[:, 0], (a - a.min()) / np.ptp(a), atol=1e-6)
    np.testing.assert_allclose(uv[:, 1], (b - b.min()) / np.ptp(b), atol=1e-6)


def test_planar_explicit_plane_matches_vtk():
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(50, 3))
    origin, p1, p2 = (0.1, -0.2, 0.3), (1.5, 0.2, 0.1), (0.0, 1.0, 1.2)
    poly = vtkPolyData()
    vpts = vtkPoints()
    vpts.SetData(numpy_to_vtk(pts, deep=1))
    poly.SetPoints(vpts)
    vtk_filter = vtkTextureMapToPlane()
    vtk_filter.SetInputData(poly)
    vtk_filter.SetOrigin(origin)
    vtk_filter.SetPoint1(p1)
    vtk_filter.SetPoint2(p2)
    vtk_filter.AutomaticPlaneGenerationOff()
    vtk_filter.Update()
    expected = vtk_to_numpy(vtk_filter.GetOutput().GetPointData().GetTCoords())
    uv = planar_uv(pts, origin=origin, point_u=p1, point_v=p2)
    np.testing.assert_allclose(uv, expected, atol=1e-6)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(origin=(0, 0, 0)), "all of origin, point_u and point_v"),
        (dict(origin=(0, 0, 0), point_u=(0, 0, 0), point_v=(0, 1, 0)), "must differ"),
        (dict(origin=(0, 0, 0), point_u=(1, 0, 0), point_v=(2, 0, 0)), "collinear"),
    ],
)
def test_planar_bad_plane(kwargs, match):
    with pytest.raises(ValueError, match=match):
        planar_uv(np.eye(3), **kwargs)


def test_planar_collinear_points():
    with pytest.raises(ValueError, match="collinear"):
        planar_uv(np.column_stack([np.arange(5.0), np.zeros(5), np.zeros(5)]))


# --- spherical / cylindrical ----------------------------------------------


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_spherical_is_seed_formula(dtype):
    d = random_directions(2000)
    pts = (3.0 * d + [1.0, -2.0, 0.5]).astype(dtype)
    uv, pole = spherical_uv(pts, center=(1.0, -2.0, 0.5))
    tol = 1e-6 if dtype == np.float64 else 2e-5
    np.testing.assert_allclose(uv, spherical_formula(d), atol=tol)
    assert not pole.any()


def test_spherical_up_rotates_frame():
    d = random_directions(500, seed=4)
    # up = +z: the frame whose up axis is z; a rotation about x by -90 deg maps z to y.
    rot = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # rows: x, up=z, z'=-y
    uv, _ = spherical_uv(d, center=(0, 0, 0), up=(0, 0, 1))
    np.testing.assert_allclose(uv, spherical_formula(d @ rot.T), atol=1e-6)
    top, pole = spherical_uv(np.array([[0.0, 0, 5]]), center=(0, 0, 0), up=(0, 0, 2))
    assert top[0, 1] == 1.0 and pole[0]


def test_spherical_default_center_is_the_mean_of_the_points():
    # points alone have no area to weigh them by (a mesh's mappings take its centroid)
    d = random_directions(300, seed=5)
    pts = np.vstack([d, [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]])
    mean = pts.mean(axis=0)
    assert np.abs(mean).max() > 0.01  # not the bounding box's centre: the test can fail
    uv, _ = spherical_uv(pts + 10.0)
    d = (pts - mean) / np.linalg.norm(pts - mean, axis=1, keepdims=True)
    np.testing.assert_allclose(uv, spherical_formula(d), atol=2e-6)


@pytest.mark.parametrize("bad", [(0, 0, 0), (np.nan, 1, 0)])
def test_spherical_bad_up(bad):
    with pytest.raises(ValueError, match="up"):
        spherical_uv(np.eye(3), up=bad)


def test_spherical_point_at_center_is_on_the_axis():
    # no direction: like a pole its u is left to the triangles (wrap_corners), v = 0.5
    uv, on_axis = spherical_uv(np.array([[0.0, 0, 0], [1, 0, 0]]), center=(0, 0, 0))
    assert on_axis.tolist() == [True, False]
    assert uv[0, 1] == 0.5 and np.isfinite(uv).all()


def test_cylindrical_u_and_height():
    d = random_directions(400, seed=6)
    pts = d * [2.0, 1.0, 2.0]
    uv, _ = cylindrical_uv(pts, center=(0, 0, 0))
    np.testing.assert_allclose(uv[:, 0], spherical_formula(d)[:, 0], atol=1e-6)
    h = pts[:, 1]
    np.testing.assert_allclose(uv[:, 1], (h - h.min()) / np.ptp(h), atol=1e-6)


def test_cylindrical_up_argument():
    pts = np.array([[1.0, 0, -1], [0, 1, 1], [-1, 0, 0]])
    uv, on_axis = cylindrical_uv(pts, center=(0, 0, 0), up=(0, 0, 3))
    np.testing.assert_allclose(uv[:, 1], [0.0, 1.0, 0.5])
    assert not on_axis.any()
    with pytest.raises(ValueError, match="no extent along the cylinder axis; choose another up"):
        cylindrical_uv(np.array([[1.0, 0, 0], [0, 0, 1.0]]), up=(0, 1, 0))
    with pytest.raises(ValueError, match="up"):
        cylindrical_uv(pts, up=(0, 0, 0))


# --- wrap corners -----------------------------------------------------------


def test_wrap_corners_low_side_gets_plus_one():
    uv = np.array([[0.9, 0.5], [0.05, 0.5], [0.1, 0.6], [0.5, 0.5]], np.float32)
    tri = np.array([[0, 1, 2], [1, 2, 3]])
    corners, cuv = wrap_corners(tri, uv, np.zeros(4, bool))
    assert corners.tolist() == [1, 2]
    np.testing.assert_allclose(cuv, [[1.05, 0.5], [1.1, 0.6]], atol=1e-6)


def test_wrap_corners_pole_takes_mean_of_others():
    uv = np.array([[1.0, 1.0], [0.2, 0.8], [0.4, 0.8], [0.95, 0.8]], np.float32)
    pole = np.array([True, False, False, False])
    corners, cuv = wrap_corners(np.array([[0, 1, 2], [0, 3, 1]]), uv, pole)
    # second triangle wraps: 0.2 -> 1.2, pole corner takes mean(0.95, 1.2)
    assert corners.tolist() == [0, 3, 5]
    np.testing.assert_allclose(cuv, [[0.3, 1.0], [1.075, 1.0], [1.2, 0.8]], atol=1e-6)


def test_wrap_corners_bad_ids():
    with pytest.raises(ValueError, match="outside"):
        wrap_corners(np.array([[0, 1, 7]]), np.zeros((3, 2)), np.zeros(3, bool))
    with pytest.raises(ValueError, match="outside"):  # no point at all: nothing is read
        wrap_corners(np.array([[0, 1, 2]]), np.zeros((0, 2)), np.zeros(0, bool))


# --- splitter -----------------------------------------------------------------


def test_split_points_shares_one_copy_per_value():
    tri = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1]])
    vals = np.arange(4.0)[:, None]
    out = split_points(tri, vals, np.array([0, 3, 6]), np.array([[5.0], [5.0], [6.0]]))
    # every corner of point 0 is listed: its first value reuses id 0 (no orphan)
    assert out.triangles.tolist() == [[0, 1, 2], [0, 2, 3], [4, 3, 1]]
    assert out.source.tolist() == [0]
    assert out.values.ravel().tolist() == [5, 1, 2, 3, 6]


@given(st.lists(st.lists(st.sampled_from([-1.0, -0.0, 0.0, 2.5]), min_size=3, max_size=3),
                min_size=1, max_size=40))
def test_unique_rows_is_numpys_unique(rows):
    rows = np.array(rows)
    _, first, inverse = np.unique(rows, axis=0, return_index=True, return_inverse=True)
    ours = unique_rows(rows)
    np.testing.assert_array_equal(ours[0], first)
    np.testing.assert_array_equal(ours[1], inverse.ravel())


def test_split_corners_patches_a_copy_it_is_given():
    tri = np.array([[0, 1, 2], [2, 1, 3]])
    args = (tri, 4, [3, 4], [[9.0], [9.0]])
    made = split_corners(*args, keeps_a_corner=True)
    copied = tri.astype(np.int32)
    given = split_corners(*args, keeps_a_corner=True, copied=copied)
    assert np.shares_memory(given.triangles, copied)
    assert copied.tolist() == [[0, 1, 2], [5, 4, 3]]
    np.testing.assert_array_equal(given.triangles, made.triangles)
    assert given.source.tolist() == made.source.tolist() == [1, 2]
    assert tri.tolist() == [[0, 1, 2], [2, 1, 3]]  # the input is never patched
    with pytest.raises(ValueError, match="needs keeps_a_corner"):
        split_corners(*args, copied=tri.copy())
    with pytest.raises(ValueError, match="holds the new ids"):
        split_corners(np.zeros((1, 3), int), 127, [0], [[1.0]], keeps_a_corner=True,
                      copied=np.zeros((1, 3), np.int8))


def test_split_points_nothing_to_split():
    tri = np.array([[0, 1, 2]])
    out = split_points(tri, np.zeros((3, 2)), np.zeros(0, int), np.zeros((0, 2)))
    assert out.triangles is tri and out.source.size == 0


def test_split_seams_dense():
    tri = np.array([[0, 1, 2], [2, 1, 3]])
    cv = np.array([[[0.0], [1.0], [2.0]], [[2.0], [1.5], [3.0]]])
    out = split_seams(tri, cv, point_values=np.full((5, 1), -1.0))
    # point 4 is unused and keeps its value; point 1 needs two values
    assert out.source.tolist() == [1]
    assert out.values[out.triangles].tolist() == cv.tolist()
    assert out.values[4, 0] == -1.0


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(4, 60))
def test_split_reproduces_corner_values(seed, n):
    rng = np.random.default_rng(seed)
    tri = rng.integers(0, n, size=(2 * n, 3))
    cv = rng.integers(0, 3, size=(2 * n, 3, 2)).astype(float)
    out = split_seams(tri, cv, point_values=np.zeros((n, 2)))
    assert np.array_equal(out.values[out.triangles], cv)
    assert np.array_equal(np.concatenate([np.arange(n), out.source])[out.triangles], tri)
    # minimal: one point per distinct (original point, value) in use, none unused
    ids = np.concatenate([np.arange(n), out.source])
    used = np.unique(out.triangles)
    keys = {(ids[p], *out.values[p].tolist()) for p in used}
    assert len(keys) == used.size
    assert set(range(n, n + out.source.size)) <= set(used.tolist())


# --- cube -----------------------------------------------------------------


FACE_POINTS = {
    # face: (centre of face, +a step, +b step) on the unit cube [-1, 1]^3
    "+X": ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
    "-X": ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
    "+Y": ((0, 1, 0), (1, 0, 0), (0, 0, -1)),
    "-Y": ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
    "+Z": ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
    "-Z": ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
}
CROSS_CELL = {"+X": (2, 1), "-X": (0, 1), "+Y": (1, 2), "-Y": (1, 0), "+Z": (1, 1), "-Z": (3, 1)}


@pytest.mark.parametrize("face", FACE_POINTS)
@pytest.mark.parametrize("layout", ["cross", "faces"])
def test_cube_cells_and_orientation(face, layout):
    c, a, b = (np.array(x, float) for x in FACE_POINTS[face])
    # A triangle on the face, wound so that its normal points outward: c, c+a/2, c+b/2.
    pts = np.array([c, c + a / 2, c + b / 2, [1, 1, 1], [-1, -1, -1]])
    uv = cube_uv(pts, np.array([[0, 1, 2]]), layout=layout)[0]
    col, row = CROSS_CELL[face] if layout == "cross" else (0, 0)
    sx, sy = (4.0, 3.0) if layout == "cross" else (1.0, 1.0)
    expected = np.array([[col + 0.5, row + 0.5], [col + 0.75, row + 0.5], [col + 0.5, row + 0.75]])
    np.testing.assert_allclose(uv, expected / [sx, sy], atol=1e-6)


def test_cube_common_scale_keeps_texels_square():
    box = np.array([[x, y, z] for x in (-2, 2) for y in (-1, 1) for z in (-1, 1)], float)
    uv = cube_uv(box, np.array([[4, 6, 7]]))  # +X face corner triangle... any triangle
    assert uv.dtype == np.float32
    tri = np.array([[1, 5, 7]])  # points (-2,-1,1), (2,-1,1), (2,1,1): +Z face
    uv = cube_uv(box, tri)[0]
    # half-extent 2 for every axis: x spans the whole cell, y half of it
    np.testing.assert_allclose(uv[1] - uv[0], [0.25, 0.0], atol=1e-7)
    np.testing.assert_allclose(uv[2] - uv[1], [0.0, 1 / 6], atol=1e-7)


def test_cube_bad_input():
    with pytest.raises(ValueError, match="layout"):
        cube_uv(np.eye(3), np.array([[0, 1, 2]]), layout="t")
    with pytest.raises(ValueError, match="coincide"):
        cube_uv(np.ones((3, 3)), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match="size"):
        cube_uv(np.eye(3), np.array([[0, 1, 2]]), size=-1)
    with pytest.raises(ValueError, match="NaN"):
        cube_uv(np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))


# --- argument checks found in review ------------------------------------------------


def test_spherical_huge_float64_coordinates_are_an_error_not_nan():
    with pytest.raises(ValueError, match="more than 1e37 from the centre"):
        spherical_uv(np.array([[1e300, 0, 1e300], [-1e300, 0, 0]]), center=(0, 0, 0))
    uv, _ = spherical_uv(np.array([[1e30, 0, 1e30], [-1e30, 0, 0]]), center=(0, 0, 0))
    np.testing.assert_allclose(uv, [[0.875, 0.5], [0.5, 0.5]], atol=1e-7)


def test_planar_huge_coordinates_are_an_error_not_nan():
    pts = np.array([[1e300, 0, 0], [0, 1e300, 0], [0, 0, 1.0], [1, 1, 1]])
    with pytest.raises(ValueError, match="too large to fit a plane"):
        planar_uv(pts)
    pts[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        planar_uv(pts)


def test_planar_explicit_plane_rejects_nan():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [np.nan, 1, 0]])
    with pytest.raises(ValueError, match="NaN"):
        planar_uv(pts, origin=(0, 0, 0), point_u=(1, 0, 0), point_v=(0, 1, 0))


@pytest.mark.parametrize("n", [1, 3])  # fewer points than threads, too
def test_spherical_float32_far_points_are_not_poles(n):
    d = np.array([[1.0, 0, 0], [0, 0, 1], [-0.6, 0.0, -0.8]])[:n]
    uv, pole = spherical_uv((1e20 * d).astype(np.float32), center=(0, 0, 0))
    assert not pole.any()  # x^2 + z^2 would overflow float32
    np.testing.assert_allclose(uv, spherical_formula(d), atol=2e-5)


def test_planar_normals_must_match_points():
    with pytest.raises(ValueError, match="one row per point"):
        planar_uv(np.eye(3), normals=np.ones((2, 3)))
    with pytest.raises(ValueError, match="normals must have shape"):
        planar_uv(np.eye(3), normals=np.ones(3))


def test_splitter_argument_checks():
    tri = np.array([[0, 1, 2]])
    with pytest.raises(ValueError, match="corner_values must have shape"):
        split_seams(tri, np.zeros((2, 3, 2)))
    with pytest.raises(ValueError, match="flat corner indices"):
        split_points(tri, np.zeros((3, 1)), np.array([3]), np.zeros((1, 1)))
    with pytest.raises(ValueError, match="on_axis shape"):
        wrap_corners(tri, np.zeros((3, 2)), np.zeros(2, bool))


def test_cube_size_must_be_a_number():
    with pytest.raises(ValueError, match="size must be a positive edge length"):
        cube_uv(np.eye(3), np.array([[0, 1, 2]]), size="abc")


def test_atlas_option_types_named():
    from pvtexmap import atlas_uv

    with pytest.raises(TypeError, match="atlas option padding"):
        atlas_uv(np.eye(3), np.array([[0, 1, 2]]), padding="wide")
    with pytest.raises(ValueError, match="at least one triangle"):
        atlas_uv(np.eye(3), np.zeros((0, 3), int))


def test_planar_unusable_normals_fall_back_to_default_orientation():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 2, 0], [0, 2, 0]])
    nan = np.full((4, 3), np.nan)
    np.testing.assert_array_equal(planar_uv(pts, normals=nan), planar_uv(pts))


# --- shared argument checks ------------------------------------------------------


def test_as_uv_keeps_float_dtypes_and_converts_integers():
    uv32 = np.zeros((2, 2), np.float32)
    assert as_uv(uv32) is uv32  # no copy
    assert as_uv([[0, 1], [1, 0]]).dtype == np.float64
    assert as_uv(np.zeros((3, 2)), 3).shape == (3, 2)


@pytest.mark.parametrize("uv, kwargs, error, match", [
    (np.zeros((2, 3)), {}, ValueError, r"shape \(N, 2\), got \(2, 3\)"),
    (np.zeros(4), {}, ValueError, r"shape \(N, 2\)"),
    (np.zeros((2, 2)), {"n_points": 3}, ValueError, r"shape \(3, 2\), one \(u, v\) per point"),
    (np.array([["a", "b"]]), {}, TypeError, "numeric"),
    (np.array([[0.0, np.inf]]), {}, ValueError, "NaN or infinite"),
])
def test_as_uv_errors(uv, kwargs, error, match):
    with pytest.raises(error, match=match):
        as_uv(uv, **kwargs)


def test_as_uv_can_leave_nan_to_the_kernel():
    assert np.isnan(as_uv([[np.nan, 0.0]], check_finite=False)).any()


@pytest.mark.parametrize("value, expected", [
    (True, True), (False, False), (1, True), (0, False), (np.bool_(True), True),
    (np.int64(0), False),
])
def test_as_flag_accepts_bools_and_vtk_ints(value, expected):
    assert as_flag(value, "split") is expected


@pytest.mark.parametrize("value", ["no", None, 2, 1.0, [True]])
def test_as_flag_rejects_everything_else(value):
    with pytest.raises(TypeError, match="split must be True or False"):
        as_flag(value, "split")


def test_split_with_nothing_to_split_keeps_everything():
    # a triangulated box whose corners all agree with their points (what a cube map of
    # VTK's cube source gives: every face has its own points already)
    tri = np.array([[0, 1, 2], [2, 1, 3]])
    values = np.arange(8.0).reshape(4, 2)
    out = split_seams(tri, values[tri])
    assert out.source.size == 0
    np.testing.assert_array_equal(out.triangles, tri)
    np.testing.assert_array_equal(out.values, values)
    out = split_points(tri, values, np.zeros(0, np.int64), np.zeros((0, 2)))
    assert out.source.size == 0 and out.values is values
