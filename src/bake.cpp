// Kernels of pvtexmap.bake: the UV rasterizer, a bounding-volume hierarchy (BVH) over
// triangles for nearest-hit-along-a-line and closest-point queries, and the
// normal-map baker that runs both per texel.
//
// Texel (row, col) of a W x H image is centred on u = (col + 0.5) / W,
// v = 1 - (row + 0.5) / H (docs/conventions.rst). The rasterizer works in texel space,
// s = u W, t = (1 - v) H, where that centre is (col + 0.5, row + 0.5). Texture
// coordinates repeat, so the part of a triangle past an edge of the image covers the
// texels at the opposite edge. Texel and triangle geometry is float64 (the BVH's boxes
// are float, widened past their rounding), and no result depends on the thread count,
// the order threads run in or the CPU build.
#include "common.hpp"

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
// and the mask, where kMissed is set.
struct NormalBake {
    In triangle, barycentric;
    In points, triangles, normals, tangents, handedness;
    Out normals_out, mask;
};

// Query results, one row per query: triangle (K,) int64 (-1: none found),
// barycentric (K, 3) float64, distance (K,) float64 (signed along the line for line
// queries, Euclidean for closest points).
struct Hits {
    Out triangle, barycentric, distance;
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

}  // namespace

// ----------------------------------------------------------------------------
// BVH over triangles
// ----------------------------------------------------------------------------
//
// A 4-wide tree: each node holds the float boxes of its four children side by side,
// so a query tests all four with one vectorizable loop. It is built from a binary
// tree over the triangles sorted along a Morton curve (splitting each range at the
// highest bit where its first and last codes differ), whose nodes are then merged by
// four. Boxes are float, rounded outward from the float64 triangle bounds; the
// queries widen them by their own float rounding error (see QueryPad), so a box is
// never culled that holds a triangle the float64 triangle test would accept.

constexpr int kLeafSize = 2;          // triangles per leaf, at most
constexpr int64_t kTaskSize = 16384;  // binary subtrees built in a task of their own

// A node: child c is an inner node (count[c] == 0, child[c] its index), a leaf
// (count[c] > 0 primitives from child[c] on) or empty (count[c] < 0, an empty box).
struct Node4 {
    float lo[3][4], hi[3][4];
    int32_t child[4], count[4];
};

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

// 10 bits of x spread to every third bit (the Morton code of one axis)
inline uint64_t spread_bits(uint32_t x) {
    uint64_t v = x & 0x3ff;
    v = (v | (v << 16)) & 0x30000ffULL;
    v = (v | (v << 8)) & 0x300f00fULL;
    v = (v | (v << 4)) & 0x30c30c3ULL;
    v = (v | (v << 2)) & 0x9249249ULL;
    return v;
}

// Sorts 64-bit keys (a Morton code above a primitive id, so equal codes keep the
// id order): least significant byte first, skipping bytes every key shares.
void radix_sort(std::vector<uint64_t> &keys) {
    std::vector<uint64_t> scratch(keys.size());
    for (int shift = 0; shift < 64; shift += 8) {
        size_t counts[257] = {0};
        for (uint64_t k : keys) ++counts[((k >> shift) & 0xff) + 1];
        if (counts[((keys[0] >> shift) & 0xff) + 1] == keys.size()) continue;
        for (int b = 0; b < 256; ++b) counts[b + 1] += counts[b];
        for (uint64_t k : keys) scratch[counts[(k >> shift) & 0xff]++] = k;
        keys.swap(scratch);
    }
}

// The binary tree the 4-wide one is merged from: a node's primitives are the range
// first .. first + count - 1 of the sorted order; inner nodes (children >= 0) have
// their children at left and right.
struct Node2 {
    float lo[3], hi[3];
    int32_t first, count, left, right;
};

struct Builder2 {
    const std::vector<uint64_t> &keys;  // sorted: code << 32 | primitive
    const std::vector<float> &boxes;    // per primitive: lo[3], hi[3]
    std::vector<Node2> &nodes;

    // The subtree of sorted primitives begin .. end - 1 at ``node``; a subtree of n
    // primitives owns the 2n - 1 node slots from ``node`` on, its left child's subtree
    // the first 2 n_left - 1 after it, so the layout is the same on any thread count.
    void build(int64_t node, int64_t begin, int64_t end) {
        Node2 &n = nodes[node];
        n.first = (int32_t)begin;
        n.count = (int32_t)(end - begin);
        n.left = n.right = -1;
        if (end - begin <= kLeafSize) {
            for (int k = 0; k < 3; ++k) {
                n.lo[k] = INFINITY;
                n.hi[k] = -INFINITY;
            }
            for (int64_t i = begin; i < end; ++i) {
                const float *b = boxes.data() + 6 * (keys[i] & 0xffffffffu);
                for (int k = 0; k < 3; ++k) {
                    n.lo[k] = std::min(n.lo[k], b[k]);
                    n.hi[k] = std::max(n.hi[k], b[3 + k]);
                }
            }
            return;
        }
        uint64_t a = keys[begin] >> 32, b = keys[end - 1] >> 32;
        int64_t at = begin + (end - begin) / 2;  // equal codes: the middle
        if (a != b) {  // the first key with the highest differing bit set
            int bit = 63 - __builtin_clzll(a ^ b);
            at = std::partition_point(keys.begin() + begin, keys.begin() + end, [&](uint64_t k) {
                     return (((k >> 32) >> bit) & 1) == 0;
                 }) - keys.begin();
        }
        int64_t left = node + 1, right = node + 2 * (at - begin);
        n.left = (int32_t)left;
        n.right = (int32_t)right;
        if (end - begin > kTaskSize) {
#pragma omp task default(shared) firstprivate(left, begin, at)
            build(left, begin, at);
            build(right, at, end);
#pragma omp taskwait
        } else {
            build(left, begin, at);
            build(right, at, end);
        }
        Node2 &done = nodes[node];
        for (int k = 0; k < 3; ++k) {
            done.lo[k] = std::min(nodes[left].lo[k], nodes[right].lo[k]);
            done.hi[k] = std::max(nodes[left].hi[k], nodes[right].hi[k]);
        }
    }
};

inline double half_area(const Node2 &n) {
    double dx = (double)n.hi[0] - n.lo[0], dy = (double)n.hi[1] - n.lo[1], dz = (double)n.hi[2] - n.lo[2];
    return dx * dy + dy * dz + dz * dx;
}

// Merge the binary tree into 4-wide nodes: a node takes the children of a binary node
// and keeps opening the largest inner one among them until it has four.
int32_t merge4(const std::vector<Node2> &bin, int32_t root, std::vector<Node4> &out, int level, int &depth) {
    depth = std::max(depth, level);
    int32_t picked[4] = {bin[root].left, bin[root].right, -1, -1};
    int n = 2;
    while (n < 4) {
        int open = -1;
        double largest = -1.0;
        for (int c = 0; c < n; ++c) {
            const Node2 &k = bin[picked[c]];
            if (k.left >= 0 && half_area(k) > largest) {
                largest = half_area(k);
                open = c;
            }
        }
        if (open < 0) break;
        int32_t opened = picked[open];
        picked[open] = bin[opened].left;
        picked[n++] = bin[opened].right;
    }
    int32_t index = (int32_t)out.size();
    out.emplace_back();
    for (int c = 0; c < 4; ++c) {
        bool used = c < n;
        int32_t child = 0, count = -1;
        if (used && bin[picked[c]].left < 0) {
            child = bin[picked[c]].first;
            count = bin[picked[c]].count;
        } else if (used) {
            child = merge4(bin, picked[c], out, level + 1, depth);
            count = 0;
        }
        Node4 &node = out[index];  // merge4 may have moved it
        node.child[c] = child;
        node.count[c] = count;
        for (int k = 0; k < 3; ++k) {
            node.lo[k][c] = used ? bin[picked[c]].lo[k] : INFINITY;
            node.hi[k][c] = used ? bin[picked[c]].hi[k] : -INFINITY;
        }
    }
    return index;
}

}  // namespace

// Serves bake.ray_hits, bake.closest_points and bake.bake_normals: the tree over the
// triangles, with their float64 corners (and normals) in leaf order.
template <class P, class I> void Bvh::build(const View<const P> &points, const View<const I> &tri) {
    const int64_t m = tri.rows;
    if (m == 0) throw nb::value_error("the BVH needs at least one triangle");
    if (m >= (int64_t)1 << 30) throw nb::value_error("too many triangles for the BVH (at most 2**30)");
    for (int64_t i = 0; i < 3 * m; ++i)
        if (tri.data[i] < 0 || tri.data[i] >= points.rows)
            throw nb::value_error("triangles refer to point ids outside the points");
    // Only the tree itself is built on several threads: the passes over the triangles
    // take a few milliseconds each, less than a parallel region costs on a busy machine.
    const int n_threads = max_threads();
    std::vector<float> boxes(6 * m), centres(3 * m);
    double largest = 0.0;
    for (int64_t f = 0; f < m; ++f) {
        for (int k = 0; k < 3; ++k) {
            double a = points(tri(f, 0), k), b = points(tri(f, 1), k), c = points(tri(f, 2), k);
            double lo = std::min(a, std::min(b, c)), hi = std::max(a, std::max(b, c));
            boxes[6 * f + k] = float_down(lo);
            boxes[6 * f + 3 + k] = float_up(hi);
            centres[3 * f + k] = (float)((lo + hi) * 0.5);
            largest = std::max(largest, std::max(std::fabs(lo), std::fabs(hi)));
        }
    }
    scale = float_up(largest);
    float cl[3] = {INFINITY, INFINITY, INFINITY}, ch[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int64_t f = 0; f < m; ++f)
        for (int k = 0; k < 3; ++k) {
            cl[k] = std::min(cl[k], centres[3 * f + k]);
            ch[k] = std::max(ch[k], centres[3 * f + k]);
        }
    std::vector<uint64_t> keys(m);
    for (int64_t f = 0; f < m; ++f) {
        uint64_t code = 0;
        for (int k = 0; k < 3; ++k) {
            double extent = (double)ch[k] - cl[k];
            double x = extent > 0.0 ? ((double)centres[3 * f + k] - cl[k]) / extent : 0.0;
            code |= spread_bits((uint32_t)std::min(1023.0, x * 1024.0)) << k;
        }
        keys[f] = code << 32 | (uint64_t)f;
    }
    radix_sort(keys);
    std::vector<Node2> bin(2 * m - 1);
    Builder2 builder{keys, boxes, bin};
#pragma omp parallel num_threads(n_threads)
#pragma omp single
    builder.build(0, 0, m);
    nodes.clear();
    nodes.reserve(m / 2 + 2);
    depth = 0;
    if (bin[0].left < 0) {  // a single leaf: a root with one child
        nodes.emplace_back();
        Node4 &root = nodes[0];
        for (int c = 0; c < 4; ++c) {
            root.child[c] = 0;
            root.count[c] = c == 0 ? bin[0].count : -1;
            for (int k = 0; k < 3; ++k) {
                root.lo[k][c] = c == 0 ? bin[0].lo[k] : INFINITY;
                root.hi[k][c] = c == 0 ? bin[0].hi[k] : -INFINITY;
            }
        }
    } else {
        merge4(bin, 0, nodes, 0, depth);
    }
    prims.resize(9 * m);
    ids.resize(m);
    for (int64_t i = 0; i < m; ++i) {
        int64_t f = (int64_t)(keys[i] & 0xffffffffu);
        ids[i] = f;
        double *q = prims.data() + 9 * i;
        for (int k = 0; k < 3; ++k) {
            double a = points(tri(f, 0), k);
            q[k] = a;
            q[3 + k] = (double)points(tri(f, 1), k) - a;
            q[6 + k] = (double)points(tri(f, 2), k) - a;
        }
    }
}

template <class N, class I>
void Bvh::attach_normals(const View<const N> &point_normals, const View<const I> &tri) {
    const int64_t m = (int64_t)ids.size();
    if (tri.rows != m) throw nb::type_error("attach_normals: the triangles the BVH was built on");
    for (int64_t i = 0; i < 3 * m; ++i)
        if (tri.data[i] >= point_normals.rows) throw nb::value_error("one normal per point");
    normals.resize(9 * m);
    for (int64_t i = 0; i < m; ++i)
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) normals[9 * i + 3 * c + k] = point_normals(tri(ids[i], c), k);
}

namespace {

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
        inv[k] = 1.0f / (std::fabs(dk) < 1e-30f ? std::copysign(1e-30f, dk) : dk);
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
// with the edges tried one by one for a degenerate triangle. Returns the squared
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
    } else if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        u = d1 / (d1 - d3);
        v = 0.0;
    } else if (d6 >= 0.0 && d5 <= d6) {
        u = 0.0;
        v = 1.0;
    } else if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        u = 0.0;
        v = d2 / (d2 - d6);
    } else if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
        v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        u = 1.0 - v;
    } else if (va + vb + vc > 0.0) {
        double denom = 1.0 / (va + vb + vc);
        u = vb * denom;
        v = vc * denom;
    } else {  // degenerate: the nearest of the three edges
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

struct HitViews {
    View<int64_t> triangle;
    View<double> barycentric, distance;
};

HitViews hit_views(const Hits &hits, int64_t n) {
    HitViews v{out<int64_t>(hits.triangle, "triangle", 1), out<double>(hits.barycentric, "barycentric", 2, 3),
               out<double>(hits.distance, "distance", 1)};
    if (v.triangle.rows != n || v.barycentric.rows != n || v.distance.rows != n)
        throw nb::type_error("hits: one row per query");
    return v;
}

inline void write_hit(const HitViews &out, const Bvh &bvh, int64_t i, const Hit &hit, double distance) {
    if (hit.prim < 0) {
        out.triangle[i] = -1;
        out.barycentric(i, 0) = out.barycentric(i, 1) = out.barycentric(i, 2) = 0.0;
        out.distance[i] = 0.0;
        return;
    }
    out.triangle[i] = bvh.ids[hit.prim];
    out.barycentric(i, 0) = 1.0 - hit.u - hit.v;
    out.barycentric(i, 1) = hit.u;
    out.barycentric(i, 2) = hit.v;
    out.distance[i] = distance;
}

constexpr int64_t kQueryChunk = 256;  // queries per scheduling chunk

// Serves bake.ray_hits: the hit nearest to each origin on the segment origin + t
// direction, lo <= t <= hi; directions are unit vectors.
void line_hits(const Bvh &bvh, const In &origins_, const In &directions_, double lo, double hi,
               const Hits &hits) {
    auto origins = in<double>(origins_, "origins", 2, 3);
    auto directions = in<double>(directions_, "directions", 2, 3);
    if (directions.rows != origins.rows) throw nb::type_error("one direction per origin");
    auto out_hits = hit_views(hits, origins.rows);
    const int64_t n = origins.rows;
    nb::gil_scoped_release release;
#pragma omp parallel
    {
        Stack stack(bvh);
#pragma omp for schedule(dynamic, kQueryChunk)
        for (int64_t i = 0; i < n; ++i) {
            Hit hit = nearest_on_line(bvh, origins.row(i), directions.row(i), lo, hi, stack);
            write_hit(out_hits, bvh, i, hit, hit.t);
        }
    }
}

// Serves bake.closest_points: the closest point of the triangles to each query within
// ``limit`` (infinity: any).
void closest_hits(const Bvh &bvh, const In &queries_, double limit, const Hits &hits) {
    auto queries = in<double>(queries_, "queries", 2, 3);
    auto out_hits = hit_views(hits, queries.rows);
    const int64_t n = queries.rows;
    const double limit2 = limit * limit;
    nb::gil_scoped_release release;
#pragma omp parallel
    {
        Stack stack(bvh);
#pragma omp for schedule(dynamic, kQueryChunk)
        for (int64_t i = 0; i < n; ++i) {
            double d2;
            Hit hit = closest_point(bvh, queries.row(i), limit2, stack, d2);
            write_hit(out_hits, bvh, i, hit, std::sqrt(d2));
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

// Texels lo..hi (in row order) of bake_normals. A texel of a triangle the low mesh
// does not have (the core checks the raster first) is left flat rather than read.
PVTEXMAP_HOT void bake_texels(const Bvh &bvh, const BakeViews &v, double limit, int64_t lo, int64_t hi,
                                 Stack &stack) {
    const int64_t m = v.triangles.rows;
    for (int64_t texel = lo; texel < hi; ++texel) {
        float *o = v.normals_out.data + 3 * texel;
        int64_t f = v.triangle[texel];
        double result[3] = {0.0, 0.0, 1.0};  // flat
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
                    // (x, y, z) with normalize(x T + y B + z N) = high, for the decoder's T and
                    // N (interpolated, not normalized) and B = w cross(N, T): the inverse of
                    // [T B N] by cross products, times det = w |N x T|^2, whose sign is w's
                    double t[3], bt[3], r[3];
                    lerp3(v.tangents, ids, b, t);
                    double w = b[0] * v.handedness[ids[0]] + b[1] * v.handedness[ids[1]] +
                               b[2] * v.handedness[ids[2]] < 0.0 ? -1.0 : 1.0;
                    cross(n, t, bt);
                    for (int k = 0; k < 3; ++k) bt[k] *= w;
                    cross(bt, n, r);
                    result[0] = w * dot3(r, high);
                    cross(n, t, r);
                    result[1] = w * dot3(r, high);
                    cross(t, bt, r);
                    result[2] = w * dot3(r, high);
                    if (!normalize3(result)) result[0] = 0.0, result[1] = 0.0, result[2] = 1.0;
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
void bake_normals(const Bvh &bvh, const NormalBake &a, double limit, bool tangent_space) {
    BakeViews v{in<int32_t>(a.triangle, "triangle", 2),
                in<double>(a.barycentric, "barycentric", 3),
                in<double>(a.points, "points", 2, 3),
                in<double>(a.normals, "normals", 2, 3),
                tangent_space ? in<double>(a.tangents, "tangents", 2, 3) : View<const double>{},
                tangent_space ? in<double>(a.handedness, "handedness", 1) : View<const double>{},
                in<int64_t>(a.triangles, "triangles", 2, 3),
                out<float>(a.normals_out, "normals_out", 3),
                out<uint8_t>(a.mask, "mask", 2),
                tangent_space};
    const int64_t n_texels = v.triangle.rows * v.triangle.cols;
    if (v.barycentric.rows * v.barycentric.cols != 3 * n_texels || v.mask.rows * v.mask.cols != n_texels ||
        v.normals_out.rows * v.normals_out.cols != 3 * n_texels)
        throw nb::type_error("bake_normals: the raster and output arrays must share one (H, W) shape");
    const int64_t n = v.points.rows;
    if (v.normals.rows != n || (tangent_space && (v.tangents.rows != n || v.handedness.rows != n)))
        throw nb::type_error("bake_normals: one normal, tangent and handedness per point");
    for (int64_t i = 0; i < v.triangles.rows * 3; ++i)
        if (v.triangles.data[i] < 0 || v.triangles.data[i] >= n)
            throw nb::value_error("triangles refer to point ids outside the points");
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

}  // namespace

void bind_bake(nb::module_ &m) {
    m.attr("TEXEL_COVERED") = kCovered;
    m.attr("TEXEL_PADDING") = kPadding;
    m.attr("TEXEL_MISSED") = kMissed;
    nb::class_<Raster>(m, "Raster", "The UV rasterizer's output arrays (see bake.cpp).")
        .def("__init__", [](Raster *self, Out triangle, Out barycentric, Out mask) {
            new (self) Raster{triangle, barycentric, mask};
        }, "triangle"_a, "barycentric"_a, "mask"_a);
    nb::class_<Hits>(m, "Hits", "Query results, one row per query (see bake.cpp).")
        .def("__init__", [](Hits *self, Out triangle, Out barycentric, Out distance) {
            new (self) Hits{triangle, barycentric, distance};
        }, "triangle"_a, "barycentric"_a, "distance"_a);
    nb::class_<NormalBake>(m, "NormalBake", "The normal-map bake's arrays (see bake.cpp).")
        .def("__init__", [](NormalBake *self, In triangle, In barycentric, In points, In triangles,
                            In normals, In tangents, In handedness, Out normals_out, Out mask) {
            new (self) NormalBake{triangle, barycentric, points, triangles, normals, tangents,
                                  handedness, normals_out, mask};
        }, "triangle"_a, "barycentric"_a, "points"_a, "triangles"_a, "normals"_a,
           nb::arg("tangents").none() = nb::none(), nb::arg("handedness").none() = nb::none(),
           "normals_out"_a, "mask"_a);
    nb::class_<Bvh>(m, "Bvh", "A bounding-volume hierarchy over triangles (see bake.cpp).")
        .def("__init__", [](Bvh *self, const In &points, const In &triangles, const In &normals) {
            new (self) Bvh();
            with_float(points, "points", [&](auto p) {
                with_index(triangles, "triangles", [&](auto i) {
                    using P = decltype(p);
                    using I = decltype(i);
                    auto pv = in<P>(points, "points", 2, 3);
                    auto tv = in<I>(triangles, "triangles", 2, 3);
                    if (normals.is_valid()) {
                        auto nv = in<double>(normals, "normals", 2, 3);
                        if (nv.rows != pv.rows) throw nb::type_error("one normal per point");
                        nb::gil_scoped_release release;
                        self->build(pv, tv);
                        self->attach_normals(nv, tv);
                    } else {
                        nb::gil_scoped_release release;
                        self->build(pv, tv);
                    }
                });
            });
        }, "points"_a, "triangles"_a, nb::arg("normals").none() = nb::none())
        .def_ro("depth", &Bvh::depth);
    m.def("rasterize", [](const In &uv, const In &triangles, const Raster &raster, int64_t padding) {
        with_float(uv, "uv", [&](auto u) {
            with_index(triangles, "triangles", [&](auto i) {
                rasterize<decltype(u), decltype(i)>(uv, triangles, raster, padding);
            });
        });
    }, "uv"_a, "triangles"_a, "raster"_a, "padding"_a);
    m.def("line_hits", &line_hits, "bvh"_a, "origins"_a, "directions"_a, "lo"_a, "hi"_a, "hits"_a);
    m.def("closest_hits", &closest_hits, "bvh"_a, "queries"_a, "limit"_a, "hits"_a);
    m.def("bake_normals", &bake_normals, "bvh"_a, "arrays"_a, "limit"_a, "tangent_space"_a);
}

}  // namespace pvtexmap
