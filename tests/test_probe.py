"""The barycentric probe: pvtexmap.probe.locate and surface_points, exactly on tiny
inputs, against VTK's cell locator and brute force on larger ones, round trips, and
the operations on every front end."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from hypothesis import given, settings
from hypothesis import strategies as st
from vtkmodules.vtkCommonCore import reference
from vtkmodules.vtkCommonDataModel import vtkCellLocator, vtkStaticCellLocator

from pvtexmap import cli
from pvtexmap.filters import LocatePoints, SurfacePointsFromUV
from pvtexmap.names import (BARYCENTRIC, CELL_IDS, CLOSEST_POINTS, CORNER_IDS, DISTANCE,
                            QUERY_IDS, SURFACE_HITS, TCOORDS, VALID_MASK)
from pvtexmap.probe import UvGrid, locate, surface_points

TRIANGLE = np.array([[0.0, 0, 0], [4, 0, 0], [0, 4, 0]])
TRI_UV = np.array([[0.0, 0], [1, 0], [0, 1]])


def _on(points, triangles, triangle, weights):
    return np.einsum("ik,ikd->id", weights, points[triangles[triangle]])


def _bumpy_sphere(resolution=40):
    """A sphere with bumps, spherical texture coordinates in float64 (split at the seam)."""
    mesh = pv.Sphere(theta_resolution=resolution, phi_resolution=resolution)
    mesh.points *= (1 + 0.1 * np.sin(5 * mesh.points[:, :1]) * np.cos(4 * mesh.points[:, 1:2]))
    mapped = mesh.texmap.spherical(up="z")
    mapped.point_data.set_array(np.asarray(mapped.active_texture_coordinates, np.float64), TCOORDS)
    mapped.point_data.active_texture_coordinates_name = TCOORDS
    return mapped


def _random_surface_points(points, triangles, n, seed):
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, triangles.shape[0], n)
    weights = rng.dirichlet([1, 1, 1], n)
    return _on(points, triangles, rows, weights)


# ---------------------------------------------------------------------------
# locate: exactly on one triangle
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("components", [1, 2, 3])
def test_locate_on_a_triangle_gives_the_area_ratios(components):
    # P = (1, 1, 2) above the triangle: S1/S = area(P', P2, P3)/S = 8/16 ... exactly
    tcoords = np.hstack([TRI_UV, [[0.0], [0.5], [1.0]]])[:, :components]
    found = locate(TRIANGLE, [[0, 1, 2]], [[1.0, 1.0, 2.0], [1.0, 1.0, -0.5]], tcoords=tcoords)
    np.testing.assert_array_equal(found.weights, [[0.5, 0.25, 0.25]] * 2)
    np.testing.assert_array_equal(found.point, [[1.0, 1.0, 0.0]] * 2)
    assert found.distance.tolist() == [2.0, 0.5]
    want = 0.5 * tcoords[0] + 0.25 * tcoords[1] + 0.25 * tcoords[2]
    np.testing.assert_array_equal(found.tcoords, [want] * 2)
    assert found.tcoords.shape == (2, components)


def test_locate_beside_a_triangle_and_beyond_max_distance():
    # beyond corner 1 (at sqrt(5)), and 3 below edge 0-1: further than 2.5
    found = locate(TRIANGLE, [[0, 1, 2]], [[6.0, -1.0, 0.0], [2.0, -3.0, 0.0]],
                   max_distance=2.5)
    assert found.triangle.tolist() == [0, -1]
    assert found.distance.tolist() == [5 ** 0.5, 0.0]
    np.testing.assert_array_equal(found.weights, [[0, 1, 0], [0, 0, 0]])
    np.testing.assert_array_equal(found.point, [[4, 0, 0], [0, 0, 0]])
    assert found.tcoords is None
    assert locate(TRIANGLE, [[0, 1, 2]], [[2.0, -3.0, 0.0]]).distance.tolist() == [3.0]


# ---------------------------------------------------------------------------
# locate on a real mesh: weights that give the points back, VTK's locators agree
# ---------------------------------------------------------------------------

def test_weights_reproduce_points_on_the_surface_to_1e_12():
    mesh = _bumpy_sphere(60)
    points, triangles = np.asarray(mesh.points, np.float64), mesh.regular_faces
    queries = _random_surface_points(points, triangles, 20000, seed=1)
    found = locate(points, triangles, queries)
    assert (found.triangle >= 0).all()
    np.testing.assert_allclose(_on(points, triangles, found.triangle, found.weights), queries,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(found.point, queries, rtol=0, atol=1e-12)
    assert found.distance.max() < 1e-12
    assert (found.weights >= 0).all()
    np.testing.assert_allclose(found.weights.sum(axis=1), 1, atol=1e-15)


@pytest.mark.parametrize("locator", [vtkCellLocator, vtkStaticCellLocator])
def test_locate_agrees_with_vtks_cell_locator(locator):
    mesh = _bumpy_sphere(30)
    points, triangles = np.asarray(mesh.points, np.float64), mesh.regular_faces
    rng = np.random.default_rng(2)
    queries = (_random_surface_points(points, triangles, 2000, seed=3)
               + rng.normal(scale=0.05, size=(2000, 3)))
    found = locate(points, triangles, queries)
    vtk_locator = locator()
    vtk_locator.SetDataSet(mesh)
    vtk_locator.BuildLocator()
    cells, distances = [], []
    for q in queries:
        closest, cell, sub, d2 = [0.0, 0.0, 0.0], reference(0), reference(0), reference(0.0)
        vtk_locator.FindClosestPoint(q, closest, cell, sub, d2)
        cells.append(int(cell))
        distances.append(float(d2) ** 0.5)
    cells, distances = np.array(cells), np.array(distances)
    np.testing.assert_allclose(found.distance, distances, rtol=1e-9, atol=1e-12)
    same = found.triangle == cells
    assert same.mean() > 0.9
    # where VTK names another cell, the closest point is on an edge or corner both share:
    # a tie (up to rounding), the same distance from either cell
    for row in np.flatnonzero(~same):
        theirs = locate(points, triangles[[cells[row]]], queries[row:row + 1])
        assert theirs.distance[0] == pytest.approx(found.distance[row], rel=1e-12, abs=1e-15)


coordinate = st.floats(-4, 4, allow_nan=False, width=32)


@settings(deadline=None, max_examples=60)
@given(st.lists(st.tuples(*[st.tuples(coordinate, coordinate, coordinate)] * 3), min_size=1,
                max_size=10),
       st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=1, max_size=6))
def test_locate_property_the_point_is_the_weighted_corners(corners, queries):
    points = np.array(corners, np.float64).reshape(-1, 3)
    triangles = np.arange(len(points)).reshape(-1, 3)
    tcoords = points[:, :2] * 0.1 + 0.5
    found = locate(points, triangles, queries, tcoords=tcoords)
    np.testing.assert_allclose(found.point, _on(points, triangles, found.triangle, found.weights),
                               atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(found.point - np.array(queries), axis=1),
                               found.distance, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(found.tcoords, found.point[:, :2] * 0.1 + 0.5, atol=1e-12)


# ---------------------------------------------------------------------------
# surface_points: texture space back to the surface
# ---------------------------------------------------------------------------

def test_surface_points_on_a_triangle_is_the_area_ratio_rule():
    # uv (0.25, 0.5): S1/S = 0.25, S2/S = 0.25, S3/S = 0.5 in texture space
    found = surface_points(TRIANGLE + [[0, 0, 0], [0, 0, 0], [0, 0, 2]], [[0, 1, 2]], TRI_UV,
                           [[0.25, 0.5], [0.75, 0.75], [-0.5, 0.5]])
    assert found.triangle.tolist() == [0, -1, -1]
    assert found.hits.tolist() == [1, 0, 0]
    np.testing.assert_array_equal(found.weights, [[0.25, 0.25, 0.5], [0, 0, 0], [0, 0, 0]])
    np.testing.assert_array_equal(found.point, [[1.0, 2.0, 1.0], [0, 0, 0], [0, 0, 0]])


def test_one_chart_counts_once_on_its_edges_and_corners():
    grid = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
    points, triangles = np.asarray(grid.points, np.float64), grid.regular_faces
    uv = points[:, :2] + 0.5
    # a shared corner (6 triangles), a shared edge, the outline's corner and edge
    queries = [[0.5, 0.5], [0.375, 0.25], [1.0, 1.0], [0.0, 0.6], [1.0 + 1e-14, 0.3]]
    found = surface_points(points, triangles, uv, queries)
    assert found.hits.tolist() == [1] * 5
    np.testing.assert_allclose(found.point[:, :2], np.array(queries) - 0.5, atol=1e-13)


def test_the_probes_give_the_same_bits_on_one_and_two_threads(on_one_and_two_threads):
    one, two = on_one_and_two_threads(
        "import numpy as np, pyvista as pv\n"
        "from pvtexmap.probe import locate, surface_points\n"
        "m = pv.Sphere(theta_resolution=120, phi_resolution=120).texmap.spherical(up='z')\n"
        "p, t, uv = m.points, m.regular_faces, m.active_texture_coordinates\n"
        "rng = np.random.default_rng(0)\n"
        "found = locate(p, t, rng.normal(size=(20000, 3)) * 0.4, tcoords=uv)\n"
        "back = surface_points(p, t, uv, rng.random((20000, 2)), every=True)\n"
        "np.savez(OUT, *found, *back)\n")
    assert sorted(one.files) == sorted(two.files) and len(one.files) == 10
    for name in one.files:
        np.testing.assert_array_equal(one[name], two[name])


def test_overlapping_charts_are_reported():
    # a square's two triangles, and a mirrored copy one unit up stacked on them in uv
    square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    points = np.vstack([square, square + [0, 0, 1]])
    triangles = np.array([[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]])
    uv = np.vstack([square[:, :2], square[:, :2]])
    uv[4:, 0] = 1 - uv[4:, 0]  # the copy is mirrored in u
    grid = UvGrid(points, triangles, uv)
    queries = [[0.25, 0.5], [0.5, 0.5], [2.0, 2.0]]
    first = grid.surface_points(queries)
    assert first.hits.tolist() == [2, 2, 0]
    assert first.triangle.tolist() == [1, 0, -1]
    every = grid.surface_points(queries, every=True)
    assert every.query.tolist() == [0, 0, 1, 1]
    assert every.hits.tolist() == [2, 2, 2, 2]
    np.testing.assert_allclose(every.point, [[0.25, 0.5, 0], [0.75, 0.5, 1], [0.5, 0.5, 0],
                                             [0.5, 0.5, 1]], atol=1e-15)
    assert every.triangle[:2].tolist() == [1, 2]


def test_a_sliver_of_a_layout_gets_a_grid_all_the_same():
    # 2000 triangles in a strip 1e-12 high in texture space: the grid's cells stay square
    # in number (at most one per triangle), the lookups exact
    x = np.linspace(0.0, 1.0, 1001)
    points = np.vstack([np.column_stack([x, np.zeros_like(x), np.zeros_like(x)]),
                        np.column_stack([x, np.ones_like(x), np.zeros_like(x)])])
    uv = points[:, :2] * [1.0, 1e-12]
    i = np.arange(1000)
    triangles = np.vstack([np.column_stack([i, i + 1, i + 1002]),
                           np.column_stack([i, i + 1002, i + 1001])])
    queries = np.column_stack([np.linspace(0.0005, 0.9995, 500), np.full(500, 0.25e-12)])
    found = surface_points(points, triangles, uv, queries)
    assert (found.hits == 1).all()
    np.testing.assert_allclose(found.point, np.column_stack([queries[:, 0], np.full(500, 0.25),
                                                             np.zeros(500)]), atol=1e-12)


def test_surface_points_of_locates_texture_coordinates_returns_the_points():
    # an atlas: many charts, whose outlines (seams) are queried too
    mesh = _bumpy_sphere(40).texmap.atlas()
    points, triangles = np.asarray(mesh.points, np.float64), mesh.regular_faces
    uv = np.asarray(mesh.active_texture_coordinates, np.float64)
    queries = _random_surface_points(points, triangles, 20000, seed=4)
    on_edges = _on(points, triangles, np.arange(500), np.tile([[0.5, 0.5, 0.0]], (500, 1)))
    queries = np.vstack([queries, on_edges, points[triangles[:500, 0]]])
    found = locate(points, triangles, queries, tcoords=uv)
    back = surface_points(points, triangles, uv, found.tcoords)
    assert (back.triangle >= 0).all() and back.hits.max() == 1  # xatlas's charts never overlap
    np.testing.assert_allclose(back.point, queries, rtol=0, atol=1e-12)


def test_the_round_trip_fails_only_where_charts_overlap():
    # spherical coordinates overlap a little around the poles (where a pole corner takes
    # its triangle's mean u): there surface_points reports two surface points
    mesh = _bumpy_sphere(50)
    points, triangles = np.asarray(mesh.points, np.float64), mesh.regular_faces
    uv = np.asarray(mesh.active_texture_coordinates)
    queries = _random_surface_points(points, triangles, 20000, seed=5)
    found = locate(points, triangles, queries, tcoords=uv)
    back = surface_points(points, triangles, uv, found.tcoords)
    alone = back.hits == 1
    assert (back.hits >= 1).all() and 0 < (~alone).sum() < 200
    assert (np.abs(points[triangles[back.triangle[~alone]]][..., 2]) > 0.45).all()  # poles
    np.testing.assert_allclose(back.point[alone], queries[alone], rtol=0, atol=1e-12)
    every = surface_points(points, triangles, uv, found.tcoords[~alone], every=True)
    error = np.linalg.norm(every.point - queries[~alone][every.query], axis=1)
    assert (np.bincount(every.query, error < 1e-12) == 1).all()  # one of them is the point


def test_surface_points_matches_brute_force_on_an_atlas():
    mesh = pv.Sphere(theta_resolution=24, phi_resolution=24).texmap.atlas()
    points, triangles = np.asarray(mesh.points, np.float64), mesh.regular_faces
    uv = np.asarray(mesh.active_texture_coordinates, np.float64)
    queries = np.random.default_rng(5).random((3000, 2))
    found = surface_points(points, triangles, uv, queries)
    a, b, c = (uv[triangles[:, k]][None] for k in range(3))
    q = queries[:, None]

    def cross(x, y):
        return x[..., 0] * y[..., 1] - x[..., 1] * y[..., 0]

    whole = cross(b - a, c - a)
    w = np.stack([cross(b - q, c - q), cross(c - q, a - q), cross(a - q, b - q)], -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = w / whole[..., None]
    inside = (w >= -1e-9).all(-1) & (whole != 0)
    assert 0.2 < (found.triangle >= 0).mean() < 1  # an atlas leaves gaps
    np.testing.assert_array_equal(found.triangle >= 0, inside.any(axis=1))
    rows = np.flatnonzero(inside.any(axis=1))
    assert inside[rows, found.triangle[rows]].all()
    # no lower triangle id covers it at another surface point
    np.testing.assert_array_equal(found.triangle[rows], inside[rows].argmax(axis=1))


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("call, error, match", [
    (lambda: locate(TRIANGLE, [[0, 1, 2]], [[0, 0, np.nan]]), ValueError, "NaN"),
    (lambda: locate(TRIANGLE, [[0, 1, 2]], np.zeros((0, 3))), ValueError, "empty"),
    (lambda: locate(TRIANGLE, [[0, 1, 2]], [[0, 0, 1]], tcoords=np.zeros((3, 4))),
     ValueError, "1 or 2 or 3"),
    (lambda: locate(TRIANGLE, [[0, 1, 2]], [[0, 0, 1]], tcoords=[[0, 0], [1, 0], [0, np.inf]]),
     ValueError, "NaN or infinite"),
    (lambda: locate(TRIANGLE, [[0, 1, 2]], [[0, 0, 1]], max_distance=0), ValueError, "> 0"),
    (lambda: surface_points(TRIANGLE, [[0, 1, 2]], TRI_UV, [[0.1, np.nan]]), ValueError, "NaN"),
    (lambda: surface_points(TRIANGLE, [[0, 1, 2]], TRI_UV, [[0.1, 0.2, 0.3]]), ValueError,
     r"\(N, 2\)"),
    (lambda: surface_points(TRIANGLE, [[0, 1, 2]], np.hstack([TRI_UV, TRI_UV[:, :1]]), [[0, 0]]),
     ValueError, "2\\)"),
    (lambda: surface_points(TRIANGLE, [[0, 1, 2]], [[0, 0], [1, 1], [2, 2]], [[0, 0]]),
     ValueError, "no triangle has an area"),
])
def test_bad_input_says_what_to_do(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_the_operations_refuse_bad_meshes_and_leave_the_input_alone():
    plain = pv.Sphere()
    with pytest.raises(ValueError, match="no texture coordinates"):
        plain.texmap.surface_points([[0.5, 0.5]])
    with pytest.raises(ValueError, match="empty"):
        pv.PolyData().texmap.locate([[0.0, 0, 0]])
    with pytest.raises(ValueError, match="empty"):
        pv.PolyData().texmap.surface_points([[0.5, 0.5]])
    with pytest.raises(ValueError, match="NaN"):
        plain.texmap.locate([[0.0, np.nan, 0]])
    with pytest.raises(ValueError, match="no points"):
        plain.texmap.locate(pv.PolyData())
    with pytest.raises(ValueError, match="no active texture coordinates"):
        plain.texmap.spherical().texmap.surface_points(pv.PolyData([[0.0, 0, 0]]))
    solid = plain.copy()
    solid.point_data.set_array(np.zeros((solid.n_points, 3)), "uvw")
    solid.point_data.active_texture_coordinates_name = "uvw"
    with pytest.raises(ValueError, match="2-component"):
        solid.texmap.surface_points([[0.5, 0.5]])
    mapped = plain.texmap.spherical()
    before = mapped.copy(deep=True)
    mapped.texmap.locate([[0.0, 0, 1]])
    mapped.texmap.surface_points([[0.5, 0.5]])
    assert mapped == before


# ---------------------------------------------------------------------------
# the operations and their front ends
# ---------------------------------------------------------------------------

def test_locate_writes_the_probe_arrays_and_interpolates_point_data():
    # quads: the cell ids are the input's quads, the corners those of the cut triangle
    mixed = pv.Plane(i_resolution=3, j_resolution=2)
    mixed.point_data.set_array(np.asarray(mixed.points, np.float64) @ [1.0, 2.0, 3.0], "linear")
    queries = np.array([[0.1, 0.2, 1.0], [-0.4, 0.3, -2.0], [9.0, 0.0, 0.0]])
    found = mixed.texmap.locate(queries, max_distance=5)
    np.testing.assert_array_equal(found.points, queries)
    assert found.n_cells == 3 and found.n_verts == 3
    assert found[DISTANCE].tolist() == [1.0, 2.0, 0.0]
    assert found[VALID_MASK].tolist() == [1, 1, 0]
    np.testing.assert_allclose(found[CLOSEST_POINTS][:2], [[0.1, 0.2, 0], [-0.4, 0.3, 0]],
                               atol=1e-15)
    np.testing.assert_allclose(found["linear"], [0.5, 0.2, 0.0], atol=1e-12)
    locator = vtkCellLocator()
    locator.SetDataSet(mixed)
    locator.BuildLocator()
    assert found[CELL_IDS][:2].tolist() == [locator.FindCell(q * [1, 1, 0]) for q in queries[:2]]
    assert found[CELL_IDS][2] == -1 and found[CORNER_IDS][2].tolist() == [-1, -1, -1]
    corners, weights = found[CORNER_IDS][:2], found[BARYCENTRIC][:2]
    np.testing.assert_allclose(np.einsum("ik,ikd->id", weights, mixed.points[corners]),
                               found[CLOSEST_POINTS][:2], atol=1e-15)
    assert found.active_texture_coordinates.dtype == np.float64
    np.testing.assert_allclose(found.active_texture_coordinates[:2],
                               [[0.6, 0.7], [0.1, 0.8]], atol=1e-7)


def test_the_arrays_naming_the_meshs_own_points_are_not_carried():
    mapped = pv.Sphere().texmap.spherical()  # split at the seam: vtkOriginalPointIds
    mapped.point_data["vtkGhostType"] = np.zeros(mapped.n_points, np.uint8)
    mapped.point_data["label"] = np.arange(mapped.n_points)
    for out in (mapped.texmap.locate([[0.0, 0, 1]]), mapped.texmap.surface_points([[0.5, 0.5]])):
        assert "vtkOriginalPointIds" not in out.point_data
        assert "vtkGhostType" not in out.point_data
        assert "label" in out.point_data  # the corner of the largest weight's


def test_cell_arrays_are_probed_as_vtks_probe_filter_does():
    # quads cut into triangles: the cell values are the quads'
    plane = pv.Plane(i_resolution=2, j_resolution=1)
    plane.cell_data["material"] = np.array([7, 9], np.int32)
    plane.cell_data["pressure"] = np.array([0.5, 1.5])
    plane.point_data["pressure"] = np.zeros(plane.n_points)  # point data keeps its name
    queries = [[-0.25, 0.1, 1.0], [0.3, -0.2, -1.0], [5.0, 0.0, 0.0]]
    found = plane.texmap.locate(queries, max_distance=2)
    assert found["material"].tolist() == [7, 9, 0]
    assert found["material"].dtype == np.int32
    assert found["pressure"].tolist() == [0.0, 0.0, 0.0]
    probe = pv.PolyData(np.array(queries[:2]) * [1, 1, 0]).sample(plane)  # vtkProbeFilter
    assert probe["material"].tolist() == found["material"][:2].tolist()


def test_the_cell_ids_count_verts_and_lines_before_the_polygons():
    square = pv.PolyData(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [5, 5, 5]]),
                         faces=[4, 0, 1, 2, 3], verts=[1, 4])
    found = square.texmap.locate([[0.9, 0.2, 1.0]])
    assert found[CELL_IDS].tolist() == [1]  # cell 0 is the vertex


def test_surface_points_every_hit_and_the_query_ids():
    square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    faces = np.hstack([[3, 0, 1, 2, 3, 0, 2, 3], [3, 4, 5, 6, 3, 4, 6, 7]])
    mesh = pv.PolyData(np.vstack([square, square + [0, 0, 1]]), faces=faces)
    mesh.active_texture_coordinates = np.vstack([square[:, :2]] * 2)
    one = mesh.texmap.surface_points([[0.25, 0.5], [3.0, 3.0]])
    assert one[SURFACE_HITS].tolist() == [2, 0] and one[VALID_MASK].tolist() == [1, 0]
    assert one[CELL_IDS].tolist() == [1, -1]
    np.testing.assert_array_equal(one.points, [[0.25, 0.5, 0], [0, 0, 0]])
    np.testing.assert_array_equal(one.active_texture_coordinates, [[0.25, 0.5], [3.0, 3.0]])
    every = mesh.texmap.surface_points([[0.25, 0.5], [3.0, 3.0]], every=True)
    assert every[QUERY_IDS].tolist() == [0, 0] and every[CELL_IDS].tolist() == [1, 3]
    np.testing.assert_allclose(every.points, [[0.25, 0.5, 0], [0.25, 0.5, 1]], atol=1e-15)


def test_texture_coordinates_in_texels_of_an_image():
    plane = pv.Plane(i_size=2, j_size=2).triangulate()  # u = (x + 1) / 2, v = (y + 1) / 2
    found = plane.texmap.locate([[0.5, -0.5, 1.0]], size=(512, 256))
    np.testing.assert_allclose(found.active_texture_coordinates, [[384.0, 64.0]], atol=1e-4)
    back = plane.texmap.surface_points([[384.0, 64.0], [600.0, 64.0]], size=(512, 256))
    np.testing.assert_allclose(back.points, [[0.5, -0.5, 0], [0, 0, 0]], atol=1e-6)
    assert back[VALID_MASK].tolist() == [1, 0]  # 600 is beyond the image's 512 texels
    np.testing.assert_array_equal(back.active_texture_coordinates, [[384, 64], [600, 64]])
    square = plane.texmap.surface_points([[256.0, 256.0]], size=512)  # one number: a square
    np.testing.assert_allclose(square.points, [[0, 0, 0]], atol=1e-6)
    solid = plane.copy()
    solid.point_data.set_array(np.zeros((solid.n_points, 3)), "uvw")
    solid.point_data.active_texture_coordinates_name = "uvw"
    with pytest.raises(ValueError, match="1 or 2 components"):
        solid.texmap.locate([[0.0, 0, 0]], size=64)
    with pytest.raises(TypeError, match="whole numbers"):
        plane.texmap.locate([[0.0, 0, 0]], size=(2.5, 4))


def test_the_filters_give_what_the_accessor_gives():
    mesh = _bumpy_sphere(20)
    queries = pv.PolyData(np.random.default_rng(6).normal(size=(50, 3)))
    want = mesh.texmap.locate(queries)
    alg = LocatePoints()
    alg.SetInputData(mesh)
    alg.SetPointsData(queries)
    alg.Update()
    got = pv.wrap(alg.GetOutput())
    assert got == want
    back = SurfacePointsFromUV()
    back.SetInputData(mesh)
    back.SetQueriesConnection(alg.GetOutputPort())
    back.Update()
    np.testing.assert_allclose(pv.wrap(back.GetOutput()).points, want[CLOSEST_POINTS],
                               atol=1e-12)


def test_the_commands_read_points_from_a_file(tmp_path, capsys):
    mesh = _bumpy_sphere(20)
    mesh.save(tmp_path / "mesh.vtp")
    points = pv.PolyData(np.random.default_rng(7).normal(size=(20, 3)))
    points.save(tmp_path / "points.vtp")
    cli.main(["locate", str(tmp_path / "mesh.vtp"), str(tmp_path / "points.vtp"),
              str(tmp_path / "found.vtp"), "--max-distance", "0.5", "--quiet"])
    found = pv.read(tmp_path / "found.vtp")
    want = mesh.texmap.locate(points, max_distance=0.5)
    np.testing.assert_array_equal(found[CELL_IDS], want[CELL_IDS])
    cli.main(["surface-points", str(tmp_path / "mesh.vtp"), str(tmp_path / "found.vtp"),
              str(tmp_path / "back.vtp"), "--quiet"])
    back = pv.read(tmp_path / "back.vtp")
    valid = want[VALID_MASK] == 1
    assert 0 < valid.sum() < 20
    np.testing.assert_allclose(back.points[valid], want[CLOSEST_POINTS][valid], atol=1e-12)
