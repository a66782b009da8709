// Kernels of pvtexmap.atlas: unmirroring the charts of a packed xatlas atlas, and packing
// charts anew (pack_charts, at the end).
//
// xatlas's packer "rotates" a chart by swapping u and v, which mirrors it. A mirrored
// chart is flipped back within its own bounding box (about its vertical, else its
// horizontal middle), which keeps the packing where the flipped chart stays clear of
// its neighbours. A chart that would hit a neighbour either way is moved, turned by a
// multiple of 90 degrees, into free space of the atlas, found on a texel grid; only when
// none is left does the atlas grow. All of it works in texel units, where texels are
// square.
#include "common.hpp"

#include <functional>
#include <queue>
#include <tuple>

namespace pvtexmap {
namespace {

// the index of the lowest set bit of a word that has one, and of its highest
PVTEXMAP_INLINE int lowest_bit(uint64_t word) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(word);
#else
    int k = 0;
    while (!((word >> k) & 1)) ++k;
    return k;
#endif
}
PVTEXMAP_INLINE int floor_log2(uint64_t word) {
#if defined(__GNUC__) || defined(__clang__)
    return 63 - __builtin_clzll(word);
#else
    int k = 0;
    while (word >> (k + 1)) ++k;
    return k;
#endif
}

// The texels a chart covers, on the atlas grid: bits[r * w + c] for texel (x0 + c, y0 + r).
struct Image {
    int64_t x0 = 0, y0 = 0, w = 0, h = 0;
    std::vector<uint8_t> bits;
    struct Span {
        int64_t row, a, b;  // texels a..b-1 of the row, relative to x0
        int level;          // the largest power of two in its length, 2^level
    };
    std::vector<Span> spans;
    size_t widest = 0;                // the index of the longest span
    std::vector<int64_t> row_widest;  // per row, its longest span
    int64_t narrowest = 0;            // the shortest of those

    void make_spans() {
        spans.clear();
        widest = 0;
        row_widest.assign(h, 0);
        for (int64_t r = 0; r < h; ++r) {
            int64_t c = 0;
            while (c < w) {
                while (c < w && !bits[r * w + c]) ++c;
                const int64_t a = c;
                while (c < w && bits[r * w + c]) ++c;
                if (c == a) continue;
                if (spans.empty() || c - a > spans[widest].b - spans[widest].a)
                    widest = spans.size();
                spans.push_back({r, a, c, floor_log2((uint64_t)(c - a))});
                row_widest[r] = std::max(row_widest[r], c - a);
            }
        }
        narrowest = h ? *std::min_element(row_widest.begin(), row_widest.end()) : 0;
    }
};

PVTEXMAP_INLINE double orient(double px, double py, double qx, double qy, double rx, double ry) {
    return (qx - px) * (ry - py) - (qy - py) * (rx - px);
}

// The texels an image marks, dilated by a (2 pad + 1)^2 square: its box grows by ``pad``
// on every side, rows first, then columns.
Image dilated(const Image &img, int64_t pad) {
    if (pad == 0) return img;
    Image out;
    out.x0 = img.x0 - pad;
    out.y0 = img.y0 - pad;
    out.w = img.w + 2 * pad;
    out.h = img.h + 2 * pad;
    out.bits.assign(out.w * out.h, 0);
    std::vector<uint8_t> wide(out.w * img.h, 0);  // the rows widened
    for (const Image::Span &s : img.spans)
        std::fill(&wide[s.row * out.w + s.a], &wide[s.row * out.w + s.b + 2 * pad], 1);
    for (int64_t r = 0; r < img.h; ++r)
        for (int64_t d = r; d <= r + 2 * pad; ++d)
            for (int64_t c = 0; c < out.w; ++c) out.bits[d * out.w + c] |= wide[r * out.w + c];
    out.make_spans();
    return out;
}

// The texels whose square [i, i+1] x [j, j+1] meets one of the triangles (xy holds
// ``n`` triangles as 6 numbers each), dilated by ``pad`` texels.
Image raster(const std::vector<double> &xy, int64_t pad) {
    const int64_t n = (int64_t)xy.size() / 6;
    double lx = INFINITY, ly = INFINITY, hx = -INFINITY, hy = -INFINITY;
    for (int64_t k = 0; k < 3 * n; ++k) {
        lx = std::min(lx, xy[2 * k]);
        hx = std::max(hx, xy[2 * k]);
        ly = std::min(ly, xy[2 * k + 1]);
        hy = std::max(hy, xy[2 * k + 1]);
    }
    Image img;
    img.x0 = (int64_t)std::floor(lx);
    img.y0 = (int64_t)std::floor(ly);
    img.w = std::max<int64_t>(1, (int64_t)std::ceil(hx) - (int64_t)std::floor(lx));
    img.h = std::max<int64_t>(1, (int64_t)std::ceil(hy) - (int64_t)std::floor(ly));
    img.bits.assign(img.w * img.h, 0);
    for (int64_t t = 0; t < n; ++t) {
        const double *c = &xy[6 * t];
        double x[3] = {c[0], c[2], c[4]}, y[3] = {c[1], c[3], c[5]};
        const double area2 = orient(x[0], y[0], x[1], y[1], x[2], y[2]);
        if (area2 < 0) {
            std::swap(x[1], x[2]);
            std::swap(y[1], y[2]);
        }
        const double tlx = std::min({x[0], x[1], x[2]}), thx = std::max({x[0], x[1], x[2]});
        const double tly = std::min({y[0], y[1], y[2]}), thy = std::max({y[0], y[1], y[2]});
        const int64_t i0 = (int64_t)std::floor(tlx);
        const int64_t i1 = std::max(i0, (int64_t)std::ceil(thx) - 1);
        const int64_t j0 = (int64_t)std::floor(tly);
        const int64_t j1 = std::max(j0, (int64_t)std::ceil(thy) - 1);
        // the square is outside edge k when its corner furthest inside the edge is: the
        // corner (i + qx, j + qy) picked by the signs of the edge's inward normal
        int qx[3], qy[3];
        for (int k = 0; k < 3; ++k) {
            const int l = (k + 1) % 3;
            qx[k] = y[k] > y[l];   // inward normal (y_k - y_l, x_l - x_k) points to +x
            qy[k] = x[l] > x[k];
        }
        for (int64_t j = j0; j <= j1; ++j)
            for (int64_t i = i0; i <= i1; ++i) {
                bool meets = true;  // a segment (no area) marks its bounding box
                for (int k = 0; k < 3 && meets && area2 != 0.0; ++k) {
                    const int l = (k + 1) % 3;
                    meets = orient(x[k], y[k], x[l], y[l], (double)(i + qx[k]),
                                   (double)(j + qy[k])) >= 0;
                }
                if (meets) img.bits[(j - img.y0) * img.w + (i - img.x0)] = 1;
            }
    }
    img.make_spans();
    return dilated(img, pad);
}

// The atlas's texels as rows of 64-bit words, each bit a texel that may take a chart
// (free and at least ``gap`` texels from every chart placed, whose halos are marked),
// with for each power of two p = 2^k the texels where p free ones start (the run
// "levels"), so that where a span of any length fits is a few word operations; and,
// with ``owners``, the chart of every texel and how many halos cover it, so charts can
// be taken off again.
struct Grid {
    int64_t w, h;
    int64_t max_h;  // rows it may grow to; those beyond h are free
    int64_t words;  // per row and level
    int levels;     // 2^(levels - 1) <= w
    std::vector<uint64_t> runs;  // h rows of levels x (words + 2)
    std::vector<int64_t> longest_free;  // per row: the longest run of free texels
    bool owners;
    std::vector<int32_t> owner;  // with owners: the chart of each texel, -1 for none
    std::vector<int32_t> cover;  // with owners: how many halos cover each texel

    Grid(int64_t w_, int64_t h_, bool owners_, int64_t max_h_ = 0)
        : w(w_), h(0), max_h(std::max(h_, max_h_)), words((w_ + 63) / 64), levels(1),
          owners(owners_) {
        while (((int64_t)1 << levels) <= w) ++levels;
        add_rows(h_);
    }
    // a level's words, and two of 0 after them (see starts)
    uint64_t *row(int64_t y, int k) { return &runs[(y * levels + k) * (words + 2)]; }
    const uint64_t *row(int64_t y, int k) const { return &runs[(y * levels + k) * (words + 2)]; }
    // free rows up to ``rows`` (no more than max_h)
    void add_rows(int64_t rows) {
        rows = std::min(rows, max_h);
        if (rows <= h) return;
        const int64_t old = h;
        h = rows;
        runs.resize(h * levels * (words + 2));
        longest_free.resize(h, w);
        if (owners) {
            owner.resize(w * h, -1);
            cover.resize(w * h, 0);
        }
        for (int64_t y = old; y < h; ++y) {
            uint64_t *free = row(y, 0);
            for (int64_t i = 0; i < words; ++i)
                free[i] = i < w / 64 ? ~(uint64_t)0 : (((uint64_t)1 << (w % 64)) - 1);
            update_levels(y, 0, w);
        }
    }
    // the 64 bits of level k of row y from bit z on (0 beyond the row)
    PVTEXMAP_INLINE uint64_t bits(const uint64_t *level, int64_t z) const {
        const int64_t i = z >> 6, s = z & 63;
        if (i >= words) return 0;
        const uint64_t low = level[i] >> s;
        return s == 0 || i + 1 >= words ? low : low | (level[i + 1] << (64 - s));
    }
    // the 64 bits from z on of row y's texels where the span's length of free ones
    // start: those of its level where that level's run starts again as far on as makes
    // up the length. A span that lies inside the grid reads no further than the two
    // words of 0 after the row's.
    PVTEXMAP_INLINE uint64_t starts(int64_t y, const Image::Span &span, int64_t z) const {
        const int64_t length = span.b - span.a;
        if (y >= h) {  // a free row, grown later: the starts that keep the span inside
            const int64_t count = w - length + 1 - z;
            return count <= 0 ? 0 : count >= 64 ? ~(uint64_t)0 : ((uint64_t)1 << count) - 1;
        }
        const uint64_t *level = row(y, span.level);
        auto at = [level](int64_t bit) {  // (x << 1) << (63 - s): no shift by 64 when s = 0
            const int64_t i = bit >> 6, s = bit & 63;
            return (level[i] >> s) | ((level[i + 1] << 1) << (63 - s));
        };
        return at(z) & at(z + length - ((int64_t)1 << span.level));
    }
    int64_t longest(int64_t y) const { return y < h ? longest_free[y] : w; }
    // levels 1.. of row y, and its longest run, after level 0 changed in columns c0..c1-1
    void update_levels(int64_t y, int64_t c0, int64_t c1) {
        for (int k = 1; k < levels; ++k) {
            const int64_t p = (int64_t)1 << (k - 1);
            const uint64_t *below = row(y, k - 1);
            uint64_t *level = row(y, k);
            const int64_t first = std::max<int64_t>(0, c0 - 2 * p + 1) >> 6;
            for (int64_t i = first; i <= (c1 - 1) >> 6 && i < words; ++i)
                level[i] = below[i] & bits(below, 64 * i + p);
        }
        // the longest run: the highest level with a start, then the length within it
        // whose starts (of that level, again as far on) are there, bit by bit
        auto any = [&](int k, int64_t tail) {
            const uint64_t *level = row(y, k);
            for (int64_t i = 0; i < words; ++i)
                if (level[i] & bits(level, 64 * i + tail)) return true;
            return false;
        };
        int k = levels - 1;
        while (k >= 0 && !any(k, 0)) --k;
        int64_t length = k < 0 ? 0 : (int64_t)1 << k;
        for (int64_t step = length >> 1; step > 0; step >>= 1)
            if (any(k, length + step - ((int64_t)1 << k))) length += step;
        longest_free[y] = length;
    }
    // the halo shifted by (dx, dy) marked taken (``delta`` 1), or taken off (-1: with owners)
    void mark(const Image &halo, int64_t dx, int64_t dy, int delta) {
        add_rows(halo.y0 + dy + halo.h);
        int64_t s = 0;
        const int64_t n = (int64_t)halo.spans.size();
        while (s < n) {
            const int64_t r = halo.spans[s].row, y = halo.y0 + dy + r;
            int64_t c0 = w, c1 = 0;
            for (; s < n && halo.spans[s].row == r; ++s) {
                const int64_t a = std::max<int64_t>(0, halo.x0 + dx + halo.spans[s].a);
                const int64_t b = std::min(w, halo.x0 + dx + halo.spans[s].b);
                if (y < 0 || y >= h || a >= b) continue;
                c0 = std::min(c0, a);
                c1 = std::max(c1, b);
                uint64_t *free = row(y, 0);
                for (int64_t x = a; x < b; ++x) {
                    bool is_free = false;
                    if (owners) {
                        int32_t &count = cover[y * w + x];
                        count += delta;
                        is_free = count == 0;
                    }
                    const uint64_t bit = (uint64_t)1 << (x & 63);
                    free[x >> 6] = is_free ? free[x >> 6] | bit : free[x >> 6] & ~bit;
                }
            }
            if (c0 < c1) update_levels(y, c0, c1);
        }
    }
    // chart ``id`` placed: its texels ``core`` and its halo, shifted by (dx, dy)
    void place(const Image &core, const Image &halo, int64_t dx, int64_t dy, int32_t id) {
        mark(halo, dx, dy, 1);
        if (owners) set_owner(core, dx, dy, id, id);
    }
    // chart ``id`` taken off again (with owners)
    void release(const Image &core, const Image &halo, int64_t dx, int64_t dy, int32_t id) {
        mark(halo, dx, dy, -1);
        set_owner(core, dx, dy, id, -1);
    }
    void set_owner(const Image &core, int64_t dx, int64_t dy, int32_t id, int32_t to) {
        for (const Image::Span &s : core.spans) {
            const int64_t y = core.y0 + dy + s.row;
            if (y < 0 || y >= h) continue;
            for (int64_t x = std::max<int64_t>(0, core.x0 + dx + s.a);
                 x < std::min(w, core.x0 + dx + s.b); ++x) {
                int32_t &o = owner[y * w + x];
                if (to >= 0) o = to;
                else if (o == id) o = -1;
            }
        }
    }
    bool inside(const Image &core) const {
        return core.x0 >= 0 && core.y0 >= 0 && core.x0 + core.w <= w && core.y0 + core.h <= h;
    }
    // the charts ``halo`` shifted by (dx, dy) meets, sorted (with owners)
    std::vector<int32_t> owners_met(const Image &halo, int64_t dx, int64_t dy) const {
        std::vector<int32_t> found;
        for (const Image::Span &s : halo.spans) {
            const int64_t y = halo.y0 + dy + s.row;
            if (y < 0 || y >= h) continue;
            for (int64_t x = std::max<int64_t>(0, halo.x0 + dx + s.a);
                 x < std::min(w, halo.x0 + dx + s.b); ++x)
                if (owner[y * w + x] >= 0) found.push_back(owner[y * w + x]);
        }
        std::sort(found.begin(), found.end());
        found.erase(std::unique(found.begin(), found.end()), found.end());
        return found;
    }
    // larger, the texels kept where they are (with owners)
    void grow(int64_t new_w, int64_t new_h) {
        Grid bigger(new_w, new_h, true);
        for (int64_t y = 0; y < h; ++y)
            for (int64_t x = 0; x < w; ++x) {
                bigger.owner[y * new_w + x] = owner[y * w + x];
                bigger.cover[y * new_w + x] = cover[y * w + x];
                if (cover[y * w + x]) bigger.row(y, 0)[x >> 6] &= ~((uint64_t)1 << (x & 63));
            }
        for (int64_t y = 0; y < h; ++y) bigger.update_levels(y, 0, new_w);
        *this = std::move(bigger);
    }
};

struct Chart {
    std::vector<int64_t> tris;  // triangle ids
    std::vector<double> xy;     // their corners, 6 numbers per triangle
    double area = 0;            // twice the UV area, in texels
};

void bounds(const std::vector<double> &xy, double &lx, double &ly, double &hx, double &hy) {
    lx = ly = INFINITY;
    hx = hy = -INFINITY;
    for (size_t k = 0; k < xy.size(); k += 2) {
        lx = std::min(lx, xy[k]);
        hx = std::max(hx, xy[k]);
        ly = std::min(ly, xy[k + 1]);
        hy = std::max(hy, xy[k + 1]);
    }
}

// Mirrored about the middle of its bounding box, x0 + x1 - u (axis 0) or y0 + y1 - v
// (axis 1), with x0 + x1 rounded to a whole texel (to the side that keeps the chart
// within 0..limit) so that texel centres map to texel centres and the chart covers as
// many as before.
std::vector<double> flipped(const std::vector<double> &xy, int axis, int64_t limit) {
    double lx, ly, hx, hy;
    bounds(xy, lx, ly, hx, hy);
    const double lo = axis == 0 ? lx : ly, hi = axis == 0 ? hx : hy;
    double sum = std::floor(lo + hi);
    if (sum - hi < 0) sum += 1;
    if (sum - lo > (double)limit) sum = lo + hi;  // no whole texel keeps it inside
    std::vector<double> out(xy);
    for (size_t k = axis; k < out.size(); k += 2) out[k] = sum - out[k];
    return out;
}

// Turned by quarter turns counter-clockwise about the origin and moved by whole texels
// until its bounding box starts in texel (0, 0) (so whole-texel moves keep its raster).
std::vector<double> turned(const std::vector<double> &xy, int quarters) {
    std::vector<double> out(xy.size());
    for (size_t k = 0; k < xy.size(); k += 2) {
        double x = xy[k], y = xy[k + 1];
        for (int q = 0; q < quarters; ++q) {
            const double t = x;
            x = -y;
            y = t;
        }
        out[k] = x;
        out[k + 1] = y;
    }
    double lx, ly, hx, hy;
    bounds(out, lx, ly, hx, hy);
    lx = std::floor(lx);
    ly = std::floor(ly);
    for (size_t k = 0; k < out.size(); k += 2) {
        out[k] -= lx;
        out[k + 1] -= ly;
    }
    return out;
}

// ``img`` turned a quarter turn counter-clockwise about the corner (x0, y0) of its box,
// as the raster of a chart turned by ``turned`` (whose box starts at a whole texel) is
// the turned raster of the chart: texel (column c, row r) goes to (h - 1 - r, c).
Image quarter(const Image &img) {
    Image out;
    out.x0 = img.x0;
    out.y0 = img.y0;
    out.w = img.h;
    out.h = img.w;
    out.bits.assign(img.bits.size(), 0);
    for (int64_t r = 0; r < img.h; ++r)
        for (int64_t c = 0; c < img.w; ++c)
            out.bits[c * out.w + (img.h - 1 - r)] = img.bits[r * img.w + c];
    out.make_spans();
    return out;
}

// A free position on ``grid`` for ``shape`` turned by any of the first ``turns`` quarter
// turns, its texels on free ones (outside the halo of every chart placed, so it stays
// that far from each) and below row ``rows``: the nearest to where its bounding box's
// centre was, (cx, cy), with ``home``, else the lowest row, then column. False if there
// is none.
bool free_spot(const Grid &grid, int64_t rows, const std::vector<double> &shape, int turns,
               bool home, double cx, double cy, std::vector<double> &best_xy, int64_t &bx,
               int64_t &by, Image *best_core = nullptr) {
    double best = INFINITY;
    std::vector<double> xy = turned(shape, 0);
    Image core = raster(xy, 0);
    // a quarter turn maps the texel grid onto itself, so the raster turns with the chart,
    // unless it has no extent along an axis (its raster is then one texel wider than it)
    double lx, ly, hx, hy;
    bounds(xy, lx, ly, hx, hy);
    const bool exact = std::ceil(hx) > std::floor(lx) && std::ceil(hy) > std::floor(ly);
    for (int q = 0; q < turns; ++q) {
        if (q > 0) {
            xy = turned(shape, q);
            core = exact ? quarter(core) : raster(xy, 0);
        }
        if (core.w > grid.w) continue;
        const double half_w = 0.5 * (double)core.w, half_h = 0.5 * (double)core.h;
        const int64_t last_x = grid.w - core.w;  // positions 0..last_x keep it inside
        for (int64_t y = 0; y + core.h <= rows;) {
            const double dy = (double)y + half_h - cy;
            if (home ? dy * dy >= best : (double)y * (double)(grid.w + 1) >= best) {
                if (!home || dy > 0) break;  // the rows above are further away (or later) still
                ++y;
                continue;
            }
            // every row of the chart needs a free run as long as its longest span there;
            // a row of the grid shorter than the narrowest of those rules out every
            // position whose chart covers it
            int64_t skip = 0;
            for (int64_t r = core.h - 1; r >= 0 && !skip; --r) {
                const int64_t run = grid.longest(y + r);
                if (run < core.row_widest[r]) skip = run < core.narrowest ? r + 1 : 1;
            }
            if (skip) {
                y += skip;
                continue;
            }
            // the positions where every span of the chart lies on free texels, 64 at a
            // time, its longest span first: the lowest (or, with ``home``, the one nearest
            // the centre's column, the left one of two)
            const double target = cx - half_w;
            int64_t x = -1;
            const size_t n = core.spans.size();
            for (int64_t i = 0; i <= last_x >> 6; ++i) {
                uint64_t fits = i < last_x >> 6 ? ~(uint64_t)0 : ~(uint64_t)0 >> (63 - (last_x & 63));
                for (size_t k = 0; k < n && fits; ++k) {
                    const Image::Span &s = core.spans[(core.widest + k) % n];
                    fits &= grid.starts(core.y0 + y + s.row, s, 64 * i + core.x0 + s.a);
                }
                bool past = false;  // a position right of the target seen: the rest are further
                for (; fits && !past; fits &= fits - 1) {
                    const int64_t at = 64 * i + lowest_bit(fits);
                    if (x < 0 || (double)at <= target || (double)at - target < target - (double)x)
                        x = at;
                    past = !home || (double)at > target;
                }
                if (past) break;
            }
            if (x < 0) {
                ++y;
                continue;
            }
            const double dx = (double)x + half_w - cx;
            const double score = home ? dx * dx + dy * dy
                                      : (double)y * (double)(grid.w + 1) + (double)x;
            if (score < best) {
                best = score;
                bx = x;
                by = y;
                best_xy = xy;
                if (best_core) *best_core = core;
            }
            ++y;
        }
    }
    return best < INFINITY;
}


// How many positions, fewest texels of smaller charts first, are tried exactly when a
// chart has to push smaller ones out of their place.
constexpr size_t kCrowdedCandidates = 64;

// The charts of one atlas on its texel grid, being laid out again.
struct Layout {
    std::vector<Chart> charts;
    std::vector<Image> placed, halos;  // the texels each chart holds now, and its halo
    Grid grid;
    int64_t gap;
    // homeless charts, largest first (smaller ones pushed out of the way join it)
    std::priority_queue<std::pair<double, int64_t>> homeless;
    std::vector<bool> flip;  // homeless and still mirrored
    bool crowd;  // may push smaller charts out of free-less places, and grow the atlas
    bool failed = false;  // without ``crowd``: a chart found no free place

    Layout(std::vector<Chart> charts_, int64_t w, int64_t h, int64_t gap_, bool crowd_)
        : charts(std::move(charts_)), placed(charts.size()), halos(charts.size()),
          grid(w, h, true), gap(gap_),
          flip(charts.size(), false), crowd(crowd_) {}

    void put(int64_t c) {
        placed[c] = raster(charts[c].xy, 0);
        halos[c] = dilated(placed[c], gap);
        grid.place(placed[c], halos[c], 0, 0, (int32_t)c);
    }
    void evict(int32_t c) {
        grid.release(placed[c], halos[c], 0, 0, c);
        homeless.push({charts[c].area, c});
    }
    void move(int64_t c, const std::vector<double> &xy, double dx, double dy) {
        Chart &chart = charts[c];
        for (size_t k = 0; k < xy.size(); ++k) chart.xy[k] = xy[k] + (k % 2 ? dy : dx);
        put(c);
    }
    void write(const View<double> &corners) const {
        for (const Chart &chart : charts)
            for (size_t t = 0; t < chart.tris.size(); ++t)
                std::copy(&chart.xy[6 * t], &chart.xy[6 * t + 6], corners.row(chart.tris[t]));
    }
    // Total area of the charts ``hit`` names, infinite if one is not smaller than c.
    double cost(int64_t c, const std::vector<int32_t> &hit) const {
        double total = 0;
        for (int32_t o : hit) total += charts[o].area < charts[c].area ? charts[o].area : INFINITY;
        return total;
    }

    // Flip mirrored chart c within its bounding box, about the middle that pushes out the
    // least (never a chart as large as c); false if both would.
    bool flip_in_place(int64_t c) {
        int best_axis = -1;
        double best_cost = INFINITY;
        std::vector<int32_t> best_hit;
        for (int axis = 0; axis < 2; ++axis) {
            const std::vector<double> xy = flipped(charts[c].xy, axis, axis ? grid.h : grid.w);
            if (!grid.inside(raster(xy, 0))) continue;
            std::vector<int32_t> hit = grid.owners_met(raster(xy, gap), 0, 0);
            const double total = cost(c, hit);
            if (total < best_cost) {
                best_cost = total;
                best_axis = axis;
                best_hit = hit;
            }
        }
        if (best_axis < 0) return false;
        for (int32_t o : best_hit) evict(o);
        move(c, flipped(charts[c].xy, best_axis, best_axis ? grid.h : grid.w), 0, 0);
        return true;
    }

    bool free_spot(const std::vector<double> &shape, bool home, double cx, double cy,
                   std::vector<double> &best_xy, int64_t &bx, int64_t &by) const {
        return pvtexmap::free_spot(grid, grid.h, shape, 4, home, cx, cy, best_xy, bx, by);
    }

    // A position for chart c whose halo meets only smaller charts, of least total area:
    // positions whose bounding box holds no texel of a chart as large as c, fewest texels
    // of smaller ones first, tried exactly. False if there is none.
    bool crowded_spot(int64_t c, const std::vector<double> &shape, std::vector<double> &best_xy,
                      int64_t &bx, int64_t &by, std::vector<int32_t> &best_hit) const {
        const int64_t w = grid.w, h = grid.h;
        std::vector<int32_t> big((w + 1) * (h + 1), 0), small((w + 1) * (h + 1), 0);
        for (int64_t y = 0; y < h; ++y)
            for (int64_t x = 0; x < w; ++x) {
                const int32_t o = grid.owner[y * w + x];
                const int64_t at = (y + 1) * (w + 1) + x + 1;
                const bool is_big = o >= 0 && charts[o].area >= charts[c].area;
                const bool is_small = o >= 0 && !is_big;
                big[at] = is_big + big[at - 1] + big[at - w - 1] - big[at - w - 2];
                small[at] = is_small + small[at - 1] + small[at - w - 1] - small[at - w - 2];
            }
        auto box = [&](const std::vector<int32_t> &sums, int64_t x0, int64_t y0, int64_t x1,
                       int64_t y1) {
            x0 = std::max<int64_t>(0, x0), y0 = std::max<int64_t>(0, y0);
            x1 = std::min(w, x1), y1 = std::min(h, y1);
            return sums[y1 * (w + 1) + x1] - sums[y0 * (w + 1) + x1] - sums[y1 * (w + 1) + x0] +
                   sums[y0 * (w + 1) + x0];
        };
        double best = INFINITY;
        for (int q = 0; q < 4; ++q) {
            std::vector<double> xy = turned(shape, q);
            Image core = raster(xy, 0), halo = raster(xy, gap);
            std::priority_queue<std::tuple<int32_t, int64_t, int64_t>> fewest;  // a max-heap
            for (int64_t y = 0; y + core.h <= h; ++y)
                for (int64_t x = 0; x + core.w <= w; ++x) {
                    const int64_t x0 = halo.x0 + x, y0 = halo.y0 + y;
                    if (box(big, x0, y0, x0 + halo.w, y0 + halo.h)) continue;
                    fewest.push({box(small, x0, y0, x0 + halo.w, y0 + halo.h), x, y});
                    if (fewest.size() > kCrowdedCandidates) fewest.pop();
                }
            for (; !fewest.empty(); fewest.pop()) {
                const auto [count, x, y] = fewest.top();
                std::vector<int32_t> hit = grid.owners_met(halo, x, y);
                const double total = cost(c, hit);
                if (total < best) {
                    best = total;
                    bx = x;
                    by = y;
                    best_xy = xy;
                    best_hit = hit;
                }
            }
        }
        return best < INFINITY;
    }

    // Find chart c a place, as near as it can be to where it was (``home``) or else as
    // low and far left as it can be: free space, else the place of smaller charts (pushed out in turn), else a
    // strip added to the shorter side of the atlas.
    void relocate(int64_t c, bool home) {
        const std::vector<double> shape = flip[c] ? flipped(charts[c].xy, 0, grid.w) : charts[c].xy;
        flip[c] = false;
        double lx, ly, hx, hy;
        bounds(shape, lx, ly, hx, hy);
        const double cx = home ? 0.5 * (lx + hx) : 0.0, cy = home ? 0.5 * (ly + hy) : 0.0;
        std::vector<double> xy;
        int64_t x = 0, y = 0;
        std::vector<int32_t> hit;
        if (free_spot(shape, home, cx, cy, xy, x, y)) {
            move(c, xy, (double)x, (double)y);
            return;
        }
        if (!crowd) {
            failed = true;
            return;
        }
        if (crowded_spot(c, shape, xy, x, y, hit)) {
            for (int32_t o : hit) evict(o);
            move(c, xy, (double)x, (double)y);
            return;
        }
        xy = turned(shape, 0);
        Image core = raster(xy, 0);
        if (grid.w <= grid.h) {
            x = grid.w + gap;
            grid.grow(x + core.w, std::max(grid.h, core.h));
        } else {
            y = grid.h + gap;
            grid.grow(std::max(grid.w, core.w), y + core.h);
        }
        move(c, xy, (double)x, (double)y);
    }
    void relocate_homeless(bool home) {
        while (!homeless.empty() && !failed) {
            const int64_t c = homeless.top().second;
            homeless.pop();
            relocate(c, home);
        }
    }
    int64_t size() const { return grid.w * grid.h; }
};

// The charts flipped within their bounding boxes where they stay clear of the others
// (pushing smaller charts out of their way), the rest moved near where they were.
Layout fix_in_place(const std::vector<Chart> &charts, const View<const bool> &mirrored,
                    int64_t width, int64_t height, int64_t gap, bool crowd) {
    Layout layout(charts, width, height, gap, crowd);
    std::vector<std::pair<double, int64_t>> flips;
    for (int64_t c = 0; c < (int64_t)charts.size(); ++c) {
        if (charts[c].tris.empty()) continue;
        if (mirrored[c]) flips.push_back({charts[c].area, c});
        else layout.put(c);
    }
    std::sort(flips.begin(), flips.end(), std::greater<>());  // largest first
    for (const auto &[area, c] : flips)
        if (!layout.flip_in_place(c)) {
            layout.flip[c] = true;
            layout.homeless.push({area, c});
        }
    layout.relocate_homeless(true);
    return layout;
}

// Every chart packed anew from the origin, largest first, mirrored ones flipped.
Layout pack_anew(const std::vector<Chart> &charts, const View<const bool> &mirrored, int64_t width,
                 int64_t height, int64_t gap) {
    Layout layout(charts, width, height, gap, true);
    for (int64_t c = 0; c < (int64_t)charts.size(); ++c) {
        if (charts[c].tris.empty()) continue;
        layout.flip[c] = mirrored[c];
        layout.homeless.push({charts[c].area, c});
    }
    layout.relocate_homeless(false);
    return layout;
}

// The charts of the (M, 3, 2) ``corners``: chart c holds the triangles
// order[starts[c]:starts[c + 1]]. ``kernel`` names the caller in the errors about its
// arguments.
std::vector<Chart> gather_charts(const char *kernel, const View<double> &corners,
                                 const In &order_, const In &starts_, int64_t n_charts,
                                 int64_t width, int64_t height, int64_t gap) {
    auto order = in<int64_t>(order_, "order", 1);
    auto starts = in<int64_t>(starts_, "starts", 1);
    const std::string name(kernel);
    if (starts.rows != n_charts + 1)
        throw nb::type_error((name + ": starts must have one entry per chart and one more").c_str());
    for (int64_t c = 0; c < n_charts; ++c)
        if (starts[c] < 0 || starts[c] > starts[c + 1] || starts[c + 1] > order.rows)
            throw nb::type_error((name + ": starts must rise within order").c_str());
    for (int64_t i = 0; i < order.rows; ++i)
        if ((uint64_t)order[i] >= (uint64_t)corners.rows)
            throw nb::type_error((name + ": order names a triangle that does not exist").c_str());
    if (width <= 0 || height <= 0 || gap < 0)
        throw nb::type_error((name + ": width and height must be positive, gap not negative").c_str());
    std::vector<Chart> charts(n_charts);
    for (int64_t c = 0; c < n_charts; ++c)
        for (int64_t p = starts[c]; p < starts[c + 1]; ++p) {
            const double *t = corners.row(order[p]);
            charts[c].tris.push_back(order[p]);
            charts[c].xy.insert(charts[c].xy.end(), t, t + 6);
            charts[c].area += std::fabs(orient(t[0], t[1], t[2], t[3], t[4], t[5]));
        }
    return charts;
}

// Serves atlas.atlas_charts: flips (and where it must, moves) the charts flagged in
// ``mirrored`` of the (M, 3, 2) float64 ``corners``, given in texel units of a
// width x height atlas, so that none is mirrored and no chart comes within ``gap``
// texels of a chart it did not touch before. Chart c holds the triangles
// order[starts[c]:starts[c + 1]]. Writes the moved corners in place and returns the
// atlas size, larger than given only when the charts fitted no other way.
std::pair<int64_t, int64_t> unmirror_charts(const Out &corners_, const In &order_,
                                            const In &starts_, const In &mirrored_,
                                            int64_t width, int64_t height, int64_t gap) {
    auto corners = out<double>(corners_, "corners", 3, 6);
    auto mirrored = in<bool>(mirrored_, "mirrored", 1);
    std::vector<Chart> charts =
        gather_charts("unmirror_charts", corners, order_, starts_, mirrored.rows, width, height, gap);
    nb::gil_scoped_release release;
    // xatlas's packing with the mirrored charts flipped, where the charts that cannot be
    // flipped in place find free room; else every chart packed anew; where that needs a
    // larger atlas, the in-place flips again with crowding allowed, and the smaller wins
    Layout layout = fix_in_place(charts, mirrored, width, height, gap, false);
    if (layout.failed) {
        layout = pack_anew(charts, mirrored, width, height, gap);
        if (layout.size() > width * height) {
            Layout crowded = fix_in_place(charts, mirrored, width, height, gap, true);
            if (crowded.size() < layout.size()) layout = std::move(crowded);
        }
    }
    layout.write(corners);
    return {layout.grid.w, layout.grid.h};
}


// Serves atlas.pack_charts: packs the charts of the (M, 3, 2) float64 ``corners``, given
// in texels, on tiles of width x height texels, highest ``rank`` first, each at the
// lowest free row (then column) of the first tile it fits on, turned by the quarter
// turn that puts it lowest (with ``rotate``; else as it is) and moved by whole texels,
// so that its texels (every texel a triangle meets) stay ``gap`` texels clear of every
// other chart's. With one tile (``max_tiles`` 1) that tile is a strip that grows up to
// ``max_height`` rows: a chart that finds no place below ``height`` takes the lowest
// above, so the packing is the one on the tile where they fit, and else tells how many
// rows more they need.
// Chart c holds the triangles order[starts[c]:starts[c + 1]]. Writes the packed corners
// in place (texel units of their tile) and each chart's tile (-1 for a chart without
// triangles) into ``tiles``, and returns the rows the charts take on the last tile;
// returns -1, with nothing written, when a chart fits on none of ``max_tiles`` tiles.
int64_t pack_charts(const Out &corners_, const In &order_, const In &starts_, const In &rank_,
                    const Out &tiles_, int64_t width, int64_t height, int64_t gap, bool rotate,
                    int64_t max_tiles, int64_t max_height) {
    auto corners = out<double>(corners_, "corners", 3, 6);
    auto tiles = out<int64_t>(tiles_, "tiles", 1);
    auto rank = in<double>(rank_, "rank", 1);
    std::vector<Chart> charts =
        gather_charts("pack_charts", corners, order_, starts_, tiles.rows, width, height, gap);
    if (rank.rows != tiles.rows) throw nb::type_error("pack_charts: rank must have one per chart");
    if (max_tiles < 1) throw nb::type_error("pack_charts: max_tiles must be positive");
    const int64_t rows = max_tiles == 1 ? std::max(height, max_height) : height;
    nb::gil_scoped_release release;
    std::vector<std::pair<double, int64_t>> largest;
    for (int64_t c = 0; c < (int64_t)charts.size(); ++c)
        if (!charts[c].tris.empty()) largest.push_back({-rank[c], c});
    std::sort(largest.begin(), largest.end());  // highest rank first, then by index
    std::vector<Grid> grids;
    std::vector<int64_t> tile(charts.size(), -1), used;
    for (const auto &[minus_area, c] : largest) {
        double lx, ly, hx, hy;
        bounds(charts[c].xy, lx, ly, hx, hy);
        const double a = std::ceil(hx) - std::floor(lx), b = std::ceil(hy) - std::floor(ly);
        if (std::min(a, b) > (double)width || std::max(a, b) > (double)std::max(width, rows))
            return -1;  // fits a tile no way it turns (and is not rasterized)
        std::vector<double> xy;
        Image core;
        int64_t x = 0, y = 0, t = 0;
        const int turns = rotate ? 4 : 1;
        auto spot = [&](int64_t limit) {  // on tile t, below row limit
            return free_spot(grids[t], limit, charts[c].xy, turns, false, 0, 0, xy, x, y, &core);
        };
        for (; t < (int64_t)grids.size(); ++t)
            if (spot(height)) break;
        if (t == (int64_t)grids.size() && t < max_tiles) {
            grids.emplace_back(width, height, false, rows);
            used.push_back(0);
            if (!spot(height)) ++t;
        }
        if (t == (int64_t)grids.size()) {  // the strip's rows above its height, if it has them
            t = (int64_t)grids.size() - 1;
            if (rows <= height || !spot(rows)) return -1;
        }
        for (size_t k = 0; k < xy.size(); ++k) xy[k] += k % 2 ? (double)y : (double)x;
        grids[t].place(core, dilated(core, gap), x, y, (int32_t)c);
        used[t] = std::max(used[t], y + core.y0 + core.h);
        charts[c].xy = std::move(xy);
        tile[c] = t;
    }
    for (size_t c = 0; c < charts.size(); ++c) {
        tiles[c] = tile[c];
        for (size_t k = 0; k < charts[c].tris.size(); ++k)
            std::copy(&charts[c].xy[6 * k], &charts[c].xy[6 * k + 6], corners.row(charts[c].tris[k]));
    }
    return used.empty() ? 0 : used.back();
}


// Serves atlas.segment_charts: grows charts over the triangles, joined across the edges
// ``neighbours`` names ((M, 3): the triangle across edge k of triangle t, -1 for none),
// each from the first triangle left (in index order), always adding the neighbouring
// triangle whose unit normal is nearest the chart's area-weighted mean normal, as long as
// it is within ``min_cos`` (a cosine) of that and of its first triangle's normal.
// Triangles of no area (a zero normal) join no chart (-1). Writes the chart of every triangle and returns how many there are.
int64_t grow_charts(const In &normals_, const In &areas_, const In &neighbours_,
                    const Out &charts_, double min_cos) {
    auto normals = in<double>(normals_, "normals", 2, 3);
    auto areas = in<double>(areas_, "areas", 1);
    auto neighbours = in<int64_t>(neighbours_, "neighbours", 2, 3);
    auto charts = out<int64_t>(charts_, "charts", 1);
    const int64_t m = normals.rows;
    if (areas.rows != m || neighbours.rows != m || charts.rows != m)
        throw nb::type_error("grow_charts: one row per triangle in every array");
    for (int64_t i = 0; i < 3 * m; ++i)
        if (neighbours.data[i] < -1 || neighbours.data[i] >= m)
            throw nb::type_error("grow_charts: neighbours names a triangle that does not exist");
    nb::gil_scoped_release release;
    for (int64_t t = 0; t < m; ++t) charts[t] = -1;
    int64_t count = 0;
    using Entry = std::pair<double, int64_t>;  // (1 - cosine to the mean, triangle)
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> front;
    for (int64_t seed = 0; seed < m; ++seed) {
        const double *n0 = normals.row(seed);
        if (charts[seed] >= 0 || (n0[0] == 0 && n0[1] == 0 && n0[2] == 0)) continue;
        double sum[3] = {0, 0, 0}, mean[3] = {0, 0, 0};
        auto add = [&](int64_t t) {
            charts[t] = count;
            const double *n = normals.row(t);
            for (int k = 0; k < 3; ++k) sum[k] += areas[t] * n[k];
            const double length = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
            if (length > 0)
                for (int k = 0; k < 3; ++k) mean[k] = sum[k] / length;
            for (int e = 0; e < 3; ++e) {
                const int64_t o = neighbours.row(t)[e];
                if (o < 0 || charts[o] >= 0) continue;
                const double *no = normals.row(o);
                front.push({1.0 - (no[0] * mean[0] + no[1] * mean[1] + no[2] * mean[2]), o});
            }
        };
        for (int k = 0; k < 3; ++k) mean[k] = n0[k];
        add(seed);
        while (!front.empty()) {
            const int64_t t = front.top().second;
            front.pop();
            if (charts[t] >= 0) continue;
            const double *n = normals.row(t);
            if (n[0] == 0 && n[1] == 0 && n[2] == 0) continue;
            // the mean moved since it was queued: judged again against today's; and never
            // further than min_cos from the first triangle, so the chart's normals lie in that cone
            if (n[0] * mean[0] + n[1] * mean[1] + n[2] * mean[2] < min_cos ||
                n[0] * n0[0] + n[1] * n0[1] + n[2] * n0[2] < min_cos)
                continue;
            add(t);
        }
        ++count;
    }
    return count;
}

}  // namespace

void bind_atlas(nb::module_ &m) {
    m.def("unmirror_charts", &unmirror_charts, "corners"_a, "order"_a, "starts"_a, "mirrored"_a,
          "width"_a, "height"_a, "gap"_a);
    m.def("pack_charts", &pack_charts, "corners"_a, "order"_a, "starts"_a, "rank"_a, "tiles"_a,
          "width"_a, "height"_a, "gap"_a, "rotate"_a, "max_tiles"_a, "max_height"_a);
    m.def("grow_charts", &grow_charts, "normals"_a, "areas"_a, "neighbours"_a, "charts"_a,
          "min_cos"_a);
}

}  // namespace pvtexmap
