"""Run by ParaView's pvbatch (tests/test_paraview.py): every filter of the operation table on
pieces, under MPI.

``pvbatch paraview_sweep.py OUT IMAGE`` (one rank) or ``mpiexec -n N pvbatch --symmetric
paraview_sweep.py OUT IMAGE``: each filter of :data:`pvtexmap.operations.OPERATIONS` (so a
new operation is swept without a line here), given what its required options need
(:func:`inputs`: by the option's kind, a second mesh split as the first one is) and small
images, runs on this rank's piece of a mapped spherical cap from each of two sources
(tests/pieces.py's, cut in the order of the global ids, and a serial reader spread by
vtkRedistributeDataSetFilter with ParaView's ghost cells generator) and writes what this
rank got: ``OUT/<source>/<Filter>-<rank>.vtp`` (a mesh) or ``.vti`` (an image), the
writer's file ``OUT/<source>/<Filter>.glb``, and ``OUT/<source>/errors-<rank>.json``, the
errors each filter reported on this rank.
"""

import json
import sys
from pathlib import Path

import numpy as np
from helpers import vtk_messages, vtk_quiet
from paraview_pieces import SOURCES
from pieces import QueryPieces, sphere
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter, vtkXMLPolyDataWriter
from vtkmodules.vtkParallelCore import vtkMultiProcessController

from pvtexmap import filters, ops
from pvtexmap.operations import OPERATIONS

BAKED = 32  # texels a side of every image made
# 4 in front of the sphere, looking at it, for a 64 x 32 photo
CAMERA = {"K": [[60.0, 0, 31.5], [0, 60, 15.5], [0, 0, 1]],
          "R": [[1.0, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0.0, 0, 4], "image_size": [64, 32]}


def _array(values, name):
    array = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
    array.SetName(name)
    return array


def low():
    """The mesh every filter gets: a spherical cap (a disk, so the flattening takes it) with
    planar texture coordinates (no seam, so no two points share a position: VTK 9.2's
    redistribution and ghost cells, without point GlobalIds, join points by position), a
    point scalar ("height", the active scalars) and point and cell GlobalIds."""
    mapped = ops.planar(sphere(theta=24, phi=16, end_phi=110))
    data = mapped.GetPointData()
    data.SetGlobalIds(_array(np.arange(mapped.GetNumberOfPoints()), "GlobalIds"))
    data.SetScalars(_array(vtk_to_numpy(mapped.GetPoints().GetData())[:, 2], "height"))
    return mapped


def inputs(entry, out, image):
    """What a filter of ``entry`` is given: ``{port option: mesh}`` for its second meshes
    (the detailed mesh, split as the mesh is; the points and texture coordinates to look
    up, in chunks per piece) and ``{setter: value}`` for its other required options and
    the size of an image."""
    meshes, values = {}, {}
    for option in entry.offered("vtk"):
        if option.kind == "mesh" and option.name == "high":
            meshes[option.name] = sphere(theta=48, phi=32, end_phi=110)
        elif option.kind == "mesh" and option.required and option.name == "source":
            meshes[option.name] = low()
        elif option.kind == "mesh" and option.name == "points":
            meshes[option.name] = np.random.default_rng(28).uniform(-0.8, 0.8, (150, 3))
        elif option.kind == "mesh" and option.name == "uv":
            grid = np.stack(np.meshgrid(np.linspace(0, 1, 15), np.linspace(0, 1, 11)), -1)
            meshes[option.name] = grid.reshape(-1, 2)
        elif option.kind == "mesh" and option.required:
            raise SystemExit(f"{entry.vtk}: no second mesh {option.name} to give it")
        elif option.kind == "image" and option.required:
            values[option.name] = image if option.name == "texture" else np.outer(
                np.hanning(16), np.hanning(16)).astype(np.float32) * 0.05
        elif option.kind == "camera" and option.required:
            values[option.name] = CAMERA
        elif option.kind == "views":
            values[option.name] = [(image, CAMERA)]
        elif option.kind == "path":
            values[option.name] = str(out / f"{entry.vtk}.glb")
        elif option.kind == "size" and entry.output == "image":
            values[option.name] = (BAKED, BAKED)
        elif option.required:
            raise SystemExit(f"{entry.vtk}: no value for its option {option.name}")
    return meshes, {entry.option(name).camel: value for name, value in values.items()}


def run(entry, make_source, out, image, rank, size):
    """One filter on this rank's piece: its errors; what it made written to ``out``."""
    meshes, values = inputs(entry, out, image)
    alg = getattr(filters, entry.vtk)()
    for setter, value in values.items():
        getattr(alg, f"Set{setter}")(value)
    kept = []  # the Python algorithms upstream: kept while the pipeline runs
    ports = [option.name for option in entry.offered("vtk") if option.kind == "mesh"]
    for name, given in meshes.items():
        if isinstance(given, np.ndarray):
            upstream = (QueryPieces(given) if given.shape[1] == 3 else
                        QueryPieces(np.zeros((len(given), 3)), given))
        else:
            upstream, more = make_source(given)
            kept.extend(more)
        kept.append(upstream)
        alg.SetInputConnection(1 + ports.index(name), upstream.GetOutputPort())
    source, more = make_source(low())
    kept.extend([source, *more])
    alg.SetInputConnection(source.GetOutputPort())
    errors = vtk_messages(alg)
    with vtk_quiet():
        if entry.output == "file":
            alg.Write()
        else:
            alg.UpdatePiece(rank, size, 0)
    if entry.output != "file":
        writer = (vtkXMLPolyDataWriter() if entry.output == "mesh" else vtkXMLImageDataWriter())
        writer.SetInputData(alg.GetOutputDataObject(0))
        suffix = "vtp" if entry.output == "mesh" else "vti"
        writer.SetFileName(str(out / f"{entry.vtk}-{rank}.{suffix}"))
        writer.Write()
    return errors


def main(out, image):
    controller = vtkMultiProcessController.GetGlobalController()  # None outside pvbatch
    rank, size = ((controller.GetLocalProcessId(), controller.GetNumberOfProcesses())
                  if controller is not None else (0, 1))
    for source_name, make_source in SOURCES.items():
        folder = Path(out) / source_name
        folder.mkdir(exist_ok=True)
        errors = {entry.vtk: run(entry, make_source, folder, image, rank, size)
                  for entry in OPERATIONS}
        (folder / f"errors-{rank}.json").write_text(json.dumps(errors))
    print(f"rank {rank} of {size}: swept {len(OPERATIONS)} filters")


if __name__ == "__main__":
    main(*sys.argv[1:3])
