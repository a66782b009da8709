"""Judging UV layouts: per-cell distortion, uv_quality, plot_uv(scalars=...),
``pvtexmap distortion``, and agreement with PyMeshLab's own texture-distortion measures."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import cli, filters, uv_distortion, uv_quality
from pvtexmap.names import ANGLE_DISTORTION, AREA_DISTORTION, MIRRORED, TEXEL_DENSITY
from pvtexmap.plotting import checker, plot_uv
from pvtexmap.quality import uv_area_totals, uv_coverage, uv_overlaps

FLOAT32 = float(np.finfo(np.float32).eps)


@pytest.fixture(scope="module")
def fine_sphere():
    """The spherical map of a fine y-up sphere (the conventions' frame)."""
    sphere = pv.Sphere(theta_resolution=200, phi_resolution=200, direction=(0, 1, 0))
    return sphere.texmap.spherical()


def jacobian_ratio(points, triangles, uv):
    """Oracle: s1 / s2 of the least-squares 3D -> UV map of each triangle, by numpy's SVD."""
    p = points[triangles].astype(np.float64)
    t = uv[triangles].astype(np.float64)
    edges = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)
    uv_edges = np.stack([t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]], axis=2)
    s = np.linalg.svd(uv_edges @ np.linalg.pinv(edges), compute_uv=False)
    return s[:, 0] / s[:, 1]


def colatitude(mesh):
    centres = mesh.points[mesh.regular_faces].mean(axis=1)
    return np.arccos(np.clip(centres[:, 1] / np.linalg.norm(centres, axis=1), -1, 1))


# --- the bars ----------------------------------------------------------------------------


# Texture coordinates are float32: a triangle whose UV edges are h long has its Jacobian
# known to about eps * |uv| / h (here |uv| <= 1 and h = 1/40).
PLANE_RESOLUTION = 40
WITHIN_FLOAT32 = 4 * FLOAT32 * PLANE_RESOLUTION


def test_planar_map_of_a_flat_plane_is_exactly_undistorted(unchanged):
    plane = pv.Plane(i_size=1, j_size=1, i_resolution=PLANE_RESOLUTION,
                     j_resolution=PLANE_RESOLUTION).triangulate()
    mapped = plane.texmap.planar()
    with unchanged(mapped):
        judged = mapped.texmap.distortion(size=(512, 512))
    np.testing.assert_allclose(judged[ANGLE_DISTORTION], 1.0, rtol=WITHIN_FLOAT32)
    np.testing.assert_allclose(judged[AREA_DISTORTION], 1.0, rtol=WITHIN_FLOAT32)
    assert not judged[MIRRORED].any()
    np.testing.assert_allclose(judged[TEXEL_DENSITY], 512, rtol=WITHIN_FLOAT32)
    np.testing.assert_allclose(mapped.texmap.distortion()[ANGLE_DISTORTION], 1.0,
                               rtol=WITHIN_FLOAT32)
    # a 2:1 texture on the square plane: texels half as tall as wide, density sqrt(W H)
    wide = mapped.texmap.distortion(size=(512, 256))
    np.testing.assert_allclose(wide[ANGLE_DISTORTION], 2.0, rtol=WITHIN_FLOAT32)
    np.testing.assert_allclose(wide[TEXEL_DENSITY], np.sqrt(512 * 256), rtol=WITHIN_FLOAT32)
    # the same map in float64 is 1 to float64's precision: the float32 storage is all
    exact = uv_distortion(plane.points, plane.regular_faces,
                          plane.points[:, :2].astype(np.float64) + 0.5)
    np.testing.assert_allclose(exact.angle, 1.0, rtol=1e-12)
    np.testing.assert_allclose(exact.area, 1.0, rtol=1e-12)
    for name in (ANGLE_DISTORTION, AREA_DISTORTION, TEXEL_DENSITY):
        assert judged[name].dtype == np.float32
    assert judged[MIRRORED].dtype == np.uint8


def test_a_stretched_plane_is_distorted_by_its_stretch():
    # planar() scales u and v to [0, 1] each: a 2 x 1 plane has u squeezed by 2
    plane = pv.Plane(i_size=2, j_size=1, i_resolution=20, j_resolution=10).triangulate()
    judged = plane.texmap.planar().texmap.distortion()
    np.testing.assert_allclose(judged[ANGLE_DISTORTION], 2.0, rtol=WITHIN_FLOAT32)
    np.testing.assert_allclose(judged[AREA_DISTORTION], 1.0, rtol=WITHIN_FLOAT32)
    # seen from behind (the plane through the points in the other order) it is mirrored
    back = plane.texmap.planar(origin=(1, -0.5, 0), point_u=(-1, -0.5, 0), point_v=(1, 0.5, 0))
    assert back.texmap.distortion()[MIRRORED].all()
    # the unit square on 2 units of surface: half the texture per unit area of scale 1
    assert uv_area_totals(plane.points, plane.regular_faces,
                          plane.texmap.planar().active_texture_coordinates) == pytest.approx((1, 2))
    np.testing.assert_allclose(plane.texmap.planar().texmap.distortion(scale=1.0)[AREA_DISTORTION],
                               0.5, rtol=WITHIN_FLOAT32)


def test_ops_uv_area_totals_of_a_mesh():
    from pvtexmap import ops

    # a 2 x 1 plane of quads mapped onto the unit square: texture area 1 on 2 of surface
    plane = pv.Plane(i_size=2, j_size=1, i_resolution=4, j_resolution=2).texmap.planar()
    assert ops.uv_area_totals(plane) == pytest.approx((1.0, 2.0), rel=WITHIN_FLOAT32)
    # a named set, not the active one: the square's quarter
    plane.point_data.set_array(plane.active_texture_coordinates * 0.5, "half")
    assert ops.uv_area_totals(plane, tcoords="half") == pytest.approx((0.25, 2.0),
                                                                      rel=WITHIN_FLOAT32)
    # no polygons (a piece of a split mesh may hold none): nothing to add
    assert ops.uv_area_totals(pv.PolyData(np.eye(3))) == (0.0, 0.0)
    with pytest.raises(ValueError, match="texture coordinates"):
        ops.uv_area_totals(pv.Sphere())


def test_ops_uv_quality_of_a_mesh_judges_its_triangles():
    from pvtexmap import ops

    # the 2 x 1 plane of 16 triangles on the unit square; its named quarter-size set covers
    # a quarter of it: half of 64 x 32 texels over 2 x 1 units, 16 texels a unit
    plane = pv.Plane(i_size=2, j_size=1, i_resolution=4, j_resolution=2).texmap.planar()
    plane.point_data.set_array(plane.active_texture_coordinates * 0.5, "half")
    whole = ops.uv_quality(plane)
    assert whole.triangles == 16 and whole.mirrored == whole.overlapping == 0
    assert whole.coverage == pytest.approx(1.0) and whole.density_median is None
    half = ops.uv_quality(plane, size=(64, 32), tcoords="half")
    assert half.coverage == pytest.approx(0.25)
    assert half.density_median == pytest.approx(16.0, rel=WITHIN_FLOAT32)
    triangulated = plane.triangulate()
    assert half == uv_quality(triangulated.points, triangulated.regular_faces,
                              triangulated["half"], size=(64, 32))


def test_spherical_map_each_cell_is_its_own_jacobian(fine_sphere):
    judged = fine_sphere.texmap.distortion()
    oracle = jacobian_ratio(fine_sphere.points, fine_sphere.regular_faces,
                            fine_sphere.active_texture_coordinates)
    np.testing.assert_allclose(judged[ANGLE_DISTORTION], oracle, rtol=1e-3)


def test_spherical_map_follows_the_analytic_distortion_at_each_latitude(fine_sphere):
    # U = 1 - phi / 2 pi, V = 1 - theta / pi: along a parallel 1 / (2 pi r sin theta),
    # along a meridian 1 / (pi r); away from the poles, where the triangles are fine
    judged = fine_sphere.texmap.distortion()
    theta = colatitude(fine_sphere)
    away = np.abs(np.degrees(theta) - 90) < 75
    stretch = 2 * np.sin(theta[away])
    np.testing.assert_allclose(judged[ANGLE_DISTORTION][away], np.maximum(stretch, 1 / stretch),
                               rtol=0.03)
    # area: 1 / (2 pi^2 r^2 sin theta) against the mean 1 / (4 pi r^2)
    np.testing.assert_allclose(judged[AREA_DISTORTION][away], 2 / (np.pi * np.sin(theta[away])),
                               rtol=0.03)
    assert not judged[MIRRORED].any()


def test_with_a_texture_size_angles_are_measured_in_its_texels(fine_sphere):
    # on a 2:1 image U's texels are as wide around the equator as V's are tall: the
    # distortion in texels is 1 / sin t, 1 on the equator
    judged = fine_sphere.texmap.distortion(size=(2048, 1024))
    theta = colatitude(fine_sphere)
    away = np.abs(np.degrees(theta) - 90) < 75
    np.testing.assert_allclose(judged[ANGLE_DISTORTION][away], 1 / np.sin(theta[away]),
                               rtol=0.03)
    # the area distortion and the mirroring do not depend on the texture's shape
    square = fine_sphere.texmap.distortion()
    np.testing.assert_allclose(judged[AREA_DISTORTION], square[AREA_DISTORTION], rtol=1e-6)


def pymeshlab_distortion(mesh, metric):
    """PyMeshLab's per-face 'Texture Angle/Area Distortion' of a mesh's texture coordinates."""
    import pymeshlab

    mesh_set = pymeshlab.MeshSet()
    mesh_set.add_mesh(pymeshlab.Mesh(
        vertex_matrix=mesh.points.astype(np.float64),
        face_matrix=mesh.regular_faces.astype(np.int32),
        v_tex_coords_matrix=mesh.active_texture_coordinates.astype(np.float64)))
    mesh_set.compute_texcoord_transfer_vertex_to_wedge()
    mesh_set.compute_scalar_by_aspect_ratio_per_face(metric=metric)
    return np.array(mesh_set.current_mesh().face_scalar_array())


def corner_angles(corners):
    out = []
    for k in range(3):
        a = corners[:, (k + 1) % 3] - corners[:, k]
        b = corners[:, (k + 2) % 3] - corners[:, k]
        cos = (a * b).sum(1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
        out.append(np.arccos(np.clip(cos, -1, 1)))
    return np.stack(out, axis=1)


def test_area_distortion_is_pymeshlabs_texture_area_distortion(fine_sphere, meshlab):
    # MeshLab's is |A_uv * s - A_3d| / A_3d with s = sum A_3d / sum A_uv: |ours - 1|
    theirs = pymeshlab_distortion(fine_sphere, "Texture Area Distortion")
    ours = fine_sphere.texmap.distortion()[AREA_DISTORTION].astype(np.float64)
    np.testing.assert_allclose(np.abs(ours - 1), theirs, atol=1e-5, rtol=1e-5)


def test_angle_distortion_bounds_pymeshlabs_texture_angle_distortion(fine_sphere, meshlab):
    # MeshLab's is the mean relative change of the corner angles, 0 for a conformal map;
    # a map whose singular values have the ratio K turns a direction by at most
    # asin((K - 1) / (K + 1)), so an angle changes by at most twice that
    theirs = pymeshlab_distortion(fine_sphere, "Texture Angle Distortion")
    ratio = fine_sphere.texmap.distortion()[ANGLE_DISTORTION].astype(np.float64)
    angles = corner_angles(fine_sphere.points[fine_sphere.regular_faces].astype(np.float64))
    bound = (2 * np.arcsin((ratio - 1) / (ratio + 1)))[:, None] / angles
    assert (theirs <= bound.mean(axis=1) + 1e-5).all()
    rank = lambda values: np.argsort(np.argsort(values))  # noqa: E731
    assert np.corrcoef(rank(theirs), rank(ratio))[0, 1] > 0.99
    conformal = pv.Plane(i_resolution=8, j_resolution=8).triangulate().texmap.planar()
    assert pymeshlab_distortion(conformal, "Texture Angle Distortion").max() < 1e-5


# --- uv_quality --------------------------------------------------------------------------


def test_uv_quality_summarises_with_area_weights(fine_sphere):
    q = fine_sphere.texmap.uv_quality()
    d = uv_distortion(fine_sphere.points, fine_sphere.regular_faces,
                      fine_sphere.active_texture_coordinates)
    order = np.argsort(d.angle)
    cumulative = np.cumsum(d.area_3d[order]) / d.area_3d.sum()
    assert q.angle_median == pytest.approx(d.angle[order][np.searchsorted(cumulative, 0.5)])
    assert q.angle_p95 == pytest.approx(d.angle[order][np.searchsorted(cumulative, 0.95)])
    # analytic: K = max(2 sin t, 1 / (2 sin t)) and area is uniform in z = cos t, so the
    # share of the area with K <= k is sqrt(1 - 1 / (4 k^2)) - sqrt(1 - k^2 / 4) (k <= 2)
    lo, hi = 1.0, 2.0
    for _ in range(60):
        k = (lo + hi) / 2
        share = np.sqrt(1 - 1 / (4 * k * k)) - np.sqrt(1 - k * k / 4)
        lo, hi = (k, hi) if share < 0.5 else (lo, k)
    assert q.angle_median == pytest.approx(k, rel=0.005)
    assert (q.mirrored, q.overlapping) == (0, 0)
    # all but the column across the seam (its u + 1 side lies past u = 1; the texture
    # repeats there) and the saw teeth of the pole rows
    assert 1 - 3 / 200 < q.coverage < 1 - 1 / 200
    assert q.density_median is None and "texel density" not in str(q)
    # on a 2:1 texture K = 1 / sin t, whose area-weighted median is where sin t =
    # sqrt(3) / 2 (half the area lies at |z| < 1/2); so is the texel density's,
    # sqrt(W H / (2 pi^2 r^2 sin t))
    q = fine_sphere.texmap.uv_quality(size=(2048, 1024))
    assert q.angle_median == pytest.approx(2 / np.sqrt(3), rel=0.005)
    radius = 0.5
    assert q.density_median == pytest.approx(
        np.sqrt(2048 * 1024 / (2 * np.pi**2 * radius**2 * np.sqrt(3) / 2)), rel=0.01)
    text = str(q)
    assert f"angle distortion: median {q.angle_median:.4g}" in text and "texel density" in text


def test_overlaps_and_coverage_count_what_they_should():
    square = np.array([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]]], float)
    assert uv_coverage(square) == 1.0
    assert not uv_overlaps(square).any()  # sharing an edge is no overlap
    half = square * 0.5 + 0.25
    stacked = np.concatenate([square, half])
    assert uv_overlaps(stacked).all()
    assert uv_coverage(half) == pytest.approx(0.25, abs=1e-3)
    touching = np.concatenate([square * 0.5, square * 0.5 + [0.5, 0]])  # side by side
    assert not uv_overlaps(touching).any()
    sliver = np.array([[[0, 0], [1, 0], [1, 1e-9]]], float)  # no area, no interior
    assert not uv_overlaps(np.concatenate([square, sliver])).any()


def test_a_planar_map_of_a_closed_surface_overlaps_itself():
    sphere = pv.Sphere(theta_resolution=30, phi_resolution=30)
    q = sphere.texmap.planar().texmap.uv_quality()
    # front and back land on the same place; half the triangles face away (mirrored)
    assert q.overlapping > 0.9 * sphere.n_cells
    assert q.mirrored_share == pytest.approx(0.5, abs=0.02)


def test_uv_quality_of_a_multiblock_and_a_quad_mesh():
    blocks = pv.MultiBlock([pv.Sphere().texmap.spherical(), pv.Plane().texmap.planar()])
    results = blocks.texmap.uv_quality()
    assert len(results) == 2 and results[1].angle_p95 == pytest.approx(1.0, abs=1e-5)
    quads = pv.Plane(i_resolution=3, j_resolution=2).texmap.planar()
    judged = quads.texmap.distortion()
    assert judged.n_cells == 12 and judged.is_all_triangles  # one row per triangle


def test_degenerate_triangles_give_no_nan():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]])
    tri = np.array([[0, 1, 2], [0, 1, 3], [1, 2, 0]])  # the second has no area
    uv = np.array([[0, 0], [1, 0], [0, 1], [1, 0]], float)  # the UVs of 0-1-3 collapse too
    d = uv_distortion(pts, tri, uv, size=(64, 64))
    for values in (d.angle, d.area, d.texel_density):
        assert not np.isnan(values).any()
    assert (d.angle[1], d.area[1]) == (1.0, 1.0)  # no surface: neutral, weight 0
    collapsed = uv_distortion(pts, tri[:1], np.array([[0, 0], [1, 0], [2, 0], [9, 9]], float))
    assert collapsed.angle[0] == np.inf and collapsed.area[0] == 0.0


def test_bad_input_says_what_to_do():
    with pytest.raises(ValueError, match="no texture coordinates"):
        pv.Sphere().texmap.distortion()
    mesh = pv.Plane().texmap.planar()
    with pytest.raises(ValueError, match="between 1 and 16384 texels"):
        mesh.texmap.distortion(size=(512, 0))
    with pytest.raises(TypeError, match="whole numbers of texels"):
        mesh.texmap.distortion(size=(512.5, 512))
    for scale in (-1.0, 0.0, np.inf):
        with pytest.raises(ValueError, match="scale must be a finite number > 0"):
            mesh.texmap.distortion(scale=scale)
    with pytest.raises(TypeError, match="scale must be a number"):
        mesh.texmap.distortion(scale="1")
    with pytest.raises(ValueError, match=r"per-corner uv must have shape \(2, 3, 2\)"):
        uv_quality(mesh.points, mesh.triangulate().regular_faces[:2], np.zeros((3, 3, 2)))
    with pytest.raises(ValueError, match="NaN"):
        uv_quality(mesh.points, mesh.triangulate().regular_faces,
                   np.full((mesh.n_points, 2), np.nan))


# --- front ends ---------------------------------------------------------------------------


def test_uv_distortion_filter_matches_the_accessor(fine_sphere):
    alg = filters.UVDistortion()
    alg.SetInputData(fine_sphere)
    alg.SetSize((1024, 512))
    alg.Update()
    out = pv.wrap(alg.GetOutput())
    expected = fine_sphere.texmap.distortion(size=(1024, 512))
    for name in (ANGLE_DISTORTION, AREA_DISTORTION, MIRRORED, TEXEL_DENSITY):
        np.testing.assert_array_equal(out.cell_data[name], expected.cell_data[name])


def test_cli_quality_prints_the_summary_and_writes_the_arrays(tmp_path, capsys):
    pv.Sphere().texmap.spherical(up="z").save(tmp_path / "mapped.vtp")
    cli.main(["--quiet", "distortion", str(tmp_path / "mapped.vtp")])
    printed = capsys.readouterr().out
    assert "angle distortion: median" in printed and "coverage:" in printed
    assert "texel density" not in printed
    cli.main(["--quiet", "distortion", str(tmp_path / "mapped.vtp"), str(tmp_path / "judged.vtp"),
              "--size", "256", "128"])
    printed = capsys.readouterr().out
    assert "texel density:    median" in printed and "wrote" in printed
    judged = pv.read(tmp_path / "judged.vtp")
    assert {ANGLE_DISTORTION, AREA_DISTORTION, MIRRORED, TEXEL_DENSITY} <= set(judged.cell_data)
    pv.Sphere().save(tmp_path / "bare.vtp")
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "distortion", str(tmp_path / "bare.vtp")])
    assert "run `pvtexmap map spherical IN OUT`" in capsys.readouterr().err


def test_plot_uv_colours_the_layout_by_distortion(fine_sphere):
    coarse = pv.Sphere(theta_resolution=24, phi_resolution=12, direction=(0, 1, 0))
    mapped = coarse.texmap.spherical()
    plain = plot_uv(mapped, show=False, window_size=(300, 300))
    coloured = plot_uv(mapped, scalars=ANGLE_DISTORTION, clim=(1, 3), show=False,
                       window_size=(300, 300))
    plain_image = plain.screenshot(return_img=True)
    image = coloured.screenshot(return_img=True)
    plain.close()
    coloured.close()
    # the layout is white without scalars and coloured with them
    assert len(np.unique(image.reshape(-1, 3) // 16, axis=0)) > \
        len(np.unique(plain_image.reshape(-1, 3) // 16, axis=0)) + 10
    pl = plot_uv(mapped, scalars=TEXEL_DENSITY, texture=checker(128, 64), show=False)
    pl.close()
    with pytest.raises(ValueError, match="needs a texture size"):
        plot_uv(mapped, scalars=TEXEL_DENSITY, show=False)
    with pytest.raises(ValueError, match="no cell array 'Stretch'"):
        plot_uv(mapped, scalars="Stretch", show=False)


def test_a_named_uv_set_is_judged(fine_sphere):
    both = fine_sphere.texmap.planar(name="Planar")  # active; the spherical set is kept
    named = both.texmap.distortion(tcoords="Texture Coordinates", size=(1024, 512))
    expected = fine_sphere.texmap.distortion(size=(1024, 512))
    for name in (ANGLE_DISTORTION, AREA_DISTORTION, MIRRORED, TEXEL_DENSITY):
        np.testing.assert_array_equal(named.cell_data[name], expected.cell_data[name])
    spherical = fine_sphere.texmap.uv_quality()
    assert both.texmap.uv_quality(tcoords="Texture Coordinates") == spherical
    assert both.texmap.uv_quality().overlapping > 0  # the planar set folds the sphere over
    with pytest.raises(ValueError, match="no point array 'nope'.*'Planar'"):
        both.texmap.distortion(tcoords="nope")


def test_cli_quality_refuses_a_format_without_cell_arrays(tmp_path, capsys):
    mesh = pv.Sphere().texmap.spherical(up="z").texmap.planar(name="Planar")
    mesh.save(tmp_path / "mapped.vtp")
    for output in ("judged.obj", "judged.glb"):
        with pytest.raises(SystemExit) as stop:
            cli.main(["--quiet", "distortion", str(tmp_path / "mapped.vtp"),
                      str(tmp_path / output)])
        assert stop.value.code == 2
        message = capsys.readouterr().err
        assert "cannot hold" in message and f"'{ANGLE_DISTORTION}'" in message, message
        assert "write .vtp" in message
        assert not (tmp_path / output).exists()
    cli.main(["--quiet", "distortion", str(tmp_path / "mapped.vtp"), str(tmp_path / "judged.vtp"),
              "--tcoords", "Texture Coordinates"])
    printed = capsys.readouterr().out
    assert str(mesh.texmap.uv_quality(tcoords="Texture Coordinates")) in printed
    judged = pv.read(tmp_path / "judged.vtp")
    expected = mesh.texmap.distortion(tcoords="Texture Coordinates")
    np.testing.assert_array_equal(judged.cell_data[ANGLE_DISTORTION],
                                  expected.cell_data[ANGLE_DISTORTION])
    assert TEXEL_DENSITY not in judged.cell_data


def test_uv_quality_takes_the_scale_of_distortion(tmp_path, capsys):
    # a plane mapped to the unit square: its UV scale is 1 / its area; against twice that
    # scale every triangle's area distortion is exactly 0.5, on every front end
    plane = pv.Plane(i_size=2, j_size=2, i_resolution=3, j_resolution=3).triangulate()
    mapped = plane.texmap.planar()
    own = mapped.texmap.uv_quality()
    halved = mapped.texmap.uv_quality(scale=0.5)  # UV area 1 on surface area 4: 0.25 own
    assert own.area_median == pytest.approx(1.0) and halved.area_median == pytest.approx(0.5)
    assert halved.area_p95 == pytest.approx(0.5)
    cells = mapped.texmap.distortion(scale=0.5).cell_data[AREA_DISTORTION]
    np.testing.assert_allclose(cells, 0.5, rtol=1e-6)
    mapped.save(tmp_path / "plane.vtp")
    cli.main(["--quiet", "distortion", str(tmp_path / "plane.vtp"), "--scale", "0.5"])
    assert "area distortion:  median 0.5, p95 0.5" in capsys.readouterr().out
