// Kernels of pvtexmap.seams: the connectivity copy of the seam splitter, the row
// copies that carry per-point values to split points, and the merge of equal points.
#include "common.hpp"

namespace pvtexmap {
namespace {

constexpr int64_t kScanBlock = 256;

// Serves seams.split_points: out[:] = source (with a cast), noting which marked points
// stay in use: used[p] becomes true for every marked point p referenced by a position
// of ``source`` that is not in the sorted array ``listed``. Blocks are copied without
// branches; only those with a marked point are looked at again. Returns the number of
// ids outside 0..len(marked)-1 (read as point 0, so nothing outside is touched).
template <class S, class D>
int64_t copy_ids(const In &source_, const Out &out_, const In &marked_, const In &listed_,
                 const Out &used_) {
    auto source = in<S>(source_, "source", 1);
    auto dest = out<D>(out_, "out", 1);
    auto marked = in<bool>(marked_, "marked", 1);
    auto listed = in<int64_t>(listed_, "listed", 1);
    auto used = out<bool>(used_, "used", 1);
    if (dest.rows != source.rows || used.rows != marked.rows)
        throw nb::type_error("copy_ids: out must match source, used must match marked");
    const int64_t n = source.rows;
    const uint64_t n_points = (uint64_t)marked.rows;
    const int64_t *lo_listed = listed.data, *hi_listed = listed.data + listed.rows;
    int64_t bad = 0;
    nb::gil_scoped_release release;
#pragma omp parallel for reduction(+ : bad)
    for (int64_t blk = 0; blk < (n + kScanBlock - 1) / kScanBlock; ++blk) {
        const int64_t lo = blk * kScanBlock, hi = std::min(n, lo + kScanBlock);
        bool seen = false;
        for (int64_t i = lo; i < hi; ++i) {
            uint64_t p = (uint64_t)source[i];  // negative ids become huge
            bool ok = p < n_points;
            bad += !ok;
            dest[i] = (D)source[i];
            seen |= marked[ok ? p : 0];
        }
        if (!seen) continue;
        for (int64_t i = lo; i < hi; ++i) {
            uint64_t p = (uint64_t)source[i];
            if (p >= n_points || !marked[p]) continue;
            const int64_t *k = std::lower_bound(lo_listed, hi_listed, i);
            if (k == hi_listed || *k != i) used[p] = true;  // the same value from any thread
        }
    }
    return bad;
}

template <class E>
void extend_elements(const E *src, int64_t n, int64_t k, const int64_t *rows, int64_t n_rows,
                     E *dst) {
    // copied as flat element runs: row-by-row slice copies cost 5x more
#pragma omp parallel for
    for (int64_t i = 0; i < n * k; ++i) dst[i] = src[i];
#pragma omp parallel for
    for (int64_t j = 0; j < n_rows; ++j) {
        const E *from = src + rows[j] * k;
        E *to = dst + (n + j) * k;
        for (int64_t c = 0; c < k; ++c) to[c] = from[c];
    }
}

// Serves seams.extend_rows: out = concatenate([source, source[rows]]) along the first
// axis, for C-contiguous arrays of any dtype and any trailing shape, on every core.
void extend_rows(const In &source, const In &rows_, const Out &out) {
    if (!source.is_valid() || !out.is_valid() || source.ndim() < 1 || out.ndim() != source.ndim())
        throw nb::type_error("extend_rows: source and out must have the same dimensions");
    check_layout(source, "source", source.ndim());
    check_layout(out, "out", out.ndim());
    auto rows = in<int64_t>(rows_, "rows", 1);
    const size_t item = source.itemsize();
    const int64_t n = (int64_t)source.shape(0);
    int64_t k = 1;
    for (size_t d = 1; d < source.ndim(); ++d) {
        if (out.shape(d) != source.shape(d))
            throw nb::type_error("extend_rows: out must have the trailing shape of source");
        k *= (int64_t)source.shape(d);
    }
    if (out.itemsize() != item || (int64_t)out.shape(0) != n + rows.rows)
        throw nb::type_error("extend_rows: out must have len(source) + len(rows) rows of its dtype");
    for (int64_t j = 0; j < rows.rows; ++j)
        if (rows[j] < 0 || rows[j] >= n) throw nb::index_error("extend_rows: a row is out of range");
    const void *src = source.data();
    void *dst = out.data();
    nb::gil_scoped_release release;
    switch (item) {
        case 1: extend_elements((const uint8_t *)src, n, k, rows.data, rows.rows, (uint8_t *)dst); break;
        case 2: extend_elements((const uint16_t *)src, n, k, rows.data, rows.rows, (uint16_t *)dst); break;
        case 4: extend_elements((const uint32_t *)src, n, k, rows.data, rows.rows, (uint32_t *)dst); break;
        case 8: extend_elements((const uint64_t *)src, n, k, rows.data, rows.rows, (uint64_t *)dst); break;
        default:  // other item sizes (complex, records) as bytes
            extend_elements((const uint8_t *)src, n, k * (int64_t)item, rows.data, rows.rows,
                            (uint8_t *)dst);
    }
}

// The 8 bytes of ``row`` from ``b`` on (zeros past ``width``): fixed-size copies the
// compiler inlines, where a copy of a run-time size is a library call (5x slower here).
inline uint64_t row_word(const uint8_t *row, int64_t b, int64_t width) {
    uint64_t word = 0;
    if (b + 8 <= width) {
        std::memcpy(&word, row + b, 8);
    } else {
        for (int64_t k = b; k < width; ++k) word |= (uint64_t)row[k] << (8 * (k - b));
    }
    return word;
}

inline bool same_row(const uint8_t *a, const uint8_t *b, int64_t width) {
    for (int64_t k = 0; k < width; k += 8)
        if (row_word(a, k, width) != row_word(b, k, width)) return false;
    return true;
}

// Serves seams.merge_points: numbers the distinct rows of a C-contiguous (N, W) uint8
// array (rows equal byte for byte are one) in the order they first appear:
// group[i] is the number of row i's group, first[g] the first row of group g.
// Returns the number of groups. One pass over an open-addressing hash table.
int64_t merge_rows(const In &rows_, const Out &group_, const Out &first_) {
    auto rows = in<uint8_t>(rows_, "rows", 2);
    auto group = out<int64_t>(group_, "group", 1);
    auto first = out<int64_t>(first_, "first", 1);
    if (group.rows != rows.rows || first.rows != rows.rows)
        throw nb::type_error("merge_rows: group and first must have one entry per row");
    const int64_t n = rows.rows, width = rows.cols;
    nb::gil_scoped_release release;
    uint64_t capacity = 16;
    while (capacity < 2 * (uint64_t)n) capacity <<= 1;
    const uint64_t mask = capacity - 1;
    struct Slot {
        uint64_t hash;
        int64_t group;  // -1: empty
    };
    std::vector<Slot> slots(capacity, Slot{0, -1});  // rows are compared only on equal hashes
    int64_t n_groups = 0;
    for (int64_t i = 0; i < n; ++i) {
        const uint8_t *row = rows.row(i);
        uint64_t h = 0x243F6A8885A308D3ull ^ (uint64_t)width;
        for (int64_t b = 0; b < width; b += 8) {
            const uint64_t word = row_word(row, b, width);
            h = (h ^ word) * 0x9E3779B97F4A7C15ull;
            h ^= h >> 32;
        }
        h ^= h >> 33;  // murmur3's finalizer: every input bit reaches the low bits
        h *= 0xFF51AFD7ED558CCDull;
        h ^= h >> 33;
        uint64_t slot = h & mask;
        while (true) {
            const int64_t g = slots[slot].group;
            if (g < 0) {
                slots[slot] = Slot{h, n_groups};
                first[n_groups] = i;
                group[i] = n_groups++;
                break;
            }
            if (slots[slot].hash == h && same_row(rows.row(first[g]), row, width)) {
                group[i] = g;
                break;
            }
            slot = (slot + 1) & mask;
        }
    }
    return n_groups;
}

}  // namespace

void bind_seams(nb::module_ &m) {
    m.def("copy_ids", [](const In &source, const Out &out, const In &marked, const In &listed,
                         const Out &used) {
        return with_index(source, "source", [&](auto s) {
            return with_index(out, "out", [&](auto d) {
                return copy_ids<decltype(s), decltype(d)>(source, out, marked, listed, used);
            });
        });
    }, "source"_a, "out"_a, "marked"_a, "listed"_a, "used"_a);
    m.def("extend_rows", &extend_rows, "source"_a, "rows"_a, "out"_a);
    m.def("merge_rows", &merge_rows, "rows"_a, "group"_a, "first"_a);
}

}  // namespace pvtexmap
