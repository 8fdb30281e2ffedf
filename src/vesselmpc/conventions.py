"""Frames, rotations and angles: the conventions of the whole package.

- Earth frame: NED, flat earth. ``x`` points north, ``y`` east; heading ``psi`` is
  measured from north, positive clockwise (towards east).
- Body frame: ``x`` forward, ``y`` to starboard.
- State ``[x, y, psi, u, v, r]`` (SNAME: surge, sway, yaw rate), input
  ``[tau_u, tau_r]`` (surge force in N, yaw moment in N·m).
- Angles are radians; any difference of angles is wrapped to ``(-pi, pi]``.

All functions are pure and work on floats and numpy arrays (broadcasting over
leading dimensions where that makes sense).
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vesselmpc.errors import ConfigError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


class StateIndex(IntEnum):
    """Position of each quantity in the 6-element state vector."""

    X = 0  # north position, m
    Y = 1  # east position, m
    PSI = 2  # heading, rad, clockwise from north
    U = 3  # surge velocity, m/s
    V = 4  # sway velocity, m/s (positive to starboard)
    R = 5  # yaw rate, rad/s


class InputIndex(IntEnum):
    """Position of each quantity in the 2-element input vector."""

    TAU_U = 0  # surge force, N
    TAU_R = 1  # yaw moment, N·m


N_STATES = 6
N_INPUTS = 2


_TWO_PI = 2.0 * math.pi


@overload
def wrap_angle(angle: float) -> float: ...
@overload
def wrap_angle(angle: FloatArray) -> FloatArray: ...
def wrap_angle(angle: float | FloatArray) -> float | FloatArray:
    """Wrap an angle (rad) to ``(-pi, pi]``."""
    if type(angle) is float:  # Python's float % is numpy's mod: the same result, 20x faster
        return math.pi - (math.pi - angle) % _TWO_PI
    wrapped = np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)
    if np.ndim(wrapped) == 0:
        return float(wrapped)
    return np.asarray(wrapped, dtype=float)


def checked_radians(name: str, value: float, deg_field: str | None = None) -> float:
    """``value`` (an angle in rad) when it lies within +-2 pi; :class:`ConfigError`
    naming ``name`` otherwise (degrees passed where radians belong), with a hint to
    ``deg_field``, the field that takes the angle in degrees, where one exists."""
    if not -_TWO_PI <= value <= _TWO_PI:
        hint = (f"did you mean {deg_field} = {value:g}?" if deg_field else
                f"{value:g} deg would be {math.radians(value):.4g} rad (math.radians)")
        raise ConfigError(name, f"{value:g} rad is outside ±2π: radians here; {hint}")
    return value


def angle_difference(a: ArrayLike, b: ArrayLike) -> FloatArray | float:
    """``a - b`` wrapped to ``(-pi, pi]`` (rad)."""
    return wrap_angle(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))


def rotation_2d(psi: float) -> FloatArray:
    """2x2 rotation from body to NED for heading ``psi`` (rad): ``p_ned = R @ p_body``."""
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s], [s, c]])


def rotation_3dof(psi: float) -> FloatArray:
    """R(psi) of the source (3.1): maps body velocities ``[u, v, r]`` to ``eta_dot``."""
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_3dof_derivative(psi: float, r: float) -> FloatArray:
    """Time derivative of R(psi) for yaw rate ``r`` (rad/s)."""
    c, s = np.cos(psi), np.sin(psi)
    return r * np.array([[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 0.0]])


def body_to_ned(vector_body: ArrayLike, psi: float) -> FloatArray:
    """Rotate a body-frame planar vector (forward, starboard) into NED (north, east)."""
    return rotation_2d(psi) @ np.asarray(vector_body, dtype=float)


def ned_to_body(vector_ned: ArrayLike, psi: float) -> FloatArray:
    """Rotate a NED planar vector (north, east) into the body frame (forward, starboard)."""
    return rotation_2d(psi).T @ np.asarray(vector_ned, dtype=float)


def sideslip_angle(u: ArrayLike, v: ArrayLike) -> FloatArray | float:
    """Sideslip (drift) angle ``beta = atan2(v, u)`` (rad), positive when sliding to starboard."""
    out = np.arctan2(np.asarray(v, dtype=float), np.asarray(u, dtype=float))
    return float(out) if np.ndim(out) == 0 else out


def course_angle(psi: ArrayLike, u: ArrayLike, v: ArrayLike) -> FloatArray | float:
    """Course over ground ``chi = psi + beta`` (rad), wrapped to ``(-pi, pi]``."""
    return wrap_angle(np.asarray(psi, dtype=float) + np.asarray(sideslip_angle(u, v)))


def bearing(from_north: ArrayLike, from_east: ArrayLike, to_north: ArrayLike,
            to_east: ArrayLike) -> FloatArray | float:
    """True bearing (rad, clockwise from north) of point *to* seen from point *from*."""
    out = np.arctan2(np.asarray(to_east, dtype=float) - np.asarray(from_east, dtype=float),
                     np.asarray(to_north, dtype=float) - np.asarray(from_north, dtype=float))
    return float(out) if np.ndim(out) == 0 else out


def relative_bearing(psi_own: ArrayLike, true_bearing: ArrayLike) -> FloatArray | float:
    """Bearing relative to own bow (rad, (-pi, pi]): positive means on the starboard side."""
    return wrap_angle(np.asarray(true_bearing, dtype=float) - np.asarray(psi_own, dtype=float))


def velocity_ned(psi: float, u: float, v: float) -> FloatArray:
    """Velocity over ground in NED (m/s) from heading and body velocities."""
    return body_to_ned([u, v], psi)


def course_speed_to_velocity(course: ArrayLike, speed: ArrayLike) -> FloatArray:
    """NED velocity ``[v_north, v_east]`` (m/s) for a course (rad, from north) and speed (m/s)."""
    c = np.asarray(course, dtype=float)
    s = np.asarray(speed, dtype=float)
    return np.stack([s * np.cos(c), s * np.sin(c)], axis=-1)


def deg2rad(value_deg: ArrayLike) -> FloatArray | float:
    """Degrees to radians: use only where a ``*_deg`` field enters the package."""
    out = np.deg2rad(np.asarray(value_deg, dtype=float))
    return float(out) if np.ndim(out) == 0 else out


def rad2deg(value_rad: ArrayLike) -> FloatArray | float:
    """Radians to degrees: use only for output fields named ``*_deg`` and plots."""
    out = np.rad2deg(np.asarray(value_rad, dtype=float))
    return float(out) if np.ndim(out) == 0 else out


KNOT = 1852.0 / 3600.0  # m/s per knot
