"""Every kind of glTF material file pvtexmap writes, loaded by three.js's GLTFLoader in headless
Chromium (the viewer's page and browser of test_viewer): no console error, and each map the
file holds on the material three.js made of it. test_viewer holds the normal-map angle check;
this holds the breadth: alpha modes, texture transforms, emission strength, packed ORM, a JPEG
passed through, 16-bit images, colour maps, the projection's masked material, no material at
all, each of them compressed; and a .gltf with the files beside it, drawn with its normal map
within the angle the GLB's are."""

from __future__ import annotations

import base64
import json
import mimetypes
import re

import numpy as np
import pytest
import pyvista as pv
from test_materials import full_material, globe, gradient, jpeg_bytes
from test_viewer import MEAN_DEGREES, _cpu_normals, _mean_angle, _sphere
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


def _gltf_page(written, glb):
    """The viewer's page of a .gltf and the files it names (``written``, as
    :func:`pvtexmap.save` returns them), each a blob URL that three.js's loading manager
    gives for its name, so the page fetches nothing, as for a GLB: the page of ``glb``, a
    GLB of the same extensions (and so the same decoders), holding the .gltf instead."""
    files = {path.name: (base64.b64encode(path.read_bytes()).decode("ascii"),
                         mimetypes.guess_type(path.name)[0] or "application/octet-stream")
             for path in written[1:]}
    beside = f"""<script>
(function () {{
  const urls = {{}};
  for (const [name, [data, type]] of Object.entries({json.dumps(files)})) {{
    const bytes = Uint8Array.from(atob(data), c => c.charCodeAt(0));
    urls[name] = URL.createObjectURL(new Blob([bytes], {{ type }}));
  }}
  PVTEXMAP_THREE.DefaultLoadingManager.setURLModifier(url => urls[url] || url);
}})();
</script>
"""
    document = viewer._document(glb.read_bytes(), "gltf")
    gltf = base64.b64encode(written[0].read_bytes()).decode("ascii")
    document = re.sub(r'(<script id="glb"[^>]*>).*?(</script>)',
                      lambda found: f"{found[1]}\n{gltf}\n{found[2]}", document, flags=re.S)
    last = document.rindex("<script>")  # the one that starts the viewer
    return document[:last] + beside + document[last:]


@pytest.mark.parametrize("compress, library", [(None, None), ("draco", "DracoPy"),
                                               ("meshopt", "meshoptimizer")])
def test_three_js_loads_a_gltf_and_the_files_beside_it(browser, tmp_path,  # noqa: F811
                                                       compress, library):
    """A .gltf with its .bin and images, plain and compressed: loaded with no console error
    and nothing fetched, and drawn with its normal map and tangents as pvtexmap decodes
    them (the same 1.5-degree check as a GLB's)."""
    if library is not None:
        pytest.importorskip(library)
    bumps = bumps_normal_map(128, 64, bumps=6, depth=0.6)
    options = {"texture": checker(128, 64), "normal_map": bumps, "compress": compress}
    written = _sphere().texmap.save(tmp_path / "bumpy.gltf", **options)
    assert [p.suffix for p in written] == [".gltf", ".bin", ".png", ".png"]
    glb = _sphere().texmap.save(tmp_path / "same.glb", **options)[0]
    page = tmp_path / "page.html"
    page.write_text(_gltf_page(written, glb), encoding="utf-8")
    report = browser(page)
    assert report["errors"] == []
    assert all(url.startswith("blob:") for url in report["requests"][1:])
    assert len(report["requests"]) >= len(written)  # the .bin and the images were asked for
    mesh, _ = pvtexmap.read(written[0])  # the geometry as the file has it (quantized)
    angle, covered = _mean_angle(report["pass"], _cpu_normals(mesh, bumps, report["pass"]))
    assert covered > 0.2
    assert angle <= MEAN_DEGREES
