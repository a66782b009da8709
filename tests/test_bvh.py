"""pvtexmap.bvh: the closest-point and ray queries, exactly on tiny inputs and against
brute-force numpy oracles (a different algorithm from the kernel's) on random meshes."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from hypothesis import given, settings
from hypothesis import strategies as st

from pvtexmap.bvh import Bvh, MeshArrays, closest_points, ray_hits

# one triangle, right angle at the origin, in z = 0
TRIANGLE = np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]])


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _on_mesh(points, triangles, hits):
    """The points the hits name: their barycentric coordinates on their triangles."""
    return np.einsum("ik,ikd->id", hits.barycentric, points[triangles[hits.triangle]])


# ---------------------------------------------------------------------------
# closest points on one triangle: each Voronoi region, exactly
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("query, barycentric, distance", [
    ((0.5, 0.5, 3.0), (0.5, 0.25, 0.25), 3.0),     # face, above
    ((0.5, 0.25, -0.75), (0.625, 0.25, 0.125), 0.75),  # face, below (both sides count)
    ((1.0, -2.0, 0.0), (0.5, 0.5, 0.0), 2.0),      # edge v0-v1
    ((2.0, 2.0, 0.0), (0.0, 0.5, 0.5), 2 ** 0.5),  # edge v1-v2 (the hypotenuse)
    ((-1.5, 0.5, 0.0), (0.75, 0.0, 0.25), 1.5),    # edge v2-v0
    ((-1.0, -1.0, 1.0), (1.0, 0.0, 0.0), 3 ** 0.5),  # vertex v0
    ((5.0, -1.0, 0.0), (0.0, 1.0, 0.0), 10 ** 0.5),  # vertex v1: beyond it along the edge
    ((-1.0, 3.0, 0.0), (0.0, 0.0, 1.0), 2 ** 0.5),   # vertex v2
    ((1.0, 1.0, 0.0), (0.0, 0.5, 0.5), 0.0),       # on the hypotenuse: distance 0
])
def test_closest_point_in_each_region_of_a_triangle(query, barycentric, distance):
    hits = closest_points(TRIANGLE, [[0, 1, 2]], [query])
    assert hits.triangle.tolist() == [0]
    np.testing.assert_allclose(hits.barycentric[0], barycentric, rtol=0, atol=1e-15)
    assert hits.distance[0] == pytest.approx(distance, rel=1e-15)


def test_closest_point_on_degenerate_triangles_and_a_point_cloud():
    line = np.array([[0.0, 0, 0], [1, 0, 0], [3, 0, 0]])  # collinear corners: a segment
    hits = closest_points(line, [[0, 1, 2]], [[2.0, 1, 0], [-1, 0, 0], [5, 0, 0]])
    np.testing.assert_allclose(_on_mesh(line, np.array([[0, 1, 2]]), hits),
                               [[2, 0, 0], [0, 0, 0], [3, 0, 0]], atol=1e-15)
    assert hits.distance.tolist() == [1.0, 1.0, 2.0]
    cloud = np.array([[0.0, 0, 0], [4, 0, 0], [0, 4, 0]])
    hits = closest_points(cloud, [[0, 0, 0], [1, 1, 1], [2, 2, 2]], [[3.0, 1, 0], [1, 3, 0]])
    assert hits.triangle.tolist() == [1, 2]
    assert hits.distance.tolist() == pytest.approx([2 ** 0.5, 2 ** 0.5])


def test_closest_points_within_max_distance_and_ties_take_the_lower_id():
    square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    tri = np.array([[0, 2, 3], [0, 1, 2]])  # the diagonal 0-2 is shared
    hits = closest_points(square, tri, [[0.5, 0.5, 1.0], [0.5, 0.5, 3.0]], max_distance=2)
    assert hits.triangle.tolist() == [0, -1]  # on the shared diagonal: the lower id
    assert hits.distance.tolist() == [1.0, 0.0]
    assert hits.barycentric[1].tolist() == [0.0, 0.0, 0.0]
    # the same triangle twice, the second reversed: the first id wins
    twice = closest_points(TRIANGLE, [[0, 2, 1], [0, 1, 2]], [[0.5, 0.5, 1]])
    assert twice.triangle.tolist() == [0]


# ---------------------------------------------------------------------------
# rays on one triangle
# ---------------------------------------------------------------------------

def test_ray_hits_and_misses_on_a_triangle():
    origins = np.array([[0.5, 0.5, 1.0],    # straight down onto the face: t = 1
                        [0.5, 0.5, 1.0],    # straight up: the face is 1 behind, t = -1
                        [1.5, 1.5, 1.0],    # down, outside the hypotenuse: miss
                        [0.5, 0.5, 1.0],    # parallel to the plane: miss
                        [0.5, 0.5, 4.0],    # down but 4 away, max 3: miss
                        [-1.0, 0.5, 1.0]])  # slanted, through (0.5, 0.5, 0) at t = sqrt(3.25)
    directions = [[0, 0, -1], [0, 0, 1], [0, 0, -1], [1, 0, 0], [0, 0, -1], [1.5, 0, -1]]
    hits = ray_hits(TRIANGLE, [[0, 1, 2]], origins, directions, max_distance=3)
    assert hits.triangle.tolist() == [0, 0, -1, -1, -1, 0]
    assert hits.distance.tolist() == pytest.approx([1, -1, 0, 0, 0, 3.25 ** 0.5], rel=1e-15)
    np.testing.assert_allclose(hits.barycentric[[0, 1, 5]], [[0.5, 0.25, 0.25]] * 3, atol=1e-15)
    assert (hits.barycentric[[2, 3, 4]] == 0).all()
    # one way only: the hit behind the origin no longer counts, nor one nearer than 1.5
    ahead = ray_hits(TRIANGLE, [[0, 1, 2]], origins[:2], directions[:2], max_distance=3,
                     min_distance=0)
    assert ahead.triangle.tolist() == [0, -1]
    near = ray_hits(TRIANGLE, [[0, 1, 2]], origins[:1], directions[:1], max_distance=3,
                    min_distance=1.5)
    assert near.triangle.tolist() == [-1]


def test_the_nearest_of_several_hits_and_an_edge_hit_once():
    # two parallel squares at z = 0 and z = 1, each two triangles sharing a diagonal
    square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    points = np.vstack([square, square + [0, 0, 1]])
    tri = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    origins = [[0.25, 0.5, 0.75], [0.25, 0.5, 0.25], [0.5, 0.5, 0.75]]
    hits = ray_hits(points, tri, origins, [[0, 0, 1]] * 3, max_distance=2)
    # the nearer square either way; on the diagonal the lower id of its two triangles
    assert hits.triangle.tolist() == [3, 1, 2]
    assert hits.distance.tolist() == pytest.approx([0.25, -0.25, 0.25])


def test_one_tree_answers_both_queries_and_carries_normals():
    sphere = pv.Sphere(theta_resolution=30, phi_resolution=30)
    points, tri = np.asarray(sphere.points, np.float64), sphere.regular_faces
    tree = Bvh(points, tri, normals=sphere.point_normals)
    assert tree.depth >= 2
    centre_rays = tree.ray_hits(np.zeros((5, 3)), _unit(np.eye(3)[[0, 1, 2, 0, 1]] - 0.1),
                                max_distance=1, min_distance=0)
    assert (centre_rays.triangle >= 0).all()
    assert np.allclose(centre_rays.distance, 0.5, atol=0.01)
    outside = tree.closest_points([[0, 0, 2.0]])
    assert outside.distance[0] == pytest.approx(1.5, abs=1e-3)
    for got, want in zip(closest_points(points, tri, [[0, 0, 2.0]]), outside):
        np.testing.assert_array_equal(got, want)


def test_queries_give_the_same_bits_on_one_and_two_threads(on_one_and_two_threads):
    # a mesh large enough that the tree is built in several tasks (16,384 triangles each)
    one, two = on_one_and_two_threads(
        "import numpy as np, pyvista as pv\n"
        "from pvtexmap.bvh import Bvh\n"
        "m = pv.Sphere(theta_resolution=200, phi_resolution=200)\n"
        "tree = Bvh(m.points, m.regular_faces)\n"
        "rng = np.random.default_rng(0)\n"
        "q = rng.normal(size=(5000, 3)) * 0.4\n"
        "d = rng.normal(size=(5000, 3))\n"
        "r = tree.ray_hits(q, d, max_distance=1)\n"
        "c = tree.closest_points(q)\n"
        "np.savez(OUT, depth=tree.depth, *r, *c)\n")
    assert one["depth"] > 5 and sorted(one.files) == sorted(two.files)
    for name in one.files:
        np.testing.assert_array_equal(one[name], two[name])


def test_closest_points_answer_each_query_whatever_the_order():
    # the kernel walks the queries along a Morton curve through the tree's box (those
    # outside it clamped to its faces): each answer must still land in its query's row
    mesh = pv.Sphere(theta_resolution=40, phi_resolution=40)
    points, tri = np.asarray(mesh.points, np.float64), mesh.regular_faces
    rng = np.random.default_rng(8)
    queries = np.vstack([rng.normal(size=(3000, 3)) * 0.3, rng.normal(size=(50, 3)) * 50,
                         [[1e6, -1e6, 0.0], [0.0, 0.0, 0.0]]])
    tree = Bvh(points, tri)
    want = tree.closest_points(queries)
    order = rng.permutation(len(queries))
    shuffled = tree.closest_points(queries[order])
    for got, expected in zip(shuffled, want):
        np.testing.assert_array_equal(got, expected[order])
    for row in (0, 1234, 3049):  # one at a time, as a query of its own
        alone = tree.closest_points(queries[row:row + 1])
        assert alone.triangle[0] == want.triangle[row]
        assert alone.distance[0] == want.distance[row]
    np.testing.assert_allclose(np.linalg.norm(_on_mesh(points, tri, want) - queries, axis=1),
                               want.distance, rtol=1e-12)


def test_far_from_the_origin_nothing_is_culled_by_float_boxes():
    # at 1e7 float32 has a step of 1 (float64 one of 2e-9): the float boxes around the
    # millimetre triangle must still let the float64 tests find it
    offset = np.array([1e7, -1e7, 1e7])
    points = TRIANGLE * 1e-3 + offset
    hits = ray_hits(points, [[0, 1, 2]], [offset + [5e-4, 5e-4, 1e-3]], [[0, 0, -1]],
                    max_distance=1)
    assert hits.triangle.tolist() == [0]
    assert hits.distance[0] == pytest.approx(1e-3, abs=1e-8)
    close = closest_points(points, [[0, 1, 2]], [offset + [5e-4, 5e-4, 1e-4]])
    assert close.distance[0] == pytest.approx(1e-4, abs=1e-8)


def test_mesh_arrays_default_to_no_frames():
    mesh = MeshArrays(TRIANGLE, [[0, 1, 2]], None)
    assert mesh.tangents is None and mesh.handedness is None


@pytest.mark.parametrize("call, error, match", [
    (lambda: Bvh(TRIANGLE, np.zeros((0, 3), int)), ValueError, "no triangles"),
    (lambda: Bvh(TRIANGLE, [[0, 1, 3]]), ValueError, "outside 0..2"),
    (lambda: Bvh(TRIANGLE, [[0, 1, 2]], normals=np.ones((2, 3))), ValueError, "one row per point"),
    (lambda: ray_hits(TRIANGLE, [[0, 1, 2]], [[0, 0, 1]], [[0, 0, 0]], max_distance=1),
     ValueError, "zero row"),
    (lambda: ray_hits(TRIANGLE, [[0, 1, 2]], [[0, 0, 1]], [[0, 0, 1]] * 2, max_distance=1),
     ValueError, "one row per origin"),
    (lambda: ray_hits(TRIANGLE, [[0, 1, 2]], [[0, 0, 1]], [[0, 0, 1]], max_distance=1,
                      min_distance=2), ValueError, "must not exceed"),
    (lambda: closest_points(TRIANGLE, [[0, 1, 2]], [[0, 0, np.nan]]), ValueError, "NaN"),
    (lambda: closest_points(TRIANGLE, [[0, 1, 2]], [[0, 0, 1]], max_distance=-1), ValueError,
     "> 0"),
])
def test_bad_input_says_what_to_do(call, error, match):
    with pytest.raises(error, match=match):
        call()


# ---------------------------------------------------------------------------
# brute-force oracles on random meshes
# ---------------------------------------------------------------------------

def _brute_closest(points, tri, queries):
    """Distance from each query to each triangle: the projection onto the plane where
    it falls inside, else the nearest of the three edges as segments."""
    a, b, c = (points[tri][:, k][None] for k in range(3))  # (1, M, 3)
    q = queries[:, None]  # (K, 1, 3)
    normal = np.cross(b - a, c - a)
    area2 = (normal * normal).sum(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        height = ((q - a) * normal).sum(axis=-1) / area2
        foot = q - height[..., None] * normal
        inside = np.ones(height.shape, bool)
        for p0, p1 in ((a, b), (b, c), (c, a)):
            inside &= (np.cross(p1 - p0, foot - p0) * normal).sum(axis=-1) >= 0
    face = np.where(inside & (area2 > 0), np.abs(height) * np.sqrt(area2), np.inf)
    edges = []
    for p0, p1 in ((a, b), (b, c), (c, a)):
        e = p1 - p0
        length2 = (e * e).sum(axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.clip(np.where(length2 > 0, ((q - p0) * e).sum(axis=-1) / length2, 0), 0, 1)
        edges.append(np.linalg.norm(p0 + s[..., None] * e - q, axis=-1))
    return np.minimum(face, np.min(edges, axis=0))  # (K, M)


def _brute_line_hits(points, tri, origins, dirs, limit, low=None, margin=0.0):
    """Nearest |t| with |t| <= limit (or low <= t <= limit) over the triangles the line
    crosses by more than ``margin`` in barycentric terms, and ``margin`` inside that range
    of t: (triangle, |t|) per line."""
    best = np.full(len(origins), np.inf)
    best_tri = np.full(len(origins), -1)
    for f, (a, b, c) in enumerate(points[tri]):
        e1, e2 = b - a, c - a
        p = np.cross(dirs, e2)
        det = p @ e1
        with np.errstate(divide="ignore", invalid="ignore"):
            s = origins - a
            u = (s * p).sum(axis=1) / det
            q = np.cross(s, e1)
            v = (dirs * q).sum(axis=1) / det
            t = q @ e2 / det
            within = (np.abs(t) <= limit - margin if low is None
                      else (t >= low + margin) & (t <= limit - margin))
            ok = (det != 0) & (u >= margin) & (v >= margin) & (u + v <= 1 - margin) & within
        better = ok & (np.abs(t) < best)
        best[better], best_tri[better] = np.abs(t[better]), f
    return best_tri, best


def test_ray_hits_and_closest_points_match_brute_force_on_a_sphere():
    mesh = pv.Sphere(theta_resolution=14, phi_resolution=9).scale((1, 0.7, 1.3))
    points, tri = np.asarray(mesh.points, np.float64), mesh.regular_faces
    rng = np.random.default_rng(3)
    origins = rng.normal(size=(400, 3)) * 0.4
    dirs = _unit(rng.normal(size=(400, 3)))
    hits = ray_hits(points, tri, origins, dirs, max_distance=0.5)
    want_tri, want_t = _brute_line_hits(points, tri, origins, dirs, 0.5)
    assert (hits.triangle >= 0).sum() > 100 and (hits.triangle < 0).sum() > 10
    np.testing.assert_array_equal(hits.triangle >= 0, want_tri >= 0)
    found = want_tri >= 0
    np.testing.assert_allclose(np.abs(hits.distance[found]), want_t[found], atol=1e-12)
    np.testing.assert_allclose(_on_mesh(points, tri, hits)[found],
                               origins[found] + hits.distance[found, None] * dirs[found],
                               atol=1e-12)
    # one way only (occlusion rays): the nearest hit with 0.05 <= t <= 0.5
    ahead = ray_hits(points, tri, origins, dirs, max_distance=0.5, min_distance=0.05)
    want_tri, want_t = _brute_line_hits(points, tri, origins, dirs, 0.5, low=0.05)
    np.testing.assert_array_equal(ahead.triangle >= 0, want_tri >= 0)
    found = want_tri >= 0
    assert found.sum() > 50 and (ahead.distance[found] >= 0.05).all()
    np.testing.assert_allclose(ahead.distance[found], want_t[found], atol=1e-12)
    assert ((hits.triangle >= 0) & ~found).sum() > 20  # hits behind or too near are left out
    queries = rng.normal(size=(60, 3))
    close = closest_points(points, tri, queries)
    want = _brute_closest(points, tri, queries)
    np.testing.assert_allclose(close.distance, want.min(axis=1), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(_on_mesh(points, tri, close) - queries, axis=1),
                               close.distance, atol=1e-12)
    limited = closest_points(points, tri, queries, max_distance=0.5)
    np.testing.assert_array_equal(limited.triangle >= 0, close.distance <= 0.5)


coordinate = st.floats(-4, 4, allow_nan=False, width=32)
triangles_strategy = st.lists(st.tuples(*[st.tuples(coordinate, coordinate, coordinate)] * 3),
                              min_size=1, max_size=12)
queries_strategy = st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=1, max_size=8)


@settings(deadline=None)
@given(triangles_strategy, queries_strategy)
def test_closest_points_property(corners, queries):
    points = np.array(corners, np.float64).reshape(-1, 3)
    tri = np.arange(len(points)).reshape(-1, 3)
    queries = np.array(queries, np.float64)
    hits = closest_points(points, tri, queries)
    want = _brute_closest(points, tri, queries)
    best = want.min(axis=1)
    assert (hits.triangle >= 0).all()
    np.testing.assert_allclose(hits.distance, best, rtol=1e-9, atol=1e-9)
    # the point named is on the triangle named, at the distance given
    assert (hits.barycentric >= -1e-12).all()
    np.testing.assert_allclose(hits.barycentric.sum(axis=1), 1, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(_on_mesh(points, tri, hits) - queries, axis=1),
                               hits.distance, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(want[np.arange(len(queries)), hits.triangle], best,
                               rtol=1e-9, atol=1e-9)


@settings(deadline=None)
@given(triangles_strategy, queries_strategy, queries_strategy, st.booleans())
def test_ray_hits_property(corners, origins, directions, one_way):
    # slivers are left out (a height under 1e-3 of the longest edge): where a line
    # crosses one is ill-conditioned for any float64 method; triangles of one repeated
    # point, which no line hits, stay in
    corners = np.array(corners, np.float64)
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    area2 = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    longest2 = np.max([((b - a) ** 2).sum(1), ((c - b) ** 2).sum(1), ((a - c) ** 2).sum(1)], 0)
    keep = (area2 >= 1e-3 * longest2) | (longest2 == 0)
    points = corners[keep].reshape(-1, 3)
    tri = np.arange(len(points)).reshape(-1, 3)
    if not len(tri):
        return
    origins = np.array(origins, np.float64)
    directions = np.resize(np.array(directions, np.float64), origins.shape)
    length = np.linalg.norm(directions, axis=1)
    directions[length < 1e-3] = (0.0, 0.0, 1.0)
    dirs = _unit(directions)
    low = 0.0 if one_way else None
    hits = ray_hits(points, tri, origins, dirs, max_distance=5, min_distance=low)
    found = hits.triangle >= 0
    assert (hits.barycentric[found] >= -1e-12).all()
    assert (np.abs(hits.distance) <= 5).all() and (not one_way or (hits.distance >= 0).all())
    # where t is well-conditioned (the ray meets the plane at more than 1e-3 rad; nearer
    # grazing, t's rounding error grows as 1 / sin of that angle, for any method):
    normal = np.cross(points[tri[:, 1]] - points[tri[:, 0]], points[tri[:, 2]] - points[tri[:, 0]])
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.divide(normal, length, out=np.zeros_like(normal), where=length > 0)
    def steep(rows, triangles):
        return np.abs((dirs[rows] * normal[triangles]).sum(axis=1)) >= 1e-3
    # every hit is on its triangle and on its ray
    rows = np.flatnonzero(found)
    rows = rows[steep(rows, hits.triangle[rows])]
    np.testing.assert_allclose(_on_mesh(points, tri, hits)[rows],
                               origins[rows] + hits.distance[rows, None] * dirs[rows], atol=1e-9)
    # no hit the oracle is sure of (away from every edge) is missed or beaten by a farther one
    sure_tri, sure_t = _brute_line_hits(points, tri, origins, dirs, 5, low=low, margin=1e-6)
    rows = np.flatnonzero(sure_tri >= 0)
    rows = rows[steep(rows, sure_tri[rows])]
    assert found[rows].all()
    assert (np.abs(hits.distance[rows]) <= sure_t[rows] + 1e-9).all()
