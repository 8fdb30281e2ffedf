"""COLREGs situations (rules 13-17) in NED, a per-target label tracker, the side sign.

Angles (rad, wrapped to ``(-pi, pi]``, NED, clockwise positive):

- relative bearing ``beta``: the target seen from own bow, positive to starboard;
- aspect ``alpha``: own ship seen from the target's bow, positive on the target's
  starboard side;
- course difference ``target course - own course``.

Classification, given a risk of collision (DCPA below a threshold, ``0 < TCPA`` below
a horizon), in this order:

1. OVERTAKING, rule 13(a)-(c): own ship comes up "from a direction more than 22.5°
   abaft [the target's] beam", ``|alpha| >= 112.5°`` (the boundary counts: in doubt,
   assume overtaking). Own ship gives way. Rule 13 applies "notwithstanding" the
   other rules of Part B, so it comes first.
2. OVERTAKEN: the target comes up from more than 22.5° abaft own beam,
   ``|beta| > 112.5°``. Own ship stands on (rule 17).
3. HEAD_ON, rule 14: target "ahead or nearly ahead", ``|beta| <= ahead_tolerance``,
   on "reciprocal or nearly reciprocal courses",
   ``|course difference - 180°| <= reciprocal_tolerance`` (boundaries count, 14(c)).
   Both alter to starboard.
4. CROSSING_GIVE_WAY, rule 15: the target is on own starboard side, ``beta >= 0``
   (dead ahead resolved toward giving way); otherwise CROSSING_STAND_ON (rule 17).

The source's rules of section 7.2.3 compare headings with signs that only hold in a
counter-clockwise frame; these follow the rule text instead.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, fields
from enum import Enum
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav._expr import Expr
from vesselmpc.colav.cpa import closest_approach
from vesselmpc.colav.track import MIN_SPEED_FOR_COURSE, TargetTrack
from vesselmpc.conventions import wrap_angle
from vesselmpc.errors import ConfigError


class Situation(Enum):
    """COLREGs situation of own ship with respect to one target."""

    SAFE = "safe"
    HEAD_ON = "head_on"  # rule 14: give way, both alter to starboard
    OVERTAKING = "overtaking"  # rule 13: own ship overtakes, gives way
    OVERTAKEN = "overtaken"  # rule 13/17: the target overtakes, own ship stands on
    CROSSING_GIVE_WAY = "crossing_give_way"  # rule 15: target on own starboard side
    CROSSING_STAND_ON = "crossing_stand_on"  # rule 17: target on own port side

    @property
    def give_way(self) -> bool:
        """Own ship has to keep out of the way (rule 16)."""
        return self in (Situation.HEAD_ON, Situation.OVERTAKING, Situation.CROSSING_GIVE_WAY)

    @property
    def stand_on(self) -> bool:
        """Own ship keeps course and speed (rule 17(a)), ready to act (17(b))."""
        return self in (Situation.OVERTAKEN, Situation.CROSSING_STAND_ON)


@dataclass(frozen=True)
class ColregsConfig:
    """COLREGs settings: the classifier's and tracker's thresholds (SI units, rad) and
    how own ship answers a situation (read by :mod:`vesselmpc.planning.slots`).

    The scenario section ``[collision.colregs]`` builds this object
    (:meth:`vesselmpc.scenario.collision.ColregsSection.build`).

    Attributes:
        enabled: False switches the COLREGs side rows off (situations are still
            classified and recorded; the domain constraint stays on).
        overtaking_side: ``"starboard"`` (as in the source) or ``"port"``: which side
            of the overtaken target own ship passes.
        form: ``"track"``: head-on and overtaking rows on the target's track line,
            crossing give-way as "pass astern" of the target; ``"heading"``: the
            source's (7.15) on own course line in every situation (see
            :meth:`vesselmpc.control.problem.SymbolicOcp._side_row`).
        stand_on_action_time: a stand-on vessel acts (rule 17(b)) when the TCPA is
            below this, s (0: never).
        abaft_beam: bearing limit of rule 13(b), 90° + 22.5° = 112.5°.
        ahead_tolerance: "ahead or nearly ahead" of rule 14(b), ``|beta|`` up to 10°.
        reciprocal_tolerance: "nearly reciprocal" courses of rule 14(a), 15°.
        dcpa_threshold: risk when DCPA is below this, m (500 m, five times the safety
            radius of Table 7.1).
        tcpa_horizon: ... and ``0 < TCPA`` below this, s (600 s, three horizons of 200 s).
        release_range: a held label is released once the CPA is past, the range opens
            and the range is at least this, m ("past and clear", rule 13(d)).
    """

    abaft_beam: float = math.radians(112.5)
    ahead_tolerance: float = math.radians(10.0)
    reciprocal_tolerance: float = math.radians(15.0)
    dcpa_threshold: float = 500.0
    tcpa_horizon: float = 600.0
    release_range: float = 500.0
    enabled: bool = True
    overtaking_side: Literal["starboard", "port"] = "starboard"
    form: Literal["track", "heading"] = "track"
    stand_on_action_time: float = 150.0

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name in _CHOICES or f.name == "enabled":
                continue
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ConfigError(f"colregs.{f.name}", f"must be a finite number, got {value!r}")
        if not math.pi / 2 < self.abaft_beam < math.pi:
            raise ConfigError("colregs.abaft_beam", "must lie between pi/2 and pi rad")
        for name in ("ahead_tolerance", "reciprocal_tolerance"):
            if not 0.0 <= getattr(self, name) < SECTOR_LIMIT:
                raise ConfigError(f"colregs.{name}", "must lie in [0, pi/2) rad")
        for name in ("dcpa_threshold", "tcpa_horizon"):
            if getattr(self, name) <= 0.0:
                raise ConfigError(f"colregs.{name}", "must be positive")
        for name in ("release_range", "stand_on_action_time"):
            if getattr(self, name) < 0.0:
                raise ConfigError(f"colregs.{name}", "must be non-negative")
        if not isinstance(self.enabled, bool):
            raise ConfigError("colregs.enabled", f"must be true or false, got {self.enabled!r}")
        for name, choices in _CHOICES.items():
            if getattr(self, name) not in choices:
                raise ConfigError(f"colregs.{name}", f"must be one of {list(choices)}, "
                                  f"got {getattr(self, name)!r}")


SECTOR_LIMIT = math.pi / 2
"""The head-on sector and the reciprocal-course tolerance lie in [0, SECTOR_LIMIT) rad."""

_CHOICES: dict[str, tuple[str, ...]] = {"overtaking_side": ("starboard", "port"),
                                        "form": ("track", "heading")}


@dataclass(frozen=True)
class EncounterAssessment:
    """Instantaneous assessment of one target (rad, m, s)."""

    situation: Situation
    risk: bool
    relative_bearing: float
    aspect: float
    course_difference: float
    range: float
    range_rate: float
    dcpa: float
    tcpa: float


def _wrap(angle: float) -> float:
    """Wrap to ``(-pi, pi]``, leaving angles already there untouched (exact boundaries)."""
    return angle if -math.pi < angle <= math.pi else wrap_angle(angle)


def classify_geometry(relative_bearing: float, aspect: float, course_difference: float,
                      config: ColregsConfig | None = None) -> Situation:
    """Situation from the angles (rad) alone, assuming a risk of collision."""
    cfg = config or ColregsConfig()
    beta = _wrap(float(relative_bearing))
    alpha = _wrap(float(aspect))
    reciprocal_error = abs(_wrap(float(course_difference) - math.pi))
    if abs(alpha) >= cfg.abaft_beam:
        return Situation.OVERTAKING
    if abs(beta) > cfg.abaft_beam:
        return Situation.OVERTAKEN
    if abs(beta) <= cfg.ahead_tolerance and reciprocal_error <= cfg.reciprocal_tolerance:
        return Situation.HEAD_ON
    return Situation.CROSSING_GIVE_WAY if beta >= 0.0 else Situation.CROSSING_STAND_ON


def _course(velocity: np.ndarray, heading: float) -> float:
    if float(np.hypot(velocity[0], velocity[1])) < MIN_SPEED_FOR_COURSE:
        return heading
    return float(np.arctan2(velocity[1], velocity[0]))


def assess_encounter(own_position: ArrayLike, own_velocity: ArrayLike, own_heading: float,
                     target: TargetTrack, config: ColregsConfig | None = None
                     ) -> EncounterAssessment:
    """Assess one target: angles, CPA, risk and situation.

    Args:
        own_position: ``[north, east]``, m.
        own_velocity: velocity over ground ``[v_north, v_east]``, m/s.
        own_heading: rad, clockwise from north.
        target: the target's track (heading defines its bow).
        config: thresholds.
    """
    cfg = config or ColregsConfig()
    p = np.asarray(own_position, dtype=float).reshape(2)
    v = np.asarray(own_velocity, dtype=float).reshape(2)
    rel = target.position - p
    true_bearing = math.atan2(rel[1], rel[0])
    beta = wrap_angle(true_bearing - own_heading)
    alpha = wrap_angle(true_bearing + math.pi - target.heading)
    dcourse = wrap_angle(target.course - _course(v, own_heading))
    cpa = closest_approach(p, v, target.position, target.velocity)
    dcpa, tcpa = float(cpa.dcpa), float(cpa.tcpa)
    risk = dcpa < cfg.dcpa_threshold and 0.0 < tcpa < cfg.tcpa_horizon
    situation = classify_geometry(beta, alpha, dcourse, cfg) if risk else Situation.SAFE
    return EncounterAssessment(situation, risk, beta, alpha, dcourse, float(cpa.range),
                               float(cpa.range_rate), dcpa, tcpa)


class EncounterTracker:
    """Situation label of one target, held while the encounter lasts.

    A label other than SAFE is set when a risk first appears and kept, whatever the
    bearing does later (rule 13(d) for overtaking; for all labels, so that the duty
    does not flicker while own ship manoeuvres). It is released to SAFE once the CPA
    has passed (``TCPA <= 0``), the range opens, the range is at least
    ``config.release_range`` and the target is abaft own beam (or the range is ten
    times ``release_range``). Every change is recorded as ``(time, label)``; the first
    update records the initial label.
    """

    def __init__(self, target_id: str, config: ColregsConfig | None = None) -> None:
        self.target_id = target_id
        self.config = config or ColregsConfig()
        self.label = Situation.SAFE
        self.last: EncounterAssessment | None = None
        self._history: list[tuple[float, Situation]] = []
        self._time = -math.inf

    @property
    def history(self) -> list[tuple[float, Situation]]:
        """``(time, label)`` changes, oldest first (a copy)."""
        return list(self._history)

    def update(self, time: float, own_position: ArrayLike, own_velocity: ArrayLike,
               own_heading: float, target: TargetTrack) -> Situation:
        """Assess the target at ``time`` (s, non-decreasing) and return the held label."""
        if target.id != self.target_id:
            raise ConfigError("target.id", f"tracker of {self.target_id!r} got {target.id!r}")
        if not math.isfinite(time) or time < self._time:
            raise ConfigError("time", f"must be finite and non-decreasing, got {time!r}")
        first = not self._history
        self._time = time
        a = assess_encounter(own_position, own_velocity, own_heading, target, self.config)
        self.last = a
        label = self.label
        if label is Situation.SAFE:
            label = a.situation
        elif self._past_and_clear(a):
            label = Situation.SAFE
        if first or label is not self.label:
            self._history.append((time, label))
        self.label = label
        return label


    def _past_and_clear(self, a: EncounterAssessment) -> bool:
        """CPA passed, range opening and at least ``release_range``, and the target
        abaft own beam (or ten times ``release_range`` away).

        The bearing condition keeps the label while own ship manoeuvres: a sharp turn
        or a slow-down can make the range open for a moment with the target still
        ahead (rule 13(d): "until she is finally past and clear").
        """
        cfg = self.config
        opening = a.tcpa <= 0.0 and a.range_rate >= 0.0 and a.range >= cfg.release_range
        behind = abs(a.relative_bearing) >= math.pi / 2 or a.range >= 10.0 * cfg.release_range
        return opening and behind


class ColregsTracker:
    """One :class:`EncounterTracker` per target id."""

    def __init__(self, config: ColregsConfig | None = None) -> None:
        self.config = config or ColregsConfig()
        self.trackers: dict[str, EncounterTracker] = {}

    def update(self, time: float, own_position: ArrayLike, own_velocity: ArrayLike,
               own_heading: float, targets: Iterable[TargetTrack]) -> dict[str, Situation]:
        """Update every given target; returns the held label of each, by id."""
        out: dict[str, Situation] = {}
        for target in targets:
            tracker = self.trackers.setdefault(target.id,
                                               EncounterTracker(target.id, self.config))
            out[target.id] = tracker.update(time, own_position, own_velocity, own_heading,
                                            target)
        return out


def port_side_measure(own_north: Expr, own_east: Expr, direction_north: Expr,
                      direction_east: Expr, target_north: Expr, target_east: Expr) -> Expr:
    """How far the target lies to PORT of own line of advance (the side measure of (7.14)).

    ``d_e (n_t - n) - d_n (e_t - e)`` with ``d`` the direction of the line: with a unit
    ``d`` the signed distance in m (positive to port), with a velocity ``d`` that times
    the speed. The printed (7.14) has the opposite sign in NED. The NMPC's side row
    uses it on own COURSE line (``d`` = velocity over ground, see
    :meth:`vesselmpc.control.problem.SymbolicOcp._side_row`): on the heading line it is
    satisfied by stopping and pointing the bow away. Works on floats, numpy arrays and
    CasADi expressions.
    """
    return direction_east * (target_north - own_north) - direction_north * (target_east
                                                                             - own_east)
