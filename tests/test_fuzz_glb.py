"""Fuzzing the GLB reader: whatever the bytes, a clear refusal or a valid result.

Hypothesis feeds the glTF reader random bytes behind a GLB header, valid
GLBs with bytes changed or cut, and valid documents with one JSON value
replaced by an arbitrary one. Every outcome must be a ``ValueError`` (a
:class:`pvtexmap.FileFormatError` for a broken file) or a mesh whose points
are finite and whose triangles index them; any other exception (IndexError,
KeyError, struct.error, a numpy error) is a bug. The number of examples
comes from the Hypothesis profile: ``HYPOTHESIS_PROFILE=fuzz`` runs many more.
"""

from __future__ import annotations

import json
import struct
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pvtexmap import FileFormatError, gltffile
from pvtexmap.fileaccess import ModelFolder
from pvtexmap.imagedata import MAX_PIXELS
from test_gltf_checks import POSITIONS, glb, valid

VALID_DOCUMENT, VALID_BLOB = valid()
VALID_GLB = glb(VALID_DOCUMENT, VALID_BLOB)
# every file a test writes is read with at most this many pixels per image
MAX_FUZZ_PIXELS = min(MAX_PIXELS, 1 << 20)

fuzz = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    """The path every example writes its file to (one folder, so examples stay cheap)."""
    return tmp_path_factory.mktemp("fuzz") / "model.glb"


def outcome(path, data):
    """Read ``data`` as a GLB: the Parsed result, checked, or the ValueError raised."""
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            parsed = gltffile.read(path, folder=ModelFolder(path), max_pixels=MAX_FUZZ_PIXELS)
        except FileFormatError as error:
            assert str(error).startswith(f"cannot read {str(path)!r}: ")
            return error
        except ValueError as error:  # what Material or the image decoder refuse
            return error
    points = np.asarray(parsed.points)
    assert points.ndim == 2 and points.shape[1] == 3 and np.isfinite(points).all()
    connectivity = np.asarray(parsed.connectivity)
    assert connectivity.size == 0 or (0 <= connectivity.min() and
                                      connectivity.max() < len(points))
    for _, values, _ in parsed.point_arrays:
        assert len(values) == len(points) and np.isfinite(values).all()
    return parsed


def test_the_valid_file_reads(model):
    assert np.array_equal(outcome(model, VALID_GLB).points, POSITIONS)


@fuzz
@given(st.binary(max_size=600), st.booleans())
def test_random_bytes(model, data, headed):
    if headed:  # past the magic number, so the container parser sees them
        data = struct.pack("<4sII", b"glTF", 2, len(data) + 12) + data
    outcome(model, data)


@fuzz
@given(st.lists(st.tuples(st.integers(0, len(VALID_GLB) - 1), st.integers(0, 255)),
                min_size=1, max_size=8),
       st.integers(0, len(VALID_GLB)))
def test_valid_glbs_with_bytes_changed_or_cut(model, changes, keep):
    data = bytearray(VALID_GLB)
    for where, value in changes:
        data[where] = value
    outcome(model, bytes(data[:keep] if keep >= 12 else data))


KEYS = ["bufferView", "byteOffset", "byteLength", "byteStride", "buffer", "count", "type",
        "componentType", "sparse", "indices", "values", "children", "mesh", "nodes", "matrix",
        "scale", "index", "source", "sampler", "uri", "attributes", "POSITION", "mode"]
JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-2 ** 70, 2 ** 70) | st.integers(-3, 8)
    | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=6)
    | st.sampled_from(["VEC3", "SCALAR", "MAT4", "data:;base64,AAAA", "../x.bin"]),
    lambda children: st.lists(children, max_size=5)
    | st.dictionaries(st.sampled_from(KEYS), children, max_size=4),
    max_leaves=10)


def _places(value, where=()):
    """Every (path) in a JSON document where a value can be put or replaced."""
    yield where
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _places(item, (*where, key))
        for key in KEYS:
            if key not in value:
                yield (*where, key)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _places(item, (*where, i))


PLACES = list(_places(VALID_DOCUMENT))[1:]


@fuzz
@given(st.lists(st.tuples(st.sampled_from(PLACES), JSON_VALUES), min_size=1, max_size=3))
def test_valid_documents_with_values_replaced(model, replacements):
    document = json.loads(json.dumps(VALID_DOCUMENT))
    for where, value in replacements:
        owner = document
        try:
            for key in where[:-1]:
                owner = owner[key]
            owner[where[-1]] = value
        except (KeyError, IndexError, TypeError):  # an earlier replacement moved this place
            continue
    outcome(model, glb(document, VALID_BLOB))
