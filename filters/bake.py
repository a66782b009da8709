"""The bakes: a mesh (and a high or source mesh on input port 1) in, a vtkImageData out.

The image's texels are placed in texture space (see
:func:`pvtexmap.imagedata.image_data`): its point scalars hold the baked image,
row 0 at the bottom as VTK stores images, and ``"Bake Mask"`` the mask; where
the pixels stand for a range of values (a map bake's 8 or 16 bits), the field
data ``"Value Range"`` holds it, as :class:`pvtexmap.bake.BakedMap` does.
``BakeWarning``s of a bake become VTK warnings, as in every filter.
"""

from __future__ import annotations

from ._base import Algorithm, made


class BakeNormalMap(Algorithm, entry="bake_normal_map"):
    """Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import BakeNormalMap
    >>> alg = BakeNormalMap()
    >>> alg.SetInputData(pv.Sphere(theta_resolution=16, phi_resolution=16).texmap.atlas())
    >>> alg.SetHighData(pv.Sphere(theta_resolution=64, phi_resolution=64))
    >>> alg.SetSize(128)
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetDimensions(), alg.GetOutput().GetPointData().GetScalars().GetName()
    ((128, 128, 1), 'Normal Map')
    """


class BakeArrays(Algorithm, entry="bake"):
    """Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import BakeArrays
    >>> plane = pv.Plane().triangulate().texmap.planar()
    >>> plane["x"] = plane.points[:, 0]
    >>> alg = BakeArrays()
    >>> alg.SetInputData(plane)
    >>> alg.SetArrays(["x"])
    >>> alg.SetSize(32)
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetPointData().GetScalars().GetName()
    'x'
    """


__all__ = made(globals())  # and TransferTexture
