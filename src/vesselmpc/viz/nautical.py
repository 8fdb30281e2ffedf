"""S-57 cells in plan view, in the navigator's conventions (after the IHO S-52 day
palette of an ECDIS): depth areas shaded by depth, shallower darker (drying
greenish, below the shallow contour dark blue, to the safety contour medium blue, to
the deep contour light blue, deeper white), land buff, the safety contour at the
chosen draught as a thick line, isolated dangers (a danger in water at least as deep
as the safety contour) magenta, the other dangers and the fixed structures black,
and over them the hazards the controller keeps off (outlined) with their safety
distance (dashed). East on the horizontal axis, north on the vertical, m.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from shapely.geometry.base import BaseGeometry

from vesselmpc.charts.chart import Chart
from vesselmpc.charts.enc_picture import CellPicture
from vesselmpc.charts.field import ObstacleField
from vesselmpc.charts.obstacle import ObstacleKind
from vesselmpc.viz.chart import FILL, draw_safety_zone, patch

SHALLOW_CONTOUR_M = 2.0
"""The shallow contour (m): depth areas shallower are the darkest blue (S-52 DEPVS)."""
DEEP_CONTOUR_M = 10.0
"""The deep contour (m): depth areas at least this deep are white (S-52 DEPDW)."""
DRYING = "#a6b895"       # S-52 DEPIT, intertidal
VERY_SHALLOW = "#6fa3d9"  # DEPVS
MEDIUM_SHALLOW = "#9cc3eb"  # DEPMS
MEDIUM_DEEP = "#cde3f3"  # DEPMD
DEEP = "#ffffff"         # DEPDW
LAND = FILL[ObstacleKind.LAND]
SAFETY_CONTOUR = "0.1"
ISOLATED_DANGER = "#c0148c"  # magenta, as an ECDIS draws ISODGR01
HAZARD_EDGE = "#c0148c"


def depth_colour(depth_m: float, limit_m: float) -> str:
    """The fill of a depth area whose shallowest depth is ``depth_m`` (m; NaN unknown,
    drawn as the shallowest water) at the safety contour ``limit_m``."""
    if not depth_m >= 0.0:
        return DRYING if depth_m < 0.0 else VERY_SHALLOW
    if depth_m < SHALLOW_CONTOUR_M:
        return VERY_SHALLOW
    if depth_m < limit_m:
        return MEDIUM_SHALLOW
    return MEDIUM_DEEP if depth_m < DEEP_CONTOUR_M else DEEP


def _lines(ax: Axes, geometry: BaseGeometry, **kwargs: object) -> None:
    for part in getattr(geometry, "geoms", [geometry]):
        if part.geom_type in ("LineString", "LinearRing"):
            xy = np.asarray(part.coords)
            ax.plot(xy[:, 1], xy[:, 0], **kwargs)  # type: ignore[arg-type]
        elif part.geom_type == "Polygon":
            _lines(ax, part.exterior, **kwargs)
        elif hasattr(part, "geoms"):
            _lines(ax, part, **kwargs)


def draw_cell_picture(ax: Axes, picture: CellPicture) -> list[Patch | Line2D]:
    """Draw the charted features of :func:`~vesselmpc.charts.enc_picture.cell_picture`
    under the tracks. Returns legend handles."""
    limit = picture.limit_m
    ax.set_facecolor(DEEP)
    for area, depth in picture.depth_areas:
        ax.add_patch(patch(area, facecolor=depth_colour(depth, limit), edgecolor="none",
                           zorder=0.1))
    for area in picture.land:
        ax.add_patch(patch(area, facecolor=LAND, edgecolor="0.35", linewidth=0.5,
                           zorder=0.3))
    _lines(ax, picture.safety_contour, color=SAFETY_CONTOUR, lw=1.6, zorder=0.5)
    for _, geometry in picture.structures:
        if geometry.geom_type == "Point":
            ax.plot(geometry.y, geometry.x, "s", color="black", ms=2.5, zorder=0.6)
        else:
            _lines(ax, geometry, color="black", lw=0.8, zorder=0.6)
    for danger in picture.dangers:
        g = danger.geometry
        colour = ISOLATED_DANGER if danger.isolated else "black"
        if g.geom_type == "Point":
            ax.plot(g.y, g.x, marker="o" if danger.isolated else "+", ms=6.5 if
                    danger.isolated else 4.0, mfc="none", mec=colour, mew=1.0, zorder=0.7)
            if danger.isolated:
                ax.plot(g.y, g.x, marker="x", ms=4.0, mec=colour, mew=1.0, zorder=0.7)
        else:
            _lines(ax, g, color=colour, lw=0.8, ls=":", zorder=0.7)
    return [
        Patch(facecolor=VERY_SHALLOW, label=f"depth < {SHALLOW_CONTOUR_M:g} m"),
        Patch(facecolor=MEDIUM_SHALLOW, label=f"{SHALLOW_CONTOUR_M:g} m to contour"),
        Patch(facecolor=MEDIUM_DEEP, label=f"contour to {DEEP_CONTOUR_M:g} m"),
        Patch(facecolor=DEEP, edgecolor="0.6", label=f"depth >= {DEEP_CONTOUR_M:g} m"),
        Patch(facecolor=LAND, edgecolor="0.35", label="land"),
        Line2D([], [], color=SAFETY_CONTOUR, lw=1.6,
               label=f"safety contour {limit:g} m"),
        Line2D([], [], ls="none", marker="o", mfc="none", mec=ISOLATED_DANGER,
               label="isolated danger"),
        Line2D([], [], ls="none", marker="+", color="black", label="danger"),
        Line2D([], [], ls="none", marker="s", color="black", ms=3, label="fixed structure"),
    ]


def draw_hazard_outlines(ax: Axes, chart: Chart, field: ObstacleField
                         ) -> list[Patch | Line2D]:
    """The hazards the controller keeps off (outlined), its safety distance (dashed) and
    the edge of the chart's corridor. Returns legend handles."""
    if chart.extent is not None:
        for part in getattr(chart.extent, "geoms", [chart.extent]):
            ax.add_patch(patch(part, facecolor="none", edgecolor="0.5", linewidth=0.7,
                               linestyle=":", zorder=1))
    for hazard in field.hazards:
        ax.add_patch(patch(hazard.polygon, facecolor="none", edgecolor=HAZARD_EDGE,
                           linewidth=0.9, zorder=2))
    handles: list[Patch | Line2D] = [
        Patch(facecolor="none", edgecolor=HAZARD_EDGE, label="hazards (controller)"),
        Patch(facecolor="none", edgecolor="0.5", linestyle=":", label="chart corridor")]
    handles.extend(draw_safety_zone(ax, field))
    ax.set_aspect("equal")
    return handles
