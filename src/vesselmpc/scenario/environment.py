"""Scenario section ``[environment]``: the disturbances acting on the plant (bias,
current, wind, waves), in SI units."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from vesselmpc.scenario.fields import Vector3
from vesselmpc.validation import Finite, NonNegative, Positive, Strict


class ConstantBiasConfig(Strict):
    """``b = value`` ([north N, east N, yaw N·m], earth frame)."""

    type: Literal["constant"]
    value: Vector3


class PiecewiseBiasConfig(Strict):
    """``values[i]`` from ``times[i]`` (s) on; repeats with ``period`` (s)."""

    type: Literal["piecewise"]
    times: Annotated[list[NonNegative], Field(min_length=1)]
    values: Annotated[list[Vector3], Field(min_length=1)]
    period: Positive | None = None


class SinusoidBiasConfig(Strict):
    """``b_i = offset_i + amplitude_i sin(omega_i t + phase_i)`` (omega rad/s, phase deg)."""

    type: Literal["sinusoid"]
    amplitude: Vector3
    omega: Vector3
    phase_deg: Vector3 = [0.0, 0.0, 0.0]
    offset: Vector3 = [0.0, 0.0, 0.0]


class RandomWalkBiasConfig(Strict):
    """Seeded Gauss-Markov walk around ``mean`` (sigma per sqrt(s), time constant s)."""

    type: Literal["random_walk"]
    mean: Vector3 = [0.0, 0.0, 0.0]
    sigma: Vector3
    time_constant: Positive | None = None
    seed: int = 0


BiasConfig = Annotated[
    ConstantBiasConfig | PiecewiseBiasConfig | SinusoidBiasConfig | RandomWalkBiasConfig,
    Field(discriminator="type"),
]


class CurrentConfig(Strict):
    """Ocean current: ``speed`` (m/s) flowing TOWARDS ``towards_deg`` (clockwise from north).

    Each may vary slowly around that mean (a seeded Gauss-Markov process, both of
    correlation time ``time_constant``, s): ``speed_std`` (m/s) and
    ``direction_std_deg`` are their stationary standard deviations (0: constant).
    Builds :class:`~vesselmpc.environment.current.Current`.
    """

    speed: NonNegative
    speed_std: NonNegative = 0.0
    towards_deg: Finite
    direction_std_deg: NonNegative = 0.0
    time_constant: Positive = 600.0
    seed: int = 0


class WindConfig(Strict):
    """Wind: mean ``speed`` (m/s) blowing FROM ``from_deg`` (meteorological convention).

    Gusts are a seeded Gauss-Markov process on the speed, of stationary standard
    deviation ``gust_std`` (m/s; 0: steady) and correlation time ``gust_time_constant``
    (s). Builds :class:`~vesselmpc.environment.wind.Wind`.
    """

    speed: NonNegative
    from_deg: Finite
    gust_std: NonNegative = 0.0
    gust_time_constant: Positive = 30.0
    seed: int = 0


class WavesConfig(Strict):
    """First-order wave forces (3.31)-(3.37), per DOF [surge N, sway N, yaw N·m].

    ``std`` is the standard deviation of the wave-frequency force; ``omega0`` (rad/s)
    and ``damping`` (lambda) shape the spectrum; ``drift`` adds a slowly varying mean.
    """

    std: Vector3
    omega0: Vector3 = [0.8, 0.8, 0.8]
    damping: Vector3 = [0.1, 0.1, 0.1]
    drift_sigma: Vector3 = [0.0, 0.0, 0.0]
    seed: int = 0


class EnvironmentConfig(Strict):
    """The disturbances acting on the plant (all optional)."""

    bias: BiasConfig | None = None
    current: CurrentConfig | None = None
    wind: WindConfig | None = None
    waves: WavesConfig | None = None
