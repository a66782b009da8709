"""Animated textures: the frames of a texture (images or volumes) at increasing times.

A :class:`TextureSeries` is the fourth dimension of a texture: time. Each
frame is a texture as the sampler takes it (an ``(H, W[, C])`` image, a
``(D, H, W[, C])`` volume, a 1-D texture), every frame of the same shape and
dtype; the series gives the frame at any time within its span, blended
linearly between the two frames around it or taken from the nearest one.
Files become a series at the data boundary
(:func:`pvtexmap.imagedata.read_series`); this module is numpy only.
"""

from __future__ import annotations

import numpy as np

from ._checks import IMAGE_DTYPES, OPTION, OptionError, OptionTypeError, as_choice
from .names import TIME_METHODS


class TextureSeries:
    """Frames of a texture at increasing times: an animated image or volume.

    Parameters
    ----------
    frames : sequence of arrays, or (T, ...) array
        The frames, each an image ``(H, W[, C])``, a volume
        ``(D, H, W[, C])`` or a 1-D texture, all of one shape and dtype
        (uint8, uint16 or float, finite); or all of them stacked along a
        first axis. A file pattern is read by
        :func:`pvtexmap.imagedata.read_series`.
    times : (T,) array_like of float, optional
        The time of each frame, strictly increasing; ``0, 1, ..., T - 1`` by
        default.
    method : {"linear", "nearest"}, default: "linear"
        Between two frames: blend them by the time's distance to each, or
        take the frame nearest in time (the earlier of two as near).

    Raises
    ------
    ValueError
        No frames, frames of different shapes, NaN in a frame, or times
        that are not finite, one per frame and strictly increasing.
    TypeError
        Frames that are not arrays of uint8, uint16 or float values (a file
        pattern or a list of files: see :func:`pvtexmap.imagedata.read_series`).

    Examples
    --------
    Two 1 x 2 gray frames at t = 0 and t = 2: halfway, their mean.

    >>> import numpy as np
    >>> from pvtexmap.textures import TextureSeries
    >>> frames = np.array([[[0, 100]], [[200, 255]]], dtype=np.uint8)
    >>> series = TextureSeries(frames, times=[0.0, 2.0])
    >>> series.at(1.0).tolist()
    [[100, 178]]
    >>> series.weights(0.5)
    ((0, 0.75), (1, 0.25))
    >>> TextureSeries(frames, times=[0.0, 2.0], method="nearest").at(1.5).tolist()
    [[200, 255]]
    """

    def __init__(self, frames, times=None, *, method="linear"):
        self._frames = _as_frames(frames)
        count = len(self._frames)
        if times is None:
            self._times = np.arange(count, dtype=np.float64)
        else:
            self._times = np.array(times, dtype=np.float64).reshape(-1)
            if len(self._times) != count:
                raise OptionError(f"{OPTION} has {len(self._times)} value(s) for {count} "
                                  "frame(s); give one time per frame", "times")
            if not np.isfinite(self._times).all() or (np.diff(self._times) <= 0).any():
                raise OptionError(f"{OPTION} must be finite and strictly increasing, got "
                                  f"{self._times.tolist()}", "times")
        self._times.flags.writeable = False
        self.method = as_choice(method, "method", TIME_METHODS)

    def __len__(self):
        return len(self._frames)

    def __repr__(self):
        return (f"TextureSeries({len(self)} frames of {self.shape} {self.dtype}, times "
                f"{self._times[0]:g} to {self._times[-1]:g}, method={self.method!r})")

    @property
    def frames(self):
        """(T, ...) array: the frames, stacked (read-only)."""
        return self._frames

    @property
    def times(self):
        """(T,) float64 array: the time of each frame (read-only)."""
        return self._times

    @property
    def shape(self):
        """The shape of one frame."""
        return self._frames.shape[1:]

    @property
    def dtype(self):
        """The frames' dtype."""
        return self._frames.dtype

    def weights(self, time, *, method=None):
        """The frames that make up the texture at ``time``, and their weights.

        Parameters
        ----------
        time : float
            Within the series' times (``times[0] <= time <= times[-1]``).
        method : {"linear", "nearest"}, optional
            The series' own method by default.

        Returns
        -------
        tuple of (int, float)
            One ``(frame, 1.0)`` on a frame's time or with ``"nearest"``, else
            the two frames around ``time`` and their weights, which sum to 1.
            A texture sampled at ``time`` is the same sum of the frames'
            samples (sampling is linear in the texels).

        Raises
        ------
        ValueError
            No time (None), or a time outside the series or not a finite number.
        """
        method = self.method if method is None else as_choice(method, "method", TIME_METHODS)
        time = self._as_time(time)
        times = self._times
        if method == "nearest":
            return ((int(np.argmin(np.abs(times - time))), 1.0),)
        after = int(np.searchsorted(times, time, side="right"))
        if after == len(times) or times[after - 1] == time:
            return ((after - 1, 1.0),)
        fraction = float((time - times[after - 1]) / (times[after] - times[after - 1]))
        return ((after - 1, 1.0 - fraction), (after, fraction))

    def at(self, time, *, method=None):
        """The texture at ``time``: a frame, or the blend of the two around it.

        Parameters
        ----------
        time : float
            Within the series' times.
        method : {"linear", "nearest"}, optional
            The series' own method by default.

        Returns
        -------
        numpy.ndarray
            An array of a frame's shape and dtype (integers rounded), a
            texture wherever one is taken.
        """
        parts = self.weights(time, method=method)
        if len(parts) == 1:
            return self._frames[parts[0][0]].copy()
        (first, a), (second, b) = parts
        blend = a * self._frames[first].astype(np.float64) + b * self._frames[second]
        if self.dtype.kind == "u":
            np.rint(blend, out=blend)
        return blend.astype(self.dtype)

    def _as_time(self, time):
        if time is None:
            raise OptionError(f"an animated texture (a TextureSeries) needs {OPTION}, the time "
                              "to sample it at", "time")
        try:
            value = float(time)
        except (TypeError, ValueError):
            raise OptionTypeError(f"{OPTION} must be a number, got {time!r}", "time") from None
        first, last = self._times[0], self._times[-1]
        if not first <= value <= last:
            raise OptionError(f"{OPTION} {value:g} is outside the series, whose frames run from "
                              f"{first:g} to {last:g}; pass a time in that range", "time")
        return value


def _as_frames(frames):
    """The frames stacked as one read-only (T, ...) array, checked."""
    if isinstance(frames, (str, bytes)) or hasattr(frames, "__fspath__"):
        raise OptionTypeError(f"{OPTION} is the file pattern {str(frames)!r}; read the files "
                              "with pvtexmap.imagedata.read_series(pattern)", "frames")
    if isinstance(frames, np.ndarray):
        stack = frames
    elif isinstance(frames, (list, tuple)):
        if not all(isinstance(frame, np.ndarray) for frame in frames):
            raise OptionTypeError(f"{OPTION} must be arrays; read files, pyvista.Texture and "
                                  "vtkImageData frames with pvtexmap.imagedata.read_series("
                                  "frames)", "frames")
        shapes = {(frame.shape, frame.dtype) for frame in frames}
        if len(shapes) > 1:
            raise OptionError(f"{OPTION} must share one shape and dtype, got "
                              f"{sorted(str(s) + ' ' + str(d) for s, d in shapes)}", "frames")
        stack = np.stack(frames) if frames else np.empty((0, 1))
    else:
        raise OptionTypeError(f"{OPTION} must be a list of arrays or a (T, ...) array, got "
                              f"{type(frames).__name__}", "frames")
    if stack.ndim < 2 or 0 in stack.shape:
        raise OptionError(f"{OPTION} holds no texture (shape {stack.shape}); give at least one "
                          "frame of at least one texel", "frames")
    if stack.dtype == np.float16:
        stack = stack.astype(np.float32)
    if stack.dtype not in IMAGE_DTYPES:
        raise OptionTypeError(f"{OPTION} must hold uint8, uint16 or float values, got "
                              f"{stack.dtype}", "frames")
    if stack.dtype.kind == "f" and not np.isfinite(stack).all():
        raise OptionError(f"{OPTION} hold NaN or infinite values; repair them first", "frames")
    stack = stack.view()
    stack.flags.writeable = False
    return stack
