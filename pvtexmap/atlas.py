"""Automatic UV atlas (charts cut and packed by xatlas)."""

from __future__ import annotations

import numpy as np

from ._checks import as_points, as_triangles

ATLAS_CHART_OPTIONS = (
    "fix_winding", "max_boundary_length", "max_chart_area", "max_cost", "max_iterations",
    "normal_deviation_weight", "normal_seam_weight", "roundness_weight",
    "straightness_weight", "texture_seam_weight",
)
ATLAS_PACK_OPTIONS = (
    "bilinear", "blockAlign", "bruteForce", "max_chart_size", "padding", "resolution",
    "rotate_charts", "rotate_charts_to_axis", "texels_per_unit",
)


def parse_atlas_options(items):
    """xatlas options from ``NAME=VALUE`` texts (the command line's ``-o``, ParaView's ``Options``).

    A value reads as an int, a float or ``true``/``false`` where it is one,
    else it stays text; :func:`atlas_uv` checks the names and types.

    Examples
    --------
    >>> from pvtexmap.atlas import parse_atlas_options
    >>> parse_atlas_options(["padding=2", "max_cost=0.5", "rotate_charts=false"])
    {'padding': 2, 'max_cost': 0.5, 'rotate_charts': False}
    """
    options = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"atlas option {item!r} must look like NAME=VALUE")
        options[key] = _literal(value)
    return options


def _literal(text):
    """'2' -> 2, '0.5' -> 0.5, 'true' -> True, anything else stays text."""
    lowered = text.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def atlas_uv(points, triangles, **options):
    """Texture coordinates per triangle corner from an automatic xatlas atlas.

    xatlas cuts the surface into charts of low distortion and packs them into
    the unit square.

    Parameters
    ----------
    points : (N, 3) float array
        Point coordinates.
    triangles : (M, 3) int array
        Triangle connectivity.
    **options
        xatlas chart options (``max_chart_area``, ``max_cost``,
        ``normal_deviation_weight``, ...) and pack options (``padding``,
        ``resolution``, ``texels_per_unit``, ``rotate_charts``, ...), passed
        through by name.

    Returns
    -------
    (M, 3, 2) float64 array
        Texture coordinates of every corner, in [0, 1] (split them with
        :func:`split_seams`).

    Examples
    --------
    >>> import numpy as np
    >>> from pvtexmap import atlas_uv
    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> uv = atlas_uv(pts, np.array([[0, 1, 2], [0, 2, 3]]))
    >>> uv.shape, bool(uv.min() >= 0 and uv.max() <= 1)
    ((2, 3, 2), True)
    """
    import xatlas

    points = as_points(points)
    triangles = as_triangles(triangles, points.shape[0])
    unknown = sorted(set(options) - set(ATLAS_CHART_OPTIONS) - set(ATLAS_PACK_OPTIONS))
    if unknown:
        raise ValueError(
            f"unknown atlas option(s) {', '.join(unknown)}; chart options are "
            f"{', '.join(ATLAS_CHART_OPTIONS)}; pack options are {', '.join(ATLAS_PACK_OPTIONS)}"
        )
    if triangles.shape[0] == 0:
        raise ValueError("atlas_uv needs at least one triangle")
    chart, pack = xatlas.ChartOptions(), xatlas.PackOptions()
    for key, value in options.items():
        target = chart if key in ATLAS_CHART_OPTIONS else pack
        try:
            setattr(target, key, value)
        except TypeError:
            kind = type(getattr(target, key)).__name__
            raise TypeError(f"atlas option {key} must be a {kind}, got {value!r}") from None
    atlas = xatlas.Atlas()
    atlas.add_mesh(
        np.ascontiguousarray(points, dtype=np.float32),
        np.ascontiguousarray(triangles, dtype=np.uint32),
    )
    atlas.generate(chart, pack)
    _, indices, uvs = atlas[0]
    if indices.shape != triangles.shape:
        raise ValueError(
            "xatlas dropped degenerate triangles; remove zero-area faces first "
            "(for example with mesh.clean())"
        )
    return uvs.astype(np.float64)[indices]
