"""The obstacle-slot fill as it was before the fast path (main at f8c5c78), kept
verbatim as the oracle of ``test_fast_slot_fill_gives_the_same_slots``: the fast
:func:`vesselmpc.charts.fill_slots` must write exactly these rows."""

from __future__ import annotations

import numpy as np
import shapely
import shapely.ops

from vesselmpc.charts.field import ObstacleField
from vesselmpc.charts.halfplanes import TOLERANCE_M, ObstacleSlots
from vesselmpc.errors import ConfigError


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
    half = 0.5 * np.hypot(pairs.sx1 - pairs.sx0, pairs.sy1 - pairs.sy0)
    near = np.flatnonzero(pairs.d <= half + TOLERANCE_M)
    crossing = near[_segments_cross(pairs.sx0[near], pairs.sy0[near], pairs.sx1[near],
                                    pairs.sy1[near], pairs.ax[near], pairs.ay[near],
                                    pairs.bx[near], pairs.by[near])]
    if crossing.size:
        pairs.collapse_seeds(np.bincount(pairs.stage[crossing], minlength=n_stage) > 0)
    pairs.keep(pairs.d <= reach_m)
    for j in range(slots):
        if pairs.size == 0:
            break
        d, qx, qy, sx, sy = pairs.d, pairs.qx, pairs.qy, pairs.sx, pairs.sy
        stage = pairs.stage
        if is_inside.any():
            own = pairs.part == inside[stage]
            allowed = np.where(is_inside[stage], own if j == 0 else ~own, True)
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
    """Per stage, the index of its first finite minimum of ``d``; -1 when none."""
    lowest = np.full(n_stage, np.inf)
    np.minimum.at(lowest, stage, d)
    hit = np.flatnonzero((d == lowest[stage]) & np.isfinite(d))
    stages, first = np.unique(stage[hit], return_index=True)
    best = np.full(n_stage, -1, dtype=int)
    best[stages] = hit[first]
    return best


class _Pairs:
    """(stage, boundary piece) pairs within reach, as flat component arrays, with the
    nearest points of seed and piece kept up to date (recomputed only for the pieces a
    cut shortened)."""

    _FIELDS = ("stage", "sx0", "sy0", "sx1", "sy1", "ax", "ay", "bx", "by", "nx", "ny",
               "part", "d", "qx", "qy", "sx", "sy")

    def __init__(self, stage: np.ndarray, seeds: tuple[np.ndarray, ...],
                 ends: tuple[np.ndarray, ...], normal: tuple[np.ndarray, np.ndarray],
                 part: np.ndarray) -> None:
        self.stage = stage
        self.sx0, self.sy0, self.sx1, self.sy1 = seeds
        self.ax, self.ay, self.bx, self.by = ends
        self.nx, self.ny = normal
        self.part = part
        self.d = self.qx = self.qy = self.sx = self.sy = np.zeros(0)

    @property
    def size(self) -> int:
        return len(self.stage)

    @classmethod
    def near(cls, field: ObstacleField, s0: np.ndarray, s1: np.ndarray,
             reach: float) -> _Pairs:
        """Pairs whose segment's box meets the seed's box grown by ``reach``."""
        stage, seg = field.segments_in_boxes(np.minimum(s0, s1) - reach,
                                             np.maximum(s0, s1) + reach)
        start, end, normal = field.seg_start[seg], field.seg_end[seg], field.seg_normal[seg]
        return cls(stage, (s0[stage, 0], s0[stage, 1], s1[stage, 0], s1[stage, 1]),
                   (start[:, 0], start[:, 1], end[:, 0], end[:, 1]),
                   (normal[:, 0], normal[:, 1]), field.seg_part[seg])

    def collapse_seeds(self, point_seed: np.ndarray) -> None:
        """Seeds of the flagged stages become their start point; the nearest points are
        (re)computed for their pairs (for every pair on the first call)."""
        flag = point_seed[self.stage]
        self.sx1 = np.where(flag, self.sx0, self.sx1)
        self.sy1 = np.where(flag, self.sy0, self.sy1)
        if self.d.size != self.size:
            self.d, self.qx, self.qy, self.sx, self.sy = self._closest(slice(None))
            return
        rows = np.flatnonzero(flag)
        for name, value in zip(("d", "qx", "qy", "sx", "sy"), self._closest(rows),
                               strict=True):
            getattr(self, name)[rows] = value

    def keep(self, mask: np.ndarray) -> None:
        """Drop the pairs where ``mask`` is false."""
        for name in self._FIELDS:
            setattr(self, name, getattr(self, name)[mask])

    def _closest(self, rows: slice | np.ndarray) -> tuple[np.ndarray, ...]:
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
        update the nearest points of the shortened pieces."""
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
        fresh = self._closest(moved)
        for name, value in zip(("d", "qx", "qy", "sx", "sy"), fresh, strict=True):
            getattr(self, name)[moved] = value


def _point_segment(px: np.ndarray, py: np.ndarray, ax: np.ndarray, ay: np.ndarray,
                   bx: np.ndarray, by: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nearest point of segments ``a-b`` to points ``p`` and the SQUARED distance."""
    dx, dy = bx - ax, by - ay
    length_sq = dx * dx + dy * dy
    t = ((px - ax) * dx + (py - ay) * dy) / np.where(length_sq > 0.0, length_sq, 1.0)
    t = np.clip(t, 0.0, 1.0)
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
