"""Scripted target motion on the simulator's fine grid.

A constant-velocity target may carry :class:`Manoeuvre` s: unannounced course and
speed changes (the controller sees them only in the reports that follow). During a
manoeuvre the course turns at a constant rate and the speed changes linearly; the
position is their integral, tabulated once per manoeuvre on a 0.05 s grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.domains import Domain
from vesselmpc.colav.track import TargetTrack
from vesselmpc.conventions import FloatArray, StateIndex, checked_radians, wrap_angle
from vesselmpc.errors import ConfigError
from vesselmpc.guidance.waypoints import WaypointReference
from vesselmpc.models.parameters import VesselSpec


class KinematicsColumn(IntEnum):
    """Columns of a target's kinematics row (and of a record's ``targets_fine``)."""

    NORTH = 0  # m
    EAST = 1  # m
    V_NORTH = 2  # m/s, over ground
    V_EAST = 3  # m/s
    HEADING = 4  # rad


_TABLE_STEP = 0.05  # s, integration grid of a manoeuvre's position


@dataclass(frozen=True)
class Manoeuvre:
    """A course and speed change from time ``t`` (s).

    Attributes:
        t: start, s.
        course_change: rad, + starboard, at ``rate`` (rad/s, > 0).
        speed_factor: the new speed over the speed at ``t`` (reached linearly over
            ``speed_change_time`` s).
    """

    t: float
    course_change: float = 0.0
    speed_factor: float = 1.0
    rate: float = np.radians(1.0)
    speed_change_time: float = 30.0

    def __post_init__(self) -> None:
        checked_radians("manoeuvre.course_change", self.course_change)

    @property
    def turn_time(self) -> float:
        return abs(self.course_change) / self.rate

    @property
    def duration(self) -> float:
        """How long the manoeuvre lasts, s."""
        speed = self.speed_change_time if self.speed_factor != 1.0 else 0.0
        return max(self.turn_time, speed)


@dataclass(frozen=True)
class _Piece:
    """The motion from ``t0`` until the next manoeuvre: a manoeuvre, then straight."""

    t0: float
    start: FloatArray  # [north, east], m
    course: float  # rad at t0
    speed: float  # m/s at t0
    manoeuvre: Manoeuvre | None
    tau: FloatArray  # s after t0: the table of the manoeuvre's position
    table: FloatArray  # (len(tau), 2) m

    def course_speed(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        m = self.manoeuvre
        if m is None:
            return np.full_like(tau, self.course), np.full_like(tau, self.speed)
        turn = (np.clip(tau / m.turn_time, 0.0, 1.0) if m.turn_time > 0 else 1.0)
        spd = (np.clip(tau / m.speed_change_time, 0.0, 1.0) if m.speed_factor != 1.0 else 0.0)
        course = self.course + m.course_change * turn
        speed = self.speed * (1.0 + (m.speed_factor - 1.0) * spd)
        return course + 0.0 * tau, speed + 0.0 * tau

    def position(self, tau: FloatArray) -> FloatArray:
        course, speed = self.course_speed(tau)
        end = self.tau[-1]
        inside = np.clip(tau, 0.0, end)
        pos = np.stack([np.interp(inside, self.tau, self.table[:, 0]),
                        np.interp(inside, self.tau, self.table[:, 1])], axis=1)
        after = np.maximum(tau - end, 0.0)
        pos[:, 0] += speed * np.cos(course) * after
        pos[:, 1] += speed * np.sin(course) * after
        return self.start + pos

    @classmethod
    def make(cls, t0: float, start: FloatArray, course: float, speed: float,
             manoeuvre: Manoeuvre | None) -> _Piece:
        duration = 0.0 if manoeuvre is None else manoeuvre.duration
        n = max(2, int(np.ceil(duration / _TABLE_STEP)) + 1)
        tau = np.linspace(0.0, duration, n)
        piece = cls(t0, np.asarray(start, dtype=float), course, speed, manoeuvre, tau,
                    np.zeros((n, 2)))
        c, v = piece.course_speed(tau)
        vel = np.stack([v * np.cos(c), v * np.sin(c)], axis=1)
        steps = 0.5 * (vel[1:] + vel[:-1]) * np.diff(tau)[:, None]
        piece.table[1:] = np.cumsum(steps, axis=0)
        return piece


def _pieces(start: tuple[float, float], velocity: tuple[float, float],
            manoeuvres: tuple[Manoeuvre, ...]) -> list[_Piece]:
    speed = float(np.hypot(*velocity))
    course = float(np.arctan2(velocity[1], velocity[0])) if speed > 0 else 0.0
    pieces = [_Piece.make(0.0, np.asarray(start, dtype=float), course, speed, None)]
    for m in manoeuvres:
        last = pieces[-1]
        tau = np.array([m.t - last.t0])
        c, v = last.course_speed(tau)
        pieces.append(_Piece.make(m.t, last.position(tau)[0], float(c[0]), float(v[0]), m))
    return pieces


@dataclass(frozen=True)
class TargetShip:
    """A target: identity, size, domain and scripted motion (constant velocity or waypoints).

    ``kinematics(t)`` returns, for an array of times, rows
    ``[north, east, v_north, v_east, heading]`` (m, m/s, rad).
    """

    id: str
    length: float
    beam: float
    domain: Domain | None
    start: tuple[float, float] = (0.0, 0.0)
    velocity: tuple[float, float] = (0.0, 0.0)
    path: WaypointReference | None = None
    manoeuvres: tuple[Manoeuvre, ...] = ()
    _pieces: list[_Piece] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.manoeuvres and self.path is not None:
            raise ConfigError("target.manoeuvres", "only for a constant-velocity target")
        object.__setattr__(self, "_pieces", _pieces(self.start, self.velocity,
                                                    tuple(sorted(self.manoeuvres,
                                                                 key=lambda m: m.t))))

    def kinematics(self, t: ArrayLike) -> FloatArray:
        times = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((times.size, len(KinematicsColumn)))
        col = KinematicsColumn
        if self.manoeuvres:
            starts = np.array([p.t0 for p in self._pieces])
            which = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, None)
            for i, piece in enumerate(self._pieces):
                sel = which == i
                if not np.any(sel):
                    continue
                tau = times[sel] - piece.t0
                pos = piece.position(tau)
                course, speed = piece.course_speed(tau)
                out[sel, col.NORTH] = pos[:, 0]
                out[sel, col.EAST] = pos[:, 1]
                out[sel, col.V_NORTH] = speed * np.cos(course)
                out[sel, col.V_EAST] = speed * np.sin(course)
                out[sel, col.HEADING] = np.arctan2(np.sin(course), np.cos(course))
            return out
        if self.path is None:
            out[:, col.NORTH] = self.start[0] + self.velocity[0] * times
            out[:, col.EAST] = self.start[1] + self.velocity[1] * times
            out[:, col.V_NORTH] = self.velocity[0]
            out[:, col.V_EAST] = self.velocity[1]
            speed = np.hypot(*self.velocity)
            out[:, col.HEADING] = (np.arctan2(self.velocity[1], self.velocity[0]) if speed > 0
                                   else 0.0)
            return out
        states = self.path.states(times)
        moving = times >= self.path.start_time
        psi = states[:, StateIndex.PSI]
        out[:, col.NORTH] = states[:, StateIndex.X]
        out[:, col.EAST] = states[:, StateIndex.Y]
        out[:, col.HEADING] = psi
        out[:, col.V_NORTH] = np.where(moving, self.path.speed * np.cos(psi), 0.0)
        out[:, col.V_EAST] = np.where(moving, self.path.speed * np.sin(psi), 0.0)
        return out

    def track(self, t: float) -> TargetTrack:
        """What the target reports at time ``t`` (s)."""
        return kinematics_track(self.id, self.kinematics(t)[0], self.length, self.beam,
                                self.domain)


def kinematics_track(id: str, row: FloatArray, length: float, beam: float,
                     domain: Domain | None) -> TargetTrack:
    """A :class:`TargetTrack` from a ``[north, east, v_north, v_east, heading]`` row."""
    return TargetTrack(id, row[KinematicsColumn.NORTH:KinematicsColumn.EAST + 1],
                       row[KinematicsColumn.V_NORTH:KinematicsColumn.V_EAST + 1],
                       wrap_angle(float(row[KinematicsColumn.HEADING])), length, beam, domain)


def target_from_course(id: str, spec: VesselSpec, north: float, east: float, course: float,
                       speed: float, *, length: float | None = None, beam: float | None = None,
                       domain: Domain | None = None,
                       manoeuvres: tuple[Manoeuvre, ...] = ()) -> TargetShip:
    """A constant-velocity target from a start position, course (rad) and speed (m/s)."""
    return TargetShip(
        id=id, length=length or spec.geometry.length, beam=beam or spec.geometry.beam,
        domain=domain, start=(north, east),
        velocity=(speed * float(np.cos(course)), speed * float(np.sin(course))),
        manoeuvres=manoeuvres)
