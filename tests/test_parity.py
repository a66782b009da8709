"""Every operation of pvtexmap.ops has its accessor method, VTK filter and command.

A new operation cannot be forgotten in one of the front ends: this lists ops
and looks for each in the others, and for each command in docs/cli.rst.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

from pvtexmap import cli, filters, ops
from pvtexmap.accessor import TexmapAccessor

DOCS = Path(__file__).resolve().parents[1] / "docs"
OPERATIONS = sorted(name for name, value in vars(ops).items()
                    if inspect.isfunction(value) and value.__module__ == ops.__name__
                    and not name.startswith("_"))
# the mappings are `pvtexmap map NAME`; the others are top-level commands, where the
# command's name differs from the operation's
MAPPINGS = {"planar", "spherical", "cylindrical", "cube", "atlas", "flatten"}
COMMAND_NAMES = {"apply_normal_map": "normalmap", "distortion": "quality", "save": "convert"}
# the bakes are `pvtexmap bake NAME`
BAKES = {"bake_normal_map": "normals", "bake": "arrays", "transfer_texture": "texture",
         "bake_views": "views"}


def command(name):
    if name in MAPPINGS:
        return cli.map_app, name, f"pvtexmap map {name}"
    if name in BAKES:
        return cli.bake_app, BAKES[name], f"pvtexmap bake {BAKES[name]}"
    command_name = COMMAND_NAMES.get(name, name)
    return cli.app, command_name, f"pvtexmap {command_name}"


def test_the_operations_are_found():
    assert {"planar", "spherical", "tangents", "sample", "apply_normal_map"} <= set(OPERATIONS)


@pytest.mark.parametrize("name", OPERATIONS)
def test_every_operation_has_an_accessor_method(name):
    method = getattr(TexmapAccessor, name, None)
    assert method is not None, f"mesh.texmap.{name} is missing"
    assert inspect.getdoc(method), f"mesh.texmap.{name} has no docstring"


@pytest.mark.parametrize("name", OPERATIONS)
def test_every_operation_has_a_filter(name):
    classes = [getattr(filters, cls) for cls in filters.__all__]
    wrapping = [cls for cls in classes if getattr(cls, "_operation", None) is getattr(ops, name)]
    assert wrapping, f"no pvtexmap.filters class runs ops.{name}"


@pytest.mark.parametrize("name", OPERATIONS)
def test_every_operation_has_a_documented_command(name):
    app, command_name, usage = command(name)
    assert command_name in app, f"`{usage}` is missing"
    assert usage in (DOCS / "cli.rst").read_text(), f"docs/cli.rst has no example of {usage}"


@pytest.mark.parametrize("name", OPERATIONS)
def test_front_ends_offer_the_operations_options(name):
    # every keyword of the operation (but progress, given by each front end) is an
    # argument of the accessor method
    keywords = {p.name for p in inspect.signature(getattr(ops, name)).parameters.values()
                if p.kind is p.KEYWORD_ONLY} - {"progress"}
    method = inspect.signature(getattr(TexmapAccessor, name)).parameters
    accepts_any = any(p.kind is p.VAR_KEYWORD for p in method.values())
    missing = {k for k in keywords if k not in method and not accepts_any}
    assert not missing, f"mesh.texmap.{name} lacks {sorted(missing)}"
