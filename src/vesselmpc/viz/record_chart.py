"""The chart of a recorded run under its tracks: GeoJSON charts as
:func:`~vesselmpc.viz.chart.draw_chart` draws them, S-57 cells as charted
(:mod:`vesselmpc.viz.nautical`) with the controller's hazards outlined over them."""

from __future__ import annotations

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes

from vesselmpc.charts.enc_picture import cell_picture
from vesselmpc.charts.schema import ChartConfig, build_chart, build_field, chart_cells
from vesselmpc.viz.chart import draw_chart
from vesselmpc.viz.nautical import draw_cell_picture, draw_hazard_outlines


def draw_record_chart(ax: Axes, scenario: dict[str, object],
                      points: np.ndarray) -> list[Artist]:
    """Draw the chart of a run's scenario (its ``chart`` section, as recorded) under the
    tracks, with the NMPC's buffered zone, and zoom on ``points`` (``(n, 2)`` north,
    east m, padded); nothing without a chart. S-57 cells are drawn as charted
    (:mod:`vesselmpc.viz.nautical`), the controller's hazards outlined over them.
    Returns legend handles."""
    raw = scenario.get("chart")
    if raw is None:
        return []
    cfg = ChartConfig.model_validate(raw)
    source = str(scenario.get("scenario", ""))
    chart = build_chart(cfg, source=source)
    field = build_field(cfg, chart)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    cells = chart_cells(cfg, source=source)
    if cells and cfg.origin is not None:
        box = (pts if pts.size or chart.extent is None
               else np.asarray(chart.extent.bounds).reshape(2, 2))
        lo, hi = (box.min(axis=0), box.max(axis=0)) if box.size else (np.zeros(2),) * 2
        centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + 200.0
        reach = 2.5 * half + 1000.0  # the equal aspect may widen the view
        window = (centre[0] - reach, centre[1] - reach, centre[0] + reach, centre[1] + reach)
        picture = cell_picture(cells, cfg.origin, cfg.draught_m,
                               cfg.under_keel_clearance_m, window)
        handles: list[Artist] = [*draw_cell_picture(ax, picture),
                                 *draw_hazard_outlines(ax, chart, field)]
        ax.set_xlabel("east (m)")
        ax.set_ylabel("north (m)")
    else:
        handles = list(draw_chart(ax, chart, field, labels=True))
    if pts.size:
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = 0.15 * float(np.max(hi - lo)) + 200.0
        ax.set_xlim(lo[1] - pad, hi[1] + pad)
        ax.set_ylim(lo[0] - pad, hi[0] + pad)
    return handles
