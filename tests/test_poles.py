"""The poles of the mappings around an axis: no triangle smears the texture round the axis.

A triangle of a spherical or cylindrical mapping should span in u the angle
its corners cover around the axis (its own angular width), and no more. The
oracle here measures that angle in float64 from the points, independently of
the mapping: a corner on the axis has no longitude and is left out, and a
triangle the axis passes through (which covers every longitude) is allowed the
narrowest angle between two of its corners, at most a third of a turn (the
pole-fan allowance: one corner gives up its u for the mean of the other two).
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import spherical_uv, uv
from pvtexmap.meshdata import Surface
from pvtexmap.names import ORIGINAL_IDS

FLOAT_SLACK = 1e-5  # u is float32, the centre and the points carry rounding


def _frame(up):
    """Two unit axes perpendicular to ``up`` (any two: widths do not depend on them)."""
    up = np.asarray(up, float) / np.linalg.norm(up)
    helper = np.eye(3)[np.argmin(np.abs(up))]
    e1 = np.cross(up, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(up, e1)


def _gaps(turns):
    """(M, 3) sorted longitudes in turns -> the three circular gaps between them."""
    s = np.sort(turns, axis=1)
    return np.column_stack([s[:, 0] + 1 - s[:, 2], s[:, 1] - s[:, 0], s[:, 2] - s[:, 1]])


def own_width(points, triangles, center, up, axis_tol=1e-9):
    """Each triangle's angular width around the axis, in turns, and whether the axis pierces it.

    Corners within ``axis_tol`` (relative to the mesh) of the axis are left out;
    a triangle whose projection along the axis contains the axis gets the
    narrowest gap between its corners.
    """
    e1, e2 = _frame(up)
    d = points.astype(np.float64) - np.asarray(center, float)
    q = np.stack([d @ e1, d @ e2], axis=-1)[triangles]  # (M, 3, 2)
    size = np.ptp(points, axis=0).max()
    on_axis = np.linalg.norm(q, axis=2) <= axis_tol * size
    turns = np.arctan2(q[..., 1], q[..., 0]) / (2 * np.pi) % 1.0
    gaps = _gaps(turns)
    # the axis is in the triangle when the origin is on no edge's outer side
    a, b, c = q[:, 0], q[:, 1], q[:, 2]

    def side(p, r):
        return p[:, 0] * r[:, 1] - p[:, 1] * r[:, 0]

    sides = np.stack([side(a, b), side(b, c), side(c, a)], axis=1)
    pierced = ~on_axis.any(axis=1) & ((sides >= 0).all(axis=1) | (sides <= 0).all(axis=1))
    width = np.where(pierced, gaps.min(axis=1), 1 - gaps.max(axis=1))
    # with a corner on the axis, the arc between the other two (none: no width)
    s = np.sort(np.where(on_axis, np.nan, turns), axis=1)  # NaN last
    two = np.abs(s[:, 1] - s[:, 0])
    width = np.where(on_axis.sum(axis=1) == 1, np.minimum(two, 1 - two), width)
    width = np.where(on_axis.sum(axis=1) >= 2, 0.0, width)
    return width, pierced


def u_spans(mesh, out):
    """The u span of each output triangle, checking they are the input's triangles in order."""
    faces = out.regular_faces
    np.testing.assert_array_equal(out.point_data[ORIGINAL_IDS][faces], mesh.regular_faces)
    u = out.active_texture_coordinates[faces][..., 0]
    assert np.isfinite(u).all()
    return np.ptp(u, axis=1)


def assert_no_smear(mesh, out, *, center, up):
    """Every triangle spans at most its own angular width (around the axis through ``center``)."""
    width, pierced = own_width(mesh.points, mesh.regular_faces, center, up)
    span = u_spans(mesh, out)
    worst = np.argmax(span - width)
    assert span[worst] <= width[worst] + FLOAT_SLACK, (worst, span[worst], width[worst])
    assert (span[pierced] <= 1 / 3 + FLOAT_SLACK).all()
    return pierced


MAPPINGS = {
    "spherical": lambda mesh, **kw: mesh.texmap.spherical(**kw),
    "cylindrical": lambda mesh, **kw: mesh.texmap.cylindrical(**kw),
}


def centroid(mesh):
    """The default centre of both mappings: the surface's area-weighted centroid."""
    surface = Surface(mesh)
    return uv.centroid(uv.centroid_sums(surface.points, surface.triangles))


# --- the default centre: on the axis of the meshes users have -------------------------------


@pytest.mark.parametrize("mapping", list(MAPPINGS))
@pytest.mark.parametrize("phi", [3, 4, 17, 30])
def test_spheres_of_every_longitude_count_get_clean_poles(mapping, phi):
    # every triangle of pv.Sphere lies between two neighbouring meridians: 1/theta of a turn
    for theta in range(3, 65):
        mesh = pv.Sphere(theta_resolution=theta, phi_resolution=phi)
        out = MAPPINGS[mapping](mesh, up="z")
        assert u_spans(mesh, out).max() <= 1 / theta + FLOAT_SLACK, theta
        assert_no_smear(mesh, out, center=(0, 0, 0), up=(0, 0, 1))


def test_the_odd_sphere_of_the_report():
    # 25 longitudes: the bounding box's centre is 0.002 off the axis, and its fan
    # spanned 0.46 of a turn
    mesh = pv.Sphere(theta_resolution=25)
    lo, hi = np.array(mesh.bounds).reshape(3, 2).T
    assert np.linalg.norm((lo + hi)[:2] / 2) > 1e-3  # the test can fail
    np.testing.assert_allclose(centroid(mesh), 0, atol=1e-8)
    out = mesh.texmap.spherical(up="z")
    assert u_spans(mesh, out).max() <= 1 / 25 + FLOAT_SLACK


@pytest.mark.parametrize("mapping", list(MAPPINGS))
def test_the_globe(mapping, globe):
    # 6.4e9-unit coordinates, its poles 36 points within 4e-7 of the axis, its
    # bounding box's centre 1.3e7 off the axis
    out = MAPPINGS[mapping](globe, up="z")
    span = u_spans(globe, out)
    assert span.max() <= 1 / 35 + FLOAT_SLACK
    assert_no_smear(globe, out, center=(0, 0, 0), up=(0, 0, 1))


ROTATED = [((3.0, -2.0, 5.0), (1.0, 2.0, 3.0)), ((-40.0, 7.0, 0.5), (0.0, 1.0, 0.0)),
           ((0.0, 0.0, 0.0), (1.0, -1.0, 0.2)), ((120.0, 80.0, -60.0), (-0.3, 0.1, 1.0))]


@pytest.mark.parametrize("mapping", list(MAPPINGS))
@pytest.mark.parametrize("center, direction", ROTATED)
@pytest.mark.parametrize("theta", [5, 24, 25, 63])
def test_spheres_moved_and_turned_off_the_axis(mapping, center, direction, theta):
    # float32 points far from the origin, turned: the poles are off the axis by rounding
    mesh = pv.Sphere(radius=2.0, center=center, direction=direction, theta_resolution=theta,
                     phi_resolution=19)
    out = MAPPINGS[mapping](mesh, up=direction)
    assert u_spans(mesh, out).max() <= 1 / theta + FLOAT_SLACK
    assert_no_smear(mesh, out, center=center, up=direction)


# --- the rule, whatever the centre --------------------------------------------------------


def _ring_edge_midpoint(mesh):
    """A point on the first ring's first edge, beside the +z pole (the axis through an edge)."""
    ring = np.flatnonzero(np.isclose(mesh.points[:, 2], mesh.points[:, 2][
        mesh.points[:, 2] < mesh.points[:, 2].max() - 1e-6].max()))
    a, b = mesh.points[ring[0]], mesh.points[ring[1]]
    return ((a + b) / 2)[:2].tolist() + [0.0]


@pytest.mark.parametrize("mapping", list(MAPPINGS))
@pytest.mark.parametrize("theta", [3, 8, 25, 40])
def test_off_axis_centres_keep_the_rule(mapping, theta):
    mesh = pv.Sphere(theta_resolution=theta, phi_resolution=15)
    lo, hi = np.array(mesh.bounds).reshape(3, 2).T
    rng = np.random.default_rng(theta)
    centres = [(lo + hi) / 2, [0.01, -0.004, 0.1], _ring_edge_midpoint(mesh),
               *(rng.uniform(-0.15, 0.15, (4, 3)) * [1, 1, 3])]
    pierced_seen = 0
    for center in centres:
        out = MAPPINGS[mapping](mesh, up="z", center=tuple(center))
        pierced_seen += assert_no_smear(mesh, out, center=center, up=(0, 0, 1)).sum()
    assert pierced_seen >= len(centres)  # the axis went through triangles, not only poles


def test_cylinder_caps():
    # a cap polygon is cut into triangles from its rim: the axis passes through one of
    # them (or along a diagonal, through two)
    for resolution in (3, 4, 7, 8, 25, 64):
        cylinder = pv.Cylinder(resolution=resolution, direction=(0, 0, 1), capping=True)
        mesh = cylinder.triangulate()
        out = mesh.texmap.cylindrical(up="z")
        pierced = assert_no_smear(mesh, out, center=(0, 0, 0), up=(0, 0, 1))
        assert 1 <= pierced.sum() <= 4, resolution  # through each cap (two where a diagonal)


# --- exact small cases -------------------------------------------------------------------


def _corner_u(points, *, center=(0.0, 0.0, 0.0), faces=None):
    faces = [3, 0, 1, 2] if faces is None else faces
    mesh = pv.PolyData(np.asarray(points, float), faces=faces)
    out = mesh.texmap.spherical(center=center)  # up = +y: phi = atan2(z, x)
    return out.active_texture_coordinates[out.regular_faces][..., 0].astype(float)


def _at(degrees):
    return [np.cos(np.radians(degrees)), 0.0, np.sin(np.radians(degrees))]


def test_a_triangle_pierced_in_its_interior():
    # corners at 0, 100 and 220 degrees: gaps of 100, 120 and 140 degrees, none over half
    # a turn; the corner facing the narrowest (100) takes the mean u of its two ends
    u = _corner_u([_at(0), _at(100), _at(220)])
    np.testing.assert_allclose(u, [[1.0, 1 - 100 / 360, 1 - 50 / 360]], atol=1e-6)


def test_the_corner_nearest_a_piercing_axis_gives_up_its_u():
    # the axis passes 0.01 beside corner A: B and C keep their longitudes, A is the pole
    b, c = np.array([-1.0, 0, 0.5]), np.array([-1.0, 0, -0.5])
    u_b = 1 - np.arctan2(0.5, -1.0) / (2 * np.pi)
    u = _corner_u([[0.01, 0, 0], b, c])
    np.testing.assert_allclose(u, [[0.5, u_b, 1 - u_b]], atol=1e-6)


def test_triangles_pierced_through_an_edge():
    # a diamond in the xz plane whose diagonal B-C runs through the axis: both triangles
    # cover half a turn each side of it; each gives one corner the mean of the other two
    points = [_at(0), _at(90), _at(180), _at(270)]  # B, A, C, D
    u = _corner_u(points, faces=[3, 0, 1, 2, 3, 0, 2, 3])
    np.testing.assert_allclose(np.ptp(u, axis=1), [0.25, 0.25], atol=1e-6)
    own = [[1.0, 0.75, 0.5], [1.0, 0.5, 0.25]]
    for corners, mine in zip(u, own):
        kept = np.isclose(corners % 1, np.array(mine) % 1, atol=1e-6)
        assert kept.sum() == 2  # one corner moved, to the middle of the other two
        moved = corners[~kept][0]
        np.testing.assert_allclose(moved, corners[kept].mean(), atol=1e-6)


def test_a_triangle_beside_the_axis_keeps_its_corners():
    # the axis passes 0.02 outside edge B-C: the triangle spans its own 0.49 of a turn
    points = np.array([_at(270), [1.0, 0, -0.02], [-1.0, 0, -0.02]])
    u = _corner_u(points)
    own = 1 - np.arctan2(points[:, 2], points[:, 0]) % (2 * np.pi) / (2 * np.pi)
    np.testing.assert_allclose(u, [own], atol=1e-6)
    assert 0.48 < np.ptp(own) < 0.5


def test_points_near_the_axis_are_on_it():
    # within 1e-6 of their distance from the centre, or within rounding of the offset
    pts = np.array([[0.4e-6, 1, 0], [3e-6, 1, 0], [0, 0, 0], [0, -2, 1e-7]])
    _, on_axis = spherical_uv(pts, center=(0, 0, 0))
    assert on_axis.tolist() == [True, False, True, True]
    far = np.array([[1000 + 6.1e-5, 1.0, 1000.0], [1000.01, 1.0, 1000.0]], np.float32)
    _, on_axis = spherical_uv(far, center=(1000.0, 0.0, 1000.0))
    assert on_axis.tolist() == [True, False]  # one float32 ulp of 1000 off the axis is on it
    assert uv.AXIS_TOLERANCE == 1e-6


def test_a_pole_fan_with_its_pole_off_the_axis_by_rounding():
    # float64, the pole 1e-9 off the axis: its fan is a fan, not a swirl
    theta = np.radians(np.arange(0, 360, 30))
    ring = np.column_stack([0.1 * np.cos(theta), np.full(12, 0.99), 0.1 * np.sin(theta)])
    points = np.vstack([[1e-9, 1.0, 0.0], ring])
    faces = np.column_stack([np.full(12, 3), np.zeros(12, int), 1 + np.arange(12),
                             1 + (np.arange(12) + 1) % 12]).ravel()
    u = _corner_u(points, faces=faces)
    np.testing.assert_allclose(np.ptp(u, axis=1), 1 / 12, atol=1e-6)


# --- the centre itself -------------------------------------------------------------------


def test_the_centroid_weighs_by_area_not_by_points():
    # a hemisphere's points crowd at the pole of vtkSphereSource; its centroid is the
    # shell's centre of mass, r/2 along the axis
    cap = pv.Sphere(radius=1.0, theta_resolution=200, phi_resolution=200, end_phi=90)
    center = centroid(cap)
    np.testing.assert_allclose(center, [0, 0, 0.5], atol=2e-4)
    assert abs(cap.points[:, 2].mean() - 0.5) > 0.05  # the mean of the points is not it


def test_the_centroid_of_a_surface_without_area_is_the_mean_of_its_points():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [6, 0, 0]])
    sums = uv.centroid_sums(pts, np.array([[0, 1, 2], [1, 2, 3]]))
    assert sums[3] == 0.0
    np.testing.assert_allclose(uv.centroid(sums), [2.25, 0, 0])
    with pytest.raises(ValueError, match="no points"):
        uv.centroid(uv.centroid_sums(np.zeros((0, 3)), np.zeros((0, 3), int)))
    with pytest.raises(ValueError, match="outside"):
        uv.centroid_sums(pts, np.array([[0, 1, 4]]))
    with pytest.raises(ValueError, match="NaN"):
        uv.centroid_sums(np.array([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))


def test_the_centroid_is_the_default_of_every_mapping_around_an_axis():
    mesh = pv.Sphere(theta_resolution=25, phi_resolution=12, center=(1.0, 2.0, 3.0))
    points = mesh.points.copy()
    points[points[:, 2] > 3.2] *= [1.0, 1.0, 1.3]  # lopsided: no centre is the obvious one
    mesh.points = points
    center = tuple(centroid(mesh))
    for name, call in MAPPINGS.items():
        default = call(mesh, up="z").active_texture_coordinates
        given = call(mesh, up="z", center=center).active_texture_coordinates
        np.testing.assert_array_equal(default, given, err_msg=name)


@pytest.mark.parametrize("mapping, filter_name", [("spherical", "TextureMapToSphere"),
                                                  ("cylindrical", "TextureMapToCylinder")])
def test_every_front_end_takes_the_centroid(mapping, filter_name, tmp_path, capsys):
    # the odd sphere, whose bounding box's centre is off the axis: the filter and the
    # command line give what the accessor gives, clean poles
    from pvtexmap import cli, filters

    mesh = pv.Sphere(theta_resolution=25, phi_resolution=12)
    want = MAPPINGS[mapping](mesh, up="z")
    assert u_spans(mesh, want).max() <= 1 / 25 + FLOAT_SLACK
    vtk_filter = getattr(filters, filter_name)()
    vtk_filter.SetInputData(mesh)
    vtk_filter.SetUp("z")
    vtk_filter.Update()
    path, out = tmp_path / "in.vtp", tmp_path / "out.vtp"
    mesh.save(path)
    cli.main(["map", mapping, str(path), str(out), "--up", "z"])
    capsys.readouterr()
    for got in (pv.wrap(vtk_filter.GetOutput()), pv.read(out)):
        np.testing.assert_array_equal(got.faces, want.faces)
        np.testing.assert_array_equal(got.active_texture_coordinates,
                                      want.active_texture_coordinates)
