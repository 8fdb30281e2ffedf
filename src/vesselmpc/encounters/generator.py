"""Parametric encounter generator: reproducible, validated scenarios for campaigns.

Own ship (the source's 32 m vessel) starts at the origin heading north at
``own_speed`` on a straight ``waypoints`` reference. Each target draws, uniformly
on the configured intervals and in this order: its encounter type (from the mix
weights), the relative bearing ``beta0`` of its collision course at t = 0, the speed
ratio ``rho``, the time to CPA ``t_c``, the DCPA fraction ``f`` and the passing side.

Geometry: with own velocity ``v_o`` and the unit line of sight ``e(beta0)``, a
collision course needs ``v_o - v_t = k e`` with ``k > 0`` and ``|v_t| = rho |v_o|``,
i.e. ``k = v_o.e +- sqrt((v_o.e)^2 - |v_o|^2 + |v_t|^2)`` (up to two courses). The
target starts at ``k e t_c + d n`` with ``n`` normal to ``e`` (side +-1) and
``d = f D_c``, where ``D_c`` is the centre distance at which the two domains touch
along ``n`` (the circle radius, or the ellipse contact distance by the exact test):
the CPA is then at ``t_c`` with DCPA ``d``, a conflict whenever ``f < 1``. A draw is
kept only if the NMPC's classifier (:func:`vesselmpc.colav.classify_geometry`) puts
it in the intended situation at t = 0; otherwise it is drawn again (so the
distributions are the uniform ones truncated by the COLREGs sectors). The target's
course and aspect follow from the draw and are recorded.

Every scenario is flagged "avoidable by construction" by
:func:`vesselmpc.encounters.avoidability.check_avoidable`. Scenario ``i`` of a seed
uses ``numpy.random.default_rng([seed, i])``: the same seed gives the same scenarios,
whatever the number of runs.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from vesselmpc.colav.colregs import ColregsConfig, classify_geometry
from vesselmpc.conventions import wrap_angle
from vesselmpc.encounters import waters
from vesselmpc.encounters.avoidability import (
    AvoidabilityResult,
    check_avoidable,
    contact_distance,
)
from vesselmpc.encounters.draws import TargetDraw
from vesselmpc.encounters.settings import (
    ENCOUNTER_TYPES,
    ChartLane,
    DomainType,
    EncounterType,
    GeneratorConfig,
    RobustnessConfig,
)
from vesselmpc.errors import ConfigError
from vesselmpc.models.library import get_vessel
from vesselmpc.models.mismatch import full_config, mismatched_hull
from vesselmpc.scenario import toml_writer
from vesselmpc.scenario.loader import apply_override, validate_scenario
from vesselmpc.scenario.schema import Scenario

"""Table 7.1 of the source: Tp = 200 s with N = 40 (the base of generated scenarios)."""


@dataclass(frozen=True)
class GeneratedScenario:
    """One generated run: the validated scenario, its raw mapping and its draws."""

    index: int
    run_id: str
    scenario: Scenario
    data: dict[str, Any]
    domain: DomainType
    targets: tuple[TargetDraw, ...]
    avoidability: AvoidabilityResult
    variant: str = ""
    """The campaign variant (``[[variants]]``) the run belongs to ("" without)."""
    encounter_index: int | None = None
    """The encounter's draw number (the same encounter under every variant)."""

    @property
    def avoidable(self) -> bool:
        """Avoidable by construction (see :mod:`vesselmpc.encounters.avoidability`)."""
        return self.avoidability.avoidable

    @property
    def encounter(self) -> str:
        """The first target's encounter type (the run's primary encounter)."""
        return self.targets[0].encounter

    @property
    def encounters(self) -> str:
        return "+".join(t.encounter for t in self.targets)

    def metadata(self) -> dict[str, Any]:
        """JSON-able summary of the draws and the flag."""
        return {"index": self.index, "run_id": self.run_id, "domain": self.domain,
                "encounter": self.encounter, "encounters": self.encounters,
                "avoidable": self.avoidable, "spawn_ok": self.avoidability.spawn_ok,
                "escape": self.avoidability.escape, "reason": self.avoidability.reason,
                "variant": self.variant,
                "encounter_index": (self.index if self.encounter_index is None
                                    else self.encounter_index),
                "targets": [asdict(t) for t in self.targets]}


def _uniform(rng: np.random.Generator, interval: tuple[float, float]) -> float:
    lo, hi = interval
    return float(lo if hi <= lo else rng.uniform(lo, hi))


def _domain_table(domain: DomainType, cfg: GeneratorConfig) -> dict[str, float]:
    if domain == "circle":
        return {"radius": cfg.domain.radius}
    return {"semi_major": cfg.domain.semi_major, "semi_minor": cfg.domain.semi_minor}


def _draw_target(rng: np.random.Generator, tid: str, kind: EncounterType,
                 cfg: GeneratorConfig, domain: DomainType,
                 colregs: ColregsConfig) -> TargetDraw | None:
    """One attempt at a target of type ``kind``; None when the draw is rejected."""
    sector = cfg.sector(kind)
    beta0 = math.radians(_uniform(rng, sector.bearing_deg))
    rho = _uniform(rng, sector.speed_ratio)
    t_c = _uniform(rng, cfg.tcpa)
    frac = _uniform(rng, cfg.dcpa_fraction)
    side = 1 if rng.random() < 0.5 else -1
    order = rng.permutation(2)
    u_o = cfg.own_speed
    e = np.array([math.cos(beta0), math.sin(beta0)])
    v_o = np.array([u_o, 0.0])
    proj = float(v_o @ e)
    disc = proj * proj - u_o * u_o + (rho * u_o) ** 2
    if disc < 0.0:
        return None
    roots = [proj + math.sqrt(disc), proj - math.sqrt(disc)]
    for j in order:
        k = roots[int(j)]
        if k <= 1e-9 or k < cfg.min_closing_speed:
            continue
        v_t = v_o - k * e
        course = math.atan2(v_t[1], v_t[0])
        normal = side * np.array([-math.sin(beta0), math.cos(beta0)])
        d_c = contact_distance(domain, cfg.domain, 0.0, course,
                               math.atan2(normal[1], normal[0]))
        d = frac * d_c
        r0 = k * e * t_c + d * normal
        bearing = math.atan2(r0[1], r0[0])
        alpha = wrap_angle(bearing + math.pi - course)
        situation = classify_geometry(wrap_angle(bearing), alpha, wrap_angle(course), colregs)
        if situation.value != kind:
            continue
        return TargetDraw(
            id=tid, encounter=kind, bearing_deg=math.degrees(beta0), speed_ratio=rho,
            tcpa=t_c, dcpa=d, dcpa_fraction=frac, side=side, north=float(r0[0]),
            east=float(r0[1]), course_deg=math.degrees(course) % 360.0, speed=rho * u_o,
            initial_range=float(np.hypot(*r0)), initial_bearing_deg=math.degrees(bearing),
            initial_aspect_deg=math.degrees(alpha))
    return None


def _draw_manoeuvres(rng: np.random.Generator, draw: TargetDraw,
                     cfg: RobustnessConfig) -> TargetDraw:
    """``draw`` with the manoeuvre of :class:`RobustnessConfig` (or none)."""
    if rng.random() >= cfg.manoeuvre_probability:
        return draw
    kind = int(rng.integers(3))  # 0 turn, 1 speed change, 2 both
    turn = _uniform(rng, cfg.turn_deg) * (1.0 if rng.random() < 0.5 else -1.0)
    factor = _uniform(rng, cfg.speed_factor)
    manoeuvre = {"t_s": round(_uniform(rng, cfg.time_fraction) * draw.tcpa, 1),
                 "course_change_deg": round(turn, 2) if kind != 1 else 0.0,
                 "speed_factor": round(factor, 3) if kind != 0 else 1.0,
                 "rate_deg_s": round(_uniform(rng, cfg.rate_deg_s), 3)}
    return replace(draw, manoeuvres=(manoeuvre,))


def _robustness_data(data: dict[str, Any], cfg: RobustnessConfig, seed: int, index: int,
                     own_vessel: str) -> None:
    """Plant mismatch and sensors of a robustness campaign, into ``data`` (in place)."""
    if cfg.plant_mismatch:
        spec = get_vessel(own_vessel)
        data["vessels"] = {"mismatched": {
            "length": spec.geometry.length, "beam": spec.geometry.beam,
            "full": full_config(mismatched_hull(spec.diagonal())),
            "limits": {"tau_u_min": spec.limits.tau_u_min, "tau_u_max": spec.limits.tau_u_max,
                       "tau_r_min": spec.limits.tau_r_min, "tau_r_max": spec.limits.tau_r_max},
            "source": "vesselmpc.models.mismatch.mismatched_hull (robustness campaign)"}}
        data["plant"] = {"vessel": "mismatched"}
    if cfg.sensors is not None:
        sensors = cfg.sensors.model_dump()
        run_seed = int(seed) * 100_000 + int(index)
        sensors["seed"] = run_seed
        sensors["targets"]["seed"] = run_seed
        data["sensors"] = sensors


def route_length(cfg: GeneratorConfig, duration: float) -> float:
    """Length of own ship's straight route, m: the run and one horizon, plus 1 km."""
    return cfg.own_speed * (duration + cfg.horizon.duration) + 1000.0


def _scenario_data(name: str, index: int, duration: float, domain: DomainType,
                   targets: Sequence[TargetDraw], cfg: GeneratorConfig, pad_targets: bool,
                   description: str, lane: ChartLane | None = None) -> dict[str, Any]:
    length = route_length(cfg, duration)
    start = {"north": 0.0, "east": 0.0, "heading_deg": 0.0}
    route = [[0.0, 0.0], [round(length, 1), 0.0]]
    if lane is not None:
        start = {"north": lane.north, "east": lane.east, "heading_deg": lane.heading_deg}
        route = waters.lane_route(lane, length)
    collision: dict[str, Any] = {"enabled": True, "domain": domain,
                                 "safety_distance": cfg.domain.safety_distance(domain)}
    if pad_targets:
        collision["max_targets"] = cfg.max_targets
    return {
        "scenario": {"name": f"{name}-{index:05d}", "description": description,
                     "duration": float(duration), "source": "vesselmpc campaign generator"},
        "own_ship": {"vessel": cfg.own_vessel,
                     "initial": {**start, "surge": cfg.own_speed},
                     "domain": _domain_table(domain, cfg)},
        "reference": {"type": "waypoints", "waypoints": route, "speed": cfg.own_speed},
        "controller": {"horizon": cfg.horizon.model_dump()},
        "collision": collision,
        "targets": [{"id": t.id, "vessel": cfg.target_vessel, "north": round(t.north, 3),
                     "east": round(t.east, 3), "course_deg": round(t.course_deg, 4),
                     "speed": round(t.speed, 4), "length": cfg.target_length,
                     "beam": cfg.target_beam,
                     **({"manoeuvres": [dict(m) for m in t.manoeuvres]} if t.manoeuvres else {})}
                    for t in targets],
        **({"chart": waters.chart_section(cfg.waters)} if cfg.waters is not None else {}),
    }


def _digest(data: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:8]


def generate_scenario(config: GeneratorConfig, seed: int, index: int, duration: float,
                      name: str = "campaign", overrides: Sequence[str] = (),
                      pad_targets: bool = False) -> GeneratedScenario:
    """Scenario ``index`` of ``seed`` (see the module docstring); validated.

    Args:
        config: the distributions.
        seed: campaign seed; with ``index`` it fixes every draw.
        index: run number (>= 0).
        duration: simulated time, s; must leave ``post_cpa`` after the latest TCPA.
        name: campaign name (scenario names are ``{name}-{index:05d}``).
        overrides: ``key.path=value`` assignments applied to every scenario.
        pad_targets: size the OCP for ``max_targets`` (one solver for all runs).
    """
    if config.tcpa[1] + config.post_cpa > duration:
        raise ConfigError("generator.tcpa", f"the latest TCPA {config.tcpa[1]:g} s plus "
                          f"post_cpa {config.post_cpa:g} s exceeds the duration {duration:g} s")
    if index < 0:
        raise ConfigError("index", f"must be >= 0, got {index}")
    rng = np.random.default_rng([int(seed), int(index)])
    spec = get_vessel(config.own_vessel)
    colregs = ColregsConfig()
    weights = np.asarray(config.mix.weights()) / sum(config.mix.weights())
    lane: ChartLane | None = None
    if config.waters is not None:  # a stream of its own: the open-sea draws stay those
        waters.check_lanes(config.waters, route_length(config, duration))
        lanes = config.waters.lanes
        lane = lanes[int(np.random.default_rng([int(seed), int(index), 15])
                         .integers(len(lanes)))]
    for _ in range(config.max_attempts):
        n_targets = int(rng.integers(config.min_targets, config.max_targets + 1))
        domain: DomainType = config.domains[int(rng.integers(len(config.domains)))]
        draws: list[TargetDraw] = []
        for j in range(n_targets):
            kind = ENCOUNTER_TYPES[int(rng.choice(len(ENCOUNTER_TYPES), p=weights))]
            draw = None
            for _attempt in range(config.max_attempts):
                draw = _draw_target(rng, f"T{j + 1}", kind, config, domain, colregs)
                if draw is not None:
                    break
            if draw is None:
                raise ConfigError(f"generator.{kind}", "no draw matched the encounter type "
                                  f"in {config.max_attempts} attempts; widen its sector")
            draws.append(draw)
        # the avoidability test works in own ship's frame (at the origin, heading north)
        cv = [d.track() for d in draws]
        if lane is not None and config.waters is not None:
            draws = waters.place_on_lane(draws, lane)
            if not waters.targets_in_water(draws, config.waters, duration):
                continue
        result = check_avoidable(cv, config.own_speed, duration, domain, config.domain, spec,
                                 config.avoidability)
        if result.avoidable or not config.require_avoidable:
            break
    else:
        if config.waters is not None:
            raise ConfigError("generator.waters", "no draw with every target in navigable "
                              f"water (and avoidable, if required) in {config.max_attempts} "
                              "attempts; widen the sectors or lower target_clearance_m")
        raise ConfigError("generator.require_avoidable", "no avoidable scenario in "
                          f"{config.max_attempts} attempts")
    robust = config.robustness
    if robust is not None:  # a stream of its own: the encounters stay those of the seed
        extra = np.random.default_rng([int(seed), int(index), 12])
        draws = [_draw_manoeuvres(extra, d, robust) for d in draws]
    flag = "yes" if result.avoidable else "no"
    description = (f"generated {'+'.join(d.encounter for d in draws)} ({domain} domain); "
                   f"avoidable by construction: {flag} ({result.escape or result.reason})")
    data = _scenario_data(name, index, duration, domain, draws, config, pad_targets,
                          description, lane)
    if robust is not None:
        _robustness_data(data, robust, seed, index, config.own_vessel)
    for assignment in overrides:
        apply_override(data, assignment)
    scenario = validate_scenario(copy.deepcopy(data), source=f"{name} run {index}")
    return GeneratedScenario(index=index, run_id=f"{index:05d}-{_digest(data)}",
                             scenario=scenario, data=data, domain=domain,
                             targets=tuple(draws), avoidability=result)


def generate_scenarios(config: GeneratorConfig, seed: int, runs: int, duration: float,
                       name: str = "campaign", overrides: Sequence[str] = (),
                       pad_targets: bool = False, start: int = 0) -> list[GeneratedScenario]:
    """Scenarios ``start .. start + runs - 1`` of ``seed`` (see :func:`generate_scenario`)."""
    if runs < 0:
        raise ConfigError("runs", f"must be >= 0, got {runs}")
    return [generate_scenario(config, seed, i, duration, name, overrides, pad_targets)
            for i in range(start, start + runs)]


def write_scenarios(generated: Sequence[GeneratedScenario], directory: str | Path) -> list[Path]:
    """Write each scenario as ``{name}.toml`` (draws and flag in the header comment)
    plus ``manifest.json`` with the metadata of all; returns the scenario files."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for g in generated:
        header = [f"Generated by vesselmpc campaign: run {g.run_id}",
                  f"encounters: {g.encounters}; domain: {g.domain}",
                  f"avoidable_by_construction = {str(g.avoidable).lower()} "
                  f"({g.avoidability.escape or g.avoidability.reason})"]
        for t in g.targets:
            header.append(f"{t.id}: {t.encounter}, bearing {t.bearing_deg:.1f} deg, speed ratio "
                          f"{t.speed_ratio:.2f}, TCPA {t.tcpa:.0f} s, DCPA {t.dcpa:.1f} m")
        path = out / f"{g.scenario.scenario.name}.toml"
        path.write_text(toml_writer.dumps(g.data, header=header))
        files.append(path)
    manifest = [g.metadata() for g in generated]
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1))
    return files
