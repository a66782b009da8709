"""Tangent frames: the UV-delta formula, agreement with MikkTSpace, the front ends, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
import pyvista as pv
from helpers import angle_deg, vtk_messages
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from vtkmodules.vtkCommonDataModel import vtkPolyData

from pvtexmap import mikktspace_corners, split_quads, tangent_frames, triangle_tangents
from pvtexmap import ops
from pvtexmap.filters import ComputeTangents
from pvtexmap.tangents import smooth_normals


def per_corner(frames):
    """(M, 3, 3) tangents and (M, 3) handedness of every triangle corner."""
    tri = frames.triangles
    return frames.tangents[tri], frames.handedness[tri]


def grid(n=8, height=0.3, seed=0):
    """A bumpy (n x n) grid: points, triangles, smooth normals, planar uv."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    z = height * np.sin(3 * x) * np.cos(2 * y) + 0.02 * rng.standard_normal(x.shape)
    points = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    ids = np.arange(n * n).reshape(n, n)
    a, b, c, d = ids[:-1, :-1], ids[:-1, 1:], ids[1:, 1:], ids[1:, :-1]
    triangles = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                                np.stack([a, c, d], -1).reshape(-1, 3)])
    return points, triangles, smooth_normals(points, triangles), points[:, :2].copy()


# ---------------------------------------------------------------- seed formula


def test_triangle_tangents_is_the_seed_formula():
    rng = np.random.default_rng(1)
    points = rng.random((3, 3))
    uv = rng.random((3, 2))
    t, b = triangle_tangents(points, [[0, 1, 2]], uv)
    dp1, dp2 = points[1] - points[0], points[2] - points[0]
    du1, du2 = uv[1] - uv[0], uv[2] - uv[0]
    seed_t = (du2[1] * dp1 - du1[1] * dp2) / (du2[1] * du1[0] - du1[1] * du2[0])
    seed_b = (dp2 - du2[0] * seed_t) / du2[1]
    np.testing.assert_allclose(t[0], seed_t, rtol=1e-12)
    np.testing.assert_allclose(b[0], seed_b, rtol=1e-12)
    # and they solve dPos = dUV.x T + dUV.y B for both edges
    np.testing.assert_allclose(du1[0] * t[0] + du1[1] * b[0], dp1, atol=1e-12)
    np.testing.assert_allclose(du2[0] * t[0] + du2[1] * b[0], dp2, atol=1e-12)


def test_triangle_tangents_zero_uv_area_gives_zero_rows():
    points = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    t, b = triangle_tangents(points, [[0, 1, 2]], np.zeros((3, 2)))
    assert not t.any() and not b.any()


# ---------------------------------------------------------- analytic sphere frame


def test_fine_sphere_matches_the_analytic_frame():
    mesh = pv.Sphere(theta_resolution=200, phi_resolution=200, direction=(0, 1, 0))
    out = mesh.texmap.spherical().texmap.tangents()
    normals = out.point_data["Normals"].astype(np.float64)
    expected = np.cross([0.0, 1.0, 0.0], normals)
    away = np.abs(normals[:, 1]) < 0.95
    assert away.sum() > 0.75 * out.n_points
    assert angle_deg(out["Tangents"][away], expected[away]).max() < 1.0
    assert np.all(out["Tangent Handedness"] == 1.0)
    bitangent = np.cross(normals, out["Tangents"])
    np.testing.assert_allclose(out["Bitangents"], bitangent, atol=1e-5)


# ------------------------------------------------------------ MikkTSpace refdata


def test_mirror_test_model_agrees_per_corner(mirror_test):
    points, faces, normals, uv, gltf = mirror_test
    expected = gltf[faces]
    frames = tangent_frames(points, faces, normals, uv)
    tangents, handedness = per_corner(frames)
    angles = angle_deg(tangents, expected[..., :3])
    assert np.mean(angles < 1.0) >= 0.999
    assert np.all(handedness == expected[..., 3])
    corners = mikktspace_corners(points, faces, normals, uv)
    assert np.mean(angle_deg(corners.tangents, expected[..., :3]) < 1.0) >= 0.999
    assert np.all(corners.handedness == expected[..., 3])


def test_unwelded_copy_of_the_mirror_test_gives_the_same_frames(mirror_test):
    points, faces, normals, uv, gltf = mirror_test
    flat = faces.ravel()  # every corner its own point: MikkTSpace welds them back
    frames = tangent_frames(points[flat], np.arange(flat.size).reshape(-1, 3), normals[flat],
                            uv[flat])
    tangents, handedness = per_corner(frames)
    assert np.mean(angle_deg(tangents, gltf[faces][..., :3]) < 1.0) >= 0.999
    assert np.all(handedness == gltf[faces][..., 3])


def test_gltf_rs_cube_regression_vectors(refdata):
    case = json.loads((refdata / "mikktspace" / "cube_regression.json").read_text())
    corners = mikktspace_corners(np.array(case["positions"]), np.array(case["faces"]),
                                 np.array(case["normals"]), np.array(case["texcoords"]))
    for item in case["expected"]:
        f, v = item["face"], item["vert"]
        np.testing.assert_allclose(corners.tangents[f, v], item["tangent"], atol=1e-5)
        np.testing.assert_allclose(corners.bitangents[f, v], item["bitangent"], atol=1e-5)
        np.testing.assert_allclose(corners.magnitudes[f, v], [item["mag_s"], item["mag_t"]],
                                   atol=1e-5)
        assert corners.handedness[f, v] == item["sign"]


@pytest.mark.parametrize("name", ["cube_bevy", "suzanne_smooth_tris", "suzanne_flat_tris",
                                  "suzanne_bad"])
def test_bevy_c_reference_per_vertex(name, refdata):
    data = np.load(refdata / "mikktspace" / f"{name}.npz")
    points, normals, uv, faces = (data["positions"], data["normals"], data["texcoords"],
                                  data["faces"])
    reference = data["tangents_c_reference"]
    corners = mikktspace_corners(points, faces, normals, uv)
    last = np.full(len(points), -1)
    last[faces.ravel()] = np.arange(faces.size)  # the C reference: the last corner wins
    used = last >= 0
    ours = corners.tangents.reshape(-1, 3)[last[used]]
    np.testing.assert_allclose(ours, reference[used], atol=1e-4)
    # the per-point arrays keep each point's last corner too, except that a point
    # MikkTSpace leaves at its default (1, 0, 0) gets a unit vector orthogonal to N
    frames = tangent_frames(points, faces, normals, uv, split=False)
    default = (reference == [1.0, 0.0, 0.0]).all(axis=1) & used
    np.testing.assert_allclose(frames.tangents[used & ~default], reference[used & ~default],
                               atol=1e-4)
    assert np.all(np.isfinite(frames.tangents))
    np.testing.assert_allclose(np.linalg.norm(frames.tangents, axis=1), 1.0, atol=1e-5)


def test_shuffled_point_order_and_a_full_queue_give_the_same_frames(monkeypatch):
    import pvtexmap.tangents as module

    points, faces, normals, uv = grid(12)
    base = tangent_frames(points, faces, normals, uv)
    order = np.random.default_rng(3).permutation(len(points))  # threads' points interleave
    inverse = np.argsort(order)
    monkeypatch.setattr(module, "_QUEUE_ROOM", 4)
    shuffled = tangent_frames(points[order], inverse[faces], normals[order], uv[order])
    np.testing.assert_allclose(shuffled.tangents[inverse], base.tangents, atol=1e-6)
    np.testing.assert_array_equal(shuffled.handedness[inverse], base.handedness)


def test_fast_pass_agrees_with_the_exact_grouping():
    mesh = pv.Sphere(theta_resolution=40, phi_resolution=40).texmap.spherical()
    points, faces = mesh.points, mesh.regular_faces
    normals, uv = mesh.point_data["Normals"], mesh.active_texture_coordinates
    tangents, handedness = per_corner(tangent_frames(points, faces, normals, uv))
    corners = mikktspace_corners(points, faces, normals, uv)
    assert angle_deg(tangents, corners.tangents).max() < 1e-3
    assert np.all(handedness == corners.handedness)


# ------------------------------------------------------------------ mirror splits


def mirrored_square():
    points = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    faces = np.array([[0, 1, 3], [1, 2, 3]])
    uv = np.array([[0.0, 0], [1, 0], [0, 1], [1, 1]])  # u along +x, then along -x
    return points, faces, np.tile([0.0, 0, 1], (4, 1)), uv


def test_mirror_line_points_are_split():
    frames = tangent_frames(*mirrored_square())
    tangents, handedness = per_corner(frames)
    np.testing.assert_allclose(tangents[0], [[1, 0, 0]] * 3, atol=1e-7)
    np.testing.assert_allclose(tangents[1], [[-1, 0, 0]] * 3, atol=1e-7)
    assert handedness.tolist() == [[1, 1, 1], [-1, -1, -1]]
    assert frames.source.tolist() == [1, 3]
    assert frames.corners.size == 2


def test_split_false_keeps_the_points_and_reports_the_corners():
    frames = tangent_frames(*mirrored_square(), split=False)
    assert frames.tangents.shape == (4, 3) and frames.source.size == 0
    np.testing.assert_array_equal(frames.triangles, mirrored_square()[1])
    # points 1 and 3 keep their last corner's (mirrored) frame; the others are listed
    assert frames.handedness.tolist() == [1.0, -1.0, -1.0, -1.0]
    assert sorted(frames.corners.tolist()) == [1, 2]
    assert frames.corner_handedness.tolist() == [1.0, 1.0]


def test_a_mirrored_chart_apart_from_the_other_splits_nothing():
    # both UV orientations occur, but no point has corners of both: the connectivity
    # the split would have patched comes back unchanged, and nothing is split
    square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    points = np.concatenate([square, square + [2.0, 0, 0]])
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    uv = np.concatenate([square[:, :2], square[:, :2] * [-1, 1] + [1, 0]])  # u along -x
    frames = tangent_frames(points, faces, np.tile([0.0, 0, 1], (8, 1)), uv)
    assert frames.source.size == 0 and frames.corners.size == 0
    np.testing.assert_array_equal(frames.triangles, faces)
    assert frames.handedness.tolist() == [1.0] * 4 + [-1.0] * 4
    np.testing.assert_allclose(frames.tangents, [[1, 0, 0]] * 4 + [[-1, 0, 0]] * 4, atol=1e-7)


def test_mesh_split_carries_point_data_and_records_original_ids():
    points, faces, normals, uv = mirrored_square()
    mesh = pv.PolyData(points, np.hstack([np.full((2, 1), 3), faces]).ravel())
    mesh.point_data["Normals"] = normals
    mesh.point_data.active_normals_name = "Normals"
    mesh.active_texture_coordinates = uv
    mesh.point_data["label"] = np.arange(4) * 10
    out = mesh.texmap.tangents()
    assert out.n_points == 6 and out.n_cells == 2
    assert out["vtkOriginalPointIds"].tolist() == [0, 1, 2, 3, 1, 3]
    assert out["label"].tolist() == [0, 10, 20, 30, 10, 30]
    kept = mesh.texmap.tangents(split=False)
    assert kept.n_points == 4 and "vtkOriginalPointIds" not in kept.point_data


# ------------------------------------------------------------------- front ends


@pytest.fixture(scope="module")
def sphere():
    return pv.Sphere(theta_resolution=24, phi_resolution=24).texmap.spherical()


def test_accessor_writes_the_arrays_as_designed(sphere):
    before = sphere.copy(deep=True)
    out = sphere.texmap.tangents()
    assert sphere == before  # the input is not modified
    assert out.GetPointData().GetTangents().GetName() == "Tangents"
    for name, shape in [("Tangents", (out.n_points, 3)), ("Bitangents", (out.n_points, 3)),
                        ("Tangent Handedness", (out.n_points,))]:
        assert out.point_data[name].dtype == np.float32
        assert out.point_data[name].shape == shape
    assert set(np.unique(out["Tangent Handedness"])) <= {-1.0, 1.0}
    np.testing.assert_array_equal(out.regular_faces, sphere.regular_faces)
    assert out.point_data.active_texture_coordinates_name == "Texture Coordinates"


def test_filter_cli_and_accessor_agree(sphere, tmp_path):
    from pvtexmap.cli import main

    ours = sphere.texmap.tangents()
    alg = ComputeTangents()
    alg.SetInputData(sphere)
    alg.SetSplit(True)
    alg.Update()
    filtered = pv.wrap(alg.GetOutput())
    np.testing.assert_array_equal(filtered["Tangents"], ours["Tangents"])
    source, target = tmp_path / "in.vtp", tmp_path / "out.vtp"
    sphere.save(source)
    main(["tangents", str(source), str(target)])
    written = pv.read(target)
    np.testing.assert_allclose(written["Tangents"], ours["Tangents"])
    np.testing.assert_array_equal(written["Tangent Handedness"], ours["Tangent Handedness"])


def test_filter_reports_bad_input_through_vtk():
    alg = ComputeTangents()
    alg.SetInputData(pv.Sphere())  # no texture coordinates
    messages = vtk_messages(alg)
    alg.Update()
    assert messages and alg.GetOutput().GetNumberOfPoints() == 0


def test_mesh_without_normals_gets_smooth_normals_without_splitting():
    mesh = pv.Sphere(theta_resolution=16, phi_resolution=16).texmap.spherical()
    mesh.point_data.remove("Normals")
    out = mesh.texmap.tangents()
    assert out.point_data.active_normals_name == "Normals"
    assert out.n_points == mesh.n_points and out.n_cells == mesh.n_cells
    normals = out.point_data["Normals"]
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
    centre = np.asarray(mesh.center)
    radial = (mesh.points - centre) / np.linalg.norm(mesh.points - centre, axis=1)[:, None]
    assert np.all((normals * radial).sum(axis=1) > 0.95)  # outward, smooth
    assert np.abs((out["Tangents"] * normals).sum(axis=1)).max() < 1e-5


def test_quads_are_triangulated_and_verts_and_lines_pass_through():
    plane = pv.Plane(i_resolution=3, j_resolution=3)  # quads with uv and normals
    mixed = plane.merge(pv.PolyData(np.array([[5.0, 5, 5]]), verts=[1, 0]))
    mixed.active_texture_coordinates = np.vstack(
        [plane.active_texture_coordinates, [[0.0, 0.0]]])
    mixed.point_data.active_normals_name = "Normals"
    out = mixed.texmap.tangents()
    assert out.n_verts == 1 and out.n_cells == 1 + 2 * plane.n_cells
    assert np.all(np.isfinite(out["Tangents"]))
    inside = np.abs(out.point_data["Normals"][:, 2]) > 0.5
    np.testing.assert_allclose(np.abs(out["Tangents"][inside, 0]), 1.0, atol=1e-5)


def bumpy_quads(squeeze):
    """A curved 6 x 6 quad grid with a sheared texture: cuts differ from VTK's."""
    plane = pv.Plane(i_size=2, j_size=2, i_resolution=6, j_resolution=6)
    x, y = plane.points[:, 0], plane.points[:, 1]
    plane.points[:, 2] = 0.3 * np.sin(2 * x) * np.cos(3 * y)
    plane.active_texture_coordinates = np.column_stack([x + squeeze * y, y]) / 2 + 0.5
    return plane.compute_normals(cell_normals=False, split_vertices=False)


@pytest.mark.parametrize("squeeze", [0.4, -0.4])
def test_quads_are_cut_like_mikktspace(squeeze):
    plane = bumpy_quads(squeeze)
    quads = plane.faces.reshape(-1, 5)[:, 1:]
    uv = plane.active_texture_coordinates
    expected = split_quads(plane.points, uv, quads).reshape(-1, 3)
    out = plane.texmap.tangents(split=False)
    np.testing.assert_array_equal(out.regular_faces, expected)
    # against VTK's cut (the shorter diagonal in space, 1-3 on a tie), which differs here
    assert (out.regular_faces != plane.triangulate().regular_faces).any()
    frames = tangent_frames(plane.points, expected, plane.point_data["Normals"], uv)
    np.testing.assert_array_equal(out["Tangents"], frames.tangents)
    np.testing.assert_array_equal(out["Tangent Handedness"], frames.handedness)


def test_split_quads_cuts_the_shorter_texture_diagonal_then_the_shorter_spatial_one():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    square = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    quad = [[0, 1, 2, 3]]
    assert split_quads(pts, square, quad).tolist() == [[[0, 1, 2], [0, 2, 3]]]  # all tie
    long02 = pts + [[0, 0, 0], [0, 0, 0], [0.5, 0.5, 0], [0, 0, 0]]  # 1-3 shorter in space
    assert split_quads(long02, square, quad).tolist() == [[[0, 1, 3], [1, 2, 3]]]
    uv13 = np.array([[0.0, 0], [0.6, 0.4], [1, 1], [0.4, 0.6]])  # 1-3 shorter in texture
    assert split_quads(pts, uv13, quad).tolist() == [[[0, 1, 3], [1, 2, 3]]]
    long13 = pts + [[0, 0, 0], [0.5, -0.5, 0], [0, 0, 0], [0, 0, 0]]  # texture beats space
    assert split_quads(long13, uv13, quad).tolist() == [[[0, 1, 3], [1, 2, 3]]]
    nan_uv = square.copy()
    nan_uv[0] = np.nan  # neither texture diagonal is shorter: space decides, as in MikkTSpace
    assert split_quads(long02, nan_uv, quad).tolist() == [[[0, 1, 3], [1, 2, 3]]]
    assert split_quads(pts, nan_uv, quad).tolist() == [[[0, 1, 2], [0, 2, 3]]]
    with pytest.raises(ValueError, match=r"\(Q, 4\)"):
        split_quads(pts, square, [[0, 1, 2]])


def test_a_quad_with_a_repeated_id_keeps_its_one_triangle_and_the_others_are_recut():
    plane = bumpy_quads(0.4)
    quads = plane.faces.reshape(-1, 5)[:, 1:]
    mesh = pv.PolyData(plane.points, faces=np.r_[plane.faces, 4, 0, 1, 1, 2])
    mesh.point_data.update(plane.point_data)
    mesh.active_texture_coordinates = plane.active_texture_coordinates
    out = mesh.texmap.tangents(split=False)
    expected = split_quads(plane.points, plane.active_texture_coordinates, quads)
    np.testing.assert_array_equal(out.regular_faces[:-1], expected.reshape(-1, 3))
    assert sorted(out.regular_faces[-1].tolist()) == [0, 1, 2]


def test_ops_work_on_plain_vtk_polydata(sphere):
    plain = vtkPolyData()
    plain.DeepCopy(sphere)
    result = ops.tangents(plain, split=True)
    assert isinstance(result, vtkPolyData)
    assert result.GetPointData().GetTangents().GetName() == "Tangents"


# ------------------------------------------------------------------- bad input


def test_mesh_without_texture_coordinates_says_what_to_do():
    with pytest.raises(ValueError, match="texmap.spherical"):
        pv.Sphere().texmap.tangents()


def test_volume_meshes_are_refused_with_a_hint():
    with pytest.raises(TypeError, match="extract_surface"):
        ops.tangents(pv.ImageData(dimensions=(3, 3, 3)))


@pytest.mark.parametrize("bad, error, message", [
    ("nan_uv", ValueError, "NaN"),
    ("short_uv", ValueError, "uv must have shape"),
    ("bad_ids", ValueError, "outside"),
    ("nan_normals", ValueError, "NaN"),
])
def test_bad_arrays_raise_clear_errors(bad, error, message):
    points, faces, normals, uv = grid(4)
    if bad == "nan_uv":
        uv[0, 0] = np.nan
    elif bad == "short_uv":
        uv = uv[:-1]
    elif bad == "bad_ids":
        faces = faces.copy()
        faces[0, 0] = 99
    else:
        normals = normals.copy()
        normals[3] = np.nan
    with pytest.raises(error, match=message):
        tangent_frames(points, faces, normals, uv)


def test_degenerate_input_gives_unit_frames_orthogonal_to_the_normal():
    points, faces, normals, uv = grid(5)
    uv[:] = 0.25  # no UV information at all
    points[3] = points[4]  # and a degenerate triangle or two
    normals[7] = 0.0  # and a zero normal
    frames = tangent_frames(points, faces, normals, uv)
    unit = smooth_normals(points, faces)
    for arr in (frames.tangents, frames.bitangents):
        assert np.all(np.isfinite(arr))
        np.testing.assert_allclose(np.linalg.norm(arr, axis=1), 1.0, atol=1e-5)
    ok = np.linalg.norm(normals, axis=1) > 0
    assert np.abs((frames.tangents[ok] * normals[ok]).sum(axis=1)).max() < 1e-5
    assert abs(frames.tangents[7] @ unit[7]) < 1e-5  # the zero normal: the smooth one


def test_normals_far_from_unit_are_normalized():
    points, faces, normals, uv = grid(6)
    unit = tangent_frames(points, faces, normals, uv).tangents
    scaled = tangent_frames(points, faces, 3.0 * normals, uv).tangents
    np.testing.assert_allclose(scaled, unit, atol=1e-5)


# ------------------------------------------------------------------ properties

angles = st.floats(-np.pi, np.pi, allow_nan=False)


def rotation(a, b, c):
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return rz @ ry @ rx


PROPERTY = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(seed=st.integers(0, 10_000), a=angles, b=angles, c=angles,
       mirror=st.booleans())
def test_frames_rotate_with_the_mesh(seed, a, b, c, mirror):
    points, faces, normals, uv = grid(7, seed=seed)
    if mirror:
        uv[:, 0] = 1.0 - uv[:, 0]
    r = rotation(a, b, c)
    base = tangent_frames(points, faces, normals, uv)
    turned = tangent_frames(points @ r.T, faces, normals @ r.T, uv)
    assert np.all(turned.handedness == base.handedness)
    assert angle_deg(turned.tangents, base.tangents @ r.T).max() < 0.01
    assert angle_deg(turned.bitangents, base.bitangents @ r.T).max() < 0.01


@PROPERTY
@given(seed=st.integers(0, 10_000), shift=st.lists(st.floats(-100, 100), min_size=3,
                                                   max_size=3),
       scale=st.floats(1e-3, 1e3))
def test_frames_ignore_translation_and_uniform_scale(seed, shift, scale):
    points, faces, normals, uv = grid(7, seed=seed)
    base = tangent_frames(points, faces, normals, uv)
    moved = tangent_frames(points * scale + np.array(shift), faces, normals, uv)
    assert np.all(moved.handedness == base.handedness)
    assert angle_deg(moved.tangents, base.tangents).max() < 0.05


@PROPERTY
@given(seed=st.integers(0, 10_000), mirror=st.booleans())
def test_frames_are_unit_and_orthogonal_to_the_normal(seed, mirror):
    points, faces, normals, uv = grid(7, seed=seed)
    if mirror:
        uv[uv[:, 0] > 0.5, 0] = 1.0 - uv[uv[:, 0] > 0.5, 0]  # a mirror line down the middle
    frames = tangent_frames(points, faces, normals, uv)
    all_normals = np.concatenate([normals, normals[frames.source]])
    for arr in (frames.tangents, frames.bitangents):
        np.testing.assert_allclose(np.linalg.norm(arr, axis=1), 1.0, atol=1e-5)
    assert np.abs((frames.tangents * all_normals).sum(axis=1)).max() < 1e-5
    np.testing.assert_allclose(
        frames.bitangents,
        frames.handedness[:, None] * np.cross(all_normals, frames.tangents), atol=1e-5)


@PROPERTY
@given(data=st.data(), n=st.integers(3, 12), m=st.integers(1, 20))
def test_frames_are_finite_for_degenerate_input(data, n, m):
    coords = st.sampled_from([0.0, 1.0, 0.5, -1.0, 1e-12])
    points = np.array(data.draw(st.lists(st.tuples(coords, coords, coords), min_size=n,
                                         max_size=n)))
    uv = np.array(data.draw(st.lists(st.tuples(coords, coords), min_size=n, max_size=n)))
    normals = np.array(data.draw(st.lists(st.tuples(coords, coords, coords), min_size=n,
                                          max_size=n)))
    faces = np.array(data.draw(st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=m,
                                        max_size=m)))
    frames = tangent_frames(points, faces, normals, uv)
    for arr in (frames.tangents, frames.bitangents, frames.handedness):
        assert np.all(np.isfinite(arr))
    np.testing.assert_allclose(np.linalg.norm(frames.tangents, axis=1), 1.0, atol=1e-5)
    assert set(np.unique(frames.handedness)) <= {-1.0, 1.0}


def test_split_without_room_left_gives_the_same_frames(monkeypatch):
    # the split appends its points in the room behind the output arrays; a split that
    # needs more room than there is copies them instead, with the same result
    import pvtexmap.tangents as module

    points, faces, normals, uv = mirrored_square()
    roomy = tangent_frames(points, faces, normals, uv)
    assert roomy.tangents.base is not None and roomy.tangents.base.shape[0] > 6
    monkeypatch.setattr(module, "_SPLIT_ROOM", 0)
    tight = tangent_frames(points, faces, normals, uv)
    assert tight.tangents.shape == roomy.tangents.shape == (6, 3)
    for name in ("tangents", "bitangents", "handedness", "triangles", "source"):
        np.testing.assert_array_equal(getattr(tight, name), getattr(roomy, name))
