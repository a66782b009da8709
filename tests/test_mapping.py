"""The UV mappings on meshes: accessor, VTK filters, seams, data carried, bad input."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from helpers import spherical_formula, vtk_messages, vtk_quiet
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pvtexmap import cylindrical_uv, filters, spherical_uv
from pvtexmap.names import ORIGINAL_IDS

MAPPINGS = {
    "planar": (filters.TextureMapToPlane, {}),
    "spherical": (filters.TextureMapToSphere, {}),
    "cylindrical": (filters.TextureMapToCylinder, {}),
    "cube": (filters.TextureMapToCube, {}),
    "atlas": (filters.TextureMapToAtlas, {}),
}


@pytest.fixture
def sphere():
    """A y-up UV sphere with poles at (0, +-0.5, 0), extra point and cell data."""
    mesh = pv.Sphere(theta_resolution=24, phi_resolution=18, direction=(0, 1, 0))
    mesh.point_data["label"] = np.arange(mesh.n_points) * 10
    mesh.point_data["vec"] = mesh.points * 2
    mesh.cell_data["cid"] = np.arange(mesh.n_cells)
    return mesh


def corner_uv(mesh):
    return mesh.active_texture_coordinates[mesh.regular_faces]


# --- spherical --------------------------------------------------------------


def test_spherical_seams_split(sphere):
    out = sphere.texmap.spherical()
    cuv = corner_uv(out)
    assert np.ptp(cuv[..., 0], axis=1).max() < 0.5  # no triangle spans the wrap
    ids = out.point_data[ORIGINAL_IDS]
    np.testing.assert_array_equal(ids[: sphere.n_points], np.arange(sphere.n_points))
    # every corner: the spherical formula, modulo the +1 wrap, except at the poles
    pts = out.points[out.regular_faces]
    expected = spherical_formula(pts.reshape(-1, 3)).reshape(-1, 3, 2)
    pole = np.abs(pts[..., 1]) > 0.4999
    diff = cuv - expected
    diff[..., 0] -= np.round(diff[..., 0])
    assert np.abs(diff[~pole]).max() < 1e-5
    # pole corners: the mean u of the triangle's other two corners
    t, k = np.nonzero(pole)
    others = cuv[t][:, :, 0].sum(axis=1) - cuv[t, k, 0]
    np.testing.assert_allclose(cuv[t, k, 0], others / 2, atol=1e-6)
    np.testing.assert_allclose(cuv[t, k, 1], np.where(pts[t, k, 1] > 0, 1.0, 0.0), atol=1e-6)


def test_spherical_without_split_is_per_point(sphere):
    out = sphere.texmap.spherical(split_seams=False)
    assert out.n_points == sphere.n_points and ORIGINAL_IDS not in out.point_data
    uv, seed = out.active_texture_coordinates, spherical_formula(sphere.points)
    np.testing.assert_allclose(uv[:, 1], seed[:, 1], atol=1e-5)
    # points on the seam plane get u = 0 or 1 as the centroid's rounding puts them
    du = uv[:, 0] - seed[:, 0]
    assert np.abs(du - np.round(du)).max() < 1e-5


def test_split_points_carry_point_data_and_cell_data(sphere):
    out = sphere.texmap.spherical()
    ids = out.point_data[ORIGINAL_IDS]
    assert out.n_points > sphere.n_points
    np.testing.assert_array_equal(out.points, sphere.points[ids])
    np.testing.assert_array_equal(out.point_data["label"], sphere.point_data["label"][ids])
    np.testing.assert_array_equal(out.point_data["vec"], sphere.point_data["vec"][ids])
    np.testing.assert_array_equal(out.point_data["Normals"], sphere.point_data["Normals"][ids])
    np.testing.assert_array_equal(out.cell_data["cid"], sphere.cell_data["cid"])
    # same triangles, in the same order, on the same original points
    np.testing.assert_array_equal(ids[out.regular_faces], sphere.regular_faces)
    assert out.point_data.active_texture_coordinates_name == "Texture Coordinates"
    assert out.point_data.active_normals_name == "Normals"


def test_output_cells_hold_their_numpy_memory(sphere):
    # VTK 9.2's vtkCellArray.SetData shares the buffer of the arrays it is given, not
    # the arrays, which alone held the numpy memory: ParaView 5.11 aborted. The arrays
    # the cells keep (their shallow copies share them) must hold it themselves.
    from vtkmodules.util.numpy_support import vtk_to_numpy

    for out in (sphere.texmap.spherical(), sphere.texmap.cube()):
        polys = out.GetPolys()
        for array in (polys.GetOffsetsArray(), polys.GetConnectivityArray()):
            held = getattr(array, "_numpy_reference", None)
            assert held is not None and np.shares_memory(vtk_to_numpy(array), held)
        np.testing.assert_array_equal(out.regular_faces.shape, (sphere.n_cells, 3))


@pytest.mark.parametrize("name", list(MAPPINGS))
def test_input_unchanged(sphere, name, unchanged):
    with unchanged(sphere):
        out = getattr(sphere.texmap, name)()
    assert out is not sphere
    assert sphere.active_texture_coordinates is None


def test_spherical_up_and_center(sphere):
    shifted = sphere.translate((1, 2, 3), inplace=False).rotate_x(90, point=(1, 2, 3))
    a = sphere.texmap.spherical(center=(0, 0, 0))
    b = shifted.texmap.spherical(up=(0, 0, 1), center=(1, 2, 3))
    assert a.n_points == b.n_points
    np.testing.assert_allclose(b.active_texture_coordinates, a.active_texture_coordinates,
                               atol=2e-5)


def test_spherical_chained_split_keeps_original_ids(sphere):
    once = sphere.texmap.spherical()
    twice = once.texmap.spherical(up=(1, 0, 0))
    ids = twice.point_data[ORIGINAL_IDS]
    np.testing.assert_array_equal(twice.points, sphere.points[ids])


# --- cylindrical --------------------------------------------------------------


def test_cylindrical_on_cylinder():
    mesh = pv.Cylinder(direction=(0, 1, 0), resolution=32, height=3.0, capping=False)
    out = mesh.texmap.cylindrical().triangulate()
    cuv = corner_uv(out)
    assert np.ptp(cuv[..., 0], axis=1).max() < 0.5
    pts = out.points
    u = spherical_formula(pts * [1, 0, 1] + [0, 1e-9, 0])[:, 0]
    du = out.active_texture_coordinates[:, 0] - u
    assert np.abs(du - np.round(du)).max() < 1e-5
    np.testing.assert_allclose(out.active_texture_coordinates[:, 1], (pts[:, 1] + 1.5) / 3,
                               atol=1e-6)


def test_cylindrical_axis_points_take_mean_u():
    # a cap: a fan of triangles around a centre point on the axis
    n = 12
    ring = np.column_stack([np.cos(np.arange(n) * 2 * np.pi / n), np.full(n, 0.5),
                            np.sin(np.arange(n) * 2 * np.pi / n)])
    bottom = ring * [1, -1, 1]
    pts = np.vstack([[[0.0, 0.5, 0.0]], ring, bottom])
    fan = [(0, 1 + i, 1 + (i + 1) % n) for i in range(n)]
    side = [(1 + i, 1 + n + i, 1 + (i + 1) % n) for i in range(n)]
    mesh = pv.PolyData(pts, faces=np.hstack([[3, *f] for f in fan + side]))
    out = mesh.texmap.cylindrical()
    cuv = corner_uv(out)[:n]
    np.testing.assert_allclose(cuv[:, 0, 0], (cuv[:, 1, 0] + cuv[:, 2, 0]) / 2, atol=1e-6)
    assert np.ptp(corner_uv(out)[..., 0], axis=1).max() < 0.5
    assert (out.point_data[ORIGINAL_IDS] == 0).sum() == n  # one centre per triangle, none unused


# --- cube ------------------------------------------------------------------------


def cut_edges(mesh):
    """Edges of the original mesh whose two triangles disagree on its uv."""
    ids = mesh.point_data[ORIGINAL_IDS]
    tri = mesh.regular_faces
    uv = mesh.active_texture_coordinates
    seen = {}
    cuts = 0
    for t in tri:
        for i in range(3):
            a, b = t[i], t[(i + 1) % 3]
            key = tuple(sorted((ids[a], ids[b])))
            here = {ids[a]: tuple(uv[a]), ids[b]: tuple(uv[b])}
            if key in seen:
                cuts += seen.pop(key) != here
            else:
                seen[key] = here
    return cuts


def test_cube_cross_has_seven_cut_edges():
    cube = pv.Cube(x_length=2, y_length=2, z_length=2).triangulate().clean()
    out = cube.texmap.cube()
    assert cut_edges(out) == 7
    assert out.n_points == 14  # the cross of an unfolded cube has 14 corners
    uv = out.active_texture_coordinates
    np.testing.assert_allclose([uv[:, 0].min(), uv[:, 0].max()], [0, 1])
    np.testing.assert_allclose([uv[:, 1].min(), uv[:, 1].max()], [0, 1])


def test_cube_faces_layout_fills_unit_square():
    cube = pv.Cube().triangulate().clean()
    out = cube.texmap.cube(layout="faces")
    cuv = corner_uv(out)
    assert cuv.min() == 0 and cuv.max() == 1
    # every face triangle spans half the square
    assert np.allclose(np.ptp(cuv, axis=1), 1.0)


def test_cube_flat_mesh_is_one_face():
    plane = pv.Plane(i_resolution=4, j_resolution=4)
    out = plane.texmap.cube()
    uv = out.active_texture_coordinates
    # the +Z cell of the cross: u in [1/4, 1/2], v in [1/3, 2/3]
    assert uv[:, 0].min() == pytest.approx(0.25) and uv[:, 0].max() == pytest.approx(0.5)
    assert uv[:, 1].min() == pytest.approx(1 / 3) and uv[:, 1].max() == pytest.approx(2 / 3)


# --- planar ---------------------------------------------------------------------


def test_planar_seed_square():
    plane = pv.Plane(i_size=1, j_size=1, i_resolution=10, j_resolution=4)
    out = plane.texmap.planar()
    np.testing.assert_allclose(out.active_texture_coordinates, plane.points[:, :2] + 0.5,
                               atol=1e-7)
    assert out.n_cells == 2 * plane.n_cells  # quads triangulated
    assert (out.faces.reshape(-1, 4)[:, 0] == 3).all()


def test_planar_explicit_plane():
    plane = pv.Plane(i_size=2, j_size=2)
    out = plane.texmap.planar(origin=(-1, -1, 0), point_u=(1, -1, 0), point_v=(-1, 1, 0))
    np.testing.assert_allclose(out.active_texture_coordinates, (plane.points[:, :2] + 1) / 2,
                               atol=1e-7)


def test_planar_on_line_is_an_error():
    line = pv.PolyData(np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), faces=[3, 0, 1, 2])
    with pytest.raises(ValueError, match="collinear"):
        line.texmap.planar()


# --- atlas -------------------------------------------------------------------------


def test_atlas_charts(sphere):
    out = sphere.texmap.atlas()
    uv = out.active_texture_coordinates
    assert uv.min() >= 0 and uv.max() <= 1
    ids = out.point_data[ORIGINAL_IDS]
    np.testing.assert_array_equal(ids[out.regular_faces], sphere.regular_faces)
    # charts are flattened without flips: UV area has one sign per chart and
    # the total UV area is a sizeable part of the square
    cuv = corner_uv(out).astype(float)
    e1, e2 = cuv[:, 1] - cuv[:, 0], cuv[:, 2] - cuv[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    assert area.sum() > 0.3


def test_atlas_options_passed_through(sphere):
    coarse = sphere.texmap.atlas(padding=8, resolution=256)
    assert coarse.active_texture_coordinates.max() <= 1
    with pytest.raises(ValueError, match="unknown atlas option.*padding"):
        sphere.texmap.atlas(paddding=2)


# --- polygons, verts and lines ---------------------------------------------------------


def test_mixed_cells_verts_lines_pass_through():
    quad = pv.Plane(i_resolution=2, j_resolution=2)
    extra = np.array([[0.0, 0.0, 1.0], [0.0, 0.2, 1.0]])
    n = quad.n_points
    mesh = pv.PolyData(
        np.vstack([quad.points, extra]),
        faces=quad.faces,
        verts=[1, n],
        lines=[2, n, n + 1],
    )
    mesh.cell_data["cid"] = np.arange(mesh.n_cells)
    out = mesh.texmap.cube()
    np.testing.assert_array_equal(out.verts, mesh.verts)
    np.testing.assert_array_equal(out.lines, mesh.lines)
    # verts first, lines next, then two triangles per quad (VTK's cell order)
    np.testing.assert_array_equal(out.cell_data["cid"], [0, 1, 2, 2, 3, 3, 4, 4, 5, 5])
    np.testing.assert_array_equal(out.points[n : n + 2], extra)


def test_polygon_triangulated():
    hexagon = pv.Polygon(n_sides=6)
    out = hexagon.texmap.planar()
    assert hexagon.n_lines == 1 and out.n_lines == 1
    assert out.n_faces == 4 and (out.regular_faces >= 0).all()


# --- bad input -------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(MAPPINGS))
def test_empty_mesh(name):
    with pytest.raises(ValueError, match="empty"):
        getattr(pv.PolyData().texmap, name)()


@pytest.mark.parametrize("name", list(MAPPINGS))
def test_nan_points(sphere, name):
    bad = sphere.copy()
    bad.points[3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        getattr(bad.texmap, name)()


@pytest.mark.parametrize("name", list(MAPPINGS))
def test_non_polydata(name):
    grid = pv.ImageData(dimensions=(3, 3, 3))
    with pytest.raises(TypeError, match=r"extract_surface\(\)"):
        getattr(grid.texmap, name)()


@pytest.mark.parametrize("name", list(MAPPINGS))
def test_only_verts(name):
    cloud = pv.PolyData(np.random.default_rng(0).normal(size=(5, 3)))
    with pytest.raises(ValueError, match="no polygons"):
        getattr(cloud.texmap, name)()


def test_polygons_that_cannot_be_cut_say_so():
    n = 65536  # more corners than VTK's polygon triangulation cuts
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    disc = pv.PolyData(np.c_[np.cos(angle), np.sin(angle), 0 * angle], faces=np.r_[n, np.arange(n)])
    with pytest.raises(ValueError, match="none of the mesh's 1 polygons could be cut into "
                       "triangles"):
        disc.texmap.planar()


def test_zero_up_and_axis(sphere):
    with pytest.raises(ValueError, match="up must be a non-zero"):
        sphere.texmap.spherical(up=(0, 0, 0))
    with pytest.raises(ValueError, match="up must be a non-zero"):
        sphere.texmap.cylindrical(up=(0, 0, 0))


@pytest.mark.parametrize("name", ["spherical", "cylindrical"])
def test_split_seams_must_be_a_flag(sphere, name):
    with pytest.raises(TypeError, match="split_seams must be True or False, got 'no'"):
        getattr(sphere.texmap, name)(split_seams="no")


def test_tangents_split_must_be_a_flag(sphere):
    with pytest.raises(TypeError, match="split must be True or False, got 'no'"):
        sphere.texmap.spherical().texmap.tangents(split="no")


def test_filter_takes_vtk_style_int_flags(sphere):
    alg = filters.TextureMapToSphere()
    alg.SetInputData(sphere)
    alg.SetSplitSeams(0)  # as a VTK user writes it
    alg.Update()
    assert alg.GetOutput().GetNumberOfPoints() == sphere.n_points


def corners_and_ids(mesh):
    """(M, 3, 2) texture coordinates of every triangle corner, and the source point ids."""
    ids = mesh.point_data[ORIGINAL_IDS] if ORIGINAL_IDS in mesh.point_data else np.arange(
        mesh.n_points)
    return corner_uv(mesh), ids[mesh.regular_faces]


def assert_pole_rule(mesh, singular):
    """Every corner at a point of ``singular`` has the mean u of its triangle's others."""
    uv, ids = corners_and_ids(mesh)
    assert np.isfinite(mesh.active_texture_coordinates).all()
    at = np.isin(ids, singular)
    checked = 0
    for tri in np.flatnonzero(at.any(axis=1) & ~at.all(axis=1)):
        others = uv[tri, ~at[tri], 0]
        for corner in np.flatnonzero(at[tri]):
            assert uv[tri, corner, 0] == pytest.approx(others.mean(), abs=1e-6)
            checked += 1
    assert checked > 0


def test_point_at_the_centre_is_a_pole():
    mesh = pv.PolyData(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, -1, 0]]),
                       faces=[3, 0, 1, 2, 3, 1, 2, 3])
    out = mesh.texmap.spherical(center=(0, 0, 0), up="z")
    assert_pole_rule(out, [0])
    uv, ids = corners_and_ids(out)
    assert uv[0, 0, 1] == 0.5  # no direction: on the equator


def test_plane_maps_spherically_with_its_centre_point():
    plane = pv.Plane(i_resolution=8, j_resolution=8)
    centre = np.flatnonzero(np.all(plane.points == plane.center, axis=1))
    assert centre.size == 1  # the bounds centre is a point of the mesh
    out = plane.texmap.spherical()
    assert_pole_rule(out, centre)


def capped_cylinder(n=24):
    """A closed cylinder along x whose caps are fans around a point on the axis."""
    angle = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([np.zeros(n), np.cos(angle), np.sin(angle)])
    points = np.vstack([ring + (-0.5, 0, 0), ring + (0.5, 0, 0), [(-0.5, 0, 0), (0.5, 0, 0)]])
    i, j = np.arange(n), (np.arange(n) + 1) % n
    faces = np.vstack([np.column_stack([i, j, n + j]), np.column_stack([i, n + j, n + i]),
                       np.column_stack([np.full(n, 2 * n), j, i]),
                       np.column_stack([np.full(n, 2 * n + 1), n + i, n + j])])
    return pv.PolyData.from_regular_faces(points, faces), [2 * n, 2 * n + 1]


def test_cylinder_with_points_on_its_axis():
    cylinder, centres = capped_cylinder()
    out = cylinder.texmap.cylindrical(up="x")
    assert_pole_rule(out, centres)


def test_axis_names_mean_the_axes():
    sphere = pv.Sphere()
    assert sphere.texmap.spherical(up="z") == sphere.texmap.spherical(up=(0, 0, 1))
    assert sphere.texmap.spherical(up="-x") == sphere.texmap.spherical(up=(-1, 0, 0))
    assert (sphere.texmap.cylindrical(up="Y") == sphere.texmap.cylindrical(up=(0, 1, 0)))
    for bad in ("w", "--z", "xy"):
        with pytest.raises(ValueError, match=r"up takes an axis name \(x, y, z, -x, -y, -z\) "
                                             r"or three numbers, got '"):
            sphere.texmap.spherical(up=bad)


def test_seam_at_180_puts_the_prime_meridian_in_the_middle():
    # an equirectangular Earth image: longitude 0 (+x) at u = 0.5, 90 degrees east (+y) at 0.75
    points = np.array([[1.0, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    uv, _ = spherical_uv(points, center=(0, 0, 0), up="z", seam=180)
    np.testing.assert_allclose(uv[:4, 0], [0.5, 0.75, 0.0, 0.25], atol=1e-7)
    default, _ = spherical_uv(points, center=(0, 0, 0), up="z")
    np.testing.assert_allclose(default[:4, 0] % 1, [0.0, 0.25, 0.5, 0.75], atol=1e-7)
    np.testing.assert_array_equal(uv[:, 1], default[:, 1])  # latitude unchanged
    cyl, _ = cylindrical_uv(points, center=(0, 0, 0), up="z", seam=90)
    np.testing.assert_allclose(cyl[:4, 0] % 1, [0.75, 0.0, 0.25, 0.5], atol=1e-7)
    with pytest.raises(TypeError, match="seam must be a longitude"):
        spherical_uv(points, seam="east")


def test_a_named_uv_set_keeps_the_others():
    sphere = pv.Sphere().texmap.spherical(up="z")
    both = sphere.texmap.cube(name="Cube UV")
    assert both.point_data.active_texture_coordinates_name == "Cube UV"
    assert "Texture Coordinates" in both.point_data
    ids = both.point_data[ORIGINAL_IDS]
    # the first set follows the cube's split points to their copies
    np.testing.assert_array_equal(both["Texture Coordinates"][ids < sphere.n_points][:5],
                                  sphere.active_texture_coordinates[ids[:5]])
    with pytest.raises(ValueError, match="name must be a non-empty string"):
        sphere.texmap.planar(name="")


def test_multiblock_maps_block_by_block():
    sphere, box = pv.Sphere(), pv.Cube().triangulate()
    blocks = pv.MultiBlock({"sphere": sphere, "box": box})
    blocks.append(pv.MultiBlock([sphere]), "nested")
    blocks.append(None, "empty")
    out = blocks.texmap.spherical(up="z")
    assert isinstance(out, pv.MultiBlock) and out.keys() == blocks.keys()
    assert out["sphere"] == sphere.texmap.spherical(up="z")
    assert out["box"] == box.texmap.spherical(up="z")
    assert out["nested"][0] == out["sphere"] and out["empty"] is None
    assert blocks["sphere"].active_texture_coordinates is None  # inputs unchanged
    with pytest.raises(TypeError, match=r"block 1 \('grid'\).*extract_surface"):
        pv.MultiBlock({"sphere": sphere, "grid": pv.ImageData(dimensions=(3, 3, 3))}).texmap.cube()


def test_cube_of_coincident_points():
    mesh = pv.PolyData(np.ones((3, 3)), faces=[3, 0, 1, 2])
    with pytest.raises(ValueError, match="coincide"):
        mesh.texmap.cube()


# --- VTK filters ------------------------------------------------------------------------


FILTER_CASES = [
    ("planar", {"origin": (-1, -1, 0), "point_u": (1, -1, 0), "point_v": (-1, 1, 0)}),
    ("planar", {}),
    ("spherical", {"up": (0, 0, 1), "center": (0.1, 0, 0)}),
    ("spherical", {"split_seams": False}),
    ("cylindrical", {"up": (1, 0, 0)}),
    ("cylindrical", {"up": "z", "height_range": (-0.4, 0.6)}),
    ("cube", {"layout": "faces", "size": 3.0}),
    ("atlas", {}),
]


@pytest.mark.parametrize("name, options", FILTER_CASES)
def test_filter_equals_accessor(sphere, name, options):
    cls, _ = MAPPINGS[name]
    alg = cls()
    if name == "atlas":
        alg.SetOptions(options)
    for key, value in options.items():
        setter = "Set" + "".join(p.capitalize() for p in key.split("_"))
        getattr(alg, setter)(value)
        assert getattr(alg, "G" + setter[1:])() == (tuple(value) if isinstance(value, tuple)
                                                     else value)
    alg.SetInputData(sphere)
    alg.Update()
    got = pv.wrap(alg.GetOutput())
    want = getattr(sphere.texmap, name)(**options)
    assert got.n_points == want.n_points
    np.testing.assert_array_equal(got.points, want.points)
    np.testing.assert_array_equal(got.faces, want.faces)
    np.testing.assert_array_equal(got.active_texture_coordinates,
                                  want.active_texture_coordinates)


def test_filter_in_vtk_pipeline_and_modified():
    from vtkmodules.vtkFiltersSources import vtkSphereSource

    source = vtkSphereSource()
    source.SetThetaResolution(16)
    alg = filters.TextureMapToSphere()
    alg.SetInputConnection(source.GetOutputPort())
    alg.Update()
    first = alg.GetOutput().GetNumberOfPoints()
    mtime = alg.GetMTime()
    alg.SetUp(0, 0, 1)
    assert alg.GetMTime() > mtime
    alg.SetUp((0, 0, 1))  # the same value: no change
    mtime = alg.GetMTime()
    alg.SetUp(0, 0, 1)
    assert alg.GetMTime() == mtime
    alg.SplitSeamsOff()
    assert alg.GetSplitSeams() is False
    alg.Update()
    assert alg.GetOutput().GetNumberOfPoints() == source.GetOutput().GetNumberOfPoints()
    assert first > alg.GetOutput().GetNumberOfPoints()


def test_filter_reports_errors_through_vtk(sphere):
    alg = filters.TextureMapToSphere()
    alg.SetInputData(sphere)
    alg.SetUp(0, 0, 0)
    messages = vtk_messages(alg)
    with vtk_quiet():
        alg.Update()
    assert messages == [
        "TextureMapToSphere: up must be a non-zero direction, got [0.0, 0.0, 0.0]"
    ]
    assert alg.GetOutput().GetNumberOfPoints() == 0


# --- properties on random closed surfaces -------------------------------------------------


def _crossed_by_the_axis(mesh, up):
    """Which triangles the line through the origin along ``up`` passes through (either way),
    by the sign of the line's side of each edge."""
    corners = mesh.points[mesh.regular_faces]
    sides = np.stack([np.einsum("ij,j->i", np.cross(corners[:, k], corners[:, (k + 1) % 3]), up)
                      for k in range(3)], axis=1)
    return (sides > 0).all(axis=1) | (sides < 0).all(axis=1)


# unchanged only hands out a checker, so sharing it between examples is safe
@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(0, 2**32 - 1), st.integers(12, 80),
       st.sampled_from([(0, 1, 0), (0, 0, 1), (1, 1, 0)]))
def test_spherical_split_property(unchanged, seed, n, up):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    hull = pv.PolyData(d).delaunay_3d().extract_surface(algorithm="dataset_surface")
    hull.point_data.remove(ORIGINAL_IDS)  # left by extract_surface; ours would extend it
    hull.point_data["tag"] = np.arange(hull.n_points)
    with unchanged(hull):
        out = hull.texmap.spherical(center=(0, 0, 0), up=up)
    cuv = corner_uv(out)
    assert np.isfinite(cuv).all()
    # every triangle off the poles takes the shortest way round: its u span is
    # one turn less the widest circular gap between its corners' u; one the axis
    # passes through (no gap over half a turn) spans its narrowest gap, the corner
    # facing it moved
    ids = out.point_data[ORIGINAL_IDS]
    pole = (np.abs(hull.points @ (np.array(up) / np.linalg.norm(up))) > 1 - 1e-9)[
        hull.regular_faces]
    keep = ~pole.any(axis=1)
    direct = hull.texmap.spherical(center=(0, 0, 0), up=up, split_seams=False)
    seed_u = direct.active_texture_coordinates[hull.regular_faces][..., 0]
    order = np.argsort(seed_u, axis=1)
    u = np.take_along_axis(seed_u, order, axis=1)
    gaps = np.column_stack([u[:, 0] + 1 - u[:, 2], u[:, 1] - u[:, 0], u[:, 2] - u[:, 1]])
    pierced = keep & (gaps.max(axis=1) < 0.5)
    # the triangles the axis line crosses (a random hull need not hold the centre)
    assert pierced.sum() == _crossed_by_the_axis(hull, np.array(up, float)).sum() or pole.any()
    span = np.ptp(cuv[:, :, 0], axis=1)
    np.testing.assert_allclose(span[keep & ~pierced], 1 - gaps.max(axis=1)[keep & ~pierced],
                               atol=1e-6)
    np.testing.assert_allclose(span[pierced], gaps.min(axis=1)[pierced], atol=1e-6)
    moved = np.zeros(seed_u.shape, bool)
    facing = order[np.arange(len(u)), (np.argmin(gaps, axis=1) + 1) % 3]
    moved[np.flatnonzero(pierced), facing[pierced]] = True
    np.testing.assert_array_equal(out.point_data["tag"], ids)
    np.testing.assert_array_equal(ids[out.regular_faces], hull.regular_faces)
    # nothing left unused, u is the formula's u modulo 1 but at the poles and moved
    # corners (v exactly the formula's v)
    assert np.unique(out.regular_faces).size == out.n_points
    ref = direct.active_texture_coordinates[ids]
    np.testing.assert_allclose(out.active_texture_coordinates[:, 1], ref[:, 1], atol=1e-6)
    du = (cuv[..., 0] - seed_u)[~pole & ~moved]
    assert np.abs(du - np.round(du)).max() < 1e-6
