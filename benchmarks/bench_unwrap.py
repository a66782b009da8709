"""Flattening a terrain patch against the automatic atlas, same mesh, same process.

Bar: ``mesh.texmap.flatten()`` at least 10x faster than
``mesh.texmap.atlas()`` on ``pv.ParametricRandomHills()``. flatten runs PyMeshLab
in a process of its own, so its time includes starting that process and
importing PyMeshLab there; atlas's includes laying xatlas's mirrored charts out
again. Needs PyMeshLab (``pip install 'pvtexmap[meshlab]'``).

Run: ``python benchmarks/bench_unwrap.py [--repeat 3]``
"""

from __future__ import annotations

import argparse

import pyvista as pv
from _timing import interleaved, warm_memory


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    hills = pv.ParametricRandomHills()
    print(f"mesh: pv.ParametricRandomHills(): {hills.n_points} points, {hills.n_cells} triangles")
    print(f"memory warm-up: {warm_memory():.1f} s (see _timing.warm_memory)")
    for method in ("lscm", "harmonic"):
        ours, theirs, first = interleaved(lambda method=method: hills.texmap.flatten(method=method),
                                          lambda: hills.texmap.atlas(), args.repeat)
        ratio = theirs / ours
        verdict = "meets" if ratio >= 10 else "MISSES"
        print(f"flatten(method={method!r}) {ours:6.2f} s (first call {first:.2f} s) | "
              f"atlas() {theirs:6.2f} s | atlas / flatten {ratio:5.1f}x "
              f"({verdict} the 10x bar)")


if __name__ == "__main__":
    main()
