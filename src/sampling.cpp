// Kernels of pvtexmap.sampling: a 1-D, 2-D or 3-D texture, (D, H, W, C) texels, filtered
// at texture coordinates of 1, 2 or 3 components.
//
// Texel centres sit where a GPU puts them (see pvtexmap.sampling): the coordinate in
// texels along u is s = u * W, texel i is centred on s = i + 0.5; row 0 of each slice
// is v = 1, slice 0 is w = 0 (its centre at w = 0.5 / D).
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

// Taps per axis of each filter.
template <Filter M> constexpr int kTaps = M == Filter::nearest ? 1 : M == Filter::bilinear ? 2 : 4;

// The one texel of an axis the coordinates do not reach (v of a 1-D texture, w of a
// 2-D one): index 0, weight 1 (a product with it is exact, so a 2-D image gives the
// same bits as a 2-D filter would).
constexpr Taps kOnly = {{0, 0, 0, 0}, {1.0, 0.0, 0.0, 0.0}};

// The texels of one texture: depth (slices), height (rows), width, channels.
template <class P> struct Texels {
    const P *data;
    int64_t d, h, w, c;
    PVTEXMAP_INLINE double operator()(int64_t z, int64_t y, int64_t x, int64_t k) const {
        return (double)data[((z * h + y) * w + x) * c + k];
    }
};

// Texture lookups at random coordinates wait on memory; fetching the texels of a
// later sample early overlaps those waits. Clamped; only a hint.
template <int K, class P>
PVTEXMAP_INLINE void prefetch_texels(const Texels<P> &t, const double *coords, Filter method) {
    for (int a = 0; a < K; ++a)
        if (!std::isfinite(coords[a])) return;
    int64_t col = (int64_t)std::min(std::max(coords[0] * t.w, 0.0), t.w - 1.0);
    int64_t row = K < 2 ? 0 : (int64_t)std::min(std::max((1.0 - coords[1]) * t.h, 0.0), t.h - 1.0);
    int64_t slice = K < 3 ? 0 : (int64_t)std::min(std::max(coords[2] * t.d, 0.0), t.d - 1.0);
    const P *base = t.data + (slice * t.h * t.w + col) * t.c;
    PVTEXMAP_PREFETCH(base + row * t.w * t.c);
    if (K >= 2 && method != Filter::nearest) {  // the filters reach a row up and down
        PVTEXMAP_PREFETCH(base + std::max<int64_t>(row - 1, 0) * t.w * t.c);
        PVTEXMAP_PREFETCH(base + std::min<int64_t>(row + 1, t.h - 1) * t.w * t.c);
    }
}

// One thread's share of sample_texels: the samples lo..hi of K-component coordinates,
// filtered by M. Returns how many are not finite.
template <int K, Filter M, class P>
PVTEXMAP_HOT int64_t sample_rows(Texels<P> t, const double *coords, Wrap wrap, double *result,
                                 int64_t lo, int64_t hi, int64_t n_samples) {
    constexpr int tx = kTaps<M>, ty = K >= 2 ? tx : 1, tz = K >= 3 ? tx : 1;
    int64_t bad = 0;
    for (int64_t n = lo; n < hi; ++n) {
        if (n + kPrefetchAhead < n_samples)
            prefetch_texels<K>(t, coords + K * (n + kPrefetchAhead), M);
        const double *at = coords + K * n;
        double *o = result + n * t.c;
        bool finite = true;
        for (int a = 0; a < K; ++a) finite = finite && std::isfinite(at[a]);
        if (!finite) {
            ++bad;
            for (int64_t k = 0; k < t.c; ++k) o[k] = 0.0;
            continue;
        }
        const Taps x = filter_taps(at[0] * t.w, t.w, M, wrap);
        const Taps y = K >= 2 ? filter_taps((1.0 - at[1]) * t.h, t.h, M, wrap) : kOnly;
        const Taps z = K >= 3 ? filter_taps(at[2] * t.d, t.d, M, wrap) : kOnly;
        for (int64_t k = 0; k < t.c; ++k) {
            double total = 0.0;
            for (int l = 0; l < tz; ++l) {
                double plane = 0.0;
                for (int j = 0; j < ty; ++j) {
                    double line = 0.0;
                    for (int i = 0; i < tx; ++i) line += x.weight[i] * t(z.index[l], y.index[j], x.index[i], k);
                    plane += y.weight[j] * line;
                }
                total += z.weight[l] * plane;
            }
            o[k] = total;
        }
    }
    return bad;
}

template <int K, Filter M, class P>
int64_t sample_threads(const Texels<P> &t, const double *coords, Wrap wrap, double *result,
                       int64_t n_samples) {
    const int n_threads = max_threads();
    int64_t bad = 0;
#pragma omp parallel for num_threads(n_threads) reduction(+ : bad)
    for (int th = 0; th < n_threads; ++th)
        bad += sample_rows<K, M>(t, coords, wrap, result, th * n_samples / n_threads,
                                 (th + 1) * n_samples / n_threads, n_samples);
    return bad;
}

template <int K, class P>
int64_t sample_filtered(const Texels<P> &t, const double *coords, Filter method, Wrap wrap,
                        double *result, int64_t n_samples) {
    if (method == Filter::nearest)
        return sample_threads<K, Filter::nearest>(t, coords, wrap, result, n_samples);
    if (method == Filter::bilinear)
        return sample_threads<K, Filter::bilinear>(t, coords, wrap, result, n_samples);
    return sample_threads<K, Filter::bicubic>(t, coords, wrap, result, n_samples);
}

// Serves sampling.sample_texture: out[n] = the (D, H, W, C) texels filtered at coords[n],
// math in float64. coords is (N, K) float64, K = 1 (u), 2 (u, v up) or 3 (u, v, w
// along the slices); a 1-D texture has D = H = 1, a 2-D one D = 1. out is (N, C)
// float64. Returns the number of rows of coords that are not finite (their out rows are
// left at 0).
template <class P>
int64_t sample_texels(const In &texels_, const In &coords_, Filter method, Wrap wrap,
                      const Out &out_) {
    check_layout(texels_, "texels", 4);
    if (!is_dtype<P>(texels_)) throw nb::type_error("texels have an unexpected dtype");
    const Texels<P> t{(const P *)texels_.data(), (int64_t)texels_.shape(0),
                      (int64_t)texels_.shape(1), (int64_t)texels_.shape(2),
                      (int64_t)texels_.shape(3)};
    check_layout(coords_, "coords", 2);
    const int64_t k = (int64_t)coords_.shape(1);
    if (k < 1 || k > 3) throw nb::type_error("coords must have 1, 2 or 3 columns");
    auto coords = in<double>(coords_, "coords", 2, k);
    auto result = out<double>(out_, "out", 2, t.c);
    if (result.rows != coords.rows) throw nb::type_error("out must have one row per coords row");
    if (t.d == 0 || t.h == 0 || t.w == 0) throw nb::value_error("the texture is empty");
    if ((k < 3 && t.d != 1) || (k < 2 && t.h != 1))
        throw nb::value_error("the texture has more dimensions than the coordinates");
    nb::gil_scoped_release release;
    if (k == 1) return sample_filtered<1>(t, coords.data, method, wrap, result.data, coords.rows);
    if (k == 2) return sample_filtered<2>(t, coords.data, method, wrap, result.data, coords.rows);
    return sample_filtered<3>(t, coords.data, method, wrap, result.data, coords.rows);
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
    m.def("sample_texels", [](const In &texels, const In &coords, Filter method, Wrap wrap,
                              const Out &out) {
        if (is_dtype<uint8_t>(texels)) return sample_texels<uint8_t>(texels, coords, method, wrap, out);
        if (is_dtype<uint16_t>(texels)) return sample_texels<uint16_t>(texels, coords, method, wrap, out);
        if (is_dtype<float>(texels)) return sample_texels<float>(texels, coords, method, wrap, out);
        if (is_dtype<double>(texels)) return sample_texels<double>(texels, coords, method, wrap, out);
        throw nb::type_error("texels must be uint8, uint16, float32 or float64");
    }, "texels"_a, "coords"_a, "method"_a, "wrap"_a, "out"_a);
}

}  // namespace pvtexmap
