"""Plotting helpers: image regressions (pytest-pyvista), arguments, GPU normal mapping.

Image regressions use fixed window sizes and procedural inputs; the cached
images live in tests/image_cache (regenerate with
``python -m pytest tests/test_plotting.py --reset_image_cache`` after a wanted
change, and look at them before committing).
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import split_seams
from pvtexmap.plotting import (
    add_1d_textured_mesh,
    add_3d_textured_mesh,
    add_normal_mapped_mesh,
    animate,
    bumps_normal_map,
    checker,
    plot_frames,
    plot_normal_map,
    plot_normals,
    plot_texture,
    plot_uv,
    render,
    seam_edges,
)

# ---------------------------------------------------------------------------
# Procedural inputs
# ---------------------------------------------------------------------------


def mirrored_plane(n=16):
    """A plane in z = 0, x and y in [-1, 1], whose left half has u mirrored.

    u = |x|, v = (y + 1) / 2; points on x = 0 are split between the halves.
    The frame is analytic: T = (w, 0, 0), B = (0, 1, 0), N = (0, 0, 1) with
    handedness w = -1 on the left half, +1 on the right.
    """
    plane = pv.Plane(i_size=2, j_size=2, i_resolution=n, j_resolution=n).triangulate()
    tri = plane.regular_faces
    pts = plane.points.astype(np.float64)
    side = np.where(pts[tri].mean(axis=1)[:, 0] < 0, -1.0, 1.0)
    corner = np.stack(
        [np.abs(pts[tri, 0]), (pts[tri, 1] + 1) / 2, np.repeat(side[:, None], 3, axis=1)],
        axis=-1,
    )
    split = split_seams(tri, corner)
    points = np.concatenate([pts, pts[split.source]])
    mesh = pv.PolyData.from_regular_faces(points, split.triangles)
    u, v, w = split.values.T
    pd = mesh.point_data
    pd.set_array(np.column_stack([u, v]).astype(np.float32), "Texture Coordinates")
    pd.active_texture_coordinates_name = "Texture Coordinates"
    pd.set_array(np.tile(np.float32([0, 0, 1]), (mesh.n_points, 1)), "Normals")
    pd.active_normals_name = "Normals"
    tangents = np.column_stack([w, np.zeros_like(w), np.zeros_like(w)]).astype(np.float32)
    pd.set_array(tangents, "Tangents")
    mesh.GetPointData().SetActiveTangents("Tangents")
    pd.set_array(np.tile(np.float32([0, 1, 0]), (mesh.n_points, 1)), "Bitangents")
    pd.set_array(w.astype(np.float32), "Tangent Handedness")
    return mesh


def plain_plane(n=16):
    """The same plane with one unmirrored chart: u = (x + 1) / 2."""
    mesh = mirrored_plane(n)
    pd = mesh.point_data
    x = mesh.points[:, 0]
    uv = np.column_stack([(x + 1) / 2, (mesh.points[:, 1] + 1) / 2]).astype(np.float32)
    pd.set_array(uv, "Texture Coordinates")
    pd.active_texture_coordinates_name = "Texture Coordinates"
    pd.set_array(np.tile(np.float32([1, 0, 0]), (mesh.n_points, 1)), "Tangents")
    mesh.GetPointData().SetActiveTangents("Tangents")
    pd.set_array(np.ones(mesh.n_points, np.float32), "Tangent Handedness")
    return mesh


def encode(normal):
    """A 4 x 4 uint8 normal map holding one tangent-space normal."""
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    return np.tile(np.rint((n * 0.5 + 0.5) * 255).astype(np.uint8), (4, 4, 1))


def bumps(size=128, k=2, amplitude=0.35):
    """A smooth tangent-space normal map of the height sin(2 pi k u) sin(2 pi k v)."""
    t = (np.arange(size) + 0.5) / size
    u = t[None, :]
    v = t[::-1, None]  # row 0 at the top: v = 1
    w = 2 * np.pi * k  # height (amplitude / w) sin(w u) sin(w v)
    dhdu = amplitude * np.cos(w * u) * np.sin(w * v)
    dhdv = amplitude * np.sin(w * u) * np.cos(w * v)
    n = np.stack(np.broadcast_arrays(-dhdu, -dhdv, np.ones_like(u * v)), axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return np.rint((n * 0.5 + 0.5) * 255).astype(np.uint8)


def spherical_mesh():
    sphere = pv.Sphere(theta_resolution=24, phi_resolution=12, direction=(0, 1, 0))
    return sphere.texmap.spherical()


def one_light_plotter(direction, window_size=(200, 200)):
    """A plotter lit by one white directional light shining along ``direction``."""
    pl = pv.Plotter(lighting="none", window_size=list(window_size))
    light = pv.Light(position=-np.asarray(direction, float), focal_point=(0, 0, 0),
                     light_type="scene light")
    light.positional = False
    pl.add_light(light)
    return pl


def render_top(pl):
    pl.view_xy()
    pl.enable_parallel_projection()
    pl.reset_camera()
    image = pl.screenshot(return_img=True)
    pl.close()
    return image[..., :3].astype(np.float64).mean(axis=-1)


def halves(gray):
    """Mean brightness of the left and right halves of the plane in a top view."""
    h, w = gray.shape
    rows = slice(int(0.35 * h), int(0.65 * h))
    left, right = slice(int(0.25 * w), int(0.45 * w)), slice(int(0.55 * w), int(0.75 * w))
    return gray[rows, left].mean(), gray[rows, right].mean()


def gpu_halves(mesh, normal_map, light_direction, **options):
    pl = one_light_plotter(light_direction)
    add_normal_mapped_mesh(pl, mesh, normal_map, specular=0.0, **options)
    return halves(render_top(pl))


def cpu_mapped(mesh, normal_map):
    """The mesh with its normals perturbed on the CPU (``apply_normal_map``)."""
    return mesh.texmap.apply_normal_map(normal_map)


def texmap_mirrored_plane(n=16):
    """The mirrored plane, but with frames from ``mesh.texmap.tangents()``."""
    plane = pv.Plane(i_size=2, j_size=2, i_resolution=n, j_resolution=n).triangulate()
    plane = plane.texmap.planar()
    uv = plane.active_texture_coordinates.copy()
    uv[:, 0] = np.abs(2 * uv[:, 0] - 1)
    plane.active_texture_coordinates = uv
    return plane.texmap.tangents()


TILT = 0.6  # radians of the map's tilt
LIGHT_POS_X = (-np.sin(0.9), 0.0, -np.cos(0.9))  # shining down and towards -x: lights +x slopes
LIGHT_POS_Y = (0.0, -np.sin(0.9), -np.cos(0.9))


# ---------------------------------------------------------------------------
# seam_edges
# ---------------------------------------------------------------------------


def test_seam_edges_cube_cross_has_seven_cuts_seen_from_both_sides():
    edges = seam_edges(pv.Cube().triangulate().texmap.cube())
    assert edges.shape == (14, 2)
    assert edges.dtype == np.int64
    assert (edges[:, 0] < edges[:, 1]).all()


def test_seam_edges_plane_has_none_and_mirror_line_is_not_a_uv_seam():
    plane = pv.Plane(i_resolution=4, j_resolution=4).triangulate().texmap.planar()
    assert seam_edges(plane).shape == (0, 2)
    # The mirrored plane's u is continuous across x = 0 (both sides have u = 0).
    assert seam_edges(mirrored_plane(4)).shape == (0, 2)


def test_seam_edges_sphere_wrap_and_poles():
    mapped = spherical_mesh()
    edges = seam_edges(mapped)
    uv = mapped.active_texture_coordinates
    pole = np.isclose(np.abs(mapped.points[:, 1]), 0.5, atol=1e-6)
    body = edges[~pole[edges].any(axis=1)]
    # Away from the poles the cut runs along one meridian: 9 edges between the
    # 10 rings, seen at u = 1/24 and at its u + 1 copy on the wrapping triangles.
    assert len(body) == 2 * 9
    u = uv[body][:, :, 0]
    assert np.allclose(u[:, 0], u[:, 1])
    assert np.unique(np.round(u, 5)).tolist() == pytest.approx([1 / 24, 1 + 1 / 24], abs=1e-5)
    # At each pole every triangle has its own pole copy: 24 triangles x 2 sides.
    assert len(edges) - len(body) == 2 * 2 * 24


def test_seam_edges_needs_texture_coordinates():
    with pytest.raises(ValueError, match="no texture coordinates"):
        seam_edges(pv.Sphere())


# ---------------------------------------------------------------------------
# Image regressions
# ---------------------------------------------------------------------------


def test_plot_uv_sphere_checker(verify_image_cache):
    plot_uv(spherical_mesh(), texture=checker(256, 128, squares=8), window_size=(400, 300))


def test_plot_uv_cube_seams(verify_image_cache):
    plot_uv(pv.Cube().triangulate().texmap.cube(), window_size=(400, 300))


def test_plot_frames_mirrored_chart(verify_image_cache):
    pl = plot_frames(mirrored_plane(6), n_frames=60, scale=0.25, texture=checker(128, 128),
                     window_size=(400, 400), show=False)
    pl.view_xy()
    pl.show()


def test_plot_normals_side_by_side(verify_image_cache):
    smooth = pv.Sphere(theta_resolution=16, phi_resolution=12).compute_normals()
    faceted = smooth.compute_normals(split_vertices=True, feature_angle=1.0)
    plot_normals(smooth, faceted, window_size=(500, 250))


def test_gpu_normal_map_mirrored_chart(verify_image_cache):
    pl = one_light_plotter(LIGHT_POS_Y, window_size=(300, 300))
    add_normal_mapped_mesh(pl, mirrored_plane(), bumps(), specular=0.0)
    pl.view_xy()
    pl.enable_parallel_projection()
    pl.reset_camera()
    pl.show()


def test_plot_normal_map_gpu_only(verify_image_cache):
    plot_normal_map(mirrored_plane(), bumps(), compare=False, window_size=(300, 300))


def test_plot_normal_map_cpu_vs_gpu(verify_image_cache):
    sphere = pv.Sphere(theta_resolution=48, phi_resolution=24, direction=(0, 1, 0))
    mesh = sphere.texmap.spherical().texmap.tangents()
    plot_normal_map(mesh, bumps_normal_map(256, 128, bumps=4), window_size=(500, 250))


# ---------------------------------------------------------------------------
# Arguments
# ---------------------------------------------------------------------------


def test_show_false_returns_the_unshown_plotter_and_plotter_is_drawn_into():
    mapped = spherical_mesh()
    pl = plot_uv(mapped, show=False)
    assert isinstance(pl, pv.Plotter)
    assert pl.renderer.camera.parallel_projection
    assert len(pl.renderer.actors) == 4  # faces, edges, unit square, seams
    pl.close()
    given = pv.Plotter(shape=(1, 2))
    given.subplot(0, 1)
    assert plot_uv(mapped, seams=False, plotter=given) is given
    assert len(given.renderers[1].actors) == 3
    assert len(given.renderers[0].actors) == 0
    given.close()


def test_plot_uv_options():
    mapped = spherical_mesh()
    pl = plot_uv(mapped, seams=False, show_edges=False, show=False)
    assert len(pl.renderer.actors) == 2
    pl.close()
    pl = plot_uv(mapped, texture=checker(64, 32), show=False)  # aspect 2 from the image
    bounds = pl.bounds
    assert bounds.x_max - bounds.x_min == pytest.approx(2 * (bounds.y_max - bounds.y_min),
                                                        rel=0.08)
    pl.close()
    with pytest.raises(ValueError, match="aspect"):
        plot_uv(mapped, aspect=0, show=False)
    with pytest.raises(TypeError, match="pyvista.Plotter"):
        plot_uv(mapped, plotter="window")
    with pytest.raises(TypeError, match="extract_surface"):
        plot_uv(pv.ImageData(dimensions=(3, 3, 3)))
    with pytest.raises(ValueError, match="no texture coordinates"):
        plot_uv(pv.Sphere())


def test_plot_frames_options():
    mesh = mirrored_plane(4)
    pl = plot_frames(mesh, point_ids=[0, 3, 5], show=False)
    # surface + T, B, N glyphs, one arrow per point each
    assert len(pl.renderer.actors) == 4
    arrows = [a.mapper.dataset for a in pl.renderer.actors.values()][1:]
    assert len({m.n_cells for m in arrows}) == 1
    pl.close()
    pl = plot_frames(mesh, n_frames=2, show_mesh=False, show=False)
    assert len(pl.renderer.actors) == 3
    pl.close()
    with pytest.raises(ValueError, match="n_frames"):
        plot_frames(mesh, n_frames=0)
    with pytest.raises(ValueError, match="point_ids"):
        plot_frames(mesh, point_ids=[mesh.n_points])
    with pytest.raises(ValueError, match="scale"):
        plot_frames(mesh, scale=-1.0)
    with pytest.raises(ValueError, match="tangents"):
        plot_frames(spherical_mesh())


def test_plot_frames_bitangent_from_handedness():
    """Without "Bitangents" the green arrows are w * cross(N, T)."""
    mesh = mirrored_plane(4)
    del mesh.point_data["Bitangents"]
    ids = [int(np.argmin(mesh.points[:, 0])), int(np.argmax(mesh.points[:, 0]))]
    pl = plot_frames(mesh, point_ids=ids, scale=1.0, show_mesh=False, show=False)
    green = list(pl.renderer.actors.values())[1].mapper.dataset
    # both arrows point along +y: the mirrored frame's B = -cross(N, -x) = +y
    assert green.points[:, 1].max() > mesh.points[ids, 1].max() + 0.9
    assert green.points[:, 1].min() > mesh.points[ids, 1].min() - 0.2
    pl.close()


def test_plot_normals_options():
    smooth = pv.Sphere().compute_normals()
    pl = plot_normals(smooth, smooth, style="rgb", labels=("a", "b"), show=False)
    assert pl.shape == (1, 2)
    pl.close()
    with pytest.raises(ValueError, match="style"):
        plot_normals(smooth, smooth, style="wire")
    with pytest.raises(ValueError, match="labels"):
        plot_normals(smooth, smooth, labels=("one",))
    with pytest.raises(ValueError, match="Geometric Normals"):
        plot_normals(smooth)
    with pytest.raises(ValueError, match="2 subplots"):
        plot_normals(smooth, smooth, plotter=pv.Plotter())
    with pytest.raises(ValueError, match="no point normals"):
        plot_normals(pv.PolyData([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]], faces=[3, 0, 1, 2]), smooth)


def test_plot_normals_one_mesh_uses_geometric_normals():
    mesh = pv.Sphere().compute_normals()
    bent = mesh.point_data["Normals"] * np.float32(-1)
    mesh.point_data.set_array(mesh.point_data["Normals"].copy(), "Geometric Normals")
    mesh.point_data.set_array(bent, "Normals")
    mesh.point_data.active_normals_name = "Normals"
    pl = plot_normals(mesh, style="rgb", show=False)
    left, right = (list(r.actors.values())[0].mapper.dataset for r in pl.renderers)
    assert np.allclose(left.point_data.active_normals, mesh.point_data["Geometric Normals"])
    assert np.allclose(right.point_data.active_normals, bent)
    pl.close()


def test_add_normal_mapped_mesh_arguments():
    mesh = plain_plane(2)
    flat = encode((0, 0, 1))
    pl = pv.Plotter()
    actor = add_normal_mapped_mesh(pl, mesh, flat, strength=0.5)
    assert actor.prop.GetTexture("normalTex") is not None
    assert actor.prop.GetNormalScale() == 0.5
    assert actor.mapper.GetInput().GetPointData().GetArray("Tangent Handedness") is not None
    with pytest.raises(TypeError, match="pyvista.Plotter"):
        add_normal_mapped_mesh(None, mesh, flat)
    with pytest.raises(ValueError, match="convention"):
        add_normal_mapped_mesh(pl, mesh, flat, convention="vulkan")
    with pytest.raises(ValueError, match="strength"):
        add_normal_mapped_mesh(pl, mesh, flat, strength=-1)
    computed = add_normal_mapped_mesh(pl, spherical_mesh(), flat)  # no tangents: computed
    assert computed.mapper.GetInput().GetPointData().GetTangents() is not None
    with pytest.raises(ValueError, match="texture coordinates"):
        add_normal_mapped_mesh(pl, pv.Sphere(), flat)
    with pytest.raises(TypeError):
        add_normal_mapped_mesh(pl, mesh, 42)
    pl.close()
    # The input is not modified (no handedness added, tangents untouched).
    bare = plain_plane(2)
    del bare.point_data["Tangent Handedness"]
    pl = pv.Plotter()
    add_normal_mapped_mesh(pl, bare, flat)
    assert "Tangent Handedness" not in bare.point_data
    pl.close()


# ---------------------------------------------------------------------------
# GPU normal mapping responds to the map, on plain and mirrored charts
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("make", [plain_plane, mirrored_plane, texmap_mirrored_plane],
                         ids=["plain", "mirrored", "mirrored-texmap-tangents"])
def test_gpu_lit_side_follows_the_v_tilt(make):
    """A map tilted towards +v (green up) tilts the normal towards B = +y on both halves."""
    mesh = make()
    assert bool((mesh.point_data["Tangent Handedness"] < 0).any()) == (make is not plain_plane)
    up = encode((0, np.sin(TILT), np.cos(TILT)))
    down = encode((0, -np.sin(TILT), np.cos(TILT)))
    up_left, up_right = gpu_halves(mesh, up, LIGHT_POS_Y)
    down_left, down_right = gpu_halves(mesh, down, LIGHT_POS_Y)
    assert up_left > down_left + 40
    assert up_right > down_right + 40
    assert up_left == pytest.approx(up_right, abs=2)


def test_gpu_lit_side_follows_the_u_tilt_mirrored():
    """Towards +u is +x on the right half and -x on the mirrored left half."""
    mesh = mirrored_plane()
    towards_u = encode((np.sin(TILT), 0, np.cos(TILT)))
    left, right = gpu_halves(mesh, towards_u, LIGHT_POS_X)
    assert right > left + 40
    plain_left, plain_right = gpu_halves(plain_plane(), towards_u, LIGHT_POS_X)
    assert plain_left == pytest.approx(plain_right, abs=2)
    assert plain_right == pytest.approx(right, abs=2)


def test_gpu_directx_flips_green_and_strength_scales():
    mesh = mirrored_plane()
    up = encode((0, np.sin(TILT), np.cos(TILT)))
    down = encode((0, -np.sin(TILT), np.cos(TILT)))
    dx_left, dx_right = gpu_halves(mesh, up, LIGHT_POS_Y, convention="directx")
    gl_left, gl_right = gpu_halves(mesh, down, LIGHT_POS_Y)
    assert dx_left == pytest.approx(gl_left, abs=2)
    assert dx_right == pytest.approx(gl_right, abs=2)
    flat_left, _ = gpu_halves(mesh, up, LIGHT_POS_Y, strength=0.0)
    full_left, _ = gpu_halves(mesh, up, LIGHT_POS_Y)
    assert full_left > flat_left + 20


@pytest.mark.parametrize("make", [plain_plane, mirrored_plane, texmap_mirrored_plane],
                         ids=["plain", "mirrored", "mirrored-texmap-tangents"])
def test_gpu_agrees_with_cpu_applied_normals(make):
    """Per-pixel GPU shading matches the CPU-perturbed point normals on a fine mesh."""
    mesh = make(64)
    normal_map = bumps()
    for light in (LIGHT_POS_X, LIGHT_POS_Y):
        gpu = one_light_plotter(light, window_size=(256, 256))
        add_normal_mapped_mesh(gpu, mesh, normal_map, specular=0.0)
        gpu_image = render_top(gpu)
        cpu = one_light_plotter(light, window_size=(256, 256))
        cpu.add_mesh(cpu_mapped(mesh, normal_map), color="white", interpolation="phong",
                     specular=0.0)
        cpu_image = render_top(cpu)
        flat = one_light_plotter(light, window_size=(256, 256))
        flat.add_mesh(mesh, color="white", interpolation="phong", specular=0.0)
        flat_image = render_top(flat)
        region = (slice(40, 216), slice(40, 216))
        difference = np.abs(gpu_image[region] - cpu_image[region])
        assert difference.mean() < 2.0
        assert np.percentile(difference, 99) < 10.0
        # ... and both differ clearly from the unmapped surface.
        assert np.abs(gpu_image[region] - flat_image[region]).mean() > 10.0


# ---------------------------------------------------------------------------
# render(): a picture of a mesh, and the camera that took it
# ---------------------------------------------------------------------------

MAGENTA = (255, 0, 255)  # the background of the pictures below: no mesh pixel has it


def rendered(tmp_path, mesh, **options):
    """The foreground mask of ``render(mesh, ...)`` on magenta, and the camera returned."""
    from pvtexmap.imagedata import read_image

    path = tmp_path / "picture.png"
    camera = render(mesh, path, background="#ff00ff", **options)
    picture = read_image(path)[..., :3].astype(int)
    return np.abs(picture - MAGENTA).max(axis=2) > 0, camera


@pytest.mark.parametrize("options", [{"view": "xy"}, {"view": "iso", "zoom": 0.8, "up": "y"},
                                     {"view": "-yz", "up": (0, 1, 1)}], ids=str)
def test_render_saves_the_camera_of_the_picture(tmp_path, options):
    from pvtexmap.camera import project_points
    from pvtexmap.camerafile import read_camera

    # an L-shaped slab: no view of it is symmetric, so a camera turned, mirrored or
    # zoomed wrongly puts its points outside the picture's silhouette
    ell = pv.PolyData(np.array([[0, 0, 0], [3, 0, 0], [3, 1, 0], [1, 1, 0], [1, 2, 0],
                                [0, 2, 0.0]]), faces=[6, 0, 1, 2, 3, 4, 5])
    ell = ell.extrude((0, 0, 0.5), capping=True).triangulate().subdivide(3)
    mask, camera = rendered(tmp_path, ell, window_size=(240, 180),
                            save_camera=tmp_path / "camera.json", **options)
    assert mask.shape == (180, 240) and camera.image_size == (240, 180)
    saved = read_camera(tmp_path / "camera.json")
    for name in ("K", "R", "t", "distortion"):
        np.testing.assert_array_equal(getattr(saved, name), getattr(camera, name))
    # every point lands on the mesh in the picture, and the points span its silhouette
    pixels = project_points(ell.points, saved).pixels
    where = np.rint(pixels).astype(int)
    assert ((where >= 0) & (where < (240, 180))).all()
    grown = mask.copy()  # one pixel of slack at the silhouette's antialiased edge
    grown[1:] |= mask[:-1]
    grown[:-1] |= mask[1:]
    grown[:, 1:] |= grown[:, :-1].copy()
    grown[:, :-1] |= grown[:, 1:].copy()
    assert grown[where[:, 1], where[:, 0]].all()
    rows, cols = np.nonzero(mask)
    np.testing.assert_allclose([cols.min(), cols.max(), rows.min(), rows.max()],
                               [*np.percentile(pixels[:, 0], [0, 100]),
                                *np.percentile(pixels[:, 1], [0, 100])], atol=1.5)


def test_render_colours_by_scalars_and_keeps_the_input(tmp_path, unchanged):
    from pvtexmap.textured import Material

    sphere = pv.Sphere().texmap.spherical()
    sphere.cell_data["Material Ids"] = np.zeros(sphere.n_cells, np.int32)
    sphere.point_data.set_array(np.tile(np.uint8([0, 0, 255]), (sphere.n_points, 1)), "Blue")
    with unchanged(sphere):
        mask, _ = rendered(tmp_path, sphere, materials=[Material(), Material()],
                           texture=checker(16, 8), window_size=64)
    assert mask.shape == (64, 64) and mask.sum() > 500
    # RGB colours shown as they are, not through a colour map: blue, shaded by the lights
    from pvtexmap.imagedata import read_image

    with unchanged(sphere):
        render(sphere, tmp_path / "blue.png", scalars="Blue", window_size=64,
               background="#ff00ff")
    seen = read_image(tmp_path / "blue.png")[..., :3].astype(int)[mask]
    median = np.median(seen, axis=0)
    assert median[0] == median[1] == 0 and median[2] > 150
    assert (seen[:, 2] >= seen[:, :2].max(axis=1)).all()


@pytest.mark.parametrize("options, option, match", [
    ({"zoom": 0}, "zoom", "zoom must be a finite number > 0, got 0.0"),
    ({"zoom": float("nan")}, "zoom", "zoom must be a finite number > 0"),
    ({"view": "top"}, "view", "unknown view 'top'; use one of 'iso'"),
    ({"view": "xz", "up": "-y"}, "up", "up -y is the direction the view xz looks along"),
    ({"up": (0, 0, 0)}, "up", "up must be a non-zero direction"),
    ({"background": "nocolour"}, "background", "background takes a colour name"),
    ({"window_size": (0, 10)}, "window_size", "window_size must be between 1 and"),
    ({"cmap": "gray"}, ("scalars", "cmap"), "give scalars and cmap together"),
    ({"scalars": "Pressure"}, "scalars", "no point or cell array 'Pressure'; it has 'Normals'"),
    ({"scalars": "Normals", "texture": checker(4, 4)}, "scalars", "leave out the images"),
])
def test_render_names_the_option_that_is_wrong_and_writes_nothing(tmp_path, options, option,
                                                                  match):
    from pvtexmap._checks import OptionError

    with pytest.raises(OptionError, match=match) as info:
        render(pv.Sphere(), tmp_path / "picture.png", **options)
    assert info.value.option == option
    assert not (tmp_path / "picture.png").exists()


def test_render_a_view_along_the_models_up_keeps_the_views_own(tmp_path):
    # a stick along y: with +y as the model's up it stands, unless the view looks along y
    stick = pv.Box(bounds=(-0.2, 0.2, -1, 1, -0.2, 0.2)).triangulate()
    rows, cols = np.nonzero(rendered(tmp_path, stick, model_up="y", window_size=120)[0])
    assert np.ptp(rows) > 1.5 * np.ptp(cols)
    rows, cols = np.nonzero(rendered(tmp_path, stick, window_size=120)[0])  # +z up: it lies
    assert np.ptp(cols) > 1.3 * np.ptp(rows)
    along, _ = rendered(tmp_path, stick, view="xz", model_up="y", window_size=120)
    np.testing.assert_array_equal(along, rendered(tmp_path, stick, view="xz", up="z",
                                                  window_size=120)[0])


# ---------------------------------------------------------------------------
# Accessor shortcuts
# ---------------------------------------------------------------------------


def test_accessor_plot_uv_and_plot_frames():
    mapped = spherical_mesh()
    pl = mapped.texmap.plot_uv(seams=False, show=False)
    assert isinstance(pl, pv.Plotter)
    assert len(pl.renderer.actors) == 3
    pl.close()
    mesh = mirrored_plane(4)
    pl = mesh.texmap.plot_frames(point_ids=[0, 1], show_mesh=False, show=False)
    assert len(pl.renderer.actors) == 3
    pl.close()
    with pytest.raises(ValueError, match="tangents"):
        mapped.texmap.plot_frames()


# ---------------------------------------------------------------------------
# 1-D and 3-D textures looked up per pixel on the GPU
# ---------------------------------------------------------------------------

BAND_COUNT = 6
BANDS = np.array([[255, 255, 255], [0, 0, 0]] * (BAND_COUNT // 2), dtype=np.uint8)


def field_plane(n):
    """A plane in z = 0, x and y in [-1, 1], with the linear field f = x + y / 2 as its
    1-component texture coordinates (``scalar_coordinates``: u = (f + 1.5) / 3)."""
    plane = pv.Plane(i_size=2, j_size=2, i_resolution=n, j_resolution=n).triangulate()
    plane["f"] = plane.points[:, 0] + 0.5 * plane.points[:, 1]
    return plane.texmap.scalar_coordinates("f")


def top_view(pl):
    """The picture of a top view and the display position (x right, y up, pixel i
    covering [i, i + 1)) of world points."""
    pl.view_xy()
    pl.enable_parallel_projection()
    pl.reset_camera()
    image = pl.screenshot(return_img=True)[..., :3].astype(np.float64)
    renderer = pl.renderer

    def shown(point):
        renderer.SetWorldPoint(*point, 1.0)
        renderer.WorldToDisplay()
        return np.array(renderer.GetDisplayPoint()[:2])

    # a parallel projection is affine: kept as its matrix, for after the plotter closes
    origin = shown((0.0, 0.0, 0.0))
    axes = np.column_stack([shown(axis) - origin for axis in np.eye(3)])
    pl.close()

    def display(x, y, z=0.0):
        return origin + axes @ np.array([x, y, z])

    return image, display


def band_edge_misses(image, display):
    """For every image row across the plane and every analytic iso-line f = -1.5 + 3k/6
    (a band edge) crossing it: the distance in pixels from the iso-line to the nearest
    place where the picture turns from light to dark or back."""
    gray = image.mean(axis=-1)
    height = gray.shape[0]
    (x0, y0), (x1, y1) = display(-1, -1), display(1, 1)
    misses = []
    for row in range(int(height - y1) + 3, int(height - y0) - 3):
        y = -1 + 2 * (height - row - 0.5 - y0) / (y1 - y0)  # the world y of the row's centre
        turns = np.flatnonzero(np.diff(gray[row] > 127.5)) + 1.0  # boundaries between pixels
        for k in range(1, BAND_COUNT):
            x = -1.5 + 3 * k / BAND_COUNT - 0.5 * y
            if -0.98 < x < 0.98:
                edge = x0 + (x + 1) * (x1 - x0) / 2
                misses.append(np.abs(turns - edge).min() if len(turns) else np.inf)
    return np.array(misses)


def test_1d_bands_land_on_the_iso_lines_per_pixel_and_not_per_point():
    """On a coarse plane (3 x 3 cells for 6 bands) the GPU's band edges sit within a
    pixel of the analytic iso-lines; colours interpolated between the points miss them
    by many pixels."""
    from pvtexmap.textures import bands

    plane = field_plane(3)
    pl = pv.Plotter(window_size=[300, 300])
    add_1d_textured_mesh(pl, plane, bands(BAND_COUNT, colors=BANDS), lighting=False)
    gpu = band_edge_misses(*top_view(pl))
    assert len(gpu) > 500
    assert gpu.max() < 1.0
    u = plane.active_texture_coordinates.ravel()
    np.testing.assert_allclose(u, (plane["f"] + 1.5) / 3, atol=1e-6)
    band = np.minimum((u * BAND_COUNT).astype(int), BAND_COUNT - 1)
    pl = pv.Plotter(window_size=[300, 300])
    pl.add_mesh(plane, scalars=BANDS[band], rgb=True, lighting=False)
    per_point = band_edge_misses(*top_view(pl))
    assert np.median(per_point) > 8.0
    assert per_point.max() > 50.0


def test_1d_texture_forms_and_the_linear_filter():
    """An (N,) gray ramp, an (N, C) table, a colour-map name and a LookupTable draw the
    same texels; ``linear`` blends between texel centres."""
    plane = field_plane(1)
    ramp = np.array([0, 255], dtype=np.uint8)

    def middle_row(texture, **options):
        pl = pv.Plotter(window_size=[200, 200])
        add_1d_textured_mesh(pl, plane, texture, lighting=False, **options)
        image, display = top_view(pl)
        return image, display

    image, display = middle_row(ramp)
    # u < 1/2 (f < 0) dark, u > 1/2 light: left of the iso-line x = 0 at y = 0
    x = display(-0.4, 0.0).astype(int)
    assert image[image.shape[0] - x[1], x[0]].tolist() == [0, 0, 0]
    x = display(0.4, 0.0).astype(int)
    assert image[image.shape[0] - x[1], x[0]].tolist() == [255, 255, 255]
    image, display = middle_row(ramp, method="linear")
    # linear between the centres u = 1/4 (f = -0.75) and u = 3/4 (f = 0.75): at f = 0.3
    # the gray is 255 * (0.3 + 0.75) / 1.5
    x = display(0.3, 0.0).astype(int)
    assert image[image.shape[0] - x[1], x[0]][0] == pytest.approx(255 * 1.05 / 1.5, abs=3)
    viridis = middle_row("viridis")[0]
    table = middle_row(pv.LookupTable("viridis"))[0]
    np.testing.assert_allclose(viridis, table, atol=2)
    from pvtexmap.imagedata import color_table

    np.testing.assert_array_equal(viridis, middle_row(color_table("viridis"))[0])


def test_1d_textured_mesh_refuses_what_it_cannot_draw(unchanged):
    plane = field_plane(2)
    pl = pv.Plotter()
    with pytest.raises(ValueError, match="is a 2-D image, but the texture coordinates are 1-comp"):
        add_1d_textured_mesh(pl, plane, np.zeros((2, 4, 3), np.uint8))
    with pytest.raises(ValueError, match="2 component.*scalar_coordinates"):
        add_1d_textured_mesh(pl, plain_plane(2), BANDS)
    with pytest.raises(ValueError, match="no texture coordinates.*scalar_coordinates"):
        add_1d_textured_mesh(pl, pv.Sphere(), BANDS)
    with pytest.raises(ValueError, match="method"):
        add_1d_textured_mesh(pl, plane, BANDS, method="cubic")
    with pytest.raises(ValueError, match="wrap"):
        add_1d_textured_mesh(pl, plane, BANDS, wrap="border")
    with pytest.raises(ValueError, match="unknown colour map"):
        add_1d_textured_mesh(pl, plane, "no-such-map")
    bad = plane.copy()
    bad.active_texture_coordinates[0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        add_1d_textured_mesh(pl, bad, BANDS)
    with unchanged(plane):
        add_1d_textured_mesh(pl, plane, BANDS, wrap="repeat")
    pl.close()


def rotated_grid():
    """An image data with spacing, origin and a direction matrix (a turn about z) whose
    point scalar is linear in the grid index: g = 0.1 (i + j + k), in [0, 1]."""
    grid = pv.ImageData(dimensions=(5, 4, 3), spacing=(0.5, 0.25, 1.0), origin=(0.3, -0.2, 0.1))
    c, s = np.cos(0.5), np.sin(0.5)
    grid.direction_matrix = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    i, j, k = np.meshgrid(np.arange(5), np.arange(4), np.arange(3), indexing="ij")
    grid.point_data["g"] = (0.1 * (i + j + k)).ravel(order="F").astype(np.float32)
    return grid


def grid_world(grid, index):
    """World positions of continuous grid indices (M, 3)."""
    return (np.asarray(index) * grid.spacing) @ np.asarray(grid.direction_matrix).T + grid.origin


def test_3d_world_volume_is_trilinear_in_the_grid_per_pixel():
    """A volume in world space (spacing, origin, a direction matrix) painted onto a plane
    slicing it between its slices: trilinear interpolation reproduces the linear field at
    every pixel, which the four corner points alone could not (they span 3 x 2 cells)."""
    grid = rotated_grid()
    corners = grid_world(grid, [[0.2, 0.2, 1.4], [3.8, 0.2, 1.4], [3.8, 2.8, 1.4],
                                [0.2, 2.8, 1.4]])
    plane = pv.PolyData(corners, faces=[4, 0, 1, 2, 3]).triangulate()
    pl = pv.Plotter(window_size=[240, 240])
    add_3d_textured_mesh(pl, plane, grid, lighting=False, smooth_shading=False)
    z = corners[0, 2]
    image, display = top_view(pl)
    rng = np.random.default_rng(7)
    index = np.column_stack([rng.uniform(0.4, 3.6, 60), rng.uniform(0.4, 2.6, 60),
                             np.full(60, 1.4)])
    seen = []
    for point in grid_world(grid, index):
        x, y = display(point[0], point[1], z).astype(int)
        seen.append(image[image.shape[0] - 1 - y, x, 0])
    expected = 255 * 0.1 * index.sum(axis=1)
    np.testing.assert_allclose(seen, expected, atol=2.0)
    assert np.ptp(expected) > 100


def solid_plane(w=0.25):
    """A 2-triangle plane, x and y in [-1, 1], with (u, v, w) = ((x + 1)/2, (y + 1)/2, w)."""
    plane = pv.Plane(i_size=2, j_size=2, i_resolution=1, j_resolution=1).triangulate()
    uvw = np.column_stack([(plane.points[:, :2] + 1) / 2, np.full(plane.n_points, w)])
    plane.point_data.set_array(uvw.astype(np.float32), "uvw")
    plane.point_data.active_texture_coordinates_name = "uvw"
    return plane


def test_3d_volume_array_nearest_texels_have_sharp_edges_per_pixel():
    """A (D, H, W, 3) checker volume on a 2-triangle plane, w = 0.25 (the first of two
    slices): each texel is drawn in its own colour with row 0 at the top, and nothing
    in between (the 4 points alone hold no checker at all); w = 0.75 the second."""
    volume = np.zeros((2, 4, 4, 3), dtype=np.uint8)
    k, row, col = np.indices((2, 4, 4))
    volume[(k + row + col) % 2 == 1] = 255
    pl = pv.Plotter(window_size=[200, 200])
    pl.set_background("red")
    add_3d_textured_mesh(pl, solid_plane(), volume, method="nearest", lighting=False)
    image, display = top_view(pl)
    for r in range(4):
        for c in range(4):
            x, y = display(-0.75 + 0.5 * c, 0.75 - 0.5 * r).astype(int)
            assert image[image.shape[0] - 1 - y, x].tolist() == [255 * ((r + c) % 2)] * 3
    on_plane = image[image[..., 1] == image[..., 0]]  # not the red background
    assert set(np.unique(on_plane)) == {0, 255}
    pl = pv.Plotter(window_size=[200, 200])
    add_3d_textured_mesh(pl, solid_plane(0.75), volume, method="nearest", lighting=False)  # k = 1
    image, display = top_view(pl)
    x, y = display(-0.75, 0.75).astype(int)
    assert image[image.shape[0] - 1 - y, x].tolist() == [255, 255, 255]


def test_3d_scalar_volume_through_a_colour_map_and_cell_scalars():
    """A one-component volume goes through cmap over clim; cell scalars fill their cells."""
    from pvtexmap.imagedata import color_table

    grid = pv.ImageData(dimensions=(3, 3, 2), spacing=(1, 1, 1), origin=(-1.5, -1.5, -0.5))
    grid.cell_data["c"] = np.array([0.0, 1.0, 2.0, 3.0])  # 2 x 2 x 1 cells
    plane = pv.Plane(i_size=2.8, j_size=2.8, i_resolution=1, j_resolution=1).triangulate()
    pl = pv.Plotter(window_size=[200, 200])
    add_3d_textured_mesh(pl, plane, grid, method="nearest", cmap="viridis", clim=(0, 3),
                         lighting=False)
    image, display = top_view(pl)
    table = color_table("viridis")
    for (x, y), value in zip([(-0.7, -0.7), (0.7, -0.7), (-0.7, 0.7), (0.7, 0.7)], range(4)):
        col, row = display(x, y).astype(int)
        expected = table[int(round(value / 3 * 255))]
        np.testing.assert_allclose(image[image.shape[0] - 1 - row, col], expected, atol=1)


def test_3d_textured_mesh_refuses_what_it_cannot_draw(unchanged):
    plane = plain_plane(2)  # 2-component texture coordinates
    volume = np.zeros((2, 2, 2, 3), np.uint8)
    pl = pv.Plotter()
    with pytest.raises(ValueError, match="2 component.*solid\\(\\)"):
        add_3d_textured_mesh(pl, plane, volume)
    with pytest.raises(ValueError, match="volume is empty"):
        add_3d_textured_mesh(pl, solid_plane(), np.zeros((0, 2, 2)))
    with pytest.raises(ValueError, match="1 component"):
        add_3d_textured_mesh(pl, field_plane(2), volume)
    with pytest.raises(ValueError, match="volume is empty"):
        add_3d_textured_mesh(pl, plane, pv.ImageData())
    with pytest.raises(ValueError, match="no active point or cell scalars; name"):
        add_3d_textured_mesh(pl, plane, pv.ImageData(dimensions=(2, 2, 2)))
    grid = rotated_grid()
    solid = solid_plane()
    with pytest.raises(ValueError, match="at most 2048 a side: resample"):
        add_3d_textured_mesh(pl, solid, np.zeros((1, 1, 2049), np.uint8))
    with pytest.raises(ValueError, match="cmap colours a volume of one component"):
        add_3d_textured_mesh(pl, solid, volume, cmap="gray")
    with pytest.raises(ValueError, match="NaN"):
        add_3d_textured_mesh(pl, solid, np.full((2, 2, 2), np.nan, np.float32))
    with pytest.raises(TypeError, match="uint8, uint16 or float"):
        add_3d_textured_mesh(pl, solid, np.zeros((2, 2, 2), np.int32))
    with pytest.raises(ValueError, match="values run from -1000 to 1200, but float colours "
                                         "run from 0 to 1; pass cmap"):
        add_3d_textured_mesh(pl, solid, np.array([-1000.0, 1200.0]).reshape(1, 1, 2))
    broken = solid_plane()
    broken.active_texture_coordinates[1, 2] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite values; call mesh.texmap.solid"):
        add_3d_textured_mesh(pl, broken, volume)
    with pytest.raises(ValueError, match="method"):
        add_3d_textured_mesh(pl, plane, grid, method="cubic")
    with unchanged(plane):
        add_3d_textured_mesh(pl, plane, grid)
    pl.close()


# ---------------------------------------------------------------------------
# Animated textures
# ---------------------------------------------------------------------------


def gif_frames(path):
    from PIL import Image, ImageSequence

    with Image.open(path) as gif:
        return [np.asarray(frame.convert("RGB")).astype(np.float64)
                for frame in ImageSequence.Iterator(gif)]


def flat_colours(*colours, shape=(4, 4)):
    return [np.tile(np.uint8(colour), shape + (1,)) for colour in colours]


def test_animate_writes_one_picture_per_time_blending_the_frames(tmp_path, capsys):
    from pvtexmap.textures import TextureSeries

    pytest.importorskip("imageio")
    series = TextureSeries(flat_colours((255, 0, 0), (0, 0, 255)), times=[0.0, 2.0])
    plane = plain_plane(2)
    path = animate(plane, series, tmp_path / "fade.gif", times=[0.0, 1.0, 2.0],
                   window_size=(64, 64), lighting=False)
    assert path == tmp_path / "fade.gif"
    pictures = gif_frames(path)
    assert len(pictures) == 3
    middle = [picture[32, 32] for picture in pictures]  # the plane fills the middle
    np.testing.assert_allclose(middle, [[255, 0, 0], [128, 0, 128], [0, 0, 255]], atol=6)
    assert "animate" in capsys.readouterr().err  # the progress bar
    nearest = TextureSeries(series.frames, times=[0.0, 2.0], method="nearest")
    animate(plane, nearest, tmp_path / "cut.gif", times=[0.9, 1.1], window_size=(64, 64),
            lighting=False, progress=False)
    assert capsys.readouterr().err == ""
    cut = [picture[32, 32] for picture in gif_frames(tmp_path / "cut.gif")]
    np.testing.assert_allclose(cut, [[255, 0, 0], [0, 0, 255]], atol=6)


def test_animate_volumes_and_1d_textures_and_a_given_plotter(tmp_path):
    from pvtexmap.textures import TextureSeries

    pytest.importorskip("imageio")
    # two one-component volumes through a colour map over both frames' range
    volumes = TextureSeries([np.zeros((2, 2, 2), np.float32), np.ones((2, 2, 2), np.float32)])
    pl = pv.Plotter(off_screen=True, window_size=[64, 64])
    pl.view_xy()
    path = animate(solid_plane(), volumes, tmp_path / "volume.gif", times=[0.0, 1.0],
                   cmap="gray", plotter=pl, progress=False, lighting=False)
    pl.close()
    pictures = gif_frames(path)
    assert len(pictures) == 2
    assert pictures[0][32, 32].max() < 10 and pictures[1][32, 32].min() > 245
    bands = TextureSeries([BANDS, BANDS[::-1]])
    pictures = gif_frames(animate(field_plane(3), bands, tmp_path / "bands.gif",
                                  window_size=(64, 64), progress=False, lighting=False))
    assert len(pictures) == 2
    assert np.abs(pictures[0] - pictures[1]).max() > 200  # the bands swapped colours


def test_animate_writes_an_mp4_and_a_gif_that_decode_to_one_frame_per_time(tmp_path, capsys):
    """Read back through imageio (FFmpeg for the MP4): one frame per time at the fps asked,
    each the blend of the series' frames at its time (H.264 is lossy: within 12 levels)."""
    from pvtexmap.textures import TextureSeries

    imageio = pytest.importorskip("imageio")
    pytest.importorskip("imageio_ffmpeg")
    series = TextureSeries(flat_colours((255, 0, 0), (0, 0, 255)), times=[0.0, 2.0])
    times = np.linspace(0.0, 2.0, 5)
    want = [[255 * (1 - t / 2), 0, 255 * t / 2] for t in times]
    for name in ("fade.mp4", "fade.gif"):
        path = animate(plain_plane(2), series, tmp_path / name, times=times, fps=10,
                       window_size=(64, 64), lighting=False)
        assert path.is_file() and path.stat().st_size > 0
        assert "animate: done" in capsys.readouterr().err  # the progress bar
        with imageio.get_reader(str(path)) as reader:
            pictures = [np.asarray(picture)[..., :3] for picture in reader]
            rate = reader.get_meta_data().get("fps")
        assert len(pictures) == len(times)
        assert pictures[0].shape == (64, 64, 3)
        np.testing.assert_allclose([picture[32, 32] for picture in pictures], want, atol=12)
        if name.endswith(".mp4"):
            assert rate == 10.0


def test_animate_refuses_before_writing(tmp_path):
    from pvtexmap.textures import TextureSeries

    series = TextureSeries(flat_colours((255, 0, 0), (0, 0, 255)))
    with pytest.raises(ValueError, match="time 3 is outside the series"):
        animate(plain_plane(2), series, tmp_path / "a.gif", times=[0.0, 3.0])
    volumes = TextureSeries(np.zeros((2, 2, 2, 2, 3), np.uint8))
    with pytest.raises(ValueError, match="is a 3-D texture \\(volume\\), but the texture "
                                         "coordinates are 2-component"):
        animate(plain_plane(2), volumes, tmp_path / "a.gif")
    with pytest.raises(ValueError, match="no file matches"):
        animate(plain_plane(2), str(tmp_path / "missing_*.png"), tmp_path / "a.gif")
    with pytest.raises(ValueError, match="fps"):
        animate(plain_plane(2), series, tmp_path / "a.gif", fps=0)
    assert not (tmp_path / "a.gif").exists()
    import importlib.util

    if importlib.util.find_spec("imageio_ffmpeg") is None:
        with pytest.raises(ImportError, match="pip install imageio-ffmpeg"):
            animate(plain_plane(2), series, tmp_path / "a.mp4")


def test_plot_texture_puts_per_point_colours_beside_the_gpu_render():
    from pvtexmap.textures import bands

    plane = field_plane(3)
    pl = plot_texture(plane, bands(4), show=False, window_size=(300, 150))
    left, right = (list(r.actors.values()) for r in pl.renderers)
    assert left[0].mapper.dataset.point_data.active_scalars.shape == (plane.n_points, 3)
    assert right[0].texture is not None and not right[0].texture.interpolate
    pl.close()
    grid = rotated_grid()
    pl = plot_texture(pv.Plane(center=(0.5, 0.5, 1.5)).triangulate(), grid, cmap="gray",
                      compare=False, show=False)
    assert len(pl.renderer.actors) == 1
    pl.close()
    with pytest.raises(ValueError, match="2 component.*scalar_coordinates.*solid"):
        plot_texture(plain_plane(2), bands(4))
    with pytest.raises(ValueError, match="labels"):
        plot_texture(plane, bands(4), labels=("one",))


def test_3d_textures_bind_per_actor_so_any_number_draw():
    """Forty volume-textured planes in one picture, each its own colour: each binds its
    texture only while it is drawn (a GPU has 16 to 32 texture units), and draws again
    in the next picture."""
    pl = pv.Plotter(window_size=[320, 200])
    colours = []
    for i in range(40):
        plane = solid_plane()
        plane.translate((2.2 * (i % 8), 2.2 * (i // 8), 0), inplace=True)
        colour = (6 * i, 255 - 6 * i, 100)
        add_3d_textured_mesh(pl, plane, np.full((1, 1, 1, 3), colour, np.uint8),
                             lighting=False)
        colours.append(colour)
    pl.screenshot(return_img=True)  # a first picture, then the one looked at
    image, display = top_view(pl)
    for i, colour in enumerate(colours):
        x, y = display(2.2 * (i % 8), 2.2 * (i // 8)).astype(int)
        assert image[image.shape[0] - 1 - y, x].tolist() == list(colour), i
