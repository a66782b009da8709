// pvtexmap._kernels: the compiled kernels, one source file per core module they serve.
#include "common.hpp"

namespace pvtexmap {
void bind_uv(nb::module_ &m);
void bind_seams(nb::module_ &m);
void bind_tangents(nb::module_ &m);
void bind_sampling(nb::module_ &m);
void bind_normalmap(nb::module_ &m);
void bind_meshdata(nb::module_ &m);
void bind_bvh(nb::module_ &m);
void bind_bake(nb::module_ &m);
void bind_topology(nb::module_ &m);
void bind_quality(nb::module_ &m);
void bind_atlas(nb::module_ &m);
void bind_flatten(nb::module_ &m);
void bind_memory(nb::module_ &m);
void bind_objfile(nb::module_ &m);
void bind_imagedata(nb::module_ &m);
}  // namespace pvtexmap

NB_MODULE(_kernels, m) {
    m.doc() = "Compiled kernels of pvtexmap (private: the core modules check every argument).";
    m.def("num_threads", &pvtexmap::max_threads,
          "The number of threads the kernels use (OMP_NUM_THREADS, else the cores; 1 without OpenMP).");
#ifdef _OPENMP
    m.attr("openmp") = true;
#else
    m.attr("openmp") = false;
#endif
    pvtexmap::bind_uv(m);
    pvtexmap::bind_seams(m);
    pvtexmap::bind_tangents(m);
    pvtexmap::bind_sampling(m);
    pvtexmap::bind_normalmap(m);
    pvtexmap::bind_meshdata(m);
    pvtexmap::bind_bvh(m);  // before bind_bake, whose baker takes a Bvh
    pvtexmap::bind_bake(m);
    pvtexmap::bind_topology(m);
    pvtexmap::bind_quality(m);
    pvtexmap::bind_atlas(m);
    pvtexmap::bind_flatten(m);
    pvtexmap::bind_memory(m);
    pvtexmap::bind_objfile(m);
    pvtexmap::bind_imagedata(m);
}
