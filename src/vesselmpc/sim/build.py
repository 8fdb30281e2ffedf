"""Wire a validated :class:`~vesselmpc.scenario.schema.Scenario` into runtime objects.

The schema's sections are, or build, the runtime settings (``Horizon``,
``CollisionSettings``, ``ColregsConfig``, ``Domain``); this module only connects
them: vessels, plant, environment, reference, observer, controllers and planners.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from vesselmpc.ais.link import AisLink, SimulatedTarget, link_ships
from vesselmpc.colav.domains import Domain, DomainShape
from vesselmpc.control.backends import (
    DEFAULT_BACKEND,
    main_options,
    make_backend,
    rescue_options,
)
from vesselmpc.control.controller import NMPCController, TargetPlanner
from vesselmpc.control.ocp import CollisionSettings, OcpDescription
from vesselmpc.control.schedule import SolveSchedule
from vesselmpc.environment import (
    BiasModel,
    ConstantBias,
    Current,
    Environment,
    PiecewiseBias,
    RandomWalkBias,
    SinusoidBias,
    WaveForces,
    Wind,
)
from vesselmpc.errors import ConfigError
from vesselmpc.guidance import VirtualVessel, WaypointReference
from vesselmpc.guidance.base import Reference
from vesselmpc.models import (
    VesselModel,
    VesselSpec,
)
from vesselmpc.models.actuators import Actuator, ActuatorDynamics
from vesselmpc.observers import ContinuousNDO, DiscreteNDO
from vesselmpc.observers.actuator_estimate import DeliveredForceObserver
from vesselmpc.planning.slots import CollisionAvoidance
from vesselmpc.scenario import schema
from vesselmpc.scenario.environment import (
    BiasConfig,
    ConstantBiasConfig,
    PiecewiseBiasConfig,
    SinusoidBiasConfig,
)
from vesselmpc.scenario.ships import ActuatorConfig, VirtualVesselReference
from vesselmpc.scenario.vessels import input_limits, own_vessel, resolve_vessel
from vesselmpc.sim.controlled_target import ControlledTarget, TargetController
from vesselmpc.sim.plant import ModelPlant, Simulator
from vesselmpc.targets.motion import Manoeuvre, TargetShip, target_from_course


def build_bias(cfg: BiasConfig | None) -> BiasModel | None:
    if cfg is None:
        return None
    if isinstance(cfg, ConstantBiasConfig):
        return ConstantBias(cfg.value)
    if isinstance(cfg, PiecewiseBiasConfig):
        return PiecewiseBias(cfg.times, cfg.values, cfg.period)
    if isinstance(cfg, SinusoidBiasConfig):
        return SinusoidBias(cfg.amplitude, cfg.omega, np.radians(cfg.phase_deg), cfg.offset)
    return RandomWalkBias(cfg.mean, cfg.sigma, cfg.seed, cfg.time_constant)


def build_environment(scenario: schema.Scenario, plant_spec: VesselSpec) -> Environment:
    env = scenario.environment
    current = None if env.current is None else Current(
        env.current.speed, math.radians(env.current.towards_deg),
        speed_std=env.current.speed_std, direction_std=math.radians(env.current.direction_std_deg),
        speed_time_constant=env.current.time_constant,
        direction_time_constant=env.current.time_constant, seed=env.current.seed)
    wind = None if env.wind is None else Wind(
        env.wind.speed, math.radians(env.wind.from_deg), gust_std=env.wind.gust_std,
        gust_time_constant=env.wind.gust_time_constant, seed=env.wind.seed)
    waves = None
    if env.waves is not None:
        drift = None
        if any(s > 0 for s in env.waves.drift_sigma):
            drift = RandomWalkBias([0.0, 0.0, 0.0], env.waves.drift_sigma, env.waves.seed + 1)
        waves = WaveForces.from_std(env.waves.std, env.waves.omega0, env.waves.damping,
                                    drift=drift, seed=env.waves.seed,
                                    dt=min(scenario.plant.dt, 0.25 / max(env.waves.omega0)))
    environment = Environment(bias=build_bias(env.bias), current=current, wind=wind, waves=waves)
    environment.check_vessel(plant_spec)
    return environment


def build_reference(scenario: schema.Scenario) -> Reference:
    ref = scenario.reference
    if isinstance(ref, VirtualVesselReference):
        return VirtualVessel(own_vessel(scenario), ref.initial.vector(), [ref.tau_u, ref.tau_r],
                             duration=scenario.scenario.duration
                             + scenario.controller.horizon.duration + 10.0)
    return WaypointReference(ref.waypoints, ref.speed, own_vessel(scenario),
                             start_time=ref.start_time)


def actuator_dynamics(cfg: ActuatorConfig) -> ActuatorDynamics:
    """The lag and rate limits of an ``[...actuator]`` section."""
    return cfg.build()


Observer = ContinuousNDO | DiscreteNDO | DeliveredForceObserver


def build_observer(scenario: schema.Scenario) -> Observer | None:
    """The NDO; fed the estimated delivered force when the own ship declares an actuator
    model and no force sensor (``sensors.force``) measures it."""
    cfg = scenario.controller.observer
    if not cfg.enabled:
        return None
    model = VesselModel(own_vessel(scenario).without_wind())
    ndo: ContinuousNDO | DiscreteNDO
    if cfg.type == "continuous":
        ndo = ContinuousNDO(model, cfg.gain)
    else:
        ndo = DiscreteNDO(model, cfg.gain, scenario.controller.horizon.sample_time)
    declared = scenario.own_ship.actuator
    if declared is None or scenario.sensors.force:
        return ndo
    return DeliveredForceObserver(ndo, actuator_dynamics(declared), input_limits(scenario))


def collision_settings(scenario: schema.Scenario) -> CollisionSettings | None:
    cfg = scenario.collision
    if cfg is None or not cfg.enabled:
        return None
    settings = cfg.build(len(scenario.targets))
    if scenario.chart is not None:  # static obstacles: K half-plane slots per stage
        settings = replace(settings, obstacle_slots=scenario.chart.slots)
    return settings


def build_description(scenario: schema.Scenario) -> OcpDescription:
    c = scenario.controller
    own = scenario.own_ship
    return OcpDescription(
        vessel=own_vessel(scenario).without_wind(), limits=input_limits(scenario),
        horizon=c.horizon, weights=c.weights.build(), scaling=c.scaling,
        course_cost=c.course_cost, collision=collision_settings(scenario),
        envelope=c.envelope,
        actuator=None if own.actuator is None or not own.actuator_in_prediction
        else actuator_dynamics(own.actuator)).validate()


def build_controller(scenario: schema.Scenario, description: OcpDescription, backend: str,
                     reference: Reference, observer: Observer | None,
                     avoidance: TargetPlanner | None,
                     wall_clock_deadlines: bool = False) -> NMPCController:
    """The NMPC of a ship of the scenario, with the rescue solver when it avoids
    (``wall_clock_deadlines``: see :class:`~vesselmpc.control.controller.NMPCController`)."""
    rescue = None
    options = rescue_options(backend)
    if avoidance is not None and scenario.controller.rescue and options is not None:
        # a converging solver for the steps the real-time iteration leaves with a
        # violated domain (see vesselmpc.control.rescue.Rescue); the same registry name, so
        # that a caching wrapper ("cached:acados") applies to it too
        chunk = scenario.controller.rescue_chunk_iterations
        if chunk and "chunk_iterations" in options:  # one rescue call: this many iterations
            options = {**options, "chunk_iterations": chunk}
        rescue = make_backend(backend, description, **options)
    c = scenario.controller
    safe = c.safe_action
    if scenario.chart is not None and "mode" not in safe.model_fields_set:
        # near land, holding the course at reduced speed may run aground: the last
        # resort with a chart stops along the current heading unless the scenario says
        safe = safe.model_copy(update={"mode": "stop"})
    if scenario.chart is not None and "boxed_in_steps" not in safe.model_fields_set:
        # with a chart the fail-safe when boxed in is on (docs/charts.md, "Fail-safe")
        safe = safe.model_copy(update={"boxed_in_steps": 3})
    tolerance = scenario.controller.qp_tolerance
    main = make_backend(backend, description, **main_options(backend, tolerance))
    return NMPCController(description, main, reference,
                          observer=observer,
                          schedule=SolveSchedule.model_validate(
                              c.model_dump(include=set(SolveSchedule.model_fields))),
                          planner=avoidance, rescue=rescue,
                          safe_action=safe, wall_clock_deadlines=wall_clock_deadlines)


def domain_shape(scenario: schema.Scenario) -> DomainShape | None:
    """The shape of every ship domain of the scenario (None: no collision avoidance)."""
    cfg = scenario.collision
    if cfg is None or not cfg.enabled:
        return None
    return DomainShape(cfg.domain)


def own_domain(scenario: schema.Scenario) -> Domain | None:
    """Own ship's domain (None without collision avoidance)."""
    shape = domain_shape(scenario)
    if shape is None:
        return None
    return scenario.own_ship.domain.build(shape, "own_ship.domain")


def target_domain(scenario: schema.Scenario, i: int) -> Domain | None:
    """Target ``i``'s domain: its own sizes, else the own ship's."""
    shape = domain_shape(scenario)
    if shape is None:
        return None
    cfg = scenario.targets[i]
    if cfg.domain is None:
        return scenario.own_ship.domain.build(shape, "own_ship.domain")
    return cfg.domain.build(shape, f"targets.{i}.domain")


def build_avoidance(scenario: schema.Scenario, description: OcpDescription,
                    domain: Domain | None) -> CollisionAvoidance | None:
    """The planner of a ship with domain ``domain`` (None without collision settings).

    One builder for the own ship and the NMPC-driven targets: both read the
    scenario's ``[collision]`` and ``[collision.colregs]`` the same way.
    """
    cfg = scenario.collision
    if description.collision is None or cfg is None or domain is None:
        return None
    return CollisionAvoidance(description, domain, safety_distance=cfg.safety_distance,
                              colregs=cfg.colregs.build(), robust=cfg.robust,
                              screening_speed=cfg.screening_speed)


def _controlled_target(scenario: schema.Scenario, i: int, spec: VesselSpec,
                       backend: str, ship: TargetController | None = None) -> ControlledTarget:
    """A target with its own NMPC (and collision avoidance of the own ship), or with
    ``ship`` as its controller (a whole vesselmpc controller: ``targets.N.planner``)."""
    cfg = scenario.targets[i]
    horizon = scenario.controller.horizon
    if cfg.waypoints is not None:
        reference: Reference = WaypointReference(cfg.waypoints, cfg.speed, spec,
                                                 start_time=cfg.start_time)
        start = cfg.waypoints[0]
        d = np.subtract(cfg.waypoints[1], cfg.waypoints[0])
        course = math.atan2(d[1], d[0])
    else:
        if cfg.north is None or cfg.east is None or cfg.course_deg is None:
            raise ConfigError(f"targets.{i}", "needs north, east and course_deg")
        course = math.radians(cfg.course_deg)
        start = [cfg.north, cfg.east]
        reach = cfg.speed * (scenario.scenario.duration + 2 * horizon.duration) + 1000.0
        end = [start[0] + reach * math.cos(course), start[1] + reach * math.sin(course)]
        reference = WaypointReference([start, end], cfg.speed, spec)
    own = build_description(scenario)
    collision = None
    if own.collision is not None and cfg.avoid:
        collision = replace(own.collision, max_targets=1)
    description = replace(own, vessel=spec.without_wind(), limits=spec.limits,
                          collision=collision, actuator=None).validate()
    domain = target_domain(scenario, i)
    avoidance = build_avoidance(scenario, description, domain)
    x0 = [float(start[0]), float(start[1]), course, cfg.speed, 0.0, 0.0]
    simulator = Simulator(ModelPlant(VesselModel(spec)), Environment(), Actuator(spec.limits),
                          x0, dt=scenario.plant.dt)
    controller = ship if ship is not None else build_controller(
        scenario, description, backend, reference, None, avoidance)
    return ControlledTarget(cfg.id, cfg.length or spec.geometry.length,
                            cfg.beam or spec.geometry.beam, domain, controller, simulator)


def build_targets(scenario: schema.Scenario, backend: str = DEFAULT_BACKEND,
                  planned: Callable[[int], TargetController] | None = None
                  ) -> list[TargetShip | ControlledTarget]:
    """The scenario's targets: scripted ships, or ships with their own NMPC (with
    ``targets.N.planner``, the controller ``planned(N)``: :mod:`vesselmpc.sim.planned_target`)."""
    targets: list[TargetShip | ControlledTarget] = []
    for i, cfg in enumerate(scenario.targets):
        spec = resolve_vessel(scenario, cfg.vessel)
        if cfg.controller == "nmpc":
            if cfg.planner and planned is None:
                raise ConfigError(f"targets.{i}.planner", "a target with the whole "
                                  "controller is built by vesselmpc.sim.planned_target")
            ship = planned(i) if cfg.planner and planned is not None else None
            targets.append(_controlled_target(scenario, i, spec, backend, ship))
            continue
        domain = target_domain(scenario, i)
        if cfg.waypoints is not None:
            path = WaypointReference(cfg.waypoints, cfg.speed, spec, start_time=cfg.start_time)
            targets.append(TargetShip(
                id=cfg.id, length=cfg.length or spec.geometry.length,
                beam=cfg.beam or spec.geometry.beam, domain=domain, path=path))
            continue
        if cfg.north is None or cfg.east is None or cfg.course_deg is None:
            raise ConfigError(f"targets.{i}", "needs north, east and course_deg")
        targets.append(target_from_course(
            cfg.id, spec, cfg.north, cfg.east, math.radians(cfg.course_deg), cfg.speed,
            length=cfg.length, beam=cfg.beam, domain=domain,
            manoeuvres=tuple(Manoeuvre(m.t_s, math.radians(m.course_change_deg), m.speed_factor,
                                       math.radians(m.rate_deg_s), m.speed_change_time)
                             for m in cfg.manoeuvres)))
    return targets


def build_link(scenario: schema.Scenario,
               targets: Sequence[SimulatedTarget]) -> AisLink | None:
    """The AIS link the targets reach the controller through (None: they are seen
    directly, or ``[target_link]`` is absent or disabled)."""
    cfg = scenario.target_link
    if cfg is None or not cfg.enabled:
        return None
    frame = scenario.frame()
    classes = [t.ais_class for t in scenario.targets]
    return AisLink(frame, link_ships(targets, station_class=cfg.station_class,
                                     classes=classes), cfg.build())


def build_collision_avoidance(scenario: schema.Scenario,
                              description: OcpDescription) -> CollisionAvoidance | None:
    """The own ship's collision-avoidance slots, or None without collision settings.

    In planned mode the COLREGs planner keeps the rules and the NMPC the hard domains
    (the last line of defence): the NMPC's COLREGs side rows are off.
    """
    cfg = scenario.collision
    domain = own_domain(scenario)
    if description.collision is None or cfg is None or domain is None:
        return None
    colregs = cfg.colregs.build()
    motion = None
    if cfg.mode == "planned":
        colregs = replace(colregs, enabled=False)
        motion = cfg.planner.target_motion if cfg.planner.target_motion.in_slots else None
    return CollisionAvoidance(description, domain, safety_distance=cfg.safety_distance,
                              colregs=colregs, robust=cfg.robust,
                              screening_speed=cfg.screening_speed, target_motion=motion)


@dataclass
class PlantSetup:
    simulator: Simulator
    spec: VesselSpec


def build_plant(scenario: schema.Scenario) -> PlantSetup:
    spec = resolve_vessel(scenario, scenario.plant.vessel or scenario.own_ship.vessel)
    lag = scenario.plant.actuator
    limits = replace(input_limits(scenario), time_constant_u=lag.time_constant_u,
                     time_constant_r=lag.time_constant_r)
    simulator = Simulator(ModelPlant(VesselModel(spec)), build_environment(scenario, spec),
                          Actuator(limits, dynamics=actuator_dynamics(scenario.plant.actuator)),
                          scenario.own_ship.initial.vector(),
                          dt=scenario.plant.dt)
    return PlantSetup(simulator=simulator, spec=spec)
