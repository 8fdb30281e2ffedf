"""A scenario on S-57 cells: the settings pinned at load, and the checks of its route.

- **Origin**: a cell is charted in lat/lon; without ``chart.origin_lat_deg`` /
  ``origin_lon_deg`` the scenario's ``[origin]`` is taken (and written into the chart
  section, so a saved run reads the same chart).
- **Corridor**: without ``chart.corridor_routes``, the routes are own ship's (its start,
  then ``reference.waypoints``) and each target's (its waypoints, or its straight track
  over the scenario's duration); with a reference that is not waypoints, none (the
  whole cells).
- **Coverage**: own ship's start and waypoints, and the targets' routes, must lie in a
  cell's coverage (``M_COVR``, ``CATCOV = 1``).
- **Afloat**: the start must not lie in a hazard at the draught (no navigable water).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import shapely
from shapely.geometry import LineString, Point

from vesselmpc.charts import ChartConfig, ObstacleField
from vesselmpc.charts.enc import to_ned
from vesselmpc.charts.s57 import DEPTH_AREA_CLASSES, LAND_CLASSES, Cell
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.scenario.schema import Scenario
from vesselmpc.scenario.ships import WaypointsReference


def cell_settings(scenario: Scenario, cfg: ChartConfig) -> ChartConfig:
    """``cfg`` with its origin (from ``[origin]``) and corridor routes filled in."""
    update: dict[str, object] = {}
    if cfg.origin is None and scenario.origin is not None:
        update.update(origin_lat_deg=scenario.origin.lat_deg,
                      origin_lon_deg=scenario.origin.lon_deg)
    if cfg.corridor_routes is None and isinstance(scenario.reference, WaypointsReference):
        update["corridor_routes"] = tuple(route for _, route in _routes(scenario))
    return cfg.model_copy(update=update) if update else cfg


def _routes(scenario: Scenario) -> list[tuple[str, list[list[float]]]]:
    """``(field path, [north, east] m polyline)`` of own ship and each target."""
    own = scenario.own_ship.initial
    routes: list[tuple[str, list[list[float]]]] = [("own_ship.initial",
                                                    [[own.north, own.east]])]
    ref = scenario.reference
    if isinstance(ref, WaypointsReference):
        routes = [("reference.waypoints",
                   [[own.north, own.east], *[list(map(float, p)) for p in ref.waypoints]])]
    for i, target in enumerate(scenario.targets):
        if target.waypoints is not None:
            routes.append((f"targets.{i}.waypoints",
                           [list(map(float, p)) for p in target.waypoints]))
        elif target.north is not None and target.east is not None:
            course = math.radians(target.course_deg or 0.0)
            run = target.speed * scenario.scenario.duration
            routes.append((f"targets.{i}", [[target.north, target.east],
                                            [target.north + run * math.cos(course),
                                             target.east + run * math.sin(course)]]))
    return routes


def check_covered(scenario: Scenario, cells: Sequence[Cell], origin: LocalFrame,
                  source: str) -> None:
    """:class:`ConfigError` naming the first position, or leg, of a route outside every
    cell's coverage (``M_COVR`` with ``CATCOV = 1``): own ship's start and waypoints,
    the targets' waypoints, a straight-track target's start."""
    coverage = to_ned(shapely.union_all([c.coverage for c in cells]), origin)
    names = ", ".join(f"{c.path.name}" for c in cells)
    outside = f"outside the coverage of {names} (M_COVR with CATCOV = 1) (in {source})"
    for where, route in _routes(scenario):
        own = not where.startswith("targets.")
        points = route if own or where.endswith(".waypoints") else route[:1]
        for i, (north, east) in enumerate(points):
            if not coverage.covers(Point(north, east)):
                lat, lon = origin.to_geodetic(north, east)
                ns, ew = "N" if lat >= 0 else "S", "E" if lon >= 0 else "W"
                what = ("the start" if own and i == 0 else f"waypoint {i}" if own
                        else f"waypoint {i + 1}" if len(points) > 1 else "the start")
                raise ConfigError(where, f"{what} [{north:.1f}, {east:.1f}] "
                                  f"({abs(lat):.5f} {ns}, {abs(lon):.5f} {ew}) lies "
                                  + outside)
        for i in range(1, len(points)):
            if coverage.covers(LineString(points[i - 1:i + 1])):
                continue
            # own ship's route is [start, waypoint 1, ...]; a target's [waypoint 1, ...]
            leg = i - 1 if own else i
            what = (f"route leg {leg} (waypoint {leg} -> {leg + 1})" if leg
                    else "the way from the start to waypoint 1")
            raise ConfigError(where, f"{what} leaves the coverage of "
                              + outside.removeprefix("outside the coverage of "))


def check_start_afloat(field: ObstacleField, start: Sequence[float], cfg: ChartConfig,
                       cells: Sequence[Cell], origin: LocalFrame, source: str) -> None:
    """:class:`ConfigError` when own ship's start lies in a hazard at the draught,
    naming the depth the cells chart there."""
    hits = field.meeting(Point(start))
    if not hits:
        return
    hazard = field.hazards[hits[0]]
    limit = cfg.draught_m + cfg.under_keel_clearance_m
    lat, lon = origin.to_geodetic(float(start[0]), float(start[1]))
    here = Point(lon, lat)
    depths = [f"{f.object_class} DRVAL1 {f.depth_m:g} m" if f.depth_m is not None
              else f"{f.object_class} (depth not given)"
              for c in cells for f in c.features
              if f.object_class in DEPTH_AREA_CLASSES + LAND_CLASSES
              and f.geometry.covers(here)]
    charted = (f" (charted there: {', '.join(depths)})" if depths else "")
    raise ConfigError("own_ship.initial", f"no navigable water at the start "
                      f"[{start[0]:.1f}, {start[1]:.1f}]{charted}: it lies in "
                      f"{hazard.name!r}, a hazard at chart.draught_m {cfg.draught_m:g} m + "
                      f"under_keel_clearance_m {cfg.under_keel_clearance_m:g} m = "
                      f"{limit:g} m (in {source})")
