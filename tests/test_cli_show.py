"""`pvtexmap show`: each option changes the picture as it says, its camera file maps a mesh
the way the picture shows it, and a file that cannot be read is one line on every command."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

import pvtexmap
from pvtexmap import FileFormatError, sample_texture
from pvtexmap.camera import project_points
from pvtexmap.camerafile import read_camera
from pvtexmap.cli import main
from pvtexmap.imagedata import MAX_PIXELS, read_image, write_image
from pvtexmap.textured import Material

MAGENTA = (255, 0, 255)  # the background of the pictures below: no mesh pixel has it


def show(tmp_path, mesh_file, *args, size=(160, 120)):
    """The picture `pvtexmap show` makes of ``mesh_file`` on magenta: (H, W, 3) ints."""
    out = tmp_path / "picture.png"
    main(["--quiet", "show", str(mesh_file), str(out), "--window-size", *map(str, size),
          "--background", "#ff00ff", *args])
    return read_image(out)[..., :3].astype(int)


def foreground(picture):
    return np.abs(picture - MAGENTA).max(axis=2) > 0


def inside(picture):
    """The foreground pixels whose eight neighbours are foreground too: no colour of the
    background blended in at the silhouette."""
    mask = foreground(picture)
    inner = mask.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            inner[1:-1, 1:-1] &= mask[1 + dy:mask.shape[0] - 1 + dy, 1 + dx:mask.shape[1] - 1 + dx]
    inner[[0, -1]], inner[:, [0, -1]] = False, False
    return inner


def extent(mask):
    """Height and width in pixels of what a mask covers."""
    rows, cols = np.nonzero(mask)
    return np.ptp(rows) + 1, np.ptp(cols) + 1


def two_colour_checker(squares, side):
    """A red and green checker, ``squares`` squares of ``side`` texels a side."""
    cells = ((np.arange(squares * side)[:, None] // side + np.arange(squares * side) // side)
             % 2).astype(bool)
    image = np.zeros(cells.shape + (3,), np.uint8)
    image[cells], image[~cells] = (255, 0, 0), (0, 255, 0)
    return image


@pytest.fixture
def sphere_file(tmp_path):
    pv.Sphere().save(tmp_path / "sphere.vtp")
    return tmp_path / "sphere.vtp"


def test_background_colours_the_corners_and_window_size_sizes_the_picture(tmp_path,
                                                                          sphere_file):
    picture = show(tmp_path, sphere_file, size=(150, 100))
    assert picture.shape == (100, 150, 3)
    assert picture[0, 0].tolist() == picture[-1, -1].tolist() == list(MAGENTA)
    main(["--quiet", "show", str(sphere_file), str(tmp_path / "default.png"),
          "--window-size", "90", "60"])
    default = read_image(tmp_path / "default.png")
    assert default.shape[:2] == (60, 90)
    assert default[0, 0, :3].tolist() == list(pv.Color(pv.global_theme.background).int_rgb)


def test_a_sampled_mesh_shows_its_colours(tmp_path):
    globe = pv.Sphere(theta_resolution=60, phi_resolution=30).texmap.spherical(up="z")
    globe.save(tmp_path / "globe.vtp")
    write_image(two_colour_checker(4, 8), tmp_path / "checker.png")
    main(["--quiet", "sample", str(tmp_path / "globe.vtp"), str(tmp_path / "checker.png"),
          str(tmp_path / "coloured.vtp")])
    # the colours `sample` writes are the active scalars: shown without being named
    default = show(tmp_path, tmp_path / "coloured.vtp")
    named = show(tmp_path, tmp_path / "coloured.vtp", "--scalars", "Texture Colors")
    np.testing.assert_array_equal(default, named)
    seen = default[foreground(default)]
    red, green = seen[:, 0] > seen[:, 1] + 60, seen[:, 1] > seen[:, 0] + 60
    # (colours blend across the triangles where the squares meet)
    assert red.mean() > 0.3 and green.mean() > 0.3 and (red | green).mean() > 0.8
    # a scalar through a colour map: grey (tinted a little by PyVista's warm and cool
    # lights), or viridis, green and yellow over the upper half of the sphere
    globe.elevation().save(tmp_path / "heights.vtp")
    green_over_blue = {}
    for cmap in ("gray", "viridis"):
        picture = show(tmp_path, tmp_path / "heights.vtp", "--scalars", "Elevation", "--cmap",
                       cmap)[:60]  # the top half: the scalar bar sits at the bottom
        seen = picture[inside(picture)]
        green_over_blue[cmap] = np.median(seen[:, 1] - seen[:, 2])
    assert green_over_blue["gray"] < 20 and green_over_blue["viridis"] > 80


def test_a_view_and_its_negative_are_mirror_images(tmp_path):
    # an L in the xy plane: its picture from +z is the mirror image of the one from -z
    ell = pv.PolyData(np.array([[0, 0, 0], [3, 0, 0], [3, 1, 0], [1, 1, 0], [1, 2, 0],
                                [0, 2, 0.0]]), faces=[6, 0, 1, 2, 3, 4, 5]).triangulate()
    ell.save(tmp_path / "ell.vtp")
    front = foreground(show(tmp_path, tmp_path / "ell.vtp", "--view", "xy"))
    back = foreground(show(tmp_path, tmp_path / "ell.vtp", "--view", "-xy"))
    assert front.sum() > 2000
    assert (front != front[:, ::-1]).sum() > 0.3 * front.sum()  # the L is no mirror image
    assert (back != front[:, ::-1]).sum() <= 0.01 * front.sum()
    # seen from +z with y up (PyVista's view_xy), the L's foot runs along +x: to the right
    rows, cols = np.nonzero(front)
    bottom = rows > rows.min() + 0.6 * np.ptp(rows)
    assert cols[bottom].mean() > cols.mean()


def test_a_gltf_stands_up_by_default(tmp_path):
    # a stick along y: glTF's up. Drawn +y up it stands; +z up (other files) it lies
    stick = pv.Box(bounds=(-0.2, 0.2, -1, 1, -0.2, 0.2)).triangulate()
    pvtexmap.save((stick, [Material()]), tmp_path / "stick.glb")
    stick.save(tmp_path / "stick.vtp")
    standing = foreground(show(tmp_path, tmp_path / "stick.glb"))
    height, width = extent(standing)
    assert height > 1.5 * width
    np.testing.assert_array_equal(
        standing, foreground(show(tmp_path, tmp_path / "stick.vtp", "--up", "y")))
    lying = foreground(show(tmp_path, tmp_path / "stick.vtp"))
    height, width = extent(lying)
    assert width > 1.3 * height
    np.testing.assert_array_equal(
        lying, foreground(show(tmp_path, tmp_path / "stick.glb", "--up", "0", "0", "1")))


def test_zoom_magnifies_the_view(tmp_path, sphere_file):
    whole = foreground(show(tmp_path, sphere_file)).sum()
    closer = foreground(show(tmp_path, sphere_file, "--zoom", "1.5")).sum()
    assert 2.0 < closer / whole < 2.6  # 1.5 ** 2 = 2.25 times the pixels


@pytest.mark.parametrize("args, match", [
    (["--zoom", "0"], "--zoom must be a finite number > 0, got 0.0"),
    (["--background", "nocolour"], "--background takes a colour"),
    (["--scalars", "Pressure"], "no point or cell array 'Pressure'; it has 'Normals'"),
    (["--cmap", "viridis"], "give --scalars and --cmap together"),
    (["--view", "xy", "--up", "z"], "--up z is the direction the view xy looks along; "
                                   "choose another --up"),
    (["--window-size", "0", "10"], "--window-size must be between 1 and"),
    (["--up", "w"], "--up takes an axis name"),
    (["--save-camera", "camera.txt"], ".json, .yaml or .yml"),
])
def test_show_says_what_is_wrong_and_writes_nothing(tmp_path, sphere_file, capsys, args,
                                                    match):
    with pytest.raises(SystemExit) as exit_code:
        main(["--quiet", "show", str(sphere_file), str(tmp_path / "picture.png"), *args])
    assert exit_code.value.code == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "picture.png").exists()


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
def test_the_saved_camera_maps_the_mesh_the_way_the_picture_shows_it(tmp_path, suffix):
    # the airplane hides parts of itself; a fine red and green checker on it, so a camera
    # two pixels off reads the wrong square at many points
    plane = pv.examples.load_airplane().triangulate().compute_normals(split_vertices=False)
    plane = plane.texmap.planar()
    plane.save(tmp_path / "plane.vtp")
    texture = two_colour_checker(24, 8)
    write_image(texture, tmp_path / "checker.png")
    camera_file = tmp_path / f"camera{suffix}"
    main(["--quiet", "show", str(tmp_path / "plane.vtp"), str(tmp_path / "picture.png"),
          "--texture", str(tmp_path / "checker.png"), "--background", "#0000ff",
          "--window-size", "480", "360", "--save-camera", str(camera_file)])
    main(["--quiet", "project", str(tmp_path / "plane.vtp"), str(tmp_path / "picture.png"),
          str(tmp_path / "projected.vtp"), "--camera", str(camera_file)])
    photo = read_image(tmp_path / "picture.png")[..., :3]
    picture = photo.astype(int)
    camera = read_camera(camera_file)
    assert camera.image_size == (480, 360)
    projected = pv.read(tmp_path / "projected.vtp")
    visible = projected["Visible"].astype(bool)
    assert 0.3 < visible.mean() < 0.7
    # the 3 x 3 pixels around where each point lands
    where = np.rint(project_points(plane.points, camera).pixels).astype(int)
    offsets = np.arange(-1, 2)
    rows = np.clip(where[:, 1, None, None] + offsets[None, :, None], 0, 359)
    cols = np.clip(where[:, 0, None, None] + offsets[None, None, :], 0, 479)
    shown = picture[rows, cols].reshape(len(where), 9, 3)
    background = shown[..., 2] > shown[..., :2].max(axis=2)
    silhouette = background.any(axis=1)
    # lighting darkens the squares but keeps red red and green green
    red = sample_texture(texture, plane.active_texture_coordinates, method="nearest")[:, 0] > 0
    shown_red = shown[..., 0] > shown[..., 1]
    same = np.where(red[:, None], shown_red, ~shown_red & ~background).any(axis=1)
    assert (visible & ~silhouette).sum() > 300
    assert same[visible & ~silhouette].all()
    # and the projected coordinates read those pixels of the picture itself
    sampled = sample_texture(photo, projected.active_texture_coordinates, method="nearest")
    assert (np.abs(shown - sampled[:, None, :]).max(axis=2) == 0).any(axis=1)[visible].all()


# ---------------------------------------------------------------------------
# Reading model files: the options every command takes, and the one-line error
# ---------------------------------------------------------------------------

COMMANDS = [["map", "planar", "{model}", "{out}/out.vtp"], ["tangents", "{model}", "{out}/t.vtp"],
            ["convert", "{model}", "{out}/c.glb"], ["show", "{model}", "{out}/s.png"],
            ["distortion", "{model}"], ["sample", "{model}", "{out}/c.png", "{out}/s.vtp"],
            ["bake", "arrays", "{model}", "{out}/b.png", "--arrays", "x"],
            ["project", "{model}", "{out}/c.png", "{out}/p.vtp", "--camera", "{out}/c.json"]]


@pytest.fixture
def unreadable(tmp_path, monkeypatch):
    """A model file whose reader raises a FileFormatError; the keywords it was read with."""
    import json

    from pvtexmap import textured

    calls = []

    def refuse(path, **keywords):
        calls.append(keywords)
        raise FileFormatError(path, "its count 5 is past the buffer view", element="accessor 3")

    monkeypatch.setattr(textured, "read", refuse)
    (tmp_path / "model.glb").write_bytes(b"glTF")
    write_image(np.zeros((4, 4, 3), np.uint8), tmp_path / "c.png")
    (tmp_path / "c.json").write_text(json.dumps({"K": [[4, 0, 1.5], [0, 4, 1.5], [0, 0, 1]],
                                                 "R": [0, 0, 0], "t": [0, 0, 4]}))
    return tmp_path / "model.glb", calls


@pytest.mark.parametrize("command", COMMANDS, ids=[" ".join(c[:2]) for c in COMMANDS])
def test_a_file_that_cannot_be_read_is_one_line_on_every_command(tmp_path, capsys, unreadable,
                                                                 command):
    model, calls = unreadable
    args = [arg.format(model=model, out=tmp_path) for arg in command]
    with pytest.raises(SystemExit) as exit_code:
        main(["--quiet", *args])
    assert exit_code.value.code == 2
    assert capsys.readouterr().err == (f"pvtexmap: cannot read {str(model)!r}: accessor 3: its "
                                       "count 5 is past the buffer view\n")
    assert calls == [{"search_paths": (), "allow_outside": False, "max_pixels": MAX_PIXELS}]


def test_the_read_options_reach_the_reader(tmp_path, unreadable):
    model, calls = unreadable
    with pytest.raises(SystemExit):
        main(["convert", str(model), str(tmp_path / "out.glb"), "--search-path", "textures",
              "--quiet", "--allow-outside", "--search-path", "/srv/shared", "--max-pixels",
              "4096"])
    assert calls == [{"search_paths": (Path("textures"), Path("/srv/shared")),
                      "allow_outside": True, "max_pixels": 4096}]
    with pytest.raises(SystemExit):  # and the next call has the defaults again
        main(["--quiet", "convert", str(model), str(tmp_path / "out.glb")])
    assert calls[-1] == {"search_paths": (), "allow_outside": False, "max_pixels": MAX_PIXELS}


def test_a_file_format_error_anywhere_in_a_command_is_one_line(capsys, monkeypatch):
    import pvtexmap.demo

    def broken(*args, **kwargs):
        raise FileFormatError("earth.png", "its IHDR chunk is 12 bytes, not 13")

    monkeypatch.setattr(pvtexmap.demo, "run", broken)
    with pytest.raises(SystemExit) as exit_code:
        main(["--quiet", "demo"])
    assert exit_code.value.code == 2
    assert capsys.readouterr().err == ("pvtexmap: cannot read 'earth.png': its IHDR chunk is "
                                       "12 bytes, not 13\n")


def test_a_broken_model_from_the_shell_prints_one_line_and_no_traceback(tmp_path,
                                                                        python_process):
    # a GLB whose JSON chunk is cut short
    (tmp_path / "broken.glb").write_bytes(b"glTF\x02\x00\x00\x00\x20\x00\x00\x00"
                                          b"\x08\x00\x00\x00JSON{\"a\":")
    result = python_process("-m", "pvtexmap", "--quiet", "convert", str(tmp_path / "broken.glb"),
                            str(tmp_path / "out.vtp"))
    assert result.returncode == 2
    assert result.stderr.startswith(f"pvtexmap: cannot read {str(tmp_path / 'broken.glb')!r}")
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert not (tmp_path / "out.vtp").exists()


def test_search_path_and_allow_outside_open_an_obj_texture_elsewhere(tmp_path, capsys):
    texture = two_colour_checker(2, 8)
    (tmp_path / "model").mkdir()
    (tmp_path / "textures").mkdir()
    write_image(texture, tmp_path / "textures" / "tex.png")
    sphere = pv.Sphere().texmap.spherical()
    pvtexmap.save((sphere, [Material(texture=texture)]), tmp_path / "model" / "m.obj")
    mtl = tmp_path / "model" / "m.mtl"
    model, out = str(tmp_path / "model" / "m.obj"), str(tmp_path / "out.glb")

    def convert(reference, *options):
        mtl.write_text(f"newmtl material\nKd 1 1 1\nmap_Kd {reference}\n")
        capsys.readouterr()
        main(["--quiet", "convert", model, out, *options])
        (material,) = pvtexmap.read(out).materials
        return material.texture, capsys.readouterr().err

    image, said = convert("../textures/tex.png")
    assert image is None
    assert said.count("\n") == 1 and said.startswith("pvtexmap: warning: ")
    assert ("its texture '../textures/tex.png' is not a file inside" in said
            and "; pass --search-path DIR for another folder, or --allow-outside for a file you "
                "trust" in said), said
    image, said = convert("../textures/tex.png", "--allow-outside")
    np.testing.assert_array_equal(image, texture)
    assert said == ""
    image, said = convert("tex.png", "--search-path", str(tmp_path / "textures"))
    np.testing.assert_array_equal(image, texture)
    assert said == ""
    image, said = convert("tex.png", "--search-path", str(tmp_path / "textures"),
                          "--max-pixels", "255")
    assert image is None
    assert said.count("\n") == 1 and "more than the limit of 255; the material goes without " \
        "it; pass a larger --max-pixels" in said, said


def test_max_pixels_refuses_a_larger_texture(tmp_path, capsys):
    sphere = pv.Sphere().texmap.spherical()
    pvtexmap.save((sphere, [Material(texture=two_colour_checker(4, 8))]), tmp_path / "s.glb")
    main(["--quiet", "convert", str(tmp_path / "s.glb"), str(tmp_path / "ok.glb"),
          "--max-pixels", str(32 * 32)])
    with pytest.raises(SystemExit) as exit_code:
        main(["--quiet", "convert", str(tmp_path / "s.glb"), str(tmp_path / "no.glb"),
              "--max-pixels", str(32 * 32 - 1)])
    assert exit_code.value.code == 2
    message = capsys.readouterr().err
    assert message.startswith("pvtexmap: cannot read") and message.count("\n") == 1
    assert "more than the limit of 1,023; pass a larger --max-pixels for an image you trust" \
        in message and "max_pixels=" not in message, message
    assert not (tmp_path / "no.glb").exists()


def test_a_multiblock_file_that_names_others_needs_allow_outside(tmp_path, capsys):
    (tmp_path / "pieces").mkdir()
    blocks = pv.MultiBlock([pv.Sphere()])
    blocks.save(tmp_path / "pieces" / "scene.vtm")
    with pytest.raises(SystemExit) as info:
        main(["convert", str(tmp_path / "pieces" / "scene.vtm"), str(tmp_path / "out.vtp")])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "a .vtm file names other files, which may lie anywhere; pass --allow-outside" in err
    assert not (tmp_path / "out.vtp").exists()
    main(["--quiet", "convert", str(tmp_path / "pieces" / "scene.vtm"),
          str(tmp_path / "out.vtp"), "--allow-outside"])
    assert pv.read(tmp_path / "out.vtp").n_cells == pv.Sphere().n_cells
