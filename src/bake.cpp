// Kernels of pvtexmap.bake: the UV rasterizer and the normal-map baker, which looks
// up each texel's surface point on the detailed mesh with the BVH's line query
// (bvh.hpp).
//
// Texel (row, col) of a W x H image is centred on u = (col + 0.5) / W,
// v = 1 - (row + 0.5) / H (docs/conventions.rst). The rasterizer works in texel space,
// s = u W, t = (1 - v) H, where that centre is (col + 0.5, row + 0.5). Texture
// coordinates repeat, so the part of a triangle past an edge of the image covers the
// texels at the opposite edge. Texel and triangle geometry is float64 (the BVH's boxes
// are float, widened past their rounding), and no result depends on the thread count,
// the order threads run in or the CPU build.
#include "bvh.hpp"

namespace pvtexmap {

// Texel flags of the bake mask; the values are pvtexmap.names.TEXEL_*.
constexpr uint8_t kCovered = 1;  // the texel centre lies in a triangle
constexpr uint8_t kPadding = 2;  // filled from a chart at most ``padding`` texels away
constexpr uint8_t kMissed = 4;   // the bake found no surface within max_distance

// A padded texel takes the barycentric coordinates of its centre in the nearest
// triangle, extrapolated, so baked values continue smoothly past the chart's edge
// (a bilinear lookup near the edge then reads the values a larger chart would have).
// Extrapolating further than this many triangle heights (a sliver) would amplify the
// vertex values' differences, so there the texel takes the nearest point of the
// triangle instead.
constexpr double kMaxExtrapolation = 1.0;

// The rasterizer's output: triangle (H, W) int32 (-1: none), barycentric (H, W, 3)
// float64, mask (H, W) uint8 of kCovered / kPadding.
struct Raster {
    Out triangle, barycentric, mask;
};

// The normal-map bake's inputs and outputs. The raster (triangle, barycentric) of
// the low mesh; the low mesh's points, triangles (int64), normals, tangents and
// handedness (float64; tangents and handedness may be empty for object space). The
// high mesh is the BVH, built with its normals. Output: normals (H, W, 3) float32
// and the mask, where kMissed is set; optionally (for the nearest hit over several
// pieces of the high mesh) each texel's hit: |t| (H, W) float64 (+inf: none) and the
// triangle id (H, W) int64 (-1).
struct NormalBake {
    In triangle, barycentric;
    In points, triangles, normals, tangents, handedness;
    Out normals_out, mask, distance_out, triangle_out;
};

// The hemisphere bakes' arrays: per point (a texel's point on the detailed mesh) its
// position and normal (float64, the normal need not be unit); out: the value
// (float64: the unoccluded fraction, or the thickness) and, for occlusion, the bent
// normal (float64, object space; may be empty).
struct RayFan {
    In origins, normals;
    Out values, bent;
};

namespace {

// i folded into 0..n-1; the rasterizer's indices are at most one period off
inline int64_t wrap_index(int64_t i, int64_t n) { return i < 0 ? i + n : (i >= n ? i - n : i); }

// ----------------------------------------------------------------------------
// UV rasterizer
// ----------------------------------------------------------------------------

// A triangle's corners in texel space, moved by whole tiles so its lowest u and v
// fall in [0, 1): (s, t) per corner and twice its signed area.
struct TexelTriangle {
    double s[3], t[3], area;
};

template <class U, class I>
inline bool texel_triangle(const View<const U> &uv, const View<const I> &tri, int64_t f, int64_t w,
                           int64_t h, TexelTriangle &out) {
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) {
        int64_t p = tri(f, k);
        u[k] = uv(p, 0);
        v[k] = uv(p, 1);
    }
    double ku = std::floor(std::min(u[0], std::min(u[1], u[2])));
    double kv = std::floor(std::min(v[0], std::min(v[1], v[2])));
    for (int k = 0; k < 3; ++k) {
        out.s[k] = (u[k] - ku) * (double)w;
        out.t[k] = (1.0 - (v[k] - kv)) * (double)h;
    }
    out.area = (out.s[1] - out.s[0]) * (out.t[2] - out.t[0]) -
               (out.t[1] - out.t[0]) * (out.s[2] - out.s[0]);
    return out.area != 0.0 && std::isfinite(out.area);
}

// (b - a) x (p - a), evaluated from the endpoint that sorts first, so the two
// triangles sharing an edge get exactly opposite values: a texel centre on the edge
// lies in one of them (the first, in triangle order), never in neither.
inline double edge_function(double ax, double ay, double bx, double by, double px, double py) {
    bool flip = bx < ax || (bx == ax && by < ay);
    if (flip) {
        std::swap(ax, bx);
        std::swap(ay, by);
    }
    double e = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
    return flip ? -e : e;
}

inline void edge_functions(const TexelTriangle &T, double ps, double pt, double e[3]) {
    e[0] = edge_function(T.s[1], T.t[1], T.s[2], T.t[2], ps, pt);
    e[1] = edge_function(T.s[2], T.t[2], T.s[0], T.t[0], ps, pt);
    e[2] = edge_function(T.s[0], T.t[0], T.s[1], T.t[1], ps, pt);
}

// One band of rows (r0..r1) of the coverage pass: every triangle in id order writes
// the texels whose centre it contains and no earlier triangle took.
template <class U, class I>
PVTEXMAP_HOT void cover_rows(const View<const U> &uv, const View<const I> &tri, int64_t w, int64_t h,
                             int32_t *out_tri, double *out_bary, uint8_t *out_mask, int64_t r0,
                             int64_t r1) {
    TexelTriangle T;
    for (int64_t f = 0; f < tri.rows; ++f) {
        if (!texel_triangle(uv, tri, f, w, h, T)) continue;
        double smin = std::min(T.s[0], std::min(T.s[1], T.s[2]));
        double smax = std::max(T.s[0], std::max(T.s[1], T.s[2]));
        double tmin = std::min(T.t[0], std::min(T.t[1], T.t[2]));
        double tmax = std::max(T.t[0], std::max(T.t[1], T.t[2]));
        int64_t c0 = (int64_t)std::ceil(smin - 0.5), c1 = (int64_t)std::floor(smax - 0.5);
        int64_t q0 = (int64_t)std::ceil(tmin - 0.5), q1 = (int64_t)std::floor(tmax - 0.5);
        if (c0 > c1 || q0 > q1) continue;
        if (q0 >= 0 && q1 < h) {  // no wrap in t: only the rows of this band
            q0 = std::max(q0, r0);
            q1 = std::min(q1, r1 - 1);
        }
        for (int64_t q = q0; q <= q1; ++q) {
            int64_t row = wrap_index(q, h);
            if (row < r0 || row >= r1) continue;
            double pt = (double)q + 0.5;
            for (int64_t c = c0; c <= c1; ++c) {
                double e[3];
                edge_functions(T, (double)c + 0.5, pt, e);
                bool inside = T.area > 0.0 ? (e[0] >= 0.0 && e[1] >= 0.0 && e[2] >= 0.0)
                                           : (e[0] <= 0.0 && e[1] <= 0.0 && e[2] <= 0.0);
                if (!inside) continue;
                int64_t texel = row * w + wrap_index(c, w);
                if (out_tri[texel] >= 0) continue;
                out_tri[texel] = (int32_t)f;
                for (int k = 0; k < 3; ++k) out_bary[3 * texel + k] = e[k] / T.area;
                out_mask[texel] = kCovered;
            }
        }
    }
}

// Closest point of segment a-b to p: its parameter along the segment and the
// squared distance.
inline double segment_closest(double as, double at, double bs, double bt, double ps, double pt,
                              double &lambda) {
    double ds = bs - as, dt = bt - at;
    double length2 = ds * ds + dt * dt;
    lambda = length2 > 0.0 ? ((ps - as) * ds + (pt - at) * dt) / length2 : 0.0;
    lambda = std::min(1.0, std::max(0.0, lambda));
    double es = as + lambda * ds - ps, et = at + lambda * dt - pt;
    return es * es + et * et;
}

// Squared texel-space distance from the centre (ps, pt) to triangle T, and the
// barycentric coordinates the padded texel gets (see kMaxExtrapolation). The centre
// is first moved by whole tiles to the triangle's side (texture coordinates repeat).
inline double padding_coordinates(const TexelTriangle &T, double ps, double pt, int64_t w, int64_t h,
                                  double b[3]) {
    double cs = (T.s[0] + T.s[1] + T.s[2]) / 3.0, ct = (T.t[0] + T.t[1] + T.t[2]) / 3.0;
    ps += (double)w * std::round((cs - ps) / (double)w);
    pt += (double)h * std::round((ct - pt) / (double)h);
    double e[3];
    edge_functions(T, ps, pt, e);
    for (int k = 0; k < 3; ++k) b[k] = e[k] / T.area;
    double best = std::numeric_limits<double>::infinity(), best_lambda = 0.0;
    int best_edge = 0;
    for (int k = 0; k < 3; ++k) {  // edge k runs from corner k to corner k + 1
        int j = (k + 1) % 3;
        double lambda;
        double d2 = segment_closest(T.s[k], T.t[k], T.s[j], T.t[j], ps, pt, lambda);
        if (d2 < best) {
            best = d2;
            best_edge = k;
            best_lambda = lambda;
        }
    }
    if (b[0] >= 0.0 && b[1] >= 0.0 && b[2] >= 0.0) return 0.0;
    if (std::min(b[0], std::min(b[1], b[2])) < -kMaxExtrapolation || !std::isfinite(b[0] + b[1] + b[2])) {
        b[0] = b[1] = b[2] = 0.0;
        b[best_edge] = 1.0 - best_lambda;
        b[(best_edge + 1) % 3] = best_lambda;
    }
    return best;
}

constexpr uint8_t kNoRing = 255;

// One ring of padding: every texel not yet reached with a neighbour
// (8-connected, wrapping) in ring ``ring - 1`` picks the nearest of those neighbours'
// triangles (the lower id on a tie) and its coordinates; ``choice`` records the pick
// (-1: none), committed after the whole ring, so a ring reads only earlier ones.
template <class U, class I>
PVTEXMAP_HOT int64_t padding_ring(const View<const U> &uv, const View<const I> &tri, int64_t w,
                                  int64_t h, const int32_t *in_tri, const uint8_t *rings,
                                  uint8_t ring, int32_t *choice, double *out_bary) {
    int64_t picked = 0;
    TexelTriangle T;
    for (int64_t row = 0; row < h; ++row) {
        for (int64_t col = 0; col < w; ++col) {
            int64_t texel = row * w + col;
            choice[texel] = -1;
            if (rings[texel] != kNoRing) continue;
            int32_t seen[8];
            int n_seen = 0;
            double best = std::numeric_limits<double>::infinity();
            int32_t best_f = -1;
            double best_b[3] = {0.0, 0.0, 0.0};
            for (int dr = -1; dr <= 1; ++dr) {
                for (int dc = -1; dc <= 1; ++dc) {
                    if (dr == 0 && dc == 0) continue;
                    int64_t other = wrap_index(row + dr, h) * w + wrap_index(col + dc, w);
                    if (rings[other] != ring - 1) continue;
                    int32_t f = in_tri[other];
                    bool again = false;
                    for (int k = 0; k < n_seen; ++k) again |= seen[k] == f;
                    if (again) continue;
                    seen[n_seen++] = f;
                    texel_triangle(uv, tri, f, w, h, T);  // it covered a texel: not degenerate
                    double b[3];
                    double d2 = padding_coordinates(T, (double)col + 0.5, (double)row + 0.5, w, h, b);
                    if (d2 < best || (d2 == best && f < best_f)) {
                        best = d2;
                        best_f = f;
                        for (int k = 0; k < 3; ++k) best_b[k] = b[k];
                    }
                }
            }
            if (best_f < 0) continue;
            choice[texel] = best_f;
            for (int k = 0; k < 3; ++k) out_bary[3 * texel + k] = best_b[k];
            ++picked;
        }
    }
    return picked;
}

// Serves bake.rasterize_uv: which triangle covers each texel centre, its barycentric
// coordinates, and ``padding`` rings of dilation around the charts.
template <class U, class I>
void rasterize(const In &uv_, const In &tri_, const Raster &raster, int64_t padding) {
    auto uv = in<U>(uv_, "uv", 2, 2);
    auto tri = in<I>(tri_, "triangles", 2, 3);
    auto out_tri = out<int32_t>(raster.triangle, "triangle", 2);
    auto out_bary = out<double>(raster.barycentric, "barycentric", 3);
    auto out_mask = out<uint8_t>(raster.mask, "mask", 2);
    const int64_t h = out_tri.rows, w = out_tri.cols;
    if (h == 0 || w == 0) throw nb::value_error("the image is empty");
    if (out_bary.rows != h || out_bary.cols != 3 * w || out_mask.rows != h || out_mask.cols != w)
        throw nb::type_error("rasterize: the raster arrays must share one (H, W) shape");
    if (tri.rows >= (int64_t)std::numeric_limits<int32_t>::max())
        throw nb::value_error("too many triangles for the rasterizer (at most 2**31 - 2)");
    if (padding < 0 || padding >= kNoRing) throw nb::value_error("padding out of range");
    for (int64_t i = 0; i < tri.rows * 3; ++i)
        if (tri.data[i] < 0 || tri.data[i] >= uv.rows)
            throw nb::value_error("triangles refer to points outside uv");
    const int n_threads = max_threads();
    const int64_t n_texels = h * w;
    nb::gil_scoped_release release;
    std::fill(out_tri.data, out_tri.data + n_texels, -1);
    std::fill(out_bary.data, out_bary.data + 3 * n_texels, 0.0);
    std::fill(out_mask.data, out_mask.data + n_texels, (uint8_t)0);
    // bands of rows: every band reads all triangles (a cheap bounding-box test for most)
    const int64_t n_bands = std::min<int64_t>(h, 4 * (int64_t)n_threads);
#pragma omp parallel for num_threads(n_threads) schedule(dynamic, 1)
    for (int64_t band = 0; band < n_bands; ++band)
        cover_rows(uv, tri, w, h, out_tri.data, out_bary.data, out_mask.data, band * h / n_bands,
                   (band + 1) * h / n_bands);
    if (padding == 0) return;
    // The rings run on one thread: each needs the one before it everywhere, and on a busy
    // machine a barrier per ring cost more than the rings themselves.
    std::vector<uint8_t> rings(n_texels);
    std::vector<int32_t> choice(n_texels);
    for (int64_t i = 0; i < n_texels; ++i) rings[i] = out_tri.data[i] >= 0 ? 0 : kNoRing;
    for (int64_t ring = 1; ring <= padding; ++ring) {
        if (padding_ring(uv, tri, w, h, out_tri.data, rings.data(), (uint8_t)ring, choice.data(),
                         out_bary.data) == 0)
            break;
        for (int64_t i = 0; i < n_texels; ++i) {
            if (choice[i] < 0) continue;
            out_tri.data[i] = choice[i];
            out_mask.data[i] = kPadding;
            rings[i] = (uint8_t)ring;
        }
    }
}

// ----------------------------------------------------------------------------
// The normal-map baker
// ----------------------------------------------------------------------------

struct BakeViews {
    View<const int32_t> triangle;
    View<const double> barycentric, points, normals, tangents, handedness;
    View<const int64_t> triangles;
    View<float> normals_out;
    View<uint8_t> mask;
    View<double> distance_out;  // empty: not asked for
    View<int64_t> triangle_out;
    bool tangent_space;
};

inline void lerp3(const View<const double> &values, const int64_t *ids, const double *b, double *r) {
    for (int k = 0; k < 3; ++k)
        r[k] = b[0] * values(ids[0], k) + b[1] * values(ids[1], k) + b[2] * values(ids[2], k);
}

inline void cross(const double *a, const double *b, double *r) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

inline double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

inline bool normalize3(double *a) {
    double length = std::sqrt(dot3(a, a));
    if (!(length > 0.0) || !std::isfinite(length)) return false;
    for (int k = 0; k < 3; ++k) a[k] /= length;
    return true;
}

// (x, y, z) with normalize(x T + y B + z N) = unit vector ``world``, for the decoder's T
// and N (interpolated at barycentric ``b`` of the triangle with corners ``ids``, not
// normalized; ``n`` is N) and B = w cross(N, T): the inverse of [T B N] by cross
// products, times det = w |N x T|^2, whose sign is w's. Flat where that has no length.
inline void tangent_coordinates(const BakeViews &v, const int64_t *ids, const double *b,
                                const double *n, const double *world, double *result) {
    double t[3], bt[3], r[3];
    lerp3(v.tangents, ids, b, t);
    double w = b[0] * v.handedness[ids[0]] + b[1] * v.handedness[ids[1]] +
               b[2] * v.handedness[ids[2]] < 0.0 ? -1.0 : 1.0;
    cross(n, t, bt);
    for (int k = 0; k < 3; ++k) bt[k] *= w;
    cross(bt, n, r);
    result[0] = w * dot3(r, world);
    cross(n, t, r);
    result[1] = w * dot3(r, world);
    cross(t, bt, r);
    result[2] = w * dot3(r, world);
    if (!normalize3(result)) result[0] = 0.0, result[1] = 0.0, result[2] = 1.0;
}

// Texels lo..hi (in row order) of bake_normals. A texel of a triangle the low mesh
// does not have (the core checks the raster first) is left flat rather than read.
PVTEXMAP_HOT void bake_texels(const Bvh &bvh, const BakeViews &v, double limit, int64_t lo, int64_t hi,
                                 Stack &stack) {
    const int64_t m = v.triangles.rows;
    for (int64_t texel = lo; texel < hi; ++texel) {
        float *o = v.normals_out.data + 3 * texel;
        int64_t f = v.triangle[texel];
        double result[3] = {0.0, 0.0, 1.0};  // flat
        if (v.distance_out.data) v.distance_out[texel] = INFINITY, v.triangle_out[texel] = -1;
        if (f < 0 || f >= m) {
            for (int k = 0; k < 3; ++k) o[k] = (float)result[k];
            continue;
        }
        const int64_t *ids = v.triangles.row(f);
        const double *b = v.barycentric.data + 3 * texel;
        double p[3], n[3], dir[3];
        lerp3(v.points, ids, b, p);
        lerp3(v.normals, ids, b, n);
        for (int k = 0; k < 3; ++k) dir[k] = n[k];
        bool found = false;
        if (normalize3(dir)) {
            Hit hit = nearest_on_line(bvh, p, dir, -limit, limit, stack);
            if (v.distance_out.data && hit.prim >= 0)
                v.distance_out[texel] = std::fabs(hit.t), v.triangle_out[texel] = bvh.ids[hit.prim];
            if (hit.prim >= 0) {
                const double hb[3] = {1.0 - hit.u - hit.v, hit.u, hit.v};
                const double *corner = bvh.normals.data() + 9 * hit.prim;
                double high[3];
                for (int k = 0; k < 3; ++k)
                    high[k] = hb[0] * corner[k] + hb[1] * corner[3 + k] + hb[2] * corner[6 + k];
                if (!normalize3(high)) {  // zero normals: the triangle's own
                    const double *q = bvh.prims.data() + 9 * hit.prim;
                    cross(q + 3, q + 6, high);
                }
                found = normalize3(high);
                if (found && !v.tangent_space) {
                    for (int k = 0; k < 3; ++k) result[k] = high[k];
                } else if (found) {
                    tangent_coordinates(v, ids, b, n, high, result);
                }
            }
        }
        if (!found) {
            v.mask[texel] |= kMissed;
            if (!v.tangent_space && normalize3(n)) result[0] = n[0], result[1] = n[1], result[2] = n[2];
        }
        for (int k = 0; k < 3; ++k) o[k] = (float)result[k];
    }
}

constexpr int64_t kTexelChunk = 1024;  // texels per scheduling chunk (rows vary in cost)

// Serves bake.bake_normals: per texel, the low mesh's position and normal, the nearest
// hit on the high mesh along that normal (either way, |t| <= limit), and the high
// mesh's interpolated normal there, in tangent space (the inverse of the decoder's
// frame) or object space. Misses keep the flat normal and get kMissed.
BakeViews normal_bake_views(const NormalBake &a, bool tangent_space) {
    BakeViews v{in<int32_t>(a.triangle, "triangle", 2),
                in<double>(a.barycentric, "barycentric", 3),
                in<double>(a.points, "points", 2, 3),
                in<double>(a.normals, "normals", 2, 3),
                tangent_space ? in<double>(a.tangents, "tangents", 2, 3) : View<const double>{},
                tangent_space ? in<double>(a.handedness, "handedness", 1) : View<const double>{},
                in<int64_t>(a.triangles, "triangles", 2, 3),
                out<float>(a.normals_out, "normals_out", 3),
                out<uint8_t>(a.mask, "mask", 2),
                a.distance_out.is_valid() ? out<double>(a.distance_out, "distance_out", 2)
                                          : View<double>{},
                a.distance_out.is_valid() ? out<int64_t>(a.triangle_out, "triangle_out", 2)
                                          : View<int64_t>{},
                tangent_space};
    const int64_t n_texels = v.triangle.rows * v.triangle.cols;
    if (v.distance_out.data && (v.distance_out.rows * v.distance_out.cols != n_texels ||
                                v.triangle_out.rows * v.triangle_out.cols != n_texels))
        throw nb::type_error("bake_normals: the hit arrays must have the raster's (H, W) shape");
    if (v.barycentric.rows * v.barycentric.cols != 3 * n_texels || v.mask.rows * v.mask.cols != n_texels ||
        v.normals_out.rows * v.normals_out.cols != 3 * n_texels)
        throw nb::type_error("bake_normals: the raster and output arrays must share one (H, W) shape");
    const int64_t n = v.points.rows;
    if (v.normals.rows != n || (tangent_space && (v.tangents.rows != n || v.handedness.rows != n)))
        throw nb::type_error("bake_normals: one normal, tangent and handedness per point");
    for (int64_t i = 0; i < v.triangles.rows * 3; ++i)
        if (v.triangles.data[i] < 0 || v.triangles.data[i] >= n)
            throw nb::value_error("triangles refer to point ids outside the points");
    return v;
}

void bake_normals(const Bvh &bvh, const NormalBake &a, double limit, bool tangent_space) {
    const BakeViews v = normal_bake_views(a, tangent_space);
    const int64_t n_texels = v.triangle.rows * v.triangle.cols;
    if (bvh.normals.size() != 9 * bvh.ids.size())
        throw nb::type_error("bake_normals: the BVH needs the high mesh's normals");
    const int64_t n_chunks = (n_texels + kTexelChunk - 1) / kTexelChunk;
    nb::gil_scoped_release release;
#pragma omp parallel
    {
        Stack stack(bvh);
#pragma omp for schedule(dynamic, 1)
        for (int64_t c = 0; c < n_chunks; ++c)
            bake_texels(bvh, v, limit, c * kTexelChunk, std::min(n_texels, (c + 1) * kTexelChunk), stack);
    }
}

// Serves bake.tangent_space: the object-space unit vectors in ``normals_out`` (per texel
// of the raster) rewritten in the texel's tangent frame, as bake_normals writes its
// hits; texels of no triangle are left as they are.
void tangent_space(const NormalBake &a) {
    const BakeViews v = normal_bake_views(a, true);
    const int64_t n_texels = v.triangle.rows * v.triangle.cols, m = v.triangles.rows;
    nb::gil_scoped_release release;
#pragma omp parallel for schedule(static)
    for (int64_t texel = 0; texel < n_texels; ++texel) {
        int64_t f = v.triangle[texel];
        if (f < 0 || f >= m) continue;
        const int64_t *ids = v.triangles.row(f);
        const double *b = v.barycentric.data + 3 * texel;
        float *o = v.normals_out.data + 3 * texel;
        double n[3], world[3] = {o[0], o[1], o[2]}, result[3];
        lerp3(v.normals, ids, b, n);
        if (!normalize3(world)) continue;
        tangent_coordinates(v, ids, b, n, world, result);
        for (int k = 0; k < 3; ++k) o[k] = (float)result[k];
    }
}

// ----------------------------------------------------------------------------
// Hemisphere bakes: ambient occlusion and thickness
// ----------------------------------------------------------------------------

// Whether the segment o + t d, lo <= t <= hi, meets any triangle: the traversal of
// nearest_on_line (bvh.hpp) that stops at the first hit, whichever it is (the answer
// does not depend on which).
PVTEXMAP_INLINE bool any_hit(const Bvh &bvh, const double *o, const double *d, double lo, double hi,
                             Stack &stack) {
    const float pad = query_pad(bvh, o);
    float near[3], far[3], inv[3];
    for (int k = 0; k < 3; ++k) {
        near[k] = (float)o[k] + pad;
        far[k] = (float)o[k] - pad;
        float dk = (float)d[k];
        inv[k] = 1.0f / (std::fabs(dk) < kTinyDirection ? std::copysign(kTinyDirection, dk) : dk);
    }
    const float lo_f = float_down(lo), hi_f = float_up(hi);
    int top = 0;
    stack.nodes[top++] = 0;
    while (top > 0) {
        const Node4 &n = bvh.nodes[stack.nodes[--top]];
        float dist[4];
        bool ok[4];
        line_boxes(n, near, far, inv, lo_f, hi_f, dist, ok);
        for (int c = 0; c < 4; ++c) {
            if (!ok[c]) continue;
            if (n.count[c] == 0) {
                stack.nodes[top++] = n.child[c];
                continue;
            }
            for (int32_t p = n.child[c]; p < n.child[c] + n.count[c]; ++p) {
                double t, u, v;
                if (line_triangle(bvh.prims.data() + 9 * (int64_t)p, o, d, t, u, v) && t >= lo &&
                    t <= hi)
                    return true;
            }
        }
    }
    return false;
}

// SplitMix64: the per-point random shift of the sample lattice, from ``seed`` and the
// point's index alone (so no result depends on which thread runs the point).
inline uint64_t splitmix64(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}
inline double unit_interval(uint64_t x) { return (double)(x >> 11) * 0x1p-53; }

constexpr double kGoldenFraction = 0.6180339887498949;  // the Fibonacci lattice's step

// The hemisphere bake's settings (see bake.hemisphere).
struct FanSettings {
    int64_t samples;
    double min_distance, max_distance;
    uint64_t seed;
    bool thickness;
};

// Points lo..hi of hemisphere(). Ray s of point i leaves along the cosine-weighted
// direction of the lattice point (x1, x2) = ((s + 1/2) / S + a, s g + b) mod 1, with
// sin^2(theta) = x1 and phi = 2 pi x2 about the normal (about its inverse for thickness),
// (a, b) the point's random shift: S strata of equal weight in x1, spread in phi.
PVTEXMAP_HOT void fan_points(const Bvh &bvh, const View<const double> &origins,
                             const View<const double> &normals, const View<double> &values,
                             const View<double> &bent, const FanSettings &f, int64_t lo, int64_t hi,
                             Stack &stack) {
    for (int64_t i = lo; i < hi; ++i) {
        const double *o = origins.row(i);
        double n[3] = {normals(i, 0), normals(i, 1), normals(i, 2)};
        if (!normalize3(n)) n[0] = 0.0, n[1] = 0.0, n[2] = 1.0;  // the core refuses zero normals
        if (f.thickness)
            for (int k = 0; k < 3; ++k) n[k] = -n[k];
        // an orthonormal frame about n (Duff et al. 2017, "Building an orthonormal basis,
        // revisited")
        double sign = std::copysign(1.0, n[2]), a = -1.0 / (sign + n[2]), b = n[0] * n[1] * a;
        const double t[3] = {1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]};
        const double s2[3] = {b, sign + n[1] * n[1] * a, -n[1]};
        uint64_t h = splitmix64(f.seed ^ splitmix64((uint64_t)i));
        const double shift1 = unit_interval(h), shift2 = unit_interval(splitmix64(h));
        int64_t open = 0;
        double sum_bent[3] = {0.0, 0.0, 0.0}, far_distance = 0.0, far_weight = 0.0;
        for (int64_t s = 0; s < f.samples; ++s) {
            double x1 = ((double)s + 0.5) / (double)f.samples + shift1;
            x1 -= std::floor(x1);
            double x2 = (double)s * kGoldenFraction + shift2;
            x2 -= std::floor(x2);
            double r = std::sqrt(x1), z = std::sqrt(1.0 - x1), phi = 2.0 * kPi * x2;
            double cx = r * std::cos(phi), cy = r * std::sin(phi), d[3];
            for (int k = 0; k < 3; ++k) d[k] = cx * t[k] + cy * s2[k] + z * n[k];
            if (!f.thickness) {
                if (any_hit(bvh, o, d, f.min_distance, f.max_distance, stack)) continue;
                ++open;
                for (int k = 0; k < 3; ++k) sum_bent[k] += d[k];
                continue;
            }
            Hit hit = nearest_on_line(bvh, o, d, f.min_distance, f.max_distance, stack);
            if (hit.prim < 0) continue;
            // the far side's tangent plane at the hit: its distance from o, and 1 - n.m for the
            // outward normals n here and m there (across a slab: its width and 2; on a sphere's
            // chord at angle gamma: r (1 - cos gamma) and 1 - cos gamma)
            const double hb[3] = {1.0 - hit.u - hit.v, hit.u, hit.v};
            const double *corner = bvh.normals.data() + 9 * hit.prim;
            double m[3], q[3];
            for (int k = 0; k < 3; ++k)
                m[k] = hb[0] * corner[k] + hb[1] * corner[3 + k] + hb[2] * corner[6 + k];
            if (!normalize3(m)) continue;
            for (int k = 0; k < 3; ++k) q[k] = hit.t * d[k];
            far_distance += dot3(q, m);
            far_weight += 1.0 + dot3(n, m);  // n is the inward normal here: 1 - (-n).m
        }
        if (f.thickness) {
            double thickness = far_weight > 0.0 ? 2.0 * far_distance / far_weight : f.max_distance;
            values[i] = std::min(f.max_distance, std::max(0.0, thickness));
            continue;
        }
        values[i] = (double)open / (double)f.samples;
        if (bent.data == nullptr) continue;
        if (!normalize3(sum_bent)) for (int k = 0; k < 3; ++k) sum_bent[k] = n[k];
        for (int k = 0; k < 3; ++k) bent(i, k) = sum_bent[k];
    }
}

constexpr int64_t kPointChunk = 64;  // points per scheduling chunk (each casts S rays)

// Serves bake.hemisphere: per point, ``samples`` cosine-weighted rays about its normal
// (ambient occlusion: the fraction that meets nothing between min_distance and
// max_distance, and the mean of their directions) or about the inverted normal
// (thickness: twice the rays' summed distance to the far side's tangent plane over
// their summed 1 - n.m, so a sphere's is its diameter and a slab's its width).
void hemisphere(const Bvh &bvh, const RayFan &a, int64_t samples, double min_distance,
                double max_distance, uint64_t seed, bool thickness) {
    auto origins = in<double>(a.origins, "origins", 2, 3);
    auto normals = in<double>(a.normals, "normals", 2, 3);
    auto values = out<double>(a.values, "values", 1);
    View<double> bent;
    if (a.bent.is_valid() && a.bent.ndim() > 0 && a.bent.shape(0) > 0) bent = out<double>(a.bent, "bent", 2, 3);
    const int64_t n = origins.rows;
    if (normals.rows != n || values.rows != n || (bent.data && bent.rows != n))
        throw nb::type_error("hemisphere: one normal, value and bent normal per origin");
    if (samples < 1) throw nb::value_error("samples must be at least 1");
    if (thickness && bvh.normals.size() != 9 * bvh.ids.size())
        throw nb::type_error("hemisphere: a thickness bake needs the BVH's normals");
    const FanSettings f{samples, min_distance, max_distance, seed, thickness};
    const int64_t n_chunks = (n + kPointChunk - 1) / kPointChunk;
    nb::gil_scoped_release release;
#pragma omp parallel
    {
        Stack stack(bvh);
#pragma omp for schedule(dynamic, 1)
        for (int64_t c = 0; c < n_chunks; ++c)
            fan_points(bvh, origins, normals, values, bent, f, c * kPointChunk,
                       std::min(n, (c + 1) * kPointChunk), stack);
    }
}

}  // namespace

void bind_bake(nb::module_ &m) {
    m.attr("TEXEL_COVERED") = kCovered;
    m.attr("TEXEL_PADDING") = kPadding;
    m.attr("TEXEL_MISSED") = kMissed;
    nb::class_<Raster>(m, "Raster", "The UV rasterizer's output arrays (see bake.cpp).")
        .def("__init__", [](Raster *self, Out triangle, Out barycentric, Out mask) {
            new (self) Raster{triangle, barycentric, mask};
        }, "triangle"_a, "barycentric"_a, "mask"_a);
    nb::class_<NormalBake>(m, "NormalBake", "The normal-map bake's arrays (see bake.cpp).")
        .def("__init__", [](NormalBake *self, In triangle, In barycentric, In points, In triangles,
                            In normals, In tangents, In handedness, Out normals_out, Out mask,
                            Out distance_out, Out triangle_out) {
            new (self) NormalBake{triangle, barycentric, points, triangles, normals, tangents,
                                  handedness, normals_out, mask, distance_out, triangle_out};
        }, "triangle"_a, "barycentric"_a, "points"_a, "triangles"_a, "normals"_a,
           nb::arg("tangents").none() = nb::none(), nb::arg("handedness").none() = nb::none(),
           "normals_out"_a, "mask"_a, nb::arg("distance_out").none() = nb::none(),
           nb::arg("triangle_out").none() = nb::none());
    m.def("rasterize", [](const In &uv, const In &triangles, const Raster &raster, int64_t padding) {
        with_float(uv, "uv", [&](auto u) {
            with_index(triangles, "triangles", [&](auto i) {
                rasterize<decltype(u), decltype(i)>(uv, triangles, raster, padding);
            });
        });
    }, "uv"_a, "triangles"_a, "raster"_a, "padding"_a);
    m.def("bake_normals", &bake_normals, "bvh"_a, "arrays"_a, "limit"_a, "tangent_space"_a);
    m.def("tangent_space", &tangent_space, "arrays"_a);
    nb::class_<RayFan>(m, "RayFan", "The hemisphere bakes' arrays (see bake.cpp).")
        .def("__init__", [](RayFan *self, In origins, In normals, Out values, Out bent) {
            new (self) RayFan{origins, normals, values, bent};
        }, "origins"_a, "normals"_a, "values"_a, "bent"_a);
    m.def("hemisphere", &hemisphere, "bvh"_a, "arrays"_a, "samples"_a, "min_distance"_a,
          "max_distance"_a, "seed"_a, "thickness"_a);
}

}  // namespace pvtexmap
