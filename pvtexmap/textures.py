"""Procedural textures (pure numpy), so nothing needs a download.

Images follow the project's convention: ``(H, W, C)`` uint8, row 0 is the top
row of the picture, texture v runs up. :class:`TextureSeries`, the animated
texture (frames at increasing times), is here too.
"""

from __future__ import annotations

import numpy as np

from ._checks import as_choice, as_dtype
from .names import BAKE_DTYPES, CONVENTIONS
from .series import TextureSeries  # noqa: F401 (the animated texture, shown here)

HEIGHT_WRAPS = ("repeat", "clamp")  # how a height map's differences treat its borders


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

    height = np.asarray(height)
    if height.ndim != 2 or min(height.shape) < 2:
        raise ValueError(f"height must be an (H, W) array with H, W >= 2, got shape "
                         f"{height.shape}")
    if len(extent) != 2 or not all(np.isfinite(e) and e > 0 for e in extent):
        raise ValueError(f"extent must be two positive lengths (width, height), got {extent!r}")
    dtype = np.dtype(dtype)
    if dtype not in (np.uint8, np.uint16, np.float32):
        raise TypeError(f"dtype must be uint8, uint16 or float32, got {dtype}")
    texel = (extent[0] / height.shape[1], extent[1] / height.shape[0])
    if dtype.kind != "f":
        return normal_map_from_height(height, texel_size=texel, convention=convention,
                                      wrap=wrap, dtype=dtype)
    normal = normal_map_from_height(height, texel_size=texel, convention=convention, wrap=wrap,
                                    dtype="float32")
    return ((normal.astype(np.float64) + 1.0) / 2.0).astype(dtype)


def normal_map_from_height(height, *, strength=1.0, texel_size=1.0, convention="opengl",
                           wrap="repeat", dtype="uint8"):
    """The tangent-space normal map of a height (displacement) map.

    The surface displaced by ``h`` along its normal has, in the tangent frame
    of the texture (T along +u, B along +v), the normal
    ``normalize(-s dh/dx, -s dh/dy, 1)`` for ``s = strength``, with ``x`` and
    ``y`` the world distances along u and v: the derivative per texel
    (central differences) divided by ``texel_size``, the world size of one
    texel. So a non-square image or texels that are not square on the
    surface give the right slopes. A baked height map
    (``mesh.texmap.bake_height``) turns into the normal map of the same detail;
    its padding rings continue each chart, so the differences at a chart's
    edge read values of that chart.

    Parameters
    ----------
    height : (H, W) float array
        Heights in world units, row 0 at the top of the image (v = 1).
    strength : float, default: 1.0
        Scale of the slopes (0: flat; negative inverts the bumps).
    texel_size : float or (float, float), default: 1.0
        The world size of one texel along u and v (for a chart of uniform
        texel density, as an atlas packs it: the surface's extent over its
        extent in texels).
    convention : {"opengl", "directx"}, default: "opengl"
        Green along +v (OpenGL, glTF) or along -v (DirectX).
    wrap : {"repeat", "clamp"}, default: "repeat"
        ``"repeat"``: the height field tiles (differences wrap around);
        ``"clamp"``: one-sided differences at the borders.
    dtype : {"uint8", "uint16", "float32"}, default: "uint8"
        uint8 and uint16 encode ``c = round((n + 1) / 2 * max)``, as
        :func:`pvtexmap.encode_normal_map`; float32 holds the unit vectors (as
        ``bake_normal_map`` does).

    Returns
    -------
    (H, W, 3) array of ``dtype``
        The normal map, row 0 at the top; a flat field gives (128, 128, 255)
        in 8 bits.

    Examples
    --------
    A ramp rising one unit per texel along u tilts every normal by 45 degrees
    towards -u; with texels two units wide, by atan(1/2):

    >>> import numpy as np
    >>> from pvtexmap.textures import normal_map_from_height
    >>> ramp = np.tile(np.arange(8.0), (6, 1))
    >>> tilted = normal_map_from_height(ramp, wrap="clamp", dtype="float32")[2, 3]
    >>> tilted.astype(float).round(4).tolist()
    [-0.7071, 0.0, 0.7071]
    >>> normal_map_from_height(ramp, texel_size=(2.0, 1.0), wrap="clamp")[2, 3].tolist()
    [70, 128, 242]
    """
    h = np.asarray(height, dtype=np.float64)
    if h.ndim != 2 or min(h.shape) < 2:
        raise ValueError(f"height must be an (H, W) array with H, W >= 2, got shape {h.shape}")
    if not np.isfinite(h).all():
        raise ValueError(f"height has {int(np.count_nonzero(~np.isfinite(h)))} NaN or infinite "
                         "value(s); fill them first (pvtexmap.textures.fill with the bake's "
                         "mask)")
    wrap = as_choice(wrap, "wrap", HEIGHT_WRAPS)
    convention = as_choice(convention, "convention", CONVENTIONS)
    dtype = as_dtype(dtype, BAKE_DTYPES)
    strength = _strength(strength)
    size = _texel_size(texel_size)
    d_col, d_row = slopes(h, wrap=wrap)
    # x grows with the column, y shrinks with the row (row 0 is v = 1)
    normal = np.stack([-strength * d_col / size[0], strength * d_row / size[1],
                       np.ones_like(h)], axis=-1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    if convention == "directx":
        normal[..., 1] *= -1.0
    if dtype == "float32":
        return normal.astype(np.float32)
    full = np.iinfo(dtype).max
    return np.rint((normal + 1.0) / 2.0 * full).astype(dtype)


def _strength(strength, *, nonzero=False):
    """``strength`` as a float: finite (and with ``nonzero``, not 0), or a ValueError."""
    if isinstance(strength, bool) or not isinstance(strength, (int, float, np.number)) \
            or not np.isfinite(strength) or (nonzero and strength == 0):
        raise ValueError(f"strength must be a finite{' nonzero' if nonzero else ''} number, "
                         f"got {strength!r}")
    return float(strength)


def _texel_size(texel_size):
    """``texel_size`` as two positive lengths (along u, v), or a ValueError."""
    size = np.broadcast_to(np.asarray(texel_size, dtype=np.float64), (2,)) \
        if np.ndim(texel_size) in (0, 1) and np.size(texel_size) in (1, 2) else None
    if size is None or not (np.isfinite(size).all() and (size > 0).all()):
        raise ValueError(f"texel_size must be one or two positive lengths (along u, v), got "
                         f"{texel_size!r}")
    return size


def slopes(height, *, wrap="repeat"):
    """A height map's change per column and per row: central differences.

    Parameters
    ----------
    height : (H, W) float array
        Checked by the caller (finite, at least 2 x 2).
    wrap : {"repeat", "clamp"}, default: "repeat"
        ``"repeat"``: the differences wrap around; ``"clamp"``: one-sided at
        the borders.

    Returns
    -------
    (H, W) float64 array, (H, W) float64 array
        ``dh/dcol`` and ``dh/drow`` per texel (rows run down, v up).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.textures import slopes
    >>> d_col, d_row = slopes(np.array([[0.0, 1, 2], [3, 4, 5]]), wrap="clamp")
    >>> d_col.tolist(), d_row.tolist()
    ([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]], [[3.0, 3.0, 3.0], [3.0, 3.0, 3.0]])
    """
    h = np.asarray(height, dtype=np.float64)
    if wrap == "repeat":
        return ((np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) / 2.0,
                (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0)) / 2.0)
    d_row, d_col = np.gradient(h)
    return d_col, d_row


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


def fill(image, mask):
    """Every texel outside ``mask`` filled from the texels inside, by push-pull.

    The pull builds a pyramid of 2 x 2 boxes (as a GPU builds mipmaps) holding,
    per box, the mean of the texels in ``mask`` under it; the push gives every
    texel outside ``mask`` the mean of the smallest box above it that holds
    any. Every value so comes from the nearest texels in ``mask`` at some
    scale, and for a power-of-two image each level of the result's mipmaps
    (box filter, down to 1 x 1) holds, wherever a texel of ``mask`` lies under
    a mip texel, only values of the texels in ``mask`` under it: no background
    bleeds into a mip level where a chart covers it. (Other sizes halve
    rounding up, while GPUs round down.)

    Parameters
    ----------
    image : (H, W) or (H, W, C) array
        Any numeric dtype; the values in ``mask`` are kept as they are.
    mask : (H, W) array
        The texels to keep: nonzero (a bake's mask, or a boolean array).

    Returns
    -------
    array
        A new image of ``image``'s shape and dtype (integers rounded).

    Examples
    --------
    Two texels of a 4 x 4 image fill the rest: each quarter from its own
    texel, the quarter with none from both.

    >>> import numpy as np
    >>> from pvtexmap.textures import fill
    >>> image = np.zeros((4, 4))
    >>> image[0, 0], image[3, 3] = 2.0, 4.0
    >>> fill(image, image > 0).tolist()
    [[2.0, 2.0, 3.0, 3.0], [2.0, 2.0, 3.0, 3.0], [3.0, 3.0, 4.0, 4.0], [3.0, 3.0, 4.0, 4.0]]
    """
    values = np.asarray(image)
    if values.ndim not in (2, 3) or values.dtype.kind not in "fiub":
        raise ValueError(f"image must be an (H, W) or (H, W, C) numeric array, got "
                         f"{values.dtype} {values.shape}")
    keep = np.asarray(mask)
    if keep.shape != values.shape[:2]:
        raise ValueError(f"mask must be (H, W) = {values.shape[:2]}, got {keep.shape}")
    keep = keep != 0
    if not keep.any():
        raise ValueError("mask marks no texel to fill from; give the mask of a bake that "
                         "covered some texels")
    work = values.reshape(values.shape[:2] + (-1,)).astype(np.float64)
    if not np.isfinite(work[keep]).all():
        raise ValueError("image has NaN or infinite values inside mask; repair them first")
    # pull: per level, the sums of the kept values and their counts under each box
    sums, counts = [np.where(keep[..., None], work, 0.0)], [keep.astype(np.float64)]
    while sums[-1].shape[0] > 1 or sums[-1].shape[1] > 1:
        sums.append(_box_sum(sums[-1]))
        counts.append(_box_sum(counts[-1][..., None])[..., 0])
    # push: the mean of the level where there is any, else the level above's
    mean = sums[-1] / counts[-1][..., None]
    for level in range(len(sums) - 2, -1, -1):
        rows, cols = counts[level].shape
        above = np.repeat(np.repeat(mean, 2 if rows > 1 else 1, axis=0),
                          2 if cols > 1 else 1, axis=1)[:rows, :cols]
        here = counts[level] > 0
        mean = np.where(here[..., None], sums[level] / np.maximum(counts[level], 1.0)[..., None],
                        above)
    mean[keep] = work[keep]
    mean = mean.reshape(values.shape)
    if values.dtype.kind == "f":
        return mean.astype(values.dtype)
    info = np.iinfo(np.uint8 if values.dtype.kind == "b" else values.dtype)
    return np.clip(np.rint(mean), info.min, info.max).astype(values.dtype)


def _box_sum(level):
    """The sums of 2 x 2 boxes of an (H, W, C) level (2 x 1 or 1 x 2 once a side is 1;
    an odd side's last box is half empty)."""
    rows, cols = level.shape[:2]
    if rows > 1:
        level = np.pad(level, ((0, rows % 2), (0, 0), (0, 0)))
        level = level[0::2] + level[1::2]
    if cols > 1:
        level = np.pad(level, ((0, 0), (0, cols % 2), (0, 0)))
        level = level[:, 0::2] + level[:, 1::2]
    return level


# ---------------------------------------------------------------------------
# 1-D textures: colour bands and contour lines
# ---------------------------------------------------------------------------

BAND_TEXELS = 64  # texels per band: a line width resolves to 1/64 of a band


def bands(n, *, width=0.0, colors=None, line_color=(0, 0, 0)):
    """A 1-D texture of ``n`` flat colour bands, with contour lines between them.

    Drawn at the coordinates of :meth:`mesh.texmap.scalar_coordinates
    <pvtexmap.accessor.TexmapAccessor.scalar_coordinates>` and sampled per pixel
    (``method="nearest"``; on the GPU, :mod:`pvtexmap.plotting`), band ``k`` covers
    ``u`` in ``[k/n, (k+1)/n)`` exactly: iso-bands of the scalar, and (with
    ``width``) its iso-lines at ``u = k/n``, ``k = 1 .. n-1``.

    Parameters
    ----------
    n : int
        The number of bands.
    width : float, optional
        The contour lines' width as a fraction of a band (0: no lines), each line
        centred on a band edge.
    colors : (K, 3) or (K, 4) array, optional
        The bands' colours (uint8, or floats in [0, 1]): exactly ``n`` used as they
        are, or a colour map's table sampled at the bands' centres
        (``pvtexmap.imagedata.color_table("viridis")``); greys from dark to light
        by default.
    line_color : (3,) or (4,) int, optional
        The lines' colour, 0..255.

    Returns
    -------
    (1, n * 64, C) uint8 array
        The texture (C = 3, or 4 with alpha), one row: 64 texels per band.

    Examples
    --------
    >>> from pvtexmap.textures import bands
    >>> texture = bands(4, width=0.25, colors=[[255, 0, 0], [0, 255, 0], [0, 0, 255],
    ...                                        [255, 255, 255]])
    >>> texture.shape
    (1, 256, 3)
    >>> texture[0, [0, 32, 63, 64, 100, 255]].tolist()  # a line at each inner edge
    [[255, 0, 0], [255, 0, 0], [0, 0, 0], [0, 0, 0], [0, 255, 0], [255, 255, 255]]
    """
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive int (the number of bands), got {n!r}")
    if not (np.isfinite(width) and 0.0 <= width <= 1.0):
        raise ValueError(f"width must be a fraction of a band in [0, 1], got {width!r}")
    if colors is None:
        table = np.repeat(np.linspace(40, 235, n)[:, None], 3, axis=1)
    else:
        table = np.asarray(colors)
        if table.ndim != 2 or table.shape[1] not in (3, 4) or table.shape[0] == 0 \
                or table.dtype.kind not in "fiu" or not np.isfinite(table).all():
            raise ValueError(f"colors must be a (K, 3) or (K, 4) table of colours, got shape "
                             f"{table.shape}; pvtexmap.imagedata.color_table makes one of a "
                             "colour-map name")
        table = table * 255.0 if table.dtype.kind == "f" else table
    if table.shape[0] != n:  # a colour map: its colours at the bands' centres
        table = table[np.minimum(((np.arange(n) + 0.5) / n * table.shape[0]).astype(int),
                                 table.shape[0] - 1)]
    table = np.clip(np.rint(table), 0, 255).astype(np.uint8)
    line = np.asarray(line_color)
    if line.shape not in ((3,), (4,)) or line.min() < 0 or line.max() > 255:
        raise ValueError(f"line_color must be 3 or 4 values in 0..255, got {line_color!r}")
    channels = max(table.shape[1], line.size)
    table = np.pad(table, ((0, 0), (0, channels - table.shape[1])), constant_values=255)
    line = np.pad(line, (0, channels - line.size), constant_values=255).astype(np.uint8)
    texture = np.repeat(table, BAND_TEXELS, axis=0)
    # texel t's centre (t + 0.5) / 64 in bands, against the nearest inner edge
    centre = (np.arange(n * BAND_TEXELS) + 0.5) / BAND_TEXELS
    edge = np.clip(np.rint(centre), 1, max(n - 1, 1))
    texture[(np.abs(centre - edge) < width / 2.0) & (n > 1)] = line
    return texture[None]


# ---------------------------------------------------------------------------
# 3-D (solid) textures: volumes of (D, H, W, 3) uint8, sampled at (u, v, w)
# ---------------------------------------------------------------------------


MAX_VOLUME_SIDE = 256  # texels: a 256^3 volume's coordinates alone take 400 MB


def _volume_size(size):
    """(W, H, D) of a volume from an int or three."""
    sides = (size,) * 3 if np.ndim(size) == 0 else tuple(size)
    if len(sides) != 3 or not all(isinstance(s, (int, np.integer))
                                  and 2 <= s <= MAX_VOLUME_SIDE for s in sides):
        raise ValueError(f"size must be an int or three (width, height, depth), each in "
                         f"2..{MAX_VOLUME_SIDE}, got {size!r}")
    return sides


def texel_centres(size):
    """The texture coordinates of a volume's texel centres.

    Parameters
    ----------
    size : int or (int, int, int)
        The volume's width, height and depth in texels (one int: a cube).

    Returns
    -------
    (D, H, W, 3) float64 array
        (u, v, w) of every texel of a (D, H, W) volume, as
        :func:`pvtexmap.sample_texture` places them: row 0 of each slice at the top
        (``v = 1 - (row + 0.5) / H``), slice ``k`` at ``w = (k + 0.5) / D``.

    Examples
    --------
    >>> from pvtexmap.textures import texel_centres
    >>> texel_centres((2, 2, 2))[0, 0, 0].tolist()
    [0.25, 0.75, 0.25]
    """
    width, height, depth = _volume_size(size)
    w, v, u = np.meshgrid((np.arange(depth) + 0.5) / depth,
                          1.0 - (np.arange(height) + 0.5) / height,
                          (np.arange(width) + 0.5) / width, indexing="ij")
    return np.stack([u, v, w], axis=-1)


_FADE = (6.0, -15.0, 10.0)  # Perlin's quintic 6t^5 - 15t^4 + 10t^3
NOISE_CHUNK = 1 << 17  # points per pass of gradient_noise: its temporaries stay small


def gradient_noise(coords, *, scale=4, seed=0):
    """Perlin gradient noise at texture coordinates, periodic over [0, 1]^3.

    Parameters
    ----------
    coords : (..., 3) float array
        (u, v, w) (:func:`texel_centres`, or a mesh's :meth:`solid
        <pvtexmap.accessor.TexmapAccessor.solid>` coordinates).
    scale : int, optional
        Lattice cells along each axis of the unit cube; the noise repeats with
        period 1, so a volume of it tiles.
    seed : int, optional
        The random gradients' seed: the same seed gives the same noise.

    Returns
    -------
    (...) float64 array
        Values in about [-1, 1], 0 at every lattice point.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.textures import gradient_noise
    >>> at = np.array([[0.1, 0.2, 0.3], [1.1, 0.2, 0.3], [0.25, 0.5, 0.0]])
    >>> values = gradient_noise(at, scale=4, seed=3)
    >>> bool(np.isclose(values[0], values[1])), float(values[2])  # periodic; a lattice point
    (True, 0.0)
    """
    if not isinstance(scale, (int, np.integer)) or scale < 1:
        raise ValueError(f"scale must be a positive int (lattice cells), got {scale!r}")
    coords = np.asarray(coords, np.float64)
    if coords.shape[-1:] != (3,) or not np.isfinite(coords).all():
        raise ValueError("coords must be finite (..., 3) texture coordinates")
    gradients = np.random.default_rng(seed).normal(size=(scale ** 3, 3))
    gradients /= np.linalg.norm(gradients, axis=1, keepdims=True)
    flat = coords.reshape(-1, 3)
    out = np.empty(flat.shape[0])
    for lo in range(0, flat.shape[0], NOISE_CHUNK):  # bounded temporaries
        out[lo:lo + NOISE_CHUNK] = _noise_rows(flat[lo:lo + NOISE_CHUNK] * scale, gradients,
                                               scale)
    return out.reshape(coords.shape[:-1])


def _noise_rows(x, gradients, scale):
    """Gradient noise at (M, 3) lattice coordinates ``x`` (gradients per lattice point)."""
    cell = np.floor(x)
    f = x - cell
    cell = cell.astype(np.int64) % scale
    a, b, c = _FADE
    fade = f ** 3 * (f * (f * a + b) + c)
    total = np.zeros(x.shape[0])
    for corner in np.ndindex(2, 2, 2):
        index = (cell + corner) % scale
        g = gradients[(index[:, 0] * scale + index[:, 1]) * scale + index[:, 2]]
        dot = sum(g[:, k] * (f[:, k] - corner[k]) for k in range(3))
        weight = np.prod([fade[:, k] if corner[k] else 1.0 - fade[:, k] for k in range(3)],
                         axis=0)
        total += weight * dot
    return total


def turbulence(coords, *, scale=4, octaves=4, seed=0):
    """Perlin's turbulence: ``sum_k |noise(2^k x)| / 2^k`` over ``octaves``, periodic.

    Parameters
    ----------
    coords : (..., 3) float array
        (u, v, w), as for :func:`gradient_noise`.
    scale : int, optional
        Lattice cells of the first octave.
    octaves : int, optional
        How many octaves, each of twice the frequency and half the amplitude.
    seed : int, optional
        Seed of the noise (each octave its own gradients).

    Returns
    -------
    (...) float64 array
        Values in about [0, 2).

    Examples
    --------
    >>> from pvtexmap.textures import texel_centres, turbulence
    >>> values = turbulence(texel_centres(8), seed=1)
    >>> values.shape, bool(values.min() >= 0)
    ((8, 8, 8), True)
    """
    if not isinstance(octaves, (int, np.integer)) or octaves < 1:
        raise ValueError(f"octaves must be a positive int, got {octaves!r}")
    return sum(np.abs(gradient_noise(coords, scale=scale * 2 ** k, seed=seed + k)) / 2 ** k
               for k in range(octaves))


def _ramp(t, colors):
    """Colours between ``colors[0]`` (t = 0) and ``colors[1]`` (t = 1), uint8."""
    low, high = (np.asarray(c, np.float64) for c in colors)
    t = np.clip(t, 0.0, 1.0)[..., None]
    return np.rint(low + (high - low) * t).astype(np.uint8)


def wood(size=64, *, rings=8, noise=0.3, axis="w", colors=((222, 184, 135), (133, 84, 44)),
         seed=0):
    """A solid wood texture: growth rings around an axis, bent by noise.

    Parameters
    ----------
    size : int or (int, int, int), optional
        The volume's width, height and depth in texels.
    rings : int, optional
        Rings from the axis (through the centre of the box) to its side.
    noise : float, optional
        How far :func:`gradient_noise` bends the rings, in rings.
    axis : {"u", "v", "w"}, optional
        The trunk's axis in texture space.
    colors : pair of (3,) int, optional
        The light early wood and the dark late wood.
    seed : int, optional
        Seed of the noise.

    Returns
    -------
    (D, H, W, 3) uint8 array
        The volume, for 3-component texture coordinates
        (:meth:`mesh.texmap.solid() <pvtexmap.accessor.TexmapAccessor.solid>`).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.textures import wood
    >>> volume = wood(16, seed=2)
    >>> volume.shape, volume.dtype, bool(np.array_equal(volume, wood(16, seed=2)))
    ((16, 16, 16, 3), dtype('uint8'), True)
    """
    axis = as_choice(axis, "axis", ("u", "v", "w"))
    coords = texel_centres(size)
    across = [k for k in range(3) if k != "uvw".index(axis)]
    radius = np.linalg.norm(coords[..., across] - 0.5, axis=-1) * 2.0
    phase = radius * rings + noise * gradient_noise(coords, scale=4, seed=seed)
    ring = phase - np.floor(phase)
    return _ramp(ring ** 3, colors)  # a slow light ring, a sharp dark edge


def marble(size=64, *, veins=4, strength=2.0, colors=((245, 245, 240), (60, 60, 75)), seed=0):
    """A solid marble texture: veins along u bent by :func:`turbulence`.

    Parameters
    ----------
    size : int or (int, int, int), optional
        The volume's width, height and depth in texels.
    veins : int, optional
        Veins across the box along u (an int, so the volume tiles along u).
    strength : float, optional
        How far the turbulence bends the veins, in veins.
    colors : pair of (3,) int, optional
        The stone and the veins.
    seed : int, optional
        Seed of the turbulence.

    Returns
    -------
    (D, H, W, 3) uint8 array

    Examples
    --------
    >>> from pvtexmap.textures import marble
    >>> marble(8, seed=1).shape
    (8, 8, 8, 3)
    """
    coords = texel_centres(size)
    phase = veins * coords[..., 0] + strength * turbulence(coords, seed=seed)
    vein = 1.0 - np.abs(np.sin(np.pi * phase))  # 1 on a vein, 0 between
    return _ramp(vein ** 4, colors)


def checker_3d(size=64, *, squares=4, colors=((235, 235, 235), (40, 40, 40))):
    """A 3-D checkerboard: cubes of two colours alternating along u, v and w.

    Parameters
    ----------
    size : int or (int, int, int), optional
        The volume's width, height and depth in texels.
    squares : int, optional
        Cubes along each axis.
    colors : pair of (3,) int, optional
        The colours of the cube at (0, 0, 0) and of its neighbours.

    Returns
    -------
    (D, H, W, 3) uint8 array

    Examples
    --------
    >>> from pvtexmap.textures import checker_3d
    >>> volume = checker_3d(4, squares=2)
    >>> volume[0, -1, 0].tolist(), volume[0, -1, 2].tolist(), volume[2, -1, 0].tolist()
    ([235, 235, 235], [40, 40, 40], [40, 40, 40])
    """
    if not isinstance(squares, (int, np.integer)) or squares < 1:
        raise ValueError(f"squares must be a positive int, got {squares!r}")
    cube = np.floor(texel_centres(size) * squares).astype(np.int64).sum(axis=-1) % 2
    return np.where(cube[..., None] == 0, np.asarray(colors[0]),
                    np.asarray(colors[1])).astype(np.uint8)
