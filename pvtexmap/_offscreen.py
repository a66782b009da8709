"""Offscreen rendering without VTK's "bad X server connection" warning.

With no display, VTK first tries an X window, prints that warning, then falls
back to its EGL window by itself; a new user reads the warning as a failure.
Asking for the EGL window directly, before the first render window exists,
gives the same picture and prints nothing.
"""

from __future__ import annotations

import os
import sys


def prefer_egl_without_display():
    """Make VTK open its EGL render window when there is no display to open one on.

    Does nothing where there is a display, where ``VTK_DEFAULT_OPENGL_WINDOW``
    is set already, or where VTK was built without EGL.
    """
    if (not sys.platform.startswith("linux") or os.environ.get("DISPLAY")
            or os.environ.get("WAYLAND_DISPLAY") or "VTK_DEFAULT_OPENGL_WINDOW" in os.environ):
        return
    from vtkmodules import vtkRenderingOpenGL2

    if hasattr(vtkRenderingOpenGL2, "vtkEGLRenderWindow"):
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
