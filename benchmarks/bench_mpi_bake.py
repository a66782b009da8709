"""Measure how a normal-map bake scales with MPI processes: 1 rank against 2.

A 2048^2 normal map of a procedural height field (5 million triangles by
default: ``z = h(x, y)`` over the unit square, a grid of quads cut in two, with
its exact point normals) baked on a 32 x 32 plane under it. ParaView's
``pvbatch`` runs it on one process and under ``mpiexec -n 2 pvbatch
--symmetric``, each process with one thread (``OMP_NUM_THREADS=1``, so the
processes are the only parallelism). Every process makes its own piece of both
meshes (rows of the grid, with point and cell GlobalIds), as a parallel reader
would, and then runs ``BakeNormalMap``: the plane is gathered onto every
process, each casts every texel's ray at its own piece of the height field, and
the nearest hits are reduced. The two images are checked equal bit for bit.

It prints the bake's wall time on each (the slowest process's), their ratio
(the bar: at most 0.65), the largest per-process peak resident memory during
the bake (its pieces held) against the one process's (the bar: at most 0.6;
also without the memory each process had before it made its pieces, ParaView's
own, and the whole process's peak, making the pieces too), and the parts that do not
shrink with the processes, measured on two: the texel work every process
repeats (the same bake of a two-triangle surface), the gather of the plane
onto every process, and the reduction of the hits (the nearest-hit and the
value reductions of a 2048^2 image). From these it projects the wall time
to 64 processes: the texel work plus the ray work divided by N, plus the
gather, which grows with N - 1 (process 0 sends the plane to each), and the
reduction, which grows with log2(N) (MPI's allreduce is a tree).

pvtexmap must be built for ParaView's Python (the README's "In ParaView and
under MPI"); give that folder with ``--site`` or ``PVTEXMAP_PARAVIEW_SITE``.
It takes a few minutes and about 3 GB of memory at 5 million triangles.

Run: ``python benchmarks/bench_mpi_bake.py --site FOLDER [--triangles 5000000] [--size 2048]``
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

LOW_CELLS = 32  # quads per side of the plane the map is baked on
AMPLITUDE = 0.01  # of the height field (the rays look 5% of its diagonal either way)


def height(x, y):
    """The height field and its gradient: two waves across each other."""
    a, b = 2 * np.pi * 23, 2 * np.pi * 37
    z = AMPLITUDE * (np.sin(a * x) * np.sin(a * y) + 0.5 * np.sin(b * x + b * y))
    dx = AMPLITUDE * (a * np.cos(a * x) * np.sin(a * y) + 0.5 * b * np.cos(b * x + b * y))
    dy = AMPLITUDE * (a * np.sin(a * x) * np.cos(a * y) + 0.5 * b * np.cos(b * x + b * y))
    return z, dx, dy


def grid_piece(cells, rank, size, *, z=None):
    """Rows of quads ``[rank * cells / size, (rank + 1) * cells / size)`` of a ``cells``^2
    grid over the unit square, cut into triangles, as a vtkPolyData with point and cell
    GlobalIds (their indices in the whole grid) and, with ``z`` (the height field), its
    heights and exact normals; without, the plane z = -AMPLITUDE / 2 with texture
    coordinates (u, v) = (x, y)."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData

    def named(values, name):
        array = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
        array.SetName(name)
        return array

    first, last = rank * cells // size, (rank + 1) * cells // size
    piece = vtkPolyData()
    if last == first:
        return piece
    side = cells + 1
    rows = np.arange(first, last + 1)
    x = np.tile(np.arange(side) / cells, rows.size)
    y = np.repeat(rows / cells, side)
    ids = np.repeat(rows, side) * side + np.tile(np.arange(side), rows.size)
    if z is None:
        points = np.column_stack([x, y, np.full(x.size, -AMPLITUDE / 2)])
    else:
        heights, dx, dy = z(x, y)
        points = np.column_stack([x, y, heights])
        normals = np.column_stack([-dx, -dy, np.ones(x.size)])
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        del heights, dx, dy
    vtk_points = vtkPoints()
    vtk_points.SetData(named(points.astype(np.float32), "Points"))
    piece.SetPoints(vtk_points)
    del points
    column = np.arange(cells)
    corner = ((np.arange(last - first) * side)[:, None] + column).ravel()  # local lower-left
    quads = np.column_stack([corner, corner + 1, corner + side + 1, corner + side])
    triangles = np.column_stack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]).reshape(-1, 3)
    del quads, corner
    polys = vtkCellArray()
    polys.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 3 * len(triangles) + 1, 3), deep=True),
                  numpy_to_vtkIdTypeArray(triangles.ravel(), deep=True))
    piece.SetPolys(polys)
    piece.GetPointData().SetGlobalIds(named(ids, "GlobalIds"))
    piece.GetCellData().SetGlobalIds(named(2 * first * cells + np.arange(len(triangles)),
                                           "GlobalIds"))
    if z is None:
        piece.GetPointData().SetTCoords(named(np.column_stack([x, y]).astype(np.float32),
                                              "Texture Coordinates"))
    else:
        piece.GetPointData().SetNormals(named(normals.astype(np.float32), "Normals"))
    return piece


def _rss_mb(field="VmRSS"):
    """This process's resident memory now (``VmHWM``: its peak), MB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(f"{field}:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _reset_peak():
    """Start the peak (VmHWM) again from the memory held now (Linux 4.0 and later)."""
    Path("/proc/self/clear_refs").write_text("5")


def worker(triangles, size, out):
    """One process of the pvbatch run: make its pieces, bake, time the parts."""
    import resource

    from vtkmodules.vtkParallelCore import vtkMultiProcessController

    from pvtexmap import filters
    from pvtexmap.imagedata import read_image
    from pvtexmap.parallel import Ranks, _everywhere, _Pieces

    controller = vtkMultiProcessController.GetGlobalController()
    rank, ranks = controller.GetLocalProcessId(), controller.GetNumberOfProcesses()
    before = _rss_mb()
    cells = round(math.sqrt(triangles / 2))
    high = grid_piece(cells, rank, ranks, z=height)
    low = grid_piece(LOW_CELLS, rank, ranks)

    def bake(detailed):
        alg = filters.BakeNormalMap()
        alg.SetSize(size)
        alg.SetInputData(low)
        alg.SetInputDataObject(1, detailed)
        controller.Barrier()
        _reset_peak()  # the bake's own peak, not the pieces' making
        start = time.perf_counter()
        alg.Update()
        controller.Barrier()
        return time.perf_counter() - start, read_image(alg.GetOutput())

    held = _rss_mb()  # the process with its pieces
    seconds, image = bake(high)
    peak = _rss_mb("VmHWM")
    process_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    np.save(Path(out) / f"image-{ranks}-{rank}.npy", image)
    # what every process repeats whatever its piece: the same bake of a surface of two
    # triangles (the high field's own plane, at the same distance)
    flat = grid_piece(1, rank, ranks, z=lambda x, y: (np.zeros_like(x),) * 3)
    texels, _ = bake(flat)
    parts = Ranks(controller)
    gather = reduce = 0.0
    if ranks > 1:
        controller.Barrier()
        start = time.perf_counter()
        _everywhere(low, parts, "the benchmark")
        gather = time.perf_counter() - start
        pieces = _Pieces(parts, None, None, np.zeros((2, 3)))  # hits on triangle 0
        count = size * size
        distance = np.random.default_rng(rank).random(count)
        controller.Barrier()
        start = time.perf_counter()
        won = pieces.nearest(distance, np.zeros(count, np.int64))
        pieces.merged(np.zeros((count, 3), np.float32), won)
        pieces.merged(np.zeros(count, np.uint8), won)
        reduce = time.perf_counter() - start
    print(f"RESULT ranks={ranks} rank={rank} bake={seconds:.3f} texels={texels:.3f} "
          f"gather={gather:.4f} reduce={reduce:.4f} peak={peak:.0f} held={held:.0f} "
          f"before={before:.0f} process={process_peak:.0f} "
          f"triangles={high.GetNumberOfCells()}", flush=True)


def _mpiexec(ranks):
    command = [shutil.which("mpiexec"), "-n", str(ranks)]
    version = subprocess.run(command[:1] + ["--version"], capture_output=True, text=True).stdout
    if "Open MPI" in version or "OpenRTE" in version:
        command.append("--oversubscribe")
        if os.geteuid() == 0:
            command.append("--allow-run-as-root")
    return command


def run(ranks, site, triangles, size, out):
    """The RESULT lines of a pvbatch run on ``ranks`` processes, one dict per process."""
    pvbatch = shutil.which("pvbatch")
    command = [pvbatch] if ranks == 1 else [*_mpiexec(ranks), pvbatch, "--symmetric"]
    env = {**os.environ, "PYTHONPATH": str(site), "OMP_NUM_THREADS": "1"}
    done = subprocess.run([*command, __file__, "--worker", str(out), "--triangles",
                           str(triangles), "--size", str(size)], env=env, capture_output=True,
                          text=True)
    if done.returncode:
        raise SystemExit(f"pvbatch on {ranks} rank(s) failed:\n{done.stdout[-3000:]}\n"
                         f"{done.stderr[-3000:]}")
    found = [dict(re.findall(r"(\w+)=([\d.]+)", line)) for line in done.stdout.splitlines()
             if line.startswith("RESULT")]
    return [{key: float(value) for key, value in part.items()} for part in found]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--site", default=os.environ.get("PVTEXMAP_PARAVIEW_SITE"),
                        help="pvtexmap built for ParaView's Python")
    parser.add_argument("--triangles", type=int, default=5_000_000)
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:  # under pvbatch, which must end the script itself (MPI's finalize)
        worker(args.triangles, args.size, args.worker)
        return
    if not args.site or shutil.which("pvbatch") is None or shutil.which("mpiexec") is None:
        raise SystemExit("needs pvbatch, mpiexec and --site (pvtexmap built for ParaView)")
    with tempfile.TemporaryDirectory() as out:
        one, = run(1, args.site, args.triangles, args.size, out)
        two = run(2, args.site, args.triangles, args.size, out)
        first = np.load(Path(out) / "image-1-0.npy")
        same = all(np.load(Path(out) / f"image-2-{rank}.npy").tobytes() == first.tobytes()
                   for rank in range(2))
    wall = max(part["bake"] for part in two)
    peak = max(part["peak"] for part in two)
    grown = max(part["peak"] - part["before"] for part in two)
    process = max(part["process"] for part in two)
    split = " + ".join(f"{int(part['triangles']):,}" for part in two)
    print(f"normal map {args.size}^2 of {int(one['triangles']):,} triangles ({split} on 2 "
          f"ranks), OMP_NUM_THREADS=1; 2 ranks' images equal to 1 rank's bit for bit: {same}")
    print(f"wall time     1 rank {one['bake']:7.2f} s   2 ranks {wall:7.2f} s   "
          f"ratio {wall / one['bake']:.3f} (bar <= 0.65)")
    print(f"peak RSS      1 rank {one['peak']:7.0f} MB  2 ranks {peak:7.0f} MB  "
          f"ratio {peak / one['peak']:.3f} (bar <= 0.6; in the bake, its pieces held)")
    print(f"  above ParaView's own: 1 rank {one['peak'] - one['before']:7.0f} MB  2 ranks "
          f"{grown:7.0f} MB  ratio {grown / (one['peak'] - one['before']):.3f}")
    print(f"  the whole process's (making the pieces too): 1 rank {one['process']:7.0f} MB  "
          f"2 ranks {process:7.0f} MB  ratio {process / one['process']:.3f}")
    texels = one["texels"]  # on one rank: no exchange in it
    gather = max(part["gather"] for part in two)
    reduce = max(part["reduce"] for part in two)
    rays = one["bake"] - one["texels"]  # what the ranks divide between them
    print(f"parts (2 ranks): texel work every rank repeats {texels:.2f} s, gather of the "
          f"plane {gather * 1e3:.1f} ms, reduction of the hits {reduce * 1e3:.1f} ms; "
          f"serial fraction {(texels + gather + reduce) / one['bake']:.3f}")
    print(" ranks  projected s  speed-up")
    for ranks in (1, 2, 4, 8, 16, 32, 64):
        seconds = (texels + rays / ranks + gather * (ranks - 1) + reduce * math.log2(ranks)
                   if ranks > 1 else one["bake"])
        print(f"{ranks:6d}  {seconds:11.2f}  {one['bake'] / seconds:8.2f}")


if __name__ == "__main__":
    main()
