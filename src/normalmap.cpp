// Kernels of pvtexmap.normalmap: tangent-space normals moved to object space.
#include "common.hpp"

namespace pvtexmap {
namespace {

// Serves normalmap.perturb_normals: out[i] = normalize(T x + B y + N z) for the (N, 3)
// frames, float64 math. (x, y, z) is ts_normals[i] with x and y scaled by ``strength``
// and renormalized; T, B and N are normalized first (zero vectors drop out). Where the
// sum is the zero vector the unit geometric normal is kept. The frame arrays share
// dtype F, the tangent-space normals are float64, out is float32 or float64.
template <class F, class O>
void perturb_normals(const In &normals_, const In &tangents_, const In &bitangents_,
                     const In &ts_, double strength, const Out &out_) {
    auto normals = in<F>(normals_, "normals", 2, 3);
    auto tangents = in<F>(tangents_, "tangents", 2, 3);
    auto bitangents = in<F>(bitangents_, "bitangents", 2, 3);
    auto ts = in<double>(ts_, "ts_normals", 2, 3);
    auto result = out<O>(out_, "out", 2, 3);
    const int64_t n = normals.rows;
    if (tangents.rows != n || bitangents.rows != n || ts.rows != n || result.rows != n)
        throw nb::type_error("perturb_normals: every array needs one row per normal");
    nb::gil_scoped_release release;
#pragma omp parallel for
    for (int64_t p = 0; p < n; ++p) {
        Vec3 s = unit(ts(p, 0) * strength, ts(p, 1) * strength, ts(p, 2));
        Vec3 t = unit(tangents(p, 0), tangents(p, 1), tangents(p, 2));
        Vec3 b = unit(bitangents(p, 0), bitangents(p, 1), bitangents(p, 2));
        Vec3 g = unit(normals(p, 0), normals(p, 1), normals(p, 2));
        Vec3 r = unit(t.x * s.x + b.x * s.y + g.x * s.z, t.y * s.x + b.y * s.y + g.y * s.z,
                      t.z * s.x + b.z * s.y + g.z * s.z);
        if (r.x == 0.0 && r.y == 0.0 && r.z == 0.0) r = g;
        result(p, 0) = (O)r.x;
        result(p, 1) = (O)r.y;
        result(p, 2) = (O)r.z;
    }
}

}  // namespace

void bind_normalmap(nb::module_ &m) {
    m.def("perturb_normals", [](const In &normals, const In &tangents, const In &bitangents,
                                const In &ts, double strength, const Out &out) {
        with_float(normals, "normals", [&](auto f) {
            with_float(out, "out", [&](auto o) {
                perturb_normals<decltype(f), decltype(o)>(normals, tangents, bitangents, ts,
                                                          strength, out);
            });
        });
    }, "normals"_a, "tangents"_a, "bitangents"_a, "ts_normals"_a, "strength"_a, "out"_a);
}

}  // namespace pvtexmap
