"""UDIM tiles: bakes of one image per tile."""

import warnings

import numpy as np
import pytest
import pyvista as pv

from pvtexmap import ops

# the rays that miss the bumps at the poles
pytestmark = pytest.mark.filterwarnings("ignore::pvtexmap.bake.BakeWarning")

# a tile's image when its charts are baked alone, moved back to [0, 1)
SIZE = 48


@pytest.fixture(scope="module")
def tiled():
    """A sphere whose charts repack spreads over several UDIM tiles, and its smooth
    copy's bumpy twin to bake from."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = pv.Sphere(theta_resolution=24, phi_resolution=16).texmap.atlas()
    mesh = mesh.texmap.repack(size=SIZE, udim=True, texel_density=30.0)
    mesh.point_data["height"] = mesh.points[:, 1]
    fine = pv.Sphere(theta_resolution=120, phi_resolution=60)
    points = fine.points.copy()
    fine.points = points * (1 + 0.05 * np.sin(20 * points[:, 0])
                            * np.cos(16 * points[:, 1]))[:, None]
    del fine.point_data["Normals"]
    return mesh, fine


def _tiles_of(mesh):
    """The UDIM number of every triangle, from its centroid, and its own arithmetic."""
    uv = np.asarray(mesh.active_texture_coordinates, np.float64)[mesh.regular_faces]
    column, row = np.floor(uv.mean(axis=1)).astype(int).T
    return 1001 + column + 10 * row


def _part(mesh, number):
    """The triangles on tile ``number``, their texture coordinates moved back to [0, 1)."""
    part = mesh.extract_cells(np.flatnonzero(_tiles_of(mesh) == number))
    part = part.extract_surface(algorithm=None)
    tile = number - 1001
    tcoords = part.active_texture_coordinates
    tcoords -= np.array([tile % 10, tile // 10], tcoords.dtype)
    assert tcoords.min() >= 0 and tcoords.max() <= 1
    return part


def test_repacked_mesh_lies_on_several_tiles(tiled):
    mesh, _ = tiled
    numbers = sorted(set(_tiles_of(mesh).tolist()))
    assert len(numbers) >= 2 and numbers[0] == 1001


@pytest.mark.parametrize("bake, options", [
    ("bake_normal_map", {"high": "fine"}),
    ("bake_normal_map", {"high": "fine", "space": "object", "padding": "fill"}),
    ("bake", {"arrays": "height"}),
    ("bake_position", {"high": "mesh", "dtype": "float32"}),  # the whole mesh, not the part
    ("bake_curvature", {"high": "mesh", "dtype": "float32", "padding": "fill"}),
    ("bake_ids", {"high": "mesh", "array": "Chart Ids"}),
])
def test_each_tile_bakes_as_its_part_alone_moved_back(tiled, bake, options):
    mesh, fine = tiled
    options = {**options}
    if "high" in options:
        options["high"] = fine if options["high"] == "fine" else mesh
    tiles = getattr(ops, bake)(mesh, size=SIZE, udim=True, **options)
    assert sorted(tiles) == sorted(set(_tiles_of(mesh).tolist()))
    for number, baked in tiles.items():
        alone = getattr(ops, bake)(_part(mesh, number), size=SIZE, **options)
        assert baked.mask.shape == (SIZE, SIZE) and np.count_nonzero(baked.mask)
        assert np.array_equal(baked.mask, alone.mask)
        mine = baked.images if bake == "bake" else {0: baked.image}
        theirs = alone.images if bake == "bake" else {0: alone.image}
        for key in mine:
            assert mine[key].shape[:2] == (SIZE, SIZE)
            assert np.array_equal(mine[key], theirs[key]), (number, key)


@pytest.mark.parametrize("bake", ["bake_ao", "bake_thickness"])
def test_hemisphere_bakes_of_a_tile_differ_from_its_part_by_sampling_noise_only(tiled, bake):
    # the rays' shifts follow a texel's place among all the tiles' texels
    mesh, _ = tiled
    options = {"high": mesh, "samples": 16, "dtype": "float32"}
    tiles = getattr(ops, bake)(mesh, size=SIZE, udim=True, **options)
    for number, baked in tiles.items():
        alone = getattr(ops, bake)(_part(mesh, number), size=SIZE, **options)
        assert np.array_equal(baked.mask, alone.mask)
        difference = np.abs(baked.image - alone.image)[baked.mask > 0]
        assert difference.max() <= (2 / 16 if bake == "bake_ao" else 0.01)


def test_a_16_bit_height_map_shares_one_range_over_its_tiles(tiled):
    mesh, fine = tiled
    tiles = ops.bake_height(mesh, high=fine, size=SIZE, udim=True)
    floats = ops.bake_height(mesh, high=fine, size=SIZE, udim=True, dtype="float32")
    ranges = {baked.range for baked in tiles.values()}
    assert len(ranges) == 1
    lo, hi = ranges.pop()
    assert lo < 0 < hi
    step = (hi - lo) / 65535
    for number, baked in tiles.items():
        decoded = lo + baked.image / 65535 * (hi - lo)
        assert np.abs(decoded - floats[number].image).max() <= step


def test_udim_off_the_tiles_is_refused(tiled):
    mesh, _ = tiled
    moved = mesh.copy()
    moved.active_texture_coordinates[:, 0] -= 1.0
    with pytest.raises(ValueError, match="off the UDIM tiles.*repack\\(udim=True\\)"):
        ops.bake_position(moved, size=16, udim=True)
    # one tile: the dict of one
    single = pv.Plane().triangulate().texmap.planar()
    baked = ops.bake_position(single, size=16, udim=True)
    assert list(baked) == [1001]
    assert np.array_equal(baked[1001].image, ops.bake_position(single, size=16).image)


def test_the_accessor_bakes_tiles_too(tiled):
    mesh, _ = tiled
    tiles = mesh.texmap.bake_position(size=SIZE, udim=True, dtype="float32")
    direct = ops.bake_position(mesh, size=SIZE, udim=True, dtype="float32")
    assert sorted(tiles) == sorted(direct)
    assert all(np.array_equal(tiles[n].image, direct[n].image) for n in tiles)
