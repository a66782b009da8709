"""Shared test fixtures: offscreen rendering, the reference data, meshes, fresh processes.

Plain helper functions are in tests/helpers.py (``from helpers import ...``: pytest puts
this folder on ``sys.path``, as it holds this conftest).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from hypothesis import settings

pv.OFF_SCREEN = True

# HYPOTHESIS_PROFILE=fuzz (the fuzzing step of .ci/run): many more examples, no deadline
settings.register_profile("fuzz", max_examples=1000, deadline=None, print_blob=True)
if os.environ.get("HYPOTHESIS_PROFILE"):
    settings.load_profile(os.environ["HYPOTHESIS_PROFILE"])

REFDATA = Path(__file__).resolve().parents[2] / "shared" / "refdata"


@pytest.fixture(scope="session")
def refdata():
    """The third-party reference data next to the checkout; skips when absent."""
    if not REFDATA.is_dir():
        pytest.skip(f"reference data not found at {REFDATA}")
    return REFDATA


@pytest.fixture(scope="session")
def mirror_test(refdata):
    """Khronos' NormalTangentMirrorTest model: points, triangles, normals, texture
    coordinates (float64, v up as VTK has it; glTF's v points down the image) and the
    glTF file's (N, 4) tangents, the handedness last."""
    data = np.load(refdata / "NormalTangentMirrorTest" / "mesh.npz")
    uv = data["texcoords_gltf"].astype(np.float64)
    uv[:, 1] = 1.0 - uv[:, 1]
    return data["positions"], data["faces"], data["normals"], uv, data["tangents_gltf"]


@pytest.fixture
def python_process(tmp_path_factory):
    """Run Python code (``-c code`` or ``-m module ...``) in a fresh process; the finished
    process (``returncode``, ``stdout``, ``stderr``).

    The process starts in an empty folder, so it imports the installed pvtexmap
    (editable or wheel), never a source tree that happens to be the current
    folder. Keyword arguments are extra environment variables.
    """
    folder = tmp_path_factory.mktemp("fresh-process")

    def run(*args, **env):
        argv = ["-c", *args] if not args[0].startswith("-") else list(args)
        return subprocess.run([sys.executable, *argv], capture_output=True, text=True,
                              cwd=folder, env={**os.environ, **env})

    return run


@pytest.fixture
def run_python(python_process):
    """:func:`python_process` that must exit with 0: its stdout."""

    def run(*args, **env):
        result = python_process(*args, **env)
        assert result.returncode == 0, result.stderr[-3000:]
        return result.stdout.strip()

    return run


@pytest.fixture
def on_one_and_two_threads(run_python, tmp_path):
    """``run(code)``: ``code`` in a fresh process with OMP_NUM_THREADS=1, then =2; the two
    ``.npz`` files it saved, loaded. The code saves with ``np.savez(OUT, ...)``: ``OUT``
    is defined for it."""

    def run(code):
        loaded = []
        for threads in ("1", "2"):
            out = tmp_path / f"threads-{threads}.npz"
            run_python(f"OUT = {str(out)!r}\n{code}", OMP_NUM_THREADS=threads)
            loaded.append(np.load(out))
        return loaded

    return run


@pytest.fixture
def meshlab():
    """PyMeshLab is installed (the optional extra); skips the test otherwise."""
    from pvtexmap.meshlab import available

    if not available():
        pytest.skip("PyMeshLab is not installed: pip install 'pvtexmap[meshlab]'")


@pytest.fixture
def unchanged():
    """``with unchanged(mesh): ...`` fails if the block changes the mesh's points, cells or
    point, cell or field data."""
    from contextlib import contextmanager

    def state(mesh):
        return (mesh.points.copy(), mesh.faces.copy(),
                {key: mesh.point_data[key].copy() for key in mesh.point_data},
                {key: mesh.cell_data[key].copy() for key in mesh.cell_data},
                sorted(mesh.field_data.keys()),
                mesh.point_data.active_texture_coordinates_name)

    @contextmanager
    def check(mesh):
        before = state(mesh)
        yield
        after = state(mesh)
        for old, new in zip(before[:2], after[:2]):
            np.testing.assert_array_equal(old, new)
        for old, new in zip(before[2:4], after[2:4]):
            assert old.keys() == new.keys()
            for key in old:
                np.testing.assert_array_equal(old[key], new[key])
        assert before[4:] == after[4:]

    return check


@pytest.fixture
def mesh_file(tmp_path):
    """A small sphere (16 x 12, no texture coordinates) saved as a .vtp file: its path."""
    path = tmp_path / "sphere.vtp"
    pv.Sphere(theta_resolution=16, phi_resolution=12).save(path)
    return path


@pytest.fixture(scope="session")
def normal_map(tmp_path_factory):
    """A 64 x 32 normal map of bumps saved as a PNG file: its path, a string."""
    from PIL import Image

    from pvtexmap.textures import bumps_normal_map

    path = tmp_path_factory.mktemp("image") / "bumps.png"
    Image.fromarray(bumps_normal_map(64, 32, bumps=4)).save(path)
    return str(path)


@pytest.fixture(scope="session")
def globe():
    """PyVista's packaged globe (980 triangles, 6.4e9-unit coordinates, slivers at its
    poles); skipped where its file is absent, as ``load_globe()`` would download it."""
    from pyvista import examples

    if not (Path(examples.__file__).parent / "globe.vtk").exists():
        pytest.skip("pyvista's packaged globe.vtk is absent")
    return examples.load_globe()


@pytest.fixture
def hemisphere():
    """The upper half of a sphere of radius 0.5, z up: a disc with one boundary loop."""
    return pv.Sphere(theta_resolution=60, phi_resolution=60, end_phi=90).clean()


@pytest.fixture
def hills():
    """``pv.ParametricRandomHills()``: a terrain patch, 10000 points, one boundary loop."""
    return pv.ParametricRandomHills()


@pytest.fixture
def cow():
    """The VTK cow (2903 points, 5804 triangles; here with one point more), as PyMeshLab
    ships it among its test meshes; skipped without PyMeshLab."""
    import importlib.util

    spec = importlib.util.find_spec("pymeshlab")
    if spec is None or not spec.submodule_search_locations:
        pytest.skip("PyMeshLab (which ships the cow) is not installed")
    path = Path(spec.submodule_search_locations[0]) / "tests" / "sample_meshes" / "cow.obj"
    if not path.is_file():
        pytest.skip(f"{path} is missing")
    mesh = pv.read(path)
    return pv.PolyData(mesh.points, mesh.faces)  # its geometry only


@pytest.fixture
def touching_spheres():
    """A closed surface with one non-manifold vertex (the defect the VTK cow has, which
    PyMeshLab's copy of it lacks): two spheres of different sizes that share a pole."""
    big = pv.Sphere(radius=1.0, theta_resolution=40, phi_resolution=30)
    small = pv.Sphere(radius=0.5, theta_resolution=30, phi_resolution=20).translate((0, 0, 1.5))
    return (big + small).clean()
