"""Registration of the accessor, the command line, progress reporting; the VTK filters' setters,
ports, outputs, reports and docs, as the operation table makes them."""

from __future__ import annotations

import threading
import time
import warnings

import numpy as np
import pytest
import pyvista as pv
from helpers import vtk_messages, vtk_quiet
from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkCommonExecutionModel import (vtkAlgorithm, vtkStreamingDemandDrivenPipeline,
                                                 vtkTrivialProducer)

from pvtexmap import cli, filters, ops
from pvtexmap.accessor import TexmapAccessor
from pvtexmap.imagedata import read_image
from pvtexmap.operations import OPERATIONS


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
        (["cylindrical", "--up", "1", "0", "0"], "cylindrical", {"up": (1, 0, 0)}),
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


def test_cli_script_demo(run_python, tmp_path):
    out = run_python("-m", "pvtexmap", "demo", "--out", str(tmp_path))
    written = [line.split(" ", 1)[1] for line in out.splitlines() if line.startswith("wrote ")]
    assert len(written) >= 4
    for path in written:
        image = pv.read(path)
        assert np.ptp(image.point_data.active_scalars) > 0  # not a blank picture


# --- the VTK filters, made from the operation table ---------------------------------------


@pytest.fixture
def recorded(monkeypatch):
    """``recorded(name, result)`` puts a recorder in place of ``pvtexmap.ops.<name>``: it
    keeps the keywords of each call and returns ``result`` (None: the mesh itself)."""
    calls = []

    def record(name, result=None, warn=None):
        def recording(mesh, **kwargs):
            calls.append(kwargs)
            if warn is not None:
                warnings.warn(warn, UserWarning, stacklevel=2)
            return mesh if result is None else result

        monkeypatch.setattr(ops, name, recording)
        return calls

    return record


def _changes(alg, setter, *args):
    """Whether ``alg.<setter>(*args)`` marked the filter modified."""
    before = alg.GetMTime()
    getattr(alg, setter)(*args)
    return alg.GetMTime() > before


def test_a_setter_marks_the_filter_modified_only_when_the_value_changes():
    alg = filters.TextureMapToSphere()
    assert _changes(alg, "SetCenter", 1, 2, 3) and alg.GetCenter() == (1, 2, 3)
    assert not _changes(alg, "SetCenter", (1, 2, 3))
    assert not _changes(alg, "SetCenter", [1.0, 2.0, 3.0])
    assert _changes(alg, "SetCenter", None) and alg.GetCenter() is None
    assert _changes(alg, "SplitSeamsOff") and not _changes(alg, "SetSplitSeams", False)
    assert _changes(alg, "SplitSeamsOn") and alg.GetSplitSeams() is True
    centre = np.array([0.0, 0.0, 1.0])
    assert _changes(alg, "SetCenter", centre) and not _changes(alg, "SetCenter", centre)
    assert _changes(alg, "SetCenter", centre.copy())  # an array by identity: it may have changed


def test_vector_and_pair_setters_take_numbers_a_sequence_a_name_or_none():
    alg = filters.TextureMapToCylinder()
    alg.SetUp("z")
    assert alg.GetUp() == "z"
    alg.SetUp(1, 0, 0)
    assert alg.GetUp() == (1, 0, 0)
    alg.SetHeightRange(-1, 2)
    assert alg.GetHeightRange() == (-1, 2)
    alg.SetHeightRange([0, 1])
    assert alg.GetHeightRange() == (0, 1)
    bake = filters.BakeArrays()
    bake.SetSize(256)
    assert bake.GetSize() == 256
    bake.SetSize(256, 128)
    assert bake.GetSize() == (256, 128)
    bake.SetClim(0.5, 2)
    assert bake.GetClim() == (0.5, 2)


def test_the_options_set_are_the_operations_keywords(recorded):
    calls = recorded("cylindrical")
    alg = filters.TextureMapToCylinder()
    alg.SetInputData(pv.Sphere())
    alg.SetUp("x")
    alg.SetHeightRange(0, 1)
    alg.SplitSeamsOff()
    alg.Update()
    (kwargs,) = calls
    progress = kwargs.pop("progress")
    assert kwargs == {"center": None, "up": "x", "seam": 0.0, "split_seams": False,
                      "height_range": (0, 1), "name": "Texture Coordinates"}
    progress(0.25, "mapping")
    assert alg.GetProgress() == 0.25


def test_a_mapping_option_passes_its_keywords_through(recorded):
    calls = recorded("atlas")
    alg = filters.TextureMapToAtlas()
    alg.SetInputData(pv.Sphere())
    alg.Update()
    alg.SetOptions({"padding": 2, "resolution": 64})
    alg.Update()
    plain, given = ({k: v for k, v in call.items() if k != "progress"} for call in calls)
    assert plain == {"method": "xatlas", "repair": False, "unmirror": True,
                     "name": "Texture Coordinates"}
    assert given == {**plain, "padding": 2, "resolution": 64}


def test_a_second_mesh_is_input_port_1_optional_where_the_table_says(recorded):
    for cls, optional in ((filters.BakeArrays, 1), (filters.BakeNormalMap, 0),
                          (filters.TransferTexture, 0)):
        alg = cls()
        assert alg.GetNumberOfInputPorts() == 2
        info = alg.GetInputPortInformation(1)
        assert info.Get(vtkAlgorithm.INPUT_IS_OPTIONAL()) == optional, cls
    assert filters.BakeViews().GetNumberOfInputPorts() == 1
    assert filters.TexturedMeshWriter().GetNumberOfOutputPorts() == 0
    calls = recorded("bake", ({"x": np.zeros((2, 3))}, np.ones((2, 3), np.uint8)))
    alg = filters.BakeArrays()
    alg.SetInputData(pv.Plane().texmap.planar())
    alg.SetSize(3, 2)
    alg.Update()
    source = pv.Sphere(theta_resolution=5, phi_resolution=5)
    producer = vtkTrivialProducer()
    producer.SetOutput(source)
    alg.SetSourceConnection(producer.GetOutputPort())
    alg.Update()
    assert calls[0]["source"] is None
    assert calls[1]["source"].GetNumberOfPoints() == source.n_points


def test_a_required_option_left_unset_is_an_error_that_says_what_to_call():
    alg = filters.SampleTexture()
    alg.SetInputData(pv.Sphere().texmap.spherical())
    errors = vtk_messages(alg)
    with vtk_quiet():
        alg.Update()
    assert errors == ["SampleTexture: no texture: call SetTexture(texture) first"]
    assert alg.GetOutput().GetNumberOfPoints() == 0


def test_a_bakes_images_are_named_by_its_products(recorded):
    images = {"x": np.arange(6.0).reshape(2, 3), "y": np.full((2, 3), 7.0)}
    mask = np.array([[1, 0, 1], [0, 1, 0]], np.uint8)
    recorded("bake", (images, mask))
    recorded("bake_normal_map", (np.full((2, 3, 3), 128, np.uint8), mask))
    for cls, names in ((filters.BakeArrays, ["x", "y"]), (filters.BakeNormalMap, ["Normal Map"])):
        alg = cls()
        alg.SetInputData(pv.Plane().texmap.planar())
        if cls is filters.BakeNormalMap:
            alg.SetHighData(pv.Sphere())
        alg.SetSize(3, 2)
        alg.Update()
        out = alg.GetOutput()
        assert out.GetDimensions() == (3, 2, 1)
        assert out.GetPointData().GetScalars().GetName() == names[0]
        arrays = [out.GetPointData().GetArrayName(i)
                  for i in range(out.GetPointData().GetNumberOfArrays())]
        assert arrays == [*names, "Bake Mask"]
        stored = pv.wrap(out).point_data["Bake Mask"].reshape(2, 3)[::-1]  # row 0 at the bottom
        np.testing.assert_array_equal(stored, mask)
        np.testing.assert_array_equal(read_image(out)[..., 0],
                                      images["x"] if names == ["x", "y"] else 128)
        # the image's texels in texture space before it is made, as VTK's image sources say
        info = alg.GetOutputInformation(0)
        assert info.Get(vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT()) == (0, 2, 0, 1, 0, 0)
        assert info.Get(vtkDataObject.SPACING()) == (1 / 3, 0.5, 1.0)
        assert info.Get(vtkDataObject.ORIGIN()) == (0.5 / 3, 0.25, 0.0)
    errors = vtk_messages(alg)
    alg.SetSize(0)
    with vtk_quiet():
        alg.Update()
    assert len(errors) == 1 and "size must be between 1 and" in errors[0]


def test_an_operations_warnings_are_vtk_warnings(recorded):
    recorded("normals", warn="the normals are made up")
    alg = filters.ComputeNormals()
    mesh = pv.Sphere()
    alg.SetInputData(mesh)
    warned = vtk_messages(alg, "WarningEvent")
    with vtk_quiet(), warnings.catch_warnings():
        warnings.simplefilter("error")  # none escapes as a Python warning
        alg.Update()
    assert warned == ["ComputeNormals: the normals are made up"]
    assert alg.GetOutput().GetNumberOfPoints() == mesh.n_points


@pytest.mark.parametrize("entry", OPERATIONS, ids=lambda entry: entry.vtk)
def test_a_filters_docstring_is_its_entrys(entry):
    doc = getattr(filters, entry.vtk).__doc__
    assert doc.startswith(entry.summary + "\n")
    assert f"``mesh.texmap.{entry.accessor}``" in doc
    section = doc.split("\nParameters\n----------\n")[-1]
    assert (section != doc) == bool(entry.offered("vtk"))  # a section when there are options
    for option in entry.offered("vtk"):
        head, text = option.numpydoc().split("\n", 1)
        assert f"{option.camel}{head[len(option.name):]}\n{text}" in section
    if entry.parallel.why:
        assert " ".join(entry.parallel.why.split()) in " ".join(doc.split())
    # as numpydoc (the docs) reads it: the options and nothing else as parameters
    docscrape = pytest.importorskip("numpydoc.docscrape")
    parsed = docscrape.NumpyDocString(doc)["Parameters"]
    assert [p.name for p in parsed] == [option.camel for option in entry.offered("vtk")]


def test_a_new_operation_of_the_table_is_a_filter_without_a_line_in_filters(monkeypatch):
    from pvtexmap import operations
    from pvtexmap.filters._base import made

    entry = operations.Operation(
        "uv_bounds", "The bounds of the texture coordinates.", "unwrap", vtk="UVBounds",
        options=(operations.Option("margin", "number", 0.0, "Added on every side."),
                 operations.TCOORDS_READ))
    monkeypatch.setattr(operations, "OPERATIONS", (*operations.OPERATIONS, entry))
    monkeypatch.setitem(operations.BY_NAME, entry.name, entry)
    calls = []
    monkeypatch.setattr(ops, "uv_bounds", lambda mesh, **kwargs: calls.append(kwargs) or mesh,
                        raising=False)
    namespace = {"__name__": "pvtexmap.filters.unwrap"}  # the topic module, made again
    assert "UVBounds" in made(namespace)
    alg = namespace["UVBounds"]()
    assert alg._entry is entry and alg.GetMargin() == 0.0
    assert namespace["UVBounds"].SetMargin.__doc__ == "Added on every side."
    alg.SetMargin(0.5)
    alg.SetInputData(pv.Sphere())
    alg.Update()
    assert [{k: v for k, v in call.items() if k != "progress"} for call in calls] == [
        {"margin": 0.5, "tcoords": None}]
    assert alg.GetOutput().GetNumberOfPoints() == pv.Sphere().n_points


def test_filters_in_threads_each_report_their_own_warnings(monkeypatch):
    # recording warnings swaps process-wide state: two at once would mix them up
    def slowly_warning(mesh, **kwargs):
        time.sleep(0.2)  # the other thread's filter runs meanwhile
        warnings.warn(f"{mesh.GetNumberOfPoints()} points", UserWarning, stacklevel=2)
        return mesh

    monkeypatch.setattr(ops, "normals", slowly_warning)
    before = list(warnings.filters)
    warned = {}

    def run(resolution):
        alg = filters.ComputeNormals()
        alg.SetInputData(pv.Sphere(theta_resolution=resolution))
        warned[resolution] = vtk_messages(alg, "WarningEvent")
        alg.Update()

    threads = [threading.Thread(target=run, args=(resolution,)) for resolution in (8, 10)]
    with vtk_quiet():
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    assert warned == {8: ["ComputeNormals: 226 points"], 10: ["ComputeNormals: 282 points"]}
    assert warnings.filters == before
