"""The planner's behaviour set: course offsets times speed factors, plus the parallel
track (offset 0 held off the route until clear) as the last behaviour (rad, and
fractions of the route speed)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray
from vesselmpc.planning.settings import PlannerSettings


@dataclass(frozen=True)
class Behaviours:
    """The ``B`` behaviours the planner predicts and scores every step.

    Attributes:
        offsets: ``(B,)`` course offsets from the route's course, rad (+ starboard).
        factors: ``(B,)`` speed factors (1 = route speed).
        nominal_index: the behaviour that follows the route (offset 0, factor 1).
        parallel_index: the parallel track (offset 0 held until clear), the last one.
        nominal: ``(B,)`` True for the nominal behaviour only.
    """

    offsets: FloatArray
    factors: FloatArray
    nominal_index: int
    parallel_index: int
    nominal: BoolArray

    @classmethod
    def grid(cls, settings: PlannerSettings) -> Behaviours:
        """The grid of ``settings``' course offsets x speed factors, then the parallel
        track."""
        grid = [(o, f) for f in settings.speed_factors for o in settings.course_offsets]
        grid.append((0.0, 1.0))
        offsets = np.array([g[0] for g in grid], dtype=float)
        factors = np.array([g[1] for g in grid], dtype=float)
        nominal_index = int(np.flatnonzero((offsets == 0.0) & (factors == 1.0))[0])
        return cls(offsets=offsets, factors=factors, nominal_index=nominal_index,
                   parallel_index=len(grid) - 1,
                   nominal=np.arange(offsets.size) == nominal_index)
