"""Scoring on hand-built trajectories with known answers (NED, clockwise angles)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from vesselmpc.colav.domains import Domain, DomainPair
from vesselmpc.errors import ConfigError, DimensionError
from vesselmpc.evaluation import rules
from vesselmpc.evaluation.scoring import (
    PairGeometry,
    control_effort,
    score_encounter,
    score_record,
    tracking_deviation,
)
from vesselmpc.evaluation.scoring_config import ScoringConfig
from vesselmpc.evaluation.tracks import Track
from vesselmpc.sim.recording import TargetInfo

CFG = ScoringConfig()
T = np.arange(0.0, 600.0 + 1e-9, 0.5)
U = 5.0


def manoeuvring(t: np.ndarray, course_change_deg: float = 0.0, start: float = 30.0,
                rate_deg_s: float = 1.0, speed: float = U, speed_after: float | None = None,
                course0: float = 0.0) -> Track:
    """Own ship from the origin on ``course0`` (rad); from ``start`` s it turns at
    ``rate_deg_s`` by ``course_change_deg`` (+ starboard) and goes to ``speed_after``."""
    change = math.radians(course_change_deg)
    turned = np.clip(np.radians(rate_deg_s) * (t - start), 0.0, abs(change))
    course = course0 + math.copysign(1.0, change) * turned if change else np.full(t.shape,
                                                                                   course0)
    spd = np.where(t < start, speed, speed if speed_after is None else speed_after)
    vn, ve = spd * np.cos(course), spd * np.sin(course)
    dt = np.diff(t)
    north = np.concatenate([[0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * dt)])
    east = np.concatenate([[0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * dt)])
    return Track(t=t, north=north, east=east, heading=course, v_north=vn, v_east=ve)


def head_on_target(dcpa: float = 0.0, tcpa: float = 300.0) -> Track:
    """Reciprocal course at 5 m/s, meeting own (if it holds course) at ``tcpa``; the
    target is ``dcpa`` m to own starboard at the CPA."""
    return Track.straight(T, north=2 * U * tcpa, east=dcpa, course=math.pi, speed=U)


# -- the formulas ----------------------------------------------------------------------
def test_range_score_breakpoints() -> None:
    assert rules.range_score(500.0, CFG) == 1.0
    assert rules.range_score(CFG.range_preferred, CFG) == 1.0
    assert rules.range_score(CFG.range_minimum, CFG) == pytest.approx(0.9)
    assert rules.range_score(CFG.range_near_miss, CFG) == pytest.approx(0.6)
    assert rules.range_score(CFG.range_collision, CFG) == pytest.approx(0.0)
    assert rules.range_score(10.0, CFG) == 0.0
    grid = np.linspace(0.0, 300.0, 301)
    scores = [rules.range_score(r, CFG) for r in grid]
    assert np.all(np.diff(scores) >= -1e-12)  # monotone in the distance


def test_delay_and_non_apparent_penalties() -> None:
    assert rules.delay_penalty(3000.0, None, 200.0) == 1.0
    assert rules.delay_penalty(3000.0, 3000.0, 200.0) == 0.0
    assert rules.delay_penalty(3000.0, 1600.0, 200.0) == pytest.approx(0.5)
    assert rules.non_apparent_course_penalty(math.radians(30.0), CFG) == 0.0
    assert rules.non_apparent_course_penalty(0.0, CFG) == CFG.non_apparent_max
    assert rules.non_apparent_penalty(0.0, 0.6, CFG) == 0.0  # an apparent slow-down suffices
    assert rules.port_to_port_score(-math.pi / 2, -math.pi / 2) == pytest.approx(1.0)
    assert rules.port_to_port_score(math.pi / 2, -math.pi / 2) == pytest.approx(0.0)


# -- head-on, rule 14 -------------------------------------------------------------------
def test_head_on_starboard_turn_scores_high_on_rule_14() -> None:
    res = score_encounter(manoeuvring(T, 35.0), head_on_target(), config=CFG)
    assert res.situation == "head_on" and res.entered and res.entry_time == 0.0
    assert res.passing_side == "port"  # port-to-port
    assert not res.collision and not res.domain_violation
    assert res.scores["range"] == 1.0
    assert res.penalties["non_starboard"] == 0.0
    assert res.scores["rule14"] > 0.8
    assert res.scores["rule16"] > 0.8
    assert math.isnan(res.scores["rule17"]) and math.isnan(res.scores["rule15"])


def test_head_on_port_turn_scores_low_on_rule_14() -> None:
    res = score_encounter(manoeuvring(T, -35.0), head_on_target(), config=CFG)
    assert res.situation == "head_on"
    assert res.passing_side == "starboard"
    assert res.penalties["non_starboard"] == 1.0
    assert res.penalties["starboard_passing"] > 0.9
    assert res.scores["rule14"] < 0.1
    # safe, early and apparent all the same: rule 16 alone does not see the side
    assert res.scores["rule16"] > 0.8


def test_head_on_small_late_turn_is_penalised_for_delay_and_visibility() -> None:
    early = score_encounter(manoeuvring(T, 35.0, start=20.0), head_on_target(), config=CFG)
    late = score_encounter(manoeuvring(T, 8.0, start=200.0), head_on_target(), config=CFG)
    assert late.penalties["delay"] > 0.6 > early.penalties["delay"]
    assert late.penalties["non_apparent"] > 0.4
    assert late.scores["rule16"] < early.scores["rule16"] - 0.5
    assert late.scores["rule14"] < early.scores["rule14"] - 0.5


def test_collision_and_near_miss() -> None:
    hit = score_encounter(manoeuvring(T), head_on_target(), config=CFG)
    assert hit.collision and hit.domain_violation
    assert hit.collision_time == pytest.approx(300.0 - 32.0 / (2 * U), abs=1.0)
    assert hit.scores["range"] == 0.0
    assert hit.penalties["delay"] == 1.0 and hit.scores["rule16"] == 0.0
    near = score_encounter(manoeuvring(T), head_on_target(dcpa=34.0), config=CFG)
    assert not near.collision  # 34 m abeam: the 9 m beams do not touch
    assert near.domain_violation
    assert near.min_distance == pytest.approx(34.0, abs=1e-6)
    assert near.time_cpa == pytest.approx(300.0)
    assert near.scores["range"] < 0.1
    inside = score_encounter(manoeuvring(T), head_on_target(dcpa=20.0), config=CFG)
    assert not inside.collision and inside.scores["range"] == 0.0


def test_ellipse_domains_allow_a_closer_abeam_pass() -> None:
    table_7_2 = Domain.ellipse(96.0, 13.5)
    geo = PairGeometry(domains=DomainPair(table_7_2, table_7_2, 0.0))
    res = score_encounter(manoeuvring(T), head_on_target(dcpa=34.0), geo, CFG)
    assert not res.domain_violation  # 34 m > 13.5 + 13.5 m abeam
    res = score_encounter(manoeuvring(T), head_on_target(dcpa=20.0), geo, CFG)
    assert res.domain_violation


# -- stand-on, rule 17 ------------------------------------------------------------------
def crossing_from_port(dcpa: float = 300.0, tcpa: float = 300.0) -> Track:
    """Target heading east at 5 m/s from own port side, passing astern of own ship."""
    v_t = np.array([0.0, U])
    w = v_t - np.array([U, 0.0])
    normal = -np.array([1.0, 1.0]) / math.sqrt(2.0)  # south-west of own ship at the CPA
    r0 = -w * tcpa + dcpa * normal
    return Track.straight(T, north=float(r0[0]), east=float(r0[1]), course=math.pi / 2,
                          speed=U)


def test_stand_on_that_keeps_course_and_speed_scores_high_on_rule_17() -> None:
    res = score_encounter(manoeuvring(T), crossing_from_port(), config=CFG)
    assert res.situation == "crossing_stand_on"
    assert res.min_distance == pytest.approx(300.0, abs=0.5)
    assert res.scores["rule17"] == pytest.approx(1.0)
    assert math.isnan(res.scores["rule16"]) and math.isnan(res.scores["rule14"])


def test_stand_on_that_alters_early_or_to_port_scores_low() -> None:
    turned = score_encounter(manoeuvring(T, 40.0, start=20.0), crossing_from_port(),
                             config=CFG)
    assert turned.penalties["stand_on_course"] == 1.0
    assert turned.scores["rule17"] <= 0.5
    port = score_encounter(manoeuvring(T, -40.0, start=20.0), crossing_from_port(),
                           config=CFG)
    assert port.penalties["port_turn"] == 1.0
    assert port.scores["rule17"] < turned.scores["rule17"]
    slowed = score_encounter(manoeuvring(T, speed_after=2.0, start=20.0),
                             crossing_from_port(), config=CFG)
    assert slowed.penalties["stand_on_speed"] == 1.0
    assert slowed.scores["rule17"] <= 0.5


def test_overtaken_stand_on() -> None:
    target = Track.straight(T, north=-1500.0, east=60.0, course=0.0, speed=2 * U)
    res = score_encounter(manoeuvring(T), target, config=CFG)
    assert res.situation == "overtaken"
    assert res.scores["rule17"] == pytest.approx(1.0 - CFG.gamma17_safety * (
        1.0 - res.scores["range"]))
    assert math.isnan(res.scores["rule13"])


# -- crossing give-way (rule 15) and overtaking (rule 13) -------------------------------
def crossing_from_starboard(tcpa: float = 300.0) -> Track:
    return Track.straight(T, north=U * tcpa, east=U * tcpa, course=-math.pi / 2, speed=U)


def test_crossing_give_way_astern_vs_ahead() -> None:
    astern = score_encounter(manoeuvring(T, 60.0, start=20.0), crossing_from_starboard(),
                             config=CFG)
    assert astern.situation == "crossing_give_way"
    assert astern.penalties["ahead"] == 0.0
    assert astern.scores["rule15"] == pytest.approx(astern.scores["rule16"])
    assert astern.scores["rule15"] > 0.8
    # own ship speeds up and crosses 150 m ahead of the target
    ahead = score_encounter(manoeuvring(T, speed_after=7.5, start=5.0),
                            crossing_from_starboard(), config=CFG)
    assert ahead.situation == "crossing_give_way"
    assert ahead.penalties["ahead"] == 1.0
    assert ahead.scores["rule15"] == pytest.approx(max(0.0, ahead.scores["rule16"]
                                                       - CFG.gamma15_ahead))


def _piecewise_course(segments: list[tuple[float, float]]) -> Track:
    """Own ship at 5 m/s: ``(from time s, course deg)`` segments, from the origin."""
    course = np.zeros(T.size)
    for start, deg in segments:
        course[start <= T] = math.radians(deg)
    vn, ve = U * np.cos(course), U * np.sin(course)
    north = np.concatenate([[0.0], np.cumsum(vn[1:] * np.diff(T))])
    east = np.concatenate([[0.0], np.cumsum(ve[1:] * np.diff(T))])
    return Track(t=T, north=north, east=east, heading=course, v_north=vn, v_east=ve)


def test_overtaking_that_cuts_in_close_ahead() -> None:
    slow = Track.straight(T, north=300.0, east=0.0, course=0.0, speed=2.0)
    # 20 deg to starboard at 20 s; at 160 s (about 140 m ahead) hard to port across the bow
    cut = score_encounter(_piecewise_course([(20.0, 20.0), (160.0, -90.0), (230.0, 0.0)]),
                          slow, config=CFG)
    assert cut.situation == "overtaking"
    assert cut.penalties["ahead"] == 1.0
    assert cut.scores["rule13"] == pytest.approx(max(0.0, cut.scores["rule16"]
                                                     - CFG.gamma13_ahead))
    clear = score_encounter(_piecewise_course([(20.0, 20.0)]), slow, config=CFG)
    assert clear.situation == "overtaking"
    assert clear.penalties["ahead"] == 0.0
    assert clear.scores["rule13"] == pytest.approx(clear.scores["rule16"])
    assert clear.scores["rule13"] > cut.scores["rule13"]


def test_no_risk_means_only_the_range_score() -> None:
    far = Track.straight(T, north=3000.0, east=2000.0, course=math.pi, speed=U)
    res = score_encounter(manoeuvring(T), far, config=CFG)
    assert not res.entered and res.situation == "safe"
    assert res.scores["range"] == 1.0
    assert all(math.isnan(res.scores[r]) for r in ("rule13", "rule14", "rule15", "rule16",
                                                   "rule17"))


# -- run level -------------------------------------------------------------------------
def test_tracking_deviation_and_effort() -> None:
    k = 11
    x_ref = np.zeros((k, 6))
    x_ref[:, 0] = np.linspace(0.0, 500.0, k)
    x_ref[:, 3] = U
    x = x_ref.copy()
    x[:, 1] = 10.0  # 10 m to starboard of a northbound reference
    x[-1, 0] -= 50.0  # 50 m behind at the end
    dev = tracking_deviation(x, x_ref)
    assert dev["cross_track_max_m"] == pytest.approx(10.0)
    assert dev["cross_track_rms_m"] == pytest.approx(10.0)
    assert dev["time_lost_s"] == pytest.approx(10.0)
    limits = {"tau_u_min": -120e3, "tau_u_max": 240e3, "tau_r_min": -400e3, "tau_r_max": 400e3}
    tau = np.zeros((100, 2))
    tau[:, 0] = 107.5e3
    assert control_effort(tau, limits) == {"effort_surge": 0.0, "effort_yaw": 0.0}
    tau[:, 1] = 400e3
    assert control_effort(tau, limits)["effort_yaw"] == pytest.approx(1.0)
    with pytest.raises(DimensionError):
        tracking_deviation(x, x_ref[:5])


def test_score_record_on_a_hand_built_record() -> None:
    own = manoeuvring(T, 35.0)
    states = np.zeros((T.size, 6))
    states[:, 0], states[:, 1], states[:, 2] = own.north, own.east, own.heading
    states[:, 3] = U
    target = head_on_target()
    rows = np.stack([target.north, target.east, target.v_north, target.v_east,
                     target.heading], axis=-1)
    every = slice(None, None, 10)
    record = SimpleNamespace(
        fine_t=T, fine_x=states, targets_fine=rows[None], fine_tau=np.zeros((T.size, 2)),
        x=states[every], x_ref=states[every], fallback=np.zeros(T[every].size, dtype=bool),
        solve_time=np.full(T[every].size, 1e-3),
        limits={"tau_u_min": -1.0, "tau_u_max": 1.0, "tau_r_min": -1.0, "tau_r_max": 1.0},
        own={"length": 32.0, "beam": 9.0, "domain": Domain.circle(40.0).as_dict()},
        targets=[TargetInfo(id="T1", length=32.0, beam=9.0, domain=Domain.circle(40.0))],
        domain_pair=lambda i: DomainPair(Domain.circle(40.0), Domain.circle(40.0), 20.0))
    run = score_record(record, CFG)
    assert len(run.targets) == 1 and run.targets[0].target_id == "T1"
    assert run.metrics["collision"] is False
    assert run.metrics["score_rule14"] == pytest.approx(run.targets[0].scores["rule14"])
    assert math.isnan(run.metrics["score_rule17"])
    assert run.metrics["max_solve_time_ms"] == pytest.approx(1.0)
    row = run.targets[0].row()
    assert row["course_change_starboard_deg"] == pytest.approx(35.0, abs=0.5)


def test_scoring_config_checks_name_the_field() -> None:
    with pytest.raises(ConfigError) as order:
        ScoringConfig.from_mapping({"range_near_miss": 150.0})
    assert order.value.field == "scoring.range_minimum"
    with pytest.raises(ConfigError) as unknown:
        ScoringConfig.from_mapping({"range_prefered": 1.0})
    assert unknown.value.field == "scoring.range_prefered"
    with pytest.raises(ConfigError) as weights:
        ScoringConfig.from_mapping({"gamma_collision": 0.9})
    assert weights.value.field == "scoring.gamma_collision"
