"""Image files from anyone (pvtexmap.imagedata) and writes that leave no half file.

Exact tiny cases: 16-bit PNGs with every row filter (against a reference
filter written here and against libpng through OpenCV), palette, 1-bit, grey
and CMYK conversions, every kind of corrupt PNG, forged headers that declare
more pixels than ``max_pixels`` (refused before anything is allocated), files
that are not textures (decided by content), and the checks a textured write
makes before it creates any file.
"""

from __future__ import annotations

import struct
import time
import tracemalloc
import zlib

import numpy as np
import pytest
from helpers import PNG_SIGNATURE, pillow_bytes, png, png_chunk, png_ihdr
from PIL import Image

import pvtexmap
from pvtexmap import FileFormatError
from pvtexmap.imagedata import MAX_PIXELS, decode_image, encode_png, read_image, write_image
from pvtexmap.textured import Geometry, Material, write

def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def filtered_rows(pixels, filters):
    """A reference PNG filter (PNG specification, section 9), one byte at a time: the
    big-endian rows of a 16-bit image, row r filtered with ``filters[r % len]``."""
    height, width, channels = pixels.shape
    rows = pixels.astype(">u2").view(np.uint8).reshape(height, -1).astype(int).tolist()
    bpp = 2 * channels
    out = bytearray()
    for r, row in enumerate(rows):
        kind = filters[r % len(filters)]
        above = rows[r - 1] if r else [0] * len(row)
        out.append(kind)
        for i, x in enumerate(row):
            a = row[i - bpp] if i >= bpp else 0
            b, c = above[i], (above[i - bpp] if i >= bpp else 0)
            predictor = [0, a, b, (a + b) // 2, paeth(a, b, c)][kind]
            out.append((x - predictor) % 256)
    return bytes(out)


COLOR_TYPES = {1: 0, 2: 4, 3: 2, 4: 6}


def png16(pixels, filters=(0, 1, 2, 3, 4), *, split=1):
    """A 16-bit PNG of ``pixels`` with the given row filters, its IDAT in ``split`` chunks."""
    height, width, channels = pixels.shape
    data = zlib.compress(filtered_rows(pixels, filters))
    step = -(-len(data) // split)
    return png(png_ihdr(width, height, 16, COLOR_TYPES[channels]),
               *[png_chunk(b"IDAT", data[i:i + step]) for i in range(0, len(data), step)],
               png_chunk(b"IEND", b""))


def random16(shape, seed=0):
    return np.random.default_rng(seed).integers(0, 65536, shape, dtype=np.uint16)


# ---------------------------------------------------------------------------
# 16-bit PNG: pvtexmap's own path
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("channels", [1, 2, 3, 4])
def test_16bit_round_trip_through_encode_png(channels):
    pixels = random16((5, 7, channels), seed=channels)
    got = decode_image(encode_png(pixels))
    assert got.dtype == np.uint16 and got.shape == (5, 7, channels)
    np.testing.assert_array_equal(got, pixels)


@pytest.mark.parametrize("filters", [(0,), (1,), (2,), (3,), (4,), (4, 3, 2, 1, 0)])
@pytest.mark.parametrize("channels", [1, 2, 3, 4])
def test_16bit_every_row_filter(channels, filters):
    # a smooth ramp plus noise, so that every predictor matters (and wraps modulo 256)
    ramp = np.add.outer(np.arange(6) * 9000, np.arange(9) * 7000)[:, :, None] % 65536
    pixels = (ramp + random16((6, 9, channels), seed=7) // 16).astype(np.uint16)
    np.testing.assert_array_equal(decode_image(png16(pixels, filters)), pixels)


def test_16bit_idat_split_in_many_chunks():
    pixels = random16((8, 5, 3), seed=2)
    np.testing.assert_array_equal(decode_image(png16(pixels, split=9)), pixels)


@pytest.mark.parametrize("name", ["NONE", "SUB", "UP", "AVG", "PAETH"])
def test_16bit_as_libpng_writes_it(name):
    cv2 = pytest.importorskip("cv2")
    pixels = random16((33, 17, 3), seed=5) // 64 + np.arange(17, dtype=np.uint16)[:, None] * 900
    flag = getattr(cv2, f"IMWRITE_PNG_FILTER_{name}")
    ok, data = cv2.imencode(".png", pixels[..., ::-1], [cv2.IMWRITE_PNG_FILTER, flag])
    assert ok
    np.testing.assert_array_equal(decode_image(data.tobytes()), pixels)


def test_16bit_grey_kept_uint16(tmp_path):
    pixels = random16((4, 3, 1), seed=1)
    (tmp_path / "g.png").write_bytes(png16(pixels))
    got = read_image(tmp_path / "g.png")
    assert got.dtype == np.uint16 and got.shape == (4, 3, 1)
    np.testing.assert_array_equal(got, pixels)


def test_16bit_interlaced_is_refused():
    data = png(png_ihdr(2, 2, 16, 2, interlace=1), png_chunk(b"IDAT", zlib.compress(bytes(60))),
               png_chunk(b"IEND", b""))
    with pytest.raises(ValueError, match="Adam7-interlaced 16-bit"):
        decode_image(data)


# ---------------------------------------------------------------------------
# Pillow's conversions
# ---------------------------------------------------------------------------


def test_palette_with_transparency_is_rgba():
    image = Image.new("P", (3, 1))
    image.putpalette([255, 0, 0, 0, 255, 0, 0, 0, 255])
    image.putdata([0, 1, 2])
    got = decode_image(pillow_bytes(image, transparency=bytes([0, 128, 255])))
    assert got.dtype == np.uint8
    assert got.tolist() == [[[255, 0, 0, 0], [0, 255, 0, 128], [0, 0, 255, 255]]]


def test_palette_without_transparency_is_rgb():
    image = Image.new("P", (2, 1))
    image.putpalette([10, 20, 30, 40, 50, 60])
    image.putdata([1, 0])
    assert decode_image(pillow_bytes(image)).tolist() == [[[40, 50, 60], [10, 20, 30]]]


def test_one_bit_is_uint8():
    image = Image.new("1", (3, 2))
    image.putdata([1, 0, 1, 0, 0, 1])
    got = decode_image(pillow_bytes(image))
    assert got.dtype == np.uint8
    assert got[..., 0].tolist() == [[255, 0, 255], [0, 0, 255]]


@pytest.mark.parametrize("mode, channels", [("L", 1), ("LA", 2)])
def test_grey_and_grey_alpha_keep_their_channels(mode, channels):
    pixels = np.random.default_rng(4).integers(0, 256, (3, 4, channels), dtype=np.uint8)
    got = decode_image(pillow_bytes(Image.fromarray(pixels.squeeze(2) if channels == 1 else pixels,
                                             mode)))
    np.testing.assert_array_equal(got, pixels)


def test_cmyk_jpeg_is_rgb():
    # pure cyan, magenta, yellow and key, in four 8x8 blocks (JPEG is exact enough there)
    image = Image.new("CMYK", (32, 8))
    for block, ink in enumerate([(255, 0, 0, 0), (0, 255, 0, 0), (0, 0, 255, 0), (0, 0, 0, 255)]):
        image.paste(ink, (block * 8, 0, block * 8 + 8, 8))
    got = decode_image(pillow_bytes(image, "JPEG", quality=100))
    assert got.shape == (8, 32, 3) and got.dtype == np.uint8
    centres = got[4, 4::8].astype(int)
    np.testing.assert_allclose(centres, [[0, 255, 255], [255, 0, 255], [255, 255, 0], [0, 0, 0]],
                               atol=3)


@pytest.mark.parametrize("fmt", ["BMP", "TIFF", "PPM"])
def test_other_texture_formats(fmt):
    pixels = np.random.default_rng(8).integers(0, 256, (5, 6, 3), dtype=np.uint8)
    np.testing.assert_array_equal(decode_image(pillow_bytes(Image.fromarray(pixels), fmt)), pixels)


def test_format_by_content_not_name(tmp_path):
    pixels = np.random.default_rng(9).integers(0, 256, (2, 3, 3), dtype=np.uint8)
    (tmp_path / "really a png.jpg").write_bytes(encode_png(pixels))
    np.testing.assert_array_equal(read_image(tmp_path / "really a png.jpg"), pixels)


@pytest.mark.parametrize("content", [
    b"ObjectType = Image\nNDims = 2\nDimSize = 4 4\nElementType = MET_UCHAR\n"
    b"ElementDataFile = ../secret.raw\n",
    b"GIF89a\x01\x00\x01\x00\x00\x00\x00;",
    b"%!PS-Adobe-3.0 EPSF-3.0\n",
    b"",
])
def test_not_a_texture_is_refused(tmp_path, content):
    path = tmp_path / "texture.png"
    path.write_bytes(content)
    with pytest.raises(FileFormatError, match="not an image format pvtexmap reads") as info:
        read_image(path, name="texture")
    assert str(path) in str(info.value) and "texture" in str(info.value)


# ---------------------------------------------------------------------------
# Corrupt and truncated files: an error, never a crash
# ---------------------------------------------------------------------------

GOOD_IDAT = png_chunk(b"IDAT", zlib.compress(b"\x00" + bytes(6)))  # one row of 2 RGB pixels
IEND = png_chunk(b"IEND", b"")


def bad_crc(data):
    return data[:-1] + bytes([data[-1] ^ 1])


@pytest.mark.parametrize("depth", [8, 16])
@pytest.mark.parametrize("data, message", [
    (PNG_SIGNATURE, "truncated"),
    (png(png_ihdr(2, 1))[:-3], "truncated"),
    (png(bad_crc(png_ihdr(2, 1)), GOOD_IDAT, IEND), "IHDR chunk is corrupt"),
    (png(GOOD_IDAT, IEND), "no PNG header"),
    (png(png_ihdr(2, 1), png_ihdr(2, 1), GOOD_IDAT, IEND), "second IHDR"),
    (png(png_chunk(b"IHDR", bytes(12)), GOOD_IDAT, IEND), "holds 12 bytes"),
    (png(png_ihdr(0, 1), GOOD_IDAT, IEND), "0 x 1 pixels"),
    (png(png_ihdr(2**31, 1), GOOD_IDAT, IEND), "2\\*\\*31 - 1"),
    (png(png_ihdr(2, 1, 16, 5), GOOD_IDAT, IEND), "colour type 5"),
    (png(png_ihdr(2, 1, 7, 2), GOOD_IDAT, IEND), "bit depth 7"),
    (png(png_ihdr(2, 1), IEND), "no IDAT"),
    (png(png_ihdr(2, 1), GOOD_IDAT, png_chunk(b"tEXt", b"a\0b"), GOOD_IDAT, IEND),
     "not consecutive"),
    (png(png_ihdr(2, 1), png_chunk(b"ABCD", b""), GOOD_IDAT, IEND), "critical chunk ABCD"),
    (png(png_ihdr(2, 1), png_chunk(b"ID\0T", b""), GOOD_IDAT, IEND), "four letters"),
    (png(png_ihdr(2, 1), GOOD_IDAT), "truncated"),
    (png(png_ihdr(4000, 4000), GOOD_IDAT, IEND), "too short for 4000 x 4000"),
    (PNG_SIGNATURE + struct.pack(">I", 2**31) + b"IHDR" + bytes(20), "more than PNG's"),
])
def test_corrupt_png_structure(tmp_path, data, message, depth):
    if depth == 16:  # the same file declaring 16 bits takes the other decoder
        data = data.replace(png_ihdr(2, 1), png_ihdr(2, 1, 16))
    path = tmp_path / "bad.png"
    path.write_bytes(data)
    with pytest.raises(FileFormatError, match=message) as info:
        read_image(path)
    assert str(path) in str(info.value)


PALETTE_IDAT = png_chunk(b"IDAT", zlib.compress(b"\x00\x00\x01"))  # one row: entries 0 and 1


@pytest.mark.parametrize("palette", [None, b"\xff\x00\x00\x00", bytes(771)])
def test_a_palette_image_needs_its_palette(tmp_path, palette):
    chunks = [png_ihdr(2, 1, 8, 3)] + ([] if palette is None else [png_chunk(b"PLTE", palette)])
    path = tmp_path / "palette.png"
    path.write_bytes(png(*chunks, PALETTE_IDAT, IEND))
    with pytest.raises(FileFormatError, match="needs one PLTE chunk of 1 to 256 RGB entries"):
        read_image(path)
    path.write_bytes(png(png_ihdr(2, 1, 8, 3), png_chunk(b"PLTE", b"\xff\x00\x00\x00\xff\x00"),
                         PALETTE_IDAT, IEND))
    assert read_image(path).tolist() == [[[255, 0, 0], [0, 255, 0]]]


@pytest.mark.parametrize("depth, row", [(8, 7), (16, 13)])
def test_corrupt_png_data(depth, row):
    header = png_ihdr(2, 1, depth)
    pixel_row = b"\x00" + bytes(row - 1)
    cases = {
        "corrupt zlib": png(header, png_chunk(b"IDAT", b"\x78\x9c\xff\xff\xff\xff"), IEND),
        "short": png(header, png_chunk(b"IDAT", zlib.compress(pixel_row[:3])), IEND),
        "bad filter": png(header, png_chunk(b"IDAT", zlib.compress(b"\x09" + pixel_row[1:])),
                          IEND),
    }
    for name, data in cases.items():
        with pytest.raises(ValueError, match="cannot read the texture: ") as info:
            decode_image(data, name="the texture")
        if depth == 16:  # pvtexmap's own messages
            assert {"corrupt zlib": "corrupt \\(zlib", "short": "holds 0 of the 1 rows",
                    "bad filter": "filter type 9"}[name] in str(info.value).replace("(", "\\(")


def test_truncated_files_of_every_format():
    pixels = np.random.default_rng(1).integers(0, 256, (16, 16, 3), dtype=np.uint8)
    for fmt in ["PNG", "JPEG", "BMP", "TIFF", "PPM"]:
        data = pillow_bytes(Image.fromarray(pixels), fmt)
        for cut in (len(data) // 2, len(data) - 5, 20):
            with pytest.raises(ValueError, match="cannot read image"):
                decode_image(data[:cut])


# ---------------------------------------------------------------------------
# The pixel limit, from the header, before anything is allocated
# ---------------------------------------------------------------------------


def forged_headers(width, height):
    """Headers of each format that declare ``width`` x ``height`` (at most 65535 for JPEG)
    followed by a few bytes of data."""
    jpeg = (b"\xff\xd8\xff\xe0" + struct.pack(">H", 16) + b"JFIF\0\x01\x01\0\0\x01\0\x01\0\0"
            + b"\xff\xc0" + struct.pack(">HBHHB", 17, 8, min(height, 65535), min(width, 65535),
                                         3)
            + b"\x01\x22\x00\x02\x11\x01\x03\x11\x01" + b"\xff\xd9")
    bmp = (b"BM" + struct.pack("<IHHI", 54, 0, 0, 54)
           + struct.pack("<IiiHHIIiiII", 40, width, height, 1, 24, 0, 0, 2835, 2835, 0, 0))
    return {
        "PNG": png(png_ihdr(width, height), png_chunk(b"IDAT", zlib.compress(bytes(100))), IEND),
        "PNG 16-bit": png(png_ihdr(width, height, 16, 6), png_chunk(b"IDAT", b"x"), IEND),
        "JPEG": jpeg,
        "BMP": bmp,
        "PGM": f"P5 {width} {height} 255\n".encode() + bytes(16),
        "TIFF": pillow_bytes(Image.new("L", (1, 1)), "TIFF").replace(  # ImageWidth, ImageLength
            struct.pack("<HHII", 256, 4, 1, 1), struct.pack("<HHII", 256, 4, 1, width)).replace(
            struct.pack("<HHII", 257, 4, 1, 1), struct.pack("<HHII", 257, 4, 1, height)),
    }


@pytest.mark.parametrize("kind", ["PNG", "PNG 16-bit", "JPEG", "BMP", "PGM", "TIFF"])
def test_huge_header_refused_before_allocating(kind, monkeypatch):
    from PIL import ImageFile

    def no_decoding(self):
        raise AssertionError("the pixels were decoded")

    monkeypatch.setattr(ImageFile.ImageFile, "load", no_decoding)  # Pillow allocates there
    monkeypatch.setattr(zlib, "decompressobj", no_decoding)  # the 16-bit path inflates here
    width, height = (60000, 60000) if kind == "JPEG" else (100000, 100000)
    data = forged_headers(width, height)[kind]
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with pytest.raises(ValueError, match=f"{width} x {height} = .* pixels, more than the "
                                             f"limit of {MAX_PIXELS:,}; pass a larger max_pixels="):
            decode_image(data)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert time.perf_counter() - start < 1.0  # a header's parse: microseconds, not a decode
    assert peak < 4 << 20  # a few MB of Python at most, never the image's gigabytes


def test_max_pixels_is_exact():
    pixels = np.zeros((3, 4, 3), np.uint8)
    for data in (encode_png(pixels), encode_png(pixels.astype(np.uint16)),
                 pillow_bytes(Image.fromarray(pixels), "BMP")):
        assert decode_image(data, max_pixels=12).shape == (3, 4, 3)
        with pytest.raises(ValueError, match="4 x 3 = 12 pixels, more than the limit of 11"):
            decode_image(data, max_pixels=11)


@pytest.mark.parametrize("value, error", [(0, ValueError), (-5, ValueError), (1.5, TypeError),
                                          (True, TypeError), ("big", TypeError)])
def test_bad_max_pixels(tmp_path, value, error):
    (tmp_path / "a.png").write_bytes(encode_png(np.zeros((1, 1), np.uint8)))
    with pytest.raises(error, match="max_pixels"):
        read_image(tmp_path / "a.png", max_pixels=value)
    with pytest.raises(error, match="max_pixels"):
        decode_image(b"", max_pixels=value)


# ---------------------------------------------------------------------------
# Writes: checked first, then whole or not at all
# ---------------------------------------------------------------------------


def test_write_image_failure_leaves_the_old_file(tmp_path):
    path = tmp_path / "keep.png"
    write_image(np.full((2, 2, 3), 7, np.uint8), path)
    before = path.read_bytes()
    with pytest.raises(ValueError, match="1 to 4 channels"):
        write_image(np.zeros((2, 2, 5), np.uint8), path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.png"]


def triangle(points=None, triangles=((0, 1, 2),), **arrays):
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float) if points is None else points
    return Geometry(points, np.array(triangles), **arrays)


@pytest.mark.parametrize("suffix", [".obj", ".glb", ".gltf"])
@pytest.mark.parametrize("geometry, message", [
    (triangle(np.array([[0, 0, 0], [np.nan, 0, 0], [0, np.inf, 0]])),
     "2 of the 3 points rows hold NaN or inf"),
    (triangle(normals=np.array([[0, 0, 1], [0, 0, 1], [0, 0, np.nan]])),
     "1 of the 3 normals rows hold NaN"),
    (triangle(uv=np.array([[0, 0], [-np.inf, 0], [0, 1]])), "1 of the 3 uv rows"),
    (triangle(tangents=np.array([[1, 0, 0, 1], [1, 0, 0, np.nan], [1, 0, 0, 1]], np.float32)),
     "1 of the 3 tangents rows"),
    (triangle(uv=np.zeros((2, 2))), "uv has shape \\(2, 2\\); it needs one row per point \\(3\\)"),
    (triangle(triangles=[(0, 1, 2), (0, 1, 3), (-1, 0, 1)]),
     "2 of the 3 triangles refer to point ids outside 0..2"),
    (triangle(triangles=[(0.0, 1.0, 2.0)]), "integer"),
])
def test_write_refuses_before_any_file(tmp_path, suffix, geometry, message):
    old = tmp_path / f"model{suffix}"
    old.write_bytes(b"the old file")
    with pytest.raises(ValueError, match=message) as info:
        write(old, geometry, [Material()])
    assert str(old) in str(info.value)
    assert old.read_bytes() == b"the old file"
    assert [p.name for p in tmp_path.iterdir()] == [old.name]  # no MTL, .bin, PNG or half file


@pytest.mark.parametrize("suffix", [".obj", ".glb", ".gltf"])
def test_save_over_its_own_input(tmp_path, suffix):
    texture = np.random.default_rng(3).integers(0, 256, (4, 4, 3), dtype=np.uint8)
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    uv = points[:, :2].copy()
    path = tmp_path / f"model{suffix}"
    write(path, Geometry(points, np.array([[0, 1, 2], [1, 3, 2]]), uv=uv),
          [Material("m", texture=texture)])
    first = pvtexmap.read(path)
    pvtexmap.save(first, path)
    again = pvtexmap.read(path)
    np.testing.assert_array_equal(again.mesh.points, first.mesh.points)
    np.testing.assert_array_equal(again.materials[0].texture, texture)
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]


def test_failed_save_keeps_the_existing_file(tmp_path, monkeypatch):
    from pvtexmap import gltffile

    path = tmp_path / "model.glb"
    write(path, triangle(), [Material()])
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(gltffile, "encode_png", broken)
    with pytest.raises(OSError, match="disk full"):
        write(path, triangle(uv=np.zeros((3, 2))), [Material(texture=np.zeros((2, 2, 3),
                                                                                np.uint8))])
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.glb"]


# --- what a file stores: the dtype of an image, a colour map as a table of colours ----------


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_stored_image_keeps_integer_images(dtype):
    from pvtexmap.imagedata import stored_image

    pixels = np.arange(12, dtype=dtype).reshape(2, 2, 3) * 7
    got = stored_image(pixels)
    assert got.dtype == dtype
    np.testing.assert_array_equal(got, pixels)


def test_stored_image_makes_floats_16_bit():
    from pvtexmap.imagedata import stored_image

    pixels = np.array([[[0.0, 0.25, 0.5, 1.0]], [[-0.5, 2.0, 1 / 65535, 0.75]]], np.float32)
    got = stored_image(pixels)
    assert got.dtype == np.uint16
    # x * 65535 rounded (32767.5 to the even 32768), outside [0, 1] clipped
    assert got.tolist() == [[[0, 16384, 32768, 65535]], [[0, 65535, 1, 49151]]]
    assert stored_image(np.full((2, 3), 1.0)).shape == (2, 3, 1)  # grey gets its channel


def test_stored_image_reads_files_and_refuses_what_is_no_image(tmp_path):
    from pvtexmap.imagedata import stored_image

    pixels = np.random.default_rng(4).integers(0, 65536, (3, 5, 3)).astype(np.uint16)
    write_image(pixels, tmp_path / "deep.png")
    np.testing.assert_array_equal(stored_image(tmp_path / "deep.png"), pixels)
    with pytest.raises(ValueError, match="normal map"):
        stored_image(np.full((2, 2, 3), np.nan, np.float32), name="normal map")
    with pytest.raises(TypeError, match="texture"):
        stored_image(np.zeros((2, 2, 3), np.int64), name="texture")


def test_color_table_of_tables():
    from pvtexmap.imagedata import color_table

    floats = color_table(np.array([[0.0, 0.5, 1.0], [-1.0, 2.0, 0.2]]))
    assert floats.dtype == np.uint8
    assert floats.tolist() == [[0, 128, 255], [0, 255, 51]]  # clipped to [0, 1], rounded
    assert color_table([[0, 300, -5, 17]]).tolist() == [[0, 255, 0, 17]]  # alpha kept
    table = np.arange(30, dtype=np.uint8).reshape(10, 3)
    np.testing.assert_array_equal(color_table(table), table)
    assert color_table(table).flags.c_contiguous and color_table(table[:, ::-1]).flags.c_contiguous


def test_color_table_of_matplotlib_maps():
    from matplotlib import colormaps

    from pvtexmap.imagedata import color_table

    viridis = color_table("viridis")
    assert viridis.shape == (256, 3) and viridis.dtype == np.uint8
    # matplotlib's first and last viridis colours, 8-bit
    assert viridis[0].tolist() == [68, 1, 84] and viridis[-1].tolist() == [253, 231, 37]
    np.testing.assert_array_equal(color_table(colormaps["viridis"]), viridis)
    assert color_table("gray")[[0, 128, 255]].tolist() == [[0, 0, 0], [128, 128, 128],
                                                           [255, 255, 255]]


@pytest.mark.parametrize("cmap, error, match", [
    (np.zeros((4, 2)), ValueError, r"shape \(K, 3\) or \(K, 4\), got \(4, 2\)"),
    (np.zeros((0, 3)), ValueError, r"got \(0, 3\)"),
    (np.zeros(3), ValueError, r"got \(3,\)"),
    ([[0.0, np.nan, 1.0]], ValueError, "NaN or infinite"),
    (np.array([["a", "b", "c"]]), TypeError, "must hold numbers"),
    ("no-such-map", ValueError, "unknown colour map 'no-such-map'"),
])
def test_color_table_refusals(cmap, error, match):
    from pvtexmap.imagedata import color_table

    with pytest.raises(error, match=match):
        color_table(cmap)
