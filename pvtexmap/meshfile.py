"""Mesh files of any format: PyVista's readers and writers, and pvtexmap's own for
the textured formats (OBJ + MTL, glTF, GLB) with their materials.

:func:`read_mesh` reads any mesh file into a surface mesh and its materials,
:func:`write_mesh` writes one, refusing a format that would lose what the
caller asks it to keep (:func:`holds` says whether a mesh holds it). Both say
what went wrong in one line of text (VTK's first error rather than its log).
This is the PyVista side of the data boundary: :mod:`pvtexmap.textured` reads
and writes the textured formats without PyVista, for the filters.
"""

from __future__ import annotations

import logging
import warnings
from contextlib import contextmanager
from pathlib import Path

import pyvista as pv
from pyvista.core.utilities.observers import VtkErrorCatcher

from ._checks import OPTION, OptionError, OptionTypeError
from .fileaccess import MAX_PIXELS, FileFormatError
from .meshdata import as_polydata
from .volume import is_volume
from . import gltfcompress, ops, plyfile, textured

__all__ = ["holds", "read_mesh", "write_mesh"]

# formats whose file names other files anywhere on the machine (VTK's readers open them
# unchecked): read only when the caller trusts them
_NAMING_OTHERS = (".vtm", ".vtmb", ".pvd", ".vtpd", ".series")
_SAID = {"tcoords": "texture coordinates", "normals": "normals"}
# formats PyVista reads and writes too, which are pvtexmap's own only for a file with
# images (plyfile.has_texture reading; images given or in the materials writing), and what
# pvtexmap's writer keeps of them then
_TEXTURED_WITH_IMAGES = {".ply": ("tcoords", "normals")}


@contextmanager
def _vtk_held():
    """VTK's own error output held back while a file is read or written (the caller says
    one line instead): yields the list of VTK's messages."""
    logging.disable(logging.ERROR)  # PyVista's readers log VTK's errors too
    try:
        with pv.vtk_verbosity("off"), warnings.catch_warnings(record=True) as warned, \
                VtkErrorCatcher(raise_errors=False, send_to_logging=False) as caught:
            warnings.simplefilter("always")
            messages = []
            yield messages
            messages.extend(event.alert for event in caught.events)
            if warned and not messages:  # pv.read's reader took VTK's error itself
                messages.append("VTK's reader failed on it (a damaged or truncated file?)")
    finally:
        logging.disable(logging.NOTSET)


def read_mesh(path, *, search_paths=(), allow_outside=False, max_pixels=MAX_PIXELS,
              volumes=False):
    """Read the surface mesh in a file of any format, and its materials.

    Textured files (``.obj``, ``.gltf``, ``.glb``, USD, and a ``.ply`` that names
    a texture or has per-face ``texcoord`` lists, :func:`pvtexmap.plyfile.has_texture`)
    are read by :func:`pvtexmap.read`, safely whoever made them; other formats by
    :func:`pyvista.read`. A multi-block file is combined into one mesh; a file
    that names other files (``.vtm``, ``.pvd``, ...) is read only with
    ``allow_outside``, since VTK opens what it names wherever that lies.

    Parameters
    ----------
    path : str or os.PathLike
    search_paths, allow_outside, max_pixels
        As for :func:`pvtexmap.read`.
    volumes : bool, optional
        Return a volume (an image data set of more than one slice, a ``.vti``) as it
        is, for what samples one; otherwise it is refused as no surface.

    Returns
    -------
    mesh : pyvista.PolyData
    materials : list of pvtexmap.textured.Material or None
        None for a file without materials.

    Raises
    ------
    ValueError
        A missing or unreadable file (:class:`pvtexmap.FileFormatError` for a
        textured one), in one line.
    TypeError
        Not a surface mesh (a volume mesh, a table): the message says what to do.

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> from pvtexmap.meshfile import read_mesh
    >>> path = os.path.join(tempfile.mkdtemp(), "sphere.vtp")
    >>> pv.Sphere().save(path)
    >>> mesh, materials = read_mesh(path)
    >>> mesh.n_points, materials
    (842, None)
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"input file {str(path)!r} does not exist")
    if path.suffix.lower() in textured.HOLDS or (path.suffix.lower() in _TEXTURED_WITH_IMAGES
                                                 and plyfile.has_texture(path)):
        mesh, materials = textured.read(path, search_paths=search_paths,
                                        allow_outside=allow_outside, max_pixels=max_pixels)
        return pv.wrap(mesh), materials
    if path.suffix.lower() in _NAMING_OTHERS and not allow_outside:
        raise FileFormatError(path, f"a {path.suffix} file names other files, which may lie "
                              "anywhere", advice="names_others")
    try:
        with _vtk_held() as vtk_said:
            mesh = pv.read(path)
    except Exception as error:  # noqa: BLE001 - readers raise many types; the message tells
        raise ValueError(f"cannot read {str(path)!r}: {error}") from None
    if vtk_said and isinstance(mesh, pv.DataSet) and not mesh.n_points:
        raise ValueError(f"cannot read {str(path)!r}: {vtk_said[0]}")
    if isinstance(mesh, pv.MultiBlock):
        blocks = [block for block in mesh.recursive_iterator() if block is not None]
        mesh = (blocks[0].append_polydata(*blocks[1:])
                if blocks and all(isinstance(b, pv.PolyData) for b in blocks) else mesh.combine())
    if volumes and is_volume(mesh):
        return mesh, None
    try:
        as_polydata(mesh)
    except OptionTypeError as error:  # a volume mesh: the file named, the advice kept
        raise OptionTypeError(f"{path.name}: {error.text}", advice=error.advice) from None
    return mesh, None


def holds(mesh, role, name=None):
    """Whether ``mesh`` holds a product: active texture coordinates or normals (``role``
    "tcoords", "normals"), or the array ``name`` of the cell data ("cells"), the field
    data ("field") or the point data (any other role).

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.meshfile import holds
    >>> holds(pv.Sphere(), "normals"), holds(pv.Sphere(), "tcoords")
    (True, False)
    """
    if role == "tcoords":
        return mesh.active_texture_coordinates is not None
    if role == "normals":
        return mesh.point_data.active_normals is not None
    data = {"cells": mesh.cell_data, "field": mesh.field_data}.get(role, mesh.point_data)
    return name in data


def _refuse(path, lost):
    keep = [suffix for suffix, kept in textured.HOLDS.items()
            if all(role in kept for role, _ in lost)]
    said = ", ".join(_SAID.get(role, repr(name)) for role, name in lost)
    raise ValueError(f"{path.suffix or str(path)!r} files cannot hold the {said}; write .vtp, "
                     "which keeps every array" + (f", or {'/'.join(keep)}" if keep else ""))


def write_mesh(mesh, path, *, materials=None, keep=(), **save_options):
    """Write a mesh to a file of any format, refusing one that loses what it must keep.

    Textured formats go through :func:`pvtexmap.ops.save`, with ``materials``
    unless ``save_options`` give new images or colours (a ``.ply`` too when it
    has images to hold: its textures and ``texcoord`` lists); other formats
    through PyVista, read back to see what they kept (a file that lost
    something is removed again). A format that keeps no images warns when
    ``materials`` had some.

    Parameters
    ----------
    mesh : pyvista.DataSet
    path : str or os.PathLike
    materials : list of pvtexmap.textured.Material, optional
        The mesh's materials (what :func:`read_mesh` returned).
    keep : sequence of (str, str)
        ``(role, array name)`` pairs the file must hold (see :func:`holds`).
    **save_options
        Options of :func:`pvtexmap.ops.save` (textured formats only); None
        values are left out.

    Returns
    -------
    list of pathlib.Path
        The files written, the mesh file first.

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> from pvtexmap.meshfile import write_mesh
    >>> folder = tempfile.mkdtemp()
    >>> write_mesh(pv.Sphere(), os.path.join(folder, "s.stl"), keep=[("tcoords", None)])
    Traceback (most recent call last):
    ...
    ValueError: '.stl' files cannot hold the texture coordinates; write .vtp, which keeps ...
    >>> [p.name for p in write_mesh(pv.Sphere(), os.path.join(folder, "s.vtp"))]
    ['s.vtp']
    """
    path = Path(path)
    suffix = path.suffix.lower()
    given = {k: v for k, v in save_options.items() if v is not None}
    # another UV set, or compression, keeps the materials
    images = [k for k in given if k not in ("tcoords", *gltfcompress.OPTIONS)]
    kept = textured.HOLDS.get(suffix)
    if kept is None and (images or any(m.images() for m in materials or ())):
        kept = _TEXTURED_WITH_IMAGES.get(suffix)
    if kept is not None:
        lost = [p for p in keep if p[0] not in kept]
        if lost:
            _refuse(path, lost)
        return ops.save(mesh, path, **(given if images or materials is None
                                       else {**given, "materials": materials}))
    if given:
        raise OptionError(f"{OPTION} need a textured output ({', '.join(textured.HOLDS)}), not "
                          f"{suffix or str(path)!r}", tuple(given))
    try:
        with _vtk_held():
            mesh.save(path)
            back = pv.read(path) if keep else None
    except Exception as error:  # noqa: BLE001 - writers raise many types; say which file
        raise ValueError(f"cannot write {str(path)!r}: {error}") from None
    if isinstance(back, pv.MultiBlock):
        back = back.combine()
    lost = [p for p in keep if back is not None and not holds(back, *p)]
    if lost:
        path.unlink()
        _refuse(path, lost)
    if materials is not None and any(m.texture is not None or m.normal_map is not None
                                     for m in materials):
        warnings.warn(f"{path.name} keeps no images; write {'/'.join(textured.HOLDS)} to keep the "
                      "textures", UserWarning, stacklevel=2)
    return [path]
