"""The scenario file schema (TOML), validated with pydantic.

Every section forbids unknown keys, so a misspelled key is an error that names it.
Angles are given in degrees in fields named ``*_deg`` (and angular rates in
``*_deg_s``); everything else is SI. :func:`vesselmpc.scenario.loader.load_scenario` reads a
file, applies ``--set`` overrides and validates; the reference of every field is
generated from :class:`Scenario` down into ``docs/scenario-reference.md``.

This module holds the top level (:class:`Scenario`, ``[scenario]``, ``[origin]``,
``[published]``) and the checks across sections; the sections are in the modules of
:mod:`vesselmpc.scenario` named for them: :mod:`~vesselmpc.scenario.ships`,
:mod:`~vesselmpc.scenario.environment`, :mod:`~vesselmpc.scenario.controller`,
:mod:`~vesselmpc.scenario.collision` and :mod:`~vesselmpc.scenario.targets`.
"""

from __future__ import annotations

import difflib
from typing import Annotated, Any

from pydantic import Field, model_validator

from vesselmpc.charts.schema import ChartConfig
from vesselmpc.geodesy import LocalFrame
from vesselmpc.models.library import vessel_names
from vesselmpc.planning.received_routes import IntentSettings
from vesselmpc.scenario.collision import CollisionConfig
from vesselmpc.scenario.controller import ControllerConfig
from vesselmpc.scenario.environment import EnvironmentConfig
from vesselmpc.scenario.fields import Longitude
from vesselmpc.scenario.geodetic import resolve_geodetic
from vesselmpc.scenario.live import LiveConfig
from vesselmpc.scenario.ships import (
    OwnShip,
    Plant,
    VesselConfig,
    VirtualVesselReference,
    WaypointsReference,
)
from vesselmpc.scenario.targets import TargetConfig, TargetLinkConfig
from vesselmpc.sensors.suite import Sensors
from vesselmpc.validation import Finite, Positive, Strict


class GeoOrigin(Strict):
    """Where the scenario's NED origin (north = east = 0) is on the earth (WGS-84, deg).

    With it, positions may be given in lat/lon (``lat_deg``/``lon_deg``,
    ``waypoints_deg``), converted to NED by pymap3d on the tangent plane here
    (:mod:`vesselmpc.scenario.geodetic`); plots label lat/lon beside the metres, and the AIS
    link (``[target_link]``) codes positions around it.
    """

    lat_deg: Annotated[float, Field(ge=-85.0, le=85.0)]
    lon_deg: Longitude

    def frame(self) -> LocalFrame:
        """The local NED frame at the origin."""
        return LocalFrame(self.lat_deg, self.lon_deg)


class Published(Strict):
    """Figures the source publishes for this scenario, shown beside ours in reports."""

    min_distance_m: Finite | None = None
    integral_tracking_error: Finite | None = None
    integral_tracking_error_without_observer: Finite | None = None
    steady_state_position_error_m: Finite | None = None
    max_solve_time_ms: Finite | None = None
    note: str = ""


class ScenarioInfo(Strict):
    """Name, description and length of the run."""

    name: str
    description: str = ""
    duration: Positive
    source: str = ""


class Scenario(Strict):
    """A complete closed-loop scenario."""

    scenario: ScenarioInfo
    origin: GeoOrigin | None = None
    vessels: dict[str, VesselConfig] = {}
    own_ship: OwnShip = OwnShip()
    plant: Plant = Plant()
    reference: VirtualVesselReference | WaypointsReference = Field(discriminator="type")
    environment: EnvironmentConfig = EnvironmentConfig()
    controller: ControllerConfig = ControllerConfig()
    collision: CollisionConfig | None = None
    chart: ChartConfig | None = None
    targets: list[TargetConfig] = []
    target_link: TargetLinkConfig | None = None
    intent: IntentSettings | None = None
    sensors: Sensors = Sensors()
    live: LiveConfig | None = None
    published: Published = Published()

    @model_validator(mode="before")
    @classmethod
    def _geodetic(cls, data: Any) -> Any:
        return resolve_geodetic(data)

    def frame(self) -> LocalFrame:
        """Where the NED origin is on the earth: ``[origin]``, else the AIS link's
        ``origin_lat_deg``/``origin_lon_deg`` (their defaults without a link)."""
        if self.origin is not None:
            return self.origin.frame()
        link = self.target_link or TargetLinkConfig()
        return LocalFrame(link.origin_lat_deg, link.origin_lon_deg)

    def _intent_consistency(self) -> None:
        """``[intent]`` and the targets' ``intent`` keys (docs/intent.md)."""
        exchange = self.intent is not None and self.intent.exchange
        planned = (self.collision is not None and self.collision.enabled
                   and self.collision.mode == "planned")
        for i, t in enumerate(self.targets):
            if t.planner and not planned:
                raise ValueError(f"targets.{i}.planner: the target runs the COLREGs "
                                 "planner of [collision]; it needs collision.mode = 'planned'")
        for i, t in enumerate(self.targets):
            if t.intent is None:
                continue
            if t.controller != "nmpc":
                raise ValueError(f"targets.{i}.intent: only a target that runs vesselmpc "
                                 "(controller = 'nmpc') broadcasts its route")
            if not exchange:
                raise ValueError(f"targets.{i}.intent: needs [intent] with exchange = true")
        if exchange and (self.collision is None or not self.collision.enabled
                         or self.collision.mode != "planned"):
            raise ValueError("intent.exchange: the received routes are used by the COLREGs "
                             "planner; it needs an enabled [collision] with mode = 'planned'")

    @model_validator(mode="after")
    def _consistency(self) -> Scenario:
        known = sorted(set(vessel_names()) | set(self.vessels))
        uses = [("own_ship.vessel", self.own_ship.vessel), ("plant.vessel", self.plant.vessel)]
        uses += [(f"targets.{i}.vessel", t.vessel) for i, t in enumerate(self.targets)]
        for where, name in uses:
            if name is not None and name not in known:
                close = difflib.get_close_matches(name, known, n=1)
                hint = f" (did you mean {close[0]}?)" if close else ""
                raise ValueError(f"{where}: unknown vessel {name!r}{hint}; choose one of "
                                 f"{known} or define it under [vessels.NAME]")
        obs = self.controller.observer
        if self.sensors.force and obs.enabled and obs.type == "discrete":
            raise ValueError("sensors.force: the discrete observer is updated by the "
                             "controller with the commanded input; use "
                             "controller.observer.type = 'continuous' with a force sensor")
        link = self.target_link
        if link is not None and link.enabled and (
                not self.targets or self.collision is None or not self.collision.enabled):
            raise ValueError("target_link: the targets reach the controller through AIS "
                             "for collision avoidance; it needs [[targets]] and an enabled "
                             "[collision] (or set target_link.enabled = false)")
        if link is not None and self.origin is not None and (
                {"origin_lat_deg", "origin_lon_deg"} & link.model_fields_set) and (
                link.origin_lat_deg, link.origin_lon_deg) != (self.origin.lat_deg,
                                                              self.origin.lon_deg):
            raise ValueError("target_link.origin_lat_deg: the scenario has an [origin]; "
                             "leave the link's origin out (it codes around [origin])")
        self._intent_consistency()
        ids = [t.id for t in self.targets]
        if len(ids) != len(set(ids)):
            raise ValueError(f"targets: ids must be unique, got {ids}")
        if self.collision is not None and self.collision.enabled:
            # every domain the run will use, built once here so that a missing size is
            # an error naming its field (raises ConfigError)
            self.own_ship.domain.build(self.collision.domain, "own_ship.domain")
            for i, target in enumerate(self.targets):
                if target.domain is not None:
                    target.domain.build(self.collision.domain, f"targets.{i}.domain")
            max_t = self.collision.max_targets
            if max_t is not None and len(self.targets) > max_t:
                raise ValueError(f"collision.max_targets = {max_t} but {len(self.targets)} "
                                 "targets are defined")
        return self
