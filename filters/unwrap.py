"""Unwrapping: the automatic atlas, one flattened chart, the layout judged, decimation."""

from __future__ import annotations

from ._base import Algorithm, made


class TextureMapToAtlas(Algorithm, entry="atlas"):
    """The output also has the cell array ``"Chart Ids"`` and the field data
    ``"Atlas Size"``.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import TextureMapToAtlas
    >>> alg = TextureMapToAtlas()
    >>> alg.SetInputData(pv.Cube().triangulate())
    >>> alg.SetOptions({"padding": 2})
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetCellData().GetArray("Chart Ids").GetRange()[0]
    0.0
    """


class Flatten(Algorithm, entry="flatten"):
    """Needs PyMeshLab (``pip install 'pvtexmap[meshlab]'``); a closed mesh, or one with
    holes, is reported as an error that points to ``TextureMapToAtlas``."""


class UVDistortion(Algorithm, entry="distortion"):
    """Under MPI the pieces add up their own cells' UV and surface areas (ghost cells left
    out) for the area distortion's scale, so every piece gets the values of the whole
    mesh; overlaps are counted among the triangles of each piece.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import UVDistortion
    >>> alg = UVDistortion()
    >>> alg.SetInputData(pv.Plane().triangulate().texmap.planar())
    >>> alg.SetSize(256, 256)
    >>> alg.Update()
    True
    >>> out = alg.GetOutput().GetCellData()
    >>> [round(v, 4) for v in out.GetArray("UV Angle Distortion").GetRange()]
    [1.0, 1.0]
    >>> [round(v, 2) for v in out.GetArray("Texel Density").GetRange()]
    [256.0, 256.0]
    """


class DecimateTextured(Algorithm, entry="decimate"):
    """With texture coordinates it needs PyMeshLab (``pip install 'pvtexmap[meshlab]'``).
    The new points and cells get no ``GlobalIds``."""


__all__ = made(globals())
