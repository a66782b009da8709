// Kernels of pvtexmap.sampling: an (H, W, C) image filtered at texture coordinates.
//
// Texel centres sit where a GPU puts them (see pvtexmap.sampling): the coordinate in
// texels along u is s = u * W, texel i is centred on s = i + 0.5, and row 0 of the
// image is v = 1.
#include "common.hpp"

namespace pvtexmap {
namespace {

// Python's float modulo (the sign of the divisor), which numpy and the tests assume.
PVTEXMAP_INLINE double floor_mod(double a, double b) {
    double m = std::fmod(a, b);
    if (m != 0.0) {
        if ((b < 0) != (m < 0)) m += b;
    } else {
        m = std::copysign(0.0, b);
    }
    return m;
}

// Texel index i (any integer) folded into 0..n-1.
PVTEXMAP_INLINE int64_t wrap_texel(int64_t i, int64_t n, Wrap wrap) {
    if (0 <= i && i < n) return i;
    if (wrap == Wrap::repeat) return ((i % n) + n) % n;
    if (wrap == Wrap::clamp) return std::min(std::max(i, (int64_t)0), n - 1);
    i = ((i % (2 * n)) + 2 * n) % (2 * n);  // mirror: period 2n, like GL_MIRRORED_REPEAT
    return i >= n ? 2 * n - 1 - i : i;
}

struct Taps {
    int64_t index[4];
    double weight[4];
};

// The four texels along one axis (wrapped) and their weights; unused taps have
// weight 0. Coordinates far outside the image are first folded by whole periods (2 n
// covers repeat and mirror) or clamped, so the texel index always fits an integer.
PVTEXMAP_INLINE Taps filter_taps(double s, int64_t n, Filter method, Wrap wrap) {
    if (wrap == Wrap::clamp) s = std::min(std::max(s, -2.0), n + 2.0);
    else if (std::fabs(s) > 1e12) s = floor_mod(s, 2.0 * n);
    if (method == Filter::nearest) {
        int64_t i = wrap_texel((int64_t)std::floor(s), n, wrap);
        return {{i, i, i, i}, {1.0, 0.0, 0.0, 0.0}};
    }
    double x = s - 0.5;
    double first = std::floor(x);
    double f = x - first;
    int64_t i = (int64_t)first;
    if (method == Filter::bilinear) {
        int64_t i0 = wrap_texel(i, n, wrap), i1 = wrap_texel(i + 1, n, wrap);
        return {{i0, i1, i1, i1}, {1.0 - f, f, 0.0, 0.0}};
    }
    double f2 = f * f, f3 = f2 * f;  // Catmull-Rom (Keys, a = -0.5)
    return {{wrap_texel(i - 1, n, wrap), wrap_texel(i, n, wrap), wrap_texel(i + 1, n, wrap),
             wrap_texel(i + 2, n, wrap)},
            {-0.5 * f3 + f2 - 0.5 * f, 1.5 * f3 - 2.5 * f2 + 1.0, -1.5 * f3 + 2.0 * f2 + 0.5 * f,
             0.5 * f3 - 0.5 * f2}};
}

constexpr int64_t kPrefetchAhead = 16;  // samples

// Texture lookups at random coordinates wait on memory; fetching the texels of a
// later sample early overlaps those waits. Clamped; only a hint.
template <class P>
PVTEXMAP_INLINE void prefetch_texels(const P *image, int64_t h, int64_t w, int64_t c, double u, double v,
                            Filter method) {
    if (!(std::isfinite(u) && std::isfinite(v))) return;
    int64_t col = (int64_t)std::min(std::max(u * w, 0.0), w - 1.0);
    int64_t row = (int64_t)std::min(std::max((1.0 - v) * h, 0.0), h - 1.0);
    PVTEXMAP_PREFETCH(image + (row * w + col) * c);
    if (method != Filter::nearest) {  // the filters reach a row up and down
        PVTEXMAP_PREFETCH(image + (std::max<int64_t>(row - 1, 0) * w + col) * c);
        PVTEXMAP_PREFETCH(image + (std::min<int64_t>(row + 1, h - 1) * w + col) * c);
    }
}

// One thread's share of sample_image: the samples lo..hi. Returns how many are not finite.
template <class P>
PVTEXMAP_HOT int64_t sample_rows(const P *image, int64_t h, int64_t w, int64_t c, const double *uv,
                                 Filter method, Wrap wrap, double *result, int64_t lo, int64_t hi,
                                 int64_t n_samples) {
    int64_t bad = 0;
    auto texel = [&](int64_t r, int64_t q, int64_t k) { return (double)image[(r * w + q) * c + k]; };
    for (int64_t n = lo; n < hi; ++n) {
        if (n + kPrefetchAhead < n_samples)
            prefetch_texels(image, h, w, c, uv[2 * (n + kPrefetchAhead)],
                            uv[2 * (n + kPrefetchAhead) + 1], method);
        const double u = uv[2 * n], v = uv[2 * n + 1];
        double *o = result + n * c;
        if (!(std::isfinite(u) && std::isfinite(v))) {
            ++bad;
            for (int64_t k = 0; k < c; ++k) o[k] = 0.0;
            continue;
        }
        const Taps cols = filter_taps(u * w, w, method, wrap);
        const Taps rows = filter_taps((1.0 - v) * h, h, method, wrap);
        if (method == Filter::nearest) {
            for (int64_t k = 0; k < c; ++k) o[k] = texel(rows.index[0], cols.index[0], k);
        } else if (method == Filter::bilinear) {
            const int64_t r0 = rows.index[0], r1 = rows.index[1], c0 = cols.index[0],
                          c1 = cols.index[1];
            const double *wx = cols.weight, *wy = rows.weight;
            for (int64_t k = 0; k < c; ++k)
                o[k] = wy[0] * (wx[0] * texel(r0, c0, k) + wx[1] * texel(r0, c1, k)) +
                       wy[1] * (wx[0] * texel(r1, c0, k) + wx[1] * texel(r1, c1, k));
        } else {
            for (int64_t k = 0; k < c; ++k) {
                double total = 0.0;
                for (int j = 0; j < 4; ++j) {
                    double line = 0.0;
                    for (int i = 0; i < 4; ++i)
                        line += cols.weight[i] * texel(rows.index[j], cols.index[i], k);
                    total += rows.weight[j] * line;
                }
                o[k] = total;
            }
        }
    }
    return bad;
}

// Serves sampling.sample_texture: out[n] = the filtered image at uv[n], math in
// float64. uv is (N, 2) float64 with v up; out is (N, C) float64. Returns the number
// of rows of uv that are not finite (their out rows are left at 0).
template <class P>
int64_t sample_image(const In &image_, const In &uv_, Filter method, Wrap wrap, const Out &out_) {
    check_layout(image_, "image", 3);
    if (!is_dtype<P>(image_)) throw nb::type_error("image has an unexpected dtype");
    const P *image = (const P *)image_.data();
    const int64_t h = (int64_t)image_.shape(0), w = (int64_t)image_.shape(1),
                  c = (int64_t)image_.shape(2);
    auto uv = in<double>(uv_, "uv", 2, 2);
    auto result = out<double>(out_, "out", 2, c);
    if (result.rows != uv.rows) throw nb::type_error("out must have one row per uv row");
    if (h == 0 || w == 0) throw nb::value_error("the image is empty");
    const int64_t n_samples = uv.rows;
    const int n_threads = max_threads();
    int64_t bad = 0;
    nb::gil_scoped_release release;
#pragma omp parallel for num_threads(n_threads) reduction(+ : bad)
    for (int th = 0; th < n_threads; ++th)
        bad += sample_rows(image, h, w, c, uv.data, method, wrap, result.data,
                           th * n_samples / n_threads, (th + 1) * n_samples / n_threads, n_samples);
    return bad;
}

}  // namespace

void bind_sampling(nb::module_ &m) {
    nb::enum_<Filter>(m, "Filter", "Texture filters (pvtexmap.names.METHODS, in this order).")
        .value("nearest", Filter::nearest)
        .value("bilinear", Filter::bilinear)
        .value("bicubic", Filter::bicubic);
    nb::enum_<Wrap>(m, "Wrap", "Texel wrap modes (pvtexmap.names.WRAPS, in this order).")
        .value("repeat", Wrap::repeat)
        .value("clamp", Wrap::clamp)
        .value("mirror", Wrap::mirror);
    m.def("sample_image", [](const In &image, const In &uv, Filter method, Wrap wrap, const Out &out) {
        if (is_dtype<uint8_t>(image)) return sample_image<uint8_t>(image, uv, method, wrap, out);
        if (is_dtype<uint16_t>(image)) return sample_image<uint16_t>(image, uv, method, wrap, out);
        if (is_dtype<float>(image)) return sample_image<float>(image, uv, method, wrap, out);
        if (is_dtype<double>(image)) return sample_image<double>(image, uv, method, wrap, out);
        throw nb::type_error("image must be uint8, uint16, float32 or float64");
    }, "image"_a, "uv"_a, "method"_a, "wrap"_a, "out"_a);
}

}  // namespace pvtexmap
