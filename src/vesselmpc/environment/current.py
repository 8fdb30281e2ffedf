"""Ocean current: velocity of the water over ground in NED (m/s).

The current is irrotational and uniform in space. Its speed ``V_c`` and the
direction ``beta_c`` it flows TOWARDS (rad, clockwise from north, oceanographic
convention) are constant, or each is a slowly varying first-order Gauss-Markov process
(Fossen 2011, Handbook of Marine Craft Hydrodynamics and Motion Control, sec. 8.3):

    V_dot    = -(V - V_mean)/T_V       + sqrt(2/T_V) std_V w_1,      0 <= V <= V_max
    beta_dot = -(beta - beta_mean)/T_b + sqrt(2/T_b) std_beta w_2

with independent unit-intensity white noises ``w_i``. In Fossen's notation
``V_dot + mu V = w`` this is ``mu = 1/T`` and a noise intensity ``2 std^2 / T``;
``std`` is the stationary standard deviation. The limiter keeps the speed
non-negative (it lifts the mean slightly when ``std_V`` is comparable to ``V_mean``).
The velocity is ``V [cos(beta), sin(beta)]``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray
from vesselmpc.environment._checks import finite, non_negative, positive, seed_value, times
from vesselmpc.environment._process import varying_part
from vesselmpc.errors import ConfigError

_SALT = 1


class Current:
    """Uniform ocean current, constant or slowly varying.

    Args:
        speed: mean speed V_c, m/s (>= 0).
        direction: mean direction the water flows towards, rad, clockwise from north.
        speed_std: stationary standard deviation of the speed, m/s (0: constant).
        direction_std: stationary standard deviation of the direction, rad (0: constant).
        speed_time_constant: correlation time T_V of the speed, s.
        direction_time_constant: correlation time T_b of the direction, s.
        max_speed: upper limit of the varying speed, m/s (default: unlimited).
        dt: internal time step of the varying part, s (at most the time constants of
            the varying channels).
        seed: seed of the varying part (same seed, same realisation).
    """

    def __init__(self, speed: float, direction: float, *, speed_std: float = 0.0,
                 direction_std: float = 0.0, speed_time_constant: float = 300.0,
                 direction_time_constant: float = 600.0, max_speed: float = math.inf,
                 dt: float = 1.0, seed: int = 0) -> None:
        self.speed = non_negative("current.speed", speed, "m/s")
        self.direction = finite("current.direction", direction, "rad")
        self.speed_std = non_negative("current.speed_std", speed_std, "m/s")
        self.direction_std = non_negative("current.direction_std", direction_std, "rad")
        self.speed_time_constant = positive("current.speed_time_constant",
                                            speed_time_constant, "s")
        self.direction_time_constant = positive("current.direction_time_constant",
                                                direction_time_constant, "s")
        self.max_speed = float(max_speed)
        if math.isnan(self.max_speed) or self.max_speed < self.speed:
            raise ConfigError("current.max_speed",
                              f"must be >= current.speed ({self.speed} m/s), got {max_speed!r}")
        self.dt = positive("current.dt", dt, "s")
        self.seed = seed_value("current.seed", seed)
        self._process = varying_part(
            "current", mean=[self.speed, self.direction],
            std=[self.speed_std, self.direction_std],
            time_constant=[self.speed_time_constant, self.direction_time_constant],
            lower=[0.0, -np.inf], upper=[self.max_speed, np.inf], dt=self.dt, seed=self.seed,
            salt=_SALT)

    @property
    def is_constant(self) -> bool:
        """True when neither speed nor direction varies."""
        return self.speed_std == 0.0 and self.direction_std == 0.0

    def speed_direction(self, t: ArrayLike) -> FloatArray:
        """Speed (m/s) and towards-direction (rad, not wrapped) at times ``t`` (s): ``(2, n)``."""
        ts = times(t)
        if self._process is None:
            return np.tile(np.array([[self.speed], [self.direction]]), (1, ts.size))
        return self._process.at(ts)

    def sample(self, t: ArrayLike) -> FloatArray:
        """Current velocity ``[north, east]`` (m/s) at times ``t`` (s): shape ``(2, n)``."""
        speed, direction = self.speed_direction(t)
        return np.stack([speed * np.cos(direction), speed * np.sin(direction)])

    def describe(self) -> str:
        """One line in SI units."""
        text = f"current {self.speed:g} m/s towards {self.direction:g} rad (clockwise from north)"
        if not self.is_constant:
            text += (f", speed std {self.speed_std:g} m/s (T {self.speed_time_constant:g} s), "
                     f"direction std {self.direction_std:g} rad "
                     f"(T {self.direction_time_constant:g} s), seed {self.seed}")
        return text
