// Kernels of pvtexmap.seams: the connectivity copy of the seam splitter and the row
// copies that carry per-point values to split points.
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
}

}  // namespace pvtexmap
