/* tracemalloc for pvtexmap.memory's cached blocks, in C: Python 3.11's tracemalloc.h
   declares PyTraceMalloc_Track without C linkage for C++. Arrays on a cached block
   are traced in numpy's domain for array data, as numpy's own are. */
#include <Python.h>

#define PVTEXMAP_TRACE_DOMAIN 389047

void pvtexmap_trace(void *block, size_t nbytes) {
    PyTraceMalloc_Track(PVTEXMAP_TRACE_DOMAIN, (uintptr_t)block, nbytes);
}

void pvtexmap_untrace(void *block) {
    PyTraceMalloc_Untrack(PVTEXMAP_TRACE_DOMAIN, (uintptr_t)block);
}
