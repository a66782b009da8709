"""The layers go one way: front ends -> ops -> data boundary -> core -> kernels.

DESIGN.md draws them; these tests keep them so: what each module imports, where
array names are spelled, and that an operation reads its inputs once.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

import pvtexmap
from pvtexmap import names, ops
from pvtexmap.textures import bumps_normal_map

PACKAGE = Path(pvtexmap.__file__).parent
CORE = ("uv", "seams", "tangents", "sampling", "normalmap", "atlas", "textures", "names", "bake",
        "_checks", "topology", "quality", "camera", "memory")
BOUNDARY = ("meshdata", "imagedata", "textured", "objfile", "gltffile", "camerafile")


def imports(module):
    """Top-level names a module imports (relative ones as '.name')."""
    tree = ast.parse((PACKAGE / f"{module}.py").read_text())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module is None:  # from . import x
            found.update("." * node.level + alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            found.add("." * node.level + node.module.split(".")[0])
    return found - {"__future__"}


@pytest.mark.parametrize("module", CORE)
def test_core_modules_import_numpy_and_each_other_only(module):
    outside = {name for name in imports(module) if not name.startswith(".")}
    assert outside <= {"numpy", "typing", "xatlas", "math", "warnings", "os"}, outside
    assert not {".meshdata", ".imagedata", ".ops", ".accessor", ".plotting"} & imports(module)


def test_textures_import_nothing_heavier_than_numpy():
    assert imports("textures") == {"numpy", "._checks", ".names"}


def test_importing_the_core_loads_no_vtk_and_no_pyvista(run_python):
    code = ("import sys, numpy as np\n"
            "import pvtexmap, pvtexmap.textures\n"
            "uv, _ = pvtexmap.spherical_uv(np.random.rand(50, 3))\n"
            "pvtexmap.sample_texture(pvtexmap.textures.checker(8, 8), uv)\n"
            "print(sorted(m for m in ('vtkmodules', 'pyvista') if m in sys.modules))")
    assert run_python(code) == "[]"


@pytest.mark.parametrize("module", BOUNDARY)
def test_the_boundary_imports_no_pyvista_and_no_policy(module):
    found = imports(module)
    assert "pyvista" not in found
    assert not {".tangents", ".ops", ".uv", ".normalmap", ".sampling"} & found


def test_plotting_calls_ops_not_the_accessor():
    source = (PACKAGE / "plotting.py").read_text()
    tree = ast.parse(source)
    accessor_calls = [node.lineno for node in ast.walk(tree)
                      if isinstance(node, ast.Attribute) and node.attr == "texmap"]
    assert accessor_calls == []
    assert ".ops" in imports("plotting")


def _string_constants(module):
    tree = ast.parse((PACKAGE / f"{module}.py").read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef))
                  and node.body and isinstance(node.body[0], ast.Expr)}
    return {node.value for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str)
            and id(node) not in docstrings}


def test_array_names_are_spelled_in_one_place():
    spelled = {names.TCOORDS, names.NORMALS, names.TANGENTS, names.BITANGENTS,
               names.HANDEDNESS, names.GEOMETRIC_NORMALS, names.ORIGINAL_IDS, names.CHART_IDS,
               names.ATLAS_SIZE, *names.DISTORTION_ARRAYS}
    for path in sorted(PACKAGE.glob("*.py")) + [PACKAGE.parent / "filters" / "__init__.py"]:
        if path.stem == "names" or not path.is_file():
            continue
        module = path.stem if path.parent == PACKAGE else None
        if module is None:
            continue
        assert not spelled & _string_constants(module), f"{path.name} spells an array name"


@pytest.fixture
def count_reads(monkeypatch):
    """How often an operation reads images and meshes through the boundary."""
    counts = {"read_image": 0, "Surface": 0}
    real_read, real_init = ops.read_image, ops.Surface.__init__

    def read(*args, **kwargs):
        counts["read_image"] += 1
        return real_read(*args, **kwargs)

    def init(self, *args, **kwargs):
        counts["Surface"] += 1
        real_init(self, *args, **kwargs)

    monkeypatch.setattr(ops, "read_image", read)
    monkeypatch.setattr(ops.Surface, "__init__", init)
    return counts


def test_apply_normal_map_reads_its_image_and_mesh_once(count_reads, tmp_path):
    from PIL import Image

    path = tmp_path / "bumps.png"
    Image.fromarray(bumps_normal_map(64, 32, bumps=4)).save(path)
    mesh = pv.Sphere(theta_resolution=24, phi_resolution=16).texmap.spherical()
    count_reads.update(read_image=0, Surface=0)
    out = pv.wrap(ops.apply_normal_map(mesh, texture=path))  # computes the tangents too
    assert count_reads == {"read_image": 1, "Surface": 1}
    assert names.TANGENTS in out.point_data and names.GEOMETRIC_NORMALS in out.point_data


def test_the_core_refuses_what_the_boundary_reads():
    with pytest.raises(TypeError, match="pvtexmap.imagedata.read_image"):
        pvtexmap.decode_normal_map("bumps.png")
    with pytest.raises(TypeError, match="pvtexmap.imagedata.read_image"):
        pvtexmap.sample_texture(pv.Texture(np.zeros((2, 2, 3), np.uint8)), [[0.5, 0.5]])
