"""The Imazu problem: 22 encounters of 1-3 non-yielding targets meeting own ship at one point.

Imazu (1987) set 22 standard encounter situations for collision-avoidance methods;
they are used as a benchmark e.g. by Sawada, Sato and Majima (2021, J. Mar. Sci.
Technol. 26:509-524, Table 4). Own ship heads north; every target holds course and
speed and, without action, all ships reach the same point at the same time. The
courses below (deg, clockwise from own course) and speed ratios (target / own speed;
0.7 for the slower ships being overtaken) follow that table as transcribed in public
code (e.g. TUD-RL's Imazu environment and an IR-SIM generator): cases 1-4 have one
target, 5-11 two, 12-22 three. In that transcription cases 5 and 8 are identical.

Geometry here: own ship starts at the origin at ``generator.own_speed`` heading north;
the meeting point is ``(own_speed * tcpa, 0)``; target ``i`` starts at ``meeting -
v_i * tcpa`` (fixed encounters with every target on a collision course,
:mod:`vesselmpc.encounters.fixed`). Each case runs once per domain of
``generator.domains`` (44 runs with circle and ellipse), with the domain sizes, vessels
and the avoidability test of ``[generator]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, field_validator

from vesselmpc.colav.colregs import ColregsConfig
from vesselmpc.encounters.draws import TargetDraw
from vesselmpc.encounters.fixed import case_scenarios, crossing_targets
from vesselmpc.encounters.generator import GeneratedScenario
from vesselmpc.encounters.settings import GeneratorConfig
from vesselmpc.errors import ConfigError

IMAZU_CASES: dict[int, tuple[tuple[float, float], ...]] = {
    1: ((180.0, 1.0),),
    2: ((-90.0, 1.0),),
    3: ((0.0, 0.7),),
    4: ((45.0, 1.0),),
    5: ((180.0, 1.0), (-90.0, 1.0)),
    6: ((-10.0, 1.0), (-45.0, 1.0)),
    7: ((0.0, 0.7), (-45.0, 1.0)),
    8: ((180.0, 1.0), (-90.0, 1.0)),
    9: ((-90.0, 1.0), (-30.0, 1.0)),
    10: ((-90.0, 1.0), (15.0, 1.0)),
    11: ((90.0, 1.0), (-30.0, 1.0)),
    12: ((180.0, 1.0), (10.0, 1.0), (-45.0, 1.0)),
    13: ((180.0, 1.0), (10.0, 1.0), (45.0, 1.0)),
    14: ((-90.0, 1.0), (-10.0, 1.0), (-45.0, 1.0)),
    15: ((0.0, 0.7), (-90.0, 1.0), (-45.0, 1.0)),
    16: ((90.0, 1.0), (-90.0, 1.0), (45.0, 0.7)),
    17: ((0.0, 0.7), (10.0, 1.0), (-45.0, 1.0)),
    18: ((-135.0, 1.0), (-15.0, 1.0), (-30.0, 1.0)),
    19: ((-135.0, 1.0), (15.0, 1.0), (-15.0, 1.0)),
    20: ((0.0, 0.7), (-90.0, 1.0), (-15.0, 1.0)),
    21: ((-90.0, 1.0), (15.0, 1.0), (-15.0, 1.0)),
    22: ((0.0, 0.7), (-90.0, 1.0), (-30.0, 1.0)),
}
"""Imazu case -> ``((course_deg, speed_ratio), ...)`` per target."""


class ImazuConfig(BaseModel):
    """``[imazu]``: which cases, and when the ships meet.

    ``tcpa``: time (s) at which all ships would meet without action; ``post_cpa``: how
    long the run goes on after it (s); ``cases``: case numbers 1-22.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    cases: Annotated[list[Annotated[int, Field(ge=1, le=22)]], Field(min_length=1)] = list(
        range(1, 23))
    tcpa: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 900.0
    post_cpa: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 700.0

    @field_validator("cases")
    @classmethod
    def _unique(cls, value: list[int]) -> list[int]:
        if len(set(value)) != len(value):
            raise ValueError(f"case numbers must be unique, got {value}")
        return value

    def runs(self, generator: GeneratorConfig) -> int:
        """Number of runs: cases times domains."""
        return len(self.cases) * len(generator.domains)


def case_targets(case: int, own_speed: float, tcpa: float,
                 colregs: ColregsConfig | None = None) -> list[TargetDraw]:
    """The targets of Imazu ``case`` for own ship at the origin heading north."""
    if case not in IMAZU_CASES:
        raise ConfigError("imazu.cases", f"unknown Imazu case {case!r} (1-22)")
    return crossing_targets([(course, ratio, 0.0) for course, ratio in IMAZU_CASES[case]],
                            own_speed, tcpa, colregs)


def imazu_scenarios(imazu: ImazuConfig, generator: GeneratorConfig, duration: float,
                    name: str = "imazu", overrides: Sequence[str] = (),
                    pad_targets: bool = False) -> list[GeneratedScenario]:
    """Every case of ``imazu`` with every domain of ``generator``, validated."""
    if imazu.tcpa + imazu.post_cpa > duration:
        raise ConfigError("imazu.tcpa", f"tcpa {imazu.tcpa:g} s plus post_cpa "
                          f"{imazu.post_cpa:g} s exceeds campaign.duration {duration:g} s")
    cases = [(f"Imazu case {case}", case_targets(case, generator.own_speed, imazu.tcpa))
             for case in imazu.cases]
    return case_scenarios(cases, generator, duration, name, overrides, pad_targets,
                          "Imazu (1987) as in Sawada et al. (2021), Table 4")
