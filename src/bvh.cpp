// Kernels of pvtexmap.bvh: building the BVH (bvh.hpp) and the batched queries.
#include "bvh.hpp"

namespace pvtexmap {

// Query results, one row per query: triangle (K,) int64 (-1: none found),
// barycentric (K, 3) float64, distance (K,) float64 (signed along the line for line
// queries, Euclidean for closest points).
struct Hits {
    Out triangle, barycentric, distance;
};

constexpr int kLeafSize = 2;          // triangles per leaf, at most
constexpr int64_t kTaskSize = 16384;  // binary subtrees built in a task of their own

namespace {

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

// Serves bvh.Bvh (and through it the queries and bake.bake_normals): the tree over
// the triangles, with their float64 corners (and normals) in leaf order.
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

// Serves bvh.Bvh.ray_hits: the hit nearest to each origin on the segment origin + t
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

// The queries in the order of the Morton curve through the tree's root box (queries
// outside it clamped to its faces): neighbours in that order walk the same nodes, so
// the walk finds them in cache (random queries otherwise miss it on almost every node).
// Only the order of work changes, never an answer.
std::vector<uint32_t> query_order(const Bvh &bvh, const View<const double> &queries) {
    const int64_t n = queries.rows;
    std::vector<uint32_t> order(n);
    double lo[3], scale[3];
    const Node4 &root = bvh.nodes[0];
    for (int k = 0; k < 3; ++k) {
        double a = INFINITY, b = -INFINITY;
        for (int c = 0; c < 4; ++c)
            if (root.count[c] >= 0) {
                a = std::min(a, (double)root.lo[k][c]);
                b = std::max(b, (double)root.hi[k][c]);
            }
        lo[k] = a;
        scale[k] = b > a ? 1024.0 / (b - a) : 0.0;
    }
    std::vector<uint64_t> keys(n);
    for (int64_t i = 0; i < n; ++i) {
        uint64_t code = 0;
        for (int k = 0; k < 3; ++k) {
            double x = (queries(i, k) - lo[k]) * scale[k];  // NaN-free: the core checks
            code |= spread_bits((uint32_t)std::min(1023.0, std::max(0.0, x))) << k;
        }
        keys[i] = code << 32 | (uint64_t)i;
    }
    if (n > 0) radix_sort(keys);
    for (int64_t i = 0; i < n; ++i) order[i] = (uint32_t)(keys[i] & 0xffffffffu);
    return order;
}

// Queries order[lo .. hi - 1] of closest_hits.
PVTEXMAP_HOT void closest_range(const Bvh &bvh, const View<const double> &queries,
                                const uint32_t *order, int64_t lo, int64_t hi, double limit2,
                                const HitViews &out_hits, Stack &stack) {
    for (int64_t j = lo; j < hi; ++j) {
        const int64_t i = order[j];
        double d2;
        Hit hit = closest_point(bvh, queries.row(i), limit2, stack, d2);
        write_hit(out_hits, bvh, i, hit, std::sqrt(d2));
    }
}

// Serves bvh.Bvh.closest_points: the closest point of the triangles to each query within
// ``limit`` (infinity: any).
void closest_hits(const Bvh &bvh, const In &queries_, double limit, const Hits &hits) {
    auto queries = in<double>(queries_, "queries", 2, 3);
    auto out_hits = hit_views(hits, queries.rows);
    const int64_t n = queries.rows;
    const double limit2 = limit * limit;
    if (n >= ((int64_t)1 << 32)) throw nb::value_error("too many queries at once (at most 2**32)");
    nb::gil_scoped_release release;
    const std::vector<uint32_t> order = query_order(bvh, queries);
    const int64_t chunks = (n + kQueryChunk - 1) / kQueryChunk;
#pragma omp parallel
    {
        Stack stack(bvh);
#pragma omp for schedule(dynamic, 1)
        for (int64_t c = 0; c < chunks; ++c)
            closest_range(bvh, queries, order.data(), c * kQueryChunk,
                          std::min(n, (c + 1) * kQueryChunk), limit2, out_hits, stack);
    }
}

// ---------------------------------------------------------------------------
// The texture-space grid of pvtexmap.probe.surface_points
// ---------------------------------------------------------------------------

// A query counts as inside a triangle when each of its barycentric weights (area
// ratios) is at least -kUvEdge and it lies in the triangle's (u, v) box widened by
// kUvPad of the box's larger side: a point on a shared edge or corner, or rounded just
// off the chart's outline, is found. The box bounds the region for slivers, whose
// widened corners would otherwise reach far. Two hits whose 3-D positions lie within
// kSamePoint of the mesh's bounding-box diagonal are one surface point (the triangles
// on either side of an edge, a triangle given twice), so only charts that overlap in
// texture space give a query more than one.
constexpr double kUvEdge = 1e-9;
constexpr double kUvPad = 2e-9;  // > kUvEdge * sqrt(2): the widened edges stay inside the box
constexpr double kSamePoint = 1e-9;
constexpr int64_t kMaxCells = (int64_t)1 << 22;  // a grid of about one cell per triangle, at most

// Triangles by the cells their widened (u, v) boxes touch: cell (x, y) lists, in
// ascending order, triangles cells[start[c] .. start[c + 1] - 1], c = y * nx + x.
struct UvGrid {
    std::vector<double> corners;  // per triangle: u, v of its corners (6), then x, y, z (9)
    std::vector<int64_t> start;
    std::vector<int32_t> cells;
    double lo[2] = {0.0, 0.0}, inv[2] = {0.0, 0.0};
    int64_t nx = 1, ny = 1;
    int64_t covering = 0;  // triangles with a (u, v) area
    double same2 = 0.0;    // squared distance of "one surface point"

    template <class P, class U, class I>
    void build(const View<const P> &points, const View<const U> &uv, const View<const I> &tri);

    // the cell of (u, v) p, clamped to the grid
    int64_t cell(const double *p) const {
        double x = std::floor((p[0] - lo[0]) * inv[0]), y = std::floor((p[1] - lo[1]) * inv[1]);
        return (int64_t)std::min((double)(ny - 1), std::max(0.0, y)) * nx +
               (int64_t)std::min((double)(nx - 1), std::max(0.0, x));
    }
};

template <class P, class U, class I>
void UvGrid::build(const View<const P> &points, const View<const U> &uv, const View<const I> &tri) {
    const int64_t m = tri.rows;
    if (m >= (int64_t)1 << 31) throw nb::value_error("too many triangles (at most 2**31 - 1)");
    for (int64_t i = 0; i < 3 * m; ++i)
        if (tri.data[i] < 0 || tri.data[i] >= points.rows || tri.data[i] >= uv.rows)
            throw nb::value_error("triangles refer to point ids outside the points");
    corners.resize(15 * m);
    std::vector<double> boxes(4 * m);  // widened: u0, v0, u1, v1; u0 > u1 for no area
    double glo[2] = {INFINITY, INFINITY}, ghi[2] = {-INFINITY, -INFINITY};
    double plo[3] = {INFINITY, INFINITY, INFINITY}, phi[3] = {-INFINITY, -INFINITY, -INFINITY};
    covering = 0;
    for (int64_t f = 0; f < m; ++f) {
        double *q = corners.data() + 15 * f;
        for (int c = 0; c < 3; ++c) {
            int64_t id = tri(f, c);
            q[2 * c] = uv(id, 0);
            q[2 * c + 1] = uv(id, 1);
            for (int k = 0; k < 3; ++k) {
                double x = points(id, k);
                q[6 + 3 * c + k] = x;
                plo[k] = std::min(plo[k], x);
                phi[k] = std::max(phi[k], x);
            }
        }
        double area = (q[2] - q[0]) * (q[5] - q[1]) - (q[3] - q[1]) * (q[4] - q[0]);
        double *b = boxes.data() + 4 * f;
        if (!(area != 0.0) || !std::isfinite(area)) {
            b[0] = 1.0;
            b[2] = 0.0;
            continue;
        }
        ++covering;
        for (int k = 0; k < 2; ++k) {
            b[k] = std::min(q[k], std::min(q[2 + k], q[4 + k]));
            b[2 + k] = std::max(q[k], std::max(q[2 + k], q[4 + k]));
        }
        double pad = kUvPad * std::max(b[2] - b[0], b[3] - b[1]);
        for (int k = 0; k < 2; ++k) {
            b[k] -= pad;
            b[2 + k] += pad;
            glo[k] = std::min(glo[k], b[k]);
            ghi[k] = std::max(ghi[k], b[2 + k]);
        }
    }
    double diag2 = 0.0;
    for (int k = 0; k < 3; ++k) diag2 += m ? (phi[k] - plo[k]) * (phi[k] - plo[k]) : 0.0;
    same2 = kSamePoint * kSamePoint * diag2;
    nx = ny = 1;
    if (covering > 0) {
        double w = ghi[0] - glo[0], h = ghi[1] - glo[1];
        double cells_wanted = (double)std::min<int64_t>(covering, kMaxCells);
        // square cells, clamped in double before the cast (a sliver of a layout: w / h huge)
        nx = (int64_t)std::max(1.0, std::min((double)kMaxCells, std::sqrt(cells_wanted * (w / h))));
        ny = (int64_t)std::max(1.0, std::min((double)(kMaxCells / nx), cells_wanted / (double)nx));
        for (int k = 0; k < 2; ++k) lo[k] = glo[k];
        inv[0] = (double)nx / w;
        inv[1] = (double)ny / h;
    }
    auto span = [&](const double *b, int64_t range[4]) {
        for (int k = 0; k < 2; ++k) {
            int64_t n = k ? ny : nx;
            for (int e = 0; e < 2; ++e) {
                double x = std::floor((b[2 * e + k] - lo[k]) * inv[k]);
                range[2 * e + k] = (int64_t)std::min((double)(n - 1), std::max(0.0, x));
            }
        }
    };
    start.assign(nx * ny + 1, 0);
    for (int64_t f = 0; f < m; ++f) {
        const double *b = boxes.data() + 4 * f;
        if (b[0] > b[2]) continue;
        int64_t r[4];
        span(b, r);
        for (int64_t y = r[1]; y <= r[3]; ++y)
            for (int64_t x = r[0]; x <= r[2]; ++x) ++start[y * nx + x + 1];
    }
    for (int64_t c = 0; c < nx * ny; ++c) start[c + 1] += start[c];
    cells.resize(start[nx * ny]);
    std::vector<int64_t> fill(start.begin(), start.end() - 1);
    for (int64_t f = 0; f < m; ++f) {  // in triangle order: each cell's list ascends
        const double *b = boxes.data() + 4 * f;
        if (b[0] > b[2]) continue;
        int64_t r[4];
        span(b, r);
        for (int64_t y = r[1]; y <= r[3]; ++y)
            for (int64_t x = r[0]; x <= r[2]; ++x) cells[fill[y * nx + x]++] = (int32_t)f;
    }
}

// Every distinct surface point at texture coordinates p, in triangle order (the first
// is the lowest triangle id): found(triangle, w[3], position[3]) for each. ``kept``
// holds the positions met so far. Returns how many.
template <class F>
PVTEXMAP_INLINE int64_t cover(const UvGrid &g, const double *p, std::vector<double> &kept, F &&found) {
    if (g.covering == 0) return 0;
    const int64_t c = g.cell(p);
    kept.clear();
    int64_t count = 0;
    for (int64_t e = g.start[c]; e < g.start[c + 1]; ++e) {
        const int64_t f = g.cells[e];
        const double *q = g.corners.data() + 15 * f;
        double b0 = std::min(q[0], std::min(q[2], q[4])), b2 = std::max(q[0], std::max(q[2], q[4]));
        double b1 = std::min(q[1], std::min(q[3], q[5])), b3 = std::max(q[1], std::max(q[3], q[5]));
        double pad = kUvPad * std::max(b2 - b0, b3 - b1);
        if (p[0] < b0 - pad || p[0] > b2 + pad || p[1] < b1 - pad || p[1] > b3 + pad) continue;
        // the area ratios S1/S, S2/S, S3/S of the triangles P P2 P3, P P3 P1, P P1 P2
        double s[3];
        for (int k = 0; k < 3; ++k) {
            const double *a = q + 2 * ((k + 1) % 3), *b = q + 2 * ((k + 2) % 3);
            s[k] = (a[0] - p[0]) * (b[1] - p[1]) - (a[1] - p[1]) * (b[0] - p[0]);
        }
        double whole = (q[2] - q[0]) * (q[5] - q[1]) - (q[3] - q[1]) * (q[4] - q[0]);
        double w[3], sum = 0.0;
        bool inside = true;
        for (int k = 0; k < 3; ++k) {
            double r = s[k] / whole;
            inside = inside && r >= -kUvEdge;
            w[k] = std::max(r, 0.0);
            sum += w[k];
        }
        if (!inside || !(sum > 0.0)) continue;
        double x[3];
        for (int k = 0; k < 3; ++k) w[k] /= sum;  // clamped to the triangle, summing to 1
        for (int k = 0; k < 3; ++k) x[k] = w[0] * q[6 + k] + w[1] * q[9 + k] + w[2] * q[12 + k];
        bool seen = false;
        for (size_t j = 0; j < kept.size() && !seen; j += 3) {
            double d2 = 0.0;
            for (int k = 0; k < 3; ++k) d2 += (kept[j + k] - x[k]) * (kept[j + k] - x[k]);
            seen = d2 <= g.same2;
        }
        if (seen) continue;
        kept.insert(kept.end(), x, x + 3);
        found(f, w, x);
        ++count;
    }
    return count;
}

// surface_points' results, one row per query (or per hit): triangle (-1: none),
// barycentric (3), position (3), and the number of distinct surface points there.
struct Covers {
    Out triangle, barycentric, position, count;
};

struct CoverViews {
    View<int64_t> triangle, count;
    View<double> barycentric, position;
};

CoverViews cover_views(const Covers &c, int64_t n) {
    CoverViews v{out<int64_t>(c.triangle, "triangle", 1), out<int64_t>(c.count, "count", 1),
                 out<double>(c.barycentric, "barycentric", 2, 3), out<double>(c.position, "position", 2, 3)};
    if (v.triangle.rows != n || v.count.rows != n || v.barycentric.rows != n || v.position.rows != n)
        throw nb::type_error("covers: one row per query");
    return v;
}

// The queries by grid cell (as query_order does for the tree): queries of one cell read
// its triangles' corners while they are in cache. Only the order of work changes.
std::vector<uint32_t> cell_order(const UvGrid &grid, const View<const double> &queries) {
    const int64_t n = queries.rows;
    std::vector<uint64_t> keys(n);
    for (int64_t i = 0; i < n; ++i) keys[i] = (uint64_t)grid.cell(queries.row(i)) << 32 | (uint64_t)i;
    if (n > 0) radix_sort(keys);
    std::vector<uint32_t> order(n);
    for (int64_t i = 0; i < n; ++i) order[i] = (uint32_t)(keys[i] & 0xffffffffu);
    return order;
}

// Serves probe.UvGrid.surface_points: per query, the lowest triangle covering it (its
// weights and 3-D position) and how many distinct surface points cover it (0: none).
void uv_first_hits(const UvGrid &grid, const In &queries_, const Covers &covers) {
    auto queries = in<double>(queries_, "queries", 2, 2);
    auto out_c = cover_views(covers, queries.rows);
    const int64_t n = queries.rows;
    if (n >= ((int64_t)1 << 32)) throw nb::value_error("too many queries at once (at most 2**32)");
    nb::gil_scoped_release release;
    const std::vector<uint32_t> order = cell_order(grid, queries);
#pragma omp parallel
    {
        std::vector<double> kept;
#pragma omp for schedule(dynamic, kQueryChunk)
        for (int64_t j = 0; j < n; ++j) {
            const int64_t i = order[j];
            out_c.triangle[i] = -1;
            for (int k = 0; k < 3; ++k) out_c.barycentric(i, k) = out_c.position(i, k) = 0.0;
            out_c.count[i] = cover(grid, queries.row(i), kept, [&](int64_t f, const double *w, const double *x) {
                if (out_c.triangle[i] >= 0) return;
                out_c.triangle[i] = f;
                for (int k = 0; k < 3; ++k) {
                    out_c.barycentric(i, k) = w[k];
                    out_c.position(i, k) = x[k];
                }
            });
        }
    }
}

// Serves probe.UvGrid.surface_points(every=True): every distinct surface point of each
// query, query i's from row offsets[i] on (offsets: the running sum of uv_first_hits'
// counts); ``count`` gets the query's index.
void uv_all_hits(const UvGrid &grid, const In &queries_, const In &offsets_, const Covers &covers) {
    auto queries = in<double>(queries_, "queries", 2, 2);
    auto offsets = in<int64_t>(offsets_, "offsets", 1);
    if (offsets.rows != queries.rows + 1) throw nb::type_error("offsets: one per query, and the total");
    auto out_c = cover_views(covers, offsets[queries.rows]);
    const int64_t n = queries.rows;
    if (n >= ((int64_t)1 << 32)) throw nb::value_error("too many queries at once (at most 2**32)");
    nb::gil_scoped_release release;
    const std::vector<uint32_t> order = cell_order(grid, queries);
#pragma omp parallel
    {
        std::vector<double> kept;
#pragma omp for schedule(dynamic, kQueryChunk)
        for (int64_t j = 0; j < n; ++j) {
            const int64_t i = order[j];
            int64_t row = offsets[i];
            const int64_t end = offsets[i + 1];
            cover(grid, queries.row(i), kept, [&](int64_t f, const double *w, const double *x) {
                if (row >= end) return;  // offsets that do not match the counts: write no further
                out_c.triangle[row] = f;
                out_c.count[row] = i;
                for (int k = 0; k < 3; ++k) {
                    out_c.barycentric(row, k) = w[k];
                    out_c.position(row, k) = x[k];
                }
                ++row;
            });
        }
    }
}

}  // namespace

void bind_bvh(nb::module_ &m) {
    nb::class_<Hits>(m, "Hits", "Query results, one row per query (see bvh.cpp).")
        .def("__init__", [](Hits *self, Out triangle, Out barycentric, Out distance) {
            new (self) Hits{triangle, barycentric, distance};
        }, "triangle"_a, "barycentric"_a, "distance"_a);
    nb::class_<Bvh>(m, "Bvh", "A bounding-volume hierarchy over triangles (see bvh.hpp).")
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
    m.def("line_hits", &line_hits, "bvh"_a, "origins"_a, "directions"_a, "lo"_a, "hi"_a, "hits"_a);
    m.def("closest_hits", &closest_hits, "bvh"_a, "queries"_a, "limit"_a, "hits"_a);
    nb::class_<Covers>(m, "Covers", "surface_points' results (see bvh.cpp).")
        .def("__init__", [](Covers *self, Out triangle, Out barycentric, Out position, Out count) {
            new (self) Covers{triangle, barycentric, position, count};
        }, "triangle"_a, "barycentric"_a, "position"_a, "count"_a);
    nb::class_<UvGrid>(m, "UvGrid", "A grid over the triangles' texture coordinates (see bvh.cpp).")
        .def("__init__", [](UvGrid *self, const In &points, const In &uv, const In &triangles) {
            new (self) UvGrid();
            with_float(points, "points", [&](auto p) {
                with_float(uv, "uv", [&](auto u) {
                    with_index(triangles, "triangles", [&](auto i) {
                        auto pv = in<decltype(p)>(points, "points", 2, 3);
                        auto uvv = in<decltype(u)>(uv, "uv", 2, 2);
                        auto tv = in<decltype(i)>(triangles, "triangles", 2, 3);
                        nb::gil_scoped_release release;
                        self->build(pv, uvv, tv);
                    });
                });
            });
        }, "points"_a, "uv"_a, "triangles"_a)
        .def_ro("covering", &UvGrid::covering);
    m.def("uv_first_hits", &uv_first_hits, "grid"_a, "queries"_a, "covers"_a);
    m.def("uv_all_hits", &uv_all_hits, "grid"_a, "queries"_a, "offsets"_a, "covers"_a);
}

}  // namespace pvtexmap
