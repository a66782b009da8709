"""The filters on a mesh split into pieces, with threads standing in for MPI ranks.

Each "rank" is a thread running its own pipeline on its piece
(tests/pieces.py cuts them, ghost cells included), and a controller whose
``AllReduce`` meets the other threads at a barrier: the reductions, ghost
levels, empty pieces and errors of a real data-parallel run, without MPI or
ParaView (tests/test_paraview.py runs the same under ``mpiexec pvbatch``).
"""

from __future__ import annotations

import queue
import threading
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from helpers import vtk_messages, vtk_quiet
from pieces import (FRAME_TOL_DEG, UV_TOL, FirstPieceSource, PieceSource, QueryPieces,
                    assert_pieces_equal_whole, cases, corners, cut, differences,
                    meshes, owners, run_filters, sphere, triangles)
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as _Pipeline
from vtkmodules.vtkParallelCore import vtkCommunicator

from pvtexmap import filters, meshdata, ops, textured
from pvtexmap.parallel import Ranks
from pvtexmap.imagedata import read_image
from pvtexmap.names import BITANGENTS, HANDEDNESS, ORIGINAL_IDS, TANGENTS, TCOORDS
from pvtexmap.textures import checker

TIMEOUT = 60  # seconds a thread waits for the others: a missed reduction fails, never hangs



class ThreadController:
    """A controller for one of ``size`` threads: VTK's AllReduce on vtkDoubleArray, and
    Send and ReceiveDataObject of data objects (copies, as MPI sends them)."""

    def __init__(self, shared, rank):
        self._shared, self._rank = shared, rank

    def GetNumberOfProcesses(self):
        return self._shared["size"]

    def GetLocalProcessId(self):
        return self._rank

    def AllReduce(self, send, receive, operation):
        slots, barrier = self._shared["slots"], self._shared["barrier"]
        slots[self._rank] = vtk_to_numpy(send).copy()
        barrier.wait(TIMEOUT)
        combine = {vtkCommunicator.MAX_OP: np.max, vtkCommunicator.SUM_OP: np.sum}[operation]
        total = combine(np.stack(slots), axis=0)
        barrier.wait(TIMEOUT)  # everyone has read the slots before the next round fills them
        receive.SetNumberOfTuples(total.size)
        vtk_to_numpy(receive)[:] = total
        self._shared["rounds"][self._rank] += 1
        return 1

    def Send(self, data, remote, tag):
        copy = type(data)()
        copy.DeepCopy(data)  # as MPI sends it: the receiver's own
        self._mailbox(self._rank, remote, tag).put(copy)
        return 1

    def ReceiveDataObject(self, remote, tag):
        return self._mailbox(remote, self._rank, tag).get(timeout=TIMEOUT)

    def _mailbox(self, sender, receiver, tag):
        return self._shared["mail"].setdefault((sender, receiver, tag), queue.Queue())


def run_ranks(size, work):
    """Run ``work(rank, controller)`` in ``size`` threads; their results, in rank order."""
    shared = {"size": size, "slots": [None] * size, "barrier": threading.Barrier(size),
              "rounds": [0] * size, "mail": {}}
    results, errors = [None] * size, []

    def run(rank):
        try:
            results[rank] = work(rank, ThreadController(shared, rank))
        except BaseException as error:  # noqa: BLE001 (re-raised below, in the test's thread)
            errors.append(error)
            shared["barrier"].abort()

    threads = [threading.Thread(target=run, args=(rank,)) for rank in range(size)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    if errors:
        raise errors[0]
    assert len(set(shared["rounds"])) == 1, f"ranks reduced unequally often: {shared['rounds']}"
    return results


def run_split(mesh, stages, size=2, ghost_levels=0):
    """The output pieces of ``stages`` on ``mesh`` cut in ``size`` (plus the sources)."""

    def work(rank, controller):
        source = PieceSource(mesh)
        last = run_filters(source, stages, controller)
        last.UpdatePiece(rank, size, ghost_levels)
        out = last.GetOutputDataObject(0)
        copy = type(out)()
        copy.ShallowCopy(out)
        return copy, source.requests

    return run_ranks(size, work)


def run_whole(mesh, stages):
    last = run_filters(FirstPieceSource(mesh), stages)
    last.Update()
    return last.GetOutputDataObject(0)


# --- the bars: a split mesh gets what the whole mesh gets ---------------------------------


MESHES = meshes()
MAPPINGS = {
    "spherical": (MESHES["sphere"], filters.TextureMapToSphere),
    "cylindrical": (MESHES["sphere"], filters.TextureMapToCylinder),
    "planar": (MESHES["cap"], filters.TextureMapToPlane),
    "cube": (MESHES["ellipsoid"], filters.TextureMapToCube),
}


@pytest.mark.parametrize("size", [2, 3])
@pytest.mark.parametrize("name", list(MAPPINGS))
def test_pieces_get_the_mapping_and_frames_of_the_whole(name, size):
    mesh, mapping = MAPPINGS[name]
    stages = [(mapping, {}), (filters.ComputeTangents, {})]
    outputs = run_split(mesh, stages, size)
    whole = run_whole(mesh, stages)
    assert_pieces_equal_whole([corners(out) for out, _ in outputs], corners(whole),
                              mesh.GetNumberOfCells())
    for rank, (out, requests) in enumerate(outputs):
        # the tangents asked for a ghost level and dropped it again (the plane's fit
        # needs one too, to count shared points once: the same one)
        assert requests == [(rank, size, 1)]
        assert not (vtk_to_numpy(out.GetCellData().GetArray("vtkGhostType")) != 0).any()


@pytest.mark.parametrize("stage", [(filters.TextureMapToBox, {}),
                                   (filters.TextureMapToScalars, {"SetScalars": "height"})])
def test_pieces_get_the_solid_and_scalar_coordinates_of_the_whole(stage):
    # solid()'s box and scalar_coordinates()'s range are the whole mesh's
    mesh = pv.wrap(MESHES["ellipsoid"]).copy()
    mesh.point_data.set_array(mesh.points[:, 2], "height")  # the pieces split along z
    outputs = run_split(mesh, [stage], 2)
    whole = run_whole(mesh, [stage])
    assert_pieces_equal_whole([corners(out) for out, _ in outputs], corners(whole),
                              mesh.GetNumberOfCells())
    # and each piece's own would differ: the test can fail
    piece = cut(mesh, 0, 2)
    own = pv.wrap(ops.solid(piece) if stage[0] is filters.TextureMapToBox
                  else ops.scalar_coordinates(piece, scalars="height"))
    cells = vtk_to_numpy(piece.GetCellData().GetGlobalIds())
    whole_tcoords = pv.wrap(whole).active_texture_coordinates[pv.wrap(whole).regular_faces]
    assert np.abs(own.active_texture_coordinates[own.regular_faces]
                  - whole_tcoords[cells]).max() > 0.01


def test_without_reductions_the_pieces_would_differ():
    # the test above can fail: each piece's own bounding-box centre gives other coordinates
    mesh, _ = MAPPINGS["spherical"]
    piece = cut(mesh, 0, 2)
    own = pv.wrap(ops.spherical(piece))
    whole = pv.wrap(ops.spherical(mesh))
    ids = own.point_data["GlobalIds"] if "GlobalIds" in own.point_data else None
    assert ids is None  # split points carry no global ids
    piece_tcoords = own.active_texture_coordinates[own.regular_faces]
    cells = vtk_to_numpy(piece.GetCellData().GetGlobalIds())
    whole_tcoords = whole.active_texture_coordinates[whole.regular_faces][cells]
    assert np.abs(piece_tcoords - whole_tcoords).max() > 0.01


@pytest.mark.parametrize("case", ["normal_map", "sample", "normals"])
def test_the_other_filters_on_pieces_give_the_whole(case, normal_map):
    mesh_name, stages = cases(normal_map)[case]
    mesh = MESHES[mesh_name]
    outputs = run_split(mesh, stages)
    assert_pieces_equal_whole([corners(out) for out, _ in outputs],
                              corners(run_whole(mesh, stages)), mesh.GetNumberOfCells())


@pytest.mark.parametrize("size, ghost_levels", [(2, 0), (3, 0), (2, 1)])
def test_uv_distortion_on_pieces_gives_every_cell_its_whole_mesh_value(size, ghost_levels):
    # the area distortion is relative to the whole mesh's UV scale, which the pieces add up
    # from the cells they own (a ghost cell is another piece's)
    mesh = pv.wrap(MESHES["ellipsoid"]).texmap.cube()
    points = mesh.points.copy()
    points[points[:, 2] > 0, 2] *= 2  # the first piece (z > 0) gets a smaller UV scale
    mesh.points = points
    stages = [(filters.UVDistortion, {"SetSize": (64, 32)})]
    whole = run_whole(mesh, stages)
    names = ("UV Area Distortion", "UV Angle Distortion", "Texel Density", "UV Mirrored")
    want = {name: vtk_to_numpy(whole.GetCellData().GetArray(name)) for name in names}
    ids = vtk_to_numpy(whole.GetCellData().GetGlobalIds())
    seen = np.zeros(mesh.n_cells, bool)
    for out, _ in run_split(mesh, stages, size, ghost_levels):
        cells = out.GetCellData()
        rows = np.searchsorted(ids, vtk_to_numpy(cells.GetGlobalIds()))
        for name in names:
            np.testing.assert_array_equal(vtk_to_numpy(cells.GetArray(name)), want[name][rows])
        seen[rows] = True
    assert seen.all()
    piece = cut(mesh, 0, size)  # on its own scale, the first piece would differ
    own = pv.wrap(piece).texmap.distortion()["UV Area Distortion"]
    rows = np.searchsorted(ids, vtk_to_numpy(piece.GetCellData().GetGlobalIds()))
    assert np.abs(own / want["UV Area Distortion"][rows] - 1).min() > 0.05


def test_the_plane_asks_for_a_ghost_level_only_while_it_fits():
    mesh = MESHES["cap"]
    given = {"SetOrigin": (-1, -1, 0), "SetPointU": (1, -1, 0), "SetPointV": (-1, 1, 0)}
    # fitting, it asks for at least one level (any brings the ghost marks), never one more
    for settings, asked, level in (({}, 0, 1), ({}, 1, 1), (given, 0, 0), (given, 1, 1)):
        stages = [(filters.TextureMapToPlane, settings)]
        outputs = run_split(mesh, stages, ghost_levels=asked)
        assert [requests for _, requests in outputs] == [[(0, 2, level)], [(1, 2, level)]]
        assert_pieces_equal_whole([corners(out) for out, _ in outputs],
                                  corners(run_whole(mesh, stages)), mesh.GetNumberOfCells())


def test_options_given_are_every_pieces_and_not_reduced():
    # a height range, a cube, a UV scale given: each piece maps with them, as the whole does
    mesh = MESHES["ellipsoid"]
    mapped = pv.wrap(mesh).texmap.cube()
    for source, stages, want in (
            (mesh, [(filters.TextureMapToCylinder, {"SetHeightRange": (-4.0, 4.0)})],
             ops.cylindrical(mesh, height_range=(-4.0, 4.0))),
            (mesh, [(filters.TextureMapToCube, {"SetCenter": (0, 1, 0), "SetSize": 8.0})],
             ops.cube(mesh, center=(0, 1, 0), size=8.0)),
            (mapped, [(filters.UVDistortion, {"SetScale": 0.01})],
             ops.distortion(mapped, scale=0.01))):
        whole_ids, whole = corners(want)
        for out, _ in run_split(source, stages, 3):
            ids, values = corners(out)
            rows = np.searchsorted(whole_ids, ids)
            if TCOORDS in whole:
                np.testing.assert_array_equal(values[TCOORDS], whole[TCOORDS][rows])
            else:
                np.testing.assert_array_equal(
                    vtk_to_numpy(out.GetCellData().GetArray("UV Area Distortion")),
                    pv.wrap(want).cell_data["UV Area Distortion"][rows])
    # the range given is the one v spans (a quarter of it, the mesh being 2 high), not the
    # mesh's own (all of it), so a piece that reduced it anyway would differ
    for height_range, span in ((None, 1.0), ((-4.0, 4.0), 0.9976687 / 4)):
        uv = pv.wrap(ops.cylindrical(mesh, height_range=height_range)).active_texture_coordinates
        assert np.ptp(uv[:, 1]) == pytest.approx(span, abs=1e-6)


def test_a_mapping_alone_gives_the_whole():
    mesh = MESHES["sphere"]
    stages = [(filters.TextureMapToSphere, {})]
    outputs = run_split(mesh, stages)
    assert_pieces_equal_whole([corners(out) for out, _ in outputs],
                              corners(run_whole(mesh, stages)), mesh.GetNumberOfCells())


def test_a_ghost_level_asked_for_downstream_is_kept():
    mesh, mapping = MAPPINGS["spherical"]
    stages = [(mapping, {}), (filters.ComputeTangents, {})]
    outputs = run_split(mesh, stages, ghost_levels=1)
    whole = run_whole(mesh, stages)
    for rank, (out, requests) in enumerate(outputs):
        assert requests == [(rank, 2, 2)]
        expected = cut(mesh, rank, 2, ghost_levels=1)  # the cells of the piece and one layer
        np.testing.assert_array_equal(vtk_to_numpy(out.GetCellData().GetGlobalIds()),
                                      vtk_to_numpy(expected.GetCellData().GetGlobalIds()))
        np.testing.assert_array_equal(
            vtk_to_numpy(out.GetCellData().GetArray("vtkGhostType")),
            vtk_to_numpy(expected.GetCellData().GetArray("vtkGhostType")))
    # the kept ghost cells have the whole mesh's frames too (their points saw level 2)
    for out, _ in outputs:
        out.GetCellData().RemoveArray("vtkGhostType")  # so corners() takes them too
    found = differences([corners(out) for out, _ in outputs], corners(whole))
    assert found[TANGENTS] < FRAME_TOL_DEG and found[BITANGENTS] < FRAME_TOL_DEG
    assert found[TCOORDS] <= UV_TOL and found[HANDEDNESS] == 0


# --- empty pieces, errors, the atlas -----------------------------------------------------


@pytest.mark.parametrize("name", list(MAPPINGS))
def test_an_empty_piece_passes_through_and_still_reduces(name):
    mesh, mapping = MAPPINGS[name]
    stages = [(mapping, {}), (filters.ComputeTangents, {})]

    def work(rank, controller):
        last = run_filters(FirstPieceSource(mesh), stages, controller)
        last.UpdatePiece(rank, 2, 0)
        out = last.GetOutputDataObject(0)
        return out.GetNumberOfPoints(), corners(out) if out.GetNumberOfPoints() else None

    (n0, held), (n1, nothing) = run_ranks(2, work)
    assert n0 > 0 and n1 == 0 and nothing is None
    assert_pieces_equal_whole([held], corners(run_whole(mesh, stages)), mesh.GetNumberOfCells())


def test_empty_input_in_one_process_is_an_empty_output():
    from vtkmodules.vtkCommonDataModel import vtkPolyData

    for cls in (filters.TextureMapToSphere, filters.ComputeTangents):
        alg = cls()
        alg.SetInputData(vtkPolyData())
        alg.Update()
        assert alg.GetOutput().GetNumberOfPoints() == 0


def test_an_error_on_one_rank_is_an_error_on_every_rank():
    mesh = sphere()

    def work(rank, controller):
        piece = cut(mesh, rank, 2)
        if rank == 1:
            vtk_to_numpy(piece.GetPoints().GetData())[0] = np.nan
        alg = filters.TextureMapToCylinder()
        alg.SetController(controller)
        alg.SetInputData(piece)
        messages = vtk_messages(alg)
        with vtk_quiet():
            alg.Update()
        return messages, alg.GetOutput().GetNumberOfPoints()

    (messages0, n0), (messages1, n1) = run_ranks(2, work)
    assert n0 == n1 == 0
    assert messages0 == ["TextureMapToCylinder: another process failed on its piece of the mesh "
                         "(its error says why)"]
    assert len(messages1) == 1 and "NaN" in messages1[0]


def test_the_writer_writes_a_split_mesh_as_one_process_writes_the_whole(tmp_path):
    mapped = pv.wrap(MESHES["sphere"]).texmap.spherical()

    def work(rank, controller, source, path):
        writer = filters.TexturedMeshWriter()
        writer.SetController(controller)
        writer.SetInputConnection(source.GetOutputPort())
        writer.SetFileName(str(path))
        messages = vtk_messages(writer)
        with vtk_quiet():
            writer.Write()  # a sink: it asks for this process's piece itself
        return messages

    def read_corners(path):  # the triangles' corners in the file, cell by cell
        mesh, _ = textured.read(path)
        mesh = pv.wrap(mesh)
        tri = triangles(mesh)
        return mesh.n_points, mesh.points[tri], mesh.active_texture_coordinates[tri]

    for folder in ("alone", "2-PieceSource", "3-PieceSource", "2-FirstPieceSource",
                   "2-LastPieceSource"):
        (tmp_path / folder).mkdir()
    alone = tmp_path / "alone" / "mesh.glb"  # the name is in the file
    ops.save(mapped, alone)
    n_points, points, uv = read_corners(alone)
    for size, source in ((2, PieceSource), (3, PieceSource), (2, FirstPieceSource),
                         (2, LastPieceSource)):
        path = tmp_path / f"{size}-{source.__name__}" / "mesh.glb"
        written = run_ranks(size, lambda rank, c, source=source, path=path:
                            work(rank, c, source(mapped), path))
        assert written == [[]] * size
        if source is PieceSource:  # the mapped points have no GlobalIds: joined by position
            found = read_corners(path)
            assert found[0] == n_points  # the seams' copies kept apart, shared points one
            np.testing.assert_array_equal(found[1], points)  # in the order of the cells
            np.testing.assert_array_equal(found[2], uv)
        else:  # held by one process: written by it as one process writes it
            assert path.read_bytes() == alone.read_bytes(), (size, source)


def test_weld_on_pieces_merges_each_piece_as_the_whole_mesh_merges_it():
    # every triangle with points of its own, carrying its corners' values: weld merges them
    mapped = pv.wrap(MESHES["sphere"]).texmap.spherical().texmap.normals()
    tri = triangles(mapped)
    unshared = pv.PolyData(mapped.points[tri.ravel()],
                           faces=np.column_stack([np.full(len(tri), 3), np.arange(tri.size)
                                                  .reshape(-1, 3)]).ravel())
    for name in (TCOORDS, "Normals"):
        unshared.point_data.set_array(mapped.point_data[name][tri.ravel()], name)
    unshared.point_data.active_texture_coordinates_name = TCOORDS
    unshared.point_data.active_normals_name = "Normals"
    unshared.cell_data.set_array(np.arange(len(tri)), "GlobalIds")
    unshared.GetCellData().SetActiveGlobalIds("GlobalIds")
    stages = [(filters.WeldPoints, {})]
    outputs = run_split(unshared, stages)
    whole = run_whole(unshared, stages)
    assert whole.GetNumberOfPoints() == mapped.n_points  # the weld undoes the unsharing
    assert_pieces_equal_whole([corners(out) for out, _ in outputs], corners(whole),
                              unshared.n_cells)
    for out, _ in outputs:  # each piece keeps one point per distinct corner, no more
        piece = pv.wrap(out)
        rows = np.column_stack([piece.points, piece.point_data[TCOORDS],
                                piece.point_data["Normals"]])
        assert 0 < piece.n_points == len(np.unique(rows, axis=0))


# the filters that need the whole mesh in one process, each with what it needs to run
CAMERA = {"K": [[100.0, 0, 31.5], [0, 100, 23.5], [0, 0, 1]], "R": np.eye(3).tolist(),
          "t": [0.0, 0.0, 4.0], "image_size": (64, 48)}
# the filters that gather the pieces into one process, and the mesh each is tried on
GATHERED = {"TextureMapToAtlas": MESHES["sphere"], "Flatten": MESHES["cap"],
            "DecimateTextured": MESHES["sphere"],
            # charts without point GlobalIds (the atlas split its points): joined by position
            "RepackUV": pv.wrap(sphere(theta=24, phi=16)).texmap.atlas()}
# the bakes, and what their port 1 holds (None: no port 1 used here)
BAKES = {"BakeArrays": None, "TransferTexture": "the source mesh", "BakeViews": None}
# the bakes whose texels' rays are cast at every piece of the detailed mesh (port 1)
RAY_BAKES = ("BakeNormalMap", "BakeHeight", "BakePosition", "BakeIds")


def _quiet_update(alg, rank, size=2, ghost_levels=0):
    """Update piece ``rank`` of ``size`` without printing VTK's reports; the errors reported."""
    messages = vtk_messages(alg)
    with vtk_quiet():
        alg.UpdatePiece(rank, size, ghost_levels)
    return messages


def _two_spheres(normals):
    """A sphere at z = 1.5 in front of one at z = -1.5 (shifted along x, so that the camera
    on +z sees part of it): the pieces (cut by the sign of z) hide each other's points."""
    both = pv.Sphere(center=(0, 0, 1.5), theta_resolution=24, phi_resolution=16).merge(
        pv.Sphere(center=(0.8, 0, -1.5), theta_resolution=24, phi_resolution=16))
    if not normals:
        both.point_data.remove("Normals")
    both.point_data["GlobalIds"] = np.arange(both.n_points)
    both.cell_data["GlobalIds"] = np.arange(both.n_cells)
    return both


# on +z looking down -z (OpenCV's y down: the camera turned half round x)
CAMERA_ABOVE = {"K": [[200.0, 0, 63.5], [0, 200, 47.5], [0, 0, 1]],
                "R": np.diag([1.0, -1.0, -1.0]).tolist(), "t": [0.0, 0.0, 7.0],
                "image_size": (128, 96)}


def _by_global_id(piece):
    """Point GlobalIds -> (Visible, texture coordinates) of a piece's own points."""
    out = pv.wrap(piece)
    ghost = out.point_data.get(meshdata.vtkDataSetAttributes.GhostArrayName())
    own = np.ones(out.n_points, bool) if ghost is None else np.asarray(ghost) == 0
    return (np.asarray(out.point_data["GlobalIds"])[own],
            np.asarray(out.point_data["Visible"])[own], np.asarray(out.point_data[TCOORDS])[own])


@pytest.mark.parametrize(("size", "ghost_levels", "normals"),
                         [(2, 0, True), (3, 0, True), (2, 1, True), (2, 0, False), (3, 0, False)])
def test_camera_projection_on_pieces_is_hidden_by_every_piece(size, ghost_levels, normals):
    mesh = _two_spheres(normals)
    stages = [(filters.TextureMapToCamera, {"SetCamera": CAMERA_ABOVE})]
    whole = pv.wrap(run_whole(mesh, stages))
    unoccluded = pv.wrap(run_whole(mesh, [(filters.TextureMapToCamera,
                                           {"SetCamera": CAMERA_ABOVE, "SetOcclusion": False})]))
    back = mesh.points[:, 2] < 0
    # the front sphere hides part of the back one (another piece): the bar means something
    hidden_by_front = (unoccluded["Visible"] == 1) & (whole["Visible"] == 0) & back
    assert hidden_by_front.sum() > 10 and ((whole["Visible"] == 1) & back).sum() > 10
    seen = np.zeros(mesh.n_points, int)
    for out, requests in run_split(mesh, stages, size, ghost_levels):
        assert requests[-1][2] == ghost_levels + 1
        if out.GetNumberOfPoints() == 0:  # 3 slices: the middle one holds no cell
            continue
        ids, visible, uv = _by_global_id(out)
        np.testing.assert_array_equal(visible, whole["Visible"][ids])
        np.testing.assert_array_equal(uv, whole.point_data[TCOORDS][ids])
        seen[ids] += 1
    assert (seen >= 1).all()


def test_camera_projection_with_an_empty_piece_and_without_occlusion():
    mesh = _two_spheres(True)
    for settings in ({"SetCamera": CAMERA_ABOVE},
                     {"SetCamera": CAMERA_ABOVE, "SetOcclusion": False}):
        stages = [(filters.TextureMapToCamera, settings)]
        whole = pv.wrap(run_whole(mesh, stages))

        def work(rank, controller, stages=stages):
            alg = run_filters(SomePiecesSource(mesh, 2), stages, controller)
            alg.UpdatePiece(rank, 3, 0)
            out = vtkPolyData()
            out.ShallowCopy(alg.GetOutputDataObject(0))
            return out

        pieces = run_ranks(3, work)
        assert pieces[2].GetNumberOfPoints() == 0
        for out in pieces[:2]:
            ids, visible, _ = _by_global_id(out)
            np.testing.assert_array_equal(visible, whole["Visible"][ids])


def test_a_bad_camera_on_one_rank_is_an_error_on_every_rank():
    mesh = _two_spheres(True)

    def work(rank, controller):
        camera = CAMERA_ABOVE if rank else {**CAMERA_ABOVE, "K": [[1.0, 0], [0, 1]]}
        alg = run_filters(PieceSource(mesh), [(filters.TextureMapToCamera,
                                               {"SetCamera": camera})], controller)
        return _quiet_update(alg, rank)

    first, second = run_ranks(2, work)
    assert len(first) == 1 and "K" in first[0]
    assert len(second) == 1 and "another process failed" in second[0]


class SomePiecesSource(PieceSource):
    """``count`` pieces of a mesh on the first ``count`` ranks, empty pieces on the others."""

    def __init__(self, mesh, count):
        super().__init__(mesh)
        self.count = count

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        piece = info.Get(_Pipeline.UPDATE_PIECE_NUMBER())
        if piece < self.count:
            vtkPolyData.GetData(outInfo).ShallowCopy(cut(
                self.mesh, piece, self.count, info.Get(_Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS())))
        return 1


def _probe_mesh():
    """The two spheres with texture coordinates projected along z (each sphere's front
    and back, and the two spheres, overlap in texture space), a point and a cell array."""
    mesh = _two_spheres(True)
    xy = mesh.points[:, :2]
    mesh.active_texture_coordinates = (xy - xy.min(axis=0)) / np.ptp(xy, axis=0)
    mesh.point_data["height"] = mesh.points[:, 2]
    mesh.cell_data["part"] = np.arange(mesh.n_cells, dtype=np.int32) % 7
    for data in (mesh.GetPointData(), mesh.GetCellData()):
        data.SetActiveGlobalIds("GlobalIds")
    return mesh


def _probe(cls, mesh, queries, settings, source, rank=0, size=1, ghost_levels=0,
           controller=None):
    """Probe ``cls`` on piece ``rank`` of ``size`` of ``mesh`` (from ``source``) and of
    ``queries`` (a :class:`QueryPieces`): the errors reported, and the output."""
    alg = cls()
    if controller is not None:
        alg.SetController(controller)
    for setter, value in settings.items():
        getattr(alg, setter)(value)
    upstream = source(mesh), queries()  # Python algorithms: kept while the pipeline runs
    alg.SetInputConnection(upstream[0].GetOutputPort())
    alg.SetInputConnection(1, upstream[1].GetOutputPort())
    messages = _quiet_update(alg, rank, size, ghost_levels)
    out = vtkPolyData()
    out.ShallowCopy(alg.GetOutputDataObject(0))
    return messages, out


def _probe_split(cls, mesh, queries, settings, size, ghost_levels=0, source=PieceSource):
    return run_ranks(size, lambda rank, controller: _probe(
        cls, mesh, queries, settings, source, rank, size, ghost_levels, controller))


def _stacked(outputs):
    """name -> the point array of the outputs one after another (and "points")."""
    outs = [pv.wrap(out) for out in outputs if out.GetNumberOfPoints()]
    found = {name: np.concatenate([out.point_data[name] for out in outs])
             for name in outs[0].point_data.keys()}
    found["points"] = np.concatenate([out.points for out in outs])
    return found, outs[0].point_data.active_texture_coordinates_name


# queries: points round both spheres, on them (their points and edges' midpoints: ties
# between the cells that share them, across pieces too)
_RNG = np.random.default_rng(28)
_PROBED = _probe_mesh()
_AROUND = np.concatenate([_RNG.uniform((-1.2, -1.2, -3.0), (2.0, 1.2, 3.0), (400, 3)),
                          _PROBED.points[::3],
                          _PROBED.points[_PROBED.regular_faces[::5, :2]].mean(axis=1)])


@pytest.mark.parametrize(("size", "ghost_levels", "settings"),
                         [(2, 0, {}), (3, 0, {}), (2, 1, {}), (2, 0, {"SetMaxDistance": 0.3})])
def test_locate_on_pieces_finds_the_closest_point_of_every_piece(size, ghost_levels, settings):
    queries = lambda: QueryPieces(_AROUND)  # noqa: E731
    _, whole = _probe(filters.LocatePoints, _PROBED, queries, settings, FirstPieceSource)
    split = _probe_split(filters.LocatePoints, _PROBED, queries, settings, size, ghost_levels)
    assert not any(messages for messages, _ in split)
    (want, tcoords), (got, got_tcoords) = _stacked([whole]), _stacked([o for _, o in split])
    assert sorted(got) == sorted(want) and got_tcoords == tcoords
    for name, values in want.items():  # one process's, bit for bit (cell GlobalIds in order)
        np.testing.assert_array_equal(got[name], values, err_msg=name)
    assert {"height", "part", "Distance", "Cell Ids"} <= set(want)
    # the bar means something: many points' closest cell lies on another rank's piece
    chunks = np.array_split(np.arange(len(_AROUND)), size)
    owner = np.array([ranks for ranks, rows in enumerate(chunks) for _ in rows])
    cell_owner = owners(_PROBED, size)[np.maximum(want["Cell Ids"], 0)]
    assert ((cell_owner != owner) & (want["vtkValidPointMask"] == 1)).sum() > 100
    if settings:
        assert 0 < (want["vtkValidPointMask"] == 0).sum() < len(_AROUND)


_UV = np.concatenate([np.stack(np.meshgrid(np.linspace(-0.05, 1.05, 23),
                                           np.linspace(-0.05, 1.05, 19)), -1).reshape(-1, 2),
                      _PROBED.active_texture_coordinates[::4]])


@pytest.mark.parametrize(("size", "ghost_levels", "every"),
                         [(2, 0, False), (3, 0, False), (2, 1, True), (3, 0, True)])
def test_surface_points_on_pieces_are_every_pieces_hits(size, ghost_levels, every):
    queries = lambda: QueryPieces(np.zeros((len(_UV), 3)), _UV)  # noqa: E731
    settings = {"SetEvery": every}
    _, whole = _probe(filters.SurfacePointsFromUV, _PROBED, queries, settings,
                      FirstPieceSource)
    split = _probe_split(filters.SurfacePointsFromUV, _PROBED, queries, settings, size,
                         ghost_levels)
    assert not any(messages for messages, _ in split)
    (want, tcoords), (got, got_tcoords) = _stacked([whole]), _stacked([o for _, o in split])
    if every:  # each piece's query ids are its own queries'
        starts = np.cumsum([0, *(len(rows) for rows in np.array_split(_UV, size))])
        got["Query Ids"] = np.concatenate([pv.wrap(out)["Query Ids"] + start
                                           for start, (_, out) in zip(starts, split)])
    assert sorted(got) == sorted(want) and got_tcoords == tcoords
    for name, values in want.items():
        np.testing.assert_array_equal(got[name], values, err_msg=name)
    # hits where charts overlap, and none off the charts; overlaps across pieces among them
    hits = want["Surface Hits"]
    assert (hits >= 2).sum() > 50 and (hits >= 3).sum() > 0
    missed = len(_UV) - np.unique(want["Query Ids"]).size if every else (hits == 0).sum()
    assert missed > 10
    if every:
        cell_owner = owners(_PROBED, size)[want["Cell Ids"]]
        spread = [len(set(cell_owner[want["Query Ids"] == q])) for q in np.flatnonzero(hits > 1)]
        assert sum(count > 1 for count in spread) > 20


def test_probes_with_empty_pieces_of_the_mesh_or_of_the_queries():
    # 3 ranks, the mesh on two, the queries on all three: the empty piece's queries are
    # answered by the others; a rank whose query piece is empty outputs no point
    queries = lambda: QueryPieces(_AROUND)  # noqa: E731
    _, whole = _probe(filters.LocatePoints, _PROBED, queries, {}, FirstPieceSource)
    split = _probe_split(filters.LocatePoints, _PROBED, queries, {}, 3,
                         source=lambda mesh: SomePiecesSource(mesh, 2))
    assert all(out.GetNumberOfPoints() for _, out in split)
    np.testing.assert_array_equal(_stacked([o for _, o in split])[0]["Distance"],
                                  pv.wrap(whole)["Distance"])
    few = lambda: QueryPieces(_AROUND[:1])  # noqa: E731
    split = _probe_split(filters.LocatePoints, _PROBED, few, {}, 2)
    assert [out.GetNumberOfPoints() for _, out in split] == [1, 0]
    assert pv.wrap(split[0][1])["Distance"][0] == pv.wrap(_probe(
        filters.LocatePoints, _PROBED, few, {}, FirstPieceSource)[1])["Distance"][0]


def test_a_bad_query_on_one_rank_is_an_error_on_every_rank():
    def work(rank, controller):
        points = _AROUND.copy()
        if rank == 1:
            points[-1] = np.nan  # rank 1's piece of the queries
        return _probe(filters.LocatePoints, _PROBED, lambda: QueryPieces(points), {},
                      PieceSource, rank, 2, 0, controller)[0]

    first, second = run_ranks(2, work)
    assert len(second) == 1 and "NaN" in second[0]
    assert len(first) == 1 and "another process failed" in first[0]


def _gathered_ranks(name, mesh, size, source, ghost_levels=0):
    """Filter ``name`` on ``size`` ranks: each rank's (messages, input piece, output)."""

    def work(rank, controller):
        alg = run_filters(source(mesh), [(getattr(filters, name), {})], controller)
        messages = _quiet_update(alg, rank, size, ghost_levels)
        out, given = vtkPolyData(), vtkPolyData()
        out.ShallowCopy(alg.GetOutputDataObject(0))
        given.ShallowCopy(alg.GetInputDataObject(0, 0))
        return messages, given, out

    return run_ranks(size, work)


def _own_cells(piece):
    ghost = piece.GetCellData().GetArray("vtkGhostType")
    return (np.ones(piece.GetNumberOfCells(), bool) if ghost is None
            else vtk_to_numpy(ghost) == 0)


def _own_cell_ids(piece):
    return vtk_to_numpy(piece.GetCellData().GetGlobalIds())[_own_cells(piece)]


@pytest.mark.parametrize("ghost_levels", [0, 1])
@pytest.mark.parametrize("size", [2, 3])
@pytest.mark.parametrize("name", list(GATHERED))
def test_gathered_filters_give_each_piece_its_cells_of_the_whole_result(name, size,
                                                                         ghost_levels):
    mesh = GATHERED[name]
    whole = run_whole(mesh, [(getattr(filters, name), {})])
    outputs = _gathered_ranks(name, mesh, size, PieceSource, ghost_levels)
    assert all(messages == [] for messages, _, _ in outputs)
    if name == "DecimateTextured":  # new cells, no global ids: the same triangles, once each
        def rows(out):
            points = vtk_to_numpy(out.GetPoints().GetData())
            return np.sort(points[triangles(out)[_own_cells(out)]].reshape(-1, 9), axis=0)

        parts = np.concatenate([rows(out) for _, _, out in outputs])
        np.testing.assert_array_equal(np.sort(parts, axis=0), rows(whole))
        assert all(out.GetNumberOfCells() for _, _, out in outputs)
        return
    found = assert_pieces_equal_whole([corners(out) for _, _, out in outputs], corners(whole),
                                      mesh.GetNumberOfCells())
    assert found[TCOORDS] == 0  # the very coordinates of one process
    for rank, (_, given, out) in enumerate(outputs):
        # its own cells (by global id), the ghost levels asked for, its points split at the
        # seams; the input came without ghost cells (the filter makes them)
        assert given.GetCellData().GetArray("vtkGhostType") is None
        np.testing.assert_array_equal(_own_cell_ids(out), np.sort(_own_cell_ids(given)))
        if ghost_levels:  # the layers a ghost cells generator adds to the piece
            np.testing.assert_array_equal(
                np.sort(vtk_to_numpy(out.GetCellData().GetGlobalIds())),
                np.sort(vtk_to_numpy(cut(mesh, rank, size, ghost_levels)
                                     .GetCellData().GetGlobalIds())))
        else:
            assert out.GetCellData().GetArray("vtkGhostType") is None
        original = out.GetPointData().GetArray(ORIGINAL_IDS)
        if original is not None:  # made by the operation: they index the piece's input
            ids = vtk_to_numpy(original)
            own_points = np.unique(triangles(out)[_own_cells(out)])
            assert (ids[own_points] >= 0).all()  # a ghost cell's may not be there
            np.testing.assert_array_equal(
                vtk_to_numpy(out.GetPoints().GetData())[ids >= 0],
                vtk_to_numpy(given.GetPoints().GetData())[ids[ids >= 0]])
        if whole.GetPointData().GetGlobalIds() is None:
            assert out.GetPointData().GetGlobalIds() is None  # split points name no one point


def test_tangents_after_the_atlas_get_the_ghost_level_they_ask_for():
    stages = [(filters.TextureMapToAtlas, {}), (filters.ComputeTangents, {})]
    mesh = MESHES["sphere"]

    def work(rank, controller):
        source = PieceSource(mesh)
        last = run_filters(source, stages, controller)
        messages = _quiet_update(last, rank)  # no warning of a piece without ghost cells
        out = vtkPolyData()
        out.ShallowCopy(last.GetOutputDataObject(0))
        return messages, out

    outputs = run_ranks(2, work)
    assert [messages for messages, _ in outputs] == [[], []]
    found = assert_pieces_equal_whole([corners(out) for _, out in outputs],
                                      corners(run_whole(mesh, stages)), mesh.GetNumberOfCells())
    assert found[TCOORDS] == 0 and found[TANGENTS] <= FRAME_TOL_DEG


@pytest.mark.parametrize("name", list(GATHERED))
def test_gathered_filters_pass_empty_pieces_on_empty(name):
    mesh = GATHERED[name]
    whole = run_whole(mesh, [(getattr(filters, name), {})])
    for count in (1, 2):  # one rank holds the mesh (no global ids needed), or two do
        given = pv.wrap(mesh).copy()
        if count == 1 and "GlobalIds" in given.point_data:
            given.point_data.remove("GlobalIds")
        outputs = _gathered_ranks(name, given, 3,
                                  lambda m, count=count: SomePiecesSource(m, count))
        assert all(messages == [] for messages, _, _ in outputs)
        n_cells = [out.GetNumberOfCells() for _, _, out in outputs]
        assert sum(n_cells) == whole.GetNumberOfCells() and n_cells[count:] == [0] * (3 - count)


@pytest.mark.parametrize("name", [*GATHERED, "TexturedMeshWriter"])
def test_a_split_mesh_without_point_global_ids_names_generate_global_ids(name, tmp_path):
    # every triangle with points of its own: only GlobalIds tell a piece's points apart
    whole = pv.wrap(MESHES["sphere"])
    tri = triangles(whole)
    given = pv.PolyData(whole.points[tri.ravel()], faces=np.column_stack(
        [np.full(len(tri), 3), np.arange(tri.size).reshape(-1, 3)]).ravel())
    given.cell_data.set_array(np.arange(len(tri)), "GlobalIds")
    given.GetCellData().SetActiveGlobalIds("GlobalIds")

    def work(rank, controller):
        alg = getattr(filters, name)()
        alg.SetController(controller)
        source = PieceSource(given)
        alg.SetInputConnection(source.GetOutputPort())
        if name != "TexturedMeshWriter":
            return _quiet_update(alg, rank)
        alg.SetFileName(str(tmp_path / "x.glb"))
        messages = vtk_messages(alg)
        with vtk_quiet():
            alg.Write()  # a sink: it asks for this process's piece itself
        return messages

    for messages in run_ranks(2, work):
        assert len(messages) == 1, messages
        assert "the mesh is split across 2 of 2 processes" in messages[0]
        assert "put ParaView's GenerateGlobalIds filter (vtkGenerateGlobalIds)" in messages[0]
    assert not (tmp_path / "x.glb").exists()


def test_a_gathered_filters_error_is_every_ranks():
    def work(rank, controller):  # a point cloud: xatlas needs polygons
        alg = filters.TextureMapToAtlas()
        alg.SetController(controller)
        cloud = pv.wrap(MESHES["sphere"]).copy()
        cloud.point_data.set_array(np.arange(cloud.n_points), "GlobalIds")
        source = FirstPieceSource(pv.PolyData(cloud.points))
        alg.SetInputConnection(source.GetOutputPort())
        return _quiet_update(alg, rank)

    messages = run_ranks(2, work)
    assert all(len(m) == 1 for m in messages), messages


def test_the_mpi_policies_are_the_ones_documented():
    # every filter works on pieces (reduced, or with ghosts), gathers them into one
    # process, or refuses a split mesh; the docstrings and docs/paraview.rst say which
    by_policy = {}
    for name in filters.__all__:
        by_policy.setdefault(getattr(filters, name)._entry.parallel.policy, set()).add(name)
    assert by_policy["gathered"] == {*GATHERED, "TexturedMeshWriter"}
    assert set(BAKES) <= by_policy["whole"]
    assert {"TextureMapToCamera", "LocatePoints", "SurfacePointsFromUV", *RAY_BAKES} <= by_policy[
        "distributed"]
    text = (Path(__file__).parents[1] / "docs" / "paraview.rst").read_text()
    for name in by_policy["gathered"] | by_policy["whole"] | by_policy["distributed"]:
        assert f"``{name}``" in text, name
    for name in by_policy["gathered"]:
        assert "gathered into process 0" in getattr(filters, name).__doc__, name
    for name in by_policy["distributed"]:
        said = ("casts every texel's ray at its own piece of the detailed mesh" if name in
                RAY_BAKES else "the queries travel, never the pieces")
        assert said in getattr(filters, name).__doc__, name


def _baked(name):
    """A bake filter of ``name`` with what it needs and a small image."""
    alg = getattr(filters, name)()
    alg.SetSize(32)
    if name == "BakeArrays":
        alg.SetArrays(["Normals"])
    elif name == "TransferTexture":
        alg.SetTexture(checker(16, 16))
    elif name == "BakeViews":
        alg.SetViews([(checker(64, 48), CAMERA)])
    return alg


def _bake_ranks(name, low_source, high_source):
    """Bake ``name`` on 2 ranks, the mesh from ``low_source``, port 1 from ``high_source``."""
    mapped = pv.wrap(sphere(theta=16, phi=12)).texmap.spherical()
    high = pv.wrap(sphere(theta=32, phi=24)).texmap.spherical()

    def work(rank, controller):
        alg = _baked(name)
        alg.SetController(controller)
        sources = [low_source(mapped), high_source(high)]  # alive while the pipeline runs
        alg.SetInputConnection(0, sources[0].GetOutputPort())
        if BAKES[name] is not None:
            alg.SetInputConnection(1, sources[1].GetOutputPort())
        messages = _quiet_update(alg, rank)  # BakeWarnings (texels missed) too
        out = alg.GetOutput()
        image = read_image(out) if out.GetNumberOfPoints() else None
        return messages, out.GetNumberOfPoints(), image

    return run_ranks(2, work), mapped, high


@pytest.mark.parametrize("name", list(BAKES))
def test_bakes_refuse_a_split_mesh_on_every_rank(name):
    outputs, _, _ = _bake_ranks(name, PieceSource, FirstPieceSource)
    for messages, n_points, _ in outputs:
        assert n_points == 0
        assert len(messages) == 1 and "the mesh is split across 2 of 2 processes" in messages[0]
        assert "it bakes one image from the whole mesh" in messages[0]


class LastPieceSource(FirstPieceSource):
    """A serial reader on the other rank: the whole mesh as piece 1 of 2."""

    def RequestInformation(self, request, inInfo, outInfo):
        outInfo.GetInformationObject(0).Set(vtkAlgorithm.CAN_HANDLE_PIECE_REQUEST(), 1)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        if outInfo.GetInformationObject(0).Get(_Pipeline.UPDATE_PIECE_NUMBER()) == 1:
            vtkPolyData.GetData(outInfo).ShallowCopy(self.mesh)
        return 1


@pytest.mark.parametrize("name", [name for name, second in BAKES.items() if second])
def test_bakes_refuse_a_split_second_input_or_inputs_on_different_ranks(name):
    outputs, _, _ = _bake_ranks(name, FirstPieceSource, PieceSource)
    for messages, n_points, _ in outputs:
        assert n_points == 0
        assert len(messages) == 1
        assert f"{BAKES[name]} is split across 2 of 2 processes" in messages[0]
    outputs, _, _ = _bake_ranks(name, FirstPieceSource, LastPieceSource)
    for messages, n_points, _ in outputs:
        assert n_points == 0
        assert len(messages) == 1 and "are held by different processes" in messages[0]


@pytest.mark.parametrize("name", list(BAKES))
def test_a_bake_of_a_mesh_one_rank_holds_is_the_whole_bake_and_empty_elsewhere(name):
    outputs, mapped, high = _bake_ranks(name, FirstPieceSource, FirstPieceSource)
    (held, n_held, image), (nothing, n_nothing, _) = outputs
    assert held == nothing == [] and n_nothing == 0 and n_held == 32 * 32
    alone = _baked(name)
    alone.SetInputData(mapped)
    if BAKES[name] is not None:
        alone.SetInputDataObject(1, high)
    with vtk_quiet():
        alone.Update()
    np.testing.assert_array_equal(image, read_image(alone.GetOutput()))


class ListedPieces(FirstPieceSource):
    """A source whose piece k of n is the k-th of its meshes (the last ones empty)."""

    def RequestInformation(self, request, inInfo, outInfo):
        outInfo.GetInformationObject(0).Set(vtkAlgorithm.CAN_HANDLE_PIECE_REQUEST(), 1)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        piece = outInfo.GetInformationObject(0).Get(_Pipeline.UPDATE_PIECE_NUMBER())
        if piece < len(self.mesh):
            vtkPolyData.GetData(outInfo).ShallowCopy(self.mesh[piece])
        return 1


def _with_normals(mesh):
    """``mesh`` (a sphere about the origin) with its exact point normals: every piece reads
    the whole mesh's."""
    mesh = pv.wrap(mesh)
    mesh.point_data.set_array(mesh.points / np.linalg.norm(mesh.points, axis=1)[:, None],
                              "Normals")
    mesh.point_data.active_normals_name = "Normals"
    return mesh


LOW = pv.wrap(sphere(theta=16, phi=12)).texmap.spherical()
HIGH = _with_normals(sphere(theta=48, phi=32))
HIGH.cell_data["Material Ids"] = np.arange(HIGH.n_cells) % 5


def _ray_bake(name, size=40):
    alg = getattr(filters, name)()
    alg.SetSize(size)
    return alg


def _alone(name, low, high, size=40):
    alg = _ray_bake(name, size)
    alg.SetInputData(low)
    alg.SetInputDataObject(1, high)
    with vtk_quiet():
        alg.Update()
    return read_image(alg.GetOutput()), _mask(alg.GetOutput())


def _mask(image):
    return vtk_to_numpy(image.GetPointData().GetArray("Bake Mask")).copy()


def _ray_ranks(name, size, low_source, high_source, ghost_levels=0, image=40, low=LOW,
               high=HIGH):
    """The bake ``name`` on ``size`` ranks: per rank, its errors, image and mask."""

    def work(rank, controller):
        alg = _ray_bake(name, image)
        alg.SetController(controller)
        sources = [low_source(low), high_source(high)]  # alive while the pipeline runs
        alg.SetInputConnection(0, sources[0].GetOutputPort())
        alg.SetInputConnection(1, sources[1].GetOutputPort())
        messages = _quiet_update(alg, rank, size, ghost_levels)
        out = alg.GetOutput()
        if not out.GetNumberOfPoints():
            return messages, None, None
        return messages, read_image(out), _mask(out)

    return run_ranks(size, work)


@pytest.mark.parametrize(("size", "ghost_levels"), [(2, 0), (3, 1)])
@pytest.mark.parametrize("name", RAY_BAKES)
def test_ray_bakes_on_pieces_give_one_process_image_bit_for_bit_on_every_rank(name, size,
                                                                            ghost_levels):
    # the low mesh and the detailed one both split: each piece of the detailed mesh
    # holds a slice of the texels' hits, and the nearest over them is the whole's
    want, want_mask = _alone(name, LOW, HIGH)
    for messages, image, mask in _ray_ranks(name, size, PieceSource, PieceSource,
                                            ghost_levels):
        assert messages == []
        assert image.dtype == want.dtype and image.tobytes() == want.tobytes()
        np.testing.assert_array_equal(mask, want_mask)
    # one piece alone gets another image: the reduction is what makes them agree
    piece = meshdata.drop_ghost_cells(cut(HIGH, 0, size))
    assert _alone(name, LOW, piece)[0].tobytes() != want.tobytes()


def test_ray_bakes_reduce_in_parts_as_in_one(monkeypatch):
    # reductions of a few values at a time (a large image's are a million): the same image
    import pvtexmap.parallel

    monkeypatch.setattr(pvtexmap.parallel, "_CHUNK", 7)
    for name in ("BakeNormalMap", "BakeIds"):
        want, want_mask = _alone(name, LOW, HIGH, size=12)
        for messages, image, mask in _ray_ranks(name, 2, PieceSource, PieceSource, image=12):
            assert messages == [] and image.tobytes() == want.tobytes()
            np.testing.assert_array_equal(mask, want_mask)


@pytest.mark.parametrize("name", RAY_BAKES)
def test_ray_bakes_with_empty_pieces_give_the_one_process_image(name):
    want, want_mask = _alone(name, LOW, HIGH)
    half = [cut(HIGH, 0, 2), cut(HIGH, 1, 2)]
    for low, high in ((FirstPieceSource, lambda mesh: ListedPieces([vtkPolyData(), *half])),
                      (LastPieceSource, FirstPieceSource), (PieceSource, LastPieceSource)):
        for messages, image, mask in _ray_ranks(name, 3, low, high):
            assert messages == []
            assert image.tobytes() == want.tobytes()
            np.testing.assert_array_equal(mask, want_mask)


def _tilted_plane(angle, rows=4):
    """A unit square of 2 * rows * rows triangles in z = 0 whose point normals lean by
    ``angle`` radians about y."""
    plane = pv.Plane(center=(0.5, 0.5, 0.0), i_resolution=rows, j_resolution=rows).triangulate()
    plane.point_data.set_array(np.tile([np.sin(angle), 0.0, np.cos(angle)], (plane.n_points, 1)),
                               "Normals")
    plane.point_data.active_normals_name = "Normals"
    return plane


def test_a_tie_of_pieces_goes_to_the_lower_cell_global_id_as_in_one_process():
    # two copies of one surface, leaning their normals apart: every ray meets both at one
    # distance, and the copy of the lower GlobalIds wins, wherever it is
    low = pv.Plane(center=(0.5, 0.5, -0.01), i_resolution=2, j_resolution=2).triangulate()
    low = low.texmap.planar()
    first, second = _tilted_plane(0.3), _tilted_plane(-0.3)
    n = first.n_cells
    first.cell_data["GlobalIds"], second.cell_data["GlobalIds"] = np.arange(n), n + np.arange(n)
    for copy in (first, second):
        copy.GetCellData().SetActiveGlobalIds("GlobalIds")
    whole = first.merge(second, merge_points=False)
    whole.GetCellData().SetActiveGlobalIds("GlobalIds")
    want, _ = _alone("BakeNormalMap", low, whole, size=16)
    # the lower ids on the higher rank: the rule is the ids', not the ranks'
    for _, image, _ in _ray_ranks("BakeNormalMap", 2, FirstPieceSource,
                                  lambda mesh: ListedPieces([second, first]), image=16,
                                  low=low, high=whole):
        assert image.tobytes() == want.tobytes()
        leaning = image[..., 0].astype(float) / 255 * 2 - 1
        assert np.allclose(leaning, np.sin(0.3), atol=0.01)  # the first copy's normals


def test_ray_bakes_on_pieces_without_cell_global_ids_name_generate_global_ids():
    bare = pv.PolyData(HIGH.points.copy(), HIGH.faces.copy())
    bare.point_data.set_array(HIGH.point_data["Normals"], "Normals")
    outputs = _ray_ranks("BakeNormalMap", 2, PieceSource, PieceSource, high=bare)
    for messages, image, _ in outputs:
        assert image is None and len(messages) == 1
        assert "the detailed mesh is split across 2 of 2 processes" in messages[0]
        assert "GenerateGlobalIds" in messages[0]
    # one process holding all of it needs none
    want, _ = _alone("BakeNormalMap", LOW, bare)
    for messages, image, _ in _ray_ranks("BakeNormalMap", 2, PieceSource, LastPieceSource,
                                         high=bare):
        assert messages == [] and image.tobytes() == want.tobytes()


def test_a_ray_bakes_error_on_one_rank_is_every_ranks():
    # a piece of the detailed mesh whose normals cannot be read fails on its own rank,
    # after the other rank has begun to reduce: both report, neither hangs
    broken = pv.wrap(cut(HIGH, 1, 2))
    broken.point_data.set_array(np.full((broken.n_points, 3), np.nan), "Normals")
    broken.point_data.active_normals_name = "Normals"
    outputs = _ray_ranks("BakeNormalMap", 2, PieceSource,
                         lambda mesh: ListedPieces([cut(HIGH, 0, 2), broken]))
    assert all(image is None and len(messages) == 1 for messages, image, _ in outputs)
    assert "another process failed" in outputs[0][0][0]


def test_a_bake_of_an_empty_mesh_in_one_process_is_an_empty_image():
    alg = filters.BakeArrays()
    alg.SetInputData(vtkPolyData())
    messages = vtk_messages(alg)
    alg.Update()
    assert messages == [] and alg.GetOutput().GetNumberOfPoints() == 0


def test_a_piece_without_ghost_cells_is_warned_about():
    mapped = pv.wrap(sphere()).texmap.spherical()

    def work(rank, controller, source):
        alg = run_filters(source, [(filters.ComputeTangents, {})], controller)
        warnings = vtk_messages(alg, "WarningEvent")
        with vtk_quiet():
            alg.UpdatePiece(rank, 2, 0)
        return warnings

    warned = run_ranks(2, lambda rank, c: work(rank, c, PieceSource(mapped, ghosts=False)))
    for rank, warnings in enumerate(warned):
        assert len(warnings) == 1 and f"piece {rank} of 2 came without ghost cells" in warnings[0]
    # the whole mesh in one process, the other empty: nobody to share points with
    assert run_ranks(2, lambda rank, c: work(rank, c, FirstPieceSource(mapped))) == [[], []]


# --- the core's partial results add up to the whole's ------------------------------------


def _halves(points):
    return points[points[:, 0] < 0.1], points[points[:, 0] >= 0.1]


def test_plane_moments_of_pieces_sum_to_the_whole():
    from pvtexmap import uv

    rng = np.random.default_rng(7)
    points = rng.normal(size=(500, 3)) * [3.0, 2.0, 0.1] + [10.0, -4.0, 2.0]
    normals = np.tile([0.0, 0.2, 1.0], (500, 1))
    shift = points.mean(axis=0) + 0.3  # any common point
    whole = uv.plane_moments(points, shift=shift, normals=normals)
    low, high = points[:, 0] < 10.0, points[:, 0] >= 10.0
    parts = [uv.plane_moments(points[m], shift=shift, normals=normals[m]) for m in (low, high)]
    np.testing.assert_allclose(parts[0] + parts[1], whole, rtol=1e-12)
    assert uv.plane_moments(np.zeros((0, 3)), shift=shift).tolist() == [0.0] * 13
    axes = uv.fit_plane(parts[0] + parts[1])
    extent = np.max([uv.plane_extent(points[m], origin=shift, axes=axes) * [-1, 1, -1, 1]
                     for m in (low, high)], axis=0) * [-1, 1, -1, 1]
    origin, point_u, point_v = uv.plane_points(shift, axes, extent)
    given = uv.planar_uv(points, origin=origin, point_u=point_u, point_v=point_v)
    np.testing.assert_allclose(given, uv.planar_uv(points, normals=normals), atol=1e-6)
    with pytest.raises(ValueError, match="no points"):
        uv.fit_plane(np.zeros(13))


def test_axial_extent_of_pieces_is_the_height_range_of_the_whole():
    from pvtexmap import uv

    points = np.random.default_rng(3).normal(size=(300, 3))
    center, axis = np.array([0.1, 0.0, -0.2]), (0.3, 1.0, 0.2)
    los, his = zip(*(uv.axial_extent(half, center=center, up=axis)
                     for half in _halves(points)))
    whole, _ = uv.cylindrical_uv(points, center=center, up=axis)
    split, _ = uv.cylindrical_uv(points, center=center, up=axis,
                                 height_range=(min(los), max(his)))
    np.testing.assert_array_equal(split, whole)  # to the bit
    assert uv.axial_extent(np.zeros((0, 3)), center=center) == (np.inf, -np.inf)
    with pytest.raises(ValueError, match="no extent"):
        uv.cylindrical_uv(points, center=center, height_range=(np.inf, -np.inf))


def test_centroid_sums_of_pieces_add_up_to_the_whole():
    from pvtexmap import uv

    rng = np.random.default_rng(11)
    points = rng.normal(size=(200, 3)) * [1.0, 3.0, 0.5] + [5.0, 0.0, -1.0]
    triangles = rng.integers(0, 200, (300, 3))
    none = np.zeros((0, 3), np.int64)
    parts = uv.centroid_sums(points, triangles[:120]) + uv.centroid_sums(points, triangles[120:])
    np.testing.assert_allclose(parts, uv.centroid_sums(points, triangles), rtol=1e-12)
    # without area, the points count (then no piece has area)
    parts = uv.centroid_sums(points[:80], none) + uv.centroid_sums(points[80:], none)
    np.testing.assert_allclose(parts, uv.centroid_sums(points, none), rtol=1e-12)
    assert uv.centroid_sums(points[:0], none).tolist() == [0.0] * 8  # an empty piece adds 0


@pytest.mark.parametrize("size, ghost_levels", [(2, 0), (3, 0), (2, 1), (3, 1), (3, 2)])
def test_the_default_centre_of_pieces_is_the_centroid_of_the_whole(size, ghost_levels):
    # each piece adds up the cells it owns: counting its ghost cells too would move the
    # centre towards the cuts (three pieces: two cut the sphere symmetrically)
    from pvtexmap.parallel import whole_center
    from pvtexmap.uv import centroid, centroid_sums

    mesh = sphere(theta=25, phi=15, scale=(1.0, 2.0, 0.5))
    surface = meshdata.Surface(mesh)
    whole = centroid(centroid_sums(surface.points, surface.triangles))
    pieces = [cut(mesh, rank, size, ghost_levels) for rank in range(size)]
    centres = run_ranks(size, lambda rank, controller: whole_center(pieces[rank],
                                                                    Ranks(controller)))
    for centre in centres:
        np.testing.assert_allclose(centre, whole, atol=1e-12)
    if ghost_levels and size == 3:
        surfaces = [meshdata.Surface(piece) for piece in pieces]
        sums = sum(centroid_sums(s.points, s.triangles) for s in surfaces)
        assert np.abs(sums[:3] / sums[3] - whole).max() > 1e-5


def test_cube_box_of_the_whole_bounds_is_the_cube_of_the_whole():
    from pvtexmap import uv

    points = np.random.default_rng(5).normal(size=(200, 3)) * [1.0, 3.0, 0.5]
    triangles = np.arange(198).reshape(-1, 3)
    lows, highs = zip(*((half.min(axis=0), half.max(axis=0)) for half in _halves(points)))
    center, half = uv.cube_box(np.min(lows, axis=0), np.max(highs, axis=0))
    np.testing.assert_array_equal(uv.cube_uv(points, triangles, center=center, size=2 * half),
                                  uv.cube_uv(points, triangles))


# --- the reductions ------------------------------------------------------------------------


def test_ranks_reduce_and_fail_together():
    def work(rank, controller):
        ranks = Ranks(controller)
        assert ranks.parallel and ranks.size == 3
        total = ranks.sum(lambda: [rank, 1.0], [0.0, 0.0])
        top = ranks.max(lambda: [-rank, rank], [-np.inf, -np.inf])

        def fails_on_rank_2():
            if rank == 2:
                raise TypeError("rank 2 has a bad piece")
            return [1.0]

        try:
            ranks.max(fails_on_rank_2, [-np.inf])
        except (TypeError, ValueError) as error:
            return total.tolist(), top.tolist(), f"{type(error).__name__}: {error}"

    results = run_ranks(3, work)
    for total, top, _ in results:
        assert total == [3.0, 3.0] and top == [0.0, 2.0]
    assert results[2][2] == "TypeError: rank 2 has a bad piece"
    assert results[0][2] == results[1][2] == (
        "ValueError: another process failed on its piece of the mesh (its error says why)")


def test_one_process_reduces_nothing():
    from vtkmodules.vtkParallelCore import vtkDummyController

    assert not Ranks(None).parallel
    assert not Ranks(vtkDummyController()).parallel


def test_a_real_controller_reduces_vtk_arrays():
    from vtkmodules.vtkParallelCore import vtkDummyController

    controller = vtkDummyController()  # one process: AllReduce is a copy
    send, receive = numpy_to_vtk(np.array([1.0, 2.0]), deep=True), vtkDoubleArray()
    receive.SetNumberOfTuples(2)
    controller.AllReduce(send, receive, vtkCommunicator.MAX_OP)
    assert vtk_to_numpy(receive).tolist() == [1.0, 2.0]


# --- ghost cells and global ids at the data boundary ----------------------------------------


def test_drop_ghost_cells_keeps_the_levels_asked_for():
    mesh = sphere()
    two = cut(mesh, 1, 3, ghost_levels=2)
    two.GetPointData().AddArray(numpy_to_vtk(np.arange(two.GetNumberOfPoints()) * 2.0))
    for keep in (0, 1, 2):
        got = meshdata.drop_ghost_cells(two, keep)
        want = cut(mesh, 1, 3, ghost_levels=keep)
        for data in ("GetCellData", "GetPointData"):
            np.testing.assert_array_equal(
                vtk_to_numpy(getattr(got, data)().GetGlobalIds()),
                vtk_to_numpy(getattr(want, data)().GetGlobalIds()))
        np.testing.assert_array_equal(vtk_to_numpy(got.GetPoints().GetData()),
                                      vtk_to_numpy(want.GetPoints().GetData()))
        np.testing.assert_array_equal(triangles(got), triangles(want))
    assert meshdata.drop_ghost_cells(two, 2) is two  # nothing beyond: the piece itself


def test_drop_ghost_cells_keeps_unused_points_verts_and_lines():
    mesh = pv.PolyData(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [5, 5, 5]]),
                       faces=[3, 0, 1, 2, 3, 1, 3, 2], verts=[1, 0], lines=[2, 0, 3])
    mesh.cell_data["vtkGhostType"] = np.array([0, 1, 0, 1], np.uint8)  # a line and a face
    mesh.point_data["x"] = np.arange(5.0)
    out = pv.wrap(meshdata.drop_ghost_cells(mesh))
    assert out.n_verts == 1 and out.n_lines == 0 and out.n_faces == 1
    np.testing.assert_array_equal(out.point_data["x"], [0.0, 1.0, 2.0, 4.0])  # 3 went
    np.testing.assert_array_equal(out.regular_faces, [[0, 1, 2]])
    np.testing.assert_array_equal(out.cell_data["vtkGhostType"], [0, 0])


def test_split_points_get_no_duplicate_global_ids():
    mesh = sphere()
    out = pv.wrap(ops.spherical(mesh))
    assert out.n_points > mesh.GetNumberOfPoints()
    assert out.GetPointData().GetGlobalIds() is None
    np.testing.assert_array_equal(out.point_data[ORIGINAL_IDS][out.regular_faces],
                                  triangles(mesh))
    # cells keep theirs (one output cell per input cell), and unsplit points too
    np.testing.assert_array_equal(vtk_to_numpy(out.GetCellData().GetGlobalIds()),
                                  np.arange(mesh.GetNumberOfCells()))
    kept = pv.wrap(ops.spherical(mesh, split_seams=False))
    np.testing.assert_array_equal(vtk_to_numpy(kept.GetPointData().GetGlobalIds()),
                                  np.arange(mesh.GetNumberOfPoints()))
    # a piece that splits nothing drops them too, like every other piece (its
    # vtkOriginalPointIds say that the points are copies)
    patch = pv.Plane(center=(0, 0, 1), i_resolution=4, j_resolution=4).triangulate()
    patch.point_data["GlobalIds"] = np.arange(patch.n_points)
    patch.GetPointData().SetActiveGlobalIds("GlobalIds")
    calm = pv.wrap(ops.spherical(patch, center=(0, 0, 0)))  # no wrap, no pole on it
    assert calm.n_points == patch.n_points
    assert calm.GetPointData().GetGlobalIds() is None and ORIGINAL_IDS in calm.point_data


def test_triangulated_polygons_get_no_duplicate_cell_global_ids():
    plane = pv.Plane(i_resolution=2, j_resolution=2)
    plane.cell_data["GlobalIds"] = np.arange(plane.n_cells)
    plane.GetCellData().SetActiveGlobalIds("GlobalIds")
    out = pv.wrap(ops.planar(plane))
    assert out.n_cells == 2 * plane.n_cells
    assert out.GetCellData().GetGlobalIds() is None
