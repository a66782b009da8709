"""Registration of the accessor, the command line, progress reporting."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import cli
from pvtexmap.accessor import TexmapAccessor


def test_entry_point_without_import(run_python):
    code = (
        "import sys, pyvista as pv\n"
        "mesh = pv.Sphere().texmap.spherical()\n"
        "assert 'pvtexmap' in sys.modules\n"
        "print(mesh.active_texture_coordinates.shape[1])\n"
    )
    # the plugin module is not imported before the first access
    assert run_python("import sys, pyvista; print('pvtexmap' in sys.modules)") == "False"
    assert run_python(code) == "2"


def test_accessor_registered_on_every_dataset_and_multiblock():
    names = {(r.name, r.target) for r in pv.registered_accessors()}
    assert ("texmap", pv.DataObject) in names
    assert isinstance(pv.Sphere().texmap, TexmapAccessor)
    assert isinstance(pv.ImageData().texmap, TexmapAccessor)
    assert isinstance(pv.MultiBlock().texmap, TexmapAccessor)


def test_progress_bar_option(capsys):
    out = pv.Sphere().texmap.spherical(progress_bar=True)
    assert out.active_texture_coordinates is not None
    assert "spherical" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, method, kwargs",
    [
        (["spherical", "--up", "0", "0", "1"], "spherical", {"up": (0, 0, 1)}),
        (["spherical", "--no-split-seams"], "spherical", {"split_seams": False}),
        (["planar"], "planar", {}),
        (["cylindrical", "--axis", "1", "0", "0"], "cylindrical", {"axis": (1, 0, 0)}),
        (["cube", "--layout", "faces"], "cube", {"layout": "faces"}),
        (["atlas", "-o", "padding=2"], "atlas", {"padding": 2}),
    ],
)
def test_cli_round_trip(mesh_file, tmp_path, capsys, args, method, kwargs):
    out_path = tmp_path / "out.vtp"
    cli.main(["map", args[0], str(mesh_file), str(out_path), *args[1:]])
    assert f"wrote {out_path}" in capsys.readouterr().out
    got = pv.read(out_path)
    want = getattr(pv.read(mesh_file).texmap, method)(**kwargs)
    np.testing.assert_array_equal(got.faces, want.faces)
    np.testing.assert_allclose(got.active_texture_coordinates, want.active_texture_coordinates)


def test_cli_errors(mesh_file, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["map", "spherical", str(mesh_file), str(tmp_path / "o.vtp"),
                  "--up", "0", "0", "0"])
    assert exit_info.value.code == 2
    assert "up must be a non-zero direction" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["map", "planar", str(tmp_path / "missing.vtp"), str(tmp_path / "o.vtp")])
    assert "missing.vtp" in capsys.readouterr().err


def test_cli_volume_mesh_uses_surface(tmp_path, capsys):
    path = tmp_path / "grid.vtu"
    pv.ImageData(dimensions=(4, 4, 4)).cast_to_unstructured_grid().save(path)
    cli.main(["map", "cube", str(path), str(tmp_path / "o.vtp")])
    assert "extract_surface()" in capsys.readouterr().err
    assert pv.read(tmp_path / "o.vtp").active_texture_coordinates is not None


def test_cli_script_demo(run_python, tmp_path):
    out = run_python("-m", "pvtexmap", "demo", "--out", str(tmp_path))
    written = [line.split(" ", 1)[1] for line in out.splitlines() if line.startswith("wrote ")]
    assert len(written) >= 4
    for path in written:
        image = pv.read(path)
        assert np.ptp(image.point_data.active_scalars) > 0  # not a blank picture
