"""What counting UV overlaps adds to judging a layout, same mesh, same process.

``quality.uv_overlaps`` (the ``"UV Overlap"`` cell array of ``distortion()``)
against ``uv_distortion`` (the rest of the per-cell judgement) on the same
triangles: the atlas of the cow-sized sphere that xatlas unwraps in seconds, and
the spherical map of a 2-million-triangle sphere, on a 1024 x 1024 grid (the
default) and on a 4096 x 4096 texture.

Run: ``python benchmarks/bench_quality.py [--repeat 5]``
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
import pyvista as pv
from _timing import interleaved, warm_memory

from pvtexmap.quality import uv_distortion, uv_overlaps


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the atlas's own overlap count
        small = pv.Sphere(theta_resolution=80, phi_resolution=40).texmap.atlas()
    big = pv.Sphere(theta_resolution=1000, phi_resolution=1000).texmap.spherical()
    for label, mesh in (("atlas of a sphere", small), ("spherical map", big)):
        tri = mesh.regular_faces
        corner_uv = np.asarray(mesh.active_texture_coordinates, np.float64)[tri]
        for size in ((1024, 1024), (4096, 4096)):
            ours, theirs, first = interleaved(
                lambda corner_uv=corner_uv, size=size: uv_overlaps(corner_uv, size),
                lambda mesh=mesh, tri=tri, corner_uv=corner_uv, size=size: uv_distortion(
                    mesh.points, tri, corner_uv, size=size), args.repeat)
            pairs = int(uv_overlaps(corner_uv, size).sum()) // 2
            print(f"{label} ({tri.shape[0]} triangles, {size[0]} x {size[1]}): "
                  f"uv_overlaps {1e3 * ours:7.1f} ms (first {1e3 * first:.1f} ms, {pairs} "
                  f"pairs) | uv_distortion {1e3 * theirs:7.1f} ms | overlaps / distortion "
                  f"{ours / theirs:4.2f}x")


if __name__ == "__main__":
    main()
