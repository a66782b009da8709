// Kernels of pvtexmap.uv: bounds and moments of point clouds, the area moments of a
// surface (its centroid), planar projection, angles around an axis (spherical,
// cylindrical), and the triangles a periodic u has to fix.
#include "common.hpp"

namespace pvtexmap {
namespace {

// Serves uv._bounds: (xmin, xmax, ymin, ymax, zmin, zmax) of (N, 3) points, float64.
template <class T> std::array<double, 6> bounds(const In &points_) {
    auto points = in<T>(points_, "points", 2, 3);
    double x0 = INFINITY, y0 = INFINITY, z0 = INFINITY;
    double x1 = -INFINITY, y1 = -INFINITY, z1 = -INFINITY;
    nb::gil_scoped_release release;
#pragma omp parallel for reduction(min : x0, y0, z0) reduction(max : x1, y1, z1)
    for (int64_t i = 0; i < points.rows; ++i) {
        double x = points(i, 0), y = points(i, 1), z = points(i, 2);
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
        z0 = std::min(z0, z);
        z1 = std::max(z1, z);
    }
    return {x0, x1, y0, y1, z0, z1};
}

// Serves uv.planar_uv: sums of d and of d d^T for d = p - center, and of the rows of
// ``normals`` (zero when it has no rows), float64:
// (sx, sy, sz, xx, xy, xz, yy, yz, zz, nx, ny, nz), in one pass.
template <class T, class N>
std::array<double, 12> moments(const View<const T> &points, const double *center,
                               const View<const N> &normals) {
    double sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
    double nx = 0, ny = 0, nz = 0;
    const bool with_normals = normals.rows == points.rows;
    nb::gil_scoped_release release;
#pragma omp parallel for reduction(+ : sx, sy, sz, xx, xy, xz, yy, yz, zz, nx, ny, nz)
    for (int64_t i = 0; i < points.rows; ++i) {
        double x = points(i, 0) - center[0];
        double y = points(i, 1) - center[1];
        double z = points(i, 2) - center[2];
        sx += x;
        sy += y;
        sz += z;
        xx += x * x;
        xy += x * y;
        xz += x * z;
        yy += y * y;
        yz += y * z;
        zz += z * z;
        if (with_normals) {
            nx += normals(i, 0);
            ny += normals(i, 1);
            nz += normals(i, 2);
        }
    }
    return {sx, sy, sz, xx, xy, xz, yy, yz, zz, nx, ny, nz};
}

std::array<double, 12> moments_any(const In &points, const In &center_, const In &normals) {
    auto center = in<double>(center_, "center", 1);
    return with_float(points, "points", [&](auto p) {
        using T = decltype(p);
        auto pts = in<T>(points, "points", 2, 3);
        return with_float(normals, "normals", [&](auto q) {
            using N = decltype(q);
            return moments<T, N>(pts, center.data, in<N>(normals, "normals", 2, 3));
        });
    });
}

constexpr int kAreaBlock = 256;  // triangles per block of the vectorized area loop

// One thread's share of area_moments: the triangles lo..hi, into sums[0..4].
// Each block gathers its corners (a bad id reads point 0 and is counted), then takes
// the areas in the points' precision (the differences of near points are exact, the
// rest a relative rounding of the weight) and adds them up in float64, branch-free.
template <class T, class I>
PVTEXMAP_HOT void area_moments_thread(const T *points, const I *tri, uint64_t n, int64_t lo,
                                      int64_t hi, double *sums) {
    T corner[9][kAreaBlock];
    T twice_area[kAreaBlock];
    double ax = 0, ay = 0, az = 0, area = 0;
    int64_t bad = 0;
    for (int64_t start = lo; start < hi; start += kAreaBlock) {
        const int size = (int)std::min<int64_t>(kAreaBlock, hi - start);
        for (int k = 0; k < size; ++k) {
            const I *t = tri + 3 * (start + k);
            // negative ids become huge: one test for both ends
            const uint64_t ids[3] = {(uint64_t)t[0], (uint64_t)t[1], (uint64_t)t[2]};
            const bool ok = (ids[0] < n) & (ids[1] < n) & (ids[2] < n);
            bad += !ok;
            for (int c = 0; c < 3; ++c) {
                const T *p = points + 3 * (ok ? ids[c] : 0);
                corner[3 * c][k] = p[0];
                corner[3 * c + 1][k] = p[1];
                corner[3 * c + 2][k] = p[2];
            }
        }
#pragma omp simd
        for (int k = 0; k < size; ++k) {
            const T ux = corner[3][k] - corner[0][k], uy = corner[4][k] - corner[1][k],
                    uz = corner[5][k] - corner[2][k];
            const T vx = corner[6][k] - corner[0][k], vy = corner[7][k] - corner[1][k],
                    vz = corner[8][k] - corner[2][k];
            const T nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
            twice_area[k] = std::sqrt(nx * nx + ny * ny + nz * nz);
        }
        // three times the mean of the corners: the halves and thirds once, at the end
#pragma omp simd reduction(+ : ax, ay, az, area)
        for (int k = 0; k < size; ++k) {
            const double w = twice_area[k];
            ax += w * ((double)corner[0][k] + (double)corner[3][k] + (double)corner[6][k]);
            ay += w * ((double)corner[1][k] + (double)corner[4][k] + (double)corner[7][k]);
            az += w * ((double)corner[2][k] + (double)corner[5][k] + (double)corner[8][k]);
            area += w;
        }
    }
    sums[0] = ax / 6.0;
    sums[1] = ay / 6.0;
    sums[2] = az / 6.0;
    sums[3] = area / 2.0;
    sums[4] = (double)bad;
}

// Serves uv.centroid_sums: the sums over the triangles of A and of A times the mean of
// its corners (A the triangle's area), float64: (ax, ay, az, a), and the number of
// triangles with an id outside 0..n-1.
template <class T, class I>
std::array<double, 5> area_moments(const View<const T> &points, const View<const I> &tri) {
    const uint64_t n = (uint64_t)points.rows;
    const int64_t m = tri.rows;
    if (n == 0) return {0, 0, 0, 0, (double)m};
    const int n_threads = max_threads();
    std::vector<std::array<double, 5>> parts(n_threads);
    {
        nb::gil_scoped_release release;
#pragma omp parallel for num_threads(n_threads)
        for (int th = 0; th < n_threads; ++th)
            area_moments_thread(points.data, tri.data, n, th * m / n_threads,
                                (th + 1) * m / n_threads, parts[th].data());
    }
    std::array<double, 5> total{0, 0, 0, 0, 0};
    for (const auto &part : parts)
        for (int k = 0; k < 5; ++k) total[k] += part[k];
    return total;
}

// Serves uv.planar_uv: (min, max) of (p - origin) . axes[k] for k = 0, 1, in float64.
template <class T>
std::array<double, 4> project_ranges(const In &points_, const In &origin_, const In &axes_) {
    auto points = in<T>(points_, "points", 2, 3);
    auto o = in<double>(origin_, "origin", 1);
    auto a = in<double>(axes_, "axes", 2, 3);
    double lo0 = INFINITY, lo1 = INFINITY, hi0 = -INFINITY, hi1 = -INFINITY;
    nb::gil_scoped_release release;
#pragma omp parallel for reduction(min : lo0, lo1) reduction(max : hi0, hi1)
    for (int64_t i = 0; i < points.rows; ++i) {
        double x = points(i, 0) - o[0];
        double y = points(i, 1) - o[1];
        double z = points(i, 2) - o[2];
        double s = x * a(0, 0) + y * a(0, 1) + z * a(0, 2);
        double t = x * a(1, 0) + y * a(1, 1) + z * a(1, 2);
        lo0 = std::min(lo0, s);
        hi0 = std::max(hi0, s);
        lo1 = std::min(lo1, t);
        hi1 = std::max(hi1, t);
    }
    return {lo0, hi0, lo1, hi1};
}

// Serves uv.planar_uv: uv[i, k] = ((p_i - origin) . axes[k] - offset[k]) * scale[k],
// math in float64.
template <class T>
void project(const In &points_, const In &origin_, const In &axes_, const In &offset_,
             const In &scale_, const Out &uv_) {
    auto points = in<T>(points_, "points", 2, 3);
    auto o = in<double>(origin_, "origin", 1);
    auto a = in<double>(axes_, "axes", 2, 3);
    auto offset = in<double>(offset_, "offset", 1);
    auto scale = in<double>(scale_, "scale", 1);
    auto uv = out<float>(uv_, "uv", 2, 2);
    nb::gil_scoped_release release;
#pragma omp parallel for
    for (int64_t i = 0; i < points.rows; ++i) {
        double x = points(i, 0) - o[0];
        double y = points(i, 1) - o[1];
        double z = points(i, 2) - o[2];
        uv(i, 0) = (float)((x * a(0, 0) + y * a(0, 1) + z * a(0, 2) - offset[0]) * scale[0]);
        uv(i, 1) = (float)((x * a(1, 0) + y * a(1, 1) + z * a(1, 2) - offset[1]) * scale[1]);
    }
}

constexpr int kAngleBlock = 256;  // points per block of the vectorized angle loop

// One thread's share of around_axis: the points lo..hi. Returns the non-finite count.
template <class T>
PVTEXMAP_HOT int64_t around_axis_thread(const T *points, const T *c, const T *f, bool spherical,
                                        double tolerance, double rounding, float *uv,
                                        bool *on_axis, int64_t lo, int64_t hi) {
    const float inv_two_pi = (float)(0.5 / kPi);
    const float inv_pi = (float)(1.0 / kPi);
    const float two_pi = (float)(2 * kPi);
    // x, y, z (as points), x^2 + z^2 (float64: the float32 square overflows from 1.8e19,
    // well inside the 1e37 accepted), the rounding of the offset
    double local[5][kAngleBlock];
    const double c_size = std::max(std::fabs((double)c[0]),
                                   std::max(std::fabs((double)c[1]), std::fabs((double)c[2])));
    float angles[2][kAngleBlock];
    bool finite[kAngleBlock];
    int64_t non_finite = 0;
    for (int64_t start = lo; start < hi; start += kAngleBlock) {
        const int size = (int)std::min<int64_t>(kAngleBlock, hi - start);
        for (int t = 0; t < size; ++t) {
            const T *p = points + 3 * (start + t);
            T px = p[0] - c[0], py = p[1] - c[1], pz = p[2] - c[2];
            // NaN fails too; the angles of such points are garbage, never stored
            finite[t] = (std::fabs(px) < 1e37) & (std::fabs(py) < 1e37) & (std::fabs(pz) < 1e37);
            T x = f[0] * px + f[1] * py + f[2] * pz;
            T z = f[6] * px + f[7] * py + f[8] * pz;
            local[0][t] = x;
            local[1][t] = f[3] * px + f[4] * py + f[5] * pz;
            local[2][t] = z;
            local[3][t] = (double)x * x + (double)z * z;
            const double p_size = std::max(std::fabs((double)p[0]),
                                           std::max(std::fabs((double)p[1]),
                                                    std::fabs((double)p[2])));
            local[4][t] = rounding * (p_size + c_size);
        }
#pragma omp simd
        for (int t = 0; t < size; ++t) {
            float phi = atan2f_poly((float)local[2][t], (float)local[0][t]);
            phi = phi < 0.0f ? phi + two_pi : phi;
            angles[0][t] = 1.0f - phi * inv_two_pi;
            float theta = atan2f_poly((float)std::sqrt(local[3][t]), (float)local[1][t]);
            angles[1][t] = 1.0f - theta * inv_pi;
        }
        for (int t = 0; t < size; ++t) {
            const int64_t i = start + t;
            if (!finite[t]) {
                ++non_finite;
                uv[2 * i] = 0.0f;
                uv[2 * i + 1] = 0.0f;
                on_axis[i] = true;
                continue;
            }
            double y = local[1][t];
            double h2 = local[3][t];
            double r2 = h2 + y * y;
            const double rounded = local[4][t];  // squares: no root per point
            const bool axis = (h2 <= tolerance * tolerance * r2) | (h2 <= rounded * rounded);
            on_axis[i] = axis;
            uv[2 * i] = axis ? 1.0f : angles[0][t];  // the u of phi = atan2(0, 0) = 0
            if (spherical)  // a point at the centre has no direction: on the equator
                uv[2 * i + 1] = r2 == 0 ? 0.5f : angles[1][t];
            else
                uv[2 * i + 1] = (float)y;
        }
    }
    return non_finite;
}

// Serves uv.spherical_uv and uv.cylindrical_uv: fill ``uv`` (N, 2) with u around
// frame[1] and the second coordinate.
//
// ``center`` and ``frame`` (rows: the local x, up and z axes) have the dtype of the
// points; the offsets from the centre are taken in that precision and the angles in
// float32 (the precision of the output). u = 1 - phi / 2 pi with phi = atan2(z, x)
// in [0, 2 pi); the second coordinate is 1 - theta / pi (spherical; theta =
// acos(y / r), evaluated as atan2(hypot(x, z), y), which stays accurate near the
// poles) or the raw height along the axis. on_axis[i] marks points whose angle is
// undefined (their u is 1, as on the axis itself): within ``tolerance`` times their
// distance from the centre of the axis, or within ``rounding`` times the largest
// coordinate of the point and of the centre (the error of the offset itself); a
// point at the centre (spherical: it has no direction) is on the axis, with v = 0.5.
// Returns the number of points with a NaN or infinite offset, or one beyond 1e37
// (outside float32, in which the angles are taken).
//
// Each of n_threads chunks takes a range of points in blocks: the offsets first,
// then the angles of the whole block (branch-free, so it vectorizes), then the
// stores and the tests.
template <class T>
int64_t around_axis(const In &points_, const In &center_, const In &frame_, bool spherical,
                    double tolerance, double rounding, const Out &uv_, const Out &on_axis_,
                    int n_threads) {
    auto points = in<T>(points_, "points", 2, 3);
    auto c = in<T>(center_, "center", 1);
    auto f = in<T>(frame_, "frame", 2, 3);
    auto uv = out<float>(uv_, "uv", 2, 2);
    auto on_axis = out<bool>(on_axis_, "on_axis", 1);
    const int64_t n = points.rows;
    if (uv.rows != n || on_axis.rows != n || c.rows != 3 || f.rows != 3)
        throw nb::type_error("around_axis: uv and on_axis need one row per point");
    int64_t non_finite = 0;
    nb::gil_scoped_release release;
#pragma omp parallel for num_threads(n_threads) reduction(+ : non_finite)
    for (int th = 0; th < n_threads; ++th)
        non_finite += around_axis_thread(points.data, c.data, f.data, spherical, tolerance,
                                         rounding, uv.data, on_axis.data, th * n / n_threads,
                                         (th + 1) * n / n_threads);
    return non_finite;
}

constexpr int64_t kScanBlock = 256;  // small: blocks with a hit are scanned again, serially

// Whether a triangle touches the axis or its u spans more than ``span`` (no
// short-circuit: the scan stays branch-free). Differences are taken in the uv dtype.
template <class U>
PVTEXMAP_INLINE bool needs_fix(const U *uv, const bool *on_axis, U span, uint64_t a, uint64_t b,
                               uint64_t c) {
    U ua = uv[2 * a], ub = uv[2 * b], uc = uv[2 * c];
    U hi = std::max(ua, std::max(ub, uc));
    U lo = std::min(ua, std::min(ub, uc));
    return on_axis[a] | on_axis[b] | on_axis[c] | (hi - lo > span);
}

// One thread's share of periodic_triangles' count: the hits per block of the blocks
// lo..hi, and the number of triangles with an id outside 0..n-1.
template <class I, class U>
PVTEXMAP_HOT int64_t count_periodic(const I *tri, const U *uv, const bool *on_axis, U span,
                                    uint64_t n, int64_t m, int64_t lo, int64_t hi, int64_t *hits) {
    int64_t bad = 0;
    for (int64_t blk = lo; blk < hi; ++blk) {
        int64_t count = 0;
        const int64_t end = std::min(m, (blk + 1) * kScanBlock);
        for (int64_t t = blk * kScanBlock; t < end; ++t) {
            // negative ids become huge: one test for both ends
            uint64_t a = (uint64_t)tri[3 * t], b = (uint64_t)tri[3 * t + 1],
                     c = (uint64_t)tri[3 * t + 2];
            bool ok = (a < n) & (b < n) & (c < n);
            if (!ok) a = b = c = 0;
            count += needs_fix(uv, on_axis, span, a, b, c);
            bad += !ok;
        }
        hits[blk] = count;
    }
    return bad;
}

// Serves uv.wrap_corners: ids of the triangles whose u spans more than ``span`` (the
// u wrap, or the axis through them) or that touch an axis point, or None if a point
// id is out of range. Blocks of triangles are counted in
// parallel, without branches (a bad id is counted and read as point 0); only blocks
// with a hit are scanned again to collect the ids.
template <class I, class U>
nb::object periodic_triangles(const In &triangles_, const In &uv_, const In &on_axis_,
                              double span_) {
    auto tri = in<I>(triangles_, "triangles", 2, 3);
    auto uv = in<U>(uv_, "uv", 2, 2);
    auto on_axis = in<bool>(on_axis_, "on_axis", 1);
    const uint64_t n = (uint64_t)uv.rows;
    const int64_t m = tri.rows;
    const U span = (U)span_;
    if (on_axis.rows != uv.rows) throw nb::type_error("on_axis must have one entry per uv row");
    if (n == 0) {  // no point to read in place of a bad id
        if (m) return nb::none();
        return nb::cast(to_numpy(std::vector<int64_t>{}));
    }
    const int64_t n_blocks = (m + kScanBlock - 1) / kScanBlock;
    std::vector<int64_t> hits(n_blocks);
    int64_t bad = 0;
    std::vector<int64_t> ids;
    {
        nb::gil_scoped_release release;
        const int n_threads = max_threads();
#pragma omp parallel for num_threads(n_threads) reduction(+ : bad)
        for (int th = 0; th < n_threads; ++th)
            bad += count_periodic(tri.data, uv.data, on_axis.data, span, n, m,
                                  th * n_blocks / n_threads, (th + 1) * n_blocks / n_threads,
                                  hits.data());
        if (bad == 0) {
            int64_t total = 0;
            for (int64_t h : hits) total += h;
            ids.reserve(total);
            for (int64_t blk = 0; blk < n_blocks; ++blk) {
                if (!hits[blk]) continue;
                const int64_t end = std::min(m, (blk + 1) * kScanBlock);
                for (int64_t t = blk * kScanBlock; t < end; ++t)
                    if (needs_fix(uv.data, on_axis.data, span, tri(t, 0), tri(t, 1), tri(t, 2)))
                        ids.push_back(t);
            }
        }
    }
    if (bad) return nb::none();
    return nb::cast(to_numpy(std::move(ids)));
}

}  // namespace

void bind_uv(nb::module_ &m) {
    m.def("bounds", [](const In &p) {
        return with_float(p, "points", [&](auto t) { return bounds<decltype(t)>(p); });
    }, "points"_a);
    m.def("moments", &moments_any, "points"_a, "center"_a, "normals"_a);
    m.def("area_moments", [](const In &p, const In &tri) {
        return with_float(p, "points", [&](auto t) {
            using T = decltype(t);
            return with_index(tri, "triangles", [&](auto i) {
                using I = decltype(i);
                return area_moments<T, I>(in<T>(p, "points", 2, 3), in<I>(tri, "triangles", 2, 3));
            });
        });
    }, "points"_a, "triangles"_a);
    m.def("project_ranges", [](const In &p, const In &o, const In &a) {
        return with_float(p, "points", [&](auto t) { return project_ranges<decltype(t)>(p, o, a); });
    }, "points"_a, "origin"_a, "axes"_a);
    m.def("project", [](const In &p, const In &o, const In &a, const In &off, const In &s,
                        const Out &uv) {
        with_float(p, "points", [&](auto t) { project<decltype(t)>(p, o, a, off, s, uv); });
    }, "points"_a, "origin"_a, "axes"_a, "offset"_a, "scale"_a, "uv"_a);
    m.def("around_axis", [](const In &p, const In &c, const In &f, bool spherical,
                            double tolerance, double rounding, const Out &uv, const Out &on_axis,
                            int n_threads) {
        return with_float(p, "points", [&](auto t) {
            return around_axis<decltype(t)>(p, c, f, spherical, tolerance, rounding, uv, on_axis,
                                            n_threads);
        });
    }, "points"_a, "center"_a, "frame"_a, "spherical"_a, "tolerance"_a, "rounding"_a, "uv"_a,
       "on_axis"_a, "n_threads"_a);
    m.def("periodic_triangles", [](const In &tri, const In &uv, const In &on_axis, double span) {
        return with_index(tri, "triangles", [&](auto i) {
            return with_float(uv, "uv", [&](auto u) {
                return periodic_triangles<decltype(i), decltype(u)>(tri, uv, on_axis, span);
            });
        });
    }, "triangles"_a, "uv"_a, "on_axis"_a, "span"_a);
}

}  // namespace pvtexmap
