"""Every kind of glTF material file pvtexmap writes, loaded by three.js's GLTFLoader in headless
Chromium (the viewer's page and browser of test_viewer): no console error, and each map the
file holds on the material three.js made of it. test_viewer holds the normal-map angle check;
this holds the breadth: alpha modes, texture transforms, emission strength, packed ORM, a JPEG
passed through, 16-bit images, colour maps, the projection's masked material, no material at
all, and each of them compressed."""

from __future__ import annotations

import json

import numpy as np
import pytest
import pyvista as pv
from test_materials import full_material, globe, gradient, jpeg_bytes
from test_viewer import browser  # noqa: F401 - the headless-Chromium fixture, shared

import pvtexmap
from pvtexmap import ops, viewer
from pvtexmap.textured import Material
from pvtexmap.textures import bumps_normal_map, checker

# what three.js calls the slot of each Material field
_SLOTS = {"texture": "map", "normal_map": "normalMap", "occlusion": "aoMap",
          "emissive": "emissiveMap", "metallic_roughness": "metalnessMap"}


def _two(mesh):
    mesh = mesh.copy()
    mesh.cell_data["Material Ids"] = (mesh.cell_centers().points[:, 2] > 0).astype(np.int32)
    return mesh


def _jpeg_read(folder):
    """A mesh read from a glTF whose texture is a JPEG (passed through as its bytes)."""
    (folder / "photo.jpg").write_bytes(jpeg_bytes(gradient(32, 64, seed=6)))
    source = globe().texmap.save(folder / "source.gltf", texture=gradient(32, 64, seed=6))[0]
    document = json.loads(source.read_text())
    document["images"][0]["uri"] = "photo.jpg"
    source.write_text(json.dumps(document))
    return pvtexmap.read(source)


def _files(folder):
    """(name, path, materials written) of every kind of file, uncompressed."""
    orm = gradient(16, 16, seed=7)
    made = []

    def save(name, mesh, **options):
        path = folder / f"{name}.glb"
        mesh.texmap.save(path, **options)
        made.append((name, path))

    save("full", globe().texmap.tangents(), materials=[full_material()])
    save("blend_orm", _two(globe()), materials=[
        Material("blend", base_color=(1, 1, 1, 0.5), alpha_mode="blend",
                 texture=checker(16, 16), occlusion=orm, metallic_roughness=orm),
        Material("single", double_sided=False, emissive=checker(8, 8),
                 emissive_color=(1, 1, 1))])
    sixteen = bumps_normal_map(64, 32).astype(np.uint16) * 257
    save("sixteen_bit", globe(), texture=checker(64, 32).astype(np.uint16) * 257,
         normal_map=sixteen)
    hills = pv.ParametricRandomHills(u_res=20, v_res=20).elevation()
    save("colour_map", hills, scalars="Elevation", cmap="terrain")
    save("no_material", pv.Sphere(theta_resolution=12, phi_resolution=8))
    camera = ((200.0, 0, 31.5, 0, 200, 31.5, 0, 0, 1), (0.0, 0, 0), (0.0, 0, 4))
    seen = ops.project(globe(), camera=camera, image_size=(64, 64))
    path = folder / "projected.glb"
    pvtexmap.save(ops.photo_textured(seen, checker(64, 64)), path)
    made.append(("projected", path))
    return made


def _loaded(browser, tmp_path, path):  # noqa: F811 - the fixture, passed on
    page = tmp_path / f"{path.stem}.html"
    page.write_text(viewer._document(path.read_bytes(), path.stem), encoding="utf-8")
    report = browser(page)
    assert report["errors"] == [], path.name
    return report


def _assert_maps(report, materials):
    """Each material's images on the three.js material of its primitive."""
    shown = report["maps"]
    want = {tuple(sorted(_SLOTS[f] for f, _ in m.images() if f in _SLOTS)) for m in materials}
    got = {tuple(sorted(k for k in _SLOTS.values() if entry[k] is not None)) for entry in shown}
    assert got == want
    if any(m.normal_map is not None for m in materials):
        assert all(entry["tangents"] for entry in shown if entry["normalMap"] is not None)


@pytest.mark.filterwarnings("ignore:.*KHR_texture_transform.*not applied")
@pytest.mark.parametrize("compress, library", [(None, None), ("draco", "DracoPy"),
                                               ("meshopt", "meshoptimizer")])
def test_three_js_loads_every_kind_of_file_pvtexmap_writes(browser, tmp_path,  # noqa: F811
                                                           compress, library):
    if library is not None:
        pytest.importorskip(library)
    for name, path in _files(tmp_path):
        mesh, materials = pvtexmap.read(path)
        if compress is not None:  # the same file compressed
            path = pvtexmap.save((mesh, materials), tmp_path / f"{name}_{compress}.glb",
                                 compress=compress)[0]
        report = _loaded(browser, tmp_path, path)
        _assert_maps(report, materials)


def test_three_js_loads_a_jpeg_passed_through(browser, tmp_path):  # noqa: F811
    read = _jpeg_read(tmp_path)
    path = pvtexmap.save(read, tmp_path / "jpeg.glb")[0]
    assert b"image/jpeg" in path.read_bytes()
    _assert_maps(_loaded(browser, tmp_path, path), read.materials)
