"""Run by ParaView's pvbatch (tests/test_paraview.py): the plugin, loaded on every rank.

``pvbatch paraview_load_plugin.py OUT IMAGE`` or ``mpiexec -n N pvbatch
--symmetric paraview_load_plugin.py OUT IMAGE``: loads pvtexmap's ParaView
plugin the way the README says, runs each of its filters with its default
properties on ParaView's own sphere (with ParaView's ghost cells generator)
and writes OUT/plugin-<rank>.npz: what each filter gave on this rank, and the
spherical mapping's and tangents' corners and the area distortion keyed by
cell centre; runs the filters that need the whole mesh
and the bakes on the mapped sphere (the arrays' bake from a volume too); and
writes OUT/mapped.obj with the plugin's writer.
"""

import inspect
import json
import sys
from pathlib import Path

import numpy as np
from paraview import servermanager
from paraview.simple import GhostCellsGenerator, LoadPlugin, Sphere, Wavelet
from pieces import GHOST, triangles
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkParallelCore import vtkMultiProcessController

import pvtexmap.paraview_plugin as plugin
from pvtexmap.operations import OPERATIONS

LoadPlugin(plugin.__file__, remote=False, ns=globals())

MAPPINGS = ("TextureMapToPlane", "TextureMapToSphere", "TextureMapToCylinder",
            "TextureMapToCube", "TextureMapToAtlas", "TextureMapToBox")
ON_MAPPED = ("ComputeTangents", "SampleTexture", "ApplyNormalMap", "ComputeNormals",
             "WeldPoints")


def local(proxy):
    """This rank's piece of a proxy's output."""
    proxy.UpdatePipeline()
    return proxy.GetClientSideObject().GetOutputDataObject(0)


def ghost_cells(piece):
    ghosts = piece.GetCellData().GetArray(GHOST)
    return 0 if ghosts is None else int((vtk_to_numpy(ghosts) != 0).sum())


def what_the_filters_get(ghosts, mapped):
    """What properties set the filters' options to (as text): an Automatic box unticked and
    ticked again, a colour table's rows, an array's name emptied, the atlas's options (read
    when it runs: a bad one is the filter's error), every option, the properties and the
    label of a new proxy of every operation."""
    sphere = globals()["pvtexmapTextureMapToSphere"](Input=ghosts, AutomaticCenter=0,
                                                     Center=[1, 2, 3])
    got = {"center": repr(sphere.GetClientSideObject().GetCenter())}
    sphere.AutomaticCenter = 1
    got["center_ticked"] = repr(sphere.GetClientSideObject().GetCenter())
    bake = globals()["pvtexmapBakeArrays"](Input=mapped, Cmap=[0, 0, 0, 1, 0.5, 0])
    got["cmap"] = repr(bake.GetClientSideObject().GetCmap().tolist())
    bake.Cmap = []
    got["cmap_cleared"] = repr(bake.GetClientSideObject().GetCmap())
    tangents = globals()["pvtexmapComputeTangents"](Input=mapped, Tcoords="UV")
    tangents.Tcoords = ""
    got["tcoords_emptied"] = repr(tangents.GetClientSideObject().GetTcoords())
    for name, text in (("atlas", "padding=2 max_cost=4"), ("bad_atlas", "padding")):
        atlas = globals()["pvtexmapTextureMapToAtlas"](Input=mapped, Options=text)
        got[f"{name}_points"] = local(atlas).GetNumberOfPoints()
    got["atlas_options"] = repr(atlas.GetClientSideObject().GetOptions())
    occlusion = globals()["pvtexmapBakeAmbientOcclusion"](Input=mapped, Size=[16, 16],
                                                          Samples=4, Padding="fill")
    got["padding_fill"] = repr(occlusion.GetClientSideObject().GetPadding())
    if vtkMultiProcessController.GetGlobalController().GetNumberOfProcesses() == 1:
        baked = local(occlusion)  # (the occlusion bake needs the whole mesh in one process)
        texture = baked.GetPointData().GetArray("Ambient Occlusion")
        got["filled_texels"] = int((vtk_to_numpy(texture) > 0).sum())  # every texel: filled
        got["value_range"] = vtk_to_numpy(baked.GetFieldData().GetArray("Value Range"))
    occlusion.Padding = "2"
    got["padding_rings"] = repr(occlusion.GetClientSideObject().GetPadding())
    for entry in OPERATIONS:  # what a new proxy's properties set the options to
        group = servermanager.writers if entry.output == "file" else servermanager.filters
        proxy = getattr(group, f"pvtexmap{entry.vtk}")()
        got[f"{entry.vtk}_values"] = json.dumps(proxy.GetClientSideObject()._values)
        got[f"{entry.vtk}_properties"] = " ".join(sorted(proxy.ListProperties()))
        got[f"{entry.vtk}_label"] = proxy.SMProxy.GetXMLLabel()
    return got


def main(out, image):
    rank = vtkMultiProcessController.GetGlobalController().GetLocalProcessId()
    ghosts = GhostCellsGenerator(Input=Sphere(ThetaResolution=40, PhiResolution=24))
    result = {"getargspec_left": hasattr(inspect, "getargspec"),
              "ghost_cells_asked": ghost_cells(local(ghosts))}  # ParaView asks for one level
    mapped = None
    for name in MAPPINGS + ON_MAPPED:
        make = globals()[f"pvtexmap{name}"]
        proxy = make(Input=ghosts if name in MAPPINGS else mapped)
        if hasattr(proxy, "Texture"):
            proxy.Texture = image
        piece = local(proxy)
        result[f"{name}_points"] = piece.GetNumberOfPoints()
        result[f"{name}_ghost_cells"] = ghost_cells(piece)
        result[f"{name}_arrays"] = " ".join(
            piece.GetPointData().GetArrayName(i)
            for i in range(piece.GetPointData().GetNumberOfArrays()))
        if name == "TextureMapToSphere":
            mapped = proxy
        if name == "ComputeTangents":
            own = vtk_to_numpy(piece.GetCellData().GetArray(GHOST)) == 0
            tri = triangles(piece)[own]
            points = vtk_to_numpy(piece.GetPoints().GetData())
            result["centres"] = points[tri].mean(axis=1)
            result["tcoords"] = vtk_to_numpy(piece.GetPointData().GetTCoords())[tri]
            result["tangents"] = vtk_to_numpy(piece.GetPointData().GetTangents())[tri]
    # the UV distortion, the camera's projection (distributed), the filters that need the
    # whole mesh (they refuse a split one) and the bakes
    camera = Path(out) / "camera.json"  # for the 64 x 32 image, 4 in front of the sphere
    camera.write_text(json.dumps({"K": [[60, 0, 31.5], [0, 60, 15.5], [0, 0, 1]],
                                  "rvec": [0, 0, 0], "t": [0, 0, 4], "image_size": [64, 32]}))
    settings = {
        "UVDistortion": {}, "Flatten": {}, "DecimateTextured": {},
        "TextureMapToScalars": {"Scalars": "Normals", "Component": 2},
        "TextureMapToCamera": {"Camera": str(camera)},
        "BakeNormalMap": {"High": ghosts, "Size": [16, 16]},
        "BakeArrays": {"Arrays": ["Normals"], "Size": [16, 16]},
        "TransferTexture": {"Source": mapped, "Texture": image, "Size": [16, 16]},
        "BakeViews": {"Views": [image, str(camera)], "Size": [16, 16]},
        "LocatePoints": {"Points": ghosts}, "SurfacePointsFromUV": {"Queries": mapped},
    }
    for name, properties in settings.items():
        proxy = globals()[f"pvtexmap{name}"](Input=mapped, **properties)
        piece = local(proxy)
        result[f"{name}_points"] = piece.GetNumberOfPoints()
        result[f"{name}_arrays"] = " ".join(
            data.GetArrayName(i) for data in (piece.GetPointData(), piece.GetCellData())
            for i in range(data.GetNumberOfArrays()))
        if name == "TextureMapToCamera":  # each corner's flag and coordinates, by cell
            ghost = piece.GetCellData().GetArray(GHOST)
            tri = triangles(piece)
            tri = tri if ghost is None else tri[vtk_to_numpy(ghost) == 0]
            points = vtk_to_numpy(piece.GetPoints().GetData())
            result["camera_centres"] = points[tri].mean(axis=1)
            result["camera_visible"] = vtk_to_numpy(piece.GetPointData().GetArray("Visible"))[tri]
            result["camera_tcoords"] = vtk_to_numpy(piece.GetPointData().GetTCoords())[tri]
        if name == "UVDistortion":  # judged per piece against the whole mesh's UV scale
            own = vtk_to_numpy(piece.GetCellData().GetArray(GHOST)) == 0
            points = vtk_to_numpy(piece.GetPoints().GetData())
            result["quality_centres"] = points[triangles(piece)[own]].mean(axis=1)
            result["quality_area"] = vtk_to_numpy(
                piece.GetCellData().GetArray("UV Area Distortion"))[own]
    # a volume (ParaView's Wavelet, vtkImageData) on the bake's source port, which takes one;
    # the texture transfer's takes none
    volume = Wavelet(WholeExtent=[-2, 2, -2, 2, -2, 2])
    bake = globals()["pvtexmapBakeArrays"](Input=mapped, Source=volume, Size=[16, 16])
    transfer = globals()["pvtexmapTransferTexture"](Input=mapped, Texture=image)
    for name, proxy in (("volume_source", bake), ("volume_transfer_source", transfer)):
        domain = proxy.GetProperty("Source").SMProperty.GetDomain("input_type")
        result[f"{name}_accepted"] = bool(domain.IsInDomain(volume.SMProxy, 0))
    baked = local(bake).GetPointData().GetArray("RTData")
    result["volume_bake"] = np.zeros(0) if baked is None else vtk_to_numpy(baked)
    # the writer (File > Save Data in the GUI): one file, from process 0
    path = Path(out) / "mapped.obj"
    writer = servermanager.writers.pvtexmapTexturedMeshWriter(Input=mapped, FileName=str(path),
                                                              Texture=image)
    writer.UpdatePipeline()
    result["TexturedMeshWriter_wrote"] = path.is_file()
    result.update(what_the_filters_get(ghosts, mapped))
    np.savez(Path(out) / f"plugin-{rank}.npz", **result)
    print(f"rank {rank}: plugin done")


if __name__ == "__main__":
    main(*sys.argv[1:3])
