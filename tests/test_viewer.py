"""The web viewer: the page pvtexmap.view writes, and that page in headless Chromium.

The browser tests drive Debian's ``chromium-headless-shell`` (software WebGL through
SwiftShader) with npm's ``playwright-core``, installed into tests/browser/node_modules from
its package-lock.json by the first test that needs it; they skip where node, npm or the
browser is absent or npm cannot fetch the package.
"""

import base64
import json
import re
import shutil
import struct
import subprocess
import urllib.request
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

import pvtexmap
from pvtexmap import viewer
from pvtexmap.bvh import ray_hits
from pvtexmap.normalmap import decode_normal_map, perturb_normals
from pvtexmap.sampling import sample_texture
from pvtexmap.textures import bumps_normal_map, checker

BROWSER = Path(__file__).parent / "browser"
CHROMIUM = ("chromium-headless-shell", "/usr/lib/chromium/chromium-headless-shell")
# the bar: mean angle between the browser's shaded normals and pvtexmap's CPU decode
MEAN_DEGREES = 1.5
# the normal pass's size in pixels (software WebGL: small keeps the test quick)
SIZE = 256


def _glb_of_page(document):
    """The GLB bytes embedded in a viewer page."""
    text = re.search(r'<script id="glb"[^>]*>(.*?)</script>', document, re.S).group(1)
    return base64.b64decode("".join(text.split()))


def _sphere():
    """A sphere with spherical texture coordinates, +y up as glTF's."""
    return pv.Sphere(theta_resolution=40, phi_resolution=20,
                     direction=(0, 1, 0)).texmap.spherical()


# --- the page ---------------------------------------------------------------------------

def test_page_holds_the_glb_pvtexmap_writes_and_nothing_to_fetch(tmp_path):
    mesh = _sphere()
    bumps = bumps_normal_map(64, 32, bumps=4)
    document = viewer.page(mesh, title="<b>", texture=checker(64, 32), normal_map=bumps)
    assert "<title>&lt;b&gt;</title>" in document
    # no URL a browser could fetch: only the bundle's licence banner names a site
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", document)
    assert "PVTEXMAP_THREE" in document and "OrbitControls" in document
    path = tmp_path / "embedded.glb"
    path.write_bytes(_glb_of_page(document))
    read_mesh, materials = pvtexmap.read(path)
    assert read_mesh.GetNumberOfPoints() >= mesh.n_points
    np.testing.assert_array_equal(materials[0].normal_map, bumps)
    assert read_mesh.GetPointData().GetArray("Tangents") is not None


def test_view_writes_the_page_and_leaves_the_mesh(tmp_path, unchanged):
    mesh = _sphere()
    with unchanged(mesh):
        path = pvtexmap.view(mesh, tmp_path / "view.html", texture=checker(32, 16))
    assert path == tmp_path / "view.html"
    text = path.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert [p.name for p in tmp_path.iterdir()] == ["view.html"]  # no partial file left
    # the accessor and the function write the same page
    assert mesh.texmap.view(tmp_path / "same.html",
                            texture=checker(32, 16)).read_text(encoding="utf-8") == text


def test_view_of_a_file_reads_its_materials(tmp_path):
    saved = tmp_path / "globe.glb"
    _sphere().texmap.save(saved, texture=checker(32, 16))
    page = pvtexmap.view(saved, tmp_path / "globe.html")
    assert "<title>globe.glb</title>" in page.read_text(encoding="utf-8")
    with pytest.raises(TypeError, match="brings its own materials"):
        pvtexmap.view(saved, tmp_path / "x.html", texture=checker(8, 8))


@pytest.mark.parametrize("name, error, match", [
    ("view.png", ValueError, r"suffix \.html"),
    ("missing/view.html", ValueError, "does not exist; create it first"),
])
def test_view_refuses_a_bad_page_path(tmp_path, name, error, match):
    with pytest.raises(error, match=match):
        pvtexmap.view(_sphere(), tmp_path / name)


def test_view_refuses_a_mesh_it_cannot_write():
    with pytest.raises(TypeError):
        pvtexmap.view(pv.ImageData(dimensions=(2, 2, 2)), "view.html")


def test_serve_answers_with_the_page(tmp_path):
    path = pvtexmap.view(_sphere(), tmp_path / "view.html")
    server, url = viewer._serve(path)
    try:
        assert url.startswith("http://127.0.0.1:") and url.endswith("/view.html")
        with urllib.request.urlopen(url, timeout=10) as answer:
            assert answer.read() == path.read_bytes()
    finally:
        server.shutdown()
        server.server_close()


def test_cli_serve_prints_the_url_and_stops_on_ctrl_c(tmp_path):
    import signal
    import sys

    saved = tmp_path / "globe.glb"
    _sphere().texmap.save(saved, texture=checker(32, 16))
    out = tmp_path / "page.html"
    # in the test's folder: the installed pvtexmap (a wheel's in .ci/test-wheel); Ctrl-C as
    # in a terminal, even where this run ignores it (a shell's background job does, and a
    # child would inherit that)
    server = subprocess.Popen([sys.executable, "-m", "pvtexmap", "view", str(saved), "-o",
                               str(out), "--serve"], stdout=subprocess.PIPE, text=True,
                              cwd=tmp_path,
                              preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        line = server.stdout.readline()
        url = re.fullmatch(r"serving (http://127\.0\.0\.1:\d+/page\.html) \(Ctrl-C to stop\)\n",
                           line).group(1)
        with urllib.request.urlopen(url, timeout=10) as answer:
            assert answer.read() == out.read_bytes()
        server.send_signal(signal.SIGINT)
        assert server.wait(timeout=60) == 0
        assert server.stdout.read() == f"wrote {out}\n"
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()


def test_notebook_without_anywidget_shows_the_page_in_an_iframe(monkeypatch):
    pytest.importorskip("IPython")

    def missing():
        raise ImportError("no anywidget")

    monkeypatch.setattr(viewer, "_in_notebook", lambda: True)
    monkeypatch.setattr(viewer, "_widget_class", missing)
    shown = pvtexmap.view(_sphere(), texture=checker(16, 8))
    assert shown.data.startswith('<div><iframe srcdoc="&lt;!DOCTYPE html&gt;')
    assert f"height: {viewer.NOTEBOOK_HEIGHT}px" in shown.data


def test_cli_view_writes_the_page(tmp_path):
    from pvtexmap.cli import main

    saved = tmp_path / "globe.glb"
    _sphere().texmap.save(saved, texture=checker(32, 16))
    out = tmp_path / "page.html"
    main(["view", str(saved), "-o", str(out)])
    assert _glb_of_page(out.read_text(encoding="utf-8"))[:4] == b"glTF"


# --- the page in a browser --------------------------------------------------------------

@pytest.fixture(scope="session")
def browser():
    """``drive(page) -> report`` of tests/browser/drive.mjs, or a skip."""
    chromium = next((found for found in map(shutil.which, CHROMIUM) if found), None)
    node, npm = shutil.which("node"), shutil.which("npm")
    if chromium is None or node is None or npm is None:
        pytest.skip("needs node, npm and Debian's chromium-headless-shell")
    if not (BROWSER / "node_modules" / "playwright-core").is_dir():
        try:
            subprocess.run([npm, "ci", "--omit=dev", "--no-audit", "--no-fund"], cwd=BROWSER,
                           check=True, capture_output=True, timeout=300)
        except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as error:
            pytest.skip(f"npm could not install playwright-core: {error}")

    def drive(page):
        done = subprocess.run([node, "drive.mjs", chromium, str(page), str(SIZE), str(SIZE)],
                              cwd=BROWSER, check=True, capture_output=True, text=True,
                              timeout=120)
        return json.loads(done.stdout)

    return drive


def _without_tangents(glb):
    """The GLB with its primitives' TANGENT attributes dropped (the accessors stay)."""
    length, = struct.unpack_from("<I", glb, 12)
    document = json.loads(glb[20:20 + length])
    for mesh in document["meshes"]:
        for primitive in mesh["primitives"]:
            primitive["attributes"].pop("TANGENT")
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    rest = glb[20 + length:]
    return (struct.pack("<III", 0x46546C67, 2, 20 + len(text) + len(rest))
            + struct.pack("<II", len(text), 0x4E4F534A) + text + rest)


def _cpu_normals(mesh, normal_map, report):
    """pvtexmap's normals at the pixels of the browser's normal pass: a ray through each
    pixel centre (the page's camera) hits the mesh; the normal map, bilinearly sampled at
    the hit's texture coordinates, is decoded and applied with the interpolated tangent
    frame (``B = w * cross(N, T)``), then turned to view space. NaN where no ray hits."""
    width, height = report["width"], report["height"]
    view = np.array(report["view"]).reshape(4, 4).T  # three.js stores column-major
    projection = np.array(report["projection"]).reshape(4, 4).T
    i, j = np.meshgrid(np.arange(width), np.arange(height))  # row 0 at the bottom
    ndc = np.stack([(i.ravel() + 0.5) / width * 2 - 1, (j.ravel() + 0.5) / height * 2 - 1],
                   axis=1)
    inverse = np.linalg.inv(projection @ view)
    ends = []
    for depth in (-1.0, 1.0):
        clip = np.column_stack([ndc, np.full(len(ndc), depth), np.ones(len(ndc))])
        world = clip @ inverse.T
        ends.append(world[:, :3] / world[:, 3:])
    points = pv.wrap(mesh)
    arrays = points.point_data
    triangles = points.faces.reshape(-1, 4)[:, 1:]
    hits = ray_hits(points.points, triangles, ends[0], ends[1] - ends[0],
                    max_distance=1e9, min_distance=0.0)
    hit = hits.triangle >= 0
    corners = triangles[hits.triangle[hit]]
    weights = hits.barycentric[hit][:, :, None]

    def at_hits(values):
        return (np.asarray(values, float)[corners] * weights).sum(axis=1)

    normals = at_hits(arrays["Normals"])
    tangents = at_hits(arrays["Tangents"])
    handedness = np.sign(at_hits(arrays["Tangent Handedness"][:, None]))[:, 0]
    uv = at_hits(points.active_texture_coordinates)
    ts = sample_texture(decode_normal_map(normal_map), uv, method="bilinear")
    bitangents = handedness[:, None] * np.cross(normals, tangents)
    shaded = perturb_normals(normals, tangents, bitangents, ts)
    out = np.full((width * height, 3), np.nan)
    out[hit] = shaded @ view[:3, :3].T
    return out


def _mean_angle(report, reference):
    """Mean angle in degrees between the normal pass's normals and ``reference`` over the
    pixels both cover, and the share of pixels covered."""
    pixels = np.frombuffer(base64.b64decode(report["pixels"]), np.float32).reshape(-1, 4)
    covered = (pixels[:, 3] > 0.5) & np.isfinite(reference[:, 0])
    gpu = pixels[covered, :3].astype(float) * 2 - 1
    gpu /= np.linalg.norm(gpu, axis=1, keepdims=True)
    cosine = np.clip((gpu * reference[covered]).sum(axis=1), -1, 1)
    return np.degrees(np.arccos(cosine)).mean(), covered.mean()


@pytest.fixture(scope="module")
def bumpy(tmp_path_factory):
    """A bumpy sphere written as a GLB by pvtexmap and read back: (glb bytes, the mesh as the
    file has it, its normal map)."""
    folder = tmp_path_factory.mktemp("viewer")
    bumps = bumps_normal_map(128, 64, bumps=6, depth=0.6)
    path = folder / "bumpy.glb"
    _sphere().texmap.save(path, texture=checker(128, 64), normal_map=bumps)
    mesh, materials = pvtexmap.read(path)
    np.testing.assert_array_equal(materials[0].normal_map, bumps)
    return path.read_bytes(), mesh, bumps


def _rendered(browser, tmp_path, glb):
    page = tmp_path / "page.html"
    page.write_text(viewer._document(glb, "test"), encoding="utf-8")
    report = browser(page)
    assert report["errors"] == []
    return report


def test_browser_shades_the_normals_pvtexmap_decodes(browser, bumpy, tmp_path):
    glb, mesh, bumps = bumpy
    saved = tmp_path / "bumpy.glb"
    saved.write_bytes(glb)
    report = browser(pvtexmap.view(saved, tmp_path / "page.html"))
    assert report["errors"] == []
    # nothing fetched but the page itself and the blob URLs of the GLB's own images
    assert report["requests"][0] == report["url"]
    assert all(url.startswith("blob:") for url in report["requests"][1:])
    angle, covered = _mean_angle(report["pass"], _cpu_normals(mesh, bumps, report["pass"]))
    assert covered > 0.2
    assert angle <= MEAN_DEGREES


def test_browser_shows_every_map_and_the_toggles_switch_them(browser, tmp_path):
    grey = np.full((32, 64, 3), 200, np.uint8)
    page = pvtexmap.view(_sphere(), tmp_path / "page.html", texture=checker(64, 32),
                         normal_map=bumps_normal_map(64, 32), occlusion=grey,
                         metallic_roughness=grey, emissive=checker(64, 32))
    report = browser(page)
    assert report["errors"] == []
    (shown,), (toggled,) = report["maps"], report["toggled"]
    assert shown["tangents"] and not shown["frames"]
    assert all(shown[key] for key in ("map", "normalMap", "aoMap", "emissiveMap"))
    # one metallic-roughness image serves both
    assert shown["metalnessMap"] == shown["roughnessMap"] is not None
    assert toggled["map"] not in (None, shown["map"])  # the UV checker
    assert toggled["normalMap"] is None and toggled["frames"]
    assert {key: toggled[key] for key in ("aoMap", "emissiveMap", "metalnessMap")} == {
        key: shown[key] for key in ("aoMap", "emissiveMap", "metalnessMap")}


def test_browser_check_fails_for_a_flipped_green_channel(browser, bumpy, tmp_path):
    glb, mesh, bumps = bumpy
    flipped = bumps.copy()
    flipped[..., 1] = 255 - flipped[..., 1]
    path = tmp_path / "flipped.glb"
    pv.wrap(mesh).texmap.save(path, normal_map=flipped)
    report = _rendered(browser, tmp_path, path.read_bytes())
    angle, _ = _mean_angle(report["pass"], _cpu_normals(mesh, bumps, report["pass"]))
    assert angle > 2 * MEAN_DEGREES


def test_browser_check_fails_without_the_files_tangents(browser, bumpy, tmp_path):
    glb, mesh, bumps = bumpy
    report = _rendered(browser, tmp_path, _without_tangents(glb))
    angle, _ = _mean_angle(report["pass"], _cpu_normals(mesh, bumps, report["pass"]))
    assert angle > 2 * MEAN_DEGREES


@pytest.mark.parametrize("compressed, library", [({"compress": "draco"}, "DracoPy"),
                                                 ({"compress": "meshopt"}, "meshoptimizer"),
                                                 ({"textures": "ktx2"}, "pyktx")])
def test_browser_draws_compressed_files_offline(browser, tmp_path, compressed, library):
    """A compressed GLB in the page, decoded by the decoders the page holds (KTX2 images
    by Basis Universal's transcoder in KTX2Loader)."""
    pytest.importorskip(library)
    bumps = bumps_normal_map(128, 64, bumps=6, depth=0.6)
    saved = tmp_path / "bumpy.glb"
    _sphere().texmap.save(saved, texture=checker(128, 64), normal_map=bumps, **compressed)
    mesh, materials = pvtexmap.read(saved)  # the geometry as quantized
    bumps = materials[0].normal_map  # and the normal map as stored (KTX2 is lossy)
    page = tmp_path / "page.html"
    page.write_text(viewer._document(saved.read_bytes(), "compressed"), encoding="utf-8")
    report = browser(page)
    assert report["errors"] == []
    assert all(url.startswith("blob:") for url in report["requests"][1:])
    angle, covered = _mean_angle(report["pass"], _cpu_normals(mesh, bumps, report["pass"]))
    assert covered > 0.2
    assert angle <= MEAN_DEGREES


def test_the_page_holds_dracos_decoder_only_for_a_draco_file(tmp_path):
    pytest.importorskip("DracoPy")
    mesh = _sphere()
    plain = viewer.page(mesh)
    draco = viewer.page(mesh, compress="draco")
    assert '{ decoders: {} }' in plain
    assert '{ decoders: {"draco": {"js": ' in draco and len(draco) > len(plain) + 250_000


def test_notebook_widget_draws_the_same_in_a_browser(browser, bumpy, tmp_path):
    """The anywidget's module, rendered into an element as a notebook renders it."""
    pytest.importorskip("anywidget")
    glb, mesh, bumps = bumpy
    widget = viewer._widget_class()(glb=base64.b64encode(glb).decode("ascii"))
    assert "</script" not in widget._esm
    page = tmp_path / "widget.html"
    page.write_text(f"""<!DOCTYPE html>
<html><body style="margin: 0"><div id="view" style="width: {SIZE}px"></div>
<script id="esm" type="text/plain">{widget._esm}</script>
<script>
const source = document.getElementById('esm').textContent;
import(URL.createObjectURL(new Blob([source], {{ type: 'text/javascript' }}))).then(module => {{
  const el = document.getElementById('view');
  const values = {{ glb: '{widget.glb}', height: {SIZE} }};
  module.default.render({{ model: {{ get: key => values[key] }}, el }});
  window.pvtexmapViewer = el.pvtexmapViewer;
}});
</script></body></html>""", encoding="utf-8")
    report = browser(page)
    assert report["errors"] == []
    angle, covered = _mean_angle(report["pass"], _cpu_normals(mesh, bumps, report["pass"]))
    assert covered > 0.2
    assert angle <= MEAN_DEGREES
