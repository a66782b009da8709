"""The data boundary for volumes: a 3-D ``vtkImageData`` as the arrays the sampler takes.

:func:`read_volume` turns a ``pyvista.ImageData`` or ``vtkImageData`` with
more than one slice into a :class:`Volume`: its values (a view of VTK's
array, x fastest) and where they sit in the world (origin, spacing, direction
matrix, point or cell data), which :func:`pvtexmap.sampling.sample_volume`
takes; :class:`VolumeSeries` turns volumes at increasing times into an
animated one. Only numpy and vtkmodules are imported here (no pyvista).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkObjectBase
from vtkmodules.vtkCommonDataModel import vtkImageData

from ._checks import OPTION, OptionError, OptionTypeError
from .series import TextureSeries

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


def is_volume(data, *, flat=False):
    """Whether ``data`` is a ``vtkImageData`` of more than one slice (a 3-D texture in
    world space) rather than an image; with ``flat``, any ``vtkImageData`` (where no
    image is meant, as a bake's source: one slice, or none, for :func:`read_volume` to
    refuse)."""
    return isinstance(data, vtkImageData) and (flat or data.GetDimensions()[2] > 1)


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


class VolumeSeries(TextureSeries):
    """An animated volume in world space: volumes at increasing times, in one place.

    A :class:`pvtexmap.textures.TextureSeries` whose frames are the values of
    one array of each volume, and which knows where they sit in the world.
    Every frame keeps its own origin, spacing, direction matrix and point or
    cell data as a ``vtkImageData`` holds them, and they must all be the same
    (a simulation's volumes written at each time step are): the series sits
    where each of its frames sits, so that at a frame's time it is that frame,
    and between two frames each point's value is blended from the two volumes'
    values at that point.

    Parameters
    ----------
    frames : sequence of pyvista.ImageData or vtkImageData
        The volumes, one per frame, of the same dimensions and placement, each
        with the array ``array``.
    times : (T,) array_like of float, optional
        The time of each frame, strictly increasing; ``0, 1, ..., T - 1`` by
        default.
    array : str, optional
        The point or cell array of each volume (point data first); the active
        point, else cell, scalars by default, as :func:`read_volume` reads them.
    method : {"linear", "nearest"}, default: "linear"
        Between two frames: blend them by the time's distance to each, or take
        the frame nearest in time.

    Raises
    ------
    ValueError
        No frames, an empty volume or one without the array, or frames whose
        dimensions, origin, spacing, direction, point or cell data, dtype or
        array name differ; times as :class:`pvtexmap.textures.TextureSeries`
        refuses them.
    TypeError
        A frame that is not a ``vtkImageData``.

    Examples
    --------
    Two 4 x 3 x 2 volumes of a field rising in x, the second twice the first:
    the series halfway is 1.5 times the first.

    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.volume import VolumeSeries
    >>> frames = []
    >>> for scale in (1.0, 2.0):
    ...     grid = pv.ImageData(dimensions=(4, 3, 2), spacing=(0.5, 1, 2), origin=(1, 0, 0))
    ...     grid.point_data["f"] = scale * grid.points[:, 0]
    ...     frames.append(grid)
    >>> series = VolumeSeries(frames, times=[0.0, 10.0])
    >>> series.name, series.shape, series.placement()["spacing"].tolist()
    ('f', (2, 3, 4, 1), [0.5, 1.0, 2.0])
    >>> [(float(volume.values[0, 0, 1, 0]), weight) for volume, weight in series.volumes(5.0)]
    [(1.5, 0.5), (3.0, 0.5)]
    """

    def __init__(self, frames, times=None, *, array=None, method="linear"):
        if isinstance(frames, vtkObjectBase) or not isinstance(frames, (list, tuple)):
            raise OptionTypeError(f"{OPTION} must be a list of pyvista.ImageData or vtkImageData "
                                  f"volumes, one per frame; got {type(frames).__name__}",
                                  "frames")
        if not frames:
            raise OptionError(f"{OPTION} is empty; give at least one volume", "frames")
        volumes = [read_volume(frame, array=array, name=f"frame {index}")
                   for index, frame in enumerate(frames)]
        first = volumes[0]
        for index, volume in enumerate(volumes[1:], 1):
            for what, theirs, ours in (
                    ("dimensions", volume.values.shape, first.values.shape),
                    ("dtype", volume.values.dtype, first.values.dtype),
                    ("origin", volume.origin, first.origin),
                    ("spacing", volume.spacing, first.spacing),
                    ("direction", volume.direction, first.direction),
                    ("point or cell data", volume.cells, first.cells),
                    ("array name", volume.name, first.name)):
                if not np.array_equal(theirs, ours):
                    raise OptionError(
                        f"frame {index} of {OPTION} differs from frame 0 in its {what}: "
                        f"{_shown(theirs)} against {_shown(ours)}; every frame of an "
                        "animated volume must sit in the same place, with the same array",
                        "frames")
        super().__init__([volume.values for volume in volumes], times, method=method)
        self._first = first._replace(values=None)

    def __repr__(self):
        return (f"VolumeSeries({len(self)} volumes of {self.shape} {self.dtype}, array "
                f"{self.name!r}, times {self.times[0]:g} to {self.times[-1]:g}, "
                f"method={self.method!r})")

    @property
    def name(self):
        """The name of the frames' array."""
        return self._first.name

    def placement(self):
        """The keywords of :func:`pvtexmap.sampling.sample_volume` that place every frame."""
        return self._first.placement()

    def volumes(self, time, *, method=None):
        """The volumes that make up the series at ``time``, and their weights.

        Parameters
        ----------
        time : float
            Within the series' times.
        method : {"linear", "nearest"}, optional
            The series' own method by default.

        Returns
        -------
        tuple of (Volume, float)
            The frames of :meth:`~pvtexmap.textures.TextureSeries.weights` as
            :class:`Volume`; the series sampled at a point at ``time`` is the sum
            of their samples there times their weights.

        Raises
        ------
        ValueError
            No time (None), or a time outside the series.
        """
        return tuple((self._first._replace(values=self.frames[frame]), weight)
                     for frame, weight in self.weights(time, method=method))


def _shown(value):
    """A placement's numbers as a message shows them (a matrix row by row)."""
    if not isinstance(value, np.ndarray):
        return str(value)
    return "(" + ", ".join(f"{number:.6g}" for number in value.ravel()) + ")"


def _names(data):
    names = []
    for attributes in (data.GetPointData(), data.GetCellData()):
        names += [attributes.GetArrayName(i) for i in range(attributes.GetNumberOfArrays())]
    return names
