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
# Texture coordinates around an axis (spherical, cylindrical)
# --------------------------------------------------------------------------


@nb.njit(parallel=True, **_JIT)
def around_axis(points, center, frame, spherical, uv, on_axis):
    """Fill ``uv`` (N, 2) with u around ``frame[1]`` and the second coordinate.

    ``frame`` rows are the local x, up and z axes. ``u = 1 - phi / 2 pi`` with
    ``phi = atan2(z, x)`` in [0, 2 pi); the second coordinate is
    ``1 - theta / pi`` (``spherical``) or the raw height along the axis.
    ``on_axis[i]`` marks points whose angle is undefined. Returns the number of
    points at the centre (spherical only; they have no direction).
    """
    n = points.shape[0]
    two_pi = 2.0 * math.pi
    at_center = 0
    for i in nb.prange(n):
        px = points[i, 0] - center[0]
        py = points[i, 1] - center[1]
        pz = points[i, 2] - center[2]
        x = frame[0, 0] * px + frame[0, 1] * py + frame[0, 2] * pz
        y = frame[1, 0] * px + frame[1, 1] * py + frame[1, 2] * pz
        z = frame[2, 0] * px + frame[2, 1] * py + frame[2, 2] * pz
        h2 = x * x + z * z
        r2 = h2 + y * y
        phi = math.atan2(z, x)
        if phi < 0.0:
            phi += two_pi
        uv[i, 0] = 1.0 - phi / two_pi
        if spherical:
            if r2 == 0.0:
                at_center += 1
                uv[i, 1] = 0.5
                on_axis[i] = True
                continue
            c = y / math.sqrt(r2)
            c = min(1.0, max(-1.0, c))
            uv[i, 1] = 1.0 - math.acos(c) / math.pi
            on_axis[i] = h2 <= 1e-24 * r2
        else:
            uv[i, 1] = y
            on_axis[i] = h2 == 0.0
    return at_center


@nb.njit(parallel=True, **_JIT)
def periodic_triangles(triangles, u, on_axis, flags):
    """Mark triangles that span the u wrap or touch an axis point.

    ``flags[t]`` is set to 1 for every triangle whose corners need values other
    than their points' (see :func:`pvtexmap.uv.wrap_corners`). Returns the count.
    """
    m = triangles.shape[0]
    count = 0
    for t in nb.prange(m):
        lo = 2.0
        hi = -1.0
        pole = False
        for k in range(3):
            p = triangles[t, k]
            if on_axis[p]:
                pole = True
            else:
                val = u[p]
                lo = min(lo, val)
                hi = max(hi, val)
        if pole or hi - lo > 0.5:
            flags[t] = 1
            count += 1
    return count
