// The bounding-volume hierarchy (BVH) over triangles and its two queries: the
// nearest hit along a line and the closest point. Built and bound to Python in
// bvh.cpp (serving pvtexmap.bvh); the queries are inline here so a kernel that runs
// one per texel (the normal-map baker of bake.cpp) inlines them into its own loop.
//
// A 4-wide tree: each node holds the float boxes of its four children side by side,
// so a query tests all four with one vectorizable loop. It is built from a binary
// tree over the triangles sorted along a Morton curve (splitting each range at the
// highest bit where its first and last codes differ), whose nodes are then merged by
// four. Boxes are float, rounded outward from the float64 triangle bounds; the
// queries widen them by their own float rounding error (see query_pad), so a box is
// never culled that holds a triangle the float64 triangle test would accept. No
// result depends on the thread count, the order threads run in or the CPU build.
#pragma once

#include "common.hpp"

namespace pvtexmap {

// A node: child c is an inner node (count[c] == 0, child[c] its index), a leaf
// (count[c] > 0 primitives from child[c] on) or empty (count[c] < 0, an empty box).
struct Node4 {
    float lo[3][4], hi[3][4];
    int32_t child[4], count[4];
};

// The tree and, in leaf order, the triangles it holds (built by bvh.cpp).
class Bvh {
public:
    std::vector<Node4> nodes;   // the root is nodes[0]
    std::vector<double> prims;  // per primitive, in leaf order: v0, e1 = v1 - v0, e2 = v2 - v0
    std::vector<int64_t> ids;   // the input triangle of each primitive
    // per primitive, in leaf order, when built with normals: the corners' normals
    // (next to the triangle a query just hit, rather than scattered over the mesh)
    std::vector<double> normals;
    float scale = 0.0f;         // the largest absolute coordinate (for query_pad)
    int depth = 0;              // levels of nodes below the root

    template <class P, class I> void build(const View<const P> &points, const View<const I> &tri);
    template <class N, class I> void attach_normals(const View<const N> &point_normals,
                                                    const View<const I> &tri);
};

// The queries and their helpers have internal linkage (one copy per source file that
// includes them, as when the BVH and the baker shared a file): GCC inlines such
// functions more readily, and the baker's loop compiles to the code it had then.
namespace {

// float bounds of a float64 value: the nearest float below, or above (the next float
// by its bits: finite values only, as the boxes and distances are)
inline float next_float(float f, bool up) {
    const float tiny = std::numeric_limits<float>::denorm_min();
    if (f == 0.0f) return up ? tiny : -tiny;
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    bits += (f > 0.0f) == up ? 1 : -1;
    std::memcpy(&f, &bits, 4);
    return f;
}
inline float float_down(double x) {
    float f = (float)x;
    return (double)f > x ? next_float(f, false) : f;
}
inline float float_up(double x) {
    float f = (float)x;
    return (double)f < x ? next_float(f, true) : f;
}

// A query's answer: the primitive found (-1: none) and where on it.
struct Hit {
    int64_t prim = -1;  // in leaf order; Bvh::ids gives the triangle
    double t = 0.0, u = 0.0, v = 0.0;  // barycentric (1 - u - v, u, v)
};

// How far a query widens the boxes: float rounding of the query point and of
// ``box - point`` err by at most 2^-23 (|point| + largest coordinate); four times that
// covers them and the products with the inverse direction.
inline float query_pad(const Bvh &bvh, const double *o) {
    double big = std::max(std::fabs(o[0]), std::max(std::fabs(o[1]), std::fabs(o[2])));
    return float_up((big + (double)bvh.scale) * 0x1p-21);
}

// A traversal stack: every pop pushes at most four children, so it holds at most
// three entries per level, plus four.
struct Stack {
    std::vector<int32_t> nodes;
    std::vector<float> distances;
    explicit Stack(const Bvh &bvh) : nodes(3 * (size_t)bvh.depth + 8), distances(3 * (size_t)bvh.depth + 8) {}
};

// Möller-Trumbore, both faces, in float64: the line parameter t and (u, v).
PVTEXMAP_INLINE bool line_triangle(const double *q, const double *o, const double *d, double &t,
                                   double &u, double &v) {
    const double *e1 = q + 3, *e2 = q + 6;
    double px = d[1] * e2[2] - d[2] * e2[1], py = d[2] * e2[0] - d[0] * e2[2],
           pz = d[0] * e2[1] - d[1] * e2[0];
    double det = e1[0] * px + e1[1] * py + e1[2] * pz;
    if (det == 0.0 || !std::isfinite(det)) return false;
    double inv = 1.0 / det;
    double sx = o[0] - q[0], sy = o[1] - q[1], sz = o[2] - q[2];
    u = (sx * px + sy * py + sz * pz) * inv;
    if (!(u >= 0.0 && u <= 1.0)) return false;
    double qx = sy * e1[2] - sz * e1[1], qy = sz * e1[0] - sx * e1[2], qz = sx * e1[1] - sy * e1[0];
    v = (d[0] * qx + d[1] * qy + d[2] * qz) * inv;
    if (!(v >= 0.0 && u + v <= 1.0)) return false;
    t = (e2[0] * qx + e2[1] * qy + e2[2] * qz) * inv;
    return std::isfinite(t);
}

// Whether a candidate at distance ``d`` of triangle ``id`` beats the best so far
// (the lower triangle id on a tie, so the answer is independent of traversal order).
PVTEXMAP_INLINE bool better(double d, int64_t id, double best, int64_t best_id) {
    return d < best || (d == best && (best_id < 0 || id < best_id));
}

// Sort up to four (distance, child) pairs, nearest first.
PVTEXMAP_INLINE int nearest_first(const float *dist, const bool *ok, int order[4]) {
    int n = 0;
    for (int c = 0; c < 4; ++c) {
        if (!ok[c]) continue;
        int j = n++;
        while (j > 0 && dist[order[j - 1]] > dist[c]) {
            order[j] = order[j - 1];
            --j;
        }
        order[j] = c;
    }
    return n;
}

// The four children's distances |t| along the line o + t d from t = 0, within
// lo <= t <= hi (ok[c] false where the line misses a child there). ``near`` and
// ``far`` are the origin moved by the query's pad towards and away from each slab.
// With GCC the four slab tests run as one vector (the compiler does not vectorize
// the loop by itself); both ways give the same values.
#if defined(__GNUC__) && !defined(__clang__)
typedef float Float4 __attribute__((vector_size(16)));

PVTEXMAP_INLINE Float4 load4(const float *p) {
    Float4 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
PVTEXMAP_INLINE Float4 min4(Float4 a, Float4 b) { return b < a ? b : a; }  // std::min, per lane
PVTEXMAP_INLINE Float4 max4(Float4 a, Float4 b) { return a < b ? b : a; }  // std::max, per lane

PVTEXMAP_INLINE void line_boxes(const Node4 &n, const float *near, const float *far, const float *inv,
                                float lo, float hi, float *dist, bool *ok) {
    Float4 tn = {lo, lo, lo, lo}, tf = {hi, hi, hi, hi};
    for (int k = 0; k < 3; ++k) {
        Float4 t0 = (load4(n.lo[k]) - near[k]) * inv[k], t1 = (load4(n.hi[k]) - far[k]) * inv[k];
        tn = max4(tn, min4(t0, t1));
        tf = min4(tf, max4(t0, t1));
    }
    const Float4 zero = {0.0f, 0.0f, 0.0f, 0.0f};
    Float4 d = tn > zero ? tn : (tf < zero ? -tf : zero);
    std::memcpy(dist, &d, sizeof d);
    for (int c = 0; c < 4; ++c) ok[c] = tn[c] <= tf[c] && n.count[c] >= 0;
}
#else
PVTEXMAP_INLINE void line_boxes(const Node4 &n, const float *near, const float *far, const float *inv,
                                float lo, float hi, float *dist, bool *ok) {
    for (int c = 0; c < 4; ++c) {
        float tn = lo, tf = hi;
        for (int k = 0; k < 3; ++k) {
            float t0 = (n.lo[k][c] - near[k]) * inv[k], t1 = (n.hi[k][c] - far[k]) * inv[k];
            tn = std::max(tn, std::min(t0, t1));
            tf = std::min(tf, std::max(t0, t1));
        }
        ok[c] = tn <= tf && n.count[c] >= 0;
        dist[c] = tn > 0.0f ? tn : (tf < 0.0f ? -tf : 0.0f);
    }
}
#endif

// A direction component smaller than this counts as this (with its sign) in the slab
// tests, so their inverse direction is finite: with 1 / 0 = inf, a box face at the
// origin's coordinate would give 0 * inf = NaN. Far below any component a unit
// direction can have and still resolve (float's epsilon is 1.2e-7).
constexpr float kTinyDirection = 1e-30f;

// The hit nearest to o on the segment o + t d, lo <= t <= hi (lo = -hi: either way).
PVTEXMAP_INLINE Hit nearest_on_line(const Bvh &bvh, const double *o, const double *d, double lo,
                                    double hi, Stack &stack) {
    Hit hit;
    const float pad = query_pad(bvh, o);
    float near[3], far[3], inv[3];
    for (int k = 0; k < 3; ++k) {
        near[k] = (float)o[k] + pad;  // (lo - near) = lo - o - pad: the box widened by pad
        far[k] = (float)o[k] - pad;
        float dk = (float)d[k];
        inv[k] = 1.0f / (std::fabs(dk) < kTinyDirection ? std::copysign(kTinyDirection, dk) : dk);
    }
    double best = std::max(std::fabs(lo), std::fabs(hi));
    float best_f = float_up(best);
    const float lo_f = float_down(lo), hi_f = float_up(hi);
    int64_t best_id = -1;
    int top = 0;
    stack.nodes[top] = 0;
    stack.distances[top++] = 0.0f;
    while (top > 0) {
        --top;
        if (stack.distances[top] > best_f) continue;
        const Node4 &n = bvh.nodes[stack.nodes[top]];
        float dist[4];
        bool ok[4];
        line_boxes(n, near, far, inv, std::max(lo_f, -best_f), std::min(hi_f, best_f), dist, ok);
        int order[4];
        int n_ok = nearest_first(dist, ok, order);
        for (int j = n_ok - 1; j >= 0; --j) {  // the nearest pushed last, popped first
            int c = order[j];
            if (n.count[c] > 0 || dist[c] > best_f) continue;
            stack.nodes[top] = n.child[c];
            stack.distances[top++] = dist[c];
        }
        for (int j = 0; j < n_ok; ++j) {  // leaves now, nearest first
            int c = order[j];
            if (n.count[c] <= 0 || dist[c] > best_f) continue;
            for (int32_t p = n.child[c]; p < n.child[c] + n.count[c]; ++p) {
                double t, u, v;
                if (!line_triangle(bvh.prims.data() + 9 * (int64_t)p, o, d, t, u, v)) continue;
                int64_t id = bvh.ids[p];
                if (t >= lo && t <= hi && better(std::fabs(t), id, best, best_id)) {
                    best = std::fabs(t);
                    best_f = float_up(best);
                    best_id = id;
                    hit.prim = p;
                    hit.t = t;
                    hit.u = u;
                    hit.v = v;
                }
            }
        }
    }
    return hit;
}

// The point of triangle (a, a + e1, a + e2) closest to p, as barycentric (1 - u - v,
// u, v): the Voronoi-region walk of Ericson's "Real-Time Collision Detection", 5.1.5,
// with the edges tried one by one for a degenerate triangle. An edge region is taken
// only where its edge has a length (its denominator, the edge's squared length, is
// positive): at a zero edge Ericson's test holds for 0 / 0. Returns the squared
// distance.
PVTEXMAP_INLINE double closest_on_triangle(const double *q, const double *p, double &u, double &v) {
    const double *a = q, *ab = q + 3, *ac = q + 6;
    auto dot = [](const double *x, double y0, double y1, double y2) {
        return x[0] * y0 + x[1] * y1 + x[2] * y2;
    };
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double d1 = dot(ab, ap[0], ap[1], ap[2]), d2 = dot(ac, ap[0], ap[1], ap[2]);
    double d3 = d1 - dot(ab, ab[0], ab[1], ab[2]), d4 = d2 - dot(ac, ab[0], ab[1], ab[2]);  // bp = ap - ab
    double d5 = d1 - dot(ab, ac[0], ac[1], ac[2]), d6 = d2 - dot(ac, ac[0], ac[1], ac[2]);  // cp = ap - ac
    double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (d1 <= 0.0 && d2 <= 0.0) {
        u = v = 0.0;
    } else if (d3 >= 0.0 && d4 <= d3) {
        u = 1.0;
        v = 0.0;
    } else if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 && d1 > d3) {
        u = d1 / (d1 - d3);
        v = 0.0;
    } else if (d6 >= 0.0 && d5 <= d6) {
        u = 0.0;
        v = 1.0;
    } else if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 && d2 > d6) {
        u = 0.0;
        v = d2 / (d2 - d6);
    } else if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 && (d4 - d3) + (d5 - d6) > 0.0) {
        v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        u = 1.0 - v;
    } else if (va + vb + vc > 0.0) {
        double denom = 1.0 / (va + vb + vc);
        u = vb * denom;
        v = vc * denom;
    } else {  // degenerate: the nearest of the three edges (corner a if none compares)
        u = v = 0.0;
        double best = std::numeric_limits<double>::infinity();
        const double corners[3][2] = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}};
        for (int k = 0; k < 3; ++k) {
            const double *c0 = corners[k], *c1 = corners[(k + 1) % 3];
            double s[3], e[3];
            for (int j = 0; j < 3; ++j) {
                s[j] = a[j] + c0[0] * ab[j] + c0[1] * ac[j];
                e[j] = (c1[0] - c0[0]) * ab[j] + (c1[1] - c0[1]) * ac[j];
            }
            double l2 = dot(e, e[0], e[1], e[2]);
            double lambda = l2 > 0.0 ? dot(e, p[0] - s[0], p[1] - s[1], p[2] - s[2]) / l2 : 0.0;
            lambda = std::min(1.0, std::max(0.0, lambda));
            double d2k = 0.0;
            for (int j = 0; j < 3; ++j) {
                double r = s[j] + lambda * e[j] - p[j];
                d2k += r * r;
            }
            if (d2k < best) {
                best = d2k;
                u = c0[0] + lambda * (c1[0] - c0[0]);
                v = c0[1] + lambda * (c1[1] - c0[1]);
            }
        }
    }
    double dist2 = 0.0;
    for (int j = 0; j < 3; ++j) {
        double r = a[j] + u * ab[j] + v * ac[j] - p[j];
        dist2 += r * r;
    }
    return dist2;
}

// The four children's squared distances from p (ok[c] false for empty slots), the
// boxes widened by ``pad``, so never more than the true distance.
PVTEXMAP_INLINE void point_boxes(const Node4 &n, const float *p, float pad, float *dist, bool *ok) {
#pragma omp simd
    for (int c = 0; c < 4; ++c) {
        float d2 = 0.0f;
        for (int k = 0; k < 3; ++k) {
            float e = std::max(std::max(n.lo[k][c] - p[k], p[k] - n.hi[k][c]) - pad, 0.0f);
            d2 += e * e;
        }
        dist[c] = d2;
        ok[c] = n.count[c] >= 0;
    }
}

// The closest point to p within squared distance limit2; its squared distance in ``best``.
PVTEXMAP_INLINE Hit closest_point(const Bvh &bvh, const double *p, double limit2, Stack &stack,
                                  double &best) {
    Hit hit;
    float pf[3] = {(float)p[0], (float)p[1], (float)p[2]};
    const float pad = query_pad(bvh, p);
    best = limit2;
    float best_f = float_up(best);
    int64_t best_id = -1;
    int top = 0;
    stack.nodes[top] = 0;
    stack.distances[top++] = 0.0f;
    while (top > 0) {
        --top;
        if (stack.distances[top] > best_f) continue;  // the best improved since the push
        const Node4 &n = bvh.nodes[stack.nodes[top]];
        float dist[4];
        bool ok[4];
        point_boxes(n, pf, pad, dist, ok);
        int order[4];
        int n_ok = nearest_first(dist, ok, order);
        for (int j = n_ok - 1; j >= 0; --j) {
            int c = order[j];
            if (n.count[c] > 0 || dist[c] > best_f) continue;
            stack.nodes[top] = n.child[c];
            stack.distances[top++] = dist[c];
        }
        for (int j = 0; j < n_ok; ++j) {
            int c = order[j];
            if (n.count[c] <= 0 || dist[c] > best_f) continue;
            for (int32_t k = n.child[c]; k < n.child[c] + n.count[c]; ++k) {
                double u, v;
                double d2 = closest_on_triangle(bvh.prims.data() + 9 * (int64_t)k, p, u, v);
                int64_t id = bvh.ids[k];
                if (d2 <= limit2 && better(d2, id, best, best_id)) {
                    best = d2;
                    best_f = float_up(best);
                    best_id = id;
                    hit.prim = k;
                    hit.u = u;
                    hit.v = v;
                }
            }
        }
    }
    return hit;
}

}  // namespace

}  // namespace pvtexmap
