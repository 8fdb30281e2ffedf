"""The scenario-based planner on hand-built encounters (no solver, no closed loop).

Own ship at the origin heading north at 5 m/s on a route due north; targets on
collision courses that meet it at ``(5 * tcpa, 0)`` after ``tcpa`` seconds.
"""

import math

import numpy as np
import pytest
from following import follow
from shapely.geometry import LineString, Point, box

from vesselmpc.charts import Chart, Obstacle, ObstacleField, ObstacleKind
from vesselmpc.colav.colregs import Situation
from vesselmpc.planning.decision import Decision
from vesselmpc.planning.planner import PlannerTarget, ScenarioPlanner
from vesselmpc.planning.predicted_paths import OwnStart
from vesselmpc.planning.prediction import simulate
from vesselmpc.planning.robust import RobustMargin
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

U = 5.0


def planner(n: int = 1, hazards: ObstacleField | None = None,
            **settings: float) -> ScenarioPlanner:
    """A planner that acts as soon as a target is engaged (``latest_action_tcpa``
    beyond ``action_tcpa``: no standing by; the timing of the first alteration is
    tested in test_commitment.py)."""
    settings.setdefault("latest_action_tcpa", 600.0)
    return ScenarioPlanner(Route([[0.0, 0.0], [30000.0, 0.0]]), U,
                           [PlannerTarget(f"T{i + 1}", radius=40.0) for i in range(n)],
                           own_radius=40.0, safety_distance=20.0,
                           settings=PlannerSettings(**settings),  # type: ignore[arg-type]
                           hazards=hazards)


def row(course_deg: float, speed: float, tcpa: float, dcpa_east: float = 0.0) -> list[float]:
    """A target that, on constant velocity, passes ``(U tcpa, dcpa_east)`` at ``tcpa``."""
    c = math.radians(course_deg)
    v = speed * np.array([math.cos(c), math.sin(c)])
    p = np.array([U * tcpa, dcpa_east]) - v * tcpa
    return [p[0], p[1], v[0], v[1], c]


OWN = np.array([0.0, 0.0, 0.0, U, 0.0, 0.0])


def advance(rows: np.ndarray, dt: float) -> np.ndarray:
    out = rows.copy()
    out[:, 0:2] += out[:, 2:4] * dt
    return out


def test_no_target_follows_the_route() -> None:
    p = planner(0)
    d = p.plan(0.0, OWN, np.zeros((0, 5)))
    assert not d.manoeuvring and d.course_offset == 0.0 and d.speed_factor == 1.0
    # the reference runs along the route at route speed
    assert np.allclose(d.trajectory.east, 0.0, atol=1e-6)
    assert np.allclose(d.trajectory.speed, U)


def test_give_way_crossing_waits_for_the_action_window_then_alters_starboard() -> None:
    p = planner(1)
    far = p.plan(0.0, OWN, np.array([row(270.0, U, 700.0)]))  # TCPA 700 s > 580 s
    assert not far.manoeuvring and far.situations["T1"] == "safe"
    d = planner(1).plan(0.0, OWN, np.array([row(270.0, U, 500.0)]))
    assert d.situations["T1"] == "crossing_give_way"
    assert d.course_offset >= math.radians(30.0) - 1e-9  # readily apparent, to starboard
    # course and, when that leads less far off the route, speed with it (rule 8(e));
    # a stop stays the last resort
    assert d.speed_factor == 1.0 or (d.speed_factor >= 0.4
                                     and "no bigger than needed" in d.reason)
    assert "T1" in d.engaged and "starboard" in d.reason
    # the planned track passes astern: when own ship crosses the target's track
    # the target is already past that point
    traj = d.trajectory
    tgt = np.array(row(270.0, U, 500.0))
    t = traj.t
    east_t = tgt[1] + tgt[3] * t
    i = int(np.argmax(traj.east >= east_t))  # own ship east of the target's position
    assert i > 0 and traj.east[i] > 0.0
    dist = np.hypot(traj.north - (tgt[0] + tgt[2] * t), traj.east - east_t)
    assert dist.min() >= 100.0 + 0.5 * 150.0


def test_head_on_alters_starboard_for_a_port_to_port_pass() -> None:
    d = planner(1).plan(0.0, OWN, np.array([row(180.0, U, 420.0)]))
    assert d.situations["T1"] == "head_on"
    assert d.course_offset >= math.radians(20.0) - 1e-9
    traj = d.trajectory
    tgt = np.array(row(180.0, U, 420.0))
    tn = tgt[0] + tgt[2] * (traj.t - traj.t[0])
    te = tgt[1] + tgt[3] * (traj.t - traj.t[0])
    k = int(np.argmin(np.hypot(traj.north - tn, traj.east - te)))
    starboard = (-math.sin(traj.course[k]) * (tn[k] - traj.north[k])
                 + math.cos(traj.course[k]) * (te[k] - traj.east[k]))
    assert starboard < 0.0  # the target passes on own PORT side


def test_stand_on_keeps_course_and_speed_while_the_give_way_ship_has_room() -> None:
    p = planner(1)
    rows = np.array([row(45.0, U, 500.0)])  # from own port side: own ship stands on
    d = p.plan(0.0, OWN, rows)
    assert d.situations["T1"] == "crossing_stand_on"
    assert not d.manoeuvring
    # the give-way ship does nothing; at 17(a)(ii) own ship acts, never to port (17(c))
    t, offsets = 0.0, []
    while t < 480.0:
        t += 10.0
        state = OWN.copy()
        state[0] = U * t
        d = p.plan(t, state, advance(rows, t))
        offsets.append((t, d.course_offset, d.speed_factor))
    acted = [(tt, o, f) for tt, o, f in offsets if o != 0.0 or f != 1.0]
    assert acted, "the stand-on ship must act when the give-way ship does not"
    assert acted[0][0] >= 500.0 - 240.0 - 10.0  # not before rule 17(a)(ii) applies
    assert all(o >= 0.0 for _, o, _ in acted)  # rule 17(c)


def test_overtaken_stands_on() -> None:
    d = planner(1).plan(0.0, OWN, np.array([row(0.0, 8.0, 450.0)]))  # faster, from astern
    assert d.situations["T1"] == "overtaken"
    assert not d.manoeuvring


def test_several_targets_one_decision() -> None:
    rows = np.array([row(180.0, U, 420.0), row(270.0, U, 480.0), row(45.0, U, 500.0)])
    d = planner(3).plan(0.0, OWN, rows)
    assert set(d.engaged) == {"T1", "T2", "T3"}
    assert d.situations == {"T1": "head_on", "T2": "crossing_give_way",
                            "T3": "crossing_stand_on"}
    assert d.course_offset >= math.radians(30.0) - 1e-9


def test_labels_are_held_then_released_and_the_ship_returns() -> None:
    p = planner(1)
    rows = np.array([row(270.0, U, 500.0)])
    d = p.plan(0.0, OWN, rows)
    assert d.manoeuvring
    # the target has crossed far ahead and away: past and clear
    late = advance(rows, 1500.0)
    state = OWN.copy()
    state[0] = 5000.0
    d = p.plan(1500.0, state, late)
    assert d.situations["T1"] == "safe" and not d.manoeuvring
    hist = p.history()["T1"]
    assert [label for _, label in hist] == ["crossing_give_way", "safe"]


def test_hold_keeps_a_new_manoeuvre() -> None:
    p = planner(1)
    rows = np.array([row(270.0, U, 500.0)])
    first = p.plan(0.0, OWN, rows)
    again = p.plan(5.0, OWN + np.array([25.0, 0, 0, 0, 0, 0]), advance(rows, 5.0))
    assert again.course_offset == first.course_offset


def test_response_keeps_the_envelope() -> None:
    s = PlannerSettings()
    d = planner(1).plan(0.0, OWN, np.array([row(270.0, U, 500.0)]))
    assert np.all(np.abs(d.trajectory.rate) <= s.turn_rate + 1e-12)
    assert np.all(np.diff(d.trajectory.speed) <= s.acceleration * s.time_step + 1e-9)
    assert np.all(d.trajectory.speed <= U + 1e-9)


def test_bad_rows_are_named() -> None:
    from vesselmpc.errors import ConfigError

    with pytest.raises(ConfigError, match="target rows"):
        planner(2).plan(0.0, OWN, np.zeros((1, 5)))


def test_a_target_engaged_during_a_manoeuvre_is_classified_against_the_route() -> None:
    # own ship alters 30 deg to starboard for T1; T2 then comes down the route from
    # ahead: it is head-on (rule 14), not a crossing from port seen from the altered
    # heading (whose rule 17(c) would forbid the return to the route)
    p = planner(2)
    far = [20000.0, 0.0, -U, 0.0, math.pi]
    first = p.plan(0.0, OWN, np.array([row(270.0, U, 500.0), far]))
    assert first.manoeuvring and first.course_offset >= math.radians(30.0) - 1e-9
    altered = np.array([25.0, 0.0, math.radians(30.0), U, 0.0, 0.0])
    ahead = [4000.0, 0.0, -U, 0.0, math.pi]
    d = p.plan(5.0, altered, np.array([advance(np.array([row(270.0, U, 500.0)]), 5.0)[0],
                                       ahead]))
    assert d.situations["T2"] == "head_on"


def _robust_planner(robust: RobustMargin | None) -> ScenarioPlanner:
    # the head-on passing distance of the other targets (pass_margin): the robust
    # margin is what moves this pass inside it
    return ScenarioPlanner(Route([[0.0, 0.0], [30000.0, 0.0]]), U,
                           [PlannerTarget("T1", radius=40.0)], own_radius=40.0,
                           safety_distance=20.0, robust=robust,
                           settings=PlannerSettings(give_way_pass_margin=150.0,
                                                    latest_action_tcpa=600.0))


def test_an_uncertain_target_gets_the_wider_berth_of_the_robust_margin() -> None:
    # head-on, passing 280 m to starboard on the route: outside the nominal preferred
    # distance (100 + 150 m), inside it once the domain grows by the prediction margin
    rows = np.array([row(180.0, U, 400.0, dcpa_east=280.0)])
    nominal = _robust_planner(None).plan(0.0, OWN, rows)
    assert not nominal.manoeuvring and nominal.situations["T1"] == "safe"
    off = _robust_planner(RobustMargin(enabled=False)).plan(0.0, OWN, rows)
    assert not off.manoeuvring and off.situations["T1"] == "safe"
    margin = RobustMargin()
    robust = _robust_planner(margin).plan(0.0, OWN, rows)
    assert robust.situations["T1"] == "head_on" and robust.manoeuvring
    assert robust.course_offset > 0.0  # starboard, rule 14
    traj = robust.trajectory
    tgt = rows[0]
    dist = np.hypot(traj.north - (tgt[0] + tgt[2] * (traj.t - traj.t[0])),
                    traj.east - (tgt[1] + tgt[3] * (traj.t - traj.t[0])))
    # the planned pass keeps the grown domain (R + the capped margin) with room to spare
    assert dist.min() > 100.0 + margin.max_margin
    assert dist.min() > 280.0


def _follow(p: ScenarioPlanner, rows: np.ndarray, duration: float,
            step: float = 5.0) -> list[tuple[float, np.ndarray, dict[str, str]]]:
    """Own ship follows each plan's trajectory exactly; ``(t, state, labels)`` per step."""
    t, x, _, decisions = follow(p, lambda t: advance(rows, t), duration, step, OWN)
    return [(float(ti), xi, dict(d.situations)) for ti, xi, d in zip(t, x, decisions,
                                                                     strict=True)]


def test_return_after_giving_way_never_turns_to_port_for_a_stand_on_target_on_port() -> None:
    # Imazu case 11: own ship gives way to T2 (starboard bow) and stands on for T1
    # (crossing from port): after the starboard alteration for T2 the way back to the
    # route waits while T1 is on the port side and not past (rule 17(c)), then it
    # comes back (rule 8(d))
    rows = np.array([row(90.0, U, 540.0), row(330.0, U, 540.0)])
    p = planner(2)
    steps = _follow(p, rows, 1400.0)
    labelled = None
    for t, state, labels in steps:
        if labels["T1"] == "crossing_stand_on":
            if labelled is None:
                labelled = float(state[2])
            rel = advance(rows, t)[0, 0:2] - state[0:2]
            bearing = math.atan2(math.sin(math.atan2(rel[1], rel[0]) - state[2]),
                                 math.cos(math.atan2(rel[1], rel[0]) - state[2]))
            if bearing < 0.0:
                assert state[2] >= labelled - math.radians(1.0), t
        else:
            labelled = None
    assert any(lab["T1"] == "crossing_stand_on" for _, _, lab in steps)
    assert max(s[1] for _, s, _ in steps) > 200.0  # it did give way to starboard
    assert abs(steps[-1][1][1]) < 50.0  # back on the route


def test_stand_on_waits_for_the_stage_range_unless_the_pass_is_close_in_time() -> None:
    # overtaken by a fast ship from astern: free to act only inside 1100 m (the
    # 17(a)(ii) stage range) or half the action time before the pass
    rows = np.array([row(0.0, 12.0, 400.0)])
    p = planner(1)
    steps = _follow(p, rows, 420.0)
    for (t, state, _), decision in zip(steps, p.decisions, strict=True):
        if decision.manoeuvring:
            rel = advance(rows, t)[0, 0:2] - state[0:2]
            assert float(np.hypot(*rel)) <= 1100.0 + 1e-6 or t >= 400.0 - 120.0 - 10.0
            break
    else:
        raise AssertionError("the stand-on ship must act when the give-way ship does not")


def test_a_vessel_overtaken_before_keeps_the_overtaking_label_when_it_is_a_risk_again() -> None:
    """Rule 13(d): a subsequent alteration of the bearing does not make the overtaking
    vessel a crossing (stand-on) vessel until she is finally past and clear. A target
    on own port bow converging from port is a crossing stand-on situation when first
    met; the same geometry met again after an overtaking label was released (own ship
    returning to the route ahead of the vessel it has just overtaken) stays
    overtaking, and own ship keeps clear of it."""
    rows = np.array([row(45.0, U, 400.0)])
    fresh = planner(1).plan(0.0, OWN, rows)
    assert fresh.situations["T1"] == "crossing_stand_on"
    p = planner(1)
    p._labels[0].history = [(0.0, "safe"), (100.0, "overtaking"), (500.0, "safe")]
    again = p.plan(600.0, OWN, rows)
    assert again.situations["T1"] == "overtaking"
    assert again.manoeuvring  # own ship keeps clear: it does not stand on
    # a released crossing label is classified from the geometry again
    q = planner(1)
    q._labels[0].history = [(0.0, "safe"), (100.0, "crossing_give_way"), (500.0, "safe")]
    assert q.plan(600.0, OWN, rows).situations["T1"] == "crossing_stand_on"


def test_a_vessel_overtaken_afresh_gets_a_readily_apparent_alteration() -> None:
    # own ship had dropped back behind a ship she was overtaking (slowed for a third
    # ship) and closes on her again from astern, the route passing her at 300 m: a
    # new overtaking, acted on with a readily apparent alteration (not rule 13(d)'s
    # repeat, which keeps the alteration already made; random_200 run 45)
    rows = np.array([[1100.0, -300.0, 3.0, 0.0, 0.0]])
    p = planner(1)
    p._labels[0].history = [(0.0, "safe"), (15.0, "overtaking"), (665.0, "safe")]
    d = p.plan(1590.0, OWN, rows)
    assert d.situations["T1"] == "overtaking" and d.manoeuvring
    assert d.course_offset >= math.radians(30.0) - 1e-9


def test_a_target_engaged_while_turning_back_to_the_route_is_classified_against_it() -> None:
    """Own ship on its route but still heading 60 deg to starboard of it (the turn back
    after a manoeuvre): a target from the starboard bow of the route's course (a
    crossing give-way situation for the ships on their courses) bears 37 deg to port
    of the heading; it is labelled against the route's course, not as a stand-on
    crossing from port whose rule-17(c) floor would hold the heading."""
    turned = OWN.copy()
    turned[2] = math.radians(60.0)
    rows = np.array([row(225.0, U, 450.0)])
    d = planner(1).plan(0.0, turned, rows)
    assert d.situations["T1"] == "crossing_give_way"
    assert planner(1).plan(0.0, OWN, rows).situations["T1"] == "crossing_give_way"


def test_overtaken_by_a_fast_ship_moves_aside_with_an_island_ahead_and_returns() -> None:
    # chart_100 run 30 in miniature: overtaken at 2.2 times own speed (DCPA 10 m), an
    # island ahead to starboard of the route. The rule-17(c) floor (own heading when
    # labelled) used to hold every starboard alteration on a parallel track over the
    # whole 900 s horizon, into the island, so every one counted as blocked and the
    # ship stopped in front of the overtaker (131 m pass); the floor, and the label
    # with it, lift once the target is past and clear, so the alteration is open and
    # the ship returns
    island = Obstacle("Holmen island", ObstacleKind.ISLAND, box(1900.0, 250.0, 2600.0, 900.0))
    field = ObstacleField(Chart((island,)), 5.0, 1.0, 50.0)
    p = planner(1, hazards=field)
    rows = np.array([row(0.0, 10.8, 320.0, 10.0)])
    steps = _follow(p, rows, 500.0)
    first = next(d for d in p.decisions if d.manoeuvring)
    assert first.course_offset > 0.0 and first.speed_factor > 0.0  # aside to starboard
    distance = [float(np.hypot(*(advance(rows, t)[0, 0:2] - s[0:2]))) for t, s, _ in steps]
    assert min(distance) > 200.0  # contact 100 m, preferred 250 m
    clearance = [field.clearance(Point(s[0], s[1])).distance_m for _, s, _ in steps]
    assert min(clearance) > 50.0  # the chart's safety distance
    east = [float(s[1]) for _, s, _ in steps]
    assert max(east) > 150.0 and east[-1] < max(east) - 100.0  # back towards the route
    # the turn back to port comes once the overtaker is past (ahead of own ship): an
    # overtaken ship has no rule-17(c) floor, but must not turn across its path
    for t, state, _ in steps:
        if state[2] < -math.radians(5.0):
            assert advance(rows, t)[0, 0] > state[0]  # T1 ahead: past abeam


def test_a_floor_binds_until_its_target_is_past_and_clear_in_the_prediction() -> None:
    # a 30 deg starboard behaviour with a rule-17(c) floor at the route's course and a
    # fast overtaker: held, the path runs parallel to the route to the horizon's end;
    # with floor_release it turns back once the target is 500 m ahead and opening
    s = PlannerSettings()
    route = Route([[0.0, 0.0], [30000.0, 0.0]])
    target = np.array(row(0.0, 10.8, 200.0, 10.0))
    t_rel = np.arange(s.steps + 1) * s.time_step
    tpos = (target[0:2] + np.outer(t_rel, target[2:4]))[None]
    args = (route, s, OwnStart(0.0, 0.0, 0.0, U), U, np.array([math.radians(30.0)]),
            np.array([1.0]), np.array([False]), 0.0, tpos, target[None, 2:4],
            np.array([250.0]))
    held = simulate(*args, floors=np.array([0.0]))
    lifted = simulate(*args, floors=np.array([0.0]), floor_release=np.array([500.0]))
    assert held.position[0, -1, 1] > 200.0  # never back: parallel to the route
    assert np.all(held.course[0, held.clear_step[0]:] >= -1e-9)
    assert abs(lifted.position[0, -1, 1]) < 20.0  # back on the route
    k = int(np.argmax(lifted.course[0] < -1e-3))  # the first heading to port of the floor
    gap = tpos[0, k] - lifted.position[0, k]
    assert float(np.hypot(*gap)) >= 500.0 - 10.8 * s.time_step
    assert float(gap @ (target[2:4] - U * np.array([1.0, 0.0]))) > 0.0  # opening
    # without floor_release, a NaN floor binds nothing and a finite one everything
    assert np.allclose(simulate(*args, floors=np.array([math.nan])).position,
                       simulate(*args).position)


def test_the_rule_17c_floor_binds_a_crossing_stand_on_label_only() -> None:
    """Rule 17(c) forbids a port turn for a vessel on own port side "in a crossing
    situation": a crossing stand-on label sets the floor (own heading then), an
    overtaken one does not (the ship being overtaken may move aside to port)."""
    crossing = planner(1)
    crossing.plan(0.0, OWN, np.array([row(45.0, U, 400.0)]))
    assert crossing._labels[0].situation is Situation.CROSSING_STAND_ON
    assert crossing._labels[0].floor == pytest.approx(float(OWN[2]))
    overtaken = planner(1)
    overtaken.plan(0.0, OWN, np.array([row(0.0, 1.8 * U, 300.0, -5.0)]))
    assert overtaken._labels[0].situation is Situation.OVERTAKEN
    assert math.isnan(overtaken._labels[0].floor)


def test_targets_in_one_conflict_are_engaged_and_decided_together() -> None:
    """Rule 8 and issue 10 ("one decision, not per target"): a crossing give-way
    target whose pass is 620 s away is not engaged alone (action_tcpa 580 s), but it
    is engaged with a head-on target that is (group_tcpa 720 s), so the first
    alteration is chosen for both: to starboard, and readily apparent."""
    crossing = row(270.0, U, 620.0)
    alone = planner(1).plan(0.0, OWN, np.array([crossing]))
    assert alone.situations["T1"] == "safe" and not alone.manoeuvring
    both = planner(2).plan(0.0, OWN, np.array([row(180.0, U, 400.0), crossing]))
    assert both.situations == {"T1": "head_on", "T2": "crossing_give_way"}
    assert both.manoeuvring and both.course_offset >= math.radians(30.0) - 1e-9
    # group_tcpa no longer than action_tcpa: per target, as they come
    single = planner(2, group_tcpa=580.0).plan(0.0, OWN, np.array([row(180.0, U, 400.0),
                                                                  crossing]))
    assert single.situations == {"T1": "head_on", "T2": "safe"}


def test_a_give_way_target_engaged_during_a_port_alteration_is_decided_again() -> None:
    """A port alteration made for an overtaken vessel ahead (rule 13 lets the overtaking
    ship pass either side) is not held when a crossing give-way target becomes a risk:
    the decision is made again, to starboard (rule 15)."""
    p = planner(2, group_tcpa=580.0)
    p._current = int(np.flatnonzero((p.behaviours.offsets == -math.radians(30.0))
                                    & (p.behaviours.factors == 1.0))[0])
    p._since = 0.0
    p._labels[0].situation = Situation.OVERTAKING
    p._labels[0].history = [(0.0, "overtaking")]
    ahead = row(0.0, 0.4 * U, 400.0, 50.0)
    turned = OWN.copy()
    turned[2] = -math.radians(30.0)
    d = p.plan(10.0, turned, np.array([ahead, row(270.0, U, 450.0)]))
    assert d.situations["T2"] == "crossing_give_way"
    assert d.course_offset > 0.0 and "[held]" not in d.reason


def test_a_far_fast_closing_target_in_the_conflict_is_engaged_at_any_range() -> None:
    """The action range holds a target back only when it would be engaged alone: a
    head-on ship closing at 2.3 times own speed is 6.9 km away (beyond action_range,
    4.5 km) while its pass is 600 s away, inside group_tcpa, so it is engaged with the
    crossing give-way target that is engaged now, and the first alteration is made for
    both (random_200 run 99: decided for the crossing target alone, 30 deg to port,
    the head-on ships 4.8 and 7.1 km ahead left out of it)."""
    crossing, head_on = row(270.0, U, 575.0), row(180.0, 1.3 * U, 600.0)
    assert math.hypot(head_on[0], head_on[1]) > PlannerSettings().action_range
    d = planner(2).plan(0.0, OWN, np.array([crossing, head_on]))
    assert d.situations == {"T1": "crossing_give_way", "T2": "head_on"}
    assert d.course_offset >= math.radians(30.0) - 1e-9
    # alone, the same ship at that range is not engaged (the action range)
    alone = planner(1).plan(0.0, OWN, np.array([head_on]))
    assert alone.situations == {"T1": "safe"} and not alone.manoeuvring


def test_the_conflict_of_random_200_run_99_is_decided_once_to_starboard() -> None:
    """Run 99 at the first decision (ellipses 96 x 13.5 m): a crossing give-way target
    on the starboard beam at 1.1 times own speed and two head-on ships 4.8 and 7.1 km
    ahead. All three are engaged together, the alteration is to starboard and at least
    the give-way minimum (rules 14, 15, 16)."""
    def course(vn: float, ve: float) -> float:
        return math.atan2(ve, vn)
    rows = np.array([[95.0, 1718.0, 4.82, -2.93, course(4.82, -2.93)],
                     [4806.0, -263.0, -3.2, 0.46, course(-3.2, 0.46)],
                     [7079.0, 83.0, -6.44, -0.14, course(-6.44, -0.14)]])
    p = ScenarioPlanner(Route([[0.0, 0.0], [30000.0, 0.0]]), U,
                        [PlannerTarget(f"T{i + 1}", semi_major=96.0, semi_minor=13.5)
                         for i in range(3)], own_axes=(96.0, 13.5),
                        settings=PlannerSettings(latest_action_tcpa=600.0))
    d = p.plan(0.0, OWN, rows)
    assert d.situations == {"T1": "crossing_give_way", "T2": "head_on", "T3": "head_on"}
    assert d.engaged == ("T1", "T2", "T3")
    assert d.course_offset >= math.radians(30.0) - 1e-9


def test_the_detour_costs_the_distance_still_off_the_route_at_the_horizons_end() -> None:
    """Two behaviours that never return within the horizon (a rule-17(c) floor held for
    a target that stays abreast) have the same share of the horizon off the route;
    the one that leads further off costs ``weights.off_route`` per km more, so holding
    on beside a ship that never draws clear is not free after the first horizon."""
    from vesselmpc.planning import cost as costs

    route = Route([[0.0, 0.0], [30000.0, 0.0]])
    s = PlannerSettings()
    abreast = np.array([[0.0, -400.0]])  # keeps abreast on the port side, own speed
    args = (route, s, OwnStart(0.0, 0.0, 0.0, U), U,
            np.array([math.radians(15.0), math.radians(45.0)]), np.array([1.0, 1.0]),
            np.array([False, False]), 0.0,
            np.repeat(abreast[:, None, :], s.steps + 1, axis=1)
            + U * np.arange(s.steps + 1)[None, :, None] * s.time_step * np.array([1.0, 0.0]),
            np.array([[U, 0.0]]), np.array([250.0]))
    held = simulate(*args, floors=np.array([0.0]))
    assert np.all(held.clear_step > s.steps)  # neither returns
    d = costs.detour(held, s, route)
    off = np.abs(route.cross_track(held.position[:, -1, :])) / 1000.0
    # the route deviation: the largest distance off the route over the horizon
    most = np.abs(route.cross_track(held.position.reshape(-1, 2))).reshape(2, -1).max(
        axis=1) / 1000.0
    assert off[1] > off[0] + 1.0
    w = s.weights
    assert d[1] - d[0] == pytest.approx(w.off_route * (off[1] - off[0])
                                        + w.route_deviation * (most[1] - most[0]))
    assert d[0] == pytest.approx(w.detour + w.off_route * off[0] + w.route_deviation * most[0])


def test_with_no_target_engaged_the_return_intercepts_at_clear_intercept() -> None:
    """1 km to starboard of the route with nothing about, the way back steers 45 deg to
    the route (``clear_intercept``); with a target engaged the return is part of the
    encounter and keeps ``max_intercept`` (30 deg)."""
    off = OWN.copy()
    off[1] = 1000.0
    free = planner(0).plan(0.0, off, np.zeros((0, 5)))
    assert min(free.trajectory.course) == pytest.approx(-math.radians(45.0), abs=1e-6)
    same = planner(0, clear_intercept=math.radians(30.0)).plan(0.0, off, np.zeros((0, 5)))
    assert min(same.trajectory.course) == pytest.approx(-math.radians(30.0), abs=1e-6)
    p = planner(1)
    p._labels[0].situation = Situation.OVERTAKEN  # engaged: a ship coming up astern
    p._labels[0].history = [(0.0, "overtaken")]
    behind = [off[0] - 3000.0, off[1] - 1000.0, 2.0 * U, 0.0, 0.0]
    engaged = p.plan(0.0, off, np.array([behind]))
    assert min(engaged.trajectory.course) >= -math.radians(30.0) - 1e-6


def _shore_beside(north: np.ndarray, east: np.ndarray, gap: float) -> ObstacleField:
    """A shore to the east of a path, ``gap`` m from its easternmost point (safety 50 m)."""
    i = int(np.argmax(east))
    shore = box(north[i] - 300.0, east[i] + gap, north[i] + 300.0, east[i] + gap + 500.0)
    return ObstacleField(Chart((Obstacle("Sorland", ObstacleKind.LAND, shore),)), 5.0, 1.0, 50.0)


def test_a_manoeuvre_is_taken_up_with_the_land_band_to_spare_and_held_inside_it() -> None:
    # the land test's hysteresis: a path that grazes the safety distance was clear one
    # step and blocked the next (chart_narrow_channel at 210 s)
    rows = np.array([row(180.0, U, 420.0)])
    # the full-speed alteration (in open water the first one may reduce speed too,
    # choice._slower; near land the chart decides)
    open_water = planner(1, speed_factors=(1.0,)).plan(0.0, OWN, rows)  # type: ignore[arg-type]
    assert open_water.manoeuvring and open_water.course_offset > 0.0
    tr = open_water.trajectory
    wide = _shore_beside(tr.north, tr.east, 50.0 + 30.0)  # outside the 15 m band
    inside = _shore_beside(tr.north, tr.east, 50.0 + 7.0)  # clear, but inside the band
    assert wide.clearance(LineString(np.column_stack([tr.north, tr.east]))).distance_m > 75.0
    # taken up with the band to spare ...
    taken = planner(1, wide, land_hysteresis=15.0).plan(0.0, OWN, rows)
    assert (taken.course_offset, taken.speed_factor) == (open_water.course_offset, 1.0)
    # ... not inside it, unless there is no band ...
    other = planner(1, inside, land_hysteresis=15.0).plan(0.0, OWN, rows)
    assert (other.course_offset, other.speed_factor) != (open_water.course_offset, 1.0)
    no_band = planner(1, inside, land_hysteresis=0.0).plan(0.0, OWN, rows)
    assert (no_band.course_offset, no_band.speed_factor) == (open_water.course_offset, 1.0)
    # ... and, once held, kept while its path stays outside the safety distance: the
    # shore moved to 7 m beyond it from the path the held behaviour predicts at 5 s
    def held_at_5s(shore: ObstacleField | None) -> Decision:
        p = planner(1, wide, land_hysteresis=15.0)
        first = p.plan(0.0, OWN, rows)
        tr = first.trajectory
        state = np.array([np.interp(5.0, tr.t, getattr(tr, k))
                          for k in ("north", "east", "course", "speed")] + [0.0, 0.0])
        if shore is not None:
            p.hazards = shore
        return p.plan(5.0, state, advance(rows, 5.0))

    path = held_at_5s(None).trajectory
    near = _shore_beside(path.north, path.east, 50.0 + 7.0)
    held = held_at_5s(near)
    assert (held.course_offset, held.speed_factor) == (open_water.course_offset, 1.0)
    line = LineString(np.column_stack([held.trajectory.north, held.trajectory.east]))
    assert 50.0 < near.clearance(line).distance_m < 50.0 + 15.0
