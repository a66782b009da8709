"""The mappings: texture coordinates projected from a plane, a sphere, a cylinder, a cube."""

from __future__ import annotations

from ._base import Algorithm, made


class TextureMapToPlane(Algorithm, entry="planar"):
    """Like ``vtkTextureMapToPlane``, but it fits the plane to the points when none of
    ``Origin``, ``PointU`` and ``PointV`` is given.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import TextureMapToPlane
    >>> alg = TextureMapToPlane()
    >>> alg.SetInputData(pv.Plane(i_size=2, j_size=1).triangulate())
    >>> alg.Update()
    True
    >>> uv = pv.wrap(alg.GetOutput()).active_texture_coordinates
    >>> [round(float(x), 6) for x in (uv.min(), uv.max())]
    [0.0, 1.0]
    """


class TextureMapToSphere(Algorithm, entry="spherical"):
    """``SetUp`` takes a vector, ``SetUp(0, 0, 1)``, or an axis name, ``SetUp("z")``.

    Examples
    --------
    >>> from vtkmodules.vtkFiltersSources import vtkSphereSource
    >>> from pvtexmap.filters import TextureMapToSphere
    >>> source = vtkSphereSource()
    >>> alg = TextureMapToSphere()
    >>> alg.SetInputConnection(source.GetOutputPort())
    >>> alg.SetUp("z")
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetPointData().GetTCoords().GetName()
    'Texture Coordinates'
    """


__all__ = made(globals())  # and TextureMapToCylinder, TextureMapToCube
