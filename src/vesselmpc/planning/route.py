"""The nominal route as a polyline: path course and line-of-sight return, vectorised."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray, IntArray
from vesselmpc.errors import ConfigError

_EXTEND = 1.0e6  # m: the first and last legs continue this far beyond their waypoints


class Route:
    """Straight legs between waypoints (NED, m), extended beyond both ends.

    Consecutive collinear legs are merged, so a densely sampled straight reference
    becomes one leg. Points are matched to the nearest leg.

    Args:
        waypoints: ``(n, 2)`` ``[north, east]``, at least two distinct points.
        collinear_tolerance: legs whose courses differ by less than this (rad) merge.
    """

    def __init__(self, waypoints: ArrayLike, collinear_tolerance: float = 1e-4) -> None:
        pts = np.asarray(waypoints, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
            raise ConfigError("route", "expected at least two [north, east] waypoints")
        keep = [pts[0]]
        for p in pts[1:]:
            if np.hypot(*(p - keep[-1])) > 1e-6:
                keep.append(p)
        if len(keep) < 2:
            raise ConfigError("route", "the waypoints do not span a leg")
        merged = [keep[0], keep[1]]
        for p in keep[2:]:
            a, b = merged[-2], merged[-1]
            c1 = np.arctan2(*(b - a)[::-1])
            c2 = np.arctan2(*(p - b)[::-1])
            if abs(np.angle(np.exp(1j * (c2 - c1)))) < collinear_tolerance:
                merged[-1] = p
            else:
                merged.append(p)
        w = np.array(merged)
        first = w[1] - w[0]
        last = w[-1] - w[-2]
        w[0] = w[0] - first / np.hypot(*first) * _EXTEND
        w[-1] = w[-1] + last / np.hypot(*last) * _EXTEND
        self.waypoints = w
        legs = np.diff(w, axis=0)
        self._start = w[:-1]
        self._length = np.hypot(legs[:, 0], legs[:, 1])
        self._dir = legs / self._length[:, None]
        self.courses = np.arctan2(self._dir[:, 1], self._dir[:, 0])

    def leg_direction(self, leg: int) -> FloatArray:
        """Unit vector ``[north, east]`` of a leg."""
        return np.asarray(self._dir[leg], dtype=float)

    def leg_start(self, leg: int) -> FloatArray:
        """First point ``[north, east]`` of a leg, m."""
        return np.asarray(self._start[leg], dtype=float)

    @property
    def n_legs(self) -> int:
        return int(self._length.size)

    def nearest_leg(self, points: ArrayLike) -> tuple[IntArray, FloatArray]:
        """Index of the nearest leg and the signed cross-track error (m, + starboard
        of the leg) for ``(..., 2)`` points."""
        p = np.asarray(points, dtype=float)
        if self.n_legs == 1:
            d = self._dir[0]
            cross1 = d[0] * (p[..., 1] - self._start[0, 1]) - d[1] * (p[..., 0] - self._start[0, 0])
            return np.zeros(p.shape[:-1], dtype=np.int64), np.asarray(cross1, dtype=float)
        rel = p[..., None, :] - self._start  # (..., L, 2)
        along = np.einsum("...lk,lk->...l", rel, self._dir)
        cross = self._dir[:, 0] * rel[..., 1] - self._dir[:, 1] * rel[..., 0]
        clamped = np.clip(along, 0.0, self._length)
        dist = np.hypot(along - clamped, cross)
        # prefer the later leg on ties (at a waypoint the next leg takes over)
        leg = (self.n_legs - 1 - np.argmin(dist[..., ::-1], axis=-1)).astype(np.int64)
        return leg, np.take_along_axis(cross, leg[..., None], axis=-1)[..., 0]

    def path_course(self, points: ArrayLike) -> FloatArray:
        """Course of the nearest leg, rad."""
        leg, _ = self.nearest_leg(points)
        return np.asarray(self.courses[leg], dtype=float)

    def los_course(self, points: ArrayLike, lookahead: float,
                   max_intercept: float = 0.5 * np.pi) -> FloatArray:
        """Line-of-sight course back onto the route, ``chi_leg - atan(e / lookahead)``,
        the intercept angle limited to ``max_intercept`` (rad)."""
        leg, cross = self.nearest_leg(points)
        intercept = np.clip(np.arctan(cross / lookahead), -max_intercept, max_intercept)
        return np.asarray(self.courses[leg] - intercept, dtype=float)

    def los_course_ne(self, north: FloatArray, east: FloatArray, lookahead: float,
                      max_intercept: float, out: FloatArray | None = None) -> FloatArray:
        """:meth:`los_course` of the points ``(north, east)`` (two arrays of one shape,
        m), the same numbers, into ``out`` when given (rad): on a route of one leg with
        ten numpy calls and no temporaries (the planner's prediction calls it once per
        prediction step)."""
        if self.n_legs != 1:
            los = self.los_course(np.stack([north, east], axis=-1), lookahead, max_intercept)
            if out is None:
                return los
            out[...] = los
            return out
        d = self._dir[0]
        if out is None:
            out = np.empty(np.shape(north))
        tmp = np.empty_like(out)
        # the cross-track error of nearest_leg, then the intercept of los_course
        np.subtract(east, self._start[0, 1], out=out)
        np.multiply(d[0], out, out=out)
        np.subtract(north, self._start[0, 0], out=tmp)
        np.multiply(d[1], tmp, out=tmp)
        np.subtract(out, tmp, out=out)
        np.divide(out, lookahead, out=out)
        np.arctan(out, out=out)
        np.maximum(out, -max_intercept, out=out)
        np.minimum(out, max_intercept, out=out)
        np.subtract(self.courses[0], out, out=out)
        return out

    def cross_track(self, points: ArrayLike) -> FloatArray:
        """Signed distance from the route, m (+ starboard)."""
        return self.nearest_leg(points)[1]
