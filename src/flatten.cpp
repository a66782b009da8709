// Kernels of pvtexmap.flatten: every chart of a mesh flattened on its own, in parallel.
//
// Each chart is a set of triangles; its points are numbered locally and every
// triangle is laid into its own plane (its first edge along x), which is all the
// energies below need of the surface:
//
// - LSCM, the least squares conformal map (Levy et al. 2002), as the quadratic
//   form of Mullen et al. 2008: the Dirichlet energy of (u, v) minus the signed UV
//   area (from the boundary edges), zero exactly for a similarity of a planar
//   chart; two boundary points far apart are pinned, so the boundary is free.
// - ARAP, as-rigid-as-possible (Liu et al. 2008): from the LSCM layout, a local
//   step fits each triangle's closest rotation and a global step solves one
//   cotangent-Laplacian system (factored once) for the points, some iterations.
// - harmonic: the boundary loop pinned to a circle by arc length, the inside the
//   cotangent-harmonic map of it.
//
// All three solve sparse symmetric positive definite systems by Eigen's simplicial
// LDL^T (AMD ordering). A chart that is not an open, orientable, manifold surface
// of genus 0, or whose solve fails, gets a status instead of coordinates (it is
// never NaN); the core module turns a status into its message.
#include "common.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

namespace pvtexmap {
namespace {

// The flattenings; the names and order are pvtexmap.names.FLATTEN_METHODS.
enum class Flattening { lscm = 0, arap = 1, harmonic = 2 };
// What became of a chart; the names and order are pvtexmap.flatten.CHART_STATUS.
enum Status : int32_t { kFlat = 0, kClosed = 1, kHandles = 2, kNonManifold = 3, kDegenerate = 4,
                        kPieces = 5, kFailed = 6 };

using Sparse = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

// The system Q x = b of n unknowns with some of them pinned: Q restricted to the
// free unknowns is factored once, then solved for any b and pinned values.
class Pinned {
  public:
    Pinned(int64_t n, const std::vector<Triplet> &q, const std::vector<char> &pinned)
        : index_(n, -1) {
        int64_t &free = free_;
        for (int64_t i = 0; i < n; ++i)
            if (!pinned[i]) index_[i] = free++;
        std::vector<Triplet> inner;
        inner.reserve(q.size());
        for (const Triplet &t : q) {
            int64_t r = index_[t.row()], c = index_[t.col()];
            if (r < 0) continue;
            if (c >= 0) inner.emplace_back(r, c, t.value());
            else coupling_.emplace_back(r, t.col(), t.value());
        }
        if (free == 0) return;  // everything pinned: nothing to solve
        Sparse matrix(free, free);
        matrix.setFromTriplets(inner.begin(), inner.end());  // duplicates are summed
        solver_.compute(matrix);
        ok_ = solver_.info() == Eigen::Success;
    }

    bool ok() const { return ok_; }

    // x holds the pinned values on entry and the solution on return; b (n entries,
    // or empty for zero) is the right-hand side. False where the result is not finite.
    bool solve(std::vector<double> &x, const std::vector<double> &b) const {
        const int64_t n = (int64_t)index_.size();
        if (free_ == 0) return true;
        Eigen::VectorXd rhs = Eigen::VectorXd::Zero(free_);
        if (!b.empty())
            for (int64_t i = 0; i < n; ++i)
                if (index_[i] >= 0) rhs[index_[i]] = b[i];
        for (const Triplet &t : coupling_) rhs[t.row()] -= t.value() * x[t.col()];
        Eigen::VectorXd solution = solver_.solve(rhs);
        if (solver_.info() != Eigen::Success) return false;
        for (int64_t i = 0; i < n; ++i) {
            if (index_[i] < 0) continue;
            double value = solution[index_[i]];
            if (!std::isfinite(value)) return false;
            x[i] = value;
        }
        return true;
    }

  private:
    std::vector<int64_t> index_;     // free unknown of each unknown, -1 where pinned
    std::vector<Triplet> coupling_;  // Q's entries in a free row and a pinned column
    Eigen::SimplicialLDLT<Sparse> solver_;
    int64_t free_ = 0;  // free unknowns
    bool ok_ = true;
};

// One chart: its points numbered locally and its triangles in their own planes.
struct Chart {
    std::vector<int64_t> point;               // global id of each local point
    std::vector<std::array<int64_t, 3>> tri;  // local ids of each triangle's corners
    std::vector<std::array<double, 3>> x, y;  // corners in the triangle's plane (x0 = y0 = y1 = 0)
    std::vector<std::array<double, 3>> half_cot;  // half the cotangent at each corner
    std::vector<double> area;
    std::vector<int64_t> next;  // boundary: the point after each point along it, or -1
    std::vector<std::vector<int64_t>> loops;  // the boundary loops, in the triangles' winding
};

// The cotangent Laplacian: sum over edges of w_ij (f_i - f_j)^2 = the Dirichlet energy
// of f (its integral of |grad f|^2), for any signs of the weights a positive
// semidefinite form, constant functions its kernel. ``offset`` places it in a larger
// system (the v block of LSCM), ``scale`` multiplies it.
void add_laplacian(const Chart &c, std::vector<Triplet> &q, int64_t offset, double scale) {
    for (size_t t = 0; t < c.tri.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            int64_t i = c.tri[t][(k + 1) % 3] + offset, j = c.tri[t][(k + 2) % 3] + offset;
            double w = scale * c.half_cot[t][k];
            q.emplace_back(i, i, w);
            q.emplace_back(j, j, w);
            q.emplace_back(i, j, -w);
            q.emplace_back(j, i, -w);
        }
}

// Local numbering, planar triangles, boundary loops; a status other than kFlat where
// the chart cannot be flattened as one piece.
template <class I>
Status build(const View<const double> &points, const View<const I> &triangles,
             const int64_t *members, int64_t count, Chart &c) {
    c.point.resize(3 * count);
    for (int64_t t = 0; t < count; ++t)
        for (int k = 0; k < 3; ++k) c.point[3 * t + k] = (int64_t)triangles(members[t], k);
    std::sort(c.point.begin(), c.point.end());
    c.point.erase(std::unique(c.point.begin(), c.point.end()), c.point.end());
    const int64_t n = (int64_t)c.point.size();
    c.tri.resize(count);
    c.x.resize(count);
    c.y.resize(count);
    c.half_cot.resize(count);
    c.area.resize(count);
    for (int64_t t = 0; t < count; ++t) {
        std::array<int64_t, 3> &tri = c.tri[t];
        for (int k = 0; k < 3; ++k)
            tri[k] = std::lower_bound(c.point.begin(), c.point.end(),
                                      (int64_t)triangles(members[t], k)) - c.point.begin();
        if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) return kDegenerate;
        const double *p0 = points.row(c.point[tri[0]]), *p1 = points.row(c.point[tri[1]]),
                     *p2 = points.row(c.point[tri[2]]);
        double e[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
        double f[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        double length = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        double cx = e[1] * f[2] - e[2] * f[1], cy = e[2] * f[0] - e[0] * f[2],
               cz = e[0] * f[1] - e[1] * f[0];
        double twice_area = std::sqrt(cx * cx + cy * cy + cz * cz);
        if (!(twice_area > 0.0) || !(length > 0.0)) return kDegenerate;
        c.x[t] = {0.0, length, (e[0] * f[0] + e[1] * f[1] + e[2] * f[2]) / length};
        c.y[t] = {0.0, 0.0, twice_area / length};
        c.area[t] = 0.5 * twice_area;
        for (int k = 0; k < 3; ++k) {  // cot = (a . b) / |a x b| of the corner's two edges
            int i = (k + 1) % 3, j = (k + 2) % 3;
            double ax = c.x[t][i] - c.x[t][k], ay = c.y[t][i] - c.y[t][k];
            double bx = c.x[t][j] - c.x[t][k], by = c.y[t][j] - c.y[t][k];
            c.half_cot[t][k] = 0.5 * (ax * bx + ay * by) / twice_area;
        }
        if (!std::isfinite(c.half_cot[t][0] + c.half_cot[t][1] + c.half_cot[t][2]))
            return kDegenerate;
    }
    // the edges: (low, high, start) of every half-edge, sorted, so the halves of one
    // edge are neighbours
    std::vector<std::array<int64_t, 3>> half(3 * count);
    for (int64_t t = 0; t < count; ++t)
        for (int k = 0; k < 3; ++k) {
            int64_t a = c.tri[t][k], b = c.tri[t][(k + 1) % 3];
            half[3 * t + k] = {std::min(a, b), std::max(a, b), a};
        }
    std::sort(half.begin(), half.end());
    c.next.assign(n, -1);
    int64_t edges = 0;
    for (size_t h = 0; h < half.size();) {
        size_t end = h + 1;
        while (end < half.size() && half[end][0] == half[h][0] && half[end][1] == half[h][1])
            ++end;
        ++edges;
        if (end - h > 2) return kNonManifold;
        if (end - h == 2 && half[h][2] == half[h + 1][2]) return kNonManifold;  // misoriented
        if (end - h == 1) {
            int64_t start = half[h][2], stop = start == half[h][0] ? half[h][1] : half[h][0];
            if (c.next[start] >= 0) return kNonManifold;  // two boundary loops touch here
            c.next[start] = stop;
        }
        h = end;
    }
    std::vector<char> seen(n, 0);
    for (int64_t p = 0; p < n; ++p) {
        if (c.next[p] < 0 || seen[p]) continue;
        std::vector<int64_t> loop;
        for (int64_t q = p; !seen[q]; q = c.next[q]) {
            if (c.next[q] < 0) return kNonManifold;  // a boundary that does not close
            seen[q] = 1;
            loop.push_back(q);
        }
        c.loops.push_back(std::move(loop));
    }
    // pieces: points joined by the triangles' edges (union-find, roots the smallest)
    std::vector<int64_t> root(n);
    for (int64_t p = 0; p < n; ++p) root[p] = p;
    auto find = [&](int64_t p) {
        while (root[p] != p) p = root[p] = root[root[p]];
        return p;
    };
    for (const auto &tri : c.tri)
        for (int k = 0; k < 2; ++k) {
            int64_t a = find(tri[k]), b = find(tri[k + 1]);
            root[std::max(a, b)] = std::min(a, b);
        }
    for (int64_t p = 1; p < n; ++p)
        if (find(p) != 0) return kPieces;
    if (c.loops.empty()) return kClosed;
    // one piece: V - E + F = 2 - 2 g - loops, so any handle shows
    if (n - edges + count + (int64_t)c.loops.size() != 2) return kHandles;
    return kFlat;
}

double distance(const View<const double> &points, int64_t a, int64_t b) {
    const double *p = points.row(a), *q = points.row(b);
    return std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                     (p[2] - q[2]) * (p[2] - q[2]));
}

// LSCM with two boundary points pinned: the first farthest from an arbitrary
// boundary point, the second farthest from the first (so far apart).
bool lscm(const View<const double> &points, const Chart &c, std::vector<double> &u,
          std::vector<double> &v) {
    const int64_t n = (int64_t)c.point.size();
    std::vector<int64_t> boundary;
    for (const auto &loop : c.loops) boundary.insert(boundary.end(), loop.begin(), loop.end());
    auto farthest = [&](int64_t from) {
        int64_t best = boundary[0];
        double best_distance = -1.0;
        for (int64_t b : boundary) {
            double d = distance(points, c.point[from], c.point[b]);
            if (d > best_distance) best = b, best_distance = d;
        }
        return best;
    };
    int64_t a = farthest(boundary[0]), b = farthest(a);
    std::vector<Triplet> q;
    q.reserve(24 * c.tri.size() + 4 * boundary.size());
    add_laplacian(c, q, 0, 0.5);  // half the Dirichlet energy of u, then of v ...
    add_laplacian(c, q, n, 0.5);
    // ... minus the signed area, 1/2 sum over boundary edges i -> j of (u_i v_j - u_j v_i)
    for (int64_t i : boundary) {
        int64_t j = c.next[i];
        q.emplace_back(i, n + j, -0.25);
        q.emplace_back(n + j, i, -0.25);
        q.emplace_back(j, n + i, 0.25);
        q.emplace_back(n + i, j, 0.25);
    }
    std::vector<char> pinned(2 * n, 0);
    pinned[a] = pinned[n + a] = pinned[b] = pinned[n + b] = 1;
    Pinned system(2 * n, q, pinned);
    if (!system.ok()) return false;
    std::vector<double> x(2 * n, 0.0);
    x[b] = distance(points, c.point[a], c.point[b]);
    if (!system.solve(x, {})) return false;
    u.assign(x.begin(), x.begin() + n);
    v.assign(x.begin() + n, x.end());
    return true;
}

// The longest boundary loop pinned to a circle (by arc length, in its winding, so the
// map keeps the triangles' orientation), the rest harmonic.
bool harmonic(const View<const double> &points, const Chart &c, std::vector<double> &u,
              std::vector<double> &v) {
    const int64_t n = (int64_t)c.point.size();
    const std::vector<int64_t> *longest = nullptr;
    double longest_length = -1.0;
    for (const auto &loop : c.loops) {
        double length = 0.0;
        for (int64_t p : loop) length += distance(points, c.point[p], c.point[c.next[p]]);
        if (length > longest_length) longest = &loop, longest_length = length;
    }
    std::vector<Triplet> q;
    q.reserve(12 * c.tri.size());
    add_laplacian(c, q, 0, 1.0);
    std::vector<char> pinned(n, 0);
    u.assign(n, 0.0);
    v.assign(n, 0.0);
    const double radius = longest_length / (2.0 * kPi);
    double along = 0.0;
    for (int64_t p : *longest) {
        double angle = along / radius;
        pinned[p] = 1;
        u[p] = radius * std::cos(angle);
        v[p] = radius * std::sin(angle);
        along += distance(points, c.point[p], c.point[c.next[p]]);
    }
    Pinned system(n, q, pinned);
    return system.ok() && system.solve(u, {}) && system.solve(v, {});
}

// ARAP from LSCM's layout: ``iterations`` rounds of the local and global steps,
// point 0 pinned where LSCM put it (the energy does not see a translation).
bool arap(const View<const double> &points, const Chart &c, int iterations, double rigidity,
          std::vector<double> &u, std::vector<double> &v) {
    if (!lscm(points, c, u, v)) return false;
    const int64_t n = (int64_t)c.point.size();
    const int64_t m = (int64_t)c.tri.size();
    // LSCM's scale is the pins' distance: bring it to the surface's area first, which
    // the rotations then keep
    double area = 0.0, uv_area = 0.0;
    for (int64_t t = 0; t < m; ++t) {
        const auto &tri = c.tri[t];
        area += c.area[t];
        uv_area += 0.5 * ((u[tri[1]] - u[tri[0]]) * (v[tri[2]] - v[tri[0]]) -
                          (u[tri[2]] - u[tri[0]]) * (v[tri[1]] - v[tri[0]]));
    }
    if (!(uv_area > 0.0)) return false;
    double s = std::sqrt(area / uv_area);
    for (int64_t i = 0; i < n; ++i) u[i] *= s, v[i] *= s;
    std::vector<Triplet> q;
    q.reserve(12 * m);
    add_laplacian(c, q, 0, 1.0);
    std::vector<char> pinned(n, 0);
    pinned[0] = 1;
    Pinned system(n, q, pinned);
    if (!system.ok()) return false;
    std::vector<double> bu(n), bv(n);
    for (int round = 0; round < iterations; ++round) {
        std::fill(bu.begin(), bu.end(), 0.0);
        std::fill(bv.begin(), bv.end(), 0.0);
        for (int64_t t = 0; t < m; ++t) {
            const auto &tri = c.tri[t];
            const auto &x = c.x[t], &y = c.y[t];
            // the Jacobian J = D E^-1 of the triangle's map, E = [q1 - q0, q2 - q0] in
            // its plane (upper triangular: x1, x2; 0, y2), D the same in (u, v)
            double du1 = u[tri[1]] - u[tri[0]], du2 = u[tri[2]] - u[tri[0]];
            double dv1 = v[tri[1]] - v[tri[0]], dv2 = v[tri[2]] - v[tri[0]];
            double j00 = du1 / x[1], j01 = (du2 - j00 * x[2]) / y[2];
            double j10 = dv1 / x[1], j11 = (dv2 - j10 * x[2]) / y[2];
            // the rotation nearest J (Frobenius): angle atan2(j10 - j01, j00 + j11)
            double rc = j00 + j11, rs = j10 - j01, norm = std::sqrt(rc * rc + rs * rs);
            // the nearest similarity is (norm / 2) times it; the target keeps that scale
            // to the power 1 - rigidity (1: the rotation alone)
            double scale = norm > 0.0 ? std::pow(0.5 * norm, 1.0 - rigidity) / norm : 0.0;
            double cosine = norm > 0.0 ? rc * scale : 1.0, sine = norm > 0.0 ? rs * scale : 0.0;
            for (int k = 0; k < 3; ++k) {
                int i = (k + 1) % 3, j = (k + 2) % 3;
                double w = c.half_cot[t][k];
                double ex = x[i] - x[j], ey = y[i] - y[j];
                double rx = cosine * ex - sine * ey, ry = sine * ex + cosine * ey;
                bu[tri[i]] += w * rx;
                bv[tri[i]] += w * ry;
                bu[tri[j]] -= w * rx;
                bv[tri[j]] -= w * ry;
            }
        }
        if (!system.solve(u, bu) || !system.solve(v, bv)) return false;
    }
    return true;
}

// Serves flatten.flatten_charts: the triangles of chart k (charts[t] == k; -1: none)
// flattened into uv (M, 3, 2) per corner, each chart scaled so that its UV area is
// its surface area; status[k] says what became of chart k and flipped[k] counts its
// triangles of non-positive UV area.
template <class I>
void flatten_charts(const In &points_, const In &triangles_, const In &charts_, int method,
                    int iterations, double rigidity, const Out &uv_, const Out &status_,
                    const Out &flipped_) {
    auto points = in<double>(points_, "points", 2, 3);
    auto triangles = in<I>(triangles_, "triangles", 2, 3);
    auto charts = in<int64_t>(charts_, "charts", 1);
    auto uv = out<double>(uv_, "uv", 3, 6);
    auto status = out<int32_t>(status_, "status", 1);
    auto flipped = out<int64_t>(flipped_, "flipped", 1);
    const int64_t m = triangles.rows, k = status.rows;
    if (charts.rows != m || uv.rows != m || flipped.rows != k)
        throw nb::type_error("flatten_charts: charts and uv need a row per triangle, flipped "
                             "one per chart");
    if (method < 0 || method > 2) throw nb::type_error("flatten_charts: unknown method");
    nb::gil_scoped_release release;
    // the triangles of every chart, in order (a counting sort)
    std::vector<int64_t> start(k + 1, 0), members(m);
    for (int64_t t = 0; t < m; ++t)
        if (charts[t] >= 0 && charts[t] < k) ++start[charts[t] + 1];
    for (int64_t c = 0; c < k; ++c) start[c + 1] += start[c];
    std::vector<int64_t> fill(start.begin(), start.end() - 1);
    for (int64_t t = 0; t < m; ++t)
        if (charts[t] >= 0 && charts[t] < k) members[fill[charts[t]]++] = t;
    // the largest charts first, so the threads end together
    std::vector<int64_t> order(k);
    for (int64_t c = 0; c < k; ++c) order[c] = c;
    std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
        return start[a + 1] - start[a] > start[b + 1] - start[b];
    });
#pragma omp parallel for schedule(dynamic, 1) if (k > 1)  // one chart: no threads to wake
    for (int64_t o = 0; o < k; ++o) {
        const int64_t c = order[o], count = start[c + 1] - start[c];
        const int64_t *mine = members.data() + start[c];
        status[c] = kFlat;
        flipped[c] = 0;
        if (count == 0) continue;
        try {
            Chart chart;
            Status built = build(points, triangles, mine, count, chart);
            if (built != kFlat) {
                status[c] = built;
                continue;
            }
            std::vector<double> u, v;
            const Flattening how = (Flattening)method;
            bool solved = how == Flattening::lscm ? lscm(points, chart, u, v)
                          : how == Flattening::arap
                              ? arap(points, chart, iterations, rigidity, u, v)
                              : harmonic(points, chart, u, v);
            double area = 0.0, uv_area = 0.0;
            if (solved)
                for (int64_t t = 0; t < count; ++t) {
                    const auto &tri = chart.tri[t];
                    double a = 0.5 * ((u[tri[1]] - u[tri[0]]) * (v[tri[2]] - v[tri[0]]) -
                                      (u[tri[2]] - u[tri[0]]) * (v[tri[1]] - v[tri[0]]));
                    area += chart.area[t];
                    uv_area += std::fabs(a);
                    flipped[c] += a <= 0.0;
                }
            if (!solved || !(uv_area > 0.0) || !std::isfinite(uv_area)) {
                status[c] = kFailed;
                flipped[c] = 0;
                continue;
            }
            const double s = std::sqrt(area / uv_area);
            for (int64_t t = 0; t < count; ++t)
                for (int j = 0; j < 3; ++j) {
                    uv(mine[t], 2 * j) = s * u[chart.tri[t][j]];
                    uv(mine[t], 2 * j + 1) = s * v[chart.tri[t][j]];
                }
        } catch (...) {  // out of memory in a solver: this chart fails, the others go on
            status[c] = kFailed;
            flipped[c] = 0;
        }
    }
}

}  // namespace

void bind_flatten(nb::module_ &m) {
    m.def("flatten_charts", [](const In &points, const In &triangles, const In &charts,
                               int method, int iterations, double rigidity, const Out &uv,
                               const Out &status, const Out &flipped) {
        with_index(triangles, "triangles", [&](auto i) {
            flatten_charts<decltype(i)>(points, triangles, charts, method, iterations, rigidity,
                                        uv, status, flipped);
        });
    }, "points"_a, "triangles"_a, "charts"_a, "method"_a, "iterations"_a, "rigidity"_a, "uv"_a,
       "status"_a, "flipped"_a);
}

}  // namespace pvtexmap
