"""Chart campaigns: encounters placed on a lane of a chart, traffic in navigable water.

The generator draws every encounter in own ship's frame (own ship at the origin,
heading north, :mod:`vesselmpc.encounters.generator`); :func:`place_on_lane` turns and
moves the drawn targets onto the lane of :class:`~vesselmpc.encounters.settings.
ChartLane` (the geometry relative to own ship is unchanged), and
:func:`targets_in_water` keeps only draws whose targets start inside the chart's
extent and whose straight tracks keep the configured clearance from every hazard.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
from shapely.geometry import LineString, Point

from vesselmpc.charts import ObstacleField, build_chart, check_route
from vesselmpc.charts.schema import ChartConfig
from vesselmpc.errors import ConfigError
from vesselmpc.evaluation.grounding import grounding_summary
from vesselmpc.sim.recording import SimulationRecord

if TYPE_CHECKING:
    from vesselmpc.encounters.draws import TargetDraw
    from vesselmpc.encounters.settings import ChartLane, ChartWaters


@functools.lru_cache(maxsize=8)
def _field(chart_json: str) -> ObstacleField:
    cfg = ChartConfig.model_validate_json(chart_json)
    chart = build_chart(cfg, source="generator.waters.chart", section="generator.waters.chart")
    # the hazards for the draught (shoals shallower than draught + UKC), not buffered
    return ObstacleField(chart, cfg.draught_m, cfg.under_keel_clearance_m, 0.0)


def waters_field(waters: ChartWaters) -> ObstacleField:
    """The charted hazards of the campaign's chart (built once per chart section)."""
    return _field(waters.chart.model_dump_json())


def lane_route(lane: ChartLane, length: float) -> list[list[float]]:
    """The straight route of ``lane``: its start and the point ``length`` m ahead."""
    h = math.radians(lane.heading_deg)
    start = [float(lane.north), float(lane.east)]
    end = [start[0] + length * math.cos(h), start[1] + length * math.sin(h)]
    return [[round(v, 1) for v in start], [round(v, 1) for v in end]]


def check_lanes(waters: ChartWaters, length: float) -> None:
    """:class:`ConfigError` naming ``generator.waters.lanes.i`` for a lane whose route
    (``length`` m) touches a hazard."""
    field = waters_field(waters)
    for i, lane in enumerate(waters.lanes):
        try:
            check_route(field, lane_route(lane, length), field_path=f"generator.waters.lanes.{i}")
        except ConfigError as exc:
            raise ConfigError(exc.field, f"{exc.problem} (the route of a run is "
                              f"{length:.0f} m long: own speed x (duration + horizon) "
                              "+ 1000 m)") from None


def place_on_lane(draws: Sequence[TargetDraw], lane: ChartLane) -> list[TargetDraw]:
    """The draws (own ship at the origin heading north) turned by the lane's heading and
    moved to its start: positions and courses in the chart's frame."""
    h = math.radians(lane.heading_deg)
    c, s = math.cos(h), math.sin(h)
    out = []
    for d in draws:
        north = lane.north + c * d.north - s * d.east
        east = lane.east + s * d.north + c * d.east
        out.append(replace(d, north=north, east=east,
                           course_deg=(d.course_deg + lane.heading_deg) % 360.0))
    return out


def targets_in_water(draws: Sequence[TargetDraw], waters: ChartWaters,
                     duration: float) -> bool:
    """Every target is inside the chart's extent at its drawn CPA (the encounter takes
    place on the chart; the chart's open sea runs on beyond its edge) and its straight
    track over ``duration`` s keeps ``waters.target_clearance_m`` from every hazard."""
    field = waters_field(waters)
    extent = field.chart.extent
    for d in draws:
        start = np.array([d.north, d.east])
        course = math.radians(d.course_deg)
        velocity = d.speed * np.array([math.cos(course), math.sin(course)])
        end = start + velocity * duration
        if extent is not None and not extent.contains(Point(start + velocity * d.tcpa)):
            return False
        track = LineString([start, end]) if d.speed > 0.0 else Point(start)
        if field.meeting(track, waters.target_clearance_m):
            return False
    return True


def chart_section(waters: ChartWaters) -> dict[str, object]:
    """The ``[chart]`` section written into every generated scenario (plain data)."""
    data: dict[str, object] = json.loads(waters.chart.model_dump_json(exclude_none=True))
    return data


def chart_columns(record: SimulationRecord) -> dict[str, Any]:
    """The run row's chart columns: ``grounding``, ``min_obstacle_clearance_m`` (hull to
    the nearest charted hazard on the plant's fine grid), ``nearest_obstacle`` and
    ``obstacle_escape_steps``; None / NaN without a chart."""
    m = grounding_summary(record.scenario, record.fine_t, record.fine_x,
                          float(record.own["length"]), float(record.own["beam"]))
    if not m:
        return {"grounding": None, "min_obstacle_clearance_m": math.nan,
                "nearest_obstacle": None, "obstacle_escape_steps": None}
    clearance = m["min_obstacle_clearance_m"]
    return {"grounding": bool(m["grounding"]),
            "min_obstacle_clearance_m": math.nan if clearance is None else float(clearance),
            "nearest_obstacle": m["nearest_obstacle"],
            "obstacle_escape_steps": int(record.chart.get("obstacle_escape_steps", 0))}
