"""Charts packed anew: pvtexmap.atlas.pack_charts, uv_islands and mesh.texmap.repack."""

import warnings

import numpy as np
import pytest
import pyvista as pv

from pvtexmap.atlas import MAX_UDIM_TILES, pack_charts, uv_islands
from pvtexmap.meshdata import Surface
from pvtexmap.quality import uv_coverage

SQUARE = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
SQUARE_TRIANGLES = np.array([[0, 1, 2], [0, 2, 3]])


def _squares(count, side=1.0):
    """``count`` unit squares side by side in space, each mapped onto the same UV square."""
    points = np.vstack([SQUARE * side + [3.0 * k, 0, 0] for k in range(count)])
    triangles = np.vstack([SQUARE_TRIANGLES + 4 * k for k in range(count)])
    corner_uv = np.tile(SQUARE[SQUARE_TRIANGLES][..., :2], (count, 1, 1))
    return points, triangles, corner_uv


@pytest.fixture(scope="module")
def sphere_atlas():
    """An xatlas atlas of a sphere as arrays: points, triangles, corner uvs, its charts."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = pv.Sphere(theta_resolution=30, phi_resolution=30).texmap.atlas()
    surface = Surface(mesh)
    uv = surface.texture_coordinates(None)[surface.triangles].astype(np.float64)
    return surface.points, surface.triangles, uv, np.asarray(mesh["Chart Ids"])


def _cross(a, b):
    """The z of the cross product of 2-D vectors (broadcast over the leading axes)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _texels(corner_uv, size):
    """The set of texels (x, y) each triangle's closed area meets, exactly: a texel square
    and a triangle meet unless an edge of either separates them."""
    width, height = size
    xy = corner_uv * (width, height)
    found = []
    for tri in xy:
        low, high = np.floor(tri.min(axis=0)).astype(int), np.ceil(tri.max(axis=0)).astype(int)
        xs, ys = np.meshgrid(np.arange(low[0], max(high[0], low[0] + 1)),
                             np.arange(low[1], max(high[1], low[1] + 1)))
        xs, ys = xs.ravel(), ys.ravel()
        keep = np.ones(xs.size, bool)
        sign = np.sign(_cross(tri[1] - tri[0], tri[2] - tri[0]))
        for k in range(3):
            a, b = tri[k], tri[(k + 1) % 3]
            corners = np.stack([np.stack([xs + dx, ys + dy], 1) for dx in (0, 1) for dy in (0, 1)])
            side = sign * _cross(b - a, corners - a)
            keep &= ~(side < 0).all(axis=0)  # all four corners outside edge k
        found.extend(zip(xs[keep].tolist(), ys[keep].tolist()))
    return set(found)


def _assert_apart(corner_uv, charts, size, padding):
    """No texel of a chart lies within ``padding`` texels (a square ring) of another's."""
    taken = {}
    for c in np.unique(charts):
        texels = _texels(corner_uv[charts == c], size)
        grown = {(x + dx, y + dy) for x, y in texels
                 for dx in range(-padding, padding + 1) for dy in range(-padding, padding + 1)}
        for other, its in taken.items():
            assert not grown & its, f"charts {c} and {other} come closer than {padding} texels"
        taken[c] = texels


def _similarity(before, after):
    """The 2 x 2 linear part and the largest residual of the best fit after = before @ M + t
    among similarities without reflection."""
    a, b = before - before.mean(axis=0), after - after.mean(axis=0)
    # complex least squares: b = z a, z = s e^{i theta}
    za, zb = a[:, 0] + 1j * a[:, 1], b[:, 0] + 1j * b[:, 1]
    z = np.vdot(za, zb) / np.vdot(za, za)
    fitted = z * za
    residual = np.abs(fitted - zb).max()
    return z, residual


def test_two_squares_fill_the_image_exactly():
    # each square covers ceil(L) texels across; two of them and a gap of 2 fit in 64 for
    # L <= 31, so the density found is the largest that fits, within the search tolerance
    points, triangles, uv = _squares(2)
    packed = pack_charts(points, triangles, uv, size=(64, 32), padding=2)
    assert 31 * (1 - 2e-3) <= packed.texel_density <= 31
    assert packed.charts.tolist() == [0, 0, 1, 1]
    texels = packed.uv * (64, 32)
    lows = sorted(texels[packed.charts == c].min(axis=(0, 1))[0] for c in (0, 1))
    assert lows == [0, 33]
    assert packed.uv.min() == 0 and packed.uv.max() <= 1


@pytest.mark.parametrize("seed", range(3))
def test_each_chart_goes_to_the_lowest_then_leftmost_free_place(seed):
    # triangles and squares of random sizes (corners on eighths of a texel, so whole-texel
    # moves are exact), packed unturned at one texel per unit: replayed largest first,
    # every chart sits at the first whole-texel move, lowest row then column, that keeps
    # its texels inside the image and clear of the charts placed before it
    rng = np.random.default_rng(seed)
    width, height, padding = 40, 40, 1
    points, triangles = [], []
    for k in range(14):
        a, b = rng.integers(8, 72, size=2) / 8
        corners = [[0, 0], [a, 0], [0, b]] if k % 2 else [[0, 0], [a, 0], [a, b], [0, b]]
        base = len(points)
        points += [[x + 100.0 * k, y, 0.0] for x, y in corners]
        triangles += [[base, base + 1, base + 2]] + ([] if k % 2 else [[base, base + 2, base + 3]])
    points, triangles = np.array(points), np.array(triangles)
    charts = np.repeat(np.arange(14), [1 if k % 2 else 2 for k in range(14)])
    uv = points[triangles][..., :2] - [[[100.0, 0]]] * charts[:, None, None]
    packed = pack_charts(points, triangles, uv, charts=charts, size=(width, height),
                         padding=padding, texel_density=1.0, rotate=False)
    texels = packed.uv * (width, height)
    area = np.bincount(charts, weights=np.abs(_cross(uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0])))
    blocked = np.zeros((height, width), bool)  # within the padding of a chart placed
    for c in sorted(range(14), key=lambda c: (-area[c], c)):
        shift = texels[charts == c] - uv[charts == c]
        assert np.array_equal(shift, np.round(shift)) and np.ptp(shift.reshape(-1, 2), 0).max() == 0
        own = np.array(sorted(_texels(uv[charts == c] / (width, height), (width, height))))
        free = [(dy, dx) for dy in range(-own[:, 1].min(), height - own[:, 1].max())
                for dx in range(-own[:, 0].min(), width - own[:, 0].max())
                if not blocked[own[:, 1] + dy, own[:, 0] + dx].any()]
        assert tuple(shift[0, 0, ::-1].astype(int)) == min(free)
        for x, y in own + shift[0, 0].astype(int):
            blocked[max(y - padding, 0):y + padding + 1, max(x - padding, 0):x + padding + 1] = True


def test_islands_follow_shared_edges_and_their_coordinates(sphere_atlas):
    points, triangles, uv, charts = sphere_atlas
    islands = uv_islands(points, triangles, uv)
    # the same partition as xatlas's charts
    pairs = set(zip(islands.tolist(), charts.tolist()))
    assert len(pairs) == islands.max() + 1 == charts.max() + 1
    # a soup (every triangle its own points) has the same islands
    soup = points[triangles].reshape(-1, 3)
    assert np.array_equal(uv_islands(soup, np.arange(soup.shape[0]).reshape(-1, 3), uv), islands)


def test_repacked_charts_are_apart_similar_and_of_one_density(sphere_atlas):
    points, triangles, uv, charts = sphere_atlas
    size = (128, 96)
    packed = pack_charts(points, triangles, uv, size=size, padding=2)
    assert packed.uv.min() >= 0 and packed.uv.max() <= 1
    _assert_apart(packed.uv, packed.charts, size, 2)
    corners = points[triangles].astype(np.float64)
    area = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                         corners[:, 2] - corners[:, 0]), axis=1)
    texels = packed.uv * size
    e1, e2 = texels[:, 1] - texels[:, 0], texels[:, 2] - texels[:, 0]
    texel_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    densities = []
    for c in np.unique(packed.charts):
        rows = packed.charts == c
        z, residual = _similarity(uv[rows].reshape(-1, 2), texels[rows].reshape(-1, 2))
        assert residual <= 1e-6 * np.abs(z)  # one similarity, relative to the chart's scale
        angle = np.angle(z) / (np.pi / 2)
        assert abs(angle - round(angle)) < 1e-9  # a whole number of quarter turns
        densities.append(np.sqrt(texel_area[rows].sum() / area[rows].sum()))
    assert np.ptp(densities) <= 1e-9 * np.mean(densities)
    assert np.mean(densities) == pytest.approx(packed.texel_density, rel=1e-9)


def test_rotate_off_keeps_every_orientation(sphere_atlas):
    points, triangles, uv, _ = sphere_atlas
    packed = pack_charts(points, triangles, uv, size=128, padding=1, rotate=False)
    for c in np.unique(packed.charts):
        rows = packed.charts == c
        z, _ = _similarity(uv[rows].reshape(-1, 2), (packed.uv[rows] * 128).reshape(-1, 2))
        assert abs(np.angle(z)) < 1e-9


def test_packing_is_deterministic_and_leaves_its_input(sphere_atlas):
    points, triangles, uv, _ = sphere_atlas
    kept = uv.copy()
    first = pack_charts(points, triangles, uv, size=256)
    second = pack_charts(points, triangles, uv, size=256)
    assert np.array_equal(first.uv, second.uv)
    assert np.array_equal(uv, kept)


def test_packs_tighter_than_xatlas_on_the_same_charts():
    xatlas = pytest.importorskip("xatlas")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = pv.Sphere(theta_resolution=60, phi_resolution=60).texmap.atlas()
    surface = Surface(mesh)
    points, triangles = surface.points, surface.triangles
    uv = surface.texture_coordinates(None)[triangles].astype(np.float64)
    # xatlas's packer given the very charts, scaled alike (one texel density), packs them
    # on an atlas of its choosing; ours fills an atlas of that size
    scaled = pack_charts(points, triangles, uv, size=512, padding=2)
    texels = (scaled.uv * 512).reshape(-1, 2).astype(np.float32)
    atlas = xatlas.Atlas()
    atlas.add_uv_mesh(texels, np.arange(texels.shape[0], dtype=np.uint32).reshape(-1, 3))
    options = xatlas.PackOptions()
    options.resolution, options.padding = 512, 2
    atlas.generate(pack_options=options)
    _, indices, theirs = atlas[0]
    size = (atlas.width, atlas.height)
    their_coverage = uv_coverage(theirs[indices].astype(np.float64), size)
    ours = pack_charts(points, triangles, uv, size=size, padding=2)
    assert uv_coverage(ours.uv, size) >= their_coverage


def test_udim_spreads_charts_over_tiles(sphere_atlas):
    points, triangles, uv, _ = sphere_atlas
    one = pack_charts(points, triangles, uv, size=64)
    packed = pack_charts(points, triangles, uv, size=64, udim=True,
                         texel_density=1.6 * one.texel_density)
    tiles = packed.tiles[packed.charts]
    assert tiles.max() >= 1  # more than one tile
    column, row = tiles % 10, tiles // 10
    assert (packed.uv[..., 0] >= column[:, None]).all()
    assert (packed.uv[..., 0] <= column[:, None] + 1).all()
    assert (packed.uv[..., 1] >= row[:, None]).all()
    assert (packed.uv[..., 1] <= row[:, None] + 1).all()
    # apart on every tile
    _assert_apart(packed.uv - np.stack([column, row], -1)[:, None, :] + 2 * tiles[:, None, None],
                  packed.charts, (64, 64), 2)
    assert packed.texel_density == 1.6 * one.texel_density
    # without udim that density does not fit one image
    with pytest.raises(ValueError, match="udim=True"):
        pack_charts(points, triangles, uv, size=64, texel_density=1.6 * one.texel_density)


def test_bad_input_is_refused_clearly():
    points, triangles, uv = _squares(2)
    with pytest.raises(ValueError, match="more than 100 tiles"):
        pack_charts(points, triangles, uv, size=8, udim=True, texel_density=1e6)
    flat = uv.copy()
    flat[2:] = 0.5  # the second chart collapsed to a point in texture space
    with pytest.raises(ValueError, match="none in texture space"):
        pack_charts(points, triangles, flat, size=64)
    nan = uv.copy()
    nan[0, 0, 0] = np.nan
    with pytest.raises(ValueError):
        pack_charts(points, triangles, nan, size=64)
    with pytest.raises(TypeError, match="padding"):
        pack_charts(points, triangles, uv, padding=1.5)
    with pytest.raises(ValueError, match="texel_density"):
        pack_charts(points, triangles, uv, texel_density=-1)
    assert MAX_UDIM_TILES == 100


def test_zero_area_triangles_pack_without_nan():
    points, triangles, uv = _squares(2)
    points = np.vstack([points, [[5.0, 5, 5]]])
    triangles = np.vstack([triangles, [[8, 8, 8]]])  # no area anywhere
    uv = np.vstack([uv, [[[0.2, 0.2]] * 3]])
    packed = pack_charts(points, triangles, uv, size=64)
    assert np.isfinite(packed.uv).all()
    assert packed.charts.max() == 2


def test_repack_through_the_accessor_and_the_filter(sphere_atlas):
    from pvtexmap.filters import RepackUV

    mesh = pv.Sphere(theta_resolution=20, phi_resolution=20).texmap.cube()
    before = mesh.copy()
    out = mesh.texmap.repack(size=128, padding=1)
    assert mesh == before
    assert out.field_data["Atlas Size"].tolist() == [128, 128]
    assert out.texmap.uv_quality(size=128).overlapping == 0
    assert int(out["Chart Ids"].max()) + 1 == 6  # the cube's six faces
    alg = RepackUV()
    alg.SetInputData(mesh)
    alg.SetSize(128, 128)
    alg.SetPadding(1)
    alg.Update()
    filtered = pv.wrap(alg.GetOutput())
    assert np.array_equal(filtered.active_texture_coordinates, out.active_texture_coordinates)
