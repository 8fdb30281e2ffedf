"""The score and penalty formulas of one encounter, on plain numbers (no arrays).

Scores lie in [0, 1] (1: compliant), penalties in [0, 1] (0: no fault). The forms
follow Woerner et al. (2018), Autonomous Robots, doi:10.1007/s10514-018-9765-y (the
range metric, the head-on algorithm with its port-to-port bearing score, the
non-apparent manoeuvre and stand-on penalties) and Minne (2017), NTNU MSc thesis (the
delay penalty by ranges, the rule 16 product, rule 17 with its safety and port-turn
terms), as used by Hagen et al. (2023), doi:10.1016/j.oceaneng.2023.115991. The formulas are written
here from those definitions; docs/campaigns.md lists where we depart from them.
Angles in rad: relative bearing ``beta`` (target seen from own bow) and aspect
``alpha`` (own ship seen from the target's bow), both positive to starboard.
"""

from __future__ import annotations

import math

from vesselmpc.evaluation.scoring_config import ScoringConfig


def _clip01(value: float) -> float:
    return float(min(1.0, max(0.0, value)))


def range_score(r_cpa: float, cfg: ScoringConfig) -> float:
    """Range score of the distance at CPA (m): piecewise linear in the four ranges.

    1 at and beyond R_pref; falls by ``gamma_preferred`` to R_min, by
    ``gamma_near_miss`` to R_nm and by ``gamma_collision`` to R_col; 0 below R_col.
    """
    r = float(r_cpa)
    if r >= cfg.range_preferred:
        return 1.0
    if r >= cfg.range_minimum:
        span = cfg.range_preferred - cfg.range_minimum
        frac = 0.0 if span <= 0 else (cfg.range_preferred - r) / span
        return _clip01(1.0 - cfg.gamma_preferred * frac)
    if r >= cfg.range_near_miss:
        frac = (cfg.range_minimum - r) / (cfg.range_minimum - cfg.range_near_miss)
        return _clip01(1.0 - cfg.gamma_preferred - cfg.gamma_near_miss * frac)
    if r >= cfg.range_collision:
        frac = (cfg.range_near_miss - r) / (cfg.range_near_miss - cfg.range_collision)
        return _clip01(1.0 - cfg.gamma_preferred - cfg.gamma_near_miss
                       - cfg.gamma_collision * frac)
    return 0.0


def delay_penalty(r_entry: float, r_manoeuvre: float | None, r_cpa: float) -> float:
    """Late action (Minne 2017): share of the closing range used before acting.

    ``(r_entry - r_manoeuvre) / (r_entry - r_cpa)`` clipped to [0, 1]; 1 without
    any manoeuvre, 0 when the range did not close.
    """
    if r_manoeuvre is None:
        return 1.0
    closing = r_entry - r_cpa
    if closing <= 0.0:
        return 0.0
    return _clip01((r_entry - r_manoeuvre) / closing)


def non_apparent_course_penalty(course_change: float, cfg: ScoringConfig) -> float:
    """``R_max * max(0, 1 - (dchi / dchi_app)^2)`` for the largest course change (rad)."""
    ratio = abs(course_change) / cfg.course_change_apparent_rad
    return cfg.non_apparent_max * max(0.0, 1.0 - ratio * ratio)


def non_apparent_speed_penalty(reduction_fraction: float, cfg: ScoringConfig) -> float:
    """``R_max * max(0, 1 - f / f_app)`` for the relative speed reduction ``f`` (0..1)."""
    return cfg.non_apparent_max * max(0.0, 1.0 - max(0.0, reduction_fraction)
                                      / cfg.speed_reduction_apparent)


def non_apparent_penalty(course_change: float, reduction_fraction: float,
                         cfg: ScoringConfig) -> float:
    """Rule 8(b)/16: an apparent course change OR an apparent speed reduction suffices."""
    return min(non_apparent_course_penalty(course_change, cfg),
               non_apparent_speed_penalty(reduction_fraction, cfg))


def non_starboard_penalty(dominant_change: float, initial_port: bool,
                          cfg: ScoringConfig) -> float:
    """Rule 14(a): 1 for a port turn or no turn, 0 for a starboard turn of at least
    ``starboard_turn_deg``; linear in between. ``dominant_change`` (rad, + starboard)
    is the largest course change before the CPA; ``initial_port``: the first alteration
    went to port beyond ``port_turn_deg``.
    """
    if initial_port:
        return 1.0
    return _clip01(1.0 - dominant_change / cfg.starboard_turn_rad)


def port_to_port_score(beta_cpa: float, alpha_cpa: float) -> float:
    """Woerner's head-on passing score ``((1 - sin beta)/2)^2 ((1 - sin alpha)/2)^2``.

    1 when each ship has the other abeam to port at the CPA, 0 when either has it
    abeam to starboard (signs for NED, clockwise-positive bearings).
    """
    sb = ((1.0 - math.sin(beta_cpa)) / 2.0) ** 2
    sa = ((1.0 - math.sin(alpha_cpa)) / 2.0) ** 2
    return float(sb * sa)


def rule14_score(p_non_starboard: float, p_delay: float, p_starboard_passing: float,
                 p_non_apparent_course: float, cfg: ScoringConfig) -> float:
    """Head-on: ``(1 - g_nsb P_nsb - g_delay P_delay - g_sts P_sts) (1 - P_na,chi)``."""
    core = (1.0 - cfg.gamma14_non_starboard * p_non_starboard - cfg.gamma14_delay * p_delay
            - cfg.gamma14_starboard_passing * p_starboard_passing)
    return _clip01(core) * (1.0 - p_non_apparent_course)


def rule16_score(s_range: float, p_delay: float, p_non_apparent: float) -> float:
    """Give-way vessel: ``S_range (1 - P_delay) (1 - P_na)`` (early and substantial action)."""
    return _clip01(s_range * (1.0 - p_delay) * (1.0 - p_non_apparent))


def rule13_score(s16: float, p_ahead: float, cfg: ScoringConfig) -> float:
    """Overtaking vessel: rule 16 minus the penalty for cutting ahead of the overtaken."""
    return _clip01(s16 - cfg.gamma13_ahead * p_ahead)


def rule15_score(s16: float, p_ahead: float, cfg: ScoringConfig) -> float:
    """Crossing, give-way: rule 16 minus the penalty for crossing ahead (rule 15)."""
    return _clip01(s16 - cfg.gamma15_ahead * p_ahead)


def stand_on_course_penalty(course_change: float, cfg: ScoringConfig) -> float:
    """Course change (rad) of the stand-on vessel before action is required, in [0, 1]."""
    lo, hi = cfg.course_change_detectable_rad, cfg.course_change_apparent_rad
    return _clip01((abs(course_change) - lo) / (hi - lo))


def stand_on_speed_penalty(speed_change: float, cfg: ScoringConfig) -> float:
    """Speed change (m/s) of the stand-on vessel before action is required, in [0, 1]."""
    lo, hi = cfg.speed_change_detectable, cfg.speed_change_apparent
    return _clip01((abs(speed_change) - lo) / (hi - lo))


def rule17_score(s_range: float, p_course: float, p_speed: float, p_port: float,
                 cfg: ScoringConfig) -> float:
    """Stand-on vessel: ``1 - g_s (1 - S_range) - g_c P_chi - g_v P_v - g_p P_port``."""
    return _clip01(1.0 - cfg.gamma17_safety * (1.0 - s_range) - cfg.gamma17_course * p_course
                   - cfg.gamma17_speed * p_speed - cfg.gamma17_port * p_port)
