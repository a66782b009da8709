"""The filters and the ParaView plugin in ParaView's pvbatch, on one rank and on two (MPI).

pvtexmap is built for ParaView's own Python into a folder of its own and put
on ``PYTHONPATH`` (the README's "In ParaView and under MPI"), so pvbatch uses
its own VTK and numpy (Debian's ParaView 5.11: VTK 9.2, numpy 1.24). The
scripts it runs (paraview_pieces.py, paraview_load_plugin.py) write what every
rank got; the tests here compare two ranks with one, and one with this
Python's filters. Everything skips where pvbatch or mpiexec is missing
(``apt-get install paraview python3-paraview`` provides both).
Set ``PVTEXMAP_PARAVIEW_SITE`` to a folder already built that way to skip the
build.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from helpers import angle_deg
from pieces import (FRAME_TOL_DEG, UV_TOL, FirstPieceSource, assert_pieces_equal_whole, cases,
                    corners, differences, meshes, run_filters, triangles)
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

from pvtexmap.names import HANDEDNESS, TCOORDS, TEXTURE_COLORS
from pvtexmap.operations import OPERATIONS, REQUIRED

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent  # the checkout or the unpacked sdist: what ParaView's build is made of
PVBATCH, MPIEXEC = shutil.which("pvbatch"), shutil.which("mpiexec")
TIMEOUT = 600

pytestmark = pytest.mark.skipif(
    PVBATCH is None or MPIEXEC is None,
    reason="needs ParaView's pvbatch and mpiexec (apt-get install paraview python3-paraview)")

CASES = tuple(cases())
SOURCES = ("pieces", "redistributed")


def _mpiexec(ranks):
    command = [MPIEXEC, "-n", str(ranks)]
    version = subprocess.run([MPIEXEC, "--version"], capture_output=True, text=True).stdout
    if "Open MPI" in version or "OpenRTE" in version:
        command.append("--oversubscribe")  # two ranks on a one-core runner
        if os.geteuid() == 0:
            command.append("--allow-run-as-root")  # CI containers run as root
    return command


def _run(command, env, cwd):
    result = subprocess.run(command, capture_output=True, text=True, env=env, cwd=cwd,
                            timeout=TIMEOUT)
    assert result.returncode == 0, (result.stdout[-3000:], result.stderr[-5000:])
    return result.stdout


@pytest.fixture(scope="session")
def paraview_env(tmp_path_factory):
    """The environment pvbatch sees pvtexmap in (built for ParaView's Python once)."""
    site = os.environ.get("PVTEXMAP_PARAVIEW_SITE")
    folder = tmp_path_factory.mktemp("paraview")
    if not site:
        probe = folder / "probe.py"
        probe.write_text("import sys\nprint(sys.prefix, '%d.%d' % sys.version_info[:2])\n")
        prefix, version = _run([PVBATCH, str(probe)], dict(os.environ), folder).split()[-2:]
        python = Path(prefix) / "bin" / f"python{version}"
        if not python.is_file():
            pytest.skip(f"ParaView's Python ({python}) is not there to build pvtexmap with")
        site = folder / "site"
        # its own build folder: the checkout's build/ holds this Python's build
        _run([str(python), "-m", "pip", "install", "-q", "--no-deps", "--target", str(site),
              f"--config-settings=build-dir={folder / 'build'}", str(ROOT), "xatlas"],
             dict(os.environ), folder)
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(TESTS)]),
            "OMP_NUM_THREADS": "1"}  # one thread per rank: the ranks share the cores


def _pvbatch(script, ranks, env, *args):
    command = [PVBATCH] if ranks == 1 else [*_mpiexec(ranks), PVBATCH, "--symmetric"]
    return _run([*command, str(TESTS / script), *map(str, args)], env, TESTS)


@pytest.fixture(scope="session")
def pieces_runs(paraview_env, normal_map, tmp_path_factory):
    """paraview_pieces.py on one rank and on two: {ranks: (folder, stdout)}."""
    runs = {}
    for ranks in (1, 2):
        out = tmp_path_factory.mktemp(f"pieces-{ranks}")
        runs[ranks] = out, _pvbatch("paraview_pieces.py", ranks, paraview_env, out, normal_map)
    return runs


def _load(path):
    data = np.load(path)
    values = {key: data[key] for key in data.files
              if key not in ("cells", "n_cells", "size", "ghost_cells_left", "own_point_ids")}
    return (data["cells"], values), data


def _pieces(runs, ranks, case, source):
    return [_load(runs[ranks][0] / f"{case}-{source}-{rank}.npz") for rank in range(ranks)]


def test_vtk92_runs_the_pipelines_on_one_rank_and_two(pieces_runs):
    # TextureMapToSphere -> ComputeTangents aborted ParaView 5.11 in vtkTriangleFilter
    # (the ranks share stdout, so their lines may run together)
    assert "rank 0 of 1: done" in pieces_runs[1][1]
    assert "rank 0 of 2: done" in pieces_runs[2][1] and "rank 1 of 2: done" in pieces_runs[2][1]


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("case", CASES)
def test_two_ranks_give_what_one_rank_gives(pieces_runs, case, source):
    (whole, _), = _pieces(pieces_runs, 1, case, source)
    parts = _pieces(pieces_runs, 2, case, source)
    n_cells = int(parts[0][1]["n_cells"])
    assert all(len(part[0][0]) for part in parts)  # the mesh really is split
    # every cell once; texture coordinates to 1e-6, frames to 1e-3 degrees, handedness
    found = assert_pieces_equal_whole([part for part, _ in parts], whole, n_cells)
    assert found[TCOORDS] <= UV_TOL
    for _, data in parts:
        assert int(data["ghost_cells_left"]) == 0  # the downstream asked for none
    # no global id twice among the points the ranks own (split points have none)
    ids = np.concatenate([data["own_point_ids"] for _, data in parts])
    assert np.unique(ids).size == ids.size


def _gathered(runs, ranks, case, source):
    """Each rank's (input piece, output piece) of a filter that gathers the pieces."""
    found = []
    for rank in range(ranks):
        pair = []
        for end in ("in", "out"):
            reader = vtkXMLPolyDataReader()
            reader.SetFileName(str(runs[ranks][0] / f"gathered-{case}-{source}-{rank}-{end}.vtp"))
            reader.Update()
            pair.append(reader.GetOutput())
        found.append(pair)
    return found


def _triangle_rows(meshes):
    """The corners of every triangle of ``meshes``, one sorted row of 9 per triangle."""
    rows = [vtk_to_numpy(m.GetPoints().GetData())[triangles(m)].reshape(-1, 9) for m in meshes]
    return np.sort(np.concatenate(rows), axis=0)


@pytest.mark.parametrize("source", SOURCES)
def test_the_atlas_on_two_ranks_is_one_process_on_the_gathered_mesh(pieces_runs, source):
    from pvtexmap import ops
    from pvtexmap.parallel import joined

    parts = _gathered(pieces_runs, 2, "atlas", source)
    assert all(given.GetNumberOfCells() for given, _ in parts)  # the mesh really is split
    whole = joined([given for given, _ in parts])  # as rank 0 gathered it, in this Python
    expected = ops.atlas(whole)
    found = assert_pieces_equal_whole([corners(out) for _, out in parts], corners(expected),
                                      whole.GetNumberOfCells())
    assert found[TCOORDS] <= UV_TOL
    for given, out in parts:  # each rank its own cells, by global id, and no ghost cells
        own = vtk_to_numpy(given.GetCellData().GetGlobalIds())
        ghost = given.GetCellData().GetArray("vtkGhostType")
        own = own if ghost is None else own[vtk_to_numpy(ghost) == 0]
        assert sorted(vtk_to_numpy(out.GetCellData().GetGlobalIds())) == sorted(own)
        assert out.GetCellData().GetArray("vtkGhostType") is None
    if source == "pieces":  # cut from the mesh in the order of its global ids: one rank's
        (_, one), = _gathered(pieces_runs, 1, "atlas", source)
        found = differences([corners(out) for _, out in parts], corners(one))
        assert found[TCOORDS] == 0


@pytest.mark.parametrize("source", SOURCES)
def test_decimation_on_two_ranks_keeps_every_cell_it_makes_once(pieces_runs, source):
    parts = _gathered(pieces_runs, 2, "decimate", source)
    assert all(out.GetNumberOfCells() for _, out in parts)  # each rank its share
    if source == "pieces":  # the gathered mesh is the one mesh: one rank's triangles
        (_, one), = _gathered(pieces_runs, 1, "decimate", source)
        np.testing.assert_array_equal(_triangle_rows([out for _, out in parts]),
                                      _triangle_rows([one]))


@pytest.fixture(scope="session")
def bakes_runs(paraview_env, tmp_path_factory):
    """paraview_bakes.py on one rank and on two: {ranks: folder}."""
    runs = {}
    for ranks in (1, 2):
        runs[ranks] = tmp_path_factory.mktemp(f"bakes-{ranks}")
        stdout = _pvbatch("paraview_bakes.py", ranks, paraview_env, runs[ranks])
        assert all(f"rank {rank} of {ranks}: bakes done" in stdout for rank in range(ranks))
    return runs


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("bake", ("BakeNormalMap", "BakeHeight", "BakePosition", "BakeIds"))
def test_the_ray_bakes_on_two_ranks_give_every_rank_one_ranks_image(bakes_runs, bake, source):
    # the coarse and the fine sphere both split; each rank casts every texel's ray at its
    # own piece of the fine one, and the nearest hits over both make one rank's image
    (one,) = [np.load(bakes_runs[1] / f"{bake}-{source}-0.npz")]
    assert one["image"].size and one["mask"].size
    for rank in range(2):
        two = np.load(bakes_runs[2] / f"{bake}-{source}-{rank}.npz")
        assert two["image"].dtype == one["image"].dtype
        assert two["image"].tobytes() == one["image"].tobytes(), rank
        np.testing.assert_array_equal(two["mask"], one["mask"])


@pytest.mark.parametrize("source", SOURCES)
def test_the_writer_on_two_ranks_writes_one_file_as_one_rank(pieces_runs, source):
    from pvtexmap import textured

    files = [pieces_runs[ranks][0] / source / "mesh.glb" for ranks in (1, 2)]
    if source == "pieces":  # the same mesh gathered: the same bytes
        assert files[1].read_bytes() == files[0].read_bytes()
    meshes = [textured.read(path)[0] for path in files]
    assert meshes[1].GetNumberOfPoints() == meshes[0].GetNumberOfPoints()
    np.testing.assert_array_equal(_triangle_rows(meshes[1:]), _triangle_rows(meshes[:1]))


@pytest.mark.parametrize("case", CASES)
def test_paraviews_vtk_and_numpy_give_what_this_python_gives(pieces_runs, normal_map, case):
    mesh_name, stages = cases(normal_map)[case]
    last = run_filters(FirstPieceSource(meshes()[mesh_name]), stages)
    last.Update()
    (there, _), = _pieces(pieces_runs, 1, case, "pieces")
    found = differences([there], corners(last.GetOutputDataObject(0)))
    for name, difference in found.items():
        # a colour may round the other way where the texture coordinates differ by an ulp
        limit = {TCOORDS: UV_TOL, HANDEDNESS: 0, TEXTURE_COLORS: 1}.get(name, FRAME_TOL_DEG)
        assert difference <= limit, (name, difference)


@pytest.fixture(scope="session")
def plugin_runs(paraview_env, normal_map, tmp_path_factory):
    runs = {}
    for ranks in (1, 2):
        out = tmp_path_factory.mktemp(f"plugin-{ranks}")
        stdout = _pvbatch("paraview_load_plugin.py", ranks, paraview_env, out, normal_map)
        runs[ranks] = stdout, [np.load(out / f"plugin-{rank}.npz") for rank in range(ranks)]
    return runs


# the kinds of option that are None for "from the mesh" with an Automatic box beside them,
# and how many values each holds
AUTOMATIC = {"vector": 3, "direction": 3, "number": 1, "count": 1, "size": 2, "pair": 2,
             "bounds": 6}
LISTS = ("arrays", "views", "cmap")  # lists, empty by default


def shown(entry):
    """The properties ParaView shows of an operation: {name: (default, doc)}; where the value
    is only a stand-in beside an Automatic box, the default is how many values it holds."""
    properties = {"Input": ([], "The surface.")}
    for option in entry.offered("paraview"):
        default, kind = option.default, option.kind
        name = option.camel
        if kind in ("mesh", *LISTS):
            default = []
        elif default is None and kind in AUTOMATIC:
            properties[f"Automatic{name}"] = ([1], f"Ticked: {option.none}.")
            default = AUTOMATIC[kind]
        elif default is None or default is REQUIRED:
            default = [""]
        elif kind == "size" and isinstance(default, int):
            default = [default, default]
        elif kind == "padding":  # a text field: rings or "fill"
            default = [str(default)]
        else:
            default = list(default) if isinstance(default, tuple) else [
                int(default) if kind == "flag" else default]
        properties[name] = default, option.description
    return properties


def test_the_bake_takes_a_volume_on_its_source_port_in_paraview(plugin_runs):
    """ParaView's bake of the arrays takes a vtkImageData (the Wavelet) as its source, as
    bake(source=volume) does, and bakes what this Python's filter bakes from the same
    volume; the texture transfer's source port takes none."""
    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from vtkmodules.vtkImagingCore import vtkRTAnalyticSource

    from pvtexmap import filters

    one, = plugin_runs[1][1]
    assert bool(one["volume_source_accepted"])
    assert not bool(one["volume_transfer_source_accepted"])
    sphere = vtkSphereSource()
    sphere.SetThetaResolution(40)
    sphere.SetPhiResolution(24)
    mapped = filters.TextureMapToSphere()
    mapped.SetInputConnection(sphere.GetOutputPort())
    volume = vtkRTAnalyticSource()
    volume.SetWholeExtent(-2, 2, -2, 2, -2, 2)
    bake = filters.BakeArrays()
    bake.SetInputConnection(mapped.GetOutputPort())
    bake.SetSourceConnection(volume.GetOutputPort())
    bake.SetSize(16)
    bake.Update()
    want = vtk_to_numpy(bake.GetOutput().GetPointData().GetArray("RTData"))
    assert want.shape == (16 * 16,) and np.ptp(want) > 1
    np.testing.assert_allclose(one["volume_bake"], want, rtol=1e-5)


def test_the_plugin_loads_on_both_ranks_and_its_filters_run(plugin_runs):
    for ranks, (stdout, results) in plugin_runs.items():
        assert all(f"rank {rank}: plugin done" in stdout for rank in range(ranks))
        for result in results:
            assert not result["getargspec_left"]  # the stand-in was taken back
            for entry in OPERATIONS:  # every filter's proxy has the table's properties
                listed = str(result[f"{entry.vtk}_properties"]).split()
                assert listed == sorted(shown(entry)), entry.vtk
            for name in ("TextureMapToPlane", "TextureMapToSphere", "TextureMapToCylinder",
                         "TextureMapToCube", "ComputeTangents", "SampleTexture",
                         "ApplyNormalMap", "ComputeNormals", "WeldPoints"):
                assert int(result[f"{name}_points"]) > 0, name
                assert "Texture Coordinates" in str(result[f"{name}_arrays"]), name
            assert "Tangents" in str(result["ComputeTangents_arrays"])
            assert "Texture Colors" in str(result["SampleTexture_arrays"])
            assert "Geometric Normals" in str(result["ApplyNormalMap_arrays"])
            # the tangents keep the ghost level ParaView asks for, and only that
            assert int(result["ComputeTangents_ghost_cells"]) == int(result["ghost_cells_asked"])
            assert int(result["ComputeNormals_ghost_cells"]) == int(result["ghost_cells_asked"])
    # xatlas charts a whole surface and the writer writes one file: on two ranks the pieces
    # are gathered into rank 0, and each rank gets its cells of the atlas back
    assert int(plugin_runs[1][1][0]["TextureMapToAtlas_points"]) > 0
    assert all(int(result["TextureMapToAtlas_points"]) > 0 for result in plugin_runs[2][1])
    # the others that need the whole mesh, the bakes among them, refuse a split one; on one
    # rank they run (PyMeshLab's filters, which gather, report its absence, as in ParaView's
    # Python here)
    one, = plugin_runs[1][1]
    assert int(one["UVDistortion_points"]) > 0
    assert "UV Area Distortion" in str(one["UVDistortion_arrays"])
    assert int(one["TextureMapToCamera_points"]) > 0
    assert all(int(result["TextureMapToCamera_points"]) > 0 for result in plugin_runs[2][1])
    assert "Visible" in str(one["TextureMapToCamera_arrays"])
    for name, array in (("BakeNormalMap", "Normal Map"), ("BakeArrays", "Normals"),
                        ("TransferTexture", "Texture"), ("BakeViews", "Texture")):
        assert int(one[f"{name}_points"]) == 16 * 16, name  # the image's texels
        assert array in str(one[f"{name}_arrays"]) and "Bake Mask" in str(one[f"{name}_arrays"])
    for name in ("LocatePoints", "SurfacePointsFromUV"):  # a vertex per query, distributed
        assert int(one[f"{name}_points"]) > 0, name
        assert "Barycentric Weights" in str(one[f"{name}_arrays"]), name
        assert all(int(result[f"{name}_points"]) > 0 for result in plugin_runs[2][1]), name
    for name in ("DecimateTextured", "BakeNormalMap", "BakeArrays", "TransferTexture",
                 "BakeViews"):
        assert all(int(result[f"{name}_points"]) == 0 for result in plugin_runs[2][1]), name
    # the flattening gathers the pieces too: each rank its cells of the one chart
    assert int(one["Flatten_points"]) > 0
    assert all(int(result["Flatten_points"]) > 0 for result in plugin_runs[2][1])
    assert bool(plugin_runs[1][1][0]["TexturedMeshWriter_wrote"])
    assert all(bool(result["TexturedMeshWriter_wrote"]) for result in plugin_runs[2][1])


def test_the_plugins_properties_set_the_filters_options(plugin_runs):
    one, = plugin_runs[1][1]
    assert str(one["center"]) == "(1.0, 2.0, 3.0)" and str(one["center_ticked"]) == "None"
    assert str(one["cmap"]) == "[[0.0, 0.0, 0.0], [1.0, 0.5, 0.0]]"
    assert str(one["cmap_cleared"]) == "None"  # no rows: no colour map
    # ParaView gives an empty text as None: no name, the active texture coordinates
    assert str(one["tcoords_emptied"]) == "None"
    # the atlas's options are text, parsed when it runs: a bad one is its error
    assert str(one["atlas_options"]) == "'padding'"
    assert int(one["atlas_points"]) > 0 and int(one["bad_atlas_points"]) == 0
    # a bake's padding is text: "fill" fills every texel, a number is the rings; the
    # range its 8-bit pixels span is its output's field data
    assert str(one["padding_fill"]) == "'fill'" and str(one["padding_rings"]) == "2"
    assert int(one["filled_texels"]) == 16 * 16
    assert one["value_range"].tolist() == [0.0, 1.0]
    # a new proxy gives its filter the table's defaults (a size of W = H as (W, H))
    for entry in OPERATIONS:
        assert str(one[f"{entry.vtk}_label"]) == f"pvtexmap {entry.label}"  # in the menu
        values = json.loads(str(one[f"{entry.vtk}_values"]))
        expected = {option.name: None if option.required else option.default
                    for option in entry.offered("paraview") if option.kind != "mesh"}
        for option in entry.offered("paraview"):
            if option.kind == "size" and isinstance(option.default, int):
                expected[option.name] = [option.default] * 2
        # as JSON text: a flag's True is not 1, a float's 1.0 not 1
        assert json.dumps({key: values[key] for key in expected}, sort_keys=True) == \
            json.dumps(expected, sort_keys=True), entry.vtk


def test_the_plugin_on_two_ranks_gives_what_it_gives_on_one(plugin_runs):
    def by_centre(results):
        centres = np.concatenate([r["centres"] for r in results])
        order = np.lexsort(np.round(centres, 9).T)
        return (centres[order], *(np.concatenate([r[k] for r in results])[order]
                                  for k in ("tcoords", "tangents")))

    one, two = by_centre(plugin_runs[1][1]), by_centre(plugin_runs[2][1])
    assert all(len(r["centres"]) for r in plugin_runs[2][1])
    np.testing.assert_allclose(two[0], one[0], atol=1e-9)  # the same cells, once each
    np.testing.assert_allclose(two[1], one[1], atol=UV_TOL, rtol=0)
    assert angle_deg(two[2], one[2]).max() < FRAME_TOL_DEG
    # the area distortion of each piece is measured against the whole mesh's UV scale
    quality = []
    for results in (plugin_runs[1][1], plugin_runs[2][1]):
        centres = np.concatenate([r["quality_centres"] for r in results])
        order = np.lexsort(np.round(centres, 9).T)
        area = np.concatenate([r["quality_area"] for r in results])
        quality.append((centres[order], area[order]))
    assert all(len(r["quality_area"]) for r in plugin_runs[2][1])
    np.testing.assert_allclose(quality[1][0], quality[0][0], atol=1e-9)
    np.testing.assert_allclose(quality[1][1], quality[0][1], rtol=1e-6)
    # the camera's projection is distributed: every corner's flag and coordinates are one
    # rank's, bit for bit
    camera = []
    for results in (plugin_runs[1][1], plugin_runs[2][1]):
        centres = np.concatenate([r["camera_centres"] for r in results])
        order = np.lexsort(np.round(centres, 9).T)
        camera.append([centres[order], *(np.concatenate([r[k] for r in results])[order]
                                         for k in ("camera_visible", "camera_tcoords"))])
    assert all(len(r["camera_centres"]) for r in plugin_runs[2][1])
    assert 0 < camera[0][1].sum() < camera[0][1].size  # some corners seen, some not
    np.testing.assert_allclose(camera[1][0], camera[0][0], atol=1e-9)
    np.testing.assert_array_equal(camera[1][1], camera[0][1])
    np.testing.assert_array_equal(camera[1][2], camera[0][2])


@pytest.mark.skipif(shutil.which("paraview") is None or shutil.which("xvfb-run") is None,
                    reason="needs ParaView's GUI and Xvfb (apt-get install paraview xvfb)")
def test_the_gui_loads_the_plugin_in_one_step_and_applies_a_filter(paraview_env, tmp_path):
    # the step docs/paraview.rst gives, in the GUI itself (its Python, its render view)
    env = {**paraview_env, "PVTEXMAP_GUI_OUT": str(tmp_path)}
    _run(["xvfb-run", "-a", "paraview", f"--script={TESTS / 'paraview_gui.py'}"], env, TESTS)
    result = json.loads((tmp_path / "gui.json").read_text())
    assert "error" not in result, result["error"]
    assert result["menu"] == ["pvtexmapBakeNormalMap", "pvtexmapTextureMapToCamera",
                              "pvtexmapTextureMapToSphere"]
    assert result["points"] > 16 * 10 and result["tcoords"] == TCOORDS
    assert result["screenshot"] > 1000  # a PNG of the render view


def test_the_plugins_properties_are_the_tables(paraview_env):
    # every operation a proxy, every option offered a property (a second mesh an input
    # port) with the table's default and description as its documentation
    found = json.loads(_pvbatch("paraview_properties.py", 1, paraview_env).splitlines()[-1])
    assert sorted(found) == sorted(f"pvtexmap{entry.vtk}" for entry in OPERATIONS)
    for entry in OPERATIONS:
        properties = found[f"pvtexmap{entry.vtk}"]
        expected = shown(entry)
        assert sorted(properties) == sorted(expected), entry.vtk
        for name, (default, doc) in expected.items():
            if isinstance(default, int):  # the value an Automatic box stands beside
                assert len(properties[name]["default"]) == default, (entry.vtk, name)
                default = properties[name]["default"]
            assert properties[name] == {"default": default, "doc": " ".join(doc.split())}, (
                entry.vtk, name)


def test_the_docs_pvbatch_script_maps_every_cell_once(paraview_env, tmp_path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPPolyDataReader

    stdout = _pvbatch(ROOT / "docs" / "paraview_pipeline.py", 2, paraview_env, tmp_path)
    assert "rank 0 of 2: mapped" in stdout and "rank 1 of 2: mapped" in stdout
    reader = vtkXMLPPolyDataReader()
    reader.SetFileName(str(tmp_path / "bumped.pvtp"))
    reader.Update()
    mesh = reader.GetOutput()
    ghosts = vtk_to_numpy(mesh.GetCellData().GetArray("vtkGhostType"))
    assert (ghosts == 0).sum() == 128 * 61 * 2 + 2 * 128  # the sphere's cells, each once
    for name in ("Texture Coordinates", "Tangents", "Geometric Normals", "Normals"):
        assert mesh.GetPointData().GetArray(name) is not None, name


def test_the_docs_mpi_example_bakes_a_split_surface_into_one_glb(paraview_env, tmp_path):
    import re

    import pvtexmap

    detail, size = 192, 128  # the docs' 1024 and 1024, smaller
    stdout = _pvbatch(ROOT / "docs" / "paraview_mpi.py", 2, paraview_env, tmp_path, detail, size)
    held = [tuple(map(int, found)) for found in re.findall(
        r"atlas of (\d+) cells here, (\d+) detailed triangles here", stdout)]
    # both ranks held part of the coarse sphere's atlas and of the detailed surface
    assert len(held) == 2 and all(cells and triangles for cells, triangles in held)
    assert sum(cells for cells, _ in held) == 2 * 48 * 22  # every coarse cell once
    assert sum(triangles for _, triangles in held) == 2 * detail * (detail // 2 - 2)
    found = pvtexmap.read(tmp_path / "ripples.glb")
    assert found.mesh.n_cells == 2 * 48 * 22 and found.mesh.active_texture_coordinates is not None
    normal_map = found.materials[0].normal_map
    assert normal_map.shape[:2] == (size, size)
    # the ripples are in it: the baked normals lean away from the coarse sphere's
    n = normal_map[..., :3].astype(np.float64) / 255 * 2 - 1
    covered = np.linalg.norm(n, axis=-1) > 0.5
    assert covered.mean() > 0.3 and (n[covered][:, 2] < 0.97).mean() > 0.2


def test_the_plugins_reader_gives_the_mesh_its_material_ids_and_materials(paraview_env,
                                                                          tmp_path):
    import pyvista as pv

    import pvtexmap
    from pvtexmap.textured import Material
    from pvtexmap.textures import checker

    mesh = pv.Sphere(theta_resolution=16, phi_resolution=12).texmap.spherical(up="z")
    mesh.cell_data["Material Ids"] = (mesh.cell_centers().points[:, 2] > 0).astype(np.int32)
    materials = [Material("south", texture=checker(16, 8), roughness=0.25),
                 Material("north", base_color=(1.0, 0.5, 0.0, 1.0), alpha_mode="mask")]
    path = tmp_path / "two.glb"
    mesh.texmap.save(path, materials=materials)
    want = pvtexmap.read(path).mesh
    for ranks in (1, 2):
        lines = _pvbatch("paraview_reader.py", ranks, paraview_env, path).splitlines()
        pieces = sorted((json.loads(line) for line in lines if line.startswith("{")),
                        key=lambda piece: piece["rank"])
        assert len(pieces) == ranks
        first = pieces[0]
        assert (first["points"], first["cells"]) == (want.n_points, want.n_cells)
        assert first["ids"] == np.bincount(want.cell_data["Material Ids"]).tolist()
        assert {"Normals", "Texture Coordinates"} <= set(first["point_arrays"])
        assert first["fields"]["Material Names"] == ["south", "north"]
        south, north = (json.loads(text) for text in first["fields"]["Materials"])
        assert (south["roughness"], south["images"]) == (0.25, ["texture"])
        assert (north["base_color"], north["alpha_mode"], north["images"]) == (
            [1.0, 0.5, 0.0, 1.0], "mask", [])
        assert all(piece["points"] == 0 for piece in pieces[1:])  # rank 0 reads the file


# --- every filter of the table on two ranks (paraview_sweep.py) ---------------------------

# the bars: what N ranks give is one rank's, texture coordinates and images bit for bit,
# tangent frames within
SWEEP_FRAME_DEG = 1.2e-6
# but where a default is a sum over the pieces (a fitted plane's moments), which rounds
# otherwise than one process's sum
SWEEP_REDUCED = 1e-12
FRAMES = ("Tangents", "Bitangents", "Normals", "Geometric Normals")
# the arrays that name a piece's own points and cells (its input's, not the mesh's)
OWN_IDS = ("GlobalIds", "vtkGhostType", "vtkOriginalPointIds", "vtkOriginalCellIds")


@pytest.fixture(scope="session")
def sweep_runs(paraview_env, normal_map, tmp_path_factory):
    """paraview_sweep.py on one rank and on two (each run every filter, both sources):
    {ranks: folder}."""
    runs = {}
    for ranks in (1, 2):
        out = tmp_path_factory.mktemp(f"sweep-{ranks}")
        stdout = _pvbatch("paraview_sweep.py", ranks, paraview_env, out, normal_map)
        assert all(f"rank {rank} of {ranks}: swept" in stdout for rank in range(ranks))
        runs[ranks] = out
    return runs


def _read(path):
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader

    reader = vtkXMLPolyDataReader() if path.suffix == ".vtp" else vtkXMLImageDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def _swept(runs, ranks, source, entry):
    """Each rank's errors and output (a vtkPolyData or vtkImageData; None for the writer)."""
    folder = runs[ranks] / source
    suffix = {"mesh": ".vtp", "image": ".vti"}.get(entry.output)
    return [(json.loads((folder / f"errors-{rank}.json").read_text())[entry.vtk],
             suffix and _read(folder / f"{entry.vtk}-{rank}{suffix}")) for rank in range(ranks)]


def _arrays(data, rows, where):
    """``{"<where> <name>": values[rows]}`` of the arrays of ``data`` (not the ids of pieces)."""
    found = {}
    for i in range(data.GetNumberOfArrays()):
        array, name = data.GetArray(i), data.GetArrayName(i)
        if array is not None and name not in OWN_IDS:
            found[f"{where} {name}"] = vtk_to_numpy(array)[rows]
    return found


def _by_cell(piece):
    """A piece's own cells: their GlobalIds, and each point array at their corners and each
    cell array."""
    cells = piece.GetCellData()
    ghost = cells.GetArray("vtkGhostType")
    own = (np.ones(piece.GetNumberOfCells(), bool) if ghost is None
           else vtk_to_numpy(ghost) == 0)
    return (vtk_to_numpy(cells.GetArray("GlobalIds"))[own],
            {**_arrays(piece.GetPointData(), triangles(piece)[own], "point"),
             **_arrays(cells, np.flatnonzero(own), "cell")})


def _assert_same(got, want, entry, source):
    """The arrays of two ranks as one rank's: frames by angle, the rest bit for bit (or
    within :data:`SWEEP_REDUCED` for a reduced default's)."""
    assert sorted(got) == sorted(want)
    for name, values in want.items():
        if name.split(" ", 1)[1] in FRAMES:
            assert angle_deg(got[name], values).max() <= SWEEP_FRAME_DEG, name
        elif name == "point Corner Ids" and source == "redistributed":
            continue  # without point GlobalIds: indices into the piece that found them
        elif entry.parallel.policy == "reduced" and values.dtype.kind == "f":
            np.testing.assert_allclose(got[name], values, rtol=0, atol=SWEEP_REDUCED,
                                       err_msg=name)
        else:
            np.testing.assert_array_equal(got[name], values, err_msg=name)


# what two ranks do not give yet as one does, measured: each fails here, strictly, so that
# one fixed shows up as a pass to take off the list
SWEEP_KNOWN = {
    ("UVDistortion", "pieces"): "its UV Overlap is judged on each piece alone",
    ("ComputeTangents", "redistributed"): "6 of 2088 corners' tangents 2.3e-6 degrees off",
    ("ApplyNormalMap", "redistributed"): "its tangents as ComputeTangents' (2.3e-6 degrees)",
}


def _not_yet(entry, source, request):
    """Filters that refuse a split mesh still (their distributed path is not built), and
    :data:`SWEEP_KNOWN`: each must fail here, strictly."""
    if entry.parallel.policy == "whole":
        request.applymarker(pytest.mark.xfail(
            reason=f"{entry.vtk} needs the whole mesh in one process ({entry.parallel.why})",
            strict=True))
    elif (entry.vtk, source) in SWEEP_KNOWN:
        request.applymarker(pytest.mark.xfail(reason=SWEEP_KNOWN[entry.vtk, source],
                                              strict=True))


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("entry", OPERATIONS, ids=lambda entry: entry.vtk)
def test_every_filter_on_two_ranks_gives_what_one_rank_gives(sweep_runs, entry, source,
                                                             request):
    _not_yet(entry, source, request)
    (one_errors, one), = _swept(sweep_runs, 1, source, entry)
    two = _swept(sweep_runs, 2, source, entry)
    if one_errors:  # in one process too (an optional extra ParaView's Python lacks): the
        # same error where it ran, and on the others that it failed there
        assert two[0][0] == one_errors, (one_errors, two)
        assert all(errors == [f"{entry.vtk}: another process failed on its piece of the mesh "
                              "(its error says why)"] for errors, _ in two[1:]), two
        return
    assert not any(errors for errors, _ in two), [errors for errors, _ in two]
    if entry.output == "file":  # one file, from rank 0
        files = [sweep_runs[ranks] / source / f"{entry.vtk}.glb" for ranks in (1, 2)]
        if source == "pieces":  # cut in the order of the global ids: the very mesh
            assert files[1].read_bytes() == files[0].read_bytes()
        else:
            from pvtexmap import textured

            meshes = [textured.read(path)[0] for path in files]
            np.testing.assert_array_equal(_triangle_rows(meshes[1:]), _triangle_rows(meshes[:1]))
    elif entry.output == "image":  # the whole image on rank 0, and wherever else it is
        assert two[0][1].GetNumberOfPoints() == one.GetNumberOfPoints() > 0
        for _, image in two:
            if image.GetNumberOfPoints():
                _assert_same(_arrays(image.GetPointData(), slice(None), "point"),
                             _arrays(one.GetPointData(), slice(None), "point"), entry, source)
    elif one.GetNumberOfPolys() == 0:  # a probe's points: each rank its queries' rows
        pieces = [piece for _, piece in two if piece.GetNumberOfPoints()]
        assert len(pieces) == 2  # the queries really are split
        got = [_arrays(piece.GetPointData(), slice(None), "point") for piece in pieces]
        _assert_same({name: np.concatenate([part[name] for part in got]) for name in got[0]},
                     _arrays(one.GetPointData(), slice(None), "point"), entry, source)
    elif one.GetCellData().GetArray("GlobalIds") is None:  # new cells (a decimation)
        assert all(piece.GetNumberOfCells() for _, piece in two)
        if source == "pieces":  # the gathered mesh is the one mesh: one rank's triangles
            np.testing.assert_array_equal(_triangle_rows([piece for _, piece in two]),
                                          _triangle_rows([one]))
    else:  # cell for cell by GlobalIds, every cell once
        ids, values = _by_cell(one)
        parts = [_by_cell(piece) for _, piece in two]
        assert all(len(part[0]) for part in parts)  # the mesh really is split
        got_ids = np.concatenate([part[0] for part in parts])
        np.testing.assert_array_equal(np.sort(got_ids), np.sort(ids))
        order = np.argsort(ids)[np.searchsorted(np.sort(ids), got_ids)]
        _assert_same({name: np.concatenate([part[1][name] for part in parts])
                      for name in parts[0][1]},
                     {name: value[order] for name, value in values.items()}, entry, source)
