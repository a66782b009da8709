"""Normal maps integrated back into height maps: round trips through normal_map_from_height,
an exact least-squares oracle on tiny inputs, charts solved independently, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from pvtexmap import height_from_normal_map, normal_map_from_height
from pvtexmap.normalmap import _integrate_image



def wave_tolerance(period):
    """The documented error of a wave of ``period`` texels, of its amplitude: the
    central differences and the trapezoid rule scale it by cos(pi / period)^2."""
    return (np.pi / period) ** 2


def lstsq_heights(normals, keep, repeat, texel=(1.0, 1.0)):
    """The oracle: the edges' equations h_q - h_p = (g_p + g_q) / 2 between 4-neighbours
    kept (across the borders when ``repeat`` and the side is over 2), solved densely
    with numpy per connected component, each then given mean 0."""
    rows, cols = keep.shape
    g_col = -normals[..., 0] / normals[..., 2] * texel[0]
    g_row = normals[..., 1] / normals[..., 2] * texel[1]
    edges = []
    for r in range(rows):
        for c in range(cols):
            for dr, dc, g in ((0, 1, g_col), (1, 0, g_row)):
                rr, cc = r + dr, c + dc
                if rr == rows or cc == cols:
                    if not repeat or (rows if dr else cols) <= 2:
                        continue
                    rr, cc = rr % rows, cc % cols
                if keep[r, c] and keep[rr, cc]:
                    edges.append(((r, c), (rr, cc), (g[r, c] + g[rr, cc]) / 2))
    # components by union-find over the edges
    parent = {p: p for p in zip(*np.nonzero(keep))}

    def root(p):
        while parent[p] != p:
            p = parent[p]
        return p

    for p, q, _ in edges:
        parent[root(p)] = root(q)
    height = np.zeros(keep.shape)
    for chart in {root(p) for p in parent}:
        texels = [p for p in parent if root(p) == chart]
        index = {p: i for i, p in enumerate(texels)}
        rows_of = [(index[p], index[q], t) for p, q, t in edges if p in index]
        system = np.zeros((len(rows_of) + 1, len(texels)))
        rhs = np.zeros(len(rows_of) + 1)
        for k, (i, j, t) in enumerate(rows_of):
            system[k, i], system[k, j], rhs[k] = -1.0, 1.0, t
        system[-1] = 1.0  # the mean, 0 (the edges leave it free)
        solution = np.linalg.lstsq(system, rhs, rcond=None)[0]
        for p, i in index.items():
            height[p] = solution[i]
    return height


def unit_normals(d_col, d_row):
    n = np.stack([-d_col, d_row, np.ones_like(d_col)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
@pytest.mark.parametrize("shape", [(5, 7), (2, 6), (3, 3)])
def test_tiny_maps_solve_the_least_squares_exactly(wrap, shape):
    # normals of no height field at all: the solve is the least-squares one of the edges
    rng = np.random.default_rng(sum(shape))
    normals = unit_normals(rng.normal(0, 0.5, shape), rng.normal(0, 0.5, shape))
    keep = np.ones(shape, bool)
    expect = lstsq_heights(normals, keep, wrap == "repeat", texel=(0.5, 2.0))
    whole = height_from_normal_map(normals, texel_size=(0.5, 2.0), wrap=wrap)
    np.testing.assert_allclose(whole, expect, atol=1e-12)
    keep[0, 0] = False  # no longer the whole image: the sparse factorization instead of FFT
    expect = lstsq_heights(normals, keep, wrap == "repeat", texel=(0.5, 2.0))
    masked = height_from_normal_map(normals, mask=keep, texel_size=(0.5, 2.0), wrap=wrap)
    np.testing.assert_allclose(masked, expect, atol=1e-12)
    assert masked[0, 0] == 0.0


def test_the_fft_and_the_factorization_give_the_same_heights():
    from pvtexmap import _kernels
    rng = np.random.default_rng(3)
    for shape in ((6, 9), (8, 2)):
        for repeat in (True, False):
            d_col, d_row = rng.normal(size=shape), rng.normal(size=shape)
            height, charts = np.empty(shape), np.empty(shape, np.int32)
            assert _kernels.integrate_slopes(np.ones(shape, np.uint8), d_col, d_row, repeat,
                                             height, charts) == (1, 0)
            np.testing.assert_allclose(_integrate_image(d_col, d_row, repeat), height,
                                       atol=1e-12)
            assert (charts == 0).all()


def test_a_quadratic_comes_back_exactly_inside_its_chart():
    # central differences of a degree-2 height are its exact derivatives, and the
    # trapezoid rule is exact for them: h returns to rounding (float32 normals)
    rows, cols = np.mgrid[0:7, 0:9].astype(float)
    height = 0.05 * cols**2 - 0.03 * rows * cols + 0.1 * rows - 0.02 * rows**2
    normals = normal_map_from_height(height, texel_size=(0.5, 0.25), strength=2.0,
                                     wrap="clamp", convention="directx", dtype="float32")
    inside = np.zeros(height.shape, bool)
    inside[1:-1, 1:-1] = True  # the border's one-sided differences are first order
    back = height_from_normal_map(normals, mask=inside, texel_size=(0.5, 0.25), strength=2.0,
                                  wrap="clamp", convention="directx")
    expect = np.where(inside, height - height[inside].mean(), 0.0)
    np.testing.assert_allclose(back, expect, atol=2e-6)


@pytest.mark.parametrize("side", [32, 64, 128])
def test_a_smooth_field_comes_back_within_the_documented_tolerance(side):
    # one period along each side of a 2:1 image, heights of world units over texels of
    # 0.01 x 0.02: the error falls fourfold per halving of the texel (second order)
    rows, cols = np.mgrid[0:side, 0:2 * side]
    amplitude = 0.5 * side * 0.01 / np.pi
    height = amplitude * np.sin(2 * np.pi * cols / (2 * side)) * np.sin(2 * np.pi * rows / side)
    normals = normal_map_from_height(height, texel_size=(0.01, 0.02), dtype="float32")
    back = height_from_normal_map(normals, texel_size=(0.01, 0.02))
    error = np.abs(back - (height - height.mean())).max() / amplitude
    # the shorter period (side texels, along rows) sets the error; the bound is tight
    assert 0.5 * wave_tolerance(side) <= error <= wave_tolerance(side)
    wave = amplitude * np.sin(2 * np.pi * rows / side)  # one wave: exactly the scale said
    back = height_from_normal_map(normal_map_from_height(wave, dtype="float32"))
    np.testing.assert_allclose(back, np.cos(np.pi / side) ** 2 * wave, atol=1e-6 * amplitude)
    # 8-bit normals round each slope to about 1/128: still within a percent
    eight_bit = normal_map_from_height(height, texel_size=(0.01, 0.02))
    back8 = height_from_normal_map(eight_bit, texel_size=(0.01, 0.02))
    assert np.abs(back8 - (height - height.mean())).max() / amplitude < 0.01


def test_two_charts_are_integrated_each_on_its_own():
    rows, cols = np.mgrid[0:24, 0:40].astype(float)
    bowl = 0.01 * ((cols - 10) ** 2 + (rows - 12) ** 2)  # chart A: a disc about (10, 12)
    wave = 2.0 + np.sin(cols / 4) * np.cos(rows / 5)  # chart B: a band, offset by 2
    in_a = (cols - 10) ** 2 + (rows - 12) ** 2 < 64
    in_b = (cols >= 24) & (cols < 37) & (rows >= 3)
    maps = [normal_map_from_height(h, wrap="clamp", dtype="float32") for h in (bowl, wave)]
    normals = np.where(in_a[..., None], maps[0], np.where(in_b[..., None], maps[1], 0.0))
    normals[~(in_a | in_b)] = (0.0, 0.0, -1.0)  # outside the mask: not looked at
    back = height_from_normal_map(normals, mask=in_a | in_b, wrap="clamp")
    for field, chart, tolerance in ((bowl, in_a, 1e-5), (wave, in_b, wave_tolerance(8 * np.pi))):
        assert abs(back[chart].mean()) < 1e-12
        np.testing.assert_allclose(back[chart], field[chart] - field[chart].mean(),
                                   atol=tolerance * np.ptp(field[chart]))
    assert (back[~(in_a | in_b)] == 0).all()
    # changing chart B's normals leaves chart A's heights as they are, bit for bit
    tilted = normals.copy()
    tilted[in_b] = unit_normals(np.full(in_b.sum(), 0.3), np.full(in_b.sum(), -0.1))
    again = height_from_normal_map(tilted, mask=in_a | in_b, wrap="clamp")
    assert np.array_equal(again[in_a], back[in_a])
    assert not np.allclose(again[in_b], back[in_b])


def test_a_chart_across_the_border_is_one_chart_when_the_map_repeats():
    rows, cols = np.mgrid[0:32, 0:64].astype(float)
    height = 5 * np.sin(2 * np.pi * cols / 64) + 2 * np.cos(2 * np.pi * rows / 32)
    normals = normal_map_from_height(height, dtype="float32")
    left, right = cols < 6, cols > 57  # a band about the left and right borders
    joined = height_from_normal_map(normals, mask=left | right)
    edges = left | right
    np.testing.assert_allclose(joined[edges], height[edges] - height[edges].mean(),
                               atol=5 * wave_tolerance(32))
    apart = height_from_normal_map(normals, mask=edges, wrap="clamp")
    for side in (left, right):  # two charts, each about its own mean
        assert abs(apart[side].mean()) < 1e-12
        np.testing.assert_allclose(apart[side], joined[side] - joined[side].mean(), atol=1e-3)
    assert not np.allclose(apart[edges], joined[edges], atol=1.0)


def test_heights_do_not_depend_on_the_thread_count(on_one_and_two_threads):
    one, two = on_one_and_two_threads(
        "import numpy as np\n"
        "from pvtexmap import height_from_normal_map, normal_map_from_height\n"
        "rows, cols = np.mgrid[0:64, 0:64]\n"
        "h = np.sin(cols / 5.0) * np.cos(rows / 7.0)\n"
        "mask = ((cols // 16 + rows // 16) % 2 == 0) & (cols % 16 > 1) & (rows % 16 > 1)\n"
        "np.savez(OUT, h=height_from_normal_map(normal_map_from_height(h), mask=mask))\n")
    assert np.array_equal(one["h"], two["h"]) and np.abs(one["h"]).max() > 0.1


def test_bad_normal_maps_and_options_are_refused():
    flat = np.zeros((4, 5, 3))
    flat[..., 2] = 1.0
    with pytest.raises(ValueError, match="NaN"):
        bad = flat.copy()
        bad[1, 1, 0] = np.nan
        height_from_normal_map(bad)
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        height_from_normal_map(np.zeros((4, 5)))  # a grayscale image: a height map already
    with pytest.raises(ValueError, match=r"H, W >= 2"):
        height_from_normal_map(flat[:1])
    with pytest.raises(ValueError, match=r"mask must be \(H, W\) = \(4, 5\)"):
        height_from_normal_map(flat, mask=np.ones((5, 4)))
    with pytest.raises(ValueError, match="strength must be a finite nonzero number"):
        height_from_normal_map(flat, strength=0)
    with pytest.raises(ValueError, match="texel_size"):
        height_from_normal_map(flat, texel_size=0.0)
    with pytest.raises(ValueError, match="wrap"):
        height_from_normal_map(flat, wrap="mirror")
    inward = flat.copy()
    inward[2, 3] = (0.6, 0.0, -0.8)
    with pytest.raises(ValueError, match=r"1 normal\(s\) .*\(n_z <= 0\)"):
        height_from_normal_map(inward)
    keep = np.ones((4, 5), bool)
    keep[2, 3] = False  # left out of the mask, the same texel is not looked at
    assert np.array_equal(height_from_normal_map(inward, mask=keep), np.zeros((4, 5)))
    with pytest.raises(TypeError, match="normal_map must hold uint8, uint16 or float"):
        height_from_normal_map(np.zeros((4, 5, 3), np.int32))
