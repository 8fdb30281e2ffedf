"""Scenario section ``[collision]``: the COLREGs planner above the NMPC, the COLREGs
classifier and side constraint, and the NMPC's domains and target slots."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from vesselmpc.colav import colregs, domains
from vesselmpc.control.ocp import CheckPoints, CollisionSettings, HardPenalty, TargetSlots
from vesselmpc.planning.robust import RobustMargin
from vesselmpc.planning.settings import CostWeights
from vesselmpc.planning.target_motion import TargetMotionSettings
from vesselmpc.scenario.fields import TurnRateDegS
from vesselmpc.validation import Finite, NonNegative, Positive, Strict

_COLREGS = colregs.ColregsConfig()
SectorDeg = Annotated[float, Field(ge=0.0, lt=math.degrees(colregs.SECTOR_LIMIT),
                                   allow_inf_nan=False)]
"""An angle of the COLREGs classifier, deg (the runtime bound, in degrees)."""
_COLLISION = CollisionSettings()
AlterationDeg = Annotated[float, Field(ge=0.0, le=90.0)]
"""A least course alteration of the planner, deg."""
InterceptDeg = Annotated[float, Field(gt=0.0, le=90.0)]
"""An intercept angle of the line-of-sight return to the route, deg."""


class ColregsSection(Strict):
    """COLREGs: side constraint (7.15) and the situation classifier's thresholds.

    Builds :class:`vesselmpc.colav.colregs.ColregsConfig` (its defaults): ``risk_distance``
    is its DCPA threshold (m), ``risk_time`` its TCPA horizon (s).
    """

    enabled: bool = _COLREGS.enabled
    overtaking_side: Literal["starboard", "port"] = _COLREGS.overtaking_side
    form: Literal["track", "heading"] = _COLREGS.form
    stand_on_action_time: NonNegative = _COLREGS.stand_on_action_time
    risk_distance: Positive = _COLREGS.dcpa_threshold
    risk_time: Positive = _COLREGS.tcpa_horizon
    head_on_sector_deg: SectorDeg = round(math.degrees(_COLREGS.ahead_tolerance), 9)
    reciprocal_tolerance_deg: SectorDeg = round(math.degrees(_COLREGS.reciprocal_tolerance), 9)

    def build(self) -> colregs.ColregsConfig:
        """The runtime settings (SI units, rad)."""
        return colregs.ColregsConfig(
            ahead_tolerance=math.radians(self.head_on_sector_deg),
            reciprocal_tolerance=math.radians(self.reciprocal_tolerance_deg),
            dcpa_threshold=self.risk_distance, tcpa_horizon=self.risk_time,
            enabled=self.enabled, overtaking_side=self.overtaking_side, form=self.form,
            stand_on_action_time=self.stand_on_action_time)


class PlannerConfig(Strict):
    """The COLREGs planner above the NMPC (``collision.mode = "planned"``).

    A scenario-based planner (docs/planning.md): behaviours ``course_offsets_deg`` x
    ``speed_factors`` simulated over ``horizon`` s against all targets; a target is
    acted on once its pass on the route comes inside the domain contact distance plus
    ``pass_margin`` (m; ``give_way_pass_margin`` for a ship own ship keeps out of the
    way of: head-on, crossing give-way, overtaking; the passing distance kept from
    it, and the one that makes the planner act) within ``action_tcpa`` s and ``action_range`` m (the
    alteration for such a ship may wait while a readily apparent one would pass much
    wider, until ``latest_action_tcpa`` s before the pass; never at the default, 600 s);
    while one is,
    every target whose pass does so within ``group_tcpa`` s (at any range) is engaged
    with it (while a stand-on ship is engaged and not yet free to act, own ship keeps
    her course and speed until one of the ships she gives way to has its pass within
    ``action_tcpa`` s and is within ``give_way_due_range`` m). Course alterations are
    at least ``min_give_way_offset_deg`` (crossing give-way, overtaking) and
    ``min_head_on_offset_deg`` (head-on); a stand-on ship acts only when the pass is
    ``stand_on_action_tcpa`` s away and the target within ``stand_on_action_range`` m
    (or the pass half that time away) (rule 17(a)(ii)/(b)). ``turn_rate_deg_s``,
    ``course_time_constant``, ``speed_time_constant`` (s) and ``acceleration`` (m/s^2)
    shape the own-ship response model; ``lookahead`` (m) and ``max_intercept_deg`` the
    line-of-sight return to the route (``clear_intercept_deg`` once no target is
    engaged, in open water). ``manoeuvre = "committed"``: one alteration per
    encounter, held until every ship it was made for is past and clear, decided again
    only when it no longer keeps the passing distance, a ship joins that it does not
    clear, or a ship's course or speed changes by more than ``change_course_deg`` /
    ``change_speed`` (m/s; the same thresholds tell whether a give-way ship has acted,
    rule 17(a)(ii)); with a chart the planner takes ``"eased"`` and ``pass_margin``
    for every ship (a fairway is narrower than the passing distance); ``"eased"``:
    the earlier policy, a behaviour held ``hold_time``
    s and then re-chosen (easing, the parallel track). With a chart, a behaviour
    other than the one held and the route is taken only if its path keeps
    ``land_hysteresis`` m more than the
    safety distance off the hazards. ``[collision.planner.target_motion]``: the
    targets' rate-of-turn estimate from their reports, the bounded prediction of a turn
    in progress and its further hypotheses (the turn cut short to ``turn_fractions``
    of it, 0 = straight on; the worst of them is scored).
    """

    horizon: Annotated[float, Field(ge=60.0, le=3600.0)] = 900.0
    time_step: Annotated[float, Field(ge=1.0, le=60.0)] = 10.0
    course_offsets_deg: Annotated[list[Annotated[float, Field(ge=-180.0, le=180.0)]],
                                  Field(min_length=1, max_length=61)] = [
        float(d) for d in range(-90, 91, 15)]
    speed_factors: Annotated[list[Annotated[float, Field(ge=0.0, le=1.0)]],
                             Field(min_length=1, max_length=5)] = [1.0, 0.5, 0.4, 0.0]
    action_tcpa: Positive = 580.0
    action_range: Positive = 5000.0
    group_tcpa: Positive = 720.0
    pass_margin: NonNegative = 150.0
    give_way_pass_margin: NonNegative = 400.0
    latest_action_tcpa: NonNegative = 600.0
    give_way_due_range: Positive = 5000.0
    min_give_way_offset_deg: AlterationDeg = 30.0
    min_head_on_offset_deg: AlterationDeg = 20.0
    stand_on_action_tcpa: NonNegative = 240.0
    stand_on_action_range: NonNegative = 1100.0
    release_range: NonNegative = 500.0
    turn_rate_deg_s: TurnRateDegS = 1.0
    course_time_constant: Positive = 15.0
    speed_time_constant: Positive = 60.0
    acceleration: Positive = 0.05
    lookahead: Positive = 400.0
    max_intercept_deg: InterceptDeg = 30.0
    clear_intercept_deg: InterceptDeg = 45.0
    manoeuvre: Literal["committed", "eased"] = "committed"
    change_course_deg: Annotated[float, Field(gt=0.0, le=90.0)] = 10.0
    change_speed: Positive = 1.0
    hold_time: NonNegative = 120.0
    land_hysteresis: NonNegative = 15.0
    weights: CostWeights = CostWeights()
    target_motion: TargetMotionSettings = TargetMotionSettings()

    @model_validator(mode="after")
    def _behaviours(self) -> PlannerConfig:
        if 0.0 not in self.course_offsets_deg:
            raise ValueError("course_offsets_deg must contain 0 (the nominal behaviour)")
        if 1.0 not in self.speed_factors:
            raise ValueError("speed_factors must contain 1 (the route speed)")
        if self.time_step > self.horizon:
            raise ValueError("time_step must not exceed horizon")
        return self


DEFAULT_SLOTS = {"planned": 5, "source": 10}
"""``collision.max_slots`` when the scenario does not set it, by ``collision.mode``."""


class CollisionConfig(Strict):
    """Collision avoidance: the planner above the NMPC and the NMPC's domains (chapter 7).

    ``mode = "planned"`` (default): the COLREGs planner (``[collision.planner]``)
    decides the manoeuvre and hands the NMPC a modified reference; the NMPC keeps its
    hard domain constraints as the last line of defence. ``mode = "source"``: the
    source's single NMPC does all collision avoidance on the scenario's reference.

    Builds :class:`vesselmpc.control.ocp.CollisionSettings` (its defaults);
    ``max_targets`` defaults to the number of targets, ``check_points`` to 1 for
    circles and 3 for ellipses. ``safety_distance`` is D_s between the domains (m).
    ``max_slots`` caps the target slots of the generated solver (the step's cost is
    bounded whatever the traffic): the most urgent of the targets that can come
    within reach during the horizon get them (:mod:`vesselmpc.planning.selection`).
    Its default depends on the mode: 10 in source mode, where the NMPC alone avoids
    every target; 5 in planned mode, where the planner keeps every target clear and
    the slots are the last line of defence against the most urgent ones (each slot
    costs about a tenth of the QP with ten: docs/benchmarks.md);
    ``screening_speed`` (m/s) is the own ship's top speed assumed by that screening
    (keep it at or above what the ship can reach).
    """

    enabled: bool = True
    mode: Literal["planned", "source"] = "planned"
    planner: PlannerConfig = PlannerConfig()
    domain: Literal["circle", "ellipse"] = "circle"
    safety_distance: NonNegative = 20.0
    max_targets: TargetSlots | None = None
    max_slots: TargetSlots | None = None
    screening_speed: Positive = 10.0
    check_points: CheckPoints | None = None
    margin: NonNegative = _COLLISION.margin
    min_surge_speed: Finite | None = _COLLISION.min_surge_speed
    ellipse_constraint: Literal["minkowski", "prop71"] = "minkowski"
    hard_penalty: HardPenalty = _COLLISION.hard_penalty
    colregs_penalty: NonNegative = _COLLISION.colregs_penalty
    colregs: ColregsSection = ColregsSection()
    robust: RobustMargin = RobustMargin()

    @property
    def slot_cap(self) -> int:
        """``max_slots``, or the mode's default (:data:`DEFAULT_SLOTS`)."""
        return self.max_slots if self.max_slots is not None else DEFAULT_SLOTS[self.mode]

    def build(self, n_targets: int) -> CollisionSettings:
        """The OCP's collision settings for a scenario of ``n_targets`` targets."""
        shape = domains.DomainShape(self.domain)
        check_points = self.check_points
        if check_points is None:
            check_points = 1 if shape is domains.DomainShape.CIRCLE else 3
        return CollisionSettings(
            domain=shape,
            max_targets=min(self.max_targets or max(1, n_targets), self.slot_cap),
            check_points=check_points, margin=self.margin, hard_penalty=self.hard_penalty,
            colregs_penalty=self.colregs_penalty, min_surge_speed=self.min_surge_speed,
            ellipse_constraint=self.ellipse_constraint)
