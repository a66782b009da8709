"""The barycentric probe: points located on the surface, texture coordinates found on it."""

from __future__ import annotations

from ._base import Algorithm, made


class LocatePoints(Algorithm, entry="locate"):
    """Like ``vtkProbeFilter`` with the surface as its source: the points to locate go
    to input port 1 (``SetPointsData``/``SetPointsConnection``), and the output has
    one vertex per point, carrying the surface's point arrays at its closest point.
    Under MPI the points are split over the processes too: each process's output has a
    vertex per point of its piece of them, and "Cell Ids" and "Corner Ids" are then the
    cell and point ``GlobalIds`` (where the mesh has them), which name the same cells on
    every process.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import LocatePoints
    >>> alg = LocatePoints()
    >>> alg.SetInputData(pv.Plane().triangulate())
    >>> alg.SetPointsData(pv.PolyData([[0.1, 0.2, 3.0]]))
    >>> alg.Update()
    True
    >>> pv.wrap(alg.GetOutput())["Distance"].tolist()
    [3.0]
    """


class SurfacePointsFromUV(Algorithm, entry="surface_points"):
    """The texture coordinates to find are the active ones of the mesh on input port 1
    (``SetQueriesData``/``SetQueriesConnection``): a ``LocatePoints`` output leads back
    to its closest points. Under MPI the queries are split over the processes too, as in
    ``LocatePoints``, and "Surface Hits" counts the distinct surface points of every piece.

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.filters import SurfacePointsFromUV
    >>> queries = pv.PolyData([[0.0, 0, 0]])
    >>> queries.active_texture_coordinates = np.array([[0.25, 0.75]])
    >>> alg = SurfacePointsFromUV()
    >>> alg.SetInputData(pv.Plane().triangulate())
    >>> alg.SetQueriesData(queries)
    >>> alg.Update()
    True
    >>> [round(x, 6) for x in alg.GetOutput().GetPoint(0)]
    [-0.25, 0.25, 0.0]
    """


__all__ = made(globals())
