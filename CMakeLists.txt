cmake_minimum_required(VERSION 3.18...3.31)
project(${SKBUILD_PROJECT_NAME} LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(nanobind CONFIG REQUIRED)
# Eigen (header-only, MPL-2) for the sparse solvers of src/flatten.cpp and src/normalmap.cpp:
# the cmeel-eigen build requirement puts it under <site-packages>/cmeel.prefix; an Eigen
# found elsewhere (CMAKE_PREFIX_PATH, a system package) is used as it is.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
    "import os, sys; print(next((p for p in (os.path.join(s, 'cmeel.prefix') for s in sys.path) if os.path.isdir(os.path.join(p, 'share', 'eigen3'))), ''))"
  OUTPUT_VARIABLE PVTEXMAP_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(Eigen3 3.3 CONFIG REQUIRED HINTS "${PVTEXMAP_CMEEL_PREFIX}")

# One private extension, one source file per core module it serves.
nanobind_add_module(_kernels NB_STATIC NOMINSIZE
  src/module.cpp
  src/uv.cpp
  src/seams.cpp
  src/tangents.cpp
  src/sampling.cpp
  src/normalmap.cpp
  src/meshdata.cpp
  src/bvh.cpp
  src/bake.cpp
  src/topology.cpp
  src/quality.cpp
  src/atlas.cpp
  src/flatten.cpp
  src/memory.cpp
  src/objfile.cpp
  src/imagedata.cpp
  src/trace.c)

# imported, so its headers are system headers: -Wall -Wextra judge pvtexmap's code only
target_link_libraries(_kernels PRIVATE Eigen3::Eigen)

# OpenMP where the compiler has it (the thread count follows OMP_NUM_THREADS); a
# serial build otherwise, which gives the same results.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(_kernels PRIVATE OpenMP::OpenMP_CXX)
else()
  message(STATUS "pvtexmap: no OpenMP, the kernels run on one thread")
endif()

# No contraction into fused multiply-adds: results are the same on every machine
# (and bit for bit what the float64 paths computed before). No errno from sqrt.
# The kernels build without a warning of -Wall -Wextra; CI turns them into errors
# (-C cmake.define.PVTEXMAP_WERROR=ON) so none comes back, while an install never
# fails on a warning a newer compiler adds.
option(PVTEXMAP_WERROR "Treat the kernels' compiler warnings as errors" OFF)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(_kernels PRIVATE -O3 -ffp-contract=off -fno-math-errno -fno-trapping-math
                         -Wall -Wextra $<$<BOOL:${PVTEXMAP_WERROR}>:-Werror>)
elseif(MSVC)
  target_compile_options(_kernels PRIVATE /O2 /fp:precise)
endif()

install(TARGETS _kernels LIBRARY DESTINATION pvtexmap)
