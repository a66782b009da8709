"""Inspection plots: UV layouts, tangent frames, normals, GPU normal mapping, 1-D, 3-D
and animated textures drawn per pixel.

This module uses pyvista freely; the core never imports it. Every ``plot_*``
function draws into a new :class:`pyvista.Plotter` (or into the one given as
``plotter``), shows it when it made it (``show=None``) and returns it, so the
same call works in a script, in a test with a fixed window size and in the
sphinx gallery.

The procedural textures of :mod:`pvtexmap.textures`
(:func:`~pvtexmap.textures.checker`, :func:`~pvtexmap.textures.bumps_normal_map`,
:func:`~pvtexmap.textures.bricks_normal_map`,
:func:`~pvtexmap.textures.height_to_normal_map`) are re-exported here, so an
inspection script needs nothing downloaded.

GPU normal mapping
------------------
PyVista's ``add_mesh`` has no normal-texture option, and VTK's stock shader
builds the bitangent as ``cross(N, T)``, ignoring the handedness, so mirrored
UV charts render with green inverted. :func:`add_normal_mapped_mesh` hands the
map to ``vtkProperty.SetNormalTexture`` with the mesh's ``"Tangents"`` and adds
shader replacements that pass ``"Tangent Handedness"`` to the shader and use
``B = w * cross(N, T)``, the convention :meth:`pvtexmap.accessor.TexmapAccessor.apply_normal_map`
uses on the CPU.

1-D and 3-D textures on the GPU
-------------------------------
:func:`add_1d_textured_mesh` draws a 1-D texture at 1-component texture
coordinates as VTK draws a colour map with "interpolate scalars before
mapping": a texture of height 1, looked up per pixel. :func:`add_3d_textured_mesh`
uploads a volume as an OpenGL 3-D texture (a ``vtkTextureObject`` that a
``vtkOpenGLTexture`` in the actor's property binds as VTK binds its own
textures) and adds shader replacements that declare it 3-D and pass the mesh's
(u, v, w) to the fragment shader, which makes the texel there the surface
colour before VTK's lighting. :func:`plot_texture` shows either beside
per-point colours, and :func:`animate` writes a
:class:`~pvtexmap.textures.TextureSeries` as a GIF or movie.
"""

from __future__ import annotations


import importlib.util
from contextlib import nullcontext
from pathlib import Path

import numpy as np
import pyvista as pv
from vtkmodules.vtkCommonCore import VTK_FLOAT, VTK_UNSIGNED_CHAR, vtkCommand
from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkDataSetAttributes, vtkImageData
from vtkmodules.vtkRenderingCore import vtkPolyDataMapper
from vtkmodules.vtkRenderingOpenGL2 import vtkOpenGLTexture, vtkTextureObject

from . import camerafile, ops
from ._checks import (
    OPTION,
    OptionError,
    as_choice,
    as_direction,
    as_distance,
    as_image,
    as_size,
)
from ._offscreen import prefer_egl_without_display
from ._progress import ProgressBar
from .camera import render_camera
from .imagedata import color_table, read_image, read_series, read_texture_1d
from .meshdata import Surface, active_scalars_name, array_names, as_polydata
from .names import (
    BITANGENTS,
    CONVENTIONS,
    DISTORTION_ARRAYS,
    GEOMETRIC_NORMALS,
    HANDEDNESS,
    MATERIAL_IDS,
    METHOD_ALIASES,
    NORMALS,
    TANGENTS,
    TEXEL_DENSITY,
    VIEWS,
    WRAPS,
)
from .normalmap import as_normal_map
from .sampling import as_texture, full_scale, world_coordinates
from .textured import Material, as_textured_mesh
from .series import TextureSeries
from .textures import bricks_normal_map, bumps_normal_map, checker, height_to_normal_map
from .volume import read_volume

prefer_egl_without_display()

__all__ = [
    "GPU_METHODS",
    "MAX_3D_SIDE",
    "add_1d_textured_mesh",
    "add_3d_textured_mesh",
    "add_normal_mapped_mesh",
    "add_textured_mesh",
    "animate",
    "bricks_normal_map",
    "bumps_normal_map",
    "checker",
    "height_to_normal_map",
    "plot_frames",
    "plot_normal_map",
    "plot_normals",
    "plot_texture",
    "plot_uv",
    "render",
    "seam_edges",
]

_SIZE = (600, 600)
_PAIR_SIZE = (1000, 500)


# ---------------------------------------------------------------------------
# Shared plumbing
# ---------------------------------------------------------------------------


def _surface(mesh):
    """``(pyvista.PolyData, Surface)`` for a mesh, with pvtexmap's input errors."""
    poly = as_polydata(mesh)
    return pv.wrap(poly), Surface(poly)


def _start(plotter, window_size, *, panels=1):
    """The plotter to draw into and whether this call made it."""
    if plotter is None:
        shape = (1, panels)
        size = window_size or (_SIZE if panels == 1 else _PAIR_SIZE)
        return pv.Plotter(shape=shape, window_size=list(size)), True
    if not isinstance(plotter, pv.Plotter):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    if panels > 1 and plotter.shape[0] * plotter.shape[1] < panels:
        raise ValueError(
            f"this plot needs {panels} subplots side by side; pass "
            f"pyvista.Plotter(shape=(1, {panels})) or no plotter"
        )
    return plotter, False


def _finish(plotter, made, show):
    if made if show is None else show:
        plotter.show()
    return plotter


def _as_texture(texture, *, normal_map=False, flip_green=False):
    """A repeating, interpolated ``pyvista.Texture`` from any image pvtexmap reads.

    ``texture`` is what :func:`pvtexmap.imagedata.read_image` accepts (a file
    path, an (H, W, C) array, a ``pyvista.Texture`` or a ``vtkImageData``);
    ``normal_map`` checks it as one (RGB, and a warning when it does not look
    like a normal map); ``flip_green`` turns a DirectX normal map into an
    OpenGL one.
    """
    if normal_map:
        pixels = as_normal_map(read_image(texture, name="normal map"))
    else:
        pixels = as_image(read_image(texture, name="texture"), "texture")
    if pixels.dtype == np.float64:
        pixels = pixels.astype(np.float32)
    if flip_green:
        pixels = pixels.copy()
        pixels[..., 1] = pixels.dtype.type(full_scale(pixels.dtype)) - pixels[..., 1]
    tex = pv.Texture(pixels if pixels.shape[2] > 1 else pixels[..., 0])
    tex.repeat = True
    tex.interpolate = True
    return tex


# ---------------------------------------------------------------------------
# UV layout
# ---------------------------------------------------------------------------


def seam_edges(mesh):
    """The edges of a mesh's UV layout that lie on a texture seam.

    A seam edge is a triangle edge whose 3D edge (points welded by position)
    is used elsewhere with other texture coordinates: the two sides of every
    cut appear, one per chart. Mesh borders are not seams.

    Parameters
    ----------
    mesh : pyvista.PolyData
        A surface with active texture coordinates.

    Returns
    -------
    (E, 2) int64 array
        Point ids (sorted per row, rows unique) of the seam edges.

    Examples
    --------
    A cube in the cross layout has 7 cut edges, each seen from both sides.

    >>> import pyvista as pv
    >>> from pvtexmap.plotting import seam_edges
    >>> seam_edges(pv.Cube().triangulate().texmap.cube()).shape
    (14, 2)
    """
    _, surface = _surface(mesh)
    uv = np.asarray(surface.texture_coordinates(), dtype=np.float64)
    tri = surface.triangles.astype(np.int64)
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    _, where = np.unique(surface.points, axis=0, return_inverse=True)
    where = where.ravel()
    a, b = where[edges[:, 0]], where[edges[:, 1]]
    keep = a != b
    edges, a, b = edges[keep], a[keep], b[keep]
    # Orient each edge by its welded ends so both sides of a cut line up.
    flip = a > b
    edges = np.where(flip[:, None], edges[:, ::-1], edges)
    key = np.minimum(a, b) * (int(where.max()) + 1) + np.maximum(a, b)
    sides = np.column_stack([key.astype(np.float64), uv[edges[:, 0]], uv[edges[:, 1]]])
    distinct = np.unique(sides, axis=0)
    keys, counts = np.unique(distinct[:, 0].astype(np.int64), return_counts=True)
    on_seam = np.isin(key, keys[counts > 1])
    return np.unique(np.sort(edges[on_seam], axis=1), axis=0)


def _cell_scalars(mesh, surface, name, texture):
    """(M,) values of cell array ``name`` per triangle of ``surface``, computed if it is a
    distortion array the mesh lacks; infinite values become the largest finite one."""
    poly = as_polydata(mesh)
    if not isinstance(name, str):
        raise TypeError(f"scalars must be the name of a cell array, got {name!r}")
    if poly.GetCellData().GetArray(name) is None and name in DISTORTION_ARRAYS:
        size = None
        if name == TEXEL_DENSITY:
            if texture is None:
                raise ValueError(f"{name!r} needs a texture size: pass texture=, or call "
                                 "mesh.texmap.distortion(size=(width, height)) first")
            size = tuple(texture.to_image().dimensions[:2])
        return _cell_scalars(ops.distortion(poly, size=size), surface, name, None)
    array = poly.GetCellData().GetArray(name)
    if array is None:
        raise ValueError(f"mesh has no cell array {name!r}; its cell arrays are "
                         f"{sorted(pv.wrap(poly).cell_data.keys())}")
    values = np.asarray(pv.convert_array(array), dtype=np.float64)
    values = values[surface.cell_of_triangle(np.arange(surface.triangles.shape[0]))]
    finite = np.isfinite(values)
    return np.where(finite, values, values[finite].max() if finite.any() else 0.0)


def _lines(points, pairs):
    cells = np.column_stack([np.full(len(pairs), 2), pairs]).ravel()
    return pv.PolyData(points, lines=cells)


def plot_uv(mesh, *, texture=None, seams=True, show_edges=True, aspect=None,
            edge_color="royalblue", seam_color="red", line_width=1.0, seam_width=2.0,
            plotter=None, show=None, window_size=None, scalars=None, cmap="viridis",
            clim=None):
    """Plot the UV layout: the triangles in texture space, seams highlighted.

    The picture is texture space seen from the front, u to the right and v up,
    with the unit square outlined in gray. Coordinates outside [0, 1] (the
    ``u + 1`` side of a wrapped seam) show the texture repeating, as a
    renderer does. With ``scalars`` the triangles are coloured by a cell
    array, such as the distortion of :meth:`~pvtexmap.accessor.TexmapAccessor.distortion`.

    Parameters
    ----------
    mesh : pyvista.PolyData
        A surface with active texture coordinates.
    texture : str, path, (H, W, C) array, pyvista.Texture or vtkImageData, optional
        An image to draw underneath the layout.
    seams : bool, default: True
        Highlight the seam edges (see :func:`seam_edges`).
    show_edges : bool, default: True
        Draw every triangle edge (turn off for dense meshes).
    aspect : float, optional
        Width over height of the drawn unit square; the texture's aspect
        ratio (so texels are square) or 1 by default.
    edge_color, seam_color : ColorLike, default: "royalblue", "red"
        Colours of the triangle edges and of the seam edges.
    line_width, seam_width : float, default: 1.0, 2.0
        Line widths in pixels.
    plotter : pyvista.Plotter, optional
        Draw into this plotter's active renderer instead of a new one.
    show : bool, optional
        Call ``plotter.show()``; by default only when the plotter is new.
    window_size : (int, int), optional
        Size of a new plotter's window, (600, 600) by default.
    scalars : str, optional
        A cell array to colour the triangles by: ``"UV Angle Distortion"``,
        ``"UV Area Distortion"``, ``"UV Mirrored"`` and ``"Texel Density"``
        are computed when the mesh lacks them (the texel density for the
        ``texture``'s size), any other must be on the mesh (``"Chart Ids"``,
        ...). Infinite values are drawn as the largest finite one.
    cmap : str, default: "viridis"
        Colour map of ``scalars``.
    clim : (float, float), optional
        Colour range of ``scalars``; their range by default.

    Returns
    -------
    pyvista.Plotter
        The plotter drawn into.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import checker, plot_uv
    >>> sphere = pv.Sphere(theta_resolution=16, phi_resolution=8, direction=(0, 1, 0))
    >>> pl = plot_uv(sphere.texmap.spherical(), texture=checker(256, 128), show=False)
    >>> pl.close()
    >>> pl = plot_uv(sphere.texmap.spherical(), scalars="UV Angle Distortion", clim=(1, 3),
    ...              show=False)
    >>> pl.close()
    """
    _, surface = _surface(mesh)
    uv = np.asarray(surface.texture_coordinates(), dtype=np.float64)
    tex = None if texture is None else _as_texture(texture)
    colors = None if scalars is None else _cell_scalars(mesh, surface, scalars, tex)
    if aspect is None:
        dims = tex.to_image().dimensions if tex is not None else (1, 1)
        aspect = dims[0] / dims[1]
    aspect = float(aspect)
    if not (np.isfinite(aspect) and aspect > 0):
        raise ValueError(f"aspect must be a positive number, got {aspect}")
    scale = np.array([aspect, 1.0, 1.0])
    pl, made = _start(plotter, window_size)

    def flat(coords, z):
        return np.column_stack([coords, np.full(len(coords), z)]) * scale

    layout = pv.PolyData.from_regular_faces(flat(uv, 0.0), surface.triangles)
    if colors is not None:
        layout.cell_data[scalars] = colors
        pl.add_mesh(layout, scalars=scalars, cmap=cmap, clim=clim, lighting=False,
                    scalar_bar_args={"title": scalars})
    elif tex is None:
        pl.add_mesh(layout, color="white", lighting=False)
    if tex is not None:
        lo = np.minimum(uv.min(axis=0), 0.0)
        hi = np.maximum(uv.max(axis=0), 1.0)
        corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
        under = pv.PolyData(flat(corners, -2e-3), faces=[4, 0, 1, 2, 3])
        under.active_texture_coordinates = corners.astype(np.float32)
        pl.add_mesh(under, texture=tex, lighting=False)
    if show_edges:
        edges = layout.extract_all_edges()
        edges.points[:, 2] = 1e-3
        pl.add_mesh(edges, color=edge_color, line_width=line_width, lighting=False)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    pl.add_mesh(_lines(flat(square, 1e-3), np.array([[0, 1], [1, 2], [2, 3], [3, 0]])),
                color="gray", line_width=1.0, lighting=False)
    if seams:
        cut = seam_edges(mesh)
        if len(cut):
            pl.add_mesh(_lines(flat(uv, 2e-3), cut), color=seam_color, line_width=seam_width,
                        lighting=False)
    pl.view_xy()
    pl.enable_parallel_projection()
    pl.reset_camera()
    return _finish(pl, made, show)


# ---------------------------------------------------------------------------
# Tangent frames and normals
# ---------------------------------------------------------------------------


def _frames(poly, surface):
    """(T, B, N) per point, each (N, 3) float64 unit vectors."""
    tangents = surface.point_array("tangents")
    if tangents is None:
        raise OptionError("mesh has no tangents", advice="tangents")
    tangents = np.asarray(tangents, dtype=np.float64)[:, :3]
    normals = surface.point_array("normals")
    normals = np.asarray(poly.point_normals if normals is None else normals, dtype=np.float64)
    pd = poly.point_data
    if BITANGENTS in pd:
        bitangents = np.asarray(pd[BITANGENTS], dtype=np.float64)
    else:
        w = np.asarray(pd[HANDEDNESS], dtype=np.float64) if HANDEDNESS in pd else 1.0
        bitangents = np.cross(normals, tangents) * np.reshape(w, (-1, 1))
    return tangents, bitangents, normals


def _arrow_glyphs(points, directions, length):
    cloud = pv.PolyData(points)
    cloud.point_data.set_array(directions, "direction")
    arrow = pv.Arrow(tip_length=0.3, tip_radius=0.12, shaft_radius=0.04,
                     tip_resolution=8, shaft_resolution=8)
    return cloud.glyph(orient="direction", scale=False, factor=length, geom=arrow)


def plot_frames(mesh, *, n_frames=200, point_ids=None, scale=None, show_mesh=True,
                texture=None, plotter=None, show=None, window_size=None):
    """Plot tangent frames as arrows: T red, B green, N blue.

    Parameters
    ----------
    mesh : pyvista.PolyData
        A surface with active tangents (``mesh.texmap.tangents()``). The
        bitangents are ``"Bitangents"`` if present, else
        ``w * cross(N, T)`` with ``w`` from ``"Tangent Handedness"`` (+1 when
        absent).
    n_frames : int, default: 200
        How many points get a frame, unless ``point_ids``: evenly spaced ids,
        one per position (the copies of a split point are skipped).
    point_ids : sequence[int], optional
        The points to draw frames at.
    scale : float, optional
        Arrow length; 5 % of the mesh's bounding-box diagonal by default.
    show_mesh : bool, default: True
        Draw the surface under the arrows.
    texture : texture, optional
        Texture the surface with this image (for example
        :func:`pvtexmap.textures.checker`), so the frames can be read against
        the UV directions.
    plotter : pyvista.Plotter, optional
        Draw into this plotter's active renderer instead of a new one.
    show : bool, optional
        Call ``plotter.show()``; by default only when the plotter is new.
    window_size : (int, int), optional
        Size of a new plotter's window, (600, 600) by default.

    Returns
    -------
    pyvista.Plotter
        The plotter drawn into.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import plot_frames
    >>> sphere = pv.Sphere(theta_resolution=12, phi_resolution=12).texmap.spherical()
    >>> pl = plot_frames(sphere.texmap.tangents(), n_frames=50, show=False)
    >>> pl.close()
    """
    poly, surface = _surface(mesh)
    tangents, bitangents, normals = _frames(poly, surface)
    n = surface.n_points
    if point_ids is None:
        if int(n_frames) < 1:
            raise ValueError(f"n_frames must be at least 1, got {n_frames}")
        # evenly spaced ids, one per position (split copies would pile up on seams)
        _, first = np.unique(surface.points, axis=0, return_index=True)
        candidates = np.sort(first)
        picks = np.linspace(0, len(candidates) - 1, min(int(n_frames), len(candidates)))
        ids = candidates[np.unique(picks.round().astype(np.int64))]
    else:
        ids = np.unique(np.asarray(point_ids, dtype=np.int64).ravel())
        if ids.size == 0 or ids.min() < 0 or ids.max() >= n:
            raise ValueError(f"point_ids must be non-empty ids in 0..{n - 1}")
    length = 0.05 * poly.length if scale is None else float(scale)
    if not length > 0:
        raise ValueError(f"scale must be positive, got {scale}")
    pl, made = _start(plotter, window_size)
    if show_mesh:
        if texture is None:
            pl.add_mesh(poly, color="lightgray", scalars=None, opacity=1.0)
        else:
            pl.add_mesh(poly, texture=_as_texture(texture), scalars=None)
    points = surface.points[ids]
    for vectors, color in ((tangents, "red"), (bitangents, "green"), (normals, "blue")):
        pl.add_mesh(_arrow_glyphs(points, vectors[ids], length), color=color,
                    scalars=None)
    pl.reset_camera()
    return _finish(pl, made, show)


def _with_normals(poly, normals):
    """A shallow copy whose active normals are ``normals`` (N, 3)."""
    out = poly.copy(deep=False)
    out.point_data.set_array(np.asarray(normals, dtype=np.float32), NORMALS)
    out.point_data.active_normals_name = NORMALS
    return out


def _add_shaded(pl, poly, style, color, texture):
    if style == "rgb":
        rgb = np.clip(np.rint((poly.point_data.active_normals * 0.5 + 0.5) * 255), 0, 255)
        pl.add_mesh(poly, scalars=rgb.astype(np.uint8), rgb=True, lighting=False)
    elif texture is None:
        pl.add_mesh(poly, color=color, scalars=None, interpolation="phong")
    else:
        pl.add_mesh(poly, texture=texture, scalars=None, interpolation="phong")


def plot_normals(before, after=None, *, style="shaded", labels=("before", "after"),
                 color="white", texture=None, plotter=None, show=None, window_size=None):
    """Two renders side by side, each lit with its own point normals.

    Use it to see what :meth:`~pvtexmap.accessor.TexmapAccessor.apply_normal_map`
    did: the geometric normals on the left, the perturbed ones on the right.
    The cameras are linked.

    Parameters
    ----------
    before : pyvista.PolyData
        The mesh with the first normals. With ``after`` omitted, it must be
        the output of ``apply_normal_map``: the left side then uses its
        ``"Geometric Normals"``, the right its active normals.
    after : pyvista.PolyData, optional
        The mesh with the second normals.
    style : {"shaded", "rgb"}, default: "shaded"
        ``"shaded"`` lights each surface (Phong, the point normals
        interpolated); ``"rgb"`` colours it by ``n * 0.5 + 0.5``, unlit, like a
        world-space normal map.
    labels : (str, str), default: ("before", "after")
        Titles of the two views.
    color : ColorLike, default: "white"
        Surface colour for ``style="shaded"``.
    texture : texture, optional
        A colour texture for ``style="shaded"``.
    plotter : pyvista.Plotter, optional
        A plotter with (at least) two subplots side by side to draw into.
    show : bool, optional
        Call ``plotter.show()``; by default only when the plotter is new.
    window_size : (int, int), optional
        Size of a new plotter's window, (1000, 500) by default.

    Returns
    -------
    pyvista.Plotter
        The plotter drawn into.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import plot_normals
    >>> smooth = pv.Sphere().compute_normals()
    >>> faceted = pv.Sphere().compute_normals(feature_angle=1.0)
    >>> pl = plot_normals(smooth, faceted, labels=("smooth", "split"), show=False)
    >>> pl.close()
    """
    style = as_choice(style, "style", ("shaded", "rgb"))
    left, _ = _surface(before)  # its checks
    if after is None:
        if GEOMETRIC_NORMALS not in left.point_data:
            raise ValueError(
                "with one mesh, plot_normals needs its 'Geometric Normals' (the output of "
                "mesh.texmap.apply_normal_map()); or pass the two meshes to compare"
            )
        right = left
        left = _with_normals(left, left.point_data[GEOMETRIC_NORMALS])
    else:
        right, _ = _surface(after)
    sides = []
    for poly in (left, right):
        normals = poly.point_data.active_normals
        if normals is None:
            raise ValueError(
                "a mesh has no point normals; compute them first "
                "(mesh.compute_normals() or mesh.texmap.tangents())"
            )
        sides.append(_with_normals(poly, normals))
    if len(labels) != 2:
        raise ValueError(f"labels must be two strings, got {labels!r}")
    tex = None if texture is None else _as_texture(texture)
    pl, made = _start(plotter, window_size, panels=2)
    for column, (poly, label) in enumerate(zip(sides, labels)):
        pl.subplot(0, column)
        _add_shaded(pl, poly, style, color, tex)
        pl.add_text(str(label), font_size=12)
    pl.link_views()
    pl.subplot(0, 0)
    pl.reset_camera()
    return _finish(pl, made, show)


# ---------------------------------------------------------------------------
# Normal mapping on the GPU
# ---------------------------------------------------------------------------

# The vertex shader passes the handedness on; VTK's own tags stay in place.
_VS_DEC = "//VTK::Normal::Dec\nin float tangentHandednessMC;\nout float pvtexmapHandedness;\n"
_VS_IMPL = "//VTK::Normal::Impl\n  pvtexmapHandedness = tangentHandednessMC;\n"
_FS_DEC = "//VTK::Normal::Dec\nin float pvtexmapHandedness;\n"
# Before VTK's normal code: keep the interpolated geometric normal (the input
# varying, which VTK's code then shadows with a local of the same name).
_FS_BEFORE = "vec3 pvtexmapNormalVC = normalize(normalVCVSOutput);\n  //VTK::Normal::Impl\n"
# After it: rebuild the mapped normal with B = w * cross(N, T) and override
# VTK's, which used w = +1.
_FS_AFTER = """if (gl_FrontFacing == false) { pvtexmapNormalVC = -pvtexmapNormalVC; }
  vec3 pvtexmapT = tangentVCVSOutput
    - dot(tangentVCVSOutput, pvtexmapNormalVC) * pvtexmapNormalVC;
  pvtexmapT = normalize(pvtexmapT);
  vec3 pvtexmapB = pvtexmapHandedness * cross(pvtexmapNormalVC, pvtexmapT);
  vec3 pvtexmapNTS = texture(normalTex, tcoordVCVSOutput).xyz * 2.0 - 1.0;
  pvtexmapNTS = normalize(pvtexmapNTS * vec3(normalScaleUniform, normalScaleUniform, 1.0));
  normalVCVSOutput = normalize(mat3(pvtexmapT, pvtexmapB, pvtexmapNormalVC) * pvtexmapNTS);
  //VTK::Normal::Impl
"""


def _with_frames(poly, surface):
    """``(poly, surface)`` with tangent frames: :func:`pvtexmap.ops.tangents`' output when
    the mesh has no tangents or no normals (as ``apply_normal_map`` does)."""
    surface.texture_coordinates()  # raises when there are none
    if surface.point_array("tangents") is None or surface.point_array("normals") is None:
        poly = pv.wrap(ops.tangents(poly))
        surface = Surface(poly)
    return poly, surface


def _gpu_input(poly, surface):
    """A shallow copy with float32 tangents and a float32 handedness array."""
    tangents = surface.point_array("tangents")
    out = poly.copy(deep=False)
    pd = out.point_data
    name = out.GetPointData().GetTangents().GetName() or TANGENTS
    pd.set_array(np.ascontiguousarray(tangents[:, :3], dtype=np.float32), name)
    out.GetPointData().SetActiveTangents(name)
    if HANDEDNESS in pd:
        w = np.where(np.asarray(pd[HANDEDNESS]).ravel() < 0, -1.0, 1.0)
    else:
        w = np.ones(out.n_points)
    pd.set_array(w.astype(np.float32), HANDEDNESS)
    return out


def add_normal_mapped_mesh(plotter, mesh, normal_map, *, strength=1.0, convention="opengl",
                           color="white", texture=None, ambient=0.0, diffuse=1.0,
                           specular=0.0, specular_power=20.0):
    """Add a mesh rendered with a tangent-space normal map on the GPU.

    The map goes to VTK's ``vtkProperty.SetNormalTexture`` with the mesh's
    active ``"Tangents"``; shader replacements pass ``"Tangent Handedness"``
    to the shader and build ``B = w * cross(N, T)``, so mirrored UV charts
    render the right way (VTK alone uses ``cross(N, T)``). The result is what
    :meth:`~pvtexmap.accessor.TexmapAccessor.apply_normal_map` computes per
    point, evaluated per pixel.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter; the mesh goes into its active renderer.
    mesh : pyvista.PolyData
        A surface with texture coordinates. Its tangents and point normals
        are used when it has them (without ``"Tangent Handedness"`` every
        frame is taken as right-handed); otherwise
        :meth:`~pvtexmap.accessor.TexmapAccessor.tangents` computes them first.
    normal_map : str, path, (H, W, C) array, pyvista.Texture or vtkImageData
        The tangent-space normal map, ``(128, 128, 255)`` being flat.
    strength : float, default: 1.0
        Scales the map's x and y before renormalizing (``normalScale``).
    convention : {"opengl", "directx"}, default: "opengl"
        Green up (OpenGL) or green down (DirectX, flipped on upload).
    color : ColorLike, default: "white"
        Surface colour.
    texture : texture, optional
        A colour texture (on the same texture coordinates).
    ambient, diffuse, specular, specular_power : float, default: 0, 1, 0, 20
        Lighting coefficients of the surface (Phong; PyVista's defaults).

    Returns
    -------
    pyvista.Actor
        The actor added.

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import add_normal_mapped_mesh
    >>> plane = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
    >>> plane = plane.texmap.planar().texmap.tangents()
    >>> flat = np.full((8, 8, 3), (128, 128, 255), dtype=np.uint8)
    >>> pl = pv.Plotter(off_screen=True)
    >>> actor = add_normal_mapped_mesh(pl, plane, flat)
    >>> pl.close()
    """
    if not isinstance(plotter, pv.Plotter):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    convention = as_choice(convention, "convention", CONVENTIONS)
    strength = float(strength)
    if not np.isfinite(strength) or strength < 0:
        raise ValueError(f"strength must be a finite number >= 0, got {strength}")
    data = _gpu_input(*_with_frames(*_surface(mesh)))
    normal_texture = _as_texture(normal_map, normal_map=True,
                                 flip_green=convention == "directx")

    mapper = vtkPolyDataMapper()
    mapper.SetInputData(data)
    mapper.ScalarVisibilityOff()
    mapper.MapDataArrayToVertexAttribute(
        "tangentHandednessMC", HANDEDNESS, vtkDataObject.FIELD_ASSOCIATION_POINTS, -1
    )
    prop = pv.Property(color=color, ambient=ambient, diffuse=diffuse, specular=specular,
                       specular_power=specular_power, interpolation="phong")
    prop.SetNormalTexture(normal_texture)
    prop.SetNormalScale(strength)
    actor = pv.Actor(prop=prop)
    actor.SetMapper(mapper)
    if texture is not None:
        actor.SetTexture(_as_texture(texture))
    actor.add_shader_replacement("vertex", "//VTK::Normal::Dec", _VS_DEC)
    actor.add_shader_replacement("vertex", "//VTK::Normal::Impl", _VS_IMPL)
    actor.add_shader_replacement("fragment", "//VTK::Normal::Dec", _FS_DEC)
    actor.add_shader_replacement("fragment", "//VTK::Normal::Impl", _FS_BEFORE)
    actor.add_shader_replacement("fragment", "//VTK::Normal::Impl", _FS_AFTER,
                                 replace_first=False)
    plotter.add_actor(actor, reset_camera=False)
    return actor


def add_textured_mesh(plotter, textured_mesh, *, smooth_shading=True):
    """Add a textured mesh (what :func:`pvtexmap.read` returns): one actor per material.

    Each material's cells (its ``"Material Ids"``) are drawn with its base
    colour and texture, sampled as the material says (nearest and clamped
    for a colour table, as ``mesh.texmap.save(scalars=...)`` writes one);
    a material with a normal map goes through :func:`add_normal_mapped_mesh`
    with its ``normal_scale`` as the strength. The alpha mode is drawn
    (:meth:`pvtexmap.textured.Material.appearance`): ``"opaque"`` ignores
    alpha, ``"mask"`` shows what reaches the cutoff and hides the rest,
    ``"blend"`` blends; a material that is not double sided has its back
    faces culled.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter; the actors go into its active renderer.
    textured_mesh : pvtexmap.textured.TexturedMesh or (mesh, materials)
    smooth_shading : bool, default: True
        Interpolate the point normals (Phong) on materials without a normal map.

    Returns
    -------
    list of pyvista.Actor
        One per material that has cells (and is not masked away whole).

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import add_textured_mesh, checker
    >>> from pvtexmap.textured import Material, TexturedMesh
    >>> globe = pv.Sphere().texmap.spherical(up="z")
    >>> pl = pv.Plotter(off_screen=True)
    >>> actors = add_textured_mesh(pl, TexturedMesh(globe, [Material(texture=checker(64, 32))]))
    >>> len(actors)
    1
    >>> pl.close()
    """
    if not isinstance(plotter, pv.Plotter):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    mesh, materials = as_textured_mesh(textured_mesh, alone="plotter.add_mesh(mesh)")
    mesh = pv.wrap(as_polydata(mesh))
    ids = mesh.cell_data.get(MATERIAL_IDS)
    if ids is None and len(materials) > 1:
        raise ValueError(f"{len(materials)} materials need a {MATERIAL_IDS!r} cell array")
    actors = []
    for index, material in enumerate(materials):
        if ids is None:
            part = mesh
        else:
            rows = np.flatnonzero(np.asarray(ids) == index)
            if rows.size == 0:
                continue
            part = mesh.extract_cells(rows).extract_surface(algorithm="dataset_surface")
        image, opacity = material.appearance()  # its alpha mode, drawn by blending
        if opacity == 0.0:
            continue  # masked away whole
        texture = None
        if image is not None:
            texture = _as_texture(image)
            texture.interpolate = material.method != "nearest"
            texture.repeat = material.wrap != "clamp"
        color = material.base_color[:3]
        if material.normal_map is not None:
            actor = add_normal_mapped_mesh(plotter, part, material.normal_map,
                                           strength=max(material.normal_scale, 0.0),
                                           color=color, texture=texture)
            actor.prop.opacity = opacity
        else:
            actor = plotter.add_mesh(part, texture=texture, color=color, opacity=opacity,
                                     scalars=None, smooth_shading=smooth_shading,
                                     reset_camera=False)
        actor.prop.backface_culling = not material.double_sided
        actors.append(actor)
    plotter.reset_camera()
    return actors


def plot_normal_map(mesh, normal_map, *, strength=1.0, convention="opengl", compare=True,
                    labels=("CPU: apply_normal_map", "GPU: normal texture"), color="white",
                    plotter=None, show=None, window_size=None):
    """Render a normal-mapped mesh on the GPU, optionally next to the CPU result.

    Parameters
    ----------
    mesh : pyvista.PolyData
        A surface with texture coordinates; its tangent frames are computed
        first when it has none (as ``apply_normal_map`` does).
    normal_map : str, path, (H, W, C) array, pyvista.Texture or vtkImageData
        The tangent-space normal map. The CPU side applies it per point, so
        detail finer than the mesh shows only on the GPU side.
    strength : float, default: 1.0
        Scales the map's x and y before renormalizing.
    convention : {"opengl", "directx"}, default: "opengl"
        Green up or green down.
    compare : bool, default: True
        Left: the mesh with ``mesh.texmap.apply_normal_map(...)`` normals
        (per point, Phong-interpolated); right: the GPU render of
        :func:`add_normal_mapped_mesh` (per pixel). Cameras are linked.
        ``False`` draws the GPU render alone.
    labels : (str, str)
        Titles of the two views with ``compare``.
    color : ColorLike, default: "white"
        Surface colour.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (with two subplots side by side for ``compare``).
    show : bool, optional
        Call ``plotter.show()``; by default only when the plotter is new.
    window_size : (int, int), optional
        Size of a new plotter's window.

    Returns
    -------
    pyvista.Plotter
        The plotter drawn into.

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import plot_normal_map
    >>> plane = pv.Plane(i_resolution=8, j_resolution=8).triangulate()
    >>> plane = plane.texmap.planar().texmap.tangents()
    >>> flat = np.full((8, 8, 3), (128, 128, 255), dtype=np.uint8)
    >>> pl = plot_normal_map(plane, flat, show=False)
    >>> pl.close()
    """
    poly, _ = _with_frames(*_surface(mesh))
    if not compare:
        pl, made = _start(plotter, window_size)
        add_normal_mapped_mesh(pl, poly, normal_map, strength=strength,
                               convention=convention, color=color)
        pl.reset_camera()
        return _finish(pl, made, show)
    if len(labels) != 2:
        raise ValueError(f"labels must be two strings, got {labels!r}")
    cpu = pv.wrap(ops.apply_normal_map(poly, texture=normal_map, strength=strength,
                                       convention=convention))
    pl, made = _start(plotter, window_size, panels=2)
    pl.subplot(0, 0)
    _add_shaded(pl, _with_normals(cpu, cpu.point_data.active_normals), "shaded", color, None)
    pl.add_text(str(labels[0]), font_size=12)
    pl.subplot(0, 1)
    add_normal_mapped_mesh(pl, poly, normal_map, strength=strength, convention=convention,
                           color=color)
    pl.add_text(str(labels[1]), font_size=12)
    pl.link_views()
    pl.subplot(0, 0)
    pl.reset_camera()
    return _finish(pl, made, show)


# ---------------------------------------------------------------------------
# 1-D and 3-D textures, sampled per pixel on the GPU
# ---------------------------------------------------------------------------

GPU_METHODS = ("nearest", "linear")  # what a GPU's texture unit filters (no cubic)
# the largest 3-D texture side taken: what desktop GPUs of the last decade hold (OpenGL
# itself promises 256); a larger volume is refused before anything is uploaded
MAX_3D_SIDE = 2048
# vtkTexture and vtkTextureObject number their wraps alike
_WRAP_MODES = {"clamp": vtkTextureObject.ClampToEdge, "repeat": vtkTextureObject.Repeat,
               "mirror": vtkTextureObject.MirroredRepeat}
_UVW = "pvtexmap volume coordinates"  # the GPU input's (N, 3) attribute: not a user array

# The vertex shader passes the (u, v, w) attribute on; the fragment shader looks the
# volume up and makes it the surface colour before VTK's lighting uses it.
_VS_UVW_DEC = "//VTK::TCoord::Dec\nin vec3 pvtexmapUVWMC;\nout vec3 pvtexmapUVW;\n"
_VS_UVW_IMPL = "//VTK::TCoord::Impl\n  pvtexmapUVW = pvtexmapUVWMC;\n"
_SAMPLER = "pvtexmapVolume"  # VTK declares a property's textures 2-D: made 3-D after it
_FS_UVW_DEC = "//VTK::TCoord::Dec\nin vec3 pvtexmapUVW;\n"
_FS_UVW_COLOR = f"""vec4 pvtexmapTexel = texture({_SAMPLER}, pvtexmapUVW);
  ambientColor = ambientIntensity * pvtexmapTexel.rgb;
  diffuseColor = diffuseIntensity * pvtexmapTexel.rgb;
  opacity = opacity * pvtexmapTexel.a;
  //VTK::Light::Impl
"""


def _gpu_method(method):
    """``"nearest"`` or ``"linear"``; the sampler's names of linear filtering
    (``"bilinear"``, ``"trilinear"``) are accepted."""
    if isinstance(method, str) and METHOD_ALIASES.get(method, method) == "bilinear":
        return "linear"
    return as_choice(method, "method", GPU_METHODS)


def _check_plotter(plotter):
    if not isinstance(plotter, pv.Plotter):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")


def _coordinates(poly, components, fix):
    """The active texture coordinates of ``poly``, checked to have ``components``
    components and finite values, as (N, components) float32; ``fix`` says what to do."""
    array = poly.GetPointData().GetTCoords()
    if array is None:
        raise ValueError(f"mesh has no texture coordinates; {fix}")
    found = array.GetNumberOfComponents()
    if found != components:
        raise ValueError(f"the mesh's texture coordinates {array.GetName()!r} have {found} "
                         f"component(s), a {components}-D texture needs {components}; {fix}")
    coords = np.asarray(pv.convert_array(array), dtype=np.float32).reshape(-1, components)
    if not np.isfinite(coords).all():
        raise ValueError(f"the mesh's texture coordinates {array.GetName()!r} hold NaN or "
                         f"infinite values; {fix}")
    return coords


def add_1d_textured_mesh(plotter, mesh, texture, *, method="nearest", wrap="clamp",
                         **options):
    """Add a mesh coloured by a 1-D texture, looked up per pixel on the GPU.

    The mesh's 1-component texture coordinate u is interpolated across each
    triangle and the texture sampled at every pixel (VTK's "interpolate
    scalars before mapping", for any texture): iso-bands and contour lines
    keep sharp edges exactly where the field says, which colours
    interpolated between points cannot draw. Texel ``i`` of ``N`` covers
    ``i/N <= u < (i + 1)/N``, its centre at ``(i + 0.5)/N``.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter; the mesh goes into its active renderer.
    mesh : pyvista.PolyData
        A surface whose active texture coordinates have one component (u),
        as :meth:`~pvtexmap.accessor.TexmapAccessor.scalar_coordinates` makes
        them.
    texture : array, str, path, matplotlib colormap or pyvista.LookupTable
        An (N,), (N, C) or (1, N, C) array of uint8, uint16 or float texels
        (1 to 4 channels), such as :func:`pvtexmap.textures.bands` makes; a
        matplotlib colour-map name or colormap (256 colours); a
        ``pyvista.LookupTable`` (its colours); or an image file of height 1
        (see :func:`pvtexmap.imagedata.read_texture_1d`).
    method : {"nearest", "linear"}, default: "nearest"
        ``"nearest"`` draws each texel as a band with sharp edges;
        ``"linear"`` (or the sampler's ``"bilinear"``) blends neighbouring
        texels, a smooth colour map. GPUs filter no other way: sample on the
        CPU for cubic.
    wrap : {"clamp", "repeat", "mirror"}, default: "clamp"
        How u outside [0, 1] is drawn: the end texels extend, the texture
        tiles, or it is mirrored every other tile.
    **options
        Passed on to :meth:`pyvista.Plotter.add_mesh` (``lighting``,
        ``smooth_shading``, ``opacity``, ...).

    Returns
    -------
    pyvista.Actor
        The actor added.

    Examples
    --------
    Four bands along x on a plane:

    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import add_1d_textured_mesh
    >>> plane = pv.Plane(i_resolution=2, j_resolution=2).triangulate()
    >>> plane.point_data.set_array(plane.points[:, 0] + 0.5, "u")
    >>> plane.point_data.active_texture_coordinates_name = "u"
    >>> bands = np.array([[230, 230, 230], [40, 40, 40]] * 2, dtype=np.uint8)
    >>> pl = pv.Plotter(off_screen=True)
    >>> actor = add_1d_textured_mesh(pl, plane, bands, lighting=False)
    >>> actor.texture.interpolate
    False
    >>> pl.close()
    """
    _check_plotter(plotter)
    method = _gpu_method(method)
    wrap = as_choice(wrap, "wrap", WRAPS)
    poly = pv.wrap(as_polydata(mesh))
    _coordinates(poly, 1, "call mesh.texmap.scalar_coordinates() first")
    texture = _gpu_texture(as_texture(read_texture_1d(texture), 1)[0], method, wrap)
    return plotter.add_mesh(poly, texture=texture, scalars=None, **options)


def _gpu_texture(pixels, method, wrap):
    """A ``pyvista.Texture`` of checked (H, W, C) pixels, filtered and wrapped so."""
    texture = _as_texture(pixels)
    texture.interpolate = method == "linear"
    texture.SetWrap(_WRAP_MODES[wrap])
    return texture


def _volume_texels(values, cmap, clim):
    """(D, H, W, 4) RGBA texels as OpenGL stores them (the first row of a slice at v = 0),
    uint8 or float32 in [0, 1], from checked (D, H, W, C) values (row 0 of a slice on
    top): through ``cmap`` (one component), else as image values."""
    depth, height, width = values.shape[:3]
    if max(depth, height, width) > MAX_3D_SIDE:
        raise ValueError(f"the volume is {width} x {height} x {depth} texels; the GPU takes "
                         f"at most {MAX_3D_SIDE} a side: resample it first")
    if cmap is not None:
        if values.shape[3] != 1:
            raise ValueError(f"cmap colours a volume of one component, this one has "
                             f"{values.shape[3]}; leave out cmap to show its colours")
        scalar = values[..., 0].astype(np.float64)
        low, high = (scalar.min(), scalar.max()) if clim is None else map(float, clim)
        table = color_table(cmap)
        where = np.clip((scalar - low) / ((high - low) or 1.0), 0.0, 1.0) * (len(table) - 1)
        values = table[np.rint(where).astype(np.int64)]
    elif values.dtype != np.uint8:
        if values.dtype.kind == "f" and (values.min() < 0.0 or values.max() > 1.0):
            raise ValueError(f"the volume's values run from {values.min():g} to "
                             f"{values.max():g}, but float colours run from 0 to 1; pass "
                             "cmap (and clim) to colour the values")
        values = (values / full_scale(values.dtype)).astype(np.float32)
    full = values.dtype.type(full_scale(values.dtype))
    gray = values.shape[3] <= 2
    rgba = np.empty((depth, height, width, 4), dtype=values.dtype)
    rgba[..., :3] = values[..., :1] if gray else values[..., :3]
    rgba[..., 3] = values[..., -1] if values.shape[3] in (2, 4) else full
    return rgba[:, ::-1]


class _VolumeTexture:
    """The 3-D texture an actor is drawn with: a ``vtkTextureObject`` uploaded in the
    plotter's render window when a render starts after it was given texels, and held by
    a ``vtkOpenGLTexture`` that the actor's property binds around each draw and lets go
    of after it, as VTK does its own textures (so any number of them can be drawn)."""

    def __init__(self, plotter, texels, method, wrap):
        self.plotter = plotter
        self.texture = vtkTextureObject()
        self.filtering = vtkTextureObject.Linear if method == "linear" else vtkTextureObject.Nearest
        self.wrap = _WRAP_MODES[wrap]
        self.holder = vtkOpenGLTexture()
        self.holder.SetTextureObject(self.texture)
        self.holder.SetInterpolate(method == "linear")
        self.holder.SetWrap(self.wrap)
        self.update(texels)
        plotter.renderer.AddObserver(vtkCommand.StartEvent, lambda *_: self._upload())

    def update(self, texels):
        """Draw with these (D, H, W, 4) texels from the next render on."""
        self.texels = np.ascontiguousarray(texels)
        self.window = None

    def _upload(self):
        window = self.plotter.render_window
        if self.window is window:
            return
        depth, height, width = self.texels.shape[:3]
        kind = VTK_UNSIGNED_CHAR if self.texels.dtype == np.uint8 else VTK_FLOAT
        self.texture.SetContext(window)
        self.texture.Create3DFromRaw(width, height, depth, 4, kind, self.texels)
        self.texture.SetMinificationFilter(self.filtering)
        self.texture.SetMagnificationFilter(self.filtering)
        for axis in ("S", "T", "R"):
            getattr(self.texture, f"SetWrap{axis}")(self.wrap)
        self.window = window


def _volume_actor(plotter, poly, texels, uvw, *, method, wrap, lighting):
    """An actor drawing ``poly`` with (D, H, W, 4) ``texels`` at the (N, 3) ``uvw`` and
    the :class:`_VolumeTexture` it binds."""
    data = poly.copy(deep=False)
    data.point_data.set_array(uvw, _UVW)
    # no 2-D coordinates: VTK would look the (3-D) texture up at them itself
    data.GetPointData().SetActiveAttribute(-1, vtkDataSetAttributes.TCOORDS)
    mapper = vtkPolyDataMapper()
    mapper.SetInputData(data)
    mapper.ScalarVisibilityOff()
    mapper.MapDataArrayToVertexAttribute("pvtexmapUVWMC", _UVW,
                                         vtkDataObject.FIELD_ASSOCIATION_POINTS, -1)
    volume = _VolumeTexture(plotter, texels, method, wrap)
    prop = pv.Property(**lighting)
    prop.SetTexture(_SAMPLER, volume.holder)  # VTK binds it and sets the sampler's unit
    actor = pv.Actor(prop=prop)
    actor.SetMapper(mapper)
    actor.add_shader_replacement("vertex", "//VTK::TCoord::Dec", _VS_UVW_DEC)
    actor.add_shader_replacement("vertex", "//VTK::TCoord::Impl", _VS_UVW_IMPL)
    actor.add_shader_replacement("fragment", "//VTK::TCoord::Dec", _FS_UVW_DEC)
    actor.add_shader_replacement("fragment", f"uniform sampler2D {_SAMPLER};",
                                 f"uniform sampler3D {_SAMPLER};", replace_first=False)
    actor.add_shader_replacement("fragment", "//VTK::Light::Impl", _FS_UVW_COLOR)
    plotter.add_actor(actor, reset_camera=False)
    return actor, volume


def _volume_input(mesh, volume, smooth_shading):
    """``(poly, values, uvw)``: the mesh to draw (with point normals for smooth shading),
    the volume's checked (D, H, W, C) values (row 0 of each slice on top) and the
    (N, 3) float32 texture coordinates of the mesh's points in them."""
    poly = pv.wrap(as_polydata(mesh))
    if smooth_shading and poly.point_data.active_normals is None:
        poly = poly.compute_normals(cell_normals=False, split_vertices=False)
    if isinstance(volume, vtkImageData):
        placed = read_volume(volume)
        values = placed.values
        uvw, _ = world_coordinates(poly.points, values.shape[:3], **placed.placement())
        uvw = uvw.astype(np.float32)
    else:
        uvw = _coordinates(poly, 3, "call mesh.texmap.solid() first, or pass the volume as "
                                    "a pyvista.ImageData to sample it at the points' positions")
        values = volume
    return poly, as_texture(values, 3, "volume"), uvw


def add_3d_textured_mesh(plotter, mesh, volume, *, method="linear", wrap="clamp", cmap=None,
                         clim=None, smooth_shading=True, ambient=0.0, diffuse=1.0,
                         specular=0.0, specular_power=20.0, lighting=True):
    """Add a mesh coloured by a 3-D texture (a volume), looked up per pixel on the GPU.

    The volume becomes an OpenGL 3-D texture and a shader looks it up at
    every pixel's (u, v, w), interpolated across the triangle: a solid
    texture (wood, marble) or a scan painted onto a surface shows the
    volume's own detail, not colours blurred between the mesh's points.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter; the mesh goes into its active renderer.
    mesh : pyvista.PolyData
        The surface. With a volume array its active texture coordinates must
        have three components (u, v, w), as
        :meth:`~pvtexmap.accessor.TexmapAccessor.solid` makes them.
    volume : (D, H, W) or (D, H, W, C) array, or pyvista.ImageData / vtkImageData
        An array: D slices of H x W texels (uint8, uint16 or float in
        [0, 1], 1 to 4 channels), each slice an image with row 0 at its top
        (v = 1); w = 0 at the first slice, 1 at the last, texel centres at
        ``(k + 0.5)/D``. An image data is sampled at the points' world
        positions instead (its origin, spacing and direction matrix
        honoured: its active point scalars on its grid points, or its
        active cell scalars filling its cells); the mesh needs no texture
        coordinates then.
    method : {"linear", "nearest"}, default: "linear"
        Trilinear interpolation between texels (``"trilinear"`` is accepted
        too), or the texel containing the point.
    wrap : {"clamp", "repeat", "mirror"}, default: "clamp"
        How coordinates outside [0, 1] (points outside an image data) are
        drawn: the edge texels extend, the volume tiles, or it mirrors.
    cmap : str or matplotlib colormap, optional
        Colour a volume of one component through this colour map (over
        ``clim``). The colours are computed per texel and interpolated by
        the GPU. Without it the volume's values are its colours (grey for
        one or two components, alpha last for two or four).
    clim : (float, float), optional
        The values at the ends of ``cmap``; the volume's range by default.
    smooth_shading : bool, default: True
        Light with interpolated point normals (computed when the mesh has
        none); ``False``: per-triangle normals.
    ambient, diffuse, specular, specular_power : float, default: 0, 1, 0, 20
        Lighting coefficients of the surface (PyVista's defaults).
    lighting : bool, default: True
        ``False`` shows the texture's colours unlit.

    Returns
    -------
    pyvista.Actor
        The actor added.

    Examples
    --------
    A volume of 4 coloured slices on a plane whose w runs along x:

    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import add_3d_textured_mesh
    >>> plane = pv.Plane(i_resolution=2, j_resolution=2).triangulate()
    >>> uvw = np.column_stack([plane.points[:, 1], plane.points[:, 1], plane.points[:, 0]])
    >>> plane.point_data.set_array(uvw + 0.5, "uvw")
    >>> plane.point_data.active_texture_coordinates_name = "uvw"
    >>> volume = np.zeros((4, 2, 2, 3), dtype=np.uint8)
    >>> volume[:, :, :, 0] = np.array([0, 80, 160, 240])[:, None, None]
    >>> pl = pv.Plotter(off_screen=True)
    >>> actor = add_3d_textured_mesh(pl, plane, volume, method="nearest")
    >>> pl.close()

    A volume in world space, painted onto one of its own isosurfaces:

    >>> grid = pv.ImageData(dimensions=(20, 20, 20), spacing=(0.1, 0.1, 0.1))
    >>> grid["r"] = np.linalg.norm(grid.points - 0.95, axis=1)
    >>> shell = grid.contour([0.6], scalars="r")
    >>> grid["x"] = grid.points[:, 0]  # now the active scalars: the values painted
    >>> pl = pv.Plotter(off_screen=True)
    >>> actor = add_3d_textured_mesh(pl, shell, grid, cmap="viridis")
    >>> pl.close()
    """
    _check_plotter(plotter)
    method = _gpu_method(method)
    wrap = as_choice(wrap, "wrap", WRAPS)
    poly, values, uvw = _volume_input(mesh, volume, smooth_shading)
    texels = _volume_texels(values, cmap, clim)
    lighting = {"ambient": ambient, "diffuse": diffuse, "specular": specular,
                "specular_power": specular_power, "lighting": lighting,
                "interpolation": "phong" if smooth_shading else "flat"}
    actor, _ = _volume_actor(plotter, poly, texels, uvw, method=method, wrap=wrap,
                             lighting=lighting)
    return actor


def plot_texture(mesh, texture, *, compare=True, method=None, wrap=None, cmap=None, clim=None,
                 labels=("per point", "per pixel (GPU)"), lighting=True, plotter=None,
                 show=None, window_size=None):
    """Draw a mesh with a 1-D or 3-D texture per pixel, optionally beside per-point colours.

    Right (or alone): the GPU render of :func:`add_1d_textured_mesh` (a
    mesh with 1-component texture coordinates) or :func:`add_3d_textured_mesh`
    (3-component coordinates, or a volume in world space). Left, with
    ``compare``: the same texture sampled at the points
    (:meth:`~pvtexmap.accessor.TexmapAccessor.sample`) and interpolated
    between them, which is all per-point colours can show. Cameras are
    linked.

    Parameters
    ----------
    mesh : pyvista.PolyData
        A surface with 1- or 3-component texture coordinates (none needed
        for a ``pyvista.ImageData`` volume).
    texture : array, str, matplotlib colormap, pyvista.LookupTable or pyvista.ImageData
        A 1-D texture (see :func:`add_1d_textured_mesh`) or a volume (see
        :func:`add_3d_textured_mesh`).
    compare : bool, default: True
        Draw the per-point colours beside the per-pixel ones.
    method : {"nearest", "linear"}, optional
        The filter, on both sides: ``"nearest"`` for a 1-D texture (bands),
        ``"linear"`` for a volume by default.
    wrap : {"clamp", "repeat", "mirror"}, default: "clamp"
        Coordinates outside [0, 1].
    cmap : str or matplotlib colormap, optional
        Colour a one-component volume (see :func:`add_3d_textured_mesh`).
    clim : (float, float), optional
        The values at the ends of ``cmap``; the volume's range by default.
    labels : (str, str)
        Titles of the two views with ``compare``.
    lighting : bool, default: True
        ``False`` shows the colours unlit.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (with two subplots side by side for ``compare``).
    show : bool, optional
        Call ``plotter.show()``; by default only when the plotter is new.
    window_size : (int, int), optional
        Size of a new plotter's window.

    Returns
    -------
    pyvista.Plotter
        The plotter drawn into.

    Examples
    --------
    Ten bands of a field on a coarse plane: blurred between the points on the
    left, sharp on the right.

    >>> import pyvista as pv
    >>> from pvtexmap.plotting import plot_texture
    >>> from pvtexmap.textures import bands
    >>> plane = pv.Plane(i_resolution=6, j_resolution=6)
    >>> plane["f"] = plane.points[:, 0] ** 2 + plane.points[:, 1]
    >>> pl = plot_texture(plane.texmap.scalar_coordinates("f"), bands(10), show=False)
    >>> pl.close()
    """
    if len(labels) != 2:
        raise ValueError(f"labels must be two strings, got {labels!r}")
    poly = pv.wrap(as_polydata(mesh))
    tcoords = poly.GetPointData().GetTCoords()
    solid = isinstance(texture, vtkImageData) or (
        tcoords is not None and tcoords.GetNumberOfComponents() == 3)
    if not solid:
        _coordinates(poly, 1, "call mesh.texmap.scalar_coordinates() for a 1-D texture or "
                              "mesh.texmap.solid() for a volume first")
    method = _gpu_method(("linear" if solid else "nearest") if method is None else method)
    wrap = as_choice("clamp" if wrap is None else wrap, "wrap", WRAPS)
    if solid and cmap is not None and clim is None:  # one range for both sides
        values = (read_volume(texture).values if isinstance(texture, vtkImageData)
                  else as_texture(texture, 3, "volume"))
        clim = (float(values.min()), float(values.max()))

    def per_pixel(pl):
        if solid:
            add_3d_textured_mesh(pl, poly, texture, method=method, wrap=wrap, cmap=cmap,
                                 clim=clim, lighting=lighting)
        else:
            add_1d_textured_mesh(pl, poly, texture, method=method, wrap=wrap, lighting=lighting,
                                 smooth_shading=True)

    if not compare:
        pl, made = _start(plotter, window_size)
        per_pixel(pl)
        pl.reset_camera()
        return _finish(pl, made, show)
    sampled = pv.wrap(ops.sample(poly, texture=read_texture_1d(texture) if not solid
                                 else texture, method=method, wrap=wrap))
    name = sampled.point_data.active_scalars_name
    colors = sampled.point_data[name]
    rgb = colors.dtype == np.uint8 and colors.ndim == 2
    if not rgb and cmap is None:  # one channel shown as the GPU shows it: gray
        cmap, clim = "gray", (0.0, full_scale(colors.dtype))
    pl, made = _start(plotter, window_size, panels=2)
    pl.subplot(0, 0)
    pl.add_mesh(sampled, scalars=name, rgb=rgb, cmap=None if rgb else cmap,
                clim=None if rgb else clim, lighting=lighting, smooth_shading=True,
                show_scalar_bar=False)
    pl.add_text(str(labels[0]), font_size=12)
    pl.subplot(0, 1)
    per_pixel(pl)
    pl.add_text(str(labels[1]), font_size=12)
    pl.link_views()
    pl.subplot(0, 0)
    pl.reset_camera()
    return _finish(pl, made, show)


# ---------------------------------------------------------------------------
# Animated textures
# ---------------------------------------------------------------------------


def animate(mesh, series, path, *, times=None, fps=10, method="linear", wrap=None, cmap=None,
            clim=None, plotter=None, window_size=(480, 480), progress=True, **options):
    """Write an animation (GIF or MP4) of a mesh wearing an animated texture.

    One picture per time, the texture of each the series' frame at that
    time (:meth:`pvtexmap.textures.TextureSeries.at`, blended between two
    frames as the series says), drawn per pixel on the GPU: a 1-D texture
    on 1-component texture coordinates (as :func:`add_1d_textured_mesh`),
    an image on 2-component ones, a volume on 3-component ones (as
    :func:`add_3d_textured_mesh`). PyVista's movie writers write the file
    (imageio, and imageio-ffmpeg for MP4: ``pip install 'pvtexmap[animation]'``).

    Parameters
    ----------
    mesh : pyvista.PolyData
        A surface with active texture coordinates of 1, 2 or 3 components.
    series : pvtexmap.textures.TextureSeries, str or sequence
        The animated texture, or what :func:`pvtexmap.imagedata.read_series`
        reads into one (a file pattern, a list of images).
    path : str or os.PathLike
        The file to write: ``.gif``, else a movie (``.mp4``, ...).
    times : (F,) array_like of float, optional
        The time of each picture, each within the series; the series' own
        times (one picture per frame) by default.
    fps : float, default: 10
        Pictures per second.
    method : {"linear", "nearest"}, default: "linear"
        How the GPU filters the texture between texels.
    wrap : {"clamp", "repeat", "mirror"}, optional
        Coordinates outside [0, 1]: ``"repeat"`` for an image, ``"clamp"``
        for a 1-D texture or a volume by default, as the ``add_*`` helpers.
    cmap : str or matplotlib colormap, optional
        Colour a one-component volume through this colour map.
    clim : (float, float), optional
        The values at the ends of ``cmap``: the range of all the frames by
        default, so colours mean the same in every picture.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (its camera, lights and other actors as they
        are; it stays open). By default a new offscreen plotter looking at
        the mesh from the side of +x, +y, +z, closed at the end (kept open
        in a sphinx-gallery build, ``pyvista.BUILDING_GALLERY``, so that
        PyVista's scraper shows the GIF on the example's page).
    window_size : (int, int), default: (480, 480)
        Size of a new plotter's pictures.
    progress : bool, default: True
        Show a progress bar on stderr.
    **options
        Passed on to :meth:`pyvista.Plotter.add_mesh` (``lighting``,
        ``smooth_shading``, ...) for 1-D textures and images.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ValueError
        A time outside the series, frames that do not fit the texture
        coordinates (a volume on 2-component ones, ...).
    ImportError
        imageio (or imageio-ffmpeg, for a movie) is not installed.

    Examples
    --------
    A checker scrolling across a plane, eight pictures:

    >>> import os, tempfile
    >>> import numpy as np
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import animate, checker
    >>> from pvtexmap.textures import TextureSeries
    >>> plane = pv.Plane(i_resolution=2, j_resolution=2).triangulate().texmap.planar()
    >>> board = checker(32, 32, squares=4)
    >>> series = TextureSeries([board, np.roll(board, 8, axis=1)], times=[0.0, 1.0])
    >>> path = os.path.join(tempfile.mkdtemp(), "scroll.gif")
    >>> animate(plane, series, path, times=np.linspace(0, 1, 8), progress=False).name
    'scroll.gif'
    """
    if not isinstance(series, TextureSeries):
        series = read_series(series)
    times = series.times if times is None else np.asarray(times, dtype=np.float64).ravel()
    frames = [series.at(t) for t in times]  # every time checked before anything is drawn
    if not frames:
        raise ValueError("times is empty; give at least one time")
    fps = as_distance(fps, "fps")
    path = Path(path)
    movie = path.suffix.lower() != ".gif"
    for needed in ("imageio",) + (("imageio_ffmpeg",) if movie else ()):
        if importlib.util.find_spec(needed) is None:
            raise ImportError(f"writing {path.name} needs {needed.replace('_', '-')}: pip "
                              f"install {needed.replace('_', '-')}")
    method = _gpu_method(method)
    poly = pv.wrap(as_polydata(mesh))
    tcoords = poly.GetPointData().GetTCoords()
    dims = 2 if tcoords is None else tcoords.GetNumberOfComponents()
    wrap = as_choice(("repeat" if dims == 2 else "clamp") if wrap is None else wrap, "wrap",
                     WRAPS)
    if dims == 3:
        if cmap is not None and clim is None:
            clim = (float(series.frames.min()), float(series.frames.max()))
        poly, _, uvw = _volume_input(poly, frames[0], options.pop("smooth_shading", True))
        draw = [_volume_texels(as_texture(frame, 3, "volume"), cmap, clim) for frame in frames]
    else:
        _coordinates(poly, dims, "map the mesh first (mesh.texmap.planar() for an image, "
                                 "mesh.texmap.scalar_coordinates() for a 1-D texture)")
        draw = [_gpu_texture(as_texture(frame, dims)[0], method, wrap) for frame in frames]
    made = plotter is None
    if made:
        pl = pv.Plotter(off_screen=True, window_size=list(as_size(window_size, "window_size")))
    else:
        _check_plotter(plotter)
        pl = plotter
    try:
        if dims == 3:
            lighting = {"lighting": options.get("lighting", True), "interpolation": "phong"}
            actor, volume = _volume_actor(pl, poly, draw[0], uvw, method=method, wrap=wrap,
                                          lighting=lighting)
            show = volume.update
        else:
            actor = pl.add_mesh(poly, texture=draw[0], scalars=None, **options)
            show = actor.SetTexture
        if made:
            pl.view_isometric()
            pl.reset_camera()
        if movie:
            pl.open_movie(str(path), framerate=fps)
        else:
            pl.open_gif(str(path), fps=fps)
        with ProgressBar("animate") if progress else nullcontext() as bar:
            for number, frame in enumerate(draw, 1):
                show(frame)
                pl.write_frame()
                if bar is not None:
                    bar(number / len(draw), f"picture {number} of {len(draw)}")
        pl.mwriter.close()
    finally:
        # a sphinx-gallery build keeps it for PyVista's scraper, which puts the GIF on the page
        if made and not pv.BUILDING_GALLERY:
            pl.close()
    return path


# ---------------------------------------------------------------------------
# A picture of a mesh
# ---------------------------------------------------------------------------

# the direction from the mesh to the camera of each view, and the up PyVista's
# view_isometric, view_xy, view_xz and view_yz give it
_VIEWS = {"iso": ((1.0, 1.0, 1.0), (0.0, 0.0, 1.0)), "xy": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
          "xz": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)), "yz": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0))}


def _view(view, up, model_up):
    """The direction from the mesh to the camera and the up of the picture."""
    direction, view_up = (np.array(v) for v in _VIEWS[view.lstrip("-")])
    direction = -direction if view.startswith("-") else direction
    chosen = as_direction(model_up if up is None else up, "model_up" if up is None else "up")
    if np.linalg.norm(np.cross(chosen, direction / np.linalg.norm(direction))) > 1e-6:
        return direction, chosen
    if up is not None:
        said = up if isinstance(up, str) else " ".join(f"{float(v):g}" for v in up)
        raise OptionError(f"{OPTION} {said} is the direction the view {view} looks along; "
                          f"choose another {OPTION}", "up")
    return direction, view_up


def _shown_scalars(mesh, scalars, cmap, *, active):
    """The array a picture colours ``mesh`` by (``scalars``, else with ``active`` its active
    scalars) and whether it holds RGB(A) colours, or (None, False)."""
    name = scalars or (active_scalars_name(mesh) if active else None)
    if name is None:
        if cmap is not None:
            raise OptionError(f"give {OPTION} together: the colour map needs an array to "
                              "colour", ("scalars", "cmap"))
        return None, False
    point, cell = array_names(mesh)
    if name not in point + cell:
        raise OptionError(f"the mesh has no point or cell array {name!r}; it has "
                          f"{', '.join(map(repr, point + cell)) or 'none'}", "scalars")
    values = mesh.point_data[name] if name in point else mesh.cell_data[name]
    rgb = values.dtype == np.uint8 and values.ndim == 2 and values.shape[1] in (3, 4)
    if rgb and cmap is not None:
        raise OptionError(f"{name!r} holds RGB colours, shown as they are; {OPTION} colours a "
                          "scalar array", "cmap")
    return name, rgb


def render(mesh, path, *, materials=None, texture=None, normal_map=None, scalars=None,
           cmap=None, view="iso", up=None, model_up="z", zoom=1.0, background=None,
           window_size=(1024, 768), save_camera=None):
    """Render a mesh offscreen to an image file, materials and normal maps included.

    What ``pvtexmap show`` draws. A mesh with ``materials`` is drawn as
    :func:`add_textured_mesh` draws it; ``texture`` and ``normal_map`` give
    it one material instead; a mesh with neither is coloured by ``scalars``,
    else by its active scalars (the colours
    :meth:`~pvtexmap.accessor.TexmapAccessor.sample` writes, for one), uint8
    RGB(A) arrays as they are, other arrays through ``cmap``. The camera
    looks at the whole mesh from ``view``, as PyVista's ``view_xy`` and so
    on place it, then zooms.

    Parameters
    ----------
    mesh : pyvista.PolyData
        A surface (a volume mesh is refused: call ``extract_surface()``
        first). It is not changed.
    path : str or os.PathLike
        The picture to write (``.png``, or another format PyVista's
        ``screenshot`` writes).
    materials : list of pvtexmap.textured.Material, optional
        The mesh's materials, as :func:`pvtexmap.read` returns them beside
        it (their ``"Material Ids"`` cell array says which cells each
        colours).
    texture : str, path, (H, W, C) array, pyvista.Texture or vtkImageData, optional
        Base-colour image, instead of ``materials``.
    normal_map : str, path, (H, W, C) array, pyvista.Texture or vtkImageData, optional
        Tangent-space normal map (rendered on the GPU by
        :func:`add_normal_mapped_mesh`), instead of ``materials``.
    scalars : str, optional
        Colour by this point or cell array instead of the materials.
    cmap : str, optional
        Colour map of the scalars (a matplotlib name); PyVista's by default.
    view : {"iso", "xy", "xz", "yz", "-iso", "-xy", "-xz", "-yz"}, default: "iso"
        Where the camera looks from: iso, or the plane seen (xy from +z, xz
        from -y, yz from +x, as PyVista's ``view_xy``, ``view_xz`` and
        ``view_yz``); a leading ``-`` looks from the other side.
    up : str or (3,) array_like, optional
        The direction that points up in the picture: ``"x"``, ``"y"``,
        ``"z"``, ``"-x"``, ``"-y"``, ``"-z"`` or a vector; it must not be
        the direction the view looks along. None: ``model_up``.
    model_up : str or (3,) array_like, default: "z"
        The mesh's own up, kept up in the picture unless the view looks
        along it (then the up PyVista gives that view): +z as PyVista
        shows a mesh, +y for a glTF or OBJ model.
    zoom : float, default: 1.0
        Magnify the view (2 shows the middle half, as PyVista's
        ``camera.zoom``).
    background : ColorLike, optional
        Background colour: a name (``"white"``) or hex (``"#336699"``);
        PyVista's theme by default.
    window_size : int or (int, int), default: (1024, 768)
        Width and height of the picture in pixels.
    save_camera : str or os.PathLike, optional
        Also write the camera of the picture as a camera file (``.json``,
        ``.yaml`` or ``.yml``, see :func:`pvtexmap.camerafile.save_camera`):
        ``mesh.texmap.project(save_camera)`` then maps the mesh the way the
        picture shows it.

    Returns
    -------
    pvtexmap.camera.Camera
        The camera of the picture, in OpenCV's conventions, with its size.

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> from pvtexmap.plotting import checker, render
    >>> globe = pv.Sphere().texmap.spherical()
    >>> path = os.path.join(tempfile.mkdtemp(), "globe.png")
    >>> camera = render(globe, path, texture=checker(64, 32), view="xy", window_size=(320, 240))
    >>> camera.image_size, os.path.isfile(path)
    ((320, 240), True)
    """
    view = as_choice(view, "view", VIEWS)
    zoom = as_distance(zoom, "zoom")
    width, height = as_size(window_size, "window_size")
    try:
        colour = None if background is None else pv.Color(background)
    except (ValueError, TypeError):
        raise OptionError(f"{OPTION} takes a colour name (white) or hex (#336699), got "
                          f"{background!r}", "background") from None
    direction, picture_up = _view(view, up, model_up)
    poly = pv.wrap(as_polydata(mesh))
    images = texture is not None or normal_map is not None
    if scalars is not None and images:
        raise OptionError(f"{OPTION} colours the mesh by an array; leave out the images",
                          "scalars")
    # a mesh without materials shows its active scalars, as PyVista's plot() does
    name, rgb = _shown_scalars(poly, scalars, cmap, active=materials is None and not images)
    if images or materials is None:
        materials = [Material("material", texture=texture, normal_map=normal_map)]
        poly = poly.copy(deep=False)  # the one material colours every cell
        poly.cell_data.pop(MATERIAL_IDS, None)
    plotter = pv.Plotter(off_screen=True, window_size=[width, height])
    try:
        if colour is not None:
            plotter.set_background(colour)
        if name is not None:
            plotter.add_mesh(poly, scalars=name, rgb=rgb, cmap=cmap, smooth_shading=True)
        else:
            add_textured_mesh(plotter, (poly, materials))
        plotter.view_vector(direction, viewup=picture_up)
        plotter.camera.zoom(zoom)
        camera = (render_camera(plotter) if save_camera is None
                  else camerafile.save_camera(save_camera, plotter))
        plotter.screenshot(path)
    finally:
        plotter.close()
    return camera
