"""The low mesh of a bake and the chain to a GLB; a bake's memory checked before it starts.

A detailed mesh without texture coordinates is decimated by VTK's quadric
decimation (no PyMeshLab), unwrapped, baked and written as a GLB that reads
back; a bake whose estimated peak exceeds the memory available (forged small
here, nothing is allocated) is refused on every front end, unless told to go
ahead.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from helpers import vtk_quiet

import pvtexmap
from pvtexmap import bake, cli, filters, meshlab, ops
from pvtexmap.names import NORMALS, ORIGINAL_IDS


def bumpy(theta=60, phi=50):
    """A unit-radius-0.5 sphere with bumps along its normals and no point data at all."""
    sphere = pv.Sphere(theta_resolution=theta, phi_resolution=phi)
    direction = sphere.points / np.linalg.norm(sphere.points, axis=1)[:, None]
    bumps = np.sin(9 * direction[:, 0]) * np.sin(9 * direction[:, 1]) * np.sin(9 * direction[:, 2])
    sphere.points = direction * (0.5 + 0.02 * bumps)[:, None]
    sphere.clear_data()
    return sphere


# --- decimate without texture coordinates ----------------------------------------------


def test_decimate_without_uvs_reaches_the_target_with_smooth_normals(unchanged):
    detailed = bumpy()
    detailed["height"] = detailed.points[:, 2].copy()
    detailed.cell_data["cell"] = np.arange(detailed.n_cells)
    with unchanged(detailed):
        low = detailed.texmap.decimate(0.9)
    assert low.n_cells == pytest.approx(0.1 * detailed.n_cells, rel=0.02)
    assert low.active_texture_coordinates is None
    normals = low.point_data[NORMALS]
    assert low.point_data.active_normals_name == NORMALS
    assert np.isfinite(normals).all() and np.isfinite(low.points).all()
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, rtol=1e-5)
    # smooth normals of the low surface itself: outward, close to the sphere's radial
    # direction (the bumps tilt them by a few degrees), and the surface stays on the
    # detailed one (bumps of 0.02 on a radius of 0.5)
    radial = low.points / np.linalg.norm(low.points, axis=1)[:, None]
    assert (normals * radial).sum(axis=1).min() > 0.9
    assert np.abs(np.linalg.norm(low.points, axis=1) - 0.5).max() < 0.03
    # point data interpolated on the input surface, cell data from the nearest input cell
    _, closest = detailed.find_closest_cell(low.points, return_closest_point=True)
    np.testing.assert_allclose(low["height"], closest[:, 2], atol=1e-6)
    centres = low.cell_centers().points
    nearest = detailed.find_closest_cell(centres)
    assert (low.cell_data["cell"] == nearest).mean() > 0.9
    moved = low.point_data[ORIGINAL_IDS] == -1
    kept = np.flatnonzero(~moved)
    np.testing.assert_array_equal(low.points[kept],
                                  detailed.points[low.point_data[ORIGINAL_IDS][kept]])


def test_decimate_without_uvs_welds_split_points_first():
    # the same sphere with its points split along a seam (as a mapping splits them) must
    # decimate as one closed surface: no boundary edges in the result
    split = bumpy().texmap.spherical()
    split.point_data.active_texture_coordinates_name = None
    del split.point_data["Texture Coordinates"]
    assert split.n_points > bumpy().n_points
    low = split.texmap.decimate(0.8)
    edges = low.extract_feature_edges(boundary_edges=True, feature_edges=False,
                                      manifold_edges=False, non_manifold_edges=False)
    assert edges.n_cells == 0


def test_decimate_without_uvs_needs_no_pymeshlab(monkeypatch):
    monkeypatch.setattr(meshlab, "available", lambda: False)
    low = bumpy().texmap.decimate(0.5)
    assert low.n_cells == pytest.approx(bumpy().n_cells / 2, rel=0.02)


def test_decimate_without_uvs_refuses_the_texture_options():
    detailed = bumpy()
    with pytest.raises(ValueError, match="optimal_placement, preserve_boundary tune the "
                                         "texture-aware decimation"):
        detailed.texmap.decimate(0.5, optimal_placement=False, preserve_boundary=True)
    with pytest.raises(ValueError, match=r"in \[0, 1\)"):
        detailed.texmap.decimate(1.0)
    with pytest.raises(TypeError, match="target_reduction must be a number"):
        detailed.texmap.decimate("half")
    broken = detailed.copy()
    broken.points[5] = np.nan
    with pytest.raises(ValueError, match="1 point.* with NaN or infinite coordinates"):
        broken.texmap.decimate(0.5)
    one = pv.PolyData(np.eye(3), [3, 0, 1, 2])
    with pytest.raises(ValueError, match="leaves none; decimate less"):
        one.texmap.decimate(0.9)


def test_quadric_decimation_takes_and_gives_arrays():
    from pvtexmap.meshdata import quadric_decimation

    def corners(points, triangles):  # each triangle as its corners' coordinates, any order
        return sorted(tuple(sorted(map(tuple, points[tri].tolist()))) for tri in triangles)

    grid = pv.Plane(i_resolution=20, j_resolution=20).triangulate()  # 800 triangles
    points, triangles = quadric_decimation(grid.points, grid.regular_faces, 0.5)
    assert points.dtype == np.float64 and triangles.dtype == np.int64
    assert triangles.shape == (400, 3) and 0 <= triangles.min() and triangles.max() < len(points)
    assert (points[:, 2] == 0).all()  # a flat surface stays flat
    np.testing.assert_array_equal(points.min(axis=0), [-0.5, -0.5, 0])  # and keeps its corners
    np.testing.assert_array_equal(points.max(axis=0), [0.5, 0.5, 0])
    kept = quadric_decimation(grid.points, grid.regular_faces, 0.0)  # renumbered, not changed
    assert corners(*kept) == corners(np.asarray(grid.points, np.float64), grid.regular_faces)
    with pytest.raises(ValueError, match=r"decimating 1 triangle\(s\) by 0.9 leaves none"):
        quadric_decimation(np.eye(3), np.array([[0, 1, 2]]), 0.9)


def test_decimate_without_uvs_on_the_cli_and_the_filter(tmp_path):
    detailed = bumpy()
    detailed.save(tmp_path / "detailed.vtp")
    cli.main(["--quiet", "decimate", str(tmp_path / "detailed.vtp"), str(tmp_path / "low.stl"),
              "--target-reduction", "0.75"])
    assert pv.read(tmp_path / "low.stl").n_cells == pytest.approx(detailed.n_cells / 4,
                                                                   rel=0.02)
    alg = filters.DecimateTextured()
    alg.SetInputData(detailed)
    alg.SetTargetReduction(0.75)
    alg.Update()
    out = pv.wrap(alg.GetOutput())
    expected = detailed.texmap.decimate(0.75)
    np.testing.assert_array_equal(out.points, expected.points)
    np.testing.assert_array_equal(out.regular_faces, expected.regular_faces)


# --- the chain ---------------------------------------------------------------------------


def test_the_chain_from_an_unmapped_mesh_to_a_glb(tmp_path):
    detailed = bumpy(120, 100)
    low = detailed.texmap.decimate(0.95).texmap.atlas().texmap.tangents()
    image, mask = low.texmap.bake_normal_map(detailed, size=256)
    assert bake.missed(mask) == 0
    # the map tilts the low normals: not flat (128, 128, 255) everywhere in the charts
    covered = (mask & pvtexmap.names.TEXEL_COVERED) > 0
    tilt = np.abs(image[covered][:, :2].astype(int) - 128).max(axis=1)
    assert np.percentile(tilt, 90) > 5
    low.texmap.save(tmp_path / "low.glb", normal_map=image)
    back, materials = pvtexmap.read(tmp_path / "low.glb")
    assert back.n_cells == low.n_cells
    np.testing.assert_array_equal(materials[0].normal_map, image)
    np.testing.assert_allclose(back.active_texture_coordinates, low.active_texture_coordinates,
                               atol=1e-6)
    np.testing.assert_allclose(back.points, low.points, atol=1e-6)


# --- memory ------------------------------------------------------------------------------


def test_bake_memory_is_texels_times_their_cost_and_triangles_times_theirs():
    assert bake.bake_memory((4, 2), 10, triangles=3) == 8 * 10 + 3 * bake.TRIANGLE_BYTES
    # a 16384 x 16384 normal map was measured at an 18.2 GB peak: the estimate covers it
    # without crying wolf
    needed = bake.bake_memory(16384, bake.NORMAL_MAP_TEXEL_BYTES, triangles=100_000)
    assert 18.2e9 < needed < 1.1 * 18.2e9


def test_available_memory_reads_memavailable():
    try:
        lines = open("/proc/meminfo").read().splitlines()
    except OSError:
        pytest.skip("no /proc/meminfo here")
    kib = next(int(line.split()[1]) for line in lines if line.startswith("MemAvailable:"))
    # the figure moves as other processes run; within 10% of a second reading
    assert bake.available_memory() == pytest.approx(kib * 1024, rel=0.1)


def test_available_memory_falls_back_to_sysconf(monkeypatch):
    def no_file(*args, **kwargs):
        raise OSError("no such file")

    monkeypatch.setattr("builtins.open", no_file)
    monkeypatch.setattr(bake.os, "sysconf", {"SC_AVPHYS_PAGES": 1000, "SC_PAGE_SIZE": 4096}.get)
    assert bake.available_memory() == 4_096_000


@pytest.fixture
def little_memory(monkeypatch):
    """Forge 50 MB of available memory: a 1024 x 1024 bake needs more."""
    monkeypatch.setattr(bake, "available_memory", lambda: 50_000_000)


@pytest.fixture
def meshes():
    low = pv.Plane(i_resolution=4, j_resolution=4).triangulate().texmap.planar()
    low["s"] = low.points[:, 0].copy()
    high = pv.Plane(i_resolution=8, j_resolution=8).triangulate()
    return low, high


def test_a_bake_too_large_for_the_memory_is_refused_unless_told(little_memory, meshes,
                                                                 unchanged):
    low, high = meshes
    texture = np.zeros((8, 8, 3), np.uint8)
    bakes = {
        "normal map": lambda **k: low.texmap.bake_normal_map(high, size=1024, **k),
        "bake": lambda **k: low.texmap.bake(arrays="s", size=1024, **k),
        "texture transfer": lambda **k: low.texmap.transfer_texture(low, texture, size=1024,
                                                                   **k),
    }
    for what, run in bakes.items():
        with unchanged(low):
            with pytest.raises(ValueError, match=rf"a 1024 x 1024 {what} needs about "
                               r"\d+\.\d MB of memory at its peak, but 50\.0 MB is available.*"
                               "check_memory=False"):
                run()
        assert run(check_memory=False).mask.shape == (1024, 1024)
    from pvtexmap.camera import camera_from_view

    camera = camera_from_view((0, 0, 3), (0, 0, 0), (0, 1, 0), 30, (64, 48))
    views = [(np.zeros((48, 64, 3), np.uint8), camera)] * 2
    with pytest.raises(ValueError, match=r"a 512 x 256 bake of views needs about 74\.7 MB"):
        low.texmap.bake_views(views, size=(512, 256))
    image, _ = low.texmap.bake_views(views, size=(512, 256), check_memory=False)
    assert image.shape == (256, 512, 3)
    # a smaller bake fits: a 256 x 256 normal map needs 4.8 MB
    assert low.texmap.bake_normal_map(high, size=256).mask.shape == (256, 256)
    with pytest.raises(TypeError, match="check_memory must be True or False"):
        low.texmap.bake_normal_map(high, size=256, check_memory="no")


def test_the_estimate_grows_with_the_options_and_the_meshes(monkeypatch, meshes):
    low, high = meshes
    low["v"] = low.points.copy()
    asked = []
    monkeypatch.setattr(bake, "require_memory", lambda needed, what: asked.append(needed))
    low.texmap.bake(arrays="s", size=64)
    low.texmap.bake(arrays=["s", "v"], size=64)
    source = high.copy()
    source["s"] = source.points[:, 0].copy()
    low.texmap.bake(arrays="s", size=64, source=source)
    low.texmap.bake_normal_map(high, size=64)
    low.texmap.bake_normal_map(high, size=64, dtype="float32")
    low.texmap.bake(arrays="s", size=64, check_memory=False)  # not even estimated
    texels, tri_low, tri_high = 64 * 64, low.n_cells, high.n_cells
    per_triangle = bake.TRIANGLE_BYTES
    assert asked == [
        texels * (bake.ARRAYS_TEXEL_BYTES + bake.COMPONENT_TEXEL_BYTES) + tri_low * per_triangle,
        texels * (bake.ARRAYS_TEXEL_BYTES + 4 * bake.COMPONENT_TEXEL_BYTES)
        + tri_low * per_triangle,
        texels * (bake.ARRAYS_TEXEL_BYTES + bake.COMPONENT_TEXEL_BYTES + bake.SOURCE_TEXEL_BYTES)
        + (tri_low + tri_high) * per_triangle,
        texels * bake.NORMAL_MAP_TEXEL_BYTES + (tri_low + tri_high) * per_triangle,
        texels * bake.FLOAT_NORMAL_MAP_TEXEL_BYTES + (tri_low + tri_high) * per_triangle,
    ]


def test_the_estimate_covers_what_numpy_allocates(meshes):
    # tracemalloc sees numpy's arrays (not the kernels' own buffers, which the estimate
    # also counts): their peak during a fully covered bake stays under the estimate
    import tracemalloc

    low, high = meshes
    high = high.compute_normals()
    low = low.texmap.tangents()
    size = 512
    for run, texel_bytes in [
            (lambda: ops.bake_normal_map(low, high=high, size=size), bake.NORMAL_MAP_TEXEL_BYTES),
            (lambda: ops.bake(low, arrays="s", size=size),
             bake.ARRAYS_TEXEL_BYTES + bake.COMPONENT_TEXEL_BYTES)]:
        tracemalloc.start()
        try:
            run()
            _, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        needed = bake.bake_memory(size, texel_bytes, triangles=low.n_cells + high.n_cells)
        assert 0.5 * needed < peak < needed


def test_the_filters_and_the_cli_check_the_memory_too(little_memory, meshes, tmp_path, capsys):
    low, high = meshes
    alg = filters.BakeNormalMap()
    alg.SetInputData(low)
    alg.SetHighData(high)
    alg.SetSize(1024)
    assert alg.GetCheckMemory() is True
    with vtk_quiet():
        assert not alg.Update()
    alg.SetCheckMemory(False)
    assert alg.Update()
    assert alg.GetOutput().GetDimensions() == (1024, 1024, 1)
    low.save(tmp_path / "low.vtp")
    high.save(tmp_path / "high.vtp")
    command = ["--quiet", "bake", "normal-map", str(tmp_path / "low.vtp"),
               str(tmp_path / "high.vtp"), str(tmp_path / "map.png"), "--size", "1024"]
    with pytest.raises(SystemExit) as stop:
        cli.main(command)
    assert stop.value.code == 2
    assert "pass --no-check-memory to go ahead anyway" in capsys.readouterr().err
    assert not (tmp_path / "map.png").exists()
    cli.main([*command, "--no-check-memory"])
    assert (tmp_path / "map.png").is_file()
