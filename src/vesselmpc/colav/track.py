"""Tracked target vessels and their constant-velocity prediction (7.1).

A :class:`TargetTrack` is what AIS, radar (ARPA) or a data link report about an
encountered vessel: position and velocity over ground in NED, heading, main
dimensions and its ship domain. It is the one target-state type of the package: the
COLREGs classifier, the planner and the controller's ``step(targets=...)`` take it.
The source predicts targets with a constant-velocity (CV) model (7.1):
the position moves on a straight line, the velocity stays constant, and the heading
is the course of the velocity (here: the reported heading, which defaults to that
course).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.domains import Domain
from vesselmpc.conventions import (
    FloatArray,
    StateIndex,
    body_to_ned,
    checked_radians,
    wrap_angle,
)
from vesselmpc.errors import ConfigError

MIN_SPEED_FOR_COURSE = 1e-6
"""Below this speed (m/s) the course of a velocity is undefined: heading must be given."""


def _vec2(field_name: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size != 2 or not np.all(np.isfinite(arr)):
        raise ConfigError(field_name, f"expected 2 finite numbers [north, east], got {value!r}")
    return arr


def _positive(field_name: str, value: float) -> float:
    if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0.0:
        raise ConfigError(field_name, f"must be a positive finite number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class TargetTrack:
    """One encountered vessel at the time of its report.

    Attributes:
        id: identifier (MMSI, radar track number, ...), non-empty.
        position: ``[north, east]`` in m (NED).
        velocity: velocity over ground ``[v_north, v_east]`` in m/s (NED).
        heading: heading in rad, clockwise from north, within +-2 pi (beyond is an
            error: degrees passed as radians), wrapped to ``(-pi, pi]``;
            NaN (the default, "not reported") or ``None`` means the course of
            ``velocity``; it must be given when the target is stationary.
        length: length overall, m (default: the 32 m vessel of appendix A).
        beam: beam, m (default 9 m, appendix A).
        domain: the target's own ship domain (None: not known, e.g. without collision
            avoidance).
    """

    id: str
    position: FloatArray
    velocity: FloatArray
    heading: float = math.nan
    length: float = 32.0
    beam: float = 9.0
    domain: Domain | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise ConfigError("target.id", f"must be a non-empty string, got {self.id!r}")
        object.__setattr__(self, "position", _vec2("target.position", self.position))
        object.__setattr__(self, "velocity", _vec2("target.velocity", self.velocity))
        if self.heading is None or (isinstance(self.heading, float)
                                    and math.isnan(self.heading)):
            if self.speed < MIN_SPEED_FOR_COURSE:
                raise ConfigError("target.heading",
                                  "required when the target is stationary (no course)")
            heading = self.course
        else:
            if not isinstance(self.heading, (int, float)) or not math.isfinite(self.heading):
                raise ConfigError("target.heading",
                                  f"must be a finite angle in rad, got {self.heading!r}")
            heading = wrap_angle(checked_radians("target.heading", float(self.heading)))
        object.__setattr__(self, "heading", heading)
        object.__setattr__(self, "length", _positive("target.length", self.length))
        object.__setattr__(self, "beam", _positive("target.beam", self.beam))
        if self.domain is not None and not isinstance(self.domain, Domain):
            raise ConfigError("target.domain", f"must be a Domain, got {self.domain!r}")

    @classmethod
    def from_course_speed(cls, id: str, position: ArrayLike, course: float, speed: float,
                          heading: float = math.nan, length: float = 32.0,
                          beam: float = 9.0, domain: Domain | None = None) -> TargetTrack:
        """Track from course over ground (rad, from north, within +-2 pi) and speed over
        ground (m/s).

        Without ``heading`` the heading is the course, also for a stationary target.
        """
        if not math.isfinite(speed) or speed < 0.0:
            raise ConfigError("target.speed",
                              f"must be a non-negative finite number, got {speed!r}")
        if not math.isfinite(course):
            raise ConfigError("target.course", f"must be a finite angle in rad, got {course!r}")
        checked_radians("target.course", float(course))
        velocity = speed * np.array([math.cos(course), math.sin(course)])
        if math.isnan(heading) and speed < MIN_SPEED_FOR_COURSE:
            heading = course
        return cls(id, np.asarray(position, dtype=float), velocity, heading, length, beam,
                   domain)

    @classmethod
    def from_vessel_state(cls, id: str, state: ArrayLike, length: float = 32.0,
                          beam: float = 9.0, domain: Domain | None = None) -> TargetTrack:
        """Track from a vessel state ``[x, y, psi, u, v, r]`` (NED, body velocities)."""
        x = np.asarray(state, dtype=float).reshape(-1)
        if x.size != 6 or not np.all(np.isfinite(x)):
            raise ConfigError("target.state", f"expected 6 finite numbers, got {state!r}")
        psi = wrap_angle(float(x[StateIndex.PSI]))  # a simulated heading runs on in turns
        velocity = body_to_ned(x[StateIndex.U:StateIndex.V + 1], psi)
        return cls(id, x[StateIndex.X:StateIndex.Y + 1], velocity, psi, length, beam, domain)

    @property
    def speed(self) -> float:
        """Speed over ground, m/s."""
        return float(np.hypot(self.velocity[0], self.velocity[1]))

    @property
    def course(self) -> float:
        """Course over ground, rad in ``(-pi, pi]`` (the heading when stationary)."""
        if self.speed < MIN_SPEED_FOR_COURSE:
            return float(self.heading)
        return float(np.arctan2(self.velocity[1], self.velocity[0]))

    def predict(self, dt_offsets: ArrayLike) -> FloatArray:
        """CV positions (7.1) at ``dt_offsets`` (s after the report): shape ``(n, 2)``."""
        dt = np.atleast_1d(np.asarray(dt_offsets, dtype=float)).reshape(-1)
        if not np.all(np.isfinite(dt)):
            raise ConfigError("dt_offsets", "must be finite times in s")
        return self.position[None, :] + dt[:, None] * self.velocity[None, :]

    def predict_heading(self, dt_offsets: ArrayLike) -> FloatArray:
        """CV heading (rad) at ``dt_offsets``: constant, shape ``(n,)``."""
        dt = np.atleast_1d(np.asarray(dt_offsets, dtype=float)).reshape(-1)
        if not np.all(np.isfinite(dt)):
            raise ConfigError("dt_offsets", "must be finite times in s")
        return np.full(dt.shape, float(self.heading))

    def predict_pose(self, dt_offsets: ArrayLike) -> FloatArray:
        """CV poses ``[north, east, heading]`` (m, m, rad) at ``dt_offsets``: ``(n, 3)``."""
        return np.column_stack([self.predict(dt_offsets), self.predict_heading(dt_offsets)])

    def advanced(self, dt: float) -> TargetTrack:
        """The same track moved ``dt`` seconds along its CV prediction."""
        return TargetTrack(self.id, self.predict([dt])[0], self.velocity.copy(),
                           float(self.heading), self.length, self.beam, self.domain)
