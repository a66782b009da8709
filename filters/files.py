"""The writer: the mesh with its textures as glTF/GLB or OBJ + MTL."""

from __future__ import annotations

from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as _Pipeline

from ..parallel import Ranks
from ._base import Algorithm, made


class TexturedMeshWriter(Algorithm, entry="save"):
    """A VTK-style writer: ``SetFileName``, then ``Write()`` (or ``Update()``); it has no
    output.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.filters import TexturedMeshWriter
    >>> from pvtexmap.textures import checker
    >>> writer = TexturedMeshWriter()
    >>> writer.SetInputData(pv.Sphere().texmap.spherical(up="z"))
    >>> writer.SetFileName("globe.glb")
    >>> writer.SetTexture(checker(64, 32))
    >>> writer.Write()  # doctest: +SKIP
    1
    """

    def RequestUpdateExtent(self, request, inInfo, outInfo):
        # a sink: under MPI each process asks for its own piece (a reader that gives the
        # whole mesh to one of them makes it writable); in one process, the whole mesh
        ranks = Ranks(self._controller)
        if ranks.parallel:
            asked = inInfo[0].GetInformationObject(0)
            asked.Set(_Pipeline.UPDATE_PIECE_NUMBER(), self._controller.GetLocalProcessId())
            asked.Set(_Pipeline.UPDATE_NUMBER_OF_PIECES(), ranks.size)
            asked.Set(_Pipeline.UPDATE_NUMBER_OF_GHOST_LEVELS(), 0)
        return 1

    def Write(self):
        """Write the file (the input's pipeline is updated first); 1 on success."""
        self.Modified()
        return int(bool(self.Update()))


__all__ = made(globals())
