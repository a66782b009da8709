"""Cold start: the first call of each operation in a fresh process.

Bar: each command below, run as ``python -c "..."`` in a new process with no
cache left from an earlier run (Python's bytecode goes to a fresh
``-X pycache_prefix`` folder, so nothing is reused; pvtexmap keeps no cache of
its own, its kernels are compiled at install), finishes in at most 3 s wall on
the 2-core machine, with float32 and with float64 points. The times include
starting Python and importing pyvista and VTK, as a user's script pays them;
the import alone is reported for comparison.

Run: ``python benchmarks/bench_cold_start.py [--repeat 3]`` (the best of
``--repeat`` fresh processes per command is printed, and the worst).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time

SETUP = ("import pyvista as pv, numpy as np\n"
         "from pvtexmap.textures import bumps_normal_map, checker\n"
         "mesh = pv.Sphere()\n"
         "mesh.points = mesh.points.astype(np.{dtype})\n")
COMMANDS = {
    "import pyvista, pvtexmap": "import pyvista, pvtexmap",
    "spherical().tangents()": SETUP + "mesh.texmap.spherical().texmap.tangents()",
    "cube()": SETUP + "mesh.texmap.cube()",
    "atlas()": SETUP + "mesh.texmap.atlas()",
    "sample(img)": SETUP + "mesh.texmap.spherical().texmap.sample(checker(1024, 512))",
    "apply_normal_map(img)": SETUP + "mesh.texmap.spherical().texmap.apply_normal_map("
                                     "bumps_normal_map(1024, 512))",
}


def fresh_process(code):
    """Wall seconds of ``python -c code`` with an empty bytecode cache."""
    with tempfile.TemporaryDirectory() as cache:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-X", f"pycache_prefix={cache}", "-c", code],
                       check=True)
        return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    worst_of_all = 0.0
    for name, code in COMMANDS.items():
        for dtype in ("float32", "float64") if "{dtype}" in code else ("",):
            times = [fresh_process(code.format(dtype=dtype)) for _ in range(args.repeat)]
            label = f"{name} ({dtype} points)" if dtype else name
            if dtype:
                worst_of_all = max(worst_of_all, max(times))
            print(f"{label:44s} best {min(times):5.2f} s, worst {max(times):5.2f} s")
    verdict = "meets" if worst_of_all <= 3.0 else "MISSES"
    print(f"slowest operation: {worst_of_all:.2f} s ({verdict} the 3 s bar)")


if __name__ == "__main__":
    main()
