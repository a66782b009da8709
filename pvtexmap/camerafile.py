"""Camera files: a calibrated camera in OpenCV's conventions, as JSON or YAML.

A file holds a mapping with the intrinsics ``K`` (3 x 3, or OpenCV's name
``camera_matrix``), the world-to-camera rotation ``R`` (3 x 3, or a Rodrigues
vector ``rvec``), the translation ``t`` (``tvec``), optionally the distortion
coefficients ``distortion`` (``dist_coeffs``: k1, k2, p1, p2[, k3]) and the
image size ``image_size`` (``[W, H]``, or ``width`` and ``height``). Matrices
are nested lists, flat lists, or what ``cv2.FileStorage`` writes (mappings
with ``rows``, ``cols`` and ``data``; its YAML header and ``!!opencv-matrix``
tags are understood). :func:`save_camera` writes the same files: JSON, or
YAML as ``cv2.FileStorage`` writes it (so OpenCV reads it back too).
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np

from ._checks import as_size
from .camera import as_camera, render_camera
from .fileaccess import replacing

_SUFFIXES = (".json", ".yaml", ".yml")
# the keys of a camera file, and OpenCV's names for the same
_KEYS = {"K": ("K", "camera_matrix"), "R": ("R", "rvec"), "t": ("t", "tvec"),
         "distortion": ("distortion", "dist_coeffs")}


def _matrix(value):
    """A nested or flat list, or cv2.FileStorage's {rows, cols, data} mapping, as an array."""
    if isinstance(value, dict):
        try:
            data = np.asarray(value["data"], dtype=np.float64)
            return data.reshape(int(value["rows"]), int(value["cols"]))
        except (KeyError, ValueError, TypeError):
            raise ValueError("a matrix in a camera file needs rows, cols and data "
                             f"(as cv2.FileStorage writes it), got keys {sorted(value)}") from None
    return np.asarray(value, dtype=np.float64)


def _check_suffix(path):
    if path.suffix.lower() not in _SUFFIXES:
        raise ValueError(f"camera files are .json, .yaml or .yml, got {path.name!r}")


def _load(path):
    text = path.read_text()
    if path.suffix.lower() == ".json":
        return json.loads(text)
    try:
        import yaml
    except ImportError:  # pragma: no cover - pyyaml is a dependency
        raise ValueError(f"reading {path.name} needs pyyaml (pip install pyyaml)") from None
    text = re.sub(r"^%YAML[:\s]\S*\s*\n", "", text)  # OpenCV's "%YAML:1.0" header
    text = text.replace("!!opencv-matrix", "")
    return yaml.safe_load(text)


def read_camera(path, *, image_size=None):
    """Read a camera file (``.json``, ``.yaml`` or ``.yml``).

    Parameters
    ----------
    path : str or os.PathLike
    image_size : (int, int), optional
        ``(W, H)`` when the file does not say (a file that does must agree).

    Returns
    -------
    pvtexmap.camera.Camera

    Examples
    --------
    >>> import json, os, tempfile
    >>> from pvtexmap.camerafile import read_camera
    >>> path = os.path.join(tempfile.mkdtemp(), "cam.json")
    >>> with open(path, "w") as f:
    ...     json.dump({"K": [[500, 0, 319.5], [0, 500, 239.5], [0, 0, 1]],
    ...                "rvec": [0, 0, 0], "t": [0, 0, 5], "image_size": [640, 480]}, f)
    >>> read_camera(path).center.tolist()
    [0.0, 0.0, -5.0]
    """
    path = Path(path)
    _check_suffix(path)
    try:
        data = _load(path)
    except OSError as error:
        raise ValueError(f"cannot read {str(path)!r}: {error.strerror or error}") from None
    except ValueError as error:  # json's and yaml's errors say where the file is broken
        raise ValueError(f"{path.name} is not a camera file: {error}") from None
    except Exception as error:  # yaml raises its own error types
        raise ValueError(f"{path.name} is not a camera file: {error}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path.name} must hold a mapping with K, R and t")
    found = {}
    for key, names in _KEYS.items():
        given = [name for name in names if name in data]
        if len(given) > 1:
            raise ValueError(f"{path.name} gives both {given[0]} and {given[1]}; keep one")
        if given:
            found[key] = _matrix(data[given[0]])
        elif key != "distortion":
            raise ValueError(f"{path.name} has no {' or '.join(names)}")
    size = data.get("image_size")
    if size is None and "width" in data and "height" in data:
        size = (data["width"], data["height"])
    if size is not None and image_size is not None and tuple(size) != tuple(image_size):
        raise ValueError(f"{path.name} is for a {size[0]} x {size[1]} image, not "
                         f"{image_size[0]} x {image_size[1]}")
    size = size if size is not None else image_size
    if size is None:
        raise ValueError(f"{path.name} gives no image_size (or width and height); give it")
    return as_camera(found["K"], found["R"].reshape(-1) if found["R"].size == 3 else found["R"],
                     found["t"].reshape(-1), image_size=size,
                     distortion=found.get("distortion"))


def to_camera(camera, *, image_size=None):
    """A :class:`pvtexmap.camera.Camera` from any of the forms a camera is given in.

    Parameters
    ----------
    camera : str, os.PathLike, tuple, dict, pyvista.Plotter, pyvista.Camera, vtkCamera or Camera
        A camera file (``.json``, ``.yaml``, ``.yml``: :func:`read_camera`);
        OpenCV's ``(K, R, t)`` or ``(K, R, t, distortion)`` (``R`` a 3 x 3
        matrix or a Rodrigues vector); a dict of those with ``K``, ``R``,
        ``t`` and optionally ``distortion`` and ``image_size``; a plotter
        (its active camera and window size); a PyVista or VTK camera
        (perspective, with ``image_size``); or a Camera, returned as it is.
    image_size : int or (int, int), optional
        ``(W, H)`` of the image, where the camera does not say (a camera that
        does must agree).

    Returns
    -------
    pvtexmap.camera.Camera

    Raises
    ------
    TypeError
        For anything else.
    ValueError
        For a camera without the image size it needs, or one that disagrees
        with ``image_size``.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.camerafile import to_camera
    >>> K = [[500, 0, 319.5], [0, 500, 239.5], [0, 0, 1]]
    >>> cam = to_camera((K, np.eye(3), [0, 0, 5]), image_size=(640, 480))
    >>> cam.image_size, cam.center.tolist()
    ((640, 480), [0.0, 0.0, -5.0])
    >>> given = {"K": K, "R": [0, 0, 0], "t": [0, 0, 5], "image_size": [640, 480]}
    >>> to_camera(given).center.tolist() == cam.center.tolist()
    True
    """
    if image_size is not None:
        image_size = as_size(image_size, "image_size")
    if isinstance(camera, (str, os.PathLike)):
        return read_camera(camera, image_size=image_size)
    if isinstance(camera, dict):
        unknown = set(camera) - {"K", "R", "t", "distortion", "image_size"}
        if unknown:
            raise ValueError(f"a camera mapping has K, R, t and optionally distortion and "
                             f"image_size, not {sorted(unknown)}")
        given = dict(camera)
        size = given.pop("image_size", None)
        if size is not None and image_size is not None and tuple(size) != tuple(image_size):
            raise ValueError(f"the camera says image_size {tuple(size)}, not {image_size}")
        size = size if size is not None else image_size
        if size is None or not {"K", "R", "t"} <= set(given):
            raise ValueError("a camera mapping needs K, R, t and image_size (here or as "
                             "image_size=)")
        return as_camera(given["K"], given["R"], given["t"], image_size=size,
                         distortion=given.get("distortion"))
    if isinstance(camera, (tuple, list)) and len(camera) in (3, 4):
        if image_size is None:
            raise ValueError("a camera given as (K, R, t) needs image_size=(W, H)")
        return as_camera(*camera[:3], image_size=image_size,
                         distortion=camera[3] if len(camera) == 4 else None)
    try:  # a Camera, a plotter or a VTK/PyVista camera (image_size is checked above)
        return render_camera(camera, image_size)
    except TypeError:
        raise TypeError("camera must be a pyvista.Camera (with image_size), a plotter, "
                        "(K, R, t[, distortion]) as OpenCV gives them, a mapping of those, a "
                        f"camera file or a pvtexmap.camera.Camera, got "
                        f"{type(camera).__name__}") from None


def save_camera(path, camera, *, image_size=None):
    """Write a camera file (``.json``, ``.yaml`` or ``.yml``) that :func:`read_camera` reads.

    The file holds ``K``, ``R`` (the 3 x 3 matrix), ``t``, ``distortion`` and
    ``image_size``, every number written so that it reads back exactly. JSON
    holds nested lists; YAML is OpenCV's (``%YAML:1.0`` with ``!!opencv-matrix``
    nodes), so ``cv2.FileStorage`` reads it too. Pass the camera of a render,
    then ``mesh.texmap.project(path)`` or ``pvtexmap project --camera path``
    maps the mesh the way the render shows it.

    Parameters
    ----------
    path : str or os.PathLike
        Written under a temporary name and renamed when complete.
    camera : pyvista.Plotter, pyvista.Camera, vtkCamera or pvtexmap.camera.Camera
        A plotter gives its camera and its window size; a PyVista or VTK
        camera needs ``image_size`` (see
        :func:`pvtexmap.camera.render_camera`).
    image_size : (int, int), optional
        ``(W, H)`` of the render the camera made (a plotter's window size by
        default).

    Returns
    -------
    pvtexmap.camera.Camera
        The camera written.

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> from pvtexmap.camerafile import read_camera, save_camera
    >>> pl = pv.Plotter(off_screen=True, window_size=(640, 480))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> path = os.path.join(tempfile.mkdtemp(), "view.yaml")
    >>> saved = save_camera(path, pl)
    >>> pl.close()
    >>> back = read_camera(path)
    >>> back.image_size, bool((back.K == saved.K).all() and (back.R == saved.R).all())
    ((640, 480), True)
    """
    path = Path(path)
    _check_suffix(path)
    camera = render_camera(camera, None if image_size is None else as_size(image_size,
                                                                           "image_size"))
    entries = {"K": camera.K, "R": camera.R, "t": camera.t, "distortion": camera.distortion}
    if path.suffix.lower() == ".json":
        data = {key: value.tolist() for key, value in entries.items()}
        text = json.dumps({**data, "image_size": list(camera.image_size)}, indent=2) + "\n"
    else:
        text = "%YAML:1.0\n---\n" + "".join(
            _opencv_matrix(key, value.reshape(-1, 1) if value.ndim == 1 else value)
            for key, value in entries.items())
        text += f"image_size: [ {camera.image_size[0]}, {camera.image_size[1]} ]\n"
    with replacing(path) as file:
        file.write(text.encode())
    return camera


def _opencv_matrix(key, matrix):
    """A matrix as cv2.FileStorage writes it in YAML (``rows``, ``cols``, ``dt``, ``data``)."""
    data = ", ".join(_yaml_number(value) for value in matrix.ravel())
    return (f"{key}: !!opencv-matrix\n   rows: {matrix.shape[0]}\n   cols: {matrix.shape[1]}\n"
            f"   dt: d\n   data: [ {data} ]\n")


def _yaml_number(value):
    """``repr`` of a float, which reads back exactly, in a form YAML 1.1 reads as a float:
    PyYAML takes ``1e-05`` for a string, ``1.0e-05`` for the number."""
    text = repr(float(value))
    mantissa, e, exponent = text.partition("e")
    return f"{mantissa}.0e{exponent}" if e and "." not in mantissa else text
