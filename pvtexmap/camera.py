"""Pinhole cameras in OpenCV's conventions: projection of points to pixels and texture space.

A :class:`Camera` is OpenCV's: intrinsics ``K``, the rotation ``R`` and
translation ``t`` taking world points into the camera's frame
(``X_cam = R @ X + t``: x right, y down, z forward), the distortion
coefficients ``(k1, k2, p1, p2, k3)`` and the image size. A pixel ``(x, y)``
has row 0 at the top and its centre at integer coordinates, as
``cv2.projectPoints`` gives it. Its texture coordinates are those of the
texel centre it is (:doc:`/conventions`, "Texel centres"):
``u = (x + 0.5) / W``, ``v = 1 - (y + 0.5) / H``, so sampling the photo at
those coordinates reads the pixel the camera recorded there.
:func:`camera_from_view` makes one from what a VTK or PyVista camera holds, and
:func:`render_camera` from the camera or plotter of a render.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._checks import OPTION, OptionError, OptionTypeError, as_choice, as_points, as_vector
from .bake import Raster, texel_values
from .bvh import ray_hits
from .names import BLENDS, TEXEL_MISSED
from .sampling import sample_texture


class Camera(NamedTuple):
    """A calibrated pinhole camera (OpenCV's model).

    Attributes
    ----------
    K : (3, 3) float64
        ``[[fx, s, cx], [0, fy, cy], [0, 0, 1]]``, in pixels.
    R : (3, 3) float64
        World-to-camera rotation.
    t : (3,) float64
        World-to-camera translation: ``X_cam = R @ X + t``.
    distortion : (5,) float64
        ``(k1, k2, p1, p2, k3)``, zeros for none.
    image_size : (int, int)
        ``(W, H)`` in pixels.
    """

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    distortion: np.ndarray
    image_size: tuple

    @property
    def center(self):
        """The camera's centre in world coordinates, (3,) float64: ``-R.T @ t``."""
        return -(self.R.T @ self.t) + 0.0  # + 0.0: no negative zeros


def as_camera(K, R, t, *, image_size, distortion=None):
    """A checked :class:`Camera` from OpenCV's intrinsics and extrinsics.

    Parameters
    ----------
    K : (3, 3) array_like, or its 9 numbers row by row
        Camera matrix (positive focal lengths, last row ``(0, 0, 1)``).
    R : (3, 3) array_like, its 9 numbers row by row, or (3,) array_like
        World-to-camera rotation matrix, or a Rodrigues vector as OpenCV's
        ``rvec`` (axis times angle in radians).
    t : (3,) array_like
        World-to-camera translation (``tvec``).
    image_size : (int, int)
        ``(W, H)`` of the photo.
    distortion : array_like, optional
        OpenCV's ``(k1, k2, p1, p2[, k3])``.

    Returns
    -------
    Camera

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.camera import as_camera
    >>> cam = as_camera([[500, 0, 319.5], [0, 500, 239.5], [0, 0, 1]], np.eye(3),
    ...                 [0, 0, 5], image_size=(640, 480))
    >>> cam.center.tolist()
    [0.0, 0.0, -5.0]
    """
    K = _matrix(K, "K")
    if K.shape != (3, 3) or not np.isfinite(K).all():
        raise OptionError(f"{OPTION} must be a finite 3 x 3 camera matrix (or its 9 numbers, "
                          f"row by row), got shape {K.shape}", "K")
    if not (K[0, 0] > 0 and K[1, 1] > 0) or not np.allclose(K[2], (0, 0, 1)) or K[1, 0] != 0:
        raise OptionError(f"{OPTION} must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, "
                          f"fy > 0, got {K.tolist()}", "K")
    R = _matrix(R, "R")
    if R.shape == (3,):
        R = _rodrigues(R)
    if R.shape != (3, 3) or not np.isfinite(R).all():
        raise OptionError(f"{OPTION} must be a 3 x 3 rotation matrix (or its 9 numbers, row by "
                          f"row) or a Rodrigues vector (3,), got shape {R.shape}", "R")
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise OptionError(f"{OPTION} must be a rotation (orthonormal, determinant +1); "
                          "give OpenCV's world-to-camera rotation", "R")
    t = as_vector(t, "t", unit=False)
    try:
        width, height = (int(v) for v in image_size)
    except (TypeError, ValueError):
        raise OptionTypeError(f"{OPTION} must be (W, H), got {image_size!r}",
                              "image_size") from None
    if width < 1 or height < 1:
        raise OptionError(f"{OPTION} must be positive, got {(width, height)}", "image_size")
    coefficients = np.zeros(5)
    if distortion is not None:
        given = np.asarray(distortion, dtype=np.float64).ravel()
        if given.size not in (4, 5) or not np.isfinite(given).all():
            raise OptionError(f"{OPTION} must be OpenCV's (k1, k2, p1, p2[, k3]), got "
                              f"{given.tolist()}", "distortion")
        coefficients[:given.size] = given
    return Camera(K, R, t, coefficients, (width, height))


def _matrix(value, name):
    """``value`` as a float64 array, 9 numbers as the 3 x 3 matrix they are row by row (as
    a flat list or a command line gives them)."""
    try:
        matrix = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):  # ragged lists, text
        raise OptionTypeError(f"{OPTION} must be numbers, got {value!r}", name) from None
    return matrix.reshape(3, 3) if matrix.shape == (9,) else matrix


def _rodrigues(vector):
    """The rotation matrix of a Rodrigues vector (axis * angle), as cv2.Rodrigues."""
    angle = float(np.linalg.norm(vector))
    if angle == 0.0:
        return np.eye(3)
    k = vector / angle
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * cross + (1 - np.cos(angle)) * cross @ cross


def camera_from_view(position, focal_point, view_up, view_angle, image_size, *,
                     window_center=(0.0, 0.0), horizontal_angle=False):
    """The OpenCV camera that sees what a VTK camera shows in a ``W x H`` window.

    Parameters
    ----------
    position, focal_point, view_up : (3,) array_like
        VTK's camera: where it is, what it looks at, which way is up.
    view_angle : float
        VTK's view angle in degrees: the full vertical field of view (the
        horizontal one with ``horizontal_angle``).
    image_size : (int, int)
        ``(W, H)`` of the render.
    window_center : (float, float), optional
        VTK's window centre (a shift of the image, in [-1, 1] units).
    horizontal_angle : bool, optional
        VTK's ``UseHorizontalViewAngle``.

    Returns
    -------
    Camera
        No distortion; square pixels.

    Examples
    --------
    A camera on +z looking at the origin with y up: the origin lands on the
    image centre, ``((W - 1) / 2, (H - 1) / 2)`` in OpenCV's pixel coordinates.

    >>> from pvtexmap.camera import camera_from_view, project_points
    >>> cam = camera_from_view((0, 0, 5), (0, 0, 0), (0, 1, 0), 30, (640, 480))
    >>> project_points([[0.0, 0, 0]], cam).pixels.tolist()
    [[319.5, 239.5]]
    """
    position = as_vector(position, "position", unit=False)
    forward = as_vector(np.asarray(focal_point, float) - position, "focal_point - position")
    up = as_vector(view_up, "view_up")
    up = up - up.dot(forward) * forward
    if np.linalg.norm(up) < 1e-12:
        raise ValueError("view_up is parallel to the view direction; the camera has no up")
    down = -up / np.linalg.norm(up)
    R = np.stack([np.cross(down, forward), down, forward])  # x right, y down, z forward
    width, height = (int(v) for v in image_size)
    angle = float(view_angle)
    if not 0 < angle < 180:
        raise ValueError(f"view_angle must be between 0 and 180 degrees, got {angle}")
    focal = (width if horizontal_angle else height) / 2 / np.tan(np.radians(angle) / 2)
    shift_x, shift_y = (float(c) for c in window_center)
    K = np.array([[focal, 0.0, width / 2 - 0.5 - shift_x * width / 2],
                  [0.0, focal, height / 2 - 0.5 + shift_y * height / 2],
                  [0.0, 0.0, 1.0]])
    return as_camera(K, R, -R @ position, image_size=(width, height))


def render_camera(camera, image_size=None):
    """The :class:`Camera` that sees what a PyVista or VTK render shows.

    Parameters
    ----------
    camera : pyvista.Plotter, pyvista.Camera, vtkCamera or Camera
        A plotter gives its active camera and its window size; a PyVista or
        VTK camera needs ``image_size`` and a perspective projection (a
        parallel one is no pinhole camera); a :class:`Camera` is returned as
        it is.
    image_size : (int, int), optional
        ``(W, H)`` of the render: a plotter's window size by default; a
        :class:`Camera`'s own must agree.

    Returns
    -------
    Camera
        As :func:`camera_from_view` makes it from the camera's settings.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.camera import render_camera
    >>> pl = pv.Plotter(off_screen=True, window_size=(640, 480))
    >>> pl.camera_position = [(0, 0, 5), (0, 0, 0), (0, 1, 0)]
    >>> cam = render_camera(pl)
    >>> cam.image_size, cam.center.tolist()
    ((640, 480), [0.0, 0.0, 5.0])
    >>> pl.close()
    """
    if isinstance(camera, Camera):
        if image_size is not None and tuple(image_size) != tuple(camera.image_size):
            raise ValueError(f"the camera is for a {camera.image_size[0]} x "
                             f"{camera.image_size[1]} image, not {image_size[0]} x "
                             f"{image_size[1]}")
        return camera
    if hasattr(camera, "camera") and hasattr(camera, "window_size"):  # a plotter
        return render_camera(camera.camera, image_size or tuple(camera.window_size))
    if not hasattr(camera, "GetFocalPoint"):  # a vtkCamera, pyvista.Camera among them
        raise TypeError("camera must be a pyvista.Plotter, a pyvista.Camera or vtkCamera "
                        f"(with image_size) or a pvtexmap.camera.Camera, got "
                        f"{type(camera).__name__}")
    if camera.GetParallelProjection():
        raise ValueError("the camera uses a parallel projection; project with a "
                         "perspective camera, or use planar() for a parallel one")
    if image_size is None:
        raise ValueError("a VTK or PyVista camera needs image_size=(W, H): the size of "
                         "the render it made")
    return camera_from_view(camera.GetPosition(), camera.GetFocalPoint(), camera.GetViewUp(),
                            camera.GetViewAngle(), image_size,
                            window_center=camera.GetWindowCenter(),
                            horizontal_angle=bool(camera.GetUseHorizontalViewAngle()))


_BEHIND = 1e6  # normalized image coordinate of points at or behind a camera: off every image


class Projection(NamedTuple):
    """Where points land in a camera's image.

    Attributes
    ----------
    pixels : (N, 2) float64
        ``(x, y)``, row 0 at the top, pixel centres at integers (OpenCV's).
    depth : (N,) float64
        Distance along the camera's axis (negative behind the camera).
    """

    pixels: np.ndarray
    depth: np.ndarray


def project_points(points, camera):
    """Project points through a camera, distortion included, as ``cv2.projectPoints`` does.

    Parameters
    ----------
    points : (N, 3) array_like
        World coordinates.
    camera : Camera

    Returns
    -------
    Projection
        Points at or behind the camera (``depth <= 0``) land far outside the
        image, never at NaN. A skew ``K[0, 1]`` is applied
        (``cv2.projectPoints`` ignores it).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.camera import as_camera, project_points
    >>> cam = as_camera([[100, 0, 50], [0, 100, 40], [0, 0, 1]], np.eye(3), [0, 0, 2],
    ...                 image_size=(100, 80))
    >>> project_points([[0.2, -0.1, 0.0]], cam).pixels.tolist()  # 2 in front of it
    [[60.0, 35.0]]
    """
    points = as_points(points).astype(np.float64)
    local = points @ camera.R.T + camera.t
    depth = local[:, 2]
    ahead = depth > 0
    safe = np.where(ahead, depth, 1.0)
    # points at or behind the camera land far outside the image (finite, distortion too)
    x = np.where(ahead, local[:, 0] / safe, _BEHIND)
    y = np.where(ahead, local[:, 1] / safe, _BEHIND)
    k1, k2, p1, p2, k3 = camera.distortion
    if camera.distortion.any():
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        x, y = (x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)
    K = camera.K
    pixels = np.stack([K[0, 0] * x + K[0, 1] * y + K[0, 2], K[1, 1] * y + K[1, 2]], axis=1)
    return Projection(pixels, depth)


def pixels_to_uv(pixels, image_size):
    """Texture coordinates of pixel positions: ``u = (x + 0.5) / W``, ``v = 1 - (y + 0.5) / H``.

    Parameters
    ----------
    pixels : (N, 2) array_like
        OpenCV pixel coordinates (row 0 at the top, centres at integers).
    image_size : (int, int)
        ``(W, H)``.

    Returns
    -------
    (N, 2) float64

    Examples
    --------
    >>> from pvtexmap.camera import pixels_to_uv
    >>> pixels_to_uv([[0, 0], [3, 1]], (4, 2)).tolist()  # the top-left and bottom-right pixels
    [[0.125, 0.75], [0.875, 0.25]]
    """
    pixels = np.asarray(pixels, dtype=np.float64)
    width, height = image_size
    return np.stack([(pixels[:, 0] + 0.5) / width, 1 - (pixels[:, 1] + 0.5) / height], axis=1)


class Visibility(NamedTuple):
    """What a camera sees of some points (the result of :func:`visibility`).

    Attributes
    ----------
    pixels : (N, 2) float64
        Where they land in the image (see :class:`Projection`).
    facing : (N,) float64
        Cosine of the angle between each point's normal and the direction to
        the camera (1 seen square on, <= 0 from behind).
    visible : (N,) bool
        In front of the camera, inside the image, facing it, and (with
        occluders) not hidden by them.
    """

    pixels: np.ndarray
    facing: np.ndarray
    visible: np.ndarray


def visibility(points, normals, camera, *, occluders=None, tolerance=None):
    """Which points a camera sees, and how squarely.

    Parameters
    ----------
    points : (N, 3) array_like
        World coordinates (on the surface of ``occluders``, if given).
    normals : (N, 3) array_like
        The surface's normals there (any length; the outside of the surface).
    camera : Camera
    occluders : pvtexmap.bvh.MeshArrays, optional
        A triangle mesh (its normals are not used) that may hide the points
        (usually their own surface): a point is hidden when the segment from
        it to the camera's centre hits a triangle further than ``tolerance``
        from it.
    tolerance : float, optional
        How far from its point a hit starts to count; default 1e-6 of the
        occluders' bounding-box diagonal (the surface the point lies on is
        hit at distance 0).

    Returns
    -------
    Visibility
        A point counts as inside the image when its pixel centre would be,
        ``-0.5 <= x < W - 0.5`` and ``-0.5 <= y < H - 0.5``.

    Examples
    --------
    Two points of a floor seen from above, one of them under a roof:

    >>> import numpy as np
    >>> from pvtexmap.bvh import MeshArrays
    >>> from pvtexmap.camera import camera_from_view, visibility
    >>> cam = camera_from_view((0, 0, 10), (0, 0, 0), (0, 1, 0), 40, (64, 64))
    >>> roof = MeshArrays(np.array([[0.1, -1, 1], [2, -1, 1], [0.1, 1, 1.0]]), [[0, 1, 2]], None)
    >>> seen = visibility([[-0.5, 0, 0], [0.5, 0, 0]], [[0, 0, 1], [0, 0, 1]], cam,
    ...                   occluders=roof)
    >>> seen.visible.tolist()
    [True, False]
    """
    points = as_points(points).astype(np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    if normals.shape != points.shape:
        raise ValueError(f"normals must be (N, 3) like the points, got {normals.shape}")
    seen = _in_view(points, normals, camera)
    if occluders is not None and seen.visible.any():
        rows = np.flatnonzero(seen.visible)
        seen.visible[rows[hidden(points[rows], camera.center, occluders,
                                      tolerance=tolerance)]] = False
    return seen


def _in_view(points, normals, camera):
    """:class:`Visibility` without occlusion: in front of the camera, inside its image,
    facing it."""
    projection = project_points(points, camera)
    to_camera = camera.center - points
    length = np.linalg.norm(normals, axis=1) * np.linalg.norm(to_camera, axis=1)
    facing = np.divide(np.einsum("ij,ij->i", normals, to_camera), length,
                       out=np.zeros(len(points)), where=length > 0)
    width, height = camera.image_size
    x, y = projection.pixels.T
    visible = ((projection.depth > 0) & (facing > 0) & (x >= -0.5) & (x < width - 0.5)
               & (y >= -0.5) & (y < height - 0.5))
    return Visibility(projection.pixels, facing, visible)


def hidden(points, centers, occluders, *, tolerance=None):
    """Whether each point's segment to its camera's centre hits a triangle of ``occluders``.

    What :func:`visibility` hides points by; on a mesh split into pieces, a
    point is hidden when it is hidden by any piece (the pieces' flags OR-ed).

    Parameters
    ----------
    points : (N, 3) array_like
        The points.
    centers : (3,) or (N, 3) array_like
        The camera's centre, or one per point.
    occluders : pvtexmap.bvh.MeshArrays
        The triangles that may hide them (none: nothing is hidden).
    tolerance : float, optional
        How far from its point (and from the centre) a hit starts to count;
        default 1e-6 of the occluders' bounding-box diagonal (give the whole
        mesh's for a piece of it).

    Returns
    -------
    (N,) bool

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.bvh import MeshArrays
    >>> from pvtexmap.camera import hidden
    >>> roof = MeshArrays(np.array([[0.1, -1, 1], [2, -1, 1], [0.1, 1, 1.0]]), [[0, 1, 2]], None)
    >>> hidden([[-0.5, 0, 0], [0.5, 0, 0]], [0, 0, 10], roof).tolist()
    [False, True]
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 0 or len(occluders.triangles) == 0:
        return np.zeros(len(points), bool)
    occluder_points = np.asarray(occluders.points, dtype=np.float64)
    if tolerance is None:
        tolerance = 1e-6 * float(np.linalg.norm(np.ptp(occluder_points, axis=0)))
    to_camera = np.asarray(centers, dtype=np.float64) - points
    distance = np.linalg.norm(to_camera, axis=1)
    hits = ray_hits(occluder_points, occluders.triangles, points, to_camera,
                    max_distance=float(distance.max()), min_distance=tolerance)
    return (hits.triangle >= 0) & (hits.distance < distance - tolerance)


def bake_views(raster, mesh, views, *, blend="angle", occlusion=True):
    """Colours of photos from calibrated cameras, baked into a mesh's texture.

    Parameters
    ----------
    raster : Raster
        From :func:`pvtexmap.bake.rasterize_uv` on the mesh's texture
        coordinates and ``mesh.triangles``.
    mesh : pvtexmap.bvh.MeshArrays
        The mesh's points, triangles and point normals.
    views : sequence of (image, Camera)
        The photos ((H, W) or (H, W, C) arrays, row 0 at the top, all with
        the same channels) and the cameras that took them (each camera's
        ``image_size`` is its photo's ``(W, H)``).
    blend : {"angle", "best"}, default: "angle"
        ``"angle"``: per texel, the mean of the views that see it, weighted by
        the cosine of the angle between the surface normal and the direction
        to each camera; ``"best"``: the single view seeing it most squarely.
    occlusion : bool, default: True
        Whether the mesh hides itself (:func:`visibility`).

    Returns
    -------
    colours : (H, W, C) float64
        In the photos' units (0..255 for uint8), bilinear samples of each
        photo at the texel's surface point; zeros where no view sees it.
    mask : (H, W) uint8
        The raster's mask, with ``TEXEL_MISSED`` where no view sees the texel.

    Notes
    -----
    A padding texel takes the colour of the nearest point of its chart's
    triangle (its barycentric coordinates clamped), so the padding repeats
    the chart's edge.
    """
    blend = as_choice(blend, "blend", BLENDS)
    if len(views) == 0:
        raise ValueError("bake_views needs at least one (image, camera) view")
    channels = {1 if np.ndim(image) == 2 else np.shape(image)[2] for image, _ in views}
    if len(channels) != 1:
        raise ValueError(f"the views' images must have the same channels, got {sorted(channels)}")
    inside = raster.triangle >= 0
    weights = np.clip(raster.barycentric[inside], 0.0, None)
    weights /= weights.sum(axis=1, keepdims=True)
    clamped = np.zeros_like(raster.barycentric)
    clamped[inside] = weights
    onto_surface = Raster(raster.triangle, clamped, raster.mask)
    points = texel_values(onto_surface, mesh.triangles, mesh.points)[inside]
    normals = texel_values(onto_surface, mesh.triangles, mesh.normals)[inside]
    total = np.zeros((points.shape[0], channels.pop()))
    best = np.zeros(points.shape[0])
    for image, camera in views:
        if tuple(np.shape(image)[1::-1]) != tuple(camera.image_size):
            raise ValueError(f"a view's image is {np.shape(image)[1]} x {np.shape(image)[0]} "
                             f"but its camera's image_size is {camera.image_size}")
    seen = [_in_view(points, normals, camera) for _, camera in views]
    if occlusion:  # every view's rays in one query: one tree over the mesh
        rows = [np.flatnonzero(view.visible) for view in seen]
        centers = np.concatenate([np.broadcast_to(camera.center, (r.size, 3))
                                  for r, (_, camera) in zip(rows, views)])
        if centers.size:
            hidden_rows = hidden(points[np.concatenate(rows)], centers, mesh)
            ends = np.cumsum([r.size for r in rows])[:-1]
            for view, r, h in zip(seen, rows, np.split(hidden_rows, ends)):
                view.visible[r[h]] = False
    for (image, camera), view in zip(views, seen):
        rows = np.flatnonzero(view.visible)
        colours = sample_texture(image, pixels_to_uv(view.pixels[rows], camera.image_size),
                                 method="bilinear", wrap="clamp")
        weight = view.facing[rows]
        if blend == "angle":
            total[rows] += weight[:, None] * colours
            best[rows] += weight
        else:
            better = weight > best[rows]
            total[rows[better]] = colours[better]
            best[rows[better]] = weight[better]
    seen_any = best > 0
    if blend == "angle":
        total[seen_any] /= best[seen_any, None]
    colours = np.zeros(raster.triangle.shape + (total.shape[1],))
    colours[inside] = total
    mask = raster.mask.copy()
    missed = np.zeros(raster.triangle.shape, bool)
    missed[inside] = ~seen_any
    mask[missed] |= TEXEL_MISSED
    return colours, mask
