"""Build the COLREGs planner of a scenario (``collision.mode = "planned"``).

Kept apart from :mod:`vesselmpc.sim.build` so that the planning layer plugs into the
closed loop in one place: :func:`build_planning` returns the planner and the
reference adapter the NMPC follows instead of the scenario's reference.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

from vesselmpc.colav.colregs import ColregsConfig
from vesselmpc.colav.domains import Domain
from vesselmpc.conventions import FloatArray
from vesselmpc.guidance import WaypointReference
from vesselmpc.guidance.base import Reference
from vesselmpc.models.parameters import VesselSpec
from vesselmpc.planning.decision import Decision
from vesselmpc.planning.planner import PlannerTarget, ScenarioPlanner
from vesselmpc.planning.reference import PlannedReference, route_from_reference
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings
from vesselmpc.scenario import schema
from vesselmpc.scenario.chart import scenario_field
from vesselmpc.scenario.collision import PlannerConfig
from vesselmpc.scenario.ships import WaypointsReference


class _TargetData(Protocol):
    @property
    def id(self) -> str: ...

    @property
    def domain(self) -> Domain | None: ...


@dataclass
class PlanningSetup:
    """The planner and the reference the NMPC follows in planned mode."""

    planner: ScenarioPlanner
    reference: PlannedReference
    _behaviour: tuple[float, float, bool] | None = field(default=None, init=False)

    def plan(self, t: float, own_state: FloatArray, target_rows: FloatArray) -> bool:
        """Plan at ``t`` (s) and hand the chosen trajectory to the reference; True when
        the behaviour changed (a new manoeuvre: the NMPC should restart its iterate
        from it, :meth:`~vesselmpc.control.controller.NMPCController.
        restart_from_reference`)."""
        return self.apply(self.planner.plan(t, own_state, target_rows))

    def apply(self, decision: Decision) -> bool:
        """Hand ``decision``'s trajectory to the reference (a decision made here or by
        a planner elsewhere, :mod:`vesselmpc.live.planner_process`); True when the
        behaviour changed."""
        self.reference.set_plan(decision.trajectory)
        behaviour = (decision.course_offset, decision.speed_factor, decision.manoeuvring)
        changed = self._behaviour is not None and behaviour != self._behaviour
        self._behaviour = behaviour
        return changed


def planner_settings(cfg: PlannerConfig) -> PlannerSettings:
    """The runtime settings of a ``[collision.planner]`` section."""
    return PlannerSettings(
        horizon=cfg.horizon, time_step=cfg.time_step,
        course_offsets=tuple(math.radians(d) for d in cfg.course_offsets_deg),
        speed_factors=tuple(cfg.speed_factors), action_tcpa=cfg.action_tcpa,
        action_range=cfg.action_range, group_tcpa=cfg.group_tcpa,
        pass_margin=cfg.pass_margin, give_way_pass_margin=cfg.give_way_pass_margin,
        latest_action_tcpa=cfg.latest_action_tcpa, give_way_due_range=cfg.give_way_due_range,
        min_give_way_offset=math.radians(cfg.min_give_way_offset_deg),
        min_head_on_offset=math.radians(cfg.min_head_on_offset_deg),
        stand_on_action_tcpa=cfg.stand_on_action_tcpa,
        stand_on_action_range=cfg.stand_on_action_range, release_range=cfg.release_range,
        turn_rate=math.radians(cfg.turn_rate_deg_s),
        course_time_constant=cfg.course_time_constant,
        speed_time_constant=cfg.speed_time_constant, acceleration=cfg.acceleration,
        lookahead=cfg.lookahead, max_intercept=math.radians(cfg.max_intercept_deg),
        clear_intercept=math.radians(cfg.clear_intercept_deg),
        manoeuvre=cfg.manoeuvre, change_course=math.radians(cfg.change_course_deg),
        change_speed=cfg.change_speed,
        hold_time=cfg.hold_time, land_hysteresis=cfg.land_hysteresis,
        weights=cfg.weights, target_motion=cfg.target_motion)


def build_planning(scenario: schema.Scenario, vessel: VesselSpec, nominal: Reference,
                   targets: Sequence[_TargetData]) -> PlanningSetup | None:
    """The planner of ``scenario``, or None (no collision avoidance, or source mode)."""
    cfg = scenario.collision
    if cfg is None or not cfg.enabled or cfg.mode != "planned":
        return None
    settings = planner_settings(cfg.planner)
    ref = scenario.reference
    if isinstance(nominal, WaypointReference) and isinstance(ref, WaypointsReference):
        route, speed = Route(ref.waypoints), float(ref.speed)
    else:
        end = scenario.scenario.duration + settings.horizon
        route, speed = route_from_reference(nominal, 0.0, end)
    own = scenario.own_ship.domain
    axes = None
    if cfg.domain == "ellipse" and own.semi_major is not None and own.semi_minor is not None:
        axes = (own.semi_major, own.semi_minor)
    statics = []
    for t in targets:
        dom = t.domain
        statics.append(PlannerTarget(t.id, None if dom is None else dom.radius,
                                     None if dom is None else dom.semi_major,
                                     None if dom is None else dom.semi_minor))
    colregs: ColregsConfig = cfg.colregs.build()
    planner = ScenarioPlanner(
        route, speed, statics, own_radius=own.radius if axes is None else None,
        own_axes=axes, safety_distance=cfg.safety_distance, settings=settings,
        colregs=colregs, hazards=scenario_field(scenario), robust=cfg.robust)
    return PlanningSetup(planner=planner, reference=PlannedReference(vessel, nominal))
