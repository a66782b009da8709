// Kernels of pvtexmap.normalmap: tangent-space normals moved to object space, and a
// height map integrated from a normal map's slopes.
//
// integrate_slopes serves normalmap.height_from_normal_map. The texels kept are the
// nodes of a graph whose edges join 4-neighbours (across the image's borders too when
// it repeats); an edge asks that the heights of its two texels differ by the mean of
// their two slopes along it (the trapezoid rule: exact for heights of degree 2, whose
// central differences are the exact derivatives). Per connected component (a chart),
// the least-squares heights solve the edges' normal equations, the graph Laplacian
// L h = b, whose kernel is the constants: the chart's first texel (in raster order) is
// pinned at 0, Eigen's simplicial LDL^T (AMD ordering) solves for the rest, and the
// chart's mean is subtracted. Charts are solved in parallel, each from its own texels
// alone, so any thread count gives the same heights.
#include "common.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

namespace pvtexmap {
namespace {

// Serves normalmap.perturb_normals: out[i] = normalize(T x + B y + N z) for the (N, 3)
// frames, float64 math. (x, y, z) is ts_normals[i] with x and y scaled by ``strength``
// and renormalized; T, B and N are normalized first (zero vectors drop out). Where the
// sum is the zero vector the unit geometric normal is kept. The frame arrays share
// dtype F, the tangent-space normals are float64, out is float32 or float64.
template <class F, class O>
void perturb_normals(const In &normals_, const In &tangents_, const In &bitangents_,
                     const In &ts_, double strength, const Out &out_) {
    auto normals = in<F>(normals_, "normals", 2, 3);
    auto tangents = in<F>(tangents_, "tangents", 2, 3);
    auto bitangents = in<F>(bitangents_, "bitangents", 2, 3);
    auto ts = in<double>(ts_, "ts_normals", 2, 3);
    auto result = out<O>(out_, "out", 2, 3);
    const int64_t n = normals.rows;
    if (tangents.rows != n || bitangents.rows != n || ts.rows != n || result.rows != n)
        throw nb::type_error("perturb_normals: every array needs one row per normal");
    nb::gil_scoped_release release;
#pragma omp parallel for
    for (int64_t p = 0; p < n; ++p) {
        Vec3 s = unit(ts(p, 0) * strength, ts(p, 1) * strength, ts(p, 2));
        Vec3 t = unit(tangents(p, 0), tangents(p, 1), tangents(p, 2));
        Vec3 b = unit(bitangents(p, 0), bitangents(p, 1), bitangents(p, 2));
        Vec3 g = unit(normals(p, 0), normals(p, 1), normals(p, 2));
        Vec3 r = unit(t.x * s.x + b.x * s.y + g.x * s.z, t.y * s.x + b.y * s.y + g.y * s.z,
                      t.z * s.x + b.z * s.y + g.z * s.z);
        if (r.x == 0.0 && r.y == 0.0 && r.z == 0.0) r = g;
        result(p, 0) = (O)r.x;
        result(p, 1) = (O)r.y;
        result(p, 2) = (O)r.z;
    }
}

using Sparse = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

// The texel after p along columns (dc = 1) or rows (dr = 1), or -1 past a border
// that does not repeat. A side of 2 texels repeats onto the edge it already has.
inline int64_t next_texel(int64_t p, int64_t rows, int64_t cols, bool repeat, bool along_row) {
    int64_t r = p / cols, c = p % cols;
    if (along_row) {
        if (c + 1 < cols) return p + 1;
        return repeat && cols > 2 ? r * cols : -1;
    }
    if (r + 1 < rows) return p + cols;
    return repeat && rows > 2 ? c : -1;
}

inline int64_t previous_texel(int64_t p, int64_t rows, int64_t cols, bool repeat,
                              bool along_row) {
    int64_t r = p / cols, c = p % cols;
    if (along_row) {
        if (c > 0) return p - 1;
        return repeat && cols > 2 ? r * cols + cols - 1 : -1;
    }
    if (r > 0) return p - cols;
    return repeat && rows > 2 ? (rows - 1) * cols + c : -1;
}

// Heights of one chart (its texels in ``members``, raster order) into ``height``;
// false if the solve failed.
bool solve_chart(const std::vector<int64_t> &members, const View<const double> &d_col,
                 const View<const double> &d_row, const View<const int32_t> &chart,
                 int32_t label, bool repeat, std::vector<int64_t> &local,
                 const View<double> &height) {
    const int64_t rows = height.rows, cols = height.cols, n = (int64_t)members.size();
    for (int64_t i = 0; i < n; ++i) local[members[i]] = i;
    if (n == 1) {
        height[members[0]] = 0.0;
        return true;
    }
    // unknowns 1..n-1 (texel 0 pinned at 0) as rows 0..n-2
    std::vector<Triplet> entries;
    entries.reserve(8 * n);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n - 1);
    for (int64_t i = 0; i < n; ++i) {
        const int64_t p = members[i];
        for (int along = 0; along < 2; ++along) {
            const int64_t q = next_texel(p, rows, cols, repeat, along == 0);
            if (q < 0 || chart[q] != label) continue;
            const double target = along == 0 ? 0.5 * (d_col[p] + d_col[q])
                                             : 0.5 * (d_row[p] + d_row[q]);
            // (h_j - h_i - target)^2: d/dh_i = -(...), d/dh_j = +(...)
            const int64_t a = i - 1, b = local[q] - 1;
            if (a >= 0) {
                entries.emplace_back(a, a, 1.0);
                rhs[a] -= target;
            }
            if (b >= 0) {
                entries.emplace_back(b, b, 1.0);
                rhs[b] += target;
            }
            if (a >= 0 && b >= 0) {
                entries.emplace_back(a, b, -1.0);
                entries.emplace_back(b, a, -1.0);
            }
        }
    }
    Sparse matrix(n - 1, n - 1);
    matrix.setFromTriplets(entries.begin(), entries.end());  // duplicates are summed
    std::vector<Triplet>().swap(entries);
    Eigen::SimplicialLDLT<Sparse> solver(matrix);
    if (solver.info() != Eigen::Success) return false;
    Eigen::VectorXd solution = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !solution.allFinite()) return false;
    double sum = 0.0;
    for (int64_t i = 1; i < n; ++i) sum += solution[i - 1];
    const double mean = sum / (double)n;
    height[members[0]] = -mean;
    for (int64_t i = 1; i < n; ++i) height[members[i]] = solution[i - 1] - mean;
    return true;
}

// keep (H, W) uint8: the texels to integrate (nonzero); d_col, d_row (H, W) float64:
// dh per column and per row (rows run down); height (H, W) float64 out: zero-mean
// heights per chart, 0 outside; chart (H, W) int32 out: the chart of each texel, -1
// outside. Returns (charts, charts whose solve failed).
std::pair<int64_t, int64_t> integrate_slopes(const In &keep_, const In &d_col_, const In &d_row_,
                                             bool repeat, const Out &height_, const Out &chart_) {
    auto keep = in<uint8_t>(keep_, "keep", 2);
    auto d_col = in<double>(d_col_, "d_col", 2);
    auto d_row = in<double>(d_row_, "d_row", 2);
    auto height = out<double>(height_, "height", 2);
    auto chart = out<int32_t>(chart_, "chart", 2);
    const int64_t rows = keep.rows, cols = keep.cols, count = rows * cols;
    for (const auto *v : {&d_col, &d_row})
        if (v->rows != rows || v->cols != cols)
            throw nb::type_error("integrate_slopes: d_col and d_row must be keep's shape");
    if (height.rows != rows || height.cols != cols || chart.rows != rows || chart.cols != cols)
        throw nb::type_error("integrate_slopes: height and chart must be keep's shape");
    nb::gil_scoped_release release;
    // charts: connected components over the same edges the solve uses, found from
    // their first texel in raster order
    std::vector<std::vector<int64_t>> charts;
    std::fill(chart.data, chart.data + count, -1);
    std::fill(height.data, height.data + count, 0.0);
    std::vector<int64_t> stack;
    for (int64_t seed = 0; seed < count; ++seed) {
        if (!keep[seed] || chart[seed] >= 0) continue;
        const int32_t label = (int32_t)charts.size();
        charts.emplace_back();
        std::vector<int64_t> &members = charts.back();
        chart[seed] = label;
        stack.assign(1, seed);
        while (!stack.empty()) {
            const int64_t p = stack.back();
            stack.pop_back();
            members.push_back(p);
            for (int along = 0; along < 2; ++along)
                for (int64_t q : {next_texel(p, rows, cols, repeat, along == 0),
                                  previous_texel(p, rows, cols, repeat, along == 0)})
                    if (q >= 0 && keep[q] && chart[q] < 0) {
                        chart[q] = label;
                        stack.push_back(q);
                    }
        }
        std::sort(members.begin(), members.end());
    }
    std::vector<int64_t> local(count, -1);  // each chart writes only its own texels
    const View<const int32_t> labels{chart.data, rows, cols};
    const int64_t total = (int64_t)charts.size();
    int64_t failed = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : failed)
    for (int64_t k = 0; k < total; ++k)
        if (!solve_chart(charts[k], d_col, d_row, labels, (int32_t)k, repeat, local, height))
            ++failed;
    return {total, failed};
}

}  // namespace

void bind_normalmap(nb::module_ &m) {
    m.def("perturb_normals", [](const In &normals, const In &tangents, const In &bitangents,
                                const In &ts, double strength, const Out &out) {
        with_float(normals, "normals", [&](auto f) {
            with_float(out, "out", [&](auto o) {
                perturb_normals<decltype(f), decltype(o)>(normals, tangents, bitangents, ts,
                                                          strength, out);
            });
        });
    }, "normals"_a, "tangents"_a, "bitangents"_a, "ts_normals"_a, "strength"_a, "out"_a);
    m.def("integrate_slopes", &integrate_slopes, "keep"_a, "d_col"_a, "d_row"_a, "repeat"_a,
          "height"_a, "chart"_a);
}

}  // namespace pvtexmap
