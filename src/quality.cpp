// Kernels of pvtexmap.quality: which UV triangles overlap another, and how many
// texel centres of the unit square the UV triangles cover.
#include "common.hpp"

namespace pvtexmap {
namespace {

// Triangles that overlap by less than this share of the layout's extent (its larger
// side) do not count as overlapping: texture coordinates are float32, whose rounding
// (6e-8 of the value) lets the edges of neighbouring triangles cross by a hair.
constexpr double kOverlapTolerance = 1e-6;
// Grid cells of the overlap search at most (per side), and pair candidates at most
// before the grid is made coarser (triangles as large as the layout fill every cell).
constexpr int64_t kMaxGrid = 2048;
constexpr int64_t kMaxEntries = int64_t(1) << 26;
// A texel centre this close to a UV triangle (in texels) counts as covered: float32 texture
// coordinates are rounded by up to 6e-8 of their value, about 1e-4 texel on a 2048-texel
// side, which must not decide whether a centre on an edge is in or out.
constexpr double kCoverageTolerance = 1e-3;

struct Tri {
    double x[3], y[3];
    double lo_x, lo_y, hi_x, hi_y;
};

PVTEXMAP_INLINE double orient(double px, double py, double qx, double qy, double rx, double ry) {
    return (qx - px) * (ry - py) - (qy - py) * (rx - px);
}

// Whether an edge of ``a`` (counter-clockwise) has every corner of ``b`` on its outer
// side, within ``tol`` (a distance).
PVTEXMAP_INLINE bool separates(const Tri &a, const Tri &b, double tol) {
    for (int k = 0; k < 3; ++k) {
        const int l = (k + 1) % 3;
        const double ex = a.x[l] - a.x[k], ey = a.y[l] - a.y[k];
        const double limit = tol * std::sqrt(ex * ex + ey * ey);
        bool outside = true;
        for (int r = 0; r < 3 && outside; ++r)
            outside = orient(a.x[k], a.y[k], a.x[l], a.y[l], b.x[r], b.y[r]) <= limit;
        if (outside) return true;
    }
    return false;
}

// Serves quality.overlapping_triangles: flags[t] = true where the interior of UV triangle
// t (of the (M, 3, 2) float64 ``corners``, finite) overlaps another's; returns their
// number. Triangles of zero UV area have no interior and never overlap. Candidates come
// from a uniform grid over the layout; each pair is tested once, in the cell that holds
// the lower-left corner of the two bounding boxes' intersection, with the separating
// axis test on the six edges.
int64_t overlapping(const In &corners_, const Out &flags_) {
    auto corners = in<double>(corners_, "corners", 3, 6);
    auto flags = out<bool>(flags_, "flags", 1);
    if (flags.rows != corners.rows) throw nb::type_error("flags must have one entry per triangle");
    const int64_t m = corners.rows;
    nb::gil_scoped_release release;
    std::fill(flags.data, flags.data + m, false);
    std::vector<Tri> tris;
    std::vector<int64_t> ids;
    double lo_x = INFINITY, lo_y = INFINITY, hi_x = -INFINITY, hi_y = -INFINITY;
    for (int64_t t = 0; t < m; ++t) {
        const double *c = corners.row(t);
        const double area2 = orient(c[0], c[1], c[2], c[3], c[4], c[5]);
        if (!(area2 != 0.0)) continue;
        Tri tri;
        const int order[3] = {0, area2 > 0 ? 1 : 2, area2 > 0 ? 2 : 1};  // counter-clockwise
        for (int k = 0; k < 3; ++k) {
            tri.x[k] = c[2 * order[k]];
            tri.y[k] = c[2 * order[k] + 1];
        }
        tri.lo_x = std::min({tri.x[0], tri.x[1], tri.x[2]});
        tri.hi_x = std::max({tri.x[0], tri.x[1], tri.x[2]});
        tri.lo_y = std::min({tri.y[0], tri.y[1], tri.y[2]});
        tri.hi_y = std::max({tri.y[0], tri.y[1], tri.y[2]});
        lo_x = std::min(lo_x, tri.lo_x);
        lo_y = std::min(lo_y, tri.lo_y);
        hi_x = std::max(hi_x, tri.hi_x);
        hi_y = std::max(hi_y, tri.hi_y);
        tris.push_back(tri);
        ids.push_back(t);
    }
    const int64_t n = (int64_t)tris.size();
    if (n < 2) return 0;
    const double extent = std::max(hi_x - lo_x, hi_y - lo_y);
    const double tol = kOverlapTolerance * extent;
    int64_t g = std::min(kMaxGrid, std::max<int64_t>(1, (int64_t)std::ceil(std::sqrt((double)n))));
    double cell = extent / (double)g;
    auto cell_of = [&](double v, double lo) {
        return std::min(g - 1, std::max<int64_t>(0, (int64_t)((v - lo) / cell)));
    };
    std::vector<int64_t> start;
    for (;;) {  // coarser until the candidate lists fit
        start.assign(g * g + 1, 0);
        int64_t total = 0;
        for (const Tri &tri : tris) {
            const int64_t x0 = cell_of(tri.lo_x, lo_x), x1 = cell_of(tri.hi_x, lo_x);
            const int64_t y0 = cell_of(tri.lo_y, lo_y), y1 = cell_of(tri.hi_y, lo_y);
            for (int64_t y = y0; y <= y1; ++y)
                for (int64_t x = x0; x <= x1; ++x) ++start[y * g + x + 1];
            total += (x1 - x0 + 1) * (y1 - y0 + 1);
        }
        if (total <= kMaxEntries || g == 1) break;
        g = std::max<int64_t>(1, g / 2);
        cell = extent / (double)g;
    }
    for (int64_t c = 0; c < g * g; ++c) start[c + 1] += start[c];
    std::vector<int64_t> entries(start[g * g]);
    std::vector<int64_t> fill(start.begin(), start.end() - 1);
    for (int64_t i = 0; i < n; ++i) {  // each cell lists its triangles in ascending order
        const Tri &tri = tris[i];
        const int64_t x0 = cell_of(tri.lo_x, lo_x), x1 = cell_of(tri.hi_x, lo_x);
        const int64_t y0 = cell_of(tri.lo_y, lo_y), y1 = cell_of(tri.hi_y, lo_y);
        for (int64_t y = y0; y <= y1; ++y)
            for (int64_t x = x0; x <= x1; ++x) entries[fill[y * g + x]++] = i;
    }
    std::vector<uint8_t> hit(n, 0);
#pragma omp parallel for schedule(dynamic, 64)
    for (int64_t c = 0; c < g * g; ++c) {
        const int64_t cx = c % g, cy = c / g;
        for (int64_t p = start[c]; p < start[c + 1]; ++p) {
            const Tri &a = tris[entries[p]];
            for (int64_t q = p + 1; q < start[c + 1]; ++q) {
                const Tri &b = tris[entries[q]];
                const double ix = std::max(a.lo_x, b.lo_x), iy = std::max(a.lo_y, b.lo_y);
                if (ix >= std::min(a.hi_x, b.hi_x) || iy >= std::min(a.hi_y, b.hi_y)) continue;
                if (cell_of(ix, lo_x) != cx || cell_of(iy, lo_y) != cy) continue;  // tested there
                if (separates(a, b, tol) || separates(b, a, tol)) continue;
#pragma omp atomic write
                hit[entries[p]] = 1;
#pragma omp atomic write
                hit[entries[q]] = 1;
            }
        }
    }
    int64_t count = 0;
    for (int64_t i = 0; i < n; ++i) {
        flags[ids[i]] = hit[i] != 0;
        count += hit[i];
    }
    return count;
}

// Serves quality.uv_quality: how many of the width x height texel centres
// ((i + 0.5) / width, (j + 0.5) / height) lie in at least one UV triangle (closed, within
// kCoverageTolerance) of the (M, 3, 2) float64 ``corners`` (finite).
int64_t covered_texels(const In &corners_, int64_t width, int64_t height) {
    auto corners = in<double>(corners_, "corners", 3, 6);
    if (width <= 0 || height <= 0) throw nb::type_error("width and height must be positive");
    nb::gil_scoped_release release;
    std::vector<uint8_t> mask(width * height, 0);
    for (int64_t t = 0; t < corners.rows; ++t) {
        const double *c = corners.row(t);
        double x[3], y[3];
        for (int k = 0; k < 3; ++k) {  // in texel units, centres at integers
            x[k] = c[2 * k] * (double)width - 0.5;
            y[k] = c[2 * k + 1] * (double)height - 0.5;
        }
        const double area2 = orient(x[0], y[0], x[1], y[1], x[2], y[2]);
        if (!(area2 != 0.0)) continue;
        const double sign = area2 > 0 ? 1.0 : -1.0;
        double limit[3];  // -tolerance times each edge's length: orient is length * distance
        for (int k = 0; k < 3; ++k)
            limit[k] = -kCoverageTolerance * std::hypot(x[(k + 1) % 3] - x[k], y[(k + 1) % 3] - y[k]);
        const double tol = kCoverageTolerance;
        const double lx = std::min({x[0], x[1], x[2]}) - tol, hx = std::max({x[0], x[1], x[2]}) + tol;
        const double ly = std::min({y[0], y[1], y[2]}) - tol, hy = std::max({y[0], y[1], y[2]}) + tol;
        if (hx < 0 || hy < 0 || lx > (double)(width - 1) || ly > (double)(height - 1)) continue;
        const int64_t i0 = std::max<int64_t>(0, (int64_t)std::ceil(lx));
        const int64_t i1 = std::min<int64_t>(width - 1, (int64_t)std::floor(hx));
        const int64_t j0 = std::max<int64_t>(0, (int64_t)std::ceil(ly));
        const int64_t j1 = std::min<int64_t>(height - 1, (int64_t)std::floor(hy));
        for (int64_t j = j0; j <= j1; ++j)
            for (int64_t i = i0; i <= i1; ++i) {
                const double px = (double)i, py = (double)j;
                if (sign * orient(x[0], y[0], x[1], y[1], px, py) >= limit[0] &&
                    sign * orient(x[1], y[1], x[2], y[2], px, py) >= limit[1] &&
                    sign * orient(x[2], y[2], x[0], y[0], px, py) >= limit[2])
                    mask[j * width + i] = 1;
            }
    }
    int64_t count = 0;
    for (uint8_t v : mask) count += v;
    return count;
}

}  // namespace

void bind_quality(nb::module_ &m) {
    m.def("overlapping", &overlapping, "corners"_a, "flags"_a);
    m.def("covered_texels", &covered_texels, "corners"_a, "width"_a, "height"_a);
}

}  // namespace pvtexmap
