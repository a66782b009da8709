"""glTF 2.0 (``.gltf`` + ``.bin`` + images, or one ``.glb``) in and out, with pygltflib.

pygltflib reads and writes the JSON and the GLB container; the accessors
(the vertex and index arrays) are decoded and encoded here with numpy, and
images go through :mod:`pvtexmap.imagedata`. Conventions (DESIGN.md): glTF's
v points down the image, so ``v = 1 - v_gltf`` both ways; ``TANGENT`` is
``(x, y, z, w)``, xyz to ``"Tangents"``, w to ``"Tangent Handedness"``; node
transforms are applied on read. Used through :mod:`pvtexmap.textured`.
"""

from __future__ import annotations

import base64
import struct
import urllib.parse
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from .imagedata import decode_image, encode_png
from .names import HANDEDNESS, NORMALS, TANGENTS, TCOORDS
from .textured import Material, Parsed

_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16,
               5125: np.uint32, 5126: np.float32}
_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_NEAREST, _LINEAR, _LINEAR_MIPMAP_LINEAR = 9728, 9729, 9987
_WRAP_CODES = {"repeat": 10497, "clamp": 33071, "mirror": 33648}
_TRIANGLES, _STRIP, _FAN = 4, 5, 6
# extensions whose data this reader does not decode: a file that requires one is refused
_KNOWN_EXTENSIONS = {"KHR_materials_emissive_strength", "KHR_materials_unlit",
                     "KHR_mesh_quantization"}


def _load(path):
    import pygltflib

    try:
        return pygltflib.GLTF2().load(str(path))
    except Exception as error:  # pygltflib raises many types on a broken file
        raise ValueError(f"cannot read {str(path)!r}: not a glTF 2.0 file ({error})") from None


class _Buffers:
    """The bytes of each buffer: the GLB's binary chunk, a data URI or a file beside it."""

    def __init__(self, gltf, path):
        self._gltf, self._path, self._cache = gltf, path, {}

    def __getitem__(self, index):
        if index not in self._cache:
            self._cache[index] = self._bytes(self._gltf.buffers[index].uri, f"buffer {index}")
        return self._cache[index]

    def _bytes(self, uri, what):
        if uri is None:
            blob = self._gltf.binary_blob()
            if blob is None:
                raise ValueError(f"cannot read {str(self._path)!r}: {what} has no data")
            return blob
        if uri.startswith("data:"):
            return base64.b64decode(uri.split(",", 1)[1])
        file = self._path.parent / urllib.parse.unquote(uri)
        if not file.is_file():
            raise ValueError(f"cannot read {str(self._path)!r}: its {what} file "
                             f"{str(file)!r} does not exist")
        return file.read_bytes()

    def view(self, index):
        view = self._gltf.bufferViews[index]
        data = self[view.buffer]
        start = view.byteOffset or 0
        return memoryview(data)[start:start + view.byteLength], view.byteStride


def _accessor(gltf, buffers, index):
    """The values of accessor ``index`` as (count, components) (float for normalized ints)."""
    acc = gltf.accessors[index]
    dtype = np.dtype(_COMPONENTS[acc.componentType])
    width = _SIZES[acc.type]
    if acc.bufferView is None:
        values = np.zeros((acc.count, width), dtype)
    else:
        data, stride = buffers.view(acc.bufferView)
        stride = stride or dtype.itemsize * width
        values = np.ndarray((acc.count, width), dtype, buffer=data, offset=acc.byteOffset or 0,
                            strides=(stride, dtype.itemsize)).copy()
    if acc.sparse is not None and acc.sparse.count:
        values = values.copy()
        indices_type = np.dtype(_COMPONENTS[acc.sparse.indices.componentType])
        data, _ = buffers.view(acc.sparse.indices.bufferView)
        rows = np.frombuffer(data, indices_type, acc.sparse.count,
                             acc.sparse.indices.byteOffset or 0)
        data, _ = buffers.view(acc.sparse.values.bufferView)
        values[rows] = np.frombuffer(data, dtype, acc.sparse.count * width,
                                     acc.sparse.values.byteOffset or 0).reshape(-1, width)
    if acc.normalized and dtype.kind in "iu":
        scale = float(np.iinfo(dtype).max)
        values = np.maximum(values / scale, -1.0).astype(np.float32)
    return values


def _node_matrix(node):
    """The 4 x 4 local transform of a node (its matrix, or T * R * S)."""
    if node.matrix is not None:
        return np.array(node.matrix, float).reshape(4, 4).T  # stored column by column
    matrix = np.eye(4)
    x, y, z, w = node.rotation if node.rotation is not None else (0.0, 0.0, 0.0, 1.0)
    rotation = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    scale = node.scale if node.scale is not None else (1.0, 1.0, 1.0)
    matrix[:3, :3] = rotation * np.asarray(scale, float)
    matrix[:3, 3] = node.translation if node.translation is not None else (0.0, 0.0, 0.0)
    return matrix


def _mesh_instances(gltf):
    """(mesh index, world matrix) of every node with a mesh in the default scene."""
    if gltf.scenes:
        roots = gltf.scenes[gltf.scene or 0].nodes or []
    else:  # no scene: every node that is nobody's child
        children = {c for node in gltf.nodes for c in (node.children or [])}
        roots = [i for i in range(len(gltf.nodes)) if i not in children]
    stack = [(i, np.eye(4)) for i in reversed(roots)]
    while stack:
        index, parent = stack.pop()
        node = gltf.nodes[index]
        matrix = parent @ _node_matrix(node)
        if node.mesh is not None:
            yield node.mesh, matrix
        stack.extend((c, matrix) for c in reversed(node.children or []))


def _triangles(mode, indices, count):
    """Triangle corners (M, 3) of a primitive's indices (or 0..count-1 without)."""
    ids = np.arange(count) if indices is None else indices.reshape(-1)
    if mode == _TRIANGLES:
        return ids[:ids.size // 3 * 3].reshape(-1, 3)
    if mode == _STRIP:
        k = np.arange(max(ids.size - 2, 0))
        even = k % 2 == 0
        return np.stack([ids[k], ids[np.where(even, k + 1, k + 2)],
                         ids[np.where(even, k + 2, k + 1)]], axis=1)
    k = np.arange(1, max(ids.size - 1, 1))  # a fan
    return np.stack([np.full(k.size, ids[0]), ids[k], ids[k + 1]], axis=1)


def _unit(vectors):
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


class _Images:
    """Decoded images and materials, each once however many primitives use them."""

    def __init__(self, gltf, buffers, path):
        self._gltf, self._buffers, self._path = gltf, buffers, path
        self._images, self._materials = {}, {}

    def texture(self, info, what):
        """(pixels, sampler) of a textureInfo, or (None, None)."""
        if info is None or info.index is None:
            return None, None
        gltf = self._gltf
        texture = gltf.textures[info.index]
        if (info.texCoord or 0) != 0:
            warnings.warn(f"{str(self._path)!r}: the {what} uses TEXCOORD_{info.texCoord}; "
                          "read as if it used TEXCOORD_0", stacklevel=5)
        if "KHR_texture_transform" in (info.extensions or {}):
            warnings.warn(f"{str(self._path)!r}: the {what}'s KHR_texture_transform is not "
                          "applied to the texture coordinates", stacklevel=5)
        if texture.source is None:
            return None, None
        if texture.source not in self._images:
            image = gltf.images[texture.source]
            if image.bufferView is not None:
                data = bytes(self._buffers.view(image.bufferView)[0])
            else:
                data = self._buffers._bytes(image.uri, f"image {texture.source}")
            self._images[texture.source] = decode_image(
                data, name=f"image {texture.source} of {str(self._path)!r}")
        sampler = gltf.samplers[texture.sampler] if texture.sampler is not None else None
        return self._images[texture.source], sampler

    def material(self, index):
        if index in self._materials:
            return self._materials[index]
        if index is None:
            material = Material("default")
        else:
            gm = self._gltf.materials[index]
            pbr = gm.pbrMetallicRoughness
            texture, sampler = self.texture(pbr.baseColorTexture if pbr else None,
                                            "base colour texture")
            normal_map, normal_sampler = self.texture(gm.normalTexture, "normal texture")
            sampler = sampler or normal_sampler
            wraps = {code: name for name, code in _WRAP_CODES.items()}
            material = Material(
                gm.name or f"material_{index}",
                base_color=tuple(pbr.baseColorFactor) if pbr and pbr.baseColorFactor
                else (1.0, 1.0, 1.0, 1.0),
                texture=texture, normal_map=normal_map,
                normal_scale=float(gm.normalTexture.scale)
                if gm.normalTexture is not None and gm.normalTexture.scale is not None else 1.0,
                method="nearest" if sampler is not None and sampler.magFilter == _NEAREST
                else "bilinear",
                wrap=wraps.get(sampler.wrapS, "repeat") if sampler is not None else "repeat",
            )
        self._materials[index] = material
        return material


def _vertices(gltf, buffers, attributes, matrix):
    """The vertex arrays of a primitive's attributes in world space (a dict)."""
    moved = not np.array_equal(matrix, np.eye(4))
    linear = matrix[:3, :3]
    flip = np.linalg.det(linear) < 0
    positions = _accessor(gltf, buffers, attributes.POSITION).astype(np.float32, copy=False)
    block = {"points": (positions @ linear.T + matrix[:3, 3]).astype(np.float32)
             if moved else positions}
    if attributes.NORMAL is not None:
        normals = _accessor(gltf, buffers, attributes.NORMAL).astype(np.float32, copy=False)
        block["normals"] = (_unit(normals @ np.linalg.inv(linear)).astype(np.float32)
                            if moved else normals)
    if attributes.TEXCOORD_0 is not None:
        uv = _accessor(gltf, buffers, attributes.TEXCOORD_0).astype(np.float32, copy=False)
        uv[:, 1] = 1 - uv[:, 1]
        block["uv"] = uv
    if attributes.TANGENT is not None:
        tangent = _accessor(gltf, buffers, attributes.TANGENT)
        block["tangents"] = (_unit(tangent[:, :3] @ linear.T).astype(np.float32)
                             if moved else tangent[:, :3].astype(np.float32))
        # a mirroring transform flips cross(N, T) against the transformed bitangent
        w = np.where(tangent[:, 3] < 0, -1.0, 1.0) * (-1.0 if flip else 1.0)
        block["handedness"] = w.astype(np.float32)
    return block


def read(path):
    """Read every triangle primitive of the default scene into one :class:`Parsed`.

    Primitives of one node that share their vertex attributes (as pvtexmap
    writes them, one per material) share their points.
    """
    path = Path(path)
    gltf = _load(path)
    unknown = set(gltf.extensionsRequired or []) - _KNOWN_EXTENSIONS
    if unknown:
        raise ValueError(f"cannot read {str(path)!r}: it requires {', '.join(sorted(unknown))}, "
                         "which pvtexmap does not decode; convert the file first (for "
                         "example with gltf-transform)")
    buffers = _Buffers(gltf, path)
    images = _Images(gltf, buffers, path)
    blocks, primitives, skipped = {}, [], set()
    for instance, (mesh_index, matrix) in enumerate(_mesh_instances(gltf)):
        flip = np.linalg.det(matrix[:3, :3]) < 0
        for primitive in gltf.meshes[mesh_index].primitives:
            mode = _TRIANGLES if primitive.mode is None else primitive.mode
            attributes = primitive.attributes
            if mode not in (_TRIANGLES, _STRIP, _FAN) or attributes.POSITION is None:
                skipped.add(mode)
                continue
            key = (instance, attributes.POSITION, attributes.NORMAL, attributes.TEXCOORD_0,
                   attributes.TANGENT)
            if key not in blocks:
                blocks[key] = _vertices(gltf, buffers, attributes, matrix)
            indices = (None if primitive.indices is None
                       else _accessor(gltf, buffers, primitive.indices))
            triangles = _triangles(mode, indices, blocks[key]["points"].shape[0])
            if flip:  # a mirroring transform turns the faces inside out: wind them back
                triangles = triangles[:, [0, 2, 1]]
            primitives.append((key, triangles, images.material(primitive.material)))
    if skipped:
        warnings.warn(f"{str(path)!r}: primitives of mode {sorted(skipped)} (points or lines) "
                      "were skipped", stacklevel=3)
    if not primitives:
        raise ValueError(f"cannot read {str(path)!r}: it has no triangle primitives")
    return _assemble(blocks, primitives)


def _assemble(blocks, primitives):
    """One Parsed of the vertex blocks and the primitives, a material id per primitive."""
    keys = list(blocks)
    parts = [blocks[key] for key in keys]
    sizes = [p["points"].shape[0] for p in parts]
    starts = dict(zip(keys, np.cumsum([0] + sizes[:-1]).tolist()))
    points = parts[0]["points"] if len(parts) == 1 else np.concatenate([p["points"] for p in parts])
    triangles = (primitives[0][1] if len(primitives) == 1 else
                 np.concatenate([tri.astype(np.int64) + starts[key]
                                 for key, tri, _ in primitives]))
    point_arrays = []

    def joined(key, width, fill):
        if all(key not in p for p in parts):
            return None
        if len(parts) == 1:
            return parts[0][key].reshape(-1, width)
        return np.concatenate([p[key] if key in p else np.full((n, width), fill, np.float32)
                               for p, n in zip(parts, sizes)]).reshape(-1, width)

    # normals and tangents only where every primitive has them; missing uv are 0
    normals = joined("normals", 3, 0.0) if all("normals" in p for p in parts) else None
    uv = joined("uv", 2, 0.0)
    if normals is not None:
        point_arrays.append((NORMALS, normals, "normals"))
    if uv is not None:
        point_arrays.append((TCOORDS, uv, "tcoords"))
    if normals is not None and all("tangents" in p for p in parts):
        point_arrays += [(TANGENTS, joined("tangents", 3, 0.0), "tangents"),
                         (HANDEDNESS, joined("handedness", 1, 1.0).ravel(), None)]
    offsets = np.arange(0, 3 * triangles.shape[0] + 1, 3)
    ids = None
    if len(primitives) > 1:
        ids = np.repeat(np.arange(len(primitives), dtype=np.int32),
                        [tri.shape[0] for _, tri, _ in primitives])
    materials = [material for _, _, material in primitives]
    return Parsed(points, offsets, triangles.reshape(-1), point_arrays, ids, materials)


# ----------------------------------------------------------------------------
# writing
# ----------------------------------------------------------------------------


class _Blob:
    """The binary buffer being written, each part 4-byte aligned, and its bufferViews."""

    def __init__(self):
        self.parts, self.size, self.views = [], 0, []

    def add(self, data, target=None):
        import pygltflib

        data = memoryview(data).cast("B")
        self.views.append(pygltflib.BufferView(buffer=0, byteOffset=self.size,
                                               byteLength=data.nbytes, target=target))
        self.parts.append(data)
        self.size += data.nbytes
        pad = -self.size % 4
        if pad:
            self.parts.append(b"\0" * pad)
            self.size += pad
        return len(self.views) - 1

    def write_to(self, file):
        for part in self.parts:
            file.write(part)


def _add_accessor(blob, accessors, values, kind, *, target, bounds=False):
    import pygltflib

    values = np.ascontiguousarray(values)
    component = {np.dtype(np.float32): 5126, np.dtype(np.uint16): 5123,
                 np.dtype(np.uint32): 5125}[values.dtype]
    accessor = pygltflib.Accessor(bufferView=blob.add(values, target), componentType=component,
                                  count=values.shape[0], type=kind)
    if bounds:
        accessor.min = values.min(axis=0).tolist()
        accessor.max = values.max(axis=0).tolist()
    accessors.append(accessor)
    return len(accessors) - 1


def _unit_or(vectors, fallback):
    """``vectors`` as unit float32 rows (glTF needs unit normals and tangents): rows that
    are unit to float32 precision are kept bit for bit, zero rows become ``fallback``."""
    out = np.array(vectors, np.float32)
    off = np.flatnonzero(np.abs(np.einsum("ij,ij->i", out, out) - 1) > 2e-6)
    length = np.linalg.norm(out[off].astype(np.float64), axis=1)
    out[off] = out[off] / np.where(length > 0, length, 1)[:, None]
    out[off[length == 0]] = fallback
    return out


class _Textures:
    """The images, samplers and textures being written: each image encoded once, all of
    them side by side in threads (zlib lets them run), stored by :meth:`finish`."""

    def __init__(self, gltf, blob, path):
        self.gltf, self.blob, self.path = gltf, blob, path
        self.binary = path.suffix.lower() == ".glb"
        self.images, self.textures, self.files, self._encoding = {}, {}, [], []
        self._pool = ThreadPoolExecutor(max_workers=4)

    def add(self, image, material, role):
        """The texture index of ``image`` sampled as ``material`` says."""
        import pygltflib

        gltf = self.gltf
        if id(image) not in self.images:
            self._encoding.append(self._pool.submit(
                encode_png, image, name=f"material {material.name!r} {role}"))
            gltf.images.append(pygltflib.Image(name=f"{material.name} {role}"))
            self.images[id(image)] = len(gltf.images) - 1
        key = (id(image), material.method, material.wrap)
        if key not in self.textures:
            nearest = material.method == "nearest"
            gltf.samplers.append(pygltflib.Sampler(
                magFilter=_NEAREST if nearest else _LINEAR,
                minFilter=_NEAREST if nearest else _LINEAR_MIPMAP_LINEAR,
                wrapS=_WRAP_CODES[material.wrap], wrapT=_WRAP_CODES[material.wrap]))
            gltf.textures.append(pygltflib.Texture(source=self.images[id(image)],
                                                   sampler=len(gltf.samplers) - 1))
            self.textures[key] = len(gltf.textures) - 1
        return self.textures[key]

    def finish(self):
        """Store the encoded images: in the binary buffer of a GLB, as PNG files beside a
        .gltf."""
        try:
            for image, encoding in zip(self.gltf.images, self._encoding):
                data = encoding.result()
                if self.binary:
                    image.bufferView, image.mimeType = self.blob.add(data), "image/png"
                else:
                    index = len(self.files)
                    file = self.path.with_name(f"{self.path.stem}_{index}.png")
                    file.write_bytes(data)
                    self.files.append(file)
                    image.uri = urllib.parse.quote(file.name)
        finally:
            self._pool.shutdown(cancel_futures=True)


def write(path, geometry, materials):
    """Write a ``.glb`` (everything in one file) or ``.gltf`` (+ ``.bin`` + PNGs).

    The vertex attributes are shared by one primitive per material id
    (POSITION with its bounds, unit NORMAL, TANGENT with w = +-1, TEXCOORD_0
    with v flipped); every material is PBR with metallic 0 and roughness 1
    (what VTK's default lighting looks like), double sided, its images
    embedded as PNG (8- or 16-bit as given). Returns the paths written.
    """
    import pygltflib

    from . import __version__

    blob, accessors = _Blob(), []
    points = np.asarray(geometry.points, np.float32)
    attributes = pygltflib.Attributes(POSITION=_add_accessor(
        blob, accessors, points, "VEC3", target=_ARRAY_BUFFER, bounds=True))
    if geometry.normals is not None:
        attributes.NORMAL = _add_accessor(blob, accessors, _unit_or(geometry.normals, (0, 0, 1)),
                                          "VEC3", target=_ARRAY_BUFFER)
    if geometry.tangents is not None:
        tangents = np.empty((points.shape[0], 4), np.float32)
        tangents[:, :3] = _unit_or(geometry.tangents[:, :3], (1, 0, 0))
        tangents[:, 3] = np.where(geometry.tangents[:, 3] < 0, -1.0, 1.0)
        attributes.TANGENT = _add_accessor(blob, accessors, tangents, "VEC4",
                                           target=_ARRAY_BUFFER)
    if geometry.uv is not None:
        uv = np.array(geometry.uv, np.float32)
        uv[:, 1] = 1 - uv[:, 1]
        attributes.TEXCOORD_0 = _add_accessor(blob, accessors, uv, "VEC2", target=_ARRAY_BUFFER)
    triangles = np.asarray(geometry.triangles)
    index_type = np.uint16 if points.shape[0] < 65535 else np.uint32  # 65535 restarts strips
    material_ids = (np.zeros(triangles.shape[0], np.int64) if geometry.material_ids is None
                    else np.asarray(geometry.material_ids))
    gltf = pygltflib.GLTF2(asset=pygltflib.Asset(version="2.0",
                                                 generator=f"pvtexmap {__version__}"),
                           scene=0, scenes=[pygltflib.Scene(nodes=[0])],
                           nodes=[pygltflib.Node(mesh=0, name=path.stem)])
    textures, primitives, material_index = _Textures(gltf, blob, path), [], {}
    for mid in np.flatnonzero(np.bincount(material_ids)):
        material = materials[mid]
        if id(material) not in material_index:
            pbr = pygltflib.PbrMetallicRoughness(baseColorFactor=list(material.base_color),
                                                 metallicFactor=0.0, roughnessFactor=1.0)
            entry = pygltflib.Material(name=material.name, pbrMetallicRoughness=pbr,
                                       doubleSided=True, emissiveFactor=None)
            if material.texture is not None:
                pbr.baseColorTexture = pygltflib.TextureInfo(
                    index=textures.add(material.texture, material, "color"))
            if material.normal_map is not None:
                entry.normalTexture = pygltflib.NormalMaterialTexture(
                    index=textures.add(material.normal_map, material, "normal"),
                    scale=float(material.normal_scale))
            gltf.materials.append(entry)
            material_index[id(material)] = len(gltf.materials) - 1
        rows = triangles[material_ids == mid] if material_ids.size else triangles
        indices = _add_accessor(blob, accessors, rows.reshape(-1, 1).astype(index_type),
                                "SCALAR", target=_ELEMENT_ARRAY_BUFFER)
        primitives.append(pygltflib.Primitive(attributes=attributes, indices=indices,
                                              material=material_index[id(material)],
                                              mode=_TRIANGLES))
    gltf.meshes = [pygltflib.Mesh(primitives=primitives, name=path.stem)]
    textures.finish()
    gltf.accessors, gltf.bufferViews = accessors, blob.views
    written = [path]
    if textures.binary:
        gltf.buffers = [pygltflib.Buffer(byteLength=blob.size)]
        _write_glb(path, gltf, blob)
    else:
        bin_path = path.with_suffix(".bin")
        with open(bin_path, "wb") as file:
            blob.write_to(file)
        gltf.buffers = [pygltflib.Buffer(byteLength=blob.size,
                                         uri=urllib.parse.quote(bin_path.name))]
        gltf.save_json(str(path))
        written += [bin_path] + textures.files
    return written


def _write_glb(path, gltf, blob):
    """The GLB container (header, JSON chunk, BIN chunk) around pygltflib's JSON, the
    binary parts streamed to the file (pygltflib's own GLB writer copies them twice)."""
    text = gltf.gltf_to_json(separators=(",", ":"), indent=None).encode()
    text += b" " * (-len(text) % 4)  # chunks are 4-byte aligned; JSON pads with spaces
    with open(path, "wb") as file:
        file.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + blob.size))
        file.write(struct.pack("<I4s", len(text), b"JSON") + text)
        file.write(struct.pack("<I4s", blob.size, b"BIN\0"))
        blob.write_to(file)
