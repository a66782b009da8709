"""Flattening in process (pvtexmap.flatten and mesh.texmap.flatten): exact on planar
charts, no flips or NaN on curved ones, ARAP's area bar, PyMeshLab's LSCM as a peer
(skipped without it), and what is not an open surface refused or reported."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from helpers import vtk_messages
from hypothesis import given, settings
from hypothesis import strategies as st

from pvtexmap import FlattenWarning, cli, filters, flatten_uv, uv_distortion
from pvtexmap.flatten import CHART_STATUS, flatten_chart, flatten_charts
from pvtexmap.names import FLATTEN_METHODS
from pvtexmap.plotting import seam_edges

# a planar chart comes out as a similarity of itself, up to the solver's rounding
EXACT = 1e-10


def annulus():
    return pv.Disc(inner=0.3, outer=1.0, r_res=4, c_res=24).triangulate()


def torus_with_hole():
    """One boundary loop and one handle: a torus with two adjacent triangles removed."""
    return pv.ParametricTorus(u_res=24, v_res=12).clean().remove_cells([0, 1])


def fin():
    """A box with a square sheet along one of its edges: two non-manifold edges."""
    box = pv.Cube().triangulate().subdivide(2)
    sheet = pv.Plane(center=(0.5, 0, 1.0), direction=(0, 1, 0), i_size=1, j_size=1,
                     i_resolution=4, j_resolution=4).triangulate()
    return (box + sheet).clean()


def signed_areas(uv, triangles):
    a, b, c = uv[triangles[:, 0]], uv[triangles[:, 1]], uv[triangles[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def similarity_residual(source, target):
    """Largest distance between ``target`` and the best similarity (turn, scale, shift;
    no mirror) of the 2-D ``source``, and that similarity's scale."""
    a, b = source - source.mean(axis=0), target - target.mean(axis=0)
    za, zb = a[:, 0] + 1j * a[:, 1], b[:, 0] + 1j * b[:, 1]
    factor = np.vdot(za, zb) / np.vdot(za, za)  # least squares z_b = factor * z_a
    return float(np.abs(factor * za - zb).max()), abs(factor)


def in_a_plane(xy, tilt):
    """The 2-D points ``xy`` placed on a tilted plane in space."""
    c, s = np.cos(tilt), np.sin(tilt)
    axes = np.array([[c, 0.0, s], [s * s, c, -c * s]])  # orthonormal rows
    return xy @ axes + np.array([0.3, -1.0, 2.0])


# --- exact on planar charts ------------------------------------------------------------


@pytest.mark.parametrize("method", ["lscm", "arap"])
def test_a_planar_mesh_flattens_to_itself(method):
    disc = pv.Disc(inner=0.0, outer=1.0, r_res=6, c_res=20).triangulate().clean()
    xy = disc.points[:, :2].astype(np.float64)
    xy[:, 0] *= 1.7  # an ellipse: not symmetric under any turn, so a turn shows
    uv = flatten_chart(in_a_plane(xy, 0.4), disc.regular_faces, method=method)
    residual, scale = similarity_residual(xy, uv)
    assert residual < EXACT
    assert scale == pytest.approx(1.0, abs=EXACT)  # at the surface's own scale
    assert (signed_areas(uv, disc.regular_faces) > 0).all()


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), tilt=st.floats(-1.5, 1.5))
def test_any_planar_triangulation_flattens_to_a_similarity_of_itself(seed, tilt):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-1.0, 1.0, (40, 2))
    cloud = pv.PolyData(np.column_stack([xy, np.zeros(len(xy))]))
    tri = cloud.delaunay_2d().regular_faces
    corners = xy[tri]
    twice = ((corners[:, 1, 0] - corners[:, 0, 0]) * (corners[:, 2, 1] - corners[:, 0, 1])
             - (corners[:, 1, 1] - corners[:, 0, 1]) * (corners[:, 2, 0] - corners[:, 0, 0]))
    tri = tri[np.abs(twice) > 1e-6]  # Delaunay's slivers on the hull
    tri[signed_areas(xy, tri) < 0] = tri[signed_areas(xy, tri) < 0][:, ::-1]
    used = np.unique(tri)
    for method in ("lscm", "arap"):
        uv = flatten_chart(in_a_plane(xy, tilt), tri, method=method)
        residual, scale = similarity_residual(xy[used], uv[used])
        assert residual < 1e-8 and scale == pytest.approx(1.0, abs=1e-8)


@pytest.mark.parametrize("scale", [1e-200, 1e-9, 1e9, 1e200])
def test_the_layout_scales_with_the_mesh(hemisphere, scale):
    points = hemisphere.points.astype(np.float64)
    base = flatten_chart(points, hemisphere.regular_faces, method="arap")
    scaled = flatten_chart(points * scale, hemisphere.regular_faces, method="arap")
    assert np.isfinite(scaled).all()
    np.testing.assert_allclose(scaled / scale, base, atol=1e-12)


def test_harmonic_puts_the_boundary_on_a_circle_by_arc_length(hemisphere):
    uv = flatten_chart(hemisphere.points, hemisphere.regular_faces, method="harmonic")
    rim = np.flatnonzero(np.abs(hemisphere.points[:, 2]) < 1e-9)
    centre = uv[rim].mean(axis=0)
    radius = np.linalg.norm(uv[rim] - centre, axis=1)
    np.testing.assert_allclose(radius, radius.mean(), rtol=1e-12)
    # the rim's points are evenly spaced on the sphere (to float32's rounding), so they
    # are on the circle too
    angles = np.sort(np.arctan2(*(uv[rim] - centre).T[::-1]))
    np.testing.assert_allclose(np.diff(angles), 2 * np.pi / rim.size, rtol=1e-6)
    assert (signed_areas(uv, hemisphere.regular_faces) > 0).all()


# --- curved surfaces: no flips, no NaN, orientation kept, the bars -----------------------


@pytest.mark.parametrize("method", FLATTEN_METHODS)
@pytest.mark.parametrize("surface", ["hemisphere", "hills"])
def test_curved_surfaces_flatten_without_flips(surface, method, request, unchanged):
    mesh = request.getfixturevalue(surface)
    with unchanged(mesh):
        flat = mesh.texmap.flatten(method=method)
    uv = flat.active_texture_coordinates.astype(np.float64)
    assert flat.n_points == mesh.n_points and len(seam_edges(flat)) == 0
    assert np.isfinite(uv).all() and uv.min() >= 0.0 and uv.max() <= 1.0
    # scaled uniformly: the longer side spans [0, 1], the shorter one is centred
    assert np.ptp(uv, axis=0).max() == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(uv.min(axis=0) + uv.max(axis=0), 1.0, atol=1e-6)
    assert (signed_areas(uv, flat.regular_faces) > 0).all()
    q = flat.texmap.uv_quality()
    assert q.mirrored == 0 and q.overlapping == 0


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), height=st.floats(0.0, 0.6))
def test_random_terrains_flatten_without_flips_or_nan(seed, height):
    rng = np.random.default_rng(seed)
    grid = pv.Plane(i_resolution=16, j_resolution=12).triangulate()
    points = grid.points.astype(np.float64)
    # a smooth random height field: a few random waves
    for _ in range(3):
        k, phase, amp = rng.uniform(1, 6, 2), rng.uniform(0, 2 * np.pi), rng.uniform(0, height)
        points[:, 2] += amp * np.sin(k[0] * points[:, 0] + k[1] * points[:, 1] + phase)
    for method in FLATTEN_METHODS:
        uv = flatten_uv(points, grid.regular_faces, method=method)
        assert np.isfinite(uv).all() and uv.min() >= 0.0 and uv.max() <= 1.0
        assert (signed_areas(uv, grid.regular_faces) > 0).all(), method


def test_lscm_and_arap_bars_on_the_hills(hills):
    lscm = hills.texmap.flatten().texmap.uv_quality()
    arap = hills.texmap.flatten(method="arap").texmap.uv_quality()
    assert lscm.angle_p95 <= 1.04
    assert arap.area_p95 <= 0.8 * lscm.area_p95  # at least 20% less area distortion
    assert arap.angle_p95 <= 1.10


def test_a_reversed_mesh_is_never_mirrored(hemisphere):
    faces = hemisphere.regular_faces[:, ::-1]
    for method in FLATTEN_METHODS:
        uv = flatten_uv(hemisphere.points, faces, method=method)
        assert (signed_areas(uv, faces) > 0).all(), method


def test_flatten_keeps_the_aspect_of_a_flat_rectangle():
    plane = pv.Plane(i_size=2, j_size=1, i_resolution=20, j_resolution=10).triangulate()
    uv = plane.texmap.flatten().active_texture_coordinates.astype(np.float64)
    np.testing.assert_allclose(uv.min(axis=0), [0.0, 0.25], atol=1e-6)
    np.testing.assert_allclose(uv.max(axis=0), [1.0, 0.75], atol=1e-6)
    d = uv_distortion(plane.points, plane.regular_faces, uv)
    np.testing.assert_allclose(d.angle, 1.0, rtol=1e-5)
    np.testing.assert_allclose(d.area, 1.0, rtol=1e-5)
    # and u runs along x as planar() would have it: the layout is the plane itself
    np.testing.assert_allclose(uv[:, 0], (plane.points[:, 0] + 1) / 2, atol=1e-5)


def test_holes_are_free_boundaries():
    mesh = annulus()
    for method in FLATTEN_METHODS:
        uv = flatten_uv(mesh.points, mesh.regular_faces, method=method)
        assert (signed_areas(uv, mesh.regular_faces) > 0).all(), method
    # a planar annulus is itself under LSCM: the hole stays a circle of radius 0.3
    uv = flatten_uv(mesh.points, mesh.regular_faces)
    residual, _ = similarity_residual(mesh.points[:, :2].astype(np.float64), uv)
    assert residual < 1e-6  # float32 input points


def test_pieces_are_laid_out_apart_at_one_scale():
    small = pv.Plane(i_size=1, j_size=1, i_resolution=4, j_resolution=4).triangulate()
    big = pv.Sphere(radius=2.0, end_phi=80, center=(5, 0, 0)).clean()
    mesh = small + big
    flat = mesh.texmap.flatten()
    q = flat.texmap.uv_quality(size=512)
    assert q.overlapping == 0 and q.mirrored == 0
    uv = flat.active_texture_coordinates
    assert uv.min() >= 0.0 and uv.max() <= 1.0
    # one texel density: the area distortion (texture area over surface area, relative to
    # the whole mesh's) is the same mean in each piece
    d = uv_distortion(flat.points, flat.regular_faces, uv)
    piece = flat.points[flat.regular_faces[:, 0], 0] > 2.5
    means = [np.average(d.area[piece == k], weights=d.area_3d[piece == k]) for k in (0, 1)]
    np.testing.assert_allclose(means, 1.0, rtol=1e-5)  # float32 texture coordinates


def test_folds_are_reported_never_nan():
    # a sphere with a pinhole: ARAP's rotations cannot open it without folding; LSCM can
    cup = pv.Sphere(theta_resolution=30, phi_resolution=30, end_phi=179).clean()
    with pytest.warns(FlattenWarning, match=r"\d+ triangle\(s\) fold over in the arap layout"):
        uv = flatten_uv(cup.points, cup.regular_faces, method="arap")
    assert np.isfinite(uv).all()
    result = flatten_charts(cup.points, cup.regular_faces, np.zeros(cup.n_cells, int),
                            method="arap")
    flipped = signed_areas(uv, cup.regular_faces) <= 0
    assert result.flipped.tolist() == [int(flipped.sum())] and flipped.any()
    assert (signed_areas(flatten_uv(cup.points, cup.regular_faces), cup.regular_faces) > 0).all()


# --- against PyMeshLab (libigl's LSCM) ---------------------------------------------------


def test_lscm_is_as_conformal_as_pymeshlabs(hemisphere, hills):
    pymeshlab = pytest.importorskip("pymeshlab")
    for mesh in (hemisphere, hills.clean()):
        mesh_set = pymeshlab.MeshSet(verbose=False)
        mesh_set.add_mesh(pymeshlab.Mesh(vertex_matrix=mesh.points.astype(np.float64),
                                         face_matrix=mesh.regular_faces.astype(np.int32)))
        mesh_set.compute_texcoord_parametrization_least_squares_conformal_maps()
        theirs = np.array(mesh_set.current_mesh().vertex_tex_coord_matrix())
        ours = flatten_uv(mesh.points, mesh.regular_faces)
        q_ours = uv_distortion(mesh.points, mesh.regular_faces, ours)
        q_theirs = uv_distortion(mesh.points, mesh.regular_faces, theirs)
        # the same energy, pinned at other points: the angles agree closely
        assert np.percentile(q_ours.angle, 95) <= np.percentile(q_theirs.angle, 95) + 2e-3
        assert np.median(q_ours.angle) <= np.median(q_theirs.angle) + 1e-3


# --- many charts at once -----------------------------------------------------------------


def test_flatten_charts_reports_each_chart():
    plane = pv.Plane(i_resolution=3, j_resolution=3).triangulate()
    sphere = pv.Sphere(theta_resolution=8, phi_resolution=6, center=(3, 0, 0))
    torus = torus_with_hole().translate((0, 5, 0))
    loose = pv.Triangle([[9.0, 0.0, 0.0], [10.0, 0.0, 0.0], [9.0, 1.0, 0.0]])
    mesh = plane + sphere + torus + loose
    faces = mesh.regular_faces
    n_plane, n_sphere = plane.n_cells, sphere.n_cells
    charts = np.r_[np.zeros(n_plane), np.ones(n_sphere),
                   np.full(mesh.n_cells - n_plane - n_sphere - 1, 2), -1].astype(np.int64)
    result = flatten_charts(mesh.points, faces, charts)
    assert [CHART_STATUS[s] for s in result.status] == ["flat", "closed", "handles"]
    assert np.isfinite(result.uv).all()
    assert (result.uv[charts != 0] == 0).all()  # no coordinates where none are made
    # a chart of two pieces is said as such; its triangles get none either
    two = flatten_charts(mesh.points, faces, np.where(charts == 1, 0, charts))
    assert CHART_STATUS[two.status[0]] == "pieces"
    # each flat chart's texture area is its surface area
    mine = np.flatnonzero(charts == 0)
    corners = mesh.points[faces[mine]].astype(np.float64)
    surface = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                      corners[:, 2] - corners[:, 0]), axis=1).sum() / 2
    uv = result.uv[mine]
    texture = ((uv[:, 1, 0] - uv[:, 0, 0]) * (uv[:, 2, 1] - uv[:, 0, 1])
               - (uv[:, 1, 1] - uv[:, 0, 1]) * (uv[:, 2, 0] - uv[:, 0, 0])).sum() / 2
    assert texture == pytest.approx(surface, rel=1e-12)


def test_the_threads_do_not_change_the_result(run_python):
    # many charts of one curved mesh (bands of whole columns of its quads, each cut in two
    # triangles), on one thread and on two
    code = ("import hashlib, numpy as np, pyvista as pv\n"
            "from pvtexmap.flatten import flatten_charts\n"
            "m = pv.Plane(i_resolution=60, j_resolution=30).triangulate()\n"
            "m.points[:, 2] = np.sin(3 * m.points[:, 0]) * np.cos(2 * m.points[:, 1])\n"
            "charts = np.arange(m.n_cells) // 2 % 60 // 6\n"
            "r = flatten_charts(m.points, m.regular_faces, charts, method='arap')\n"
            "print(r.status.tolist(), r.flipped.sum(), hashlib.sha1(r.uv.tobytes()).hexdigest())\n")
    one = run_python(code, OMP_NUM_THREADS="1")
    two = run_python(code, OMP_NUM_THREADS="2")
    assert one == two and one.startswith(str([0] * 10) + " 0 ")


def test_charts_sharing_points_get_their_own_coordinates():
    # two squares folded at a shared edge, one chart each: both flat, the shared points
    # get a position in each
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 1], [1, 1, 1]],
                      float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]])
    result = flatten_charts(points, faces, [0, 0, 1, 1], method="arap")
    assert result.status.tolist() == [0, 0] and result.flipped.tolist() == [0, 0]
    for chart in (slice(0, 2), slice(2, 4)):
        uv = result.uv[chart].reshape(-1, 2)
        sides = np.linalg.norm(uv[[1, 2, 5]] - uv[[0, 1, 2]], axis=1)
        np.testing.assert_allclose(sides, 1.0, atol=EXACT)


def test_a_degenerate_or_non_manifold_chart_is_reported():
    points = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]], float)
    # a zero-area triangle (three points on a line) beside a good one
    result = flatten_charts(points, np.array([[0, 1, 3], [0, 1, 2]]), [0, 1])
    assert [CHART_STATUS[s] for s in result.status] == ["flat", "degenerate"]
    mesh = fin()
    result = flatten_charts(mesh.points, mesh.regular_faces, np.zeros(mesh.n_cells, int))
    assert CHART_STATUS[result.status[0]] == "non-manifold"
    assert (result.uv == 0).all()


# --- refused with a clear error ----------------------------------------------------------


@pytest.mark.parametrize("make, words", [
    (pv.Sphere, ["closed", "atlas()"]),
    (torus_with_hole, ["handles", "atlas()"]),
    (fin, ["non-manifold", "repair=True"]),
])
def test_flatten_refuses_what_is_not_an_open_surface(make, words, unchanged):
    mesh = make()
    with unchanged(mesh), pytest.raises(ValueError) as error:
        mesh.texmap.flatten()
    for word in words:
        assert word in str(error.value)


def test_flatten_refuses_zero_areas_inconsistent_winding_and_bad_options(hemisphere):
    mixed = hemisphere.copy()
    faces = hemisphere.regular_faces.copy()
    faces[::2] = faces[::2, ::-1]
    mixed.faces = np.column_stack([np.full(len(faces), 3), faces]).ravel()
    with pytest.raises(ValueError, match="wound in opposite directions"):
        mixed.texmap.flatten()
    with pytest.raises(ValueError, match="unknown method 'conformal'"):
        hemisphere.texmap.flatten(method="conformal")
    points = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]], float)
    with pytest.raises(ValueError, match="1 triangle.* zero area"):
        flatten_uv(points, np.array([[0, 1, 3], [1, 2, 3], [0, 2, 1]])[[0, 2]])
    two = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]], float)
    with pytest.raises(ValueError, match="several"):
        flatten_chart(two, [[0, 1, 2], [3, 4, 5]])
    with pytest.raises(ValueError, match="charts must be one int per triangle"):
        flatten_charts(points, [[0, 1, 3]], [0.5])


def test_cli_flatten_and_its_advice(tmp_path, capsys):
    pv.Sphere().save(tmp_path / "closed.vtp")
    pv.ParametricRandomHills(u_res=30, v_res=30).save(tmp_path / "hills.vtp")
    cli.main(["--quiet", "map", "flatten", str(tmp_path / "hills.vtp"), str(tmp_path / "out.vtp"),
              "--method", "arap"])
    out = pv.read(tmp_path / "out.vtp")
    assert 0.0 <= out.active_texture_coordinates.min() and \
        out.active_texture_coordinates.max() <= 1.0
    with pytest.raises(SystemExit) as stop:
        cli.main(["--quiet", "map", "flatten", str(tmp_path / "closed.vtp"),
                  str(tmp_path / "x.vtp")])
    assert stop.value.code == 2
    assert "use `pvtexmap map atlas IN OUT` instead" in capsys.readouterr().err


def test_flatten_filter_reports_a_closed_mesh_as_a_vtk_error():
    alg = filters.Flatten()
    messages = vtk_messages(alg)
    alg.SetInputData(pv.Sphere())
    alg.Update()
    assert messages and "closed" in messages[0]
    assert alg.GetOutput().GetNumberOfPoints() == 0
