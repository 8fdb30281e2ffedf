"""The hazards of S-57 cells for one ship, as a :class:`~vesselmpc.charts.chart.Chart`.

At a depth limit ``draught + under-keel clearance`` (m) a feature of a cell is a hazard
when it is (docs/charts.md, "S-57 cells"):

- land, ``LNDARE``, a shoreline construction, ``SLCONS``, and a structure fixed in the
  water (piles, platforms, mooring facilities, pontoons, hulks, pylons, fishing
  facilities, beacons: :data:`~vesselmpc.charts.s57.FIXED_CLASSES`) (always);
- a depth or dredged area, ``DEPARE`` / ``DRGARE``, whose ``DRVAL1`` is shallower than
  the limit, or not given;
- an obstruction, wreck or underwater rock, ``OBSTRN`` / ``WRECKS`` / ``UWTROC``, whose
  ``VALSOU`` is shallower than the limit, or not given.

The hazards are converted to the scenario's NED frame with
:class:`~vesselmpc.geodesy.LocalFrame`; a point becomes a disc of
:data:`POINT_RADIUS_M`, a line a band of :data:`LINE_HALF_WIDTH_M` either side. They
are united, clipped to the corridor of the routes (when one is given), grown by a
tolerance and simplified by it (so the outline holds what is charted), the tolerance
doubled until at most :data:`MAX_POLYGONS` polygons and :data:`MAX_VERTICES` vertices
remain. Each polygon is one obstacle named after its cell and what it holds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from vesselmpc.charts.chart import Chart
from vesselmpc.charts.obstacle import Obstacle, ObstacleKind
from vesselmpc.charts.s57 import (
    DEPTH_AREA_CLASSES,
    FIXED_CLASSES,
    LAND_CLASSES,
    SOUNDING_CLASSES,
    STRUCTURE_CLASSES,
    Cell,
    CellFeature,
)
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame

POINT_RADIUS_M = 25.0
"""A point hazard (a wreck, a rock, a pile) becomes a disc of this radius, m."""
LINE_HALF_WIDTH_M = 5.0
"""A line hazard (a seawall, a pier charted as a line) becomes a band this wide either
side, m."""
SIMPLIFY_M = 5.0
"""First tolerance of the simplification, m: the hazards are grown by it, then
simplified by it (Douglas-Peucker), so the outline keeps what is charted."""
MAX_SIMPLIFY_M = 160.0
"""Largest tolerance, m; a chart that needs more is an error."""
MAX_POLYGONS = 300
"""At most this many obstacles (polygons) go to the NMPC and the planner."""
MAX_VERTICES = 30_000
"""At most this many vertices in all, over all the obstacles."""
_QUAD_SEGMENTS = 4


@dataclass(frozen=True)
class HazardSelection:
    """The features of a cell that are hazards at a depth limit.

    Attributes:
        limit_m: draught plus under-keel clearance, m.
        features: the hazard features, in the cell's order.
        counts: how many of each object class.
    """

    limit_m: float
    features: tuple[CellFeature, ...]
    counts: dict[str, int]


def select_hazards(cell: Cell, draught_m: float, under_keel_clearance_m: float
                   ) -> HazardSelection:
    """The features of ``cell`` that a ship of ``draught_m`` must keep off (m)."""
    limit = draught_m + under_keel_clearance_m
    chosen = [f for f in cell.features if _is_hazard(f, limit)]
    counts: dict[str, int] = {}
    for f in chosen:
        counts[f.object_class] = counts.get(f.object_class, 0) + 1
    return HazardSelection(limit, tuple(chosen), counts)


def _is_hazard(feature: CellFeature, limit_m: float) -> bool:
    if feature.object_class in LAND_CLASSES + STRUCTURE_CLASSES + FIXED_CLASSES:
        return True
    if feature.object_class in DEPTH_AREA_CLASSES + SOUNDING_CLASSES:
        return feature.depth_m is None or feature.depth_m < limit_m
    return False


def cell_chart(cells: Sequence[Cell], origin: LocalFrame, draught_m: float,
               under_keel_clearance_m: float, *, corridor: BaseGeometry | None = None,
               name: str = "") -> Chart:
    """The hazards of ``cells`` at the draught, as obstacles in the NED frame at ``origin``.

    Args:
        cells: the cells (several cells are united).
        origin: the frame's origin.
        draught_m, under_keel_clearance_m: the depth limit is their sum (m).
        corridor: where the ship and the traffic go (NED, m); ``None`` keeps the whole
            cells.
        name: the chart's name (messages); default the cells' names.

    Raises:
        ConfigError: hazards that no tolerance up to :data:`MAX_SIMPLIFY_M` brings
            within the bounds.
    """
    label = name or " + ".join(c.name for c in cells)
    coverage = shapely.union_all([to_ned(c.coverage, origin) for c in cells])
    extent = coverage if corridor is None else coverage.intersection(corridor)
    grown: list[BaseGeometry] = []
    classes: list[str] = []
    depths: list[float] = []
    for cell in cells:
        chosen = select_hazards(cell, draught_m, under_keel_clearance_m).features
        if not chosen:
            continue
        geoms = to_ned(np.array([f.geometry for f in chosen], dtype=object), origin)
        grown.extend(_as_areas(np.asarray(geoms, dtype=object)))
        classes.extend(f.object_class for f in chosen)
        depths.extend(np.nan if f.depth_m is None else f.depth_m for f in chosen)
    sources = np.array(grown, dtype=object)
    if corridor is not None and len(sources):
        keep = shapely.intersects(sources, corridor)
        sources = shapely.intersection(sources[keep], corridor)
        classes = [c for c, k in zip(classes, keep, strict=True) if k]
        depths = [d for d, k in zip(depths, keep, strict=True) if k]
    polygons = _bounded(sources, label)
    return Chart(_named(polygons, sources, classes, np.asarray(depths, dtype=float), label),
                 _polygonal(extent), name=label)


def to_ned(geometry: BaseGeometry | np.ndarray, origin: LocalFrame) -> BaseGeometry:
    """Lon/lat (deg) geometry (or an array of them) in the NED frame at ``origin``
    (shapely ``x`` north, ``y`` east, m)."""
    def convert(lonlat: np.ndarray) -> np.ndarray:
        return origin.to_ned_array(lonlat[:, 1], lonlat[:, 0])

    return shapely.transform(geometry, convert)


def _as_areas(geoms: np.ndarray) -> list[BaseGeometry]:
    """Points as discs, lines as bands, areas made valid (NED, m)."""
    out = []
    for geom in geoms:
        dim = shapely.get_dimensions(geom)
        if dim == 0:
            out.append(shapely.buffer(geom, POINT_RADIUS_M, quad_segs=_QUAD_SEGMENTS))
        elif dim == 1:
            out.append(shapely.buffer(geom, LINE_HALF_WIDTH_M, quad_segs=_QUAD_SEGMENTS))
        else:
            # make_valid may return a collection holding slivers of lines: keep the areas
            out.append(shapely.union_all(polygon_parts(shapely.make_valid(geom))))
    return out


def polygon_parts(geometry: BaseGeometry) -> list[Polygon]:
    """The non-empty polygons of ``geometry`` (a polygon, or any collection)."""
    if isinstance(geometry, Polygon):
        return [geometry] if not geometry.is_empty else []
    return [p for g in getattr(geometry, "geoms", []) for p in polygon_parts(g)]


def _polygonal(geometry: BaseGeometry) -> Polygon | MultiPolygon | None:
    parts = polygon_parts(geometry)
    if not parts:
        return None
    return parts[0] if len(parts) == 1 else MultiPolygon(parts)


def _bounded(sources: np.ndarray, label: str) -> list[Polygon]:
    """The united hazards, grown and simplified within the bounds."""
    if not len(sources):
        return []
    united = shapely.union_all(sources)
    tolerance = SIMPLIFY_M
    while True:
        simple = shapely.simplify(shapely.buffer(united, tolerance, quad_segs=_QUAD_SEGMENTS),
                                  tolerance, preserve_topology=True)
        polygons = [shapely.orient_polygons(p) for p in polygon_parts(shapely.make_valid(simple))]
        vertices = sum(shapely.get_num_coordinates(p) for p in polygons)
        if len(polygons) <= MAX_POLYGONS and vertices <= MAX_VERTICES:
            return polygons
        tolerance *= 2.0
        if tolerance > MAX_SIMPLIFY_M:
            raise ConfigError(label, f"the hazards make {len(polygons)} polygons with "
                              f"{vertices} vertices even simplified by {tolerance / 2:g} m "
                              f"(at most {MAX_POLYGONS} and {MAX_VERTICES}): give a "
                              "narrower chart.corridor_m")


def _named(polygons: list[Polygon], sources: np.ndarray, classes: list[str],
           depths: np.ndarray, label: str) -> tuple[Obstacle, ...]:
    """One obstacle per polygon: land if it holds land, a pier if it holds a shoreline
    construction or a fixed structure, else a shoal as deep as the shallowest depth it
    holds (0 for an unknown or drying depth)."""
    tree = shapely.STRtree(sources) if len(sources) else None
    out = []
    for index, polygon in enumerate(polygons, start=1):
        held = ([] if tree is None else
                [int(i) for i in tree.query(polygon, predicate="intersects")])
        names = sorted({classes[i] for i in held})
        if any(classes[i] in LAND_CLASSES for i in held):
            kind, depth = ObstacleKind.LAND, None
        elif any(classes[i] in STRUCTURE_CLASSES + FIXED_CLASSES for i in held):
            kind, depth = ObstacleKind.PIER, None
        else:
            values = depths[held] if held else np.array([np.nan])
            known = values[np.isfinite(values)]
            shallowest = 0.0 if len(known) < len(values) else float(known.min())
            kind, depth = ObstacleKind.SHOAL, max(0.0, shallowest)
        what = "+".join(names) or "hazard"
        depth_text = f" {depth:g} m" if depth is not None else ""
        out.append(Obstacle(f"{label} {index} ({what}{depth_text})", kind, polygon, depth))
    return tuple(out)
