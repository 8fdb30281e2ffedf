"""The planner's target prediction: constant velocity, or a turn in progress, and its
hypotheses (the scenario set, the worst scored)."""

import math

import numpy as np
import pytest

from vesselmpc.colav.track import TargetTrack
from vesselmpc.errors import ConfigError
from vesselmpc.planning import cost as costs
from vesselmpc.planning.contact import DomainSet
from vesselmpc.planning.decision import Decision
from vesselmpc.planning.planner import PlannerTarget, ScenarioPlanner
from vesselmpc.planning.predicted_paths import Prediction
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings
from vesselmpc.planning.target_motion import (
    Manoeuvre,
    TargetMotion,
    TargetMotionSettings,
    predict_manoeuvre,
)
from vesselmpc.sensors.suite import TargetErrors

DT = 5.0  # s between reports (the campaigns' sample time)
# the planner's default prediction times, s
T_REL = np.asarray(np.arange(91) * 10.0, dtype=np.float64)


def turning_row(t: float, rate: float, speed: float = 8.0, course0: float = 0.0,
                t_turn: float = 0.0) -> np.ndarray:
    """True ``[n, e, vn, ve, heading]`` at ``t`` of a ship going straight on ``course0``
    from the origin until ``t_turn``, then turning at ``rate`` (rad/s) for good."""
    if t <= t_turn:
        c, n, e = course0, speed * t * math.cos(course0), speed * t * math.sin(course0)
    else:
        n0, e0 = speed * t_turn * math.cos(course0), speed * t_turn * math.sin(course0)
        c = course0 + rate * (t - t_turn)
        radius = speed / rate
        n = n0 + radius * (math.sin(c) - math.sin(course0))
        e = e0 - radius * (math.cos(c) - math.cos(course0))
    return np.array([n, e, speed * math.cos(c), speed * math.sin(c), c])


def test_a_straight_target_keeps_the_constant_velocity_prediction_exactly() -> None:
    motion = TargetMotion(1)
    for k in range(20):
        row = np.array([[100.0 + 3.0 * k * DT, -50.0 + 4.0 * k * DT, 3.0, 4.0, 0.9273]])
        m = motion.observe(k * DT, row)
    assert m[0].straight
    cv = row[:, None, 0:2] + row[:, None, 2:4] * T_REL[None, :, None]
    assert np.array_equal(motion.predict(row, T_REL), cv)


def test_a_target_turning_at_a_known_rate_is_predicted_on_its_arc() -> None:
    rate = math.radians(0.8)
    s = TargetMotionSettings()
    motion = TargetMotion(1, s)
    for k in range(11):  # 20 s straight, then 30 s of the turn reported
        t = k * DT
        m = motion.observe(t, turning_row(t, rate, t_turn=20.0)[None, :])
    t_now = 50.0
    assert m[0].turn_rate == pytest.approx(rate, rel=0.35)  # the window straddles the start
    # a window wholly inside the turn measures the rate exactly
    for k in range(11, 18):
        t_now = k * DT
        m = motion.observe(t_now, turning_row(t_now, rate, t_turn=20.0)[None, :])
    assert m[0].turn_rate == pytest.approx(rate, rel=1e-9)
    now = turning_row(t_now, rate, t_turn=20.0)
    pred = motion.predict(now[None, :], T_REL)[0]
    turn_time = min(s.turn_duration, s.turn_angle / rate)  # 37.5 s: the angle bounds it
    on_arc = turn_time >= T_REL
    truth = np.array([turning_row(t_now + tau, rate, t_turn=20.0)[:2] for tau in T_REL])
    # on the true arc while the turn is predicted to go on (1 s integration steps)
    assert np.max(np.hypot(*(pred[on_arc] - truth[on_arc]).T)) < 0.05
    # then straight on the course the bounded turn ends on
    end_course = now[4] + rate * turn_time
    late = pred[turn_time + 1.0 < T_REL]
    step = np.diff(late, axis=0)
    np.testing.assert_allclose(np.arctan2(step[:, 1], step[:, 0]), end_course, atol=1e-9)
    np.testing.assert_allclose(np.hypot(step[:, 0], step[:, 1]), 8.0 * 10.0, rtol=1e-9)
    # the straight prediction from the same report misses the arc by hundreds of metres
    cv = now[None, 0:2] + now[None, 2:4] * T_REL[:, None]
    assert np.hypot(*(cv[T_REL == 30.0] - truth[T_REL == 30.0])[0]) > 2.0


def test_a_port_turn_bends_to_port() -> None:
    row = np.array([0.0, 0.0, 10.0, 0.0, 0.0])  # north at 10 m/s
    pred = predict_manoeuvre(row, Manoeuvre(turn_rate=-math.radians(1.0)), T_REL,
                             TargetMotionSettings())
    assert np.all(pred[1:, 1] < 0.0)  # west of the straight line: to port
    assert np.all(np.diff(pred[:, 0]) > 0.0)  # the turn ends at 30 deg: still northwards


def test_report_noise_of_a_straight_target_is_not_taken_for_a_turn() -> None:
    """The campaigns' report errors (3 deg Gauss-Markov course error, 60 s correlation
    time, 5 m position, 0.2 m/s speed) on straight targets: false turns are rare."""
    errors = TargetErrors(position_std=5.0, course_std_deg=3.0, speed_std=0.2,
                          correlation_time=60.0, seed=3)
    reporter = errors.reporter()
    n_targets, n_reports = 20, 180
    motion = TargetMotion(n_targets)
    turns = 0
    for k in range(n_reports):
        t = k * DT
        rows = []
        for i in range(n_targets):
            course = 0.3 * i
            track = TargetTrack.from_course_speed(
                f"T{i}", [8.0 * t * math.cos(course), 8.0 * t * math.sin(course)], course, 8.0)
            rep = reporter.report(t, track)
            rows.append([*rep.position, *rep.velocity, rep.heading])
        turns += sum(not m.straight for m in motion.observe(t, np.array(rows)))
    assert turns / (n_targets * n_reports) < 0.02


def test_a_real_turn_is_found_through_the_report_noise() -> None:
    errors = TargetErrors(position_std=5.0, course_std_deg=3.0, speed_std=0.2,
                          correlation_time=60.0, seed=5)
    reporter = errors.reporter()
    rate = math.radians(0.6)
    motion = TargetMotion(1)
    found = []
    for k in range(21):  # a 100 s turn of 60 deg, reported from its start
        t = k * DT
        true = turning_row(t, rate, t_turn=0.0)
        track = TargetTrack("T1", true[0:2], true[2:4], true[4])
        rep = reporter.report(t, track)
        m = motion.observe(t, np.array([[*rep.position, *rep.velocity, rep.heading]]))
        found.append(m[0].turn_rate)
    # found within 30 s of the turn's start, on the right side and about the right rate
    assert all(r > 0.0 for r in found[6:])
    assert np.mean(found[6:]) == pytest.approx(rate, rel=0.3)


def test_a_stationary_or_unseen_target_has_no_turn() -> None:
    motion = TargetMotion(1)
    for k in range(10):
        m = motion.observe(k * DT, np.array([[1e6, 1e6, 0.0, 0.0, 0.0]]))
    assert m[0].straight


def test_bad_settings_are_named() -> None:
    with pytest.raises(ConfigError, match=r"target_motion\.window"):
        TargetMotionSettings(window=0.0)
    with pytest.raises(ConfigError, match=r"target_motion\.min_reports"):
        TargetMotionSettings(min_reports=2)


def test_the_planner_acts_for_a_target_turning_onto_its_route() -> None:
    """A ship 3 km ahead, 800 m to starboard, on an opposite course (a clear
    starboard-to-starboard pass at constant velocity) starts turning to starboard, across
    the own ship's route, and has turned 10 deg: the planner engages it only when it
    predicts the turn in progress."""
    u = 5.0
    route = Route([[0.0, 0.0], [30000.0, 0.0]])

    def make() -> ScenarioPlanner:
        return ScenarioPlanner(route, u, [PlannerTarget("T1", radius=40.0)],
                               own_radius=40.0, safety_distance=20.0)

    rate = math.radians(0.5)
    start = np.array([3000.0, 800.0])

    def target(t: float) -> np.ndarray:  # south at 6 m/s, turning to starboard (west)
        r = turning_row(t, rate, speed=6.0, course0=math.pi, t_turn=20.0)
        r[0:2] += start
        return r

    turning, straight = make(), make()
    for k in range(9):
        t = k * DT
        own = np.array([u * t, 0.0, 0.0, u, 0.0, 0.0])
        d_turn = turning.plan(t, own, target(t)[None, :])
    # the same last report, without its history: a straight target passing clear
    d_straight = straight.plan(t, own, target(t)[None, :])
    assert d_straight.engaged == ()
    assert d_turn.engaged == ("T1",)
    assert d_turn.manoeuvring
    assert turning._motion.manoeuvres[0].turn_rate > 0.0


def test_a_turning_target_has_its_turn_cut_short_as_further_hypotheses() -> None:
    """The scenario set: the bounded turn, the same turn ended halfway, and straight on."""
    rate = math.radians(0.8)
    motion = TargetMotion(2, TargetMotionSettings(turn_fractions=(0.0, 0.5)))  # T2 turns
    for k in range(18):
        t = k * DT
        rows = np.array([[100.0 + 3.0 * t, -50.0 + 4.0 * t, 3.0, 4.0, 0.9273],
                         turning_row(t, rate, t_turn=20.0)])
        motion.observe(t, rows)
    scen = motion.scenarios(rows, T_REL)
    assert motion.manoeuvres[0].straight and not motion.manoeuvres[1].straight
    s = motion.settings
    assert s.turn_fractions == (0.0, 0.5)
    np.testing.assert_array_equal(scen.owner, [0, 1, 1, 1])
    assert not scen.single
    np.testing.assert_array_equal(scen.position[:2], motion.predict(rows, T_REL))
    # fraction 0: straight on at the reported velocity (the constant-velocity line)
    cv = rows[1, 0:2] + rows[1, 2:4] * T_REL[:, None]
    np.testing.assert_allclose(scen.position[2], cv, atol=1e-6)
    # fraction 1/2: on the arc for half the bounded turn, then straight on the course
    # halfway through it
    half = 0.5 * min(s.turn_duration, s.turn_angle / motion.manoeuvres[1].turn_rate)
    late = scen.position[3][half + 1.0 < T_REL]
    step = np.diff(late, axis=0)
    np.testing.assert_allclose(np.arctan2(step[:, 1], step[:, 0]),
                               rows[1, 4] + motion.manoeuvres[1].turn_rate * half, atol=1e-9)
    # without further hypotheses (the default): one prediction per target
    assert TargetMotionSettings().turn_fractions == ()
    single = TargetMotion(2)
    for k in range(18):
        t = k * DT
        single.observe(t, np.array([[100.0 + 3.0 * t, -50.0 + 4.0 * t, 3.0, 4.0, 0.9273],
                                    turning_row(t, rate, t_turn=20.0)]))
    assert single.scenarios(rows, T_REL).single


def test_the_turn_settings_are_in_degrees_and_checked() -> None:
    s = TargetMotionSettings(turn_rate_threshold_deg_s=0.5, turn_angle_deg=20.0)
    assert s.turn_rate_threshold == pytest.approx(math.radians(0.5))
    assert s.turn_angle == pytest.approx(math.radians(20.0))
    with pytest.raises(ConfigError, match=r"collision\.planner\.target_motion\.turn_fractions"):
        TargetMotionSettings(turn_fractions=(1.0,))  # the full turn is always a hypothesis
    with pytest.raises(ConfigError, match=r"target_motion\.turn_angle_deg"):
        TargetMotionSettings(turn_angle_deg=-1.0)


def test_the_plan_keeps_clear_of_a_turning_target_that_stops_turning() -> None:
    """A crossing give-way situation: a ship 3 km ahead and 1.5 km to starboard, heading
    south-west, turning to port. Scored against its turn alone the chosen alteration
    passes within the domain of where the target goes if it stops turning now; with
    the scenario set (``turn_fractions = [0, 0.5]``) the plan keeps the preferred
    distance from that too."""
    u = 5.0
    route = Route([[0.0, 0.0], [30000.0, 0.0]])

    def make(settings: TargetMotionSettings) -> ScenarioPlanner:
        # the earlier policy (eased, the give-way passing distance of pass_margin,
        # acting at once), whose plan made against the turn alone grazes the
        # straight-on hypothesis: the scenario set is what keeps it clear
        return ScenarioPlanner(route, u, [PlannerTarget("T1", radius=40.0)],
                               own_radius=40.0, safety_distance=20.0,
                               settings=PlannerSettings(target_motion=settings,
                                                        give_way_pass_margin=150.0,
                                                        latest_action_tcpa=600.0,
                                                        manoeuvre="eased"))

    def target(t: float) -> np.ndarray:
        r = turning_row(t, -math.radians(0.8), speed=6.0, course0=math.radians(225.0),
                        t_turn=15.0)
        r[0:2] += np.array([3000.0, 1500.0])
        return r

    turn_only, scenario_set = make(TargetMotionSettings()), make(
        TargetMotionSettings(turn_fractions=(0.0, 0.5)))
    for k in range(9):
        t = k * DT
        own = np.array([u * t, 0.0, 0.0, u, 0.0, 0.0])
        d_turn = turn_only.plan(t, own, target(t)[None, :])
        d_set = scenario_set.plan(t, own, target(t)[None, :])
    assert scenario_set._motion.manoeuvres[0].turn_rate < 0.0  # the turn is seen
    now = target(t)
    straight = now[None, 0:2] + now[None, 2:4] * (d_set.trajectory.t - t)[:, None]

    def pass_straight(d: Decision) -> float:
        return float(np.min(np.hypot(d.trajectory.north - straight[:, 0],
                                     d.trajectory.east - straight[:, 1])))

    contact = 40.0 + 40.0 + 20.0
    preferred = contact + PlannerSettings().pass_margin
    assert pass_straight(d_turn) < contact
    assert pass_straight(d_set) >= preferred
    assert d_set.manoeuvring and d_set.course_offset > 0.0  # to starboard, as give-way


def test_the_worst_hypothesis_of_each_target_is_scored() -> None:
    """Two behaviours (north, east) against one target with two hypotheses (one
    through each behaviour's path) and a second target: the worst-case geometry has
    each behaviour's closest hypothesis, and its risk is the larger of the two."""
    t = np.arange(31) * 10.0
    own = np.zeros((2, t.size, 2))
    own[0, :, 0] = 5.0 * t  # north
    own[1, :, 1] = 5.0 * t  # east
    course = np.array([np.zeros(t.size), np.full(t.size, 0.5 * math.pi)])
    pred = Prediction(t=t, position=own, course=course, speed=np.full((2, t.size), 5.0),
                      rate=np.zeros((2, t.size)), clear_step=np.zeros(2, dtype=np.int64))
    far = np.full((t.size, 2), 5000.0)
    hyp_north = np.column_stack([5.0 * t[::-1], np.zeros(t.size)])  # meets behaviour 0
    hyp_east = np.column_stack([np.zeros(t.size), 5.0 * t[::-1]])  # meets behaviour 1
    positions = np.stack([hyp_north, far, hyp_east])  # T1, T2, then T1's second
    owner = np.array([0, 1, 0], dtype=np.int64)
    domains = DomainSet(ellipse=False, own_radius=40.0, own_axes=(0.0, 0.0),
                        radii=np.array([40.0, 40.0]), axes=np.zeros((2, 2)),
                        safety_distance=20.0)
    settings = PlannerSettings()
    geo = costs.geometry(pred, positions, np.zeros(3), domains.take(owner).contact, 1e4)
    worst = costs.worst_case(geo, owner, 2)
    assert worst.min_distance.shape == (2, 2)
    # each behaviour meets T1 under one of its hypotheses
    assert np.all(worst.min_distance[:, 0] < 100.0)
    np.testing.assert_allclose(worst.min_distance[:, 1], geo.min_distance[:, 1])
    one = [costs.geometry(pred, positions[[m, 1]], np.zeros(2), domains.contact, 1e4)
           for m in (0, 2)]
    np.testing.assert_allclose(costs.risk(worst, t, settings),
                               np.maximum(costs.risk(one[0], t, settings),
                                          costs.risk(one[1], t, settings)))
    # a single prediction per target is returned as it is
    assert costs.worst_case(one[0], np.arange(2, dtype=np.int64), 2) is one[0]
