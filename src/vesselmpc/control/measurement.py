"""What the controller will not use: a measured state or a target list that is wrong.

:func:`check_measurement` turns a measurement into the (6,) state the controller works
with, or raises :class:`~vesselmpc.errors.MeasurementError` saying what is wrong (shape,
NaN, implausible speed or rate of turn, a jump, time not increasing);
:func:`checked_targets` does the same for the targets handed to a step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.safety import MeasurementLimits
from vesselmpc.conventions import N_STATES, FloatArray, StateIndex
from vesselmpc.errors import MeasurementError

_X, _Y, _U, _V, _R = (int(i) for i in (StateIndex.X, StateIndex.Y, StateIndex.U,
                                       StateIndex.V, StateIndex.R))

Previous = tuple[float, tuple[float, float]]
"""The previous step's time (s) and measured position (north, east; m)."""


def check_measurement(t: float, x: ArrayLike, limits: MeasurementLimits,
                      previous: Previous | None) -> FloatArray:
    """The measured state as a (6,) array, or MeasurementError saying what is wrong.

    ``t``: time of the measurement, s; ``previous``: the last accepted measurement
    (None at the first step), against which time must increase and the position may
    move at most ``max_speed * dt + max_jump``.
    """
    n = N_STATES  # what a ship measures (a lagged prediction adds the force)
    try:
        arr = np.array(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise MeasurementError(f"x: not a numeric array of shape ({n},): {exc}") from None
    if arr.shape != (n,):
        raise MeasurementError(f"x: expected shape ({n},), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise MeasurementError(f"x: measurement contains NaN or Inf: {arr.tolist()}")
    if not math.isfinite(t):
        raise MeasurementError(f"t: must be finite, got {t!r}")
    u, v, r = float(arr[_U]), float(arr[_V]), float(arr[_R])
    if abs(u) > limits.max_speed or abs(v) > limits.max_speed:
        name, value = ("u", u) if abs(u) > limits.max_speed else ("v", v)
        raise MeasurementError(f"x[{name}]: {value:.6g} m/s is beyond the plausible "
                               f"speed {limits.max_speed:g} m/s")
    if abs(r) > limits.max_yaw_rate:
        raise MeasurementError(f"x[r]: {r:.6g} rad/s is beyond the plausible rate of turn "
                               f"{limits.max_yaw_rate:g} rad/s")
    if previous is not None:
        t_last, x_last = previous
        if not t > t_last:
            raise MeasurementError(f"t: {t!r} s does not follow the previous step's "
                                   f"{t_last!r} s (time must increase)")
        jump = math.hypot(float(arr[_X]) - x_last[0], float(arr[_Y]) - x_last[1])
        allowed = limits.max_speed * (t - t_last) + limits.max_jump
        if jump > allowed:
            raise MeasurementError(
                f"x: position moved {jump:.1f} m in {t - t_last:g} s (more than "
                f"{allowed:.1f} m: max_speed * dt + max_jump)")
    return arr


def checked_targets(targets: object) -> list[TargetTrack]:
    """``targets`` as a list of :class:`TargetTrack`; :class:`MeasurementError` otherwise
    (e.g. bare ``[north, east, v_north, v_east, heading]`` rows)."""
    if type(targets) is tuple and not targets:  # the tracking step: no targets
        return []
    if isinstance(targets, TargetTrack) or not isinstance(targets, Sequence | np.ndarray):
        raise MeasurementError(f"targets: expected a sequence of TargetTrack, got "
                               f"{type(targets).__name__}")
    for i, target in enumerate(targets):
        if not isinstance(target, TargetTrack):
            raise MeasurementError(
                f"targets[{i}]: expected a TargetTrack (id, position, velocity, heading, "
                f"domain), got {type(target).__name__}; build one with "
                "TargetTrack.from_course_speed or TargetTrack.from_vessel_state")
    return list(targets)
