"""What the planner decided: the behaviour, its predicted trajectory and why."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from vesselmpc.conventions import FloatArray


@dataclass(frozen=True)
class PlannedTrajectory:
    """The chosen behaviour's predicted own-ship motion.

    Attributes:
        t: absolute times, s, ``(T+1,)``.
        north, east: m; ``course``: rad (continuous); ``speed``: m/s; ``rate``: rad/s.
    """

    t: FloatArray
    north: FloatArray
    east: FloatArray
    course: FloatArray
    speed: FloatArray
    rate: FloatArray


@dataclass(frozen=True)
class Decision:
    """One planner step.

    Attributes:
        t: time of the decision, s.
        course_offset: chosen course offset, rad (+ starboard).
        speed_factor: chosen speed factor.
        manoeuvring: False on the nominal behaviour (following the route).
        situations: held situation label per target id.
        engaged: ids of the targets the decision is made for.
        reason: one line for a navigator.
        cost: the chosen behaviour's cost.
        trajectory: its predicted motion (the NMPC's modified reference).
        compute_time: wall time of the step, s.
        cpu_time: CPU time of the step (this process), s.
    """

    t: float
    course_offset: float
    speed_factor: float
    manoeuvring: bool
    situations: dict[str, str]
    engaged: tuple[str, ...]
    reason: str
    cost: float
    trajectory: PlannedTrajectory
    compute_time: float
    cpu_time: float = 0.0

    @property
    def course(self) -> float:
        """Planned course now (rad, continuous)."""
        return float(self.trajectory.course[0])

    def record(self) -> dict[str, Any]:
        """JSON-able summary (degrees in ``*_deg``)."""
        return {"t_s": self.t, "course_offset_deg": math.degrees(self.course_offset),
                "speed_factor": self.speed_factor, "manoeuvring": self.manoeuvring,
                "situations": dict(self.situations), "engaged": list(self.engaged),
                "reason": self.reason, "cost": self.cost}
