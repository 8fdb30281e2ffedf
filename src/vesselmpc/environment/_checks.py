"""Input checks of the environment generators: numbers, per-DOF triples, seeds and
sample times, each a :class:`~vesselmpc.errors.ConfigError` naming its field."""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError


def finite(field: str, value: float, unit: str) -> float:
    """``value`` as a float, or ConfigError if it is not a finite number."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ConfigError(field, f"must be a number in {unit}, got {value!r}") from None
    if not math.isfinite(out):
        raise ConfigError(field, f"must be a finite number in {unit}, got {value!r}")
    return out


def non_negative(field: str, value: float, unit: str) -> float:
    """``value`` as a float, or ConfigError unless it is finite and ``>= 0``."""
    out = finite(field, value, unit)
    if out < 0.0:
        raise ConfigError(field, f"must be >= 0 {unit}, got {value!r}")
    return out


def positive(field: str, value: float, unit: str) -> float:
    """``value`` as a float, or ConfigError unless it is finite and ``> 0``."""
    out = finite(field, value, unit)
    if out <= 0.0:
        raise ConfigError(field, f"must be > 0 {unit}, got {value!r}")
    return out


def per_dof(field: str, value: ArrayLike, unit: str, *, strictly_positive: bool) -> FloatArray:
    """A scalar or 3 numbers (surge, sway, yaw) as a 3-vector, all finite and ``>= 0``
    (``> 0`` with ``strictly_positive``)."""
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.repeat(arr, 3)
    if arr.size != 3 or not np.all(np.isfinite(arr)):
        raise ConfigError(field, f"expected one or 3 finite numbers (surge, sway, yaw) in {unit}, "
                          f"got {value!r}")
    if strictly_positive and np.any(arr <= 0.0):
        raise ConfigError(field, f"must be > 0 {unit}, got {value!r}")
    if np.any(arr < 0.0):
        raise ConfigError(field, f"must be >= 0 {unit}, got {value!r}")
    return arr


def seed_value(field: str, seed: int) -> int:
    """A seed for ``numpy.random.SeedSequence``: a non-negative integer."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ConfigError(field, f"must be a non-negative integer, got {seed!r}")
    return int(seed)


def times(t: ArrayLike) -> FloatArray:
    """Sample times ``t`` (s) as a 1-D array; ConfigError if any is negative or not finite."""
    arr = np.atleast_1d(np.asarray(t, dtype=float)).reshape(-1)
    if not np.all(np.isfinite(arr)):
        raise ConfigError("t", "sample times must be finite")
    if np.any(arr < 0.0):
        raise ConfigError("t", "environment signals are defined for t >= 0 s, "
                          f"got {float(arr.min())!r}")
    return arr

