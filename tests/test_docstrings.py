"""Every docstring example of the installed package runs and gives what it shows.

The modules are imported by name, so this checks whichever pvtexmap is
installed (editable or from the wheel), ``pvtexmap.filters`` included (it is
installed from ``filters/``, outside the package folder).
"""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

import pvtexmap
from pvtexmap import filters, ops

# the packages themselves are listed; __main__ runs the CLI; only ParaView imports the
# plugin (tests/test_paraview.py loads it there)
SKIP = {"__init__", "__main__", "paraview_plugin"}
PACKAGES = {package.__name__: Path(package.__file__).parent for package in (pvtexmap, filters, ops)}
MODULES = sorted([*PACKAGES] + [f"{name}.{path.stem}" for name, folder in PACKAGES.items()
                                for path in folder.glob("*.py") if path.stem not in SKIP])


def test_every_module_is_collected():
    for name in ("pvtexmap.uv", "pvtexmap.tangents", "pvtexmap.filters", "pvtexmap.imagedata",
                 "pvtexmap.accessor", "pvtexmap.plotting", "pvtexmap.filters.mapping",
                 "pvtexmap.ops.mapping"):
        assert name in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in finder.find(module, name, globs={}):
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} docstring example(s) of {name} failed (see above)"
