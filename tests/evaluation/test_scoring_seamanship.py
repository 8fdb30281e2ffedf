"""Scoring penalties that issue 10 found wrong, on hand-built trajectories: a give-way
manoeuvre already under way for another target, and lawful late rule-17(a)(ii) action."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselmpc.evaluation.scoring import excursion_start, risk_entry, score_encounter
from vesselmpc.evaluation.scoring_config import ScoringConfig
from vesselmpc.evaluation.tracks import Track

CFG = ScoringConfig()
T = np.arange(0.0, 900.0 + 1e-9, 0.5)
U = 5.0


def own_with_course(knots: list[tuple[float, float]]) -> Track:
    """Own ship at 5 m/s from the origin, course (deg) interpolated between knots (s)."""
    course = np.radians(np.interp(T, [k[0] for k in knots], [k[1] for k in knots]))
    vn, ve = U * np.cos(course), U * np.sin(course)
    north = np.concatenate([[0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * np.diff(T))])
    east = np.concatenate([[0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * np.diff(T))])
    return Track(t=T, north=north, east=east, heading=course, v_north=vn, v_east=ve)


# 30 deg to starboard at 10-40 s (for a crossing target), back towards the route
# from 60 s at 0.2 deg/s
ALTERED = own_with_course([(0, 0), (10, 0), (40, 30), (60, 30), (210, 0), (900, 0)])


def head_on_far(tcpa: float = 620.0) -> Track:
    return Track.straight(T, north=2 * U * tcpa, east=0.0, course=math.pi, speed=U)


def crossing_from_starboard(tcpa: float = 300.0) -> Track:
    return Track.straight(T, north=U * tcpa, east=U * tcpa, course=-math.pi / 2, speed=U)


def test_head_on_entry_during_the_return_is_scored_from_the_earlier_alteration() -> None:
    head_on = head_on_far()
    entry = risk_entry(ALTERED, head_on, CFG)
    assert entry is not None and T[entry] > 40.0  # a risk only once own ship turns back
    crossing_entry = risk_entry(ALTERED, crossing_from_starboard(), CFG)
    assert crossing_entry is not None and crossing_entry < entry
    alone = score_encounter(ALTERED, head_on, config=CFG)
    assert alone.situation == "head_on"
    assert alone.penalties["non_starboard"] == 1.0  # the return counted as a port turn
    joint = score_encounter(ALTERED, head_on, config=CFG, baseline=crossing_entry)
    assert joint.penalties["non_starboard"] == 0.0
    assert joint.manoeuvre.dominant == pytest.approx(math.radians(30.0), abs=1e-3)
    assert joint.scores["rule14"] > alone.scores["rule14"] + 0.3
    assert joint.penalties["delay"] == 0.0  # it began before this target's entry


def test_excursion_start_finds_the_turn_and_leaves_a_ship_on_course_alone() -> None:
    start = excursion_start(ALTERED, 0, int(np.searchsorted(T, 120.0)), CFG)
    # the turn begins at 10 s
    assert T[start] == pytest.approx(10.0, abs=0.5)
    steady = own_with_course([(0, 0), (900, 0)])
    at = int(np.searchsorted(T, 200.0))
    assert excursion_start(steady, 0, at, CFG) == at


def crossing_from_port(dcpa: float = 300.0, tcpa: float = 600.0) -> Track:
    v_t = np.array([0.0, U])
    w = v_t - np.array([U, 0.0])
    normal = -np.array([1.0, 1.0]) / math.sqrt(2.0)
    r0 = -w * tcpa + dcpa * normal
    return Track.straight(T, north=float(r0[0]), east=float(r0[1]), course=math.pi / 2,
                          speed=U)


def test_lawful_late_stand_on_action_is_not_penalised_but_early_action_is() -> None:
    target = crossing_from_port()
    steady = own_with_course([(0, 0), (900, 0)])
    rng = np.hypot(target.north - steady.north, target.east - steady.east)
    # 17(a)(ii): the range closes at ~7 m/s; below stand_on_action_range (1100 m,
    # Woerner's stage range) the stand-on ship may act
    late_t = float(T[np.flatnonzero(rng < CFG.stand_on_action_range - 50.0)[0]])
    late = score_encounter(own_with_course([(0, 0), (late_t, 0), (late_t + 30, 30),
                                            (900, 30)]), target, config=CFG)
    assert late.situation == "crossing_stand_on"
    assert late.penalties["stand_on_course"] == 0.0
    assert late.penalties["port_turn"] == 0.0
    early_t = float(T[np.flatnonzero(rng < 2500.0)[0]])
    early = score_encounter(own_with_course([(0, 0), (early_t, 0), (early_t + 30, 30),
                                             (900, 30)]), target, config=CFG)
    assert early.penalties["stand_on_course"] == pytest.approx(1.0)
    assert early.scores["rule17"] < late.scores["rule17"] - 0.3


def _rows(track: Track) -> np.ndarray:
    return np.stack([track.north, track.east, track.v_north, track.v_east, track.heading],
                    axis=-1)


def test_stand_on_course_change_made_while_giving_way_to_another_is_not_penalised() -> None:
    """Own ship alters 30 deg to starboard for a crossing target on its starboard bow
    while a second target crosses from port (own ship stand-on to it): the alteration
    is the give-way ship's duty to the first, not a rule-17(a)(i) breach towards the
    second. Alone with the port target, the same alteration is one."""
    from vesselmpc.evaluation.scoring import PairGeometry, score_trajectories

    own = ALTERED
    states = np.zeros((T.size, 6))
    states[:, 0], states[:, 1], states[:, 2] = own.north, own.east, own.heading
    states[:, 3] = U
    give_way, stand_on = crossing_from_starboard(), crossing_from_port(dcpa=300.0, tcpa=400.0)
    both = score_trajectories(T, states, np.stack([_rows(give_way), _rows(stand_on)]),
                              [PairGeometry(), PairGeometry()], CFG, ["A", "B"])
    assert both[0].situation == "crossing_give_way"
    assert both[1].situation == "crossing_stand_on"
    assert both[1].penalties["stand_on_course"] == 0.0
    assert both[1].penalties["port_turn"] == 0.0
    alone = score_trajectories(T, states, _rows(stand_on)[None], [PairGeometry()], CFG, ["B"])
    assert alone[0].situation == "crossing_stand_on"
    assert alone[0].penalties["stand_on_course"] == pytest.approx(1.0)
    assert both[1].scores["rule17"] > alone[0].scores["rule17"] + 0.4
    # a port turn stays a 17(c) fault whatever else is going on
    port = own_with_course([(0, 0), (10, 0), (40, -30), (900, -30)])
    states[:, 0], states[:, 1], states[:, 2] = port.north, port.east, port.heading
    turned = score_trajectories(T, states, np.stack([_rows(give_way), _rows(stand_on)]),
                                [PairGeometry(), PairGeometry()], CFG, ["A", "B"])
    assert turned[1].situation == "crossing_stand_on"
    assert turned[1].penalties["port_turn"] == 1.0


def test_head_on_entry_on_a_parallel_track_is_scored_from_the_earlier_alteration() -> None:
    """Own ship alters 30 deg to starboard for a crossing target (10-40 s), comes back
    to the route's course on a parallel track ~200 m to starboard (100-130 s), passes
    a head-on target port to port and returns after the CPA. The head-on target's
    risk entry comes only on the parallel track, on the course own ship had before:
    its manoeuvre is the alteration that made the offset, not "no alteration"."""
    own = own_with_course([(0, 0), (10, 0), (40, 30), (100, 30), (130, 0), (800, 0),
                           (830, -30), (900, -30)])
    head_on = Track.straight(T, north=6500.0, east=0.0, course=math.pi, speed=U)
    entry = risk_entry(own, head_on, CFG)
    assert entry is not None and T[entry] > 130.0  # on the parallel track
    lateral = own.east[entry]
    assert lateral > CFG.excursion_offset
    alone = score_encounter(own, head_on, config=CFG)  # from the entry: no manoeuvre
    assert alone.penalties["non_starboard"] == 1.0
    joint = score_encounter(own, head_on, config=CFG, baseline=0)
    assert joint.manoeuvre.dominant == pytest.approx(math.radians(30.0), abs=1e-3)
    assert joint.penalties["non_starboard"] == 0.0
    assert joint.penalties["non_apparent"] == pytest.approx(0.0, abs=1e-9)
    assert joint.scores["rule14"] > 0.95 > alone.scores["rule14"] + 0.5
    # back on the track of the baseline, a later entry is scored from itself
    assert excursion_start(own, 0, int(np.searchsorted(T, 850.0)), CFG) != 0
    on_track = own_with_course([(0, 0), (10, 0), (40, 30), (100, 30), (130, 0), (160, -30),
                                (220, -30), (250, 0), (900, 0)])
    at = int(np.searchsorted(T, 400.0))
    assert abs(on_track.east[at]) < CFG.excursion_offset
    assert excursion_start(on_track, 0, at, CFG) == at


def test_a_target_entering_during_a_manoeuvre_is_classified_on_the_course_before_it() -> None:
    """Own ship alters 30 deg to starboard at 10-40 s (for another target) and holds it;
    a reciprocal target 1200 m east of the original track becomes a risk only at
    ~170 s, when it bears ~25 deg to port of the altered heading. On that heading it
    looks like a stand-on crossing from port; on the ships' courses (own's before
    the alteration) it is head-on, and the alteration is scored as the head-on
    ship's starboard turn."""
    own = own_with_course([(0, 0), (10, 0), (40, 30), (900, 30)])
    target = Track.straight(T, north=6500.0, east=1200.0, course=math.pi, speed=U)
    entry = risk_entry(own, target, CFG)
    assert entry is not None and T[entry] > 100.0
    alone = score_encounter(own, target, config=CFG)
    assert alone.situation == "crossing_stand_on"
    joint = score_encounter(own, target, config=CFG, baseline=0)
    assert joint.situation == "head_on"
    assert joint.penalties["non_starboard"] == 0.0
    assert joint.scores["rule14"] > 0.9
