"""A target that runs the whole vesselmpc controller (``planner = true`` on a target
with ``controller = "nmpc"`` and ``avoid = true``).

The target is then a second own ship: its controller is a
:class:`~vesselmpc.sim.ship_controller.Controller` built from the scenario as that
ship sees it (:func:`target_scenario`: the target as own ship on its course line or
waypoints, the own ship as its one target), with the same ``[controller]``,
``[collision]`` (the COLREGs planner above the NMPC) and ``[intent]`` sections. It sees
the own ship as measured, as an NMPC target does; with ``[intent]`` its planner
predicts the own ship along the route the own ship broadcasts
(:mod:`vesselmpc.sim.intent`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.result import ControlStep
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError
from vesselmpc.planning.planner import ScenarioPlanner
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim import build
from vesselmpc.sim.controlled_target import ControlledTarget
from vesselmpc.sim.ship_controller import Controller
from vesselmpc.targets.motion import TargetShip

OWN_SHIP_ID = "own ship"
"""The id under which a planned target knows the own ship."""


def target_scenario(scenario: Scenario, i: int) -> Scenario:
    """The scenario as target ``i`` sees it: the target is the own ship (its vessel,
    start, domain, course line or waypoints at its speed), the own ship its one
    scripted target ``"own ship"`` (what its planner knows in advance: id and domain)."""
    cfg = scenario.targets[i]
    data: dict[str, Any] = scenario.model_dump(mode="json")
    if cfg.waypoints is not None:
        start = cfg.waypoints[0]
        d = (cfg.waypoints[1][0] - start[0], cfg.waypoints[1][1] - start[1])
        course = math.atan2(d[1], d[0])
        waypoints = [list(p) for p in cfg.waypoints]
    else:
        if cfg.north is None or cfg.east is None or cfg.course_deg is None:
            raise ConfigError(f"targets.{i}", "needs north, east and course_deg")
        course = math.radians(cfg.course_deg)
        start = [cfg.north, cfg.east]
        reach = cfg.speed * (scenario.scenario.duration
                             + 2 * scenario.controller.horizon.duration) + 1000.0
        waypoints = [start, [start[0] + reach * math.cos(course),
                             start[1] + reach * math.sin(course)]]
    own = scenario.own_ship
    domain = cfg.domain if cfg.domain is not None else own.domain
    data["own_ship"] = {"vessel": cfg.vessel,
                        "initial": {"north": float(start[0]), "east": float(start[1]),
                                    "heading_deg": math.degrees(course),
                                    "surge": cfg.speed},
                        "domain": domain.model_dump(mode="json")}
    data["plant"] = {"vessel": cfg.vessel, "dt": scenario.plant.dt}
    data["reference"] = {"type": "waypoints", "waypoints": waypoints, "speed": cfg.speed,
                         "start_time": cfg.start_time}
    data["targets"] = [{"id": OWN_SHIP_ID, "vessel": own.vessel,
                        "north": own.initial.north, "east": own.initial.east,
                        "course_deg": own.initial.heading_deg,
                        "speed": max(own.initial.surge, 0.0),
                        "domain": own.domain.model_dump(mode="json")}]
    data["target_link"] = None
    data["environment"] = {}
    data["sensors"] = {}
    data["published"] = {}
    data["origin"] = None if scenario.origin is None else data["origin"]
    return Scenario.model_validate(data)


@dataclass
class PlannedShip:
    """A target's whole controller, as :class:`ControlledTarget` drives it."""

    ctl: Controller

    @property
    def planner(self) -> ScenarioPlanner:
        """The target's COLREGs planner."""
        if self.ctl.planning is None:
            raise ConfigError("targets.planner", "needs collision.mode = 'planned'")
        return self.ctl.planning.planner

    @property
    def description(self) -> OcpDescription:
        return self.ctl.description

    def step(self, t: float, x: FloatArray, targets: Sequence[TargetTrack] = ()) -> ControlStep:
        """One step at ``t`` (s) from the target's state, seeing the own ship."""
        return self.ctl.advance(t, x, list(targets))


def world_targets(scenario: Scenario, backend: str) -> list[TargetShip | ControlledTarget]:
    """The scenario's targets (:func:`~vesselmpc.sim.build.build_targets`), those with
    ``planner = true`` running the whole controller."""
    return build.build_targets(scenario, backend, lambda i: PlannedShip(
        Controller(target_scenario(scenario, i), backend, capture_output=False)))
