"""Tangent-space normal maps: decoding them, applying them to point normals, and
integrating one back into a height map (:func:`height_from_normal_map`).

Conventions (:doc:`/conventions`, "Normal-map colours"): a texel ``c``
decodes to ``n = c / full * 2 - 1`` per channel (``full`` = 255 for 8-bit,
65535 for 16-bit, 1 for float maps), so
(128, 128, 255) is the unperturbed normal (0, 0, 1). Green is up (OpenGL) by
default; the ``"directx"`` convention flips green. Alpha is ignored. The
perturbed normal is ``normalize(T*n.x + B*n.y + N*n.z)`` with the point's
tangent T, bitangent B and normal N: the TBN matrix with columns T, B, N
taking the map's normal from tangent space to object space.
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _kernels
from ._checks import (OPTION, OptionError, OptionTypeError, as_choice, as_dtype, as_image,
                      normal_map_problem)
from .names import BAKE_DTYPES, CONVENTIONS
from .sampling import filter_pixels, full_scale
from .textures import HEIGHT_WRAPS, _strength, _texel_size


class NotANormalMapWarning(UserWarning):
    """An image given as a normal map does not look like one (a colour photo, say)."""


def as_normal_map(image):
    """A normal map as a checked (H, W, C) array with C = 3 or 4, or a clear error.

    Like :func:`pvtexmap._checks.as_image`, but one- and two-channel
    (grayscale) images are refused, and an image that does not look like a
    normal map (most texels decoding to normals that point into the surface,
    or blue not the strongest channel on average: a colour photo, say) gives a
    :class:`NotANormalMapWarning`.
    """
    pixels = as_image(image, "normal map")
    channels = pixels.shape[2]
    if channels < 3:
        kind = "grayscale" if channels == 1 else "grayscale with alpha"
        raise ValueError(
            f"the normal map has {channels} channel(s) ({kind}); a tangent-space normal "
            "map needs RGB or RGBA. To bump with a height map, turn it into a normal map "
            "with pvtexmap.textures.height_to_normal_map(height)"
        )
    problem = normal_map_problem(pixels)
    if problem:
        warnings.warn(
            f"the image given as a normal map does not look like one: {problem}. A "
            "tangent-space normal map is mostly light blue-violet, (128, 128, 255) being a "
            "flat surface; a colour image is a texture (to sample or to show), and a height "
            "map becomes a normal map through pvtexmap.textures.height_to_normal_map first",
            NotANormalMapWarning, stacklevel=3)
    return pixels


def _decode(values, dtype, convention, out_dtype, *, copy=True):
    """``values[..., :3] / full * 2 - 1`` (green negated for DirectX) as ``out_dtype``.

    With ``copy=False`` a ``values`` array of ``out_dtype`` is decoded in place.
    """
    vectors = values[..., :3].astype(out_dtype, copy=copy)
    vectors *= out_dtype(2.0 / full_scale(dtype))
    vectors -= out_dtype(1.0)
    if convention == "directx":
        np.negative(vectors[..., 1], out=vectors[..., 1])
    return vectors


def decode_normal_map(image, *, convention="opengl"):
    """Decode a tangent-space normal map into vectors.

    Parameters
    ----------
    image : (H, W, C) array
        An RGB or RGBA normal map of uint8, uint16 or float (0..1) values, row
        0 at the top; alpha is ignored.
    convention : {"opengl", "directx"}, default: "opengl"
        ``"opengl"``: green points along +v (the bitangent), as in glTF and
        Blender. ``"directx"``: green points down, so it is flipped.

    Returns
    -------
    (H, W, 3) float32 array
        ``c / full * 2 - 1`` per channel (green negated for DirectX), row 0 at
        the top. Not normalized: :func:`perturb_normals` normalizes after
        filtering, as a GPU does.

    Raises
    ------
    ValueError
        For a grayscale (one or two channel) or empty image, or an unknown
        convention.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap import decode_normal_map
    >>> flat = np.full((1, 1, 3), (128, 128, 255), dtype=np.uint8)
    >>> (decode_normal_map(flat)[0, 0] * 255).round(3).tolist()  # (1, 1, 255) / 255
    [1.0, 1.0, 255.0]
    >>> (decode_normal_map(flat, convention="directx")[0, 0] * 255).round(3).tolist()
    [1.0, -1.0, 255.0]
    """
    convention = as_choice(convention, "convention", CONVENTIONS)
    pixels = as_normal_map(image)
    return _decode(pixels, pixels.dtype, convention, np.float32)


def sample_normal_map(image, uv, *, convention="opengl", method="bilinear", wrap="repeat"):
    """Tangent-space normals of a normal map at texture coordinates.

    The raw texels are filtered (:func:`pvtexmap.sample_texture`), then
    decoded as :func:`decode_normal_map` does, which is what a GPU does; as
    decoding is linear this equals filtering the decoded map.

    Parameters
    ----------
    image : (H, W, C) array
        The RGB or RGBA normal map (see :func:`decode_normal_map`).
    uv : (N, 2) float array
        Texture coordinates, v up.
    convention : {"opengl", "directx"}, default: "opengl"
        See :func:`decode_normal_map`.
    method : {"bilinear", "nearest", "bicubic"}, default: "bilinear"
        Texture filter.
    wrap : {"repeat", "clamp", "mirror"}, default: "repeat"
        What lies outside [0, 1].

    Returns
    -------
    (N, 3) float64 array
        Decoded, not normalized, tangent-space normals.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.normalmap import sample_normal_map
    >>> image = np.array([[[255, 128, 128], [128, 128, 255]]], dtype=np.uint8)
    >>> sample_normal_map(image, [[0.5, 0.5]]).round(3).tolist()  # halfway: (1 + 0) / 2
    [[0.502, 0.004, 0.502]]
    """
    convention = as_choice(convention, "convention", CONVENTIONS)
    pixels = as_normal_map(image)
    values = filter_pixels(pixels, uv, method=method, wrap=wrap)
    return _decode(values, pixels.dtype, convention, np.float64, copy=False)


def _as_vectors(values, name, n):
    arr = np.asarray(values)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be a numeric (N, 3) array, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(f"{name} has {arr.shape[0]} rows but normals has {n}; give one per point")
    if not np.isfinite(arr).all():
        bad = int(np.count_nonzero(~np.isfinite(arr).all(axis=1)))
        raise ValueError(f"{name} has {bad} row(s) with NaN or infinite values; repair them first")
    if arr.dtype not in (np.float32, np.float64):
        arr = arr.astype(np.float64)
    return np.ascontiguousarray(arr)


def perturb_normals(normals, tangents, bitangents, ts_normals, *, strength=1.0):
    """Move tangent-space normals to object space with each point's frame.

    For every point ``n = normalize(T*x + B*y + N*z)``, where ``(x, y, z)`` is
    the tangent-space normal with x and y scaled by ``strength`` (then
    renormalized), and T, B, N are the point's tangent, bitangent and normal,
    each normalized first. Where the sum vanishes the geometric normal is
    kept, so the result never holds NaN.

    Parameters
    ----------
    normals : (N, 3) float array
        Geometric point normals.
    tangents : (N, 3) float array
        Tangents (along +u).
    bitangents : (N, 3) float array
        Bitangents (along +v), for example ``w * cross(N, T)``.
    ts_normals : (N, 3) float array
        Tangent-space normals, for example a decoded normal map sampled at the
        points' texture coordinates.
    strength : float, default: 1.0
        Scale of the map's x and y: 0 leaves the normals unchanged, above 1
        exaggerates the bumps, negative values turn them into dents.

    Returns
    -------
    (N, 3) array
        Unit normals, float32 when ``normals`` is float32, else float64.

    Examples
    --------
    The analytic sphere frame at the point N = (0, 0, 1),
    T = cross((0, 1, 0), N) = (1, 0, 0) and B = cross(N, T) = (0, 1, 0); a map
    normal tilted towards +u tilts the normal towards +x.

    >>> import numpy as np
    >>> from pvtexmap import perturb_normals
    >>> n = perturb_normals([[0, 0, 1.0]], [[1.0, 0, 0]], [[0, 1.0, 0]], [[0.6, 0, 0.8]])
    >>> n.round(6).tolist()
    [[0.6, 0.0, 0.8]]
    >>> perturb_normals([[0, 0, 1.0]], [[1.0, 0, 0]], [[0, 1.0, 0]], [[0.6, 0, 0.8]],
    ...                 strength=0).tolist()
    [[0.0, 0.0, 1.0]]
    """
    normals = _as_vectors(normals, "normals", None)
    n = normals.shape[0]
    tangents = _as_vectors(tangents, "tangents", n)
    bitangents = _as_vectors(bitangents, "bitangents", n)
    ts_normals = _as_vectors(ts_normals, "ts_normals", n)
    if isinstance(strength, bool) or not isinstance(strength, (int, float, np.number)):
        raise OptionTypeError(f"{OPTION} must be a number, got {strength!r}", "strength")
    strength = float(strength)
    if not np.isfinite(strength):
        raise OptionError(f"{OPTION} must be a finite number, got {strength}", "strength")
    out = np.empty((n, 3), dtype=np.float32 if normals.dtype == np.float32 else np.float64)
    # the kernel computes in float64, so one frame dtype (float64 when they differ) and
    # float64 tangent-space normals give the same result as each array's own dtype
    frame = np.result_type(normals, tangents, bitangents)
    _kernels.perturb_normals(normals.astype(frame, copy=False), tangents.astype(frame, copy=False),
                             bitangents.astype(frame, copy=False),
                             ts_normals.astype(np.float64, copy=False), strength, out)
    return out


def encode_normal_map(normals, *, dtype="uint8", convention="opengl"):
    """Encode unit normals as a normal-map image: the inverse of :func:`decode_normal_map`.

    Parameters
    ----------
    normals : (..., 3) float array
        Unit vectors (tangent-space or object-space normals), for example an
        (H, W, 3) image of them, row 0 at the top.
    dtype : {"uint8", "uint16", "float32"}, default: "uint8"
        ``c = round((n + 1) / 2 * full)`` per channel with ``full`` = 255 or
        65535; float32 images hold ``(n + 1) / 2``, as float maps decode.
    convention : {"opengl", "directx"}, default: "opengl"
        ``"directx"`` negates green first.

    Returns
    -------
    (..., 3) array of ``dtype``

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.normalmap import decode_normal_map, encode_normal_map
    >>> image = encode_normal_map(np.array([[[0.0, 0.0, 1.0], [0.6, -0.8, 0.0]]]))
    >>> image.tolist()
    [[[128, 128, 255], [204, 25, 128]]]
    >>> decode_normal_map(image).astype(float).round(2).tolist()
    [[[0.0, 0.0, 1.0], [0.6, -0.8, 0.0]]]
    """
    dtype = as_dtype(dtype, BAKE_DTYPES)
    convention = as_choice(convention, "convention", CONVENTIONS)
    vectors = np.asarray(normals)
    if vectors.dtype.kind != "f" or vectors.ndim < 1 or vectors.shape[-1] != 3:
        raise ValueError(f"normals must be a float (..., 3) array of unit vectors, got "
                         f"{vectors.dtype} {vectors.shape}")
    if not np.isfinite(vectors).all():
        raise ValueError("normals contain NaN or infinite values; repair them first")
    work = vectors.astype(np.float64)  # float32 would round 16-bit codes near a half wrongly
    np.clip(work, -1.0, 1.0, out=work)
    if convention == "directx":
        np.negative(work[..., 1], out=work[..., 1])
    work += 1.0
    if dtype.kind == "f":
        work *= 0.5
        return work.astype(dtype, copy=False)
    work *= full_scale(dtype) / 2.0
    np.rint(work, out=work)
    return work.astype(dtype)


def height_from_normal_map(normal_map, *, mask=None, strength=1.0, texel_size=1.0,
                           convention="opengl", wrap="repeat"):
    """The height map whose normal map is ``normal_map``: the reverse of
    :func:`normal_map_from_height`, by a Poisson solve per chart.

    Each texel's normal ``n`` gives the height's slopes, per texel along
    columns and rows, ``-n_x / n_z`` and ``n_y / n_z`` (v runs up, rows down)
    times the texel size over ``strength``. Between 4-neighbours of ``mask``
    (across the image's borders too with ``wrap="repeat"``) the heights should
    differ by the mean of their two slopes (the trapezoid rule, exact for
    heights of degree 2 in u and v); the least-squares heights are those of
    the Poisson equation over each chart, a connected component of
    ``mask``, solved by a sparse LDL^T factorization per chart (charts in
    parallel), or by FFT when ``mask`` keeps the whole image. The slopes fix a
    height only up to a constant per chart, so each chart's mean height is 0.
    A factorization's time and memory grow faster than its chart: about a
    second for a chart of 256 x 256 texels, a minute and 0.5 GB for one of
    1024 x 1024 (the whole image by FFT: a fraction of a second).

    A height field ``h`` turned into a normal map and back gives ``h`` minus
    its mean per chart: to rounding for heights of degree 2 (inside a chart,
    and at the image's borders with ``wrap="repeat"``), and to second order in
    the texel size for smooth ones: a wave of period ``N`` texels comes back
    scaled by ``cos(pi / N)^2``, within ``(pi / N)^2`` of its amplitude (0.24%
    for 64 texels; an 8-bit map also rounds the slopes to about 1/128).

    Parameters
    ----------
    normal_map : (H, W, 3) or (H, W, 4) array
        Tangent-space normals: uint8 or uint16 encoded as
        :func:`pvtexmap.decode_normal_map` reads them, or floats holding the
        vectors themselves (as ``normal_map_from_height(..., dtype="float32")``
        and the bakes return them); alpha is ignored. Every normal in ``mask``
        must point out of the surface (``n_z > 0``).
    mask : (H, W) array, optional
        The texels to integrate (nonzero); its connected components are the
        charts. A bake's mask ``& TEXEL_COVERED`` keeps charts apart whose
        padding rings touch. By default the whole image, one chart.
    strength : float, default: 1.0
        The ``strength`` the map was made with (not 0): heights come back
        divided by it.
    texel_size : float or (float, float), default: 1.0
        The world size of one texel along u and v, as for
        :func:`normal_map_from_height`; the heights are in its units.
    convention : {"opengl", "directx"}, default: "opengl"
        Green along +v (OpenGL, glTF) or along -v (DirectX).
    wrap : {"repeat", "clamp"}, default: "repeat"
        ``"repeat"``: the map tiles, so texels on opposite borders are
        neighbours; ``"clamp"``: they are not.

    Returns
    -------
    (H, W) float64 array
        Heights, row 0 at the top, with mean 0 over each chart; 0 outside
        ``mask``.

    Examples
    --------
    Two charts, each with its own normal map (as an atlas's charts have), come
    back each about its own mean:

    >>> import numpy as np
    >>> from pvtexmap import height_from_normal_map, normal_map_from_height
    >>> rows, cols = np.mgrid[0:3, 0:6].astype(float)
    >>> ramp = normal_map_from_height(0.5 * cols, wrap="clamp", dtype="float32")
    >>> tilt = normal_map_from_height(0.2 * rows - 0.1 * cols, wrap="clamp", dtype="float32")
    >>> normals = np.where((cols < 3)[..., None], ramp, tilt)
    >>> back = height_from_normal_map(normals, mask=cols != 3, wrap="clamp")
    >>> for row in back.round(3) + 0.0:
    ...     print(row.tolist())
    [-0.5, 0.0, 0.5, 0.0, -0.15, -0.25]
    [-0.5, 0.0, 0.5, 0.0, 0.05, -0.05]
    [-0.5, 0.0, 0.5, 0.0, 0.25, 0.15]
    """
    pixels = as_image(normal_map, "normal_map")
    if pixels.shape[2] < 3 or min(pixels.shape[:2]) < 2:
        raise ValueError(f"normal_map must be an (H, W, 3) or (H, W, 4) image with H, W >= 2, "
                         f"got shape {pixels.shape}")
    convention = as_choice(convention, "convention", CONVENTIONS)
    wrap = as_choice(wrap, "wrap", HEIGHT_WRAPS)
    strength = _strength(strength, nonzero=True)
    size = _texel_size(texel_size)
    if pixels.dtype.kind == "f":
        vectors = pixels[..., :3].astype(np.float64)
        if convention == "directx":
            np.negative(vectors[..., 1], out=vectors[..., 1])
    else:
        vectors = _decode(pixels, pixels.dtype, convention, np.float64)
    keep = np.ones(pixels.shape[:2], bool) if mask is None else np.asarray(mask)
    if keep.shape != pixels.shape[:2]:
        raise ValueError(f"mask must be (H, W) = {pixels.shape[:2]}, the normal map's size, "
                         f"got {keep.shape}")
    keep = np.ascontiguousarray(keep != 0, dtype=np.uint8)
    n_z = vectors[..., 2]
    inward = np.count_nonzero(keep & (n_z <= 0))
    if inward:
        raise ValueError(f"{inward} normal(s) of normal_map in mask point along or into the "
                         "surface (n_z <= 0), which no height field has; check the map's "
                         "convention and encoding, or leave those texels out of mask")
    z = np.where(keep, n_z, 1.0)
    d_col = np.where(keep, -vectors[..., 0] / z * (size[0] / strength), 0.0)
    d_row = np.where(keep, vectors[..., 1] / z * (size[1] / strength), 0.0)
    if keep.all():
        return _integrate_image(d_col, d_row, wrap == "repeat")
    height = np.empty(keep.shape)
    charts = np.empty(keep.shape, np.int32)
    _, failed = _kernels.integrate_slopes(keep, d_col, d_row, wrap == "repeat", height, charts)
    if failed:  # a factorization of a grounded graph Laplacian fails only out of memory
        raise MemoryError(f"{failed} chart(s) of the height map could not be solved; free "
                          "memory or integrate a smaller map")
    return height


def _integrate_image(d_col, d_row, repeat):
    """The heights ``_kernels.integrate_slopes`` gives an image kept whole, by FFT.

    The same edges and targets (across a border only where it repeats and its side
    is over 2 texels); their Laplacian on the whole image is diagonal in Fourier
    space, and a border that does not repeat is mirrored: the periodic Laplacian of
    the image and its mirror image is the free-border one. Exact, and far faster
    than a sparse factorization of a large chart.
    """
    rows, cols = d_col.shape
    across_rows, across_cols = repeat and rows > 2, repeat and cols > 2
    t_col = (d_col + np.roll(d_col, -1, axis=1)) / 2.0  # target of the edge to the next column
    t_row = (d_row + np.roll(d_row, -1, axis=0)) / 2.0
    if not across_cols:
        t_col[:, -1] = 0.0
    if not across_rows:
        t_row[-1] = 0.0
    rhs = np.roll(t_col, 1, axis=1) - t_col + np.roll(t_row, 1, axis=0) - t_row
    if not across_rows:
        rhs = np.concatenate([rhs, rhs[::-1]], axis=0)
    if not across_cols:
        rhs = np.concatenate([rhs, rhs[:, ::-1]], axis=1)
    ext_rows, ext_cols = rhs.shape
    eigen = (2.0 - 2.0 * np.cos(2.0 * np.pi * np.arange(ext_rows) / ext_rows))[:, None] \
        + (2.0 - 2.0 * np.cos(2.0 * np.pi * np.arange(ext_cols // 2 + 1) / ext_cols))[None, :]
    eigen[0, 0] = 1.0
    spectrum = np.fft.rfft2(rhs) / eigen
    spectrum[0, 0] = 0.0  # mean 0
    return np.fft.irfft2(spectrum, s=rhs.shape)[:rows, :cols]
