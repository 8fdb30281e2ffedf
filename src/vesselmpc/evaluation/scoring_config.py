"""Every threshold and weight of the run scoring, in one settings section.

The ``[scoring]`` table of a campaign file sets any of these fields (unknown keys are
errors that name the key). Lengths in m, times in s, speeds in m/s, angles in degrees
in the fields named ``*_deg`` (converted to rad by the ``*_rad`` properties).

The structure of the scores follows Woerner et al. (2018), "Quantifying protocol
evaluation for autonomous collision avoidance", Autonomous Robots,
doi:10.1007/s10514-018-9765-y, and Minne (2017), "Automatic testing of maritime
collision avoidance algorithms", MSc thesis, NTNU, as used by Hagen et al. (2023),
"Safety and COLREG evaluation for marine collision avoidance algorithms", Ocean
Engineering, doi:10.1016/j.oceaneng.2023.115991. The default numbers are chosen
here for the 32 m vessel of the source and its 100 m circular domain (Table 7.1).
The range weights give the same scores as Minne's (2017) ``gamma_nm = 0.4``,
``gamma_col = 0.6`` at R_nm and R_col (0.6 and 0), with 0.1 of the 0.4 spent between
R_pref and R_min; ``gamma17_safety`` (0.6), ``gamma17_port`` (0.7), the apparent
course change (30 deg) and the largest non-apparent penalty (0.5) are of the size
Minne (2017) uses. See docs/campaigns.md.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, overload

from pydantic import ConfigDict, Field, model_validator

from vesselmpc.colav.colregs import ColregsConfig
from vesselmpc.errors import ConfigError
from vesselmpc.validation import Strict, validate_model

Value = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
"""Every scoring setting is a finite number >= 0 (further bounds below)."""


class _Radians:
    """A ``*_deg`` setting read in rad: ``name_rad = _Radians("name_deg")``."""

    def __init__(self, degrees: str) -> None:
        self.degrees = degrees

    @overload
    def __get__(self, obj: None, owner: type) -> _Radians: ...
    @overload
    def __get__(self, obj: object, owner: type) -> float: ...
    def __get__(self, obj: object | None, owner: type) -> float | _Radians:
        if obj is None:
            return self
        return math.radians(getattr(obj, self.degrees))


class ScoringConfig(Strict):
    """Thresholds (SI, degrees in ``*_deg``) and weights (dimensionless) of the scores.

    Range score (Woerner 2018; Minne 2017):
        range_preferred: R_pref, passing distance a prudent mariner aims for, m.
        range_minimum: R_min, minimum acceptable distance at CPA, m (the domain radius).
        range_near_miss: R_nm, near-miss distance, m.
        range_collision: R_col, a collision is most likely below this CPA distance, m.
        gamma_preferred: score lost between R_pref and R_min (our addition, so that the
            preferred range enters the score; 0 gives Minne's form).
        gamma_near_miss: score lost between R_min and R_nm.
        gamma_collision: further score lost between R_nm and R_col (score 0 below R_col
            when ``gamma_preferred + gamma_near_miss + gamma_collision = 1``).

    Entry criteria (when the rules start to apply to a target; the risk test of
    :mod:`vesselmpc.colav.colregs`):
        entry_dcpa: DCPA below this, m.
        entry_tcpa: ``0 < TCPA`` below this, s.
        entry_range: range below this, m.
        abaft_beam_deg, ahead_tolerance_deg, reciprocal_tolerance_deg: classifier
            sectors (rules 13 and 14), deg.

    Manoeuvres (course over ground and speed over ground, from the entry to the CPA):
        course_change_detectable_deg: smallest course change counted as a manoeuvre.
        speed_change_detectable: smallest speed change counted as a manoeuvre, m/s.
        course_change_apparent_deg: a course change "readily apparent" (rule 8(b)).
        speed_reduction_apparent: relative speed reduction that is apparent (0..1).
        non_apparent_max: largest non-apparent-manoeuvre penalty (R_max).
        course_min_speed: below this speed over ground (m/s) the heading stands in for
            the course (the course of a nearly stopped ship is noise).
        excursion_offset: a manoeuvre made for another target is still under way at a
            target's entry while own ship is off its track at the first entry by more
            than this (m), also when back on that course (a parallel track).

    Rule 14: starboard_turn_deg (a starboard alteration of at least this gets full
    credit), port_turn_deg (a port alteration beyond this counts as a port turn),
    gamma14_non_starboard, gamma14_delay, gamma14_starboard_passing.
    Rule 13 / 15: gamma13_ahead, ahead13_distance (m: crossing the overtaken vessel's
    track this close ahead of it counts as cutting ahead), gamma15_ahead,
    ahead15_distance (m).
    Rule 17: stand_on_action_range (m: below this range the stand-on vessel may act,
    17(a)(ii)/(b)), speed_change_apparent (m/s), gamma17_safety, gamma17_course,
    gamma17_speed, gamma17_port.
    Collision: hull_margin (m added to the half length and half beam of both hulls).
    """

    model_config = ConfigDict(ignored_types=(_Radians,))

    range_preferred: Value = 200.0
    range_minimum: Value = 100.0
    range_near_miss: Value = 50.0
    range_collision: Value = 32.0
    gamma_preferred: Value = 0.1
    gamma_near_miss: Value = 0.3
    gamma_collision: Value = 0.6

    entry_dcpa: Value = 500.0
    entry_tcpa: Value = 600.0
    entry_range: Value = 5000.0
    abaft_beam_deg: Value = 112.5
    ahead_tolerance_deg: Value = 10.0
    reciprocal_tolerance_deg: Value = 15.0

    course_change_detectable_deg: Value = 3.0
    speed_change_detectable: Value = 0.2
    course_change_apparent_deg: Value = 30.0
    speed_reduction_apparent: Value = 0.5
    non_apparent_max: Value = 0.5
    course_min_speed: Value = 0.5
    excursion_offset: Value = 50.0

    starboard_turn_deg: Value = 20.0
    port_turn_deg: Value = 10.0
    gamma14_non_starboard: Value = 0.6
    gamma14_delay: Value = 0.2
    gamma14_starboard_passing: Value = 1.0

    gamma13_ahead: Value = 0.3
    ahead13_distance: Value = 200.0
    gamma15_ahead: Value = 0.5
    ahead15_distance: Value = 1000.0

    stand_on_action_range: Value = 1100.0
    speed_change_apparent: Value = 1.0
    gamma17_safety: Value = 0.6
    gamma17_course: Value = 0.5
    gamma17_speed: Value = 0.5
    gamma17_port: Value = 0.7

    hull_margin: Value = 0.0

    @model_validator(mode="after")
    def _bounds(self) -> ScoringConfig:
        if not (self.range_preferred >= self.range_minimum > self.range_near_miss
                > self.range_collision > 0.0):
            raise ConfigError("scoring.range_minimum", "need range_preferred >= range_minimum "
                              "> range_near_miss > range_collision > 0")
        total = self.gamma_preferred + self.gamma_near_miss + self.gamma_collision
        if total > 1.0 + 1e-12:
            raise ConfigError("scoring.gamma_collision", "gamma_preferred + gamma_near_miss + "
                              f"gamma_collision must not exceed 1, got {total}")
        if not 90.0 < self.abaft_beam_deg < 180.0:
            raise ConfigError("scoring.abaft_beam_deg", "must lie between 90 and 180 deg")
        for name in ("ahead_tolerance_deg", "reciprocal_tolerance_deg"):
            if getattr(self, name) >= 90.0:
                raise ConfigError(f"scoring.{name}", "must be below 90 deg")
        for name in ("entry_dcpa", "entry_tcpa", "entry_range", "course_change_apparent_deg",
                     "starboard_turn_deg", "speed_change_apparent"):
            if getattr(self, name) <= 0.0:
                raise ConfigError(f"scoring.{name}", "must be positive")
        if self.course_change_detectable_deg >= self.course_change_apparent_deg:
            raise ConfigError("scoring.course_change_detectable_deg",
                              "must be below course_change_apparent_deg")
        if self.speed_change_detectable >= self.speed_change_apparent:
            raise ConfigError("scoring.speed_change_detectable",
                              "must be below speed_change_apparent")
        for name in ("speed_reduction_apparent", "non_apparent_max"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ConfigError(f"scoring.{name}", "must lie in (0, 1]")
        return self

    # -- angles in rad -------------------------------------------------------------------
    course_change_detectable_rad = _Radians("course_change_detectable_deg")
    course_change_apparent_rad = _Radians("course_change_apparent_deg")
    starboard_turn_rad = _Radians("starboard_turn_deg")
    port_turn_rad = _Radians("port_turn_deg")

    def colregs(self) -> ColregsConfig:
        """The classifier thresholds as :class:`vesselmpc.colav.ColregsConfig`."""
        return ColregsConfig(abaft_beam=math.radians(self.abaft_beam_deg),
                             ahead_tolerance=math.radians(self.ahead_tolerance_deg),
                             reciprocal_tolerance=math.radians(self.reciprocal_tolerance_deg),
                             dcpa_threshold=self.entry_dcpa, tcpa_horizon=self.entry_tcpa,
                             release_range=self.entry_dcpa)

    def as_dict(self) -> dict[str, float]:
        return self.model_dump()

    @classmethod
    def from_mapping(cls, data: dict[str, Any], where: str = "scoring") -> ScoringConfig:
        """Build from a mapping; a bad or unknown key is a :class:`ConfigError` naming it."""
        return _validated(cls, data, where)


def _validated(cls: type[ScoringConfig], data: dict[str, Any], where: str) -> ScoringConfig:
    try:
        return validate_model(cls, data, source=f"[{where}]", root=where, schema="scoring")
    except ConfigError as exc:
        field = exc.field if exc.field.startswith(f"{where}.") else f"{where}.{exc.field}"
        raise ConfigError(field, exc.problem.removesuffix(f" (in [{where}])")) from None
