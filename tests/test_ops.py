"""pvtexmap.ops is a package by topic that does no boundary work of its own.

Each operation lives in the submodule its entry in the operation table names,
the package only re-exports them, and no ops module reads files or touches VTK
or pyvista itself: meshes, images and cameras come through meshdata,
imagedata and camerafile.
"""

from __future__ import annotations

import ast
import inspect
import sys
from pathlib import Path

import pytest

from pvtexmap import ops
from pvtexmap.operations import OPERATIONS, TOPICS

OPS = Path(ops.__file__).parent
# what reads or writes files, images or meshes: the data boundary's business
BOUNDARY_WORK = {"vtkmodules", "pyvista", "PIL", "json", "yaml", "matplotlib", "io", "os",
                 "shutil", "tempfile"}


def test_every_operation_lives_in_the_module_of_its_topic():
    assert {path.stem for path in OPS.glob("*.py")} == {"__init__", "_common", *TOPICS}
    for entry in OPERATIONS:
        function = getattr(ops, entry.function)
        assert function.__module__ == f"pvtexmap.ops.{entry.topic}", entry.name
        assert entry.ops_function is function


def test_the_package_only_re_exports():
    tree = ast.parse((OPS / "__init__.py").read_text())
    body = [node for node in tree.body
            if not (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant))]
    assert all(isinstance(node, ast.ImportFrom) and node.level == 1 for node in body[:-1])
    assert isinstance(body[-1], ast.Assign) and body[-1].targets[0].id == "__all__"
    functions = {name for name, value in vars(ops).items() if inspect.isfunction(value)}
    assert functions == set(ops.__all__)
    helpers = {"uv_area_totals", "uv_quality", "scalar_range", "atlas_many", "photo_textured"}
    assert {entry.function for entry in OPERATIONS} | helpers == set(ops.__all__)


@pytest.mark.parametrize("topic", TOPICS)
def test_a_topic_module_lists_its_public_functions(topic):
    # its __all__ is what the package re-exports: a new operation written there is in ops
    module = sys.modules[f"pvtexmap.ops.{topic}"]
    public = {name for name, value in vars(module).items() if inspect.isfunction(value)
              and value.__module__ == module.__name__ and not name.startswith("_")}
    assert set(module.__all__) == public


def test_ops_bake_is_the_operation_and_its_module_is_importable():
    # the submodule and the function share a name: the function is bound after the module
    assert inspect.isfunction(ops.bake) and ops.bake.__name__ == "bake"
    assert sys.modules["pvtexmap.ops.bake"].bake is ops.bake


@pytest.mark.parametrize("path", sorted(OPS.glob("*.py")), ids=lambda path: path.stem)
def test_ops_does_no_boundary_work(path):
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):  # lazy imports included
        if isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            found.add(node.module.split(".")[0])
    assert not found & BOUNDARY_WORK, f"{path.name} imports {sorted(found & BOUNDARY_WORK)}"


def test_ops_calls_no_vtk_method_itself():
    # VTK's methods are CamelCase (GetCellData, SetInputData, Update): ops asks meshdata
    calls = []
    for path in sorted(OPS.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr[:1].isupper() and node.func.attr[:3] in ("Get", "Set")):
                calls.append(f"{path.name}:{node.lineno} {node.func.attr}")
    assert calls == []
