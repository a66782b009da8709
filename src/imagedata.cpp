// Kernels of pvtexmap.imagedata (the data boundary): the rows of a 16-bit PNG unfiltered.
#include "common.hpp"

namespace pvtexmap {
namespace {

// PNG's five row filters (PNG specification, section 9.2); the filter byte of a row.
enum class RowFilter : uint8_t { none = 0, sub = 1, up = 2, average = 3, paeth = 4 };

PVTEXMAP_INLINE uint8_t paeth(int a, int b, int c) {
    const int p = a + b - c;
    const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    if (pa <= pb && pa <= pc) return (uint8_t)a;
    return (uint8_t)(pb <= pc ? b : c);
}

// Serves imagedata's 16-bit PNG path: ``rows`` (H, 1 + R) uint8 is the inflated IDAT data
// (each row its filter byte and R bytes), unfiltered in place: bytes 1..R of every row
// become the row's pixel bytes (each byte only depends on bytes before it in its row and
// on the row above, both unfiltered by then). ``bpp`` is the bytes per pixel (the
// distance of the "left" byte). Returns the first row whose filter byte is not one of
// PNG's five, or -1. Rows depend on the row above, so this runs on one thread.
int64_t unfilter_png(const Out &rows_, int64_t bpp) {
    auto rows = out<uint8_t>(rows_, "rows", 2);
    const int64_t height = rows.rows, width = rows.cols - 1;
    if (width < 1 || bpp < 1 || bpp > width)
        throw nb::type_error("unfilter_png: rows must be (H, 1 + R) with bpp in 1..R");
    nb::gil_scoped_release release;
    std::vector<uint8_t> zeros((size_t)width, 0);
    for (int64_t r = 0; r < height; ++r) {
        uint8_t *row = rows.row(r) + 1;
        const uint8_t *above = r ? rows.row(r - 1) + 1 : zeros.data();
        switch ((RowFilter)rows(r, 0)) {
        case RowFilter::none:
            break;
        case RowFilter::sub:
            for (int64_t i = bpp; i < width; ++i) row[i] = (uint8_t)(row[i] + row[i - bpp]);
            break;
        case RowFilter::up:
            for (int64_t i = 0; i < width; ++i) row[i] = (uint8_t)(row[i] + above[i]);
            break;
        case RowFilter::average:
            for (int64_t i = 0; i < width; ++i)
                row[i] = (uint8_t)(row[i] + (((i >= bpp ? row[i - bpp] : 0) + above[i]) >> 1));
            break;
        case RowFilter::paeth:
            for (int64_t i = 0; i < width; ++i)
                row[i] = (uint8_t)(row[i] + (i >= bpp ? paeth(row[i - bpp], above[i],
                                                              above[i - bpp])
                                                      : above[i]));
            break;
        default:
            return r;
        }
    }
    return -1;
}

}  // namespace

void bind_imagedata(nb::module_ &m) {
    m.def("unfilter_png", &unfilter_png, "rows"_a, "bpp"_a);
}

}  // namespace pvtexmap
