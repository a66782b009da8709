// Kernels of pvtexmap.topology: connected components of a graph given as pairs.
#include "common.hpp"

namespace pvtexmap {
namespace {

// Root of i, halving the path on the way (parent[i] <= i always, so roots are the
// smallest member of their set).
PVTEXMAP_INLINE int64_t find_root(int64_t *parent, int64_t i) {
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

// Serves topology.components: labels[i] in 0..k-1 for the n = len(labels) nodes joined
// by the pairs (a[j], b[j]), numbered in the order of their smallest member; returns k,
// or -1 when a pair names a node outside 0..n-1. Union-find is sequential by nature
// (and near linear): one thread.
template <class I> int64_t components(const In &a_, const In &b_, const Out &labels_) {
    auto a = in<I>(a_, "a", 1);
    auto b = in<I>(b_, "b", 1);
    auto labels = out<int64_t>(labels_, "labels", 1);
    if (a.rows != b.rows) throw nb::type_error("components: a and b must have one entry per pair");
    const int64_t n = labels.rows;
    int64_t *parent = labels.data;
    nb::gil_scoped_release release;
    for (int64_t i = 0; i < n; ++i) parent[i] = i;
    for (int64_t j = 0; j < a.rows; ++j) {
        const uint64_t p = (uint64_t)a[j], q = (uint64_t)b[j];  // negative ids become huge
        if (p >= (uint64_t)n || q >= (uint64_t)n) return -1;
        int64_t rp = find_root(parent, (int64_t)p), rq = find_root(parent, (int64_t)q);
        if (rp < rq) parent[rq] = rp;
        else if (rq < rp) parent[rp] = rq;
    }
    // a root is smaller than its members, so one pass in order numbers the sets
    int64_t count = 0;
    for (int64_t i = 0; i < n; ++i)
        parent[i] = parent[i] == i ? count++ : parent[parent[i]];
    return count;
}

}  // namespace

void bind_topology(nb::module_ &m) {
    m.def("components", [](const In &a, const In &b, const Out &labels) {
        return with_index(a, "a", [&](auto i) { return components<decltype(i)>(a, b, labels); });
    }, "a"_a, "b"_a, "labels"_a);
}

}  // namespace pvtexmap
