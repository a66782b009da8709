"""Compressed glTF: Draco and meshopt GLBs against glTF-Transform's CLI, size and write time.

Bars: ``mesh.texmap.save(..., compress="draco"|"meshopt")`` of the
2-million-point sphere (``pv.Sphere(theta_resolution=1415, phi_resolution=1415)``,
mapped, normals and texture coordinates, a 256x256 texture) is at most 1.1x the
size of the GLB that glTF-Transform's CLI (npm ``@gltf-transform/cli``, 4.x)
writes from the uncompressed GLB with the same quantization (14 position, 10
normal, 12 texture-coordinate bits; for meshopt 8 normal bits, as the CLI's meshopt
command stores normals in 8-bit octahedral rows whatever ``--quantize-normal`` says),
and takes at most the CLI's time (the CLI
reads a file and writes one; pvtexmap writes from the mesh in memory; the
CLI's Node start-up, timed apart with ``--help``, is in its time). Both files
are read back with ``pvtexmap.read`` and their positions compared with the
mesh's (the largest error, against the half step the bits promise).

The CLI is a benchmark peer only: installed with ``npm install
@gltf-transform/cli@4`` into ``--npm-dir`` (a temporary folder by default).

Run: ``python benchmarks/bench_compression.py [--resolution 1415] [--repeat 2] [--npm-dir DIR]``
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyvista as pv

from _timing import warm_memory

import pvtexmap
from pvtexmap.textures import checker

BITS = {"position_bits": 14, "normal_bits": 10, "texcoord_bits": 12}


def gltf_transform(folder):
    """The path of the gltf-transform CLI in ``folder``, installed there when missing."""
    cli = Path(folder) / "node_modules" / ".bin" / "gltf-transform"
    if not cli.exists():
        npm = shutil.which("npm")
        if npm is None:
            raise SystemExit("npm is needed to install @gltf-transform/cli")
        subprocess.run([npm, "install", "--no-audit", "--no-fund", "@gltf-transform/cli@4"],
                       cwd=folder, check=True, capture_output=True)
    return cli


def timed(funcs, repeat):
    """The best time of each of ``funcs`` over ``repeat`` rounds, run in turn in each round
    (on a shared machine the load moves; taking turns gives both the same)."""
    best = [np.inf] * len(funcs)
    for _ in range(repeat):
        for k, func in enumerate(funcs):
            start = time.perf_counter()
            func()
            best[k] = min(best[k], time.perf_counter() - start)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=1415)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--npm-dir", default=None)
    args = parser.parse_args()
    sys.stdout.reconfigure(line_buffering=True)  # each line as it is measured
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    npm_dir = args.npm_dir or tempfile.mkdtemp(prefix="gltf-transform-")
    cli = gltf_transform(npm_dir)
    version = subprocess.run([str(cli), "--version"], capture_output=True, text=True)
    sphere = pv.Sphere(theta_resolution=args.resolution, phi_resolution=args.resolution)
    mesh = sphere.texmap.spherical(up="z")
    texture = checker(256, 256)
    print(f"mesh: {mesh.n_points} points, {mesh.n_cells} triangles; gltf-transform "
          f"{version.stdout.strip().splitlines()[-1]}")
    points = np.asarray(mesh.points, np.float64)
    step = np.ptp(points, axis=0).max() / (2 ** BITS["position_bits"] - 1)
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        plain = folder / "plain.glb"
        mesh.texmap.save(plain, texture=texture)
        start = time.perf_counter()
        subprocess.run([str(cli), "--help"], capture_output=True, check=True)
        print(f"uncompressed GLB: {plain.stat().st_size / 1e6:.2f} MB; the CLI's start-up "
              f"alone: {time.perf_counter() - start:.2f} s")
        for codec in ("draco", "meshopt"):
            # the bits the CLI's file holds: its meshopt command caps normals at 8
            bits = {**BITS, "normal_bits": 8} if codec == "meshopt" else BITS
            flags = [f"--quantize-{name}" for name in ("position", "normal", "texcoord")]
            flags = [value for pair in zip(flags, map(str, bits.values())) for value in pair]
            ours, theirs = folder / f"ours_{codec}.glb", folder / f"theirs_{codec}.glb"
            command = [str(cli), codec, str(plain), str(theirs), *flags]
            ours_time, theirs_time = timed(
                [lambda ours=ours, codec=codec, bits=bits: mesh.texmap.save(
                    ours, texture=texture, compress=codec, **bits),
                 lambda command=command: subprocess.run(command, check=True,
                                                        capture_output=True)], args.repeat)
            sizes = ours.stat().st_size, theirs.stat().st_size
            errors = []
            for path in (ours, theirs):
                back = np.asarray(pvtexmap.read(path).mesh.points, np.float64)
                # the same vertex count decoded; the error of each point against the nearest
                # of the mesh's own, on a sample (the codecs reorder vertices)
                sample = back[:: max(1, back.shape[0] // 2000)]
                nearest = np.array([np.abs(points - p).sum(axis=1).argmin() for p in sample])
                errors.append((back.shape[0], np.abs(sample - points[nearest]).max()))
            print(f"{codec:8s} size  pvtexmap {sizes[0] / 1e6:7.2f} MB  gltf-transform "
                  f"{sizes[1] / 1e6:7.2f} MB  ratio {sizes[0] / sizes[1]:.3f} (bar <= 1.1)")
            print(f"{codec:8s} write pvtexmap {ours_time:7.2f} s   gltf-transform "
                  f"{theirs_time:7.2f} s   ratio {ours_time / theirs_time:.3f} (bar <= 1)")
            for name, (count, error) in zip(("pvtexmap", "gltf-transform"), errors):
                print(f"{codec:8s} {name}: {count} vertices read back, largest position "
                      f"error {error:.2e} (half step {step / 2:.2e})")


if __name__ == "__main__":
    main()
