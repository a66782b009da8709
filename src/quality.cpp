// Kernels of pvtexmap.quality: how many other UV triangles each one overlaps on a texel
// grid, and how many texel centres of the unit square the UV triangles cover.
#include "common.hpp"

namespace pvtexmap {
namespace {

// Grid cells of the overlap search at most (per side), and pair candidates at most
// before the grid is made coarser (triangles as large as the layout fill every cell).
constexpr int64_t kMaxGrid = 2048;
constexpr int64_t kMaxEntries = int64_t(1) << 26;
// A texel centre this close to a UV triangle (in texels) counts as covered: float32 texture
// coordinates are rounded by up to 6e-8 of their value, about 1e-4 texel on a 2048-texel
// side, which must not decide whether a centre on an edge is in or out.
constexpr double kCoverageTolerance = 1e-3;

PVTEXMAP_INLINE double orient(double px, double py, double qx, double qy, double rx, double ry) {
    return (qx - px) * (ry - py) - (qy - py) * (rx - px);
}

// A UV triangle in texel units (texel centres at whole numbers) as the overlap test sees
// it: for each edge, its endpoint that sorts first (x, then y) and the way to the other,
// so two triangles sharing an edge evaluate it with the same numbers; and whether the
// triangle owns the centres on the edge (it lies on the edge's left, seen from that first
// endpoint: above a slanted or level edge, left of an upright one).
struct Tri {
    double x[3], y[3], dx[3], dy[3];
    bool owns[3];
    double cx[3], cy[3];  // the corners
    double lo_x, lo_y, hi_x, hi_y;
};

Tri make_tri(const double *c, int64_t width, int64_t height, bool &has_area) {
    Tri tri;
    double px[3], py[3];
    for (int k = 0; k < 3; ++k) {
        px[k] = c[2 * k] * (double)width - 0.5;
        py[k] = c[2 * k + 1] * (double)height - 0.5;
    }
    const double area2 = orient(px[0], py[0], px[1], py[1], px[2], py[2]);
    has_area = area2 != 0.0;
    for (int k = 0; k < 3; ++k) {
        const int l = (k + 1) % 3;
        const bool flip = px[l] < px[k] || (px[l] == px[k] && py[l] < py[k]);
        const int a = flip ? l : k, b = flip ? k : l;
        tri.x[k] = px[a];
        tri.y[k] = py[a];
        tri.dx[k] = px[b] - px[a];
        tri.dy[k] = py[b] - py[a];
        tri.owns[k] = (area2 > 0) != flip;  // the triangle is left of the sorted edge
        tri.cx[k] = px[k];
        tri.cy[k] = py[k];
    }
    tri.lo_x = std::min({px[0], px[1], px[2]});
    tri.hi_x = std::max({px[0], px[1], px[2]});
    tri.lo_y = std::min({py[0], py[1], py[2]});
    tri.hi_y = std::max({py[0], py[1], py[2]});
    return tri;
}

// Whether the texel centre (px, py) is the triangle's: inside it, or on an edge it owns.
// On a partition of the plane into triangles every centre is exactly one triangle's (the
// one a tiny step up, and a tinier one left, lands in), so triangles that only share
// edges or corners share no centre.
PVTEXMAP_INLINE bool holds(const Tri &t, double px, double py) {
    for (int k = 0; k < 3; ++k) {
        const double e = t.dx[k] * (py - t.y[k]) - t.dy[k] * (px - t.x[k]);  // > 0: left
        if (t.owns[k] ? e < 0.0 : e >= 0.0) return false;
    }
    return true;
}

// Whether an edge line of ``a`` has every corner of ``b`` on it or outside: then no centre
// is both triangles' (their interiors lie on either side of the line, and a centre on it
// is the one side's). Cheaper than the centres, and it rules out every pair of neighbours,
// whose shared corners lie on the line exactly.
PVTEXMAP_INLINE bool separates(const Tri &a, const Tri &b) {
    for (int k = 0; k < 3; ++k) {
        bool outside = true;
        for (int r = 0; r < 3 && outside; ++r) {
            const double e = a.dx[k] * (b.cy[r] - a.y[k]) - a.dy[k] * (b.cx[r] - a.x[k]);
            outside = a.owns[k] ? e <= 0.0 : e >= 0.0;
        }
        if (outside) return true;
    }
    return false;
}

// The x range [lo, hi] where the line at height y crosses the (closed) triangle; lo > hi
// when it misses it.
PVTEXMAP_INLINE void row_span(const Tri &t, double y, double &lo, double &hi) {
    lo = INFINITY;
    hi = -INFINITY;
    for (int k = 0; k < 3; ++k) {
        const int l = (k + 1) % 3;
        const double xa = t.cx[k], ya = t.cy[k], xb = t.cx[l], yb = t.cy[l];
        if ((y < ya && y < yb) || (y > ya && y > yb)) continue;
        const double x0 = ya == yb ? std::min(xa, xb) : xa + (xb - xa) * ((y - ya) / (yb - ya));
        const double x1 = ya == yb ? std::max(xa, xb) : x0;
        lo = std::min(lo, x0);
        hi = std::max(hi, x1);
    }
}

// Whether a texel centre inside both bounding boxes is both triangles'. Row by row: the
// centres of a row that lie in both triangles' spans, widened by a rounding margin, are
// the candidates; ``holds`` decides the two at each end and one between them. Every
// centre strictly between the ends lies inside both spans by nearly a texel, so it is
// inside both triangles, or on an edge along the row shared by all of them: one of them
// tells for all. Work per pair: one step per row, not per texel of the boxes' overlap
// (two long crossing slivers hold no centre, and a box of millions of texels).
PVTEXMAP_INLINE bool share_a_centre(const Tri &a, const Tri &b) {
    const double x0 = std::ceil(std::max(a.lo_x, b.lo_x)), x1 = std::floor(std::min(a.hi_x, b.hi_x));
    const double y0 = std::ceil(std::max(a.lo_y, b.lo_y)), y1 = std::min(a.hi_y, b.hi_y);
    for (double y = y0; y <= y1; y += 1.0) {
        double la, ha, lb, hb;
        row_span(a, y, la, ha);
        row_span(b, y, lb, hb);
        const double lo = std::max(la, lb), hi = std::min(ha, hb);
        if (!(lo <= hi + 1e-6 * (1.0 + std::fabs(hi)))) continue;
        const double margin = 1e-6 * (1.0 + std::max(std::fabs(lo), std::fabs(hi)));
        const double first = std::max(x0, std::ceil(lo - margin));
        const double last = std::min(x1, std::floor(hi + margin));
        if (first > last) continue;
        const double middle = std::floor(0.5 * (first + last));
        for (double x : {first, first + 1.0, middle, last - 1.0, last})
            if (x >= first && x <= last && holds(a, x, y) && holds(b, x, y)) return true;
    }
    return false;
}

// Serves quality.uv_overlaps: counts[t] = how many other UV triangles of the (M, 3, 2)
// float64 ``corners`` (finite) share a texel centre ((i + 0.5) / width, (j + 0.5) / height)
// with triangle t, for any whole i and j (the texture is not repeated), each centre being
// a triangle's as ``holds`` says; returns the number of such pairs. Triangles of zero UV
// area hold no centre. Candidates come from a uniform grid over the layout; each pair is
// tested once, in the cell that holds the lower-left corner of the two bounding boxes'
// intersection, on the texel centres in that intersection.
int64_t overlap_counts(const In &corners_, int64_t width, int64_t height, const Out &counts_) {
    auto corners = in<double>(corners_, "corners", 3, 6);
    auto counts = out<int32_t>(counts_, "counts", 1);
    if (counts.rows != corners.rows)
        throw nb::type_error("counts must have one entry per triangle");
    if (width <= 0 || height <= 0) throw nb::type_error("width and height must be positive");
    const int64_t m = corners.rows;
    nb::gil_scoped_release release;
    std::fill(counts.data, counts.data + m, 0);
    std::vector<Tri> tris;
    std::vector<int64_t> ids;
    double lo_x = INFINITY, lo_y = INFINITY, hi_x = -INFINITY, hi_y = -INFINITY;
    for (int64_t t = 0; t < m; ++t) {
        bool has_area;
        Tri tri = make_tri(corners.row(t), width, height, has_area);
        // no area, or no texel centre in its bounding box: it holds no centre
        if (!has_area || std::ceil(tri.lo_x) > tri.hi_x || std::ceil(tri.lo_y) > tri.hi_y)
            continue;
        lo_x = std::min(lo_x, tri.lo_x);
        lo_y = std::min(lo_y, tri.lo_y);
        hi_x = std::max(hi_x, tri.hi_x);
        hi_y = std::max(hi_y, tri.hi_y);
        tris.push_back(tri);
        ids.push_back(t);
    }
    const int64_t n = (int64_t)tris.size();
    if (n < 2) return 0;
    const double extent = std::max({hi_x - lo_x, hi_y - lo_y, 1.0});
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
    std::vector<int32_t> hits(n, 0);
    int64_t pairs = 0;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : pairs)
    for (int64_t c = 0; c < g * g; ++c) {
        const int64_t cx = c % g, cy = c / g;
        for (int64_t p = start[c]; p < start[c + 1]; ++p) {
            const Tri &a = tris[entries[p]];
            for (int64_t q = p + 1; q < start[c + 1]; ++q) {
                const Tri &b = tris[entries[q]];
                const double ix = std::max(a.lo_x, b.lo_x), iy = std::max(a.lo_y, b.lo_y);
                if (ix > std::min(a.hi_x, b.hi_x) || iy > std::min(a.hi_y, b.hi_y)) continue;
                if (cell_of(ix, lo_x) != cx || cell_of(iy, lo_y) != cy) continue;  // tested there
                if (separates(a, b) || separates(b, a) || !share_a_centre(a, b)) continue;
#pragma omp atomic
                ++hits[entries[p]];
#pragma omp atomic
                ++hits[entries[q]];
                ++pairs;
            }
        }
    }
    for (int64_t i = 0; i < n; ++i) counts[ids[i]] = hits[i];
    return pairs;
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
    m.def("overlap_counts", &overlap_counts, "corners"_a, "width"_a, "height"_a, "counts"_a);
    m.def("covered_texels", &covered_texels, "corners"_a, "width"_a, "height"_a);
}

}  // namespace pvtexmap
