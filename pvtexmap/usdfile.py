"""USD and USDZ (``.usda``, ``.usdc``, ``.usd``, ``.usdz``) in and out, through Pixar's usd-core.

A mesh is written as one ``UsdGeom.Mesh`` (triangles, no subdivision) with
vertex-interpolated ``normals``, ``primvars:st`` (the points are already
split at seams) and ``primvars:tangents`` (``float4``: xyz and the
handedness w, as glTF's ``TANGENT``); every :class:`Material` is a
``UsdPreviewSurface`` whose images are ``UsdUVTexture`` nodes reading the
``st`` primvar (through a ``UsdTransform2d`` where the material has a texture
transform), and with several materials each is bound to a ``GeomSubset``
(family ``materialBind``) of the triangles whose ``"Material Ids"`` name it. A
``.usdz`` is the binary layer and its images in one package, as Apple's AR
Quick Look reads it; the other suffixes write the images beside the layer.

How the fields map (a ``UsdUVTexture``'s ``scale`` and ``bias`` carry the
factors glTF multiplies its images by):

- base colour: ``diffuseColor`` and ``opacity``, or the texture's ``rgb`` (and
  ``a``) with the factor as its ``scale``;
- metallic-roughness: the image's ``b`` to ``metallic`` and ``g`` to
  ``roughness``, scale ``(1, roughness, metallic, 1)``;
- occlusion: the image's ``r``, scale ``strength`` and bias ``1 - strength``;
- emissive: ``emissiveColor``, the colour times its strength (read back as
  a strength of the largest component when that is above 1);
- normal map: raw colour space, scale ``(2s, 2s, 2, 1)`` and bias
  ``(-s, -s, -1, 0)`` for a normal scale s;
- alpha: ``"mask"`` is ``opacityThreshold``, ``"blend"`` an opacity below 1 or
  the texture's alpha; the wrap mode is the textures' ``wrapS``/``wrapT``;
  double-sidedness is the mesh's ``doubleSided``.

What USD cannot hold (nearest sampling, OBJ's specular and shininess maps,
materials of one mesh that disagree on double-sidedness) is named in a
:class:`~pvtexmap.texturedtypes.MaterialWarning`.

Reading follows the rules for files from strangers: the layers a file
composes (sublayers, references, payloads) and the images it names are
opened only inside the model's folder (or inside the ``.usdz`` package),
every index and count is checked against what it indexes, non-finite numbers
are refused, and a stage without a ``UsdGeom.Mesh`` is a
:class:`~pvtexmap.fileaccess.FileFormatError`. Every mesh drawn is read
(those of instances too; hidden ones and guides not), placed by its world
transform. Used through :mod:`pvtexmap.textured`, which picks a
format by the file's suffix; usd-core is imported only when a USD file is
read or written.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import warnings
import zipfile
from dataclasses import fields as dataclass_fields
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ._checks import AdvisedImportError
from .fileaccess import MAX_IMAGE_BYTES, AdvisedWarning, FileFormatError, fault
from .imagedata import decode_image
from .names import HANDEDNESS, NORMALS, ORIGINAL_IDS, TANGENTS, TCOORDS
from .objfile import MAX_FACE_CORNERS, _file_name, _ImageFiles, _metallic_roughness, \
    corner_points
from .texturedtypes import (UDIM_TILES, UDIM_TOKEN, Material, MaterialWarning, Parsed,
                            UdimTiles, dropped_fields, image_kind, keep_encoding, used_materials)

#: The suffixes read and written here.
SUFFIXES = (".usd", ".usda", ".usdc", ".usdz")
# the fields of a Material a USD holds (some of them not at every value: _unheld)
_KEPT = {f.name for f in dataclass_fields(Material)} - {"method", "specular", "shininess"}
_TEXTURE = "UsdUVTexture"
_SURFACE = "UsdPreviewSurface"
_TRANSFORM = "UsdTransform2d"
_READER = "UsdPrimvarReader_float2"
_PRIMVAR = "st"  # the texture coordinates' primvar, as UsdPreviewSurface's documents name it
# each image field: the surface inputs it drives (input, texture output), its colour space
_SLOTS = {"texture": ((("diffuseColor", "rgb"),), "sRGB"),
          "metallic_roughness": ((("metallic", "b"), ("roughness", "g")), "raw"),
          "occlusion": ((("occlusion", "r"),), "raw"),
          "emissive": ((("emissiveColor", "rgb"),), "sRGB"),
          "normal_map": ((("normal", "rgb"),), "raw")}
_WRAPS = ("repeat", "clamp", "mirror")


def _pxr():
    """The usd-core modules, or an AdvisedImportError naming the extra."""
    try:
        from pxr import Gf, Sdf, Tf, Usd, UsdGeom, UsdShade, UsdUtils, Vt
    except ImportError as error:
        raise AdvisedImportError(f"USD files need usd-core, an optional extra, which cannot "
                                 f"be imported ({error})", advice="usd") from None
    return Gf, Sdf, Tf, Usd, UsdGeom, UsdShade, UsdUtils, Vt


def available():
    """Whether usd-core can be imported."""
    try:
        _pxr()
    except ImportError:
        return False
    return True


# ---------------------------------------------------------------------------------------------
# writing

def _has_alpha(image):
    return image is not None and np.ndim(image) == 3 and np.shape(image)[2] in (2, 4)


def _emission(material):
    """The emitted colour USD holds: the colour times its strength."""
    return tuple(c * material.emissive_strength for c in material.emissive_color)


def _unheld(material):
    """The fields of ``material`` whose values a UsdPreviewSurface has no input for."""
    alpha = material.base_color[3]
    return (["base_color"] * (material.alpha_mode == "opaque" and alpha < 1
                              and material.texture is None)
            + ["wrap"] * (material.wrap != "repeat" and not material.images())
            # read back as the largest component when above 1: other strengths are lost
            + ["emissive_strength"] * (not math.isclose(material.emissive_strength,
                                                        max(1.0, max(_emission(material)))))
            + ["alpha_mode"] * (material.alpha_mode == "mask" and material.alpha_cutoff <= 0
                                or material.alpha_mode == "blend" and alpha == 1
                                and not _has_alpha(material.texture)))


def _usd_transform(transform):
    """(rotation in degrees, scale, translation) of a UsdTransform2d (v up) doing what the
    ``KHR_texture_transform`` ``transform`` (v down) does."""
    rotation = float(transform.get("rotation", 0.0))
    scale = tuple(float(s) for s in transform.get("scale", (1.0, 1.0)))
    offset = tuple(float(t) for t in transform.get("offset", (0.0, 0.0)))
    # v_usd = 1 - v_gltf turns glTF's T R(r) S into R(-r) S plus this translation
    translation = (offset[0] + math.sin(rotation) * scale[1],
                   1 - offset[1] - math.cos(rotation) * scale[1])
    return math.degrees(rotation), scale, translation


def _gltf_transform(rotation, scale, translation):
    """The ``KHR_texture_transform`` parts (those not at their defaults) of a UsdTransform2d."""
    rotation = math.radians(rotation)
    offset = (translation[0] - math.sin(rotation) * scale[1],
              1 - translation[1] - math.cos(rotation) * scale[1])
    out = {}
    if not np.allclose(offset, 0, atol=1e-7):
        out["offset"] = offset
    if rotation:
        out["rotation"] = rotation
    if tuple(scale) != (1.0, 1.0):
        out["scale"] = tuple(scale)
    return out


class _Writer:
    """One stage being written: its materials, each once, and their images through ``files``."""

    def __init__(self, stage, root, files, pxr):
        self.stage, self.root, self.files = stage, root, files
        self.Gf, self.Sdf, self.Tf, _, _, self.UsdShade, _, _ = pxr
        self.names = set()

    def material(self, material):
        Sdf, UsdShade = self.Sdf, self.UsdShade
        name = self.Tf.MakeValidIdentifier(material.name)
        while name in self.names:
            name += "_"
        self.names.add(name)
        path = self.root.AppendChild("Materials").AppendChild(name)
        shading = UsdShade.Material.Define(self.stage, path)
        if name != material.name:
            shading.GetPrim().SetDisplayName(material.name)
        surface = self._shader(path.AppendChild("PreviewSurface"), _SURFACE)
        shading.CreateSurfaceOutput().ConnectToSource(
            surface.CreateOutput("surface", Sdf.ValueTypeNames.Token))
        r, g, b, alpha = material.base_color
        reader = None
        for field in _SLOTS:
            image = getattr(material, field)
            if image is None:
                continue
            if reader is None:
                reader = self._shader(path.AppendChild("TexCoordReader"), _READER)
                reader.CreateInput("varname", Sdf.ValueTypeNames.String).Set(_PRIMVAR)
                reader.CreateOutput("result", Sdf.ValueTypeNames.Float2)
            self._texture(material, field, image, path, surface, reader)
        if material.texture is None:
            surface.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(
                self.Gf.Vec3f(r, g, b))
        if material.alpha_mode != "opaque" and not (material.texture is not None
                                                     and _has_alpha(material.texture)):
            surface.CreateInput("opacity", Sdf.ValueTypeNames.Float).Set(alpha)
        if material.alpha_mode == "mask":
            surface.CreateInput("opacityThreshold", Sdf.ValueTypeNames.Float).Set(
                material.alpha_cutoff)
        if material.emissive is None and any(_emission(material)):
            surface.CreateInput("emissiveColor", Sdf.ValueTypeNames.Color3f).Set(
                self.Gf.Vec3f(*_emission(material)))
        if material.metallic_roughness is None:
            for key in ("metallic", "roughness"):
                surface.CreateInput(key, Sdf.ValueTypeNames.Float).Set(getattr(material, key))
        return shading

    def _shader(self, path, shader_id):
        shader = self.UsdShade.Shader.Define(self.stage, path)
        shader.CreateIdAttr(shader_id)
        return shader

    def _texture(self, material, field, image, path, surface, reader):
        Sdf, Gf = self.Sdf, self.Gf
        stem = {"texture": "color", "normal_map": "normal"}.get(field, field)
        file = self.files.name(image, f"{_file_name(material.name)}_{stem}",
                               f"material {material.name!r} {field.replace('_', ' ')}")
        texture = self._shader(path.AppendChild(f"{stem.title().replace('_', '')}Texture"),
                               _TEXTURE)
        texture.CreateInput("file", Sdf.ValueTypeNames.Asset).Set(f"./{file}")
        source = reader.GetOutput("result")
        transform = material.transforms.get(field)
        if transform:
            rotation, scale, translation = _usd_transform(transform)
            node = self._shader(path.AppendChild(f"{stem.title().replace('_', '')}Transform"),
                                _TRANSFORM)
            node.CreateInput("in", Sdf.ValueTypeNames.Float2).ConnectToSource(source)
            node.CreateInput("rotation", Sdf.ValueTypeNames.Float).Set(rotation)
            node.CreateInput("scale", Sdf.ValueTypeNames.Float2).Set(Gf.Vec2f(*scale))
            node.CreateInput("translation", Sdf.ValueTypeNames.Float2).Set(Gf.Vec2f(*translation))
            source = node.CreateOutput("result", Sdf.ValueTypeNames.Float2)
        texture.CreateInput("st", Sdf.ValueTypeNames.Float2).ConnectToSource(source)
        for key in ("wrapS", "wrapT"):
            texture.CreateInput(key, Sdf.ValueTypeNames.Token).Set(material.wrap)
        texture.CreateInput("sourceColorSpace", Sdf.ValueTypeNames.Token).Set(_SLOTS[field][1])
        scale, bias = {
            "texture": (material.base_color, (0, 0, 0, 0)),
            "metallic_roughness": ((1, material.roughness, material.metallic, 1), (0, 0, 0, 0)),
            "occlusion": ((material.occlusion_strength,) * 3 + (1,),
                          (1 - material.occlusion_strength,) * 3 + (0,)),
            "emissive": ((*_emission(material), 1), (0, 0, 0, 0)),
            "normal_map": ((2 * material.normal_scale, 2 * material.normal_scale, 2, 1),
                           (-material.normal_scale, -material.normal_scale, -1, 0))}[field]
        texture.CreateInput("scale", Sdf.ValueTypeNames.Float4).Set(Gf.Vec4f(*scale))
        if any(bias):
            texture.CreateInput("bias", Sdf.ValueTypeNames.Float4).Set(Gf.Vec4f(*bias))
        outputs = list(_SLOTS[field][0])
        if field == "texture" and material.alpha_mode != "opaque" and _has_alpha(image):
            outputs.append(("opacity", "a"))
        for name, channel in outputs:
            kind = Sdf.ValueTypeNames.Float3 if channel == "rgb" else Sdf.ValueTypeNames.Float
            input_type = {"diffuseColor": Sdf.ValueTypeNames.Color3f,
                          "emissiveColor": Sdf.ValueTypeNames.Color3f,
                          "normal": Sdf.ValueTypeNames.Normal3f}.get(name,
                                                                     Sdf.ValueTypeNames.Float)
            surface.CreateInput(name, input_type).ConnectToSource(
                texture.CreateOutput(channel, kind))


def _mesh(stage, root, geometry, pxr):
    """Define the UsdGeom.Mesh of ``geometry`` under ``root``."""
    _, Sdf, _, _, UsdGeom, _, _, Vt = pxr
    points = np.asarray(geometry.points, np.float32)
    triangles = np.asarray(geometry.triangles, np.int32)
    mesh = UsdGeom.Mesh.Define(stage, root.AppendChild("Mesh"))
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(points)))
    mesh.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(np.stack([points.min(axis=0),
                                                            points.max(axis=0)])))
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(triangles), 3, np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(np.ascontiguousarray(
        triangles.reshape(-1))))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)  # the triangles as they are
    primvars = UsdGeom.PrimvarsAPI(mesh)
    if geometry.normals is not None:
        mesh.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(
            geometry.normals, np.float32)))
        mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    if geometry.uv is not None:
        primvars.CreatePrimvar(_PRIMVAR, Sdf.ValueTypeNames.TexCoord2fArray,
                               UsdGeom.Tokens.vertex).Set(
            Vt.Vec2fArray.FromNumpy(np.ascontiguousarray(geometry.uv, np.float32)))
    if geometry.tangents is not None:
        tangents = np.array(geometry.tangents, np.float32)
        tangents[:, 3] = np.where(tangents[:, 3] < 0, -1.0, 1.0)
        primvars.CreatePrimvar("tangents", Sdf.ValueTypeNames.Float4Array,
                               UsdGeom.Tokens.vertex).Set(Vt.Vec4fArray.FromNumpy(tangents))
    return mesh


def write(path, geometry, materials):
    """Write a ``.usda``, ``.usdc``, ``.usd`` (binary) or ``.usdz`` (packaged with its images).

    One ``UsdGeom.Mesh`` with vertex ``normals``, ``st`` and ``tangents``,
    a ``UsdPreviewSurface`` per distinct :class:`Material` (bound to the
    mesh, or with several to a ``GeomSubset`` each), its images as PNG or
    the JPEG they were read from (beside the layer, or inside the package);
    the stage is Y up, one metre per unit. Fields USD cannot hold are left
    out with a :class:`~pvtexmap.texturedtypes.MaterialWarning` naming them.
    Everything is written under temporary names and renamed when complete.
    Returns the paths written (the USD file first).
    """
    pxr = _pxr()
    _, Sdf, Tf, Usd, UsdGeom, UsdShade, UsdUtils, _ = pxr
    used = used_materials(geometry, materials)
    sides = {m.double_sided for m in used}
    dropped_fields(path, used, _KEPT, "USD",
                   lambda m: _unheld(m) + ["double_sided"] * (len(sides) > 1
                                                              and not m.double_sided))
    path = Path(path)
    package = path.suffix.lower() == ".usdz"
    folder = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent)) if package else None
    try:
        layer_path = folder / f"{path.stem}.usdc" if package else path
        files = _ImageFiles(layer_path)
        stage = Usd.Stage.CreateInMemory()
        UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
        UsdGeom.SetStageMetersPerUnit(stage, 1.0)
        root = Sdf.Path.absoluteRootPath.AppendChild(Tf.MakeValidIdentifier(path.stem))
        stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, root).GetPrim())
        UsdGeom.Scope.Define(stage, root.AppendChild("Materials"))
        mesh = _mesh(stage, root, geometry, pxr)
        mesh.CreateDoubleSidedAttr(True in sides)
        writer, bound = _Writer(stage, root, files, pxr), {}
        for material in used:
            bound[material] = writer.material(material)
        binding = UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim())
        if len(used) == 1:
            binding.Bind(bound[used[0]])
        else:
            ids = np.asarray(geometry.material_ids)
            for material in used:
                faces = np.flatnonzero(np.isin(ids, [i for i, m in enumerate(materials)
                                                     if m is material]))
                subset = binding.CreateMaterialBindSubset(
                    bound[material].GetPrim().GetName(), faces.astype(np.int32).tolist(),
                    UsdGeom.Tokens.face)
                UsdShade.MaterialBindingAPI.Apply(subset.GetPrim()).Bind(bound[material])
            binding.SetMaterialBindSubsetsFamilyType(UsdGeom.Tokens.partition)
        if package:
            stage.GetRootLayer().Export(str(layer_path))
            packed = folder / path.name
            if not UsdUtils.CreateNewARKitUsdzPackage(Sdf.AssetPath(str(layer_path)),
                                                      str(packed)):
                raise ValueError(f"cannot write {str(path)!r}: usd-core could not make the "
                                 "USDZ package")
            os.replace(packed, path)
            return [path]
        descriptor, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix,
                                                 dir=path.parent)
        os.close(descriptor)
        try:
            if not stage.GetRootLayer().Export(temporary):
                raise ValueError(f"cannot write {str(path)!r}: usd-core could not export it")
            os.replace(temporary, path)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
        return [path, *files.written]
    finally:
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)


# ---------------------------------------------------------------------------------------------
# reading

class _Asset(NamedTuple):
    """An asset path as ``Sdf.AssetPath`` has it, for the files of an image on tiles."""

    path: str
    resolvedPath: str  # noqa: N815 (Sdf.AssetPath's spelling)


class _Source:
    """Where a stage's images are read from: the package itself, or files inside the model's
    folder; each decoded once."""

    def __init__(self, path, folder, max_pixels):
        self.path, self.folder, self.max_pixels = path, folder, max_pixels
        self.package = zipfile.ZipFile(path) if path.suffix.lower() == ".usdz" else None
        self.decoded = {}

    def image(self, asset, element):
        """The pixels of the Sdf.AssetPath ``asset``, or None (warned about); of a path
        with ``<UDIM>``, the :class:`UdimTiles` of the files with a tile number there."""
        key = asset.resolvedPath or asset.path
        if key not in self.decoded:
            self.decoded[key] = (self._tiles(asset.path, element) if UDIM_TOKEN in asset.path
                                 else self._decode(asset, element))
        return self.decoded[key]

    def _tiles(self, pattern, element):
        """The :class:`UdimTiles` of the tile files of ``pattern`` in the package (or the
        model's folder), or None (warned about)."""
        tiles = {}
        for number in UDIM_TILES:
            name = pattern.replace(UDIM_TOKEN, str(number))
            if self.package is not None:
                inner = name.removeprefix("./")
                if inner not in self.package.namelist():
                    continue
                asset = _Asset(name, f"{self.path}[{inner}]")
            elif self.folder.resolve(name, warn=False) is not None:
                asset = _Asset(name, "")
            else:
                continue
            pixels = self._decode(asset, element)
            if pixels is not None:
                tiles[number] = pixels
        if not tiles:
            warnings.warn(f"{str(self.path)!r}: {element}: its UDIM texture {pattern!r} has no "
                          "tile files (1001 to 1100); the material goes without it",
                          UserWarning, stacklevel=5)
            return None
        return UdimTiles(tiles)

    def _decode(self, asset, element):
        resolved = asset.resolvedPath
        try:
            if self.package is not None and resolved.endswith("]") and "[" in resolved:
                outer, inner = resolved[:-1].split("[", 1)
                if Path(outer).resolve() != self.path.resolve():
                    raise ValueError(f"its image {asset.path!r} lies in another package")
                info = self.package.getinfo(inner)
                if info.file_size > MAX_IMAGE_BYTES:
                    raise ValueError(f"its image {inner!r} is {info.file_size} bytes, more than "
                                     f"the {MAX_IMAGE_BYTES} this reader takes")
                data = self.package.read(info)
            else:
                found = Path(resolved).resolve() if resolved else None
                if found is None or not found.is_file() or not self.folder.contains(found):
                    found = self.folder.resolve(asset.path, what=f"texture of {element}")
                if found is None:
                    return None
                data = self.folder.read_bytes(found, limit=MAX_IMAGE_BYTES, element=element)
            pixels = np.asarray(decode_image(data, name=f"texture {asset.path!r}",
                                             max_pixels=self.max_pixels))
            return keep_encoding(pixels, data) if image_kind(data) else pixels
        except (ValueError, TypeError, KeyError, zipfile.BadZipFile) as error:
            text, advice = fault(error) if isinstance(error, ValueError) else (str(error), None)
            warnings.warn(AdvisedWarning(f"{str(self.path)!r}: {element}: {text}; the "
                                         "material goes without it", advice), stacklevel=6)
            return None


def _check_layers(path, folder, pxr):
    """Refuse a stage that composes a layer outside the model's folder, before it is opened."""
    Sdf = pxr[1]
    seen, todo = set(), [str(path)]
    while todo:
        identifier = todo.pop()
        if identifier in seen:
            continue
        seen.add(identifier)
        layer = Sdf.Layer.FindOrOpen(identifier)
        if layer is None:
            raise FileFormatError(path, f"usd-core cannot open the layer {identifier!r}")
        for reference in layer.GetCompositionAssetDependencies():
            if not reference:  # a reference inside the layer itself (</Prototype>)
                continue
            absolute = layer.ComputeAbsolutePath(reference)
            file = absolute[:-1].split("[", 1)[0] if absolute.endswith("]") else absolute
            if "://" in absolute or not folder.contains(Path(file).resolve()):
                raise FileFormatError(path, f"it composes the layer {reference!r}, which is "
                                      "not a file inside its folder", element=identifier,
                                      advice="outside")
            if not Path(file).is_file():
                raise FileFormatError(path, f"the layer {reference!r} it composes does not "
                                      "exist", element=identifier)
            todo.append(absolute)


def read(path, *, folder, max_pixels, drop_nonfinite=False):
    """Read the meshes of a USD stage, their texture coordinates, normals and materials.

    Parameters
    ----------
    path : pathlib.Path
        The ``.usda``, ``.usdc``, ``.usd`` or ``.usdz`` file.
    folder : pvtexmap.fileaccess.ModelFolder
        Where the layers it composes and its images may be opened.
    max_pixels : int
        The largest image decoded, in pixels (checked from its header).
    drop_nonfinite : bool, default: False
        Leave out (with a warning that counts them) the faces that use a
        point, normal or texture coordinate holding NaN or infinity, instead
        of refusing the file.

    Returns
    -------
    pvtexmap.texturedtypes.Parsed
        Every ``UsdGeom.Mesh`` drawn (instanced ones too; not hidden ones or
        guides) in world space, one after the other;
        ``"Material Ids"`` from the materials bound to the meshes and their
        ``GeomSubset`` (one material per distinct ``UsdShade.Material``).
        Face-varying ``st`` or normals split a point where its corners
        differ (``vtkOriginalPointIds`` names the file's vertex).

    Raises
    ------
    FileFormatError
        A stage usd-core cannot open, one without a mesh, or a mesh whose
        counts, indices or values are wrong, naming the prim.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from pvtexmap import usdfile
    >>> from pvtexmap.fileaccess import ModelFolder
    >>> from pvtexmap.texturedtypes import Geometry, Material
    >>> path = os.path.join(tempfile.mkdtemp(), "tri.usda")
    >>> _ = usdfile.write(path, Geometry(np.eye(3), np.array([[0, 1, 2]])), [Material("red")])
    >>> parsed = usdfile.read(path, folder=ModelFolder(path), max_pixels=2**20)
    >>> parsed.connectivity.tolist(), parsed.materials[0].name
    ([0, 1, 2], 'red')
    """
    pxr = _pxr()
    path = Path(path)
    try:
        return _read(path, folder, max_pixels, drop_nonfinite, pxr)
    except pxr[2].ErrorException as error:  # usd-core's word on a file it cannot read
        lines = str(error).strip().splitlines() or ["(no message)"]
        said = lines[0].split(" : ", 1)[-1].strip(" '")
        raise FileFormatError(path, f"usd-core cannot read it: {said}") from None


def _read(path, folder, max_pixels, drop_nonfinite, pxr):
    _, _, _, Usd, UsdGeom, _, _, _ = pxr
    _check_layers(path, folder, pxr)
    stage = Usd.Stage.Open(str(path), Usd.Stage.LoadAll)
    if stage is None:
        raise FileFormatError(path, "usd-core cannot open it")
    # every mesh drawn: instances' too, none hidden or a guide
    meshes = [prim for prim in stage.Traverse(Usd.TraverseInstanceProxies())
              if prim.IsA(UsdGeom.Mesh)
              and UsdGeom.Imageable(prim).ComputeVisibility() != UsdGeom.Tokens.invisible
              and UsdGeom.Imageable(prim).ComputePurpose() != UsdGeom.Tokens.guide]
    if not meshes:
        raise FileFormatError(path, "it has no UsdGeom.Mesh prim (a USD with no mesh: "
                              "nothing to read)")
    source = _Source(path, folder, max_pixels)
    try:
        materials, keys, parts = [], {}, []
        for prim in meshes:
            part = _mesh_arrays(path, UsdGeom.Mesh(prim), pxr, drop_nonfinite)
            ids = np.empty(part["faces"], np.int64)
            for faces, shading in _bindings(path, UsdGeom.Mesh(prim), part["faces"], pxr):
                key = None if shading is None else str(shading.GetPath())
                if key not in keys:
                    keys[key] = len(materials)
                    materials.append(Material("default") if shading is None
                                     else _material(path, shading, source, pxr))
                ids[faces] = keys[key]
            part["material_ids"] = ids[part.pop("kept")]
            parts.append(part)
    finally:
        if source.package is not None:
            source.package.close()
    double = {bool(UsdGeom.Mesh(prim).GetDoubleSidedAttr().Get()) for prim in meshes}
    for material in materials:
        material.double_sided = True in double
    return _joined(parts, materials)


def _earliest():
    """The time a stage is read at: the default value, else the first time sample."""
    return _pxr()[3].TimeCode.EarliestTime()


def _values(attribute, path, element, dtype, width):
    """The value of an attribute (its earliest time sample) as an (R, width) array."""
    value = attribute.Get(_earliest()) if attribute else None
    if value is None:
        return None
    values = np.asarray(value, dtype)
    if values.size == 0 and width:
        return values.reshape(0, width)
    if width and (values.ndim != 2 or values.shape[1] != width):
        raise FileFormatError(path, f"its {attribute.GetName()} holds {values.shape} values; "
                              f"{width} per row are needed", element=element)
    return values


def _per_corner(path, element, name, values, interpolation, indices, counts, n_points):
    """``(values, rows)``: the rows of ``values`` each corner uses (vertex, face-varying,
    uniform or constant interpolation), the length checked."""
    need = {"vertex": n_points, "varying": n_points, "faceVarying": indices.size,
            "uniform": counts.size, "constant": 1}.get(interpolation)
    if need is None:
        raise FileFormatError(path, f"its {name} has the interpolation {interpolation!r}, "
                              "which is not one of vertex, varying, faceVarying, uniform, "
                              "constant", element=element)
    if values.shape[0] != need:
        raise FileFormatError(path, f"its {name} has {values.shape[0]} values; its "
                              f"{interpolation} interpolation needs {need}", element=element)
    rows = {"vertex": indices, "varying": indices, "faceVarying": np.arange(indices.size),
            "uniform": np.repeat(np.arange(counts.size), counts),
            "constant": np.zeros(indices.size, np.int64)}[interpolation]
    return values, rows


def _primvar(mesh, name, pxr):
    """The flattened values and interpolation of primvar ``name``, or (None, None)."""
    UsdGeom = pxr[4]
    primvar = UsdGeom.PrimvarsAPI(mesh).GetPrimvar(name)
    if not primvar or not primvar.HasValue():
        return None, None
    return primvar.ComputeFlattened(_earliest()), primvar.GetInterpolation()


def _uv_primvar(mesh, pxr):
    """The name of the texture-coordinate primvar: ``st``, else the first of role
    TextureCoordinate (or of type float2[])."""
    UsdGeom, Sdf = pxr[4], pxr[1]
    names = [p.GetPrimvarName() for p in UsdGeom.PrimvarsAPI(mesh).GetPrimvarsWithValues()
             if p.GetTypeName() in (Sdf.ValueTypeNames.TexCoord2fArray,
                                    Sdf.ValueTypeNames.Float2Array,
                                    Sdf.ValueTypeNames.TexCoord2dArray)]
    return _PRIMVAR if _PRIMVAR in names else (names[0] if names else None)


def _mesh_arrays(path, mesh, pxr, drop_nonfinite):
    """The checked arrays of one UsdGeom.Mesh, in world space."""
    UsdGeom = pxr[4]
    element = f"prim <{mesh.GetPath()}>"

    def refuse(problem):
        raise FileFormatError(path, problem, element=element)

    positions = _values(mesh.GetPointsAttr(), path, element, np.float64, 3)
    counts = _values(mesh.GetFaceVertexCountsAttr(), path, element, np.int64, 0)
    indices = _values(mesh.GetFaceVertexIndicesAttr(), path, element, np.int64, 0)
    if positions is None or counts is None or indices is None or not counts.size:
        refuse("it has no points, faceVertexCounts or faceVertexIndices")
    if counts.min() < 3 or counts.max() > MAX_FACE_CORNERS:
        face = int(np.argmax((counts < 3) | (counts > MAX_FACE_CORNERS)))
        refuse(f"face {face} has {int(counts[face])} corners; a face has 3 to "
               f"{MAX_FACE_CORNERS}")
    if int(counts.sum()) != indices.size:
        refuse(f"its faceVertexCounts add up to {int(counts.sum())} corners, but its "
               f"faceVertexIndices hold {indices.size}")
    bad = np.flatnonzero((indices < 0) | (indices >= positions.shape[0]))
    if bad.size:
        refuse(f"its faceVertexIndices[{int(bad[0])}] is {int(indices[bad[0]])}, but it has "
               f"{positions.shape[0]} points")
    columns = []  # (values, the row of each corner, role)
    normals, interpolation = _primvar(mesh, "normals", pxr)
    if normals is None:
        normals = mesh.GetNormalsAttr().Get(_earliest())
        interpolation = mesh.GetNormalsInterpolation()
    uv_name = _uv_primvar(mesh, pxr)
    uv, uv_interpolation = _primvar(mesh, uv_name, pxr) if uv_name else (None, None)
    tangents, tangent_interpolation = _primvar(mesh, "tangents", pxr)
    for name, values, how, width, role in (
            ("normals", normals, interpolation, 3, "normals"),
            (uv_name, uv, uv_interpolation, 2, "tcoords"),
            ("tangents", tangents, tangent_interpolation, 4, "tangents")):
        if values is None or not len(values):
            continue
        values = np.asarray(values, np.float64)
        if values.ndim != 2 or values.shape[1] != width:
            refuse(f"its {name} hold {values.shape} values; {width} per row are needed")
        values, rows = _per_corner(path, element, name, values, how, indices, counts,
                                   positions.shape[0])
        columns.append((values, rows, role))
    # world space: USD's matrices act on row vectors (p' = p M)
    matrix = np.array(UsdGeom.Xformable(mesh).ComputeLocalToWorldTransform(
        _earliest()), np.float64)
    if not np.isfinite(matrix).all():
        refuse("its transform holds a NaN or infinity")
    linear = matrix[:3, :3]
    with np.errstate(invalid="ignore", over="ignore"):  # non-finite values: refused below
        positions = positions @ linear + matrix[3, :3]
    flipped = (mesh.GetOrientationAttr().Get() == UsdGeom.Tokens.leftHanded) \
        != (np.linalg.det(linear) < 0)
    inverse = np.linalg.pinv(linear).T
    for number, (values, rows, role) in enumerate(columns):
        if role == "normals":
            values = values @ inverse
        elif role == "tangents":
            values = np.concatenate([values[:, :3] @ linear,
                                     np.where(values[:, 3:] < 0, -1.0, 1.0)], axis=1)
        if role in ("normals", "tangents"):
            length = np.linalg.norm(values[:, :3], axis=1, keepdims=True)
            values[:, :3] = np.divide(values[:, :3], length, out=np.zeros_like(values[:, :3]),
                                      where=length > 0)
        columns[number] = (values, rows, role)
    faces = np.repeat(np.arange(counts.size), counts)
    corner_bad = ~np.isfinite(positions).all(axis=1)[indices]
    for values, rows, _ in columns:
        corner_bad |= ~np.isfinite(values).all(axis=1)[rows]
    kept = np.ones(counts.size, bool)
    if corner_bad.any():
        if not drop_nonfinite:
            refuse(f"face {int(faces[np.argmax(corner_bad)])} uses a point, normal, texture "
                   "coordinate or tangent holding a NaN or infinity; pass "
                   "drop_nonfinite=True to drop the faces with one")
        kept[faces[corner_bad]] = False
        if not kept.any():
            refuse("every face uses a NaN or infinity")
        warnings.warn(f"{str(path)!r}: {element}: dropped {int((~kept).sum())} of "
                      f"{counts.size} faces, which use a value with a NaN or infinity "
                      "(drop_nonfinite=True)", stacklevel=4)
    kept_corners = kept[faces]
    if flipped:  # VTK's faces turn counter-clockwise: reverse each face's corners
        starts = np.repeat(np.cumsum(counts) - counts, counts)
        order = starts + (np.repeat(counts, counts) - 1 - (np.arange(indices.size) - starts))
        indices, kept_corners = indices[order], kept_corners[order]
        columns = [(values, rows[order], role) for values, rows, role in columns]
    indices, counts = indices[kept_corners], counts[kept]
    columns = [(values, rows[kept_corners], role) for values, rows, role in columns]
    if any(not np.array_equal(rows, indices) for _, rows, _ in columns):
        corners = np.stack([indices] + [rows for _, rows, _ in columns], axis=1)
        points, arrays, connectivity = corner_points(
            positions, corners, [(values.astype(np.float32), role, role)
                                 for values, _, role in columns])
        arrays = {name if name == ORIGINAL_IDS else role: values
                  for name, values, role in arrays}
    else:
        points, connectivity = positions, indices
        arrays = {role: _by_point(values, rows, indices, positions.shape[0])
                  for values, rows, role in columns}
    used = np.zeros(points.shape[0], bool)
    used[connectivity] = True
    if not used.all():  # the points only dropped faces used (NaN, perhaps): left out
        renumber = np.cumsum(used) - 1
        connectivity = renumber[connectivity]
        points = points[used]
        arrays = {name: values[used] for name, values in arrays.items()}
    return {"points": points, "connectivity": connectivity, "counts": counts, "arrays": arrays,
            "faces": kept.size, "kept": kept}


def _by_point(values, rows, indices, n_points):
    """Per-point values of corners whose rows follow their points (no point split)."""
    out = np.zeros((n_points, values.shape[1]), np.float32)
    out[indices] = values[rows]
    return out


def _bindings(path, mesh, faces, pxr):
    """``(face ids, UsdShade.Material or None)`` of a mesh: its material-bind subsets, then
    the faces no subset names with the mesh's own material."""
    UsdShade, UsdGeom = pxr[5], pxr[4]
    element = f"prim <{mesh.GetPath()}>"
    own = UsdShade.MaterialBindingAPI(mesh.GetPrim()).ComputeBoundMaterial()[0]
    rest = np.ones(faces, bool)
    out = []
    for subset in UsdShade.MaterialBindingAPI(mesh.GetPrim()).GetMaterialBindSubsets():
        if subset.GetElementTypeAttr().Get() != UsdGeom.Tokens.face:
            continue
        ids = np.asarray(subset.GetIndicesAttr().Get() or [], np.int64)
        if ids.size and (ids.min() < 0 or ids.max() >= faces):
            raise FileFormatError(path, f"its subset <{subset.GetPath()}> names face "
                                  f"{int(ids[(ids < 0) | (ids >= faces)][0])}, but the mesh "
                                  f"has {faces}", element=element)
        bound = UsdShade.MaterialBindingAPI(subset.GetPrim()).ComputeBoundMaterial()[0]
        if bound:
            out.append((ids, bound))
            rest[ids] = False
    out.insert(0, (np.flatnonzero(rest), own if own else None))
    return [(ids, material) for ids, material in out if ids.size or len(out) == 1]


def _connected(surface_input):
    """``(shader, output name)`` an input is connected to, or None."""
    if not surface_input:
        return None
    sources = surface_input.GetConnectedSources()[0]
    if not sources:
        return None
    return sources[0].source, sources[0].sourceName


def _value(shader, name, default):
    """The value of a shader input (``default`` when not authored); numbers as the
    shortest decimals their float32 holds (0.3 is read as 0.3, not 0.30000001192...)."""
    item = shader.GetInput(name)
    value = item.Get() if item else None
    if value is None:
        return default
    if isinstance(value, float):
        return _decimal(value)
    if hasattr(value, "__len__") and not isinstance(value, str) \
            and all(isinstance(v, float) for v in value):
        return tuple(_decimal(v) for v in value)
    return value


def _decimal(value):
    return float(str(np.float32(value)))


def _material(path, shading, source, pxr):
    """The :class:`Material` of a UsdShade.Material whose surface is a UsdPreviewSurface."""
    UsdShade = pxr[5]
    prim = shading.GetPrim()
    name = prim.GetDisplayName() or prim.GetName()
    element = f"material <{prim.GetPath()}>"
    surface = shading.ComputeSurfaceSource()[0]
    if not surface or surface.GetShaderId() != _SURFACE:
        warnings.warn(MaterialWarning(f"{str(path)!r}: {element} is not a UsdPreviewSurface; "
                                      "read as a default material"), stacklevel=4)
        return Material(name)
    fields, transforms, textured, wraps = {"name": name}, {}, {}, []
    for surface_input in ("diffuseColor", "metallic", "roughness", "occlusion", "emissiveColor",
                          "normal", "opacity"):
        connected = _connected(surface.GetInput(surface_input))
        if connected is None:
            continue
        texture = UsdShade.Shader(connected[0].GetPrim())
        if not texture or texture.GetShaderId() != _TEXTURE:
            continue
        asset = _value(texture, "file", None)
        pixels = None if asset is None else source.image(asset, element)
        if pixels is None:
            continue
        scale = tuple(_value(texture, "scale", (1, 1, 1, 1)))
        bias = tuple(_value(texture, "bias", (0, 0, 0, 0)))
        textured[surface_input] = (pixels, connected[1], scale, bias, texture)
        wraps.append(str(_value(texture, "wrapS", "repeat")))
        st = _connected(texture.GetInput("st"))
        node = None if st is None else UsdShade.Shader(st[0].GetPrim())
        if node and node.GetShaderId() == _TRANSFORM:
            transform = _gltf_transform(float(_value(node, "rotation", 0.0)),
                                        tuple(_value(node, "scale", (1.0, 1.0))),
                                        tuple(_value(node, "translation", (0.0, 0.0))))
            field = {"diffuseColor": "texture", "metallic": "metallic_roughness",
                     "roughness": "metallic_roughness", "emissiveColor": "emissive",
                     "normal": "normal_map", "occlusion": "occlusion"}.get(surface_input)
            if field and transform:
                transforms[field] = transform
    color = tuple(_value(surface, "diffuseColor", (0.18, 0.18, 0.18)))
    authored = _value(surface, "opacity", None)
    alpha = 1.0 if authored is None else authored
    if "diffuseColor" in textured:
        fields["texture"], _, scale, _, _ = textured["diffuseColor"]
        color = scale[:3]
        alpha = scale[3] if authored is None else alpha
    if "opacity" in textured:
        pixels, _, scale, _, _ = textured["opacity"]
        fields.setdefault("texture", pixels)
        alpha = scale[3]
    fields["base_color"] = (*color, alpha)
    threshold = float(_value(surface, "opacityThreshold", 0.0))
    fields["alpha_mode"] = ("mask" if threshold > 0 else "blend"
                            if "opacity" in textured or authored is not None and alpha < 1
                            else "opaque")
    if threshold > 0:
        fields["alpha_cutoff"] = threshold
    for key in ("metallic", "roughness"):
        fields[key] = float(_value(surface, key, 0.0 if key == "metallic" else 0.5))
    channels = {}
    for key in ("roughness", "metallic"):
        if key in textured:
            pixels, channel, scale, _, texture = textured[key]
            fields[key] = float(scale["rgba".index(channel)] if channel in "rgba" else 1.0)
            channels[key] = (pixels, {"-imfchan": ["m" if channel == "a" else channel]},
                             str(texture.GetPath()) + str(_value(texture, "file", "")))
    if channels:
        fields["metallic_roughness"] = _metallic_roughness(channels.get("roughness"),
                                                           channels.get("metallic"))
    if "occlusion" in textured:
        pixels, _, scale, _, _ = textured["occlusion"]
        fields["occlusion"], fields["occlusion_strength"] = pixels, float(scale[0])
    emitted = np.asarray(_value(surface, "emissiveColor", (0, 0, 0)), np.float64)
    if "emissiveColor" in textured:
        pixels, _, scale, _, _ = textured["emissiveColor"]
        fields["emissive"], emitted = pixels, np.asarray(scale[:3], np.float64)
    strength = max(1.0, float(emitted.max()))
    fields["emissive_color"], fields["emissive_strength"] = tuple(emitted / strength), strength
    if "normal" in textured:
        pixels, _, scale, _, _ = textured["normal"]
        fields["normal_map"], fields["normal_scale"] = pixels, float(scale[0]) / 2
    fields["wrap"] = wraps[0] if wraps and wraps[0] in _WRAPS else "repeat"
    fields["transforms"] = transforms
    try:
        return Material(**fields)
    except ValueError as error:
        raise FileFormatError(path, str(error).removeprefix(f"material {name!r}: "),
                              element=element) from None


def _joined(parts, materials):
    """The Parsed mesh of every mesh's arrays one after the other."""
    offsets_points = np.cumsum([0] + [part["points"].shape[0] for part in parts])
    points = np.concatenate([part["points"] for part in parts])
    connectivity = np.concatenate([part["connectivity"] + start
                                   for part, start in zip(parts, offsets_points)])
    counts = np.concatenate([part["counts"] for part in parts])
    offsets = np.zeros(counts.size + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    point_arrays = []
    if any(ORIGINAL_IDS in part["arrays"] for part in parts):
        point_arrays.append((ORIGINAL_IDS, np.concatenate([
            part["arrays"].get(ORIGINAL_IDS, np.arange(part["points"].shape[0])) + start
            for part, start in zip(parts, offsets_points)]), None))
    for role, name, width in (("normals", NORMALS, 3), ("tcoords", TCOORDS, 2),
                              ("tangents", TANGENTS, 4)):
        given = [part["arrays"].get(role) for part in parts]
        missing = [values is None for values in given]
        if all(missing) or (role != "tcoords" and any(missing)):
            continue
        values = np.concatenate([np.zeros((part["points"].shape[0], width), np.float32)
                                 if v is None else v for part, v in zip(parts, given)])
        if role == "tangents":
            point_arrays += [(TANGENTS, np.ascontiguousarray(values[:, :3]), "tangents"),
                             (HANDEDNESS, np.ascontiguousarray(values[:, 3]), None)]
        else:
            point_arrays.append((name, values, role))
    material_ids = (np.concatenate([part["material_ids"] for part in parts])
                    if len(materials) > 1 else None)
    return Parsed(points, offsets, connectivity, point_arrays, material_ids, materials)
