// Kernels of pvtexmap.tangents: MikkTSpace tangent frames.
//
// Two passes (see the module notes of pvtexmap.tangents). The fast pass (fan_sums,
// fan_finish) adds up every corner's contribution in vectorized blocks and certifies
// the points whose corners form one MikkTSpace group. The exact pass (corner_lists,
// point_frames, corner_frames, resolve_any_orientation) replays MikkTSpace's own
// grouping at the points it could not certify: seams, mirror lines, boundaries,
// degenerate triangles, welded duplicates.
//
// The arrays travel in small structs (Mesh, Lists, FaceFrames, Frames, Queues) with
// named fields, so no call can pass them in the wrong order.
#include "common.hpp"

namespace pvtexmap {

// Triangle flags written by triangle_frames (and kPreserving updated by
// resolve_any_orientation for triangles that have no tangent of their own).
constexpr uint8_t kPreserving = 1;  // signed UV area > 0 (u, v and the normal right-handed)
constexpr uint8_t kAny = 2;  // zero UV area or zero area: adds nothing, joins either orientation
constexpr uint8_t kDegenerate = 4;  // two corners at one position: copies a good corner's frame

// ----------------------------------------------------------------------------
// Tolerances
// ----------------------------------------------------------------------------
// The frames themselves follow MikkTSpace's own thresholds (kFltMin) and two of this
// file's (kMinCross, kFallbackAxis), shared by both passes. The fast pass's
// kDoubt* tolerances and kAngleTolerance (further down) only pick the points it may
// certify: a point they send to the exact pass gets the same frame there (to float32
// rounding), so a tolerance too strict costs time, never a different frame.
// pvtexmap.tangents uses normals as given within 0.1% of unit length
// (_UNIT_TOLERANCE) and normalizes the others before they reach the exact pass; the
// fast pass certifies only normals far closer to unit (kUnitNormal2).

// MikkTSpace's "not zero" threshold (FLT_MIN): a triangle has a frame of its own
// (else it is kAny) when its UV determinant, and its tangent's and bitangent's
// lengths relative to it, exceed this.
constexpr double kFltMin = 1.1754943508222875e-38;

// A unit T with |cross(N, T)| below this (N unit) lies along N, so B = w cross(N, T)
// would be rounding noise and the point gets the fallback frame instead: about eight
// float32 ulps of a unit vector (epsilon 1.2e-7), the precision frames are written in.
// write_frame (both passes) and fan_finish's kShortCross test the same bound.
constexpr double kMinCross = 1e-6;

// The fallback tangent is the x axis projected on the tangent plane, or y's once
// |n.x| reaches this: then |n.y| <= sqrt(1 - 0.9^2) = 0.44, so whichever axis is
// projected keeps a length of at least 0.44 and normalizes without loss.
constexpr double kFallbackAxis = 0.9;

// The triangle mesh the kernels read. points (N, 3), triangles (M, 3) int32/int64,
// uv (N, 2), normals (N, 3): what the fast pass reads and the exact pass projects
// on; unit_normals (N, 3): what B is built from (exact pass); vid (N,) int64 welded
// point ids (None or empty: every point is its own).
struct Mesh {
    In points, triangles, uv, normals, unit_normals, vid;
};

// The exact pass's corner lists (see corner_lists): verts (L,) int64, the (welded)
// points listed (empty: every point, by id); offsets (L + 1,) int64; corners int64,
// flat corner ids 3 f + i; flags (M,) uint8 triangle flags; largest list length.
struct Lists {
    Out verts, offsets, corners, flags;
    int64_t largest = 1;
};

// Per-triangle frames of the triangles ``rows`` (int64, ascending; empty: all, by id):
// unit tangents (F, 3), bitangents (F, 3) and magnitudes (F, 2), the last two may have
// no rows.
struct FaceFrames {
    Out rows, tangents, bitangents, magnitudes;
};

// Output frames, per point or per corner, float32: tangents (R, 3), bitangents
// (R, 3), handedness (R,); for MikkTSpace's own output also mikk_bitangents (R, 3)
// and magnitudes (R, 2).
struct Frames {
    Out tangents, bitangents, handedness, mikk_bitangents, magnitudes;
};

// The fast pass's queues of corners at another thread's points, one row per thread:
// index (T, Q) int64, values (T, Q, 4) float32, keys (T, Q) uint32, count (T,) int64.
struct Queues {
    Out index, values, keys, count;
};

namespace {

template <class A> bool has_rows(const A &a) { return a.is_valid() && a.ndim() > 0 && a.shape(0) > 0; }

// Edges p_b - p_a and p_c - p_a of a triangle, in float64.
template <class P>
inline void edge_vectors(const View<const P> &points, int64_t a, int64_t b, int64_t c, double e[6]) {
    for (int k = 0; k < 3; ++k) {
        e[k] = (double)points(b, k) - points(a, k);
        e[3 + k] = (double)points(c, k) - points(a, k);
    }
}

// A unit vector orthogonal to the unit normal n: x projected on its plane (y near x).
inline Vec3 fallback_tangent(double nx, double ny, double nz) {
    double tx, ty, tz;
    if (std::fabs(nx) < kFallbackAxis) {
        tx = 1.0 - nx * nx;
        ty = -nx * ny;
        tz = -nx * nz;
    } else {
        tx = -ny * nx;
        ty = 1.0 - ny * ny;
        tz = -ny * nz;
    }
    double inv = 1.0 / std::sqrt(tx * tx + ty * ty + tz * tz);
    return {tx * inv, ty * inv, tz * inv};
}

// Angle at p1 between the edges to p0 and p2, both projected on the plane of n.
template <class P>
inline double corner_angle(const View<const P> &points, int64_t p0, int64_t p1, int64_t p2,
                           double nx, double ny, double nz) {
    double ax = (double)points(p0, 0) - points(p1, 0);
    double ay = (double)points(p0, 1) - points(p1, 1);
    double az = (double)points(p0, 2) - points(p1, 2);
    double bx = (double)points(p2, 0) - points(p1, 0);
    double by = (double)points(p2, 1) - points(p1, 1);
    double bz = (double)points(p2, 2) - points(p1, 2);
    double d = ax * nx + ay * ny + az * nz;
    ax -= d * nx;
    ay -= d * ny;
    az -= d * nz;
    d = bx * nx + by * ny + bz * nz;
    bx -= d * nx;
    by -= d * ny;
    bz -= d * nz;
    double la = ax * ax + ay * ay + az * az;
    double lb = bx * bx + by * by + bz * bz;
    // a zero edge counts as it does in MikkTSpace: cos 0
    double cos = la > 0.0 && lb > 0.0 ? (ax * bx + ay * by + az * bz) / std::sqrt(la * lb) : 0.0;
    return std::acos(std::min(1.0, std::max(-1.0, cos)));
}

// Write T, B = w cross(N, T) (normalized) and w into row ``row``; n is the unit
// normal. A zero T becomes the fallback tangent, and so does a T along N (possible
// only where the given normal was zero).
inline void write_frame(const View<float> &out_t, const View<float> &out_b,
                        const View<float> &out_w, int64_t row, double tx, double ty, double tz,
                        double w, double nx, double ny, double nz) {
    double bx = ny * tz - nz * ty;
    double by = nz * tx - nx * tz;
    double bz = nx * ty - ny * tx;
    double length = std::sqrt(bx * bx + by * by + bz * bz);
    if (length < kMinCross) {
        Vec3 t = fallback_tangent(nx, ny, nz);
        tx = t.x;
        ty = t.y;
        tz = t.z;
        bx = ny * tz - nz * ty;
        by = nz * tx - nx * tz;
        bz = nx * ty - ny * tx;
        length = 1.0;
    }
    out_t(row, 0) = (float)tx;
    out_t(row, 1) = (float)ty;
    out_t(row, 2) = (float)tz;
    double scale = w / length;
    out_b(row, 0) = (float)(bx * scale);
    out_b(row, 1) = (float)(by * scale);
    out_b(row, 2) = (float)(bz * scale);
    out_w[row] = (float)w;
}

// Index of the (welded) point v in the ascending ``verts`` (empty: v itself), or -1.
inline int64_t local_index(const View<int64_t> &verts, int64_t v) {
    if (verts.rows == 0) return v;
    const int64_t *begin = verts.data, *end = verts.data + verts.rows;
    const int64_t *at = std::lower_bound(begin, end, v);
    return at != end && *at == v ? at - begin : -1;
}

template <class I> struct MeshTopology {
    View<const I> tri;
    View<const int64_t> vid;  // no rows: every point is its own
    explicit MeshTopology(const Mesh &m) : tri(in<I>(m.triangles, "triangles", 2, 3)) {
        if (has_rows(m.vid)) vid = in<int64_t>(m.vid, "vid", 1);
    }
    int64_t welded(int64_t p) const { return vid.rows ? vid[p] : p; }
};

struct ListViews {
    View<int64_t> verts, offsets, corners;
    View<uint8_t> flags;
    int64_t largest;
    explicit ListViews(const Lists &l)
        : offsets(out<int64_t>(l.offsets, "offsets", 1)),
          corners(out<int64_t>(l.corners, "corners", 1)),
          flags(out<uint8_t>(l.flags, "flags", 1)),
          largest(std::max<int64_t>(l.largest, 1)) {
        if (has_rows(l.verts)) verts = out<int64_t>(l.verts, "verts", 1);
    }
    int64_t start(int64_t v) const { return offsets[v]; }
    int64_t count(int64_t v) const { return offsets[v + 1] - offsets[v]; }
};

// Scratch for the fans of up to ``largest`` corners: edge neighbours left and right,
// group, orientation, the search stack and the edge keys, and the group sums.
struct FanScratch {
    std::vector<int64_t> nbl, nbr, grp, orient, stack, keys;
    std::vector<double> acc;  // (largest, 9)
    explicit FanScratch(int64_t largest)
        : nbl(largest), nbr(largest), grp(largest), orient(largest), stack(2 * largest),
          keys(2 * largest), acc(9 * largest) {}
};

// Neighbours across the edges at v, exactly as MikkTSpace pairs them. For local
// corner j, nbl[j] is the corner across the edge to the next point of its triangle
// and nbr[j] across the edge from the previous one (-1: none). An edge pairs with
// the first later triangle (in triangle order) that has it in the opposite direction
// and is still free.
template <class I>
void pair_fan(int64_t v, const MeshTopology<I> &mesh, const ListViews &lists, int64_t *nbl,
              int64_t *nbr, int64_t *keys) {
    const int64_t s = lists.start(v), k = lists.count(v), k2 = 2 * k;
    for (int64_t j = 0; j < k; ++j) {
        int64_t c = lists.corners[s + j];
        int64_t f = c / 3, i = c - 3 * f;
        int64_t a = mesh.welded(mesh.tri(f, (i + 1) % 3));
        int64_t b = mesh.welded(mesh.tri(f, (i + 2) % 3));
        nbl[j] = -1;
        nbr[j] = -1;
        keys[2 * j] = a * k2 + 2 * j;  // edge v -> a
        keys[2 * j + 1] = b * k2 + 2 * j + 1;  // edge b -> v
    }
    if (k2 <= 32) {
        for (int64_t x = 1; x < k2; ++x) {  // insertion sort
            int64_t key = keys[x];
            int64_t y = x - 1;
            while (y >= 0 && keys[y] > key) {
                keys[y + 1] = keys[y];
                --y;
            }
            keys[y + 1] = key;
        }
    } else {
        std::sort(keys, keys + k2);
    }
    int64_t e = 0;
    while (e < k2) {
        int64_t other = keys[e] / k2;
        int64_t r = e + 1;
        while (r < k2 && keys[r] / k2 == other) ++r;
        for (int64_t x = e; x < r - 1; ++x) {
            int64_t jx = (keys[x] % k2) >> 1, dx = keys[x] & 1;
            if ((dx == 0 ? nbl[jx] : nbr[jx]) >= 0) continue;
            for (int64_t y = x + 1; y < r; ++y) {
                int64_t jy = (keys[y] % k2) >> 1, dy = keys[y] & 1;
                if (dy == dx || (dy == 0 ? nbl[jy] : nbr[jy]) >= 0) continue;
                if (dx == 0) {
                    nbl[jx] = jy;
                    nbr[jy] = jx;
                } else {
                    nbr[jx] = jy;
                    nbl[jy] = jx;
                }
                break;
            }
        }
        e = r;
    }
}

// MikkTSpace's groups at v: corners joined across shared edges with one UV
// orientation. Every group starts at a triangle with a tangent (in corner order);
// grp[j] is the group of local corner j (-1: reached by none) and orient[g] the
// orientation of group g. Returns the number of groups.
int64_t group_fan(int64_t v, const ListViews &lists, FanScratch &s) {
    const int64_t start = lists.start(v), k = lists.count(v);
    int64_t *grp = s.grp.data(), *stack = s.stack.data();
    for (int64_t j = 0; j < k; ++j) grp[j] = -1;
    int64_t n_groups = 0;
    for (int64_t j = 0; j < k; ++j) {
        int64_t f = lists.corners[start + j] / 3;
        if (grp[j] >= 0 || lists.flags[f] & kAny) continue;
        int64_t o = lists.flags[f] & kPreserving;
        s.orient[n_groups] = o;
        stack[0] = j;
        int64_t top = 1;
        while (top > 0) {
            int64_t x = stack[--top];
            if (grp[x] >= 0 || (lists.flags[lists.corners[start + x] / 3] & kPreserving) != o)
                continue;
            grp[x] = n_groups;
            if (s.nbl[x] >= 0) stack[top++] = s.nbl[x];
            if (s.nbr[x] >= 0) stack[top++] = s.nbr[x];
        }
        ++n_groups;
    }
    return n_groups;
}

// acc[col:col+3] += angle * unit(v - (v . n) n) for v = vectors[r] (float64).
inline void add_projected(double *acc, int col, const View<float> &vectors, int64_t r, double nx,
                          double ny, double nz, double angle) {
    double x = vectors(r, 0), y = vectors(r, 1), z = vectors(r, 2);
    double d = x * nx + y * ny + z * nz;
    x -= d * nx;
    y -= d * ny;
    z -= d * nz;
    double length = std::sqrt(x * x + y * y + z * z);
    if (length > 0.0) {
        double w = angle / length;
        acc[col] += w * x;
        acc[col + 1] += w * y;
        acc[col + 2] += w * z;
    }
}

struct FaceViews {
    View<int64_t> rows;  // no rows: by triangle id
    View<float> tangents, bitangents, magnitudes;
    explicit FaceViews(const FaceFrames &f) : tangents(out<float>(f.tangents, "tangents", 2, 3)) {
        if (has_rows(f.rows)) rows = out<int64_t>(f.rows, "rows", 1);
        if (has_rows(f.bitangents)) bitangents = out<float>(f.bitangents, "bitangents", 2, 3);
        if (has_rows(f.magnitudes)) magnitudes = out<float>(f.magnitudes, "magnitudes", 2, 2);
    }
};

// Sum per group what MikkTSpace sums: angle-weighted, normal-projected unit tangents.
// acc[g] gets (T, B, mag_s, mag_t, angle sum); B and the magnitudes only when the
// face frames have bitangents. v is the index of the corner list, pv the point. T
// and B are normalized at the end (zero stays zero).
template <class P, class N, class I>
void fan_frames(int64_t v, int64_t pv, int64_t n_groups, const View<const P> &points,
                const MeshTopology<I> &mesh, const View<const N> &normals,
                const ListViews &lists, const FaceViews &faces, FanScratch &s) {
    const int64_t start = lists.start(v), k = lists.count(v);
    const bool full = faces.bitangents.rows > 0;
    const double nx = normals(pv, 0), ny = normals(pv, 1), nz = normals(pv, 2);
    double *acc = s.acc.data();
    std::fill(acc, acc + 9 * n_groups, 0.0);
    for (int64_t j = 0; j < k; ++j) {
        int64_t g = s.grp[j];
        int64_t c = lists.corners[start + j];
        int64_t f = c / 3;
        if (g < 0 || lists.flags[f] & kAny) continue;
        int64_t i = c - 3 * f;
        double angle = corner_angle(points, mesh.tri(f, (i + 2) % 3), mesh.tri(f, i),
                                    mesh.tri(f, (i + 1) % 3), nx, ny, nz);
        int64_t r = local_index(faces.rows, f);
        double *a = acc + 9 * g;
        add_projected(a, 0, faces.tangents, r, nx, ny, nz, angle);
        if (full) {
            add_projected(a, 3, faces.bitangents, r, nx, ny, nz, angle);
            a[6] += angle * faces.magnitudes(r, 0);
            a[7] += angle * faces.magnitudes(r, 1);
            a[8] += angle;
        }
    }
    for (int64_t g = 0; g < n_groups; ++g) {
        double *a = acc + 9 * g;
        for (int base : {0, 3}) {
            double length = std::sqrt(a[base] * a[base] + a[base + 1] * a[base + 1] +
                                      a[base + 2] * a[base + 2]);
            if (length > 0.0) {
                a[base] /= length;
                a[base + 1] /= length;
                a[base + 2] /= length;
            }
        }
        if (a[8] > 0.0) {
            a[6] /= a[8];
            a[7] /= a[8];
        }
    }
}

struct FrameViews {
    View<float> tangents, bitangents, handedness, mikk_bitangents, magnitudes;
    explicit FrameViews(const Frames &f)
        : tangents(out<float>(f.tangents, "tangents", 2, 3)),
          handedness(out<float>(f.handedness, "handedness", 1)) {
        if (f.bitangents.is_valid()) bitangents = out<float>(f.bitangents, "bitangents", 2, 3);
        if (has_rows(f.mikk_bitangents))
            mikk_bitangents = out<float>(f.mikk_bitangents, "mikk_bitangents", 2, 3);
        if (has_rows(f.magnitudes)) magnitudes = out<float>(f.magnitudes, "magnitudes", 2, 2);
    }
};

// ----------------------------------------------------------------------------
// Per-triangle frames, normals, fallbacks
// ----------------------------------------------------------------------------

// Serves tangents.triangle_tangents and the exact pass: per-triangle tangent and
// bitangent from UV deltas. With e1 = p1 - p0, e2 = p2 - p0, (du1, dv1) = uv1 - uv0,
// (du2, dv2) = uv2 - uv0 and det = du1 dv2 - dv1 du2:
// T = (dv2 e1 - dv1 e2) / det and B = (du1 e2 - du2 e1) / det. With ``unit`` the rows
// are T/|T|, B/|B| and the magnitudes (|T|, |B|) (MikkTSpace's vOs, vOt, fMagS,
// fMagT); otherwise T and B as they are. Triangles flagged kAny get zero rows. Only
// the triangles ``faces`` are computed: row q of the outputs is triangle faces[q]
// (flags are indexed by triangle id; ff.rows is not read). Outputs are float32 or
// float64.
template <class P, class U, class I, class O>
void triangle_frames(const Mesh &m, const In &faces_, const FaceFrames &ff, const Out &flags_,
                     bool unit) {
    auto points = in<P>(m.points, "points", 2, 3);
    auto uv = in<U>(m.uv, "uv", 2, 2);
    auto tri = in<I>(m.triangles, "triangles", 2, 3);
    auto faces = in<int64_t>(faces_, "faces", 1);
    auto tangents = out<O>(ff.tangents, "tangents", 2, 3);
    auto flags = out<uint8_t>(flags_, "flags", 1);
    View<O> bitangents, magnitudes;
    if (has_rows(ff.bitangents)) bitangents = out<O>(ff.bitangents, "bitangents", 2, 3);
    if (has_rows(ff.magnitudes)) magnitudes = out<O>(ff.magnitudes, "magnitudes", 2, 2);
    const bool want_b = bitangents.rows > 0, want_mag = magnitudes.rows > 0;
    if (tangents.rows != faces.rows || (want_b && bitangents.rows != faces.rows) ||
        (want_mag && magnitudes.rows != faces.rows) || flags.rows != tri.rows)
        throw nb::type_error("triangle_frames: one output row per face, one flag per triangle");
    nb::gil_scoped_release release;
#pragma omp parallel for
    for (int64_t q = 0; q < faces.rows; ++q) {
        const int64_t f = faces[q];
        const int64_t a = tri(f, 0), b = tri(f, 1), c = tri(f, 2);
        double e[6];
        edge_vectors(points, a, b, c, e);
        const double e1x = e[0], e1y = e[1], e1z = e[2], e2x = e[3], e2y = e[4], e2z = e[5];
        double du1 = (double)uv(b, 0) - uv(a, 0);
        double dv1 = (double)uv(b, 1) - uv(a, 1);
        double du2 = (double)uv(c, 0) - uv(a, 0);
        double dv2 = (double)uv(c, 1) - uv(a, 1);
        double det = du1 * dv2 - dv1 * du2;
        uint8_t flag = det > 0.0 ? kPreserving : 0;
        bool same01 = e1x == 0.0 && e1y == 0.0 && e1z == 0.0;
        bool same02 = e2x == 0.0 && e2y == 0.0 && e2z == 0.0;
        bool same12 = points(b, 0) == points(c, 0) && points(b, 1) == points(c, 1) &&
                      points(b, 2) == points(c, 2);
        if (same01 || same02 || same12) flag |= kDegenerate;
        double tx = dv2 * e1x - dv1 * e2x, ty = dv2 * e1y - dv1 * e2y, tz = dv2 * e1z - dv1 * e2z;
        double bx = du1 * e2x - du2 * e1x, by = du1 * e2y - du2 * e1y, bz = du1 * e2z - du2 * e1z;
        double cx = e1y * e2z - e1z * e2y, cy = e1z * e2x - e1x * e2z, cz = e1x * e2y - e1y * e2x;
        double area2 = cx * cx + cy * cy + cz * cz;
        double adet = std::fabs(det);
        double lt = std::sqrt(tx * tx + ty * ty + tz * tz);
        double lb = std::sqrt(bx * bx + by * by + bz * bz);
        bool usable = adet > kFltMin && area2 > 0.0 && lt > kFltMin * adet && lb > kFltMin * adet;
        double st, sb;
        if (!usable) {
            flag |= kAny;
            st = sb = 0.0;
        } else if (unit) {
            double sign = det > 0.0 ? 1.0 : -1.0;
            st = sign / lt;
            sb = sign / lb;
        } else {
            st = sb = 1.0 / det;
        }
        tangents(q, 0) = (O)(tx * st);
        tangents(q, 1) = (O)(ty * st);
        tangents(q, 2) = (O)(tz * st);
        if (want_b) {
            bitangents(q, 0) = (O)(bx * sb);
            bitangents(q, 1) = (O)(by * sb);
            bitangents(q, 2) = (O)(bz * sb);
        }
        if (want_mag) {
            magnitudes(q, 0) = (O)(usable ? lt / adet : 0.0);
            magnitudes(q, 1) = (O)(usable ? lb / adet : 0.0);
        }
        flags[f] = flag;
    }
}

// Serves tangents.smooth_normals: angle-weighted point normals of the triangles into
// ``out`` (zero rows stay zero). Serial, so each point adds its triangles in order.
template <class P, class I> void smooth_normals(const In &points_, const In &triangles_, const Out &out_) {
    auto points = in<P>(points_, "points", 2, 3);
    auto tri = in<I>(triangles_, "triangles", 2, 3);
    auto result = out<double>(out_, "out", 2, 3);
    if (result.rows != points.rows) throw nb::type_error("out must have one row per point");
    nb::gil_scoped_release release;
    std::fill(result.data, result.data + 3 * result.rows, 0.0);
    for (int64_t f = 0; f < tri.rows; ++f) {
        double e[6];
        edge_vectors(points, tri(f, 0), tri(f, 1), tri(f, 2), e);
        double nx = e[1] * e[5] - e[2] * e[4];
        double ny = e[2] * e[3] - e[0] * e[5];
        double nz = e[0] * e[4] - e[1] * e[3];
        double length = std::sqrt(nx * nx + ny * ny + nz * nz);
        if (length == 0.0) continue;
        nx /= length;
        ny /= length;
        nz /= length;
        for (int i = 0; i < 3; ++i) {
            int64_t p1 = tri(f, i);
            double angle = corner_angle(points, tri(f, (i + 2) % 3), p1, tri(f, (i + 1) % 3), nx, ny, nz);
            result(p1, 0) += angle * nx;
            result(p1, 1) += angle * ny;
            result(p1, 2) += angle * nz;
        }
    }
    for (int64_t p = 0; p < result.rows; ++p) {
        double *r = result.row(p);
        double length = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (length > 0.0) {
            r[0] /= length;
            r[1] /= length;
            r[2] /= length;
        }
    }
}

// Serves tangents._fallback_default: out[i] = fallback_tangent(normals[rows[i]]).
template <class N> void fallback_tangents(const In &normals_, const In &rows_, const Out &out_) {
    auto normals = in<N>(normals_, "normals", 2, 3);
    auto rows = in<int64_t>(rows_, "rows", 1);
    auto result = out<double>(out_, "out", 2, 3);
    nb::gil_scoped_release release;
#pragma omp parallel for
    for (int64_t i = 0; i < rows.rows; ++i) {
        int64_t r = rows[i];
        Vec3 t = fallback_tangent(normals(r, 0), normals(r, 1), normals(r, 2));
        result(i, 0) = t.x;
        result(i, 1) = t.y;
        result(i, 2) = t.z;
    }
}

// Serves tangents._with_bitangents: bitangents[i] = handedness[i] * cross(N, T) with
// N the unit normal of point rows[i] (normalized; T along N becomes the fallback
// tangent, in place).
template <class N> void bitangents(const In &unit_normals_, const In &rows_, const Frames &frames) {
    auto normals = in<N>(unit_normals_, "unit_normals", 2, 3);
    auto rows = in<int64_t>(rows_, "rows", 1);
    FrameViews o(frames);
    nb::gil_scoped_release release;
#pragma omp parallel for
    for (int64_t i = 0; i < rows.rows; ++i) {
        int64_t r = rows[i];
        write_frame(o.tangents, o.bitangents, o.handedness, i, o.tangents(i, 0), o.tangents(i, 1),
                    o.tangents(i, 2), o.handedness[i], normals(r, 0), normals(r, 1), normals(r, 2));
    }
}

// ----------------------------------------------------------------------------
// The exact pass
// ----------------------------------------------------------------------------

// Serves tangents._exact: ids (ascending) of the triangles with a corner at a point
// marked in ``mask``. Each thread lists its range of triangles into scratch of the
// smallest id type that holds them. With kCopy it also writes the connectivity, cast
// to D, into ``copy`` (3 M ids): the copy a split patches, made in this pass, which
// reads every id anyway.
template <class I, class S, class D, bool kCopy>
std::vector<int64_t> subset_faces(const View<const I> &tri, const View<const bool> &mask, D *copy,
                                  int n_threads) {
    const int64_t m = tri.rows;
    std::unique_ptr<S[]> found(new S[m]);  // not zeroed: every thread fills its own range
    std::vector<int64_t> counts(n_threads, 0);
#pragma omp parallel for num_threads(n_threads)
    for (int chunk = 0; chunk < n_threads; ++chunk) {
        const int64_t lo = chunk * m / n_threads, hi = (chunk + 1) * m / n_threads;
        int64_t at = lo;
        for (int64_t f = lo; f < hi; ++f) {
            const I a = tri(f, 0), b = tri(f, 1), c = tri(f, 2);
            if constexpr (kCopy) {
                copy[3 * f] = (D)a;
                copy[3 * f + 1] = (D)b;
                copy[3 * f + 2] = (D)c;
            }
            if (mask[(uint64_t)a] | mask[(uint64_t)b] | mask[(uint64_t)c]) found[at++] = (S)f;
        }
        counts[chunk] = at - lo;
    }
    int64_t total = 0;
    for (int64_t c : counts) total += c;
    std::vector<int64_t> faces(total);
    int64_t at = 0;
    for (int chunk = 0; chunk < n_threads; ++chunk) {
        const int64_t lo = chunk * m / n_threads;
        for (int64_t q = 0; q < counts[chunk]; ++q) faces[at++] = found[lo + q];
    }
    return faces;
}

// ``copy``: int32 or int64 with 3 M entries, or empty for no copy.
template <class I> nb::object subset_faces(const In &triangles_, const In &mask_, const Out &copy_,
                                           int n_threads) {
    auto tri = in<I>(triangles_, "triangles", 2, 3);
    auto mask = in<bool>(mask_, "mask", 1);
    const bool copying = has_rows(copy_);
    if (copying && (copy_.ndim() != 1 || (int64_t)copy_.shape(0) != 3 * tri.rows))
        throw nb::type_error("subset_faces: copy must be empty or hold 3 ids per triangle");
    std::vector<int64_t> faces;
    auto run = [&](auto s) {
        using S = decltype(s);
        if (!copying) {
            nb::gil_scoped_release release;
            faces = subset_faces<I, S, int32_t, false>(tri, mask, nullptr, n_threads);
            return;
        }
        with_index(copy_, "copy", [&](auto d) {
            using D = decltype(d);
            D *copy = out<D>(copy_, "copy", 1).data;
            nb::gil_scoped_release release;
            faces = subset_faces<I, S, D, true>(tri, mask, copy, n_threads);
        });
    };
    if (tri.rows < INT32_MAX) run(int32_t{});
    else run(int64_t{});
    return nb::cast(to_numpy(std::move(faces)));
}

// Serves tangents._exact: the corners of the non-degenerate triangles ``faces``
// grouped by (welded) point. Only the points lists.verts (ascending; empty: every
// point) get their corners listed, under their index l in verts: lists.offsets
// (L + 1) is filled so that corners[offsets[l]:offsets[l + 1]] are the flat corner
// ids 3 f + i at point verts[l], ascending; lists.corners must be large enough.
// Returns the largest count.
template <class I> int64_t corner_lists(const Mesh &m, const Lists &lists_, const In &faces_, int n_threads) {
    MeshTopology<I> mesh(m);
    ListViews lists(lists_);
    auto faces = in<int64_t>(faces_, "faces", 1);
    const int64_t nf = faces.rows, n = lists.offsets.rows - 1;
    std::vector<int64_t> counts((size_t)n_threads * n, 0);
    int64_t largest = 0;
    nb::gil_scoped_release release;
#pragma omp parallel for num_threads(n_threads)
    for (int chunk = 0; chunk < n_threads; ++chunk) {
        int64_t *mine = counts.data() + (size_t)chunk * n;
        for (int64_t q = chunk * nf / n_threads; q < (chunk + 1) * nf / n_threads; ++q) {
            int64_t f = faces[q];
            if (lists.flags[f] & kDegenerate) continue;
            for (int i = 0; i < 3; ++i) {
                int64_t v = local_index(lists.verts, mesh.welded(mesh.tri(f, i)));
                if (v >= 0) ++mine[v];
            }
        }
    }
    lists.offsets[0] = 0;
    for (int64_t v = 0; v < n; ++v) {
        int64_t total = 0;
        for (int chunk = 0; chunk < n_threads; ++chunk) {
            int64_t &c = counts[(size_t)chunk * n + v];
            int64_t here = c;
            c = lists.offsets[v] + total;
            total += here;
        }
        lists.offsets[v + 1] = lists.offsets[v] + total;
        largest = std::max(largest, total);
    }
#pragma omp parallel for num_threads(n_threads)
    for (int chunk = 0; chunk < n_threads; ++chunk) {
        int64_t *mine = counts.data() + (size_t)chunk * n;
        for (int64_t q = chunk * nf / n_threads; q < (chunk + 1) * nf / n_threads; ++q) {
            int64_t f = faces[q];
            if (lists.flags[f] & kDegenerate) continue;
            for (int i = 0; i < 3; ++i) {
                int64_t v = local_index(lists.verts, mesh.welded(mesh.tri(f, i)));
                if (v >= 0) lists.corners[mine[v]++] = 3 * f + i;
            }
        }
    }
    return largest;
}

// Serves tangents._exact: give every kAny triangle the orientation MikkTSpace gives
// it. Such a triangle takes the orientation of the first group (groups start in
// corner order) that reaches one of its corners; this is the one order dependency of
// MikkTSpace, so it is replayed here, serially, at the points that touch such
// triangles (``faces`` must hold every triangle at those points, ascending, and the
// lists their corner lists). Their kPreserving bits are updated in place.
template <class I> void resolve_any_orientation(const Mesh &m, const Lists &lists_, const In &faces_) {
    MeshTopology<I> mesh(m);
    ListViews lists(lists_);
    auto faces = in<int64_t>(faces_, "faces", 1);
    const int64_t n = lists.offsets.rows - 1;
    nb::gil_scoped_release release;
    std::vector<uint8_t> touched(n, 0), assigned(lists.corners.rows, 0), reached(mesh.tri.rows, 0);
    for (int64_t q = 0; q < faces.rows; ++q) {
        int64_t f = faces[q];
        if (lists.flags[f] & kAny && !(lists.flags[f] & kDegenerate))
            for (int i = 0; i < 3; ++i) {
                int64_t v = local_index(lists.verts, mesh.welded(mesh.tri(f, i)));
                if (v >= 0) touched[v] = 1;  // corners at unlisted points have no list
            }
    }
    FanScratch s(lists.largest);
    for (int64_t q = 0; q < faces.rows; ++q) {
        int64_t f = faces[q];
        if (lists.flags[f] & (kAny | kDegenerate)) continue;
        for (int i = 0; i < 3; ++i) {
            int64_t v = local_index(lists.verts, mesh.welded(mesh.tri(f, i)));
            if (v < 0 || !touched[v]) continue;
            const int64_t st = lists.start(v), k = lists.count(v);
            const int64_t *first = lists.corners.data + st;
            int64_t j = std::lower_bound(first, first + k, 3 * f + i) - first;
            if (assigned[st + j]) continue;
            pair_fan(v, mesh, lists, s.nbl.data(), s.nbr.data(), s.keys.data());
            uint8_t o = lists.flags[f] & kPreserving;
            s.stack[0] = j;
            int64_t top = 1;
            while (top > 0) {
                int64_t x = s.stack[--top];
                if (assigned[st + x]) continue;
                int64_t fx = lists.corners[st + x] / 3;
                if (lists.flags[fx] & kAny && !reached[fx])
                    lists.flags[fx] = (uint8_t)((lists.flags[fx] & ~kPreserving) | o);
                if ((lists.flags[fx] & kPreserving) != o) continue;
                assigned[st + x] = 1;
                reached[fx] = 1;
                if (s.nbl[x] >= 0) s.stack[top++] = s.nbl[x];
                if (s.nbr[x] >= 0) s.stack[top++] = s.nbr[x];
            }
        }
    }
}

// Serves tangent_frames' exact pass: frames of the listed points whose corners form
// one MikkTSpace group. Points with no corners are skipped. Points whose corners need
// more than one frame (mirror lines, separate fans, corners no group reaches, welded
// copies) get mixed[v] = 1 and are left for corner_frames; mixed is indexed like the
// lists. Tangents are projected on mesh.normals (as MikkTSpace does, length as given);
// B is built from mesh.unit_normals. Writes point rows of ``frames``.
template <class P, class N, class I>
void point_frames(const Mesh &m, const Lists &lists_, const FaceFrames &faces_,
                  const Frames &frames, const Out &mixed_, int n_threads) {
    auto points = in<P>(m.points, "points", 2, 3);
    auto normals = in<N>(m.normals, "normals", 2, 3);
    auto unit_normals = in<N>(m.unit_normals, "unit_normals", 2, 3);
    MeshTopology<I> mesh(m);
    ListViews lists(lists_);
    FaceViews faces(faces_);
    FrameViews o(frames);
    auto mixed = out<uint8_t>(mixed_, "mixed", 1);
    const int64_t nv = lists.offsets.rows - 1;
    const bool welded = mesh.vid.rows > 0;
    const int64_t n_chunks = std::max<int64_t>(1, std::min<int64_t>(nv, 16 * n_threads));
    nb::gil_scoped_release release;
#pragma omp parallel for num_threads(n_threads) schedule(dynamic)
    for (int64_t chunk = 0; chunk < n_chunks; ++chunk) {
        FanScratch s(lists.largest);
        for (int64_t v = chunk * nv / n_chunks; v < (chunk + 1) * nv / n_chunks; ++v) {
            const int64_t st = lists.start(v), k = lists.count(v);
            if (k == 0) continue;
            const int64_t pv = lists.verts.rows > 0 ? lists.verts[v] : v;
            const double nx = unit_normals(pv, 0), ny = unit_normals(pv, 1), nz = unit_normals(pv, 2);
            pair_fan(v, mesh, lists, s.nbl.data(), s.nbr.data(), s.keys.data());
            int64_t n_groups = group_fan(v, lists, s);
            bool simple = n_groups == 1;
            for (int64_t j = 0; j < k; ++j) {
                if (s.grp[j] != 0) simple = false;
                if (welded) {
                    int64_t c = lists.corners[st + j];
                    if (mesh.tri(c / 3, c % 3) != pv) simple = false;
                }
            }
            if (!simple) {
                mixed[v] = 1;
                continue;
            }
            fan_frames(v, pv, 1, points, mesh, normals, lists, faces, s);
            write_frame(o.tangents, o.bitangents, o.handedness, pv, s.acc[0], s.acc[1], s.acc[2],
                        s.orient[0] ? 1.0 : -1.0, nx, ny, nz);
        }
    }
}

// Serves tangent_frames and mikktspace_corners: per-corner frames at the listed points
// ``selected`` (indices of the lists). The corners of list selected[i] get rows
// out_offsets[i]:out_offsets[i + 1] of ``frames``: T, B = w cross(N, T) and w, where
// a zero T becomes the fallback tangent, and corners no group reaches get the fallback
// and w = -1 (MikkTSpace leaves them at its default). With face bitangents the output
// is MikkTSpace's exactly instead: T, its own bitangent (mikk_bitangents, the averaged
// projected B), the magnitudes and w, zero vectors kept, the default (1, 0, 0),
// (0, 1, 0), 1, 1, -1 where no group reaches (frames.bitangents is not written).
template <class P, class N, class I>
void corner_frames(const Mesh &m, const Lists &lists_, const FaceFrames &faces_,
                   const In &selected_, const In &out_offsets_, const Frames &frames, int n_threads) {
    auto points = in<P>(m.points, "points", 2, 3);
    auto normals = in<N>(m.normals, "normals", 2, 3);
    auto unit_normals = in<N>(m.unit_normals, "unit_normals", 2, 3);
    MeshTopology<I> mesh(m);
    ListViews lists(lists_);
    FaceViews faces(faces_);
    FrameViews o(frames);
    auto selected = in<int64_t>(selected_, "lists", 1);
    auto out_offsets = in<int64_t>(out_offsets_, "out_offsets", 1);
    const bool full = faces.bitangents.rows > 0;
    const int64_t nv = selected.rows;
    const int64_t n_chunks = std::max<int64_t>(1, std::min<int64_t>(nv, 16 * n_threads));
    nb::gil_scoped_release release;
#pragma omp parallel for num_threads(n_threads) schedule(dynamic)
    for (int64_t chunk = 0; chunk < n_chunks; ++chunk) {
        FanScratch s(lists.largest);
        for (int64_t iv = chunk * nv / n_chunks; iv < (chunk + 1) * nv / n_chunks; ++iv) {
            const int64_t v = selected[iv];
            const int64_t pv = lists.verts.rows > 0 ? lists.verts[v] : v;
            const double nx = unit_normals(pv, 0), ny = unit_normals(pv, 1), nz = unit_normals(pv, 2);
            const int64_t k = lists.count(v);
            pair_fan(v, mesh, lists, s.nbl.data(), s.nbr.data(), s.keys.data());
            int64_t n_groups = group_fan(v, lists, s);
            fan_frames(v, pv, n_groups, points, mesh, normals, lists, faces, s);
            for (int64_t j = 0; j < k; ++j) {
                const int64_t row = out_offsets[iv] + j;
                const int64_t g = s.grp[j];
                const double *a = s.acc.data() + 9 * std::max<int64_t>(g, 0);
                if (!full) {
                    if (g < 0)
                        write_frame(o.tangents, o.bitangents, o.handedness, row, 0.0, 0.0, 0.0, -1.0, nx, ny, nz);
                    else
                        write_frame(o.tangents, o.bitangents, o.handedness, row, a[0], a[1], a[2],
                                    s.orient[g] ? 1.0 : -1.0, nx, ny, nz);
                } else if (g < 0) {  // MikkTSpace's default frame
                    o.tangents(row, 0) = 1.0f;
                    o.tangents(row, 1) = 0.0f;
                    o.tangents(row, 2) = 0.0f;
                    o.mikk_bitangents(row, 0) = 0.0f;
                    o.mikk_bitangents(row, 1) = 1.0f;
                    o.mikk_bitangents(row, 2) = 0.0f;
                    o.magnitudes(row, 0) = 1.0f;
                    o.magnitudes(row, 1) = 1.0f;
                    o.handedness[row] = -1.0f;
                } else {
                    for (int c = 0; c < 3; ++c) {
                        o.tangents(row, c) = (float)a[c];
                        o.mikk_bitangents(row, c) = (float)a[3 + c];
                    }
                    o.magnitudes(row, 0) = (float)a[6];
                    o.magnitudes(row, 1) = (float)a[7];
                    o.handedness[row] = s.orient[g] ? 1.0f : -1.0f;
                }
            }
        }
    }
}

// ----------------------------------------------------------------------------
// The fast pass
// ----------------------------------------------------------------------------
// Every triangle adds, at each corner, its unit tangent projected on the point
// normal and weighted by the corner angle in the tangent plane (what MikkTSpace
// sums), in blocks that the compiler vectorizes (float32, polynomial atan2). A
// point is certified when its corners form one MikkTSpace group: every edge from
// the point is matched by the reverse edge of another corner of the same UV
// orientation (per corner hash(next) - hash(previous), with one hash per
// orientation, sums to zero: exactly so for a closed fan, never for an open one or
// one split by a single mirror line), no triangle is near degenerate, every normal
// is unit, and the projected corner angles sum to 2 pi (a second closed fan at the
// point would add its own turn). Every other point goes to the exact pass.

// Triangles (or points) per vectorized block: a block's scratch rows (31 floats per
// triangle, 32 KB) stay in a core's L1 data cache.
constexpr int kBlock = 256;
constexpr uint32_t kHashPreserving = 0x9E3779B1u;  // two odd multipliers 2 apart: their
constexpr uint32_t kHashMirrored = 0x9E3779B3u;  // difference maps distinct ids (< 2**31) apart
constexpr float kDoubtful = 1e6f;  // added to the angle sum of a corner the pass cannot judge
// A certified point's corner angles sum to 2 pi within this: far above the float32
// rounding of the sum (atan2f_poly errs by about 1e-7 per corner, so a fan of a
// hundred corners by 1e-5 at most), far below the whole turn a second closed fan at
// the point adds, and below kDoubtful, so one doubtful corner always fails it.
constexpr double kAngleTolerance = 1e-4;

// Which triangles the fast pass doubts (float32 arithmetic, epsilon 6e-8 per rounding):
// - kDoubtUvDet: a UV determinant du1 dv2 - dv1 du2 within this fraction of its terms'
//   magnitudes, so its sign (the UV orientation, all the pass takes from it) could be
//   a rounding error's; 1e-5 leaves a margin of more than a hundred roundings.
// - kDoubtSliver: |e1 x e2|^2 <= this |e1|^2 |e2|^2, i.e. the sine of the corner angle
//   at the first corner below 1e-5, the same relative bound as kDoubtUvDet, squared.
// - kTinyLength2F, kHugeLength2F: squared lengths (edges, the UV tangent) at or below
//   the first count as zero (lengths of 1e-15 and less), a UV tangent at or above the
//   second as overflowing: the corner sums square and multiply them again, and
//   float32 runs out at 1.2e-38 and 3.4e38. corner_sum floors the squared length of
//   the projected tangent at kTinyLength2F, so its division stays finite.
// - kUnitNormal2: a normal counts as unit when its squared length is within this of 1
//   (its length within 5e-6: float32-stored unit normals pass, normals rounded to a
//   few decimals do not and go to the exact pass, which uses them as given).
constexpr float kDoubtUvDet = 1e-5f;
constexpr float kDoubtSliver = 1e-10f;
constexpr float kTinyLength2F = 1e-30f;
constexpr float kHugeLength2F = 1e30f;
constexpr double kUnitNormal2 = 1e-5;
constexpr float kUnitNormal2F = (float)kUnitNormal2;

// fan_finish's codes for the points its branch-free loop cannot finish
constexpr uint8_t kToExact = 1;  // the exact pass decides (not certified)
constexpr uint8_t kNoCorners = 2;  // unused point: fallback frame, w = +1
constexpr uint8_t kOddNormal = 4;  // normal not unit (or NaN): normalize it first
constexpr uint8_t kShortCross = 8;  // cross(N, T) too short for B: fallback frame

// The hash sums share the (N, 3) float32 tangent array with the angle sums (column 1
// holds uint32 bits): read and written through memcpy, so no float is read as an int.
inline uint32_t load_bits(const float *p) {
    uint32_t u;
    std::memcpy(&u, p, 4);
    return u;
}
inline void store_bits(float *p, uint32_t u) { std::memcpy(p, &u, 4); }

struct Corner {
    float x, y, z, angle;
};

// Angle-weighted unit projection of T at a corner with edges a, b and unit normal n.
// The angle between a and b projected on the plane of n is
// atan2(|(a x b) . n|, a . b - (a . n)(b . n)); c = a x b.
inline Corner corner_sum(float ax, float ay, float az, float bx, float by, float bz, float nx,
                         float ny, float nz, float tx, float ty, float tz, float cx, float cy,
                         float cz) {
    float an = ax * nx + ay * ny + az * nz;
    float bn = bx * nx + by * ny + bz * nz;
    float angle = atan2f_poly(std::fabs(cx * nx + cy * ny + cz * nz), ax * bx + ay * by + az * bz - an * bn);
    float d = tx * nx + ty * ny + tz * nz;
    // the floor as a value: std::max binding the constant itself by reference makes GCC
    // compile the vectorized loop differently (the same results, other registers)
    float w = angle / std::sqrt(std::max(tx * tx + ty * ty + tz * tz - d * d, float{kTinyLength2F}));
    return {w * (tx - d * nx), w * (ty - d * ny), w * (tz - d * nz), angle};
}

// Where a fan's sums go: per point (N, 3) float32 tangent sums, and (N, 3) float32
// angle sums (column 0) with the hash bits in column 1; corners at another thread's
// points go to that thread's queue rows (room entries each), or mark the point exact.
struct FanTargets {
    float *tsum, *extra;
    int64_t *index;
    float *values;
    uint32_t *keys;
    uint8_t *exact;
    int64_t room;
};

// b - a rounded to float32. Two float32 values differ by a float64 exactly (their
// exponents are at most 29 apart) and float32 subtraction rounds that once, so they
// subtract in float32; float64 values in float64.
inline float difference(float b, float a) { return b - a; }
inline float difference(double b, double a) { return (float)(b - a); }

struct FanCounts {
    int64_t queued, bad_ids, bad_values, mirrored;
};

// Add a corner's sums (column t of rows base..base + 3 of ``out``) at p, or queue them
// when another thread owns p (or, with the queue full, leave p to the exact pass).
// Returns the new queue length.
inline int64_t fan_add(const FanTargets &s, uint64_t plo, uint64_t phi, int th, int64_t count,
                       uint64_t p, const float (*out)[kBlock], int base, int t, uint32_t hashed) {
    if (plo <= p && p < phi) {
        s.tsum[3 * p] += out[base][t];
        s.tsum[3 * p + 1] += out[base + 1][t];
        s.tsum[3 * p + 2] += out[base + 2][t];
        s.extra[3 * p] += out[base + 3][t];
        store_bits(s.extra + 3 * p + 1, load_bits(s.extra + 3 * p + 1) + hashed);
        return count;
    }
    if (count == s.room) {
        s.exact[p] = 1;  // the same value from any thread
        return count;
    }
    const int64_t q = th * s.room + count;
    s.index[q] = (int64_t)p;
    for (int k = 0; k < 4; ++k) s.values[4 * q + k] = out[base + k][t];
    s.keys[q] = hashed;
    return count + 1;
}

// One thread's share of fan_sums: triangles lo..hi, points plo..phi (n in all).
template <class P, class A, class I>
PVTEXMAP_HOT FanCounts fan_sums_thread(const P *points, const I *tri, const A *uv,
                                       const A *normals, FanTargets s, int64_t lo, int64_t hi,
                                       uint64_t plo, uint64_t phi, uint64_t n, int th) {
    float g[19][kBlock];
    float out_[12][kBlock];
    uint8_t mirrored[kBlock];
    uint8_t invalid[kBlock];
    float check[kBlock];  // NaN or inf when any input of the triangle is
    for (uint64_t i = plo; i < phi; ++i) {  // zero this thread's sums (first touch)
        s.tsum[3 * i] = 0.0f;
        s.tsum[3 * i + 1] = 0.0f;
        s.tsum[3 * i + 2] = 0.0f;
        s.extra[3 * i] = 0.0f;
        store_bits(s.extra + 3 * i + 1, 0u);
    }
    FanCounts counts{0, 0, 0, 0};
    for (int64_t start = lo; start < hi; start += kBlock) {
        const int size = (int)std::min<int64_t>(kBlock, hi - start);
        for (int t = 0; t < size; ++t) {
            const I *f = tri + 3 * (start + t);
            // unsigned: negative ids become huge, one test for both ends
            uint64_t a = (uint64_t)f[0], b = (uint64_t)f[1], c = (uint64_t)f[2];
            invalid[t] = (a >= n) | (b >= n) | (c >= n);
            if (invalid[t]) a = b = c = 0;
            const P *pa = points + 3 * a, *pb = points + 3 * b, *pc = points + 3 * c;
            for (int k = 0; k < 3; ++k) {
                g[k][t] = difference(pb[k], pa[k]);
                g[3 + k][t] = difference(pc[k], pa[k]);
                g[6 + k][t] = (float)normals[3 * a + k];
                g[9 + k][t] = (float)normals[3 * b + k];
                g[12 + k][t] = (float)normals[3 * c + k];
            }
            const A *ua = uv + 2 * a, *ub = uv + 2 * b, *uc = uv + 2 * c;
            g[15][t] = difference(ub[0], ua[0]);
            g[16][t] = difference(ub[1], ua[1]);
            g[17][t] = difference(uc[0], ua[0]);
            g[18][t] = difference(uc[1], ua[1]);
        }
#pragma omp simd
        for (int t = 0; t < size; ++t) {
            const float e1x = g[0][t], e1y = g[1][t], e1z = g[2][t];
            const float e2x = g[3][t], e2y = g[4][t], e2z = g[5][t];
            const float du1 = g[15][t], dv1 = g[16][t], du2 = g[17][t], dv2 = g[18][t];
            const float det = du1 * dv2 - dv1 * du2;
            const float sign = det > 0 ? 1.0f : -1.0f;
            const float tx = sign * (dv2 * e1x - dv1 * e2x);
            const float ty = sign * (dv2 * e1y - dv1 * e2y);
            const float tz = sign * (dv2 * e1z - dv1 * e2z);
            const float cx = e2y * e1z - e2z * e1y;
            const float cy = e2z * e1x - e2x * e1z;
            const float cz = e2x * e1y - e2y * e1x;
            const float fx = e2x - e1x, fy = e2y - e1y, fz = e2z - e1z;
            const float l1 = e1x * e1x + e1y * e1y + e1z * e1z;
            const float l2 = e2x * e2x + e2y * e2y + e2z * e2z;
            const float lf = fx * fx + fy * fy + fz * fz;
            const float lt = tx * tx + ty * ty + tz * tz;
            // anything near a degenerate case is left to the exact pass
            const float n0 = g[6][t] * g[6][t] + g[7][t] * g[7][t] + g[8][t] * g[8][t];
            const float n1 = g[9][t] * g[9][t] + g[10][t] * g[10][t] + g[11][t] * g[11][t];
            const float n2 = g[12][t] * g[12][t] + g[13][t] * g[13][t] + g[14][t] * g[14][t];
            const bool doubtful =
                (std::fabs(det) <= kDoubtUvDet * (std::fabs(du1 * dv2) + std::fabs(dv1 * du2))) |
                (cx * cx + cy * cy + cz * cz <= kDoubtSliver * l1 * l2) |
                (std::min(l1, std::min(l2, lf)) <= kTinyLength2F) | (lt <= kTinyLength2F) |
                (lt >= kHugeLength2F) | (std::fabs(n0 - 1.0f) > kUnitNormal2F) |
                (std::fabs(n1 - 1.0f) > kUnitNormal2F) | (std::fabs(n2 - 1.0f) > kUnitNormal2F);
            check[t] = det + lt + l1 + l2 + n0 + n1 + n2;
            const float penalty = doubtful ? kDoubtful : 0.0f;
            mirrored[t] = det > 0 ? 0 : 1;
            Corner r = corner_sum(e2x, e2y, e2z, e1x, e1y, e1z, g[6][t], g[7][t], g[8][t], tx, ty,
                                  tz, cx, cy, cz);
            out_[0][t] = r.x;
            out_[1][t] = r.y;
            out_[2][t] = r.z;
            out_[3][t] = sign * r.angle + penalty;
            r = corner_sum(-e1x, -e1y, -e1z, fx, fy, fz, g[9][t], g[10][t], g[11][t], tx, ty, tz,
                           cx, cy, cz);
            out_[4][t] = r.x;
            out_[5][t] = r.y;
            out_[6][t] = r.z;
            out_[7][t] = sign * r.angle + penalty;
            r = corner_sum(-fx, -fy, -fz, -e2x, -e2y, -e2z, g[12][t], g[13][t], g[14][t], tx, ty,
                           tz, cx, cy, cz);
            out_[8][t] = r.x;
            out_[9][t] = r.y;
            out_[10][t] = r.z;
            out_[11][t] = sign * r.angle + penalty;
        }
        for (int t = 0; t < size; ++t) {
            if ((load_bits(&check[t]) & 0x7F800000u) == 0x7F800000u) invalid[t] |= 2;
            if (invalid[t]) {
                counts.bad_ids += invalid[t] & 1;
                counts.bad_values += invalid[t] >> 1;
                continue;
            }
            const I *f = tri + 3 * (start + t);
            const uint64_t a = (uint64_t)f[0], b = (uint64_t)f[1], c = (uint64_t)f[2];
            counts.mirrored += mirrored[t];
            const uint32_t mult = mirrored[t] ? kHashMirrored : kHashPreserving;
            const uint32_t ha = (uint32_t)a * mult, hb = (uint32_t)b * mult, hc = (uint32_t)c * mult;
            counts.queued = fan_add(s, plo, phi, th, counts.queued, a, out_, 0, t, hb - hc);
            counts.queued = fan_add(s, plo, phi, th, counts.queued, b, out_, 4, t, hc - ha);
            counts.queued = fan_add(s, plo, phi, th, counts.queued, c, out_, 8, t, ha - hb);
        }
    }
    return counts;
}

// Serves tangent_frames: the sums of the certified fast pass (see the notes above).
// Per point: frames.bitangents (N, 3) float32 the weighted projected tangents;
// frames.tangents (N, 3) float32 the angle sum in column 0 (angles of mirrored corners
// count negative) and the hash sum in column 1 (the caller passes its output arrays,
// so no scratch memory is touched; each thread zeroes its points' rows first). Thread
// t takes the triangles t M / threads .. and owns the points t N / threads ..: corners
// at its own points it adds, the others it queues for fan_finish, so no two threads
// add to one point; past the queue's room a point gets exact[p] = 1 instead. Corners
// whose normal is not unit to kUnitNormal2 (squared) make their triangle doubtful.
//
// The inputs are checked on the way: status[t] counts thread t's triangles with a
// point id outside 0..N-1 (they are skipped, nothing is read for them) and those with
// a NaN or infinite value (or one too large for float32); both are skipped. status[t, 2]
// counts its valid triangles of mirrored UV orientation (det <= 0).
template <class P, class A, class I>
void fan_sums(const Mesh &m, const Frames &frames, const Queues &queues, const Out &exact_,
              const Out &status_) {
    auto points = in<P>(m.points, "points", 2, 3);
    auto tri = in<I>(m.triangles, "triangles", 2, 3);
    auto uv = in<A>(m.uv, "uv", 2, 2);
    auto normals = in<A>(m.normals, "normals", 2, 3);
    auto tsum = out<float>(frames.bitangents, "bitangents", 2, 3);
    auto extra = out<float>(frames.tangents, "tangents", 2, 3);
    auto count = out<int64_t>(queues.count, "count", 1);
    auto index = out<int64_t>(queues.index, "index", 2);
    auto exact = out<uint8_t>(exact_, "exact", 1);
    auto status = out<int64_t>(status_, "status", 2, 3);
    const int n_threads = (int)count.rows;
    const int64_t n = tsum.rows, m_tri = tri.rows;
    if (points.rows != n || uv.rows != n || normals.rows != n || extra.rows != n ||
        exact.rows != n || index.rows != n_threads || status.rows != n_threads)
        throw nb::type_error("fan_sums: one row per point in every point array, per thread in the queues");
    const FanTargets targets{tsum.data, extra.data, index.data,
                             out<float>(queues.values, "values", 3, 4 * index.cols).data,
                             out<uint32_t>(queues.keys, "keys", 2, index.cols).data, exact.data,
                             index.cols};
    nb::gil_scoped_release release;
#pragma omp parallel for num_threads(n_threads)
    for (int th = 0; th < n_threads; ++th) {
        FanCounts c = fan_sums_thread(points.data, tri.data, uv.data, normals.data, targets,
                                      th * m_tri / n_threads, (th + 1) * m_tri / n_threads,
                                      (uint64_t)(th * n / n_threads),
                                      (uint64_t)((th + 1) * n / n_threads), (uint64_t)n, th);
        count[th] = c.queued;
        status(th, 0) = c.bad_ids;
        status(th, 1) = c.bad_values;
        status(th, 2) = c.mirrored;
    }
}

// One thread's share of fan_finish: the points plo..phi.
template <class A>
PVTEXMAP_HOT int64_t fan_finish_thread(const A *normals, float *out_t, float *out_b, float *out_w,
                                       uint8_t *exact, const int64_t *count, const int64_t *index,
                                       const float *values, const uint32_t *keys, int64_t room,
                                       int n_threads, uint64_t plo, uint64_t phi) {
    int64_t bad = 0;
    for (int src = 0; src < n_threads; ++src) {
        for (int64_t k = 0; k < count[src]; ++k) {
            const int64_t q = src * room + k;
            const uint64_t p = (uint64_t)index[q];
            if (plo <= p && p < phi) {
                out_b[3 * p] += values[4 * q];
                out_b[3 * p + 1] += values[4 * q + 1];
                out_b[3 * p + 2] += values[4 * q + 2];
                out_t[3 * p] += values[4 * q + 3];
                store_bits(out_t + 3 * p + 1, load_bits(out_t + 3 * p + 1) + keys[q]);
            }
        }
    }
    // sums and normal copied out first, so the arithmetic below vectorizes (the output
    // rows alias the sums)
    double tin[8][kBlock];
    uint32_t hin[kBlock];
    float fout[7][kBlock];
    uint8_t cout[kBlock];
    for (uint64_t start = plo; start < phi; start += kBlock) {
        const int size = (int)std::min<uint64_t>(kBlock, phi - start);
        for (int t = 0; t < size; ++t) {
            const uint64_t p = start + t;
            tin[0][t] = out_b[3 * p];
            tin[1][t] = out_b[3 * p + 1];
            tin[2][t] = out_b[3 * p + 2];
            tin[3][t] = out_t[3 * p];
            tin[4][t] = normals[3 * p];
            tin[5][t] = normals[3 * p + 1];
            tin[6][t] = normals[3 * p + 2];
            tin[7][t] = exact[p];
            hin[t] = load_bits(out_t + 3 * p + 1);
        }
#pragma omp simd
        for (int t = 0; t < size; ++t) {
            double tx = tin[0][t], ty = tin[1][t], tz = tin[2][t];
            const double angle = tin[3][t];
            const double nx = tin[4][t], ny = tin[5][t], nz = tin[6][t];
            const bool queued = tin[7][t] != 0;
            const bool none = (angle == 0.0) & (hin[t] == 0) & !queued;
            const bool to_exact = queued | (hin[t] != 0) |
                                  (std::fabs(std::fabs(angle) - 2.0 * kPi) > kAngleTolerance);
            const bool odd = !(std::fabs(nx * nx + ny * ny + nz * nz - 1.0) <= kUnitNormal2);  // NaN too
            const double length = std::sqrt(tx * tx + ty * ty + tz * tz);
            const double inv = length > 0.0 ? 1.0 / length : 0.0;
            tx *= inv;
            ty *= inv;
            tz *= inv;
            const double w = angle > 0.0 ? 1.0 : -1.0;
            const double bx = ny * tz - nz * ty, by = nz * tx - nx * tz, bz = nx * ty - ny * tx;
            const double cross = std::sqrt(bx * bx + by * by + bz * bz);
            const double scale = cross > 0.0 ? w / cross : 0.0;
            fout[0][t] = (float)tx;
            fout[1][t] = (float)ty;
            fout[2][t] = (float)tz;
            fout[3][t] = (float)(bx * scale);
            fout[4][t] = (float)(by * scale);
            fout[5][t] = (float)(bz * scale);
            fout[6][t] = (float)w;
            cout[t] = (uint8_t)((none ? kNoCorners : (to_exact ? kToExact : 0)) |
                                (odd ? kOddNormal : 0) | (cross < kMinCross ? kShortCross : 0));
        }
        for (int t = 0; t < size; ++t) {
            const uint64_t p = start + t;
            out_t[3 * p] = fout[0][t];
            out_t[3 * p + 1] = fout[1][t];
            out_t[3 * p + 2] = fout[2][t];
            out_b[3 * p] = fout[3][t];
            out_b[3 * p + 1] = fout[4][t];
            out_b[3 * p + 2] = fout[5][t];
            out_w[p] = fout[6][t];
            exact[p] = cout[t];
        }
    }
    const View<float> vt{out_t, 0, 3}, vb{out_b, 0, 3}, vw{out_w, 0, 1};
    for (uint64_t p = plo; p < phi; ++p) {
        const uint8_t code = exact[p];
        if (code == 0) continue;
        double nx = normals[3 * p], ny = normals[3 * p + 1], nz = normals[3 * p + 2];
        if (code & kOddNormal) {
            double length2 = nx * nx + ny * ny + nz * nz;
            if (!std::isfinite(length2)) {
                ++bad;
                nx = 0.0, ny = 0.0, nz = 1.0, length2 = 1.0;
            }
            if (length2 > 0.0) {
                double inv = 1.0 / std::sqrt(length2);
                nx *= inv, ny *= inv, nz *= inv;
            } else {
                nx = 0.0, ny = 0.0, nz = 1.0;
            }
        }
        if (code & (kNoCorners | kToExact)) {
            exact[p] = code & kToExact;
            write_frame(vt, vb, vw, p, 0.0, 0.0, 0.0, 1.0, nx, ny, nz);
        } else {  // certified: B again from the normalized normal, or the fallback frame
            exact[p] = 0;
            const bool keep = (code & kOddNormal) != 0;
            write_frame(vt, vb, vw, p, keep ? (double)out_t[3 * p] : 0.0,
                        keep ? (double)out_t[3 * p + 1] : 0.0, keep ? (double)out_t[3 * p + 2] : 0.0,
                        out_w[p], nx, ny, nz);
        }
    }
    return bad;
}

// Serves tangent_frames: frames of the certified points and of unused ones (fallback,
// w = +1), in place. frames.bitangents and frames.tangents hold fan_sums' sums on
// entry; each thread first adds the queued corners at its points. Points left to the
// exact pass (exact may be set already) get exact[p] = 1 (and the fallback frame until
// it replaces it). Returns the number of NaN or infinite normals.
//
// A branch-free loop (it vectorizes) writes every point's frame and, in ``exact``, a
// code for the few it cannot finish; a second loop finishes those one by one and
// leaves ``exact`` 0 or 1.
template <class A>
int64_t fan_finish(const Mesh &m, const Frames &frames, const Queues &queues, const Out &exact_) {
    auto normals = in<A>(m.normals, "normals", 2, 3);
    FrameViews o(frames);
    auto exact = out<uint8_t>(exact_, "exact", 1);
    auto count = out<int64_t>(queues.count, "count", 1);
    auto index = out<int64_t>(queues.index, "index", 2);
    const int64_t room = index.cols, n = normals.rows;
    const float *values = out<float>(queues.values, "values", 3, 4 * room).data;
    const uint32_t *keys = out<uint32_t>(queues.keys, "keys", 2, room).data;
    const int n_threads = (int)count.rows;
    if (o.tangents.rows != n || o.bitangents.rows != n || o.handedness.rows != n || exact.rows != n)
        throw nb::type_error("fan_finish: one row per point in every point array");
    int64_t bad = 0;
    nb::gil_scoped_release release;
#pragma omp parallel for num_threads(n_threads) reduction(+ : bad)
    for (int th = 0; th < n_threads; ++th)
        bad += fan_finish_thread(normals.data, o.tangents.data, o.bitangents.data,
                                 o.handedness.data, exact.data, count.data, index.data, values,
                                 keys, room, n_threads, (uint64_t)(th * n / n_threads),
                                 (uint64_t)((th + 1) * n / n_threads));
    return bad;
}

template <class A, class F> decltype(auto) with_mesh_types(const Mesh &m, const A &attribute, const char *name, F &&f) {
    return with_float(m.points, "points", [&](auto p) {
        return with_float(attribute, name, [&](auto a) {
            return with_index(m.triangles, "triangles", [&](auto i) { return f(p, a, i); });
        });
    });
}

}  // namespace

void bind_tangents(nb::module_ &m) {
    m.attr("FRAME_PRESERVING") = kPreserving;
    m.attr("FRAME_ANY") = kAny;
    m.attr("FRAME_DEGENERATE") = kDegenerate;

    nb::class_<Mesh>(m, "Mesh", "The triangle mesh the tangent kernels read (see tangents.cpp).")
        .def("__init__", [](Mesh *self, In points, In triangles, In uv, In normals, In unit_normals, In vid) {
            new (self) Mesh{points, triangles, uv, normals, unit_normals, vid};
        }, "points"_a, "triangles"_a, nb::arg("uv").none() = nb::none(),
           nb::arg("normals").none() = nb::none(), nb::arg("unit_normals").none() = nb::none(),
           nb::arg("vid").none() = nb::none());
    nb::class_<Lists>(m, "Lists", "The exact pass's corner lists (see tangents.cpp).")
        .def("__init__", [](Lists *self, Out verts, Out offsets, Out corners, Out flags, int64_t largest) {
            new (self) Lists{verts, offsets, corners, flags, largest};
        }, "verts"_a, "offsets"_a, "corners"_a, "flags"_a, "largest"_a = 1)
        .def_rw("largest", &Lists::largest);
    nb::class_<FaceFrames>(m, "FaceFrames", "Per-triangle frames of some triangles (see tangents.cpp).")
        .def("__init__", [](FaceFrames *self, Out rows, Out tangents, Out bitangents, Out magnitudes) {
            new (self) FaceFrames{rows, tangents, bitangents, magnitudes};
        }, nb::arg("rows").none(), "tangents"_a, nb::arg("bitangents").none() = nb::none(),
           nb::arg("magnitudes").none() = nb::none());
    nb::class_<Frames>(m, "Frames", "Output frames, per point or per corner (see tangents.cpp).")
        .def("__init__", [](Frames *self, Out tangents, Out bitangents, Out handedness,
                            Out mikk_bitangents, Out magnitudes) {
            new (self) Frames{tangents, bitangents, handedness, mikk_bitangents, magnitudes};
        }, "tangents"_a, nb::arg("bitangents").none() = nb::none(), "handedness"_a,
           nb::arg("mikk_bitangents").none() = nb::none(), nb::arg("magnitudes").none() = nb::none());
    nb::class_<Queues>(m, "Queues", "The fast pass's queues between threads (see tangents.cpp).")
        .def("__init__", [](Queues *self, Out index, Out values, Out keys, Out count) {
            new (self) Queues{index, values, keys, count};
        }, "index"_a, "values"_a, "keys"_a, "count"_a);

    m.def("triangle_frames", [](const Mesh &mesh, const In &faces, const FaceFrames &frames,
                                const Out &flags, bool unit) {
        with_mesh_types(mesh, mesh.uv, "uv", [&](auto p, auto u, auto i) {
            with_float(frames.tangents, "tangents", [&](auto o) {
                triangle_frames<decltype(p), decltype(u), decltype(i), decltype(o)>(mesh, faces, frames,
                                                                                    flags, unit);
            });
        });
    }, "mesh"_a, "faces"_a, "frames"_a, "flags"_a, "unit"_a);
    m.def("smooth_normals", [](const In &points, const In &triangles, const Out &out) {
        with_float(points, "points", [&](auto p) {
            with_index(triangles, "triangles", [&](auto i) {
                smooth_normals<decltype(p), decltype(i)>(points, triangles, out);
            });
        });
    }, "points"_a, "triangles"_a, "out"_a);
    m.def("fallback_tangents", [](const In &normals, const In &rows, const Out &out) {
        with_float(normals, "normals", [&](auto n) { fallback_tangents<decltype(n)>(normals, rows, out); });
    }, "normals"_a, "rows"_a, "out"_a);
    m.def("bitangents", [](const In &unit_normals, const In &rows, const Frames &frames) {
        with_float(unit_normals, "unit_normals", [&](auto n) { bitangents<decltype(n)>(unit_normals, rows, frames); });
    }, "unit_normals"_a, "rows"_a, "frames"_a);
    m.def("subset_faces", [](const In &triangles, const In &mask, const Out &copy, int n_threads) {
        return with_index(triangles, "triangles", [&](auto i) {
            return subset_faces<decltype(i)>(triangles, mask, copy, n_threads);
        });
    }, "triangles"_a, "mask"_a, "copy"_a, "n_threads"_a);
    m.def("corner_lists", [](const Mesh &mesh, const Lists &lists, const In &faces, int n_threads) {
        return with_index(mesh.triangles, "triangles", [&](auto i) {
            return corner_lists<decltype(i)>(mesh, lists, faces, n_threads);
        });
    }, "mesh"_a, "lists"_a, "faces"_a, "n_threads"_a);
    m.def("resolve_any_orientation", [](const Mesh &mesh, const Lists &lists, const In &faces) {
        with_index(mesh.triangles, "triangles", [&](auto i) {
            resolve_any_orientation<decltype(i)>(mesh, lists, faces);
        });
    }, "mesh"_a, "lists"_a, "faces"_a);
    m.def("point_frames", [](const Mesh &mesh, const Lists &lists, const FaceFrames &faces,
                             const Frames &frames, const Out &mixed, int n_threads) {
        with_mesh_types(mesh, mesh.normals, "normals", [&](auto p, auto n, auto i) {
            point_frames<decltype(p), decltype(n), decltype(i)>(mesh, lists, faces, frames, mixed, n_threads);
        });
    }, "mesh"_a, "lists"_a, "faces"_a, "frames"_a, "mixed"_a, "n_threads"_a);
    m.def("corner_frames", [](const Mesh &mesh, const Lists &lists, const FaceFrames &faces,
                              const In &selected, const In &out_offsets, const Frames &frames,
                              int n_threads) {
        with_mesh_types(mesh, mesh.normals, "normals", [&](auto p, auto n, auto i) {
            corner_frames<decltype(p), decltype(n), decltype(i)>(mesh, lists, faces, selected,
                                                                 out_offsets, frames, n_threads);
        });
    }, "mesh"_a, "lists"_a, "faces"_a, "selected"_a, "out_offsets"_a, "frames"_a, "n_threads"_a);
    m.def("fan_sums", [](const Mesh &mesh, const Frames &frames, const Queues &queues,
                         const Out &exact, const Out &status) {
        with_mesh_types(mesh, mesh.uv, "uv", [&](auto p, auto a, auto i) {
            fan_sums<decltype(p), decltype(a), decltype(i)>(mesh, frames, queues, exact, status);
        });
    }, "mesh"_a, "frames"_a, "queues"_a, "exact"_a, "status"_a);
    m.def("fan_finish", [](const Mesh &mesh, const Frames &frames, const Queues &queues, const Out &exact) {
        return with_float(mesh.normals, "normals", [&](auto a) {
            return fan_finish<decltype(a)>(mesh, frames, queues, exact);
        });
    }, "mesh"_a, "frames"_a, "queues"_a, "exact"_a);
}

}  // namespace pvtexmap
