"""The memory cache behind pvtexmap's large arrays: reuse, never while in use, limits."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
import pyvista as pv
from hypothesis import given, settings
from hypothesis import strategies as st
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkFiltersTexture import vtkTextureMapToSphere

import pvtexmap
from pvtexmap.memory import empty

MIB = 2**20


def address(array):
    return array.__array_interface__["data"][0]


@pytest.fixture
def cache():
    """A cache with the default limit and nothing held, restored afterwards."""
    limit = pvtexmap.memory_cache().limit
    pvtexmap.memory_cache(0)
    pvtexmap.memory_cache(512 * MIB)
    yield
    pvtexmap.memory_cache(0)
    pvtexmap.memory_cache(limit)


def test_small_arrays_are_numpys_own_and_large_ones_are_on_a_block(cache):
    small = empty((100, 3), np.float32)
    assert small.base is None and small.shape == (100, 3) and small.dtype == np.float32
    large = empty((MIB, 3), np.float64)
    assert large.shape == (MIB, 3) and large.dtype == np.float64 and large.flags.c_contiguous
    assert large.base is not None
    assert pvtexmap.memory_cache().in_use >= large.nbytes
    assert address(large) % (2 * MIB) == 0  # whole huge pages


def test_a_freed_block_is_reused_by_the_next_request_of_its_size(cache):
    first = empty(8 * MIB, np.uint8)
    at, nbytes = address(first), first.nbytes
    del first
    assert pvtexmap.memory_cache().held == nbytes
    assert address(empty((MIB, 2), np.float32)) == at  # same bytes, other shape
    assert address(empty(7 * MIB, np.uint8)) == at  # a smaller request within a quarter
    assert address(empty(4 * MIB, np.uint8)) != at  # half the size: a block of its own
    assert address(empty(12 * MIB, np.uint8)) != at  # larger than the block


def test_a_block_is_never_handed_out_while_an_array_uses_it(cache):
    block = empty(MIB, np.float64)
    block[:] = 7.0
    view = block[10:20]
    vtk_array = numpy_to_vtk(block[:500], deep=False)
    del block
    others = [empty(MIB, np.float64) for _ in range(3)]
    for other in others:
        other[:] = -1.0
    assert (view == 7.0).all()
    assert (vtk_to_numpy(vtk_array) == 7.0).all()
    assert pvtexmap.memory_cache().held == 0


def test_the_limit_frees_the_oldest_blocks_and_zero_holds_none(cache):
    blocks = [empty(4 * MIB, np.uint8) for _ in range(3)]
    assert pvtexmap.memory_cache(8 * MIB).limit == 8 * MIB
    del blocks
    state = pvtexmap.memory_cache()
    assert state.held == 8 * MIB and state.in_use == 0
    assert pvtexmap.memory_cache(0).held == 0
    block = empty(4 * MIB, np.uint8)
    del block
    assert pvtexmap.memory_cache().held == 0


@pytest.mark.parametrize("limit, error", [(-1, ValueError), (1.5, TypeError), ("1", TypeError)])
def test_a_bad_limit_is_refused(limit, error):
    with pytest.raises(error, match="limit"):
        pvtexmap.memory_cache(limit)


def test_tracemalloc_sees_arrays_on_blocks(cache):
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        block = empty(5 * MIB, np.uint8)
        assert tracemalloc.get_traced_memory()[0] - before >= 5 * MIB
        del block
        assert tracemalloc.get_traced_memory()[0] - before < MIB
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("value, limit", [("0", 0), ("64", 64 * MIB), ("2.5", int(2.5 * MIB))])
def test_the_environment_sets_the_limit(run_python, value, limit):
    code = "import pvtexmap; print(pvtexmap.memory_cache().limit)"
    assert run_python(code, PVTEXMAP_MEMORY_CACHE=value) == str(limit)


def test_a_bad_environment_value_warns_and_keeps_the_default(run_python):
    code = ("import warnings; warnings.simplefilter('error')\n"
            "try:\n    import pvtexmap\nexcept UserWarning as w:\n    print(w)")
    assert "PVTEXMAP_MEMORY_CACHE='lots' is not a size in MiB" in run_python(
        code, PVTEXMAP_MEMORY_CACHE="lots")
    code = "import pvtexmap; print(pvtexmap.memory_cache().limit)"
    for value in ("-3", "inf", "nan", "1e13"):
        assert run_python(code, PVTEXMAP_MEMORY_CACHE=value) == str(512 * MIB), value


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.booleans(), st.integers(1, 12)), min_size=1, max_size=25))
def test_live_arrays_never_share_memory_and_the_cache_keeps_its_limit(steps):
    limit = pvtexmap.memory_cache().limit
    pvtexmap.memory_cache(16 * MIB)
    live = []
    try:
        for k, (allocate, mib) in enumerate(steps):
            if allocate or not live:
                array = empty(mib * MIB, np.uint8)
                array[[0, -1]] = k % 256
                live.append((array, k % 256))
            else:
                live.pop(mib % len(live))
            spans = sorted((address(a), address(a) + a.nbytes) for a, _ in live)
            assert all(end <= start for (_, end), (start, _) in zip(spans, spans[1:]))
            assert all(a[0] == mark and a[-1] == mark for a, mark in live)
            assert pvtexmap.memory_cache().held <= 16 * MIB
    finally:
        live.clear()
        pvtexmap.memory_cache(0)
        pvtexmap.memory_cache(limit)


def test_a_second_split_leaves_the_first_output_as_it_was(cache):
    # the mirrored UVs of VTK's sphere mapping split points; each output is on blocks
    alg = vtkTextureMapToSphere()
    alg.SetInputData(pv.Sphere(theta_resolution=600, phi_resolution=600))
    alg.Update()
    mesh = pv.wrap(alg.GetOutput())
    first = mesh.texmap.tangents()
    kept = {name: first.point_data[name].copy() for name in first.point_data.keys()}
    kept_points, kept_faces = first.points.copy(), first.regular_faces.copy()
    assert first.n_points > mesh.n_points
    for _ in range(2):
        second = mesh.texmap.tangents()
        del second
    assert pvtexmap.memory_cache().held > 0
    np.testing.assert_array_equal(first.points, kept_points)
    np.testing.assert_array_equal(first.regular_faces, kept_faces)
    for name, values in kept.items():
        np.testing.assert_array_equal(first.point_data[name], values)
    # and the cache changes no result
    pvtexmap.memory_cache(0)
    third = mesh.texmap.tangents()
    np.testing.assert_array_equal(third.points, kept_points)
    for name, values in kept.items():
        np.testing.assert_array_equal(third.point_data[name], values)
