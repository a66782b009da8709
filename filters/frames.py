"""Frames and samples: tangents, normals, welding, texture colours, normal maps."""

from __future__ import annotations

from ._base import Algorithm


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


class WeldPoints(Algorithm, entry="weld"):
    """Under MPI a point that pieces share stays one point in each of them (ghost cells
    and their marks pass through)."""


class SampleTexture(Algorithm, entry="sample"):
    """Call ``Modified()`` after changing an image in place.

    Examples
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


class ApplyNormalMap(Algorithm, entry="apply_normal_map"):
    """Call ``Modified()`` after changing an image in place."""
