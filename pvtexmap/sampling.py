"""Texture sampling: an image looked up at texture coordinates.

Conventions (:doc:`/conventions`): texture space is normalized with v up and
image row 0 at the top. Texel centres sit where a GPU puts them: the continuous
pixel coordinates of ``(u, v)`` are ``x = u*W - 0.5``, ``y = (1 - v)*H - 0.5``
(texel ``(row, col)`` is centred on ``x = col``, ``y = row``), and nearest
sampling picks texel ``(floor((1 - v)*H), floor(u*W))``. Texel indices outside
the image are wrapped: ``repeat`` (modulo), ``clamp`` (edge texel) or
``mirror`` (reflected with period 2W, like ``GL_MIRRORED_REPEAT``).

The functions here take arrays: ``(H, W, C)`` pixels, row 0 at the top. Files,
``pyvista.Texture`` and ``vtkImageData`` become such arrays at the data
boundary, :func:`pvtexmap.imagedata.read_image`.
"""

from __future__ import annotations

import numpy as np

from . import _kernels
from ._checks import as_choice, as_image, as_uv
from .names import METHODS, WRAPS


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


def sample_texture(image, uv, *, method="bilinear", wrap="repeat"):
    """Look an image up at texture coordinates.

    Parameters
    ----------
    image : (H, W) or (H, W, C) array
        The texture: uint8, uint16 or float values, 1 to 4 channels, row 0 at
        the top (:func:`pvtexmap.imagedata.read_image` reads files,
        ``pyvista.Texture`` and ``vtkImageData`` into one).
    uv : (N, 2) float array
        Texture coordinates, v up. Values outside [0, 1] are wrapped by ``wrap``.
    method : {"bilinear", "nearest", "bicubic"}, default: "bilinear"
        ``nearest`` takes the texel containing the point (the "multiply
        and truncate"); ``bilinear`` the weighted average of the four texels
        around it; ``bicubic`` Catmull-Rom (Keys, a = -0.5) over 4 x 4 texels,
        which can overshoot the image's values near edges.
    wrap : {"repeat", "clamp", "mirror"}, default: "repeat"
        How texels outside the image are found: the image tiles, its edge
        texels extend, or it is mirrored every other tile.

    Returns
    -------
    (N, C) float64 array
        The filtered values in the image's own units (0..255 for uint8,
        0..65535 for uint16, as stored for float), not clamped.

    Raises
    ------
    ValueError
        For NaN or infinite texture coordinates, an unknown ``method`` or
        ``wrap``, or an empty image or one with NaN pixels.
    TypeError
        For an image that is not an array of uint8, uint16 or float.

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
    """
    return filter_pixels(as_image(image), uv, method=method, wrap=wrap)


def filter_pixels(pixels, uv, *, method, wrap):
    """:func:`sample_texture` of pixels :func:`pvtexmap._checks.as_image` has checked."""
    method = as_choice(method, "method", METHODS)
    wrap = as_choice(wrap, "wrap", WRAPS)
    # NaN rows are counted by the kernel, which reads them anyway
    uv = np.ascontiguousarray(as_uv(uv, check_finite=False), dtype=np.float64)
    out = np.empty((uv.shape[0], pixels.shape[2]), dtype=np.float64)
    bad = _kernels.sample_image(pixels, uv, _kernels.Filter[method], _kernels.Wrap[wrap], out)
    if bad:
        raise ValueError(
            f"uv has {bad} row(s) with NaN or infinite texture coordinates; "
            "repair the texture coordinates (for example map the mesh again)"
        )
    return out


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
