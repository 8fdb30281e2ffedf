"""Fixed encounters: targets given by course, speed ratio and where they cross own track.

The ``[fixed]`` section of a campaign file (:class:`FixedConfig`) lists named cases,
each of one or more targets that hold course and speed. Own ship starts at the origin
at ``generator.own_speed`` heading north, as in the generator and the Imazu suite
(:mod:`vesselmpc.encounters.imazu`, whose cases are fixed encounters with every
target at the meeting point). Target ``i`` of a case, with course ``course_deg``
(clockwise from own course, which is north), speed ``speed_ratio x own_speed`` and
offset ``ahead_m``, passes the point ``(own_speed x tcpa + ahead_m, 0)`` of own
track at time ``tcpa``, when own ship is at ``(own_speed x tcpa, 0)``: its track
crosses own track ``ahead_m`` ahead of own ship (negative: astern); ``ahead_m = 0``
is a collision course. Each case runs once per domain of ``generator.domains``, with
the domain sizes, vessels and the avoidability test of ``[generator]``.

Example, a ferry from starboard at right angles crossing 300 m ahead::

    [fixed]
    tcpa = 900.0
    post_cpa = 700.0

    [[fixed.cases]]
    name = "starboard_300"
    targets = [{course_deg = -90.0, speed_ratio = 1.0, ahead_m = 300.0}]
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Sequence
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from vesselmpc.colav.colregs import ColregsConfig, classify_geometry
from vesselmpc.colav.cpa import closest_approach
from vesselmpc.conventions import wrap_angle
from vesselmpc.encounters.avoidability import check_avoidable, contact_distance
from vesselmpc.encounters.draws import TargetDraw
from vesselmpc.encounters.generator import GeneratedScenario, _digest, _scenario_data
from vesselmpc.encounters.settings import DomainSizes, DomainType, GeneratorConfig
from vesselmpc.models.library import get_vessel
from vesselmpc.scenario.loader import apply_override, validate_scenario

_Finite = Annotated[float, Field(allow_inf_nan=False)]


class FixedTarget(BaseModel):
    """One target of a fixed case: course (deg, clockwise from own course), speed
    ratio (target / own speed) and where its track crosses own track (m ahead of own
    ship at ``tcpa``; negative astern)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    course_deg: _Finite
    speed_ratio: Annotated[float, Field(gt=0.0, le=5.0, allow_inf_nan=False)] = 1.0
    ahead_m: Annotated[float, Field(ge=-20_000.0, le=20_000.0, allow_inf_nan=False)] = 0.0


class FixedCase(BaseModel):
    """A named case: its targets (1-10)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$", min_length=1, max_length=40)]
    targets: Annotated[list[FixedTarget], Field(min_length=1, max_length=10)]


class FixedConfig(BaseModel):
    """``[fixed]``: the cases, and when the targets cross own track (``tcpa``, s) and
    how long the run goes on after it (``post_cpa``, s)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    cases: Annotated[list[FixedCase], Field(min_length=1)]
    tcpa: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 900.0
    post_cpa: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 700.0

    @field_validator("cases")
    @classmethod
    def _unique(cls, value: list[FixedCase]) -> list[FixedCase]:
        names = [c.name for c in value]
        if len(set(names)) != len(names):
            raise ValueError(f"case names must be unique, got {names}")
        return value

    def runs(self, generator: GeneratorConfig) -> int:
        """Number of runs: cases times domains."""
        return len(self.cases) * len(generator.domains)


def crossing_targets(targets: Sequence[tuple[float, float, float]], own_speed: float,
                     tcpa: float, colregs: ColregsConfig | None = None) -> list[TargetDraw]:
    """The draws of targets ``(course_deg, speed_ratio, ahead_m)`` for own ship at the
    origin heading north at ``own_speed`` (m/s), crossing at ``tcpa`` (s)."""
    cfg = colregs or ColregsConfig()
    own_v = np.array([own_speed, 0.0])
    draws = []
    for j, (course_deg, ratio, ahead) in enumerate(targets):
        course = math.radians(course_deg)
        speed = ratio * own_speed
        unit = np.array([math.cos(course), math.sin(course)])
        start = np.array([own_speed * tcpa + ahead, 0.0]) - speed * tcpa * unit
        bearing = math.atan2(start[1], start[0])
        alpha = wrap_angle(bearing + math.pi - course)
        situation = classify_geometry(wrap_angle(bearing), alpha, wrap_angle(course), cfg)
        cpa = closest_approach(np.zeros(2), own_v, start, speed * unit)
        # a collision course (ahead_m = 0) meets at tcpa exactly
        t_cpa, d_cpa = (tcpa, 0.0) if ahead == 0.0 else (float(cpa.tcpa), float(cpa.dcpa))
        draws.append(TargetDraw(
            id=f"T{j + 1}", encounter=situation.value,  # type: ignore[arg-type]
            bearing_deg=math.degrees(bearing), speed_ratio=ratio, tcpa=t_cpa,
            dcpa=d_cpa, dcpa_fraction=0.0, side=1 if ahead >= 0.0 else -1,
            north=float(start[0]), east=float(start[1]), course_deg=course_deg % 360.0,
            speed=speed, initial_range=float(np.hypot(*start)),
            initial_bearing_deg=math.degrees(bearing), initial_aspect_deg=math.degrees(alpha)))
    return draws


def _with_fraction(draw: TargetDraw, domain: DomainType, sizes: DomainSizes,
                   own_speed: float) -> TargetDraw:
    """``draw`` with its DCPA as a fraction of the distance at which the domains touch
    along the direction of the CPA (as the generator draws it)."""
    if draw.dcpa <= 0.0:
        return dataclasses.replace(draw, dcpa_fraction=0.0)
    course = math.radians(draw.course_deg)
    at_cpa = (np.array([draw.north, draw.east])
              + draw.tcpa * (draw.speed * np.array([math.cos(course), math.sin(course)])
                             - np.array([own_speed, 0.0])))
    direction = math.atan2(at_cpa[1], at_cpa[0])
    reach = contact_distance(domain, sizes, 0.0, course, direction)
    return dataclasses.replace(draw, dcpa_fraction=draw.dcpa / reach)


def case_scenarios(cases: Sequence[tuple[str, list[TargetDraw]]], generator: GeneratorConfig,
                   duration: float, name: str, overrides: Sequence[str], pad_targets: bool,
                   source: str) -> list[GeneratedScenario]:
    """Every ``(label, draws)`` case with every domain of ``generator``, validated, in
    that order (run index = case x domains + domain)."""
    spec = get_vessel(generator.own_vessel)
    out = []
    for c, (label, case_draws) in enumerate(cases):
        cv = [d.track() for d in case_draws]
        for k, domain in enumerate(generator.domains):
            draws = [_with_fraction(d, domain, generator.domain, generator.own_speed)
                     for d in case_draws]
            index = c * len(generator.domains) + k
            result = check_avoidable(cv, generator.own_speed, duration, domain,
                                     generator.domain, spec, generator.avoidability)
            description = f"{label}: {'+'.join(d.encounter for d in draws)} ({domain} domain)"
            data = _scenario_data(name, index, duration, domain, draws, generator, pad_targets,
                                  description)
            data["scenario"]["source"] = source
            for assignment in overrides:
                apply_override(data, assignment)
            scenario = validate_scenario(copy.deepcopy(data), source=f"{name} {label}")
            out.append(GeneratedScenario(index=index, run_id=f"{index:05d}-{_digest(data)}",
                                         scenario=scenario, data=data, domain=domain,
                                         targets=tuple(draws), avoidability=result))
    return out


def fixed_scenarios(fixed: FixedConfig, generator: GeneratorConfig, duration: float,
                    name: str = "fixed", overrides: Sequence[str] = (),
                    pad_targets: bool = False) -> list[GeneratedScenario]:
    """Every case of ``fixed`` with every domain of ``generator``, validated."""
    cases = [(f"case {case.name}", crossing_targets(
        [(t.course_deg, t.speed_ratio, t.ahead_m) for t in case.targets],
        generator.own_speed, fixed.tcpa)) for case in fixed.cases]
    return case_scenarios(cases, generator, duration, name, overrides, pad_targets,
                          "vesselmpc campaign, fixed encounters")
