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
# Seam splitting
# --------------------------------------------------------------------------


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
