"""Charts in plan view: land, islands, shoals and piers, with a route or track.

East on the horizontal axis, north on the vertical, m (as every plan view here).
Hazards for the given draught are filled; shoals deep enough are drawn as outlines;
the buffered zone the NMPC keeps off is dashed.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Patch, PathPatch
from matplotlib.path import Path as MplPath
from shapely.geometry import Polygon

from vesselmpc.charts.chart import Chart
from vesselmpc.charts.field import ObstacleField
from vesselmpc.charts.obstacle import ObstacleKind
from vesselmpc.viz import style

FILL = {ObstacleKind.LAND: "#d8c9a3", ObstacleKind.ISLAND: "#d8c9a3",
        ObstacleKind.SHOAL: "#9ecae1", ObstacleKind.PIER: "0.45"}
WATER = "#eef5fb"


def patch(polygon: Polygon, **kwargs: object) -> PathPatch:
    """A matplotlib patch of a polygon with holes, in plan-view axes (east, north)."""
    vertices, codes = [], []
    for ring in [polygon.exterior, *polygon.interiors]:
        xy = np.asarray(ring.coords)[:, ::-1]  # [north, east] -> (east, north)
        vertices.append(xy)
        codes.append([MplPath.MOVETO] + [MplPath.LINETO] * (len(xy) - 2)
                     + [MplPath.CLOSEPOLY])
    path = MplPath(np.concatenate(vertices), np.concatenate(codes))
    return PathPatch(path, **kwargs)  # type: ignore[arg-type]


def draw_safety_zone(ax: Axes, field: ObstacleField) -> list[Patch]:
    """The zone the NMPC keeps off (the hazards grown by the safety distance), dashed;
    its legend handle (none without a safety distance)."""
    if field.safety_distance_m <= 0.0:
        return []
    for part in field.parts:
        ax.add_patch(patch(part, facecolor="none", edgecolor=style.BOUND, linestyle="--",
                           linewidth=0.7, zorder=3))
    return [Patch(facecolor="none", edgecolor=style.BOUND, linestyle="--",
                  label=f"safety distance {field.safety_distance_m:g} m")]


def draw_chart(ax: Axes, chart: Chart, field: ObstacleField | None = None,
               labels: bool = True) -> list[Patch]:
    """Draw ``chart`` on plan-view axes; with ``field``, its hazards filled and the
    buffered zone dashed. Returns legend handles."""
    hazards = {o.name for o in (field.hazards if field is not None else chart.obstacles)}
    if chart.extent is not None:
        for part in getattr(chart.extent, "geoms", [chart.extent]):
            ax.add_patch(patch(part, facecolor=WATER, edgecolor="0.6", linewidth=0.8,
                               zorder=0))
    for obstacle in chart.obstacles:
        hazard = obstacle.name in hazards
        colour = FILL[obstacle.kind]
        ax.add_patch(patch(obstacle.polygon, facecolor=colour if hazard else "none",
                           edgecolor="0.3" if hazard else colour, linewidth=0.8,
                           hatch=None if obstacle.kind is not ObstacleKind.SHOAL or hazard
                           else "..", zorder=2))
        if labels:
            c = obstacle.polygon.representative_point()
            text = obstacle.name if obstacle.depth_m is None \
                else f"{obstacle.name}\n{obstacle.depth_m:g} m"
            ax.annotate(text, (c.y, c.x), fontsize=7, ha="center", va="center",
                        color="0.15", zorder=5)
    handles = [Patch(facecolor=FILL[ObstacleKind.LAND], edgecolor="0.3", label="land"),
               Patch(facecolor=FILL[ObstacleKind.SHOAL], edgecolor="0.3",
                     label="shoal (hazard)"),
               Patch(facecolor="none", edgecolor=FILL[ObstacleKind.SHOAL], hatch="..",
                     label="shoal (deep enough)"),
               Patch(facecolor=FILL[ObstacleKind.PIER], edgecolor="0.3", label="pier")]
    if field is not None:
        handles.extend(draw_safety_zone(ax, field))
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    if chart.extent is not None:
        n0, e0, n1, e1 = chart.extent.bounds
        ax.set_xlim(e0, e1)
        ax.set_ylim(n0, n1)
    else:
        ax.autoscale_view()
    return handles


@style.styled
def chart_figure(chart: Chart, path: str | Path, field: ObstacleField | None = None,
                 route: Sequence[Sequence[float]] | None = None, title: str | None = None) -> Path:
    """Write a PNG of the chart (and a route, ``[north, east]`` m) to ``path``."""
    fig = style.new_figure(8.0, 8.0)
    ax = fig.add_subplot()
    handles = draw_chart(ax, chart, field)
    if route is not None:
        xy = np.asarray(route, dtype=float)
        line = ax.plot(xy[:, 1], xy[:, 0], "-o", color=style.OWN, markersize=4, zorder=6,
                       label="route")[0]
        for i, (n, e) in enumerate(xy, start=1):
            ax.annotate(str(i), (e, n), textcoords="offset points", xytext=(5, 5),
                        fontsize=8, color=style.OWN, zorder=6)
        handles.append(line)  # type: ignore[arg-type]
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    ax.set_title(title or chart.name)
    return style.save(fig, Path(path))
