"""``pvtexmap demo``: map built-in meshes, texture them and render PNGs offscreen."""

from __future__ import annotations

from pathlib import Path

import pyvista as pv

from ._offscreen import prefer_egl_without_display
from .textures import bumps_normal_map, checker


def _render(mesh, texture, path, *, title):
    plotter = pv.Plotter(off_screen=True, window_size=(640, 480))
    plotter.add_mesh(mesh, texture=pv.Texture(texture))
    plotter.add_text(title, font_size=12)
    plotter.camera_position = "iso"
    plotter.screenshot(str(path))
    plotter.close()
    return path


def _render_normal_map(path):
    """A sphere with its geometric normals beside the same sphere normal-mapped."""
    sphere = pv.Sphere(theta_resolution=400, phi_resolution=400).texmap.spherical(up="z")
    bumpy = sphere.texmap.apply_normal_map(bumps_normal_map(1024, 512, bumps=8))
    plotter = pv.Plotter(off_screen=True, window_size=(960, 480), shape=(1, 2))
    for column, (mesh, title) in enumerate([
        (sphere, "geometric normals"),
        (bumpy, "normal map (bumps) on the point normals"),
    ]):
        plotter.subplot(0, column)
        plotter.add_mesh(mesh, color="lightsteelblue", smooth_shading=True, specular=0.4,
                         specular_power=20)
        plotter.add_text(title, font_size=11)
        plotter.camera_position = "xy"
        plotter.camera.elevation = 20
    plotter.link_views()
    plotter.screenshot(str(path))
    plotter.close()
    return path


def run(out_dir, *, progress=None):
    """Write the demo renders into ``out_dir`` and return their paths.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        Folder for the PNG files (created if missing).
    progress : callable, optional
        ``progress(fraction, stage)``.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    prefer_egl_without_display()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    steps = [
        ("sphere_spherical.png", "spherical, seam split",
         lambda: pv.Sphere(theta_resolution=60, phi_resolution=60).texmap.spherical(up="z"),
         checker(1024, 512, squares=8)),
        ("box_cube_cross.png", "cube, cross layout",
         lambda: pv.Box(bounds=(-1, 1, -0.6, 0.6, -0.8, 0.8), level=4).texmap.cube(),
         checker(1024, 768, squares=12)),
        ("cylinder_cylindrical.png", "cylindrical",
         lambda: pv.Cylinder(resolution=64, capping=False).texmap.cylindrical(up="x"),
         checker(1024, 512, squares=8)),
        ("plane_planar.png", "planar (fitted plane)",
         lambda: pv.ParametricRandomHills().texmap.planar(),
         checker(512, 512, squares=8)),
    ]
    written = []
    for i, (name, title, make, image) in enumerate(steps):
        if progress is not None:
            progress(i / (len(steps) + 1), name)
        written.append(_render(make(), image, out_dir / name, title=title))
    if progress is not None:
        progress(len(steps) / (len(steps) + 1), "sphere_normal_map.png")
    written.append(_render_normal_map(out_dir / "sphere_normal_map.png"))
    if progress is not None:
        progress(1.0, "done")
    return written


__all__ = ["run"]
