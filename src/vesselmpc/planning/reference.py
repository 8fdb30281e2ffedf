"""The planner's decision as the NMPC's reference (the ``guidance.Reference`` protocol).

:class:`PlannedReference` serves the chosen behaviour's predicted trajectory: the
position, the course as reference heading (with ``v_ref = 0`` it is also the course of
the course-angle cost), the speed as surge and the rate of turn as yaw rate; the
reference inputs are the steady ones of the simplified model, ``tau_u = d11 u``,
``tau_r = d33 r``. Before the first plan it serves the nominal reference.
:func:`route_from_reference` samples any nominal reference into the planner's route.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.conventions import FloatArray
from vesselmpc.guidance.base import Reference
from vesselmpc.models.parameters import VesselSpec
from vesselmpc.planning.decision import PlannedTrajectory
from vesselmpc.planning.route import Route


class PlannedReference:
    """A :class:`~vesselmpc.guidance.base.Reference` that follows the latest plan.

    Args:
        vessel: the own ship (``d11``, ``d33`` of the steady reference inputs).
        nominal: the reference served before the first plan.
    """

    def __init__(self, vessel: VesselSpec, nominal: Reference) -> None:
        diag = vessel.diagonal()
        self._d11 = float(diag.d11)
        self._d33 = float(diag.d33)
        self.nominal = nominal
        self.plan: PlannedTrajectory | None = None

    def set_plan(self, plan: PlannedTrajectory) -> None:
        """Serve ``plan`` from now on."""
        self.plan = plan

    def states(self, t: ArrayLike) -> FloatArray:
        times = np.atleast_1d(np.asarray(t, dtype=float))
        if self.plan is None:
            return self.nominal.states(times)
        p = self.plan
        out = np.zeros((times.size, 6))
        out[:, 0] = _extrapolate(p, times, p.north, 0)
        out[:, 1] = _extrapolate(p, times, p.east, 1)
        out[:, 2] = np.interp(times, p.t, p.course)
        out[:, 3] = np.interp(times, p.t, p.speed)
        out[:, 5] = np.interp(times, p.t, p.rate)
        return out

    def inputs(self, t: ArrayLike) -> FloatArray:
        times = np.atleast_1d(np.asarray(t, dtype=float))
        if self.plan is None:
            return self.nominal.inputs(times)
        out = np.zeros((times.size, 2))
        out[:, 0] = self._d11 * np.interp(times, self.plan.t, self.plan.speed)
        out[:, 1] = self._d33 * np.interp(times, self.plan.t, self.plan.rate)
        return out

def _extrapolate(p: PlannedTrajectory, times: FloatArray, values: FloatArray,
                 axis: int) -> FloatArray:
    """Interpolate inside the plan, continue on its last course and speed beyond."""
    out = np.interp(times, p.t, values)
    beyond = times > p.t[-1]
    if np.any(beyond):
        trig = np.cos(p.course[-1]) if axis == 0 else np.sin(p.course[-1])
        out[beyond] = values[-1] + p.speed[-1] * trig * (times[beyond] - p.t[-1])
    return np.asarray(out, dtype=float)


def route_from_reference(reference: Reference, start: float, end: float,
                         step: float = 10.0) -> tuple[Route, float]:
    """The route (collinear samples merged) and the mean speed (m/s) of a nominal
    reference sampled from ``start`` to ``end`` (s) every ``step`` s."""
    times = np.arange(start, end + step, step)
    states = reference.states(times)
    speed = float(np.mean(np.hypot(states[:, 3], states[:, 4])))
    return Route(states[:, 0:2]), speed
