"""The data boundary for images: files, ``pyvista.Texture`` and ``vtkImageData`` as arrays.

:func:`read_image` turns whatever a user passes as a texture or normal map
into the ``(H, W, C)`` array, row 0 at the top, that the core functions
(:func:`pvtexmap.sample_texture`, :func:`pvtexmap.decode_normal_map`) take;
:func:`image_data`, :func:`encode_png` and :func:`write_image` go the other way,
:func:`stored_image` gives an image the dtype a file stores,
:func:`color_table` turns a colour map into the table of colours a texture holds,
:func:`read_texture_1d` reads a 1-D texture (colour map, lookup table, row) and
:func:`read_series` the frames of an animated texture.

Image files may come from anyone, so they are decoded by Pillow, which
raises on corrupt data where VTK's image readers crash the process, and
only after the size its header declares is checked against ``max_pixels``.
The format is decided by the file's content, never its name, and only
texture formats are read (PNG, JPEG, BMP, TIFF, PNM): nothing that names
other files, as a MetaImage header does. Pillow reads 16-bit colour PNGs as
8-bit, so 16-bit PNGs are decoded here (chunks checked, IDAT inflated no
further than the header's size, rows unfiltered by ``unfilter_png`` in
``src/imagedata.cpp``). Only numpy, vtkmodules and (when a file is decoded)
Pillow are imported here (no pyvista).
"""

from __future__ import annotations

import glob
import io
import os
import re
import struct
import zlib
from pathlib import Path
from typing import NamedTuple

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkObjectBase
from vtkmodules.vtkCommonDataModel import vtkImageData

from . import _kernels
from ._checks import OptionError, as_image
from .fileaccess import MAX_IMAGE_BYTES, MAX_PIXELS, FileFormatError, read_bytes, replacing
from .series import TextureSeries
from .texturedtypes import image_kind, keep_encoding


def read_image(image, *, name="image", max_pixels=MAX_PIXELS):
    """The pixels of an image file, ``pyvista.Texture`` or ``vtkImageData`` as an array.

    This is the data boundary for images: it reads and converts, and the core
    function the pixels go to (:func:`pvtexmap.sample_texture`,
    :func:`pvtexmap.decode_normal_map`, ...) checks them, once.

    Parameters
    ----------
    image : str, os.PathLike, numpy.ndarray, pyvista.Texture or vtkImageData
        An image file (PNG, including 16-bit PNG, JPEG, BMP, TIFF or PNM,
        recognized by its content), an ``(H, W)`` or ``(H, W, C)`` array
        (returned as it is), a ``vtkTexture`` (a ``pyvista.Texture`` is one)
        or a 2-D ``vtkImageData`` (row 0 at the bottom, as VTK stores it).
    name : str, optional
        What to call the image in error messages.
    max_pixels : int, optional
        A file whose header declares more pixels (width x height) is refused
        before anything is decoded; the default is
        :data:`pvtexmap.fileaccess.MAX_PIXELS` (2**28).

    Returns
    -------
    numpy.ndarray
        ``(H, W, C)`` pixels, row 0 at the top of the picture (v = 1): for a
        file uint8 (uint16 for a 16-bit PNG, PGM or TIFF), 1 channel for
        grey, 2 for grey + alpha, 3 for RGB (a CMYK JPEG too), 4 for RGBA (a
        palette with transparency too); for a VTK image its dtype (a view
        where possible); an array passes through unchanged. The pixels of a
        PNG or JPEG file keep its bytes while they live, so a textured file
        written with them unchanged stores that file (a JPEG stays the JPEG).

    Raises
    ------
    FileFormatError
        The file is corrupt, truncated, larger than ``max_pixels`` or not a
        texture image; the message names the file and what is wrong.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.imagedata import read_image
    >>> image = np.zeros((4, 8, 3), np.uint8)
    >>> read_image(image) is image
    True
    """
    if isinstance(image, (str, os.PathLike)):
        max_pixels = _as_max_pixels(max_pixels)
        path = Path(image)
        if not path.is_file():
            raise ValueError(f"{name} file {str(path)!r} does not exist")
        data = read_bytes(path, limit=MAX_IMAGE_BYTES, element=name)
        try:
            pixels = _decode(data, max_pixels)
        except _Refused as refused:
            raise FileFormatError(path, str(refused), element=name,
                                  advice=refused.advice) from None
        # a PNG or JPEG written again unchanged is written as these bytes
        return keep_encoding(pixels, data) if image_kind(data) else pixels
    if isinstance(image, vtkObjectBase):
        data = image.GetInput() if image.IsA("vtkTexture") else image
        if data is None:
            raise ValueError(f"{name}: the vtkTexture has no input image; give it one first")
        if not isinstance(data, vtkImageData):
            raise TypeError(
                f"{name} must be a vtkImageData or vtkTexture, got {type(data).__name__}"
            )
        return _image_data_pixels(data, name)
    if isinstance(image, (np.ndarray, list, tuple)):
        return image
    raise TypeError(
        f"{name} must be an image file path, a numpy array (H, W[, C]), a "
        f"pyvista.Texture or a vtkImageData, got {type(image).__name__}"
    )


def decode_image(data, *, name="image", max_pixels=MAX_PIXELS):
    """The pixels of an image file's bytes (an image embedded in a glTF file, say).

    Parameters
    ----------
    data : bytes
        The whole file: PNG, JPEG, BMP, TIFF or PNM, recognized by its content.
    name : str, optional
        What to call the image in error messages.
    max_pixels : int, optional
        Refuse an image whose header declares more pixels, before decoding it.

    Returns
    -------
    (H, W, C) numpy.ndarray
        As :func:`read_image` gives for a file: uint8, or uint16 for a 16-bit
        PNG; row 0 at the top.

    Raises
    ------
    ValueError
        ``"cannot read <name>: ..."``: the data is corrupt, truncated, larger
        than ``max_pixels`` or not a texture image.

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.imagedata import decode_image, encode_png
    >>> pixels = np.arange(24, dtype=np.uint8).reshape(2, 4, 3)
    >>> bool((decode_image(encode_png(pixels)) == pixels).all())
    True
    """
    max_pixels = _as_max_pixels(max_pixels)
    try:
        return _decode(bytes(data), max_pixels)
    except _Refused as refused:
        raise OptionError(f"cannot read {name}: {refused}", advice=refused.advice) from None


class _Refused(ValueError):
    """What is wrong with an image file's bytes (the callers name the file), and what to
    do: a key of :data:`pvtexmap.names.ADVICE`, or None."""

    def __init__(self, problem, advice=None):
        super().__init__(problem)
        self.advice = advice


def _as_max_pixels(value):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"max_pixels must be an int, got {type(value).__name__}")
    if value < 1:
        raise ValueError(f"max_pixels must be at least 1, got {value}")
    return int(value)


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_MAGIC = ((_PNG_SIGNATURE, "PNG"), (b"\xff\xd8\xff", "JPEG"), (b"BM", "BMP"),
          (b"II*\0", "TIFF"), (b"MM\0*", "TIFF"))
_PNM = re.compile(rb"P[1-6]\s")  # PBM, PGM, PPM: plain or raw


def _kind(data):
    """The texture format of a file's bytes, from its first bytes (its magic number)."""
    for magic, kind in _MAGIC:
        if data.startswith(magic):
            return kind
    if _PNM.match(data):
        return "PNM"
    raise _Refused("it is not an image format pvtexmap reads as a texture: PNG, JPEG, BMP, "
                   "TIFF and PNM files are recognized by their content (not their name); "
                   "formats that name other files, as a MetaImage header does, are never read")


def _decode(data, max_pixels):
    kind = _kind(data)
    if kind == "PNG":
        header, idat = _png_structure(data, max_pixels)
        if header.depth == 16 and header.color_type in _PNG_CHANNELS:
            return _png16_pixels(header, idat)
    return _pillow_pixels(data, kind, max_pixels)


def _check_size(width, height, max_pixels):
    """Refuse a header's size that is empty or over ``max_pixels`` (Python ints: no overflow)."""
    if width < 1 or height < 1:
        raise _Refused(f"its header declares {width} x {height} pixels; an image has at least "
                       "one")
    if width * height > max_pixels:
        raise _Refused(f"its header declares {width} x {height} = {width * height:,} pixels, "
                       f"more than the limit of {max_pixels:,}", advice="max_pixels")


def _pillow_pixels(data, kind, max_pixels):
    """Pillow's decode of ``data`` (a ``kind`` file), its size checked from the header first.

    The format's own plugin class parses the header only, and is used instead of
    ``Image.open`` so that no other format is tried and Pillow's global pixel limit
    stays as the user set it: ``max_pixels`` is checked here. A truncated file is an
    error (``ImageFile.LOAD_TRUNCATED_IMAGES`` is left False).
    """
    from PIL import BmpImagePlugin, JpegImagePlugin, PngImagePlugin, PpmImagePlugin, TiffImagePlugin

    opener = {"PNG": PngImagePlugin.PngImageFile, "JPEG": JpegImagePlugin.JpegImageFile,
              "BMP": BmpImagePlugin.BmpImageFile, "TIFF": TiffImagePlugin.TiffImageFile,
              "PNM": PpmImagePlugin.PpmImageFile}[kind]
    try:
        with opener(io.BytesIO(data)) as image:
            _check_size(*image.size, max_pixels)
            image.load()
            return _pillow_array(image)
    except _Refused:
        raise
    except Exception as error:  # noqa: BLE001 - whatever a corrupt file makes the decoder raise
        # (OSError, SyntaxError, struct.error, DecompressionBombError, ...) is its problem
        raise _Refused(f"it is not a valid {kind} file ({type(error).__name__}: "
                       f"{error})") from None


_PILLOW_KEPT = {"L", "LA", "RGB", "RGBA", "I;16", "I;16L", "I;16B", "F"}


def _pillow_array(image):
    """A loaded Pillow image as (H, W, C): 1-bit as uint8 0/255, a palette as RGB (RGBA
    with transparency), CMYK and YCbCr as RGB; grey, grey + alpha, RGB(A), 16-bit grey
    and float kept."""
    mode = image.mode
    if mode == "1":
        image = image.convert("L")
    elif mode in ("P", "PA"):
        image = image.convert("RGBA" if mode == "PA" or "transparency" in image.info else "RGB")
    elif mode == "I":
        raise _Refused("its pixels are 32-bit integers, which no texture has; save it with 8 or "
                       "16 bits per channel")
    elif mode not in _PILLOW_KEPT:
        image = image.convert("RGBA" if "A" in mode.upper() else "RGB")
    # a copy of the bytes Pillow gives (read-only), writable as VTK's images are; np.array
    # of the image would take several times longer
    pixels = np.asarray(image).copy()
    if pixels.dtype.byteorder not in "=|":
        pixels = pixels.astype(pixels.dtype.newbyteorder("="))
    return pixels.reshape(pixels.shape[0], pixels.shape[1], -1)


class _PngHeader(NamedTuple):
    width: int
    height: int
    depth: int
    color_type: int
    channels: int  # of the pixels as stored (a palette index is one)
    interlace: int


_IHDR = struct.Struct(">IIBBBBB")
# colour type: allowed bit depths (PNG specification, table 11.1)
_PNG_DEPTHS = {0: (1, 2, 4, 8, 16), 2: (8, 16), 3: (1, 2, 4, 8), 4: (8, 16), 6: (8, 16)}
_PNG_CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}  # the colour types that have 16-bit pixels
_PNG_CRITICAL = {b"IHDR", b"PLTE", b"IDAT", b"IEND"}
# Deflate's largest ratio: a 258-byte match coded in 2 bits. IDAT data shorter than
# its image's pixel bytes over this cannot hold them, so nothing is allocated for them.
_DEFLATE_RATIO = 1032


def _png_structure(data, max_pixels):
    """The IHDR fields and IDAT chunks of a PNG file, its structure checked.

    Every chunk's length and checksum, IHDR first (13 bytes, valid fields),
    the size against ``max_pixels``, consecutive IDAT chunks holding enough
    data for the declared size, no unknown critical chunk, IEND at the end.
    """
    data = memoryview(data)
    chunks, pos = [], len(_PNG_SIGNATURE)
    while True:
        if pos + 12 > len(data):
            raise _Refused("the PNG file is truncated (it ends before its IEND chunk)")
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        name = kind.decode("latin-1")
        if length > 2**31 - 1:
            raise _Refused(f"its {name!r} chunk at byte {pos} declares {length} bytes, more "
                           "than PNG's 2**31 - 1")
        if not kind.isalpha():
            raise _Refused(f"the chunk at byte {pos} has the type {kind!r}; PNG chunk types are "
                           "four letters")
        end = pos + 12 + length
        if end > len(data):
            raise _Refused(f"the PNG file is truncated (its {name} chunk ends past the end of "
                           "the file)")
        if zlib.crc32(data[pos + 4:end - 4]) != struct.unpack(">I", data[end - 4:end])[0]:
            raise _Refused(f"its {name} chunk is corrupt (checksum mismatch)")
        if (not chunks) != (kind == b"IHDR"):
            raise _Refused("it has no PNG header (IHDR chunk) first" if not chunks
                           else "it has a second IHDR chunk")
        if kind[0:1].isupper() and kind not in _PNG_CRITICAL:
            raise _Refused(f"it has a critical chunk {name} that PNG does not define")
        chunks.append((kind, data[pos + 8:end - 4]))
        if kind == b"IEND":
            break
        pos = end
    header = _png_header(chunks[0][1], max_pixels)
    idat_at = [i for i, (kind, _) in enumerate(chunks) if kind == b"IDAT"]
    if not idat_at:
        raise _Refused("it has no IDAT chunk (no pixel data)")
    if idat_at[-1] - idat_at[0] + 1 != len(idat_at):
        raise _Refused("its IDAT chunks are not consecutive (PNG specification, section 5.6)")
    palettes = [chunk for kind, chunk in chunks[:idat_at[0]] if kind == b"PLTE"]
    if header.color_type == 3 and (len(palettes) != 1 or not 3 <= len(palettes[0]) <= 768
                                   or len(palettes[0]) % 3):
        raise _Refused("its colour type 3 (palette) needs one PLTE chunk of 1 to 256 RGB "
                       "entries before the IDAT data (PNG specification, section 11.2.3)")
    idat = [chunks[i][1] for i in idat_at]
    compressed = sum(len(chunk) for chunk in idat)
    pixel_bytes = header.height * ((header.width * header.channels * header.depth + 7) // 8)
    if compressed * _DEFLATE_RATIO < pixel_bytes:
        raise _Refused(f"its IDAT data ({compressed} bytes) is too short for "
                       f"{header.width} x {header.height} pixels")
    return header, idat


def _png_header(ihdr, max_pixels):
    if len(ihdr) != _IHDR.size:
        raise _Refused(f"its IHDR chunk holds {len(ihdr)} bytes; PNG's holds 13")
    width, height, depth, color_type, compression, filtering, interlace = _IHDR.unpack(ihdr)
    if width > 2**31 - 1 or height > 2**31 - 1:
        raise _Refused(f"its IHDR declares {width} x {height} pixels; PNG allows up to "
                       "2**31 - 1 each way")
    _check_size(width, height, max_pixels)
    if color_type not in _PNG_DEPTHS:
        raise _Refused(f"its IHDR declares colour type {color_type}; PNG's are 0, 2, 3, 4 and 6")
    if depth not in _PNG_DEPTHS[color_type]:
        raise _Refused(f"its IHDR declares bit depth {depth} for colour type {color_type}; "
                       f"PNG allows {_PNG_DEPTHS[color_type]}")
    if compression != 0 or filtering != 0 or interlace not in (0, 1):
        raise _Refused(f"its IHDR declares compression {compression}, filter method "
                       f"{filtering} and interlace {interlace}; PNG defines 0, 0 and 0 or 1")
    return _PngHeader(width, height, depth, color_type, _PNG_CHANNELS.get(color_type, 1),
                     interlace)


_INFLATE_STEP = 1 << 26  # bytes inflated at a time: memory follows the data, not its claims


def _png16_pixels(header, idat):
    """The pixels of a checked 16-bit PNG (not a palette): IDAT inflated into the header's
    rows and no further, unfiltered in place, big-endian samples to uint16."""
    if header.interlace:
        raise _Refused("it is an Adam7-interlaced 16-bit PNG, which pvtexmap does not decode; "
                       "save it without interlacing")
    row_bytes = header.width * header.channels * 2
    expected = header.height * (1 + row_bytes)
    inflater, parts, got = zlib.decompressobj(), [], 0
    try:
        for data in idat:
            while data and got < expected:  # data past the last row is ignored, as by libpng
                parts.append(inflater.decompress(data, min(expected - got, _INFLATE_STEP)))
                got += len(parts[-1])
                data = inflater.unconsumed_tail
    except zlib.error as error:
        raise _Refused(f"its IDAT data is corrupt (zlib: {error})") from None
    if got < expected:
        raise _Refused(f"its IDAT data holds {got // (1 + row_bytes)} of the {header.height} rows "
                       "its IHDR declares")
    rows, at = np.empty(expected, np.uint8), 0
    parts.reverse()
    while parts:  # each part freed once copied: the inflated data is held about once
        part = parts.pop()
        rows[at:at + len(part)] = np.frombuffer(part, np.uint8)
        at += len(part)
    rows = rows.reshape(header.height, 1 + row_bytes)
    bad = _kernels.unfilter_png(rows, header.channels * 2)
    if bad >= 0:
        raise _Refused(f"its row {bad} has filter type {rows[bad, 0]}; PNG's are 0 to 4")
    samples = rows[:, 1:].view(">u2").reshape(header.height, header.width, header.channels)
    return samples.astype(np.uint16)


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

    The file is written under a temporary name and renamed over ``path`` once it is
    complete, so a failed write leaves no half file (and an old file as it was).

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
        with replacing(path) as file:
            file.write(data)
    except OSError as error:
        raise ValueError(f"cannot write {str(path)!r}: {error.strerror or error}") from None


def stored_image(image, *, name="image"):
    """An image (anything :func:`read_image` reads) as a file stores it: uint8 or uint16.

    uint8 and uint16 images are kept as they are; float images (in [0, 1],
    as :func:`pvtexmap.sample_texture` reads them) become uint16, rounded,
    with values outside [0, 1] clipped, so no precision of a float image is
    lost to 8 bits.

    Parameters
    ----------
    image : str, os.PathLike, numpy.ndarray, pyvista.Texture or vtkImageData
    name : str, default: "image"
        What the image is, for error messages.

    Returns
    -------
    (H, W, C) uint8 or uint16 array

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap.imagedata import stored_image
    >>> stored_image(np.array([[[0.0, 0.5, 1.0, 2.0]]], np.float32)).tolist()
    [[[0, 32768, 65535, 65535]]]
    """
    pixels = as_image(read_image(image, name=name), name)
    if pixels.dtype.kind == "f":
        pixels = np.rint(np.clip(pixels, 0.0, 1.0) * 65535).astype(np.uint16)
    return pixels


def color_table(cmap):
    """A colour map as the (K, 3) or (K, 4) uint8 table of colours a texture holds.

    Parameters
    ----------
    cmap : str, matplotlib colormap, vtkLookupTable or (K, 3|4) array
        A matplotlib colour-map name or colormap (256 colours, as VTK's and
        PyVista's lookup tables take them; needs matplotlib), a
        ``vtkLookupTable`` (a ``pyvista.LookupTable``: its K colours with
        alpha), or a table of colours: uint8 values, or floats in [0, 1]
        (clipped, rounded to uint8). Alpha is kept where the table has it.

    Returns
    -------
    (K, 3) or (K, 4) uint8 array

    Raises
    ------
    ValueError
        For a table of another shape, non-finite colours or an unknown name.
    TypeError
        For a table that does not hold numbers.

    Examples
    --------
    >>> from pvtexmap.imagedata import color_table
    >>> color_table([[0.0, 0.5, 1.0], [1.0, 1.0, 1.0]]).tolist()
    [[0, 128, 255], [255, 255, 255]]
    >>> color_table("viridis")[[0, -1]].tolist()
    [[68, 1, 84], [253, 231, 37]]
    """
    if isinstance(cmap, vtkObjectBase) and cmap.IsA("vtkLookupTable"):
        cmap.Build()  # a table made from its ranges when none is set
        return vtk_to_numpy(cmap.GetTable()).astype(np.uint8).reshape(-1, 4)
    if isinstance(cmap, (np.ndarray, list, tuple)):
        table = np.asarray(cmap)
        if table.ndim != 2 or table.shape[1] not in (3, 4) or table.shape[0] == 0:
            raise ValueError(f"cmap must be a colour table of shape (K, 3) or (K, 4), got "
                             f"{table.shape}, or a colour-map name such as 'viridis'")
        if table.dtype.kind == "f":
            if not np.isfinite(table).all():
                raise ValueError("cmap has NaN or infinite colours")
            table = np.rint(np.clip(table, 0.0, 1.0) * 255.0)
        elif table.dtype.kind not in "iu":
            raise TypeError(f"cmap must hold numbers, got dtype {table.dtype}")
        return np.ascontiguousarray(np.clip(table, 0, 255), dtype=np.uint8)
    try:  # matplotlib is optional here and slow to import: only for a name or colormap
        from matplotlib import colormaps
    except ImportError:  # pragma: no cover - matplotlib comes with pyvista
        raise ValueError("colour-map names need matplotlib; pass a (K, 3) table of colours "
                         "instead") from None
    try:
        colormap = cmap if callable(cmap) else colormaps[cmap]
    except KeyError:
        raise ValueError(f"unknown colour map {cmap!r}; use a matplotlib name such as "
                         "'viridis'") from None
    return np.rint(np.asarray(colormap(np.linspace(0.0, 1.0, 256)))[:, :3] * 255).astype(np.uint8)


def read_texture_1d(texture, *, name="texture"):
    """A 1-D texture (a colour map, a lookup table, a row of texels) as an array.

    Parameters
    ----------
    texture : array, str, os.PathLike, matplotlib colormap, vtkLookupTable or vtkTexture
        An ``(N,)``, ``(N, C)`` or ``(1, N, C)`` array (returned as it is), an image
        file, ``pyvista.Texture`` or ``vtkImageData`` of height 1, a matplotlib
        colour-map name or colormap (256 colours), or a ``vtkLookupTable`` (a
        ``pyvista.LookupTable`` is one: its table of colours).
    name : str, optional
        What to call the texture in error messages.

    Returns
    -------
    numpy.ndarray
        The texels, for :func:`pvtexmap.sampling.as_texture` with 1-component
        coordinates to check: a colour map or table as (K, 3) or (K, 4) uint8, a file as
        :func:`read_image` reads it.

    Examples
    --------
    >>> from pvtexmap.imagedata import read_texture_1d
    >>> read_texture_1d("viridis").shape
    (256, 3)
    >>> read_texture_1d([0.0, 0.5, 1.0])
    [0.0, 0.5, 1.0]
    """
    if isinstance(texture, (np.ndarray, list, tuple)):
        return texture
    if isinstance(texture, os.PathLike) or (isinstance(texture, str) and (
            Path(texture).suffix or os.sep in texture)) or (
            isinstance(texture, vtkObjectBase) and not texture.IsA("vtkLookupTable")):
        return read_image(texture, name=name)  # a file, a pyvista.Texture, a vtkImageData
    return color_table(texture)


def read_series(frames, times=None, *, method="linear", max_pixels=MAX_PIXELS):
    """An animated texture from image files: a :class:`pvtexmap.textures.TextureSeries`.

    Parameters
    ----------
    frames : str, os.PathLike or sequence
        A file pattern (``"frames/wave_*.png"``, as :mod:`glob` matches it),
        whose files are taken in the order of their names with numbers
        compared as numbers (``frame_2`` before ``frame_10``); or a sequence of
        what :func:`read_image` reads (files, arrays, ``pyvista.Texture``,
        2-D ``vtkImageData``), one per frame.
    times : (T,) array_like of float, optional
        The time of each frame, strictly increasing; ``0, 1, ...`` by default.
    method : {"linear", "nearest"}, default: "linear"
        How the series is read between two frames.
    max_pixels : int, optional
        Refuse a file whose header declares more pixels (see :func:`read_image`).

    Returns
    -------
    pvtexmap.textures.TextureSeries

    Raises
    ------
    ValueError
        A pattern no file matches, or frames of different sizes.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from pvtexmap.imagedata import read_series, write_image
    >>> folder = tempfile.mkdtemp()
    >>> for i in (1, 2, 10):
    ...     write_image(np.full((2, 3), 20 * i, np.uint8), os.path.join(folder, f"f_{i}.png"))
    >>> series = read_series(os.path.join(folder, "f_*.png"), times=[0.0, 1.0, 3.0])
    >>> len(series), series.at(2.0)[0, 0].tolist()
    (3, [120])
    """
    if isinstance(frames, (str, os.PathLike)):
        frames = frame_files(frames)
    pixels = [read_image(frame, name=f"frame {index}", max_pixels=max_pixels)
              for index, frame in enumerate(frames)]
    return TextureSeries(pixels, times, method=method)


def frame_files(pattern, example="frames/frame_*.png"):
    """The files that match ``pattern`` (as :mod:`glob` matches it) in the order of their
    names, numbers compared as numbers (``frame_2`` before ``frame_10``): the frames of an
    animated texture. ``example``: a pattern to suggest when none matches."""
    pattern = os.fspath(pattern)
    paths = sorted(glob.glob(pattern), key=lambda path: [
        int(part) if part.isdigit() else part for part in re.split(r"(\d+)", path)])
    if not paths:
        raise OptionError(f"no file matches the frames' pattern {pattern!r}; give a pattern "
                          f"such as {example!r}, or a list of the frames", "frames")
    return paths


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


def image_data(pixels, *, name="Image", arrays=(), field_arrays=()):
    """A 2-D ``vtkImageData`` holding an image, its texels placed in texture space.

    Parameters
    ----------
    pixels : (H, W) or (H, W, C) array
        The image, row 0 at the top (v = 1): the active point scalars.
    name : str, default: "Image"
        Their name.
    arrays : iterable of (str, (H, W) or (H, W, C) array), optional
        More point arrays of the same size (a bake's mask, other baked arrays).
    field_arrays : iterable of (str, (K,) array), optional
        Field-data arrays (the values a bake's pixels span).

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
    for array_name, values in field_arrays:
        vtk_array = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
        vtk_array.SetName(array_name)
        data.GetFieldData().AddArray(vtk_array)
    return data

