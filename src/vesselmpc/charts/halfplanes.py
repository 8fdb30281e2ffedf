"""Obstacle constraint data for the NMPC: half-planes per horizon stage and slot.

For each stage ``k`` of the predicted own path ``p_0 .. p_N`` and a fixed number ``K``
of slots, :func:`fill_slots` returns unit normals ``n`` and offsets ``c`` such that
``n . p >= c`` keeps ``p`` off the buffered hazards. The half-planes of a stage bound
a convex region of free water around a seed, the predicted segment
``[p_k, p_{k+1}]`` (``p_N`` alone for the last stage), built greedily as the safe
flight corridors of Liu et al. (2017, IEEE RA-L 2(3), "Planning dynamically feasible
trajectories for quadrotors using safe flight corridors in 3-D complex environments"):

1. the nearest point ``q`` of the (remaining) buffered boundary to the seed, with
   ``s`` the nearest seed point, gives ``n = (s - q) / |s - q|``, ``c = n . q``: the
   plane through ``q`` tangent to the obstacle-free disc around ``s``. The whole seed
   lies on the free side;
2. every boundary piece behind that plane is cut away (no point satisfying the plane
   lies there), the piece in front is kept;
3. repeat until the slots are full or nothing within ``reach_m`` is left.

When nothing is left the region (within the reach) holds no hazard: its boundary
has no piece inside the region and the region, convex, contains the seed, which is
in water. With every slot used the pieces left are all farther from the seed than
the last plane. Non-convex coasts are handled (each plane only cuts what is behind
it). Special cases:

- a seed segment that crosses the boundary (the predicted path runs through a
  hazard) falls back to the point ``p_k``;
- ``p_k`` inside a buffered hazard: the first slot is the escape plane through the
  nearest boundary point, ``n`` pointing from ``p_k`` towards it (outward), so the
  row is violated by the penetration depth and its gradient points the shortest way
  out; the other slots hold the other hazards.

Cost: an STRtree query for the segments whose boxes lie within reach of each seed's
box, less those whose box gap to the seed's box exceeds the reach (a lower bound of
the distance), then, per stage, ``K`` passes over its pieces in compiled code
(:mod:`vesselmpc.charts.regions`). It grows with what lies around the path, not with
the size of the chart (``vesselmpc bench --suite charts``); the planes are
bit-identical to those of the plain NumPy version (``tests/charts/
test_slot_fill_fast.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
import shapely
import shapely.ops

from vesselmpc.charts.field import SEG_COLUMNS, ObstacleField
from vesselmpc.errors import ConfigError

TOLERANCE_M = 1e-6
"""Boundary pieces closer than this behind a plane count as cut away (m)."""


class HalfPlaneField(IntEnum):
    """Order of one slot's values in the NMPC's stage parameters (:meth:`ObstacleSlots.
    as_parameters`)."""

    NORMAL_NORTH = 0
    NORMAL_EAST = 1
    OFFSET = 2  # c, m
    ACTIVE = 3  # 1 on, 0 off


N_HALF_PLANE_FIELDS = len(HalfPlaneField)


@dataclass(frozen=True)
class ObstacleSlots:
    """Half-plane constraint data for ``S = N + 1`` stages and ``K`` slots.

    Attributes:
        normal: ``(S, K, 2)`` unit normals ``[north, east]``; zero in inactive slots.
        offset: ``(S, K)`` offsets ``c`` (m): the stage is safe when ``n . p >= c``.
        active: ``(S, K)`` whether the slot carries a constraint.
        distance: ``(S, K)`` seed-to-boundary distance of the plane (m), negative for
            an escape plane (seed inside a buffered hazard); ``inf`` when inactive.
        part: ``(S, K)`` index of the buffered part in ``ObstacleField.parts``, -1
            when inactive.
    """

    normal: np.ndarray
    offset: np.ndarray
    active: np.ndarray
    distance: np.ndarray
    part: np.ndarray

    @property
    def stages(self) -> int:
        return int(self.offset.shape[0])

    @property
    def slots(self) -> int:
        return int(self.offset.shape[1])

    def as_parameters(self) -> np.ndarray:
        """``(S, K * 4)``: per stage, the slots one after the other, each ordered by
        :class:`HalfPlaneField` (what the planning layer writes into the stage
        parameters)."""
        out = np.zeros((self.stages, self.slots, N_HALF_PLANE_FIELDS))
        out[..., HalfPlaneField.NORMAL_NORTH] = self.normal[..., 0]
        out[..., HalfPlaneField.NORMAL_EAST] = self.normal[..., 1]
        out[..., HalfPlaneField.OFFSET] = self.offset
        out[..., HalfPlaneField.ACTIVE] = self.active
        return out.reshape(self.stages, self.slots * N_HALF_PLANE_FIELDS)

    def margins(self, positions: np.ndarray) -> np.ndarray:
        """``(S, K)`` values ``n . p_k - c`` at positions ``(S, 2)`` (m); ``inf`` inactive."""
        value = np.einsum("skj,sj->sk", self.normal, np.asarray(positions, dtype=float)) \
            - self.offset
        return np.where(self.active, value, np.inf)


def fill_slots(field: ObstacleField, positions: np.ndarray, slots: int,
               reach_m: float) -> ObstacleSlots:
    """Half-planes for the predicted own positions ``(N + 1, 2)`` ``[north, east]`` m.

    Args:
        field: the buffered hazards.
        positions: predicted own positions at the shooting nodes.
        slots: ``K``, the number of half-planes per stage.
        reach_m: only boundary within this distance of a stage's seed counts (m).
    """
    p = np.asarray(positions, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0 or not np.all(np.isfinite(p)):
        raise ConfigError("positions", f"must be a finite (N + 1, 2) array, got shape "
                          f"{p.shape}")
    if slots < 0:
        raise ConfigError("slots", f"must be >= 0, got {slots}")
    if not reach_m > 0.0:
        raise ConfigError("reach_m", f"must be > 0, got {reach_m}")
    n_stage = len(p)
    out = ObstacleSlots(np.zeros((n_stage, slots, 2)), np.zeros((n_stage, slots)),
                        np.zeros((n_stage, slots), dtype=bool),
                        np.full((n_stage, slots), np.inf),
                        np.full((n_stage, slots), -1, dtype=int))
    if slots == 0:
        return out
    s0 = p
    s1 = np.vstack([p[1:], p[-1:]])
    inside = field.part_containing(s0)
    candidates = field.segments_in_box(np.minimum(s0, s1).min(axis=0) - reach_m,
                                       np.maximum(s0, s1).max(axis=0) + reach_m)
    if candidates.size:
        # a seed segment ending inside a hazard falls back to its start
        is_inside = inside >= 0
        point_seed = np.append(is_inside[1:], is_inside[-1]) | is_inside
        seeds = np.column_stack([s0, np.where(point_seed[:, None], s0, s1)])
        # Numba on first use only: the OCP imports this module for its layout
        from vesselmpc.charts.regions import greedy_planes
        greedy_planes(seeds, inside, candidates, field.seg_table,
                      field.seg_part, slots, float(reach_m), _SPARE_M, TOLERANCE_M,
                      out.normal, out.offset, out.active, out.distance, out.part)
    _deep_escapes(out, field, inside, s0)
    return out


def load_kernel() -> None:
    """Load the compiled greedy pass now (from Numba's disk cache, or compile it: about
    a second after an install), so that the first control step with a chart does not
    pay for it; :class:`~vesselmpc.planning.chart_slots.ChartSlots` calls this."""
    from vesselmpc.charts.regions import greedy_planes
    out = ObstacleSlots(np.zeros((1, 1, 2)), np.zeros((1, 1)), np.zeros((1, 1), dtype=bool),
                        np.full((1, 1), np.inf), np.full((1, 1), -1, dtype=int))
    greedy_planes(np.zeros((1, 4)), np.full(1, -1, dtype=int), np.zeros(1, dtype=np.int64),
                  np.zeros((SEG_COLUMNS, 1)), np.zeros(1, dtype=int), 1, 1.0, _SPARE_M, TOLERANCE_M,
                  out.normal, out.offset, out.active, out.distance, out.part)


def _deep_escapes(out: ObstacleSlots, field: ObstacleField, inside: np.ndarray,
                  s0: np.ndarray) -> None:
    """Slot 0 of a stage inside a hazard is its escape plane; when the boundary lies
    beyond the reach, the greedy pass found none: put it there."""
    for k in np.flatnonzero((inside >= 0) & ~out.active[:, 0]):
        n, c, depth = _escape_plane(field, int(inside[k]), s0[k])
        out.normal[k, 0], out.offset[k, 0], out.active[k, 0] = n, c, True
        out.distance[k, 0], out.part[k, 0] = -depth, inside[k]


def _escape_plane(field: ObstacleField, part: int,
                  point: np.ndarray) -> tuple[np.ndarray, float, float]:
    """The plane through the nearest boundary point of ``part`` to ``point`` (inside it),
    its normal pointing out, and the depth (m)."""
    boundary = field.parts[part].boundary
    q = shapely.ops.nearest_points(boundary, shapely.points(point))[0]
    v = np.array([q.x, q.y]) - point
    depth = float(np.hypot(v[0], v[1]))
    n = v / depth if depth > TOLERANCE_M else np.array([1.0, 0.0])
    return n, float(n @ np.array([q.x, q.y])), depth


_SPARE_M = 1.0
"""Spare on the box-gap prefilter (m): rounding must not leave out a piece the exact
distance test would take."""
