"""Texture sampling: a 1-D, 2-D or 3-D texture looked up at texture coordinates.

Conventions (:doc:`/conventions`): texture space is normalized with v up and
image row 0 at the top. Texel centres sit where a GPU puts them: the continuous
pixel coordinates of ``(u, v)`` are ``x = u*W - 0.5``, ``y = (1 - v)*H - 0.5``
(texel ``(row, col)`` is centred on ``x = col``, ``y = row``), and nearest
sampling picks texel ``(floor((1 - v)*H), floor(u*W))``. A 3-D texture is a
stack of ``D`` such images, ``w`` running along the stack as u runs along a
row: slice ``k`` is centred on ``w = (k + 0.5)/D`` (w = 0 is the first slice's
outer face, 1 the last's). A 1-D texture is one row, looked up at u alone.
Texel indices outside the texture are wrapped: ``repeat`` (modulo), ``clamp``
(edge texel) or ``mirror`` (reflected with period 2W, like
``GL_MIRRORED_REPEAT``). With ``units="pixels"`` the coordinates are in texels
(``u*W``, ``v*H``, ``w*D``): texel ``(row, col)`` is centred on
``(col + 0.5, H - row - 0.5)``.

The functions here take arrays: ``(H, W, C)`` pixels, row 0 at the top, and
``(D, H, W, C)`` volumes. Files, ``pyvista.Texture``, ``vtkImageData``, colour
maps and lookup tables become such arrays at the data boundary,
:func:`pvtexmap.imagedata.read_image`, :func:`pvtexmap.imagedata.read_texture_1d`
and :func:`pvtexmap.volume.read_volume`.
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _kernels
from ._checks import OPTION, OptionError, OptionTypeError, as_choice, as_image, as_uv
from .names import METHOD_ALIASES, METHODS, UNITS, WRAPS
from .series import TextureSeries

# how far (in texels) a point may lie outside a world-space volume and still count as
# inside: rounding of points that sit on its faces
INSIDE_TOLERANCE = 1e-9


class SamplingWarning(UserWarning):
    """Points that lie outside a world-space volume: they got the edge value
    (``wrap="clamp"``) or the ``fill`` value; the message says how many."""


def full_scale(dtype):
    """The value that means full intensity: 255, 65535, or 1.0 for float images.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.sampling import full_scale
    >>> full_scale(np.uint8), full_scale(np.uint16), full_scale(np.float32)
    (255.0, 65535.0, 1.0)
    """
    dtype = np.dtype(dtype)
    return float(np.iinfo(dtype).max) if dtype.kind == "u" else 1.0


def as_coordinates(coords, name="texture coordinates"):
    """Texture coordinates of 1, 2 or 3 components as a C-ordered ``(N, K)`` float array.

    Parameters
    ----------
    coords : (N,) or (N, K) array_like
        u; u, v; or u, v, w per row (an (N,) array is u).
    name : str, optional
        What to call them in error messages.

    Returns
    -------
    (N, K) float32 or float64 array, K in 1..3

    Examples
    --------
    >>> from pvtexmap.sampling import as_coordinates
    >>> as_coordinates([0.25, 0.5]).shape
    (2, 1)
    """
    arr = np.asarray(coords)
    if arr.dtype.kind not in "fiu":
        raise OptionTypeError(f"{name} must be numbers, got dtype {arr.dtype}")
    if arr.dtype not in (np.float32, np.float64):
        arr = arr.astype(np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or not 1 <= arr.shape[1] <= 3:
        raise OptionError(
            f"{name} must have shape (N, 1), (N, 2) or (N, 3): u, v and w of a 1-D, 2-D or "
            f"3-D texture, got shape {arr.shape}; keep the first components "
            "(coords[:, :3]) or map the mesh again")
    return np.ascontiguousarray(arr)


def as_texture(texture, dims, name="texture"):
    """A texture for ``dims``-component coordinates as checked ``(D, H, W, C)`` texels.

    Parameters
    ----------
    texture : array_like
        For ``dims`` 1, a 1-D texture: ``(N,)``, ``(N, C)`` or ``(1, N, C)``; for 2, an
        ``(H, W[, C])`` image, row 0 at the top; for 3, a ``(D, H, W[, C])`` stack of
        such images, slice 0 at w = 0. uint8, uint16 or float values, 1 to 4 channels.
    dims : {1, 2, 3}
        The number of components of the texture coordinates it is sampled at.
    name : str, optional
        What to call it in error messages.

    Returns
    -------
    (D, H, W, C) numpy.ndarray
        C-contiguous (no copy when it already is); D = 1 for a 2-D image, D = H = 1
        for a 1-D texture.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.sampling import as_texture
    >>> as_texture(np.zeros(5), 1).shape, as_texture(np.zeros((4, 6, 3)), 2).shape
    ((1, 1, 5, 1), (1, 4, 6, 3))
    """
    if isinstance(texture, (np.ndarray, list, tuple)):
        arr = np.asarray(texture)
        given = {1: arr.ndim in (1, 2) or (arr.ndim == 3 and arr.shape[0] == 1),
                 2: arr.ndim in (2, 3), 3: arr.ndim in (3, 4)}[dims]
        if not given:
            kind = ("3-D texture (volume)" if arr.ndim == 4 else
                    "1-D texture" if arr.ndim == 1 else "2-D image")
            coords = {1: "1-component (u)", 2: "2-component (u, v)", 3: "3-component (u, v, w)"}
            fix = {1: "give a 1-D texture: (N,), (N, C) or an image of height 1",
                   2: "give an (H, W[, C]) image, or texture coordinates that fit the texture",
                   3: "give a (D, H, W[, C]) volume, or 2-component texture coordinates "
                      "for an image"}[dims]
            raise OptionError(f"{OPTION} of shape {arr.shape} is a {kind}, but the texture "
                              f"coordinates are {coords[dims]}; {fix}", name)
        if dims == 1:
            arr = arr.reshape(1, -1, 1) if arr.ndim == 1 else arr[None] if arr.ndim == 2 else arr
        if dims == 3 and arr.ndim == 3:
            arr = arr[..., None]
        if dims < 3:
            pixels = as_image(arr, name)
            return pixels[None]
        if not 1 <= arr.shape[3] <= 4:
            raise OptionError(f"{OPTION} must have shape (D, H, W) or (D, H, W, C) with 1 to 4 "
                              f"channels, got {arr.shape}", name)
        if 0 in arr.shape:
            raise OptionError(f"{OPTION} is empty (shape {arr.shape}); it needs at least one "
                              "texel", name)
        depth, height, width, channels = arr.shape
        return as_image(arr.reshape(depth * height, width, channels), name).reshape(arr.shape)
    return as_image(texture, name)  # says what a texture must be


def _method(method):
    """A filter's name (``METHODS``), its aliases (``"trilinear"``, ...) accepted."""
    return as_choice(METHOD_ALIASES.get(method, method) if isinstance(method, str) else method,
                     "method", METHODS)


def sample_texture(texture, uv, *, method="bilinear", wrap="repeat", units="normalized",
                   time=None):
    """Look a 1-D, 2-D or 3-D texture (or an animated one) up at texture coordinates.

    Parameters
    ----------
    texture : array
        What ``uv`` has the components of: for 2-component ``uv`` an ``(H, W)`` or
        ``(H, W, C)`` image, row 0 at the top
        (:func:`pvtexmap.imagedata.read_image` reads files, ``pyvista.Texture`` and
        ``vtkImageData`` into one); for 1-component ``uv`` a 1-D texture, ``(N,)``,
        ``(N, C)`` or ``(1, N, C)`` (:func:`pvtexmap.imagedata.read_texture_1d` makes
        one of a colour map or lookup table); for 3-component ``uv`` a
        ``(D, H, W[, C])`` volume, a stack of D images, slice 0 at w = 0. uint8,
        uint16 or float values, 1 to 4 channels. Or a
        :class:`pvtexmap.textures.TextureSeries` of such textures, with ``time``.
    uv : (N, 2), (N, 1), (N,) or (N, 3) float array
        Texture coordinates (u, v up, w along the slices). Values outside [0, 1] are
        wrapped by ``wrap``.
    method : {"bilinear", "nearest", "bicubic"}, default: "bilinear"
        ``nearest`` takes the texel containing the point (the "multiply
        and truncate"); ``bilinear`` the weighted average of the texels
        around it (linear along a 1-D texture, trilinear in a volume: 2, 4 or 8
        texels); ``bicubic`` Catmull-Rom (Keys, a = -0.5) along each axis over 4,
        4 x 4 or 4 x 4 x 4 texels, which can overshoot the texture's values near
        edges. ``"linear"``, ``"trilinear"``, ``"cubic"`` and ``"tricubic"`` name the
        same filters.
    wrap : {"repeat", "clamp", "mirror"}, default: "repeat"
        How texels outside the texture are found: the texture tiles, its edge
        texels extend, or it is mirrored every other tile.
    units : {"normalized", "pixels"}, default: "normalized"
        ``uv`` in [0, 1] over the texture, or in texels (``u * W``, ``v * H``,
        ``w * D``: texel ``(row, col)`` is centred on ``(col + 0.5, H - row - 0.5)``).
    time : float, optional
        For an animated texture: the time to sample it at, within its frames'
        times. The samples of the frames around it are blended with the
        series' weights (:meth:`~pvtexmap.textures.TextureSeries.weights`),
        which equals sampling the blended frame, unrounded.

    Returns
    -------
    (N, C) float64 array
        The filtered values in the texture's own units (0..255 for uint8,
        0..65535 for uint16, as stored for float), not clamped.

    Raises
    ------
    ValueError
        For NaN or infinite texture coordinates, coordinates of 4 or more
        components, a texture that does not fit the number of components (a
        volume at 2-component coordinates, an image of height > 1 at
        1-component ones, ...), an unknown ``method``, ``wrap`` or ``units``, or
        an empty texture or one with NaN values.
    TypeError
        For a texture that is not an array of uint8, uint16 or float.

    Examples
    --------
    A 2 x 2 image: the texel centres return the texels, the centre of the image
    the mean of all four.

    >>> import numpy as np
    >>> from pvtexmap import sample_texture
    >>> image = np.array([[0, 100], [200, 255]], dtype=np.uint8)  # row 0 on top
    >>> sample_texture(image, [[0.25, 0.75], [0.75, 0.25], [0.5, 0.5]])
    array([[  0.  ],
           [255.  ],
           [138.75]])
    >>> sample_texture(image, [[0.9, 0.9]], method="nearest")
    array([[100.]])

    A 1-D texture of four values, at u and in texels; and a 2 x 2 x 2 volume at
    its centre:

    >>> sample_texture([0.0, 10.0, 20.0, 30.0], [0.125, 0.5], method="linear")
    array([[ 0.],
           [15.]])
    >>> sample_texture([0.0, 10.0, 20.0, 30.0], [2.5], units="pixels")
    array([[20.]])
    >>> volume = np.arange(8.0).reshape(2, 2, 2)
    >>> sample_texture(volume, [[0.5, 0.5, 0.5]], method="trilinear")
    array([[3.5]])
    """
    coords = as_coordinates(uv)
    if isinstance(texture, TextureSeries):  # the series refuses a time of None
        return sum(weight * filter_texels(as_texture(texture.frames[frame], coords.shape[1]),
                                          coords, method=method, wrap=wrap, units=units)
                   for frame, weight in texture.weights(time))
    still_texture(time)
    return filter_texels(as_texture(texture, coords.shape[1]), coords, method=method,
                         wrap=wrap, units=units)


def still_texture(time, what="texture"):
    """Refuse a ``time`` for a texture without frames (``what``: what to call it)."""
    if time is not None:
        raise OptionError(f"{OPTION} is for an animated texture (a "
                          f"pvtexmap.textures.TextureSeries); this {what} has no frames", "time")


def filter_pixels(pixels, uv, *, method, wrap):
    """:func:`sample_texture` of pixels :func:`pvtexmap._checks.as_image` has checked."""
    return filter_texels(pixels[None], as_uv(uv, check_finite=False), method=method, wrap=wrap)


def filter_texels(texels, coords, *, method, wrap, units="normalized"):
    """:func:`sample_texture` of ``(D, H, W, C)`` texels :func:`as_texture` has checked
    at ``(N, K)`` coordinates, K the texels' dimensions."""
    method, wrap = _method(method), as_choice(wrap, "wrap", WRAPS)
    units = as_choice(units, "units", UNITS)
    coords = np.ascontiguousarray(coords, dtype=np.float64)
    if units == "pixels":  # x = s - 0.5 either way: s = u * W
        coords = coords / np.array(texels.shape[2::-1][:coords.shape[1]], np.float64)
    out = np.empty((coords.shape[0], texels.shape[3]), dtype=np.float64)
    # NaN rows are counted by the kernel, which reads them anyway
    bad = _kernels.sample_texels(texels, coords, _kernels.Filter[method], _kernels.Wrap[wrap],
                                 out)
    if bad:
        raise ValueError(
            f"uv has {bad} row(s) with NaN or infinite texture coordinates; "
            "repair the texture coordinates (for example map the mesh again)"
        )
    return out


def as_grid(origin, spacing, direction):
    """A world-space volume's placement, checked: ``(origin, spacing, direction)`` as
    float64 (3,), (3,) and (3, 3) arrays (``direction`` None: the identity)."""
    origin = np.asarray(origin, np.float64)
    spacing = np.asarray(spacing, np.float64)
    direction = np.eye(3) if direction is None else np.asarray(direction, np.float64)
    for value, label, shape in ((origin, "origin", (3,)), (spacing, "spacing", (3,)),
                                (direction, "direction", (3, 3))):
        if value.shape != shape or not np.isfinite(value).all():
            raise OptionError(f"the volume's {label} must be {shape} finite numbers, got "
                              f"{value.tolist()}")
    if (spacing == 0).any():
        raise OptionError(f"the volume's spacing must not be 0 along an axis, got "
                          f"{spacing.tolist()}")
    if abs(np.linalg.det(direction)) < 1e-12:
        raise OptionError("the volume's direction matrix is singular; give a rotation")
    return origin, spacing, direction


def world_coordinates(points, shape, *, origin=(0.0, 0.0, 0.0), spacing=(1.0, 1.0, 1.0),
                      direction=None, cells=False):
    """3-D texture coordinates of world points in a volume placed as a ``vtkImageData``.

    Parameters
    ----------
    points : (N, 3) float array
        World positions.
    shape : (D, H, W)
        The volume's values per axis (z, y, x), as :func:`sample_volume` takes them.
    origin, spacing : (3,) float
        Where value ``(i, j, k)`` (x index first) sits:
        ``origin + direction @ ((i, j, k) * spacing)``.
    direction : (3, 3) float array, optional
        The axes' directions (columns), VTK's direction matrix; the identity by default.
    cells : bool, optional
        The values are cell data: value ``(i, j, k)`` sits at its cell's centre, half a
        spacing further along each axis of more than one point.

    Returns
    -------
    coords : (N, 3) float64 array
        (u, v, w) in the stack of images the volume is to :func:`sample_texture`
        (its row ``j = 0`` on top: ``v = 1 - (j + 0.5) / H``).
    inside : (N,) bool array
        Whether each point lies within the volume's values (the points' box for
        point data, the cells' for cell data).

    Examples
    --------
    >>> from pvtexmap.sampling import world_coordinates
    >>> coords, inside = world_coordinates([[1.0, 0.0, 0.0], [9.0, 0.0, 0.0]], (1, 1, 3))
    >>> coords[:, 0].round(4).tolist(), inside.tolist()
    ([0.5, 3.1667], [True, False])
    """
    points = np.asarray(points, np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise OptionError(f"points must have shape (N, 3), got {points.shape}")
    if not np.isfinite(points).all():
        bad = int(np.count_nonzero(~np.isfinite(points).all(axis=1)))
        raise OptionError(f"{bad} point(s) have NaN or infinite coordinates; repair them first "
                          "(for example with mesh.clean())")
    origin, spacing, direction = as_grid(origin, spacing, direction)
    counts = np.array(shape[::-1], np.float64)  # values along x, y, z
    # p = origin + direction @ (index * spacing), and (u, v, w) = (index + shift + 0.5) /
    # counts with v turned (row j = 0 on top): one affine map, index -> coords
    shift = -0.5 * (counts > 1) if cells else np.zeros(3)  # a cell's centre: half a spacing in
    turn = np.array([1.0, -1.0, 1.0])
    linear = np.linalg.inv(direction).T / (spacing * counts) * turn
    offset = (shift + 0.5) / counts * turn + [0.0, 1.0, 0.0]
    coords = (points - origin) @ linear + offset
    # inside: index + shift in [low, high], mapped the same way (and tolerated by a
    # fraction of a texel)
    low = -0.5 * (counts > 1) if cells else np.zeros(3)
    high = counts - 1 - low
    ends = np.sort(np.stack([(low + 0.5) / counts, (high + 0.5) / counts]) * turn
                   + [0.0, 1.0, 0.0], axis=0)
    slack = INSIDE_TOLERANCE / counts
    inside = ((coords >= ends[0] - slack) & (coords <= ends[1] + slack)).all(axis=1)
    return coords, inside


def sample_volume(volume, points, *, origin=(0.0, 0.0, 0.0), spacing=(1.0, 1.0, 1.0),
                  direction=None, cells=False, method="bilinear", wrap="clamp", fill=None):
    """A world-space volume sampled at world points, as ``vtkProbeFilter`` probes it.

    Parameters
    ----------
    volume : (D, H, W) or (D, H, W, C) array
        The values, x fastest as a ``vtkImageData`` stores them: ``volume[k, j, i]`` sits
        at ``origin + direction @ ((i, j, k) * spacing)``
        (:func:`pvtexmap.volume.read_volume` reads a ``vtkImageData`` into one).
    points : (N, 3) float array
        World positions.
    origin, spacing, direction, cells
        The volume's placement, as for :func:`world_coordinates`.
    method : {"bilinear", "nearest", "bicubic"}, default: "bilinear"
        Trilinear (``"trilinear"`` too), nearest, or tricubic (Catmull-Rom per axis,
        ``"tricubic"``), as :func:`sample_texture` filters.
    wrap : {"clamp", "repeat", "mirror"}, default: "clamp"
        Points outside the volume take the nearest edge value, or the volume tiles
        space (mirrored every other tile).
    fill : float, optional
        Instead of ``wrap``: the value (every channel) of points outside the volume.

    Returns
    -------
    (N, C) float64 array
        The filtered values (not clamped).

    Warns
    -----
    SamplingWarning
        With ``wrap="clamp"`` or ``fill``: how many points lie outside the volume.

    Examples
    --------
    A field linear in x on 3 points spaced 2 apart, sampled half-way and outside:

    >>> import warnings
    >>> import numpy as np
    >>> from pvtexmap.sampling import sample_volume
    >>> volume = np.array([0.0, 2.0, 4.0]).reshape(1, 1, 3)
    >>> sample_volume(volume, [[1.0, 0, 0], [3.0, 0, 0]], spacing=(2, 1, 1)).ravel().tolist()
    [1.0, 3.0]
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     values = sample_volume(volume, [[9.0, 0, 0]], spacing=(2, 1, 1), fill=-1.0)
    >>> values.tolist(), str(caught[0].message).split(" and")[0]
    ([[-1.0]], '1 of 1 point(s) lie outside the volume')
    """
    texels = as_texture(volume, 3, "volume")
    coords, inside = world_coordinates(points, texels.shape[:3], origin=origin,
                                       spacing=spacing, direction=direction, cells=cells)
    wrap = as_choice(wrap, "wrap", WRAPS)
    if fill is not None:
        fill = float(fill)
        if not np.isfinite(fill):
            raise OptionError(f"{OPTION} must be a finite number, got {fill!r}", "fill")
    values = filter_texels(texels, coords, method=method, wrap="clamp" if fill is not None
                           else wrap)
    outside = int(np.count_nonzero(~inside))
    if outside and (fill is not None or wrap == "clamp"):
        values[~inside] = values[~inside] if fill is None else fill
        how = "the edge values" if fill is None else f"the fill value {fill:g}"
        warnings.warn(SamplingWarning(
            f"{outside} of {inside.size} point(s) lie outside the volume and got {how}; "
            "check that the mesh and the volume overlap (their bounds)"), stacklevel=2)
    return values


def scalar_values(values, *, component=None):
    """Scalars as one float64 value per row: a vector's magnitude, or its ``component``.

    Parameters
    ----------
    values : (N,) or (N, K) array
    component : int, optional
        The component of a vector to use; its magnitude by default.

    Returns
    -------
    (N,) float64 array, finite

    Examples
    --------
    >>> from pvtexmap.sampling import scalar_values
    >>> scalar_values([[3.0, 4.0]]).tolist(), scalar_values([[3.0, 4.0]], component=1).tolist()
    ([5.0], [4.0])
    """
    values = np.asarray(values)
    if values.dtype.kind not in "fiub":
        raise OptionTypeError(f"the scalars must be numbers, got dtype {values.dtype}")
    values = values.astype(np.float64)
    if values.ndim == 2 and values.shape[1] == 1:
        values = values[:, 0]
    if values.ndim == 2:
        if component is None:
            values = np.linalg.norm(values, axis=1)
        else:
            if not isinstance(component, (int, np.integer)) or not \
                    0 <= component < values.shape[1]:
                raise OptionError(f"{OPTION} must be an int in 0..{values.shape[1] - 1}, one "
                                  f"of the vector's components, got {component!r}", "component")
            values = values[:, component]
    elif component not in (None, 0):
        raise OptionError(f"{OPTION} picks a vector's component, but the scalars have one; "
                          "leave it out", "component")
    if values.ndim != 1:
        raise OptionError(f"the scalars must have shape (N,) or (N, K), got {values.shape}")
    if not np.isfinite(values).all():
        raise OptionError("the scalars have NaN or infinite values; replace them first")
    return values


def scalar_coordinates(values, *, clim=None, log=False, component=None):
    """A scalar as 1-D texture coordinates: u in [0, 1] from ``clim``'s low to high end.

    Parameters
    ----------
    values : (N,) or (N, K) float array
        The scalars, or vectors (their magnitude, or one ``component``: see
        :func:`scalar_values`).
    clim : (float, float), optional
        The values that get u = 0 and u = 1 (values beyond are clamped); the values'
        range by default.
    log : bool, optional
        Scale logarithmically: u = (log(x) - log(low)) / (log(high) - log(low)); the
        values (and ``clim``) must be positive.
    component : int, optional
        The component of a vector to use; its magnitude by default.

    Returns
    -------
    (N,) float64 array
        u; 0 everywhere when the range is empty (every value equal).

    Examples
    --------
    >>> from pvtexmap.sampling import scalar_coordinates
    >>> scalar_coordinates([1.0, 2.0, 3.0]).tolist()
    [0.0, 0.5, 1.0]
    >>> scalar_coordinates([1.0, 10.0, 100.0], log=True).tolist()
    [0.0, 0.5, 1.0]
    >>> scalar_coordinates([[3.0, 4.0], [0.0, 0.0]], clim=(0, 10)).tolist()
    [0.5, 0.0]
    """
    values = scalar_values(values, component=component)
    if clim is None:
        low, high = (values.min(), values.max()) if values.size else (0.0, 1.0)
    else:
        try:
            low, high = (float(c) for c in clim)
        except (TypeError, ValueError):
            raise OptionError(f"{OPTION} must be two numbers (low, high), got {clim!r}",
                              "clim") from None
        if not (np.isfinite(low) and np.isfinite(high) and high >= low):
            raise OptionError(f"{OPTION} must be (low, high) with low <= high, got {clim!r}",
                              "clim")
    if log:
        if low <= 0 or (values <= 0).any():
            raise OptionError(f"{OPTION} scales positive values, but the scalars (or clim) "
                              "reach 0 or below; give a positive clim or leave log out", "log")
        values = np.log(np.maximum(values, low))
        low, high = np.log(low), np.log(high)
    if not high > low:
        return np.zeros_like(values)
    return np.clip((values - low) / (high - low), 0.0, 1.0)


def solid_coordinates(points, *, bounds=None, origin=None, point_u=None, point_v=None,
                      point_w=None):
    """3-D texture coordinates of points in a box: object space mapped into [0, 1]^3.

    Parameters
    ----------
    points : (N, 3) float array
    bounds : (xmin, xmax, ymin, ymax, zmin, zmax), optional
        The box (VTK's order): its min corner gets (0, 0, 0), its max corner (1, 1, 1);
        the points' bounding box by default. An axis without extent gets 0.5.
    origin, point_u, point_v, point_w : (3,) float, optional
        Instead of ``bounds``: the points that get (0, 0, 0), (1, 0, 0), (0, 1, 0) and
        (0, 0, 1) (any parallelepiped, as ``planar``'s origin and points).

    Returns
    -------
    (N, 3) float64 array
        (u, v, w).

    Examples
    --------
    >>> from pvtexmap.sampling import solid_coordinates
    >>> solid_coordinates([[-0.5, -0.5, -0.5], [0.5, 0.0, 0.5]],
    ...                   bounds=(-0.5, 0.5, -0.5, 0.5, -0.5, 0.5)).tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.5, 1.0]]
    """
    points = np.asarray(points, np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or not np.isfinite(points).all():
        raise OptionError("points must be finite (N, 3) coordinates; repair them first "
                          "(for example with mesh.clean())")
    axes = (origin, point_u, point_v, point_w)
    if any(a is not None for a in axes):
        if bounds is not None or any(a is None for a in axes):
            raise OptionError(f"give either {OPTION}, or origin, point_u, point_v and point_w "
                              "all four", "bounds")
        origin, *ends = (np.asarray(a, np.float64) for a in axes)
        if any(a.shape != (3,) or not np.isfinite(a).all() for a in (origin, *ends)):
            raise OptionError(f"{OPTION} must be finite 3-vectors",
                              ("origin", "point_u", "point_v", "point_w"))
        frame = np.stack([end - origin for end in ends], axis=1)  # columns: the box's edges
        if abs(np.linalg.det(frame)) <= 1e-12 * np.abs(frame).max() ** 3:
            raise OptionError(f"{OPTION} lie in one plane; give points that span a box",
                              ("origin", "point_u", "point_v", "point_w"))
        return np.linalg.solve(frame, (points - origin).T).T
    if bounds is None:
        low, high = points.min(axis=0), points.max(axis=0)
    else:
        box = np.asarray(bounds, np.float64)
        if box.shape != (6,) or not np.isfinite(box).all() or (box[1::2] < box[::2]).any():
            raise OptionError(f"{OPTION} must be (xmin, xmax, ymin, ymax, zmin, zmax) with each "
                              f"min <= max, got {bounds!r}", "bounds")
        low, high = box[::2], box[1::2]
    extent = high - low
    flat = extent == 0
    coords = (points - low) / np.where(flat, 1.0, extent)
    coords[:, flat] = 0.5
    return coords


def to_image_dtype(values, dtype):
    """Samples clamped to the image's range and stored in its dtype.

    Parameters
    ----------
    values : (N, C) float array
        Output of :func:`sample_texture`.
    dtype : numpy.dtype
        The image's dtype. Integer images are clamped to their full range and
        rounded; float images are clamped to [0, 1].

    Returns
    -------
    (N, C) array of ``dtype``

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.sampling import to_image_dtype
    >>> to_image_dtype(np.array([[-3.2, 127.5, 260.0]]), np.uint8)
    array([[  0, 128, 255]], dtype=uint8)
    """
    dtype = np.dtype(dtype)
    out = np.clip(values, 0.0, full_scale(dtype))
    if dtype.kind == "u":
        np.rint(out, out=out)
    return out.astype(dtype)
