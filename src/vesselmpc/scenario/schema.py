"""The scenario file schema (TOML), validated with pydantic.

Every section forbids unknown keys, so a misspelled key is an error that names it.
Angles are given in degrees in fields named ``*_deg`` (and angular rates in
``*_deg_s``); everything else is SI. :func:`vesselmpc.scenario.loader.load_scenario` reads a
file, applies ``--set`` overrides and validates; the reference of every field is
generated from this module into ``docs/scenario-reference.md``.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from vesselmpc.ais.inflation import AgeInflation
from vesselmpc.ais.link import LinkConfig, Probability
from vesselmpc.ais.tracker import TrackerConfig
from vesselmpc.charts.schema import ChartConfig
from vesselmpc.colav import colregs, domains
from vesselmpc.control.backends import DEFAULT_BACKEND, BackendName
from vesselmpc.control.envelope import Envelope
from vesselmpc.control.ocp import (
    CheckPoints,
    CollisionSettings,
    HardPenalty,
    Horizon,
    InputScaling,
    TargetSlots,
    TrackingWeights,
)
from vesselmpc.control.safety import SafeAction
from vesselmpc.control.schedule import SolveSchedule
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.models import parameters as vessel_parameters
from vesselmpc.models.actuators import ActuatorDynamics
from vesselmpc.models.library import vessel_names
from vesselmpc.planning.robust import RobustMargin
from vesselmpc.planning.settings import CostWeights
from vesselmpc.planning.target_motion import TargetMotionSettings
from vesselmpc.scenario.geodetic import resolve_geodetic
from vesselmpc.sensors.suite import Sensors
from vesselmpc.validation import Finite, NonNegative, Positive, Strict

Vector3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
Vector2 = Annotated[list[Finite], Field(min_length=2, max_length=2)]


_COLREGS = colregs.ColregsConfig()
SectorDeg = Annotated[float, Field(ge=0.0, lt=math.degrees(colregs.SECTOR_LIMIT),
                                   allow_inf_nan=False)]
"""An angle of the COLREGs classifier, deg (the runtime bound, in degrees)."""
_COLLISION = CollisionSettings()
_WEIGHTS = TrackingWeights()
_ACTUATOR = ActuatorDynamics()
_LINK = LinkConfig()
_TRACKER = TrackerConfig()
_INFLATION = AgeInflation()


class VesselConfig(Strict):
    """A user-defined vessel: give exactly one of ``diagonal`` or ``full``.

    The sections are the runtime parameter classes of :mod:`vesselmpc.models.parameters`
    (their defaults and bounds). An actuator lag belongs in ``[plant.actuator]`` or
    ``[own_ship.actuator]``: ``limits.time_constant_*`` must stay 0 here.
    """

    length: Positive
    beam: Positive
    diagonal: vessel_parameters.DiagonalParameters | None = None
    full: vessel_parameters.FullParameters | None = None
    limits: vessel_parameters.InputLimits
    wind: vessel_parameters.WindParameters | None = None
    source: str = "user-defined"

    @model_validator(mode="after")
    def _one_model(self) -> VesselConfig:
        if (self.diagonal is None) == (self.full is None):
            raise ValueError("give exactly one of [diagonal] or [full] parameters")
        if self.limits.time_constant_u or self.limits.time_constant_r:
            raise ValueError("an actuator lag is declared in [plant.actuator] or "
                             "[own_ship.actuator], not in the vessel's [limits]")
        return self

    def build(self, name: str) -> vessel_parameters.VesselSpec:
        """The runtime :class:`~vesselmpc.models.parameters.VesselSpec` named ``name``."""
        dynamics = self.diagonal if self.diagonal is not None else self.full
        if dynamics is None:  # the validator guarantees one of them
            raise ConfigError(f"vessels.{name}", "give [diagonal] or [full] parameters")
        geometry = vessel_parameters.Geometry(self.length, self.beam)
        return vessel_parameters.VesselSpec(name=name, geometry=geometry,
                                            dynamics=dynamics, limits=self.limits, wind=self.wind,
                                            source=self.source)


Latitude = Annotated[float, Field(ge=-90.0, le=90.0)]
Longitude = Annotated[float, Field(ge=-180.0, le=180.0)]
LatLon = Annotated[list[Annotated[float, Field(ge=-180.0, le=180.0)]],
                   Field(min_length=2, max_length=2)]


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


class ShipState(Strict):
    """A ship's state: position (m, NED; or ``lat_deg``/``lon_deg`` with ``[origin]``),
    heading (deg, clockwise from north), velocities."""

    north: Finite = 0.0
    east: Finite = 0.0
    lat_deg: Latitude | None = None
    lon_deg: Longitude | None = None
    heading_deg: Finite = 0.0
    surge: Finite = 0.0
    sway: Finite = 0.0
    yaw_rate_deg_s: Finite = 0.0

    def vector(self) -> list[float]:
        """``[x, y, psi, u, v, r]`` in SI and radians."""
        return [self.north, self.east, math.radians(self.heading_deg), self.surge, self.sway,
                math.radians(self.yaw_rate_deg_s)]


class ShipDomain(Strict):
    """A ship's domain: a circle (radius, m) or an ellipse (semi-axes, m, major along the heading).

    ``[collision] domain`` chooses which sizes are used. Table 7.1 of the source:
    circular domains of 40 m per ship plus a 20 m safety distance (R = 100 m between
    centres); Table 7.2: ellipses with a = 96 m, b = 13.5 m.
    """

    radius: Positive | None = None
    semi_major: Positive | None = None
    semi_minor: Positive | None = None

    @model_validator(mode="after")
    def _axes(self) -> ShipDomain:
        if (self.semi_major is None) != (self.semi_minor is None):
            raise ValueError("give both semi_major and semi_minor (or neither)")
        if self.semi_major is not None and self.semi_minor is not None \
                and self.semi_minor > self.semi_major:
            raise ValueError("semi_minor must not exceed semi_major")
        return self

    def build(self, shape: domains.DomainShape | str, where: str) -> domains.Domain:
        """The :class:`~vesselmpc.colav.domains.Domain` of ``shape`` (errors name ``where``)."""
        return domains.Domain.from_sizes(shape, self.radius, self.semi_major, self.semi_minor,
                                         where)


class ActuatorConfig(Strict):
    """Actuator dynamics on ``[tau_u, tau_r]``: first-order lag (s; 0: none) and rate
    limits (N/s, N·m/s; none if omitted). Builds
    :class:`~vesselmpc.models.actuators.ActuatorDynamics` (its defaults)."""

    time_constant_u: NonNegative = _ACTUATOR.time_constant_u
    time_constant_r: NonNegative = _ACTUATOR.time_constant_r
    rate_u: Positive | None = None
    rate_r: Positive | None = None

    def build(self) -> ActuatorDynamics:
        """The runtime actuator model (no rate limit: ``inf``)."""
        return ActuatorDynamics(self.time_constant_u, self.time_constant_r,
                                math.inf if self.rate_u is None else self.rate_u,
                                math.inf if self.rate_r is None else self.rate_r)


class OwnShip(Strict):
    """The controlled ship: its prediction-model vessel, initial state and domain.

    ``vessel`` names a shipped vessel (``vesselmpc list``) or one defined under
    ``[vessels.NAME]`` in the scenario file. ``actuator`` declares the controller's
    model of its actuators: the observer is then fed the delivered force this model
    estimates from the commands, instead of the commands, and (with
    ``actuator_in_prediction``, the default) the NMPC predicts through its lag.
    """

    vessel: str = "abdelaal2018"
    initial: ShipState = ShipState()
    domain: ShipDomain = ShipDomain()
    actuator: ActuatorConfig | None = None
    actuator_in_prediction: bool = True


class Plant(Strict):
    """The simulated ship. ``vessel`` defaults to the own ship's (the source's setting)."""

    vessel: str | None = None
    dt: Annotated[float, Field(gt=0.0, le=1.0)] = 0.1
    actuator: ActuatorConfig = ActuatorConfig()


class VirtualVesselReference(Strict):
    """Section 6.2: a disturbance-free copy of the ship driven by ``tau_ref`` (N, N·m)."""

    type: Literal["virtual_vessel"]
    initial: ShipState = ShipState(surge=5.0)
    tau_u: Finite = 120e3
    tau_r: Finite = 0.0


class WaypointsReference(Strict):
    """Straight legs between ``waypoints`` ([north, east] m; or ``waypoints_deg``,
    [lat, lon] deg, with ``[origin]``) at ``speed`` (m/s)."""

    type: Literal["waypoints"]
    waypoints: Annotated[list[Vector2], Field(min_length=2)]
    waypoints_deg: Annotated[list[LatLon], Field(min_length=2)] | None = None
    speed: Positive
    start_time: NonNegative = 0.0


class ConstantBiasConfig(Strict):
    """``b = value`` ([north N, east N, yaw N·m], earth frame)."""

    type: Literal["constant"]
    value: Vector3


class PiecewiseBiasConfig(Strict):
    """``values[i]`` from ``times[i]`` (s) on; repeats with ``period`` (s)."""

    type: Literal["piecewise"]
    times: Annotated[list[NonNegative], Field(min_length=1)]
    values: Annotated[list[Vector3], Field(min_length=1)]
    period: Positive | None = None


class SinusoidBiasConfig(Strict):
    """``b_i = offset_i + amplitude_i sin(omega_i t + phase_i)`` (omega rad/s, phase deg)."""

    type: Literal["sinusoid"]
    amplitude: Vector3
    omega: Vector3
    phase_deg: Vector3 = [0.0, 0.0, 0.0]
    offset: Vector3 = [0.0, 0.0, 0.0]


class RandomWalkBiasConfig(Strict):
    """Seeded Gauss-Markov walk around ``mean`` (sigma per sqrt(s), time constant s)."""

    type: Literal["random_walk"]
    mean: Vector3 = [0.0, 0.0, 0.0]
    sigma: Vector3
    time_constant: Positive | None = None
    seed: int = 0


BiasConfig = Annotated[
    ConstantBiasConfig | PiecewiseBiasConfig | SinusoidBiasConfig | RandomWalkBiasConfig,
    Field(discriminator="type"),
]


class CurrentConfig(Strict):
    """Ocean current: ``speed`` (m/s) flowing TOWARDS ``towards_deg`` (clockwise from north)."""

    speed: NonNegative
    towards_deg: Finite
    speed_std: NonNegative = 0.0
    direction_std_deg: NonNegative = 0.0
    time_constant: Positive = 600.0
    seed: int = 0


class WindConfig(Strict):
    """Wind: mean ``speed`` (m/s) blowing FROM ``from_deg`` (meteorological convention)."""

    speed: NonNegative
    from_deg: Finite
    gust_std: NonNegative = 0.0
    gust_time_constant: Positive = 30.0
    seed: int = 0


class WavesConfig(Strict):
    """First-order wave forces (3.31)-(3.37), per DOF [surge N, sway N, yaw N·m].

    ``std`` is the standard deviation of the wave-frequency force; ``omega0`` (rad/s)
    and ``damping`` (lambda) shape the spectrum; ``drift`` adds a slowly varying mean.
    """

    std: Vector3
    omega0: Vector3 = [0.8, 0.8, 0.8]
    damping: Vector3 = [0.1, 0.1, 0.1]
    drift_sigma: Vector3 = [0.0, 0.0, 0.0]
    seed: int = 0


class EnvironmentConfig(Strict):
    """The disturbances acting on the plant (all optional)."""

    bias: BiasConfig | None = None
    current: CurrentConfig | None = None
    wind: WindConfig | None = None
    waves: WavesConfig | None = None


class WeightsConfig(Strict):
    """Diagonal cost weights: ``state`` on [x, y, psi/chi, u, v, r], ``inputs`` on scaled inputs.

    Builds :class:`~vesselmpc.control.ocp.TrackingWeights` (its defaults: Table 6.1).
    """

    state: Annotated[list[NonNegative], Field(min_length=6, max_length=6)] = list(
        _WEIGHTS.state)
    inputs: Annotated[list[NonNegative], Field(min_length=2, max_length=2)] = list(
        _WEIGHTS.inputs)
    terminal: Annotated[list[NonNegative], Field(min_length=6, max_length=6)] | None = None

    def build(self) -> TrackingWeights:
        return TrackingWeights(tuple(self.state), tuple(self.inputs),
                               None if self.terminal is None else tuple(self.terminal))


class LimitsConfig(Strict):
    """Input bounds (N, N·m); omitted values come from the vessel's defaults."""

    tau_u_min: Finite | None = None
    tau_u_max: Finite | None = None
    tau_r_min: Finite | None = None
    tau_r_max: Finite | None = None


class ObserverConfig(Strict):
    """The disturbance observer (NMPC-NDO). ``gain`` is the diagonal of K_w (1/s).

    ``continuous``: (5.9) integrated on measurements every ``measurement_interval`` s;
    ``discrete``: the Gauss-Legendre version updated once per controller sample.
    """

    enabled: bool = True
    type: Literal["continuous", "discrete"] = "continuous"
    gain: Vector3 = [0.1, 0.1, 0.1]
    measurement_interval: Positive = 0.5


class ControllerConfig(SolveSchedule):
    """The NMPC: backend, horizon, weights, bounds, observer and course-angle cost, and
    the solver calls per step (:class:`~vesselmpc.control.schedule.SolveSchedule`).

    ``backend`` is one of the registered solver backends (``acados``, ``ipopt``);
    ``safe_action`` is what the controller does once a run of failed solves has used up
    the previous plan; ``envelope`` is the manoeuvring envelope in the OCP (on by
    default; ``enabled = false`` is the source's unconstrained setting, which the
    shipped source scenarios select). ``qp_tolerance`` is the QP solver's tolerance in
    the real-time iteration (acados/HPIPM; ignored by IPOPT, which has no QP; None:
    HPIPM's own). 1e-4 cuts the interior-point iterations per QP from 13 to 8 with
    ten targets, but it is not the default: any explicit tolerance, 1e-6 too, let
    ``random_200`` run 63 reach 10.7 m/s (docs/benchmarks.md).
    """

    backend: BackendName = DEFAULT_BACKEND
    qp_tolerance: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    horizon: Horizon = Horizon()
    weights: WeightsConfig = WeightsConfig()
    scaling: InputScaling = InputScaling()
    limits: LimitsConfig = LimitsConfig()
    observer: ObserverConfig = ObserverConfig()
    course_cost: bool = True
    rescue: bool = True
    safe_action: SafeAction = SafeAction()
    envelope: Envelope = Envelope()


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
    ``pass_margin`` (m) within ``action_tcpa`` s and ``action_range`` m; while one is,
    every target whose pass does so within ``group_tcpa`` s (at any range) is engaged
    with it. Course alterations are at least ``min_give_way_offset_deg`` (crossing
    give-way, overtaking) and
    ``min_head_on_offset_deg`` (head-on); a stand-on ship acts only when the pass is
    ``stand_on_action_tcpa`` s away and the target within ``stand_on_action_range`` m
    (or the pass half that time away) (rule 17(a)(ii)/(b)). ``turn_rate_deg_s``,
    ``course_time_constant``, ``speed_time_constant`` (s) and ``acceleration`` (m/s^2)
    shape the own-ship response model; ``lookahead`` (m) and ``max_intercept_deg`` the
    line-of-sight return to the route (``clear_intercept_deg`` once no target is
    engaged, in open water). With a chart, a behaviour other than the one held and
    the route is taken only if its path keeps ``land_hysteresis`` m more than the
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
                             Field(min_length=1, max_length=5)] = [1.0, 0.5, 0.0]
    action_tcpa: Positive = 580.0
    action_range: Positive = 4500.0
    group_tcpa: Positive = 720.0
    pass_margin: NonNegative = 150.0
    min_give_way_offset_deg: Annotated[float, Field(ge=0.0, le=90.0)] = 30.0
    min_head_on_offset_deg: Annotated[float, Field(ge=0.0, le=90.0)] = 20.0
    stand_on_action_tcpa: NonNegative = 240.0
    stand_on_action_range: NonNegative = 1100.0
    release_range: NonNegative = 500.0
    turn_rate_deg_s: Annotated[float, Field(gt=0.0, le=10.0)] = 1.0
    course_time_constant: Positive = 15.0
    speed_time_constant: Positive = 60.0
    acceleration: Positive = 0.05
    lookahead: Positive = 400.0
    max_intercept_deg: Annotated[float, Field(gt=0.0, le=90.0)] = 30.0
    clear_intercept_deg: Annotated[float, Field(gt=0.0, le=90.0)] = 45.0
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


class ManoeuvreConfig(Strict):
    """An unannounced manoeuvre of a scripted target: from ``t_s`` (s) its course turns
    by ``course_change_deg`` (+ starboard) at ``rate_deg_s`` and its speed goes to
    ``speed_factor`` times the speed it had, linearly over the same time (at least
    ``speed_change_time`` s)."""

    t_s: NonNegative
    course_change_deg: Annotated[float, Field(ge=-180.0, le=180.0)] = 0.0
    speed_factor: Annotated[float, Field(ge=0.0, le=5.0)] = 1.0
    rate_deg_s: Annotated[float, Field(gt=0.0, le=10.0)] = 1.0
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
    announce (the controller sees them only in the reports that follow).
    (safe, but not a clean port-to-port pass): see docs/theory.md. ``ais_class``
    ("A" or "B") is its AIS station class under ``[target_link]`` (default: the
    link's ``station_class``).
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

    @model_validator(mode="after")
    def _motion(self) -> TargetConfig:
        if self.manoeuvres and (self.controller != "none" or self.waypoints is not None):
            raise ValueError("manoeuvres: only for a scripted constant-velocity target "
                             "(north/east/course_deg, controller = 'none')")
        times = [m.t_s for m in self.manoeuvres]
        if times != sorted(times):
            raise ValueError("manoeuvres: give them in order of t_s")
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
    sensors: Sensors = Sensors()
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

    @model_validator(mode="after")
    def _consistency(self) -> Scenario:
        known = sorted(set(vessel_names()) | set(self.vessels))
        uses = [("own_ship.vessel", self.own_ship.vessel), ("plant.vessel", self.plant.vessel)]
        uses += [(f"targets.{i}.vessel", t.vessel) for i, t in enumerate(self.targets)]
        for where, name in uses:
            if name is not None and name not in known:
                raise ValueError(f"{where}: unknown vessel {name!r}; choose one of {known} "
                                 "or define it under [vessels.NAME]")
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
