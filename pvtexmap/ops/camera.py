"""Photos from calibrated cameras (see :mod:`pvtexmap.camera`): texture coordinates
from a camera, and photos baked into a texture."""

from __future__ import annotations

import warnings

import numpy as np

from .. import bake as _bake
from .._checks import as_flag, as_image
from ..bake import BakedImage, BakeWarning, missed, rasterize_uv
from ..bvh import MeshArrays
from ..camera import bake_views as bake_camera_views, pixels_to_uv, visibility
from ..camerafile import to_camera
from ..imagedata import read_image
from ..meshdata import Surface, joined
from ..names import MATERIAL_IDS, TCOORDS, VISIBLE
from ..sampling import to_image_dtype
from ..texturedtypes import Material, TexturedMesh
from ._common import _filled, _report, _require_memory, _rings, _surface_normals, _tcoords

__all__ = ["bake_views", "photo_textured", "project"]


def project(mesh, *, camera, image_size=None, name=TCOORDS, occlusion=True, progress=None):
    """Texture coordinates from a calibrated camera (see :func:`pvtexmap.camera.visibility`).

    Each point gets the texture coordinates of the pixel it lands on (the centre of
    that texel: ``u = (x + 0.5) / W``, ``v = 1 - (y + 0.5) / H``, so the photo
    itself is the texture), written as the active texture coordinates ``name``,
    and the uint8 point array ``"Visible"``: 1 where the point lies in front of
    the camera, inside the image, faces the camera (its normal; smooth normals
    when the mesh has none) and, with ``occlusion``, is hidden by no other part
    of the mesh (a ray from it to the camera's centre). Coordinates where
    ``"Visible"`` is 0 point at pixels that show something else, or at none:
    :func:`photo_textured` saves the mesh with its photo shown only where it
    was seen. ``camera`` is any form :func:`pvtexmap.camerafile.to_camera` takes.
    """
    occlusion = as_flag(occlusion, "occlusion")
    camera = to_camera(camera, image_size=image_size)
    surface = Surface(mesh)
    _report(progress, 0.1, "projecting")
    occluders = MeshArrays(surface.points, surface.triangles, None) if occlusion else None
    seen = visibility(surface.points, _surface_normals(surface), camera, occluders=occluders)
    _report(progress, 0.9, "writing")
    uv = pixels_to_uv(seen.pixels, camera.image_size)
    return surface.output(arrays=[_tcoords(uv, name),
                                  (VISIBLE, seen.visible.astype(np.uint8), None)])


def photo_textured(mesh, photo):
    """The mesh :func:`project` made, textured with the photo only where the camera saw it.

    A triangle whose three corners are ``"Visible"`` shows the photo
    (material ``"photo"``, clamped at the image's edges); every other one
    gets material ``"unseen"``: base colour alpha 0 in ``"mask"`` mode, so
    every viewer discards it (no depth sorting, no depth written) and the
    points the camera never saw are not painted with what it saw in front
    of them. The ``"Material Ids"`` cell array says which is which (any the
    mesh had is replaced). Pass the result to :func:`pvtexmap.save`.

    Parameters
    ----------
    mesh : vtkPolyData
        With the texture coordinates and ``"Visible"`` of :func:`project`.
    photo : image
        The camera's photo (anything :func:`pvtexmap.imagedata.read_image` reads);
        a PNG or JPEG file is written as its own bytes.

    Returns
    -------
    pvtexmap.textured.TexturedMesh
        A new mesh (polygons triangulated) and its one or two materials.

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap import ops
    >>> camera = pv.Camera()
    >>> camera.position, camera.focal_point = (3, 0, 0), (0, 0, 0)
    >>> seen = ops.project(pv.Sphere(), camera=camera, image_size=(64, 48))
    >>> mesh, materials = ops.photo_textured(seen, np.zeros((48, 64, 3), np.uint8))
    >>> [m.name for m in materials], np.unique(mesh.cell_data["Material Ids"]).tolist()
    (['photo', 'unseen'], [0, 1])
    """
    surface = Surface(mesh)
    visible = surface.named_array(VISIBLE)
    if visible is None:
        raise ValueError(f"the mesh has no {VISIBLE!r} point array to show the photo on; "
                         "call mesh.texmap.project(camera) first")
    unseen = ~(visible[surface.triangles] != 0).all(axis=1)
    materials = [Material("photo", texture=read_image(photo, name="photo"), wrap="clamp")]
    if unseen.any():
        materials.append(Material("unseen", base_color=(0, 0, 0, 0), alpha_mode="mask"))
    return TexturedMesh(surface.output(cell_arrays=[(MATERIAL_IDS, unseen.astype(np.int32), 0)]),
                        materials)


def _view(view):
    """One (image, Camera) of bake_views: the camera's image size is the photo's."""
    try:
        image, camera = view
    except (TypeError, ValueError):
        raise TypeError("each view must be an (image, camera) pair") from None
    pixels = as_image(read_image(image, name="a view's image"), "a view's image")
    return pixels, to_camera(camera, image_size=(pixels.shape[1], pixels.shape[0]))


def bake_views(mesh, *, views, size=2048, padding=4, blend="angle", occlusion=True,
               check_memory=True, progress=None):
    """Photos from calibrated cameras baked into a texture for this mesh's UVs (see
    :func:`pvtexmap.camera.bake_views`). ``views`` are ``(image, camera)`` pairs,
    each camera as :func:`project` takes it (its image size is the photo's).
    The result keeps the first photo's dtype; texels no view sees are black
    and counted in a :class:`pvtexmap.bake.BakeWarning`. A bake whose estimated peak
    memory (:func:`pvtexmap.bake.bake_memory`) exceeds the memory available is
    refused with a ValueError unless ``check_memory`` is False. Returns a
    :class:`pvtexmap.bake.BakedImage`."""
    if isinstance(views, (str, bytes)) or not hasattr(views, "__len__"):
        raise TypeError("views must be a list of (image, camera) pairs")
    surface = Surface(joined(mesh))
    uv = surface.texture_coordinates()
    _require_memory(check_memory, "bake of views", size,
                    _bake.VIEWS_TEXEL_BYTES + _bake.VIEW_TEXEL_BYTES * len(views), surface)
    _report(progress, 0.05, "reading views")
    views = [_view(view) for view in views]
    rings, fill_rest = _rings(padding)
    _report(progress, 0.1, "rasterizing")
    raster = rasterize_uv(uv, surface.triangles, size, padding=rings)
    _report(progress, 0.2, "looking through the cameras")
    colours, mask = bake_camera_views(
        raster, MeshArrays(surface.points, surface.triangles, _surface_normals(surface)),
        views, blend=blend, occlusion=as_flag(occlusion, "occlusion"))
    count = missed(mask)
    if count:
        warnings.warn(f"{count} texel(s) are seen by no view and stay black (their mask has "
                      "TEXEL_MISSED); add views that see them", BakeWarning, stacklevel=2)
    image = to_image_dtype(colours.reshape(-1, colours.shape[2]), views[0][0].dtype)
    return BakedImage(_filled(image.reshape(colours.shape), mask, fill_rest), mask)
