"""What the controller measures: the scenario's ``[sensors]`` section and its runtime.

A ship measures its position (GNSS), heading and yaw rate, and knows the commands it
gives its actuators. It does not measure its body velocities (they come from a filter)
nor, unless it has thrust and torque sensors, the force its actuators deliver. With
no noise configured the controller is given the plant's state itself (perfect
sensors, the source's setting); with noise, seeded Gaussian errors are added at every
``interval`` and the navigation filter of :mod:`vesselmpc.observers.navigation` turns
them into the state ``[x, y, psi, u, v, r]``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Annotated, Any

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from vesselmpc.colav.track import TargetTrack
from vesselmpc.conventions import FloatArray, StateIndex, wrap_angle
from vesselmpc.models.actuators import ActuatorDynamics, held_response
from vesselmpc.models.parameters import DiagonalParameters
from vesselmpc.observers.navigation import NavigationFilter
from vesselmpc.validation import NonNegative, Positive, Strict


class NavigationFilterConfig(Strict):
    """The navigation filter (used when any noise is configured).

    ``model_aided``: propagate with the accelerations the own ship's hull model gives
    for the commanded (or, with a declared actuator model, estimated delivered) force;
    ``false``: a purely kinematic filter. The model includes the NDO's ``b_hat`` (when
    the observer is on). ``acceleration_density`` (m/s²/√Hz) is the
    white velocity noise, ``bias_density`` (m/s³/√Hz) the random walk of the
    acceleration bias, ``yaw_acceleration_density_deg`` (deg/s²/√Hz) the heading
    model's noise: larger follows faster and passes more noise.
    """

    model_aided: bool = True
    acceleration_density: Positive = 0.001
    bias_density: Positive = 0.0005
    yaw_acceleration_density_deg: Positive = 0.03


class TargetErrors(Strict):
    """``[sensors.targets]``: errors of what the own ship is told about the targets.

    Each reported course and speed carries a constant ``*_bias`` plus a first-order
    Gauss-Markov error of standard deviation ``*_std`` and correlation time
    ``correlation_time`` (s; AIS and ARPA errors drift, they do not jump every
    report); the position a white error ``position_std`` (m, per axis). Seeded per
    run with ``seed`` (and the target's order). The scenario's metrics use the true
    target motion.
    """

    position_std: NonNegative = 0.0
    course_std_deg: NonNegative = 0.0
    course_bias_deg: Annotated[float, Field(ge=-45.0, le=45.0)] = 0.0
    speed_std: NonNegative = 0.0
    speed_bias: Annotated[float, Field(ge=-5.0, le=5.0, allow_inf_nan=False)] = 0.0
    correlation_time: Positive = 60.0
    seed: int = 0

    @property
    def active(self) -> bool:
        return any(v != 0.0 for v in (self.position_std, self.course_std_deg,
                                      self.course_bias_deg, self.speed_std, self.speed_bias))

    def reporter(self) -> TargetReporter:
        """A fresh, seeded error process for one run."""
        return TargetReporter(self)


class TargetReporter:
    """Applies :class:`TargetErrors` to the true tracks of each step (per target id)."""

    def __init__(self, errors: TargetErrors) -> None:
        self.errors = errors
        self._rng = np.random.default_rng([errors.seed, 12])
        self._state: dict[str, tuple[float, float, float]] = {}  # id -> (t, course, speed)

    def report(self, t: float, track: TargetTrack) -> TargetTrack:
        """``track`` as reported at ``t`` (s), with the configured errors."""
        e = self.errors
        sc, sv = math.radians(e.course_std_deg), e.speed_std
        last = self._state.get(track.id)
        if last is None:
            course_err = sc * self._rng.standard_normal()
            speed_err = sv * self._rng.standard_normal()
        else:
            a = math.exp(-max(t - last[0], 0.0) / e.correlation_time)
            w = math.sqrt(1.0 - a * a)
            course_err = a * last[1] + w * sc * self._rng.standard_normal()
            speed_err = a * last[2] + w * sv * self._rng.standard_normal()
        self._state[track.id] = (t, course_err, speed_err)
        course = track.course + math.radians(e.course_bias_deg) + course_err
        speed = max(track.speed + e.speed_bias + speed_err, 0.0)
        position = track.position + e.position_std * self._rng.standard_normal(2)
        heading = wrap_angle(track.heading + course - track.course)
        return replace(track, position=position,
                       velocity=np.array([speed * math.cos(course), speed * math.sin(course)]),
                       heading=heading)


class Sensors(Strict):
    """The own ship's sensors: noise (1 sigma), sample interval, seed, force measurement.

    ``gnss_std`` is per horizontal axis (m); ``heading_std_deg`` and
    ``yaw_rate_std_deg_s`` are the compass and gyro noise. ``force = true`` declares
    thrust/torque sensors: the observer is then fed the plant's delivered force;
    otherwise it gets the commanded input (through the own ship's declared actuator
    model, if any).
    """

    gnss_std: NonNegative = 0.0
    heading_std_deg: NonNegative = 0.0
    yaw_rate_std_deg_s: NonNegative = 0.0
    interval: Positive = 1.0
    seed: int = 0
    force: bool = False
    filter: NavigationFilterConfig = NavigationFilterConfig()
    targets: TargetErrors = TargetErrors()

    @property
    def noisy(self) -> bool:
        """True when any measurement noise is configured (the filter then runs)."""
        return self.gnss_std > 0.0 or self.heading_std_deg > 0.0 or self.yaw_rate_std_deg_s > 0.0

    def navigation(self, t0: float, x0: FloatArray, model: DiagonalParameters,
                   actuator: ActuatorDynamics | None = None) -> Navigation:
        """A fresh, seeded sensor-and-filter run starting at ``t0`` from ``x0``; ``model``
        is the own ship's hull model, ``actuator`` its declared actuator model."""
        return Navigation(self, t0, x0, model, actuator)


class Navigation:
    """Samples noisy sensors off the plant's fine grid and filters them.

    Measurements are taken at ``t0 + k * interval`` (the nearest fine-grid sample). The
    filter is told the force delivered between measurements: the command, or its
    estimate through the declared actuator model.
    """

    def __init__(self, sensors: Sensors, t0: float, x0: FloatArray, model: DiagonalParameters,
                 actuator: ActuatorDynamics | None = None) -> None:
        self.sensors = sensors
        cfg = sensors.filter
        self.filter = NavigationFilter(
            sensors.gnss_std, math.radians(sensors.heading_std_deg),
            math.radians(sensors.yaw_rate_std_deg_s),
            model=model if cfg.model_aided else None,
            acceleration_density=cfg.acceleration_density, bias_density=cfg.bias_density,
            yaw_acceleration_density=math.radians(cfg.yaw_acceleration_density_deg))
        self.filter.reset(t0, x0)
        self.actuator = actuator if actuator is not None and not actuator.is_instantaneous \
            else None
        self._force = np.zeros(2)  # estimated delivered force at the filter's time
        self._rng = np.random.default_rng(sensors.seed)
        self._t0 = t0
        self._next = 1  # index of the next measurement time t0 + k * interval
        self._std = np.array([sensors.gnss_std, sensors.gnss_std,
                              math.radians(sensors.heading_std_deg),
                              math.radians(sensors.yaw_rate_std_deg_s)])

    def measure(self, x: FloatArray) -> FloatArray:
        """One noisy reading ``[north m, east m, heading rad, yaw rate rad/s]`` of ``x``."""
        truth = np.array([x[StateIndex.X], x[StateIndex.Y], x[StateIndex.PSI], x[StateIndex.R]])
        return truth + self._std * self._rng.standard_normal(4)

    def _mean_force(self, t: float, command: FloatArray, commit: bool) -> FloatArray:
        """Mean delivered force from the filter's time to ``t`` under ``command``."""
        if self.actuator is None:
            return command
        start = self.filter.time if self.filter.time is not None else t
        end, mean = held_response(self.actuator, self._force, command, t - start)
        if commit:
            self._force = end
        return mean

    def follow(self, t: FloatArray, x: FloatArray, at: NDArray[np.integer[Any]],
               command: FloatArray) -> FloatArray:
        """Take the measurements due in the fine-grid segment ``t`` (``(n,)``, true states
        ``x`` ``(n, 6)``, ``command`` held over it) and return the filter's estimates at
        the indices ``at``, each using only the measurements up to that time."""
        interval = self.sensors.interval
        half = 0.5 * float(np.min(np.diff(t))) if t.size > 1 else 0.0
        out = np.empty((len(at), 6))
        wanted = {int(i): j for j, i in enumerate(at)}
        for i in range(1, t.size):
            due = self._t0 + self._next * interval
            if t[i] >= due - half:
                z = self.measure(x[i])
                force = self._mean_force(float(t[i]), command, commit=True)
                self.filter.update(float(t[i]), z[:2], float(z[2]), float(z[3]), force)
                while self._t0 + self._next * interval <= t[i] + half:
                    self._next += 1
            if i in wanted:
                out[wanted[i]] = self.estimate(float(t[i]), command)
        return out

    def estimate(self, t: float, command: FloatArray) -> FloatArray:
        """The filter's state estimate at ``t`` (``command`` held since its last update)."""
        return self.filter.estimate(t, self._mean_force(t, command, commit=False))
