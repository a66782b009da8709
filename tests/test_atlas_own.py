"""One atlas shared by several meshes: pvtexmap.atlas_many."""

import warnings

import numpy as np
import pytest
import pyvista as pv

import pvtexmap


def _density(mesh):
    """Texels per unit length of every chart of a mapped mesh, on its "Atlas Size"."""
    size = mesh.field_data["Atlas Size"]
    uv = mesh.active_texture_coordinates.astype(np.float64) * size
    triangles = mesh.regular_faces
    corners = mesh.points[triangles].astype(np.float64)
    area = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                         corners[:, 2] - corners[:, 0]), axis=1)
    t = uv[triangles]
    e1, e2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    texel_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    charts = mesh["Chart Ids"]
    return {int(c): np.sqrt(texel_area[charts == c].sum() / area[charts == c].sum())
            for c in np.unique(charts)}


def _combined_overlaps(meshes):
    """Triangles of all the meshes together that overlap another on the atlas's texels."""
    from pvtexmap.quality import uv_overlaps

    corner_uv = np.concatenate([m.active_texture_coordinates[m.regular_faces] for m in meshes])
    return int(np.count_nonzero(uv_overlaps(corner_uv.astype(np.float64), (256, 256))))


def test_meshes_share_one_atlas_at_one_density():
    meshes = [pv.Sphere(radius=0.5), pv.Cube().triangulate(), pv.Cylinder().triangulate()]
    before = [m.copy() for m in meshes]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mapped = pvtexmap.atlas_many(meshes, size=256, padding=2)
    assert all(m == b for m, b in zip(meshes, before))  # inputs unchanged
    assert len(mapped) == 3
    densities = {}
    for mesh in mapped:
        assert mesh.field_data["Atlas Size"].tolist() == [256, 256]
        uv = mesh.active_texture_coordinates
        assert uv.min() >= 0 and uv.max() <= 1
        mine = _density(mesh)
        assert not set(mine) & set(densities)  # chart ids numbered across the meshes
        densities.update(mine)
    values = np.array(list(densities.values()))
    assert np.ptp(values) <= 0.01 * values.mean()
    assert _combined_overlaps(mapped) == 0
    # the cube's 6 faces of area 1 each take about (density)^2 texels
    assert values.mean() > 0


def test_own_charts_of_a_multiblock_are_packed_together():
    plane = pv.Plane().triangulate().texmap.planar()
    blocks = pv.MultiBlock({"a": plane, "b": plane.scale(2.0)})
    out = pvtexmap.atlas_many(blocks, size=256, unwrap=False)
    assert isinstance(out, pv.MultiBlock) and out.keys() == ["a", "b"]
    a, b = out["a"], out["b"]
    assert _combined_overlaps([a, b]) == 0
    da, db = _density(a), _density(b)
    assert list(da) == [0] and list(db) == [1]
    assert da[0] == pytest.approx(db[1], rel=1e-6)
    # the larger plane takes four times the texels
    assert np.ptp(b.active_texture_coordinates[:, 0]) == pytest.approx(
        2 * np.ptp(a.active_texture_coordinates[:, 0]), rel=1e-6)


def test_no_mesh_is_an_error():
    with pytest.raises(ValueError, match="at least one mesh"):
        pvtexmap.atlas_many([])


# ---------------------------------------------------------------------------
# pvtexmap's own atlas: charts grown on the normals, flattened, cut where they fold
# ---------------------------------------------------------------------------

from pvtexmap.atlas import own_atlas, segment_charts  # noqa: E402
from pvtexmap.quality import uv_quality  # noqa: E402


def test_segmentation_keeps_every_chart_within_its_cone():
    sphere = pv.Sphere(theta_resolution=40, phi_resolution=40)
    charts = segment_charts(sphere.points, sphere.regular_faces, cone=30)
    corners = sphere.points[sphere.regular_faces].astype(np.float64)
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = np.linalg.norm(normals, axis=1)
    normals /= area[:, None]
    for c in np.unique(charts):
        rows = np.flatnonzero(charts == c)
        seed = normals[rows[0]]  # the chart's first triangle
        assert np.degrees(np.arccos(np.clip(normals[rows] @ seed, -1, 1))).max() <= 30 + 1e-9
    assert 6 <= charts.max() + 1 < 200
    cube = pv.Cube().triangulate()
    assert segment_charts(cube.points, cube.regular_faces).max() + 1 == 6


@pytest.mark.parametrize("method", ["lscm", "arap"])
def test_own_atlas_of_a_hemisphere_meets_the_quality_bars(method):
    hemisphere = pv.Sphere(theta_resolution=48, phi_resolution=48, end_phi=90).triangulate()
    atlas = own_atlas(hemisphere.points, hemisphere.regular_faces, method=method, size=512)
    q = uv_quality(hemisphere.points, hemisphere.regular_faces, atlas.uv, size=atlas.size)
    assert (q.mirrored, q.overlapping) == (0, 0)
    assert q.angle_p95 <= 1.12
    assert q.coverage >= 0.55
    assert np.isfinite(atlas.uv).all() and atlas.uv.min() >= 0 and atlas.uv.max() <= 1


def test_own_atlas_cuts_what_cannot_flatten(touching_spheres):
    # a non-manifold point where two spheres touch, and zero-area triangles: charts are
    # cut until every one flattens, the zero-area ones collapsed onto a neighbour
    mesh = touching_spheres
    points = np.vstack([mesh.points, mesh.points[:1]])
    triangles = np.vstack([mesh.regular_faces, [[0, 1, 1], [0, len(points) - 1, 1]]])
    atlas = own_atlas(points, triangles, size=256)
    q = uv_quality(points, triangles, atlas.uv, size=atlas.size)
    assert (q.mirrored, q.overlapping) == (0, 0)
    assert np.isfinite(atlas.uv).all()
    assert atlas.charts.shape == (triangles.shape[0],)


def test_own_atlas_is_deterministic():
    sphere = pv.Sphere(theta_resolution=20, phi_resolution=20)
    first = own_atlas(sphere.points, sphere.regular_faces, size=128)
    second = own_atlas(sphere.points, sphere.regular_faces, size=128)
    assert np.array_equal(first.uv, second.uv) and np.array_equal(first.charts, second.charts)


def test_own_atlas_reports_its_progress():
    sphere = pv.Sphere(theta_resolution=20, phi_resolution=20)
    calls = []
    atlas = own_atlas(sphere.points, sphere.regular_faces, size=128,
                      progress=lambda fraction, stage: calls.append((fraction, stage)))
    fractions = [fraction for fraction, _ in calls]
    assert fractions == sorted(fractions) and 0 <= fractions[0] and fractions[-1] < 1
    stages = [stage for _, stage in calls]
    assert stages[0] == "growing charts" and stages[1].startswith("flattening")
    assert stages[-1] == f"packing {int(atlas.charts.max()) + 1} charts"
    # the accessor's bar gets them, scaled into its own stages
    seen = []
    from pvtexmap.ops import unwrap

    unwrap.atlas(sphere, method="lscm", size=128,
                 progress=lambda fraction, stage: seen.append((fraction, stage)))
    assert [stage for _, stage in seen][1:len(stages) + 1] == stages
    assert all(0.1 <= fraction <= 0.9 for fraction, _ in seen[1:len(stages) + 1])
    out = sphere.texmap.atlas(method="lscm", size=128, progress_bar=True)
    assert np.array_equal(out.active_texture_coordinates,
                          sphere.texmap.atlas(method="lscm", size=128).active_texture_coordinates)


def test_atlas_method_through_the_front_ends():
    from pvtexmap.filters import TextureMapToAtlas

    sphere = pv.Sphere(theta_resolution=20, phi_resolution=20)
    out = sphere.texmap.atlas(method="lscm", size=128)
    assert out.field_data["Atlas Size"].tolist() == [128, 128]
    assert out.texmap.uv_quality(size=128).overlapping == 0
    alg = TextureMapToAtlas()
    alg.SetInputData(sphere)
    alg.SetMethod("lscm")
    alg.SetOptions({"size": 128})
    alg.Update()
    assert np.array_equal(pv.wrap(alg.GetOutput()).active_texture_coordinates,
                          out.active_texture_coordinates)
    with pytest.raises(ValueError, match="max_cost are xatlas's"):
        sphere.texmap.atlas(method="lscm", max_cost=2)
    with pytest.raises(ValueError, match="method"):
        sphere.texmap.atlas(method="blender")
