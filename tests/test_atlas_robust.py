"""atlas() on what users pass: huge and tiny coordinates, zero-area triangles, duplicate
points, non-manifold edges; and the texel-exact "UV Overlap" that counts what overlaps.

Every atlas of an awkward mesh runs in a process of its own: a crash there (xatlas
segfaulted on the globe) fails the test instead of taking pytest down."""

from __future__ import annotations

import json

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import uv_quality
from pvtexmap.atlas import AtlasWarning
from pvtexmap.names import OVERLAP
from pvtexmap.quality import uv_overlaps

# The child process: atlas(**options) of the mesh ``make()`` returns, judged; prints JSON.
CHILD = '''
import json, warnings
import numpy as np, pyvista as pv
from pyvista import examples
from pvtexmap.names import ATLAS_SIZE, CHART_IDS

def globe(scale=1.0):
    g = examples.load_globe()
    return pv.PolyData(np.asarray(g.points) * scale, g.faces)

def fin():  # a box with a sheet along one of its edges: two non-manifold edges
    box = pv.Cube().triangulate().subdivide(2)
    sheet = pv.Plane(center=(0.5, 0, 1.0), direction=(0, 1, 0), i_size=1, j_size=1,
                     i_resolution=4, j_resolution=4).triangulate()
    return (box + sheet).clean()

def with_degenerate():  # a sphere with a repeated-point, a collinear and a point triangle
    s = pv.Sphere(theta_resolution=16, phi_resolution=16)
    points, faces = np.asarray(s.points), s.regular_faces
    a, b = faces[0, 0], faces[0, 1]
    points = np.vstack([points, (points[a] + points[b]) / 2])
    extra = [[a, a, b], [a, b, len(points) - 1], [b, b, b]]
    return pv.PolyData.from_regular_faces(points, np.vstack([faces, extra]))

def soup():  # a point per corner, as VTK's OBJ reader gives them
    s = pv.Sphere(theta_resolution=10, phi_resolution=10)
    corners = np.asarray(s.points)[s.regular_faces].reshape(-1, 3)
    return pv.PolyData.from_regular_faces(corners, np.arange(len(corners)).reshape(-1, 3))

def report(mesh, **options):
    before = mesh.copy(deep=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = mesh.texmap.atlas(**options)
        except (ValueError, TypeError) as error:
            print(json.dumps({"error": f"{type(error).__name__}: {error}"}))
            return
    assert mesh == before  # the input is never changed
    uv = out.active_texture_coordinates
    corner_uv = uv[out.regular_faces].astype(np.float64)
    e1, e2 = corner_uv[:, 1] - corner_uv[:, 0], corner_uv[:, 2] - corner_uv[:, 0]
    size = tuple(int(v) for v in out.field_data[ATLAS_SIZE])
    q = out.texmap.uv_quality(size=size)
    print(json.dumps({
        "cells": out.n_cells, "input_cells": mesh.n_cells,
        "finite": bool(np.isfinite(uv).all()), "inside": bool(uv.min() >= 0 and uv.max() <= 1),
        "same_corners": bool(np.array_equal(out.points[out.regular_faces],
                                            mesh.points[mesh.regular_faces])),
        "charted": bool((out.cell_data[CHART_IDS] >= 0).all()),
        "no_uv_area": int(np.count_nonzero(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] == 0)),
        "mirrored": q.mirrored, "overlapping": q.overlapping,
        "warnings": [str(w.message) for w in caught]}))
'''


@pytest.fixture
def atlas_of(run_python):
    def run(make, **options):
        code = CHILD + f"report({make}, **json.loads({json.dumps(options)!r}))"
        return json.loads(run_python(code).splitlines()[-1])

    return run


def left_out(result):
    """The count the left-out-triangles warning gives, 0 without one."""
    for text in result["warnings"]:
        if "have no area xatlas can unwrap" in text:
            return int(text.split(" ")[0])
    return 0


def assert_valid(result, *, collapsed):
    assert "error" not in result, result
    assert result["cells"] == result["input_cells"]  # every cell kept
    assert result["same_corners"] and result["charted"]
    assert result["finite"] and result["inside"] and result["mirrored"] == 0
    assert left_out(result) == collapsed
    # the collapsed triangles have no UV area (and no xatlas triangle has none)
    assert result["no_uv_area"] == collapsed
    # no overlapping triangle unless a warning counts it
    overlap = [w for w in result["warnings"] if "overlap others" in w]
    if result["overlapping"]:
        assert overlap and overlap[0].startswith(f"{result['overlapping']} triangle(s)")
    else:
        assert not overlap


# the globe's 9 zero-area triangles and 61 slivers at its poles, whose pole points 1e-7
# apart at 6.4e9 units coincide in float32: xatlas leaves out 70
@pytest.mark.parametrize("make", ["globe()", "globe(1e-9)", "globe(1e9)", "globe().clean()"])
def test_the_globe_at_any_scale_gets_an_atlas(atlas_of, make):
    assert_valid(atlas_of(make), collapsed=70)


def test_the_globe_repaired_and_scaled_by_a_power_of_two_gets_the_same_atlas(run_python):
    code = CHILD + '''
import warnings
from pvtexmap import atlas_charts
warnings.simplefilter("ignore")
g = globe()
a = atlas_charts(g.points, g.regular_faces, repair=True)
b = atlas_charts(g.points * 2.0**-40, g.regular_faces, repair=True)
# moved far off the origin: centred before float32 rounds it, so still an atlas
c = atlas_charts(g.points + 3e10, g.regular_faces, repair=True)
print(json.dumps([np.array_equal(a.uv, b.uv), np.array_equal(a.charts, b.charts),
                  a.size == b.size, bool(0 <= c.uv.min() and c.uv.max() <= 1),
                  int(c.charts.min()), int(c.charts.max())]))
'''
    same_uv, same_charts, same_size, inside, low, high = json.loads(
        run_python(code).splitlines()[-1])
    assert same_uv and same_charts and same_size
    assert inside and low == 0 and high > 3


@pytest.mark.parametrize("make, collapsed", [
    ("with_degenerate()", 3),  # a repeated point, three collinear points, one point thrice
    ("soup()", 0),  # duplicate points: every triangle its own piece
    ("pv.Cube().triangulate()", 0),  # duplicate points at the corners
    ("fin()", 0),  # non-manifold edges
])
def test_awkward_meshes_get_an_atlas(atlas_of, make, collapsed):
    assert_valid(atlas_of(make), collapsed=collapsed)


def test_a_left_out_triangle_takes_a_point_of_its_neighbours_chart():
    from pvtexmap import atlas_charts

    sphere = pv.Sphere(theta_resolution=16, phi_resolution=16)
    points, faces = np.asarray(sphere.points), sphere.regular_faces
    a, b, c = faces[5]
    # a copy of c that no charted triangle uses, and a point far from everything
    points = np.vstack([points, points[c], [5.0, 5, 5]])
    copy, alone = len(points) - 2, len(points) - 1
    # a repeated point; a sliver at the copy and b; the copy three times, which only the
    # sliver before it reaches; and a triangle no chart reaches
    extra = np.array([[a, b, b], [copy, copy, b], [copy, copy, copy], [alone] * 3])
    with pytest.warns(AtlasWarning, match="^4 triangle.s. have no area"):
        atlas = atlas_charts(points, np.vstack([faces, extra]))
    n = faces.shape[0]

    def first_corner(point):  # (row, corner) of the first charted corner at the point
        return divmod(int(np.flatnonzero(faces == point)[0]), 3)

    # each collapsed onto the first of its points a charted triangle has (a, then b)
    # (the last onto the first corner of the mesh)
    for t, point in ((n, a), (n + 1, b), (n + 2, b), (n + 3, faces[0, 0])):
        row, corner = first_corner(point)
        np.testing.assert_array_equal(atlas.uv[t], np.repeat(atlas.uv[row, corner][None], 3, 0))
        assert atlas.charts[t] == atlas.charts[row]


def test_non_manifold_edges_repaired(atlas_of):
    assert_valid(atlas_of("fin()", repair=True), collapsed=0)


@pytest.mark.parametrize("make, options, words", [
    ("pv.PolyData.from_regular_faces([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]])", {},
     "ValueError: xatlas found no triangle with an area"),
    ("pv.PolyData.from_regular_faces([[0.0, 0, 0], [0, 0, 0], [0, 0, 0]], [[0, 1, 2]])", {},
     "ValueError: every triangle of the mesh has zero area"),
    ("pv.PolyData.from_regular_faces([[0.0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], [[0, 1, 2]])",
     {}, "ValueError: points contains 1 point(s) with NaN"),
    ("globe()", {"resolution": 10**6}, "ValueError: atlas option resolution=1000000 is more"),
    ("globe()", {"texels_per_unit": 1e-3}, "ValueError: texels_per_unit asks for an atlas"),
    ("globe()", {"padding": -1}, "atlas option padding must be"),
    ("globe()", {"max_cost": float("nan")}, "ValueError: atlas option max_cost must be a "
                                            "finite number"),
])
def test_what_cannot_be_unwrapped_is_a_clear_error(atlas_of, make, options, words):
    result = atlas_of(make, **options)
    assert words in result.get("error", ""), result


def test_options_in_surface_units_follow_the_scale(run_python):
    # texels_per_unit means texels per unit of the caller's mesh, whatever xatlas sees
    code = CHILD + '''
import warnings
from pvtexmap import atlas_charts
warnings.simplefilter("ignore")
s = pv.Sphere(radius=1.0, theta_resolution=24, phi_resolution=24)
sizes = [atlas_charts(s.points * k, s.regular_faces, texels_per_unit=64 / k).size
         for k in (1.0, 2.0**-20, 2.0**20)]
print(json.dumps(sizes))
'''
    sizes = json.loads(run_python(code).splitlines()[-1])
    assert sizes[0] == sizes[1] == sizes[2]
    # the sphere's area is about 4 pi: 64**2 texels per unit area hold 51,000 texels, and
    # the packing leaves gaps between the charts
    assert 51_000 < sizes[0][0] * sizes[0][1] < 4 * 51_000


def test_pvtexmap_map_atlas_on_the_globe(run_python, tmp_path, globe):
    globe.save(tmp_path / "globe.vtp")
    run_python("-m", "pvtexmap", "--quiet", "map", "atlas", str(tmp_path / "globe.vtp"),
               str(tmp_path / "out.vtp"))
    out = pv.read(tmp_path / "out.vtp")
    assert out.n_cells == 980 and np.isfinite(out.active_texture_coordinates).all()


# --- UV Overlap: exact tiny cases on a 4 x 4 texture (texel centres at odd eighths) ----

SQUARE = [[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]]]


@pytest.mark.parametrize("uv, expected", [
    (SQUARE, [0, 0]),  # sharing the diagonal, which holds four texel centres
    # sharing an edge that holds texel centres, x = 0.625 (upright) and y = 0.375 (level)
    ([[[0, 0], [0.625, 0], [0.625, 1]], [[0.625, 0], [1, 1], [0.625, 1]]], [0, 0]),
    ([[[0, 0], [1, 0.375], [0, 0.375]], [[0, 0.375], [1, 0.375], [1, 1]]], [0, 0]),
    # a slanted shared edge through centres (0.125, 0.125) ... (0.875, 0.875)
    ([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]], [[0, 0], [1, 1], [1, 0]]],
     [1, 0, 1]),
    # a fan around the centre (0.625, 0.375): six triangles meet at it, no overlap
    ([[[0.625, 0.375], [1, 0.375], [1, 1]], [[0.625, 0.375], [1, 1], [0.625, 1]],
      [[0.625, 0.375], [0.625, 1], [0, 0.375]], [[0.625, 0.375], [0, 0.375], [0, 0]],
      [[0.625, 0.375], [0, 0], [0.625, 0]], [[0.625, 0.375], [0.625, 0], [1, 0.375]]],
     [0] * 6),
    # nested: a small triangle inside one half of the square
    (SQUARE + [[[0.5, 0.1], [0.95, 0.1], [0.95, 0.55]]], [1, 0, 1]),
    # disjoint, and a copy stacked on the first
    ([[[0, 0], [0.5, 0], [0, 0.5]], [[0.6, 0.6], [1, 0.6], [1, 1]], [[0, 0], [0.5, 0], [0, 0.5]]],
     [1, 0, 1]),
    # overlapping, but only where no texel centre is: no texel is written twice
    ([[[0, 0], [0.3, 0], [0, 0.3]], [[0.2, 0], [0.3, 0], [0.3, 0.1]]], [0, 0]),
    # one triangle over three: it counts each, each counts it; zero UV area counts nothing
    (SQUARE + [[[0.5, 0.5], [0.5, 0.5], [0.5, 0.5]], [[0, 0], [1, 0], [0.5, 1]]],
     [1, 1, 0, 2]),
])
def test_uv_overlap_counts_exactly(uv, expected):
    uv = np.array(uv, float)
    assert uv_overlaps(uv, (4, 4)).tolist() == expected
    # mirrored (clockwise) triangles are counted alike
    assert uv_overlaps(uv[:, ::-1], (4, 4)).tolist() == expected


def test_uv_overlap_depends_on_the_texels():
    # two triangles sharing the sliver 0.2 < u < 0.3 near v = 0: no centre of a 4 x 4
    # texture there, one of a 64 x 64 texture
    uv = np.array([[[0, 0], [0.3, 0], [0, 0.3]], [[0.2, 0], [0.3, 0], [0.3, 0.1]]])
    assert uv_overlaps(uv, (4, 4)).tolist() == [0, 0]
    assert uv_overlaps(uv, (64, 64)).tolist() == [1, 1]
    with pytest.raises(ValueError, match="size must be between 1 and 16384 texels a side"):
        uv_overlaps(uv, (0, 4))
    with pytest.raises(ValueError, match=r"corner_uv must have shape \(M, 3, 2\)"):
        uv_overlaps(uv[:, :2], (4, 4))


def test_uv_overlap_agrees_with_a_brute_force_raster():
    # random triangles on a 16 x 16 texture against every centre tested in numpy (no
    # centre lies on an edge of these triangles, so the edge rule does not matter)
    rng = np.random.default_rng(7)
    uv = rng.uniform(0, 1, (60, 3, 2))
    centres = (np.stack(np.meshgrid(np.arange(16), np.arange(16)), -1).reshape(-1, 2) + 0.5) / 16

    def inside(tri):
        a, b, c = tri
        d = [(q[0] - p[0]) * (centres[:, 1] - p[1]) - (q[1] - p[1]) * (centres[:, 0] - p[0])
             for p, q in ((a, b), (b, c), (c, a))]
        return np.all(np.array(d) > 0, 0) | np.all(np.array(d) < 0, 0)

    held = np.array([inside(t) for t in uv])  # (60, 256)
    shared = (held[:, None, :] & held[None, :, :]).any(-1)
    np.fill_diagonal(shared, False)
    np.testing.assert_array_equal(uv_overlaps(uv, (16, 16)), shared.sum(1))


def _area2(tri):
    (ax, ay), (bx, by) = tri[1] - tri[0], tri[2] - tri[0]
    return ax * by - ay * bx


def _holds_by_the_edge_rule(tri, px, py):
    """Which points (px, py) (texel units, centres at whole numbers) the triangle holds: in
    it, or on an edge it owns (the triangle lies left of the edge taken from its lower-left
    end), as uv_overlaps' docstring says; numpy, every point tested."""
    area = _area2(tri)
    held = np.ones(px.shape, bool)
    for k in range(3):
        p, q = tri[k], tri[(k + 1) % 3]
        flip = q[0] < p[0] or (q[0] == p[0] and q[1] < p[1])
        a, b = (q, p) if flip else (p, q)
        e = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])
        held &= (e >= 0) if (area > 0) != flip else (e < 0)
    return held


@pytest.mark.parametrize("seed", range(4))
def test_uv_overlap_follows_the_edge_rule_on_every_centre(seed):
    # corners on texel centres and half-texels of an 8 x 8 texture, so that many centres
    # lie on edges and corners, and long thin triangles across many rows
    rng = np.random.default_rng(seed)
    uv = (rng.integers(0, 17, (40, 3, 2)) / 2 + 0.5) / 8
    uv[:5, 1] = uv[:5, 0] + [1 / 64, 0]  # slivers
    grid = np.arange(-2, 12)
    px, py = (a.ravel() for a in np.meshgrid(grid, grid))
    texels = uv * 8 - 0.5  # texel units: centres at whole numbers
    held = np.array([_holds_by_the_edge_rule(t, px, py) if _area2(t)
                     else np.zeros(px.shape, bool) for t in texels])
    shared = (held[:, None, :] & held[None, :, :]).any(-1)
    np.fill_diagonal(shared, False)
    np.testing.assert_array_equal(uv_overlaps(uv, (8, 8)), shared.sum(1))


def test_uv_quality_counts_the_overlaps():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    tri = [[0, 1, 2], [0, 2, 3], [0, 1, 2]]  # the first triangle twice
    uv = np.array(SQUARE + [[[0, 0], [1, 0], [1, 1]]], float)
    q = uv_quality(pts, tri, uv, size=(4, 4))
    assert (q.overlapping, q.overlap_pairs) == (2, 1)
    assert "overlapping:      2 triangle(s), 1 pair(s)" in str(q)
    q = uv_quality(pts, tri[:2], uv[:2])
    assert (q.overlapping, q.overlap_pairs) == (0, 0)


def test_distortion_writes_uv_overlap_per_cell(cow):
    with pytest.warns(AtlasWarning, match="8 triangle.s. of xatlas's charts overlap"):
        out = cow.texmap.atlas()
    size = tuple(int(v) for v in out.field_data["Atlas Size"])
    judged = out.texmap.distortion(size=out.field_data["Atlas Size"])  # an array will do
    overlap = judged.cell_data[OVERLAP]
    assert overlap.dtype == np.int32
    np.testing.assert_array_equal(overlap, uv_overlaps(
        out.active_texture_coordinates[out.regular_faces], size))
    # xatlas folds a few of the cow's triangles over others: counted, a handful
    assert 0 < np.count_nonzero(overlap) < 20
    assert out.texmap.uv_quality(size=size).overlapping == np.count_nonzero(overlap)
    # verts and lines get 0
    mixed = pv.Plane().triangulate().texmap.planar()
    mixed.verts = np.array([1, 0])
    assert mixed.texmap.distortion(size=(4, 4)).cell_data[OVERLAP].tolist() == [0] * 201


def test_xatlas_runs_in_a_child_so_other_threads_run_and_a_crash_is_an_error(monkeypatch):
    import os
    import signal

    from pvtexmap import atlas

    # apart: another process (xatlas holds Python's lock; a bar's clock runs meanwhile)
    (pid,) = atlas._apart(lambda: [np.array([os.getpid()])])
    assert int(pid[0]) != os.getpid()
    first, second = atlas._apart(lambda: [np.arange(5.0), np.array([[1, 2], [3, 4]], np.uint32)])
    np.testing.assert_array_equal(first, np.arange(5.0))
    assert second.dtype == np.uint32 and second.tolist() == [[1, 2], [3, 4]]
    with pytest.raises(ValueError, match=r"xatlas stopped without an atlas \(signal 11\)"):
        atlas._apart(lambda: os.kill(os.getpid(), signal.SIGSEGV))
    with pytest.raises(ValueError, match=r"xatlas stopped without an atlas \(exit status 1\)"):
        atlas._apart(lambda: 1 / 0)
    # an MPI rank does not fork: here
    monkeypatch.setenv("OMPI_COMM_WORLD_SIZE", "2")
    (pid,) = atlas._apart(lambda: [np.array([os.getpid()])])
    assert int(pid[0]) == os.getpid()
