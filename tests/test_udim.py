"""UDIM tiles: bakes of one image per tile."""

import warnings

import numpy as np
import pytest
import pyvista as pv

import pvtexmap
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


# ---------------------------------------------------------------------------
# Images on UDIM tiles in files: OBJ + MTL and USD name them with <UDIM>
# ---------------------------------------------------------------------------

from pvtexmap.meshdata import joined  # noqa: E402
from pvtexmap.textured import Material, UdimTiles  # noqa: E402


@pytest.fixture
def two_tiles():
    """Two squares, on tiles 1001 and 1002, and a material whose images are on both."""
    a = pv.Plane(i_resolution=2, j_resolution=2).triangulate().texmap.planar()
    b = pv.Plane(center=(2, 0, 0), i_resolution=2, j_resolution=2).triangulate().texmap.planar()
    b.active_texture_coordinates[:, 0] += 1
    mesh = pv.wrap(joined([a, b]))
    rng = np.random.default_rng(3)

    def tiles(channels):
        return {n: rng.integers(0, 255, (8, 8, channels), dtype=np.uint8) for n in (1001, 1002)}

    return mesh, Material("tiled", texture=tiles(3), normal_map=tiles(3),
                          metallic_roughness=tiles(3), emissive=tiles(3))


@pytest.mark.parametrize("suffix", [".obj", ".usda", ".usdz"])
def test_images_on_tiles_round_trip(tmp_path, two_tiles, suffix):
    if suffix != ".obj":
        pytest.importorskip("pxr")
    mesh, material = two_tiles
    assert isinstance(material.texture, UdimTiles)  # the dict became tiles
    files = pvtexmap.save((mesh, [material]), tmp_path / f"t{suffix}")
    if suffix != ".usdz":
        assert {f.name for f in files if f.suffix == ".png"} >= {
            f"t_tiled_{stem}.{n}.png" for stem in ("color", "normal") for n in (1001, 1002)}
    back, (read,) = pvtexmap.read(files[0])
    uv = back.active_texture_coordinates
    assert uv[:, 0].max() == pytest.approx(2.0)  # u on tile 1002 kept as it is
    for field in ("texture", "normal_map", "emissive", "metallic_roughness"):
        tiles = getattr(read, field)
        assert isinstance(tiles, UdimTiles) and list(tiles) == [1001, 1002], field
        for number in (1001, 1002):
            mine = getattr(material, field)[number]
            if field == "metallic_roughness":  # roughness green, metallic blue
                assert np.array_equal(tiles[number][..., 1:], mine[..., 1:])
            else:
                assert np.array_equal(tiles[number], mine), (field, number)


def test_the_files_name_tiles_as_blender_and_usd_do(tmp_path, two_tiles):
    mesh, material = two_tiles
    pvtexmap.save((mesh, [material]), tmp_path / "t.obj")
    mtl = (tmp_path / "t.mtl").read_text()
    assert "map_Kd t_tiled_color.<UDIM>.png\n" in mtl
    assert "norm t_tiled_normal.<UDIM>.png\n" in mtl
    pytest.importorskip("pxr")
    pvtexmap.save((mesh, [material]), tmp_path / "t.usda")
    usda = (tmp_path / "t.usda").read_text()
    assert "asset inputs:file = @./t_tiled_color.<UDIM>.png@" in usda


def test_an_mtl_of_another_tool_reads_its_tiles_and_only_inside_its_folder(tmp_path, two_tiles):
    mesh, _ = two_tiles
    folder = tmp_path / "model"
    folder.mkdir()
    red = np.zeros((4, 4, 3), np.uint8)
    red[..., 0] = 255
    mesh.texmap.save(folder / "m.obj", texture=red)
    from pvtexmap.imagedata import write_image

    write_image(red, folder / "skin.1001.png")
    write_image(red[..., ::-1].copy(), folder / "skin.1003.png")  # tiles may skip numbers
    write_image(red, tmp_path / "outside.1002.png")
    mtl = folder / "m.mtl"
    mtl.write_text("newmtl material\nKd 1 1 1\nmap_Kd skin.<UDIM>.png\n")
    _, (read,) = pvtexmap.read(folder / "m.obj")
    assert list(read.texture) == [1001, 1003]
    assert read.texture[1001][0, 0].tolist() == [255, 0, 0]
    assert read.texture[1003][0, 0].tolist() == [0, 0, 255]
    mtl.write_text("newmtl material\nKd 1 1 1\nmap_Kd ../outside.<UDIM>.png\n")
    with pytest.warns(UserWarning, match="no tile files"):
        _, (read,) = pvtexmap.read(folder / "m.obj")
    assert read.texture is None


@pytest.mark.parametrize("suffix", [".glb", ".gltf", ".ply"])
def test_formats_without_tiles_refuse_them_naming_the_way_out(tmp_path, two_tiles, suffix):
    mesh, material = two_tiles
    with pytest.raises(ValueError, match=f"{suffix} has no UDIM tiles.*repack\\(\\) without "
                                         "udim.*bake again"):
        pvtexmap.save((mesh, [material]), tmp_path / f"t{suffix}")
    assert not list(tmp_path.iterdir())


def test_a_udim_bake_saves_as_tiles(tmp_path, two_tiles):
    mesh, _ = two_tiles
    baked = ops.bake_normal_map(mesh, high=mesh, size=8, udim=True)
    assert list(baked) == [1001, 1002]
    mesh.texmap.save(tmp_path / "n.obj", normal_map={n: b.image for n, b in baked.items()})
    _, (read,) = pvtexmap.read(tmp_path / "n.obj")
    assert all(np.array_equal(read.normal_map[n], baked[n].image) for n in baked)


def test_udim_tiles_refuse_numbers_off_the_tiles():
    image = np.zeros((2, 2, 3), np.uint8)
    with pytest.raises(ValueError, match="material 'bad' texture: UDIM tiles are numbered "
                                         "1001 to 1100, got 1101"):
        Material("bad", texture={1101: image})
    with pytest.raises(ValueError, match="at least one tile"):
        UdimTiles({})


def test_a_dict_that_is_no_tiles_is_refused_naming_the_material(tmp_path, two_tiles):
    mesh, _ = two_tiles
    material = Material("bad")
    material.occlusion = {"a": np.zeros((2, 2, 3), np.uint8)}  # set after the checks
    with pytest.raises(ValueError, match="bad occlusion: UDIM tiles are numbered"):
        mesh.texmap.save(tmp_path / "m.obj", materials=[material])
    assert list(tmp_path.iterdir()) == []


def test_the_command_line_writes_a_png_per_tile(tmp_path, tiled):
    from pvtexmap.cli import main
    from pvtexmap.imagedata import read_image

    mesh, _ = tiled
    mesh.save(tmp_path / "tiled.vtp")
    main(["bake", "position", str(tmp_path / "tiled.vtp"), str(tmp_path / "position.png"),
          "--size", str(SIZE), "--udim", "--quiet"])
    tiles = ops.bake_position(mesh, size=SIZE, udim=True)
    assert sorted(p.name for p in tmp_path.glob("position*.png")) == [
        f"position.{n}.png" for n in tiles]
    for number, baked in tiles.items():
        assert np.array_equal(read_image(tmp_path / f"position.{number}.png"), baked.image)
