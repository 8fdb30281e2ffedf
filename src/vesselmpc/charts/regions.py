"""The greedy free-region construction of :func:`~vesselmpc.charts.halfplanes.fill_slots`,
compiled with Numba: per stage, K passes over the boundary pieces within reach.

The arithmetic is written term by term as the NumPy version it replaced (kept as the
oracle in ``tests/charts/halfplanes_reference.py``), in the same order and without
``fastmath``, so the planes are bit-identical to it. What made the NumPy version cost
1.6 ms per step with 100 islands near a 31-stage path was NumPy's per-call overhead
on a few hundred operations over ~3 000 (stage, piece) pairs; compiled, a stage is a
loop over its own pieces (``docs/charts.md``, "Step time with a chart").

The compiled code is cached on disk (``cache=True``, in ``__pycache__`` beside this
file), so only the first process after an install pays the compile (about a second).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _point_segment(px: float, py: float, ax: float, ay: float, bx: float,
                   by: float) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Nearest point of segment ``a-b`` to ``p`` and the SQUARED distance."""
    dx = bx - ax
    dy = by - ay
    length_sq = dx * dx + dy * dy
    t = ((px - ax) * dx + (py - ay) * dy) / (length_sq if length_sq > 0.0 else 1.0)
    t = min(max(t, 0.0), 1.0)
    qx = ax + t * dx
    qy = ay + t * dy
    return qx, qy, (px - qx) ** 2 + (py - qy) ** 2


@njit(cache=True)
def _closest(sx0: float, sy0: float, sx1: float, sy1: float, ax: float, ay: float,
             bx: float, by: float) -> tuple[float, float, float, float, float]:  # pragma: no cover
    """Distance seed to piece, the nearest point on the piece and on the seed (the
    selection order of the NumPy version: seed ends first, then piece ends)."""
    q0x, q0y, d0 = _point_segment(sx0, sy0, ax, ay, bx, by)
    q1x, q1y, d1 = _point_segment(sx1, sy1, ax, ay, bx, by)
    r0x, r0y, e0 = _point_segment(ax, ay, sx0, sy0, sx1, sy1)
    r1x, r1y, e1 = _point_segment(bx, by, sx0, sy0, sx1, sy1)
    if d1 < d0:
        d, qx, qy, sx, sy = d1, q1x, q1y, sx1, sy1
    else:
        d, qx, qy, sx, sy = d0, q0x, q0y, sx0, sy0
    if e0 < d:
        d, qx, qy, sx, sy = e0, ax, ay, r0x, r0y
    if e1 < d:
        d, qx, qy, sx, sy = e1, bx, by, r1x, r1y
    return math.sqrt(d), qx, qy, sx, sy


@njit(cache=True)
def _cross(ox: float, oy: float, ax: float, ay: float, bx: float,
           by: float) -> float:  # pragma: no cover - compiled
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@njit(cache=True)
def _segments_cross(px: float, py: float, qx: float, qy: float, ax: float, ay: float,
                    bx: float, by: float) -> bool:  # pragma: no cover - compiled
    """Whether segments ``p-q`` and ``a-b`` intersect, touching included."""
    d1 = _cross(ax, ay, bx, by, px, py)
    d2 = _cross(ax, ay, bx, by, qx, qy)
    if d1 == 0.0 and d2 == 0.0:  # collinear: overlapping boxes
        return (min(px, qx) <= max(ax, bx) and min(ax, bx) <= max(px, qx)
                and min(py, qy) <= max(ay, by) and min(ay, by) <= max(py, qy))
    d3 = _cross(px, py, qx, qy, ax, ay)
    d4 = _cross(px, py, qx, qy, bx, by)
    return d1 * d2 <= 0.0 and d3 * d4 <= 0.0


@njit(cache=True)
def greedy_planes(seeds: np.ndarray, inside: np.ndarray, candidates: np.ndarray,
                  table: np.ndarray, seg_part: np.ndarray, slots: int, reach: float,
                  spare: float, tolerance: float, normal: np.ndarray, offset: np.ndarray,
                  active: np.ndarray, distance: np.ndarray,
                  plane_part: np.ndarray) -> None:  # pragma: no cover - compiled
    """Fill the ``(S, K)`` outputs (``normal`` ``(S, K, 2)``) in place.

    Args:
        seeds: ``(S, 4)`` seed segment ``[x0, y0, x1, y1]`` per stage (m).
        inside: ``(S,)`` buffered part holding the stage's start point, -1 in water.
        candidates: indices of the segments that may lie within reach of any seed
            (a superset; each stage keeps those whose box lies within ``reach +
            spare`` of its seed's box, a lower bound of the distance, then those
            within ``reach``), in the order ties are broken.
        table: ``ObstacleField.seg_table`` (rows ``ax, ay, bx, by, nx, ny, part, min
            x, min y, max x, max y``); seg_part: the part of each segment.
        slots: ``K``; reach: only pieces within this distance of the seed count (m).
        tolerance: pieces closer than this behind a plane count as cut away, and a
            plane direction shorter than this takes the piece's normal (m).
    """
    n_stage = seeds.shape[0]
    n_cand = len(candidates)
    piece = np.empty((n_cand, 6))
    part = np.empty(n_cand, dtype=np.int64)
    d = np.empty(n_cand)
    qx = np.empty(n_cand)
    qy = np.empty(n_cand)
    sx = np.empty(n_cand)
    sy = np.empty(n_cand)
    alive = np.empty(n_cand, dtype=np.bool_)
    bound2 = (reach + spare) ** 2
    for k in range(n_stage):
        x0, y0, x1, y1 = seeds[k, 0], seeds[k, 1], seeds[k, 2], seeds[k, 3]
        low_x, high_x = min(x0, x1), max(x0, x1)
        low_y, high_y = min(y0, y1), max(y0, y1)
        m = 0
        for c in candidates:
            gap_x = max(low_x - table[9, c], table[7, c] - high_x, 0.0)
            gap_y = max(low_y - table[10, c], table[8, c] - high_y, 0.0)
            if gap_x * gap_x + gap_y * gap_y > bound2:
                continue
            for f in range(6):
                piece[m, f] = table[f, c]
            part[m] = seg_part[c]
            m += 1
        if m == 0:
            continue
        for i in range(m):
            p = piece[i]
            d[i], qx[i], qy[i], sx[i], sy[i] = _closest(x0, y0, x1, y1, p[0], p[1], p[2],
                                                        p[3])
        # a seed segment through the boundary falls back to its start point
        half = 0.5 * math.hypot(x1 - x0, y1 - y0)
        crossed = False
        for i in range(m):
            p = piece[i]
            if d[i] <= half + tolerance and _segments_cross(x0, y0, x1, y1, p[0], p[1],
                                                            p[2], p[3]):
                crossed = True
                break
        if crossed:
            x1, y1 = x0, y0
            for i in range(m):
                p = piece[i]
                d[i], qx[i], qy[i], sx[i], sy[i] = _closest(x0, y0, x1, y1, p[0], p[1],
                                                            p[2], p[3])
        for i in range(m):
            alive[i] = d[i] <= reach
        own = inside[k]
        for j in range(slots):
            best = -1
            lowest = math.inf
            for i in range(m):
                if not alive[i]:
                    continue
                if own >= 0 and ((part[i] == own) != (j == 0)):
                    continue
                if d[i] < lowest and d[i] <= reach:
                    lowest = d[i]
                    best = i
            if best < 0:
                if own >= 0 and j == 0:
                    continue  # no escape plane within reach: the caller puts it there
                break
            escape = own >= 0 and j == 0
            b = best
            if escape:
                vx, vy = qx[b] - sx[b], qy[b] - sy[b]
            else:
                vx, vy = sx[b] - qx[b], sy[b] - qy[b]
            norm = math.hypot(vx, vy)
            if norm < tolerance:
                nx, ny = piece[b, 4], piece[b, 5]
            else:
                nx, ny = vx / norm, vy / norm
            c = nx * qx[b] + ny * qy[b]
            normal[k, j, 0] = nx
            normal[k, j, 1] = ny
            offset[k, j] = c
            active[k, j] = True
            distance[k, j] = -d[b] if escape else d[b]
            plane_part[k, j] = part[b]
            # cut away what lies behind the plane, keep the piece in front
            for i in range(m):
                if not alive[i]:
                    continue
                p = piece[i]
                fa = nx * p[0] + ny * p[1] - c
                fb = nx * p[2] + ny * p[3] - c
                if not (fa > tolerance or fb > tolerance):
                    alive[i] = False
                    continue
                move_a, move_b = fa < 0.0, fb < 0.0
                if not (move_a or move_b):
                    continue
                t = fa / (fa - fb)  # the piece changes sign, so fa != fb
                cx, cy = p[0] + t * (p[2] - p[0]), p[1] + t * (p[3] - p[1])
                if move_a:
                    p[0], p[1] = cx, cy
                if move_b:
                    p[2], p[3] = cx, cy
                d[i], qx[i], qy[i], sx[i], sy[i] = _closest(x0, y0, x1, y1, p[0], p[1],
                                                            p[2], p[3])
