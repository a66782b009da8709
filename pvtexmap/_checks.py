"""Argument checks shared by the core functions.

Every public entry point checks its input here and raises a ``ValueError`` or
``TypeError`` that says what was wrong and how to fix it, so no bad input gets
as far as producing NaN.
"""

from __future__ import annotations

import numpy as np

from .names import AXIS_NAMES, advised

OPTION = "{option}"  # where the text of an Advised error names its option


class Advised(Exception):
    """An error whose text names an option or ends with advice, which each front end
    says in its own terms: ``padding must be ...`` in Python, ``--padding must be ...``
    on the command line.

    Raise it as :class:`OptionError` (a ``ValueError``), :class:`OptionTypeError` (a
    ``TypeError``) or :class:`AdvisedImportError`; ``str(error)`` is the Python
    message.

    Parameters
    ----------
    text : str
        The message, with :data:`OPTION` where the option's name goes.
    option : str or tuple of str, optional
        The option (the keyword of the Python API) the message is about, or several,
        said as "a, b and c".
    advice : str, optional
        What to do, as a key of :data:`pvtexmap.names.ADVICE`.

    Examples
    --------
    >>> from pvtexmap._checks import OptionError
    >>> error = OptionError("{option} must be an int, got 2.5", "padding", advice="memory")
    >>> str(error)
    'padding must be an int, got 2.5; pass check_memory=False to go ahead anyway'
    >>> error.said(lambda name: "--" + name, "cli")
    '--padding must be an int, got 2.5; pass --no-check-memory to go ahead anyway'
    """

    def __init__(self, text, option=None, *, advice=None):
        self.text, self.option, self.advice = text, option, advice
        super().__init__(self.said())

    def said(self, spell=str, front_end="python"):
        """The message with the option spelled ``spell(option)`` and the advice of
        ``front_end`` (a key of each :data:`pvtexmap.names.ADVICE` entry)."""
        text = self.text
        if self.option is not None:
            names = [spell(name) for name in ((self.option,) if isinstance(self.option, str)
                                              else self.option)]
            text = text.replace(OPTION, " and ".join(filter(None, (", ".join(names[:-1]),
                                                                   names[-1]))))
        return advised(text, self.advice, front_end)

    def __reduce__(self):  # pickled with its parts, not its message (multiprocessing, MPI)
        return _rebuilt, (type(self), self.text, self.option, self.advice)


def _rebuilt(kind, text, option, advice):
    return kind(text, option, advice=advice)


class OptionError(Advised, ValueError):
    """A bad value of an option: a ``ValueError`` each front end words (see :class:`Advised`)."""


class OptionTypeError(Advised, TypeError):
    """An option of the wrong type: a ``TypeError`` each front end words (see :class:`Advised`)."""


class AdvisedImportError(Advised, ImportError):
    """A missing optional dependency, with the advice to install it (see :class:`Advised`)."""


def _float_rows(values, name, columns):
    """``values`` as an (N, columns) float32 or float64 array (other numbers become float64)."""
    arr = np.asarray(values)
    if arr.dtype.kind not in "fiu":
        raise OptionTypeError(f"{OPTION} must be a numeric (N, {columns}) array, got dtype "
                              f"{arr.dtype}", name)
    if arr.dtype not in (np.float32, np.float64):
        arr = arr.astype(np.float64)
    if arr.ndim != 2 or arr.shape[1] != columns:
        raise OptionError(f"{OPTION} must have shape (N, {columns}), got {arr.shape}", name)
    return np.ascontiguousarray(arr)  # the compiled kernels read C order


def as_points(points, name="points", *, check_finite=True):
    """Return ``points`` as a finite ``(N, 3)`` float array (no copy when possible).

    Parameters
    ----------
    points : (N, 3) array_like
        Point coordinates.
    name : str, optional
        Name used in error messages.
    check_finite : bool, optional
        ``False`` leaves the NaN/inf check to a kernel that checks it anyway
        (and calls this again to raise the message).

    Returns
    -------
    (N, 3) numpy.ndarray
        float32 or float64, whichever ``points`` was (other types become float64).
    """
    arr = _float_rows(points, name, 3)
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is empty; the mesh has no points to map")
    if check_finite and not np.isfinite(arr).all():
        bad = int(np.count_nonzero(~np.isfinite(arr).all(axis=1)))
        raise ValueError(
            f"{name} contains {bad} point(s) with NaN or infinite coordinates; "
            "remove or repair them first (for example with mesh.clean())"
        )
    return arr


def as_triangles(triangles, n_points, *, check_range=True):
    """Return ``triangles`` as a C-ordered ``(M, 3)`` int32 or int64 array of point ids.

    ``check_range=False`` (or ``n_points=None``) leaves the id range to a kernel
    that checks it anyway.
    """
    tri = np.asarray(triangles)
    if tri.dtype.kind not in "iu":
        raise TypeError(f"triangles must be integer point ids, got dtype {tri.dtype}")
    if tri.ndim != 2 or tri.shape[1] != 3:
        raise ValueError(f"triangles must have shape (M, 3), got {tri.shape}")
    if tri.dtype not in (np.int32, np.int64):  # the kernels take these two
        tri = tri.astype(np.int64)
    tri = np.ascontiguousarray(tri)
    if (check_range and n_points is not None and tri.size
            and (tri.min() < 0 or tri.max() >= n_points)):
        raise ValueError(
            f"triangles refer to point ids outside 0..{n_points - 1}; "
            "the connectivity does not match the points"
        )
    return tri


def as_uv(uv, n_points=None, *, check_finite=True):
    """Return ``uv`` as an ``(N, 2)`` float array of texture coordinates (no copy when possible).

    Parameters
    ----------
    uv : (N, 2) array_like
        One (u, v) per row.
    n_points : int, optional
        The number of rows required (one per point of a mesh); any by default.
    check_finite : bool, optional
        ``False`` leaves the NaN/inf check to a kernel that checks it anyway.

    Returns
    -------
    (N, 2) numpy.ndarray
        float32 or float64, whichever ``uv`` was (other types become float64).
    """
    arr = _float_rows(uv, "uv", 2)
    if n_points is not None and arr.shape[0] != n_points:
        raise ValueError(
            f"uv must have shape ({n_points}, 2), one (u, v) per point, got {arr.shape}"
        )
    if check_finite and not np.isfinite(arr).all():
        raise OptionError("texture coordinates contain NaN or infinite values",
                          advice="map_again")
    return arr


_SAMPLE = 4096  # points looked at before all are counted
_UV_RANGE = 16.0  # texture coordinates beyond this on most points are not texture coordinates


def uv_problem(uv):
    """Why ``uv`` cannot be a mesh's texture coordinates, or None.

    A set is degenerate when more than half of its points share one (u, v)
    (an unused set filled with a constant, as some OBJ exporters write) or
    lie beyond +-16 (pixel units or another quantity, not texture
    coordinates). A sample of the points is looked at first, so the check
    costs nothing on a good set.

    Parameters
    ----------
    uv : (N, 2) array

    Returns
    -------
    str or None
        What is wrong, in words.
    """
    uv = np.asarray(uv)
    n = uv.shape[0]
    sample = uv[:: max(1, n // _SAMPLE)]
    if sample.shape[0] < 2:
        return None
    # more than half share a value only if it is the median in both columns
    mode = np.median(sample, axis=0)
    if np.count_nonzero((sample == mode).all(axis=1)) > 0.4 * sample.shape[0]:
        share = np.count_nonzero((uv == mode.astype(uv.dtype)).all(axis=1))
        if share > n / 2:
            return (f"{share} of its {n} points have the same value "
                    f"({mode[0]:g}, {mode[1]:g})")
    if np.count_nonzero((np.abs(sample) > _UV_RANGE).any(axis=1)) > 0.4 * sample.shape[0]:
        outside = np.count_nonzero((np.abs(uv) > _UV_RANGE).any(axis=1))
        if outside > n / 2:
            return (f"{outside} of its {n} points lie outside [-{_UV_RANGE:g}, "
                    f"{_UV_RANGE:g}] (pixel units? divide by the image size)")
    return None


_LOOK_SAMPLES = 1 << 16  # texels looked at to judge whether an image is a normal map


def normal_map_problem(pixels):
    """Why ``pixels`` (H, W, C >= 3) do not look like a tangent-space normal map, or None.

    A normal map is mostly light blue-violet: its normals point out of the
    surface (decoded z > 0, blue above half) and blue is its strongest
    channel. Judged on an evenly spaced subset of at most ``_LOOK_SAMPLES``
    texels.
    """
    step = max(1, int(np.sqrt(pixels.shape[0] * pixels.shape[1] / _LOOK_SAMPLES)))
    full = float(np.iinfo(pixels.dtype).max) if pixels.dtype.kind == "u" else 1.0
    rgb = pixels[::step, ::step, :3].reshape(-1, 3).astype(np.float64) / full
    into_surface = float(np.mean(rgb[:, 2] <= 0.5))
    means = rgb.mean(axis=0)
    if into_surface > 0.5:
        return f"{into_surface:.0%} of its texels decode to normals pointing into the surface"
    if means[2] < means[:2].max():
        return "blue is not its strongest channel"
    return None


def as_vector(vector, name, *, unit=True):
    """Return a finite 3-vector; with ``unit``, a non-zero one, normalized."""
    vec = np.asarray(vector, dtype=np.float64)
    if vec.shape != (3,):
        raise OptionError(f"{OPTION} must be a 3-vector, got shape {vec.shape}", name)
    if not np.isfinite(vec).all():
        raise OptionError(f"{OPTION} must be finite, got {vec.tolist()}", name)
    norm = float(np.linalg.norm(vec))
    if unit:
        if norm == 0.0:
            raise OptionError(f"{OPTION} must be a non-zero direction, got {vec.tolist()}", name)
        vec = vec / norm
    return vec


_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def as_direction(value, name):
    """A unit 3-vector from a vector or an axis name ("x", "y", "z", "-x", "-y", "-z")."""
    if isinstance(value, str):
        key = value.strip().lower()
        sign = -1.0 if key.startswith("-") else 1.0
        axis = _AXES.get(key.lstrip("+-"))
        if axis is None or key.count("-") + key.count("+") > 1:
            raise OptionError(f"{OPTION} takes an axis name ({', '.join(AXIS_NAMES)}) or three "
                              f"numbers, got {value!r}", name)
        return sign * np.array(axis)
    return as_vector(value, name)


def as_name(value, name):
    """A non-empty string: the name of an array to write."""
    if not isinstance(value, str):
        raise OptionTypeError(f"{OPTION} must be a string, got {type(value).__name__}", name)
    if not value:
        raise OptionError(f"{OPTION} must be a non-empty string", name)
    return value


def as_flag(value, name):
    """Return ``value`` as a bool: True, False, or VTK's 1 and 0; anything else is an error
    (a string such as ``"no"`` would otherwise count as True)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and value in (0, 1):
        return bool(value)
    raise OptionTypeError(f"{OPTION} must be True or False, got {value!r}", name)


def as_choice(value, name, choices):
    """Return ``value`` if it is one of ``choices``, else say which are valid."""
    if value not in choices:
        valid = ", ".join(repr(c) for c in choices)
        raise OptionError(f"unknown {OPTION} {value!r}; use one of {valid}", name)
    return value


IMAGE_DTYPES = (np.uint8, np.uint16, np.float32, np.float64)


def as_image(image, name="image"):
    """Return ``image`` as a checked ``(H, W, C)`` array, row 0 at the top.

    Parameters
    ----------
    image : (H, W) or (H, W, C) array_like
        uint8, uint16 or float pixel values (float16 becomes float32), 1 to 4
        channels.
    name : str, optional
        Name used in error messages.

    Returns
    -------
    (H, W, C) numpy.ndarray
        C-contiguous (no copy when it already is).
    """
    if isinstance(image, (str, bytes)) or hasattr(image, "__fspath__"):
        raise TypeError(
            f"{name} must be an (H, W[, C]) array, got the path {str(image)!r}; "
            "read it first with pvtexmap.imagedata.read_image(path)"
        )
    if not isinstance(image, (np.ndarray, list, tuple)):
        raise TypeError(
            f"{name} must be an (H, W[, C]) numpy array, got {type(image).__name__}; "
            "pvtexmap.imagedata.read_image turns files, pyvista.Texture and vtkImageData "
            "into one"
        )
    pixels = np.asarray(image)
    if pixels.dtype == np.float16:
        pixels = pixels.astype(np.float32)
    if pixels.dtype not in IMAGE_DTYPES:
        raise TypeError(
            f"{name} must hold uint8, uint16 or float values, got {pixels.dtype}; "
            "convert it first (for example arr.astype(np.uint8) for values 0..255)"
        )
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or not 1 <= pixels.shape[2] <= 4:
        raise OptionError(
            f"{OPTION} must have shape (H, W) or (H, W, C) with 1 to 4 channels, "
            f"got {pixels.shape}", name)
    if pixels.shape[0] == 0 or pixels.shape[1] == 0:
        raise OptionError(f"{OPTION} is empty (shape {pixels.shape}); it needs at least one "
                          "pixel", name)
    if pixels.dtype.kind == "f" and not np.isfinite(pixels).all():
        raise OptionError(f"{OPTION} has NaN or infinite pixel values; repair them first", name)
    return np.ascontiguousarray(pixels)



MAX_IMAGE_SIDE = 16384  # texels; a bake keeps about 40 bytes per texel while it runs


def as_size(size, name="size"):
    """Return an image size as ``(width, height)``: one int for a square, or two.

    Examples
    --------
    >>> from pvtexmap._checks import as_size
    >>> as_size(512), as_size((256, 128))
    ((512, 512), (256, 128))
    """
    sides = (size, size) if isinstance(size, (int, np.integer)) else size
    try:
        width, height = sides
    except (TypeError, ValueError):
        raise OptionTypeError(f"{OPTION} must be an int or a (width, height) pair, got {size!r}",
                              name) from None
    for side in (width, height):
        if isinstance(side, (bool, np.bool_)) or not isinstance(side, (int, np.integer)):
            raise OptionTypeError(f"{OPTION} must be whole numbers of texels, got {size!r}", name)
        if not 1 <= side <= MAX_IMAGE_SIDE:
            raise OptionError(f"{OPTION} must be between 1 and {MAX_IMAGE_SIDE} texels a side, "
                              f"got {size!r}", name)
    return int(width), int(height)


def as_count(value, name, *, low, high):
    """Return ``value`` as an int in ``low..high``, or say which are valid."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise OptionTypeError(f"{OPTION} must be an int, got {value!r}", name)
    if not low <= value <= high:
        raise OptionError(f"{OPTION} must be between {low} and {high}, got {value}", name)
    return int(value)


def as_distance(value, name, *, zero=False):
    """Return ``value`` as a finite float > 0 (>= 0 with ``zero``), or say what is wrong."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise OptionTypeError(f"{OPTION} must be a number, got {value!r}", name)
    value = float(value)
    if not (np.isfinite(value) and (value >= 0 if zero else value > 0)):
        raise OptionError(f"{OPTION} must be a finite number {'>=' if zero else '>'} 0, "
                          f"got {value}", name)
    return value


def as_dtype(value, choices, name="dtype"):
    """Return ``value`` (a name such as ``"uint8"`` or a numpy dtype) as one of the
    numpy dtypes named in ``choices``, or say which are valid."""
    try:
        dtype = np.dtype(value)
    except TypeError:
        dtype = None
    return np.dtype(as_choice(value if dtype is None else dtype.name, name, choices))
