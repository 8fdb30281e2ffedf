"""The predicted own-ship paths of the planner's behaviours: where a plan starts
(:class:`OwnStart`), the prediction of every behaviour (:class:`Prediction`, made by
:func:`vesselmpc.planning.prediction.simulate`) and its rows."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vesselmpc.conventions import FloatArray, IntArray, wrap_angle


@dataclass(frozen=True)
class OwnStart:
    """Own ship at the start of a plan: position m, course rad, speed m/s."""

    north: float
    east: float
    course: float
    speed: float

    def bearings(self, rows: FloatArray) -> FloatArray:
        """``(K,)`` the relative bearing of each target row ``[north, east, ...]``
        from own course, rad in ``(-pi, pi]`` (+ starboard)."""
        rel_n = rows[:, 0] - self.north
        rel_e = rows[:, 1] - self.east
        return np.asarray(wrap_angle(np.arctan2(rel_e, rel_n) - self.course), dtype=float)


@dataclass(frozen=True)
class Prediction:
    """Predicted own-ship motion of ``B`` behaviours on ``T + 1`` times.

    Attributes:
        t: times from the start of the plan, s, ``(T+1,)``.
        position: ``(B, T+1, 2)`` north/east, m.
        course: ``(B, T+1)`` rad (continuous, not wrapped).
        speed: ``(B, T+1)`` m/s.
        rate: ``(B, T+1)`` rate of turn, rad/s (the last one repeated).
        clear_step: ``(B,)`` first step of the return to the route (T+1: never).
    """

    t: FloatArray
    position: FloatArray
    course: FloatArray
    speed: FloatArray
    rate: FloatArray
    clear_step: IntArray


ReturnMemo = dict[tuple[object, ...], tuple[FloatArray, ...]]
"""Returns to the route already stepped for one start of a plan
(:func:`~vesselmpc.planning.prediction.simulate`'s ``memo``): by step of the return,
held course and speed before it (rad, m/s) and the floors that bind it, the course,
speed, north, east after every step from there and the rates of turn."""


def select(pred: Prediction, rows: slice) -> Prediction:
    """The behaviours ``rows`` of a prediction."""
    return Prediction(t=pred.t, position=pred.position[rows], course=pred.course[rows],
                      speed=pred.speed[rows], rate=pred.rate[rows],
                      clear_step=pred.clear_step[rows])


def take(pred: Prediction, rows: NDArray[np.intp]) -> Prediction:
    """The behaviours ``rows`` (indices) of a prediction."""
    return Prediction(t=pred.t, position=pred.position[rows], course=pred.course[rows],
                      speed=pred.speed[rows], rate=pred.rate[rows],
                      clear_step=pred.clear_step[rows])
