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

from . import ops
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
            raise TypeError(f"{entry.accessor}() takes one mesh, not a MultiBlock: call it "
                            "block by block, or combine the blocks first "
                            "(blocks.combine().extract_surface())")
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
    def atlas(self, *, repair=False, unmirror=True, name=TCOORDS, progress_bar=False,
              **options):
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

    @_operation
    def sample(self, texture, *, method="bilinear", wrap="repeat", name=TEXTURE_COLORS,
               tcoords=None, progress_bar=False):
        """Texture colours at the points, as point data ready for ``plot(rgb=True)``.

        The image is sampled at the active texture coordinates (texel centres
        as a GPU puts them, see :func:`pvtexmap.sample_texture`); the colours
        are clamped to the image's range (0..255, 0..65535, or [0, 1] for a
        float image) and kept in its dtype.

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
             clim=None, tcoords=None, progress_bar=False):
        """Write the mesh with its textures as glTF (``.glb``, ``.gltf``) or OBJ + MTL.

        glTF gets POSITION, NORMAL, TEXCOORD_0 (v flipped to glTF's
        convention), TANGENT (xyz and the handedness w; computed with
        :meth:`tangents` when a normal map is given and the mesh has none),
        one primitive per material id and a PBR material with the images
        (base colour, normal, occlusion, metallic-roughness, emissive) embedded
        as PNG (8- or 16-bit as given; images read from a file as the file's
        PNG or JPEG bytes while unchanged). OBJ gets ``v`` per distinct
        position, ``vt`` and ``vn`` per point, ``usemtl`` per material id and
        an MTL with ``map_Kd`` and ``norm``/``map_Bump`` beside the PNGs.
        Every ``.glb``/``.gltf`` passes the Khronos glTF Validator with no
        errors or warnings.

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
                        max_distance=None, padding=4, convention="opengl", check_memory=True,
                        progress_bar=False):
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
             cmap=None, clim=None, check_memory=True, progress_bar=False):
        """Bake point or cell arrays into textures on this mesh's UVs.

        Point arrays are interpolated barycentrically at each texel centre, cell
        arrays are constant per triangle; ``padding`` rings of texels around each
        chart take the nearest chart triangle's values (extrapolated for point
        arrays). With ``source`` the values come from another mesh's nearest
        surface point, or a point cloud's nearest point.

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
                         wrap="repeat", check_memory=True, progress_bar=False):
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
            visible point at pixels showing something else, or at none.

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
        """Flatten a disc-like surface into one chart: no seams, aspect kept, never mirrored.

        For a surface with one boundary loop (terrain, a scanned patch, a
        hemisphere): PyMeshLab's least squares conformal map (``"lscm"``,
        angles kept as well as a free boundary allows) or harmonic map
        (``"harmonic"``, boundary on a circle), scaled uniformly into
        [0, 1]^2 and turned to follow :meth:`planar`'s axes. A closed mesh,
        one with holes or several pieces gets a ValueError that says so and
        points to :meth:`atlas`. Needs PyMeshLab:
        ``pip install 'pvtexmap[meshlab]'``. See :func:`pvtexmap.flatten_uv`.

        Returns
        -------
        pyvista.PolyData
            A copy with active ``"Texture Coordinates"`` (no point is split).

        Examples
        --------
        >>> import pyvista as pv
        >>> hills = pv.ParametricRandomHills().clean()
        >>> flat = hills.texmap.flatten()  # doctest: +SKIP
        >>> q = flat.texmap.uv_quality()  # doctest: +SKIP
        >>> q.mirrored, q.overlapping, q.angle_p95 < 1.1  # doctest: +SKIP
        (0, 0, True)
        """
        return self._apply('flatten', locals())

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
