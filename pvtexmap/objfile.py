"""Wavefront OBJ + MTL: a reader that keeps the file's vertices, and a writer.

No maintained OBJ reader keeps what a textured mesh needs: VTK's
``vtkOBJReader`` gives every face corner its own point (the file's vertices
are lost, so smooth normals come out faceted), and trimesh's loader merges
or splits without saying which file vertex a point was. This one reads the
file in one compiled pass (``scan_obj`` in ``src/objfile.cpp``) and welds and
splits with numpy: a file vertex is split only where its corners carry
different texture coordinates or normals, and ``vtkOriginalPointIds`` names
the file vertex of every point. Used through :mod:`pvtexmap.textured`.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np

from . import _kernels
from .imagedata import read_image, write_image
from .names import NORMALS, ORIGINAL_IDS, TCOORDS
from .seams import merge_points
from .textured import Material, Parsed

_BLOCK = 1 << 20  # rows of numbers formatted at a time
# map options and how many values each takes (-o, -s, -t: up to 3)
_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                "-imfchan": 1, "-mm": 2, "-o": 3, "-s": 3, "-t": 3, "-texres": 1, "-type": 1}


_BAD = {1: "v", 2: "vt", 3: "vn"}  # scan_obj's kinds of a bad line (4: a face corner)


def _scan(text, path):
    """scan_obj's results (see src/objfile.cpp): the v, vt, vn rows, the (C, 3) int64
    corners (0-based, -1: not given), the corner count of every f line, the ``mtllib``
    names and ``(faces before, name)`` of every ``usemtl``."""
    v, vt, vn, corners, counts, statements, (kind, start, end) = _kernels.scan_obj(text)
    if kind:
        bad = text[start:end].strip().decode(errors="replace")
        if kind in _BAD:
            raise ValueError(f"cannot read {str(path)!r}: the {_BAD[kind]} line {bad!r} is not "
                             "numbers")
        raise ValueError(f"cannot read {str(path)!r}: the face corner {bad!r} is not "
                         "v[/vt][/vn] indices")
    libraries, uses = [], []
    for kind, faces, start, end in statements.reshape(-1, 4).tolist():
        words = text[start:end].replace(b"\\\r\n", b" ").replace(b"\\\n", b" ")  # continued
        words = words.decode(errors="replace")
        if kind == 2:  # mtllib
            libraries += words.split()
        elif words:  # usemtl ("usemtl" alone names nothing)
            uses.append((faces, words))
    return (v.reshape(-1, 3), vt.reshape(-1, 2), vn.reshape(-1, 3), corners.reshape(-1, 3) - 1,
            counts, libraries, uses)


def _value_ids(indices, values):
    """Index per corner of its distinct value (-1 stays -1): equal values written twice
    in the file count as one."""
    if values.shape[0] == 0:
        return indices
    group = merge_points(values).group
    return np.where(indices >= 0, group[np.clip(indices, 0, None)], -1)


def _check_range(indices, count, what, path):
    if indices.size and (indices.max() >= count or indices.min() < -1):
        bad = int(indices.max() + 1 if indices.max() >= count else indices.min() + 1)
        raise ValueError(f"cannot read {str(path)!r}: a face refers to {what} {bad}, but the "
                         f"file has {count} {what} lines")


def read(path):
    """Parse an OBJ file and its MTL (see the module docstring); a :class:`Parsed`."""
    path = Path(path)
    positions, texcoords, normals, corners, counts, libraries, uses = _scan(path.read_bytes(),
                                                                            path)
    by_name = {}  # in the order the libraries define them
    for name in libraries:
        for material in _read_mtl(path.parent / name.replace("\\", "/")):
            by_name.setdefault(material.name, material)
    starts = [0] + [start for start, _ in uses] + [counts.size]
    chunks = [(name, end - start) for name, start, end in
              zip([None] + [name for _, name in uses], starts[:-1], starts[1:]) if end > start]
    if not chunks:
        raise ValueError(f"cannot read {str(path)!r}: it has no faces (f lines)")
    for name, _ in chunks:
        if name not in by_name:  # used, not defined: a material without colour or images
            by_name[name] = Material(name or "default")
    chunk_names = [name for name, _ in chunks]
    used = [name for name in by_name if name in chunk_names]  # in the libraries' order
    materials = [by_name[name] for name in used]
    material_ids = np.repeat(np.array([used.index(n) for n in chunk_names], np.int32),
                             [size for _, size in chunks])
    keep = counts >= 3  # a face needs three corners
    if not keep.all():
        corners = corners[np.repeat(keep, counts)]
        counts, material_ids = counts[keep], material_ids[keep]
    for column, count, what in ((0, len(positions), "vertex"), (1, len(texcoords), "texture "
                                "coordinate"), (2, len(normals), "normal")):
        _check_range(corners[:, column], count, what, path)
    if (corners[:, 0] < 0).any():
        raise ValueError(f"cannot read {str(path)!r}: a face corner has no vertex index")

    # one point per distinct (vertex, texture coordinate, normal); the first keeps the
    # vertex's id, the others are appended in the order they first appear
    keys = np.stack([corners[:, 0], _value_ids(corners[:, 1], texcoords),
                     _value_ids(corners[:, 2], normals)], axis=1)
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
    for column, values, name, role in ((2, normals, NORMALS, "normals"),
                                       (1, texcoords, TCOORDS, "tcoords")):
        given = corners[merged.first, column]
        if (given < 0).all() or (role == "normals" and (given < 0).any()):
            continue  # normals only when every corner has one
        out = np.zeros((n_points, values.shape[1]), np.float32)
        out[point_of_group] = np.where(given[:, None] >= 0, values[np.clip(given, 0, None)], 0)
        point_arrays.append((name, out, role))
    offsets = np.zeros(counts.size + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    connectivity = point_of_group[merged.group]
    ids = material_ids if len(materials) > 1 else None
    return Parsed(points, offsets, connectivity, point_arrays, ids, materials)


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


def _read_mtl(path):
    """The materials of an MTL file (a missing file or image is warned about, not fatal)."""
    if not path.is_file():
        warnings.warn(f"the material library {str(path)!r} does not exist; materials "
                      "without colours or images", stacklevel=4)
        return []
    materials, seen_d = [], set()  # d wins over Tr
    for raw in path.read_text(errors="replace").splitlines():
        tokens = raw.split("#", 1)[0].split()
        if not tokens:
            continue
        key, args = tokens[0], tokens[1:]
        if key == "newmtl":
            materials.append(Material(" ".join(args) or f"material_{len(materials)}"))
            continue
        if not materials:
            continue
        material = materials[-1]
        try:
            if key == "Kd" and len(args) >= 3:
                material.base_color = tuple(map(float, args[:3])) + material.base_color[3:]
            elif key == "d" and args and args[0] != "-halo":
                material.base_color = material.base_color[:3] + (min(max(float(args[0]), 0.0),
                                                                     1.0),)
                seen_d.add(id(material))
            elif key == "Tr" and args and id(material) not in seen_d:
                # transparency, 1 - d; but VTK's OBJ exporter (and others) write the
                # opacity here, so "Tr 1" (an invisible material) is read as opaque
                transparency = min(max(float(args[0]), 0.0), 1.0)
                alpha = 1.0 if transparency == 1.0 else 1.0 - transparency
                material.base_color = material.base_color[:3] + (alpha,)
        except ValueError:
            warnings.warn(f"{str(path)!r}: cannot read {raw.strip()!r}", stacklevel=4)
        if key in ("map_Kd", "norm", "map_Bump", "map_bump", "bump"):
            name, options = _map_file(args)
            if key != "map_Kd" and options.get("-bm"):
                material.normal_scale = float(options["-bm"][0])
            if key not in ("map_Kd", "norm") and material.normal_map is not None:
                continue  # the image of norm wins over map_Bump's
            image = _read_map(path.parent / name.replace("\\", "/"), path)
            if image is None:
                continue
            if key == "map_Kd":
                material.texture = image
                if options.get("-clamp") == ["on"]:
                    material.wrap = "clamp"
            else:
                material.normal_map = image
    for material in materials:
        material.__post_init__()  # the checks, on the values read
    return materials


def _read_map(image_path, mtl_path):
    try:
        return np.asarray(read_image(image_path, name="texture"))
    except (ValueError, TypeError) as error:
        warnings.warn(f"{str(mtl_path)!r}: {error}; the material goes without it",
                      stacklevel=5)
        return None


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


def write(path, geometry, materials):
    """Write OBJ + MTL + PNG images; returns the paths written (the OBJ first).

    One ``v`` per distinct position (so other tools see one connected
    surface), ``vt`` and ``vn`` per point, ``usemtl`` wherever the material
    id changes (faces keep their order), ``map_Kd`` for the base colour and
    ``norm`` + ``map_Bump -bm`` for the normal map.
    """
    points, triangles = np.asarray(geometry.points), np.asarray(geometry.triangles)
    vertices = merge_points(points)
    names, seen = [], set()
    for material in materials:
        name = _file_name(material.name)
        while name in seen:
            name += "_"
        seen.add(name)
        names.append(name)
    mtl_path = path.with_suffix(".mtl")
    written = [path, mtl_path]
    lines = [f"newmtl {name}\n" for name in names]
    images = {}
    for i, (material, name) in enumerate(zip(materials, names)):
        r, g, b, alpha = material.base_color
        lines[i] += f"Kd {r:.9g} {g:.9g} {b:.9g}\nKs 0 0 0\n"
        if alpha < 1:
            lines[i] += f"d {alpha:.9g}\n"
        for image, role in ((material.texture, "color"), (material.normal_map, "normal")):
            if image is None:
                continue
            if id(image) not in images:
                image_path = path.with_name(f"{path.stem}_{name}_{role}.png")
                write_image(image, image_path, name=f"material {material.name!r} {role}")
                images[id(image)] = image_path.name
                written.append(image_path)
            file_name = images[id(image)]
            if role == "color":
                clamp = "-clamp on " if material.wrap == "clamp" else ""
                lines[i] += f"map_Kd {clamp}{file_name}\n"
            else:
                lines[i] += (f"norm {file_name}\n"
                             f"map_Bump -bm {material.normal_scale:.9g} {file_name}\n")
    mtl_path.write_text("# written by pvtexmap\n" + "\n".join(lines))

    has_uv, has_normals = geometry.uv is not None, geometry.normals is not None
    after = ["/"] * has_uv + (["/" if has_uv else "//"] if has_normals else [])  # v[/vt][/vn]
    ids = [vertices.group[triangles] + 1]
    ids += [triangles + 1] * (has_uv + has_normals)
    corners = np.stack(ids, axis=2).reshape(triangles.shape[0], -1)
    face = ["f ", *after, " ", *after, " ", *after, "\n"]
    material_ids = (np.zeros(triangles.shape[0], np.int64) if geometry.material_ids is None
                    else np.asarray(geometry.material_ids))
    starts = np.flatnonzero(np.diff(material_ids, prepend=-1))
    ends = np.append(starts[1:], material_ids.size)
    with open(path, "wb") as f:
        f.write(f"# written by pvtexmap\nmtllib {mtl_path.name}\n".encode())
        _write_rows(f, ["v ", " ", " ", "\n"], points[vertices.first],
                    17 if points.dtype == np.float64 else 9)
        if has_uv:
            _write_rows(f, ["vt ", " ", "\n"], geometry.uv)
        if has_normals:
            _write_rows(f, ["vn ", " ", " ", "\n"], geometry.normals)
        for start, end in zip(starts, ends):
            f.write(f"usemtl {names[material_ids[start]]}\n".encode())
            _write_rows(f, face, corners[start:end])
    return written
