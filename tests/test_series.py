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
from pvtexmap.imagedata import read_series, write_image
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
