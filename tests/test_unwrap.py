"""Unwrapping: topology checks, atlases without mirrored charts, texture-aware
decimation, and PyMeshLab kept out of the caller's process (flattening:
test_flatten.py).

Tests that run PyMeshLab take the ``meshlab`` fixture and skip without it; the
rest of the file runs either way.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
import xatlas
from pyvista import examples

import pvtexmap
import pvtexmap.atlas as atlas_module
from pvtexmap import cli, filters, meshlab, sample_texture, uv_distortion, uv_quality
from pvtexmap.names import ATLAS_SIZE, CHART_IDS, ORIGINAL_IDS, TCOORDS
from pvtexmap.quality import uv_coverage
from pvtexmap.textures import checker
from pvtexmap.topology import components, describe, split_non_manifold


def fin():
    """A box with a square sheet along one of its edges: two non-manifold edges."""
    box = pv.Cube().triangulate().subdivide(2)
    sheet = pv.Plane(center=(0.5, 0, 1.0), direction=(0, 1, 0), i_size=1, j_size=1,
                     i_resolution=4, j_resolution=4).triangulate()
    return (box + sheet).clean()


def annulus():
    return pv.Disc(inner=0.3, outer=1.0, r_res=4, c_res=24).triangulate()


def torus_with_hole():
    """One boundary loop and one handle: a torus with two adjacent triangles removed."""
    torus = pv.ParametricTorus(u_res=24, v_res=12).clean()
    return torus.remove_cells([0, 1])


# --- topology -------------------------------------------------------------------------


def test_components_number_sets_by_their_smallest_member():
    labels, count = components(6, [5, 1, 3], [4, 0, 4])
    assert labels.tolist() == [0, 0, 1, 2, 2, 2] and count == 3
    with pytest.raises(ValueError, match="outside 0..5"):
        components(6, [0], [6])


@pytest.mark.parametrize("name, make, expected", [
    ("hemisphere", lambda: pv.Sphere(end_phi=90).clean(),
     dict(pieces=1, boundary_loops=1, euler=1)),
    ("sphere", lambda: pv.Sphere(), dict(pieces=1, boundary_loops=0, euler=2)),
    ("torus", lambda: pv.ParametricTorus().clean(), dict(pieces=1, boundary_loops=0, euler=0)),
    ("annulus", annulus, dict(pieces=1, boundary_loops=2, euler=0)),
    ("torus with a hole", torus_with_hole, dict(pieces=1, boundary_loops=1, euler=-1)),
    ("fin", fin, dict(non_manifold_edges=2)),
])
def test_describe_known_shapes(name, make, expected):
    mesh = make()
    topology = describe(mesh.regular_faces, mesh.n_points)
    for key, value in expected.items():
        assert getattr(topology, key) == value, (name, key, topology)


def test_describe_finds_the_touching_point_and_reversed_triangles(touching_spheres):
    topology = describe(touching_spheres.regular_faces, touching_spheres.n_points)
    assert (topology.non_manifold_vertices, topology.non_manifold_edges) == (1, 0)
    assert not topology.manifold
    disc = np.array([[0, 1, 2], [0, 2, 3]])
    assert describe(disc, 4).misoriented_edges == 0
    assert describe(np.array([[0, 1, 2], [0, 3, 2]]), 4).misoriented_edges == 1
    assert describe(np.array([[0, 0, 1], [0, 1, 2]]), 3).degenerate == 1


def test_split_non_manifold_gives_each_fan_a_point(touching_spheres):
    mesh = fin()
    for surface in (mesh, touching_spheres):
        split = split_non_manifold(surface.regular_faces, surface.n_points)
        after = describe(split.triangles, surface.n_points + split.source.size)
        assert after.manifold and after.non_manifold_edges == 0
        # same triangles at the same places, only re-pointed at copies
        points = np.concatenate([surface.points, surface.points[split.source]])
        np.testing.assert_array_equal(points[split.triangles],
                                      surface.points[surface.regular_faces])
    split = split_non_manifold(touching_spheres.regular_faces, touching_spheres.n_points)
    assert split.source.size == 1  # one copy of the touching point, nothing else


# --- PyMeshLab in a process of its own ------------------------------------------------


@pytest.fixture
def worker(tmp_path, monkeypatch):
    """Replace the PyMeshLab worker by a script of the test's own."""
    def use(source):
        script = tmp_path / "worker.py"
        script.write_text(source)
        monkeypatch.setattr(meshlab, "_WORKER", script)
        monkeypatch.setattr(meshlab, "available", lambda: True)
    return use


def test_without_pymeshlab_the_error_names_the_extra(hemisphere, monkeypatch):
    monkeypatch.setattr(meshlab, "available", lambda: False)
    with pytest.raises(ImportError, match=r"pip install 'pvtexmap\[meshlab\]'"):
        hemisphere.texmap.planar().texmap.decimate(0.5)


def test_a_crash_in_the_worker_is_an_error_not_a_crash(worker, hemisphere):
    worker("import os, sys\nsys.stdin.buffer.read()\nos.abort()\n")
    with pytest.raises(ValueError, match="killed by SIGABRT during decimate.*yours is unaffected"):
        hemisphere.texmap.planar().texmap.decimate(0.5)


def test_a_filter_that_refuses_the_mesh_says_why(worker, hemisphere):
    worker("import sys\nsys.stdin.buffer.read()\n"
           "print('Failed to apply filter: no texture', file=sys.stderr)\nsys.exit(3)\n")
    with pytest.raises(ValueError, match="PyMeshLab refused the mesh for decimate.*no texture"):
        hemisphere.texmap.planar().texmap.decimate(0.5)


def test_the_worker_imports_only_numpy_and_pymeshlab(run_python):
    source = (meshlab._WORKER).read_text()
    imports = {line.split()[1].split(".")[0] for line in source.splitlines()
               if line.strip().startswith(("import ", "from "))}
    assert imports == {"io", "sys", "numpy", "pymeshlab"}
    # and pvtexmap.meshlab itself loads neither pyvista nor VTK nor PyMeshLab (in a fresh
    # process away from the sources, so the installed package is what is imported)
    code = ("import sys, pvtexmap.meshlab\n"
            "print(sorted(m for m in ('vtkmodules', 'pyvista', 'pymeshlab') if m in sys.modules))")
    assert run_python(code) == "[]"


# --- atlas ----------------------------------------------------------------------------


@pytest.fixture
def spy_atlas(monkeypatch):
    """Atlas of a mesh with xatlas's own layout beside it: the corners before unmirroring
    and xatlas's atlas size (one xatlas run for both)."""
    seen = {}
    real = atlas_module._unmirror

    def spy(corner_uv, charts, atlases, width, height, gap):
        seen.update(raw=corner_uv.copy(), size=(width, height))
        return real(corner_uv, charts, atlases, width, height, gap)

    monkeypatch.setattr(atlas_module, "_unmirror", spy)

    def run(mesh, **options):
        out = mesh.texmap.atlas(**options)
        return out, seen["raw"], seen["size"]

    return run


def judge(mesh, corner_uv, size):
    return uv_quality(mesh.points, mesh.regular_faces, corner_uv, size=size)


@pytest.mark.parametrize("surface", ["touching_spheres", "cow", "hills"])
def test_atlas_bars_no_mirrored_chart_and_xatlas_coverage(surface, request, spy_atlas,
                                                          unchanged):
    mesh = request.getfixturevalue(surface)
    with unchanged(mesh):
        out, raw, size = spy_atlas(mesh)
    ours = judge(out, out.active_texture_coordinates[out.regular_faces], size)
    theirs = judge(mesh, raw, size)
    assert theirs.mirrored > 0  # xatlas mirrors charts of this mesh: the test means something
    assert ours.mirrored == 0
    # flipping adds no overlap (xatlas's own layout of the cow has 8 overlapping triangles)
    assert ours.overlapping <= theirs.overlapping
    assert ours.overlapping == 0 or surface == "cow"
    # on xatlas's own texel grid the flipped charts cover exactly the texels they did
    assert ours.coverage >= theirs.coverage
    assert uv_coverage(raw) - 2e-3 <= uv_coverage(out.active_texture_coordinates[out.regular_faces])
    uv = out.active_texture_coordinates
    assert uv.min() >= 0 and uv.max() <= 1
    assert tuple(out.field_data[ATLAS_SIZE]) == size  # nothing had to grow
    # on a texture of that shape xatlas's charts are close to conformal
    assert judge(out, uv[out.regular_faces], size).angle_median < 1.05
    # flipping changes no chart's shape in texels (it transposes charts on a W x H atlas,
    # so in the unit square it would): per-triangle distortion there is xatlas's
    mapped = uv_distortion(out.points, out.regular_faces, out.active_texture_coordinates,
                           size=size)
    np.testing.assert_allclose(mapped.angle, uv_distortion(mesh.points, mesh.regular_faces,
                                                           raw, size=size).angle, rtol=1e-4)


def test_atlas_moves_charts_that_cannot_flip_in_place(spy_atlas):
    # the ant's xatlas packing nests charts so tightly that flipping in place is not
    # enough: charts move (and the atlas is packed anew), in xatlas's atlas all the same
    ant = examples.load_ant()
    out, raw, size = spy_atlas(ant)
    ours = judge(out, out.active_texture_coordinates[out.regular_faces], size)
    theirs = judge(ant, raw, size)
    assert theirs.mirrored > 0.3 * ant.n_cells
    assert ours.mirrored == 0 and ours.overlapping == 0
    assert ours.coverage >= theirs.coverage


def test_unmirror_off_keeps_xatlas_layout(touching_spheres):
    out = touching_spheres.texmap.atlas(unmirror=False)
    # xatlas sees the mesh centred and scaled by the power of two that brings the median
    # edge length to [1, 2)
    points, tri = touching_spheres.points.astype(np.float64), touching_spheres.regular_faces
    edges = np.linalg.norm(points[tri] - points[tri[:, [1, 2, 0]]], axis=2)
    scale = 2.0 ** -np.floor(np.log2(np.median(edges)))
    a = xatlas.Atlas()
    a.add_mesh(((points - (points.min(0) + points.max(0)) / 2) * scale).astype(np.float32),
               tri.astype(np.uint32))
    a.generate()
    _, indices, uvs = a[0]
    np.testing.assert_allclose(out.active_texture_coordinates[out.regular_faces], uvs[indices],
                               atol=1e-7)
    assert out.texmap.uv_quality().mirrored > 0


def test_chart_ids_follow_the_charts(touching_spheres):
    out = touching_spheres.texmap.atlas()
    charts = out.cell_data[CHART_IDS]
    assert charts.dtype == np.int32 and charts.min() == 0 and charts.max() > 3
    # triangles that share an output point (the same texture coordinates) share a chart
    tri = out.regular_faces
    point_chart = np.full(out.n_points, -1)
    point_chart[tri.ravel()] = np.repeat(charts, 3)
    assert (point_chart[tri] == charts[:, None]).all()
    # and every chart is one piece of the layout
    labels, _ = components(out.n_points, np.r_[tri[:, 0], tri[:, 1]], np.r_[tri[:, 1], tri[:, 2]])
    for chart in np.unique(charts):
        assert np.unique(labels[tri[charts == chart].ravel()]).size == 1


def test_chart_ids_with_verts_and_lines_and_filter():
    mesh = pv.Sphere(theta_resolution=12, phi_resolution=12)
    mixed = mesh + pv.PolyData(np.array([[2.0, 0, 0]]))  # a vertex cell first
    out = mixed.texmap.atlas()
    assert out.cell_data[CHART_IDS][0] == -1 and (out.cell_data[CHART_IDS][1:] >= 0).all()
    alg = filters.TextureMapToAtlas()
    alg.SetInputData(mesh)
    alg.UnmirrorOff()
    alg.SetOptions({"padding": 2})
    alg.Update()
    assert pv.wrap(alg.GetOutput()).cell_data[CHART_IDS].max() >= 1


def test_atlas_repair_cuts_non_manifold_vertices_and_edges(touching_spheres, unchanged):
    for mesh in (touching_spheres, fin()):
        mesh.cell_data["cid"] = np.arange(mesh.n_cells)
        with unchanged(mesh):
            out = mesh.texmap.atlas(repair=True)
        np.testing.assert_array_equal(out.cell_data["cid"], np.arange(mesh.n_cells))
        np.testing.assert_array_equal(out.points[out.regular_faces],
                                      mesh.points[mesh.regular_faces])
        assert describe(out.regular_faces, out.n_points).manifold
        assert out.texmap.uv_quality().mirrored == 0


def test_atlas_core_function_agrees_with_the_accessor(touching_spheres):
    atlas = pvtexmap.atlas_charts(touching_spheres.points, touching_spheres.regular_faces)
    out = touching_spheres.texmap.atlas()
    np.testing.assert_allclose(out.active_texture_coordinates[out.regular_faces], atlas.uv,
                               atol=1e-6)
    np.testing.assert_array_equal(out.cell_data[CHART_IDS], atlas.charts)
    np.testing.assert_array_equal(pvtexmap.atlas_uv(touching_spheres.points,
                                                    touching_spheres.regular_faces), atlas.uv)
    with pytest.raises(TypeError, match="repair must be True or False"):
        pvtexmap.atlas_charts(touching_spheres.points, touching_spheres.regular_faces, repair="no")


def test_cli_atlas_repair_and_no_unmirror(tmp_path, touching_spheres):
    touching_spheres.save(tmp_path / "in.vtp")
    cli.main(["--quiet", "map", "atlas", str(tmp_path / "in.vtp"), str(tmp_path / "a.vtp"),
              "--repair"])
    cli.main(["--quiet", "map", "atlas", str(tmp_path / "in.vtp"), str(tmp_path / "b.vtp"),
              "--no-unmirror"])
    repaired, raw = pv.read(tmp_path / "a.vtp"), pv.read(tmp_path / "b.vtp")
    assert repaired.texmap.uv_quality().mirrored == 0 and raw.texmap.uv_quality().mirrored > 0
    assert CHART_IDS in repaired.cell_data


# --- decimate -------------------------------------------------------------------------


@pytest.fixture
def atlas_sphere():
    sphere = pv.Sphere(theta_resolution=120, phi_resolution=120)
    mapped = sphere.texmap.atlas()
    mapped.point_data["height"] = mapped.points[:, 2].copy()
    mapped.point_data["label"] = np.arange(mapped.n_points)
    return mapped


def barycentric(corners, points):
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    v0, v1, v2 = b - a, c - a, points - a
    d00, d01, d11 = (v0 * v0).sum(1), (v0 * v1).sum(1), (v1 * v1).sum(1)
    d20, d21 = (v2 * v0).sum(1), (v2 * v1).sum(1)
    den = d00 * d11 - d01 * d01
    w1, w2 = (d11 * d20 - d01 * d21) / den, (d00 * d21 - d01 * d20) / den
    return np.column_stack([1 - w1 - w2, w1, w2])


def original_uv_at(mapped, points, charts):
    """The original mesh's texture coordinates at the places nearest to ``points``, on the
    triangles of the given charts (at a seam both sides are nearest; the chart decides)."""
    uv = np.empty((len(points), 2))
    for chart in np.unique(charts):
        cells = np.flatnonzero(mapped.cell_data[CHART_IDS] == chart)
        part = mapped.extract_cells(cells).extract_surface(algorithm="dataset_surface")
        rows = charts == chart
        ids, closest = part.find_closest_cell(points[rows], return_closest_point=True)
        tri = part.regular_faces[ids]
        w = barycentric(part.points[tri].astype(np.float64), closest)
        uv[rows] = (w[:, :, None] * part.active_texture_coordinates[tri]).sum(axis=1)
    return uv


def test_decimate_bar_keeps_uvs_within_the_charts(atlas_sphere, meshlab, unchanged):
    with unchanged(atlas_sphere):
        small = atlas_sphere.texmap.decimate(0.9)
    assert small.n_cells == pytest.approx(0.1 * atlas_sphere.n_cells, rel=0.02)
    tri = small.regular_faces
    corners = small.points[tri.ravel()].astype(np.float64)
    corner_uv = small.active_texture_coordinates[tri.ravel()].astype(np.float64)
    before = original_uv_at(atlas_sphere, corners, np.repeat(small.cell_data[CHART_IDS], 3))
    image = checker(512, 512, squares=16)
    same = (sample_texture(image, corner_uv, method="nearest")
            == sample_texture(image, before, method="nearest")).all(axis=1)
    assert same.mean() >= 0.97  # the misses lie on squares' edges
    # no corner left its chart: off by less than half a checker square anywhere
    assert np.abs(corner_uv - before).max() < 0.5 / 16
    q = small.texmap.uv_quality()
    assert q.mirrored == 0 and q.overlapping == 0


def test_decimate_carries_point_and_cell_data(atlas_sphere, meshlab):
    kept = atlas_sphere.texmap.decimate(0.8, optimal_placement=False)
    rows = kept.point_data["label"]  # the input point each one is, copied with its data
    np.testing.assert_array_equal(kept.points, atlas_sphere.points[rows])
    np.testing.assert_array_equal(kept.point_data["height"],
                                  atlas_sphere.point_data["height"][rows])
    # no point moved: every one records an input point, through the input's own ids (the
    # sphere before the atlas split it), as every split does
    np.testing.assert_array_equal(kept.point_data[ORIGINAL_IDS],
                                  atlas_sphere.point_data[ORIGINAL_IDS][rows])
    moved = atlas_sphere.texmap.decimate(0.8)
    assert (moved.point_data[ORIGINAL_IDS] == -1).mean() > 0.9
    # interpolated on the input surface: the height field follows the points
    np.testing.assert_allclose(moved.point_data["height"], moved.points[:, 2], atol=5e-3)
    normals = moved.point_data["Normals"]
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, rtol=1e-5)
    assert moved.point_data.active_normals_name == "Normals"
    # every triangle is what remains of an input cell of its chart
    assert set(np.unique(moved.cell_data[CHART_IDS])) <= set(np.unique(
        atlas_sphere.cell_data[CHART_IDS]))


def test_decimate_refuses_bad_input(atlas_sphere, unchanged):
    with pytest.raises(ValueError, match="no point array 'UV' for tcoords"):
        pv.Sphere().texmap.decimate(0.5, tcoords="UV")
    with unchanged(atlas_sphere):
        with pytest.raises(ValueError, match=r"in \[0, 1\)"):
            atlas_sphere.texmap.decimate(1.5)
        with pytest.raises(TypeError, match="target_reduction must be a number"):
            atlas_sphere.texmap.decimate("half")
        with pytest.raises(TypeError, match="optimal_placement must be True or False"):
            atlas_sphere.texmap.decimate(0.5, optimal_placement="yes")
    with pytest.raises(ValueError, match="shared by three or more"):
        fin().texmap.planar().texmap.decimate(0.5)


def test_decimate_cli_and_filter(tmp_path, meshlab):
    mapped = pv.Sphere().texmap.atlas()
    mapped.save(tmp_path / "in.vtp")
    cli.main(["--quiet", "decimate", str(tmp_path / "in.vtp"), str(tmp_path / "out.vtp"),
              "--target-reduction", "0.5"])
    out = pv.read(tmp_path / "out.vtp")
    assert out.n_cells == pytest.approx(mapped.n_cells / 2, rel=0.02)
    alg = filters.DecimateTextured()
    alg.SetInputData(mapped)
    alg.SetTargetReduction(0.75)
    alg.Update()
    assert alg.GetOutput().GetNumberOfCells() == pytest.approx(mapped.n_cells / 4, rel=0.05)


def test_decimate_keeps_a_named_uv_set_and_the_cli_refuses_a_format_without_uvs(
        tmp_path, capsys, meshlab):
    mapped = pv.Sphere().texmap.atlas()
    both = mapped.texmap.planar(name="Planar")  # active; the atlas kept by name
    named = both.texmap.decimate(0.5, optimal_placement=False, tcoords=TCOORDS)
    expected = mapped.texmap.decimate(0.5, optimal_placement=False)
    assert named.point_data.active_texture_coordinates_name == TCOORDS
    np.testing.assert_array_equal(named.active_texture_coordinates,
                                  expected.active_texture_coordinates)
    both.save(tmp_path / "both.vtp")
    cli.main(["--quiet", "decimate", str(tmp_path / "both.vtp"), str(tmp_path / "out.glb"),
              "--target-reduction", "0.5", "--no-optimal-placement", "--tcoords", TCOORDS])
    back, _ = pvtexmap.read(tmp_path / "out.glb")
    assert back.n_cells == expected.n_cells
    pv.ParametricRandomHills(u_res=30, v_res=30).save(tmp_path / "hills.vtp")
    for command in (["decimate", str(tmp_path / "both.vtp")],
                    ["map", "flatten", str(tmp_path / "hills.vtp")]):
        with pytest.raises(SystemExit) as stop:
            cli.main(["--quiet", *command, str(tmp_path / "out.stl")])
        assert stop.value.code == 2
        assert "cannot hold the texture coordinates" in capsys.readouterr().err
        assert not (tmp_path / "out.stl").exists()
