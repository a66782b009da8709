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

// Serves imagedata's 16-bit PNG path: ``filtered`` (H, 1 + R) uint8 is the inflated
// IDAT data (each row its filter byte and R bytes), ``out`` (H, R) uint8 receives the
// unfiltered rows; ``bpp`` is the bytes per pixel (the distance of the "left" byte).
// Returns the first row whose filter byte is not one of PNG's five, or -1. Rows depend
// on the row above, so this runs on one thread.
int64_t unfilter_png(const In &filtered_, int64_t bpp, const Out &out_) {
    auto filtered = in<uint8_t>(filtered_, "filtered", 2);
    auto result = out<uint8_t>(out_, "out", 2);
    const int64_t height = filtered.rows, width = filtered.cols - 1;
    if (result.rows != height || result.cols != width || width < 1)
        throw nb::type_error("unfilter_png: out must be (H, R) for filtered (H, 1 + R)");
    if (bpp < 1 || bpp > width)
        throw nb::type_error("unfilter_png: bpp must be in 1..R");
    nb::gil_scoped_release release;
    std::vector<uint8_t> zeros((size_t)width, 0);
    for (int64_t r = 0; r < height; ++r) {
        const uint8_t *raw = filtered.row(r) + 1;
        const uint8_t *above = r ? result.row(r - 1) : zeros.data();
        uint8_t *row = result.row(r);
        switch ((RowFilter)filtered(r, 0)) {
        case RowFilter::none:
            std::memcpy(row, raw, (size_t)width);
            break;
        case RowFilter::sub:
            for (int64_t i = 0; i < width; ++i)
                row[i] = (uint8_t)(raw[i] + (i >= bpp ? row[i - bpp] : 0));
            break;
        case RowFilter::up:
            for (int64_t i = 0; i < width; ++i) row[i] = (uint8_t)(raw[i] + above[i]);
            break;
        case RowFilter::average:
            for (int64_t i = 0; i < width; ++i)
                row[i] = (uint8_t)(raw[i] + (((i >= bpp ? row[i - bpp] : 0) + above[i]) >> 1));
            break;
        case RowFilter::paeth:
            for (int64_t i = 0; i < width; ++i)
                row[i] = (uint8_t)(raw[i] + (i >= bpp ? paeth(row[i - bpp], above[i],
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
    m.def("unfilter_png", &unfilter_png, "filtered"_a, "bpp"_a, "out"_a);
}

}  // namespace pvtexmap
