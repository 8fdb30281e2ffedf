"""The ``[chart]`` section of a scenario: GeoJSON files, S-57 cells and obstacles
written inline.

A scenario that carries it gets a :class:`~vesselmpc.charts.chart.Chart` from
:func:`build_chart` and an :class:`~vesselmpc.charts.field.ObstacleField` from
:func:`build_field`. Inline obstacles are closed rings in metres (``points``,
``[north, east]``) or degrees (``latlon_deg``, ``[lat, lon]``); lat/lon data (inline,
GeoJSON or S-57) is converted around ``origin_lat_deg`` / ``origin_lon_deg``, or around
the origin a GeoJSON file declares. S-57 cells (``.000``) give their hazards at
``draught_m + under_keel_clearance_m`` within ``corridor_m`` of ``corridor_routes``
(:mod:`vesselmpc.charts.enc`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator
from shapely.geometry import LineString, Point
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

from vesselmpc.charts.chart import Chart
from vesselmpc.charts.enc import cell_chart
from vesselmpc.charts.field import ObstacleField
from vesselmpc.charts.geojson import read_geojson
from vesselmpc.charts.obstacle import Obstacle, ObstacleKind, make_polygon
from vesselmpc.charts.s57 import Cell, is_cell, read_cell
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.paths import resolve_chart
from vesselmpc.validation import Strict

NonNegative = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
Ring = Annotated[list[list[float]], Field(min_length=1)]
Route = Annotated[list[Annotated[list[float], Field(min_length=2, max_length=2)]],
                  Field(min_length=1)]


class ObstacleConfig(Strict):
    """One obstacle polygon: a closed ring in ``points`` (m) or ``latlon_deg`` (deg)."""

    name: Annotated[str, Field(min_length=1)]
    kind: Literal["land", "island", "shoal", "pier"]
    points: Ring | None = None
    latlon_deg: Ring | None = None
    depth_m: NonNegative | None = None

    @model_validator(mode="after")
    def _one_outline(self) -> ObstacleConfig:
        if (self.points is None) == (self.latlon_deg is None):
            raise ValueError("give the outline once: either points ([north, east] m) or "
                             "latlon_deg ([lat, lon] deg)")
        if self.kind == "shoal" and self.depth_m is None:
            raise ValueError("a shoal needs depth_m (charted depth, m)")
        if self.kind != "shoal" and self.depth_m is not None:
            raise ValueError(f"only shoals have a depth_m (this is {self.kind!r})")
        return self


class ChartConfig(Strict):
    """Static obstacles of the scenario and the ship's draught they are judged by."""

    files: tuple[str, ...] = ()
    obstacles: tuple[ObstacleConfig, ...] = ()
    origin_lat_deg: Annotated[float, Field(ge=-89.0, le=89.0, allow_inf_nan=False)] | None = None
    origin_lon_deg: Annotated[float, Field(ge=-180.0, le=360.0,
                                           allow_inf_nan=False)] | None = None
    draught_m: NonNegative
    under_keel_clearance_m: NonNegative = 1.0
    safety_distance_m: NonNegative = 20.0
    slots: Annotated[int, Field(ge=1, le=16)] = 4
    """K: half-plane slots per stage in the NMPC (docs/theory.md, "Static obstacles")."""
    reach_m: Annotated[float, Field(gt=0.0, le=5000.0, allow_inf_nan=False)] = 500.0
    """Only the buffered boundary within this distance of the predicted path is seen, m."""
    corridor_m: Annotated[float, Field(gt=0.0, le=50_000.0, allow_inf_nan=False)] = 2000.0
    """S-57 cells: only hazards within this distance of ``corridor_routes`` are kept, m."""
    corridor_routes: tuple[Route, ...] | None = None
    """S-57 cells: the routes (``[north, east]`` m polylines) the corridor follows; at
    load, own ship's and the targets' routes when not given; ``None`` keeps the whole
    cells."""

    @model_validator(mode="after")
    def _origin_pair(self) -> ChartConfig:
        if (self.origin_lat_deg is None) != (self.origin_lon_deg is None):
            raise ValueError("give both origin_lat_deg and origin_lon_deg, or neither")
        return self

    @property
    def origin(self) -> LocalFrame | None:
        """The local frame at the section's origin, if it gives one."""
        if self.origin_lat_deg is None or self.origin_lon_deg is None:
            return None
        return LocalFrame(self.origin_lat_deg, self.origin_lon_deg)


def build_chart(config: ChartConfig, *, source: str, base_dir: Path | None = None,
                section: str = "chart") -> Chart:
    """The chart of a scenario's ``[chart]`` section.

    Args:
        config: the validated section.
        source: the scenario file, named in errors.
        base_dir: where relative chart file names are looked up first.
        section: the section's field path, for errors.
    """
    charts: list[Chart] = []
    cells = []
    for path in _chart_paths(config, source, base_dir, section):
        if is_cell(path):
            cells.append(read_cell(path))
        else:
            charts.append(read_geojson(path, config.origin))
    if cells:
        if config.origin is None:
            raise ConfigError(f"{section}.origin_lat_deg", "an S-57 cell is charted in "
                              "lat/lon: give origin_lat_deg and origin_lon_deg (or the "
                              f"scenario's [origin]) (in {source})")
        charts.append(cell_chart(cells, config.origin, config.draught_m,
                                 config.under_keel_clearance_m,
                                 corridor=corridor(config)))
    obstacles = []
    for i, item in enumerate(config.obstacles):
        where = f"{section}.obstacles.{i}"
        label = f"obstacle {item.name!r}"
        if item.points is not None:
            polygon = make_polygon([item.points], field=f"{where}.points", label=label,
                                   source=source)
        else:
            origin = config.origin
            if origin is None:
                raise ConfigError(f"{where}.latlon_deg", f"{label}: lat/lon outlines need "
                                  f"{section}.origin_lat_deg and origin_lon_deg "
                                  f"(in {source})")
            frame = origin

            def latlon_to_ned(ring: np.ndarray, frame: LocalFrame = frame,
                              where: str = where, label: str = label) -> np.ndarray:
                lat, lon = ring[:, 0], ring[:, 1]
                bad = np.flatnonzero((np.abs(lat) > 90.0) | (lon < -180.0) | (lon > 360.0))
                if bad.size:
                    raise ConfigError(f"{where}.latlon_deg", f"{label}: point "
                                      f"{ring[bad[0]].tolist()} is not [lat, lon] in degrees "
                                      f"(in {source})")
                return frame.to_ned_array(lat, lon)

            polygon = make_polygon([item.latlon_deg or []], field=f"{where}.latlon_deg",
                                   label=label, source=source, to_ned=latlon_to_ned)
        obstacles.append(Obstacle(item.name, ObstacleKind(item.kind), polygon, item.depth_m))
    inline = Chart(tuple(obstacles), None, name=f"{section}.obstacles")
    if not charts:
        return Chart(inline.obstacles, None, name=source)
    try:
        return charts[0].merged([*charts[1:], inline], name=source)
    except ConfigError as exc:
        raise ConfigError(section, f"{exc.problem} (in {source})") from None


def _chart_paths(config: ChartConfig, source: str, base_dir: Path | None,
                 section: str) -> list[Path]:
    paths = []
    for i, name in enumerate(config.files):
        try:
            paths.append(resolve_chart(name, base_dir))
        except FileNotFoundError as exc:
            raise ConfigError(f"{section}.files.{i}", f"{exc} (in {source})") from None
    return paths


def chart_cells(config: ChartConfig, *, source: str, base_dir: Path | None = None,
                section: str = "chart") -> list[Cell]:
    """The S-57 cells among the section's files, read (updates applied)."""
    return [read_cell(p) for p in _chart_paths(config, source, base_dir, section)
            if is_cell(p)]


def corridor(config: ChartConfig) -> BaseGeometry | None:
    """The area within ``corridor_m`` of the section's ``corridor_routes`` (NED, m), or
    ``None`` without routes."""
    if not config.corridor_routes:
        return None
    lines = [LineString(r) if len(r) > 1 else Point(r[0]) for r in config.corridor_routes]
    return unary_union([g.buffer(config.corridor_m) for g in lines])


def build_field(config: ChartConfig, chart: Chart) -> ObstacleField:
    """The hazards of ``chart`` for the section's draught, clearance and safety distance."""
    return ObstacleField(chart, config.draught_m, config.under_keel_clearance_m,
                         config.safety_distance_m)
