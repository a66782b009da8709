"""UV mapping speed against VTK's C++ filters on the same mesh, same process.

Bars: ``mesh.texmap.spherical()`` (seams split) at most 0.5x
``vtkTextureMapToSphere`` (which splits nothing); ``mesh.texmap.planar()`` at
most 1.0x ``vtkTextureMapToPlane`` with automatic plane generation.

Run: ``python benchmarks/bench_uv.py [--resolution 1400] [--repeat 10]``
"""

from __future__ import annotations

import argparse

import pyvista as pv
from _timing import interleaved, vtk_filter, warm_memory
from vtkmodules.vtkFiltersTexture import vtkTextureMapToPlane, vtkTextureMapToSphere


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=1400)
    parser.add_argument("--repeat", type=int, default=10)
    args = parser.parse_args()
    mesh = pv.Sphere(theta_resolution=args.resolution, phi_resolution=args.resolution)
    print(f"mesh: pv.Sphere({args.resolution}, {args.resolution}): "
          f"{mesh.n_points} points, {mesh.n_cells} triangles")
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    cases = [
        ("spherical (split seams)", lambda: mesh.texmap.spherical(),
         "vtkTextureMapToSphere", vtk_filter(vtkTextureMapToSphere, mesh,
                                             AutomaticSphereGeneration=True), 0.5),
        ("planar (fitted plane)", lambda: mesh.texmap.planar(),
         "vtkTextureMapToPlane", vtk_filter(vtkTextureMapToPlane, mesh,
                                            AutomaticPlaneGeneration=True), 1.0),
    ]
    for ours_name, ours, peer_name, peer, bar in cases:
        ours_t, peer_t, ours_first = interleaved(ours, peer, args.repeat)
        ratio = ours_t / peer_t
        verdict = "meets" if ratio <= bar else "MISSES"
        print(f"{ours_name:26s} {ours_t * 1e3:8.1f} ms (first call {ours_first * 1e3:.0f} ms)"
              f" | {peer_name} {peer_t * 1e3:8.1f} ms | ratio {ratio:.2f} "
              f"({verdict} the {bar:.1f}x bar)")


if __name__ == "__main__":
    main()
