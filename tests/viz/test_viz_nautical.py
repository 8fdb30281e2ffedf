"""S-57 cells drawn as charted under the tracks (the shipped NOAA cell US4MD81M): depth
areas shaded by depth, shallower darker; the safety contour at the draught on the edge
of the depth areas shallower than draught + UKC; isolated dangers; the controller's
hazards over them."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
import shapely
from matplotlib.colors import to_rgb
from shapely.geometry import Point

from vesselmpc.charts import ChartConfig, build_chart, build_field
from vesselmpc.charts.enc_picture import CellPicture, cell_picture
from vesselmpc.charts.s57 import read_cell
from vesselmpc.geodesy import LocalFrame
from vesselmpc.paths import resolve_chart
from vesselmpc.viz.nautical import (
    DEEP,
    ISOLATED_DANGER,
    depth_colour,
    draw_cell_picture,
    draw_hazard_outlines,
)

ORIGIN = LocalFrame(38.60, -76.42)
# the crossing scenario's stretch of the channel, its east side (NED m)
WINDOW = (-4000.0, -3000.0, 4000.0, 5000.0)


@pytest.fixture(scope="module")
def picture() -> CellPicture:
    return cell_picture([read_cell(resolve_chart("US4MD81M"))], ORIGIN, 6.0, 1.0, WINDOW)


def _luminance(colour: str) -> float:
    return float(np.dot(to_rgb(colour), [0.2126, 0.7152, 0.0722]))


def test_shallower_is_darker_and_deep_is_white() -> None:
    depths = [0.5, 3.0, 8.0, 15.0]
    shades = [_luminance(depth_colour(d, 7.0)) for d in depths]
    assert shades == sorted(shades) and len(set(shades)) == 4
    assert depth_colour(15.0, 7.0) == DEEP == "#ffffff"
    # the safety contour moves the boundary between the blues
    assert depth_colour(8.0, 7.0) != depth_colour(8.0, 9.0)


def test_the_safety_contour_is_the_edge_of_the_water_too_shallow(picture: CellPicture) -> None:
    assert picture.limit_m == 7.0 and not picture.safety_contour.is_empty
    shallow = shapely.union_all([a for a, d in picture.depth_areas if not d >= 7.0])
    deep = shapely.union_all([a for a, d in picture.depth_areas if d >= 7.0])
    # every point of the contour lies between water shallower and deeper than 7 m
    for point in shapely.get_coordinates(picture.safety_contour)[::25]:
        p = Point(point)
        assert shallow.distance(p) < 1.0 and deep.distance(p) < 1.0
    # isolated dangers: in water at least 7 m deep, shallower than 7 m themselves
    isolated = [d for d in picture.dangers if d.isolated]
    assert isolated and all(deep.covers(d.geometry.centroid) for d in isolated)
    assert all(d.depth_m is None or d.depth_m < 7.0 for d in picture.dangers)


def test_the_picture_and_the_hazards_are_drawn(picture: CellPicture, tmp_path: Path) -> None:
    cfg = ChartConfig(files=("US4MD81M",), draught_m=6.0, origin_lat_deg=38.60,
                      origin_lon_deg=-76.42, safety_distance_m=50.0,
                      corridor_routes=(((-2400.0, 800.0), (7000.0, -20.0)),))
    chart = build_chart(cfg, source="t.toml")
    fig, ax = plt.subplots()
    handles = draw_cell_picture(ax, picture) + draw_hazard_outlines(ax, chart,
                                                                    build_field(cfg, chart))
    labels = [str(h.get_label()) for h in handles]
    assert "safety contour 7 m" in labels and "hazards (controller)" in labels
    fills = {tuple(np.round(p.get_facecolor()[:3], 3)) for p in ax.patches}
    for depth in (3.0, 8.0, 15.0):  # the window holds each band
        assert tuple(np.round(to_rgb(depth_colour(depth, 7.0)), 3)) in fills
    thick = [line for line in ax.lines if line.get_linewidth() == pytest.approx(1.6)]
    assert thick  # the safety contour
    # each isolated danger in magenta: a circled cross at a point, a dotted outline
    # round an area (here the two obstruction areas of 4.5 m south of the route)
    isolated = [d for d in picture.dangers if d.isolated]
    magenta = [line for line in ax.lines if ISOLATED_DANGER in
               (line.get_color(), line.get_markeredgecolor())]
    assert len(magenta) >= len(isolated) > 0
    fig.savefig(tmp_path / "cell.png")
    plt.close(fig)
