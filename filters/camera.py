"""Calibrated cameras: texture coordinates from one, photos baked into a texture."""

from __future__ import annotations

import weakref

from vtkmodules.vtkCommonCore import vtkCommand, vtkObject

from ._base import Algorithm, made


class TextureMapToCamera(Algorithm, entry="project"):
    """The output also has the point array ``"Visible"``. The filter watches a
    ``vtkCamera`` it is given (a renderer's active camera, say): moving or zooming it
    makes the next ``Update()`` map again, as a VTK filter re-runs when an object it
    holds changes.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vtkmodules.vtkRenderingCore import vtkCamera
    >>> from pvtexmap.filters import TextureMapToCamera
    >>> camera = vtkCamera()
    >>> camera.SetPosition(0, 0, 4)
    >>> alg = TextureMapToCamera()
    >>> alg.SetInputData(pv.Sphere())
    >>> alg.SetCamera(camera)
    >>> alg.SetImageSize(640, 480)
    >>> alg.Update()
    True
    >>> out = pv.wrap(alg.GetOutput())
    >>> out.active_texture_coordinates.shape, out["Visible"].dtype
    ((842, 2), dtype('uint8'))
    """

    _watching = None  # (the vtkCamera watched, the finalizer that stops watching it)

    def _set(self, name, value):
        super()._set(name, value)
        camera = self._values["camera"]
        if name != "camera" or (self._watching is not None and self._watching[0] is camera):
            return
        if self._watching is not None:
            self._watching[1]()  # removes the observer from the camera it was added to
            self._watching = None
        if isinstance(camera, vtkObject):  # its ModifiedEvent marks the filter modified
            algorithm = weakref.ref(self)  # the camera does not keep the filter alive

            def moved(_camera, _event):
                if algorithm() is not None:
                    algorithm().Modified()

            tag = camera.AddObserver(vtkCommand.ModifiedEvent, moved)
            stop = weakref.finalize(self, camera.RemoveObserver, tag)  # also when the filter goes
            stop.atexit = False
            self._watching = (camera, stop)


__all__ = made(globals())  # and BakeViews
