"""Ship trajectories for scoring: plain arrays in NED, one sample per fine-grid time.

A :class:`Track` holds time (s), position ``north``/``east`` (m), heading (rad,
clockwise from north) and velocity over ground ``v_north``/``v_east`` (m/s). It is
built from the simulator's own-ship states ``[x, y, psi, u, v, r]`` or from target
kinematics rows ``[north, east, v_north, v_east, heading]`` (the layouts of
:mod:`vesselmpc.sim.recording`), or directly from arrays for hand-built tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray
from vesselmpc.errors import DimensionError

MIN_SPEED = 1e-6
"""Below this speed over ground (m/s) the course is taken as the heading."""


def _vector(name: str, value: ArrayLike, size: int | None = None) -> FloatArray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if size is not None and arr.size != size:
        raise DimensionError(name, f"expected {size} samples, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise DimensionError(name, "contains NaN or Inf")
    return arr


@dataclass(frozen=True)
class Track:
    """Sampled trajectory of one ship (s, m, rad, m/s); all arrays of equal length."""

    t: FloatArray
    north: FloatArray
    east: FloatArray
    heading: FloatArray
    v_north: FloatArray
    v_east: FloatArray

    def __post_init__(self) -> None:
        t = _vector("track.t", self.t)
        if t.size < 2:
            raise DimensionError("track.t", "need at least two samples")
        if np.any(np.diff(t) <= 0.0):
            raise DimensionError("track.t", "times must increase strictly")
        object.__setattr__(self, "t", t)
        for name in ("north", "east", "heading", "v_north", "v_east"):
            object.__setattr__(self, name, _vector(f"track.{name}", getattr(self, name), t.size))

    @classmethod
    def from_states(cls, t: ArrayLike, states: ArrayLike) -> Track:
        """From own-ship states ``(n, 6)`` ``[x, y, psi, u, v, r]`` (SI, rad)."""
        x = np.asarray(states, dtype=float)
        if x.ndim != 2 or x.shape[1] != 6:
            raise DimensionError("states", f"expected shape (n, 6), got {x.shape}")
        c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
        return cls(t=np.asarray(t, dtype=float), north=x[:, 0], east=x[:, 1], heading=x[:, 2],
                   v_north=c * x[:, 3] - s * x[:, 4], v_east=s * x[:, 3] + c * x[:, 4])

    @classmethod
    def from_kinematics(cls, t: ArrayLike, rows: ArrayLike) -> Track:
        """From target rows ``(n, 5)`` ``[north, east, v_north, v_east, heading]``."""
        k = np.asarray(rows, dtype=float)
        if k.ndim != 2 or k.shape[1] != 5:
            raise DimensionError("kinematics", f"expected shape (n, 5), got {k.shape}")
        return cls(t=np.asarray(t, dtype=float), north=k[:, 0], east=k[:, 1], heading=k[:, 4],
                   v_north=k[:, 2], v_east=k[:, 3])

    @classmethod
    def straight(cls, t: ArrayLike, north: float, east: float, course: float,
                 speed: float) -> Track:
        """Constant velocity from ``(north, east)`` (m) at ``course`` (rad), ``speed`` (m/s)."""
        times = np.asarray(t, dtype=float)
        vn, ve = speed * np.cos(course), speed * np.sin(course)
        return cls(t=times, north=north + vn * times, east=east + ve * times,
                   heading=np.full(times.shape, course), v_north=np.full(times.shape, vn),
                   v_east=np.full(times.shape, ve))

    @property
    def size(self) -> int:
        return int(self.t.size)

    @property
    def speed(self) -> FloatArray:
        """Speed over ground, m/s."""
        return np.asarray(np.hypot(self.v_north, self.v_east))

    @property
    def course(self) -> FloatArray:
        """Course over ground, rad (the heading where the ship does not move)."""
        return self.course_over_ground(MIN_SPEED)

    def course_over_ground(self, min_speed: float) -> FloatArray:
        """Course over ground (rad), the heading where the speed is below ``min_speed``."""
        moving = self.speed > max(min_speed, MIN_SPEED)
        return np.asarray(np.where(moving, np.arctan2(self.v_east, self.v_north), self.heading))

    @property
    def dt(self) -> FloatArray:
        """Duration represented by each sample (s): half the gaps on either side."""
        gaps = np.diff(self.t)
        out = np.empty(self.size)
        out[0], out[-1] = gaps[0] / 2, gaps[-1] / 2
        out[1:-1] = (gaps[:-1] + gaps[1:]) / 2
        return out
