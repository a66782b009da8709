"""Time the chain from an unmapped detailed mesh to a GLB with a baked normal map.

The steps of the chain in the baking docs (``docs/api/bake.rst``) and the
gallery's ``plot_bake_chain.py``, on the same mesh: a sphere of 100,000
triangles with bumps along its normals, no texture coordinates, decimated to
5,000 triangles (an atlas of the 5,000 takes about a second; of the 100,000 it
would take most of a minute), unwrapped, given tangent frames, baked into a
1024 x 1024 normal map and written as a GLB. Prints each step's time, the
total and the bar (10 s on two cores). Run with ``python benchmarks/bench_chain.py``.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
import pyvista as pv

import pvtexmap  # noqa: F401  (registers mesh.texmap)

BAR = 10.0  # seconds, the whole chain


def detailed_mesh():
    """The docs' detailed mesh: 100,000 triangles, bumps of 2% of the radius, no UVs."""
    detailed = pv.Sphere(theta_resolution=250, phi_resolution=202)
    direction = detailed.points / np.linalg.norm(detailed.points, axis=1)[:, None]
    bumps = np.prod(np.sin(30 * direction), axis=1)
    detailed.points = direction * (0.5 + 0.01 * bumps)[:, None]
    detailed.clear_data()  # the sphere's normals no longer fit its points
    return detailed


def main():
    detailed = detailed_mesh()
    print(f"detailed mesh: {detailed.n_cells} triangles, no texture coordinates")
    times = {}
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        low = detailed.texmap.decimate(0.95)
        times["decimate 100k -> 5k"] = time.perf_counter() - start
        start = time.perf_counter()
        low = low.texmap.atlas()
        times["atlas"] = time.perf_counter() - start
        start = time.perf_counter()
        low = low.texmap.tangents()
        times["tangents"] = time.perf_counter() - start
        start = time.perf_counter()
        image, mask = low.texmap.bake_normal_map(detailed, size=1024)
        times["bake 1024 x 1024"] = time.perf_counter() - start
        start = time.perf_counter()
        low.texmap.save(Path(folder) / "low.glb", normal_map=image)
        times["save GLB"] = time.perf_counter() - start
    print(f"low mesh: {low.n_cells} triangles, {low.n_points} points")
    for step, seconds in times.items():
        print(f"  {step:<22} {seconds:6.2f} s")
    total = sum(times.values())
    verdict = "met" if total < BAR else "MISSED"
    print(f"  {'total':<22} {total:6.2f} s   (bar {BAR:g} s: {verdict}, {total / BAR:.2f} of it)")


if __name__ == "__main__":
    main()
