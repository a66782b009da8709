"""Procedural textures (pure numpy), so nothing needs a download.

Images follow the project's convention: ``(H, W, C)`` uint8, row 0 is the top
row of the picture, texture v runs up. :class:`TextureSeries`, the animated
texture (frames at increasing times), is here too.
"""

from __future__ import annotations

import numpy as np

from ._checks import as_choice
from .names import CONVENTIONS
from .series import TextureSeries  # noqa: F401 (the animated texture, shown here)


def checker(width=512, height=512, *, squares=8, colors=((235, 235, 235), (40, 40, 40)),
            marks=True):
    """A checkerboard texture, optionally with a colour ramp marking u and v.

    Parameters
    ----------
    width, height : int, optional
        Image size in pixels.
    squares : int, optional
        Number of squares along the shorter side.
    colors : pair of (3,) int, optional
        The two square colours.
    marks : bool, optional
        Tint the squares red along u and green along v, so orientation and
        mirroring show in a render.

    Returns
    -------
    (height, width, 3) uint8 array
        The image, row 0 at the top (v = 1).

    Examples
    --------
    >>> from pvtexmap.textures import checker
    >>> img = checker(8, 4, squares=2, marks=False)
    >>> img.shape, img[0, 0].tolist(), img[0, 2].tolist()
    ((4, 8, 3), [235, 235, 235], [40, 40, 40])
    """
    if width < 1 or height < 1 or squares < 1:
        raise ValueError("width, height and squares must be positive integers")
    size = min(width, height) / squares
    col = (np.arange(width) // size).astype(int)
    row = (np.arange(height)[::-1] // size).astype(int)  # counted from the bottom (v up)
    odd = (row[:, None] + col[None, :]) % 2 == 1
    a, b = (np.asarray(c, dtype=np.float64) for c in colors)
    img = np.where(odd[..., None], a, b)
    if marks:
        u = (np.arange(width) + 0.5) / width
        v = (np.arange(height)[::-1] + 0.5) / height
        tint = np.zeros((height, width, 3))
        tint[..., 0] = u[None, :]
        tint[..., 1] = v[:, None]
        img = img * (0.55 + 0.45 * tint)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def height_to_normal_map(height, *, extent=(1.0, 1.0), wrap="repeat", convention="opengl",
                         dtype=np.uint8):
    """Encode a height field as a tangent-space normal map.

    The surface ``z = h(x, y)`` over the texture (u along x, v along y, the
    image spanning ``extent`` world units) has the tangent-space normal
    ``normalize(-dh/dx, -dh/dy, 1)``; derivatives are central differences.
    Each component ``n`` is stored as ``(n + 1) / 2`` of the full value, the
    inverse of :func:`pvtexmap.decode_normal_map`.

    Parameters
    ----------
    height : (H, W) float array
        Heights in world units, row 0 at the top of the image (v = 1).
    extent : (float, float), optional
        World size of the image along u and v.
    wrap : {"repeat", "clamp"}, optional
        ``"repeat"``: the height field tiles (differences wrap around);
        ``"clamp"``: one-sided differences at the borders.
    convention : {"opengl", "directx"}, optional
        Green along +v (OpenGL, glTF) or along -v (DirectX).
    dtype : {numpy.uint8, numpy.uint16, numpy.float32}, optional
        Storage: 0..255, 0..65535, or floats in [0, 1].

    Returns
    -------
    (H, W, 3) array of ``dtype``
        The normal map, row 0 at the top; a flat field gives (128, 128, 255)
        in 8 bits.

    Examples
    --------
    A 45-degree ramp rising along u, ``h = u``, tilts every normal to
    ``(-1, 0, 1) / sqrt(2)``:

    >>> import numpy as np
    >>> from pvtexmap.textures import height_to_normal_map
    >>> ramp = np.tile((np.arange(8) + 0.5) / 8, (4, 1))
    >>> height_to_normal_map(ramp, wrap="clamp")[0, 3].tolist()
    [37, 128, 218]
    """

    h = np.asarray(height, dtype=np.float64)
    if h.ndim != 2 or min(h.shape) < 2:
        raise ValueError(f"height must be an (H, W) array with H, W >= 2, got shape {h.shape}")
    if not np.isfinite(h).all():
        raise ValueError("height has NaN or infinite values; repair them first")
    wrap = as_choice(wrap, "wrap", ("repeat", "clamp"))
    convention = as_choice(convention, "convention", CONVENTIONS)
    if len(extent) != 2 or not all(np.isfinite(e) and e > 0 for e in extent):
        raise ValueError(f"extent must be two positive lengths (width, height), got {extent!r}")
    dtype = np.dtype(dtype)
    if dtype not in (np.uint8, np.uint16, np.float32):
        raise TypeError(f"dtype must be uint8, uint16 or float32, got {dtype}")
    rows, cols = h.shape
    if wrap == "repeat":
        d_col = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) / 2.0
        d_row = (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0)) / 2.0
    else:
        d_row, d_col = np.gradient(h)
    # x grows with the column, y shrinks with the row (row 0 is v = 1)
    normal = np.stack([-d_col * (cols / extent[0]), d_row * (rows / extent[1]),
                       np.ones_like(h)], axis=-1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    if convention == "directx":
        normal[..., 1] *= -1.0
    encoded = (normal + 1.0) / 2.0
    if dtype.kind == "f":
        return encoded.astype(dtype)
    return np.rint(encoded * np.iinfo(dtype).max).astype(dtype)


def bumps_normal_map(width=512, height=512, *, bumps=8, depth=0.3, convention="opengl",
                     dtype=np.uint8):
    """A normal map of round bumps on a square grid (a tiling texture).

    Parameters
    ----------
    width, height : int, optional
        Image size in pixels.
    bumps : int, optional
        Bumps along the shorter side.
    depth : float, optional
        Bump height as a fraction of the bump spacing; negative for dimples.
    convention : {"opengl", "directx"}, optional
        See :func:`height_to_normal_map`.
    dtype : {numpy.uint8, numpy.uint16, numpy.float32}, optional
        Storage of the map.

    Returns
    -------
    (height, width, 3) array of ``dtype``
        The normal map, row 0 at the top.

    Examples
    --------
    >>> from pvtexmap.textures import bumps_normal_map
    >>> image = bumps_normal_map(64, 32, bumps=4)
    >>> image.shape, image[0, 0].tolist()
    ((32, 64, 3), [128, 128, 255])
    """
    if width < 2 or height < 2 or bumps < 1:
        raise ValueError("width and height must be at least 2 and bumps positive")
    cell = min(width, height) / bumps
    x = ((np.arange(width) + 0.5) % cell) / cell * 2.0 - 1.0
    y = ((np.arange(height) + 0.5) % cell) / cell * 2.0 - 1.0
    r = np.hypot(x[None, :], y[:, None])
    dome = np.where(r < 1.0, (np.cos(np.pi * np.minimum(r, 1.0)) + 1.0) / 2.0, 0.0)
    spacing = cell / min(width, height)  # in texture units, with extent 1 along the short side
    extent = (width / min(width, height), height / min(width, height))
    return height_to_normal_map(depth * spacing * dome, extent=extent, wrap="repeat",
                                convention=convention, dtype=dtype)


def bricks_normal_map(width=512, height=512, *, rows=8, columns=4, mortar=0.08, bevel=0.06,
                      depth=0.02, convention="opengl", dtype=np.uint8):
    """A normal map of a running-bond brick wall (a tiling texture).

    Parameters
    ----------
    width, height : int, optional
        Image size in pixels.
    rows, columns : int, optional
        Bricks across the image; every other row is shifted half a brick.
    mortar : float, optional
        Mortar joint width as a fraction of a brick's height.
    bevel : float, optional
        Width of the rounded brick edge, as a fraction of a brick's height.
    depth : float, optional
        Depth of the joints in texture units (the image is 1 unit wide).
    convention : {"opengl", "directx"}, optional
        See :func:`height_to_normal_map`.
    dtype : {numpy.uint8, numpy.uint16, numpy.float32}, optional
        Storage of the map.

    Returns
    -------
    (height, width, 3) array of ``dtype``
        The normal map, row 0 at the top.

    Examples
    --------
    >>> from pvtexmap.textures import bricks_normal_map
    >>> image = bricks_normal_map(128, 64, rows=4, columns=2)
    >>> image.shape, image[8, 32].tolist()  # the middle of a brick is flat
    ((64, 128, 3), [128, 128, 255])
    """
    if width < 2 or height < 2 or rows < 1 or columns < 1:
        raise ValueError("width and height must be at least 2, rows and columns positive")
    brick_h = height / rows
    brick_w = width / columns
    y = np.arange(height) + 0.5
    x = np.arange(width)[None, :] + 0.5 + (np.floor(y / brick_h) % 2)[:, None] * brick_w / 2
    # distance to the nearest joint, in brick heights
    dy = np.minimum(y % brick_h, brick_h - y % brick_h)[:, None] / brick_h
    dx = np.minimum(x % brick_w, brick_w - x % brick_w) / brick_h
    d = np.minimum(dx, dy)
    t = np.clip((d - mortar / 2.0) / bevel, 0.0, 1.0)
    profile = t * t * (3.0 - 2.0 * t)  # smoothstep from the joint up to the brick face
    return height_to_normal_map(depth * profile, extent=(1.0, height / width), wrap="repeat",
                                convention=convention, dtype=dtype)
