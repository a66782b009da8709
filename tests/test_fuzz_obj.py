"""Fuzzing the OBJ reader: whatever the text, a clear refusal or a valid result.

Hypothesis feeds the OBJ reader (``scan_obj`` and what objfile builds from it)
random bytes, lines made of OBJ's own words and numbers (NaN, infinities,
indices of every sign, slashes, continued lines), and a valid file with bytes
changed, inserted or cut. Every outcome must be a ``ValueError`` (a
:class:`pvtexmap.FileFormatError` naming the file) or a result whose points
are finite and whose faces index them; any other exception (IndexError,
KeyError, UnicodeError, MemoryError) or a crash is a bug. Valid files of random
faces, with absolute and relative indices, must read to the vertices they
name. The number of examples comes from the Hypothesis profile:
``HYPOTHESIS_PROFILE=fuzz`` runs many more.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pvtexmap import FileFormatError, objfile
from pvtexmap.fileaccess import ModelFolder
from pvtexmap.imagedata import write_image

MAX_FUZZ_PIXELS = 1 << 20  # per image, for every file a test reads

VALID = b"""\
mtllib model.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
usemtl a
f 1/1/1 2/2/1 3/3/1
usemtl b
f -4/-3/-1 -2/-1/-1 -1/-2/-1
"""
MTL = b"newmtl a\nKd 1 0 0\nmap_Kd tex.png\nnewmtl b\nd 0.5\n"

fuzz = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    """The path every example writes its file to, beside an MTL and its image."""
    folder = tmp_path_factory.mktemp("fuzz")
    (folder / "model.mtl").write_bytes(MTL)
    write_image(np.zeros((2, 2, 3), np.uint8), folder / "tex.png")
    return folder / "model.obj"


def outcome(path, data, drop_nonfinite=False):
    """Read ``data`` as an OBJ: the Parsed result, checked, or the ValueError raised."""
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            parsed = objfile.read(path, folder=ModelFolder(path), max_pixels=MAX_FUZZ_PIXELS,
                                  drop_nonfinite=drop_nonfinite)
        except FileFormatError as error:
            assert str(error).startswith(f"cannot read {str(path)!r}: ")
            assert error.element is None or error.element.startswith("line ")
            return error
    points = np.asarray(parsed.points)
    assert points.ndim == 2 and points.shape[1] == 3 and np.isfinite(points).all()
    offsets, connectivity = np.asarray(parsed.offsets), np.asarray(parsed.connectivity)
    assert offsets[0] == 0 and offsets[-1] == connectivity.size
    assert (np.diff(offsets) >= 3).all() and offsets.size >= 2
    assert 0 <= connectivity.min() and connectivity.max() < len(points)
    for _, values, _ in parsed.point_arrays:
        assert len(values) == len(points) and np.isfinite(values).all()
    if parsed.material_ids is not None:
        ids = np.asarray(parsed.material_ids)
        assert ids.size == offsets.size - 1
        assert 0 <= ids.min() and ids.max() < len(parsed.materials)
    return parsed


def test_the_valid_file_reads(model):
    parsed = outcome(model, VALID)
    assert parsed.points.tolist() == [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    assert parsed.connectivity.tolist() == [0, 1, 2, 0, 2, 3]
    assert [m.name for m in parsed.materials] == ["a", "b"]
    assert parsed.materials[0].texture.shape == (2, 2, 3)


@fuzz
@given(st.binary(max_size=800), st.booleans())
def test_random_bytes(model, data, drop_nonfinite):
    outcome(model, data, drop_nonfinite)


NUMBERS = st.one_of(st.integers(-12, 12).map(str), st.floats(allow_nan=True).map(repr),
                    st.sampled_from(["nan", "-inf", "inf", "1e400", "-1e-400", "1e39",
                                     "+-1", "0x10", "1e", ".", "-0", "9" * 30]))
CORNERS = st.lists(st.one_of(st.integers(-12, 12).map(str), st.just("")),
                   min_size=1, max_size=4).map("/".join)
WORDS = st.one_of(NUMBERS, CORNERS, st.text(max_size=6),
                  st.sampled_from(["model.mtl", "../model.mtl", "/etc/passwd", "a", "b", "#"]))
KEYWORDS = st.sampled_from(["v", "vt", "vn", "f", "f", "f", "usemtl", "mtllib", "g", "o",
                            "s", "l", "#", "", "vp", "F"])
ENDINGS = st.sampled_from(["\n", "\r\n", "\\\n", " \\\r\n", "\r", ""])
LINES = st.tuples(KEYWORDS, st.lists(WORDS, max_size=6), ENDINGS).map(
    lambda line: " ".join([line[0], *line[1]]) + line[2])


@fuzz
@given(st.lists(LINES, max_size=24), st.booleans())
def test_lines_of_obj_words(model, lines, drop_nonfinite):
    outcome(model, "".join(lines).encode("utf-8", "surrogatepass"), drop_nonfinite)


@fuzz
@given(st.lists(st.tuples(st.sampled_from(["change", "insert", "delete"]),
                          st.integers(0, len(VALID) - 1), st.integers(0, 255)),
                min_size=1, max_size=8),
       st.integers(0, len(VALID)), st.booleans())
def test_the_valid_file_changed_or_cut(model, changes, keep, drop_nonfinite):
    data = bytearray(VALID)
    for kind, at, value in changes:
        at = min(at, len(data))
        if kind == "change" and at < len(data):
            data[at] = value
        elif kind == "insert":
            data.insert(at, value)
        elif at < len(data):
            del data[at]
    outcome(model, bytes(data[:keep]), drop_nonfinite)


@st.composite
def faces(draw):
    """A valid file of random vertices and faces (absolute and relative indices, some
    before vertices further down): its text, the positions and each face's vertices."""
    positions = draw(st.lists(st.tuples(*[st.floats(-1e6, 1e6, width=32)] * 3),
                              min_size=3, max_size=12, unique=True))
    lines, polygons, seen = [], [], 0
    for position in positions:
        lines.append("v {!r} {!r} {!r}".format(*position))
        seen += 1
        if seen >= 3 and draw(st.booleans()):
            corners = draw(st.lists(st.integers(0, len(positions) - 1), min_size=3,
                                    max_size=6))
            # a vertex defined by now may be named back from the last one; any by number
            words = [f"-{seen - i}" if i < seen and draw(st.booleans()) else f"{i + 1}"
                     for i in corners]
            lines.append("f " + " ".join(words))
            polygons.append(corners)
    if not polygons:
        lines.append("f 1 2 3")
        polygons.append([0, 1, 2])
    return "\n".join(lines) + "\n", np.array(positions), polygons


@fuzz
@given(faces())
def test_valid_faces_read_to_the_vertices_they_name(model, case):
    text, positions, polygons = case
    parsed = outcome(model, text.encode())
    ids = parsed.point_arrays[0][1]  # vtkOriginalPointIds: the file vertex of each point
    offsets, connectivity = parsed.offsets, parsed.connectivity
    assert [ids[connectivity[a:b]].tolist() for a, b in zip(offsets[:-1], offsets[1:])] == (
        polygons)
    assert np.array_equal(parsed.points[connectivity], positions[ids[connectivity]])
