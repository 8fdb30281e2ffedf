"""The environment of one vessel: bias, current, wind and waves in one vector ``w``.

:meth:`Environment.sample` lays the parts out as the dynamics expect them
(:class:`vesselmpc.models.dynamics.DisturbanceIndex`), with zeros for absent parts:

- rows 0-2: earth-frame bias b (N, N, N·m), from any :class:`BiasModel`;
- rows 3-4: current velocity over ground, NED (m/s);
- rows 5-6: wind velocity over ground, NED (m/s, the way the air moves);
- rows 7-9: additional body-frame force (N, N, N·m), here the wave force (3.37).

Every part depends only on its seed and the time, so sampling a long time grid at
once or in consecutive chunks gives the same values.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray
from vesselmpc.environment._checks import times
from vesselmpc.environment.bias import (
    BiasModel,
    ConstantBias,
    PiecewiseBias,
    RandomWalkBias,
    SinusoidBias,
)
from vesselmpc.environment.current import Current
from vesselmpc.environment.waves import WaveForces
from vesselmpc.environment.wind import Wind
from vesselmpc.errors import ConfigError
from vesselmpc.models.dynamics import N_DISTURBANCES, DisturbanceIndex
from vesselmpc.models.parameters import VesselSpec

COMPONENTS = ("bias", "current", "wind", "waves")
"""Names of the possible parts, in the order of :attr:`Environment.components`."""


def _check_type(field: str, value: object, kind: type) -> None:
    if value is not None and not isinstance(value, kind):
        raise ConfigError(field, f"expected a {kind.__name__} or None, got {value!r}")


def describe_bias(bias: BiasModel) -> str:
    """One line about a bias generator, SI units."""
    if isinstance(bias, ConstantBias):
        return f"constant bias {bias.value.tolist()} (N, N, N·m, earth frame)"
    if isinstance(bias, PiecewiseBias):
        period = f", period {bias.period:g} s" if bias.period is not None else ""
        return f"piecewise bias with {len(bias.times)} levels{period} (earth frame)"
    if isinstance(bias, SinusoidBias):
        return (f"sinusoidal bias, amplitude {bias.amplitude.tolist()} (N, N, N·m), "
                f"omega {bias.omega.tolist()} rad/s (earth frame)")
    if isinstance(bias, RandomWalkBias):
        tc = "inf" if bias.time_constant is None else f"{bias.time_constant:g}"
        return (f"random-walk bias around {bias.mean.tolist()} (N, N, N·m), "
                f"sigma {bias.sigma.tolist()}, T {tc} s (earth frame)")
    return f"{type(bias).__name__} (earth frame)"


class Environment:
    """Optional bias, current, wind and waves acting on one vessel.

    Args:
        bias: earth-frame bias b of (3.38), any :class:`BiasModel`.
        current: ocean current.
        wind: wind (its force needs wind data in the vessel, see :meth:`check_vessel`).
        waves: wave forces, body frame.
    """

    def __init__(self, bias: BiasModel | None = None, current: Current | None = None,
                 wind: Wind | None = None, waves: WaveForces | None = None) -> None:
        _check_type("environment.bias", bias, BiasModel)
        _check_type("environment.current", current, Current)
        _check_type("environment.wind", wind, Wind)
        _check_type("environment.waves", waves, WaveForces)
        self.bias_model = bias
        self.current = current
        self.wind = wind
        self.waves = waves

    @property
    def components(self) -> tuple[str, ...]:
        """Names of the parts present, e.g. ``("bias", "wind")``."""
        present = (self.bias_model, self.current, self.wind, self.waves)
        return tuple(name for name, part in zip(COMPONENTS, present, strict=True)
                     if part is not None)

    def has(self, component: str) -> bool:
        """True when ``component`` (one of :data:`COMPONENTS`) is present."""
        if component not in COMPONENTS:
            raise ConfigError("environment", f"unknown component {component!r}; "
                              f"choose one of {list(COMPONENTS)}")
        return component in self.components

    def describe(self) -> dict[str, str]:
        """One line per part present, keyed by component name (empty dict: calm)."""
        out: dict[str, str] = {}
        if self.bias_model is not None:
            out["bias"] = describe_bias(self.bias_model)
        if self.current is not None:
            out["current"] = self.current.describe()
        if self.wind is not None:
            out["wind"] = self.wind.describe()
        if self.waves is not None:
            out["waves"] = self.waves.describe()
        return out

    def check_vessel(self, spec: VesselSpec) -> None:
        """ConfigError if a part present would be ignored by the dynamics of ``spec``
        (wind on a vessel without wind-load data)."""
        if self.wind is not None and spec.wind is None:
            raise ConfigError("environment.wind", f"vessel {spec.name!r} has no wind-load "
                              "data, so the wind would have no effect")

    def bias(self, t: ArrayLike) -> FloatArray:
        """True earth-frame bias b (N, N, N·m) at times ``t`` (s): ``(3, n)``, zeros if absent."""
        ts = times(t)
        if self.bias_model is None:
            return np.zeros((3, ts.size))
        return np.asarray(self.bias_model.sample(ts), dtype=float).reshape(3, ts.size)

    def sample(self, t: ArrayLike) -> FloatArray:
        """Environment vector ``w`` at times ``t`` (s): ``(10, n)`` laid out by DisturbanceIndex."""
        ts = times(t)
        w = np.zeros((N_DISTURBANCES, ts.size))
        w[DisturbanceIndex.B_NORTH : DisturbanceIndex.B_YAW + 1] = self.bias(ts)
        if self.current is not None:
            w[DisturbanceIndex.CURRENT_NORTH : DisturbanceIndex.CURRENT_EAST + 1] = \
                self.current.sample(ts)
        if self.wind is not None:
            w[DisturbanceIndex.WIND_NORTH : DisturbanceIndex.WIND_EAST + 1] = self.wind.sample(ts)
        if self.waves is not None:
            w[DisturbanceIndex.FORCE_SURGE : DisturbanceIndex.FORCE_YAW + 1] = \
                self.waves.sample(ts)
        return w
