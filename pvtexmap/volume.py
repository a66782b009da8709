"""The data boundary for volumes: a 3-D ``vtkImageData`` as the arrays the sampler takes.

:func:`read_volume` turns a ``pyvista.ImageData`` or ``vtkImageData`` with
more than one slice into a :class:`Volume`: its values (a view of VTK's
array, x fastest) and where they sit in the world (origin, spacing, direction
matrix, point or cell data), which :func:`pvtexmap.sampling.sample_volume`
takes. Only numpy and vtkmodules are imported here (no pyvista).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkObjectBase
from vtkmodules.vtkCommonDataModel import vtkImageData

from ._checks import OptionError, OptionTypeError

# what the sampler filters as stored; other numbers become float64 (a CT's int16)
_STORED = (np.uint8, np.uint16, np.float32, np.float64)


class Volume(NamedTuple):
    """A world-space volume, as :func:`pvtexmap.sampling.sample_volume` takes it.

    ``values`` is (D, H, W, C), ``values[k, j, i]`` at
    ``origin + direction @ ((i, j, k) * spacing)`` (half a spacing further in for
    cell data, ``cells``); ``name`` is the array's name.
    """

    values: np.ndarray
    origin: np.ndarray
    spacing: np.ndarray
    direction: np.ndarray
    cells: bool
    name: str

    def placement(self):
        """The keywords of :func:`pvtexmap.sampling.sample_volume` that place it."""
        return {"origin": self.origin, "spacing": self.spacing, "direction": self.direction,
                "cells": self.cells}


def is_volume(data):
    """Whether ``data`` is a ``vtkImageData`` of more than one slice (a 3-D texture in
    world space) rather than an image."""
    return isinstance(data, vtkImageData) and data.GetDimensions()[2] > 1


def read_volume(data, *, array=None, name="volume"):
    """The values of a 3-D ``vtkImageData`` and their placement in the world.

    Parameters
    ----------
    data : pyvista.ImageData or vtkImageData
        The volume: point or cell data, with its origin, spacing and direction
        matrix.
    array : str, optional
        The point or cell array to read (point data first); the active point
        scalars, else the active cell scalars, by default.
    name : str, optional
        What to call the volume in error messages.

    Returns
    -------
    Volume
        uint8, uint16, float32 and float64 values as stored (a view); other numbers
        as float64.

    Raises
    ------
    ValueError
        An empty volume, one without the array, or without scalars.
    TypeError
        Not a ``vtkImageData``.

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.volume import read_volume
    >>> grid = pv.ImageData(dimensions=(4, 3, 2), spacing=(0.5, 1, 2), origin=(1, 0, 0))
    >>> grid.point_data["x"] = grid.points[:, 0]
    >>> volume = read_volume(grid)
    >>> volume.values.shape, volume.values[0, 0, :, 0].tolist(), volume.cells
    ((2, 3, 4, 1), [1.0, 1.5, 2.0, 2.5], False)
    """
    if not isinstance(data, vtkImageData):
        kind = type(data).__name__
        raise OptionTypeError(f"{name} must be a pyvista.ImageData or vtkImageData, got {kind}"
                              + ("" if isinstance(data, vtkObjectBase) else
                                 "; a (D, H, W[, C]) array is sampled at 3-component texture "
                                 "coordinates instead (mesh.texmap.solid() makes them)"))
    width, height, depth = data.GetDimensions()
    if data.GetNumberOfPoints() == 0 or 0 in (width, height, depth):
        raise OptionError(f"{name} is empty (a vtkImageData with no points); give it "
                          "dimensions and values")
    point_data, cell_data = data.GetPointData(), data.GetCellData()
    if array is None:
        values, cells = point_data.GetScalars(), False
        if values is None:
            values, cells = cell_data.GetScalars(), True
        if values is None:
            raise OptionError(f"{name} has no active point or cell scalars; name the array "
                              f"to use (its arrays: {_names(data)})")
    else:
        values, cells = point_data.GetArray(array), False
        if values is None:
            values, cells = cell_data.GetArray(array), True
        if values is None:
            raise OptionError(f"{name} has no point or cell array {array!r}; its arrays: "
                              f"{_names(data)}")
    counts = [max(n - 1, 1) if cells else n for n in (width, height, depth)]
    label = values.GetName() or "values"
    values = vtk_to_numpy(values)
    if values.dtype.kind not in "fiub":
        raise OptionTypeError(f"{name} holds {values.dtype} values; only numbers are sampled")
    if values.dtype not in _STORED:
        values = values.astype(np.float64)
    values = values.reshape(counts[2], counts[1], counts[0], -1)
    direction = np.array([[data.GetDirectionMatrix().GetElement(r, c) for c in range(3)]
                          for r in range(3)])
    return Volume(values, np.array(data.GetOrigin()), np.array(data.GetSpacing()), direction,
                  cells, label)


def _names(data):
    names = []
    for attributes in (data.GetPointData(), data.GetCellData()):
        names += [attributes.GetArrayName(i) for i in range(attributes.GetNumberOfArrays())]
    return names
