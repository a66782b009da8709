"""Measure the peak memory of each bake per texel, against the estimate the bakes check.

Each bake runs in a fresh process on a plane whose texture is fully covered
(every texel in a chart: the most a layout can cost), and the growth of the
process's peak resident memory across the one call (``ru_maxrss``: numpy's
arrays, the compiled kernels' buffers and VTK's alike) is divided by the
texels. The constants of :mod:`pvtexmap.bake` (``NORMAL_MAP_TEXEL_BYTES`` and
the others) are the larger of these figures at 2048^2 and 4096^2 texels and of
tracemalloc's peak (which also counts pages numpy asked for but never touched),
rounded up; the script prints each measured figure, the estimate and their
ratio (at most 1 where the estimate holds). The meshes are small (1,800 and 180,000
triangles), so the texels dominate. Mind the machine's memory: at 4096^2 the
three-view bake takes 12 GB.

Run: ``python benchmarks/bench_bake_memory.py [--sizes 2048 4096]``
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import warnings

import numpy as np

CASES = ("normal map", "normal map float32", "arrays: 1 scalar", "arrays: 1 vector",
         "arrays: 2 scalars", "arrays: 1 scalar from a source", "arrays: 1 scalar, cmap",
         "transfer texture", "views: 1", "views: 3")


def estimate(case):
    from pvtexmap import bake

    arrays = bake.ARRAYS_TEXEL_BYTES
    return {
        "normal map": bake.NORMAL_MAP_TEXEL_BYTES,
        "normal map float32": bake.FLOAT_NORMAL_MAP_TEXEL_BYTES,
        "arrays: 1 scalar": arrays + bake.COMPONENT_TEXEL_BYTES,
        "arrays: 1 vector": arrays + 3 * bake.COMPONENT_TEXEL_BYTES,
        "arrays: 2 scalars": arrays + 2 * bake.COMPONENT_TEXEL_BYTES,
        "arrays: 1 scalar from a source": (arrays + bake.COMPONENT_TEXEL_BYTES
                                           + bake.SOURCE_TEXEL_BYTES),
        "arrays: 1 scalar, cmap": arrays + bake.COMPONENT_TEXEL_BYTES,
        "transfer texture": bake.TRANSFER_TEXEL_BYTES,
        "views: 1": bake.VIEWS_TEXEL_BYTES + bake.VIEW_TEXEL_BYTES,
        "views: 3": bake.VIEWS_TEXEL_BYTES + 3 * bake.VIEW_TEXEL_BYTES,
    }[case]


def child(case, size):
    """Run one bake; print the peak memory growth in bytes per texel."""
    import pyvista as pv

    from pvtexmap import ops
    from pvtexmap.camera import camera_from_view
    from pvtexmap.textures import checker

    warnings.simplefilter("ignore")
    low = pv.Plane(i_resolution=30, j_resolution=30).triangulate().texmap.planar()
    low = low.texmap.tangents()
    low["s"] = low.points[:, 0].copy()
    low["t"] = low.points[:, 1].copy()
    low["v"] = low.points.copy()
    high = pv.Plane(i_resolution=300, j_resolution=300).triangulate()
    high.points[:, 2] = 0.01 * np.sin(20 * high.points[:, 0])
    high = high.compute_normals()
    texture = checker(512, 512)
    camera = camera_from_view((0, 0, 3), (0, 0, 0), (0, 1, 0), 30, (640, 480))
    photo = np.zeros((480, 640, 3), np.uint8)
    options = {"size": size, "check_memory": False}
    run = {
        "normal map": lambda: ops.bake_normal_map(low, high=high, **options),
        "normal map float32": lambda: ops.bake_normal_map(low, high=high, dtype="float32",
                                                          **options),
        "arrays: 1 scalar": lambda: ops.bake(low, arrays="s", **options),
        "arrays: 1 vector": lambda: ops.bake(low, arrays="v", **options),
        "arrays: 2 scalars": lambda: ops.bake(low, arrays=["s", "t"], **options),
        "arrays: 1 scalar from a source": lambda: ops.bake(low, source=low.copy(), arrays="s",
                                                           **options),
        "arrays: 1 scalar, cmap": lambda: ops.bake(low, arrays="s", cmap="viridis", **options),
        "transfer texture": lambda: ops.transfer_texture(low, source=low.copy(),
                                                         texture=texture, **options),
        "views: 1": lambda: ops.bake_views(low, views=[(photo, camera)], **options),
        "views: 3": lambda: ops.bake_views(low, views=[(photo, camera)] * 3, **options),
    }[case]
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    run()
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print((after - before) * 1024 / size**2)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[2048])
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child[0], int(args.child[1]))
        return
    print(f"{'bake':<32} {'size':>6} {'measured':>9} {'estimate':>9} {'ratio':>6}  (bytes/texel)")
    for case in CASES:
        for size in args.sizes:
            out = subprocess.run([sys.executable, __file__, "--child", case, str(size)],
                                 capture_output=True, text=True, check=True)
            measured = float(out.stdout.split()[-1])
            expected = estimate(case)
            print(f"{case:<32} {size:>6} {measured:9.1f} {expected:9d} "
                  f"{measured / expected:6.2f}")


if __name__ == "__main__":
    main()
