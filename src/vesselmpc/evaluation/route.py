"""The route a run was asked to follow, and own ship's place and course against it.

In planned mode (a ``[collision.planner]`` section: ``record.planner`` holds the
planner's ``route`` and ``route_speed``) the route is the planner's waypoint
polyline; the reference timetable there carries the planner's alterations, and a
ship that has given way leaves it for good. In the source's tracking mode the
route is the reference path itself.

- :func:`polyline_distance`: distance (m) of points to a polyline;
- :func:`cross_track`: the same distance, signed: + to starboard of the route (seen
  along its direction), - to port;
- :func:`route_course`: the course the route asks for (rad) at each sample: the
  bearing of the nearest leg in planned mode, the reference's heading at the time in
  tracking mode.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vesselmpc.conventions import FloatArray, IntArray, StateIndex

_POSITION = slice(StateIndex.X, StateIndex.Y + 1)
_CHUNK = 2048


def planned(record: Any) -> bool:
    """True when the run followed the planner's route (planned mode)."""
    planner = getattr(record, "planner", None) or {}
    return "route" in planner and "route_speed" in planner


def route_of(record: Any) -> tuple[FloatArray, float]:
    """The route (``(n, 2)`` m) and route speed (m/s): the planner's in planned mode,
    else the reference path and its median surge speed."""
    if planned(record):
        return (np.asarray(record.planner["route"], dtype=float),
                float(record.planner["route_speed"]))
    return (np.asarray(record.x_ref[:, _POSITION], dtype=float),
            float(np.median(record.x_ref[:, StateIndex.U])))


def _nearest_leg(points: FloatArray,
                 path: FloatArray) -> tuple[FloatArray, IntArray]:
    """Per point ``(n, 2)``: distance (m) to the polyline ``(m, 2)`` and the index of
    its nearest leg."""
    a = path[:-1]
    seg = path[1:] - a
    length_sq = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-12)
    best = np.full(points.shape[0], np.inf)
    leg = np.zeros(points.shape[0], dtype=np.int64)
    for start in range(0, points.shape[0], _CHUNK):
        p = points[start:start + _CHUNK, None, :]
        s = np.clip(np.einsum("kij,ij->ki", p - a[None], seg) / length_sq, 0.0, 1.0)
        proj = a[None] + s[..., None] * seg[None]
        d = np.hypot(*(p - proj).transpose(2, 0, 1))
        best[start:start + _CHUNK] = d.min(axis=1)
        leg[start:start + _CHUNK] = d.argmin(axis=1)
    return best, leg


def polyline_distance(points: FloatArray, path: FloatArray) -> FloatArray:
    """Distance (m) of each point ``(n, 2)`` to the polyline ``(m, 2)``."""
    return _nearest_leg(np.asarray(points, dtype=float), np.asarray(path, dtype=float))[0]


def cross_track(record: Any, positions: FloatArray) -> FloatArray:
    """Signed distance (m) of positions ``(n, 2)`` from the route (see :func:`route_of`):
    + to starboard of the nearest leg (seen along the route), - to port."""
    path = route_of(record)[0]
    pts = np.asarray(positions, dtype=float)
    dist, leg = _nearest_leg(pts, path)
    seg = path[leg + 1] - path[leg]
    rel = pts - path[leg]
    # NED, heading clockwise from north: a point to starboard of the leg has a
    # positive cross product leg x offset (north * east' - east * north')
    side = np.sign(seg[:, 0] * rel[:, 1] - seg[:, 1] * rel[:, 0])
    return np.asarray(np.where(side < 0.0, -dist, dist))


def route_distance(record: Any, positions: FloatArray) -> FloatArray:
    """Distance (m) of positions ``(n, 2)`` from the route (see :func:`route_of`)."""
    return polyline_distance(positions, route_of(record)[0])


def route_course(record: Any, t: FloatArray, positions: FloatArray) -> FloatArray:
    """The course the route asks for (rad) at times ``t`` (s) and own positions
    ``(n, 2)`` (m): the nearest leg's bearing in planned mode, else the reference's
    heading, interpolated between the control steps (the source's reference path
    moves along its heading)."""
    if planned(record):
        path = np.asarray(record.planner["route"], dtype=float)
        seg = np.diff(path, axis=0)
        bearings = np.arctan2(seg[:, 1], seg[:, 0])
        return np.asarray(bearings[_nearest_leg(np.asarray(positions, dtype=float), path)[1]])
    psi_ref = np.unwrap(np.asarray(record.x_ref, dtype=float)[:, StateIndex.PSI])
    return np.asarray(np.interp(t, np.asarray(record.t, dtype=float), psi_ref))
