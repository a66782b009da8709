"""Sphinx configuration: numpydoc API pages and the sphinx-gallery of ../gallery.

Build from the repository root with::

    python -m sphinx -b html docs docs/_build/html

Every gallery script runs offscreen during the build and PyVista's scraper
writes its pictures.
"""

from __future__ import annotations

import os
from pathlib import Path

import pyvista

ROOT = Path(__file__).resolve().parents[1]  # the gallery scripts; pvtexmap is the installed one

# Render offscreen and keep every shown plotter for the scraper.
os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")
pyvista.OFF_SCREEN = True
pyvista.BUILDING_GALLERY = True
pyvista.set_plot_theme("document")
pyvista.global_theme.window_size = [800, 600]

import pvtexmap  # noqa: E402  (after the pyvista setup)

project = "pvtexmap"
author = "pvtexmap developers"
copyright = "pvtexmap developers"  # noqa: A001
release = version = pvtexmap.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "pyvista.ext.plot_directive",  # the pictures of conventions.rst, drawn at build time
]
pyvista_plot_skip = False
pyvista_plot_include_source = True

templates_path = []
exclude_patterns = ["_build", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip"]
html_theme = "pydata_sphinx_theme"
html_title = "pvtexmap"
html_theme_options = {"navigation_with_keys": False}

autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_validation_checks = set()
numpydoc_xref_param_type = False

suppress_warnings = ["config.cache"]  # the gallery reset hook is a function


def _reset_pyvista(gallery_conf, fname):
    """Start every example from a clean PyVista state."""
    pyvista.close_all()
    pyvista.set_plot_theme("document")
    pyvista.global_theme.window_size = [800, 600]


def _operations_table():
    """docs/api/generated/operations_table.rst: every operation's name on each front end,
    from the operation table itself."""
    from pvtexmap.operations import OPERATIONS

    rows = [f"   * - ``{op.name}``\n     - {op.summary}\n     - ``mesh.texmap.{op.accessor}``\n"
            f"     - :class:`~pvtexmap.filters.{op.vtk}`\n     - ``pvtexmap {' '.join(op.cli)}``\n"
            f"     - pvtexmap {op.label}\n     - {op.parallel.policy}" for op in OPERATIONS]
    table = ("The operations\n--------------\n\n.. list-table::\n   :header-rows: 1\n\n"
             "   * - operation\n     - what it does\n     - accessor\n     - VTK filter\n"
             "     - command\n     - ParaView\n     - under MPI\n" + "\n".join(rows) + "\n")
    out = Path(__file__).parent / "api" / "generated" / "operations_table.rst"
    out.parent.mkdir(parents=True, exist_ok=True)
    if not out.is_file() or out.read_text() != table:
        out.write_text(table)


_operations_table()

sphinx_gallery_conf = {
    "examples_dirs": [str(ROOT / "gallery")],
    "gallery_dirs": ["gallery"],
    "filename_pattern": r"/plot_",
    "image_scrapers": ("pyvista",),
    "reset_modules": (_reset_pyvista,),
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "abort_on_example_error": True,
    "remove_config_comments": True,
    "show_memory": False,
    "write_computation_times": False,  # no sg_execution_times.rst in the source tree
    "capture_repr": (),  # a cell ending in plot_uv(...) shows the picture, not the Plotter repr
    "matplotlib_animations": False,
}
