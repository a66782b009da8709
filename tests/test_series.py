"""Animated textures: TextureSeries (frames at increasing times) and read_series."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from helpers import vtk_messages, vtk_quiet
from hypothesis import given
from hypothesis import strategies as st

from pvtexmap import cli, filters, sample_texture
from pvtexmap._checks import OptionError, OptionTypeError
from pvtexmap.imagedata import read_image, read_series, write_image
from pvtexmap.textures import TextureSeries


def ramp_frames(times, shape=(3, 4, 2)):
    """Float frames whose every texel is linear in time: f(t) = a + b t."""
    rng = np.random.default_rng(3)
    a, b = rng.uniform(-1, 1, shape), rng.uniform(-1, 1, shape)
    return [a + b * t for t in times], a, b


@given(st.lists(st.floats(0, 100, allow_nan=False), min_size=2, max_size=6, unique=True),
       st.floats(0, 1))
def test_linear_series_reproduces_a_texture_linear_in_time(times, where):
    times = sorted(times)
    if min(np.diff(times)) < 1e-6:
        return
    frames, a, b = ramp_frames(times)
    series = TextureSeries(frames, times)
    t = times[0] + where * (times[-1] - times[0])
    np.testing.assert_allclose(series.at(t), a + b * t, rtol=0, atol=1e-12 * (1 + abs(t)))
    weights = series.weights(t)
    assert sum(w for _, w in weights) == pytest.approx(1.0, abs=1e-15)
    assert all(0.0 <= w <= 1.0 for _, w in weights)


def test_weights_on_between_and_at_the_ends():
    series = TextureSeries(np.zeros((3, 2, 2)), times=[0.0, 1.0, 4.0])
    assert series.weights(1.0) == ((1, 1.0),)
    assert series.weights(0.0) == ((0, 1.0),)
    assert series.weights(4.0) == ((2, 1.0),)
    (first, a), (second, b) = series.weights(2.0)
    assert (first, second) == (1, 2) and (a, b) == pytest.approx((2 / 3, 1 / 3), abs=1e-15)
    assert series.weights(2.5, method="nearest") == ((1, 1.0),)  # a tie: the earlier
    assert series.weights(2.6, method="nearest") == ((2, 1.0),)
    assert len(series) == 3 and series.shape == (2, 2) and series.dtype == np.float64
    np.testing.assert_array_equal(series.times, [0.0, 1.0, 4.0])
    assert "3 frames" in repr(series)


def test_integer_frames_blend_rounded_in_their_dtype_and_frames_are_exact():
    frames = np.array([[[0, 10]], [[255, 11]]], dtype=np.uint8)
    series = TextureSeries(frames)
    assert series.at(0.5).dtype == np.uint8
    assert series.at(0.5).tolist() == [[128, 10]]  # 127.5 and 10.5 rounded to even
    assert series.at(0.25).tolist() == [[64, 10]]
    np.testing.assert_array_equal(series.at(1.0), frames[1])
    wide = TextureSeries([np.full((1, 1, 3), 60000, np.uint16), np.zeros((1, 1, 3), np.uint16)])
    assert wide.at(0.5).tolist() == [[[30000] * 3]]


def test_sampling_a_blend_is_the_blend_of_the_samples():
    """Sampling is linear in the texels: a texture at time t sampled anywhere equals the
    frames' samples weighted as weights(t) says (float frames, no rounding)."""
    frames, _, _ = ramp_frames([0.0, 2.0, 3.0], shape=(4, 5, 3))
    frames = [np.clip(frame, 0, 1) for frame in frames]  # float images hold [0, 1]
    series = TextureSeries(frames, times=[0.0, 2.0, 3.0])
    uv = np.random.default_rng(5).uniform(0, 1, (50, 2))
    for t in (0.3, 2.0, 2.9):
        mixed = sum(w * sample_texture(series.frames[i], uv) for i, w in series.weights(t))
        np.testing.assert_allclose(sample_texture(series.at(t), uv), mixed, atol=1e-12)


def test_volume_frames():
    volumes = np.stack([np.full((2, 3, 4), value, np.float32) for value in (0.0, 0.5)])
    series = TextureSeries(volumes, times=[10.0, 20.0])
    assert series.shape == (2, 3, 4)
    assert series.at(15.0).dtype == np.float32
    np.testing.assert_allclose(series.at(15.0), 0.25)
    assert sample_texture(series.at(12.0), [[0.5, 0.5, 0.5]])[0, 0] == pytest.approx(0.1)


def test_the_frames_are_not_changed_and_cannot_be_changed_through_the_series():
    frames = np.zeros((2, 2, 2), np.uint8)
    series = TextureSeries(frames)
    assert frames.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        series.frames[0, 0, 0] = 1
    with pytest.raises(ValueError, match="read-only"):
        series.times[0] = 5.0
    out = series.at(0.0)
    out[...] = 9
    assert series.frames.max() == 0


@pytest.mark.parametrize("time, match", [
    (5.0, "time 5 is outside the series, whose frames run from 0 to 2; pass a time in"),
    (-0.1, "time -0.1 is outside the series"),
    (float("nan"), "time nan is outside the series"),
])
def test_a_time_outside_the_series_is_refused(time, match):
    series = TextureSeries(np.zeros((3, 2, 2)), times=[0.0, 1.0, 2.0])
    with pytest.raises(OptionError, match=match) as info:
        series.at(time)
    assert info.value.option == "time"


@pytest.mark.parametrize("frames, times, kind, match", [
    ("frames/*.png", None, OptionTypeError, "file pattern 'frames/\\*.png'; read the files "
                                            "with pvtexmap.imagedata.read_series"),
    (["a.png", "b.png"], None, OptionTypeError, "read_series"),
    ([np.zeros((2, 2)), np.zeros((2, 3))], None, OptionError, "one shape and dtype"),
    ([], None, OptionError, "holds no texture"),
    (np.zeros((2, 2, 2), np.int32), None, OptionTypeError, "uint8, uint16 or float"),
    (np.full((2, 2, 2), np.nan), None, OptionError, "NaN"),
    (np.zeros((2, 2, 2)), [0.0], OptionError, "1 value\\(s\\) for 2 frame"),
    (np.zeros((2, 2, 2)), [1.0, 1.0], OptionError, "strictly increasing"),
    (np.zeros((2, 2, 2)), [0.0, np.inf], OptionError, "finite"),
    (42, None, OptionTypeError, "list of arrays"),
])
def test_bad_frames_and_times_are_refused(frames, times, kind, match):
    with pytest.raises(kind, match=match):
        TextureSeries(frames, times)


def test_unknown_method():
    with pytest.raises(OptionError, match="unknown method 'cubic'; use one of 'linear'"):
        TextureSeries(np.zeros((2, 2, 2)), method="cubic")
    with pytest.raises(OptionError, match="unknown method"):
        TextureSeries(np.zeros((2, 2, 2))).at(0.5, method="smooth")


def test_read_series_takes_files_in_numeric_order(tmp_path):
    for i in (10, 2, 1):  # written out of order; "10" sorts before "2" as text
        write_image(np.full((2, 3, 3), 10 * i, np.uint8), tmp_path / f"wave_{i}.png")
    series = read_series(tmp_path / "wave_*.png", times=[0.0, 1.0, 2.0])
    assert [int(frame[0, 0, 0]) for frame in series.frames] == [10, 20, 100]
    assert series.at(1.5)[0, 0].tolist() == [60, 60, 60]
    listed = read_series([tmp_path / "wave_2.png", np.full((2, 3, 3), 0, np.uint8)],
                         method="nearest")
    assert listed.method == "nearest" and listed.at(0.4)[0, 0, 0] == 20
    with pytest.raises(OptionError, match="no file matches the frames' pattern"):
        read_series(tmp_path / "none_*.png")
    write_image(np.zeros((4, 4, 3), np.uint8), tmp_path / "wave_99.png")
    with pytest.raises(OptionError, match="one shape and dtype"):
        read_series(tmp_path / "wave_*.png")


def test_sample_texture_takes_a_series_and_a_time():
    """sample_texture(series, uv, time=t) blends the frames' samples: equal to sampling
    the blend itself; 1-D, 2-D and 3-D frames alike."""
    rng = np.random.default_rng(11)
    for shape, components in (((1, 8, 2), 1), ((4, 5, 3), 2), ((3, 4, 5, 1), 3)):
        frames = [rng.uniform(0, 1, shape) for _ in range(3)]
        series = TextureSeries(frames, times=[0.0, 1.0, 4.0])
        uv = rng.uniform(0, 1, (40, components))
        for t in (0.0, 0.7, 2.5, 4.0):
            np.testing.assert_allclose(sample_texture(series, uv, time=t),
                                       sample_texture(series.at(t), uv), atol=1e-12)
        # the series' own method decides between frames, the filter within one
        cut = TextureSeries(frames, times=[0.0, 1.0, 4.0], method="nearest")
        np.testing.assert_array_equal(sample_texture(cut, uv, time=2.4, method="nearest"),
                                      sample_texture(frames[1], uv, method="nearest"))
    with pytest.raises(OptionError, match="needs time, the time to sample it at"):
        sample_texture(series, uv)
    with pytest.raises(OptionError, match="time 9 is outside the series"):
        sample_texture(series, uv, time=9)
    with pytest.raises(OptionError, match="time is for an animated texture"):
        sample_texture(frames[0], uv, time=1.0)


@pytest.fixture
def mapped():
    return pv.Sphere(theta_resolution=8, phi_resolution=6).texmap.spherical()


def test_mesh_sample_takes_a_series_at_a_time(mapped):
    """mesh.texmap.sample(series, time=t) equals sampling series.at(t): float frames (the
    unrounded path), images and volumes, linear and nearest filters."""
    rng = np.random.default_rng(12)
    solid = mapped.texmap.solid()
    for mesh, shape in ((mapped, (4, 5, 3)), (solid, (3, 4, 5, 2))):
        frames = [rng.uniform(0, 1, shape) for _ in range(3)]
        series = TextureSeries(frames, times=[0.0, 1.0, 4.0])
        before = mesh.copy(deep=True)
        for method in ("bilinear", "nearest"):
            for t in (0.0, 0.7, 2.5, 4.0):
                got = mesh.texmap.sample(series, time=t, method=method)["Texture Colors"]
                want = mesh.texmap.sample(series.at(t), method=method)["Texture Colors"]
                assert got.dtype == np.float64 and got.shape == (mesh.n_points, shape[-1])
                np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
        assert mesh == before
        cut = TextureSeries(frames, times=[0.0, 1.0, 4.0], method="nearest")
        np.testing.assert_array_equal(
            mesh.texmap.sample(cut, time=2.4)["Texture Colors"],
            mesh.texmap.sample(frames[1])["Texture Colors"])


def test_an_8_bit_series_is_sampled_in_its_dtype(mapped):
    frames = np.random.default_rng(13).integers(0, 256, (2, 4, 5, 3), dtype=np.uint8)
    series = TextureSeries(frames)
    got = mapped.texmap.sample(series, time=0.5)["Texture Colors"]
    assert got.dtype == np.uint8
    # the frames' samples blended, then rounded once: within one level of the rounded blend
    want = mapped.texmap.sample(series.at(0.5))["Texture Colors"].astype(int)
    assert np.abs(got.astype(int) - want).max() <= 1
    np.testing.assert_array_equal(mapped.texmap.sample(series, time=1.0)["Texture Colors"],
                                  mapped.texmap.sample(frames[1])["Texture Colors"])


def test_the_accessor_refuses_a_time_outside_or_without_a_series(mapped):
    series = TextureSeries(np.zeros((2, 3, 4)), times=[1.0, 2.0])
    with pytest.raises(OptionError, match="time 3 is outside the series, whose frames run "
                                          "from 1 to 2"):
        mapped.texmap.sample(series, time=3.0)
    with pytest.raises(OptionError, match="needs time, the time to sample it at"):
        mapped.texmap.sample(series)
    with pytest.raises(OptionError, match="time is for an animated texture .* this texture "
                                          "has no frames"):
        mapped.texmap.sample(np.zeros((3, 4)), time=1.0)
    volume = pv.ImageData(dimensions=(3, 3, 3))
    volume["v"] = np.arange(27.0)
    with pytest.raises(OptionError, match="this volume has no frames"):
        mapped.texmap.sample(volume, time=1.0)


def test_the_filter_takes_a_series_and_set_time(mapped):
    frames = np.random.default_rng(14).uniform(0, 1, (2, 4, 5, 3))
    series = TextureSeries(frames, times=[0.0, 2.0])
    alg = filters.SampleTexture()
    alg.SetInputData(mapped)
    alg.SetTexture(series)
    alg.SetTime(0.5)
    alg.Update()
    np.testing.assert_allclose(pv.wrap(alg.GetOutput())["Texture Colors"],
                               mapped.texmap.sample(series.at(0.5))["Texture Colors"],
                               atol=1e-12)
    errors = vtk_messages(alg)
    alg.SetTime(5.0)
    with vtk_quiet():
        alg.Update()
    assert errors == ["SampleTexture: time 5 is outside the series, whose frames run from 0 "
                      "to 2; pass a time in that range"]
    alg.SetTexture(frames[0])
    with vtk_quiet():
        alg.Update()
    assert errors[1].startswith("SampleTexture: time is for an animated texture")
    assert alg.GetOutput().GetNumberOfPoints() == 0


def test_the_cli_reads_a_file_pattern_as_a_series_with_time(mapped, tmp_path, capsys):
    frames = np.random.default_rng(15).integers(0, 256, (3, 4, 5, 3), dtype=np.uint8)
    for i, frame in enumerate(frames):
        write_image(frame, tmp_path / f"wave_{i}.png")
    mesh, out = tmp_path / "m.vtp", tmp_path / "o.vtp"
    mapped.save(mesh)
    pattern = str(tmp_path / "wave_*.png")
    cli.main(["--quiet", "sample", str(mesh), pattern, str(out), "--time", "1.25"])
    np.testing.assert_array_equal(
        pv.read(out)["Texture Colors"],
        mapped.texmap.sample(TextureSeries(frames), time=1.25)["Texture Colors"])
    capsys.readouterr()
    for extra, said in ((["--time", "7"], "--time 7 is outside the series, whose frames run "
                                          "from 0 to 2; pass a time in that range"),
                        ([], "an animated texture (a TextureSeries) needs --time, the time "
                             "to sample it at")):
        with pytest.raises(SystemExit):
            cli.main(["--quiet", "sample", str(mesh), pattern, str(out), *extra])
        assert capsys.readouterr().err == f"pvtexmap: error: {said}\n"
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "sample", str(mesh), str(tmp_path / "wave_0.png"), str(out),
                  "--time", "1"])
    assert capsys.readouterr().err.startswith("pvtexmap: error: --time is for an animated "
                                              "texture")
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "sample", str(mesh), str(tmp_path / "none_*.png"), str(out),
                  "--time", "1"])
    assert "no file matches the frames' pattern" in capsys.readouterr().err


# --------------------------------------------------------------------------
# An animated volume baked at a time: bake(source=VolumeSeries, time=t)
# --------------------------------------------------------------------------

LINEAR = ((1.0, 2.0, -3.0, 0.5), (-2.0, 0.5, 1.5, 4.0))  # f = a x + b y + c z + d per frame


def linear_volume(coefficients, *, shift=(0.0, 0.0, 0.0), array="f"):
    """A volume of a field linear in position around the origin (``shift`` moves it), its
    spacing and direction matrix (a turn about z) not the identity's."""
    turn = np.array([[0.8, -0.6, 0.0], [0.6, 0.8, 0.0], [0.0, 0.0, 1.0]])
    dimensions, spacing = np.array([9, 8, 7]), np.array([0.3, 0.32, 0.35])
    grid = pv.ImageData(dimensions=dimensions, spacing=spacing, direction_matrix=turn,
                        origin=-turn @ ((dimensions - 1) * spacing / 2) + shift)
    a, b, c, d = coefficients
    p = grid.points
    grid.point_data[array] = a * p[:, 0] + b * p[:, 1] + c * p[:, 2] + d
    return grid


def linear_field(coefficients, points):
    a, b, c, d = coefficients
    return points @ np.array([a, b, c]) + d


@pytest.fixture(scope="module")
def atlas_sphere():
    return pv.Sphere(radius=0.8, theta_resolution=24, phi_resolution=18).texmap.atlas()


def texel_points(mesh, size, mask):
    """The surface point of every covered texel of a bake of ``size`` (texel centres looked
    up with surface_points), with the texels' (row, column)."""
    rows, cols = np.nonzero((mask & 1) > 0)
    uv = np.column_stack([(cols + 0.5) / size, 1 - (rows + 0.5) / size])
    found = mesh.texmap.surface_points(uv)
    hit = found["Surface Hits"] > 0
    return found.points[hit].astype(np.float64), rows[hit], cols[hit]


def test_a_volume_series_bakes_halfway_to_the_mean_of_its_frames(atlas_sphere):
    """Two linear volumes f0, f1 at t = 0 and 2: baked at t = 1, every texel holds
    (f0 + f1) / 2 at its surface point (trilinear sampling is exact on linear fields,
    the blend is linear in time), within float32's rounding; at a frame's time, that
    frame's still bake exactly."""
    from pvtexmap.volume import VolumeSeries

    frames = [linear_volume(c) for c in LINEAR]
    series = VolumeSeries(frames, times=[0.0, 2.0])
    before = [frame.copy(deep=True) for frame in frames]
    size = 64
    images, mask = atlas_sphere.texmap.bake(source=series, time=1.0, size=size, padding=0)
    points, rows, cols = texel_points(atlas_sphere, size, mask)
    assert len(points) > 0.9 * np.count_nonzero(mask & 1)
    want = (linear_field(LINEAR[0], points) + linear_field(LINEAR[1], points)) / 2
    np.testing.assert_allclose(images["f"][rows, cols], want, rtol=1e-6, atol=1e-5)
    # a quarter of the way: 3/4 of f0 and 1/4 of f1
    quarter = atlas_sphere.texmap.bake(source=series, time=0.5, size=size, padding=0)
    np.testing.assert_allclose(quarter.images["f"][rows, cols],
                               0.75 * linear_field(LINEAR[0], points)
                               + 0.25 * linear_field(LINEAR[1], points), rtol=1e-6, atol=1e-5)
    for time, frame in ((0.0, frames[0]), (2.0, frames[1])):
        np.testing.assert_array_equal(
            atlas_sphere.texmap.bake(source=series, time=time, size=size).images["f"],
            atlas_sphere.texmap.bake(source=frame, size=size).images["f"])
    nearest = VolumeSeries(frames, times=[0.0, 2.0], method="nearest")
    np.testing.assert_array_equal(
        atlas_sphere.texmap.bake(source=nearest, time=1.2, size=size).images["f"],
        atlas_sphere.texmap.bake(source=frames[1], size=size).images["f"])
    for frame, copy in zip(frames, before):
        assert frame == copy


def test_a_volume_series_bake_samples_back_within_the_documented_bound(atlas_sphere):
    """Sampled back at random surface points, the bake at t differs from the series sampled
    there at t by at most the field's gradient times a texel's world size (the bound
    docs/api/textures.rst states for a still volume)."""
    from pvtexmap.sampling import sample_volume
    from pvtexmap.volume import VolumeSeries

    def wavy(scale):
        grid = pv.ImageData(dimensions=(40, 40, 40), spacing=(2 / 39,) * 3, origin=(-1,) * 3)
        grid["g"] = scale * np.sin(6 * grid.points[:, 0]) + grid.points[:, 1]
        return grid

    series = VolumeSeries([wavy(1.0), wavy(-1.0)], times=[0.0, 1.0])
    size = 256
    images, _ = atlas_sphere.texmap.bake(source=series, time=0.25, size=size)
    rng = np.random.default_rng(5)
    corners = atlas_sphere.regular_faces[rng.integers(0, atlas_sphere.n_cells, 2000)]
    weights = rng.dirichlet([1, 1, 1], len(corners))
    p = atlas_sphere.points[corners].astype(np.float64)
    t = atlas_sphere.active_texture_coordinates[corners].astype(np.float64)
    points, uv = np.einsum("nk,nkd->nd", weights, p), np.einsum("nk,nkd->nd", weights, t)
    direct = sum(weight * sample_volume(volume.values, points, **volume.placement())[:, 0]
                 for volume, weight in series.volumes(0.25))
    error = np.abs(sample_texture(images["g"], uv)[:, 0] - direct)
    jacobian = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2) @ np.linalg.inv(
        np.stack([t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]], axis=2))
    texel = np.linalg.norm(jacobian, axis=1).sum(axis=1) / size
    gradient = np.hypot(0.5 * 6, 1.0)  # of 0.5 sin(6x) + y, the blend at t = 0.25
    assert (error <= gradient * texel).all()
    assert error.max() > 0  # the bound is not met trivially


def test_a_volume_series_bake_is_refused_without_or_outside_its_times(atlas_sphere):
    from pvtexmap.volume import VolumeSeries

    series = VolumeSeries([linear_volume(c) for c in LINEAR], times=[1.0, 2.0])
    with pytest.raises(OptionError, match="needs time, the time to sample it at"):
        atlas_sphere.texmap.bake(source=series, size=8)
    with pytest.raises(OptionError, match="time 3 is outside the series, whose frames run "
                                          "from 1 to 2; pass a time in that range"):
        atlas_sphere.texmap.bake(source=series, time=3.0, size=8)
    with pytest.raises(OptionError, match="time is for an animated texture .* this source "
                                          "has no frames"):
        atlas_sphere.texmap.bake(source=linear_volume(LINEAR[0]), time=1.0, size=8)
    with pytest.raises(OptionError, match="this mesh has no frames"):
        atlas_sphere.texmap.bake(arrays="Normals", time=1.0, size=8)
    with pytest.raises(OptionTypeError, match="an animated texture of arrays, which sit "
                                              r"nowhere in the world; .*VolumeSeries\(frames"):
        atlas_sphere.texmap.bake(source=TextureSeries(np.zeros((2, 3, 3, 3))), time=0.5, size=8)
    with pytest.raises(OptionError, match="arrays of an animated volume is its frames' array "
                                          r"'f', not \['g'\]; .* VolumeSeries\(frames, array="):
        atlas_sphere.texmap.bake(source=series, arrays="g", time=1.5, size=8)


def test_the_frames_of_a_volume_series_must_sit_in_one_place():
    from pvtexmap.volume import VolumeSeries

    first = linear_volume(LINEAR[0])
    with pytest.raises(OptionError, match=r"frame 1 of frames differs from frame 0 in its "
                                          r"origin: \(-0.188, -1.616, -1.05\) against "
                                          r"\(-0.288, -1.616, -1.05\); every frame of an "
                                          "animated volume must sit in the same place"):
        VolumeSeries([first, linear_volume(LINEAR[1], shift=(0.1, 0.0, 0.0))])
    with pytest.raises(OptionError, match="differs from frame 0 in its array name"):
        VolumeSeries([first, linear_volume(LINEAR[1], array="g")])
    smaller = pv.ImageData(dimensions=(3, 3, 3))
    smaller["f"] = np.zeros(27)
    with pytest.raises(OptionError, match="differs from frame 0 in its dimensions"):
        VolumeSeries([first, smaller])
    with pytest.raises(OptionError, match="frame 1 is empty"):
        VolumeSeries([first, pv.ImageData()])
    with pytest.raises(OptionError, match="frames is empty"):
        VolumeSeries([])
    with pytest.raises(OptionTypeError, match="must be a list of pyvista.ImageData"):
        VolumeSeries(first)
    with pytest.raises(OptionTypeError, match="frame 0 must be a pyvista.ImageData"):
        VolumeSeries([np.zeros((2, 2, 2))])
    both = VolumeSeries([first, linear_volume(LINEAR[1])], times=[0.0, 4.0], array="f")
    assert both.name == "f" and both.shape == (7, 8, 9, 1) and len(both) == 2
    assert repr(both).startswith("VolumeSeries(2 volumes of (7, 8, 9, 1) float64, array 'f'")


def test_the_bake_filter_takes_a_volume_series_and_set_time(atlas_sphere):
    from pvtexmap.volume import VolumeSeries

    series = VolumeSeries([linear_volume(c) for c in LINEAR], times=[0.0, 2.0])
    alg = filters.BakeArrays()
    alg.SetInputData(atlas_sphere)
    alg.SetSourceData(series)
    alg.SetTime(0.5)
    alg.SetSize(16)
    alg.Update()
    image = np.asarray(pv.wrap(alg.GetOutput())["f"]).reshape(16, 16)[::-1]  # row 0 on top
    np.testing.assert_array_equal(image, atlas_sphere.texmap.bake(
        source=series, time=0.5, size=16).images["f"])
    errors = vtk_messages(alg)
    alg.SetTime(None)
    with vtk_quiet():
        alg.Update()
    assert errors == ["BakeArrays: an animated texture (a TextureSeries) needs time, the time "
                      "to sample it at"]
    alg.SetSourceData(linear_volume(LINEAR[0]))  # a still volume again, on the port
    alg.Update()
    image = np.asarray(pv.wrap(alg.GetOutput())["f"]).reshape(16, 16)[::-1]
    np.testing.assert_array_equal(image, atlas_sphere.texmap.bake(
        source=linear_volume(LINEAR[0]), size=16).images["f"])


def test_the_cli_bakes_a_pattern_of_volumes_at_a_time(atlas_sphere, tmp_path, capsys):
    from pvtexmap.volume import VolumeSeries

    frames = [linear_volume(c) for c in LINEAR]
    for i, frame in enumerate(frames):
        frame.save(tmp_path / f"step_{i}.vti")
    atlas_sphere.save(tmp_path / "m.vtp")
    pattern, out = str(tmp_path / "step_*.vti"), tmp_path / "f.png"
    cli.main(["--quiet", "bake", "arrays", str(tmp_path / "m.vtp"), str(out), "--source",
              pattern, "--time", "0.25", "--size", "16", "--cmap", "viridis"])
    np.testing.assert_array_equal(read_image(out)[..., :3], atlas_sphere.texmap.bake(
        source=VolumeSeries(frames), time=0.25, size=16, cmap="viridis").images["f"])
    capsys.readouterr()
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "bake", "arrays", str(tmp_path / "m.vtp"), str(out), "--source",
                  pattern, "--time", "3", "--size", "16"])
    assert capsys.readouterr().err == ("pvtexmap: error: --time 3 is outside the series, whose "
                                       "frames run from 0 to 1; pass a time in that range\n")
    with pytest.raises(SystemExit):
        cli.main(["--quiet", "bake", "arrays", str(tmp_path / "m.vtp"), str(out), "--source",
                  str(tmp_path / "none_*.vti"), "--time", "0", "--size", "16"])
    assert "no file matches the frames' pattern" in capsys.readouterr().err


def test_sample_takes_a_volume_series_at_the_points_world_positions(atlas_sphere):
    """mesh.texmap.sample(VolumeSeries, time=t) samples in world space as a still volume is
    sampled: two linear volumes halfway give their mean at every point."""
    from pvtexmap.volume import VolumeSeries

    frames = [linear_volume(c) for c in LINEAR]
    series = VolumeSeries(frames, times=[0.0, 2.0])
    points = atlas_sphere.points.astype(np.float64)
    got = atlas_sphere.texmap.sample(series, time=1.0)["Texture Colors"]
    want = (linear_field(LINEAR[0], points) + linear_field(LINEAR[1], points)) / 2
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(atlas_sphere.texmap.sample(series, time=2.0)["Texture Colors"],
                                  atlas_sphere.texmap.sample(frames[1])["Texture Colors"])
    with pytest.raises(OptionError, match="needs time, the time to sample it at"):
        atlas_sphere.texmap.sample(series)


def test_the_cli_samples_a_pattern_of_volumes_at_a_time(atlas_sphere, tmp_path):
    from pvtexmap.volume import VolumeSeries

    frames = [linear_volume(c) for c in LINEAR]
    for i, frame in enumerate(frames):
        frame.save(tmp_path / f"step_{i}.vti")
    atlas_sphere.save(tmp_path / "m.vtp")
    cli.main(["--quiet", "sample", str(tmp_path / "m.vtp"), str(tmp_path / "step_*.vti"),
              str(tmp_path / "s.vtp"), "--time", "0.5"])
    np.testing.assert_allclose(pv.read(tmp_path / "s.vtp")["Texture Colors"],
                               atlas_sphere.texmap.sample(VolumeSeries(frames), time=0.5)[
                                   "Texture Colors"], rtol=1e-12, atol=1e-12)


def test_the_bake_filter_on_two_ranks_takes_each_ranks_own_series(atlas_sphere):
    """Under MPI (threads standing in for ranks) every rank holds the series it was given, so
    it is never "split": the rank holding the mesh bakes the one-process image, the other
    outputs an empty one."""
    from pieces import FirstPieceSource
    from test_parallel import run_ranks

    from pvtexmap.volume import VolumeSeries

    series = VolumeSeries([linear_volume(c) for c in LINEAR], times=[0.0, 2.0])

    def work(rank, controller):
        alg = filters.BakeArrays()
        alg.SetController(controller)
        source = FirstPieceSource(atlas_sphere)
        alg.SetInputConnection(source.GetOutputPort())
        alg.SetSourceData(series)
        alg.SetTime(1.5)
        alg.SetSize(16)
        errors = vtk_messages(alg)
        with vtk_quiet():
            alg.UpdatePiece(rank, 2, 0)
        out = pv.wrap(alg.GetOutput())
        return errors, out.n_points, None if out.n_points == 0 else np.asarray(out["f"])

    (errors0, n0, image), (errors1, n1, _) = run_ranks(2, work)
    assert errors0 == errors1 == [] and n0 == 16 * 16 and n1 == 0
    np.testing.assert_array_equal(image.reshape(16, 16)[::-1], atlas_sphere.texmap.bake(
        source=series, time=1.5, size=16).images["f"])
