"""Pinhole cameras: OpenCV's model, VTK's cameras, pixels to texture space (pvtexmap.camera)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
import pyvista as pv
import test_files
from test_files import assert_valid, gltf_json_and_bin

from pvtexmap import sample_texture
from pvtexmap._checks import OptionError
from pvtexmap.bake import BakeWarning
from pvtexmap.camera import as_camera, camera_from_view, pixels_to_uv, project_points
from pvtexmap.names import TEXEL_COVERED, TEXEL_MISSED
from pvtexmap.textures import checker

gltf_validator = test_files.gltf_validator  # the Khronos validator fixture, shared


def vtk_display(plotter, points):
    """VTK's own display coordinates of world points (origin bottom left, pixel edges)."""
    out = []
    for point in points:
        plotter.renderer.SetWorldPoint(*point, 1.0)
        plotter.renderer.WorldToDisplay()
        out.append(plotter.renderer.GetDisplayPoint()[:2])
    return np.array(out)


def _posed_plotter(window_size, window_center, horizontal):
    """A rendered plotter of a sphere whose camera is posed off its defaults."""
    plotter = pv.Plotter(window_size=window_size)
    plotter.add_mesh(pv.Sphere())
    camera = plotter.camera
    camera.position, camera.focal_point, camera.up = (3, 1, 2), (0, 0.1, 0), (0, 0, 1)
    camera.view_angle = 40
    camera.SetWindowCenter(*window_center)
    camera.SetUseHorizontalViewAngle(horizontal)
    plotter.render()
    return plotter


@pytest.mark.parametrize("window_center, horizontal", [((0, 0), False), ((0.2, -0.1), False),
                                                       ((0, 0), True)])
def test_a_vtk_camera_projects_where_vtk_draws(window_center, horizontal):
    plotter = _posed_plotter((640, 480), window_center, horizontal)
    camera = plotter.camera
    points = np.random.default_rng(1).random((20, 3)) - 0.5
    expected = vtk_display(plotter, points)
    plotter.close()
    ours = camera_from_view(camera.position, camera.focal_point, camera.up, camera.view_angle,
                            (640, 480), window_center=window_center,
                            horizontal_angle=horizontal)
    pixels = project_points(points, ours).pixels
    # OpenCV's pixel centres are at integers, VTK's display coordinates at half-integers,
    # and VTK counts rows from the bottom
    assert np.allclose(pixels[:, 0] + 0.5, expected[:, 0], atol=1e-6)
    assert np.allclose(480 - (pixels[:, 1] + 0.5), expected[:, 1], atol=1e-6)


def test_distortion_moves_points_as_opencv_does():
    cv2 = pytest.importorskip("cv2")
    rng = np.random.default_rng(2)
    rvec, tvec = np.array([0.3, -0.2, 0.1]), np.array([0.1, -0.2, 4.0])
    K = np.array([[800.0, 0.0, 330.0], [0.0, 780.0, 250.0], [0.0, 0.0, 1.0]])  # OpenCV: no skew
    distortion = np.array([0.12, -0.07, 0.002, -0.003, 0.02])
    points = rng.random((50, 3)) - 0.5
    camera = as_camera(K, rvec, tvec, image_size=(640, 480), distortion=distortion)
    expected, _ = cv2.projectPoints(points, rvec, tvec, K, distortion)
    assert np.allclose(project_points(points, camera).pixels, expected[:, 0], atol=1e-9)
    assert np.allclose(camera.R, cv2.Rodrigues(rvec)[0], atol=1e-12)


def test_rodrigues_and_matrix_give_one_camera():
    angle = np.radians(30)
    R = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0],
                  [0, 0, 1]])
    K = [[100, 0, 50], [0, 100, 40], [0, 0, 1]]
    a = as_camera(K, R, [0, 0, 3], image_size=(100, 80))
    b = as_camera(K, [0, 0, angle], [0, 0, 3], image_size=(100, 80))
    assert np.allclose(a.R, b.R, atol=1e-15)
    assert np.allclose(a.center, [0, 0, -3]) and np.allclose(b.center, [0, 0, -3])


def test_pixel_centres_map_to_texel_centres():
    # the top-left pixel's centre is texel (row 0, column 0)'s centre (docs/conventions.rst)
    uv = pixels_to_uv([[0.0, 0.0], [639.0, 479.0], [319.5, 239.5]], (640, 480))
    assert np.allclose(uv, [[0.5 / 640, 1 - 0.5 / 480], [1 - 0.5 / 640, 0.5 / 480], [0.5, 0.5]],
                       rtol=0, atol=1e-15)


def test_points_behind_the_camera_have_negative_depth_and_no_nan():
    camera = camera_from_view((0, 0, 5), (0, 0, 0), (0, 1, 0), 30, (64, 48))
    projected = project_points([[0, 0, 6.0], [0, 0, 5.0], [0, 0, 0.0]], camera)
    assert projected.depth.tolist() == [-1.0, 0.0, 5.0]
    assert np.isfinite(projected.pixels).all()


@pytest.mark.parametrize("kwargs, match", [
    (dict(K=np.eye(2)), "3 x 3 camera matrix"),
    (dict(K=[[-1, 0, 0], [0, 1, 0], [0, 0, 1]]), "fx, fy > 0"),
    (dict(R=np.diag([1.0, 1, -1])), "rotation"),
    (dict(R=np.ones(4)), "Rodrigues"),
    (dict(distortion=[1, 2, 3]), "k1, k2, p1, p2"),
    (dict(image_size=(0, 10)), "positive"),
    (dict(t=[0, 0, np.nan]), "finite"),
])
def test_bad_cameras_are_refused(kwargs, match):
    args = dict(K=np.eye(3) * [100, 100, 1] + [[0, 0, 50], [0, 0, 40], [0, 0, 0]], R=np.eye(3),
                t=[0, 0, 1], image_size=(100, 80))
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        as_camera(args.pop("K"), args.pop("R"), args.pop("t"), **args)


def test_a_matrix_may_be_its_nine_numbers_row_by_row():
    K = [[812.5, 0.25, 320.0], [0, 810.0, 240.5], [0, 0, 1]]
    nested = as_camera(K, [0.1, -0.2, 0.3], [1.0, 2.0, 3.0], image_size=(640, 480))
    flat = as_camera(np.ravel(K).tolist(), nested.R.ravel(), [1.0, 2.0, 3.0],
                     image_size=(640, 480))
    np.testing.assert_array_equal(flat.K, nested.K)
    np.testing.assert_array_equal(flat.R, nested.R)
    with pytest.raises(OptionError, match="R must be a 3 x 3 rotation matrix") as info:
        as_camera(K, np.ones(8), [1.0, 2.0, 3.0], image_size=(640, 480))
    assert info.value.option == "R"


def test_view_up_along_the_view_is_refused():
    with pytest.raises(ValueError, match="parallel"):
        camera_from_view((0, 0, 5), (0, 0, 0), (0, 0, 1), 30, (64, 48))


# ---------------------------------------------------------------------------
# project(): round trip through a render, OpenCV's conventions
# ---------------------------------------------------------------------------

WINDOW = (480, 360)


def _render(mesh, texture, camera_position, *, interpolate=False):
    """An unlit render of a textured mesh: the image (H, W, 3), its depth along the
    view (H, W; inf where nothing is drawn) and the plotter's camera."""
    plotter = pv.Plotter(window_size=WINDOW)
    plotter.disable_anti_aliasing()
    tex = pv.Texture(texture)
    tex.interpolate = interpolate
    plotter.add_mesh(mesh, texture=tex, lighting=False)
    plotter.camera_position = camera_position
    plotter.camera.view_angle = 35
    plotter.render()
    image = plotter.screenshot(return_img=True)[..., :3]
    camera = plotter.camera.copy()
    depth = -np.asarray(plotter.get_image_depth(fill_value=-np.inf))  # row 0 at the top
    plotter.close()
    return image, depth, camera


def _window(values, pixels, radius=1):
    """(N, (2r+1)^2, ...) values of the pixels within ``radius`` of each (x, y)."""
    height, width = values.shape[:2]
    cols = np.rint(pixels[:, 0]).astype(int)
    rows = np.rint(pixels[:, 1]).astype(int)
    offsets = np.arange(-radius, radius + 1)
    r = np.clip(rows[:, None, None] + offsets[None, :, None], 0, height - 1)
    c = np.clip(cols[:, None, None] + offsets[None, None, :], 0, width - 1)
    return values[r, c].reshape(len(pixels), (2 * radius + 1) ** 2, *values.shape[2:])


@pytest.fixture(scope="module")
def airplane():
    """PyVista's bundled airplane (its wings and tail hide parts of it from most views),
    planar-mapped with a checker."""
    mesh = pv.examples.load_airplane().triangulate().compute_normals(split_vertices=False)
    return mesh.texmap.planar(), checker(64, 48, squares=8)


VIEWS = [[(-500, -700, 1600), (900, 680, 130), (0, 0, 1)],
         [(2300, 2100, -1200), (900, 680, 130), (0, 0, 1)]]
# the VTK cow (PyMeshLab ships it), y up: from the front left and from behind, below
COW_VIEWS = [[(1.6, 0.9, 1.3), (0, -0.08, 0), (0, 1, 0)],
             [(-1.4, -0.7, -1.6), (0, -0.08, 0), (0, 1, 0)]]


@pytest.fixture
def cow_textured(cow):
    mesh = cow.compute_normals(split_vertices=False)
    return mesh.texmap.planar(), checker(64, 48, squares=8)


@pytest.mark.parametrize("subject, view", [("airplane", VIEWS[0]), ("airplane", VIEWS[1]),
                                           ("cow_textured", COW_VIEWS[0]),
                                           ("cow_textured", COW_VIEWS[1])],
                         ids=["airplane-above", "airplane-below", "cow-front", "cow-behind"])
def test_projected_points_read_the_colour_the_render_shows(request, subject, view):
    mesh, texture = request.getfixturevalue(subject)
    image, depth, camera = _render(mesh, texture, view)
    projected = mesh.texmap.project(camera, image_size=WINDOW, name="Photo")
    visible = projected["Visible"].astype(bool)
    assert 0.3 < visible.mean() < 0.7  # the view hides a good part of the plane
    from pvtexmap.camera import camera_from_view, project_points

    cam = camera_from_view(camera.position, camera.focal_point, camera.up, camera.view_angle,
                           WINDOW)
    where = project_points(mesh.points, cam)
    front = _window(depth, where.pixels)
    # a silhouette point: the render shows background within one pixel of it (thin
    # wing edges there cover no pixel centre near the point)
    silhouette = ~np.isfinite(front).all(axis=1)
    expected = sample_texture(texture, mesh.active_texture_coordinates, method="nearest")
    # every visible point: the render shows its colour within one pixel of where it lands
    shown = _window(image.astype(int), where.pixels)
    # (the checker's marks ramp its colours: a texel or two off differs by a few levels,
    # its two squares by 195)
    close = (np.abs(shown - expected[:, None, :]).max(axis=2) <= 12).any(axis=1)
    assert close[visible & ~silhouette].all()
    assert close[visible].mean() > 0.99
    # and sampling the render at the projected coordinates reads a pixel of that window
    sampled = sample_texture(image, projected["Photo"], method="nearest")
    assert (np.abs(shown - sampled[:, None, :]).max(axis=2) == 0).any(axis=1)[visible].all()
    # the render's own depth: visible points are the front surface there (their depth
    # within the depths the nine pixels show), and points behind a nearer surface (in
    # all nine pixels) are not visible
    tolerance = 0.005 * mesh.length
    at_surface = ((where.depth >= front.min(axis=1) - tolerance)
                  & (where.depth <= front.max(axis=1) + tolerance))
    assert at_surface[visible & ~silhouette].all()
    hidden = (front < where.depth[:, None] - tolerance).all(axis=1)
    assert hidden.sum() > 100 and not visible[hidden].any()


def test_k_r_t_and_the_pyvista_camera_give_the_same_coordinates(airplane):
    mesh, _ = airplane
    plotter = pv.Plotter(window_size=WINDOW)
    plotter.add_mesh(mesh)
    plotter.camera_position = VIEWS[0]
    plotter.render()
    camera = plotter.camera
    # OpenCV's camera from VTK's own view matrix (x right, y up, looking down -z)
    view = np.array([[camera.GetViewTransformMatrix().GetElement(i, j) for j in range(4)]
                     for i in range(4)])
    flip = np.diag([1.0, -1.0, -1.0])  # to OpenCV's y down, z forward
    width, height = WINDOW
    focal = height / 2 / np.tan(np.radians(camera.view_angle) / 2)
    K = [[focal, 0, width / 2 - 0.5], [0, focal, height / 2 - 0.5], [0, 0, 1]]
    by_matrices = mesh.texmap.project((K, flip @ view[:3, :3], flip @ view[:3, 3]),
                                      image_size=WINDOW)
    by_camera = mesh.texmap.project(camera, image_size=WINDOW)
    by_plotter = mesh.texmap.project(plotter)
    plotter.close()
    np.testing.assert_allclose(by_matrices.active_texture_coordinates,
                               by_camera.active_texture_coordinates, atol=1e-6)
    np.testing.assert_array_equal(by_camera.active_texture_coordinates,
                                  by_plotter.active_texture_coordinates)
    np.testing.assert_array_equal(by_matrices["Visible"], by_camera["Visible"])


def test_camera_files_in_opencv_conventions(tmp_path):
    K = np.array([[800.0, 0, 320], [0, 810, 240], [0, 0, 1]])
    rvec, t, dist = [0.1, -0.2, 0.05], [0.1, 0.2, 4.0], [0.1, -0.05, 0.001, 0.002, 0.01]
    (tmp_path / "cam.json").write_text(json.dumps(
        {"camera_matrix": K.tolist(), "rvec": rvec, "tvec": t, "dist_coeffs": dist,
         "width": 640, "height": 480}))
    # what cv2.FileStorage writes as YAML
    (tmp_path / "cam.yml").write_text(
        "%YAML:1.0\n---\nK: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
        f"   data: {K.ravel().tolist()}\nR: {rvec}\nt: {t}\ndistortion: {dist}\n"
        "image_size: [640, 480]\n")
    from pvtexmap.camerafile import read_camera

    one, two = read_camera(tmp_path / "cam.json"), read_camera(tmp_path / "cam.yml")
    for a, b in zip(one[:4], two[:4]):
        np.testing.assert_array_equal(a, b)
    assert one.image_size == two.image_size == (640, 480)
    mesh = pv.Sphere()
    direct = mesh.texmap.project(dict(K=K, R=rvec, t=t, distortion=dist), image_size=(640, 480))
    from_file = mesh.texmap.project(str(tmp_path / "cam.yml"))
    np.testing.assert_array_equal(direct.active_texture_coordinates,
                                  from_file.active_texture_coordinates)
    (tmp_path / "bad.json").write_text(json.dumps({"K": K.tolist(), "t": t}))
    with pytest.raises(ValueError, match="no R or rvec"):
        read_camera(tmp_path / "bad.json", image_size=(640, 480))
    with pytest.raises(ValueError, match="not 100 x 100"):
        read_camera(tmp_path / "cam.json", image_size=(100, 100))


@pytest.mark.parametrize("camera, kwargs, error, match", [
    (pv.Camera(), {}, ValueError, "needs image_size"),
    ("cam.txt", {}, ValueError, ".json, .yaml or .yml"),
    (([[1, 0, 0], [0, 1, 0], [0, 0, 1]], np.eye(3), [0, 0, 1]), {}, ValueError,
     "needs image_size"),
    (42, {}, TypeError, "camera must be"),
    ({"K": np.eye(3)}, {"image_size": (4, 4)}, ValueError, "needs K, R, t"),
])
def test_bad_cameras_for_project_say_what_to_do(camera, kwargs, error, match):
    mesh = pv.Sphere()
    before = mesh.copy()
    with pytest.raises(error, match=match):
        mesh.texmap.project(camera, **kwargs)
    assert mesh == before


def test_a_parallel_projection_is_refused():
    camera = pv.Camera()
    camera.enable_parallel_projection()
    with pytest.raises(ValueError, match="planar"):
        pv.Sphere().texmap.project(camera, image_size=(10, 10))


# ---------------------------------------------------------------------------
# camerafile.to_camera(): every form a front end takes, as one Camera
# ---------------------------------------------------------------------------

TO_K = np.array([[800.0, 0, 320], [0, 810, 240], [0, 0, 1]])
TO_RVEC, TO_T = np.array([0.1, -0.2, 0.05]), np.array([0.1, 0.2, 4.0])
TO_DIST = np.array([0.1, -0.05, 0.001, 0.002, 0.01])


def assert_same_camera(got, want):
    assert got.image_size == want.image_size
    for name in ("K", "R", "t", "distortion"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)


@pytest.mark.parametrize("form", ["tuple", "list", "dict", "dict and keyword", "json", "yaml",
                                  "path", "camera"])
def test_to_camera_reads_every_form_as_one_camera(form, tmp_path):
    from pathlib import Path

    from pvtexmap.camerafile import save_camera, to_camera

    want = as_camera(TO_K, TO_RVEC, TO_T, image_size=(640, 480), distortion=TO_DIST)
    save_camera(tmp_path / "cam.json", want)
    save_camera(tmp_path / "cam.yml", want)
    given, keywords = {
        "tuple": ((TO_K, TO_RVEC, TO_T, TO_DIST), {"image_size": (640, 480)}),
        "list": ([TO_K.tolist(), TO_RVEC.tolist(), TO_T.tolist(), TO_DIST.tolist()],
                 {"image_size": [640, 480]}),
        "dict": ({"K": TO_K, "R": TO_RVEC, "t": TO_T, "distortion": TO_DIST,
                  "image_size": (640, 480)}, {}),
        "dict and keyword": ({"K": TO_K, "R": TO_RVEC, "t": TO_T, "distortion": TO_DIST},
                             {"image_size": (640, 480)}),
        "json": (str(tmp_path / "cam.json"), {}),
        "yaml": (str(tmp_path / "cam.yml"), {"image_size": (640, 480)}),  # agreeing: fine
        "path": (Path(tmp_path / "cam.json"), {}),
        "camera": (want, {}),
    }[form]
    got = to_camera(given, **keywords)
    assert_same_camera(got, want)
    if form == "camera":
        assert got is want


def test_to_camera_without_distortion_has_none():
    from pvtexmap.camerafile import to_camera

    got = to_camera((TO_K, np.eye(3), TO_T), image_size=64)  # one int: a square image
    assert got.image_size == (64, 64)
    np.testing.assert_array_equal(got.distortion, np.zeros(5))
    np.testing.assert_array_equal(got.R, np.eye(3))
    np.testing.assert_array_equal(got.center, -TO_T)


def test_to_camera_of_a_plotter_and_of_its_camera():
    from pvtexmap.camera import render_camera
    from pvtexmap.camerafile import to_camera

    plotter = _posed_plotter((320, 240), (0.0, 0.0), False)
    want = render_camera(plotter.camera, (320, 240))
    assert_same_camera(to_camera(plotter), want)  # the window size is the plotter's
    assert_same_camera(to_camera(plotter.camera, image_size=(320, 240)), want)
    assert_same_camera(to_camera(plotter.camera, image_size=(160, 120)),
                       render_camera(plotter.camera, (160, 120)))
    plotter.close()


@pytest.mark.parametrize("camera, kwargs, error, match", [
    ({"K": TO_K, "R": TO_RVEC, "t": TO_T, "fov": 30}, {"image_size": (4, 4)}, ValueError,
     r"not \['fov'\]"),
    ({"K": TO_K, "R": TO_RVEC, "t": TO_T, "image_size": (640, 480)}, {"image_size": (64, 48)},
     ValueError, r"says image_size \(640, 480\), not \(64, 48\)"),
    ({"K": TO_K, "R": TO_RVEC, "t": TO_T}, {}, ValueError, "needs K, R, t and image_size"),
    ((TO_K, TO_RVEC, TO_T), {}, ValueError, r"\(K, R, t\) needs image_size"),
    ((TO_K, TO_RVEC), {"image_size": (4, 4)}, TypeError, "camera must be"),
    (42, {}, TypeError, "got int"),
    ((TO_K, TO_RVEC, TO_T), {"image_size": (0, 4)}, ValueError, "image_size"),
])
def test_to_camera_refusals_say_what_to_give(camera, kwargs, error, match):
    from pvtexmap.camerafile import to_camera

    with pytest.raises(error, match=match):
        to_camera(camera, **kwargs)


def test_to_camera_refuses_a_camera_for_another_image():
    from pvtexmap.camerafile import to_camera

    camera = as_camera(TO_K, TO_RVEC, TO_T, image_size=(640, 480))
    with pytest.raises(ValueError, match="640 x 480 image, not 64 x 48"):
        to_camera(camera, image_size=(64, 48))


# ---------------------------------------------------------------------------
# bake_views(): photos back onto the mesh's own layout
# ---------------------------------------------------------------------------


def test_two_opposite_renders_bake_back_into_the_texture():
    globe = pv.Sphere(theta_resolution=60, phi_resolution=60).texmap.spherical(up="z")
    # smooth colours, so the renders' filtering changes them little
    u, v = np.meshgrid((np.arange(256) + 0.5) / 256, 1 - (np.arange(128) + 0.5) / 128)
    original = np.stack([127.5 + 100 * np.cos(2 * np.pi * u), 60 + 150 * v,
                         127.5 + 100 * np.sin(2 * np.pi * u)], axis=2).round().astype(np.uint8)
    views = [_render(globe, original, [(3, 0.4, 0.5), (0, 0, 0), (0, 0, 1)], interpolate=True),
             _render(globe, original, [(-3, -0.4, -0.5), (0, 0, 0), (0, 0, 1)],
                     interpolate=True)]
    with pytest.warns(BakeWarning, match="seen by no view"):
        baked, mask = globe.texmap.bake_views([(image, camera) for image, _, camera in views],
                                              size=(256, 128))
    assert baked.shape == (128, 256, 3) and baked.dtype == np.uint8
    # every texel either render shows (its surface within one pixel, away from the
    # silhouette) is baked
    from pvtexmap.bake import rasterize_uv, texel_values
    from pvtexmap.camera import camera_from_view, project_points
    from pvtexmap.meshdata import Surface

    surface = Surface(globe)
    raster = rasterize_uv(surface.texture_coordinates(), surface.triangles, (256, 128),
                          padding=4)
    covered = (raster.mask & TEXEL_COVERED) > 0
    positions = texel_values(raster, surface.triangles, surface.points)[covered]
    seen_by_render = np.zeros(len(positions), bool)
    for _, depth, camera in views:
        cam = camera_from_view(camera.position, camera.focal_point, camera.up,
                               camera.view_angle, WINDOW)
        where = project_points(positions, cam)
        front = _window(depth, where.pixels)
        seen_by_render |= (np.isfinite(front).all(axis=1)
                           & (np.abs(front - where.depth[:, None]).min(axis=1) < 0.01))
    assert seen_by_render.mean() > 0.5
    assert not (mask[covered][seen_by_render] & TEXEL_MISSED).any()
    assert (mask[covered] & TEXEL_MISSED).any()  # the poles face neither camera squarely
    # the baked texture at the points a camera sees squarely (within 75 degrees, so the
    # bilinear lookups read no texel beyond the seen region): the original's colours,
    # within the renders' filtering (a bilinear lookup at the render, one at the bake)
    from pvtexmap.camera import visibility

    squarely = np.zeros(globe.n_points, bool)
    for _, _, camera in views:
        cam = camera_from_view(camera.position, camera.focal_point, camera.up,
                               camera.view_angle, WINDOW)
        seen = visibility(globe.points, globe.point_data["Normals"], cam)
        squarely |= seen.visible & (seen.facing > 0.25)
    assert squarely.mean() > 0.4  # points crowd at the poles, which neither camera sees
    uv = globe.active_texture_coordinates[squarely]
    for blend in ("angle", "best"):
        with pytest.warns(BakeWarning):
            image, _ = globe.texmap.bake_views([(im, camera) for im, _, camera in views],
                                               size=(256, 128), blend=blend)
        error = np.abs(sample_texture(image, uv) - sample_texture(original, uv))
        assert error.max() <= 3, blend


def test_bake_views_refuses_what_it_cannot_use():
    globe = pv.Sphere().texmap.spherical()
    camera = pv.Camera()
    with pytest.raises(ValueError, match="at least one"):
        globe.texmap.bake_views([])
    with pytest.raises(TypeError, match="pairs"):
        globe.texmap.bake_views("photo.png")
    with pytest.raises(ValueError, match="blend"):
        globe.texmap.bake_views([(np.zeros((4, 4, 3), np.uint8), camera)], blend="mean")
    with pytest.raises(ValueError, match="same channels"):
        globe.texmap.bake_views([(np.zeros((4, 4, 3), np.uint8), camera),
                                 (np.zeros((4, 4, 4), np.uint8), camera)], size=8)


# ---------------------------------------------------------------------------
# Front ends: the filters and the commands
# ---------------------------------------------------------------------------

K = [[400.0, 0, 159.5], [0, 400, 119.5], [0, 0, 1]]
RVEC, TVEC = [0.0, 0.0, 0.0], [0.0, 0.0, 4.0]  # 4 in front of the camera, looking along +z


def _camera_filter(mesh):
    """A TextureMapToCamera on ``mesh`` with a vtkCamera 4 in front of it; both."""
    from vtkmodules.vtkRenderingCore import vtkCamera

    from pvtexmap.filters import TextureMapToCamera

    camera = vtkCamera()
    camera.SetPosition(0, 0, 4)
    alg = TextureMapToCamera()
    alg.SetInputData(mesh)
    alg.SetCamera(camera)
    alg.SetImageSize(320, 240)
    return alg, camera


def test_texture_map_to_camera_and_bake_views_filters_match_the_accessor(unchanged):
    from pvtexmap.filters import BakeViews

    sphere = pv.Sphere().texmap.spherical()
    alg, camera = _camera_filter(sphere)
    alg.OcclusionOff()
    with unchanged(sphere):
        alg.Update()
    ours = sphere.texmap.project(camera, image_size=(320, 240), occlusion=False)
    out = pv.wrap(alg.GetOutput())
    np.testing.assert_array_equal(out.active_texture_coordinates,
                                  ours.active_texture_coordinates)
    np.testing.assert_array_equal(out["Visible"], ours["Visible"])
    photo = checker(320, 240)
    bake = BakeViews()
    bake.SetInputData(sphere)
    bake.SetViews([(photo, (K, RVEC, TVEC))])
    bake.SetSize(64)
    bake.Update()
    with pytest.warns(BakeWarning):
        want, mask = sphere.texmap.bake_views([(photo, (K, RVEC, TVEC))], size=64)
    from pvtexmap.imagedata import read_image

    np.testing.assert_array_equal(read_image(bake.GetOutput()), want)


def test_texture_map_to_camera_maps_again_when_its_vtk_camera_moves():
    import gc
    import weakref

    from vtkmodules.vtkRenderingCore import vtkCamera

    sphere = pv.Sphere()
    alg, camera = _camera_filter(sphere)
    other = vtkCamera()
    alg.Update()
    before = pv.wrap(alg.GetOutput()).active_texture_coordinates.copy()
    camera.SetPosition(0.5, 0, 4)
    alg.Update()
    moved = pv.wrap(alg.GetOutput()).active_texture_coordinates
    want = sphere.texmap.project(camera, image_size=(320, 240)).active_texture_coordinates
    np.testing.assert_array_equal(moved, want)
    assert np.abs(moved - before).max() > 0.01
    # a camera it no longer holds is not watched, and its other observers are left alone
    mine = []
    camera.AddObserver("ModifiedEvent", lambda *_: mine.append(1))
    alg.SetCamera(other)
    mtime = alg.GetMTime()
    camera.SetPosition(1, 0, 4)
    assert alg.GetMTime() == mtime and mine == [1]
    other.SetPosition(0, 0, 5)
    assert alg.GetMTime() > mtime
    # a camera equal to the one held (pyvista compares cameras by their settings) is
    # another camera: the filter takes it and watches it
    twin = pv.Camera()
    twin.DeepCopy(other)
    alg.SetCamera(twin)
    assert alg.GetCamera() is twin
    mtime = alg.GetMTime()
    twin.SetPosition(0, 0, 7)
    assert alg.GetMTime() > mtime
    # no camera keeps the filter alive, and a filter that is gone stops watching
    held = weakref.ref(alg)
    del alg
    gc.collect()
    assert held() is None
    assert not twin.HasObserver("ModifiedEvent")
    fresh = _camera_filter(sphere)[0]
    fresh.SetCamera(pv.Plotter().camera)  # a renderer's active camera
    assert isinstance(fresh.GetCamera(), pv.Camera)


def test_cli_project_and_bake_views(tmp_path, capsys):
    from pvtexmap import cli
    from pvtexmap.imagedata import read_image, write_image

    sphere = pv.Sphere().texmap.spherical()
    sphere.save(tmp_path / "sphere.vtp")
    write_image(checker(320, 240), tmp_path / "photo.png")
    (tmp_path / "cam.json").write_text(json.dumps({"K": K, "rvec": RVEC, "t": TVEC}))
    cli.main(["project", str(tmp_path / "sphere.vtp"), str(tmp_path / "photo.png"),
              str(tmp_path / "out.vtp"), "--camera", str(tmp_path / "cam.json"), "--quiet"])
    want = sphere.texmap.project((K, RVEC, TVEC), image_size=(320, 240))
    out = pv.read(tmp_path / "out.vtp")
    np.testing.assert_array_equal(out.active_texture_coordinates,
                                  want.active_texture_coordinates)
    np.testing.assert_array_equal(out["Visible"], want["Visible"])
    # the same camera on the command line; a textured output carries the photo
    flat = [str(v) for row in K for v in row]
    cli.main(["project", str(tmp_path / "sphere.vtp"), str(tmp_path / "photo.png"),
              str(tmp_path / "out.glb"), "--K", *flat, "--R", *map(str, RVEC), "--t",
              *map(str, TVEC), "--quiet"])
    import pvtexmap

    back, (material, unseen) = pvtexmap.read(tmp_path / "out.glb")
    np.testing.assert_array_equal(material.texture, checker(320, 240))
    assert (unseen.alpha_mode, unseen.base_color[3]) == ("mask", 0.0)  # the far side
    # the camera files name the views of a bake
    cli.main(["bake", "views", str(tmp_path / "sphere.vtp"), str(tmp_path / "baked.png"),
              "--image", str(tmp_path / "photo.png"), "--camera", str(tmp_path / "cam.json"),
              "--size", "64", "--quiet"])
    assert "seen by no view" in capsys.readouterr().err
    with pytest.warns(BakeWarning):
        expected, _ = sphere.texmap.bake_views([(checker(320, 240), (K, RVEC, TVEC))], size=64)
    np.testing.assert_array_equal(read_image(tmp_path / "baked.png"), expected)


# a floor z = 0 over [-1, 1]^2 under a roof z = 1 over x in [0, 1.2], seen from (0, 0, 10)
# looking down: the roof hides the floor where 0.9 x is in [0, 1.2], the half x > 0
_DOWN = {"K": [[200.0, 0, 31.5], [0, 200, 31.5], [0, 0, 1]], "R": np.diag([1.0, -1, -1]),
         "t": [0.0, 0, 10]}


def _floor_and_roof():
    floor = pv.Plane(i_size=2, j_size=2, i_resolution=20, j_resolution=20)
    roof = pv.Plane(center=(0.6, 0, 1), i_size=1.2, j_size=2.4, i_resolution=6, j_resolution=6)
    return floor.append_polydata(roof).triangulate()


def _alpha(material, texture_alpha=1.0):
    """The alpha a renderer draws a material with (its alpha mode applied)."""
    _, opacity = material.appearance()
    return opacity * texture_alpha


@pytest.mark.parametrize("suffix", [".glb", ".obj", ".usdz"])
def test_project_writes_what_the_camera_never_saw_transparent(tmp_path, suffix):
    """`pvtexmap project MESH PHOTO out.glb`: the floor under the roof, which the camera
    never saw, reads back transparent (alpha 0, masked); what it saw shows the photo."""
    import pvtexmap
    from pvtexmap import cli, ops
    from pvtexmap.imagedata import write_image
    from pvtexmap.texturedtypes import MaterialWarning

    if suffix == ".usdz":
        pytest.importorskip("pxr")
    scene = _floor_and_roof()
    scene.save(tmp_path / "scene.vtp")
    photo = checker(64, 64, squares=4)
    write_image(photo, tmp_path / "photo.png")
    (tmp_path / "cam.json").write_text(json.dumps({k: np.asarray(v).tolist()
                                                   for k, v in _DOWN.items()}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MaterialWarning)  # an MTL has no mask: d 0 blends
        cli.main(["project", str(tmp_path / "scene.vtp"), str(tmp_path / "photo.png"),
                  str(tmp_path / f"out{suffix}"), "--camera", str(tmp_path / "cam.json"),
                  "--quiet"])
    back, materials = pvtexmap.read(tmp_path / f"out{suffix}")
    assert [m.name for m in materials] == ["photo", "unseen"]
    np.testing.assert_array_equal(materials[0].texture[..., :3], photo)
    assert _alpha(materials[0]) == 1.0 and _alpha(materials[1]) == 0.0
    ids = np.asarray(back.cell_data["Material Ids"])
    corners = back.points[back.regular_faces]
    floor = np.abs(corners[:, :, 2]).max(axis=1) < 1e-6
    hidden = floor & (corners[:, :, 0].min(axis=1) > 0.05)  # every corner under the roof
    seen = floor & (corners[:, :, 0].max(axis=1) < -0.05) | ~floor  # open floor, the roof
    assert hidden.sum() == 2 * 9 * 20 and seen.sum() == 2 * (9 * 20 + 36)
    assert (ids[hidden] == 1).all() and (ids[seen] == 0).all()
    mapped = ops.project(scene, camera=(_DOWN["K"], _DOWN["R"], _DOWN["t"]),
                         image_size=(64, 64))
    if suffix == ".glb":  # the Python path writes the same file
        (tmp_path / "py").mkdir()
        pvtexmap.save(ops.photo_textured(mapped, photo), tmp_path / "py" / "out.glb")
        assert (tmp_path / "py" / "out.glb").read_bytes() == (tmp_path / "out.glb").read_bytes()
    # no point the camera never saw is a corner of a triangle that shows the photo
    mapped = pv.wrap(mapped)
    shown = np.asarray(pv.wrap(ops.photo_textured(mapped, photo)[0]).cell_data[
        "Material Ids"]) == 0
    corners = mapped.regular_faces[shown]
    assert mapped["Visible"][corners].all()
    assert not mapped["Visible"][mapped.regular_faces[~shown]].all(axis=1).any()


def test_what_the_camera_never_saw_is_not_drawn(tmp_path):
    """The projected file read back and rendered: of a floor whose right half lies outside
    the photo, the left half alone is drawn (not the whole 2 x 2)."""
    import pvtexmap
    from pvtexmap import ops
    from pvtexmap.imagedata import read_image
    from pvtexmap.plotting import render

    floor = pv.Plane(i_size=2, j_size=2, i_resolution=20, j_resolution=20)
    # the image's right edge at x = 0: u = (20 x + 31.5 + 0.5) / 32
    camera = ([[200.0, 0, 31.5], [0, 200, 31.5], [0, 0, 1]], _DOWN["R"], _DOWN["t"])
    mapped = ops.project(floor, camera=camera, image_size=(32, 64))
    white = np.full((64, 32, 3), 255, np.uint8)
    pvtexmap.save(ops.photo_textured(mapped, white), tmp_path / "p.glb")
    mesh, materials = pvtexmap.read(tmp_path / "p.glb")
    render(mesh, tmp_path / "shot.png", materials=materials, view="xy", background="black",
           window_size=(200, 200))
    drawn = read_image(tmp_path / "shot.png")[..., :3].min(axis=2) > 100  # lit white
    width, height = (np.ptp(np.flatnonzero(drawn.any(axis=a))) + 1 for a in (0, 1))
    assert drawn.sum() == width * height  # one rectangle
    # the points at x = 0 land on the image's edge, outside it: the triangles that touch
    # them are not drawn either, so the drawn part is 0.9 wide
    assert width / height == pytest.approx(0.9 / 2, abs=0.01)


def test_a_jpeg_photo_is_written_as_its_own_bytes(tmp_path):
    """A camera's JPEG in the projected file is that JPEG, not a PNG several times larger."""
    from PIL import Image

    from pvtexmap import cli

    (tmp_path / "cam.json").write_text(json.dumps({k: np.asarray(v).tolist()
                                                   for k, v in _DOWN.items()}))
    rng = np.random.default_rng(3)
    Image.fromarray(rng.integers(0, 256, (64, 64, 3), np.uint8)).save(tmp_path / "photo.jpg")
    _floor_and_roof().save(tmp_path / "scene.vtp")
    cli.main(["project", str(tmp_path / "scene.vtp"), str(tmp_path / "photo.jpg"),
              str(tmp_path / "out.glb"), "--camera", str(tmp_path / "cam.json"), "--quiet"])
    document, blob = gltf_json_and_bin(tmp_path / "out.glb")
    (image,) = document["images"]
    view = document["bufferViews"][image["bufferView"]]
    assert image["mimeType"] == "image/jpeg"
    stored = blob[view.get("byteOffset", 0):view.get("byteOffset", 0) + view["byteLength"]]
    assert stored == (tmp_path / "photo.jpg").read_bytes()


def test_projected_glb_passes_the_khronos_validator(tmp_path, gltf_validator):
    import pvtexmap
    from pvtexmap import ops

    mapped = ops.project(_floor_and_roof(), camera=(_DOWN["K"], _DOWN["R"], _DOWN["t"]),
                         image_size=(64, 64))
    path = pvtexmap.save(ops.photo_textured(mapped, checker(64, 64)), tmp_path / "p.glb")[0]
    assert_valid(gltf_validator, path)
    document, _ = gltf_json_and_bin(path)
    assert document["materials"][1]["alphaMode"] == "MASK"
    assert document["materials"][1]["pbrMetallicRoughness"]["baseColorFactor"][3] == 0


def test_photo_textured_says_what_it_needs():
    from pvtexmap import ops

    with pytest.raises(ValueError, match=r"no 'Visible' .*texmap.project\(camera\) first"):
        ops.photo_textured(pv.Sphere(), checker(8, 8))
    seen = pv.Sphere().texmap.project((K, RVEC, TVEC), image_size=(320, 240))
    with pytest.raises((ValueError, TypeError), match="photo"):
        ops.photo_textured(seen, "no-such-photo.png")


@pytest.mark.parametrize("args, match", [
    (["--K", "1", "2"], "--camera FILE"),
    (["--K", *["1"] * 8, "--R", "0", "0", "0", "--t", "0", "0", "4"],
     "--K must be a finite 3 x 3 camera matrix (or its 9 numbers, row by row), got shape (8,)"),
    (["--K", *"4 0 1.5 0 4 1.5 0 0 1".split(), "--R", "0", "0", "0", "--t", "0", "0"],
     "--t must be a 3-vector"),
    (["--K", *"4 0 1.5 0 4 1.5 0 0 1".split(), "--R", "0", "0", "0", "--t", "0", "0", "4",
      "--distortion", "0.1"], "--distortion must be OpenCV's (k1, k2, p1, p2"),
    (["--camera", "cam.json", "--t", "0", "0", "1"], "not both"),
])
def test_cli_project_says_what_camera_it_needs(tmp_path, capsys, args, match):
    from pvtexmap import cli
    from pvtexmap.imagedata import write_image

    pv.Sphere().save(tmp_path / "s.vtp")
    write_image(checker(32, 32), tmp_path / "p.png")
    with pytest.raises(SystemExit) as exit_code:
        cli.main(["project", str(tmp_path / "s.vtp"), str(tmp_path / "p.png"),
                  str(tmp_path / "o.vtp"), *args])
    assert exit_code.value.code == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "o.vtp").exists()


# ---------------------------------------------------------------------------
# save_camera(): the camera of a render as a file read_camera reads back exactly
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".json", ".yaml", ".yml"])
def test_a_saved_camera_reads_back_exactly(tmp_path, suffix):
    from pvtexmap import save_camera
    from pvtexmap.camerafile import read_camera

    # numbers whose shortest forms YAML 1.1 would read as strings (1e-05) or round
    camera = as_camera([[812.3456789012345, 0.1, 320.25], [0, 810.00001, 240.5], [0, 0, 1]],
                       [0.1, -0.2, 0.3], [1e-5, -2.5e-7, 4.0], image_size=(640, 480),
                       distortion=[1e-5, -0.05, 1e-20, 0.002, 1 / 3])
    path = tmp_path / f"camera{suffix}"
    assert save_camera(path, camera) is camera
    back = read_camera(path)
    for name in ("K", "R", "t", "distortion"):
        np.testing.assert_array_equal(getattr(back, name), getattr(camera, name), err_msg=name)
    assert back.image_size == (640, 480)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left


def test_opencv_reads_a_saved_yaml_camera(tmp_path):
    cv2 = pytest.importorskip("cv2")
    from pvtexmap import save_camera

    camera = as_camera([[800.0, 0, 320], [0, 810, 240], [0, 0, 1]], [0.1, -0.2, 0.05],
                       [0.1, 0.2, 4.0], image_size=(640, 480),
                       distortion=[0.1, -0.05, 0.001, 0.002, 0.01])
    save_camera(tmp_path / "camera.yaml", camera)
    storage = cv2.FileStorage(str(tmp_path / "camera.yaml"), cv2.FILE_STORAGE_READ)
    np.testing.assert_array_equal(storage.getNode("K").mat(), camera.K)
    np.testing.assert_array_equal(storage.getNode("R").mat(), camera.R)
    np.testing.assert_array_equal(storage.getNode("t").mat().ravel(), camera.t)
    np.testing.assert_array_equal(storage.getNode("distortion").mat().ravel(),
                                  camera.distortion)
    size = storage.getNode("image_size")
    assert (size.at(0).real(), size.at(1).real()) == (640, 480)
    storage.release()


@pytest.mark.parametrize("window_center, horizontal", [((0, 0), False), ((0.2, -0.1), True)])
def test_a_saved_plotter_camera_projects_where_vtk_draws(tmp_path, window_center, horizontal):
    from pvtexmap import save_camera
    from pvtexmap.camerafile import read_camera

    plotter = _posed_plotter((320, 200), window_center, horizontal)
    camera = plotter.camera
    points = np.random.default_rng(3).random((20, 3)) - 0.5
    expected = vtk_display(plotter, points)
    save_camera(tmp_path / "plotter.json", plotter)
    save_camera(tmp_path / "camera.yaml", camera, image_size=(320, 200))
    with pytest.raises(ValueError, match="needs image_size"):
        save_camera(tmp_path / "bare.json", camera)
    plotter.close()
    for name in ("plotter.json", "camera.yaml"):
        saved = read_camera(tmp_path / name)
        assert saved.image_size == (320, 200)
        pixels = project_points(points, saved).pixels
        assert np.allclose(pixels[:, 0] + 0.5, expected[:, 0], atol=1e-6), name
        assert np.allclose(200 - (pixels[:, 1] + 0.5), expected[:, 1], atol=1e-6), name
    assert not (tmp_path / "bare.json").exists()


def _parallel_camera():
    camera = pv.Camera()
    camera.enable_parallel_projection()
    return camera


@pytest.mark.parametrize("camera, path, size, error, match", [
    (lambda: camera_from_view((0, 0, 5), (0, 0, 0), (0, 1, 0), 30, (64, 48)), "camera.txt",
     None, ValueError, ".json, .yaml or .yml"),
    (lambda: camera_from_view((0, 0, 5), (0, 0, 0), (0, 1, 0), 30, (64, 48)), "camera.json",
     (64, 64), ValueError, "not 64 x 64"),
    (_parallel_camera, "camera.json", (64, 48), ValueError, "parallel projection"),
    (lambda: 42, "camera.json", None, TypeError, "camera must be a pyvista.Plotter"),
], ids=["suffix", "size", "parallel", "type"])
def test_save_camera_refuses_what_it_cannot_write(tmp_path, camera, path, size, error, match):
    from pvtexmap import save_camera

    with pytest.raises(error, match=match):
        save_camera(tmp_path / path, camera(), image_size=size)
    assert list(tmp_path.iterdir()) == []
