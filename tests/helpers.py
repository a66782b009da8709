"""Plain helper functions the test files share (the fixtures are in conftest.py).

Imports only numpy, vtkmodules and the standard library, so the scripts ParaView's
``pvbatch`` runs (through tests/pieces.py) can use it too, with ParaView 5.11's
numpy 1.24 and VTK 9.2 and no PyVista; the meshes the tests share are conftest's
fixtures.
"""

from __future__ import annotations

import io
import struct
import threading
import zlib
from contextlib import contextmanager

import numpy as np
from vtkmodules.util.misc import calldata_type
from vtkmodules.vtkCommonCore import VTK_STRING, vtkObject


def angle_deg(a, b):
    """Angles between vectors (the last axis), in degrees, in float64.

    By arctan2 of the cross and dot products, so vectors need not be unit and an
    angle near 0 keeps its digits (arccos of a float32 dot is 0.02 deg off at 0).
    """
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), (a * b).sum(axis=-1)))


def spherical_formula(directions):
    """The spherical mapping written out literally, for directions (N, 3) from the centre,
    y up.

    u = 1 - phi / 2 pi with phi = atan2(z, x) in [0, 2 pi), v = 1 - theta / pi with
    theta = arccos(y) of the unit direction: the oracle the mapping tests hold the core
    and the front ends to.
    """
    d = np.asarray(directions, np.float64)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    phi = np.arctan2(d[:, 2], d[:, 0])
    phi = np.where(phi < 0, phi + 2 * np.pi, phi)
    theta = np.arccos(np.clip(d[:, 1], -1, 1))
    return np.column_stack([1 - phi / (2 * np.pi), 1 - theta / np.pi])


PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_chunk(kind, data):
    """One PNG chunk, written by hand: length, ``kind`` (4 bytes), ``data``, CRC."""
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_ihdr(width, height, depth=8, color_type=2, interlace=0):
    """The IHDR chunk of a PNG of ``width`` x ``height`` pixels."""
    return png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, depth, color_type, 0, 0,
                                          interlace))


def png(*chunks):
    """A PNG file's bytes: the signature and ``chunks`` (any, in any order: tests forge them)."""
    return PNG_SIGNATURE + b"".join(chunks)


def pillow_bytes(image, fmt="PNG", **options):
    """The bytes Pillow writes of the PIL ``image`` as ``fmt``, with its save ``options``."""
    buffer = io.BytesIO()
    image.save(buffer, fmt, **options)
    return buffer.getvalue()


def vtk_messages(alg, event="ErrorEvent"):
    """The messages ``alg`` reports as ``event`` ("ErrorEvent" or "WarningEvent").

    Returns a list that fills as ``alg`` runs; wrap the run in :func:`vtk_quiet` to
    keep VTK from also printing them.
    """
    messages = []

    @calldata_type(VTK_STRING)
    def on_event(obj, name, message):
        messages.append(message)

    alg.AddObserver(event, on_event)
    return messages


# VTK's warning display is one switch for the process: threads standing in for ranks
# (tests/test_parallel.py) are quiet together, and the first one in saves the setting
# the last one out restores
_QUIET_LOCK = threading.Lock()
_QUIET = {"inside": 0, "before": None}


@contextmanager
def vtk_quiet():
    """VTK's errors and warnings not printed inside the block (tests read them through
    :func:`vtk_messages`); the setting before it comes back after."""
    with _QUIET_LOCK:
        if not _QUIET["inside"]:
            _QUIET["before"] = vtkObject.GetGlobalWarningDisplay()
            vtkObject.GlobalWarningDisplayOff()
        _QUIET["inside"] += 1
    try:
        yield
    finally:
        with _QUIET_LOCK:
            _QUIET["inside"] -= 1
            if not _QUIET["inside"]:
                vtkObject.SetGlobalWarningDisplay(_QUIET["before"])
