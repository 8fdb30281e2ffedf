"""The committed manoeuvre (issue 27) on hand-built encounters: own ship follows each
plan exactly (no solver). One readily apparent alteration, held until the ship it was
made for is past and clear, no turn to port towards a head-on ship, a stand-on ship
that waits while the give-way ship acts, and one passing distance.

Own ship at the origin heading north at 5 m/s on a route due north; a target row is
``[north, east, v_north, v_east, heading]``.
"""

import math
from collections.abc import Callable

import numpy as np
from following import follow

from vesselmpc.planning.decision import Decision
from vesselmpc.planning.planner import PlannerTarget, ScenarioPlanner
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

U = 5.0
STEP = 10.0


def _planner(**settings: object) -> ScenarioPlanner:
    return ScenarioPlanner(Route([[0.0, 0.0], [30000.0, 0.0]]), U,
                           [PlannerTarget("T1", radius=40.0)], own_radius=40.0,
                           safety_distance=20.0,
                           settings=PlannerSettings(**settings))  # type: ignore[arg-type]


def _crossing(course_deg: float, speed: float, tcpa: float,
              dcpa_east: float = 0.0) -> Callable[[float], np.ndarray]:
    """A constant-velocity target that passes ``(U tcpa, dcpa_east)`` at ``tcpa``."""
    c = math.radians(course_deg)
    v = speed * np.array([math.cos(c), math.sin(c)])
    p = np.array([U * tcpa, dcpa_east]) - v * tcpa

    def at(t: float) -> np.ndarray:
        q = p + v * t
        return np.array([[q[0], q[1], v[0], v[1], c]])
    return at


def _follow(p: ScenarioPlanner, target: Callable[[float], np.ndarray], duration: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Decision]]:
    """Own ship on each plan's trajectory: times, states, target rows, decisions."""
    t, x, rows, decisions = follow(p, target, duration, STEP,
                                   np.array([0.0, 0.0, 0.0, U, 0.0, 0.0]))
    return t, x, rows[:, 0], decisions


def _alterations(decisions: list[Decision]) -> list[tuple[float, float]]:
    """The distinct manoeuvres decided: ``(course offset, speed factor)`` in order."""
    out: list[tuple[float, float]] = []
    for d in decisions:
        if d.manoeuvring and (not out or out[-1] != (d.course_offset, d.speed_factor)):
            out.append((d.course_offset, d.speed_factor))
    return out


def test_a_give_way_alteration_is_held_until_the_ship_is_past_and_clear() -> None:
    # a ship crossing from starboard at right angles, on a collision course: one
    # starboard alteration of at least 30 deg, held (heading at least 25 deg to
    # starboard of the route) until her CPA has passed; no easing, no parallel track
    p = _planner()
    _t, x, rows, decisions = _follow(p, _crossing(270.0, U, 600.0), 1200.0)
    assert len(_alterations(decisions)) == 1
    offset, factor = _alterations(decisions)[0]
    # readily apparent; at half speed, which is enough here (no bigger than needed)
    assert offset >= math.radians(30.0) - 1e-9 and factor == 0.4
    dist = np.hypot(rows[:, 0] - x[:, 0], rows[:, 1] - x[:, 1])
    i_cpa = int(np.argmin(dist))
    first = next(i for i, d in enumerate(decisions) if d.manoeuvring)
    # the turn takes about half a minute at 1 deg/s
    held = x[first + 4:i_cpa + 1, 2]
    assert held.size > 10 and np.all(held >= math.radians(25.0))
    # the return (the first step back on the route's behaviour) comes with the range
    # opening: the ship is past
    back = next(i for i in range(first, len(decisions)) if not decisions[i].manoeuvring)
    assert back > i_cpa
    assert "past and clear" in decisions[back].reason
    assert dist[i_cpa] >= 100.0 + 150.0  # at least the preferred distance
    assert not decisions[-1].manoeuvring and abs(x[-1, 1]) < abs(x[:, 1]).max()


def test_the_eased_policy_still_steps_back_before_the_cpa() -> None:
    # the earlier behaviour stays selectable: re-chosen after hold_time, it eases
    # the alteration (or takes the parallel track) before the ship is past
    p = _planner(manoeuvre="eased", latest_action_tcpa=600.0)
    _t, x, rows, decisions = _follow(p, _crossing(270.0, U, 600.0), 900.0)
    dist = np.hypot(rows[:, 0] - x[:, 0], rows[:, 1] - x[:, 1])
    i_cpa = int(np.argmin(dist))
    assert len(_alterations(decisions[:i_cpa])) > 1 or \
        np.min(x[:i_cpa, 2][x[:i_cpa, 2] > 0.0]) < math.radians(25.0)


def test_no_turn_to_port_towards_a_head_on_ship_before_she_is_past() -> None:
    # head-on, to pass 100 m to port on the route: the alteration is to starboard
    # and the heading is never to port of the route's course while she closes
    p = _planner()
    _t, x, rows, decisions = _follow(p, _crossing(180.0, U, 600.0, dcpa_east=-100.0), 1000.0)
    rel = rows[:, 0:2] - x[:, 0:2]
    closing = np.einsum("ij,ij->i", rel, rows[:, 2:4] - x[:, 3:4] * np.stack(
        [np.cos(x[:, 2]), np.sin(x[:, 2])], axis=1)) < 0.0
    alterations = _alterations(decisions)
    assert alterations[0][0] >= math.radians(20.0) - 1e-9
    # once she is abaft the beam, at most the route's course until she is clear
    assert alterations[1:] in ([], [(0.0, 1.0)])
    assert np.all(x[closing, 2] >= -1e-6)
    i_cpa = int(np.argmin(np.hypot(rel[:, 0], rel[:, 1])))
    # at her CPA not to port of the route's course, and to starboard of the route
    assert x[i_cpa, 2] >= -1e-6 and x[i_cpa, 1] > 100.0


def test_an_alteration_waits_while_a_readily_apparent_one_would_pass_far_wider() -> None:
    # a head-on ship 580 s out: 30 deg now would pass about four times the passing
    # distance; the alteration comes later, but at least latest_action_tcpa before
    # the pass
    s = PlannerSettings(latest_action_tcpa=320.0)
    p = _planner(latest_action_tcpa=320.0)
    t, _x, _rows, decisions = _follow(p, _crossing(180.0, U, 600.0), 400.0)
    engaged = next(i for i, d in enumerate(decisions) if d.engaged)
    first = next(i for i, d in enumerate(decisions) if d.manoeuvring)
    assert first > engaged and "stand by" in decisions[engaged].reason
    assert 600.0 - t[first] >= s.latest_action_tcpa - STEP


def _stand_on_target(turns_at: float | None) -> Callable[[float], np.ndarray]:
    """A ship crossing from port at right angles on a collision course (own ship
    stands on); with ``turns_at`` (s) she alters 40 deg to starboard then."""
    base = _crossing(90.0, U, 600.0)

    def at(t: float) -> np.ndarray:
        if turns_at is None or t <= turns_at:
            return base(t)
        r0 = base(turns_at)[0]
        c = math.radians(130.0)
        v = U * np.array([math.cos(c), math.sin(c)])
        q = r0[0:2] + v * (t - turns_at)
        return np.array([[q[0], q[1], v[0], v[1], c]])
    return at


def test_the_stand_on_ship_waits_while_the_give_way_ship_acts() -> None:
    # rule 17: the stand-on ship keeps course and speed; with a give-way ship that
    # does not act she acts at the 17(a)(ii) stage (to starboard, never to port for
    # a ship on her port side); with one that has altered, she keeps on
    p = _planner()
    _, x, rows, silent = _follow(p, _stand_on_target(None), 600.0)
    acted = [d for d in silent if d.manoeuvring]
    assert acted and all(d.course_offset >= 0.0 for d in acted)
    first = next(i for i, d in enumerate(silent) if d.manoeuvring)
    assert 600.0 - first * STEP <= PlannerSettings().stand_on_action_tcpa + STEP
    p = _planner()
    _, x, rows, decisions = _follow(p, _stand_on_target(250.0), 600.0)
    assert not any(d.manoeuvring for d in decisions)
    dist = np.hypot(rows[:, 0] - x[:, 0], rows[:, 1] - x[:, 1])
    assert dist.min() > 100.0


def test_one_passing_distance_acts_on_a_ship_passing_inside_it() -> None:
    # a ferry crossing from starboard whose track passes 400 m ahead (a pass of
    # about 280 m on the route: more than the other ships' preferred distance,
    # inside the one kept from a give-way ship) is acted on; one passing 900 m
    # ahead is left alone
    near = _crossing(270.0, U, 600.0, dcpa_east=0.0)

    def ahead(track: float) -> Callable[[float], np.ndarray]:
        def at(t: float) -> np.ndarray:
            r = near(t).copy()
            r[0, 0] += track
            return r
        return at
    s = PlannerSettings()
    _, x, rows, decisions = _follow(_planner(), ahead(400.0), 1100.0)
    dist = np.hypot(rows[:, 0] - x[:, 0], rows[:, 1] - x[:, 1])
    assert any(d.manoeuvring for d in decisions)
    assert dist.min() >= 100.0 + s.give_way_pass_margin - 0.5 * s.pass_margin
    _, x, rows, decisions = _follow(_planner(), ahead(900.0), 1100.0)
    assert not any(d.manoeuvring for d in decisions)
    dist = np.hypot(rows[:, 0] - x[:, 0], rows[:, 1] - x[:, 1])
    assert dist.min() >= 100.0 + s.give_way_pass_margin


def _planner_of(n: int, **settings: object) -> ScenarioPlanner:
    return ScenarioPlanner(Route([[0.0, 0.0], [30000.0, 0.0]]), U,
                           [PlannerTarget(f"T{i + 1}", radius=40.0) for i in range(n)],
                           own_radius=40.0, safety_distance=20.0,
                           settings=PlannerSettings(**settings))  # type: ignore[arg-type]


def test_a_stand_on_ship_keeps_course_until_a_give_way_alteration_is_due() -> None:
    # T1 crosses from port on a collision course (own ship stands on) and enters
    # the action window first; T2, head-on, is engaged with her from 6.9 km off.
    # Own ship keeps course and speed (rule 17(a)(i)) until the alteration for T2
    # is due (her pass within action_tcpa, she within give_way_due_range), then
    # alters to starboard once, readily apparent
    s = PlannerSettings()
    stand_on = _crossing(90.0, U, 570.0)
    head_on = _crossing(180.0, U, 700.0)

    def both(t: float) -> np.ndarray:
        return np.vstack([stand_on(t), head_on(t)])
    _t, x, rows, decisions = follow(_planner_of(2), both, 900.0, STEP,
                                   np.array([0.0, 0.0, 0.0, U, 0.0, 0.0]))
    engaged = next(i for i, d in enumerate(decisions) if "T2" in d.engaged)
    first = next(i for i, d in enumerate(decisions) if d.manoeuvring)
    rng = np.hypot(*(rows[:, 1, 0:2] - x[:, 0:2]).T)
    assert rng[engaged] > s.give_way_due_range  # grouped from further off
    assert first > engaged
    assert rng[first] <= s.give_way_due_range + 2.0 * U * STEP
    assert np.all(np.abs(x[:first + 1, 2]) < 1e-6)  # course kept until then
    alterations = _alterations(decisions)
    assert alterations[0][0] >= math.radians(30.0) - 1e-9
    assert alterations[1:] in ([], [(0.0, 1.0)])  # T2 abaft the beam: the route's course


def test_an_overtaking_ship_steadies_on_a_parallel_track_past_the_slower_one() -> None:
    # own ship overtakes a ship 1.5 m/s slower on her route (Imazu case 3): one
    # starboard alteration opens the passing distance, then a parallel track past
    # her, not the alteration held for the ten minutes of the overtaking (which led
    # 1.7 km off the route)
    s = PlannerSettings()

    def slow(t: float) -> np.ndarray:
        return np.array([[1350.0 + 3.5 * t, 0.0, 3.5, 0.0, 0.0]])
    _t, x, rows, decisions = _follow(_planner(), slow, 1500.0)
    dist = np.hypot(rows[:, 0] - x[:, 0], rows[:, 1] - x[:, 1])
    # the passing distance of a ship own ship gives way to
    assert dist.min() >= 100.0 + s.give_way_pass_margin - 0.5 * s.pass_margin
    alterations = _alterations(decisions)
    assert alterations[0][0] >= math.radians(30.0) - 1e-9
    assert any("parallel track" in d.reason for d in decisions)
    assert alterations[1:] == [(0.0, 1.0)]  # the parallel track, nothing else
    assert np.abs(x[:, 1]).max() < 1.5 * (100.0 + s.give_way_pass_margin)
    i_cpa = int(np.argmin(dist))
    assert not decisions[-1].manoeuvring and x[i_cpa, 0] < x[-1, 0]


def test_the_first_alteration_is_made_at_half_speed_when_that_is_enough() -> None:
    # a head-on ship engaged at 5 km: 30 deg to starboard at full speed, held until
    # she is past, leads about 1.45 km off the route; with half speed the same
    # readily apparent turn keeps the passing distance and leads about 1 km off
    s = PlannerSettings()
    head_on = _crossing(180.0, U, 900.0)
    _t, x, rows, decisions = _follow(_planner(), head_on, 1500.0)
    first = next(d for d in decisions if d.manoeuvring)
    assert first.course_offset >= math.radians(30.0) - 1e-9 and first.speed_factor == 0.4
    assert "no bigger than needed" in first.reason
    dist = np.hypot(rows[:, 0] - x[:, 0], rows[:, 1] - x[:, 1])
    assert dist.min() >= 100.0 + s.give_way_pass_margin
    # held (at least 25 deg to starboard) until the CPA's last minute; at the CPA
    # on the route's course or to starboard of it, never to port
    i_cpa = int(np.argmin(dist))
    start = next(i for i, d in enumerate(decisions) if d.manoeuvring) + 4
    minute = i_cpa - int(60.0 / STEP)
    assert minute > start and np.all(x[start:minute + 1, 2] >= math.radians(25.0))
    assert x[i_cpa, 2] >= -1e-6
    slow_off = float(np.abs(x[:, 1]).max())
    # without a speed reduction to choose, the same planner leads further off
    _t, x_full, _rows_full, full = _follow(_planner(speed_factors=(1.0,)), head_on, 1500.0)
    assert next(d for d in full if d.manoeuvring).speed_factor == 1.0
    full_off = float(np.abs(x_full[:, 1]).max())
    assert slow_off <= 0.8 * full_off
    # the speed comes back with the return, once she is past and clear
    assert not decisions[-1].manoeuvring and decisions[-1].speed_factor == 1.0
    assert len(_alterations(decisions)) <= 2  # the alteration (and the route's course
    # once she is abaft the beam)


def test_an_overtaken_ship_alone_is_passed_at_full_speed() -> None:
    # slowing while overtaking only makes the overtaking last longer (rule 13(d))
    def slow(t: float) -> np.ndarray:
        return np.array([[1350.0 + 3.5 * t, 0.0, 3.5, 0.0, 0.0]])
    _t, _x, _rows, decisions = _follow(_planner(), slow, 800.0)
    assert all(d.speed_factor == 1.0 for d in decisions)
    assert any(d.manoeuvring for d in decisions)


def test_the_return_waits_on_the_routes_course_for_a_ship_meeting_on_the_port_side() -> None:
    # own ship 800 m to starboard of her route after an encounter; a ship on the
    # reciprocal course, never engaged, will pass 2 km to port. The return (a turn
    # to port towards her) waits on the route's course until she is past, then
    # regains the route
    def meeting(t: float) -> np.ndarray:
        return np.array([[4500.0 - U * t, -1200.0, -U, 0.0, math.pi]])
    x0 = np.array([0.0, 800.0, 0.0, U, 0.0, 0.0])
    _t, x, rows, decisions = follow(_planner(), meeting, 1500.0, STEP, x0)
    rows = rows[:, 0]
    assert not any(d.engaged for d in decisions)
    dist = np.hypot(rows[:, 0] - x[:, 0], rows[:, 1] - x[:, 1])
    i_cpa = int(np.argmin(dist))
    # on the route's course (within the yaw of the turn's end) until her CPA, never
    # towards her; the CPA is not moved into the return
    assert np.all(x[:i_cpa + 1, 2] >= math.radians(-3.0))
    assert dist[i_cpa] >= 1900.0
    assert abs(x[-1, 1]) < 50.0  # back on the route once she is past
    # without her the return starts at once
    _t, x_alone, _rows, _d = follow(_planner(), lambda t: meeting(t) + np.array(
        [[0.0, -50000.0, 0.0, 0.0, 0.0]]), 200.0, STEP, x0)
    assert np.min(x_alone[:, 2]) < math.radians(-20.0)


def test_a_decision_made_again_names_the_ships_that_make_it_necessary() -> None:
    # the held 30 deg alteration no longer passes T3 wide enough: decided again, the
    # reason names T3, and the new decision is no easing of the one held
    from types import SimpleNamespace

    from vesselmpc.planning.behaviours import Behaviours
    from vesselmpc.planning.choice import _committed

    s = PlannerSettings()
    b = Behaviours.grid(s)
    current = int(np.flatnonzero((np.isclose(b.offsets, math.radians(30.0)))
                                 & (b.factors == 1.0))[0])
    total = np.ones(b.offsets.size)
    risk = np.zeros(b.offsets.size)
    pred = SimpleNamespace(clear_step=np.full(b.offsets.size, 5))
    best, held, note = _committed(b.nominal_index, total, risk, pred, current, False, [],
                                  b, s, ["T3"], [])
    assert not held and "T3" in note and "decided again" in note
    easing = (abs(b.offsets[best]) < abs(b.offsets[current])
              and b.offsets[best] * b.offsets[current] >= 0.0
              and b.factors[best] >= b.factors[current])
    assert best != b.nominal_index and not easing
    entering = risk.copy()
    entering[current] = s.weights.collision  # its path predicted into T5's domain
    _best, _held, note = _committed(b.nominal_index, total, entering, pred, current, False,
                                    [], b, s, [], ["T5"])
    assert "domain of T5" in note
    # kept while every ship keeps her passing distance
    best, held, note = _committed(b.nominal_index, total, risk, pred, current, False, [],
                                  b, s, [], [])
    assert held and best == current and note == ""
