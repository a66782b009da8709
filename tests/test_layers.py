"""The layers go one way: front ends -> ops -> data boundary -> core -> kernels.

The tests read every module of pvtexmap and of filters/ (installed as
pvtexmap.filters) as source, every import included (at the top of a module or
inside a function, relative or absolute), and keep the layers so: what each
layer imports, an import graph without a cycle, no module importing the
package root, every lazy import listed with its reason, array names spelled in
one place. Then: an operation reads its inputs once, the version is written
once, and no shipped file cites a document outside the repository.
"""

from __future__ import annotations

import ast
import importlib.metadata
import re
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
import pyvista as pv

import pvtexmap
from pvtexmap import names, ops
from pvtexmap.textures import bumps_normal_map

PACKAGE = Path(pvtexmap.__file__).parent
# a wheel installs filters/ inside the package; the checkout keeps it beside
FILTERS = PACKAGE / "filters" if (PACKAGE / "filters").is_dir() else PACKAGE.parent / "filters"
ROOT = Path(__file__).resolve().parents[1]  # the checkout (or unpacked sdist) the tests are in

CORE = ("uv", "seams", "tangents", "sampling", "normalmap", "atlas", "textures", "names", "bake",
        "_checks", "topology", "quality", "camera", "memory", "bvh", "series")
BOUNDARY = ("meshdata", "imagedata", "textured", "texturedtypes", "objfile", "gltffile",
            "plyfile", "usdfile", "camerafile", "fileaccess", "volume")
FRONT_ENDS = ("pvtexmap.accessor", "pvtexmap.cli", "pvtexmap.plotting",
              "pvtexmap.paraview_plugin", "pvtexmap.__main__")


# ---------------------------------------------------------------------------
# The import graph, read from the source


def _sources():
    """Every module of pvtexmap and pvtexmap.filters: dotted name -> source file."""
    found = {}
    for folder, package in ((PACKAGE, "pvtexmap"), (FILTERS, "pvtexmap.filters")):
        for path in sorted(folder.rglob("*.py")):
            parts = path.relative_to(folder).with_suffix("").parts
            if folder == PACKAGE and parts[0] == "filters":
                continue  # a wheel's copy of filters/: read as FILTERS
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join((package, *parts))] = path
    return found


SOURCES = _sources()


def _bound_names(package):
    """The names a package's ``__init__`` binds itself (defines, assigns or imports; a
    ``from .x import *`` the names of x's ``__all__``)."""
    names_ = set()
    for node in ast.parse(SOURCES[package].read_text()).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names_.add(node.name)
        elif isinstance(node, ast.Assign):
            names_.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.ImportFrom) and node.names[0].name == "*":
            names_.update(_all_of(f"{package}.{node.module}"))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names_.update((a.asname or a.name).split(".")[0] for a in node.names)
    return names_


def _all_of(module):
    """The names in a module's literal ``__all__``."""
    for node in ast.parse(SOURCES[module].read_text()).body:
        if (isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name)
                and node.targets[0].id == "__all__"):
            return ast.literal_eval(node.value)
    return []


def _is_package(module):
    return module in SOURCES and SOURCES[module].name == "__init__.py"


class Import(NamedTuple):
    module: str  # the importing module
    target: str  # the module imported (pvtexmap itself for a name the root defines)
    line: int
    lazy: bool  # inside a function

    @property
    def where(self):
        path = SOURCES[self.module]
        base = FILTERS.parent if path.is_relative_to(FILTERS) else PACKAGE.parent
        return f"{path.relative_to(base).as_posix()}:{self.line}"


def _target(module, node, alias):
    """The module an ``import`` or ``from ... import`` alias loads."""
    if isinstance(node, ast.Import):
        return alias.name
    if node.level:
        base = module.split(".")[:len(module.split(".")) - node.level + _is_package(module)]
        source = ".".join(base + ([node.module] if node.module else []))
    else:
        source = node.module
    if not _is_package(source):
        return source
    # from package import x: the submodule x (a .py or a compiled one), unless the
    # package's __init__ defines x itself
    if f"{source}.{alias.name}" in SOURCES or alias.name not in _bound_names(source):
        return f"{source}.{alias.name}"
    return source


def _imports(module, source=None):
    """Every import of a module (``source``: its text, by default its file)."""
    found = []

    def visit(node, lazy):
        for child in ast.iter_child_nodes(node):
            inner = lazy or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Import) or (isinstance(child, ast.ImportFrom)
                                                 and child.module != "__future__"):
                found.extend(Import(module, _target(module, child, alias), child.lineno, lazy)
                             for alias in child.names)
            visit(child, inner)

    visit(ast.parse(SOURCES[module].read_text() if source is None else source), False)
    return found


IMPORTS = [record for module in SOURCES for record in _imports(module)]


def _internal(target):
    """The target if it is a module of pvtexmap (a source file or a compiled one), else
    None."""
    return target if target == "pvtexmap" or target.startswith("pvtexmap.") else None


def _top(target):
    return target.split(".")[0]


def imports(module, *, lazy=None):
    """The targets ``pvtexmap.<module>`` imports (other packages by their top name)."""
    return {_internal(record.target) or _top(record.target) for record in IMPORTS
            if record.module == f"pvtexmap.{module}" and (lazy is None or record.lazy == lazy)}


def _cycles(graph):
    """The strongly connected components of more than one module (Tarjan's)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def strong(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in sorted(graph.get(node, ())):
            if other not in index:
                strong(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = {stack.pop()}
            while node not in component:
                component.add(stack.pop())
            on_stack.difference_update(component)
            if len(component) > 1:
                found.append(component)

    for node in sorted(graph):
        if node not in index:
            strong(node)
    return found


def test_the_import_graph_sees_every_kind_of_import():
    """Relative and absolute imports, submodules (compiled ones too), names the package
    root defines, and imports inside functions and methods."""
    source = ("import os.path\n"
              "import numpy as np\n"
              "from .. import uv, read\n"
              "from ..names import TCOORDS\n"
              "from .mapping import Flatten\n"
              "from pvtexmap import _kernels, __version__\n"
              "class Filter:\n"
              "    from vtkmodules.vtkCommonCore import vtkObject\n"
              "    def run(self):\n"
              "        import pyvista\n"
              "        return lambda: __import__('x')\n"
              "def later():\n"
              "    from ..ops import frames\n")
    found = [(r.target, r.line, r.lazy) for r in _imports("pvtexmap.filters._base", source)]
    assert found == [
        ("os.path", 1, False), ("numpy", 2, False), ("pvtexmap.uv", 3, False),
        ("pvtexmap", 3, False), ("pvtexmap.names", 4, False),
        ("pvtexmap.filters.mapping", 5, False), ("pvtexmap._kernels", 6, False),
        ("pvtexmap", 6, False), ("vtkmodules.vtkCommonCore", 8, False),
        ("pyvista", 10, True), ("pvtexmap.ops.frames", 13, True)]
    # the whole tree is read
    assert {"pvtexmap", "pvtexmap.textured", "pvtexmap.filters"} <= set(SOURCES)
    assert ("pvtexmap._kernels", False) in {(r.target, r.lazy) for r in IMPORTS
                                            if r.module == "pvtexmap.seams"}
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [{"a", "b", "c"}]
    assert _cycles({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []


def test_no_import_cycle():
    """Neither at import time nor through an import inside a function: a lazy import
    that breaks a cycle still makes one."""
    graph, lines = {}, {}
    for record in IMPORTS:
        target = _internal(record.target)
        if target is not None and target != record.module:
            graph.setdefault(record.module, set()).add(target)
            lines.setdefault((record.module, target), record.where)
    cycles = _cycles(graph)
    assert not cycles, "\n".join(
        "import cycle: " + ", ".join(f"{a} -> {b} ({lines[a, b]})" for a in sorted(cycle)
                                     for b in sorted(graph[a] & cycle))
        for cycle in cycles)


def test_no_module_imports_the_package_root():
    """``from pvtexmap import X`` / ``from . import X`` for an X the root defines (or
    ``import pvtexmap``) runs the whole ``__init__`` from inside it; import X from its
    module. The ParaView plugin, which ParaView loads as a file, imports its modules by
    their full names."""
    rooted = [record.where for record in IMPORTS
              if record.target == "pvtexmap" and record.module != "pvtexmap"]
    assert rooted == [], "import those names from the modules that define them"


# Imports inside a function, and why each waits (nothing here may wait to dodge a cycle:
# test_no_import_cycle counts these imports too). None: every import of the module.
STARTUP = "`pvtexmap --help` and argument errors answer before VTK and pyvista load"
NO_PYVISTA_AT_IMPORT = "`import pvtexmap` (the numpy core) loads neither VTK nor pyvista"
LAZY = {
    ("pvtexmap", "pyvista"): NO_PYVISTA_AT_IMPORT,
    ("pvtexmap", "pvtexmap.textured"): NO_PYVISTA_AT_IMPORT + " (textured reads with VTK)",
    ("pvtexmap", "pvtexmap.ops"): NO_PYVISTA_AT_IMPORT + " (ops works on VTK meshes)",
    ("pvtexmap", "pvtexmap.meshdata"): NO_PYVISTA_AT_IMPORT + " (atlas_many walks a "
                                       "MultiBlock through the VTK boundary)",
    ("pvtexmap.cli", None): STARTUP,
    ("pvtexmap._meshlab_worker", "pymeshlab"): "an optional extra (pvtexmap[meshlab])",
    ("pvtexmap.usdfile", "pxr"): "an optional extra (pvtexmap[usd])",
    ("pvtexmap.gltfcompress", "DracoPy"): "an optional extra (pvtexmap[draco])",
    ("pvtexmap.gltfcompress", "meshoptimizer"): "an optional extra (pvtexmap[meshopt])",
    ("pvtexmap.gltfcompress", "pyktx"): "an optional extra (pvtexmap[ktx2])",
    ("pvtexmap._ktx2_worker", "pyktx"): "an optional extra (pvtexmap[ktx2])",
    ("pvtexmap.atlas", "xatlas"): "xatlas loads only when a mesh is unwrapped",
    ("pvtexmap._offscreen", "vtkmodules"): "the OpenGL module loads only where there is no "
                                           "display to pick a window for",
    ("pvtexmap._progress", "tqdm"): "only a call with progress=True draws a bar",
    ("pvtexmap.camerafile", "yaml"): "only a YAML camera file needs it",
    ("pvtexmap.imagedata", "PIL"): "Pillow loads only when an image file is read or written",
    ("pvtexmap.imagedata", "matplotlib"): "only a colour map given by name needs it, and it "
                                          "is slow to import",
    ("pvtexmap.accessor", "pvtexmap.plotting"): "mesh.texmap loads VTK's rendering only for "
                                                "its plot methods",
    ("pvtexmap.paraview_plugin", "paraview"): "only inside ParaView",
    ("pvtexmap.viewer", "pvtexmap.ops"): NO_PYVISTA_AT_IMPORT + " (the root exports view)",
    ("pvtexmap.viewer", "pvtexmap.textured"): NO_PYVISTA_AT_IMPORT + " (the root exports view)",
    ("pvtexmap.viewer", "IPython"): "only inside a notebook",
    ("pvtexmap.viewer", "anywidget"): "an optional extra (pvtexmap[web]), in a notebook",
    ("pvtexmap.viewer", "traitlets"): "anywidget's, in a notebook",
}


def _lazy_key(record):
    target = _internal(record.target) or _top(record.target)
    for key in ((record.module, target), (record.module, None)):
        if key in LAZY:
            return key
    return None


def test_every_lazy_import_has_its_reason():
    lazy = [record for record in IMPORTS if record.lazy]
    unlisted = sorted({f"{record.where}: {record.target}" for record in lazy
                       if _lazy_key(record) is None})
    assert unlisted == [], "import these at the top, or add them to LAZY with the reason"
    stale = set(LAZY) - {_lazy_key(record) for record in lazy}
    assert stale == set(), "these imports are no longer lazy: remove them from LAZY"


# ---------------------------------------------------------------------------
# What each layer may import


@pytest.mark.parametrize("module", [m for m in CORE if f"pvtexmap.{m}" in SOURCES])
def test_core_modules_import_numpy_and_each_other_only(module):
    outside = {name for name in imports(module) if not name.startswith("pvtexmap")}
    assert outside <= {"numpy", "typing", "xatlas", "math", "warnings", "os", "dataclasses",
                       "functools", "threading", "io"}, outside
    inside = {_internal(name) for name in imports(module) if name.startswith("pvtexmap")}
    assert not {"pvtexmap.meshdata", "pvtexmap.imagedata", *FRONT_ENDS} & inside
    assert not {name for name in inside if name and name.startswith(("pvtexmap.ops",
                                                                      "pvtexmap.filters"))}


def test_textures_import_nothing_heavier_than_numpy():
    assert imports("textures") == {"numpy", "pvtexmap._checks", "pvtexmap.names",
                                   "pvtexmap.series"}
    assert imports("series") == {"numpy", "pvtexmap._checks", "pvtexmap.names"}


def test_importing_the_core_loads_no_vtk_and_no_pyvista(run_python):
    code = ("import sys, numpy as np\n"
            "import pvtexmap, pvtexmap.textures\n"
            "uv, _ = pvtexmap.spherical_uv(np.random.rand(50, 3))\n"
            "pvtexmap.sample_texture(pvtexmap.textures.checker(8, 8), uv)\n"
            "print(sorted(m for m in ('vtkmodules', 'pyvista') if m in sys.modules))")
    assert run_python(code) == "[]"


@pytest.mark.parametrize("module", BOUNDARY)
def test_the_boundary_imports_no_pyvista_and_no_policy(module):
    found = {_internal(name) or name for name in imports(module)}
    assert "pyvista" not in found
    assert not {"pvtexmap.tangents", "pvtexmap.uv", "pvtexmap.normalmap",
                "pvtexmap.sampling", *FRONT_ENDS} & found
    assert not {name for name in found if name.startswith(("pvtexmap.ops", "pvtexmap.filters"))}


def test_the_formats_take_the_types_and_the_table_takes_the_formats():
    """One way, as trimesh's exchange/: each format imports the material types, the table
    of formats imports each format, and no format imports the table."""
    for fmt in ("objfile", "gltffile", "plyfile", "usdfile"):
        assert "pvtexmap.texturedtypes" in imports(fmt)
        assert "pvtexmap.textured" not in imports(fmt)
        assert f"pvtexmap.{fmt}" in imports("textured", lazy=False)
    assert imports("texturedtypes") - set(sys.stdlib_module_names) <= {
        "numpy", "pvtexmap._checks", "pvtexmap.names"}
    from pvtexmap import gltffile, objfile, textured, texturedtypes

    assert textured.Material is texturedtypes.Material  # the documented path, re-exported
    assert textured.format_module("a.GLB", "read") is gltffile
    assert textured.format_module("a.obj", "write") is objfile


FILTER_MODULES = sorted(m for m in SOURCES if m.startswith("pvtexmap.filters"))


@pytest.mark.parametrize("module", FILTER_MODULES)
def test_filters_import_numpy_vtk_and_the_layers_below_them(module):
    """ParaView's Python may have no pyvista: a filter imports numpy, vtkmodules, the
    standard library and pvtexmap's core, boundary, ops and operation table only."""
    for record in (r for r in IMPORTS if r.module == module):
        inside = _internal(record.target)
        if inside is None:
            assert _top(record.target) in {"numpy", "vtkmodules", *sys.stdlib_module_names}, \
                f"{record.where} imports {record.target}"
        else:
            assert inside not in {"pvtexmap", *FRONT_ENDS}, \
                f"{record.where} imports {record.target}"


def test_the_processes_sit_between_the_filters_and_ops():
    """pvtexmap.parallel (rank communication, the whole mesh's defaults, gathering) runs
    in ParaView's Python: numpy, vtkmodules, the standard library and the layers below
    the filters; no front end and no filter imports it back."""
    for record in (r for r in IMPORTS if r.module == "pvtexmap.parallel"):
        inside = _internal(record.target)
        if inside is None:
            assert _top(record.target) in {"numpy", "vtkmodules", *sys.stdlib_module_names}, \
                f"{record.where} imports {record.target}"
        else:
            assert inside not in {"pvtexmap", "pvtexmap.operations", *FRONT_ENDS}, record.where
            assert not inside.startswith("pvtexmap.filters"), record.where
    assert "pvtexmap.parallel" in {_internal(r.target) for r in IMPORTS
                                   if r.module == "pvtexmap.filters._base"}
    assert not [r.where for r in IMPORTS if r.target == "pvtexmap.parallel"
                and not r.module.startswith(("pvtexmap.filters", "pvtexmap.parallel"))
                and r.module != "pvtexmap.paraview_plugin"]


def test_what_the_filters_load_loads_no_pyvista():
    """Followed through every module the filters import, at the top or in a function."""
    reached, todo = set(), list(FILTER_MODULES)
    while todo:
        module = todo.pop()
        if module in reached:
            continue
        reached.add(module)
        for record in (r for r in IMPORTS if r.module == module):
            assert _top(record.target) != "pyvista", f"{record.where} (reached from filters/)"
            inside = _internal(record.target)
            if inside is not None and inside != "pvtexmap":
                todo.append(inside)
    assert "pvtexmap.ops" in reached and "pvtexmap.meshdata" in reached


def test_the_filters_run_where_pyvista_cannot_be_imported(run_python):
    """As in a ParaView whose Python has no pyvista: importing it fails, the filters map."""
    code = ("import sys\n"
            "sys.modules['pyvista'] = None  # import pyvista raises ImportError\n"
            "from vtkmodules.vtkFiltersSources import vtkSphereSource\n"
            "from pvtexmap.filters import TextureMapToSphere\n"
            "sphere, mapper = vtkSphereSource(), TextureMapToSphere()\n"
            "mapper.SetInputConnection(sphere.GetOutputPort())\n"
            "mapper.Update()\n"
            "print(mapper.GetOutput().GetPointData().GetTCoords().GetNumberOfTuples())")
    assert int(run_python(code)) > 50  # the 50 points of VTK's sphere, and its seam's copies


def test_plotting_calls_ops_not_the_accessor():
    tree = ast.parse((PACKAGE / "plotting.py").read_text())
    accessor_calls = [node.lineno for node in ast.walk(tree)
                      if isinstance(node, ast.Attribute) and node.attr == "texmap"]
    assert accessor_calls == []
    assert "pvtexmap.ops" in {_internal(name) for name in imports("plotting")}


def _string_constants(path):
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef,
                                       ast.ClassDef))
                  and node.body and isinstance(node.body[0], ast.Expr)}
    return {node.value for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str)
            and id(node) not in docstrings}


ARRAY_NAMES = {names.TCOORDS, names.NORMALS, names.TANGENTS, names.BITANGENTS,
               names.HANDEDNESS, names.GEOMETRIC_NORMALS, names.ORIGINAL_IDS, names.CHART_IDS,
               names.ATLAS_SIZE, names.MATERIAL_IDS, names.TEXTURE_COLORS, names.VISIBLE,
               names.NORMAL_MAP, names.BAKE_MASK, *names.DISTORTION_ARRAYS}


@pytest.mark.parametrize("module", [m for m in SOURCES if m != "pvtexmap.names"])
def test_array_names_are_spelled_in_one_place(module):
    spelled = ARRAY_NAMES & _string_constants(SOURCES[module])
    assert not spelled, f"{SOURCES[module].name} spells {spelled}: use pvtexmap.names"


def test_the_array_name_check_can_fail(tmp_path):
    source = tmp_path / "spells.py"
    source.write_text('"""The docstring may say "Tangents"."""\nNAME = "Tangents"\n')
    assert ARRAY_NAMES & _string_constants(source) == {"Tangents"}


# ---------------------------------------------------------------------------
# An operation reads its inputs once


@pytest.fixture
def count_reads(monkeypatch):
    """How often apply_normal_map reads images and meshes through the boundary."""
    counts = {"read_image": 0, "Surface": 0}
    module = sys.modules[ops.apply_normal_map.__module__]  # where it looks the names up
    real_read, real_init = module.read_image, module.Surface.__init__

    def read(*args, **kwargs):
        counts["read_image"] += 1
        return real_read(*args, **kwargs)

    def init(self, *args, **kwargs):
        counts["Surface"] += 1
        real_init(self, *args, **kwargs)

    monkeypatch.setattr(module, "read_image", read)
    monkeypatch.setattr(module.Surface, "__init__", init)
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


# ---------------------------------------------------------------------------
# The project speaks for itself: one version, no documents from outside

# what ships: the package, the filters, the kernels, the docs (not what a build makes of
# them), the gallery, the benchmarks, the build and CI files
SHIPPED = ("pvtexmap", "filters", "src", "docs", "gallery", "benchmarks", ".ci", "tests",
           "README.md", "CMakeLists.txt", "pyproject.toml")


def _shipped_files():
    for name in SHIPPED:
        top = ROOT / name
        for path in sorted(top.rglob("*")) if top.is_dir() else [top]:
            relative = path.relative_to(ROOT).as_posix()
            if not path.is_file() or any(part in ("_build", "__pycache__", ".hypothesis",
                                                  "_failed_images", "node_modules")
                                         for part in path.parts):
                continue
            if relative.startswith("docs/gallery/"):  # sphinx-gallery's copies of gallery/
                continue
            try:
                yield relative, path.read_text(encoding="utf-8")
            except UnicodeDecodeError:
                continue  # images, compiled modules


@pytest.fixture(scope="module")
def shipped():
    files = dict(_shipped_files())
    if "pvtexmap/__init__.py" not in files:
        pytest.skip(f"no source tree at {ROOT}")
    return files


def test_one_version(shipped):
    """Written in pvtexmap/_version.py only: pyproject.toml reads it at build time (a
    dynamic version), everything else imports it."""
    tomllib = pytest.importorskip("tomllib")
    project = tomllib.loads(shipped["pyproject.toml"])
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    reader = project["tool"]["scikit-build"]["metadata"]["version"]
    assert reader["input"] == "pvtexmap/_version.py"
    from pvtexmap._version import __version__

    assert pvtexmap.__version__ == __version__
    assert re.fullmatch(r"\d+\.\d+\.\d+(\.dev\d+)?", __version__)
    spelled = sorted(name for name, text in shipped.items()
                     if re.search(rf"(?<![\w.]){re.escape(__version__)}(?![\w.])", text))
    assert spelled == ["pvtexmap/_version.py"]
    assigned = sorted(name for name, text in shipped.items()
                      if re.search(r"^\s*(__version__|version|release)\s*=\s*['\"]", text,
                                   re.MULTILINE))
    assert assigned == ["pvtexmap/_version.py"]


def test_the_installed_version_is_the_one_written():
    try:
        installed = importlib.metadata.version("pvtexmap")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("pvtexmap is imported from a source tree, not installed")
    assert installed == pvtexmap.__version__


# documents the team keeps outside the repository, issue numbers and paths outside it;
# docs/conventions.rst holds what users need of them
OUTSIDE = {
    "a design or style document": r"\b(DESIGN|STYLE)\.md\b",
    "the seed": r"\bthe seed\b|\bseed notes\b",
    "lecture notes": r"\blecture notes\b",
    "an issue number": r"\bissues? #?\d+\b|(?<![\w&#/])#\d{1,4}\b(?![\w])",
    "a path outside the repository": r"\.\./shared\b|/work/|\bnotes/tasks\b",
}


def _outside_references(text):
    return [what for what, pattern in OUTSIDE.items() if re.search(pattern, text, re.IGNORECASE)]


def test_the_reference_check_can_fail():
    assert _outside_references("as DESIGN.md says") == ["a design or style document"]
    assert _outside_references("the formula from the seed") == ["the seed"]
    assert _outside_references("fixed in issue 12") == ["an issue number"]
    assert _outside_references("see #23 for why") == ["an issue number"]
    outside = "a path outside the repository"
    assert _outside_references("refdata in ../shared/refdata") == [outside]
    assert _outside_references("colour #336699, #1f77b4; #include <vector>") == []


def test_no_shipped_file_cites_documents_outside_the_repository(shipped):
    found = []
    for name, text in shipped.items():
        if name == "tests/test_layers.py":  # the patterns themselves
            continue
        for number, line in enumerate(text.splitlines(), 1):
            found.extend(f"{name}:{number}: {what}: {line.strip()}"
                         for what in _outside_references(line))
    assert found == [], "write it out in docs/conventions.rst and point there"
