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
the distance), then ``K`` passes over those (stage, segment) pairs for all stages at
once (grouped by stage). The first pass computes the exact nearest points only for
the pairs whose box gap is within the least seed-start-to-piece-end distance of
their stage (the others can be neither nearest nor tied), and the rest only for the
pieces the first plane leaves (about 40 % in an archipelago). It grows with what lies
around the path, not with the size of the chart (``bench/bench_charts.py``); the
planes are bit-identical to those of the plain version (``tests/charts/
test_slot_fill_fast.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
import shapely
import shapely.ops

from vesselmpc.charts.field import ObstacleField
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
    is_inside = inside >= 0
    pairs = _Pairs.near(field, s0, s1, reach_m)
    if pairs.size == 0:
        _deep_escapes(out, field, inside, s0)
        return out
    # a seed segment through the boundary (or ending inside) falls back to its start
    point_seed = np.append(is_inside[1:], is_inside[-1]) | is_inside
    pairs.collapse_seeds(point_seed)
    # a piece that crosses its seed lies within half the seed's length of a seed end
    # (the pairs whose box gap allows that, then their distance)
    half = 0.5 * np.hypot(pairs.sx1 - pairs.sx0, pairs.sy1 - pairs.sy0)
    near = np.flatnonzero(pairs.gap2 <= (half + (TOLERANCE_M + _SPARE_M)) ** 2)
    near = near[pairs.closest(near)[0] <= half[near] + TOLERANCE_M]
    crossing = near[_segments_cross(pairs.sx0[near], pairs.sy0[near], pairs.sx1[near],
                                    pairs.sy1[near], pairs.ax[near], pairs.ay[near],
                                    pairs.bx[near], pairs.by[near])]
    if crossing.size:
        pairs.collapse_seeds(np.bincount(pairs.stage[crossing], minlength=n_stage) > 0)
    for j in range(slots):
        if pairs.size == 0:
            break
        stage = pairs.stage
        allowed = None
        if is_inside.any():
            own = pairs.part == inside[stage]
            allowed = np.where(is_inside[stage], own if j == 0 else ~own, True)
        if j == 0:
            # the nearest points only for the pairs that could be their stage's
            # nearest (the others, and what the cut leaves, come after the cut)
            d, qx, qy, sx, sy, best = pairs.first_nearest(allowed, reach_m, n_stage)
        else:
            d, qx, qy, sx, sy = pairs.d, pairs.qx, pairs.qy, pairs.sx, pairs.sy
            if allowed is not None:
                d = np.where(allowed, d, np.inf)
            d = np.where(d <= reach_m, d, np.inf)
            best = _first_minimum(d, stage, n_stage)
        active = best >= 0
        b = best[active]
        rows = np.flatnonzero(active)
        escape = is_inside[rows] & (j == 0)
        vx = np.where(escape, qx[b] - sx[b], sx[b] - qx[b])
        vy = np.where(escape, qy[b] - sy[b], sy[b] - qy[b])
        norm = np.hypot(vx, vy)
        degenerate = norm < TOLERANCE_M
        safe = np.where(degenerate, 1.0, norm)
        plane_n = np.zeros((n_stage, 2))
        plane_c = np.full(n_stage, -1.0)  # n = 0, c = -1: stages without a plane cut nothing
        plane_n[rows, 0] = np.where(degenerate, pairs.nx[b], vx / safe)
        plane_n[rows, 1] = np.where(degenerate, pairs.ny[b], vy / safe)
        plane_c[rows] = plane_n[rows, 0] * qx[b] + plane_n[rows, 1] * qy[b]
        out.distance[rows, j] = np.where(escape, -d[b], d[b])
        out.part[rows, j] = pairs.part[b]
        if rows.size == 0 and j > 0:
            break
        out.normal[rows, j] = plane_n[rows]
        out.offset[rows, j] = plane_c[rows]
        out.active[rows, j] = True
        # cut away what lies behind the plane, keep the piece in front
        pairs.cut(plane_n[stage, 0], plane_n[stage, 1], plane_c[stage])
        if j == 0:
            pairs.all_nearest(reach_m)
    _deep_escapes(out, field, inside, s0)
    return out


def _deep_escapes(out: ObstacleSlots, field: ObstacleField, inside: np.ndarray,
                  s0: np.ndarray) -> None:
    """Slot 0 of a stage inside a hazard is its escape plane; when the boundary lies
    beyond the reach, the loop found none: put it there."""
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


def _first_minimum(d: np.ndarray, stage: np.ndarray, n_stage: int) -> np.ndarray:
    """Per stage, the index of its first finite minimum of ``d``; -1 when none.
    ``stage`` is sorted (the pairs are grouped by stage, :class:`_Pairs`)."""
    best = np.full(n_stage, -1, dtype=int)
    if d.size == 0:
        return best
    starts = np.flatnonzero(np.concatenate(([True], stage[1:] != stage[:-1])))
    lowest = np.repeat(np.minimum.reduceat(d, starts), np.diff(np.append(starts, d.size)))
    hit = np.flatnonzero((d == lowest) & np.isfinite(d))
    if hit.size:
        hit_stage = stage[hit]
        first = np.concatenate(([True], hit_stage[1:] != hit_stage[:-1]))
        best[hit_stage[first]] = hit[first]
    return best


_SPARE_M = 1.0
"""Spare on the bounds that pick pairs before their exact distance (m): rounding
must not leave out a pair the exact test would take."""


class _Pairs:
    """(stage, boundary piece) pairs within reach, as flat component arrays grouped by
    stage (in the spatial query's order within a stage), with the nearest points of
    seed and piece (``d, qx, qy, sx, sy``), computed once the first plane has cut
    most pieces away and then only for the pieces a cut shortened."""

    _GEOMETRY = ("sx0", "sy0", "sx1", "sy1", "ax", "ay", "bx", "by", "nx", "ny", "part")
    _NEAREST = ("d", "qx", "qy", "sx", "sy")

    def __init__(self, stage: np.ndarray, geometry: tuple[np.ndarray, ...],
                 gap2: np.ndarray) -> None:
        self.stage = stage
        (self.sx0, self.sy0, self.sx1, self.sy1, self.ax, self.ay, self.bx, self.by,
         self.nx, self.ny, self.part) = geometry
        # squared gap between the boxes of the seed as queried and of the piece, m^2:
        # a lower bound of d^2 until the first cut (a collapsed seed lies in its box)
        self.gap2 = gap2
        self.d = self.qx = self.qy = self.sx = self.sy = np.zeros(0)
        self._nearest = False  # d ... sy hold the nearest points of every pair

    @property
    def size(self) -> int:
        return len(self.stage)

    @classmethod
    def near(cls, field: ObstacleField, s0: np.ndarray, s1: np.ndarray,
             reach: float) -> _Pairs:
        """Pairs whose segment's box meets the seed's box grown by ``reach``, less
        those whose boxes lie farther apart than the reach: the gap between the boxes
        is a lower bound of the distance, so none of them could be kept."""
        low, high = np.minimum(s0, s1), np.maximum(s0, s1)
        stage, seg = field.segments_in_boxes(low - reach, high + reach)
        table = field.seg_table
        min_x, min_y, max_x, max_y = (table[i][seg] for i in range(7, 11))
        gap_x = np.maximum(np.maximum(low[stage, 0] - max_x, min_x - high[stage, 0]), 0.0)
        gap_y = np.maximum(np.maximum(low[stage, 1] - max_y, min_y - high[stage, 1]), 0.0)
        gap2 = gap_x * gap_x + gap_y * gap_y
        within = np.flatnonzero(gap2 <= (reach + _SPARE_M) ** 2)
        stage, seg, gap2 = stage[within], seg[within], gap2[within]
        if stage.size > 1 and np.any(stage[1:] < stage[:-1]):
            order = np.argsort(stage, kind="stable")
            stage, seg, gap2 = stage[order], seg[order], gap2[order]
        return cls(stage, (s0[stage, 0], s0[stage, 1], s1[stage, 0], s1[stage, 1],
                           *(table[i][seg] for i in range(6)), field.seg_part[seg]), gap2)

    def collapse_seeds(self, point_seed: np.ndarray) -> None:
        """Seeds of the flagged stages become their start point (before the nearest
        points are computed)."""
        flag = point_seed[self.stage]
        self.sx1 = np.where(flag, self.sx0, self.sx1)
        self.sy1 = np.where(flag, self.sy0, self.sy1)

    def first_nearest(self, allowed: np.ndarray | None, reach: float,
                      n_stage: int) -> tuple[np.ndarray, ...]:
        """For the first plane: per stage, the first pair (in order) at the least
        distance within ``reach`` among the ``allowed`` ones, and ``(d, qx, qy, sx,
        sy)`` over all pairs, exact where they can matter (the pairs that could be
        nearest: box gap within the least distance from the seed's start to a piece
        end; inf elsewhere).

        A pair left out has a box gap, so a distance, more than the spare beyond a
        distance some pair of its stage reaches: it is neither the nearest nor tied
        with it, so the choice is that of the exact distances of all pairs."""
        dax, day, dbx, dby = self.ax - self.sx0, self.ay - self.sy0, \
            self.bx - self.sx0, self.by - self.sy0
        upper2 = np.minimum(dax * dax + day * day, dbx * dbx + dby * dby)
        if allowed is not None:
            upper2 = np.where(allowed, upper2, np.inf)
        lowest = np.full(n_stage, np.inf)
        starts = np.flatnonzero(np.concatenate(([True], self.stage[1:] != self.stage[:-1])))
        lowest[self.stage[starts]] = np.minimum.reduceat(upper2, starts)
        bound = np.minimum(np.sqrt(lowest), reach) + _SPARE_M
        rows = np.flatnonzero(self.gap2 <= (bound * bound)[self.stage])
        if allowed is not None:
            rows = rows[allowed[rows]]
        near = self.closest(rows)
        d = np.full(self.size, np.inf)
        d[rows] = np.where(near[0] <= reach, near[0], np.inf)
        nearest = [d]
        for value in near[1:]:
            full = np.zeros(self.size)
            full[rows] = value
            nearest.append(full)
        return (*nearest, _first_minimum(d, self.stage, n_stage))

    def all_nearest(self, reach: float) -> None:
        """The nearest points of every pair left, then the pairs beyond ``reach``
        dropped (a cut only shortens a piece: they never come within it)."""
        self.d, self.qx, self.qy, self.sx, self.sy = self.closest(slice(None))
        self._nearest = True
        self.gap2 = np.zeros(0)  # no longer a bound, and not needed
        self.keep(self.d <= reach)

    def keep(self, mask: np.ndarray) -> None:
        """Drop the pairs where ``mask`` is false."""
        self.stage = self.stage[mask]
        for name in self._GEOMETRY:
            setattr(self, name, getattr(self, name)[mask])
        if self._nearest:
            for name in self._NEAREST:
                setattr(self, name, getattr(self, name)[mask])
        else:
            self.gap2 = self.gap2[mask]

    def closest(self, rows: slice | np.ndarray) -> tuple[np.ndarray, ...]:
        """Distance seed to piece (pieces do not cross seeds), the nearest point on the
        piece ``(qx, qy)`` and on the seed ``(sx, sy)``, for the pairs ``rows``."""
        ax, ay, bx, by = self.ax[rows], self.ay[rows], self.bx[rows], self.by[rows]
        sx0, sy0 = self.sx0[rows], self.sy0[rows]
        sx1, sy1 = self.sx1[rows], self.sy1[rows]
        # seed start / end to the piece
        q0x, q0y, d0 = _point_segment(sx0, sy0, ax, ay, bx, by)
        q1x, q1y, d1 = _point_segment(sx1, sy1, ax, ay, bx, by)
        # piece start / end to the seed
        r0x, r0y, e0 = _point_segment(ax, ay, sx0, sy0, sx1, sy1)
        r1x, r1y, e1 = _point_segment(bx, by, sx0, sy0, sx1, sy1)
        use1 = d1 < d0
        d = np.where(use1, d1, d0)
        qx, qy = np.where(use1, q1x, q0x), np.where(use1, q1y, q0y)
        sx, sy = np.where(use1, sx1, sx0), np.where(use1, sy1, sy0)
        use_a = e0 < d
        d = np.where(use_a, e0, d)
        qx, qy = np.where(use_a, ax, qx), np.where(use_a, ay, qy)
        sx, sy = np.where(use_a, r0x, sx), np.where(use_a, r0y, sy)
        use_b = e1 < d
        d = np.where(use_b, e1, d)
        qx, qy = np.where(use_b, bx, qx), np.where(use_b, by, qy)
        sx, sy = np.where(use_b, r1x, sx), np.where(use_b, r1y, sy)
        return np.sqrt(d), qx, qy, sx, sy

    def cut(self, nx: np.ndarray, ny: np.ndarray, c: np.ndarray) -> None:
        """Remove what lies behind each pair's plane ``n . x >= c``, drop dead pairs,
        update the nearest points of the shortened pieces (when they are kept)."""
        fa = nx * self.ax + ny * self.ay - c
        fb = nx * self.bx + ny * self.by - c
        alive = (fa > TOLERANCE_M) | (fb > TOLERANCE_M)
        self.keep(alive)
        fa, fb = fa[alive], fb[alive]
        move_a, move_b = fa < 0.0, fb < 0.0
        moved = np.flatnonzero(move_a | move_b)
        if moved.size == 0:
            return
        fa, fb, move_a, move_b = fa[moved], fb[moved], move_a[moved], move_b[moved]
        ax, ay, bx, by = self.ax[moved], self.ay[moved], self.bx[moved], self.by[moved]
        t = fa / (fa - fb)  # the piece changes sign, so fa != fb
        cx, cy = ax + t * (bx - ax), ay + t * (by - ay)
        self.ax[moved], self.ay[moved] = np.where(move_a, cx, ax), np.where(move_a, cy, ay)
        self.bx[moved], self.by[moved] = np.where(move_b, cx, bx), np.where(move_b, cy, by)
        if self._nearest:
            fresh = self.closest(moved)
            for name, value in zip(self._NEAREST, fresh, strict=True):
                getattr(self, name)[moved] = value


def _point_segment(px: np.ndarray, py: np.ndarray, ax: np.ndarray, ay: np.ndarray,
                   bx: np.ndarray, by: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nearest point of segments ``a-b`` to points ``p`` and the SQUARED distance."""
    dx, dy = bx - ax, by - ay
    length_sq = dx * dx + dy * dy
    t = ((px - ax) * dx + (py - ay) * dy) / np.where(length_sq > 0.0, length_sq, 1.0)
    t = np.minimum(np.maximum(t, 0.0), 1.0)
    qx, qy = ax + t * dx, ay + t * dy
    return qx, qy, (px - qx) ** 2 + (py - qy) ** 2


def _cross(ox: np.ndarray, oy: np.ndarray, ax: np.ndarray, ay: np.ndarray, bx: np.ndarray,
           by: np.ndarray) -> np.ndarray:
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


def _segments_cross(px: np.ndarray, py: np.ndarray, qx: np.ndarray, qy: np.ndarray,
                    ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray) -> np.ndarray:
    """Whether segments ``p-q`` and ``a-b`` intersect, touching included."""
    d1, d2 = _cross(ax, ay, bx, by, px, py), _cross(ax, ay, bx, by, qx, qy)
    d3, d4 = _cross(px, py, qx, qy, ax, ay), _cross(px, py, qx, qy, bx, by)
    proper = (d1 * d2 <= 0.0) & (d3 * d4 <= 0.0)
    # collinear pieces: overlapping bounding boxes
    collinear = (d1 == 0.0) & (d2 == 0.0)
    overlap = ((np.minimum(px, qx) <= np.maximum(ax, bx))
               & (np.minimum(ax, bx) <= np.maximum(px, qx))
               & (np.minimum(py, qy) <= np.maximum(ay, by))
               & (np.minimum(ay, by) <= np.maximum(py, qy)))
    return np.where(collinear, overlap, proper)
