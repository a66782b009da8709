"""The tangents drive VTK's GPU normal mapping (vtkProperty.SetNormalTexture), offscreen.

A plane in the xy plane faces +z (the camera); its normal map tilts every normal
toward +v. Lit from the +v side the plane must look brighter than lit from the
-v side. VTK's stock shader builds the bitangent as cross(N, T) and ignores the
handedness, so on a mirrored chart (u running along -x, w = -1) it reads the
map's green inverted and the brighter side flips: recorded here as expected,
documented behaviour (the plotting helper's shader fix is a separate issue).
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

TILT = np.array([0.0, 0.6, 0.8])  # tangent space: toward +v


def normal_texture():
    color = np.round((TILT + 1.0) / 2.0 * 255.0).astype(np.uint8)
    return pv.Texture(np.tile(color, (8, 8, 1)))


def plane(mirrored):
    mesh = pv.Plane(i_size=2, j_size=2, i_resolution=8, j_resolution=8).triangulate()
    points = mesh.points
    u = (points[:, 0] + 1.0) / 2.0
    v = (points[:, 1] + 1.0) / 2.0
    mesh.active_texture_coordinates = np.column_stack([1.0 - u if mirrored else u, v])
    mesh.point_data["Normals"] = np.tile([0.0, 0.0, 1.0], (mesh.n_points, 1))
    mesh.point_data.active_normals_name = "Normals"
    return mesh.texmap.tangents()


def brightness(mesh, light_from):
    pl = pv.Plotter(window_size=(200, 200), lighting="none")
    actor = pl.add_mesh(mesh, color="white", pbr=True, metallic=0.0, roughness=0.6)
    actor.GetProperty().SetNormalTexture(normal_texture())
    light = pv.Light(position=light_from, focal_point=(0, 0, 0), light_type="scene light")
    light.positional = False
    pl.add_light(light)
    pl.camera_position = [(0, 0, 6), (0, 0, 0), (0, 1, 0)]
    image = pl.screenshot(return_img=True)
    pl.close()
    centre = image[60:140, 60:140, :3].astype(np.float64)
    return centre.mean()


@pytest.fixture(scope="module")
def lit():
    results = {}
    for mirrored in (False, True):
        mesh = plane(mirrored)
        results[mirrored] = (brightness(mesh, (0, 3, 2)), brightness(mesh, (0, -3, 2)))
    return results


def test_frames_are_what_the_renderer_needs():
    mesh = plane(False)
    assert mesh.GetPointData().GetTangents().GetDataType() == 10  # VTK_FLOAT
    np.testing.assert_allclose(mesh["Tangents"], np.tile([1.0, 0, 0], (mesh.n_points, 1)),
                               atol=1e-6)
    assert np.all(mesh["Tangent Handedness"] == 1.0)
    mirrored = plane(True)
    np.testing.assert_allclose(mirrored["Tangents"][:, 0], -1.0, atol=1e-6)
    assert np.all(mirrored["Tangent Handedness"] == -1.0)
    np.testing.assert_allclose(mirrored["Bitangents"][:, 1], 1.0, atol=1e-6)  # still +v


def test_normal_map_tilt_toward_v_lights_the_v_side(lit):
    from_plus_v, from_minus_v = lit[False]
    assert from_plus_v > from_minus_v + 5.0


def test_stock_vtk_shader_ignores_handedness_on_a_mirrored_chart(lit):
    # Expected and documented: VTK derives B = cross(N, T), here -v, so the map's
    # green is read inverted and the -v side is the brighter one.
    from_plus_v, from_minus_v = lit[True]
    assert from_minus_v > from_plus_v + 5.0
