"""The ``mesh.texmap`` accessor on every PyVista dataset and ``pyvista.MultiBlock``.

Registered through the ``pyvista.accessors`` entry point, so it works after
``pip install pvtexmap`` without ``import pvtexmap``. Every method returns a
new mesh and leaves the input unchanged: a ``pyvista.PolyData`` for a
PolyData, and for a ``pyvista.MultiBlock`` (what ``pv.read`` gives for some
files) a new MultiBlock with the method applied to each block.
"""

from __future__ import annotations

import inspect

import pyvista as pv

from . import ops, viewer
from ._progress import ProgressBar
from .operations import PROGRESS, operation
from .names import TCOORDS, TEXTURE_COLORS


def _blocks(multiblock):
    """(path, key, block) of every leaf of a MultiBlock, nested ones included."""
    for index, key in enumerate(multiblock.keys()):
        block = multiblock[index]
        if isinstance(block, pv.MultiBlock):
            for path, inner_key, inner in _blocks(block):
                yield (index, *path), inner_key, inner
        else:
            yield (index,), key, block


def _map_blocks(function, multiblock):
    """A new MultiBlock of the same shape with ``function(block)`` for each dataset."""
    out = pv.MultiBlock()
    for index, key in enumerate(multiblock.keys()):
        block = multiblock[index]
        if isinstance(block, pv.MultiBlock):
            out.append(_map_blocks(function, block), key)
        elif block is None:
            out.append(None, key)
        else:
            try:
                out.append(function(block), key)
            except (TypeError, ValueError) as error:
                raise type(error)(f"block {index} ({key!r}): {error}") from None
    return out


def _run(entry, mesh, progress_bar, kwargs):
    """Apply the ops function of a table entry (with a progress bar if asked); a mesh
    result is wrapped, block by block for a MultiBlock. An operation that makes no mesh
    (a bake's images, a save's files) refuses a MultiBlock, whose blocks would overwrite
    one another's result."""
    if isinstance(mesh, pv.MultiBlock):
        if entry.output != "mesh":
            whole = (f"pvtexmap.ops.{entry.name}(blocks, ...) bakes one image for all of "
                     "them" if entry.output == "image" else
                     "pvtexmap.save((blocks, materials), path) writes them to one file")
            raise TypeError(f"{entry.accessor}() takes one mesh, not a MultiBlock: call it "
                            f"block by block, or {whole} (blocks sharing one atlas, as "
                            "pvtexmap.atlas_many maps them)")
        return _map_blocks(lambda block: _run(entry, block, progress_bar, kwargs), mesh)
    function = entry.ops_function
    if progress_bar:
        with ProgressBar(entry.name) as bar:
            result = function(mesh, progress=bar, **kwargs)
    else:
        result = function(mesh, **kwargs)
    return pv.wrap(result) if entry.output == "mesh" else result


def _operation(method):
    """Make an accessor method the face of the table entry of its name: its Parameters
    section is the table's (:meth:`pvtexmap.operations.Operation.parameters`), put
    before the method's own Returns."""
    entry = operation(method.__name__)
    head, returns, tail = inspect.cleandoc(method.__doc__).partition("\nReturns\n")
    method.__doc__ = (f"{head}\nParameters\n----------\n{entry.parameters('python')}\n"
                      f"{PROGRESS}\n{returns}{tail}")
    return method


def _plot(function, mesh, options):
    """Draw every block of a MultiBlock into one plotter (a dataset: just the call)."""
    if not isinstance(mesh, pv.MultiBlock):
        return function(mesh, **options)
    leaves = [block for _, _, block in _blocks(mesh) if block is not None]
    if not leaves:
        raise ValueError("the MultiBlock has no datasets to plot")
    show = options.pop("show", None)
    plotter = options.pop("plotter", None)
    made = plotter is None
    for block in leaves:
        plotter = function(block, plotter=plotter, show=False, **options)
    if made if show is None else show:
        plotter.show()
    return plotter


@pv.register_dataset_accessor("texmap", pv.DataObject)
class TexmapAccessor:
    """Texture mapping, tangent frames and normal maps for a PyVista mesh.

    Parameters
    ----------
    mesh : pyvista.DataSet or pyvista.MultiBlock
        The mesh; methods need ``pyvista.PolyData`` surfaces (each block of a
        MultiBlock is mapped on its own).

    Examples
    --------
    >>> import pyvista as pv
    >>> mapped = pv.Sphere().texmap.spherical(up="z")
    >>> mapped.active_texture_coordinates.shape[1]
    2
    >>> blocks = pv.MultiBlock([pv.Sphere(), pv.Cube().triangulate()]).texmap.cube()
    >>> [block.active_texture_coordinates is not None for block in blocks]
    [True, True]
    """

    def __init__(self, mesh):
        self._mesh = mesh

    def _apply(self, name, arguments):
        """Run the operation ``name`` with a method's ``locals()``: its options (the
        passed-through keywords of a "mapping" option spread), and ``progress_bar``."""
        entry = operation(name)
        kwargs = entry.keywords({key: value for key, value in arguments.items()
                                 if key not in ("self", "progress_bar")})
        return _run(entry, self._mesh, arguments["progress_bar"], kwargs)

    @_operation
    def planar(self, *, origin=None, point_u=None, point_v=None, name=TCOORDS,
               progress_bar=False):
        """Planar texture coordinates.

        With no arguments the least-squares plane through the points is used:
        u follows the world axis with the largest projection on the plane,
        ``v = cross(normal, u)``, both scaled to [0, 1] over the mesh. With
        ``origin``, ``point_u`` and ``point_v`` they mean what VTK's origin,
        point1 and point2 mean. See :func:`pvtexmap.planar_uv`.

        Returns
        -------
        pyvista.PolyData
            A copy with active ``"Texture Coordinates"``.

        Examples
        --------
        >>> import pyvista as pv
        >>> plane = pv.Plane(i_size=1, j_size=1).texmap.planar()
        >>> plane.active_texture_coordinates.min(), plane.active_texture_coordinates.max()
        (np.float32(0.0), np.float32(1.0))
        """
        return self._apply('planar', locals())

    @_operation
    def spherical(self, *, center=None, up=(0.0, 1.0, 0.0), seam=0.0, split_seams=True,
                  name=TCOORDS, progress_bar=False):
        """Spherical texture coordinates (longitude, latitude) with the seam split.

        For the unit direction d from ``center``, in the frame where ``up`` is
        +y: ``U = 1 - atan2(d.z, d.x) / 2 pi`` (the longitude) and
        ``V = 1 - acos(d.y) / pi`` (the latitude). With ``split_seams`` no
        triangle spans the u wrap (its low side gets u + 1) and each corner at
        a pole (or at the centre) takes the mean u of its triangle's other
        corners, as does one corner of a triangle the axis passes through;
        split points carry all point data and record ``vtkOriginalPointIds``.
        See :func:`pvtexmap.spherical_uv` and the Conventions page.

        Returns
        -------
        pyvista.PolyData
            A copy with active ``"Texture Coordinates"``.

        Examples
        --------
        >>> import pyvista as pv
        >>> sphere = pv.Sphere()
        >>> mapped = sphere.texmap.spherical(up="z")
        >>> mapped.n_points > sphere.n_points
        True

        An Earth texture (equirectangular, prime meridian in the middle) on a
        globe whose +x points at longitude 0:

        >>> globe = sphere.texmap.spherical(up="z", seam=180)
        >>> earth = pv.examples.load_globe_texture()  # doctest: +SKIP
        >>> globe.plot(texture=earth)  # doctest: +SKIP
        """
        return self._apply('spherical', locals())

    @_operation
    def cylindrical(self, *, center=None, up=(0.0, 1.0, 0.0), seam=0.0, split_seams=True,
                    height_range=None, name=TCOORDS, progress_bar=False):
        """Cylindrical texture coordinates with the seam split.

        u is the angle around ``up`` as in :meth:`spherical`; v is the height
        along the axis, scaled to [0, 1] over the mesh.

        Returns
        -------
        pyvista.PolyData
            A copy with active ``"Texture Coordinates"``.

        Examples
        --------
        >>> import pyvista as pv
        >>> mesh = pv.Cylinder().texmap.cylindrical(up="x")
        >>> float(mesh.active_texture_coordinates[:, 1].max())
        1.0
        """
        return self._apply('cylindrical', locals())

    @_operation
    def cube(self, *, layout="cross", center=None, size=None, name=TCOORDS, progress_bar=False):
        """Cube-map texture coordinates, one face per dominant normal axis.

        ``layout="cross"`` puts the faces in a 4 x 3 cross (for a 4:3 image)::

                  +Y
             -X   +Z   +X   -Z
                  -Y

        ``layout="faces"`` gives each face all of [0, 1]^2. On a cube the cross
        has exactly 7 cut edges. See :func:`pvtexmap.cube_uv`.

        Returns
        -------
        pyvista.PolyData
            A copy with active ``"Texture Coordinates"``, points split at the
            face boundaries.

        Examples
        --------
        >>> import pyvista as pv
        >>> box = pv.Cube().triangulate().texmap.cube()
        >>> box.n_points
        14
        """
        return self._apply('cube', locals())

    @_operation
    def scalar_coordinates(self, scalars=None, *, component=None, clim=None, log=False,
                           name=TCOORDS, progress_bar=False):
        """1-component texture coordinates from a scalar, for a 1-D texture.

        u runs from 0 at ``clim``'s low end to 1 at its high end (values beyond are
        clamped), so a 1-D texture (a colour map, :func:`pvtexmap.textures.bands`)
        sampled or drawn at u colours the mesh by the scalar, per pixel rather than by
        colours interpolated between points. A vector array gives its magnitude, or
        one ``component``; a cell array splits the points so each cell is one u. See
        :func:`pvtexmap.sampling.scalar_coordinates`.

        Returns
        -------
        pyvista.PolyData
            A copy with active texture coordinates ``name`` of one component.

        Examples
        --------
        >>> import pyvista as pv
        >>> from pvtexmap.textures import bands
        >>> plane = pv.Plane(i_resolution=8, j_resolution=8)
        >>> plane["height"] = plane.points[:, 0]
        >>> mapped = plane.texmap.scalar_coordinates("height")
        >>> u = mapped.active_texture_coordinates  # one component: PyVista shows (N,)
        >>> u.shape, float(u.min()), float(u.max())
        ((81,), 0.0, 1.0)
        >>> colored = mapped.texmap.sample(bands(5), method="nearest")
        >>> colored["Texture Colors"].shape
        (81, 3)
        """
        return self._apply('scalar_coordinates', locals())

    @_operation
    def solid(self, bounds=None, *, origin=None, point_u=None, point_v=None, point_w=None,
              name=TCOORDS, progress_bar=False):
        """3-component texture coordinates (u, v, w), for a 3-D texture.

        The mesh's bounding box (or ``bounds``) maps into [0, 1]^3, its min corner
        to (0, 0, 0) and its max corner to (1, 1, 1); with ``origin`` and
        ``point_u``, ``point_v``, ``point_w`` (the points that get (1, 0, 0),
        (0, 1, 0), (0, 0, 1)) any box does. A (D, H, W[, C]) volume (a procedural
        :func:`pvtexmap.textures.wood`, say) is then sampled at the coordinates
        (``sample``, ``bake``). See :func:`pvtexmap.sampling.solid_coordinates`.

        Returns
        -------
        pyvista.PolyData
            A copy with active texture coordinates ``name`` of shape (N, 3).

        Examples
        --------
        >>> import pyvista as pv
        >>> from pvtexmap.textures import wood
        >>> cube = pv.Cube().triangulate()
        >>> mapped = cube.texmap.solid()
        >>> mapped.active_texture_coordinates[[0, 6]].tolist()
        [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]
        >>> mapped.texmap.sample(wood(32, seed=1))["Texture Colors"].shape
        (8, 3)
        """
        return self._apply('solid', locals())

    @_operation
    def atlas(self, *, method="xatlas", repair=False, unmirror=True, name=TCOORDS,
              progress_bar=False, **options):
        """Automatic UV atlas: charts cut and packed by xatlas, UVs in [0, 1], none mirrored.

        xatlas's packer mirrors the charts it "rotates" (it swaps u and v); each
        such chart is flipped back within its own bounding box, so the packing
        and the coverage stay xatlas's (see :mod:`pvtexmap.atlas`). xatlas packs
        for a texture of its own shape, written as the field data
        ``"Atlas Size"`` (width, height): on such a texture texels are square
        (pass it as ``size`` to :meth:`distortion`).

        Returns
        -------
        pyvista.PolyData
            A copy with active ``"Texture Coordinates"``, split at chart seams,
            the chart of every triangle as the cell array ``"Chart Ids"`` and
            the field data ``"Atlas Size"``.

        Examples
        --------
        >>> import numpy as np
        >>> import pyvista as pv
        >>> mesh = pv.Sphere(theta_resolution=24, phi_resolution=24).texmap.atlas()
        >>> bool(mesh.active_texture_coordinates.max() <= 1.0)
        True
        >>> judged = mesh.texmap.distortion(size=mesh.field_data["Atlas Size"])
        >>> int(judged["UV Mirrored"].sum()), int(mesh["Chart Ids"].max()) > 0
        (0, True)
        >>> bool(np.median(judged["UV Angle Distortion"]) < 1.05)
        True
        """
        return self._apply('atlas', locals())

    @_operation
    def tangents(self, *, split=True, tcoords=None, progress_bar=False):
        """Tangent frames from the texture coordinates, in agreement with MikkTSpace.

        Per triangle the tangent comes from the UV deltas (solving dPos = du T + dv B); per
        point they are combined the MikkTSpace way (the basis Blender, Unity,
        Unreal and glTF bake normal maps against): unit triangle tangents
        projected on the point normal, weighted by the corner angle, corners of
        opposite UV orientation (mirrored charts) kept apart, then normalized.
        ``B = w * cross(N, T)`` with handedness ``w = +1`` (``-1`` on mirrored
        charts). A mesh without point normals first gets smooth (angle-weighted)
        normals. Polygons are triangulated; quads are cut along the diagonal
        MikkTSpace cuts, so a quad mesh gets the frames of a baker that received
        the quads. See :func:`pvtexmap.tangent_frames`.

        Returns
        -------
        pyvista.PolyData
            A copy with ``"Tangents"`` (N, 3) float32 as the active tangents,
            ``"Bitangents"`` (N, 3) float32 and ``"Tangent Handedness"`` (N,)
            float32 (+1/-1); split points carry all point data and record
            ``vtkOriginalPointIds``.

        Examples
        --------
        On a sphere mapped with :meth:`spherical`, u runs around the y axis, so
        the tangents are ``cross((0, 1, 0), N)`` and the handedness is +1.

        >>> import numpy as np
        >>> import pyvista as pv
        >>> mesh = pv.Sphere(direction=(0, 1, 0)).texmap.spherical().texmap.tangents()
        >>> mesh["Tangents"].shape, mesh["Tangents"].dtype
        ((928, 3), dtype('float32'))
        >>> bool(np.all(mesh["Tangent Handedness"] == 1))
        True
        """
        return self._apply('tangents', locals())

    def plot_uv(self, **options):
        """Plot the UV layout: the triangles in texture space, seams in red.

        A shortcut for :func:`pvtexmap.plotting.plot_uv` on this mesh.

        Parameters
        ----------
        **options
            Keyword options of :func:`pvtexmap.plotting.plot_uv`: ``texture``
            (an image drawn underneath), ``seams``, ``show_edges``, ``aspect``,
            colours and widths, ``plotter``, ``show``, ``window_size``.

        Returns
        -------
        pyvista.Plotter
            The plotter drawn into (shown unless ``show=False`` or a
            ``plotter`` was given).

        Examples
        --------
        >>> import pyvista as pv
        >>> from pvtexmap.textures import checker
        >>> mapped = pv.Sphere(direction=(0, 1, 0)).texmap.spherical()
        >>> pl = mapped.texmap.plot_uv(texture=checker(256, 128), show=False)
        >>> pl.close()
        """
        from .plotting import plot_uv

        return _plot(plot_uv, self._mesh, options)

    def plot_frames(self, **options):
        """Plot the tangent frames as arrows: T red, B green, N blue.

        A shortcut for :func:`pvtexmap.plotting.plot_frames` on this mesh,
        which needs tangents (:meth:`tangents`).

        Parameters
        ----------
        **options
            Keyword options of :func:`pvtexmap.plotting.plot_frames`:
            ``n_frames`` or ``point_ids``, ``scale``, ``show_mesh``,
            ``texture``, ``plotter``, ``show``, ``window_size``.

        Returns
        -------
        pyvista.Plotter
            The plotter drawn into.

        Examples
        --------
        >>> import pyvista as pv
        >>> mesh = pv.Sphere(direction=(0, 1, 0)).texmap.spherical().texmap.tangents()
        >>> pl = mesh.texmap.plot_frames(n_frames=50, show=False)
        >>> pl.close()
        """
        from .plotting import plot_frames

        return _plot(plot_frames, self._mesh, options)

    def view(self, path=None, **options):
        """Show the mesh in a web browser or a notebook with three.js, every map included.

        A shortcut for :func:`pvtexmap.view` on this mesh: one self-contained
        HTML page with orbit controls and toggles for a UV checker, the normal
        map and the tangent frames.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Write the page here (else: the notebook's widget, or a temporary
            page opened in the browser).
        **options
            Keyword options of :func:`pvtexmap.view`: ``serve``,
            ``open_browser``, ``title``, and the images ``mesh.texmap.save``
            takes (``texture``, ``normal_map``, ``occlusion``,
            ``metallic_roughness``, ``emissive``, ``materials``, ``scalars``, ...).

        Returns
        -------
        pathlib.Path or widget
            The page written, or the notebook's widget.

        Examples
        --------
        >>> import pyvista as pv
        >>> from pvtexmap.textures import checker
        >>> globe = pv.Sphere().texmap.spherical(up="z")
        >>> globe.texmap.view("globe.html", texture=checker(256, 128))  # doctest: +SKIP
        PosixPath('globe.html')
        """
        return viewer.view(self._mesh, path, **options)

    @_operation
    def sample(self, texture, *, method="bilinear", wrap=None, units="normalized", fill=None,
               name=TEXTURE_COLORS, tcoords=None, time=None, progress_bar=False):
        """Texture colours at the points, as point data ready for ``plot(rgb=True)``.

        The texture is sampled at the active texture coordinates (texel centres
        as a GPU puts them, see :func:`pvtexmap.sample_texture`): an image at
        (u, v), a 1-D texture (a colour map, :func:`pvtexmap.textures.bands`) at
        u (:meth:`scalar_coordinates`), a (D, H, W[, C]) volume at (u, v, w)
        (:meth:`solid`). A ``pyvista.ImageData`` volume needs no coordinates: it
        is sampled at the points' world positions, its origin, spacing and
        direction matrix honoured, as ``vtkProbeFilter`` probes it (points
        outside get the edge values or ``fill``, and a warning counts them). The
        colours are clamped to the texture's range (0..255, 0..65535, or [0, 1]
        for a float image) and kept in its dtype; a float volume's values are
        kept as they are. An animated texture
        (:class:`pvtexmap.textures.TextureSeries`) is sampled at ``time``.

        Returns
        -------
        pyvista.PolyData
            A copy whose active scalars ``name`` hold the colours: (N, C) in the
            image's dtype (uint8 for an 8-bit image), (N,) for a grayscale one.

        Examples
        --------
        >>> import pyvista as pv
        >>> from pvtexmap.textures import checker
        >>> mesh = pv.Sphere().texmap.spherical()
        >>> colored = mesh.texmap.sample(checker(256, 128))
        >>> colored["Texture Colors"].shape[1], colored["Texture Colors"].dtype
        (3, dtype('uint8'))
        >>> colored.plot(rgb=True)  # doctest: +SKIP

        A CT-like volume sampled at a sphere's points:

        >>> import numpy as np
        >>> volume = pv.ImageData(dimensions=(20, 20, 20), spacing=(0.1, 0.1, 0.1),
        ...                       origin=(-1, -1, -1))
        >>> volume["density"] = np.linalg.norm(volume.points, axis=1)
        >>> probed = pv.Sphere(radius=0.5).texmap.sample(volume)
        >>> bool(np.allclose(probed["Texture Colors"], 0.5, atol=0.02))
        True
        """
        return self._apply('sample', locals())

    @_operation
    def apply_normal_map(self, texture, *, strength=1.0, convention="opengl",
                         method="bilinear", wrap="repeat", tcoords=None, progress_bar=False):
        """Perturb the point normals with a tangent-space normal map.

        The map is sampled at the active texture coordinates, decoded
        (``n = c / 255 * 2 - 1`` per channel for 8 bits, likewise for 16-bit and
        float maps; alpha ignored) and taken to object space with each point's
        frame: ``normalize(T*n.x + B*n.y + N*n.z)`` (the TBN matrix of
        columns T, B, N). The frame is the mesh's active tangents and
        ``"Bitangents"`` (or ``"Tangent Handedness"``, as a glTF file stores
        frames) when it has them; otherwise :meth:`tangents` computes them
        first (which may split points on mirror lines). A mesh without normals
        starts from seam-aware smooth ones (:meth:`normals`).

        Returns
        -------
        pyvista.PolyData
            A copy whose active ``"Normals"`` (N, 3) float32 are the perturbed
            normals, with the normals it started from kept as
            ``"Geometric Normals"`` (a mesh that has them already starts from
            those, so mapping again replaces rather than compounds) and the
            tangent frame arrays.

        Examples
        --------
        >>> import numpy as np
        >>> import pyvista as pv
        >>> from pvtexmap.textures import bumps_normal_map
        >>> sphere = pv.Sphere(theta_resolution=90, phi_resolution=90).texmap.spherical()
        >>> bumpy = sphere.texmap.apply_normal_map(bumps_normal_map(512, 256, bumps=8))
        >>> bumpy.point_data.active_normals_name, bumpy["Geometric Normals"].shape[1]
        ('Normals', 3)
        >>> tilt = np.degrees(np.arccos(np.clip(
        ...     (bumpy["Normals"] * bumpy["Geometric Normals"]).sum(axis=1), -1, 1)))
        >>> bool(tilt.max() > 10)
        True
        >>> bumpy.plot(smooth_shading=True)  # doctest: +SKIP
        """
        return self._apply('apply_normal_map', locals())

    @_operation
    def normals(self, *, progress_bar=False):
        """Smooth point normals that show no shading seam where points are split.

        ``compute_normals()`` on a mesh split at UV seams treats each side of
        the seam as an edge of the surface, so the two sides get different
        normals and the seam shows in the shading. These are angle-weighted
        normals of the mesh welded by position (through
        ``vtkOriginalPointIds`` where present): every copy of a split point
        gets the same one. Points and cells are kept.

        Returns
        -------
        pyvista.PolyData
            A copy with active ``"Normals"`` (N, 3) float32.

        Examples
        --------
        >>> import numpy as np
        >>> import pyvista as pv
        >>> mesh = pv.Sphere().texmap.spherical(up="z")
        >>> mesh.point_data.pop("Normals") is not None
        True
        >>> smooth = mesh.texmap.normals()
        >>> ids = smooth["vtkOriginalPointIds"]
        >>> bool(np.allclose(smooth["Normals"], smooth["Normals"][ids]))
        True
        """
        return self._apply('normals', locals())

    @_operation
    def weld(self, *, progress_bar=False):
        """Merge the points whose position, normal and texture coordinates all agree.

        The inverse of a seam split, for meshes whose points were split more
        than their data needs (a file that gives every face corner its own
        vertex, a filter that split and changed nothing): copies equal to
        their source in all three become one point again; points that differ
        in any (a real UV seam) stay apart. ``vtkOriginalPointIds`` is kept
        where the mesh has it, else recorded.

        Returns
        -------
        pyvista.PolyData
            A copy with merged points; cells keep their order and data.

        Examples
        --------
        A mesh whose every triangle corner is a point of its own (as VTK's
        OBJ reader gives them) welds back to one point per position and
        texture coordinate:

        >>> import numpy as np
        >>> import pyvista as pv
        >>> mesh = pv.Sphere().texmap.spherical(up="z")
        >>> corners = mesh.regular_faces.ravel()
        >>> soup = pv.PolyData.from_regular_faces(mesh.points[corners],
        ...                                       np.arange(corners.size).reshape(-1, 3))
        >>> soup.active_texture_coordinates = mesh.active_texture_coordinates[corners]
        >>> soup.n_points, soup.texmap.weld().n_points, mesh.n_points
        (5040, 928, 928)
        """
        return self._apply('weld', locals())

    @_operation
    def save(self, path, *, texture=None, normal_map=None, occlusion=None,
             metallic_roughness=None, emissive=None, materials=None, scalars=None, cmap=None,
             clim=None, tcoords=None, compress=None, position_bits=None,
             normal_bits=None, texcoord_bits=None, textures=None, progress_bar=False):
        """Write the mesh with its textures as glTF (``.glb``, ``.gltf``), OBJ + MTL, PLY or USD.

        glTF gets POSITION, NORMAL, TEXCOORD_0 (v flipped to glTF's
        convention), TANGENT (xyz and the handedness w; computed with
        :meth:`tangents` when a normal map is given and the mesh has none),
        one primitive per material id and a PBR material with the images
        (base colour, normal, occlusion, metallic-roughness, emissive), each
        distinct image once: as PNG (8- or 16-bit as given), or as the PNG or
        JPEG bytes it was read from while unchanged. OBJ gets ``v`` per
        distinct position, ``vt`` and ``vn`` per point, ``usemtl`` per
        material id and an MTL (``Kd``, ``Pr``, ``Pm``, ``Ke``, ``map_Kd``,
        ``norm``/``map_Bump``, ``map_Pr``, ``map_Pm``, ``map_Ke``) beside the
        images; PLY its texture (``comment TextureFile``) and ``texcoord``
        lists; USD (``.usd``, ``.usda``, ``.usdc``, ``.usdz``, the ``usd`` extra) a
        ``UsdGeom.Mesh`` with ``st``, normals and tangents and a ``UsdPreviewSurface``
        per material (a ``.usdz`` packaged with its images, for AR Quick Look).
        Material fields a format cannot hold are named in a warning.
        Every ``.glb``/``.gltf`` passes the Khronos glTF Validator with no
        errors or warnings. ``compress="draco"`` or ``"meshopt"`` stores a
        glTF's geometry compressed and quantized by ``position_bits``,
        ``normal_bits`` and ``texcoord_bits`` (the ``draco`` and ``meshopt``
        extras; see :mod:`pvtexmap.gltfcompress` for the error each promises);
        ``textures="ktx2"`` stores its images as KTX2 (``KHR_texture_basisu``,
        the ``ktx2`` extra).

        Returns
        -------
        list of pathlib.Path
            The files written, the mesh file first.

        Examples
        --------
        >>> import pyvista as pv
        >>> from pvtexmap.textures import checker, bumps_normal_map
        >>> globe = pv.Sphere().texmap.spherical(up="z")
        >>> files = globe.texmap.save("globe.glb", texture=checker(256, 128),
        ...                           normal_map=bumps_normal_map(256, 128))  # doctest: +SKIP
        >>> hills = pv.ParametricRandomHills().elevation()
        >>> hills.texmap.save("hills.glb", scalars="Elevation", cmap="terrain")  # doctest: +SKIP
        """
        return self._apply('save', locals())

    @_operation
    def bake_normal_map(self, high, *, size=1024, dtype="uint8", space="tangent",
                        max_distance=None, padding=4, convention="opengl", udim=False,
                        check_memory=True, progress_bar=False):
        """Bake the normals of a detailed mesh into a normal map on this mesh's UVs.

        For every texel (centre ``u = (col + 0.5) / W``, ``v = 1 - (row + 0.5) / H``)
        covered by a triangle of this (low) mesh, its position and interpolated,
        unnormalized normal N and tangent T give a ray along N, cast both ways;
        the nearest hit on ``high`` within ``max_distance`` gives the high mesh's
        interpolated normal n there. In tangent space the texel holds the
        (x, y, z) for which ``normalize(x*T + y*B + z*N)`` with
        ``B = w * cross(N, T)`` (MikkTSpace's pixel shader, which
        :meth:`apply_normal_map` decodes with;
        :func:`pvtexmap.plotting.add_normal_mapped_mesh` also normalizes N and T per
        pixel, a difference far below 8-bit precision) gives n back. The frames are
        the mesh's ``"Tangents"`` and
        ``"Tangent Handedness"`` when it has both, else those :meth:`tangents`
        computes. ``padding`` rings of texels around each chart are baked from
        the nearest chart triangle, extrapolated (see
        :func:`pvtexmap.bake.rasterize_uv`). Texels whose ray misses hold the
        flat normal; a :class:`pvtexmap.bake.BakeWarning` counts them and the
        mask flags them.

        Returns
        -------
        pvtexmap.bake.BakedImage
            ``image`` (H, W, 3), row 0 at the top, and ``mask`` (H, W) uint8 of
            bit flags ``TEXEL_COVERED``, ``TEXEL_PADDING``, ``TEXEL_MISSED``
            (:mod:`pvtexmap.names`).

        Examples
        --------
        A coarse sphere and a finer, slightly flattened one: the map tilts the
        coarse normals towards the fine surface's.

        >>> import pyvista as pv
        >>> low = pv.Sphere(theta_resolution=24, phi_resolution=24).texmap.atlas()
        >>> high = pv.Sphere(theta_resolution=120, phi_resolution=120).scale((1, 0.9, 1))
        >>> image, mask = low.texmap.bake_normal_map(high, size=256)
        >>> image.shape, image.dtype
        ((256, 256, 3), dtype('uint8'))
        >>> bool((mask & 4).any())  # TEXEL_MISSED: every ray hit
        False
        >>> bumpy = low.texmap.tangents().texmap.apply_normal_map(image)  # doctest: +SKIP
        """
        return self._apply('bake_normal_map', locals())

    @_operation
    def bake(self, *, source=None, arrays=None, size=1024, padding=4, max_distance=None,
             cmap=None, clim=None, time=None, udim=False, check_memory=True, progress_bar=False):
        """Bake point or cell arrays into textures on this mesh's UVs.

        Point arrays are interpolated barycentrically at each texel centre, cell
        arrays are constant per triangle; ``padding`` rings of texels around each
        chart take the nearest chart triangle's values (extrapolated for point
        arrays). With ``source`` the values come from another mesh's nearest
        surface point, or a point cloud's nearest point; a ``pyvista.ImageData``
        volume (a CT scan, a simulation field) is sampled trilinearly at every
        texel's surface point, so detail finer than the mesh's points survives;
        an animated volume (:class:`pvtexmap.volume.VolumeSeries`) at ``time``.

        Returns
        -------
        pvtexmap.bake.BakedArrays
            ``images``: a dict of images by array name, (H, W) for scalars and
            (H, W, C) otherwise, float32 for float arrays, the array's dtype for
            integer ones, uint8 RGB with ``cmap``; ``mask``: (H, W) uint8 bit
            flags as for :meth:`bake_normal_map`.

        Examples
        --------
        >>> import pyvista as pv
        >>> plane = pv.Plane(i_resolution=4, j_resolution=4).triangulate().texmap.planar()
        >>> plane["height"] = plane.points[:, 0] + 2 * plane.points[:, 1]
        >>> images, mask = plane.texmap.bake(arrays="height", size=64)
        >>> images["height"].shape, images["height"].dtype
        ((64, 64), dtype('float32'))
        >>> colored, _ = plane.texmap.bake(arrays="height", size=64, cmap="viridis")
        >>> colored["height"].shape
        (64, 64, 3)
        """
        return self._apply('bake', locals())

    @_operation
    def transfer_texture(self, source, texture, *, size=1024, padding=4, method="bilinear",
                         wrap="repeat", udim=False, check_memory=True, progress_bar=False):
        """The image a texture on ``source``'s UV layout makes on this mesh's layout.

        Meant for the same surface unwrapped again (for example after
        :meth:`atlas`): each texel's surface point is found on ``source`` (its
        closest point), the source's texture coordinates there are interpolated
        and ``texture`` is sampled with the project's sampler
        (:func:`pvtexmap.sample_texture`).

        Returns
        -------
        pvtexmap.bake.BakedImage
            ``image`` (H, W, C) in the texture's dtype and ``mask``.

        Examples
        --------
        >>> import pyvista as pv
        >>> from pvtexmap.textures import checker
        >>> sphere = pv.Sphere(theta_resolution=32, phi_resolution=32)
        >>> source = sphere.texmap.spherical()
        >>> image, mask = sphere.texmap.atlas().texmap.transfer_texture(
        ...     source, checker(256, 128), size=128)
        >>> image.shape, image.dtype
        ((128, 128, 3), dtype('uint8'))
        """
        return self._apply('transfer_texture', locals())

    @_operation
    def bake_ao(self, *, high=None, size=1024, samples=64, max_distance=None, seed=0,
                bent_normals=False, space="object", dtype="uint8", search_distance=None,
                padding=4, udim=False, check_memory=True, progress_bar=False):
        """Bake ambient occlusion (or bent normals) into a map on this mesh's UVs.

        Each texel's point is found on ``high`` (this mesh when None) by the ray
        along this mesh's interpolated normal, as :meth:`bake_normal_map` finds it;
        from there ``samples`` cosine-weighted rays about ``high``'s normal
        (stratified, the same for one ``seed`` on any number of threads; see
        :func:`pvtexmap.bake.ambient_occlusion`) count the fraction that meets
        nothing within ``max_distance``: 1 is open, 0 fully occluded.

        Returns
        -------
        pvtexmap.bake.BakedMap
            ``image`` (H, W) of the unoccluded fraction, or (H, W, 3) bent normals
            (in object ``space`` or in the tangent frames :meth:`bake_normal_map`
            writes in, encoded as a normal map; float32: unit vectors), the
            ``mask`` and the ``range`` the pixels stand for.

        Examples
        --------
        The inside of a sphere of radius 1 with rays of length 1: a ray at
        ``theta`` from the normal meets the far side after ``2 cos(theta)``, beyond
        1 within 60 degrees, where ``sin^2(60) = 3/4`` of a cosine-weighted
        hemisphere lies: three quarters escape.

        >>> import numpy as np
        >>> import pyvista as pv
        >>> inside = pv.Sphere(radius=1, theta_resolution=60, phi_resolution=60).texmap.atlas()
        >>> inside["Normals"] = -inside.points  # facing in
        >>> inside.point_data.active_normals_name = "Normals"
        >>> image, mask, _ = inside.texmap.bake_ao(size=64, samples=256, max_distance=1,
        ...                                        dtype="float32")
        >>> round(float(image[mask > 0].mean()), 3)
        0.75
        """
        return self._apply('bake_ao', locals())

    @_operation
    def bake_thickness(self, *, high=None, size=1024, samples=64, max_distance=None, seed=0,
                       dtype="uint16", search_distance=None, padding=4, udim=False,
                       check_memory=True, progress_bar=False):
        """Bake the thickness of a closed mesh behind each texel into a map on this mesh's UVs.

        Each texel's point on ``high`` (this mesh when None) is found as for
        :meth:`bake_ao`; the rays about the inverted normal find the far side, and
        the thickness (:func:`pvtexmap.bake.thickness`) is a sphere's diameter and
        a slab's width at every texel.

        Returns
        -------
        pvtexmap.bake.BakedMap
            ``image`` (H, W), ``mask`` and the ``range`` (0 to ``max_distance``) the
            pixels stand for (None for float32, which holds world units).

        Examples
        --------
        >>> import pyvista as pv
        >>> ball = pv.Sphere(radius=0.5, theta_resolution=120, phi_resolution=120)
        >>> image, mask, _ = ball.texmap.atlas().texmap.bake_thickness(size=64,
        ...                                                            dtype="float32")
        >>> round(float(image[mask > 0].mean()), 3)  # its diameter
        1.0
        """
        return self._apply('bake_thickness', locals())

    @_operation
    def bake_curvature(self, *, high=None, curvature="mean", size=1024, dtype="uint16",
                       max_curvature=None, search_distance=None, padding=4, udim=False,
                       check_memory=True, progress_bar=False):
        """Bake the curvature of a detailed mesh (or this one) into a map on this mesh's UVs.

        The point curvatures of ``high`` (this mesh when None; welded by position;
        Meyer et al.'s cotangent and angle-deficit operators,
        :func:`pvtexmap.bake.point_curvatures`) interpolated at each texel's point
        on it, found as for :meth:`bake_height`: ``"mean"``, ``"gaussian"``, or
        ``"convexity"``, the mean curvature mapped to 0..1 around 0.5.

        Returns
        -------
        pvtexmap.bake.BakedMap
            ``image`` (H, W), ``mask`` and, for uint8/uint16, the ``range`` the
            pixels span.

        Examples
        --------
        A sphere of radius 0.5 has mean curvature 2 everywhere:

        >>> import pyvista as pv
        >>> ball = pv.Sphere(radius=0.5, theta_resolution=80, phi_resolution=80)
        >>> image, mask, _ = ball.texmap.atlas().texmap.bake_curvature(size=64,
        ...                                                            dtype="float32")
        >>> round(float(image[mask > 0].mean()), 2)
        2.0
        """
        return self._apply('bake_curvature', locals())

    @_operation
    def bake_height(self, high, *, size=1024, dtype="uint16", search_distance=None, padding=4,
                    udim=False, check_memory=True, progress_bar=False):
        """Bake a height (displacement) map of a detailed mesh on this mesh's UVs.

        Each texel holds the signed distance along this mesh's unit normal from
        its point to ``high`` (the nearest hit either way within
        ``search_distance``): positive outside. :func:`pvtexmap.normal_map_from_height`
        turns it into a normal map.

        Returns
        -------
        pvtexmap.bake.BakedMap
            ``image`` (H, W), ``mask`` and, for uint8/uint16, the ``range`` of
            heights the pixels span (``height = lo + pixel / full * (hi - lo)``:
            glTF's and engines' displacement scale and offset).

        Examples
        --------
        A sphere of radius 1 baked from one of radius 1.02 is 0.02 high everywhere
        (up to the facets of both):

        >>> import pyvista as pv
        >>> low = pv.Sphere(radius=1, theta_resolution=60, phi_resolution=60).texmap.atlas()
        >>> high = pv.Sphere(radius=1.02, theta_resolution=60, phi_resolution=60)
        >>> image, mask, _ = low.texmap.bake_height(high, size=128, dtype="float32")
        >>> round(float(image[mask > 0].mean()), 2)
        0.02
        """
        return self._apply('bake_height', locals())

    @_operation
    def bake_position(self, *, high=None, size=1024, dtype="uint16", search_distance=None,
                      padding=4, udim=False, check_memory=True, progress_bar=False):
        """Bake a position map (the object-space point of each texel) on this mesh's UVs.

        The points are those :meth:`bake_height` finds on ``high`` (this mesh's
        own when None), (H, W, 3).

        Returns
        -------
        pvtexmap.bake.BakedMap
            ``image`` (H, W, 3), ``mask`` and, for uint8/uint16, the one ``range``
            of coordinates the pixels span on every axis.

        Examples
        --------
        >>> import pyvista as pv
        >>> plane = pv.Plane(i_resolution=2, j_resolution=2).triangulate().texmap.planar()
        >>> image, mask, _ = plane.texmap.bake_position(size=4, dtype="float32")
        >>> image[0, 0].round(3).tolist()  # texel (0, 0): u = v' = 1/8 from the corner
        [-0.375, 0.375, 0.0]
        """
        return self._apply('bake_position', locals())

    @_operation
    def bake_ids(self, *, high=None, array=None, size=1024, search_distance=None, padding=4,
                 udim=False, check_memory=True, progress_bar=False):
        """Bake a material or ID map: a colour per value of a cell array, on this mesh's UVs.

        Each texel takes the value of the integer cell array ``array`` of ``high``
        (this mesh when None) on the triangle its ray finds, as an RGB colour the
        same for one value in every bake (hues a golden-ratio step apart).

        Returns
        -------
        pvtexmap.bake.BakedMap
            ``image`` (H, W, 3) uint8, ``mask`` and ``range`` None.

        Examples
        --------
        >>> import numpy as np
        >>> import pyvista as pv
        >>> plane = pv.Plane(i_resolution=2, j_resolution=1).triangulate().texmap.planar()
        >>> plane.cell_data["Material Ids"] = np.array([0, 0, 1, 1])
        >>> image, mask, _ = plane.texmap.bake_ids(size=8)
        >>> len(np.unique(image.reshape(-1, 3), axis=0))  # two materials, two colours
        2
        """
        return self._apply('bake_ids', locals())

    @_operation
    def normal_map_from_height(self, height, *, value_range=None, strength=1.0, dtype="uint8",
                               convention="opengl", padding=4, check_memory=True,
                               progress_bar=False):
        """A tangent-space normal map from a height map on this mesh's UVs.

        The normals of this surface displaced by ``height`` along its normals
        (:func:`pvtexmap.bake.height_normals`: the map's slopes through each
        triangle's texture mapping, so any UV scale, shear or aspect is right,
        and the facets' tilt against the smooth normals too), written in the
        frames :meth:`bake_normal_map` writes in: a height map :meth:`bake_height`
        baked turns into the normal map of the same detail.
        For an image alone, with no mesh, see :func:`pvtexmap.normal_map_from_height`.

        Returns
        -------
        pvtexmap.bake.BakedImage
            ``image`` (H, W, 3) of the height map's size and ``mask``.

        Examples
        --------
        >>> import pyvista as pv
        >>> low = pv.Sphere(radius=1, theta_resolution=40, phi_resolution=40).texmap.atlas()
        >>> high = pv.Sphere(radius=1, theta_resolution=120, phi_resolution=120).scale(
        ...     (1, 1, 0.9))
        >>> height, mask, value_range = low.texmap.bake_height(high, size=128)
        >>> image, mask = low.texmap.normal_map_from_height(height, value_range=value_range)
        >>> image.shape, image.dtype
        ((128, 128, 3), dtype('uint8'))
        """
        return self._apply('normal_map_from_height', locals())

    @_operation
    def project(self, camera, *, image_size=None, name=TCOORDS, occlusion=True,
                progress_bar=False):
        """Texture coordinates from a calibrated camera: the photo it took becomes the texture.

        Each point gets the coordinates of the pixel it lands on, ``u = (x + 0.5) / W``,
        ``v = 1 - (y + 0.5) / H`` (row 0 at the top), so :meth:`sample` and the
        GPU read the photo's own pixels. ``"Visible"`` says where that is true:
        the point lies in front of the camera, inside the image, faces the
        camera and, with ``occlusion``, no other part of the mesh hides it (a
        ray from the point to the camera, cast by the ray engine the bakes use:
        :func:`pvtexmap.camera.visibility`). Unlike :meth:`planar` (an
        orthographic projection) this is a pinhole projection with lens
        distortion, and it does not paint the photo through the mesh.

        Returns
        -------
        pyvista.PolyData
            A copy with active texture coordinates ``name`` (N, 2) float32 and
            ``"Visible"`` (N,) uint8. The coordinates of points that are not
            visible point at pixels showing something else, or at none; save it
            with its photo through :func:`pvtexmap.ops.photo_textured`, which
            leaves those parts transparent.

        Examples
        --------
        A camera on +x sees the half of the sphere that faces it:

        >>> import pyvista as pv
        >>> sphere = pv.Sphere()
        >>> camera = pv.Camera()
        >>> camera.position, camera.focal_point = (3, 0, 0), (0, 0, 0)
        >>> seen = sphere.texmap.project(camera, image_size=(640, 480))
        >>> bool(seen["Visible"][sphere.points[:, 0] < -0.01].any())
        False
        >>> bool(seen["Visible"][sphere.points[:, 0] > 0.2].all())
        True
        """
        return self._apply('project', locals())

    @_operation
    def bake_views(self, views, *, size=2048, padding=4, blend="angle", occlusion=True,
                   check_memory=True, progress_bar=False):
        """Photos from calibrated cameras baked into one texture for this mesh's UVs.

        For every texel of the mesh's own layout (from :meth:`atlas`,
        :meth:`spherical`, ...), its surface point is projected into every
        view; the views that see it (:meth:`project`'s ``"Visible"`` test, per
        texel) give their photo's colour there (bilinear), weighted by how
        squarely each camera sees the surface (``blend="angle"``: the cosine
        between the normal and the direction to the camera) or taken from the
        single best view (``blend="best"``, no blur between views).

        Returns
        -------
        pvtexmap.bake.BakedImage
            ``image`` (H, W, C) in the first photo's dtype, black where no view
            sees the texel, and ``mask`` (H, W) uint8 with ``TEXEL_MISSED``
            there (also counted in a :class:`pvtexmap.bake.BakeWarning`).

        Examples
        --------
        Render a textured globe from two sides, then bake the renders back onto
        the bare globe's own coordinates:

        >>> import pyvista as pv
        >>> from pvtexmap.textures import checker
        >>> pv.OFF_SCREEN = True
        >>> globe = pv.Sphere().texmap.spherical(up="z")
        >>> views = []
        >>> for position in [(3, 0, 0), (-3, 0, 0)]:
        ...     plotter = pv.Plotter(window_size=(320, 240))
        ...     _ = plotter.add_mesh(globe, texture=pv.Texture(checker(256, 128)), lighting=False)
        ...     plotter.camera_position = [position, (0, 0, 0), (0, 0, 1)]
        ...     views.append((plotter.screenshot(), plotter.camera.copy()))
        ...     plotter.close()
        >>> import warnings
        >>> with warnings.catch_warnings():
        ...     warnings.simplefilter("ignore")  # the poles are seen by neither camera
        ...     image, mask = globe.texmap.bake_views(views, size=(256, 128))
        >>> image.shape, image.dtype
        ((128, 256, 3), dtype('uint8'))
        """
        return self._apply('bake_views', locals())

    @_operation
    def flatten(self, *, method="lscm", name=TCOORDS, progress_bar=False):
        """Flatten an open surface into one chart per piece: no seams, aspect kept, never mirrored.

        For open surfaces (terrain, a scanned patch, a hemisphere; holes are
        fine), in this process: the least squares conformal map (``"lscm"``,
        angles kept as well as a free boundary allows), as-rigid-as-possible
        from it (``"arap"``, areas kept much better) or the harmonic map
        (``"harmonic"``, boundary on a circle), scaled uniformly into
        [0, 1]^2 and turned to follow :meth:`planar`'s axes; several pieces
        are laid out side by side. A closed piece, one with handles or a
        non-manifold mesh gets a ValueError that says so and points to
        :meth:`atlas`. See :func:`pvtexmap.flatten_uv`.

        Returns
        -------
        pyvista.PolyData
            A copy with active ``"Texture Coordinates"`` (no point is split).

        Examples
        --------
        >>> import pyvista as pv
        >>> hills = pv.ParametricRandomHills().clean()
        >>> flat = hills.texmap.flatten()
        >>> q = flat.texmap.uv_quality()
        >>> q.mirrored, q.overlapping, q.angle_p95 < 1.1
        (0, 0, True)
        """
        return self._apply('flatten', locals())

    @_operation
    def repack(self, *, size=1024, padding=2, texel_density=None, rotate=True, udim=False,
               tcoords=None, name=TCOORDS, progress_bar=False):
        """Pack the mesh's own UV charts anew: one texel density, no overlap, none mirrored.

        The charts are the islands of the texture coordinates (triangles joined
        where they share an edge and its texture coordinates). Each is scaled to
        the same texel density, turned by a quarter turn where that packs it
        tighter, and moved by whole texels into free space, so that no texel
        one chart covers lies within ``padding`` texels of another's on an
        image of ``size``; with ``udim`` the charts are spread over UDIM tiles.
        See :func:`pvtexmap.atlas.pack_charts`.

        Returns
        -------
        pyvista.PolyData
            A copy with the new texture coordinates active (points split where
            charts that shared them moved apart), the chart of every triangle
            as the cell array ``"Chart Ids"`` and the image size as the field
            data ``"Atlas Size"``.

        Examples
        --------
        Two copies of a textured plane (merged, so their texture coordinates
        are no longer the active ones: named as ``tcoords``), their charts
        stacked on one another, repacked side by side:

        >>> import pyvista as pv
        >>> plane = pv.Plane().triangulate().texmap.planar()
        >>> both = plane + plane.translate((2, 0, 0))
        >>> both.texmap.uv_quality(tcoords="Texture Coordinates").overlapping
        400
        >>> packed = both.texmap.repack(size=256, tcoords="Texture Coordinates")
        >>> int(packed["Chart Ids"].max()) + 1
        2
        >>> packed.texmap.uv_quality(size=256).overlapping
        0
        """
        return self._apply('repack', locals())

    @_operation
    def distortion(self, *, size=None, scale=None, tcoords=None, progress_bar=False):
        """How the texture is stretched on every triangle, as cell arrays to colour by.

        ``"UV Angle Distortion"``: ratio of the singular values of the map from
        the surface to texture space (1 = conformal, angles kept);
        ``"UV Area Distortion"``: area stretch relative to the mesh's mean UV
        scale (1 = uniform); ``"UV Mirrored"``: 1 where the map reverses
        orientation; ``"UV Overlap"``: how many other triangles each one
        overlaps on the texels of the texture (a texel centre in both; see
        :func:`pvtexmap.quality.uv_overlaps`); with ``size``, ``"Texel
        Density"``: texels per unit length. See :mod:`pvtexmap.quality`;
        :meth:`uv_quality` sums them up.

        Returns
        -------
        pyvista.PolyData
            A copy with the cell arrays (polygons triangulated).

        Examples
        --------
        >>> import pyvista as pv
        >>> sphere = pv.Sphere(theta_resolution=60, phi_resolution=60, direction=(0, 1, 0))
        >>> mapped = sphere.texmap.spherical()
        >>> equator = abs(mapped.cell_centers().points[:, 1]) < 0.02
        >>> square = mapped.texmap.distortion()  # u runs twice as far as v on the equator
        >>> round(float(square["UV Angle Distortion"][equator].mean()), 2)
        2.0
        >>> earth = mapped.texmap.distortion(size=(1024, 512))  # a 2:1 image: square there
        >>> round(float(earth["UV Angle Distortion"][equator].mean()), 2)
        1.0
        >>> earth.plot(scalars="UV Angle Distortion", clim=[1, 3])  # doctest: +SKIP
        """
        return self._apply('distortion', locals())

    def uv_quality(self, *, size=None, scale=None, tcoords=None):
        """The UV layout judged in numbers: distortion, mirrored and overlapping triangles,
        coverage of the unit square (see :func:`pvtexmap.uv_quality`; print it for a
        summary). A MultiBlock gives a list, one per dataset.

        Parameters
        ----------
        size : (int, int), optional
            Texture width and height: adds the texel density and measures the
            coverage on the texture's texels.
        scale : float, optional
            The UV scale the area distortion is relative to (the mesh's own mean by
            default), as for :meth:`distortion`.
        tcoords : str, optional
            The texture-coordinate set to judge (the active one by default).

        Returns
        -------
        pvtexmap.quality.UVQuality

        Examples
        --------
        >>> import pyvista as pv
        >>> q = pv.Sphere().texmap.atlas().texmap.uv_quality()
        >>> q.mirrored, q.overlapping
        (0, 0)
        """
        if isinstance(self._mesh, pv.MultiBlock):
            return [block.texmap.uv_quality(size=size, scale=scale, tcoords=tcoords)
                    for _, _, block in _blocks(self._mesh) if block is not None]
        return ops.uv_quality(self._mesh, size=size, scale=scale, tcoords=tcoords)

    @_operation
    def decimate(self, target_reduction=0.9, *, quality_threshold=0.3, texture_weight=1.0,
                 preserve_boundary=False, boundary_weight=1.0, optimal_placement=True,
                 preserve_normal=False, planar_quadric=False, tcoords=None, progress_bar=False):
        """Decimate by quadric edge collapse, keeping the texture if the mesh has one.

        With texture coordinates this is PyMeshLab's texture-aware quadric
        edge collapse: the coordinates and their seams survive (``pyvista``'s
        ``decimate`` loses them). It needs PyMeshLab: ``pip install
        'pvtexmap[meshlab]'``; a mesh with edges shared by three or more
        triangles gets a ValueError (PyMeshLab runs in a process of its own,
        so even a crash in it leaves yours running). See
        :func:`pvtexmap.decimate_textured`. A mesh without texture coordinates
        (the detailed mesh whose low copy a bake needs) gets VTK's quadric
        decimation instead, with no PyMeshLab: then the options after
        ``target_reduction`` do not apply and must keep their defaults.
        Points that did not move keep their point data and their id in
        ``vtkOriginalPointIds``; moved points get their data interpolated on
        the input surface and -1 as id. The normals (``"Normals"`` if the mesh
        has none) are recomputed smooth on the decimated surface.

        Returns
        -------
        pyvista.PolyData
            The decimated copy (with its active texture coordinates, if any).

        Examples
        --------
        >>> import pyvista as pv
        >>> low = pv.Sphere(theta_resolution=60, phi_resolution=60).texmap.decimate(0.9)
        >>> low.n_cells, low.point_data.active_normals_name
        (696, 'Normals')
        >>> mapped = pv.Sphere(theta_resolution=60, phi_resolution=60).texmap.atlas()
        >>> small = mapped.texmap.decimate(0.9)  # doctest: +SKIP
        >>> has_uv = small.active_texture_coordinates is not None  # doctest: +SKIP
        >>> small.n_cells < mapped.n_cells / 9, has_uv  # doctest: +SKIP
        (True, True)
        """
        return self._apply('decimate', locals())

    @_operation
    def locate(self, points, *, max_distance=None, tcoords=None, size=None, progress_bar=False):
        """The closest point on this surface of each of ``points``, and what lies there.

        The barycentric probe: each point's closest surface point, the cell it
        lies on and its barycentric weights there (the area ratios ``S1/S,
        S2/S, S3/S`` on the triangle's corners), the distance, and the texture
        coordinates (1, 2 or 3 components) interpolated with those weights.
        Like ``vtkProbeFilter`` the result is the points themselves, carrying
        the mesh's point arrays interpolated at their closest points and its
        cell arrays. See
        :func:`pvtexmap.probe.locate`; :meth:`surface_points` goes back.

        Returns
        -------
        pyvista.PolyData
            One vertex per point, with the point arrays ``"Closest Points"``,
            ``"Distance"``, ``"Cell Ids"`` (-1: nothing within
            ``max_distance``), ``"Corner Ids"`` (the triangle's point ids; for
            a polygon, of the triangle it was cut into), ``"Barycentric
            Weights"``, ``"vtkValidPointMask"`` (1 where found), the active
            texture coordinates (float64) and the mesh's point and cell arrays
            (zeros where nothing was found).

        Examples
        --------
        >>> import pyvista as pv
        >>> plane = pv.Plane(i_size=2, j_size=2).triangulate()
        >>> found = plane.texmap.locate([[0.5, 0.5, 1.0], [3.0, 0.0, 0.0]])
        >>> found["Distance"].tolist(), found["Closest Points"][1].tolist()
        ([1.0, 2.0], [1.0, 0.0, 0.0])
        >>> found.active_texture_coordinates.round(6).tolist()  # the plane's are float32
        [[0.75, 0.75], [1.0, 0.5]]
        >>> plane.texmap.locate([[3.0, 0.0, 0.0]], max_distance=1)["Cell Ids"].tolist()
        [-1]
        >>> texels = plane.texmap.locate([[0.5, 0.5, 1.0]], size=(512, 256))
        >>> texels.active_texture_coordinates.round(3).tolist()  # in texels of that image
        [[384.0, 192.0]]
        """
        return self._apply('locate', locals())

    @_operation
    def surface_points(self, uv, *, every=False, tcoords=None, size=None,
                       progress_bar=False):
        """The surface points at texture coordinates ``uv``: the inverse of :meth:`locate`.

        Each (u, v) is looked up among the triangles' texture coordinates: the
        triangle covering it, its barycentric weights there (the same area
        ratios, in texture space) and the 3-D point they give. Where charts
        overlap in texture space one (u, v) lies on several surface points:
        ``"Surface Hits"`` counts them (0 where no triangle covers it), and
        ``every=True`` gives each its own point. See
        :func:`pvtexmap.probe.surface_points`.

        Returns
        -------
        pyvista.PolyData
            One vertex per query at its surface point (at the origin where
            none covers it), or with ``every`` per surface point found, with the
            queries as active texture coordinates, ``"Surface Hits"``, ``"Cell
            Ids"`` (-1: none), ``"Corner Ids"``, ``"Barycentric Weights"``,
            ``"vtkValidPointMask"`` (``every``: ``"Query Ids"``) and the mesh's
            point and cell arrays there.

        Examples
        --------
        >>> import pyvista as pv
        >>> plane = pv.Plane(i_size=2, j_size=2).triangulate()
        >>> found = plane.texmap.surface_points([[0.75, 0.25], [1.5, 0.5]])
        >>> found.points.round(6).tolist(), found["Surface Hits"].tolist()
        ([[0.5, -0.5, 0.0], [0.0, 0.0, 0.0]], [1, 0])
        >>> back = plane.texmap.surface_points(plane.texmap.locate([[0.2, 0.4, 1.0]]))
        >>> back.points.round(12).tolist()
        [[0.2, 0.4, 0.0]]
        """
        return self._apply('surface_points', locals())
