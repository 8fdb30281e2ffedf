"""Settings of the encounter generator and the avoidability test (pydantic, strict).

Every section forbids unknown keys. Lengths in m, times in s, speeds in m/s, angles
in degrees in the fields named ``*_deg``. The distributions are documented in
docs/campaigns.md; all draws are uniform on the given ``[low, high]`` intervals.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from vesselmpc.charts.schema import ChartConfig
from vesselmpc.colav.domains import Domain, DomainPair, checked_axes
from vesselmpc.control.ocp import Horizon
from vesselmpc.errors import ConfigError
from vesselmpc.models.library import get_vessel, vessel_names
from vesselmpc.models.speed import too_fast, top_speed
from vesselmpc.sensors.suite import Sensors
from vesselmpc.validation import Finite, NonNegative, Positive, Strict

EncounterType = Literal["head_on", "overtaking", "overtaken", "crossing_give_way",
                        "crossing_stand_on"]
ENCOUNTER_TYPES: tuple[EncounterType, ...] = (
    "head_on", "overtaking", "overtaken", "crossing_give_way", "crossing_stand_on")
DomainType = Literal["circle", "ellipse"]

Interval = tuple[Finite, Finite]


CAMPAIGN_HORIZON = Horizon(steps=40, sample_time=5.0)
"""The NMPC horizon of generated and imported scenarios (the source's 200 s)."""


def _ordered(value: tuple[float, float]) -> tuple[float, float]:
    if value[0] > value[1]:
        raise ValueError(f"interval [low, high] needs low <= high, got {list(value)}")
    return value


class EncounterSector(Strict):
    """Draws of one encounter type.

    ``bearing_deg``: relative bearing (deg, + starboard, from own bow) of the target
    on its collision course at t = 0; ``speed_ratio``: target speed / own speed.
    """

    bearing_deg: Interval
    speed_ratio: tuple[Positive, Positive]

    _order = field_validator("bearing_deg", "speed_ratio")(_ordered)


class EncounterMix(Strict):
    """Relative weights of the encounter types (each target draws one)."""

    head_on: NonNegative = 1.0
    overtaking: NonNegative = 1.0
    overtaken: NonNegative = 1.0
    crossing_give_way: NonNegative = 1.0
    crossing_stand_on: NonNegative = 1.0

    def weights(self) -> list[float]:
        """The weights in the order of ``ENCOUNTER_TYPES``."""
        return [float(getattr(self, name)) for name in ENCOUNTER_TYPES]

    @model_validator(mode="after")
    def _some(self) -> EncounterMix:
        if sum(self.weights()) <= 0.0:
            raise ValueError("at least one encounter weight must be positive")
        return self


class DomainSizes(Strict):
    """Ship domains, as the NMPC reads them (section 7.1.1, Tables 7.1/7.2).

    Circle: every ship has a domain of ``radius`` (R_o) and own ship keeps the centre
    distance to a target above ``R = R_o,own + R_o,target + circle_safety_distance``
    (Table 7.1: 40 + 40 + 20 = 100 m). Ellipse: semi-axes ``semi_major``/``semi_minor``
    around each ship (Table 7.2: 96 m, 13.5 m), the target's enlarged by
    ``ellipse_safety_distance``.
    """

    radius: Positive = 40.0
    circle_safety_distance: NonNegative = 20.0
    semi_major: Positive = 96.0
    semi_minor: Positive = 13.5
    ellipse_safety_distance: NonNegative = 0.0

    _axes = model_validator(mode="after")(checked_axes)

    def pair(self, domain: DomainType) -> DomainPair:
        """Own ship's and a target's domains (the same sizes) with D_s, for ``domain``."""
        ship = (Domain.circle(self.radius) if domain == "circle"
                else Domain.ellipse(self.semi_major, self.semi_minor))
        return DomainPair(ship, ship, self.safety_distance(domain))

    @property
    def circle_separation(self) -> float:
        """Centre distance R kept between own ship and a target (circles), m."""
        return self.pair("circle").radius

    def safety_distance(self, domain: DomainType) -> float:
        return self.circle_safety_distance if domain == "circle" else self.ellipse_safety_distance

    def target_axes(self) -> tuple[float, float]:
        """A target's domain ellipse with the safety distance added, m."""
        return self.pair("ellipse").target_with_safety.axes


class AvoidabilityConfig(Strict):
    """The kinematic escape test behind the "avoidable by construction" flag.

    Own ship keeps course and speed for ``reaction_time`` s plus its yaw time constant
    m33/d33, then turns at ``turn_rate_fraction`` of its largest steady yaw rate
    (tau_r_max/d33) by one of ``course_changes_deg`` (+ starboard) and/or slows to a
    ``speed_factors`` fraction (first order with m11/d11); targets keep their
    velocity. The draw is avoidable when every target starts at least ``spawn_margin``
    outside the domain and one candidate keeps every domain (inflated by
    ``clearance_margin``) clear until the end of the run.
    """

    reaction_time: NonNegative = 10.0
    turn_rate_fraction: Annotated[float, Field(gt=0.0, le=1.0)] = 0.5
    course_changes_deg: list[Annotated[float, Field(ge=-120.0, le=120.0)]] = [
        30.0, 60.0, 90.0, -30.0, -60.0, -90.0]
    speed_factors: list[Annotated[float, Field(ge=0.0, le=1.0)]] = [1.0, 0.5]
    clearance_margin: NonNegative = 10.0
    spawn_margin: NonNegative = 200.0
    step: Annotated[float, Field(gt=0.0, le=10.0)] = 2.0


class RobustnessConfig(Strict):
    """``[generator.robustness]``: what makes a robustness campaign harder than the
    nominal one (drawn from a stream of its own, so the encounters stay those of the
    same seed without it).

    Each target manoeuvres with probability ``manoeuvre_probability``, once, at a
    time drawn in ``time_fraction`` of its TCPA (s): a turn of ``turn_deg`` (either
    side), a speed change to ``speed_factor`` times its speed, or both (equally
    likely), turning at ``rate_deg_s``. ``plant_mismatch``: the plant is the hull of
    :func:`vesselmpc.models.mismatch.mismatched_hull` (defaults) while the controller
    keeps the diagonal model. ``sensors``: the scenario's ``[sensors]`` section
    (own-ship noise and ``[sensors.targets]`` errors); its seeds are replaced by the
    run index.
    """

    manoeuvre_probability: Annotated[float, Field(ge=0.0, le=1.0)] = 1.0
    time_fraction: tuple[Annotated[float, Field(ge=0.0, le=1.5)],
                         Annotated[float, Field(ge=0.0, le=1.5)]] = (0.2, 0.9)
    turn_deg: tuple[Annotated[float, Field(ge=0.0, le=180.0)],
                    Annotated[float, Field(ge=0.0, le=180.0)]] = (10.0, 45.0)
    speed_factor: tuple[Annotated[float, Field(ge=0.0, le=5.0)],
                        Annotated[float, Field(ge=0.0, le=5.0)]] = (0.6, 1.5)
    rate_deg_s: tuple[Annotated[float, Field(gt=0.0, le=10.0)],
                      Annotated[float, Field(gt=0.0, le=10.0)]] = (0.5, 2.0)
    plant_mismatch: bool = True
    sensors: Sensors | None = None

    _order = field_validator("time_fraction", "turn_deg", "speed_factor",
                             "rate_deg_s")(_ordered)


class ChartLane(Strict):
    """Where own ship starts in a chart campaign: ``north``/``east`` (m, local frame of
    the chart) and its route's course ``heading_deg`` (a straight route)."""

    north: Finite
    east: Finite
    heading_deg: Finite


class ChartWaters(Strict):
    """``[generator.waters]``: every run in the chart area of ``chart``.

    Own ship starts on one of ``lanes`` (drawn uniformly per run, from a stream of its
    own) on a straight route that must keep off the chart's hazards; the encounter is
    drawn as without a chart, in own ship's frame, and placed on the lane. A draw is
    kept only when every target is inside the chart's extent (if it has one) at its
    drawn CPA and its straight track over the whole run keeps ``target_clearance_m``
    (m) from every hazard for the chart's draught (targets hold course and speed: they
    must be in navigable water). ``chart`` is the ``[chart]`` section of every generated scenario
    (shipped chart names in ``files``).
    """

    chart: ChartConfig
    lanes: Annotated[list[ChartLane], Field(min_length=1)]
    target_clearance_m: NonNegative = 100.0


class GeneratorConfig(Strict):
    """What the encounter generator draws (see docs/campaigns.md for the rationale).

    ``tcpa``: time to CPA of each target (s); ``dcpa_fraction``: DCPA as a fraction of
    the distance at which the two domains touch along the CPA direction (so every
    draw is a conflict without action when the fraction is below 1); ``post_cpa``:
    time the run goes on after the last CPA (s, checked against the duration); the
    defaults (600-720 s, 900 s) leave room for action at the planner's action TCPA
    (540 s) and 600 s after the CPA to judge the return to the route (rule 8(d)),
    plus 300 s by which a give-way alteration can delay the CPA;
    ``min_closing_speed``: draws whose relative speed is below this are drawn again
    (m/s; avoids targets that creep up over hours); ``horizon``: the NMPC horizon of
    every generated scenario; ``waters``: the chart area the runs take place in
    (:class:`ChartWaters`; open sea without).
    """

    own_vessel: str = "abdelaal2018"
    own_speed: Positive = 5.0
    horizon: Horizon = CAMPAIGN_HORIZON
    target_vessel: str = "abdelaal2018"
    target_length: Positive = 32.0
    target_beam: Positive = 9.0
    min_targets: Annotated[int, Field(ge=1, le=10)] = 1
    max_targets: Annotated[int, Field(ge=1, le=10)] = 1
    domains: Annotated[list[DomainType], Field(min_length=1)] = ["circle"]
    domain: DomainSizes = DomainSizes()
    mix: EncounterMix = EncounterMix()
    tcpa: tuple[Positive, Positive] = (600.0, 720.0)
    dcpa_fraction: tuple[NonNegative, NonNegative] = (0.0, 0.5)
    post_cpa: NonNegative = 900.0
    min_closing_speed: NonNegative = 1.5
    require_avoidable: bool = False
    max_attempts: Annotated[int, Field(ge=1, le=100000)] = 500
    head_on: EncounterSector = EncounterSector(bearing_deg=(-5.0, 5.0),
                                               speed_ratio=(0.6, 1.4))
    overtaking: EncounterSector = EncounterSector(bearing_deg=(-10.0, 10.0),
                                                  speed_ratio=(0.2, 0.6))
    overtaken: EncounterSector = EncounterSector(bearing_deg=(150.0, 210.0),
                                                 speed_ratio=(1.4, 2.2))
    crossing_give_way: EncounterSector = EncounterSector(bearing_deg=(15.0, 110.0),
                                                         speed_ratio=(0.6, 1.5))
    crossing_stand_on: EncounterSector = EncounterSector(bearing_deg=(-110.0, -15.0),
                                                         speed_ratio=(0.6, 1.5))
    avoidability: AvoidabilityConfig = AvoidabilityConfig()
    robustness: RobustnessConfig | None = None
    waters: ChartWaters | None = None

    _order = field_validator("tcpa", "dcpa_fraction")(_ordered)

    @model_validator(mode="before")
    @classmethod
    def _sector_defaults(cls, data: Any) -> Any:
        """A partial ``[generator.<type>]`` table keeps that type's defaults for the
        keys it leaves out."""
        if not isinstance(data, dict):
            return data
        merged = dict(data)
        for kind in ENCOUNTER_TYPES:
            given = merged.get(kind)
            default = cls.model_fields[kind].default
            if isinstance(given, dict) and isinstance(default, EncounterSector):
                merged[kind] = {**default.model_dump(), **given}
        return merged

    @field_validator("own_vessel", "target_vessel")
    @classmethod
    def _vessel(cls, name: str) -> str:
        if name not in vessel_names():
            raise ValueError(f"unknown vessel {name!r}; choose one of {vessel_names()}")
        return name

    @model_validator(mode="after")
    def _counts(self) -> GeneratorConfig:
        if self.min_targets > self.max_targets:
            raise ValueError("min_targets must not exceed max_targets")
        own = get_vessel(self.own_vessel)
        problem = too_fast(self.own_speed, top_speed(own), own.name)
        if problem is not None:
            raise ConfigError("generator.own_speed", problem)
        return self

    def sector(self, kind: EncounterType) -> EncounterSector:
        sector: EncounterSector = getattr(self, kind)
        return sector
