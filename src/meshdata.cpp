// Kernels of pvtexmap.meshdata (the data boundary): cell-size checks, cell offsets
// and point ids.
#include "common.hpp"

namespace pvtexmap {
namespace {

// Serves meshdata.Surface: whether every cell of a VTK offsets array has ``size`` points.
template <class I> bool uniform_cells(const In &offsets_, int64_t size) {
    auto offsets = in<I>(offsets_, "offsets", 1);
    int64_t odd = 0;
    nb::gil_scoped_release release;
#pragma omp parallel for reduction(+ : odd)
    for (int64_t i = 0; i < offsets.rows - 1; ++i) odd += offsets[i + 1] - offsets[i] != size;
    return odd == 0;
}

// Serves meshdata.Surface.output: out[i] = i * step (cell offsets, point ids), on
// every core.
template <class I> void fill_range(const Out &out_, int64_t step) {
    auto o = out<I>(out_, "out", 1);
    nb::gil_scoped_release release;
#pragma omp parallel for
    for (int64_t i = 0; i < o.rows; ++i) o[i] = (I)(i * step);
}

}  // namespace

void bind_meshdata(nb::module_ &m) {
    m.def("uniform_cells", [](const In &offsets, int64_t size) {
        return with_index(offsets, "offsets", [&](auto i) { return uniform_cells<decltype(i)>(offsets, size); });
    }, "offsets"_a, "size"_a);
    m.def("fill_range", [](const Out &out, int64_t step) {
        with_index(out, "out", [&](auto i) { fill_range<decltype(i)>(out, step); });
    }, "out"_a, "step"_a);
}

}  // namespace pvtexmap
