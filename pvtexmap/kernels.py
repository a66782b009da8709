"""Compiled kernels (numba) for the loops numpy cannot make fast.

Every function here is an implementation detail of a core function that
documents it; nothing here checks its arguments. Kernels are compiled on first
use and cached on disk.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

_JIT = dict(nogil=True, cache=True, error_model="numpy")

# --------------------------------------------------------------------------
# Point-cloud reductions (bounds, moments)
# --------------------------------------------------------------------------


@nb.njit(parallel=True, **_JIT)
def bounds(points):
    """(xmin, xmax, ymin, ymax, zmin, zmax) of (N, 3) points, as float64."""
    x0 = y0 = z0 = np.inf
    x1 = y1 = z1 = -np.inf
    for i in nb.prange(points.shape[0]):
        x = np.float64(points[i, 0])
        y = np.float64(points[i, 1])
        z = np.float64(points[i, 2])
        x0 = min(x0, x)
        x1 = max(x1, x)
        y0 = min(y0, y)
        y1 = max(y1, y)
        z0 = min(z0, z)
        z1 = max(z1, z)
    return x0, x1, y0, y1, z0, z1


@nb.njit(parallel=True, **_JIT)
def moments(points, center):
    """Sums of d and of d d^T for d = p - center, float64: (sx, sy, sz, xx, xy, xz, yy, yz, zz)."""
    sx = sy = sz = xx = xy = xz = yy = yz = zz = 0.0
    for i in nb.prange(points.shape[0]):
        x = points[i, 0] - center[0]
        y = points[i, 1] - center[1]
        z = points[i, 2] - center[2]
        sx += x
        sy += y
        sz += z
        xx += x * x
        xy += x * y
        xz += x * z
        yy += y * y
        yz += y * z
        zz += z * z
    return sx, sy, sz, xx, xy, xz, yy, yz, zz


@nb.njit(parallel=True, **_JIT)
def column_sums(values):
    """Sum of the rows of an (N, 3) array, float64."""
    a = b = c = 0.0
    for i in nb.prange(values.shape[0]):
        a += values[i, 0]
        b += values[i, 1]
        c += values[i, 2]
    return a, b, c


@nb.njit(parallel=True, **_JIT)
def project_ranges(points, origin, axes):
    """(min, max) of ``(p - origin) . axes[k]`` for k = 0, 1, in float64."""
    lo0 = lo1 = np.inf
    hi0 = hi1 = -np.inf
    for i in nb.prange(points.shape[0]):
        x = points[i, 0] - origin[0]
        y = points[i, 1] - origin[1]
        z = points[i, 2] - origin[2]
        s = x * axes[0, 0] + y * axes[0, 1] + z * axes[0, 2]
        t = x * axes[1, 0] + y * axes[1, 1] + z * axes[1, 2]
        lo0 = min(lo0, s)
        hi0 = max(hi0, s)
        lo1 = min(lo1, t)
        hi1 = max(hi1, t)
    return lo0, hi0, lo1, hi1


@nb.njit(parallel=True, **_JIT)
def project(points, origin, axes, offset, scale, uv):
    """``uv[i, k] = ((p_i - origin) . axes[k] - offset[k]) * scale[k]``, math in float64."""
    for i in nb.prange(points.shape[0]):
        x = points[i, 0] - origin[0]
        y = points[i, 1] - origin[1]
        z = points[i, 2] - origin[2]
        uv[i, 0] = (x * axes[0, 0] + y * axes[0, 1] + z * axes[0, 2] - offset[0]) * scale[0]
        uv[i, 1] = (x * axes[1, 0] + y * axes[1, 1] + z * axes[1, 2] - offset[1]) * scale[1]


# --------------------------------------------------------------------------
# Texture coordinates around an axis (spherical, cylindrical)
# --------------------------------------------------------------------------


@nb.njit(parallel=True, **_JIT)
def around_axis(points, center, frame, consts, spherical, uv, on_axis):
    """Fill ``uv`` (N, 2) with u around ``frame[1]`` and the second coordinate.

    The math runs in the dtype of ``points``; ``center``, ``frame`` and
    ``consts = (2 pi, pi, 1, 1e-12)`` must have that dtype too. ``frame`` rows
    are the local x, up and z axes. ``u = 1 - phi / 2 pi`` with
    ``phi = atan2(z, x)`` in [0, 2 pi); the second coordinate is
    ``1 - theta / pi`` (``spherical``) or the raw height along the axis.
    ``on_axis[i]`` marks points whose angle is undefined. Returns the number of
    points at the centre (spherical only; they have no direction).
    """
    two_pi = consts[0]
    pi = consts[1]
    one = consts[2]
    tiny = consts[3]
    at_center = 0
    for i in nb.prange(points.shape[0]):
        px = points[i, 0] - center[0]
        py = points[i, 1] - center[1]
        pz = points[i, 2] - center[2]
        x = frame[0, 0] * px + frame[0, 1] * py + frame[0, 2] * pz
        y = frame[1, 0] * px + frame[1, 1] * py + frame[1, 2] * pz
        z = frame[2, 0] * px + frame[2, 1] * py + frame[2, 2] * pz
        h2 = x * x + z * z
        phi = math.atan2(z, x)
        if phi < 0:
            phi += two_pi
        uv[i, 0] = one - phi / two_pi
        if spherical:
            r2 = h2 + y * y
            if r2 == 0:
                at_center += 1
                uv[i, 1] = 0.5
                on_axis[i] = True
            else:
                c = min(one, max(-one, y / math.sqrt(r2)))
                uv[i, 1] = one - math.acos(c) / pi
                on_axis[i] = h2 <= tiny * r2
        else:
            uv[i, 1] = y
            on_axis[i] = h2 == 0
    return at_center


_BLOCK = 4096


@nb.njit(parallel=True, **_JIT)
def periodic_triangles(triangles, uv, on_axis):
    """Ids of the triangles that span the u wrap or touch an axis point.

    Those are the triangles whose corners need values other than their points'
    (see :func:`pvtexmap.uv.wrap_corners`). Returns None if a point id is out
    of range. Blocks of triangles are tested in parallel; only blocks with a
    hit are scanned again to collect the ids.
    """
    n = uv.shape[0]
    m = triangles.shape[0]
    n_blocks = (m + _BLOCK - 1) // _BLOCK
    hits = np.zeros(n_blocks, np.int64)
    bad = 0
    for blk in nb.prange(n_blocks):
        count = 0
        for t in range(blk * _BLOCK, min(m, (blk + 1) * _BLOCK)):
            a = triangles[t, 0]
            b = triangles[t, 1]
            c = triangles[t, 2]
            if a < 0 or b < 0 or c < 0 or a >= n or b >= n or c >= n:
                bad += 1
            elif _needs_fix(uv, on_axis, a, b, c):
                count += 1
        hits[blk] = count
    if bad:
        return None
    out = np.empty(hits.sum(), np.int64)
    k = 0
    for blk in range(n_blocks):
        if hits[blk]:
            for t in range(blk * _BLOCK, min(m, (blk + 1) * _BLOCK)):
                if _needs_fix(uv, on_axis, triangles[t, 0], triangles[t, 1], triangles[t, 2]):
                    out[k] = t
                    k += 1
    return out


@nb.njit(inline="always", **_JIT)
def _needs_fix(uv, on_axis, a, b, c):
    if on_axis[a] or on_axis[b] or on_axis[c]:
        return True
    ua = uv[a, 0]
    ub = uv[b, 0]
    uc = uv[c, 0]
    return max(ua, max(ub, uc)) - min(ua, min(ub, uc)) > 0.5


# --------------------------------------------------------------------------
# Seam splitting and output arrays
# --------------------------------------------------------------------------


@nb.njit(parallel=True, **_JIT)
def extend_rows(source, rows, out):
    """``out = concatenate([source, source[rows]])`` for 2-D arrays, on every core."""
    n = source.shape[0]
    for i in nb.prange(n):
        out[i] = source[i]
    for j in nb.prange(rows.shape[0]):
        out[n + j] = source[rows[j]]


@nb.njit(parallel=True, **_JIT)
def fill_range(out, step):
    """``out[i] = i * step``, on every core."""
    for i in nb.prange(out.shape[0]):
        out[i] = i * step


@nb.njit(parallel=True, **_JIT)
def copy_ids(source, out, marked, listed, used):
    """``out[:] = source`` (with a cast), noting which marked points stay in use.

    ``used[p]`` becomes True for every ``marked`` point p referenced by a
    position of ``source`` that is not in the sorted array ``listed``.
    """
    for i in nb.prange(source.shape[0]):
        p = source[i]
        out[i] = p
        if marked[p]:
            k = np.searchsorted(listed, i)
            if k == listed.shape[0] or listed[k] != i:
                used[p] = True


# --------------------------------------------------------------------------
# Texture sampling and normal maps
# --------------------------------------------------------------------------
# Filters: 0 nearest, 1 bilinear, 2 bicubic (Catmull-Rom); wraps: 0 repeat,
# 1 clamp, 2 mirror (period 2n, like GL_MIRRORED_REPEAT). See
# pvtexmap.sampling for the texel-centre convention.


@nb.njit(**_JIT)
def _wrap_texel(i, n, wrap):
    """Texel index ``i`` (any integer) folded into ``0..n-1``."""
    if 0 <= i < n:
        return i
    if wrap == 0:
        return i % n
    if wrap == 1:
        return min(max(i, 0), n - 1)
    i = i % (2 * n)
    return 2 * n - 1 - i if i >= n else i


@nb.njit(inline="always")
def _filter_taps(s, n, method, wrap):
    """The four texels along one axis (wrapped) and their weights.

    ``s`` is the coordinate in texels (``u * W``); texel centres sit at
    ``s = i + 0.5``. Unused taps have weight 0.
    """
    if method == 0:
        i = _wrap_texel(int(math.floor(s)), n, wrap)
        return (i, i, i, i), (1.0, 0.0, 0.0, 0.0)
    x = s - 0.5
    first = math.floor(x)
    f = x - first
    i = int(first)
    if method == 1:
        i0 = _wrap_texel(i, n, wrap)
        i1 = _wrap_texel(i + 1, n, wrap)
        return (i0, i1, i1, i1), (1.0 - f, f, 0.0, 0.0)
    f2 = f * f
    f3 = f2 * f
    return ((_wrap_texel(i - 1, n, wrap), _wrap_texel(i, n, wrap),
             _wrap_texel(i + 1, n, wrap), _wrap_texel(i + 2, n, wrap)),
            (-0.5 * f3 + f2 - 0.5 * f, 1.5 * f3 - 2.5 * f2 + 1.0,
             -1.5 * f3 + 2.0 * f2 + 0.5 * f, 0.5 * f3 - 0.5 * f2))


@nb.njit(parallel=True, **_JIT)
def sample_image(image, uv, method, wrap, out):
    """``out[n] =`` the filtered (H, W, C) ``image`` at ``uv[n]``, math in float64.

    ``uv`` is (N, 2) float64 with v up (row 0 of ``image`` is v = 1); ``out``
    is (N, C) float. Returns the number of rows of ``uv`` that are not finite
    (their ``out`` rows are left at 0).
    """
    h, w, c = image.shape
    bad = 0
    for n in nb.prange(uv.shape[0]):
        u = uv[n, 0]
        v = uv[n, 1]
        if not (math.isfinite(u) and math.isfinite(v)):
            bad += 1
            for k in range(c):
                out[n, k] = 0.0
            continue
        cols, wx = _filter_taps(u * w, w, method, wrap)
        rows, wy = _filter_taps((1.0 - v) * h, h, method, wrap)
        if method == 0:
            for k in range(c):
                out[n, k] = image[rows[0], cols[0], k]
        elif method == 1:
            r0 = rows[0]
            r1 = rows[1]
            c0 = cols[0]
            c1 = cols[1]
            for k in range(c):
                out[n, k] = (wy[0] * (wx[0] * image[r0, c0, k] + wx[1] * image[r0, c1, k])
                             + wy[1] * (wx[0] * image[r1, c0, k] + wx[1] * image[r1, c1, k]))
        else:
            for k in range(c):
                total = 0.0
                for j in range(4):
                    line = 0.0
                    for i in range(4):
                        line += wx[i] * image[rows[j], cols[i], k]
                    total += wy[j] * line
                out[n, k] = total
    return bad


@nb.njit(inline="always")
def _unit(x, y, z):
    """(x, y, z) / its length, or zeros for a zero vector."""
    length = math.sqrt(x * x + y * y + z * z)
    if length == 0.0:
        return 0.0, 0.0, 0.0
    return x / length, y / length, z / length


@nb.njit(parallel=True, **_JIT)
def perturb_normals(normals, tangents, bitangents, ts_normals, strength, out):
    """``out[i] = normalize(T x + B y + N z)`` for the (N, 3) frames, float64 math.

    ``(x, y, z)`` is ``ts_normals[i]`` with x and y scaled by ``strength`` and
    renormalized; T, B and N are normalized first (zero vectors drop out).
    Where the sum is the zero vector the unit geometric normal is kept.
    """
    for p in nb.prange(normals.shape[0]):
        x, y, z = _unit(ts_normals[p, 0] * strength, ts_normals[p, 1] * strength,
                        ts_normals[p, 2] * 1.0)
        tx, ty, tz = _unit(tangents[p, 0] * 1.0, tangents[p, 1] * 1.0, tangents[p, 2] * 1.0)
        bx, by, bz = _unit(bitangents[p, 0] * 1.0, bitangents[p, 1] * 1.0,
                           bitangents[p, 2] * 1.0)
        nx, ny, nz = _unit(normals[p, 0] * 1.0, normals[p, 1] * 1.0, normals[p, 2] * 1.0)
        rx, ry, rz = _unit(tx * x + bx * y + nx * z, ty * x + by * y + ny * z,
                           tz * x + bz * y + nz * z)
        if rx == 0.0 and ry == 0.0 and rz == 0.0:
            rx, ry, rz = nx, ny, nz
        out[p, 0] = rx
        out[p, 1] = ry
        out[p, 2] = rz
