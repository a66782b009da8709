"""Wavefront OBJ + MTL: a reader that keeps the file's vertices, and a writer.

No maintained OBJ reader keeps what a textured mesh needs: VTK's
``vtkOBJReader`` gives every face corner its own point (the file's vertices
are lost, so smooth normals come out faceted), and trimesh's loader merges
or splits without saying which file vertex a point was. This one reads the
file in one compiled pass (``scan_obj`` in ``src/objfile.cpp``) and welds and
splits with numpy: a file vertex is split only where its corners carry
different texture coordinates or normals, and ``vtkOriginalPointIds`` names
the file vertex of every point. Used through :mod:`pvtexmap.textured`, which
picks a format by the file's suffix; the types come from
:mod:`pvtexmap.texturedtypes`.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np

from . import _kernels
from ._checks import normal_map_problem
from .fileaccess import (MAX_IMAGE_BYTES, AdvisedWarning, FileFormatError, ModelFolder, fault,
                         replacing)
from .imagedata import decode_image, encode_png
from .names import NORMALS, ORIGINAL_IDS, TCOORDS
from .seams import merge_points
from .texturedtypes import (UDIM_TILES, UDIM_TOKEN, Material, MaterialWarning, Parsed,
                           UdimTiles, dropped_fields, encoding_of, image_key, image_kind,
                           keep_encoding, tilewise, used_materials)

_BLOCK = 1 << 20  # rows of numbers formatted at a time
# map options and how many values each takes (-o, -s, -t: up to 3)
_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                "-imfchan": 1, "-mm": 2, "-o": 3, "-s": 3, "-t": 3, "-texres": 1, "-type": 1}


_LINES = ("v", "vt", "vn")  # scan_obj's kinds 1, 2, 3 of a line, and a corner's columns
_WHAT = ("vertex", "texture coordinate", "normal")  # what each column of a corner indexes
_QUOTED = 80  # characters of a bad line or corner an error quotes
# material libraries a file may name (real files name one or two); each costs a checked
# look-up in the folders, so 10^5 names would take minutes
MAX_LIBRARIES = 256
# corners one face may have: far above a real polygon (a disc's cap), below what VTK's
# polygon triangulation (quadratic in the corners) can cut in time
MAX_FACE_CORNERS = 1 << 14


def _line(text, offset):
    """The element of a FileFormatError at byte ``offset`` of ``text``: ``"line 12"``."""
    number = text.count(b"\n", 0, offset) + 1
    return f"line {number}"


def _quote(text, start, end):
    words = text[start:min(end, start + 4 * _QUOTED)].decode(errors="replace").strip()
    return repr(words if len(words) <= _QUOTED else words[:_QUOTED] + "...")


def _scan_error(text, path, kind, begin, start, end, column, written, available):
    """The FileFormatError for scan_obj's ``error`` (see src/objfile.cpp)."""
    quoted, what, lines = _quote(text, start, end), _WHAT[column], _LINES[column]
    problem = f"the {_LINES[kind - 1]} line {quoted} is not numbers" if kind <= 3 else {
        4: f"the face corner {quoted} is not v[/vt][/vn] indices",
        5: f"the face corner {quoted} has no vertex index (v[/vt][/vn])",
        6: f"the face corner {quoted} has the {what} index 0; OBJ indices count from 1 "
           "(or back from -1)",
        7: f"the face corner {quoted} refers to {what} {written}, but only {available} "
           f"{lines} lines come before it",
        8: f"the face corner {quoted} refers to {what} {written}, but the file has "
           f"{available} {lines} lines",
    }[kind]
    return FileFormatError(path, problem, element=_line(text, begin))


def _statement(text, start, end):
    """The text of a statement, its continued lines joined."""
    joined = text[start:end].replace(b"\\\r\n", b" ").replace(b"\\\n", b" ")
    return joined.decode(errors="replace")


def _scan(text, path, drop_nonfinite):
    """scan_obj's results (see src/objfile.cpp), checked: the v, vt, vn rows, the (C, 3)
    int64 corners (0-based, -1: not given), the corner count of every f line, the
    ``mtllib`` names, ``(faces before, name number)`` of every ``usemtl`` (U, 2) and the
    names."""
    v, vt, vn, corners, counts, libraries, uses, names, error, nonfinite = _kernels.scan_obj(
        text)
    if error[0]:
        raise _scan_error(text, path, *error)
    kind, begin, start, end = nonfinite
    if kind and not drop_nonfinite:
        raise FileFormatError(path, f"the {_LINES[kind - 1]} line {_quote(text, start, end)} "
                              "has a number that is NaN, infinite or too large to store "
                              "(vt and vn: float32); pass drop_nonfinite=True to drop the "
                              "faces that use it",
                              element=_line(text, begin))
    libraries = [_statement(text, start, end) for start, end in libraries.reshape(-1, 2).tolist()]
    names = [_statement(text, start, end) for start, end in names.reshape(-1, 2).tolist()]
    return (v.reshape(-1, 3), vt.reshape(-1, 2), vn.reshape(-1, 3), corners.reshape(-1, 3),
            counts, libraries, uses.reshape(-1, 2), names)


def _value_ids(indices, values):
    """Index per corner of its distinct value (-1 stays -1): equal values written twice
    in the file count as one."""
    if values.shape[0] == 0:
        return indices
    group = merge_points(values).group
    return np.where(indices >= 0, group[np.clip(indices, 0, None)], -1)


def _finite_rows(values, dtype):
    """Whether each row of ``values`` is finite and in ``dtype``'s range (as scan_obj
    judges them)."""
    return (np.abs(values) <= np.finfo(dtype).max).all(axis=1)


def _nonfinite_faces(corners, counts, columns):
    """The faces (bool per face) with a corner whose v, vt or vn row is not finite as it
    is stored (v float64, vt and vn float32)."""
    bad = np.zeros(corners.shape[0], bool)
    for column, values in enumerate(columns):
        rows = ~_finite_rows(values, np.float32 if column else np.float64)
        if rows.any():
            given = corners[:, column]
            bad |= (given >= 0) & rows[np.clip(given, 0, None)]
    faces = np.zeros(counts.size, bool)
    faces[np.repeat(np.arange(counts.size), counts)[bad]] = True
    return faces


_DEFAULT_MATERIAL = Material()


def _default_material(name):
    """A material without colour or images: the checked default's values under another
    name (Material() would check them again, for each of the 10^5 names a file may use)."""
    material = object.__new__(Material)
    material.__dict__.update(_DEFAULT_MATERIAL.__dict__, name=name, transforms={})
    return material


def read(path, *, folder, max_pixels, drop_nonfinite=False):
    """Parse an OBJ file and the MTL libraries it names (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.obj`` file.
    folder : pvtexmap.fileaccess.ModelFolder
        Where its ``mtllib`` files, and their images, may be (anything else is
        warned about and not opened).
    max_pixels : int
        Passed to :func:`pvtexmap.imagedata.read_image` for every image.
    drop_nonfinite : bool, default: False
        Drop, with a warning, the faces that use a ``v``, ``vt`` or ``vn`` with a
        NaN or infinity, instead of refusing the file.

    Returns
    -------
    pvtexmap.texturedtypes.Parsed

    Raises
    ------
    FileFormatError
        The file is not an OBJ mesh: ``element`` names its line.

    Examples
    --------
    >>> import os, tempfile
    >>> from pvtexmap import objfile
    >>> from pvtexmap.fileaccess import ModelFolder
    >>> path = os.path.join(tempfile.mkdtemp(), "tri.obj")
    >>> with open(path, "w") as f:
    ...     _ = f.write("v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 -1\\n")
    >>> objfile.read(path, folder=ModelFolder(path), max_pixels=2**28).connectivity.tolist()
    [0, 1, 2]
    >>> with open(path, "w") as f:
    ...     _ = f.write("v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 0\\n")
    >>> objfile.read(path, folder=ModelFolder(path), max_pixels=2**28)
    Traceback (most recent call last):
    ...
    pvtexmap.fileaccess.FileFormatError: cannot read '...tri.obj': line 4: the face corner '0' \
has the vertex index 0; OBJ indices count from 1 (or back from -1)
    """
    path = Path(path)
    text = folder.read_bytes(path)  # refused past MAX_FILE_BYTES, as glTF files are
    try:
        return _parse(text, path, folder, max_pixels, drop_nonfinite)
    except MemoryError:  # the corners of "f 1 2 3" lines take ten times the text's size
        raise FileFormatError(path, f"it is too large ({len(text)} bytes) for the memory "
                              "available") from None


def _library_names(statement, folder):
    """The file names of an ``mtllib`` statement: its whole text when that names a file (a
    name with spaces, as Blender reads it), else each of its words."""
    whole = statement.strip()
    if " " in whole and folder.resolve(whole, warn=False) is not None:
        return [whole]
    return whole.split()


def _parse(text, path, folder, max_pixels, drop_nonfinite):
    """:func:`read` of the file's bytes ``text``."""
    positions, texcoords, normals, corners, counts, libraries, uses, names = _scan(
        text, path, drop_nonfinite)
    by_name = {}  # in the order the libraries define them
    statements = list(dict.fromkeys(libraries))  # each distinct one once; past the limit
    libraries = list(dict.fromkeys(  # only counted, so not looked up
        [name for statement in statements[:MAX_LIBRARIES]
         for name in _library_names(statement, folder)]
        + [name for statement in statements[MAX_LIBRARIES:] for name in statement.split()]))
    if len(libraries) > MAX_LIBRARIES:
        warnings.warn(f"{str(path)!r} names {len(libraries)} material libraries; only the first "
                      f"{MAX_LIBRARIES} are read", stacklevel=4)
    found = [folder.resolve(name, what="material library") for name in libraries[:MAX_LIBRARIES]]
    decoded = {}  # the pixels of each image file, read once for all materials naming it
    for mtl_path in dict.fromkeys(found):  # each file once, however many names lead to it
        if mtl_path is None:
            continue
        for material in _read_mtl(mtl_path, folder, max_pixels, decoded):
            by_name.setdefault(material.name, material)
    # the runs of faces between usemtl statements (-1: before the first), empty ones dropped
    starts = np.concatenate([[0], uses[:, 0]])
    sizes = np.diff(np.append(starts, counts.size))
    chunks = np.concatenate([[-1], uses[:, 1]])[sizes > 0]
    sizes = sizes[sizes > 0]
    if not chunks.size:
        raise FileFormatError(path, "it has no faces (f lines)")
    numbers, first = np.unique(chunks, return_index=True)
    chunk_names = [names[i] if i >= 0 else None for i in numbers[np.argsort(first)].tolist()]
    for name in chunk_names:  # in the order of their first faces
        if name not in by_name:  # used, not defined: a material without colour or images
            by_name[name] = _default_material(name or "default")
    chunk_names = set(chunk_names)
    used = {name: i for i, name in enumerate(n for n in by_name if n in chunk_names)}
    materials = [by_name[name] for name in used]  # in the libraries' order
    id_of_number = np.array([used[names[i] if i >= 0 else None] for i in numbers.tolist()],
                            np.int32)
    material_ids = np.repeat(id_of_number[np.searchsorted(numbers, chunks)], sizes)
    if counts.size and counts.max() > MAX_FACE_CORNERS:
        face = int(np.argmax(counts > MAX_FACE_CORNERS))
        raise FileFormatError(path, f"it has {int(counts[face])} corners; pvtexmap reads faces of "
                              f"at most {MAX_FACE_CORNERS} (triangulate the file first)",
                              element=f"f statement {face + 1}")
    keep = counts >= 3  # a face needs three corners
    if drop_nonfinite:
        nonfinite = _nonfinite_faces(corners, counts, (positions, texcoords, normals)) & keep
        if nonfinite.any():
            warnings.warn(f"{str(path)!r}: dropped {int(nonfinite.sum())} of {int(keep.sum())} "
                          "faces, which use a v, vt or vn with a NaN or infinity "
                          "(drop_nonfinite=True)", stacklevel=4)
            keep &= ~nonfinite
    if not keep.any():
        raise FileFormatError(path, "it has no faces of 3 corners or more" + (
            " without a NaN or infinity" if drop_nonfinite else ""))
    if not keep.all():
        corners = corners[np.repeat(keep, counts)]
        counts, material_ids = counts[keep], material_ids[keep]

    points, point_arrays, connectivity = corner_points(
        positions, corners[:, [0, 2, 1]], ((normals, NORMALS, "normals"),
                                           (texcoords, TCOORDS, "tcoords")))
    n_points, n_vertices = points.shape[0], positions.shape[0]
    finite = _finite_rows(positions, np.float64) if drop_nonfinite else None
    if finite is not None and not finite.all():
        # the vertices no face uses now: left out, their points' numbers closed up
        kept = np.ones(n_points, bool)
        kept[:n_vertices] = finite
        connectivity = (np.cumsum(kept) - 1)[connectivity]
        points = points[kept]
        point_arrays = [(name, values[kept], role) for name, values, role in point_arrays]
    offsets = np.zeros(counts.size + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    ids = material_ids if len(materials) > 1 else None
    return Parsed(points, offsets, connectivity, point_arrays, ids, materials)


def corner_points(positions, corners, columns):
    """The points of faces whose corners each name a vertex and a row of some values.

    One point per distinct (vertex, values) of the corners: a vertex is split
    only where its corners carry different values (equal values written twice
    count as one); the first point of a vertex keeps the vertex's id, the
    others are appended in the order they first appear.

    Parameters
    ----------
    positions : (V, 3) float array
    corners : (C, 1 + K) int64 array
        The vertex of each corner, then its row in each of the K ``columns``
        (-1: none given).
    columns : sequence of K (values, name, role)
        The values (R, D) and the point array they become (normals only
        when every corner has one; missing texture coordinates are 0).

    Returns
    -------
    points : (N, 3) array
    point_arrays : list of (name, values, role)
        ``vtkOriginalPointIds`` (the vertex of each point) first.
    connectivity : (C,) int64 array
        The point of each corner.
    """
    keys = np.stack([corners[:, 0]] + [_value_ids(corners[:, k + 1], values)
                                       for k, (values, _, _) in enumerate(columns)], axis=1)
    merged = merge_points(keys)
    vertex = corners[merged.first, 0]
    order = np.argsort(vertex, kind="stable")
    is_first = np.ones(vertex.size, bool)
    is_first[order[1:]] = vertex[order[1:]] != vertex[order[:-1]]
    n_vertices = positions.shape[0]
    point_of_group = np.empty(vertex.size, np.int64)
    point_of_group[is_first] = vertex[is_first]
    source = vertex[~is_first]
    point_of_group[~is_first] = n_vertices + np.arange(source.size)
    n_points = n_vertices + source.size
    points = np.concatenate([positions, positions[source]])
    point_arrays = [(ORIGINAL_IDS, np.concatenate([np.arange(n_vertices), source]), None)]
    for column, (values, name, role) in enumerate(columns, 1):
        given = corners[merged.first, column]
        if (given < 0).all() or (role == "normals" and (given < 0).any()):
            continue  # normals only when every corner has one
        out = np.zeros((n_points, values.shape[1]), np.float32)
        out[point_of_group] = np.where(given[:, None] >= 0, values[np.clip(given, 0, None)], 0)
        point_arrays.append((name, out, role))
    return points, point_arrays, point_of_group[merged.group]


def _map_file(tokens):
    """The file name and options of an MTL map statement's tokens."""
    options, i = {}, 0
    while i < len(tokens) and tokens[i] in _MAP_OPTIONS:
        key, i = tokens[i], i + 1
        values = []
        while len(values) < _MAP_OPTIONS[key] and i < len(tokens) - 1:
            if key in ("-o", "-s", "-t") and not re.fullmatch(r"[-+]?[\d.]+(e[-+]?\d+)?",
                                                                tokens[i]):
                break
            values.append(tokens[i])
            i += 1
        options[key] = values
    return " ".join(tokens[i:]), options


# MTL map statements (lower case, as tools spell them variously) and their canonical names
_MAPS = {name.lower(): name for name in (
    "map_Kd", "map_Ke", "map_Ks", "map_Ns", "map_d", "map_Pr", "map_Pm", "norm",
    "map_Bump", "bump", "map_Disp", "disp")}
# the maps that are the image of a Material field as they are
_IMAGE_MAPS = {"map_Kd": "texture", "map_Ke": "emissive", "map_Ks": "specular",
               "map_Ns": "shininess"}
# maps that are a normal map when their image is one by content (else a height map)
_BUMP_MAPS = ("map_Bump", "bump", "map_Disp", "disp")
# the Phong model's statements, which have no place in metallic-roughness: read past
_PHONG = {"Ka", "Ks", "Ns", "Ni", "illum", "Tf", "sharpness"}
# -imfchan's channels of an (H, W, C) image: r, g, b; m (matte) the alpha; l the luminance
_CHANNELS = {"r": 0, "g": 1, "b": 2}


def _read_mtl(path, folder, max_pixels, decoded):
    """The materials of the MTL file ``path`` (that ``folder`` resolved), its images
    through ``decoded`` (see :func:`_read_map`); an unreadable file, and a bad line or
    image in it, are warned about, not fatal, and so (once for the file) are the
    statements it has that no Material field holds."""
    try:
        text = folder.read_bytes(path, element="material library")
    except FileFormatError as error:
        warnings.warn(f"{error}; materials without colours or images", stacklevel=5)
        return []
    # its images: beside it first, inside the same folders
    images = ModelFolder(path, search_paths=[root for root in folder.roots if root != path.parent],
                         allow_outside=folder.allow_outside)
    blocks, unused = [], {}  # (name, [(key, args, raw, line)]) per newmtl; unused: key: lines
    for number, raw in enumerate(text.decode(errors="replace").splitlines(), 1):
        tokens = raw.split("#", 1)[0].split()
        if not tokens:
            continue
        key, args = tokens[0], tokens[1:]
        if key == "newmtl":
            blocks.append((" ".join(args) or f"material_{len(blocks)}", []))
        elif key in _PHONG:
            continue
        elif blocks and (key in ("Kd", "d", "Tr", "Pr", "Pm", "Ke") or key.lower() in _MAPS):
            blocks[-1][1].append((_MAPS.get(key.lower(), key), args, raw, number))
        else:
            unused.setdefault(key[:_QUOTED], []).append(number)
    materials = [_mtl_material(name, statements, path, images, max_pixels, decoded, unused)
                 for name, statements in blocks]
    if unused:
        said = "; ".join(f"{key} (line{'s' if len(lines) > 1 else ''} "
                         f"{', '.join(map(str, lines[:3]))}{', ...' if len(lines) > 3 else ''})"
                         for key, lines in unused.items())
        warnings.warn(MaterialWarning(f"{str(path)!r}: statements no material field holds, "
                                      f"left out: {said}"), stacklevel=5)
    return materials


def _mtl_material(name, statements, path, images, max_pixels, decoded, unused):
    """The Material of one ``newmtl``'s statements; what it cannot use goes to ``unused``."""
    material = _default_material(name)
    maps, seen_d = {}, False  # map name: (pixels, options, file, line); d wins over Tr
    for key, args, raw, number in statements:
        try:
            if key == "Kd" and len(args) >= 3:
                material.base_color = _finite(args[:3]) + material.base_color[3:]
            elif key == "d" and args and args[0] != "-halo":
                alpha = min(max(_finite(args[:1])[0], 0.0), 1.0)
                material.base_color = material.base_color[:3] + (alpha,)
                seen_d = True
            elif key == "Tr" and args and not seen_d:
                # transparency, 1 - d; but VTK's OBJ exporter (and others) write the
                # opacity here, so "Tr 1" (an invisible material) is read as opaque
                transparency = min(max(_finite(args[:1])[0], 0.0), 1.0)
                alpha = 1.0 if transparency == 1.0 else 1.0 - transparency
                material.base_color = material.base_color[:3] + (alpha,)
            elif key in ("Pr", "Pm") and args:
                setattr(material, "roughness" if key == "Pr" else "metallic",
                        min(max(_finite(args[:1])[0], 0.0), 1.0))
            elif key == "Ke" and len(args) >= 3:
                emitted = np.maximum(_finite(args[:3]), 0.0)
                top = float(emitted.max())  # Ke past 1 is emission of strength Ke's largest
                material.emissive_color = tuple((emitted / top if top > 1 else emitted).tolist())
                material.emissive_strength = max(top, 1.0)
            elif key in _MAPS.values() and key not in maps:
                file_name, options = _map_file(args)
                for option in ("-bm", "-o", "-s"):
                    if options.get(option):
                        options[option] = _finite(options[option][:1 if option == "-bm" else 2])
                image, file = _read_map(file_name, images, path, max_pixels, decoded)
                if image is not None:
                    maps[key] = (image, options, file, number)
        except ValueError:
            warnings.warn(f"{str(path)!r}: cannot read {raw.strip()[:_QUOTED]!r}", stacklevel=6)
    for key, field in _IMAGE_MAPS.items():
        if key in maps:
            setattr(material, field, maps[key][0])
    if "map_Kd" in maps and maps["map_Kd"][1].get("-clamp") == ["on"]:
        material.wrap = "clamp"
    normal = None  # the statement the normal map came from
    for key in ["norm"] if "norm" in maps else [key for key in _BUMP_MAPS if key in maps]:
        image, _, _, number = maps[key]
        probe = next(iter(image.values())) if isinstance(image, UdimTiles) else image
        if key != "norm" and (np.ndim(probe) != 3 or probe.shape[2] < 3
                              or normal_map_problem(probe)):
            unused.setdefault(f"{key} of a height map, not a normal map (make one with "
                              "pvtexmap.textures.height_to_normal_map)", []).append(number)
            continue
        material.normal_map = image
        normal = key
        scales = [maps[other][1]["-bm"][0] for other in ("norm", *_BUMP_MAPS)
                  if other in maps and "-bm" in maps[other][1]]
        if scales:  # the bump statement beside a norm carries the scale, as pvtexmap writes
            material.normal_scale = scales[0]
        break
    if "map_Pr" in maps or "map_Pm" in maps:
        material.metallic_roughness = _tiled(_metallic_roughness, maps.get("map_Pr"),
                                             maps.get("map_Pm"))
    if "map_d" in maps:
        material.texture = _tiled(lambda color, alpha: color[0] if alpha is None
                                  else _with_alpha(color, alpha), maps.get("map_Kd"),
                                  maps["map_d"])
    if "map_d" in maps or material.base_color[3] < 1:
        material.alpha_mode = "blend"
    sources = {**{field: key for key, field in _IMAGE_MAPS.items()}, "normal_map": normal,
               "metallic_roughness": "map_Pr" if "map_Pr" in maps else "map_Pm"}
    material.transforms = {field: transform for field, key in sources.items()
                           if getattr(material, field) is not None and key in maps
                           and (transform := _transform(maps[key][1]))}
    material.__post_init__()  # the checks, on the values read
    return material


def _tiled(function, *entries):
    """``function(*entries)`` of map entries ``(pixels, options, file, line)`` (or None),
    tile by tile where some entry's pixels are :class:`UdimTiles`: an entry without tiles
    serves every tile, one without a tile is None there."""
    numbers = sorted({number for entry in entries if entry is not None
                      and isinstance(entry[0], UdimTiles) for number in entry[0]})
    if not numbers:
        return function(*entries)

    def at(entry, number):
        if entry is None or not isinstance(entry[0], UdimTiles):
            return entry
        return (entry[0][number], *entry[1:]) if number in entry[0] else None

    return UdimTiles({number: function(*(at(entry, number) for entry in entries))
                      for number in numbers})


def _transform(options):
    """The ``KHR_texture_transform`` (glTF's terms, v down) of a map's ``-o`` and ``-s``,
    or None for none (or the identity). A map is looked up at ``o + s * (u, v)``, v up,
    as Blender's importer reads them."""
    offset = (*options.get("-o", ()), 0.0, 0.0)[:2]
    scale = (*options.get("-s", ()), 1.0, 1.0)[:2]
    if offset == (0.0, 0.0) and scale == (1.0, 1.0):
        return None
    return {"offset": (offset[0], 1.0 - offset[1] - scale[1]), "scale": scale}


def _map_options(material, field):
    """The ``-o`` and ``-s`` options of the map of ``field`` (its transform without the
    rotation, which MTL has no option for)."""
    transform = material.transforms.get(field)
    if not transform:
        return ""
    (ou, ov), (su, sv) = transform.get("offset", (0.0, 0.0)), transform.get("scale", (1.0, 1.0))
    return f"-o {ou:.9g} {1.0 - ov - sv:.9g} -s {su:.9g} {sv:.9g} "


def _channel(image, options, default):
    """One channel (H, W) of an image, as ``-imfchan`` names it (``default`` without)."""
    image = image if image.ndim == 3 else image[:, :, None]
    chosen = (options.get("-imfchan") or [default])[0]
    if chosen == "m":
        return image[:, :, -1] if image.shape[2] in (2, 4) else image[:, :, 0]
    if chosen == "l" and image.shape[2] >= 3:
        rgb = image[:, :, :3].astype(np.float64) @ [0.2126, 0.7152, 0.0722]
        return np.rint(rgb).astype(image.dtype)
    return image[:, :, min(_CHANNELS.get(chosen, 0), image.shape[2] - 1)]


def _resized(channel, shape):
    """A (H, W) channel at another (H, W) shape, nearest texel."""
    if channel.shape == shape:
        return channel
    rows = (np.arange(shape[0]) * channel.shape[0]) // shape[0]
    columns = (np.arange(shape[1]) * channel.shape[1]) // shape[1]
    return channel[rows[:, None], columns]


def _as_dtype(channel, dtype):
    """A uint8 or uint16 channel in ``dtype`` (8-bit values times 257 up, divided down)."""
    if channel.dtype == dtype:
        return channel
    if dtype == np.uint16:
        return channel.astype(np.uint16) * 257
    return np.rint(channel / 257).astype(np.uint8)


def _metallic_roughness(roughness, metallic):
    """glTF's metallic-roughness image (roughness green, metallic blue, red full) of the
    ``map_Pr`` and ``map_Pm`` entries (either None): the one file they both name as
    its green and blue channels as it is, else the channels packed."""
    given = [entry for entry in (roughness, metallic) if entry is not None]
    if (len(given) == 2 and roughness[2] == metallic[2]
            and (roughness[1].get("-imfchan"), metallic[1].get("-imfchan")) == (["g"], ["b"])):
        return roughness[0]
    shape = max((entry[0].shape[:2] for entry in given), key=lambda s: s[0] * s[1])
    dtype = np.uint16 if any(entry[0].dtype == np.uint16 for entry in given) else np.uint8
    packed = np.full((*shape, 3), np.iinfo(dtype).max, dtype)
    for column, entry in ((1, roughness), (2, metallic)):
        if entry is not None:
            packed[:, :, column] = _as_dtype(_resized(_channel(entry[0], entry[1], "r"), shape),
                                             dtype)
    return packed


def _with_alpha(color, alpha):
    """The base-colour image of the ``map_Kd`` entry (or white) with the ``map_d`` entry's
    channel as its alpha: the map_Kd image as it is when map_d names its alpha."""
    if color is not None and color[2] == alpha[2] and color[0].ndim == 3 \
            and color[0].shape[2] in (2, 4) and alpha[1].get("-imfchan", ["m"]) == ["m"]:
        return color[0]
    image = alpha[0] if alpha[0].ndim == 3 else alpha[0][:, :, None]
    channel = _channel(image, alpha[1], "m" if image.shape[2] in (2, 4) else "r")
    if color is None:
        rgb = np.full((*channel.shape, 3), np.iinfo(channel.dtype).max, channel.dtype)
    else:
        rgb = color[0] if color[0].ndim == 3 else color[0][:, :, None]
        rgb = rgb[:, :, :3] if rgb.shape[2] >= 3 else np.repeat(rgb[:, :, :1], 3, axis=2)
        channel = _as_dtype(_resized(channel, rgb.shape[:2]), rgb.dtype)
    return np.concatenate([rgb, channel[:, :, None]], axis=2)


def _finite(words):
    """The words as finite floats, or a ValueError."""
    values = tuple(float(word) for word in words)
    if not np.isfinite(values).all():
        raise ValueError("not finite")
    return values


def _read_map(name, images, mtl_path, max_pixels, decoded):
    """``(pixels, file)`` of the image an MTL map statement names, or (None, None) (warned
    about); ``decoded`` holds them by file, so materials naming one image share one array,
    and each array remembers the bytes it was decoded from (written again while unchanged).
    A name with ``<UDIM>`` gives the :class:`UdimTiles` of the files with a tile number
    there (each found as any file the MTL names), and its first tile's file."""
    if UDIM_TOKEN in name:
        found = {number: path for number in UDIM_TILES
                 if (path := images.resolve(name.replace(UDIM_TOKEN, str(number)),
                                            warn=False)) is not None}
        if not found:
            warnings.warn(f"{str(mtl_path)!r}: its UDIM texture {name!r} has no tile files "
                          "(1001 to 1100) beside it; it is left out", UserWarning, stacklevel=7)
            return None, None
        tiles = {number: _decoded(path, images, mtl_path, max_pixels, decoded)
                 for number, path in found.items()}
        tiles = {number: pixels for number, pixels in tiles.items() if pixels is not None}
        return (UdimTiles(tiles), next(iter(found.values()))) if tiles else (None, None)
    image_path = images.resolve(name, what="texture")
    if image_path is None:
        return None, None
    return _decoded(image_path, images, mtl_path, max_pixels, decoded), image_path


def _decoded(image_path, images, mtl_path, max_pixels, decoded):
    """The pixels of the image file ``image_path``, decoded once (None: warned about)."""
    if image_path not in decoded:
        try:
            data = images.read_bytes(image_path, limit=MAX_IMAGE_BYTES, element="texture")
            pixels = np.asarray(decode_image(data, name=f"texture {image_path.name!r}",
                                             max_pixels=max_pixels))
            decoded[image_path] = keep_encoding(pixels, data) if image_kind(data) else pixels
        except (ValueError, TypeError) as error:
            text, advice = fault(error)  # the image's fault, and what to do
            warnings.warn(AdvisedWarning(f"{str(mtl_path)!r}: {text}; the material goes "
                                         "without it", advice), stacklevel=8)
            decoded[image_path] = None
    return decoded[image_path]


def _file_name(text):
    """A material name made safe for OBJ statements and file names."""
    return re.sub(r"[^\w.-]+", "_", text).strip("_") or "material"


def _write_rows(file, parts, values, precision=9):
    """Write the rows of ``values`` (R, K) to the binary ``file`` as lines ``parts[0]
    values[r, 0] parts[1] ... parts[K]``, floats as ``"%.{precision}g"``."""
    values = np.asarray(values)
    dtype = (np.int64 if values.dtype.kind in "bi" else np.uint64 if values.dtype.kind == "u" else
             values.dtype if values.dtype in (np.float32, np.float64) else np.float64)
    values = np.ascontiguousarray(values, dtype)
    for start in range(0, values.shape[0], _BLOCK):
        file.write(_kernels.format_rows(values[start:start + _BLOCK], parts, precision))


# the fields of a Material an MTL holds (some of them not at every value: _unheld)
_KEPT = {"base_color", "texture", "normal_map", "normal_scale", "wrap", "metallic", "roughness",
         "metallic_roughness", "emissive", "emissive_color", "emissive_strength", "alpha_mode",
         "specular", "shininess", "transforms"}


def _unheld(material):
    """The fields of ``material`` whose values an MTL has no statement for."""
    return (["wrap"] * (material.wrap == "mirror")
            + ["alpha_mode"] * (material.alpha_mode == "mask" or material.alpha_mode == "blend"
                                and material.base_color[3] == 1 and not _has_alpha(material))
            + ["transforms"] * any(t.get("rotation", 0.0) for t in material.transforms.values()))


def _three_dimensional(image):
    """An (H, W) or (H, W, C) image as (H, W, C)."""
    image = np.asarray(image)
    return image if image.ndim == 3 else image[:, :, None]


def _has_alpha(material):
    return material.texture is not None and np.ndim(material.texture) == 3 \
        and np.shape(material.texture)[2] in (2, 4)


class _ImageFiles:
    """The image files beside an OBJ: each distinct image once, as the PNG or JPEG bytes it
    was read from while unchanged, else as PNG."""

    def __init__(self, path):
        self.path, self.names, self.written = path, {}, []

    def name(self, image, stem, what):
        """The file name of ``image`` (written as ``<obj stem>_<stem>.png`` the first time);
        of an image on UDIM tiles, the name with ``<UDIM>`` for the tile number of its
        files ``<obj stem>_<stem>.1001.png`` and so on, one per tile, always PNG."""
        if isinstance(image, UdimTiles):
            key = ("tiles", id(image))
            if key not in self.names:
                for number, tile in image.items():
                    file = self.path.with_name(f"{self.path.stem}_{stem}.{number}.png")
                    with replacing(file) as out:
                        out.write(encode_png(tile, name=f"{what} tile {number}"))
                    self.written.append(file)
                self.names[key] = f"{self.path.stem}_{stem}.{UDIM_TOKEN}.png"
            return self.names[key]
        key = image_key(image)
        if key not in self.names:
            data = encoding_of(key)
            if data is None:
                data = encode_png(image, name=what)
            suffix = ".jpg" if image_kind(data) == "jpeg" else ".png"
            file = self.path.with_name(f"{self.path.stem}_{stem}{suffix}")
            with replacing(file) as out:
                out.write(data)
            self.names[key] = file.name
            self.written.append(file)
        return self.names[key]


def _mtl_lines(material, name, files):
    """The statements of one material in an MTL, its images written through ``files``."""
    r, g, b, alpha = material.base_color
    lines = [f"newmtl {name}", f"Kd {r:.9g} {g:.9g} {b:.9g}", "Ks 0 0 0"]
    if alpha < 1:
        lines.append(f"d {alpha:.9g}")
    if material.metallic or material.roughness != 1 or material.metallic_roughness is not None:
        lines += [f"Pr {material.roughness:.9g}", f"Pm {material.metallic:.9g}"]
    emitted = np.asarray(material.emissive_color) * material.emissive_strength
    if emitted.any():
        lines.append("Ke " + " ".join(f"{c:.9g}" for c in emitted))

    def image(pixels, stem):
        return files.name(pixels, f"{name}_{stem}", f"material {material.name!r} {stem}")

    if material.texture is not None:
        options = ("-clamp on " if material.wrap == "clamp" else "") + _map_options(material,
                                                                                   "texture")
        lines.append(f"map_Kd {options}{image(material.texture, 'color')}")
        if material.alpha_mode == "blend" and _has_alpha(material):
            lines.append(f"map_d -imfchan m {options}{image(material.texture, 'color')}")
    if material.normal_map is not None:
        file = _map_options(material, "normal_map") + image(material.normal_map, "normal")
        lines += [f"norm {file}", f"map_Bump -bm {material.normal_scale:.9g} {file}"]
    if material.metallic_roughness is not None:  # one grey image each, as tools read them
        packed = tilewise(material.metallic_roughness, _three_dimensional)
        options = _map_options(material, "metallic_roughness")
        for key, column, stem in (("map_Pr", 1, "roughness"), ("map_Pm", 2, "metallic")):
            file = image(tilewise(packed, lambda p, c=column: p[:, :, min(c, p.shape[2] - 1)]),
                         stem)
            lines.append(f"{key} {options}{file}")
    for key, field, stem in (("map_Ke", "emissive", "emissive"), ("map_Ks", "specular", "specular"),
                             ("map_Ns", "shininess", "shininess")):
        if getattr(material, field) is not None:
            file = image(getattr(material, field), stem)
            lines.append(f"{key} {_map_options(material, field)}{file}")
    return "".join(line + "\n" for line in lines)


def write(path, geometry, materials):
    """Write OBJ + MTL + images; returns the paths written (the OBJ first).

    One ``v`` per distinct position (so other tools see one connected
    surface), ``vt`` and ``vn`` per point, ``usemtl`` wherever the material
    id changes (faces keep their order). The MTL has ``Kd``, ``d``, the PBR
    extension's ``Pr``, ``Pm``, ``Ke`` (the emissive colour times its
    strength), ``map_Kd`` (and ``map_d -imfchan m`` on it when its alpha is
    blended), ``norm`` + ``map_Bump -bm`` for the normal map, ``map_Pr`` and
    ``map_Pm`` (grey images of the metallic-roughness image's green and blue),
    ``map_Ke``, ``map_Ks`` and ``map_Ns``. Each distinct image is one file: the
    PNG or JPEG it was read from while unchanged, else a PNG. Fields MTL has no
    statement for (occlusion, alpha mask, single-sidedness, texture transforms,
    nearest sampling, mirrored wrap) are left out with a
    :class:`~pvtexmap.texturedtypes.MaterialWarning` naming them.
    """
    dropped_fields(path, used_materials(geometry, materials), _KEPT, "OBJ + MTL", _unheld)
    points, triangles = np.asarray(geometry.points), np.asarray(geometry.triangles)
    vertices = merge_points(points)
    own, seen = {}, set()  # one newmtl per distinct material, however often it is listed
    for material in dict.fromkeys(materials):
        name = _file_name(material.name)
        while name in seen:
            name += "_"
        seen.add(name)
        own[material] = name
    names = [own[material] for material in materials]
    mtl_path = path.with_suffix(".mtl")
    files = _ImageFiles(path)
    lines = [_mtl_lines(material, name, files) for material, name in own.items()]
    written = [path, mtl_path, *files.written]
    with replacing(mtl_path) as f:
        f.write(("# written by pvtexmap\n" + "\n".join(lines)).encode())

    has_uv, has_normals = geometry.uv is not None, geometry.normals is not None
    after = ["/"] * has_uv + (["/" if has_uv else "//"] if has_normals else [])  # v[/vt][/vn]
    copies = has_uv + has_normals  # the vt and vn ids are the point ids

    def corners(first, last):
        """The 1-based v[/vt][/vn] ids of triangles first..last-1, (rows, 3 * (1 + copies))."""
        rows = triangles[first:last]
        return np.stack([vertices.group[rows] + 1] + [rows + 1] * copies,
                        axis=2).reshape(rows.shape[0], -1)

    face = ["f ", *after, " ", *after, " ", *after, "\n"]
    material_ids = (np.zeros(triangles.shape[0], np.int64) if geometry.material_ids is None
                    else np.asarray(geometry.material_ids))
    starts = np.flatnonzero(np.diff(material_ids, prepend=-1))
    ends = np.append(starts[1:], material_ids.size)
    with replacing(path) as f:
        f.write(f"# written by pvtexmap\nmtllib {mtl_path.name}\n".encode())
        _write_rows(f, ["v ", " ", " ", "\n"], points[vertices.first],
                    17 if points.dtype == np.float64 else 9)
        if has_uv:
            _write_rows(f, ["vt ", " ", "\n"], geometry.uv)
        if has_normals:
            _write_rows(f, ["vn ", " ", " ", "\n"], geometry.normals)
        for start, end in zip(starts, ends):
            f.write(f"usemtl {names[material_ids[start]]}\n".encode())
            for first in range(start, end, _BLOCK):  # a block at a time: the ids of 50M
                _write_rows(f, face, corners(first, min(first + _BLOCK, end)))  # faces: 3.6 GB
    return written
