"""Grounding of a finished run: the hull rectangle on the plant's fine grid against the
charted hazards (not buffered, no under-keel allowance: grounding in the strict sense)."""

from __future__ import annotations

from typing import Any

import numpy as np

from vesselmpc.charts import ChartConfig, ObstacleField, grounding_metrics
from vesselmpc.conventions import StateIndex
from vesselmpc.scenario.chart import scenario_chart


def grounding_summary(record_scenario: dict[str, Any], fine_t: np.ndarray,
                      fine_x: np.ndarray, length_m: float, beam_m: float) -> dict[str, Any]:
    """``grounding`` and ``min_obstacle_clearance_m`` (hull to the nearest charted
    hazard on the fine grid), and where; empty without a chart."""
    raw = record_scenario.get("chart")
    if raw is None:
        return {}
    cfg = ChartConfig.model_validate(raw)
    chart = scenario_chart(cfg, str(record_scenario.get("scenario", {}).get("name", "")))
    field = ObstacleField(chart, cfg.draught_m, 0.0, 0.0)
    m = grounding_metrics(field, fine_t, fine_x[:, StateIndex.X], fine_x[:, StateIndex.Y],
                          fine_x[:, StateIndex.PSI], length_m, beam_m)
    return {"grounding": m.grounding,
            "min_obstacle_clearance_m": m.min_obstacle_clearance_m,
            "nearest_obstacle": m.nearest_obstacle,
            "time_of_min_obstacle_clearance_s": m.time_of_min_clearance_s,
            "grounded_samples": m.grounded_samples}
