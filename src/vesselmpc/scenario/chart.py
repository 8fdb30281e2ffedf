"""A scenario's ``[chart]``: checked at load and built for the run.

At load (:func:`check_chart`): the polygons are read (their errors name the file and
field), chart files given relative to the scenario are pinned to their resolved path
(so the run finds them wherever it starts), S-57 cells get their origin and corridor
pinned and the route is checked against their coverage
(:mod:`vesselmpc.scenario.enc`), a waypoint route through a hazard is an
error naming the leg, and a goal that free water wide enough for the ship and its
safety distance does not connect to the start is an error. The grounding measure of
a finished run is :mod:`vesselmpc.evaluation.grounding`.
"""

from __future__ import annotations

import math
from pathlib import Path

from vesselmpc.charts import (
    Chart,
    ChartConfig,
    ObstacleField,
    build_chart,
    build_field,
    check_reachable,
    check_route,
)
from vesselmpc.charts.s57 import Cell, is_cell, read_cell
from vesselmpc.errors import ConfigError
from vesselmpc.paths import chart_dir, resolve_chart
from vesselmpc.scenario import vessels
from vesselmpc.scenario.enc import cell_settings, check_covered, check_start_afloat
from vesselmpc.scenario.schema import Scenario
from vesselmpc.scenario.ships import WaypointsReference


def scenario_chart(config: ChartConfig, source: str) -> Chart:
    """The chart of a validated ``[chart]`` section (files already resolved)."""
    return build_chart(config, source=source)


def hull_radius(scenario: Scenario) -> float:
    """Distance from own ship's centre to its hull's corners, m: the rows hold the
    centre, so the hazards are grown by this on top of the safety distance."""
    g = vessels.own_vessel(scenario).geometry
    return float(math.hypot(0.5 * g.length, 0.5 * g.beam))


def scenario_field(scenario: Scenario) -> ObstacleField | None:
    """The hazards grown by the safety distance plus the hull radius: what the ship's
    centre keeps off in the NMPC and the planner, so that the HULL keeps
    ``safety_distance_m`` (None without a chart)."""
    cfg = scenario.chart
    if cfg is None:
        return None
    grown = cfg.model_copy(update={"safety_distance_m": cfg.safety_distance_m
                                   + hull_radius(scenario)})
    return build_field(grown, scenario_chart(cfg, scenario.scenario.name))


def check_chart(scenario: Scenario, source: str) -> Scenario:
    """The scenario with its chart files resolved; :class:`ConfigError` for a bad chart,
    a route through a hazard or an unreachable goal."""
    cfg = scenario.chart
    if cfg is None:
        return scenario
    if scenario.collision is None or not scenario.collision.enabled:
        raise ConfigError("chart", "static obstacles are NMPC constraints of the collision "
                          f"layer: add a [collision] section (enabled) (in {source})")
    base = Path(source).parent if Path(source).is_file() else None
    files = []
    cells: list[Cell] = []
    for i, name in enumerate(cfg.files):
        try:
            path = resolve_chart(name, base)
        except FileNotFoundError as exc:
            raise ConfigError(f"chart.files.{i}", f"{exc} (in {source})") from None
        shipped = path.resolve().is_relative_to(chart_dir().resolve())
        files.append(name if shipped else str(path.resolve()))
        if is_cell(path):
            cells.append(read_cell(path))
    cfg = cfg.model_copy(update={"files": tuple(files)})
    if cells:
        cfg = cell_settings(scenario, cfg)
    field = build_field(cfg, build_chart(cfg, source=source, base_dir=base))
    ref = scenario.reference
    start = [scenario.own_ship.initial.north, scenario.own_ship.initial.east]
    clearance = hull_radius(scenario) + cfg.safety_distance_m
    if cells and cfg.origin is not None:
        check_covered(scenario, cells, cfg.origin, source)
        check_start_afloat(field, start, cfg, cells, cfg.origin, source)
    try:
        if isinstance(ref, WaypointsReference):
            check_route(field, ref.waypoints, field_path="reference.waypoints")
            check_reachable(field, start, ref.waypoints[-1], clearance_m=clearance,
                            field_path="reference.waypoints")
        for i, target in enumerate(scenario.targets):
            if target.waypoints is not None:
                check_route(field, target.waypoints, field_path=f"targets.{i}.waypoints")
    except ConfigError as exc:
        where = "own_ship.initial" if exc.field == "start" else exc.field
        raise ConfigError(where, f"{exc.problem} (in {source})") from None
    return scenario.model_copy(update={"chart": cfg})
