"""Frames and samples: tangents, normals, welding, texture colours, normal maps."""

from __future__ import annotations

from ._base import Algorithm, made


class ComputeTangents(Algorithm, entry="tangents"):
    """Unlike ``vtkPolyDataTangents`` the tangents are the MikkTSpace basis that normal
    maps are baked against: orthogonal to the normal, with a handedness, and split at
    mirror lines.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import ComputeTangents
    >>> alg = ComputeTangents()
    >>> alg.SetInputData(pv.Sphere().texmap.spherical())
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetPointData().GetTangents().GetName()
    'Tangents'
    """


class ComputeNormals(Algorithm, entry="normals"):
    """Unlike ``vtkPolyDataNormals`` on a mesh split at UV seams, the copies of a split
    point get one normal, so the seam does not show in the shading."""


class SampleTexture(Algorithm, entry="sample"):
    """Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import SampleTexture
    >>> from pvtexmap.textures import checker
    >>> alg = SampleTexture()
    >>> alg.SetInputData(pv.Sphere().texmap.spherical())
    >>> alg.SetTexture(checker(64, 32))
    >>> alg.SetMethod("nearest")
    >>> alg.Update()
    True
    >>> alg.GetOutput().GetPointData().GetScalars().GetName()
    'Texture Colors'
    """


__all__ = made(globals())  # and WeldPoints, ApplyNormalMap
