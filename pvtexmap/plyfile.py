"""PLY with a texture, as MeshLab and OpenMVS write it, in and out.

The texture is named in the header (``comment TextureFile tex.png``, one
line per texture); texture coordinates are per face corner (a face's
``texcoord`` list of ``u0 v0 u1 v1 ...``, with ``texnumber`` saying which
texture) or per vertex (``s``/``t``, ``u``/``v``, ``texture_u``/``texture_v``),
v up as in VTK. ASCII and binary (either byte order) are read; binary little
endian is written. The reader believes nothing before it is checked: the
header's counts against the bytes the file has (in Python's unbounded
integers, before anything is allocated), every vertex index against the
vertices, each ``texcoord`` list against its face's corners, every number
for NaN and infinity; the texture files are opened only inside the model's
folder (:class:`~pvtexmap.fileaccess.ModelFolder`) and decoded as the MTL's
images are. A refusal is a :class:`~pvtexmap.fileaccess.FileFormatError`
naming the file and the element (``face 12``). Used through
:mod:`pvtexmap.textured`, which picks a format by the file's suffix; the
types come from :mod:`pvtexmap.texturedtypes`.
"""

from __future__ import annotations

import struct
import warnings
from pathlib import Path, PureWindowsPath
from typing import NamedTuple

import numpy as np

from .fileaccess import FileFormatError, replacing
from .names import NORMALS, TCOORDS
from .objfile import MAX_FACE_CORNERS, _file_name, _ImageFiles, _read_map, corner_points
from .texturedtypes import Material, Parsed, dropped_fields, used_materials

# PLY's property types and numpy's
_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
          "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
          "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
          "float64": "f8"}
_STRUCT = {"i1": "b", "u1": "B", "i2": "h", "u2": "H", "i4": "i", "u4": "I", "f4": "f",
           "f8": "d"}
_ENCODINGS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
# the header ends within this many bytes (real headers are a few hundred)
_MAX_HEADER = 1 << 16
# the names of per-vertex texture coordinates, as tools write them
_UV_NAMES = (("s", "t"), ("u", "v"), ("texture_u", "texture_v"), ("texture_s", "texture_t"))
_INDICES = ("vertex_indices", "vertex_index")
# the fields of a Material a PLY holds: its texture (a file per material)
_KEPT = {"texture"}


class _Property(NamedTuple):
    name: str
    dtype: str  # numpy's code, without the byte order
    count: str | None  # a list's count type, None for a scalar


class _Element(NamedTuple):
    name: str
    count: int
    properties: list
    line: int  # of its header line


def _header(path, data):
    """(encoding, elements, texture file names, byte where the data starts) of a PLY."""
    def refuse(problem, line=None):
        raise FileFormatError(path, problem, element=None if line is None else f"line {line}")

    if not (data[:4] in (b"ply\n", b"ply\r") or data[:5] == b"ply\r\n"):
        refuse("not a PLY file: it does not start with the line 'ply'")
    end = data.find(b"end_header", 0, _MAX_HEADER)
    if end < 0:
        refuse(f"no 'end_header' line in its first {_MAX_HEADER} bytes")
    start = end + len(b"end_header")
    start += data[start:start + 2].startswith(b"\r")
    if data[start:start + 1] != b"\n":
        refuse("its 'end_header' line does not end with a line break")
    encoding, elements, textures = None, [], []
    lines = data[:end].decode("latin-1").splitlines()
    for number, line in enumerate(lines[1:], 2):
        words = line.split()
        if not words:
            continue
        if words[0] == "comment":
            if len(words) >= 3 and words[1].lower() == "texturefile":
                textures.append(line.split(None, 2)[2].strip())
        elif words[0] == "obj_info":
            continue
        elif words[0] == "format":
            if len(words) != 3 or words[1] not in _ENCODINGS or words[2] != "1.0":
                refuse(f"its format line {line.strip()[:80]!r} is not 'format ascii 1.0', "
                       "'format binary_little_endian 1.0' or 'format binary_big_endian 1.0'",
                       number)
            encoding = words[1]
        elif words[0] == "element":
            if len(words) != 3 or not words[2].isdigit():
                refuse(f"its element line {line.strip()[:80]!r} is not 'element NAME COUNT'",
                       number)
            elements.append(_Element(words[1], int(words[2]), [], number))
        elif words[0] == "property":
            if not elements:
                refuse("a property comes before any element", number)
            if len(words) == 3 and words[1] in _TYPES:
                prop = _Property(words[2], _TYPES[words[1]], None)
            elif len(words) == 5 and words[1] == "list" and words[2] in _TYPES \
                    and _TYPES[words[2]][0] in "iu" and words[3] in _TYPES:
                prop = _Property(words[4], _TYPES[words[3]], _TYPES[words[2]])
            else:
                refuse(f"its property line {line.strip()[:80]!r} is not 'property TYPE NAME' "
                       "or 'property list COUNT_TYPE TYPE NAME' of PLY's types", number)
            if any(p.name == prop.name for p in elements[-1].properties):
                refuse(f"element {elements[-1].name!r} has two properties {prop.name!r}", number)
            elements[-1].properties.append(prop)
        else:
            refuse(f"its header line {line.strip()[:80]!r} is not a PLY header statement",
                   number)
    if encoding is None:
        refuse("it has no 'format' line")
    return encoding, elements, textures, start + 1


class _Body:
    """The data of a PLY after its header, read element by element: ``read(element)``
    gives each property's values, a scalar's as (count,), a list's as (counts, values)
    with its values (count, n) when every list has n, else flat."""

    def __init__(self, path, data, start, encoding):
        self.path, self.data, self.position = path, data, start
        self.endian = _ENCODINGS[encoding]
        if self.endian is None:
            try:  # every number at once: PLY's ASCII data is only numbers
                self.numbers = np.array(data[start:].split(), np.float64)
            except ValueError as error:
                raise FileFormatError(path, f"its ASCII data holds a word that is not a "
                                      f"number ({str(error)[-60:]})") from None
            self.position = 0

    def fail(self, element, problem):
        raise FileFormatError(self.path, problem, element=f"element {element.name!r}")

    def read(self, element):
        columns = self._ascii(element) if self.endian is None else self._binary(element)
        return {prop.name: column for prop, column in zip(element.properties, columns)}

    # -- binary --------------------------------------------------------------------

    def _binary(self, element):
        endian, data = self.endian, self.data
        least = sum(np.dtype(p.count or p.dtype).itemsize for p in element.properties)
        if element.count * least > len(data) - self.position:
            self.fail(element, f"its {element.count} rows need at least {element.count * least} "
                      f"bytes, and the file has {len(data) - self.position} left")
        fields, at = [], self.position  # the layout of row 0, to read every row so
        for index, prop in enumerate(element.properties):
            if prop.count is None:
                fields.append((f"p{index}", endian + prop.dtype))
                at += np.dtype(prop.dtype).itemsize
                continue
            size = np.dtype(prop.count).itemsize
            n = 0
            if element.count and at + size <= len(data):
                n = int(np.frombuffer(data, endian + prop.count, 1, at)[0])
            fields += [(f"n{index}", endian + prop.count), (f"p{index}", endian + prop.dtype, (n,))]
            at += size + n * np.dtype(prop.dtype).itemsize
        layout = np.dtype(fields)
        if self.position + layout.itemsize * element.count <= len(data):
            rows = np.frombuffer(data, layout, element.count, self.position)
            if all((rows[f"n{i}"] == rows[f"p{i}"].shape[1]).all()
                   for i, prop in enumerate(element.properties) if prop.count):
                self.position += layout.itemsize * element.count
                return [rows[f"p{i}"] if prop.count is None
                        else (rows[f"n{i}"].astype(np.int64), rows[f"p{i}"].copy())
                        for i, prop in enumerate(element.properties)]
        return self._binary_rows(element)

    def _binary_rows(self, element):
        """Lists of different lengths: row by row."""
        endian, data = self.endian, self.data
        values = [[] for _ in element.properties]
        counts = [[] for _ in element.properties]
        at = self.position
        for row in range(element.count):
            for index, prop in enumerate(element.properties):
                n, code = 1, _STRUCT[prop.dtype]
                if prop.count is not None:
                    size = struct.calcsize(_STRUCT[prop.count])
                    if at + size > len(data):
                        self.fail(element, f"row {row} runs past the end of the file")
                    (n,) = struct.unpack_from(endian + _STRUCT[prop.count], data, at)
                    at += size
                    counts[index].append(n)
                size = n * struct.calcsize(code)
                if at + size > len(data):
                    self.fail(element, f"row {row} runs past the end of the file")
                values[index].extend(struct.unpack_from(f"{endian}{n}{code}", data, at))
                at += size
        self.position = at
        return [np.array(v, prop.dtype) if prop.count is None
                else (np.array(c, np.int64), np.array(v, prop.dtype))
                for prop, v, c in zip(element.properties, values, counts)]

    # -- ASCII ---------------------------------------------------------------------

    def _ascii(self, element):
        numbers, start = self.numbers, self.position
        width = len(element.properties)  # numbers per row when the lists are empty
        if element.count * width > numbers.size - start:
            self.fail(element, f"its {element.count} rows need at least "
                      f"{element.count * width} numbers, and the file has "
                      f"{numbers.size - start} left")
        spans, at = [], start  # the layout of row 0
        for prop in element.properties:
            n = 0
            if prop.count is not None:
                n = int(numbers[at]) if element.count and at < numbers.size else 0
                at += 1
            spans.append(n)
            at += n if prop.count is not None else 1
        row = at - start
        if element.count == 0 or start + row * element.count <= numbers.size:
            rows = numbers[start:start + row * element.count].reshape(element.count, row)
            columns, at, fixed = [], 0, True
            for prop, n in zip(element.properties, spans):
                if prop.count is None:
                    columns.append(rows[:, at])
                    at += 1
                else:
                    fixed &= bool((rows[:, at] == n).all())
                    columns.append((rows[:, at], rows[:, at + 1:at + 1 + n]))
                    at += 1 + n
            if fixed:
                self.position = start + row * element.count
                return [self._typed(element, prop, column)
                        for prop, column in zip(element.properties, columns)]
        return self._ascii_rows(element)

    def _ascii_rows(self, element):
        """Lists of different lengths: row by row."""
        numbers, at = self.numbers, self.position
        values = [[] for _ in element.properties]
        counts = [[] for _ in element.properties]
        for row in range(element.count):
            for index, prop in enumerate(element.properties):
                n = 1
                if prop.count is not None:
                    if at >= numbers.size:
                        self.fail(element, f"row {row} runs past the end of the file")
                    n = numbers[at]
                    if not (n.is_integer() and 0 <= n <= MAX_FACE_CORNERS * 2):
                        self.fail(element, f"row {row}'s list of {prop.name!r} has {n} items, "
                                  "not a count")
                    n, at = int(n), at + 1
                    counts[index].append(n)
                if at + n > numbers.size:
                    self.fail(element, f"row {row} runs past the end of the file")
                values[index].append(numbers[at:at + n])
                at += n
        self.position = at
        columns = [np.concatenate(v) if v else np.zeros(0) for v in values]
        return [self._typed(element, prop, column if prop.count is None
                            else (np.array(c, np.float64), column))
                for prop, column, c in zip(element.properties, columns, counts)]

    def _typed(self, element, prop, column):
        """An ASCII column (float64) in its property's type, integers checked as such."""
        counts, values = (None, column) if prop.count is None else column
        if np.dtype(prop.dtype).kind in "iu":
            if not np.isfinite(values).all() or (values != np.round(values)).any():
                self.fail(element, f"its {prop.name!r} holds a number that is not an integer")
            values = values.astype(np.int64)
        return values if counts is None else (counts.astype(np.int64), values)


def has_texture(path):
    """Whether a PLY file's header names a texture (``comment TextureFile``) or gives
    faces ``texcoord`` lists: what VTK's reader drops (a file with neither, or with a
    header this reader refuses, reads as it always has, through VTK's).

    Examples
    --------
    >>> import os, tempfile
    >>> from pvtexmap import plyfile
    >>> path = os.path.join(tempfile.mkdtemp(), "m.ply")
    >>> with open(path, "w") as f:
    ...     _ = f.write("ply\\nformat ascii 1.0\\ncomment TextureFile m.png\\n"
    ...                 "element vertex 0\\nend_header\\n")
    >>> plyfile.has_texture(path)
    True
    """
    path = Path(path)
    with open(path, "rb") as file:
        data = file.read(_MAX_HEADER + 2)
    try:
        _, elements, textures, _ = _header(path, data)
    except FileFormatError:
        return False
    return bool(textures) or any(p.name == "texcoord" and p.count is not None
                                 for e in elements if e.name == "face" for p in e.properties)


def read(path, *, folder, max_pixels, drop_nonfinite=False):
    """Read a PLY mesh, its texture coordinates and the textures its header names.

    Parameters
    ----------
    path : pathlib.Path
        The ``.ply`` file.
    folder : pvtexmap.fileaccess.ModelFolder
        Where its ``TextureFile`` images may be opened.
    max_pixels : int
        The largest image decoded, in pixels (checked from its header).
    drop_nonfinite : bool, default: False
        Leave out (with a warning that counts them) the faces that use a
        vertex whose position, normal or texture coordinates hold NaN or
        infinity, instead of refusing the file.

    Returns
    -------
    pvtexmap.texturedtypes.Parsed
        A material per ``TextureFile`` (one without when there is none),
        ``"Material Ids"`` from ``texnumber``; with per-face texture
        coordinates a vertex is split where its corners differ
        (``vtkOriginalPointIds`` names the vertex).

    Raises
    ------
    FileFormatError
        What in the file is not PLY, or not a mesh, naming the element.

    Examples
    --------
    >>> import os, tempfile
    >>> from pvtexmap import plyfile
    >>> from pvtexmap.fileaccess import ModelFolder
    >>> path = os.path.join(tempfile.mkdtemp(), "tri.ply")
    >>> with open(path, "w") as f:
    ...     _ = f.write("ply\\nformat ascii 1.0\\nelement vertex 3\\nproperty float x\\n"
    ...                 "property float y\\nproperty float z\\nelement face 1\\n"
    ...                 "property list uchar int vertex_indices\\n"
    ...                 "property list uchar float texcoord\\nend_header\\n"
    ...                 "0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 2 6 0 0 1 0 0 1\\n")
    >>> parsed = plyfile.read(path, folder=ModelFolder(path), max_pixels=2**20)
    >>> parsed.connectivity.tolist(), parsed.point_arrays[-1][1].tolist()
    ([0, 1, 2], [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    >>> with open(path, "w") as f:
    ...     _ = f.write("ply\\nformat ascii 1.0\\nelement vertex 3\\nproperty float x\\n"
    ...                 "property float y\\nproperty float z\\nelement face 1\\n"
    ...                 "property list uchar int vertex_indices\\n"
    ...                 "property list uchar float texcoord\\nend_header\\n"
    ...                 "0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 2 4 0 0 1 0\\n")
    >>> plyfile.read(path, folder=ModelFolder(path), max_pixels=2**20)
    Traceback (most recent call last):
    ...
    pvtexmap.fileaccess.FileFormatError: cannot read '...tri.ply': face 0: its texcoord list \
has 4 numbers; a face of 3 corners needs 6 (u and v per corner)
    """
    path = Path(path)
    data = folder.read_bytes(path)
    encoding, elements, textures, start = _header(path, data)
    body = _Body(path, data, start, encoding)
    vertex = face = None
    for element in elements:  # every element read in order: the ones after need it
        columns = body.read(element)
        if element.name == "vertex" and vertex is None:
            vertex = (element, columns)
        elif element.name == "face" and face is None:
            face = (element, columns)
    if vertex is None or face is None or not face[0].count:
        raise FileFormatError(path, "it has no " + ("vertex element" if vertex is None
                                                    else "faces"))
    used = {"vertex": {"x", "y", "z", "nx", "ny", "nz", *sum(_UV_NAMES, ())},
            "face": {*_INDICES, "texcoord", "texnumber"}}
    unused = []
    for element in elements:
        if element is vertex[0] or element is face[0]:
            names = [p.name for p in element.properties if p.name not in used[element.name]]
            if names:
                unused.append(f"the {element.name} properties {', '.join(names)}")
        else:
            unused.append(f"element {element.name!r}")
    if unused:
        warnings.warn(f"{str(path)!r}: what pvtexmap does not read of it is left out: "
                      f"{'; '.join(unused)}", stacklevel=3)
    return _mesh(path, vertex[1], face[1], textures, folder, max_pixels, drop_nonfinite)


def _mesh(path, vertex, face, textures, folder, max_pixels, drop_nonfinite):
    """The Parsed mesh of a PLY's vertex and face columns."""
    def refuse(problem, element="element 'vertex'"):
        raise FileFormatError(path, problem, element=element)

    if not {"x", "y", "z"} <= set(vertex):
        refuse("it has no x, y and z properties")
    scalars = {name: values for name, values in vertex.items() if not isinstance(values, tuple)}
    positions = np.stack([scalars["x"], scalars["y"], scalars["z"]], axis=1)
    positions = positions.astype(np.result_type(positions.dtype, np.float32))
    normals = (np.stack([scalars[k] for k in ("nx", "ny", "nz")], axis=1).astype(np.float32)
               if {"nx", "ny", "nz"} <= set(scalars) else None)
    names = next((pair for pair in _UV_NAMES if set(pair) <= set(scalars)), None)
    uv = (np.stack([scalars[names[0]], scalars[names[1]]], axis=1).astype(np.float32)
          if names else None)
    indices = next((face[name] for name in _INDICES if isinstance(face.get(name), tuple)), None)
    if indices is None:
        refuse("it has no vertex_indices list", "element 'face'")
    counts, ids = indices
    ids = ids.reshape(-1).astype(np.int64)
    if counts.size and counts.max() > MAX_FACE_CORNERS:
        number = int(np.argmax(counts > MAX_FACE_CORNERS))
        refuse(f"it has {int(counts[number])} corners; pvtexmap reads faces of at most "
               f"{MAX_FACE_CORNERS} (triangulate the file first)", f"face {number}")
    bad = np.flatnonzero((ids < 0) | (ids >= positions.shape[0]))
    if bad.size:
        number = int(np.searchsorted(np.cumsum(counts), bad[0], side="right"))
        refuse(f"it refers to vertex {int(ids[bad[0]])}, but the file has "
               f"{positions.shape[0]} vertices", f"face {number}")
    corner_uv = None
    if isinstance(face.get("texcoord"), tuple):
        lengths, corner_uv = face["texcoord"]
        wrong = np.flatnonzero(lengths != 2 * counts)
        if wrong.size:
            number = int(wrong[0])
            refuse(f"its texcoord list has {int(lengths[number])} numbers; a face of "
                   f"{int(counts[number])} corners needs {2 * int(counts[number])} (u and v per "
                   "corner)", f"face {number}")
        corner_uv = corner_uv.reshape(-1, 2).astype(np.float32)
    face_of_corner = np.repeat(np.arange(counts.size), counts)
    keep = counts >= 3  # a face needs three corners
    vertex_bad = ~np.isfinite(positions).all(axis=1)
    for values in (normals, uv):
        if values is not None:
            vertex_bad |= ~np.isfinite(values).all(axis=1)
    if vertex_bad.any() and not drop_nonfinite:
        refuse(f"vertex {int(np.argmax(vertex_bad))} holds a NaN or infinity (in its position, "
               "normal or texture coordinates); pass drop_nonfinite=True to drop the faces "
               "that use such vertices")
    corner_bad = vertex_bad[ids]
    if corner_uv is not None:
        corner_bad |= ~np.isfinite(corner_uv).all(axis=1)
    if corner_bad.any():
        if not drop_nonfinite:
            number = int(face_of_corner[np.argmax(corner_bad)])
            refuse("its texcoord list holds a NaN or infinity; pass drop_nonfinite=True to "
                   "drop the faces with one", f"face {number}")
        dropped = np.zeros(counts.size, bool)
        dropped[face_of_corner[corner_bad]] = True
        warnings.warn(f"{str(path)!r}: dropped {int((dropped & keep).sum())} of "
                      f"{int(keep.sum())} faces, which use a vertex or texture coordinate with "
                      "a NaN or infinity (drop_nonfinite=True)", stacklevel=4)
        keep &= ~dropped
    if not keep.any():
        raise FileFormatError(path, "it has no faces of 3 corners or more" + (
            " without a NaN or infinity" if drop_nonfinite else ""))
    kept_corners = np.repeat(keep, counts)
    ids, counts = ids[kept_corners], counts[keep]
    material_ids = None
    if isinstance(face.get("texnumber"), np.ndarray) and len(textures) > 1:
        material_ids = face["texnumber"].astype(np.int64)
        wrong = np.flatnonzero((material_ids < 0) | (material_ids >= len(textures)))
        if wrong.size:
            refuse(f"its texnumber {int(material_ids[wrong[0]])} is not one of the "
                   f"{len(textures)} TextureFile lines of the header", f"face {int(wrong[0])}")
        material_ids = material_ids[keep]
    if vertex_bad.any():  # the vertices no face uses now: left out, renumbered
        renumber = np.cumsum(~vertex_bad) - 1
        ids = renumber[ids]
        positions, normals, uv = (None if values is None else values[~vertex_bad]
                                  for values in (positions, normals, uv))
    if corner_uv is not None:
        corner_uv = corner_uv[kept_corners]
        corners = np.stack([ids, ids if normals is not None else np.full_like(ids, -1),
                            np.arange(ids.size)], axis=1)
        points, point_arrays, connectivity = corner_points(
            positions, corners, ((np.zeros((0, 3), np.float32) if normals is None else normals,
                                  NORMALS, "normals"), (corner_uv, TCOORDS, "tcoords")))
    else:
        points, connectivity, point_arrays = positions, ids, []
        point_arrays += [(NORMALS, normals, "normals")] * (normals is not None)
        point_arrays += [(TCOORDS, uv, "tcoords")] * (uv is not None)
    offsets = np.zeros(counts.size + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    decoded = {}
    materials = []
    for name in textures or [None]:
        # named as its image (pvtexmap writes <ply>_<material>.png), else as the file
        stem = PureWindowsPath(name).stem if name else path.stem
        material = Material(stem.removeprefix(f"{path.stem}_") or stem)
        if name:
            material.texture = _read_map(name, folder, path, max_pixels, decoded)[0]
        materials.append(material)
    if material_ids is None:
        materials = materials[:1]
    return Parsed(points, offsets, connectivity, point_arrays, material_ids, materials)


def write(path, geometry, materials):
    """Write a binary PLY with ``comment TextureFile`` lines, per-vertex ``s``/``t`` and
    per-face ``texcoord`` lists (what Blender reads, and what MeshLab and OpenMVS
    read), ``texnumber`` with several materials, and the images beside it.

    Points are written as they are (double when float64), normals as
    ``nx ny nz``. A PLY holds a texture per material and nothing else of it:
    the other fields set are named in a
    :class:`~pvtexmap.texturedtypes.MaterialWarning`; with several materials,
    one without a texture gets a 1 x 1 image of its base colour. Returns the
    paths written (the PLY first).
    """
    dropped_fields(path, used_materials(geometry, materials), _KEPT, "PLY")
    points = np.asarray(geometry.points)
    triangles = np.asarray(geometry.triangles)
    distinct = list(dict.fromkeys(materials))
    several = len(distinct) > 1
    files, textures = _ImageFiles(path), []
    for material in distinct:
        image = material.texture
        if image is None and several:
            image = np.rint(np.asarray(material.base_color) * 255).astype(np.uint8)[None, None]
        if image is not None:
            textures.append(files.name(image, _file_name(material.name),
                                       f"material {material.name!r} texture"))
    real = "f8" if points.dtype == np.float64 else "f4"
    vertex = [("x", "<" + real), ("y", "<" + real), ("z", "<" + real)]
    if geometry.normals is not None:
        vertex += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
    if geometry.uv is not None:
        vertex += [("s", "<f4"), ("t", "<f4")]
    rows = np.empty(points.shape[0], vertex)
    for column, name in enumerate("xyz"):
        rows[name] = points[:, column]
    for values, names in ((geometry.normals, ("nx", "ny", "nz")), (geometry.uv, ("s", "t"))):
        for column, name in enumerate(names if values is not None else ()):
            rows[name] = np.asarray(values)[:, column]
    faces = [("n", "u1"), ("vertex_indices", "<i4", (3,))]
    if geometry.uv is not None:
        faces += [("m", "u1"), ("texcoord", "<f4", (6,))]
    if several:
        faces += [("texnumber", "<i4")]
    face_rows = np.empty(triangles.shape[0], faces)
    face_rows["n"] = 3
    face_rows["vertex_indices"] = triangles
    if geometry.uv is not None:
        face_rows["m"] = 6
        face_rows["texcoord"] = np.asarray(geometry.uv, np.float32)[triangles].reshape(-1, 6)
    if several:
        own = {material: index for index, material in enumerate(distinct)}
        ids = (np.zeros(triangles.shape[0], np.int64) if geometry.material_ids is None
               else np.asarray(geometry.material_ids))
        face_rows["texnumber"] = np.array([own[m] for m in materials])[ids]
    types = {"f4": "float", "f8": "double", "u1": "uchar", "i4": "int"}
    header = ["ply", "format binary_little_endian 1.0", "comment written by pvtexmap"]
    header += [f"comment TextureFile {name}" for name in textures]
    header.append(f"element vertex {points.shape[0]}")
    header += [f"property {types[code[1:]]} {name}" for name, code in vertex]
    header.append(f"element face {triangles.shape[0]}")
    header.append("property list uchar int vertex_indices")
    if geometry.uv is not None:
        header.append("property list uchar float texcoord")
    if several:
        header.append("property int texnumber")
    header.append("end_header\n")
    with replacing(path) as file:
        file.write("\n".join(header).encode())
        file.write(rows.tobytes())
        file.write(face_rows.tobytes())
    return [path, *files.written]
