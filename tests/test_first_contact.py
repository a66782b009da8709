"""What a new user meets first: warnings that catch mix-ups, the command line's output."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
import pyvista as pv
from pyvista import examples

from pvtexmap import NotANormalMapWarning, cli, decode_normal_map
from pvtexmap.imagedata import read_image
from pvtexmap.plotting import add_normal_mapped_mesh, plot_normal_map
from pvtexmap.textures import bricks_normal_map, bumps_normal_map, checker


@pytest.fixture(scope="module")
def globe_photo():
    return read_image(examples.load_globe_texture())  # PyVista's bundled Earth picture


def test_a_colour_photo_as_a_normal_map_warns(globe_photo):
    with pytest.warns(NotANormalMapWarning, match="point.* into the surface"):
        decode_normal_map(globe_photo)
    sphere = pv.Sphere(theta_resolution=30, phi_resolution=20).texmap.spherical(up="z")
    with pytest.warns(NotANormalMapWarning, match="light blue-violet"):
        sphere.texmap.apply_normal_map(globe_photo)
    with pytest.warns(NotANormalMapWarning, match="blue is not its strongest channel"):
        decode_normal_map(np.dstack([np.full((8, 8), 250), np.full((8, 8), 140),
                                     np.full((8, 8), 200)]).astype(np.uint8))


@pytest.mark.parametrize("image", [bumps_normal_map(256, 128), bricks_normal_map(128, 64),
                                   bumps_normal_map(64, 64, dtype=np.uint16, depth=-0.5),
                                   np.full((4, 4, 3), (0.5, 0.5, 1.0), np.float32)],
                         ids=["bumps", "bricks", "dimples16", "flat-float"])
def test_a_real_normal_map_does_not_warn(image):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        decode_normal_map(image)


def test_refdata_normal_map_does_not_warn(refdata):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        decode_normal_map(read_image(
            refdata / "NormalTangentMirrorTest" / "NormalTangentTest_Normal.png"))


def test_plot_normal_map_computes_missing_tangents():
    plane = pv.Plane(i_resolution=6, j_resolution=6).triangulate().texmap.planar()
    assert plane.GetPointData().GetTangents() is None
    pl = plot_normal_map(plane, bumps_normal_map(32, 32, bumps=2), show=False)
    assert len(pl.renderers) == 2 and all(len(r.actors) for r in pl.renderers)
    pl.close()
    pl = pv.Plotter()
    actor = add_normal_mapped_mesh(pl, plane, bumps_normal_map(32, 32, bumps=2))
    assert actor.GetMapper().GetInput().GetPointData().GetTangents() is not None
    pl.close()
    assert plane.GetPointData().GetTangents() is None  # the input is not changed


def test_multiblock_plots_every_block():
    blocks = pv.MultiBlock([pv.Sphere().texmap.spherical(up="z"),
                            pv.Cube().triangulate().texmap.cube()])
    pl = blocks.texmap.plot_uv(show=False)
    single = pv.Sphere().texmap.spherical(up="z").texmap.plot_uv(show=False)
    assert len(pl.renderer.actors) > len(single.renderer.actors)
    pl.close()
    single.close()


def test_progress_bar_ends_at_100_percent_without_stray_commas(mesh_file, tmp_path, capsys):
    cli.main(["map", "spherical", str(mesh_file), str(tmp_path / "o.vtp"), "--up", "z"])
    err = capsys.readouterr().err
    final = err.replace("\r", "\n").strip().splitlines()[-1]
    assert "spherical: done 100%" in final
    assert ", " not in err


@pytest.mark.parametrize("where", ["first", "last"])
def test_quiet_shows_no_progress_bar(mesh_file, tmp_path, capsys, where):
    args = ["map", "cube", str(mesh_file), str(tmp_path / "o.vtp")]
    cli.main(["--quiet", *args] if where == "first" else [*args, "--quiet"])
    out, err = capsys.readouterr()
    assert err == "" and "wrote" in out
    cli.main(args)  # the flag does not stick
    assert "%" in capsys.readouterr().err


def test_errors_give_command_line_advice(mesh_file, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["tangents", str(mesh_file), str(tmp_path / "o.vtp")])
    err = capsys.readouterr().err
    assert info.value.code == 2
    assert "run `pvtexmap map spherical IN OUT`" in err and "mesh.texmap" not in err
    with pytest.raises(SystemExit):
        cli.main(["map", "spherical", str(mesh_file), str(tmp_path / "o.vtp"), "--up", "w"])
    assert "error: --up takes an axis name (x, y, z, -x, -y, -z) or three numbers, got 'w'" \
        in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["map", "cylindrical", str(mesh_file), str(tmp_path / "o.vtp"),
                  "--up", "1", "2"])
    assert "--up takes an axis name" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["map", "planar", str(mesh_file), str(tmp_path / "o.vtp"),
                  "--origin", "0", "0", "0"])
    assert "give all of --origin, --point-u and --point-v" in capsys.readouterr().err


def test_axis_names_seam_and_name_on_the_command_line(mesh_file, tmp_path):
    out = tmp_path / "o.vtp"
    cli.main(["--quiet", "map", "spherical", str(mesh_file), str(out), "--up=-z", "--seam", "90",
              "--name", "Globe UV"])
    got = pv.read(out)
    want = pv.read(mesh_file).texmap.spherical(up=(0, 0, -1), seam=90, name="Globe UV")
    assert got.point_data.active_texture_coordinates_name == "Globe UV"
    np.testing.assert_array_equal(got["Globe UV"], want["Globe UV"])


def test_sample_on_the_command_line(mesh_file, tmp_path):
    from PIL import Image

    mapped, image, out = tmp_path / "m.vtp", tmp_path / "c.png", tmp_path / "o.vtp"
    pv.read(mesh_file).texmap.spherical().save(mapped)
    Image.fromarray(checker(64, 32)).save(image)
    cli.main(["--quiet", "sample", str(mapped), str(image), str(out), "--method", "nearest"])
    np.testing.assert_array_equal(pv.read(out)["Texture Colors"],
                                  pv.read(mapped).texmap.sample(checker(64, 32),
                                                                method="nearest")["Texture Colors"])


@pytest.mark.parametrize("command", [["demo", "--out", "{tmp}"],
                                     ["map", "spherical", "{mesh}", "{tmp}/o.vtp", "--up", "z"]],
                         ids=["demo", "map"])
def test_headless_runs_print_no_vtk_warning(run_python, mesh_file, tmp_path, command):
    args = [a.format(tmp=tmp_path, mesh=mesh_file) for a in command]
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY",
                                                            "VTK_DEFAULT_OPENGL_WINDOW")}
    code = ("import sys, os\n"
            f"os.environ.clear(); os.environ.update({env!r})\n"
            "from pvtexmap.cli import main\n"
            f"main({args!r})\n")
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            cwd=tmp_path, env=env, check=False)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "WARN" not in result.stderr and "X server" not in result.stderr
