"""The compiled kernels: built at install, checked arguments, one set of names, threads."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import _kernels, sample_texture, spherical_uv, tangent_frames
from pvtexmap.names import METHODS, WRAPS


def test_no_compiler_at_run_time(run_python):
    code = ("import sys, pyvista as pv\n"
            "pv.Sphere().texmap.spherical().texmap.tangents()\n"
            "print(sorted(m for m in ('numba', 'llvmlite') if m in sys.modules))")
    assert run_python(code) == "[]"


def test_the_sampler_enums_are_the_choice_tables():
    assert tuple(_kernels.Filter.__members__) == METHODS
    assert tuple(_kernels.Wrap.__members__) == WRAPS


def test_thread_count_follows_omp_num_threads(run_python):
    code = "from pvtexmap import _kernels; print(_kernels.num_threads(), _kernels.openmp)"
    threads, openmp = run_python(code, OMP_NUM_THREADS="1").split()
    assert threads == "1"
    if openmp == "True":
        assert run_python(code, OMP_NUM_THREADS="3").split()[0] == "3"


def test_one_thread_and_several_agree(on_one_and_two_threads):
    # the float64 kernels give the same bits on any number of threads; the float32 fast
    # pass of the tangents sums in another order, within float32 rounding
    one, two = on_one_and_two_threads(
        "import numpy as np, pyvista as pv\n"
        "from pvtexmap import sample_texture, tangent_frames\n"
        "m = pv.Sphere(theta_resolution=80, phi_resolution=60).texmap.spherical()\n"
        "f = tangent_frames(m.points, m.regular_faces, m.point_data['Normals'],\n"
        "                   m.active_texture_coordinates)\n"
        "img = np.random.default_rng(0).random((33, 47, 3))\n"
        "s = sample_texture(img, np.random.default_rng(1).uniform(-2, 3, (5000, 2)),\n"
        "                   method='bicubic')\n"
        "np.savez(OUT, t=f.tangents, w=f.handedness, s=s, uv=m.active_texture_coordinates)\n")
    np.testing.assert_array_equal(one["s"], two["s"])
    np.testing.assert_array_equal(one["uv"], two["uv"])
    np.testing.assert_array_equal(one["w"], two["w"])
    np.testing.assert_allclose(one["t"], two["t"], atol=1e-6)


def test_float32_and_float64_points_agree():
    mesh = pv.Sphere(theta_resolution=60, phi_resolution=40)
    points32 = mesh.points.astype(np.float32)
    points64 = points32.astype(np.float64)
    uv32, axis32 = spherical_uv(points32, center=(0, 0, 0))
    uv64, axis64 = spherical_uv(points64, center=(0, 0, 0))
    np.testing.assert_allclose(uv32, uv64, atol=2e-7)
    np.testing.assert_array_equal(axis32, axis64)
    mapped = mesh.texmap.spherical()
    normals, uv, faces = (mapped.point_data["Normals"], mapped.active_texture_coordinates,
                          mapped.regular_faces)
    f32 = tangent_frames(mapped.points.astype(np.float32), faces, normals, uv)
    f64 = tangent_frames(mapped.points.astype(np.float64), faces, normals.astype(np.float64),
                         uv.astype(np.float64))
    np.testing.assert_allclose(f32.tangents, f64.tangents, atol=1e-5)
    np.testing.assert_array_equal(f32.handedness, f64.handedness)


@pytest.mark.parametrize("dtype", [np.int8, np.uint32, np.float16])
def test_kernels_refuse_a_wrong_dtype_by_name(dtype):
    points = np.zeros((4, 3), dtype)
    with pytest.raises(TypeError, match="points must be float32 or float64"):
        _kernels.bounds(points)


def test_kernels_refuse_arrays_they_cannot_read_or_write():
    points = np.zeros((4, 6))[:, ::2]  # a strided view
    with pytest.raises(TypeError, match="points must be C-contiguous"):
        _kernels.bounds(points)
    with pytest.raises(TypeError, match="points must have 3 entries per row"):
        _kernels.bounds(np.zeros((4, 2)))
    out = np.zeros((3, 3))
    out.flags.writeable = False
    with pytest.raises(TypeError):  # a read-only output is not accepted
        _kernels.smooth_normals(np.zeros((3, 3)), np.array([[0, 1, 2]]), out)
    with pytest.raises(TypeError, match="out must have one row per point"):
        _kernels.smooth_normals(np.zeros((3, 3)), np.array([[0, 1, 2]]), np.zeros((2, 3)))


def test_the_bvh_kernels_check_ids_and_output_rows():
    points = np.eye(3)
    with pytest.raises(ValueError, match="outside the points"):
        _kernels.Bvh(points, np.array([[0, 1, 3]]))
    with pytest.raises(TypeError, match="one normal per point"):
        _kernels.Bvh(points, np.array([[0, 1, 2]]), np.zeros((2, 3)))
    tree = _kernels.Bvh(points, np.array([[0, 1, 2]]))
    short = _kernels.Hits(np.empty(1, np.int64), np.empty((1, 3)), np.empty(1))
    with pytest.raises(TypeError, match="one row per query"):
        _kernels.closest_hits(tree, np.zeros((2, 3)), np.inf, short)
    with pytest.raises(TypeError, match="one direction per origin"):
        _kernels.line_hits(tree, np.zeros((1, 3)), np.ones((2, 3)), -1.0, 1.0, short)


@pytest.mark.parametrize("dtype", [np.int32, np.int64])
def test_subset_faces_copies_the_connectivity_in_its_scan(dtype):
    tri = np.array([[0, 1, 2], [2, 1, 3], [3, 4, 5]], np.int64)
    mask = np.array([0, 0, 0, 1, 0, 0], bool)
    copy = np.full(9, -1, dtype)
    faces = _kernels.subset_faces(tri, mask, copy, 2)
    assert faces.tolist() == [1, 2]
    assert copy.tolist() == tri.ravel().tolist()
    assert _kernels.subset_faces(tri, mask, np.zeros(0, np.int32), 2).tolist() == [1, 2]
    with pytest.raises(TypeError, match="3 ids per triangle"):
        _kernels.subset_faces(tri, mask, np.zeros(8, dtype), 2)


def test_sampler_results_do_not_depend_on_the_cpu_build():
    # one bilinear sample worked by hand: the kernels compute in float64 without fused
    # multiply-adds, so every CPU (baseline, AVX2 or AVX-512 build) gives these bits
    image = np.array([[[10.0], [20.0]], [[30.0], [40.0]]])
    u, v = 0.3, 0.6
    x, y = u * 2 - 0.5, (1 - v) * 2 - 0.5  # texel coordinates: 0.1, 0.3
    expected = (1 - y) * ((1 - x) * 10.0 + x * 20.0) + y * ((1 - x) * 30.0 + x * 40.0)
    assert sample_texture(image, [[u, v]], wrap="clamp")[0, 0] == expected
