"""Run by ParaView's pvbatch (tests/test_paraview.py): the plugin's textured-mesh reader.

``pvbatch paraview_reader.py FILE`` (or ``mpiexec -n N pvbatch --symmetric``) loads
pvtexmap's ParaView plugin, reads FILE with its reader (File > Open in the GUI)
and prints, as the last line, the piece of each rank as JSON: its points,
cells, point arrays, "Material Ids" and field data.
"""

import json
import sys

import numpy as np
from paraview.simple import LoadPlugin
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkParallelCore import vtkMultiProcessController

import pvtexmap.paraview_plugin as plugin

LoadPlugin(plugin.__file__, remote=False, ns=globals())


def main(path):
    reader = globals()["pvtexmapTexturedMeshReader"](FileName=path)
    reader.UpdatePipeline()
    piece = reader.GetClientSideObject().GetOutputDataObject(0)
    ids = piece.GetCellData().GetArray("Material Ids")
    fields = piece.GetFieldData()
    strings = {fields.GetAbstractArray(i).GetName(): [
        fields.GetAbstractArray(i).GetValue(k)
        for k in range(fields.GetAbstractArray(i).GetNumberOfValues())]
        for i in range(fields.GetNumberOfArrays())}
    point_arrays = sorted(piece.GetPointData().GetArrayName(i)
                          for i in range(piece.GetPointData().GetNumberOfArrays()))
    got = {"rank": vtkMultiProcessController.GetGlobalController().GetLocalProcessId(),
           "points": piece.GetNumberOfPoints(), "cells": piece.GetNumberOfCells(),
           "point_arrays": point_arrays,
           "ids": [] if ids is None else np.bincount(vtk_to_numpy(ids)).tolist(),
           "fields": strings}
    print(json.dumps(got))


if __name__ == "__main__":
    main(sys.argv[1])
