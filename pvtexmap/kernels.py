"""Compiled kernels (numba) for the loops numpy cannot make fast.

Every function here is an implementation detail of a core function that
documents it; nothing here checks its arguments. Kernels are compiled on first
use and cached on disk.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from llvmlite import ir
from numba.core import cgutils
from numba.extending import intrinsic

_JIT = dict(nogil=True, cache=True, error_model="numpy")
# Fast-math rewrites that keep NaN and infinity semantics, for the float32 angle
# arithmetic only: kernels that test finiteness are compiled without them (LLVM
# folds those tests under reassociation) and call the fast helpers.
_FAST_MATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
_FAST = dict(_JIT, fastmath=_FAST_MATH)
_U = np.uint64  # hot loops index with unsigned ints: no negative-index wraparound checks

# --------------------------------------------------------------------------
# Mesh structure and point-cloud reductions (bounds, moments)
# --------------------------------------------------------------------------


@nb.njit(parallel=True, **_JIT)
def uniform_cells(offsets, size):
    """Whether every cell of a VTK offsets array has ``size`` points."""
    odd = 0
    for i in nb.prange(offsets.shape[0] - 1):
        if offsets[i + 1] - offsets[i] != size:
            odd += 1
    return odd == 0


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
def moments(points, center, normals):
    """Sums of d and of d d^T for d = p - center, and of the rows of ``normals`` (zero when
    it has no rows), float64: (sx, sy, sz, xx, xy, xz, yy, yz, zz, nx, ny, nz), in one pass."""
    sx = sy = sz = xx = xy = xz = yy = yz = zz = nx = ny = nz = 0.0
    with_normals = normals.shape[0] == points.shape[0]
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
        if with_normals:
            nx += normals[i, 0]
            ny += normals[i, 1]
            nz += normals[i, 2]
    return sx, sy, sz, xx, xy, xz, yy, yz, zz, nx, ny, nz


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


# atan(t) / t as a polynomial in t^2 on [0, tan(pi/8)]: a least-squares fit
# (numpy.polynomial.polynomial.polyfit, degree 5, 200001 samples) whose
# largest error in atan is 7e-10 rad, far below float32's resolution of u.
_ATAN_COEFFS = (0.9999999995670633, -0.33333313406969944, 0.1999852278232527,
                -0.14245641680735235, 0.10614145604476663, -0.06137790716506772)
_C0, _C1, _C2, _C3, _C4, _C5 = (np.float32(c) for c in _ATAN_COEFFS)
_F32_PI = np.float32(math.pi)
_F32_HALF_PI = np.float32(math.pi / 2)
_F32_QUARTER_PI = np.float32(math.pi / 4)
_F32_TAN_PI_8 = np.float32(math.tan(math.pi / 8))
_F32_ONE = np.float32(1.0)
_F32_ZERO = np.float32(0.0)


@nb.njit(**_FAST)
def _atan2f(y, x):
    """atan2 for float32 as branch-free polynomial arithmetic (vectorizes; ~1 ulp)."""
    ax = abs(x)
    ay = abs(y)
    hi = max(ax, ay)
    a = min(ax, ay) / hi if hi > _F32_ZERO else _F32_ZERO  # in [0, 1]
    reduce = a > _F32_TAN_PI_8  # atan(a) = pi/4 + atan((a - 1) / (a + 1))
    r = (a - _F32_ONE) / (a + _F32_ONE) if reduce else a
    z = r * r
    angle = (((((_C5 * z + _C4) * z + _C3) * z + _C2) * z + _C1) * z + _C0) * r
    angle += _F32_QUARTER_PI if reduce else _F32_ZERO
    angle = _F32_HALF_PI - angle if ay > ax else angle
    angle = _F32_PI - angle if x < _F32_ZERO else angle
    return -angle if y < _F32_ZERO else angle


_ANGLE_BLOCK = 256  # points per block of the vectorized angle loop


@nb.njit(parallel=True, **_JIT)
def around_axis(points, center, frame, spherical, uv, on_axis, n_threads):
    """Fill ``uv`` (N, 2) with u around ``frame[1]`` and the second coordinate.

    ``center`` and ``frame`` (rows: the local x, up and z axes) have the dtype
    of ``points``; the offsets from the centre are taken in that precision and
    the angles in float32 (the precision of the output). ``u = 1 - phi / 2 pi``
    with ``phi = atan2(z, x)`` in [0, 2 pi); the second coordinate is
    ``1 - theta / pi`` (``spherical``; ``theta = acos(y / r)``, evaluated as
    ``atan2(hypot(x, z), y)``, which stays accurate near the poles) or the raw
    height along the axis. ``on_axis[i]`` marks points whose angle is undefined.
    Returns the number of points at the centre (spherical only; they have no
    direction) and the number of points with a NaN or infinite offset, or one
    beyond 1e37 (outside float32, in which the angles are taken).

    Each of ``n_threads`` chunks takes a range of points in blocks: the
    offsets first, then the angles of the whole block (branch-free, so it
    vectorizes), then the stores and the tests.
    """
    inv_two_pi = np.float32(0.5 / math.pi)
    inv_pi = np.float32(1.0 / math.pi)
    n = points.shape[0]
    counts = np.zeros((n_threads, 2), np.int64)
    for th in nb.prange(n_threads):
        local = np.empty((4, _ANGLE_BLOCK))  # x, y, z (as points), x^2 + z^2 (float64:
        # the float32 square overflows from 1.8e19, well inside the 1e37 accepted)
        angles = np.empty((2, _ANGLE_BLOCK), np.float32)
        finite = np.empty(_ANGLE_BLOCK, np.uint8)
        at_center = 0
        non_finite = 0
        stop = (th + 1) * n // n_threads
        for start in range(th * n // n_threads, stop, _ANGLE_BLOCK):
            size = min(_ANGLE_BLOCK, stop - start)
            for t in range(size):
                px = points[start + t, 0] - center[0]
                py = points[start + t, 1] - center[1]
                pz = points[start + t, 2] - center[2]
                # NaN fails too; the angles of such points are garbage, never stored
                finite[t] = (abs(px) < 1e37) & (abs(py) < 1e37) & (abs(pz) < 1e37)
                x = frame[0, 0] * px + frame[0, 1] * py + frame[0, 2] * pz
                z = frame[2, 0] * px + frame[2, 1] * py + frame[2, 2] * pz
                local[0, t] = x
                local[1, t] = frame[1, 0] * px + frame[1, 1] * py + frame[1, 2] * pz
                local[2, t] = z
                local[3, t] = np.float64(x) * x + np.float64(z) * z
            for t in range(size):
                phi = _atan2f(np.float32(local[2, t]), np.float32(local[0, t]))
                phi = phi + np.float32(2 * math.pi) if phi < _F32_ZERO else phi
                angles[0, t] = _F32_ONE - phi * inv_two_pi
                theta = _atan2f(np.float32(math.sqrt(local[3, t])), np.float32(local[1, t]))
                angles[1, t] = _F32_ONE - theta * inv_pi
            for t in range(size):
                i = start + t
                if not finite[t]:
                    non_finite += 1
                    uv[i, 0] = 0.0
                    uv[i, 1] = 0.0
                    on_axis[i] = True
                    continue
                uv[i, 0] = angles[0, t]
                y = local[1, t]
                h2 = local[3, t]
                if spherical:
                    r2 = h2 + y * y
                    if r2 == 0:
                        at_center += 1
                        uv[i, 1] = 0.5
                        on_axis[i] = True
                    else:
                        uv[i, 1] = angles[1, t]
                        on_axis[i] = h2 <= 1e-24 * r2
                else:
                    uv[i, 1] = y
                    on_axis[i] = h2 == 0
        counts[th, 0] = at_center
        counts[th, 1] = non_finite
    return counts[:, 0].sum(), counts[:, 1].sum()


_SCAN_BLOCK = 256  # small: blocks with a hit are scanned again, serially


@nb.njit(parallel=True, **_JIT)
def periodic_triangles(triangles, uv, on_axis):
    """Ids of the triangles that span the u wrap or touch an axis point.

    Those are the triangles whose corners need values other than their points'
    (see :func:`pvtexmap.uv.wrap_corners`). Returns None if a point id is out
    of range. Blocks of triangles are counted in parallel, without branches
    (a bad id is counted and read as point 0); only blocks with a hit are
    scanned again to collect the ids.
    """
    n = _U(uv.shape[0])
    m = triangles.shape[0]
    if n == 0:  # no point to read in place of a bad id
        return None if m else np.empty(0, np.int64)
    n_blocks = (m + _SCAN_BLOCK - 1) // _SCAN_BLOCK
    hits = np.zeros(n_blocks, np.int64)
    bad = 0
    for blk in nb.prange(n_blocks):
        count = 0
        for t in range(blk * _SCAN_BLOCK, min(m, (blk + 1) * _SCAN_BLOCK)):
            a = _U(triangles[t, 0])  # negative ids become huge: one test for both ends
            b = _U(triangles[t, 1])
            c = _U(triangles[t, 2])
            ok = (a < n) & (b < n) & (c < n)
            if not ok:
                a = b = c = _U(0)
            count += _needs_fix(uv, on_axis, a, b, c)
            bad += not ok
        hits[blk] = count
    if bad:
        return None
    out = np.empty(hits.sum(), np.int64)
    k = 0
    for blk in range(n_blocks):
        if hits[blk]:
            for t in range(blk * _SCAN_BLOCK, min(m, (blk + 1) * _SCAN_BLOCK)):
                if _needs_fix(uv, on_axis, triangles[t, 0], triangles[t, 1], triangles[t, 2]):
                    out[k] = t
                    k += 1
    return out


@nb.njit(inline="always", **_JIT)
def _needs_fix(uv, on_axis, a, b, c):
    """Whether a triangle touches the axis or spans more than half a turn of u
    (no short-circuit: the scan stays branch-free)."""
    ua = uv[a, 0]
    ub = uv[b, 0]
    uc = uv[c, 0]
    return (on_axis[a] | on_axis[b] | on_axis[c]
            | (max(ua, max(ub, uc)) - min(ua, min(ub, uc)) > 0.5))


# --------------------------------------------------------------------------
# Seam splitting and output arrays
# --------------------------------------------------------------------------


@nb.njit(parallel=True, **_JIT)
def extend_rows(source, rows, out):
    """``out = concatenate([source, source[rows]])`` for 2-D C-contiguous arrays, on
    every core (copied as flat element runs: row-by-row slice copies cost 5x more)."""
    n, k = source.shape
    flat = source.reshape(-1)
    flat_out = out.reshape(-1)
    for i in nb.prange(n * k):
        flat_out[i] = flat[i]
    for j in nb.prange(rows.shape[0]):
        r = rows[j] * k
        at = (n + j) * k
        for c in range(k):
            flat_out[at + c] = flat[r + c]


@nb.njit(parallel=True, **_JIT)
def fill_range(out, step):
    """``out[i] = i * step``, on every core."""
    for i in nb.prange(out.shape[0]):
        out[i] = i * step


@nb.njit(parallel=True, **_JIT)
def copy_ids(source, out, marked, listed, used):
    """``out[:] = source`` (with a cast), noting which marked points stay in use.

    ``used[p]`` becomes True for every ``marked`` point p referenced by a
    position of ``source`` that is not in the sorted array ``listed``. Blocks
    are copied without branches; only those with a marked point are looked at
    again.
    """
    n = source.shape[0]
    for blk in nb.prange((n + _SCAN_BLOCK - 1) // _SCAN_BLOCK):
        lo = blk * _SCAN_BLOCK
        hi = min(n, lo + _SCAN_BLOCK)
        seen = False
        for i in range(lo, hi):
            p = source[i]
            out[i] = p
            seen |= marked[p]
        if seen:
            for i in range(lo, hi):
                p = source[i]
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
    ``s = i + 0.5``. Unused taps have weight 0. Coordinates far outside the
    image are first folded by whole periods (2 n covers repeat and mirror) or
    clamped, so the texel index always fits an integer.
    """
    if wrap == 1:
        s = min(max(s, -2.0), n + 2.0)
    elif abs(s) > 1e12:
        s = s % (2.0 * n)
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


@intrinsic
def _prefetch(typingctx, array, index):
    """Hint the CPU to fetch ``array.flat[index]`` into the cache (LLVM's prefetch).

    Texture lookups at random coordinates wait on memory; fetching the texels
    of a later sample early overlaps those waits (about 20% faster).
    """

    def codegen(context, builder, signature, args):
        data = context.make_array(signature.args[0])(context, builder, args[0]).data
        byte = ir.IntType(8).as_pointer()
        offset = builder.mul(args[1], context.get_constant(signature.args[1],
                                                           signature.args[0].dtype.bitwidth // 8))
        address = builder.gep(builder.bitcast(data, byte), [offset])
        i32 = ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [byte, i32, i32, i32]),
            "llvm.prefetch.p0i8")
        # read, high temporal locality, data cache
        builder.call(fn, [address, ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return nb.types.void(array, index), codegen


_PREFETCH_AHEAD = 16  # samples


@nb.njit(inline="always")
def _prefetch_texels(image, uv, m, method):
    """Prefetch the rows of texels sample ``m`` will read (clamped; only a hint)."""
    h, w, c = image.shape
    u = uv[m, 0]
    v = uv[m, 1]
    if not (math.isfinite(u) and math.isfinite(v)):
        return
    col = int(min(max(u * w, 0.0), w - 1.0))
    row = int(min(max((1.0 - v) * h, 0.0), h - 1.0))
    _prefetch(image, (row * w + col) * c)
    if method != 0:  # the filters reach a row up and down
        _prefetch(image, (max(row - 1, 0) * w + col) * c)
        _prefetch(image, (min(row + 1, h - 1) * w + col) * c)


@nb.njit(parallel=True, **_JIT)
def sample_image(image, uv, method, wrap, out):
    """``out[n] =`` the filtered (H, W, C) ``image`` at ``uv[n]``, math in float64.

    ``uv`` is (N, 2) float64 with v up (row 0 of ``image`` is v = 1); ``out``
    is (N, C) float. Returns the number of rows of ``uv`` that are not finite
    (their ``out`` rows are left at 0).
    """
    h, w, c = image.shape
    n_samples = uv.shape[0]
    bad = 0
    for n in nb.prange(n_samples):
        if n + _PREFETCH_AHEAD < n_samples:
            _prefetch_texels(image, uv, n + _PREFETCH_AHEAD, method)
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
    inv = 1.0 / length
    return x * inv, y * inv, z * inv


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


# --------------------------------------------------------------------------
# Tangent frames (MikkTSpace), see pvtexmap.tangents
# --------------------------------------------------------------------------
# Two passes. The fast pass (fan_sums, fan_finish) adds up every corner's
# contribution in vectorized blocks and certifies the points whose corners
# form one MikkTSpace group. The exact pass (corner_lists, point_frames,
# corner_frames, resolve_any_orientation) replays MikkTSpace's own grouping
# at the points it could not certify: seams, mirror lines, boundaries,
# degenerate triangles, welded duplicates.
#
# Triangle flags written by triangle_frames (and FRAME_PRESERVING updated by
# resolve_any_orientation for triangles that have no tangent of their own).
FRAME_PRESERVING = 1  # signed UV area > 0 (u, v and the normal are right-handed)
FRAME_ANY = 2  # zero UV area or zero area: adds nothing, joins a group of either orientation
FRAME_DEGENERATE = 4  # two corners at one position: copies a frame from a good corner
_FLT_MIN = 1.1754943508222875e-38  # MikkTSpace's "not zero" threshold



@nb.njit(inline="always", **_JIT)
def _edge_vectors(points, a, b, c):
    """Edges p_b - p_a and p_c - p_a of a triangle, in float64."""
    return (np.float64(points[b, 0]) - points[a, 0], np.float64(points[b, 1]) - points[a, 1],
            np.float64(points[b, 2]) - points[a, 2], np.float64(points[c, 0]) - points[a, 0],
            np.float64(points[c, 1]) - points[a, 1], np.float64(points[c, 2]) - points[a, 2])

@nb.njit(parallel=True, **_JIT)
def triangle_frames(points, triangles, uv, faces, tangents, bitangents, magnitudes, flags, unit):
    """Per-triangle tangent and bitangent from UV deltas (the seed formula).

    With ``e1 = p1 - p0``, ``e2 = p2 - p0``, ``(du1, dv1) = uv1 - uv0``,
    ``(du2, dv2) = uv2 - uv0`` and ``det = du1 dv2 - dv1 du2``:
    ``T = (dv2 e1 - dv1 e2) / det`` and ``B = (du1 e2 - du2 e1) / det``.
    With ``unit`` the rows are ``T/|T|``, ``B/|B|`` and ``magnitudes`` gets
    ``(|T|, |B|)`` (MikkTSpace's vOs, vOt, fMagS, fMagT); otherwise T and B as
    they are. Triangles flagged FRAME_ANY get zero rows. Only the triangles
    ``faces`` are computed: row q of the outputs is triangle ``faces[q]``
    (``flags`` is indexed by triangle id).
    ``bitangents`` and ``magnitudes`` may have 0 rows to skip them.
    """
    want_b = bitangents.shape[0] > 0
    want_mag = magnitudes.shape[0] > 0
    for q in nb.prange(faces.shape[0]):
        f = faces[q]
        a = triangles[f, 0]
        b = triangles[f, 1]
        c = triangles[f, 2]
        e1x, e1y, e1z, e2x, e2y, e2z = _edge_vectors(points, a, b, c)
        du1 = np.float64(uv[b, 0]) - uv[a, 0]
        dv1 = np.float64(uv[b, 1]) - uv[a, 1]
        du2 = np.float64(uv[c, 0]) - uv[a, 0]
        dv2 = np.float64(uv[c, 1]) - uv[a, 1]
        det = du1 * dv2 - dv1 * du2
        flag = FRAME_PRESERVING if det > 0.0 else 0
        same01 = e1x == 0.0 and e1y == 0.0 and e1z == 0.0
        same02 = e2x == 0.0 and e2y == 0.0 and e2z == 0.0
        same12 = (points[b, 0] == points[c, 0] and points[b, 1] == points[c, 1]
                  and points[b, 2] == points[c, 2])
        if same01 or same02 or same12:
            flag |= FRAME_DEGENERATE
        tx = dv2 * e1x - dv1 * e2x
        ty = dv2 * e1y - dv1 * e2y
        tz = dv2 * e1z - dv1 * e2z
        bx = du1 * e2x - du2 * e1x
        by = du1 * e2y - du2 * e1y
        bz = du1 * e2z - du2 * e1z
        cx = e1y * e2z - e1z * e2y
        cy = e1z * e2x - e1x * e2z
        cz = e1x * e2y - e1y * e2x
        area2 = cx * cx + cy * cy + cz * cz
        adet = abs(det)
        lt = math.sqrt(tx * tx + ty * ty + tz * tz)
        lb = math.sqrt(bx * bx + by * by + bz * bz)
        usable = adet > _FLT_MIN and area2 > 0.0 and lt > _FLT_MIN * adet and lb > _FLT_MIN * adet
        if not usable:
            flag |= FRAME_ANY
            st = 0.0
            sb = 0.0
        elif unit:
            sign = 1.0 if det > 0.0 else -1.0
            st = sign / lt
            sb = sign / lb
        else:
            st = 1.0 / det
            sb = st
        tangents[q, 0] = tx * st
        tangents[q, 1] = ty * st
        tangents[q, 2] = tz * st
        if want_b:
            bitangents[q, 0] = bx * sb
            bitangents[q, 1] = by * sb
            bitangents[q, 2] = bz * sb
        if want_mag:
            magnitudes[q, 0] = lt / adet if usable else 0.0
            magnitudes[q, 1] = lb / adet if usable else 0.0
        flags[f] = flag


@nb.njit(**_JIT)
def _fallback_tangent(nx, ny, nz):
    """A unit vector orthogonal to the unit normal n: x projected on its plane (y near x)."""
    if abs(nx) < 0.9:
        tx, ty, tz = 1.0 - nx * nx, -nx * ny, -nx * nz
    else:
        tx, ty, tz = -ny * nx, 1.0 - ny * ny, -ny * nz
    inv = 1.0 / math.sqrt(tx * tx + ty * ty + tz * tz)
    return tx * inv, ty * inv, tz * inv


@nb.njit(parallel=True, **_JIT)
def fallback_tangents(normals, rows, out):
    """``out[i] = _fallback_tangent(normals[rows[i]])`` for every i."""
    for i in nb.prange(rows.shape[0]):
        r = rows[i]
        tx, ty, tz = _fallback_tangent(normals[r, 0], normals[r, 1], normals[r, 2])
        out[i, 0] = tx
        out[i, 1] = ty
        out[i, 2] = tz


@nb.njit(**_JIT)
def _corner_angle(points, p0, p1, p2, nx, ny, nz):
    """Angle at p1 between the edges to p0 and p2, both projected on the plane of n."""
    ax = np.float64(points[p0, 0]) - points[p1, 0]
    ay = np.float64(points[p0, 1]) - points[p1, 1]
    az = np.float64(points[p0, 2]) - points[p1, 2]
    bx = np.float64(points[p2, 0]) - points[p1, 0]
    by = np.float64(points[p2, 1]) - points[p1, 1]
    bz = np.float64(points[p2, 2]) - points[p1, 2]
    d = ax * nx + ay * ny + az * nz
    ax -= d * nx
    ay -= d * ny
    az -= d * nz
    d = bx * nx + by * ny + bz * nz
    bx -= d * nx
    by -= d * ny
    bz -= d * nz
    la = ax * ax + ay * ay + az * az
    lb = bx * bx + by * by + bz * bz
    if la > 0.0 and lb > 0.0:
        cos = (ax * bx + ay * by + az * bz) / math.sqrt(la * lb)
    else:  # a zero edge counts as it does in MikkTSpace: cos 0
        cos = 0.0
    return math.acos(min(1.0, max(-1.0, cos)))


@nb.njit(**_JIT)
def smooth_normals(points, triangles, out):
    """Angle-weighted point normals of the triangles into ``out`` (zero rows stay zero)."""
    out[:] = 0.0
    for f in range(triangles.shape[0]):
        a = triangles[f, 0]
        b = triangles[f, 1]
        c = triangles[f, 2]
        e1x, e1y, e1z, e2x, e2y, e2z = _edge_vectors(points, a, b, c)
        nx = e1y * e2z - e1z * e2y
        ny = e1z * e2x - e1x * e2z
        nz = e1x * e2y - e1y * e2x
        length = math.sqrt(nx * nx + ny * ny + nz * nz)
        if length == 0.0:
            continue
        nx /= length
        ny /= length
        nz /= length
        for i in range(3):
            p1 = triangles[f, i]
            angle = _corner_angle(points, triangles[f, (i + 2) % 3], p1, triangles[f, (i + 1) % 3],
                                  nx, ny, nz)
            out[p1, 0] += angle * nx
            out[p1, 1] += angle * ny
            out[p1, 2] += angle * nz
    for p in range(out.shape[0]):
        length = math.sqrt(out[p, 0] ** 2 + out[p, 1] ** 2 + out[p, 2] ** 2)
        if length > 0.0:
            out[p, 0] /= length
            out[p, 1] /= length
            out[p, 2] /= length



@nb.njit(parallel=True, **_JIT)
def subset_faces(triangles, mask, n_threads):
    """Ids (ascending) of the triangles with a corner at a point marked in ``mask``."""
    m = triangles.shape[0]
    found = np.empty(m, np.int32)
    counts = np.zeros(n_threads, np.int64)
    for chunk in nb.prange(n_threads):
        lo = chunk * m // n_threads
        at = lo
        for f in range(lo, (chunk + 1) * m // n_threads):
            uf = _U(f)
            if (mask[_U(triangles[uf, 0])] | mask[_U(triangles[uf, 1])]
                    | mask[_U(triangles[uf, 2])]):
                found[at] = f
                at += 1
        counts[chunk] = at - lo
    total = counts.sum()
    faces = np.empty(total, np.int64)
    at = 0
    for chunk in range(n_threads):
        lo = chunk * m // n_threads
        faces[at:at + counts[chunk]] = found[lo:lo + counts[chunk]]
        at += counts[chunk]
    return faces


@nb.njit(inline="always")
def _local(verts, v):
    """Index of the (welded) point v in the ascending ``verts`` (empty: v itself), or -1."""
    if verts.shape[0] == 0:
        return v
    i = np.searchsorted(verts, v)
    return i if i < verts.shape[0] and verts[i] == v else -1


@nb.njit(parallel=True, **_JIT)
def corner_lists(triangles, vid, flags, faces, verts, offsets, corners, n_threads):
    """Corners of the non-degenerate triangles ``faces`` grouped by (welded) point.

    Only the points ``verts`` (ascending; empty: every point) get their
    corners listed, under their index l in ``verts``: ``offsets`` (len + 1) is
    filled so that ``corners[offsets[l]:offsets[l + 1]]`` are the flat corner
    ids ``3 f + i`` at point ``verts[l]``, ascending; ``corners`` must be large
    enough. ``vid`` maps points to welded ids (empty: identity). Returns the
    largest count.
    """
    nf = faces.shape[0]
    n = offsets.shape[0] - 1
    welded = vid.shape[0] > 0
    counts = np.zeros((n_threads, n), np.int64)
    for chunk in nb.prange(n_threads):
        for q in range(chunk * nf // n_threads, (chunk + 1) * nf // n_threads):
            f = faces[q]
            if flags[f] & FRAME_DEGENERATE:
                continue
            for i in range(3):
                p = triangles[f, i]
                v = _local(verts, vid[p] if welded else p)
                if v >= 0:
                    counts[chunk, v] += 1
    offsets[0] = 0
    largest = 0
    for v in range(n):
        total = 0
        for chunk in range(n_threads):
            here = counts[chunk, v]
            counts[chunk, v] = offsets[v] + total
            total += here
        offsets[v + 1] = offsets[v] + total
        largest = max(largest, total)
    for chunk in nb.prange(n_threads):
        for q in range(chunk * nf // n_threads, (chunk + 1) * nf // n_threads):
            f = faces[q]
            if flags[f] & FRAME_DEGENERATE:
                continue
            for i in range(3):
                p = triangles[f, i]
                v = _local(verts, vid[p] if welded else p)
                if v >= 0:
                    corners[counts[chunk, v]] = 3 * f + i
                    counts[chunk, v] += 1
    return largest


@nb.njit(**_JIT)
def _pair_fan(v, triangles, vid, offsets, corners, nbl, nbr, keys):
    """Neighbours across the edges at v, exactly as MikkTSpace pairs them.

    For local corner j, ``nbl[j]`` is the corner across the edge to the next
    point of its triangle and ``nbr[j]`` across the edge from the previous one
    (-1: none). An edge pairs with the first later triangle (in triangle order)
    that has it in the opposite direction and is still free.
    """
    s = offsets[v]
    k = offsets[v + 1] - s
    welded = vid.shape[0] > 0
    k2 = 2 * k
    for j in range(k):
        c = corners[s + j]
        f = c // 3
        i = c - 3 * f
        a = triangles[f, (i + 1) % 3]
        b = triangles[f, (i + 2) % 3]
        if welded:
            a = vid[a]
            b = vid[b]
        nbl[j] = -1
        nbr[j] = -1
        keys[2 * j] = a * k2 + 2 * j  # edge v -> a
        keys[2 * j + 1] = b * k2 + 2 * j + 1  # edge b -> v
    if k2 <= 32:
        for x in range(1, k2):  # insertion sort
            key = keys[x]
            y = x - 1
            while y >= 0 and keys[y] > key:
                keys[y + 1] = keys[y]
                y -= 1
            keys[y + 1] = key
    else:
        keys[:k2] = np.sort(keys[:k2])
    e = 0
    while e < k2:
        other = keys[e] // k2
        r = e + 1
        while r < k2 and keys[r] // k2 == other:
            r += 1
        for x in range(e, r - 1):
            jx = (keys[x] % k2) >> 1
            dx = keys[x] & 1
            if (nbl[jx] if dx == 0 else nbr[jx]) >= 0:
                continue
            for y in range(x + 1, r):
                jy = (keys[y] % k2) >> 1
                dy = keys[y] & 1
                if dy == dx or (nbl[jy] if dy == 0 else nbr[jy]) >= 0:
                    continue
                if dx == 0:
                    nbl[jx] = jy
                    nbr[jy] = jx
                else:
                    nbr[jx] = jy
                    nbl[jy] = jx
                break
        e = r


@nb.njit(**_JIT)
def _group_fan(v, offsets, corners, flags, nbl, nbr, grp, orient, stack):
    """MikkTSpace's groups at v: corners joined across shared edges with one UV orientation.

    Every group starts at a triangle with a tangent (in corner order);
    ``grp[j]`` is the group of local corner j (-1: reached by none) and
    ``orient[g]`` the orientation of group g. Returns the number of groups.
    """
    s = offsets[v]
    k = offsets[v + 1] - s
    for j in range(k):
        grp[j] = -1
    n_groups = 0
    for j in range(k):
        f = corners[s + j] // 3
        if grp[j] >= 0 or flags[f] & FRAME_ANY:
            continue
        o = flags[f] & FRAME_PRESERVING
        orient[n_groups] = o
        stack[0] = j
        top = 1
        while top > 0:
            top -= 1
            x = stack[top]
            if grp[x] >= 0 or (flags[corners[s + x] // 3] & FRAME_PRESERVING) != o:
                continue
            grp[x] = n_groups
            if nbl[x] >= 0:
                stack[top] = nbl[x]
                top += 1
            if nbr[x] >= 0:
                stack[top] = nbr[x]
                top += 1
        n_groups += 1
    return n_groups



@nb.njit(inline="always", **_JIT)
def _add_projected(acc, g, col, vectors, r, nx, ny, nz, angle):
    """``acc[g, col:col+3] += angle * unit(v - (v . n) n)`` for ``v = vectors[r]`` (float64)."""
    x = np.float64(vectors[r, 0])
    y = np.float64(vectors[r, 1])
    z = np.float64(vectors[r, 2])
    d = x * nx + y * ny + z * nz
    x -= d * nx
    y -= d * ny
    z -= d * nz
    length = math.sqrt(x * x + y * y + z * z)
    if length > 0.0:
        w = angle / length
        acc[g, col] += w * x
        acc[g, col + 1] += w * y
        acc[g, col + 2] += w * z

@nb.njit(**_JIT)
def _fan_frames(v, pv, n_groups, points, triangles, normals, offsets, corners, flags, faces,
                tface, bface, mags, grp, acc):
    """Sum per group what MikkTSpace sums: angle-weighted, normal-projected unit tangents.

    ``acc[g]`` gets (T, B, mag_s, mag_t, angle sum); B and the magnitudes only
    when ``bface`` has rows. v is the index of the corner list, pv the point;
    the triangle data rows are those of ``faces`` (ascending; empty: by id).
    T and B are normalized at the end (zero stays zero).
    """
    s = offsets[v]
    k = offsets[v + 1] - s
    full = bface.shape[0] > 0
    nx = np.float64(normals[pv, 0])
    ny = np.float64(normals[pv, 1])
    nz = np.float64(normals[pv, 2])
    acc[:n_groups] = 0.0
    for j in range(k):
        g = grp[j]
        c = corners[s + j]
        f = c // 3
        if g < 0 or flags[f] & FRAME_ANY:
            continue
        i = c - 3 * f
        angle = _corner_angle(points, triangles[f, (i + 2) % 3], triangles[f, i],
                              triangles[f, (i + 1) % 3], nx, ny, nz)
        r = _local(faces, f)
        _add_projected(acc, g, 0, tface, r, nx, ny, nz, angle)
        if full:
            _add_projected(acc, g, 3, bface, r, nx, ny, nz, angle)
            acc[g, 6] += angle * mags[r, 0]
            acc[g, 7] += angle * mags[r, 1]
            acc[g, 8] += angle
    for g in range(n_groups):
        for base in (0, 3):
            length = math.sqrt(acc[g, base] ** 2 + acc[g, base + 1] ** 2 + acc[g, base + 2] ** 2)
            if length > 0.0:
                acc[g, base] /= length
                acc[g, base + 1] /= length
                acc[g, base + 2] /= length
        if acc[g, 8] > 0.0:
            acc[g, 6] /= acc[g, 8]
            acc[g, 7] /= acc[g, 8]


@nb.njit(**_JIT)
def _write_frame(out_t, out_b, out_w, row, tx, ty, tz, w, nx, ny, nz):
    """Write T, B = w cross(N, T) (normalized) and w into row ``row``; n is the unit normal.

    A zero T becomes the fallback tangent, and so does a T along N (possible only
    where the given normal was zero).
    """
    bx = ny * tz - nz * ty
    by = nz * tx - nx * tz
    bz = nx * ty - ny * tx
    length = math.sqrt(bx * bx + by * by + bz * bz)
    if length < 1e-6:
        tx, ty, tz = _fallback_tangent(nx, ny, nz)
        bx = ny * tz - nz * ty
        by = nz * tx - nx * tz
        bz = nx * ty - ny * tx
        length = 1.0
    out_t[row, 0] = tx
    out_t[row, 1] = ty
    out_t[row, 2] = tz
    scale = w / length
    out_b[row, 0] = bx * scale
    out_b[row, 1] = by * scale
    out_b[row, 2] = bz * scale
    out_w[row] = w


@nb.njit(parallel=True, **_JIT)
def bitangents(unit_normals, rows, tangents, handedness, out_b):
    """``out_b[i] = handedness[i] * cross(N, T)`` with N the unit normal of point ``rows[i]``
    (normalized; T along N becomes the fallback tangent, in place)."""
    for i in nb.prange(rows.shape[0]):
        r = rows[i]
        _write_frame(tangents, out_b, handedness, i, np.float64(tangents[i, 0]),
                     np.float64(tangents[i, 1]), np.float64(tangents[i, 2]),
                     np.float64(handedness[i]), np.float64(unit_normals[r, 0]),
                     np.float64(unit_normals[r, 1]), np.float64(unit_normals[r, 2]))


@nb.njit(inline="always")
def _fan_scratch(largest):
    """Scratch for the fans of up to ``largest`` corners: edge neighbours left and right,
    group, orientation, the search stack and the edge keys, and the group sums."""
    return (np.empty(largest, np.int64), np.empty(largest, np.int64),
            np.empty(largest, np.int64), np.empty(largest, np.int64),
            np.empty(2 * largest, np.int64), np.empty(2 * largest, np.int64),
            np.empty((largest, 9), np.float64))


@nb.njit(parallel=True, **_JIT)
def point_frames(points, triangles, vid, normals, unit_normals, offsets, corners, flags, faces,
                 tface, largest, verts, out_t, out_b, out_w, mixed, n_threads):
    """Frames of the listed points (see corner_lists) whose corners form one MikkTSpace group.

    Points with no corners are skipped. Points whose
    corners need more than one frame (mirror lines, separate fans, corners no
    group reaches, welded copies) get ``mixed[v] = 1`` and are left for
    :func:`corner_frames`. ``mixed`` is indexed like the lists. Tangents are
    projected on ``normals`` (as MikkTSpace does, length as given); B is built
    from ``unit_normals``.
    """
    nv = offsets.shape[0] - 1
    welded = vid.shape[0] > 0
    n_chunks = max(1, min(nv, 16 * n_threads))
    empty_b = np.empty((0, 3), np.float32)
    empty_m = np.empty((0, 2), np.float32)
    for chunk in nb.prange(n_chunks):
        nbl, nbr, grp, orient, stack, keys, acc = _fan_scratch(largest)
        for v in range(chunk * nv // n_chunks, (chunk + 1) * nv // n_chunks):
            s = offsets[v]
            k = offsets[v + 1] - s
            if k == 0:
                continue
            pv = verts[v] if verts.shape[0] > 0 else v
            nx = np.float64(unit_normals[pv, 0])
            ny = np.float64(unit_normals[pv, 1])
            nz = np.float64(unit_normals[pv, 2])
            _pair_fan(v, triangles, vid, offsets, corners, nbl, nbr, keys)
            n_groups = _group_fan(v, offsets, corners, flags, nbl, nbr, grp, orient, stack)
            simple = n_groups == 1
            for j in range(k):
                if grp[j] != 0:
                    simple = False
                if welded:
                    c = corners[s + j]
                    if triangles[c // 3, c % 3] != pv:
                        simple = False
            if not simple:
                mixed[v] = 1
                continue
            _fan_frames(v, pv, 1, points, triangles, normals, offsets, corners, flags, faces,
                        tface, empty_b, empty_m, grp, acc)
            _write_frame(out_t, out_b, out_w, pv, acc[0, 0], acc[0, 1], acc[0, 2],
                         1.0 if orient[0] else -1.0, nx, ny, nz)


@nb.njit(parallel=True, **_JIT)
def corner_frames(points, triangles, vid, normals, unit_normals, offsets, corners, flags, faces,
                  tface, bface, mags, largest, verts, lists, out_offsets, out_t, out_b, out_w,
                  out_mb, out_mag, n_threads):
    """Per-corner frames at the listed points ``lists`` (indices of corner_lists' lists).

    The corners of list ``lists[i]`` get rows
    ``out_offsets[i]:out_offsets[i + 1]``: T, B = w cross(N, T) and w, where a
    zero T becomes the fallback tangent, and corners no group reaches get the
    fallback and w = -1 (MikkTSpace leaves them at its default). With ``bface``
    rows the output is MikkTSpace's exactly instead: T, its own bitangent
    (``out_mb``, the averaged projected B), the magnitudes and w, zero vectors
    kept, the default (1, 0, 0), (0, 1, 0), 1, 1, -1 where no group reaches
    (``out_b`` is not written).
    """
    nv = lists.shape[0]
    full = bface.shape[0] > 0
    n_chunks = max(1, min(nv, 16 * n_threads))
    for chunk in nb.prange(n_chunks):
        nbl, nbr, grp, orient, stack, keys, acc = _fan_scratch(largest)
        for iv in range(chunk * nv // n_chunks, (chunk + 1) * nv // n_chunks):
            v = lists[iv]
            pv = verts[v] if verts.shape[0] > 0 else v
            nx = np.float64(unit_normals[pv, 0])
            ny = np.float64(unit_normals[pv, 1])
            nz = np.float64(unit_normals[pv, 2])
            k = offsets[v + 1] - offsets[v]
            _pair_fan(v, triangles, vid, offsets, corners, nbl, nbr, keys)
            n_groups = _group_fan(v, offsets, corners, flags, nbl, nbr, grp, orient, stack)
            _fan_frames(v, pv, n_groups, points, triangles, normals, offsets, corners, flags,
                        faces, tface, bface, mags, grp, acc)
            for j in range(k):
                row = out_offsets[iv] + j
                g = grp[j]
                if not full:
                    if g < 0:
                        _write_frame(out_t, out_b, out_w, row, 0.0, 0.0, 0.0, -1.0, nx, ny, nz)
                    else:
                        _write_frame(out_t, out_b, out_w, row, acc[g, 0], acc[g, 1], acc[g, 2],
                                     1.0 if orient[g] else -1.0, nx, ny, nz)
                elif g < 0:  # MikkTSpace's default frame
                    out_t[row, 0], out_t[row, 1], out_t[row, 2] = 1.0, 0.0, 0.0
                    out_mb[row, 0], out_mb[row, 1], out_mb[row, 2] = 0.0, 1.0, 0.0
                    out_mag[row, 0], out_mag[row, 1] = 1.0, 1.0
                    out_w[row] = -1.0
                else:
                    for k in range(3):
                        out_t[row, k] = acc[g, k]
                        out_mb[row, k] = acc[g, 3 + k]
                    out_mag[row, 0], out_mag[row, 1] = acc[g, 6], acc[g, 7]
                    out_w[row] = 1.0 if orient[g] else -1.0


@nb.njit(**_JIT)
def resolve_any_orientation(triangles, vid, faces, verts, offsets, corners, flags, largest):
    """Give every FRAME_ANY triangle the orientation MikkTSpace gives it.

    Such a triangle takes the orientation of the first group (groups start in
    corner order) that reaches one of its corners; this is the one order
    dependency of MikkTSpace, so it is replayed here, serially, at the points
    that touch such triangles (``faces`` must hold every triangle at those
    points, ascending, and ``verts``/``offsets``/``corners`` their corner
    lists, see corner_lists). Their FRAME_PRESERVING bits are updated in place.
    """
    m = triangles.shape[0]
    n = offsets.shape[0] - 1
    welded = vid.shape[0] > 0
    touched = np.zeros(n, np.uint8)
    for f in faces:
        if flags[f] & FRAME_ANY and not flags[f] & FRAME_DEGENERATE:
            for i in range(3):
                p = triangles[f, i]
                touched[_local(verts, vid[p] if welded else p)] = 1
    assigned = np.zeros(corners.shape[0], np.uint8)
    reached = np.zeros(m, np.uint8)
    nbl = np.empty(largest, np.int64)
    nbr = np.empty(largest, np.int64)
    stack = np.empty(2 * largest, np.int64)
    keys = np.empty(2 * largest, np.int64)
    for f in faces:
        if flags[f] & (FRAME_ANY | FRAME_DEGENERATE):
            continue
        for i in range(3):
            p = triangles[f, i]
            v = _local(verts, vid[p] if welded else p)
            if v < 0 or not touched[v]:
                continue
            s = offsets[v]
            k = offsets[v + 1] - s
            j = np.searchsorted(corners[s:s + k], 3 * f + i)
            if assigned[s + j]:
                continue
            _pair_fan(v, triangles, vid, offsets, corners, nbl, nbr, keys)
            o = flags[f] & FRAME_PRESERVING
            stack[0] = j
            top = 1
            while top > 0:
                top -= 1
                x = stack[top]
                if assigned[s + x]:
                    continue
                fx = corners[s + x] // 3
                if flags[fx] & FRAME_ANY and not reached[fx]:
                    flags[fx] = (flags[fx] & ~FRAME_PRESERVING) | o
                if (flags[fx] & FRAME_PRESERVING) != o:
                    continue
                assigned[s + x] = 1
                reached[fx] = 1
                if nbl[x] >= 0:
                    stack[top] = nbl[x]
                    top += 1
                if nbr[x] >= 0:
                    stack[top] = nbr[x]
                    top += 1


# The fast pass. Every triangle adds, at each corner, its unit tangent
# projected on the point normal and weighted by the corner angle in the
# tangent plane (what MikkTSpace sums), in blocks that the compiler vectorizes
# (float32, polynomial atan2). A point is certified when its corners form one
# MikkTSpace group: every edge from the point is matched by the reverse edge of
# another corner of the same UV orientation (per corner hash(next) -
# hash(previous), with one hash per orientation, sums to zero: exactly so for
# a closed fan, never for an open one or one split by a single mirror line),
# no triangle is near degenerate, every normal is unit, and the projected
# corner angles sum to 2 pi (a second closed fan at the point would add its
# own turn). Every other point goes to the exact pass.
_BLOCK = 256
_HASH_PRESERVING = 0x9E3779B1  # two odd multipliers 2 apart: their difference maps
_HASH_MIRRORED = 0x9E3779B3  # distinct ids (< 2**31) to distinct values
_DOUBTFUL = 1e6  # added to the angle sum of a corner the fast pass cannot judge
_ANGLE_TOLERANCE = 1e-4


@nb.njit(fastmath=_FAST_MATH, inline="always")
def _corner_sum(ax, ay, az, bx, by, bz, nx, ny, nz, tx, ty, tz, cx, cy, cz):
    """Angle-weighted unit projection of T at a corner with edges a, b and unit normal n.

    The angle between a and b projected on the plane of n is
    ``atan2(|(a x b) . n|, a . b - (a . n)(b . n))``; ``c = a x b``.
    """
    an = ax * nx + ay * ny + az * nz
    bn = bx * nx + by * ny + bz * nz
    angle = _atan2f(abs(cx * nx + cy * ny + cz * nz), ax * bx + ay * by + az * bz - an * bn)
    d = tx * nx + ty * ny + tz * nz
    w = angle / math.sqrt(max(tx * tx + ty * ty + tz * tz - d * d, np.float32(1e-30)))
    return w * (tx - d * nx), w * (ty - d * ny), w * (tz - d * nz), angle


@nb.njit(inline="always")
def _fan_add(tsum, extra, extra_u, plo, phi, fidx, fval, fkey, exact, th, count, p, out, base,
             t, hashed):
    """Add a corner's sums (rows ``base..base + 3`` of column t of ``out``) at p, or queue
    them when another thread owns p (or, with the queue full, leave p to the exact pass).
    Returns the new queue length."""
    if plo <= p < phi:
        tsum[p, 0] += out[base, t]
        tsum[p, 1] += out[base + 1, t]
        tsum[p, 2] += out[base + 2, t]
        extra[p, 0] += out[base + 3, t]
        extra_u[p, 1] += hashed
        return count
    if count == fidx.shape[1]:
        exact[p] = 1  # the same value from any thread
        return count
    fidx[th, count] = p
    fval[th, count, 0] = out[base, t]
    fval[th, count, 1] = out[base + 1, t]
    fval[th, count, 2] = out[base + 2, t]
    fval[th, count, 3] = out[base + 3, t]
    fkey[th, count] = hashed
    return count + 1


@nb.njit(parallel=True, fastmath=_FAST_MATH, **_JIT)
def fan_sums(points, triangles, uv, normals, tsum, extra, extra_u, fidx, fval, fkey, fcount,
             exact, status):
    """Sums of the certified fast pass (see the section notes).

    Per point: ``tsum`` (N, 3) float32 the weighted projected tangents;
    ``extra`` (N, 3) float32 the angle sum in column 0 (angles of mirrored
    corners count negative), and through its uint32 view ``extra_u`` the hash
    sum in column 1 (the caller passes its output arrays, so no scratch memory
    is touched; each thread zeroes its points' rows first). Thread t takes the triangles
    ``t M / threads ..`` and owns the points ``t N / threads ..``: corners at
    its own points it adds, the others it queues in ``fidx[t]``, ``fval[t]``,
    ``fkey[t]`` (``fcount[t]`` of them) for :func:`fan_finish`, so no two
    threads add to one point; past the queue's room a point gets
    ``exact[p] = 1`` instead. Corners whose
    normal is not unit to 1e-5 (squared) make their triangle doubtful.

    The inputs are checked on the way: ``status[t]`` counts thread t's
    triangles with a point id outside ``0..N-1`` (they are skipped, nothing
    is read for them) and those with a NaN or infinite value (or one too
    large for float32); both are skipped.
    """
    m = triangles.shape[0]
    n = tsum.shape[0]
    n_threads = fcount.shape[0]
    n_u = _U(n)
    for th in nb.prange(n_threads):
        lo = th * m // n_threads
        hi = (th + 1) * m // n_threads
        plo = _U(th * n // n_threads)
        phi = _U((th + 1) * n // n_threads)
        g = np.empty((19, _BLOCK), np.float32)
        out = np.empty((12, _BLOCK), np.float32)
        mirrored = np.empty(_BLOCK, np.uint8)
        for i in range(plo, phi):  # zero this thread's sums (first touch of the pages)
            tsum[i, 0] = 0.0
            tsum[i, 1] = 0.0
            tsum[i, 2] = 0.0
            extra[i, 0] = 0.0
            extra_u[i, 1] = 0
        invalid = np.zeros(_BLOCK, np.uint8)
        check = np.empty(_BLOCK, np.float32)  # NaN or inf when any input of the triangle is
        check_bits = check.view(np.uint32)  # (read as bits: fastmath folds isfinite away)
        count = 0
        bad_ids = 0
        bad_values = 0
        for start in range(lo, hi, _BLOCK):
            size = min(_BLOCK, hi - start)
            for t in range(size):  # unsigned indices: no negative-index checks
                f = _U(start + t)
                a = _U(triangles[f, 0])
                b = _U(triangles[f, 1])
                c = _U(triangles[f, 2])
                invalid[t] = (a >= n_u) | (b >= n_u) | (c >= n_u)  # negative ids too
                if invalid[t]:
                    a = b = c = _U(0)
                x0 = np.float64(points[a, 0])
                y0 = np.float64(points[a, 1])
                z0 = np.float64(points[a, 2])
                g[0, t] = points[b, 0] - x0
                g[1, t] = points[b, 1] - y0
                g[2, t] = points[b, 2] - z0
                g[3, t] = points[c, 0] - x0
                g[4, t] = points[c, 1] - y0
                g[5, t] = points[c, 2] - z0
                g[6, t] = normals[a, 0]
                g[7, t] = normals[a, 1]
                g[8, t] = normals[a, 2]
                g[9, t] = normals[b, 0]
                g[10, t] = normals[b, 1]
                g[11, t] = normals[b, 2]
                g[12, t] = normals[c, 0]
                g[13, t] = normals[c, 1]
                g[14, t] = normals[c, 2]
                u0 = np.float64(uv[a, 0])
                v0 = np.float64(uv[a, 1])
                g[15, t] = uv[b, 0] - u0
                g[16, t] = uv[b, 1] - v0
                g[17, t] = uv[c, 0] - u0
                g[18, t] = uv[c, 1] - v0
            for t in range(size):
                e1x = g[0, t]
                e1y = g[1, t]
                e1z = g[2, t]
                e2x = g[3, t]
                e2y = g[4, t]
                e2z = g[5, t]
                du1 = g[15, t]
                dv1 = g[16, t]
                du2 = g[17, t]
                dv2 = g[18, t]
                det = du1 * dv2 - dv1 * du2
                sign = np.float32(1.0) if det > 0 else np.float32(-1.0)
                tx = sign * (dv2 * e1x - dv1 * e2x)
                ty = sign * (dv2 * e1y - dv1 * e2y)
                tz = sign * (dv2 * e1z - dv1 * e2z)
                cx = e2y * e1z - e2z * e1y
                cy = e2z * e1x - e2x * e1z
                cz = e2x * e1y - e2y * e1x
                fx = e2x - e1x
                fy = e2y - e1y
                fz = e2z - e1z
                l1 = e1x * e1x + e1y * e1y + e1z * e1z
                l2 = e2x * e2x + e2y * e2y + e2z * e2z
                lf = fx * fx + fy * fy + fz * fz
                lt = tx * tx + ty * ty + tz * tz
                # anything near a degenerate case is left to the exact pass
                n0 = g[6, t] * g[6, t] + g[7, t] * g[7, t] + g[8, t] * g[8, t]
                n1 = g[9, t] * g[9, t] + g[10, t] * g[10, t] + g[11, t] * g[11, t]
                n2 = g[12, t] * g[12, t] + g[13, t] * g[13, t] + g[14, t] * g[14, t]
                doubtful = ((abs(det) <= np.float32(1e-5) * (abs(du1 * dv2) + abs(dv1 * du2)))
                            | (cx * cx + cy * cy + cz * cz <= np.float32(1e-10) * l1 * l2)
                            | (min(l1, min(l2, lf)) <= np.float32(1e-30))
                            | (lt <= np.float32(1e-30)) | (lt >= np.float32(1e30))
                            | (abs(n0 - np.float32(1.0)) > np.float32(1e-5))
                            | (abs(n1 - np.float32(1.0)) > np.float32(1e-5))
                            | (abs(n2 - np.float32(1.0)) > np.float32(1e-5)))
                check[t] = det + lt + l1 + l2 + n0 + n1 + n2
                penalty = np.float32(_DOUBTFUL) if doubtful else np.float32(0.0)
                mirrored[t] = 0 if det > 0 else 1
                r0, r1, r2, r3 = _corner_sum(e2x, e2y, e2z, e1x, e1y, e1z, g[6, t], g[7, t],
                                             g[8, t], tx, ty, tz, cx, cy, cz)
                out[0, t] = r0
                out[1, t] = r1
                out[2, t] = r2
                out[3, t] = sign * r3 + penalty
                r0, r1, r2, r3 = _corner_sum(-e1x, -e1y, -e1z, fx, fy, fz, g[9, t], g[10, t],
                                             g[11, t], tx, ty, tz, cx, cy, cz)
                out[4, t] = r0
                out[5, t] = r1
                out[6, t] = r2
                out[7, t] = sign * r3 + penalty
                r0, r1, r2, r3 = _corner_sum(-fx, -fy, -fz, -e2x, -e2y, -e2z, g[12, t], g[13, t],
                                             g[14, t], tx, ty, tz, cx, cy, cz)
                out[8, t] = r0
                out[9, t] = r1
                out[10, t] = r2
                out[11, t] = sign * r3 + penalty
            for t in range(size):
                f = _U(start + t)
                if (check_bits[t] & np.uint32(0x7F800000)) == np.uint32(0x7F800000):
                    invalid[t] |= 2
                if invalid[t]:
                    bad_ids += invalid[t] & 1
                    bad_values += invalid[t] >> 1
                    continue
                a = _U(triangles[f, 0])
                b = _U(triangles[f, 1])
                c = _U(triangles[f, 2])
                mult = np.uint32(_HASH_MIRRORED if mirrored[t] else _HASH_PRESERVING)
                ha = np.uint32(a) * mult
                hb = np.uint32(b) * mult
                hc = np.uint32(c) * mult
                count = _fan_add(tsum, extra, extra_u, plo, phi, fidx, fval, fkey, exact, th,
                                 count, a, out, 0, t, np.uint32(hb - hc))
                count = _fan_add(tsum, extra, extra_u, plo, phi, fidx, fval, fkey, exact, th,
                                 count, b, out, 4, t, np.uint32(hc - ha))
                count = _fan_add(tsum, extra, extra_u, plo, phi, fidx, fval, fkey, exact, th,
                                 count, c, out, 8, t, np.uint32(ha - hb))
        fcount[th] = count
        status[th, 0] = bad_ids
        status[th, 1] = bad_values


# fan_finish's codes for the points its branch-free loop cannot finish
_TO_EXACT = 1  # the exact pass decides (not certified)
_NO_CORNERS = 2  # unused point: fallback frame, w = +1
_ODD_NORMAL = 4  # normal not unit (or NaN): normalize it first
_SHORT_CROSS = 8  # cross(N, T) too short for B: fallback frame


@nb.njit(parallel=True, **_JIT)
def fan_finish(normals, out_t, out_t_u, out_b, out_w, exact, fidx, fval, fkey, fcount):
    """Frames of the certified points and of unused ones (fallback, w = +1), in place.

    ``out_b`` and ``out_t``/``out_t_u`` hold fan_sums' ``tsum`` and
    ``extra``/``extra_u`` on entry; each thread first adds the queued corners
    at its points. Points left to the exact pass (``exact`` may be set
    already) get ``exact[p] = 1`` (and the fallback frame until it replaces
    it). Returns the number of NaN or infinite normals.

    A branch-free loop (it vectorizes) writes every point's frame and, in
    ``exact``, a code for the few it cannot finish; a second loop finishes
    those one by one and leaves ``exact`` 0 or 1.
    """
    n = normals.shape[0]
    n_threads = fcount.shape[0]
    bad = np.zeros(n_threads, np.int64)
    for th in nb.prange(n_threads):
        plo = _U(th * n // n_threads)
        phi = _U((th + 1) * n // n_threads)
        for src in range(n_threads):
            for k in range(fcount[src]):
                p = _U(fidx[src, k])
                if plo <= p < phi:
                    out_b[p, 0] += fval[src, k, 0]
                    out_b[p, 1] += fval[src, k, 1]
                    out_b[p, 2] += fval[src, k, 2]
                    out_t[p, 0] += fval[src, k, 3]
                    out_t_u[p, 1] += fkey[src, k]
        tin = np.empty((8, _BLOCK), np.float64)  # sums and normal: copied out first,
        hin = np.empty(_BLOCK, np.uint32)  # so the arithmetic below vectorizes (the
        fout = np.empty((7, _BLOCK), np.float32)  # output rows alias the sums)
        cout = np.empty(_BLOCK, np.uint8)
        for start in range(plo, phi, _BLOCK):
            size = min(_BLOCK, phi - start)
            for t in range(size):
                p = start + t
                tin[0, t] = out_b[p, 0]
                tin[1, t] = out_b[p, 1]
                tin[2, t] = out_b[p, 2]
                tin[3, t] = out_t[p, 0]
                tin[4, t] = normals[p, 0]
                tin[5, t] = normals[p, 1]
                tin[6, t] = normals[p, 2]
                tin[7, t] = exact[p]
                hin[t] = out_t_u[p, 1]
            for t in range(size):
                tx = np.float64(tin[0, t])
                ty = np.float64(tin[1, t])
                tz = np.float64(tin[2, t])
                angle = np.float64(tin[3, t])
                nx = np.float64(tin[4, t])
                ny = np.float64(tin[5, t])
                nz = np.float64(tin[6, t])
                queued = tin[7, t] != 0
                none = (angle == 0.0) & (hin[t] == 0) & ~queued
                to_exact = (queued | (hin[t] != 0)
                            | (abs(abs(angle) - 2.0 * math.pi) > _ANGLE_TOLERANCE))
                odd = ~(abs(nx * nx + ny * ny + nz * nz - 1.0) <= 1e-5)  # NaN too
                length = math.sqrt(tx * tx + ty * ty + tz * tz)
                inv = 1.0 / length if length > 0.0 else 0.0
                tx *= inv
                ty *= inv
                tz *= inv
                w = 1.0 if angle > 0.0 else -1.0
                bx = ny * tz - nz * ty
                by = nz * tx - nx * tz
                bz = nx * ty - ny * tx
                cross = math.sqrt(bx * bx + by * by + bz * bz)
                scale = w / cross if cross > 0.0 else 0.0
                fout[0, t] = tx
                fout[1, t] = ty
                fout[2, t] = tz
                fout[3, t] = bx * scale
                fout[4, t] = by * scale
                fout[5, t] = bz * scale
                fout[6, t] = w
                cout[t] = ((_NO_CORNERS if none else (_TO_EXACT if to_exact else 0))
                           | (_ODD_NORMAL if odd else 0) | (_SHORT_CROSS if cross < 1e-6 else 0))
            for t in range(size):
                p = start + t
                out_t[p, 0] = fout[0, t]
                out_t[p, 1] = fout[1, t]
                out_t[p, 2] = fout[2, t]
                out_b[p, 0] = fout[3, t]
                out_b[p, 1] = fout[4, t]
                out_b[p, 2] = fout[5, t]
                out_w[p] = fout[6, t]
                exact[p] = cout[t]
        for p in range(plo, phi):
            code = exact[p]
            if code == 0:
                continue
            nx = np.float64(normals[p, 0])
            ny = np.float64(normals[p, 1])
            nz = np.float64(normals[p, 2])
            if code & _ODD_NORMAL:
                length2 = nx * nx + ny * ny + nz * nz
                if not math.isfinite(length2):
                    bad[th] += 1
                    nx, ny, nz, length2 = 0.0, 0.0, 1.0, 1.0
                if length2 > 0.0:
                    inv = 1.0 / math.sqrt(length2)
                    nx, ny, nz = nx * inv, ny * inv, nz * inv
                else:
                    nx, ny, nz = 0.0, 0.0, 1.0
            if code & (_NO_CORNERS | _TO_EXACT):
                exact[p] = code & _TO_EXACT
                _write_frame(out_t, out_b, out_w, p, 0.0, 0.0, 0.0, 1.0, nx, ny, nz)
            else:  # certified: B again from the normalized normal, or the fallback frame
                exact[p] = 0
                keep = (code & _ODD_NORMAL) != 0
                _write_frame(out_t, out_b, out_w, p, np.float64(out_t[p, 0]) if keep else 0.0,
                             np.float64(out_t[p, 1]) if keep else 0.0,
                             np.float64(out_t[p, 2]) if keep else 0.0,
                             np.float64(out_w[p]), nx, ny, nz)
    return bad.sum()
