"""The data boundary for images: files, ``pyvista.Texture`` and ``vtkImageData`` as arrays.

:func:`read_image` turns whatever a user passes as a texture or normal map
into the ``(H, W, C)`` array, row 0 at the top, that the core functions
(:func:`pvtexmap.sample_texture`, :func:`pvtexmap.decode_normal_map`) take;
:func:`image_data` and :func:`write_png` go the other way, for baked images.
Only numpy and vtkmodules are imported here (no pyvista).
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkObjectBase
from vtkmodules.vtkCommonDataModel import vtkImageData


def read_image(image, *, name="image"):
    """The pixels of an image file, ``pyvista.Texture`` or ``vtkImageData`` as an array.

    This is the data boundary for images: it reads and converts, and the core
    function the pixels go to (:func:`pvtexmap.sample_texture`,
    :func:`pvtexmap.decode_normal_map`, ...) checks them, once.

    Parameters
    ----------
    image : str, os.PathLike, numpy.ndarray, pyvista.Texture or vtkImageData
        A file VTK's image readers know (PNG, including 16-bit PNG, JPEG, TIFF,
        BMP, PNM), an ``(H, W)`` or ``(H, W, C)`` array (returned as it is), a
        ``vtkTexture`` (a ``pyvista.Texture`` is one) or a 2-D ``vtkImageData``
        (row 0 at the bottom, as VTK stores it).
    name : str, optional
        What to call the image in error messages.

    Returns
    -------
    numpy.ndarray
        ``(H, W, C)`` pixels in the file's or image's dtype (a view where
        possible), row 0 at the top of the picture (v = 1); an array passes
        through unchanged.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.imagedata import read_image
    >>> image = np.zeros((4, 8, 3), np.uint8)
    >>> read_image(image) is image
    True
    """
    if isinstance(image, (str, os.PathLike)):
        pixels = _image_data_pixels(_read_image_file(Path(image), name), name)
    elif isinstance(image, vtkObjectBase):
        data = image.GetInput() if image.IsA("vtkTexture") else image
        if data is None:
            raise ValueError(f"{name}: the vtkTexture has no input image; give it one first")
        if not isinstance(data, vtkImageData):
            raise TypeError(
                f"{name} must be a vtkImageData or vtkTexture, got {type(data).__name__}"
            )
        pixels = _image_data_pixels(data, name)
    elif isinstance(image, (np.ndarray, list, tuple)):
        return image
    else:
        raise TypeError(
            f"{name} must be an image file path, a numpy array (H, W[, C]), a "
            f"pyvista.Texture or a vtkImageData, got {type(image).__name__}"
        )
    return pixels


def _read_image_file(path, name):
    """The vtkImageData VTK's reader for ``path`` makes."""
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.util.vtkConstants import VTK_STRING
    from vtkmodules.vtkIOImage import vtkImageReader2Factory

    if not path.is_file():
        raise ValueError(f"{name} file {str(path)!r} does not exist")
    problem = _png_problem(path)
    if problem:
        raise ValueError(f"cannot read {name} file {str(path)!r}: {problem}")
    reader = vtkImageReader2Factory.CreateImageReader2(str(path))
    if reader is None:
        raise ValueError(
            f"cannot read {name} file {str(path)!r}: it is not an image format VTK "
            "reads (PNG, JPEG, TIFF, BMP, PNM)"
        )
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(_obj, _event, message):
        errors.append(str(message).strip().splitlines()[-1])

    reader.AddObserver("ErrorEvent", on_error)
    reader.SetFileName(str(path))
    reader.Update()
    data = reader.GetOutput()
    if errors or data.GetNumberOfPoints() == 0:
        detail = errors[-1] if errors else "no pixels"
        raise ValueError(f"cannot read {name} file {str(path)!r}: {detail}")
    return data


def _png_problem(path):
    """What is broken in the PNG file ``path``, or None (also for other formats).

    VTK's PNG reader crashes the process on a broken file, so the chunk
    structure and checksums are checked before it sees one.
    """
    with open(path, "rb") as file:
        data = memoryview(file.read())
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    pos = 8
    while pos + 12 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        end = pos + 12 + length
        if end > len(data):
            break
        if zlib.crc32(data[pos + 4:end - 4]) != struct.unpack(">I", data[end - 4:end])[0]:
            return f"its {kind.decode('latin-1')} chunk is corrupt (checksum mismatch)"
        if pos == 8 and kind != b"IHDR":
            return "it has no PNG header (IHDR chunk)"
        if kind == b"IEND":
            return None
        pos = end
    return "the PNG file is truncated"


def _image_data_pixels(data, name):
    """The point scalars of a 2-D vtkImageData as (H, W, C), row 0 at the top."""
    width, height, depth = data.GetDimensions()
    if data.GetNumberOfPoints() == 0:
        raise ValueError(f"{name} is empty (a vtkImageData with no points)")
    if depth != 1:
        raise ValueError(
            f"{name} is a 3-D vtkImageData (dimensions {width} x {height} x {depth}); "
            "give a 2-D image"
        )
    scalars = data.GetPointData().GetScalars()
    if scalars is None:
        raise ValueError(f"{name}: the vtkImageData has no point scalars (pixel values)")
    return vtk_to_numpy(scalars).reshape(height, width, -1)[::-1]


def image_data(pixels, *, name="Image", arrays=()):
    """A 2-D ``vtkImageData`` holding an image, its texels placed in texture space.

    Parameters
    ----------
    pixels : (H, W) or (H, W, C) array
        The image, row 0 at the top (v = 1): the active point scalars.
    name : str, default: "Image"
        Their name.
    arrays : iterable of (str, (H, W) or (H, W, C) array), optional
        More point arrays of the same size (a bake's mask, other baked arrays).

    Returns
    -------
    vtkImageData
        ``W x H x 1`` points with origin ``(0.5/W, 0.5/H, 0)`` and spacing
        ``(1/W, 1/H, 1)``: each point sits at its texel's centre in (u, v),
        row 0 at the bottom as VTK stores images (:func:`read_image` reads it
        back the right way up).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.imagedata import image_data, read_image
    >>> image = np.arange(6, dtype=np.uint8).reshape(2, 3)
    >>> data = image_data(image, name="Values")
    >>> data.GetDimensions(), data.GetPointData().GetScalars().GetName()
    ((3, 2, 1), 'Values')
    >>> read_image(data)[..., 0].tolist()
    [[0, 1, 2], [3, 4, 5]]
    """
    pixels = np.asarray(pixels)
    height, width = pixels.shape[:2]
    data = vtkImageData()
    data.SetDimensions(width, height, 1)
    data.SetSpacing(1.0 / width, 1.0 / height, 1.0)
    data.SetOrigin(0.5 / width, 0.5 / height, 0.0)
    for index, (array_name, values) in enumerate([(name, pixels), *arrays]):
        values = np.asarray(values)
        if values.shape[:2] != (height, width):
            raise ValueError(f"array {array_name!r} has shape {values.shape}; every array of "
                             f"the image needs ({height}, {width}[, C])")
        rows = np.ascontiguousarray(values[::-1]).reshape(height * width, -1)
        vtk_array = numpy_to_vtk(rows[:, 0] if rows.shape[1] == 1 else rows, deep=True)
        vtk_array.SetName(array_name)
        if index == 0:
            data.GetPointData().SetScalars(vtk_array)
        else:
            data.GetPointData().AddArray(vtk_array)
    return data


def write_png(path, pixels):
    """Write an 8- or 16-bit PNG (grey, grey + alpha, RGB or RGBA).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    pixels : (H, W) or (H, W, C) uint8 or uint16 array
        The image, row 0 at the top; C from 1 to 4.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from pvtexmap.imagedata import read_image, write_png
    >>> image = np.array([[[0, 1000, 65535]]], dtype=np.uint16)
    >>> path = os.path.join(tempfile.mkdtemp(), "one.png")
    >>> write_png(path, image)
    >>> read_image(path).tolist(), read_image(path).dtype
    ([[[0, 1000, 65535]]], dtype('uint16'))
    """
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.util.vtkConstants import VTK_STRING
    from vtkmodules.vtkIOImage import vtkPNGWriter

    pixels = np.asarray(pixels)
    if pixels.dtype not in (np.uint8, np.uint16):
        raise TypeError(f"a PNG holds uint8 or uint16 pixels, got {pixels.dtype}; convert them "
                        "first (for example with pvtexmap.normalmap.encode_normal_map)")
    if pixels.ndim not in (2, 3) or (pixels.ndim == 3 and not 1 <= pixels.shape[2] <= 4) \
            or 0 in pixels.shape:
        raise ValueError(f"a PNG holds an (H, W) or (H, W, C) image with 1 to 4 channels, "
                         f"got shape {pixels.shape}")
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(_obj, _event, message):
        errors.append(str(message).strip().splitlines()[-1])

    writer = vtkPNGWriter()
    writer.AddObserver("ErrorEvent", on_error)
    writer.SetFileName(str(path))
    writer.SetInputData(image_data(pixels))
    writer.Write()
    if errors:
        raise ValueError(f"cannot write {str(path)!r}: {errors[-1]}")
