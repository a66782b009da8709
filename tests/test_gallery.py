"""The gallery: every script runs offscreen and shows non-blank pictures; the docs build.

Each script runs the way sphinx-gallery runs it (``pyvista.BUILDING_GALLERY``
keeps the shown plotters for the scraper), and every plotter it showed must
hold a picture. ``test_docs_build`` runs the README's docs command and checks
that every gallery page got its pictures.
"""

from __future__ import annotations

import ast
import importlib.util
import re
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

ROOT = Path(__file__).resolve().parents[1]
GALLERY = ROOT / "gallery"
SCRIPTS = sorted(GALLERY.glob("plot_*.py"))


def non_blank(image):
    """True when an RGB(A) picture shows something besides its background."""
    rgb = np.asarray(image)[..., :3].astype(np.int16)
    background = np.median(np.concatenate([rgb[0], rgb[-1], rgb[:, 0], rgb[:, -1]]), axis=0)
    differs = np.abs(rgb - background).max(axis=-1) > 12
    colours = np.unique(rgb.reshape(-1, 3) // 8, axis=0)
    return differs.mean() > 0.02 and len(colours) > 8


def test_gallery_covers_every_capability():
    names = {script.stem for script in SCRIPTS}
    assert len(SCRIPTS) >= 8
    for topic in ("planar", "spherical", "cylindrical", "cube", "atlas", "tangent_frames",
                  "normal_map", "vtk_pipeline", "textured_files", "unwrap_distortion",
                  "bake_normal_map", "bake_scalar", "bands", "volume_texture", "solid_wood",
                  "animated_texture"):
        assert f"plot_{topic}" in names
    assert (GALLERY / "GALLERY_HEADER.rst").is_file()


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda path: path.stem)
def test_script_is_a_sphinx_gallery_example(script):
    source = script.read_text()
    doc = ast.get_docstring(ast.parse(source))
    assert doc, "the script needs a docstring with an rst title"
    lines = doc.splitlines()
    assert len(lines) >= 2 and set(lines[1]) == {"="} and len(lines[1]) >= len(lines[0])
    assert "# %%" in source
    assert ".show()" in source or "plot_" in source
    # procedural textures and PyVista's bundled examples only: nothing is downloaded or
    # read from disk but what the script wrote (pvtexmap.read of its own files)
    assert not re.search(r"download_\w+\(|(?<!pvtexmap)\.read\(|imread\(|Texture\(\s*['\"]",
                         source)


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda path: path.stem)
def test_script_runs_offscreen_and_shows_pictures(script, monkeypatch, tmp_path):
    monkeypatch.setattr(pv, "BUILDING_GALLERY", True)
    monkeypatch.setattr(pv.global_theme, "window_size", [400, 300])  # small and quick
    monkeypatch.chdir(tmp_path)
    pv.close_all()
    try:
        runpy.run_path(str(script), run_name="__main__")
        plotters = list(pv.plotting.plotter._ALL_PLOTTERS.values())
        assert plotters, f"{script.name} showed no plot"
        for plotter in plotters:
            assert non_blank(plotter.screenshot(return_img=True)), f"{script.name}: blank picture"
    finally:
        pv.close_all()


def _docs_tools_missing():
    needed = ("sphinx", "sphinx_gallery", "numpydoc", "pydata_sphinx_theme")
    return [name for name in needed if importlib.util.find_spec(name) is None]


def test_docs_build_writes_a_picture_for_every_script(tmp_path):
    missing = _docs_tools_missing()
    if missing:
        pytest.skip(f"docs tools not installed ({', '.join(missing)}): pip install -e '.[docs]'")
    from PIL import Image

    out = tmp_path / "html"
    # started outside the checkout, so the docs document the installed pvtexmap
    result = subprocess.run(
        [sys.executable, "-m", "sphinx", "-b", "html", "-q", "-E",
         "-d", str(tmp_path / "doctrees"), str(ROOT / "docs"), str(out)],
        cwd=tmp_path, capture_output=True, text=True, timeout=900,
    )
    assert result.returncode == 0, result.stderr[-4000:]
    assert "WARNING" not in result.stderr, result.stderr[-4000:]
    assert (out / "api" / "accessor.html").is_file()
    # the operation table's page lists every operation with its name on each front end
    from pvtexmap.operations import OPERATIONS

    table = " ".join(re.sub(r"<[^>]+>", " ", (out / "api" / "operations.html").read_text())
                     .split())
    for entry in OPERATIONS:
        assert f"mesh.texmap.{entry.accessor}" in table and entry.vtk in table, entry.name
        assert f"pvtexmap {' '.join(entry.cli)}" in table, entry.name
    for page in ("quickstart", "cli", "conventions"):
        assert (out / f"{page}.html").is_file(), f"no {page} page"
    pictures = re.findall(r'src="(_images/conventions-[^"]+\.png)"',
                          (out / "conventions.html").read_text())
    # texture space, texel centres, an odd sphere's pole, sphere, cross, colours
    assert len(pictures) == 6, pictures
    for name in pictures:
        assert non_blank(np.asarray(Image.open(out / name))), f"{name} is blank"
    for script in SCRIPTS:
        page = out / "gallery" / f"{script.stem}.html"
        assert page.is_file(), f"no gallery page for {script.name}"
        images = re.findall(r'src="(\.\./_images/sphx_glr_[^"]+\.png)"', page.read_text())
        pictures = [name for name in images if not name.endswith("_thumb.png")]
        assert pictures, f"{page.name} has no picture"
        for name in pictures:
            assert non_blank(np.asarray(Image.open(page.parent / name))), f"{name} is blank"
