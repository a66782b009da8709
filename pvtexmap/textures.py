"""Procedural textures (pure numpy), so nothing needs a download.

Images follow the project's convention: ``(H, W, C)`` uint8, row 0 is the top
row of the picture, texture v runs up.
"""

from __future__ import annotations

import numpy as np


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
