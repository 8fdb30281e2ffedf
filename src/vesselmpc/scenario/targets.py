"""Scenario sections of the target ships: ``[[targets]]`` (scripted or NMPC-driven, with
unannounced manoeuvres) and ``[target_link]`` (the targets seen only through AIS)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from vesselmpc.ais.inflation import AgeInflation
from vesselmpc.ais.link import LinkConfig, Probability
from vesselmpc.ais.tracker import TrackerConfig
from vesselmpc.scenario.fields import Latitude, LatLon, Longitude, TurnRateDegS, Vector2
from vesselmpc.scenario.ships import ShipDomain
from vesselmpc.validation import Finite, NonNegative, Positive, Strict

_LINK = LinkConfig()
_TRACKER = TrackerConfig()
_INFLATION = AgeInflation()


class ManoeuvreConfig(Strict):
    """An unannounced manoeuvre of a scripted target: from ``t_s`` (s) its course turns
    by ``course_change_deg`` (+ starboard) at ``rate_deg_s`` and its speed goes to
    ``speed_factor`` times the speed it had, linearly over the same time (at least
    ``speed_change_time`` s)."""

    t_s: NonNegative
    course_change_deg: Annotated[float, Field(ge=-180.0, le=180.0)] = 0.0
    speed_factor: Annotated[float, Field(ge=0.0, le=5.0)] = 1.0
    rate_deg_s: TurnRateDegS = 1.0
    speed_change_time: Positive = 30.0


class TargetConfig(Strict):
    """A target ship: constant velocity from a start state, or waypoints at a speed.

    Give either (``north``, ``east``, ``course_deg``, ``speed``) or (``waypoints``,
    ``speed``); with ``[origin]``, ``lat_deg``/``lon_deg`` and ``waypoints_deg``
    ([lat, lon] deg) may stand for ``north``/``east`` and ``waypoints``. The domain
    defaults to the own ship's. With ``controller = "nmpc"``
    the target is a simulated ship of its own, tracking that course (or those
    waypoints) with an NMPC of the own ship's settings (the source's head-on setting:
    an NMPC target without collision avoidance), and, with ``avoid = true``, avoiding
    the own ship with its own COLREGs classifier. Two avoiding NMPCs work in
    crossings; head-on they both turn away far and relabel the encounter on the way
    (safe, but not a clean port-to-port pass): see docs/theory.md. ``manoeuvres``:
    course and speed changes of a scripted constant-velocity target that it does not
    announce (the controller sees them only in the reports that follow). ``ais_class``
    ("A" or "B") is its AIS station class under ``[target_link]`` (default: the
    link's ``station_class``). ``intent`` (with ``[intent]``, for a target with
    ``controller = "nmpc"``; default "honest"): "honest" broadcasts its planned route,
    "liar" broadcasts a turn to starboard (``intent.liar_turn_deg``) and sails its own
    plan, "silent" broadcasts nothing (docs/intent.md). ``planner = true`` (with
    ``controller = "nmpc"``, ``avoid = true`` and ``collision.mode = "planned"``): the
    target runs the whole vesselmpc controller, the COLREGs planner above its NMPC, as
    the own ship does (it sees the own ship as its one target).
    """

    id: str
    vessel: str = "abdelaal2018"
    north: Finite | None = None
    east: Finite | None = None
    course_deg: Finite | None = None
    speed: NonNegative = 0.0
    waypoints: Annotated[list[Vector2], Field(min_length=2)] | None = None
    lat_deg: Latitude | None = None
    lon_deg: Longitude | None = None
    waypoints_deg: Annotated[list[LatLon], Field(min_length=2)] | None = None
    start_time: NonNegative = 0.0
    length: Positive | None = None
    beam: Positive | None = None
    domain: ShipDomain | None = None
    controller: Literal["none", "nmpc"] = "none"
    avoid: bool = False
    manoeuvres: list[ManoeuvreConfig] = []
    ais_class: Literal["A", "B"] | None = None
    intent: Literal["honest", "liar", "silent"] | None = None
    planner: bool = False

    @model_validator(mode="after")
    def _motion(self) -> TargetConfig:
        if self.manoeuvres and (self.controller != "none" or self.waypoints is not None):
            raise ValueError("manoeuvres: only for a scripted constant-velocity target "
                             "(north/east/course_deg, controller = 'none')")
        times = [m.t_s for m in self.manoeuvres]
        if times != sorted(times):
            raise ValueError("manoeuvres: give them in order of t_s")
        if self.planner and (self.controller != "nmpc" or not self.avoid):
            raise ValueError("planner: only for a target with controller = 'nmpc' and "
                             "avoid = true")
        if self.controller == "nmpc" and self.speed <= 0:
            raise ValueError("a target with controller = 'nmpc' needs speed > 0")
        scripted = [self.north, self.east, self.course_deg]
        if self.waypoints is None:
            if any(v is None for v in scripted):
                raise ValueError("give north, east and course_deg (or waypoints)")
        elif any(v is not None for v in scripted):
            raise ValueError("give either waypoints or north/east/course_deg, not both")
        elif self.speed <= 0:
            raise ValueError("a target on waypoints needs speed > 0")
        return self


class TargetLinkConfig(Strict):
    """Targets through AIS: the controller sees the targets ONLY through encoded AIS
    sentences (pyais), lost with probability ``dropout``, delivered ``latency`` (+ up
    to ``latency_jitter``) s late, decoded and tracked (:mod:`vesselmpc.ais.link`).

    Each target reports at its ITU-R M.1371-5 interval for ``station_class`` (or its
    own ``targets.N.ais_class``); ``seed`` draws the losses and jitter. ``compensate``:
    dead-reckon tracks from the reports' message time (off: from their arrival).
    ``inflation_speed`` (m/s) grows each target's domain by that speed times the age
    of its last report, at most ``inflation_limit`` m (0: off,
    :class:`~vesselmpc.ais.inflation.AgeInflation`). Tracks without a report for
    ``stale_after`` s are dropped. Positions are coded in lat/lon around the
    scenario's ``[origin]``, else around ``origin_lat_deg``, ``origin_lon_deg``. Builds
    :class:`~vesselmpc.ais.link.LinkConfig` (its defaults).
    """

    enabled: bool = True
    station_class: Literal["A", "B"] = "A"
    latency: NonNegative = _LINK.latency
    latency_jitter: NonNegative = _LINK.latency_jitter
    dropout: Probability = _LINK.dropout
    seed: int = _LINK.seed
    compensate: bool = _LINK.compensate
    inflation_speed: NonNegative = _INFLATION.speed
    inflation_limit: NonNegative = _INFLATION.limit
    stale_after: Positive = _TRACKER.stale_after
    origin_lat_deg: Annotated[float, Field(ge=-85.0, le=85.0)] = 58.76
    origin_lon_deg: Annotated[float, Field(ge=-180.0, le=180.0)] = 10.49

    def build(self) -> LinkConfig:
        """The runtime link settings."""
        return LinkConfig(latency=self.latency, latency_jitter=self.latency_jitter,
                          dropout=self.dropout, seed=self.seed, compensate=self.compensate,
                          tracker=TrackerConfig(stale_after=self.stale_after))

    def inflation(self) -> AgeInflation:
        """The domain growth with track age."""
        return AgeInflation(self.inflation_speed, self.inflation_limit)
