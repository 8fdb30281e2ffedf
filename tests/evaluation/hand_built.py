"""The time grid and the straight target tracks of the hand-built seamanship records."""

from __future__ import annotations

import math

import numpy as np

DT = 0.5
T = np.arange(0.0, 1500.0 + 1e-9, DT)
U = 5.0  # m/s


def straight(north: float, east: float, course: float, speed: float) -> np.ndarray:
    """Target rows ``[north, east, v_north, v_east, heading]`` on :data:`T` at constant
    velocity from ``(north, east)`` (m), ``course`` (rad), ``speed`` (m/s)."""
    vn, ve = speed * math.cos(course), speed * math.sin(course)
    return np.stack([north + vn * T, east + ve * T, np.full(T.size, vn), np.full(T.size, ve),
                     np.full(T.size, course)], axis=-1)
