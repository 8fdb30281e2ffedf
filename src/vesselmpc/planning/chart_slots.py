"""Static obstacles into the NMPC: the half-plane slots, filled every step.

:class:`ChartSlots` wraps the target planner (:class:`~vesselmpc.planning.slots.
CollisionAvoidance`) and, after it has written the target slots, writes the
obstacle slots of the stage parameters from :func:`vesselmpc.charts.fill_slots`
around the predicted own path: the previous plan shifted by the samples since it
was made (the reference on the first step and after the plan is used up), so each
stage's free convex region contains the path the solver starts from (docs/theory.md,
"Static obstacles"). Stages whose seed lies inside a buffered hazard (an escape
plane) are counted: the plan runs into the safety zone there.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vesselmpc.charts.field import ObstacleField
from vesselmpc.charts.halfplanes import fill_slots, load_kernel
from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.controller import TargetPlanner
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.conventions import FloatArray, StateIndex
from vesselmpc.errors import ConfigError

_POS = slice(StateIndex.X, StateIndex.Y + 1)


class ChartSlots:
    """A :class:`~vesselmpc.control.controller.TargetPlanner` that adds the chart.

    Args:
        targets: the planner of the target slots (its ``update``/``fill`` run first).
        description: the OCP (its layout has ``n_obstacle_slots`` > 0).
        field: the buffered hazards of the scenario's chart.
        reach_m: boundary farther than this from the predicted path is not seen, m.

    Counters: ``escape_steps`` (steps whose predicted path entered a buffered hazard),
    ``escape_stages`` (stages with an escape plane, summed over the steps).
    """

    def __init__(self, targets: TargetPlanner, description: OcpDescription,
                 field: ObstacleField, reach_m: float) -> None:
        self.layout = description.layout
        if self.layout.n_obstacle_slots == 0:
            raise ConfigError("collision.obstacle_slots", "the OCP has no obstacle slots")
        self.targets = targets
        self.field = field
        self.reach_m = reach_m
        self.sample_time = description.horizon.sample_time
        self._plan: FloatArray | None = None  # (N + 1, 2) positions of the last good plan
        self._plan_time = 0.0
        self.escape_steps = 0
        self.escape_stages = 0
        load_kernel()

    def update(self, t: float, x: FloatArray, targets: Sequence[TargetTrack]) -> object:
        return self.targets.update(t, x, targets)

    def observe(self, t: float, plan: FloatArray, good: bool) -> None:
        """The plan (``(N + 1, >= 2)`` states) of the solve at ``t``, if it was used."""
        if good and np.all(np.isfinite(plan[:, _POS])):
            self._plan = np.array(plan[:, _POS], dtype=float)
            self._plan_time = t

    def predicted_positions(self, t: float, reference: FloatArray) -> FloatArray:
        """``(N + 1, 2)`` predicted own positions for a solve at ``t``: the last plan
        shifted to ``t`` (its end extended at its last velocity), else ``reference``."""
        n = len(reference)
        if self._plan is None:
            return reference
        shift = round((t - self._plan_time) / self.sample_time)
        if shift >= n - 1:
            self._plan = None
            return reference
        kept = self._plan[shift:]
        step = kept[-1] - kept[-2] if len(kept) > 1 else np.zeros(2)
        extra = kept[-1] + np.outer(np.arange(1, n - len(kept) + 1), step)
        return np.vstack([kept, extra])

    def fill(self, t: float, x: FloatArray, stage_times: FloatArray,
             params: FloatArray) -> None:
        self.targets.fill(t, x, stage_times, params)
        lay = self.layout
        ref = params[:, lay.X_REF][:, _POS]
        positions = self.predicted_positions(t, ref)
        positions = positions.copy()
        positions[0] = x[_POS]
        slots = fill_slots(self.field, positions, lay.n_obstacle_slots, self.reach_m)
        planes = slots.as_parameters()
        params[:, lay.OBSTACLES] = planes
        # node k closes interval k - 1: stage k - 1's planes (stage 0's node is off)
        params[1:, lay.PREVIOUS_OBSTACLES] = planes[:-1]
        params[0, lay.PREVIOUS_OBSTACLES] = 0.0
        escapes = int(np.count_nonzero(np.any(slots.active & (slots.distance < 0), axis=1)))
        self.escape_stages += escapes
        self.escape_steps += int(escapes > 0)
