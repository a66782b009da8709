// Shared helpers of the compiled kernels: array views, dtype dispatch, threads.
//
// Every kernel is an implementation detail of one core function, which checks
// the values (shapes, ids, NaN) before or after the call as its docstring says.
// The kernels still check what they are handed (dtype, dimensions, columns,
// C order) and raise a TypeError naming the array, so a wrong call cannot read
// memory it does not own.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/pair.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#if defined(__GNUC__) || defined(__clang__)
// read, high temporal locality: a hint only, never a fault
#define PVTEXMAP_PREFETCH(address) __builtin_prefetch((address), 0, 3)
#else
#define PVTEXMAP_PREFETCH(address) ((void)0)
#endif

// The hot loops are built three times on x86-64 with GCC: for the baseline CPU, for
// x86-64-v3 (AVX2) and for x86-64-v4 (AVX-512), the one the CPU runs picked when the
// module loads. All give the same results: the vector code is elementwise and
// nothing is fused into FMAs.
#if defined(__x86_64__) && defined(__linux__) && defined(__GNUC__) && !defined(__clang__) && \
    __GNUC__ >= 11
#define PVTEXMAP_HOT \
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"), noinline))
#else
#define PVTEXMAP_HOT
#endif

// Helpers of the hot loops: inlined into each of their builds.
#if defined(__GNUC__) || defined(__clang__)
#define PVTEXMAP_INLINE inline __attribute__((always_inline))
#else
#define PVTEXMAP_INLINE inline
#endif

namespace nb = nanobind;

namespace pvtexmap {

using namespace nb::literals;

// Arrays as the kernels receive them: read-only inputs and writable outputs, any
// dtype (checked when viewed), on the CPU.
using In = nb::ndarray<nb::ro, nb::device::cpu>;
using Out = nb::ndarray<nb::device::cpu>;

// Texture filters; the names and order are pvtexmap.names.METHODS.
enum class Filter { nearest = 0, bilinear = 1, bicubic = 2 };
// Texel wrap modes; the names and order are pvtexmap.names.WRAPS.
enum class Wrap { repeat = 0, clamp = 1, mirror = 2 };

inline int max_threads() {
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

template <class T> const char *dtype_name() {
    if constexpr (std::is_same_v<T, float>) return "float32";
    else if constexpr (std::is_same_v<T, double>) return "float64";
    else if constexpr (std::is_same_v<T, int32_t>) return "int32";
    else if constexpr (std::is_same_v<T, int64_t>) return "int64";
    else if constexpr (std::is_same_v<T, uint8_t>) return "uint8";
    else if constexpr (std::is_same_v<T, uint16_t>) return "uint16";
    else if constexpr (std::is_same_v<T, uint32_t>) return "uint32";
    else if constexpr (std::is_same_v<T, bool>) return "bool";
    else return "?";
}

template <class A> bool has_dtype(const A &a, nb::dlpack::dtype d) { return a.dtype() == d; }

template <class T, class A> bool is_dtype(const A &a) { return a.dtype() == nb::dtype<T>(); }

// numpy stores bool as one byte; nanobind's dtype<bool>() says so.
template <class A> void check_layout(const A &a, const char *name, size_t ndim) {
    if (!a.is_valid())
        throw nb::type_error((std::string(name) + ": no array given").c_str());
    if (a.ndim() != ndim)
        throw nb::type_error((std::string(name) + " must have " + std::to_string(ndim) +
                              " dimension(s), got " + std::to_string(a.ndim())).c_str());
    for (size_t d = 0; d < ndim; ++d)
        if (a.shape(d) == 0) return;  // empty: numpy gives any strides, nothing is read
    int64_t expected = 1;
    for (size_t d = ndim; d-- > 0;) {
        if (a.shape(d) > 1 && a.stride(d) != expected)
            throw nb::type_error((std::string(name) + " must be C-contiguous").c_str());
        expected *= (int64_t)a.shape(d);
    }
}

// A C-contiguous array of rows: data, number of rows, columns per row.
template <class T> struct View {
    T *data = nullptr;
    int64_t rows = 0;
    int64_t cols = 1;
    T &operator()(int64_t i, int64_t j) const { return data[i * cols + j]; }
    T &operator[](int64_t i) const { return data[i]; }
    T *row(int64_t i) const { return data + i * cols; }
};

// View of ``a`` as dtype T with ``ndim`` dimensions; ``cols`` (> 0) requires that
// many entries per row (the product of the trailing dimensions).
template <class T, class A> View<T> view(const A &a, const char *name, size_t ndim, int64_t cols = 0) {
    check_layout(a, name, ndim);
    if (!is_dtype<T>(a))
        throw nb::type_error((std::string(name) + " must be " + dtype_name<T>()).c_str());
    View<T> v;
    v.data = (T *)a.data();
    v.rows = ndim == 0 ? 1 : (int64_t)a.shape(0);
    v.cols = 1;
    for (size_t d = 1; d < ndim; ++d) v.cols *= (int64_t)a.shape(d);
    if (cols > 0 && v.cols != cols)
        throw nb::type_error((std::string(name) + " must have " + std::to_string(cols) +
                              " entries per row").c_str());
    return v;
}

template <class T> View<const T> in(const In &a, const char *name, size_t ndim, int64_t cols = 0) {
    View<T> v = view<T>(a, name, ndim, cols);
    return {v.data, v.rows, v.cols};
}
template <class T> View<T> out(const Out &a, const char *name, size_t ndim, int64_t cols = 0) {
    return view<T>(a, name, ndim, cols);
}

// Dispatch on the dtype of an array: call f with a value of its C++ type.
template <class A, class F> decltype(auto) with_float(const A &a, const char *name, F &&f) {
    if (is_dtype<float>(a)) return f(float{});
    if (is_dtype<double>(a)) return f(double{});
    throw nb::type_error((std::string(name) + " must be float32 or float64").c_str());
}

template <class A, class F> decltype(auto) with_index(const A &a, const char *name, F &&f) {
    if (is_dtype<int32_t>(a)) return f(int32_t{});
    if (is_dtype<int64_t>(a)) return f(int64_t{});
    throw nb::type_error((std::string(name) + " must be int32 or int64").c_str());
}

// A new 1-D numpy array that owns ``values``.
template <class T> nb::ndarray<nb::numpy, T, nb::ndim<1>> to_numpy(std::vector<T> &&values) {
    auto *owned = new std::vector<T>(std::move(values));
    nb::capsule owner(owned, [](void *p) noexcept { delete static_cast<std::vector<T> *>(p); });
    return nb::ndarray<nb::numpy, T, nb::ndim<1>>(owned->data(), {owned->size()}, owner);
}

// ----------------------------------------------------------------------------
// Small vector math shared by several modules (float64 unless said otherwise)
// ----------------------------------------------------------------------------

struct Vec3 {
    double x, y, z;
};

// (x, y, z) / its length, or zeros for a zero vector.
inline Vec3 unit(double x, double y, double z) {
    double length = std::sqrt(x * x + y * y + z * z);
    if (length == 0.0) return {0.0, 0.0, 0.0};
    double inv = 1.0 / length;
    return {x * inv, y * inv, z * inv};
}

// atan(t) / t as a polynomial in t^2 on [0, tan(pi/8)]: a least-squares fit
// (numpy.polynomial.polynomial.polyfit, degree 5, 200001 samples) whose largest
// error in atan is 7e-10 rad, far below float32's resolution of u.
constexpr float kAtanC0 = (float)0.9999999995670633;
constexpr float kAtanC1 = (float)-0.33333313406969944;
constexpr float kAtanC2 = (float)0.1999852278232527;
constexpr float kAtanC3 = (float)-0.14245641680735235;
constexpr float kAtanC4 = (float)0.10614145604476663;
constexpr float kAtanC5 = (float)-0.06137790716506772;
constexpr double kPi = 3.141592653589793;
constexpr float kPiF = (float)kPi;
constexpr float kHalfPiF = (float)(kPi / 2);
constexpr float kQuarterPiF = (float)(kPi / 4);
constexpr float kTanPi8F = (float)0.41421356237309503;  // tan(pi / 8)

// atan2 for float32 as branch-free polynomial arithmetic (vectorizes; ~1 ulp).
PVTEXMAP_INLINE float atan2f_poly(float y, float x) {
    float ax = std::fabs(x);
    float ay = std::fabs(y);
    float hi = ax > ay ? ax : ay;
    float lo = ax < ay ? ax : ay;
    // a = lo / hi in [0, 1]; past tan(pi/8), atan(a) = pi/4 + atan(r) with
    // r = (a - 1) / (a + 1) = (lo - hi) / (lo + hi): one division either way
    bool reduce = lo > kTanPi8F * hi;
    float num = reduce ? lo - hi : lo;
    float den = reduce ? lo + hi : hi;
    float r = hi > 0.0f ? num / den : 0.0f;
    float z = r * r;
    float angle = (((((kAtanC5 * z + kAtanC4) * z + kAtanC3) * z + kAtanC2) * z + kAtanC1) * z +
                   kAtanC0) * r;
    angle += reduce ? kQuarterPiF : 0.0f;
    angle = ay > ax ? kHalfPiF - angle : angle;
    angle = x < 0.0f ? kPiF - angle : angle;
    return y < 0.0f ? -angle : angle;
}

}  // namespace pvtexmap
