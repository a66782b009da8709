"""The command line made from the operation table: its help, its values, its messages,
its warnings and its progress bar, as a new user meets them."""

from __future__ import annotations

import io
import sys

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import cli
from pvtexmap._checks import OptionError, as_count
from pvtexmap._progress import ProgressBar, say
from pvtexmap.operations import OPERATIONS


def help_text(capsys, *words):
    cli.main([*words, "--help"])
    return capsys.readouterr().out


@pytest.mark.parametrize("entry", OPERATIONS, ids=[e.name for e in OPERATIONS])
def test_every_operation_is_a_command_with_its_options_and_no_noise(capsys, monkeypatch,
                                                                    entry):
    monkeypatch.setenv("COLUMNS", "400")  # one line per option: the help is not wrapped
    text = help_text(capsys, *entry.cli)
    assert entry.summary in text
    usage = text.splitlines()[0]
    assert usage.startswith(f"Usage: pvtexmap {' '.join(entry.cli)} [OPTIONS] INPUT")
    assert "[ARGS]" not in usage and "--empty" not in text and "('" not in text
    for option in entry.offered("cli"):
        if option.kind in ("camera", "views"):
            continue  # the project and bake views hooks take them as files
        shown = option.name.upper() if option.positional and option.required else option.flag
        line = next(line for line in text.splitlines() if line.startswith("│")
                    and f" {shown} " in line)
        assert option.described("Default")[:40] in line, (shown, line)
        if option.kind == "flag":
            assert f"--no-{option.flag[2:]}" in line


def test_defaults_show_as_typed_and_bake_names_its_subcommands(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "400")
    spherical = help_text(capsys, "map", "spherical")
    assert "[default: 0 1 0]" in spherical and "--up AXIS|X Y Z" in spherical
    assert "--size W [H]" in help_text(capsys, "bake", "arrays")
    bake = help_text(capsys, "bake")
    assert ("normal-map, arrays, transfer-texture, ao, thickness, curvature, height, position, "
            "ids, normal-map-from-height, views") in bake
    atlas = help_text(capsys, "map", "atlas")
    assert "-o NAME=VALUE" in atlas and "max_chart_area" in atlas and "rotate_charts" in atlas
    assert "Usage: pvtexmap distortion [OPTIONS] INPUT [OUTPUT]" in help_text(capsys,
                                                                              "distortion")
    show = help_text(capsys, "show")  # hand-written, and as clean
    assert "--input" not in show and "[default: 1024 768]" in show and "--up AXIS|X Y Z" in show


def test_help_imports_no_vtk(run_python):
    result = run_python("import sys\nfrom pvtexmap.cli import main\nmain(['--help'])\n"
                        "main(['map', 'spherical', '--help'])\n"
                        "print(sorted(m for m in sys.modules if m.startswith(('vtk', 'pyvista'))))")
    result = result.splitlines()[-1]
    assert result.strip() == "[]", result


def test_up_minus_z_negative_numbers_and_size_w_h(mesh_file, tmp_path, monkeypatch):
    from pvtexmap import ops

    calls = []
    real = ops.cylindrical

    def recorder(mesh, **keywords):
        calls.append(keywords)
        return real(mesh, **keywords)

    monkeypatch.setattr(ops, "cylindrical", recorder)
    cli.main(["--quiet", "map", "cylindrical", str(mesh_file), str(tmp_path / "a.vtp"),
              "--up", "-z", "--seam", "-90", "--center", "-0.1", "0", "0",
              "--height-range", "-1", "1"])
    cli.main(["--quiet", "map", "cylindrical", str(mesh_file), str(tmp_path / "b.vtp"),
              "--up", "0", "0", "-1"])
    assert calls[0]["up"] == "-z" and calls[0]["seam"] == -90.0
    assert calls[0]["center"] == (-0.1, 0.0, 0.0) and calls[0]["height_range"] == (-1.0, 1.0)
    assert calls[1]["up"] == (0.0, 0.0, -1.0)
    np.testing.assert_array_equal(pv.read(tmp_path / "b.vtp").active_texture_coordinates,
                                  pv.read(mesh_file).texmap.cylindrical(
                                      up=(0, 0, -1)).active_texture_coordinates)
    sizes = []
    monkeypatch.setattr(ops, "distortion", lambda mesh, **k: sizes.append(k["size"]) or mesh)
    for words in (["--size", "64"], ["--size", "64", "32"]):
        mapped = tmp_path / "m.vtp"
        pv.read(mesh_file).texmap.spherical().save(mapped)
        cli.main(["--quiet", "distortion", str(mapped), str(tmp_path / "d.vtp"), *words])
    assert sizes == [64, (64, 32)]


def test_called_with_no_options_the_table_defaults_are_passed(mesh_file, tmp_path,
                                                              monkeypatch):
    from pvtexmap import ops

    for name in ("spherical", "cube", "planar", "tangents"):
        entry = next(e for e in OPERATIONS if e.name == name)
        seen = []
        monkeypatch.setattr(ops, name, lambda mesh, seen=seen, **k: seen.append(k) or mesh)
        cli.main(["--quiet", *entry.cli, str(mesh_file), str(tmp_path / "o.vtp")])
        assert seen == [{**entry.defaults("cli"), "progress": None}], name


def test_messages_name_options_as_the_command_takes_them(mesh_file, tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "tangents", str(mesh_file), str(tmp_path / "o.vtp")])
    err = capsys.readouterr().err
    assert err == ("pvtexmap: error: mesh has no texture coordinates; run `pvtexmap map "
                   "spherical IN OUT` (or planar, cylindrical, cube, atlas) first\n")
    mapped = tmp_path / "m.vtp"
    pv.read(mesh_file).texmap.spherical().save(mapped)
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "bake", "arrays", str(mapped), str(tmp_path / "x.png"),
                  "--arrays", "Normals", "--padding", "999999"])
    err = capsys.readouterr().err
    assert "error: --padding must be between" in err and "option" not in err
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "map", "planar", str(mesh_file), str(tmp_path / "o.vtp"),
                  "--origin", "0", "0", "0"])
    assert "give all of --origin, --point-u and --point-v" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "map", "atlas", str(mesh_file), str(tmp_path / "o.vtp"),
                  "-o", "padding=2.5"])
    assert "atlas option padding must be an int, got 2.5" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "map", "spherical", str(mesh_file), str(tmp_path / "o.vtp"),
                  "--up", "1", "2"])
    assert "--up takes an axis name (x, y, z, -x, -y, -z) or three numbers, got '1 2'" in \
        capsys.readouterr().err


def test_the_same_error_in_python_terms():
    with pytest.raises(TypeError) as info:
        as_count(2.5, "padding", low=0, high=4)
    assert str(info.value) == "padding must be an int, got 2.5"
    assert info.value.said(lambda name: "--" + name, "cli") == "--padding must be an int, got 2.5"
    error = OptionError("{option} is too big", "max_distance", advice="memory")
    assert str(error) == "max_distance is too big; pass check_memory=False to go ahead anyway"
    assert error.said(lambda name: "--max-distance", "cli") == (
        "--max-distance is too big; pass --no-check-memory to go ahead anyway")


def test_a_volume_mesh_is_refused_as_in_python(tmp_path, capsys):
    grid = pv.Sphere().cast_to_unstructured_grid()
    grid.save(tmp_path / "grid.vtu")
    with pytest.raises(TypeError, match="surface meshes.*extract_surface"):
        grid.texmap.spherical()
    with pytest.raises(SystemExit) as info:
        cli.main(["--quiet", "map", "spherical", str(tmp_path / "grid.vtu"),
                  str(tmp_path / "o.vtp")])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "got UnstructuredGrid; save its surface to a .vtp file first" in err
    assert not (tmp_path / "o.vtp").exists()


def test_a_warning_is_one_line_without_a_source_path(tmp_path, capsys):
    from pyvista import examples

    from pvtexmap.imagedata import read_image, write_image

    globe = pv.Sphere(theta_resolution=30, phi_resolution=20).texmap.spherical(up="z")
    globe.save(tmp_path / "globe.vtp")
    write_image(read_image(examples.load_globe_texture()), tmp_path / "photo.png")
    cli.main(["apply-normal-map", str(tmp_path / "globe.vtp"), str(tmp_path / "photo.png"),
              str(tmp_path / "o.vtp")])
    err = capsys.readouterr().err
    lines = [line for line in err.replace("\r", "\n").splitlines() if "warning" in line]
    assert len(lines) == 1 and lines[0].startswith("pvtexmap: warning: "), err
    assert "NotANormalMapWarning" not in err and ".py:" not in err


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_the_progress_bar_shows_the_seconds_moving_and_lines_above_it(monkeypatch):
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    clock = FakeClock()
    with ProgressBar("atlas", interval=0.01, clock=clock) as bar:
        bar(0.0, "computing charts")
        clock.now += 14.0
        for _ in range(200):  # the timer thread redraws with no report from the work
            if "14 s" in stream.getvalue():
                break
            import time
            time.sleep(0.01)
        say("pvtexmap: warning: something")
    drawn = stream.getvalue().replace("\r", "\n")
    assert "atlas: computing charts   0%" in drawn and "| 0 s" in drawn and "| 14 s" in drawn
    assert "\npvtexmap: warning: something\n" in drawn
    assert drawn.rstrip().splitlines()[-1].startswith("atlas: done 100%|")


def test_a_failed_stage_clears_the_bar_so_the_error_has_its_own_line(monkeypatch):
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    with pytest.raises(ValueError), ProgressBar("bake", interval=10):
        raise ValueError("no")
    assert stream.getvalue().endswith("\r")  # cleared, the cursor at the line's start


def test_convert_scalars_without_a_cmap_are_coloured_as_python_colours_them(tmp_path,
                                                                           monkeypatch):
    import pvtexmap

    # viridis on every front end, whatever PyVista's theme says
    monkeypatch.setattr(pv.global_theme, "cmap", "gray")
    hills = pv.Plane(i_resolution=8, j_resolution=8).triangulate().elevation()
    hills.save(tmp_path / "hills.vtp")
    cli.main(["--quiet", "convert", str(tmp_path / "hills.vtp"), str(tmp_path / "cli.glb"),
              "--scalars", "Elevation"])
    hills.texmap.save(tmp_path / "python.glb", scalars="Elevation")
    (shown,), (wanted,) = (pvtexmap.read(tmp_path / name).materials
                           for name in ("cli.glb", "python.glb"))
    np.testing.assert_array_equal(shown.texture, wanted.texture)
    viridis = pvtexmap.imagedata.color_table("viridis")
    np.testing.assert_array_equal(shown.texture[0, :, :3], viridis[:, :3])


def test_bake_arrays_refuses_a_second_array_rather_than_drop_it(mesh_file, tmp_path, capsys):
    mapped = tmp_path / "m.vtp"
    mesh = pv.read(mesh_file).texmap.spherical()
    mesh["x"], mesh["y"] = mesh.points[:, 0], mesh.points[:, 1]
    mesh.save(mapped)
    with pytest.raises(SystemExit) as info:
        cli.main(["--quiet", "bake", "arrays", str(mapped), str(tmp_path / "x.png"),
                  "--arrays", "x", "--arrays", "y", "--size", "16"])
    assert info.value.code == 2 and not (tmp_path / "x.png").exists()
    assert capsys.readouterr().err == ("pvtexmap: error: a PNG holds one image: give one "
                                       "--arrays (got x, y), and run the command once per "
                                       "array\n")


def test_convert_with_another_uv_set_keeps_the_files_textures(tmp_path):
    import pvtexmap
    from pvtexmap.textures import checker

    image = checker(16, 8)
    mesh = pv.Sphere(theta_resolution=8, phi_resolution=6).texmap.spherical()
    mesh.texmap.save(tmp_path / "in.glb", texture=image)
    cli.main(["--quiet", "convert", str(tmp_path / "in.glb"), str(tmp_path / "out.glb"),
              "--tcoords", "Texture Coordinates"])
    (material,) = pvtexmap.read(tmp_path / "out.glb").materials
    np.testing.assert_array_equal(material.texture, image)


def test_a_parsing_mistake_is_one_line_in_command_line_terms(mesh_file, tmp_path, capsys):
    out = str(tmp_path / "o.vtp")
    for words, said in (
            (["map", "spherical", str(mesh_file), out, "--seem", "10"],
             "Unknown option: --seem. Did you mean --seam?"),
            (["map", "spherical", str(mesh_file), out, "--seam", "abc"],
             'Invalid value for --seam: unable to convert "abc" into float.'),
            (["map", "cube", str(mesh_file), out, "--layout", "bogus"],
             'Invalid value "bogus" for --layout. Choose from: "cross", "faces".'),
            (["map", "spherical", str(mesh_file)],
             'Command "map spherical" parameter OUTPUT requires an argument.')):
        with pytest.raises(SystemExit) as info:
            cli.main(["--quiet", *words])
        assert info.value.code == 2
        assert capsys.readouterr().err == f"pvtexmap: error: {said}\n", words


def test_a_count_or_size_that_is_not_whole_is_refused_not_rounded(mesh_file, tmp_path,
                                                                   capsys):
    mapped = tmp_path / "m.vtp"
    pv.read(mesh_file).texmap.spherical().save(mapped)
    bake = ["--quiet", "bake", "arrays", str(mapped), str(tmp_path / "x.png"),
            "--arrays", "Normals"]
    for words, said in ((["--size", "64.5"], '--size: unable to convert "64.5" into int.'),
                        (["--size", "64", "6e1"], '--size: unable to convert "6e1" into int.'),
                        (["--padding", "2.5"], '--padding: unable to convert "2.5" into int.')):
        with pytest.raises(SystemExit):
            cli.main([*bake, *words])
        assert capsys.readouterr().err == f"pvtexmap: error: Invalid value for {said}\n"
    cli.main([*bake, "--size", "8", "+4", "--padding", "0"])
    assert "(8 x 4, 8-bit)" in capsys.readouterr().out


def test_a_direction_is_refused_in_one_wording_and_any_case(mesh_file, tmp_path, capsys,
                                                            monkeypatch):
    from pvtexmap import ops

    for words in (["w"], ["1", "0"], ["1", "0", "a"]):
        with pytest.raises(SystemExit):
            cli.main(["--quiet", "map", "spherical", str(mesh_file), str(tmp_path / "o.vtp"),
                      "--up", *words])
        assert capsys.readouterr().err == (
            "pvtexmap: error: --up takes an axis name (x, y, z, -x, -y, -z) or three numbers, "
            f"got {' '.join(words)!r}\n")
    seen = []
    monkeypatch.setattr(ops, "spherical", lambda mesh, **k: seen.append(k["up"]) or mesh)
    cli.main(["--quiet", "map", "spherical", str(mesh_file), str(tmp_path / "o.vtp"),
              "--up", "-Y"])
    assert seen == ["-Y"]


def test_messages_of_ops_name_the_flags(mesh_file, tmp_path, capsys):
    mapped = tmp_path / "m.vtp"
    pv.read(mesh_file).texmap.spherical().save(mapped)
    bake = ["--quiet", "bake", "arrays", str(mapped), str(tmp_path / "x.png"), "--size", "8"]
    with pytest.raises(SystemExit):
        cli.main(bake)
    assert capsys.readouterr().err == ("pvtexmap: error: the mesh has no active scalars; name "
                                       "the arrays to bake with --arrays\n")
    with pytest.raises(SystemExit):
        cli.main([*bake, "--arrays", "Normals", "--cmap", "viridis"])
    assert capsys.readouterr().err == ("pvtexmap: error: --cmap colours a scalar array, but "
                                       "'Normals' has 3 components; bake it without --cmap\n")


def test_help_says_defaults_as_a_command_line_user_gives_them(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "400")
    for entry in OPERATIONS:
        text = help_text(capsys, *entry.cli)
        assert "None:" not in text and "[default: True]" not in text, entry.cli
        assert "[default: False]" not in text, entry.cli
    cube = help_text(capsys, "map", "cube")
    assert "Centre of the cube. Default: the bounding-box centre." in cube
    atlas = help_text(capsys, "map", "atlas")
    assert "[default: --no-repair]" in atlas and "[default: --unmirror]" in atlas
    own, every = atlas.split("Options of every command")
    assert "--repair" in own and "--quiet" not in own
    assert "--quiet" in every and "--repair" not in every


def test_hand_written_help_breaks_lines_only_at_the_terminals_width(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "400")
    show = help_text(capsys, "show")
    line = next(line for line in show.splitlines() if "--view" in line)
    assert "(xy from +z, xz from -y, yz from +x, as PyVista's view_xy" in line
    assert "-iso, -xy, -xz and -yz look from the other side." in line
    assert ("Another folder the images and buffers an .obj, .gltf or .glb names may come from, "
            "besides its own (repeat for more).") in show
    assert ("A mesh without materials is coloured by --scalars, or by its active scalars (the "
            "colours") in show


def test_a_file_vtk_cannot_read_or_write_is_one_line_without_vtks_log(mesh_file, tmp_path,
                                                                      capfd):
    broken = tmp_path / "broken.vtp"
    broken.write_text("not xml")
    truncated = tmp_path / "truncated.stl"
    truncated.write_text("solid x")
    for words, said in (
            (["map", "spherical", str(broken), str(tmp_path / "o.vtp")],
             f"cannot read {str(broken)!r}: Error parsing XML in stream at line 1, column 0, "
             "byte index 0: syntax error"),
            (["map", "spherical", str(truncated), str(tmp_path / "o.vtp")],
             f"cannot read {str(truncated)!r}: VTK's reader failed on it (a damaged or "
             "truncated file?)"),
            (["map", "spherical", str(mesh_file), str(tmp_path / "o.xyz")],
             f"cannot write {str(tmp_path / 'o.xyz')!r}: Invalid file extension '.xyz' for "
             "data type <class 'pyvista.core.pointset.PolyData'>. Must be one of: ['.ply', ")):
        with pytest.raises(SystemExit):
            cli.main(["--quiet", *words])
        err = capfd.readouterr().err  # PyVista's list of extensions, on the same line
        assert err.startswith(f"pvtexmap: error: {said}") and err.count("\n") == 1, words


def test_an_output_in_no_folder_is_refused_before_the_work(mesh_file, tmp_path, capsys,
                                                           monkeypatch):
    from pvtexmap import ops

    monkeypatch.setattr(ops, "spherical", lambda mesh, **k: pytest.fail("ran"))
    missing = tmp_path / "nowhere"
    for words in (["map", "spherical", str(mesh_file), str(missing / "o.vtp")],
                  ["convert", str(mesh_file), str(missing / "o.glb")],
                  ["show", str(mesh_file), str(missing / "o.png")]):
        with pytest.raises(SystemExit):
            cli.main(["--quiet", *words])
        out = words[-1]
        assert capsys.readouterr().err == (f"pvtexmap: error: cannot write {out!r}: there is "
                                           f"no folder {str(missing)!r}\n")


def test_the_progress_bar_is_titled_with_the_command(mesh_file, tmp_path, capsys):
    mapped = tmp_path / "m.vtp"
    pv.read(mesh_file).texmap.spherical().save(mapped)
    cli.main(["bake", "arrays", str(mapped), str(tmp_path / "x.png"), "--arrays", "Normals",
              "--size", "8"])
    drawn = capsys.readouterr().err.replace("\r", "\n")
    assert "\nbake arrays: done 100%|" in drawn and "bake_arrays" not in drawn
    cli.main(["apply-normal-map", str(mapped), str(tmp_path / "x.png"), str(tmp_path / "o.vtp")])
    drawn = capsys.readouterr().err.replace("\r", "\n")
    assert "\napply-normal-map: done 100%|" in drawn and "apply_normal_map" not in drawn


def test_a_word_too_many_points_to_the_commands_help(mesh_file, tmp_path, capsys):
    for words, said in ((["map", "spherical", str(mesh_file), str(tmp_path / "o.vtp"),
                          "--split-seams", "false"],
                         "unexpected 'false'; `pvtexmap map spherical --help` says what it takes"),
                        (["demo", "a", "b"],
                         "unexpected 'a', 'b'; `pvtexmap demo --help` says what it takes")):
        with pytest.raises(SystemExit):
            cli.main(["--quiet", *words])
        assert capsys.readouterr().err == f"pvtexmap: error: {said}\n"


def test_a_reader_that_stops_reading_gets_no_traceback(mesh_file, tmp_path):
    import subprocess

    mapped = tmp_path / "m.vtp"
    pv.read(mesh_file).texmap.spherical().save(mapped)
    process = subprocess.Popen(  # `pvtexmap distortion m.vtp | true`: nobody reads stdout
        [sys.executable, "-c", "from pvtexmap.cli import main; main()", "--quiet",
         "distortion", str(mapped)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        cwd=tmp_path)  # not the checkout: the installed pvtexmap (a wheel's, in .ci/test-wheel)
    process.stdout.close()
    err = process.stderr.read().decode()
    assert process.wait() == 1 and err == ""


def test_help_has_no_python_spellings(capsys, monkeypatch):
    import re

    monkeypatch.setenv("COLUMNS", "400")
    for entry in OPERATIONS:
        text = help_text(capsys, *entry.cli)
        python = re.findall(r"``|\bFalse\b|\bTrue\b|\bNone\b|\(W, H\)|\w+=\"", text)
        assert python == [], (entry.cli, python)
    up = next(line for line in help_text(capsys, "map", "spherical").splitlines()
              if "--up AXIS|X Y Z" in line)
    assert ("The polar axis: an axis name (x, y, z, -x, -y, -z) or three numbers; pv.Sphere() "
            "has its poles on z. [default: 0 1 0]") in up


def test_a_warning_names_its_option_as_the_command_takes_it(tmp_path, capsys):
    low, high = tmp_path / "low.vtp", tmp_path / "high.vtp"
    pv.Sphere().texmap.spherical(up="z").save(low)
    pv.Sphere(radius=0.3).save(high)  # 0.2 inside: out of reach of --max-distance 0.01
    cli.main(["--quiet", "bake", "normal-map", str(low), str(high), str(tmp_path / "n.png"),
              "--size", "16", "--max-distance", "0.01"])
    err = capsys.readouterr().err
    assert err.startswith("pvtexmap: warning: ") and err.count("\n") == 1
    assert ("texel(s) found no surface of the high mesh within --max-distance 0.01 and hold "
            "the fallback (their mask has TEXEL_MISSED); raise --max-distance or check that "
            "the meshes overlap\n") in err


def test_a_bakes_png_offers_the_dtypes_a_png_holds(capsys, tmp_path):
    shown = " ".join(help_text(capsys, "bake", "normal-map").split())
    assert "[choices: uint8, uint16]" in shown
    with pytest.raises(SystemExit) as stop:
        cli.main(["--quiet", "bake", "normal-map", str(tmp_path / "a.vtp"),
                  str(tmp_path / "b.vtp"), str(tmp_path / "c.png"), "--dtype", "float32"])
    assert stop.value.code == 2
    assert capsys.readouterr().err == ('pvtexmap: error: Invalid value "float32" for --dtype. '
                                       'Choose from: "uint8", "uint16".\n')


def test_an_option_of_an_earlier_pvtexmap_says_its_new_name(mesh_file, tmp_path, capsys):
    out, mesh_file = str(tmp_path / "out"), str(mesh_file)
    for argv, said in ((["map", "cylindrical", mesh_file, out + ".vtp", "--axis", "z"],
                        "--axis; it is now --up"),
                       (["bake", "normal-map", mesh_file, mesh_file, out + ".png", "--bits", "16"],
                        "--bits; it is now --dtype")):
        with pytest.raises(SystemExit) as stop:
            cli.main(["--quiet", *argv])
        assert stop.value.code == 2
        assert capsys.readouterr().err == f"pvtexmap: error: Unknown option: {said}\n"


def test_distortion_without_output_only_prints_the_summary(mesh_file, tmp_path, capsys,
                                                           monkeypatch):
    from pvtexmap import ops

    mapped = tmp_path / "m.vtp"
    pv.read(mesh_file).texmap.spherical().save(mapped)
    calls = []
    monkeypatch.setattr(ops, "distortion", lambda mesh, **k: calls.append(k) or mesh)
    cli.main(["--quiet", "distortion", str(mapped)])
    assert calls == [] and capsys.readouterr().out.startswith("triangles:")
