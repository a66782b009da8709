"""Several meshes sharing one atlas: baked into one image, saved with one material."""

import json
import warnings

import numpy as np
import pytest
import pyvista as pv

import pvtexmap
from pvtexmap import ops
from pvtexmap.meshdata import joined
from pvtexmap.names import TEXEL_COVERED
from pvtexmap.textured import Material

# the poles of the coarse sphere lie inside the bumpy one by more than the rays look
pytestmark = pytest.mark.filterwarnings("ignore::pvtexmap.bake.BakeWarning")


@pytest.fixture(scope="module")
def halves():
    """A mapped sphere, and its two halves (x > 0 and the rest) as meshes of their own."""
    whole = pv.Sphere(theta_resolution=24, phi_resolution=12).texmap.spherical()
    centres = whole.cell_centers().points
    parts = [whole.extract_cells(np.flatnonzero(keep)).extract_surface(algorithm=None)
             for keep in (centres[:, 0] > 0, centres[:, 0] <= 0)]
    assert all(p.n_cells == whole.n_cells // 2 for p in parts)
    return whole, parts


@pytest.fixture(scope="module")
def bumpy():
    """A detailed surface near the sphere: bumps along the normals (its normals the
    smooth ones the bakes compute)."""
    fine = pv.Sphere(theta_resolution=120, phi_resolution=60)
    points = fine.points.copy()
    fine.points = points * (1 + 0.06 * np.sin(20 * points[:, 0])
                            * np.cos(16 * points[:, 1]))[:, None]
    del fine.point_data["Normals"]
    return fine


def _same(a, b):
    """Bakes equal texel for texel, masks included."""
    assert np.array_equal(a.mask, b.mask)
    images = (a.images, b.images) if hasattr(a, "images") else ({0: a.image}, {0: b.image})
    for key in images[0]:
        assert np.array_equal(images[0][key], images[1][key])


@pytest.mark.parametrize("space", ["tangent", "object"])
def test_halves_as_a_list_bake_the_whole_spheres_normal_map(halves, bumpy, space):
    whole, parts = halves
    one = ops.bake_normal_map(whole, high=bumpy, size=64, space=space)
    assert (one.mask & TEXEL_COVERED).any() and np.ptp(one.image[one.mask > 0], axis=0).min() > 20
    _same(one, ops.bake_normal_map(parts, high=bumpy, size=64, space=space))
    _same(one, ops.bake_normal_map(pv.MultiBlock(parts), high=bumpy, size=64, space=space))
    # one half alone bakes its own texels only
    alone = ops.bake_normal_map(parts[0], high=bumpy, size=64, space=space)
    assert 0 < np.count_nonzero(alone.mask) < np.count_nonzero(one.mask)


@pytest.mark.parametrize("bake, options", [
    ("bake_ao", {"samples": 8}),  # the list occludes itself as the whole sphere does
    ("bake_thickness", {"samples": 8}),
    ("bake_position", {}),
    ("bake_curvature", {}),
    ("bake_height", {"high": "bumpy"}),
    ("bake_ids", {"array": "Half"}),
])
def test_every_map_bake_takes_the_list(halves, bumpy, bake, options):
    whole, parts = halves
    if options.get("high") == "bumpy":
        options = {**options, "high": bumpy}
    if bake == "bake_ids":  # a cell array both have, numbered as the whole one is
        whole = whole.copy()
        whole.cell_data["Half"] = (whole.cell_centers().points[:, 0] > 0).astype(np.int32)
        parts = [p.copy() for p in parts]
        for k, p in enumerate(parts):
            p.cell_data["Half"] = np.full(p.n_cells, 1 - k, np.int32)
    one = getattr(ops, bake)(whole, size=48, **options)
    _same(one, getattr(ops, bake)(parts, size=48, **options))


def test_arrays_and_texture_transfer_take_the_list(halves):
    whole, parts = halves
    whole = whole.copy()
    whole.point_data["height"] = whole.points[:, 1]
    parts = [p.copy() for p in parts]
    for p in parts:
        p.point_data["height"] = p.points[:, 1]
    _same(ops.bake(whole, arrays="height", size=48), ops.bake(parts, arrays="height", size=48))
    texture = np.random.default_rng(1).integers(0, 255, (32, 32, 3), dtype=np.uint8)
    source = whole.texmap.planar()
    _same(ops.transfer_texture(whole, source=source, texture=texture, size=48),
          ops.transfer_texture(parts, source=source, texture=texture, size=48))


def test_an_atlas_of_two_meshes_bakes_each_ones_charts_in_one_image():
    meshes = [pv.Sphere(radius=0.5), pv.Cube(center=(2, 0, 0)).triangulate().subdivide(2)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mapped = pvtexmap.atlas_many(meshes, size=64)
    both = ops.bake_position(mapped, size=64, dtype="float32")
    each = [ops.bake_position(m, size=64, dtype="float32") for m in mapped]
    covered = [(e.mask & TEXEL_COVERED) > 0 for e in each]
    assert covered[0].any() and covered[1].any() and not (covered[0] & covered[1]).any()
    for e, mine in zip(each, covered):
        assert np.array_equal(both.image[mine], e.image[mine])
    assert (both.image[covered[0]][:, 0] < 1).all() and (both.image[covered[1]][:, 0] > 1).all()


def test_joined_refuses_what_it_cannot_join(halves):
    whole, parts = halves
    assert joined(whole) is whole
    other = parts[1].texmap.planar(name="other")
    with pytest.raises(ValueError, match="active texture coordinates differ"):
        ops.bake_position([parts[0], other], size=16)
    with pytest.raises(TypeError, match="mesh 1 of the list.*extract_surface"):
        ops.bake_position([parts[0], pv.ImageData(dimensions=(2, 2, 2))], size=16)
    with pytest.raises(ValueError, match="no meshes given"):
        ops.bake_position([], size=16)
    before = [p.copy() for p in parts]
    ops.bake_position(parts, size=16)
    assert all(p == b for p, b in zip(parts, before))


@pytest.mark.parametrize("suffix", [".gltf", ".obj", ".usda"])
def test_saving_the_list_writes_one_material_shared_by_its_parts(tmp_path, suffix):
    if suffix == ".usda":
        pytest.importorskip("pxr")
    meshes = [pv.Sphere(radius=0.5), pv.Cube(center=(2, 0, 0)).triangulate()]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mapped = pvtexmap.atlas_many(pv.MultiBlock(meshes), size=32)
    image = np.random.default_rng(2).integers(0, 255, (32, 32, 3), dtype=np.uint8)
    files = pvtexmap.save((mapped, [Material("shared", texture=image)]), tmp_path / f"s{suffix}")
    assert len([f for f in files if f.suffix == ".png"]) == 1  # one image for both
    mesh, materials = pvtexmap.read(files[0])
    assert mesh.n_cells == sum(m.n_cells for m in meshes)
    assert {m.name for m in materials} == {"shared"}
    assert all(np.array_equal(m.texture, image) for m in materials)
    if suffix == ".gltf":
        document = json.loads(files[0].read_text())
        assert len(document["materials"]) == 1
        assert [p["material"] for p in document["meshes"][0]["primitives"]] == [0, 0]
        # each mesh its own primitive: the sphere's cells first
        ids = np.asarray(mesh.cell_data["Material Ids"])
        assert np.bincount(ids).tolist() == [m.n_cells for m in meshes]


def test_saving_the_list_with_a_material_each_or_a_wrong_count(tmp_path):
    meshes = [pv.Plane().triangulate().texmap.planar(),
              pv.Plane(center=(2, 0, 0)).triangulate().texmap.planar()]
    red, blue = Material("red", base_color=(1, 0, 0, 1)), Material("blue", base_color=(0, 0, 1, 1))
    files = pvtexmap.save((meshes, [red, blue]), tmp_path / "two.glb")
    mesh, materials = pvtexmap.read(files[0])
    ids = np.asarray(mesh.cell_data["Material Ids"])
    assert [materials[i].name for i in ids[[0, -1]]] == ["red", "blue"]
    with pytest.raises(ValueError, match="3 materials for 2 meshes"):
        pvtexmap.save((meshes, [red, blue, red]), tmp_path / "three.glb")


def test_the_accessor_stays_one_meshs_and_names_the_function(halves):
    _, parts = halves
    with pytest.raises(TypeError, match=r"pvtexmap\.ops\.bake_position\(blocks, \.\.\.\)"):
        pv.MultiBlock(parts).texmap.bake_position(size=16)
    with pytest.raises(TypeError, match=r"pvtexmap\.save\(\(blocks, materials\), path\)"):
        pv.MultiBlock(parts).texmap.save("never.glb")


def test_meshes_on_udim_tiles_bake_each_tile_once_for_all_of_them():
    meshes = [pv.Sphere(radius=0.5), pv.Cube(center=(2, 0, 0)).triangulate().subdivide(2)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mapped = pvtexmap.atlas_many(meshes, size=32, udim=True, texel_density=20.0)
    tiles = ops.bake_position(mapped, size=32, udim=True, dtype="float32")
    assert len(tiles) >= 2
    each = [ops.bake_position(m, size=32, udim=True, dtype="float32") for m in mapped]
    for number, baked in tiles.items():
        covered = (baked.mask & TEXEL_COVERED) > 0
        assert covered.any()
        for mine in each:  # every mesh's texels of the tile as it bakes them alone
            if number in mine:
                own = (mine[number].mask & TEXEL_COVERED) > 0
                assert np.array_equal(baked.image[own], mine[number].image[own])
