"""The data boundary for images: files, ``pyvista.Texture`` and ``vtkImageData`` as arrays.

:func:`read_image` turns whatever a user passes as a texture or normal map
into the ``(H, W, C)`` array, row 0 at the top, that the core functions
(:func:`pvtexmap.sample_texture`, :func:`pvtexmap.decode_normal_map`) take;
:func:`image_data`, :func:`encode_png` and :func:`write_image` go the other way.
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


def _run_reader(reader, what):
    """The vtkImageData ``reader`` makes, or a ValueError naming ``what`` with VTK's error."""
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.util.vtkConstants import VTK_STRING

    errors = []

    @calldata_type(VTK_STRING)
    def on_error(_obj, _event, message):
        errors.append(str(message).strip().splitlines()[-1])

    reader.AddObserver("ErrorEvent", on_error)
    reader.Update()
    data = reader.GetOutput()
    if errors or data.GetNumberOfPoints() == 0:
        raise ValueError(f"cannot read {what}: {errors[-1] if errors else 'no pixels'}")
    return data


def _read_image_file(path, name):
    """The vtkImageData VTK's reader for ``path`` makes."""
    from vtkmodules.vtkIOImage import vtkImageReader2Factory

    if not path.is_file():
        raise ValueError(f"{name} file {str(path)!r} does not exist")
    problem = _png_problem(path.read_bytes())
    if problem:
        raise ValueError(f"cannot read {name} file {str(path)!r}: {problem}")
    reader = vtkImageReader2Factory.CreateImageReader2(str(path))
    if reader is None:
        raise ValueError(
            f"cannot read {name} file {str(path)!r}: it is not an image format VTK "
            "reads (PNG, JPEG, TIFF, BMP, PNM)"
        )
    reader.SetFileName(str(path))
    return _run_reader(reader, f"{name} file {str(path)!r}")


def decode_image(data, *, name="image"):
    """The pixels of a PNG or JPEG file's bytes (an image embedded in a glTF file, say).

    Parameters
    ----------
    data : bytes
        The whole file.
    name : str, optional
        What to call the image in error messages.

    Returns
    -------
    (H, W, C) numpy.ndarray
        uint8, or uint16 for a 16-bit PNG; row 0 at the top.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.imagedata import decode_image, encode_png
    >>> pixels = np.arange(24, dtype=np.uint8).reshape(2, 4, 3)
    >>> bool((decode_image(encode_png(pixels)) == pixels).all())
    True
    """
    from vtkmodules.vtkIOImage import vtkJPEGReader, vtkPNGReader

    data = bytes(data)
    if data[:8] == _PNG_SIGNATURE:
        problem = _png_problem(data)
        if problem:
            raise ValueError(f"cannot read {name}: {problem}")
        reader = vtkPNGReader()
    elif data[:3] == b"\xff\xd8\xff":
        reader = vtkJPEGReader()
    else:
        raise ValueError(f"cannot read {name}: it is neither a PNG nor a JPEG image")
    if hasattr(reader, "SetStream"):  # VTK >= 9.3
        from vtkmodules.vtkIOCore import vtkMemoryResourceStream

        stream = vtkMemoryResourceStream()
        stream.SetBuffer(data, len(data), True)
        reader.SetStream(stream)
    else:  # ParaView 5.11's VTK 9.2
        reader.SetMemoryBuffer(data)
        reader.SetMemoryBufferLength(len(data))
    return _image_data_pixels(_run_reader(reader, name), name)


PNG_COMPRESSION = 3  # zlib level: half the time of the usual 6, as small with the Up filter


def _png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(pixels, *, name="image"):
    """An ``(H, W[, C])`` uint8 or uint16 image (row 0 at the top) as PNG file bytes.

    16-bit images stay 16-bit; 1 to 4 channels (gray, gray + alpha, RGB,
    RGBA). Float images are refused: scale them to uint8 or uint16 first.
    Every row is stored with PNG's Up filter (the difference to the row
    above) and zlib level 3: the size of libpng's adaptive filters at level
    6 for textures and normal maps, in a third of the time, and zlib lets
    other threads run meanwhile (a writer encodes its images side by side).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.imagedata import encode_png
    >>> encode_png(np.zeros((2, 2, 3), np.uint8))[:8]
    b'\\x89PNG\\r\\n\\x1a\\n'
    """
    pixels = np.asarray(pixels)
    if pixels.dtype not in (np.uint8, np.uint16):
        raise TypeError(f"{name} must be uint8 or uint16 to be written as PNG, got "
                        f"{pixels.dtype}; scale it first (for example np.uint8(x * 255))")
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or not 1 <= pixels.shape[2] <= 4 or 0 in pixels.shape:
        raise ValueError(f"{name} must have shape (H, W) or (H, W, C) with 1 to 4 channels, "
                         f"got {pixels.shape}")
    height, width, channels = pixels.shape
    depth = pixels.dtype.itemsize * 8
    rows = (pixels.astype(">u2") if depth == 16 else np.ascontiguousarray(pixels))
    rows = rows.view(np.uint8).reshape(height, -1)
    filtered = np.empty((height, rows.shape[1] + 1), np.uint8)
    filtered[:, 0] = 2  # the Up filter: each byte minus the one above it, modulo 256
    filtered[0, 1:] = rows[0]
    np.subtract(rows[1:], rows[:-1], out=filtered[1:, 1:])
    color_type = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    header = struct.pack(">IIBBBBB", width, height, depth, color_type, 0, 0, 0)
    return (_PNG_SIGNATURE + _png_chunk(b"IHDR", header)
            + _png_chunk(b"IDAT", zlib.compress(filtered, PNG_COMPRESSION))
            + _png_chunk(b"IEND", b""))


def write_image(image, path, *, name="image"):
    """Write an image (anything :func:`read_image` reads) as a PNG file, 8- or 16-bit.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from pvtexmap.imagedata import read_image, write_image
    >>> image = np.array([[[0, 1000, 65535]]], dtype=np.uint16)
    >>> path = os.path.join(tempfile.mkdtemp(), "one.png")
    >>> write_image(image, path)
    >>> read_image(path).tolist(), read_image(path).dtype
    ([[[0, 1000, 65535]]], dtype('uint16'))
    """
    data = encode_png(read_image(image, name=name), name=name)
    try:
        Path(path).write_bytes(data)
    except OSError as error:
        raise ValueError(f"cannot write {str(path)!r}: {error.strerror or error}") from None


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _png_problem(data):
    """What is broken in the PNG file ``data`` (bytes), or None (also for other formats).

    VTK's PNG reader crashes the process on a broken file, so the chunk
    structure and checksums are checked before it sees one.
    """
    data = memoryview(data)
    if data[:8] != _PNG_SIGNATURE:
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

