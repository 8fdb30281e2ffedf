"""The hazards of a chart for one ship, indexed for queries along a predicted path.

:class:`ObstacleField` is built once per scenario (draught, under-keel clearance and
safety distance fixed): the hazards as charted (for clearance and grounding), and
their union buffered by the safety distance (for the NMPC's half-planes) cut into
boundary segments with outward normals. Both have an STRtree, so a query costs what
the area around the path holds, not what the chart holds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

from vesselmpc.charts.chart import Chart
from vesselmpc.charts.obstacle import Obstacle
from vesselmpc.errors import ConfigError

BUFFER_QUAD_SEGMENTS = 8
"""Segments per quarter circle of a buffered corner. The chords lie inside the true
offset curve by at most ``d (1 - cos(pi/32))``: 0.5 % of the safety distance."""


@dataclass(frozen=True)
class Clearance:
    """Distance from a geometry to the nearest hazard (0 when they touch or overlap)."""

    distance_m: float
    obstacle: str  # name of the nearest hazard
    own_point: tuple[float, float]  # nearest point on the geometry, [north, east] m
    obstacle_point: tuple[float, float]  # nearest point on the hazard


SEG_COLUMNS = 11
"""Rows of :attr:`ObstacleField.seg_table`."""


class ObstacleField:
    """Hazards for a ship of a given draught, and their buffered boundary segments.

    Args:
        chart: the chart.
        draught_m: own ship's draught (m).
        under_keel_clearance_m: depth a shoal must exceed beyond the draught (m).
        safety_distance_m: the hazards grown by this (m) give the NMPC's constraints.
    """

    def __init__(self, chart: Chart, draught_m: float, under_keel_clearance_m: float = 0.0,
                 safety_distance_m: float = 0.0) -> None:
        for name, value in (("draught_m", draught_m),
                            ("under_keel_clearance_m", under_keel_clearance_m),
                            ("safety_distance_m", safety_distance_m)):
            if not np.isfinite(value) or value < 0.0:
                raise ConfigError(name, f"must be a finite number >= 0, got {value!r}")
        self.chart = chart
        self.draught_m = draught_m
        self.under_keel_clearance_m = under_keel_clearance_m
        self.safety_distance_m = safety_distance_m
        self.hazards: tuple[Obstacle, ...] = chart.hazards(draught_m, under_keel_clearance_m)
        self._hazard_geoms = np.array([o.polygon for o in self.hazards], dtype=object)
        self._hazard_tree = shapely.STRtree(self._hazard_geoms)
        parts, part_names = _buffered_parts(self.hazards, safety_distance_m)
        self.parts: tuple[Polygon, ...] = parts
        """Buffered hazards, united: disjoint polygons (holes are water)."""
        self.part_names: tuple[str, ...] = part_names
        for part in self.parts:
            shapely.prepare(part)
        self._part_tree = shapely.STRtree(np.array(self.parts, dtype=object))
        start, end, normal, owner = _boundary_segments(self.parts)
        self.seg_start, self.seg_end = start, end
        self.seg_normal = normal  # outward (into the water), unit
        self.seg_part = owner
        # one contiguous row per component for the slot fill's gathers: start, end,
        # outward normal, part, and the bounding box
        self.seg_table = np.ascontiguousarray(np.vstack(
            [start.T, end.T, normal.T, owner[None].astype(float), np.minimum(start, end).T,
             np.maximum(start, end).T])) if len(start) else np.zeros((SEG_COLUMNS, 0))
        """``(SEG_COLUMNS, S)``: ``ax, ay, bx, by, nx, ny, part, min x, min y, max x,
        max y`` of every buffered segment (``x`` north, ``y`` east, m)."""
        self._seg_tree = shapely.STRtree(shapely.linestrings(
            np.stack([start, end], axis=1)) if len(start) else np.array([], dtype=object))

    # -- queries -----------------------------------------------------------------------
    def near(self, path: Sequence[Sequence[float]] | np.ndarray,
             reach_m: float) -> tuple[Obstacle, ...]:
        """The hazards within ``reach_m`` of the polyline ``path`` (``[north, east]`` m)."""
        geom = _path_geometry(np.asarray(path, dtype=float))
        hits = self._hazard_tree.query(geom, predicate="dwithin", distance=reach_m)
        return tuple(self.hazards[i] for i in sorted(int(i) for i in hits))

    def meeting(self, geometry: BaseGeometry, within_m: float = 0.0) -> list[int]:
        """Indices into :attr:`hazards` of those ``geometry`` intersects, or comes within
        ``within_m`` m of."""
        if not self.hazards:
            return []
        if within_m > 0.0:
            hits = self._hazard_tree.query(geometry, predicate="dwithin", distance=within_m)
        else:
            hits = self._hazard_tree.query(geometry, predicate="intersects")
        return sorted(int(i) for i in hits)

    def clearance(self, geometry: BaseGeometry) -> Clearance | None:
        """Nearest hazard to ``geometry`` (e.g. a hull polygon); ``None`` without hazards."""
        if not self.hazards:
            return None
        index, distance = self._hazard_tree.query_nearest(geometry, return_distance=True,
                                                          all_matches=False)
        obstacle = self.hazards[int(index[0])]
        own, other = shapely.ops.nearest_points(geometry, obstacle.polygon)
        return Clearance(float(distance[0]), obstacle.name, (own.x, own.y), (other.x, other.y))

    def clearances(self, geometries: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised: distance (m) from each geometry to its nearest hazard, and that
        hazard's index in :attr:`hazards`. ``inf`` and -1 without hazards."""
        count = len(geometries)
        if not self.hazards:
            return np.full(count, np.inf), np.full(count, -1, dtype=int)
        pairs, distance = self._hazard_tree.query_nearest(geometries, return_distance=True,
                                                          all_matches=False)
        out = np.full(count, np.inf)
        which = np.full(count, -1, dtype=int)
        out[pairs[0]] = distance
        which[pairs[0]] = pairs[1]
        return out, which

    def intersecting(self, geometries: np.ndarray) -> np.ndarray:
        """``(2, n)`` index pairs (geometry, hazard) that intersect."""
        if not self.hazards:
            return np.zeros((2, 0), dtype=int)
        return self._hazard_tree.query(geometries, predicate="intersects")

    def segments_in_boxes(self, low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray,
                                                                          np.ndarray]:
        """``(box, segment)`` index arrays of the buffered segments whose bounding boxes
        meet the boxes ``[low_i, high_i]`` (``(n, 2)`` arrays, ``[north, east]`` m)."""
        if len(self.seg_start) == 0:
            empty = np.zeros(0, dtype=int)
            return empty, empty
        boxes = shapely.box(low[:, 0], low[:, 1], high[:, 0], high[:, 1])
        pairs = self._seg_tree.query(boxes)
        return pairs[0], pairs[1]

    def segments_in_box(self, low: np.ndarray, high: np.ndarray) -> np.ndarray:
        """Indices of the buffered segments whose bounding boxes meet the box
        ``[low, high]`` (``[north, east]`` m)."""
        if len(self.seg_start) == 0:
            return np.zeros(0, dtype=np.int64)
        return np.asarray(self._seg_tree.query(shapely.box(low[0], low[1], high[0],
                                                           high[1])), dtype=np.int64)

    def part_containing(self, points: np.ndarray) -> np.ndarray:
        """Index of the buffered part holding each point (``(n, 2)`` m), -1 in water."""
        out = np.full(len(points), -1, dtype=int)
        if not self.parts or len(points) == 0:
            return out
        pairs = self._part_tree.query(shapely.points(points), predicate="intersects")
        out[pairs[0]] = pairs[1]
        return out


def _path_geometry(path: np.ndarray) -> BaseGeometry:
    if path.ndim != 2 or path.shape[1] != 2 or len(path) == 0:
        raise ConfigError("path", f"must be an (n, 2) array of [north, east] m, got shape "
                          f"{path.shape}")
    if not np.all(np.isfinite(path)):
        raise ConfigError("path", "has non-finite positions")
    if len(path) == 1 or np.allclose(path, path[0]):
        return shapely.points(path[0])
    return shapely.linestrings(path)


def _buffered_parts(hazards: Sequence[Obstacle],
                    distance: float) -> tuple[tuple[Polygon, ...], tuple[str, ...]]:
    """The grown hazards, united where they meet, and the names of what each part holds.

    Only the clusters of hazards that meet are united (connected components of the
    "intersects" graph): one union of a whole large chart costs far more.
    """
    if not hazards:
        return (), ()
    charted = np.array([o.polygon for o in hazards], dtype=object)
    grown = (shapely.buffer(charted, distance, quad_segs=BUFFER_QUAD_SEGMENTS)
             if distance > 0 else charted)
    pairs = shapely.STRtree(grown).query(grown, predicate="intersects")
    count = len(grown)
    graph = coo_matrix((np.ones(pairs.shape[1]), (pairs[0], pairs[1])), shape=(count, count))
    n_clusters, label = connected_components(graph, directed=False)
    parts: list[Polygon] = []
    names: list[str] = []
    for cluster in range(n_clusters):
        members = np.flatnonzero(label == cluster)
        union = grown[members[0]] if len(members) == 1 else unary_union(list(grown[members]))
        name = " + ".join(hazards[int(i)].name for i in members)
        for polygon in (union.geoms if isinstance(union, MultiPolygon) else [union]):
            parts.append(shapely.orient_polygons(polygon, exterior_cw=False))
            names.append(name)
    return tuple(parts), tuple(names)


def _boundary_segments(parts: Sequence[Polygon]) -> tuple[np.ndarray, np.ndarray,
                                                          np.ndarray, np.ndarray]:
    starts, ends, owners = [], [], []
    for index, part in enumerate(parts):
        for ring in [part.exterior, *part.interiors]:
            xy = np.asarray(ring.coords, dtype=float)
            starts.append(xy[:-1])
            ends.append(xy[1:])
            owners.append(np.full(len(xy) - 1, index, dtype=int))
    if not starts:
        empty = np.zeros((0, 2))
        return empty, empty, empty, np.zeros(0, dtype=int)
    start, end = np.concatenate(starts), np.concatenate(ends)
    d = end - start
    length = np.hypot(d[:, 0], d[:, 1])
    keep = length > 0.0
    start, end, d, length = start[keep], end[keep], d[keep], length[keep]
    # exterior counter-clockwise, holes clockwise (in the x, y plane): the material is
    # on the left of every edge, so the right-hand normal (dy, -dx) points into water
    normal = np.column_stack([d[:, 1], -d[:, 0]]) / length[:, None]
    return start, end, normal, np.concatenate(owners)[keep]
