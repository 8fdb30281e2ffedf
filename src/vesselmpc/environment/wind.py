"""Wind: velocity of the air over ground in NED (m/s), the way the air moves.

The wind is given as in weather reports: a speed ``V_w`` and the direction
``beta_w`` it blows FROM (rad, clockwise from north, meteorological convention; wind
"from the east" is ``beta_w = pi/2``). The air therefore moves towards
``beta_w + pi`` and the velocity handed to the dynamics is
``V_w [cos(beta_w + pi), sin(beta_w + pi)] = -V_w [cos(beta_w), sin(beta_w)]``.

This module only produces the wind velocity. The force and moment (3.23)-(3.29) of
the source are computed inside the vessel dynamics from the wind relative to the
hull (:func:`vesselmpc.models.dynamics.wind_load`), with the vessel's areas and
coefficients.

Gusts are an optional first-order Gauss-Markov process on the speed,

    V_dot = -(V - V_mean)/T_g + sqrt(2/T_g) std_g w,      V >= 0,

with unit-intensity white noise ``w``: ``std_g`` is the stationary standard
deviation of the speed and ``T_g`` its correlation time. This is the simplest gust
model; spectral gust models (Harris, NORSOK; Fossen 2011, sec. 8.1.2) are richer.
The limiter keeps the speed non-negative. The direction stays constant.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray
from vesselmpc.environment._checks import finite, non_negative, positive, seed_value, times
from vesselmpc.environment._process import varying_part

_SALT = 2


class Wind:
    """Uniform wind with optional gusts.

    Args:
        speed: mean wind speed V_w, m/s (>= 0).
        direction_from: direction the wind blows FROM, rad, clockwise from north.
        gust_std: stationary standard deviation of the speed, m/s (0: steady wind).
        gust_time_constant: correlation time T_g of the gusts, s (default 20 s, chosen
            here: gusts of tens of seconds matter for a 32 m ship's slow yaw dynamics).
        dt: internal time step of the gust process, s (at most ``gust_time_constant``).
        seed: seed of the gusts (same seed, same realisation).
    """

    def __init__(self, speed: float, direction_from: float, *, gust_std: float = 0.0,
                 gust_time_constant: float = 20.0, dt: float = 0.5, seed: int = 0) -> None:
        self.speed = non_negative("wind.speed", speed, "m/s")
        self.direction_from = finite("wind.direction_from", direction_from, "rad")
        self.gust_std = non_negative("wind.gust_std", gust_std, "m/s")
        self.gust_time_constant = positive("wind.gust_time_constant", gust_time_constant, "s")
        self.dt = positive("wind.dt", dt, "s")
        self.seed = seed_value("wind.seed", seed)
        self._gusts = varying_part(
            "wind", mean=[self.speed], std=[self.gust_std],
            time_constant=[self.gust_time_constant], lower=[0.0], upper=[np.inf], dt=self.dt,
            seed=self.seed, salt=_SALT)

    @property
    def direction_to(self) -> float:
        """Direction the air moves towards, rad (``direction_from + pi``, not wrapped)."""
        return self.direction_from + np.pi

    def speed_at(self, t: ArrayLike) -> FloatArray:
        """Wind speed (m/s) at times ``t`` (s): shape ``(n,)``."""
        ts = times(t)
        if self._gusts is None:
            return np.full(ts.size, self.speed)
        return self._gusts.at(ts)[0]

    def sample(self, t: ArrayLike) -> FloatArray:
        """Wind velocity ``[north, east]`` (m/s, the way the air moves) at ``t`` (s): ``(2, n)``."""
        speed = self.speed_at(t)
        # -[cos, sin](from) == [cos, sin](from + pi), without the rounding of sin(pi)
        return np.stack([-speed * np.cos(self.direction_from),
                         -speed * np.sin(self.direction_from)])

    def describe(self) -> str:
        """One line in SI units."""
        text = f"wind {self.speed:g} m/s from {self.direction_from:g} rad (clockwise from north)"
        if self._gusts is not None:
            text += (f", gust std {self.gust_std:g} m/s (T {self.gust_time_constant:g} s), "
                     f"seed {self.seed}")
        return text
